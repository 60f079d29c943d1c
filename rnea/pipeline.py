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

from . import dynamics
from .columns import FTIP_COLUMNS, ColumnMap
from .errors import RneaError, TrajectoryError
from .model import Model
from .tables import OutputSet, TableReader, TableWriter, check_distinct_paths, display_name

DUMP_FILES = ("twists.csv", "accelerations.csv", "wrenches.csv", "transforms.csv")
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
                 columns: ColumnMap | None = None, allow_nonfinite: bool = False):
        self.model = model
        self.columns = columns or ColumnMap()
        self.reader = TableReader(source, allow_nonfinite=allow_nonfinite)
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


def _with_time(rows: Rows, block: np.ndarray) -> np.ndarray:
    if rows.t is None:
        return block
    return np.column_stack([rows.t, block])


def _ftip_for(rows: Rows, ftip_const):
    if rows["ftip"] is not None:
        return rows["ftip"]
    return ftip_const


def torques(model: Model, source, dest="-", *, dump_dir=None, columns: ColumnMap | None = None,
            ftip=None, precision: int | None = None, allow_nonfinite: bool = False,
            threads: int | None = None) -> int:
    """``rnea torques``: read q, qd, qdd (and ftip columns), write t, tau1..taun.

    ``ftip`` is a constant tip wrench (6,) used when the table has no ftip columns.
    With ``dump_dir``, also writes the per-link tables of :data:`DUMP_FILES`. Returns the
    number of rows processed.
    """
    n = model.n
    outputs = [dest] + ([os.path.join(dump_dir, f) for f in DUMP_FILES] if dump_dir else [])
    check_distinct_paths([source], outputs)
    if dump_dir is not None:
        _make_dump_dir(dump_dir)
    table = InputTable(model, source, ("q", "qd", "qdd"), ("ftip",), columns=columns,
                       allow_nonfinite=allow_nonfinite)
    tcol = [table.time_name] if table.time_name else []
    total = 0
    try:
        with OutputSet() as out:
            tau_w = out.add(TableWriter(dest, tcol + [f"tau{i}" for i in range(1, n + 1)],
                                        precision))
            dumps = {}
            if dump_dir is not None:
                for fname, header in dump_headers(n).items():
                    dumps[fname] = out.add(TableWriter(os.path.join(dump_dir, fname),
                                                       tcol + header, precision))
            for rows in table:
                f = _ftip_for(rows, ftip)
                if dumps:
                    r = dynamics.newton_euler(model, rows["q"], rows["qd"], rows["qdd"], f,
                                              threads=threads)
                    N = r.tau.shape[0]
                    dumps["twists.csv"].write(_with_time(rows, r.V.reshape(N, -1)))
                    dumps["accelerations.csv"].write(_with_time(rows, r.Vdot.reshape(N, -1)))
                    dumps["wrenches.csv"].write(_with_time(rows, r.F.reshape(N, -1)))
                    dumps["transforms.csv"].write(
                        _with_time(rows, r.T[:, :, :3, :].reshape(N, -1)))
                    tau = r.tau
                else:
                    tau = dynamics.inverse_dynamics(model, rows["q"], rows["qd"], rows["qdd"],
                                                    f, threads=threads)
                tau_w.write(_with_time(rows, tau))
                total += tau.shape[0]
    finally:
        table.close()
    return total


def _make_dump_dir(path):
    if os.path.isdir(path):
        return
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise RneaError(f"cannot create the dump directory: {parent} does not exist", str(path))
    try:
        os.mkdir(path)
    except OSError as exc:
        raise RneaError(f"cannot create the dump directory: {exc.strerror}", str(path)) from None


__all__ = ["torques", "InputTable", "Rows", "dump_headers", "DUMP_FILES", "FTIP_COLUMNS",
           "display_name"]
