"""Table in, tables out: the streaming jobs behind the commands.

A job reads a trajectory table chunk by chunk (:class:`rnea.tables.TableReader`), picks the
columns the computation needs (:class:`rnea.columns.ColumnMap`), runs the kernel on the
chunk and appends the results to one or more output tables, all committed together at the
end (nothing is left behind by a run that fails).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from . import dynamics, tables
from .derived import joint_torque_parts
from .columns import FTIP_COLUMNS, ColumnMap
from .errors import RneaError, TrajectoryError
from .model import Model
from .tables import (OutputSet, Prefetch, Progress, TableReader, TableWriter,
                     check_distinct_paths, display_name)

DUMP_FILES = ("twists.csv", "accelerations.csv", "wrenches.csv", "transforms.csv")
#: Chunks parsed ahead of the computation, at most (memory: about 4 MB each for a 6-joint arm).
READ_AHEAD = 4
#: Also in the dump: the torque split into the rigid-body part and the joint terms.
JOINT_TORQUES_FILE = "joint_torques.csv"
JOINT_TORQUE_PARTS = ("rb", "armature", "viscous", "coulomb")
#: Every file a dump directory gets.
DUMP_DIR_FILES = DUMP_FILES + (JOINT_TORQUES_FILE,)
_TWIST = ("wx", "wy", "wz", "vx", "vy", "vz")
_WRENCH = ("mx", "my", "mz", "fx", "fy", "fz")
_TRANSFORM = ("R11", "R12", "R13", "px", "R21", "R22", "R23", "py", "R31", "R32", "R33", "pz")


def dump_headers(n: int) -> dict:
    """Column names of the dump tables (without the time column)."""
    return {
        "twists.csv": [f"V{i}_{c}" for i in range(1, n + 1) for c in _TWIST],
        "accelerations.csv": [f"Vdot{i}_{c}" for i in range(1, n + 1) for c in _TWIST],
        "wrenches.csv": [f"F{i}_{c}" for i in range(1, n + 1) for c in _WRENCH],
        "transforms.csv": [f"T{i}_{c}" for i in range(1, n + 1) for c in _TRANSFORM],
    }


@dataclass
class Rows:
    """One chunk of inputs: each group is (rows, n) float64 (ftip (rows, 6)), or None."""

    start: int
    t: np.ndarray | None
    groups: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.groups.get(name)


class InputTable:
    """A trajectory table with the columns of the requested groups resolved.

    ``required``: groups that must be present (e.g. q, qd, qdd); ``optional``: groups used
    when present (ftip). A missing group is one error listing every missing column.
    """

    def __init__(self, model: Model, source, required, optional=("ftip",), *,
                 columns: ColumnMap | None = None, allow_nonfinite: bool = False,
                 ignore_extra: bool = False):
        self.model = model
        self.columns = columns or ColumnMap()
        self.ignore_extra = ignore_extra
        self.reader = TableReader(source, allow_nonfinite=allow_nonfinite)
        try:
            self._resolve(model, required, optional)
        except BaseException:
            self.reader.close()
            raise

    def _resolve(self, model, required, optional):
        header = self.reader.header
        self.names = {}
        missing = []
        for g in list(required) + list(optional):
            names = self.columns.group(g, model.joint_names, model.link_names)
            absent = [c for c in names if c not in header]
            if g in required:
                missing += absent
            elif absent and len(absent) < len(names):
                raise TrajectoryError(f"tip wrench columns incomplete: missing {', '.join(absent)}"
                                      f" (give all six of {', '.join(names)} or none)",
                                      self.reader.source, "header")
            if not absent:
                self.names[g] = names
        if missing:
            raise TrajectoryError(
                f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} for "
                f"{model.name} ({model.n} joints); the header has: "
                f"{', '.join(header[:12])}{', ...' if len(header) > 12 else ''} "
                f"(map other names with --columns)", self.reader.source, "header")
        if self.columns.time is not None and self.columns.time not in header:
            raise TrajectoryError(f"time column '{self.columns.time}' not in the header",
                                  self.reader.source, "header")
        self.time_name = self.columns.time_column(header)
        if not self.ignore_extra:
            check_extra_columns(self.columns, header, model.n, model.name, self.reader.source,
                                [c for names in self.names.values() for c in names])

    @property
    def source(self) -> str:
        return self.reader.source

    def __iter__(self):
        wanted = ([self.time_name] if self.time_name else []) + [
            c for names in self.names.values() for c in names]
        # A column may serve two groups; read it once.
        wanted = list(dict.fromkeys(wanted))
        for chunk in self.reader.chunks(wanted):
            cols = chunk.columns
            groups = {g: np.column_stack([cols[c] for c in names]) if chunk.rows else
                      np.empty((0, len(names))) for g, names in self.names.items()}
            yield Rows(chunk.start, cols[self.time_name] if self.time_name else None, groups)

    def close(self):
        self.reader.close()


def check_extra_columns(columns: ColumnMap, header, n: int, robot: str, source, used=()):
    """Refuse joint columns past the ``n`` joints of ``robot`` (q7 for 6): nothing is
    silently left unread. ``--ignore-extra`` (``ignore_extra=True``) reads such a table."""
    extra = columns.extra(header, n, used)
    if extra:
        shown = ", ".join(extra[:8]) + (", ..." if len(extra) > 8 else "")
        raise TrajectoryError(
            f"column{'s' if len(extra) > 1 else ''} {shown} for joints past the {n} of "
            f"{robot}: a table for another robot? (--ignore-extra reads it anyway)",
            source, "header")


def check_ftip(ftip, allow_nonfinite: bool = False, *, flag: bool = True):
    """The constant tip wrench (--ftip) as a (6,) array (or None), finite unless allowed;
    ``flag``: the command has --allow-nan (the message then names it)."""
    if ftip is None:
        return None
    f = np.asarray(ftip, dtype=np.float64)
    if f.shape != (6,):
        raise RneaError(f"--ftip: expected 6 numbers (MX MY MZ FX FY FZ), got shape {f.shape}")
    if not allow_nonfinite and not np.isfinite(f).all():
        raise RneaError(f"--ftip: values must be finite, got {f.tolist()}"
                        + (" (--allow-nan lets NaN and infinity through)" if flag else ""))
    return f


def check_outputs(model: Model, source, outputs):
    """No output may overwrite the trajectory or the robot file it was computed from."""
    robot_file = [model.source] if model.source and os.path.isfile(model.source) else []
    check_distinct_paths([source] + robot_file, outputs)


def _with_time(rows: Rows, block: np.ndarray) -> list:
    """The columns of (t, block): views where they are contiguous (dump blocks are)."""
    return ([] if rows.t is None else [rows.t]) + list(block.T)


def _ftip_for(rows: Rows, ftip_const):
    if rows["ftip"] is not None:
        return rows["ftip"]
    return ftip_const


def torques(model: Model, source, dest="-", *, dump_dir=None, columns: ColumnMap | None = None,
            ftip=None, precision: int | None = None, allow_nonfinite: bool = False,
            threads: int | None = None, derive=None, progress: bool | None = None,
            rows_hint: int | None = None, ignore_extra: bool = False) -> int:
    """``rnea torques``: read q, qd, qdd (and ftip columns), write t, tau1..taun.

    ``rows_hint``: accepted for the callers that pass it (every chunk runs the compiled
    core now, whatever the size of the job).

    ``derive`` (a :class:`rnea.derive.Derivation`): read only t and q, and take qd and qdd
    from them (see :func:`_with_derivatives`).

    ``ftip`` is a constant tip wrench (6,) used when the table has no ftip columns (finite
    unless ``allow_nonfinite``). ``ignore_extra``: read a table with columns for joints past
    the robot's (q7 for 6 joints), which is otherwise an error.
    With ``dump_dir``, also writes the per-link tables of :data:`DUMP_FILES` and
    :data:`JOINT_TORQUES_FILE` (tau = tau_rb + tau_armature + tau_viscous + tau_coulomb,
    columns tau_rb1..n, tau_armature1..n, ...). Returns the
    number of rows processed.

    Chunk k+1 is read while chunk k is computed and chunk k-1 written (each in a thread of
    its own). ``progress``: a bar on stderr (None: when stderr is a terminal).
    """
    n = model.n
    ftip = check_ftip(ftip, allow_nonfinite)
    outputs = [dest] + ([os.path.join(dump_dir, f) for f in DUMP_DIR_FILES]
                        if dump_dir else [])
    check_outputs(model, source, outputs)
    table = InputTable(model, source, ("q",) if derive else ("q", "qd", "qdd"), ("ftip",),
                       columns=columns, allow_nonfinite=allow_nonfinite,
                       ignore_extra=ignore_extra)
    tcol = [table.time_name] if table.time_name else []
    total = 0
    made_dir = False
    if dump_dir is not None:  # 30 numbers out per number in: fewer, larger writes
        table.reader.chunk_bytes = 4 * tables.CHUNK_BYTES
    # Read ahead: up to READ_AHEAD chunks wait, so the parser goes on while we compute and
    # write.
    chunks = Prefetch(_with_derivatives(table, derive), depth=READ_AHEAD)
    compiled = None  # the compiled core, for every chunk
    bar = Progress("rnea torques", progress)
    try:
        if dump_dir is not None:
            made_dir = _make_dump_dir(dump_dir)
        with OutputSet() as out:
            tau_w = out.add(TableWriter(dest, tcol + [f"tau{i}" for i in range(1, n + 1)],
                                        precision))
            dumps = {}
            if dump_dir is not None:
                for fname, header in dump_headers(n).items():
                    dumps[fname] = out.add(TableWriter(os.path.join(dump_dir, fname),
                                                       tcol + header, precision))
                dumps[JOINT_TORQUES_FILE] = out.add(TableWriter(
                    os.path.join(dump_dir, JOINT_TORQUES_FILE),
                    tcol + [f"tau_{p}{i}" for p in JOINT_TORQUE_PARTS for i in range(1, n + 1)],
                    precision))
            for rows in chunks:
                f = _ftip_for(rows, ftip)
                if dumps:
                    r = _newton_euler_rows(model, rows, f, threads, compiled)
                    dumps["twists.csv"].write(_with_time(rows, r.V))
                    dumps["accelerations.csv"].write(_with_time(rows, r.Vdot))
                    dumps["wrenches.csv"].write(_with_time(rows, r.F))
                    dumps["transforms.csv"].write(_with_time(rows, r.T))
                    # newton_euler is the rigid body alone; the joint terms are added here,
                    # in the order inverse_dynamics adds them, so that tau is the same.
                    parts = joint_torque_parts(model, rows["qd"], rows["qdd"])
                    tau = r.tau + (parts["armature"] + (parts["viscous"] + parts["coulomb"]))
                    dumps[JOINT_TORQUES_FILE].write(_with_time(rows, np.column_stack(
                        [r.tau] + [parts[p] for p in JOINT_TORQUE_PARTS[1:]])))
                else:
                    tau = dynamics.inverse_dynamics(model, rows["q"], rows["qd"], rows["qdd"],
                                                    f, threads=threads, compiled=compiled)
                tau_w.write(_with_time(rows, tau))
                total += tau.shape[0]
                bar.update(*table.reader.progress)
    except BaseException:
        if made_dir:  # a failed run leaves nothing behind, not even an empty directory
            try:
                os.rmdir(dump_dir)
            except OSError:
                pass
        raise
    finally:
        chunks.close()
        bar.close()
        table.close()
    return total


def _newton_euler_rows(model: Model, rows: Rows, ftip, threads, compiled):
    """:func:`rnea.dynamics.newton_euler` on a chunk, in the layout of the dump tables:
    T (N, 12 n) as [R | p] rows, V, Vdot, F (N, 6 n), link by link; each column a
    contiguous array (views of the kernel's output, no copies)."""
    from types import SimpleNamespace

    _, q, qd, qdd, ftip, vdot0 = dynamics._prepare(model, rows["q"], rows["qd"], rows["qdd"],
                                                   ftip, True)
    tau, T, V, Vd, F = dynamics._run(model, q, qd, qdd, ftip, vdot0, True, compiled, threads)
    N = tau.shape[0]
    T, V, Vd, F = (x.reshape(-1, N).T for x in (T, V, Vd, F))
    return SimpleNamespace(tau=tau, T=T, V=V, Vdot=Vd, F=F)


def _with_derivatives(table: InputTable, derive):
    """The table's chunks, with qd and qdd derived from (t, q) when ``derive`` is given.

    A smoothing window reaches across chunk boundaries (and a spline spans the whole file),
    so the t and q columns are first read whole (8 (n + 1) bytes a row) and differentiated
    at once; the chunks are then read again and given their slices. The result is the same
    whatever the chunking, and the same as ``rnea derive`` followed by ``rnea torques``.
    """
    if derive is None:
        yield from table
        return
    from .derive import derive as differentiate

    if table.time_name is None:
        raise TrajectoryError("--derive needs a time column (t or time; map another with "
                              "--columns t=NAME)", table.source, "header")
    parts = [(rows.t, rows["q"]) for rows in table]
    n = table.model.n
    t = np.concatenate([p[0] for p in parts]) if parts else np.empty(0)
    q = np.concatenate([p[1] for p in parts]) if parts else np.empty((0, n))
    qd, qdd = differentiate(t, q, derive, table.source, table.time_name)
    for rows in table:
        lo, hi = rows.start, rows.start + rows["q"].shape[0]
        rows.groups["qd"] = qd[lo:hi]
        rows.groups["qdd"] = qdd[lo:hi]
        yield rows


def _make_dump_dir(path) -> bool:
    """Create the dump directory unless it exists; True if it was created."""
    if os.path.isdir(path):
        return False
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise RneaError(f"cannot create the dump directory: {parent} does not exist", str(path))
    try:
        os.mkdir(path)
    except OSError as exc:
        raise RneaError(f"cannot create the dump directory: {exc.strerror}", str(path)) from None
    return True


__all__ = ["torques", "InputTable", "Rows", "dump_headers", "DUMP_FILES", "FTIP_COLUMNS",
           "display_name"]
