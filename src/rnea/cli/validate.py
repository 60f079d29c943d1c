"""``rnea validate``: how well a robot predicts the torques measured in logs."""

import click

from .options import (
    echo_pairs,
    handle_errors,
    load_model,
    log_inputs,
    measured_log_options,
    robot_argument,
)


@click.command()
@robot_argument
@click.argument("logs", metavar="LOG...", nargs=-1)
@click.option(
    "--prior",
    default=None,
    metavar="ROBOT",
    help="Also the figures of this robot (the one identified from, say) beside.",
)
@click.option(
    "--report",
    default=None,
    metavar="FILE",
    help="Write a report: .html (one self-contained page with the plots and "
    "tables, opens with no network), .md or .json.",
)
@click.option(
    "--plot",
    "plot_dir",
    default=None,
    metavar="DIR",
    help="Write DIR/tau1.png ... one per joint: measured, predicted (and the "
    "prior's) torque, and the residual (needs rnea[plot]).",
)
@measured_log_options
@handle_errors
def validate(
    robot,
    logs,
    prior,
    report,
    plot_dir,
    tau,
    topic,
    effort_scale,
    ftip,
    debug,
    options,
):
    """Compare the torques ROBOT predicts with those measured in each LOG.

    Each LOG (CSV, Parquet or a ROS bag; - or nothing reads stdin) has q, qd, qdd (or t and q with
    --derive) and the measured torques tau_meas1..n (--tau for another prefix; efforts such
    as motor currents with --effort-scale: robot for the robot's transmissions). Prints per
    joint, over all the LOGs, the RMS and the largest residual (measured - predicted), R^2
    and the normalised RMS (residual RMS / measured RMS), and the same for --prior beside
    them. --report writes them as a page (.html, with the plots), .md or .json; --plot DIR
    the plots as PNG. The plots are drawn from at most 4000 evenly spaced rows; the
    figures use every row. Mimic and ball joints: a column per independent coordinate
    (tau_meas{i}, a ball's tau_meas_NAME_mx..mz), each compared on its own.
    """
    from rnea import load_robot
    from rnea.jobs.validate import summary_text
    from rnea.jobs.validate import validate as run

    model = load_model(robot, options)
    prior_model = options.robot.edit(load_robot(prior)) if prior else None
    result = run(
        model,
        log_inputs(logs, model, topic),
        prior=prior_model,
        tau=tau,
        ftip=ftip,
        options=options,
        effort_scale=effort_scale,
        report=report,
        plot_dir=plot_dir,
    )
    echo_pairs(result.warnings)
    click.echo(summary_text(result), nl=False)
