"""``rnea import-urdf``: a URDF's serial chain as an rnea robot description (YAML)."""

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


@click.command("import-urdf")
@click.argument("urdf", metavar="FILE.urdf")
@click.option("--base", default=None, metavar="LINK", help="Base link {0} (default: the root).")
@click.option(
    "--tip",
    default=None,
    metavar="LINK",
    help="Tip link, the frame {n+1} is fixed to it (default: the child of the last "
    "movable joint in Pinocchio's order: for a chain, its last joint).",
)
@click.option(
    "--lock",
    multiple=True,
    is_flag=False,
    flag_value="*",
    default=(),
    metavar="JOINT",
    help="Hold JOINT at 0 (a mimic joint at its offset) and lump what it carries into "
    "the link it hangs from; repeatable. --lock mimic holds every mimic joint "
    "and the joints they mimic. A bare --lock holds every joint off the "
    "chain base -> tip (fingers, ...): the robot is that chain.",
)
@click.option("--lock-off-chain", is_flag=True, help="The same as a bare --lock.")
@click.option(
    "--floating",
    is_flag=True,
    help="The root link is a free base {b} (base: floating): its URDF frame, its "
    "inertia with the links fixed to it merged.",
)
@click.option("--name", default=None, help="The robot's name (default: the URDF's).")
@description_output_option
@debug_option
@handle_errors
def import_urdf(urdf, base, tip, lock, lock_off_chain, floating, name, output, debug):
    """Write FILE.urdf as a robot YAML that `rnea torques` loads: every movable joint below
    the base becomes a link of the tree, in Pinocchio's joint order (depth first, siblings by
    joint name).

    Fixed joints are merged, each {i} sits at the centre of mass of its merged link with the
    URDF link frame's axes, and the URDF joint names are kept (usable in --columns templates);
    the merged links are kept as named frames (``frames``: a --load may act at one). A
    joint's <dynamics damping friction> become its viscous and coulomb friction. --lock
    mimic holds every mimic joint and the joints they mimic.
    """
    from rnea.model.urdf import import_urdf_file_with_warnings, imported_model

    words = ["rnea", "import-urdf", urdf]
    for flag, value in (("--base", base), ("--tip", tip), ("--name", name)):
        if value is not None:
            words += [flag, value]
    names = [v for v in lock if v != "*"]
    for v in names:
        words += ["--lock", v]
    off_chain = lock_off_chain or "*" in lock
    if off_chain:
        words.append("--lock")
    if floating:
        words.append("--floating")
    if output != "-":
        words += ["-o", output]
    lock = (True if not names else ("*", *names)) if off_chain else tuple(names)
    d, warnings = import_urdf_file_with_warnings(
        urdf, base=base, tip=tip, lock=lock, name=name, command=shlex.join(words), floating=floating
    )
    # Loaded once as written: its errors and warnings name the URDF's joints and links.
    for w in imported_model(d, warnings, urdf).warnings:
        click.echo(f"rnea: warning: {urdf}: {visible(in_flags(w))}", err=True)
    write_description(d, urdf, output)
