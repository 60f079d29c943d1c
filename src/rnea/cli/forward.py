"""``rnea forward``: joint accelerations from torques (forward dynamics)."""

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


@click.command()
@robot_argument
@trajectory_argument
@ftip_option
@load_option
@table_options
@handle_errors
def forward(
    robot,
    trajectory,
    ftip,
    loads,
    output,
    debug,
    options,
):
    """Accelerations qdd1..qddn from the q, qd and tau1..taun columns of TRAJ.

    The inverse of `rnea torques`, friction and armature included:
    qdd = (M + diag(armature))^-1 (tau - c - g - J^T F_tip - friction). A tip wrench comes
    from ftip_* columns or --ftip, loads on links from the columns of --load; a time
    column is copied through.
    """
    from rnea.jobs.commands import forward as run

    run(
        load_model(robot, options),
        trajectory,
        output,
        ftip=ftip,
        loads=loads,
        options=options,
    )
