"""``rnea torques``: joint torques for every row of a trajectory."""

import click

from .options import (column_map, ftip_option, handle_errors, load_model, robot_argument,
                      table_options, trajectory_argument)


@click.command()
@robot_argument
@trajectory_argument
@click.option("--dump-dir", type=click.Path(file_okay=False), default=None, metavar="DIR",
              help="Also write twists.csv, accelerations.csv, wrenches.csv and transforms.csv "
                   "(every link, every row) to DIR.")
@ftip_option
@table_options
@handle_errors
def torques(robot, trajectory, dump_dir, ftip, output, columns, precision, allow_nan, threads,
            debug):
    """Joint torques tau1..taun for each row (q, qd, qdd) of TRAJ.

    ROBOT is a built-in robot's name (see `rnea robots`) or a YAML/URDF file. TRAJ is a CSV
    or Parquet table with columns q1..qn, qd1..qdn, qdd1..qddn (any order; a time column
    t or time is copied through); - or nothing reads stdin.
    """
    from rnea.pipeline import torques as run

    model = load_model(robot)
    run(model, trajectory, output, dump_dir=dump_dir, columns=column_map(columns), ftip=ftip,
        precision=precision, allow_nonfinite=allow_nan, threads=threads)
