"""``rnea import-urdf``: a URDF's serial chain as an rnea robot description (YAML)."""

import shlex

import click

from .options import debug_option, handle_errors


@click.command("import-urdf")
@click.argument("urdf", metavar="FILE.urdf")
@click.option("--base", default=None, metavar="LINK", help="Base link {0} (default: the root).")
@click.option("--tip", default=None, metavar="LINK",
              help="Tip link, the frame {n+1} (default: the child of the last movable joint, "
                   "when the movable joints end in one link).")
@click.option("--lock", is_flag=True,
              help="Hold movable joints off the chain (fingers, ...) at 0 and lump what they "
                   "carry into the link they hang from.")
@click.option("--name", default=None, help="The robot's name (default: the URDF's).")
@click.option("-o", "--output", default="-", metavar="FILE", show_default=True,
              help="YAML file to write; - for stdout.")
@debug_option
@handle_errors
def import_urdf(urdf, base, tip, lock, name, output, debug):
    """Write the chain base -> tip of FILE.urdf as a robot YAML that `rnea torques` loads.

    Fixed joints are merged, each {i} sits at the centre of mass of its merged link with the
    URDF link frame's axes, and the URDF joint names are kept (usable in --columns templates).
    """
    from rnea.io.outputs import atomic_path, check_distinct_paths
    from rnea.model import parse_yaml
    from rnea.model.urdf import import_urdf_file
    from rnea.model.yaml_writer import to_yaml

    words = ["rnea", "import-urdf", urdf]
    for flag, value in (("--base", base), ("--tip", tip), ("--name", name)):
        if value is not None:
            words += [flag, value]
    if lock:
        words.append("--lock")
    if output != "-":
        words += ["-o", output]
    d = import_urdf_file(urdf, base=base, tip=tip, lock=lock, name=name,
                         command=shlex.join(words))
    text = to_yaml(d)
    parse_yaml(text, urdf)    # what we write must load as is
    if output == "-":
        click.echo(text, nl=False)
        return
    check_distinct_paths([urdf], [output])
    with atomic_path(output) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
