"""``rnea gravity``: the gravity torques g(q) for every row."""

import click

from .options import (
    handle_errors,
    load_model,
    robot_argument,
    table_options,
    trajectory_argument,
)


@click.command()
@robot_argument
@trajectory_argument
@table_options
@handle_errors
def gravity(
    robot,
    trajectory,
    output,
    debug,
    options,
):
    """Gravity torques g1..gn: the torques that hold q still (qd = qdd = 0).

    Only the q columns of TRAJ are read; a time column is copied through.
    """
    from rnea.jobs.commands import gravity as run

    run(
        load_model(robot, options),
        trajectory,
        output,
        options=options,
    )
