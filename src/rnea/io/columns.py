"""Which table columns hold which joint quantities.

The standard names are q1..qn, qd1..qdn, qdd1..qddn, tau1..taun (1-based), the tip wrench
ftip_mx, ftip_my, ftip_mz, ftip_fx, ftip_fy, ftip_fz, and a time column ``t`` or ``time``.
Real logs name their columns otherwise; a :class:`ColumnMap` maps without editing the file:

* a template per group, with ``{i}`` (1-based index), ``{i0}`` (0-based), ``{joint}`` (joint
  name from the robot) or ``{link}``: ``q={joint}_pos`` or ``qd=vel_{i0}``;
  for ``ftip`` the placeholder is ``{c}`` (mx, my, mz, fx, fy, fz): ``ftip=wrench_{c}``;
* a single column: ``q3=elbow_angle``; the time column: ``t=stamp``.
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
