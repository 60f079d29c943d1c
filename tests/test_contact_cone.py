"""The exact friction cone of rnea.kernel.contact_qp.solve: no returned point force leaves
|f_t| <= mu f_n (a property test over random feet, frames, friction and demands, feasible
or not), a quadruped's stance rows as the benchmark draws them stay inside it (the
four-sided pyramid let them reach sqrt(2) mu f_n), and the solver's other path (weights
that differ within a foot's columns) against an SOCP."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rnea.kernel import contact_qp as qp

FEET = np.array([[0.3, 0.2, -0.45], [0.3, -0.2, -0.45], [-0.3, 0.2, -0.45], [-0.3, -0.2, -0.45]])


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rotations(rng, shape, angle):
    """Random rotations up to ``angle`` rad (Rodrigues' formula)."""
    a = rng.normal(size=(*shape, 3))
    a *= rng.uniform(0, angle, shape)[..., None] / np.linalg.norm(a, axis=-1, keepdims=True)
    out = np.empty((*shape, 3, 3))
    for idx in np.ndindex(*shape):
        th = np.linalg.norm(a[idx])
        K = skew(a[idx] / th) if th > 0 else np.zeros((3, 3))
        out[idx] = np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K
    return out


def stance(N, rng, feet, mu, disturb, angle=0.3):
    """A (N, 6, 3k), b (N, 6), R (N, k, 3, 3): k point feet near ``feet`` under the base,
    b from forces inside the exact cones plus a disturbance of that size."""
    k = len(feet)
    R = rotations(rng, (N, k), angle)
    r = feet + rng.normal(scale=0.03, size=(N, k, 3))
    A = np.zeros((N, 6, 3 * k))
    for n in range(N):
        for c in range(k):
            A[n, :3, 3 * c : 3 * c + 3] = skew(r[n, c])
            A[n, 3:, 3 * c : 3 * c + 3] = np.eye(3)
    fn = rng.uniform(0, 150, (N, k))
    ang = rng.uniform(0, 2 * np.pi, (N, k))
    ft = mu * fn * np.sqrt(rng.uniform(0, 1, (N, k)))
    local = np.stack([ft * np.cos(ang), ft * np.sin(ang), fn], -1)
    x = np.einsum("ncij,ncj->nci", R, local).reshape(N, 3 * k)
    b = np.einsum("nij,nj->ni", A, x) + disturb * rng.normal(size=(N, 6))
    return A, b, R


def gaps(x, R, mu):
    """(N, k) |f_t| - mu f_n of each point force, over the force's own size (0 for a zero
    force)."""
    f = np.einsum("ncji,ncj->nci", R, x.reshape(len(x), -1, 3))
    size = np.linalg.norm(f, axis=-1)
    g = np.hypot(f[..., 0], f[..., 1]) - mu * f[..., 2]
    return np.where(size > 0, g / np.where(size > 0, size, 1.0), 0.0)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    k=st.integers(1, 4),
    mu=st.floats(0.0, 1.5),
    disturb=st.sampled_from([0.0, 5.0, 50.0]),
    angle=st.floats(0.0, 1.2),
)
def test_no_point_force_leaves_the_exact_cone(seed, k, mu, disturb, angle):
    rng = np.random.default_rng(seed)
    A, b, R = stance(24, rng, FEET[:k], mu, disturb, angle)
    active = rng.uniform(size=(24, k)) < 0.85
    res = qp.solve(A, b, [("point", mu, None)] * k, active=active, rotations=R)
    assert np.isfinite(res.x).all()
    assert gaps(res.x, R, mu).max() <= 1e-12
    f = np.einsum("ncji,ncj->nci", R, res.x.reshape(24, k, 3))
    assert (f[..., 2] >= -1e-12 * np.abs(res.x).max(initial=1.0)).all()
    # ok rows meet the base's equations; the others are flagged, never silently wrong
    r = np.linalg.norm(res.residual, axis=1)
    assert (r[res.ok] <= 1e-9 * np.linalg.norm(b[res.ok], axis=1)).all()
    np.testing.assert_allclose(
        res.residual, b - np.einsum("nij,nj->ni", A, res.x), atol=1e-9 * np.abs(b).max()
    )


def test_stance_rows_stay_inside_the_exact_cone():
    """The benchmark's kind of rows (four feet, mu 0.7, a tenth disturbed): every force
    inside |f_t| <= mu f_n to rounding where the pyramid let diagonal forces through."""
    rng = np.random.default_rng(7)
    A, b, R = stance(3000, rng, FEET, 0.7, 0.0)
    off = rng.uniform(size=3000) < 0.1
    b[off] += rng.normal(scale=20.0, size=(off.sum(), 6))
    res = qp.solve(A, b, [("point", 0.7, None)] * 4, rotations=R)
    g = gaps(res.x, R, 0.7)
    assert g.max() <= 1e-12
    assert (g > -1e-9).any(axis=1).mean() > 0.2  # many rows have a foot on the boundary
    assert res.ok[~off].all()  # forces drawn inside the cones are always explained


def test_weights_within_a_foot_against_an_socp():
    """Weights that differ within a foot's three columns (the cone is then not the same in
    the weighted variables): the outer-approximation path, against cvxpy with Clarabel."""
    cp = pytest.importorskip("cvxpy")
    rng = np.random.default_rng(8)
    A, b, R = stance(15, rng, FEET, 0.6, 0.0, angle=0.5)
    w = np.ones(12)
    w[0] = 4.0
    w[7] = 0.5
    res = qp.solve(A, b, [("point", 0.6, None)] * 4, weights=w, rotations=R)
    assert res.ok.all()
    # the outer approximation's tolerance: 1e-9 of the row's |x|
    f = np.einsum("ncji,ncj->nci", R, res.x.reshape(len(A), 4, 3))
    gap = np.hypot(f[..., 0], f[..., 1]) - 0.6 * f[..., 2]
    assert (gap <= 1e-9 * np.linalg.norm(res.x, axis=1)[:, None]).all()
    for n in range(len(A)):
        x = cp.Variable(12)
        cons = [A[n] @ x == b[n]]
        for c in range(4):
            fl = R[n, c].T @ x[3 * c : 3 * c + 3]
            cons.append(cp.SOC(0.6 * fl[2], fl[:2]))
        cp.Problem(cp.Minimize(cp.sum(cp.multiply(w, cp.square(x)))), cons).solve(
            solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-11
        )
        ref = x.value
        assert abs(w @ res.x[n] ** 2 - w @ ref**2) <= 1e-6 * (w @ ref**2)
        assert np.abs(res.x[n] - ref).max() <= 1e-5 * np.abs(ref).max()


def test_no_friction_is_the_normal_only():
    """mu = 0: the cone is the normal's ray; a force with a tangential part is flagged and
    its least residual is its normal part."""
    A = np.vstack([np.zeros((3, 3)), np.eye(3)])[None].repeat(2, 0)
    R = np.broadcast_to(np.eye(3), (2, 1, 3, 3))
    b = np.array([[0, 0, 0, 0, 0, 40.0], [0, 0, 0, 3.0, -4.0, 40.0]])
    res = qp.solve(A, b, [("point", 0.0, None)], rotations=R)
    assert res.ok.tolist() == [True, False]
    np.testing.assert_allclose(res.x, [[0, 0, 40.0], [0, 0, 40.0]], atol=1e-7)
