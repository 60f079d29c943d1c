"""Motor sizing (``rnea stats``): per-joint torque figures of a torques table, against limits.

One pass over the table, chunk by chunk (memory bounded by a chunk, whatever the length),
gives per joint i, over the N rows (every row weighs the same: the figures of a uniformly
sampled log):

* ``peak_abs``   max |tau_i| (N m, or N for a prismatic joint), ``t_peak`` the time of its first
  occurrence (the ``t`` column; without one, the row index, 0-based);
* ``rms``        sqrt(sum tau_i^2 / N); ``mean_abs`` sum |tau_i| / N;
* with qd (in the table, or a row-aligned trajectory): ``peak_power`` max |tau_i qd_i| and
  ``rms_power`` sqrt(sum (tau_i qd_i)^2 / N) (W);
* with limits in the robot (``effort_limit``, ``velocity_limit``, inf where none):
  ``effort_limit`` and ``effort_margin`` = effort_limit - peak_abs, and with qd
  ``velocity_limit`` and ``velocity_margin`` = velocity_limit - max |qd_i|; a negative
  margin is a limit exceeded, and every interval of consecutive rows over a limit
  (|tau_i| > effort_limit or |qd_i| > velocity_limit) is listed in :attr:`Stats.intervals`.

A torques table with contact wrenches (``rnea torques --contact``: ``NAME_fx NAME_fy
NAME_fz``, and ``NAME_mx NAME_my NAME_mz`` for a surface or free contact) also gets, per
contact, in :attr:`Stats.contacts`: ``peak_force`` max |f| (N) and ``t_peak`` its first
time, ``rms_force``, ``peak_fx`` .. ``peak_fz`` max |f_x| .. (in {0}), ``peak_moment`` max
|m| (N m; NaN for a point contact) and ``in_contact``, the share of rows with a non-zero
wrench. Any group of three columns ``NAME_fx NAME_fy NAME_fz`` but ``base_``, ``residual_``
and ``ftip_`` is taken as a contact.

A table of measured efforts that are not joint torques (motor currents) is scaled to joint
torques first by ``effort_scale`` (:func:`rnea.effort_scale`: the robot's transmissions, or
given), and every figure is of the torques.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field

import numpy as np

from ..errors import TrajectoryError
from ..io.columns import ColumnMap
from ..io.reader import TableReader
from ..model import Model

#: The output columns, in order (the power and limit ones only when they apply).
BASE_COLUMNS = ("joint", "peak_abs", "t_peak", "rms", "mean_abs")
POWER_COLUMNS = ("peak_power", "rms_power")
EFFORT_COLUMNS = ("effort_limit", "effort_margin")
VELOCITY_COLUMNS = ("velocity_limit", "velocity_margin")
#: Columns of the per-contact figures (:attr:`Stats.contacts`).
CONTACT_COLUMNS = (
    "contact", "peak_force", "t_peak", "rms_force", "peak_fx", "peak_fy", "peak_fz",
    "peak_moment", "in_contact",
)  # fmt: skip
#: Wrench column groups of a torques table that are not contacts.
NOT_CONTACTS = ("base", "residual", "ftip")
#: Columns of the intervals table (:attr:`Stats.intervals`, written by ``rnea stats``).
INTERVAL_COLUMNS = ("joint", "kind", "limit", "start", "end", "rows", "peak", "t_peak")


@dataclass
class Interval:
    """Consecutive rows where joint ``joint`` exceeds its ``kind`` ("effort" or "velocity")
    limit: from ``start`` to ``end`` (times, or row indices without a time column), both
    rows over the limit; ``peak`` the largest |value| in it, at ``t_peak``."""

    joint: str
    kind: str
    limit: float
    start: float
    end: float
    rows: int
    peak: float
    t_peak: float


@dataclass
class Stats:
    """The result of :func:`stats`: ``columns`` (name -> list of n values, "joint" the joint
    names), ``intervals`` (every :class:`Interval` over a limit, by joint then time), the
    number of ``rows`` and whether a ``time`` column was there."""

    columns: dict
    intervals: list = field(default_factory=list)
    rows: int = 0
    time: bool = False
    units: tuple = ()
    #: Non-finite values left out (only with ``allow_nonfinite``).
    skipped: int = 0
    #: Per contact (a torques table's contact wrenches): CONTACT_COLUMNS -> values; None
    #: without contact columns.
    contacts: dict | None = None
    #: What the figures leave out, for the user (a mimic robot's effort limits), or "".
    note: str = ""

    @property
    def exceeded(self) -> bool:
        return bool(self.intervals)

    @property
    def checked(self) -> bool:
        """Some limit was checked: a finite effort limit, or a finite velocity limit with
        qd to check it against."""
        return any(
            np.isfinite(v).any()
            for k in ("effort_limit", "velocity_limit")
            for v in [np.asarray(self.columns.get(k, []), dtype=float)]
        )

    def text(self) -> str:
        """The table as aligned text (numbers to 6 significant digits); the contacts'
        figures after it, when there are some."""
        out = _aligned(self.columns, "joint")
        return out if self.contacts is None else out + "\n" + _aligned(self.contacts, "contact")


def _aligned(columns: dict, key: str) -> str:
    """``columns`` (name -> values, the first ``key`` the row names) as aligned text."""
    names = list(columns)
    cells = [names] + [[_cell(columns[c][r]) for c in names] for r in range(len(columns[key]))]
    widths = [max(len(row[k]) for row in cells) for k in range(len(names))]
    lines = []
    for row in cells:
        lines.append(
            "  ".join(
                v.ljust(w) if k == 0 else v.rjust(w) for k, (v, w) in enumerate(zip(row, widths))
            ).rstrip()
        )
    return "\n".join(lines) + "\n"


def _cell(v) -> str:
    return v if isinstance(v, str) else f"{v:.6g}"


class _Runs:
    """Intervals of consecutive rows where a (rows, n) array of |values| exceeds the limits
    (n,), across chunks."""

    def __init__(self, limits: np.ndarray):
        self.limits = limits
        self.joints = np.flatnonzero(np.isfinite(limits))
        self.open = {}  # joint -> [start, end, rows, peak, t_peak]
        self.done = []  # (joint, start, end, rows, peak, t_peak)

    def add(self, values: np.ndarray, t: np.ndarray):
        for j in self.joints:
            over = values[:, j] > self.limits[j]
            if not over.any() and j not in self.open:
                continue
            edges = np.diff(np.concatenate([[0], over.view(np.int8), [0]]))
            starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
            for a, b in zip(starts, ends):  # rows a..b-1 over
                k = a + int(np.argmax(values[a:b, j]))
                piece = [t[a], t[b - 1], b - a, values[k, j], t[k]]
                cur = self.open.pop(j, None)
                if cur is not None:
                    if a == 0:  # continues the interval open at the end of the last chunk
                        cur[1], cur[2] = piece[1], cur[2] + piece[2]
                        if piece[3] > cur[3]:
                            cur[3], cur[4] = piece[3], piece[4]
                        piece = cur
                    else:
                        self.done.append((j, *cur))
                if b == len(over):
                    self.open[j] = piece
                else:
                    self.done.append((j, *piece))
            if j in self.open and not over[-1:].any():
                self.done.append((j, *self.open.pop(j)))

    def finish(self) -> list:
        for j, cur in self.open.items():
            self.done.append((j, *cur))
        self.open = {}
        return self.done


def _group(columns: ColumnMap, group: str, header, joint_names, link_names, kinds=()):
    """The names of ``group``'s columns in ``header`` for the joints, or None if absent;
    the standard names (tau1), then those ``names="joints"`` writes (tau_<joint>), then, for
    tau with the joints' ``kinds``, OpenSim's (<joint>_moment, <joint>_force)."""
    names = columns.group(group, joint_names, link_names)
    if all(c in header for c in names):
        return names
    if group not in columns.templates:
        candidates = [[f"{group}_{j}" for j in joint_names]]
        if group == "tau" and kinds:
            candidates.append(
                [
                    f"{j}_{'force' if k == 'prismatic' else 'moment'}"
                    for j, k in zip(joint_names, kinds)
                ]
            )
        for named in candidates:
            if all(c in header for c in named):
                return named
    return None


def _count_joints(header, columns: ColumnMap) -> int:
    """Joints of a table read without a robot: tau1..tauk all present, k as large as can be."""
    n = 0
    while True:
        names = columns.group(
            "tau", [f"j{i + 1}" for i in range(n + 1)], [f"link{i + 1}" for i in range(n + 1)]
        )
        if names[-1] not in header:
            return n
        n += 1


def _check_no_gap(header, columns: ColumnMap, n: int, source):
    """Without a robot, torque columns past a missing one (tau1, tau3 without tau2) would be
    left unread: an error naming the missing column."""
    m = len(header) + 1
    names = columns.group(
        "tau", [f"j{i + 1}" for i in range(m)], [f"link{i + 1}" for i in range(m)]
    )
    later = [c for c in names[n + 1 :] if c in header]
    if later:
        hint = f" (`ignore_extra` reads {names[0]}..{names[n - 1]} alone)" if n else ""
        raise TrajectoryError(
            f"missing torque column {names[n]}: {', '.join(later[:6])}"
            f"{', ...' if len(later) > 6 else ''} after it would be left unread{hint}",
            source,
            "header",
            params=("ignore_extra",),
        )


class _Aligned:
    """The qd rows (and t) of a second table, handed out in the row counts asked for."""

    def __init__(self, reader: TableReader, names, time_name):
        self.reader, self.names, self.time_name = reader, names, time_name
        self.wanted = ([time_name] if time_name else []) + list(names)
        self.it = reader.chunks(self.wanted)
        self.buf = []  # of (t or None, qd) blocks
        self.have = 0
        self.taken = 0

    def take(self, rows: int):
        while self.have < rows:
            chunk = next(self.it, None)
            if chunk is None:
                raise TrajectoryError(
                    f"has fewer rows than the torques table (it ends after "
                    f"row {self.taken + self.have}); the two tables must "
                    "match row for row",
                    self.reader.source,
                )
            qd = (
                np.column_stack([chunk.columns[c] for c in self.names])
                if chunk.rows
                else np.empty((0, len(self.names)))
            )
            t = chunk.columns[self.time_name] if self.time_name else None
            self.buf.append((t, qd))
            self.have += chunk.rows
        ts = [b[0] for b in self.buf]
        qd = np.concatenate([b[1] for b in self.buf]) if self.buf else np.empty((0, 0))
        t = np.concatenate(ts) if self.time_name else None
        self.buf = [(t[rows:] if t is not None else None, qd[rows:])] if self.have > rows else []
        self.have -= rows
        self.taken += rows
        return (t[:rows] if t is not None else None), qd[:rows]

    def check_end(self):
        extra = self.have + sum(c.rows for c in self.it)
        if extra:
            raise TrajectoryError(
                f"has {extra} more rows than the torques table ({self.taken});"
                " the two tables must match row for row",
                self.reader.source,
            )


def stats(
    source,
    *,
    model: Model | None = None,
    trajectory=None,
    columns: ColumnMap | None = None,
    allow_nonfinite: bool = False,
    ignore_extra: bool = False,
    effort_scale=None,
) -> Stats:
    """Per-joint figures of the torques in table ``source`` (see the module's docstring).

    ``source``: a table with tau1..taun (or tau_<joint>, or with ``model`` OpenSim's
    <joint>_moment / <joint>_force names; ``columns`` maps apply), and
    optionally qd1..qdn and a time column t. ``model``: names the joints (and fixes n) and
    brings the limits; without it n is the count of tau1, tau2, ... columns.
    ``trajectory``: a second table, row for row the same as ``source`` (the input of
    ``rnea torques``), to take qd (and its time column, which must equal the torques') from
    when ``source`` has none. ``allow_nonfinite``: read NaN and infinite values and leave
    them out of the figures, joint by joint (counted in :attr:`Stats.skipped`); else they
    are an error. ``ignore_extra``: with ``model``, read a table with columns of joints past
    the model's, or a floating base's columns for a fixed-base model (else an error).
    ``effort_scale``: the columns are measured efforts, tau = effort * scale per joint;
    "robot" (the robot's transmissions), n numbers or NAME=VALUE pairs as
    :func:`rnea.effort_scale` takes them; None: the columns are joint torques.

    A robot with mimic joints: the table's columns are its independent joints' generalised
    forces (tau1.., each master's including its mimics' shares, as rnea torques writes
    them). With the mimic joints' own torques too (``tau_<mimic>``, rnea torques
    ``--mimic-torques``), the figures are per kernel joint, each joint's OWN torque (a
    master's: its column less its mimics' shares) against its own effort limit, and each
    joint's own velocity (a mimic's: multiplier times its master's) against its own velocity
    limit. Without them, the figures are per independent joint, the velocity limits
    checked, the effort limits not (``Stats.note`` says so): a master's generalised force
    is not the torque its own motor gives.
    """
    from .table import refuse_coordinates

    mimic = None
    if model is not None and not model.coordinates.trivial:
        if model.coordinates.balls:
            refuse_coordinates(model, "stats", "with `robot`", ("robot",))
        if effort_scale is not None:
            raise TrajectoryError(
                f"`effort_scale` with the mimic joints of {model.name} is not handled yet "
                "(a motor's effort is its own joint's, not the generalised force)",
                model.source or None,
                params=("effort_scale",),
            )
        mimic = _MimicView(model)
    columns = columns or ColumnMap()
    reader = TableReader(source, allow_nonfinite=allow_nonfinite)
    others = []
    try:
        header = reader.header
        if mimic is not None:
            joints, links = mimic.names, mimic.links
            n = len(joints)
        elif model is not None:
            joints, links = model.joint_names, model.link_names
            n = model.n
        else:
            n = _count_joints(header, columns)
            if not ignore_extra:
                _check_no_gap(header, columns, n, reader.source)
            joints = tuple(f"j{i + 1}" for i in range(n))
            links = tuple(f"link{i + 1}" for i in range(n))
        kinds = mimic.kinds if mimic is not None else model.kinds if model is not None else ()
        tau = _group(columns, "tau", header, joints, links, kinds) if n else None
        own = mimic.own_columns(header) if mimic is not None else None
        if tau is None and model is not None:
            want = columns.group("tau", joints, links)
            missing = [c for c in want if c not in header]
            if len(missing) < len(want):  # some of the robot's joints have no torque column
                raise TrajectoryError(
                    f"missing torque column{'s' if len(missing) > 1 else ''} "
                    f"{', '.join(missing[:12])}{', ...' if len(missing) > 12 else ''} for "
                    f"{model.name} ({n} joints; the table has {len(want) - len(missing)} of "
                    "them)",
                    reader.source,
                    "header",
                )
        if tau is None:
            want = columns.group("tau", joints or ("j1",), links or ("link1",))
            raise TrajectoryError(
                f"no torque columns: expected {', '.join(want[:3])}"
                f"{', ...' if len(want) > 3 else ''} (the output of rnea torques; map other "
                f"names with `columns` tau=...); the header has: {', '.join(header[:12])}"
                f"{', ...' if len(header) > 12 else ''}",
                reader.source,
                "header",
                params=("columns",),
            )
        if model is not None and not ignore_extra:
            from .table import check_extra_columns

            qd_here = _group(columns, "qd", header, joints, links)
            check_extra_columns(
                columns,
                header,
                n,
                model.name,
                reader.source,
                tau + (qd_here or []) + (own or []),
                floating=model.floating,
                mimic=mimic is not None,
            )
        time_name = columns.time_column(header)
        qd = _group(columns, "qd", header, joints, links)
        aligned = None
        if trajectory is not None:
            if qd is not None:
                raise TrajectoryError(
                    "has qd columns already: give `trajectory` only for a "
                    "torques table without them",
                    reader.source,
                    "header",
                    params=("trajectory",),
                )
            other = TableReader(trajectory, allow_nonfinite=allow_nonfinite)
            others.append(other)
            qd = _group(columns, "qd", other.header, joints, links)
            if qd is None:
                want = columns.group("qd", joints, links)
                raise TrajectoryError(
                    f"missing qd columns ({', '.join(want[:3])}, ...) for the power",
                    other.source,
                    "header",
                )
            aligned = _Aligned(other, qd, columns.time_column(other.header))
        contacts = _Contacts.of(header, set(tau))
        wanted = list(
            dict.fromkeys(
                ([time_name] if time_name else [])
                + tau
                + (own or [])
                + (qd if aligned is None and qd else [])
                + (contacts.columns() if contacts else [])
            )
        )
        has_qd = qd is not None
        scale = None
        if effort_scale is not None:
            from ..model.transmission import effort_scale as scales

            scale = scales(model, effort_scale, n=n)
        if mimic is None:
            acc = _Accumulator(n, has_qd, model)
        elif own is None:  # the independent joints' forces: their velocity limits alone
            acc = _Accumulator(n, has_qd, model, *mimic.independent_limits(), kinds)
        else:
            acc = _Accumulator(model.n, has_qd, model)
        for chunk in reader.chunks(wanted):
            cols = chunk.columns
            T = np.column_stack([cols[c] for c in tau]) if chunk.rows else np.empty((0, n))
            if own is not None:
                T = mimic.own_torques(T, [cols[c] for c in own], chunk.rows)
            if scale is not None:
                T = T * scale
            t = (
                cols[time_name]
                if time_name
                else np.arange(chunk.start, chunk.start + chunk.rows, 1.0)
            )
            Qd = None
            if aligned is not None:
                t2, Qd = aligned.take(chunk.rows)
                if t2 is not None and time_name:
                    bad = np.flatnonzero(t2 != t)
                    if bad.size:
                        r = chunk.start + int(bad[0])
                        raise TrajectoryError(
                            f"time {t2[bad[0]]!r} differs from the torques table's "
                            f"{t[bad[0]]!r}: the two tables must match row for row",
                            aligned.reader.source,
                            f"row {r + 1}, column {aligned.time_name}",
                        )
            elif has_qd:
                Qd = np.column_stack([cols[c] for c in qd]) if chunk.rows else np.empty((0, n))
            if own is not None and Qd is not None:
                Qd = model.coordinates.kernel_velocities(Qd)
            acc.add(T, Qd, t)
            if contacts is not None:
                contacts.add(cols, t)
        if aligned is not None:
            aligned.check_end()
    finally:
        reader.close()
        for o in others:
            o.close()
    if own is not None:
        joints = model.joint_names
    result = acc.result(joints, time_name is not None)
    if contacts is not None:
        result.contacts = contacts.result()
    if mimic is not None and own is None and np.isfinite(model.effort_limit).any():
        result.note = (
            f"the effort limits of {model.name} are not checked: its columns are the "
            "independent joints' generalised forces (a master's includes its mimics'), the "
            "limits each joint's own torque's; a table of rnea torques --mimic-torques "
            f"({', '.join(mimic.own_names[:3])}{', ...' if len(mimic.own_names) > 3 else ''}) "
            "gives them"
        )
    return result


class _MimicView:
    """A robot with mimic joints as stats reads it: its independent joints' columns, and
    each kernel joint's own torque from them and the mimics' own torques."""

    def __init__(self, model: Model):
        from ..io.columns import user_joints

        self.model = model
        joints = user_joints(model)
        self.names = tuple(j[0] for j in joints)
        self.links = tuple(j[1] for j in joints)
        self.kinds = tuple(model.kinds[j[3]] for j in joints)
        c = model.coordinates
        self.own_names = [f"tau_{model.joint_names[m.joint]}" for m in c.mimics]

    def own_columns(self, header):
        """The mimic joints' own torque columns (tau_<mimic>), or None when some is missing."""
        have = set(header)
        return self.own_names if all(c in have for c in self.own_names) else None

    def independent_limits(self):
        """(effort None: not checked, the independent joints' velocity limits (nv,))."""
        m = self.model
        velocity = None
        if m.has_limits:
            velocity = np.asarray(m.velocity_limit, dtype=np.float64)[m.coordinates.carrier]
        return None, velocity

    def own_torques(self, T, own, rows) -> np.ndarray:
        """Each kernel joint's own torque (rows, n) of the generalised forces T (rows, nv)
        and the mimics' own torques ``own`` (k arrays (rows,)): tau_u = P^T tau_k solved
        for the independent joints' (their column less a tau_mimic per mimic)."""
        c = self.model.coordinates
        out = np.empty((rows, c.n))
        out[:, c.carrier] = T
        for m, x in zip(c.mimics, own):
            out[:, m.joint] = x
            out[:, c.carrier[c.vsource[m.joint]]] -= m.multiplier * x
        return out


def contact_columns(header, taken=()) -> dict:
    """{contact name: has moment columns} of a torques table's ``header``: every group
    NAME_fx NAME_fy NAME_fz (none of them in ``taken``, NAME not in :data:`NOT_CONTACTS`),
    in header order; with NAME_mx NAME_my NAME_mz too, a surface or free contact."""
    have = set(header)
    taken = set(taken)
    out = {}
    for c in header:
        if not c.endswith("_fx"):
            continue
        name = c[:-3]
        f = [f"{name}_f{x}" for x in "xyz"]
        if name in NOT_CONTACTS or not have.issuperset(f) or taken.intersection(f):
            continue
        out[name] = have.issuperset(f"{name}_m{x}" for x in "xyz")
    return out


class _Contacts:
    """The per-contact figures (:data:`CONTACT_COLUMNS`) of a torques table's contact
    wrench columns, over its chunks; non-finite rows left out, contact by contact."""

    def __init__(self, names, moments):
        self.names, self.moments = names, moments
        k = len(names)
        self.peak = np.full(k, -np.inf)
        self.t_peak = np.full(k, np.nan)
        self.sum_sq = np.zeros(k)
        self.peak_xyz = np.full((k, 3), -np.inf)
        self.peak_m = np.full(k, -np.inf)
        self.touching = np.zeros(k, dtype=np.int64)
        self.count = np.zeros(k, dtype=np.int64)

    @classmethod
    def of(cls, header, taken) -> _Contacts | None:
        """The contacts of ``header`` (:func:`contact_columns`), or None."""
        found = contact_columns(header, taken)
        return cls(list(found), list(found.values())) if found else None

    def columns(self) -> list:
        out = []
        for name, m in zip(self.names, self.moments):
            out += [f"{name}_f{x}" for x in "xyz"] + ([f"{name}_m{x}" for x in "xyz"] if m else [])
        return out

    def add(self, cols, t):
        for c, (name, has_m) in enumerate(zip(self.names, self.moments)):
            f = np.column_stack([cols[f"{name}_f{x}"] for x in "xyz"])
            m = np.column_stack([cols[f"{name}_m{x}"] for x in "xyz"]) if has_m else None
            ok = np.isfinite(f).all(axis=1) & (True if m is None else np.isfinite(m).all(axis=1))
            if not ok.any():
                continue
            f, tk = f[ok], t[ok]
            norm = np.sqrt((f * f).sum(axis=1))
            k = int(np.argmax(norm))
            if norm[k] > self.peak[c]:  # strictly: the first occurrence keeps the time
                self.peak[c], self.t_peak[c] = norm[k], tk[k]
            self.sum_sq[c] += float((norm * norm).sum())
            self.peak_xyz[c] = np.maximum(self.peak_xyz[c], np.abs(f).max(axis=0))
            touching = norm > 0
            if m is not None:
                mn = np.sqrt((m[ok] ** 2).sum(axis=1))
                self.peak_m[c] = max(self.peak_m[c], float(mn.max()))
                touching |= mn > 0
            self.touching[c] += int(touching.sum())
            self.count[c] += int(ok.sum())

    def result(self) -> dict:
        def peak(x):
            return np.where(np.isfinite(x), x, np.nan)

        n = np.maximum(self.count, 1)
        with np.errstate(invalid="ignore"):
            rms = np.where(self.count > 0, np.sqrt(self.sum_sq / n), np.nan)
            share = np.where(self.count > 0, self.touching / n, np.nan)
        return {
            "contact": list(self.names),
            "peak_force": peak(self.peak).tolist(),
            "t_peak": self.t_peak.tolist(),
            "rms_force": rms.tolist(),
            "peak_fx": peak(self.peak_xyz[:, 0]).tolist(),
            "peak_fy": peak(self.peak_xyz[:, 1]).tolist(),
            "peak_fz": peak(self.peak_xyz[:, 2]).tolist(),
            "peak_moment": [
                float(v) if has else float("nan") for v, has in zip(peak(self.peak_m), self.moments)
            ],
            "in_contact": share.tolist(),
        }


class _Accumulator:
    """The figures of n columns over the chunks; the limits and kinds the model's (or
    ``effort``, ``velocity`` (n,) or None and ``kinds`` given: another view of its joints)."""

    _MODEL = object()

    def __init__(
        self, n: int, has_qd: bool, model: Model | None, effort=_MODEL, velocity=_MODEL, kinds=None
    ):
        self.n, self.has_qd = n, has_qd
        self.rows = 0
        self.peak = np.full(n, -np.inf)
        self.t_peak = np.full(n, np.nan)
        self.sum_sq = np.zeros(n)
        self.sum_abs = np.zeros(n)
        self.peak_power = np.full(n, -np.inf)
        self.sum_sq_power = np.zeros(n)
        self.peak_qd = np.full(n, -np.inf)
        self.count = np.zeros(n, dtype=np.int64)
        self.count_power = np.zeros(n, dtype=np.int64)
        self.skipped = 0
        self.model = model
        has = model is not None and model.has_limits
        self.effort = model.effort_limit if has else None
        self.velocity = model.velocity_limit if has and has_qd else None
        if effort is not self._MODEL:
            self.effort = effort
        if velocity is not self._MODEL:
            self.velocity = velocity if has_qd else None
        self.kinds = tuple(model.kinds) if kinds is None and model is not None else kinds
        self.runs = {}
        if self.effort is not None:
            self.runs["effort"] = _Runs(self.effort)
        if self.velocity is not None:
            self.runs["velocity"] = _Runs(self.velocity)

    def add(self, T, Qd, t):
        if not T.shape[0]:
            return
        self.rows += T.shape[0]
        # Non-finite values (let through by allow_nonfinite) are left out, joint by joint.
        ok = np.isfinite(T)
        self.count += ok.sum(axis=0)
        self.skipped += int(T.size - ok.sum())
        Tz = np.where(ok, T, 0.0)
        A = np.abs(Tz)
        Am = np.where(ok, A, -np.inf)
        k = np.argmax(Am, axis=0)
        top = Am[k, np.arange(self.n)]
        better = top > self.peak  # strictly: the first occurrence keeps the time
        self.peak = np.where(better, top, self.peak)
        self.t_peak = np.where(better, t[k], self.t_peak)
        self.sum_sq += np.einsum("ij,ij->j", Tz, Tz)
        self.sum_abs += A.sum(axis=0)
        if "effort" in self.runs:
            self.runs["effort"].add(Am, t)
        if Qd is not None:
            okv = np.isfinite(Qd)
            self.skipped += int(Qd.size - okv.sum())
            P = T * Qd
            okp = np.isfinite(P)
            self.count_power += okp.sum(axis=0)
            Pz = np.where(okp, P, 0.0)
            self.peak_power = np.maximum(
                self.peak_power, np.where(okp, np.abs(Pz), -np.inf).max(axis=0)
            )
            self.sum_sq_power += np.einsum("ij,ij->j", Pz, Pz)
            V = np.where(okv, np.abs(Qd), -np.inf)
            self.peak_qd = np.maximum(self.peak_qd, V.max(axis=0))
            if "velocity" in self.runs:
                self.runs["velocity"].add(V, t)

    def result(self, joints, time: bool) -> Stats:
        if not self.rows:
            raise TrajectoryError("the table has no data rows: nothing to take figures of")

        def mean(total, count):
            with np.errstate(invalid="ignore", divide="ignore"):
                return np.where(count > 0, total / np.maximum(count, 1), np.nan)

        def peak(x):
            return np.where(np.isfinite(x), x, np.nan)

        cols = {
            "joint": list(joints),
            "peak_abs": peak(self.peak).tolist(),
            "t_peak": self.t_peak.tolist(),
            "rms": np.sqrt(mean(self.sum_sq, self.count)).tolist(),
            "mean_abs": mean(self.sum_abs, self.count).tolist(),
        }
        if self.has_qd:
            cols["peak_power"] = peak(self.peak_power).tolist()
            cols["rms_power"] = np.sqrt(mean(self.sum_sq_power, self.count_power)).tolist()
        if self.effort is not None:
            cols["effort_limit"] = self.effort.tolist()
            cols["effort_margin"] = (self.effort - peak(self.peak)).tolist()
        if self.velocity is not None:
            cols["velocity_limit"] = self.velocity.tolist()
            cols["velocity_margin"] = (self.velocity - peak(self.peak_qd)).tolist()
        intervals = []
        for kind, runs in self.runs.items():
            limits = runs.limits
            for j, a, b, rows, peak, tp in runs.finish():
                intervals.append(
                    Interval(
                        joints[j],
                        kind,
                        float(limits[j]),
                        float(a),
                        float(b),
                        int(rows),
                        float(peak),
                        float(tp),
                    )
                )
        order = {name: i for i, name in enumerate(joints)}
        intervals.sort(key=lambda iv: (order[iv.joint], iv.kind, iv.start))
        units = (
            tuple(("N" if k == "prismatic" else "N m") for k in self.kinds)
            if self.kinds is not None
            else ("N m",) * self.n
        )
        return Stats(cols, intervals, self.rows, time, units, self.skipped)


def interval_line(iv: Interval, time: bool, unit: str) -> str:
    """One interval as a line for stderr."""
    what = "|tau|" if iv.kind == "effort" else "|qd|"
    unit = unit if iv.kind == "effort" else ("m/s" if unit == "N" else "rad/s")
    at = "t" if time else "row"
    span = (
        f"{at}={iv.start:.6g}"
        if iv.rows == 1
        else f"{at}={iv.start:.6g} to {iv.end:.6g} ({iv.rows} rows)"
    )
    return (
        f"joint {iv.joint}: {what} over its {iv.kind} limit {iv.limit:.6g} {unit} at "
        f"{span}, peak {iv.peak:.6g} at {at}={iv.t_peak:.6g}"
    )


def write_tables(tables):
    """Each (path, columns) of ``tables`` (columns: name -> values, strings or floats) to
    its path, CSV (floats in their shortest round-trip form) or Parquet by the extension;
    all put in place together, after every one is written (none if one fails)."""
    import contextlib

    from ..io.outputs import atomic_path

    with contextlib.ExitStack() as stack:
        for path, columns in tables:
            _write(stack.enter_context(atomic_path(path)), path, columns)


def _write(tmp: str, path: str, columns: dict):
    from ..io.reader import is_parquet

    names = list(columns)
    rows = len(columns[names[0]]) if names else 0
    if is_parquet(path):
        import pyarrow as pa
        import pyarrow.parquet as pq

        types = {
            c: pa.string()
            if c in ("joint", "kind", "contact")
            else pa.int64()
            if c == "rows"
            else pa.float64()
            for c in names
        }
        pq.write_table(pa.table({c: pa.array(columns[c], types[c]) for c in names}), tmp)
        return
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for r in range(rows):
            w.writerow(
                [
                    v if isinstance(v, (str, int)) else repr(float(v))
                    for v in (columns[c][r] for c in names)
                ]
            )


def intervals_columns(intervals) -> dict:
    return {c: [getattr(iv, c) for iv in intervals] for c in INTERVAL_COLUMNS}
