"""``rnea identify``: a robot's parameters fitted to measured torques."""

import click

from .options import (
    UNITS_OPTIONS,
    column_map,
    columns_option,
    debug_option,
    fail,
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
@click.argument("trajectory", metavar="LOG...", nargs=-1)
@click.option("-o", "--output", required=True, metavar="FILE",
              help="The identified robot, YAML (- for stdout).")
@click.option("--tau", "tau", default="tau_meas", show_default=True, metavar="PREFIX",
              help="The measured torques are the columns PREFIX1..PREFIXn.")
@click.option("--friction", is_flag=True,
              help="Identify the joint terms too (armature, viscous, Coulomb with the robot's "
                   "coulomb_velocity); otherwise the robot's are taken as known.")
@click.option("--method", type=click.Choice(["consistent", "ols"]), default="consistent",
              show_default=True,
              help="consistent: every link a physical body (pseudo-inertia positive "
                   "semi-definite), armature and friction >= 0; "
                   "ols: plain least squares, which fails if a link comes out inconsistent.")
@click.option("--prior-weight", type=float, default=None, metavar="W",
              help="consistent: the price of moving every parameter by its typical size, as "
                   "a share of the measured torques' sum of squares (default 1e-10); larger "
                   "keeps the fit nearer ROBOT.")
@click.option("--only", default=None, is_flag=False, flag_value="*", metavar="[LINK]",
              help="Identify only LINK's ten inertial parameters (a name or 1-based number; "
                   "bare --only: the last link), the rest held at ROBOT's: a tool or payload.")
@click.option("--holdout", default=None, metavar="SHARE",
              help="Hold the last SHARE (30% or 0.3) of each log's rows out of the fit and "
                   "report the identified and the prior robot's figures on them.")
@click.option("--validate", "validate", multiple=True, metavar="LOG",
              help="Report the identified and the prior robot's figures on LOG, not fitted "
                   "(repeatable).")
@click.option("--report", default=None, metavar="FILE",
              help="Write the report to FILE (.md, .json or .html by the suffix, else text) "
                   "instead of stderr; written on failure too.")
@click.option("--rcond", type=float, default=1e-6, show_default=True, metavar="X",
              help="Directions whose singular value (of the column-scaled regressor) is below "
                   "X times the largest are not identifiable: they keep the prior.")
@click.option("--derive", is_flag=True,
              help="Take qd and qdd from q and the time column (as `rnea derive` does) "
                   "instead of reading them.")
@click.option("--derive-method", type=click.Choice(["savgol", "spline", "central"]),
              default="savgol", show_default=True, help="With --derive: see `rnea derive`.")
@click.option("--derive-window", default=None, metavar="N|Ts",
              help="With --derive: window in samples or seconds (0.02s); see `rnea derive`.")
@click.option("--derive-order", type=click.IntRange(min=2), default=3, show_default=True,
              help="With --derive: savgol polynomial order.")
@click.option("--topic", default="/joint_states", show_default=True, metavar="TOPIC",
              help="A ROS bag as LOG: the sensor_msgs/JointState topic read (effort as "
                   "tau_meas).")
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
def identify(robot, trajectory, output, tau, friction, method, prior_weight, only, holdout,
             validate, report, rcond, derive, derive_method, derive_window, derive_order,
             topic, ftip, columns, threads, ignore_extra, debug):
    """Fit the inertial parameters of ROBOT to the torques measured along LOG (one or more
    logs; - or nothing reads stdin).

    Reads q, qd, qdd (or t and q with --derive) and the measured torques (tau_meas1..n;
    --tau for another prefix) and fits tau = Y pi over every row of every log, streamed.
    By default the fit is physically consistent (every link a real body, armature and
    friction >= 0) and stays near ROBOT where the data say nothing (--prior-weight); --method
    ols gives the plain least squares. The trajectory determines only some combinations of
    the parameters (the base parameters, found by a column-pivoted QR); every direction it
    does not excite keeps ROBOT's value. The report (stderr, or --report) gives the
    condition number, the residual RMS per joint, the parameters not identifiable from
    these logs, the identifiable combinations, each link's physical consistency, the
    held-out (--holdout) or validation (--validate) figures beside the prior's, and advice.
    The identified robot is written as YAML, in ROBOT's frames, ready for every command.
    """
    from rnea.io.reader import is_bag
    from rnea.jobs.identify import identify as run

    model = load_model(robot)
    derivation = None
    if derive:
        from rnea.jobs.differentiate import Derivation

        derivation = Derivation(derive_method, derive_window, derive_order)
    elif (derive_method, derive_window, derive_order) != ("savgol", None, 3):
        fail("--derive-method, --derive-window and --derive-order need --derive")

    def log(path):
        if is_bag(path):
            from rnea.io.bags import BagInput

            return BagInput(path, model.joint_names, topic)
        return path

    said = []
    try:
        run(model, [log(t) for t in trajectory or ("-",)], output, tau=tau, friction=friction,
            ftip=ftip, columns=column_map(columns), rcond=rcond, report=report,
            threads=threads, ignore_extra=ignore_extra, options=table_choices(),
            method=method, prior_weight=prior_weight, only=only, holdout=holdout,
            validate=[log(v) for v in validate], derive=derivation, warnings=said)
    finally:
        for w in said:
            if w.startswith("note: "):
                click.echo(f"rnea: {w}", err=True)
            else:
                click.echo(f"rnea: warning: {w}", err=True)
