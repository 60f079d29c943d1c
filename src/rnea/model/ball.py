"""Ball (spherical) joints on the kernel's one-degree-of-freedom joints.

A ball joint of link i turns the child frame {i} about the joint centre c (in {i}, m). Its
coordinates are MuJoCo's: the position is a unit quaternion (qw, qx, qy, qz), the rotation
R of the child frame in the parent-side joint frame (which is {i}'s home orientation at c);
the velocity is w, the child's angular velocity relative to its parent in the child frame
(MuJoCo's qvel), rad/s; the acceleration dw = d/dt of those components (qacc), rad/s^2;
its generalised force is the moment about c in the child frame (N m), three components.

The kernel carries a ball as 6 revolute kernel joints about axes through c, all at the
home pose of {i} (M_{k-1,k} = identity between them), the first five massless (virtual
links), the last one link i itself:

    kernel 0, 1, 2   positioning: about x, y, z of {i} at the angles (a, b, g) with
                     R = Rx(a) Ry(b) Rz(g); qd = qdd = 0, so only their transform counts and
                     the product is exact for any decomposition (gimbal lock is harmless)
    kernel 3, 4, 5   velocity: about x, y, z of {i} at angle 0, qd = (w_x, w_y, w_z)

Screw of kernel joint about axis e: A = (e, c x e) in {i}. At zero angle the recursion of
the velocity joints adds the velocity products of three successive rotations (the rate of
the XYZ Euler Jacobian, (w_y w_z, -w_x w_z, w_x w_y)); :func:`kernel_rows` subtracts them from
qdd so that the child's acceleration is exactly that of the ball, and the torques of kernel
joints 3, 4, 5 are then the ball's moments about c in the child frame.

Derivatives. The tangent chart at a ball's quaternion q is q (x) exp(delta) (delta in the
child frame): perturbing the three velocity joints' angles by delta moves the child exactly so
to first order. So, with tau_k(q_k, qd_k, qdd_k) the kernel's inverse dynamics and v3 the
ball's three velocity kernel joints (VELOCITY):

    dtau/ddelta = dtau_k/dq_k[:, v3] + dtau_k/dqd_k[:, v3] Dqd + M_k[:, v3] Dqdd
    dtau/dw     = dtau_k/dqd_k[:, v3] + M_k[:, v3] Dw
    dtau/ddw    = M_k[:, v3]

(then P^T on the left for the coordinates' forces), with ``Dqd, Dqdd, Dw`` of
:func:`chart_derivatives`: the rates of the velocity joints' qd and qdd that keep (w, dw)
fixed when their angles move off 0, and the derivative of the qdd correction in w. The
ball's own three rows of dtau/ddelta take one more term, :func:`chart_moments` of its
kernel torques tau_k[:, v3]: off angle 0 the velocity joints' torques are J^T times the
moments (J the XYZ Euler Jacobian, I + E(delta) to first order, E(delta) = sum_m delta_m
DE[m]), so the moments are J^-T tau_k.
"""

from __future__ import annotations

import numpy as np

#: Kernel joints of one ball joint.
KERNEL_JOINTS = 6
#: The positioning kernel joints' offsets in the ball's 6 (about x, y, z).
POSITIONING = (0, 1, 2)
#: The velocity kernel joints' offsets in the ball's 6 (w_x, w_y, w_z).
VELOCITY = (3, 4, 5)
#: Unit axis of each of the 6 kernel joints, in {i}.
AXES = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]] * 2)
AXES.setflags(write=False)
#: E(theta) = sum_m theta_m DE[m] (3, 3): the first-order part of the XYZ Euler body
#: Jacobian J(theta) = I + E(theta) + O(theta^2) of the velocity joints' angles theta; its
#: columns map their rates to the child's angular velocity, w = J theta_dot.
DE = np.zeros((3, 3, 3))
DE[1, 2, 0] = 1.0
DE[2, 1, 0] = -1.0
DE[2, 0, 1] = 1.0
DE.setflags(write=False)


def screws(center=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The 6 kernel joints' screw axes A (6, 6), (w, v) rows in {i}: rotations about x, y, z
    of {i} through ``center`` (3,) in {i}, m."""
    c = np.asarray(center, dtype=np.float64)
    return np.array([np.concatenate([e, np.cross(c, e)]) for e in AXES])


def _rows(x, width: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 1:
        a = a[None]
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name}: expected (N, {width}), got {np.shape(x)}")
    return a


def normalized(quat) -> np.ndarray:
    """Unit quaternions (N, 4) of ``quat`` (N, 4) (qw, qx, qy, qz); a zero row stays the
    identity's (1, 0, 0, 0) rather than NaN."""
    q = _rows(quat, 4, "quat")
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    out = np.divide(q, norm, out=np.zeros_like(q), where=norm > 0)
    out[norm[:, 0] == 0, 0] = 1.0
    return out


def rotation(quat) -> np.ndarray:
    """R (N, 3, 3) of the quaternions (N, 4) (qw, qx, qy, qz; normalised first): the child
    frame's axes in the parent-side frame, v_parent = R v_child (MuJoCo's mju_quat2Mat)."""
    w, x, y, z = normalized(quat).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def euler_xyz(R) -> np.ndarray:
    """Angles (N, 3) (a, b, g) with R = Rx(a) Ry(b) Rz(g) for rotations R (N, 3, 3).

    a and b put R's third column (R e_z = Rx(a) Ry(b) e_z) in place; g is read off the
    remaining z rotation Ry(b)^T Rx(a)^T R, so the product reproduces R to rounding even at
    gimbal lock (b = +-pi/2, where a alone is ill-determined)."""
    R = np.asarray(R, dtype=np.float64)
    z = R[:, :, 2]
    b = np.arctan2(z[:, 0], np.hypot(z[:, 1], z[:, 2]))
    a = np.arctan2(-z[:, 1], z[:, 2])
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    # The first column of Ry(b)^T Rx(a)^T R: rows 0 and 1 of Ry^T Rx^T times R e_x.
    x = R[:, :, 0]
    m00 = cb * x[:, 0] + sb * sa * x[:, 1] - sb * ca * x[:, 2]
    m10 = ca * x[:, 1] + sa * x[:, 2]
    return np.stack([a, b, np.arctan2(m10, m00)], axis=1)


def velocity_product(w) -> np.ndarray:
    """(N, 3): what the kernel's three zero-angle velocity joints (x, y, z) add to the
    child's angular acceleration at rates w (N, 3): (w_y w_z, -w_x w_z, w_x w_y)."""
    w = _rows(w, 3, "w")
    return np.stack([w[:, 1] * w[:, 2], -w[:, 0] * w[:, 2], w[:, 0] * w[:, 1]], axis=1)


def angles(quat) -> np.ndarray:
    """The positioning joints' angles (..., 3), (a, b, g) with R = Rx(a) Ry(b) Rz(g), of
    quaternions (..., 4) (qw, qx, qy, qz; any norm but 0): :func:`euler_xyz` of
    :func:`rotation`, straight from the quaternions (the two columns of R it reads; cos and
    sin of a and b from R's third column, a unit vector, rather than from the angles).
    Several balls' quaternions at once, (N, B, 4), cost about what one ball's do."""
    quat = np.asarray(quat, dtype=np.float64)
    # Contiguous components: the products vectorise.
    w, x, y, z = np.ascontiguousarray(np.moveaxis(quat, -1, 0))
    xx, yy, zz = x * x, y * y, z * z
    n2 = w * w + xx + yy + zz
    zero = n2 == 0
    if zero.any():
        w = np.where(zero, 1.0, w)
        n2 = np.where(zero, 1.0, n2)
    s = 2.0 / n2  # R = I + s (...) for an unnormalised quaternion
    xz, wy = x * z, w * y
    r02, r12, r22 = s * (xz + wy), s * (y * z - w * x), 1.0 - s * (xx + yy)
    r00, r10, r20 = 1.0 - s * (yy + zz), s * (x * y + w * z), s * (xz - wy)
    h = np.sqrt(r12 * r12 + r22 * r22)  # <= 1: no overflow for hypot to guard
    out = np.empty((*quat.shape[:-1], 3))
    out[..., 0] = np.arctan2(-r12, r22)
    out[..., 1] = np.arctan2(r02, h)
    lock = h == 0.0  # b = +-pi/2 exactly: a is atan2(-0, 0) = 0 or pi, take its cos, sin
    if lock.any():
        safe = np.where(lock, 1.0, h)
        ca = np.where(lock, np.cos(out[..., 0]), r22 / safe)
        sa = np.where(lock, np.sin(out[..., 0]), -r12 / safe)
    else:
        inv = 1.0 / h
        ca, sa = r22 * inv, -r12 * inv
    m00 = h * r00 + r02 * (sa * r10 - ca * r20)
    m10 = ca * r10 + sa * r20
    out[..., 2] = np.arctan2(m10, m00)
    return out


def kernel_rows(quat, w=None, dw=None):
    """The 6 kernel joints' rows of a ball joint's coordinates.

    Args:
        quat: (N, 4) unit quaternions (qw, qx, qy, qz), normalised here.
        w: (N, 3) the child's angular velocity relative to its parent, child frame; None: 0.
        dw: (N, 3) its rate (MuJoCo's qacc of the joint); None: 0.

    Returns:
        (q, qd, qdd), each (N, 6), the kernel joints in the order of the module docstring:
        q = (a, b, g, 0, 0, 0), qd = (0, 0, 0, w), qdd = (0, 0, 0, dw - velocity_product(w)).
    """
    quat = _rows(quat, 4, "quat")
    N = quat.shape[0]
    q = np.zeros((N, 6))
    q[:, :3] = angles(quat)
    qd = np.zeros((N, 6))
    qdd = np.zeros((N, 6))
    if w is not None:
        w = _rows(w, 3, "w")
        qd[:, 3:] = w
        qdd[:, 3] = -w[:, 1] * w[:, 2]
        qdd[:, 4] = w[:, 0] * w[:, 2]
        qdd[:, 5] = -w[:, 0] * w[:, 1]
    if dw is not None:
        qdd[:, 3:] += _rows(dw, 3, "dw")
    return q, qd, qdd


def chart_derivatives(w, dw):
    """Derivatives of the velocity kernel joints' rows in the chart q (x) exp(delta).

    Args:
        w: (N, 3) the ball's velocity (child frame).
        dw: (N, 3) its rate.

    Returns:
        (Dqd, Dqdd, Dw), each (N, 3, 3), row r the velocity joint about axis r:
        Dqd[:, r, m] = d qd_r / d delta_m and Dqdd[:, r, m] = d qdd_r / d delta_m at fixed
        (w, dw), where the velocity joints' angles move to delta; Dw[:, r, m] = d qdd_r / d w_m
        (the velocity product's derivative). See the module docstring for their use.
    """
    w = _rows(w, 3, "w")
    dw = _rows(dw, 3, "dw")
    N = w.shape[0]
    x, y, z = w.T
    ax, ay = dw[:, 0], dw[:, 1]
    zero = np.zeros(N)
    Dqd = np.stack(
        [
            np.stack([zero, zero, -y], -1),
            np.stack([zero, zero, x], -1),
            np.stack([zero, -x, zero], -1),
        ],
        axis=1,
    )
    Dqdd = np.stack(
        [
            np.stack([zero, 2 * x * y, -ay - x * z], -1),
            np.stack([zero, -x * x, ax - y * z], -1),
            np.stack([zero, -ax + y * z, y * y - x * x], -1),
        ],
        axis=1,
    )
    Dw = np.stack(
        [np.stack([zero, -z, -y], -1), np.stack([z, zero, x], -1), np.stack([-y, -x, zero], -1)],
        axis=1,
    )
    return Dqd, Dqdd, Dw


def chart_moments(tau) -> np.ndarray:
    """(N, 3, 3): d(moments)/d delta_m at fixed kernel torques, -(DE[m]^T tau)_r in [:, r, m],
    for the velocity joints' kernel torques ``tau`` (N, 3) (see the module docstring)."""
    tau = _rows(tau, 3, "tau")
    return -np.einsum("mcr,nc->nrm", DE, tau)


def _multiply(p, q) -> np.ndarray:
    """Hamilton products p q of quaternions (N, 4)."""
    pw, px, py, pz = p.T
    qw, qx, qy, qz = q.T
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ],
        axis=1,
    )


def exp(phi) -> np.ndarray:
    """The unit quaternions (N, 4) of rotation vectors phi (N, 3) (angle |phi| about
    phi / |phi|, rad)."""
    phi = _rows(phi, 3, "phi")
    angle = np.linalg.norm(phi, axis=1)
    half = 0.5 * angle
    # sin(half) / angle, with its series below 1e-4 rad (relative error < 1e-17 there).
    small = angle < 1e-4
    safe = np.where(small, 1.0, angle)
    k = np.where(small, 0.5 - angle * angle / 48.0, np.sin(half) / safe)
    return np.concatenate([np.cos(half)[:, None], k[:, None] * phi], axis=1)


def integrate(quat, w, h) -> np.ndarray:
    """quat (x) exp(h w), renormalised: (N, 4). quat (N, 4); w (N, 3) in the child frame
    (rad/s); h a step (s), scalar or (N,). MuJoCo's mju_quatIntegrate."""
    quat = _rows(quat, 4, "quat")
    w = _rows(w, 3, "w")
    h = np.asarray(h, dtype=np.float64).reshape(-1, 1) if np.ndim(h) else float(h)
    return normalized(_multiply(quat, exp(h * w)))


def difference(q1, q2) -> np.ndarray:
    """The rotation vector phi (N, 3) (child frame, rad) with q2 = q1 (x) exp(phi), the
    shorter way round (|phi| <= pi): MuJoCo's mju_subQuat(q2, q1)."""
    q1 = normalized(q1)
    q2 = normalized(q2)
    conj = q1 * np.array([1.0, -1.0, -1.0, -1.0])
    d = _multiply(conj, q2)
    d = np.where(d[:, :1] < 0, -d, d)
    s = np.linalg.norm(d[:, 1:], axis=1)
    angle = 2.0 * np.arctan2(s, d[:, 0])
    small = s < 1e-12
    k = np.where(small, 2.0, angle / np.where(small, 1.0, s))
    return k[:, None] * d[:, 1:]
