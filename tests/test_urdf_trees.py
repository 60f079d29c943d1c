"""URDF trees: branching robots from example-robot-data and random trees written
as URDF, imported whole, against Pinocchio's own URDF parser and algorithms (rnea, crba,
computeGeneralizedGravity, aba, rnea with fext); rnea's joint i must be Pinocchio's joint i.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.model.urdf import model_from_urdf_text, parse_urdf

pin = pytest.importorskip("pinocchio")

TOL = 1e-9
ROBOTS = Path(pin.__file__).resolve().parents[4] / "share" / "example-robot-data" / "robots"

#: (name, URDF under ROBOTS, joints to lock): mimic joints must be locked with the joint
#: they mimic (rnea's joints are independent).
BRANCHING = [
    ("allegro", "allegro_hand_description/urdf/allegro_right_hand.urdf", ()),
    (
        "baxter",
        "baxter_description/urdf/baxter.urdf",
        (
            "l_gripper_l_finger_joint",
            "l_gripper_r_finger_joint",
            "r_gripper_l_finger_joint",
            "r_gripper_r_finger_joint",
        ),
    ),
    ("talos", "talos_data/robots/talos_reduced.urdf", ()),
    ("romeo", "romeo_description/urdf/romeo_small.urdf", ()),
]


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / max(1e-300, np.abs(b).max()))


class Pinocchio:
    """A Pinocchio model of the same URDF (locked joints held as rnea holds them), with rows
    in rnea's joint order turned into Pinocchio's q (cos, sin for continuous joints) and v."""

    def __init__(self, text: str, model: rnea.Model, lock=()):
        pm = pin.buildModelFromXML(text)
        urdf = parse_urdf(text)
        if lock:
            q0 = pin.neutral(pm)
            for name in lock:
                j = urdf.joints[name]
                if j.mimic:  # held at its offset, as rnea holds it
                    q0[pm.joints[pm.getJointId(name)].idx_q] = j.mimic[2]
            pm = pin.buildReducedModel(pm, [pm.getJointId(n) for n in lock], q0)
        self.model, self.data = pm, pm.createData()
        self.names = list(pm.names)[1:]
        self.slots = [(pm.joints[i].idx_q, pm.joints[i].nq) for i in range(1, pm.njoints)]
        assert pm.nv == model.n

    def q(self, row):
        out = pin.neutral(self.model)
        for k, (iq, nq) in enumerate(self.slots):
            if nq == 2:
                out[iq : iq + 2] = math.cos(row[k]), math.sin(row[k])
            else:
                out[iq] = row[k]
        return out

    def rows(self, f, q, *args):
        return np.array(
            [
                f(self.model, self.data, self.q(q[r]), *(a[r] for a in args))
                for r in range(q.shape[0])
            ]
        )


def random_rows(n, N, seed):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-1.5, 1.5, (N, n)) for _ in range(3))


def check_against_pinocchio(text, model, lock=(), N=40, seed=0):
    """Errors of τ, M(q) (upper triangle), g, c and forward dynamics, relative."""
    P = Pinocchio(text, model, lock)
    assert P.names == list(model.joint_names)
    n = model.n
    q, qd, qdd = random_rows(n, N, seed)
    errors = {}
    # Pinocchio's rnea and aba have no joint friction (the URDF's <dynamics>, which rnea
    # imports): the rigid-body parts are compared.
    friction = rnea.friction_torques(model, qd)
    errors["tau"] = rel(
        rnea.inverse_dynamics(model, q, qd, qdd) - friction, P.rows(pin.rnea, q, qd, qdd)
    )
    Mp = P.rows(lambda m, d, x: pin.crba(m, d, x).copy(), q)
    iu = np.triu_indices(n)
    errors["M"] = rel(rnea.mass_matrix(model, q)[:, iu[0], iu[1]], Mp[:, iu[0], iu[1]])
    errors["g"] = rel(rnea.gravity_torques(model, q), P.rows(pin.computeGeneralizedGravity, q))
    nle = P.rows(pin.nonLinearEffects, q, qd) - P.rows(pin.computeGeneralizedGravity, q)
    errors["c"] = rel(rnea.bias_torques(model, q, qd), nle)
    tau = P.rows(pin.rnea, q, qd, qdd)
    errors["aba"] = rel(
        rnea.forward_dynamics(model, q, qd, tau + friction), P.rows(pin.aba, q, qd, tau)
    )
    # The interpreted reference agrees too (it is what --symbolic and explain follow).
    errors["tau_reference"] = rel(
        rnea.inverse_dynamics(model, q[:4], qd[:4], qdd[:4], compiled=False) - friction[:4],
        P.rows(pin.rnea, q[:4], qd[:4], qdd[:4]),
    )
    return errors


@pytest.mark.parametrize(("name", "path", "lock"), BRANCHING, ids=[b[0] for b in BRANCHING])
def test_branching_robots_match_pinocchio(name, path, lock):
    text = (ROBOTS / path).read_text()
    model = rnea.load_robot(ROBOTS / path, lock=list(lock))
    assert not model.is_chain
    errors = check_against_pinocchio(text, model, lock, seed=len(name))
    assert max(errors.values()) < TOL, errors


def test_mimic_joints_are_locked_with_what_they_mimic_or_not_at_all():
    from rnea.errors import RobotError

    path = ROBOTS / BRANCHING[1][1]
    model = rnea.load_robot(path)  # natively: the mimic joints follow (tests/test_mimic.py)
    assert model.coordinates.mimics
    with pytest.raises(RobotError, match="mimics the joint 'l_gripper_l_finger_joint'"):
        rnea.load_robot(
            path,
            lock=[
                "l_gripper_r_finger_joint",
                "r_gripper_l_finger_joint",
                "r_gripper_r_finger_joint",
            ],
        )


def _inertial(rng):
    mass = rng.uniform(0.2, 3.0)
    a, b, c = rng.uniform(0.05, 0.4, 3)
    I = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    r = rng.uniform(-1, 1, 3)
    from rnea.model.urdf import rpy_matrix

    R = rpy_matrix(r)
    T = R @ np.diag(I) @ R.T  # off-diagonal terms, as tools write them
    xyz, rpy = rng.uniform(-0.2, 0.2, 3), rng.uniform(-math.pi, math.pi, 3)
    f = lambda *xs: " ".join(repr(float(x)) for x in xs)  # noqa: E731
    return (
        f'<inertial><origin xyz="{f(*xyz)}" rpy="{f(*rpy)}"/><mass value="{f(mass)}"/>'
        f'<inertia ixx="{f(T[0, 0])}" ixy="{f(T[0, 1])}" ixz="{f(T[0, 2])}" '
        f'iyy="{f(T[1, 1])}" iyz="{f(T[1, 2])}" izz="{f(T[2, 2])}"/></inertial>'
    )


def random_tree_urdf(seed: int, links: int = 14) -> str:
    """A random tree: each new link hangs from a random earlier one, through a revolute,
    continuous, prismatic or fixed joint (fixed links anywhere: on the way, at leaves, under
    the root); joint names shuffled so that sibling order differs from file order."""
    rng = np.random.default_rng(seed)
    f = lambda *xs: " ".join(repr(float(x)) for x in xs)  # noqa: E731
    names = ["root"]
    body = ['<link name="root"/>']
    joints = []
    labels = rng.permutation(links)
    for k in range(1, links + 1):
        parent = names[int(rng.integers(0, len(names)))]
        child = f"l{k}"
        names.append(child)
        jtype = ["revolute", "continuous", "prismatic", "fixed"][int(rng.integers(0, 4))]
        # Massless links only behind fixed joints: a joint must move some inertia.
        empty = jtype == "fixed" and rng.random() < 0.5
        body.append(f'<link name="{child}">{"" if empty else _inertial(rng)}</link>')
        axis = rng.normal(size=3)
        ax = f'<axis xyz="{f(*axis)}"/>' if jtype != "fixed" else ""
        lim = (
            '<limit lower="-3" upper="3" effort="1" velocity="1"/>'
            if jtype in ("revolute", "prismatic")
            else ""
        )
        xyz, rpy = rng.uniform(-0.3, 0.3, 3), rng.uniform(-math.pi, math.pi, 3)
        joints.append(
            f'<joint name="j{labels[k - 1]:02d}" type="{jtype}"><origin '
            f'xyz="{f(*xyz)}" rpy="{f(*rpy)}"/><parent link="{parent}"/>'
            f'<child link="{child}"/>{ax}{lim}</joint>'
        )
    joints = [joints[i] for i in rng.permutation(len(joints))]
    return f'<robot name="tree{seed}">{"".join(body)}{"".join(joints)}</robot>'


@pytest.mark.parametrize("seed", range(6))
def test_random_urdf_trees_match_pinocchio(seed):
    text = random_tree_urdf(seed, links=8 + 2 * seed)
    try:
        model = model_from_urdf_text(text, f"tree{seed}.urdf")
    except rnea.RobotError as exc:  # a draw with no movable joint at all
        if "no movable joint" not in str(exc):
            raise
        pytest.skip("no movable joint")
    errors = check_against_pinocchio(text, model, seed=seed)
    assert max(errors.values()) < TOL, errors
