"""SE(3) and se(3) helpers in numpy, for building models and for tests.

These run at load time (or in tests), never per trajectory row: the per-row work lives in
:mod:`rnea.kernel`. Twists are (w, v), wrenches (m, f); a transform ``T`` is a 4x4 matrix.
"""

from __future__ import annotations

import numpy as np


def skew(w) -> np.ndarray:
    """[w]: the 3x3 matrix with [w] x = w x x."""
    w0, w1, w2 = w
    return np.array([[0.0, -w2, w1], [w2, 0.0, -w0], [-w1, w0, 0.0]])


def inv_se3(T) -> np.ndarray:
    """T^-1 for T in SE(3), using R^T rather than a general inverse."""
    T = np.asarray(T, dtype=float)
    R, p = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ p
    return out


def adjoint(T) -> np.ndarray:
    """Ad_T (6x6), mapping a twist (w, v) in the frame of T's columns to the frame of its rows."""
    T = np.asarray(T, dtype=float)
    R, p = T[:3, :3], T[:3, 3]
    Ad = np.zeros((6, 6))
    Ad[:3, :3] = R
    Ad[3:, 3:] = R
    Ad[3:, :3] = skew(p) @ R
    return Ad


def ad(V) -> np.ndarray:
    """ad_V (6x6): ad_V W = [V, W], the Lie bracket of twists."""
    V = np.asarray(V, dtype=float)
    out = np.zeros((6, 6))
    out[:3, :3] = skew(V[:3])
    out[3:, 3:] = skew(V[:3])
    out[3:, :3] = skew(V[3:])
    return out


def exp_twist_coefficients(A) -> tuple[float, np.ndarray]:
    """exp(-[A] q) as an affine function of (1, sin kq, cos kq, q).

    Returns ``(k, E)`` with ``E`` of shape (4, 3, 4) such that the top three rows of
    exp(-[A] q) equal ``E[0] + sin(k q) E[1] + cos(k q) E[2] + q E[3]``. ``A`` need not be a
    unit screw: k = |w| (0 for a prismatic joint, where the sine and cosine terms vanish).
    """
    A = np.asarray(A, dtype=float)
    w, v = A[:3], A[3:]
    E = np.zeros((4, 3, 4))
    k = float(np.linalg.norm(w))
    if k == 0.0:
        E[0, :, :3] = np.eye(3)
        E[3, :, 3] = -v
        return 0.0, E
    # Rodrigues for the unit screw (w/k, v/k) at angle -k q, split by the functions of q.
    W = skew(w / k)
    W2 = W @ W
    vh = v / k
    E[0, :, :3] = np.eye(3) + W2
    E[1, :, :3] = -W
    E[2, :, :3] = -W2
    E[0, :, 3] = W @ vh
    E[1, :, 3] = W2 @ vh
    E[2, :, 3] = -W @ vh
    E[3, :, 3] = -k * (np.eye(3) + W2) @ vh
    return k, E


def exp_twist(A, q: float) -> np.ndarray:
    """exp([A] q) (4x4) by the same Rodrigues formula (a reference for tests and explain)."""
    k, E = exp_twist_coefficients(-np.asarray(A, dtype=float))
    T = np.eye(4)
    T[:3] = E[0] + np.sin(k * q) * E[1] + np.cos(k * q) * E[2] + q * E[3]
    return T


def spatial_inertia(mass: float, inertia) -> np.ndarray:
    """G = diag(I, m 1) for a frame at the centre of mass (rotational block first)."""
    G = np.zeros((6, 6))
    G[:3, :3] = inertia
    G[3:, 3:] = mass * np.eye(3)
    return G


# ---------------------------------------------------------------------------------------
# Batched exp and log on SE(3), for the base pose of a floating-base trajectory (rnea derive)

#: Below this angle (rad) the coefficients are Taylor series to theta^6: the closed forms
#: cancel (theta - sin theta, 1 - cos theta) and the series' next term is below 1e-16 there.
SERIES_BELOW = 0.1


def _vee(S) -> np.ndarray:
    """(..., 3) of skew-symmetric (..., 3, 3)."""
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


def _hat(w) -> np.ndarray:
    """[w] (..., 3, 3) of (..., 3)."""
    w = np.asarray(w, dtype=float)
    z = np.zeros(w.shape[:-1])
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    return np.stack(
        [np.stack([z, -w2, w1], -1), np.stack([w2, z, -w0], -1), np.stack([-w1, w0, z], -1)],
        axis=-2,
    )


def quaternion_matrices(quat) -> np.ndarray:
    """R (N, 3, 3) of unit quaternions (N, 4) in the order (qw, qx, qy, qz), normalised."""
    quat = np.asarray(quat, dtype=np.float64)
    w, x, y, z = np.moveaxis(quat / np.linalg.norm(quat, axis=-1, keepdims=True), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=-2,
    )


def pose_matrices(pose) -> np.ndarray:
    """T_sb (N, 4, 4) of poses (N, 7): x, y, z (m), qw, qx, qy, qz."""
    pose = np.asarray(pose, dtype=np.float64)
    T = np.zeros((*pose.shape[:-1], 4, 4))
    T[..., :3, :3] = quaternion_matrices(pose[..., 3:])
    T[..., :3, 3] = pose[..., :3]
    T[..., 3, 3] = 1.0
    return T


def matrix_quaternions(R) -> np.ndarray:
    """Unit quaternions (N, 4) (qw, qx, qy, qz), qw >= 0, of rotation matrices (N, 3, 3)."""
    R = np.asarray(R, dtype=np.float64)
    # Shepperd: the largest of the four squared components is computed first (no cancellation).
    d = np.stack(
        [R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2], R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]], -1
    )
    tr = d[..., 0]
    sq = np.stack(
        [1 + tr, 1 + 2 * d[..., 1] - tr, 1 + 2 * d[..., 2] - tr, 1 + 2 * d[..., 3] - tr], -1
    )
    best = np.argmax(sq, axis=-1)
    s = np.sqrt(np.maximum(np.take_along_axis(sq, best[..., None], -1)[..., 0], 1e-300))
    a = {  # each component times 4 q_best, from the off-diagonal entries
        "wx": R[..., 2, 1] - R[..., 1, 2],
        "wy": R[..., 0, 2] - R[..., 2, 0],
        "wz": R[..., 1, 0] - R[..., 0, 1],
        "xy": R[..., 0, 1] + R[..., 1, 0],
        "xz": R[..., 0, 2] + R[..., 2, 0],
        "yz": R[..., 1, 2] + R[..., 2, 1],
    }
    rows = [
        np.stack([s * s, a["wx"], a["wy"], a["wz"]], -1),
        np.stack([a["wx"], s * s, a["xy"], a["xz"]], -1),
        np.stack([a["wy"], a["xy"], s * s, a["yz"]], -1),
        np.stack([a["wz"], a["xz"], a["yz"], s * s], -1),
    ]
    q = np.choose(best[..., None], rows) / (2.0 * s[..., None])
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def exp_se3(V) -> np.ndarray:
    """exp([V]) (..., 4, 4) of twists V (..., 6) = (w, v) (closed forms, series near 0)."""
    V = np.asarray(V, dtype=np.float64)
    w, v = V[..., :3], V[..., 3:]
    th2 = (w * w).sum(-1)
    th = np.sqrt(th2)
    small = th < SERIES_BELOW
    ts = np.where(small, 1.0, th)
    t4, t6 = th2 * th2, th2 * th2 * th2
    A = np.where(small, 1 - th2 / 6 + t4 / 120 - t6 / 5040, np.sin(ts) / ts)
    B = np.where(small, 0.5 - th2 / 24 + t4 / 720 - t6 / 40320, (1 - np.cos(ts)) / ts**2)
    C = np.where(small, 1 / 6 - th2 / 120 + t4 / 5040 - t6 / 362880, (ts - np.sin(ts)) / ts**3)
    W = _hat(w)
    W2 = W @ W
    eye = np.eye(3)
    T = np.zeros((*V.shape[:-1], 4, 4))
    T[..., :3, :3] = eye + A[..., None, None] * W + B[..., None, None] * W2
    Vm = eye + B[..., None, None] * W + C[..., None, None] * W2
    T[..., :3, 3] = (Vm @ v[..., None])[..., 0]
    T[..., 3, 3] = 1.0
    return T


def log_so3(R) -> np.ndarray:
    """w (..., 3) with exp([w]) = R, |w| <= pi, for rotation matrices (..., 3, 3)."""
    R = np.asarray(R, dtype=np.float64)
    s = _vee(R - np.swapaxes(R, -1, -2)) / 2.0  # sin(th) u
    c = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0  # cos(th)
    sn = np.linalg.norm(s, axis=-1)
    th = np.arctan2(sn, c)
    small = th < SERIES_BELOW
    f = np.where(
        small, 1 + th**2 / 6 + 7 * th**4 / 360 + 31 * th**6 / 15120, th / np.where(small, 1.0, sn)
    )
    w = f[..., None] * s
    near_pi = c < -0.99  # sin(th) loses the axis there: take it from R + R^T
    if np.any(near_pi):
        Rn = R[near_pi]
        S = (Rn + np.swapaxes(Rn, -1, -2)) / 2.0 - c[near_pi][..., None, None] * np.eye(3)
        # S = (1 - cos th) u u^T: the largest column gives u up to its sign.
        j = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)
        u = np.take_along_axis(S, j[:, None, None], axis=-1)[..., 0]
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        sign = np.where((u * s[near_pi]).sum(-1) < 0, -1.0, 1.0)
        w[near_pi] = (sign * th[near_pi])[:, None] * u
    return w


def log_se3(T) -> np.ndarray:
    """V (..., 6) = (w, v) with exp([V]) = T, |w| <= pi, for transforms (..., 4, 4)."""
    T = np.asarray(T, dtype=np.float64)
    w = log_so3(T[..., :3, :3])
    th2 = (w * w).sum(-1)
    th = np.sqrt(th2)
    small = th < SERIES_BELOW
    ts = np.where(small, 1.0, th)
    # V^-1 = I - [w]/2 + D [w]^2, D = (1 - th sin th / (2 (1 - cos th))) / th^2
    D = np.where(
        small,
        1 / 12 + th2 / 720 + th2 * th2 / 30240 + th2**3 / 1209600,
        (1 - ts * np.sin(ts) / (2 * (1 - np.cos(ts)))) / ts**2,
    )
    W = _hat(w)
    Vinv = np.eye(3) - W / 2 + D[..., None, None] * (W @ W)
    v = (Vinv @ T[..., :3, 3][..., None])[..., 0]
    return np.concatenate([w, v], axis=-1)


def inv_se3_batch(T) -> np.ndarray:
    """T^-1 (..., 4, 4) of transforms (..., 4, 4)."""
    T = np.asarray(T, dtype=np.float64)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -(Rt @ T[..., :3, 3][..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out
