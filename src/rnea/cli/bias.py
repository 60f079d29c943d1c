"""``rnea bias``: the velocity-product torques c(q, qd) for every row."""

import click

from .options import (
    column_map,
    handle_errors,
    load_model,
    robot_argument,
    table_choices,
    table_options,
    trajectory_argument,
)


@click.command()
@robot_argument
@trajectory_argument
@table_options
@handle_errors
def bias(robot, trajectory, output, columns, precision, allow_nan, threads, ignore_extra, debug):
    """Coriolis and centripetal torques c1..cn at (q, qd), without gravity, qdd = 0.

    Rigid body only: friction is not included (see `rnea torques --dump-dir`). Reads the
    q and qd columns of TRAJ; a time column is copied through.
    """
    from rnea.jobs.commands import bias as run

    run(
        load_model(robot),
        trajectory,
        output,
        columns=column_map(columns),
        precision=precision,
        allow_nonfinite=allow_nan,
        threads=threads,
        ignore_extra=ignore_extra,
        options=table_choices(),
    )
