"""Frame kinematics (rnea.kernel.kinematics) against Pinocchio, finite differences and
physics identities: placements, Jacobians (LOCAL, WORLD, LOCAL_WORLD_ALIGNED), twists,
spatial accelerations, the centre of mass and the centroidal momentum and its matrix.

Pinocchio's twists and wrenches are linear first, ours angular first: rows [3, 4, 5, 0, 1,
2] of one are the other's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.model import lie

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

needs_pinocchio = pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")

SHARED = Path(__file__).resolve().parents[2] / "shared"
SWAP = [3, 4, 5, 0, 1, 2]  # Pinocchio's (v, w) <-> our (w, v)
TOL = 1e-12
REFS = ("local", "world", "aligned")


def _trans(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _pin_inertia(G):
    """pin.Inertia of a spatial inertia G (6, 6) (rotational block first) in its frame."""
    m = G[3, 3]
    S = -G[3:, :3] / m  # [c]
    c = np.array([S[2, 1], S[0, 2], S[1, 0]])
    return pin.Inertia(m, c, G[:3, :3] + m * S @ S)


class Twin:
    """Pinocchio's model of an rnea Model, built from its M, A, G: joint k of ours is
    Pinocchio's joint k + 1 (k + 2 under a free-flyer), its joint frame on the screw axis
    with {i}'s axes; a frame ``L:<link>`` at each {i}, each named frame by its name, the
    base as ``base``. Our q_k is Pinocchio's q / scale[k] (the screws are not unit)."""

    def __init__(self, model: rnea.Model):
        pm = pin.Model()
        pm.gravity = pin.Motion(model.gravity, np.zeros(3))
        self.model, self.floating = model, model.floating
        o = 1 if model.floating else 0
        root = 0
        if model.floating:
            root = pm.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
            pm.appendBodyToJoint(root, _pin_inertia(model.base_G), pin.SE3.Identity())
        self.scale, X, home = [], [], []
        for j in range(model.n):
            w, v = model.A[j, :3], model.A[j, 3:]
            s = np.linalg.norm(w)
            if s < 1e-12:
                s = np.linalg.norm(v)
                joint, r = pin.JointModelPrismaticUnaligned(v / s), np.zeros(3)
            else:
                u, vv = w / s, v / s
                h, r = u @ vv, np.cross(u, vv)  # pitch, a point on the axis
                joint = (
                    pin.JointModelRevoluteUnaligned(u)
                    if abs(h) < 1e-14
                    else pin.JointModelHelicalUnaligned(u, h)
                )
            X.append(_trans(r))  # the joint frame in {i}
            home.append(model.M[j] @ X[j])
            par = int(model.parent[j])
            up = np.eye(4) if par < 0 else home[par]
            jid = pm.addJoint(
                root if par < 0 else par + 1 + o,
                joint,
                pin.SE3(lie.inv_se3(up) @ home[j]),
                f"j{j}",
            )
            pm.appendBodyToJoint(
                jid,
                _pin_inertia(lie.adjoint(X[j]).T @ model.G[j] @ lie.adjoint(X[j])),
                pin.SE3.Identity(),
            )
            self.scale.append(s)
        self.scale = np.array(self.scale)

        def add(name, parent, M):
            jid = root if parent < 0 else parent + 1 + o
            place = M if parent < 0 else lie.inv_se3(X[parent]) @ M
            return pm.addFrame(pin.Frame(name, jid, 0, pin.SE3(place), pin.FrameType.OP_FRAME))

        self.fid = {"base": add("base", -1, np.eye(4))}
        self.fid[model.base_name] = self.fid["base"]
        for j, name in enumerate(model.link_names):
            self.fid[name] = add(f"L:{name}", j, np.eye(4))
        for f in model.frames:
            self.fid[f.name] = add(f.name, f.parent, f.M)
        self.pm, self.data = pm, pm.createData()

    def q(self, q, pose=None):
        x = q * self.scale
        return np.r_[pose[:3], pose[4:7], pose[3], x] if self.floating else x

    def v(self, qd, twist=None):
        x = qd * self.scale
        return np.r_[twist[3:], twist[:3], x] if self.floating else x

    def columns(self, J):
        """Our (6, nv) of Pinocchio's Jacobian (6, nv)."""
        J = J[SWAP]
        if self.floating:
            return np.c_[J[:, SWAP], J[:, 6:] * self.scale]
        return J * self.scale


def _pin_kinematics(pm, data, q, v, a):
    """Pinocchio's frame placements, joint Jacobians, velocities and accelerations at a row."""
    pin.forwardKinematics(pm, data, q, v, a)
    pin.updateFramePlacements(pm, data)
    pin.computeJointJacobians(pm, data, q)


def _pin_reference(ref: str):
    return {
        "local": pin.ReferenceFrame.LOCAL,
        "world": pin.ReferenceFrame.WORLD,
        "aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    }[ref]


def _motion(m):
    return np.r_[m.angular, m.linear]


def _rows(seed, model, N):
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (N, model.n)) for _ in range(3))
    if not model.floating:
        return q, qd, qdd, None
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.c_[rng.uniform(-1, 1, (N, 3)), quat]
    base = rnea.BaseState(pose, rng.uniform(-1, 1, (N, 6)), rng.uniform(-1, 1, (N, 6)))
    return q, qd, qdd, base


def _base_row(base, r):
    if base is None:
        return None, None, None
    return base.pose[r], base.twist[r], base.dtwist[r]


def _compare(model, frames, seed=0, N=6):
    """Every kinematic quantity of ``frames`` on ``model`` against Pinocchio on its twin."""
    tw = Twin(model)
    pm, data = tw.pm, tw.data
    q, qd, qdd, base = _rows(seed, model, N)
    T = rnea.frame_placements(model, q, frames, base=base)
    poses = rnea.frame_poses(model, q, frames, base=base)
    J = {r: rnea.frame_jacobians(model, q, frames, r, base=base) for r in REFS}
    V = {r: rnea.frame_velocities(model, q, qd, frames, r, base=base) for r in REFS}
    A = {r: rnea.frame_accelerations(model, q, qd, qdd, frames, r, base=base) for r in REFS}
    com = rnea.center_of_mass(model, q, qd, base=base)
    Ag = rnea.centroidal_map(model, q, base=base)
    h = rnea.centroidal_momentum(model, q, qd, base=base)
    for r in range(N):
        pose, twist, dtwist = _base_row(base, r)
        pq, pv, pa = tw.q(q[r], pose), tw.v(qd[r], twist), tw.v(qdd[r], dtwist)
        _pin_kinematics(pm, data, pq, pv, pa)
        for k, name in enumerate(frames):
            fid = tw.fid[name]
            oMf = data.oMf[fid].homogeneous
            np.testing.assert_allclose(T[r, k], oMf, rtol=0, atol=TOL)
            Rq = lie.quaternion_matrices(poses[r, k, 3:][None])[0]
            np.testing.assert_allclose(Rq, oMf[:3, :3], rtol=0, atol=TOL)
            np.testing.assert_allclose(poses[r, k, :3], oMf[:3, 3], rtol=0, atol=TOL)
            for ref in REFS:
                Jp = pin.getFrameJacobian(pm, data, fid, _pin_reference(ref))
                np.testing.assert_allclose(J[ref][r, k], tw.columns(Jp), rtol=0, atol=TOL)
                Vp = _motion(pin.getFrameVelocity(pm, data, fid, _pin_reference(ref)))
                np.testing.assert_allclose(V[ref][r, k], Vp, rtol=0, atol=TOL)
                Ap = _motion(pin.getFrameAcceleration(pm, data, fid, _pin_reference(ref)))
                np.testing.assert_allclose(A[ref][r, k], Ap, rtol=0, atol=TOL)
        c = pin.centerOfMass(pm, data, pq, pv)
        np.testing.assert_allclose(com.c[r], c, rtol=0, atol=TOL)
        np.testing.assert_allclose(com.cdot[r], data.vcom[0], rtol=0, atol=TOL)
        Agp = pin.ccrba(pm, data, pq, pv)
        np.testing.assert_allclose(Ag[r], tw.columns(Agp), rtol=0, atol=TOL)
        hg = pin.computeCentroidalMomentum(pm, data, pq, pv)
        np.testing.assert_allclose(h[r], np.r_[hg.angular, hg.linear], rtol=0, atol=TOL)


def _chain(kinds, seed):
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from random_chains import random_chain

    return rnea.from_dict(random_chain(seed, len(kinds), kinds).to_dict())


def _with_frames(model, seed):
    """``model`` with a frame on every link and one on the base, at random poses."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    d = model.to_dict()
    frames = []
    parents = ["base", *(link["name"] for link in d["links"])]
    for k, parent in enumerate(parents):
        M = np.eye(4)
        M[:3, :3] = Rotation.random(random_state=rng).as_matrix()
        M[:3, 3] = rng.uniform(-0.5, 0.5, 3)
        frames.append({"name": f"f{k}", "parent": parent, "M": M.tolist()})
    d["frames"] = frames
    return rnea.from_dict(d)


def _off_com(model, seed):
    """``model`` with each link's frame {i} moved off its centre of mass (a random pose T in
    {i}): M T, Ad_T^-1 A, Ad_T^T G Ad_T, and the frames on it T^-1 M_f (the same robot)."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    d = model.to_dict()
    T = []
    for link in d["links"]:
        X = np.eye(4)
        X[:3, :3] = Rotation.random(random_state=rng).as_matrix()
        X[:3, 3] = rng.uniform(-0.4, 0.4, 3)
        T.append(X)
        Ad = lie.adjoint(X)
        link["M"] = (np.array(link["M"]) @ X).tolist()
        link["A"] = (np.linalg.solve(Ad, np.array(link["A"]))).tolist()
        link["G"] = (Ad.T @ np.array(link["G"]) @ Ad).tolist()
        link.pop("S", None)
    index = {name: i for i, name in enumerate(model.link_names)}
    for f in d.get("frames", []):
        if f["parent"] in index:
            f["M"] = (lie.inv_se3(T[index[f["parent"]]]) @ np.array(f["M"])).tolist()
    return rnea.from_dict(d)


def _tree_models():
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from tree_models import random_tree

    return random_tree


@needs_pinocchio
def test_fixed_chain_with_prismatic_and_helical_joints_matches_pinocchio():
    model = _with_frames(_chain(("revolute", "prismatic", "helical", "revolute", "helical"), 3), 4)
    names = [*model.link_names, *(f.name for f in model.frames), "base"]
    _compare(model, names, seed=1)


@needs_pinocchio
def test_tree_matches_pinocchio():
    tree = _tree_models()(21, 7)
    model = _off_com(_with_frames(tree.model(), 5), 6)
    names = [*model.link_names, *(f.name for f in model.frames)]
    _compare(model, names, seed=2)


@needs_pinocchio
def test_floating_tree_matches_pinocchio():
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from floating_models import floating_tree_dict, random_base

    tree = _tree_models()(31, 5)
    model = _with_frames(rnea.from_dict(floating_tree_dict(tree, random_base(31))), 6)
    names = ["trunk", *model.link_names, *(f.name for f in model.frames)]
    _compare(model, names, seed=3)


def _urdf(name):
    path = SHARED / "urdf" / name
    if not path.exists():
        pytest.skip(f"needs {path}")
    return path


@needs_pinocchio
@pytest.mark.parametrize("name", ["panda.urdf", "ur5_robot.urdf"])
def test_urdf_fixed_links_are_pinocchios_frames(name):
    """The frames a URDF's fixed links become are Pinocchio's frames of those links
    (buildModelFromUrdf, the finger joints locked at 0 as ours)."""
    path = _urdf(name)
    model = rnea.load_robot(str(path), lock=["mimic"])
    pm = pin.buildModelFromUrdf(str(path))
    lock = [pm.getJointId(n) for n in list(pm.names)[1:] if n not in model.joint_names]
    if lock:
        pm = pin.buildReducedModel(pm, lock, pin.neutral(pm))
    data = pm.createData()
    names = [f.name for f in model.frames]
    assert names
    q, qd, qdd, _ = _rows(7, model, 5)
    T = rnea.frame_placements(model, q, names)
    J = {r: rnea.frame_jacobians(model, q, names, r) for r in REFS}
    V = rnea.frame_velocities(model, q, qd, names, "world")
    A = rnea.frame_accelerations(model, q, qd, qdd, names, "local")
    idx = [pm.joints[pm.getJointId(n)].idx_q for n in model.joint_names]
    for r in range(len(q)):
        pq, pv, pa = (np.zeros(pm.nq) for _ in range(3))
        pq[idx], pv[idx], pa[idx] = q[r], qd[r], qdd[r]
        _pin_kinematics(pm, data, pq, pv, pa)
        for k, f in enumerate(names):
            fid = pm.getFrameId(f)
            np.testing.assert_allclose(T[r, k], data.oMf[fid].homogeneous, rtol=0, atol=TOL)
            for ref in REFS:
                Jp = pin.getFrameJacobian(pm, data, fid, _pin_reference(ref))[SWAP][:, idx]
                np.testing.assert_allclose(J[ref][r, k], Jp, rtol=0, atol=TOL)
            Vp = _motion(pin.getFrameVelocity(pm, data, fid, _pin_reference("world")))
            np.testing.assert_allclose(V[r, k], Vp, rtol=0, atol=TOL)
            Ap = _motion(pin.getFrameAcceleration(pm, data, fid, _pin_reference("local")))
            np.testing.assert_allclose(A[r, k], Ap, rtol=0, atol=TOL)


def _mimic_chain():
    """A chain with a chain of mimics and offsets: j3 follows j0, j1 follows j3."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from random_chains import random_chain

    d = random_chain(8, 5, ("revolute", "revolute", "prismatic", "helical", "revolute")).to_dict()
    for i, link in enumerate(d["links"]):
        link["joint"] = f"j{i}"
    d["links"][3]["mimic"] = {"joint": "j0", "multiplier": -0.7, "offset": 0.3}
    d["links"][1]["mimic"] = {"joint": "j3", "multiplier": 1.5, "offset": -0.2}
    return rnea.from_dict(d)


@needs_pinocchio
def test_panda_with_its_mimic_finger_matches_pinocchios_mimic_model():
    """panda.urdf with its fingers (finger 2 mimics finger 1) against Pinocchio's model
    with mimic joints (buildModelFromUrdf(..., mimic=True)): the links' frames (Pinocchio's
    link frames moved to ours at home), Jacobians on the 8 independent coordinates, world
    accelerations, the centre of mass and ccrba's Ag."""
    path = _urdf("panda.urdf")
    model = rnea.load_robot(str(path))
    assert model.coordinates.nv == 8
    try:
        pm = pin.buildModelFromUrdf(str(path), mimic=True)
    except TypeError:  # pragma: no cover
        pytest.skip("needs Pinocchio >= 3.4 (mimic joints)")
    names = ["panda_leftfinger", "panda_rightfinger", "panda_hand", "panda_link7"]
    T0 = rnea.frame_placements(model, np.zeros(model.coordinates.nq), names)
    data = pm.createData()
    pin.framesForwardKinematics(pm, data, pin.neutral(pm))
    fids = []
    for k, name in enumerate(names):
        f = pm.frames[pm.getFrameId(name)]
        X = data.oMf[pm.getFrameId(name)].inverse().homogeneous @ T0[k]
        frame = pin.Frame(f"rnea:{name}", f.parentJoint, 0, f.placement * pin.SE3(X), f.type)
        fids.append(pm.addFrame(frame))
    data = pm.createData()
    idx = [pm.joints[pm.getJointId(n)].idx_v for n in model.coordinates.names]
    rng = np.random.default_rng(17)
    q, qd, qdd = (rng.uniform(-1, 1, (4, 8)) for _ in range(3))
    q[:, 7] = rng.uniform(0, 0.04, 4)
    T = rnea.frame_placements(model, q, names)
    J = {r: rnea.frame_jacobians(model, q, names, r) for r in REFS}
    A = rnea.frame_accelerations(model, q, qd, qdd, names, "world")
    com = rnea.center_of_mass(model, q, qd)
    Ag = rnea.centroidal_map(model, q)
    for r in range(len(q)):
        pq, pv, pa = np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(pm.nv)
        pq[idx], pv[idx], pa[idx] = q[r], qd[r], qdd[r]
        _pin_kinematics(pm, data, pq, pv, pa)
        for k, fid in enumerate(fids):
            np.testing.assert_allclose(T[r, k], data.oMf[fid].homogeneous, rtol=0, atol=TOL)
            for ref in REFS:
                Jp = pin.getFrameJacobian(pm, data, fid, _pin_reference(ref))[SWAP][:, idx]
                np.testing.assert_allclose(J[ref][r, k], Jp, rtol=0, atol=TOL)
            Ap = _motion(pin.getFrameAcceleration(pm, data, fid, _pin_reference("world")))
            np.testing.assert_allclose(A[r, k], Ap, rtol=0, atol=TOL)
        np.testing.assert_allclose(com.c[r], pin.centerOfMass(pm, data, pq, pv), atol=TOL)
        np.testing.assert_allclose(com.cdot[r], data.vcom[0], rtol=0, atol=TOL)
        Agp = pin.ccrba(pm, data, pq, pv)[SWAP][:, idx]
        np.testing.assert_allclose(Ag[r], Agp, rtol=0, atol=TOL)


@needs_pinocchio
def test_floating_urdf_feet_are_pinocchios_frames():
    """solo12 on a free-flyer (example-robot-data): its feet, fixed links merged into the
    lower legs, and the base, against Pinocchio's frames of the same names."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from floating_models import find_urdf

    path = find_urdf("solo_description", "robots", "solo12.urdf")
    if path is None:
        pytest.skip("needs example-robot-data's solo12")
    model = rnea.load_robot(str(path), floating=True)
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = pm.createData()
    feet = [f.name for f in model.frames if f.name.endswith("FOOT")]
    assert len(feet) == 4
    names = [*feet, model.base_name]
    q, qd, qdd, base = _rows(13, model, 4)
    idx = [pm.joints[pm.getJointId(n)].idx_q - 1 for n in model.joint_names]  # in v
    T = rnea.frame_placements(model, q, names, base=base)
    J = rnea.frame_jacobians(model, q, names, "aligned", base=base)
    A = rnea.frame_accelerations(model, q, qd, qdd, names, "world", base=base)
    com = rnea.center_of_mass(model, q, qd, base=base)
    h = rnea.centroidal_momentum(model, q, qd, base=base)
    for r in range(len(q)):
        pose, twist, dtwist = _base_row(base, r)
        pq, pv, pa = np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(pm.nv)
        pq[:7] = np.r_[pose[:3], pose[4:7], pose[3]]
        pv[:6], pa[:6] = np.r_[twist[3:], twist[:3]], np.r_[dtwist[3:], dtwist[:3]]
        pq[[i + 1 for i in idx]], pv[idx], pa[idx] = q[r], qd[r], qdd[r]
        _pin_kinematics(pm, data, pq, pv, pa)
        for k, f in enumerate(names):
            fid = pm.getFrameId(f)
            np.testing.assert_allclose(T[r, k], data.oMf[fid].homogeneous, rtol=0, atol=TOL)
            Jp = pin.getFrameJacobian(pm, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            Jp = Jp[SWAP][:, [*SWAP, *idx]]
            np.testing.assert_allclose(J[r, k], Jp, rtol=0, atol=TOL)
            Ap = _motion(pin.getFrameAcceleration(pm, data, fid, pin.ReferenceFrame.WORLD))
            np.testing.assert_allclose(A[r, k], Ap, rtol=0, atol=TOL)
        np.testing.assert_allclose(com.c[r], pin.centerOfMass(pm, data, pq, pv), atol=TOL)
        np.testing.assert_allclose(com.cdot[r], data.vcom[0], rtol=0, atol=TOL)
        hg = pin.computeCentroidalMomentum(pm, data, pq, pv)
        np.testing.assert_allclose(h[r], np.r_[hg.angular, hg.linear], rtol=0, atol=TOL)


@pytest.mark.parametrize("which", ["chain", "mimic"])
def test_jacobian_and_acceleration_are_derivatives_of_the_placement(which):
    """Central differences of T_0f(q + t qd) along the motion: J qd (world) is the spatial
    twist [dT T^-1]; the derivative of the velocity along q(t) = q + t qd + t^2/2 qdd is
    the world acceleration; J qdd + A(q, qd, 0) = A(q, qd, qdd). With mimic joints, in the
    independent coordinates (J has their columns)."""
    if which == "mimic":
        model = _with_frames(_mimic_chain(), 9)
        assert not model.coordinates.trivial
        rng = np.random.default_rng(12)
        q, qd, qdd = (rng.uniform(-1.5, 1.5, (4, model.coordinates.nv)) for _ in range(3))
        j3 = -0.7 * q[:, 0] + 0.3
        q_k = np.c_[q[:, 0], 1.5 * j3 - 0.2, q[:, 1], j3, q[:, 2]]  # by hand
        np.testing.assert_allclose(
            rnea.frame_placements(model, q, model.link_names),
            rnea.frame_placements(model, q_k, model.link_names, kernel=True),
            rtol=0,
            atol=1e-14,
        )
    else:
        model = _with_frames(_chain(("revolute", "helical", "prismatic", "revolute"), 8), 9)
        q, qd, qdd, _ = _rows(11, model, 4)
    names = [*model.link_names, *(f.name for f in model.frames)]
    h = 1e-5

    def path(t):
        return q + t * qd + 0.5 * t * t * qdd

    T = rnea.frame_placements(model, q, names)
    dT = (
        rnea.frame_placements(model, path(h), names) - rnea.frame_placements(model, path(-h), names)
    ) / (2 * h)
    S = dT @ lie.inv_se3_batch(T)  # [V] of the spatial twist
    Vfd = np.concatenate(
        [np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], -1), S[..., :3, 3]], -1
    )
    J = rnea.frame_jacobians(model, q, names, "world")
    V = rnea.frame_velocities(model, q, qd, names, "world")
    np.testing.assert_allclose(np.einsum("nkij,nj->nki", J, qd), V, rtol=0, atol=1e-12)
    np.testing.assert_allclose(V, Vfd, rtol=0, atol=1e-8)

    def vel(t):
        return rnea.frame_velocities(model, path(t), qd + t * qdd, names, "world")

    Afd = (vel(h) - vel(-h)) / (2 * h)
    A = rnea.frame_accelerations(model, q, qd, qdd, names, "world")
    np.testing.assert_allclose(A, Afd, rtol=0, atol=1e-7)
    for ref in REFS:
        Jr = rnea.frame_jacobians(model, q, names, ref)
        A0 = rnea.frame_accelerations(model, q, qd, np.zeros_like(qdd), names, ref)
        Ar = rnea.frame_accelerations(model, q, qd, qdd, names, ref)
        np.testing.assert_allclose(np.einsum("nkij,nj->nki", Jr, qdd) + A0, Ar, rtol=0, atol=1e-12)
    com = rnea.center_of_mass(model, q, qd)
    dc = rnea.center_of_mass(model, path(h)).c - rnea.center_of_mass(model, path(-h)).c
    np.testing.assert_allclose(com.cdot, dc / (2 * h), rtol=0, atol=1e-8)
    Ag = rnea.centroidal_map(model, q)
    h_G = rnea.centroidal_momentum(model, q, qd)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", Ag, qd), h_G, rtol=0, atol=1e-12)


def _quat_exp(phi):
    """exp of rotation vectors (N, 3) as unit quaternions (N, 4) (qw, qx, qy, qz)."""
    th = np.linalg.norm(phi, axis=1, keepdims=True)
    u = np.where(th > 0, phi / np.where(th > 0, th, 1.0), 0.0)
    return np.c_[np.cos(th / 2), np.sin(th / 2) * u]


def _quat_mul(p, q):
    w1, v1, w2, v2 = p[:, :1], p[:, 1:], q[:, :1], q[:, 1:]
    return np.c_[w1 * w2 - (v1 * v2).sum(1, keepdims=True), w1 * v2 + w2 * v1 + np.cross(v1, v2)]


def test_ball_joint_frames_move_with_the_quaternion_and_the_angular_velocity():
    """A ball joint between two hinges: the user's q holds its quaternion, v its angular
    velocity in the child frame. Along q(t) = (hinges q + t qd + t^2/2 qdd, quat (x)
    exp(t w + t^2/2 dw)), the central differences of the poses are J v and those of the
    twists the accelerations; the centroidal map gives the momentum."""
    d = {
        "name": "ball-arm",
        "links": [
            {"name": "l1", "joint": "j1", "M": np.eye(4).tolist(), "A": [0, 0, 1, 0, 0, 0],
             "mass": 1.0, "inertia": [0.1, 0.2, 0.3]},
            {"name": "l2", "joint": "sh", "type": "ball", "center": [0.05, 0, -0.2],
             "M": [[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1]],
             "mass": 2.0, "inertia": [0.1, 0.2, 0.3]},
            {"name": "l3", "joint": "j3",
             "M": [[1, 0, 0, 0.3], [0, 1, 0, 0], [0, 0, 1, 0.7], [0, 0, 0, 1]],
             "A": [0, 1, 0, 0, 0, 0.2], "mass": 1.0, "inertia": [0.1, 0.2, 0.3]},
        ],
    }  # fmt: skip
    model = _with_frames(rnea.from_dict(d), 3)
    coords = model.coordinates
    assert (coords.nq, coords.nv) == (6, 5)
    rng = np.random.default_rng(5)
    N, h = 4, 1e-5
    quat = _quat_exp(rng.uniform(-2, 2, (N, 3)))
    s, sd, sdd = (rng.uniform(-1.5, 1.5, (N, 2)) for _ in range(3))
    w, dw = rng.uniform(-1.5, 1.5, (N, 3)), rng.uniform(-1.5, 1.5, (N, 3))

    def rows(t):
        qt = np.c_[s[:, 0] + t * sd[:, 0] + t * t / 2 * sdd[:, 0],
                   _quat_mul(quat, _quat_exp(t * w + t * t / 2 * dw)),
                   s[:, 1] + t * sd[:, 1] + t * t / 2 * sdd[:, 1]]  # fmt: skip
        # the body angular velocity of quat (x) exp(phi(t)) is phi' - phi x phi' / 2 + O(t^2)
        phi, dphi = t * w + t * t / 2 * dw, w + t * dw
        vt = np.c_[
            sd[:, 0] + t * sdd[:, 0], dphi - np.cross(phi, dphi) / 2, sd[:, 1] + t * sdd[:, 1]
        ]
        return qt, vt

    q, v = rows(0.0)
    vd = np.c_[sdd[:, 0], dw, sdd[:, 1]]
    names = ["l1", "l2", "l3", *(f.name for f in model.frames)]
    with pytest.raises(rnea.RneaError, match=r"virtual link .* name the joint's link 'l2'"):
        rnea.frame_placements(model, q, ["l2_wy"])
    T = rnea.frame_placements(model, q, names)
    dT = (
        rnea.frame_placements(model, rows(h)[0], names)
        - rnea.frame_placements(model, rows(-h)[0], names)
    ) / (2 * h)
    S = dT @ lie.inv_se3_batch(T)
    Vfd = np.concatenate(
        [np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], -1), S[..., :3, 3]], -1
    )
    J = rnea.frame_jacobians(model, q, names, "world")
    assert J.shape == (N, len(names), 6, 5)
    V = rnea.frame_velocities(model, q, v, names, "world")
    np.testing.assert_allclose(np.einsum("nkij,nj->nki", J, v), V, rtol=0, atol=1e-12)
    np.testing.assert_allclose(V, Vfd, rtol=0, atol=1e-8)
    Afd = (
        rnea.frame_velocities(model, *rows(h), names, "world")
        - rnea.frame_velocities(model, *rows(-h), names, "world")
    ) / (2 * h)
    A = rnea.frame_accelerations(model, q, v, vd, names, "world")
    np.testing.assert_allclose(A, Afd, rtol=0, atol=1e-7)
    np.testing.assert_allclose(
        np.einsum("nij,nj->ni", rnea.centroidal_map(model, q), v),
        rnea.centroidal_momentum(model, q, v),
        rtol=0,
        atol=1e-12,
    )


def test_one_row_one_name_and_bad_names():
    model = rnea.load_robot("panda")
    q = np.linspace(-1, 1, model.n)
    T = rnea.frame_placements(model, q, "panda_hand")
    assert T.shape == (4, 4)
    assert np.array_equal(T, rnea.frame_placements(model, q[None], ["panda_hand"])[0, 0])
    assert rnea.frame_jacobians(model, q[None], ["panda_link3", "base"]).shape == (1, 2, 6, 7)
    with pytest.raises(rnea.RneaError, match="did you mean 'panda_hand'"):
        rnea.frame_placements(model, q, ["panda_hnd"])
    with pytest.raises(rnea.RneaError, match="reference must be one of"):
        rnea.frame_jacobians(model, q, ["panda_hand"], "LOCAL")
    with pytest.raises(rnea.RneaError, match=r"q must have shape \(N, 7\)"):
        rnea.frame_placements(model, q[:3], ["panda_hand"])


def test_base_of_a_fixed_robot_is_still_and_momentum_is_the_sum_of_the_links():
    """The base of a fixed robot: identity, zero twist; h_G = A_G qd; the linear momentum
    is the mass times the velocity of the centre of mass (physics identities)."""
    model = rnea.load_robot("ur5")
    q, qd, _, _ = _rows(3, model, 5)
    assert np.array_equal(
        rnea.frame_placements(model, q, "base"), np.broadcast_to(np.eye(4), (5, 4, 4))
    )
    assert not rnea.frame_velocities(model, q, qd, "base").any()
    h = rnea.centroidal_momentum(model, q, qd)
    np.testing.assert_allclose(
        h, np.einsum("nij,nj->ni", rnea.centroidal_map(model, q), qd), atol=1e-12
    )
    com = rnea.center_of_mass(model, q, qd)
    np.testing.assert_allclose(h[:, 3:], model.total_mass() * com.cdot, atol=1e-12)
