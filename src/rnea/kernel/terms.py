"""The rest of the dynamics, each term from the one Newton–Euler recursion.

With ID(q, qd, qdd, F_tip) the recursion of :mod:`rnea.kernel` (gravity on unless said):

    M(q)             column j = ID(q, 0, e_j), gravity and F_tip off, plus diag(armature)
    c(q, qd)         = ID(q, qd, 0), gravity off: Coriolis and centripetal torques
    g(q)             = ID(q, 0, 0): the torques that hold the robot still against gravity
    J(q)^T F_tip     = ID(q, 0, 0, F_tip), gravity off
    friction(qd)     = viscous qd + (coulomb_pos if qd >= 0 else coulomb_neg)
                       tanh(qd / coulomb_velocity) + offset
    tau              = M(q) qdd + c(q, qd) + g(q) + J^T F_tip + friction(qd)

and forward dynamics solves the last line for qdd; :func:`simulate` integrates it in time.
``rnea.inverse_dynamics`` is the last line evaluated directly. M(q) is computed by the
composite-rigid-body algorithm (:mod:`rnea.kernel.crba`) and forward dynamics by the
articulated-body algorithm (:mod:`rnea.kernel.aba`), compiled and interpreted alike (equal
to 1e-13 relative); they equal the definitions above up to rounding (the n + 1 recursions
are the tests' oracles, tests/oracles.py).

Shapes as in :func:`rnea.inverse_dynamics`: q, qd, qdd, tau (N, n) or (n,) for one row
(results then drop the row axis too); ftip (6,) for all rows or (N, 6). SI units; torques
N m (revolute) or N (prismatic). M includes the armature (reflected rotor inertia) because
that is the matrix that multiplies qdd in ``tau``; c, g and J^T F_tip are rigid-body terms.

A floating base (see :mod:`rnea.kernel.dynamics`): nv = n + 6 coordinates, the base's body twist
(w_b, v_b) in {b} first, so M is (N, n+6, n+6) (pose-independent), g, c and J^T F_tip are
(N, n+6) with the base's residual wrench (m, f) first, at the base's pose (``base``: the
pose for g, the twist for c), and forward dynamics takes tau (N, n) (no wrench on the base)
or (N, n+6) (the wrench (m, f) acting on {b}, in {b}, first) and gives (N, n+6):
(dw_b, dv_b, qdd), the base's acceleration as the derivative of its body twist.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError
from ..model import Model
from . import core, dynamics
from .dynamics import interpreted

# The interpreted algorithms (compiled=False and the joint-friction formula) load on first
# use: a compiled run never needs them.
aba = interpreted("aba")
crba = interpreted("crba")
_interpreted = interpreted("reference")

#: Default largest RK4 substep of :func:`simulate`, s.
DEFAULT_DT = 1e-3


#: The algorithms on mimic and ball joints' coordinates (see :mod:`rnea.kernel.dynamics`).
_reduced = dynamics.reduced


def _q_rows(model: Model, q):
    return np.ndim(q) == 1, dynamics.checked_rows(model, "q", q, None)


def _rigid(model, q, qd, qdd, ftip, gravity, threads, compiled, base=None):
    """The rigid-body recursion alone (no joint terms), with the row axis."""
    _, q, qd, qdd, ftip, vdot0 = dynamics.prepare(model, q, qd, qdd, ftip, gravity)
    b = dynamics.checked_base(model, base, q.shape[0], vdot0)
    return dynamics.run(model, q, qd, qdd, ftip, vdot0, False, compiled, threads, None, b)[0]


def _only(model, base, keep):
    """The base state with only ``keep`` ("pose" or "twist") of ``base``, the rest zero."""
    if not model.floating:
        return base
    b = dynamics.base_state(base)
    return dynamics.BaseState(**{keep: getattr(b, keep)})


def mass_matrix(
    model: Model,
    q,
    *,
    out: np.ndarray | None = None,
    threads: int | None = None,
    compiled: bool | None = None,
) -> np.ndarray:
    """M(q) + diag(armature): (N, n, n), or (n, n) for one row; symmetric positive definite.

    Featherstone's composite-rigid-body algorithm (:mod:`rnea.kernel.crba`), zero off the
    ancestor pairs of a tree. A floating base: (N, n+6, n+6), the base's body twist first.

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m); a floating base's M does not depend
            on its pose.
        out: A C-contiguous, writable float64 array of the result's shape to write into
            (and return), as numpy's ``out=``: calls over many rows of the same size then
            reuse one block of memory (a new (N, nv, nv) array costs the system's zeroing
            of its pages on first touch).
        threads: Threads for the compiled core.
        compiled: False runs the Python reference instead.

    Returns:
        M (N, nv, nv) float64 (kg m^2, kg m or kg), nv = n (n + 6 on a floating base), or
        (nv, nv) for one row; ``out`` when given.

    Raises:
        RneaError: A wrong q, or an ``out`` of the wrong dtype, shape or layout, read-only
            or overlapping q.
    """
    if not model.coordinates.trivial:
        return _reduced.mass_matrix(model, q, out=out, threads=threads, compiled=compiled)
    single, q = _q_rows(model, q)
    N, nv = q.shape[0], model.nv
    shape = (nv, nv) if single else (N, nv, nv)
    if out is None:
        Mq = np.empty((N, nv, nv))
    else:
        Mq = dynamics.checked_out(model, out, shape, q=q).reshape(N, nv, nv)
    workers = dynamics.worker_count(threads)
    if not N:
        pass
    elif dynamics.use_compiled(compiled):
        core.mass_matrix(model, q, model.armature, Mq, workers)
    else:
        crba.mass_matrix_rows(*model.kernel_constants, q, model.armature, Mq, model.base_G)
    if out is not None:
        return out
    return Mq[0] if single else Mq


def gravity_torques(
    model: Model,
    q,
    *,
    base=None,
    gravity=True,
    threads: int | None = None,
    compiled: bool | None = None,
) -> np.ndarray:
    """The gravity torques g(q) = ID(q, 0, 0).

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        base: A floating base's pose (a :class:`BaseState`; its twists are not used).
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        threads: Threads for the compiled core.
        compiled: False runs the Python reference instead.

    Returns:
        g (N, n) or (n,) (N m or N); a floating base (N, n+6), its wrench first."""
    if not model.coordinates.trivial:
        return _reduced.gravity_torques(
            model, q, base=base, gravity=gravity, threads=threads, compiled=compiled
        )
    single, q = _q_rows(model, q)
    z = np.zeros_like(q)
    tau = _rigid(model, q, z, z, None, gravity, threads, compiled, _only(model, base, "pose"))
    return tau[0] if single else tau


def bias_torques(
    model: Model, q, qd, *, base=None, threads: int | None = None, compiled: bool | None = None
) -> np.ndarray:
    """c(q, qd) = ID(q, qd, 0) without gravity: the Coriolis and centripetal torques.

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        qd: Joint velocities, like q (rad/s or m/s).
        base: A floating base's twist (a :class:`BaseState`; its pose and dtwist are not
            used).
        threads: Threads for the compiled core.
        compiled: False runs the Python reference instead.

    Returns:
        c (N, n) or (n,) (N m or N); a floating base (N, n+6), its wrench first."""
    if not model.coordinates.trivial:
        return _reduced.bias_torques(model, q, qd, base=base, threads=threads, compiled=compiled)
    single, q = _q_rows(model, q)
    tau = _rigid(
        model, q, qd, np.zeros_like(q), None, False, threads, compiled, _only(model, base, "twist")
    )
    return tau[0] if single else tau


def tip_torques(
    model: Model, q, ftip, *, threads: int | None = None, compiled: bool | None = None
) -> np.ndarray:
    """J(q)^T F_tip = ID(q, 0, 0, F_tip) without gravity: (N, n) or (n,).

    The joint torques that let the end-effector apply the wrench ``ftip`` (m, f), in
    {n+1}, to the environment (J the body Jacobian of {n+1}).

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        ftip: The wrench (m, f) in {n+1} (N m, N), (6,) for every row or (N, 6).
        threads: Threads for the compiled core.
        compiled: False runs the Python reference instead.

    Returns:
        J^T F_tip (N, n) or (n,) (N m or N).
    """
    if ftip is None:
        raise RneaError("tip_torques needs a tip wrench ftip (6,) or (N, 6)")
    if not model.coordinates.trivial:
        return _reduced.tip_torques(model, q, ftip, threads=threads, compiled=compiled)
    single, q = _q_rows(model, q)
    z = np.zeros_like(q)
    tau = _rigid(model, q, z, z, ftip, False, threads, compiled)
    return tau[0] if single else tau


def friction_torques(model: Model, qd) -> np.ndarray:
    """The joint friction, (N, n) or (n,) (N m or N), for qd (N, n) or (n,):

        viscous qd + (coulomb_pos if qd >= 0 else coulomb_neg) tanh(qd / coulomb_velocity)
        + offset

    (coulomb_pos = coulomb_neg = coulomb for a symmetric joint; see :class:`rnea.Model`).

    Args:
        model: The robot (its joints' friction coefficients).
        qd: Joint velocities (N, n) or (n,) (rad/s or m/s).

    Returns:
        The friction torques (N, n) or (n,) (N m or N).

    Raises:
        RneaError: qd of the wrong shape, or complex.
    """
    if not model.coordinates.trivial:
        return _reduced.friction_torques(model, qd)
    qd = dynamics.real_array("qd", qd)
    return dynamics.joint_friction(model, qd)


def joint_torque_parts(model: Model, qd, qdd) -> dict:
    """The joint terms of ``tau`` one by one: {"armature", "viscous", "coulomb",
    "offset"} -> (N, n) ("coulomb" both magnitudes, each on its side of qd = 0).

    Their sum (armature + (viscous + coulomb) + offset) is what
    :func:`rnea.inverse_dynamics` adds to the rigid-body torque.
    """
    if not model.coordinates.trivial:  # its rows are the kernel joints'
        _reduced.refuse(model, "joint_torque_parts")
    qd = np.asarray(qd, dtype=np.float64)
    qdd = np.asarray(qdd, dtype=np.float64)
    return {
        "armature": model.armature * qdd,
        "viscous": model.viscous * qd,
        "coulomb": _interpreted.joint_friction(
            0.0, model.coulomb_pos, model.coulomb_neg, 0.0, model.coulomb_velocity, qd
        ),
        "offset": np.broadcast_to(model.offset, np.shape(qd)).copy(),
    }


def _floating_tau(model, tau, N):
    """A floating model's tau as (N, n+6): (N, n) gets a zero wrench on the base."""
    a = np.asarray(tau, dtype=np.float64)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim == 2 and a.shape[1] == model.n and a.shape[0] == N:
        return np.ascontiguousarray(np.concatenate([np.zeros((N, 6)), a], axis=1))
    if a.ndim != 2 or a.shape[1] != model.nv or a.shape[0] != N:
        raise RneaError(
            f"tau must have shape ({N}, {model.n}) or ({N}, {model.nv}) (the "
            f"wrench (m, f) on the base first) for {model.name}, got "
            f"{np.shape(tau)}"
        )
    return np.ascontiguousarray(a)


def forward_rows(model, q, qd, tau, ftip, gravity, threads, compiled, fext=None, base=None):
    """Forward dynamics on (N, n) rows: (qdd, ok, q) with ok[r] False where M(q[r]) is not
    positive definite (qdd[r] is NaN there); (N, n+6) with a floating base."""
    if not model.coordinates.trivial:
        args = (ftip, gravity, threads, compiled, fext, base)
        return _reduced.forward_rows(model, q, qd, tau, *args)
    q = dynamics.checked_rows(model, "q", q, None)
    if model.floating:
        full = _floating_tau(model, tau, q.shape[0])
        tau = full[:, 6:]
    tau = dynamics.checked_rows(model, "tau", tau, q.shape[0])
    _, q, qd, tau, ftip, vdot0 = dynamics.prepare(model, q, qd, tau, ftip, gravity)
    fext = dynamics.checked_loads(model, fext, q.shape[0])
    b = dynamics.checked_base(model, base, q.shape[0], vdot0)
    if model.floating:
        tau = full
    N, nv = q.shape[0], model.nv
    qdd = np.empty((N, nv))
    ok = np.ones(N, dtype=np.uint8)
    workers = dynamics.worker_count(threads)
    joint = model.joint_terms
    if not N:
        pass
    elif dynamics.use_compiled(compiled):
        core.forward_dynamics(
            model,
            q,
            qd,
            tau,
            vdot0,
            ftip,
            fext,
            *joint,
            qdd,
            ok,
            workers,
            base=b if model.floating else None,
        )
    else:
        aba.forward_dynamics_rows(
            *model.kernel_constants, q, qd, tau, vdot0, ftip, fext, *joint, qdd, ok, model.base_G, b
        )
    return qdd, ok.astype(bool), q


def not_positive_definite(model: Model, what: str) -> str:
    return (
        f"the mass matrix of {model.name} is not positive definite at {what} (a joint "
        "that moves no mass and no inertia? give it an armature)"
    )


def forward_dynamics(
    model: Model, q, qd, tau, ftip=None, *, base=None, fext=None, gravity=True,
    threads: int | None = None, compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """qdd = (M + diag(armature))^-1 (tau - ID(q, qd, 0, F_tip, fext) - friction(qd)): (N, n),
    by Featherstone's articulated-body algorithm (:mod:`rnea.kernel.aba`).

    The inverse of :func:`rnea.inverse_dynamics`: forward(inverse(q, qd, qdd)) = qdd (with
    the same ``ftip`` and loads ``fext``, (N, n, 6) or (n, 6) in {0}, see
    :mod:`rnea.kernel.dynamics`).
    Rows with non-finite inputs give NaN.

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        qd: Joint velocities, like q (rad/s or m/s).
        tau: Joint torques (N, n) or (n,) (N m or N); a floating base also (N, n+6), the
            wrench (m, f) on the base in {b} first (default zero: a free body).
        ftip: The end-effector's wrench on the environment in {n+1}, (6,) or (N, 6).
        base: A floating base's pose and twist (a :class:`BaseState`; dtwist not used).
        fext: Loads on the links in {0}, (N, n, 6) or (n, 6).
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        threads: Threads for the compiled core.
        compiled: False runs the Python reference instead.

    Returns:
        qdd (N, n) or (n,) (rad/s^2 or m/s^2); a floating base (N, n+6) = (Vdot_b, qdd).

    Raises:
        RneaError: Wrong inputs, or a row whose mass matrix is not positive definite
            (named).
    """
    if not model.coordinates.trivial:
        return _reduced.forward_dynamics(
            model, q, qd, tau, ftip, base=base, fext=fext, gravity=gravity, threads=threads,
            compiled=compiled,
        )  # fmt: skip
    single = np.ndim(q) == 1
    qdd, ok, q = forward_rows(model, q, qd, tau, ftip, gravity, threads, compiled, fext, base)
    if not ok.all():  # a failed row with a finite q is an error; one with a NaN gives NaN
        bad = np.flatnonzero(~ok & np.isfinite(q).all(axis=1))
        if bad.size:
            raise RneaError(
                not_positive_definite(model, f"row {bad[0]} (q = {q[bad[0]].tolist()})")
            )
    return qdd[0] if single else qdd


@dataclass(frozen=True)
class Simulation:
    """A simulated trajectory: t (K,); q, qd, qdd (K, n) at the time stamps.

    qdd[r] is the acceleration at t[r] under the torque of row r, so (q, qd, qdd) fed to
    :func:`rnea.inverse_dynamics` give back the torques.

    A floating base: pose (K, 7) and twist (K, 6) of the base too, and qdd (K, n+6) is
    (Vdot_b, qdd) (so ``BaseState(pose, twist, qdd[:, :6])`` is the base's motion).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    pose: np.ndarray | None = None
    twist: np.ndarray | None = None


#: Most RK4 substeps one simulation may take (far beyond any interactive run).
MAX_SIMULATE_STEPS = 10**8
#: Substeps per call of the compiled loop: Ctrl-C is seen between calls.
CALL_STEPS = 2**16


def interval_substeps(t: np.ndarray, dt: float) -> np.ndarray:
    """The RK4 substeps of each interval between the stamps t (K,), as floats (K - 1,):
    the kernel's count, computed without integer overflow (a huge span / dt is inf)."""
    with np.errstate(over="ignore"):
        # The factor keeps span = 10 dt from becoming 11 substeps through rounding.
        return np.maximum(1.0, np.ceil(np.diff(t) / dt * (1.0 - 1e-12)))


def too_many_steps(steps: float, dt: float) -> str:
    return (
        f"the simulation needs {steps:.3g} RK4 substeps at dt = {dt:g} s, more than the "
        f"limit of {MAX_SIMULATE_STEPS:.0e}: give a larger `dt`, or split the run"
    )


def _substeps(t: np.ndarray, dt: float) -> float:
    return float(interval_substeps(t, dt).sum()) if t.size >= 2 else 0.0


def check_dt(dt) -> float:
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0):
        raise RneaError(f"dt must be a positive number of seconds, got {dt:g}")
    return dt


def simulate_block(model, t, tau, ftip, q0, qd0, dt, vdot0, compiled=None, fext=None):
    """Integrate one block of rows; t (K,) strictly increasing, tau (K, n), ftip (1 or K, 6),
    fext None or (1 or K, n, 6).

    Returns (q, qd, qdd, status, row, time) as :func:`rnea.kernel.aba.simulate_rows` does.
    """
    K, n = tau.shape
    q = np.empty((K, n))
    qd = np.empty((K, n))
    qdd = np.empty((K, n))
    if K == 0:
        return q, qd, qdd, 0, 0, 0.0
    q[0] = q0
    qd[0] = qd0
    counts = interval_substeps(t, dt)
    steps = float(counts.sum())
    if steps > MAX_SIMULATE_STEPS:  # before any work, and before an int could overflow
        raise RneaError(too_many_steps(steps, dt), params=("dt",))
    joint = model.joint_terms
    if not dynamics.use_compiled(compiled):  # interpreted: Python sees Ctrl-C on its own
        status, row, time = aba.simulate_rows(
            *model.kernel_constants, t, tau, ftip, fext, vdot0, *joint, dt, q, qd, qdd
        )
        return q, qd, qdd, int(status), int(row), float(time)
    # The compiled loop in pieces of about CALL_STEPS substeps, rows a..b each, the state at
    # row b starting the next piece; each interval is integrated as in one call.
    done = np.cumsum(counts)  # done[r]: substeps up to row r + 1
    a = 0
    while True:
        before = done[a - 1] if a else 0.0
        b = min(K - 1, max(a + 1, int(np.searchsorted(done, before + CALL_STEPS)) + 1))
        f = ftip[a : b + 1] if ftip.shape[0] > 1 else ftip
        fe = fext[a : b + 1] if fext is not None and fext.shape[0] > 1 else fext
        status, row, time = _interruptible(
            core.simulate,
            model,
            t[a : b + 1],
            tau[a : b + 1],
            f,
            fe,
            vdot0,
            *joint,
            dt,
            q[a : b + 1],
            qd[a : b + 1],
            qdd[a : b + 1],
        )
        if status or b == K - 1:
            return q, qd, qdd, int(status), a + int(row), float(time)
        a = b


def _interruptible(function, *args):
    """``function(*args)`` (compiled, releasing the GIL) in a thread the main thread waits
    for, so that Ctrl-C is seen at once even in a long interval."""
    import threading

    result = []

    def run():
        try:
            result.append((True, function(*args)))
        except BaseException as exc:
            result.append((False, exc))

    worker = threading.Thread(target=run, name="rnea-simulate", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.1)
    ok, value = result[0]
    if not ok:
        raise value
    return value


def failure_message(model: Model, status: int, time: float, dt: float) -> str:
    if status == 1:
        return not_positive_definite(model, f"t = {time:g}")
    return (
        f"the simulation diverged (the state is not finite) by t = {time:g}; try a "
        f"smaller dt than {dt:g} s (large Coulomb friction over a small coulomb_velocity "
        "makes the dynamics stiff)"
    )


def checked_vector(model: Model, name: str, x) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (model.n,):
        raise RneaError(f"{name} must have shape ({model.n},) for {model.name}, got {a.shape}")
    if not np.isfinite(a).all():
        raise RneaError(f"{name} must be finite, got {a.tolist()}")
    return a


def _simulate_floating(model, t, tau, q0, qd0, base, dt, ftip, fext, gravity, compiled):
    K, n = t.size, model.n
    tau = _floating_tau(model, tau, K)
    _, _, _, _, ftip, vdot0 = dynamics.prepare(
        model, tau[:, 6:], tau[:, 6:], tau[:, 6:], ftip, gravity
    )
    fext = dynamics.checked_loads(model, fext, K)
    b = dynamics.checked_base(model, base, 1, vdot0)
    pose, twist = np.empty((K, 7)), np.empty((K, 6))
    q, qd, acc = np.empty((K, n)), np.empty((K, n)), np.empty((K, n + 6))
    pose[0], twist[0], q[0], qd[0] = b.pose[0], b.twist[0], q0, qd0
    steps = _substeps(t, dt)
    if steps > MAX_SIMULATE_STEPS:
        raise RneaError(too_many_steps(steps, dt), params=("dt",))
    joint = model.joint_terms
    if dynamics.use_compiled(compiled):
        status, _, time = _interruptible(
            functools.partial(core.simulate, pose=pose, twist=twist, g=b.g),
            model,
            t,
            tau,
            ftip,
            fext,
            vdot0,
            *joint,
            dt,
            q,
            qd,
            acc,
        )
    else:
        args = (t, tau, ftip, fext, vdot0, b.g, *joint, dt, pose, twist, q, qd, acc)
        status, _, time = aba.simulate_floating_rows(*model.kernel_constants, model.base_G, *args)
    if status:
        raise RneaError(failure_message(model, int(status), float(time), dt))
    return Simulation(t, q, qd, acc, pose, twist)


def simulate(
    model: Model,
    t,
    tau,
    q0,
    qd0=None,
    *,
    base=None,
    dt: float = DEFAULT_DT,
    ftip=None,
    fext=None,
    gravity=True,
    compiled: bool | None = None,
) -> Simulation:
    """Integrate the forward dynamics under torques held between the time stamps.

    t (K,) strictly increasing, s; tau (K, n): tau[r] acts from t[r] to t[r+1] (zero-order
    hold); ftip (6,) or (K, 6) likewise, and the loads fext (n, 6) or (K, n, 6) in {0}.
    The state (q0, qd0) (n,) is at t[0] (qd0 default zero). Classical RK4 with equal
    substeps of at most ``dt`` per interval. Friction and armature are included.

    A floating base: ``base`` its initial pose and twist (a :class:`BaseState`; dtwist
    unused), tau (K, n) or (K, n+6) (the wrench (m, f) on the base in {b} first, default
    zero: a free body), loads (K or 1, n+1, 6); the pose is integrated on SE(3) (RK4 in the
    exponential chart about each substep's start, see :mod:`rnea.kernel`).

    Args:
        model: The robot.
        t: Time stamps (K,), s, strictly increasing.
        tau: Joint torques (K, n) (N m or N), each held from t[r] to t[r+1].
        q0: Joint positions at t[0], (n,) (rad or m).
        qd0: Joint velocities at t[0], (n,); default zero.
        base: A floating base's initial pose and twist (a :class:`BaseState`).
        dt: The longest RK4 substep, s.
        ftip: The end-effector's wrench on the environment in {n+1}, (6,) or (K, 6).
        fext: Loads on the links in {0}, (n, 6) or (K, n, 6).
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        compiled: False runs the Python reference instead.

    Returns:
        The trajectory at the time stamps (a :class:`Simulation`).

    Raises:
        RneaError: Wrong inputs, or a state where the mass matrix is not positive
            definite or the motion stops being finite (the time is named).
    """
    if not model.coordinates.trivial:
        return _reduced.simulate(
            model, t, tau, q0, qd0, base=base, dt=dt, ftip=ftip, fext=fext, gravity=gravity,
            compiled=compiled,
        )  # fmt: skip
    dt = check_dt(dt)
    t = np.ascontiguousarray(np.asarray(t, dtype=np.float64))
    if t.ndim != 1:
        raise RneaError(f"t must have shape (K,), got {t.shape}")
    if not np.isfinite(t).all():
        raise RneaError("t must be finite")
    steps = np.diff(t)
    if (steps <= 0).any():
        r = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise RneaError(f"t must increase strictly: t[{r}] = {t[r]:g} after {t[r - 1]:g}")
    q0 = checked_vector(model, "q0", q0)
    qd0 = np.zeros(model.n) if qd0 is None else checked_vector(model, "qd0", qd0)
    if model.floating:
        return _simulate_floating(model, t, tau, q0, qd0, base, dt, ftip, fext, gravity, compiled)
    if base is not None:
        dynamics.checked_base(model, base, 1, model.vdot0)  # the error for a fixed base
    tau = dynamics.checked_rows(model, "tau", tau, None)
    if tau.shape[0] != t.size:
        raise RneaError(f"tau has {tau.shape[0]} rows, t has {t.size}")
    _, _, tau, _, ftip, vdot0 = dynamics.prepare(model, tau, tau, tau, ftip, gravity)
    fext = dynamics.checked_loads(model, fext, t.size)
    q, qd, qdd, status, _, time = simulate_block(
        model, t, tau, ftip, q0, qd0, dt, vdot0, compiled, fext
    )
    if status:
        raise RneaError(failure_message(model, status, time, dt))
    return Simulation(t, q, qd, qdd)


__all__ = [
    "DEFAULT_DT",
    "Simulation",
    "bias_torques",
    "forward_dynamics",
    "friction_torques",
    "gravity_torques",
    "joint_torque_parts",
    "mass_matrix",
    "simulate",
    "tip_torques",
]
