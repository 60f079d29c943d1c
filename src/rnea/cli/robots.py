"""``rnea robots``: the built-in robots."""

import click

from .options import debug_option, handle_errors


@click.group(invoke_without_command=True)
@debug_option
@click.pass_context
@handle_errors
def robots(ctx, debug):
    """List the built-in robots (`rnea robots show NAME` prints one)."""
    if ctx.invoked_subcommand is not None:
        return
    from rnea import load_robot
    from rnea.model import builtin_names

    for name in builtin_names():
        model = load_robot(name)
        kinds = "".join({"revolute": "R", "prismatic": "P", "helical": "H"}[k] for k in model.kinds)
        summary = model.description.strip().splitlines()[0] if model.description else ""
        click.echo(f"{name:<18} {model.n} joints ({kinds})  {summary}")


@robots.command()
@click.argument("name")
@debug_option
@handle_errors
def show(name, debug):
    """Print the YAML description of the built-in robot NAME."""
    from rnea.model import builtin_path

    click.echo(builtin_path(name).read_text(encoding="utf-8"), nl=False)


@robots.command()
@click.argument("name")
@debug_option
@handle_errors
def path(name, debug):
    """Print the path of the built-in robot NAME's YAML file."""
    from rnea.model import builtin_path

    click.echo(str(builtin_path(name)))
