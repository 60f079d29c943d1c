"""``rnea import-dh``: a robot YAML given by a DH table, written as M_i, A_i and inertias."""

import shlex

import click

from rnea.errors import visible

from .options import (
    debug_option,
    description_output_option,
    handle_errors,
    in_flags,
    write_description,
)


@click.command("import-dh")
@click.argument("table", metavar="FILE")
@click.option(
    "--modified",
    is_flag=True,
    help="A CSV table's rows are modified DH (Craig's; default: standard DH).",
)
@click.option(
    "--degrees",
    is_flag=True,
    help="A CSV table's alpha, theta and revolute qlim_lower/qlim_upper are in degrees.",
)
@click.option("--name", default=None, help="The robot's name (default: the file's).")
@description_output_option
@debug_option
@handle_errors
def import_dh(table, modified, degrees, name, output, debug):
    """Write the robot of FILE as the robot YAML it converts to. FILE is a robot YAML whose
    links are a `dh:` (standard Denavit–Hartenberg) or `mdh:` (modified, Craig) table
    (every rnea command reads it as it is; this shows and keeps what it becomes), or a CSV
    table (FILE.csv), a header line and one line per joint, columns a, alpha, d, theta,
    type (R or P), mass, com_x..com_z, Ixx, Iyy, Izz (and Ixy, Iyz, Ixz), Jm, G, B, Tc (or
    Tc_pos, Tc_neg), qlim_lower, qlim_upper, name, joint: the keys of a `dh:` row.

    Each link is written with M (the pose of {i}, DH frame i moved to the link's centre of
    mass, in {0} at q = 0), A (the joint's screw in {i}), mass and inertia; the tip {n+1}
    is the last DH frame (or `dh_tool` after it), the motor terms armature and friction.
    """
    from rnea.model.dh_import import description_text, imported_description

    words = ["rnea", "import-dh", table]
    words += ["--modified"] * modified + ["--degrees"] * degrees
    if name is not None:
        words += ["--name", name]
    if output != "-":
        words += ["-o", output]
    d, warnings = imported_description(
        table,
        name=name,
        command=shlex.join(words),
        modified=True if modified else None,
        degrees=degrees,
    )
    for w in warnings:
        click.echo(f"rnea: warning: {table}: {visible(in_flags(w))}", err=True)
    write_description(d, table, output, text=description_text(d))
