"""Job files (``rnea run job.yaml``): one command with every option, from a YAML file.

A job file is a mapping: ``command`` (a command's name, such as ``torques``), and every
argument and option of that command by its name, with ``-`` or ``_`` (``derive_window`` or
``derive-window``, ``load`` or ``loads``); the data argument is also ``input`` (one) or
``inputs`` (a list)::

    command: torques
    robot: ur5.urdf                 # a file (relative to this file) or a built-in name
    input: logs/run1.csv
    output: out/torques.csv
    columns: {q: "{joint}_pos", t: stamp}   # or a list of KEY=NAME
    derive: true
    derive_window: 0.05s
    loads: [grf=foot]

Values: ``true``/``false`` for flags, a list for a repeatable option (a mapping becomes
``KEY=VALUE`` items), a list of numbers for an option of several values (``ftip``) or,
joined with commas, for a one-value option (``q0: [0.1, 0.2]``); ``null`` is the default.
Relative paths are relative to the job file's directory.

This module knows the command's parameters only as :class:`Param` records (the command
line turns its click commands into them), so a new option of a command is a key of its
job files at once. The *resolved job* (:func:`resolved_text`) is the same mapping with every
parameter at its value or default, paths relative to where it is written, the rnea version
and each input file's size and modification time (``files``): written beside the outputs,
it runs again with ``rnea run`` and gives the same outputs; a changed input is then named
on stderr.
"""

from __future__ import annotations

import datetime
import difflib
import os
from dataclasses import dataclass, field

from ..errors import RneaError

#: Keys of a job file that are not a command's parameters.
JOB_KEYS = ("command", "rnea", "files")
#: Keys of the ``rnea`` mapping of a resolved job (written there; informational).
RNEA_KEYS = ("version", "job")
#: Aliases of the data argument (the command's argument that is not ``robot``).
INPUT_KEYS = ("input", "inputs")
#: Parameters whose values name files or directories, besides those of type click.Path.
PATH_PARAMS = frozenset(
    {
        "robot",
        "trajectory",
        "table",
        "torques",
        "urdf",
        "mjcf",
        "bag",
        "output",
        "out_dir",
        "dump_dir",
        "intervals",
        "record",
    }
)
#: Of those, the ones a command writes.
OUTPUT_PARAMS = frozenset({"output", "out_dir", "dump_dir", "intervals"})
#: Largest job file, bytes.
MAX_JOB_BYTES = 1 << 20


@dataclass(frozen=True)
class Param:
    """One parameter of a command, as a job file needs it.

    ``name``: the Python name (``derive_window``); ``opts``: its option strings
    (``--derive-window``; empty for an argument); ``argument``: a positional argument;
    ``nargs``: values per use (-1: any number, for an argument); ``multiple``: a repeatable
    option; ``flag``: a boolean flag (``secondary``: its ``--no-`` form, if any);
    ``path``: names a file or directory; ``default``: the value when not given.
    """

    name: str
    opts: tuple = ()
    argument: bool = False
    nargs: int = 1
    multiple: bool = False
    flag: bool = False
    secondary: str | None = None
    path: bool = False
    default: object = None
    optional_value: bool = False  # an option that may be given bare (``--lock``)

    @property
    def long(self) -> str:
        longs = [o for o in self.opts if o.startswith("--")]
        return longs[0] if longs else self.opts[0]

    def keys(self) -> set:
        out = {self.name}
        out |= {o.lstrip("-").replace("-", "_") for o in self.opts if o.startswith("--")}
        return out


@dataclass
class Job:
    """A job file read: ``values`` (parameter name -> value as written), ``lines`` (key ->
    its line, 1-based), ``source`` (the file's name as given), ``dir`` (its directory)."""

    source: str
    command: str
    values: dict = field(default_factory=dict)
    lines: dict = field(default_factory=dict)
    dir: str = ""
    files: dict = field(default_factory=dict)

    def where(self, key) -> str | None:
        line = self.lines.get(key)
        return f"line {line}" if line else None


def read_job(path: str, commands) -> Job:
    """The job file at ``path`` (``commands``: the names of the commands it may run), as a
    :class:`Job` whose ``values`` are keyed as written (see :func:`plan`)."""
    source = str(path)
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_JOB_BYTES + 1)
    except OSError as exc:
        raise RneaError(f"cannot read: {exc.strerror or exc}", source) from None
    if len(raw) > MAX_JOB_BYTES:
        raise RneaError(f"the job file is larger than {MAX_JOB_BYTES >> 20} MiB", source)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RneaError(
            f"cannot read as UTF-8 ({exc.reason} at byte {exc.start})", source
        ) from None
    data, lines = _load(text, source)
    if not isinstance(data, dict):
        raise RneaError("expected a mapping with a 'command' key and the command's options", source)
    for key in data:
        if not isinstance(key, str):
            raise RneaError(f"a key must be a name, got {key!r}", source, None)
    command = data.get("command")
    if command is None:
        raise RneaError(f"missing 'command': one of {', '.join(sorted(commands))}", source)
    if not isinstance(command, str) or command not in commands:
        close = difflib.get_close_matches(str(command), sorted(commands), n=1, cutoff=0.5)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise RneaError(
            f"unknown command '{command}'{hint}; expected one of: {', '.join(sorted(commands))}",
            source,
            f"line {lines['command']}" if "command" in lines else None,
        )
    if command == "run":
        raise RneaError(
            "a job file cannot run another job file", source, f"line {lines['command']}"
        )
    job = Job(source, command, dict(data), lines, os.path.dirname(source))
    rnea = data.get("rnea")
    if rnea is not None:
        if not isinstance(rnea, dict):
            raise RneaError("expected a mapping (version, job)", source, job.where("rnea"))
        for key in rnea:
            if key not in RNEA_KEYS:
                raise RneaError(_unknown(str(key), RNEA_KEYS), source, job.where("rnea"))
    files = data.get("files")
    if files is not None and not isinstance(files, dict):
        raise RneaError("expected a mapping of file: {size, mtime}", source, job.where("files"))
    job.files = files or {}
    return job


def _load(text: str, source: str):
    """(data, {top-level key: line}) of the YAML ``text``, by the robot files' strict
    loader (no duplicate keys, no aliases, bounded nesting)."""
    import yaml

    from ..model.model import load_yaml_data, strict_safe_loader

    data = load_yaml_data(text, source)
    lines = {}
    loader = strict_safe_loader()(text)
    try:
        node = loader.get_single_node()
    finally:
        loader.dispose()
    if isinstance(node, yaml.MappingNode):
        for key, _ in node.value:
            if isinstance(key, yaml.ScalarNode):
                lines.setdefault(key.value, key.start_mark.line + 1)
    return data, lines


def _unknown(key: str, allowed) -> str:
    close = difflib.get_close_matches(key.replace("-", "_"), sorted(allowed), n=1, cutoff=0.6)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown key '{key}'{hint}; expected one of: {', '.join(sorted(allowed))}"


@dataclass
class Plan:
    """What :func:`plan` makes of a job: the command line ``argv`` (after the command's
    name), ``values`` (parameter name -> value, paths resolved, every parameter),
    ``given`` (the names set in the job), ``inputs`` and ``outputs`` (path values)."""

    argv: list
    values: dict
    given: set
    inputs: list
    outputs: list
    params: list


def _data_argument(params) -> Param | None:
    args = [p for p in params if p.argument and p.name != "robot"]
    return args[0] if len(args) == 1 else None


def plan(job: Job, params: list) -> Plan:
    """Map ``job``'s keys onto the command's ``params`` (:class:`Param`); unknown keys are
    errors naming their line, with the closest key. Paths are made relative to the
    current directory from the job file's."""
    by_key = {}
    for p in params:
        for k in p.keys():  # noqa: SIM118 (Param.keys, not a dict)
            by_key.setdefault(k, p)
    data_arg = _data_argument(params)
    if data_arg is not None:
        for k in INPUT_KEYS:
            by_key.setdefault(k, data_arg)
    allowed = sorted(set(by_key) | set(JOB_KEYS))
    values, given, seen_at = {}, set(), {}
    for key, value in job.values.items():
        if key in JOB_KEYS:
            continue
        p = by_key.get(key.replace("-", "_"))
        if p is None:
            raise RneaError(
                _unknown(key, allowed) + f" (for rnea {job.command})", job.source, job.where(key)
            )
        if p.name in seen_at:
            raise RneaError(
                f"'{key}' and '{seen_at[p.name]}' are the same option", job.source, job.where(key)
            )
        seen_at[p.name] = key
        values[p.name] = _checked(value, p, job, key)
        given.add(p.name)
    for p in params:
        if p.name not in values:
            values[p.name] = _default(p)
    for p in params:
        if p.path:
            values[p.name] = _resolve_paths(values[p.name], p, job.dir, p.name in given)
    argv = []
    for p in params:
        if not p.argument and p.name in given:
            argv += _option_argv(p, values[p.name])
    positional = []
    for p in params:
        if p.argument and p.name in given:
            v = values[p.name]
            positional += [_text(x) for x in v] if isinstance(v, list) else [_text(v)]
    if positional:
        argv += ["--", *positional]
    inputs, outputs = [], []
    for p in params:
        if not p.path:
            continue
        v = values[p.name]
        for x in v if isinstance(v, list) else [v]:
            if x is None or x == "-":
                continue
            (outputs if p.name in OUTPUT_PARAMS else inputs).append(str(x))
    return Plan(argv, values, given, inputs, outputs, params)


def _default(p: Param):
    d = p.default
    if isinstance(d, tuple):
        d = list(d)
    if p.flag and d is None:
        d = False
    return d


def _checked(value, p: Param, job: Job, key: str):
    """A job value checked against the parameter's shape (numbers stay numbers; the text
    of the command line is made by :func:`_option_argv`), or a one-line error naming the
    key's line."""

    def bad(what):
        raise RneaError(f"{key}: {what}", job.source, job.where(key))

    if value is None:
        return _default(p)
    if p.flag:
        if not isinstance(value, bool):
            bad(f"expected true or false, got {value!r}")
        return value
    many = p.multiple or (p.argument and p.nargs == -1)
    if isinstance(value, dict):
        if not many:
            bad("expected a value, not a mapping")
        if any(isinstance(v, (list, dict)) for v in value.values()):
            bad("expected a mapping of KEY: NAME, not of lists or mappings")
        return [f"{k}={_text(v)}" for k, v in value.items()]
    if isinstance(value, list):
        if any(isinstance(v, (list, dict)) for v in value):
            bad("expected a list of values, not of lists or mappings")
        if p.nargs > 1 and not p.multiple and len(value) != p.nargs:
            bad(f"expected {p.nargs} values, got {len(value)}")
        if p.argument and not many:
            bad("expected one value, not a list")
        return list(value)  # a one-value option's list is joined with commas
    if isinstance(value, bool) and not p.optional_value:
        bad(f"expected a value, got {value!r} (true/false are for flags)")
    if many:
        return [value]
    if p.nargs > 1:
        bad(f"expected a list of {p.nargs} values")
    return value


def _text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _looks_like_file(value: str, base: str) -> bool:
    """A robot value is a file (not a built-in name) when it exists as one, or has a
    directory part or a robot file's extension."""
    return (
        os.path.exists(os.path.join(base, value))
        or "/" in value
        or os.sep in value
        or value.lower().endswith((".yaml", ".yml", ".urdf", ".xml"))
    )


def _resolve_paths(value, p: Param, base: str, given: bool):
    if value is None or not given or not base:
        return value
    items = value if isinstance(value, list) else [value]
    out = []
    for v in items:
        if (
            not isinstance(v, str)
            or v == "-"
            or os.path.isabs(v)
            or (p.name == "robot" and not _looks_like_file(v, base))
        ):
            out.append(v)
        else:
            out.append(os.path.normpath(os.path.join(base, v)))
    return out if isinstance(value, list) else out[0]


def _option_argv(p: Param, value) -> list:
    if p.flag:
        if value:
            return [p.long]
        return [p.secondary] if p.secondary else []
    if value is None or (isinstance(value, list) and not value):
        return []
    if p.multiple:
        out = []
        for v in value:
            out += [p.long] if v is True else [f"{p.long}={_text(v)}"]
        return out
    if value is True and p.optional_value:
        return [p.long]
    if p.nargs > 1:
        return [p.long] + [_text(v) for v in value]
    if isinstance(value, list):  # q0: [0.1, 0.2] -> --q0=0.1,0.2
        return [f"{p.long}={','.join(_text(v) for v in value)}"]
    return [f"{p.long}={_text(value)}"]


# ---------------------------------------------------------------------------------------
# The resolved job


def record_path(plan_: Plan, job: Job, record: str | None) -> str | None:
    """Where the resolved job goes: ``record`` if given; else beside ``output``, named
    after it (out/torques.csv -> out/torques.job.yaml); else in ``out_dir``, named after
    the job file; None when the outputs go to stdout (or a device) only."""
    if record:
        return record
    out = plan_.values.get("output")
    # A device or pipe (/dev/null) has no "beside": no record unless asked for.
    if isinstance(out, str) and out != "-" and (os.path.isfile(out) or not os.path.exists(out)):
        d, name = os.path.split(out)
        return os.path.join(d, _stem(name) + ".job.yaml")
    out_dir = plan_.values.get("out_dir")
    if isinstance(out_dir, str):
        return os.path.join(out_dir, _stem(os.path.basename(job.source)) + ".job.yaml")
    return None


def _stem(name: str) -> str:
    if name.endswith(".job.yaml"):
        return name[: -len(".job.yaml")]
    base, ext = os.path.splitext(name)
    if ext.lower() == ".gz":
        base = os.path.splitext(base)[0]
    return base or name


def file_record(path: str) -> dict:
    """size (bytes) and mtime (UTC, ISO 8601, to the microsecond) of a file; a directory
    is ``{directory: true}``."""
    st = os.stat(path)
    if os.path.isdir(path):
        return {"directory": True}
    mtime = datetime.datetime.fromtimestamp(st.st_mtime_ns / 1e9, datetime.timezone.utc)
    return {"size": st.st_size, "mtime": mtime.isoformat(timespec="microseconds")}


def changed_inputs(job: Job, plan_: Plan) -> list[str]:
    """Lines naming the inputs whose size or modification time differ from those a
    resolved job recorded (``files``), for stderr."""
    out = []
    for name, rec in job.files.items():
        path = name if os.path.isabs(str(name)) else os.path.join(job.dir, str(name))
        if not isinstance(rec, dict):
            continue
        try:
            now = file_record(path)
        except OSError:
            out.append(f"{job.source}: files: {name}: recorded but not found now")
            continue
        diffs = [
            f"{k} {rec.get(k)} -> {now.get(k)}"
            for k in ("size", "mtime")
            if k in rec and str(rec.get(k)) != str(now.get(k))
        ]
        if diffs:
            out.append(
                f"{job.source}: files: {name} changed since the recorded run ({'; '.join(diffs)})"
            )
    return out


def resolved_text(job: Job, plan_: Plan, dest: str, version: str) -> str:
    """The resolved job as YAML text, for the file ``dest``: the command, every parameter
    (given or at its default; paths relative to ``dest``'s directory), the rnea version,
    the job file it came from, and each input file's size and modification time."""
    import yaml

    where = os.path.dirname(os.path.abspath(dest))

    def rel(v):
        if not isinstance(v, str) or v == "-":
            return v
        return os.path.relpath(os.path.abspath(v), where)

    out = {"command": job.command}
    data_arg = _data_argument(plan_.params)
    for p in plan_.params:
        v = plan_.values[p.name]
        if (
            p.path
            and p.name in plan_.given
            and not (p.name == "robot" and not _looks_like_file(str(v), ""))
        ):
            v = [rel(x) for x in v] if isinstance(v, list) else rel(v)
        key = p.name
        if p is data_arg:
            key = "inputs" if p.nargs == -1 else "input"
        out[key] = v
    files = {}
    for path in plan_.inputs:
        if os.path.exists(path) and os.path.abspath(path) != os.path.abspath(job.source):
            files[rel(path)] = file_record(path)
    out["rnea"] = {"version": version, "job": rel(job.source)}
    out["files"] = files
    when = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    head = (
        f"# The resolved job: every option of rnea {job.command}, defaults filled in,\n"
        f"# written by rnea {version} at {when}. Run it again with: rnea run "
        f"{os.path.basename(dest)}\n"
    )
    return head + yaml.safe_dump(out, sort_keys=False, allow_unicode=True, width=88)
