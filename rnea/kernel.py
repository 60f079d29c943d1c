"""The recursive Newton–Euler recursion: the one kernel of rnea.

Everything rnea computes (torques, dumps, and the quantities derived from them) is this
recursion, per trajectory row, in the Modern Robotics formulation:

    T_{i,i-1} = exp(-[A_i] q_i) M_{i-1,i}^-1
    V_i       = Ad_{T_{i,i-1}} V_{i-1} + A_i qd_i
    Vdot_i    = Ad_{T_{i,i-1}} Vdot_{i-1} + ad_{V_i} A_i qd_i + A_i qdd_i
    F_i       = Ad_{T_{i+1,i}}^T F_{i+1} + G_i Vdot_i - ad_{V_i}^T (G_i V_i)
    tau_i     = F_i^T A_i

with V_0 = 0, Vdot_0 = (0, -gravity), F_{n+1} = F_tip and T_{n+1,n} a constant.

The source is plain Python on scalars so that it reads like the equations and runs in two
ways from the same text: interpreted (no compile, for a handful of rows, and as the reference
in tests) and compiled by numba into a multi-threaded loop over rows. :mod:`rnea.dynamics`
chooses; this module is loaded a second time, with ``_RNEA_JIT = True`` in its namespace
before execution, to get the compiled variant (see :func:`rnea.dynamics._jit_kernel`).

Array layout (all float64, C-contiguous):
    C     (n, 4, 12)  T_{i,i-1} = C[i,0] + sin(k_i q_i) C[i,1] + cos(k_i q_i) C[i,2] + q_i C[i,3],
                      each a 3x4 [R | p] flattened row-major
    k     (n,)        |w_i| of the joint screw (0 for a prismatic joint)
    A     (n, 6)      joint screws in {i}
    G     (n, 6, 6)   spatial inertias in {i}
    Ttip  (12,)       T_{n+1,n} as [R | p]
    q, qd, qdd (N, n); vdot0 (6,); ftip (1 or N, 6)
    tau   (N, n) out; T (N or 1, n, 12), V, Vd, F (N or 1, n, 6) out when ``dump`` else scratch
"""

from math import cos, sin

_RNEA_JIT = globals().get("_RNEA_JIT", False)

if _RNEA_JIT:
    import numba

    _jit = numba.njit(cache=True, nogil=True, boundscheck=False)
    _pjit = numba.njit(cache=True, nogil=True, boundscheck=False, parallel=True)
    prange = numba.prange
    import numpy as np
else:
    import numpy as np

    def _jit(f):
        return f

    _pjit = _jit
    prange = range


@_jit
def _ad_t(T, x0, x1, x2, y0, y1, y2):
    """Ad_T (x, y) for T = [R | p] (12,): (R x, p x R x + R y)."""
    a0 = T[0] * x0 + T[1] * x1 + T[2] * x2
    a1 = T[4] * x0 + T[5] * x1 + T[6] * x2
    a2 = T[8] * x0 + T[9] * x1 + T[10] * x2
    b0 = T[0] * y0 + T[1] * y1 + T[2] * y2
    b1 = T[4] * y0 + T[5] * y1 + T[6] * y2
    b2 = T[8] * y0 + T[9] * y1 + T[10] * y2
    p0, p1, p2 = T[3], T[7], T[11]
    return (a0, a1, a2,
            p1 * a2 - p2 * a1 + b0,
            p2 * a0 - p0 * a2 + b1,
            p0 * a1 - p1 * a0 + b2)


@_jit
def _ad_t_transpose(T, m0, m1, m2, f0, f1, f2):
    """Ad_T^T (m, f) for T = [R | p] (12,): (R^T (m - p x f), R^T f)."""
    p0, p1, p2 = T[3], T[7], T[11]
    u0 = m0 - (p1 * f2 - p2 * f1)
    u1 = m1 - (p2 * f0 - p0 * f2)
    u2 = m2 - (p0 * f1 - p1 * f0)
    return (T[0] * u0 + T[4] * u1 + T[8] * u2,
            T[1] * u0 + T[5] * u1 + T[9] * u2,
            T[2] * u0 + T[6] * u1 + T[10] * u2,
            T[0] * f0 + T[4] * f1 + T[8] * f2,
            T[1] * f0 + T[5] * f1 + T[9] * f2,
            T[2] * f0 + T[6] * f1 + T[10] * f2)


@_jit
def newton_euler_row(C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F):
    """One row of the recursion. q, qd, qdd, tau: (n,); T: (n, 12); V, Vd, F: (n, 6)."""
    n = q.shape[0]
    # Forward: twists and accelerations from the base outward.
    w0 = w1 = w2 = v0 = v1 = v2 = 0.0
    dw0, dw1, dw2, dv0, dv1, dv2 = vdot0[0], vdot0[1], vdot0[2], vdot0[3], vdot0[4], vdot0[5]
    for i in range(n):
        qi = q[i]
        if k[i] != 0.0:
            s = sin(k[i] * qi)
            c = cos(k[i] * qi)
        else:
            s = 0.0
            c = 0.0
        Ci = C[i]
        Ti = T[i]
        for e in range(12):
            Ti[e] = Ci[0, e] + s * Ci[1, e] + c * Ci[2, e] + qi * Ci[3, e]
        a = A[i]
        qdi = qd[i]
        qddi = qdd[i]
        # V_i = Ad_{T_{i,i-1}} V_{i-1} + A_i qd_i
        w0, w1, w2, v0, v1, v2 = _ad_t(Ti, w0, w1, w2, v0, v1, v2)
        w0 += a[0] * qdi
        w1 += a[1] * qdi
        w2 += a[2] * qdi
        v0 += a[3] * qdi
        v1 += a[4] * qdi
        v2 += a[5] * qdi
        # Vdot_i = Ad_{T_{i,i-1}} Vdot_{i-1} + ad_{V_i} A_i qd_i + A_i qdd_i
        dw0, dw1, dw2, dv0, dv1, dv2 = _ad_t(Ti, dw0, dw1, dw2, dv0, dv1, dv2)
        # ad_V A = (w x a_w, w x a_v + v x a_w)
        dw0 += (w1 * a[2] - w2 * a[1]) * qdi + a[0] * qddi
        dw1 += (w2 * a[0] - w0 * a[2]) * qdi + a[1] * qddi
        dw2 += (w0 * a[1] - w1 * a[0]) * qdi + a[2] * qddi
        dv0 += (w1 * a[5] - w2 * a[4] + v1 * a[2] - v2 * a[1]) * qdi + a[3] * qddi
        dv1 += (w2 * a[3] - w0 * a[5] + v2 * a[0] - v0 * a[2]) * qdi + a[4] * qddi
        dv2 += (w0 * a[4] - w1 * a[3] + v0 * a[1] - v1 * a[0]) * qdi + a[5] * qddi
        Vi = V[i]
        Vi[0], Vi[1], Vi[2], Vi[3], Vi[4], Vi[5] = w0, w1, w2, v0, v1, v2
        Vdi = Vd[i]
        Vdi[0], Vdi[1], Vdi[2], Vdi[3], Vdi[4], Vdi[5] = dw0, dw1, dw2, dv0, dv1, dv2

    # Backward: wrenches from the tip inward.
    m0, m1, m2, f0, f1, f2 = _ad_t_transpose(
        Ttip, ftip[0], ftip[1], ftip[2], ftip[3], ftip[4], ftip[5])
    for i in range(n - 1, -1, -1):
        if i < n - 1:
            m0, m1, m2, f0, f1, f2 = _ad_t_transpose(T[i + 1], m0, m1, m2, f0, f1, f2)
        Gi = G[i]
        Vi = V[i]
        Vdi = Vd[i]
        # P = G_i V_i (momentum); F_i += G_i Vdot_i - ad_{V_i}^T P
        P0 = P1 = P2 = P3 = P4 = P5 = 0.0
        for c in range(6):
            vc = Vi[c]
            ac = Vdi[c]
            P0 += Gi[0, c] * vc
            P1 += Gi[1, c] * vc
            P2 += Gi[2, c] * vc
            P3 += Gi[3, c] * vc
            P4 += Gi[4, c] * vc
            P5 += Gi[5, c] * vc
            m0 += Gi[0, c] * ac
            m1 += Gi[1, c] * ac
            m2 += Gi[2, c] * ac
            f0 += Gi[3, c] * ac
            f1 += Gi[4, c] * ac
            f2 += Gi[5, c] * ac
        w0, w1, w2, v0, v1, v2 = Vi[0], Vi[1], Vi[2], Vi[3], Vi[4], Vi[5]
        # -ad_V^T P = (w x P_m + v x P_f, w x P_f)
        m0 += w1 * P2 - w2 * P1 + v1 * P5 - v2 * P4
        m1 += w2 * P0 - w0 * P2 + v2 * P3 - v0 * P5
        m2 += w0 * P1 - w1 * P0 + v0 * P4 - v1 * P3
        f0 += w1 * P5 - w2 * P4
        f1 += w2 * P3 - w0 * P5
        f2 += w0 * P4 - w1 * P3
        Fi = F[i]
        Fi[0], Fi[1], Fi[2], Fi[3], Fi[4], Fi[5] = m0, m1, m2, f0, f1, f2
        a = A[i]
        tau[i] = m0 * a[0] + m1 * a[1] + m2 * a[2] + f0 * a[3] + f1 * a[4] + f2 * a[5]


@_pjit
def newton_euler_rows(C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F,
                      dump, nchunks):
    """All rows, split into ``nchunks`` contiguous blocks run in parallel.

    With ``dump`` the per-link arrays have N rows and are filled; without it they are
    ignored and each block uses scratch of its own, so memory stays O(n) per thread.
    """
    N = q.shape[0]
    n = q.shape[1]
    per_row_ftip = ftip.shape[0] > 1
    for b in prange(nchunks):
        lo = b * N // nchunks
        hi = (b + 1) * N // nchunks
        if dump:
            Ts, Vs, Vds, Fs = T, V, Vd, F
        else:
            Ts = np.empty((1, n, 12))
            Vs = np.empty((1, n, 6))
            Vds = np.empty((1, n, 6))
            Fs = np.empty((1, n, 6))
        for r in range(lo, hi):
            j = r if dump else 0
            newton_euler_row(C, k, A, G, Ttip, q[r], qd[r], qdd[r], vdot0,
                             ftip[r] if per_row_ftip else ftip[0],
                             tau[r], Ts[j], Vs[j], Vds[j], Fs[j])
