"""Writing result tables (:class:`TableWriter`), atomically, to CSV, CSV.gz or Parquet.

CSV floats are formatted by the compiled CSV codec (:mod:`rnea.io.codec`): in their
shortest round-trip form, laid out as polars writes them, or to ``precision`` significant
digits as ``"%.{precision}g"``; Parquet is pyarrow's. Results go to a temporary file beside
the target, put in place (:mod:`rnea.io.outputs`) only when the whole run has succeeded.
"""

from __future__ import annotations

import contextlib
import gzip
import os
import re
from typing import Any

import numpy as np

from ..threads import codec_threads
from . import codec, outputs, stdio
from .reader import is_opensim, is_parquet


def _arrow(column: np.ndarray):
    """A numpy column as a pyarrow Array: floats without a copy (nor pandas, which
    pa.array imports), strings (written to a precision) through pa.array."""
    import pyarrow as pa

    if column.dtype == np.float64:
        return pa.Array.from_buffers(pa.float64(), len(column), [None, pa.py_buffer(column)])
    return pa.array(column)


#: level 6's 2.2 to 1, four times as fast.
GZIP_LEVEL = 1
#: What the codec's formatter formats at a time, at most (then written).
TEXT_BUFFER_BYTES = 4 << 20


#: Numbers (rows x columns) a file output collects before it writes them: 8 MB of floats,
#: a Parquet row group (150k rows of t and 6 torques). Larger, the last batch (written
#: after the last chunk is computed, by nothing overlapped) would cost more than the fixed
#: cost per call of pyarrow's writer saves.
WRITE_BATCH_VALUES = 1 << 20
#: The same for CSV (the codec's formatter), whose calls cost next to nothing: a batch is
#: then formatted while the next ones are computed, from the first chunks on.
TEXT_BATCH_VALUES = 1 << 18


def format_columns(block, precision: int | None):
    """Columns for the writer: float64 (written in shortest round-trip form) or strings
    (``"%.{precision}g"``; the codec's CSV formatter writes the same bytes from floats).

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


def float_views(block) -> list:
    """``block`` ((rows, k) array, or a list of k columns (rows,)) as k float64 columns
    without a copy where they are float64 already: views of any stride, which the CSV
    formatter reads in place."""
    if isinstance(block, (list, tuple)):
        return [np.asarray(c, dtype=np.float64) for c in block]
    return list(np.asarray(block, dtype=np.float64).T)


class MemoryOutput(str):
    """A destination held in memory, for the Python table API: the name ``<table>``, and
    the column blocks as written (``blocks``, each a list of (rows,) float arrays).

    Nothing touches the file system: no temporary file, no rename."""

    blocks: list
    header: list

    def __new__(cls, name: str = "<table>"):
        self = super().__new__(cls, name)
        self.blocks = []
        self.header = []
        return self

    def columns(self, count: int) -> list:
        """The written table as ``count`` float64 columns."""
        if not self.blocks:
            return [np.empty(0) for _ in range(count)]
        return [np.concatenate([b[j] for b in self.blocks]) for j in range(count)]


class TableWriter:
    """Writes a table of named float columns, atomically, to a path or to stdout (``-``).

    The format follows the name: ``.parquet`` (or ``.pq``), ``.csv.gz`` (any ``.gz``), else
    CSV. Floats are written in their shortest round-trip form (or to ``precision``
    significant digits). Rows go to a temporary file in the target's directory;
    :meth:`commit` renames it into place, :meth:`abort` removes it. On stdout, and on an
    existing device or pipe (``/dev/null``, a FIFO), rows are written as they come.
    """

    def __init__(
        self, dest, header: list[str], precision: int | None = None, *, in_degrees: bool = False
    ):
        #: An in-memory destination (:class:`MemoryOutput`), or None.
        self.memory = dest if isinstance(dest, MemoryOutput) else None
        self.dest = str(dest)
        #: An OpenSim output's inDegrees (its angles written in degrees).
        self.in_degrees = in_degrees
        self.header = list(header)
        if self.memory is not None:
            self.memory.header = self.header
        self.precision = precision
        self._open_ = False
        self._finished = False
        self._writer = None
        self._tmp = None
        self._stream = None
        self._sinks: list = []
        self._pending: list = []  # blocks of columns not yet written
        self._pending_rows = 0
        self._thread: Any = None  # the writer's thread (file outputs), made on first use
        self._inflight = None  # the batch it is writing (a Future)
        self.parquet = self.memory is None and is_parquet(self.dest)
        #: An OpenSim .sto/.mot: held until the end, its header block needs the row count.
        self.opensim = self.memory is None and is_opensim(self.dest)
        self._held: list = []
        self.gzip = not self.parquet and self.dest.lower().endswith(".gz")
        self._buf = None  # the CSV formatter's output buffer
        #: The file replaced on commit: a symbolic link's target (the link stays a link).
        self.target = (
            os.path.realpath(self.dest) if self.dest != "-" and self.memory is None else self.dest
        )
        if self.dest != "-" and self.memory is None:
            outputs.check_destination(self.dest, self.target)
        #: An existing device or pipe (/dev/null, a FIFO): written in place, as it can't
        #: be replaced by a file (root could, and /dev/null would be a file after).
        self.device = self.dest != "-" and self.memory is None and outputs.is_special(self.dest)

    def _open(self, columns):
        if self.dest == "-":
            self._stream = sink = stdio.stdout_buffer()
        else:
            if self.device:
                sink = open(self.dest, "wb")  # noqa: SIM115 (held until close())
            else:
                fd, self._tmp = outputs.temporary(self.dest, self.target)
                if self.parquet:
                    import pyarrow as pa

                    # pyarrow's own file: its writer thread writes pages without the GIL
                    # (a Python file takes it for every write).
                    os.close(fd)
                    sink = pa.OSFile(self._tmp, "wb")
                else:
                    sink = os.fdopen(fd, "wb")
            self._sinks.append(sink)
            if self.gzip:
                # The name inside the gzip header is the target's, not the temporary's.
                name = os.path.basename(self.dest)[:-3]
                sink = gzip.GzipFile(name, "wb", GZIP_LEVEL, sink)
                self._sinks.append(sink)
        self._sink = sink
        if self.opensim:
            from .opensim import header_block

            rows = len(columns[0]) if columns else 0
            name = os.path.splitext(os.path.basename(self.dest))[0]
            sink.write(header_block(name, rows, len(self.header), self.in_degrees))
            sink.write(("\t".join(self.header) + "\n").encode())
        elif not self.parquet:
            # Header names are plain identifiers, written bare.
            sink.write((",".join(self.header) + "\n").encode())
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            self._schema = pa.schema(
                [
                    (h, pa.float64() if c.dtype.kind == "f" else pa.string())
                    for h, c in zip(self.header, columns)
                ]
            )
            # Dictionary pages do nothing for measured floats but cost a third of the time.
            self._writer = pq.ParquetWriter(sink, self._schema, use_dictionary=False)
        self._open_ = True

    def write(self, block):
        """Append rows: ``block`` is (rows, len(header)) float64, or a list of the
        len(header) columns (rows,).

        A file collects blocks up to about :data:`WRITE_BATCH_VALUES` numbers
        (:data:`TEXT_BATCH_VALUES` for CSV) before they are written: each call of
        pyarrow's Parquet writer has a fixed cost. stdout gets each block as it
        comes. A CSV output holds the float64 arrays given (views, not copies) until they
        are written: the caller hands over arrays it does not change afterwards.
        """
        if self.memory is not None:
            self.memory.blocks.append(format_columns(block, None))
            return
        # CSV columns stay floats, read in place by the codec (which formats them, to the
        # precision too); Parquet's are contiguous arrays (or strings, to a precision).
        columns = format_columns(block, self.precision) if self.parquet else float_views(block)
        if self.dest == "-":
            self._write([columns])
            return
        self._pending.append(columns)
        self._pending_rows += len(columns[0]) if columns else 0
        batch = WRITE_BATCH_VALUES if self.parquet else min(TEXT_BATCH_VALUES, WRITE_BATCH_VALUES)
        if self._pending_rows * max(1, len(columns)) >= batch:
            self.flush(background=True)

    def flush(self, background: bool = False):
        """Write the pending blocks; ``background``: in the writer's own thread.

        Formatting a batch takes a while, during which the caller
        computes the next chunks and the other outputs write theirs (the codec formats
        without the GIL). One batch at a time is in flight: its error, if any, is raised here or
        in :meth:`finish`, and memory stays bounded.
        """
        pending, self._pending, self._pending_rows = self._pending, [], 0
        self._wait()
        if not pending:
            return
        if background:
            if self._thread is None:
                from concurrent.futures import ThreadPoolExecutor

                self._thread = ThreadPoolExecutor(1, thread_name_prefix="rnea-writer")
            self._inflight = self._thread.submit(self._write, pending)
        else:
            self._write(pending)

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
        and pyarrow's writer leave the name out). stdout's errors stay as they are: a closed
        pipe ends quietly."""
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

    def _write(self, blocks):
        with self._naming_the_file():
            self._write_unnamed(blocks)

    def _write_unnamed(self, blocks):
        """Write ``blocks`` (each a list of the columns) in turn: CSV lines, or one
        Parquet row group of them all (its columns in chunks, not concatenated)."""
        if self.opensim and not self._open_:
            self._held.extend(blocks)  # written whole by finish
            return
        if not self._open_:
            self._open(blocks[0])
        if not self.parquet:
            for columns in blocks:
                self._write_text(columns)
        else:
            import pyarrow as pa

            self._writer.write_table(
                pa.Table.from_batches(
                    [
                        pa.RecordBatch.from_arrays([_arrow(c) for c in b], schema=self._schema)
                        for b in blocks
                    ],
                    schema=self._schema,
                )
            )
        if self._stream is not None:
            self._stream.flush()

    def _write_text(self, columns):
        """The columns as CSV lines by the core's formatter, some MB at a time."""
        rows, k = (len(columns[0]), len(columns)) if columns else (0, 0)
        field = codec.max_field(self.precision)
        step = max(1, TEXT_BUFFER_BYTES // (max(k, 1) * field))
        room = min(step, rows) * k * field
        if self._buf is None or len(self._buf) < room:
            self._buf = np.empty(room, np.uint8)
        for lo in range(0, rows, step):
            hi = min(rows, lo + step)
            text = codec.format_rows(columns, lo, hi, self._buf, codec_threads(), self.precision)
            # An OpenSim table is tab-separated (numbers hold no commas).
            self._sink.write(bytes(text).replace(b",", b"\t") if self.opensim else text)

    def finish(self):
        """Write out everything (the temporary file is then complete); abort on failure."""
        if self._finished:
            return
        try:
            if not self._open_ and not self._pending and self._inflight is None:
                self.write(np.empty((0, len(self.header))))
            self.flush()
            self._stop_thread()
            if self.opensim:
                held, self._held = self._held, []
                columns = [np.concatenate([h[j] for h in held]) for j in range(len(held[0]))]
                with self._naming_the_file():
                    self._open(columns)
                    self._write_text(columns)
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
                outputs.check_destination(self.dest, self.target)
            undo = self.install()
        except BaseException:
            self.abort()
            raise
        undo.done()

    def install(self) -> outputs.Installed:
        """Put the finished temporary file in place; the returned record can take it back
        (the old file is kept aside until :meth:`rnea.io.outputs.Installed.done`)."""
        tmp, self._tmp = self._tmp, None
        return outputs.install_temporary(tmp, self.target, self.dest)

    def abort(self):
        self._pending = []
        # the thread may not hold the file while it is removed
        with contextlib.suppress(BaseException):
            self._wait()
        self._stop_thread()
        if self._writer is not None:
            with contextlib.suppress(Exception):
                self._writer.close()
            self._writer = None
        while self._sinks:
            with contextlib.suppress(Exception):
                self._sinks.pop().close()
        if self._tmp:
            with contextlib.suppress(OSError):
                os.unlink(self._tmp)
            self._tmp = None
