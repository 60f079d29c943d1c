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

from .errors import RneaError

JOINT_GROUPS = ("q", "qd", "qdd", "tau")
FTIP_COMPONENTS = ("mx", "my", "mz", "fx", "fy", "fz")
FTIP_COLUMNS = tuple(f"ftip_{c}" for c in FTIP_COMPONENTS)
TIME_COLUMNS = ("t", "time")
_SINGLE = re.compile(r"^(q|qd|qdd|tau)([1-9][0-9]*)$|^(ftip_(?:mx|my|mz|fx|fy|fz))$")


@dataclass(frozen=True)
class ColumnMap:
    """Templates per group, renames of single columns, and the time column's name."""

    templates: dict = field(default_factory=dict)
    renames: dict = field(default_factory=dict)
    time: str | None = None

    @classmethod
    def parse(cls, specs) -> "ColumnMap":
        """From ``KEY=VALUE`` strings (each may hold several, comma-separated)."""
        templates, renames, time = {}, {}, None
        for spec in specs or ():
            for item in filter(None, (s.strip() for s in spec.split(","))):
                key, sep, value = (x.strip() for x in item.partition("="))
                if not sep or not value:
                    raise RneaError(f"--columns: expected KEY=NAME, got '{item}'")
                if key in ("t", "time"):
                    time = value
                elif key in JOINT_GROUPS or key == "ftip":
                    fields = {f for _, f, _, _ in string.Formatter().parse(value) if f}
                    allowed = {"c"} if key == "ftip" else {"i", "i0", "joint", "link"}
                    bad = fields - allowed
                    if bad or not fields:
                        raise RneaError(
                            f"--columns: template for {key} must use "
                            f"{', '.join('{' + a + '}' for a in sorted(allowed))}, got '{value}'")
                    templates[key] = value
                elif _SINGLE.match(key):
                    renames[key] = value
                else:
                    raise RneaError(f"--columns: unknown key '{key}' (expected t, q, qd, qdd, "
                                    "tau, ftip, or one column such as q3 or ftip_fz)")
        return cls(templates, renames, time)

    def group(self, name: str, joint_names=(), link_names=()) -> list[str]:
        """The file's column names for group ``name`` (q, qd, qdd, tau or ftip)."""
        if name == "ftip":
            tpl = self.templates.get("ftip")
            std = list(FTIP_COLUMNS)
            names = [tpl.format(c=c) for c in FTIP_COMPONENTS] if tpl else std
        else:
            tpl = self.templates.get(name)
            std = [f"{name}{i + 1}" for i in range(len(joint_names))]
            names = ([tpl.format(i=i + 1, i0=i, joint=j, link=l)
                      for i, (j, l) in enumerate(zip(joint_names, link_names))]
                     if tpl else std)
        return [self.renames.get(s, c) for s, c in zip(std, names)]

    def time_column(self, header) -> str | None:
        """The time column's name in ``header``, if any."""
        if self.time is not None:
            return self.time if self.time in header else None
        return next((c for c in TIME_COLUMNS if c in header), None)
