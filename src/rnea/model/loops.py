"""Closed kinematic loops of a :class:`rnea.Model` (``Model.loops``).

The kernel is a tree; a closed mechanism (a four-bar, a knee linkage, a gripper's coupled
fingers) is that tree plus loop constraints, each closing two frames ``a`` and ``b`` (a
link's name, a named frame, or ``base``):

* ``point``: the origins of a and b coincide (3 equations: a ball-and-socket);
* ``hinge``: they coincide and the unit ``axis`` (in a's frame) is b's ``axis_b`` (in b's
  frame, default the same components as ``axis``) (5 equations: a revolute pin);
* ``weld``: a and b coincide as frames (6 equations).

The joints whose motion a trajectory row gives are ``independent`` (their names); the others
are *dependent*, solved from the loop constraints (see :mod:`rnea.kernel.loops`). The joints
whose torques are written are ``actuated`` (default: the independent ones); the other joints
are passive (no torque). In the YAML description::

    loops:
      - {name: pin, type: point, a: rocker_tip, b: coupler_tip}
      - {name: knee, type: hinge, a: shin_top, b: thigh_end, axis: [0, 0, 1]}
    independent: [crank]        # default: the actuated joints
    actuated: [crank]           # default: the independent joints

Only a fixed base, and joints that are one coordinate each (no mimic or ball joint), close
loops here.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

import numpy as np

from ..errors import RobotError

#: Keys of one entry of the top-level ``loops`` list.
LOOP_KEYS = ("name", "type", "a", "b", "axis", "axis_b")
#: The constraint types and their number of equations.
LOOP_TYPES = {"point": 3, "hinge": 5, "weld": 6}
#: Top-level keys of a robot description that belong to the loops.
LOOP_TOP_KEYS = ("loops", "independent", "actuated")


@dataclass(frozen=True, eq=False)
class Loop:
    """One loop constraint between frames ``a`` and ``b``.

    Attributes:
        name: Its name (the ``loop_{name}_...`` columns).
        type: "point", "hinge" or "weld".
        a: Frame a's name as given (a link, a named frame, or "base").
        b: Frame b's name, likewise.
        a_link: The 0-based index of the link frame a is fixed to (-1 the base).
        b_link: The same for b.
        a_M: (4, 4) frame a's pose in its link's frame {i} (constant).
        b_M: (4, 4) frame b's pose in its link's frame.
        axis: (3,) the unit hinge axis in a's frame (None for point and weld).
        axis_b: (3,) the unit hinge axis in b's frame (None for point and weld).
    """

    name: str
    type: str
    a: str
    b: str
    a_link: int
    b_link: int
    a_M: np.ndarray
    b_M: np.ndarray
    axis: np.ndarray | None = None
    axis_b: np.ndarray | None = None

    @property
    def rows(self) -> int:
        """Number of scalar constraint equations: 3, 5 or 6."""
        return LOOP_TYPES[self.type]

    @property
    def selection(self) -> np.ndarray:
        """(rows, 6) the constrained components of the relative twist (w, v) of b with
        respect to a, in a's axes: v for a point, v and w across the axis for a hinge,
        all of (w, v) for a weld."""
        S = np.zeros((self.rows, 6))
        if self.type == "weld":
            S[:] = np.eye(6)
        else:
            S[-3:, 3:] = np.eye(3)
            if self.type == "hinge":
                S[0, :3], S[1, :3] = perpendicular(self.axis)
        return S

    @property
    def components(self) -> tuple:
        """The components of its wrench columns (``loop_{name}_{c}``): fx, fy, fz for a
        point, mx, my, mz, fx, fy, fz for a hinge (the moment about the axis is 0) or a weld."""
        if self.type == "point":
            return ("fx", "fy", "fz")
        return ("mx", "my", "mz", "fx", "fy", "fz")


@dataclass(frozen=True, eq=False)
class ClosedLoops:
    """``Model.loops``: the loop constraints and which joints are independent and actuated.

    Attributes:
        loops: Tuple of :class:`Loop`.
        independent: (n_i,) int, the independent joints' 0-based indices, in the file's order.
        actuated: (n_a,) int, the actuated joints' indices, in the file's order.
        dependent: (n_d,) int, the other joints (solved from the constraints), increasing.
    """

    loops: tuple
    independent: np.ndarray
    actuated: np.ndarray
    dependent: np.ndarray

    @property
    def rows(self) -> int:
        """Total number of scalar constraint equations."""
        return sum(loop.rows for loop in self.loops)

    def column_names(self) -> list[str]:
        """The loop wrench columns, ``loop_{name}_{c}`` for each loop's components."""
        return [f"loop_{loop.name}_{c}" for loop in self.loops for c in loop.components]


def perpendicular(axis) -> tuple[np.ndarray, np.ndarray]:
    """(e1, e2): unit vectors with (e1, e2, axis) a right-handed orthonormal basis."""
    u = np.asarray(axis, dtype=np.float64)
    k = int(np.argmin(np.abs(u)))
    e1 = np.cross(u, np.eye(3)[k])
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def _unit(num, raw, where: str, source) -> np.ndarray:
    v = num.array(raw, (3,), where)
    norm = float(np.linalg.norm(v))
    if not norm > 0:
        raise RobotError("the axis is zero", source, where)
    return v / norm


def _joint_indices(raw, joints: list, key: str, source) -> list[int]:
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        raise RobotError("expected a non-empty list of joint names", source, key)
    out: list[int] = []
    for k, name in enumerate(raw):
        name = str(name)
        if name not in joints:
            close = difflib.get_close_matches(name, joints, n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise RobotError(f"unknown joint '{name}'{hint}", source, f"{key}[{k}]")
        i = joints.index(name)
        if i in out:
            raise RobotError(f"joint '{name}' is listed twice", source, f"{key}[{k}]")
        out.append(i)
    return out


def _path(i: int, parent) -> list[int]:
    """The joints from link i down to the base (i first)."""
    out = []
    while i >= 0:
        out.append(i)
        i = int(parent[i])
    return out


def parse_loops(d: dict, names, joints, parent, frames, num, source) -> ClosedLoops | None:
    """The ``loops``, ``independent`` and ``actuated`` keys of a description ``d``, checked
    against the links (``names``, ``parent``), joints and named ``frames`` ((name, link,
    M) triples); None when it has no ``loops``.

    Raises:
        RobotError: A bad entry, a name that is not a frame, link or joint, a constraint
            between two frames of one body, or too few equations for the dependent joints.
    """
    raw = d.get("loops")
    if raw is None:
        for key in LOOP_TOP_KEYS[1:]:
            if key in d:
                raise RobotError(f"'{key}' is for a robot with 'loops'", source, key)
        return None
    if not isinstance(raw, list) or not raw:
        raise RobotError("expected a non-empty list of {name, type, a, b}", source, "loops")
    names, joints = list(names), list(joints)
    places = {"base": (-1, np.eye(4))}
    places.update({name: (i, np.eye(4)) for i, name in enumerate(names)})
    places.update({f[0]: (int(f[1]), np.asarray(f[2], dtype=np.float64)) for f in frames})
    loops: list[Loop] = []
    for k, entry in enumerate(raw):
        where = f"loops[{k}]"
        if not isinstance(entry, dict) or not {"type", "a", "b"} <= set(entry):
            raise RobotError("expected a mapping with type, a and b", source, where)
        for key in entry:
            if key not in LOOP_KEYS:
                close = difflib.get_close_matches(str(key), LOOP_KEYS, n=1, cutoff=0.5)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise RobotError(
                    f"unknown key '{key}'{hint}; expected one of: {', '.join(LOOP_KEYS)}",
                    source,
                    where,
                )
        name = str(entry.get("name", f"loop{k + 1}"))
        if not name or any(c.isspace() or c == "," for c in name):
            raise RobotError(
                f"loop name {name!r} must be non-empty, without spaces or commas",
                source,
                f"{where}.name",
            )
        if name in {loop.name for loop in loops}:
            raise RobotError(f"duplicate loop name '{name}'", source, f"{where}.name")
        kind = str(entry["type"])
        if kind not in LOOP_TYPES:
            raise RobotError(
                f"unknown loop type '{kind}'; expected one of: {', '.join(LOOP_TYPES)}",
                source,
                f"{where}.type",
            )
        ends = []
        for side in ("a", "b"):
            frame = str(entry[side])
            if frame not in places:
                close = difflib.get_close_matches(frame, list(places), n=1, cutoff=0.5)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise RobotError(
                    f"unknown frame or link '{frame}'{hint}", source, f"{where}.{side}"
                )
            ends.append((frame, *places[frame]))
        if ends[0][1] == ends[1][1]:
            body = "the base" if ends[0][1] < 0 else f"link '{names[ends[0][1]]}'"
            raise RobotError(
                f"'{ends[0][0]}' and '{ends[1][0]}' are both fixed to {body}: "
                "a loop closes two different bodies",
                source,
                where,
            )
        axis = axis_b = None
        if kind == "hinge":
            if "axis" not in entry:
                raise RobotError("a hinge needs its axis (in a's frame)", source, where)
            axis = _unit(num, entry["axis"], f"{where}.axis", source)
            axis_b = (
                _unit(num, entry["axis_b"], f"{where}.axis_b", source)
                if "axis_b" in entry
                else axis
            )
        elif "axis" in entry or "axis_b" in entry:
            raise RobotError(f"a {kind} constraint takes no axis", source, where)
        for v in (axis, axis_b):
            if v is not None:
                v.setflags(write=False)
        (a, a_link, a_M), (b, b_link, b_M) = ends
        loops.append(Loop(name, kind, a, b, a_link, b_link, a_M, b_M, axis, axis_b))
    independent = actuated = None
    if "independent" in d:
        independent = _joint_indices(d["independent"], joints, "independent", source)
    if "actuated" in d:
        actuated = _joint_indices(d["actuated"], joints, "actuated", source)
    if independent is None:
        if actuated is None:
            raise RobotError(
                "a robot with loops needs 'independent' (the joints a trajectory row "
                "gives) or 'actuated'",
                source,
            )
        independent = actuated
    if actuated is None:
        actuated = independent
    n = len(joints)
    dependent = [i for i in range(n) if i not in set(independent)]
    rows = sum(loop.rows for loop in loops)
    in_loops: set[int] = set()
    for loop in loops:
        pa, pb = _path(loop.a_link, parent), _path(loop.b_link, parent)
        in_loops |= set(pa) ^ set(pb)  # the joints between a and b, not below both
    free = [i for i in dependent if i not in in_loops]
    if free:
        raise RobotError(
            f"joint '{joints[free[0]]}' is in no loop, so nothing fixes it: list it in "
            "'independent'",
            source,
            "independent",
        )
    if rows < len(dependent):
        raise RobotError(
            f"the loops give {rows} equations for {len(dependent)} dependent joints "
            f"({', '.join(joints[i] for i in dependent)}): list more joints in 'independent'",
            source,
            "independent",
        )

    def frozen(x):
        a = np.array(sorted(x) if x is dependent else x, dtype=np.intp)
        a.setflags(write=False)
        return a

    return ClosedLoops(tuple(loops), frozen(independent), frozen(actuated), frozen(dependent))


def loops_to_yaml(model) -> dict:
    """``model.loops`` as the description's ``loops``, ``independent`` and ``actuated``."""
    closed = model.loops
    out = []
    for loop in closed.loops:
        entry = {"name": loop.name, "type": loop.type, "a": loop.a, "b": loop.b}
        if loop.axis is not None:
            entry["axis"] = loop.axis.tolist()
            if not np.array_equal(loop.axis, loop.axis_b):
                entry["axis_b"] = loop.axis_b.tolist()
        out.append(entry)
    names = model.joint_names
    return {
        "loops": out,
        "independent": [names[i] for i in closed.independent],
        "actuated": [names[i] for i in closed.actuated],
    }


__all__ = [
    "LOOP_KEYS",
    "LOOP_TOP_KEYS",
    "LOOP_TYPES",
    "ClosedLoops",
    "Loop",
    "loops_to_yaml",
    "parse_loops",
    "perpendicular",
]
