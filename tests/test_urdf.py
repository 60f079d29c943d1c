"""URDF import: against Pinocchio (an independent URDF parser and RNEA), physics identities,
the built-in robots it made, the YAML it writes, and the one-line errors of the CLI."""

import math
import shlex
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import run

import rnea
from rnea.errors import RobotError
from rnea.model.urdf import import_urdf, import_urdf_file, model_from_urdf_text, rpy_matrix
from rnea.model.yaml_writer import to_yaml

try:
    import pinocchio as pin
except ImportError:  # test-only dependency (pip package `pin`)
    pin = None
needs_pinocchio = pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")

ROOT = Path(__file__).resolve().parent.parent
URDF_DIR = ROOT / "tests" / "data" / "urdf"
UR5 = URDF_DIR / "ur5_robot.urdf"
PANDA = URDF_DIR / "panda.urdf"
PENDULUM = URDF_DIR / "double_pendulum.urdf"


def random_rows(n, N=1000, seed=0):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-2, 2, (N, n)) for _ in range(3))


def ours(model, q, qd, qdd, ftip=None):
    """The rigid-body torque (Pinocchio's rnea has no joint friction: the URDF's
    <dynamics> are compared on their own, in test_urdf_dynamics_are_pinocchios)."""
    return rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=False) - rnea.friction_torques(
        model, qd
    )


def pinocchio_torques(pm, joint_names, q, qd, qdd):
    """Pinocchio's RNEA on rows given in rnea's joint order (continuous joints: cos, sin)."""
    data = pm.createData()
    out = np.empty_like(q)
    slots = []
    for name in joint_names:
        j = pm.joints[pm.getJointId(name)]
        slots.append((j.idx_q, j.nq, j.idx_v))
    assert pm.nv == len(joint_names)
    for r in range(q.shape[0]):
        pq, pv, pa = pin.neutral(pm), np.zeros(pm.nv), np.zeros(pm.nv)
        for k, (iq, nq, iv) in enumerate(slots):
            if nq == 2:
                pq[iq : iq + 2] = math.cos(q[r, k]), math.sin(q[r, k])
            else:
                pq[iq] = q[r, k]
            pv[iv], pa[iv] = qd[r, k], qdd[r, k]
        tau = pin.rnea(pm, data, pq, pv, pa)
        out[r] = [tau[iv] for _, _, iv in slots]
    return out


def locked_pinocchio(pm, keep, values=None):
    """Pinocchio model with every joint not in ``keep`` locked (at 0 or ``values[name]``)."""
    q0 = pin.neutral(pm)
    for name, v in (values or {}).items():
        q0[pm.joints[pm.getJointId(name)].idx_q] = v
    lock = [pm.getJointId(n) for n in list(pm.names)[1:] if n not in keep]
    return pin.buildReducedModel(pm, lock, q0) if lock else pm


def rel_err(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


# ---------------------------------------------------------------------------------------
# Three URDFs (UR5, Panda, a double pendulum) against Pinocchio


@needs_pinocchio
def test_ur5_matches_pinocchio_and_builtin():
    model = rnea.load_robot(str(UR5))
    assert model.n == 6
    assert model.kinds == ("revolute",) * 6
    q, qd, qdd = random_rows(6, seed=1)
    tau = ours(model, q, qd, qdd)
    ref = pinocchio_torques(pin.buildModelFromUrdf(str(UR5)), model.joint_names, q, qd, qdd)
    assert rel_err(tau, ref) < 1e-9
    builtin = rnea.load_robot("ur5")
    assert builtin.joint_names == model.joint_names
    assert rel_err(ours(builtin, q, qd, qdd), tau) < 1e-9


@needs_pinocchio
def test_panda_locked_has_7_joints_and_matches_pinocchio_with_fingers_at_0():
    model = model_from_urdf_text(PANDA.read_text(), str(PANDA), lock=True)
    assert model.n == 7
    assert model.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    q, qd, qdd = random_rows(7, seed=2)
    pm = locked_pinocchio(pin.buildModelFromUrdf(str(PANDA)), model.joint_names)
    ref = pinocchio_torques(pm, model.joint_names, q, qd, qdd)
    assert rel_err(ours(model, q, qd, qdd), ref) < 1e-9
    builtin = rnea.load_robot("panda")  # same chain, tip frame at panda_hand_tcp
    assert rel_err(ours(builtin, q, qd, qdd), ref) < 1e-9


@needs_pinocchio
def test_double_pendulum_matches_pinocchio():
    model = rnea.load_robot(str(PENDULUM))
    assert model.n == 2
    q, qd, qdd = random_rows(2, seed=3)
    ref = pinocchio_torques(pin.buildModelFromUrdf(str(PENDULUM)), model.joint_names, q, qd, qdd)
    assert rel_err(ours(model, q, qd, qdd), ref) < 1e-9
    assert rel_err(ours(rnea.load_robot("double-pendulum"), q, qd, qdd), ref) < 1e-9


@pytest.mark.parametrize("name", ["ur5", "panda", "panda-arm", "double-pendulum"])
def test_builtin_file_is_what_its_recorded_command_writes(name):
    from rnea.model import builtin_path

    path = builtin_path(name)
    d = yaml.safe_load(path.read_text())
    words = shlex.split(d["source"]["command"])
    assert words[:2] == ["rnea", "import-urdf"]
    opts = {"tip": None, "base": None, "name": None}
    it = iter(words[3:])
    lock = False
    for w in it:
        if w == "--lock":
            lock = True
        elif w in ("--tip", "--base", "--name"):
            opts[w[2:]] = next(it)
        else:
            assert w == "-o"
            assert next(it).endswith(f"robots/{name}.yaml")
    regenerated = import_urdf_file(
        ROOT / words[2], lock=lock, command=d["source"]["command"], **opts
    )
    regenerated["source"]["file"] = words[2]
    regenerated["description"] = d["description"]  # by hand: what the robot includes
    assert to_yaml(regenerated) == path.read_text()


# ---------------------------------------------------------------------------------------
# Synthetic URDFs: every feature at once, and random trees


def _f(*xs):
    return " ".join(repr(float(x)) for x in xs)


def _inertial(rng, mass=None, rotated=True):
    mass = rng.uniform(0.2, 3.0) if mass is None else mass
    a, b, c = rng.uniform(0.05, 0.4, 3)  # box sides: a physical tensor
    I = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    rpy = rng.uniform(-math.pi, math.pi, 3) if rotated else np.zeros(3)
    if rotated:  # off-diagonal terms too, as tools write them
        R = rpy_matrix(rng.uniform(-1, 1, 3))
        T = R @ np.diag(I) @ R.T
    else:
        T = np.diag(I)
    xyz = rng.uniform(-0.2, 0.2, 3)
    return (
        f'<inertial><origin xyz="{_f(*xyz)}" rpy="{_f(*rpy)}"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{_f(T[0, 0])}" ixy="{_f(T[0, 1])}" ixz="{_f(T[0, 2])}" '
        f'iyy="{_f(T[1, 1])}" iyz="{_f(T[1, 2])}" izz="{_f(T[2, 2])}"/></inertial>'
    )


def _joint(rng, name, jtype, parent, child, axis=None, extra=""):
    xyz, rpy = rng.uniform(-0.3, 0.3, 3), rng.uniform(-math.pi, math.pi, 3)
    if axis is None:
        axis = rng.normal(size=3) * rng.uniform(0.5, 3.0)  # not unit: URDF axes are directions
    ax = f'<axis xyz="{_f(*axis)}"/>' if jtype != "fixed" else ""
    lim = (
        '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
        if jtype in ("revolute", "prismatic")
        else ""
    )
    return (
        f'<joint name="{name}" type="{jtype}"><origin xyz="{_f(*xyz)}" '
        f'rpy="{_f(*rpy)}"/><parent link="{parent}"/><child link="{child}"/>'
        f"{ax}{lim}{extra}</joint>"
    )


def feature_urdf(seed=0, branch=False):
    """world -fixed-> base -rev-> l1 -fixed-> mid -cont-> l2 -pris-> l3 -rev-> l4 -fixed-> tool,
    with fixed links hanging off l1 and l3, rotated inertials, rpy everywhere; ``branch`` adds
    a movable branch on l2 (a revolute arm carrying a mimic joint with an offset)."""
    rng = np.random.default_rng(seed)
    links = {
        "world": "",
        "base": _inertial(rng),
        "l1": _inertial(rng),
        "mid": _inertial(rng),
        "l2": _inertial(rng),
        "l3": _inertial(rng),
        "l4": _inertial(rng),
        "tool": _inertial(rng),
        "side1": _inertial(rng),
        "side3": _inertial(rng),
        "empty": "",
    }
    joints = [
        _joint(rng, "world_fixed", "fixed", "world", "base"),
        _joint(rng, "j1", "revolute", "base", "l1"),
        _joint(rng, "l1_mid", "fixed", "l1", "mid"),
        _joint(rng, "side1_fixed", "fixed", "l1", "side1"),
        _joint(rng, "j2", "continuous", "mid", "l2"),
        _joint(rng, "j3", "prismatic", "l2", "l3"),
        _joint(rng, "side3_fixed", "fixed", "l3", "side3"),
        _joint(rng, "empty_fixed", "fixed", "side3", "empty"),
        _joint(rng, "j4", "revolute", "l3", "l4"),
        _joint(rng, "tool_fixed", "fixed", "l4", "tool"),
    ]
    if branch:
        links.update({"b1": _inertial(rng), "b2": _inertial(rng), "b3": _inertial(rng)})
        joints += [
            _joint(rng, "bj1", "revolute", "l2", "b1"),
            _joint(rng, "bj2", "continuous", "b1", "b2"),
            _joint(
                rng,
                "bj3",
                "prismatic",
                "b1",
                "b3",
                extra='<mimic joint="bj1" multiplier="2.0" offset="0.3"/>',
            ),
        ]
    body = "".join(f'<link name="{k}">{v}</link>' for k, v in links.items())
    return f'<?xml version="1.0"?><robot name="features">{body}{"".join(joints)}</robot>'


@needs_pinocchio
def test_features_match_pinocchio():
    text = feature_urdf()
    d = import_urdf(text, "features.urdf", tip="tool")
    model = rnea.from_dict(d, "features.urdf")
    assert model.joint_names == ("j1", "j2", "j3", "j4")
    assert model.kinds == ("revolute", "revolute", "prismatic", "revolute")
    q, qd, qdd = random_rows(4, seed=4)
    ref = pinocchio_torques(pin.buildModelFromXML(text), model.joint_names, q, qd, qdd)
    assert rel_err(ours(model, q, qd, qdd), ref) < 1e-9
    # Whatever the tip, the torques are the same with no tip wrench; mid is lumped into l1.
    assert rnea.from_dict(import_urdf(text, "f.urdf"), "f").link_names == ("l1", "l2", "l3", "l4")
    assert rel_err(ours(model_from_urdf_text(text), q, qd, qdd), ref) < 1e-9


@needs_pinocchio
def test_locked_branch_and_mimic_match_pinocchio():
    text = feature_urdf(seed=5, branch=True)
    # The whole tree is imported, the mimic joint following bj1 (Pinocchio's mimic=True);
    # a mimic joint is locked with the joint it mimics or not at all.
    mimic = rnea.from_dict(import_urdf(text, "b.urdf", tip="tool"), "b.urdf")
    assert mimic.coordinates.names == ("j1", "j2", "bj1", "bj2", "j3", "j4")
    q, qd, qdd = random_rows(6, seed=6)
    pm = pin.buildModelFromXML(text, mimic=True)
    assert (
        rel_err(
            ours(mimic, q, qd, qdd),
            pinocchio_torques(pm, mimic.coordinates.names, q, qd, qdd),
        )
        < 1e-9
    )
    with pytest.raises(RobotError, match=r"mimics the joint 'bj1'"):
        import_urdf(text, "b.urdf", tip="tool", lock=["bj3"])
    d = import_urdf(text, "b.urdf", tip="tool", lock=True)
    assert d["source"]["locked"] == ["bj1", "bj2", "bj3"]
    model = rnea.from_dict(d, "b.urdf")
    q, qd, qdd = random_rows(4, seed=6)
    # Pinocchio reads the mimic joint as an ordinary one: lock it at its offset, 0.3.
    pm = locked_pinocchio(pin.buildModelFromXML(text), model.joint_names, {"bj3": 0.3})
    assert (
        rel_err(ours(model, q, qd, qdd), pinocchio_torques(pm, model.joint_names, q, qd, qdd))
        < 1e-9
    )
    # Locking bj1 and bj3 by name leaves a tree: bj2 hangs off l2, in Pinocchio's order.
    tree = rnea.from_dict(import_urdf(text, "b.urdf", tip="tool", lock=["bj1", "bj3"]), "b")
    assert tree.joint_names == ("j1", "j2", "bj2", "j3", "j4")
    assert not tree.is_chain
    assert tree.tip_link == 4
    q, qd, qdd = random_rows(5, seed=7)
    pm = locked_pinocchio(pin.buildModelFromXML(text), tree.joint_names, {"bj3": 0.3})
    assert (
        rel_err(ours(tree, q, qd, qdd), pinocchio_torques(pm, tree.joint_names, q, qd, qdd)) < 1e-9
    )
    # With lock=True and no --tip the chain ends where the movable branches part.
    assert import_urdf(text, "b.urdf", lock=True)["source"]["tip"] == "l2"
    with pytest.raises(RobotError, match=r"cannot lock 'bj9': no movable .*mean 'bj\d'"):
        import_urdf(text, "b.urdf", lock=["bj9"])
    with pytest.raises(RobotError, match=r"cannot lock 'l1_mid': a fixed joint"):
        import_urdf(text, "b.urdf", lock=["l1_mid"])


@needs_pinocchio
@pytest.mark.parametrize("seed", range(8))
def test_random_trees_match_pinocchio(seed):
    """Random chains with fixed links before, between, after and beside the movable joints."""
    rng = np.random.default_rng(100 + seed)
    links, joints, count = ['<link name="root"/>'], [], 0
    chain_end, names = "root", []
    n = int(rng.integers(1, 7))
    for i in range(n):
        for _ in range(int(rng.integers(0, 3))):  # fixed links on the chain
            count += 1
            child = f"f{count}"
            links.append(
                f'<link name="{child}">{_inertial(rng) if rng.random() < 0.7 else ""}</link>'
            )
            joints.append(_joint(rng, f"fj{count}", "fixed", chain_end, child))
            chain_end = child
        child = f"m{i}"
        jtype = ["revolute", "continuous", "prismatic"][int(rng.integers(0, 3))]
        links.append(f'<link name="{child}">{_inertial(rng, rotated=rng.random() < 0.8)}</link>')
        joints.append(_joint(rng, f"j{i}", jtype, chain_end, child))
        names.append(f"j{i}")
        chain_end = child
        if rng.random() < 0.5:  # a fixed link off the chain
            count += 1
            links.append(f'<link name="s{count}">{_inertial(rng)}</link>')
            joints.append(_joint(rng, f"sj{count}", "fixed", child, f"s{count}"))
    joints = [joints[k] for k in rng.permutation(len(joints))]  # document order is free
    text = f'<robot name="r{seed}">{"".join(links)}{"".join(joints)}</robot>'
    model = model_from_urdf_text(text, f"r{seed}.urdf")
    assert model.joint_names == tuple(names)
    q, qd, qdd = random_rows(n, N=200, seed=seed)
    ref = pinocchio_torques(pin.buildModelFromXML(text), model.joint_names, q, qd, qdd)
    assert rel_err(ours(model, q, qd, qdd), ref) < 1e-9


def test_axis_is_a_direction_and_rpy_is_fixed_axis_xyz():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(7)
    for rpy in rng.uniform(-math.pi, math.pi, (20, 3)):
        assert np.allclose(rpy_matrix(rpy), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-15)
    import re

    text = feature_urdf(seed=8)
    scaled = re.sub(
        r'<axis xyz="([^"]*)"/>',
        lambda m: '<axis xyz="{}"/>'.format(
            " ".join(repr(7.5 * float(x)) for x in m.group(1).split())
        ),
        text,
    )
    assert scaled != text
    a, b = model_from_urdf_text(text, tip="tool"), model_from_urdf_text(scaled, tip="tool")
    for A in a.A:  # unit screws: |w| = 1 (revolute) or |v| = 1 (prismatic)
        assert np.isclose(np.linalg.norm(A[:3]) or np.linalg.norm(A[3:]), 1.0)
    assert np.allclose(a.A, b.A, rtol=0, atol=1e-15)


def test_tip_frame_and_tip_wrench():
    """--tip tool0 only moves {n+1}: a wrench at tool0 equals the same wrench moved to wrist_3."""
    text = UR5.read_text()
    wrist = model_from_urdf_text(text)
    tool = model_from_urdf_text(text, tip="tool0")
    assert wrist.M_tip is not None
    assert not np.allclose(wrist.M_tip, tool.M_tip)
    F_tool = np.array([0.3, -0.2, 0.5, 4.0, -7.0, 2.0])
    T_tool_wrist = rnea.model.lie.inv_se3(tool.M_tip) @ wrist.M_tip
    F_wrist = rnea.model.lie.adjoint(T_tool_wrist).T @ F_tool
    q, qd, qdd = random_rows(6, N=50, seed=9)
    assert rel_err(ours(tool, q, qd, qdd, F_tool), ours(wrist, q, qd, qdd, F_wrist)) < 1e-12


def test_base_below_the_root_expresses_gravity_in_it():
    text = feature_urdf(seed=10)
    full = model_from_urdf_text(text, tip="tool")
    based = model_from_urdf_text(text, base="base", tip="tool")
    assert not np.allclose(based.gravity, full.gravity)
    assert np.isclose(np.linalg.norm(based.gravity), 9.81)
    q, qd, qdd = random_rows(4, N=50, seed=11)
    assert rel_err(ours(based, q, qd, qdd), ours(full, q, qd, qdd)) < 1e-12


@needs_pinocchio
def test_puma560_published_gravity_torques_and_dh_check():
    """Corke's Robotics, Vision and Control quotes gravload(qn) and gravload(qz) for this set."""
    model = rnea.load_robot("puma560")
    z = np.zeros(6)
    qn = np.array([0, math.pi / 4, math.pi, 0, math.pi / 4, 0])
    assert np.allclose(ours(model, qn, z, z), [0, 31.6399, 6.0351, 0, 0.0283, 0], atol=1e-4)
    assert np.allclose(ours(model, z, z, z), [0, 37.4837, 0.2489, 0, 0, 0], atol=1e-4)
    # Independently: a Pinocchio model built straight from the DH table in the file header.
    dh = [
        (0, 0, math.pi / 2),
        (0, 0.4318, 0),
        (0.15005, 0.0203, -math.pi / 2),
        (0.4318, 0, math.pi / 2),
        (0, 0, -math.pi / 2),
        (0, 0, 0),
    ]
    mass = [0, 17.4, 4.8, 0.82, 0.34, 0.09]
    com = [
        (0, 0, 0),
        (-0.3638, 0.006, 0.2275),
        (-0.0203, -0.0141, 0.07),
        (0, 0.019, 0),
        (0, 0, 0),
        (0, 0, 0.032),
    ]
    inertia = [
        (0, 0.35, 0),
        (0.13, 0.524, 0.539),
        (0.066, 0.086, 0.0125),
        (1.8e-3, 1.3e-3, 1.8e-3),
        (0.3e-3, 0.4e-3, 0.3e-3),
        (0.15e-3, 0.15e-3, 0.04e-3),
    ]
    pm = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for i, (d, a, alpha) in enumerate(dh):
        jid = pm.addJoint(parent, pin.JointModelRZ(), placement, f"j{i + 1}")
        # The body of joint i is DH frame i = Rz(q) Tz(d) Tx(a) Rx(alpha) after the joint.
        X = pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3))
        X = pin.SE3(np.eye(3), np.array([a, 0, d])) * X
        Y = pin.Inertia(
            mass[i],
            X.rotation @ np.array(com[i], float) + X.translation,
            X.rotation @ np.diag(inertia[i]) @ X.rotation.T,
        )
        pm.appendBodyToJoint(jid, Y, pin.SE3.Identity())
        parent, placement = jid, X
    q, qd, qdd = random_rows(6, seed=12)
    assert (
        rel_err(ours(model, q, qd, qdd), pinocchio_torques(pm, model.joint_names, q, qd, qdd))
        < 1e-9
    )


# ---------------------------------------------------------------------------------------
# The YAML and the CLI


def test_yaml_round_trips_floats_exactly():
    d = import_urdf(PENDULUM.read_text(), "p.urdf")
    d["links"][0]["mass"] = 1e-05  # PyYAML reads "1e-05" as a string
    d["links"][1]["inertia"][0][0] = 1.2345678901234567e20
    text = to_yaml(d)
    assert yaml.safe_load(text) == d
    assert "1.0e-05" in text
    assert "\t" not in text


def test_cli_writes_loadable_yaml(tmp_path):
    out = tmp_path / "panda.yaml"
    res = run("import-urdf", PANDA, "--lock", "-o", out)
    assert res.exit_code == 0, res.stderr
    assert res.stdout == ""
    assert res.stderr == ""
    text = out.read_text()
    assert text.startswith("# Imported from the URDF ")
    assert f"# Command: rnea import-urdf {PANDA} --lock -o {out}" in text
    assert "axes parallel to the URDF frame" in text
    model = rnea.load_robot(str(out))
    direct = model_from_urdf_text(PANDA.read_text(), str(PANDA), lock=True)
    assert model.n == 7
    assert model.joint_names == direct.joint_names
    for attr in ("M", "A", "G", "M_tip", "gravity"):
        assert np.array_equal(getattr(model, attr), getattr(direct, attr)), attr
    src = yaml.safe_load(text)["source"]
    assert src["file"] == str(PANDA)
    assert src["tip"] == "panda_hand"
    assert src["chain"][0] == "panda_link0"
    assert src["chain"][-1] == "panda_hand"
    assert src["locked"] == ["panda_finger_joint1", "panda_finger_joint2"]
    # stdout by default
    res = run("import-urdf", PENDULUM)
    assert res.exit_code == 0
    assert yaml.safe_load(res.stdout)["links"][1]["joint"] == "joint2"


def test_torques_straight_from_urdf_with_joint_named_columns(tmp_path):
    model = rnea.load_robot(str(UR5))
    q, qd, qdd = random_rows(6, N=5, seed=13)
    names = model.joint_names
    header = [f"{j}_pos" for j in names] + [f"{j}_vel" for j in names] + [f"{j}_acc" for j in names]
    traj = tmp_path / "log.csv"
    rows = np.hstack([q, qd, qdd])
    traj.write_text(
        ",".join(header)
        + "\n"
        + "\n".join(",".join(repr(float(x)) for x in r) for r in rows)
        + "\n"
    )
    out = tmp_path / "tau.csv"
    res = run(
        "torques",
        UR5,
        traj,
        "-c",
        "q={joint}_pos",
        "-c",
        "qd={joint}_vel",
        "-c",
        "qdd={joint}_acc",
        "-o",
        out,
    )
    assert res.exit_code == 0, res.stderr
    got = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    assert rel_err(got[:, -6:], ours(model, q, qd, qdd)) < 1e-12


def _bad(tmp_path, text, name="bad.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


ARM = """<robot name="arm">
  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <link name="c"/>
  <joint name="ja" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="jb" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/></joint>
</robot>"""


@pytest.mark.parametrize(
    ("text", "args", "expected"),
    [
        ("<robot><link name='a'>", [], r"bad\.urdf: line 1, column \d+: not valid XML"),
        ("not xml at all", [], r"bad\.urdf: line 1, column 1: not valid XML"),
        ("<robot name='x'/>", [], "no <link> elements"),
        ("<sdf/>", [], "expected a <robot> element at the top, found <sdf>"),
        (
            ARM.replace('<parent link="b"/>', '<parent link="q"/>'),
            [],
            "joint 'jb': parent link 'q' is not defined",
        ),
        (
            ARM.replace('<parent link="a"/>', '<parent link="c"/>'),
            [],
            "joint 'j[ab]': the joints form a cycle: (b -> c -> b|c -> b -> c)",
        ),
        (
            ARM.replace('<mass value="1"/>', '<mass value="0"/>'),
            [],
            "link 'b': zero mass with a non-zero inertia tensor",
        ),
        (ARM.replace('<mass value="1"/>', '<mass value="-1"/>'), [], "link 'b': negative mass"),
        (
            ARM.replace('iyy="0.1"', 'iyy="x"'),
            [],
            "link 'b': <inertia iyy=\"x\">: expected a finite",
        ),
        (ARM.replace('xyz="0 1 0"', 'xyz="0 1"'), [], "joint 'jb': <axis xyz=\"0 1\">: expected 3"),
        (ARM.replace('xyz="0 1 0"', 'xyz="0 0 0"'), [], "joint 'jb': <axis xyz> is zero"),
        (ARM, ["--tip", "a"], "no movable joint between the base link 'a' and the tip link 'a'"),
        (
            ARM,
            ["--base", "b", "--tip", "a"],
            "--tip: the tip link 'a' is not reachable from the base link 'b'",
        ),
        (ARM, ["--tip", "cc"], "--tip: no link named 'cc' \\(did you mean 'c'\\?\\)"),
        (
            ARM,
            ["--lock", "jbb"],
            r"--lock: cannot lock 'jbb': no movable joint below the base link "
            r"'a' \(did you mean 'j[ab]'\?\)",
        ),
        (
            ARM,
            ["--tip", "c", "--lock", "ja", "--lock", "jb"],
            "no movable joint between the base link 'a' and the tip link 'c' that is not locked",
        ),
        (
            ARM.replace(
                'type="revolute"><parent link="b"',
                'type="revolute"><mimic joint="jz"/><parent link="b"',
            ),
            [],
            """joint 'jb': <mimic joint="jz">: no such joint""",
        ),
        (
            ARM.replace(
                'type="revolute"><parent link="b"',
                'type="revolute"><mimic joint="ja"/><parent link="b"',
            ),
            ["--tip", "b", "--lock"],
            "joint 'jb': mimics the joint 'ja', which rnea cannot couple",
        ),
        (
            ARM.replace('name="jb" type="revolute"', 'name="jb" type="floating"'),
            [],
            "joint 'jb': floating joints are not supported",
        ),
        (
            ARM.replace(
                'name="jb" type="revolute">', 'name="jb" type="planar"><mimic joint="ja"/>'
            ),
            [],
            "joint 'jb': a planar joint cannot mimic a joint",
        ),
        (
            ARM.replace('name="jb" type="revolute"', 'name="jb" type="ball"'),
            [],
            "joint 'jb': unknown joint type 'ball'",
        ),
        (
            ARM.replace('<link name="c"/>', '<link name="c"/><link name="d"/>').replace(
                "</robot>",
                '<joint name="jc" type="prismatic"><parent link="a"/><child link="d"/>'
                "</joint></robot>",
            ),
            ["--lock"],
            "several candidate tips: d, c; choose one with --tip$",
        ),
        (
            ARM.replace('<child link="c"/>', '<child link="b"/>'),
            [],
            "joint 'jb': link 'b' is already the child of joint 'ja'",
        ),
        (
            ARM.replace('<link name="c"/>', '<link name="c"/><link name="z"/>'),
            [],
            r"several root links \(a, z\)",
        ),
    ],
)
def test_bad_urdf_one_line_error_and_no_output(tmp_path, text, args, expected):
    import re

    src = _bad(tmp_path, text)
    out = tmp_path / "out.yaml"
    res = run("import-urdf", src, *args, "-o", out)
    assert res.exit_code == 1, res.stdout
    assert res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.startswith(f"rnea: error: {src}: "), res.stderr
    assert re.search(expected, res.stderr), res.stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [src]


def test_cli_missing_file_and_output_over_input(tmp_path):
    res = run("import-urdf", tmp_path / "nope.urdf")
    assert res.exit_code == 1
    assert "nope.urdf: no such file" in res.stderr
    src = _bad(tmp_path, ARM, "arm.urdf")
    res = run("import-urdf", src, "-o", src)
    assert res.exit_code == 1
    assert "same as the input" in res.stderr
    assert src.read_text() == ARM


# ---------------------------------------------------------------------------------------
# Joint friction, bounds, mimic joints and the real robots the importer once refused


def _erd(*parts) -> Path:
    """A file of example-robot-data (installed with Pinocchio's test extra), or a skip."""
    if pin is None:
        pytest.skip("needs Pinocchio (pip install pin)")
    path = (
        Path(pin.__file__)
        .resolve()
        .parents[4]
        .joinpath("share", "example-robot-data", "robots", *parts)
    )
    if not path.exists():
        pytest.skip(f"example-robot-data's {parts[-1]} is not installed")
    return path


def _pinocchio_order(pm, model, values):
    """Pinocchio's per-dof array ``values`` in rnea's joint order."""
    return np.array([values[pm.joints[pm.getJointId(j)].idx_v] for j in model.joint_names])


DYNAMICS = (
    """<robot name="rub">
  <link name="a"/>
  <link name="b">"""
    + '<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" \
iyy="0.1" iyz="0" izz="0.1"/></inertial>'
    + """</link>
  <link name="c">"""
    + '<inertial><mass value="2"/><inertia ixx="0.2" ixy="0" ixz="0" \
iyy="0.2" iyz="0" izz="0.2"/></inertial>'
    + """</link>
  <link name="d">"""
    + '<inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" \
iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    + """</link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="2" lower="-3" upper="3"/>
    <dynamics damping="0.7" friction="1.5"/></joint>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
    <limit effort="10" velocity="2" lower="-1" upper="1"/>
    <origin xyz="0 0.3 0"/><dynamics friction="4"/></joint>
  <joint name="j3" type="continuous"><parent link="b"/><child link="d"/><axis xyz="0 1 0"/>
    <origin xyz="0.2 0 0"/><dynamics damping="0.05"/></joint>
</robot>"""
)


@needs_pinocchio
@pytest.mark.parametrize("which", ["synthetic", "talos"])
def test_urdf_dynamics_are_pinocchios(which, tmp_path):
    """<dynamics damping friction> become viscous and coulomb, as Pinocchio reads them into
    model.damping and model.friction, and the torque adds exactly those terms."""
    if which == "talos":
        path = _erd("talos_data", "robots", "talos_reduced.urdf")
        text = path.read_text()
    else:
        text = DYNAMICS
        path = tmp_path / "rub.urdf"
        path.write_text(text)
    model = rnea.load_robot(path)
    pm = pin.buildModelFromXML(text)
    assert model.n == pm.nv
    assert np.array_equal(model.viscous, _pinocchio_order(pm, model, pm.damping))
    assert np.array_equal(model.coulomb, _pinocchio_order(pm, model, pm.friction))
    assert model.viscous.any()
    assert model.coulomb.any()
    q, qd, qdd = random_rows(model.n, N=20, seed=5)
    extra = model.viscous * qd + model.coulomb * np.tanh(qd / model.coulomb_velocity)
    assert (
        rel_err(
            rnea.inverse_dynamics(model, q, qd, qdd) - extra,
            pinocchio_torques(pm, model.joint_names, q, qd, qdd),
        )
        < 1e-9
    )
    # Written by import-urdf, and said by check.
    d = yaml.safe_load(run("import-urdf", path).stdout)
    assert [e.get("viscous", 0.0) for e in d["links"]] == model.viscous.tolist()
    out = run("check", path).stdout
    assert "joint friction: viscous on" in out
    assert "<dynamics damping friction>" in out


def test_a_star_over_the_link_bound_is_refused_before_any_link_is_parsed(monkeypatch):
    from rnea.model import urdf as urdf_module

    def star(n):
        return (
            '<robot name="star"><link name="hub"/>'
            + "".join(
                f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="hub"/>'
                f'<child link="l{i}"/></joint>'
                for i in range(n)
            )
            + "</robot>"
        )

    calls = []
    original = urdf_module._Parser.link
    monkeypatch.setattr(
        urdf_module._Parser, "link", lambda self, e: calls.append(1) or original(self, e)
    )
    with pytest.raises(
        RobotError,
        match=r"star\.urdf: 20001 <link> elements: at most 10001 "
        r"are allowed",
    ):
        model_from_urdf_text(star(20000), "star.urdf")
    assert calls == []
    # 9000 links load (a load linear in the links: the lumping is one pass over them).
    assert model_from_urdf_text(star(9000), "star.urdf").n == 9000
    assert len(calls) == 9001


def test_a_long_chain_of_locked_mimic_joints_is_held_iteratively():
    """1200 prismatic joints, each mimicking the one before (plus 0.001 m), locked: held
    where the chain of mimics puts them, with no RecursionError."""
    n = 1200
    parts = ['<robot name="m"><link name="l0"/>']
    for i in range(1, n + 1):
        mimic = f'<mimic joint="j{i - 1}" multiplier="1" offset="0.001"/>' if i > 1 else ""
        parts.append(
            f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="0.01" '
            f'ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
            f'<joint name="j{i}" type="prismatic"><parent link="l{i - 1}"/>'
            f'<child link="l{i}"/><axis xyz="1 0 0"/>{mimic}</joint>'
        )
    parts.append(
        '<link name="tipl"/><joint name="free" type="revolute"><parent link="l0"/>'
        '<child link="tipl"/><axis xyz="0 0 1"/></joint></robot>'
    )
    text = "".join(parts)
    d = import_urdf(text, "m.urdf", lock="mimic")
    assert [e["joint"] for e in d["links"]] == ["free"]
    # j1 is held at 0 (it mimics nothing), joint i at 0.001 (i - 1): l_n sits at the sum.
    frame = {f["name"]: f for f in d["frames"]}[f"l{n}"]
    assert frame["parent"] == "base"
    assert frame["M"][0][3] == pytest.approx(0.001 * n * (n - 1) / 2, rel=1e-9)


@needs_pinocchio
def test_bolt_loads_with_its_massless_feet_merged_as_pinocchio_does():
    path = _erd("bolt_description", "robots", "bolt.urdf")
    model = rnea.load_robot(path)
    stray = [w for w in model.warnings if "zero mass with a non-zero inertia tensor" in w]
    assert stray, model.warnings
    assert any("FL_FOOT" in w for w in stray), model.warnings
    pm = pin.buildModelFromUrdf(str(path))
    q, qd, qdd = random_rows(model.n, N=30, seed=7)
    assert (
        rel_err(ours(model, q, qd, qdd), pinocchio_torques(pm, model.joint_names, q, qd, qdd))
        < 1e-9
    )
    # The warning reaches the command line as a warning, and check --strict counts it.
    result = run("check", path)
    assert result.exit_code == 0
    assert "FL_FOOT" in result.stderr + result.stdout


@needs_pinocchio
def test_pr2_mimic_joints_load_natively_and_lock_mimic_holds_them():
    path = _erd("pr2_description", "urdf", "pr2.urdf")
    import xml.etree.ElementTree as ET

    mimic = [
        j.get("name") for j in ET.parse(path).getroot().iter("joint") if j.find("mimic") is not None
    ]
    assert len(mimic) == 10
    native = rnea.load_robot(path)  # the mimic joints follow their masters (tests/test_mimic.py)
    assert set(native.joint_names) - set(native.coordinates.names) == set(mimic)
    model = rnea.load_robot(path, lock=["mimic"])
    held = set(mimic) | {"l_gripper_l_finger_joint", "r_gripper_l_finger_joint"}
    pm = pin.buildModelFromUrdf(str(path))
    full = list(pm.names)[1:]
    assert set(full) - set(model.joint_names) == held
    reduced = locked_pinocchio(pm, model.joint_names)
    q, qd, qdd = random_rows(model.n, N=5, seed=3)
    assert (
        rel_err(ours(model, q, qd, qdd), pinocchio_torques(reduced, model.joint_names, q, qd, qdd))
        < 1e-9
    )
    # On the command line, the same one word.
    assert run("check", path, "--lock", "mimic").exit_code == 0


HUGE = """<robot name="far"><link name="a"/>
<link name="b"><inertial><mass value="1"/><inertia ixx="IXX" ixy="0" ixz="0" iyy="IXX" iyz="0"
 izz="0.1"/></inertial></link>
<joint name="ja" type="revolute"><parent link="a"/><child link="b"/><origin xyz="X 0 0"/>
 <axis xyz="0 0 1"/></joint></robot>"""


def test_messages_name_the_urdf_not_the_internal_description(workdir, fails):
    """An origin 1e17 m away is refused in one line naming the URDF's joint and link (it
    once read "links[0].M: last row must be [0, 0, 0, 1]", then loaded and lost the
    torques' digits); the importer's warnings name the URDF's joint and link, never
    links[i]."""
    tmp_path = workdir
    far = tmp_path / "far.urdf"
    far.write_text(HUGE.replace("IXX", "0.1").replace("X", "1e17"))
    with pytest.raises(
        RobotError,
        match=r"joint 'ja' \(link 'b'\): its pose is 1e\+17 m "
        r"from the base: at most 1e\+06 m",
    ):
        rnea.load_robot(far)
    line = fails(
        ["import-urdf", "far.urdf", "-o", "OUT"],
        "far.urdf: joint 'ja' (link 'b')",
        "at most 1e+06 m",
    )
    assert "links[" not in line
    odd = tmp_path / "odd.urdf"
    odd.write_text(HUGE.replace("IXX", "0.01").replace("X", "0"))
    (warning,) = rnea.load_robot(odd).warnings
    assert warning.startswith("joint 'ja' (link 'b'): principal moments")
    result = run("import-urdf", odd)
    assert "rnea: warning:" in result.stderr
    assert "joint 'ja' (link 'b')" in result.stderr
    assert "links[" not in result.stderr


@pytest.mark.parametrize("name", ["robot.xml", "robot"])
def test_a_urdf_is_known_by_its_root_element_whatever_its_name(workdir, name):
    """A URDF saved as robot.xml or with no suffix loads as the .urdf does (it was "an XML
    file with root element <robot>, not a YAML description"): load_robot, a batch's
    workers (rnea.jobs.plan), explain --symbolic (rnea.explain.symbolic)."""
    Path(name).write_bytes(PENDULUM.read_bytes())
    want = rnea.load_robot(PENDULUM)
    got = rnea.load_robot(name)
    q, qd, qdd = random_rows(2, N=20, seed=5)
    np.testing.assert_array_equal(
        rnea.inverse_dynamics(got, q, qd, qdd), rnea.inverse_dynamics(want, q, qd, qdd)
    )
    from rnea.jobs.plan import Robot

    robot = Robot.load(name)
    assert robot.urdf
    np.testing.assert_array_equal(
        rnea.inverse_dynamics(robot.model(), q, qd, qdd), rnea.inverse_dynamics(want, q, qd, qdd)
    )
    pytest.importorskip("sympy")
    from rnea.explain import symbolic

    assert symbolic.load(name).n == 2
    out = run("explain", name, "--symbolic")
    assert out.exit_code == 0, out.output
    assert out.stdout == run("explain", PENDULUM, "--symbolic").stdout


@pytest.mark.parametrize("reach", [1e3, 1e5])
def test_a_fixed_base_far_from_the_origin_keeps_its_torques(reach):
    """A fixed base's torques do not depend on where it stands: the UR5 with its first
    joint moved out to 1e5 m gives the unmoved robot's torques (to the digits the distance
    costs); beyond MAX_REACH (1e6 m) the pose is refused, naming the joint."""
    text = UR5.read_text()
    home = 'xyz="0.0 0.0 0.089159"'
    assert text.count(home) == 1
    rng = np.random.default_rng(4)
    q, qd, qdd = rng.uniform(-2, 2, (3, 20, 6))
    near = model_from_urdf_text(text)
    moved = model_from_urdf_text(text.replace(home, f'xyz="{reach} {-reach} {reach}"'))
    want = rnea.inverse_dynamics(near, q, qd, qdd)
    got = rnea.inverse_dynamics(moved, q, qd, qdd)
    assert np.abs(got - want).max() < 1e-13 * reach * np.abs(want).max()
    for far in ("2e6 0 0", "1e17 1e17 1e17"):
        with pytest.raises(
            RobotError,
            match=r"ur5_robot.urdf: joint 'shoulder_pan_joint' "
            r"\(link 'shoulder_link'\): its pose is .* m from "
            r"the base: at most 1e\+06 m",
        ):
            model_from_urdf_text(text.replace(home, f'xyz="{far}"'), "ur5_robot.urdf")


def test_far_poses_name_the_yaml_key_the_mjcf_body_and_the_fixed_link(workdir, fails):
    """The reach bound holds for every way a pose is given: a YAML link's M, an MJCF body's
    pos, a URDF fixed link's origin (a frame of its parent) and a centre of mass."""
    Path("m.xml").write_text(
        '<mujoco model="m"><worldbody><body name="b" pos="0 3e6 0">'
        '<joint name="h" type="hinge" axis="0 0 1"/><geom type="sphere" '
        'size="0.1" mass="1"/></body></worldbody></mujoco>'
    )
    fails(["check", "m.xml"], "m.xml: joint 'h' (body 'b'): its pose is 3e+06 m from the base")
    d = {
        "links": [
            {
                "M": np.eye(4).tolist(),
                "A": [0, 0, 1, 0, 0, 0],
                "mass": 1.0,
                "inertia": [0.1, 0.1, 0.1],
            }
        ]
    }
    d["links"][0]["M"][2][3] = -5e6
    Path("r.yaml").write_text(yaml.safe_dump(d))
    fails(["check", "r.yaml"], "r.yaml: links[0].M: its pose is 5e+06 m from the base")
    G = np.diag([0.1, 0.1, 0.1, 1.0, 1.0, 1.0])
    G[:3, 3:] = [[0, 0, 0], [0, 0, -2e6], [0, 2e6, 0]]  # m [c]x, c = (2e6, 0, 0)
    G[3:, :3] = G[:3, 3:].T
    G[:3, :3] += 4e12 * np.diag([0, 1, 1])
    d["links"][0]["M"][2][3] = 0.0
    del d["links"][0]["mass"], d["links"][0]["inertia"]
    d["links"][0]["G"] = G.tolist()
    Path("g.yaml").write_text(yaml.safe_dump(d))
    fails(
        ["check", "g.yaml"], "g.yaml: links[0].G: its centre of mass is 2e+06 m from its link frame"
    )
    fixed = (
        HUGE.replace("IXX", "0.1")
        .replace("X", "0")
        .replace(
            "</robot>",
            '<link name="c"/><joint name="jf" type="fixed"><parent link="b"/>'
            '<child link="c"/><origin xyz="0 0 7e6"/></joint></robot>',
        )
    )
    Path("f.urdf").write_text(fixed)
    fails(["check", "f.urdf"], "f.urdf: link 'c': its pose is 7e+06 m from the link it is fixed to")


@needs_pinocchio
def test_merged_links_are_named_frames_of_the_model():
    """TALOS's left_sole_link (fixed to leg_left_6_link) is a Frame of the Model: its pose
    T_{0,parent}(q) M is Pinocchio's oMf; it survives YAML, and names a tip."""
    path = _erd("talos_data", "robots", "talos_reduced.urdf")
    model = rnea.load_robot(path)
    from rnea.model.frames import find_frame

    sole = find_frame(model, "left_sole_link")
    assert model.link_names[sole.parent] == "leg_left_6_link"
    with pytest.raises(ValueError, match="read-only"):
        sole.M[0, 0] = 2.0
    pm = pin.buildModelFromUrdf(str(path))
    data = pm.createData()
    q = np.random.default_rng(2).uniform(-1, 1, model.n)
    pin.framesForwardKinematics(pm, data, q)
    from rnea.io.loads import link_poses

    R, p = link_poses(model, q[None])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R[0, sole.parent], p[0, sole.parent]
    T = T @ sole.M
    assert np.allclose(T, data.oMf[pm.getFrameId("left_sole_link")].homogeneous, atol=1e-12)
    again = rnea.from_dict(yaml.safe_load(to_yaml(model.to_dict())), "again")
    assert [f.name for f in again.frames] == [f.name for f in model.frames]
    assert all(
        np.array_equal(a.M, b.M) and a.parent == b.parent
        for a, b in zip(again.frames, model.frames)
    )
    # A YAML tip may name the frame: {n+1} is then at it, on its link.
    d = model.to_dict()
    d["tip"] = {"link": "left_sole_link"}
    tipped = rnea.from_dict(d, "tipped")
    assert tipped.tip_link == sole.parent
    assert np.allclose(tipped.M_tip, rnea.load_robot(path, tip="left_sole_link").M_tip, atol=1e-12)
