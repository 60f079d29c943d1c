"""The recursive Newton–Euler recursion: the one kernel of rnea.

Everything rnea computes (torques, dumps, and the quantities derived from them) is this
recursion, per trajectory row, in the Modern Robotics formulation, on a kinematic tree
(link i's parent lambda(i) < i, 0 the base; a chain when lambda(i) = i - 1):

    T_{i,lambda(i)} = exp(-[A_i] q_i) M_{lambda(i),i}^-1
    V_i       = Ad_{T_{i,lambda(i)}} V_{lambda(i)} + A_i qd_i
    Vdot_i    = Ad_{T_{i,lambda(i)}} Vdot_{lambda(i)} + ad_{V_i} A_i qd_i + A_i qdd_i
    F_i       = sum over the children c of i of Ad_{T_{c,i}}^T F_c
                + [i is the tip link t] Ad_{T_{n+1,t}}^T F_tip
                + G_i Vdot_i - ad_{V_i}^T (G_i V_i) - Ad_{T_{0,i}}^T Fext_i
    tau_i     = F_i^T A_i

with V_0 = 0, Vdot_0 = (0, -gravity), F_tip the wrench the end-effector applies to the
environment in {n+1}, T_{n+1,t} a constant, and Fext_i the load acting on link i, a
wrench (m, f) in {0} about its origin (so it lowers the torque F_tip would raise); the
pose T_{0,i} of {i} is composed along the tree (T_{i,0} = T_{i,lambda(i)} T_{lambda(i),0})
only when there are loads.

Backward pass. Links are finished from n down to 1 (children before parents, since
lambda(i) < i); F[i] is link i's accumulator. First the tip's share goes into F[t]; each
finished link then pushes Ad_{T_{i,lambda(i)}}^T F_i into F[lambda(i)]. The first share a
link receives is assigned and the others added (:func:`plan`'s ``first``), links that get
none start at zero, and with loads every accumulator starts at -Ad^T Fext_i and every share
is added. So a chain without loads does exactly the operations it did before trees, in the
same order: F_i = Ad_{T_{i+1,i}}^T F_{i+1} + (G_i Vdot_i - ad^T ...), the same bits.

A floating base (``Gb``, the base's spatial inertia in {b}, any symmetric 6x6: {b} need
not be at its centre of mass). Slot 0 is then the base body {b}, moving: per row its pose
T_sb (x, y, z and a unit quaternion qw, qx, qy, qz), body twist V_b = (w_b, v_b) and its
component-wise derivative give

    V_0 = V_b,   Vdot_0 = (dw_b, dv_b - R_sb^T g),   X_0 = T_{b,s}
    F_b = sum over the root links c of Ad_{T_{c,b}}^T F_c + G_b Vdot_0
          - ad_{V_0}^T (G_b V_0) - Ad_{T_{s,b}}^T Fext_b

with gravity g in the world {s} entered, as on a fixed base, as an acceleration of the
base, now expressed in {b}; the link poses in {s} (for the loads) compose from X_0; F_b,
the residual wrench (m, f) on {b} in {b}, is what would have to act on the base for the
motion (zero for a free body under the given loads), and the root links push into F[0] as
any link into its parent. With V_b = 0, dV_b = 0 and the identity pose, Vdot_0 is
(0, -g) exactly and the joint torques are the fixed base's bits. The mass matrix and
forward dynamics take the n + 6 coordinates (V_b, qd), the base first.

M(q), forward dynamics and simulate here (:func:`mass_matrix_rows`,
:func:`forward_dynamics_rows`, :func:`simulate_rows`, :func:`simulate_floating_rows`) are n + 1
recursions per row and a Cholesky solve: the definitions, kept as the tests' independent check
of the composite-rigid-body and articulated-body algorithms that rnea computes them with
(:mod:`rnea.kernel.crba`, :mod:`rnea.kernel.aba`, and the core's algorithms.hpp).

The source is plain Python on scalars (one row, "lane", at a time in each loop) so that it
reads like the equations. It is the reference: interpreted (for a handful of rows, in the
tests, by ``compiled=False``, and on sympy symbols in :mod:`rnea.symbolic`), and ported
operation for operation to C++ in ``src/rnea/_core/kernel.hpp`` and ``drivers.cpp`` (the
compiled core, :mod:`rnea.core`), which gives its bits: IEEE operations in the same
order, no fused multiply-adds, the same sin and cos (:func:`_sincos`) and libm's tanh.

Rows side by side ("lanes"). :func:`_newton_euler` runs the recursion on up to ``LANES``
rows at once, each equation a loop over the rows. The loops have no dependence from one row
to the next, so the C++ compiler turns each into SIMD code.

Constants (:attr:`rnea.model.Model.kernel_constants`, C-contiguous; float64 but for parent):
    C       (n, 4, 12)  T_{i,lambda(i)} = C[i,0] + sin(k_i q_i) C[i,1] + cos(k_i q_i) C[i,2]
                        + q_i C[i,3], each a 3x4 [R | p] flattened row-major, from
                        M_{lambda(i),i} = M_{lambda(i)}^-1 M_i
    k       (n,)        |w_i| of the joint screw (0 for a prismatic joint)
    A       (n, 6)      joint screws in {i}
    G       (n, 6, 6)   spatial inertias in {i}
    Ttip    (12,)       T_{n+1,t} = M_{n+1}^-1 M_t as [R | p], t the tip link
    parent  (n,) int32  lambda(j) of joint j, 0-based, -1 the base (parent[j] < j)
    tip     int         t, the link {n+1} is attached to, 0-based
(a :class:`rnea.model.model.KernelConstants`), and for a floating base Gb (6, 6) (:attr:`Model.base_G`).
:func:`plan` derives the control flow from them once per call (a :class:`Plan`: the
COM-inertia mask, first-share flags, bare links; the base's inertia and its mask).

Floating-base rows (:class:`Base`): pose (N, 7), twist (N, 6), dtwist (N, 6), g (3,).

Workspace (:func:`workspace`, a :class:`Workspace`), B = ``LANES``, slots numbered as the
links, 0 the base and n+1 the tip: joint j of the code is link i = j + 1 of the equations,
p = parent[j] + 1.
    q, qd, qdd, tau  (n, B)       joint values per lane (tau out)
    s, c             (B,)         scratch for sin, cos
    T                (n+2, 12, B) T[i] = T_{i,p} (out, 1..n); T[n+1] = T_{n+1,t} (in)
    V, Vd            (n+2, 6, B)  V_i, Vdot_i (out, 1..n); V[0], Vd[0] = V_0, Vdot_0 (in)
    F                (n+2, 6, B)  F_i (accumulator, then out, 1..n); F[n+1] = F_tip (in);
                                  F[0] = F_b (out, floating base)
    X                (n+1, 12, B) X[i] = T_{i,0} (only with loads); X[0] = T_{b,s} (in,
                                  floating base)
    Fe               (n, 6, B)    Fext of joint j's link, (m, f) in {0} (in, with loads)
    Fb               (6, B)       Fext of the floating base (in, with loads)
"""

from math import cos, floor, isfinite, nan, sin, sqrt, tanh
from typing import NamedTuple

import numpy as np

#: Rows computed side by side: one SIMD loop per equation, over at most this many rows.
LANES = 72


class Workspace(NamedTuple):
    """The lanes of one call of :func:`_newton_euler` (see the module docstring)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    s: np.ndarray
    c: np.ndarray
    T: np.ndarray
    V: np.ndarray
    Vd: np.ndarray
    F: np.ndarray
    tau: np.ndarray
    X: np.ndarray
    Fe: np.ndarray
    Fb: np.ndarray


class Plan(NamedTuple):
    """The control flow of the recursion for one model (:func:`plan`)."""

    com: int
    parent: list
    tip: int
    first: list
    bare: list
    Gb: np.ndarray | None  # the base's inertia in {b}: None for a fixed base
    base_com: bool  # Gb = diag(I, m 1): the short products


# sin and cos by Cody-Waite reduction by pi/2 in three parts and fdlibm's polynomials on
# [-pi/4, pi/4]: straight-line arithmetic that vectorises (libm's sin and cos are calls,
# one lane at a time). Within 2 ulp for |x| <= SINCOS_LIMIT; beyond it, and for inf and
# NaN, libm's. The core's sincos.hpp does the same operations in the same order.
SINCOS_LIMIT = 1e5
_PIO2_1 = 1.57079632673412561417e00  # pi/2 = _PIO2_1 + _PIO2_2 + _PIO2_2T
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_INVPIO2 = 6.36619772367581382433e-01


def _sincos(x):
    """(sin x, cos x) for |x| <= SINCOS_LIMIT, branch-free."""
    n = floor(x * _INVPIO2 + 0.5)
    r = x - n * _PIO2_1
    w = n * _PIO2_2
    y = r - w
    y = y - (n * _PIO2_2T - ((r - y) - w))
    z = y * y
    sp = y + y * z * (
        -1.66666666666666324348e-01
        + z
        * (
            8.33333333332248946124e-03
            + z
            * (
                -1.98412698298579493134e-04
                + z
                * (
                    2.75573137070700676789e-06
                    + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)
                )
            )
        )
    )
    cp = (
        1.0
        - 0.5 * z
        + z
        * z
        * (
            4.16666666666666019037e-02
            + z
            * (
                -1.38888888888741095749e-03
                + z
                * (
                    2.48015872894767294178e-05
                    + z
                    * (
                        -2.75573143513906633035e-07
                        + z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)
                    )
                )
            )
        )
    )
    quadrant = int(n) & 3
    s = cp if quadrant & 1 else sp
    c = sp if quadrant & 1 else cp
    if quadrant & 2:
        s = -s
    if (quadrant + 1) & 2:
        c = -c
    return s, c


def _sincos_lanes(k, q, s, c, nl):
    """s[r], c[r] = sin(k q[r]), cos(k q[r]) for r < nl (:mod:`rnea.symbolic` puts sympy's
    sin and cos in its place)."""
    for r in range(nl):
        x = k * q[r]
        s[r], c[r] = _sincos(x if abs(x) <= SINCOS_LIMIT else 0.0)
    for r in range(nl):  # a loop of its own: the one above stays branch-free
        x = k * q[r]
        if not abs(x) <= SINCOS_LIMIT:
            if isfinite(x):
                s[r] = sin(x)
                c[r] = cos(x)
            else:  # inf or NaN: NaN, as from libm (math.sin would raise)
                s[r] = c[r] = nan


def _ad_t(T, r, x0, x1, x2, y0, y1, y2):
    """Ad_T (x, y) for lane r of T = [R | p] (12, B): (R x, p x R x + R y)."""
    a0 = T[0, r] * x0 + T[1, r] * x1 + T[2, r] * x2
    a1 = T[4, r] * x0 + T[5, r] * x1 + T[6, r] * x2
    a2 = T[8, r] * x0 + T[9, r] * x1 + T[10, r] * x2
    b0 = T[0, r] * y0 + T[1, r] * y1 + T[2, r] * y2
    b1 = T[4, r] * y0 + T[5, r] * y1 + T[6, r] * y2
    b2 = T[8, r] * y0 + T[9, r] * y1 + T[10, r] * y2
    p0, p1, p2 = T[3, r], T[7, r], T[11, r]
    return (a0, a1, a2, p1 * a2 - p2 * a1 + b0, p2 * a0 - p0 * a2 + b1, p0 * a1 - p1 * a0 + b2)


def _ad_t_transpose(T, r, m0, m1, m2, f0, f1, f2):
    """Ad_T^T (m, f) for lane r of T = [R | p] (12, B): (R^T (m - p x f), R^T f)."""
    p0, p1, p2 = T[3, r], T[7, r], T[11, r]
    u0 = m0 - (p1 * f2 - p2 * f1)
    u1 = m1 - (p2 * f0 - p0 * f2)
    u2 = m2 - (p0 * f1 - p1 * f0)
    return (
        T[0, r] * u0 + T[4, r] * u1 + T[8, r] * u2,
        T[1, r] * u0 + T[5, r] * u1 + T[9, r] * u2,
        T[2, r] * u0 + T[6, r] * u1 + T[10, r] * u2,
        T[0, r] * f0 + T[4, r] * f1 + T[8, r] * f2,
        T[1, r] * f0 + T[5, r] * f1 + T[9, r] * f2,
        T[2, r] * f0 + T[6, r] * f1 + T[10, r] * f2,
    )


def _get6(X, r):
    return X[0, r], X[1, r], X[2, r], X[3, r], X[4, r], X[5, r]


def _com_inertia(Gi, x0, x1, x2, y0, y1, y2):
    """G (x, y) for G = diag(I, m 1), the inertia of a frame at the centre of mass."""
    m = Gi[3, 3]
    return (
        Gi[0, 0] * x0 + Gi[0, 1] * x1 + Gi[0, 2] * x2,
        Gi[1, 0] * x0 + Gi[1, 1] * x1 + Gi[1, 2] * x2,
        Gi[2, 0] * x0 + Gi[2, 1] * x1 + Gi[2, 2] * x2,
        m * y0,
        m * y1,
        m * y2,
    )


def _full_inertia(Gi, x0, x1, x2, y0, y1, y2):
    """G (x, y) for any 6x6 G."""
    return (
        Gi[0, 0] * x0
        + Gi[0, 1] * x1
        + Gi[0, 2] * x2
        + Gi[0, 3] * y0
        + Gi[0, 4] * y1
        + Gi[0, 5] * y2,
        Gi[1, 0] * x0
        + Gi[1, 1] * x1
        + Gi[1, 2] * x2
        + Gi[1, 3] * y0
        + Gi[1, 4] * y1
        + Gi[1, 5] * y2,
        Gi[2, 0] * x0
        + Gi[2, 1] * x1
        + Gi[2, 2] * x2
        + Gi[2, 3] * y0
        + Gi[2, 4] * y1
        + Gi[2, 5] * y2,
        Gi[3, 0] * x0
        + Gi[3, 1] * x1
        + Gi[3, 2] * x2
        + Gi[3, 3] * y0
        + Gi[3, 4] * y1
        + Gi[3, 5] * y2,
        Gi[4, 0] * x0
        + Gi[4, 1] * x1
        + Gi[4, 2] * x2
        + Gi[4, 3] * y0
        + Gi[4, 4] * y1
        + Gi[4, 5] * y2,
        Gi[5, 0] * x0
        + Gi[5, 1] * x1
        + Gi[5, 2] * x2
        + Gi[5, 3] * y0
        + Gi[5, 4] * y1
        + Gi[5, 5] * y2,
    )


def _backward_lanes(inertia, Gi, a, i, p, assign, nl, T, V, Vd, F, tau, floating=False):
    """Lanes 0..nl-1 of link i: F_i = F[i] + G_i Vdot_i - ad_{V_i}^T (G_i V_i) with F[i]
    holding the sum of what its children, the tip and the loads contribute, then
    tau_{i-1} = F_i^T A_i (joint i - 1 of the code), and F_i's share Ad_{T_{i,p}}^T F_i
    assigned (first contributor) or added to the parent's F[p] (for p = 0, the base, only
    when it is ``floating``).

    ``inertia(Gi, w, v)`` is the product G_i (w, v): one function per call, so that the loop
    has no branch and vectorises.
    """
    Fi, Fp, Ti = F[i], F[p], T[i]
    for r in range(nl):
        w0, w1, w2, v0, v1, v2 = _get6(V[i], r)
        P0, P1, P2, P3, P4, P5 = inertia(Gi, w0, w1, w2, v0, v1, v2)
        x0, x1, x2, y0, y1, y2 = _get6(Vd[i], r)
        g0, g1, g2, g3, g4, g5 = inertia(Gi, x0, x1, x2, y0, y1, y2)
        m0, m1, m2, f0, f1, f2 = _get6(Fi, r)
        # -ad_V^T P = (w x P_m + v x P_f, w x P_f)
        m0 += g0 + w1 * P2 - w2 * P1 + v1 * P5 - v2 * P4
        m1 += g1 + w2 * P0 - w0 * P2 + v2 * P3 - v0 * P5
        m2 += g2 + w0 * P1 - w1 * P0 + v0 * P4 - v1 * P3
        f0 += g3 + w1 * P5 - w2 * P4
        f1 += g4 + w2 * P3 - w0 * P5
        f2 += g5 + w0 * P4 - w1 * P3
        Fi[0, r], Fi[1, r], Fi[2, r] = m0, m1, m2
        Fi[3, r], Fi[4, r], Fi[5, r] = f0, f1, f2
        tau[i - 1, r] = m0 * a[0] + m1 * a[1] + m2 * a[2] + f0 * a[3] + f1 * a[4] + f2 * a[5]
        if p or floating:
            _push(Fp, r, assign, _ad_t_transpose(Ti, r, m0, m1, m2, f0, f1, f2))


def _base_lanes(inertia, Gb, nl, V, Vd, F):
    """Lanes 0..nl-1 of a floating base: F_b = F[0] + G_b Vdot_0 - ad_{V_0}^T (G_b V_0), the
    wrench that must act on the base for the motion (its residual), in {b}; as
    :func:`_backward_lanes` without a joint or a parent."""
    F0 = F[0]
    for r in range(nl):
        w0, w1, w2, v0, v1, v2 = _get6(V[0], r)
        P0, P1, P2, P3, P4, P5 = inertia(Gb, w0, w1, w2, v0, v1, v2)
        x0, x1, x2, y0, y1, y2 = _get6(Vd[0], r)
        g0, g1, g2, g3, g4, g5 = inertia(Gb, x0, x1, x2, y0, y1, y2)
        m0, m1, m2, f0, f1, f2 = _get6(F0, r)
        m0 += g0 + w1 * P2 - w2 * P1 + v1 * P5 - v2 * P4
        m1 += g1 + w2 * P0 - w0 * P2 + v2 * P3 - v0 * P5
        m2 += g2 + w0 * P1 - w1 * P0 + v0 * P4 - v1 * P3
        f0 += g3 + w1 * P5 - w2 * P4
        f1 += g4 + w2 * P3 - w0 * P5
        f2 += g5 + w0 * P4 - w1 * P3
        F0[0, r], F0[1, r], F0[2, r] = m0, m1, m2
        F0[3, r], F0[4, r], F0[5, r] = f0, f1, f2


def _push(Fp, r, assign, w):
    """Lane r of the accumulator Fp (6, B) = w (assign) or += w."""
    if assign:
        for e in range(6):
            Fp[e, r] = w[e]
    else:
        for e in range(6):
            Fp[e, r] += w[e]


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
                if (
                    Gi[a, 3 + b] != 0.0
                    or Gi[3 + a, b] != 0.0
                    or (a != b and Gi[3 + a, 3 + b] != 0.0)
                ):
                    com = False
        if com:
            mask |= 1 << i
    return mask


def plan(G, parent=None, tip=None, Gb=None):
    """The per-model constants of the recursion's control flow, computed once per call:
    a :class:`Plan` (com, parent, tip, first, bare, Gb, base_com).

    com: :func:`_com_mask`. parent: list of lambda(j) per joint j (0-based, -1 the base;
    None: a chain). tip: the tip link (None: the last). The backward pass visits links
    from the last to the first, after the tip's wrench; the first contribution to a link's
    accumulator is assigned, the others added (so a chain does exactly one assignment and
    no addition per link, as before trees): first[j] says link j's push into its parent
    is the first. bare: the links nothing contributes to (leaves without the tip), whose
    accumulator starts at zero. Gb: the base's spatial inertia (6, 6) in {b} for a floating
    base, whose accumulator F[0] then takes the pushes of the root links as any link's
    (link 0 is one of them, so the base is never bare); None for a fixed base.
    """
    n = G.shape[0]
    par = list(range(-1, n - 1)) if parent is None else [int(x) for x in parent]
    tip = n - 1 if tip is None else int(tip)
    has = [False] * n
    has[tip] = True  # the tip's wrench comes first
    has_base = False
    first = [False] * n
    for j in range(n - 1, -1, -1):
        if par[j] >= 0:
            first[j] = not has[par[j]]
            has[par[j]] = True
        elif Gb is not None:
            first[j] = not has_base
            has_base = True
    bare = [j for j in range(n) if not has[j]]
    base_com = Gb is not None and _com_mask(np.asarray(Gb)[None]) == 1
    return Plan(_com_mask(G), par, tip, first, bare, Gb, base_com)


def _compose(Ti, Xp, Xi, nl):
    """Xi = Ti Xp on lanes 0..nl-1, 3x4 [R | p] each: (R_T R_X, R_T p_X + p_T)."""
    for a in range(3):
        for b in range(4):
            e = 4 * a + b
            for r in range(nl):
                x = (
                    Ti[4 * a, r] * Xp[b, r]
                    + Ti[4 * a + 1, r] * Xp[4 + b, r]
                    + Ti[4 * a + 2, r] * Xp[8 + b, r]
                )
                Xi[e, r] = x + Ti[e, r] if b == 3 else x


def _load_lanes(Xi, fe, Fi, nl):
    """Fi = -(the load fe (6, B), a wrench (m, f) about the origin of {0} in {0}, in {i}):
    with Xi = T_{i,0} = [R | p], f_i = R f, m_i = R m + p x f_i (Ad_{T_{0,i}}^T)."""
    for r in range(nl):
        f0, f1, f2, m0, m1, m2 = _ad_t(
            Xi, r, fe[3, r], fe[4, r], fe[5, r], fe[0, r], fe[1, r], fe[2, r]
        )
        Fi[0, r], Fi[1, r], Fi[2, r] = -m0, -m1, -m2
        Fi[3, r], Fi[4, r], Fi[5, r] = -f0, -f1, -f2


def _newton_euler(C, k, A, G, pl, loads, nl, q, qd, qdd, s, c, T, V, Vd, F, tau, X, Fe, Fb):
    """The recursion on lanes 0..nl-1 of a workspace (see the module docstring).

    Reads q, qd, qdd, T[n+1], V[0], Vd[0], F[n+1] and, with ``loads``, Fe; writes T, V, Vd,
    F at slots 1..n and tau (and X with loads). ``pl = plan(G, parent, tip, Gb)``. With a
    floating base (pl.Gb) it also reads X[0] = T_{b,s} and, with loads, Fb, and writes F[0],
    the base's residual wrench.
    """
    com, parent, tip, first, bare = pl.com, pl.parent, pl.tip, pl.first, pl.bare
    floating = pl.Gb is not None
    n = q.shape[0]
    # Forward: twists and accelerations from the base outward, each from its parent's.
    for i in range(1, n + 1):
        j = i - 1
        p = parent[j] + 1
        a = A[j]
        Cj = C[j]
        Ti = T[i]
        _sincos_lanes(k[j], q[j], s, c, nl)
        # T_{i,p} = C0 + sin C1 + cos C2 + q C3
        for e in range(12):
            c0, c1, c2, c3 = Cj[0, e], Cj[1, e], Cj[2, e], Cj[3, e]
            for r in range(nl):
                Ti[e, r] = c0 + s[r] * c1 + c[r] * c2 + q[j, r] * c3
        for r in range(nl):
            qdi = qd[j, r]
            qddi = qdd[j, r]
            # V_i = Ad_{T_{i,p}} V_p + A_i qd_i
            x0, x1, x2, y0, y1, y2 = _get6(V[p], r)
            w0, w1, w2, v0, v1, v2 = _ad_t(Ti, r, x0, x1, x2, y0, y1, y2)
            w0 += a[0] * qdi
            w1 += a[1] * qdi
            w2 += a[2] * qdi
            v0 += a[3] * qdi
            v1 += a[4] * qdi
            v2 += a[5] * qdi
            V[i, 0, r], V[i, 1, r], V[i, 2, r] = w0, w1, w2
            V[i, 3, r], V[i, 4, r], V[i, 5, r] = v0, v1, v2
            # Vdot_i = Ad_{T_{i,p}} Vdot_p + ad_{V_i} A_i qd_i + A_i qdd_i, where
            # ad_V A = (w x a_w, w x a_v + v x a_w)
            x0, x1, x2, y0, y1, y2 = _get6(Vd[p], r)
            dw0, dw1, dw2, dv0, dv1, dv2 = _ad_t(Ti, r, x0, x1, x2, y0, y1, y2)
            Vd[i, 0, r] = dw0 + (w1 * a[2] - w2 * a[1]) * qdi + a[0] * qddi
            Vd[i, 1, r] = dw1 + (w2 * a[0] - w0 * a[2]) * qdi + a[1] * qddi
            Vd[i, 2, r] = dw2 + (w0 * a[1] - w1 * a[0]) * qdi + a[2] * qddi
            Vd[i, 3, r] = dv0 + (w1 * a[5] - w2 * a[4] + v1 * a[2] - v2 * a[1]) * qdi + a[3] * qddi
            Vd[i, 4, r] = dv1 + (w2 * a[3] - w0 * a[5] + v2 * a[0] - v0 * a[2]) * qdi + a[4] * qddi
            Vd[i, 5, r] = dv2 + (w0 * a[4] - w1 * a[3] + v0 * a[1] - v1 * a[0]) * qdi + a[5] * qddi
        if loads:  # T_{i,0} = T_{i,p} T_{p,0}: the link poses, only for the loads
            if p or floating:  # X[0] = T_{b,s} for a floating base
                _compose(Ti, X[p], X[i], nl)
            else:
                for e in range(12):
                    for r in range(nl):
                        X[i, e, r] = Ti[e, r]

    # Backward: wrenches from the leaves inward. F[i] gathers what acts on link i from
    # outside it (minus the loads, plus its children's and the tip's shares); each link, once
    # finished, pushes its share into its parent's F. The accumulators start as minus the
    # loads (all contributions then added) or, without loads, with their first contribution
    # (see plan); links that get none start at zero.
    if loads:
        for j in range(n):
            _load_lanes(X[j + 1], Fe[j], F[j + 1], nl)
        if floating:
            _load_lanes(X[0], Fb, F[0], nl)
    else:
        zero = 0 if F.dtype == object else 0.0
        for j in bare:
            for e in range(6):
                for r in range(nl):
                    F[j + 1, e, r] = zero
    Ft = F[n + 1]
    for r in range(nl):
        x0, x1, x2, y0, y1, y2 = _get6(Ft, r)
        _push(F[tip + 1], r, not loads, _ad_t_transpose(T[n + 1], r, x0, x1, x2, y0, y1, y2))
    # A link at its centre of mass takes the short inertia products; the branch is per
    # link, outside the loops over lanes (inside, the compiler would not vectorise them).
    for i in range(n, 0, -1):
        j = i - 1
        inertia = _com_inertia if com >> j & 1 else _full_inertia
        _backward_lanes(
            inertia,
            G[j],
            A[j],
            i,
            parent[j] + 1,
            first[j] and not loads,
            nl,
            T,
            V,
            Vd,
            F,
            tau,
            floating,
        )
    if floating:  # the base last: its accumulator has all of the root links' shares
        _base_lanes(_com_inertia if pl.base_com else _full_inertia, pl.Gb, nl, V, Vd, F)


def workspace(n, B, dtype):
    """A :class:`Workspace` of B lanes for :func:`_newton_euler`.

    The drivers take float64 and LANES; :func:`newton_euler_row` one lane of any dtype
    (object for sympy).
    """
    return Workspace(
        np.empty((n, B), dtype),
        np.empty((n, B), dtype),
        np.empty((n, B), dtype),
        np.empty(B, dtype),
        np.empty(B, dtype),
        np.empty((n + 2, 12, B), dtype),
        np.empty((n + 2, 6, B), dtype),
        np.empty((n + 2, 6, B), dtype),
        np.empty((n + 2, 6, B), dtype),
        np.empty((n, B), dtype),
        np.empty((n + 1, 12, B), dtype),
        np.empty((n, 6, B), dtype),
        np.empty((6, B), dtype),
    )


def _set_ends(W, r, vdot0, ftip, Ttip):
    """Lane r's boundary values: V_0 = 0, Vdot_0 = vdot0 (6,), F_{n+1} = ftip (6,),
    T_{n+1,t} = Ttip (12,)."""
    T, V, Vd, F = W.T, W.V, W.Vd, W.F
    n1 = V.shape[0] - 1
    for e in range(6):
        V[0, e, r] = 0.0
        Vd[0, e, r] = vdot0[e]
        F[n1, e, r] = ftip[e]
    for e in range(12):
        T[n1, e, r] = Ttip[e]


def _set_base(W, r, pose, twist, dtwist, g):
    """Lane r's floating base, after :func:`_set_ends`: X[0] = T_{b,s} from the pose (7,)
    (x, y, z, qw, qx, qy, qz) of {b} in {s}, the quaternion normalised; V_0 = twist (6,),
    the body twist (w_b, v_b) in {b}; Vdot_0 = (dw_b, dv_b - R_sb^T g): dtwist (6,) its
    component-wise derivative, with gravity g (3,) in {s} entered as the base's acceleration.
    """
    X0, V, Vd = W.X[0], W.V, W.Vd
    x, y, z = pose[0], pose[1], pose[2]
    qw, qx, qy, qz = pose[3], pose[4], pose[5], pose[6]
    d = sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw / d, qx / d, qy / d, qz / d
    R00 = 1.0 - 2.0 * (qy * qy + qz * qz)
    R01 = 2.0 * (qx * qy - qz * qw)
    R02 = 2.0 * (qx * qz + qy * qw)
    R10 = 2.0 * (qx * qy + qz * qw)
    R11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    R12 = 2.0 * (qy * qz - qx * qw)
    R20 = 2.0 * (qx * qz - qy * qw)
    R21 = 2.0 * (qy * qz + qx * qw)
    R22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    # T_{b,s} = [R^T | -R^T p]
    X0[0, r], X0[1, r], X0[2, r] = R00, R10, R20
    X0[4, r], X0[5, r], X0[6, r] = R01, R11, R21
    X0[8, r], X0[9, r], X0[10, r] = R02, R12, R22
    X0[3, r] = -(R00 * x + R10 * y + R20 * z)
    X0[7, r] = -(R01 * x + R11 * y + R21 * z)
    X0[11, r] = -(R02 * x + R12 * y + R22 * z)
    for e in range(6):
        V[0, e, r] = twist[e]
    for e in range(3):
        Vd[0, e, r] = dtwist[e]
    Vd[0, 3, r] = dtwist[3] - (R00 * g[0] + R10 * g[1] + R20 * g[2])
    Vd[0, 4, r] = dtwist[4] - (R01 * g[0] + R11 * g[1] + R21 * g[2])
    Vd[0, 5, r] = dtwist[5] - (R02 * g[0] + R12 * g[1] + R22 * g[2])


def _set_loads(W, r, fext, floating=False):
    """Lane r's loads: fext (n, 6), wrenches (m, f) on each link in {0} about its origin;
    with a ``floating`` base (n + 1, 6), row 0 the load on the base."""
    Fe = W.Fe
    o = 1 if floating else 0
    for j in range(Fe.shape[0]):
        for e in range(6):
            Fe[j, e, r] = fext[j + o, e]
    if floating:
        for e in range(6):
            W.Fb[e, r] = fext[0, e]


def _run_lanes(C, k, A, G, pl, loads, W, nl):
    _newton_euler(C, k, A, G, pl, loads, nl, *W)


def newton_euler_row(
    C, k, A, G, Ttip, parent, tip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, fext=None
):
    """One row of the recursion on a fixed base. q, qd, qdd, tau: (n,); T: (n, 12); V, Vd,
    F: (n, 6); parent (n,) and tip as in :func:`plan` (None: a chain); fext None or (n, 6).

    Any dtype numpy can hold (object for sympy), with the interpreted kernel.
    """
    n = q.shape[0]
    W = workspace(n, 1, np.result_type(q.dtype, qd.dtype, qdd.dtype, ftip.dtype, vdot0.dtype))
    W.q[:, 0], W.qd[:, 0], W.qdd[:, 0] = q, qd, qdd
    _set_ends(W, 0, vdot0, ftip, Ttip)
    if fext is not None:
        _set_loads(W, 0, fext)
    _run_lanes(C, k, A, G, plan(G, parent, tip), fext is not None, W, 1)
    tau[:] = W.tau[:, 0]
    T[:] = W.T[1 : n + 1, :, 0]
    V[:] = W.V[1 : n + 1, :, 0]
    Vd[:] = W.Vd[1 : n + 1, :, 0]
    F[:] = W.F[1 : n + 1, :, 0]


class Base(NamedTuple):
    """The per-row inputs of a floating base to the drivers: pose (N, 7) of {b} in {s} as
    (x, y, z, qw, qx, qy, qz); twist (N, 6), the body twist (w_b, v_b) in {b}; dtwist (N, 6)
    its component-wise time derivative (unused by forward dynamics); g (3,) gravity in {s}."""

    pose: np.ndarray
    twist: np.ndarray
    dtwist: np.ndarray
    g: np.ndarray


def newton_euler_span(
    C,
    k,
    A,
    G,
    Ttip,
    parent,
    tip,
    q,
    qd,
    qdd,
    vdot0,
    ftip,
    fext,
    tau,
    T,
    V,
    Vd,
    F,
    dump,
    lo,
    hi,
    Gb=None,
    base=None,
):
    """Rows lo..hi-1, LANES at a time.

    q, qd, qdd (N, n); ftip (1, 6) for all rows or (N, 6); fext None (no loads) or
    (1 or N, n, 6). tau (N, n). With ``dump``, T (n, 12, N) and V, Vd, F (n, 6, N) get rows
    lo..hi-1 (T as [R | p] row-major, one contiguous column per link and entry); without it
    they are ignored.

    A floating base: Gb (6, 6) its inertia in {b} and ``base`` a :class:`Base` (vdot0 is
    then unused: gravity is base.g); fext (1 or N, n + 1, 6), row 0 the base's load; tau
    (N, 6 + n) gets the base's residual wrench (m, f) in {b} then the joint torques; the
    dumps have n + 1 links, 0 the base (T_{b,s}, V_b, Vdot_0, F_b).
    """
    _span(
        C,
        k,
        A,
        G,
        Ttip,
        plan(G, parent, tip, Gb),
        q,
        qd,
        qdd,
        vdot0,
        ftip,
        fext,
        tau,
        T,
        V,
        Vd,
        F,
        dump,
        lo,
        hi,
        workspace(q.shape[1], LANES, np.float64),
        base,
    )


def _span(
    C,
    k,
    A,
    G,
    Ttip,
    pl,
    q,
    qd,
    qdd,
    vdot0,
    ftip,
    fext,
    tau,
    T,
    V,
    Vd,
    F,
    dump,
    lo,
    hi,
    W,
    base=None,
):
    """:func:`newton_euler_span` on a given workspace W of LANES lanes; ``pl`` is
    ``plan(G, parent, tip, Gb)``."""
    n = q.shape[1]
    floating = pl.Gb is not None
    o = 6 if floating else 0  # the joints' first column of tau
    links = n + 1 if floating else n  # the links dumped, from slot 1 - floating
    first_slot = 0 if floating else 1
    per_row_ftip = ftip.shape[0] > 1
    loads = fext is not None
    per_row_fext = loads and fext.shape[0] > 1
    Q, Qd, Qdd, F_tip, tau_ = W.q, W.qd, W.qdd, W.F[n + 1], W.tau
    for r in range(LANES):
        _set_ends(W, r, vdot0, ftip[0], Ttip)
        if loads:
            _set_loads(W, r, fext[0], floating)
    for b in range(lo, hi, LANES):
        nl = min(LANES, hi - b)
        for r in range(nl):
            for j in range(n):
                Q[j, r] = q[b + r, j]
                Qd[j, r] = qd[b + r, j]
                Qdd[j, r] = qdd[b + r, j]
            if per_row_ftip:
                for e in range(6):
                    F_tip[e, r] = ftip[b + r, e]
            if per_row_fext:
                _set_loads(W, r, fext[b + r], floating)
            if floating:
                _set_base(W, r, base.pose[b + r], base.twist[b + r], base.dtwist[b + r], base.g)
        _run_lanes(C, k, A, G, pl, loads, W, nl)
        for r in range(nl):
            for j in range(n):
                tau[b + r, o + j] = tau_[j, r]
            if floating:
                for e in range(6):
                    tau[b + r, e] = W.F[0, e, r]
        if dump:
            for j in range(links):
                i = j + first_slot
                Ts = W.X[0] if i == 0 else W.T[i]  # the base: T_{b,s}
                for e in range(12):
                    for r in range(nl):
                        T[j, e, b + r] = Ts[e, r]
                for e in range(6):
                    for r in range(nl):
                        V[j, e, b + r] = W.V[i, e, r]
                        Vd[j, e, b + r] = W.Vd[i, e, r]
                        F[j, e, b + r] = W.F[i, e, r]


# ---------------------------------------------------------------------------------------
# The rest of the dynamics, from the same recursion (library side: rnea.derived). Each term
# is the recursion with chosen inputs, one lane per evaluation: column j of M(q) is
# ID(q, 0, e_j) without gravity, tip wrench or loads, the bias h(q, qd) = ID(q, qd, 0) with
# all three, and forward dynamics solves (M + diag(armature)) qdd = tau - h - friction(qd)
# row by row.
#
# Extra layout: armature, viscous, coulomb, vscale (n,) joint terms, coulomb either (n,)
# (symmetric) or (3, n): the rows coulomb_pos, coulomb_neg, offset (Model.joint_terms);
# Mq (N, n, n) out; tau (N, n) in for forward dynamics; ok (N,) uint8 out, 0 where M is
# not positive definite.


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


def _mass_matrix_and_bias(
    C, k, A, G, pl, Ttip, q, qd, vdot0, ftip, fext, armature, Mq, h, bias, W, base=None
):
    """Mq (n, n) = M(q) + diag(armature), and with ``bias`` h (n,) = ID(q, qd, 0, F_tip)
    (minus the loads fext (n, 6), or None).

    Evaluation e < n, column e of M, is ID(q, 0, e_e) with Vdot_0 = F_tip = 0 (and zero
    loads); e = n is h (gravity vdot0, ftip and fext on). They run side by side, LANES at a
    time, in workspace W.

    A floating base (``pl.Gb``; ``base`` = (pose (7,), twist (6,), g (3,)) of this row):
    the n + 6 coordinates are the base's body twist then the joints, Mq (n+6, n+6) and h
    (n+6,) in that order (the residual wrench (m, f) first); column e < 6 is the response
    to Vdot_b = e_e at rest without gravity, column 6 + j to qdd = e_j; fext (n + 1, 6).
    """
    n = q.shape[0]
    floating = pl.Gb is not None
    o = 6 if floating else 0
    nv = n + o
    Q, Qd, Qdd, tau = W.q, W.qd, W.qdd, W.tau
    evaluations = nv + 1 if bias else nv
    zero6 = np.zeros(6)
    loads = fext is not None
    no_loads = np.zeros((n + 1 if floating else n, 6)) if loads else None  # the columns'
    unit = np.eye(6)
    for e0 in range(0, evaluations, LANES):
        nl = min(LANES, evaluations - e0)
        for r in range(nl):
            e = e0 + r
            for i in range(n):
                Q[i, r] = q[i]
                Qd[i, r] = qd[i] if e == nv else 0.0
                Qdd[i, r] = 1.0 if i + o == e else 0.0
            if e == nv:
                _set_ends(W, r, vdot0, ftip, Ttip)
            else:
                _set_ends(W, r, zero6, zero6, Ttip)
            if floating:
                pose, twist, g = base
                if e == nv:
                    _set_base(W, r, pose, twist, zero6, g)
                else:
                    _set_base(W, r, pose, zero6, unit[e] if e < 6 else zero6, zero6[:3])
            if loads:
                _set_loads(W, r, fext if e == nv else no_loads, floating)
        _run_lanes(C, k, A, G, pl, loads, W, nl)
        for r in range(nl):
            e = e0 + r
            for i in range(n):
                if e == nv:
                    h[o + i] = tau[i, r]
                else:
                    Mq[o + i, e] = tau[i, r]
            if floating:
                for a in range(6):
                    if e == nv:
                        h[a] = W.F[0, a, r]
                    else:
                        Mq[a, e] = W.F[0, a, r]
    for j in range(n):
        Mq[o + j, o + j] += armature[j]


def _cholesky_solve(Mq, b, x):
    """x = Mq^-1 b for symmetric positive-definite Mq (n, n); False if it is not.

    Written out (n is small) so that the core's port gives the same bits. Reads the lower triangle of Mq and overwrites it with the Cholesky factor L.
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


def _forward_row(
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
    Mq,
    h,
    W,
    base=None,
):
    """qdd (n,) = (M + diag(armature))^-1 (tau - ID(q, qd, 0, F_tip, fext) - friction(qd)).

    False (qdd untouched) if the matrix is not positive definite. Scratch: Mq (n, n), h (n,)
    and a workspace W. A floating base (see :func:`_mass_matrix_and_bias`): tau (n+6,) is
    the wrench (m, f) acting on the base in {b} then the joint torques, qdd (n+6,) gets
    (Vdot_b, qdd), Mq and h are (n+6, n+6) and (n+6,).
    """
    n = q.shape[0]
    o = 0 if pl.Gb is None else 6
    _mass_matrix_and_bias(
        C, k, A, G, pl, Ttip, q, qd, vdot0, ftip, fext, armature, Mq, h, True, W, base
    )
    for a in range(o):
        h[a] = tau[a] - h[a]
    cp, cn, off = coulomb_rows(coulomb)
    for i in range(n):
        h[o + i] = (
            tau[o + i]
            - h[o + i]
            - joint_friction(viscous[i], cp[i], cn[i], off[i], vscale[i], qd[i])
        )
    return _cholesky_solve(Mq, h, qdd)


_forward_row_default = _forward_row


def mass_matrix_rows(C, k, A, G, Ttip, parent, tip, q, armature, Mq, nchunks, Gb=None):
    """Mq[r] = M(q[r]) + diag(armature) for all rows, in ``nchunks`` blocks; with a floating
    base of inertia Gb (6, 6) in {b}, Mq (N, n+6, n+6), the base's coordinates first."""
    N = q.shape[0]
    n = q.shape[1]
    pl = plan(G, parent, tip, Gb)
    nv = n if Gb is None else n + 6
    home = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])  # M does not depend on the pose
    for b in range(nchunks):
        W = workspace(n, LANES, np.float64)
        h = np.empty(nv)
        zero6 = np.zeros(6)
        for r in range((b * N) // nchunks, ((b + 1) * N) // nchunks):
            _mass_matrix_and_bias(
                C,
                k,
                A,
                G,
                pl,
                Ttip,
                q[r],
                q[r],
                zero6,
                zero6,
                None,
                armature,
                Mq[r],
                h,
                False,
                W,
                None if Gb is None else (home, zero6, zero6[:3]),
            )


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
    nchunks,
    Gb=None,
    base=None,
):
    """qdd[r] from (q[r], qd[r], tau[r], ftip[r] or ftip[0], fext[r] or fext[0] or no
    loads) for all rows; ok[r] = 0 and qdd[r] = NaN where the mass matrix is not positive
    definite. A floating base: Gb (6, 6), ``base`` a :class:`Base` (its dtwist unused);
    tau and qdd (N, n+6), the base first (see :func:`_forward_row`)."""
    N = q.shape[0]
    n = q.shape[1]
    nv = n if Gb is None else n + 6
    per_row_ftip = ftip.shape[0] > 1
    pl = plan(G, parent, tip, Gb)
    for b in range(nchunks):
        W = workspace(n, LANES, np.float64)
        Mq = np.empty((nv, nv))
        h = np.empty(nv)
        for r in range((b * N) // nchunks, ((b + 1) * N) // nchunks):
            good = _forward_row(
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
                _row_loads(fext, r),
                armature,
                viscous,
                coulomb,
                vscale,
                qdd[r],
                Mq,
                h,
                W,
                None if Gb is None else (base.pose[r], base.twist[r], base.g),
            )
            ok[r] = 1 if good else 0
            if not good:
                for i in range(nv):
                    qdd[r, i] = np.nan


def _row_loads(fext, r):
    """Row r's loads (n, 6) of fext (1 or N, n, 6), or None."""
    if fext is None:
        return None
    return fext[r] if fext.shape[0] > 1 else fext[0]


def _failure(q, qd):
    """Why forward dynamics failed at (q, qd): 2 for a non-finite state, else 1 (M not PD)."""
    for i in range(q.shape[0]):
        if not (np.isfinite(q[i]) and np.isfinite(qd[i])):
            return 2
    return 1


def simulate_rows(
    C,
    k,
    A,
    G,
    Ttip,
    parent,
    tip,
    t,
    tau,
    ftip,
    fext,
    vdot0,
    armature,
    viscous,
    coulomb,
    vscale,
    dt,
    q,
    qd,
    qdd,
    forward=None,
):
    """Integrate (q, qd) from the state (q[0], qd[0]) at t[0] through the stamps t (K,).

    Between t[r] and t[r+1] the torque tau[r] (and the tip wrench ftip[r], or ftip[0] for
    all, and the loads fext[r] or fext[0], or none for fext None) is held; classical RK4
    with equal substeps of at most ``dt``. Fills q[1:], qd[1:] and qdd (K, n), qdd[r]
    being the acceleration at t[r] under tau[r]. Returns
    (status, row, time): (0, K, t[-1]) when done; (1, r, time) if the mass matrix is not
    positive definite at ``time`` on the way from row r; (2, r, time) if the state is not
    finite there (the integration diverged).

    ``forward``: the forward dynamics of one row (:func:`_forward_row`'s arguments; default
    :func:`_forward_row`, n + 1 recursions; :func:`rnea.kernel.aba.forward_row` the ABA).
    """
    _forward_row = _forward_row_default if forward is None else forward
    K = t.shape[0]
    n = q.shape[1]
    per_row_ftip = ftip.shape[0] > 1
    pl = plan(G, parent, tip)
    W = workspace(n, LANES, np.float64)
    Mq = np.empty((n, n))
    h = np.empty(n)
    cq = np.empty(n)  # state at the start of the substep
    cv = np.empty(n)
    sq = np.empty(n)  # state at the current stage
    sv = np.empty(n)
    a = np.empty(n)  # acceleration at the current stage
    dq = np.empty(n)  # weighted sums of the stage slopes
    dv = np.empty(n)
    for r in range(K):
        f = ftip[r] if per_row_ftip else ftip[0]
        fe = _row_loads(fext, r)
        if not _forward_row(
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
            f,
            fe,
            armature,
            viscous,
            coulomb,
            vscale,
            qdd[r],
            Mq,
            h,
            W,
        ):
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
            if s > 0 and not _forward_row(
                C,
                k,
                A,
                G,
                pl,
                Ttip,
                cq,
                cv,
                tau[r],
                vdot0,
                f,
                fe,
                armature,
                viscous,
                coulomb,
                vscale,
                a,
                Mq,
                h,
                W,
            ):
                return _failure(cq, cv), r, tnow
            # Classical RK4: slopes k1 at (cq, cv), k2 and k3 at half steps, k4 at a full
            # step; dq, dv gather k1 + 2 k2 + 2 k3, k4 is added last.
            for i in range(n):
                dq[i] = cv[i]
                dv[i] = a[i]
                sq[i] = cq[i] + 0.5 * hs * cv[i]
                sv[i] = cv[i] + 0.5 * hs * a[i]
            for stage in range(3):  # stages 2, 3 and 4
                if not _forward_row(
                    C,
                    k,
                    A,
                    G,
                    pl,
                    Ttip,
                    sq,
                    sv,
                    tau[r],
                    vdot0,
                    f,
                    fe,
                    armature,
                    viscous,
                    coulomb,
                    vscale,
                    a,
                    Mq,
                    h,
                    W,
                ):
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


# ---------------------------------------------------------------------------------------
# Simulation with a floating base: the base pose on SE(3). Each RK4 substep works in the
# chart T = T_c exp([xi]) about the pose T_c at its start (xi = 0 there): xi moves with
# dexp^-1_{-xi}(V_b), the joints and all velocities as in simulate_rows, and the substep ends
# with T_c exp([xi]) (Munthe-Kaas RK4: no component-wise quaternion integration).


def _rotation(qw, qx, qy, qz):
    """R (row-major, 9) of the unit quaternion (qw, qx, qy, qz)."""
    return (
        1.0 - 2.0 * (qy * qy + qz * qz),
        2.0 * (qx * qy - qz * qw),
        2.0 * (qx * qz + qy * qw),
        2.0 * (qx * qy + qz * qw),
        1.0 - 2.0 * (qx * qx + qz * qz),
        2.0 * (qy * qz - qx * qw),
        2.0 * (qx * qz - qy * qw),
        2.0 * (qy * qz + qx * qw),
        1.0 - 2.0 * (qx * qx + qy * qy),
    )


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
    R = _rotation(qw, qx, qy, qz)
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
    C,
    k,
    A,
    G,
    Ttip,
    parent,
    tip,
    Gb,
    t,
    tau,
    ftip,
    fext,
    vdot0,
    g,
    armature,
    viscous,
    coulomb,
    vscale,
    dt,
    pose,
    twist,
    q,
    qd,
    acc,
    forward=None,
):
    """:func:`simulate_rows` with a floating base of inertia Gb (6, 6): the state is the
    base pose (K, 7), its body twist (K, 6) and q, qd (K, n), from row 0; tau (K, n+6) the
    wrench on the base then the joint torques, held per interval; acc (K, n+6) gets
    (Vdot_b, qdd) at each stamp; g (3,) gravity in {s}. The pose moves on SE(3) (see
    above). Returns (status, row, time) as :func:`simulate_rows`; ``forward`` as there.
    """
    _forward_row = _forward_row_default if forward is None else forward
    K = t.shape[0]
    n = q.shape[1]
    nv = n + 6
    per_row_ftip = ftip.shape[0] > 1
    pl = plan(G, parent, tip, Gb)
    W = workspace(n, LANES, np.float64)
    Mq = np.empty((nv, nv))
    h = np.empty(nv)
    cp = np.empty(7)  # pose at the start of the substep
    sp = np.empty(7)  # pose at the current stage
    cx = np.empty(nv)  # chart position (xi = 0, q) at the start of the substep
    cv = np.empty(nv)  # velocity (V_b, qd) there
    sx = np.empty(nv)  # position and velocity at the current stage
    sv = np.empty(nv)
    a = np.empty(nv)  # acceleration at the current stage
    d = np.empty(nv)  # position rate at the current stage
    dx = np.empty(nv)  # weighted sums of the stage slopes
    dv = np.empty(nv)

    def accel(p, x, u, out):
        return _forward_row(
            C,
            k,
            A,
            G,
            pl,
            Ttip,
            x[6:],
            u[6:],
            tau[r],
            vdot0,
            f,
            fe,
            armature,
            viscous,
            coulomb,
            vscale,
            out,
            Mq,
            h,
            W,
            (p, u[:6], g),
        )

    for r in range(K):
        f = ftip[r] if per_row_ftip else ftip[0]
        fe = _row_loads(fext, r)
        for e in range(7):
            cp[e] = pose[r, e]
        for e in range(6):
            cx[e] = 0.0
            cv[e] = twist[r, e]
        for i in range(n):
            cx[6 + i] = q[r, i]
            cv[6 + i] = qd[r, i]
        if not accel(cp, cx, cv, acc[r]):
            return 1, r, t[r]
        if r == K - 1:
            break
        span = t[r + 1] - t[r]
        m = int(np.ceil(span / dt * (1.0 - 1e-12)))  # as simulate_rows
        if m < 1:
            m = 1
        hs = span / m
        for i in range(nv):
            a[i] = acc[r, i]
        for s in range(m):
            tnow = t[r] + s * hs
            if s > 0 and not accel(cp, cx, cv, a):
                return _failure(cx, cv), r, tnow
            _position_rate(cx, cv, d)
            for i in range(nv):
                dx[i] = d[i]
                dv[i] = a[i]
                sx[i] = cx[i] + 0.5 * hs * d[i]
                sv[i] = cv[i] + 0.5 * hs * a[i]
            for stage in range(3):  # stages 2, 3 and 4
                _exp_pose(cp, sx, sp)
                if not accel(sp, sx, sv, a):
                    return _failure(sx, sv), r, tnow
                _position_rate(sx, sv, d)
                if stage == 2:
                    break
                step = 0.5 * hs if stage == 0 else hs
                for i in range(nv):
                    dx[i] += 2.0 * d[i]
                    dv[i] += 2.0 * a[i]
                    sx[i] = cx[i] + step * d[i]
                    sv[i] = cv[i] + step * a[i]
            for i in range(nv):
                cx[i] += hs / 6.0 * (dx[i] + d[i])
                cv[i] += hs / 6.0 * (dv[i] + a[i])
            _exp_pose(cp, cx, sp)  # the substep's end: T_c exp([xi]); xi back to 0
            for e in range(7):
                cp[e] = sp[e]
            for e in range(6):
                cx[e] = 0.0
        finite = True
        for e in range(7):
            pose[r + 1, e] = cp[e]
            if not np.isfinite(cp[e]):
                finite = False
        for e in range(6):
            twist[r + 1, e] = cv[e]
        for i in range(n):
            q[r + 1, i] = cx[6 + i]
            qd[r + 1, i] = cv[6 + i]
        for i in range(nv):
            if not (np.isfinite(cx[i]) and np.isfinite(cv[i])):
                finite = False
        if not finite:
            return 2, r + 1, t[r + 1]
    return 0, K, t[K - 1]
