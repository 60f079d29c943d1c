"""``rnea simulate``: integrate the motion under a table of joint torques."""

import click

from .options import (
    TIME_UNIT_WORDS,
    columns_option,
    debug_option,
    ftip_option,
    handle_errors,
    ignore_extra_option,
    load_model,
    load_option,
    output_option,
    precision_option,
    robot_argument,
    units_options,
)


def _numbers(text, option: str, n: int, robot: str, what: str = "joints"):
    """'0.1,-0.2,0' -> [0.1, -0.2, 0.0], exactly n of them."""
    from rnea.errors import RneaError

    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = None
    if values is None or len(values) != n:
        raise RneaError(
            f"{option}: expected {n} comma-separated numbers for {robot} ({n} {what}), got '{text}'"
        )
    return values


@click.command()
@robot_argument
@click.argument("torques", metavar="TORQUES", default="-")
@click.option(
    "--q0",
    required=True,
    metavar="Q1,...,Qn",
    help="Initial joint positions at the first time stamp (rad or m; degrees with --degrees); "
    "of the independent joints: a mimic joint has none, a ball joint its unit quaternion "
    "QW,QX,QY,QZ.",
)
@click.option(
    "--qd0",
    default=None,
    metavar="V1,...,Vn",
    help="Initial joint velocities (rad/s or m/s); default zero.",
)
@click.option(
    "--dt",
    type=float,
    default=1e-3,
    show_default=True,
    metavar="SECONDS",
    help="Largest RK4 substep; each interval between stamps is split evenly.",
)
@click.option(
    "--base0",
    default=None,
    metavar="X,Y,Z,QW,QX,QY,QZ",
    help="Floating base: its initial pose (default the identity).",
)
@click.option(
    "--base-twist0",
    default=None,
    metavar="WX,WY,WZ,VX,VY,VZ",
    help="Floating base: its initial body twist in {b} (default zero).",
)
@ftip_option
@load_option
@output_option
@columns_option
@precision_option
@ignore_extra_option
@units_options
@debug_option
@handle_errors
def simulate(
    robot,
    torques,
    q0,
    qd0,
    dt,
    base0,
    base_twist0,
    ftip,
    loads,
    output,
    debug,
    options,
):
    """Integrate (q, qd) from --q0/--qd0 under the torque rows of TORQUES.

    TORQUES has a time column t (or time) and tau1..taun; each row's torque (and tip
    wrench, from ftip_* columns or --ftip, and --load columns) is held until the next time
    stamp (a load without point columns at its link's origin at the interval's start), and the
    motion is integrated by RK4 with substeps of at most --dt, friction and armature
    included. Writes t, q1..qn, qd1..qdn, qdd1..qddn at every stamp: a table `rnea torques`
    reads back into the same torques. A floating base: --base0 and --base-twist0 start it,
    optional base_mx..base_fz columns push it (default a free body), and the base's pose,
    twist and twist derivative are written too (the whole table is read first). Stamps
    that look like milliseconds (a median step of 0.5 or more over more than 300 rows) are
    refused unless --time-unit says the unit (--time-unit s: they are seconds).
    """
    from rnea.jobs.commands import simulate as run

    model = load_model(robot, options)
    coords = model.coordinates
    if coords.trivial:
        q0 = _numbers(q0, "--q0", model.n, model.name)
        qd0 = None if qd0 is None else _numbers(qd0, "--qd0", model.n, model.name)
    else:  # the coordinates' (a ball: its quaternion, its angular velocity)
        q0 = _numbers(q0, "--q0", coords.nq, model.name, "position coordinates")
        qd0 = (
            None
            if qd0 is None
            else _numbers(qd0, "--qd0", coords.nv, model.name, "velocity coordinates")
        )
    b0 = None if base0 is None else _numbers(base0, "--base0", 7, model.name, "pose numbers")
    t0 = (
        None
        if base_twist0 is None
        else _numbers(base_twist0, "--base-twist0", 6, model.name, "twist components")
    )
    # An explicit --time-unit (even s) says what the stamps are: no guess to refuse.
    run(
        model,
        torques,
        output,
        q0=q0,
        qd0=qd0,
        dt=dt,
        ftip=ftip,
        loads=loads,
        base0=b0,
        twist0=t0,
        options=options,
        check_unit=not options.time_unit_given,
        unit_names=TIME_UNIT_WORDS,
    )
