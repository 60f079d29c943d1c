"""The compiled core (rnea._core, C++ built at install) against the Python reference kernel.

The core ports rnea/kernel.py operation for operation (no fused multiply-adds, the same sin
and cos, libm's tanh), so every quantity must come out with the reference's bits, on random
chains of every joint kind, with and without joint terms, in whole SIMD lanes and a
remainder, on one thread and several. M(q), forward dynamics and simulate are the CRBA and
the ABA on both sides (rnea/kernel/crba.py, aba.py; _core/algorithms.hpp), bit for bit too;
tests/test_crba_aba.py checks them against n + 1 recursions, Pinocchio and inverse
dynamics. The binding checks the memory it is given; nothing is compiled, cached or loaded
at run time.
"""

from __future__ import annotations

import importlib.machinery
import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea import kernel as kernel_api
from rnea.kernel import _core, core, dynamics
from rnea.kernel import reference as kernel
from rnea.kernel import terms as derived

sys.path.insert(0, str(Path(__file__).parent))
from random_chains import KINDS, random_chain
from test_kernel import FIELDS, MODELS, rows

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


def both(f):
    """f(compiled) for the core (on 2 threads where f takes them) and the reference."""
    return f(True), f(False)


@pytest.mark.parametrize(("seed", "n"), CHAINS)
@pytest.mark.parametrize(
    "joint_terms", [False, True, "asymmetric"], ids=["rigid", "joint-terms", "asymmetric"]
)
def test_tau_and_dumps_are_the_reference_bits(seed, n, joint_terms):
    model = chain_model(seed, n, joint_terms)
    q, qd, qdd, ftip = chain_rows(model, 2 * kernel.LANES + 7, seed)
    fast, ref = both(lambda c: rnea.newton_euler(model, q, qd, qdd, ftip, compiled=c, threads=2))
    for f in FIELDS:
        assert np.array_equal(getattr(fast, f), getattr(ref, f)), f
    for ft in (ftip, ftip[0], None):
        a, b = both(lambda c, ft=ft: rnea.inverse_dynamics(model, q, qd, qdd, ft, compiled=c))
        assert np.array_equal(a, b)
    a, b = both(lambda c: rnea.inverse_dynamics(model, q[3], qd[3], qdd[3], compiled=c))
    assert np.array_equal(a, b)


@pytest.mark.parametrize(("seed", "n"), CHAINS)
@pytest.mark.parametrize(
    "joint_terms", [False, True, "asymmetric"], ids=["rigid", "joint-terms", "asymmetric"]
)
def test_derived_quantities_are_the_reference_bits(seed, n, joint_terms):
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
        "forward": lambda c: rnea.forward_dynamics(model, q, qd, tau, ftip, compiled=c, threads=2),
        "forward no gravity": lambda c: rnea.forward_dynamics(
            model, q, qd, tau, None, gravity=False, compiled=c
        ),
    }
    for name, f in checks.items():
        a, b = both(f)
        assert np.array_equal(a, b), name


@pytest.mark.parametrize(("seed", "n"), CHAINS[:5])
@pytest.mark.parametrize(
    "joint_terms", [False, True, "asymmetric"], ids=["rigid", "joint-terms", "asymmetric"]
)
def test_simulate_is_the_reference_bits(seed, n, joint_terms):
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
            assert np.array_equal(getattr(a, f), getattr(b, f)), f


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
    """Status 1 (M not positive definite) and 2 (the state diverged): the same status, row,
    time and states up to there."""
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
            assert np.array_equal(x, y, equal_nan=True)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the reference's numpy scalars
def test_non_finite_inputs_give_the_reference_bits():
    """NaN and infinite joint values, and angles beyond the polynomial sin/cos range."""
    model = MODELS[-1]
    q, qd, qdd, ftip = rows(model, 70, seed=3)
    q[1, 0], q[2, 1], qd[3, 2], qdd[4, 0] = np.nan, np.inf, -np.inf, np.nan
    q[5] = 3e5
    q[6] = -1e20
    a, b = both(lambda c: rnea.newton_euler(model, q, qd, qdd, ftip, compiled=c))
    for f in FIELDS:
        assert np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True), f
    a, b = both(lambda c: kernel_api.forward_rows(model, q, qd, qdd, ftip, True, 1, c))
    for x, y in zip(a, b):  # qdd, ok, q
        assert np.array_equal(x, y, equal_nan=True)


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
        assert np.array_equal(a, b)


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
    with pytest.raises((ValueError, TypeError)):  # a read-only output
        ro = np.empty((10, 6))
        ro.flags.writeable = False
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
    reference's bits, every quantity."""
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
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            assert _core.isa() == isa
            for a, b in zip(everything(True), ref):
                assert np.array_equal(a, b), isa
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
