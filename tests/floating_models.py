"""Floating-base robots for tests/test_floating.py: Pinocchio free-flyer models (the URDFs
of example-robot-data) and MuJoCo free-root models read into our description, and the
maps between their coordinates and ours.

Ours: pose (x, y, z, qw, qx, qy, qz), twist (w, v) in {b}, residual (m, f) in {b}.
Pinocchio's free-flyer: q = (x, y, z, qx, qy, qz, qw), v = (v, w) in {b}, tau[:6] = (f, m).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import rnea
from rnea import lie

def _robots() -> Path:
    """example-robot-data's robots directory (a cmeel wheel: not importable)."""
    import site
    import sys

    for d in list(sys.path) + site.getsitepackages():
        path = Path(d) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if path.is_dir():
            return path
    return Path("/nonexistent")


ROBOTS = _robots()


#: Pinocchio's base velocity (v, w) index for each of ours (w, v), then the joints.
def perm(n: int) -> np.ndarray:
    return np.r_[3, 4, 5, 0, 1, 2, 6:6 + n]


def find_urdf(*parts) -> Path | None:
    path = ROBOTS.joinpath(*parts)
    return path if path.exists() else None


def _trans(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def from_pinocchio(pm, name="robot") -> rnea.Model:
    """Our floating model of a Pinocchio model whose joint 1 is a free-flyer and whose other
    joints are revolute or prismatic (one dof each), walked in Pinocchio's order (parents
    first): link i is Pinocchio's joint i + 2, its frame {i} at the body's centre of mass with
    the joint frame's axes; the base's G is its inertia in the root joint's frame."""
    import pinocchio as pin

    assert pm.joints[1].shortname() == "JointModelFreeFlyer"
    data = pm.createData()
    q0 = pin.neutral(pm)
    pin.forwardKinematics(pm, data, q0)
    links = []
    for j in range(2, pm.njoints):
        jm = pm.joints[j]
        assert jm.nq == 1 and jm.nv == 1, jm.shortname()
        S = np.asarray(data.joints[j].S).reshape(6)  # (v, w) in the joint frame
        screw_j = np.r_[S[3:], S[:3]]
        I = pm.inertias[j]
        c = np.array(I.lever)
        M = data.oMi[j].homogeneous @ _trans(c)
        A = lie.adjoint(_trans(-c)) @ screw_j
        G = lie.spatial_inertia(I.mass, np.array(I.inertia))
        par = pm.parents[j]
        links.append({"name": pm.names[j] + "_body", "joint": pm.names[j], "M": M.tolist(),
                      "A": A.tolist(), "G": G.tolist(),
                      "parent": "base" if par == 1 else pm.names[par] + "_body"})
    Ib = pm.inertias[1]
    Gc = lie.spatial_inertia(Ib.mass, np.array(Ib.inertia))
    Ad = lie.adjoint(_trans(-np.array(Ib.lever)))
    return rnea.from_dict({"name": name, "gravity": np.array(pm.gravity.linear).tolist(),
                           "base": "floating",
                           "base_link": {"name": "root", "G": (Ad.T @ Gc @ Ad).tolist()},
                           "links": links})


def to_pin_q(pose, q):
    """Pinocchio's q of our (pose (7,), q (n,))."""
    return np.r_[pose[:3], pose[4:7], pose[3], q]


def to_pin_v(twist, qd):
    return np.r_[twist[3:], twist[:3], qd]


def from_pin_tau(tau):
    """Ours (m, f, tau) of Pinocchio's (f, m, tau)."""
    return np.r_[tau[3:6], tau[:3], tau[6:]]


def random_pose(rng, N, spread=1.0):
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    return np.concatenate([rng.uniform(-spread, spread, (N, 3)), quat], axis=1)
