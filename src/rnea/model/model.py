"""The robot model: parsed and validated once, constants precomputed, then immutable.

A :class:`Model` is built from the YAML description (see README, "Robot description") or
directly from arrays. The robot is a kinematic tree: each link i has a parent lambda(i), an
earlier link or the base {0} (by default the previous link, so a list of links is a serial
chain). Everything the kernel needs per row that does not depend on the row (M_{lambda(i),i},
the affine coefficients of T_{i,lambda(i)}(q_i), T_{n+1,t} for the tip link t) is computed
here.

A floating base. ``base: floating`` (default ``fixed``) makes the root link {b}
a free body: its pose T_sb in the world {s} and its body twist V_b = (w_b, v_b) in {b}
are inputs of every row, and inverse dynamics gives the residual wrench on it with the
joint torques. Its inertia is declared at the top level, as a link's is::

    base: floating
    base_link:
      name: pelvis            # optional, default "base"
      mass: 12.0              # kg, with inertia (about the centre of mass, in {b}'s axes:
      inertia: [0.1, 0.2, 0.3]  # 3 principal moments or a 3x3 matrix) and com (default
      com: [0.0, 0.0, 0.05]   # [0, 0, 0]), the centre of mass in {b}, m; or instead
      # G: 6x6                # the spatial inertia in {b} itself (any symmetric PSD G)

{b} is the root link's own frame, not necessarily at its centre of mass. Links with
``parent: base`` (or the base link's name) hang off {b}; every M_i (and tip.M) is a home
pose with {b} = {s}. ``gravity`` is in {s}. A fixed base is {b} = {s} held still: the
description and the model are exactly those of before floating bases.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..errors import RobotError
from . import lie
from .coordinates import Coordinates, parse_mimic
from .coordinates import frozen as _frozen
from .files import MAX_ROBOT_BYTES, xml_root
from .frames import FRAME_KEYS, Frame, frames_to_yaml
from .joints import KIND_KEYS, check_kind, collapsed_links, expand, parse_kind, virtual_links
from .joints import balls as ball_joints
from .loops import LOOP_TOP_KEYS, ClosedLoops, loops_to_yaml, parse_loops


class KernelConstants(NamedTuple):
    """The per-model constants of the recursion (see :mod:`rnea.kernel.reference`); a
    tuple, so that ``*constants`` passes them on in this order."""

    C: np.ndarray
    k: np.ndarray
    A: np.ndarray
    G: np.ndarray
    Ttip: np.ndarray
    parent: np.ndarray
    tip: int


TOP_KEYS = (
    "name",
    "description",
    "gravity",
    "links",
    "tip",
    "parameters",
    "source",
    "base",
    "base_link",
    "frames",
    *LOOP_TOP_KEYS,
    # A Denavit-Hartenberg table in place of links, and its base and tool (rnea.model.dh).
    "dh",
    "mdh",
    "dh_base",
    "dh_tool",
)
#: Keys of the floating base's ``base_link`` mapping.
BASE_LINK_KEYS = ("name", "mass", "inertia", "com", "G")
#: Values of the top-level ``base`` key.
BASE_KINDS = ("fixed", "floating")
LINK_KEYS = (
    "name",
    "joint",
    "parent",
    "M",
    "A",
    "S",
    "G",
    "mass",
    "inertia",
    "armature",
    "viscous",
    "coulomb",
    "coulomb_velocity",
    "effort_limit",
    "velocity_limit",
    "coulomb_pos",
    "coulomb_neg",
    "offset",
    "transmission",
    "position_limit",
    "mimic",
    *KIND_KEYS,
)
#: Joint terms outside the rigid-body recursion, per joint, that are >= 0 (see :class:`Model`).
JOINT_TERM_KEYS = ("armature", "viscous", "coulomb")
#: The asymmetric Coulomb magnitudes (qd > 0, qd < 0), >= 0, in place of ``coulomb``.
ASYMMETRIC_COULOMB_KEYS = ("coulomb_pos", "coulomb_neg")
#: Every friction (and armature) key of a link, in the order the YAML writer gives them.
FRICTION_KEYS = JOINT_TERM_KEYS + ASYMMETRIC_COULOMB_KEYS + ("offset",)
#: Keys of a link's ``transmission`` mapping: joint torque = effort ratio torque_constant,
#: and the rotor's inertia J (kg m^2, on the motor side) reflected as armature ratio^2 J.
TRANSMISSION_KEYS = ("ratio", "torque_constant", "rotor_inertia")
#: Per-joint limits (> 0; absent: none), for ``rnea stats`` (N m or N; rad/s or m/s).
LIMIT_KEYS = ("effort_limit", "velocity_limit")
#: A link's joint position range [lower, upper] (rad or m; absent: none), for ``rnea excite``
#: and the degrees-read-as-radians warning.
POSITION_LIMIT_KEY = "position_limit"
TIP_KEYS = ("M", "name", "link")
#: The name of {0} as a link's parent (so no link may be called so).
BASE = "base"

# Tolerances for the SE(3) checks; a YAML written by hand with 6 significant digits passes.
ROTATION_TOL = 1e-6
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
#: Velocity (rad/s or m/s) over which the Coulomb torque is smoothed: F_c tanh(qd / v_s).
DEFAULT_COULOMB_VELOCITY = 0.01

# Bounds on a robot file, so that any input is refused or loaded in bounded time and memory.
#: Most links (joints) in one robot.
MAX_LINKS = 10_000
#: Deepest nesting of YAML collections (a robot needs 4: links, a link, M, a row of M).
MAX_YAML_DEPTH = 32
#: Most digits of an integer in the YAML (no float is finite beyond 309).
MAX_INTEGER_DIGITS = 320
#: Deepest nesting of brackets or of "- " on one line, found by a scan of the text before
#: libyaml parses it (libyaml recurses, and crashes the process beyond some 10^4 levels).
MAX_TEXT_NESTING = 1000
#: Farthest a link frame (or a frame, a tip, a centre of mass) may be from what it is given
#: in, in metres: no robot is that big, and beyond it a pose's digits swamp the relative
#: transforms the torques are made of (1e12 m already costs 0.01 N m on a UR5).
MAX_REACH = 1e6


@dataclass(frozen=True, eq=False)
class Model:
    """An immutable robot with n joints: a kinematic tree (a serial chain by default).

    Link (and joint) i is numbered in the file's order; its parent lambda(i) comes before it.

    Attributes (SI units; frames as in the seed):
        M        (n, 4, 4)  home pose of {i}, at link i's centre of mass, in {0}
        M_tip    (4, 4)     home pose of the end-effector frame {n+1} in {0}
        A        (n, 6)     joint screw axes (w, v) in {i}, not normalised
        G        (n, 6, 6)  spatial inertias in {i}, rotational block first
        gravity  (3,)       gravitational acceleration in {0}, m/s^2
        parent   (n,) int   lambda(i), 0-based, -1 for the base (default: i - 1, a chain)
        tip_link int        the link {n+1} is attached to, 0-based (default: n - 1)
        children tuple      children[i]: the links whose parent is i, in increasing order
        M_im1_i  (n, 4, 4)  M_{lambda(i),i} = M_{lambda(i)}^-1 M_i ({i} seen from its parent
                            at home; M_{lambda(i)} = 1 for the base)
        T_tip_n  (4, 4)     T_{n+1,t} = M_{n+1}^-1 M_t, t the tip link (constant)
        kinds    tuple      "revolute", "prismatic" or "helical" per joint
        floating bool       a floating base: {b} a free body (default False: fixed, {b} = {0})
        base_G   (6, 6)     the floating base's spatial inertia in {b} (None for a fixed base)
        base_name str       the base link's name ("base" by default)
        nv       int        coordinates of the velocity: n, or n + 6 with a floating base
                            (the base's body twist (w, v) first)
        virtual  (n,) bool  True for a massless link a ball, universal or planar joint
                            expands into (not a body of the robot; see rnea.model.joints)
        expansions tuple    those joints, :class:`rnea.model.joints.Expansion` each

    Joint terms added to the rigid-body torque, per joint (n,), all >= 0 but the offset,
    default 0 (see :func:`rnea.friction_torques`):
        armature          reflected rotor inertia: armature_i qdd_i (kg m^2 or kg)
        viscous           viscous friction: viscous_i qd_i (N m s/rad or N s/m)
        coulomb           symmetric Coulomb friction F_c,i tanh(qd_i / coulomb_velocity_i)
                          (N m or N), as given (0 on a joint given coulomb_pos/neg)
        coulomb_pos       the Coulomb magnitude for qd_i >= 0 (default: coulomb)
        coulomb_neg       the Coulomb magnitude for qd_i < 0 (default: coulomb): the
                          friction is (coulomb_pos if qd >= 0 else coulomb_neg) tanh(qd / v_s)
        offset            a constant torque (N m or N), any sign
        coulomb_velocity  the smoothing velocity v_s > 0 (rad/s or m/s, default 0.01):
                          sign(qd) would make forward dynamics discontinuous at qd = 0

    The measured effort of a joint, per joint (n,), finite and non-zero, default 1
    (see :func:`rnea.effort_scale`): joint torque = effort ratio torque_constant.
        transmission_ratio  the reduction ratio (motor turns per joint turn; a sign for a
                            motor turning the other way)
        torque_constant     N m per unit of effort (A for a current), on the motor side

    Limits per joint (n,), > 0, ``inf`` where there is none (the default); not used by the
    dynamics, only checked by ``rnea stats``:
        effort_limit      largest |torque| (N m) or |force| (N) the actuator gives
        velocity_limit    largest |qd| (rad/s or m/s)
    and the position range, (n, 2) rows [lower, upper] (rad or m), lower <= upper, both
    finite, or [-inf, inf] where there is none (the default); the default q limits of
    ``rnea excite`` and a sign of degrees read as radians:
        position_limit

    Named frames fixed to the links (the URDF links merged by fixed joints, ...); a load
    or the tip may name one:
        frames   tuple  :class:`rnea.Frame` (name, parent, M) each: parent the link's
                        0-based index (-1 the base), M (4, 4) the frame's constant pose in
                        the parent's frame {parent}

    Closed loops (the YAML's ``loops``, ``independent``, ``actuated``; None for a tree):
        loops    :class:`rnea.model.loops.ClosedLoops`, the loop constraints and the
                 independent, dependent and actuated joints (:mod:`rnea.model.loops`);
                 :func:`rnea.closed_loop_torques` solves the mechanism
    """

    M: np.ndarray
    A: np.ndarray
    G: np.ndarray
    M_tip: np.ndarray
    gravity: np.ndarray
    name: str = "robot"
    description: str = ""
    link_names: tuple = ()
    joint_names: tuple = ()
    source: str | None = None
    warnings: tuple = ()
    # None, the default of these: __post_init__ fills it in (zeros, ones, the chain's
    # parents...); the annotation is the filled-in type.
    armature: np.ndarray = None  # type: ignore[assignment]
    viscous: np.ndarray = None  # type: ignore[assignment]
    coulomb: np.ndarray = None  # type: ignore[assignment]
    coulomb_velocity: np.ndarray = None  # type: ignore[assignment]
    coulomb_pos: np.ndarray = None  # type: ignore[assignment]
    coulomb_neg: np.ndarray = None  # type: ignore[assignment]
    offset: np.ndarray = None  # type: ignore[assignment]
    transmission_ratio: np.ndarray = None  # type: ignore[assignment]
    torque_constant: np.ndarray = None  # type: ignore[assignment]
    parent: np.ndarray = None  # type: ignore[assignment]
    tip_link: int = None  # type: ignore[assignment]
    floating: bool = False
    base_G: np.ndarray | None = None
    base_name: str = BASE
    effort_limit: np.ndarray = None  # type: ignore[assignment]
    velocity_limit: np.ndarray = None  # type: ignore[assignment]
    frames: tuple = ()
    position_limit: np.ndarray = None  # type: ignore[assignment]
    # Mimic joints, rnea.model.coordinates.Mimic items (kernel indices), and the
    # coordinates (None: built from mimic; trivial without mimic and ball joints).
    mimic: tuple = ()
    coordinates: Coordinates = None  # type: ignore[assignment]
    # Closed loops (rnea.model.loops.ClosedLoops), None for a tree.
    loops: ClosedLoops | None = None
    # The ball, universal and planar joints, rnea.model.joints.Expansion items: each one's
    # kernel joints (its virtual links first, then its own link).
    expansions: tuple = ()
    # Derived constants, filled in by __post_init__.
    children: tuple = field(init=False, repr=False)
    M_im1_i: np.ndarray = field(init=False, repr=False)
    T_tip_n: np.ndarray = field(init=False, repr=False)
    kinds: tuple = field(init=False)
    virtual: np.ndarray = field(init=False, repr=False)
    kernel_constants: KernelConstants = field(init=False, repr=False)

    def __post_init__(self):
        set_ = object.__setattr__
        M = _frozen(self.M)
        n = M.shape[0]
        set_(self, "M", M)
        set_(self, "A", _frozen(self.A))
        set_(self, "G", _frozen(self.G))
        set_(self, "M_tip", _frozen(self.M_tip))
        set_(self, "gravity", _frozen(self.gravity))
        if not self.link_names:
            set_(self, "link_names", tuple(f"link{i + 1}" for i in range(n)))
        if not self.joint_names:
            set_(self, "joint_names", tuple(f"j{i + 1}" for i in range(n)))
        set_(self, "mimic", tuple(self.mimic))
        set_(self, "expansions", tuple(self.expansions))
        set_(self, "virtual", virtual_links(n, self.expansions))
        if self.coordinates is None:
            balls = ball_joints(self.expansions)
            coords = Coordinates.build(n, self.joint_names, self.mimic, balls, self.source)
            set_(self, "coordinates", coords)
        elif self.coordinates.n != n:
            raise RobotError(
                f"coordinates of {self.coordinates.n} kernel joints for {n} joints", self.source
            )
        set_(
            self,
            "frames",
            checked_frames(self.frames, n, self.link_names, self.base_name, self.source),
        )
        parent, tip_link = _tree(self.parent, self.tip_link, n, self.source)
        set_(self, "parent", parent)
        set_(self, "tip_link", tip_link)
        children = [[] for _ in range(n)]
        for i in range(n):
            if parent[i] >= 0:
                children[parent[i]].append(i)
        set_(self, "children", tuple(tuple(c) for c in children))
        M_im1_i = np.empty((n, 4, 4))
        for i in range(n):
            # A chain takes exactly the products it always took: inv(M_{i-1}) M_i.
            M_im1_i[i] = lie.inv_se3(np.eye(4) if parent[i] < 0 else M[parent[i]]) @ M[i]
        T_tip_n = lie.inv_se3(self.M_tip) @ M[tip_link]
        C = np.empty((n, 4, 12))
        k = np.empty(n)
        kinds = []
        for i in range(n):
            k[i], E = lie.exp_twist_coefficients(self.A[i])
            Minv = lie.inv_se3(M_im1_i[i])
            for t in range(4):
                C[i, t] = (E[t] @ Minv).reshape(12)
            w, v = self.A[i, :3], self.A[i, 3:]
            if k[i] == 0.0:
                kinds.append("prismatic")
            elif abs(w @ v) <= 1e-12 * k[i] * max(k[i], np.linalg.norm(v)):
                kinds.append("revolute")
            else:
                kinds.append("helical")
        set_(self, "M_im1_i", _frozen(M_im1_i))
        set_(self, "T_tip_n", _frozen(T_tip_n))
        set_(self, "kinds", tuple(kinds))
        for key in (*FRICTION_KEYS, "coulomb_velocity", "transmission_ratio", "torque_constant"):
            value = getattr(self, key)
            if value is None and key in ASYMMETRIC_COULOMB_KEYS:
                value = self.coulomb  # a symmetric joint: both magnitudes are coulomb
            default = (
                DEFAULT_COULOMB_VELOCITY
                if key == "coulomb_velocity"
                else 1.0
                if key in ("transmission_ratio", "torque_constant")
                else 0.0
            )
            value = (
                np.full(n, default)
                if value is None
                else np.broadcast_to(np.asarray(value, dtype=np.float64), (n,))
            )
            bound = {
                "coulomb_velocity": "> 0",
                "offset": "finite",
                "transmission_ratio": "non-zero",
                "torque_constant": "non-zero",
            }.get(key, ">= 0")
            good = {"> 0": value > 0, ">= 0": value >= 0, "finite": True, "non-zero": value != 0}[
                bound
            ]
            if not (np.isfinite(value).all() and np.all(good)):
                raise RobotError(
                    f"{key} must be finite{'' if bound == 'finite' else ' and '}"
                    f"{'' if bound == 'finite' else bound} per joint, got "
                    f"{value.tolist()}",
                    self.source,
                )
            set_(self, key, _frozen(value))
        both = (self.coulomb != 0) & (
            (self.coulomb_pos != self.coulomb) | (self.coulomb_neg != self.coulomb)
        )
        if both.any():
            i = int(np.flatnonzero(both)[0])
            raise RobotError(
                f"joint {i + 1}: give coulomb (symmetric) or coulomb_pos and coulomb_neg, not both",
                self.source,
            )
        for key in LIMIT_KEYS:
            value = getattr(self, key)
            value = (
                np.full(n, np.inf)
                if value is None
                else np.broadcast_to(np.asarray(value, dtype=np.float64), (n,))
            )
            if np.isnan(value).any() or (value <= 0).any():
                raise RobotError(
                    f"{key} must be > 0 (inf: no limit) per joint, got {value.tolist()}",
                    self.source,
                )
            set_(self, key, _frozen(value))
        set_(self, "position_limit", _position_limits(self.position_limit, n, self.source))
        set_(self, "floating", bool(self.floating))
        if self.floating:
            if self.base_G is None:
                raise RobotError(
                    "a floating base needs its inertia (base_G, 6x6 in {b})", self.source
                )
            Gb = np.asarray(self.base_G, dtype=np.float64)
            if (
                Gb.shape != (6, 6)
                or not np.isfinite(Gb).all()
                or np.abs(Gb - Gb.T).max() > 1e-9 * max(1.0, np.abs(Gb).max())
            ):
                raise RobotError(
                    f"base_G must be a finite symmetric 6x6 matrix, got shape {Gb.shape}",
                    self.source,
                )
            set_(self, "base_G", _frozen(Gb))
        elif self.base_G is not None:
            raise RobotError("base_G is given but the base is fixed (floating=False)", self.source)
        if self.loops is not None and (self.floating or not self.coordinates.trivial):
            what = "a floating base" if self.floating else "mimic or ball joints"
            raise RobotError(f"closed loops on a robot with {what} are not supported", self.source)
        set_(
            self,
            "kernel_constants",
            KernelConstants(
                _frozen(C),
                _frozen(k),
                self.A,
                self.G,
                _frozen(T_tip_n[:3].reshape(12)),
                self.parent,
                self.tip_link,
            ),
        )

    def __repr__(self) -> str:
        """One line: name, joints and their kinds (R revolute, P prismatic, H helical),
        mass; e.g. ``Model('ur5', 6 joints RRRRRR, 18.6 kg)``."""
        letters = "".join({"revolute": "R", "prismatic": "P"}.get(k, "H") for k in self.kinds)
        n = self.n
        joints = f"{n} joint{'s' if n != 1 else ''}" + (f" {letters}" if letters else "")
        base = "floating base + " if self.floating else ""
        return f"Model({self.name!r}, {base}{joints}, {self.total_mass():.4g} kg)"

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.M.shape[0]

    @property
    def nv(self) -> int:
        """Velocity coordinates: n, or n + 6 with a floating base (its body twist first)."""
        return self.n + 6 if self.floating else self.n

    @property
    def is_chain(self) -> bool:
        """True when every link's parent is the previous one (and the tip on the last)."""
        return (
            bool((self.parent == np.arange(-1, self.n - 1)).all()) and self.tip_link == self.n - 1
        )

    @property
    def vdot0(self) -> np.ndarray:
        """The base acceleration (0, -gravity): gravity entered as a fictitious acceleration."""
        return np.concatenate([np.zeros(3), -self.gravity])

    @property
    def has_joint_terms(self) -> bool:
        """True when any joint has armature, viscous or Coulomb friction, or an offset."""
        return any(getattr(self, key).any() for key in FRICTION_KEYS)

    @property
    def has_asymmetric_friction(self) -> bool:
        """True when a joint's Coulomb friction differs between qd > 0 and qd < 0."""
        return bool((self.coulomb_pos != self.coulomb_neg).any())

    @property
    def joint_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(armature, viscous, coulomb, vscale) as the kernels take them: coulomb the
        (3, n) rows (coulomb_pos, coulomb_neg, offset), vscale the coulomb_velocity."""
        return (
            self.armature,
            self.viscous,
            _frozen(np.stack([self.coulomb_pos, self.coulomb_neg, self.offset])),
            self.coulomb_velocity,
        )

    @property
    def has_position_limits(self) -> bool:
        """True when any joint has a position range (``position_limit``)."""
        return bool(np.isfinite(self.position_limit).any())

    @property
    def has_limits(self) -> bool:
        """True when any joint has a finite effort or velocity limit."""
        return bool(np.isfinite(self.effort_limit).any() or np.isfinite(self.velocity_limit).any())

    def total_mass(self) -> float:
        """The links' masses, and the floating base's."""
        Gb = self.base_G
        base = np.trace(Gb[3:, 3:]) / 3.0 if self.floating and Gb is not None else 0.0
        return float(base + sum(np.trace(self.G[i, 3:, 3:]) / 3.0 for i in range(self.n)))

    def to_dict(self) -> dict:
        """The YAML description of this model (M, A, G form), loadable by :func:`from_dict`."""
        links = []
        for i in range(self.n):
            links.append(
                {
                    "name": self.link_names[i],
                    "joint": self.joint_names[i],
                    "M": self.M[i].tolist(),
                    "A": self.A[i].tolist(),
                    "G": self.G[i].tolist(),
                }
            )
            if self.parent[i] != i - 1:  # only where it is not the default
                links[-1]["parent"] = (
                    BASE if self.parent[i] < 0 else self.link_names[self.parent[i]]
                )
            links[-1].update(joint_terms_entry(self, i))
            for key in LIMIT_KEYS:
                if np.isfinite(getattr(self, key)[i]):
                    links[-1][key] = float(getattr(self, key)[i])
            if np.isfinite(self.position_limit[i]).all():
                links[-1][POSITION_LIMIT_KEY] = self.position_limit[i].tolist()
        for m in self.mimic:
            links[m[0]]["mimic"] = {
                "joint": self.joint_names[m[1]],
                "multiplier": float(m[2]),
                "offset": float(m[3]),
            }
        links = collapsed_links(self, links)
        tip = {"M": self.M_tip.tolist()}
        if self.tip_link != self.n - 1:
            tip["link"] = self.link_names[self.tip_link]
        out = {
            "name": self.name,
            "description": self.description,
            "gravity": self.gravity.tolist(),
            "links": links,
            "tip": tip,
        }
        if self.floating and self.base_G is not None:
            out["base"] = "floating"
            out["base_link"] = {"name": self.base_name, "G": self.base_G.tolist()}
        if self.frames:
            out["frames"] = frames_to_yaml(self)
        if self.loops is not None:
            out.update(loops_to_yaml(self))
        return out


def joint_terms_entry(model: Model, i: int) -> dict:
    """Link i's friction, armature and transmission keys of the YAML description, those
    that are not the defaults: ``coulomb`` for a symmetric joint, ``coulomb_pos`` and
    ``coulomb_neg`` for an asymmetric one."""
    out: dict = {}
    pos, neg = float(model.coulomb_pos[i]), float(model.coulomb_neg[i])
    values = {"armature": model.armature[i], "viscous": model.viscous[i]}
    if pos == neg:
        values["coulomb"] = pos
    else:
        values.update(coulomb_pos=pos, coulomb_neg=neg)
    values["offset"] = model.offset[i]
    for key, value in values.items():
        if value:
            out[key] = float(value)
    if (pos or neg) and model.coulomb_velocity[i] != DEFAULT_COULOMB_VELOCITY:
        out["coulomb_velocity"] = float(model.coulomb_velocity[i])
    ratio, kt = float(model.transmission_ratio[i]), float(model.torque_constant[i])
    if ratio != 1.0 or kt != 1.0:
        out["transmission"] = {"ratio": ratio, "torque_constant": kt}
    return out


def _position_limits(value, n: int, source) -> np.ndarray:
    """The (n, 2) position ranges, frozen: each row [lower, upper] finite with lower <=
    upper, or [-inf, inf] (no limit); None: no limit on any joint."""
    if value is None:
        out = np.tile([-np.inf, np.inf], (n, 1))
    else:
        out = np.array(value, dtype=np.float64)
        if out.shape != (n, 2):
            raise RobotError(
                f"position_limit must be {n} rows [lower, upper], got shape {out.shape}", source
            )
    finite = np.isfinite(out).all(axis=1)
    none = (out[:, 0] == -np.inf) & (out[:, 1] == np.inf)
    bad = np.flatnonzero(~(none | (finite & (out[:, 0] <= out[:, 1]))))
    if bad.size:
        i = int(bad[0])
        raise RobotError(
            f"joint {i + 1}: position_limit must be [lower, upper], finite with "
            f"lower <= upper (or [-inf, inf]: no limit), got {out[i].tolist()}",
            source,
        )
    return _frozen(out)


def _tree(parent, tip_link, n: int, source):
    """(parent (n,) int32 frozen, tip_link int), checked: -1 <= parent[i] < i (parents
    before their children, so no cycle) and 0 <= tip_link < n. Defaults: the chain."""
    if parent is None:
        p = np.arange(-1, n - 1, dtype=np.int32)
    else:
        raw = np.asarray(parent)
        if raw.shape != (n,) or not (
            np.issubdtype(raw.dtype, np.integer)
            or (np.isfinite(raw).all() and (raw == np.round(raw)).all())
        ):
            raise RobotError(
                f"parent must be {n} integers (-1 for the base), got {raw.tolist()}", source
            )
        p = raw.astype(np.int32)
        bad = np.flatnonzero((p < -1) | (p >= np.arange(n)))
        if bad.size:
            i = int(bad[0])
            raise RobotError(
                f"parent[{i}] = {int(p[i])}: a link's parent must be -1 (the base) "
                f"or an earlier link, 0..{i - 1}",
                source,
            )
    if tip_link is None:
        t = n - 1
    else:
        if isinstance(tip_link, bool) or int(tip_link) != tip_link or not 0 <= tip_link < n:
            raise RobotError(f"tip_link must be a link index 0..{n - 1}, got {tip_link!r}", source)
        t = int(tip_link)
    p = np.ascontiguousarray(p)
    p.setflags(write=False)
    return p, t


def _parents(links: list, names: list, source, base_name: str = BASE) -> list:
    """Each link's parent index (-1 for the base) from its ``parent`` key, by default the
    previous link; a name not of an earlier link is a one-line error naming the place."""
    index = {name: i for i, name in enumerate(names)}
    out = []
    for i, link in enumerate(links):
        if "parent" not in link:
            out.append(i - 1)
            continue
        where = f"links[{i}].parent"
        name = _name(link["parent"], source, where)
        if name in (BASE, base_name):
            out.append(-1)
            continue
        j = index.get(name)
        if j is None:
            close = difflib.get_close_matches(name, [*names[:i], BASE], n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise RobotError(
                f"unknown parent link '{name}'{hint}; a parent is '{BASE}' or the "
                "name of an earlier link",
                source,
                where,
            )
        if j == i:
            raise RobotError(f"link '{name}' is its own parent (a cycle)", source, where)
        if j > i:
            # Follow the later link's parents: coming back here is a cycle.
            path, k, seen = [name], j, {j}
            while k > i:
                if "parent" in links[k]:
                    up = str(links[k]["parent"])
                    k = -1 if up == BASE else index.get(up, -1)
                else:
                    k -= 1
                    up = names[k] if k >= 0 else BASE
                if k in seen:
                    break  # a cycle among later links: reported where it is entered
                seen.add(k)
                path.append(up)
            what = (
                f"a cycle ({' -> '.join([names[i], *path])})"
                if k == i
                else f"'{name}' is links[{j}], after this link"
            )
            raise RobotError(
                f"{what}: a link's parent must come before it in the file", source, where
            )
        out.append(j)
    return out


# ---------------------------------------------------------------------------------------
# Parsing the YAML description


def _suggest(key: str, allowed) -> str:
    lower = {a.lower(): a for a in allowed}  # 'm' for 'M', 'Gravity' for 'gravity'
    close = difflib.get_close_matches(key.lower(), list(lower), n=1, cutoff=0.5)
    hint = f" (did you mean '{lower[close[0]]}'?)" if close else ""
    return f"unknown key '{key}'{hint}; expected one of: {', '.join(allowed)}"


def _check_keys(d: dict, allowed, where: str, source):
    for key in d:
        if key not in allowed:
            raise RobotError(_suggest(str(key), allowed), source, where or "top level")


class _Numbers:
    """Turns YAML values into float arrays, naming the field on failure.

    ``parameters`` is the mapping of named values a description may declare; a string field
    is evaluated as an arithmetic expression over them by :mod:`rnea.model.expressions` when that
    module is present.
    """

    def __init__(self, source, parameters=None):
        self.source = source
        self.parameters = parameters or {}

    def scalar(self, x, where: str) -> float:
        if isinstance(x, bool) or x is None:
            raise RobotError(f"expected a number, got {x!r}", self.source, where)
        if isinstance(x, int):
            # float() of an int beyond 1.8e308 raises OverflowError.
            value = float(x) if abs(x) < 2**1024 else math.inf
        elif isinstance(x, float):
            value = x
        elif isinstance(x, str):
            value = self._expression(x, where)
        else:
            raise RobotError(f"expected a number, got {type(x).__name__}", self.source, where)
        if not math.isfinite(value):
            raise RobotError(f"expected a finite number, got {x!r}", self.source, where)
        return value

    def _expression(self, text: str, where: str) -> float:
        try:
            from .expressions import evaluate
        except ImportError:  # pragma: no cover - expressions ship with the package
            raise RobotError(f"expected a number, got '{text}'", self.source, where) from None
        return evaluate(text, self.parameters, self.source, where)

    def array(self, x, shape: tuple, where: str) -> np.ndarray:
        def walk(value, dims, path):
            if not dims:
                return self.scalar(value, path)
            if not isinstance(value, (list, tuple)):
                raise RobotError(
                    f"expected a list of {dims[0]}, got {type(value).__name__}", self.source, path
                )
            if len(value) != dims[0]:
                raise RobotError(f"expected {dims[0]} entries, got {len(value)}", self.source, path)
            return [walk(v, dims[1:], f"{path}[{j}]") for j, v in enumerate(value)]

        return np.array(walk(x, shape, where), dtype=np.float64)


def check_se3(T: np.ndarray, source, where: str, origin: str = "the base"):
    """Raise unless T is a rigid transform (orthonormal R with det +1, last row 0 0 0 1)
    whose translation is at most :data:`MAX_REACH` from ``origin``, the frame it is in."""
    last = np.abs(T[3] - [0.0, 0.0, 0.0, 1.0]).max()
    if last > 0.0:
        raise RobotError(f"last row must be [0, 0, 0, 1], is {T[3].tolist()}", source, where)
    R = T[:3, :3]
    err = np.abs(R.T @ R - np.eye(3)).max()
    if err > ROTATION_TOL:
        raise RobotError(
            f"rotation part is not orthonormal (R^T R differs from I by {err:.3g}, "
            f"tolerance {ROTATION_TOL:g})",
            source,
            where,
        )
    det = np.linalg.det(R)
    if det < 0:
        raise RobotError(
            f"rotation part has determinant {det:.6g}: a reflection, not a rotation", source, where
        )
    check_reach(T[:3, 3], source, where, "its pose is", origin)


def check_reach(p, source, where: str, what: str, origin: str):
    """Raise if the point ``p`` (m) is farther than :data:`MAX_REACH` from ``origin``."""
    far = float(np.linalg.norm(p))
    if far > MAX_REACH:
        raise RobotError(
            f"{what} {far:.3g} m from {origin}: at most {MAX_REACH:g} m is "
            "taken (no robot is that big; beyond it the torques lose digits)",
            source,
            where,
        )


def _rigid_body_warnings(G: np.ndarray, where: str, warnings: list):
    """Warn about a symmetric PSD G that no rigid body has in a frame at its centre of mass."""
    tol = 1e-9 * max(1.0, np.abs(G).max())
    m = np.trace(G[3:, 3:]) / 3.0
    if np.abs(G[3:, 3:] - m * np.eye(3)).max() > tol:
        warnings.append(
            f"{where}: the lower-right block is not mass times the identity "
            "(no rigid body has this G)"
        )
    elif np.abs(G[:3, 3:]).max() > tol:
        warnings.append(
            f"{where}: the off-diagonal blocks are not zero: the frame is not at "
            "the centre of mass, as the description expects"
        )
    a, b, c = np.linalg.eigvalsh(G[:3, :3])
    if a + b < c * (1 - 1e-9):
        warnings.append(
            f"{where}: principal moments {a:.4g}, {b:.4g}, {c:.4g} break the "
            "triangle inequality (no rigid body has them)"
        )


def _inertia(
    link: dict, i: int, num: _Numbers, warnings: list, where: str | None = None, at_com: bool = True
) -> np.ndarray:
    """G from a link's G, or mass and inertia. ``at_com`` False (the floating base): a G
    off the centre of mass is expected, and no warning."""
    where = where or f"links[{i}]"
    has_G = "G" in link
    has_mass = "mass" in link or "inertia" in link
    if has_G and has_mass:
        raise RobotError("give either G or mass with inertia, not both", num.source, where)
    if not has_G and not has_mass:
        raise RobotError("missing inertia: give G (6x6) or mass with inertia", num.source, where)
    if has_G:
        G = num.array(link["G"], (6, 6), f"{where}.G")
        asym = np.abs(G - G.T).max()
        if asym > 1e-9 * max(1.0, np.abs(G).max()):
            raise RobotError(
                f"G is not symmetric (largest |G - G^T| is {asym:.3g})", num.source, f"{where}.G"
            )
        low = np.linalg.eigvalsh(G).min()
        if low < -1e-9 * max(1.0, np.abs(G).max()):
            raise RobotError(
                f"G is not positive semi-definite (smallest eigenvalue {low:.3g})",
                num.source,
                f"{where}.G",
            )
        if G[3, 3] > 0:  # the off-diagonal block is m [c]x: |c| from its Frobenius norm
            check_reach(
                np.linalg.norm(G[:3, 3:]) / (np.sqrt(2.0) * G[3, 3]),
                num.source,
                f"{where}.G",
                "its centre of mass is",
                "its link frame",
            )
        if at_com:
            _rigid_body_warnings(G, f"{where}.G", warnings)
        return G
    if "mass" not in link:
        raise RobotError("inertia given without mass", num.source, where)
    mass = num.scalar(link["mass"], f"{where}.mass")
    if mass < 0:
        raise RobotError(f"mass must be >= 0, is {mass:g}", num.source, f"{where}.mass")
    raw = link.get("inertia", [0.0, 0.0, 0.0])
    if (
        isinstance(raw, (list, tuple))
        and len(raw) == 3
        and not any(isinstance(r, (list, tuple)) for r in raw)
    ):
        I = np.diag(num.array(raw, (3,), f"{where}.inertia"))
    else:
        I = num.array(raw, (3, 3), f"{where}.inertia")
    if np.abs(I - I.T).max() > 1e-9 * max(1.0, np.abs(I).max()):
        raise RobotError("inertia is not symmetric", num.source, f"{where}.inertia")
    eig = np.linalg.eigvalsh(I)
    if eig.min() < -1e-12 * max(1.0, eig.max()):
        raise RobotError(
            f"inertia is not positive semi-definite (smallest principal moment {eig.min():.3g})",
            num.source,
            f"{where}.inertia",
        )
    a, b, c = eig
    if a + b < c * (1 - 1e-9):
        warnings.append(
            f"{where}.inertia: principal moments {a:.4g}, {b:.4g}, {c:.4g} break the "
            "triangle inequality (no rigid body has them)"
        )
    return lie.spatial_inertia(mass, I)


def _name(x, source, where: str) -> str:
    """A name or description: text (a number is taken as its text), not a list or mapping."""
    if isinstance(x, bool) or not isinstance(x, (str, int, float)):
        raise RobotError(f"expected a string, got {type(x).__name__}", source, where)
    return str(x)


def _floating_base(d: dict, num: _Numbers, warnings: list, source):
    """(floating, base_G, base_name) from the top-level ``base`` and ``base_link`` keys."""
    kind = d.get("base", "fixed")
    if not isinstance(kind, str) or kind not in BASE_KINDS:
        raise RobotError(f"expected one of {', '.join(BASE_KINDS)}, got {kind!r}", source, "base")
    link = d.get("base_link")
    if kind == "fixed":
        if link is not None:
            raise RobotError(
                "base_link is given but the base is fixed: add 'base: floating'",
                source,
                "base_link",
            )
        return False, None, BASE
    if not isinstance(link, dict):
        raise RobotError(
            "a floating base needs base_link: a mapping with mass and inertia "
            "(and com), or G (6x6 in {b})",
            source,
            "base_link",
        )
    _check_keys(link, BASE_LINK_KEYS, "base_link", source)
    name = _name(link.get("name", BASE), source, "base_link.name")
    if "G" in link and "com" in link:
        raise RobotError(
            "give com with mass and inertia, not with G (G is already in {b})", source, "base_link"
        )
    Gc = _inertia(link, -1, num, warnings, "base_link", at_com=False)  # G: any, in {b}
    if "com" in link:
        com = num.array(link["com"], (3,), "base_link.com")
        T_cb = np.eye(4)
        T_cb[:3, 3] = -com  # {b} seen from the centre-of-mass frame (parallel axes)
        Ad = lie.adjoint(T_cb)
        return True, Ad.T @ Gc @ Ad, name
    return True, Gc, name


def from_dict(d, source: str | None = None) -> Model:
    """Build a :class:`Model` from a parsed YAML description.

    Args:
        d: The description as a dict (the keys of a robot YAML file).
        source: The file it came from, named in error messages.

    Returns:
        The validated, immutable robot model.

    Raises:
        RobotError: A key is missing, unknown or holds an invalid value.
    """
    if not isinstance(d, dict):
        raise RobotError("expected a mapping with a 'links' list at the top level", source)
    _check_keys(d, TOP_KEYS, "", source)
    params = d.get("parameters") or {}
    if not isinstance(params, dict):
        raise RobotError("expected a mapping of name: value", source, "parameters")
    if params:
        from .expressions import evaluate_parameters

        params = evaluate_parameters(params, source)
    num = _Numbers(source, params)
    if any(key in d for key in ("dh", "mdh", "dh_base", "dh_tool")):
        from .dh import from_table  # the table's rows become links, then this again

        return from_table(d, num, from_dict, check_se3)
    gravity = num.array(d.get("gravity", list(DEFAULT_GRAVITY)), (3,), "gravity")
    warnings: list[str] = []
    floating, base_G, base_name = _floating_base(d, num, warnings, source)
    links = d.get("links")
    if links is None:
        raise RobotError("missing 'links': a list of links from the base outward", source)
    if not isinstance(links, list) or not links:
        raise RobotError("expected a non-empty list of links", source, "links")
    if len(links) > MAX_LINKS:
        raise RobotError(f"{len(links)} links: at most {MAX_LINKS} are allowed", source, "links")
    n = len(links)
    M = np.empty((n, 4, 4))
    A = np.empty((n, 6))
    G = np.empty((n, 6, 6))
    terms: dict[str, Any] = {key: np.zeros(n) for key in FRICTION_KEYS}
    terms["coulomb_velocity"] = np.full(n, DEFAULT_COULOMB_VELOCITY)
    terms["transmission_ratio"] = np.ones(n)
    terms["torque_constant"] = np.ones(n)
    limits: dict[str, Any] = {key: np.full(n, np.inf) for key in LIMIT_KEYS}
    position_limit = np.tile([-np.inf, np.inf], (n, 1))
    names, joints = [], []
    kinds: list = []  # per link: None, or (kind, center, axes) of a joint that expands
    for i, link in enumerate(links):
        where = f"links[{i}]"
        if not isinstance(link, dict):
            raise RobotError("expected a mapping with M, A or S, and G or mass", source, where)
        _check_keys(link, LINK_KEYS, where, source)
        names.append(_name(link.get("name", f"link{i + 1}"), source, f"{where}.name"))
        joints.append(_name(link.get("joint", f"j{i + 1}"), source, f"{where}.joint"))
        if "M" not in link:
            raise RobotError("missing M (4x4 home pose of the link frame in {0})", source, where)
        M[i] = num.array(link["M"], (4, 4), f"{where}.M")
        check_se3(M[i], source, f"{where}.M")
        kind, center, axes = parse_kind(link, where, num, source)
        kinds.append(None if center is None else (kind, center, axes))
        if center is not None:  # ball, universal, planar: expanded below
            A[i] = 0.0
            G[i] = _inertia(link, i, num, warnings)
            continue
        if ("A" in link) == ("S" in link):
            raise RobotError(
                "give exactly one of A (screw in {i}) or S (screw in {0})", source, where
            )
        if "A" in link:
            A[i] = num.array(link["A"], (6,), f"{where}.A")
            key = "A"
        else:
            S = num.array(link["S"], (6,), f"{where}.S")
            A[i] = lie.adjoint(lie.inv_se3(M[i])) @ S
            key = "S"
        if not np.any(A[i]):
            raise RobotError("the screw axis is zero", source, f"{where}.{key}")
        check_kind(kind, A[i], source, f"{where}.type")
        G[i] = _inertia(link, i, num, warnings)
        _joint_terms(link, i, terms, num, source)
        for key, values in limits.items():
            if key in link:
                values[i] = num.scalar(link[key], f"{where}.{key}")
                if not values[i] > 0:
                    raise RobotError(
                        f"{key} must be > 0 (leave it out for no limit), is {values[i]:g}",
                        source,
                        f"{where}.{key}",
                    )
        if POSITION_LIMIT_KEY in link:
            at = f"{where}.{POSITION_LIMIT_KEY}"
            raw = link[POSITION_LIMIT_KEY]
            if not isinstance(raw, (list, tuple)) or len(raw) != 2:
                raise RobotError(
                    "expected [lower, upper] (rad or m; leave it out for no limit)", source, at
                )
            lo, hi = position_limit[i] = num.array(raw, (2,), at)
            if lo > hi:
                raise RobotError(
                    f"lower {lo:g} is above upper {hi:g}: expected [lower, upper]", source, at
                )
    for reserved in {BASE, base_name}:
        if reserved in names:
            i = names.index(reserved)
            raise RobotError(
                f"a link may not be called '{reserved}': it names the base as a parent",
                source,
                f"links[{i}].name",
            )
    for label, seq in (("link name", names), ("joint name", joints)):
        first_at: dict[str, int] = {}  # a dict, not a scan of the list: linear in n
        for again, x in enumerate(seq):
            first = first_at.setdefault(x, again)
            if first != again:
                raise RobotError(
                    f"duplicate {label} {x!r} (also links[{first}])",
                    source,
                    f"links[{again}].{'name' if label == 'link name' else 'joint'}",
                )
    parent = _parents(links, names, source, base_name)
    mimic = parse_mimic(links, joints, num, source)
    tip_link, tip_at = n - 1, None  # tip_at: {n+1}'s pose in {0} when a frame gives it
    frames = parse_frames(d.get("frames"), names, base_name, num, source)
    tip = d.get("tip")
    if tip is not None:
        if isinstance(tip, dict):
            _check_keys(tip, TIP_KEYS, "tip", source)
        if not isinstance(tip, dict) or not ("M" in tip or "link" in tip):
            raise RobotError(
                "expected a mapping with M (4x4) and/or link (a link's name)", source, "tip"
            )
        if "link" in tip:
            name = _name(tip["link"], source, "tip.link")
            frame = next((f for f in frames if f[0] == name and f[1] >= 0), None)
            if frame is not None:  # a named frame: on its link, {n+1} there by default
                tip_link, tip_at = frame[1], M[frame[1]] @ frame[2]
            elif name not in names:
                close = difflib.get_close_matches(name, names, n=1, cutoff=0.5)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise RobotError(f"unknown link '{name}'{hint}", source, "tip.link")
            else:
                tip_link = names.index(name)
    M_tip = M[tip_link] if tip_at is None else tip_at  # without M, {n+1} is the tip link's frame
    if tip is not None and "M" in tip:
        M_tip = num.array(tip["M"], (4, 4), "tip.M")
        check_se3(M_tip, source, "tip.M")
    # Ball, universal and planar joints into kernel joints (virtual links before each).
    ex = expand(kinds, M, A, G, terms, limits, position_limit, names, joints, parent, mimic,
                frames, tip_link, source)  # fmt: skip
    M, A, G, terms = ex.M, ex.A, ex.G, ex.terms
    limits, position_limit = ex.limits, ex.position_limit
    names, joints, parent, mimic, frames, tip_link = (
        ex.names, ex.joints, ex.parent, ex.mimic, ex.frames, ex.tip_link
    )  # fmt: skip
    robot_name = d.get("name")
    if robot_name is None and source:
        robot_name = Path(source).stem
    robot_name = _name(robot_name, source, "name") if robot_name is not None else None
    description = _name(d.get("description") or "", source, "description")
    return Model(
        M=M,
        A=A,
        G=G,
        M_tip=M_tip,
        gravity=gravity,
        name=str(robot_name or "robot"),
        **terms,
        **limits,
        position_limit=position_limit,
        description=description,
        link_names=tuple(names),
        joint_names=tuple(joints),
        source=source,
        warnings=tuple(warnings),
        parent=np.array(parent, dtype=np.int32),
        tip_link=tip_link,
        floating=floating,
        base_G=base_G,
        base_name=base_name,
        frames=frames,
        mimic=mimic,
        loops=parse_loops(d, names, joints, parent, frames, num, source),
        expansions=ex.expansions,
    )


def _joint_terms(link: dict, i: int, terms: dict, num, source):
    """Link i's friction, armature and transmission keys into ``terms`` (arrays (n,) by
    Model field), checked: >= 0 (the offset any sign, coulomb_velocity > 0), ``coulomb``
    or ``coulomb_pos``/``coulomb_neg`` but not both; the rotor inertia added to the
    armature as ratio^2 rotor_inertia."""
    where = f"links[{i}]"
    for key in (*FRICTION_KEYS, "coulomb_velocity"):
        if key in link:
            value = terms[key][i] = num.scalar(link[key], f"{where}.{key}")
            bound = "> 0" if key == "coulomb_velocity" else ">= 0"
            ok = value > 0 if key == "coulomb_velocity" else value >= 0 or key == "offset"
            if not ok:
                raise RobotError(f"{key} must be {bound}, is {value:g}", source, f"{where}.{key}")
    asymmetric = [key for key in ASYMMETRIC_COULOMB_KEYS if key in link]
    if asymmetric and "coulomb" in link:
        raise RobotError(
            f"give coulomb (the same both ways) or coulomb_pos and coulomb_neg "
            f"(qd > 0, qd < 0), not both: {asymmetric[0]} with coulomb",
            source,
            f"{where}.{asymmetric[0]}",
        )
    if not asymmetric:  # a symmetric joint: both magnitudes are coulomb
        terms["coulomb_pos"][i] = terms["coulomb_neg"][i] = terms["coulomb"][i]
    tr = link.get("transmission")
    if tr is None:
        return
    if not isinstance(tr, dict):
        raise RobotError(
            "expected a mapping with ratio and/or torque_constant (and rotor_inertia)",
            source,
            f"{where}.transmission",
        )
    _check_keys(tr, TRANSMISSION_KEYS, f"{where}.transmission", source)
    if not tr:
        raise RobotError("expected ratio and/or torque_constant", source, f"{where}.transmission")
    for key, field_ in (("ratio", "transmission_ratio"), ("torque_constant", "torque_constant")):
        if key in tr:
            value = terms[field_][i] = num.scalar(tr[key], f"{where}.transmission.{key}")
            if value == 0:
                raise RobotError(
                    f"{key} must be non-zero (negative for a motor turning the other way)",
                    source,
                    f"{where}.transmission.{key}",
                )
    if "rotor_inertia" in tr:
        J = num.scalar(tr["rotor_inertia"], f"{where}.transmission.rotor_inertia")
        if not J >= 0:
            raise RobotError(
                f"rotor_inertia must be >= 0, is {J:g}",
                source,
                f"{where}.transmission.rotor_inertia",
            )
        terms["armature"][i] += terms["transmission_ratio"][i] ** 2 * J


def strict_safe_loader():
    """yaml.SafeLoader that refuses duplicate keys (PyYAML silently keeps the last one) and
    integers of more than MAX_INTEGER_DIGITS digits (int() of 5000 digits raises ValueError)."""
    import yaml

    # libyaml's parser when PyYAML has it: a tenth of the time of the pure-Python one.
    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if not isinstance(key, str):
                    continue  # not a key of the schema; from_dict names it
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key '{key}'", key_node.start_mark
                    )
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

        def construct_yaml_int(self, node):
            if sum(c.isalnum() for c in node.value) > MAX_INTEGER_DIGITS:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"an integer of more than {MAX_INTEGER_DIGITS} digits",
                    node.start_mark,
                )
            return super().construct_yaml_int(node)

    Loader.add_constructor("tag:yaml.org,2002:int", Loader.construct_yaml_int)
    return Loader


def _first_alias_line(text: str, loader) -> int | None:
    """The line (1-based) of the first alias (*name) in ``text``."""
    import yaml

    events = loader(text)
    try:
        while events.check_event():
            event = events.get_event()
            if isinstance(event, yaml.AliasEvent) and event.start_mark is not None:
                return event.start_mark.line + 1
    finally:
        events.dispose()
    return None


def _check_nodes(root, text: str, loader, source):
    """Refuse aliases and deep nesting before anything is built from the node graph.

    An alias shares a node, so a few hundred bytes of nested aliases expand to billions of
    values (or to nesting deeper than Python's recursion) as soon as a field is read; a
    robot file has no use for them. The walk is iterative and visits each node once.
    """
    from collections import deque

    import yaml

    seen = set()
    queue = deque([(root, 1)])
    while queue:  # breadth first: an alias is met before the nesting it builds
        node, depth = queue.popleft()
        if id(node) in seen:
            line = _first_alias_line(text, loader)
            raise RobotError(
                "YAML aliases (*name) are not allowed in a robot file; write the value out",
                source,
                f"line {line}" if line else None,
            )
        seen.add(id(node))
        if isinstance(node, yaml.ScalarNode):
            continue
        if depth > MAX_YAML_DEPTH:
            mark = node.start_mark
            raise RobotError(
                f"nested more than {MAX_YAML_DEPTH} levels deep",
                source,
                f"line {mark.line + 1}, column {mark.column + 1}",
            )
        children = (
            node.value
            if isinstance(node, yaml.SequenceNode)
            else [x for pair in node.value for x in pair]
        )
        queue.extend((child, depth + 1) for child in children)


_INDICATOR_RUN = re.compile(rf"(?:[-?:][ \t]+){{{MAX_TEXT_NESTING},}}")


def _check_text_nesting(text: str, source):
    """Refuse nesting libyaml could not take, in one linear pass over the text. Brackets in
    quotes and comments count too: only an absurd file has a thousand of them open."""
    raw = np.frombuffer(text.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    depth = np.cumsum(
        np.isin(raw, (ord("["), ord("{"))).astype(np.int32) - np.isin(raw, (ord("]"), ord("}")))
    )
    over = np.flatnonzero(depth > MAX_TEXT_NESTING)
    at = None
    if over.size:
        at = text.encode("utf-8", "surrogatepass")[: int(over[0])].count(b"\n")
    else:
        m = _INDICATOR_RUN.search(text)
        if m:
            at = text.count("\n", 0, m.start())
    if at is not None:
        raise RobotError(
            f"nested more than {MAX_TEXT_NESTING} levels deep", source, f"line {at + 1}"
        )


def _check_link_count(root, source):
    """Refuse too many links before the values are built (most of the time of a load)."""
    import yaml

    if isinstance(root, yaml.MappingNode):
        for key, value in root.value:
            if (
                isinstance(key, yaml.ScalarNode)
                and key.value == "links"
                and isinstance(value, yaml.SequenceNode)
                and len(value.value) > MAX_LINKS
            ):
                raise RobotError(
                    f"{len(value.value)} links: at most {MAX_LINKS} are allowed", source, "links"
                )


def load_yaml_data(text: str, source: str | None = None):
    """The parsed YAML of a robot file, after its bounds (see MAX_ROBOT_BYTES and the rest);
    every problem a one-line :class:`RobotError` naming the line."""
    import yaml

    if len(text) > MAX_ROBOT_BYTES:
        raise RobotError(f"the robot file is larger than {MAX_ROBOT_BYTES // 2**20} MiB", source)
    root = xml_root(text)
    if root is not None:  # sniffed by its root element, whatever the file's name
        kind = {
            "robot": "a URDF, read from a file named *.urdf",
            "mujoco": "an MJCF model, read from a file named *.xml",
        }.get(root, "expected a URDF (<robot>) or an MJCF model (<mujoco>)")
        raise RobotError(
            f"an XML file with root element <{root}>, not a YAML description: {kind}", source
        )
    _check_text_nesting(text, source)
    Loader = strict_safe_loader()
    try:
        loader = Loader(text)
        try:
            root = loader.get_single_node()
            if root is None:
                return None
            if "&" in text or "*" in text:  # else no alias can be there: skip the walk
                _check_nodes(root, text, Loader, source)
            _check_link_count(root, source)
            return loader.construct_document(root)
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else None
        problem = getattr(exc, "problem", None) or str(exc)
        if "could not determine a constructor" in str(exc):
            problem = "YAML tags that construct Python objects are not allowed"
        context, cmark = getattr(exc, "context", None), getattr(exc, "context_mark", None)
        if context and cmark and mark and cmark.line != mark.line:
            # An unclosed quote or bracket is reported where the file ends; say where it began.
            problem += f" ({context} at line {cmark.line + 1}, column {cmark.column + 1})"
        raise RobotError(f"not valid YAML: {problem}", source, where) from None


def parse_yaml(text: str, source: str | None = None) -> Model:
    """Parse YAML text into a :class:`Model` (PyYAML's safe loader; duplicate keys, aliases
    and the sizes beyond the bounds above refused). XML text is refused naming its root
    element (:func:`rnea.load_robot` reads a URDF or an MJCF model by its root element).

    Args:
        text: A robot description in YAML.
        source: The file it came from, named in error messages.

    Returns:
        The validated, immutable robot model.

    Raises:
        RobotError: The text is not YAML, not a valid description, or XML."""
    return from_dict(load_yaml_data(text, source), source)


# Named frames (rnea.model.frames): read and checked here, beside the links' checks.
def checked_frames(frames, n: int, link_names, base_name: str, source) -> tuple:
    """``frames`` (Frame or (name, parent, M) items) as a tuple of :class:`Frame`, each M
    a read-only float array; bad parents, poses or names are one-line errors."""
    out: list[Frame] = []
    seen = set(link_names) | {base_name, "base"}
    for k, item in enumerate(frames or ()):
        name, parent, M = item
        where = f"frames[{k}]"
        name = str(name)
        if name in seen:
            what = "a link's or the base's" if name not in {f.name for f in out} else "another"
            raise RobotError(f"frame name '{name}' is already {what} name", source, where)
        seen.add(name)
        if isinstance(parent, bool) or int(parent) != parent or not -1 <= parent < n:
            raise RobotError(
                f"parent must be a link index -1..{n - 1}, got {parent!r}", source, where
            )
        M = np.array(M, dtype=np.float64)
        if M.shape != (4, 4) or not np.isfinite(M).all():
            raise RobotError("M must be a finite 4x4 pose", source, f"{where}.M")
        check_se3(M, source, f"{where}.M", "the link it is fixed to")
        M.setflags(write=False)
        out.append(Frame(name, int(parent), M))
    return tuple(out)


def parse_frames(raw, names, base_name: str, num, source) -> tuple:
    """The YAML ``frames`` list as (name, parent index, M) triples (checked further by
    :func:`checked_frames`)."""
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise RobotError("expected a list of {name, parent, M}", source, "frames")
    index = {name: i for i, name in enumerate(names)}
    out: list[tuple] = []
    for k, entry in enumerate(raw):
        where = f"frames[{k}]"
        if not isinstance(entry, dict) or "name" not in entry or "M" not in entry:
            raise RobotError("expected a mapping with name, parent and M", source, where)
        _check_keys(entry, FRAME_KEYS, where, source)
        if "parent" in entry and "link" in entry:
            raise RobotError(
                "give the link it is fixed to once: parent or link (the same key)",
                source,
                f"{where}.link",
            )
        key = "link" if "link" in entry else "parent"
        parent = _name(entry.get(key, "base"), source, f"{where}.{key}")
        M = num.array(entry["M"], (4, 4), f"{where}.M")
        earlier = next((f for f in out if f[0] == parent), None)
        if parent in ("base", base_name):
            p = -1
        elif parent in index:
            p = index[parent]
        elif earlier is not None:  # on an earlier frame: on its link, M composed
            p, M = earlier[1], earlier[2] @ M
        else:
            known = [*names, *(f[0] for f in out)]
            close = difflib.get_close_matches(parent, known, n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise RobotError(
                f"unknown parent link '{parent}'{hint} (a link's name, base, or an "
                "earlier frame's name)",
                source,
                f"{where}.{key}",
            )
        out.append((_name(entry["name"], source, f"{where}.name"), p, M))
    return tuple(out)
