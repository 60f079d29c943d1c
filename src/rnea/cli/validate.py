"""``rnea validate``: how well a robot predicts the torques measured in logs."""

import click

from .options import (
    UNITS_OPTIONS,
    column_map,
    columns_option,
    debug_option,
    derivation,
    derive_options,
    edit_model,
    effort_scale_option,
    ftip_option,
    handle_errors,
    ignore_extra_option,
    load_model,
    robot_argument,
    table_choices,
    threads_option,
)


@click.command()
@robot_argument
@click.argument("logs", metavar="LOG...", nargs=-1)
@click.option("--prior", default=None, metavar="ROBOT",
              help="Also the figures of this robot (the one identified from, say) beside.")
@click.option("--report", default=None, metavar="FILE",
              help="Write a report: .html (one self-contained page with the plots and "
                   "tables, opens with no network), .md or .json.")
@click.option("--plot", "plot_dir", default=None, metavar="DIR",
              help="Write DIR/tau1.png ... one per joint: measured, predicted (and the "
                   "prior's) torque, and the residual (needs rnea[plot]).")
@click.option("--tau", "tau", default="tau_meas", show_default=True, metavar="PREFIX",
              help="The measured torques are the columns PREFIX1..PREFIXn.")
@click.option("--topic", default="/joint_states", show_default=True, metavar="TOPIC",
              help="A ROS bag as LOG: the sensor_msgs/JointState topic read (effort as "
                   "tau_meas).")
@effort_scale_option
@derive_options
@ftip_option
@columns_option
@UNITS_OPTIONS[0]
@UNITS_OPTIONS[1]
@UNITS_OPTIONS[2]
@UNITS_OPTIONS[3]
@UNITS_OPTIONS[4]
@threads_option
@ignore_extra_option
@debug_option
@handle_errors
def validate(robot, logs, prior, report, plot_dir, tau, topic, effort_scale, ftip, columns,
             threads, ignore_extra, debug, **derive):
    """Compare the torques ROBOT predicts with those measured in each LOG.

    Each LOG (CSV, Parquet or a ROS bag; - or nothing reads stdin) has q, qd, qdd (or t and q with
    --derive) and the measured torques tau_meas1..n (--tau for another prefix; efforts such
    as motor currents with --effort-scale: robot for the robot's transmissions). Prints per
    joint, over all the LOGs, the RMS and the largest residual (measured - predicted), R^2
    and the normalised RMS (residual RMS / measured RMS), and the same for --prior beside
    them. --report writes them as a page (.html, with the plots), .md or .json; --plot DIR
    the plots as PNG. The plots are drawn from at most 4000 evenly spaced rows; the
    figures use every row.
    """
    from rnea import load_robot
    from rnea.io.reader import is_bag
    from rnea.jobs.validate import summary_text
    from rnea.jobs.validate import validate as run

    model = load_model(robot)
    prior_model = edit_model(load_robot(prior)) if prior else None

    def log(path):
        if is_bag(path):
            from rnea.io.bags import BagInput

            return BagInput(path, model.joint_names, topic)
        return path

    said = []
    result = run(model, [log(p) for p in logs or ("-",)], prior=prior_model, tau=tau,
                 columns=column_map(columns), derive=derivation(derive), ftip=ftip,
                 threads=threads, ignore_extra=ignore_extra, options=table_choices(),
                 effort_scale=effort_scale,
                 report=report, plot_dir=plot_dir, warnings=said)
    for w in said:
        click.echo(f"rnea: warning: {w}", err=True)
    click.echo(summary_text(result), nl=False)
