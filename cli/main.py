"""The ``rnea`` command group. Each command lives in its own module."""

import click

from rnea import __version__

from .robots import robots
from .torques import torques


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rnea")
def cli():
    """Robot inverse dynamics by the recursive Newton–Euler algorithm.

    Conventions: twists (w, v), wrenches (m, f), frames {i} at link centres of mass,
    gravity as the base acceleration, F_tip applied by the end-effector, in {n+1}.
    """


cli.add_command(torques)
cli.add_command(robots)


def main():
    cli(prog_name="rnea")
