"""Inverse dynamics of a closed mechanism: a tree of joints closed by loop constraints.

The model's ``loops`` (:class:`rnea.model.loops.ClosedLoops`) say which joints are
independent (their motion is given) and which are dependent (solved from the constraints).
For each row, :func:`closed_loop_torques`

1. solves the dependent positions q_d from the constraint residual r(q) = 0 by
   Gauss-Newton (least squares steps on the residual's exact Jacobian, halved while they do
   not reduce the residual), warm-started from the previous row, to ``tol`` (m and rad);
2. the velocities from K_d qd_d = -K_i qd_i and the accelerations from
   K_d qdd_d = -(K_i qdd_i + k(q, qd)), K (m, n) the constraint Jacobian and k its bias
   (both from the loop frames' Jacobians and accelerations, :mod:`rnea.kernel.kinematics`);
3. the tree's inverse dynamics tau_tree(q, qd, qdd) (gravity, friction and armature of
   every joint, passive ones included), split as tau_tree = S_a^T tau_a + K^T lambda:
   the actuated torques tau_a from the independent coordinates' generalised forces
   G^T tau_tree = (S_a G)^T tau_a, G = [I; -K_d^+ K_i] the velocity map qd = G qd_i, then
   the multipliers lambda from K^T lambda = tau_tree - S_a^T tau_a, each least squares
   with the minimum norm (redundant constraints, such as a planar loop closed by a 3D point,
   get their free components 0).

The constraint of loop (a, b) is on the relative twist of b with respect to a, at a's
origin, in a's axes (see :class:`rnea.model.loops.Loop`), and lambda is the wrench the loop
applies to b (a applies it to b; b the opposite to a): moment about a's origin and force, in
a's axes (N m, N), (mx, my, mz, fx, fy, fz) per loop, the unconstrained components 0.

A row is flagged ``singular`` when Newton does not reach the tolerance, when K_d loses
column rank (its smallest singular value below ``singular_tol`` times its largest: the
dependent joints are not fixed by the loops there), when the actuated joints cannot drive
the independent coordinates (the same test on S_a G), or when a level's equations have no
exact solution; its values are then a least-squares guess, not the answer.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import RneaError, warn
from ..model import Model
from ..model.loops import ClosedLoops
from . import kinematics
from .dynamics import inverse_dynamics, real_array

#: Default position tolerance of the constraint residual (m, rad), per unit of the
#: mechanism's size (the largest |position| of a loop frame, at least 1 m).
TOLERANCE = 1e-12
#: Default relative smallest singular value below which a row is singular.
SINGULAR_TOL = 1e-6
#: Default most Gauss-Newton iterations per row.
MAX_ITERATIONS = 50
# Relative cut-off of the minimum-norm least-squares solves (redundant rows), and the
# relative residual above which a linear level is inconsistent.
_RCOND = 1e-10
_CONSISTENT = 1e-8


class ClosedLoopTorques(NamedTuple):
    """What :func:`closed_loop_torques` returns, N rows.

    Attributes:
        tau: (N, n_a) the actuated joints' torques (N m or N), in ``actuated`` order.
        wrenches: (N, L, 6) each loop's wrench (m, f) on b, in a's axes about a's origin.
        q: (N, n) every joint's position (the dependent joints solved).
        qd: (N, n) every joint's velocity.
        qdd: (N, n) every joint's acceleration.
        singular: (N,) bool: the row's values are not the mechanism's (see the module).
        residual: (N,) the largest constraint residual at the solved q (m, rad).
        actuated: (n_a,) int, the actuated joints' indices.
    """

    tau: np.ndarray
    wrenches: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    singular: np.ndarray
    residual: np.ndarray
    actuated: np.ndarray


def _closed(model: Model) -> ClosedLoops:
    """``model.loops``, which the callers have checked is not None."""
    closed = model.loops
    if closed is None:
        raise RneaError(f"{model.name} has no loops")
    return closed


def _loop_frames(loops) -> list[str]:
    return [name for loop in loops for name in (loop.a, loop.b)]


def _log_jacobian_inverse(e):
    """J_l^-1 (N, 3, 3) of rotation vectors e (N, 3): d log(R)/dt = J_l^-1 w when
    dR/dt = [w] R."""
    th = np.linalg.norm(e, axis=1)
    E = np.zeros((e.shape[0], 3, 3))
    E[:, 0, 1], E[:, 0, 2], E[:, 1, 2] = -e[:, 2], e[:, 1], -e[:, 0]
    E = E - np.swapaxes(E, 1, 2)
    small = th < 1e-6
    t = np.where(small, 1.0, th)
    c = np.where(
        small, 1.0 / 12.0 + th**2 / 720.0, 1.0 / t**2 - (1 + np.cos(t)) / (2 * t * np.sin(t))
    )
    return np.eye(3) - 0.5 * E + c[:, None, None] * (E @ E)


def _residual(loops, T, J):
    """(r (N, m), dr/dq (N, m, n)) of the position constraints: T (N, 2L, 4, 4) the loop
    frames' poses, J (N, 2L, 6, n) their "aligned" Jacobians (w, origin velocity in {0})."""
    from ..model.lie import log_so3
    from ..model.loops import perpendicular

    r, D = [], []
    for k, loop in enumerate(loops):
        Ta, Tb, Ja, Jb = T[:, 2 * k], T[:, 2 * k + 1], J[:, 2 * k], J[:, 2 * k + 1]
        Ra, Rb = Ta[:, :3, :3], Tb[:, :3, :3]
        dw = Jb[:, :3] - Ja[:, :3]
        if loop.type == "hinge":
            u = Rb @ loop.axis_b
            for e in perpendicular(loop.axis):
                ea = Ra @ e
                r.append(np.einsum("ni,ni->n", ea, u)[:, None])
                # d(ea . u)/dt = (w_b - w_a) . (u x ea)
                D.append(np.einsum("ni,nij->nj", np.cross(u, ea), dw)[:, None])
        elif loop.type == "weld":
            e = log_so3(np.swapaxes(Ra, 1, 2) @ Rb)
            r.append(e)
            D.append(_log_jacobian_inverse(e) @ np.swapaxes(Ra, 1, 2) @ dw)
        r.append(Tb[:, :3, 3] - Ta[:, :3, 3])
        D.append(Jb[:, 3:] - Ja[:, 3:])
    return np.concatenate(r, axis=1), np.concatenate(D, axis=1)


def _relative(loops, T, X):
    """(N, m, ...) the constrained components of b's motion relative to a, in a's axes:
    X (N, 2L, 6, ...) the frames' "aligned" twists or Jacobian columns."""
    out = []
    for k, loop in enumerate(loops):
        Rt = np.swapaxes(T[:, 2 * k, :3, :3], -1, -2)
        d = X[:, 2 * k + 1] - X[:, 2 * k]
        rot = (
            np.einsum("nij,nj...->ni...", Rt, d[:, :3]),
            np.einsum("nij,nj...->ni...", Rt, d[:, 3:]),
        )
        rel = np.concatenate(rot, axis=1)
        out.append(np.einsum("rc,nc...->nr...", loop.selection, rel))
    return np.concatenate(out, axis=1)


def _pinv(A):
    """The minimum-norm pseudo-inverses (N, k, m) of A (N, m, k): singular values below
    _RCOND times the largest are dropped (redundant rows). A matrix with a NaN or an
    infinity (a row of NaN given with ``allow_nonfinite``) gives NaN."""
    bad = ~np.isfinite(A).all(axis=(1, 2))
    if bad.any():
        A = np.where(bad[:, None, None], 0.0, A)
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    big = s[:, :1] if s.shape[1] else np.zeros((A.shape[0], 1))
    keep = s > _RCOND * big
    inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    out = np.einsum("nji,nj,nkj->nik", Vt, inv, U)
    out[bad] = np.nan
    return out


def _lstsq(A, b):
    """Minimum-norm least-squares x (N, k) of A x = b for A (N, m, k), b (N, m), and the
    relative residual |A x - b| / max(|b|, |A|_F |x|, tiny) per row."""
    x = np.einsum("nij,nj->ni", _pinv(A), b)
    res = np.linalg.norm(np.einsum("nij,nj->ni", A, x) - b, axis=1)
    size = np.sqrt((A * A).sum(axis=(1, 2)))  # Frobenius: no SVD (NaN rows pass)
    scale = np.maximum(np.linalg.norm(b, axis=1), size * np.linalg.norm(x, axis=1))
    return x, res / np.maximum(scale, 1e-300)


def _column_rank_low(A, tol) -> np.ndarray:
    """(N,) bool: A (N, m, k) has a smallest of its k singular values below tol x the
    largest (or fewer rows than columns)."""
    if A.shape[2] == 0:
        return np.zeros(A.shape[0], dtype=bool)
    if A.shape[1] < A.shape[2]:
        return np.ones(A.shape[0], dtype=bool)
    bad = ~np.isfinite(A).all(axis=(1, 2))
    s = np.linalg.svd(np.where(bad[:, None, None], 0.0, A), compute_uv=False)
    return ~(s[:, -1] > tol * s[:, 0]) | bad


def actuated_indices(model: Model, actuated) -> np.ndarray:
    """The actuated joints' indices: ``actuated`` (joint names) or the model's."""
    closed = _closed(model)
    if actuated is None:
        return closed.actuated
    names = [actuated] if isinstance(actuated, str) else list(actuated)
    out = []
    for name in names:
        if name not in model.joint_names:
            raise RneaError(f"`actuated`: {model.name} has no joint '{name}'", params=("actuated",))
        out.append(model.joint_names.index(name))
    if len(set(out)) != len(out) or not out:
        raise RneaError("`actuated`: expected distinct joint names", params=("actuated",))
    return np.array(out, dtype=np.intp)


def _rows(name, x, N, width):
    a = real_array(name, x)
    a = a[None] if a.ndim == 1 else a
    if a.ndim != 2 or a.shape[1] != width or (N is not None and a.shape[0] != N):
        want = f"(N, {width})" if N is None else f"({N}, {width})"
        raise RneaError(
            f"{name} must have shape {want} (the independent joints), got {np.shape(x)}"
        )
    return np.ascontiguousarray(a)


def _newton(model, q, tol, max_iterations):
    """Gauss-Newton on the dependent joints of rows q (R, n), in place, all rows at once;
    (converged (R,) bool, residual (R,) the largest |r| at the end, tangent (R, n_d, n_i)
    the dependent joints' rates per independent one there, dq_d = tangent dq_i)."""
    closed = model.loops
    dep, ind = closed.dependent, closed.independent
    frames = _loop_frames(closed.loops)

    def evaluate(rows):
        T = kinematics.frame_placements(model, rows, frames).reshape(len(rows), -1, 4, 4)
        J = kinematics.frame_jacobians(model, rows, frames, "aligned")
        r, D = _residual(closed.loops, T, J.reshape(len(rows), len(frames), 6, model.n))
        scale = np.maximum(1.0, np.abs(T[:, :, :3, 3]).max(axis=(1, 2)))
        return r, D, tol * scale

    r, D, limit = evaluate(q)
    err = np.abs(r).max(axis=1)
    going = err > limit
    for _ in range(max_iterations):
        if not going.any():
            break
        idx = np.flatnonzero(going)
        step = -np.einsum("nij,nj->ni", _pinv(D[idx][:, :, dep]), r[idx])
        norm = np.linalg.norm(r[idx], axis=1)
        todo = np.ones(idx.size, dtype=bool)  # rows whose step is not yet taken
        for _ in range(30):  # halve a step that does not reduce the residual
            rows = q[idx[todo]].copy()
            rows[:, dep] += step[todo]
            r2, D2, limit2 = evaluate(rows)
            better = np.linalg.norm(r2, axis=1) < norm[todo]
            take = idx[todo][better]
            q[take] = rows[better]
            r[take], D[take], limit[take] = r2[better], D2[better], limit2[better]
            todo[np.flatnonzero(todo)[better]] = False
            step[todo] /= 2.0
            if not todo.any():
                break
        going[idx[todo]] = False  # no progress: |r| has a minimum there that is not 0
        err = np.abs(r).max(axis=1)
        going &= err > limit
    ok = (err <= limit) & np.isfinite(q).all(axis=1)
    return ok, err, -_pinv(D[:, :, dep]) @ D[:, :, ind]


#: Rows between the rows solved one after another; those in between are solved together.
STRIDE = 32


def solve_positions(
    model: Model, q_ind, *, guess=None, tol=TOLERANCE, max_iterations=MAX_ITERATIONS
):
    """(q (N, n), converged (N,) bool, residual (N,)): every joint's position with the
    independent ones ``q_ind`` (N, n_i) and the dependent ones solved from the loops by
    Gauss-Newton, each row continued from the one before it.

    Every STRIDE-th row is solved one after another, started from the previous one's
    solution moved along the constraints' tangent (the first from ``guess`` (n_d,),
    default 0: the home pose; it picks the assembly mode); the rows in between together,
    each from the last of those. A row whose dependent joints then moved otherwise than
    the tangent from the last converged row before it says (a jump to another assembly
    mode), or that did not converge, is solved again from that row."""
    closed = _closed(model)
    ind, dep = closed.independent, closed.dependent
    N = q_ind.shape[0]
    q = np.zeros((N, model.n))
    q[:, ind] = q_ind
    x = np.zeros(dep.size) if guess is None else np.array(guess, dtype=np.float64).reshape(-1)
    if x.size != dep.size or not np.isfinite(x).all():
        raise RneaError(
            f"`guess` must be {dep.size} finite numbers (the dependent joints)", params=("guess",)
        )
    converged = np.zeros(N, dtype=bool)
    residual = np.zeros(N)
    tangent = np.zeros((N, dep.size, ind.size))

    def solve(rows, start):
        """Solve ``rows`` (indices) each from the solved row ``start`` (indices; -1: from
        ``guess``), moved along its tangent."""
        block = q[rows]
        fresh = start < 0
        s = np.where(fresh, 0, start)
        dq = q[rows][:, ind] - q[s][:, ind]
        moved = q[s][:, dep] + np.einsum("nij,nj->ni", tangent[s], dq)
        block[:, dep] = np.where(fresh[:, None], x, moved)
        converged[rows], residual[rows], tangent[rows] = _newton(model, block, tol, max_iterations)
        q[rows] = block

    def last_converged(rows):
        """The last converged row before each of ``rows`` (-1: none)."""
        seen = np.maximum.accumulate(np.where(converged, np.arange(N), -1))
        return np.where(rows > 0, seen[np.maximum(rows - 1, 0)], -1)

    for i in range(0, N, STRIDE):
        solve(np.array([i]), last_converged(np.array([i])))
    rest = np.flatnonzero(np.arange(N) % STRIDE)
    if rest.size:
        anchors = rest - rest % STRIDE
        solve(rest, np.where(converged[anchors], anchors, last_converged(anchors)))
    # The rows that jumped from the last converged row before them, or did not converge,
    # again from it, in order.
    prev = last_converged(np.arange(N))
    p = np.maximum(prev, 0)
    said = np.einsum("nij,nj->ni", tangent[p], q[:, ind] - q[p][:, ind])
    off = np.abs(q[:, dep] - q[p][:, dep] - said).max(axis=1, initial=0.0)
    jumped = (prev >= 0) & (off > 0.5 * np.abs(said).max(axis=1, initial=0.0) + 1e-6)
    queue = sorted(int(i) for i in np.flatnonzero(jumped | ~converged))
    done = set()
    while queue:
        i = queue.pop(0)
        start = last_converged(np.array([i]))
        if i in done or start[0] < 0:
            continue
        done.add(i)
        before = q[i].copy()
        solve(np.array([i]), start)
        if i + 1 < N and not np.array_equal(before, q[i]) and i + 1 not in queue:
            queue.insert(0, i + 1)  # its successor was continued from the old row
    return q, converged, residual


def closed_loop_torques(
    model: Model, q, qd, qdd, ftip=None, *, fext=None, actuated=None, gravity=True, guess=None,
    tol: float = TOLERANCE, max_iterations: int = MAX_ITERATIONS,
    singular_tol: float = SINGULAR_TOL, threads: int | None = None,
) -> ClosedLoopTorques:  # fmt: skip
    """Inverse dynamics of a closed mechanism (a model with ``loops``), N rows.

    Args:
        model: A robot with loops (``Model.loops``).
        q: The independent joints' positions (N, n_i) or (n_i,), in the order of
            ``model.loops.independent`` (rad or m).
        qd: Their velocities, like q.
        qdd: Their accelerations, like q.
        ftip: The wrench (m, f) the end-effector applies to the environment, in {n+1},
            (6,) or (N, 6), as :func:`rnea.inverse_dynamics` takes it.
        fext: Loads on the links, (N, n, 6) or (n, 6): the wrench (m, f) acting on link
            i, in {0} about its origin, as :func:`rnea.inverse_dynamics` takes them.
        actuated: Joint names whose torques are solved for (default: the model's
            ``actuated``); the other joints are passive.
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        guess: The dependent joints' positions (n_d,) to start the first row's Newton
            iteration from (default: 0, the home pose); it picks the assembly mode.
        tol: Position tolerance of the constraints (m, rad; relative to the mechanism's
            size when that is over 1 m).
        max_iterations: Most Gauss-Newton iterations per row.
        singular_tol: Smallest relative singular value of the dependent Jacobian (and of
            the actuation map) below which a row is singular.
        threads: Threads for the compiled core.

    Returns:
        A :class:`ClosedLoopTorques`; rows flagged ``singular`` are also said in one
        :class:`rnea.errors.RneaWarning` naming the first.

    Raises:
        RneaError: A model without loops, arrays of the wrong shape, unknown actuated
            joints.
    """
    closed = model.loops
    if closed is None:
        raise RneaError(f"{model.name} has no loops: use inverse_dynamics")
    single = np.ndim(q) == 1
    ind, dep = closed.independent, closed.dependent
    q_i = _rows("q", q, None, ind.size)
    N = q_i.shape[0]
    qd_i, qdd_i = _rows("qd", qd, N, ind.size), _rows("qdd", qdd, N, ind.size)
    act = actuated_indices(model, actuated)
    qf, converged, residual = solve_positions(
        model, q_i, guess=guess, tol=tol, max_iterations=max_iterations
    )
    frames = _loop_frames(closed.loops)
    T = kinematics.frame_placements(model, qf, frames, threads=threads).reshape(N, -1, 4, 4)
    J = kinematics.frame_jacobians(model, qf, frames, "aligned", threads=threads)
    J = J.reshape(N, len(frames), 6, model.n)
    K = _relative(closed.loops, T, J)  # (N, m, n)
    Kd, Ki = K[:, :, dep], K[:, :, ind]
    singular = ~converged | _column_rank_low(Kd, singular_tol)
    # velocities: K_d qd_d = -K_i qd_i
    qdf = np.zeros((N, model.n))
    qdf[:, ind] = qd_i
    x, bad = _lstsq(Kd, -np.einsum("nij,nj->ni", Ki, qd_i))
    qdf[:, dep] = x
    singular |= bad > _CONSISTENT
    # accelerations: K qdd = -k, k the relative acceleration at qdd = 0, in a's axes:
    # d/dt (R_a^T y) = R_a^T (dy/dt + y x w_a), y the relative twist in {0}.
    V = kinematics.frame_velocities(model, qf, qdf, frames, "aligned", threads=threads)
    A0 = kinematics.frame_accelerations(
        model, qf, qdf, np.zeros_like(qdf), frames, "aligned", threads=threads
    )
    V, A0 = V.reshape(N, -1, 6), A0.reshape(N, -1, 6)
    A0 = A0.copy()
    A0[:, :, 3:] += np.cross(V[:, :, :3], V[:, :, 3:])  # classical: the origin's acceleration
    wa = V[:, 0::2, :3]
    y = V[:, 1::2] - V[:, 0::2]
    extra = np.zeros_like(A0)
    extra[:, 1::2, :3] = np.cross(y[:, :, :3], wa)
    extra[:, 1::2, 3:] = np.cross(y[:, :, 3:], wa)
    k = _relative(closed.loops, T, A0 + extra)  # (N, m)
    qddf = np.zeros((N, model.n))
    qddf[:, ind] = qdd_i
    x, bad = _lstsq(Kd, -(np.einsum("nij,nj->ni", Ki, qdd_i) + k))
    qddf[:, dep] = x
    singular |= bad > _CONSISTENT
    tau_tree = inverse_dynamics(
        model, qf, qdf, qddf, ftip, fext=fext, gravity=gravity, threads=threads
    )
    # the velocity map qd = G qd_i and the actuated torques from G^T tau_tree = (S_a G)^T tau_a
    G = np.zeros((N, model.n, ind.size))
    G[:, ind, np.arange(ind.size)] = 1.0
    G[:, dep] = -_pinv(Kd) @ Ki
    B = np.swapaxes(G[:, act], 1, 2)  # (N, n_i, n_a)
    tau_a, bad = _lstsq(B, np.einsum("nji,nj->ni", G, tau_tree))
    singular |= bad > _CONSISTENT
    if act.size >= ind.size:
        singular |= _column_rank_low(np.swapaxes(B, 1, 2), singular_tol)
    rest = tau_tree.copy()
    rest[:, act] -= tau_a
    lam, bad = _lstsq(np.swapaxes(K, 1, 2), rest)
    singular |= bad > _CONSISTENT
    wrenches = np.zeros((N, len(closed.loops), 6))
    at = 0
    for j, loop in enumerate(closed.loops):
        wrenches[:, j] = lam[:, at : at + loop.rows] @ loop.selection
        at += loop.rows
    # A row given NaN or infinity (allow_nonfinite upstream) is NaN out, as for a tree,
    # not a configuration of the mechanism.
    singular &= np.isfinite(q_i).all(axis=1) & np.isfinite(qd_i).all(axis=1)
    singular &= np.isfinite(qdd_i).all(axis=1)
    if singular.any():
        first = int(np.flatnonzero(singular)[0])
        warn(
            f"{model.name}: {int(singular.sum())} of {N} rows at or near a singular "
            f"configuration of the loops (first: index {first}); their torques are not the "
            "mechanism's",
            stacklevel=2,
        )
    out = ClosedLoopTorques(tau_a, wrenches, qf, qdf, qddf, singular, residual, act)
    if single:
        return ClosedLoopTorques(*(x[0] for x in out[:7]), act)  # type: ignore[call-arg]
    return out


__all__ = [
    "MAX_ITERATIONS",
    "SINGULAR_TOL",
    "TOLERANCE",
    "ClosedLoopTorques",
    "actuated_indices",
    "closed_loop_torques",
    "solve_positions",
]
