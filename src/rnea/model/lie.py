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
