"""The ``rnea`` command group. Each command lives in its own module, imported on use."""

import os

# rnea calls no BLAS in a run that matters (numpy's matrix products here are 4x4), and
# OpenBLAS's idle worker threads spin on the cores the parser and the kernel need.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import contextlib
import gc
import importlib
import sys

import click

from rnea import __version__
from rnea.io.stdio import buffer_stdout

#: command name -> "module:attribute" inside rnea.cli. One line per command.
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
    "import-mjcf": "import_mjcf:import_mjcf",
    "import-dh": "import_dh:import_dh",
    "explain": "explain:explain",
    "plot": "plot:plot",
    "derive": "derive:derive",
    "stats": "stats:stats",
    "run": "run:run",
    "import-bag": "import_bag:import_bag",
    "derivatives": "derivatives:derivatives",
    "regressor": "regressor:regressor",
    "parameters": "parameters:parameters",
    "identify": "identify:identify",
    "validate": "validate:validate",
    "excite": "excite:excite",
    "bench": "bench:bench",
    "kinematics": "kinematics:kinematics",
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

    def resolve_command(self, ctx, args):
        """A mistyped command is a usage error (exit 2) that names the command meant."""
        name = args[0] if args else None
        if name is not None and not name.startswith("-") and name not in COMMANDS:
            from rnea.model.builtin import closest

            guess = closest(name, COMMANDS)
            ctx.fail(
                f"No such command '{name}'"
                + (
                    f": did you mean '{guess}'?"
                    if guess
                    else f" (commands: {', '.join(sorted(COMMANDS))})"
                )
            )
        return super().resolve_command(ctx, args)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rnea")
def cli():
    """Robot inverse dynamics by the recursive Newton–Euler algorithm.

    Conventions: twists (w, v), wrenches (m, f), frames {i} at link centres of mass,
    gravity as the base acceleration, F_tip applied by the end-effector, in {n+1}.
    """


def main():
    """The console script: runs the command, then leaves without Python's finalisation.

    Tearing down pyarrow (where it was loaded) at exit costs time after every output is
    committed and closed; a finished command has nothing left for it to do.
    """
    # The cyclic collector would run some hundred times while the big modules load; a run
    # makes little cyclic garbage, so it runs rarely.
    gc.set_threshold(100_000, 50, 100)
    buffer_stdout()
    try:
        cli(prog_name="rnea")
        code = 0
    except SystemExit as exc:
        code = exc.code
    if code is not None and not isinstance(code, int):
        print(code, file=sys.stderr)
        code = 1
    try:
        sys.stdout.flush()
    except (BrokenPipeError, ValueError):  # stdout closed by the reader: nothing to say
        pass
    except OSError as exc:  # a full disk behind stdout, say: still one line
        if not code:  # else the command has said it (what is left is what failed then)
            print(f"rnea: error: <stdout>: {exc.strerror or exc}", file=sys.stderr)
            code = 1
    with contextlib.suppress(OSError, ValueError):
        sys.stderr.flush()
    os._exit(code or 0)
