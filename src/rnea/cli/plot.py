"""``rnea plot``: a subplot per column of a table, against its time column."""

import click

from .options import (
    columns_option,
    debug_option,
    handle_errors,
    load_model,
    urdf_options,
)


@click.command()
@click.argument("table", metavar="FILE")
@click.option(
    "-o",
    "--output",
    required=True,
    metavar="FILE.png",
    help="The picture to write (.png, .pdf or .svg).",
)
@click.option(
    "--links",
    "-l",
    metavar="1,2",
    default=None,
    help="Only these links/joints (the number in V2_wx, tau2, q2).",
)
@click.option(
    "--quantities",
    "-q",
    metavar="NAMES",
    default=None,
    help="Only these quantities or components, comma-separated: tau, q, qd, V, "
    "Vdot, F, T, or wz, fy, px, or both as V_wz.",
)
@click.option(
    "--select",
    "-s",
    metavar="COLUMNS",
    default=None,
    help="Only these columns, by exact name, comma-separated.",
)
@click.option(
    "--robot",
    metavar="ROBOT",
    default=None,
    help="The robot, to label joint columns in rad or m, N m or N by joint kind.",
)
@urdf_options
@click.option("--title", default=None, help="Figure title (default: the file name).")
@click.option("--dpi", type=click.IntRange(30, 600), default=100, show_default=True)
@click.option(
    "--x",
    "x",
    default=None,
    metavar="COLUMN",
    help="Plot against COLUMN (default: the time column t or time, or the one "
    "-c t=NAME names; else the row number).",
)
@columns_option
@debug_option
@handle_errors
def plot(
    table,
    output,
    links,
    quantities,
    select,
    robot,
    title,
    dpi,
    x,
    debug,
    options,
):
    """Plot every column of FILE (torques, a trajectory, or a --dump-dir table) against
    its time column t or time (or -c t=NAME, or --x COLUMN; else the row number), one
    subplot per column.

    Columns named like V2_wx, F1_fy or tau3 are laid out one row per link or joint and one
    column per quantity, each titled with its unit.
    """
    from rnea.explain.plot import plot_table
    from rnea.io.outputs import check_distinct_paths

    check_distinct_paths([p for p in (table, robot) if p], [output])
    kinds = None
    if robot:
        from rnea.io.columns import user_joints

        # Per joint column index i: the independent joints' kinds (a ball counts as one).
        model = load_model(robot, options)
        kinds = tuple(model.kinds[j[3]] for j in user_joints(model))
    fig = plot_table(
        table,
        output,
        links=links,
        quantities=quantities,
        select=select,
        title=title,
        kinds=kinds,
        dpi=dpi,
        x=x,
        columns=options.columns,
    )
    click.echo(f"rnea: wrote {output} ({len(fig.axes)} plots)", err=True)
