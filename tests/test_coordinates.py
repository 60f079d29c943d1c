"""The coordinates of a model (rnea.model.coordinates): trivial for today's robots, the map
of mimic joints to kernel rows, chains and cycles of mimics, the YAML ``mimic`` key; and the
algorithms on ball joints' coordinates (rnea.kernel.reduced) against MuJoCo."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from floating_models import random_pose

import rnea
from rnea.errors import RobotError
from rnea.model.coordinates import Coordinates, Mimic


def test_todays_robots_have_trivial_coordinates():
    model = rnea.load_robot("ur5")
    c = model.coordinates
    assert c.trivial
    assert c.n == c.nq == c.nv == model.n
    assert c.names == model.joint_names
    np.testing.assert_array_equal(c.P, np.eye(model.n))
    q = np.ones((3, model.n))
    assert c.kernel_rows(q, q, q) == (q, q, q)  # the same arrays: today's paths
    assert c.user_forces(q) is q


def test_a_chain_of_mimics_composes():
    # j2 = 2 j1 + 0.1; j4 = -j2 + 0.5 = -2 j1 + 0.4; j5 = 3 j4 (a mimic of a mimic of a mimic)
    mimic = [Mimic(1, 0, 2.0, 0.1), Mimic(3, 1, -1.0, 0.5), Mimic(4, 3, 3.0, 0.0)]
    c = Coordinates.build(5, ["j1", "j2", "j3", "j4", "j5"], mimic)
    assert not c.trivial
    assert c.nq == c.nv == 2
    assert c.names == ("j1", "j3")
    q = np.array([[0.7, -0.2], [1.5, 3.0]])
    qd = np.array([[0.3, 0.4], [-1.0, 2.0]])
    q_k, qd_k, qdd_k = c.kernel_rows(q, qd, 2 * qd)
    a = q[:, 0]
    expect = np.stack([a, 2 * a + 0.1, q[:, 1], -2 * a + 0.4, 3 * (-2 * a + 0.4)], axis=1)
    np.testing.assert_allclose(q_k, expect, rtol=0, atol=1e-15)
    np.testing.assert_allclose(qd_k, qd @ c.P.T)
    np.testing.assert_allclose(qdd_k, 2 * qd_k)
    np.testing.assert_allclose(c.P[:, 0], [1, 2, 0, -2, -6])
    tau_k = np.arange(10.0).reshape(2, 5)
    np.testing.assert_allclose(c.user_forces(tau_k), tau_k @ c.P)
    one = c.kernel_rows(q[0])[0]
    assert one.shape == (5,)


def test_mimic_cycles_and_self_are_errors():
    with pytest.raises(RobotError, match="cycle"):
        Coordinates.build(3, ["a", "b", "c"], [Mimic(1, 2, 1, 0), Mimic(2, 1, 1, 0)])
    with pytest.raises(RobotError, match="itself"):
        Coordinates.build(2, ["a", "b"], [Mimic(1, 1, 1, 0)])


def _ur5_with(mimic: dict, link: int = 2) -> dict:
    d = rnea.load_robot("ur5").to_dict()
    d["links"][link]["mimic"] = mimic
    return d


def test_yaml_mimic_key_round_trips():
    d = _ur5_with({"joint": "shoulder_lift_joint", "multiplier": -0.5, "offset": 0.25})
    model = rnea.from_dict(d)
    assert model.coordinates.mimics == (Mimic(2, 1, -0.5, 0.25),)
    assert "elbow_joint" not in model.coordinates.names
    again = rnea.from_dict(model.to_dict())
    assert again.coordinates.mimics == model.coordinates.mimics


@pytest.mark.parametrize(
    ("mimic", "fragment"),
    [
        ({"joint": "shoulder_lift"}, "did you mean 'shoulder_lift_joint'"),
        ({"joint": "elbow_joint"}, "itself"),
        ({"joint": "shoulder_lift_joint", "ratio": 2}, "unknown key 'ratio'"),
        ("shoulder_lift_joint", "expected a mapping"),
        ({"joint": "shoulder_lift_joint", "multiplier": "x"}, "links[2].mimic.multiplier"),
    ],
)
def test_bad_mimic_keys_are_one_line_errors(mimic, fragment):
    with pytest.raises(RobotError) as err:
        rnea.from_dict(_ur5_with(mimic), "arm.yaml")
    text = str(err.value)
    assert fragment in text
    assert "\n" not in text
    assert "arm.yaml" in text


def test_a_cycle_of_mimics_in_yaml_is_one_line(workdir, fails):
    d = _ur5_with({"joint": "wrist_1_joint"})
    d["links"][3]["mimic"] = {"joint": "elbow_joint", "multiplier": 2.0}
    with pytest.raises(RobotError) as err:
        rnea.from_dict(d, "arm.yaml")
    assert "mimic joints form a cycle (elbow_joint -> wrist_1_joint -> elbow_joint)" in str(
        err.value
    )
    import yaml

    Path("arm.yaml").write_text(yaml.safe_dump(d))
    fails(["check", "arm.yaml"], "arm.yaml", "cycle")


def test_a_master_may_come_after_its_mimic():
    """shoulder_pan follows wrist_2 (a later joint): the kernel rows and the torques are the
    plain arm's at the mimicked positions, the master's torque with the mimic's added."""
    d = _ur5_with({"joint": "wrist_2_joint", "multiplier": 0.5, "offset": -0.2}, link=0)
    model, arm = rnea.from_dict(d), rnea.load_robot("ur5")
    c = model.coordinates
    assert c.mimics == (Mimic(0, 4, 0.5, -0.2),)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.normal(size=(4, 5)) for _ in range(3))
    q_k, qd_k, qdd_k = c.kernel_rows(q, qd, qdd)
    np.testing.assert_array_equal(q_k[:, 1:], q)
    np.testing.assert_allclose(q_k[:, 0], 0.5 * q[:, 3] - 0.2)
    full = rnea.inverse_dynamics(arm, q_k, qd_k, qdd_k)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    np.testing.assert_allclose(tau[:, [0, 1, 2, 4]], full[:, [1, 2, 3, 5]], rtol=1e-13)
    np.testing.assert_allclose(tau[:, 3], full[:, 4] + 0.5 * full[:, 0], rtol=1e-13)


def test_a_floating_base_with_mimic_joints_keeps_its_kinetic_energy():
    """Zero gravity and torque: the floating arm with a mimic joint coasts, its kinetic
    energy 1/2 V^T M V constant (the base pose on SE(3), the joints in their chart)."""
    d = _ur5_with({"joint": "shoulder_lift_joint", "multiplier": -0.8, "offset": 0.1})
    d.update(base="floating", gravity=[0.0, 0.0, 0.0])
    d["base_link"] = {"mass": 4.0, "inertia": [0.1, 0.2, 0.15]}
    model = rnea.from_dict(d)
    t = np.linspace(0.0, 0.4, 5)
    pose0 = np.r_[0.1, -0.2, 0.3, 0.9, 0.1, -0.3, 0.2]
    pose0[3:] /= np.linalg.norm(pose0[3:])
    base = rnea.BaseState(pose0, [0.5, -0.3, 0.8, 0.2, 0.1, -0.4])
    qd0 = np.array([1.0, -0.5, 0.7, 0.3, -1.2])
    sim = rnea.simulate(model, t, np.zeros((5, 5)), np.full(5, 0.2), qd0, base=base, dt=1e-3)
    assert sim.pose.shape == (5, 7)
    assert sim.qdd.shape == (5, 11)
    V = np.concatenate([sim.twist, sim.qd], axis=1)
    energy = 0.5 * np.einsum("ni,nij,nj->n", V, rnea.mass_matrix(model, sim.q), V)
    assert np.ptp(energy) < 1e-9 * energy.max()
    assert np.abs(sim.pose[-1] - pose0).max() > 0.1  # it moved
    back = rnea.inverse_dynamics(
        model,
        sim.q,
        sim.qd,
        sim.qdd[:, 6:],
        base=rnea.BaseState(sim.pose, sim.twist, sim.qdd[:, :6]),
    )
    np.testing.assert_allclose(back, 0.0, atol=1e-9)  # a free body: no residual, no torque


# ---------------------------------------------------------------------------------------
# Ball joints: every algorithm on the quaternion coordinates, against MuJoCo (constraints
# off), finite differences on the rotation manifold, the regressor identity and energy.

DATA = Path(__file__).resolve().parent / "data"
BALL_MODELS = ("ball_chain.xml", "ball_humanoid.xml")


def _ball_rows(model, N, seed):
    rng = np.random.default_rng(seed)
    c = model.coordinates
    q = rng.uniform(-1.0, 1.0, size=(N, c.nq))
    for b in c.balls:
        q[:, b.q0 : b.q0 + 4] /= np.linalg.norm(q[:, b.q0 : b.q0 + 4], axis=1, keepdims=True)
    return q, rng.normal(size=(N, c.nv)), rng.normal(size=(N, c.nv))


class MuJoCo:
    """A MuJoCo model with constraints off and rnea's coordinate columns in its qpos/qvel."""

    def __init__(self, path, model):
        mujoco = pytest.importorskip("mujoco")
        self.mj = mujoco
        self.m = mujoco.MjModel.from_xml_path(str(path))
        self.m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
        self.d = mujoco.MjData(self.m)
        qpos, dof = [], []
        for j in model.coordinates.joints:
            k = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_JOINT, j.name)
            width = 4 if j.kind == "ball" else 1
            qpos += range(self.m.jnt_qposadr[k], self.m.jnt_qposadr[k] + width)
            dof += range(self.m.jnt_dofadr[k], self.m.jnt_dofadr[k] + width - (j.kind == "ball"))
        self.qpos, self.dof = np.array(qpos), np.array(dof)

    def set(self, q, v):
        self.d.qpos[self.qpos] = q
        self.d.qvel[self.dof] = v

    def mass_matrix(self, q):
        self.set(q, np.zeros(self.dof.size))
        self.mj.mj_forward(self.m, self.d)
        M = np.zeros((self.m.nv, self.m.nv))
        self.mj.mj_fullM(self.m, self.d, M)
        return M[np.ix_(self.dof, self.dof)]

    def forward(self, q, v, tau):
        self.set(q, v)
        self.d.qfrc_applied[self.dof] = tau
        self.mj.mj_forward(self.m, self.d)
        return self.d.qacc[self.dof].copy()


@pytest.mark.parametrize("name", BALL_MODELS)
def test_ball_mass_matrix_and_forward_dynamics_match_mujoco(name):
    model = rnea.load_robot(DATA / name)
    assert model.coordinates.balls
    mj = MuJoCo(DATA / name, model)
    q, qd, tau = _ball_rows(model, 6, seed=11)
    M = rnea.mass_matrix(model, q)
    qdd = rnea.forward_dynamics(model, q, qd, tau)
    for r in range(6):
        np.testing.assert_allclose(M[r], mj.mass_matrix(q[r]), rtol=0, atol=1e-9)
        want = mj.forward(q[r], qd[r], tau[r])
        np.testing.assert_allclose(qdd[r], want, rtol=0, atol=1e-9 * max(1.0, np.abs(want).max()))
    # The split of the torques: M qdd + c + g = tau (no joint terms on these models).
    parts = np.einsum("nij,nj->ni", M, qdd) + rnea.bias_torques(model, q, qd)
    parts += rnea.gravity_torques(model, q)
    np.testing.assert_allclose(parts, tau, rtol=0, atol=1e-9)


def _plus(model, q, dv):
    """q (x) exp(dv) for the balls, q + dv for the scalar joints."""
    from rnea.model import ball

    q = q.copy()
    for j in model.coordinates.joints:
        if j.kind == "ball":
            q[:, j.q0 : j.q0 + 4] = ball.integrate(q[:, j.q0 : j.q0 + 4], dv[:, j.v0 : j.v0 + 3], 1)
        else:
            q[:, j.q0] += dv[:, j.v0]
    return q


@pytest.mark.parametrize("name", BALL_MODELS)
def test_ball_derivatives_match_differences_on_the_manifold(name):
    model = rnea.load_robot(DATA / name)
    q, qd, qdd = _ball_rows(model, 3, seed=12)
    d = rnea.id_derivatives(model, q, qd, qdd)
    nv = model.coordinates.nv
    eps = 1e-6
    dq, dqd = np.empty((3, nv, nv)), np.empty((3, nv, nv))
    for k in range(nv):
        e = np.zeros((3, nv))
        e[:, k] = eps
        up = rnea.inverse_dynamics(model, _plus(model, q, e), qd, qdd)
        down = rnea.inverse_dynamics(model, _plus(model, q, -e), qd, qdd)
        dq[:, :, k] = (up - down) / (2 * eps)
        up = rnea.inverse_dynamics(model, q, qd + e, qdd)
        dqd[:, :, k] = (up - rnea.inverse_dynamics(model, q, qd - e, qdd)) / (2 * eps)
    scale = max(1.0, np.abs(dq).max())
    np.testing.assert_allclose(d.dtau_dq, dq, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(d.dtau_dqd, dqd, rtol=0, atol=1e-7 * max(1.0, np.abs(dqd).max()))
    np.testing.assert_allclose(d.dtau_dqdd, rnea.mass_matrix(model, q), rtol=0, atol=1e-12)


def test_ball_regressor_drops_the_virtual_links_and_gives_the_torques():
    model = rnea.load_robot(DATA / "ball_humanoid.xml")
    q, qd, qdd = _ball_rows(model, 4, seed=13)
    Y = rnea.regressor(model, q, qd, qdd)
    p = rnea.parameters(model)
    names = rnea.parameter_names(model)
    real = int((~np.asarray(model.virtual)).sum())
    assert p.size == len(names) == 10 * real
    assert Y.shape == (4, model.coordinates.nv, p.size)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    np.testing.assert_allclose(Y @ p, tau, rtol=0, atol=1e-10 * np.abs(tau).max())
    from rnea.kernel.regressor import regressor_names

    rows = {x.split("_", 1)[0] for x in regressor_names(model)}
    assert "Yneck" in rows  # a ball's rows: Yneck_mx_.., by name; a hinge's by number
    assert "Y3" in rows


def test_floating_ball_chain_simulates_as_mujocos_rk4(tmp_path):
    """A free root with ball joints below: the base pose and twist, the quaternions and the
    hinge after 0.2 s of free motion under gravity, against MuJoCo's RK4 from the same state
    (its free joint's qvel is (v in {s}, w in {b}); ours the body twist (w, v) in {b})."""
    mujoco = pytest.importorskip("mujoco")
    text = (DATA / "ball_chain.xml").read_text()
    text = text.replace('<joint name="s1" type="ball" pos="0.02 -0.01 0.03"/>', "<freejoint/>")
    path = tmp_path / "free_balls.xml"
    path.write_text(text)
    model = rnea.load_robot(path)
    assert model.floating
    c = model.coordinates
    q0, qd0, _ = _ball_rows(model, 1, seed=15)
    pose0 = np.r_[0.1, 0.2, 1.0, 0.8, -0.2, 0.4, 0.1]
    pose0[3:] /= np.linalg.norm(pose0[3:])
    twist0 = np.array([0.4, -0.6, 0.3, 0.2, -0.1, 0.5])
    t = np.linspace(0.0, 0.2, 3)
    sim = rnea.simulate(
        model, t, np.zeros((3, c.nv)), q0[0], qd0[0], base=rnea.BaseState(pose0, twist0), dt=1e-3
    )
    mj = MuJoCo(path, model)
    mj.m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    mj.m.opt.timestep = 1e-3
    R0 = rnea.model.ball.rotation(pose0[None, 3:])[0]
    mj.set(q0[0], qd0[0])
    mj.d.qpos[:7] = pose0
    mj.d.qvel[:6] = np.r_[R0 @ twist0[3:], twist0[:3]]
    for _ in range(200):
        mujoco.mj_step(mj.m, mj.d)
    R = rnea.model.ball.rotation(mj.d.qpos[None, 3:7])[0]
    np.testing.assert_allclose(sim.pose[-1], mj.d.qpos[:7], rtol=0, atol=1e-9)
    np.testing.assert_allclose(sim.twist[-1], np.r_[mj.d.qvel[3:6], R.T @ mj.d.qvel[:3]], atol=1e-9)
    np.testing.assert_allclose(sim.q[-1], mj.d.qpos[mj.qpos], rtol=0, atol=1e-9)
    np.testing.assert_allclose(sim.qd[-1], mj.d.qvel[mj.dof], rtol=0, atol=1e-9)


def test_ball_simulation_keeps_energy_and_unit_quaternions():
    """A free ball chain under gravity: the energy (1/2 v^T M v from the mass matrix, the
    potential from the work of gravity, -g . sum m_i c_i) stays, the quaternions are unit, and
    MuJoCo's own RK4 agrees."""
    mujoco = pytest.importorskip("mujoco")
    path = DATA / "ball_chain.xml"
    model = rnea.load_robot(path)
    c = model.coordinates
    q0, qd0, _ = _ball_rows(model, 1, seed=14)
    t = np.linspace(0.0, 0.3, 4)
    sim = rnea.simulate(model, t, np.zeros((4, c.nv)), q0[0], qd0[0], dt=1e-3)
    for b in c.balls:
        np.testing.assert_allclose(np.linalg.norm(sim.q[:, b.q0 : b.q0 + 4], axis=1), 1, atol=1e-12)
    mj = MuJoCo(path, model)
    energy = []
    for r in range(4):
        mj.set(sim.q[r], sim.qd[r])
        mujoco.mj_forward(mj.m, mj.d)
        mujoco.mj_energyPos(mj.m, mj.d)
        mujoco.mj_energyVel(mj.m, mj.d)
        energy.append(mj.d.energy.sum())
    kinetic = 0.5 * np.einsum("ni,nij,nj->n", sim.qd, rnea.mass_matrix(model, sim.q), sim.qd)
    np.testing.assert_allclose(kinetic[-1], mj.d.energy[1], rtol=1e-9)
    assert np.ptp(energy) < 5e-8 * max(1.0, np.abs(energy).max())
    # MuJoCo's RK4 from the same state, the same step.
    mj.m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    mj.m.opt.timestep = 1e-3
    mj.set(q0[0], qd0[0])
    mj.d.time = 0.0
    for _ in range(300):
        mujoco.mj_step(mj.m, mj.d)
    np.testing.assert_allclose(mj.d.qvel[mj.dof], sim.qd[-1], rtol=0, atol=1e-10)
    np.testing.assert_allclose(mj.d.qpos[mj.qpos], sim.q[-1], rtol=0, atol=1e-10)


def test_floating_ball_chain_derivatives_regressor_and_reference(tmp_path):
    """A free root over ball joints: d tau / d (pose, q) by differences on SE(3) x the
    rotations (the base turned as T exp([xi]), xi in {b}), the regressor's identity with the
    base's ten parameters first, and the Python reference kernel's torques."""
    from rnea.model import ball, lie

    text = (DATA / "ball_chain.xml").read_text()
    text = text.replace('<joint name="s1" type="ball" pos="0.02 -0.01 0.03"/>', "<freejoint/>")
    path = tmp_path / "free_balls.xml"
    path.write_text(text)
    model = rnea.load_robot(path)
    nv = model.coordinates.nv
    q, qd, qdd = _ball_rows(model, 2, seed=16)
    rng = np.random.default_rng(17)
    pose = random_pose(rng, 2)
    twist, dtwist = rng.normal(size=(2, 6)), rng.normal(size=(2, 6))

    def tau(pose, q):
        return rnea.inverse_dynamics(model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist))

    def turned(pose, xi):
        T = lie.pose_matrices(pose) @ lie.exp_se3(xi)
        out = np.concatenate([T[:, :3, 3], ball.integrate(pose[:, 3:], xi[:, :3], 1.0)], 1)
        np.testing.assert_allclose(ball.rotation(out[:, 3:]), T[:, :3, :3], atol=1e-14)
        return out

    d = rnea.id_derivatives(model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist))
    eps = 1e-6
    num = np.empty((2, 6 + nv, 6 + nv))
    for k in range(6 + nv):
        e = np.zeros((2, 6 + nv))
        e[:, k] = eps
        up = tau(turned(pose, e[:, :6]), _plus(model, q, e[:, 6:]))
        down = tau(turned(pose, -e[:, :6]), _plus(model, q, -e[:, 6:]))
        num[:, :, k] = (up - down) / (2 * eps)
    np.testing.assert_allclose(d.dtau_dq, num, rtol=0, atol=1e-7 * np.abs(num).max())
    base = rnea.BaseState(pose, twist, dtwist)
    Y = rnea.regressor(model, q, qd, qdd, base=base)
    p = rnea.parameters(model)
    assert rnea.parameter_names(model)[0] == "0_m"
    np.testing.assert_allclose(Y @ p, tau(pose, q), rtol=0, atol=1e-10 * np.abs(Y @ p).max())
    slow = rnea.inverse_dynamics(model, q, qd, qdd, base=base, compiled=False)
    np.testing.assert_allclose(slow, tau(pose, q), rtol=1e-12, atol=1e-12)
