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
def _com_mask(G):
    """Bit i set where G_i = diag(I_i, m_i 1), the inertia of a frame at the centre of mass.

    Those links take the short products G V = (I w, m v); any other symmetric G, and every
    link past the 62nd, the full 6x6 ones. Either way the result is the same G V.
    """
    mask = 0
    for i in range(min(G.shape[0], 62)):
        Gi = G[i]
        m = Gi[3, 3]
        com = Gi[4, 4] == m and Gi[5, 5] == m
        for a in range(3):
            for b in range(3):
                if Gi[a, 3 + b] != 0.0 or Gi[3 + a, b] != 0.0:
                    com = False
                elif a != b and Gi[3 + a, 3 + b] != 0.0:
                    com = False
        if com:
            mask |= 1 << i
    return mask


@_jit
def newton_euler_row(C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F):
    """One row of the recursion. q, qd, qdd, tau: (n,); T: (n, 12); V, Vd, F: (n, 6)."""
    _newton_euler(C, k, A, G, _com_mask(G), Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F)


@_jit
def _newton_euler(C, k, A, G, com, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F):
    """:func:`newton_euler_row`, told which G_i are diag(I, m 1) by ``com = _com_mask(G)``."""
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
        # T_{i,i-1} = C0 + sin C1 + cos C2 + q C3, where C3 (a prismatic or helical joint's
        # travel) only moves p, entries 3, 7, 11 of [R | p].
        for e in range(12):
            Ti[e] = Ci[0, e] + s * Ci[1, e] + c * Ci[2, e]
        Ti[3] += qi * Ci[3, 3]
        Ti[7] += qi * Ci[3, 7]
        Ti[11] += qi * Ci[3, 11]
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
        w0, w1, w2, v0, v1, v2 = Vi[0], Vi[1], Vi[2], Vi[3], Vi[4], Vi[5]
        # P = G_i V_i (momentum); F_i += G_i Vdot_i - ad_{V_i}^T P
        if com >> i & 1:
            # G_i = diag(I, m 1): P = (I w, m v), G_i Vdot_i = (I dw, m dv)
            mass = Gi[3, 3]
            P0 = Gi[0, 0] * w0 + Gi[0, 1] * w1 + Gi[0, 2] * w2
            P1 = Gi[1, 0] * w0 + Gi[1, 1] * w1 + Gi[1, 2] * w2
            P2 = Gi[2, 0] * w0 + Gi[2, 1] * w1 + Gi[2, 2] * w2
            P3 = mass * v0
            P4 = mass * v1
            P5 = mass * v2
            m0 += Gi[0, 0] * Vdi[0] + Gi[0, 1] * Vdi[1] + Gi[0, 2] * Vdi[2]
            m1 += Gi[1, 0] * Vdi[0] + Gi[1, 1] * Vdi[1] + Gi[1, 2] * Vdi[2]
            m2 += Gi[2, 0] * Vdi[0] + Gi[2, 1] * Vdi[1] + Gi[2, 2] * Vdi[2]
            f0 += mass * Vdi[3]
            f1 += mass * Vdi[4]
            f2 += mass * Vdi[5]
        else:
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


@_jit
def newton_euler_span(C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, dump,
                      lo, hi):
    """Rows lo..hi-1, serially (nogil when compiled: threads may run spans side by side).

    With ``dump`` the per-link arrays have N rows and rows lo..hi-1 are filled; without
    it they are ignored and the span uses scratch of its own, O(n).
    """
    n = q.shape[1]
    per_row_ftip = ftip.shape[0] > 1
    com = _com_mask(G)
    if dump:
        Ts, Vs, Vds, Fs = T, V, Vd, F
    else:
        Ts = np.empty((1, n, 12))
        Vs = np.empty((1, n, 6))
        Vds = np.empty((1, n, 6))
        Fs = np.empty((1, n, 6))
    for r in range(lo, hi):
        j = r if dump else 0
        _newton_euler(C, k, A, G, com, Ttip, q[r], qd[r], qdd[r], vdot0,
                      ftip[r] if per_row_ftip else ftip[0], tau[r], Ts[j], Vs[j], Vds[j], Fs[j])


@_pjit
def newton_euler_rows(C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F,
                      dump, nchunks):
    """All rows, split into ``nchunks`` contiguous spans run in parallel by numba's threads.

    (rnea itself runs :func:`newton_euler_span` in Python threads, see
    :func:`rnea.dynamics._run`: no OpenMP layer to load, no spinning workers.)
    """
    N = q.shape[0]
    for b in prange(nchunks):
        newton_euler_span(C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, dump,
                          b * N // nchunks, (b + 1) * N // nchunks)

# ---------------------------------------------------------------------------------------
# The rest of the dynamics, from the same recursion (library side: rnea.derived). Each term
# is newton_euler_row with chosen inputs: column j of M(q) is ID(q, 0, e_j) without gravity
# or tip wrench, the bias h(q, qd) = ID(q, qd, 0) with both, and forward dynamics solves
# (M + diag(armature)) qdd = tau - h - friction(qd) row by row.
#
# Extra layout: armature, viscous, coulomb, vscale (n,) joint terms; Mq (N, n, n) out;
# tau (N, n) in for forward dynamics; ok (N,) uint8 out, 0 where M is not positive definite.


@_jit
def friction_torque(viscous, coulomb, vscale, qd):
    """viscous qd + coulomb tanh(qd / vscale): on scalars (compiled) or numpy arrays.

    tanh instead of sign(qd) keeps forward dynamics Lipschitz in qd, so that an ODE solver
    can pass through qd = 0; the Coulomb torque is 76 % of F_c at qd = vscale, 99.5 % at 3x.
    """
    return viscous * qd + coulomb * np.tanh(qd / vscale)


@_jit
def _mass_matrix_row(C, k, A, G, Ttip, q, armature, Mq, zero, e, zero6, tau, T, V, Vd, F):
    """Mq (n, n) = M(q) + diag(armature), column j = ID(q, 0, e_j) with Vdot_0 = F_tip = 0.

    ``zero`` and ``e`` (n,) and ``zero6`` (6,) must hold zeros; they are left so.
    """
    n = q.shape[0]
    for j in range(n):
        e[j] = 1.0
        newton_euler_row(C, k, A, G, Ttip, q, zero, e, zero6, zero6, tau, T, V, Vd, F)
        e[j] = 0.0
        for i in range(n):
            Mq[i, j] = tau[i]
        Mq[j, j] += armature[j]


@_jit
def _cholesky_solve(Mq, b, x):
    """x = Mq^-1 b for symmetric positive-definite Mq (n, n); False if it is not.

    Written out because numba's np.linalg needs SciPy's LAPACK at run time and n is small.
    Reads the lower triangle of Mq and overwrites it with the Cholesky factor L.
    """
    n = b.shape[0]
    for j in range(n):
        s = Mq[j, j]
        for p in range(j):
            s -= Mq[j, p] * Mq[j, p]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        Mq[j, j] = d
        for i in range(j + 1, n):
            s = Mq[i, j]
            for p in range(j):
                s -= Mq[i, p] * Mq[j, p]
            Mq[i, j] = s / d
    for i in range(n):
        s = b[i]
        for p in range(i):
            s -= Mq[i, p] * x[p]
        x[i] = s / Mq[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for p in range(i + 1, n):
            s -= Mq[p, i] * x[p]
        x[i] = s / Mq[i, i]
    return True


@_jit
def _forward_row(C, k, A, G, Ttip, q, qd, tau, vdot0, ftip, armature, viscous, coulomb,
                 vscale, qdd, Mq, zero, e, zero6, h, T, V, Vd, F):
    """qdd (n,) = (M + diag(armature))^-1 (tau - ID(q, qd, 0, F_tip) - friction(qd)).

    False (qdd untouched) if the matrix is not positive definite. Scratch as in
    :func:`_mass_matrix_row`, plus ``h`` (n,).
    """
    n = q.shape[0]
    _mass_matrix_row(C, k, A, G, Ttip, q, armature, Mq, zero, e, zero6, h, T, V, Vd, F)
    newton_euler_row(C, k, A, G, Ttip, q, qd, zero, vdot0, ftip, h, T, V, Vd, F)
    for i in range(n):
        h[i] = tau[i] - h[i] - friction_torque(viscous[i], coulomb[i], vscale[i], qd[i])
    return _cholesky_solve(Mq, h, qdd)


@_pjit
def mass_matrix_rows(C, k, A, G, Ttip, q, armature, Mq, nchunks):
    """Mq[r] = M(q[r]) + diag(armature) for all rows, in ``nchunks`` parallel blocks."""
    N = q.shape[0]
    n = q.shape[1]
    for b in prange(nchunks):
        lo = b * N // nchunks
        hi = (b + 1) * N // nchunks
        zero = np.zeros(n)
        e = np.zeros(n)
        zero6 = np.zeros(6)
        tau = np.empty(n)
        T = np.empty((n, 12))
        V = np.empty((n, 6))
        Vd = np.empty((n, 6))
        F = np.empty((n, 6))
        for r in range(lo, hi):
            _mass_matrix_row(C, k, A, G, Ttip, q[r], armature, Mq[r], zero, e, zero6, tau,
                             T, V, Vd, F)


@_pjit
def forward_dynamics_rows(C, k, A, G, Ttip, q, qd, tau, vdot0, ftip, armature, viscous,
                          coulomb, vscale, qdd, ok, nchunks):
    """qdd[r] from (q[r], qd[r], tau[r], ftip[r] or ftip[0]) for all rows; ok[r] = 0 and
    qdd[r] = NaN where the mass matrix is not positive definite."""
    N = q.shape[0]
    n = q.shape[1]
    per_row_ftip = ftip.shape[0] > 1
    for b in prange(nchunks):
        lo = b * N // nchunks
        hi = (b + 1) * N // nchunks
        Mq = np.empty((n, n))
        zero = np.zeros(n)
        e = np.zeros(n)
        zero6 = np.zeros(6)
        h = np.empty(n)
        T = np.empty((n, 12))
        V = np.empty((n, 6))
        Vd = np.empty((n, 6))
        F = np.empty((n, 6))
        for r in range(lo, hi):
            good = _forward_row(C, k, A, G, Ttip, q[r], qd[r], tau[r], vdot0,
                                ftip[r] if per_row_ftip else ftip[0], armature, viscous,
                                coulomb, vscale, qdd[r], Mq, zero, e, zero6, h, T, V, Vd, F)
            ok[r] = 1 if good else 0
            if not good:
                for i in range(n):
                    qdd[r, i] = np.nan


@_jit
def _failure(q, qd):
    """Why forward dynamics failed at (q, qd): 2 for a non-finite state, else 1 (M not PD)."""
    for i in range(q.shape[0]):
        if not (np.isfinite(q[i]) and np.isfinite(qd[i])):
            return 2
    return 1


@_jit
def simulate_rows(C, k, A, G, Ttip, t, tau, ftip, vdot0, armature, viscous, coulomb, vscale,
                  dt, q, qd, qdd):
    """Integrate (q, qd) from the state (q[0], qd[0]) at t[0] through the stamps t (K,).

    Between t[r] and t[r+1] the torque tau[r] (and the tip wrench ftip[r], or ftip[0] for
    all) is held; classical RK4 with equal substeps of at most ``dt``. Fills q[1:], qd[1:]
    and qdd (K, n), qdd[r] being the acceleration at t[r] under tau[r]. Returns
    (status, row, time): (0, K, t[-1]) when done; (1, r, time) if the mass matrix is not
    positive definite at ``time`` on the way from row r; (2, r, time) if the state is not
    finite there (the integration diverged).
    """
    K = t.shape[0]
    n = q.shape[1]
    per_row_ftip = ftip.shape[0] > 1
    Mq = np.empty((n, n))
    zero = np.zeros(n)
    e = np.zeros(n)
    zero6 = np.zeros(6)
    h = np.empty(n)
    T = np.empty((n, 12))
    V = np.empty((n, 6))
    Vd = np.empty((n, 6))
    F = np.empty((n, 6))
    cq = np.empty(n)  # state at the start of the substep
    cv = np.empty(n)
    sq = np.empty(n)  # state at the current stage
    sv = np.empty(n)
    a = np.empty(n)  # acceleration at the current stage
    dq = np.empty(n)  # weighted sums of the stage slopes
    dv = np.empty(n)
    for r in range(K):
        f = ftip[r] if per_row_ftip else ftip[0]
        if not _forward_row(C, k, A, G, Ttip, q[r], qd[r], tau[r], vdot0, f, armature,
                            viscous, coulomb, vscale, qdd[r], Mq, zero, e, zero6, h,
                            T, V, Vd, F):
            return 1, r, t[r]
        if r == K - 1:
            break
        span = t[r + 1] - t[r]
        # The factor keeps span = 10 dt from becoming 11 substeps through rounding.
        m = int(np.ceil(span / dt * (1.0 - 1e-12)))
        if m < 1:
            m = 1
        hs = span / m
        for i in range(n):
            cq[i] = q[r, i]
            cv[i] = qd[r, i]
            a[i] = qdd[r, i]
        for s in range(m):
            tnow = t[r] + s * hs
            if s > 0 and not _forward_row(C, k, A, G, Ttip, cq, cv, tau[r], vdot0, f,
                                          armature, viscous, coulomb, vscale, a, Mq, zero,
                                          e, zero6, h, T, V, Vd, F):
                return _failure(cq, cv), r, tnow
            # Classical RK4: slopes k1 at (cq, cv), k2 and k3 at half steps, k4 at a full
            # step; dq, dv gather k1 + 2 k2 + 2 k3, k4 is added last.
            for i in range(n):
                dq[i] = cv[i]
                dv[i] = a[i]
                sq[i] = cq[i] + 0.5 * hs * cv[i]
                sv[i] = cv[i] + 0.5 * hs * a[i]
            for stage in range(3):  # stages 2, 3 and 4
                if not _forward_row(C, k, A, G, Ttip, sq, sv, tau[r], vdot0, f, armature,
                                    viscous, coulomb, vscale, a, Mq, zero, e, zero6, h,
                                    T, V, Vd, F):
                    return _failure(sq, sv), r, tnow
                if stage == 2:
                    break
                step = 0.5 * hs if stage == 0 else hs
                for i in range(n):
                    dq[i] += 2.0 * sv[i]
                    dv[i] += 2.0 * a[i]
                    sq[i] = cq[i] + step * sv[i]
                    sv[i] = cv[i] + step * a[i]
            for i in range(n):
                cq[i] += hs / 6.0 * (dq[i] + sv[i])
                cv[i] += hs / 6.0 * (dv[i] + a[i])
        finite = True
        for i in range(n):
            q[r + 1, i] = cq[i]
            qd[r + 1, i] = cv[i]
            if not (np.isfinite(cq[i]) and np.isfinite(cv[i])):
                finite = False
        if not finite:
            return 2, r + 1, t[r + 1]
    return 0, K, t[K - 1]
