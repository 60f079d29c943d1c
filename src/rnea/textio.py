"""CSV numbers in and out through a small C++ library, when one can be built here.

Reading a 350 MB trajectory through pyarrow and writing the torques through polars costs
their imports (a fifth of a second at every start) and, in pyarrow's parser, more CPU than
the parsing needs. ``_textio.cpp`` does the plain case with the standard library's
conversions: ``std::from_chars`` (correctly rounded, as pyarrow's parser is) and
``std::to_chars`` (shortest round trip) laid out as polars lays out a float. A piece that
is not plain (quotes, spaces, blank lines, ``nan``, ragged lines, anything out of range)
is handed back, and the caller parses it with pyarrow as before: the numbers, and the
error messages, are pyarrow's. The bytes written are polars' bytes.

The library is built with the C++ compiler driver (``c++``, or ``$CXX``) by the first run
on a big file (about 2 s, once) into the cache of :mod:`rnea.native`, and loaded with
ctypes by later runs (the calls release the GIL). Without a compiler, or with
``RNEA_NATIVE=0``, files go through pyarrow and polars.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import threading

import numpy as np

from . import native

SOURCE = os.path.join(os.path.dirname(__file__), "_textio.cpp")
_FLAGS = ["-O2", "-std=c++17", "-shared", "-fPIC", "-pthread"]

#: Threads a parse or a format call may use; None: one per core this process may run on.
THREADS = None

_lock = threading.Lock()
_loaded = None  # the loaded Library, False once looked for and absent
_tried_build = False


def threads() -> int:
    return THREADS if THREADS is not None else native.cores()


def _say(message: str):
    native._say(message, "text I/O library")


def _compiler() -> list:
    return (os.environ.get("CXX") or "c++").split()


def key() -> str:
    """The hash in the library's file name: its source, the compiler, the flags."""
    import hashlib

    h = hashlib.sha256()
    with open(SOURCE, "rb") as f:
        h.update(f.read())
    tool = shutil.which(_compiler()[0]) or _compiler()[0]
    try:
        st = os.stat(os.path.realpath(tool))
        stamp = f"{os.path.realpath(tool)}:{st.st_size}:{st.st_mtime_ns}"
    except OSError:
        stamp = tool
    for part in [stamp, os.uname().machine, *_FLAGS]:
        h.update(part.encode() + b"\0")
    return h.hexdigest()[:24]


def _file_name() -> str:
    return f"rnea_textio_{key()}.so"


class Library:
    """The functions of ``_textio.cpp`` (see there for their contracts)."""

    def __init__(self, path: str):
        self.path = path
        lib = ctypes.CDLL(path)
        p, i32, i64 = ctypes.c_void_p, ctypes.c_int32, ctypes.c_int64
        self._parse = lib.rnea_csv_parse_v1
        self._parse.restype, self._parse.argtypes = i64, [p, i64, i32, p, p, i64, i32]
        self._lines = lib.rnea_csv_lines_v1
        self._lines.restype, self._lines.argtypes = i64, [p, i64]
        self._format = lib.rnea_csv_format_v1
        self._format.restype, self._format.argtypes = i64, [p, i32, i64, i64, p, i32]
        lib.rnea_csv_max_field_v1.restype = i32
        #: bytes a value takes at most in :meth:`format_rows`, with its separator
        self.max_field = lib.rnea_csv_max_field_v1()

    def parse(self, piece, ncol: int, slot: np.ndarray, nout: int, threads: int = 1):
        """The data lines ``piece`` (bytes-like, whole lines) of a table of ``ncol`` fields as
        an (nout, rows) float64 array, field j in row ``slot[j]`` (-1: skipped); None when
        the piece is not plain (the caller then parses it in full)."""
        data = np.frombuffer(memoryview(piece), dtype=np.uint8)
        rows = self._lines(data.ctypes.data, len(data))
        out = np.empty((nout, rows))
        slot = np.ascontiguousarray(slot, dtype=np.int32)
        got = self._parse(data.ctypes.data, len(data), ncol, slot.ctypes.data,
                          out.ctypes.data, rows, threads)
        if got < 0:
            return None
        return out[:, :got]

    def format_rows(self, columns: list, lo: int, hi: int, buf: np.ndarray,
                    threads: int = 1) -> memoryview:
        """Rows lo..hi-1 of the float64 columns as CSV lines, in ``buf`` (uint8, of at
        least (hi - lo) * len(columns) * :attr:`max_field` bytes), formatted by
        ``threads`` threads; a view of what was written."""
        if (hi - lo) * len(columns) * self.max_field > len(buf):
            raise ValueError("the format buffer is too small")
        ptrs = (ctypes.c_void_p * len(columns))(*[c.ctypes.data for c in columns])
        for c in columns:
            if c.dtype != np.float64 or not c.flags.c_contiguous or len(c) < hi:
                raise ValueError("format_rows takes contiguous float64 columns")
        n = self._format(ptrs, len(columns), lo, hi, buf.ctypes.data, threads)
        return memoryview(buf)[:n]


def load() -> Library | None:
    """The built library, loaded (once per process), or None when there is none."""
    global _loaded
    if not native.enabled():
        return None
    if _loaded is None:
        with _lock:
            if _loaded is None:
                try:
                    path = native.cached(_file_name())
                    _loaded = Library(path) if path else False
                    _say(f"loaded from {path}" if path else "not built yet")
                except (OSError, AttributeError) as exc:
                    _say(f"not loaded: {exc}")
                    _loaded = False
    return _loaded or None


def build() -> Library | None:
    """Build the library unless it exists or a build failed before (once per process);
    returns it loaded, or None."""
    global _tried_build, _loaded
    if not native.enabled():
        return None
    with _lock:
        if _tried_build:
            return _loaded or None
        _tried_build = True
    tool = _compiler()
    try:
        name = _file_name()
    except OSError as exc:  # the source is not installed
        _say(f"not built: {exc}")
        return None
    if native.build_cached(name, tool, lambda work: _build_in(tool, work), _say):
        with _lock:
            _loaded = None
    return load()


def _build_in(tool: list, work: str) -> str:
    import subprocess

    tmp = os.path.join(work, "textio.so")
    done = subprocess.run(tool + _FLAGS + ["-o", tmp, SOURCE], capture_output=True, text=True,
                          timeout=300)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(tool)}: {done.stderr.strip()[:500]}")
    _check(Library(tmp))
    return tmp


def _check(lib: Library):
    """Numbers must come back as Python reads them, and go out as Python's repr gives their
    digits (the layout aside)."""
    rng = np.random.default_rng(20261213)
    x = np.concatenate([rng.standard_normal(500) * 10.0 ** rng.integers(-30, 30, 500),
                        [0.0, -0.0, 1e16, 1e15, 1e-5, 1e-6, 5e-324, 1.7976931348623157e308]])
    cols = [x, x[::-1].copy()]
    buf = np.empty(len(x) * 2 * lib.max_field, dtype=np.uint8)
    text = bytes(lib.format_rows(cols, 0, len(x), buf))
    back = lib.parse(text, 2, np.array([0, 1]), 2, threads=1)
    if back is None or not (np.array_equal(back[0], x) and np.array_equal(back[1], cols[1])):
        raise RuntimeError("the text I/O library does not read back what it wrote")
    for field, v in zip((line.split(",")[0] for line in text.decode().splitlines()), x):
        if float(field) != v or _digits(field) != _digits(repr(float(v))):
            raise RuntimeError(f"the text I/O library wrote {field} for {v!r}")


def _digits(text: str) -> str:
    """The significant digits of a number's text."""
    return text.lower().split("e")[0].replace("-", "").replace(".", "").strip("0")
