"""``rnea run``: one command with every option from a YAML job file (see rnea.jobs.jobfile)."""

import click

from .options import debug_option, handle_errors


def _param(p: click.Parameter):
    """A click parameter as the job file sees it (:class:`rnea.jobs.jobfile.Param`)."""
    from rnea.jobs.jobfile import PATH_PARAMS, Param

    option = isinstance(p, click.Option)
    default = p.default
    if callable(default):
        default = default()
    if isinstance(default, tuple):
        default = list(default)
    if not isinstance(default, (str, int, float, list, type(None))):
        default = None  # click's "unset"
    if default is None and ((option and p.multiple) or p.nargs == -1):
        default = []
    flag = option and bool(getattr(p, "is_bool_flag", False))  # click >= 8.2 leaves
    # flag_value unset until parsing, so the flag's own attribute decides
    return Param(
        name=p.name,
        opts=tuple(p.opts),
        argument=not option,
        nargs=p.nargs,
        multiple=option and p.multiple,
        flag=flag,
        secondary=(p.secondary_opts[0] if option and p.secondary_opts else None),
        path=isinstance(p.type, (click.Path, click.File)) or p.name in PATH_PARAMS,
        default=default,
        optional_value=option and not p.is_flag and getattr(p, "_flag_needs_value", False),
    )


@click.command()
@click.argument("job", metavar="JOB.yaml")
@click.option(
    "--record",
    default=None,
    metavar="FILE",
    help="Write the resolved job to FILE (default: beside the output, named after "
    "it: out/torques.csv -> out/torques.job.yaml; with only --out-dir, there, "
    "named after the job file; with output to stdout, none).",
)
@click.option(
    "--dry-run",
    is_flag=True,
    help="Print the command line the job runs and its resolved job; run nothing.",
)
@debug_option
@click.pass_context
@handle_errors
def run(ctx, job, record, dry_run, debug):
    """Run the command of JOB.yaml with every option from it; keep the resolved job.

    JOB.yaml holds `command` (torques, mass-matrix, stats, ...), `robot`, `input` (or
    `inputs`), `output` (or `out_dir`) and any other option of that command by its long
    name, with - or _ (`derive_window: 0.05s`, `columns: {q: "{joint}_pos"}`, `loads:
    [grf=foot]`, `derive: true`). Relative paths are relative to JOB.yaml's directory.
    After a successful run the resolved job (every option with its default, the rnea
    version, each input file's size and modification time) is written beside the output
    as NAME.job.yaml; `rnea run NAME.job.yaml` repeats the run (and names any input that
    has changed since).
    """
    import os
    import shlex

    from rnea import __version__
    from rnea.errors import visible
    from rnea.io.outputs import OutputSet, check_distinct_paths, note_input
    from rnea.jobs import jobfile

    from .main import COMMANDS

    spec = jobfile.read_job(job, [c for c in COMMANDS if c != "run"])
    command = ctx.parent.command.get_command(ctx, spec.command) if ctx.parent else None
    if command is None:  # run outside the group (tests): the group's own lookup
        from .main import cli

        command = cli.get_command(ctx, spec.command)
    params = [_param(p) for p in command.params]
    plan = jobfile.plan(spec, params)
    dest = jobfile.record_path(plan, spec, record)
    # The job file is an input of the run: no output may replace it, but its record may
    # (a resolved job run again refreshes itself).
    own = dest is not None and _same(dest, spec.source)
    check_distinct_paths(
        [i for i in plan.inputs if i != spec.source] + ([] if own else [spec.source]), plan.outputs
    )
    if dest is not None:
        check_distinct_paths(
            [i for i in _batch_inputs(plan.inputs) if not own or i != spec.source],
            [*plan.outputs, dest],
        )
    if not own:
        note_input(spec.source)  # for the outputs named as the command runs (--out-dir)
    for line in jobfile.changed_inputs(spec, plan):
        click.echo(visible(f"rnea: warning: {line}"), err=True)
    if dry_run:
        click.echo(shlex.join(["rnea", spec.command, *plan.argv]))
        click.echo(jobfile.resolved_text(spec, plan, dest or "job.yaml", __version__), nl=False)
        return
    if dest is not None:
        _check_record_directory(dest, plan)
    # The record describes the inputs as the run read them.
    text = jobfile.resolved_text(spec, plan, dest, __version__) if dest else None
    try:
        sub = command.make_context(spec.command, list(plan.argv), parent=ctx)
    except click.UsageError as exc:
        key = exc.param.name if getattr(exc, "param", None) is not None else None
        from rnea.errors import RneaError

        raise RneaError(
            f"rnea {spec.command}: {exc.format_message()}", spec.source, _key_line(spec, plan, key)
        ) from None
    code = 0
    # One commit for the command's outputs and the record. The record's destination is
    # staged (checked, its temporary file made) before the command runs, unless its
    # directory is one the command makes (--out-dir).
    with OutputSet() as outputs:
        early = text is not None and os.path.isdir(os.path.dirname(os.path.abspath(dest)))
        staged = outputs.path(dest) if early else None
        try:
            with sub:
                command.invoke(sub)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            # Exit 3 (stats --check-limits) has written its outputs: record them too.
            if code not in (0, 3):
                raise
        if text is not None:
            with open(staged or outputs.path(dest), "w", encoding="utf-8") as f:
                f.write(text)
    if text is None and "output" in plan.values:
        click.echo(
            "rnea: note: the output went to stdout or a device: no resolved job "
            "written (--record FILE writes one)",
            err=True,
        )
    if code:
        ctx.exit(code)


def _batch_inputs(inputs) -> list:
    """``inputs`` and the table files a batch reads from those that are directories: the
    record may replace none of them."""
    import os

    from rnea.io.reader import is_bag
    from rnea.jobs.plan import walk_directory

    out = list(inputs)
    for item in inputs:
        if isinstance(item, str) and os.path.isdir(item) and not is_bag(item):
            out += [os.path.join(item, rel) for rel in walk_directory(item, set())]
    return out


def _check_record_directory(dest, plan):
    """The record's directory exists, or is the --out-dir the command makes: a batch
    commits each file as it is done, so a record that cannot go in place must be refused
    before the command runs."""
    import os

    from rnea.errors import RneaError
    from rnea.io.reader import shown

    directory = os.path.dirname(os.path.abspath(dest))
    made = plan.values.get("out_dir")
    if os.path.isdir(directory) or (isinstance(made, str) and os.path.abspath(made) == directory):
        return
    raise RneaError(f"output directory does not exist: {shown(directory)}", dest)


def _same(a, b) -> bool:
    import os

    return os.path.abspath(a) == os.path.abspath(b)


def _key_line(spec, plan, name):
    if name is None:
        return None
    for key in spec.values:
        if key.replace("-", "_") == name or (
            name in ("trajectory", "table") and key in ("input", "inputs")
        ):
            return spec.where(key)
    return None
