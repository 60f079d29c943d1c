"""``rnea derive``: joint velocities and accelerations from positions and time."""

import functools

import click

from .options import (
    DERIVE_WORDS,
    allow_nan_option,
    columns_option,
    debug_option,
    echo_said,
    handle_errors,
    ignore_extra_option,
    load_model,
    output_option,
    precision_option,
    trajectory_argument,
    units_options,
    urdf_options,
)

method_choice = click.Choice(["local", "savgol", "spline", "central"])


@click.command()
@trajectory_argument
@click.option(
    "--method",
    "-m",
    type=method_choice,
    default="local",
    show_default=True,
    help="local: polynomial fits on the actual stamps (any stamps, repeated "
    "samples, gaps; a window chosen from the noise); savgol: Savitzky-Golay "
    "(uniform time); spline: quintic spline (any time steps); central: "
    "central differences (any, no smoothing).",
)
@click.option(
    "--window",
    "-w",
    default=None,
    metavar="N|Ts|auto",
    help="Window: N samples (odd for savgol) or a time such as 0.02s or 20ms. "
    "Default auto: for local, chosen from the noise (said on stderr); savgol "
    "0.1s; spline: the knot spacing (default: interpolate every sample).",
)
@click.option(
    "--order",
    type=click.IntRange(min=2),
    default=3,
    show_default=True,
    help="Polynomial order of the local or savgol fit (local fits measured qd with one less).",
)
@click.option(
    "--derive",
    "what",
    type=click.Choice(["qdd", "all"]),
    default=None,
    help="What to derive. Default: qdd from the measured qd columns when the table "
    "has them all (they are copied as they are), else qd and qdd from q; "
    "qdd: from measured qd (they must be there); all: both from q (replacing "
    "qd columns).",
)
@click.option(
    "--dt",
    type=float,
    default=None,
    metavar="SECONDS",
    help="Sampling step, for a table without a time column.",
)
@click.option(
    "--time-unit",
    type=click.Choice(["s", "ms", "us", "ns"]),
    default=None,
    help="The time column's unit (converted to seconds for the derivatives and "
    "--start/--end; the column is copied as it is). Default s; integer "
    "stamps that look like ms or ns are an error.",
)
@click.option(
    "--robot",
    metavar="ROBOT",
    default=None,
    help="Take the joints (and {joint} names for --columns) from ROBOT; default: "
    "every q1, q2, ... column.",
)
@urdf_options
@functools.partial(units_options, time_unit=False)
@output_option
@columns_option
@precision_option
@allow_nan_option
@ignore_extra_option
@debug_option
@handle_errors
def derive(
    trajectory,
    method,
    window,
    order,
    what,
    dt,
    time_unit,
    robot,
    output,
    debug,
    options,
):
    """Add qd1..qdn and qdd1..qddn to TRAJ, from its positions q1..qn and time column.

    Every column of TRAJ is copied (existing qdd columns are replaced; qd columns too with
    --derive all or when not all of them are there). The time column is t or time
    (--columns t=NAME for another) and must increase (strictly, except for local). The
    default method says on stderr what it chose: the window, the noise it estimated, the
    gaps that split the log and the repeated samples it left out.

    A floating base (a floating --robot, or a table with base_x base_y base_z base_qw
    base_qx base_qy base_qz): also adds the body twist base_wx..base_vz (in {b}, angular
    first) and its derivative base_dwx..base_dvz, derived from the poses on SE(3), in the
    exponential chart about each sample (never from the quaternion's components).

    A --robot with ball joints: a ball NAME's quaternion NAME_qw..NAME_qz gives NAME_wx..
    NAME_wz (the child's angular velocity in the child frame, MuJoCo's qvel) and
    NAME_dwx..NAME_dwz, derived on the rotations (rotation vectors about each sample, with
    the scalar joints' window); a mimic joint has no columns.

    --degrees: q of revolute and helical joints (of --robot; without one, every joint) in
    degrees, qd and qdd written in deg/s and deg/s^2. --start, --end and --every select the
    rows first, which are then derived alone (as torques --derive does); --names joints
    (with --robot) names the derived columns qd_JOINT, qdd_JOINT.
    """
    from rnea.jobs.differentiate import Derivation, derive_table

    how = Derivation(method, window, order, what=what or "auto", names=DERIVE_WORDS["derive"])
    model = load_model(robot, options) if robot else None
    joints = links = kinds = None
    if model is not None:
        from rnea.io.columns import user_joints

        # The columns of the independent joints (a mimic joint has none; a ball has its own).
        joints, links, _kinds, kernel = zip(*user_joints(model)) if model.n else ((),) * 4
        kinds = tuple(model.kinds[k] for k in kernel)
    derived = derive_table(
        trajectory,
        output,
        how,
        joint_names=joints,
        link_names=links,
        dt=dt,
        robot_name=model.name if model else None,
        floating=model.floating if model else None,
        time_unit=time_unit,
        options=options,
        kinds=kinds,
        model=model,
    )
    echo_said(trajectory, derived.warnings)
    _rows, replaced = derived
    if replaced:
        click.echo(f"rnea: replaced the existing columns {', '.join(replaced)}", err=True)
