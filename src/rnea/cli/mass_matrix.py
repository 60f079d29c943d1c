"""``rnea mass-matrix``: the joint-space mass matrix M(q) for every row."""

import click

from .options import (
    handle_errors,
    load_model,
    robot_argument,
    table_options,
    trajectory_argument,
)


@click.command("mass-matrix")
@robot_argument
@trajectory_argument
@table_options
@handle_errors
def mass_matrix(
    robot,
    trajectory,
    output,
    debug,
    options,
):
    """Mass matrix M11, M12, ..., Mnn (row-major) at each row's q1..qn.

    Column j of M(q) is the torque for qdd = e_j at rest without gravity; the joints'
    armature (rotor inertia) is on the diagonal. Only the q columns of TRAJ are read; a time
    column is copied through.
    """
    from rnea.jobs.commands import mass_matrix as run

    run(
        load_model(robot, options),
        trajectory,
        output,
        options=options,
    )
