"""Physically consistent least squares: the identification's fit, as a small convex program.

A link's ten inertial parameters pi = (m, h, I) (I about the link frame's origin, h = m c)
are those of a real body (a non-negative mass density) exactly when its pseudo-inertia

    J(pi) = [[tr(I)/2 1 - I, h], [h^T, m]]      (4, 4; :func:`rnea.kernel.regressor.pseudo_inertia`)

is positive semi-definite (Wensing, Kim and Slotine 2017); pi is linear in J
(I = tr(S) 1 - S with S = J[:3, :3]), so the set of consistent parameters is convex.

:func:`fit` minimises, over the links' parameters and the joint terms (``armature``,
``viscous``, ``coulomb``, ``coulomb_pos``, ``coulomb_neg`` >= 0, ``offset`` and any other
term free),

    f(pi) = ||R pi - z||^2 / ||tau||^2  +  w ||(pi - pi_0) / s||^2

where R^T R = Y^T Y and R^T z = Y^T tau are the streamed least-squares factor (the cost is
independent of the number of rows), ||tau||^2 the measured torques' sum of squares, s each
parameter's typical size and pi_0 the prior: w (``prior_weight``) is the price, as a share
of the torques' sum of squares, of moving every parameter by its typical size. In a
direction the data do not see only the second term acts, so the prior's value is kept.

A quadratic over linear matrix inequalities (one 4x4 per link) and bounds: a small
semidefinite program, solved here without a solver library. When the unconstrained optimum
(linear least squares) is consistent it is the solution. Otherwise a barrier method
(Boyd and Vandenberghe, ch. 11): Newton steps on t f(pi) - sum log det J_j - sum
log(pi_i - lower_i) from a strictly consistent start, t raised 20-fold until the duality
gap (4 per link + 1 per bound, over t) is below the tolerance: a few hundred Newton steps
on a (p, p) system, whatever the row count, and the optimum to that gap (it is convex: no
local minima). The log-Cholesky parameters (J = U U^T, exp on U's diagonal; Rucker and
Wensing 2022) with trust-region least squares were tried first: from the prior they
stopped far from the optimum where links lie on the boundary of the consistent set (a
singular J is at theta -> -inf), as they do on real logs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Joint terms that no real joint has negative (lower bound 0 in the consistent fit).
NONNEGATIVE_TERMS = ("armature", "viscous", "coulomb", "coulomb_pos", "coulomb_neg")
#: Default weight of the distance to the prior (see the module docstring).
DEFAULT_PRIOR_WEIGHT = 1e-10
#: Smallest eigenvalue a projected pseudo-inertia keeps, relative to the link's scale.
PROJECT_EPS = 1e-6
#: The barrier method's start: this far inside the consistent set (in the link's scale).
START_MARGIN = 1e-3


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
    return np.column_stack(
        [J[:, 3, 3], h, I[:, 0, 0], I[:, 0, 1], I[:, 1, 1], I[:, 0, 2], I[:, 1, 2], I[:, 2, 2]]
    )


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
    ``eps`` (links that are already consistent by that margin are returned as they are).

    Args:
        pi: The parameters (L, 10) of L links.
        scales: Each parameter's typical size (L, 10)
            (:func:`rnea.jobs.identify.parameter_scales`), which sets the metric
            (:func:`link_scales`).
        eps: The smallest eigenvalue kept, relative to the link's reference
            pseudo-inertia.

    Returns:
        The projected parameters (L, 10)."""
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


def _link_maps(scales_links: np.ndarray) -> np.ndarray:
    """Per link, B (L, 10, 4, 4): the scaled pseudo-inertia K = D^-1/2 J D^-1/2 of x (the
    link's ten parameters over their typical sizes) is sum_k x_k B_k (D :func:`link_scales`,
    s the sizes)."""
    L = scales_links.shape[0]
    d = 1.0 / np.sqrt(np.diagonal(link_scales(None, scales_links), axis1=1, axis2=2))
    B = np.empty((L, 10, 4, 4))
    for k in range(10):
        e = np.zeros((L, 10))
        e[:, k] = scales_links[:, k]
        B[:, k] = pseudo_inertias(e) * d[:, :, None] * d[:, None, :]
    return B


def _barrier(A, b, x0, B, bounded, lower, tolerance, max_newton=400):
    """min ||A x - b||^2 subject to sum_k x[10 a + k] B[a, k] positive semi-definite for each
    link a (x's first 10 L entries) and x[bounded] >= lower, by a barrier method from the
    strictly feasible x0: Newton steps on t ||A x - b||^2 - sum log det K_a - sum log(x_i -
    lower_i), t raised 20-fold each round until the duality gap m / t is below
    ``tolerance``. Returns (x, Newton steps)."""
    L = B.shape[0]
    H0 = 2.0 * A.T @ A
    g0 = 2.0 * A.T @ b
    Bf = B.reshape(L, 10, 16)
    m = 4 * L + len(bounded)

    def barrier_value(x):
        K = np.einsum("ak,akij->aij", x[: 10 * L].reshape(L, 10), B)
        try:
            C = np.linalg.cholesky(K)
        except np.linalg.LinAlgError:
            return np.inf
        gap = x[bounded] - lower
        if (gap <= 0).any():
            return np.inf
        return -2.0 * np.log(np.diagonal(C, axis1=1, axis2=2)).sum() - np.log(gap).sum()

    def f(x):
        r = A @ x - b
        return float(r @ r)

    x = x0.copy()
    t = m / max(f(x), 1e-300) if f(x) > 0 else 1.0
    steps = 0
    while True:
        for _ in range(60):
            K = np.einsum("ak,akij->aij", x[: 10 * L].reshape(L, 10), B)
            try:
                Ki = np.linalg.inv(K)
            except np.linalg.LinAlgError:
                # A link's J is singular to float64 (a data set that pins a link to the
                # boundary): no Newton step is computable; x, the last accepted, is feasible.
                return x, steps
            g = t * (H0 @ x - g0)
            H = t * H0
            # -log det K: gradient -tr(K^-1 B_k), Hessian tr(K^-1 B_k K^-1 B_l).
            M = np.einsum("aij,akjl,alm->akim", Ki, B, Ki).reshape(L, 10, 16)
            gb = -np.einsum("akij,aji->ak", B, Ki)
            Hb = M @ Bf.transpose(0, 2, 1)
            for a in range(L):
                sl = slice(10 * a, 10 * a + 10)
                g[sl] += gb[a]
                H[sl, sl] += Hb[a]
            gap = x[bounded] - lower
            g[bounded] -= 1.0 / gap
            H[bounded, bounded] += 1.0 / gap**2
            try:
                dx = -np.linalg.solve(H, g)
            except np.linalg.LinAlgError:
                dx = -np.linalg.lstsq(H, g, rcond=None)[0]
            decrement = -float(g @ dx)
            steps += 1
            if not decrement > 1e-10 or steps > max_newton:
                break
            phi = t * f(x) + barrier_value(x)
            alpha = 1.0
            while alpha > 1e-12:
                xn = x + alpha * dx
                if t * f(xn) + barrier_value(xn) <= phi - 0.25 * alpha * decrement:
                    break
                alpha *= 0.5
            else:
                break
            x = xn
        if m / t < tolerance or steps > max_newton:
            return x, steps
        t *= 20.0


@dataclass
class ConsistentFit:
    """The result of :func:`fit`.

    parameters (p,)   pi: every free link consistent, every bounded term >= 0
    cost              f(pi) (see the module docstring)
    data_cost         its first term, ||R pi - z||^2 / ||tau||^2
    evaluations       the barrier method's Newton steps (0: none needed)
    start             "unconstrained" (the unconstrained optimum is consistent: it is the
                      solution) or "barrier" (the barrier method's)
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


def fit(
    R: np.ndarray,
    z: np.ndarray,
    total: float,
    prior: np.ndarray,
    scales: np.ndarray,
    links,
    terms=(),
    *,
    weight: float = DEFAULT_PRIOR_WEIGHT,
    starts=(),
    tolerance: float = 1e-13,
) -> ConsistentFit:
    """Minimise f(pi) (module docstring) over the consistent parameters.

    R (p, p) upper triangular and z (p,) with R^T R = Y^T Y and R^T z = Y^T tau; ``total``
    ||tau||^2 (> 0); ``prior`` (p,) pi_0; ``scales`` (p,) each parameter's typical size
    (> 0); ``links``: the link indices j whose ten parameters pi[10 j: 10 j + 10] are
    fitted (always consistent); ``terms``: [(index into pi, lower bound or None)] of the
    joint terms fitted; every other entry of pi stays at the prior's. ``starts``: with
    ``weight`` 0, its first pi (p,) is taken as the unconstrained optimum (the least squares
    nearest the prior, which the problem without a prior term does not single out).
    ``tolerance``: the duality gap reached, in units of f.

    Args:
        R: The upper triangular factor (p, p) of the weighted regressor, R^T R = Y^T Y.
        z: R^T z = Y^T tau, (p,).
        total: ||tau||^2, > 0.
        prior: The prior parameters pi_0 (p,).
        scales: Each parameter's typical size (p,), > 0.
        links: The link indices j whose ten parameters are fitted.
        terms: (index into pi, lower bound or None) of the joint terms fitted.
        weight: The prior's weight in f.
        starts: With ``weight`` 0, the unconstrained optimum to start from (p,).
        tolerance: The duality gap to reach, in units of f.

    Returns:
        The fit (a :class:`ConsistentFit`).
    """
    R = np.asarray(R, dtype=np.float64)
    p = R.shape[0]
    prior = np.asarray(prior, dtype=np.float64)
    scales = np.asarray(scales, dtype=np.float64)
    links = [int(j) for j in links]
    terms = [(int(i), lo) for i, lo in terms]
    link_cols = np.array([10 * j + k for j in links for k in range(10)], dtype=int)
    term_cols = np.array([i for i, _ in terms], dtype=int)
    L = len(links)
    if 10 * L + len(terms) == 0:
        cost, data = objective(R, z, total, prior, prior, scales, weight)
        return ConsistentFit(prior.copy(), cost, data, 0, "prior", "nothing to fit")
    c = 1.0 / np.sqrt(total)
    rw = np.sqrt(weight) / scales
    link_scale = scales[link_cols].reshape(L, 10) if L else np.zeros((0, 10))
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
    if (not L or consistency_margin(pi[link_cols], link_scale).min() >= 0) and all(
        pi[i] >= lo for i, lo in bounded
    ):
        cost, data = objective(R, z, total, pi, prior, scales, weight)
        return ConsistentFit(
            pi, cost, data, 0, "unconstrained", "the unconstrained optimum is consistent"
        )
    S = scales[free]
    x = pi[free] / S
    B = _link_maps(link_scale)
    # A strictly feasible start: the unconstrained optimum, each link made consistent with
    # a margin, each bounded term raised above its bound.
    x[: 10 * L] = (
        project(pi[link_cols].reshape(L, 10), link_scale, START_MARGIN).ravel() / S[: 10 * L]
    )
    bidx = np.array([10 * L + k for k, (_, lo) in enumerate(terms) if lo is not None], dtype=int)
    blow = np.array([lo for _, lo in bounded], dtype=np.float64) / S[bidx]
    x[bidx] = np.maximum(x[bidx], blow + START_MARGIN)
    A = A * S
    x, steps = _barrier(A, b, x, B, bidx, blow, tolerance)
    x = _polish(A, b, x, B, bidx, blow)
    pi = prior.copy()
    pi[free] = x * S
    cost, data = objective(R, z, total, pi, prior, scales, weight)
    return ConsistentFit(pi, cost, data, steps, "barrier", f"{steps} Newton steps")


def _polish(A, b, x, B, bounded, lower, inside=1e-7):
    """The barrier's x with its inactive part made exact: the links and bounded terms
    inside their sets re-solved by linear least squares with the others (those on or near
    the boundary, by ``inside``, and those the re-solve pushes out) held, kept if the cost
    does not rise. (The barrier leaves them off by about the gap over their curvature, which
    the prior's small weight makes large in the directions only it sees.)"""
    L = B.shape[0]

    def margins(v):
        K = np.einsum("ak,akij->aij", v[: 10 * L].reshape(L, 10), B)
        return np.linalg.eigvalsh(K)[:, 0] if L else np.zeros(0)

    held_links = margins(x) <= inside
    held_terms = x[bounded] - lower <= inside
    base = np.sum((A @ x - b) ** 2)
    for _ in range(L + len(bounded) + 1):
        active = np.zeros(x.size, dtype=bool)
        for a in np.flatnonzero(held_links):
            active[10 * a : 10 * a + 10] = True
        active[bounded[held_terms]] = True
        free = ~active
        if not free.any():
            return x
        y = x.copy()
        y[free] = np.linalg.lstsq(A[:, free], b - A[:, active] @ x[active], rcond=None)[0]
        out_links = margins(y) < 0
        out_terms = y[bounded] < lower
        if not (out_links.any() or out_terms.any()):
            return y if np.sum((A @ y - b) ** 2) <= base else x
        held_links |= out_links
        held_terms |= out_terms
    return x


__all__ = [
    "DEFAULT_PRIOR_WEIGHT",
    "NONNEGATIVE_TERMS",
    "ConsistentFit",
    "consistency_margin",
    "fit",
    "objective",
    "parameters_of",
    "project",
    "pseudo_inertias",
]
