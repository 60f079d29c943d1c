"""Reading trajectory tables and writing result tables, streamed in chunks.

Formats by file name: ``.csv`` (also ``.csv.gz``) and ``.parquet``; ``-`` is stdin/stdout
(CSV, gzip detected by its magic bytes). Reading cuts the file at line ends into pieces of
a few MB. A piece of plain numbers goes through the compiled core's CSV codec
(:mod:`rnea.core`); any other piece through pyarrow's multi-threaded CSV parser, which
gives the same numbers. Every problem is raised as a one-line :class:`TrajectoryError`
naming the file, the line and row, and the column. Writing CSV formats floats by the core:
in their shortest round-trip form, laid out as polars writes them, or to ``precision``
significant digits as ``"%.{precision}g"``; Parquet is pyarrow's. Writing is atomic:
results go to a temporary file beside the target, renamed into place only when the whole
run has succeeded.
:class:`Prefetch` reads ahead in a thread; :class:`Progress` draws a bar on a terminal.
"""

from __future__ import annotations

import contextlib
import csv
import ctypes
import functools
import gzip
import io
import os
import re
import shutil
import stat
import sys
import tempfile
import threading
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import core
from .errors import RneaError, TrajectoryError

CHUNK_BYTES = 4 << 20  # CSV bytes per chunk: about 12k rows of an 18-column trajectory
PARQUET_BATCH_ROWS = 65536
_NUMBER = re.compile(
    # One way to match each digit run (\d+\.?\d* would try every split of a long run of
    # digits: quadratic time on a long bad cell).
    r"^\s*[+-]?((\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?|nan|inf|infinity)\s*$",
    re.IGNORECASE | re.ASCII)  # ASCII: the parser takes no other digits, such as '１'



def display_name(source) -> str:
    return "<stdin>" if str(source) == "-" else shown(source)


#: The inputs being read now (their display names), for a message that has no other
#: place to name, such as running out of memory.
_open_inputs: list = []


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
    suffix = (".csv.gz" if magic[:2] == b"\x1f\x8b" else
              ".parquet" if magic == b"PAR1" else ".csv")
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
    raw = open(path, "rb")
    try:
        magic = raw.peek(2)[:2]
    except BaseException:
        raw.close()
        raise
    if magic == b"\x1f\x8b":
        raw = gzip.GzipFile(fileobj=raw, mode="rb")
    return io.TextIOWrapper(raw, encoding="utf-8-sig", newline="")


def shown(text) -> str:
    """``text`` from a user's file, for a message: control characters (a tab, an escape
    sequence, a NUL) as backslash escapes, never raw on the terminal."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii")
                   for ch in text)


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
    return max(buf.rfind(b"\n", lo, hi), buf.rfind(b"\r", lo, hi), lo - 1) + 1


def _lf_lines(buf, lo: int, hi: int):
    """buf[lo:hi] with every line ending in LF or CRLF, the two the parsers cut at: a CR
    alone (old Mac files, or mixed) becomes LF, so that no row is joined to the next."""
    crs = buf.count(b"\r", lo, hi)
    if not crs or crs == buf.count(b"\r\n", lo, hi):
        return memoryview(buf)[lo:hi]
    return bytes(buf[lo:hi]).replace(b"\r\n", b"\n").replace(b"\r", b"\n")


def _floats(col) -> np.ndarray:
    """A float64 pyarrow Array or ChunkedArray without nulls as numpy (read-only; a view
    of a single chunk). pyarrow's own to_numpy imports pandas: a fifth of a second of
    start-up for nothing."""
    chunks = getattr(col, "chunks", None)
    parts = [np.frombuffer(c.buffers()[1], dtype=np.float64, count=len(c), offset=c.offset * 8)
             for c in (chunks if chunks is not None else [col]) if len(c)]
    if len(parts) == 1:
        return parts[0]
    return np.concatenate(parts) if parts else np.empty(0)


def _arrow(column: np.ndarray):
    """A numpy column as a pyarrow Array: floats without a copy (nor pandas, which
    pa.array imports), strings (written to a precision) through pa.array."""
    import pyarrow as pa

    if column.dtype == np.float64:
        return pa.Array.from_buffers(pa.float64(), len(column), [None, pa.py_buffer(column)])
    return pa.array(column)


@dataclass
class Chunk:
    """``rows`` consecutive data rows starting at data row ``start`` (0-based).

    ``columns`` maps each requested column name to a float64 array of shape (rows,).
    """

    start: int
    rows: int
    columns: dict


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
        #: (done, total) so far: bytes of the file for CSV, rows for Parquet.
        self.progress = (0, 0)
        #: CSV bytes per chunk (a job writing much per row does better with more).
        self.chunk_bytes = CHUNK_BYTES
        _open_inputs.append(self.source)
        try:
            if str(source) == "-":
                self._tmp = self.path = _spool_stdin()
            else:
                self.path = str(source)
                if os.path.isdir(self.path):
                    raise TrajectoryError("is a directory, expected a trajectory file",
                                          self.source)
                with open(self.path, "rb") as f:
                    # A pipe, a FIFO, /dev/stdin or <(...) can be read only once: it is
                    # copied as it is read, and the copy read as a file.
                    if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                        self._tmp = self.path = _spool(f, "rnea-input-")
        except OSError as exc:
            self.close()
            raise TrajectoryError(f"cannot read: {getattr(exc, 'strerror', None) or exc}",
                                 self.source) from None
        except BaseException:
            self.close()
            raise
        self.parquet = is_parquet(self.path)
        try:
            self.header = self._read_header()
            seen = set()
            for j, name in enumerate(self.header):
                if name in seen:
                    raise TrajectoryError(f"duplicate column name '{shown(name)}' (columns "
                                          f"{self.header.index(name) + 1} and {j + 1})",
                                          self.source, "header")
                seen.add(name)
        except BaseException:
            self.close()  # no caller will: the spooled copy of stdin would stay in /tmp
            raise

    def rows_hint(self) -> int:
        """About how many data rows the table has (exact for Parquet; for CSV an upper
        estimate from the file size), to choose between quick and long-run set-ups."""
        return estimate_rows(self.path, self.parquet)

    def close(self):
        with contextlib.suppress(ValueError):
            _open_inputs.remove(self.source)
        if self._tmp:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _read_header(self) -> list[str]:
        if self.parquet:
            import pyarrow.parquet as pq

            try:
                return [str(c) for c in pq.ParquetFile(self.path).schema_arrow.names]
            except Exception as exc:
                raise TrajectoryError(f"not a readable Parquet file ({self._said(exc)})",
                                      self.source) from None
        with open(self.path, "rb") as f:
            gzipped = f.read(2) == b"\x1f\x8b"
        # pyarrow decompresses by the name, so name and content must agree.
        if gzipped and not self.path.lower().endswith(".gz"):
            raise TrajectoryError("gzip-compressed, but the name does not end in .gz "
                                  "(rename it to *.csv.gz, or pipe it to stdin)", self.source)
        if not gzipped and self.path.lower().endswith(".gz") and os.path.getsize(self.path):
            raise TrajectoryError("the name ends in .gz, but the file is not gzip-compressed",
                                  self.source)
        try:
            with _open_text(self.path) as f:
                # Bounded: a file of one endless line is refused, not read whole.
                first = f.readline(MAX_LINE_BYTES + 1)
        except (OSError, EOFError, zlib.error) as exc:
            raise TrajectoryError(f"cannot read: {getattr(exc, 'strerror', None) or exc}",
                                 self.source) from None
        except UnicodeDecodeError as exc:
            raise TrajectoryError(f"cannot read as UTF-8 CSV text ({exc.reason} at byte "
                                  f"{exc.start})", self.source, "header") from None
        if len(first.encode("utf-8", "surrogatepass")) > MAX_LINE_BYTES:
            raise self._too_long(1)
        if not first.strip():
            raise TrajectoryError("empty input: expected a header row such as q1,...,qd1,...",
                                  self.source)
        try:
            return [c.strip() for c in next(csv.reader([first.rstrip("\r\n")]))]
        except csv.Error as exc:
            raise TrajectoryError(f"cannot parse the header ({exc})", self.source,
                                  "line 1") from None

    def _said(self, exc) -> str:
        """An inner exception's text for a message: the user's file name, never that of a
        spooled copy."""
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        return text.replace(self._tmp, self.source) if self._tmp else text

    def _too_long(self, line) -> TrajectoryError:
        return TrajectoryError(f"line longer than {MAX_LINE_BYTES} bytes (the limit for a "
                               "header or a data line)", self.source, f"line {line}")

    def chunks(self, wanted: list[str], chunk_bytes: int | None = None):
        """Yield :class:`Chunk` objects with the ``wanted`` columns, in file order.

        The file is cut at line ends into pieces of about ``chunk_bytes`` (default
        :attr:`chunk_bytes`), and each piece is parsed on every core, by the core's codec
        when the piece is plain, else by pyarrow's parser: memory stays bounded by the
        piece size (pyarrow's streaming reader would parse on one core).
        ``progress`` is (bytes of the file consumed, its size) after each chunk.
        """
        if self.parquet:
            yield from self._parquet_chunks(wanted)
            return
        chunk_bytes = chunk_bytes or self.chunk_bytes
        slot = np.full(len(self.header), -1, dtype=np.int32)
        for k, c in enumerate(wanted):
            slot[self.header.index(c)] = k
        threads = core.threads()
        general = None
        start = 0
        try:
            for piece in self._pieces(chunk_bytes):
                block = core.parse(piece, len(self.header), slot, len(wanted), threads)
                if block is not None:
                    # Only finite numbers come through the plain parser: no check needed.
                    chunk = Chunk(start, block.shape[1], dict(zip(wanted, block)))
                else:
                    general = general or self._general_parser(wanted, chunk_bytes)
                    chunk = self._checked(start, *general(piece, start))
                yield chunk
                start += chunk.rows
        except MemoryError:
            raise TrajectoryError(f"out of memory (after data row {start})",
                                  self.source) from None
        except (OSError, EOFError, zlib.error) as exc:  # a truncated or corrupt gzip stream
            raise TrajectoryError(f"cannot read (after data row {start}): {self._said(exc)}",
                                  self.source) from None

    def _general_parser(self, wanted, chunk_bytes):
        """``parse(piece, start) -> (rows, columns)`` by pyarrow's multi-threaded parser,
        which takes every CSV (quotes, spaces, nan, blank lines) and says what is wrong."""
        import pyarrow as pa
        import pyarrow.csv as pc

        read = pc.ReadOptions(column_names=self.header, use_threads=True,
                              block_size=max(1 << 16, min(chunk_bytes // 4, 4 << 20)))
        convert = pc.ConvertOptions(
            column_types={c: pa.float64() for c in wanted}, include_columns=list(wanted),
            null_values=[], strings_can_be_null=False, quoted_strings_can_be_null=False)

        def parse(piece, start):
            try:
                table = pc.read_csv(pa.py_buffer(piece), read_options=read,
                                    convert_options=convert)
            except pa.ArrowInvalid as exc:
                raise self._locate(wanted, start, str(exc)) from None
            return table.num_rows, {c: _floats(table.column(c)) for c in wanted}
        return parse

    def _pieces(self, size: int):
        """The bytes after the header line, in whole lines of about ``size`` bytes each.

        Lines end in LF, CRLF or CR (each piece is handed on with LF or CRLF only). One
        buffer serves every piece: the caller has parsed a piece (into arrays of its own)
        before it asks for the next, and fresh buffers would cost a page fault per 4 kB
        read. A line longer than :data:`MAX_LINE_BYTES` is an error (memory and time stay
        linear in the file).
        """
        with open(self.path, "rb") as raw:
            self.progress = (0, os.fstat(raw.fileno()).st_size)
            f = gzip.GzipFile(fileobj=raw, mode="rb") if self.path.lower().endswith(
                ".gz") else raw
            buf = bytearray(size)
            view = memoryview(buf)
            keep = 0  # bytes at the start of buf carried over: a line begun, not ended
            offset = 0  # bytes of the file before buf[0]
            header_done = False
            while True:
                if len(buf) - keep < size // 2:  # a long line: room by doubling (linear)
                    buf = buf[:keep] + bytearray(len(buf))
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
                    # Parsed by the caller before it asks for more.
                    yield _lf_lines(buf, lo, cut)
                if eof:
                    return
                buf[:end - cut] = buf[cut:end]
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
        """The line number of the byte at ``pos`` of the (decompressed) file (error path)."""
        try:
            with open(self.path, "rb") as raw:
                f = gzip.GzipFile(fileobj=raw, mode="rb") if self.path.lower().endswith(
                    ".gz") else raw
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

    def _parquet_chunks(self, wanted):
        import pyarrow as pa
        import pyarrow.parquet as pq

        start = 0
        try:
            pf = pq.ParquetFile(self.path)
            self.progress = (0, pf.metadata.num_rows)
            for batch in pf.iter_batches(batch_size=PARQUET_BATCH_ROWS, columns=list(wanted)):
                cols = {}
                for c in wanted:
                    col = batch.column(c)
                    try:
                        col = col.cast(pa.float64())
                    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
                        raise TrajectoryError(f"expected numbers, column has type {col.type}",
                                              self.source, f"column {c}") from None
                    if col.null_count:
                        row = start + int(np.flatnonzero(col.is_null().to_numpy(
                            zero_copy_only=False))[0]) + 1
                        raise TrajectoryError("missing value", self.source,
                                              f"row {row}, column {c}")
                    cols[c] = _floats(col)
                self.progress = (start + batch.num_rows, self.progress[1])
                yield self._checked(start, batch.num_rows, cols)
                start += batch.num_rows
        except (pa.ArrowInvalid, OSError) as exc:
            raise TrajectoryError(f"cannot read Parquet ({self._said(exc)})",
                                  self.source) from None

    def _checked(self, start: int, rows: int, cols: dict) -> Chunk:
        if not self.allow_nonfinite:
            for name, a in cols.items():
                bad = ~np.isfinite(a)
                if bad.any():
                    r = int(np.flatnonzero(bad)[0])
                    where = (f"row {start + r + 1}, column {name}" if self.parquet else
                             f"line {self._line_of_row(start + r)} (row {start + r + 1}), "
                             f"column {name}")
                    raise TrajectoryError(f"value {float(a[r])!r} is not finite (use --allow-nan to "
                                          "let NaN and infinity through)", self.source, where)
        return Chunk(start, rows, cols)

    def _data_lines(self):
        """(data row, line number, fields) of each data row, skipping blank lines as the
        parser does (error paths only: this is the slow csv module)."""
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
                raise TrajectoryError(f"cannot parse CSV ({exc})", self.source,
                                      f"line {rows.line_num}") from None
            except UnicodeDecodeError as exc:
                raise TrajectoryError(f"cannot read as UTF-8 CSV text ({exc.reason})",
                                      self.source, f"line {rows.line_num + 1}") from None

    def _line_of_row(self, row: int):
        return next((line for r, line, _ in self._data_lines() if r == row), "?")

    def _locate(self, wanted, start: int, arrow_message: str) -> TrajectoryError:
        """Find the first bad line at or after data row ``start`` (error path only)."""
        index = {c: self.header.index(c) for c in wanted}
        width = len(self.header)
        for r, line, fields in self._data_lines():
            if r < start:
                continue
            if len(fields) != width:
                return TrajectoryError(f"expected {width} fields like the header, "
                                       f"got {len(fields)}", self.source, f"line {line}")
            for c, j in index.items():
                if not _NUMBER.match(fields[j]):
                    got = shown(fields[j].strip())
                    what = f"got '{got[:80]}'" if got else "the cell is empty"
                    return TrajectoryError(f"expected a number, {what}", self.source,
                                           f"line {line} (row {r + 1}), column {c}")
        # Arrow quotes the offending bytes; keep the message printable and short.
        text = "".join(ch if ch.isprintable() else "?" for ch in arrow_message)
        return TrajectoryError(f"cannot parse CSV ({text[:200]})", self.source)


# ---------------------------------------------------------------------------------------
# Writing

#: zlib level for .csv.gz outputs: on a table of floats level 1 packs 2.1 to 1 against
#: level 6's 2.2 to 1, four times as fast.
GZIP_LEVEL = 1
#: What the core's formatter formats at a time, at most (then written).
TEXT_BUFFER_BYTES = 4 << 20


#: Numbers (rows x columns) a file output collects before it formats them: 32 MB of floats.
WRITE_BATCH_VALUES = 1 << 22
#: The same for CSV (the core's formatter), whose calls cost next to nothing: a batch is
#: then formatted while the next ones are computed, from the first chunks on.
TEXT_BATCH_VALUES = 1 << 18


def format_columns(block, precision: int | None):
    """Columns for the writer: float64 (written in shortest round-trip form) or strings
    (``"%.{precision}g"``; the core's CSV formatter writes the same bytes from floats).

    ``block``: (rows, k) array, or a list of k columns (rows,).
    """
    if isinstance(block, (list, tuple)):
        cols = [np.ascontiguousarray(c, dtype=np.float64) for c in block]
    else:
        # One transpose (numpy does it in cache-sized tiles) instead of a strided gather
        # per column; each row of the result is then a contiguous column.
        cols = list(np.ascontiguousarray(np.asarray(block, dtype=np.float64).T))
    if precision is None:
        return cols
    fmt = f"%.{precision}g"
    return [np.char.mod(fmt, c) for c in cols]


class TableWriter:
    """Writes a table of named float columns, atomically, to a path or to stdout (``-``).

    The format follows the name: ``.parquet`` (or ``.pq``), ``.csv.gz`` (any ``.gz``), else
    CSV. Floats are written in their shortest round-trip form (or to ``precision``
    significant digits). Rows go to a temporary file in the target's directory;
    :meth:`commit` renames it into place, :meth:`abort` removes it. On stdout, and on an
    existing device or pipe (``/dev/null``, a FIFO), rows are written as they come.
    """

    def __init__(self, dest, header: list[str], precision: int | None = None):
        self.dest = str(dest)
        self.header = list(header)
        self.precision = precision
        self._open_ = False
        self._finished = False
        self._writer = None
        self._tmp = None
        self._stream = None
        self._sinks = []
        self._pending = []  # blocks of columns not yet written
        self._pending_rows = 0
        self._thread = None  # the writer's thread (file outputs), made on first use
        self._inflight = None  # the batch it is writing (a Future)
        self.parquet = is_parquet(self.dest)
        self.gzip = not self.parquet and self.dest.lower().endswith(".gz")
        self._buf = None  # the CSV formatter's output buffer
        #: The file replaced on commit: a symbolic link's target (the link stays a link).
        self.target = os.path.realpath(self.dest) if self.dest != "-" else "-"
        if self.dest != "-":
            _check_destination(self.dest, self.target)
        #: An existing device or pipe (/dev/null, a FIFO): written in place, as it can't
        #: be replaced by a file (root could, and /dev/null would be a file after).
        self.device = self.dest != "-" and os.path.exists(self.dest) and not stat.S_ISREG(
            os.stat(self.dest).st_mode)

    def _open(self, columns):
        if self.dest == "-":
            self._stream = sink = sys.stdout.buffer
        else:
            if self.device:
                sink = open(self.dest, "wb")
            else:
                fd, self._tmp = tempfile.mkstemp(
                    prefix=".rnea-", suffix=".part", dir=os.path.dirname(self.target))
                sink = os.fdopen(fd, "wb")
            self._sinks.append(sink)
            if self.gzip:
                # The name inside the gzip header is the target's, not the temporary's.
                name = os.path.basename(self.dest)[:-3]
                sink = gzip.GzipFile(name, "wb", GZIP_LEVEL, sink)
                self._sinks.append(sink)
        self._sink = sink
        if not self.parquet:
            # Header names are plain identifiers, written bare.
            sink.write((",".join(self.header) + "\n").encode())
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            self._schema = pa.schema([(h, pa.float64() if c.dtype.kind == "f" else
                                       pa.string()) for h, c in zip(self.header, columns)])
            # Dictionary pages do nothing for measured floats but cost a third of the time.
            self._writer = pq.ParquetWriter(sink, self._schema, use_dictionary=False)
        self._open_ = True

    def write(self, block):
        """Append rows: ``block`` is (rows, len(header)) float64, or a list of the
        len(header) columns (rows,).

        A file collects blocks up to about :data:`WRITE_BATCH_VALUES` numbers
        (:data:`TEXT_BATCH_VALUES` for CSV) before they are written: each call of
        pyarrow's Parquet writer costs some milliseconds. stdout gets each block as it
        comes.
        """
        # CSV columns stay floats: the core formats them, to the precision too.
        columns = format_columns(block, self.precision if self.parquet else None)
        if self.dest == "-":
            self._write(columns)
            return
        self._pending.append(columns)
        self._pending_rows += len(columns[0]) if columns else 0
        batch = (WRITE_BATCH_VALUES if self.parquet
                 else min(TEXT_BATCH_VALUES, WRITE_BATCH_VALUES))
        if self._pending_rows * max(1, len(columns)) >= batch:
            self._flush(background=True)

    def _flush(self, background: bool = False):
        """Write the pending blocks as one; ``background``: in the writer's own thread.

        Formatting a batch takes a fifth of a second or more, during which the caller
        computes the next chunks and the other outputs write theirs (the core formats
        without the GIL). One batch at a time is in flight: its error, if any, is raised here or
        in :meth:`finish`, and memory stays bounded.
        """
        pending, self._pending, self._pending_rows = self._pending, [], 0
        if len(pending) == 1:
            columns = pending[0]
        elif pending:
            columns = [np.concatenate([p[j] for p in pending]) for j in range(len(pending[0]))]
        else:
            columns = None
        self._wait()
        if columns is None:
            return
        if background:
            if self._thread is None:
                from concurrent.futures import ThreadPoolExecutor

                self._thread = ThreadPoolExecutor(1, thread_name_prefix="rnea-writer")
            self._inflight = self._thread.submit(self._write, columns)
        else:
            self._write(columns)

    def _wait(self):
        """Wait for the batch in flight; its exception, if it had one, is raised here."""
        inflight, self._inflight = self._inflight, None
        if inflight is not None:
            inflight.result()

    def _stop_thread(self):
        if self._thread is not None:
            self._thread.shutdown(wait=True)
            self._thread = None

    @contextlib.contextmanager
    def _naming_the_file(self):
        """An OSError from writing a file output names the file (Python's file objects
        and pyarrow's writer leave the name out). stdout's errors stay as they are: a closed pipe ends quietly."""
        try:
            yield
        except BrokenPipeError:
            raise
        except OSError as exc:
            name = "<stdout>" if self._stream is not None else self.dest
            if exc.filename is not None and exc.filename not in (self._tmp, self.target):
                raise
            errno = exc.errno
            if errno is None:
                # Python's "[Errno 28] ...", polars' "... (os error 28)".
                code = re.search(r"\[Errno (\d+)\]|os error (\d+)", str(exc))
                if code is None:
                    raise
                errno = int(code.group(1) or code.group(2))
            if errno == 32:  # EPIPE: a reader that went away, as BrokenPipeError
                raise BrokenPipeError(errno, os.strerror(errno)) from None
            raise OSError(errno, os.strerror(errno), name) from None

    def _write(self, columns):
        with self._naming_the_file():
            self._write_unnamed(columns)

    def _write_unnamed(self, columns):
        if not self._open_:
            self._open(columns)
        if not self.parquet:
            self._write_text(columns)
        else:
            import pyarrow as pa

            self._writer.write_table(pa.Table.from_arrays(
                [_arrow(c) for c in columns], schema=self._schema))
        if self._stream is not None:
            self._stream.flush()

    def _write_text(self, columns):
        """The columns as CSV lines by the core's formatter, some MB at a time."""
        rows, k = (len(columns[0]), len(columns)) if columns else (0, 0)
        field = core.max_field(self.precision)
        step = max(1, TEXT_BUFFER_BYTES // (max(k, 1) * field))
        room = min(step, rows) * k * field
        if self._buf is None or len(self._buf) < room:
            self._buf = np.empty(room, np.uint8)
        for lo in range(0, rows, step):
            hi = min(rows, lo + step)
            self._sink.write(core.format_rows(columns, lo, hi, self._buf, core.threads(),
                                              self.precision))

    def finish(self):
        """Write out everything (the temporary file is then complete); abort on failure."""
        if self._finished:
            return
        try:
            if not self._open_ and not self._pending and self._inflight is None:
                self.write(np.empty((0, len(self.header))))
            self._flush()
            self._stop_thread()
            self._finished = True
            with self._naming_the_file():  # closing flushes the last bytes
                if self._writer is not None:
                    self._writer.close()
                    self._writer = None
                while self._sinks:
                    self._sinks.pop().close()
        except BaseException:
            self.abort()
            raise

    def commit(self):
        """:meth:`finish`, then put the file in place."""
        self.finish()
        try:
            if self._tmp:
                _check_destination(self.dest, self.target)
            undo = self._install()
        except BaseException:
            self.abort()
            raise
        undo.done()

    def _install(self) -> "_Installed":
        """Put the finished temporary file in place; the returned record can take it back
        (the old file is kept aside until :meth:`_Installed.done`)."""
        tmp, self._tmp = self._tmp, None
        if not tmp:
            return _Installed(None, None, None)
        try:
            return _install(tmp, self.target)
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise OSError(exc.errno, exc.strerror, self.dest) from None
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise

    def abort(self):
        self._pending = []
        try:
            self._wait()  # the thread may not hold the file while it is removed
        except BaseException:
            pass
        self._stop_thread()
        if self._writer is not None:
            try:
                self._writer.close()
            except Exception:
                pass
            self._writer = None
        while self._sinks:
            try:
                self._sinks.pop().close()
            except Exception:
                pass
        if self._tmp:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None


@contextlib.contextmanager
def atomic_path(dest, suffix: str = ".part"):
    """A temporary path beside ``dest``, renamed to ``dest`` when the block succeeds.

    For outputs written whole by another library (a figure, a YAML text); a failure or an
    interrupt removes the temporary file and leaves an existing ``dest`` untouched.
    """
    dest = str(dest)
    target = os.path.realpath(dest)
    _check_destination(dest, target)
    fd, tmp = tempfile.mkstemp(prefix=".rnea-", suffix=suffix, dir=os.path.dirname(target))
    os.close(fd)
    try:
        yield tmp
        _check_destination(dest, target)
        try:
            installed = _install(tmp, target)
        except OSError as exc:
            raise OSError(exc.errno, exc.strerror, dest) from None
        installed.done()
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _check_destination(dest: str, target: str):
    """An output can be put at ``dest`` (``target``: its real path): its directory
    exists and it is not a directory."""
    directory = os.path.dirname(target)
    if not os.path.isdir(directory):
        raise RneaError(f"output directory does not exist: {shown(directory)}", dest)
    if os.path.isdir(target):
        raise RneaError("is a directory, expected an output file name", dest)


class _Installed:
    """An output put in place, with the old file (if any) kept aside under ``aside``:
    :meth:`undo` restores the state before, :meth:`done` drops the old file."""

    def __init__(self, target, aside, exchanged):
        self.target, self.aside, self.exchanged = target, aside, exchanged

    def undo(self):
        if self.target is None:
            return
        with contextlib.suppress(OSError):
            if self.aside is None:  # there was no file before
                os.unlink(self.target)
            elif self.exchanged:
                _exchange(self.aside, self.target)
                os.unlink(self.aside)
            else:
                os.replace(self.aside, self.target)
        self.target = None

    def done(self):
        if self.aside is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.aside)
        self.target = self.aside = None


def _install(tmp: str, target: str) -> _Installed:
    """Rename ``tmp`` to ``target``, keeping an existing ``target``'s permission bits and
    the old file aside (see :class:`_Installed`)."""
    try:
        st = os.stat(target)
        old = stat.S_ISREG(st.st_mode)
    except FileNotFoundError:
        old = False
    os.chmod(tmp, stat.S_IMODE(st.st_mode) if old else 0o666 & ~_umask())
    if not old:
        os.replace(tmp, target)
        return _Installed(target, None, False)
    if _exchange(tmp, target):
        return _Installed(target, tmp, True)  # tmp now names the old file
    aside = tmp + ".old"
    try:
        os.link(target, aside)
    except OSError:  # no hard links here: replaced, but not restorable
        aside = None
    try:
        os.replace(tmp, target)
    except BaseException:
        if aside is not None:
            os.unlink(aside)
        raise
    return _Installed(target, aside, False) if aside else _Installed(None, None, None)


_RENAME_EXCHANGE = 2


@functools.lru_cache(maxsize=None)
def _renameat2():
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn


def _exchange(a: str, b: str) -> bool:
    """Swap the names ``a`` and ``b`` atomically (Linux renameat2 RENAME_EXCHANGE); False
    where that is not available (the caller then renames).

    Over an existing file, ext4 flushes the new file's data before a rename may replace
    one (its guard against empty files after a crash, for programs that do not fsync);
    an exchange is as atomic, is not flushed, and keeps the old file for a rollback."""
    fn = _renameat2() if sys.platform.startswith("linux") else None
    return fn is not None and fn(-100, os.fsencode(a), -100, os.fsencode(b),
                                 _RENAME_EXCHANGE) == 0


def replace(tmp: str, dest: str):
    """``os.replace(tmp, dest)``: atomic, ``dest`` is the old file or the new one, never
    neither (by an exchange where possible, see :func:`_exchange`)."""
    if os.path.isfile(dest) and _exchange(tmp, dest):
        os.unlink(tmp)  # now the old file
        return
    os.replace(tmp, dest)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class OutputSet:
    """Several writers that succeed or fail together (torques plus dumps, say)."""

    def __init__(self):
        self.writers: list[TableWriter] = []

    def add(self, writer: TableWriter) -> TableWriter:
        self.writers.append(writer)
        return writer

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            try:
                # Every file complete first (a full disk shows here), then all renamed. The
                # last batches go out side by side, each in its writer's thread.
                for w in self.writers:
                    if w.dest != "-":
                        w._flush(background=True)
                for w in self.writers:
                    w.finish()
                self._commit()
            except BrokenPipeError:
                self._abort()
                self._pipe_closed()
                raise
            except BaseException:
                self._abort()
                raise
        else:
            self._abort()
            if issubclass(exc_type, BrokenPipeError):
                self._pipe_closed()
        return False

    def _commit(self):
        """All outputs in place, or none: every destination is checked before the first
        rename, and a rename that fails takes back the ones before it."""
        for w in self.writers:
            if w.dest != "-":
                _check_destination(w.dest, w.target)
        done = []
        try:
            for w in self.writers:
                done.append(w._install())
        except BaseException:
            for d in reversed(done):
                d.undo()
            raise
        for d in done:
            d.done()

    def _abort(self):
        for w in self.writers:
            w.abort()

    def _pipe_closed(self):
        """stdout's reader went away: the file outputs requested are not silently left
        out (a quiet end is for stdout alone)."""
        files = [w.dest for w in self.writers if w.dest != "-" and not w.device]
        if files and any(w.dest == "-" for w in self.writers):
            names = ", ".join(shown(f) for f in files[:6]) + (", ..." if len(files) > 6 else "")
            raise RneaError(f"the output pipe closed before the end; not written: {names}",
                            "<stdout>") from None


# ---------------------------------------------------------------------------------------
# Overlap and progress


class Prefetch:
    """Iterates ``iterable`` in a thread of its own, up to ``depth`` items ahead.

    While the caller computes on chunk k, chunk k+1 is read and parsed (pyarrow and numpy
    release the GIL). An exception in the iterable is raised again in the caller, in
    order; :meth:`close` (or leaving the ``with`` block) stops the thread.
    """

    def __init__(self, iterable, depth: int = 1):
        import queue

        self._queue = queue.Queue(maxsize=depth)
        self._stop = False
        self._thread = threading.Thread(target=self._produce, args=(iterable,),
                                        name="rnea-reader", daemon=True)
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
            try:
                self._queue.get(timeout=0.05)
            except queue.Empty:
                pass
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
        self._bar = None

    def update(self, done: int, total: int):
        if not self.enabled or total <= 0:
            return
        if self._bar is None:
            if self._clock() - self._start < self.delay:
                return
            import click

            self._bar = click.progressbar(length=total, label=self.label, file=sys.stderr,
                                          show_eta=True, show_percent=True)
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


def file_identity(path):
    """What makes two names the same file: (device, inode) of an existing file (hard links
    and symbolic links included), else the real path."""
    try:
        st = os.stat(path)
        return ("inode", st.st_dev, st.st_ino)
    except OSError:
        return ("path", os.path.realpath(path))


def _is_device(path) -> bool:
    try:
        return not stat.S_ISREG(os.stat(path).st_mode) and not stat.S_ISDIR(
            os.stat(path).st_mode)
    except OSError:
        return False


def check_distinct_paths(inputs, outputs):
    """No output may overwrite an input, and no two outputs of a run may be the same file
    (both compared as files, see :func:`file_identity`). Devices such as /dev/null may
    take several outputs."""
    real_in = {file_identity(p): p for p in inputs if str(p) != "-"}
    seen = {}
    for out in outputs:
        if str(out) == "-":
            continue
        key = file_identity(out)
        if key in real_in:
            raise RneaError("output path is the same as the input file; "
                            "choose another output name", shown(out))
        if _is_device(out):
            continue
        if key in seen:
            also = "" if str(seen[key]) == str(out) else f" (also named {shown(seen[key])})"
            raise RneaError(f"two outputs of the run would be this one file{also}; choose "
                            "distinct output names", shown(out))
        seen[key] = out


def output_path(directory, name: str) -> str:
    return str(Path(directory) / name)
