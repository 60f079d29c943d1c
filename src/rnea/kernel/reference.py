"""The recursive Newton–Euler algorithm as the book writes it: the reference of rnea.

Everything rnea computes (torques, dumps, and the quantities derived from them) is this
recursion, per trajectory row, in the formulation of Modern Robotics (Lynch and Park 2017,
section 8.3.2; spatial_v2's ``ID.m`` is the same algorithm) on a kinematic tree: link i's
parent lambda(i) < i, 0 the base; a chain when lambda(i) = i - 1.

:func:`forward_pass`, i = 1 .. n (parents first):

    T_{i,lambda(i)} = exp(-[A_i] q_i) M_{lambda(i),i}^-1
    V_i    = Ad_{T_{i,lambda(i)}} V_{lambda(i)} + A_i qd_i
    Vdot_i = Ad_{T_{i,lambda(i)}} Vdot_{lambda(i)} + ad_{V_i} A_i qd_i + A_i qdd_i

with V_0 = 0 and Vdot_0 = (0, -gravity) (gravity enters as an acceleration of the base).

:func:`backward_pass`, i = n .. 1 (children first):

    F_i   = sum over the children c of i of Ad_{T_{c,i}}^T F_c
            + [i is the tip link t] Ad_{T_{n+1,t}}^T F_tip
            - Ad_{T_{0,i}}^T Fext_i
            + G_i Vdot_i - ad_{V_i}^T (G_i V_i)
    tau_i = F_i^T A_i

Frames and conventions: {i} is link i's frame (at its centre of mass for a model built from
masses, though any frame serves), M_i its home pose in {0}, A_i its joint screw and G_i its
spatial inertia, both in {i}; twists are (w, v), angular first; wrenches (m, f), moment
first. F_tip is the wrench the end effector applies TO the environment, in {n+1}, and
T_{n+1,t} = M_{n+1}^-1 M_t a constant; Fext_i is a load acting ON link i, a wrench (m, f)
in {0} about the origin of {0} (so it lowers the torque F_tip would raise), brought into
{i} by the pose T_{i,0} = T_{i,lambda(i)} T_{lambda(i),0}, composed only when there are
loads. The operators are :mod:`rnea.kernel.spatial`'s.

A floating base (``Gb``, the base's spatial inertia in {b}, any symmetric 6x6) is slot 0,
moving: per row its pose T_sb (x, y, z and a unit quaternion qw, qx, qy, qz), body twist
V_b = (w_b, v_b) and its component-wise derivative give (:func:`base_state`)

    V_0 = V_b,   Vdot_0 = (dw_b, dv_b - R_sb^T g),   T_{0,s} = T_{b,s}

and after the links :func:`base_step`

    F_b = sum over the root links c of Ad_{T_{c,b}}^T F_c - Ad_{T_{s,b}}^T Fext_b
          + G_b Vdot_0 - ad_{V_0}^T (G_b V_0)

the residual wrench (m, f) on {b} in {b}: what would have to act on the base for the motion
(zero for a free body under the given loads). The mass matrix and forward dynamics take the
n + 6 coordinates (V_b, qd), the base first.

Rows are vectorised by numpy: every quantity is an array over the rows (N, 6) or (N, 12),
one per link (a list indexed by slot: 0 the base, i = j + 1 for joint j of the code). The
passes use + - * only, so they also run on object arrays (:mod:`rnea.explain.symbolic`
runs them on polynomials, with its own sin and cos).

The compiled core (:mod:`rnea.kernel.core`) computes the same equations in C++ (lanes of
rows side by side, its own order of operations); it equals this reference to 1e-13 relative
(max |core - reference| / max(1, max |reference|) per quantity), not bit for bit. The
bit-for-bit guarantees are the core's own: across instruction sets, thread counts, lane
positions and batch splits. M(q) and forward dynamics are the composite-rigid-body and
articulated-body algorithms (:mod:`rnea.kernel.crba`, :mod:`rnea.kernel.aba`).

Constants (:attr:`rnea.model.Model.kernel_constants`, a
:class:`rnea.model.model.KernelConstants`):
    C       (n, 4, 12)  T_{i,lambda(i)} = C[j,0] + sin(k_j q_j) C[j,1] + cos(k_j q_j) C[j,2]
                        + q_j C[j,3] as [R | p] row-major (12 numbers)
    k       (n,)        |w_i| of the joint screw (0 for a prismatic joint)
    A       (n, 6)      joint screws in {i}
    G       (n, 6, 6)   spatial inertias in {i}
    Ttip    (12,)       T_{n+1,t} as [R | p]
    parent  (n,) int32  lambda of joint j, 0-based, -1 the base (parent[j] < j)
    tip     int         t, the link {n+1} is attached to, 0-based
and for a floating base Gb (6, 6) (:attr:`Model.base_G`).
"""

from math import tanh
from typing import NamedTuple

import numpy as np

from . import spatial

#: The compiled core's rows side by side (its SIMD lanes): the tests split batches around it.
LANES = 72

SINCOS_LIMIT = spatial.SINCOS_LIMIT


class Plan(NamedTuple):
    """A model's tree for the passes (:func:`plan`)."""

    parent: list  # lambda(j) per joint j, 0-based, -1 the base
    tip: int  # the tip link t, 0-based
    com: list  # per link: G_i = diag(I, m 1), the short inertia products
    Gb: np.ndarray | None  # the base's inertia in {b}: None for a fixed base
    base_com: bool  # Gb = diag(I, m 1)


def plan(G, parent=None, tip=None, Gb=None) -> Plan:
    """The :class:`Plan` of a model: parent (None: a chain), tip (None: the last link), the
    links whose inertia is at their centre of mass (:func:`rnea.kernel.spatial.is_com_inertia`)
    and a floating base's inertia Gb (6, 6) in {b} (None: a fixed base)."""
    n = G.shape[0]
    par = list(range(-1, n - 1)) if parent is None else [int(x) for x in parent]
    tip = n - 1 if tip is None else int(tip)
    com = [spatial.is_com_inertia(G[j]) for j in range(n)]
    base_com = Gb is not None and spatial.is_com_inertia(Gb)
    return Plan(par, tip, com, Gb, base_com)


class Base(NamedTuple):
    """The per-row inputs of a floating base to the drivers: pose (N, 7) of {b} in {s} as
    (x, y, z, qw, qx, qy, qz); twist (N, 6), the body twist (w_b, v_b) in {b}; dtwist (N, 6)
    its component-wise time derivative (unused by forward dynamics); g (3,) gravity in {s}."""

    pose: np.ndarray
    twist: np.ndarray
    dtwist: np.ndarray
    g: np.ndarray


def base_state(pose, twist, dtwist, g):
    """(V_0, Vdot_0, T_{b,s}) of a floating base's rows: pose (N, 7), twist and dtwist
    (N, 6), gravity g (3,) in {s}: V_0 = V_b, Vdot_0 = (dw_b, dv_b - R_sb^T g)."""
    X0 = spatial.base_transform(np.asarray(pose))
    Rt_g = spatial.rotate(X0, np.asarray(g))  # R_sb^T g: X0's rotation is R_sb^T
    Vdot0 = np.concatenate([dtwist[..., :3], dtwist[..., 3:] - Rt_g], axis=-1)
    return np.asarray(twist), Vdot0, X0


def _column(x, j):
    """Column j of rows x (N, n) as (N, 1), to scale a screw (6,) per row."""
    return x[:, j, None]


def forward_pass(C, k, A, parent, q, qd, qdd, V0, Vdot0, sincos=None):
    """The forward pass: (T, V, Vdot), lists by slot (0 the base: None, V0, Vdot0; slot
    i = j + 1 for joint j) of T_{i,lambda(i)} (N, 12), V_i (N, 6) and Vdot_i (N, 6) in {i}.

    q, qd, qdd (N, n); V0, Vdot0 (N or 1, 6) the base's twist and acceleration in {0}
    (gravity included). ``sincos(j, q_j)``: (sin(k_j q_j), cos(k_j q_j)) for joint j
    (default :func:`rnea.kernel.spatial.sincos`).
    """
    n = q.shape[1]
    if sincos is None:
        sincos = lambda j, qj: spatial.sincos(k[j] * qj)  # noqa: E731
    T, V, Vdot = [None] * (n + 1), [V0] + [None] * n, [Vdot0] + [None] * n
    for i in range(1, n + 1):
        j, p = i - 1, parent[i - 1] + 1
        s, c = sincos(j, q[:, j])
        A_i, qd_i, qdd_i = A[j], _column(qd, j), _column(qdd, j)
        T[i] = spatial.joint_transform(C[j], s, c, q[:, j])  # exp(-[A_i] q_i) M_{p,i}^-1
        V[i] = spatial.adjoint(T[i], V[p]) + A_i * qd_i  # Ad_{T_{i,p}} V_p + A_i qd_i
        Vdot[i] = spatial.adjoint(T[i], Vdot[p]) + spatial.ad(V[i], A_i) * qd_i + A_i * qdd_i
    return T, V, Vdot


def link_poses(T, parent, X0=None):
    """T_{i,0} (N, 12) by slot (slot 0: X0 = T_{b,s} of a floating base, or None): each
    link's pose composed along the tree, T_{i,0} = T_{i,lambda(i)} T_{lambda(i),0}."""
    X = [X0] + [None] * (len(T) - 1)
    for i in range(1, len(T)):
        p = parent[i - 1] + 1
        X[i] = T[i] if p == 0 and X0 is None else spatial.compose(T[i], X[p])
    return X


def _add(acc, F):
    """acc + F, where acc None is nothing yet (a link's first wrench is taken as it is)."""
    return F if acc is None else acc + F


def backward_pass(A, G, pl, T, V, Vdot, Ttip, Ftip, Fext=None, X=None, step=None):
    """The backward pass: (F, tau), F the list by slot of F_i (N, 6) in {i} (slot 0: the
    root links' wrenches on a floating base, still without the base's own terms, or None),
    tau (N, n) the joint torques.

    T, V, Vdot from :func:`forward_pass`; Ttip (12,) T_{n+1,t}; Ftip (N or 1, 6) in {n+1};
    Fext None or a list by slot of loads (N or 1, 6) in {0} with X the link poses T_{i,0}
    (:func:`link_poses`; slot 0 a floating base's). ``step(i)``: called after link i.
    """
    n = len(T) - 1
    floating = pl.Gb is not None
    F = [None] * (n + 1)  # the accumulators, then F_i
    if Fext is not None:
        for i in range(0 if floating else 1, n + 1):
            F[i] = -spatial.adjoint_inverse_transpose(X[i], Fext[i])  # -Ad_{T_{0,i}}^T Fext_i
    F[pl.tip + 1] = _add(F[pl.tip + 1], spatial.adjoint_transpose(Ttip, Ftip))
    tau = [None] * n
    for i in range(n, 0, -1):
        j, p = i - 1, pl.parent[i - 1] + 1
        G_i, com = G[j], pl.com[j]
        GV_i = spatial.inertia_times(G_i, V[i], com)  # G_i V_i
        GVdot_i = spatial.inertia_times(G_i, Vdot[i], com)  # G_i Vdot_i
        F[i] = _add(F[i], GVdot_i) - spatial.ad_transpose(V[i], GV_i)  # + G Vdot - ad_V^T G V
        tau[j] = spatial.dot(F[i], A[j])  # tau_i = F_i^T A_i
        if p or floating:  # the parent's sum gains Ad_{T_{i,p}}^T F_i
            F[p] = _add(F[p], spatial.adjoint_transpose(T[i], F[i]))
        if step is not None:
            step(i)
    return F, tau


def base_step(pl, V0, Vdot0, F0):
    """F_b (N, 6) = F0 (the root links' and the load's wrenches, or None) + G_b Vdot_0 -
    ad_{V_0}^T (G_b V_0): the residual wrench on a floating base, in {b}."""
    Gb, com = pl.Gb, pl.base_com
    GV_b, GVdot_b = spatial.inertia_times(Gb, V0, com), spatial.inertia_times(Gb, Vdot0, com)
    return _add(F0, GVdot_b) - spatial.ad_transpose(V0, GV_b)


def newton_euler(C, k, A, G, pl, Ttip, q, qd, qdd, vdot0, ftip, fext=None, base=None):
    """The recursion on rows q, qd, qdd (N, n): (tau (N, nv), T, V, Vdot, F), the last four
    lists by slot as :func:`forward_pass` and :func:`backward_pass` give them (slot 0 the
    floating base's T_{b,s}, V_b, Vdot_0, F_b; else None, V_0, Vdot_0, None).

    vdot0 (6,) = (0, -gravity), ftip (1 or N, 6), fext None or (1 or N, n, 6) ((n + 1) on a
    floating base, the base's first); ``base`` a :class:`Base` on a floating base (its g
    replaces vdot0).
    """
    N, n = q.shape
    floating = pl.Gb is not None
    if floating:
        V0, Vdot0, X0 = base_state(base.pose, base.twist, base.dtwist, base.g)
    else:
        V0, Vdot0, X0 = np.zeros((N, 6)), np.broadcast_to(vdot0, (N, 6)), None
    T, V, Vdot = forward_pass(C, k, A, pl.parent, q, qd, qdd, V0, Vdot0)
    T[0] = X0
    X = Fe = None
    if fext is not None:
        X = link_poses(T, pl.parent, X0)
        o = 1 if floating else 0
        Fe = [fext[:, 0] if floating else None] + [fext[:, j + o] for j in range(n)]
    F, tau = backward_pass(A, G, pl, T, V, Vdot, Ttip, ftip, Fe, X)
    tau = np.stack(tau, axis=1) if n else np.empty((N, 0))
    if floating:
        F[0] = base_step(pl, V0, Vdot0, F[0])
        tau = np.concatenate([F[0], tau], axis=1)
    return tau, T, V, Vdot, F


def newton_euler_row(
    C, k, A, G, Ttip, parent, tip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, fext=None
):
    """One row of the recursion on a fixed base. q, qd, qdd, tau: (n,); T: (n, 12); V, Vd,
    F: (n, 6); parent (n,) and tip as in :func:`plan` (None: a chain); fext None or (n, 6).
    Any dtype numpy holds (object for sympy)."""
    one = lambda x: np.asarray(x)[None]  # noqa: E731
    out = newton_euler(
        C,
        k,
        A,
        G,
        plan(G, parent, tip),
        Ttip,
        one(q),
        one(qd),
        one(qdd),
        np.asarray(vdot0),
        one(ftip),
        None if fext is None else one(fext),
    )
    tau[:] = out[0][0]
    for dest, slots in zip((T, V, Vd, F), out[1:]):
        for i in range(1, len(slots)):
            dest[i - 1] = slots[i][0]


def newton_euler_span(
    C, k, A, G, Ttip, parent, tip, q, qd, qdd, vdot0, ftip, fext, tau, T, V, Vd, F, dump, lo,
    hi, Gb=None, base=None,
):  # fmt: skip
    """Rows lo..hi-1 of the recursion, written into the kernel's output layout.

    q, qd, qdd (N, n); ftip (1, 6) for all rows or (N, 6); fext None (no loads) or
    (1 or N, n, 6). tau (N, n). With ``dump``, T (n, 12, N) and V, Vd, F (n, 6, N) get rows
    lo..hi-1 (T as [R | p] row-major, one contiguous column per link and entry); without it
    they are ignored.

    A floating base: Gb (6, 6) its inertia in {b} and ``base`` a :class:`Base` (vdot0 is
    then unused: gravity is base.g); fext (1 or N, n + 1, 6), row 0 the base's load; tau
    (N, 6 + n) gets the base's residual wrench (m, f) in {b} then the joint torques; the
    dumps have n + 1 links, 0 the base (T_{b,s}, V_b, Vdot_0, F_b).
    """
    if hi <= lo:
        return

    def rows(x):
        return x if x is None or x.shape[0] == 1 else x[lo:hi]

    b = (
        None
        if base is None
        else Base(base.pose[lo:hi], base.twist[lo:hi], base.dtwist[lo:hi], base.g)
    )
    out = newton_euler(
        C,
        k,
        A,
        G,
        plan(G, parent, tip, Gb),
        Ttip,
        q[lo:hi],
        qd[lo:hi],
        qdd[lo:hi],
        vdot0,
        rows(ftip),
        rows(fext),
        b,
    )
    tau[lo:hi] = out[0]
    if dump:
        first = 0 if Gb is not None else 1
        for dest, slots in zip((T, V, Vd, F), out[1:]):
            for j, x in enumerate(slots[first:]):
                dest[j, :, lo:hi] = np.broadcast_to(x, (hi - lo, x.shape[-1])).T


# ---------------------------------------------------------------------------------------
# The joint terms, outside the recursion: armature, viscous, coulomb, vscale (n,), coulomb
# either (n,) (symmetric) or (3, n): the rows coulomb_pos, coulomb_neg, offset
# (Model.joint_terms).


def coulomb_rows(coulomb):
    """(coulomb_pos, coulomb_neg, offset) of a kernel's ``coulomb`` argument: the rows of a
    (3, n) array, or (coulomb, coulomb, 0) for a symmetric (n,) one."""
    c = np.asarray(coulomb, dtype=np.float64)
    if c.ndim == 2:
        return c[0], c[1], c[2]
    return c, c, np.zeros_like(c)


def joint_friction(viscous, coulomb_pos, coulomb_neg, offset, vscale, qd):
    """viscous qd + (coulomb_pos if qd >= 0 else coulomb_neg) tanh(qd / vscale) + offset:
    on scalars or numpy arrays (broadcast).

    On a scalar qd, libm's tanh (math.tanh), which the compiled core calls too: numpy's
    tanh is its own SIMD code and differs from libm's in the last bit.

    tanh instead of sign(qd) keeps forward dynamics Lipschitz in qd, so that an ODE solver
    can pass through qd = 0; the Coulomb torque is 76 % of F_c at qd = vscale, 99.5 % at 3x.
    The two magnitudes meet at qd = 0, where the torque is the offset from either side (its
    slope jumps from coulomb_neg / vscale to coulomb_pos / vscale there).
    """
    if isinstance(qd, float):  # numpy's float64 included
        return (
            viscous * qd + (coulomb_pos if qd >= 0.0 else coulomb_neg) * tanh(qd / vscale) + offset
        )
    qd = np.asarray(qd, dtype=np.float64)
    # Terms that are zero on every joint are left out (most robots have viscous friction
    # alone): adding an exact zero changes no value, and tanh is the costly part.
    out = viscous * qd
    if np.any(coulomb_pos) or np.any(coulomb_neg):
        out = out + np.where(qd >= 0.0, coulomb_pos, coulomb_neg) * np.tanh(qd / vscale)
    if np.any(offset):
        out = out + offset
    return out


def friction_torque(viscous, coulomb, vscale, qd):
    """The joint friction of :func:`joint_friction`, ``coulomb`` (n,) symmetric or (3, n)
    (coulomb_pos, coulomb_neg, offset), or a scalar; on scalars or numpy arrays."""
    if np.ndim(coulomb) == 2:
        return joint_friction(viscous, *coulomb_rows(coulomb), vscale, qd)
    return joint_friction(viscous, coulomb, coulomb, 0.0, vscale, qd)
