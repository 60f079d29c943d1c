"""``rnea derive`` on a floating base: the base body twist V_b and dV_b/dt from
the pose samples on SE(3), in the exponential chart about each sample.

References: closed-form motions (a constant body twist, a screw at a varying rate, a
product of two exponentials with its analytic twist and derivative), central finite
differences of the chart (the claim V_b = xi'(0), dV_b/dt = xi''(0)), the joint-space
derivative on the same scalar coordinate, and end to end the torques and the residual from
the exact twist."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.linalg import expm

import rnea
from rnea.io.columns import BASE_GROUPS, BASE_OUTPUT
from rnea.jobs.differentiate import Derivation, derive, derive_base
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from conftest import assert_one_line_error, invoke, read_csv, write_csv
from floating_models import floating_tree_dict, random_base
from tree_models import random_tree

METHODS = [
    Derivation("savgol"),
    Derivation("savgol", 21, 4),
    Derivation("central"),
    Derivation("spline"),
    Derivation("spline", "0.2s"),
    Derivation("local", "0.05s"),
    Derivation("local", 21, 4),
]


def hat(V):
    M = np.zeros((4, 4))
    M[:3, :3] = lie.skew(V[:3])
    M[:3, 3] = V[3:]
    return M


def poses_of(T):
    """(N, 7) poses of (N, 4, 4) transforms."""
    return np.concatenate([T[:, :3, 3], lie.matrix_quaternions(T[:, :3, :3])], axis=1)


def twist_of(rng, scale=1.0):
    return rng.normal(0, scale, 6)


# ---------------------------------------------------------------------------------------
# The batched exp and log


def test_exp_and_log_are_inverse_and_match_the_matrix_exponential():
    rng = np.random.default_rng(0)
    for scale in (1.0, 1e-1, 1e-3, 1e-8):
        V = rng.normal(0, 1, (300, 6))
        th = np.pi * rng.uniform(0, 0.999, 300) * scale
        V[:, :3] *= (th / np.linalg.norm(V[:, :3], axis=1))[:, None]
        T = lie.exp_se3(V)
        assert np.abs(lie.log_se3(T) - V).max() < 1e-12
        for r in range(0, 300, 30):
            assert np.abs(T[r] - expm(hat(V[r]))).max() < 1e-13
    # Near pi the axis comes from R + R^T.
    V = rng.normal(0, 1, (50, 6))
    V[:, :3] *= ((np.pi - 1e-9) / np.linalg.norm(V[:, :3], axis=1))[:, None]
    assert np.abs(lie.log_se3(lie.exp_se3(V)) - V).max() < 1e-6
    R = lie.exp_se3(rng.normal(0, 1, (100, 6)))[:, :3, :3]
    assert np.abs(lie.quaternion_matrices(lie.matrix_quaternions(R)) - R).max() < 1e-14


# ---------------------------------------------------------------------------------------
# Closed-form motions


@pytest.mark.parametrize("how", METHODS, ids=str)
def test_a_constant_body_twist_is_found_exactly(how):
    """T(t) = T0 exp(t [V]): in the chart about any sample the curve is (t - t_k) V, a line,
    which every method differentiates exactly: V_b = V, dV_b/dt = 0, to round-off."""
    rng = np.random.default_rng(1)
    T0 = lie.exp_se3(twist_of(rng, 2.0))
    V = twist_of(rng, 1.5)
    t = np.arange(120) * 0.01
    T = T0 @ lie.exp_se3(t[:, None] * V)
    Vb, dVb = derive_base(t, poses_of(T), how)
    assert np.abs(Vb - V).max() < 1e-9
    assert np.abs(dVb).max() < 1e-7


@pytest.mark.parametrize("how", METHODS, ids=str)
def test_a_screw_at_a_varying_rate_is_the_scalar_derivative_times_the_screw(how):
    """T(t) = T0 exp(theta(t) [S]): V_b = theta' S, dV_b/dt = theta'' S. In the chart the
    curve is (theta - theta_k) S, so the SE(3) derivative is the method's derivative of the
    scalar theta, times S (to round-off), and close to the exact one."""
    rng = np.random.default_rng(2)
    T0 = lie.exp_se3(twist_of(rng, 2.0))
    S = twist_of(rng)
    t = np.arange(300) * 0.004
    theta = np.sin(2 * t) + 0.5 * t**2
    T = T0 @ lie.exp_se3(theta[:, None] * S)
    Vb, dVb = derive_base(t, poses_of(T), how)
    thd, thdd = derive(t, theta, how)
    assert np.abs(Vb - thd[:, None] * S).max() < 1e-8
    assert np.abs(dVb - thdd[:, None] * S).max() < 1e-6
    inner = slice(20, -20)
    exact_d = 2 * np.cos(2 * t) + t
    exact_dd = -4 * np.sin(2 * t) + 1
    assert np.abs(Vb[inner] - exact_d[inner, None] * S).max() < 1e-3
    assert np.abs(dVb[inner] - exact_dd[inner, None] * S).max() < 2e-2


def two_screws(t, A, B):
    """T(t) = exp(a(t) [A]) exp(b(t) [B]) and its exact body twist and derivative:
    V_b = Ad_{exp(-b B)} A a' + B b',
    dV_b/dt = Ad_{exp(-b B)} A a'' - b' ad_B Ad_{exp(-b B)} A a' + B b''."""
    a, ad_, add = np.sin(1.3 * t), 1.3 * np.cos(1.3 * t), -1.69 * np.sin(1.3 * t)
    b, bd, bdd = t**2 - 0.5 * t, 2 * t - 0.5, 2.0 + 0 * t
    T = lie.exp_se3(a[:, None] * A) @ lie.exp_se3(b[:, None] * B)
    V = np.empty((t.size, 6))
    dV = np.empty((t.size, 6))
    for r in range(t.size):
        AdA = lie.adjoint(lie.exp_se3(-b[r] * B)) @ A
        V[r] = AdA * ad_[r] + B * bd[r]
        dV[r] = AdA * add[r] - bd[r] * lie.ad(B) @ AdA * ad_[r] + B * bdd[r]
    return T, V, dV


def test_the_chart_derivatives_are_the_body_twist_and_its_derivative():
    """The claim behind the method: with xi(h) = log(T(t)^-1 T(t + h)), V_b(t) = xi'(0) and
    dV_b/dt(t) = xi''(0) (the second-order term -ad_{xi'} xi' / 2 of dexp vanishes). Central
    differences of xi converge to the analytic V_b and dV_b/dt at second order: the error
    falls 4x when h halves (an O(1) term from a wrong claim would not)."""
    rng = np.random.default_rng(3)
    A, B = twist_of(rng), twist_of(rng)
    for t0 in (0.3, 1.1, 2.0):
        _, V, dV = two_screws(np.array([t0]), A, B)
        errs = []
        for h in (1e-2, 5e-3, 2.5e-3):
            T, _, _ = two_screws(np.array([t0 - h, t0, t0 + h]), A, B)
            xi = lie.log_se3(lie.inv_se3_batch(T[1]) @ T)
            d1 = (xi[2] - xi[0]) / (2 * h)
            d2 = (xi[2] - 2 * xi[1] + xi[0]) / h**2
            errs.append(
                (
                    np.abs(d1 - V[0]).max() / np.abs(V[0]).max(),
                    np.abs(d2 - dV[0]).max() / np.abs(dV[0]).max(),
                )
            )
        errs = np.array(errs)
        assert errs[-1].max() < 1e-4, errs
        ratios = errs[:-1] / errs[1:]
        assert (ratios > 3.5).all(), ratios
        assert (ratios < 4.5).all(), ratios
    # The same curve component by component of the quaternion is not a twist: the claim is
    # not trivially true of any parametrisation.
    t = np.array([1.1 - 1e-3, 1.1, 1.1 + 1e-3])
    T, V, _ = two_screws(t, A, B)
    q = lie.matrix_quaternions(T[:, :3, :3])
    assert np.abs((q[2, 1:] - q[0, 1:]) / 2e-3 - V[1, :3]).max() > 1e-2


@pytest.mark.parametrize(
    ("how", "tol"),
    [
        (Derivation("savgol", 7), 3e-3),
        (Derivation("central"), 3e-3),
        (Derivation("spline"), 1e-6),
        (Derivation("local", "0.02s"), 3e-3),
        (Derivation(), 3e-3),
    ],
    ids=str,
)
def test_a_general_motion_converges_to_its_analytic_twist(how, tol):
    """exp(a(t) A) exp(b(t) B) sampled at 1 kHz: the derived V_b and dV_b/dt equal the
    analytic ones to the method's accuracy (away from the ends, where savgol evaluates an
    off-centre fit)."""
    rng = np.random.default_rng(4)
    A, B = twist_of(rng), twist_of(rng)
    t = np.arange(1500) * 1e-3
    T, V, dV = two_screws(t, A, B)
    Vb, dVb = derive_base(t, poses_of(T), how)
    inner = slice(30, -30)
    scale = np.abs(dV).max()
    assert np.abs(Vb[inner] - V[inner]).max() < tol * np.abs(V).max()
    assert np.abs(dVb[inner] - dV[inner]).max() < 10 * tol * scale


def test_the_default_takes_jittered_stamps_and_repeated_poses():
    """The local fit on +-10 % jittered stamps with a few stale poses (a row equal to the
    one before): the analytic twist and its derivative, as on uniform stamps."""
    rng = np.random.default_rng(6)
    A, B = twist_of(rng), twist_of(rng)
    t = (np.arange(1500) + rng.uniform(-0.1, 0.1, 1500)) * 1e-3
    T, V, dV = two_screws(t, A, B)
    pose = poses_of(T)
    stale = np.arange(40, 1460, 37)
    pose[stale] = pose[stale - 1]
    Vb, dVb = derive_base(t, pose, Derivation())
    inner = slice(30, -30)
    assert np.abs(Vb[inner] - V[inner]).max() < 3e-3 * np.abs(V).max()
    assert np.abs(dVb[inner] - dV[inner]).max() < 3e-2 * np.abs(dV).max()


def test_the_quaternion_sign_does_not_matter():
    """q and -q are the same rotation: flipping the sign of some samples changes nothing."""
    rng = np.random.default_rng(5)
    A, B = twist_of(rng), twist_of(rng)
    t = np.arange(200) * 0.005
    T, _, _ = two_screws(t, A, B)
    pose = poses_of(T)
    flipped = pose.copy()
    flipped[::3, 3:] *= -1
    for how in METHODS:
        a, b = derive_base(t, pose, how), derive_base(t, flipped, how)
        assert np.abs(a[0] - b[0]).max() < 1e-12
        assert np.abs(a[1] - b[1]).max() < 1e-9


# ---------------------------------------------------------------------------------------
# End to end: derive, torques --derive


def floating_case(tmp_path, seed=3, n=5, N=800, dt=2e-3):
    """(model, path of its YAML, t, pose, q, exact twist, dtwist, qd, qdd) of a smooth motion."""
    d = floating_tree_dict(random_tree(seed, n), random_base(seed))
    path = tmp_path / "floating.yaml"
    path.write_text(yaml.safe_dump(d))
    model = rnea.load_robot(str(path))
    rng = np.random.default_rng(seed)
    A, B = twist_of(rng), twist_of(rng)
    t = np.arange(N) * dt
    T, V, dV = two_screws(t, A, B)
    w, ph, amp = rng.uniform(0.5, 2, n), rng.uniform(0, 6, n), rng.uniform(0.3, 1, n)
    q = amp * np.sin(w * t[:, None] + ph)
    qd = amp * w * np.cos(w * t[:, None] + ph)
    qdd = -amp * w**2 * np.sin(w * t[:, None] + ph)
    return model, path, t, poses_of(T), q, V, dV, qd, qdd


def pose_table(path, t, pose, q):
    cols = {
        "t": t,
        **{f"q{i + 1}": q[:, i] for i in range(q.shape[1])},
        **{c: pose[:, k] for k, c in enumerate(BASE_GROUPS["base_pose"])},
    }
    return write_csv(path, list(cols), np.column_stack(list(cols.values())))


def test_torques_derive_on_a_floating_base_equals_the_exact_twist(tmp_path):
    """``torques --derive`` from t, q and the pose only: the residual and the torques equal
    those from the exact base twist, joint rates and accelerations (to the spline's
    accuracy), and equal ``derive`` followed by ``torques``, bit for bit."""
    model, path, t, pose, q, V, dV, qd, qdd = floating_case(tmp_path)
    traj = pose_table(tmp_path / "in.csv", t, pose, q)
    exact = rnea.inverse_dynamics(model, q, qd, qdd, base=rnea.BaseState(pose, V, dV))
    out = tmp_path / "out.csv"
    r = invoke(["torques", path, traj, "--derive", "--derive-method", "spline", "-o", out])
    assert r.exit_code == 0, r.output
    header, got = read_csv(out)
    assert header == ["t", *BASE_OUTPUT, *[f"tau{i}" for i in range(1, model.n + 1)]]
    inner = slice(20, -20)
    err = np.abs(got[inner, 1:] - exact[inner]).max() / np.abs(exact).max()
    assert err < 1e-6, err
    # derive, then torques on the derived table: the same numbers.
    derived = tmp_path / "derived.csv"
    r = invoke(["derive", traj, "--method", "spline", "--robot", path, "-o", derived])
    assert r.exit_code == 0, r.output
    h2, table = read_csv(derived)
    for g in ("base_twist", "base_dtwist"):
        assert all(c in h2 for c in BASE_GROUPS[g])
    Vd = table[:, [h2.index(c) for c in BASE_GROUPS["base_twist"]]]
    assert np.abs(Vd[inner] - V[inner]).max() < 1e-6 * np.abs(V).max()
    r = invoke(["torques", path, derived, "-o", tmp_path / "out2.csv"])
    assert r.exit_code == 0, r.output
    assert np.array_equal(read_csv(tmp_path / "out2.csv")[1], got)


def test_savgol_derive_on_a_floating_base_is_close_to_the_exact_twist(tmp_path):
    """The default method too (a smoothing window: a looser tolerance), with the table's
    base twist columns absent and no --robot (the pose columns say it is a base)."""
    _model, _path, t, pose, q, V, dV, _qd, _qdd = floating_case(tmp_path, seed=7, n=3)
    traj = pose_table(tmp_path / "in.csv", t, pose, q)
    r = invoke(["derive", traj, "-o", tmp_path / "d.csv"])
    assert r.exit_code == 0, r.output
    h, table = read_csv(tmp_path / "d.csv")
    got = {g: table[:, [h.index(c) for c in BASE_GROUPS[g]]] for g in ("base_twist", "base_dtwist")}
    inner = slice(40, -40)
    assert np.abs(got["base_twist"][inner] - V[inner]).max() < 1e-3 * np.abs(V).max()
    assert np.abs(got["base_dtwist"][inner] - dV[inner]).max() < 1e-2 * np.abs(dV).max()


def test_missing_pose_columns_are_named(tmp_path):
    _model, _path, t, pose, q, *_ = floating_case(tmp_path, N=50)
    cols = {"t": t, "q1": q[:, 0], "base_x": pose[:, 0], "base_qw": pose[:, 3]}
    traj = write_csv(tmp_path / "in.csv", list(cols), np.column_stack(list(cols.values())))
    r = invoke(["derive", traj, "-o", tmp_path / "o.csv"])
    assert_one_line_error(r, "in.csv", "base_y", "base_qz", "missing")
    assert not (tmp_path / "o.csv").exists()


def test_base_velocity_mujoco_with_derive_is_refused(tmp_path):
    _model, path, t, pose, q, *_ = floating_case(tmp_path, N=50)
    traj = pose_table(tmp_path / "in.csv", t, pose, q)
    r = invoke(
        ["torques", path, traj, "--derive", "--base-velocity", "mujoco", "-o", tmp_path / "o.csv"]
    )
    assert_one_line_error(r, "--base-velocity mujoco", "--derive")
