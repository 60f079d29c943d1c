"""stdout as a stream that writes everything it is given, or raises.

Under ``python -u`` or ``PYTHONUNBUFFERED`` (common in containers and CI),
``sys.stdout.buffer`` is the raw file, whose ``write`` may take only part of its argument:
a pipe whose reader went away while the write waited, or a signal. Python's text layer and
pyarrow ignore the count, so the rest of a table would be dropped without an error. A
buffered writer over the raw file loops until everything is written, or raises.
"""

from __future__ import annotations

import io
import os
import sys

_made: dict = {}  # id of a raw stdout -> the buffered writer made over it (kept: never closed)


def stdout_buffer():
    """sys.stdout's binary stream, buffered (a :class:`io.BufferedWriter`, or whatever
    buffered stream sys.stdout already has)."""
    buf = sys.stdout.buffer
    if isinstance(buf, io.BufferedIOBase):
        return buf
    made = _made.get(id(buf))
    if made is None or made.raw is not buf:
        made = _made[id(buf)] = io.BufferedWriter(buf)
    return made


def buffer_stdout():
    """Give sys.stdout a buffered binary layer if it has a raw one (see the module), the
    text layer writing through to it; the command line calls this first."""
    out = sys.stdout
    if out is None or isinstance(getattr(out, "buffer", None), io.BufferedIOBase):
        return
    sys.stdout = io.TextIOWrapper(
        stdout_buffer(),
        encoding=out.encoding,
        errors=out.errors,
        newline=None if os.name == "nt" else "\n",
        line_buffering=out.line_buffering,
        write_through=True,
    )
