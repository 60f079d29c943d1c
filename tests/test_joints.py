"""Ball, universal and planar joints (YAML ``type``, MJCF ball joints and equalities, URDF
planar joints) against MuJoCo's mj_inverse / mj_fullM / mj_forward (constraints off) and
Pinocchio's JointModelSpherical and JointModelPlanar, built by hand here."""

from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.model import ball, lie

DATA = Path(__file__).resolve().parent / "data"

mujoco = pytest.importorskip("mujoco")


def _mj(path):
    mm = mujoco.MjModel.from_xml_path(str(path))
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    return mm, mujoco.MjData(mm)


def _mj_states(mm, N, seed):
    """N random (qpos, qvel, qacc) of an MJCF model, its ball quaternions unit."""
    rng = np.random.default_rng(seed)
    qpos = mm.qpos0 + rng.normal(size=(N, mm.nq))
    for j in range(mm.njnt):
        if mm.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            a = mm.jnt_qposadr[j]
            qpos[:, a : a + 4] /= np.linalg.norm(qpos[:, a : a + 4], axis=1, keepdims=True)
    return qpos, rng.normal(size=(N, mm.nv)) * 1.5, rng.normal(size=(N, mm.nv)) * 2


def _mj_rows(mm, d, qpos, qvel, qacc):
    """MuJoCo's (qfrc_inverse, M, qacc of forward dynamics at that force) per row."""
    tau, M, fd = [], [], []
    for k in range(len(qpos)):
        d.qpos[:], d.qvel[:], d.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(mm, d)
        tau.append(d.qfrc_inverse.copy())
        full = np.zeros((mm.nv, mm.nv))
        mujoco.mj_fullM(mm, d, full)
        M.append(full)
        d.qfrc_applied[:] = tau[-1]
        mujoco.mj_forward(mm, d)
        fd.append(d.qacc.copy())
        d.qfrc_applied[:] = 0
    return np.array(tau), np.array(M), np.array(fd)


def _rnea_q(mm, qpos):
    """rnea's positions of an imported MJCF: q = qpos - qpos0, a ball's quaternion as is."""
    q = qpos - mm.qpos0
    for j in range(mm.njnt):
        if mm.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            a = mm.jnt_qposadr[j]
            q[:, a : a + 4] = qpos[:, a : a + 4]
    return q


def _close(actual, expected, tol=1e-9):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale)


@pytest.mark.parametrize("name", ["ball_chain", "ball_humanoid", "ball_after_hinge"])
def test_ball_models_match_mujoco(name):
    """Inverse dynamics, the mass matrix and forward dynamics of MJCF models with ball
    joints (a pendulum chain of three balls; a humanoid-like tree with ball neck, shoulders,
    hips and wrist) against MuJoCo, at random states."""
    path = DATA / f"{name}.xml"
    model = rnea.load_robot(path)
    mm, d = _mj(path)
    assert (model.coordinates.nq, model.coordinates.nv) == (mm.nq, mm.nv)
    assert model.virtual.sum() == 5 * len(model.coordinates.balls)
    qpos, qvel, qacc = _mj_states(mm, 12, seed=len(name))
    tau, M, fd = _mj_rows(mm, d, qpos, qvel, qacc)
    q = _rnea_q(mm, qpos)
    _close(rnea.inverse_dynamics(model, q, qvel, qacc), tau)
    _close(rnea.mass_matrix(model, q), M)
    _close(rnea.forward_dynamics(model, q, qvel, tau), fd, 1e-8)


def _merged(desc, names, kind):
    """The imported description ``desc`` with the links ``names`` (one MuJoCo body's
    hinges and slides, massless but the last) made one link of ``kind``: its axes and
    centre read off their screws in the last link's frame."""
    links = desc["links"]
    at = [next(k for k, e in enumerate(links) if e["name"] == n) for n in names]
    last = links[at[-1]]
    M_last_inv = lie.inv_se3(np.asarray(last["M"]))
    A = np.array([lie.adjoint(M_last_inv @ np.asarray(links[k]["M"])) @ links[k]["A"] for k in at])
    rotations = [a for a in A if np.linalg.norm(a[:3]) > 0]
    # v = c x w for a rotation through c: least squares over the rotations.
    rows = np.concatenate([-lie.skew(a[:3]) for a in rotations])
    center = np.linalg.lstsq(rows, np.concatenate([a[3:] for a in rotations]), rcond=None)[0]
    entry = {key: v for key, v in last.items() if key != "A"}
    entry.update(
        joint=names[-1].split(".")[0] if "." in names[-1] else last["joint"].rsplit("_", 1)[0],
        type=kind,
        center=center.tolist(),
        axes=[(a[:3] if kind == "universal" else a[3:]).tolist() for a in A[:2]],
    )
    entry["parent"] = links[at[0]].get("parent", "base")
    out = dict(desc, links=[*links[: at[0]], entry, *links[at[-1] + 1 :]])
    return out


def test_universal_and_planar_joints_match_mujoco():
    """YAML ``type: universal`` and ``type: planar`` links against MuJoCo's two hinges, and
    slide, slide, hinge, in one body (their coordinates are the same numbers)."""
    from rnea.model.mjcf import import_mjcf

    path = DATA / "universal_planar.xml"
    desc, _ = import_mjcf(path)
    desc = _merged(desc, ["cross.u_1", "cross"], "universal")
    desc = _merged(desc, ["slider.p_x", "slider.p_y", "slider"], "planar")
    assert [e.get("type") for e in desc["links"]] == ["universal", None, "planar", None]
    model = rnea.from_dict(desc)
    assert [e.kind for e in model.expansions] == ["universal", "planar"]
    assert model.coordinates.names == ("u_1", "u_2", "t", "p_x", "p_y", "p_theta", "a")
    assert model.coordinates.trivial
    mm, d = _mj(path)
    qpos, qvel, qacc = _mj_states(mm, 10, seed=3)
    tau, M, fd = _mj_rows(mm, d, qpos, qvel, qacc)
    q = qpos - mm.qpos0
    _close(rnea.inverse_dynamics(model, q, qvel, qacc), tau)
    _close(rnea.mass_matrix(model, q), M)
    _close(rnea.forward_dynamics(model, q, qvel, tau), fd, 1e-8)
    # Written back as one link each, and read again to the same kernel.
    again = rnea.from_dict(model.to_dict())
    assert again.to_dict() == model.to_dict()
    np.testing.assert_array_equal(again.A, model.A)
    np.testing.assert_array_equal(again.M, model.M)


def test_ball_yaml_matches_pinocchio_spherical():
    """A YAML ball joint (centre off the centre of mass) with a revolute child, against a
    Pinocchio model of JointModelSpherical + JointModelRevoluteUnaligned built by hand.
    Pinocchio's quaternion is (x, y, z, w); its v and tau are the child-frame ones."""
    pin = pytest.importorskip("pinocchio")
    rng = np.random.default_rng(7)
    R0 = lie.exp_se3(np.r_[0.3, -0.2, 0.5, 0, 0, 0])[:3, :3]
    p0 = np.array([0.1, 0.2, 0.9])
    com1 = np.array([0.05, -0.1, -0.3])
    I1 = np.array([[0.05, 0.002, 0.0], [0.002, 0.04, 0.001], [0.0, 0.001, 0.03]])
    p2 = np.array([0.1, 0.0, -0.5])  # the child joint in the ball's joint frame
    axis2 = np.array([0.0, 0.6, 0.8])
    com2 = np.array([0.0, 0.1, -0.2])
    I2 = np.diag([0.01, 0.02, 0.015])
    pm = pin.Model()
    pm.gravity.linear = np.array([0.0, 0.5, -9.81])
    j1 = pm.addJoint(0, pin.JointModelSpherical(), pin.SE3(R0, p0), "ball")
    pm.appendBodyToJoint(j1, pin.Inertia(1.5, com1, I1), pin.SE3.Identity())
    j2 = pm.addJoint(j1, pin.JointModelRevoluteUnaligned(axis2), pin.SE3(np.eye(3), p2), "hinge")
    pm.appendBodyToJoint(j2, pin.Inertia(0.7, com2, I2), pin.SE3.Identity())
    pd = pm.createData()

    def pose(R, p):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p
        return T

    J1 = pose(R0, p0)  # the ball's joint frame at home, in {0}
    M1 = J1 @ pose(np.eye(3), com1)
    M2 = J1 @ pose(np.eye(3), p2 + com2)
    desc = {
        "gravity": pm.gravity.linear.tolist(),
        "links": [
            {"name": "l1", "joint": "ball", "type": "ball", "center": (-com1).tolist(),
             "M": M1.tolist(), "mass": 1.5, "inertia": I1.tolist()},
            {"name": "l2", "joint": "hinge", "M": M2.tolist(),
             "A": np.r_[axis2, np.cross(-com2, axis2)].tolist(), "mass": 0.7,
             "inertia": I2.tolist()},
        ],
    }  # fmt: skip
    model = rnea.from_dict(desc)
    N = 10
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    th = rng.normal(size=N)
    v = rng.normal(size=(N, 4))
    a = rng.normal(size=(N, 4))
    q = np.column_stack([quat, th])
    tau = rnea.inverse_dynamics(model, q, v, a)
    M = rnea.mass_matrix(model, q)
    for k in range(N):
        qp = np.r_[quat[k, 1:], quat[k, 0], th[k]]
        _close(tau[k], pin.rnea(pm, pd, qp, v[k], a[k]))
        _close(M[k], pin.crba(pm, pd, qp), 1e-12)
        _close(rnea.forward_dynamics(model, q[k], v[k], tau[k]), a[k], 1e-9)


def test_planar_urdf_and_yaml_match_pinocchio_planar(tmp_path):
    """A URDF planar joint (imported as type: planar) against Pinocchio's URDF model
    (JointModelPlanar). Pinocchio's q = (x, y, cos, sin) and its v = (v_x, v_y, w) in the
    moving frame; rnea's coordinates are x, y, theta and their rates in the plane's frame:
    (xd, yd) = R v, (xdd, ydd) = R (a + w (-v_y, v_x)), tau_pin = (R^T f, m)."""
    pin = pytest.importorskip("pinocchio")
    urdf = tmp_path / "planar.urdf"
    urdf.write_text(PLANAR_URDF)
    model = rnea.load_robot(urdf)
    assert model.coordinates.names == ("plane_x", "plane_y", "plane_theta", "elbow")
    assert [e.kind for e in model.expansions] == ["planar"]
    pm = pin.buildModelFromUrdf(str(urdf))
    pd = pm.createData()
    rng = np.random.default_rng(11)
    for _ in range(8):
        x, y, th, el = rng.normal(size=4)
        vx, vy, w, vel = rng.normal(size=4)
        ax, ay, aw, ael = rng.normal(size=4)
        c, s = np.cos(th), np.sin(th)
        R = np.array([[c, -s], [s, c]])
        qd_xy = R @ [vx, vy]
        qdd_xy = R @ (np.array([ax, ay]) + w * np.array([-vy, vx]))
        q = np.array([x, y, th, el])
        qd = np.r_[qd_xy, w, vel]
        qdd = np.r_[qdd_xy, aw, ael]
        tau = rnea.inverse_dynamics(model, q, qd, qdd)
        ref = pin.rnea(pm, pd, np.array([x, y, c, s, el]), np.array([vx, vy, w, vel]),
                       np.array([ax, ay, aw, ael]))  # fmt: skip
        _close(np.r_[R.T @ tau[:2], tau[2:]], ref)


PLANAR_URDF = """<robot name="planar_test">
  <link name="world_link"/>
  <link name="puck"><inertial><origin xyz="0.1 -0.05 0.02" rpy="0.1 0.2 0.3"/>
    <mass value="2"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
  </inertial></link>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="plane" type="planar"><parent link="world_link"/><child link="puck"/>
    <origin xyz="0.3 0.1 0.5" rpy="0.4 -0.2 0.1"/><axis xyz="0 0 1"/></joint>
  <joint name="elbow" type="revolute"><parent link="puck"/><child link="arm"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/>
    <limit effort="10" velocity="10" lower="-3" upper="3"/></joint>
</robot>
"""


def test_urdf_planar_normal_off_z_is_the_plane_normal(tmp_path):
    """The URDF axis of a planar joint is its plane's normal: the in-plane directions are
    orthogonal to it, and the rotation is about it (a tilted normal)."""
    urdf = tmp_path / "p.urdf"
    urdf.write_text(
        PLANAR_URDF.replace('<axis xyz="0 0 1"/></joint>', '<axis xyz="1 1 0"/></joint>', 1)
    )
    model = rnea.load_robot(urdf)
    (e,) = model.expansions
    n = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    x, y = np.array(e.axes)
    assert abs(x @ n) < 1e-15
    assert abs(y @ n) < 1e-15
    np.testing.assert_allclose(np.cross(x, y), n, atol=1e-15)
    np.testing.assert_allclose(model.A[e.kernel[-1], :3], n, atol=1e-15)


def test_mjcf_joint_equality_is_a_mimic():
    """<equality><joint polycoef> -> the mimic key (multiplier polycoef[1], offset
    polycoef[0], q counted from qpos0): MuJoCo's own constraint residual is zero at the
    coupled positions, and the masters' torques are MuJoCo's with the mimics' added
    (tau_u = P^T tau)."""
    path = DATA / "mimic_equality.xml"
    model = rnea.load_robot(path)
    assert model.coordinates.names == ("j1", "finger_l")
    assert [(m.joint, m.master, m.multiplier, m.offset) for m in model.mimic] == [
        (2, 1, 1.0, 0.0),
        (3, 2, -3.0, 0.2),
    ]
    mm = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(mm)
    rng = np.random.default_rng(5)
    N = 6
    q = rng.normal(size=(N, 2))
    qd = rng.normal(size=(N, 2))
    qdd = rng.normal(size=(N, 2))
    P = model.coordinates.P  # kernel joints j1, finger_l, finger_r, flap
    tau_u = rnea.inverse_dynamics(model, q, qd, qdd)
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    for k in range(N):
        q_k = P @ q[k] + [0, 0, 0, 0.2]
        d.qpos[:] = mm.qpos0 + q_k
        d.qvel[:], d.qacc[:] = P @ qd[k], P @ qdd[k]
        mujoco.mj_inverse(mm, d)
        _close(tau_u[k], P.T @ d.qfrc_inverse)
        mujoco.mj_forward(mm, d)
        assert d.nefc == 0
    mm.opt.disableflags = 0
    for k in range(N):  # the equality rows' residuals, constraints on
        d.qpos[:] = mm.qpos0 + P @ q[k] + [0, 0, 0, 0.2]
        mujoco.mj_forward(mm, d)
        eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert eq.sum() == 2
        assert np.abs(d.efc_pos[eq]).max() < 1e-12


LOOPS = """<mujoco model="four_bar">
  <worldbody>
    <body name="crank" pos="0 0 0">
      <joint name="crank" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" mass="0.2"/>
      <body name="coupler" pos="0.1 0 0" quat="0.9 0 0.3 0">
        <joint name="coupler" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.01" mass="0.3"/>
        <site name="coupler_end" pos="0.3 0 0" quat="0.6 0 0.8 0"/>
      </body>
    </body>
    <body name="rocker" pos="0.3 0 0">
      <joint name="rocker" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.01" mass="0.25"/>
      <site name="rocker_tip" pos="0 0 0.2" quat="0.8 0.6 0 0"/>
    </body>
    <body name="plate" pos="0 0.5 0">
      <joint name="plate" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.05 0.05 0.01" mass="0.5"/>
    </body>
  </worldbody>
  <equality>
    <connect name="pin" body1="coupler" body2="rocker" anchor="0.3 0 0"/>
    <weld name="glue" body1="plate" body2="crank" anchor="0.02 0.03 0"/>
  </equality>
  <actuator><motor joint="crank"/><motor joint="plate"/></actuator>
</mujoco>
"""


def test_mjcf_connect_and_weld_become_loops(tmp_path):
    """<equality connect|weld> -> the top-level ``loops`` entries (point, weld) between two
    frames written under ``frames``; each pair coincides where MuJoCo says at qpos0 (a
    connect: the anchor; a weld: the whole frame), and the actuated joints are the
    motors'."""
    from rnea.model.mjcf import import_mjcf

    path = tmp_path / "loops.xml"
    path.write_text(LOOPS)
    desc, _ = import_mjcf(path)
    assert desc["loops"] == [
        {"name": "pin", "type": "point", "a": "pin_a", "b": "pin_b"},
        {"name": "glue", "type": "weld", "a": "glue_a", "b": "glue_b"},
    ]
    assert desc["actuated"] == ["crank", "plate"]
    assert desc["name"] == "four_bar"
    model = rnea.from_dict(desc)  # the closed mechanism loads (rnea.model.loops)
    assert [loop.type for loop in model.loops.loops] == ["point", "weld"]
    links = {e["name"]: np.asarray(e["M"]) for e in desc["links"]}
    links["base"] = np.eye(4)
    mm = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(mm)
    mujoco.mj_kinematics(mm, d)
    world = {f["name"]: links[f["link"]] @ np.asarray(f["M"]) for f in desc["frames"]}
    # The connect's anchor, in coupler's frame, is the point both frames are at.
    anchor = d.xpos[mm.body("coupler").id] + d.xmat[mm.body("coupler").id].reshape(3, 3) @ [
        0.3,
        0,
        0,
    ]
    np.testing.assert_allclose(world["pin_a"][:3, 3], anchor, atol=1e-12)
    np.testing.assert_allclose(world["pin_b"][:3, 3], anchor, atol=1e-12)
    np.testing.assert_allclose(world["glue_a"], world["glue_b"], atol=1e-12)
    crank = d.xpos[mm.body("crank").id] + d.xmat[mm.body("crank").id].reshape(3, 3) @ [
        0.02,
        0.03,
        0,
    ]
    np.testing.assert_allclose(world["glue_b"][:3, 3], crank, atol=1e-12)


def test_mjcf_connect_between_sites_is_between_the_sites(tmp_path):
    from rnea.model.mjcf import import_mjcf

    path = tmp_path / "loops.xml"
    path.write_text(
        LOOPS.replace(
            'body1="coupler" body2="rocker" anchor="0.3 0 0"',
            'site1="coupler_end" site2="rocker_tip"',
        ).replace(
            '<weld name="glue" body1="plate" body2="crank" anchor="0.02 0.03 0"/>',
            '<weld name="glue" site1="rocker_tip" site2="coupler_end"/>',
        )
    )
    desc, _ = import_mjcf(path)
    frames = {f["name"]: f for f in desc["frames"]}
    assert (frames["pin_a"]["link"], frames["pin_b"]["link"]) == ("coupler", "rocker")
    links = {e["name"]: np.asarray(e["M"]) for e in desc["links"]}
    world = {k: links[f["link"]] @ np.asarray(f["M"]) for k, f in frames.items()}
    mm = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(mm)
    mujoco.mj_kinematics(mm, d)
    for frame, site in (("pin_a", "coupler_end"), ("pin_b", "rocker_tip")):
        np.testing.assert_allclose(world[frame][:3, 3], d.site(site).xpos, atol=1e-12)
        # A point constraint: the frame keeps its link's axes.
        np.testing.assert_allclose(np.asarray(frames[frame]["M"])[:3, :3], np.eye(3), atol=1e-15)
    # A weld between sites: each frame is its site's whole frame.
    for frame, site in (("glue_a", "rocker_tip"), ("glue_b", "coupler_end")):
        np.testing.assert_allclose(world[frame][:3, 3], d.site(site).xpos, atol=1e-12)
        np.testing.assert_allclose(
            world[frame][:3, :3], d.site(site).xmat.reshape(3, 3), atol=1e-12
        )


BAD_YAML = [
    ({"type": "ball", "A": [0, 0, 1, 0, 0, 0]}, "links[0].A", "a ball joint takes no 'A'"),
    ({"type": "ball", "viscous": 0.1}, "links[0].viscous", "a ball joint takes no 'viscous'"),
    ({"type": "ball", "axes": [[1, 0, 0], [0, 1, 0]]}, "links[0].axes", "a ball joint has no axes"),
    ({"type": "universal"}, "links[0]", "missing axes"),
    ({"type": "universal", "axes": [[1, 0, 0], [2, 0, 0]]}, "links[0].axes", "parallel"),
    ({"type": "planar", "axes": [[1, 0, 0], [1, 1, 0]]}, "links[0].axes", "orthogonal"),
    ({"type": "spherical"}, "links[0].type", "expected one of revolute"),
    ({"type": "prismatic", "A": [0, 0, 1, 0, 0, 0]}, "links[0].type", "the screw A is revolute"),
    ({"center": [0, 0, 1], "A": [0, 0, 1, 0, 0, 0]}, "links[0].center", "type: ball"),
    ({"type": "revolute", "center": [0, 0, 1], "A": [0, 0, 1, 0, 0, 0]}, "links[0].center",
     "takes A or S, not 'center'"),
]  # fmt: skip


@pytest.mark.parametrize(("extra", "where", "fragment"), BAD_YAML)
def test_bad_joint_kinds_are_one_line_errors(fails, extra, where, fragment):
    import yaml

    link = {"name": "l1", "M": np.eye(4).tolist(), "mass": 1.0, "inertia": [0.1, 0.1, 0.1]}
    if extra.get("type") not in ("ball", "universal", "planar", "spherical"):
        link["A"] = [0, 0, 1, 0, 0, 0]
    link.update(extra)
    Path("bad.yaml").write_text(yaml.safe_dump({"links": [link]}))
    fails(["check", "bad.yaml"], "bad.yaml", where, fragment)


def test_mimic_of_a_ball_joint_is_a_one_line_error(fails):
    import yaml

    links = [
        {"name": "l1", "joint": "b", "type": "ball", "M": np.eye(4).tolist(), "mass": 1.0},
        {"name": "l2", "joint": "h", "M": np.eye(4).tolist(), "A": [0, 0, 1, 0, 0, 0],
         "mass": 1.0, "mimic": {"joint": "b"}},
    ]  # fmt: skip
    Path("bad.yaml").write_text(yaml.safe_dump({"links": links}))
    fails(["check", "bad.yaml"], "bad.yaml", "links[1].mimic", "a ball joint")


@pytest.mark.parametrize(
    ("equality", "fragment"),
    [
        ('<joint joint1="b" joint2="a" polycoef="0 1 0.5 0 0"/>', "quadratic"),
        ('<joint joint1="b"/>', "without joint2"),
        ('<joint joint1="s" joint2="a"/>', "MuJoCo cannot compile"),
    ],
)
def test_bad_mjcf_equalities_are_one_line_errors(fails, equality, fragment):
    Path("m.xml").write_text(
        '<mujoco><worldbody><body name="A"><joint name="a"/><geom size="0.1" mass="1"/>'
        '<body name="B"><joint name="b"/><geom size="0.1" mass="1"/>'
        '<body name="S"><joint name="s" type="ball"/><geom size="0.1" mass="1"/></body>'
        f"</body></body></worldbody><equality>{equality}</equality></mujoco>"
    )
    fails(["check", "m.xml"], "m.xml", fragment)


def test_mjcf_ball_import_writes_yaml_that_reads_back(tmp_path):
    """``rnea import-mjcf`` of a ball model: the YAML has ``type: ball`` links with their
    centres, and the model read back gives the same torques, bit for bit."""
    from conftest import invoke

    out = tmp_path / "chain.yaml"
    result = invoke(["import-mjcf", DATA / "ball_chain.xml", "-o", out])
    assert result.exit_code == 0, result.output
    text = out.read_text()
    assert text.count("type: ball") == 3
    again = rnea.load_robot(out)
    model = rnea.load_robot(DATA / "ball_chain.xml")
    mm, _ = _mj(DATA / "ball_chain.xml")
    qpos, qvel, qacc = _mj_states(mm, 4, seed=9)
    np.testing.assert_array_equal(
        rnea.inverse_dynamics(again, qpos, qvel, qacc),
        rnea.inverse_dynamics(model, qpos, qvel, qacc),
    )


def test_ball_kernel_names_and_virtual_links():
    model = rnea.load_robot(DATA / "ball_chain.xml")
    b1 = model.coordinates.balls[0]
    assert len(model.coordinates.balls) == 3
    assert b1.name == "s1"
    assert [model.joint_names[k] for k in b1.kernel] == [
        f"s1_{s}" for s in ("rx", "ry", "rz", "wx", "wy", "wz")
    ]
    assert [model.link_names[k] for k in b1.kernel][-1] == "b1"
    assert model.virtual[list(b1.kernel[:5])].all()
    assert not model.virtual[b1.kernel[5]]
    assert not model.G[model.virtual].any()
    np.testing.assert_allclose(model.A[list(b1.kernel)], ball.screws(model.expansions[0].center))


def test_simulate_a_ball_chain_keeps_its_energy():
    """Free motion of the three-ball pendulum (no torque): kinetic plus potential energy
    stays what it was, the quaternions unit."""
    model = rnea.load_robot(DATA / "ball_chain.xml")
    mm, _ = _mj(DATA / "ball_chain.xml")
    qpos, qvel, _ = _mj_states(mm, 1, seed=2)
    t = np.linspace(0.0, 0.5, 51)
    sim = rnea.simulate(
        model, t, np.zeros((t.size, model.coordinates.nv)), qpos[0], qvel[0], dt=1e-3
    )

    def energy(q, v):
        M = rnea.mass_matrix(model, q)
        kinetic = 0.5 * np.einsum("ni,nij,nj->n", v, M, v)
        com = rnea.center_of_mass(model, q).c
        return kinetic - model.total_mass() * com @ model.gravity

    E = energy(sim.q, sim.qd)
    assert np.abs(E - E[0]).max() < 1e-6 * max(1.0, abs(E[0]))
    for b in model.coordinates.balls:
        np.testing.assert_allclose(
            np.linalg.norm(sim.q[:, b.q0 : b.q0 + 4], axis=1), 1.0, atol=1e-12
        )
    # It moved: the test is not of a body at rest.
    assert np.abs(sim.q[-1] - sim.q[0]).max() > 0.1


def test_ball_derivatives_and_regressor_match_mujoco():
    """id_derivatives of the humanoid's coordinates against MuJoCo's mjd_inverseFD (its
    position perturbation of a ball is q (x) exp(delta), rnea's chart), to its finite
    differences' precision; the regressor's identity tau = Y parameters, the virtual
    links' parameters left out."""
    path = DATA / "ball_humanoid.xml"
    model = rnea.load_robot(path)
    mm, d = _mj(path)
    qpos, qvel, qacc = _mj_states(mm, 3, seed=1)
    q = _rnea_q(mm, qpos)
    D = rnea.id_derivatives(model, q, qvel, qacc)
    nv = mm.nv
    for k in range(3):
        d.qpos[:], d.qvel[:], d.qacc[:] = qpos[k], qvel[k], qacc[k]
        ref = [np.zeros((nv, nv)) for _ in range(3)]
        mujoco.mjd_inverseFD(mm, d, 1e-7, 1, *ref, None, None, None, None)
        for ours, theirs in zip(D, ref):  # MuJoCo's rows are the perturbations
            _close(ours[k], theirs.T, 1e-6)
    Y = rnea.regressor(model, q, qvel, qacc)
    params = rnea.parameters(model)
    assert params.size == 10 * int((~model.virtual).sum())
    _close(Y @ params, rnea.inverse_dynamics(model, q, qvel, qacc), 1e-12)


def test_ball_humanoid_on_a_free_joint_matches_mujoco(tmp_path):
    """The humanoid on a free joint: a floating base with ball joints, the free joint's
    qvel/qacc turned into the body twist and its rate (docs/tables.md), MuJoCo's force
    (world) and torque (body) into the residual wrench in {b}."""
    text = (DATA / "ball_humanoid.xml").read_text()
    text = text.replace(
        '<body name="torso" pos="0 0 1.2">', '<body name="torso" pos="0 0 1.2"><freejoint/>'
    )
    path = tmp_path / "free.xml"
    path.write_text(text)
    model = rnea.load_robot(path)
    mm, d = _mj(path)
    assert model.floating
    qpos, qvel, qacc = _mj_states(mm, 8, seed=4)
    qpos[:, 3:7] /= np.linalg.norm(qpos[:, 3:7], axis=1, keepdims=True)
    tau, _, _ = _mj_rows(mm, d, qpos, qvel, qacc)
    R = ball.rotation(qpos[:, 3:7])
    w, v_b = qvel[:, 3:6], np.einsum("nji,nj->ni", R, qvel[:, :3])
    dv_b = np.einsum("nji,nj->ni", R, qacc[:, :3]) - np.cross(w, v_b)
    base = rnea.BaseState(qpos[:, :7], np.c_[w, v_b], np.c_[qacc[:, 3:6], dv_b])
    ours = rnea.inverse_dynamics(
        model, _rnea_q(mm, qpos)[:, 7:], qvel[:, 6:], qacc[:, 6:], base=base
    )
    ref = np.c_[tau[:, 3:6], np.einsum("nji,nj->ni", R, tau[:, :3]), tau[:, 6:]]
    _close(ours, ref)


def test_ball_chain_through_rnea_torques(tmp_path):
    """``rnea torques`` on the MJCF ball chain: the ball columns by name (qpos quaternion,
    qvel, qacc), the torques out as NAME_mx.. and tau4, MuJoCo's numbers."""
    from conftest import invoke, read_csv, write_csv

    path = DATA / "ball_chain.xml"
    mm, d = _mj(path)
    qpos, qvel, qacc = _mj_states(mm, 6, seed=8)
    tau, _, _ = _mj_rows(mm, d, qpos, qvel, qacc)
    header = ["t"]
    for s in ("s1", "s2", "s3"):
        header += [f"{s}_q{c}" for c in "wxyz"]
    header += ["q4"]
    for s in ("s1", "s2", "s3"):
        header += [f"{s}_w{c}" for c in "xyz"]
    header += ["qd4"]
    for s in ("s1", "s2", "s3"):
        header += [f"{s}_dw{c}" for c in "xyz"]
    header += ["qdd4"]
    data = np.column_stack([np.arange(6) * 0.01, qpos, qvel, qacc])
    traj = write_csv(tmp_path / "in.csv", header, data)
    result = invoke(["torques", path, traj, "-o", tmp_path / "out.csv"])
    assert result.exit_code == 0, result.output
    names, out = read_csv(tmp_path / "out.csv")
    expected = ["t"] + [f"{s}_m{c}" for s in ("s1", "s2", "s3") for c in "xyz"] + ["tau4"]
    assert list(names) == expected
    _close(out[:, 1:], tau)


def test_check_names_the_ball_joints_and_marks_virtual_links():
    from conftest import invoke

    result = invoke(["check", DATA / "ball_chain.xml"])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert sum(line.endswith("(virtual)") for line in lines) == 15
    assert "ball, universal and planar joints: 3 (s1 (ball on b1, 6 kernel joints)" in result.output
    plain = invoke(["check", "ur5"]).output
    assert "virtual" not in plain
    assert "ball, universal" not in plain


def test_frames_and_tip_on_a_ball_link_move_with_it():
    """A named frame and the tip on ball links keep their link through the expansion: their
    poses (rnea.frame_placements on the coordinates) are MuJoCo's body poses times the
    frame's; the description written back (to_dict) reads to the same model."""
    from rnea.model.mjcf import import_mjcf

    desc, _ = import_mjcf(DATA / "ball_chain.xml")
    X = lie.exp_se3(np.r_[0.2, -0.1, 0.3, 0.05, 0.02, -0.1])
    desc["frames"] = [{"name": "pad", "link": "b2", "M": X.tolist()}]
    desc["tip"] = {"link": "b3"}
    model = rnea.from_dict(desc)
    b2 = model.link_names.index("b2")
    assert model.frames[0].parent == b2
    assert model.link_names[model.tip_link] == "b3"
    again = rnea.from_dict(model.to_dict())
    assert again.to_dict() == model.to_dict()
    assert [e.kind for e in again.expansions] == ["ball"] * 3
    mm, d = _mj(DATA / "ball_chain.xml")
    qpos, _, _ = _mj_states(mm, 5, seed=12)
    T = rnea.frame_placements(model, qpos, ["pad", "b3"])
    for k in range(5):
        d.qpos[:] = qpos[k]
        mujoco.mj_kinematics(mm, d)
        for f, (body, extra) in enumerate((("b2", X), ("b3", np.eye(4)))):
            B = np.eye(4)
            B[:3, :3] = d.body(body).xmat.reshape(3, 3)
            B[:3, 3] = d.body(body).xpos
            C = np.eye(4)
            C[:3, 3] = mm.body(body).ipos
            np.testing.assert_allclose(T[k, f], B @ C @ extra, atol=1e-12)


def test_import_urdf_writes_the_planar_joint_back(tmp_path):
    from conftest import invoke

    urdf = tmp_path / "planar.urdf"
    urdf.write_text(PLANAR_URDF)
    out = tmp_path / "planar.yaml"
    result = invoke(["import-urdf", urdf, "-o", out])
    assert result.exit_code == 0, result.output
    assert "planar joint's <limit>" not in result.stderr  # the planar joint has none
    text = out.read_text()
    assert "type: planar" in text
    model, again = rnea.load_robot(urdf), rnea.load_robot(out)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.normal(size=(5, 4)) for _ in range(3))
    np.testing.assert_array_equal(
        rnea.inverse_dynamics(again, q, qd, qdd), rnea.inverse_dynamics(model, q, qd, qdd)
    )
    limited = PLANAR_URDF.replace(
        '<axis xyz="0 0 1"/></joint>',
        '<axis xyz="0 0 1"/><limit effort="3" velocity="1"/></joint>',
        1,
    )
    urdf.write_text(limited)
    result = invoke(["import-urdf", urdf, "-o", out])
    assert result.exit_code == 0, result.output
    assert "joint 'plane': a planar joint's <limit> and <dynamics> are left out" in result.stderr


def test_a_kernel_name_taken_by_another_link_is_a_one_line_error(fails):
    import yaml

    links = [
        {"name": "l1", "joint": "sh", "type": "ball", "M": np.eye(4).tolist(), "mass": 1.0},
        {"name": "l2", "joint": "sh_wx", "M": np.eye(4).tolist(), "A": [0, 0, 1, 0, 0, 0],
         "mass": 1.0},
    ]  # fmt: skip
    Path("bad.yaml").write_text(yaml.safe_dump({"links": links}))
    fails(["check", "bad.yaml"], "links[0]", "joint name 'sh_wx' is also links[1]'s", "ball")
    links[1]["joint"], links[1]["name"] = "el", "l1_ry"
    Path("bad.yaml").write_text(yaml.safe_dump({"links": links}))
    fails(["check", "bad.yaml"], "links[0]", "link name 'l1_ry' is also links[1]'s")


def test_mjcf_connect_to_the_world_is_a_loop_on_the_base(tmp_path):
    """A connect whose body2 is left out (the world): frame b is on the base, at the
    anchor's place at qpos0."""
    from rnea.model.mjcf import import_mjcf

    path = tmp_path / "loops.xml"
    path.write_text(
        LOOPS.replace(
            'body1="coupler" body2="rocker" anchor="0.3 0 0"', 'body1="coupler" anchor="0.3 0 0"'
        )
    )
    desc, _ = import_mjcf(path)
    frames = {f["name"]: f for f in desc["frames"]}
    assert (frames["pin_a"]["link"], frames["pin_b"]["link"]) == ("coupler", "base")
    mm = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(mm)
    mujoco.mj_kinematics(mm, d)
    anchor = d.body("coupler").xpos + d.body("coupler").xmat.reshape(3, 3) @ [0.3, 0, 0]
    np.testing.assert_allclose(np.asarray(frames["pin_b"]["M"])[:3, 3], anchor, atol=1e-12)
