"""The one thread setting of rnea: how many threads the compiled core and the CSV codec use.

A call that names no thread count (``threads=None``) uses the count given to :func:`set`
(:func:`rnea.kernel.dynamics.set_threads` for users; a batch's worker process sets its share
of the cores), else every core this process may run on (:func:`cores`). A count is never
more than the cores (:func:`worker_count`).
"""

from __future__ import annotations

import os
from numbers import Integral

from .errors import RneaError

_setting: int | None = None  # set()'s count; None: every core


def cores() -> int:
    """The cores this process may run on (its CPU affinity, where the platform has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def checked(threads) -> int | None:
    """``threads`` as a whole number >= 1 (or None), else a one-line :class:`RneaError`:
    1.5, "2" or True are no thread counts."""
    if threads is None:
        return None
    # numpy's integers are Integral, its bool_ is not; bool is, but is no count.
    if isinstance(threads, bool) or not isinstance(threads, Integral) or threads < 1:
        raise RneaError(f"threads must be a whole number >= 1 (or None), got {threads!r}")
    return int(threads)


def set(threads: int | None) -> int:
    """Use ``threads`` threads when a call says none (None: every core this process may
    use); returns the count such calls will use, at most :func:`cores`."""
    global _setting
    _setting = checked(threads)
    return worker_count(None)


def get() -> int | None:
    """The count given to :func:`set`, None when none was (every core)."""
    return _setting


def worker_count(threads: int | None) -> int:
    """The threads one compiled call runs on: ``threads`` (checked), else the setting,
    else every core; at most :func:`cores`."""
    n = cores()
    threads = checked(threads)
    if threads is None:
        threads = _setting
        if threads is None:
            return n
    return min(threads, n)


def codec_threads() -> int:
    """Threads for one CSV parse or format call of a file job: half the setting (else of
    :func:`cores`), at least one. A job parses in its reader's thread and formats in its
    writer's while the kernel computes: three stages side by side, which on every core
    each would only take turns (and spend the difference switching)."""
    return max(1, (_setting if _setting is not None else cores()) // 2)
