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

from math import cos, sin, sqrt, tanh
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
        T[i] = spatial.joint_transform(C[j], s, c, q[:, j])
        V[i] = spatial.adjoint(T[i], V[p]) + A_i * qd_i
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
        F[i] = _add(F[i], spatial.inertia_times(G_i, Vdot[i], com)) - spatial.ad_transpose(
            V[i], spatial.inertia_times(G_i, V[i], com)
        )
        tau[j] = spatial.dot(F[i], A[j])
        if p or floating:
            F[p] = _add(F[p], spatial.adjoint_transpose(T[i], F[i]))
        if step is not None:
            step(i)
    return F, tau


def base_step(pl, V0, Vdot0, F0):
    """F_b (N, 6) = F0 (the root links' and the load's wrenches, or None) + G_b Vdot_0 -
    ad_{V_0}^T (G_b V_0): the residual wrench on a floating base, in {b}."""
    Gb, com = pl.Gb, pl.base_com
    return _add(F0, spatial.inertia_times(Gb, Vdot0, com)) - spatial.ad_transpose(
        V0, spatial.inertia_times(Gb, V0, com)
    )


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


def _row_loads(fext, r):
    """Row r's loads (n, 6) of fext (1 or N, n, 6), or None."""
    if fext is None:
        return None
    return fext[r] if fext.shape[0] > 1 else fext[0]


def _aba_forward_row():
    """The ABA's forward dynamics of one row (imported here: aba builds on this module)."""
    from .aba import forward_row

    return forward_row


def _failure(q, qd):
    """Why forward dynamics failed at (q, qd): 2 for a non-finite state, else 1 (M not PD)."""
    return 1 if np.isfinite(q).all() and np.isfinite(qd).all() else 2


def _substeps(t0, t1, dt):
    """(m, h): equal RK4 substeps of at most dt from t0 to t1."""
    # The factor keeps span = 10 dt from becoming 11 substeps through rounding.
    m = max(1, int(np.ceil((t1 - t0) / dt * (1.0 - 1e-12))))
    return m, (t1 - t0) / m


def _rk4(x, v, a, h, rate, accel):
    """One classical RK4 substep of x' = rate(x, v), v' = accel(x, v) from (x, v), with a
    the acceleration there: (x, v) at its end, or (None, (sx, sv)) where accel fails.

    The slopes k1 at (x, v), k2 and k3 at half steps, k4 at a full step; dx, dv gather
    k1 + 2 k2 + 2 k3, k4 is added last. ``accel(sx, sv, out)`` fills out and returns False
    where forward dynamics fails.
    """
    a = a.copy()
    d = rate(x, v)
    dx, dv = d.copy(), a.copy()
    sx, sv = x + 0.5 * h * d, v + 0.5 * h * a
    for stage in range(3):  # stages 2, 3 and 4
        if not accel(sx, sv, a):
            return None, (sx, sv)
        d = rate(sx, sv)
        if stage == 2:
            break
        step = 0.5 * h if stage == 0 else h
        dx, dv = dx + 2.0 * d, dv + 2.0 * a
        sx, sv = x + step * d, v + step * a
    return x + h / 6.0 * (dx + d), v + h / 6.0 * (dv + a)


def simulate_rows(
    C, k, A, G, Ttip, parent, tip, t, tau, ftip, fext, vdot0, armature, viscous, coulomb,
    vscale, dt, q, qd, qdd, forward=None,
):  # fmt: skip
    """Integrate (q, qd) from the state (q[0], qd[0]) at t[0] through the stamps t (K,).

    Between t[r] and t[r+1] the torque tau[r] (and the tip wrench ftip[r], or ftip[0] for
    all, and the loads fext[r] or fext[0], or none for fext None) is held; classical RK4
    with equal substeps of at most ``dt``. Fills q[1:], qd[1:] and qdd (K, n), qdd[r]
    being the acceleration at t[r] under tau[r]. Returns
    (status, row, time): (0, K, t[-1]) when done; (1, r, time) if the mass matrix is not
    positive definite at ``time`` on the way from row r; (2, r, time) if the state is not
    finite there (the integration diverged).

    ``forward``: the forward dynamics of one row, with the arguments of
    :func:`rnea.kernel.aba.forward_row` (the default; the tests pass the n + 1 recursions).
    """
    forward = _aba_forward_row() if forward is None else forward
    K = t.shape[0]
    pl = plan(G, parent, tip)
    joint = (armature, viscous, coulomb, vscale)
    for r in range(K):
        f = ftip[r] if ftip.shape[0] > 1 else ftip[0]
        fe = _row_loads(fext, r)

        def accel(x, v, out, r=r, f=f, fe=fe):
            return forward(C, k, A, G, pl, Ttip, x, v, tau[r], vdot0, f, fe, *joint, out)

        if not accel(q[r], qd[r], qdd[r]):
            return 1, r, t[r]
        if r == K - 1:
            break
        m, h = _substeps(t[r], t[r + 1], dt)
        x, v, a = q[r].copy(), qd[r].copy(), qdd[r].copy()
        for s in range(m):
            if s > 0 and not accel(x, v, a):
                return _failure(x, v), r, t[r] + s * h
            x, v = _rk4(x, v, a, h, lambda x, v: v, accel)
            if x is None:
                return _failure(*v), r, t[r] + s * h
        q[r + 1], qd[r + 1] = x, v
        if not (np.isfinite(x).all() and np.isfinite(v).all()):
            return 2, r + 1, t[r + 1]
    return 0, K, t[K - 1]


# ---------------------------------------------------------------------------------------
# Simulation with a floating base: the base pose on SE(3). Each RK4 substep works in the
# chart T = T_c exp([xi]) about the pose T_c at its start (xi = 0 there): xi moves with
# dexp^-1_{-xi}(V_b), the joints and all velocities as in simulate_rows, and the substep ends
# with T_c exp([xi]) (Munthe-Kaas RK4: no component-wise quaternion integration).


def _exp_pose(p0, xi, out):
    """out (7,) = the pose p0 (7,) times exp([xi]), xi (6,) a body twist (w, v) times time;
    the quaternion renormalised. Series below |w| = 1e-2, where the closed forms cancel."""
    w0, w1, w2, v0, v1, v2 = xi[0], xi[1], xi[2], xi[3], xi[4], xi[5]
    th2 = w0 * w0 + w1 * w1 + w2 * w2
    if th2 < 1e-4:
        s = 0.5 - th2 / 48.0 + th2 * th2 / 3840.0  # sin(th/2) / th
        c = 1.0 - th2 / 8.0 + th2 * th2 / 384.0  # cos(th/2)
        a = 0.5 - th2 / 24.0 + th2 * th2 / 720.0  # (1 - cos th) / th^2
        b = 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0  # (th - sin th) / th^3
    else:
        th = sqrt(th2)
        s = sin(0.5 * th) / th
        c = cos(0.5 * th)
        a = (1.0 - cos(th)) / th2
        b = (th - sin(th)) / (th2 * th)
    # The translation of exp([xi]): v + a w x v + b w x (w x v).
    c0 = w1 * v2 - w2 * v1
    c1 = w2 * v0 - w0 * v2
    c2 = w0 * v1 - w1 * v0
    d0 = w1 * c2 - w2 * c1
    d1 = w2 * c0 - w0 * c2
    d2 = w0 * c1 - w1 * c0
    e0 = v0 + a * c0 + b * d0
    e1 = v1 + a * c1 + b * d1
    e2 = v2 + a * c2 + b * d2
    qw, qx, qy, qz = p0[3], p0[4], p0[5], p0[6]
    R = spatial.quaternion_rotation(qw, qx, qy, qz)
    x = p0[0] + (R[0] * e0 + R[1] * e1 + R[2] * e2)
    y = p0[1] + (R[3] * e0 + R[4] * e1 + R[5] * e2)
    z = p0[2] + (R[6] * e0 + R[7] * e1 + R[8] * e2)
    # q0 (x) (c, s w)
    sw0, sw1, sw2 = s * w0, s * w1, s * w2
    nw = qw * c - (qx * sw0 + qy * sw1 + qz * sw2)
    nx = qw * sw0 + c * qx + (qy * sw2 - qz * sw1)
    ny = qw * sw1 + c * qy + (qz * sw0 - qx * sw2)
    nz = qw * sw2 + c * qz + (qx * sw1 - qy * sw0)
    d = sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
    out[0], out[1], out[2] = x, y, z
    out[3], out[4], out[5], out[6] = nw / d, nx / d, ny / d, nz / d


def _position_rate(x, u, out):
    """out (n+6,) = d/dt of the chart position x = (xi, q) at the velocity u = (V_b, qd):
    (dexp^-1_{-xi} V_b, qd): for T = T_c exp([xi]) the body twist is V_b = dexp_{-xi}(dxi/dt),
    so dxi/dt = V + [xi, V]/2 + [xi, [xi, V]]/12 + ..., the terms RK4 needs."""
    w0, w1, w2, v0, v1, v2 = x[0], x[1], x[2], x[3], x[4], x[5]
    p0, p1, p2, r0, r1, r2 = u[0], u[1], u[2], u[3], u[4], u[5]
    # [xi, V] = (w x p, w x r + v x p)
    a0 = w1 * p2 - w2 * p1
    a1 = w2 * p0 - w0 * p2
    a2 = w0 * p1 - w1 * p0
    a3 = (w1 * r2 - w2 * r1) + (v1 * p2 - v2 * p1)
    a4 = (w2 * r0 - w0 * r2) + (v2 * p0 - v0 * p2)
    a5 = (w0 * r1 - w1 * r0) + (v0 * p1 - v1 * p0)
    # [xi, [xi, V]]
    b0 = w1 * a2 - w2 * a1
    b1 = w2 * a0 - w0 * a2
    b2 = w0 * a1 - w1 * a0
    b3 = (w1 * a5 - w2 * a4) + (v1 * a2 - v2 * a1)
    b4 = (w2 * a3 - w0 * a5) + (v2 * a0 - v0 * a2)
    b5 = (w0 * a4 - w1 * a3) + (v0 * a1 - v1 * a0)
    out[0] = p0 + 0.5 * a0 + b0 / 12.0
    out[1] = p1 + 0.5 * a1 + b1 / 12.0
    out[2] = p2 + 0.5 * a2 + b2 / 12.0
    out[3] = r0 + 0.5 * a3 + b3 / 12.0
    out[4] = r1 + 0.5 * a4 + b4 / 12.0
    out[5] = r2 + 0.5 * a5 + b5 / 12.0
    for i in range(6, x.shape[0]):
        out[i] = u[i]


def simulate_floating_rows(
    C, k, A, G, Ttip, parent, tip, Gb, t, tau, ftip, fext, vdot0, g, armature, viscous,
    coulomb, vscale, dt, pose, twist, q, qd, acc, forward=None,
):  # fmt: skip
    """:func:`simulate_rows` with a floating base of inertia Gb (6, 6): the state is the
    base pose (K, 7), its body twist (K, 6) and q, qd (K, n), from row 0; tau (K, n+6) the
    wrench on the base then the joint torques, held per interval; acc (K, n+6) gets
    (Vdot_b, qdd) at each stamp; g (3,) gravity in {s}. The pose moves on SE(3) (see
    above). Returns (status, row, time) as :func:`simulate_rows`; ``forward`` as there.
    """
    forward = _aba_forward_row() if forward is None else forward
    K = t.shape[0]
    n = q.shape[1]
    pl = plan(G, parent, tip, Gb)
    joint = (armature, viscous, coulomb, vscale)

    def rate(x, v):
        d = np.empty(n + 6)
        _position_rate(x, v, d)
        return d

    for r in range(K):
        f = ftip[r] if ftip.shape[0] > 1 else ftip[0]
        fe = _row_loads(fext, r)
        pc = pose[r].copy()  # the chart's pose T_c

        def accel(x, v, out, r=r, f=f, fe=fe, pc=pc):
            p = pc
            if np.any(x[:6]):
                p = np.empty(7)
                _exp_pose(pc, x, p)  # T_c exp([xi])
            b = (p, v[:6], g)
            return forward(C, k, A, G, pl, Ttip, x[6:], v[6:], tau[r], vdot0, f, fe, *joint, out, b)

        x = np.concatenate([np.zeros(6), q[r]])  # the chart position (xi = 0, q)
        v = np.concatenate([twist[r], qd[r]])  # the velocity (V_b, qd)
        if not accel(x, v, acc[r]):
            return 1, r, t[r]
        if r == K - 1:
            break
        m, h = _substeps(t[r], t[r + 1], dt)
        a = acc[r].copy()
        for s in range(m):
            if s > 0 and not accel(x, v, a):
                return _failure(x, v), r, t[r] + s * h
            x, v = _rk4(x, v, a, h, rate, accel)
            if x is None:
                return _failure(*v), r, t[r] + s * h
            end = np.empty(7)
            _exp_pose(pc, x, end)  # the substep's end: T_c exp([xi]); xi back to 0
            pc[:] = end
            x[:6] = 0.0
        pose[r + 1], twist[r + 1] = pc, v[:6]
        q[r + 1], qd[r + 1] = x[6:], v[6:]
        if not (np.isfinite(pc).all() and np.isfinite(x).all() and np.isfinite(v).all()):
            return 2, r + 1, t[r + 1]
    return 0, K, t[K - 1]
