"""``rnea parameters``: a robot's inertial parameter vector pi, as a one-row table."""

import click

from .options import (
    FRICTION_HELP,
    debug_option,
    friction_option,
    handle_errors,
    load_model,
    output_option,
    precision_option,
    robot_argument,
)


@click.command()
@robot_argument
@friction_option(
    "Also the joint terms {i}_armature, {i}_viscous, {i}_coulomb (or those "
    "of TERMS), after the links' (the order of `rnea regressor --friction`). " + FRICTION_HELP
)
@output_option
@precision_option
@debug_option
@handle_errors
def parameters(
    robot,
    friction,
    output,
    debug,
    options,
):
    """The parameters pi of ROBOT, in the order of `rnea regressor`'s columns.

    Columns {j}_{p} (3_mcx) for link j and p in m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz,
    Izz: the mass (kg), the first moment m c (kg m) and the rotational inertia about the
    origin of link frame {j}, in {j}'s axes (kg m^2).
    """
    from rnea.jobs.identify import parameters_table

    parameters_table(
        load_model(robot, options), output, friction=friction, precision=options.precision
    )
