"""Options shared by the commands, and the one place where errors become one stderr line."""

from __future__ import annotations

import functools
import os
import sys
import warnings

import click

from rnea.errors import RneaError


def fail(message: str, code: int = 1):
    """Print ``rnea: error: message`` on stderr and exit with ``code``."""
    click.echo(f"rnea: error: {' '.join(str(message).split())}", err=True)
    sys.exit(code)


def _debug_requested(ctx) -> bool:
    while ctx is not None:
        if ctx.params.get("debug"):
            return True
        ctx = ctx.parent
    return os.environ.get("RNEA_DEBUG", "") not in ("", "0")


def handle_errors(f):
    """Turn user errors into one line and exit 1; --debug shows the traceback instead.

    A closed stdout (``rnea torques ... | head``) ends quietly; Ctrl-C exits 130. Output
    files are atomic (see rnea.tables), so neither leaves a partial file behind.
    """

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        ctx = click.get_current_context()
        try:
            with warnings.catch_warnings():
                # NaN or infinity let through (--allow-nan), or an overflow, shows in the
                # output table; numpy's "invalid value encountered" lines would only bury it.
                warnings.filterwarnings("ignore", r".* encountered in ", RuntimeWarning)
                return f(*args, **kwargs)
        except RneaError as exc:
            if _debug_requested(ctx):
                raise
            fail(str(exc))
        except BrokenPipeError:
            _quiet_broken_pipe()
        except KeyboardInterrupt:
            click.echo("rnea: interrupted", err=True)
            sys.exit(130)
        except MemoryError:
            if _debug_requested(ctx):
                raise
            fail("out of memory")
        except OSError as exc:
            # The system refused (disk full, permission denied while writing): still one line.
            if _debug_requested(ctx):
                raise
            place = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            fail(f"{place}{exc.strerror or exc}")

    return wrapper


def _quiet_broken_pipe():
    # Python would print a second BrokenPipeError when flushing stdout at exit.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    sys.exit(0)


def load_model(spec: str):
    from rnea import load_robot

    model = load_robot(spec)
    for w in model.warnings:
        click.echo(f"rnea: warning: {model.source}: {w}", err=True)
    return model


debug_option = click.option("--debug", "-v", "debug", is_flag=True,
                            help="Show the full traceback on errors (for bug reports).")
robot_argument = click.argument("robot", metavar="ROBOT")
trajectory_argument = click.argument("trajectory", metavar="TRAJ", default="-")
output_option = click.option("-o", "--output", default="-", metavar="FILE", show_default=True,
                             help="Output table (.csv, .csv.gz or .parquet); - for stdout.")
columns_option = click.option(
    "--columns", "-c", "columns", multiple=True, metavar="KEY=NAME",
    help="Map the file's column names: a template per group (q={joint}_pos, qd=vel_{i}, "
         "ftip=wrench_{c}), one column (q3=elbow), or the time column (t=stamp). Repeatable.")
ftip_option = click.option(
    "--ftip", nargs=6, type=float, default=None, metavar="MX MY MZ FX FY FZ",
    help="Constant wrench the end-effector applies to the environment, in {n+1} "
         "(used when the table has no ftip_* columns).")
precision_option = click.option(
    "--precision", type=click.IntRange(1, 17), default=None, metavar="N",
    help="Write N significant digits instead of the exact shortest round-trip form.")
allow_nan_option = click.option("--allow-nan", is_flag=True,
                                help="Let NaN and infinite input values through.")
threads_option = click.option("--threads", type=click.IntRange(min=1), default=None,
                              metavar="N", help="Threads for the kernel (default: all cores).")


ignore_extra_option = click.option(
    "--ignore-extra", is_flag=True,
    help="Read a table with columns for joints past the robot's (q7 for 6 joints), which is "
         "otherwise an error.")


def table_options(f):
    """The options of every table-in, table-out command."""
    for option in reversed((output_option, columns_option, precision_option, allow_nan_option,
                            threads_option, ignore_extra_option, debug_option)):
        f = option(f)
    return f


def column_map(columns):
    from rnea.columns import ColumnMap

    return ColumnMap.parse(columns)
