"""Atomic, all-or-nothing outputs: a file appears whole or not at all, and the outputs of
a run (torques plus dumps, a robot plus its report, a job's outputs plus its record) are put
in place together (:class:`OutputSet`) or none.

Every command's files go through an :class:`OutputSet`; the rules it keeps:

- A regular file (or a new name) is written to a temporary file beside it
  (``.rnea-XXXX.part``) and renamed over it at the commit; messages name the user's path,
  never the temporary one.
- An existing output that is not a regular file (a device such as ``/dev/null``, a FIFO, a
  socket) is written to in place, never renamed over (root would replace the device).
- No output may be an input (:func:`check_distinct_paths`): stdin's file, a bag directory's
  files, the files a robot model pulls in are inputs too.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import stat
import sys
import tempfile
import threading
from pathlib import Path

from ..errors import RneaError
from .reader import shown


@contextlib.contextmanager
def atomic_path(dest, suffix: str = ".part"):
    """A path to write ``dest`` through (see :meth:`OutputSet.path`), put in place when the
    block succeeds: a one-file :class:`OutputSet`.

    For outputs written whole by another library (a figure, a YAML text); a failure or an
    interrupt removes the temporary file and leaves an existing ``dest`` untouched.
    """
    with OutputSet() as out:
        path = out.path(dest, suffix)
        try:
            yield path
        except OSError as exc:  # a write to the temporary (or a device: dest itself)
            if getattr(exc, "filename", None) not in (None, path):
                raise
            raise RneaError(exc.strerror or str(exc), dest) from None


def check_destination(dest: str, target: str):
    """An output can be put at ``dest`` (``target``: its real path): its directory
    exists and it is not a directory."""
    directory = os.path.dirname(target)
    if not os.path.isdir(directory):
        raise RneaError(f"output directory does not exist: {shown(directory)}", dest)
    if os.path.isdir(target):
        raise RneaError("is a directory, expected an output file name", dest)


def check_writable(dest):
    """Fail now as the output ``dest`` would fail at its commit (its directory missing, a
    directory at its name, a temporary file not creatable beside it: a read-only directory
    or file system, named by the user's path), for a command that writes its outputs whole
    after long work. ``None`` and "-" (stdout) pass."""
    if dest not in (None, "-"):
        _Staged(dest).abort()


def is_special(path) -> bool:
    """``path`` exists and is neither a regular file nor a directory (a device, a FIFO, a
    socket): an output there is written in place."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def temporary(dest: str, target: str, suffix: str = ".part") -> tuple[int, str]:
    """(fd, path) of a new temporary file beside ``target`` for the output ``dest``; an
    error names ``dest`` (a read-only directory, say), not the temporary name."""
    try:
        return tempfile.mkstemp(prefix=".rnea-", suffix=suffix, dir=os.path.dirname(target))
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, dest) from None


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
    aside: str | None = tmp + ".old"
    try:
        os.link(target, tmp + ".old")
    except OSError:  # no hard links here: replaced, but not restorable
        aside = None
    try:
        os.replace(tmp, target)
    except BaseException:
        if aside is not None:
            os.unlink(aside)
        raise
    return Installed(target, aside, False) if aside else Installed(None, None, None)


def install_temporary(tmp: str | None, target: str, dest: str) -> Installed:
    """:func:`install` the finished temporary file ``tmp`` of the output ``dest``; on a
    failure ``tmp`` is removed and the error names ``dest``. No ``tmp`` (an output written
    in place): nothing to do."""
    if not tmp:
        return Installed(None, None, None)
    try:
        return install(tmp, target)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise OSError(exc.errno, exc.strerror, dest) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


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
    return fn is not None and fn(-100, os.fsencode(a), -100, os.fsencode(b), _RENAME_EXCHANGE) == 0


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


class _Staged:
    """A file output written whole by the caller, through :attr:`path` (see
    :meth:`OutputSet.path`); the same interface as a :class:`rnea.io.writer.TableWriter`
    for the commit."""

    memory = None

    def __init__(self, dest, suffix: str = ".part"):
        self.dest = str(dest)
        self.target = os.path.realpath(self.dest)
        check_destination(self.dest, self.target)
        #: Written in place (see :func:`is_special`).
        self.device = is_special(self.dest)
        self._tmp = None
        if self.device:
            self.path = self.dest
        else:
            fd, self._tmp = temporary(self.dest, self.target, suffix)
            os.close(fd)
            self.path = self._tmp

    def flush(self, background: bool = False):
        pass

    def finish(self):
        pass

    def install(self) -> Installed:
        tmp, self._tmp = self._tmp, None
        return install_temporary(tmp, self.target, self.dest)

    def abort(self):
        tmp, self._tmp = self._tmp, None
        if tmp:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


_local = threading.local()


def _open_sets() -> list:
    """The OutputSets open in this thread, innermost last (None: a :func:`separate` mark)."""
    if not hasattr(_local, "sets"):
        _local.sets = []
    return _local.sets


@contextlib.contextmanager
def separate():
    """OutputSets made inside commit on their own, not with an enclosing one (a batch puts
    each file in place as it is done)."""
    sets = _open_sets()
    sets.append(None)
    try:
        yield
    finally:
        sets.pop()


class OutputSet:
    """The files of a run, put in place together, or none of them.

    Usage::

        with OutputSet() as out:
            w = out.add(TableWriter(dest, header))  # a table written in batches
            p = out.path(figure, ".png")            # a file written whole by a library
            fig.savefig(p)
            out.text(report, text)                  # a text file
        # here every file is complete and in place; on an exception none is, and every
        # temporary file is gone

    ``path``/``text``/``add`` check the destination at once (its directory exists, it is
    not a directory) and create the temporary file beside it, so a bad destination fails
    before any work. Leaving the block writes everything out (a full disk shows here), then
    renames every temporary file over its destination; a rename that fails takes back the
    ones before it. A destination that is a device, FIFO or socket is written in place
    (:func:`is_special`). Errors name the user's paths, never the temporary names.

    An OutputSet entered inside another (``rnea run`` around a command, say) does not
    commit on its own: its finished files join the enclosing set and go in place with its
    (one commit for every output of the run), unless :func:`separate` is in force. Check
    that no output is an input with :func:`check_distinct_paths` first.
    """

    def __init__(self) -> None:
        self.writers: list = []  # of rnea.io.writer.TableWriter, or _Staged

    def add(self, writer):
        """Add ``writer`` (a :class:`rnea.io.writer.TableWriter`) to the set; returns it."""
        if writer.dest != "-" and getattr(writer, "memory", None) is None:
            _check_noted(writer.dest)
            self._check_unique(writer)
        self.writers.append(writer)
        return writer

    def _check_unique(self, writer):
        """Refuse a second output of the run at ``writer``'s file: this set's and those it
        will commit with (a command's record under ``rnea run``, say) are one run."""
        if writer.device:
            return
        sets = [self]
        for s in reversed(_open_sets()):
            if s is None:
                break
            if s is not self:
                sets.append(s)
        for s in sets:
            for w in s.writers:
                if (
                    w.dest != "-"
                    and getattr(w, "memory", None) is None
                    and not w.device
                    and w.target == writer.target
                ):
                    with contextlib.suppress(Exception):
                        writer.abort()  # its temporary file
                    also = "" if w.dest == writer.dest else f" (also named {shown(w.dest)})"
                    raise RneaError(
                        f"two outputs of the run would be this one file{also}; "
                        "choose distinct output names",
                        shown(writer.dest),
                    )

    def path(self, dest, suffix: str = ".part") -> str:
        """The path to write the output ``dest`` to, whole: a new temporary file beside it
        (named ``.rnea-XXXX{suffix}``; the suffix matters to libraries that choose the
        format by the name), or ``dest`` itself if it is a device or FIFO."""
        return self.add(_Staged(dest, suffix)).path

    def text(self, dest, text: str):
        """The output ``dest`` with the content ``text`` (UTF-8)."""
        with open(self.path(dest), "w", encoding="utf-8") as f:
            f.write(text)

    def __enter__(self):
        _open_sets().append(self)
        return self

    def __exit__(self, exc_type, exc, tb):
        sets = _open_sets()
        if sets and sets[-1] is self:
            sets.pop()
        parent = sets[-1] if sets else None
        if exc_type is None:
            try:
                # Every file complete first (a full disk shows here), then all renamed. The
                # last batches go out side by side, each in its writer's thread.
                for w in self.writers:
                    if w.dest != "-":
                        w.flush(background=True)
                for w in self.writers:
                    w.finish()
                if parent is not None:
                    parent.writers.extend(self.writers)
                    return False
                self._commit()
            except BrokenPipeError:
                self._abort()
                self._pipe_closed()
                raise
            except BaseException as failure:
                self._abort()
                self._renamed(failure)
                raise
        else:
            self._abort()
            if issubclass(exc_type, BrokenPipeError):
                self._pipe_closed()
            self._renamed(exc)
        return False

    def _renamed(self, exc):
        """``exc`` again naming the user's path where it names a temporary file."""
        if not isinstance(exc, OSError) or isinstance(exc, BrokenPipeError):
            return
        for w in self.writers:
            tmp = getattr(w, "path", None) if isinstance(w, _Staged) else None
            if not tmp or tmp == w.dest:
                continue
            if exc.filename == tmp:
                raise OSError(exc.errno, exc.strerror, w.dest) from None
            if tmp in str(exc):
                raise OSError(str(exc).replace(tmp, w.dest)) from None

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
            with contextlib.suppress(Exception):
                w.abort()

    def _pipe_closed(self):
        """stdout's reader went away: the file outputs requested are not silently left
        out (a quiet end is for stdout alone)."""
        files = [w.dest for w in self.writers if w.dest != "-" and not w.device]
        if files and any(w.dest == "-" for w in self.writers):
            names = ", ".join(shown(f) for f in files[:6]) + (", ..." if len(files) > 6 else "")
            raise RneaError(
                f"the output pipe closed before the end; not written: {names}", "<stdout>"
            ) from None


def file_identity(path):
    """What makes two names the same file: (device, inode) of an existing file (hard links
    and symbolic links included), else the real path."""
    try:
        st = os.stat(path)
        return ("inode", st.st_dev, st.st_ino)
    except OSError:
        return ("path", os.path.realpath(path))


def stdin_identity():
    """The identity (:func:`file_identity`) of the regular file stdin is redirected from
    (``< file``), or None (a terminal, a pipe, no stdin)."""
    try:
        st = os.fstat(sys.stdin.fileno())
    except (AttributeError, OSError, ValueError):
        return None
    return ("inode", st.st_dev, st.st_ino) if stat.S_ISREG(st.st_mode) else None


def input_files(path) -> list[str]:
    """``path`` and every file it pulls in (an MJCF's included files and meshes, a URDF's
    meshes): all are inputs. A bag directory stands for every file in it."""
    p = str(path)
    out = [p]
    low = p.lower()
    try:
        if low.endswith(".xml") and os.path.isfile(p):
            from ..model import mjcf, urdf

            # An MJCF, or a URDF saved as .xml (each lister finds nothing in the other).
            out += mjcf.referenced_files(p) + urdf.referenced_files(p)
        elif low.endswith(".urdf") and os.path.isfile(p):
            from ..model.urdf import referenced_files

            out += referenced_files(p)
    except (ImportError, AttributeError):  # an importer without the listing
        pass
    except Exception:  # a file that does not parse: its own error comes when it is read
        pass
    return out


def _inside(path: str, directory: str) -> bool:
    real, d = os.path.realpath(path), os.path.realpath(directory)
    return real != d and os.path.commonpath([real, d]) == d


class Inputs:
    """The files a run reads, as files (:func:`file_identity`): ``inputs`` (paths, ``-``
    for stdin) and what each consists of or pulls in (:func:`input_files`); ROS 2 bag
    directories apart (no output may go inside one). :meth:`check` refuses an output that
    is one of them."""

    def __init__(self, inputs=()):
        self.files, self.bag_dirs = {}, []
        for p in inputs:
            self.add(p)

    def add(self, p):
        from .reader import is_bag

        if p is None:
            return
        if str(p) == "-":
            key = stdin_identity()
            if key is not None:
                self.files[key] = ("<stdin>", None)
            return
        for f in input_files(p):
            if os.path.isdir(f):
                if is_bag(f):
                    self._add_bag(f)
                continue
            self.files.setdefault(file_identity(f), (f, None if f == str(p) else str(p)))
            parent = os.path.dirname(f) or "."
            if is_bag(f) and os.path.isfile(os.path.join(parent, "metadata.yaml")):
                self._add_bag(parent)  # one file of a ROS 2 bag directory, given alone

    def _add_bag(self, d):
        """The ROS 2 bag directory ``d``: no output inside it, and each of its files an
        input as a file (a hard link to one elsewhere is that file)."""
        self.bag_dirs.append(d)
        with contextlib.suppress(OSError):
            for entry in os.scandir(d):
                if entry.is_file():
                    self.files.setdefault(file_identity(entry.path), (entry.path, None))

    def check(self, out, key=None):
        """Refuse the output ``out`` if it is an input (``key``: its file_identity)."""
        for d in self.bag_dirs:
            if _inside(str(out), d):
                raise RneaError(
                    f"output inside the input bag directory {shown(d)} (every "
                    "file in it is part of the bag); choose another output name",
                    shown(out),
                )
        key = file_identity(out) if key is None else key
        if key in self.files:
            name, model = self.files[key]
            what = (
                "stdin's file"
                if name == "<stdin>"
                else f"{shown(name)}, which {shown(model)} pulls in"
                if model
                else shown(name)
                if os.path.realpath(name) != os.path.realpath(out)
                else None
            )
            raise RneaError(
                "output path is the same as the input file"
                + (f" ({what})" if what else "")
                + "; choose another output name",
                shown(out),
            )


#: Per running command (innermost last): the inputs noted with :func:`note_input`.
_noted: list = []


@contextlib.contextmanager
def inputs_scope():
    """Inputs noted (:func:`note_input`) in the block are refused as the destination of
    any output an :class:`OutputSet` makes in it (the command line runs each command in
    one; an inner scope, a command under ``rnea run``, sees the outer one's too)."""
    scope = Inputs()
    if _noted:
        scope.files, scope.bag_dirs = dict(_noted[-1].files), list(_noted[-1].bag_dirs)
    _noted.append(scope)
    try:
        yield scope
    finally:
        _noted.remove(scope)


def note_input(path):
    """``path`` (and what it pulls in) is an input of the running command: no output of
    it may replace it (see :func:`inputs_scope`; nothing outside one)."""
    if _noted:
        _noted[-1].add(path)


def _check_noted(dest):
    if _noted and not is_special(dest):
        _noted[-1].check(dest)


def check_distinct_paths(inputs, outputs):
    """No output may overwrite an input, and no two outputs of a run may be the same file
    (both compared as files, see :func:`file_identity`).

    Inputs include stdin's file (``-`` redirected from a file), every file a model pulls in
    (:func:`input_files`) and, for a ROS 2 bag directory, every file in it (an output may
    not go inside it). An output that is a device or FIFO (/dev/null) is written in place:
    it replaces no file, and may take several outputs."""
    ins = Inputs(inputs)
    seen = {}
    for out in outputs:
        if out is None or str(out) == "-" or is_special(out):
            continue
        key = file_identity(out)
        ins.check(out, key)
        if key in seen:
            also = "" if str(seen[key]) == str(out) else f" (also named {shown(seen[key])})"
            raise RneaError(
                f"two outputs of the run would be this one file{also}; choose "
                "distinct output names",
                shown(out),
            )
        seen[key] = out


def output_path(directory, name: str) -> str:
    return str(Path(directory) / name)
