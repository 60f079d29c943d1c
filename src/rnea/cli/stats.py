"""``rnea stats``: motor sizing figures per joint of a torques table, against the limits."""

import sys

import click

from .options import (
    columns_option,
    debug_option,
    effort_scale_option,
    handle_errors,
    ignore_extra_option,
    urdf_options,
)

#: Exit status when a limit is exceeded and --check-limits is given.
LIMITS_EXCEEDED = 3
#: Interval lines printed on stderr per joint and kind (all of them go to --intervals).
SHOWN_INTERVALS = 10


@click.command()
@click.argument("table", metavar="TABLE", default="-")
@click.option(
    "--robot",
    "-r",
    default=None,
    metavar="ROBOT",
    help="Name the joints after ROBOT's and check its effort_limit and "
    "velocity_limit (a built-in name, or a YAML/URDF file; URDF <limit> is "
    "imported).",
)
@urdf_options
@click.option(
    "--trajectory",
    default=None,
    metavar="TRAJ",
    help="Take qd1..qdn (for the power and the velocity limits) from TRAJ, the "
    "input of `rnea torques`, row for row the same as TABLE.",
)
@click.option(
    "-o",
    "--output",
    default="-",
    metavar="FILE",
    show_default=True,
    help="Write the figures to FILE (.csv or .parquet) instead of printing them "
    "as aligned text on stdout.",
)
@click.option(
    "--intervals",
    default=None,
    metavar="FILE",
    help="Also write every interval over a limit to FILE (.csv or .parquet): "
    "joint, kind, limit, start, end, rows, peak, t_peak.",
)
@click.option(
    "--contact-figures",
    default=None,
    metavar="FILE",
    help="A table with contact wrenches (rnea torques --contact): also write the "
    "per-contact figures to FILE (.csv or .parquet): contact, peak_force, t_peak, "
    "rms_force, peak_fx, peak_fy, peak_fz, peak_moment, in_contact (printed after the "
    "joints' without -o).",
)
@click.option(
    "--check-limits",
    is_flag=True,
    help=f"Exit with status {LIMITS_EXCEEDED} when a limit is exceeded (the "
    "outputs are written first), for a CI job to gate on.",
)
@click.option(
    "--allow-nan",
    is_flag=True,
    help="Read NaN and infinite values and leave them out of the figures (their "
    "count on stderr), instead of refusing the table.",
)
@effort_scale_option
@ignore_extra_option
@columns_option
@debug_option
@handle_errors
def stats(
    table,
    robot,
    trajectory,
    output,
    intervals,
    contact_figures,
    check_limits,
    allow_nan,
    effort_scale,
    debug,
    options,
):
    """Peak, RMS and mean |torque| per joint of TABLE, with power and limit margins.

    TABLE is the output of `rnea torques` (tau1..taun, or tau_<joint>; t), - for stdin. One
    row per joint: joint, peak_abs, t_peak, rms, mean_abs; with qd (in TABLE or from
    --trajectory) peak_power, rms_power (|tau qd|, W); with --robot limits effort_limit,
    effort_margin (limit - peak_abs) and, with qd, velocity_limit, velocity_margin. Every
    interval over a limit is a line on stderr (the first 10 per joint and kind).
    A log of measured efforts (motor currents): --effort-scale robot (the robot's
    transmissions) or the scales, and the figures are of the joint torques.
    """
    from rnea.errors import visible
    from rnea.io.outputs import check_distinct_paths
    from rnea.jobs import stats as job

    from .options import fail, load_model

    model = load_model(robot, options) if robot is not None else None
    outs = [p for p in (output, intervals, contact_figures) if p not in (None, "-")]
    check_distinct_paths([p for p in (table, trajectory, robot) if p], outs)
    if intervals == "-":
        fail("--intervals needs a file name")
    if contact_figures == "-":
        fail("--contact-figures needs a file name")
    result = job.stats(
        table,
        model=model,
        trajectory=trajectory,
        columns=options.columns,
        allow_nonfinite=allow_nan,
        ignore_extra=options.ignore_extra,
        effort_scale=effort_scale,
    )
    if check_limits and not result.checked:
        fail(
            "--check-limits: no limit to check ("
            + (
                "give --robot ROBOT with effort or velocity limits"
                if model is None
                else f"{model.name} has no effort or velocity limits (a URDF's <limit> gives them)"
                if not model.has_limits
                else f"{model.name} has velocity limits only, and TABLE has no qd columns: give "
                "--trajectory"
            )
            + ")"
        )
    if result.note:
        click.echo(visible(f"rnea: note: {result.note}"), err=True)
    if result.skipped:
        click.echo(
            visible(
                f"rnea: warning: {table}: {result.skipped} non-finite value(s) left "
                "out of the figures (--allow-nan)"
            ),
            err=True,
        )
    files = [] if output == "-" else [(output, result.columns)]
    if intervals is not None:
        files.append((intervals, job.intervals_columns(result.intervals)))
    if contact_figures is not None:
        if result.contacts is None:
            fail(
                f"--contact-figures: {table} has no contact wrench columns "
                "(NAME_fx NAME_fy NAME_fz)"
            )
        files.append((contact_figures, result.contacts))
    job.write_tables(files)
    if output == "-":
        click.echo(result.text(), nl=False)
    shown = {}
    unit = dict(zip(result.columns["joint"], result.units))
    for iv in result.intervals:
        key = (iv.joint, iv.kind)
        shown[key] = shown.get(key, 0) + 1
        if shown[key] <= SHOWN_INTERVALS:
            click.echo(
                f"rnea: limit: {job.interval_line(iv, result.time, unit[iv.joint])}", err=True
            )
    for (joint, kind), count in shown.items():
        if count > SHOWN_INTERVALS:
            click.echo(
                f"rnea: limit: joint {joint}: {count - SHOWN_INTERVALS} more "
                f"intervals over its {kind} limit"
                + ("" if intervals else " (--intervals FILE lists them all)"),
                err=True,
            )
    if result.exceeded:
        joints = len({iv.joint for iv in result.intervals})
        click.echo(
            f"rnea: {len(result.intervals)} interval(s) over a limit on {joints} joint(s)", err=True
        )
        if check_limits:
            sys.exit(LIMITS_EXCEEDED)
