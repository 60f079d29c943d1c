"""Many trajectory files at once: one output per input, in worker processes or on Dask.

A batch is planned on the calling machine (:func:`plan`): every input file gets an output of
the same name in the output directory (a directory input is walked recursively and its tree
mirrored) and, with a dump directory, a sub-directory of its own there. Jobs whose outputs are
all at least as new as their input (and the robot file) are skipped unless ``force``.

Every file then goes through :func:`rnea.pipeline.torques`, the same function as a single-file
run, so a batch's outputs are byte for byte those of ``rnea torques ROBOT FILE -o OUT``, and a
file that fails or whose worker is killed leaves nothing under its output names (writes are
atomic). A failure is recorded in that file's :class:`Result`; the other files go on.

What a task carries is small: the robot's description as text, the options, and file paths
(absolute: workers must see the same filesystem at the same paths) or, for a part of a big
CSV file, a byte range. No arrays cross process or network boundaries.

Executors: in the calling process (``jobs=1``), a pool of ``jobs`` spawned processes, or a
Dask distributed cluster (``scheduler="tcp://host:port"``, optional extra ``rnea[dask]``).
"""

from __future__ import annotations

import functools
import os
import re
import shutil
import tempfile
import uuid
from dataclasses import dataclass, field, replace

from .columns import ColumnMap
from .errors import RneaError
from .core import cores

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

    @classmethod
    def load(cls, spec) -> "Robot":
        """From a built-in name or a YAML/URDF path (errors as :func:`rnea.load_robot`)."""
        from .robots import load_robot, resolve

        load_robot(spec)  # validates, with the usual one-line errors
        path = resolve(spec)
        return cls(path.read_text(encoding="utf-8"), str(spec),
                   path.suffix.lower() == ".urdf", str(path.resolve()))

    def model(self):
        return _parse_robot(self.text, self.source, self.urdf)


@functools.lru_cache(maxsize=8)
def _parse_robot(text: str, source: str, urdf: bool):
    if urdf:
        from .urdf import model_from_urdf_text

        return model_from_urdf_text(text, source)
    from .model import parse_yaml

    return parse_yaml(text, source)


@dataclass(frozen=True)
class Options:
    """The per-file options of ``rnea torques`` (see :func:`rnea.pipeline.torques`)."""

    columns: ColumnMap | None = None
    ftip: tuple | None = None
    precision: int | None = None
    allow_nonfinite: bool = False
    threads: int | None = None
    derive: object = None  # an rnea.derive.Derivation: qd, qdd from t and q
    ignore_extra: bool = False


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
        return [self.dest] + ([os.path.join(self.dump_dir, f) for f in _dump_names()]
                              if self.dump_dir else [])


def _dump_names() -> tuple:
    """Every file a dump directory gets from :func:`rnea.pipeline.torques`."""
    from .pipeline import DUMP_DIR_FILES

    return DUMP_DIR_FILES


@dataclass
class Result:
    """What became of one job: ``rows`` written, or ``error`` (one line), or ``skipped``."""

    job: Job
    rows: int = 0
    error: str | None = None
    skipped: bool = False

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

    def line(self, names: int = 10) -> str:
        """``rnea: 98 files done (1234 rows), 2 failed: a.csv, b.csv`` (no error text)."""
        done = len(self.done)
        parts = [f"{done} file{'' if done == 1 else 's'} done ({self.rows} rows)"]
        if self.skipped:
            parts.append(f"{len(self.skipped)} up to date (skipped; --force to redo)")
        text = "rnea: " + ", ".join(parts)
        if self.failed:
            shown = [r.job.name for r in self.failed[:names]]
            more = len(self.failed) - len(shown)
            text += (f", {len(self.failed)} failed: {', '.join(shown)}"
                     + (f" and {more} more" if more else ""))
        return text


# ---------------------------------------------------------------------------------------
# Planning


def _table_stem(name: str) -> str | None:
    low = name.lower()
    for suffix in TABLE_SUFFIXES:
        if low.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)]
    return None


def _walk(directory: str, exclude: set) -> list[str]:
    """Table files under ``directory``, relative to it, sorted; hidden entries are skipped."""
    found = []

    from .tables import shown

    def unreadable(exc: OSError):
        # A sub-directory that cannot be listed would drop its tables without a word.
        raise RneaError(f"cannot read the directory: {exc.strerror or exc}",
                        shown(exc.filename or directory))

    for root, dirs, files in os.walk(directory, onerror=unreadable):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".")
                         and os.path.realpath(os.path.join(root, d)) not in exclude)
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
            for rel in _walk(item, exclude):
                pairs.append((os.path.join(item, rel), rel))
        else:
            pairs.append((item, os.path.basename(item)))
    from .tables import file_identity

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
                raise RneaError("output would overwrite an input; choose another --out-dir "
                                "or --dump-dir", out)
            if real in seen:
                raise RneaError(f"{seen[real]} and {name} would both be written to {out}; "
                                "give them separate batches or rename one", out)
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


def _make_out_dir(path: str, what: str):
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


def _message(exc: BaseException, job: Job) -> str:
    """One line for a failure, naming the input as the user wrote it."""
    if isinstance(exc, RneaError):
        source = exc.source
        if source is not None and os.path.abspath(source) == job.source:
            source = job.name
        return str(type(exc)(exc.message, source or job.name, exc.where))
    if isinstance(exc, MemoryError):
        return f"{job.name}: out of memory"
    text = f"{job.name}: unexpected error ({type(exc).__name__}: {exc}); please report it"
    return " ".join(text.split())


def run_file(robot: Robot, options: Options, job: Job) -> Result:
    """``rnea torques`` on one file. Never raises for a problem with that file."""
    from .pipeline import torques

    try:
        os.makedirs(os.path.dirname(job.dest), exist_ok=True)
        if job.dump_dir:
            os.makedirs(os.path.dirname(job.dump_dir), exist_ok=True)
        rows = torques(robot.model(), job.source, job.dest, dump_dir=job.dump_dir,
                       columns=options.columns, ftip=options.ftip,
                       precision=options.precision, allow_nonfinite=options.allow_nonfinite,
                       threads=options.threads, derive=options.derive,
                       ignore_extra=options.ignore_extra)
        return Result(job, rows)
    except Exception as exc:  # one bad file must not stop the batch
        return Result(job, error=_message(exc, job))


# ---------------------------------------------------------------------------------------
# Big plain CSV files in parts: byte ranges cut at line ends, computed separately, joined


@dataclass(frozen=True)
class Part:
    """Data bytes [start, end) of ``job.source``; results staged under ``stage``."""

    job: Job
    index: int
    start: int
    end: int
    header_end: int
    stage: str

    @property
    def dest(self) -> str:
        return os.path.join(self.stage, f"part-{self.index:05d}.csv")

    @property
    def dump_dir(self) -> str | None:
        return os.path.join(self.stage, f"part-{self.index:05d}") if self.job.dump_dir else None


def _splittable(job: Job, split_bytes: int | None, options: Options) -> bool:
    # Derivatives from q need the neighbouring rows: a file to derive is never cut.
    if not split_bytes or options.derive is not None \
            or not job.source.lower().endswith(".csv") \
            or not job.dest.lower().endswith(".csv"):
        return False
    try:
        if os.path.getsize(job.source) <= split_bytes:
            return False
        with open(job.source, "rb") as f:
            head = f.read(1 << 20)
        # Parts are cut at LF: a file with line ends in CR alone is read whole.
        return head[:2] != b"\x1f\x8b" and head.count(b"\r") == head.count(b"\r\n")
    except OSError:
        return False


def split(job: Job, split_bytes: int) -> list[Part]:
    """Byte ranges of about ``split_bytes`` each, every one ending just after a newline."""
    size = os.path.getsize(job.source)
    with open(job.source, "rb") as f:
        f.readline()
        header_end = f.tell()
        cuts = [header_end]
        while True:
            f.seek(cuts[-1] + split_bytes)
            f.readline()
            at = f.tell()
            if at >= size or at <= cuts[-1]:
                break
            cuts.append(at)
    cuts.append(size)
    stage = os.path.join(os.path.dirname(job.dest),
                         f".rnea-parts-{os.path.basename(job.dest)}-{uuid.uuid4().hex[:12]}")
    return [Part(job, i, a, b, header_end, stage)
            for i, (a, b) in enumerate(zip(cuts, cuts[1:])) if b > a]


_LINE_ROW = re.compile(r"^line (\d+)(?: \(row (\d+)\))?(.*)$", re.S)


def _relocate(exc: RneaError, part: Part) -> RneaError:
    """An error in a part's staged copy, with the whole file's name and line numbers."""
    where = exc.where
    m = _LINE_ROW.match(where or "")
    if m:
        with open(part.job.source, "rb") as f:
            # Line numbers of the whole file are wanted only on this error path.
            before, left = 0, part.start
            while left:
                block = f.read(min(left, 16 << 20))
                if not block:
                    break
                before += block.count(b"\n")
                left -= len(block)
        shift = before - 1  # the staged copy's line 2 is the whole file's line before + 1
        where = f"line {int(m.group(1)) + shift}"
        if m.group(2):
            where += f" (row {int(m.group(2)) + shift})"
        where += m.group(3)
    return type(exc)(exc.message, part.job.source, where)


def run_part(robot: Robot, options: Options, part: Part) -> Result:
    """One byte range of a big CSV file, through the same pipeline as a whole file."""
    from .pipeline import torques
    from .tables import estimate_rows

    job = part.job
    fd, tmp = tempfile.mkstemp(prefix="rnea-part-", suffix=".csv")
    try:
        with os.fdopen(fd, "wb") as out, open(job.source, "rb") as f:
            out.write(f.read(part.header_end))
            f.seek(part.start)
            left = part.end - part.start
            while left:
                block = f.read(min(left, 16 << 20))
                if not block:
                    break
                out.write(block)
                left -= len(block)
        os.makedirs(part.stage, exist_ok=True)
        try:
            rows = torques(robot.model(), tmp, part.dest, dump_dir=part.dump_dir,
                           columns=options.columns, ftip=options.ftip,
                           precision=options.precision,
                           allow_nonfinite=options.allow_nonfinite, threads=options.threads,
                           derive=options.derive, ignore_extra=options.ignore_extra,
                           rows_hint=estimate_rows(job.source, parquet=False))
        except RneaError as exc:
            if exc.source is not None and os.path.abspath(exc.source) == os.path.abspath(tmp):
                exc = _relocate(exc, part)
            raise exc from None
        return Result(job, rows)
    except Exception as exc:
        return Result(job, error=_message(exc, job))
    finally:
        os.unlink(tmp)


def join_parts(parts: list[Part], results: list[Result]) -> Result:
    """The parts' tables joined into the job's outputs (atomically), the stage removed.

    CSV output is value by value, so the header of the first part followed by the rows of
    every part, in order, is byte for byte what one pass over the whole file writes.
    """
    job = parts[0].job
    try:
        failed = [r for r in results if not r.ok]
        if failed:
            return replace(failed[0], rows=0)
        pieces = {job.dest: [p.dest for p in parts]}
        if job.dump_dir:
            os.makedirs(job.dump_dir, exist_ok=True)
            # Whatever the pipeline wrote for the first part, it wrote for every part.
            for f in sorted(os.listdir(parts[0].dump_dir)):
                pieces[os.path.join(job.dump_dir, f)] = [os.path.join(p.dump_dir, f)
                                                         for p in parts]
        staged = {}
        try:
            for target, files in pieces.items():
                fd, tmp = tempfile.mkstemp(prefix=".rnea-", suffix=".part",
                                           dir=os.path.dirname(target))
                staged[target] = tmp
                with os.fdopen(fd, "wb") as out:
                    for i, name in enumerate(files):
                        with open(name, "rb") as f:
                            header = f.readline()
                            if i == 0:
                                out.write(header)
                            shutil.copyfileobj(f, out, 16 << 20)
            from .tables import _check_destination, _install

            # All of the job's outputs or none: each checked first, undone on a failure.
            for target in staged:
                _check_destination(target, target)
            done = []
            try:
                for target, tmp in staged.items():
                    done.append(_install(tmp, target))
            except BaseException:
                for d in reversed(done):
                    d.undo()
                raise
            staged.clear()
            for d in done:
                d.done()
        finally:
            for tmp in staged.values():
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
        return Result(job, sum(r.rows for r in results))
    except Exception as exc:
        return Result(job, error=_message(exc, job))
    finally:
        shutil.rmtree(parts[0].stage, ignore_errors=True)


# ---------------------------------------------------------------------------------------
# Executors


def _worker_init(threads: int):
    # The parsers and the formatter have threads of their own; share the cores out, as
    # the kernel's threads are.
    import pyarrow

    from . import core

    pyarrow.set_cpu_count(threads)
    core.THREADS = threads


def _task(robot, options, unit):
    return run_part(robot, options, unit) if isinstance(unit, Part) else run_file(
        robot, options, unit)


def _pool_task(robot, options, unit):
    try:
        return _task(robot, options, unit)
    except KeyboardInterrupt:
        # Ctrl-C reaches the whole process group. The file in hand has been cleaned up on
        # the way here; leave, rather than let the pool hand this worker the next file.
        os._exit(130)


class _Joiner:
    """Collects the results of a job's parts; the job's result once the last is in."""

    def __init__(self, units):
        self.parts = {}
        for u in units:
            if isinstance(u, Part):
                self.parts.setdefault(u.job, []).append(u)
        self.results = {job: {} for job in self.parts}

    def add(self, unit, result: Result) -> Result | None:
        if not isinstance(unit, Part):
            return result
        got = self.results[unit.job]
        got[unit.index] = result
        parts = self.parts[unit.job]
        if len(got) < len(parts):
            return None
        return join_parts(parts, [got[p.index] for p in parts])


def _run_serial(robot, options, units, report):
    joiner = _Joiner(units)
    for u in units:
        r = joiner.add(u, _task(robot, options, u))
        if r is not None:
            report(r)


def _run_pool(robot, options, units, jobs, threads, report):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # Spawned, not forked: a fork of a process whose threads (pyarrow's) already run is
    # not safe, and a fresh interpreter per worker costs about a second once.
    context = multiprocessing.get_context("spawn")
    joiner = _Joiner(units)
    pending = list(units)
    for attempt in range(1, ATTEMPTS + 1):
        died = []
        with ProcessPoolExecutor(max_workers=min(jobs, len(pending)), mp_context=context,
                                 initializer=_worker_init, initargs=(threads,)) as pool:
            futures = {pool.submit(_pool_task, robot, options, u): u for u in pending}
            try:
                for fut in as_completed(futures):
                    u = futures[fut]
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        died.append(u)
                        continue
                    r = joiner.add(u, result)
                    if r is not None:
                        report(r)
            except BaseException:  # Ctrl-C: start no more files
                pool.shutdown(wait=True, cancel_futures=True)
                raise
        pending = died
        if not pending:
            return
    for u in pending:
        job = u.job if isinstance(u, Part) else u
        r = joiner.add(u, Result(job, error=f"{job.name}: the worker process died "
                                            f"{ATTEMPTS} times (killed, or out of memory)"))
        if r is not None:
            report(r)


def _bundles(jobs: list, slots: int) -> list[list]:
    """Small files grouped into tasks: a Dask task costs about 1 ms of scheduling, more
    than a 200-row file takes; groups stay small enough to keep every slot busy."""
    size = max(1, min(BUNDLE_FILES, len(jobs) // (4 * max(1, slots))))
    groups, group, nbytes = [], [], 0
    for job in jobs:
        try:
            b = os.path.getsize(job.source)
        except OSError:
            b = 0
        if group and (len(group) >= size or nbytes + b > BUNDLE_BYTES):
            groups.append(group)
            group, nbytes = [], 0
        group.append(job)
        nbytes += b
    if group:
        groups.append(group)
    return groups


def _bundle_task(robot, options, jobs):
    return [run_file(robot, options, job) for job in jobs]


def _run_dask(robot, options, units, scheduler, report, timeout=10):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise RneaError("--scheduler needs Dask: pip install 'rnea[dask]' "
                        "(dask[distributed])") from None
    try:
        client = Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise RneaError(f"cannot reach the Dask scheduler ({' '.join(str(exc).split())})",
                        scheduler) from None
    tag = uuid.uuid4().hex[:8]
    staged = []
    try:
        slots = sum(w.get("nthreads", 1)
                    for w in client.scheduler_info().get("workers", {}).values())
        finals = {}  # future -> the jobs whose results it brings
        whole = [u for u in units if not isinstance(u, Part)]
        for i, group in enumerate(_bundles(whole, slots)):
            fut = client.submit(_bundle_task, robot, options, group, key=f"rnea-{tag}-{i}",
                                pure=False)
            finals[fut] = group
        by_job = {}
        for u in units:
            if isinstance(u, Part):
                by_job.setdefault(u.job, []).append(u)
        for j, (job, parts) in enumerate(by_job.items()):
            futs = [client.submit(run_part, robot, options, p, key=f"rnea-{tag}-{j}-{p.index}",
                                  pure=False) for p in parts]
            fut = client.submit(join_parts, parts, futs, key=f"rnea-{tag}-{j}-join",
                                pure=False)
            finals[fut] = [job]
            staged.append(parts[0].stage)
        for fut in as_completed(list(finals), loop=client.loop):
            jobs = finals[fut]
            if fut.status == "finished":
                result = fut.result()
                for r in result if isinstance(result, list) else [result]:
                    report(r)
                continue
            try:
                exc = fut.exception()
            except BaseException as cancelled:  # cancelled: the cluster went away
                exc = cancelled
            name = type(exc).__name__
            for job in jobs:
                if name == "KilledWorker":
                    message = (f"{job.name}: the Dask worker died {ATTEMPTS} times while "
                               "processing it (killed, or out of memory)")
                else:
                    message = f"{job.name}: the Dask task failed ({name}: {exc})"
                report(Result(job, error=" ".join(message.split())))
    finally:
        for stage in staged:  # a failed part leaves its stage; the join removes the others
            shutil.rmtree(stage, ignore_errors=True)
        client.close()


def run(robot, inputs, out_dir, *, dump_dir=None, options: Options | None = None,
        jobs: int | None = None, force: bool = False, scheduler: str | None = None,
        split_bytes: int | None = None, progress=None, connect_timeout: float = 10) -> Summary:
    """``rnea torques`` over many inputs; see the module docstring.

    ``robot``: a :class:`Robot`, a built-in name or a robot file. ``jobs``: worker
    processes (default: one per core; 1 runs in this process); each uses
    ``options.threads`` kernel threads, by default cores // jobs. ``scheduler``: a Dask
    scheduler address, instead of local processes; tasks then use one kernel thread unless
    ``options.threads`` says otherwise. ``split_bytes``: plain CSV files bigger than this
    are computed in parts of about that size (default: :data:`DASK_SPLIT_BYTES` on Dask,
    never locally); on Dask, small files go in groups (:data:`BUNDLE_FILES`) to keep the
    scheduler's per-task cost small. ``progress``: called as ``progress(result, total)``
    with each :class:`Result` as it arrives, in completion order. The returned
    :class:`Summary` lists the results in input order.
    """
    if not isinstance(robot, Robot):
        robot = Robot.load(robot)
    options = options or Options()
    jobs_list = plan(inputs, out_dir, dump_dir)
    _make_out_dir(os.path.abspath(out_dir), "output directory")
    if dump_dir is not None:
        _make_out_dir(os.path.abspath(dump_dir), "dump directory")
    results = {}

    def report(r: Result):
        results[r.job] = r
        if progress is not None:
            progress(r, len(jobs_list))

    todo = []
    for job in jobs_list:
        if not force and up_to_date(job, robot.path):
            report(Result(job, skipped=True))
        else:
            todo.append(job)
    if scheduler is not None and split_bytes is None:
        split_bytes = DASK_SPLIT_BYTES
    units = []
    for job in todo:
        parts = split(job, split_bytes) if _splittable(job, split_bytes, options) else []
        units += parts if len(parts) > 1 else [job]
    if units:
        if scheduler is not None:
            if options.threads is None:
                options = replace(options, threads=1)
            _run_dask(robot, options, units, scheduler, report, connect_timeout)
        else:
            jobs = max(1, min(jobs or cores(), len(units)))
            if jobs == 1:
                _run_serial(robot, options, units, report)
            else:
                threads = options.threads or max(1, cores() // jobs)
                _run_pool(robot, replace(options, threads=threads), units, jobs, threads,
                          report)
    return Summary([results[j] for j in jobs_list])


__all__ = ["ATTEMPTS", "BUNDLE_BYTES", "BUNDLE_FILES", "DASK_SPLIT_BYTES", "Job", "Options",
           "Part", "Result", "Robot", "Summary", "TABLE_SUFFIXES", "join_parts", "plan", "run",
           "run_file", "run_part", "split", "up_to_date"]
