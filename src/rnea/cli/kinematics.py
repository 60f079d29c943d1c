"""``rnea kinematics``: poses, twists, accelerations and Jacobians of frames for every row."""

import click

from .options import (
    derive_options,
    echo_said,
    fail,
    handle_errors,
    load_model,
    robot_argument,
    table_options,
    trajectory_argument,
)


@click.command()
@robot_argument
@trajectory_argument
@click.option(
    "--frames",
    default=None,
    metavar="A,B,...",
    help="The frames to report (required): links (a link's frame is its {i}, at its "
    "centre of mass), named frames (a URDF link merged by a fixed joint, a YAML frames "
    "entry) or base, comma-separated; `rnea check ROBOT` lists them.",
)
@click.option(
    "--reference",
    type=click.Choice(["local", "world", "aligned"]),
    default="local",
    show_default=True,
    help="The frame the twists, accelerations and Jacobians are in: local (the frame's "
    "body twist, in the frame; Pinocchio's LOCAL), world (the spatial twist in {0}; "
    "WORLD) or aligned (the velocity of the frame's origin, in {0}'s axes; "
    "LOCAL_WORLD_ALIGNED).",
)
@click.option(
    "--jacobian",
    is_flag=True,
    help="Also each frame's 6 x nv Jacobian, columns J_A_{r}_{j}: r in wx..vz, j the "
    "joint's number (its name with --names joints; a floating base's base_wx..base_vz "
    "first).",
)
@click.option(
    "--com",
    is_flag=True,
    help="Also the centre of mass com_x..com_z in {0} (m) and its velocity com_vx..com_vz.",
)
@click.option(
    "--momentum",
    is_flag=True,
    help="Also the centroidal momentum: h_kx..h_kz the angular momentum about the centre "
    "of mass (kg m^2/s), h_lx..h_lz the linear momentum (kg m/s), in {0}'s axes.",
)
@derive_options
@table_options
@handle_errors
def kinematics(
    robot,
    trajectory,
    frames,
    reference,
    jacobian,
    com,
    momentum,
    output,
    debug,
    options,
):
    """Pose, twist and acceleration of each frame of --frames at each row of TRAJ.

    TRAJ has q, qd and qdd columns (or t and q with --derive; a floating base also its
    base_* pose, twist and derivative). Per frame A: A_x, A_y, A_z, A_qw..A_qz (its pose
    in {0}: origin, m, and unit quaternion), A_wx..A_vz (its twist, rad/s and m/s, in
    --reference) and A_dwx..A_dvz (the derivative of its body twist, in --reference;
    gravity not included). A time column is copied through. Outputs are SI, with
    --degrees too.
    """
    if not frames:
        fail("--frames A,B,...: name the frames to report (links, frames or base; `rnea "
             "check ROBOT` lists them)")  # fmt: skip
    from rnea.jobs.kinematics import kinematics as run

    said: list = []
    run(
        load_model(robot, options),
        trajectory,
        output,
        frames=frames,
        reference=reference,
        jacobian=jacobian,
        com=com,
        momentum=momentum,
        base_velocity=options.base_velocity,
        warnings=said,
        options=options,
    )
    echo_said(trajectory, said)
