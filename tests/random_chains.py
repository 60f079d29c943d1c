"""Random serial chains for property tests, and independent kinematics to check them against.

A chain is drawn from a numpy Generator, so a hypothesis strategy only has to choose the
number of joints, their kinds and a seed (all three shrink well). Everything here is plain
numpy/scipy and does not call rnea's kernel: forward kinematics and Jacobians come from the
product of exponentials with ``scipy.linalg.expm``, so that comparing with rnea is a check.

Shapes and frames follow rnea.Model: M (n, 4, 4) home poses of the link frames {i} (at the
centres of mass) in {0}, A (n, 6) screws (w, v) in {i}, S (n, 6) the same screws in {0},
G (n, 6, 6) spatial inertias diag(I, m 1) in {i}, M_tip (4, 4), gravity (3,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import rnea
from rnea.model import lie

KINDS = ("revolute", "prismatic", "helical")


@dataclass
class Chain:
    M: np.ndarray
    A: np.ndarray
    S: np.ndarray
    G: np.ndarray
    M_tip: np.ndarray
    gravity: np.ndarray
    kinds: tuple

    @property
    def n(self) -> int:
        return self.M.shape[0]

    def model(self) -> rnea.Model:
        return rnea.Model(
            M=self.M, A=self.A, G=self.G, M_tip=self.M_tip, gravity=self.gravity, name="random"
        )

    def to_dict(self, screws: str = "S") -> dict:
        """A YAML description: screws as S (in {0}) or A (in {i}); G as a 6x6 list."""
        links = []
        for i in range(self.n):
            link = {"M": self.M[i].tolist(), "G": self.G[i].tolist()}
            link[screws] = (self.S if screws == "S" else self.A)[i].tolist()
            links.append(link)
        return {
            "name": "random",
            "gravity": self.gravity.tolist(),
            "links": links,
            "tip": {"M": self.M_tip.tolist()},
        }


def random_se3(rng, scale: float = 1.0) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def random_screw(rng, kind: str) -> np.ndarray:
    """A screw (w, v) in {0}, deliberately not of unit length."""
    u = rng.standard_normal(3)
    u /= np.linalg.norm(u)
    size = rng.uniform(0.4, 2.5)
    if kind == "prismatic":
        return np.concatenate([np.zeros(3), size * u])
    w = size * u
    point = rng.uniform(-1.0, 1.0, 3)  # a point on the axis
    v = -np.cross(w, point)
    if kind == "helical":
        v = v + rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.5) * w  # pitch h: v += h w
    return np.concatenate([w, v])


def random_inertia(rng) -> np.ndarray:
    """G = diag(R I R^T, m 1): a solid box of random size and density, randomly rotated.

    A box's principal moments always satisfy the triangle inequality, so G is physical.
    """
    m = rng.uniform(0.2, 4.0)
    a, b, c = rng.uniform(0.05, 0.6, 3)
    I = m / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    R = Rotation.random(random_state=rng).as_matrix()
    return lie.spatial_inertia(m, R @ I @ R.T)


def random_chain(seed: int, n: int, kinds=None) -> Chain:
    rng = np.random.default_rng(seed)
    kinds = tuple(kinds or rng.choice(KINDS, n))
    M = np.empty((n, 4, 4))
    S = np.empty((n, 6))
    A = np.empty((n, 6))
    G = np.empty((n, 6, 6))
    for i in range(n):
        M[i] = random_se3(rng)
        S[i] = random_screw(rng, kinds[i])
        A[i] = lie.adjoint(lie.inv_se3(M[i])) @ S[i]
        G[i] = random_inertia(rng)
    M_tip = random_se3(rng)
    g = rng.standard_normal(3)
    gravity = rng.uniform(1.0, 12.0) * g / np.linalg.norm(g)
    return Chain(M, A, S, G, M_tip, gravity, kinds)


@st.composite
def chains(draw, min_joints: int = 1, max_joints: int = 7) -> Chain:
    n = draw(st.integers(min_joints, max_joints))
    kinds = draw(st.lists(st.sampled_from(KINDS), min_size=n, max_size=n))
    seed = draw(st.integers(0, 2**32 - 1))
    return random_chain(seed, n, kinds)


def joint_values(seed: int, n: int, rows: int | None = None, scale: float = 1.5):
    """Random (q, qd, qdd): each (n,) or (rows, n)."""
    rng = np.random.default_rng(seed)
    shape = (n,) if rows is None else (rows, n)
    return tuple(rng.uniform(-scale, scale, shape) for _ in range(3))


# ---------------------------------------------------------------------------------------
# Independent kinematics: product of exponentials in {0}


def se3_matrix(V) -> np.ndarray:
    """[V] (4x4) for a twist V = (w, v)."""
    out = np.zeros((4, 4))
    out[:3, :3] = lie.skew(V[:3])
    out[:3, 3] = V[3:]
    return out


def link_poses(chain: Chain, q) -> np.ndarray:
    """T_{0,i}(q) (n, 4, 4) = e^[S1]q1 ... e^[Si]qi M_i."""
    out = np.empty((chain.n, 4, 4))
    P = np.eye(4)
    for i in range(chain.n):
        P = P @ expm(se3_matrix(chain.S[i]) * q[i])
        out[i] = P @ chain.M[i]
    return out


def tip_pose(chain: Chain, q) -> np.ndarray:
    P = np.eye(4)
    for i in range(chain.n):
        P = P @ expm(se3_matrix(chain.S[i]) * q[i])
    return P @ chain.M_tip


def body_jacobian_tip(chain: Chain, q) -> np.ndarray:
    """J_b (6, n) at {n+1}: column i = Ad_{(e^[S_i+1]q_i+1 ... e^[Sn]qn M_tip)^-1} S_i."""
    n = chain.n
    J = np.empty((6, n))
    tail = chain.M_tip.copy()
    for i in range(n - 1, -1, -1):
        J[:, i] = lie.adjoint(lie.inv_se3(tail)) @ chain.S[i]
        tail = expm(se3_matrix(chain.S[i]) * q[i]) @ tail
    return J


def potential_energy(chain: Chain, q) -> float:
    """P(q) = -sum_i m_i g . p_i, with p_i the centre of mass of link i (origin of {i})."""
    T = link_poses(chain, q)
    masses = chain.G[:, 3, 3]
    return float(-sum(m * chain.gravity @ T[i, :3, 3] for i, m in enumerate(masses)))
