"""Overlap and progress: :class:`Prefetch` reads ahead in a thread of its own,
:class:`Progress` draws a bar on a terminal.
"""

from __future__ import annotations

import contextlib
import sys
import threading
from typing import Any


class Prefetch:
    """Iterates ``iterable`` in a thread of its own, up to ``depth`` items ahead.

    While the caller computes on chunk k, chunk k+1 is read and parsed (pyarrow and numpy
    release the GIL). An exception in the iterable is raised again in the caller, in
    order; :meth:`close` (or leaving the ``with`` block) stops the thread.
    """

    def __init__(self, iterable, depth: int = 1):
        import queue

        self._queue: queue.Queue = queue.Queue(maxsize=depth)
        self._stop = False
        self._thread = threading.Thread(
            target=self._produce, args=(iterable,), name="rnea-reader", daemon=True
        )
        self._thread.start()

    def _produce(self, iterable):
        it = iter(iterable)
        try:
            for item in it:
                self._queue.put((True, item))
                if self._stop:
                    break
        except BaseException as exc:
            self._queue.put((False, exc))
            return
        finally:
            close = getattr(it, "close", None)
            if close is not None:
                close()
        self._queue.put((False, None))

    def __iter__(self):
        while True:
            ok, item = self._queue.get()
            if ok:
                yield item
            elif item is None:
                return
            else:
                raise item

    def close(self):
        import queue

        self._stop = True
        while self._thread.is_alive():  # unblock a pending put
            with contextlib.suppress(queue.Empty):
                self._queue.get(timeout=0.05)
        self._thread.join()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Progress:
    """A progress bar on stderr for a run that lasts, shown only when stderr is a terminal.

    ``update(done, total)`` as the run goes; the bar appears once ``delay`` seconds have
    passed, and :meth:`close` erases it (so that an error line, or the shell prompt, starts
    on a clean line). ``enabled=False`` keeps it off; None asks whether stderr is a tty.
    """

    def __init__(self, label: str = "rnea", enabled: bool | None = None, delay: float = 1.0):
        import time

        self._clock = time.monotonic
        self._start = self._clock()
        self.label = label
        self.delay = delay
        if enabled is None:
            try:
                enabled = sys.stderr.isatty()
            except (AttributeError, ValueError):
                enabled = False
        self.enabled = bool(enabled)
        self._bar: Any = None  # a click progress bar, made once the delay has passed

    def update(self, done: int, total: int):
        if not self.enabled or total <= 0:
            return
        if self._bar is None:
            if self._clock() - self._start < self.delay:
                return
            import click

            self._bar = click.progressbar(
                length=total, label=self.label, file=sys.stderr, show_eta=True, show_percent=True
            )
            self._bar.__enter__()
        self._bar.update(max(0, min(done, total) - self._bar.pos))

    def close(self):
        if self._bar is not None:
            self._bar.finished = True  # click must not print its own final newline
            sys.stderr.write("\r\x1b[2K")
            sys.stderr.flush()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
