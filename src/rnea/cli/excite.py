"""``rnea excite``: an excitation trajectory for identification."""

import click

from .options import (
    FRICTION_HELP,
    debug_option,
    friction_option,
    handle_errors,
    in_flags,
    load_model,
    output_option,
    precision_option,
    robot_argument,
)


@click.command()
@robot_argument
@output_option
@click.option(
    "--harmonics",
    type=click.IntRange(min=2),
    default=5,
    show_default=True,
    metavar="H",
    help="Harmonics of the base frequency per joint.",
)
@click.option(
    "--base-frequency",
    type=float,
    default=0.1,
    show_default=True,
    metavar="HZ",
    help="The series' base frequency; the trajectory repeats every 1/HZ s.",
)
@click.option(
    "--duration",
    type=float,
    default=None,
    metavar="SECONDS",
    help="Length of the table (default one period, 1/HZ; longer repeats it).",
)
@click.option(
    "--rate", type=float, default=100.0, show_default=True, metavar="HZ", help="Rows per second."
)
@click.option(
    "--q-limits",
    default=None,
    metavar="LO:HI[,...]",
    help="Joint position range, one for every joint or one per joint (rad, m); "
    "default the robot's position_limit (a URDF's <limit> lower and upper).",
)
@click.option(
    "--qd-limits",
    default=None,
    metavar="X[,...]",
    help="Largest |qd| (rad/s, m/s), one or one per joint; default the robot's velocity limits.",
)
@click.option(
    "--qdd-limits",
    default=None,
    metavar="X[,...]",
    help="Largest |qdd| (rad/s^2, m/s^2), one or one per joint; default 10 (said on stderr).",
)
@click.option(
    "--ball-limit",
    type=float,
    default=None,
    metavar="RAD",
    help="A ball joint's largest rotation |r| from its home orientation (0 < RAD < pi); "
    "default 2 (said on stderr).",
)
@friction_option(
    "Optimise the regressor with the joint terms' columns too (as `rnea "
    "identify --friction` fits them). " + FRICTION_HELP
)
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="The random start of the optimisation (same seed, same table).",
)
@precision_option
@debug_option
@handle_errors
def excite(
    robot,
    output,
    harmonics,
    base_frequency,
    duration,
    rate,
    q_limits,
    qd_limits,
    qdd_limits,
    ball_limit,
    friction,
    seed,
    debug,
    options,
):
    """Write an excitation trajectory for ROBOT: t, q, qd, qdd (what `rnea torques` reads).

    Each joint follows a finite Fourier series (Swevers et al. 1997) of --harmonics
    harmonics of --base-frequency, starting and ending at rest, inside the joint position,
    velocity and acceleration limits at every row, with the coefficients chosen (SLSQP from
    a random start, --seed) to minimise the condition number of the base-parameter
    regressor (column-scaled, largest over r-th singular value, r the base parameters: as
    `rnea identify` reports it). The condition number reached
    is printed on stderr. Needs scipy (rnea[derive]).

    A robot with mimic joints: the series are its independent joints' (their columns, the
    regressor of those coordinates); each mimic follows its master, and the limits taken
    from the robot are narrowed so that it stays inside its own.

    A robot with ball joints: each ball turns as q = q_home (x) exp(r(t)), r a Fourier
    series per component of the rotation vector (optimised with the others), |r| <=
    --ball-limit; its columns are the quaternion {name}_qw..qz and the child's angular
    velocity and acceleration in the child frame, {name}_wx..wz, {name}_dwx..dwz (exact).
    A ball's --q-limits entry is not used; its --qd-limits and --qdd-limits entries bound
    each component of r's rates (|w| <= |r'|).
    """
    from rnea.jobs.excite import excite as run
    from rnea.jobs.excite import joint_limits, write_excitation
    from rnea.jobs.table import check_outputs

    model = load_model(robot, options)
    check_outputs(model, "-", [output])
    limits = joint_limits(model, q_limits, qd_limits, qdd_limits, ball_limit=ball_limit)
    result = run(
        model,
        harmonics=harmonics,
        f_base=base_frequency,
        duration=duration,
        rate=rate,
        limits=limits,
        friction=friction,
        seed=seed,
        precision=options.precision,
    )
    write_excitation(result, output, options.precision, model)
    for note in result.notes:
        click.echo(f"rnea: note: {in_flags(note)}", err=True)
    span = result.t[-1] if result.t.size else 0.0
    click.echo(
        f"rnea excite: {model.name}: {harmonics} harmonics of {base_frequency:g} Hz, "
        f"{result.shape.rank} base parameters: condition number "
        f"{result.condition:.4g} (the random start's {result.start_condition:.4g}); "
        f"{result.t.size} rows, {span:g} s at {rate:g} Hz",
        err=True,
    )
