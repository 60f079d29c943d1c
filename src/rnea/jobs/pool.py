"""Running a batch (:func:`run`, the entry point): here in this process, or in a pool of
worker processes (a worker that dies is replaced, and its task tried again); on a Dask
cluster through :mod:`rnea.jobs.dask`.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
from dataclasses import replace

from ..io.outputs import separate
from ..threads import cores
from .dask import run_dask
from .plan import (
    ATTEMPTS,
    DASK_SPLIT_BYTES,
    Job,
    Options,
    Result,
    Robot,
    Summary,
    make_out_dir,
    plan,
    run_file,
    up_to_date,
)
from .split import Part, join_parts, run_part, split, splittable

#: A worker process is working on a file (its signal handler cleans up, then exits).
_busy = False


def _worker_signal(signum, frame):
    """A worker told to stop (by the calling process, see :func:`_stop_workers`): the
    file in hand, if any, is abandoned through its clean-up (temporary files removed,
    nothing put in place), then the worker exits."""
    for s in _STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)  # a second signal must not cut the clean-up short
    if not _busy:
        os._exit(128 + signum)
    from ..errors import Terminated

    raise Terminated(signum)


_STOP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


def _worker_init(threads: int, words=()):
    # The parsers and the formatter have threads of their own; share the cores out, as
    # the kernel's threads are.
    import warnings

    import pyarrow

    from ..errors import RneaWarning, warning_line

    # A warning about an input (an RneaWarning) is one line on stderr, in the caller's
    # words (``words``: (argument, word) pairs), as the calling process says it.
    names, other = dict(words), warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, RneaWarning):
            return other(message, category, filename, lineno, file, line)
        # One write per line: the workers share the one stderr.
        sys.stderr.write(warning_line(message.args[0], names) + "\n")
        sys.stderr.flush()

    warnings.simplefilter("always", RneaWarning)
    warnings.showwarning = show

    from .. import threads as setting

    pyarrow.set_cpu_count(threads)
    setting.set(threads)
    # Ctrl-C reaches the whole process group: the calling process alone handles it and
    # stops the workers (a worker leaving on its own would break the pool, which then
    # kills the others by SIGTERM in the middle of their clean-up).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for s in _STOP_SIGNALS:
        signal.signal(s, _worker_signal)


def _task(robot, options, unit):
    return (
        run_part(robot, options, unit) if isinstance(unit, Part) else run_file(robot, options, unit)
    )


def _pool_task(robot, options, unit):
    global _busy
    _busy = True
    try:
        return _task(robot, options, unit)
    except KeyboardInterrupt as exc:
        # Stopped: the file in hand has been cleaned up on the way here; leave, rather
        # than let the pool hand this worker the next file.
        os._exit(128 + getattr(exc, "signum", signal.SIGINT))
    finally:
        _busy = False


def _stop_workers(pool):
    """Tell every worker of ``pool`` to stop at once (SIGTERM: each abandons its file,
    removing its temporary files, and exits), then wait for them."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for p in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            p.terminate()
    for p in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError, AssertionError):
            p.join()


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
    # not safe, and a fresh interpreter per worker is a one-time start-up cost.
    context = multiprocessing.get_context("spawn")
    joiner = _Joiner(units)
    pending = list(units)
    for _attempt in range(1, ATTEMPTS + 1):
        died = []
        with ProcessPoolExecutor(
            max_workers=min(jobs, len(pending)),
            mp_context=context,
            initializer=_worker_init,
            initargs=(threads, options.words),
        ) as pool:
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
            except BaseException:  # Ctrl-C, SIGTERM: stop every file now, commit none
                _stop_workers(pool)
                pool.shutdown(wait=True, cancel_futures=True)
                raise
        pending = died
        if not pending:
            return
    for u in pending:
        job = u.job if isinstance(u, Part) else u
        r = joiner.add(
            u,
            Result(
                job,
                error=f"{job.name}: the worker process died "
                f"{ATTEMPTS} times (killed, or out of memory)",
            ),
        )
        if r is not None:
            report(r)


def run(
    robot,
    inputs,
    out_dir,
    *,
    dump_dir=None,
    options: Options | None = None,
    jobs: int | None = None,
    force: bool = False,
    scheduler: str | None = None,
    split_bytes: int | None = None,
    progress=None,
    connect_timeout: float = 10,
) -> Summary:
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
    make_out_dir(os.path.abspath(out_dir), "output directory")
    if dump_dir is not None:
        make_out_dir(os.path.abspath(dump_dir), "dump directory")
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
        parts = split(job, split_bytes) if splittable(job, split_bytes, options) else []
        units += parts if len(parts) > 1 else [job]
    # Each file is put in place as it is done, on its own (not with an enclosing
    # OutputSet: a failed file leaves the others).
    with separate():
        try:
            _run_units(robot, options, units, jobs, scheduler, connect_timeout, report)
        except BaseException:
            # Interrupted: the parts' staged results go too.
            for stage in {u.stage for u in units if isinstance(u, Part)}:
                shutil.rmtree(stage, ignore_errors=True)
            raise
    return Summary([results[j] for j in jobs_list])


def _run_units(robot, options, units, jobs, scheduler, connect_timeout, report):
    if not units:
        return
    if scheduler is not None:
        if options.threads is None:
            options = replace(options, threads=1)
        run_dask(robot, options, units, scheduler, report, connect_timeout)
        return
    jobs = max(1, min(jobs or cores(), len(units)))
    if jobs == 1:
        _run_serial(robot, options, units, report)
    else:
        threads = options.threads or max(1, cores() // jobs)
        _run_pool(robot, replace(options, threads=threads), units, jobs, threads, report)


__all__ = ["Job", "Options", "Result", "Robot", "Summary", "run"]
