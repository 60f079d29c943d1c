"""Physics identities that inverse dynamics must satisfy, on random serial chains.

Chains come from tests/random_chains.py: random home poses in SE(3), non-unit revolute,
prismatic and helical screws, boxes of random size and mass at random orientations as
inertias. Each identity is checked against something computed independently of the
recursion (finite differences, product-of-exponentials kinematics with scipy's expm).
Hypothesis runs derandomized, so that CI sees the same examples every time.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from random_chains import body_jacobian_tip, chains, joint_values, potential_energy, random_se3

import rnea
from rnea.model import lie

PROPERTY = settings(
    derandomize=True,
    max_examples=20,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
seeds = st.integers(0, 2**32 - 1)


def ID(model, q, qd, qdd, ftip=None, **kw):
    return rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=False, **kw)


def mass_matrix_and_bias(model, q, qd):
    """M(q) column by column, ID(q, qd, e_j) - ID(q, qd, 0), and h(q, qd) = ID(q, qd, 0).

    All n + 1 evaluations go through the kernel as one batch.
    """
    n = model.n
    qdd = np.vstack([np.zeros(n), np.eye(n)])
    tau = ID(model, np.tile(q, (n + 1, 1)), np.tile(qd, (n + 1, 1)), qdd)
    h = tau[0]
    return (tau[1:] - h).T, h


def five_point(f, x, step):
    """df/dx by the fourth-order central difference (error O(step^4))."""
    return (f(x - 2 * step) - 8 * f(x - step) + 8 * f(x + step) - f(x + 2 * step)) / (12 * step)


@PROPERTY
@given(chains(), seeds)
def test_tau_is_affine_in_qdd_with_a_symmetric_positive_definite_mass_matrix(chain, seed):
    model = chain.model()
    q, qd, qdd = joint_values(seed, model.n)
    M, h = mass_matrix_and_bias(model, q, qd)
    tau = ID(model, q, qd, qdd)
    # Rounding only: the differences cancel |h|, so the scale includes it.
    scale = np.abs(M).max() + np.abs(h).max()
    np.testing.assert_allclose(
        tau, M @ qdd + h, rtol=0, atol=1e-11 * scale * (1 + np.abs(qdd).sum())
    )
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-11 * scale)
    eig = np.linalg.eigvalsh((M + M.T) / 2)
    assert eig.min() > 1e-9 * eig.max(), eig
    # And M is the kinetic energy's matrix: 1/2 qd^T M qd = sum_i 1/2 V_i^T G_i V_i.
    V = rnea.newton_euler(model, q, qd, qdd, compiled=False).V
    kinetic = 0.5 * sum(V[i] @ chain.G[i] @ V[i] for i in range(model.n))
    assert abs(0.5 * qd @ M @ qd - kinetic) <= 1e-10 * scale * (1 + qd @ qd)


@PROPERTY
@given(chains(), seeds)
def test_batch_equals_row_by_row(chain, seed):
    model = chain.model()
    rows = 40
    q, qd, qdd = joint_values(seed, model.n, rows)
    ftip = np.random.default_rng(seed).standard_normal((rows, 6))
    batch = ID(model, q, qd, qdd, ftip)
    one_by_one = np.array([ID(model, q[r], qd[r], qdd[r], ftip[r]) for r in range(rows)])
    np.testing.assert_allclose(batch, one_by_one, rtol=1e-12, atol=1e-12)
    # A constant tip wrench (6,) is the same as that wrench repeated on every row.
    np.testing.assert_allclose(
        ID(model, q, qd, qdd, ftip[0]),
        ID(model, q, qd, qdd, np.tile(ftip[0], (rows, 1))),
        rtol=1e-12,
        atol=1e-12,
    )


@settings(PROPERTY, max_examples=4)
@given(chains(min_joints=6), seeds)
def test_compiled_batch_equals_interpreted_row_by_row(chain, seed):
    """The multi-threaded compiled kernel, over a batch that is split between threads."""
    model = chain.model()
    rows = 257
    q, qd, qdd = joint_values(seed, model.n, rows)
    ftip = np.random.default_rng(seed).standard_normal((rows, 6))
    batch = rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=True, threads=2)
    one_by_one = np.array([ID(model, q[r], qd[r], qdd[r], ftip[r]) for r in range(rows)])
    np.testing.assert_allclose(batch, one_by_one, rtol=1e-12, atol=1e-12)


def smooth_trajectory(seed: int, n: int):
    """q(t) = a + b sin(w t + phi) per joint, with its exact derivatives."""
    rng = np.random.default_rng(seed)
    a, phi = rng.uniform(-np.pi, np.pi, (2, n))
    b = rng.uniform(0.2, 1.0, n)
    w = rng.uniform(0.5, 2.0, n)

    def at(t):
        t = np.asarray(t, dtype=float)[..., None]
        s, c = np.sin(w * t + phi), np.cos(w * t + phi)
        return a + b * s, b * w * c, -b * w * w * s

    return at


def energy(chain, model, q, qd):
    """Kinetic (from the recursion's twists) plus potential (from independent kinematics)."""
    V = rnea.newton_euler(model, q, qd, np.zeros_like(q), compiled=False).V
    kinetic = 0.5 * sum(V[i] @ chain.G[i] @ V[i] for i in range(model.n))
    return kinetic + potential_energy(chain, q)


@PROPERTY
@given(chains(), seeds, st.floats(0.0, 5.0))
def test_power_balance_along_a_smooth_trajectory(chain, seed, t):
    """tau . qd = dE/dt with E = kinetic + potential energy and no tip wrench."""
    model = chain.model()
    at = smooth_trajectory(seed, model.n)
    q, qd, qdd = at(t)
    power = ID(model, q, qd, qdd) @ qd
    step = 1e-3
    dE = five_point(lambda s: energy(chain, model, *at(s)[:2]), t, step)
    # Error of the difference ~ step^4 |E^(5)|; E^(5) is of the size of E times the
    # frequencies (<= 2 rad/s, 5 times) and of the joint speed scale; rounding ~ eps |E|/step.
    E_scale = abs(energy(chain, model, q, qd)) + np.abs(model.G).max() * (1 + qd @ qd)
    tol = (step**4 * 2.0**5 * 50 + 1e-13 / step) * E_scale + 1e-9 * abs(power)
    assert abs(power - dE) <= tol, (power, dE, tol)


@PROPERTY
@given(chains(), seeds)
def test_gravity_torque_is_the_gradient_of_the_potential_energy(chain, seed):
    model = chain.model()
    q = joint_values(seed, model.n)[0]
    zero = np.zeros(model.n)
    tau_g = ID(model, q, zero, zero)
    step = 1e-3
    grad = np.array(
        [
            five_point(
                lambda x, j=j: potential_energy(chain, np.where(np.arange(model.n) == j, x, q)),
                q[j],
                step,
            )
            for j in range(model.n)
        ]
    )
    P_scale = (
        np.linalg.norm(chain.gravity)
        * chain.G[:, 3, 3].sum()
        * (1 + np.abs(chain.M[:, :3, 3]).max() + np.abs(chain.S).max())
    )
    tol = (step**4 * 100 + 1e-13 / step) * P_scale * model.n
    np.testing.assert_allclose(tau_g, grad, rtol=0, atol=tol)


@PROPERTY
@given(chains(), seeds, seeds)
def test_moving_the_whole_robot_and_gravity_leaves_tau_unchanged(chain, seed, xseed):
    """With X in SE(3): M_i -> X M_i, M_tip -> X M_tip, S_i -> Ad_X S_i, g -> R_X g.

    Both robots are built from YAML-like descriptions with the screws given as S in {0}, so
    the conversion to A in {i} (which must come out the same) is part of the check.
    """
    X = random_se3(np.random.default_rng(xseed), scale=3.0)
    d = chain.to_dict("S")
    moved = chain.to_dict("S")
    for i, link in enumerate(moved["links"]):
        link["M"] = (X @ chain.M[i]).tolist()
        link["S"] = (lie.adjoint(X) @ chain.S[i]).tolist()
    moved["tip"]["M"] = (X @ chain.M_tip).tolist()
    moved["gravity"] = (X[:3, :3] @ chain.gravity).tolist()
    a, b = rnea.from_dict(d), rnea.from_dict(moved)
    np.testing.assert_allclose(b.A, a.A, rtol=0, atol=1e-12 * (1 + 3 * np.abs(a.A).max()))
    q, qd, qdd = joint_values(seed, chain.n, rows=3)
    ftip = np.random.default_rng(seed).standard_normal(6)
    tau_a, tau_b = ID(a, q, qd, qdd, ftip), ID(b, q, qd, qdd, ftip)
    np.testing.assert_allclose(tau_b, tau_a, rtol=0, atol=1e-10 * (1 + np.abs(tau_a).max()))


@PROPERTY
@given(chains(), seeds)
def test_tip_wrench_adds_the_body_jacobian_transpose_times_ftip(chain, seed):
    """tau(F_tip) - tau(0) = J_b(q)^T F_tip, J_b the body Jacobian at {n+1} (product of
    exponentials, computed with scipy's expm), F_tip in {n+1}."""
    model = chain.model()
    q, qd, qdd = joint_values(seed, model.n)
    ftip = np.random.default_rng(seed + 1).standard_normal(6) * 10
    difference = ID(model, q, qd, qdd, ftip) - ID(model, q, qd, qdd)
    expected = body_jacobian_tip(chain, q).T @ ftip
    scale = np.abs(ID(model, q, qd, qdd)).max() + np.abs(expected).max()
    np.testing.assert_allclose(difference, expected, rtol=0, atol=1e-11 * scale)
    # Statics alone: with no motion and no gravity, the torques are J_b^T F_tip exactly.
    zero = np.zeros(model.n)
    np.testing.assert_allclose(
        ID(model, q, zero, zero, ftip, gravity=False),
        expected,
        rtol=0,
        atol=1e-11 * (1 + np.abs(expected).max()),
    )


def test_random_chains_cover_every_joint_kind():
    """The generator really produces the three kinds (as rnea classifies them)."""
    from random_chains import random_chain

    chain = random_chain(7, 6, ["revolute", "prismatic", "helical"] * 2)
    assert chain.model().kinds == chain.kinds
