"""Test oracles: M(q) and forward dynamics by their definitions, from inverse dynamics alone.

Column j of M(q) is ID(q, 0, e_j) without gravity, tip wrench or loads (for a floating
base, columns e < 6 the response to Vdot_b = e_e at rest), the bias h = ID(q, qd, 0) with
all three, and forward dynamics solves (M + diag(armature)) qdd = tau - h - friction(qd) by
Cholesky: n + 1 runs of the reference recursion (:func:`rnea.kernel.reference.newton_euler`)
per row, the independent check of the composite-rigid-body and articulated-body algorithms
(rnea.kernel.crba, rnea.kernel.aba and the compiled core's), which the library uses.
"""

from __future__ import annotations

import numpy as np

from rnea.kernel import reference

HOME = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


def _id(C, k, A, G, pl, Ttip, q, qd, qdd, vdot0, ftip, fext=None, base=None):
    return reference.newton_euler(C, k, A, G, pl, Ttip, q, qd, qdd, vdot0, ftip, fext, base)[0]


def mass_and_bias(C, k, A, G, pl, Ttip, q, qd, vdot0, ftip, fext, armature, base=None):
    """(M (nv, nv) + diag(armature), h (nv,)) for one row q, qd (n,) by n + 1 (n + 7 on a
    floating base) recursions; ``base`` = (pose (7,), twist (6,), g (3,)) on a floating base."""
    n = q.shape[0]
    floating = pl.Gb is not None
    o = 6 if floating else 0
    nv = n + o
    unit = np.eye(nv)
    Q, Z = np.tile(q, (nv, 1)), np.zeros((nv, n))
    zero6 = np.zeros(6)
    b = None
    if floating:
        pose = base[0]  # M does not depend on the pose: its columns at rest, without gravity
        b = reference.Base(np.tile(pose, (nv, 1)), np.zeros((nv, 6)), unit[:, :6], np.zeros(3))
    M = _id(C, k, A, G, pl, Ttip, Q, Z, unit[:, o:], zero6, zero6[None], None, b).T.copy()
    if floating:
        pose, twist, g = base
        b = reference.Base(pose[None], np.asarray(twist)[None], zero6[None], np.asarray(g))
    ft = np.asarray(ftip)[None]
    fe = None if fext is None else np.asarray(fext)[None]
    h = _id(C, k, A, G, pl, Ttip, q[None], qd[None], np.zeros((1, n)), vdot0, ft, fe, b)[0]
    M[o:, o:] += np.diag(armature)
    return M, h


def forward_row(
    C, k, A, G, pl, Ttip, q, qd, tau, vdot0, ftip, fext, armature, viscous, coulomb, vscale,
    qdd, base=None,
):  # fmt: skip
    """qdd (nv,) = (M + diag(armature))^-1 (tau - h - friction(qd)), the arguments of
    :func:`rnea.kernel.aba.forward_row`; False (qdd untouched) where M is not positive
    definite or not finite."""
    n = q.shape[0]
    o = 0 if pl.Gb is None else 6
    M, h = mass_and_bias(C, k, A, G, pl, Ttip, q, qd, vdot0, ftip, fext, armature, base)
    b = np.asarray(tau, dtype=np.float64) - h
    cp, cn, off = reference.coulomb_rows(coulomb)
    for i in range(n):
        b[o + i] -= reference.joint_friction(viscous[i], cp[i], cn[i], off[i], vscale[i], qd[i])
    if not np.isfinite(M).all():
        return False
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        return False
    qdd[:] = np.linalg.solve(L.T, np.linalg.solve(L, b))
    return True


def mass_matrix_rows(C, k, A, G, Ttip, parent, tip, q, armature, Mq, nchunks=1, Gb=None):
    """Mq[r] = M(q[r]) + diag(armature) for all rows q (N, n); a floating base of inertia Gb
    (6, 6): Mq (N, n+6, n+6), the base first. ``nchunks`` is ignored (the old signature)."""
    pl = reference.plan(G, parent, tip, Gb)
    zero6 = np.zeros(6)
    base = None if Gb is None else (HOME, zero6, zero6[:3])
    for r in range(q.shape[0]):
        Mq[r] = mass_and_bias(C, k, A, G, pl, Ttip, q[r], q[r], zero6, zero6, None, armature, base)[
            0
        ]


def forward_dynamics_rows(
    C, k, A, G, Ttip, parent, tip, q, qd, tau, vdot0, ftip, fext, armature, viscous, coulomb,
    vscale, qdd, ok, nchunks=1, Gb=None, base=None,
):  # fmt: skip
    """qdd[r] by :func:`forward_row` for all rows (ftip (1 or N, 6), fext None or (1 or N,
    n(+1), 6), ``base`` a :class:`rnea.kernel.reference.Base` on a floating base); ok[r] = 0
    and qdd[r] NaN where a row fails."""
    pl = reference.plan(G, parent, tip, Gb)
    for r in range(q.shape[0]):
        f = ftip[r] if ftip.shape[0] > 1 else ftip[0]
        fe = None if fext is None else fext[r] if fext.shape[0] > 1 else fext[0]
        b = None if Gb is None else (base.pose[r], base.twist[r], base.g)
        good = forward_row(
            C, k, A, G, pl, Ttip, q[r], qd[r], tau[r], vdot0, f, fe, armature, viscous, coulomb,
            vscale, qdd[r], b,
        )  # fmt: skip
        ok[r] = 1 if good else 0
        if not good:
            qdd[r] = np.nan
