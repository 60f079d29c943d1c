"""``rnea tip-forces``: the joint torques J^T F_tip that balance a tip wrench."""

import click

from .options import (
    ftip_option,
    handle_errors,
    load_model,
    load_option,
    robot_argument,
    table_options,
    trajectory_argument,
)


@click.command("tip-forces")
@robot_argument
@trajectory_argument
@ftip_option
@load_option
@table_options
@handle_errors
def tip_forces(
    robot,
    trajectory,
    ftip,
    loads,
    output,
    debug,
    options,
):
    """Torques tau1..taun = J(q)^T F_tip for the end-effector to apply F_tip.

    F_tip (moment, force, in the end-effector frame {n+1}) comes from the columns
    ftip_mx..ftip_fz of TRAJ or from --ftip. Gravity and motion are left out: this is the
    torque to add to `rnea torques` without a tip wrench. With --load, each load's
    -J_i^T Fext_i is added (a load acts ON the robot, F_tip is applied BY it).
    """
    from rnea.jobs.commands import tip_forces as run

    run(
        load_model(robot, options),
        trajectory,
        output,
        ftip=ftip,
        loads=loads,
        options=options,
    )
