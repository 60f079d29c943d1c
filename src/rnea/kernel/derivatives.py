"""Analytic derivatives of inverse dynamics: d tau / d q, d tau / d qd, d tau / d qdd.

``tau = ID(q, qd, qdd, F_tip, fext) + armature qdd + friction(qd)`` as
:func:`rnea.inverse_dynamics` computes it is differentiated exactly (no finite
differences) by the compiled core, which propagates the directional derivative of every
coordinate through the same Newton–Euler recursion (forward mode; a perturbation of joint j
changes the forward pass only below j and the backward pass only below j and on the path
from j to the base). The joint terms add on the diagonals: viscous + coulomb /
coulomb_velocity sech^2(qd / coulomb_velocity) to d tau / d qd, the armature to
d tau / d qdd, which is the mass matrix :func:`rnea.mass_matrix`.

A floating base: nv = n + 6 rows and columns, the base first. The rows are the residual
wrench (m, f) on {b} in {b} then the joint torques, as :func:`rnea.inverse_dynamics`
returns them. The base's columns are, for d/dq, the body twist xi = (w, v) of a
perturbation of the pose T_sb exp([xi]) (right-multiplied, in {b}); for d/dqd the
components of the body twist (w_b, v_b); for d/dqdd those of its derivative. Pinocchio's
free-flyer (computeRNEADerivatives) is the same matrix with the base's halves swapped in
rows and columns (linear first).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..model import Model
from . import core, dynamics, spatial


class Derivatives(NamedTuple):
    """The partial derivatives of the torques, each (N, nv, nv) (or (nv, nv) for one row),
    ``[row, i, j]`` = d tau_i / d x_j, nv = n (a fixed base) or n + 6 (a floating base,
    the base first: see :mod:`rnea.kernel.derivatives`). Units: those of tau_i over those
    of x_j (N m / rad, N m s / rad, kg m^2, ...).

    dtau_dq    d tau / d q
    dtau_dqd   d tau / d qd (viscous and Coulomb friction on the diagonal)
    dtau_dqdd  d tau / d qdd = M(q) + diag(armature)
    """

    dtau_dq: np.ndarray
    dtau_dqd: np.ndarray
    dtau_dqdd: np.ndarray


def id_derivatives(
    model: Model, q, qd, qdd, ftip=None, *, base=None, fext=None, gravity=True,
    threads: int | None = None, compiled: bool | None = None,
) -> Derivatives:  # fmt: skip
    """d tau / d (q, qd, qdd) of :func:`rnea.inverse_dynamics` at each row: a
    :class:`Derivatives` of three (N, nv, nv) arrays, or (nv, nv) for one row.

    The arguments are :func:`rnea.inverse_dynamics`' (q, qd, qdd (N, n) or (n,); ftip (6,)
    or (N, 6) in {n+1}; fext loads in {0}; gravity; a floating base's ``base``, whose
    dtwist enters like qdd); ``ftip``, ``fext`` (in {0}, each at its point) and gravity are
    held fixed. ``compiled=False``: the readable Python reference of the same propagation
    (numpy over the rows, slowly; equal to the compiled core to rounding, not bit for bit).

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        qd: Joint velocities, like q (rad/s or m/s).
        qdd: Joint accelerations, like q (rad/s^2 or m/s^2).
        ftip: The end-effector's wrench on the environment in {n+1}, (6,) or (N, 6).
        base: A floating base's motion (a :class:`rnea.BaseState`); its pose is perturbed
            by a body twist.
        fext: Loads on the links in {0}, (N, n, 6) or (n, 6).
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        threads: Threads for the compiled core.
        compiled: False runs the numpy reference instead.

    Returns:
        dtau_dq, dtau_dqd, dtau_dqdd (= M), each (N, nv, nv) or (nv, nv) for one row, nv =
        n (n + 6 on a floating base, the base first).

    Raises:
        RneaError: As :func:`rnea.inverse_dynamics`.
    """
    if not model.coordinates.trivial:
        return dynamics.reduced.id_derivatives(
            model, q, qd, qdd, ftip, base=base, fext=fext, gravity=gravity, threads=threads,
            compiled=compiled,
        )  # fmt: skip
    single, q, qd, qdd, ftip, vdot0 = dynamics.prepare(model, q, qd, qdd, ftip, gravity)
    N, nv = q.shape[0], model.nv
    fext = dynamics.checked_loads(model, fext, N)
    b = dynamics.checked_base(model, base, N, vdot0)
    workers = dynamics.worker_count(threads)
    out = [np.empty((N, nv, nv)) for _ in range(3)]
    joint = model.joint_terms
    if not N:
        pass
    elif not dynamics.use_compiled(compiled):
        out = _reference(model, q, qd, qdd, ftip, vdot0, fext, b)
    else:
        base = b if model.floating else None
        core.id_derivatives(model, q, qd, qdd, vdot0, ftip, fext, *joint, *out, workers, base=base)
    if single:
        out = [x[0] for x in out]
    return Derivatives(*out)


# ---------------------------------------------------------------------------------------
# The readable reference: the propagation of the compiled core (derivatives.cpp), on numpy
# arrays over the rows, every direction through every link (the links outside the
# direction's subtree get zeros by themselves).


def _mv(A, x):
    """A x for each row: A (N, a, b) or (a, b), x (N, b) or (b,)."""
    x = np.broadcast_to(x, (len(A) if np.ndim(A) == 3 else len(x), *np.shape(x)[-1:]))
    return np.einsum("ab,nb->na" if np.ndim(A) == 2 else "nab,nb->na", A, x)


def _bil(x, P):
    """-ad_x^T P for each row: (w x P_m + v x P_f, w x P_f)."""
    return -spatial.ad_transpose(np.broadcast_to(x, P.shape), P)


def _reference(model, q, qd, qdd, ftip, vdot0, fext, base):
    """[dq, dqd, dqdd] (N, nv, nv) as the compiled core computes them."""
    from . import reference

    N, n = q.shape
    nv, o = model.nv, model.nv - n
    floating = model.floating
    _, T12, V, Vd, F = dynamics.run(model, q, qd, qdd, ftip, vdot0, True, False, 1, fext, base)
    # Slots: 0 the base (zeros for a fixed one), s = i + 1 the link i; arrays (slot, N, k).
    pad = 0 if floating else 1
    T12, V, Vd, F = (
        np.concatenate([np.zeros((pad, x.shape[1], N)), x]).transpose(0, 2, 1)
        for x in (T12, V, Vd, F)
    )
    Ad = [spatial.adjoint_matrix(T12[s]) for s in range(n + 1)]  # slot 0: Ad_{T_{b,s}}
    G = [model.base_G if floating else np.zeros((6, 6)), *list(model.G)]
    ps = [0] + [int(p) + 1 for p in model.parent]
    A = [np.zeros(6), *list(model.A)]
    # The loads in their links' frames, Ad_{T_{0,s}}^T Fext_s with X_s = T_{s,0} composed along
    # the tree (X_0 = T_{b,s} on a floating base).
    L = np.zeros((n + 1, N, 6))
    if fext is not None:
        fe = np.broadcast_to(fext, (N, *fext.shape[1:]))
        X = reference.link_poses(list(T12), model.parent, T12[0] if floating else None)
        for s in range(pad, n + 1):
            L[s] = spatial.adjoint_inverse_transpose(X[s], fe[:, s - pad])

    def direction(head, dV0, dVd0, Y0, turns):
        """d tau (N, nv) of the direction that starts at slot ``head`` with dV, dVdot and Y
        (the turn of the frames, for the loads) there; ``turns``: T_head turns too."""
        dV, dVd, Y = (np.zeros((n + 1, N, 6)) for _ in range(3))
        dV[head], dVd[head], Y[head] = dV0, dVd0, Y0
        for s in range(head + 1, n + 1):  # parents first: zeros outside the subtree
            dV[s] = _mv(Ad[s], dV[ps[s]])
            dVd[s] = _mv(Ad[s], dVd[ps[s]]) + qd[:, s - 1, None] * spatial.ad(dV[s], A[s])
            Y[s] = _mv(Ad[s], Y[ps[s]])
        out = np.zeros((N, nv))
        dF = np.zeros((n + 1, N, 6))
        for s in range(n, -1, -1):
            if s == 0 and not floating:
                break
            f = (
                dF[s]
                + _mv(G[s], dVd[s])
                + _bil(dV[s], _mv(G[s], V[s]))
                + _bil(V[s], _mv(G[s], dV[s]))
                + _bil(Y[s], L[s])
            )
            if s == 0:
                out[:, :6] = f
                break
            out[:, o + s - 1] = f @ A[s]
            if turns and s == head:  # d Ad_{T_s}^T F_s = Ad_{T_s}^T (-ad_{A_s}^T F_s)
                f = f + _bil(A[s], F[s])
            if ps[s] > 0 or floating:
                dF[ps[s]] += np.einsum("nba,nb->na", Ad[s], f)
        return out

    dq, dqd, dqdd = (np.zeros((N, nv, nv)) for _ in range(3))
    zero = np.zeros((N, 6))
    for j in range(n):
        s, a = j + 1, np.broadcast_to(model.A[j], (N, 6))
        dv = spatial.ad(V[s], model.A[j])  # ad_{V_j} A_j
        u = _mv(Ad[s], Vd[ps[s]]) + qd[:, j, None] * dv
        dq[:, :, o + j] = direction(s, dv, spatial.ad(u, model.A[j]), a, True)
        dqd[:, :, o + j] = direction(s, a, dv, zero, False)
        dqdd[:, :, o + j] = direction(s, zero, a, zero, False)
    if floating:  # the pose turned by xi = e_k: Vdot_0 gains (0, xi_w x R^T g)
        Rg = _mv(Ad[0][:, :3, :3], np.broadcast_to(base.g, (N, 3)))
        for k in range(6):
            e = np.zeros((N, 6))
            e[:, k] = 1.0
            turn = np.concatenate([np.zeros((N, 3)), np.cross(e[:, :3], Rg)], axis=1)
            dq[:, :, k] = direction(0, zero, turn, e, False)
            dqd[:, :, k] = direction(0, e, zero, zero, False)
            dqdd[:, :, k] = direction(0, zero, e, zero, False)
    i = np.arange(o, nv)
    dqd[:, i, i] += friction_derivative(model, qd)
    dqdd[:, i, i] += model.armature
    return [dq, dqd, dqdd]


def friction_derivative(model: Model, qd) -> np.ndarray:
    """d friction / d qd per joint, (N, n) or (n,): viscous + c / coulomb_velocity
    sech^2(qd / coulomb_velocity), c = coulomb_pos for qd >= 0 and coulomb_neg below (the
    diagonal that :func:`id_derivatives` adds; at qd = 0 the slope on the qd >= 0 side)."""
    qd = np.asarray(qd, dtype=np.float64)
    x = qd / model.coulomb_velocity
    c = np.where(qd >= 0.0, model.coulomb_pos, model.coulomb_neg)
    return model.viscous + c / model.coulomb_velocity / np.cosh(x) ** 2


__all__ = ["Derivatives", "friction_derivative", "id_derivatives"]
