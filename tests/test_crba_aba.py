"""The CRBA (M(q)) and the ABA (forward dynamics, simulate) of the compiled core and of
rnea/kernel/crba.py, aba.py, against independent references:

(a) the n + 1 Newton-Euler recursions and the Cholesky solve of tests/oracles.py (the
    definitions), to 1e-12 relative (a solve: 1e-12 or 10 cond(M) eps,
    since two correct solves of M x = b differ by up to cond(M) eps);
(b) Pinocchio's crba and aba on random trees (fixed and floating, with armature and loads)
    and on example-robot-data's humanoid and quadrupeds (URDF, free-flyer);
(c) forward(inverse(q, qd, qdd)) = qdd on random chains, trees and floating trees with
    armature, viscous and Coulomb friction, tip wrenches and loads;
and the tree's sparsity, failures (a D_i <= 0, a base whose articulated inertia is not
positive definite). The compiled core against rnea/kernel/crba.py, aba.py: test_compiled.py.
All seeded.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.kernel import aba
from rnea.kernel import terms as derived

sys.path.insert(0, str(Path(__file__).parent))
import oracles
from floating_models import (
    find_urdf,
    floating_tree_dict,
    floating_tree_pinocchio,
    from_pin_tau,
    from_pinocchio,
    perm,
    random_base,
    random_pose,
    to_pin_q,
    to_pin_v,
)
from random_chains import random_chain
from tree_models import random_tree

EPS = np.finfo(float).eps


def rel(a, b) -> float:
    """max |a - b| relative to max(1, the size of b)."""
    return float(np.abs(np.asarray(a) - b).max() / max(1.0, np.abs(b).max()))


def with_joint_terms(d: dict, seed: int) -> dict:
    """The description d with random armature, viscous and Coulomb friction on every joint."""
    rng = np.random.default_rng(seed + 500)
    for link in d["links"]:
        link["armature"] = float(rng.uniform(0.0, 0.3))
        link["viscous"] = float(rng.uniform(0.0, 0.5))
        link["coulomb"] = float(rng.uniform(0.0, 2.0))
        link["coulomb_velocity"] = float(rng.uniform(0.05, 0.5))
    return d


def chain_model(seed, n, terms=True):
    ch = random_chain(seed, n)
    if not terms:
        return ch.model()
    rng = np.random.default_rng(seed + 100)
    return rnea.Model(
        M=ch.M,
        A=ch.A,
        G=ch.G,
        M_tip=ch.M_tip,
        gravity=ch.gravity,
        name="chain",
        armature=rng.uniform(0, 0.2, n),
        viscous=rng.uniform(0, 0.5, n),
        coulomb=rng.uniform(0, 2.0, n),
        coulomb_velocity=rng.uniform(0.05, 0.5, n),
    )


def tree_model(seed, n, terms=True):
    d = random_tree(seed, n).to_dict()
    return rnea.from_dict(with_joint_terms(d, seed) if terms else d)


def floating_model(seed, n, terms=True):
    d = floating_tree_dict(random_tree(seed, n), random_base(seed))
    return rnea.from_dict(with_joint_terms(d, seed) if terms else d)


#: (kind, seed, n): chains, trees (deep and bushy by chance) and floating trees.
MODELS = [
    ("chain", 1, 1),
    ("chain", 2, 4),
    ("chain", 3, 7),
    ("tree", 4, 3),
    ("tree", 5, 8),
    ("tree", 6, 13),
    ("floating", 7, 1),
    ("floating", 8, 5),
    ("floating", 9, 11),
]
BUILD = {"chain": chain_model, "tree": tree_model, "floating": floating_model}


def case(kind, seed, n, N):
    """(model, q, qd, qdd, ftip, fext, base) of N seeded rows."""
    model = BUILD[kind](seed, n)
    rng = np.random.default_rng(seed + 7)
    q, qd, qdd = (rng.uniform(-2, 2, (N, n)) for _ in range(3))
    ftip = rng.normal(0, 3, (N, 6))
    fext = rng.normal(0, 4, (N, model.n + (1 if model.floating else 0), 6))
    base = None
    if model.floating:
        base = rnea.BaseState(
            random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
        )
    return model, q, qd, qdd, ftip, fext, base


def solve_tolerance(M) -> np.ndarray:
    """Per row: how far two correct solves of M x = b may differ, relative."""
    return np.maximum(1e-12, 10 * EPS * np.linalg.cond(M))


# ---------------------------------------------------------------------------------------
# (a) The n + 1 recursions and the Cholesky solve (tests/oracles.py)


@pytest.mark.parametrize(("kind", "seed", "n"), MODELS)
def test_crba_is_the_n_plus_one_recursions(kind, seed, n):
    model, q, *_ = case(kind, seed, n, 70)  # a whole lane block of 64 and a remainder
    Mq = rnea.mass_matrix(model, q, threads=2)
    ref = np.empty_like(Mq)
    oracles.mass_matrix_rows(*model.kernel_constants, q, model.armature, ref, 1, model.base_G)
    assert rel(Mq, ref) <= 1e-12
    assert np.array_equal(Mq, np.swapaxes(Mq, 1, 2))  # symmetric by construction
    interp = rnea.mass_matrix(model, q, compiled=False)  # rnea/kernel/crba.py
    assert rel(interp, ref) <= 1e-12
    assert np.array_equal(interp, np.swapaxes(interp, 1, 2))


@pytest.mark.parametrize(
    ("kind", "seed", "n"), [("chain", 2, 4), ("tree", 5, 8), ("floating", 8, 5)]
)
def test_crba_of_inertias_no_rigid_body_has(kind, seed, n):
    """The test models are rigid bodies (the CRBA carries 10 numbers per composite); a G
    whose mass block is not m 1 (accepted with a warning) takes the general 6x6 path,
    compiled and interpreted alike, and is still the n + 1 recursions' M."""
    from rnea.kernel import crba

    model, q, *_ = case(kind, seed, n, 70)
    assert all(crba.rigid_inertia(g) for g in model.G)
    assert model.base_G is None or crba.rigid_inertia(model.base_G)
    d = model.to_dict()
    where = d["base_link"] if kind == "floating" else d["links"][n // 2]
    G = np.array(where["G"])
    G[4, 4] *= 1.5  # still symmetric positive definite
    where["G"] = G.tolist()
    odd = rnea.from_dict(d)
    assert not crba.rigid_inertia(odd.base_G if kind == "floating" else odd.G[n // 2])
    Mq = rnea.mass_matrix(odd, q)
    ref = np.empty_like(Mq)
    oracles.mass_matrix_rows(*odd.kernel_constants, q, odd.armature, ref, 1, odd.base_G)
    assert rel(Mq, ref) <= 1e-12
    assert rel(Mq, rnea.mass_matrix(model, q)) > 1e-6  # the change shows
    assert rel(rnea.mass_matrix(odd, q, compiled=False), ref) <= 1e-12
    assert np.array_equal(Mq, np.swapaxes(Mq, 1, 2))


@pytest.mark.parametrize(("kind", "seed", "n"), MODELS)
def test_aba_is_the_cholesky_solve_of_the_recursions(kind, seed, n):
    model, q, qd, _qdd, ftip, fext, base = case(kind, seed, n, 70)
    rng = np.random.default_rng(seed)
    tau = rng.normal(0, 5, (70, model.nv))  # with a floating base: a wrench on it too
    if not model.floating:
        tau = tau[:, :n]
    for ft, fe in ((ftip, fext), (None, None), (ftip[0], fext[0])):
        fd = rnea.forward_dynamics(model, q, qd, tau, ft, fext=fe, base=base, threads=2)
        _, _, _, ft_r, vdot0 = derived.dynamics.prepare(model, q, qd, q, ft, True)[1:]
        fe_r = derived.dynamics.checked_loads(model, fe, 70)
        b = derived.dynamics.checked_base(model, base, 70, vdot0)
        ref = np.empty((70, model.nv))
        ok = np.empty(70, dtype=np.uint8)
        oracles.forward_dynamics_rows(
            *model.kernel_constants,
            q,
            qd,
            np.ascontiguousarray(tau),
            vdot0,
            ft_r,
            fe_r,
            model.armature,
            model.viscous,
            model.coulomb,
            model.coulomb_velocity,
            ref,
            ok,
            1,
            model.base_G,
            b,
        )
        assert ok.all()
        tol = solve_tolerance(rnea.mass_matrix(model, q))
        err = np.abs(fd - ref).max(axis=1) / np.maximum(1.0, np.abs(ref).max(axis=1))
        assert (err <= tol).all(), (err.max(), tol.min())
        interp = rnea.forward_dynamics(model, q, qd, tau, ft, fext=fe, base=base, compiled=False)
        err = np.abs(interp - ref).max(axis=1) / np.maximum(1.0, np.abs(ref).max(axis=1))
        assert (err <= tol).all(), (err.max(), tol.min())  # rnea/kernel/aba.py


@pytest.mark.parametrize(("kind", "seed", "n"), [m for m in MODELS if m[2] <= 8])
def test_simulate_by_the_aba_is_the_simulation_by_recursions(kind, seed, n):
    model, q, qd, _, ftip, fext, base = case(kind, seed, n, 6)
    rng = np.random.default_rng(seed + 3)
    t = np.cumsum(rng.uniform(0.002, 0.01, 6)) - 0.002
    tau = rng.normal(0, 2, (6, model.nv if model.floating else n))
    sim = rnea.simulate(
        model,
        t,
        tau,
        q[0],
        qd[0],
        dt=0.003,
        ftip=ftip,
        fext=fext,
        base=None if base is None else rnea.BaseState(base.pose[0], base.twist[0]),
    )
    interp = rnea.simulate(
        model,
        t,
        tau,
        q[0],
        qd[0],
        dt=0.003,
        ftip=ftip,
        fext=fext,
        base=None if base is None else rnea.BaseState(base.pose[0], base.twist[0]),
        compiled=False,
    )
    joint = (model.armature, model.viscous, model.coulomb, model.coulomb_velocity)
    K = t.size
    if model.floating:
        full = derived._floating_tau(model, tau, K)
        g = derived.dynamics.checked_base(
            model, rnea.BaseState(base.pose[0], base.twist[0]), 1, model.vdot0
        ).g
        pose, twist = np.empty((K, 7)), np.empty((K, 6))
        qs, qds, acc = np.empty((K, n)), np.empty((K, n)), np.empty((K, n + 6))
        pose[0], twist[0], qs[0], qds[0] = base.pose[0], base.twist[0], q[0], qd[0]
        status, _, _ = aba.simulate_floating_rows(
            *model.kernel_constants,
            model.base_G,
            t,
            full,
            ftip,
            fext,
            model.vdot0,
            g,
            *joint,
            0.003,
            pose,
            twist,
            qs,
            qds,
            acc,
            forward=oracles.forward_row,
        )
        assert status == 0
        pairs = [(s.pose, pose) for s in (sim, interp)] + [(s.twist, twist) for s in (sim, interp)]
        pairs += [(s.q, qs) for s in (sim, interp)] + [(s.qd, qds) for s in (sim, interp)]
        pairs += [(s.qdd, acc) for s in (sim, interp)]
    else:
        qs, qds, qdds = np.empty((K, n)), np.empty((K, n)), np.empty((K, n))
        qs[0], qds[0] = q[0], qd[0]
        status, _, _ = aba.simulate_rows(
            *model.kernel_constants,
            t,
            tau,
            ftip,
            fext,
            model.vdot0,
            *joint,
            0.003,
            qs,
            qds,
            qdds,
            forward=oracles.forward_row,
        )
        assert status == 0
        pairs = [(s.q, qs) for s in (sim, interp)] + [(s.qd, qds) for s in (sim, interp)]
        pairs += [(s.qdd, qdds) for s in (sim, interp)]
    for a, b in pairs:
        assert rel(a, b) <= 1e-11  # about 20 solves per interval, each within 1e-13


# ---------------------------------------------------------------------------------------
# (b) Pinocchio

pin = pytest.importorskip("pinocchio")


def pin_mass(pm, pd, qp):
    M = pin.crba(pm, pd, qp).copy()
    return np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle


def pin_loads(pm, pd, qp, fext, joint_of):
    """Our loads (bodies, 6), (m, f) in {s} about its origin, as Pinocchio's local Forces."""
    pin.forwardKinematics(pm, pd, qp)
    out = [pin.Force.Zero() for _ in range(pm.njoints)]
    for k, j in enumerate(joint_of):
        out[j] = out[j] + pd.oMi[j].actInv(pin.Force(fext[k, 3:], fext[k, :3]))
    return out


@pytest.mark.parametrize(("seed", "n"), [(21, 1), (22, 4), (23, 9), (24, 16)])
def test_fixed_trees_match_pinocchio_crba_and_aba(seed, n):
    tree = random_tree(seed, n)
    model = rnea.from_dict(with_joint_terms(tree.to_dict(), seed))
    pm, _, order = tree.pinocchio()
    pm.armature[:] = model.armature[order]
    pd = pm.createData()
    N = 5
    rng = np.random.default_rng(seed)
    q, qd = rng.uniform(-2, 2, (N, n)), rng.uniform(-2, 2, (N, n))
    tau = rng.normal(0, 5, (N, n))
    fext = rng.normal(0, 4, (N, n, 6))
    Mq = rnea.mass_matrix(model, q)
    fd = rnea.forward_dynamics(model, q, qd, tau, fext=fext)
    friction = rnea.friction_torques(model, qd)
    joint_of = [1 + order.index(i) for i in range(n)]
    for r in range(N):
        qp, vp = q[r][order], qd[r][order]
        Mp = np.empty((n, n))
        Mp[np.ix_(order, order)] = pin_mass(pm, pd, qp)
        assert rel(Mq[r], Mp) < 1e-10
        a = pin.aba(
            pm, pd, qp, vp, (tau[r] - friction[r])[order], pin_loads(pm, pd, qp, fext[r], joint_of)
        )
        ref = np.empty(n)
        ref[order] = a
        assert rel(fd[r], ref) < 1e-9


@pytest.mark.parametrize(("seed", "n"), [(31, 2), (32, 7), (33, 14)])
def test_floating_trees_match_pinocchio_crba_and_aba(seed, n):
    tree, bd = random_tree(seed, n), random_base(seed)
    model = rnea.from_dict(with_joint_terms(floating_tree_dict(tree, bd), seed))
    pm, order = floating_tree_pinocchio(tree, bd)
    pm.armature[6:] = model.armature[order]
    pd = pm.createData()
    N = 4
    rng = np.random.default_rng(seed)
    base = rnea.BaseState(random_pose(rng, N), rng.normal(0, 1, (N, 6)))
    q, qd = rng.uniform(-2, 2, (N, n)), rng.uniform(-2, 2, (N, n))
    tau = rng.normal(0, 5, (N, n + 6))
    fext = rng.normal(0, 4, (N, n + 1, 6))
    Mq = rnea.mass_matrix(model, q)
    fd = rnea.forward_dynamics(model, q, qd, tau, base=base, fext=fext)
    friction = rnea.friction_torques(model, qd)
    idx = np.r_[0:6, 6 + np.asarray(order)]  # Pinocchio's coordinate k is our idx[k]
    P = perm(n)
    joint_of = [1] + [2 + order.index(i) for i in range(n)]
    for r in range(N):
        qp = np.r_[to_pin_q(base.pose[r], q[r])[:7], q[r][order]]
        vp = np.r_[to_pin_v(base.twist[r], qd[r])[:6], qd[r][order]]
        Mref = np.empty((n + 6, n + 6))
        Mref[np.ix_(idx, idx)] = pin_mass(pm, pd, qp)[np.ix_(P, P)]
        assert rel(Mq[r], Mref) < 1e-10
        t = tau[r].copy()
        t[6:] -= friction[r]
        a = pin.aba(
            pm,
            pd,
            qp,
            vp,
            np.r_[t[3:6], t[:3], t[6:][order]],
            pin_loads(pm, pd, qp, fext[r], joint_of),
        )
        ref = np.empty(n + 6)
        ref[idx] = np.r_[a[3:6], a[:3], a[6:]]
        assert rel(fd[r], ref) < 1e-9


#: A humanoid and two quadrupeds of example-robot-data.
LEGGED = {
    "talos": ("talos_data", "robots", "talos_reduced.urdf"),
    "solo12": ("solo_description", "robots", "solo12.urdf"),
    "anymal": ("anymal_b_simple_description", "robots", "anymal.urdf"),
}


@pytest.mark.parametrize("name", sorted(LEGGED))
def test_legged_robots_match_pinocchio_crba_and_aba_with_armature(name):
    path = find_urdf(*LEGGED[name])
    if path is None:
        pytest.skip(f"{name}: example-robot-data's URDF is not installed")
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    plain = from_pinocchio(pm, name)
    n = plain.n
    d = plain.to_dict()
    rng = np.random.default_rng(len(name))
    arm = rng.uniform(0.0, 0.05, n)
    for link, a in zip(d["links"], arm):
        link["armature"] = float(a)
    model = rnea.from_dict(d)
    pm.armature[6:] = arm
    pd = pm.createData()
    N = 3
    base = rnea.BaseState(random_pose(rng, N), rng.normal(0, 1, (N, 6)))
    q, qd = rng.uniform(-1.5, 1.5, (N, n)), rng.uniform(-1.5, 1.5, (N, n))
    tau = rng.normal(0, 10, (N, n + 6))
    Mq = rnea.mass_matrix(model, q)
    fd = rnea.forward_dynamics(model, q, qd, tau, base=base)
    P = perm(n)
    for r in range(N):
        qp, vp = to_pin_q(base.pose[r], q[r]), to_pin_v(base.twist[r], qd[r])
        assert rel(Mq[r], pin_mass(pm, pd, qp)[np.ix_(P, P)]) < 1e-10
        a = pin.aba(pm, pd, qp, vp, np.r_[tau[r, 3:6], tau[r, :3], tau[r, 6:]])
        assert rel(fd[r], from_pin_tau(a)) < 1e-9  # (dv, dw, qdd) -> (dw, dv, qdd)


# ---------------------------------------------------------------------------------------
# (c) forward(inverse) = identity


@pytest.mark.parametrize(("kind", "seed", "n"), MODELS)
def test_forward_inverts_inverse_dynamics(kind, seed, n):
    model, q, qd, qdd, ftip, fext, base = case(kind, seed, n, 67)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, base=base, fext=fext)
    for compiled in (True, False):
        got = rnea.forward_dynamics(
            model, q, qd, tau, ftip, base=base, fext=fext, compiled=compiled
        )
        want = np.c_[base.dtwist, qdd] if model.floating else qdd
        tol = solve_tolerance(rnea.mass_matrix(model, q)) * 100  # tau's own rounding too
        err = np.abs(got - want).max(axis=1) / np.maximum(1.0, np.abs(want).max(axis=1))
        assert (err <= tol).all()


# ---------------------------------------------------------------------------------------
# Sparsity and failures


def test_branches_give_exact_zeros():
    """M_ij = 0 exactly for links on different branches (and only there)."""
    tree = random_tree(41, 10)
    model = tree.model()
    q = np.random.default_rng(1).uniform(-2, 2, (9, 10))
    Mq = rnea.mass_matrix(model, q)
    anc = np.eye(10, dtype=bool)
    for i in range(10):
        j = i
        while model.parent[j] >= 0:
            j = model.parent[j]
            anc[i, j] = anc[j, i] = True
    assert (~anc).any()
    assert (Mq[:, ~anc] == 0.0).all()
    assert (Mq[:, anc] != 0.0).all()


@pytest.mark.parametrize("kind", ["chain", "tree", "floating"])
@pytest.mark.parametrize("compiled", [True, False])
def test_mass_matrix_into_out_overwrites_every_entry(kind, compiled):
    """out= gives the same bits as a new array, whatever out held (NaN: nothing read or
    left over, the zeros off a tree's ancestor pairs included), and returns out itself."""
    model, q, *_ = case(kind, 13, 5, 70)
    ref = rnea.mass_matrix(model, q, compiled=compiled)
    out = np.full((70, model.nv, model.nv), np.nan)
    got = rnea.mass_matrix(model, q, out=out, compiled=compiled)
    assert got is out
    assert np.array_equal(out, ref)
    one = np.full((model.nv, model.nv), np.nan)
    assert rnea.mass_matrix(model, q[3], out=one, compiled=compiled) is one
    assert np.array_equal(one, ref[3])


@pytest.mark.parametrize(
    "bad",
    [
        np.empty((70, 5, 5), np.float32),
        np.empty((69, 5, 5)),
        np.empty((70, 5, 6)),
        np.empty((70, 5, 5, 1)),
        np.empty((5, 70, 5)).transpose(1, 0, 2),
        [[0.0]],
    ],
)
def test_mass_matrix_out_of_the_wrong_kind_is_refused(bad):
    model, q, *_ = case("chain", 13, 5, 70)
    with pytest.raises(
        rnea.RneaError,
        match=r"out must be a writeable C-contiguous float64 "
        r"array of shape \(70, 5, 5\)",
    ):
        rnea.mass_matrix(model, q, out=bad)
    ro = np.empty((70, 5, 5))
    ro.flags.writeable = False
    with pytest.raises(rnea.RneaError, match="writeable"):
        rnea.mass_matrix(model, q, out=ro)


def test_a_joint_that_moves_nothing_fails_its_row_as_cholesky_did():
    ch = random_chain(3, 3)
    G = ch.G.copy()
    G[-1] = 0.0  # the last joint moves nothing: D_n = 0
    model = rnea.Model(M=ch.M, A=ch.A, G=G, M_tip=ch.M_tip, gravity=ch.gravity)
    q = np.zeros((70, 3))
    for compiled in (True, False):
        qdd, ok, _ = derived.forward_rows(model, q, q, q, None, True, 2, compiled)
        assert not ok.any()
        assert np.isnan(qdd).all()
    with pytest.raises(rnea.RneaError, match="not positive definite"):
        rnea.forward_dynamics(model, q[0], q[0], q[0])
    armed = rnea.Model(
        M=ch.M, A=ch.A, G=G, M_tip=ch.M_tip, gravity=ch.gravity, armature=[0.0, 0.0, 0.1]
    )
    qdd, ok, _ = derived.forward_rows(armed, q, q, q, None, True, 2, True)
    assert ok.all()
    assert np.isfinite(qdd).all()


def test_a_base_without_inertia_fails_at_the_root():
    """A massless base on one massless link with armature: D_1 = armature > 0 but the
    base's articulated inertia is 0, not positive definite (M's first pivot is 0 too)."""
    d = floating_tree_dict(random_tree(5, 1), random_base(5))
    d["base_link"] = {"name": "trunk", "G": np.zeros((6, 6)).tolist()}
    d["links"][0]["G"] = np.zeros((6, 6)).tolist()
    d["links"][0]["armature"] = 0.1
    model = rnea.from_dict(d)
    q = np.zeros((3, 1))
    base = rnea.BaseState(np.tile([0, 0, 0, 1.0, 0, 0, 0], (3, 1)), np.zeros((3, 6)))
    for compiled in (True, False):
        qdd, ok, _ = derived.forward_rows(
            model, q, q, np.zeros((3, 7)), None, True, 1, compiled, None, base
        )
        assert not ok.any()
        assert np.isnan(qdd).all()
    ref = np.empty((3, 7))
    ok = np.ones(3, dtype=np.uint8)
    b = derived.dynamics.checked_base(model, base, 3, model.vdot0)
    oracles.forward_dynamics_rows(
        *model.kernel_constants,
        q,
        q,
        np.zeros((3, 7)),
        model.vdot0,
        np.zeros((1, 6)),
        None,
        model.armature,
        model.viscous,
        model.coulomb,
        model.coulomb_velocity,
        ref,
        ok,
        1,
        model.base_G,
        b,
    )
    assert not ok.any()
