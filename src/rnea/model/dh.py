"""Robots from Denavit–Hartenberg tables: ``dh:`` (standard) or ``mdh:`` (modified, Craig)
rows, converted at load into the links of a description (M_i, A_i and the inertia).

The rows and their link frames are those of the Robotics Toolbox's DHRobot (RevoluteDH,
PrismaticDH, RevoluteMDH, PrismaticMDH). Row j (1-based) gives the transform from DH frame
j-1 to DH frame j at q = 0:

    dh:   T_{j-1,j} = Rz(theta_j) Tz(d_j) Tx(a_j) Rx(alpha_j)     joint j about/along z_{j-1}
    mdh:  T_{j-1,j} = Rx(alpha_j) Tx(a_j) Rz(theta_j) Tz(d_j)     joint j about/along z_j

(in an ``mdh:`` row, ``a`` and ``alpha`` are a_{j-1} and alpha_{j-1}, as the toolbox keeps
them). The joint variable adds to ``theta`` (type R) or to ``d`` (type P): their values in
the row are the toolbox's ``offset``, the joint's value at q = 0. Link j is rigid with DH
frame j; its ``mass`` (kg), ``com`` (the centre of mass r_j in DH frame j, m) and
``inertia`` (about the centre of mass, in DH frame j's axes, kg m^2: 3 principal moments,
6 as the toolbox's [Ixx, Iyy, Izz, Ixy, Iyz, Ixz], or a 3x3 matrix) become rnea's link:
{j} is DH frame j moved to r_j (same axes), M_j its pose in {0} at q = 0, A_j the joint's
screw in {j}.

DH frame 0 is {0} unless ``dh_base`` (a 4x4 pose of DH frame 0 in {0}, the toolbox's
``base``) says otherwise; the tip {n+1} is the last DH frame, or ``dh_tool`` (a 4x4 pose in
the last DH frame, the toolbox's ``tool``) from it. The motor terms of a row are the
toolbox's, referred to the motor through the gear ratio ``G`` (default 1): ``Jm`` the
rotor inertia, ``B`` the viscous friction, ``Tc`` the Coulomb friction (a number, or
[Tc+, Tc-] for qd > 0 and qd < 0, Tc+ >= 0 >= Tc-). They become the joint terms the toolbox's
``rne`` adds: armature G^2 Jm, viscous G^2 B, Coulomb |G| Tc+ and |G| |Tc-| (rnea smooths
the Coulomb step as F tanh(qd / coulomb_velocity); the toolbox's is a step). ``qlim`` is
the position range. ``name``, ``joint`` and rnea's joint keys (``armature``, ``viscous``,
``coulomb``..., limits, ``transmission``, ``mimic``) pass through to the link.

Library: :func:`table_links` (the description with ``links`` in place of the table),
:func:`from_table` (the model, what :func:`rnea.model.from_dict` gives a table); what
``rnea import-dh`` and ``rnea check`` make of it is in :mod:`rnea.model.dh_import`.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

from ..errors import RobotError
from . import lie

#: The two table keys: standard and modified DH.
TABLE_KEYS = ("dh", "mdh")
#: Top-level keys that only a table may have: the base and tool poses (4x4).
TABLE_POSE_KEYS = ("dh_base", "dh_tool")
#: Keys of a row: the DH parameters, the link's inertia, the toolbox's motor terms.
ROW_KEYS = (
    "a",
    "alpha",
    "d",
    "theta",
    "type",
    "mass",
    "com",
    "inertia",
    "Jm",
    "G",
    "B",
    "Tc",
    "qlim",
)
#: rnea link keys a row passes on as they are.
PASS_KEYS = (
    "name",
    "joint",
    "armature",
    "viscous",
    "coulomb",
    "coulomb_pos",
    "coulomb_neg",
    "coulomb_velocity",
    "effort_limit",
    "velocity_limit",
    "position_limit",
    "transmission",
    "mimic",
)
#: Joint types of a row: revolute or prismatic.
ROW_TYPES = {"R": "R", "P": "P", "revolute": "R", "prismatic": "P"}
#: The conventions' names, by table key.
CONVENTIONS = {"dh": "standard DH", "mdh": "modified DH"}
#: An angle this close to a multiple of pi/2 has its exact cosine and sine (0, +-1).
RIGHT_ANGLE_TOL = 1e-14


def _cos_sin(angle: float) -> tuple[float, float]:
    """cos and sin, exact at multiples of pi/2 (a table's pi/2 is a right angle, not 6e-17
    off one)."""
    k = round(angle / (math.pi / 2))
    if abs(angle - k * (math.pi / 2)) <= RIGHT_ANGLE_TOL * max(1.0, abs(angle)):
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[k % 4]
    return math.cos(angle), math.sin(angle)


def link_transform(a: float, alpha: float, d: float, theta: float, modified: bool) -> np.ndarray:
    """T_{j-1,j} (4, 4) of one row: Rz(theta) Tz(d) Tx(a) Rx(alpha) (standard) or
    Rx(alpha) Tx(a) Rz(theta) Tz(d) (modified); lengths in m, angles in rad."""
    ca, sa = _cos_sin(alpha)
    ct, st = _cos_sin(theta)
    if modified:
        rows = [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -d * sa],
            [st * sa, ct * sa, ca, d * ca],
        ]
    else:
        rows = [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
        ]
    return np.array([*rows, [0.0, 0.0, 0.0, 1.0]])


def _inertia(raw, num, where: str) -> np.ndarray:
    """A row's inertia as 3x3: 3 principal moments, the toolbox's 6 or a 3x3 matrix."""
    flat = isinstance(raw, (list, tuple)) and not any(isinstance(r, (list, tuple)) for r in raw)
    if flat and len(raw) == 3:
        return np.diag(num.array(raw, (3,), where))
    if flat and len(raw) == 6:
        xx, yy, zz, xy, yz, xz = num.array(raw, (6,), where)
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    if isinstance(raw, (list, tuple)) and len(raw) == 3:
        return num.array(raw, (3, 3), where)
    raise RobotError(
        "expected 3 principal moments, 6 (Ixx, Iyy, Izz, Ixy, Iyz, Ixz as the Robotics "
        "Toolbox) or a 3x3 matrix, about the centre of mass in the DH frame's axes",
        num.source,
        where,
    )


def _motor_terms(row: dict, num, where: str) -> dict:
    """The toolbox's Jm, B, Tc (motor side, through G) as rnea's joint terms."""
    given = [k for k in ("Jm", "B", "Tc") if k in row]
    joint_side = [k for k in ("armature", "viscous", "coulomb", "coulomb_pos", "coulomb_neg")]
    clash = [k for k in joint_side if k in row]
    if given and clash:
        raise RobotError(
            f"give the motor side's {given[0]} (through the gear ratio G, as the Robotics "
            f"Toolbox) or the joint side's {clash[0]}, not both",
            num.source,
            f"{where}.{clash[0]}",
        )
    G = num.scalar(row["G"], f"{where}.G") if "G" in row else 1.0
    out = {}
    if "Jm" in row:
        Jm = num.scalar(row["Jm"], f"{where}.Jm")
        if Jm < 0:
            raise RobotError(f"Jm must be >= 0, is {Jm:g}", num.source, f"{where}.Jm")
        out["armature"] = G * G * Jm
    if "B" in row:
        B = num.scalar(row["B"], f"{where}.B")
        if B < 0:
            raise RobotError(f"B must be >= 0, is {B:g}", num.source, f"{where}.B")
        out["viscous"] = G * G * B
    if "Tc" in row:
        raw = row["Tc"]
        if isinstance(raw, (list, tuple)):
            up, down = num.array(raw, (2,), f"{where}.Tc")
        else:
            up = num.scalar(raw, f"{where}.Tc")
            down = -up
        if up < 0 or down > 0:
            raise RobotError(
                f"expected Tc >= 0 or [Tc+, Tc-] with Tc+ >= 0 >= Tc- (the friction opposes "
                f"the motion), got [{up:g}, {down:g}]",
                num.source,
                f"{where}.Tc",
            )
        if up == -down:
            out["coulomb"] = abs(G) * up
        else:
            out["coulomb_pos"], out["coulomb_neg"] = abs(G) * up, -abs(G) * down
    return out


def _row(row, j: int, key: str, num) -> tuple[str, tuple, np.ndarray, dict]:
    """One row read: (type, (a, alpha, d, theta), com (3,), link keys besides M and A)."""
    where = f"{key}[{j}]"
    source = num.source
    if not isinstance(row, dict):
        raise RobotError(
            "expected a mapping {a, alpha, d, theta, type, mass, com, inertia}", source, where
        )
    for k in row:
        if k not in ROW_KEYS and k not in PASS_KEYS:
            hint = {
                "offset": ": give the joint's offset as theta (type R) or d (type P), the "
                "value at q = 0",
                "m": ": the mass is 'mass'",
                "r": ": the centre of mass is 'com'",
                "I": ": the inertia is 'inertia'",
            }.get(str(k), f" (a row takes {', '.join(ROW_KEYS)} and {', '.join(PASS_KEYS)})")
            raise RobotError(f"unknown key '{k}'{hint}", source, f"{where}.{k}")
    kind = row.get("type", "R")
    if not isinstance(kind, str) or kind not in ROW_TYPES:
        raise RobotError(
            f"expected R (revolute) or P (prismatic), got {kind!r}", source, f"{where}.type"
        )
    params = tuple(
        num.scalar(row.get(k, 0.0), f"{where}.{k}") for k in ("a", "alpha", "d", "theta")
    )
    if "mass" not in row:
        raise RobotError(
            "missing mass (kg; with com and inertia in the DH link frame)", source, where
        )
    if "G" in row and isinstance(row["G"], (list, tuple)):
        raise RobotError(
            "G is the gear ratio (a number, as the Robotics Toolbox); give the inertia as "
            "mass, com and inertia",
            source,
            f"{where}.G",
        )
    com = num.array(row.get("com", [0.0, 0.0, 0.0]), (3,), f"{where}.com")
    link = {k: row[k] for k in PASS_KEYS if k in row}
    if "qlim" in row:  # the toolbox's name of the position range
        if "position_limit" in row:
            raise RobotError(
                "give qlim or position_limit (the same range), not both", source, f"{where}.qlim"
            )
        link["position_limit"] = row["qlim"]
    link["mass"] = num.scalar(row["mass"], f"{where}.mass")
    link["inertia"] = _inertia(row.get("inertia", [0.0, 0.0, 0.0]), num, f"{where}.inertia")
    link.update(_motor_terms(row, num, where))
    return ROW_TYPES[kind], params, com, link


def _pose(d: dict, key: str, num, check_pose):
    if key not in d:
        return None
    T = num.array(d[key], (4, 4), key)
    check_pose(T, num.source, key, "DH frame 0" if key == "dh_base" else "the last DH frame")
    return T


def _plain(x):
    """Numbers and nested lists of them as Python floats (what the YAML writer writes)."""
    return np.asarray(x, dtype=float).tolist()


def table_links(d: dict, num, check_pose) -> dict:
    """The description ``d`` with its ``dh:`` or ``mdh:`` table replaced by ``links``
    (each with M, A, mass, inertia and the joint terms; see the module docstring), and a
    ``tip`` at the last DH frame (or ``dh_tool`` from it) unless ``d`` has one. ``num``
    reads the numbers (expressions over ``d``'s parameters) and ``check_pose`` (as
    :func:`rnea.model.model.check_se3`) the base and tool poses; errors name the row
    (``dh[2].alpha``)."""
    source = num.source
    keys = [k for k in TABLE_KEYS if k in d]
    if len(keys) > 1 or (keys and "links" in d):
        both = keys + (["links"] if "links" in d else [])
        raise RobotError(
            f"give one of links, dh (standard DH) or mdh (modified DH), not {' and '.join(both)}",
            source,
            both[1],
        )
    if not keys:
        pose = next(k for k in TABLE_POSE_KEYS if k in d)
        raise RobotError(f"{pose} is given without a dh or mdh table", source, pose)
    key = keys[0]
    rows = d[key]
    if not isinstance(rows, list) or not rows:
        raise RobotError(
            "expected a non-empty list of rows {a, alpha, d, theta, type, mass, com, inertia}",
            source,
            key,
        )
    if "dh_tool" in d and "tip" in d:
        raise RobotError(
            "give dh_tool (the tip in the last DH frame) or tip, not both", source, "dh_tool"
        )
    modified = key == "mdh"
    base = _pose(d, "dh_base", num, check_pose)
    T = np.eye(4) if base is None else base  # DH frame j-1 in {0}, at q = 0
    links = []
    for j, raw in enumerate(rows):
        kind, (a, alpha, dd, theta), com, link = _row(raw, j, key, num)
        step = link_transform(a, alpha, dd, theta, modified)
        T_next = T @ step
        # The joint's axis: z of DH frame j-1 (standard) or of DH frame j (modified).
        F = T_next if modified else T
        z, p = F[:3, 2], F[:3, 3]
        S = np.concatenate([z, np.cross(p, z)]) if kind == "R" else np.concatenate([[0, 0, 0], z])
        M = T_next.copy()
        M[:3, 3] += T_next[:3, :3] @ com
        A = lie.adjoint(lie.inv_se3(M)) @ S
        A[np.abs(A) < 1e-15 * max(1.0, np.abs(A).max())] = 0.0  # 0 * x rounding, not a screw
        links.append({**_link_head(link), "M": _plain(M), "A": _plain(A), **_link_tail(link)})
        T = T_next
    out: dict = {}
    for k, value in d.items():
        if k in TABLE_POSE_KEYS:
            continue
        if k == key:
            out["links"] = links
            if "tip" not in d:
                tool = _pose(d, "dh_tool", num, check_pose)
                out["tip"] = {"M": _plain(T if tool is None else T @ tool)}
        else:
            out[k] = value
    return out


def _link_head(link: dict) -> dict:
    return {k: link[k] for k in ("name", "joint") if k in link}


def _link_tail(link: dict) -> dict:
    tail = {k: v for k, v in link.items() if k not in ("name", "joint")}
    tail["inertia"] = _plain(tail["inertia"])
    return tail


_LINK_AT = re.compile(r"\blinks(?=\[\d+\])")


def _renamed(text: str, key: str) -> str:
    """``links[2]`` as ``dh[2]`` (the row it came from), and the place ``links`` as the table."""
    return key if text == "links" else _LINK_AT.sub(key, text)


def from_table(d: dict, num, build, check_pose):
    """The model of a description with a ``dh:`` or ``mdh:`` table: ``build`` (the YAML
    model builder, :func:`rnea.model.from_dict`) of :func:`table_links`'s description, its
    errors and warnings naming the table's rows (``dh[2]``) rather than ``links[2]``."""
    converted = table_links(d, num, check_pose)
    key = next(k for k in TABLE_KEYS if k in d)
    try:
        model = build(converted, num.source)
    except RobotError as exc:
        raise type(exc)(
            _renamed(exc.message, key),
            exc.source,
            _renamed(exc.where, key) if exc.where else exc.where,
            params=exc.params,
        ) from None
    warnings = tuple(_renamed(w, key) if type(w) is str else w for w in model.warnings)
    return dataclasses.replace(model, warnings=warnings)


def table_kind(d) -> str | None:
    """``"dh"`` or ``"mdh"`` when the parsed description ``d`` is given by a table."""
    if isinstance(d, dict):
        return next((k for k in TABLE_KEYS if k in d), None)
    return None
