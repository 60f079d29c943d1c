"""``rnea derivatives``: the analytic derivatives of the joint torques for every row."""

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
def derivatives(
    robot,
    trajectory,
    ftip,
    loads,
    output,
    debug,
    options,
):
    """d tau / d q and d tau / d qd at each row (q, qd, qdd) of TRAJ.

    Columns dtau{i}_dq{j} for i = 1..n (outer), j = 1..n (inner), then dtau{i}_dqd{j}
    likewise: exact derivatives of the torques of `rnea torques` (friction included; the
    tip wrench, from ftip_* columns or --ftip, and the loads of --load held fixed). d tau /
    d qdd is the mass matrix (`rnea mass-matrix`). A floating base: i, j over 1..n+6, the
    base's six first (its residual wrench; a body-twist turn of its pose, its body twist).
    A time column is copied through. The derivatives are SI (per rad, rad/s), with
    --degrees too.
    """
    from rnea.jobs.derivatives import derivatives as run

    run(
        load_model(robot, options),
        trajectory,
        output,
        ftip=ftip,
        loads=loads,
        options=options,
    )
