"""Types of rnea's CSV number codec (io/_csv/module.cpp over csv.cpp).

Made with ``python -m nanobind.stubgen -m rnea.io._csv``, the array types named: the
bindings take C-contiguous arrays of the dtype each docstring gives (read-only inputs,
outputs written in place).
"""

from collections.abc import Sequence
from typing import Any, TypeAlias

from numpy.typing import NDArray

_In: TypeAlias = NDArray[Any]
_Out: TypeAlias = NDArray[Any]

def csv_lines(buf: _In) -> int:
    """
    Lines in buf (uint8): the newlines, plus one for a last line without its own.
    """

def csv_parse(buf: _In, ncol: int, slot: _In, out: _Out, threads: int) -> int:
    """
    Parse the whole data lines buf (uint8) of ncol fields into out (k, csv_lines(buf)),
    field j into row slot[j] (int32, -1: skipped); the rows parsed, or -1 when the
    piece is not plain (quotes, spaces, blank lines, nan, ragged lines...).
    """

def csv_parse_into(
    buf: _In, ncol: int, offset: _In, step: _In, out: _Out, rows: int, threads: int
) -> int:
    """
    Parse the rows = csv_lines(buf) whole data lines buf (uint8) of ncol fields into
    out (float64, 1-D), field j of line r at out[offset[j] + r * step[j]] (int64;
    offset -1: skipped); the rows parsed, or -1 when the piece is not plain.
    """

def keep_freed_memory(mmap_threshold: int, trim_threshold: int) -> bool:
    """
    glibc's malloc told to serve blocks below mmap_threshold bytes from its heap and
    to keep up to trim_threshold bytes freed at its top (mallopt); False elsewhere.
    """

def interleave(columns: Sequence, out: _Out) -> bool:
    """
    The float64 columns (1-D, any stride, at least out's rows) as the rows of out
    (float64, C-contiguous (rows, len(columns))); True when every value is finite.
    """

def csv_max_field(precision: int) -> int:
    """
    Bytes a value takes at most in csv_format, with its separator (precision 0: shortest).
    """

def csv_format(
    columns: Sequence, lo: int, hi: int, out: _Out, threads: int, precision: int = 0
) -> int:
    """
    Rows lo..hi-1 of the float64 columns (1-D, any stride) as CSV lines (LF) into out
    (uint8, of at least (hi - lo) * len(columns) * csv_max_field(precision) bytes); the
    bytes written. precision 0: shortest round trip laid out as polars does; else
    %.<precision>g.
    """
