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
core's aba (src/rnea/kernel/_core/algorithms.hpp) equals it to 1e-13 relative. O(n) per row.
"""

from __future__ import annotations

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
        V[i] = spatial.adjoint(T[i], V[p]) + S_i * qd_i
        c[i] = spatial.ad(V[i], S_i) * qd_i
    X = None if fext is None else ref.link_poses(T, pl.parent, X0)
    IA, pA = [None] * (n + 1), [None] * (n + 1)
    for i in range(0 if floating else 1, n + 1):
        I_i, com = (G[i - 1], pl.com[i - 1]) if i else (pl.Gb, pl.base_com)
        IA[i] = np.broadcast_to(symmetric(I_i), (N, 6, 6))
        pA[i] = -spatial.ad_transpose(V[i], spatial.inertia_times(I_i, V[i], com))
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
        U[j] = spatial.matvec(IA[i], S_i)
        D = spatial.dot(U[j], S_i) + armature[j]
        u[j] = u[j] - spatial.dot(pA[i], S_i)
        ok &= D > 0.0  # else the row fails
        Dinv[j] = 1.0 / np.where(D > 0.0, D, np.nan)
        if p or floating:
            Ia = IA[i] - (U[j] * Dinv[j][:, None])[:, :, None] * U[j][:, None, :]
            pa = pA[i] + spatial.matvec(Ia, c[i]) + U[j] * (u[j] * Dinv[j])[:, None]
            IA[p] = IA[p] + congruence(Xad[i], Ia)
            pA[p] = pA[p] + spatial.matvec(spatial.transpose(Xad[i]), pa)
    return U, Dinv, u, ok


def acceleration_pass(A, pl, Xad, c, U, Dinv, u, a0):
    """qdd (N, n) and the accelerations a_i by slot, from a_0 (N, 6) (the base's, gravity
    included)."""
    n = len(Xad) - 1
    a = [a0] + [None] * n
    qdd = [None] * n
    for i in range(1, n + 1):
        j, p = i - 1, pl.parent[i - 1] + 1
        a_i = spatial.matvec(Xad[i], a[p]) + c[i]
        qdd[j] = (u[j] - spatial.dot(U[j], a_i)) * Dinv[j]
        a[i] = a_i + A[j] * qdd[j][:, None]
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


def simulate_rows(*args):
    """:func:`rnea.kernel.reference.simulate_rows` with the ABA."""
    return ref.simulate_rows(*args, forward=forward_row)


def simulate_floating_rows(*args):
    """:func:`rnea.kernel.reference.simulate_floating_rows` with the ABA."""
    return ref.simulate_floating_rows(*args, forward=forward_row)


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
