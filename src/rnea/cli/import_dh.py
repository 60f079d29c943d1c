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
@click.argument("table", metavar="FILE.yaml")
@click.option("--name", default=None, help="The robot's name (default: the file's).")
@description_output_option
@debug_option
@handle_errors
def import_dh(table, name, output, debug):
    """Write the robot of FILE.yaml, whose links are a `dh:` (standard Denavit–Hartenberg)
    or `mdh:` (modified, Craig) table, as the robot YAML it converts to: each link's M
    (the pose of {i}, DH frame i moved to the link's centre of mass, in {0} at q = 0), A
    (the joint's screw in {i}), mass and inertia, the tip {n+1} at the last DH frame (or
    `dh_tool` after it) and the motor terms as armature and friction. Every rnea command
    reads FILE.yaml as it is; this shows and keeps what it becomes.
    """
    from rnea.model.dh_import import description_text, imported_description

    words = ["rnea", "import-dh", table]
    if name is not None:
        words += ["--name", name]
    if output != "-":
        words += ["-o", output]
    d, warnings = imported_description(table, name=name, command=shlex.join(words))
    for w in warnings:
        click.echo(f"rnea: warning: {table}: {visible(in_flags(w))}", err=True)
    write_description(d, table, output, text=description_text(d))
