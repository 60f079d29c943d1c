"""The composite-rigid-body algorithm (CRBA): the joint-space mass matrix M(q).

Featherstone, Rigid Body Dynamics Algorithms (2008), table 6.2 (eqs. 6.20-6.24; section 9.3
for a floating base), in the kernel's conventions (:mod:`rnea.kernel.reference`): twists
(w, v), wrenches (m, f), link frames {i}; X_i = Ad_{T_{i,lambda(i)}} takes a twist from the
parent's frame to {i} and X_i^T a wrench back; S_i = A_i the joint screw and I_i = G_i the
spatial inertia, both in {i}. Over rows vectorised by numpy, with the operators of
:mod:`rnea.kernel.spatial`:

:func:`composite_inertias`, i = n .. 1:

    I^c_i = I_i + sum over the children c of i of X_c^T I^c_c X_c

:func:`mass_matrix`, for each joint i:

    F = I^c_i S_i,   H_ii = S_i^T F + armature_i
    for the ancestors k of i, walking up (j the link below k):
        F = X_j^T F,   H_ik = H_ki = S_k^T F
    H_ik = 0 for links on different branches (the tree's sparsity)

A floating base is the root body {b} with a 6-dof joint whose coordinates are its body
twist (w_b, v_b) in {b}: I^c_b = G_b + the root links' X^T I^c X, H_bb = I^c_b, and joint
i's base block is F carried on into {b}. M is then (n+6, n+6), the base first, and does not
depend on the base's pose.

The compiled core's crba (src/rnea/kernel/_core/algorithms.hpp) carries the composites of a
rigid body's form [[Ibar, [h]x], [[h]x^T, m 1]] as their 10 numbers (:func:`rigid_inertia`);
here they are 6x6 matrices, the same I^c_i. The two agree to 1e-13 relative; M(q) by n + 1
recursions (tests/oracles.py) is the independent check. O(n d) per row for a tree of depth d.
"""

from __future__ import annotations

import numpy as np

from . import spatial
from .reference import plan


def rigid_inertia(G) -> bool:
    """G (6, 6), read by its upper triangle, has a rigid body's form [[Ibar, [h]x],
    [[h]x^T, m 1]] exactly: the compiled core then carries its 10 numbers through the
    composites instead of 21 (the same I^c)."""
    g = np.asarray(G, dtype=np.float64).ravel()
    m = g[21]
    ok = g[28] == m and g[35] == m and g[22] == 0.0 and g[23] == 0.0 and g[29] == 0.0
    for a in range(3):
        ok = ok and g[6 * a + 3 + a] == 0.0
        for b in range(a + 1, 3):
            ok = ok and g[6 * a + 3 + b] == -g[6 * b + 3 + a]
    return bool(ok)


def transforms(C, k, q):
    """T_{i,lambda(i)} (N, 12) of every link for rows q (N, n), a list by slot (slot 0, the
    base, None): the forward pass's first equation (:func:`rnea.kernel.spatial.joint_transform`)."""
    T = [None]
    for j in range(q.shape[1]):
        s, c = spatial.sincos(k[j] * q[:, j])
        T.append(spatial.joint_transform(C[j], s, c, q[:, j]))
    return T


def symmetric(G):
    """G (..., 6, 6) read by its upper triangle, mirrored: exactly symmetric (an inertia
    given with rounding between its triangles is taken by the upper one, as in the core)."""
    G = np.asarray(G, dtype=np.float64)
    return np.triu(G) + np.swapaxes(np.triu(G, 1), -1, -2)


def congruence(X, I):
    """X^T I X (N, 6, 6) for X = Ad_T (N, 6, 6) and inertias I (N or 1, 6, 6): an inertia
    in the parent's frame, exactly symmetric."""
    Y = spatial.matmul(spatial.matmul(spatial.transpose(X), I), X)
    return 0.5 * (Y + spatial.transpose(Y))


def composite_inertias(G, pl, X, N):
    """I^c by slot (N, 6, 6) (slot 0: a floating base's, else None); X the link adjoints
    Ad_{T_{i,lambda(i)}} by slot (N, 6, 6)."""
    n = len(X) - 1
    floating = pl.Gb is not None
    Ic = [np.broadcast_to(symmetric(pl.Gb), (N, 6, 6)) if floating else None]
    Ic += [np.broadcast_to(symmetric(G[j]), (N, 6, 6)) for j in range(n)]
    for i in range(n, 0, -1):
        p = pl.parent[i - 1] + 1
        if p or floating:
            Ic[p] = Ic[p] + congruence(X[i], Ic[i])
    return Ic


def mass_matrix(C, k, A, G, pl, q, armature):
    """M(q) + diag(armature) (N, nv, nv) for rows q (N, n), ``pl`` the model's
    :func:`rnea.kernel.reference.plan` (nv = n + 6 on a floating base, its body twist first)."""
    N, n = q.shape
    floating = pl.Gb is not None
    o = 6 if floating else 0
    T = transforms(C, k, q)
    X = [None] + [spatial.adjoint_matrix(T[i]) for i in range(1, n + 1)]
    Ic = composite_inertias(G, pl, X, N)
    H = np.zeros((N, n + o, n + o))
    for i in range(1, n + 1):
        j = i - 1
        F = spatial.matvec(Ic[i], A[j])  # F = I^c_i S_i
        H[:, o + j, o + j] = spatial.dot(F, A[j]) + armature[j]
        while pl.parent[j] >= 0:  # up the ancestors: F in the parent's frame
            F = spatial.matvec(spatial.transpose(X[j + 1]), F)  # F = X_j^T F
            k_ = pl.parent[j]
            H[:, o + i - 1, o + k_] = H[:, o + k_, o + i - 1] = spatial.dot(F, A[k_])
            j = k_
        if floating:  # F in {b}: the base's block of joint i's column
            F = spatial.matvec(spatial.transpose(X[j + 1]), F)
            H[:, o + i - 1, :6] = H[:, :6, o + i - 1] = F
    if floating:
        H[:, :6, :6] = Ic[0]
    return H


def mass_matrix_rows(C, k, A, G, Ttip, parent, tip, q, armature, Mq, Gb=None):
    """Mq[r] = M(q[r]) + diag(armature) for all rows q (N, n) by the CRBA; with a floating
    base of inertia Gb (6, 6) in {b}, Mq (N, n+6, n+6), the base's body twist first."""
    if q.shape[0]:
        Mq[...] = mass_matrix(C, k, A, G, plan(G, parent, tip, Gb), q, armature)


__all__ = [
    "composite_inertias",
    "congruence",
    "mass_matrix",
    "mass_matrix_rows",
    "rigid_inertia",
    "symmetric",
    "transforms",
]
