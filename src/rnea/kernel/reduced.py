"""The algorithms on a model's coordinates when they are not the kernel's joints.

A model with mimic or ball joints (``not model.coordinates.trivial``, see
:mod:`rnea.model.coordinates`) takes rows of its coordinates: q (N, nq), velocities and
accelerations (N, nv). Each algorithm maps them to the kernel joints' rows
(``coordinates.kernel_rows``), runs the kernel on them (the same model with trivial
coordinates, :func:`kernel_model`) and maps the result back with the constant velocity map
P (n, nv), qd_k = P v:

    tau_u = P^T tau_k(q_k, qd_k, qdd_k)        inverse dynamics (Pinocchio's convention:
                                               a master's torque includes its mimics')
    M_u   = P^T M_k P                          the mass matrix (armature included)
    g_u, c_u, (J^T F)_u, friction_u = P^T of the kernel's
    qdd_u = M_u^-1 (tau_u - h_u)               forward dynamics, h_u = tau_u at qdd_u = 0
                                               (Cholesky per row)
    Y_u   = P^T Y_k                            the regressor (virtual links' columns dropped)

A floating base's six rows and columns pass through unchanged (P is the identity on them).
A mimic joint's armature and friction act on its own kernel joint, at its own velocity
a qd_m, and reach the master through P^T: armature a^2 in M_u, friction a f(a qd_m).

The public functions (:func:`rnea.inverse_dynamics`, :func:`rnea.mass_matrix`, ...) call
these when the coordinates are not trivial; trivial coordinates never come here.
"""

from __future__ import annotations

import dataclasses
import weakref

import numpy as np

from ..errors import RneaError, RobotError
from ..model import Model, lie
from ..model import ball as _ball
from ..model.coordinates import Coordinates
from . import core, dynamics, spatial, terms

_KERNEL_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def kernel_model(model: Model) -> Model:
    """``model`` with trivial coordinates: its n kernel joints as independent joints (the
    model the kernel runs; cached per model)."""
    if model.coordinates.trivial:
        return model
    out = _KERNEL_MODELS.get(model)
    if out is None:
        out = dataclasses.replace(
            model, mimic=(), coordinates=Coordinates.identity(model.n, model.joint_names)
        )
        _KERNEL_MODELS[model] = out
    return out


def refuse(model: Model, function: str):
    """A one-line RobotError for a function that does not take mimic or ball joints yet
    (rather than a wrong number); nothing for trivial coordinates."""
    if not model.coordinates.trivial:
        raise RobotError(f"{function} does not take mimic/ball joints yet ({model.name})")


def _rows(model: Model, name: str, x, position: bool, N: int | None) -> np.ndarray:
    """``x`` as (N, nq) (``position``) or (N, nv) float64 rows, or a one-line error naming
    the coordinates."""
    width = model.coordinates.nq if position else model.coordinates.nv
    if x is None:
        raise RneaError(f"{name} is missing: an array (N, {width}) or ({width},) is needed")
    a = dynamics.real_array(name, x)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != width:
        what, ball = ("position", 4) if position else ("velocity", 3)
        raise RneaError(
            f"{name} must have shape (N, {width}) or ({width},) for {model.name} (its "
            f"{what} coordinates: mimic joints have none, a ball joint {ball}), got "
            f"{np.shape(x)}"
        )
    if N is not None and a.shape[0] != N:
        raise RneaError(f"{name} has {a.shape[0]} rows, q has {N}")
    return np.ascontiguousarray(a)


def _q(model: Model, q) -> np.ndarray:
    return _rows(model, "q", q, True, None)


def _v(model: Model, name: str, x, N) -> np.ndarray:
    return _rows(model, name, x, False, N)


def _offset(model: Model) -> int:
    """Rows and columns of a floating base before the joints' (6, else 0)."""
    return 6 if model.floating else 0


def forces(model: Model, tau_k: np.ndarray) -> np.ndarray:
    """P^T on the joints' part of (..., o + n) kernel forces (o = 6 with a floating base):
    (..., o + nv)."""
    o = _offset(model)
    joints = model.coordinates.user_forces(tau_k[..., o:])
    if not o:
        return joints
    return np.concatenate([tau_k[..., :o], joints], axis=-1)


def full_map(model: Model) -> np.ndarray:
    """P with a floating base's identity block first: (o + n, o + nv)."""
    P, o = model.coordinates.P, _offset(model)
    if not o:
        return P
    out = np.zeros((o + P.shape[0], o + P.shape[1]))
    out[:o, :o] = np.eye(o)
    out[o:, o:] = P
    return out


def congruence(model: Model, X: np.ndarray) -> np.ndarray:
    """P^T X P for rows of square kernel matrices X (N, o + n, o + n): (N, o + nv, o + nv)."""
    Pf = full_map(model)
    return np.einsum("ia,nij,jb->nab", Pf, X, Pf, optimize=True)


def _kernel_inputs(model, q, qd, qdd, at_rest=False):
    """(single, q_k, qd_k, qdd_k) of checked coordinate rows (qd, qdd may be None;
    ``at_rest``: qdd = 0, whose kernel rows hold the balls' velocity products)."""
    single = np.ndim(q) == 1
    q = _q(model, q)
    N = q.shape[0]
    qd = None if qd is None else _v(model, "qd", qd, N)
    qdd = _zero(model, N) if at_rest else None if qdd is None else _v(model, "qdd", qdd, N)
    return (single, *model.coordinates.kernel_rows(q, qd, qdd))


def _zero(model, N):
    return np.zeros((N, model.coordinates.nv))


#: Stand-in for the core's dump arrays when there is no dump (not touched).
_NO_DUMP = np.empty((1, 1, 1))

#: Kernel joint values (rows times n) per kernel call of :func:`inverse_dynamics`, per
#: thread: the kernel rows of a block stay in cache and their memory is reused (fresh
#: pages for all N rows cost more than the gather itself), and a call's own cost is spread
#: over enough rows.
BLOCK_VALUES = 2**15


def _per_row(x, rows: slice, N: int):
    """``x`` (an array or None) cut to ``rows`` when it has one entry per row."""
    if x is None or np.ndim(x) < 2 or np.shape(x)[0] != N:
        return x
    return x[rows]


def inverse_dynamics(
    model, q, qd, qdd, ftip=None, *, base=None, fext=None, gravity=True, threads=None,
    compiled=None, out=None, mimic_torques=False,
):  # fmt: skip
    """tau_u = P^T tau_k (see :func:`rnea.inverse_dynamics`), (N, o + nv); with
    ``mimic_torques`` also (N, k) the mimic joints' own torques tau_k (in the order of
    ``coordinates.mimics``), as the tuple (tau_u, tau_mimic). The compiled core maps the
    rows itself, mimic and ball joints (:func:`rnea.kernel.core.coordinate_map`: the same
    bits as the map in numpy, but for a Coulomb term's tanh); the Python kernel
    (``compiled=False``) takes them in blocks of about :data:`BLOCK_VALUES` kernel values
    per thread."""
    single = np.ndim(q) == 1
    q = _q(model, q)
    N = q.shape[0]
    qd, qdd = _v(model, "qd", qd, N), _v(model, "qdd", qdd, N)
    c, o, K = model.coordinates, _offset(model), kernel_model(model)
    # The loads and the base checked against all N rows, then cut per block.
    ftip, fext, base = _checked_ends(K, ftip, fext, base, N)
    if out is None:
        tau = np.empty((N, o + c.nv))
    else:
        shape = (o + c.nv,) if single else (N, o + c.nv)
        ins = {"q": q, "qd": qd, "qdd": qdd, "ftip": ftip, "fext": fext}
        tau = dynamics.checked_out(model, out, shape, **ins).reshape(N, o + c.nv)
    own = np.empty((N, len(c.mimics))) if mimic_torques else None
    # The compiled core maps the rows as it stages them (no kernel rows in numpy); else
    # the kernel on blocks of kernel rows.
    mapped = dynamics.use_compiled(compiled)
    if mapped and N:
        _mapped_call(model, (q, qd, qdd), ftip, fext, base, gravity, threads, tau, own=own)
    mimic = [o + m.joint for m in c.mimics]
    step = max(1, BLOCK_VALUES // model.n) * dynamics.worker_count(threads)
    for a in range(0, 0 if mapped else N, step):
        rows = slice(a, min(N, a + step))
        b = base
        if model.floating:
            b = dynamics.BaseState(
                *(_per_row(x, rows, N) for x in (base.pose, base.twist, base.dtwist))
            )
        tau_k = dynamics.inverse_dynamics(
            K, *c.kernel_rows(q[rows], qd[rows], qdd[rows]), _per_row(ftip, rows, N), base=b,
            fext=_per_row(fext, rows, N), gravity=gravity, threads=threads, compiled=compiled,
        )  # fmt: skip
        tau[rows] = forces(model, tau_k)
        if own is not None:
            own[rows] = tau_k[:, mimic]
    result = out if out is not None else tau[0] if single else tau
    if not mimic_torques:
        return result
    return result, (own[0] if single else own)


def _checked_ends(K, ftip, fext, base, N):
    """(ftip, fext, base) checked against N rows on the kernel model K: ftip None or
    (6,) / (1 or N, 6), fext as :func:`rnea.kernel.dynamics.checked_loads`, base a
    :class:`rnea.BaseState` (floating) or as given."""
    ftip = None if ftip is None else dynamics.real_array("ftip", ftip)
    if ftip is not None and (ftip.ndim not in (1, 2) or ftip.shape[-1] != 6 or (
        ftip.ndim == 2 and ftip.shape[0] not in (1, N))):  # fmt: skip
        raise RneaError(f"ftip must have shape (6,) or ({N}, 6), got {ftip.shape}")
    fext = dynamics.checked_loads(K, fext, N)
    if K.floating:
        base = dynamics.base_state(base)
        dynamics.checked_base(K, base, N, K.vdot0)
    return ftip, fext, base


def _mapped_call(model, rows, ftip, fext, base, gravity, threads, tau, dump=None, **kw):
    """The compiled core on checked rows (q, qd, qdd) of the coordinates (N > 0), mapped
    as it stages them (:func:`rnea.kernel.core.coordinate_map`): tau (N, o + nv) P^T of
    the kernel's torques, with the joint terms unless ``dump``, a tuple of T, V, Vd, F
    arrays in the core's layout to fill (then the rigid bodies alone); ``kw`` own,
    kernel_tau as :func:`rnea.kernel.core.newton_euler` takes them."""
    K, N = kernel_model(model), rows[0].shape[0]
    vdot0 = dynamics.base_acceleration(K, gravity)
    tip = np.zeros((1, 6)) if ftip is None else np.ascontiguousarray(ftip.reshape(-1, 6))
    core.newton_euler(
        K, *rows, vdot0, tip, fext, tau, *(dump or (_NO_DUMP,) * 4), dump is not None,
        dynamics.worker_count(threads), base=dynamics.checked_base(K, base, N, vdot0),
        coordinates=core.coordinate_map(model, terms=dump is None), **kw,
    )  # fmt: skip


def newton_euler_rows(model, q, qd, qdd, ftip=None, *, base=None, fext=None, gravity=True,
                      threads=None, compiled=None):  # fmt: skip
    """The recursion's rigid-body results on rows of the coordinates (N, nq), (N, nv), in
    the kernel's dump layout: (tau (N, o + nv) = P^T tau_k, tau_k (N, o + n), T (b, 12, N),
    V, Vd, F (b, 6, N)) over the b kernel links (with a floating base the base first). The
    compiled core maps the rows as :func:`inverse_dynamics` does (the same transforms);
    ``compiled=False`` the numpy map around the Python kernel."""
    q = _q(model, q)
    N = q.shape[0]
    qd, qdd = _v(model, "qd", qd, N), _v(model, "qdd", qdd, N)
    K, o = kernel_model(model), _offset(model)
    if not (dynamics.use_compiled(compiled) and N):
        q_k, qd_k, qdd_k = model.coordinates.kernel_rows(q, qd, qdd)
        _, q_k, qd_k, qdd_k, tip, vdot0 = dynamics.prepare(K, q_k, qd_k, qdd_k, ftip, gravity)
        fext = dynamics.checked_loads(K, fext, N)
        b = dynamics.checked_base(K, base, N, vdot0)
        tau_k, *dumps = dynamics.run(K, q_k, qd_k, qdd_k, tip, vdot0, True, compiled, threads,
                                     fext, b)  # fmt: skip
        return (forces(model, tau_k), tau_k, *dumps)
    ftip, fext, base = _checked_ends(K, ftip, fext, base, N)
    links = K.n + 1 if K.floating else K.n
    dumps = tuple(np.empty((links, w, N)) for w in (12, 6, 6, 6))
    tau, tau_k = np.empty((N, o + model.coordinates.nv)), np.empty((N, o + K.n))
    _mapped_call(model, (q, qd, qdd), ftip, fext, base, gravity, threads, tau, dumps,
                 kernel_tau=tau_k)  # fmt: skip
    return (tau, tau_k, *dumps)


def newton_euler(model, q, qd, qdd, ftip=None, *, base=None, fext=None, gravity=True,
                 threads=None, compiled=None):  # fmt: skip
    """The recursion's quantities per kernel link, ``tau`` the coordinates' P^T tau_k and
    ``kernel_tau`` the kernel joints' own (see :class:`rnea.NewtonEuler`), rigid bodies
    alone; the compiled core maps the rows as :func:`inverse_dynamics` does."""
    single = np.ndim(q) == 1
    tau, tau_k, *dumps = newton_euler_rows(
        model, q, qd, qdd, ftip, base=base, fext=fext, gravity=gravity, threads=threads,
        compiled=compiled,
    )  # fmt: skip
    return dynamics.dump_result(single, tau, *dumps, kernel_tau=tau_k)


def mass_matrix(model, q, *, out=None, threads=None, compiled=None):
    """M_u = P^T M_k P (armature included): (N, o + nv, o + nv)."""
    single, q_k, _, _ = _kernel_inputs(model, q, None, None)
    M_k = terms.mass_matrix(kernel_model(model), q_k, threads=threads, compiled=compiled)
    M = congruence(model, M_k)
    if out is not None:
        shape = M.shape[1:] if single else M.shape
        dynamics.checked_out(model, out, shape, q=q)[...] = M[0] if single else M
        return out
    return M[0] if single else M


def gravity_torques(model, q, *, base=None, gravity=True, threads=None, compiled=None):
    """g_u = P^T g_k(q_k): (N, o + nv)."""
    single, q_k, _, _ = _kernel_inputs(model, q, None, None)
    g = terms.gravity_torques(
        kernel_model(model), q_k, base=base, gravity=gravity, threads=threads, compiled=compiled
    )
    return forces(model, g)[0] if single else forces(model, g)


def bias_torques(model, q, qd, *, base=None, threads=None, compiled=None):
    """c_u = P^T ID_k(q_k, qd_k, qdd_k(qdd = 0)) of the rigid bodies, without gravity (a
    ball's velocity product enters qdd_k): (N, o + nv)."""
    single, q_k, qd_k, qdd_k = _kernel_inputs(model, q, qd, None, at_rest=True)
    K = kernel_model(model)
    if model.floating:  # the base's twist alone
        base = dynamics.BaseState(twist=dynamics.base_state(base).twist)
    tau = dynamics.inverse_dynamics(
        K, q_k, qd_k, qdd_k, base=base, gravity=False, threads=threads, compiled=compiled
    )
    tau = np.atleast_2d(tau)
    # Less the joint terms inverse dynamics adds (the bias is the rigid bodies').
    tau[:, _offset(model) :] -= K.armature * qdd_k + dynamics.joint_friction(K, qd_k)
    tau = forces(model, tau)
    return tau[0] if single else tau


def tip_torques(model, q, ftip, *, threads=None, compiled=None):
    """(J^T F_tip)_u = P^T (J^T F_tip)_k: (N, nv)."""
    single, q_k, _, _ = _kernel_inputs(model, q, None, None)
    tau = terms.tip_torques(kernel_model(model), q_k, ftip, threads=threads, compiled=compiled)
    tau = forces(model, np.atleast_2d(tau))
    return tau[0] if single else tau


def friction_torques(model, qd):
    """P^T friction_k(P qd): (N, nv) or (nv,)."""
    qd = dynamics.real_array("qd", qd)
    if qd.shape[-1:] != (model.coordinates.nv,):
        raise RneaError(
            f"qd must have shape (N, {model.coordinates.nv}) or ({model.coordinates.nv},) "
            f"for {model.name}, got {qd.shape}"
        )
    qd_k = model.coordinates.kernel_velocities(qd)
    return model.coordinates.user_forces(dynamics.joint_friction(model, qd_k))


def _user_tau(model, tau, N):
    """tau (N, nv), or (N, o + nv) with a floating base (a zero base wrench when absent)."""
    nv, o = model.coordinates.nv, _offset(model)
    a = dynamics.real_array("tau", tau)
    if a.ndim == 1:
        a = a[None, :]
    if o and a.ndim == 2 and a.shape == (N, nv):
        return np.concatenate([np.zeros((N, o)), a], axis=1)
    if a.ndim != 2 or a.shape != (N, o + nv):
        also = f" or ({N}, {o + nv}) (the base's wrench first)" if o else ""
        raise RneaError(f"tau must have shape ({N}, {nv}){also} for {model.name}, got {a.shape}")
    return a


def forward_rows(model, q, qd, tau, ftip, gravity, threads, compiled, fext=None, base=None):
    """(qdd (N, o + nv), ok (N,) bool, q): qdd = M_u^-1 (tau_u - h_u), NaN and ok False
    where M_u is not positive definite (or the row is not finite)."""
    q = _q(model, q)
    N = q.shape[0]
    qd = _v(model, "qd", qd, N)
    tau = _user_tau(model, tau, N)
    q_k, qd_k, qdd_k = model.coordinates.kernel_rows(q, qd, _zero(model, N))
    K = kernel_model(model)
    b = None
    if model.floating:  # the bias at a zero base acceleration
        state = dynamics.base_state(base)
        b = dynamics.BaseState(state.pose, state.twist, None)
    elif base is not None:
        dynamics.checked_base(model, base, 1, model.vdot0)  # the error for a fixed base
    h = forces(
        model,
        dynamics.inverse_dynamics(
            K, q_k, qd_k, qdd_k, ftip, base=b, fext=fext, gravity=gravity, threads=threads,
            compiled=compiled,
        ).reshape(N, -1),
    )  # fmt: skip
    M = congruence(model, terms.mass_matrix(K, q_k, threads=threads, compiled=compiled))
    return (*_solve(M, tau - h), q)


def _solve(M, rhs):
    """(x, ok): x = M^-1 rhs per row by Cholesky; NaN and ok False where M is not positive
    definite or a row is not finite."""
    N = rhs.shape[0]
    x = np.full(rhs.shape, np.nan)
    ok = np.isfinite(M).all(axis=(1, 2)) & np.isfinite(rhs).all(axis=1)
    try:
        L = np.linalg.cholesky(M[ok])
    except np.linalg.LinAlgError:
        L = None
    if L is None:  # find the failing rows one by one
        for r in np.flatnonzero(ok):
            try:
                Lr = np.linalg.cholesky(M[r])
            except np.linalg.LinAlgError:
                ok[r] = False
                continue
            x[r] = np.linalg.solve(Lr.T, np.linalg.solve(Lr, rhs[r]))
        return x, ok
    if N and ok.any():
        y = np.linalg.solve(L, rhs[ok][..., None])
        x[ok] = np.linalg.solve(np.swapaxes(L, 1, 2), y)[..., 0]
    return x, ok


def forward_dynamics(model, q, qd, tau, ftip=None, *, base=None, fext=None, gravity=True,
                     threads=None, compiled=None):  # fmt: skip
    """qdd_u = M_u^-1 (tau_u - h_u): (N, o + nv) (see :func:`rnea.forward_dynamics`)."""
    single = np.ndim(q) == 1
    qdd, ok, q = forward_rows(model, q, qd, tau, ftip, gravity, threads, compiled, fext, base)
    if not ok.all():
        bad = np.flatnonzero(~ok & np.isfinite(q).all(axis=1))
        if bad.size:
            raise RneaError(
                terms.not_positive_definite(model, f"row {bad[0]} (q = {q[bad[0]].tolist()})")
            )
    return qdd[0] if single else qdd


def id_derivatives(model, q, qd, qdd, ftip=None, *, base=None, fext=None, gravity=True,
                   threads=None, compiled=None):  # fmt: skip
    """d tau_u / d (q, v, vdot), each (N, o + nv, o + nv): P^T (d tau_k/d q_k) P etc.; a
    ball's columns in its chart q (x) exp(delta) with the terms of
    :func:`rnea.model.ball.chart_derivatives` (see :mod:`rnea.model.ball`)."""
    from .derivatives import Derivatives, friction_derivative
    from .derivatives import id_derivatives as kernel_derivatives

    single = np.ndim(q) == 1
    q = _q(model, q)
    N = q.shape[0]
    qd, qdd = _v(model, "qd", qd, N), _v(model, "qdd", qdd, N)
    q_k, qd_k, qdd_k = model.coordinates.kernel_rows(q, qd, qdd)
    options = {"base": base, "fext": fext, "gravity": gravity, "threads": threads}
    options["compiled"] = compiled
    d = kernel_derivatives(kernel_model(model), q_k, qd_k, qdd_k, ftip, **options)
    dq_k, dqd_k, M_k = (np.asarray(x).reshape(N, *np.shape(x)[-2:]) for x in d)
    Pf = full_map(model)
    dq, dv = dq_k @ Pf, dqd_k @ Pf
    balls = model.coordinates.balls
    if balls:
        # The chart terms are the rigid body's: a ball's joint terms (armature, friction)
        # act at its velocity joints' rates and accelerations, which the chart holds still.
        K, o = kernel_model(model), _offset(model)
        tau_k = dynamics.inverse_dynamics(K, q_k, qd_k, qdd_k, ftip, **options)
        rigid = tau_k.reshape(N, -1)[:, o:] - K.armature * qdd_k
        rigid -= dynamics.joint_friction(K, qd_k)
        with np.errstate(over="ignore"):  # cosh^2 of a large qd / v_s: inf, a slope of 0
            slope = friction_derivative(K, qd_k)
        for b in balls:
            w, dw = qd[:, b.v0 : b.v0 + 3], qdd[:, b.v0 : b.v0 + 3]
            Dqd, Dqdd, Dw = _ball.chart_derivatives(w, dw)
            v3 = list(b.kernel[3:])
            rows = [o + k for k in v3]
            cols = slice(o + b.v0, o + b.v0 + 3)
            dq[:, :, cols] += dqd_k[:, :, rows] @ Dqd + M_k[:, :, rows] @ Dqdd
            # Less the joint terms' share of those two, on the ball's own rows.
            dq[:, rows, cols] -= slope[:, v3, None] * Dqd + K.armature[v3, None] * Dqdd
            dq[:, rows, cols] += _ball.chart_moments(rigid[:, v3])
            dv[:, :, cols] += M_k[:, :, rows] @ Dw
    PT = Pf.T
    out = [PT @ dq, PT @ dv, PT @ M_k @ Pf]
    if single:
        out = [x[0] for x in out]
    return Derivatives(*out)


# ---------------------------------------------------------------------------------------
# Simulation on the coordinates: RK4 on (q, v) with equal substeps, as terms.simulate. A
# ball's quaternion moves in the chart q = q_c (x) exp(delta) about its value q_c at the
# substep's start (delta' = J_r(delta)^-1 w; Munthe-Kaas), the scalars as themselves.


def _dexp_inverse(phi: np.ndarray, w: np.ndarray) -> np.ndarray:
    """J_r(phi)^-1 w (3,): the chart rate of a rotation vector phi under the body rate w."""
    theta2 = float(phi @ phi)
    if theta2 < 1e-8:  # the series of the coefficient below
        c = 1.0 / 12.0 + theta2 / 720.0
    else:
        theta = np.sqrt(theta2)
        c = 1.0 / theta2 - (1.0 + np.cos(theta)) / (2.0 * theta * np.sin(theta))
    pw = np.cross(phi, w)
    return w + 0.5 * pw + c * np.cross(phi, pw)


class _Chart:
    """The state about a point X_c, as a chart x (o + nv,) -> X, and the rate of x under the
    velocity V. X = (a floating base's pose (7), then q (nq)); V = (its body twist (6), then
    v (nv)); x = (xi, the joints' chart): the base's pose T_c exp([xi]) moves with
    dexp^-1_{-xi}(V_b) (its series to the terms RK4 needs, as the kernel's floating base),
    a ball's quaternion q_c (x) exp(delta) with J_r(delta)^-1 w, a scalar joint as itself."""

    def __init__(self, coordinates: Coordinates, floating: bool):
        self.c = coordinates
        self.o, self.p = (6, 7) if floating else (0, 0)  # the base's share of x and of X
        scalar = [j for j in coordinates.joints if j.kind == "scalar"]
        self.scalar_q = self.p + np.array([j.q0 for j in scalar], dtype=int)
        self.scalar_v = self.o + np.array([j.v0 for j in scalar], dtype=int)

    def point(self, Xc: np.ndarray, x: np.ndarray) -> np.ndarray:
        X = Xc.copy()
        X[self.scalar_q] += x[self.scalar_v]
        for b in self.c.balls:
            q0, v0 = self.p + b.q0, self.o + b.v0
            X[q0 : q0 + 4] = _ball.integrate(Xc[None, q0 : q0 + 4], x[None, v0 : v0 + 3], 1.0)[0]
        if self.o:
            R = _ball.rotation(Xc[None, 3:7])[0]
            X[:3] += R @ lie.exp_se3(x[:6])[:3, 3]
            X[3:7] = _ball.integrate(Xc[None, 3:7], x[None, :3], 1.0)[0]
        return X

    def rate(self, x: np.ndarray, V: np.ndarray) -> np.ndarray:
        out = V.copy()
        for b in self.c.balls:
            s = slice(self.o + b.v0, self.o + b.v0 + 3)
            out[s] = _dexp_inverse(x[s], V[s])
        if self.o:  # V + [xi, V] / 2 + [xi, [xi, V]] / 12
            bracket = spatial.ad(x[:6], V[:6])
            out[:6] = V[:6] + 0.5 * bracket + spatial.ad(x[:6], bracket) / 12.0
        return out


class _Stop(Exception):
    """Forward dynamics failed in a substep: status 1 (M not positive definite) or 2 (the
    state is not finite), as the kernel's simulation reports them."""

    def __init__(self, status: int):
        super().__init__(status)
        self.status = status


def _rk4_step(chart: _Chart, qc, v, a, h, accel):
    """One classical RK4 substep from (qc, v), a the acceleration there, in the chart about
    qc: (q, v) at its end."""
    kx = chart.rate(np.zeros_like(v), v)
    x1, v1 = 0.5 * h * kx, v + 0.5 * h * a
    dx, dv = kx.copy(), a
    for step, weight in ((0.5 * h, 2.0), (h, 2.0), (None, 1.0)):
        a1 = accel(chart.point(qc, x1), v1)
        k1 = chart.rate(x1, v1)
        dx, dv = dx + weight * k1, dv + weight * a1
        if step is not None:
            x1, v1 = step * k1, v + step * a1
    return chart.point(qc, h / 6.0 * dx), v + h / 6.0 * dv


def simulate(model, t, tau, q0, qd0=None, *, base=None, dt=terms.DEFAULT_DT, ftip=None,
             fext=None, gravity=True, compiled=None):  # fmt: skip
    """Integrate the forward dynamics of the coordinates (see :func:`rnea.simulate`): q
    (K, nq), qd (K, nv) and qdd (K, o + nv); a ball's quaternion stays on the unit sphere,
    and a floating base's pose (K, 7) moves on SE(3) (``base``: its initial pose and body
    twist)."""
    dt = terms.check_dt(dt)
    t = np.ascontiguousarray(np.asarray(t, dtype=np.float64))
    if t.ndim != 1 or not np.isfinite(t).all():
        raise RneaError(f"t must be finite, of shape (K,), got shape {t.shape}")
    gaps = np.diff(t)
    if (gaps <= 0).any():
        r = int(np.flatnonzero(gaps <= 0)[0]) + 1
        raise RneaError(f"t must increase strictly: t[{r}] = {t[r]:g} after {t[r - 1]:g}")
    c, o, K = model.coordinates, _offset(model), t.size
    q0 = _q(model, q0)
    qd0 = _zero(model, 1) if qd0 is None else _v(model, "qd0", qd0, 1)
    if q0.shape[0] != 1 or not (np.isfinite(q0).all() and np.isfinite(qd0).all()):
        raise RneaError(f"q0 and qd0 must be one finite row ({c.nq},) and ({c.nv},)")
    b0 = dynamics.checked_base(model, base, 1, model.vdot0)  # None for a fixed base
    tau = _user_tau(model, tau, K)
    ftip = None if ftip is None else np.broadcast_to(dynamics.real_array("ftip", ftip), (K, 6))
    fext = dynamics.checked_loads(model, fext, K)
    counts = terms.interval_substeps(t, dt)
    steps = float(counts.sum()) if K > 1 else 0.0
    if steps > terms.MAX_SIMULATE_STEPS:
        raise RneaError(terms.too_many_steps(steps, dt), params=("dt",))
    chart = _Chart(c, model.floating)
    p = chart.p
    X, V, acc = np.empty((K, p + c.nq)), np.empty((K, o + c.nv)), np.empty((K, o + c.nv))
    X[0, p:], V[0, o:] = q0[0], qd0[0]
    if b0 is not None:
        X[0, :7], V[0, :6] = b0.pose[0], b0.twist[0]
    for r in range(K):
        args = (
            None if ftip is None else ftip[r],
            gravity, None, compiled,
            None if fext is None else fext[r if fext.shape[0] > 1 else 0],
        )  # fmt: skip

        def accel(X, V, r=r, args=args):
            b = dynamics.BaseState(X[:7], V[:6]) if o else None
            a, ok, _ = forward_rows(model, X[None, p:], V[None, o:], tau[r : r + 1], *args, b)
            if not ok[0]:
                raise _Stop(1 if np.isfinite(X).all() and np.isfinite(V).all() else 2)
            return a[0]

        time = float(t[r])
        try:
            acc[r] = accel(X[r], V[r])
            if r == K - 1:
                break
            h = (t[r + 1] - t[r]) / counts[r]
            x, v, a = X[r], V[r], acc[r]
            for step in range(int(counts[r])):
                time = float(t[r] + step * h)
                if step:
                    a = accel(x, v)
                x, v = _rk4_step(chart, x, v, a, h, accel)
        except _Stop as stop:
            raise RneaError(terms.failure_message(model, stop.status, time, dt)) from None
        X[r + 1], V[r + 1] = x, v
        if not (np.isfinite(x).all() and np.isfinite(v).all()):
            raise RneaError(terms.failure_message(model, 2, float(t[r + 1]), dt))
    if not o:
        return terms.Simulation(t, X, V, acc)
    return terms.Simulation(t, X[:, 7:], V[:, 6:], acc, X[:, :7], V[:, :6])


# ---------------------------------------------------------------------------------------
# The regressor: Y_u = P^T Y_k, the virtual links' (massless) columns dropped.


def _kept(model: Model, friction) -> np.ndarray:
    """(p_k,) bool: the kernel regressor's columns that are parameters of the coordinates'
    (all but the ten of each virtual link)."""
    from . import regressor as _regressor

    K = kernel_model(model)
    p = len(_regressor.parameter_names(K, friction))
    keep = np.ones(p, dtype=bool)
    virtual = getattr(model, "virtual", None)
    if virtual is not None:
        first = 10 if model.floating else 0  # a floating base's ten come first
        for j in np.flatnonzero(np.asarray(virtual, dtype=bool)):
            keep[first + 10 * j : first + 10 * j + 10] = False
    return keep


def parameter_names(model: Model, friction=False) -> list:
    """:func:`rnea.parameter_names` of the kernel links, the virtual ones left out."""
    from . import regressor as _regressor

    names = _regressor.parameter_names(kernel_model(model), friction)
    return [x for x, k in zip(names, _kept(model, friction)) if k]


def parameters(model: Model, friction=False, frames=None) -> np.ndarray:
    """:func:`rnea.parameters` of the kernel links, the virtual ones left out."""
    from . import regressor as _regressor

    return _regressor.parameters(kernel_model(model), friction, frames)[_kept(model, friction)]


def row_names(model: Model) -> list:
    """The names of the coordinates' force rows: ``{i}`` for the i-th independent joint
    (1-based; a ball joint counts as one), ``{name}_mx`` .. ``{name}_mz`` for a ball."""
    out = []
    for i, j in enumerate(model.coordinates.joints, start=1):
        out += [f"{j.name}_{c}" for c in ("mx", "my", "mz")] if j.kind == "ball" else [str(i)]
    return out


def known_joint_torques(model: Model, qd, qdd, friction=False) -> np.ndarray:
    """P^T of the kernel joints' :func:`rnea.known_joint_torques` at P qd and the kernel
    accelerations of qdd: (N, nv) or (nv,)."""
    from . import regressor as _regressor

    c = model.coordinates
    qd = dynamics.real_array("qd", qd)
    qdd = dynamics.real_array("qdd", qdd)
    known = _regressor.known_joint_torques(
        kernel_model(model), c.kernel_velocities(qd), c.kernel_accelerations(qd, qdd), friction
    )
    return c.user_forces(known)


def regressor(model, q, qd, qdd, ftip=None, *, friction=False, gravity=True, offset=False,
              base=None, threads=None, compiled=None):  # fmt: skip
    """Y_u (N, o + nv, p) = P^T Y_k without the virtual links' columns (and tau_0 =
    P^T tau_0,k with ``offset``); see :func:`rnea.regressor`."""
    from . import regressor as _regressor

    single, q_k, qd_k, qdd_k = _kernel_inputs(model, q, qd, qdd)
    got = _regressor.regressor(
        kernel_model(model), q_k, qd_k, qdd_k, ftip, friction=friction, gravity=gravity,
        offset=offset, base=base, threads=threads, compiled=compiled,
    )  # fmt: skip
    Y_k, tau0 = got if offset else (got, None)
    Y_k = Y_k[None] if single else Y_k
    Y = np.swapaxes(forces(model, np.swapaxes(Y_k, 1, 2)), 1, 2)
    Y = np.ascontiguousarray(Y[:, :, _kept(model, friction)])
    if single:
        Y = Y[0]
    if not offset:
        return Y
    return Y, forces(model, np.asarray(tau0))
