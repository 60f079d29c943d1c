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
from rnea.model import lie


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
    return np.r_[3, 4, 5, 0, 1, 2, 6 : 6 + n]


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
        assert jm.nq == 1, jm.shortname()
        assert jm.nv == 1, jm.shortname()
        S = np.asarray(data.joints[j].S).reshape(6)  # (v, w) in the joint frame
        screw_j = np.r_[S[3:], S[:3]]
        I = pm.inertias[j]
        c = np.array(I.lever)
        M = data.oMi[j].homogeneous @ _trans(c)
        A = lie.adjoint(_trans(-c)) @ screw_j
        G = lie.spatial_inertia(I.mass, np.array(I.inertia))
        par = pm.parents[j]
        links.append(
            {
                "name": pm.names[j] + "_body",
                "joint": pm.names[j],
                "M": M.tolist(),
                "A": A.tolist(),
                "G": G.tolist(),
                "parent": "base" if par == 1 else pm.names[par] + "_body",
            }
        )
    Ib = pm.inertias[1]
    Gc = lie.spatial_inertia(Ib.mass, np.array(Ib.inertia))
    Ad = lie.adjoint(_trans(-np.array(Ib.lever)))
    return rnea.from_dict(
        {
            "name": name,
            "gravity": np.array(pm.gravity.linear).tolist(),
            "base": "floating",
            "base_link": {"name": "root", "G": (Ad.T @ Gc @ Ad).tolist()},
            "links": links,
        }
    )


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


# ---------------------------------------------------------------------------------------
# Random floating trees: tests/tree_models.py's trees on a free base


def random_base(seed: int):
    """(mass, com (3,) in {b}, inertia (3, 3) about the COM in {b}'s axes): a box, rotated,
    its centre of mass off the base frame's origin."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed + 1000)
    mass = rng.uniform(2.0, 15.0)
    box = rng.uniform(0.1, 0.6, 3)
    principal = (
        mass
        / 12.0
        * np.array(
            [box[1] ** 2 + box[2] ** 2, box[0] ** 2 + box[2] ** 2, box[0] ** 2 + box[1] ** 2]
        )
    )
    R = Rotation.random(random_state=rng).as_matrix()
    return mass, rng.uniform(-0.3, 0.3, 3), R @ np.diag(principal) @ R.T


def floating_tree_dict(tree, base) -> dict:
    """The YAML description of ``tree`` on a floating base (mass, inertia and com keys)."""
    mass, com, inertia = base
    d = tree.to_dict()
    d["base"] = "floating"
    d["base_link"] = {
        "name": "trunk",
        "mass": float(mass),
        "inertia": inertia.tolist(),
        "com": com.tolist(),
    }
    return d


def floating_tree_pinocchio(tree, base):
    """(pin.Model, order): ``tree`` under a free-flyer joint 1 with the base's inertia;
    Pinocchio's joint k + 2 is our link order[k]."""
    import pinocchio as pin

    mass, com, inertia = base
    pm = pin.Model()
    pm.gravity = pin.Motion(tree.gravity, np.zeros(3))
    root = pm.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    pm.appendBodyToJoint(root, pin.Inertia(mass, com.copy(), inertia.copy()), pin.SE3.Identity())
    order = tree.dfs_order()
    ids = {}
    for i in order:
        parent = root if tree.parent[i] < 0 else ids[tree.parent[i]]
        joint = (
            pin.JointModelRevoluteUnaligned(tree.axis[i])
            if tree.kinds[i] == "revolute"
            else pin.JointModelPrismaticUnaligned(tree.axis[i])
        )
        jid = pm.addJoint(parent, joint, pin.SE3(tree.placement[i]), f"j{i}")
        ids[i] = jid
        pm.appendBodyToJoint(
            jid,
            pin.Inertia(tree.mass[i], tree.com[i][:3, 3].copy(), tree.inertia_in_joint(i)),
            pin.SE3.Identity(),
        )
    return pm, order


# ---------------------------------------------------------------------------------------
# MuJoCo models with a free root, read from the compiled model


def _mj_pose(pos, quat) -> np.ndarray:
    import mujoco

    T = np.eye(4)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, dtype=np.float64))
    T[:3, :3] = R.reshape(3, 3)
    T[:3, 3] = pos
    return T


def from_mujoco(mm) -> rnea.Model:
    """Our floating model of a compiled MuJoCo model whose body 1 has a free joint and whose
    other bodies have one hinge each or none (those are welded to their parent and their
    inertia lumped into it). Link frames are the body frames (G general); {b} is body 1's
    frame, at the identity at home; hinge angles count from qpos0."""
    import mujoco

    assert mm.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert mm.jnt_bodyid[0] == 1
    nb = mm.nbody
    H = [np.eye(4) for _ in range(nb)]  # home pose of each body frame, {b} = {s}
    owner = list(range(nb))  # the moving body (or the base, 1) a body is welded to
    link_of = {1: -1}
    links, Gs = [], {1: np.zeros((6, 6))}
    for b in range(1, nb):
        p = mm.body_parentid[b]
        if b > 1:
            H[b] = H[p] @ _mj_pose(mm.body_pos[b], mm.body_quat[b])
        nj = mm.body_jntnum[b]
        if b > 1 and nj == 0:
            owner[b] = owner[p]
        elif b > 1:
            assert nj == 1
            j = mm.body_jntadr[b]
            assert mm.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
            assert mm.qpos0[mm.jnt_qposadr[j]] == 0.0
            a, pj = mm.jnt_axis[j], mm.jnt_pos[j]
            link_of[b] = len(links)
            Gs[b] = np.zeros((6, 6))
            links.append({"b": b, "A": np.r_[a, -np.cross(a, pj)], "parent": link_of[owner[p]]})
        o = owner[b]
        T_oc = lie.inv_se3(H[o]) @ H[b] @ _mj_pose(mm.body_ipos[b], mm.body_iquat[b])
        Ad = lie.adjoint(lie.inv_se3(T_oc))
        Gc = lie.spatial_inertia(mm.body_mass[b], np.diag(mm.body_inertia[b]))
        Gs[o] = Gs[o] + Ad.T @ Gc @ Ad
    out = []
    for link in links:
        b = link["b"]
        parent = "base" if link["parent"] < 0 else f"body{links[link['parent']]['b']}"
        out.append(
            {
                "name": f"body{b}",
                "joint": f"hinge{b}",
                "M": H[b].tolist(),
                "A": link["A"].tolist(),
                "G": Gs[b].tolist(),
                "parent": parent,
            }
        )
    return rnea.from_dict(
        {
            "name": "mujoco",
            "gravity": np.array(mm.opt.gravity).tolist(),
            "base": "floating",
            "base_link": {"name": "torso", "G": Gs[1].tolist()},
            "links": out,
        }
    )


def rigid_ant():
    """(mujoco, gymnasium's ant as a compiled MjModel with constraints, springs, damping,
    armature and fluid forces off: a rigid-body reference for mj_inverse); skips the test
    when mujoco, gymnasium or the model is missing."""
    import pytest

    mujoco = pytest.importorskip("mujoco")
    gym = pytest.importorskip("gymnasium")
    path = Path(gym.__file__).parent / "envs" / "mujoco" / "assets" / "ant.xml"
    if not path.exists():
        pytest.skip("gymnasium's ant.xml is not installed")
    mm = mujoco.MjModel.from_xml_path(str(path))
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    mm.jnt_stiffness[:] = 0.0
    mm.opt.density = mm.opt.viscosity = 0.0
    mm.dof_damping[:] = 0.0
    mm.dof_armature[:] = 0.0
    return mujoco, mm
