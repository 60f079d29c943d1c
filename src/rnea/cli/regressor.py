"""``rnea regressor``: the joint-torque regressor Y(q, qd, qdd) for every row."""

import click

from .options import (
    column_map,
    ftip_option,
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
@click.option("--friction", is_flag=True,
              help="Also the joint terms: per joint armature (qdd), viscous (qd) and Coulomb "
                   "(tanh(qd / coulomb_velocity), the robot's coulomb_velocity) columns.")
@ftip_option
@table_options
@handle_errors
def regressor(robot, trajectory, friction, ftip, output, columns, precision, allow_nan,
              threads, ignore_extra, debug):
    """The regressor Y with tau = Y pi (pi as `rnea parameters` writes it), row by row.

    Reads q, qd, qdd; writes columns Y{i}_{j}_{p} for joint i's torque and parameter p of
    link j (Y2_3_mcx), p in m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz (about the origin
    of {j}, in {j}); with --friction also Y{i}_{j}_armature, _viscous, _coulomb (non-zero
    for j = i). A time column is copied through first. With a tip wrench (ftip_* columns or
    --ftip), also tau_tip1..n = J^T F_tip: then tau = Y pi + tau_tip. --degrees reads
    the angles in degrees (Y stays SI); --names joints writes Y{joint}_{j}_{p}.
    """
    from rnea.jobs.identify import regressor_table

    regressor_table(load_model(robot), trajectory, output, friction=friction, ftip=ftip,
                    columns=column_map(columns), precision=precision,
                    allow_nonfinite=allow_nan, threads=threads, ignore_extra=ignore_extra,
                    options=table_choices())
