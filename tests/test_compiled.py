"""The compiled core (rnea.kernel._core, C++ built at install) equals the Python reference.

Every "compiled equals reference" check is here. The core computes the reference's equations
(rnea/kernel/reference.py, crba.py, aba.py over spatial.py; the numpy derivatives and
regressor) in its own order of operations, so every quantity equals the reference's to 1e-13
relative in the max norm, max |core - reference| / max(1, max |reference|) over each array
(:func:`close`; the non-finite entries the same); the derivatives to 1e-12, forward dynamics
(a solve) to 10 cond(M) eps, a simulation to 1e-10. On random chains and trees of every
joint kind, fixed and floating, with and without joint terms and loads, in whole SIMD lanes
and a remainder, on one thread and several. Bit for bit are the core's own guarantees:
across instruction sets, thread counts, lane positions and batch splits, and the sin and cos
(the same polynomials on both sides). tests/test_crba_aba.py checks M(q) and forward
dynamics against n + 1 recursions, Pinocchio and inverse dynamics. The binding checks the
memory it is given; nothing is compiled, cached or loaded at run time.
"""

from __future__ import annotations

import importlib.machinery
import itertools
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea import kernel as kernel_api
from rnea.kernel import _core, core, dynamics, spatial
from rnea.kernel import reference as kernel
from rnea.kernel import regressor as reg
from rnea.kernel import terms as derived
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from floating_models import floating_tree_dict, random_base, random_pose
from random_chains import KINDS, joint_values, random_chain
from test_derivatives import rows as derivative_rows
from test_derivatives import with_terms as derivative_terms
from test_floating import states as floating_states
from test_floating import tree_case as floating_tree_case
from test_kernel import FIELDS, MODELS, rows
from test_regressor import floating_case as regressor_floating_case
from test_trees import rows as tree_rows
from test_trees import world_loads
from tree_models import random_tree

#: (seed, joints): a prismatic-only and a long chain among them; n = 1 too.
CHAINS = [(1, 1), (2, 2), (3, 3), (4, 5), (5, 6), (6, 7), (7, 9)]


def chain_model(seed: int, n: int, joint_terms: bool) -> rnea.Model:
    kinds = ["prismatic"] * n if seed == 2 else None
    ch = random_chain(seed, n, kinds)
    if not joint_terms:
        return ch.model()
    rng = np.random.default_rng(seed + 100)
    if joint_terms == "asymmetric":
        # Coulomb friction that differs by the sign of qd, an offset of either sign, and
        # one joint with the offset alone (the core's branch without tanh).
        pos, neg = rng.uniform(0, 2.0, n), rng.uniform(0, 2.0, n)
        pos[0] = neg[0] = 0.0
        return rnea.Model(
            M=ch.M,
            A=ch.A,
            G=ch.G,
            M_tip=ch.M_tip,
            gravity=ch.gravity,
            name="random",
            armature=rng.uniform(0, 0.2, n),
            viscous=rng.uniform(0, 0.5, n),
            coulomb_pos=pos,
            coulomb_neg=neg,
            offset=rng.normal(0, 1.0, n),
            coulomb_velocity=rng.uniform(0.01, 0.5, n),
        )
    return rnea.Model(
        M=ch.M,
        A=ch.A,
        G=ch.G,
        M_tip=ch.M_tip,
        gravity=ch.gravity,
        name="random",
        armature=rng.uniform(0, 0.2, n),
        viscous=rng.uniform(0, 0.5, n),
        coulomb=rng.uniform(0, 2.0, n),
        coulomb_velocity=rng.uniform(0.01, 0.5, n),
    )


def chain_rows(model, N, seed):
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-3, 3, (N, model.n)) for _ in range(3))
    return q, qd, qdd, rng.normal(0, 3, (N, 6))


#: Compiled against reference: relative, in the max norm (see :func:`close`).
REL = 1e-13


def close(a, b, tol=REL) -> bool:
    """max |a - b| / max(1, max |b|) <= tol over the finite entries, and a, b non-finite
    (NaN, +-inf) at the same entries with the same values."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        return False
    fa, fb = np.isfinite(a), np.isfinite(b)
    if not np.array_equal(fa, fb) or not np.array_equal(a[~fa], b[~fb], equal_nan=True):
        return False
    if not fa.any():
        return True
    return bool(np.abs(a[fa] - b[fb]).max() <= tol * max(1.0, np.abs(b[fb]).max()))


def solve_tolerance(model, q, qd=None):
    """Per row (N, 1): max(REL, 10 cond(M) eps), how far two correct solves of M x = b may
    differ (forward dynamics; M(q) of the rows q (N, n), with the base's coordinates)."""
    M = rnea.mass_matrix(model, q)
    cond = np.linalg.cond(M) if len(M) else np.ones(0)
    return np.maximum(REL, 10 * np.finfo(float).eps * cond)[:, None]


def close_solve(a, b, tol) -> bool:
    """:func:`close` row by row with a tolerance per row (N, 1), for solves."""
    a, b = np.asarray(a), np.asarray(b)
    if not np.array_equal(np.isfinite(a), np.isfinite(b)):
        return False
    d = np.where(np.isfinite(b), np.abs(a - b), 0.0).max(axis=1, keepdims=True)
    size = np.where(np.isfinite(b), np.abs(b), 0.0).max(axis=1, keepdims=True)
    return bool((d <= tol * np.maximum(1.0, size)).all())


#: A simulation: RK4 over a few rows, about twenty solves an interval, each within its
#: solve tolerance.
SIM = 1e-10


def both(f):
    """f(compiled) for the core (on 2 threads where f takes them) and the reference."""
    return f(True), f(False)


@pytest.mark.parametrize(("seed", "n"), CHAINS)
@pytest.mark.parametrize(
    "joint_terms", [False, True, "asymmetric"], ids=["rigid", "joint-terms", "asymmetric"]
)
def test_tau_and_dumps_are_the_reference(seed, n, joint_terms):
    model = chain_model(seed, n, joint_terms)
    q, qd, qdd, ftip = chain_rows(model, 2 * kernel.LANES + 7, seed)
    fast, ref = both(lambda c: rnea.newton_euler(model, q, qd, qdd, ftip, compiled=c, threads=2))
    for f in FIELDS:
        assert close(getattr(fast, f), getattr(ref, f)), f
    for ft in (ftip, ftip[0], None):
        a, b = both(lambda c, ft=ft: rnea.inverse_dynamics(model, q, qd, qdd, ft, compiled=c))
        assert close(a, b)
    a, b = both(lambda c: rnea.inverse_dynamics(model, q[3], qd[3], qdd[3], compiled=c))
    assert close(a, b)


@pytest.mark.parametrize(("seed", "n"), CHAINS)
@pytest.mark.parametrize(
    "joint_terms", [False, True, "asymmetric"], ids=["rigid", "joint-terms", "asymmetric"]
)
def test_derived_quantities_are_the_reference(seed, n, joint_terms):
    model = chain_model(seed, n, joint_terms)
    q, qd, qdd, ftip = chain_rows(model, kernel.LANES + 5, seed + 1)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    checks = {
        "mass_matrix": lambda c: rnea.mass_matrix(model, q, compiled=c, threads=2),
        "gravity": lambda c: rnea.gravity_torques(model, q, compiled=c),
        "gravity vector": lambda c: rnea.gravity_torques(
            model, q, gravity=[1.0, -2.0, 3.0], compiled=c
        ),
        "bias": lambda c: rnea.bias_torques(model, q, qd, compiled=c),
        "tip": lambda c: rnea.tip_torques(model, q, ftip, compiled=c),
        "tip one wrench": lambda c: rnea.tip_torques(model, q, ftip[0], compiled=c),
    }
    for name, f in checks.items():
        a, b = both(f)
        assert close(a, b), name
    solves = {
        "forward": lambda c: rnea.forward_dynamics(model, q, qd, tau, ftip, compiled=c, threads=2),
        "forward no gravity": lambda c: rnea.forward_dynamics(
            model, q, qd, tau, None, gravity=False, compiled=c
        ),
    }
    tol = solve_tolerance(model, q)
    for name, f in solves.items():
        a, b = both(f)
        assert close_solve(a, b, tol), name


@pytest.mark.parametrize("model", MODELS, ids=[m.name for m in MODELS])
def test_builtin_robots_and_general_inertias_with_dumps(model):
    """Built-in robots and a chain of COM and general inertias: every dumped quantity,
    tau, M(q), gravity and forward dynamics."""
    q, qd, qdd, ftip = rows(model, 400, seed=model.n)
    fast, ref = both(lambda c: rnea.newton_euler(model, q, qd, qdd, ftip, compiled=c))
    for f in FIELDS:
        assert close(getattr(fast, f), getattr(ref, f)), f
    tau, tau_ref = both(lambda c: rnea.inverse_dynamics(model, q, qd, qdd, ftip[0], compiled=c))
    assert close(tau, tau_ref)
    for name in ("mass_matrix", "gravity_torques"):
        f = getattr(rnea, name)
        assert close(f(model, q[:50], compiled=True), f(model, q[:50], compiled=False)), name
    a, b = both(lambda c: rnea.forward_dynamics(model, q[:50], qd[:50], tau[:50], compiled=c))
    assert close_solve(a, b, solve_tolerance(model, q[:50]))


@pytest.mark.parametrize("N", [1, 3, kernel.LANES - 1, kernel.LANES, kernel.LANES + 1, 200])
def test_any_number_of_rows_is_the_reference(N):
    """The core's rows in whole lanes, a remainder or alone equal the reference's (the
    core's own lane and batch-split bits: test_kernel.py)."""
    model = MODELS[-1]  # general and COM inertias, every joint kind
    q, qd, qdd, ftip = rows(model, N, seed=N)
    a, b = both(lambda c: rnea.newton_euler(model, q, qd, qdd, ftip, compiled=c))
    for f in FIELDS:
        assert close(getattr(a, f), getattr(b, f)), f


def test_sincos_is_within_two_ulp_and_the_same_bits_in_the_reference():
    """The kernel's own sin and cos (a polynomial that vectorises) against libm's, and the
    reference's (rnea.kernel.spatial.sincos) the core's bits: the same operations."""
    rng = np.random.default_rng(11)
    limit = spatial.SINCOS_LIMIT
    x = np.concatenate(
        [
            rng.uniform(-4, 4, 3000),
            rng.uniform(-limit, limit, 3000),
            [
                0.0,
                -0.0,
                5e-324,
                np.pi / 4,
                np.pi / 2,
                -np.pi,
                limit,
                -limit,
                np.nextafter(limit, np.inf),
                1e300,
                np.inf,
                -np.inf,
                np.nan,
            ],
        ]
    )
    ref_s, ref_c = spatial.sincos(x)
    s, c = np.empty_like(x), np.empty_like(x)
    _core._sincos(x, s, c)  # the core's sincos.hpp, LANES at a time
    assert np.array_equal(s, ref_s, equal_nan=True)
    assert np.array_equal(c, ref_c, equal_nan=True)
    finite = np.isfinite(x)
    S = np.array([math.sin(v) if f else np.nan for v, f in zip(x, finite)])
    C = np.array([math.cos(v) if f else np.nan for v, f in zip(x, finite)])
    inside = np.abs(x) <= limit
    assert (np.abs(s - S)[inside] <= 2 * np.spacing(np.abs(S[inside]))).all()
    assert (np.abs(c - C)[inside] <= 2 * np.spacing(np.abs(C[inside]))).all()
    beyond = finite & ~inside  # libm's own values there
    assert np.array_equal(s[beyond], S[beyond])
    assert np.array_equal(c[beyond], C[beyond])
    assert np.isnan(s[~finite]).all()
    assert np.isnan(c[~finite]).all()
    edge = 6000  # x = 0.0, -0.0, the smallest subnormal: exact
    assert (s[edge], c[edge], s[edge + 1], c[edge + 1]) == (0.0, 1.0, 0.0, 1.0)
    assert (s[edge + 2], c[edge + 2]) == (5e-324, 1.0)
    one = spatial.sincos(x[:5].reshape(5, 1))  # any shape, row by row the same bits
    assert np.array_equal(one[0].ravel(), ref_s[:5])


@pytest.mark.parametrize(("seed", "n"), CHAINS[:5])
@pytest.mark.parametrize(
    "joint_terms", [False, True, "asymmetric"], ids=["rigid", "joint-terms", "asymmetric"]
)
def test_simulate_is_the_reference(seed, n, joint_terms):
    model = chain_model(seed, n, joint_terms)
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.002, 0.01, 8)) - 0.002
    tau = rng.normal(0, 2, (8, n))
    q0, qd0 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    for ftip in (None, rng.normal(0, 1, (8, 6))):
        a, b = both(
            lambda c, ftip=ftip: rnea.simulate(
                model, t, tau, q0, qd0, dt=0.003, ftip=ftip, compiled=c
            )
        )
        for f in ("q", "qd", "qdd"):
            assert close(getattr(a, f), getattr(b, f), SIM), f


@pytest.mark.parametrize(("seed", "n"), [(51, 3), (52, 7), (53, 13)])
def test_compiled_is_the_reference_on_trees(seed, n):
    tree = random_tree(seed, n)
    d = tree.to_dict()
    rng = np.random.default_rng(seed)
    for i in range(0, n, 3):  # a frame off the centre of mass: the full 6x6 product
        T = np.eye(4)
        T[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        Ad = lie.adjoint(T)
        d["links"][i]["G"] = (Ad.T @ np.array(d["links"][i]["G"]) @ Ad).tolist()
        d["links"][i]["armature"] = 0.05
        d["links"][i]["viscous"] = 0.2
        d["links"][i]["coulomb"] = 0.5
    model = rnea.from_dict(d)
    N = 2 * kernel.LANES + 7
    q, qd, qdd = tree_rows(n, N, seed + 1)
    ftip = rng.normal(0, 3, (N, 6))
    fext = world_loads(rng, N, n)

    for ft, fe in ((ftip, None), (ftip, fext), (ftip[0], fext[0]), (None, fext)):
        a, b = both(
            lambda c, ft=ft, fe=fe: rnea.newton_euler(
                model, q, qd, qdd, ft, fext=fe, compiled=c, threads=2
            )
        )
        for f in FIELDS:
            assert close(getattr(a, f), getattr(b, f)), f
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, fext=fext)
    checks = {
        "mass": lambda c: rnea.mass_matrix(model, q[:20], compiled=c, threads=2),
        "gravity": lambda c: rnea.gravity_torques(model, q, compiled=c),
        "bias": lambda c: rnea.bias_torques(model, q, qd, compiled=c),
        "tip": lambda c: rnea.tip_torques(model, q, ftip, compiled=c),
    }
    for name, f in checks.items():
        a, b = both(f)
        assert close(a, b), name
    a, b = both(
        lambda c: rnea.forward_dynamics(
            model, q[:30], qd[:30], tau[:30], ftip[:30], fext=fext[:30], compiled=c
        )
    )
    assert close_solve(a, b, solve_tolerance(model, q[:30]))
    a, b = both(
        lambda c: rnea.forward_dynamics(model, q[:9], qd[:9], tau[:9], fext=fext[0], compiled=c)
    )
    assert close_solve(a, b, solve_tolerance(model, q[:9]))
    t = np.cumsum(rng.uniform(0.002, 0.01, 6)) - 0.002
    tau_s = rng.normal(0, 2, (6, n))
    for fe in (None, fext[:6], fext[0]):
        a, b = both(
            lambda c, fe=fe: rnea.simulate(
                model, t, tau_s, q[0], qd[0], dt=0.003, ftip=ftip[:6], fext=fe, compiled=c
            )
        )
        for f in ("q", "qd", "qdd"):
            assert close(getattr(a, f), getattr(b, f), SIM), f


@pytest.mark.parametrize(("seed", "n"), [(21, 1), (22, 6), (23, 13)])
def test_compiled_is_the_reference_with_a_floating_base(seed, n):
    _, _, model, _, _ = floating_tree_case(seed, n)
    d = model.to_dict()
    rng = np.random.default_rng(seed)
    for i in range(0, n, 3):  # frames off the centre of mass: the full 6x6 product
        T = np.eye(4)
        T[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        Ad = lie.adjoint(T)
        d["links"][i]["G"] = (Ad.T @ np.array(d["links"][i]["G"]) @ Ad).tolist()
        d["links"][i]["armature"] = 0.05
    model = rnea.from_dict(d)
    N = 2 * kernel.LANES + 7
    bs, q, qd, qdd = floating_states(n, N, seed)
    ftip = rng.normal(0, 3, (N, 6))
    fext = rng.normal(0, 5, (N, n + 1, 6))
    for ft, fe in ((ftip, None), (ftip, fext), (ftip[0], fext[0]), (None, fext)):
        a, b = (
            rnea.newton_euler(model, q, qd, qdd, ft, base=bs, fext=fe, compiled=c, threads=2)
            for c in (True, False)
        )
        for f in FIELDS:
            assert close(getattr(a, f), getattr(b, f)), f
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, base=bs, fext=fext)
    pose_twist = rnea.BaseState(bs.pose[:30], bs.twist[:30])
    checks = {
        "mass": lambda c: rnea.mass_matrix(model, q[:20], compiled=c, threads=2),
        "gravity": lambda c: rnea.gravity_torques(model, q, base=bs, compiled=c),
        "bias": lambda c: rnea.bias_torques(model, q, qd, base=bs, compiled=c),
        "tip": lambda c: rnea.tip_torques(model, q, ftip, compiled=c),
    }
    for name, f in checks.items():
        assert close(f(True), f(False)), name
    a, b = (
        rnea.forward_dynamics(
            model,
            q[:30],
            qd[:30],
            tau[:30],
            ftip[:30],
            base=pose_twist,
            fext=fext[:30],
            compiled=c,
            threads=2,
        )
        for c in (True, False)
    )
    assert close_solve(a, b, solve_tolerance(model, q[:30]))


@pytest.mark.parametrize("floating", [False, True])
def test_derivatives_are_the_reference(floating):
    """id_derivatives: the numpy propagation of rnea/kernel/derivatives.py, to 1e-12."""
    tree = random_tree(5, 7)
    model = (
        rnea.from_dict(floating_tree_dict(tree, random_base(5)))
        if floating
        else derivative_terms(tree.model(), 5)
    )
    n, N = model.n, 9
    rng = np.random.default_rng(10)
    q, qd, qdd = derivative_rows(n, N, 11)
    kw = {"ftip": rng.normal(0, 2, 6), "fext": rng.normal(0, 2, (N, n + floating, 6))}
    if floating:
        kw["base"] = rnea.BaseState(
            random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 1, (N, 6))
        )
    a = rnea.id_derivatives(model, q, qd, qdd, **kw)
    b = rnea.id_derivatives(model, q, qd, qdd, compiled=False, **kw)
    assert all(close(x, y, 1e-12) for x, y in zip(a, b))


@pytest.mark.parametrize("seed", range(3))
def test_regressor_is_the_reference(seed):
    """Y: the numpy columns of rnea/kernel/regressor.py, to 1e-13 of Y's largest."""
    tree = random_tree(60 + seed, 4 + seed)
    model = tree.model()
    q, qd, qdd = joint_values(seed, model.n, 70)
    Yc = reg.regressor(model, q, qd, qdd, friction=True, threads=2)
    Yp = reg.regressor(model, q, qd, qdd, friction=True, compiled=False)
    np.testing.assert_allclose(Yc, Yp, rtol=0, atol=1e-13 * np.abs(Yp).max())
    _, _, fm, bs, q, qd, qdd = regressor_floating_case(seed, 3, 5)
    np.testing.assert_allclose(
        reg.regressor(fm, q, qd, qdd, base=bs),
        reg.regressor(fm, q, qd, qdd, base=bs, compiled=False),
        rtol=0,
        atol=1e-12,
    )
    z = np.zeros((0, model.n))
    assert reg.regressor(model, z, z, z).shape == (0, model.n, 10 * model.n)


def simulate_both(model, t, tau, q0, dt):
    out = []
    for compiled in (True, False):
        n = model.n
        q, qd, qdd, status, row, time = derived.simulate_block(
            model, t, tau, np.zeros((1, 6)), q0, np.zeros(n), dt, model.vdot0, compiled
        )
        out.append((status, row, time, q[:row], qd[:row], qdd[:row]))
    return out


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the reference diverging
def test_simulate_failures_are_the_reference_ones():
    """Status 1 (M not positive definite) and 2 (the state diverged): the same status, row
    and time, and the states up to there."""
    ch = random_chain(3, 3)
    G = ch.G.copy()
    G[-1] = 0.0  # the last joint moves nothing: M[n-1, n-1] = 0
    singular = rnea.Model(M=ch.M, A=ch.A, G=G, M_tip=ch.M_tip, gravity=ch.gravity)
    t = np.linspace(0.0, 0.1, 6)
    fast, ref = simulate_both(singular, t, np.zeros((6, 3)), np.zeros(3), 0.01)
    assert fast[0] == ref[0] == 1
    diverging = ch.model()
    tau = np.full((6, 3), 1e300)
    fast2, ref2 = simulate_both(diverging, t, tau, np.zeros(3), 0.05)
    assert fast2[0] == ref2[0] == 2
    for a, b in ((fast, ref), (fast2, ref2)):
        assert a[:3] == b[:3]
        for x, y in zip(a[3:], b[3:]):
            assert close(x, y, SIM)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the reference's numpy scalars
def test_non_finite_inputs_give_the_reference():
    """NaN and infinite joint values, and angles beyond the polynomial sin/cos range."""
    model = MODELS[-1]
    q, qd, qdd, ftip = rows(model, 70, seed=3)
    q[1, 0], q[2, 1], qd[3, 2], qdd[4, 0] = np.nan, np.inf, -np.inf, np.nan
    q[5] = 3e5
    q[6] = -1e20
    a, b = both(lambda c: rnea.newton_euler(model, q, qd, qdd, ftip, compiled=c))
    for f in FIELDS:
        assert close(getattr(a, f), getattr(b, f)), f
    a, b = both(lambda c: kernel_api.forward_rows(model, q, qd, qdd, ftip, True, 1, c))
    assert close(a[1], b[1])  # ok
    assert close(a[2], b[2])  # q
    good = np.isfinite(q).all(axis=1)
    assert close_solve(a[0], b[0], np.ones((len(q), 1)))  # the failed rows: the same NaN
    assert close_solve(a[0][good], b[0][good], solve_tolerance(model, q[good]))


def test_more_joints_than_lanes_and_than_the_com_mask():
    """A chain of LANES + 6 joints: M(q) takes its columns LANES at a time and the links
    past the 62nd take the full inertia product."""
    model = random_chain(5, kernel.LANES + 6).model()
    q, qd, qdd, ftip = chain_rows(model, 3, 5)
    for f in (
        lambda c: rnea.mass_matrix(model, q, compiled=c),
        lambda c: rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=c),
    ):
        a, b = both(f)
        assert close(a, b)


def test_threads_change_no_bit():
    model = chain_model(6, 7, True)
    q, qd, qdd, ftip = chain_rows(model, 2 * 4096 + 33, 6)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    for f in (
        lambda th: rnea.newton_euler(model, q, qd, qdd, ftip, threads=th).F,
        lambda th: rnea.mass_matrix(model, q[:500], threads=th),
        lambda th: rnea.forward_dynamics(
            model, q[:500], qd[:500], tau[:500], ftip[:500], threads=th
        ),
    ):
        one = f(1)
        for th in (2, 3, 16):
            assert np.array_equal(f(th), one)


def test_the_binding_refuses_memory_it_does_not_understand():
    model = rnea.load_robot("ur5")
    consts = model.kernel_constants
    q, qd, qdd, ftip = rows(model, 10)
    tau = np.empty((10, 6))
    dump = [np.empty((6, m, 10)) for m in (12, 6, 6, 6)]
    ok = [q, qd, qdd, model.vdot0, ftip, None, tau, *dump, True, 1]
    core.newton_euler(consts, *ok[:-1], 1)

    def refused(index, value, match):
        args = list(ok)
        args[index] = value
        with pytest.raises(ValueError, match=match):
            core.newton_euler(consts, *args[:-1], args[-1])

    refused(0, np.asfortranarray(q), "q must be a C-contiguous float64 array of shape")
    refused(1, qd[:, ::2], "qd must be")
    refused(2, qdd.astype(np.float32), "qdd must be a C-contiguous float64")
    refused(6, np.empty((9, 6)), r"tau must be .* shape \(10, 6\), got shape \(9, 6\)")
    refused(7, np.empty((6, 12, 9)), "T must be")
    refused(4, np.empty((3, 6)), "ftip must have shape")
    refused(5, np.empty((3, 6, 6)), "fext must have shape")
    refused(5, np.empty((10, 5, 6)), r"fext must be .* shape \(\*, 6, 6\)")
    bad_parent = (*consts[:5], np.array([-1, 0, 2, 2, 3, 4], dtype=np.int32), consts[6])
    with pytest.raises(ValueError, match="parent"):
        core.newton_euler(bad_parent, *ok[:-1], 1)
    with pytest.raises(ValueError, match="tip must be a link"):
        core.newton_euler((*consts[:6], 6), *ok[:-1], 1)
    ro = np.empty((10, 6))
    ro.flags.writeable = False
    with pytest.raises((ValueError, TypeError)):  # a read-only output
        core.newton_euler(consts, q, qd, qdd, model.vdot0, ftip, None, ro, *dump, True, 1)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        core.newton_euler(consts, *ok[:-1], 0)
    with pytest.raises(ValueError, match="Mq must be"):
        core.mass_matrix(consts, q, model.armature, np.empty((10, 6, 5)), 1)
    with pytest.raises(ValueError, match="ok must be"):
        core.forward_dynamics(
            consts,
            q,
            qd,
            qdd,
            model.vdot0,
            ftip,
            None,
            model.armature,
            model.viscous,
            model.coulomb,
            model.coulomb_velocity,
            np.empty((10, 6)),
            np.ones(10, dtype=np.int64),
            1,
        )
    # No dump: the dump arrays are not looked at.
    stub = np.empty((1, 1, 1))
    core.newton_euler(
        consts, q, qd, qdd, model.vdot0, ftip, None, tau, stub, stub, stub, stub, False, 1
    )
    # Read-only inputs (views of a parsed file) are taken as they are.
    q.flags.writeable = False
    core.newton_euler(consts, *ok[:-1], 1)


def test_every_instruction_set_gives_the_same_bits():
    """The drivers built for AVX-512F, AVX2 and the baseline (those this CPU runs) give the
    same bits, every quantity, and the reference's numbers."""
    model = chain_model(6, 7, True)
    q, qd, qdd, ftip = chain_rows(model, 2 * kernel.LANES + 3, 9)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=False)
    t = np.linspace(0.0, 0.03, 4)

    def everything(compiled):
        ne = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=compiled)
        sim = rnea.simulate(model, t, tau[:4], q[0], qd[0], dt=0.004, compiled=compiled)
        return [getattr(ne, f) for f in FIELDS] + [
            rnea.mass_matrix(model, q, compiled=compiled),
            rnea.forward_dynamics(model, q, qd, tau, ftip, compiled=compiled),
            sim.q,
            sim.qd,
            sim.qdd,
        ]

    ref = everything(False)
    chosen = _core.isa()
    assert chosen == _core.isas()[-1]  # the best one the CPU runs
    first = None
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            assert _core.isa() == isa
            got = everything(True)
            first = got if first is None else first
            for a, b, r in zip(got, first, ref):
                assert np.array_equal(a, b), isa
                assert close(a, r, SIM), isa
    finally:
        _core._use_isa(chosen)
    assert not _core._use_isa("no-such-isa")


def test_the_core_is_an_extension_built_at_install():
    """An extension module next to the package, dispatched to an ISA of this CPU; nothing
    is left of numba or of a run-time build."""
    assert any(_core.__file__.endswith(s) for s in importlib.machinery.EXTENSION_SUFFIXES)
    assert core.isa() in ("avx512f", "avx2", "default")
    assert core.isa() in _core.isas()
    assert core.LANES == kernel.LANES
    assert not hasattr(dynamics, "warm_up")
    assert not hasattr(dynamics, "kernel_for")
    for gone in ("native", "textio"):
        with pytest.raises(ImportError):
            __import__(f"rnea.{gone}")
    assert "numba" not in sys.modules


def test_every_joint_kind_is_covered():
    kinds = {
        k
        for seed, n in CHAINS
        for k in random_chain(seed, n, ["prismatic"] * n if seed == 2 else None).kinds
    }
    assert kinds == set(KINDS)


def _permuted_chain(seed: int, n: int) -> rnea.Model:
    """A chain of revolute joints about axes of their links' frames whose home rotations
    are signed permutations (each entry of T_{i,p}'s rotation +-sin, +-cos or a constant:
    the core's rotation forms, the cosines on either diagonal), every third axis through
    its link's origin."""
    rng = np.random.default_rng(seed)
    ch = random_chain(seed, n, ["revolute"] * n)
    perms = [
        np.eye(3)[list(p)] * np.array(s)[:, None]
        for p in itertools.permutations(range(3))
        for s in itertools.product((1.0, -1.0), repeat=3)
    ]
    perms = [R for R in perms if np.linalg.det(R) > 0]
    M, A = ch.M.copy(), np.zeros((n, 6))
    for i in range(n):
        M[i, :3, :3] = perms[rng.integers(len(perms))]
        A[i, rng.integers(3)] = rng.choice((1.0, -1.0))
        A[i, 3:] = 0.0 if i % 3 == 0 else np.cross(rng.normal(0, 0.3, 3), A[i, :3])
    return rnea.Model(M=M, A=A, G=ch.G, M_tip=ch.M_tip, gravity=ch.gravity, name="permuted")


def _rotation_forms(model) -> set:
    """The cosines' places in the rotations of T_{i,p}: "diagonal" or "anti" per joint whose
    rotation block (rows and columns but the axis's) is +-cos on one diagonal and +-sin on
    the other, from the kernel constants (C1 the sine's, C2 the cosine's coefficients)."""
    C = model.kernel_constants.C.reshape(model.n, 4, 3, 4)
    forms = set()
    for j in range(model.n):
        s, c = C[j, 1, :, :3], C[j, 2, :, :3]
        block = np.abs(s) + np.abs(c) > 0
        if block.sum() != 4:
            continue
        rows, cols = np.flatnonzero(block.any(1)), np.flatnonzero(block.any(0))
        cos = np.abs(c[np.ix_(rows, cols)]) == 1.0
        forms.add("diagonal" if cos[0, 0] and cos[1, 1] else "anti" if cos[0, 1] else "?")
    return forms


def test_signed_permutation_frames_are_the_reference_on_every_instruction_set():
    """Rotations whose entries are +-sin, +-cos or constants (the core builds them without
    the products by 0 and 1): the reference's numbers, the same bits on every set."""
    chosen = _core.isa()
    try:
        for seed in (3, 4):
            model = _permuted_chain(seed, 8)
            assert _rotation_forms(model) == {"diagonal", "anti"}
            q, qd, qdd, ftip = chain_rows(model, 2 * kernel.LANES + 5, seed)
            ref = rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=False)
            first = None
            for isa in _core.isas():
                assert _core._use_isa(isa)
                got = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
                assert close(got, ref), isa
                first = got if first is None else first
                assert np.array_equal(got, first), isa
    finally:
        _core._use_isa(chosen)


# Frame kinematics: the core's entry against rnea.kernel.kinematics' numpy equations on the
# reference recursion (compiled=False).


def _framed(model, seed):
    """``model`` with a frame at a random pose on every link and on the base."""
    rng = np.random.default_rng(seed)
    d = model.to_dict()
    frames = []
    for k, parent in enumerate(["base", *(link["name"] for link in d["links"])]):
        M = lie.exp_se3(rng.normal(0, 1, 6))
        frames.append({"name": f"f{k}", "parent": parent, "M": M.tolist()})
    d["frames"] = frames
    return rnea.from_dict(d)


def _kinematics_cases():
    """(model, q, qd, qdd, base): a chain of every joint kind, a tree with links off their
    centres of mass, a floating tree, a chain with mimic joints, a ball joint on a floating
    base; rows in whole lanes and a remainder."""
    N = 2 * kernel.LANES + 7
    out = []
    chain = _framed(chain_model(6, 7, False), 1)
    out.append((chain, *chain_rows(chain, N, 2)[:3], None))
    tree = random_tree(52, 7).to_dict()
    rng = np.random.default_rng(3)
    for i in range(0, 7, 2):
        Ad = lie.adjoint(lie.exp_se3(rng.normal(0, 0.3, 6)))
        tree["links"][i]["G"] = (Ad.T @ np.array(tree["links"][i]["G"]) @ Ad).tolist()
    tree = _framed(rnea.from_dict(tree), 4)
    out.append((tree, *tree_rows(7, N, 5), None))
    _, _, floating, _, _ = floating_tree_case(23, 6)
    floating = _framed(floating, 6)
    bs, q, qd, qdd = floating_states(6, N, 7)
    out.append((floating, q, qd, qdd, bs))
    d = random_chain(8, 5, ("revolute", "revolute", "prismatic", "helical", "revolute")).to_dict()
    for i, link in enumerate(d["links"]):
        link["joint"] = f"j{i}"
    d["links"][3]["mimic"] = {"joint": "j0", "multiplier": -0.7, "offset": 0.3}
    d["links"][1]["mimic"] = {"joint": "j3", "multiplier": 1.5, "offset": -0.2}
    mimic = _framed(rnea.from_dict(d), 8)
    nv = mimic.coordinates.nv
    q, qd, qdd = (np.random.default_rng(9).uniform(-2, 2, (N, nv)) for _ in range(3))
    out.append((mimic, q, qd, qdd, None))
    # A ball joint between two hinges on a floating base: q (N, 6) (hinge, quaternion,
    # hinge), v (N, 5) (hinge, angular velocity, hinge).
    eye = np.eye(4).tolist()
    ball = {
        "name": "ball-arm", "base": "floating",
        "base_link": {"mass": 3.0, "inertia": [0.2, 0.3, 0.4], "com": [0.1, 0, 0]},
        "links": [
            {"name": "l1", "joint": "j1", "M": eye, "A": [0, 0, 1, 0, 0, 0], "mass": 1.0,
             "inertia": [0.1, 0.2, 0.3]},
            {"name": "l2", "joint": "sh", "type": "ball", "center": [0.05, 0, -0.2],
             "M": [[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1]], "mass": 2.0,
             "inertia": [0.1, 0.2, 0.3]},
            {"name": "l3", "joint": "j3",
             "M": [[1, 0, 0, 0.3], [0, 1, 0, 0], [0, 0, 1, 0.7], [0, 0, 0, 1]],
             "A": [0, 1, 0, 0, 0, 0.2], "mass": 1.0, "inertia": [0.1, 0.2, 0.3]},
        ],
    }  # fmt: skip
    ball = _framed(rnea.from_dict(ball), 10)
    rng = np.random.default_rng(11)
    quat = rng.normal(0, 1, (N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    q = np.c_[rng.uniform(-2, 2, N), quat, rng.uniform(-2, 2, N)]
    qd, qdd = (rng.uniform(-2, 2, (N, 5)) for _ in range(2))
    bs, _, _, _ = floating_states(0, N, 12)
    out.append((ball, q, qd, qdd, bs))
    return out


def _kinematics_everything(model, q, qd, qdd, base, compiled, threads=2):
    from rnea.kernel import kinematics as kin

    frames = kin.frame_names(model)
    common = {"base": base, "compiled": compiled, "threads": threads}
    got = [
        kin.frame_placements(model, q, frames, **common),
        kin.frame_poses(model, q, frames, **common),
        kin.center_of_mass(model, q, qd, **common).c,
        kin.center_of_mass(model, q, qd, **common).cdot,
        kin.center_of_mass(model, q, **common).c,
        kin.centroidal_momentum(model, q, qd, **common),
        kin.centroidal_map(model, q, **common),
    ]
    for ref in kin.REFERENCES:
        got += [
            kin.frame_jacobians(model, q, frames, ref, **common),
            kin.frame_velocities(model, q, qd, frames, ref, **common),
            kin.frame_accelerations(model, q, qd, qdd, frames, ref, **common),
        ]
    return got


@pytest.mark.parametrize("case", range(5), ids=["chain", "tree", "floating", "mimic", "ball"])
def test_frame_kinematics_are_the_reference(case):
    model, q, qd, qdd, base = _kinematics_cases()[case]
    ref = _kinematics_everything(model, q, qd, qdd, base, False)
    got = _kinematics_everything(model, q, qd, qdd, base, True)
    for k, (a, b) in enumerate(zip(got, ref)):
        assert close(a, b), k
    one = _kinematics_everything(model, q, qd, qdd, base, True, threads=1)
    assert all(np.array_equal(a, b) for a, b in zip(one, got))  # threads change no bit
    # One row as the rows' first.
    from rnea.kernel import kinematics as kin

    b0 = None if base is None else rnea.BaseState(base.pose[0], base.twist[0], base.dtwist[0])
    J = kin.frame_jacobians(model, q[0], kin.frame_names(model)[0], "local", base=b0)
    assert np.array_equal(J, got[7][0, 0])


def test_frame_kinematics_are_the_same_bits_on_every_instruction_set():
    model, q, qd, qdd, base = _kinematics_cases()[2]
    chosen = _core.isa()
    first = None
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            got = _kinematics_everything(model, q, qd, qdd, base, True)
            first = got if first is None else first
            assert all(np.array_equal(a, b) for a, b in zip(got, first)), isa
    finally:
        _core._use_isa(chosen)


def test_the_kinematics_binding_refuses_what_it_does_not_understand():
    model = rnea.load_robot("ur5")
    cm = core.model(model)
    q = np.zeros((4, 6))
    slots, M = np.array([6], dtype=np.int32), np.eye(4)[:3].reshape(1, 12).copy()
    cm.kinematics(q, slots=slots, M=M, T=np.empty((4, 1, 4, 4)))
    with pytest.raises(ValueError, match=r"slots must be slots 0\.\.n"):
        cm.kinematics(q, slots=np.array([7], dtype=np.int32), M=M)
    with pytest.raises(ValueError, match="slots must be a C-contiguous int32"):
        cm.kinematics(q, slots=slots.astype(np.int64), M=M)
    with pytest.raises(ValueError, match=r"J must be .* shape \(4, 1, 6, 6\)"):
        cm.kinematics(q, slots=slots, M=M, J=np.empty((4, 1, 6, 7)))
    with pytest.raises(ValueError, match="reference must be 0, 1 or 2"):
        cm.kinematics(q, slots=slots, M=M, reference=3)
    with pytest.raises(ValueError, match="need bodies with mass"):
        cm.kinematics(q, com=np.empty((4, 3)))
    with pytest.raises(ValueError, match="fixed base takes no pose"):
        cm.kinematics(q, pose=np.zeros((4, 7)))
    with pytest.raises(ValueError, match="threads must be at least 1"):
        cm.kinematics(q, threads=0)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the reference's numpy on NaN
def test_frame_kinematics_of_non_finite_rows_are_the_reference():
    model, q, qd, qdd, base = _kinematics_cases()[1]
    q = q.copy()
    q[3, 2], q[5, 0] = np.nan, np.inf
    ref = _kinematics_everything(model, q, qd, qdd, base, False)
    got = _kinematics_everything(model, q, qd, qdd, base, True)
    assert not np.isfinite(got[1]).all()  # the poses (as quaternions) of those rows
    for k, (a, b) in enumerate(zip(got, ref)):
        assert close(a, b), k
