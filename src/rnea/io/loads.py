"""External loads read from table columns (``loads``: ``NAME=LINK`` strings).

A load NAME on link LINK is read, per row, from the columns ``NAME_fx NAME_fy NAME_fz`` (a
force, N, required), ``NAME_mx NAME_my NAME_mz`` (a free moment, N m, optional) and
``NAME_px NAME_py NAME_pz`` (the point the force acts at, m, optional), all in the world
frame {0}. Without point columns the force acts at the origin of the link's frame {i} (its
centre of mass) where it is at that row's q, as MuJoCo's ``xfrc_applied`` does.

LINK may also be a named frame of the robot (``model.frames``: a URDF link merged into its
parent by a fixed joint, such as a foot's sole): the load then acts on the link the frame is
fixed to, at the frame's origin where no point columns are given.

A load acts ON the robot (a ground reaction pushes the foot up); the kernel takes it as the
wrench (m, f) on link i about the origin of {0}: m = m_free + p x f. Several loads on one
link add.

A floating base (``model.floating``): the base link is named too (``foot=base``,
by ``model.base_name``); a load's ``index`` is then its row of the kernel's fext, 0 the
base and i the link i (1-based), and the link origins are composed from the row's base
pose T_sb (the ``base_pose`` columns).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError, TrajectoryError

FORCE = ("fx", "fy", "fz")
MOMENT = ("mx", "my", "mz")
POINT = ("px", "py", "pz")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")


@dataclass(frozen=True)
class Load:
    """A load NAME on the link (or frame) called ``link``; ``index`` its row of the
    kernel's fext once resolved on a model (:func:`resolve`): the 0-based link number, or
    with a floating base 0 for the base and i for link i. ``offset`` (3 floats, m): for a
    frame, its origin in the frame {i} of the link it is fixed to (None: a link itself)."""

    name: str
    link: str
    index: int = -1
    offset: tuple | None = None

    def columns(self, part) -> list[str]:
        return [f"{self.name}_{c}" for c in part]


def parse(specs) -> tuple[Load, ...]:
    """``NAME=LINK`` strings (``loads``) as loads, names distinct; errors name ``loads``
    among their ``params``."""
    try:
        return _parse(specs)
    except RneaError as exc:
        raise exc.naming("loads") from None


def _parse(specs) -> tuple[Load, ...]:
    out: list[Load] = []
    for spec in specs or ():
        name, sep, link = (x.strip() for x in str(spec).partition("="))
        if not sep or not name or not link:
            raise RneaError(f"`loads`: expected NAME=LINK, got '{spec}'")
        if not _NAME.match(name):
            raise RneaError(
                f"`loads` {spec}: a load's name is letters, digits, _ . - "
                "(it starts its column names, NAME_fx ...)"
            )
        if any(ld.name == name for ld in out):
            raise RneaError(f"`loads`: the load name '{name}' is given twice")
        out.append(Load(name, link))
    return tuple(out)


def resolve(loads, model) -> tuple[Load, ...]:
    """The loads with their links' indices in ``model`` (a frame's: those of the link it is
    fixed to, and its offset); an unknown name is an error with the closest one."""
    try:
        return _resolve(loads, model)
    except RneaError as exc:
        raise exc.naming("loads") from None


def _resolve(loads, model) -> tuple[Load, ...]:
    loads = parse(loads) if loads and isinstance(next(iter(loads)), str) else tuple(loads or ())
    out = []
    names = ([model.base_name] if model.floating else []) + list(model.link_names)
    index = {name: i for i, name in enumerate(names)}
    frames = {f.name: f for f in getattr(model, "frames", ())}
    for ld in loads:
        if ld.link in index:
            out.append(Load(ld.name, ld.link, index[ld.link]))
            continue
        frame = frames.get(ld.link)
        if frame is None:
            close = difflib.get_close_matches(ld.link, names + list(frames), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise RneaError(
                f"`loads` {ld.name}={ld.link}: {model.name} has no link "
                f"'{ld.link}'{hint} (nor a frame of that name); its links: "
                f"{', '.join(names[:8])}{', ...' if len(names) > 8 else ''}"
            )
        if frame.parent < 0 and not model.floating:
            raise RneaError(
                f"`loads` {ld.name}={ld.link}: the frame '{ld.link}' is fixed to "
                f"{model.name}'s fixed base: a load there moves no joint"
            )
        row = frame.parent + 1 if model.floating else frame.parent
        out.append(Load(ld.name, ld.link, row, tuple(float(x) for x in frame.M[:3, 3])))
    return tuple(out)


def check_disjoint(loads, groups: dict, source):
    """A one-line error when a load's columns are also those of another group (the tip
    wrench ``ftip``, q, ...): ``groups`` {group: column names}, load groups ``NAME:f`` ..."""
    owner: dict = {}
    for group, names in groups.items():
        for c in names:
            owner.setdefault(c, group)
    for ld in loads:
        for part in (FORCE, MOMENT, POINT):
            for c in ld.columns(part):
                other = owner.get(c)
                if other is not None and not other.startswith(f"{ld.name}:"):
                    what = (
                        "the tip wrench (ftip)"
                        if other == "ftip"
                        else f"load '{other.split(':')[0]}'"
                        if ":" in other
                        else f"the {other} columns"
                    )
                    raise TrajectoryError(
                        f"load '{ld.name}': its column {c} is also {what}; "
                        "a column is read as one thing: rename the load "
                        "(`loads` OTHER=LINK)",
                        source,
                        "header",
                        params=("loads",),
                    )


def columns(loads, header, source, taken=None) -> dict:
    """{group: column names} of the loads' columns in ``header``: groups ``NAME:f`` (always),
    ``NAME:m`` and ``NAME:p`` (when present). Missing force columns, or some but not all of
    the moment or point columns, are one-line errors; so is a load column that is also a
    column of ``taken`` ({group: names}, the table's other groups: ftip, q, ...)."""
    out = {}
    header = set(header)
    if taken:
        check_disjoint(loads, taken, source)
    for ld in loads:
        force = ld.columns(FORCE)
        absent = [c for c in force if c not in header]
        if absent:
            raise TrajectoryError(
                f"load '{ld.name}' on {ld.link}: missing column"
                f"{'s' if len(absent) > 1 else ''} {', '.join(absent)} "
                "(the force, N, in {0})",
                source,
                "header",
            )
        out[f"{ld.name}:f"] = force
        for key, part, what in (("m", MOMENT, "a free moment"), ("p", POINT, "the point")):
            names = ld.columns(part)
            absent = [c for c in names if c not in header]
            if absent and len(absent) < len(names):
                raise TrajectoryError(
                    f"load '{ld.name}': columns for {what} incomplete: "
                    f"missing {', '.join(absent)} (give all three of "
                    f"{', '.join(names)} or none)",
                    source,
                    "header",
                )
            if not absent:
                out[f"{ld.name}:{key}"] = names
    return out


def link_origins(model, q, pose=None) -> np.ndarray:
    """p_i(q): the origin of each link frame {i} in {0}, (N, n, 3), composed along the tree
    from the kernel's constants (T_{i,lambda(i)} = C0 + sin(k q) C1 + cos(k q) C2 + q C3).
    A floating base: (N, n + 1, 3), row 0 the base's origin, ``pose`` (N, 7) its T_sb."""
    return link_poses(model, q, pose)[1]


def link_poses(model, q, pose=None) -> tuple[np.ndarray, np.ndarray]:
    """(R, p): the orientation (N, n, 3, 3) and origin (N, n, 3) of each link frame {i} in
    {0}, as :func:`link_origins`; a floating base: row 0 the base's, placed by ``pose``."""
    C, k = model.kernel_constants[0], model.kernel_constants[1]
    q = np.asarray(q, dtype=np.float64)
    N, n = q.shape
    R0 = np.empty((N, n, 3, 3))
    p0 = np.empty((N, n, 3))
    for i in range(n):
        s, c = np.sin(k[i] * q[:, i]), np.cos(k[i] * q[:, i])
        T = (
            C[i, 0][None] + s[:, None] * C[i, 1] + c[:, None] * C[i, 2] + q[:, i, None] * C[i, 3]
        ).reshape(N, 3, 4)
        # T_{lambda,i} = T_{i,lambda}^-1: R^T, -R^T p.
        Rt = T[:, :, :3].transpose(0, 2, 1)
        pt = -np.einsum("nij,nj->ni", Rt, T[:, :, 3])
        p = model.parent[i]
        if p < 0:
            R0[:, i], p0[:, i] = Rt, pt
        else:
            R0[:, i] = R0[:, p] @ Rt
            p0[:, i] = p0[:, p] + np.einsum("nij,nj->ni", R0[:, p], pt)
    if not model.floating:
        return R0, p0
    pose = np.asarray(pose, dtype=np.float64)
    Rb = quaternion_matrix(pose[:, 3:])
    world = pose[:, None, :3] + np.einsum("nij,nkj->nki", Rb, p0)
    return (
        np.concatenate([Rb[:, None], Rb[:, None] @ R0], axis=1),
        np.concatenate([pose[:, None, :3], world], axis=1),
    )


def quaternion_matrix(quat) -> np.ndarray:
    """R (N, 3, 3) of quaternions (N, 4) (qw, qx, qy, qz), normalised first as the kernel
    normalises them."""
    quat = np.asarray(quat, dtype=np.float64)
    w, x, y, z = (quat / np.linalg.norm(quat, axis=1, keepdims=True)).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def fext(model, loads, groups, q, pose=None) -> np.ndarray:
    """The kernel's loads (N, n, 6): for each load, (m + p x f, f) on its link, p the point
    columns or the origin of the link (p_i(q)) or of the frame it names (p_i(q) + R_i(q)
    offset). A floating base: (N, n + 1, 6), row 0 the base's, the origins placed by
    ``pose`` (N, 7)."""
    q = np.asarray(q, dtype=np.float64)
    N = q.shape[0]
    out = np.zeros((N, model.n + 1 if model.floating else model.n, 6))
    poses = None
    for ld in loads:
        f = groups[f"{ld.name}:f"]
        p = groups.get(f"{ld.name}:p")
        if p is None:
            if poses is None:
                poses = link_poses(model, q, pose)
            p = poses[1][:, ld.index]
            if ld.offset is not None:
                p = p + poses[0][:, ld.index] @ np.asarray(ld.offset)
        m = np.cross(p, f)
        if groups.get(f"{ld.name}:m") is not None:
            m = m + groups[f"{ld.name}:m"]
        out[:, ld.index, :3] += m
        out[:, ld.index, 3:] += f
    return out


def at_link_origin(loads, groups) -> bool:
    """True when some load has no point columns (its point moves with q)."""
    return any(groups.get(f"{ld.name}:p") is None for ld in loads)


__all__ = [
    "FORCE",
    "MOMENT",
    "POINT",
    "Load",
    "at_link_origin",
    "check_disjoint",
    "columns",
    "fext",
    "link_origins",
    "link_poses",
    "parse",
    "quaternion_matrix",
    "resolve",
]
