"""``rnea bench``: the speed of a robot's dynamics on this machine."""

import click

from .options import debug_option, handle_errors, load_model, robot_argument


@click.command()
@robot_argument
@click.option(
    "--rows",
    type=click.IntRange(min=1),
    default=100_000,
    show_default=True,
    metavar="N",
    help="Rows per call of each computation (fewer for M and the derivatives when "
    "their output would pass 256 MB), and rows of the end-to-end files.",
)
@click.option(
    "--threads",
    type=click.IntRange(min=1),
    default=None,
    metavar="N",
    help="The thread count measured besides one thread (default: one per core).",
)
@click.option(
    "--seconds",
    type=click.FloatRange(min=0, min_open=True),
    default=1.0,
    show_default=True,
    metavar="S",
    help="Time budget of each figure: its calls repeat within S seconds, the best is reported.",
)
@debug_option
@handle_errors
def bench(robot, rows, threads, seconds, debug, options):
    """Rows per second of ROBOT's dynamics on this machine, to size a batch job.

    Times inverse dynamics, the mass matrix M(q), forward dynamics and the derivatives of
    inverse dynamics on random rows, at one thread and at --threads, then `rnea torques` end
    to end, CSV to CSV and Parquet to Parquet (MB/s of input), on files of random rows in a
    temporary directory that is removed afterwards. Prints a table on stdout; what it was
    measured on (cores, load average) on stderr. A robot with mimic or ball joints is
    measured on its coordinates (the rows a trajectory of it holds).
    """
    import sys

    from rnea.io.progress import Progress
    from rnea.jobs import bench as job

    model = load_model(robot, options)
    click.echo(f"rnea: note: measuring {job.machine_line(model)}", err=True)
    with Progress("rnea bench") as bar:
        figures = job.bench(model, rows=rows, threads=threads, seconds=seconds, progress=bar.update)
    sys.stdout.write(job.format_table(figures))
