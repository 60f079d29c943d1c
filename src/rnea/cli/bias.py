"""``rnea bias``: the velocity-product torques c(q, qd) for every row."""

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
def bias(
    robot,
    trajectory,
    output,
    debug,
    options,
):
    """Coriolis and centripetal torques c1..cn at (q, qd), without gravity, qdd = 0.

    Rigid body only: friction is not included (see `rnea torques --dump-dir`). Reads the
    q and qd columns of TRAJ; a time column is copied through.
    """
    from rnea.jobs.commands import bias as run

    run(
        load_model(robot, options),
        trajectory,
        output,
        options=options,
    )
