"""The CSV number codec of the file jobs, :mod:`rnea.io._csv` (C++, built when rnea is
installed): CSV numbers in and out without pyarrow or polars.

The parser takes the plain pieces only (every line of ``ncol`` decimal fields, no quotes,
blanks or spaces) and answers None for any other, which the reader then hands to pyarrow,
so that what is an error, and its message, stay pyarrow's and rnea's. Numbers are read
correctly rounded (fast_float) and written as the shortest digits that read back to the
same double, in polars' layout (Dragonbox), or to ``precision`` significant digits as
``"%.{p}g"``. Every call releases the GIL; ``threads`` parts of a call run side by side.
"""

from __future__ import annotations

import numpy as np

from . import _csv

#: Blocks below this many bytes come from malloc's heap (glibc's largest such setting).
HEAP_BLOCK_BYTES = 32 << 20
#: Freed bytes malloc keeps at the top of its heap before it gives them back.
HEAP_KEEP_BYTES = 256 << 20
_kept = False


def keep_freed_memory() -> None:
    """Once per process: glibc's malloc keeps the memory a file job frees for its next
    chunk, instead of handing each block of some MB back to the system and faulting in
    fresh zeroed pages for the next (which costs more than parsing the numbers into
    them). The peak stays the job's own; elsewhere than glibc, nothing changes."""
    global _kept
    if not _kept:
        _kept = True
        _csv.keep_freed_memory(HEAP_BLOCK_BYTES, HEAP_KEEP_BYTES)


def max_field(precision: int | None = None) -> int:
    """Bytes a value takes at most in :func:`format_rows`, with its separator."""
    return _csv.csv_max_field(precision or 0)


def parse(piece, ncol: int, slot: np.ndarray, nout: int, threads: int = 1) -> np.ndarray | None:
    """The data lines ``piece`` (bytes-like, whole lines) of a table of ``ncol`` fields as
    an (nout, rows) float64 array, field j in row ``slot[j]`` (-1: skipped); None when the
    piece is not plain (the caller then parses it in full)."""
    data = np.frombuffer(memoryview(piece), dtype=np.uint8)
    rows = _csv.csv_lines(data)
    out = np.empty((nout, rows))
    slot = np.ascontiguousarray(slot, dtype=np.int32)
    got = _csv.csv_parse(data, ncol, slot, out, threads)
    if got < 0:
        return None
    return out[:, :got]


def lines(piece) -> int:
    """The lines of ``piece`` (bytes-like): its newlines, plus one for a last line without
    its own."""
    return _csv.csv_lines(np.frombuffer(memoryview(piece), dtype=np.uint8))


def parse_blocks(
    piece, ncol: int, fields: list, threads: int = 1, rows: int | None = None
) -> list | None:
    """The data lines ``piece`` (bytes-like, whole lines) of a table of ``ncol`` fields as
    row-major blocks, one per entry of ``fields`` (lists of field indices, each field in
    one entry at most): block b is a C-contiguous (rows, len(fields[b])) float64 array, its
    column k field fields[b][k]; the blocks share one allocation. None when the piece is
    not plain (the caller then parses it in full). ``rows``: :func:`lines` of the piece, if
    the caller has counted them."""
    data = np.frombuffer(memoryview(piece), dtype=np.uint8)
    if rows is None:
        rows = _csv.csv_lines(data)
    flat = np.empty(rows * sum(len(f) for f in fields))
    offset = np.full(ncol, -1, dtype=np.int64)
    step = np.ones(ncol, dtype=np.int64)
    bounds, base = [], 0
    for f in fields:
        offset[f] = base + np.arange(len(f))
        step[f] = len(f)
        bounds.append((base, len(f)))
        base += rows * len(f)
    if _csv.csv_parse_into(data, ncol, offset, step, flat, rows, threads) < 0:
        return None
    return [flat[b : b + rows * w].reshape(rows, w) for b, w in bounds]


def interleave(columns: list, out: np.ndarray) -> bool:
    """The float64 columns (rows,), of any stride, as the rows of ``out`` (a C-contiguous
    (rows, len(columns)) float64 array); True when every value is finite."""
    return _csv.interleave(columns, out)


def format_rows(
    columns: list, lo: int, hi: int, buf: np.ndarray, threads: int = 1, precision: int | None = None
) -> memoryview:
    """Rows lo..hi-1 of the float64 columns (rows,), of any stride, as CSV lines, in
    ``buf`` (uint8, of at least (hi - lo) * len(columns) * :func:`max_field` (precision)
    bytes): the shortest
    round trip in polars' layout, or ``precision`` significant digits as ``"%.{p}g"``;
    a view of what was written."""
    n = _csv.csv_format(columns, lo, hi, buf, threads, precision or 0)
    return buf.data[:n]
