"""The ``rnea`` command group. Each command lives in its own module, imported on use."""

import importlib

import click

from rnea import __version__

#: command name -> "module:attribute" inside rnea_cli. One line per command.
COMMANDS = {
    "torques": "torques:torques",
    "robots": "robots:robots",
    "mass-matrix": "mass_matrix:mass_matrix",
    "gravity": "gravity:gravity",
    "bias": "bias:bias",
    "tip-forces": "tip_forces:tip_forces",
    "forward": "forward:forward",
    "simulate": "simulate:simulate",
    "check": "check:check",
    "import-urdf": "import_urdf:import_urdf",
    "explain": "explain:explain",
    "plot": "plot:plot",
    "derive": "derive:derive",
}


class LazyGroup(click.Group):
    """Imports a command's module only when that command runs (keeps start-up short)."""

    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        target = COMMANDS.get(name)
        if target is None:
            return None
        module, attr = target.split(":")
        return getattr(importlib.import_module(f"{__package__}.{module}"), attr)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rnea")
def cli():
    """Robot inverse dynamics by the recursive Newton–Euler algorithm.

    Conventions: twists (w, v), wrenches (m, f), frames {i} at link centres of mass,
    gravity as the base acceleration, F_tip applied by the end-effector, in {n+1}.
    """


def main():
    cli(prog_name="rnea")
