"""The table commands on a robot with mimic joints (tests/data/mimic-arm.yaml): the trajectory
holds the independent joints' columns only, the outputs are the generalised forces of those
coordinates (P^T of the kernel joints'), and ``--mimic-torques`` adds each mimic's own torque.

The reference is the same arm without its ``mimic`` keys (five independent joints), run at
the kernel rows written out by hand (q3 = -0.5 q2 + 0.02, q5 = 2 q3 - 0.1 = -q2 - 0.06), with
P^T applied by hand; the commands that do not take mimic joints yet must refuse in one line,
never compute on the kernel's five columns.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import invoke, read_csv, rnea_cli, write_csv

import rnea

ROBOT = Path(__file__).resolve().parent / "data" / "mimic-arm.yaml"
#: qd_k = P v for the arm's five kernel joints and its three coordinates (j1, j2, j4).
P = np.array([[1, 0, 0], [0, 1, 0], [0, -0.5, 0], [0, 0, 1], [0, -1.0, 0]])
SHIFT = np.array([0, 0, 0.02, 0, -0.06])


@pytest.fixture(scope="module")
def model():
    return rnea.load_robot(str(ROBOT))


@pytest.fixture(scope="module")
def plain():
    """The arm without mimic keys: the kernel's five joints, each a coordinate."""
    d = yaml.safe_load(ROBOT.read_text())
    for link in d["links"]:
        link.pop("mimic", None)
    return rnea.model.from_dict(d)


def rows(seed=0, N=7):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, (N, 3)), rng.normal(size=(N, 3)), rng.normal(size=(N, 3))


def kernel(q, qd, qdd):
    return q @ P.T + SHIFT, qd @ P.T, qdd @ P.T


def trajectory(path, q, qd, qdd, t=True):
    N = q.shape[0]
    head = (["t"] if t else []) + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    cols = ([0.01 * np.arange(N)] if t else []) + list(np.column_stack([q, qd, qdd]).T)
    return write_csv(path, head, np.column_stack(cols))


def test_the_coordinates_are_the_independent_joints(model):
    c = model.coordinates
    assert (model.n, c.nq, c.nv, c.names) == (5, 3, 3, ("j1", "j2", "j4"))
    np.testing.assert_array_equal(c.P, P)


def test_torques_are_the_reduced_forces_of_the_arm_without_mimics(workdir, model, plain):
    q, qd, qdd = rows()
    path = trajectory(workdir / "traj.csv", q, qd, qdd)
    header, out = read_csv(rnea_cli("torques", ROBOT, path).stdout)
    assert header == ["t", "tau1", "tau2", "tau3"]
    tau_k = rnea.inverse_dynamics(plain, *kernel(q, qd, qdd))
    np.testing.assert_allclose(out[:, 1:], tau_k @ P, rtol=0, atol=1e-12)
    # The command is the library's function, bit for bit.
    np.testing.assert_array_equal(out[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))


def test_mimic_torques_are_the_mimics_own(workdir, model, plain):
    q, qd, qdd = rows(1)
    path = trajectory(workdir / "traj.csv", q, qd, qdd)
    header, out = read_csv(rnea_cli("torques", ROBOT, path, "--mimic-torques").stdout)
    assert header == ["t", "tau1", "tau2", "tau3", "tau_j3", "tau_j5"]
    tau_k = rnea.inverse_dynamics(plain, *kernel(q, qd, qdd))
    np.testing.assert_allclose(out[:, 4:], tau_k[:, [2, 4]], rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 1:4], tau_k @ P, rtol=0, atol=1e-12)
    named = read_csv(
        rnea_cli("torques", ROBOT, path, "--mimic-torques", "--names", "joints").stdout
    )[0]
    assert named == ["t", "tau_j1", "tau_j2", "tau_j4", "tau_j3", "tau_j5"]
    # The table function gives the command's numbers.
    pd = pytest.importorskip("pandas")
    frame = pd.read_csv(path)
    got = rnea.torques(model, frame, mimic_torques=True)
    assert list(got.columns) == header
    np.testing.assert_array_equal(got.to_numpy(), out)


def test_mass_matrix_gravity_bias_tip_forces(workdir, model, plain):
    q, qd, qdd = rows(2)
    path = trajectory(workdir / "traj.csv", q, qd, qdd)
    q_k, qd_k, _ = kernel(q, qd, qdd)
    header, M = read_csv(rnea_cli("mass-matrix", ROBOT, path).stdout)
    assert header == ["t"] + [f"M{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
    ref = np.einsum("ia,nij,jb->nab", P, rnea.mass_matrix(plain, q_k), P)
    np.testing.assert_allclose(M[:, 1:].reshape(-1, 3, 3), ref, rtol=0, atol=1e-12)
    header, g = read_csv(rnea_cli("gravity", ROBOT, path).stdout)
    assert header == ["t", "g1", "g2", "g3"]
    np.testing.assert_allclose(g[:, 1:], rnea.gravity_torques(plain, q_k) @ P, atol=1e-12)
    header, c = read_csv(rnea_cli("bias", ROBOT, path).stdout)
    assert header == ["t", "c1", "c2", "c3"]
    np.testing.assert_allclose(c[:, 1:], rnea.bias_torques(plain, q_k, qd_k) @ P, atol=1e-12)
    f = [0.1, -0.2, 0.3, 1.0, 2.0, -3.0]
    header, tt = read_csv(rnea_cli("tip-forces", ROBOT, path, "--ftip", *map(str, f)).stdout)
    assert header == ["t", "tau1", "tau2", "tau3"]
    np.testing.assert_allclose(tt[:, 1:], rnea.tip_torques(plain, q_k, f) @ P, atol=1e-12)


def test_tip_forces_of_a_load_on_a_mimic_link(workdir, model, plain):
    """A load on the mimic joint's link (finger) reaches the master through P^T."""
    q, qd, qdd = rows(3, 4)
    N = q.shape[0]
    fz = np.linspace(1, 4, N)
    head = ["t", "q1", "q2", "q3", "g_fx", "g_fy", "g_fz"]
    body = np.column_stack([0.1 * np.arange(N), q, np.zeros((N, 2)), fz])
    path = write_csv(workdir / "load.csv", head, body)
    _, out = read_csv(rnea_cli("tip-forces", ROBOT, path, "--load", "g=finger").stdout)
    # The static torques that hold the load: J_finger^T F at the kernel rows, then P^T.
    q_k = kernel(q, qd, qdd)[0]
    fext = np.zeros((N, 5, 6))
    p = rnea.frame_placements(plain, q_k, ["finger"])[:, 0, :3, 3]  # the link's origin
    fext[:, 2, 3:] = np.column_stack([np.zeros((N, 2)), fz])
    fext[:, 2, :3] = np.cross(p, fext[:, 2, 3:])
    z = np.zeros_like(q_k)
    ref = -rnea.inverse_dynamics(plain, q_k, z, z, fext=fext, gravity=False) @ P
    np.testing.assert_allclose(out[:, 1:], ref, rtol=0, atol=1e-12)


def test_forward_and_simulate_invert_torques(workdir, model):
    q, qd, qdd = rows(4)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    N = q.shape[0]
    head = ["t"] + [f"{g}{i}" for g in ("q", "qd", "tau") for i in (1, 2, 3)]
    path = write_csv(workdir / "fw.csv", head, np.column_stack([0.01 * np.arange(N), q, qd, tau]))
    header, out = read_csv(rnea_cli("forward", ROBOT, path).stdout)
    assert header == ["t", "qdd1", "qdd2", "qdd3"]
    np.testing.assert_allclose(out[:, 1:], qdd, rtol=0, atol=1e-9)
    # simulate, then torques of what it wrote: the torques that drove it (ID(FD) = tau).
    t = np.linspace(0, 0.2, 21)
    u = np.column_stack([np.sin(3 * t), 0.5 * np.cos(2 * t), 0.2 + 0 * t])
    sim_in = write_csv(workdir / "u.csv", ["t", "tau1", "tau2", "tau3"], np.column_stack([t, u]))
    res = rnea_cli("simulate", ROBOT, sim_in, "--q0", "0.1,-0.2,0.3", "-o", "sim.csv")
    assert res.stdout == ""
    header, sim = read_csv(workdir / "sim.csv")
    assert header == ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    np.testing.assert_allclose(sim[0, 1:4], [0.1, -0.2, 0.3])
    _, back = read_csv(rnea_cli("torques", ROBOT, "sim.csv").stdout)
    np.testing.assert_allclose(back[:, 1:], u, rtol=0, atol=1e-9)


def test_degrees_convert_the_independent_revolute_joints(workdir, model):
    q, qd, qdd = rows(5)
    rad = read_csv(rnea_cli("torques", ROBOT, trajectory(workdir / "r.csv", q, qd, qdd)).stdout)
    path = trajectory(workdir / "d.csv", *(np.degrees(x) for x in (q, qd, qdd)))
    deg = read_csv(rnea_cli("torques", ROBOT, path, "--degrees").stdout)
    np.testing.assert_allclose(deg[1], rad[1], rtol=1e-12, atol=1e-12)


def test_a_table_of_the_kernel_joints_is_refused(workdir, fails):
    """q1..q5 (a column per kernel joint) is not read as the coordinates plus two extras."""
    rng = np.random.default_rng(6)
    head = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 6)]
    write_csv("k.csv", head, rng.normal(size=(3, 16)))
    fails(
        ["torques", ROBOT, "k.csv", "-o", "OUT"],
        "k.csv: header:",
        "q4, q5",
        "3 of mimic-arm (independent joints)",
        "mimic joints have no columns",
    )


def test_mimic_torques_needs_mimic_joints(workdir, fails):
    write_csv("p.csv", ["q1", "q2", "qd1", "qd2", "qdd1", "qdd2"], np.zeros((2, 6)))
    fails(["torques", "planar-2r", "p.csv", "--mimic-torques", "-o", "OUT"], "has no mimic joints")


def test_derive_names_the_independent_joints(workdir, model):
    t = np.linspace(0, 1, 101)
    q = np.column_stack([np.sin(t), np.cos(t), t**2])
    path = write_csv(workdir / "q.csv", ["t", "q1", "q2", "q3"], np.column_stack([t, q]))
    res = invoke(["derive", path, "--robot", ROBOT, "--names", "joints"])
    assert res.exit_code == 0, res.output
    header = res.stdout.splitlines()[0].split(",")
    assert header[:4] == ["t", "q1", "q2", "q3"]
    assert header[4:] == [f"{g}_{j}" for g in ("qd", "qdd") for j in ("j1", "j2", "j4")]


def test_opensim_output_names_the_independent_joints(workdir):
    q, qd, qdd = rows(8, 3)
    rnea_cli("torques", ROBOT, trajectory(workdir / "traj.csv", q, qd, qdd), "-o", "tau.sto")
    lines = (workdir / "tau.sto").read_text().splitlines()
    assert lines[lines.index("endheader") + 1].split("\t") == [
        "time",
        "j1_moment",
        "j2_moment",
        "j4_moment",
    ]


def test_a_floating_base_with_mimic_joints(workdir, model):
    """The base's columns come first, as without mimics; forward inverts torques."""
    d = yaml.safe_load(ROBOT.read_text())
    d.update(base="floating", base_link={"mass": 3.0, "inertia": [0.1, 0.2, 0.3]})
    robot = workdir / "float.yaml"
    robot.write_text(yaml.safe_dump(d))
    m = rnea.load_robot(str(robot))
    q, qd, qdd = rows(9, 4)
    rng = np.random.default_rng(9)
    quat = rng.normal(size=(4, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose, twist, dtwist = (
        np.column_stack([rng.normal(size=(4, 3)), quat]),
        *rng.normal(size=(2, 4, 6)),
    )
    base = {}
    for g, x in (("base_pose", pose), ("base_twist", twist), ("base_dtwist", dtwist)):
        base.update(zip(rnea.io.columns.BASE_GROUPS[g], x.T))
    cols = {
        **base,
        **{
            f"{g}{i + 1}": x[:, i]
            for g, x in (("q", q), ("qd", qd), ("qdd", qdd))
            for i in range(3)
        },
    }
    head = list(cols)
    path = write_csv(workdir / "f.csv", head, np.column_stack([cols[c] for c in head]))
    header, out = read_csv(rnea_cli("torques", robot, path, "--mimic-torques").stdout)
    assert header == [*rnea.io.columns.BASE_OUTPUT, "tau1", "tau2", "tau3", "tau_j3", "tau_j5"]
    tau, own = rnea.inverse_dynamics(
        m, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist), mimic_torques=True
    )
    np.testing.assert_array_equal(out, np.column_stack([tau, own]))
    given = {**cols, **dict(zip(header[:9], tau.T))}
    head = [c for c in given if not c.startswith(("qdd", "base_d"))]
    path = write_csv(workdir / "fw.csv", head, np.column_stack([given[c] for c in head]))
    header, acc = read_csv(rnea_cli("forward", robot, path).stdout)
    assert header[6:] == ["qdd1", "qdd2", "qdd3"]
    np.testing.assert_allclose(acc, np.column_stack([dtwist, qdd]), rtol=0, atol=1e-9)


def test_regressor_rows_are_the_coordinates(workdir, model):
    q, qd, qdd = rows(10)
    path = trajectory(workdir / "traj.csv", q, qd, qdd)
    f = ["0.5", "0", "-1", "2", "0", "1"]
    header, out = read_csv(rnea_cli("regressor", ROBOT, path, "--friction", "--ftip", *f).stdout)
    names = rnea.parameter_names(model, friction=True)
    p = len(names)
    assert header[1 : 1 + 3 * p] == [f"Y{i}_{c}" for i in (1, 2, 3) for c in names]
    assert header[1 + 3 * p :] == ["tau_tip1", "tau_tip2", "tau_tip3"]
    Y = out[:, 1 : 1 + 3 * p].reshape(-1, 3, p)
    # tau = Y pi + J^T F_tip: the torques of the arm under that tip wrench.
    tau = rnea.inverse_dynamics(model, q, qd, qdd, np.array(f, dtype=float))
    pi = rnea.parameters(model, friction=True)
    np.testing.assert_allclose(Y @ pi + out[:, 1 + 3 * p :], tau, rtol=0, atol=1e-11)
    named = read_csv(rnea_cli("regressor", ROBOT, path, "--names", "joints").stdout)[0]
    assert named[1] == f"Yj1_{rnea.parameter_names(model)[0]}"
    assert named[-1] == f"Yj4_{rnea.parameter_names(model)[-1]}"


def test_dump_dir_of_a_mimic_arm(workdir, model, plain):
    """The kernel links' quantities (as the arm without mimics gives them at the kernel
    rows) and the torque's parts as the coordinates' forces, adding up to tau."""
    q, qd, qdd = rows(11)
    path = trajectory(workdir / "traj.csv", q, qd, qdd)
    plain_tau = rnea_cli("torques", ROBOT, path, "--mimic-torques").stdout
    res = rnea_cli("torques", ROBOT, path, "--mimic-torques", "--dump-dir", "dump")
    assert res.stdout == plain_tau  # the same bits with the dump
    _, tau = read_csv(plain_tau)
    header, V = read_csv(workdir / "dump" / "twists.csv")
    assert header[1:7] == ["V1_wx", "V1_wy", "V1_wz", "V1_vx", "V1_vy", "V1_vz"]
    assert header[-1] == "V5_vz"
    r = rnea.newton_euler(plain, *kernel(q, qd, qdd))
    np.testing.assert_allclose(V[:, 1:].reshape(-1, 5, 6), r.V, rtol=0, atol=1e-12)
    header, parts = read_csv(workdir / "dump" / "joint_torques.csv")
    assert header[1:4] == ["tau_rb1", "tau_rb2", "tau_rb3"]
    assert header[-3:] == ["tau_offset1", "tau_offset2", "tau_offset3"]
    np.testing.assert_allclose(parts[:, 1:4], r.tau @ P, rtol=0, atol=1e-12)
    total = parts[:, 1:].reshape(-1, 5, 3).sum(axis=1)
    np.testing.assert_allclose(total, tau[:, 1:4], rtol=0, atol=1e-12)


def test_a_batch_and_a_job_file_take_mimic_torques(workdir):
    (workdir / "logs").mkdir()
    for k in range(2):
        trajectory(workdir / "logs" / f"{k}.csv", *rows(12 + k, 3))
    res = invoke(["torques", ROBOT, "logs", "--out-dir", "out", "--mimic-torques", "-j", "1"])
    assert res.exit_code == 0, res.output
    for k in range(2):
        header, out = read_csv(workdir / "out" / f"{k}.csv")
        assert header[-2:] == ["tau_j3", "tau_j5"]
        one = read_csv(rnea_cli("torques", ROBOT, f"logs/{k}.csv", "--mimic-torques").stdout)
        np.testing.assert_array_equal(out, one[1])
    (workdir / "job.yaml").write_text(
        yaml.safe_dump(
            {
                "command": "torques",
                "robot": str(ROBOT),
                "trajectory": ["logs/0.csv"],
                "output": "job.csv",
                "mimic_torques": True,
            }
        )
    )
    res = invoke(["run", "job.yaml"])
    assert res.exit_code == 0, res.output
    assert read_csv(workdir / "job.csv")[0][-2:] == ["tau_j3", "tau_j5"]


def test_derive_takes_the_measured_qd_of_the_independent_joints(workdir):
    t = np.linspace(0, 1, 201)
    q = np.column_stack([np.sin(2 * t), np.cos(t), t**2])
    qd = np.column_stack([2 * np.cos(2 * t), -np.sin(t), 2 * t])
    head = ["t", "q1", "q2", "q3", "qd1", "qd2", "qd3"]
    path = write_csv(workdir / "log.csv", head, np.column_stack([t, q, qd]))
    res = invoke(["torques", ROBOT, path, "--derive"])
    assert res.exit_code == 0, res.output
    assert "from the measured qd" in res.stderr
    # The same as rnea derive --robot, then rnea torques.
    rnea_cli("derive", path, "--robot", ROBOT, "-o", "derived.csv")
    assert rnea_cli("torques", ROBOT, "derived.csv").stdout == res.stdout


def test_a_big_file_split_in_parts_keeps_the_mimic_torques(workdir):
    """A batch computes a large CSV in parts: their header and rows are the whole file's."""
    from rnea.jobs import pool
    from rnea.jobs.plan import Options

    (workdir / "logs").mkdir()
    trajectory(workdir / "logs" / "big.csv", *rows(13, 60))
    whole = rnea_cli("torques", ROBOT, "logs/big.csv", "--mimic-torques").stdout
    s = pool.run(
        str(ROBOT), ["logs/big.csv"], "out", options=Options(mimic_torques=True), jobs=1,
        split_bytes=1000,
    )  # fmt: skip
    assert [r.error for r in s.results] == [None]
    assert (workdir / "out" / "big.csv").read_text() == whole


def test_check_names_each_mimic_joint_its_rule_and_the_columns_a_row_holds():
    urdf = Path(__file__).parent / "data" / "urdf" / "mimic_chain.urdf"
    res = invoke(["check", urdf])
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    assert any("joint j3" in x and x.endswith("(mimic of j2)") for x in lines)
    assert not any("joint j2" in x and "mimic" in x for x in lines)
    (line,) = [x for x in lines if x.startswith("mimic joints:")]
    assert "j3 = 2 j2 + 0.3" in line
    assert "k1 = 0.7 j4 + 0.05" in line
    assert line.endswith("a row holds the 4 independent joints")
