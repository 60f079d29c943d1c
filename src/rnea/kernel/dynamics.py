"""Inverse dynamics over trajectory rows: the library's entry points to the kernel.

Shapes: ``q``, ``qd``, ``qdd`` are (N, n) for N rows of an n-joint robot, or (n,) for one row
(results then drop the row axis too). Units are SI: rad or m, rad/s or m/s, rad/s^2 or m/s^2;
torques in N m (revolute) or N (prismatic). ``ftip`` is the wrench (m, f) that the
end-effector applies to the environment, in {n+1}: (6,) for all rows or (N, 6) per row.
``fext`` are external loads on the links: (N, n, 6) per row or (n, 6) for all rows, row i
the wrench (m, f) acting ON link i, expressed in the world frame {0} about the origin of
{0} (m = free moment + p x f for a force f at the world point p); a load on the robot
lowers the torque it needs (the opposite sense of ``ftip``).

A floating base (``model.floating``, see :mod:`rnea.model`). ``base`` gives the motion of
the base frame {b} per row, a :class:`BaseState` (or a dict with its keys, or a tuple
(pose, twist[, dtwist])), each (N, k) or (k,) for all rows:
    pose    (7,)  x, y, z, qw, qx, qy, qz: T_sb, {b} in the world {s} (default the
                  identity); the quaternion unit to 1e-6 (normalised in the kernel)
    twist   (6,)  V_b = (w_b, v_b), the body twist of {b} in {b} (default 0)
    dtwist  (6,)  its time derivative component by component (default 0)
Gravity (in {s}) enters as the base's acceleration, Vdot_0 = (dw_b, dv_b - R_sb^T g).
Results then have nv = 6 + n columns, the base first: inverse dynamics gives
[m_x, m_y, m_z, f_x, f_y, f_z, tau_1..tau_n], the residual wrench (m, f) on {b} in {b}
(what would have to act on the base for this motion, with the given loads) and the joint
torques; ``fext`` has n + 1 rows per row of q, row 0 the load on the base (in {s}, about
its origin, as the links'). Pinocchio's free-flyer is v = (v_b, w_b) and tau[:6] = (f, m):
the same numbers, the halves swapped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import threads as _threads
from ..errors import RneaError
from ..model import Model
from . import core

if TYPE_CHECKING:
    from .reference import Base


def interpreted(name: str):
    """The module ``rnea.kernel.<name>`` (an interpreted algorithm: reference, crba, aba),
    imported when one of its names is first used: compiled runs never load them."""
    import importlib.util
    import sys

    full = f"{__package__}.{name}"
    if full in sys.modules:
        return sys.modules[full]
    spec = importlib.util.find_spec(full)
    assert spec is not None
    assert spec.loader is not None
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[full] = module
    loader.exec_module(module)
    return module


_interpreted = interpreted("reference")
#: The algorithms on coordinates that are not the kernel joints (mimic and ball joints,
#: :mod:`rnea.kernel.reduced`), loaded when such a model first comes; they run this
#: module's kernel on the kernel joints' rows.
reduced = interpreted("reduced")


def checked_threads(threads):
    """``threads`` as a whole number >= 1 (or None), else a one-line error: 1.5, "2" or
    True are no thread counts (:func:`rnea.threads.checked`)."""
    return _threads.checked(threads)


def real_array(name: str, x) -> np.ndarray:
    """``x`` as a float64 array; complex numbers (whose imaginary part would be dropped)
    and anything else that is not real numbers a one-line error naming ``name``."""
    try:
        a = np.asarray(x)
    except (TypeError, ValueError) as exc:
        raise RneaError(
            f"{name}: expected real numbers ({str(exc).splitlines()[0][:120]})"
        ) from None
    if np.iscomplexobj(a) or (
        a.dtype == object and any(isinstance(v, complex) for v in a.ravel()[:1000])
    ):
        raise RneaError(
            f"{name}: complex values are not taken (got {a.dtype}): give the real numbers"
        )
    try:
        return np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise RneaError(
            f"{name}: expected real numbers, got {a.dtype} ({str(exc).splitlines()[0][:120]})"
        ) from None


def set_threads(threads: int | None) -> int:
    """Use ``threads`` threads for the compiled core when a call says none (None: all the
    cores this process may use); returns the count calls will use, at most the cores.
    The one setting of :mod:`rnea.threads`."""
    return _threads.set(threads)


def worker_count(threads: int | None) -> int:
    """The threads a compiled call runs on: ``threads`` (else set_threads', else all the
    cores), at most the cores this process may use."""
    return _threads.worker_count(threads)


def use_compiled(compiled: bool | None) -> bool:
    """compiled=False: the Python reference (:mod:`rnea.kernel.reference`); True or None:
    the compiled core (:mod:`rnea.kernel.core`), equal to it to 1e-13 relative."""
    return compiled is None or bool(compiled)


@dataclass(frozen=True)
class BaseState:
    """The motion of a floating base, per row: pose (N, 7) or (7,) as (x, y, z, qw, qx, qy,
    qz) of {b} in {s}; twist (N, 6) or (6,) the body twist (w, v) in {b}; dtwist likewise,
    its derivative. None: the identity pose, zero twist, zero derivative."""

    pose: object = None
    twist: object = None
    dtwist: object = None


#: The base pose at the identity, as BaseState.pose.
HOME_POSE = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class NewtonEuler:
    """Every quantity of the recursion, row for row.

    tau (N, n); T (N, n, 4, 4): T_{i,lambda(i)}, the parent's frame {lambda(i)} seen from
    {i} ({i-1} on a chain); V, Vdot, F (N, n, 6): the twist (w, v), acceleration and wrench
    (m, f) on link i through joint i, all in {i}.
    Vdot includes gravity as the base acceleration, as in the recursion.

    A floating base: tau (N, 6 + n), the residual wrench then the joint torques; T, V,
    Vdot, F have n + 1 links, 0 the base: T_{b,s}, V_b, Vdot_0 (with gravity) and the
    residual F_b, in {b}.

    A model with mimic or ball joints (see :mod:`rnea.model.coordinates`): tau is that of
    its coordinates, (N, nv) = P^T of the kernel joints' torques, which are
    ``kernel_tau`` (N, n) (None otherwise); T, V, Vdot, F are the kernel links'.
    """

    tau: np.ndarray
    T: np.ndarray
    V: np.ndarray
    Vdot: np.ndarray
    F: np.ndarray
    kernel_tau: np.ndarray | None = None


def checked_rows(model: Model, name: str, x, N: int | None) -> np.ndarray:
    a = real_array(name, x)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != model.n:
        raise RneaError(
            f"{name} must have shape (N, {model.n}) or ({model.n},) for "
            f"{model.name}, got {np.shape(x)}"
        )
    if N is not None and a.shape[0] != N:
        raise RneaError(f"{name} has {a.shape[0]} rows, q has {N}")
    return np.ascontiguousarray(a)


def prepare(model, q, qd, qdd, ftip, gravity):
    single = np.ndim(q) == 1
    q = checked_rows(model, "q", q, None)
    N = q.shape[0]
    qd = checked_rows(model, "qd", qd, N)
    qdd = checked_rows(model, "qdd", qdd, N)
    if ftip is None:
        ftip = np.zeros((1, 6))
    else:
        ftip = np.ascontiguousarray(real_array("ftip", ftip))
        if ftip.ndim == 1:
            ftip = ftip[None, :]
        if ftip.ndim != 2 or ftip.shape[1] != 6 or ftip.shape[0] not in (1, N):
            raise RneaError(f"ftip must have shape (6,) or ({N}, 6), got {ftip.shape}")
    return single, q, qd, qdd, ftip, base_acceleration(model, gravity)


def base_acceleration(model: Model, gravity) -> np.ndarray:
    """The kernel's base acceleration vdot0 (6,) = (0, -g) for ``gravity``: True (or None)
    the model's, False none, or a 3-vector in {0} (m/s^2)."""
    if gravity is True or gravity is None:
        vdot0 = model.vdot0
    elif gravity is False:
        vdot0 = np.zeros(6)
    else:
        g = real_array("gravity", gravity)
        if g.shape != (3,):
            raise RneaError(f"gravity must be 3 numbers, got shape {g.shape}")
        vdot0 = np.concatenate([np.zeros(3), -g])
    return np.ascontiguousarray(vdot0)


def checked_loads(model: Model, fext, N: int):
    """fext as the kernel takes it: None, or (1 or N, n, 6) float64 C-contiguous ((1 or N,
    n + 1, 6) with a floating base, row 0 the base's)."""
    if fext is None:
        return None
    a = real_array("fext", fext)
    n = model.n + 1 if model.floating else model.n
    if a.ndim == 2:
        a = a[None]
    if a.ndim != 3 or a.shape[1:] != (n, 6) or a.shape[0] not in (1, N):
        what = "the base, then each link" if model.floating else "each link"
        raise RneaError(
            f"fext must have shape ({N}, {n}, 6) or ({n}, 6) for {model.name} "
            f"(a wrench (m, f) on {what}, in {{0}}), got {np.shape(fext)}"
        )
    return np.ascontiguousarray(a)


def _base_part(name, x, k, N, default):
    a = real_array(f"base {name}", default if x is None else x)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != k or a.shape[0] not in (1, N):
        raise RneaError(f"base {name} must have shape ({N}, {k}) or ({k},), got {np.shape(x)}")
    return np.ascontiguousarray(np.broadcast_to(a, (N, k)))


def base_state(base) -> BaseState:
    """A :class:`BaseState` from one, a dict of its keys, a tuple (pose, twist[, dtwist]) or
    None (at rest at the identity)."""
    if base is None:
        return BaseState()
    if isinstance(base, BaseState):
        return base
    if isinstance(base, dict):
        unknown = set(base) - {"pose", "twist", "dtwist"}
        if unknown:
            raise RneaError(
                f"base has unknown keys {sorted(unknown)}: expected pose, twist, dtwist"
            )
        return BaseState(**base)
    if isinstance(base, (tuple, list)) and 1 <= len(base) <= 3:
        return BaseState(*base)
    raise RneaError(
        "base must be a BaseState, a dict of pose, twist, dtwist, or a tuple "
        "(pose, twist[, dtwist])"
    )


def checked_base(model: Model, base, N: int, vdot0) -> Base | None:
    """The kernel's :class:`rnea.kernel.reference.Base` for a floating model (None for a fixed one,
    which takes no ``base``), checked: shapes, finite values, unit quaternions (1e-6)."""
    if not model.floating:
        if base is not None:
            raise RneaError(f"base is for a floating base; {model.name} has a fixed base")
        return None
    base = base_state(base)
    pose = _base_part("pose", base.pose, 7, N, HOME_POSE)
    twist = _base_part("twist", base.twist, 6, N, np.zeros(6))
    dtwist = _base_part("dtwist", base.dtwist, 6, N, np.zeros(6))
    for name, a in (("pose", pose), ("twist", twist), ("dtwist", dtwist)):
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        if bad.size:
            raise RneaError(f"base {name} is not finite in row {bad[0]}: {a[bad[0]].tolist()}")
    norm = np.sqrt((pose[:, 3:] ** 2).sum(axis=1))
    bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-6)
    if bad.size:
        raise RneaError(
            f"base pose quaternion (qw, qx, qy, qz) of row {bad[0]} has norm "
            f"{norm[bad[0]]:.9g}, not 1 (to 1e-6)"
        )
    return _interpreted.Base(pose, twist, dtwist, np.ascontiguousarray(-vdot0[3:]))


def run(
    model, q, qd, qdd, ftip, vdot0, dump, compiled, threads, fext=None, base=None, tau=None,
    fma=False,
):  # fmt: skip
    """The kernel on (N, n) C-contiguous rows; ftip (1 or N, 6); fext None or as
    :func:`checked_loads` gives it; base as :func:`checked_base` gives it; tau None (a new
    array) or the (N, nv) float64 C-contiguous array to write the torques into; ``fma`` the
    compiled core's fused multiply-add recursion where it has one (see
    :func:`inverse_dynamics`).

    Returns tau (N, n) and, with ``dump``, T (n, 12, N), V, Vd, F (n, 6, N): the kernel's
    own layout, one contiguous array per link and component (None without ``dump``). A
    floating base: tau (N, 6 + n), the dumps n + 1 links (0 the base).
    """
    N, n = q.shape
    if tau is None:
        tau = np.empty((N, model.nv))
    links = n + 1 if model.floating else n
    if dump:
        T, V, Vd, F = (
            np.empty((links, 12, N)),
            np.empty((links, 6, N)),
            np.empty((links, 6, N)),
            np.empty((links, 6, N)),
        )
    else:
        T = V = Vd = F = _NO_DUMP
    workers = worker_count(threads)  # checked even for no rows
    if not N:
        pass
    elif not use_compiled(compiled):
        _interpreted.newton_euler_span(
            *model.kernel_constants,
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
            0,
            N,
            model.base_G,
            base,
        )
    else:
        core.newton_euler(
            model, q, qd, qdd, vdot0, ftip, fext, tau, T, V, Vd, F, dump, workers, base=base,
            fma=fma,
        )  # fmt: skip
    return (tau, T, V, Vd, F) if dump else (tau, None, None, None, None)


#: Stand-in for the dump arrays when there is no dump (the kernel ignores them).
_NO_DUMP = np.empty((1, 1, 1))


def checked_out(model: Model, out, shape: tuple, **inputs) -> np.ndarray:
    """``out`` when it can take a result of ``shape``: a writeable C-contiguous float64
    ndarray of exactly that shape sharing no memory with any of ``inputs`` (name: array);
    else a one-line RneaError naming ``out``."""
    if (
        not isinstance(out, np.ndarray)
        or out.dtype != np.float64
        or out.shape != shape
        or not out.flags.c_contiguous
        or not out.flags.writeable
    ):
        got = (
            type(out).__name__
            if not isinstance(out, np.ndarray)
            else f"{out.dtype} {out.shape}"
            + ("" if out.flags.c_contiguous else ", not C-contiguous")
            + ("" if out.flags.writeable else ", read-only")
        )
        raise RneaError(
            f"out must be a writeable C-contiguous float64 array of shape {shape} "
            f"for {model.name}, got {got}"
        )
    for name, a in inputs.items():
        if a is not None and np.may_share_memory(out, a):
            raise RneaError(f"out must not share memory with {name}")
    return out


def _refuse_table(q, qd, qdd):
    """A table (pandas, polars, pyarrow) where arrays are expected: a one-line error naming
    the function that takes tables, not numpy's or Python's TypeError."""
    module = type(q).__module__.split(".")[0]
    if module in ("pandas", "polars", "pyarrow") or hasattr(q, "__arrow_c_stream__"):
        raise RneaError(
            f"inverse_dynamics takes arrays q, qd, qdd; for a table "
            f"({type(q).__name__}) with columns q1.., qd1.., qdd1.. use "
            "rnea.torques(model, table), which returns a table"
        )
    if qd is None or qdd is None:
        raise RneaError("inverse_dynamics needs q, qd and qdd (arrays (N, n) or (n,))")


def joint_friction(model: Model, qd: np.ndarray) -> np.ndarray:
    """The friction torques (N, n) of ``model``'s joints at the velocities qd (N, n): viscous,
    Coulomb (each way, smoothed) and the constant offset, on the motor side of each joint."""
    return _interpreted.joint_friction(
        model.viscous, model.coulomb_pos, model.coulomb_neg, model.offset,
        model.coulomb_velocity, qd,
    )  # fmt: skip


#: Values (rows x joints) per block of the joint terms added in numpy.
JOINT_TERMS_VALUES = 1 << 17


def inverse_dynamics(
    model: Model, q, qd=None, qdd=None, ftip=None, *, base=None, fext=None, gravity=True,
    threads: int | None = None, compiled: bool | None = None, out: np.ndarray | None = None,
    mimic_torques: bool = False, fma: bool = False,
) -> np.ndarray:  # fmt: skip
    """Joint torques tau = ID(q, qd, qdd, F_tip, fext): (N, n) float64, or (n,) for one row.

    A floating base: (N, 6 + n), the residual wrench (m, f) on {b} in {b} first, then tau;
    ``base`` the base's motion (see the module docstring; default at rest at the identity)
    and ``fext`` (N, n + 1, 6) or (n + 1, 6), row 0 the base's.

    Includes the model's joint terms when it has any: armature qdd + the friction of
    :func:`rnea.friction_torques` (viscous, Coulomb both ways, offset; see
    :class:`rnea.model.Model`);
    :func:`newton_euler` gives the rigid-body torque alone.

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,): rad for revolute and helical joints, m for
            prismatic ones.
        qd: Joint velocities, like q (rad/s or m/s).
        qdd: Joint accelerations, like q (rad/s^2 or m/s^2).
        ftip: The wrench (m, f) the end-effector applies to the environment, in {n+1}
            (N m, N): (6,) for every row or (N, 6); default none.
        base: A floating base's motion (a :class:`BaseState`); fixed base: None.
        fext: Loads on the links, (N, n, 6) or (n, 6): the wrench (m, f) acting on link i,
            in {0} about its origin (N m, N); default none.
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        threads: Threads for the compiled core (default: the thread setting, else every
            core).
        compiled: False runs the Python reference kernel instead (slowly; for checks).
        out: An array to write the torques into and return instead of a new one: float64,
            C-contiguous, writeable, the result's shape ((N, nv), or (nv,) for one row q of
            shape (n,)), sharing no memory with the inputs; the same bits as without it.
        mimic_torques: Also return each mimic joint's own torque (not the share P^T adds
            to its master), (N, k) in the order of ``model.coordinates.mimics``.
        fma: Run the compiled recursion's fused multiply-add build where this CPU has one
            (:func:`rnea.kernel.core.fma_isa`: AVX-512F, or AVX2 with FMA), for robots
            without mimic or ball joints: faster, and within 1e-12 of each joint's
            largest torque of the default's (1e-16 to 2e-13 on the tests' robots), but not
            its bits (which are the same on every instruction set, thread count and batch,
            as ``explain`` and the CLI give). Elsewhere the exact recursion runs.

    Returns:
        tau (N, n) float64 (N m or N), or (n,) for one row; a floating base (N, 6 + n).
        With ``out``, ``out`` itself, filled. With ``mimic_torques``, (tau, tau_mimic).
        A model with mimic or ball joints takes and gives rows of its coordinates (q
        (N, nq), qd and qdd (N, nv); tau (N, nv) = P^T of the kernel joints', see
        :mod:`rnea.kernel.reduced`).

    Raises:
        RneaError: An array of the wrong shape or type (complex, say), a base on a fixed
            robot, a table (:func:`rnea.torques` takes tables), or an ``out`` that cannot
            take the result.
    """
    _refuse_table(q, qd, qdd)
    if not isinstance(fma, (bool, np.bool_)):
        raise RneaError(f"fma must be True or False, got {fma!r}")
    fma = bool(fma)
    if mimic_torques or not model.coordinates.trivial:
        return reduced.inverse_dynamics(
            model, q, qd, qdd, ftip, base=base, fext=fext, gravity=gravity, threads=threads,
            compiled=compiled, out=out, mimic_torques=mimic_torques,
        )  # fmt: skip
    single, q, qd, qdd, ftip, vdot0 = prepare(model, q, qd, qdd, ftip, gravity)
    N = q.shape[0]
    fext = checked_loads(model, fext, N)
    b = checked_base(model, base, N, vdot0)
    if out is not None:
        shape = (model.nv,) if single else (N, model.nv)
        ins = {"q": q, "qd": qd, "qdd": qdd, "ftip": ftip, "fext": fext}
        if b is not None:
            ins.update(base_pose=b.pose, base_twist=b.twist, base_dtwist=b.dtwist)
        rows = checked_out(model, out, shape, **ins).reshape(N, model.nv)  # a view
    else:
        rows = None
    # Without a Coulomb term (whose tanh is numpy's below, libm's in the core) the compiled
    # core adds the joint terms as it stores the torques: the coordinate map of
    # core.coordinate_map, here the identity, does the operations below in their order.
    fused = (
        model.has_joint_terms
        and N
        and use_compiled(compiled)
        and not (model.coulomb_pos.any() or model.coulomb_neg.any())
    )
    if fused:
        tau = np.empty((N, model.nv)) if rows is None else rows
        core.newton_euler(
            model, q, qd, qdd, vdot0, ftip, fext, tau, *(_NO_DUMP,) * 4, False,
            worker_count(threads), base=b, coordinates=core.coordinate_map(model), fma=fma,
        )  # fmt: skip
    else:
        tau = run(model, q, qd, qdd, ftip, vdot0, False, compiled, threads, fext, b, rows, fma)[0]
    if model.has_joint_terms and not fused:
        # The motor side of each joint, outside the recursion: one formula with the kernel's,
        # on blocks of rows whose temporaries stay in cache.
        step = max(1, JOINT_TERMS_VALUES // model.n)
        for a in range(0, N, step):
            r = slice(a, a + step)
            joint = joint_friction(model, qd[r])
            if model.armature.any():  # else an exact zero, left out
                joint = model.armature * qdd[r] + joint
            tau[r, model.nv - model.n :] += joint
    if out is not None:
        return out
    return tau[0] if single else tau


def newton_euler(
    model: Model, q, qd, qdd, ftip=None, *, base=None, fext=None, gravity=True,
    threads: int | None = None, compiled: bool | None = None,
) -> NewtonEuler:  # fmt: skip
    """The torques and every intermediate quantity of the recursion (see :class:`NewtonEuler`).

    The same kernel as :func:`inverse_dynamics`, asked to keep what it computes per link;
    the torques are the rigid-body ones (no armature or friction).

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        qd: Joint velocities, like q.
        qdd: Joint accelerations, like q.
        ftip: The end-effector's wrench on the environment in {n+1}, (6,) or (N, 6).
        base: A floating base's motion (a :class:`BaseState`).
        fext: Loads on the links in {0}, (N, n, 6) or (n, 6).
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        threads: Threads for the compiled core.
        compiled: False runs the Python reference kernel instead.

    Returns:
        tau and T, V, Vdot, F per link, in the links' frames.

    Raises:
        RneaError: As :func:`inverse_dynamics`.
    """
    if not model.coordinates.trivial:
        return reduced.newton_euler(
            model, q, qd, qdd, ftip, base=base, fext=fext, gravity=gravity, threads=threads,
            compiled=compiled,
        )  # fmt: skip
    single, q, qd, qdd, ftip, vdot0 = prepare(model, q, qd, qdd, ftip, gravity)
    fext = checked_loads(model, fext, q.shape[0])
    b = checked_base(model, base, q.shape[0], vdot0)
    dumps = run(model, q, qd, qdd, ftip, vdot0, True, compiled, threads, fext, b)
    return dump_result(single, *dumps)


def dump_result(single, tau, T12, V, Vd, F, kernel_tau=None) -> NewtonEuler:
    """A :class:`NewtonEuler` of the kernel's dump layout (T12 (b, 12, N), V, Vd, F
    (b, 6, N)): T (N, b, 4, 4), V, Vdot, F (N, b, 6); row 0 alone for a ``single`` row."""
    N, n = tau.shape[0], T12.shape[0]
    T = np.zeros((N, n, 4, 4))
    T[:, :, :3, :] = T12.transpose(2, 0, 1).reshape(N, n, 3, 4)
    T[:, :, 3, 3] = 1.0
    V, Vd, F = (np.ascontiguousarray(x.transpose(2, 0, 1)) for x in (V, Vd, F))
    if single:
        k = None if kernel_tau is None else kernel_tau[0]
        return NewtonEuler(tau[0], T[0], V[0], Vd[0], F[0], k)
    return NewtonEuler(tau, T, V, Vd, F, kernel_tau)
