"""Floating bases in the library and the kernel.

The residual wrench on the base, the joint torques, the (n+6) mass matrix and forward
dynamics against Pinocchio's free-flyer on the legged robots and humanoids of
example-robot-data and on random floating trees, against MuJoCo's mj_inverse on gymnasium's
ant; identities (a fixed robot described as floating, the static weight, a base held by
a load equal to its residual, whole-body momentum balance, forward of inverse); the
compiled core against the reference bit for bit; errors. Models are read from Pinocchio
and MuJoCo here (tests/floating_models.py), not by an importer.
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
from rnea.errors import RneaError
from rnea.kernel import _core
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from floating_models import (
    find_urdf,
    floating_tree_dict,
    floating_tree_pinocchio,
    from_mujoco,
    from_pin_tau,
    from_pinocchio,
    perm,
    random_base,
    random_pose,
    rigid_ant,
    to_pin_q,
    to_pin_v,
)
from tree_models import random_tree

pin = pytest.importorskip("pinocchio")

TOL = 1e-9
FIELDS = ("tau", "T", "V", "Vdot", "F")
ROBOTS = {
    "solo12": ("solo_description", "robots", "solo12.urdf"),
    "anymal": ("anymal_b_simple_description", "robots", "anymal.urdf"),
    "talos": ("talos_data", "robots", "talos_reduced.urdf"),
    "go1": ("go1_description", "urdf", "go1.urdf"),
}  # romeo: massless hand joints, M singular


def rel(a, b) -> float:
    """max |a - b| relative to the size of b."""
    return float(np.abs(np.asarray(a) - b).max() / max(1e-300, np.abs(b).max()))


def states(n, N, seed, scale=1.5):
    """(base, q, qd, qdd): random poses (unit quaternions), twists and their derivatives."""
    rng = np.random.default_rng(seed)
    base = rnea.BaseState(random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6)))
    q, qd, qdd = (rng.uniform(-scale, scale, (N, n)) for _ in range(3))
    return base, q, qd, qdd


def pin_full_mass(pm, pd, qp):
    M = pin.crba(pm, pd, qp).copy()
    return np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle


def pin_world_loads(pm, pd, qp, fext_ours, joint_of):
    """Our loads (bodies, 6) in {s} as Pinocchio's per-joint local Forces; joint_of[k] the
    Pinocchio joint of our body k (0 the base)."""
    pin.forwardKinematics(pm, pd, qp)
    out = [pin.Force.Zero() for _ in range(pm.njoints)]
    for k, j in enumerate(joint_of):
        w = pin.Force(fext_ours[k, 3:], fext_ours[k, :3])  # about the world origin
        out[j] = out[j] + pd.oMi[j].actInv(w)
    return out


# ---------------------------------------------------------------------------------------
# Legged robots and humanoids against Pinocchio's free-flyer


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    path = find_urdf(*ROBOTS[request.param])
    if path is None:
        pytest.skip(f"{request.param}: example-robot-data's URDF is not installed")
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    return request.param, pm, from_pinocchio(pm, request.param)


def test_legged_robots_match_pinocchio(robot):
    name, pm, model = robot
    pd = pm.createData()
    n = model.n
    assert model.floating
    assert model.nv == pm.nv == n + 6
    assert abs(model.total_mass() - pin.computeTotalMass(pm)) < 1e-12 * model.total_mass()
    N = 4
    base, q, qd, qdd = states(n, N, len(name))
    rng = np.random.default_rng(7)
    fext = rng.normal(0, 20, (N, n + 1, 6))
    out = rnea.inverse_dynamics(model, q, qd, qdd, base=base)
    loaded = rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fext)
    Mq = rnea.mass_matrix(model, q)
    tau = rng.normal(0, 10, (N, n))
    wrench = rng.normal(0, 10, (N, 6))  # (m, f) on the base, in {b}
    fd = rnea.forward_dynamics(model, q, qd, np.c_[wrench, tau], base=base)
    P = perm(n)
    for r in range(N):
        qp, vp, ap = (
            to_pin_q(base.pose[r], q[r]),
            to_pin_v(base.twist[r], qd[r]),
            to_pin_v(base.dtwist[r], qdd[r]),
        )
        assert rel(out[r], from_pin_tau(pin.rnea(pm, pd, qp, vp, ap))) < TOL
        fe = pin_world_loads(pm, pd, qp, fext[r], range(1, n + 2))
        assert rel(loaded[r], from_pin_tau(pin.rnea(pm, pd, qp, vp, ap, fe))) < TOL
        assert rel(Mq[r], pin_full_mass(pm, pd, qp)[np.ix_(P, P)]) < TOL
        a = pin.aba(pm, pd, qp, vp, np.r_[wrench[r, 3:], wrench[r, :3], tau[r]])
        assert rel(fd[r], np.r_[a[3:6], a[:3], a[6:]]) < TOL


def test_legged_robot_bias_and_gravity_match_pinocchio(robot):
    _, pm, model = robot
    pd = pm.createData()
    base, q, qd, _ = states(model.n, 3, 11)
    g = rnea.gravity_torques(model, q, base=base)
    c = rnea.bias_torques(model, q, qd, base=base)
    for r in range(3):
        qp, vp = to_pin_q(base.pose[r], q[r]), to_pin_v(base.twist[r], qd[r])
        gp = pin.computeGeneralizedGravity(pm, pd, qp).copy()
        assert rel(g[r], from_pin_tau(gp)) < TOL
        assert rel(c[r], from_pin_tau(pin.nonLinearEffects(pm, pd, qp, vp) - gp)) < TOL


# ---------------------------------------------------------------------------------------
# Random floating trees


def tree_case(seed, n):
    tree = random_tree(seed, n)
    base = random_base(seed)
    model = rnea.from_dict(floating_tree_dict(tree, base))
    pm, order = floating_tree_pinocchio(tree, base)
    return tree, base, model, pm, order


def pin_order(order):
    """Our coordinate index of each of Pinocchio's (after perm's base swap)."""
    return np.r_[0:6, 6 + np.asarray(order, dtype=int)]


@settings(max_examples=20, deadline=None)
@given(n=st.integers(1, 12), seed=st.integers(0, 2**32 - 1))
def test_random_floating_trees_match_pinocchio(n, seed):
    _, _, model, pm, order = tree_case(seed, n)
    pd = pm.createData()
    N = 3
    bs, q, qd, qdd = states(n, N, seed)
    rng = np.random.default_rng(seed)
    fext = rng.normal(0, 5, (N, n + 1, 6))
    ftip = rng.normal(0, 3, 6)
    out = rnea.inverse_dynamics(model, q, qd, qdd, base=bs, fext=fext)
    Mq = rnea.mass_matrix(model, q)
    fd = rnea.forward_dynamics(model, q, qd, out + 0.5, base=bs, fext=fext)
    idx = pin_order(order)  # Pinocchio's coordinate k is our idx[k] (base: swapped halves)
    P = perm(n)
    joint_of = [1] + [2 + order.index(i) for i in range(n)]  # our body k -> pin joint
    for r in range(N):
        qp = np.r_[to_pin_q(bs.pose[r], q[r])[:7], q[r][order]]
        vp = np.r_[to_pin_v(bs.twist[r], qd[r])[:6], qd[r][order]]
        ap = np.r_[to_pin_v(bs.dtwist[r], qdd[r])[:6], qdd[r][order]]
        fe = pin_world_loads(pm, pd, qp, fext[r], joint_of)
        ref = np.empty(n + 6)
        ref[idx] = from_pin_tau(pin.rnea(pm, pd, qp, vp, ap, fe))
        assert rel(out[r], ref) < TOL
        Mp = pin_full_mass(pm, pd, qp)[np.ix_(P, P)]  # base swapped, joints in pin order
        Mref = np.empty_like(Mp)
        Mref[np.ix_(idx, idx)] = Mp
        assert rel(Mq[r], Mref) < TOL
        t = out[r] + 0.5
        tp = np.r_[t[3:6], t[:3], t[6:][order]]
        a = pin.aba(pm, pd, qp, vp, tp, fe)
        aref = np.empty(n + 6)
        aref[idx] = np.r_[a[3:6], a[:3], a[6:]]
        assert rel(fd[r], aref) < TOL
    # The tip wrench: the same as minus it, as a load on the tip link.
    one = rnea.BaseState(bs.pose[0], bs.twist[0], bs.dtwist[0])
    a = rnea.inverse_dynamics(model, q[0], qd[0], qdd[0], ftip, base=one)
    ne = rnea.newton_euler(model, q[0], qd[0], qdd[0], base=one)
    # T_{i,s} composed along the tree from the base's dump T_{b,s}; T_{n+1,s} from the tip's.
    X = [ne.T[0]]
    for i in range(n):
        X.append(ne.T[i + 1] @ X[model.parent[i] + 1])
    T_tip_s = model.T_tip_n @ X[model.tip_link + 1]
    fe = np.zeros((n + 1, 6))
    fe[model.tip_link + 1] = -lie.adjoint(T_tip_s).T @ ftip
    b = rnea.inverse_dynamics(model, q[0], qd[0], qdd[0], base=one, fext=fe)
    assert rel(b, a) < 1e-11


# ---------------------------------------------------------------------------------------
# MuJoCo's mj_inverse on gymnasium's ant (free root)


def test_ant_matches_mujoco_inverse():
    mujoco, mm = rigid_ant()
    md = mujoco.MjData(mm)
    model = from_mujoco(mm)
    assert model.nv == mm.nv
    N = 6
    bs, q, qd, qdd = states(model.n, N, 5)
    out = rnea.inverse_dynamics(model, q, qd, qdd, base=bs)
    worst = 0.0
    for r in range(N):
        w, v = bs.twist[r, :3], bs.twist[r, 3:]
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, bs.pose[r, 3:])
        R = R.reshape(3, 3)
        # The free joint: linear velocity in {s}, angular in {b} (conventions.md).
        md.qpos[:] = np.r_[bs.pose[r], q[r]]
        md.qvel[:] = np.r_[R @ v, w, qd[r]]
        md.qacc[:] = np.r_[R @ (bs.dtwist[r, 3:] + np.cross(w, v)), bs.dtwist[r, :3], qdd[r]]
        mujoco.mj_inverse(mm, md)
        f = md.qfrc_inverse
        ref = np.r_[f[3:6], R.T @ f[:3], f[6:]]
        worst = max(worst, rel(out[r], ref))
    assert worst < TOL


# ---------------------------------------------------------------------------------------
# Identities


@pytest.mark.parametrize(("seed", "n"), [(1, 1), (2, 4), (3, 9), (4, 15)])
def test_a_fixed_robot_described_as_floating_and_held_still(seed, n):
    """Base at the identity, at rest: the joint torques are the fixed robot's bit for bit
    (Vdot_0 = (0, -R^T g) = (0, -g) exactly), and the residual is the base reaction: the
    base's and every link's inertial wrench minus gravity, moved to {b} (whole-body
    Newton-Euler), and the tip wrench."""
    tree = random_tree(seed, n)
    fixed = tree.model()
    mass, com, inertia = random_base(seed)
    model = rnea.from_dict(floating_tree_dict(tree, (mass, com, inertia)))
    _, q, qd, qdd = states(n, 70, seed)
    ftip = np.random.default_rng(seed).normal(0, 3, (70, 6))
    still = rnea.BaseState()
    for c in (True, False):
        a = rnea.inverse_dynamics(fixed, q, qd, qdd, ftip, compiled=c)
        b = rnea.inverse_dynamics(model, q, qd, qdd, ftip, base=still, compiled=c)
        assert np.array_equal(b[:, 6:], a)
    ne = rnea.newton_euler(fixed, q[:5], qd[:5], qdd[:5], ftip[:5])
    res = rnea.inverse_dynamics(model, q[:5], qd[:5], qdd[:5], ftip[:5])[:, :6]
    Gb = model.base_G
    g = fixed.gravity
    for r in range(5):
        total = Gb @ np.r_[0, 0, 0, -g]  # the base's weight, held
        X = []
        for i in range(n):  # T_{i,0} along the tree
            Ti = ne.T[r, i]
            X.append(Ti if fixed.parent[i] < 0 else Ti @ X[fixed.parent[i]])
            V, Vd = ne.V[r, i], ne.Vdot[r, i]
            own = fixed.G[i] @ Vd - lie.ad(V).T @ (fixed.G[i] @ V)
            total = total + lie.adjoint(X[i]).T @ own
        T_tip_0 = fixed.T_tip_n @ X[fixed.tip_link]
        total = total + lie.adjoint(T_tip_0).T @ ftip[r]
        assert rel(res[r], total) < 1e-12


@pytest.mark.parametrize(("seed", "n"), [(5, 3), (6, 8), (7, 14)])
def test_the_static_residual_is_the_weight(seed, n):
    """At rest, anywhere: the residual force is -m_total R_sb^T g (holding the weight up)
    and the moment c_b x f, c_b the centre of mass in {b} (Pinocchio's centerOfMass)."""
    _, _, model, pm, order = tree_case(seed, n)
    pd = pm.createData()
    bs, q, _, _ = states(n, 5, seed)
    z = np.zeros_like(q)
    for base in (rnea.BaseState(bs.pose), None):
        out = rnea.inverse_dynamics(model, q, z, z, base=base)
        poses = bs.pose if base is not None else np.tile([0, 0, 0, 1, 0, 0, 0.0], (5, 1))
        for r in range(5):
            qw, qx, qy, qz = poses[r, 3:]
            R = np.array(
                [
                    [1 - 2 * (qy**2 + qz**2), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                    [2 * (qx * qy + qz * qw), 1 - 2 * (qx**2 + qz**2), 2 * (qy * qz - qx * qw)],
                    [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx**2 + qy**2)],
                ]
            )
            f = -model.total_mass() * R.T @ model.gravity
            weight = model.total_mass() * np.linalg.norm(model.gravity)
            assert np.abs(out[r, 3:6] - f).max() < 1e-12 * weight
            qp = np.r_[poses[r, :3], poses[r, 4:], poses[r, 3], q[r][order]]
            c_b = R.T @ (pin.centerOfMass(pm, pd, qp) - poses[r, :3])
            assert np.abs(out[r, :3] - np.cross(c_b, f)).max() < 1e-11 * weight


@pytest.mark.parametrize(("seed", "n"), [(8, 5), (9, 12)])
def test_a_base_held_by_its_residual_needs_none(seed, n):
    """A consistent motion with its exact loads: the residual, moved to {s} and put on the
    base as a load (or on any link: a wrench in {s} reaches the base whole), leaves a
    residual of 1e-9 of the weight; on the base it leaves the joint torques as they were."""
    _, _, model, _, _ = tree_case(seed, n)
    bs, q, qd, qdd = states(n, 6, seed)
    out = rnea.inverse_dynamics(model, q, qd, qdd, base=bs)
    ne = rnea.newton_euler(model, q, qd, qdd, base=bs)
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    for k in (0, n):  # the base, the last link
        fext = np.zeros((6, n + 1, 6))
        for r in range(6):
            # T_{b,s} is the base's dump; a wrench F in {b} is Ad_{T_{b,s}}^T F in {s}.
            fext[r, k] = lie.adjoint(ne.T[r, 0]).T @ out[r, :6]
        held = rnea.inverse_dynamics(model, q, qd, qdd, base=bs, fext=fext)
        assert np.abs(held[:, :6]).max() < 1e-9 * weight
        if k == 0:
            assert rel(held[:, 6:], out[:, 6:]) < 1e-12


@pytest.mark.parametrize(("seed", "n"), [(10, 2), (11, 7), (12, 13)])
def test_forward_dynamics_inverts_inverse_dynamics(seed, n):
    _, _, model, _, _ = tree_case(seed, n)
    d = model.to_dict()
    for link in d["links"][::2]:
        link["armature"], link["viscous"], link["coulomb"] = 0.05, 0.3, 0.7
    model = rnea.from_dict(d)
    bs, q, qd, qdd = states(n, 9, seed)
    fext = np.random.default_rng(seed).normal(0, 5, (9, n + 1, 6))
    for c in (True, False):
        out = rnea.inverse_dynamics(model, q, qd, qdd, base=bs, fext=fext, compiled=c)
        acc = rnea.forward_dynamics(model, q, qd, out, base=bs, fext=fext, compiled=c)
        assert rel(acc, np.c_[bs.dtwist, qdd]) < 1e-9
    # tau (N, n) alone: no wrench on the base.
    out = rnea.inverse_dynamics(model, q, qd, qdd, base=bs)
    free = rnea.forward_dynamics(model, q, qd, out[:, 6:], base=bs)
    again = rnea.inverse_dynamics(
        model, q, qd, qdd=free[:, 6:], base=rnea.BaseState(bs.pose, bs.twist, free[:, :6])
    )
    assert np.abs(again[:, :6]).max() < 1e-9 * model.total_mass() * 9.81 * 10
    assert rel(again[:, 6:], out[:, 6:]) < 1e-9


def test_mass_matrix_is_symmetric_positive_definite_and_pose_free():
    _, _, model, _, _ = tree_case(13, 9)
    _, q, _, _ = states(9, 4, 1)
    Mq = rnea.mass_matrix(model, q)
    assert Mq.shape == (4, 15, 15)
    assert rel(Mq, Mq.transpose(0, 2, 1)) < 1e-13
    assert (np.linalg.eigvalsh(Mq) > 0).all()
    # The base block is the whole robot's inertia about {b} (the composite rigid body).
    assert abs(Mq[0, 3, 3] - model.total_mass()) < 1e-12 * model.total_mass()


# ---------------------------------------------------------------------------------------
# The compiled core's bits across instruction sets (against the reference: test_compiled.py)


def test_every_isa_gives_the_same_bits_with_a_floating_base():
    _, _, model, _, _ = tree_case(31, 9)
    bs, q, qd, qdd = states(9, 70, 4)
    fext = np.random.default_rng(1).normal(0, 5, (70, 10, 6))
    chosen = _core.isa()
    try:
        out = []
        for isa in _core.isas():
            assert _core._use_isa(isa)
            r = rnea.newton_euler(model, q, qd, qdd, base=bs, fext=fext)
            out.append([getattr(r, f) for f in FIELDS] + [rnea.mass_matrix(model, q[:5])])
        for other in out[1:]:
            assert all(np.array_equal(x, y) for x, y in zip(out[0], other))
    finally:
        _core._use_isa(chosen)


def test_dumps_put_the_base_first():
    _, _, model, _, _ = tree_case(41, 4)
    bs, q, qd, qdd = states(4, 3, 2)
    r = rnea.newton_euler(model, q, qd, qdd, base=bs)
    assert r.tau.shape == (3, 10)
    assert r.T.shape == (3, 5, 4, 4)
    assert r.F.shape == (3, 5, 6)
    assert np.array_equal(r.V[:, 0], bs.twist)
    assert np.array_equal(r.F[:, 0], r.tau[:, :6])
    x, y, z = bs.pose[0, :3]
    T_sb = lie.inv_se3(r.T[0, 0])
    assert np.allclose(T_sb[:3, 3], [x, y, z], atol=1e-14)
    g_b = T_sb[:3, :3].T @ model.gravity
    assert np.allclose(r.Vdot[:, 0, :3], bs.dtwist[:, :3], atol=0)
    assert np.allclose(r.Vdot[0, 0, 3:], bs.dtwist[0, 3:] - g_b, rtol=0, atol=1e-13)


# ---------------------------------------------------------------------------------------
# The description and the errors


def test_yaml_base_link_forms_agree_and_round_trip():
    tree = random_tree(51, 5)
    mass, com, inertia = random_base(51)
    with_com = rnea.from_dict(floating_tree_dict(tree, (mass, com, inertia)))
    T = np.eye(4)
    T[:3, 3] = -com
    Ad = lie.adjoint(T)
    G = Ad.T @ lie.spatial_inertia(mass, inertia) @ Ad
    d = floating_tree_dict(tree, (mass, com, inertia))
    d["base_link"] = {"name": "trunk", "G": G.tolist()}
    with_G = rnea.from_dict(d)
    assert np.allclose(with_G.base_G, with_com.base_G, rtol=0, atol=1e-14)
    assert not with_G.warnings  # a base's G off its centre of mass is expected
    again = rnea.from_dict(with_com.to_dict())
    assert again.floating
    assert again.base_name == "trunk"
    assert np.array_equal(again.base_G, with_com.base_G)
    assert not again.base_G.flags.writeable
    # Links may name the base by the base link's name.
    d = floating_tree_dict(tree, (mass, com, inertia))
    for link in d["links"]:
        if link.get("parent") == "base":
            link["parent"] = "trunk"
    assert rnea.from_dict(d).parent.tolist() == with_com.parent.tolist()
    # A fixed model is unchanged: no new keys, nv = n.
    fixed = tree.model()
    assert not fixed.floating
    assert fixed.nv == fixed.n
    assert fixed.base_G is None
    assert "base" not in fixed.to_dict()
    assert "base_link" not in fixed.to_dict()


def test_bad_base_descriptions_are_one_line_errors():
    tree = random_tree(52, 3)
    base = random_base(52)
    d = floating_tree_dict(tree, base)
    d["base"] = "flying"
    assert "base" in robot_error(d)
    assert "floating" in robot_error(d)
    d = floating_tree_dict(tree, base)
    d.pop("base_link")
    assert "base_link" in robot_error(d)
    d = floating_tree_dict(tree, base)
    d.pop("base")
    assert "base: floating" in robot_error(d)
    d = floating_tree_dict(tree, base)
    d["base_link"]["G"] = np.eye(6).tolist()
    assert "com" in robot_error(d)
    d = floating_tree_dict(tree, base)
    d["base_link"]["mas"] = 1.0
    assert "did you mean 'mass'" in robot_error(d)
    d = floating_tree_dict(tree, base)
    d["links"][1]["name"] = "trunk"
    assert "links[1].name" in robot_error(d)


def test_bad_base_inputs_are_one_clear_error():
    _, _, model, _, _ = tree_case(53, 4)
    bs, q, qd, qdd = states(4, 5, 3)
    fixed = random_tree(53, 4).model()
    with pytest.raises(RneaError, match="fixed base"):
        rnea.inverse_dynamics(fixed, q, qd, qdd, base=bs)
    pose = bs.pose.copy()
    pose[3, 3:] *= 1.00001
    with pytest.raises(RneaError, match=r"row 3 has norm 1\.00001"):
        rnea.inverse_dynamics(model, q, qd, qdd, base=rnea.BaseState(pose))
    for bad, what in (
        (rnea.BaseState(np.zeros((5, 6))), r"pose must have shape \(5, 7\)"),
        (rnea.BaseState(twist=np.zeros((4, 6))), r"twist must have shape \(5, 6\)"),
        ({"pose": bs.pose, "accel": 0}, "unknown keys"),
        (rnea.BaseState(dtwist=np.full(6, np.nan)), "dtwist is not finite in row 0"),
    ):
        with pytest.raises(RneaError, match=what):
            rnea.inverse_dynamics(model, q, qd, qdd, base=bad)
    with pytest.raises(RneaError, match=r"fext must have shape \(5, 5, 6\) or \(5, 6\)"):
        rnea.inverse_dynamics(model, q, qd, qdd, base=bs, fext=np.zeros((5, 4, 6)))
    with pytest.raises(RneaError, match=r"tau must have shape \(5, 4\) or \(5, 10\)"):
        rnea.forward_dynamics(model, q, qd, np.zeros((5, 7)), base=bs)
    with pytest.raises(RneaError, match="fixed base"):
        rnea.simulate(random_tree(53, 4).model(), [0.0, 0.01], np.zeros((2, 4)), q[0], base=bs)
    # A tuple (pose, twist, dtwist) and one row for all rows.
    a = rnea.inverse_dynamics(model, q, qd, qdd, base=(bs.pose[0], bs.twist[0], bs.dtwist[0]))
    b = rnea.inverse_dynamics(
        model, q[0], qd[0], qdd[0], base=rnea.BaseState(bs.pose[0], bs.twist[0], bs.dtwist[0])
    )
    assert a.shape == (5, 10)
    assert b.shape == (10,)
    assert np.array_equal(a[0], b)


# ---------------------------------------------------------------------------------------
# Simulation on SE(3)


def sim_case(seed, n):
    _, _, model, pm, order = tree_case(seed, n)
    rng = np.random.default_rng(seed)
    start = rnea.BaseState(random_pose(rng, 1)[0], rng.normal(0, 1.5, 6))
    return model, pm, order, start, rng.uniform(-1, 1, n), rng.normal(0, 1, n), rng


@pytest.mark.parametrize(("seed", "n"), [(61, 3), (62, 8)])
def test_a_free_robot_keeps_its_energy_and_its_centre_of_mass_falls_freely(seed, n):
    """No torques, no loads: without gravity the kinetic energy (1/2 u^T M u, u = (V_b,
    qd)) is constant; with gravity the centre of mass (Pinocchio's, from the simulated
    poses and joints) follows c0 + v0 t + g t^2 / 2 whatever the joints do."""
    model, pm, order, start, q0, qd0, _ = sim_case(seed, n)
    pd = pm.createData()
    t = np.linspace(0.0, 0.3, 7)
    free = rnea.simulate(model, t, np.zeros((7, n)), q0, qd0, base=start, dt=0.005, gravity=False)
    u = np.c_[free.twist, free.qd]
    Mq = rnea.mass_matrix(model, free.q)
    energy = 0.5 * np.einsum("ri,rij,rj->r", u, Mq, u)
    assert np.abs(energy - energy[0]).max() < 1e-8 * energy[0]
    falling = rnea.simulate(model, t, np.zeros((7, n)), q0, qd0, base=start, dt=0.002)
    com = []
    for r in range(7):
        p = falling.pose[r]
        qp = np.r_[p[:3], p[4:], p[3], falling.q[r][order]]
        vp = np.r_[falling.twist[r, 3:], falling.twist[r, :3], falling.qd[r][order]]
        com.append((pin.centerOfMass(pm, pd, qp, vp).copy(), pd.vcom[0].copy()))
    c0, v0 = com[0]
    for r in range(7):
        expect = c0 + v0 * t[r] + 0.5 * model.gravity * t[r] ** 2
        assert np.abs(com[r][0] - expect).max() < 1e-10
    assert np.abs(np.linalg.norm(falling.pose[:, 3:], axis=1) - 1.0).max() < 1e-14


@pytest.mark.parametrize(("seed", "n"), [(63, 2), (64, 7)])
def test_simulated_motion_gives_back_its_torques_and_compiled_is_the_reference(seed, n):
    model, _, _, start, q0, qd0, rng = sim_case(seed, n)
    d = model.to_dict()
    d["links"][0]["viscous"] = 0.4
    d["links"][-1]["coulomb"] = 0.3
    model = rnea.from_dict(d)
    t = np.cumsum(rng.uniform(0.002, 0.01, 6)) - 0.002
    tau = rng.normal(0, 2, (6, n + 6))
    ftip = rng.normal(0, 3, (6, 6))
    fext = rng.normal(0, 3, (6, n + 1, 6))
    for fe in (None, fext, fext[0]):
        a, b = (
            rnea.simulate(
                model, t, tau, q0, qd0, base=start, dt=0.003, ftip=ftip, fext=fe, compiled=c
            )
            for c in (True, False)
        )
        for f in ("q", "qd", "qdd", "pose", "twist"):  # solves in another order: to rounding
            assert rel(getattr(a, f), getattr(b, f)) <= 1e-10, f
    sim = a
    again = rnea.inverse_dynamics(
        model,
        sim.q,
        sim.qd,
        sim.qdd[:, 6:],
        ftip,
        fext=fext[0],
        base=rnea.BaseState(sim.pose, sim.twist, sim.qdd[:, :6]),
    )
    assert rel(again, tau) < 1e-9
    assert sim.pose.shape == (6, 7)
    assert sim.twist.shape == (6, 6)
    assert sim.qdd.shape == (6, n + 6)
