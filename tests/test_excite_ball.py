"""rnea excite on ball joints: each ball turns as exp(r(t)), r a Fourier series; the
written quaternions, angular velocities and accelerations against finite differences on
the manifold (ball.difference), the optimised condition number, and rnea torques reading
the table."""

from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv, rnea_cli

import rnea
from rnea.jobs import excite as ex
from rnea.model import ball

pytest.importorskip("scipy")

DATA = Path(__file__).parent / "data"
CHAIN = DATA / "ball_chain.xml"
# One ball then a hinge: small enough for the command's full optimisation in a test.
SMALL = """<mujoco model="ball_hinge">
  <option gravity="0.2 0 -9.81"/>
  <worldbody>
    <body name="a" pos="0 0 1" quat="0.9 0.2 0.1 0.3">
      <joint name="sa" type="ball" pos="0.01 0.02 0.03"/>
      <geom type="box" pos="0.1 0 -0.2" size="0.02 0.03 0.2" mass="1.3"/>
      <body name="c" pos="0 0 -0.4">
        <joint name="hc" type="hinge" axis="1 0.3 0"/>
        <geom type="ellipsoid" pos="0 0.05 -0.1" size="0.03 0.05 0.1" mass="0.6"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _derivative(f, h):
    """The fourth-order central difference of rows f (N, k) spaced h: (N - 4, k)."""
    return (-f[4:] + 8 * f[3:-1] - 8 * f[1:-3] + f[:-4]) / (12 * h)


def _velocity(quat, h):
    """The child-frame angular velocity (N - 4, 3) of quaternion rows spaced h, by the
    fourth-order difference of the rotation vectors ball.difference(q(t), q(t + k h))."""
    mid = quat[2:-2]
    d = {k: ball.difference(mid, quat[2 + k : len(quat) - 2 + k]) for k in (-2, -1, 1, 2)}
    return (-d[2] + 8 * d[1] - 8 * d[-1] + d[-2]) / (12 * h)


def _check_against_differences(model, q, qd, qdd, h):
    for b in model.coordinates.balls:
        quat = q[:, b.q0 : b.q0 + 4]
        w, dw = qd[:, b.v0 : b.v0 + 3], qdd[:, b.v0 : b.v0 + 3]
        np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-15)
        assert np.abs(w).max() > 0.05
        assert np.abs(dw).max() > 0.05
        np.testing.assert_allclose(_velocity(quat, h), w[2:-2], rtol=0, atol=1e-6)
        np.testing.assert_allclose(_derivative(w, h), dw[2:-2], rtol=0, atol=1e-6)


@pytest.mark.parametrize("scale", [1e-3, 0.3, 1.5])
def test_ball_motion_against_differences_on_the_manifold(scale):
    # Rotation vectors near 0 (the series branch), moderate and large, crossing axes.
    h = 1e-3
    t = np.arange(400) * h
    r = scale * np.column_stack([np.sin(3 * t + 0.2), np.cos(2 * t) - 0.5, np.sin(5 * t) * t])
    rd = scale * np.column_stack(
        [3 * np.cos(3 * t + 0.2), -2 * np.sin(2 * t), 5 * np.cos(5 * t) * t + np.sin(5 * t)]
    )
    rdd = scale * np.column_stack(
        [
            -9 * np.sin(3 * t + 0.2),
            -4 * np.cos(2 * t),
            -25 * np.sin(5 * t) * t + 10 * np.cos(5 * t),
        ]
    )
    quat, w, dw = ex.ball_motion(r, rd, rdd)
    np.testing.assert_allclose(quat, ball.exp(r), rtol=0, atol=0)
    tol = 1e-6 * max(scale, 1e-2)
    np.testing.assert_allclose(_velocity(quat, h), w[2:-2], rtol=0, atol=tol)
    np.testing.assert_allclose(_derivative(w, h), dw[2:-2], rtol=0, atol=tol)
    # The same velocity as MuJoCo's integration (quat (x) exp(h w)), to second order.
    ahead = ball.integrate(quat[:-1], 0.5 * (w[:-1] + w[1:]), h)
    assert np.abs(ball.difference(ahead, quat[1:])).max() < 1e-6 * max(scale, 1e-2)


def test_excite_balls_writes_exact_velocities_and_lowers_the_condition():
    model = rnea.load_robot(str(CHAIN))
    limits = ex.joint_limits(model, "-1:1", "1", "3", ball_limit=1.5)
    h = 1e-3
    res = ex.excite(
        model, harmonics=2, f_base=0.5, duration=0.4, rate=1 / h, limits=limits, maxiter=3
    )
    assert res.q.shape == (401, model.coordinates.nq)
    assert res.qd.shape == (401, 10)
    _check_against_differences(model, res.q, res.qd, res.qdd, h)
    assert res.condition < res.start_condition
    # The condition number is that of the regressor on the written coordinates.
    W = rnea.regressor(model, res.q, res.qd, res.qdd)[:, :, res.shape.columns]
    W = W.reshape(-1, W.shape[-1])
    s = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    assert s[0] / s[res.shape.rank - 1] == pytest.approx(res.condition, rel=1e-6)
    # Every ball stays within its rotation limit; the hinge within its range.
    home = np.tile([1.0, 0, 0, 0], (len(res.t), 1))
    for b in model.coordinates.balls:
        assert np.linalg.norm(ball.difference(home, res.q[:, b.q0 : b.q0 + 4]), axis=1).max() <= 1.5
        assert np.abs(res.qd[:, b.v0 : b.v0 + 3]).max() <= np.sqrt(3)  # |w| <= |r'|
    assert np.abs(res.q[:, -1]).max() <= 1
    assert np.abs(res.qd[:, -1]).max() <= 1
    # It starts at rest.
    np.testing.assert_allclose(res.qd[0], 0, atol=1e-12)
    np.testing.assert_allclose(res.qdd[0], 0, atol=1e-12)


def test_cli_excite_a_ball_robot_then_torques(workdir):
    Path("ball_hinge.xml").write_text(SMALL)
    args = ["excite", "ball_hinge.xml", "-o", "x.csv", "--harmonics", "2", "--rate", "200"]
    args += ["--base-frequency", "1", "--q-limits", "-1:1", "--qd-limits", "1.5,1"]
    result = rnea_cli(*args, "--qdd-limits", "4", "--ball-limit", "1.2")
    assert "|r| <= 1.2 rad" in result.stderr
    assert "condition number" in result.stderr
    header, rows = read_csv("x.csv")
    ball_q = ["sa_qw", "sa_qx", "sa_qy", "sa_qz"]
    assert header == [
        "t",
        *ball_q,
        "q2",
        "sa_wx",
        "sa_wy",
        "sa_wz",
        "qd2",
        "sa_dwx",
        "sa_dwy",
        "sa_dwz",
        "qdd2",
    ]
    model = rnea.load_robot("ball_hinge.xml")
    q, qd, qdd = rows[:, 1:6], rows[:, 6:10], rows[:, 10:14]
    np.testing.assert_allclose(np.linalg.norm(q[:, :4], axis=1), 1.0, atol=1e-15)
    assert np.abs(qd[:, :3]).max() <= 1.5 * np.sqrt(3)
    assert np.abs(qd[:, 3]).max() <= 1
    rnea_cli("torques", "ball_hinge.xml", "x.csv", "-o", "tau.csv")
    tau_header, tau = read_csv("tau.csv")
    assert tau_header == ["t", "sa_mx", "sa_my", "sa_mz", "tau2"]
    want = rnea.inverse_dynamics(model, q, qd, qdd)
    np.testing.assert_allclose(tau[:, 1:], want, rtol=1e-9, atol=1e-9)
    home = np.tile([1.0, 0, 0, 0], (len(q), 1))
    assert np.linalg.norm(ball.difference(home, q[:, :4]), axis=1).max() <= 1.2


def test_excite_ball_velocities_are_mujocos_qvel(tmp_path):
    # MuJoCo's own finite difference of the written quaternions (mj_differentiatePos, the
    # qvel that takes one row to the next) against the written w, to the stencil's order.
    mujoco = pytest.importorskip("mujoco")
    mj = mujoco.MjModel.from_xml_string(SMALL)
    (tmp_path / "ball_hinge.xml").write_text(SMALL)
    model = rnea.load_robot(str(tmp_path / "ball_hinge.xml"))
    limits = ex.joint_limits(model, "-1:1", "2", "5")
    h = 1e-3
    res = ex.excite(
        model, harmonics=2, f_base=1.0, duration=0.2, rate=1 / h, limits=limits, maxiter=3
    )
    qpos = res.q  # MuJoCo's qpos order: the ball's quaternion, then the hinge
    assert qpos.shape[1] == mj.nq

    def qvel(k):
        out = np.empty((len(qpos) - 4, mj.nv))
        for i in range(2, len(qpos) - 2):
            mujoco.mj_differentiatePos(mj, out[i - 2], h, qpos[i], qpos[i + k])
        return out  # the chart's displacement to row i + k, over h

    fd = (-qvel(2) + 8 * qvel(1) - 8 * qvel(-1) + qvel(-2)) / 12
    np.testing.assert_allclose(fd, res.qd[2:-2], rtol=0, atol=1e-6)


def test_excite_ball_limit_out_of_range_is_one_line(workdir, fails):
    Path("ball_hinge.xml").write_text(SMALL)
    base = ["excite", "ball_hinge.xml", "-o", "OUT", "--q-limits", "-1:1", "--qd-limits", "1"]
    fails([*base, "--ball-limit", "3.5"], "--ball-limit", "(0, pi)")
    fails(["excite", "ball_hinge.xml", "-o", "OUT", "--q-limits", "-1:1"], "--qd-limits", "sa")


def test_robots_without_balls_keep_their_coordinates_unmapped():
    model = rnea.load_robot("puma560")
    s = np.ones((2, model.n))
    out = ex.to_coordinates(model, s, 2 * s, 3 * s)
    assert out[0] is s
    assert ex.series_coordinates(model) == model.n


def test_excite_balls_beside_a_mimic_keeps_the_mimic_inside_its_limits():
    frame = [[1, 0, 0, 0.2], [0, 1, 0, 0], [0, 0, 1, 0.3], [0, 0, 0, 1]]
    model = rnea.from_dict({
        "name": "mix", "links": [
            {"name": "l1", "joint": "sh", "type": "ball", "center": [0.05, 0, -0.2],
             "M": frame, "mass": 2.0, "inertia": [0.1, 0.2, 0.3]},
            {"name": "l2", "joint": "j2", "M": frame, "A": [0, 1, 0, 0, 0, 0.2], "mass": 1.0,
             "inertia": [0.1, 0.2, 0.3], "position_limit": [-1, 1], "velocity_limit": 2},
            {"name": "l3", "joint": "j3", "M": frame, "A": [1, 0, 0, 0, 0, 0], "mass": 0.7,
             "inertia": [0.1, 0.2, 0.3], "position_limit": [-0.7, 0.8], "velocity_limit": 1.5,
             "mimic": {"joint": "j2", "multiplier": -1.5, "offset": 0.2}},
            {"name": "l4", "joint": "wr", "type": "ball", "M": frame, "mass": 0.4,
             "inertia": [0.01, 0.02, 0.03]},
        ],
    }, "mix.yaml")  # fmt: skip
    limits = ex.joint_limits(model, qd="1,2,1", qdd="4")
    # j3 = -1.5 j2 + 0.2 within [-0.7, 0.8]: j2 within [-0.4, 0.6].
    np.testing.assert_allclose([limits.lower[3], limits.upper[3]], [-0.4, 0.6], rtol=1e-12)
    assert any("mimic joint j3" in str(n) for n in limits.notes)
    h = 1e-3
    res = ex.excite(
        model, harmonics=2, f_base=1.0, duration=0.2, rate=1 / h, limits=limits, maxiter=3
    )
    assert res.q.shape[1] == 9
    _check_against_differences(model, res.q, res.qd, res.qdd, h)
    q_k = model.coordinates.kernel_rows(res.q, res.qd, res.qdd)[0]
    j3 = model.joint_names.index("j3")
    assert q_k[:, j3].min() >= -0.7
    assert q_k[:, j3].max() <= 0.8
