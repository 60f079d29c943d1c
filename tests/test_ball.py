"""rnea.model.ball: the quaternion chart of a ball joint on the kernel's 1-DOF joints.

The kernel model of a ball is built here by hand (six revolutes through the centre, all at
the link's home pose, the first five massless), so these tests check ball.py alone against
closed forms: Euler's equations of a body turning about a fixed point, and finite
differences on the rotation manifold.
"""

import numpy as np
import pytest

import rnea
from rnea.model import ball, lie


def _random_quat(rng, N):
    q = rng.normal(size=(N, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _ball_chain(center, mass, com, inertia, child=None):
    """The kernel model of one ball link at the identity home pose ({i} = {0} at home),
    optionally with a revolute child link ``child`` = (M, A, G)."""
    A = ball.screws(center)
    G = np.zeros((6, 6, 6))
    T = np.eye(4)
    T[:3, 3] = com
    Ad = lie.adjoint(lie.inv_se3(T))
    G[5] = Ad.T @ lie.spatial_inertia(mass, np.asarray(inertia, float)) @ Ad
    M = np.tile(np.eye(4), (6, 1, 1))
    if child is not None:
        M = np.concatenate([M, child[0][None]])
        A = np.concatenate([A, child[1][None]])
        G = np.concatenate([G, child[2][None]])
    return rnea.Model(M=M, A=A, G=G, M_tip=M[-1], gravity=np.array([0.3, -0.4, -9.81]))


def test_rotation_is_mujoco_quat2mat():
    mujoco = pytest.importorskip("mujoco")
    rng = np.random.default_rng(1)
    quat = _random_quat(rng, 20)
    for k in range(20):
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, quat[k])
        np.testing.assert_allclose(ball.rotation(quat[k : k + 1])[0], R.reshape(3, 3), atol=1e-15)


def test_euler_product_exact_even_at_gimbal_lock():
    rng = np.random.default_rng(2)
    quat = _random_quat(rng, 200)
    # Rotations at and near b = +-pi/2 (gimbal lock of the XYZ decomposition).
    locked = []
    for b in (np.pi / 2, -np.pi / 2, np.pi / 2 - 1e-9, np.pi / 2 + 3e-13):
        for a, g in ((0.3, -1.1), (2.9, 0.4), (0.0, 0.0)):
            locked.append(_rx(a) @ _ry(b) @ _rz(g))
    R = np.concatenate([ball.rotation(quat), np.array(locked)])
    ang = ball.euler_xyz(R)
    back = np.array([_rx(a) @ _ry(b) @ _rz(g) for a, b, g in ang])
    assert np.abs(back - R).max() < 5e-15
    # kernel_rows reads the angles off the quaternion itself: as exact, at lock too.
    quats = np.concatenate([quat, lie.matrix_quaternions(np.array(locked))])
    R = ball.rotation(quats)
    ang = ball.kernel_rows(quats)[0][:, :3]
    back = np.array([_rx(a) @ _ry(b) @ _rz(g) for a, b, g in ang])
    assert np.abs(back - R).max() < 5e-15
    # Away from lock the angles are unique: both routes give the same ones.
    np.testing.assert_allclose(ang[:200], ball.euler_xyz(R[:200]), atol=1e-13)
    # Several balls at once, (N, B, 4): each ball's own angles.
    many = ball.angles(np.stack([quats, quats[::-1], 3.0 * quats], axis=1))
    np.testing.assert_array_equal(many[:, 0], ang)
    np.testing.assert_array_equal(many[:, 1], ang[::-1])
    np.testing.assert_allclose(many[:200, 2], ang[:200], atol=1e-13)  # unnormalised
    back = np.array([_rx(a) @ _ry(b) @ _rz(g) for a, b, g in many[:, 2]])
    assert np.abs(back - R).max() < 5e-15


def test_kernel_rows_give_euler_equations_about_the_centre():
    """A single ball link: the velocity joints' torques are the moments about the centre
    that turn a rigid body with angular velocity w and rate dw (in the child frame) under
    gravity: I_c dw + w x I_c w - r x m R^T g."""
    rng = np.random.default_rng(3)
    center = np.array([0.1, -0.2, 0.05])
    com = np.array([0.3, 0.1, -0.4])
    mass = 2.5
    L = rng.normal(size=(3, 3))
    inertia = L @ L.T + np.eye(3) * 0.1
    model = _ball_chain(center, mass, com, inertia)
    N = 50
    quat = _random_quat(rng, N)
    w = rng.normal(size=(N, 3)) * 2
    dw = rng.normal(size=(N, 3)) * 3
    q, qd, qdd = ball.kernel_rows(quat, w, dw)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)[:, list(ball.VELOCITY)]
    r = com - center
    I_c = inertia + mass * (r @ r * np.eye(3) - np.outer(r, r))
    R = ball.rotation(quat)
    g = np.einsum("nji,j->ni", R, model.gravity)  # gravity in the child frame
    expected = dw @ I_c.T + np.cross(w, w @ I_c.T) - np.cross(r, mass * g)
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-11 * np.abs(expected).max())
    # The child's twist is the ball's: (w, c x w) in {i} (a rotation about the centre).
    nr = rnea.newton_euler(model, q, qd, qdd)
    np.testing.assert_allclose(nr.V[:, 5, :3], w, atol=1e-13)
    np.testing.assert_allclose(nr.V[:, 5, 3:], np.cross(center, w), atol=1e-13)


def test_kernel_rows_shapes_and_defaults():
    q, qd, qdd = ball.kernel_rows(np.array([1.0, 0, 0, 0]))
    assert q.shape == qd.shape == qdd.shape == (1, 6)
    assert not np.any([q, qd, qdd])
    # An unnormalised quaternion is normalised: the same angles as the unit one.
    q2, _, _ = ball.kernel_rows(np.array([[2.0, 0.4, -0.2, 0.6]]))
    q1, _, _ = ball.kernel_rows(
        np.array([[2.0, 0.4, -0.2, 0.6]]) / np.linalg.norm([2, 0.4, 0.2, 0.6])
    )
    np.testing.assert_allclose(q2, q1, atol=1e-15)
    with pytest.raises(ValueError, match="quat"):
        ball.kernel_rows(np.zeros((3, 3)))


def _user_tau(model, quat, w, dw, tail):
    """The ball's three moments and the child joint's torque at the coordinates."""
    q, qd, qdd = ball.kernel_rows(quat, w, dw)
    q = np.concatenate([q, tail[0]], axis=1)
    qd = np.concatenate([qd, tail[1]], axis=1)
    qdd = np.concatenate([qdd, tail[2]], axis=1)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    return tau[:, [3, 4, 5, 6]], (q, qd, qdd)


def test_chart_derivatives_by_finite_differences_on_the_manifold():
    rng = np.random.default_rng(4)
    Mc = np.eye(4)
    Mc[:3, 3] = [0.2, 0.4, -0.3]
    Ac = np.r_[0.0, 0.6, 0.8, np.cross([-0.1, 0.0, 0.2], [0.0, 0.6, 0.8])]
    Gc = lie.spatial_inertia(1.3, np.diag([0.02, 0.05, 0.04]))
    model = _ball_chain([0.05, 0.0, -0.1], 2.0, [0.1, 0.2, 0.3], np.diag([0.1, 0.2, 0.15]),
                        child=(Mc, Ac, Gc))  # fmt: skip
    N = 8
    quat = _random_quat(rng, N)
    w = rng.normal(size=(N, 3)) * 2
    dw = rng.normal(size=(N, 3)) * 3
    tail = [rng.normal(size=(N, 1)) for _ in range(3)]
    tau, (q, qd, qdd) = _user_tau(model, quat, w, dw, tail)
    d = rnea.id_derivatives(model, q, qd, qdd)
    v3 = list(ball.VELOCITY)
    rows = [3, 4, 5, 6]
    Dqd, Dqdd, Dw = ball.chart_derivatives(w, dw)
    dq_an = (
        d.dtau_dq[:, rows][:, :, v3]
        + d.dtau_dqd[:, rows][:, :, v3] @ Dqd
        + d.dtau_dqdd[:, rows][:, :, v3] @ Dqdd
    )
    dq_an[:, :3] += ball.chart_moments(tau[:, :3])
    # Dqd is -E(delta) w with E of DE: the two agree.
    np.testing.assert_allclose(Dqd, -np.einsum("mrc,nc->nrm", ball.DE, w), atol=0)
    dw_an = d.dtau_dqd[:, rows][:, :, v3] + d.dtau_dqdd[:, rows][:, :, v3] @ Dw
    eps = 1e-6
    for m in range(3):
        e = np.zeros((N, 3))
        e[:, m] = eps
        plus, _ = _user_tau(model, ball.integrate(quat, e, 1.0), w, dw, tail)
        minus, _ = _user_tau(model, ball.integrate(quat, -e, 1.0), w, dw, tail)
        fd = (plus - minus) / (2 * eps)
        np.testing.assert_allclose(dq_an[:, :, m], fd, rtol=0, atol=1e-7 * np.abs(fd).max())
        plus, _ = _user_tau(model, quat, w + e, dw, tail)
        minus, _ = _user_tau(model, quat, w - e, dw, tail)
        fd = (plus - minus) / (2 * eps)
        np.testing.assert_allclose(dw_an[:, :, m], fd, rtol=0, atol=1e-7 * np.abs(fd).max())


def test_chart_derivatives_hold_at_gimbal_lock():
    """The chart is the velocity joints': a ball at b = pi/2 differentiates as well."""
    model = _ball_chain([0.0, 0.1, 0.0], 1.0, [0.2, -0.1, 0.3], np.diag([0.1, 0.2, 0.3]))
    R = _rx(0.4) @ _ry(np.pi / 2) @ _rz(-0.7)
    quat = ball.exp(np.asarray(lie.log_so3(R)).reshape(1, 3))
    np.testing.assert_allclose(ball.rotation(quat)[0], R, atol=1e-14)
    w = np.array([[0.7, -1.2, 0.4]])
    dw = np.array([[0.3, 0.2, -0.5]])
    q, qd, qdd = ball.kernel_rows(quat, w, dw)
    d = rnea.id_derivatives(model, q, qd, qdd)
    v3 = list(ball.VELOCITY)
    Dqd, Dqdd, _ = ball.chart_derivatives(w, dw)
    an = (
        d.dtau_dq[:, v3][:, :, v3]
        + d.dtau_dqd[:, v3][:, :, v3] @ Dqd
        + d.dtau_dqdd[:, v3][:, :, v3] @ Dqdd
        + ball.chart_moments(rnea.inverse_dynamics(model, q, qd, qdd)[:, v3])
    )[0]
    eps = 1e-6
    for m in range(3):
        e = np.zeros((1, 3))
        e[0, m] = eps
        tp = rnea.inverse_dynamics(model, *ball.kernel_rows(ball.integrate(quat, e, 1.0), w, dw))
        tm = rnea.inverse_dynamics(model, *ball.kernel_rows(ball.integrate(quat, -e, 1.0), w, dw))
        fd = (tp - tm)[0, v3] / (2 * eps)
        np.testing.assert_allclose(an[:, m], fd, atol=1e-7 * max(1.0, np.abs(fd).max()))


def test_integrate_and_difference_match_mujoco():
    mujoco = pytest.importorskip("mujoco")
    rng = np.random.default_rng(5)
    N = 30
    quat = _random_quat(rng, N)
    w = rng.normal(size=(N, 3)) * 3
    h = 0.07
    out = ball.integrate(quat, w, h)
    for k in range(N):
        ref = quat[k].copy()
        mujoco.mju_quatIntegrate(ref, w[k], h)
        if ref[0] * out[k, 0] < 0:
            ref = -ref
        np.testing.assert_allclose(out[k], ref, atol=1e-14)
        sub = np.empty(3)
        mujoco.mju_subQuat(sub, out[k], quat[k])
        np.testing.assert_allclose(ball.difference(quat[k : k + 1], out[k : k + 1])[0], sub,
                                   atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(ball.difference(quat, out), w * h, atol=1e-12)
    # The identity and a zero step.
    np.testing.assert_allclose(ball.difference(quat, quat), 0.0, atol=1e-15)
    np.testing.assert_allclose(ball.integrate(quat, w, 0.0), quat, atol=1e-15)
