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
from . import dynamics
from ._core import floating_id_derivatives as _floating_core
from ._core import id_derivatives as _core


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


def id_derivatives(model: Model, q, qd, qdd, ftip=None, *, base=None, fext=None,
                   gravity=True, threads: int | None = None,
                   compiled: bool | None = None) -> Derivatives:
    """d tau / d (q, qd, qdd) of :func:`rnea.inverse_dynamics` at each row: a
    :class:`Derivatives` of three (N, nv, nv) arrays, or (nv, nv) for one row.

    The arguments are :func:`rnea.inverse_dynamics`' (q, qd, qdd (N, n) or (n,); ftip (6,)
    or (N, 6) in {n+1}; fext loads in {0}; gravity; a floating base's ``base``, whose
    dtwist enters like qdd); ``ftip``, ``fext`` and gravity are held fixed. ``compiled``:
    the derivatives exist only in the compiled core; compiled=False is refused.
    """
    from ..errors import RneaError

    if compiled is not None and not compiled:
        raise RneaError("id_derivatives has no Python reference kernel: leave compiled at "
                        "its default")
    single, q, qd, qdd, ftip, vdot0 = dynamics.prepare(model, q, qd, qdd, ftip, gravity)
    N, nv = q.shape[0], model.nv
    fext = dynamics.checked_loads(model, fext, N)
    b = dynamics.checked_base(model, base, N, vdot0)
    workers = dynamics.worker_count(threads)
    out = [np.empty((N, nv, nv)) for _ in range(3)]
    joint = (model.armature, model.viscous, model.coulomb, model.coulomb_velocity)
    if not N:
        pass
    elif model.floating:
        _floating_core(*model.kernel_constants, model.base_G, q, qd, qdd, b.pose, b.twist,
                       b.dtwist, b.g, np.zeros(6), ftip, fext, *joint, *out, workers)
    else:
        _core(*model.kernel_constants, q, qd, qdd, vdot0, ftip, fext, *joint, *out, workers)
    if single:
        out = [x[0] for x in out]
    return Derivatives(*out)


def friction_derivative(model: Model, qd) -> np.ndarray:
    """d friction / d qd per joint, (N, n) or (n,): viscous + coulomb / coulomb_velocity
    sech^2(qd / coulomb_velocity) (the diagonal that :func:`id_derivatives` adds)."""
    qd = np.asarray(qd, dtype=np.float64)
    x = qd / model.coulomb_velocity
    return model.viscous + model.coulomb / model.coulomb_velocity / np.cosh(x) ** 2


__all__ = ["Derivatives", "friction_derivative", "id_derivatives"]
