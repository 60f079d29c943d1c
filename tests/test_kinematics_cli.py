"""``rnea kinematics ROBOT TRAJ --frames A,B``: each frame's pose, twist, acceleration and
Jacobian, the centre of mass and the centroidal momentum per row, against Pinocchio's
updateFramePlacements, getFrameVelocity, getFrameAcceleration, computeFrameJacobian,
centerOfMass and computeCentroidalMomentum (LOCAL, WORLD and LOCAL_WORLD_ALIGNED), on the
Panda arm's URDF (its merged panda_link8 a frame) and on a floating biped; and its bad
inputs, one line each.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import invoke, read_csv, write_csv

import rnea

DATA = Path(__file__).resolve().parent / "data" / "urdf"
PANDA = DATA / "panda_arm.urdf"
BIPED = DATA / "biped_soles.urdf"
REFERENCES = {
    "local": pin.ReferenceFrame.LOCAL,
    "world": pin.ReferenceFrame.WORLD,
    "aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}
TWIST = ("wx", "wy", "wz", "vx", "vy", "vz")


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / max(1.0, np.abs(b).max()))


def wv(x):
    """Pinocchio's (v, w) (or (f, m), (l, k)) as rnea's angular-first order."""
    x = np.asarray(x)
    return np.concatenate([x[..., 3:6], x[..., :3]], axis=-1)


def table(path):
    header, values = read_csv(path)
    return {c: values[:, i] for i, c in enumerate(header)}


def block(cols, names):
    return np.column_stack([cols[c] for c in names])


def frame_id(pm, model, name):
    """Pinocchio's frame of rnea's ``name``: a link's is its frame {i} at the link's centre
    of mass (the URDF link's axes), added to ``pm`` at the joint's inertia lever; a named
    frame's is the URDF link's."""
    if name not in model.link_names:
        return pm.getFrameId(name)
    j = pm.frames[pm.getFrameId(name)].parentJoint
    at = pin.SE3(np.eye(3), pm.inertias[j].lever)
    return pm.addFrame(pin.Frame(f"{name}@com", j, 0, at, pin.FrameType.OP_FRAME))


def _rows(n, N, seed):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-1.3, 1.3, (N, n)) for _ in range(3))


def _joint_header(n):
    return [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]


@pytest.mark.parametrize("reference", ["local", "world", "aligned"])
def test_panda_frames_match_pinocchio(workdir, reference):
    model = rnea.load_robot(PANDA)
    n, N = model.n, 6
    q, qd, qdd = _rows(n, N, {"local": 1, "world": 2, "aligned": 3}[reference])
    write_csv("traj.csv", ["t", *_joint_header(n)], np.column_stack([np.arange(N), q, qd, qdd]))
    frames = ["panda_link8", "panda_link4", "panda_link1"]
    res = invoke(
        ["kinematics", PANDA, "traj.csv", "--frames", ",".join(frames), "--reference",
         reference, "--jacobian", "--com", "--momentum", "-o", "k.csv"]
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    out = table("k.csv")
    assert next(iter(out)) == "t"

    pm = pin.buildModelFromUrdf(str(PANDA))
    ids = [frame_id(pm, model, a) for a in frames]
    data = pm.createData()
    ref = REFERENCES[reference]
    for a, fid in zip(frames, ids):
        T, V, A, J = [], [], [], []
        for r in range(N):
            pin.forwardKinematics(pm, data, q[r], qd[r], qdd[r])
            pin.updateFramePlacements(pm, data)
            T.append(data.oMf[fid].homogeneous)
            V.append(wv(pin.getFrameVelocity(pm, data, fid, ref).vector))
            A.append(wv(pin.getFrameAcceleration(pm, data, fid, ref).vector))
            J.append(wv(pin.computeFrameJacobian(pm, data, q[r], fid, ref).T).T)
        T = np.array(T)
        assert rel(block(out, [f"{a}_{c}" for c in "xyz"]), T[:, :3, 3]) < 1e-12
        quat = block(out, [f"{a}_q{c}" for c in "wxyz"])
        assert (quat[:, 0] >= 0).all()
        R = [pin.Quaternion(*w).matrix() for w in quat]
        assert rel(R, T[:, :3, :3]) < 1e-12
        assert rel(block(out, [f"{a}_{c}" for c in TWIST]), np.array(V)) < 1e-12
        assert rel(block(out, [f"{a}_d{c}" for c in TWIST]), np.array(A)) < 1e-12
        cols = [f"J_{a}_{r}_{j}" for r in TWIST for j in range(1, n + 1)]
        assert rel(block(out, cols), np.array(J).reshape(N, -1)) < 1e-12
    com, vcom, h = [], [], []
    for r in range(N):
        pin.centerOfMass(pm, data, q[r], qd[r])
        com.append(data.com[0].copy())
        vcom.append(data.vcom[0].copy())
        h.append(wv(pin.computeCentroidalMomentum(pm, data, q[r], qd[r]).vector))
    assert rel(block(out, ["com_x", "com_y", "com_z"]), np.array(com)) < 1e-12
    assert rel(block(out, ["com_vx", "com_vy", "com_vz"]), np.array(vcom)) < 1e-12
    h_cols = ["h_kx", "h_ky", "h_kz", "h_lx", "h_ly", "h_lz"]
    assert rel(block(out, h_cols), np.array(h)) < 1e-12


def test_floating_biped_sole_matches_pinocchio_free_flyer(workdir):
    """A floating base: the sole's pose in {s}, its twist and its Jacobian with the base's
    six columns first (base_wx..base_vz, the body twist), as Pinocchio's free flyer."""
    model = rnea.load_robot(BIPED, floating=True)
    n, N = model.n, 5
    rng = np.random.default_rng(8)
    q, qd, qdd = _rows(n, N, 4)
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.column_stack([rng.normal(size=(N, 3)), quat])
    twist, dtwist = rng.normal(size=(N, 6)), rng.normal(size=(N, 6))
    base = [f"base_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
    base += [f"base_{c}" for c in TWIST] + [f"base_d{c}" for c in TWIST]
    write_csv(
        "walk.csv",
        [*_joint_header(n), *base],
        np.column_stack([q, qd, qdd, pose, twist, dtwist]),
    )
    res = invoke(
        ["kinematics", BIPED, "--floating", "walk.csv", "--frames", "left_sole_link,base",
         "--jacobian", "--com", "--names", "joints"]
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    out = table(res.stdout)

    pm = pin.buildModelFromUrdf(str(BIPED), pin.JointModelFreeFlyer())
    data = pm.createData()
    sole = pm.getFrameId("left_sole_link")
    loc = pin.ReferenceFrame.LOCAL
    T, V, A, J, com = [], [], [], [], []
    for r in range(N):
        x = np.r_[pose[r, :3], quat[r, 1:], quat[r, 0], q[r]]
        v = np.r_[twist[r, 3:], twist[r, :3], qd[r]]
        a = np.r_[dtwist[r, 3:], dtwist[r, :3], qdd[r]]
        pin.forwardKinematics(pm, data, x, v, a)
        pin.updateFramePlacements(pm, data)
        T.append(data.oMf[sole].translation.copy())
        V.append(wv(pin.getFrameVelocity(pm, data, sole, loc).vector))
        A.append(wv(pin.getFrameAcceleration(pm, data, sole, loc).vector))
        Jp = pin.computeFrameJacobian(pm, data, x, sole, loc)
        J.append(wv(np.concatenate([Jp[:, 3:6], Jp[:, :3], Jp[:, 6:]], axis=1).T).T)
        com.append(pin.centerOfMass(pm, data, x).copy())
    a = "left_sole_link"
    assert rel(block(out, [f"{a}_{c}" for c in "xyz"]), np.array(T)) < 1e-12
    assert rel(block(out, [f"{a}_{c}" for c in TWIST]), np.array(V)) < 1e-12
    assert rel(block(out, [f"{a}_d{c}" for c in TWIST]), np.array(A)) < 1e-12
    cols = [f"base_{c}" for c in TWIST] + list(model.joint_names)
    assert (
        rel(block(out, [f"J_{a}_{r}_{j}" for r in TWIST for j in cols]), np.reshape(J, (N, -1)))
        < 1e-12
    )
    assert rel(block(out, ["com_x", "com_y", "com_z"]), np.array(com)) < 1e-12
    # The base's own pose and body twist are the columns given.
    assert rel(block(out, [f"base_{c}" for c in "xyz"]), pose[:, :3]) < 1e-12
    assert rel(block(out, [f"base_{c}" for c in TWIST]), twist) < 1e-12


def test_derive_takes_the_rates_from_t_and_q(workdir):
    """--derive: a table of t and q gives the same table as the rates `rnea derive` writes."""
    model = rnea.load_robot("planar-2r")
    t = np.linspace(0, 1, 41)
    q = np.column_stack([np.sin(2 * t), np.cos(3 * t)])
    write_csv("tq.csv", ["t", "q1", "q2"], np.column_stack([t, q]))
    res = invoke(["kinematics", "planar-2r", "tq.csv", "--frames", model.link_names[-1],
                  "--derive", "-o", "a.csv"])  # fmt: skip
    assert res.exit_code == 0, res.stderr
    assert invoke(["derive", "tq.csv", "-o", "d.csv"]).exit_code == 0
    res = invoke(["kinematics", "planar-2r", "d.csv", "--frames", model.link_names[-1],
                  "-o", "b.csv"])  # fmt: skip
    assert res.exit_code == 0, res.stderr
    a, b = read_csv("a.csv"), read_csv("b.csv")
    assert a[0] == b[0]
    assert np.array_equal(a[1], b[1])


def test_bad_inputs_are_one_line(fails):
    write_csv("traj.csv", _joint_header(2), np.zeros((2, 6)))
    fails(
        ["kinematics", "planar-2r", "traj.csv", "--frames", "lnk2", "-o", "OUT"],
        "--frames",
        "frame 'lnk2'",
        "did you mean",
    )
    fails(["kinematics", "planar-2r", "traj.csv", "-o", "OUT"], "--frames", "name the frames")
    link = rnea.load_robot("planar-2r").link_names[0]
    fails(
        ["kinematics", "planar-2r", "traj.csv", "--frames", f"{link},{link}", "-o", "OUT"],
        "given twice",
    )
    write_csv("q.csv", ["q1", "q2"], np.zeros((2, 2)))
    fails(["kinematics", "planar-2r", "q.csv", "--frames", link, "-o", "OUT"], "missing column")


def test_kinematics_table_is_the_command_and_the_library(workdir):
    """rnea.kinematics_table on a DataFrame: the command's table bit for bit, and the
    library's frame_poses / frame_velocities / frame_jacobians rows."""
    pd = pytest.importorskip("pandas")
    model = rnea.load_robot("ur5")
    src = Path(__file__).resolve().parents[1] / "examples" / "ur5_trajectory.csv"
    df = pd.read_csv(src)
    out = rnea.kinematics_table(
        model, df, "tool0,wrist_2_link", reference="world", jacobian=True, names="joints"
    )
    res = invoke(["kinematics", "ur5", src, "--frames", "tool0,wrist_2_link", "--reference",
                  "world", "--jacobian", "--names", "joints", "-o", "k.csv"])  # fmt: skip
    assert res.exit_code == 0, res.stderr
    header, values = read_csv("k.csv")
    assert list(out.columns) == header
    assert np.array_equal(out.to_numpy(), values)
    n = model.n
    q = df[[f"q{i}" for i in range(1, n + 1)]].to_numpy()
    qd = df[[f"qd{i}" for i in range(1, n + 1)]].to_numpy()
    pose = rnea.frame_poses(model, q, ["wrist_2_link"])[:, 0]
    assert np.array_equal(
        out[[f"wrist_2_link_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]], pose
    )
    V = rnea.frame_velocities(model, q, qd, ["tool0"], "world")[:, 0]
    assert np.array_equal(out[[f"tool0_{c}" for c in TWIST]], V)
    J = rnea.frame_jacobians(model, q, ["tool0"], "world")[:, 0]
    cols = [f"J_tool0_{r}_{j}" for r in TWIST for j in model.joint_names]
    assert np.array_equal(out[cols].to_numpy(), J.reshape(len(df), -1))
    with pytest.raises(rnea.RneaError, match=r"frame 'tool1'.*did you mean 'tool0'"):
        rnea.kinematics_table(model, df, ["tool1"])


def test_ball_and_mimic_joints_have_the_users_columns(workdir):
    """A ball joint's three velocity columns name the Jacobian's (NAME_wx..NAME_wz), a
    mimic joint has none; the twist written is J v over the user's velocity columns, and
    the frame moves as it does on the kernel rows the coordinates map to."""
    d = rnea.load_robot("ur5").to_dict()
    for k in ("A", "effort_limit", "velocity_limit", "position_limit"):
        d["links"][3].pop(k, None)
    d["links"][3]["type"] = "ball"
    d["links"][2]["mimic"] = {"joint": "shoulder_lift_joint", "multiplier": -0.5, "offset": 0.2}
    Path("r.yaml").write_text(yaml.safe_dump(d))
    model = rnea.load_robot("r.yaml")
    from rnea.io.columns import ColumnMap, joint_columns

    cols = [c for g in ("q", "qd", "qdd") for c in joint_columns(ColumnMap(), g, model)]
    rng = np.random.default_rng(5)
    N = 6
    data = rng.uniform(-1, 1, (N, len(cols)))
    quat = [k for k, c in enumerate(cols) if c.startswith("wrist_1_joint_q")]
    data[:, quat] /= np.linalg.norm(data[:, quat], axis=1, keepdims=True)
    write_csv("r.csv", cols, data)
    res = invoke(["kinematics", "r.yaml", "r.csv", "--frames", "tool0", "--jacobian",
                  "--reference", "world", "-o", "k.csv"])  # fmt: skip
    assert res.exit_code == 0, res.stderr
    out = table("k.csv")
    v_names = ["1", "2", "wrist_1_joint_wx", "wrist_1_joint_wy", "wrist_1_joint_wz", "4", "5"]
    J = block(out, [f"J_tool0_{r}_{j}" for r in TWIST for j in v_names]).reshape(N, 6, -1)
    speed = joint_columns(ColumnMap(), "qd", model)
    v = data[:, [cols.index(c) for c in speed]]
    assert rel(block(out, [f"tool0_{c}" for c in TWIST]), np.einsum("nij,nj->ni", J, v)) < 1e-12
    q_k, qd_k, _ = model.coordinates.kernel_rows(
        data[:, : model.coordinates.nq], v, np.zeros_like(v)
    )
    plain = rnea.frame_velocities(model, q_k, qd_k, ["tool0"], "world", kernel=True)[:, 0]
    assert rel(block(out, [f"tool0_{c}" for c in TWIST]), plain) < 1e-12


def test_chunks_and_blocks_give_the_rows_of_one_call(workdir, monkeypatch):
    """Read from stdin in many chunks, each cut in blocks of a few rows: the same rows as
    one library call on the whole table, in order, with the time column."""
    from conftest import planar_trajectory

    from rnea.io import reader
    from rnea.jobs import kinematics as job

    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 12)
    monkeypatch.setattr(job, "BLOCK_ENTRIES", 36 * 2 * 7)  # 7 rows a block
    text = planar_trajectory(700)
    model = rnea.load_robot("planar-2r")
    link = model.link_names[-1]
    res = invoke(["kinematics", "planar-2r", "-", "--frames", link, "--jacobian"], input=text)
    assert res.exit_code == 0, res.stderr
    out = table(res.stdout)
    header, values = read_csv(text)
    col = {c: values[:, i] for i, c in enumerate(header)}
    q = block(col, ["q1", "q2"])
    assert np.array_equal(out["t"], col["t"])
    pose = rnea.frame_poses(model, q, link)
    assert np.array_equal(
        block(out, [f"{link}_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]), pose
    )
    J = rnea.frame_jacobians(model, q, link)
    assert np.array_equal(
        block(out, [f"J_{link}_{r}_{j}" for r in TWIST for j in (1, 2)]), J.reshape(-1, 12)
    )
