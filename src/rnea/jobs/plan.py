"""Many trajectory files at once: one output per input, in worker processes or on Dask.

A batch is planned on the calling machine (:func:`plan`): every input file gets an output of
the same name in the output directory (a directory input is walked recursively and its tree
mirrored) and, with a dump directory, a sub-directory of its own there. Jobs whose outputs are
all at least as new as their input (and the robot file) are skipped unless ``force``.

Every file then goes through :func:`rnea.jobs.torques.torques`, the same function as a single-file
run, so a batch's outputs are byte for byte those of ``rnea torques ROBOT FILE -o OUT``, and a
file that fails or whose worker is killed leaves nothing under its output names (writes are
atomic). A failure is recorded in that file's :class:`Result`; the other files go on.

What a task carries is small: the robot's description as text, the options, and file paths
(absolute: workers must see the same filesystem at the same paths) or, for a part of a big
CSV file, a byte range. No arrays cross process or network boundaries.

Executors: in the calling process (``jobs=1``), a pool of ``jobs`` spawned processes, or a
Dask distributed cluster (``scheduler="tcp://host:port"``, optional extra ``rnea[dask]``).

This module: what a task carries (:class:`Robot`, :class:`Options`, :class:`Job`,
:class:`Result`), the planning (:func:`plan`) and the run of one file (:func:`run_file`).
Parts of big files are in :mod:`rnea.jobs.split`, the executors in :mod:`rnea.jobs.pool`
(which has :func:`rnea.jobs.pool.run`, the entry point) and :mod:`rnea.jobs.dask`.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field

from ..errors import RneaError, Worded
from ..io.columns import ColumnMap

#: File names a directory walk picks up (lower-cased comparison).
TABLE_SUFFIXES = (".csv", ".csv.gz", ".parquet", ".pq")
#: Plain CSV files bigger than this are split into byte ranges on a Dask cluster.
DASK_SPLIT_BYTES = 256 << 20
#: A task whose worker process died is tried this many times in all (Dask's default too).
ATTEMPTS = 3
#: On Dask, small files travel in groups of at most this many files and input bytes.
BUNDLE_FILES = 64
BUNDLE_BYTES = 64 << 20


# ---------------------------------------------------------------------------------------
# What a task carries


@dataclass(frozen=True)
class Robot:
    """A robot as its description text, parsed again (once per process) where it is used."""

    text: str
    source: str
    urdf: bool = False
    path: str | None = None
    urdf_options: tuple = ()  # (key, value) pairs: tip, lock, base for a URDF
    edits: tuple = ()  # (key, text) pairs: gravity, payload (rnea.jobs.table.RobotOptions)

    @classmethod
    def load(cls, spec, *, tip=None, lock=False, base=None, floating=False) -> Robot:
        """From a built-in name or a YAML/URDF path (errors as :func:`rnea.load_robot`)."""
        from ..model import load_robot, resolve
        from ..model.builtin import urdf_options
        from ..model.files import read_text, robot_format

        load_robot(spec, tip=tip, lock=lock, base=base, floating=floating)  # one-line errors
        path = resolve(spec)
        text = read_text(path, str(spec))
        kind = robot_format(path, text)
        if kind == "mjcf":
            from ..model.mjcf import import_mjcf
            from ..model.yaml_writer import to_yaml

            # Workers parse text: an MJCF goes to them as its YAML description.
            return cls(
                to_yaml(import_mjcf(path, str(spec))[0]), str(spec), False, str(path.resolve())
            )
        return cls(
            text,
            str(spec),
            kind == "urdf",
            str(path.resolve()),
            tuple(sorted(urdf_options(tip, lock, base, floating).items())),
        )

    def model(self):
        return _parse_robot(self.text, self.source, self.urdf, self.urdf_options, self.edits)


@functools.lru_cache(maxsize=8)
def _parse_robot(text: str, source: str, urdf: bool, options: tuple = (), edits: tuple = ()):
    from .table import edited

    return edited(_parse_description(text, source, urdf, options), edits)


def _parse_description(text: str, source: str, urdf: bool, options: tuple = ()):
    if urdf:
        from ..model.urdf import model_from_urdf_text

        return model_from_urdf_text(text, source, **dict(options))
    from ..model import parse_yaml

    return parse_yaml(text, source)


@dataclass(frozen=True)
class Options:
    """The per-file options of ``rnea torques`` (see :func:`rnea.jobs.torques.torques`)."""

    columns: ColumnMap | None = None
    ftip: tuple | None = None
    precision: int | None = None
    allow_nonfinite: bool = False
    threads: int | None = None
    derive: object = None  # an rnea.jobs.differentiate.Derivation: qd, qdd from t and q
    ignore_extra: bool = False
    loads: tuple = ()  # rnea.io.loads.Load, or NAME=LINK strings
    base_velocity: str = "body"  # a floating base's velocity columns: body or mujoco
    table: object = None  # an rnea.jobs.table.TableOptions: units, range, output names
    #: How the caller names the library arguments its workers' warnings name: (argument,
    #: word) pairs (the command line's flags).
    words: tuple = ()
    #: Also each mimic joint's own torque (tau_{name} columns).
    mimic_torques: bool = False


@dataclass(frozen=True)
class Job:
    """One input file and where its results go.

    ``name`` is the input as the user would write it (used in messages); ``source``, ``dest``
    and ``dump_dir`` are absolute paths.
    """

    name: str
    source: str
    dest: str
    dump_dir: str | None = None

    def outputs(self) -> list[str]:
        return [self.dest] + (
            [os.path.join(self.dump_dir, f) for f in _dump_names()] if self.dump_dir else []
        )


def _dump_names() -> tuple:
    """Every file a dump directory gets from :func:`rnea.jobs.torques.torques`."""
    from .table import DUMP_DIR_FILES

    return DUMP_DIR_FILES


@dataclass
class Result:
    """What became of one job: ``rows`` written, or ``error`` (one line), or ``skipped``."""

    job: Job
    rows: int = 0
    error: str | None = None
    skipped: bool = False
    #: A floating base: the RMS residual over the file (rnea.jobs.torques.torques'
    #: ``residual`` dict: rms_force, rms_moment, rows, weight), else None.
    residual: dict | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass
class Summary:
    results: list = field(default_factory=list)

    @property
    def done(self):
        return [r for r in self.results if r.ok and not r.skipped]

    @property
    def skipped(self):
        return [r for r in self.results if r.skipped]

    @property
    def failed(self):
        return [r for r in self.results if not r.ok]

    @property
    def rows(self) -> int:
        return sum(r.rows for r in self.results)

    def residual_lines(self) -> list[str]:
        """A floating base: one line per file done, in the order of the inputs' names,
        ``rnea: residual: NAME: RMS force ...`` (see :func:`rnea.jobs.torques.residual_line`)."""
        from .torques import residual_line

        done = sorted((r for r in self.done if r.residual), key=lambda r: r.job.name)
        return [residual_line(r.residual, r.job.name) for r in done]

    def line(self, names: int = 10) -> str:
        """``rnea: 98 files done (1234 rows), 2 failed: a.csv, b.csv`` (no error text; a
        :class:`rnea.errors.Worded` naming ``force`` when files were skipped)."""
        done = len(self.done)
        parts = [f"{done} file{'' if done == 1 else 's'} done ({self.rows} rows)"]
        if self.skipped:
            parts.append(f"{len(self.skipped)} up to date (skipped; `force` to redo)")
        text = "rnea: " + ", ".join(parts)
        if self.failed:
            shown = [r.job.name for r in self.failed[:names]]
            more = len(self.failed) - len(shown)
            text += f", {len(self.failed)} failed: {', '.join(shown)}" + (
                f" and {more} more" if more else ""
            )
        return Worded(text, ("force",) if self.skipped else ())


# ---------------------------------------------------------------------------------------
# Planning


def _table_stem(name: str) -> str | None:
    low = name.lower()
    for suffix in TABLE_SUFFIXES:
        if low.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)]
    return None


def walk_directory(directory: str, exclude: set) -> list[str]:
    """Table files under ``directory``, relative to it, sorted; hidden entries are skipped."""
    found = []

    from ..io.reader import shown

    def unreadable(exc: OSError):
        # A sub-directory that cannot be listed would drop its tables without a word.
        raise RneaError(
            f"cannot read the directory: {exc.strerror or exc}", shown(exc.filename or directory)
        )

    for root, dirs, files in os.walk(directory, onerror=unreadable):
        dirs[:] = sorted(
            d
            for d in dirs
            if not d.startswith(".") and os.path.realpath(os.path.join(root, d)) not in exclude
        )
        for f in sorted(files):
            if not f.startswith(".") and _table_stem(f) is not None:
                found.append(os.path.relpath(os.path.join(root, f), directory))
    return found


def plan(inputs, out_dir, dump_dir=None) -> list[Job]:
    """The jobs for ``inputs`` (files or directories), outputs under ``out_dir``.

    A file ``x/a.csv`` goes to ``out_dir/a.csv`` (dumps to ``dump_dir/a/``); a directory
    ``logs`` contributes every table file below it, ``logs/s/b.csv`` going to
    ``out_dir/s/b.csv`` (dumps to ``dump_dir/s/b/``). The output and dump directories are
    not walked. Two inputs with the same output, or an output that is an input, is an error.
    """
    if not inputs:
        raise RneaError("no input files")
    out_dir = os.path.abspath(out_dir)
    exclude = {os.path.realpath(d) for d in (out_dir, dump_dir) if d}
    pairs = []  # (display name, relative output name)
    for item in inputs:
        item = str(item)
        if item == "-":
            raise RneaError("stdin (-) cannot be part of a batch; give file names")
        if os.path.isdir(item):
            for rel in walk_directory(item, exclude):
                pairs.append((os.path.join(item, rel), rel))
        else:
            pairs.append((item, os.path.basename(item)))
    from ..io.outputs import file_identity

    jobs, seen = [], {}
    # Compared as files: a hard link or a symbolic link to an input is that input.
    sources = {file_identity(name) for name, _ in pairs}
    for name, rel in pairs:
        dest = os.path.join(out_dir, rel)
        dump = None
        if dump_dir is not None:
            stem = _table_stem(rel) or os.path.splitext(rel)[0]
            dump = os.path.join(os.path.abspath(dump_dir), stem)
        job = Job(name, os.path.abspath(name), dest, dump)
        for out in job.outputs():
            real = file_identity(out)
            if real in sources:
                raise RneaError(
                    "output would overwrite an input; choose another `out_dir` or `dump_dir`",
                    out,
                    params=("out_dir", "dump_dir"),
                )
            if real in seen:
                raise RneaError(
                    f"{seen[real]} and {name} would both be written to {out}; "
                    "give them separate batches or rename one",
                    out,
                )
            seen[real] = name
        jobs.append(job)
    return jobs


def up_to_date(job: Job, robot_path: str | None = None) -> bool:
    """Every output of ``job`` exists and is at least as new as its input and the robot."""
    try:
        newest_input = os.stat(job.source).st_mtime_ns
        if robot_path:
            newest_input = max(newest_input, os.stat(robot_path).st_mtime_ns)
        oldest_output = min(os.stat(p).st_mtime_ns for p in job.outputs())
    except OSError:
        return False
    return oldest_output >= newest_input


def make_out_dir(path: str, what: str):
    if os.path.isdir(path):
        return
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise RneaError(f"cannot create the {what}: {parent} does not exist", path)
    try:
        os.mkdir(path)
    except OSError as exc:
        raise RneaError(f"cannot create the {what}: {exc.strerror}", path) from None


# ---------------------------------------------------------------------------------------
# Running one file (in whichever process or worker gets the task)


def message(exc: BaseException, job: Job) -> str:
    """One line for a failure, naming the input as the user wrote it (a
    :class:`rnea.errors.Worded` with the error's ``params``, for a caller to reword)."""
    if isinstance(exc, RneaError):
        source = exc.source
        if source is not None and os.path.abspath(source) == job.source:
            source = job.name
        line = str(type(exc)(exc.message, source or job.name, exc.where))
        return Worded(line, exc.params) if exc.params else line
    if isinstance(exc, MemoryError):
        return f"{job.name}: out of memory"
    if isinstance(exc, OSError) and exc.strerror and exc.filename is not None:
        # an output that cannot be written (a read-only or full disk): named as given
        from ..io.reader import shown

        path = str(exc.filename)
        rel = os.path.relpath(path) if os.path.isabs(path) else path
        return f"{shown(path if rel.startswith('..') else rel)}: {exc.strerror}"
    text = f"{job.name}: unexpected error ({type(exc).__name__}: {exc}); please report it"
    return " ".join(text.split())


def run_file(robot: Robot, options: Options, job: Job) -> Result:
    """``rnea torques`` on one file. Never raises for a problem with that file."""
    from .torques import torques

    try:
        os.makedirs(os.path.dirname(job.dest), exist_ok=True)
        if job.dump_dir:
            os.makedirs(os.path.dirname(job.dump_dir), exist_ok=True)
        rows = torques(
            robot.model(),
            job.source,
            job.dest,
            dump_dir=job.dump_dir,
            columns=options.columns,
            ftip=options.ftip,
            precision=options.precision,
            allow_nonfinite=options.allow_nonfinite,
            threads=options.threads,
            derive=options.derive,
            ignore_extra=options.ignore_extra,
            loads=options.loads,
            base_velocity=options.base_velocity,
            mimic_torques=options.mimic_torques,
            options=options.table,
        )
        return Result(job, int(rows), residual=rows.residual)
    except Exception as exc:  # one bad file must not stop the batch
        return Result(job, error=message(exc, job))


__all__ = [
    "ATTEMPTS",
    "BUNDLE_BYTES",
    "BUNDLE_FILES",
    "DASK_SPLIT_BYTES",
    "TABLE_SUFFIXES",
    "Job",
    "Options",
    "Result",
    "Robot",
    "Summary",
    "make_out_dir",
    "message",
    "plan",
    "run_file",
    "up_to_date",
]
