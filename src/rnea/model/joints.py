"""Joint kinds beyond one degree of freedom, expanded at load into the kernel's 1-DOF joints.

A link's ``type`` key (see docs/robots.md) is ``revolute``, ``prismatic`` or ``helical`` (one
kernel joint, as A says: the key only checks it), or one of:

    ball       a spherical joint about ``center`` (in {i}, m, default [0, 0, 0])
    universal  two revolutes about ``axes: [[first], [second]]`` (in {i} at home, the first
               on the parent's side) through ``center``
    planar     two prismatic joints along ``axes: [[x], [y]]`` (in {i}, orthogonal; default
               {i}'s x and y), then a revolute about x cross y through ``center``

Each expands into kernel joints at link i's home pose M_i (so M_{k-1,k} is the identity
between them), all but the last massless virtual links (``Model.virtual``); the last is
link i itself, with its inertia and name. Kernel joints are named ``{joint}_{suffix}``
and the virtual links ``{link}_{suffix}`` (suffixes in :data:`SUFFIXES`): a universal's
and a planar's kernel joints are its coordinates (two angles; x, y in the plane, m, and
the angle theta, in the parent-side frame); a ball's are the chart of
:mod:`rnea.model.ball` under the coordinates (qw..qz, w_x..w_z) of ``Model.coordinates``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import RobotError
from . import ball

#: Values of a link's ``type`` key.
KINDS = ("revolute", "prismatic", "helical", "ball", "universal", "planar")
#: The kinds that expand into several kernel joints.
EXPANDING = ("ball", "universal", "planar")
#: The link keys of those kinds.
KIND_KEYS = ("type", "center", "axes")
#: Each expanding kind's kernel joints, by the suffix of their names.
SUFFIXES = {
    "ball": ("rx", "ry", "rz", "wx", "wy", "wz"),
    "universal": ("1", "2"),
    "planar": ("x", "y", "theta"),
}
#: The link keys a multi-degree-of-freedom joint takes (any other is a one-line error: a
#: screw, joint terms, limits and mimic are a scalar joint's).
MULTI_DOF_KEYS = ("name", "joint", "parent", "M", "G", "mass", "inertia", *KIND_KEYS)


class Expansion(NamedTuple):
    """One multi-degree-of-freedom joint as the kernel carries it.

    kind     "ball", "universal" or "planar"
    joint    the joint's name (the link's ``joint``)
    link     the link's name
    kernel   its kernel joints' 0-based indices, in order; the last is the link itself
    center   (3,) the joint centre in {i}, m
    axes     the universal's two axes or the planar's two in-plane directions, unit, in
             {i} (a ball: none)
    """

    kind: str
    joint: str
    link: str
    kernel: tuple
    center: tuple
    axes: tuple = ()


def screws(kind: str, center, axes=()) -> np.ndarray:
    """The kernel joints' screw axes (k, 6), (w, v) rows in {i}, of a joint of ``kind`` with
    ``center`` (3,) and unit ``axes`` (see the module docstring)."""
    c = np.asarray(center, dtype=np.float64)
    if kind == "ball":
        return ball.screws(c)
    axes = np.asarray(axes, dtype=np.float64)
    if kind == "universal":
        return np.array([np.r_[a, np.cross(c, a)] for a in axes])
    if kind == "planar":
        normal = np.cross(axes[0], axes[1])
        return np.array(
            [
                np.r_[np.zeros(3), axes[0]],
                np.r_[np.zeros(3), axes[1]],
                np.r_[normal, np.cross(c, normal)],
            ]
        )
    raise ValueError(f"not an expanding joint kind: {kind!r}")


def parse_kind(link: dict, where: str, num, source):
    """The link's joint kind from its ``type`` (None: absent), and for an expanding kind its
    (center (3,), axes (k, 3) unit) checked; one-line errors naming the place."""
    kind = link.get("type")
    if kind is None:
        for key in ("center", "axes"):
            if key in link:
                raise RobotError(
                    f"'{key}' belongs to a ball, universal or planar joint: give "
                    "type: ball, universal or planar",
                    source,
                    f"{where}.{key}",
                )
        return None, None, None
    if not isinstance(kind, str) or kind not in KINDS:
        raise RobotError(
            f"expected one of {', '.join(KINDS)}, got {kind!r}", source, f"{where}.type"
        )
    if kind not in EXPANDING:
        for key in ("center", "axes"):
            if key in link:
                raise RobotError(
                    f"a {kind} joint takes A or S, not '{key}'", source, f"{where}.{key}"
                )
        return kind, None, None
    for key in link:
        if key not in MULTI_DOF_KEYS:
            what = {
                "A": "its screws come from center and axes",
                "S": "its screws come from center and axes",
                "mimic": "a mimic follows a scalar joint",
            }.get(key, "per-joint terms and limits are for scalar joints")
            raise RobotError(f"a {kind} joint takes no '{key}' ({what})", source, f"{where}.{key}")
    center = num.array(link.get("center", [0.0, 0.0, 0.0]), (3,), f"{where}.center")
    if kind == "ball":
        if "axes" in link:
            raise RobotError(
                "a ball joint has no axes (it turns about all three)", source, f"{where}.axes"
            )
        return kind, center, np.zeros((0, 3))
    at = f"{where}.axes"
    if "axes" not in link:
        if kind == "universal":
            raise RobotError("missing axes: [[wx, wy, wz], [wx, wy, wz]] in {i}", source, where)
        axes = np.eye(3)[:2]
    else:
        axes = num.array(link["axes"], (2, 3), at)
    norms = np.linalg.norm(axes, axis=1)
    if not (norms > 1e-9).all():
        raise RobotError("an axis is zero", source, at)
    axes = axes / norms[:, None]
    cos = abs(float(axes[0] @ axes[1]))
    if kind == "universal" and cos > 1 - 1e-9:
        raise RobotError(
            "the two axes are parallel (a universal joint turns about two)", source, at
        )
    if kind == "planar" and cos > 1e-6:
        raise RobotError(
            f"the two in-plane directions must be orthogonal (cos = {cos:.3g})", source, at
        )
    return kind, center, axes


class Expanded(NamedTuple):
    """The kernel joints of a description after :func:`expand`: every per-link array and
    list indexed by kernel joint, the tree, mimic, frames and tip in kernel indices."""

    M: np.ndarray
    A: np.ndarray
    G: np.ndarray
    terms: dict
    limits: dict
    position_limit: np.ndarray
    names: list
    joints: list
    parent: list
    mimic: tuple
    frames: tuple
    tip_link: int
    expansions: tuple


def expand(specs, M, A, G, terms, limits, position_limit, names, joints, parent, mimic, frames,
           tip_link, source) -> Expanded:  # fmt: skip
    """The kernel joints of n links, ``specs[i]`` None for a 1-DOF link or (kind, center,
    axes) of :func:`parse_kind`: virtual links inserted before each expanding link, the
    indices of ``parent``, ``mimic``, ``frames`` and ``tip_link`` (all 0-based over the
    links) moved to the kernel's. A mimic of (or on) an expanding joint, and kernel names
    that collide with another link's or joint's, are one-line errors."""
    n = len(names)
    where: list[int] = []  # kernel index of each link (its last kernel joint)
    out_M: list = []
    out_A: list = []
    out_G: list = []
    out_names: list = []
    out_joints: list = []
    out_parent: list = []
    source_link: list[int] = []  # the link each kernel joint comes from
    expansions = []
    for i in range(n):
        spec = specs[i]
        p = -1 if parent[i] < 0 else where[parent[i]]
        if spec is None:
            rows = [(A[i], G[i], names[i], joints[i])]
        else:
            kind, center, axes = spec
            S = screws(kind, center, axes)
            k = len(S)
            suffix = SUFFIXES[kind]
            rows = [
                (S[r], G[i] if r == k - 1 else np.zeros((6, 6)),
                 names[i] if r == k - 1 else f"{names[i]}_{suffix[r]}",
                 f"{joints[i]}_{suffix[r]}")
                for r in range(k)
            ]  # fmt: skip
            first = len(out_M)
            expansions.append(
                Expansion(
                    kind,
                    joints[i],
                    names[i],
                    tuple(range(first, first + k)),
                    tuple(float(x) for x in center),
                    tuple(tuple(float(x) for x in a) for a in axes),
                )
            )
        for r, (a, g, name, joint) in enumerate(rows):
            out_M.append(M[i])
            out_A.append(a)
            out_G.append(g)
            out_names.append(name)
            out_joints.append(joint)
            out_parent.append(p if r == 0 else len(out_M) - 2)
            source_link.append(i)
        where.append(len(out_M) - 1)
    if not expansions:
        return Expanded(M, A, G, terms, limits, position_limit, names, joints, parent, mimic,
                        frames, tip_link, ())  # fmt: skip
    for m in mimic:
        for k, role in ((m[0], "joint"), (m[1], "master")):
            if specs[k] is not None:
                raise RobotError(
                    f"mimic: the {role} '{joints[k]}' is a {specs[k][0]} joint; a mimic "
                    "follows a scalar joint",
                    source,
                    f"links[{m[0]}].mimic",
                )
    for label, seq in (("link name", out_names), ("joint name", out_joints)):
        seen: dict[str, int] = {}
        for k, x in enumerate(seq):
            if x in seen:  # the links' own names are distinct: one side is an expansion's
                i, j = source_link[seen[x]], source_link[k]
                e = i if specs[i] is not None else j
                raise RobotError(
                    f"{label} {x!r} is also links[{i if e == j else j}]'s: a "
                    f"{specs[e][0]} joint names its kernel joints {{joint}}_{{suffix}} and "
                    "its virtual links {link}_{suffix} (docs/robots.md)",
                    source,
                    f"links[{e}]",
                )
            seen[x] = k
    K = len(out_M)
    # An expanding link takes no joint terms (parse_kind): its kernel joints get the
    # defaults it holds.
    new_terms = {key: np.array([v[source_link[k]] for k in range(K)]) for key, v in terms.items()}
    new_limits = {key: np.array([v[source_link[k]] for k in range(K)]) for key, v in limits.items()}
    pos = np.array([position_limit[source_link[k]] for k in range(K)])
    mimic_out = tuple(type(m)(where[m[0]], where[m[1]], *m[2:]) for m in mimic)
    frames_out = tuple((f[0], -1 if f[1] < 0 else where[f[1]], *f[2:]) for f in frames)
    return Expanded(
        np.array(out_M),
        np.array(out_A),
        np.array(out_G),
        new_terms,
        new_limits,
        pos,
        out_names,
        out_joints,
        out_parent,
        mimic_out,
        frames_out,
        where[tip_link],
        tuple(expansions),
    )


def virtual_links(n: int, expansions) -> np.ndarray:
    """(n,) bool, read-only: True for the kernel joints' massless virtual links (all of an
    expansion's but its last)."""
    out = np.zeros(n, dtype=bool)
    for e in expansions:
        out[list(e.kernel[:-1])] = True
    out.setflags(write=False)
    return out


def balls(expansions) -> tuple:
    """(name, kernel) of each ball joint, for :meth:`rnea.model.coordinates.Coordinates.build`."""
    return tuple((e.joint, e.kernel) for e in expansions if e.kind == "ball")


def check_kind(kind, A, source, where: str):
    """A one-line error when a link's ``type`` (revolute, prismatic, helical; None: not
    given) is not the kind its screw A (6,) is (the rule of :class:`rnea.Model`'s kinds)."""
    if kind is None:
        return
    w, v = A[:3], A[3:]
    k = float(np.linalg.norm(w))
    if k == 0.0:
        actual = "prismatic"
    elif abs(w @ v) <= 1e-12 * k * max(k, float(np.linalg.norm(v))):
        actual = "revolute"
    else:
        actual = "helical"
    if actual != kind:
        raise RobotError(f"type is {kind} but the screw A is {actual}", source, where)


def collapsed_links(model, links: list) -> list:
    """The YAML ``links`` of :meth:`rnea.Model.to_dict` (one entry per kernel joint) with
    each ball, universal and planar joint one link again (``type``, ``center``, ``axes``;
    its virtual links dropped) and the ``parent`` keys of the links that remain."""
    if not model.expansions:
        return links
    last = {e.kernel[-1]: e for e in model.expansions}
    user: dict[int, int] = {}  # kernel index of a link that stays -> its index in the file
    out: list = []
    for i, entry in enumerate(links):
        if model.virtual[i]:
            continue
        e = last.get(i)
        p = int(model.parent[e.kernel[0] if e is not None else i])
        user[i] = len(out)
        item = {key: value for key, value in entry.items() if key != "parent"}
        if e is not None:
            head = {"name": item.pop("name"), "joint": e.joint, "type": e.kind}
            item.pop("joint")
            item.pop("A")
            head["M"] = item.pop("M")
            head["center"] = list(e.center)
            if e.kind != "ball":
                head["axes"] = [list(a) for a in e.axes]
            item = {**head, **item}
        if (-1 if p < 0 else user[p]) != user[i] - 1:
            item["parent"] = "base" if p < 0 else model.link_names[p]
        out.append(item)
    return out
