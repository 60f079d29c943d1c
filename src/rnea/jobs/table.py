"""The input side of a job: a trajectory table with the columns of the requested groups
resolved (:class:`InputTable`), read as chunks of :class:`Rows`; the dump tables' headers
and the row helpers the jobs share (checks of ftip and outputs, time columns).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, TrajectoryError
from ..io.columns import ColumnMap
from ..io.outputs import check_distinct_paths
from ..io.reader import TableReader
from ..model import Model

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


def dump_headers(n: int, floating: bool = False) -> dict:
    """Column names of the dump tables (without the time column). A floating base is link
    0, first: V0 its body twist, Vdot0 its acceleration with gravity, F0 the residual
    wrench, T0 = T_{b,s}, all in {b} (as :func:`rnea.newton_euler` gives them)."""
    links = range(0 if floating else 1, n + 1)
    return {
        "twists.csv": [f"V{i}_{c}" for i in links for c in _TWIST],
        "accelerations.csv": [f"Vdot{i}_{c}" for i in links for c in _TWIST],
        "wrenches.csv": [f"F{i}_{c}" for i in links for c in _WRENCH],
        "transforms.csv": [f"T{i}_{c}" for i in links for c in _TRANSFORM],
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
                 ignore_extra: bool = False, loads=()):
        from ..io import loads as load_columns

        self.model = model
        self.loads = load_columns.resolve(loads, model)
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
                what = "tip wrench" if g == "ftip" else "base wrench"
                raise TrajectoryError(f"{what} columns incomplete: missing {', '.join(absent)}"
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
        if self.loads:
            from ..io import loads as load_columns

            self.names.update(load_columns.columns(self.loads, header, self.reader.source))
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


def with_time(rows: Rows, block: np.ndarray) -> list:
    """The columns of (t, block): views where they are contiguous (dump blocks are)."""
    return ([] if rows.t is None else [rows.t]) + list(block.T)


def fext_for(table: InputTable, rows: Rows, q=None):
    """The kernel's loads (rows, n, 6) for the table's --load columns at ``q`` (default the
    rows' q), or None without loads."""
    if not table.loads:
        return None
    from ..io import loads as load_columns

    return load_columns.fext(table.model, table.loads, rows.groups,
                             rows["q"] if q is None else q, rows["base_pose"])


def refuse_floating(model: Model, command: str):
    """A one-line error for a command that does not handle a floating base (rather than an
    answer for a fixed one)."""
    if model.floating:
        raise RneaError(f"rnea {command} does not handle a floating base yet ({model.name} "
                        "has one); rnea torques does", model.source or None)


def base_groups(model: Model, which=None) -> tuple:
    """The input groups a floating model's jobs require (none for a fixed base): ``which``
    of base_pose, base_twist, base_dtwist (default all)."""
    from ..io.columns import BASE_GROUPS

    return tuple(which if which is not None else BASE_GROUPS) if model.floating else ()


#: How the base velocity columns are meant (--base-velocity).
BASE_VELOCITIES = ("body", "mujoco")


def base_for(table: InputTable, rows: Rows, velocity: str = "body"):
    """The rows' :class:`rnea.BaseState` from the base columns (None for a fixed base); a
    quaternion whose norm is off 1 by more than 1e-6 is an error naming its line and row.

    ``velocity`` "body": base_w*, base_v* are the body twist (w_b, v_b) in {b}, base_d* its
    derivative. "mujoco": they are a free joint's qvel and qacc, base_v* the velocity of
    {b}'s origin in the world and base_w* the angular velocity in {b}, base_dv*, base_dw*
    their time derivatives; converted (docs/tables.md): v_b = R^T v_s and
    dv_b = R^T a_s - w_b x v_b, w_b and dw_b as they are."""
    if not table.model.floating:
        return None
    from ..kernel.dynamics import BaseState

    pose = rows["base_pose"]
    if pose is None:  # a command that needs no pose (bias)
        return BaseState(None, rows["base_twist"], rows["base_dtwist"])
    norm = np.sqrt((pose[:, 3:] ** 2).sum(axis=1))
    # NaN passes (--allow-nan): the kernel then gives NaN, as for any other column.
    bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-6)
    if bad.size:
        r = rows.start + int(bad[0])
        reader = table.reader
        where = (f"row {r + 1}" if reader.parquet else
                 f"line {reader._line_of_row(r)} (row {r + 1})")
        raise TrajectoryError(f"base quaternion (base_qw, base_qx, base_qy, base_qz) has norm "
                              f"{norm[bad[0]]:.9g}, not 1 (to 1e-6)", table.source, where)
    twist, dtwist = rows["base_twist"], rows["base_dtwist"]
    if velocity == "mujoco":
        from ..io.loads import quaternion_matrix

        R = quaternion_matrix(pose[:, 3:])
        w = twist[:, :3]
        v_b = np.einsum("nji,nj->ni", R, twist[:, 3:])
        dv_b = np.einsum("nji,nj->ni", R, dtwist[:, 3:]) - np.cross(w, v_b)
        twist = np.concatenate([w, v_b], axis=1)
        dtwist = np.concatenate([dtwist[:, :3], dv_b], axis=1)
    elif velocity != "body":
        raise RneaError(f"--base-velocity: expected one of {', '.join(BASE_VELOCITIES)}, "
                        f"got {velocity!r}")
    return BaseState(pose, twist, dtwist)


def ftip_for(rows: Rows, ftip_const):
    if rows["ftip"] is not None:
        return rows["ftip"]
    return ftip_const


__all__ = ["BASE_VELOCITIES", "InputTable", "Rows", "base_for", "base_groups", "dump_headers",
           "DUMP_FILES", "DUMP_DIR_FILES", "JOINT_TORQUES_FILE", "JOINT_TORQUE_PARTS",
           "check_extra_columns", "check_ftip", "check_outputs", "fext_for", "ftip_for",
           "refuse_floating", "with_time"]
