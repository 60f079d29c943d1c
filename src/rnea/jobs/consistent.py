"""Physically consistent least squares: the identification's fit in log-Cholesky parameters.

A link's ten inertial parameters pi = (m, h, I) (I about the link frame's origin, h = m c)
are those of a real body (a non-negative mass density) exactly when its pseudo-inertia

    J(pi) = [[tr(I)/2 1 - I, h], [h^T, m]]      (4, 4; :func:`rnea.kernel.regressor.pseudo_inertia`)

is positive semi-definite (Wensing, Kim and Slotine 2017). Writing J = U U^T with U upper
triangular and an exponential on its diagonal (the log-Cholesky parameters of Rucker and
Wensing 2022: U_aa = exp(theta_a), the six entries above the diagonal as they are) maps
ten unconstrained numbers onto the positive-definite pseudo-inertias, smoothly and one to
one; pi is linear in J (I = tr(S) 1 - S with S = J[:3, :3]).

:func:`fit` minimises over those, and over the joint terms (``armature``, ``viscous``,
``coulomb``, ``coulomb_pos``, ``coulomb_neg`` >= 0 as bounds, ``offset`` and any other
term free)

    f(pi) = ||R pi - z||^2 / ||tau||^2  +  w ||(pi - pi_0) / s||^2

where R^T R = Y^T Y and R^T z = Y^T tau are the streamed least-squares factor (the cost is
independent of the number of rows), ||tau||^2 the measured torques' sum of squares, s each
parameter's typical size and pi_0 the prior: w (``--prior-weight``) is the price, as a share
of the torques' sum of squares, of moving every parameter by its typical size. In a
direction the data do not see only the second term acts, so the prior's value is kept.
The problem is convex in pi (a quadratic over a convex set) but not in theta: it is solved
exactly when the unconstrained optimum (a linear least-squares problem) is consistent, and
otherwise by scipy's trust-region least squares from the prior (made consistent first if it
is not, :func:`project`), from the plain least-squares fit and from the unconstrained
optimum, each made consistent; the best kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import RneaError

#: Joint terms that no real joint has negative (lower bound 0 in the consistent fit).
NONNEGATIVE_TERMS = ("armature", "viscous", "coulomb", "coulomb_pos", "coulomb_neg")
#: Default weight of the distance to the prior (see the module docstring).
DEFAULT_PRIOR_WEIGHT = 1e-10
#: Smallest eigenvalue a projected pseudo-inertia keeps, relative to the link's scale.
PROJECT_EPS = 1e-6

# Entries of U above the diagonal, in theta[4:].
_UPPER = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))


def _scipy():
    try:
        from scipy.optimize import least_squares
    except ImportError:
        raise RneaError("the consistent fit needs scipy, which is not installed: pip install "
                        "'rnea[identify]' (or use --method ols)") from None
    return least_squares


def pseudo_inertias(pi: np.ndarray) -> np.ndarray:
    """J (L, 4, 4) of L links' parameters pi (L, 10)."""
    pi = np.asarray(pi, dtype=np.float64).reshape(-1, 10)
    L = pi.shape[0]
    I = np.empty((L, 3, 3))
    for k, (r, c) in enumerate(((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))):
        I[:, r, c] = I[:, c, r] = pi[:, 4 + k]
    J = np.zeros((L, 4, 4))
    J[:, :3, :3] = 0.5 * np.trace(I, axis1=1, axis2=2)[:, None, None] * np.eye(3) - I
    J[:, :3, 3] = J[:, 3, :3] = pi[:, 1:4]
    J[:, 3, 3] = pi[:, 0]
    return J


def parameters_of(J: np.ndarray) -> np.ndarray:
    """pi (L, 10) of pseudo-inertias J (L, 4, 4) (the inverse of :func:`pseudo_inertias`)."""
    J = np.asarray(J, dtype=np.float64).reshape(-1, 4, 4)
    S = 0.5 * (J[:, :3, :3] + J[:, :3, :3].transpose(0, 2, 1))
    I = np.trace(S, axis1=1, axis2=2)[:, None, None] * np.eye(3) - S
    h = 0.5 * (J[:, :3, 3] + J[:, 3, :3])
    return np.column_stack([J[:, 3, 3], h, I[:, 0, 0], I[:, 0, 1], I[:, 1, 1], I[:, 0, 2],
                            I[:, 1, 2], I[:, 2, 2]])


def _U(theta: np.ndarray) -> np.ndarray:
    theta = theta.reshape(-1, 10)
    U = np.zeros((theta.shape[0], 4, 4))
    for a in range(4):
        U[:, a, a] = np.exp(theta[:, a])
    for k, (r, c) in enumerate(_UPPER):
        U[:, r, c] = theta[:, 4 + k]
    return U


def from_log_cholesky(theta: np.ndarray) -> np.ndarray:
    """pi (L, 10) of log-Cholesky parameters theta (L, 10): J = U U^T, U upper triangular,
    U_aa = exp(theta_a) (a = 0..3), U's entries above the diagonal theta[4:] in the order
    (0,1), (0,2), (0,3), (1,2), (1,3), (2,3). Always a physically consistent body."""
    U = _U(np.asarray(theta, dtype=np.float64))
    return parameters_of(U @ U.transpose(0, 2, 1))


def log_cholesky(pi: np.ndarray) -> np.ndarray:
    """theta (L, 10) of consistent parameters pi (L, 10) (pseudo-inertia positive
    definite; :func:`project` first otherwise)."""
    J = pseudo_inertias(pi)
    # J = U U^T with U upper triangular: the Cholesky factor of J with its order reversed.
    P = np.eye(4)[::-1]
    try:
        Lw = np.linalg.cholesky(P @ J @ P)
    except np.linalg.LinAlgError:
        raise RneaError("log_cholesky: a pseudo-inertia is not positive definite") from None
    U = P @ Lw @ P
    theta = np.empty((J.shape[0], 10))
    for a in range(4):
        theta[:, a] = np.log(U[:, a, a])
    for k, (r, c) in enumerate(_UPPER):
        theta[:, 4 + k] = U[:, r, c]
    return theta


def log_cholesky_jacobian(theta: np.ndarray) -> np.ndarray:
    """d pi / d theta (L, 10, 10) of :func:`from_log_cholesky` (pi's index first)."""
    theta = np.asarray(theta, dtype=np.float64).reshape(-1, 10)
    U = _U(theta)
    out = np.empty((theta.shape[0], 10, 10))
    entries = [(a, a) for a in range(4)] + list(_UPPER)
    for k, (r, c) in enumerate(entries):
        E = np.zeros_like(U)
        E[:, r, c] = U[:, r, c] if r == c else 1.0
        dJ = E @ U.transpose(0, 2, 1)
        out[:, :, k] = parameters_of(dJ + dJ.transpose(0, 2, 1))
    return out


def link_scales(pi: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """A reference pseudo-inertia per link (L, 4, 4) from its typical mass m_s and inertia
    I_s (``scales`` (L, 10), :func:`rnea.jobs.identify.parameter_scales`): diag(I_s / 2 (x3),
    m_s), a solid of the link's size (the metric of :func:`project`)."""
    s = np.asarray(scales, dtype=np.float64).reshape(-1, 10)
    ref = np.zeros((s.shape[0], 4, 4))
    ref[:, [0, 1, 2], [0, 1, 2]] = 0.5 * s[:, 4:5]
    ref[:, 3, 3] = s[:, 0]
    return ref


def consistency_margin(pi: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """Per link (L,), the smallest eigenvalue of its pseudo-inertia in the metric of its
    size (:func:`link_scales`): K = D^-1/2 J D^-1/2; >= 0 for a real body, about 1 for a
    solid of the link's typical size."""
    J = pseudo_inertias(pi)
    d = 1.0 / np.sqrt(np.diagonal(link_scales(pi, scales), axis1=1, axis2=2))
    K = J * d[:, :, None] * d[:, None, :]
    return np.linalg.eigvalsh(K)[:, 0]


def project(pi: np.ndarray, scales: np.ndarray, eps: float = PROJECT_EPS) -> np.ndarray:
    """The nearest consistent parameters (L, 10) to pi (L, 10): each pseudo-inertia's
    eigenvalues, in the metric of the link's size (:func:`link_scales`), raised to at least
    ``eps`` (links that are already consistent by that margin are returned as they are)."""
    pi = np.array(pi, dtype=np.float64).reshape(-1, 10)
    J = pseudo_inertias(pi)
    d = np.sqrt(np.diagonal(link_scales(pi, scales), axis1=1, axis2=2))
    K = J / d[:, :, None] / d[:, None, :]
    w, V = np.linalg.eigh(K)
    bad = w[:, 0] < eps
    if bad.any():
        Kp = (V[bad] * np.maximum(w[bad], eps)[:, None, :]) @ V[bad].transpose(0, 2, 1)
        pi[bad] = parameters_of(Kp * d[bad][:, :, None] * d[bad][:, None, :])
    return pi


@dataclass
class ConsistentFit:
    """The result of :func:`fit`.

    parameters (p,)   pi: every free link consistent, every bounded term >= 0
    cost              f(pi) (see the module docstring)
    data_cost         its first term, ||R pi - z||^2 / ||tau||^2
    evaluations       residual evaluations of the solver, over both starts
    start             "unconstrained" (the unconstrained optimum is consistent: it is the
                      solution), else "prior" or "least squares": the start the kept
                      solution came from
    message           the solver's
    """

    parameters: np.ndarray
    cost: float
    data_cost: float
    evaluations: int
    start: str
    message: str


def objective(R, z, total, pi, prior, scales, weight) -> tuple[float, float]:
    """(f(pi), its data term) of the module docstring; ``total`` = ||tau||^2."""
    data = float(np.sum((R @ pi - z) ** 2) / total)
    return data + float(weight * np.sum(((pi - prior) / scales) ** 2)), data


def fit(R: np.ndarray, z: np.ndarray, total: float, prior: np.ndarray, scales: np.ndarray,
        links, terms=(), *, weight: float = DEFAULT_PRIOR_WEIGHT, starts=(),
        tolerance: float = 1e-12) -> ConsistentFit:
    """Minimise f(pi) (module docstring) over the consistent parameters.

    R (p, p) upper triangular and z (p,) with R^T R = Y^T Y and R^T z = Y^T tau; ``total``
    ||tau||^2 (> 0); ``prior`` (p,) pi_0; ``scales`` (p,) each parameter's typical size
    (> 0); ``links``: the link indices j whose ten parameters pi[10 j: 10 j + 10] are
    fitted (always consistent); ``terms``: [(index into pi, lower bound or None)] of the
    joint terms fitted; every other entry of pi stays at the prior's. ``starts``: more
    starting points pi (p,) besides the prior (each made consistent first); with
    ``weight`` 0 the first is taken as the unconstrained optimum (the least squares nearest
    the prior, which the problem without a prior term does not single out). Returns the
    best solution found (:class:`ConsistentFit`).
    """
    least_squares = _scipy()
    R = np.asarray(R, dtype=np.float64)
    p = R.shape[0]
    prior = np.asarray(prior, dtype=np.float64)
    scales = np.asarray(scales, dtype=np.float64)
    links = [int(j) for j in links]
    terms = [(int(i), lo) for i, lo in terms]
    link_cols = np.array([10 * j + k for j in links for k in range(10)], dtype=int)
    term_cols = np.array([i for i, _ in terms], dtype=int)
    L = len(links)
    nx = 10 * L + len(terms)
    if nx == 0:
        cost, data = objective(R, z, total, prior, prior, scales, weight)
        return ConsistentFit(prior.copy(), cost, data, 0, "prior", "nothing to fit")
    c = 1.0 / np.sqrt(total)
    rw = np.sqrt(weight) / scales
    lower = np.concatenate([np.full(10 * L, -np.inf),
                            [-np.inf if lo is None else float(lo) for _, lo in terms]])
    link_scale = scales[link_cols].reshape(L, 10) if L else np.zeros((0, 10))

    def unpack(x):
        pi = prior.copy()
        if L:
            pi[link_cols] = from_log_cholesky(x[:10 * L]).ravel()
        pi[term_cols] = x[10 * L:]
        return pi

    def residual(x):
        pi = unpack(x)
        return np.concatenate([c * (R @ pi - z), rw * (pi - prior)])

    def jacobian(x):
        dpi = np.zeros((p, nx))
        if L:
            blocks = log_cholesky_jacobian(x[:10 * L])
            for a in range(L):
                dpi[10 * links[a]:10 * links[a] + 10, 10 * a:10 * a + 10] = blocks[a]
        dpi[term_cols, 10 * L + np.arange(len(terms))] = 1.0
        return np.vstack([c * (R @ dpi), rw[:, None] * dpi])

    def start_point(pi):
        pi = np.asarray(pi, dtype=np.float64)
        x = np.empty(nx)
        if L:
            x[:10 * L] = log_cholesky(project(pi[link_cols].reshape(L, 10), link_scale)).ravel()
        t = pi[term_cols].copy()
        for k, (_, lo) in enumerate(terms):
            if lo is not None and not t[k] > lo:
                t[k] = lo  # on the bound: trust-region reflective starts there
        x[10 * L:] = t
        return x

    # The problem without its constraints is linear least squares: where its solution is
    # consistent it is the constrained one too (the problem is convex).
    free = np.concatenate([link_cols, term_cols]).astype(int)
    fixed = np.setdiff1d(np.arange(p), free)
    A = np.vstack([c * R[:, free], np.diag(rw[free])])
    b = np.concatenate([c * (z - R[:, fixed] @ prior[fixed]), rw[free] * prior[free]])
    pi = prior.copy()
    if weight > 0 or not starts:
        pi[free] = np.linalg.lstsq(A, b, rcond=None)[0]
    else:  # no prior term: the caller's least squares nearest the prior
        pi[free] = np.asarray(starts[0], dtype=np.float64)[free]
    bounded = [(i, lo) for i, lo in terms if lo is not None]
    if ((not L or consistency_margin(pi[link_cols], link_scale).min() >= 0)
            and all(pi[i] >= lo for i, lo in bounded)):
        cost, data = objective(R, z, total, pi, prior, scales, weight)
        return ConsistentFit(pi, cost, data, 0, "unconstrained", "the unconstrained "
                             "optimum is consistent")
    starts = list(starts) + [pi]
    best, evaluations = None, 0
    for name, pi_start in [("prior", prior)] + [("least squares", s) for s in starts]:
        if not np.isfinite(pi_start).all():
            continue
        x0 = start_point(pi_start)
        x0 = np.where(np.isfinite(lower) & (x0 <= lower), lower, x0)
        with np.errstate(over="ignore", invalid="ignore"):  # a step too far: rejected
            sol = least_squares(residual, x0, jac=jacobian, bounds=(lower, np.inf),
                                method="trf", x_scale="jac", ftol=tolerance,
                                xtol=tolerance, gtol=tolerance, max_nfev=200 + 20 * nx)
        evaluations += sol.nfev
        pi = unpack(sol.x)
        cost, data = objective(R, z, total, pi, prior, scales, weight)
        if best is None or cost < best.cost:
            best = ConsistentFit(pi, cost, data, 0, name, sol.message)
    best.evaluations = evaluations
    return best


__all__ = ["ConsistentFit", "DEFAULT_PRIOR_WEIGHT", "NONNEGATIVE_TERMS", "fit",
           "from_log_cholesky", "log_cholesky", "log_cholesky_jacobian", "objective",
           "project", "pseudo_inertias", "parameters_of"]
