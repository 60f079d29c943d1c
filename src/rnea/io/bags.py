"""ROS bags of ``sensor_msgs/JointState`` as trajectory tables (``rnea import-bag``; a bag
given to ``rnea torques``). Needs the pure-Python ``rosbags`` library (``rnea[ros]``).

ROS 1 ``.bag``, ROS 2 sqlite3 (a directory with ``metadata.yaml`` and ``.db3``, or the
``.db3`` in it) and MCAP (``.mcap``, or its directory) are read by ``rosbags``'
``AnyReader``. From the messages on one topic:

* joints are mapped **by name** onto the robot's joint names, in any order; names of the
  bag that the robot has not are left out (said so on stderr); a robot joint the bag never
  names is an error naming it;
* ``t`` is the header stamp (s; since the first row's, or absolute with ``absolute``);
  a message whose stamp is zero takes the bag's receive time instead (said so);
* messages are sorted by that time (out-of-order ones counted); a message with the same
  time as one already taken, for a joint already filled, is a duplicate and dropped
  (counted); messages that carry subsets of the joints are merged into one row when they
  lie within ``merge_tolerance`` seconds of the row's first message (whose time the row
  takes); a row still missing a joint is dropped (counted);
* gaps (a step over :data:`GAP_FACTOR` times the median step) are counted;
* ``position`` -> q1..qn; ``velocity`` -> qd1..qdn and ``effort`` -> tau_meas1..n (N m or
  N, as measured) when every row has them (else the group is left out, said so);
* NaN or infinite values are refused (one line naming the message and joint) unless
  ``allow_nonfinite``, as in tables.

Every report is one line in :attr:`BagTable.notes`, each kind once with its count and the
first place.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import TrajectoryError, Worded, warn
from .reader import is_bag  # noqa: F401 - where the bag commands look for it

#: The message type read.
JOINT_STATE = "sensor_msgs/msg/JointState"
#: Default topic.
DEFAULT_TOPIC = "/joint_states"
#: Default merge tolerance, s: messages of one cycle of a 1 kHz controller, not of two.
DEFAULT_MERGE_TOLERANCE = 5e-4
#: A step longer than this many median steps is reported as a gap.
GAP_FACTOR = 5.0
#: Most messages read from one topic (bounded memory: some 25 bytes per joint each; an hour
#: at 1 kHz is 3.6 million).
MAX_MESSAGES = 20_000_000


@dataclass
class BagTable:
    """A bag's joint states as table columns: ``columns`` (name -> (rows,) float64, in
    output order: t, q1..qn, then qd1..qdn and tau_meas1..n when present) and ``notes``
    (the report lines, without the ``rnea: warning:`` prefix)."""

    columns: dict
    notes: list = field(default_factory=list)

    @property
    def rows(self) -> int:
        return len(self.columns["t"])


def _reader_path(path: str):
    from pathlib import Path

    p = Path(path)
    # A .db3 inside its bag directory: rosbags opens the directory.
    if p.suffix.lower() == ".db3" and (p.parent / "metadata.yaml").is_file():
        return p.parent
    return p


#: Seconds of reading before the progress bar shows (on a terminal).
PROGRESS_DELAY = 1.0


def read_bag(
    path,
    joint_names,
    *,
    topic: str = DEFAULT_TOPIC,
    merge_tolerance: float = DEFAULT_MERGE_TOLERANCE,
    allow_nonfinite: bool = False,
    absolute: bool = False,
    progress: bool | None = None,
    followers=(),
) -> BagTable:
    """The joint states on ``topic`` of the bag at ``path`` as a :class:`BagTable` for a
    robot with joints ``joint_names`` (see the module's docstring). ``merge_tolerance``
    (s, >= 0; inf merges every message until a joint repeats). ``progress``: a bar of
    the messages read on stderr once reading lasts :data:`PROGRESS_DELAY` s (None: when
    stderr is a terminal). ``followers``: the robot's mimic joints (their motion follows
    their masters', so they have no columns), left out of the table as such when the bag
    names them rather than as joints the robot has not."""
    source = str(path)
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise TrajectoryError(
            "reading ROS bags needs the rosbags library: pip install 'rnea[ros]'", source
        ) from None
    if not os.path.exists(source):
        raise TrajectoryError("cannot read: No such file or directory", source)
    try:
        merge_tolerance = float(merge_tolerance)
    except (TypeError, ValueError):
        merge_tolerance = float("nan")  # refused just below, by the same message
    if not merge_tolerance >= 0:
        raise TrajectoryError(
            f"`merge_tolerance` must be >= 0 s, got {merge_tolerance}",
            params=("merge_tolerance",),
        )
    joints = list(joint_names)
    index = {name: i for i, name in enumerate(joints)}
    try:
        reader = AnyReader(
            [_reader_path(source)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)
        )
        reader.open()
    except Exception as exc:  # rosbags' errors have no common base; all are "cannot read"
        raise TrajectoryError(
            f"not a readable ROS bag ({' '.join(str(exc).split())})", source
        ) from None
    try:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            states = sorted({c.topic for c in reader.connections if c.msgtype == JOINT_STATE})
            others = sorted({c.topic for c in reader.connections})
            hint = (
                f"JointState topics: {', '.join(states)}"
                if states
                else f"topics: {', '.join(others[:10]) or 'none'}"
            )
            raise TrajectoryError(
                f"no topic {topic} in the bag ({hint}); choose one with `topic`",
                source,
                params=("topic",),
            )
        bad = [c.msgtype for c in conns if c.msgtype != JOINT_STATE]
        if bad:
            raise TrajectoryError(f"topic {topic} carries {bad[0]}, not {JOINT_STATE}", source)
        try:
            msgs = _messages(reader, conns, index, source, topic, allow_nonfinite, progress)
        except (TrajectoryError, MemoryError):
            raise
        except Exception as exc:  # a damaged bag: rosbags' errors have no common base
            raise TrajectoryError(
                f"cannot read the bag's messages ({' '.join(str(exc).split())[:200]})", source
            ) from None
    finally:
        with contextlib.suppress(Exception):
            reader.close()
    return _table(msgs, joints, source, topic, merge_tolerance, absolute, tuple(followers))


@dataclass
class _Messages:
    """The messages on the topic, one row each, dense: (m,) and (m, n) arrays."""

    stamp: np.ndarray  # (m,) int64 ns, header stamps (0 where none)
    received: np.ndarray  # (m,) int64 ns, bag receive times
    mask: np.ndarray  # (m, n) bool: the message names robot joint i
    pos: np.ndarray  # (m, n) float64 (where mask)
    vel: np.ndarray
    eff: np.ndarray
    has_vel: np.ndarray  # (m,) bool: the velocity field is not empty
    has_eff: np.ndarray
    unknown: dict  # name of a joint the robot has not -> first message


#: Messages per block of the dense arrays (grown a block at a time).
_BLOCK = 8192


def _messages(
    reader, conns, index, source, topic, allow_nonfinite, progress: bool | None = None
) -> _Messages:
    from .progress import Progress

    with Progress("rnea import-bag", progress, delay=PROGRESS_DELAY) as bar:
        total = sum(int(getattr(c, "msgcount", 0) or 0) for c in conns)
        return _read_messages(
            reader,
            conns,
            index,
            source,
            topic,
            allow_nonfinite,
            lambda k: bar.update(k, total) if k % 1024 == 0 else None,
        )


def _read_messages(reader, conns, index, source, topic, allow_nonfinite, tick) -> _Messages:
    n = len(index)
    done = []  # finished blocks: tuples of arrays
    block = None
    r = _BLOCK
    unknown: dict[str, int] = {}

    def new_block():
        return (
            np.zeros(_BLOCK, np.int64),
            np.zeros(_BLOCK, np.int64),
            np.zeros((_BLOCK, n), bool),
            np.zeros((_BLOCK, n)),
            np.zeros((_BLOCK, n)),
            np.zeros((_BLOCK, n)),
            np.zeros(_BLOCK, bool),
            np.zeros(_BLOCK, bool),
        )

    for k, (conn, t_ns, raw) in enumerate(reader.messages(connections=conns)):
        if k >= MAX_MESSAGES:
            raise TrajectoryError(f"more than {MAX_MESSAGES} messages on {topic}", source)
        where = f"{topic} message {k + 1}"
        tick(k)
        try:
            m = reader.deserialize(raw, conn.msgtype)
        except Exception as exc:
            raise TrajectoryError(f"cannot decode the message ({exc})", source, where) from None
        names = list(m.name)
        fields: dict[str, Any] = {}  # (k,) arrays, None where the message's field is empty
        for fname in ("position", "velocity", "effort"):
            a = np.asarray(getattr(m, fname), dtype=np.float64)
            if a.size and a.size != len(names):
                raise TrajectoryError(
                    f"{a.size} {fname} values for {len(names)} names", source, where
                )
            fields[fname] = a if a.size else None
        if fields["position"] is None and names:
            raise TrajectoryError("no position values for the names it lists", source, where)
        if len(set(names)) != len(names):
            dup = next(x for x in names if names.count(x) > 1)
            raise TrajectoryError(f"joint '{dup}' is named twice", source, where)
        take = [j for j, name in enumerate(names) if name in index]
        for name in names:
            if name not in index:
                unknown.setdefault(name, k + 1)
        sel = np.array(take, dtype=np.int64)
        if not allow_nonfinite:
            for fname, a in fields.items():
                if a is None or np.isfinite(a[sel]).all():
                    continue
                j = int(sel[np.flatnonzero(~np.isfinite(a[sel]))[0]])
                raise TrajectoryError(
                    f"{fname} {float(a[j])!r} of joint '{names[j]}' is not finite (use "
                    "`allow_nonfinite` to let NaN and infinity through)",
                    source,
                    where,
                    params=("allow_nonfinite",),
                )
        if r == _BLOCK:
            if block is not None:
                done.append(block)
            block, r = new_block(), 0
        assert block is not None  # made when r reached _BLOCK, as it starts
        stamp, recv, mask, P, V, E, hv, he = block
        stamp[r] = int(m.header.stamp.sec) * 1_000_000_000 + int(m.header.stamp.nanosec)
        recv[r] = int(t_ns)
        if take:
            cols = np.array([index[names[j]] for j in take], dtype=np.int64)
            mask[r, cols] = True
            P[r, cols] = fields["position"][sel]
            if fields["velocity"] is not None:
                V[r, cols] = fields["velocity"][sel]
                hv[r] = True
            if fields["effort"] is not None:
                E[r, cols] = fields["effort"][sel]
                he[r] = True
        r += 1
    if block is not None:
        done.append(tuple(x[:r] for x in block))
    if not done:
        done = [tuple(x[:0] for x in new_block())]
    parts = [np.concatenate([b[i] for b in done]) for i in range(8)]
    stamp, received, mask, pos, vel, eff, has_vel, has_eff = parts
    return _Messages(stamp, received, mask, pos, vel, eff, has_vel, has_eff, unknown)


def _at(t_ns: int, t0: int, absolute: bool) -> str:
    return f"t={(t_ns if absolute else t_ns - t0) * 1e-9:.9g} s"


def _table(msgs: _Messages, joints, source, topic, tol_s, absolute, followers=()) -> BagTable:
    notes = []
    mimics = [name for name in msgs.unknown if name in followers]
    if mimics:
        notes.append(
            f"{topic}: {len(mimics)} mimic joint(s) left out (they follow their masters): "
            f"{', '.join(mimics[:8])}{', ...' if len(mimics) > 8 else ''}"
        )
        msgs.unknown = {k: v for k, v in msgs.unknown.items() if k not in followers}
    n = len(joints)
    m = len(msgs.stamp)
    if m == 0:
        raise TrajectoryError(f"no messages on {topic}", source)
    seen = msgs.mask.any(axis=0)
    if not seen.all():
        missing = [joints[i] for i in np.flatnonzero(~seen)]
        raise TrajectoryError(
            f"robot joint{'s' if len(missing) > 1 else ''} "
            f"{', '.join(missing)} not in any message on {topic} (the bag "
            f"names {len(msgs.unknown)} other joints"
            + (f": {', '.join(list(msgs.unknown)[:8])}" if msgs.unknown else "")
            + ")",
            source,
        )
    if msgs.unknown:
        names = list(msgs.unknown)
        notes.append(
            f"{topic}: {len(names)} joint(s) the robot has not, left out: "
            f"{', '.join(names[:8])}{', ...' if len(names) > 8 else ''}"
        )
    t = msgs.stamp.copy()
    zero = t == 0
    if zero.any():
        t[zero] = msgs.received[zero]
        first = int(np.flatnonzero(zero)[0]) + 1
        notes.append(
            f"{topic}: {int(zero.sum())} of {m} messages have no header stamp "
            f"(zero): the bag's receive time is used for them (first: message "
            f"{first})"
        )
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        k = int(back[0]) + 1
        notes.append(
            f"{topic}: {back.size} message(s) out of order by stamp, sorted (first: "
            f"message {k + 1}, {_at(int(t[k]), int(t.min()), absolute)}, after "
            f"{_at(int(t[k - 1]), int(t.min()), absolute)})"
        )
    order = np.argsort(t, kind="stable")
    t0 = int(t[order[0]])
    # ns; a tolerance past int64's (inf, 1e300 s) merges every message, as the largest.
    tol = round(min(tol_s * 1e9, float(2**62)))
    # Merge into rows: one pass in time order.
    row_t: list[int] = []
    Q: list[np.ndarray] = []
    V: list[np.ndarray] = []
    E: list[np.ndarray] = []
    filled = np.zeros(n, dtype=bool)
    q = np.full(n, np.nan)
    v = np.full(n, np.nan)
    e = np.full(n, np.nan)
    hv = np.zeros(n, dtype=bool)
    he = np.zeros(n, dtype=bool)
    rows_first: list[int] = []  # each row's first message (0-based, in the bag)
    incomplete, first_incomplete = 0, None
    dup = 0
    first_dup: tuple[int, int] | None = None
    cur_t = None
    cur_stamps: dict[int, int] = {}  # joint -> stamp that filled it in the current row

    def close_row():
        nonlocal incomplete, first_incomplete
        if cur_t is None:
            return
        if filled.all():
            row_t.append(cur_t)
            Q.append(q.copy())
            V.append(v.copy() if hv.all() else None)
            E.append(e.copy() if he.all() else None)
            rows_first.append(cur_first)
        else:
            incomplete += 1
            if first_incomplete is None:
                first_incomplete = (cur_t, [joints[i] for i in np.flatnonzero(~filled)])

    cur_first = None
    for k in order:
        tk = int(t[k])
        c = np.flatnonzero(msgs.mask[k])
        if not c.size:
            continue
        if cur_t is not None and tk - cur_t <= tol and not filled[c].any():
            pass  # a subset of the same instant: merged into the current row
        elif cur_t is not None and filled[c].all() and all(cur_stamps.get(int(i)) == tk for i in c):
            dup += 1  # the same stamp for joints already filled: a duplicate
            if first_dup is None:
                first_dup = (int(k) + 1, tk)
            continue
        else:
            close_row()
            cur_t, cur_first = tk, int(k)
            filled[:] = False
            hv[:] = False
            he[:] = False
            cur_stamps = {}
        filled[c] = True
        q[c] = msgs.pos[k, c]
        if msgs.has_vel[k]:
            v[c] = msgs.vel[k, c]
            hv[c] = True
        if msgs.has_eff[k]:
            e[c] = msgs.eff[k, c]
            he[c] = True
        cur_stamps.update({int(i): tk for i in c})
    close_row()
    if dup:
        assert first_dup is not None  # set with the first duplicate
        notes.append(
            f"{topic}: {dup} duplicate message(s) dropped (the same stamp for the "
            f"same joints; first: message {first_dup[0]}, "
            f"{_at(first_dup[1], t0, absolute)})"
        )
    if incomplete:
        assert first_incomplete is not None  # set with the first incomplete row
        ft, names = first_incomplete
        notes.append(
            Worded(
                f"{topic}: {incomplete} row(s) dropped that lack some joints after "
                f"merging within {tol_s:g} s (first at {_at(ft, t0, absolute)}, missing "
                f"{', '.join(names[:4])}{', ...' if len(names) > 4 else ''}; see "
                "`merge_tolerance`)",
                ("merge_tolerance",),
            )
        )
    if not row_t:
        raise TrajectoryError(
            f"no row of {topic} has every robot joint (merging messages "
            f"within {tol_s:g} s; see `merge_tolerance`)",
            source,
            params=("merge_tolerance",),
        )
    T = np.array(row_t, dtype=np.int64)
    steps = np.diff(T)
    if steps.size >= 2:
        med = float(np.median(steps))
        gaps = np.flatnonzero(steps > GAP_FACTOR * med) if med > 0 else np.empty(0, int)
        if gaps.size:
            g = int(gaps[0])
            big = int(np.argmax(steps))
            notes.append(
                f"{topic}: {gaps.size} gap(s) longer than {GAP_FACTOR:g} times the "
                f"median step {med * 1e-9:.3g} s (first at "
                f"{_at(int(T[g]), t0, absolute)}, {steps[g] * 1e-9:.3g} s long; "
                f"longest {steps[big] * 1e-9:.3g} s at "
                f"{_at(int(T[big]), t0, absolute)})"
            )
    rel = (T if absolute else T - t0).astype(np.float64) * 1e-9
    columns = {"t": rel}
    Qa = np.array(Q)
    for i in range(n):
        columns[f"q{i + 1}"] = np.ascontiguousarray(Qa[:, i])
    for group, rows, what, carried in (
        ("qd", V, "velocity", msgs.has_vel),
        ("tau_meas", E, "effort", msgs.has_eff),
    ):
        have = [r is not None for r in rows]
        if all(have):
            A = np.array(rows)
            for i in range(n):
                columns[f"{group}{i + 1}"] = np.ascontiguousarray(A[:, i])
        elif any(have):
            k = have.index(False)
            notes.append(
                f"{topic}: {what} missing in {have.count(False)} of {len(have)} "
                f"rows (first at {_at(int(T[k]), t0, absolute)}): the "
                f"{group} columns are left out"
            )
        elif carried.any():
            # Some messages carry the field, but no merged row has it for every joint.
            named = msgs.mask[carried].any(axis=0)
            never = [joints[i] for i in np.flatnonzero(~named)]
            which = (
                f"never for {', '.join(never[:4])}{', ...' if len(never) > 4 else ''}"
                if never
                else "never for every joint of one row"
            )
            notes.append(
                f"{topic}: {what} in {int(carried.sum())} of {m} messages only "
                f"({which}): no row has it for every joint, the {group} columns "
                "are left out"
            )
    return BagTable(columns, notes)


def write_table(table: BagTable, dest: str, precision: int | None = None):
    """The table to ``dest`` (CSV, CSV.gz or Parquet by the name; ``-`` stdout),
    atomically (rnea's table writer)."""
    from .outputs import OutputSet
    from .writer import TableWriter

    names = list(table.columns)
    with OutputSet() as out:
        w = out.add(TableWriter(dest, names, precision))
        w.write([table.columns[c] for c in names])


class BagInput(str):
    """A bag's path (a ``str``: checks of paths treat it as the file) that a
    :class:`rnea.io.reader.TableReader` reads as the table :func:`read_bag` makes of it,
    in memory, for the robot's ``joint_names``; the notes go to stderr as
    ``rnea: warning:`` lines."""

    def __new__(
        cls,
        path,
        joint_names,
        topic=DEFAULT_TOPIC,
        merge_tolerance=DEFAULT_MERGE_TOLERANCE,
        allow_nonfinite=False,
    ):
        self = super().__new__(cls, str(path))
        self.joint_names = tuple(joint_names)
        self.topic = topic
        self.merge_tolerance = merge_tolerance
        self.allow_nonfinite = allow_nonfinite
        return self

    def arrow_source(self):
        """The bag as an in-memory table (:class:`rnea.io.reader.ArrowSource`); its notes
        issued as :class:`rnea.errors.RneaWarning` (the CLI prints them on stderr)."""
        import pyarrow as pa

        from .reader import ArrowSource

        table = read_bag(
            str(self),
            self.joint_names,
            topic=self.topic,
            merge_tolerance=self.merge_tolerance,
            allow_nonfinite=self.allow_nonfinite,
        )
        for line in table.notes:
            warn(f"{self}: {line}", getattr(line, "params", ()))
        return ArrowSource(pa.table(table.columns), str(self))
