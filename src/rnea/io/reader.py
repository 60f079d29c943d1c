"""Reading trajectory tables, streamed in chunks (:class:`TableReader`, :class:`Chunk`).

Formats by file name: ``.csv`` (also ``.csv.gz``) and ``.parquet``; ``-`` is stdin (CSV,
gzip detected by its magic bytes). Reading cuts the file at line ends into pieces of a few
MB. A piece of plain numbers goes through the compiled CSV codec
(:mod:`rnea.io.codec`); any other piece through pyarrow's multi-threaded CSV parser,
which gives the same numbers. Every problem is raised as a one-line
:class:`TrajectoryError` naming the file, the line and row, and the column.
"""

from __future__ import annotations

import contextlib
import csv
import gzip
import io
import os
import re
import shutil
import stat
import sys
import tempfile
import zlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import TrajectoryError
from ..threads import codec_threads
from . import codec
from .progress import Prefetch

CHUNK_BYTES = 4 << 20  # CSV bytes per chunk: about 12k rows of an 18-column trajectory
#: Buffers the CSV pieces take turns in: one being parsed, one read ahead waiting, one
#: being read (see :meth:`TableReader._pieces`).
PIECE_BUFFERS = 3
PARQUET_BATCH_ROWS = 65536
#: A Parquet file is read through a buffer of this size per column, rather than
#: pre-buffered: a row group's columns would else be read whole, as stored, before its
#: first batch is decoded (the whole file, for a file of one row group). Smaller than a
#: page (pyarrow writes pages of 1 MB): the page headers come through it, each page's
#: body is read straight into the page's own buffer, not copied out of this one.
PARQUET_BUFFER_BYTES = 64 << 10
_NUMBER = re.compile(
    # One way to match each digit run (\d+\.?\d* would try every split of a long run of
    # digits: quadratic time on a long bad cell).
    r"^\s*[+-]?((\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?|nan|inf|infinity)\s*$",
    re.IGNORECASE | re.ASCII,
)  # ASCII: the parser takes no other digits, such as '１'


def display_name(source) -> str:
    if isinstance(source, ArrowSource):
        return source.name
    return "<stdin>" if str(source) == "-" else shown(source)


@dataclass(frozen=True)
class ArrowSource:
    """A table in memory (a pyarrow Table) read as a file would be: the Python table API
    (:mod:`rnea.jobs.frames`) and the OpenSim reader hand their tables to the jobs so.
    ``name`` is what messages call it; ``in_degrees``: its angles are in degrees (an
    OpenSim header's ``inDegrees=yes``)."""

    table: object
    name: str = "<table>"
    in_degrees: bool = False
    opensim: bool = False  # columns named by OpenSim's conventions (coordinates)


def is_opensim(path) -> bool:
    return str(path).lower().endswith((".mot", ".sto"))


#: The inputs being read now (their display names), for a message that has no other
#: place to name, such as running out of memory.
open_inputs: list = []
#: Every input a CLI command opened (closed ones too), while one runs (else None): an
#: error after the reader closed (out of memory in the computation) still names its table.
used_inputs: list | None = None


def is_bag(path) -> bool:
    """A ROS bag by its name: ``.bag``, ``.mcap``, ``.db3``, or a directory holding a
    ``metadata.yaml`` (ROS 2); read by :mod:`rnea.io.bags`."""
    p = str(path)
    if p.lower().endswith((".bag", ".mcap", ".db3")):
        return True
    return os.path.isdir(p) and os.path.isfile(os.path.join(p, "metadata.yaml"))


def is_parquet(path) -> bool:
    return str(path).lower().endswith((".parquet", ".pq"))


# ---------------------------------------------------------------------------------------
# Reading


#: The longest line (header or data row) a CSV input may have, in bytes: a longer one is an
#: error naming its line, so that a file of one endless line (or a gzip of zeros) is
#: refused after this many bytes instead of being collected whole.
MAX_LINE_BYTES = 1 << 20
# The csv module's own limit (128 KiB a field) would otherwise be hit first, as a traceback.
csv.field_size_limit(max(csv.field_size_limit(), 16 * MAX_LINE_BYTES))


def _spool(stream, prefix: str = "rnea-stdin-") -> str:
    """A non-seekable input (stdin, a pipe, a FIFO) copied to a temporary file, read once
    from its start, so that the table can be read in pieces and errors located by
    re-reading it. The format is sniffed from the first bytes, not by opening it again."""
    magic = stream.read(4) or b""
    # pyarrow decides on decompression by the file name, so gzip gets a .gz name.
    suffix = ".csv.gz" if magic[:2] == b"\x1f\x8b" else ".parquet" if magic == b"PAR1" else ".csv"
    fd, path = tempfile.mkstemp(prefix=prefix, suffix=suffix)
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(magic)
            shutil.copyfileobj(stream, out, 1 << 20)
    except BaseException:
        os.unlink(path)
        raise
    return path


def _spool_stdin() -> str:
    return _spool(sys.stdin.buffer)


def _open_text(path: str):
    raw = open(path, "rb")  # noqa: SIM115 (returned wrapped, closed by the caller)
    try:
        magic = raw.peek(2)[:2]
    except BaseException:
        raw.close()
        raise
    stream: io.BufferedIOBase = raw
    if magic == b"\x1f\x8b":
        stream = gzip.GzipFile(fileobj=raw, mode="rb")
    return io.TextIOWrapper(stream, encoding="utf-8-sig", newline="")


def shown(text) -> str:
    """``text`` from a user's file, for a message: control characters (a tab, an escape
    sequence, a NUL) as backslash escapes, never raw on the terminal."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(
        ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii") for ch in text
    )


def _line_end(buf, lo: int, hi: int) -> int:
    """The index just after the first line end (LF, CR or CRLF) in buf[lo:hi], or -1.
    A CR at hi - 1 counts only when the caller knows no LF follows (-2 asks for more)."""
    n = buf.find(b"\n", lo, hi)
    r = buf.find(b"\r", lo, n if n >= 0 else hi)
    if r < 0:
        return n + 1 if n >= 0 else -1
    if r + 1 == hi:
        return -2
    return r + 2 if buf[r + 1] == 10 else r + 1


def _last_line_end(buf, lo: int, hi: int) -> int:
    """The index just after the last LF or CR in buf[lo:hi] (lo when there is none)."""
    n = buf.rfind(b"\n", lo, hi)  # a CR only counts after the last LF: look there only
    return max(n, buf.rfind(b"\r", n + 1 if n >= 0 else lo, hi), lo - 1) + 1


_LONE_CR = re.compile(rb"\r(?!\n)")


def _lf_lines(piece):
    """piece (whole lines, bytes-like) with every line ending in LF or CRLF, the two the
    parsers cut at: a CR alone (old Mac files, or mixed) becomes LF, so that no row is
    joined to the next. (The codec's parser refuses a lone CR itself: only the pieces it
    hands back come here.)"""
    if _LONE_CR.search(piece) is None:  # a literal first byte: found at memchr's speed
        return piece
    return bytes(piece).replace(b"\r\n", b"\n").replace(b"\r", b"\n")


def float_column(col) -> np.ndarray:
    """A float64 pyarrow Array or ChunkedArray without nulls as numpy (read-only; a view
    of a single chunk). pyarrow's own to_numpy imports pandas: a fifth of a second of
    start-up for nothing."""
    chunks = getattr(col, "chunks", None)
    parts = [
        np.frombuffer(c.buffers()[1], dtype=np.float64, count=len(c), offset=c.offset * 8)
        for c in (chunks if chunks is not None else [col])
        if len(c)
    ]
    if len(parts) == 1:
        return parts[0]
    return np.concatenate(parts) if parts else np.empty(0)


# White space other than one tab between two values.
_ODD_BLANKS = re.compile(rb"[ \f\v]|\t\t|^\t|\t$", re.MULTILINE)
_TAB_TO_COMMA = bytes.maketrans(b"\t", b",")


def _spaced_to_csv(piece) -> bytes:
    """Whole lines of values between white space (an OpenSim table's rows) as CSV: the
    same numbers, parsed by the same parsers as a CSV table's. A piece of single tabs
    (as OpenSim writes) is translated in place; other white space a line at a time (a
    regular expression's substitution would hold some ten times the piece)."""
    piece = bytes(piece)
    if b"\r" in piece:
        piece = piece.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if _ODD_BLANKS.search(piece) is None:
        return piece.translate(_TAB_TO_COMMA)
    return b"\n".join([b",".join(line.split()) for line in piece.split(b"\n")])


@dataclass
class Chunk:
    """``rows`` consecutive data rows starting at data row ``start`` (0-based).

    ``columns`` maps each requested column name to a float64 array of shape (rows,).
    """

    start: int
    rows: int
    columns: dict
    #: {names (a tuple): (rows, len(names)) C-contiguous float64 block} of the groups the
    #: parser laid out row by row (see :meth:`TableReader.chunks`); ``columns`` then holds
    #: views of them.
    blocks: dict | None = None

    def block(self, names) -> np.ndarray:
        """The columns ``names`` as one C-contiguous (rows, len(names)) float64 array: the
        parser's own block when it laid them out so (handed out once: the caller may
        change it in place), else a new one."""
        got = self.blocks.pop(tuple(names), None) if self.blocks else None
        if got is not None:
            return got
        if not self.rows:
            return np.empty((0, len(names)))
        return np.column_stack([self.columns[c] for c in names])


def _row_layout(wanted: list, groups) -> list:
    """The blocks a plain piece is parsed into (tuples of names): each of ``groups`` whose
    columns are wanted, distinct and in no earlier block, then every other wanted column
    alone."""
    placed: set = set()
    out = []
    for names in groups or ():
        names = tuple(names)
        distinct = len(set(names)) == len(names) and placed.isdisjoint(names)
        if names and distinct and all(c in wanted for c in names):
            out.append(names)
            placed.update(names)
    return out + [(c,) for c in wanted if c not in placed]


def _blocks_chunk(start: int, laid: list, blocks: list) -> Chunk:
    rows = blocks[0].shape[0] if blocks else 0
    columns = {c: b[:, k] for names, b in zip(laid, blocks) for k, c in enumerate(names)}
    return Chunk(start, rows, columns, dict(zip(laid, blocks)))


def estimate_rows(path, parquet: bool) -> int:
    """About how many data rows the file has: exact for Parquet; for CSV an upper estimate
    from the file size (see :meth:`TableReader.rows_hint`)."""
    if parquet:
        import pyarrow.parquet as pq

        try:
            return pq.ParquetFile(path).metadata.num_rows
        except Exception:
            return 0
    # A row holds at least 3 numbers and 3 separators per joint, and gzip packs text
    # of numbers about 2.5 to 1.
    return os.path.getsize(path) * (3 if str(path).lower().endswith(".gz") else 1) // 32


class TableReader:
    """A trajectory table opened for streaming.

    ``header`` is the list of column names (stripped). :meth:`chunks` yields :class:`Chunk`
    objects holding the float64 columns named in ``wanted``.
    """

    def __init__(self, source, *, allow_nonfinite: bool = False):
        self.source = display_name(source)
        self.allow_nonfinite = allow_nonfinite
        self._tmp = None
        self._arrow: Any = None  # a pyarrow Table
        #: Angles in degrees (an OpenSim file's inDegrees=yes), for the jobs to convert.
        self.in_degrees = False
        self.opensim = False
        #: (done, total) so far: bytes of the file for CSV, rows for Parquet.
        self.progress = (0, 0)
        #: CSV bytes per chunk (a job writing much per row does better with more).
        self.chunk_bytes = CHUNK_BYTES
        open_inputs.append(self.source)
        if used_inputs is not None:
            used_inputs.append(self.source)
        bag = getattr(source, "arrow_source", None)  # a ROS bag: rnea.io.bags.BagInput
        if bag is not None:
            try:
                source = bag()
            except BaseException:
                self.close()
                raise
        #: An OpenSim file's layout (rnea.io.opensim.Layout): its rows are streamed as CSV's.
        self._layout = None
        if isinstance(source, ArrowSource):
            self._arrow = source.table
            self.in_degrees = source.in_degrees
            self.opensim = source.opensim
            self.path = None
            self.parquet = True  # locations as "row N", columns typed
            try:
                self.header = [str(c) for c in self._arrow.column_names]
                self._check_duplicates()
            except BaseException:
                self.close()
                raise
            return
        codec.keep_freed_memory()  # a file is read in chunks of fresh arrays
        try:
            if str(source) == "-":
                self._tmp = self.path = _spool_stdin()
            else:
                self.path = str(source)
                if os.path.isdir(self.path):
                    raise TrajectoryError("is a directory, expected a trajectory file", self.source)
                with open(self.path, "rb") as f:
                    # A pipe, a FIFO, /dev/stdin or <(...) can be read only once: it is
                    # copied as it is read, and the copy read as a file.
                    if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                        self._tmp = self.path = _spool(f, "rnea-input-")
        except OSError as exc:
            self.close()
            raise TrajectoryError(
                f"cannot read: {getattr(exc, 'strerror', None) or exc}", self.source
            ) from None
        except BaseException:
            self.close()
            raise
        self.parquet = is_parquet(self.path)
        try:
            if is_opensim(source) and str(source) != "-":
                from .opensim import read_layout

                self.parquet = False
                self._layout = read_layout(self.path, self.source, MAX_LINE_BYTES)
                self.header = list(self._layout.header)
                self.in_degrees, self.opensim = self._layout.in_degrees, True
            else:
                self.header = self._read_header()
            self._check_duplicates()
        except BaseException:
            self.close()  # no caller will: the spooled copy of stdin would stay in /tmp
            raise

    def _check_duplicates(self):
        seen = set()
        for j, name in enumerate(self.header):
            if name in seen:
                raise TrajectoryError(
                    f"duplicate column name '{shown(name)}' (columns "
                    f"{self.header.index(name) + 1} and {j + 1})",
                    self.source,
                    "header",
                )
            seen.add(name)

    def rows_hint(self) -> int:
        """About how many data rows the table has (exact for Parquet; for CSV an upper
        estimate from the file size), to choose between quick and long-run set-ups."""
        if self._arrow is not None:
            return self._arrow.num_rows
        return estimate_rows(self.path, self.parquet)

    def close(self):
        with contextlib.suppress(ValueError):
            open_inputs.remove(self.source)
        if self._tmp:
            with contextlib.suppress(OSError):
                os.unlink(self._tmp)
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _read_header(self) -> list[str]:
        assert self.path is not None  # a file's table
        if self.parquet:
            import pyarrow.parquet as pq

            try:
                return [str(c) for c in pq.ParquetFile(self.path).schema_arrow.names]
            except Exception as exc:
                raise TrajectoryError(
                    f"not a readable Parquet file ({self._said(exc)})", self.source
                ) from None
        with open(self.path, "rb") as f:
            gzipped = f.read(2) == b"\x1f\x8b"
        # pyarrow decompresses by the name, so name and content must agree.
        if gzipped and not self.path.lower().endswith(".gz"):
            raise TrajectoryError(
                "gzip-compressed, but the name does not end in .gz "
                "(rename it to *.csv.gz, or pipe it to stdin)",
                self.source,
            )
        if not gzipped and self.path.lower().endswith(".gz") and os.path.getsize(self.path):
            raise TrajectoryError(
                "the name ends in .gz, but the file is not gzip-compressed", self.source
            )
        try:
            with _open_text(self.path) as f:
                # Bounded: a file of one endless line is refused, not read whole.
                first = f.readline(MAX_LINE_BYTES + 1)
        except (OSError, EOFError, zlib.error) as exc:
            raise TrajectoryError(
                f"cannot read: {getattr(exc, 'strerror', None) or exc}", self.source
            ) from None
        except UnicodeDecodeError as exc:
            raise TrajectoryError(
                f"cannot read as UTF-8 CSV text ({exc.reason} at byte {exc.start})",
                self.source,
                "header",
            ) from None
        if len(first.encode("utf-8", "surrogatepass")) > MAX_LINE_BYTES:
            raise self._too_long(1)
        if not first.strip():
            raise TrajectoryError(
                "empty input: expected a header row such as q1,...,qd1,...", self.source
            )
        try:
            return [c.strip() for c in next(csv.reader([first.rstrip("\r\n")]))]
        except csv.Error as exc:
            raise TrajectoryError(
                f"cannot parse the header ({exc})", self.source, "line 1"
            ) from None

    def _said(self, exc) -> str:
        """An inner exception's text for a message: the user's file name, never that of a
        spooled copy."""
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        return text.replace(self._tmp, self.source) if self._tmp else text

    def _too_long(self, line) -> TrajectoryError:
        return TrajectoryError(
            f"line longer than {MAX_LINE_BYTES} bytes (the limit for a header or a data line)",
            self.source,
            f"line {line}",
        )

    def chunks(self, wanted: list[str], chunk_bytes: int | None = None, groups=None):
        """Yield :class:`Chunk` objects with the ``wanted`` columns, in file order.

        ``groups``: lists of wanted names that the caller takes as (rows, k) arrays
        (:meth:`Chunk.block`); a plain CSV piece is parsed straight into them (no copy),
        each group whose columns no earlier group has.

        The file is cut at line ends into pieces of about ``chunk_bytes`` (default
        :attr:`chunk_bytes`), and each piece is parsed on every core, by the CSV codec
        when the piece is plain, else by pyarrow's parser: memory stays bounded by the
        piece size (pyarrow's streaming reader would parse on one core).
        ``progress`` is (bytes of the file consumed, its size) after each chunk.
        """
        if self.parquet:
            yield from self._parquet_chunks(wanted, groups)
            return
        chunk_bytes = chunk_bytes or self.chunk_bytes
        slot = np.full(len(self.header), -1, dtype=np.int32)
        for k, c in enumerate(wanted):
            slot[self.header.index(c)] = k
        threads = codec_threads()
        general = None
        start = 0
        layout = self._layout
        laid = _row_layout(wanted, groups)
        fields = [[self.header.index(c) for c in names] for names in laid]
        # The file is read (and a .gz inflated) one piece ahead, in a thread of its own: the
        # parse, the longest stage of a CSV job, then has this thread to itself.
        pieces = Prefetch(self._pieces(chunk_bytes), depth=1)
        try:
            for piece, rows in pieces:
                if layout is not None:
                    piece, rows = _spaced_to_csv(piece), None
                # Only finite numbers come through the plain parser: no check needed.
                if groups:
                    got = codec.parse_blocks(piece, len(self.header), fields, threads, rows)
                    chunk = None if got is None else _blocks_chunk(start, laid, got)
                else:
                    block = codec.parse(piece, len(self.header), slot, len(wanted), threads)
                    chunk = (
                        None
                        if block is None
                        else Chunk(start, block.shape[1], dict(zip(wanted, block)))
                    )
                if chunk is None:
                    general = general or self._general_parser(wanted, chunk_bytes)
                    chunk = self._checked(start, *general(_lf_lines(piece), start))
                yield chunk
                start += chunk.rows
            if layout is not None and layout.rows is not None and layout.rows != start:
                raise TrajectoryError(
                    f"nRows={layout.rows} in the header, but {start} data rows", self.source
                )
        except MemoryError:
            raise TrajectoryError(f"out of memory (after data row {start})", self.source) from None
        except (OSError, EOFError, zlib.error) as exc:  # a truncated or corrupt gzip stream
            raise TrajectoryError(
                f"cannot read (after data row {start}): {self._said(exc)}", self.source
            ) from None
        finally:
            pieces.close()

    def _general_parser(self, wanted, chunk_bytes):
        """``parse(piece, start) -> (rows, columns)`` by pyarrow's multi-threaded parser,
        which takes every CSV (quotes, spaces, nan, blank lines) and says what is wrong."""
        import pyarrow as pa
        import pyarrow.csv as pc

        read = pc.ReadOptions(
            column_names=self.header,
            use_threads=True,
            block_size=max(1 << 16, min(chunk_bytes // 4, 4 << 20)),
        )
        convert = pc.ConvertOptions(
            column_types={c: pa.float64() for c in wanted},
            include_columns=list(wanted),
            null_values=[],
            strings_can_be_null=False,
            quoted_strings_can_be_null=False,
        )

        def parse(piece, start):
            try:
                table = pc.read_csv(pa.py_buffer(piece), read_options=read, convert_options=convert)
            except pa.ArrowInvalid as exc:
                raise self._locate(wanted, start, str(exc)) from None
            return table.num_rows, {c: float_column(table.column(c)) for c in wanted}

        return parse

    def _pieces(self, size: int):
        assert self.path is not None  # a CSV file's table
        """The bytes after the header line, in whole lines of about ``size`` bytes each,
        as (piece, its :func:`rnea.io.codec.lines`).

        Lines end in LF, CRLF or CR (pieces are cut after any of them; the codec's parser
        takes LF and CRLF, and hands back a piece with a CR alone, which
        :func:`_lf_lines` then gives the general parser with LF instead). The pieces
        take turns in :data:`PIECE_BUFFERS` buffers, reused (fresh ones would cost a page
        fault per 4 kB read): the caller has parsed a piece (into arrays of its own) before
        it asks for the next, and :meth:`chunks` reads one piece ahead, so that a piece's
        buffer is written again only once the two after it are out. A line longer than
        :data:`MAX_LINE_BYTES` is an error (memory and time stay linear in the file).
        """
        with open(self.path, "rb") as raw:
            self.progress = (0, os.fstat(raw.fileno()).st_size)
            f = gzip.GzipFile(fileobj=raw, mode="rb") if self.path.lower().endswith(".gz") else raw
            slots = [bytearray(size)]  # the buffers, made as the file proves long enough
            slot = 0
            buf = slots[0]
            view = memoryview(buf)
            keep = 0  # bytes at the start of buf carried over: a line begun, not ended
            offset = 0  # bytes of the file before buf[0]
            header_done = False
            if self._layout is not None:  # an OpenSim file: its rows start after its header
                offset = self._layout.offset
                raw.seek(offset)
                header_done = True
            while True:
                if len(buf) - keep < size // 2:  # a long line: room by doubling (linear)
                    buf = slots[slot] = buf[:keep] + bytearray(len(buf))
                    view = memoryview(buf)
                end = keep
                while end < len(buf):
                    got = f.readinto(view[end:])
                    if not got:
                        break
                    end += got
                eof = end < len(buf)
                lo = 0
                if not header_done:
                    lo = _line_end(buf, 0, end)
                    if lo == -2 and eof:
                        lo = end
                    if lo < 0:  # the header line goes on (or has no final line end)
                        if eof:
                            return
                        if end > MAX_LINE_BYTES:
                            raise self._too_long(1)
                        keep = end
                        continue
                    header_done = True
                cut = end if eof else _last_line_end(buf, lo, end)
                self._check_line_lengths(buf, lo, end, offset)
                self.progress = (raw.tell(), self.progress[1])
                if cut > lo:
                    # Parsed by the caller before it asks for more; its lines counted
                    # here, off the parser's thread.
                    yield view[lo:cut], codec.lines(view[lo:cut])
                if eof:
                    return
                slot = (slot + 1) % PIECE_BUFFERS
                if slot == len(slots):
                    slots.append(bytearray(len(buf)))
                elif len(slots[slot]) < len(buf):
                    slots[slot] = bytearray(len(buf))
                slots[slot][: end - cut] = view[cut:end]
                buf = slots[slot]
                view = memoryview(buf)
                keep = end - cut
                offset += cut

    def _check_line_lengths(self, buf, lo: int, hi: int, offset: int):
        """Error if a line in buf[lo:hi] is longer than :data:`MAX_LINE_BYTES`. Such a line
        spans a whole aligned window of half that size without a line end, so a find per
        window suffices on good data."""
        half = max(1, MAX_LINE_BYTES // 2)
        for w in range(lo, hi, half):
            if w + half > hi:
                if hi - lo <= MAX_LINE_BYTES:
                    return
                w = hi - half
            if buf.find(b"\n", w, w + half) >= 0 or buf.find(b"\r", w, w + half) >= 0:
                continue
            start = _last_line_end(buf, lo, w)
            stop = hi
            for sep in (b"\n", b"\r"):
                k = buf.find(sep, w, hi)
                if k >= 0:
                    stop = min(stop, k)
            if stop - start > MAX_LINE_BYTES:
                raise self._too_long(self._line_at(offset + start))

    def _line_at(self, pos: int):
        assert self.path is not None  # a CSV file's table
        """The line number of the byte at ``pos`` of the (decompressed) file (error path)."""
        try:
            with open(self.path, "rb") as raw:
                f = (
                    gzip.GzipFile(fileobj=raw, mode="rb")
                    if self.path.lower().endswith(".gz")
                    else raw
                )
                line, prev_cr = 1, False
                while pos > 0:
                    data = f.read(min(pos, 16 << 20))
                    if not data:
                        break
                    pos -= len(data)
                    line += data.count(b"\n") + data.count(b"\r") - data.count(b"\r\n")
                    line -= prev_cr and data[:1] == b"\n"  # a CRLF across two blocks
                    prev_cr = data[-1:] == b"\r"
        except (OSError, EOFError, zlib.error):
            return "?"
        return line

    def _parquet_chunks(self, wanted, groups=None):
        # The groups of several columns, laid out row by row as the CSV parser does.
        laid = [names for names in _row_layout(wanted, groups) if len(names) > 1]
        alone = [c for c in wanted if not any(c in names for names in laid)]
        for start, rows, cols in self.parquet_columns(wanted):
            yield self._blocks(start, rows, cols, laid, alone)

    def parquet_columns(self, wanted, batch_rows: int | None = None):
        """The ``wanted`` columns of a Parquet file (or an in-memory table) in batches of
        ``batch_rows``: (first data row, rows, {name: (rows,) float64}), each column a
        read-only view of the batch pyarrow decoded (no copy when it is float64 already).
        A column of another type is cast to float64; one that cannot be, or a missing
        value, is an error naming its row and column. Values are not checked to be
        finite (:meth:`chunks` checks them)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        batch_rows = batch_rows or PARQUET_BATCH_ROWS
        start = 0
        try:
            if self._arrow is not None:
                self.progress = (0, self._arrow.num_rows)
                batches = self._arrow.select(list(wanted)).to_batches(batch_rows)
            else:
                pf = pq.ParquetFile(self.path, buffer_size=PARQUET_BUFFER_BYTES, pre_buffer=False)
                self.progress = (0, pf.metadata.num_rows)
                batches = pf.iter_batches(batch_size=batch_rows, columns=list(wanted))
            f64 = pa.float64()
            for batch in batches:
                cols = {}
                for c in wanted:
                    col = batch.column(c)
                    try:
                        col = col if col.type == f64 else col.cast(f64)
                    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
                        raise TrajectoryError(
                            f"expected numbers, column has type {col.type}",
                            self.source,
                            f"column {c}",
                        ) from None
                    if col.null_count:
                        row = (
                            start
                            + int(np.flatnonzero(col.is_null().to_numpy(zero_copy_only=False))[0])
                            + 1
                        )
                        raise TrajectoryError(
                            "missing value", self.source, f"row {row}, column {c}"
                        )
                    cols[c] = float_column(col)
                self.progress = (start + batch.num_rows, self.progress[1])
                yield start, batch.num_rows, cols
                start += batch.num_rows
        except (pa.ArrowInvalid, OSError) as exc:
            raise TrajectoryError(f"cannot read Parquet ({self._said(exc)})", self.source) from None

    def _blocks(self, start: int, rows: int, cols: dict, laid: list, alone: list) -> Chunk:
        """:meth:`_checked`, with the groups ``laid`` (tuples of names) copied into
        row-major blocks (:meth:`Chunk.block`) by the codec, which checks their values as
        it copies them (a value not finite: :meth:`_checked` names the first)."""
        if not laid:
            return self._checked(start, rows, cols)
        blocks, finite = {}, True
        for names in laid:
            blocks[names] = np.empty((rows, len(names)))
            finite = codec.interleave([cols[c] for c in names], blocks[names]) and finite
        if not self.allow_nonfinite and not (
            finite and all(np.isfinite(cols[c]).all() for c in alone)
        ):
            self._checked(start, rows, cols)
        return Chunk(start, rows, cols, blocks)

    def check_finite(self, start: int, rows: int, cols: dict) -> None:
        """The error :meth:`chunks` raises for the first value of ``cols`` ({name: (rows,)
        array} of the data rows from ``start``, in the order read) that is not finite;
        nothing with ``allow_nonfinite``."""
        self._checked(start, rows, cols)

    def _checked(self, start: int, rows: int, cols: dict) -> Chunk:
        if not self.allow_nonfinite:
            for name, a in cols.items():
                bad = ~np.isfinite(a)
                if bad.any():
                    r = int(np.flatnonzero(bad)[0])
                    where = (
                        f"row {start + r + 1}, column {name}"
                        if self.parquet
                        else f"line {self.line_of_row(start + r)} (row {start + r + 1}), "
                        f"column {name}"
                    )
                    raise TrajectoryError(
                        f"value {float(a[r])!r} is not finite (use "
                        "`allow_nonfinite` to let NaN and infinity through)",
                        self.source,
                        where,
                        params=("allow_nonfinite",),
                    )
        return Chunk(start, rows, cols)

    def _data_lines(self):
        """(data row, line number, fields) of each data row, skipping blank lines as the
        parser does (error paths only: this is the slow csv module)."""
        if self._layout is not None:
            yield from self._spaced_lines()
            return
        with _open_text(self.path) as f:
            rows = csv.reader(f)
            try:
                next(rows, None)
                r = 0
                line = rows.line_num + 1  # where the next record starts
                for fields in rows:
                    if fields:
                        # A quoted cell may hold line ends: the record's first line.
                        yield r, line, fields
                        r += 1
                    line = rows.line_num + 1
            except csv.Error as exc:
                raise TrajectoryError(
                    f"cannot parse CSV ({exc})", self.source, f"line {rows.line_num}"
                ) from None
            except UnicodeDecodeError as exc:
                raise TrajectoryError(
                    f"cannot read as UTF-8 CSV text ({exc.reason})",
                    self.source,
                    f"line {rows.line_num + 1}",
                ) from None

    def _spaced_lines(self):
        """:meth:`_data_lines` of an OpenSim file: values between white space."""
        with open(self.path, "rb") as f:
            f.seek(self._layout.offset)
            r = 0
            for line, raw in enumerate(
                io.TextIOWrapper(f, encoding="utf-8", errors="replace", newline=None),
                self._layout.line,
            ):
                fields = raw.split()
                if fields:
                    yield r, line, fields
                    r += 1

    def line_of_row(self, row: int):
        """The file's line number (1-based) of data row ``row`` (0-based), or "?"."""
        return next((line for r, line, _ in self._data_lines() if r == row), "?")

    def _locate(self, wanted, start: int, arrow_message: str) -> TrajectoryError:
        """Find the first bad line at or after data row ``start`` (error path only)."""
        index = {c: self.header.index(c) for c in wanted}
        width = len(self.header)
        for r, line, fields in self._data_lines():
            if r < start:
                continue
            if len(fields) != width:
                like = (
                    "values like the column names"
                    if self._layout is not None
                    else "fields like the header"
                )
                return TrajectoryError(
                    f"expected {width} {like}, got {len(fields)}", self.source, f"line {line}"
                )
            for c, j in index.items():
                if not _NUMBER.match(fields[j]):
                    got = shown(fields[j].strip())
                    what = f"got '{got[:80]}'" if got else "the cell is empty"
                    return TrajectoryError(
                        f"expected a number, {what}",
                        self.source,
                        f"line {line} (row {r + 1}), column {c}",
                    )
        # Arrow quotes the offending bytes; keep the message printable and short.
        text = "".join(ch if ch.isprintable() else "?" for ch in arrow_message)
        return TrajectoryError(f"cannot parse CSV ({text[:200]})", self.source)


# ---------------------------------------------------------------------------------------
# Writing

#: zlib level for .csv.gz outputs: on a table of floats level 1 packs 2.1 to 1 against
