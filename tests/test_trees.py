"""Kinematic trees and external loads on the links, in the library and the kernel.

Random trees (random parents, revolute and prismatic joints about arbitrary axes, bodies
with rotated full inertias off the joint frames) against Pinocchio, built independently
from the same physical description (tests/tree_models.py); loads against Pinocchio's
``rnea(..., fext)``; the compiled core against the reference kernel bit for bit on trees;
and chains, written with or without ``parent`` keys, against the outputs of the code before
trees (tests/data/chain_bits.npz), bit for bit.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import robot_error
from hypothesis import given, settings
from hypothesis import strategies as st

import rnea
from rnea.errors import RneaError, RobotError
from rnea.kernel import _core
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from tree_models import CHAIN_BITS, chain_bits_outputs, random_tree

pin = pytest.importorskip("pinocchio")

TOL = 1e-9
#: (seed, links): 1 to 15 links, chains among them by chance (seed 3, n = 2).
TREES = [(1, 1), (2, 2), (3, 3), (4, 5), (5, 7), (6, 9), (7, 12), (8, 15), (9, 15)]
FIELDS = ("tau", "T", "V", "Vdot", "F")


def rel(a, b) -> float:
    """max |a - b| relative to the size of b."""
    return float(np.abs(np.asarray(a) - b).max() / max(1e-300, np.abs(b).max()))


def rows(n, N, seed, scale=2.0):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-scale, scale, (N, n)) for _ in range(3))


def world_loads(rng, N, n):
    """Random loads: per row and link a force f at a world point p and a free moment m;
    (ours (N, n, 6) as (m + p x f, f), the same as (f, m, p) for Pinocchio)."""
    f = rng.normal(0, 5, (N, n, 3))
    p = rng.uniform(-1, 1, (N, n, 3))
    m = rng.normal(0, 2, (N, n, 3))
    ours = np.concatenate([m + np.cross(p, f), f], axis=2)
    ours[:, rng.random(n) < 0.3] = 0.0  # some links unloaded
    return ours


class Pin:
    """A tree's Pinocchio twin, taking and giving arrays in our joint order."""

    def __init__(self, tree):
        self.model, self.fid, self.order = tree.pinocchio()
        self.data = self.model.createData()

    def to(self, x):
        return np.asarray(x)[..., self.order]

    def back(self, y):
        y = np.asarray(y)
        out = np.empty_like(y)
        out[..., self.order] = y
        return out

    def mass(self, q):
        M = pin.crba(self.model, self.data, self.to(q)).copy()
        M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
        out = np.empty_like(M)
        out[np.ix_(self.order, self.order)] = M
        return out

    def fext(self, q, fext_row):
        """Our world loads (n, 6) as Pinocchio's per-joint local Forces (conventions.md)."""
        pin.forwardKinematics(self.model, self.data, self.to(q))
        out = [pin.Force.Zero()]
        for i in self.order:
            w = pin.Force(fext_row[i, 3:], fext_row[i, :3])  # about the world origin
            out.append(self.data.oMi[len(out)].actInv(w))
        return out

    def __getattr__(self, name):
        """pin.<name>(model, data, *args) with joint-space arrays mapped both ways."""
        f = getattr(pin, name)

        def call(*args):
            args = [self.to(a) if isinstance(a, np.ndarray) else a for a in args]
            return self.back(f(self.model, self.data, *args))

        return call


# ---------------------------------------------------------------------------------------
# Chains keep their bits


@pytest.mark.slow
def test_chains_keep_the_bits_of_the_code_before_trees():
    """Every quantity (tau, dumps, M, g, c, J^T F, forward dynamics, simulate) on the
    built-in robots and random chains, compiled and interpreted, is the pre-tree output:
    the compiled Newton-Euler quantities bit for bit (the reference's to 1e-13 relative,
    max |a - b| / max(1, max |b|): it is no bit-for-bit port); M, forward dynamics and
    simulate to 1e-12 relative where the compiled core computes them by the CRBA and the ABA."""
    saved = np.load(CHAIN_BITS)
    # The fixture's M, forward and sim entries came from n + 1 recursions and a Cholesky
    # solve; the CRBA and the ABA (compiled and interpreted alike) are other operation
    # orders, equal up to rounding.
    algorithms = ("/mass", "/forward", "/sim.q", "/sim.qd", "/sim.qdd")
    for compiled in (True, False):
        now = chain_bits_outputs(compiled)
        assert sorted(now) == sorted(saved.files)
        exact = [k for k in saved.files if not k.endswith(algorithms)]
        if compiled:
            bad = [k for k in exact if not np.array_equal(saved[k], now[k], equal_nan=True)]
        else:
            bad = [
                k
                for k in exact
                if not np.array_equal(np.isnan(saved[k]), np.isnan(now[k]))
                or np.nan_to_num(np.abs(saved[k] - now[k])).max(initial=0.0)
                > 1e-13 * max(1.0, np.nan_to_num(np.abs(saved[k])).max(initial=0.0))
            ]
        assert not bad, (compiled, bad[:5])
        for k in set(saved.files) - set(exact):
            assert np.isfinite(saved[k]).all()
            tol = 1e-12
            if not k.endswith("/mass"):  # two solves of M x = b differ by up to cond(M) eps
                cond = np.linalg.cond(saved[k.rsplit("/", 1)[0] + "/mass"]).max()
                tol = max(tol, 10 * np.finfo(float).eps * cond)
            assert rel(now[k], saved[k]) <= tol, k


@pytest.mark.parametrize("name", rnea.builtin_names())
def test_explicit_parents_are_the_same_chain_bit_for_bit(name):
    model = rnea.load_robot(name)
    d = model.to_dict()
    assert all("parent" not in link for link in d["links"])
    assert "link" not in d["tip"]
    plain = rnea.from_dict(d)
    for i, link in enumerate(d["links"]):
        link["parent"] = "base" if i == 0 else d["links"][i - 1]["name"]
    d["tip"]["link"] = d["links"][-1]["name"]
    explicit = rnea.from_dict(d)
    assert explicit.is_chain
    assert explicit.parent.tolist() == list(range(-1, model.n - 1))
    q, qd, qdd = rows(model.n, 70, 1)
    ftip = np.random.default_rng(2).normal(0, 3, (70, 6))
    for m in (plain, explicit):
        a, b = rnea.newton_euler(model, q, qd, qdd, ftip), rnea.newton_euler(m, q, qd, qdd, ftip)
        for f in FIELDS:
            assert np.array_equal(getattr(a, f), getattr(b, f)), f
        assert np.array_equal(rnea.mass_matrix(model, q), rnea.mass_matrix(m, q))


def test_random_chain_with_parent_keys_is_bit_for_bit_the_same():
    tree = random_tree(21, 8, chain=True)
    tree.tip_link = 7
    with_keys, without = (rnea.from_dict(tree.to_dict(parents=p)) for p in (True, False))
    q, qd, qdd = rows(8, 130, 3)
    for c in (True, False):
        a = rnea.newton_euler(with_keys, q, qd, qdd, compiled=c)
        b = rnea.newton_euler(without, q, qd, qdd, compiled=c)
        for f in FIELDS:
            assert np.array_equal(getattr(a, f), getattr(b, f)), f


# ---------------------------------------------------------------------------------------
# Trees against Pinocchio


@pytest.mark.parametrize(("seed", "n"), TREES)
def test_tree_dynamics_match_pinocchio(seed, n):
    tree = random_tree(seed, n)
    model = tree.model()
    assert model.parent.tolist() == tree.parent.tolist()
    p = Pin(tree)
    q, qd, qdd = rows(n, 6, seed + 50)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    Mq = rnea.mass_matrix(model, q)
    g = rnea.gravity_torques(model, q)
    c = rnea.bias_torques(model, q, qd)
    fd = rnea.forward_dynamics(model, q, qd, tau + 0.5)
    for r in range(q.shape[0]):
        assert rel(tau[r], p.rnea(q[r], qd[r], qdd[r])) < TOL
        assert rel(Mq[r], p.mass(q[r])) < TOL
        gp = p.computeGeneralizedGravity(q[r]).copy()
        assert rel(g[r], gp) < TOL
        assert rel(c[r], p.nonLinearEffects(q[r], qd[r]) - gp) < TOL
        assert rel(fd[r], p.aba(q[r], qd[r], tau[r] + 0.5)) < TOL


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 15), seed=st.integers(0, 2**32 - 1))
def test_random_trees_with_loads_match_pinocchio_and_the_reference(n, seed):
    tree = random_tree(seed, n)
    model = tree.model()
    p = Pin(tree)
    rng = np.random.default_rng(seed)
    q, qd, qdd = rows(n, 3, seed)
    fext = world_loads(rng, 3, n)
    ftip = rng.normal(0, 3, 6)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, fext=fext)
    ref = rnea.inverse_dynamics(model, q, qd, qdd, fext=fext, compiled=False)
    assert rel(tau, ref) <= 1e-13  # the compiled core equals the reference (test_compiled.py)
    for r in range(3):
        assert rel(tau[r], p.rnea(q[r], qd[r], qdd[r], p.fext(q[r], fext[r]))) < TOL
    a = rnea.newton_euler(model, q, qd, qdd, ftip)
    b = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=False)
    for f in FIELDS:
        assert rel(getattr(a, f), getattr(b, f)) <= 1e-13, f


@pytest.mark.parametrize(("seed", "n"), TREES)
def test_loads_match_pinocchio(seed, n):
    tree = random_tree(seed, n)
    model = tree.model()
    p = Pin(tree)
    rng = np.random.default_rng(seed + 7)
    q, qd, qdd = rows(n, 5, seed + 60)
    fext = world_loads(rng, 5, n)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, fext=fext)
    for r in range(5):
        ref = p.rnea(q[r], qd[r], qdd[r], p.fext(q[r], fext[r]))
        assert rel(tau[r], ref) < TOL
    # One load for all rows; forward dynamics undoes inverse dynamics under the same loads.
    tau1 = rnea.inverse_dynamics(model, q, qd, qdd, fext=fext[0])
    assert np.array_equal(tau1[0], tau[0])
    fd = rnea.forward_dynamics(model, q, qd, tau, fext=fext)
    assert rel(fd, qdd) < 1e-8
    for r in range(5):
        assert rel(fd[r], p.aba(q[r], qd[r], tau[r], p.fext(q[r], fext[r]))) < TOL


def test_a_load_opposite_to_the_tip_wrench_is_the_tip_wrench():
    """F_tip is what the robot applies to the environment, a load what acts on the robot:
    the load -F_tip (moved to {0}) on the tip link gives exactly the torques of F_tip."""
    tree = random_tree(31, 10)
    tree.tip_link = 4
    model = tree.model()
    p = Pin(tree)
    rng = np.random.default_rng(3)
    q, qd, qdd = rows(10, 4, 8)
    for r in range(4):
        ftip = rng.normal(0, 3, 6)
        pin.framesForwardKinematics(p.model, p.data, p.to(q[r]))
        T_0tip = p.data.oMf[p.fid].homogeneous
        fext = np.zeros((10, 6))
        fext[4] = -lie.adjoint(lie.inv_se3(T_0tip)).T @ ftip
        a = rnea.inverse_dynamics(model, q[r], qd[r], qdd[r], ftip)
        b = rnea.inverse_dynamics(model, q[r], qd[r], qdd[r], fext=fext)
        assert rel(b, a) < 1e-12


@pytest.mark.parametrize(("seed", "n"), [(41, 6), (42, 11), (43, 15)])
def test_tip_on_an_inner_link_is_the_frame_jacobian_transpose(seed, n):
    tree = random_tree(seed, n)
    tree.tip_link = (
        int(np.flatnonzero(np.bincount(tree.parent[tree.parent >= 0], minlength=n))[0])
        if n > 1
        else 0
    )
    model = tree.model()
    assert model.tip_link == tree.tip_link
    assert model.children[model.tip_link]
    p = Pin(tree)
    q = rows(n, 5, seed)[0]
    ftip = np.random.default_rng(seed).normal(0, 3, (5, 6))
    tau = rnea.tip_torques(model, q, ftip)
    ancestors = set()
    j = model.tip_link
    while j >= 0:
        ancestors.add(j)
        j = model.parent[j]
    for r in range(5):
        J = p.computeFrameJacobian(q[r], p.fid, pin.LOCAL)  # rows (v, w) in {n+1}
        ref = J[:3].T @ ftip[r, 3:] + J[3:].T @ ftip[r, :3]
        assert rel(tau[r], ref) < TOL
        off = [i for i in range(n) if i not in ancestors]
        assert np.all(tau[r, off] == 0.0)  # the wrench reaches the tip link's ancestors only


# ---------------------------------------------------------------------------------------
# The compiled core's bits across instruction sets on trees (the reference: test_compiled.py)


@pytest.mark.slow
def test_every_isa_gives_the_same_bits_on_trees():
    tree = random_tree(61, 9)
    model = tree.model()
    q, qd, qdd = rows(9, 70, 4)
    fext = world_loads(np.random.default_rng(1), 70, 9)
    chosen = _core.isa()
    try:
        out = []
        for isa in _core.isas():
            assert _core._use_isa(isa)
            r = rnea.newton_euler(model, q, qd, qdd, fext=fext)
            out.append([getattr(r, f) for f in FIELDS] + [rnea.mass_matrix(model, q[:5])])
        for other in out[1:]:
            assert all(np.array_equal(x, y) for x, y in zip(out[0], other))
    finally:
        _core._use_isa(chosen)


def test_tree_round_trips_through_to_dict():
    tree = random_tree(71, 12)
    model = tree.model()
    again = rnea.from_dict(model.to_dict())
    assert again.parent.tolist() == model.parent.tolist()
    assert again.tip_link == model.tip_link
    q, qd, qdd = rows(12, 10, 5)
    assert np.array_equal(
        rnea.inverse_dynamics(model, q, qd, qdd, np.ones(6)),
        rnea.inverse_dynamics(again, q, qd, qdd, np.ones(6)),
    )
    assert not model.parent.flags.writeable
    with pytest.raises(AttributeError):
        model.parent = None


def test_model_from_arrays_with_parents():
    tree = random_tree(72, 4)
    m = tree.model()
    direct = rnea.Model(
        M=m.M,
        A=m.A,
        G=m.G,
        M_tip=m.M_tip,
        gravity=m.gravity,
        parent=m.parent.tolist(),
        tip_link=m.tip_link,
    )
    q, qd, qdd = rows(4, 3, 6)
    assert np.array_equal(
        rnea.inverse_dynamics(m, q, qd, qdd), rnea.inverse_dynamics(direct, q, qd, qdd)
    )
    for bad in ([-1, 0, 3, 1], [-1, -2, 0, 0], [0, 0, 0, 0], [-1, 0]):
        with pytest.raises(RobotError, match="parent"):
            rnea.Model(M=m.M, A=m.A, G=m.G, M_tip=m.M_tip, gravity=m.gravity, parent=bad)
    with pytest.raises(RobotError, match="tip_link"):
        rnea.Model(M=m.M, A=m.A, G=m.G, M_tip=m.M_tip, gravity=m.gravity, tip_link=4)


@pytest.mark.slow
def test_symbolic_torques_on_a_tree():
    """rnea.explain.symbolic runs the reference kernel on sympy: on a tree too."""
    sp = pytest.importorskip("sympy")
    from rnea.explain import symbolic

    tree = random_tree(81, 3)
    tree.parent = np.array([-1, 0, 0])
    tree.tip_link = 1
    d = tree.to_dict()
    for link in d["links"]:  # round numbers keep sympy quick
        link["M"] = np.round(link["M"], 2).tolist()
        link["A"] = np.round(link["A"], 1).tolist()
        link["G"] = np.round(link["G"], 2).tolist()
        R = np.array(link["M"])[:3, :3]
        U, _, Vt = np.linalg.svd(R)
        M = np.array(link["M"])
        M[:3, :3] = U @ Vt
        link["M"] = M.tolist()
    d.pop("tip")
    d["tip"] = {"link": "b1"}
    model = rnea.from_dict(d)
    sm = symbolic.model_from_dict(d)
    res = symbolic.newton_euler(sm)
    q, qd, qdd = (
        np.array([0.3, -0.7, 1.1]),
        np.array([0.5, 0.2, -0.4]),
        np.array([1.0, -1.0, 0.5]),
    )
    subs = {
        s: v
        for syms, vals in ((res.q, q), (res.qd, qd), (res.qdd, qdd))
        for s, v in zip(syms, vals)
    }
    got = np.array([float(sp.N(t.subs(subs))) for t in res.tau])
    assert rel(got, rnea.inverse_dynamics(model, q, qd, qdd)) < 1e-9


# ---------------------------------------------------------------------------------------
# Errors: one line each, naming the file, the place and the name


def chain_dict(n=3):
    d = random_tree(91, n, chain=True).to_dict(parents=False, tip=False)
    return d


def test_unknown_parent_names_the_place_and_suggests():
    d = chain_dict()
    d["links"][2]["parent"] = "b1_"
    text = robot_error(d)
    assert "links[2].parent" in text
    assert "'b1_'" in text
    assert "did you mean 'b1'" in text


def test_forward_reference_is_refused():
    d = chain_dict(4)
    d["links"][3]["parent"] = "base"
    d["links"][1]["parent"] = "b3"
    text = robot_error(d)
    assert "links[1].parent" in text
    assert "'b3' is links[3], after this link" in text
    d["links"][3].pop("parent")  # b3's parent is then b2, whose parent is b1: a cycle
    assert "cycle (b1 -> b3 -> b2 -> b1)" in robot_error(d)


def test_cycles_are_refused():
    d = chain_dict()
    d["links"][1]["parent"] = "b1"
    text = robot_error(d)
    assert "links[1].parent" in text
    assert "its own parent" in text
    d = chain_dict()
    d["links"][0]["parent"] = "b2"
    d["links"][2]["parent"] = "b1"  # b0 -> b2 -> b1 -> b0 (b1's default parent)
    text = robot_error(d)
    assert "links[0].parent" in text
    assert "cycle (b0 -> b2 -> b1 -> b0)" in text


def test_a_link_named_base_is_refused():
    d = chain_dict()
    d["links"][1]["name"] = "base"
    text = robot_error(d)
    assert "links[1].name" in text
    assert "'base'" in text


def test_unknown_tip_link_is_refused():
    d = chain_dict()
    d["tip"] = {"link": "b7"}
    text = robot_error(d)
    assert "tip.link" in text
    assert "'b7'" in text
    d["tip"] = {"link": "b1"}  # without M, {n+1} is the link's own frame
    m = rnea.from_dict(d)
    assert m.tip_link == 1
    assert np.array_equal(m.M_tip, m.M[1])
    d["links"][0]["parent"] = 3
    assert "links[0].parent" in robot_error(d)


def test_bad_loads_shape_is_one_clear_error():
    model = random_tree(92, 4).model()
    q, qd, qdd = rows(4, 5, 1)
    for bad in (np.zeros((5, 3, 6)), np.zeros((4, 6, 1)), np.zeros((2, 4, 6)), np.zeros(6)):
        for f in (
            lambda bad=bad: rnea.inverse_dynamics(model, q, qd, qdd, fext=bad),
            lambda bad=bad: rnea.newton_euler(model, q, qd, qdd, fext=bad),
            lambda bad=bad: rnea.forward_dynamics(model, q, qd, qdd, fext=bad),
        ):
            with pytest.raises(RneaError, match=r"fext must have shape \(5, 4, 6\) or \(4, 6\)"):
                f()
