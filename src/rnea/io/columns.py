"""Which table columns hold which joint quantities.

The standard names are q1..qn, qd1..qdn, qdd1..qddn, tau1..taun (1-based), the tip wrench
ftip_mx, ftip_my, ftip_mz, ftip_fx, ftip_fy, ftip_fz, and a time column ``t`` or ``time``.
Real logs name their columns otherwise; a :class:`ColumnMap` maps without editing the file:

* a template per group, with ``{i}`` (1-based index), ``{i0}`` (0-based), ``{joint}`` (joint
  name from the robot) or ``{link}``: ``q={joint}_pos`` or ``qd=vel_{i0}``;
  for ``ftip`` the placeholder is ``{c}`` (mx, my, mz, fx, fy, fz): ``ftip=wrench_{c}``;
* a single column: ``q3=elbow_angle``; the time column: ``t=stamp``.

A robot with mimic or ball joints (non-trivial ``Model.coordinates``) has columns for its
independent joints only: joint i (1-based) counts those (a mimic joint has no column, a
ball joint is one joint), ``{joint}`` and ``{link}`` name them, and a ball joint NAME has
fixed names instead (:data:`BALL_COMPONENTS`: NAME_qw..NAME_qz, NAME_wx..NAME_wz,
NAME_dwx..NAME_dwz, torques NAME_mx..NAME_mz), as a floating base's columns are fixed
(:func:`joint_columns`, :func:`output_columns`).
"""

from __future__ import annotations

import re
import string
from dataclasses import dataclass, field

from ..errors import RneaError

JOINT_GROUPS = ("q", "qd", "qdd", "tau")
FTIP_COMPONENTS = ("mx", "my", "mz", "fx", "fy", "fz")
FTIP_COLUMNS = tuple(f"ftip_{c}" for c in FTIP_COMPONENTS)
TIME_COLUMNS = ("t", "time")
#: A floating base's columns, fixed names (no templates): the pose T_sb (position, m, and
#: unit quaternion), the body twist (w_b, v_b) in {b} and its derivative, component by
#: component. Their residual wrench on {b} goes out as BASE_OUTPUT.
BASE_GROUPS = {
    "base_pose": tuple(f"base_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")),
    "base_twist": tuple(f"base_{c}" for c in ("wx", "wy", "wz", "vx", "vy", "vz")),
    "base_dtwist": tuple(f"base_d{c}" for c in ("wx", "wy", "wz", "vx", "vy", "vz")),
}
BASE_OUTPUT = tuple(f"base_{c}" for c in FTIP_COMPONENTS)
#: The wrench (m, f) on {b} in {b} as an input (rnea forward): the group base_wrench.
BASE_WRENCH = "base_wrench"
#: A ball joint's columns per group, after its name (NAME_qw): its unit quaternion (MuJoCo's
#: qpos order), the child's angular velocity relative to its parent in the child frame
#: (MuJoCo's qvel) and its derivative, and the moment about the joint's centre.
BALL_COMPONENTS = {
    "q": ("qw", "qx", "qy", "qz"),
    "qd": ("wx", "wy", "wz"),
    "qdd": ("dwx", "dwy", "dwz"),
    "tau": ("mx", "my", "mz"),
}
_SINGLE = re.compile(r"^(q|qd|qdd|tau)([1-9][0-9]*)$|^(ftip_(?:mx|my|mz|fx|fy|fz))$")


# A format spec a template may give an index: a zero-padded width of at most 9 (q{i:02}).
_INDEX_SPEC = re.compile(r"^0?[1-9]?d?$")


def _template(key: str, value: str) -> str:
    """``value`` checked as a template for group ``key``: only the group's placeholders,
    plain or (indices) with a small width; anything else a one-line error."""
    allowed = {"c"} if key == "ftip" else {"i", "i0", "joint", "link"}
    expected = ", ".join("{" + a + "}" for a in sorted(allowed))

    def bad(why):
        return RneaError(
            f"`columns`: bad template for {key}, '{value}': {why} (use "
            f"{expected}; {{{{ and }}}} for literal braces)",
            params=("columns",),
        )

    try:
        parts = list(string.Formatter().parse(value))
    except ValueError as exc:  # an unclosed or a lone brace
        raise bad(str(exc)) from None
    fields = set()
    for _, name, spec, conversion in parts:
        if name is None:
            continue
        if name not in allowed:
            raise bad(f"unknown placeholder {{{name}}}" if name else "empty placeholder {}")
        if conversion is not None:
            raise bad(f"conversion !{conversion} is not allowed")
        if spec and not (name in ("i", "i0") and _INDEX_SPEC.match(spec)):
            raise bad(f"format '{spec}' is not allowed (only a width for {{i}}, {{i0}}: {{i:02}})")
        fields.add(name)
    if not fields:
        raise bad("no placeholder")
    return value


@dataclass(frozen=True)
class ColumnMap:
    """Templates per group, renames of single columns, and the time column's name."""

    templates: dict = field(default_factory=dict)
    renames: dict = field(default_factory=dict)
    time: str | None = None

    @classmethod
    def parse(cls, specs) -> ColumnMap:
        """From ``KEY=VALUE`` strings (each may hold several, comma-separated)."""
        templates, renames, time = {}, {}, None
        for spec in specs or ():
            for item in filter(None, (s.strip() for s in spec.split(","))):
                key, sep, value = (x.strip() for x in item.partition("="))
                if not sep or not value:
                    raise RneaError(
                        f"`columns`: expected KEY=NAME, got '{item}'", params=("columns",)
                    )
                if key in ("t", "time"):
                    time = value
                elif key in JOINT_GROUPS or key == "ftip":
                    templates[key] = _template(key, value)
                elif _SINGLE.match(key):
                    renames[key] = value
                else:
                    raise RneaError(
                        f"`columns`: unknown key '{key}' (expected t, q, qd, qdd, "
                        "tau, ftip, or one column such as q3 or ftip_fz)",
                        params=("columns",),
                    )
        return cls(templates, renames, time)

    def group(self, name: str, joint_names=(), link_names=()) -> list[str]:
        """The file's column names for group ``name`` (q, qd, qdd, tau, ftip or one of
        :data:`BASE_GROUPS`)."""
        if name in BASE_GROUPS:
            return list(BASE_GROUPS[name])
        if name == BASE_WRENCH:
            return list(BASE_OUTPUT)
        if name == "ftip":
            tpl = self.templates.get("ftip")
            std = list(FTIP_COLUMNS)
            names = [tpl.format(c=c) for c in FTIP_COMPONENTS] if tpl else std
        else:
            tpl = self.templates.get(name)
            std = [f"{name}{i + 1}" for i in range(len(joint_names))]
            names = (
                [
                    tpl.format(i=i + 1, i0=i, joint=j, link=l)
                    for i, (j, l) in enumerate(zip(joint_names, link_names))
                ]
                if tpl
                else std
            )
        return [self.renames.get(s, c) for s, c in zip(std, names)]

    def extra(self, header, n: int, used=()) -> list[str]:
        """Columns of ``header`` named as a joint quantity (q, qd, qdd, tau) of a joint past
        the ``n`` of the robot (q7 for 6 joints), other than those in ``used``: a table
        written for another robot, whose extra columns would otherwise be ignored."""
        patterns = []
        for g in JOINT_GROUPS:
            tpl = self.templates.get(g, g + "{i}")
            pieces, index = [], None
            for literal, name, _, _ in string.Formatter().parse(tpl):
                pieces.append(re.escape(literal))
                if name in ("i", "i0") and index is None:
                    pieces.append(r"(\d+)")
                    index = 1 if name == "i" else 0
                elif name is not None:
                    pieces.append(".*")  # {joint}, {link}: any name
            if index is not None:
                patterns.append((re.compile("".join(pieces)), index))
        used = set(used)
        out = []
        for col in header:
            if col in used:
                continue
            for pattern, first in patterns:
                m = pattern.fullmatch(col)
                # Digits only up to 6 long: "q0001234567" is no joint of any robot here.
                if m and len(m.group(1)) <= 6 and int(m.group(1)) - first >= n:
                    out.append(col)
                    break
        return out

    def time_column(self, header) -> str | None:
        """The time column's name in ``header``, if any."""
        if self.time is not None:
            return self.time if self.time in header else None
        return next((c for c in TIME_COLUMNS if c in header), None)


def _coordinates(model):
    """``model``'s coordinates when they are not trivial (mimic or ball joints), else None."""
    coords = getattr(model, "coordinates", None)
    return None if coords is None or coords.trivial else coords


def user_joints(model) -> tuple:
    """(name, link name, kind "scalar" or "ball", kernel joint) of each joint a table row
    holds: the model's joints for trivial coordinates, else the independent ones (a ball's
    kernel joint and link: its last, the child's)."""
    coords = _coordinates(model)
    if coords is None:
        return tuple(
            zip(model.joint_names, model.link_names, ("scalar",) * model.n, range(model.n))
        )
    return tuple(
        (j.name, model.link_names[j.kernel[-1]], j.kind, j.kernel[-1]) for j in coords.joints
    )


def joint_columns(columns: ColumnMap, group: str, model) -> list[str]:
    """The file's column names of ``group`` for ``model``: :meth:`ColumnMap.group` with the
    model's joints for trivial coordinates (and for the groups that are not joint
    quantities), else one per independent scalar joint (its index i counting the
    independent joints, a ball one of them) and a ball's :data:`BALL_COMPONENTS`. A group
    that is a measured-torque prefix (``tau_meas``) is read as :func:`output_columns` writes
    it: PREFIX{i}, a ball's PREFIX_NAME_mx .. PREFIX_NAME_mz."""
    prefix = group not in JOINT_GROUPS and group not in ("ftip", BASE_WRENCH, *BASE_GROUPS)
    coords = _coordinates(model) if group in JOINT_GROUPS or prefix else None
    if coords is None:
        return columns.group(group, model.joint_names, model.link_names)
    joints = user_joints(model)
    names = columns.group(group, [j[0] for j in joints], [j[1] for j in joints])
    out = []
    for (name, _, kind, _), c in zip(joints, names):
        if kind != "ball":
            out.append(c)
        elif prefix:
            out += [f"{group}_{name}_{x}" for x in BALL_COMPONENTS["tau"]]
        else:
            out += [f"{name}_{x}" for x in BALL_COMPONENTS[group]]
    return out


def output_columns(model, prefix: str, group: str = "tau") -> list[str]:
    """A command's per-joint output columns, ``prefix``1..``prefix``n (tau1, g1, qdd1): for
    non-trivial coordinates ``prefix``{i} per independent scalar joint and, for a ball NAME,
    NAME_{c} (``prefix`` == ``group``: NAME_mx, NAME_dwx) or ``prefix``_NAME_{c} (g_NAME_mx)
    with the components c of ``group`` (:data:`BALL_COMPONENTS`)."""
    if _coordinates(model) is None:
        return [f"{prefix}{i}" for i in range(1, model.n + 1)]
    out = []
    for i, (name, _, kind, _) in enumerate(user_joints(model), 1):
        if kind != "ball":
            out.append(f"{prefix}{i}")
        else:
            head = f"{name}_" if prefix == group else f"{prefix}_{name}_"
            out += [head + c for c in BALL_COMPONENTS[group]]
    return out
