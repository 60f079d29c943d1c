"""Ball joints' w and dw derived from their quaternion samples, on the rotations.

References: a closed-form motion R(t) = R0 exp(a(t) u) exp(b(t) v) (u, v fixed unit axes):
in the child frame w = a' c + b' v and dw = a'' c - a' b' (v x c) + b'' v with
c = exp(-b v) u; checked against finite differences of the quaternions here. The accuracy
asked is the scalar derive's on the same stamps (the same method, a(t) derived alone).
"""

from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv, run, write_csv

import rnea
from rnea.io.columns import ColumnMap, joint_columns
from rnea.jobs.differentiate import Derivation, derive_coordinates, derive_log
from rnea.model import ball
from rnea.model.coordinates import Coordinates

DATA = Path(__file__).resolve().parent / "data"

U = np.array([[0.3, -0.5, 0.81], [0.0, 0.6, 0.8], [-0.7, 0.1, 0.7]])
V = np.array([[0.9, 0.2, -0.1], [0.5, -0.5, 0.7], [0.1, 0.95, -0.3]])
Q0 = np.array([[0.8, 0.1, -0.3, 0.5], [0.3, 0.9, 0.1, -0.2], [1.0, 0.0, 0.0, 0.0]])


def _scalars(t, k):
    """a, b and their first two derivatives for ball k."""
    f1, f2, A, B = 1.3 + 0.2 * k, 0.9 - 0.1 * k, 0.9 - 0.2 * k, 0.7 + 0.1 * k
    a = (A * np.sin(f1 * t) + 0.4 * t, A * f1 * np.cos(f1 * t) + 0.4, -A * f1**2 * np.sin(f1 * t))
    ph = f2 * t + 0.2 * k
    b = (B * np.cos(ph), -B * f2 * np.sin(ph), -B * f2**2 * np.cos(ph))
    return a, b


def motion(t, k=0):
    """(quat (N, 4), w (N, 3), dw (N, 3), a (N,), a' (N,), a'' (N,)) of ball k."""
    u = U[k] / np.linalg.norm(U[k])
    v = V[k] / np.linalg.norm(V[k])
    (a, ad, add), (b, bd, bdd) = _scalars(t, k)
    q0 = np.repeat(ball.normalized(Q0[k]), t.shape[0], 0)
    quat = ball._multiply(q0, ball._multiply(ball.exp(np.outer(a, u)), ball.exp(np.outer(b, v))))
    c = np.einsum("nji,j->ni", ball.rotation(ball.exp(np.outer(b, v))), u)  # exp(-b v) u
    w = ad[:, None] * c + bd[:, None] * v
    dw = add[:, None] * c - (ad * bd)[:, None] * np.cross(v, c) + bdd[:, None] * v
    return quat, w, dw, a, ad, add


def jittered(N, dt, seed=1):
    rng = np.random.default_rng(seed)
    return np.arange(N) * dt + rng.uniform(-0.3, 0.3, N) * dt


def test_closed_form_motion_matches_finite_differences():
    t = np.array([0.3, 1.7])
    h = 1e-6
    for k in range(3):
        w, dw = motion(t, k)[1:3]
        fd_w = ball.difference(motion(t - h, k)[0], motion(t + h, k)[0]) / (2 * h)
        fd_dw = (motion(t + h, k)[1] - motion(t - h, k)[1]) / (2 * h)
        np.testing.assert_allclose(fd_w, w, atol=1e-8)
        np.testing.assert_allclose(fd_dw, dw, atol=1e-7)


ONE_BALL = Coordinates.build(6, [f"k{i}" for i in range(6)], balls=[("s", range(6))])


@pytest.mark.parametrize("method", ["local", "spline", "central"])
def test_ball_rates_as_accurate_as_a_scalar_joint_on_the_same_stamps(method):
    t = jittered(1500, 0.002)
    quat, w, dw, a, ad, add = motion(t)
    quat[::3] *= -1  # q and -q are one rotation: the samples may take either
    res = derive_coordinates(t, quat, None, Derivation(method), ONE_BALL)
    scalar = derive_log(t, a[:, None], None, Derivation(method))
    inner = slice(50, -50)
    pairs = ((res.qd, w, scalar.qd[:, 0], ad), (res.qdd, dw, scalar.qdd[:, 0], add))
    for got, ref, sgot, sref in pairs:
        err = np.abs(got - ref)[inner].max()
        serr = np.abs(sgot - sref)[inner].max()
        assert err <= 2.0 * serr + 1e-12, (err, serr)
    # Figures (jittered 500 Hz, 3 s): local w 1e-8, dw 1.4e-5 (scalar 7e-9, 1.0e-5);
    # spline 6e-13, 8e-10 (scalar 8e-13, 8e-10); central 2e-6, 3.4e-4 (scalar 2e-6, 3.7e-4).
    bound = {"local": (1e-7, 1e-4), "spline": (1e-11, 1e-8), "central": (1e-5, 2e-3)}[method]
    assert np.abs(res.qd - w)[inner].max() < bound[0]
    assert np.abs(res.qdd - dw)[inner].max() < bound[1]


def test_ball_rates_with_noise_and_a_gap():
    t = jittered(2000, 0.002, seed=3)
    t[1000:] += 0.5  # a gap: two segments derived apart
    quat, w, dw = motion(t)[:3]
    rng = np.random.default_rng(4)
    noisy = ball.integrate(quat, rng.normal(0, 1e-5, (t.shape[0], 3)), 1.0)
    res = derive_coordinates(t, noisy, None, Derivation(), ONE_BALL)
    assert len(res.segments) == 2
    assert any("gap" in str(n) for n in res.notes)
    assert "noise about 1e-05 in s's rotation (" in str(res.notes[0])  # named, not "q2"
    inner = np.r_[60:940, 1060:1940]
    assert np.abs(res.qd - w)[inner].max() < 5e-3
    assert np.sqrt(np.mean((res.qdd - dw)[inner] ** 2)) < 0.1 * np.sqrt(np.mean(dw**2))


def test_measured_w_gives_dw_as_a_scalar_qdd():
    t = jittered(600, 0.004)
    quat, w, dw = motion(t)[:3]
    res = derive_coordinates(t, quat, w, Derivation(), ONE_BALL)
    assert res.qd_source == "measured"
    np.testing.assert_array_equal(res.qd, w)
    scalar = derive_log(t, np.zeros_like(w), w, Derivation(window=f"{res.window_s}s"))
    np.testing.assert_allclose(res.qdd, scalar.qdd, atol=1e-12)
    assert np.abs(res.qdd - dw)[30:-30].max() < 1e-4


def _chain_log(path, N=500, dt=0.004):
    """A ball_chain.xml log: t and the coordinates' q (3 balls and the hinge h4), and the
    exact w, dw, the hinge's qd, qdd."""
    model = rnea.load_robot(str(DATA / "ball_chain.xml"))
    t = jittered(N, dt, seed=5)
    q = np.empty((N, model.coordinates.nq))
    v = np.empty((N, model.coordinates.nv))
    dv = np.empty_like(v)
    for k, b in enumerate(model.coordinates.balls):
        quat, w, dw = motion(t, k)[:3]
        q[:, b.q0 : b.q0 + 4], v[:, b.v0 : b.v0 + 3], dv[:, b.v0 : b.v0 + 3] = quat, w, dw
    (h, hd, hdd), _ = _scalars(t, 3)
    hinge = next(j for j in model.coordinates.joints if j.kind == "scalar")
    q[:, hinge.q0], v[:, hinge.v0], dv[:, hinge.v0] = h, hd, hdd
    cols = joint_columns(ColumnMap(), "q", model)
    write_csv(path, ["t", *cols], np.column_stack([t, q]))
    return model, t, q, v, dv


def test_cli_derive_on_a_ball_robot(workdir):
    model, t, q, v, dv = _chain_log("log.csv")
    result = run("derive", "log.csv", "--robot", DATA / "ball_chain.xml", "-o", "d.csv")
    assert result.exit_code == 0, result.output
    assert "rnea: note: " in result.stderr
    assert "window" in result.stderr
    header, rows = read_csv("d.csv")
    qd_cols = joint_columns(ColumnMap(), "qd", model)
    qdd_cols = joint_columns(ColumnMap(), "qdd", model)
    assert "s1_wx" in qd_cols
    assert header[-len(qdd_cols) :] == qdd_cols
    got_v = rows[:, [header.index(c) for c in qd_cols]]
    got_dv = rows[:, [header.index(c) for c in qdd_cols]]
    inner = slice(25, -25)
    assert np.abs(got_v - v)[inner].max() < 1e-6
    assert np.abs(got_dv - dv)[inner].max() < 1e-3
    # The library's numbers, and the hinge's as the scalar derive gives them.
    lib = derive_coordinates(t, q, None, Derivation(), model.coordinates)
    np.testing.assert_allclose(got_dv, lib.qdd, rtol=1e-12, atol=1e-12)


def test_torques_derive_on_a_ball_robot(workdir):
    model, _, _, v, dv = _chain_log("log.csv")
    qd_cols = joint_columns(ColumnMap(), "qd", model)
    qdd_cols = joint_columns(ColumnMap(), "qdd", model)
    header, rows = read_csv("log.csv")
    write_csv("exact.csv", [*header, *qd_cols, *qdd_cols], np.column_stack([rows, v, dv]))
    robot = DATA / "ball_chain.xml"
    assert run("torques", robot, "log.csv", "--derive", "-o", "tau_d.csv").exit_code == 0
    assert run("torques", robot, "exact.csv", "-o", "tau.csv").exit_code == 0
    assert run("derive", "log.csv", "--robot", robot, "-o", "d.csv").exit_code == 0
    assert run("torques", robot, "d.csv", "-o", "tau_dd.csv").exit_code == 0
    h1, derived = read_csv("tau_d.csv")
    h2, exact = read_csv("tau.csv")
    _, two_step = read_csv("tau_dd.csv")
    assert h1 == h2
    assert "s2_mx" in h1
    np.testing.assert_allclose(derived, two_step, rtol=1e-9, atol=1e-9)
    inner = slice(25, -25)
    scale = np.abs(exact[:, 1:]).max()
    assert np.abs(derived - exact)[inner, 1:].max() < 1e-4 * scale
    # kinematics --derive: the child's twist from the derived w, as from the exact one.
    args = ("kinematics", robot, "--frames", "b4")
    assert run(*args, "log.csv", "--derive", "-o", "k_d.csv").exit_code == 0
    assert run(*args, "exact.csv", "-o", "k.csv").exit_code == 0
    hk, kd = read_csv("k_d.csv")
    _, ke = read_csv("k.csv")
    cols = [hk.index(c) for c in ("b4_wx", "b4_vz", "b4_dwy")]
    assert np.abs(kd - ke)[inner][:, cols].max() < 1e-3
