"""``rnea check``: validate a robot description and summarise it."""

import click

from .options import (
    debug_option,
    fail,
    handle_errors,
    in_flags,
    robot_argument,
)


@click.command()
@robot_argument
@click.option("--strict", is_flag=True, help="Treat warnings as errors (exit status 1).")
@debug_option
@handle_errors
def check(robot, strict, debug, options):
    """Validate ROBOT (a built-in name or a YAML/URDF file) and print a short summary:
    its joints and their kinds, the total mass and any warnings.

    The exit status is 0 for a valid robot and 1 for an invalid one (with one line on
    stderr naming the file and the place), or with --strict for a robot with warnings.
    """
    from rnea import load_robot
    from rnea.jobs.check import summary
    from rnea.model.dh_import import conversion_lines, read_table

    model = options.robot.edit(load_robot(robot, **options.robot.urdf))
    lines = summary(model)
    table = read_table(robot)  # a YAML given by a DH table: what it became, after the title
    if table is not None:
        lines[1:1] = conversion_lines(model, table[1], len(table[0][table[1]]))
    for line in lines:
        click.echo(in_flags(line))
    if strict and model.warnings:
        fail(
            f"{robot}: {len(model.warnings)} warning{'s' if len(model.warnings) > 1 else ''} "
            "(--strict)"
        )
