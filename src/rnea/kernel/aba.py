"""The articulated-body algorithm (ABA): forward dynamics qdd = FD(q, qd, tau).

Featherstone, Rigid Body Dynamics Algorithms (2008), table 7.1 (section 9.3 for a floating
base), in the kernel's conventions (see :mod:`rnea.kernel.reference` and
:mod:`rnea.kernel.crba`): X_i = Ad_{T_{i,lambda(i)}}, S_i = A_i, I_i = G_i, all in {i}.

    pass 1, i = 1 .. n (outward):
        v_i = X_i v_lambda(i) + S_i qd_i,   c_i = ad_{v_i} S_i qd_i
        I^A_i = I_i,   p^A_i = -ad_{v_i}^T I_i v_i - (the loads on i, in {i})
                       (+ X_tip^T F_tip on the tip link: F_tip is applied BY the robot)
    pass 2, i = n .. 1 (inward):
        U_i = I^A_i S_i,   D_i = S_i^T U_i + armature_i
        u_i = tau_i - friction_i(qd_i) - S_i^T p^A_i
        I^a = I^A_i - (U_i / D_i) U_i^T,   p^a = p^A_i + I^a c_i + U_i u_i / D_i
        I^A_lambda(i) += X_i^T I^a X_i,   p^A_lambda(i) += X_i^T p^a
        (x / D_i computed as x * (1 / D_i), one division per link)
    pass 3, i = 1 .. n (outward), a_0 = the base's acceleration (0, -gravity):
        a'_i = X_i a_lambda(i) + c_i,   qdd_i = (u_i - U_i^T a'_i) / D_i,
        a_i = a'_i + S_i qdd_i

A floating base {b} is the root body: its I^A_b, p^A_b gather the root links' shares,
and its acceleration solves the 6x6 I^A_b a_b = w_b - p^A_b (Cholesky), w_b the wrench
applied to the base in {b} (the first 6 entries of tau, default zero); a_b includes
gravity, (dw_b, dv_b - R_sb^T g), so Vdot_b = a_b - (0, -R_sb^T g).

Contract: forward dynamics of :func:`rnea.forward_dynamics` for one row: the armature in
D_i, viscous and Coulomb friction, the tip wrench, the loads fext (world frame, acting on
the robot) and gravity as the n + 1 recursions of tests/oracles.py take them
(M^-1 (tau - h) by n + 1 recursions and Cholesky: the independent check). A row fails
(False; NaN from the drivers) where some D_i <= 0, the base's I^A_b is not positive
definite, or q is not finite. The same operations in the same order as the compiled core's
aba_lanes (src/rnea/kernel/_core/algorithms.hpp), so the same bits. O(n) per row.
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from . import reference as ref
from . import spatial
from .crba import congruence, sym, transforms


def _bias(Gi, com, V, F):
    """F (6,) += -ad_V^T (G V), the velocity-product wrench, for V (6,)."""
    w0, w1, w2, v0, v1, v2 = V
    P0, P1, P2, P3, P4, P5 = spatial.inertia_times(Gi, np.asarray(V), com)
    F[0] += w1 * P2 - w2 * P1 + v1 * P5 - v2 * P4
    F[1] += w2 * P0 - w0 * P2 + v2 * P3 - v0 * P5
    F[2] += w0 * P1 - w1 * P0 + v0 * P4 - v1 * P3
    F[3] += w1 * P5 - w2 * P4
    F[4] += w2 * P3 - w0 * P5
    F[5] += w0 * P4 - w1 * P3


def _solve6(I, y):
    """x = I^-1 y for a symmetric 6x6 I (36, row-major) by Cholesky; None if I is not
    positive definite."""
    L = [0.0] * 36
    for j in range(6):
        s = I[6 * j + j]
        for p in range(j):
            s -= L[6 * j + p] * L[6 * j + p]
        if not s > 0.0:
            return None
        d = sqrt(s)
        L[6 * j + j] = d
        for i in range(j + 1, 6):
            t = I[sym(i, j)]
            for p in range(j):
                t -= L[6 * i + p] * L[6 * j + p]
            L[6 * i + j] = t / d
    x = [0.0] * 6
    for i in range(6):
        s = y[i]
        for p in range(i):
            s -= L[6 * i + p] * x[p]
        x[i] = s / L[6 * i + i]
    for i in range(5, -1, -1):
        s = x[i]
        for p in range(i + 1, 6):
            s -= L[6 * p + i] * x[p]
        x[i] = s / L[6 * i + i]
    return x


def forward_row(
    C,
    k,
    A,
    G,
    pl,
    Ttip,
    q,
    qd,
    tau,
    vdot0,
    ftip,
    fext,
    armature,
    viscous,
    coulomb,
    vscale,
    qdd,
    base=None,
):
    """qdd (nv,) by the ABA for one row; False (qdd untouched) where it fails.

    ``pl`` = :func:`rnea.kernel.reference.plan` of the model; q, qd (n,), tau (nv,) (a
    floating base: the wrench (m, f) on {b} first; ``base`` = (pose (7,), twist (6,), g (3,))
    of the row), vdot0 (6,) = (0, -gravity) on a fixed base, ftip (6,) in {n+1}, fext None or
    (n, 6) ((n + 1, 6), the base's first) in {0}; the joint terms as
    :attr:`rnea.model.Model.joint_terms`.
    """
    n = q.shape[0]
    floating = pl.Gb is not None
    o = 6 if floating else 0
    loads = fext is not None
    parent = pl.parent
    if floating:
        pose, twist, g = base
        V0, Vdot0, X0 = ref.base_state(pose, twist, np.zeros(6), g)
    else:
        V0, Vdot0, X0 = np.zeros(6), np.asarray(vdot0), None
    T = transforms(C, k, q)
    T.append(np.asarray(Ttip))
    if loads:
        X = ref.link_poses(T[: n + 1], parent, X0)
    # Pass 1: velocities, velocity-product accelerations c_i, I^A = I, p^A = the bias.
    V = [None] * (n + 1)
    c = [None] * (n + 1)
    V[0] = [float(x) for x in V0]
    for i in range(1, n + 1):
        j = i - 1
        a = A[j]
        qdi = qd[j]
        x = spatial.adjoint(T[i], np.array(V[parent[j] + 1]))
        w0, w1, w2 = x[0] + a[0] * qdi, x[1] + a[1] * qdi, x[2] + a[2] * qdi
        v0, v1, v2 = x[3] + a[3] * qdi, x[4] + a[4] * qdi, x[5] + a[5] * qdi
        V[i] = [w0, w1, w2, v0, v1, v2]
        c[i] = [
            (w1 * a[2] - w2 * a[1]) * qdi,
            (w2 * a[0] - w0 * a[2]) * qdi,
            (w0 * a[1] - w1 * a[0]) * qdi,
            (w1 * a[5] - w2 * a[4] + v1 * a[2] - v2 * a[1]) * qdi,
            (w2 * a[3] - w0 * a[5] + v2 * a[0] - v0 * a[2]) * qdi,
            (w0 * a[4] - w1 * a[3] + v0 * a[1] - v1 * a[0]) * qdi,
        ]
    IA = [None] * (n + 1)
    pA = [None] * (n + 1)
    for i in range(0 if floating else 1, n + 1):
        if loads:  # -Ad_{T_{0,i}}^T Fext_i
            fe = fext[i - 1 + o // 6] if i else fext[0]
            F = [float(x) for x in -spatial.adjoint_inverse_transpose(X[i], fe)]
        else:
            F = [0.0] * 6
        Gi = G[i - 1] if i else pl.Gb
        com = pl.com[i - 1] if i else pl.base_com
        _bias(Gi, com, V[i], F)
        pA[i] = F
        IA[i] = [float(x) for x in np.asarray(Gi).ravel()]
    tw = spatial.adjoint_transpose(T[n + 1], np.asarray(ftip))
    for e in range(6):
        pA[pl.tip + 1][e] += tw[e]
    cp, cn, off = ref.coulomb_rows(coulomb)
    u = [
        tau[o + j]
        - (
            viscous[j] * qd[j] + off[j]
            if cp[j] == 0.0 and cn[j] == 0.0
            else ref.joint_friction(viscous[j], cp[j], cn[j], off[j], vscale[j], qd[j])
        )
        for j in range(n)
    ]  # as the core: no tanh without a Coulomb term
    for j in range(n):
        if q[j] - q[j] != 0.0:  # not finite
            return False
    # Pass 2: articulated inertias and bias wrenches, inward.
    U = [None] * n
    D = [None] * n
    for i in range(n, 0, -1):
        j = i - 1
        p = parent[j] + 1
        a, I, pi = A[j], IA[i], pA[i]
        Uj = [
            I[sym(x, 0)] * a[0]
            + I[sym(x, 1)] * a[1]
            + I[sym(x, 2)] * a[2]
            + I[sym(x, 3)] * a[3]
            + I[sym(x, 4)] * a[4]
            + I[sym(x, 5)] * a[5]
            for x in range(6)
        ]
        Dj = (
            a[0] * Uj[0]
            + a[1] * Uj[1]
            + a[2] * Uj[2]
            + a[3] * Uj[3]
            + a[4] * Uj[4]
            + a[5] * Uj[5]
            + armature[j]
        )
        u[j] = u[j] - (
            a[0] * pi[0] + a[1] * pi[1] + a[2] * pi[2] + a[3] * pi[3] + a[4] * pi[4] + a[5] * pi[5]
        )
        if not Dj > 0.0:
            return False
        Dinv = 1.0 / Dj  # one division; products by it (as the core)
        U[j], D[j] = Uj, Dinv
        if p or floating:
            UD = [Uj[x] * Dinv for x in range(6)]
            Ia = [0.0] * 36
            for x in range(6):
                for y in range(x, 6):  # the upper triangle
                    Ia[6 * x + y] = I[6 * x + y] - UD[x] * Uj[y]
            ud = u[j] * Dinv
            ci = c[i]
            pa = [
                pi[x]
                + (
                    Ia[sym(x, 0)] * ci[0]
                    + Ia[sym(x, 1)] * ci[1]
                    + Ia[sym(x, 2)] * ci[2]
                    + Ia[sym(x, 3)] * ci[3]
                    + Ia[sym(x, 4)] * ci[4]
                    + Ia[sym(x, 5)] * ci[5]
                )
                + Uj[x] * ud
                for x in range(6)
            ]
            xo = congruence(T[i], Ia)
            IA[p] = [IA[p][e] + xo[e] for e in range(36)]
            w = spatial.adjoint_transpose(T[i], np.array(pa))
            pA[p] = [pA[p][e] + w[e] for e in range(6)]
    # Pass 3: accelerations, outward; a floating base's first.
    acc = [None] * (n + 1)
    acc[0] = [float(x) for x in Vdot0]
    if floating:
        x = _solve6(IA[0], [tau[e] - pA[0][e] for e in range(6)])
        if x is None:
            return False
        for e in range(6):
            qdd[e] = x[e] - acc[0][e]  # Vdot_b
        acc[0] = x
    for i in range(1, n + 1):
        j = i - 1
        a, Uj = A[j], U[j]
        x = list(spatial.adjoint(T[i], np.array(acc[parent[j] + 1])))
        for e in range(6):
            x[e] += c[i][e]
        s = Uj[0] * x[0] + Uj[1] * x[1] + Uj[2] * x[2] + Uj[3] * x[3] + Uj[4] * x[4] + Uj[5] * x[5]
        qddi = (u[j] - s) * D[j]  # D holds 1 / D_i
        qdd[o + j] = qddi
        acc[i] = [x[e] + a[e] * qddi for e in range(6)]
    return True


def forward_dynamics_rows(
    C,
    k,
    A,
    G,
    Ttip,
    parent,
    tip,
    q,
    qd,
    tau,
    vdot0,
    ftip,
    fext,
    armature,
    viscous,
    coulomb,
    vscale,
    qdd,
    ok,
    Gb=None,
    base=None,
):
    """Forward dynamics of all rows by the ABA: qdd (N, nv), ok (N,)
    0 and qdd NaN where a row fails."""
    per_row_ftip = ftip.shape[0] > 1
    pl = ref.plan(G, parent, tip, Gb)
    for r in range(q.shape[0]):
        good = forward_row(
            C,
            k,
            A,
            G,
            pl,
            Ttip,
            q[r],
            qd[r],
            tau[r],
            vdot0,
            ftip[r] if per_row_ftip else ftip[0],
            None if fext is None else fext[r] if fext.shape[0] > 1 else fext[0],
            armature,
            viscous,
            coulomb,
            vscale,
            qdd[r],
            None if Gb is None else (base.pose[r], base.twist[r], base.g),
        )
        ok[r] = 1 if good else 0
        if not good:
            qdd[r, :] = np.nan


def simulate_rows(*args):
    """:func:`rnea.kernel.reference.simulate_rows` with the ABA."""
    return ref.simulate_rows(*args, forward=forward_row)


def simulate_floating_rows(*args):
    """:func:`rnea.kernel.reference.simulate_floating_rows` with the ABA."""
    return ref.simulate_floating_rows(*args, forward=forward_row)


__all__ = ["forward_dynamics_rows", "forward_row", "simulate_floating_rows", "simulate_rows"]
