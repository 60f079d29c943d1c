"""``rnea identify``: a robot's parameters fitted to measured torques."""

import click

from .options import (
    FRICTION_HELP,
    echo_pairs,
    flag,
    friction_option,
    handle_errors,
    load_model,
    log_inputs,
    measured_log_options,
    robot_argument,
)


@click.command()
@robot_argument
@click.argument("trajectory", metavar="LOG...", nargs=-1)
@click.option(
    "-o",
    "--output",
    required=True,
    metavar="FILE",
    help="The identified robot, YAML (- for stdout).",
)
@friction_option(
    "Identify the joint terms too (bare: armature, viscous, Coulomb with the "
    "robot's coulomb_velocity; or the TERMS given), >= 0 but offset; the others "
    "are the robot's, known. " + FRICTION_HELP
)
@click.option(
    "--method",
    type=click.Choice(["consistent", "ols"]),
    default="consistent",
    show_default=True,
    help="consistent: every link a physical body (pseudo-inertia positive "
    "semi-definite), armature and friction >= 0; ols: plain least squares "
    "(the report says which links are not physical; it fails where a link's "
    "spatial inertia is not even positive semi-definite).",
)
@click.option(
    "--prior-weight",
    type=float,
    default=None,
    metavar="W",
    help="consistent: the price of moving every parameter by its typical size, as "
    "a share of the measured torques' sum of squares (default 1e-10); larger "
    "keeps the fit nearer ROBOT.",
)
@click.option(
    "--weights",
    type=click.Choice(["joint", "none"]),
    default="joint",
    show_default=True,
    help="joint: weighted least squares by joint, each joint's rows weighted by 1 "
    "over its residual RMS in a first plain fit (a joint of small torques "
    "counts at its own noise; the report gives the weights); none: "
    "unweighted.",
)
@click.option(
    "--only",
    default=None,
    is_flag=False,
    flag_value="*",
    metavar="[LINK]",
    help="Identify only LINK's ten inertial parameters (a name, a frame's on the link "
    "such as tool0, or a 1-based number; bare --only: the last link), the rest held at "
    "ROBOT's: a tool or payload (--payload MASS:X,Y,Z adds a first guess of it to the "
    "tip link).",
)
@click.option(
    "--holdout",
    default=None,
    metavar="SHARE",
    help="Hold the last SHARE (30% or 0.3) of each log's rows out of the fit and "
    "report the identified and the prior robot's figures on them.",
)
@click.option(
    "--validate",
    "validate",
    multiple=True,
    metavar="LOG",
    help="Report the identified and the prior robot's figures on LOG, not fitted (repeatable).",
)
@click.option(
    "--report",
    default=None,
    metavar="FILE",
    help="Write the report to FILE (.md, .json or .html by the suffix, else text) "
    "instead of stderr; written on failure too.",
)
@click.option(
    "--rcond",
    type=float,
    default=1e-6,
    show_default=True,
    metavar="X",
    help="Directions whose singular value (of the column-scaled regressor) is below "
    "X times the largest are not identifiable: they keep the prior.",
)
@measured_log_options
@handle_errors
def identify(
    robot,
    trajectory,
    output,
    tau,
    friction,
    method,
    prior_weight,
    weights,
    only,
    holdout,
    validate,
    report,
    rcond,
    topic,
    effort_scale,
    ftip,
    debug,
    options,
):
    """Fit the inertial parameters of ROBOT to the torques measured along LOG (one or more
    logs: CSV, Parquet or ROS bags; - or nothing reads stdin).

    Reads q, qd, qdd (or t and q with --derive) and the measured torques (tau_meas1..n;
    --tau for another prefix; efforts such as motor currents with --effort-scale) and fits
    tau = Y pi over every row of every log, streamed. By default the fit is physically
    consistent (every link a real body, armature and friction >= 0) and stays near ROBOT
    where the data say nothing (--prior-weight); --method ols gives the plain least
    squares. The trajectory determines only some combinations of the parameters (the base
    parameters, found by a column-pivoted QR); every direction it does not excite keeps
    ROBOT's value. The report (stderr, or --report) gives the condition number, the
    residual RMS per joint, the parameters not identifiable from these logs, the
    identifiable combinations, each link's physical consistency, the held-out (--holdout)
    or validation (--validate) figures beside the prior's, and advice. The identified
    robot is written as YAML, ready for every command: ROBOT's frames, each link's moved
    to its identified centre of mass (the report's parameters are in ROBOT's frames).
    Mimic and ball joints: a column per independent coordinate (tau_meas{i}, a ball's
    tau_meas_NAME_mx..mz: a master's torque includes its mimics'), friction per
    independent joint, and the written robot keeps its mimic keys and ball joints.
    """
    from rnea.jobs.identify import identify as run

    model = load_model(robot, options)
    try:
        result = run(
            model,
            log_inputs(trajectory, model, topic),
            output,
            tau=tau,
            friction=friction,
            ftip=ftip,
            rcond=rcond,
            report=report,
            options=options,
            method=method,
            prior_weight=prior_weight,
            weights=weights,
            only=only,
            holdout=holdout,
            validate=log_inputs(validate, model, topic) if validate else [],
            effort_scale=effort_scale,
            words=lambda p: flag(p, "identify"),
        )
    except BaseException as exc:  # what it said before it failed, then the error
        echo_pairs(getattr(exc, "warnings", ()))
        raise
    echo_pairs(result.warnings)
