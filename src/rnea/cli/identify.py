"""``rnea identify``: a robot's parameters fitted to measured torques."""

import click

from .options import (
    UNITS_OPTIONS,
    column_map,
    columns_option,
    debug_option,
    ftip_option,
    handle_errors,
    ignore_extra_option,
    load_model,
    robot_argument,
    table_choices,
    threads_option,
    trajectory_argument,
)


@click.command()
@robot_argument
@trajectory_argument
@click.option("-o", "--output", required=True, metavar="FILE",
              help="The identified robot, YAML (- for stdout).")
@click.option("--tau", "tau", default="tau_meas", show_default=True, metavar="PREFIX",
              help="The measured torques are the columns PREFIX1..PREFIXn.")
@click.option("--friction", is_flag=True,
              help="Identify the joint terms too (armature, viscous, Coulomb with the robot's "
                   "coulomb_velocity); otherwise the robot's are taken as known.")
@click.option("--report", default=None, metavar="FILE",
              help="Write the report to FILE instead of stderr.")
@click.option("--rcond", type=float, default=1e-6, show_default=True, metavar="X",
              help="Directions whose singular value (of the column-scaled regressor) is below "
                   "X times the largest are not identifiable: they keep the prior.")
@ftip_option
@columns_option
@UNITS_OPTIONS[0]
@UNITS_OPTIONS[1]
@UNITS_OPTIONS[2]
@UNITS_OPTIONS[3]
@UNITS_OPTIONS[4]
@threads_option
@ignore_extra_option
@debug_option
@handle_errors
def identify(robot, trajectory, output, tau, friction, report, rcond, ftip, columns, threads,
             ignore_extra, debug):
    """Fit the inertial parameters of ROBOT to the torques measured along TRAJ.

    Reads q, qd, qdd and the measured torques (tau_meas1..n; --tau for another prefix) and
    solves tau = Y pi by least squares over the whole file, streamed. The trajectory
    determines only some combinations of the parameters (the base parameters, found by a
    column-pivoted QR); every direction it does not excite keeps ROBOT's value (the
    minimum-norm fit around it). The report (stderr, or --report) gives the condition
    number, the residual RMS per joint, the parameters not identifiable from this
    trajectory, the identifiable combinations and each link's physical consistency
    (pseudo-inertia positive definite). The identified robot is written as YAML, in ROBOT's
    frames, ready for every command.
    """
    from rnea.jobs.identify import identify as run

    run(load_model(robot), trajectory, output, tau=tau, friction=friction, ftip=ftip,
        columns=column_map(columns), rcond=rcond, report=report, threads=threads,
        ignore_extra=ignore_extra, options=table_choices())
