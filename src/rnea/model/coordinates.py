"""The user's coordinates of a robot, and their map to the kernel's joints.

The kernel is a tree of n one-degree-of-freedom joints ("kernel joints", ``Model.n``). What a
trajectory row holds are the robot's *coordinates*, ``Model.coordinates``: nq position and nv
velocity numbers of the independent joints, in file order. They differ from the kernel's
joints in two ways:

* a **mimic** joint j follows its master m (``mimic: {joint, multiplier, offset}``):
  q_j = a q_m + b, qd_j = a qd_m, qdd_j = a qdd_m; it has no coordinate of its own. A
  master that is itself a mimic is followed to the independent joint at the end of the
  chain (the multipliers and offsets composed);
* a **ball** joint is 6 kernel joints (three positioning revolutes whose angles come from
  its unit quaternion, at rest, then three zero-angle revolutes about the child's x, y, z
  carrying its angular velocity): 4 position coordinates (qw, qx, qy, qz) and 3 velocity
  coordinates (w_x, w_y, w_z, the child's angular velocity relative to its parent in the
  child frame, as MuJoCo's qvel).

The velocity map is constant: qd_k = P v with P (n, nv) (a 1 for an independent scalar joint
and for each of a ball's velocity joints, the multiplier a for a mimic, 0 for a ball's
positioning joints), and the generalised forces of the coordinates are tau_u = P^T tau_k
(Pinocchio's convention for mimic joints: a master's torque includes its mimics').

A robot with neither mimic nor ball joints has ``trivial`` coordinates: q_k = q, P = I, and
every algorithm runs exactly its kernel code. A floating base's 6 coordinates are not part
of these: they come first in every row as before, and P leaves them alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..errors import RobotError

#: Keys of a link's ``mimic`` mapping.
MIMIC_KEYS = ("joint", "multiplier", "offset")


class Mimic(NamedTuple):
    """Kernel joint ``joint`` follows kernel joint ``master``: q = multiplier q_master +
    offset (indices 0-based; ``master`` as given, possibly a mimic itself)."""

    joint: int
    master: int
    multiplier: float = 1.0
    offset: float = 0.0


class UserJoint(NamedTuple):
    """One independent joint of the coordinates.

    name    the joint's name (a ball: the ball joint's own name)
    kind    "scalar" (revolute, prismatic, helical, and each joint a universal or planar
            joint expands to) or "ball"
    q0, v0  its first column in q (N, nq) and in v (N, nv): 1 and 1 columns for a scalar,
            4 (qw, qx, qy, qz) and 3 (w_x, w_y, w_z) for a ball
    kernel  its kernel joints' 0-based indices: (k,) for a scalar, 6 for a ball
            (the three positioning joints first, then the velocity joints about x, y, z)
    """

    name: str
    kind: str
    q0: int
    v0: int
    kernel: tuple


#: ``Coordinates.balls`` holds the ball joints' :class:`UserJoint` (name, q0, v0, kernel).
Ball = UserJoint


def frozen(a) -> np.ndarray:
    """``a`` as a C-contiguous float64 array that cannot be written (a model's constants)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Coordinates:
    """The coordinates of a robot with n kernel joints (see the module docstring).

    Attributes (read-only arrays):
        n        kernel joints
        nq, nv   position and velocity coordinates (a floating base's not counted)
        names    the independent joints' names, in file order (mimic joints excluded)
        joints   their :class:`UserJoint` (kind, columns, kernel joints), in that order
        trivial  True when there is no mimic and no ball joint: q_k = q, P = I
        P        (n, nv) read-only: qd_k = P v
        balls    the ball joints' :class:`UserJoint`
        mimics   :class:`Mimic` per mimic joint, in kernel order, ``master`` resolved to
                 the independent joint at the end of its chain and the multiplier and
                 offset composed along it
        source   (n,) int, read-only: the column of q each kernel joint's position comes
                 from, -1 for a ball's kernel joints
        vsource  (n,) int, read-only: likewise the column of v
        scale, shift  (n,) read-only: q_k = scale q[source] + shift and qd_k = scale
                 v[vsource] off the balls
        carrier  (nv,) int, read-only: the kernel joint whose velocity each velocity
                 coordinate is (P = 1 there)
    """

    n: int
    nq: int
    nv: int
    names: tuple
    joints: tuple
    trivial: bool
    P: np.ndarray
    balls: tuple = ()
    mimics: tuple = ()
    source: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    scale: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    shift: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    vsource: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    carrier: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    _gather: tuple = field(default=(), repr=False)
    _balls: tuple = field(default=(), repr=False)

    @classmethod
    def identity(cls, n: int, joint_names=None) -> Coordinates:
        """The trivial coordinates of n independent scalar joints (today's robots)."""
        names = tuple(joint_names) if joint_names else tuple(f"j{i + 1}" for i in range(n))
        return cls.build(n, names)

    @classmethod
    def build(
        cls, n: int, joint_names, mimic=(), balls=(), source: str | None = None
    ) -> Coordinates:
        """The coordinates of n kernel joints named ``joint_names``.

        Args:
            n: Kernel joints.
            joint_names: Their names (n).
            mimic: :class:`Mimic` items (or (joint, master, multiplier, offset) tuples),
                kernel indices; a master may be a mimic itself (followed; a cycle is an
                error), not a ball's kernel joint.
            balls: (name, kernel) per ball joint: ``kernel`` its 6 kernel joints'
                indices, the positioning joints first; none may be a mimic.
            source: The robot file, named in errors.

        Returns:
            The coordinates, ``trivial`` when ``mimic`` and ``balls`` are empty.

        Raises:
            RobotError: A cycle of mimics, a mimic of itself or of a ball, an index out
                of range.
        """
        names = tuple(str(x) for x in joint_names)
        if len(names) != n:
            raise RobotError(f"{len(names)} joint names for {n} joints", source)
        direct: dict[int, Mimic] = {}
        for item in mimic:
            m = Mimic(int(item[0]), int(item[1]), float(item[2]), float(item[3]))
            for k in (m.joint, m.master):
                if not 0 <= k < n:
                    raise RobotError(f"mimic: joint index {k} is not 0..{n - 1}", source)
            if m.joint == m.master:
                raise RobotError("a joint cannot mimic itself", source, f"joint '{names[m.joint]}'")
            if m.joint in direct:
                raise RobotError("mimics two joints", source, f"joint '{names[m.joint]}'")
            if not (np.isfinite(m.multiplier) and np.isfinite(m.offset)):
                raise RobotError(
                    "mimic multiplier and offset must be finite",
                    source,
                    f"joint '{names[m.joint]}'",
                )
            direct[m.joint] = m
        ball_of: dict[int, int] = {}
        ball_items = []
        for b, (bname, kernel) in enumerate(balls):
            kernel = tuple(int(k) for k in kernel)
            if len(kernel) != 6 or any(not 0 <= k < n for k in kernel):
                raise RobotError(f"ball joint '{bname}': expected 6 kernel joints 0..{n - 1}")
            for k in kernel:
                if k in direct:
                    raise RobotError(
                        "a ball joint cannot be a mimic", source, f"joint '{names[k]}'"
                    )
                ball_of[k] = b
            ball_items.append((str(bname), kernel))
        # Resolve each chain of mimics iteratively (a chain may be longer than the recursion).
        resolved: dict[int, Mimic] = {}
        for j in sorted(direct):
            walk: list[int] = []
            seen: set[int] = set()
            k = j
            while k in direct and k not in resolved:
                if k in seen:
                    cycle = " -> ".join(names[x] for x in [*walk, k])
                    raise RobotError(
                        f"mimic joints form a cycle ({cycle})", source, f"joint '{names[j]}'"
                    )
                seen.add(k)
                walk.append(k)
                k = direct[k].master
            if k in ball_of:
                raise RobotError(
                    f"mimics '{names[k]}', a joint of the ball joint "
                    f"'{ball_items[ball_of[k]][0]}': a mimic follows a scalar joint",
                    source,
                    f"joint '{names[walk[-1]]}'",
                )
            if k in resolved:  # the rest of the chain is known
                root = resolved[k].master
                mult, off = resolved[k].multiplier, resolved[k].offset
            else:
                root, mult, off = k, 1.0, 0.0
            for x in reversed(walk):  # q_x = m (mult q_root + off) + o
                d = direct[x]
                mult, off = d.multiplier * mult, d.multiplier * off + d.offset
                resolved[x] = Mimic(x, root, mult, off)
        # The independent joints in kernel (file) order; a ball at its first kernel joint.
        joints, q0, v0 = [], 0, 0
        col = {}  # kernel index of an independent scalar joint -> its column
        first_of_ball = {kernel[0]: b for b, (_, kernel) in enumerate(ball_items)}
        for k in range(n):
            if k in resolved:
                continue
            if k in ball_of:
                if k in first_of_ball:
                    bname, kernel = ball_items[first_of_ball[k]]
                    joints.append(UserJoint(bname, "ball", q0, v0, kernel))
                    q0, v0 = q0 + 4, v0 + 3
                continue
            col[k] = (q0, v0)
            joints.append(UserJoint(names[k], "scalar", q0, v0, (k,)))
            q0, v0 = q0 + 1, v0 + 1
        nq, nv = q0, v0
        P = np.zeros((n, nv))
        src = np.full(n, -1, dtype=np.intp)
        vsrc = np.full(n, -1, dtype=np.intp)
        scale = np.ones(n)
        shift = np.zeros(n)
        for k, (qc, vc) in col.items():
            P[k, vc] = 1.0
            src[k], vsrc[k] = qc, vc
        for x, m in resolved.items():
            qc, vc = col[m.master]
            P[x, vc] = m.multiplier
            src[x], vsrc[x], scale[x], shift[x] = qc, vc, m.multiplier, m.offset
        balls_out = tuple(j for j in joints if j.kind == "ball")
        for ball in balls_out:
            for r in range(3):
                P[ball.kernel[3 + r], ball.v0 + r] = 1.0
        carrier = np.empty(nv, dtype=np.intp)  # the kernel joint of each v column (P = 1)
        for uj in joints:
            if uj.kind == "ball":
                carrier[uj.v0 : uj.v0 + 3] = uj.kernel[3:]
            else:
                carrier[uj.v0] = uj.kernel[0]
        # Where each kernel joint's q and v are read (a ball's joints: 0, then overwritten,
        # but its velocity columns for its velocity joints), and the velocities' factors
        # (0 at a ball's positioning joints); None where none is needed.
        qg, vg = np.maximum(src, 0), np.maximum(vsrc, 0)
        vscale = scale.copy()
        for ball in balls_out:
            vg[list(ball.kernel[3:])] = np.arange(ball.v0, ball.v0 + 3)
            vscale[list(ball.kernel[:3])] = 0.0
        for arr in (src, vsrc, carrier, qg, vg):
            arr.setflags(write=False)
        # The balls' quaternion columns, their positioning and velocity joints, and their
        # velocity columns.
        index = [
            np.array([k for b in balls_out for k in part(b)], dtype=np.intp)
            for part in (
                lambda b: range(b.q0, b.q0 + 4),
                lambda b: b.kernel[:3],
                lambda b: b.kernel[3:],
                lambda b: range(b.v0, b.v0 + 3),
            )
        ]
        gather: tuple = (qg, vg, None if (vscale == 1).all() else frozen(vscale))
        gather += (bool((scale != 1).any()), bool((shift != 0).any()))
        return cls(
            n=n,
            nq=nq,
            nv=nv,
            names=tuple(j.name for j in joints),
            joints=tuple(joints),
            trivial=not resolved and not balls_out,
            P=frozen(P),
            balls=balls_out,
            mimics=tuple(resolved[x] for x in sorted(resolved)),
            source=src,
            scale=frozen(scale),
            shift=frozen(shift),
            vsource=vsrc,
            carrier=carrier,
            _gather=gather,
            _balls=tuple(index),
        )

    @property
    def has_mimic(self) -> bool:
        """True when some kernel joint follows another."""
        return bool(self.mimics)

    @property
    def independent(self) -> np.ndarray:
        """(n,) bool: the kernel joints that are a scalar coordinate themselves (neither a
        mimic nor a ball's)."""
        out = np.zeros(self.n, dtype=bool)
        for j in self.joints:
            if j.kind == "scalar":
                out[j.kernel[0]] = True
        return out

    def kernel_rows(self, q, qd=None, qdd=None):
        """The kernel joints' rows of the coordinates' rows.

        Args:
            q: (N, nq) or (nq,) positions (a ball: its unit quaternion qw, qx, qy, qz).
            qd: (N, nv) or (nv,) velocities, or None.
            qdd: (N, nv) or (nv,) accelerations, or None.

        Returns:
            (q_k, qd_k, qdd_k), each (N, n) (or (n,) for one row), None where the input is
            None. qd_k = P qd; qdd_k = P qdd off the balls, and at a ball's velocity joints
            dw less the velocity product the kernel adds (see :mod:`rnea.model.ball`).
            Trivial coordinates return the inputs themselves.
        """
        if self.trivial:
            return q, qd, qdd
        single = np.ndim(q) == 1
        q = np.atleast_2d(np.asarray(q, dtype=np.float64))
        qd = None if qd is None else np.atleast_2d(np.asarray(qd, dtype=np.float64))
        qdd = None if qdd is None else np.atleast_2d(np.asarray(qdd, dtype=np.float64))
        # A gather of columns, then one pass for the multipliers and one for the offsets
        # (BLAS products with a 0/1 map are slower, a pass per mimic column too).
        qg, _, _, scaled, shifted = self._gather
        q_k = np.take(q, qg, axis=-1)
        if scaled:
            q_k *= self.scale
        if shifted:
            q_k += self.shift
        qd_k = None if qd is None else self.kernel_velocities(qd)
        qdd_k = None if qdd is None else self.kernel_accelerations(qd, qdd)
        if self.balls:  # every ball's angles in one pass, its velocity joints at 0
            from . import ball as _ball

            quat, positioning, velocity, _ = self._balls
            angles = _ball.angles(np.take(q, quat, axis=1).reshape(q.shape[0], -1, 4))
            q_k[:, positioning] = angles.reshape(q.shape[0], -1)
            q_k[:, velocity] = 0.0
        if single:
            return tuple(None if x is None else x[0] for x in (q_k, qd_k, qdd_k))
        return q_k, qd_k, qdd_k

    def kernel_velocities(self, v) -> np.ndarray:
        """P v: (N, nv) -> (N, n), the kernel joints' velocities (a ball's positioning joints
        0); for accelerations without the balls' velocity products (see
        :meth:`kernel_rows`)."""
        v = np.asarray(v, dtype=np.float64)
        if self.trivial:
            return v
        _, vg, vscale, _, _ = self._gather
        out = np.take(v, vg, axis=-1)
        if vscale is not None:
            out *= vscale
        return out

    def kernel_accelerations(self, qd, qdd) -> np.ndarray:
        """The kernel joints' accelerations (N, n) of the coordinates' (N, nv) at the
        velocities qd (N, nv) (None: 0): P qdd, less a ball's velocity product at its
        velocity joints (see :mod:`rnea.model.ball`)."""
        out = self.kernel_velocities(qdd)
        if self.balls and qd is not None:
            from . import ball as _ball

            qd = np.asarray(qd, dtype=np.float64)
            _, _, velocity, w_columns = self._balls  # every ball at once
            w = np.take(qd, w_columns, axis=-1).reshape(-1, 3)
            out[..., velocity] -= _ball.velocity_product(w).reshape((*qd.shape[:-1], -1))
        return out

    def user_forces(self, tau_k):
        """The coordinates' generalised forces tau_u = P^T tau_k: (..., n) -> (..., nv)
        (the last axis mapped). Trivial coordinates return ``tau_k`` itself."""
        if self.trivial:
            return tau_k
        tau_k = np.asarray(tau_k, dtype=np.float64)
        out = np.take(tau_k, self.carrier, axis=-1)
        for m in self.mimics:  # the few weighted additions of P^T
            out[..., self.vsource[m.joint]] += m.multiplier * tau_k[..., m.joint]
        return out


def parse_mimic(links: list, joint_names: list, num, source) -> tuple:
    """The links' ``mimic`` keys as :class:`Mimic` items (kernel indices, the master as
    named). An unknown joint is a one-line error with the closest name."""
    import difflib

    index = {name: i for i, name in enumerate(joint_names)}
    out = []
    for i, link in enumerate(links):
        if "mimic" not in link:
            continue
        where = f"links[{i}].mimic"
        raw = link["mimic"]
        if not isinstance(raw, dict) or "joint" not in raw:
            raise RobotError(
                "expected a mapping {joint: <master joint name>, multiplier, offset}", source, where
            )
        for key in raw:
            if key not in MIMIC_KEYS:
                raise RobotError(
                    f"unknown key '{key}'; expected one of: {', '.join(MIMIC_KEYS)}", source, where
                )
        master = raw["joint"]
        if isinstance(master, bool) or not isinstance(master, (str, int, float)):
            raise RobotError(
                f"expected a joint's name, got {type(master).__name__}", source, f"{where}.joint"
            )
        master = str(master)
        if master not in index:
            close = difflib.get_close_matches(master, joint_names, n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise RobotError(f"mimics '{master}': no such joint{hint}", source, f"{where}.joint")
        a = num.scalar(raw.get("multiplier", 1.0), f"{where}.multiplier")
        b = num.scalar(raw.get("offset", 0.0), f"{where}.offset")
        out.append(Mimic(i, index[master], a, b))
    return tuple(out)
