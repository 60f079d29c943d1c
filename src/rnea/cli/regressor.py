"""``rnea regressor``: the joint-torque regressor Y(q, qd, qdd) for every row."""

import click

from .options import (
    FRICTION_HELP,
    friction_option,
    ftip_option,
    handle_errors,
    load_model,
    robot_argument,
    table_options,
    trajectory_argument,
)


@click.command()
@robot_argument
@trajectory_argument
@friction_option(
    "Also the joint terms' columns: armature (qdd), viscous (qd), Coulomb "
    "(tanh(qd / coulomb_velocity), the robot's coulomb_velocity; coulomb_pos "
    "and coulomb_neg that on their side of qd = 0 only), offset (1). " + FRICTION_HELP
)
@ftip_option
@table_options
@handle_errors
def regressor(
    robot,
    trajectory,
    friction,
    ftip,
    output,
    debug,
    options,
):
    """The regressor Y with tau = Y pi (pi as `rnea parameters` writes it), row by row.

    Reads q, qd, qdd; writes columns Y{i}_{j}_{p} for joint i's torque and parameter p of
    link j (Y2_3_mcx), p in m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz (about the origin
    of {j}, in {j}); with --friction also Y{i}_{j}_armature, _viscous, _coulomb (non-zero
    for j = i), or the terms asked for (--friction viscous,coulomb_pos,coulomb_neg,offset;
    a term left out is the robot's, not in Y). A time column is copied through first. With
    a tip wrench (ftip_* columns or --ftip), also tau_tip1..n = J^T F_tip: then
    tau = Y pi + tau_tip. --degrees reads
    the angles in degrees (Y stays SI); --names joints writes Y{joint}_{j}_{p}.
    """
    from rnea.jobs.identify import regressor_table

    regressor_table(
        load_model(robot, options),
        trajectory,
        output,
        friction=friction,
        ftip=ftip,
        options=options,
    )
