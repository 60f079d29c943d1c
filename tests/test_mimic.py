"""Mimic joints natively (URDF ``<mimic>``, the YAML ``mimic`` key): every algorithm on the
independent coordinates, against Pinocchio's mimic joints (``buildModelFromUrdf(...,
mimic=True)``), Pinocchio's model without them (the mimic joints' own torques), finite
differences, the regressor identity and the energy of a simulation.

tests/data/urdf/mimic_chain.urdf is a tree whose mimic joints form a chain (j6 mimics j5,
which mimics j3, which mimics j2), with offsets, a negative multiplier and a prismatic
mimic on another branch. Pinocchio takes no mimic of a mimic, so its reference is the same
URDF with the chain resolved by hand (j5 = -0.5 (2 j2 + 0.3) + 0.1 = -j2 - 0.05, j6 = 1.5
j5 - 0.2 = -1.5 j2 - 0.275).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from floating_models import ROBOTS, random_pose

import rnea
from rnea.errors import RobotError
from rnea.model.urdf import import_urdf

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - the test extra installs it
    pin = None

needs_pinocchio = pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")

DATA = Path(__file__).resolve().parent / "data" / "urdf"
CHAIN = DATA / "mimic_chain.urdf"
#: The chain of mimics resolved by hand: each mimic of a mimic as a mimic of j2.
RESOLVED = (
    ('joint="j3" multiplier="-0.5" offset="0.1"', 'joint="j2" multiplier="-1" offset="-0.05"'),
    ('joint="j5" multiplier="1.5" offset="-0.2"', 'joint="j2" multiplier="-1.5" offset="-0.275"'),
)


def _resolved_text() -> str:
    text = CHAIN.read_text()
    for old, new in RESOLVED:
        assert old in text
        text = text.replace(old, new)
    return text


def _pr2() -> Path:
    """example-robot-data's PR2 URDF (installed with Pinocchio), or a skip."""
    path = ROBOTS / "pr2_description" / "urdf" / "pr2.urdf"
    if pin is None or not path.exists():
        pytest.skip("needs Pinocchio and example-robot-data's PR2 (pip install pin)")
    return path


def _rows(model, N, seed):
    rng = np.random.default_rng(seed)
    c = model.coordinates
    return tuple(rng.uniform(-1.5, 1.5, size=(N, w)) for w in (c.nq, c.nv, c.nv))


class Pinocchio:
    """A Pinocchio model and the map of rnea's coordinate rows to its q and v."""

    def __init__(self, pm, names, free=False):
        self.pm, self.data = pm, pm.createData()
        self.joints = [pm.joints[pm.getJointId(name)] for name in names]
        self.free = free
        self.v = np.array([j.idx_v for j in self.joints])

    def q(self, row, base=None):
        out = pin.neutral(self.pm)
        for j, x in zip(self.joints, row):
            if j.nq == 2:  # a continuous joint: (cos, sin)
                out[j.idx_q : j.idx_q + 2] = np.cos(x), np.sin(x)
            else:
                out[j.idx_q] = x
        if base is not None:  # x, y, z, qx, qy, qz, qw
            out[:7] = [*base[:3], *base[4:], base[3]]
        return out

    def vector(self, row, base=None):
        out = np.zeros(self.pm.nv)
        out[self.v] = row
        if base is not None:  # Pinocchio's free-flyer is (v, w)
            out[:6] = [*base[3:], *base[:3]]
        return out

    def joint_part(self, x):
        return x[self.v]


def _mass_matrix(pm, data, q):
    """Pinocchio's M at q from its inverse dynamics, column j = rnea(q, 0, e_j) - rnea(q, 0, 0)
    (its crba of mimic joints, pinocchio 4.1, leaves a later call's lower entries stale)."""
    z = np.zeros(pm.nv)
    g = pin.rnea(pm, data, q, z, z).copy()
    return np.stack([pin.rnea(pm, data, q, z, e) - g for e in np.eye(pm.nv)], axis=1)


def _rel(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() / max(1.0, np.abs(b).max())


@needs_pinocchio
@pytest.mark.parametrize("robot", ["chain", "pr2"])
def test_torques_mass_matrix_and_forward_dynamics_match_pinocchio(robot):
    """tau (rigid and with the joint terms), M and forward dynamics of the independent
    coordinates, to 1e-9, at random states; a master's torque includes its mimics'."""
    if robot == "chain":
        model = rnea.load_robot(CHAIN)
        pm = pin.buildModelFromXML(_resolved_text(), mimic=True)
    else:
        path = _pr2()
        model = rnea.load_robot(path)
        pm = pin.buildModelFromUrdf(str(path), mimic=True)
    c = model.coordinates
    assert not c.trivial
    assert len(c.mimics) == {"chain": 4, "pr2": 10}[robot]
    assert c.nv == pm.nv == model.n - len(c.mimics)
    ref = Pinocchio(pm, c.names)
    q, qd, qdd = _rows(model, 12, seed=1)
    rigid = rnea.newton_euler(model, q, qd, qdd).tau
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    M = rnea.mass_matrix(model, q)
    qdd_back = rnea.forward_dynamics(model, q, qd, tau)
    for r in range(q.shape[0]):
        pq, v, a = ref.q(q[r]), ref.vector(qd[r]), ref.vector(qdd[r])
        want = ref.joint_part(pin.rnea(pm, ref.data, pq, v, a))
        assert _rel(rigid[r], want) < 1e-9
        Mp = _mass_matrix(pm, ref.data, pq)
        assert _rel(M[r], Mp[np.ix_(ref.v, ref.v)]) < 1e-9
        # Pinocchio's aba takes no mimic joint: M^-1 (tau - h) of its own M and h.
        nle = pin.nonLinearEffects(pm, ref.data, pq, v)
        rhs = ref.vector(rigid[r]) - nle
        assert _rel(ref.joint_part(np.linalg.solve(Mp, rhs)), qdd[r]) < 1e-9
    # The joint terms: each kernel joint's friction at its own velocity, through P^T.
    assert _rel(tau, rigid + rnea.friction_torques(model, qd) + qdd @ _armature(model)) < 1e-12
    np.testing.assert_allclose(qdd_back, qdd, rtol=0, atol=1e-8)


def _armature(model):
    P = model.coordinates.P
    return (P.T * model.armature) @ P


@needs_pinocchio
def test_mimic_joints_own_torques_are_pinocchios_without_mimic():
    """``mimic_torques=True``: each mimic joint's own torque (P^T not applied), the torque
    Pinocchio gives that joint when it is an ordinary joint at the mimicked position."""
    model = rnea.load_robot(CHAIN)
    c = model.coordinates
    pm = pin.buildModelFromXML(CHAIN.read_text())  # every joint independent
    full = Pinocchio(pm, model.joint_names)
    q, qd, qdd = _rows(model, 6, seed=2)
    tau, own = rnea.inverse_dynamics(model, q, qd, qdd, mimic_torques=True)
    np.testing.assert_array_equal(tau, rnea.inverse_dynamics(model, q, qd, qdd))
    q_k, qd_k, qdd_k = c.kernel_rows(q, qd, qdd)
    mimic = [m.joint for m in c.mimics]
    assert own.shape == (6, len(mimic))
    for r in range(6):
        want = pin.rnea(pm, full.data, full.q(q_k[r]), full.vector(qd_k[r]), full.vector(qdd_k[r]))
        assert _rel(own[r], full.joint_part(want)[mimic]) < 1e-9
    # One row in, one row out; a robot without mimic joints has no columns of them.
    t1, o1 = rnea.inverse_dynamics(model, q[0], qd[0], qdd[0], mimic_torques=True)
    assert t1.shape == (c.nv,)
    assert o1.shape == (len(mimic),)
    ur5 = rnea.load_robot("ur5")
    t, none = rnea.inverse_dynamics(ur5, np.zeros(6), np.zeros(6), np.zeros(6), mimic_torques=True)
    assert none.shape == (0,)
    np.testing.assert_array_equal(t, rnea.inverse_dynamics(ur5, *np.zeros((3, 6))))


@needs_pinocchio
def test_floating_base_with_mimic_joints_matches_pinocchio():
    """A free-flyer and mimic joints: the base's six rows and columns pass through P."""
    model = rnea.load_robot(CHAIN, floating=True)
    pm = pin.buildModelFromXML(_resolved_text(), pin.JointModelFreeFlyer(), mimic=True)
    c = model.coordinates
    ref = Pinocchio(pm, c.names, free=True)
    q, qd, qdd = _rows(model, 5, seed=3)
    rng = np.random.default_rng(4)
    pose = random_pose(rng, 5)
    twist, dtwist = rng.normal(size=(5, 6)), rng.normal(size=(5, 6))
    base = rnea.BaseState(pose, twist, dtwist)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, base=base)
    M = rnea.mass_matrix(model, q)
    assert tau.shape == (5, 6 + c.nv)
    swap = [3, 4, 5, 0, 1, 2]
    for r in range(5):
        pq = ref.q(q[r], pose[r])
        want = pin.rnea(
            pm, ref.data, pq, ref.vector(qd[r], twist[r]), ref.vector(qdd[r], dtwist[r])
        )
        assert _rel(tau[r, :6], want[swap]) < 1e-9
        assert _rel(tau[r, 6:], ref.joint_part(want)) < 1e-9
        Mp = _mass_matrix(pm, ref.data, pq)
        order = [*swap, *ref.v]
        assert _rel(M[r], Mp[np.ix_(order, order)]) < 1e-9
    # Forward dynamics inverts it (with a base that has a mass: the URDF's root has none,
    # and a massless base turning against j1 moves nothing, a singular M).
    d = model.to_dict()
    d["base_link"] = {"name": "base", "mass": 2.0, "inertia": [0.1, 0.2, 0.3]}
    heavy = rnea.from_dict(d, "heavy.yaml")
    tau = rnea.inverse_dynamics(heavy, q, qd, qdd, base=base)
    back = rnea.forward_dynamics(heavy, q, qd, tau, base=base)
    np.testing.assert_allclose(back, np.concatenate([dtwist, qdd], axis=1), atol=1e-8)


def _with_joint_terms(model):
    """The chain with armature, viscous and Coulomb friction on every joint, mimics too."""
    d = model.to_dict()
    for k, link in enumerate(d["links"]):
        link.update(armature=0.01 * (k + 1), viscous=0.2, coulomb=0.3, coulomb_velocity=0.5)
    return rnea.from_dict(d, "terms.yaml")


def test_derivatives_match_central_differences():
    model = _with_joint_terms(rnea.load_robot(CHAIN))
    q, qd, qdd = _rows(model, 4, seed=5)
    d = rnea.id_derivatives(model, q, qd, qdd)
    nv = model.coordinates.nv
    eps = 1e-6
    for k, x in enumerate((q, qd, qdd)):
        num = np.empty((4, nv, nv))
        for j in range(nv):
            step = np.zeros(nv)
            step[j] = eps
            args = [q, qd, qdd]
            args[k] = x + step
            up = rnea.inverse_dynamics(model, *args)
            args[k] = x - step
            num[:, :, j] = (up - rnea.inverse_dynamics(model, *args)) / (2 * eps)
        assert _rel(d[k], num) < 1e-7
    np.testing.assert_allclose(d.dtau_dqdd, rnea.mass_matrix(model, q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("friction", [False, True])
def test_regressor_gives_the_torques(friction):
    model = _with_joint_terms(rnea.load_robot(CHAIN))
    q, qd, qdd = _rows(model, 5, seed=6)
    Y = rnea.regressor(model, q, qd, qdd, friction=friction)
    p = rnea.parameters(model, friction)
    assert Y.shape == (5, model.coordinates.nv, p.size)
    assert len(rnea.parameter_names(model, friction)) == p.size
    tau = Y @ p + rnea.known_joint_torques(model, qd, qdd, friction)
    assert _rel(tau, rnea.inverse_dynamics(model, q, qd, qdd)) < 1e-12
    from rnea.kernel.regressor import regressor_names

    names = regressor_names(model, friction)
    assert len(names) == Y[0].size
    assert names[0] == "Y1_1_m"
    assert names[-1].startswith(f"Y{model.coordinates.nv}_")


def _energy(model, q, qd):
    """Kinetic energy 1/2 v^T M_u v and potential -sum m_i g . c_i (the links' {i} at their
    centres of mass), per row, from the kernel links' poses of newton_euler."""
    M = rnea.mass_matrix(model, q)
    kinetic = 0.5 * np.einsum("ni,nij,nj->n", qd, M, qd)
    T = rnea.newton_euler(model, q, qd, np.zeros_like(qd)).T  # T_{i, parent}
    N, n = T.shape[:2]
    world = np.empty((N, n, 4, 4))
    for i in range(n):
        up = model.parent[i]
        above = np.eye(4) if up < 0 else world[:, up]
        world[:, i] = above @ np.linalg.inv(T[:, i])
    mass = np.array([np.trace(G[3:, 3:]) / 3 for G in model.G])
    potential = -np.einsum("i,nij,j->n", mass, world[:, :, :3, 3], model.gravity)
    return kinetic + potential


def test_simulation_keeps_the_energy_of_a_conservative_mimic_chain():
    model = rnea.load_robot(CHAIN)
    assert not model.has_joint_terms
    nv = model.coordinates.nv
    t = np.linspace(0.0, 0.5, 6)
    q0 = np.array([0.3, -0.4, 0.05, 0.8])
    qd0 = np.array([1.0, -0.5, 0.2, 1.5])
    sim = rnea.simulate(model, t, np.zeros((6, nv)), q0, qd0, dt=1e-3)
    assert sim.q.shape == sim.qd.shape == (6, nv)
    E = _energy(model, sim.q, sim.qd)
    assert np.abs(E - E[0]).max() < 1e-8 * max(1.0, np.abs(E).max())
    assert np.abs(sim.q[-1] - q0).max() > 0.1  # it moved
    np.testing.assert_allclose(
        sim.qdd, rnea.forward_dynamics(model, sim.q, sim.qd, np.zeros((6, nv))), atol=1e-12
    )


def test_rows_of_the_kernel_joints_are_one_line_errors():
    model = rnea.load_robot(CHAIN)
    z = np.zeros((3, model.n))
    with pytest.raises(rnea.RneaError, match=r"q must have shape \(N, 4\) .*mimic joints"):
        rnea.inverse_dynamics(model, z, z, z)


def _urdf_with_mimic(attributes: str) -> str:
    text = CHAIN.read_text()
    return text.replace(
        '<mimic joint="j2" multiplier="2.0" offset="0.3"/>', f"<mimic {attributes}/>"
    )


def test_mimic_errors_in_a_urdf(workdir, fails):
    """A mimic of a missing joint stays one line naming the joint; a mimic whose master is
    locked (and the master of a locked mimic) is one line too; ``lock mimic`` holds them."""
    Path("bad.urdf").write_text(_urdf_with_mimic('joint="nope"'))
    fails(["check", "bad.urdf"], "bad.urdf", "joint 'j3'", '<mimic joint="nope">: no such joint')
    with pytest.raises(RobotError, match=r"joint 'j3': mimics the joint 'j2', which is locked"):
        import_urdf(CHAIN.read_text(), "c.urdf", lock=["j2"])
    with pytest.raises(RobotError, match=r"joint 'j6': mimics the joint 'j5', which rnea cannot"):
        import_urdf(CHAIN.read_text(), "c.urdf", lock=["j6"])
    held = rnea.load_robot(CHAIN, lock=["mimic"])
    assert held.coordinates.trivial
    assert held.joint_names == ("j1", "k2")


def test_yaml_of_an_imported_mimic_urdf_loads_the_same(workdir):
    """import-urdf writes each mimic joint's ``mimic`` key; the YAML loads to the same model."""
    d = import_urdf(CHAIN.read_text(), "mimic_chain.urdf")
    keys = {e["joint"]: e.get("mimic") for e in d["links"]}
    assert keys["j5"] == {"joint": "j3", "multiplier": -0.5, "offset": 0.1}
    assert keys["j2"] is None
    model = rnea.from_dict(d, "m.yaml")
    again = rnea.load_robot(CHAIN)
    q, qd, qdd = _rows(model, 3, seed=9)
    np.testing.assert_allclose(
        rnea.inverse_dynamics(model, q, qd, qdd), rnea.inverse_dynamics(again, q, qd, qdd),
        rtol=1e-9,
    )  # fmt: skip


def test_blocks_of_rows_give_the_torques_of_one_block(monkeypatch):
    """Inverse dynamics runs the kernel in blocks of rows: per-row tip wrenches, loads and
    base motions are cut with the rows, ``out`` and ``mimic_torques`` filled block by
    block; the same bits as one block."""
    from rnea.kernel import reduced

    model = rnea.load_robot(CHAIN, floating=True)
    N, n = 37, model.n
    q, qd, qdd = _rows(model, N, seed=10)
    rng = np.random.default_rng(11)
    pose = random_pose(rng, N)
    base = rnea.BaseState(pose, rng.normal(size=(N, 6)), rng.normal(size=(6,)))
    ftip, fext = rng.normal(size=(N, 6)), rng.normal(size=(N, n + 1, 6))
    args = (model, q, qd, qdd, ftip)
    kw = {"base": base, "fext": fext, "mimic_torques": True, "threads": 1}
    whole, own = rnea.inverse_dynamics(*args, **kw)
    monkeypatch.setattr(reduced, "BLOCK_VALUES", 5 * n)  # blocks of 5 rows, the last of 2
    out = np.empty_like(whole)
    blocked, own_blocked = rnea.inverse_dynamics(*args, out=out, **kw)
    assert blocked is out
    np.testing.assert_array_equal(blocked, whole)
    np.testing.assert_array_equal(own_blocked, own)
    with pytest.raises(rnea.RneaError, match=r"ftip must have shape \(6,\) or \(37, 6\)"):
        rnea.inverse_dynamics(model, q, qd, qdd, ftip[:5], base=base, fext=fext)
