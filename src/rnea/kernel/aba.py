"""The articulated-body algorithm (ABA): forward dynamics qdd = FD(q, qd, tau).

Featherstone, Rigid Body Dynamics Algorithms (2008), table 7.1 (eqs. 7.35-7.42; section 9.3
for a floating base), in the kernel's conventions (:mod:`rnea.kernel.reference`,
:mod:`rnea.kernel.crba`): X_i = Ad_{T_{i,lambda(i)}}, S_i = A_i, I_i = G_i, all in {i}.
Over rows vectorised by numpy, with the operators of :mod:`rnea.kernel.spatial`:

:func:`velocity_pass`, i = 1 .. n (outward):

    V_i = X_i V_lambda(i) + S_i qd_i,   c_i = ad_{V_i} S_i qd_i
    I^A_i = I_i,   p^A_i = -ad_{V_i}^T I_i V_i - Ad_{T_{0,i}}^T Fext_i
                   (+ Ad_{T_{n+1,t}}^T F_tip on the tip link: F_tip is applied BY the robot)

:func:`articulated_pass`, i = n .. 1 (inward):

    U_i = I^A_i S_i,   D_i = S_i^T U_i + armature_i,   u_i = tau_i - friction_i - S_i^T p^A_i
    I^a_i = I^A_i - U_i U_i^T / D_i,   p^a_i = p^A_i + I^a_i c_i + U_i u_i / D_i
    I^A_lambda(i) += X_i^T I^a_i X_i,   p^A_lambda(i) += X_i^T p^a_i

:func:`acceleration_pass`, i = 1 .. n (outward), a_0 = Vdot_0 = (0, -gravity):

    a'_i = X_i a_lambda(i) + c_i,   qdd_i = (u_i - U_i^T a'_i) / D_i,   a_i = a'_i + S_i qdd_i

A floating base {b} is the root body: its I^A_b, p^A_b gather the root links' shares,
and its acceleration solves the 6x6 I^A_b a_b = w_b - p^A_b (Cholesky), w_b the wrench
applied to the base in {b} (the first 6 entries of tau, default zero); a_b includes
gravity, (dw_b, dv_b - R_sb^T g), so Vdot_b = a_b - (0, -R_sb^T g).

Contract: forward dynamics of :func:`rnea.forward_dynamics`: the armature in D_i, viscous and
Coulomb friction, the tip wrench, the loads fext (in {0}, acting on the robot) and gravity
as inverse dynamics takes them (M^-1 (tau - h) by n + 1 recursions and Cholesky,
tests/oracles.py, is the independent check). A row fails (False; NaN from the drivers) where
some D_i <= 0, the base's I^A_b is not positive definite, or q is not finite. The compiled
core's aba (src/rnea/kernel/_core/algorithms.hpp) equals it to 1e-13 relative (a solve: to
10 cond(M) eps). O(n) per row.

:func:`simulate_rows` and :func:`simulate_floating_rows` integrate it by classical RK4 (a
floating base's pose on SE(3), Munthe-Kaas), the compiled core's simulate's reference.
"""

from __future__ import annotations

from math import cos, sin, sqrt

import numpy as np

from . import reference as ref
from . import spatial
from .crba import congruence, symmetric, transforms


def _per_row(x, j):
    """Column j of rows x (N, k) as (N, 1)."""
    return x[:, j, None]


def velocity_pass(A, G, pl, T, qd, V0, Ttip, ftip, fext=None, X0=None):
    """(V, c, IA, pA) by slot: the twists V_i, the velocity-product accelerations c_i, and
    the articulated inertias and bias wrenches started at I_i and p^A_i (slot 0 a floating
    base's, else None). fext None or a list by slot of loads (N or 1, 6) in {0}."""
    N, n = qd.shape
    floating = pl.Gb is not None
    V, c = [V0] + [None] * n, [None] * (n + 1)
    for i in range(1, n + 1):
        j, p = i - 1, pl.parent[i - 1] + 1
        S_i, qd_i = A[j], _per_row(qd, j)
        V[i] = spatial.adjoint(T[i], V[p]) + S_i * qd_i  # V_i = X_i V_p + S_i qd_i
        c[i] = spatial.ad(V[i], S_i) * qd_i  # c_i = ad_{V_i} S_i qd_i
    X = None if fext is None else ref.link_poses(T, pl.parent, X0)
    IA, pA = [None] * (n + 1), [None] * (n + 1)
    for i in range(0 if floating else 1, n + 1):
        I_i, com = (G[i - 1], pl.com[i - 1]) if i else (pl.Gb, pl.base_com)
        IA[i] = np.broadcast_to(symmetric(I_i), (N, 6, 6))
        pA[i] = -spatial.ad_transpose(V[i], spatial.inertia_times(I_i, V[i], com))  # -ad^T I V
        if fext is not None:
            pA[i] = pA[i] - spatial.adjoint_inverse_transpose(X[i], fext[i])
    pA[pl.tip + 1] = pA[pl.tip + 1] + spatial.adjoint_transpose(Ttip, ftip)
    return V, c, IA, pA


def articulated_pass(A, pl, Xad, c, IA, pA, u, armature):
    """(U, Dinv, u, ok) per joint, with I^A and p^A of the parents (and a floating base)
    updated in place by slot: U_i (N, 6), 1 / D_i (N,) (NaN where D_i <= 0), u_i (N,) minus
    S_i^T p^A_i, and ok (N,) the rows whose D_i are all > 0."""
    n = len(Xad) - 1
    floating = pl.Gb is not None
    U, Dinv = [None] * n, [None] * n
    ok = np.ones(len(u[0]) if n else 0, dtype=bool)
    for i in range(n, 0, -1):
        j, p = i - 1, pl.parent[i - 1] + 1
        S_i = A[j]
        U[j] = spatial.matvec(IA[i], S_i)  # U_i = I^A_i S_i
        D = spatial.dot(U[j], S_i) + armature[j]  # D_i = S_i^T U_i + armature_i
        u[j] = u[j] - spatial.dot(pA[i], S_i)  # u_i = tau_i - friction_i - S_i^T p^A_i
        ok &= D > 0.0  # else the row fails
        Dinv[j] = 1.0 / np.where(D > 0.0, D, np.nan)
        if p or floating:
            Ia = IA[i] - (U[j] * Dinv[j][:, None])[:, :, None] * U[j][:, None, :]  # - U U^T / D
            pa = pA[i] + spatial.matvec(Ia, c[i]) + U[j] * (u[j] * Dinv[j])[:, None]
            IA[p] = IA[p] + congruence(Xad[i], Ia)  # += X_i^T I^a_i X_i
            pA[p] = pA[p] + spatial.matvec(spatial.transpose(Xad[i]), pa)  # += X_i^T p^a_i
    return U, Dinv, u, ok


def acceleration_pass(A, pl, Xad, c, U, Dinv, u, a0):
    """qdd (N, n) and the accelerations a_i by slot, from a_0 (N, 6) (the base's, gravity
    included)."""
    n = len(Xad) - 1
    a = [a0] + [None] * n
    qdd = [None] * n
    for i in range(1, n + 1):
        j, p = i - 1, pl.parent[i - 1] + 1
        a_i = spatial.matvec(Xad[i], a[p]) + c[i]  # a'_i = X_i a_p + c_i
        qdd[j] = (u[j] - spatial.dot(U[j], a_i)) * Dinv[j]  # (u_i - U_i^T a'_i) / D_i
        a[i] = a_i + A[j] * qdd[j][:, None]  # a_i = a'_i + S_i qdd_i
    return np.stack(qdd, axis=1) if n else np.empty((a0.shape[0], 0)), a


def _solve_base(IA, w):
    """(x (N, 6) = IA^-1 w by Cholesky per row, ok (N,)): x NaN and ok False where IA
    (N, 6, 6) is not positive definite."""
    x = np.full(w.shape, np.nan)
    ok = np.zeros(w.shape[0], dtype=bool)
    for r in range(w.shape[0]):
        if np.isfinite(IA[r]).all():
            try:
                L = np.linalg.cholesky(IA[r])
            except np.linalg.LinAlgError:
                continue
            x[r] = np.linalg.solve(L.T, np.linalg.solve(L, w[r]))
            ok[r] = True
    return x, ok


def forward_dynamics(C, k, A, G, pl, Ttip, q, qd, tau, vdot0, ftip, fext, joint, base=None):
    """(qdd (N, nv), ok (N,) bool) by the ABA for rows q, qd (N, n), tau (N, nv) (a floating
    base: the wrench (m, f) on {b} first); vdot0 (6,), ftip (1 or N, 6), fext None or (1 or N,
    n(+1), 6); joint (armature, viscous, coulomb, vscale) as :attr:`Model.joint_terms`; ``base``
    a :class:`rnea.kernel.reference.Base` on a floating base. qdd is NaN where ok is False."""
    N, n = q.shape
    floating = pl.Gb is not None
    o = 6 if floating else 0
    armature, viscous, coulomb, vscale = joint
    if floating:
        V0, Vdot0, X0 = ref.base_state(base.pose, base.twist, np.zeros((N, 6)), base.g)
    else:
        V0, Vdot0, X0 = np.zeros((N, 6)), np.broadcast_to(vdot0, (N, 6)), None
    with np.errstate(all="ignore"):  # a failing row's inf and NaN stay in that row
        T = transforms(C, k, q)
        T[0] = X0
        fe = None
        if fext is not None:
            fe = [fext[:, 0] if floating else None] + [fext[:, j + o // 6] for j in range(n)]
        _, c, IA, pA = velocity_pass(A, G, pl, T, qd, V0, Ttip, ftip, fe, X0)
        Xad = [None] + [spatial.adjoint_matrix(T[i]) for i in range(1, n + 1)]
        cp, cn, off = ref.coulomb_rows(coulomb)
        friction = ref.joint_friction(viscous, cp, cn, off, vscale, qd) if n else np.zeros((N, 0))
        u = [tau[:, o + j] - friction[:, j] for j in range(n)]
        U, Dinv, u, ok = articulated_pass(A, pl, Xad, c, IA, pA, u, armature)
        ok = ok & np.isfinite(q).all(axis=1)
        a0 = Vdot0
        if floating:
            a0, good = _solve_base(IA[0], tau[:, :6] - pA[0])
            ok &= good
        qdd, _ = acceleration_pass(A, pl, Xad, c, U, Dinv, u, a0)
        if floating:
            qdd = np.concatenate([a0 - Vdot0, qdd], axis=1)  # Vdot_b, then the joints
    qdd[~ok] = np.nan
    return qdd, ok


def forward_row(
    C, k, A, G, pl, Ttip, q, qd, tau, vdot0, ftip, fext, armature, viscous, coulomb, vscale,
    qdd, base=None,
):  # fmt: skip
    """qdd (nv,) by the ABA for one row; False (qdd untouched) where it fails.

    ``pl`` = :func:`rnea.kernel.reference.plan` of the model; q, qd (n,), tau (nv,) (a
    floating base: the wrench (m, f) on {b} first; ``base`` = (pose (7,), twist (6,), g (3,))
    of the row), vdot0 (6,) = (0, -gravity) on a fixed base, ftip (6,) in {n+1}, fext None or
    (n, 6) ((n + 1, 6), the base's first) in {0}; the joint terms as
    :attr:`rnea.model.Model.joint_terms`.
    """
    one = lambda x: np.asarray(x, dtype=np.float64)[None]  # noqa: E731
    b = None
    if base is not None:
        pose, twist, g = base
        b = ref.Base(one(pose), one(twist), np.zeros((1, 6)), np.asarray(g))
    x, ok = forward_dynamics(
        C,
        k,
        A,
        G,
        pl,
        Ttip,
        one(q),
        one(qd),
        one(tau),
        vdot0,
        one(ftip),
        None if fext is None else one(fext),
        (armature, viscous, coulomb, vscale),
        b,
    )
    if ok[0]:
        qdd[:] = x[0]
    return bool(ok[0])


def forward_dynamics_rows(
    C, k, A, G, Ttip, parent, tip, q, qd, tau, vdot0, ftip, fext, armature, viscous, coulomb,
    vscale, qdd, ok, Gb=None, base=None,
):  # fmt: skip
    """Forward dynamics of all rows by the ABA into qdd (N, nv) and ok (N,) (0 and qdd NaN
    where a row fails)."""
    if not q.shape[0]:
        return
    pl = ref.plan(G, parent, tip, Gb)
    joint = (armature, viscous, coulomb, vscale)
    x, good = forward_dynamics(C, k, A, G, pl, Ttip, q, qd, tau, vdot0, ftip, fext, joint, base)
    qdd[...] = x
    ok[...] = good


# ---------------------------------------------------------------------------------------
# Simulation: RK4 over the ABA (or any forward dynamics of one row).


def _row_loads(fext, r):
    """Row r's loads (n, 6) of fext (1 or N, n, 6), or None."""
    if fext is None:
        return None
    return fext[r] if fext.shape[0] > 1 else fext[0]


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
    forward = forward_row if forward is None else forward
    K = t.shape[0]
    pl = ref.plan(G, parent, tip)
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
    xi, V = np.asarray(x[:6], dtype=float), np.asarray(u[:6], dtype=float)
    a = spatial.ad(xi, V)  # [xi, V]
    out[:6] = V + 0.5 * a + spatial.ad(xi, a) / 12.0  # + [xi, [xi, V]] / 12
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
    forward = forward_row if forward is None else forward
    K = t.shape[0]
    n = q.shape[1]
    pl = ref.plan(G, parent, tip, Gb)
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


__all__ = [
    "acceleration_pass",
    "articulated_pass",
    "forward_dynamics",
    "forward_dynamics_rows",
    "forward_row",
    "simulate_floating_rows",
    "simulate_rows",
    "velocity_pass",
]
