"""URDF import: a URDF's kinematic tree below a base link, as an rnea robot description.

A URDF is a tree of links joined by joints. Each joint places its child link's frame in its
parent's: T_parent,child(q) = Origin(xyz, rpy) * Motion(axis, q), with the axis (a direction,
normalised here) in the child frame. Each link's ``<inertial>`` gives mass, the centre of mass
and the inertia tensor about it in the inertial frame (origin xyz, rpy in the link frame).

The import builds one rigid body per movable joint below the base, in Pinocchio's order
(depth first, the joints leaving a link by name: :func:`_preorder`), each with the body of
its parent joint as its parent:

* links attached through fixed joints are lumped into the body they are fixed to (wherever
  they sit: mid-chain, at a leaf, or hanging off a branch);
* locked joints (``lock``: names, or True for every joint off the chain base -> tip) are
  held at 0 (a mimic joint where its master's value puts it) and lumped like fixed joints;
* a mimic joint (``<mimic joint multiplier offset>``) is a link with the YAML ``mimic`` key:
  it follows its master (q = multiplier q_master + offset), which must move too (a mimic
  joint and its master are locked both or neither);
* everything fixed to the base, and everything not below it, never moves and is dropped.

Frames of the result (see :data:`FRAMES_NOTE`): {0} is the base link's frame; {i} has its
origin at the centre of mass of body i and its axes parallel to the URDF frame of body i's
link (the child link of joint i), so ``inertia`` is the lumped tensor about the COM in those
axes (R I R^T of each URDF inertial, then parallel-axis shifts); {n+1} is the tip link's frame
(``tip``: any link below the base; it only places {n+1}).

    d = import_urdf(text, "arm.urdf", tip="tool0")    # the YAML description, a dict
    model = rnea.from_dict(d, "arm.urdf")
    print(to_yaml(d))
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import RobotError, Worded
from . import lie
from .model import BASE, DEFAULT_GRAVITY, MAX_LINKS, Model, from_dict

#: Joints that move; a planar joint (axis: the plane's normal) becomes a YAML link of
#: ``type: planar`` (rnea.model.joints).
MOVABLE = ("revolute", "continuous", "prismatic", "planar")
UNSUPPORTED = ("floating",)

FRAMES_NOTE = (
    "Frames: {0} is the base link's frame. Each {i} has its origin at the centre of mass of "
    "link i with everything fixed to it lumped in, and its axes parallel to the URDF frame of "
    "link i (the child link of joint i); so `inertia` is about that centre of mass, in those "
    "axes (each URDF inertial rotated as R I R^T and shifted by the parallel-axis theorem). "
    "A and M follow from the joint origins (xyz, rpy) and unit axes. {n+1} is the tip link's "
    "frame."
)


@dataclass
class _Link:
    name: str
    mass: float
    com: np.ndarray  # (3,) in the link frame
    inertia: np.ndarray  # (3, 3) about the COM, in the link frame's axes

    @property
    def stray_inertia(self) -> bool:
        """Zero mass with a non-zero inertia tensor (tools write such placeholder links)."""
        return self.mass == 0.0 and bool(np.any(self.inertia))


@dataclass
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4) child frame at q = 0 in the parent frame
    axis: np.ndarray  # (3,) unit, in the child frame
    mimic: tuple | None  # (joint, multiplier, offset)
    # effort_limit / velocity_limit from <limit>, where > 0; position_limit [lower, upper]
    limits: dict | None = None
    dynamics: dict | None = None  # viscous / coulomb from <dynamics damping friction>, where > 0

    def screw(self) -> np.ndarray:
        """The joint's screw (w, v) in the child link frame."""
        if self.type == "prismatic":
            return np.concatenate([np.zeros(3), self.axis])
        return np.concatenate([self.axis, np.zeros(3)])

    def transform(self, q: float) -> np.ndarray:
        """T_parent,child(q) (4x4)."""
        if self.type == "fixed" or q == 0.0:
            return self.origin
        return self.origin @ lie.exp_twist(self.screw(), q)


def _planar_entry(entry: dict, j: _Joint, com, warnings: list, source) -> dict:
    """A URDF planar joint's link as ``type: planar``: the plane through the joint origin
    normal to its axis, two in-plane directions in {i} (whose axes are the child link's) and
    the centre, the joint origin, in {i}; the joint's limits and dynamics left out (a
    warning), a mimic refused."""
    n = j.axis
    # The in-plane x: the link's x (or y when x is along the normal) made normal to n.
    x = np.eye(3)[0] if abs(n[0]) < 0.9 else np.eye(3)[1]
    x = x - (x @ n) * n
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    if j.mimic is not None:
        raise RobotError("a planar joint cannot mimic a joint", source, f"joint '{j.name}'")
    if j.limits or j.dynamics:
        warnings.append(
            f"joint '{j.name}': a planar joint's <limit> and <dynamics> are left out "
            "(they are per scalar joint)"
        )
    out = {key: entry[key] for key in ("name", "joint")}
    out["type"] = "planar"
    out.update({key: v for key, v in entry.items() if key not in ("name", "joint", "A")})
    out["center"] = _tidy(-np.asarray(com))
    out["axes"] = [_tidy(x), _tidy(y)]
    return out


# ---------------------------------------------------------------------------------------
# Parsing


def rpy_matrix(rpy) -> np.ndarray:
    """URDF rpy: roll about x, then pitch about y, then yaw about z, all fixed axes."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return Rz @ Ry @ Rx


class _Parser:
    def __init__(self, source):
        self.source = source

    def fail(self, message, where=None):
        raise RobotError(message, self.source, where)

    def number(self, elem, attr, where, default=None) -> float:
        raw = elem.get(attr)
        if raw is None:
            if default is None:
                self.fail(f"<{elem.tag}> has no '{attr}' attribute", where)
            return default
        try:
            value = float(raw)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            self.fail(f'<{elem.tag} {attr}="{raw}">: expected a finite number', where)
        return value

    def vector(self, elem, attr, where, default=(0.0, 0.0, 0.0)) -> np.ndarray:
        raw = elem.get(attr) if elem is not None else None
        if raw is None:
            return np.array(default, dtype=float)
        parts = raw.split()
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            self.fail(f'<{elem.tag} {attr}="{raw}">: expected 3 numbers', where)
        return np.array(values)

    def origin(self, parent_elem, where) -> np.ndarray:
        elem = parent_elem.find("origin")
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(self.vector(elem, "rpy", where))
        T[:3, 3] = self.vector(elem, "xyz", where)
        return T

    def link(self, elem) -> _Link:
        name = elem.get("name")
        where = f"link '{name}'"
        inertial = elem.find("inertial")
        if inertial is None:
            return _Link(name, 0.0, np.zeros(3), np.zeros((3, 3)))
        mass_elem = inertial.find("mass")
        if mass_elem is None:
            self.fail("<inertial> has no <mass>", where)
        mass = self.number(mass_elem, "value", where)
        if mass < 0:
            self.fail(f"negative mass {mass:g}", where)
        ie = inertial.find("inertia")
        if ie is None:
            self.fail("<inertial> has no <inertia>", where)
        ixx, ixy, ixz, iyy, iyz, izz = (
            self.number(ie, a, where) for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        )
        I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        T = self.origin(inertial, f"{where} <inertial>")
        R = T[:3, :3]
        return _Link(name, mass, T[:3, 3].copy(), R @ I @ R.T)

    def joint(self, elem, links) -> _Joint:
        name = elem.get("name")
        where = f"joint '{name}'"
        jtype = elem.get("type")
        if jtype is None:
            self.fail("no 'type' attribute", where)
        if jtype not in (*MOVABLE, "fixed", *UNSUPPORTED):
            self.fail(
                f"unknown joint type '{jtype}' (expected revolute, continuous, prismatic, "
                "planar or fixed)",
                where,
            )
        ends = {}
        for tag in ("parent", "child"):
            e = elem.find(tag)
            if e is None or e.get("link") is None:
                self.fail(f'missing <{tag} link="..."/>', where)
            if e.get("link") not in links:
                self.fail(f"{tag} link '{e.get('link')}' is not defined", where)
            ends[tag] = e.get("link")
        axis = np.array([1.0, 0.0, 0.0])
        if jtype in MOVABLE:
            axis = self.vector(elem.find("axis"), "xyz", where, default=(1.0, 0.0, 0.0))
            norm = float(np.linalg.norm(axis))
            if norm < 1e-12:
                self.fail("<axis xyz> is zero; expected a direction", where)
            axis = axis / norm
        mimic = None
        m = elem.find("mimic")
        if m is not None:
            if m.get("joint") is None:
                self.fail("<mimic> has no 'joint' attribute", where)
            mimic = (
                m.get("joint"),
                self.number(m, "multiplier", where, 1.0),
                self.number(m, "offset", where, 0.0),
            )
        limits: dict[str, float | list[float]] = {}
        lim = elem.find("limit")
        if lim is not None and jtype in MOVABLE:
            # 0 (or a missing attribute) is "no limit", as in ROS tools.
            for attr in ("effort", "velocity"):
                value = self.number(lim, attr, where, 0.0)
                if value > 0:
                    limits[f"{attr}_limit"] = value
            if jtype != "continuous":
                # As Pinocchio reads them (lowerPositionLimit, upperPositionLimit), a missing
                # attribute 0; lower = upper = 0 (an exporter's placeholder, as the 0 effort
                # and velocity beside it) is no limit.
                lower = self.number(lim, "lower", where, 0.0)
                upper = self.number(lim, "upper", where, 0.0)
                if lower > upper:
                    self.fail(
                        f'<limit lower="{lim.get("lower")}" '
                        f'upper="{lim.get("upper")}">: lower is above upper',
                        where,
                    )
                if lower or upper:
                    limits["position_limit"] = [lower, upper]
        dynamics = {}
        dyn = elem.find("dynamics")
        if dyn is not None and jtype in MOVABLE:
            # As Pinocchio reads them (model.damping, model.friction): viscous N m s/rad (or
            # N s/m) and Coulomb N m (or N); absent is 0.
            for attr, key in (("damping", "viscous"), ("friction", "coulomb")):
                value = self.number(dyn, attr, where, 0.0)
                if value < 0:
                    self.fail(f'<dynamics {attr}="{dyn.get(attr)}">: expected a number >= 0', where)
                if value > 0:
                    dynamics[key] = value
        return _Joint(
            name,
            jtype,
            ends["parent"],
            ends["child"],
            self.origin(elem, where),
            axis,
            mimic,
            limits,
            dynamics,
        )


@dataclass
class URDF:
    """The parsed tree: links and joints by name (document order), parent joint of each link."""

    name: str
    links: dict
    joints: dict
    parent_joint: dict  # child link -> joint
    children: dict  # link -> [joints], document order
    root: str
    source: str | None


def _named(p, root, tag: str, parse) -> dict:
    """{name: parse(element)} for the <tag> children of root, names given and distinct."""
    out = {}
    for i, e in enumerate(root.findall(tag)):
        name = e.get("name")
        if not name:
            p.fail(f"a <{tag}> has no name", f"{tag} #{i + 1}")
        if name in out:
            p.fail(f"duplicate {tag} name", f"{tag} '{name}'")
        out[name] = parse(e)
    return out


def parse_urdf(text: str, source: str | None = None) -> URDF:
    """Parse URDF text into a checked tree (one root, no cycles, every link defined)."""
    p = _Parser(source)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = exc.position
        msg = re.sub(r":\s*line \d+, column \d+$", "", str(exc))
        p.fail(f"not valid XML: {msg}", f"line {line}, column {col + 1}")
    if root.tag != "robot":
        p.fail(f"expected a <robot> element at the top, found <{root.tag}>")
    # The bound comes before any work per link (the XML parse is linear in the text).
    for tag in ("link", "joint"):
        count, limit = sum(1 for _ in root.iterfind(tag)), MAX_LINKS + (tag == "link")
        if count > limit:
            p.fail(
                f"{count} <{tag}> elements: at most {limit} are allowed (a robot has at "
                f"most {MAX_LINKS} joints)"
            )
    links = _named(p, root, "link", p.link)
    if not links:
        p.fail("no <link> elements")
    joints = _named(p, root, "joint", lambda e: p.joint(e, links))
    parent_joint: dict[str, _Joint] = {}
    children: dict[str, list[_Joint]] = {name: [] for name in links}
    for j in joints.values():
        if j.child in parent_joint:
            p.fail(
                f"link '{j.child}' is already the child of joint '{parent_joint[j.child].name}'"
                "; a URDF is a tree",
                f"joint '{j.name}'",
            )
        parent_joint[j.child] = j
        children[j.parent].append(j)
    roots = [name for name in links if name not in parent_joint]
    reached = set()
    stack = list(roots)
    while stack:
        link = stack.pop()
        reached.add(link)
        stack.extend(j.child for j in children[link])
    if len(reached) < len(links):
        start = next(name for name in links if name not in reached)
        path, link = [], start
        while link not in path:
            path.append(link)
            link = parent_joint[link].parent
        cycle = [*path[path.index(link) :], link]
        p.fail(
            "the joints form a cycle: " + " -> ".join(reversed(cycle)),
            f"joint '{parent_joint[cycle[0]].name}'",
        )
    if len(roots) > 1:
        p.fail(f"several root links ({', '.join(roots)}); a URDF is one tree")
    return URDF(
        root.get("name") or "robot", links, joints, parent_joint, children, roots[0], source
    )


# ---------------------------------------------------------------------------------------
# The chain


def _path(urdf: URDF, base: str, link: str) -> list | None:
    """Links from base to link (both included), or None when link is not below base."""
    path = [link]
    while link != base:
        j = urdf.parent_joint.get(link)
        if j is None:
            return None
        link = j.parent
        path.append(link)
    return path[::-1]


def _subtree_joints(urdf: URDF, base: str) -> list:
    """The joints below ``base``, breadth first (parents before children)."""
    from collections import deque

    out, queue = [], deque([base])
    while queue:
        link = queue.popleft()
        for j in urdf.children[link]:
            out.append(j)
            queue.append(j.child)
    return out


def _check_link(urdf: URDF, name: str, what: str):
    if name not in urdf.links:
        import difflib

        close = difflib.get_close_matches(name, list(urdf.links), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise RobotError(
            f"no link named '{name}'{hint}", urdf.source, what, params=(what.strip("`"),)
        )


def _moving_joint(urdf: URDF, link: str) -> str | None:
    """The nearest movable joint above ``link`` (itself moved by it, or fixed to a link
    that is), or None (not a link, or fixed to the root)."""
    while link in urdf.parent_joint:
        j = urdf.parent_joint[link]
        if j.type in MOVABLE:
            return j.name
        link = j.parent
    return None


def _default_tip(urdf: URDF, base: str, below: list, lock: bool) -> str:
    """The child link of the last movable joint, when the movable joints below base end in one."""
    movable = [j for j in below if j.type in MOVABLE]
    if not movable:
        raise RobotError(f"no movable joint below the base link '{base}'", urdf.source)
    has_movable_below = set()
    for j in reversed(below):  # children come after their parents in `below`
        if j.type in MOVABLE or j.child in has_movable_below:
            has_movable_below.add(j.parent)
    candidates = [j.child for j in movable if j.child not in has_movable_below]
    if len(candidates) == 1:
        return candidates[0]
    # Where they part: the deepest link with every candidate below it (one pass up the
    # tree counting candidates, one walk down; linear, where comparing paths is not).
    below_count = dict.fromkeys(candidates, 1)
    for j in reversed(below):
        below_count[j.parent] = below_count.get(j.parent, 0) + below_count.get(j.child, 0)
    branch = base
    while True:
        down = [
            j.child for j in urdf.children[branch] if below_count.get(j.child, 0) == len(candidates)
        ]
        if not down:
            break
        branch = down[0]
    path = _path(urdf, base, branch)
    assert path is not None  # branch is below base
    branch_movable = any(urdf.parent_joint[link].type in MOVABLE for link in path[1:])
    if lock and branch_movable:
        return branch
    hint = f", or `lock` to end the chain at '{branch}' where they branch" if branch_movable else ""
    raise RobotError(
        f"several candidate tips: {', '.join(candidates)}; choose one with `tip`{hint}",
        urdf.source,
        params=("tip", "lock"),
    )


def lumped_inertia(parts) -> tuple[float, np.ndarray, np.ndarray]:
    """Total mass, COM and inertia about it of (mass, com, inertia) parts in one frame."""
    m: float = sum(part[0] for part in parts)
    if m == 0.0:  # massless: only rotational inertia, which no shift changes
        return 0.0, np.zeros(3), sum((part[2] for part in parts), np.zeros((3, 3)))
    c = np.asarray(sum(part[0] * part[1] for part in parts) / m)
    I = np.zeros((3, 3))
    for mk, ck, Ik in parts:
        d = ck - c
        I += Ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, I


def _preorder(urdf: URDF, base: str) -> list:
    """The joints below ``base`` depth first, siblings by joint name (byte order).

    This is the order of Pinocchio's ``buildModelFromUrdf`` (urdfdom keeps a link's child
    joints in a map sorted by name, not in file order), so that rnea's joint i is
    Pinocchio's joint i.
    """
    order: list[_Joint] = []
    stack = [base]
    while stack:
        item = stack.pop()
        if not isinstance(item, str):
            order.append(item)
            item = item.child
        stack.extend(
            sorted(urdf.children[item], key=lambda j: j.name.encode("utf-8"), reverse=True)
        )
    return order


#: ``lock=["mimic"]``: every mimic joint below the base, and the joints they mimic.
LOCK_MIMIC = "mimic"


def _lock_request(lock) -> tuple[bool, list]:
    """(off_chain, named joints) from ``lock``: True (or "*") locks every joint off the
    chain base -> tip; a joint name or a list of them locks those joints (``"mimic"``:
    every mimic joint with the joints they mimic, see :data:`LOCK_MIMIC`)."""
    if lock is True:
        return True, []
    if not lock:
        return False, []
    names = [lock] if isinstance(lock, str) else list(lock)
    return "*" in names, [str(n) for n in names if n != "*"]


def _mimic_group(urdf: URDF, below: list) -> list:
    """The mimic joints of ``below`` and, iteratively, the joints they mimic (rnea cannot
    couple them: both are held), in file order."""
    movable = {j.name for j in below if j.type in MOVABLE}
    out = {}
    for j in below:
        if j.mimic is None:
            continue
        while j is not None and j.name not in out:
            out[j.name] = True
            j = urdf.joints.get(j.mimic[0]) if j.mimic else None
    return [n for n in out if n in movable]


def import_urdf(
    text: str,
    source: str | None = None,
    *,
    base: str | None = None,
    tip: str | None = None,
    lock=False,
    name: str | None = None,
    command: str | None = None,
    floating: bool = False,
) -> dict:
    """The rnea YAML description (a dict, see :data:`FRAMES_NOTE`) of a URDF's tree.

    Every movable joint below ``base`` (default: the root link) becomes a link, in
    Pinocchio's order (:func:`_preorder`); fixed joints are merged, each merged link kept
    as a named frame of the link it is merged into (``frames``). ``lock`` holds joints at
    0 (a mimic joint at its offset) and lumps what they carry into the link they hang from:
    a list of joint names (``"mimic"``: every mimic joint and the joints they mimic), or
    True for every joint off the chain base -> tip (the robot is then that chain). ``tip``
    is the link {n+1} is fixed to (any URDF link below the base, merged ones too); by
    default the child of the last movable joint in that order (for a chain, its last
    joint; with ``lock=True``, the link where several branches part). ``command`` is
    recorded under ``source``. A joint's ``<dynamics damping friction>`` become its
    ``viscous`` and ``coulomb`` terms, as Pinocchio reads them into ``model.damping`` and
    ``model.friction``.

    ``floating``: the base is a free body (``base: floating``): {b} is the root link's URDF
    frame, its inertia that of the root link and of the links fixed to it (merged), its name
    the root link's; gravity is the world's -z (9.81 m/s^2) in {s}. The base must then be the
    root (a floating base under other links would need them reversed).

    The importer's warnings (a massless merged link's stray inertia, ...) are those of
    :func:`import_urdf_with_warnings`; this function drops them.
    """
    return import_urdf_with_warnings(
        text, source, base=base, tip=tip, lock=lock, name=name, command=command, floating=floating
    )[0]


def import_urdf_with_warnings(
    text: str,
    source: str | None = None,
    *,
    base: str | None = None,
    tip: str | None = None,
    lock=False,
    name: str | None = None,
    command: str | None = None,
    floating: bool = False,
) -> tuple[dict, list]:
    """(the description of :func:`import_urdf`, the importer's warnings as lines)."""
    urdf = parse_urdf(text, source)
    warnings: list[str] = []
    if floating and base not in (None, urdf.root):
        raise RobotError(
            f"`floating` makes the root link '{urdf.root}' the free base: "
            f"`base` {base} cannot go with it",
            source,
            "`base`",
            params=("floating", "base"),
        )
    base = base or urdf.root
    _check_link(urdf, base, "`base`")
    below = _subtree_joints(urdf, base)
    for j in below:
        if j.type in UNSUPPORTED:
            raise RobotError(
                f"{j.type} joints are not supported (rnea models kinematic trees "
                "of revolute, continuous, prismatic and planar joints)",
                source,
                f"joint '{j.name}'",
            )
    off_chain, named = _lock_request(lock)
    if LOCK_MIMIC in named and LOCK_MIMIC not in urdf.joints:
        group = _mimic_group(urdf, below)
        if not group:
            warnings.append(
                Worded(
                    f"`lock` {LOCK_MIMIC}: no mimic joint below the base link '{base}'", ("lock",)
                )
            )
        named = list(dict.fromkeys([n for n in named if n != LOCK_MIMIC] + group))
    below_names = {j.name for j in below if j.type in MOVABLE}
    for k, jn in enumerate(named):
        mover = _moving_joint(urdf, jn) if jn not in urdf.joints else None
        if mover in below_names:  # a link or a frame: the joint that moves it is locked
            warnings.append(
                Worded(
                    f"`lock` {jn}: a link, not a joint; locked '{mover}', the joint that moves it",
                    ("lock",),
                )
            )
            named[k] = mover
    named = list(dict.fromkeys(named))
    for jn in named:
        if jn not in below_names:
            import difflib

            close = difflib.get_close_matches(jn, sorted(below_names), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            what = (
                "a fixed joint"
                if jn in urdf.joints and urdf.joints[jn].type == "fixed"
                else f"no movable joint below the base link '{base}'"
            )
            moved_by = _moving_joint(urdf, jn) if jn not in urdf.joints else None
            if moved_by is not None:  # a link (or a frame): the joint that moves it
                what = f"'{jn}' is a link; the joint that moves it is '{moved_by}'"
                hint = ""
            raise RobotError(
                f"cannot lock '{jn}': {what}{hint}", source, "`lock`", params=("lock",)
            )
    held = set(named)
    order = _preorder(urdf, base)
    if tip is None:
        if off_chain:
            tip = _default_tip(urdf, base, below, True)
        else:
            free = [j for j in order if j.type in MOVABLE and j.name not in held]
            if not free:
                raise RobotError(
                    f"no movable joint below the base link '{base}'"
                    + (" that is not locked" if held else ""),
                    source,
                )
            tip = free[-1].child
    _check_link(urdf, tip, "`tip`")
    path = _path(urdf, base, tip)
    if path is None:
        raise RobotError(
            f"the tip link '{tip}' is not reachable from the base link '{base}' "
            f"(it is not below it in the tree)",
            source,
            "`tip`",
            params=("tip",),
        )
    path_joints = {urdf.parent_joint[link].name for link in path[1:]}
    if off_chain:
        bodies = [
            j for j in order if j.type in MOVABLE and j.name in path_joints and j.name not in held
        ]
    else:
        bodies = [j for j in order if j.type in MOVABLE and j.name not in held]
    if not any(j.name in path_joints for j in bodies):
        raise RobotError(
            f"no movable joint between the base link '{base}' and the tip link "
            f"'{tip}'" + (" that is not locked" if held else ""),
            source,
            "`tip`",
            params=("tip",),
        )
    is_body = {j.name for j in bodies}
    for j in bodies:  # a mimic joint follows a master that moves: a link of the model
        if j.mimic is None:
            continue
        master = urdf.joints.get(j.mimic[0])
        if master is None:
            raise RobotError(
                f'<mimic joint="{j.mimic[0]}">: no such joint', source, f"joint '{j.name}'"
            )
        if master.name not in is_body:
            why = (
                "a fixed joint"
                if master.type not in MOVABLE
                else "locked"
                if master in below
                else f"not below the base link '{base}'"
            )
            raise RobotError(
                f"mimics the joint '{master.name}', which is {why}: lock both or neither",
                source,
                f"joint '{j.name}'",
                params=("lock",),
            )

    values: dict = {}  # locked mimic joints' positions, by name

    def locked_value(j) -> float:
        # Iterative: a chain of mimic joints may be longer than Python's recursion.
        walk, seen = [], set()
        while j.mimic is not None and j.name not in values:
            if j.name in seen:
                raise RobotError("mimic joints form a cycle", source, f"joint '{j.name}'")
            seen.add(j.name)
            walk.append(j)
            target = urdf.joints.get(j.mimic[0])
            if target is None:
                raise RobotError(
                    f'<mimic joint="{j.mimic[0]}">: no such joint', source, f"joint '{j.name}'"
                )
            if target.name in is_body:
                raise RobotError(
                    f"mimics the joint '{target.name}', which rnea cannot "
                    "couple: lock both or neither",
                    source,
                    f"joint '{j.name}'",
                )
            j = target
        value = values.get(j.name, 0.0)
        for k in reversed(walk):
            value = values[k.name] = k.mimic[2] + k.mimic[1] * value
        return value

    # Home poses of every link below the base in {0}, and the body each one moves with.
    index = {j.name: k for k, j in enumerate(bodies, start=1)}
    X = {base: np.eye(4)}
    body = {base: 0}
    locked = []
    for j in below:
        q = 0.0
        if j.type in MOVABLE and j.name not in is_body:
            q = locked_value(j)
            locked.append(j.name)
        X[j.child] = X[j.parent] @ j.transform(q)
        body[j.child] = index[j.name] if j.name in is_body else body[j.parent]
    names = [None] + [j.child for j in bodies]  # body k's link; 0 the base
    members: list[list[str]] = [[] for _ in names]  # the URDF links of each body, one pass
    for link, b in body.items():
        members[b].append(link)
        lk = urdf.links[link]
        if b and np.linalg.eigvalsh(lk.inertia).min() < -1e-12 * max(1.0, np.abs(lk.inertia).max()):
            raise RobotError(
                "the inertia tensor is not positive semi-definite", source, f"link '{link}'"
            )
        if lk.stray_inertia:
            moving = link != base and urdf.parent_joint[link].name in is_body
            if moving:
                raise RobotError(
                    "zero mass with a non-zero inertia tensor", source, f"link '{link}'"
                )
            if b or floating:
                into = names[b] if b else base
                warnings.append(
                    f"link '{link}': zero mass with a non-zero inertia tensor; "
                    f"merged into '{into}' as given (its rotational inertia)"
                )

    links, frames_of = [], [np.eye(4)]  # frames_of[k]: the pose of {k} in {0}
    for k, j in enumerate(bodies, start=1):
        Xk_inv = lie.inv_se3(X[j.child])
        parts = []
        for link in members[k]:
            lk = urdf.links[link]
            T = Xk_inv @ X[link]  # link frame in body k's frame
            R = T[:3, :3]
            parts.append((lk.mass, T[:3, :3] @ lk.com + T[:3, 3], R @ lk.inertia @ R.T))
        mass, com, inertia = lumped_inertia(parts)
        T_link_com = np.eye(4)
        T_link_com[:3, 3] = com
        M = X[j.child] @ T_link_com
        frames_of.append(M)
        A = lie.adjoint(lie.inv_se3(T_link_com)) @ j.screw()
        entry = {"name": j.child, "joint": j.name}
        parent = body[j.parent]
        if parent != k - 1:  # only where it is not the default (chains keep their bytes)
            entry["parent"] = bodies[parent - 1].child if parent else BASE
        entry.update(
            {"M": _tidy_pose(M), "A": _tidy(A), "mass": _tidy(mass), "inertia": _tidy(inertia)}
        )
        if j.type == "planar":
            links.append(_planar_entry(entry, j, com, warnings, source))
            continue
        if j.mimic is not None:  # q = multiplier q_master + offset (rnea.model.coordinates)
            entry["mimic"] = {"joint": j.mimic[0], "multiplier": j.mimic[1], "offset": j.mimic[2]}
        entry.update(j.limits or {})  # a locked joint's limits go with it: it has no torque
        entry.update(j.dynamics or {})
        links.append(entry)
    chain = all(body[j.parent] == k - 1 for k, j in enumerate(bodies, start=1)) and body[
        tip
    ] == len(bodies)
    # Every merged link (fixed or locked) as a named frame of the body it is merged into.
    frames = []
    for link in X:
        if link in (base, BASE) or urdf.parent_joint[link].name in is_body:
            continue  # a body's own link, or a name that says the base already
        b = body[link]
        frames.append(
            {
                "name": link,
                "parent": names[b] if b else BASE,
                "M": _tidy_pose(lie.inv_se3(frames_of[b]) @ X[link]),
            }
        )

    base_link = None
    if floating:
        # {b} is the base link's own frame: the merged inertia about its COM, and the COM, in
        # {b} (mass zero: a massless base, G = 0, which the model accepts).
        parts = []
        for link in members[0]:
            lk = urdf.links[link]
            R = X[link][:3, :3]
            parts.append((lk.mass, R @ lk.com + X[link][:3, 3], R @ lk.inertia @ R.T))
        mass, com, inertia = lumped_inertia(parts)
        base_link = {
            "name": base,
            "mass": _tidy(mass),
            "inertia": _tidy(inertia),
            "com": _tidy(com),
        }
    # Gravity points along the root's -z; {0} is the base frame (the joints above it at 0).
    R_root_base = np.eye(3)
    root_path = _path(urdf, urdf.root, base)
    assert root_path is not None  # base is below the root
    for link in root_path[1:]:
        R_root_base = R_root_base @ urdf.parent_joint[link].transform(0.0)[:3, :3]
    gravity = R_root_base.T @ np.array(DEFAULT_GRAVITY)
    file = Path(source).name if source else "<urdf>"
    record = {
        "file": str(source) if source else "<urdf>",
        "robot": urdf.name,
        "base": base,
        "tip": tip,
        ("chain" if chain else "tip_path"): path,
    }
    if locked:
        record["locked"] = locked
    if floating:
        record["floating"] = True
    if command:
        record["command"] = command
    shape = f"{base} -> {tip}" if chain else f"a tree on {base}, tip {tip}"
    tip_entry = {"name": tip, "M": _tidy_pose(X[tip])}
    if body[tip] != len(bodies):
        tip_entry["link"] = bodies[body[tip] - 1].child
    friction = sum(1 for e in links if "viscous" in e or "coulomb" in e)
    out = {
        "name": name or urdf.name,
        "description": f"{urdf.name} from {file}: {len(bodies)} "
        f"joint{'s' * (len(bodies) != 1)}, {shape}"
        + (f", {len(locked)} locked" if locked else "")
        + (", floating base" if floating else "")
        + (f", friction from <dynamics> on {friction}" if friction else ""),
        "source": record,
        "gravity": _tidy(gravity),
        "links": links,
        "tip": tip_entry,
    }
    if frames:
        out["frames"] = frames
    if floating:
        out["base"] = "floating"
        out["base_link"] = base_link
    return out, warnings


def _urdf_where(where, d: dict, link: str = "link"):
    """The file's own place for a ``where`` of the description it was imported as
    (``links[3].M`` -> the joint and the link, or MJCF body, it came from), so that no
    message names the internal YAML."""
    import re

    m = re.match(r"^links\[(\d+)\]", where or "")
    if m and int(m.group(1)) < len(d.get("links", ())):
        e = d["links"][int(m.group(1))]
        return f"joint '{e['joint']}' ({link} '{e['name']}')"
    m = re.match(r"^frames\[(\d+)\]", where or "")
    if m and int(m.group(1)) < len(d.get("frames", ())):
        return f"link '{d['frames'][int(m.group(1))]['name']}'"
    if (where or "").startswith("tip"):
        return f"link '{d['tip']['name']}' (the tip)"
    if (where or "").startswith("base_link"):
        return f"link '{d['base_link']['name']}' (the floating base)"
    return where


def model_from_urdf_text(text: str, source: str | None = None, **options) -> Model:
    """A :class:`Model` of a URDF's tree (options as for :func:`import_urdf`), the
    importer's warnings among its own."""
    d, warnings = import_urdf_with_warnings(text, source, **options)
    return imported_model(d, warnings, source)


def imported_model(d: dict, warnings, source, link: str = "link") -> Model:
    """:func:`from_dict` of an imported description, its errors and warnings naming the
    imported file's joints and links (``link``: what the file calls them), not the
    description's ``links[i]``; the importer's ``warnings`` first."""
    try:
        model = from_dict(d, source)
    except RobotError as exc:
        raise RobotError(
            exc.message, exc.source, _urdf_where(exc.where, d, link), params=exc.params
        ) from None

    def located(w: str) -> str:
        head, sep, rest = w.partition(": ")
        place = _urdf_where(head.split(".")[0], d, link) if head.startswith("links[") else None
        return f"{place}: {rest}" if place and sep else w

    # Model is frozen; its warnings are a plain tuple set once, here with the importer's.
    object.__setattr__(
        model, "warnings", tuple(warnings) + tuple(located(w) for w in model.warnings)
    )
    return model


def import_urdf_file(path, **options) -> dict:
    """:func:`import_urdf` on a file, with read errors as one-line :class:`RobotError`."""
    return import_urdf_file_with_warnings(path, **options)[0]


def import_urdf_file_with_warnings(path, **options) -> tuple[dict, list]:
    """:func:`import_urdf_with_warnings` on a file (read errors as one-line RobotError)."""
    from .files import read_text

    source = str(path)
    return import_urdf_with_warnings(read_text(path, source, "URDF"), source, **options)


# ---------------------------------------------------------------------------------------
# Writing


def _clean(x: float, tol: float = 0.0) -> float:
    """The shortest decimal within ``tol`` (at least 2 ulps) of x: no last-bit noise."""
    x = float(x) + 0.0  # no -0.0
    if x == 0.0 or not math.isfinite(x):
        return x
    tol = max(tol, 2 * math.ulp(x))
    for digits in range(1, 17):
        y = float(f"{x:.{digits}g}")
        if abs(y - x) <= tol:
            return y
    return x


def _tidy(a):
    """Floats (or nested lists) for the YAML, without the rounding noise of the transforms.

    Noise is taken as 4 ulps of the array's largest entry: entries below it become 0, and
    each entry is written as the shortest decimal within it (0.13585, not 0.13585000000000003).
    """
    a = np.asarray(a, dtype=float)
    if a.ndim == 0:
        return _clean(a)
    tol = 4 * math.ulp(float(np.abs(a).max()))
    a = np.where(np.abs(a) <= tol, 0.0, a)
    return np.vectorize(lambda x: _clean(x, tol), otypes=[float])(a).tolist()


def _tidy_pose(T):
    """:func:`_tidy` of a 4x4 pose, rotation and translation apart (a translation of 1e17 m
    must not make the rotation's entries, or the last row's 1, look like noise)."""
    T = np.asarray(T, dtype=float)
    R, p = _tidy(T[:3, :3]), _tidy(T[:3, 3])
    return [R[0] + [p[0]], R[1] + [p[1]], R[2] + [p[2]], [0.0, 0.0, 0.0, 1.0]]


def referenced_files(path) -> list[str]:
    """The mesh files the URDF ``path`` names (``<mesh filename>`` relative to its
    directory or ``file://``; ``package://`` ones are the ROS package's, not listed).
    Inputs of a command, like ``path`` itself."""
    import os

    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return []
    here = os.path.dirname(os.path.abspath(path))
    out = []
    for el in root.iter("mesh"):
        f = el.get("filename") or ""
        if f.startswith("file://"):
            f = f[len("file://") :]
        if f and "://" not in f:
            out.append(os.path.join(here, f))
    return list(dict.fromkeys(out))
