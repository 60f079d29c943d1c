"""Atomic, all-or-nothing outputs: a file appears whole or not at all, and the outputs of
a run (torques plus dumps, say) are put in place together (:class:`OutputSet`) or none.

Also the checks that no output overwrites an input nor another output of the same run.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import stat
import sys
import tempfile
from pathlib import Path

from ..errors import RneaError
from .reader import shown


@contextlib.contextmanager
def atomic_path(dest, suffix: str = ".part"):
    """A temporary path beside ``dest``, renamed to ``dest`` when the block succeeds.

    For outputs written whole by another library (a figure, a YAML text); a failure or an
    interrupt removes the temporary file and leaves an existing ``dest`` untouched.
    """
    dest = str(dest)
    target = os.path.realpath(dest)
    check_destination(dest, target)
    fd, tmp = tempfile.mkstemp(prefix=".rnea-", suffix=suffix, dir=os.path.dirname(target))
    os.close(fd)
    try:
        yield tmp
        check_destination(dest, target)
        try:
            installed = install(tmp, target)
        except OSError as exc:
            raise OSError(exc.errno, exc.strerror, dest) from None
        installed.done()
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def check_destination(dest: str, target: str):
    """An output can be put at ``dest`` (``target``: its real path): its directory
    exists and it is not a directory."""
    directory = os.path.dirname(target)
    if not os.path.isdir(directory):
        raise RneaError(f"output directory does not exist: {shown(directory)}", dest)
    if os.path.isdir(target):
        raise RneaError("is a directory, expected an output file name", dest)


class Installed:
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


def install(tmp: str, target: str) -> Installed:
    """Rename ``tmp`` to ``target``, keeping an existing ``target``'s permission bits and
    the old file aside (see :class:`Installed`)."""
    try:
        st = os.stat(target)
        old = stat.S_ISREG(st.st_mode)
    except FileNotFoundError:
        old = False
    os.chmod(tmp, stat.S_IMODE(st.st_mode) if old else 0o666 & ~_umask())
    if not old:
        os.replace(tmp, target)
        return Installed(target, None, False)
    if _exchange(tmp, target):
        return Installed(target, tmp, True)  # tmp now names the old file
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
    return Installed(target, aside, False) if aside else Installed(None, None, None)


_RENAME_EXCHANGE = 2


@functools.cache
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
        self.writers: list = []  # of rnea.io.writer.TableWriter

    def add(self, writer):
        """Add ``writer`` (a :class:`rnea.io.writer.TableWriter`) to the set; returns it."""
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
                        w.flush(background=True)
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
            if w.dest != "-" and getattr(w, "memory", None) is None:
                check_destination(w.dest, w.target)
        done = []
        try:
            for w in self.writers:
                done.append(w.install())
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
