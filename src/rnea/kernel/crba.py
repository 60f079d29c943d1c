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

Contract: :func:`mass_matrix_rows` fills Mq (N, nv, nv) = M(q) + diag(armature) (zero
armature on the base) for q (N, n); the same operations, in the same order, as the compiled
core's crba_lanes (src/rnea/kernel/_core/algorithms.hpp), so the same bits. M(q) by n + 1
recursions (:func:`rnea.kernel.reference.mass_matrix_rows`) is the independent check.
Cost O(n d) per row for a tree of depth d (O(n^2) on a chain), against O(n^2) for the
recursions' n columns.
"""

from __future__ import annotations

import numpy as np

from .reference import _ad_t_transpose, _sincos_lanes, plan, workspace


def sym(a, b):
    """Where entry (a, b) of a symmetric 6x6 is read: its upper triangle (column >= row),
    the only part written and read (as in the core)."""
    return 6 * a + b if a <= b else 6 * b + a


def _mul3(a, b):
    """a b for 3x3 a, b (row-major, 9)."""
    return [a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]
            for i in range(3) for j in range(3)]


def _rotate3(R, X):
    """R^T X R for 3x3 R, X (row-major, 9)."""
    Y = _mul3(X, R)
    return [R[i] * Y[j] + R[3 + i] * Y[3 + j] + R[6 + i] * Y[6 + j]
            for i in range(3) for j in range(3)]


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


def congruence(T, r, I):
    """X^T I X (36, row-major) for lane r of T = [R | p] (12, B), X = Ad_T, and a symmetric
    I (36, row-major): with Ad_T = [[1, 0], [P, 1]] diag(R, R), P = [p]x, and
    I = [[A, B], [B^T, C]], [[1, -P], [0, 1]] I [[1, 0], [P, 1]] = [[A + BP + (BP)^T - PCP,
    B - PC], [., C]], then each 3x3 block Y becomes R^T Y R (the diagonal blocks exactly
    symmetric: A1 and C are)."""
    R = [T[0, r], T[1, r], T[2, r], T[4, r], T[5, r], T[6, r], T[8, r], T[9, r], T[10, r]]
    p0, p1, p2 = T[3, r], T[7, r], T[11, r]
    A = [I[sym(a, b)] for a in range(3) for b in range(3)]
    Bm = [I[6 * a + 3 + b] for a in range(3) for b in range(3)]
    C = [I[sym(3 + a, 3 + b)] for a in range(3) for b in range(3)]
    BP = _times_cross(Bm, p0, p1, p2)
    PC = _cross_times(p0, p1, p2, C)
    PCP = _times_cross(PC, p0, p1, p2)
    A1 = [0.0] * 9
    for a in range(3):
        for b in range(3):  # the upper triangle, mirrored
            A1[3 * a + b] = (A1[3 * b + a] if b < a else
                             A[3 * a + b] + BP[3 * a + b] + BP[3 * b + a] - PCP[3 * a + b])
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


def transforms(C, k, pl, W, nl=1):
    """T[i] = T_{i,lambda(i)} (12, B) of every link on lanes 0..nl-1 of W (q set)."""
    n = W.q.shape[0]
    for i in range(1, n + 1):
        j = i - 1
        Cj, Ti = C[j], W.T[i]
        _sincos_lanes(k[j], W.q[j], W.s, W.c, nl)
        for e in range(12):
            c0, c1, c2, c3 = Cj[0, e], Cj[1, e], Cj[2, e], Cj[3, e]
            for r in range(nl):
                Ti[e, r] = c0 + W.s[r] * c1 + W.c[r] * c2 + W.q[j, r] * c3


def crba_row(C, k, A, G, pl, q, armature, Mq, W):
    """Mq (nv, nv) = M(q) + diag(armature) for one row q (n,); W a one-lane workspace."""
    n = q.shape[0]
    floating = pl.Gb is not None
    o = 6 if floating else 0
    parent = pl.parent
    for j in range(n):
        W.q[j, 0] = q[j]
    transforms(C, k, pl, W)
    T = W.T
    Ic = [None] * (n + 1)  # I^c per slot, 36 row-major (upper triangle); 0 a floating base
    for j in range(n):
        Ic[j + 1] = [float(x) for x in G[j].ravel()]
    if floating:
        Ic[0] = [float(x) for x in np.asarray(pl.Gb).ravel()]
    for i in range(n, 0, -1):
        p = parent[i - 1] + 1
        if p or floating:
            x = congruence(T[i], 0, Ic[i])
            Ic[p] = [Ic[p][e] + x[e] for e in range(36)]
    Mq[:, :] = 0.0
    for j in range(n):
        a = A[j]
        I = Ic[j + 1]
        row = o + j
        F = [I[sym(x, 0)] * a[0] + I[sym(x, 1)] * a[1] + I[sym(x, 2)] * a[2]
             + I[sym(x, 3)] * a[3] + I[sym(x, 4)] * a[4] + I[sym(x, 5)] * a[5] for x in range(6)]
        Mq[row, row] = (a[0] * F[0] + a[1] * F[1] + a[2] * F[2] + a[3] * F[3] + a[4] * F[4]
                        + a[5] * F[5] + armature[j])
        root = j
        kk = j
        while parent[kk] >= 0:  # up the ancestors: F in the parent's frame
            pk = parent[kk]
            F = list(_ad_t_transpose(T[kk + 1], 0, *F))
            ak = A[pk]
            v = (ak[0] * F[0] + ak[1] * F[1] + ak[2] * F[2] + ak[3] * F[3] + ak[4] * F[4]
                 + ak[5] * F[5])
            Mq[row, o + pk] = v
            Mq[o + pk, row] = v
            root = pk
            kk = pk
        if floating:  # F in {b}: the base's block of column j
            F = _ad_t_transpose(T[root + 1], 0, *F)
            for e in range(6):
                Mq[row, e] = F[e]
                Mq[e, row] = F[e]
    if floating:
        for a in range(6):
            for b in range(6):  # the upper triangle, mirrored
                Mq[a, b] = Ic[0][6 * a + b if a < b else 6 * b + a]


def mass_matrix_rows(C, k, A, G, Ttip, parent, tip, q, armature, Mq, Gb=None):
    """Mq[r] = M(q[r]) + diag(armature) for all rows q (N, n) by the CRBA; with a floating
    base of inertia Gb (6, 6) in {b}, Mq (N, n+6, n+6), the base's body twist first."""
    n = q.shape[1]
    pl = plan(G, parent, tip, Gb)
    W = workspace(n, 1, np.float64)
    for r in range(q.shape[0]):
        crba_row(C, k, A, G, pl, q[r], armature, Mq[r], W)
