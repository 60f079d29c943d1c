"""Trajectory columns of non-trivial coordinates: a ball joint's fixed names, the
independent joints' indices, and the table functions on them.

The robot is built here on the kernel (a revolute j1, a ball joint ``sh`` as its six kernel
joints, a revolute ``el``), so that the tables are tested apart from any robot format. The
reference for the ball's moments is the same arm with the ball replaced by three hinges
about x, y, z (R = Rx(a) Ry(b) Rz(g)), at the same motion: the hinges' torques are J^T m,
J the XYZ body Jacobian (w = J(theta) theta_dot), so m = J^-T tau_hinges.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.errors import RneaError
from rnea.io.columns import ColumnMap, joint_columns, output_columns
from rnea.model import Model
from rnea.model.ball import screws
from rnea.model.coordinates import Coordinates

pd = pytest.importorskip("pandas")

Q = ["q1", "sh_qw", "sh_qx", "sh_qy", "sh_qz", "q3"]
QD = ["qd1", "sh_wx", "sh_wy", "sh_wz", "qd3"]
QDD = ["qdd1", "sh_dwx", "sh_dwy", "sh_dwz", "qdd3"]
TAU = ["tau1", "sh_mx", "sh_my", "sh_mz", "tau3"]


def _T(p):
    M = np.eye(4)
    M[:3, 3] = p
    return M


def _G(m, inertia):
    g = np.zeros((6, 6))
    g[:3, :3] = np.diag(inertia)
    g[3:, 3:] = m * np.eye(3)
    return g


def _revolute(w, q):
    w, q = np.asarray(w, float), np.asarray(q, float)
    return np.concatenate([w, np.cross(q, w)])


CENTRE = [-0.2, 0, 0]  # the ball's centre in the arm's frame {i}


def _arm(middle_A, middle_names, coordinates=None):
    k = len(middle_A)
    M = [_T([0.3, 0, 0.1])] + [_T([0.6, 0, 0.1])] * k + [_T([0.9, 0.05, 0.1])]
    A = [_revolute([0, 0, 1], [-0.3, 0, -0.1]), *middle_A, _revolute([0, 1, 0], [-0.1, -0.05, 0])]
    G = [_G(2, [0.01, 0.02, 0.03])] + [np.zeros((6, 6))] * (k - 1)
    G += [_G(1.5, [0.02, 0.01, 0.015]), _G(0.8, [0.003, 0.004, 0.002])]
    names = ("j1", *middle_names, "el")
    links = ("upper", *(f"v{i}" for i in range(k - 1)), "arm", "fore")
    return Model(
        np.array(M), np.array(A), np.array(G), _T([1.0, 0.05, 0.1]), np.array([0, 0, -9.81]),
        name="ball-arm", joint_names=names, link_names=links, viscous=np.r_[0.1, [0] * k, 0.2],
        coordinates=coordinates,
    )  # fmt: skip


@pytest.fixture(scope="module")
def ball():
    names = [f"sh:{k}" for k in range(6)]
    return _arm(
        list(screws(CENTRE)),
        names,
        Coordinates.build(8, ("j1", *names, "el"), balls=[("sh", range(1, 7))]),
    )


@pytest.fixture(scope="module")
def hinges():
    return _arm(list(screws(CENTRE))[:3], ["hx", "hy", "hz"])


def _quat_mul(p, q):
    w1, v1, w2, v2 = p[..., :1], p[..., 1:], q[..., :1], q[..., 1:]
    return np.concatenate([w1 * w2 - (v1 * v2).sum(-1, keepdims=True),
                           w1 * v2 + w2 * v1 + np.cross(v1, v2)], axis=-1)  # fmt: skip


def _axis_quat(axis, angle):
    q = np.zeros((angle.size, 4))
    q[:, 0] = np.cos(angle / 2)
    q[:, 1 + axis] = np.sin(angle / 2)
    return q


def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros((a.size, 3, 3))
    R[:, axis, axis] = 1
    R[:, i, i] = R[:, j, j] = c
    R[:, i, j], R[:, j, i] = -s, s
    return R


def _jacobian(th):
    """The XYZ body Jacobian (N, 3, 3): w (child frame) = J theta_dot."""
    _, b, g = th.T
    Rz, Ry = _rot(2, g), _rot(1, b)
    ex, ey, ez = np.eye(3)
    c0 = np.einsum("nji,nkj,k->ni", Rz, Ry, ex)  # Rz^T Ry^T e_x
    c1 = np.einsum("nji,j->ni", Rz, ey)
    return np.stack([c0, c1, np.tile(ez, (th.shape[0], 1))], axis=2)


def _motion(seed=0, N=6):
    """(q_ball (N, 6), qd (N, 5), qdd (N, 5), q_hinges, qd_h, qdd_h (N, 5)) of one motion."""
    rng = np.random.default_rng(seed)
    th, thd, thdd = rng.uniform(-1.2, 1.2, (N, 3)), rng.normal(size=(N, 3)), rng.normal(size=(N, 3))
    ends = rng.normal(size=(3, N, 2))
    quat = _quat_mul(
        _quat_mul(_axis_quat(0, th[:, 0]), _axis_quat(1, th[:, 1])), _axis_quat(2, th[:, 2])
    )
    J = _jacobian(th)
    h = 1e-6
    Jdot = (_jacobian(th + h * thd) - _jacobian(th - h * thd)) / (2 * h)
    w = np.einsum("nij,nj->ni", J, thd)
    dw = np.einsum("nij,nj->ni", J, thdd) + np.einsum("nij,nj->ni", Jdot, thd)

    def cols(end, mid):
        return np.column_stack([end[:, 0], mid, end[:, 1]])

    return (cols(ends[0], quat), cols(ends[1], w), cols(ends[2], dw),
            cols(ends[0], th), cols(ends[1], thd), cols(ends[2], thdd), J)  # fmt: skip


def _frame(q, qd=None, qdd=None, t=True):
    parts = {}
    if t:
        parts["t"] = 0.01 * np.arange(q.shape[0])
    for names, x in ((Q, q), (QD, qd), (QDD, qdd)):
        if x is not None:
            parts.update(zip(names, x.T))
    return pd.DataFrame(parts)


def test_column_names(ball):
    std = ColumnMap()
    assert joint_columns(std, "q", ball) == Q
    assert joint_columns(std, "qd", ball) == QD
    assert joint_columns(std, "qdd", ball) == QDD
    assert joint_columns(std, "tau", ball) == TAU
    assert output_columns(ball, "tau") == TAU
    assert output_columns(ball, "g") == ["g1", "g_sh_mx", "g_sh_my", "g_sh_mz", "g3"]
    assert output_columns(ball, "qdd", "qdd") == QDD
    # Templates and renames apply to the scalar joints; the ball's names are fixed.
    cmap = ColumnMap.parse(["q={joint}_pos", "q3=elbow"])
    assert joint_columns(cmap, "q", ball) == ["j1_pos", *Q[1:5], "elbow"]


def test_trivial_models_keep_their_columns(hinges):
    cmap = ColumnMap.parse(["qd={joint}_vel"])
    for g in ("q", "qd", "qdd", "tau"):
        assert joint_columns(cmap, g, hinges) == cmap.group(
            g, hinges.joint_names, hinges.link_names
        )
    assert output_columns(hinges, "g") == [f"g{i}" for i in range(1, 6)]


def test_torques_are_the_hinge_arms_with_moments(ball, hinges):
    q, qd, qdd, qh, qdh, qddh, J = _motion()
    out = rnea.torques(ball, _frame(q, qd, qdd))
    assert list(out.columns) == ["t", *TAU]
    got = out[TAU].to_numpy()
    np.testing.assert_array_equal(got, rnea.inverse_dynamics(ball, q, qd, qdd))
    ref = rnea.inverse_dynamics(hinges, qh, qdh, qddh)
    np.testing.assert_allclose(got[:, [0, 4]], ref[:, [0, 4]], rtol=0, atol=1e-8)
    m = np.linalg.solve(np.swapaxes(J, 1, 2), ref[:, 1:4, None])[..., 0]  # J^T m = tau
    np.testing.assert_allclose(got[:, 1:4], m, rtol=0, atol=1e-8)
    named = rnea.torques(ball, _frame(q, qd, qdd), names="joints")
    assert list(named.columns) == ["t", "tau_j1", "sh_mx", "sh_my", "sh_mz", "tau_el"]


def test_mass_matrix_gravity_bias_forward(ball):
    q, qd, qdd, *_ = _motion(1)
    M = rnea.mass_matrix_table(ball, _frame(q))
    assert list(M.columns) == ["t"] + [f"M{i}_{j}" for i in range(1, 6) for j in range(1, 6)]
    np.testing.assert_array_equal(M.to_numpy()[:, 1:].reshape(-1, 5, 5), rnea.mass_matrix(ball, q))
    g = rnea.gravity_table(ball, _frame(q))
    assert list(g.columns) == ["t", "g1", "g_sh_mx", "g_sh_my", "g_sh_mz", "g3"]
    np.testing.assert_array_equal(g.to_numpy()[:, 1:], rnea.gravity_torques(ball, q))
    c = rnea.bias_table(ball, _frame(q, qd))
    np.testing.assert_array_equal(c.to_numpy()[:, 1:], rnea.bias_torques(ball, q, qd))
    tau = rnea.inverse_dynamics(ball, q, qd, qdd)
    frame = _frame(q, qd).assign(**dict(zip(TAU, tau.T)))
    out = rnea.forward_table(ball, frame)
    assert list(out.columns) == ["t", *QDD]
    np.testing.assert_allclose(out[QDD].to_numpy(), qdd, rtol=0, atol=1e-9)


def test_simulate_then_torques_gives_the_torques_back(ball):
    t = np.linspace(0, 0.3, 31)
    u = np.column_stack([np.sin(3 * t), 0.3 * np.cos(t), 0.1 + 0 * t, -0.2 + 0 * t, 0.4 * t])
    frame = pd.DataFrame(dict(zip(["t", *TAU], np.column_stack([t, u]).T)))
    q0 = [0.1, np.cos(0.2), np.sin(0.2), 0, 0, 0.2]
    sim = rnea.simulate_table(ball, frame, q0=q0, qd0=[0, 0.5, -0.2, 0.1, 0])
    assert list(sim.columns) == ["t", *Q, *QD, *QDD]
    np.testing.assert_allclose(sim[Q].to_numpy()[0], q0, rtol=0, atol=1e-15)
    norm = np.linalg.norm(sim[Q[1:5]].to_numpy(), axis=1)
    np.testing.assert_allclose(norm, 1, rtol=0, atol=1e-12)
    back = rnea.torques(ball, sim)
    np.testing.assert_allclose(back[TAU].to_numpy(), u, rtol=0, atol=1e-9)


def test_degrees_leave_the_ball_in_si(ball):
    q, qd, qdd, *_ = _motion(2)
    rad = rnea.torques(ball, _frame(q, qd, qdd))
    deg = [np.array(x) for x in (q, qd, qdd)]
    for x, cols in ((deg[0], [0, 5]), (deg[1], [0, 4]), (deg[2], [0, 4])):
        x[:, cols] = np.degrees(x[:, cols])
    got = rnea.torques(ball, _frame(*deg), degrees=True)
    np.testing.assert_allclose(got.to_numpy(), rad.to_numpy(), rtol=1e-12, atol=1e-12)


def test_a_missing_ball_column_is_named(ball):
    q, qd, qdd, *_ = _motion(3)
    with pytest.raises(
        RneaError, match=r"missing column sh_qz for ball-arm \(3 independent joints\)"
    ):
        rnea.torques(ball, _frame(q, qd, qdd).drop(columns="sh_qz"))


def test_a_quaternion_off_unit_is_refused_with_its_row(ball):
    q, qd, qdd, *_ = _motion(4)
    ok = np.array(q)
    ok[:, 1:5] *= 1 + 5e-7  # within the tolerance: read as it is
    rnea.torques(ball, _frame(ok, qd, qdd))
    bad = np.array(q)
    bad[2, 1:5] *= 1.001
    with pytest.raises(
        RneaError, match=r"ball joint sh's quaternion .*norm 1.001.*not 1 \(to 1e-6\)"
    ) as e:
        rnea.torques(ball, _frame(bad, qd, qdd))
    assert "row 3" in str(e.value)


def test_a_ball_is_refused_where_it_is_not_taken(ball):
    from rnea.jobs.table import scalar_joints

    with pytest.raises(RneaError, match="rnea torques does not take ball joints yet"):
        scalar_joints(ball, "torques")  # a ROS bag's JointState


def test_regressor_rows_of_a_ball(workdir, ball):
    from rnea.jobs.identify import regressor_table

    q, qd, qdd, *_ = _motion(6)
    _frame(q, qd, qdd).to_csv(workdir / "traj.csv", index=False)
    regressor_table(ball, str(workdir / "traj.csv"), str(workdir / "y.csv"))
    out = pd.read_csv(workdir / "y.csv")
    names = rnea.parameter_names(ball)
    rows = ["1", "sh_mx", "sh_my", "sh_mz", "3"]
    assert list(out.columns) == ["t"] + [f"Y{r}_{c}" for r in rows for c in names]
    Y = out.to_numpy()[:, 1:].reshape(-1, 5, len(names))
    # The rigid body's torques; the joint terms (the viscous friction) come on top.
    tau = rnea.inverse_dynamics(ball, q, qd, qdd) - rnea.friction_torques(ball, qd)
    np.testing.assert_allclose(Y @ rnea.parameters(ball), tau, rtol=0, atol=1e-11)


def test_an_mjcf_ball_chain_through_the_command_line_against_mujoco(workdir):
    """tests/data/ball_chain.xml (three balls, a hinge): torques, M and forward dynamics
    of rows in MuJoCo's own qpos, qvel, qacc, as its mj_inverse, mj_fullM, mj_forward."""
    mujoco = pytest.importorskip("mujoco")
    from conftest import read_csv, rnea_cli, write_csv

    path = str(Path(__file__).resolve().parent / "data" / "ball_chain.xml")
    mm = mujoco.MjModel.from_xml_path(path)
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT  # no contacts: ID alone
    d = mujoco.MjData(mm)
    rng = np.random.default_rng(7)
    N = 6
    qpos = np.zeros((N, mm.nq))
    for b in range(3):
        x = rng.normal(size=(N, 4))
        qpos[:, 4 * b : 4 * b + 4] = x / np.linalg.norm(x, axis=1, keepdims=True)
    qpos[:, 12] = rng.uniform(-1, 1, N)
    qvel, qacc = rng.normal(size=(2, N, mm.nv))
    tau, M, acc = np.empty((N, mm.nv)), np.empty((N, mm.nv, mm.nv)), np.empty((N, mm.nv))
    for r in range(N):
        d.qpos[:], d.qvel[:], d.qacc[:] = qpos[r], qvel[r], qacc[r]
        mujoco.mj_inverse(mm, d)
        tau[r] = d.qfrc_inverse
        mujoco.mj_fullM(mm, d, M[r])
        d.qfrc_applied[:] = tau[r] + 0.5  # a torque that is not the motion's, for forward
        mujoco.mj_forward(mm, d)
        acc[r] = d.qacc
    m = rnea.load_robot(path)
    std = ColumnMap()
    q_names, qd_names = joint_columns(std, "q", m), joint_columns(std, "qd", m)
    qdd_names, tau_names = joint_columns(std, "qdd", m), joint_columns(std, "tau", m)
    assert q_names[:4] == ["s1_qw", "s1_qx", "s1_qy", "s1_qz"]
    assert q_names[-1] == "q4"
    write_csv("traj.csv", q_names + qd_names + qdd_names, np.column_stack([qpos, qvel, qacc]))
    header, out = read_csv(rnea_cli("torques", path, "traj.csv").stdout)
    assert header == tau_names == ["s1_mx", "s1_my", "s1_mz", "s2_mx", "s2_my", "s2_mz",
                                   "s3_mx", "s3_my", "s3_mz", "tau4"]  # fmt: skip
    np.testing.assert_allclose(out, tau, rtol=0, atol=1e-9)
    header, out = read_csv(rnea_cli("mass-matrix", path, "traj.csv").stdout)
    assert header[:2] == ["M1_1", "M1_2"]
    assert header[-1] == "M10_10"
    np.testing.assert_allclose(out.reshape(N, 10, 10), M, rtol=0, atol=1e-9)
    write_csv("fw.csv", q_names + qd_names + tau_names, np.column_stack([qpos, qvel, tau + 0.5]))
    header, out = read_csv(rnea_cli("forward", path, "fw.csv").stdout)
    assert header == qdd_names
    np.testing.assert_allclose(out, acc, rtol=0, atol=1e-9)


def test_dump_dir_of_a_ball(workdir, ball):
    from rnea.jobs.torques import torques

    q, qd, qdd, *_ = _motion(8)
    _frame(q, qd, qdd).to_csv(workdir / "traj.csv", index=False)
    torques(ball, str(workdir / "traj.csv"), str(workdir / "tau.csv"), dump_dir=str(workdir / "d"))
    tau = pd.read_csv(workdir / "tau.csv")
    np.testing.assert_array_equal(tau[TAU].to_numpy(), rnea.inverse_dynamics(ball, q, qd, qdd))
    parts = pd.read_csv(workdir / "d" / "joint_torques.csv")
    assert list(parts.columns[1:6]) == [
        "tau_rb1",
        "tau_rb_sh_mx",
        "tau_rb_sh_my",
        "tau_rb_sh_mz",
        "tau_rb3",
    ]
    total = parts.to_numpy()[:, 1:].reshape(-1, 5, 5).sum(axis=1)
    np.testing.assert_allclose(total, tau[TAU].to_numpy(), rtol=0, atol=1e-12)
    V = pd.read_csv(workdir / "d" / "twists.csv")
    assert V.columns[-1] == "V8_vz"  # the kernel's eight links


def test_bad_ball_columns_on_the_command_line(workdir, fails):
    pytest.importorskip("mujoco")
    from conftest import write_csv

    path = str(Path(__file__).resolve().parent / "data" / "ball_chain.xml")
    m = rnea.load_robot(path)
    names = [c for g in ("q", "qd", "qdd") for c in joint_columns(ColumnMap(), g, m)]
    rows = np.zeros((3, len(names)))
    rows[:, [0, 4, 8]] = 1.0  # three identity quaternions
    write_csv("ok.csv", names, rows)
    rows[1, 4:8] = [0.9, 0.1, 0, 0]  # norm 0.9055
    write_csv("bad.csv", names, rows)
    fails(
        ["torques", path, "bad.csv", "-o", "OUT"],
        "bad.csv: line 3 (row 2):",
        "ball joint s2's quaternion (s2_qw, s2_qx, s2_qy, s2_qz) has norm 0.90553851",
    )
    drop = [c for c in names if c != "s2_qz"]
    write_csv("short.csv", drop, np.zeros((2, len(drop))))
    fails(
        ["torques", path, "short.csv", "-o", "OUT"],
        "short.csv: header: missing column s2_qz for ball_chain (4 independent joints)",
    )


def test_simulate_refuses_a_start_quaternion_off_unit(workdir, fails):
    pytest.importorskip("mujoco")
    from conftest import write_csv

    path = str(Path(__file__).resolve().parent / "data" / "ball_chain.xml")
    names = ["t", *joint_columns(ColumnMap(), "tau", rnea.load_robot(path))]
    write_csv("u.csv", names, np.column_stack([[0, 0.1], np.zeros((2, 10))]))
    start = "1,0,0,0,0.9,0.1,0,0,1,0,0,0,0.3"
    fails(
        ["simulate", path, "u.csv", "--q0", start, "-o", "OUT"],
        "--q0: ball joint s2's quaternion (numbers 5 to 8) has norm 0.905538514, not 1",
    )
