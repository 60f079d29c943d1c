"""The spatial algebra of the kernel: the operators of Modern Robotics (Lynch and Park, ch. 3,
8) and spatial_v2 (Featherstone's ``crm``, ``crf``, ``jcalc``), on numpy arrays.

Conventions (those of :mod:`rnea.kernel.reference`): a twist is V = (w, v), angular first,
a wrench F = (m, f), moment first, both (..., 6); a transform T_ab ({b} in {a}) is kept as
the 12 numbers of its top rows [R | p], row-major, (..., 12): R_rc = T[..., 4 r + c], p_r =
T[..., 4 r + 3]; a spatial inertia G (6, 6) acts on twists in its own frame (rotational
block first). Lengths in m, angles in rad, twists in rad/s and m/s (or their rates), wrenches
in N m and N.

Every operator works row by row on the leading axes ("...", N rows or none) and is written
component by component with + - * only, so that it serves numpy floats and object arrays
alike (:mod:`rnea.explain.symbolic` runs the same passes on polynomials). The ones that act
on a vector take a constant operand (a joint screw A (6,), an inertia G (6, 6)) or one per
row.

    adjoint(T, V)                   Ad_T V = (R w, p x R w + R v)
    adjoint_transpose(T, F)         Ad_T^T F = (R^T (m - p x f), R^T f)
    adjoint_inverse_transpose(T, F) Ad_{T^-1}^T F = (R m + p x R f, R f)
    ad(V, W)                        ad_V W = [V, W] = (w x w', w x v' + v x w')   (crm)
    ad_transpose(V, F)              ad_V^T F = -(w x m + v x f, w x f)            (-crf)
    inertia_times(G, V, com)        G V; ``com``: G = diag(I, m 1), the short products
    compose(Ta, Tb)                 Ta Tb
    joint_transform(C, s, c, q)     T_{i,lambda(i)} = C0 + sin C1 + cos C2 + q C3
    sincos(x)                       (sin x, cos x), the compiled core's polynomials
    exp6(V)                         exp([V]) (4, 4): :func:`rnea.model.lie.exp_se3`

and their matrices for the CRBA, the ABA, the derivatives and the regressor (:func:`skew`,
:func:`adjoint_matrix`, :func:`ad_matrix`, with :func:`matmul` and :func:`matvec`, whose sums
run left to right row by row).
"""

from __future__ import annotations

from math import cos, isfinite, sin

import numpy as np

from ..model.lie import exp_se3 as exp6


def _vec(*parts):
    """The components (each (...,)) as one array (..., k)."""
    return np.stack(np.broadcast_arrays(*parts), axis=-1)


def cross(a, b):
    """a x b for 3-vectors (..., 3)."""
    return _vec(
        a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
        a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
        a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
    )


def rotate(T, x):
    """R x for the rotation of T (..., 12) and 3-vectors x (..., 3)."""
    return _vec(
        *(
            T[..., 4 * r] * x[..., 0]
            + T[..., 4 * r + 1] * x[..., 1]
            + T[..., 4 * r + 2] * x[..., 2]
            for r in range(3)
        )
    )


def rotate_back(T, x):
    """R^T x for the rotation of T (..., 12) and 3-vectors x (..., 3)."""
    return _vec(
        *(
            T[..., c] * x[..., 0] + T[..., 4 + c] * x[..., 1] + T[..., 8 + c] * x[..., 2]
            for c in range(3)
        )
    )


def translation(T):
    """p (..., 3) of T (..., 12)."""
    return _vec(T[..., 3], T[..., 7], T[..., 11])


def adjoint(T, V):
    """Ad_T V (..., 6): the twist V = (w, v) in {b} expressed in {a}, T = T_ab:
    (R w, p x R w + R v)."""
    Rw = rotate(T, V[..., :3])
    return np.concatenate([Rw, cross(translation(T), Rw) + rotate(T, V[..., 3:])], axis=-1)


def adjoint_transpose(T, F):
    """Ad_T^T F (..., 6): the wrench F = (m, f) in {a} expressed in {b}, T = T_ab:
    (R^T (m - p x f), R^T f)."""
    f = F[..., 3:]
    return np.concatenate(
        [rotate_back(T, F[..., :3] - cross(translation(T), f)), rotate_back(T, f)], axis=-1
    )


def adjoint_inverse_transpose(T, F):
    """Ad_{T^-1}^T F (..., 6): the wrench F = (m, f) in {b} expressed in {a}, T = T_ab:
    (R m + p x R f, R f)."""
    Rf = rotate(T, F[..., 3:])
    return np.concatenate([rotate(T, F[..., :3]) + cross(translation(T), Rf), Rf], axis=-1)


def ad(V, W):
    """ad_V W = [V, W] (..., 6), the Lie bracket of twists: (w x w', w x v' + v x w')
    (spatial_v2's crm(V) W)."""
    w = V[..., :3]
    return np.concatenate(
        [cross(w, W[..., :3]), cross(w, W[..., 3:]) + cross(V[..., 3:], W[..., :3])], axis=-1
    )


def ad_transpose(V, F):
    """ad_V^T F (..., 6) for a twist V and a wrench F = (m, f): -(w x m + v x f, w x f)
    (spatial_v2's crf(V) F is its negative)."""
    w = V[..., :3]
    return -np.concatenate(
        [cross(w, F[..., :3]) + cross(V[..., 3:], F[..., 3:]), cross(w, F[..., 3:])], axis=-1
    )


def is_com_inertia(G) -> bool:
    """G (6, 6) = diag(I, m 1) exactly, the inertia of a frame at the centre of mass (the
    short products of :func:`inertia_times` then give the same G V)."""
    G = np.asarray(G)
    m = G[3, 3]
    off = [G[a, 3 + b] for a in range(3) for b in range(3)]
    off += [G[3 + a, b] for a in range(3) for b in range(3)]
    off += [G[3 + a, 3 + b] for a in range(3) for b in range(3) if a != b]
    return bool(G[4, 4] == m and G[5, 5] == m and all(x == 0 for x in off))


def inertia_times(G, V, com=False):
    """G V (..., 6) for a spatial inertia G (6, 6) and twists V (..., 6); ``com``: G =
    diag(I, m 1) (:func:`is_com_inertia`), whose zero blocks are skipped (I w, m v)."""
    if com:
        return _vec(
            *(G[a, 0] * V[..., 0] + G[a, 1] * V[..., 1] + G[a, 2] * V[..., 2] for a in range(3)),
            *(G[3, 3] * V[..., b] for b in range(3, 6)),
        )
    return _vec(*(dot(G[a], V) for a in range(6)))


def dot(a, b):
    """a . b (...,) of 6-vectors (or one of them constant, (6,)), summed left to right
    (tau_i = F_i^T A_i)."""
    s = a[..., 0] * b[..., 0]
    for e in range(1, 6):
        s = s + a[..., e] * b[..., e]
    return s


def matmul(A, B):
    """A B (..., a, c) for matrices A (..., a, b) and B (..., b, c), the inner sums taken left
    to right element by element (no BLAS), so that a row's result does not depend on the rows
    around it."""
    out = A[..., :, 0, None] * B[..., None, 0, :]
    for b in range(1, A.shape[-1]):
        out = out + A[..., :, b, None] * B[..., None, b, :]
    return out


def matvec(M, x):
    """M x (..., a) for matrices M (..., a, b) and vectors x (..., b), summed as :func:`matmul`."""
    out = M[..., :, 0] * x[..., 0, None]
    for b in range(1, M.shape[-1]):
        out = out + M[..., :, b] * x[..., b, None]
    return out


def transpose(M):
    """M^T (..., b, a) of matrices M (..., a, b)."""
    return np.swapaxes(M, -1, -2)


def compose(Ta, Tb):
    """Ta Tb (..., 12): (R_a R_b, R_a p_b + p_a)."""
    out = []
    for r in range(3):
        for c in range(4):
            x = (
                Ta[..., 4 * r] * Tb[..., c]
                + Ta[..., 4 * r + 1] * Tb[..., 4 + c]
                + Ta[..., 4 * r + 2] * Tb[..., 8 + c]
            )
            out.append(x + Ta[..., 4 * r + 3] if c == 3 else x)
    return _vec(*out)


def joint_transform(C, s, c, q):
    """T_{i,lambda(i)} = exp(-[A_i] q_i) M_{lambda(i),i}^-1 (..., 12) as the kernel keeps it:
    C[0] + sin(k q) C[1] + cos(k q) C[2] + q C[3], C (4, 12) a joint's constants
    (:attr:`rnea.model.Model.kernel_constants`, from :func:`rnea.model.lie.exp_twist_coefficients`),
    s, c, q (...,)."""
    s, c, q = (np.asarray(x)[..., None] for x in (s, c, q))
    return C[0] + s * C[1] + c * C[2] + q * C[3]


def quaternion_rotation(qw, qx, qy, qz):
    """R (9 components, row-major) of the unit quaternion (qw, qx, qy, qz) (each (...,) or
    a scalar)."""
    return (
        1.0 - 2.0 * (qy * qy + qz * qz),
        2.0 * (qx * qy - qz * qw),
        2.0 * (qx * qz + qy * qw),
        2.0 * (qx * qy + qz * qw),
        1.0 - 2.0 * (qx * qx + qz * qz),
        2.0 * (qy * qz - qx * qw),
        2.0 * (qx * qz - qy * qw),
        2.0 * (qy * qz + qx * qw),
        1.0 - 2.0 * (qx * qx + qy * qy),
    )


def base_transform(pose):
    """T_bs (..., 12), the inverse of T_sb, of poses (..., 7) (x, y, z, qw, qx, qy, qz) of {b}
    in {s}, the quaternion normalised."""
    x, y, z = pose[..., 0], pose[..., 1], pose[..., 2]
    qw, qx, qy, qz = pose[..., 3], pose[..., 4], pose[..., 5], pose[..., 6]
    d = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    R = quaternion_rotation(qw / d, qx / d, qy / d, qz / d)
    # T_bs = [R^T | -R^T p]
    T = [
        R[0], R[3], R[6], -(R[0] * x + R[3] * y + R[6] * z),
        R[1], R[4], R[7], -(R[1] * x + R[4] * y + R[7] * z),
        R[2], R[5], R[8], -(R[2] * x + R[5] * y + R[8] * z),
    ]  # fmt: skip
    return _vec(*T)


# sin and cos by Cody-Waite reduction by pi/2 in three parts and fdlibm's polynomials on
# [-pi/4, pi/4]: straight-line arithmetic that vectorises. Within 2 ulp for |x| <=
# SINCOS_LIMIT; beyond it, and for inf and NaN, libm's. The core's sincos.hpp does the same
# operations in the same order, so the two agree to the bit.
SINCOS_LIMIT = 1e5
_PIO2_1 = 1.57079632673412561417e00  # pi/2 = _PIO2_1 + _PIO2_2 + _PIO2_2T
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_INVPIO2 = 6.36619772367581382433e-01
_S = (
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
)
_C = (
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
)


def _horner(z, coefficients):
    p = coefficients[-1]
    for a in coefficients[-2::-1]:
        p = a + z * p
    return p


def sincos(x):
    """(sin x, cos x), each shaped as x (float64, any shape): the compiled core's sin and
    cos (within 2 ulp of the exact values for |x| <= SINCOS_LIMIT, libm's beyond)."""
    x = np.asarray(x, dtype=np.float64)
    big = ~(np.abs(x) <= SINCOS_LIMIT)
    xs = np.where(big, 0.0, x)
    n = np.floor(xs * _INVPIO2 + 0.5)
    r = xs - n * _PIO2_1
    w = n * _PIO2_2
    y = r - w
    y = y - (n * _PIO2_2T - ((r - y) - w))
    z = y * y
    sp = y + y * z * _horner(z, _S)
    cp = 1.0 - 0.5 * z + z * z * _horner(z, _C)
    quadrant = n.astype(np.int64) & 3
    odd = (quadrant & 1).astype(bool)
    s = np.where(odd, cp, sp)
    c = np.where(odd, sp, cp)
    s = np.where(quadrant & 2, -s, s)
    c = np.where((quadrant + 1) & 2, -c, c)
    if big.any():
        s, c = np.array(s), np.array(c)
        for i in zip(*np.nonzero(big)) if x.ndim else [()]:
            v = float(x[i])
            # libm's sin and cos (numpy's own differ in the last bit); NaN for inf and NaN.
            s[i], c[i] = (sin(v), cos(v)) if isfinite(v) else (np.nan, np.nan)
    return s, c


def skew(w):
    """[w] (..., 3, 3) of 3-vectors w (..., 3): [w] x = w x x."""
    w = np.asarray(w, dtype=np.float64)
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    return out


def adjoint_matrix(T):
    """Ad_T (..., 6, 6) = [[R, 0], [[p] R, R]] for T (..., 12)."""
    T = np.asarray(T, dtype=np.float64)
    M = T.reshape(*T.shape[:-1], 3, 4)
    R, p = M[..., :3], M[..., 3]
    out = np.zeros((*T.shape[:-1], 6, 6))
    out[..., :3, :3] = out[..., 3:, 3:] = R
    out[..., 3:, :3] = matmul(skew(p), R)
    return out


def ad_matrix(V):
    """ad_V (..., 6, 6) = [[[w], 0], [[v], [w]]] for twists V (..., 6)."""
    V = np.asarray(V, dtype=np.float64)
    out = np.zeros((*V.shape[:-1], 6, 6))
    out[..., :3, :3] = out[..., 3:, 3:] = skew(V[..., :3])
    out[..., 3:, :3] = skew(V[..., 3:])
    return out


__all__ = [
    "SINCOS_LIMIT",
    "ad",
    "ad_matrix",
    "ad_transpose",
    "adjoint",
    "adjoint_inverse_transpose",
    "adjoint_matrix",
    "adjoint_transpose",
    "base_transform",
    "compose",
    "cross",
    "dot",
    "exp6",
    "inertia_times",
    "is_com_inertia",
    "joint_transform",
    "matmul",
    "matvec",
    "quaternion_rotation",
    "rotate",
    "rotate_back",
    "sincos",
    "skew",
    "translation",
    "transpose",
]
