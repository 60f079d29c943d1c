"""``rnea import-mjcf``: a MuJoCo MJCF model as an rnea robot description (YAML)."""

import click

from .options import (
    debug_option,
    description_output_option,
    handle_errors,
    in_flags,
    write_description,
)


@click.command("import-mjcf")
@click.argument("mjcf", metavar="FILE.xml")
@click.option("--name", default=None, help="The robot's name (default: the model's).")
@description_output_option
@debug_option
@handle_errors
def import_mjcf(mjcf, name, output, debug):
    """Write FILE.xml (a <mujoco> model, compiled by the mujoco package) as a robot YAML:
    hinge and slide joints become links (several in one body: a chain of massless links
    but the last), a free root joint a floating base; q counts from qpos0 (the joints'
    reference), armature and damping are kept. Springs and friction loss are left out,
    with a warning; ball joints, tendons and equality constraints are errors.
    """
    from rnea.errors import visible
    from rnea.model.mjcf import import_mjcf as run
    from rnea.model.urdf import imported_model

    d, warnings = run(mjcf, name=name)
    # Loaded once as written: its errors and warnings name the MJCF's joints and bodies.
    for w in imported_model(d, warnings, mjcf, "body").warnings:
        click.echo(f"rnea: warning: {mjcf}: {visible(in_flags(w))}", err=True)
    write_description(d, mjcf, output)
