"""The composite-rigid-body algorithm (CRBA): the joint-space mass matrix M(q).

Featherstone, Rigid Body Dynamics Algorithms (2008), table 6.2, in the kernel's
conventions (see :mod:`rnea.kernel.reference`): twists (w, v), wrenches (m, f), link frames
{i}; X_i = Ad_{T_{i,lambda(i)}} takes a twist from the parent's frame to {i} and X_i^T a
wrench back; S_i = A_i the joint screw in {i}; I_i = G_i the spatial inertia in {i}.

    I^c_i = I_i + sum over the children c of i of X_c^T I^c_c X_c    (i = n .. 1)
    F = I^c_i S_i,  H_ii = S_i^T F + armature_i
    for the ancestors k of i, walking up (j the link below k):  F = X_j^T F,
        H_ik = H_ki = S_k^T F
    H_ik = 0 for links on different branches (the tree's sparsity)

A floating base (section 9.3) is the root body {b} with a 6-dof joint whose coordinates are
its body twist (w_b, v_b) in {b}: I^c_b = G_b + the root links' X^T I^c X, H_bb = I^c_b, and
column i's base block is F carried on into {b}. M is then (n+6, n+6), the base first, and
does not depend on the base's pose.

When every G_i (and G_b) has a rigid body's form [[Ibar, [h]x], [[h]x^T, m 1]] (a model
built from masses, centres and inertias always does), the composites are carried as their
10 numbers (m, h, Ibar), a cheaper X^T I X (:func:`rigid_congruence`); any other symmetric
G takes the general 6x6 :func:`congruence`. Both are Featherstone's I^c_i.

Contract: :func:`mass_matrix_rows` fills Mq (N, nv, nv) = M(q) + diag(armature) (zero
armature on the base) for q (N, n); the same operations, in the same order, as the compiled
core's crba_lanes (src/rnea/kernel/_core/algorithms.hpp), so the same bits. M(q) by n + 1
recursions (tests/oracles.py) is the independent check.
Cost O(n d) per row for a tree of depth d (O(n^2) on a chain), against O(n^2) for the
recursions' n columns.
"""

from __future__ import annotations

import numpy as np

from . import spatial
from .reference import plan


def sym(a, b):
    """Where entry (a, b) of a symmetric 6x6 is read: its upper triangle (column >= row),
    the only part written and read (as in the core)."""
    return 6 * a + b if a <= b else 6 * b + a


def _mul3(a, b):
    """a b for 3x3 a, b (row-major, 9)."""
    return [
        a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]
        for i in range(3)
        for j in range(3)
    ]


def _rotate3(R, X):
    """R^T X R for 3x3 R, X (row-major, 9)."""
    Y = _mul3(X, R)
    return [
        R[i] * Y[j] + R[3 + i] * Y[3 + j] + R[6 + i] * Y[6 + j] for i in range(3) for j in range(3)
    ]


def _times_cross(X, p0, p1, p2):
    """X [p]x for 3x3 X (row-major, 9), [p]x = [[0, -p2, p1], [p2, 0, -p0], [-p1, p0, 0]]."""
    o = [0.0] * 9
    for i in range(3):
        x0, x1, x2 = X[3 * i], X[3 * i + 1], X[3 * i + 2]
        o[3 * i] = x1 * p2 - x2 * p1
        o[3 * i + 1] = x2 * p0 - x0 * p2
        o[3 * i + 2] = x0 * p1 - x1 * p0
    return o


def _cross_times(p0, p1, p2, X):
    """[p]x X for 3x3 X (row-major, 9)."""
    o = [0.0] * 9
    for j in range(3):
        x0, x1, x2 = X[j], X[3 + j], X[6 + j]
        o[j] = p1 * x2 - p2 * x1
        o[3 + j] = p2 * x0 - p0 * x2
        o[6 + j] = p0 * x1 - p1 * x0
    return o


def _rotate3_symmetric(R, X):
    """R^T X R for a symmetric X: the upper triangle, mirrored (exactly symmetric)."""
    Y = _mul3(X, R)
    o = [0.0] * 9
    for i in range(3):
        for j in range(i, 3):
            o[3 * i + j] = o[3 * j + i] = R[i] * Y[j] + R[3 + i] * Y[3 + j] + R[6 + i] * Y[6 + j]
    return o


def congruence(T, I):
    """X^T I X (36, row-major) for T = [R | p] (12,), X = Ad_T, and a symmetric
    I (36, row-major): with Ad_T = [[1, 0], [P, 1]] diag(R, R), P = [p]x, and
    I = [[A, B], [B^T, C]], [[1, -P], [0, 1]] I [[1, 0], [P, 1]] = [[A + BP + (BP)^T - PCP,
    B - PC], [., C]], then each 3x3 block Y becomes R^T Y R (the diagonal blocks exactly
    symmetric: A1 and C are)."""
    R = [T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]]
    p0, p1, p2 = T[3], T[7], T[11]
    A = [I[sym(a, b)] for a in range(3) for b in range(3)]
    Bm = [I[6 * a + 3 + b] for a in range(3) for b in range(3)]
    C = [I[sym(3 + a, 3 + b)] for a in range(3) for b in range(3)]
    BP = _times_cross(Bm, p0, p1, p2)
    PC = _cross_times(p0, p1, p2, C)
    PCP = _times_cross(PC, p0, p1, p2)
    A1 = [0.0] * 9
    for a in range(3):
        for b in range(3):  # the upper triangle, mirrored
            A1[3 * a + b] = (
                A1[3 * b + a]
                if b < a
                else A[3 * a + b] + BP[3 * a + b] + BP[3 * b + a] - PCP[3 * a + b]
            )
    B1 = [Bm[e] - PC[e] for e in range(9)]
    A2, B2, C2 = _rotate3_symmetric(R, A1), _rotate3(R, B1), _rotate3_symmetric(R, C)
    o = [0.0] * 36
    for a in range(3):
        for b in range(3):
            o[6 * a + b] = A2[3 * a + b]
            o[6 * a + 3 + b] = B2[3 * a + b]
            o[6 * (3 + a) + b] = 0.0  # the lower triangle is not used
            o[6 * (3 + a) + 3 + b] = C2[3 * a + b]
    return o


def rigid_inertia(G) -> bool:
    """G (6, 6), read by its upper triangle, has a rigid body's form [[Ibar, [h]x],
    [[h]x^T, m 1]] exactly: the CRBA then carries its 10 numbers (:func:`rigid_numbers`)
    through the composites instead of 21 (any other symmetric G takes :func:`congruence`)."""
    g = np.asarray(G, dtype=np.float64).ravel()
    m = g[21]
    ok = g[28] == m and g[35] == m and g[22] == 0.0 and g[23] == 0.0 and g[29] == 0.0
    for a in range(3):
        ok = ok and g[6 * a + 3 + a] == 0.0
        for b in range(a + 1, 3):
            ok = ok and g[6 * a + 3 + b] == -g[6 * b + 3 + a]
    return bool(ok)


def rigid_numbers(G) -> list:
    """(m, h0, h1, h2, Ibar00, Ibar01, Ibar02, Ibar11, Ibar12, Ibar22) of a rigid G."""
    g = [float(x) for x in np.asarray(G, dtype=np.float64).ravel()]
    return [g[21], g[16], g[5], g[9], g[0], g[1], g[2], g[7], g[8], g[14]]


def rigid_congruence(T, c):
    """X^T I X as 10 numbers for T = [R | p] (12,) and a rigid I of numbers c: the mass
    stays, h' = R^T y with y = h - m p, and Ibar' = R^T A1 R where A1 = Ibar + HP + PH - m PP
    (H = [h]x, P = [p]x): entry (a, b) is Ibar_ab + p_a y_b + h_a p_b, plus
    m (p . p) - 2 (h . p) on the diagonal. These are :func:`congruence`'s blocks for this
    form (B - PC = [y]x, R^T [y]x R = [R^T y]x, R^T m 1 R = m 1)."""
    R = [T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]]
    p0, p1, p2 = T[3], T[7], T[11]
    m, h0, h1, h2 = c[0], c[1], c[2], c[3]
    y0, y1, y2 = h0 - m * p0, h1 - m * p1, h2 - m * p2
    s = m * (p0 * p0 + p1 * p1 + p2 * p2) - 2.0 * (h0 * p0 + h1 * p1 + h2 * p2)
    A1 = [0.0] * 9
    A1[0] = (c[4] + (p0 * y0 + h0 * p0)) + s
    A1[1] = A1[3] = c[5] + (p0 * y1 + h0 * p1)
    A1[2] = A1[6] = c[6] + (p0 * y2 + h0 * p2)
    A1[4] = (c[7] + (p1 * y1 + h1 * p1)) + s
    A1[5] = A1[7] = c[8] + (p1 * y2 + h1 * p2)
    A1[8] = (c[9] + (p2 * y2 + h2 * p2)) + s
    A2 = _rotate3_symmetric(R, A1)
    return [
        m,
        R[0] * y0 + R[3] * y1 + R[6] * y2,
        R[1] * y0 + R[4] * y1 + R[7] * y2,
        R[2] * y0 + R[5] * y1 + R[8] * y2,
        A2[0],
        A2[1],
        A2[2],
        A2[4],
        A2[5],
        A2[8],
    ]


def transforms(C, k, q):
    """T_{i,lambda(i)} (12,) of every link for one row q (n,), a list by slot (slot 0, the
    base, None): the forward pass's first equation (:func:`rnea.kernel.spatial.joint_transform`)."""
    T = [None]
    for j in range(q.shape[0]):
        s, c = spatial.sincos(k[j] * q[j])
        T.append(spatial.joint_transform(C[j], s, c, q[j]))
    return T


def crba_row(C, k, A, G, pl, q, armature, Mq, rigid=False):
    """Mq (nv, nv) = M(q) + diag(armature) for one row q (n,);
    ``rigid``: every G (and Gb) passes :func:`rigid_inertia`, the composites are carried
    as 10 numbers (as the core does then)."""
    n = q.shape[0]
    floating = pl.Gb is not None
    o = 6 if floating else 0
    parent = pl.parent
    T = transforms(C, k, q)
    # I^c per slot (0 a floating base): 10 numbers (rigid) or 36 row-major (upper triangle).
    numbers = rigid_numbers if rigid else (lambda g: [float(x) for x in np.ravel(g)])
    push = rigid_congruence if rigid else congruence
    Ic = [None] * (n + 1)
    for j in range(n):
        Ic[j + 1] = numbers(G[j])
    if floating:
        Ic[0] = numbers(pl.Gb)
    for i in range(n, 0, -1):
        p = parent[i - 1] + 1
        if p or floating:
            x = push(T[i], Ic[i])
            Ic[p] = [Ic[p][e] + x[e] for e in range(len(x))]
    Mq[:, :] = 0.0
    for j in range(n):
        a = A[j]
        I = Ic[j + 1]
        row = o + j
        if rigid:  # F = I^c S = (Ibar S_w + h x S_v, m S_v - h x S_w)
            mc, h0, h1, h2, i00, i01, i02, i11, i12, i22 = I
            F = [
                (i00 * a[0] + i01 * a[1] + i02 * a[2]) + (h1 * a[5] - h2 * a[4]),
                (i01 * a[0] + i11 * a[1] + i12 * a[2]) + (h2 * a[3] - h0 * a[5]),
                (i02 * a[0] + i12 * a[1] + i22 * a[2]) + (h0 * a[4] - h1 * a[3]),
                mc * a[3] - (h1 * a[2] - h2 * a[1]),
                mc * a[4] - (h2 * a[0] - h0 * a[2]),
                mc * a[5] - (h0 * a[1] - h1 * a[0]),
            ]
        else:
            F = [
                I[sym(x, 0)] * a[0]
                + I[sym(x, 1)] * a[1]
                + I[sym(x, 2)] * a[2]
                + I[sym(x, 3)] * a[3]
                + I[sym(x, 4)] * a[4]
                + I[sym(x, 5)] * a[5]
                for x in range(6)
            ]
        Mq[row, row] = (
            a[0] * F[0]
            + a[1] * F[1]
            + a[2] * F[2]
            + a[3] * F[3]
            + a[4] * F[4]
            + a[5] * F[5]
            + armature[j]
        )
        root = j
        kk = j
        while parent[kk] >= 0:  # up the ancestors: F in the parent's frame
            pk = parent[kk]
            F = list(spatial.adjoint_transpose(T[kk + 1], np.array(F)))
            ak = A[pk]
            v = (
                ak[0] * F[0]
                + ak[1] * F[1]
                + ak[2] * F[2]
                + ak[3] * F[3]
                + ak[4] * F[4]
                + ak[5] * F[5]
            )
            Mq[row, o + pk] = v
            Mq[o + pk, row] = v
            root = pk
            kk = pk
        if floating:  # F in {b}: the base's block of column j
            F = spatial.adjoint_transpose(T[root + 1], np.array(F))
            for e in range(6):
                Mq[row, e] = F[e]
                Mq[e, row] = F[e]
    if floating and rigid:
        mc, h0, h1, h2 = Ic[0][:4]
        i00, i01, i02, i11, i12, i22 = Ic[0][4:]
        I3 = [[i00, i01, i02], [i01, i11, i12], [i02, i12, i22]]
        H = [[0.0, 0.0 - h2, h1], [h2, 0.0, 0.0 - h0], [0.0 - h1, h0, 0.0]]  # no -0.0
        for a in range(3):
            for b in range(3):
                Mq[a, b] = I3[a][b]
                Mq[a, 3 + b] = H[a][b]
                Mq[3 + a, b] = H[b][a]
                Mq[3 + a, 3 + b] = mc if a == b else 0.0
    elif floating:
        for a in range(6):
            for b in range(6):  # the upper triangle, mirrored
                Mq[a, b] = Ic[0][6 * a + b if a < b else 6 * b + a]


def mass_matrix_rows(C, k, A, G, Ttip, parent, tip, q, armature, Mq, Gb=None):
    """Mq[r] = M(q[r]) + diag(armature) for all rows q (N, n) by the CRBA; with a floating
    base of inertia Gb (6, 6) in {b}, Mq (N, n+6, n+6), the base's body twist first."""
    pl = plan(G, parent, tip, Gb)
    rigid = all(rigid_inertia(g) for g in G) and (Gb is None or rigid_inertia(Gb))
    for r in range(q.shape[0]):
        crba_row(C, k, A, G, pl, q[r], armature, Mq[r], rigid)
