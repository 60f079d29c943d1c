"""Random kinematic trees for the tree tests, their Pinocchio twins, and the chain-bits
fixture (outputs of the chain code before trees, to prove chains keep their bits).

A tree is drawn from a numpy Generator: link i (0-based) has parent p_i in -1..i-1 (-1 the
base), a joint frame placed relative to its parent's joint frame, a revolute or prismatic
joint about an arbitrary unit axis of that joint frame, and a body whose centre of mass and
principal axes are off and rotated from the joint frame (a full 3x3 inertia). The same
physical tree is given to Pinocchio (joints at their joint frames) and to rnea (frames {i}
at the centres of mass, M_i = pose at home, A_i = the joint screw in {i}).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import rnea
from rnea.model import lie

CHAIN_BITS = Path(__file__).parent / "data" / "chain_bits.npz"
#: The random chains behind CHAIN_BITS, as arrays (their generation is not bit-stable).
CHAIN_MODELS = Path(__file__).parent / "data" / "chain_models.npz"


@dataclass
class Tree:
    parent: np.ndarray  # (n,) int, -1 for the base
    placement: np.ndarray  # (n, 4, 4) joint frame i in its parent's joint frame (or {0})
    axis: np.ndarray  # (n, 3) unit axis in the joint frame
    kinds: tuple  # "revolute" or "prismatic"
    mass: np.ndarray  # (n,)
    com: np.ndarray  # (n, 4, 4) COM frame in the joint frame (rotated: principal axes)
    principal: np.ndarray  # (n, 3) principal moments about the COM frame's axes
    tip_link: int
    tip: np.ndarray  # (4, 4) the tip frame in the tip link's joint frame
    gravity: np.ndarray

    @property
    def n(self) -> int:
        return len(self.parent)

    def joint_homes(self) -> np.ndarray:
        """Home pose of each joint frame in {0} (n, 4, 4)."""
        out = np.empty((self.n, 4, 4))
        for i in range(self.n):
            base = np.eye(4) if self.parent[i] < 0 else out[self.parent[i]]
            out[i] = base @ self.placement[i]
        return out

    def inertia_in_joint(self, i) -> np.ndarray:
        """The 3x3 inertia about the COM, expressed in joint frame i's axes."""
        R = self.com[i][:3, :3]
        return R @ np.diag(self.principal[i]) @ R.T

    def to_dict(self, parents: bool = True, tip: bool = True) -> dict:
        """The rnea YAML description (M, A, G form), links in index order."""
        J = self.joint_homes()
        links = []
        for i in range(self.n):
            M = J[i] @ self.com[i]
            screw_j = (
                np.concatenate([self.axis[i], np.zeros(3)])
                if self.kinds[i] == "revolute"
                else np.concatenate([np.zeros(3), self.axis[i]])
            )
            A = lie.adjoint(lie.inv_se3(self.com[i])) @ screw_j  # the joint screw in {i}
            G = lie.spatial_inertia(self.mass[i], np.diag(self.principal[i]))
            link = {
                "name": f"b{i}",
                "joint": f"j{i}",
                "M": M.tolist(),
                "A": A.tolist(),
                "G": G.tolist(),
            }
            if parents:
                link["parent"] = "base" if self.parent[i] < 0 else f"b{self.parent[i]}"
            links.append(link)
        d = {"name": "tree", "gravity": self.gravity.tolist(), "links": links}
        if tip:
            d["tip"] = {"link": f"b{self.tip_link}", "M": (J[self.tip_link] @ self.tip).tolist()}
        return d

    def model(self) -> rnea.Model:
        return rnea.from_dict(self.to_dict())

    def dfs_order(self) -> list:
        """The links depth first from the base (children in increasing order): the order
        Pinocchio needs (its crba and aba take each subtree's joints as one block)."""
        out, stack = [], [i for i in range(self.n - 1, -1, -1) if self.parent[i] < 0]
        while stack:
            i = stack.pop()
            out.append(i)
            stack.extend(c for c in range(self.n - 1, i, -1) if self.parent[c] == i)
        return out

    def pinocchio(self):
        """(pin.Model, tip frame id, order): the same tree, joints at the joint frames,
        added depth first: Pinocchio's joint k is our link order[k] (to Pinocchio:
        x[..., order]; back: out[..., order] = y)."""
        import pinocchio as pin

        pm = pin.Model()
        pm.gravity = pin.Motion(self.gravity, np.zeros(3))
        order = self.dfs_order()
        ids = {}
        for i in order:
            parent = 0 if self.parent[i] < 0 else ids[self.parent[i]]
            joint = (
                pin.JointModelRevoluteUnaligned(self.axis[i])
                if self.kinds[i] == "revolute"
                else pin.JointModelPrismaticUnaligned(self.axis[i])
            )
            jid = pm.addJoint(parent, joint, pin.SE3(self.placement[i]), f"j{i}")
            ids[i] = jid
            inertia = pin.Inertia(self.mass[i], self.com[i][:3, 3].copy(), self.inertia_in_joint(i))
            pm.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        fid = pm.addFrame(
            pin.Frame("tip", ids[self.tip_link], 0, pin.SE3(self.tip), pin.FrameType.OP_FRAME)
        )
        return pm, fid, order


def _se3(rng, scale):
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def random_tree(seed: int, n: int, chain: bool = False) -> Tree:
    """A random tree of n links (``chain``: each link's parent the previous one)."""
    rng = np.random.default_rng(seed)
    parent = np.array([i - 1 if chain else int(rng.integers(-1, i)) for i in range(n)])
    placement = np.array([_se3(rng, 0.6) for _ in range(n)])
    axis = rng.standard_normal((n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    kinds = tuple(rng.choice(["revolute", "prismatic"], n, p=[0.7, 0.3]))
    mass = rng.uniform(0.3, 4.0, n)
    com = np.array([_se3(rng, 0.3) for _ in range(n)])
    box = rng.uniform(0.05, 0.5, (n, 3))
    principal = (
        mass[:, None]
        / 12.0
        * np.stack(
            [
                box[:, 1] ** 2 + box[:, 2] ** 2,
                box[:, 0] ** 2 + box[:, 2] ** 2,
                box[:, 0] ** 2 + box[:, 1] ** 2,
            ],
            axis=1,
        )
    )
    tip_link = int(rng.integers(0, n))
    tip = _se3(rng, 0.4)
    g = rng.standard_normal(3)
    return Tree(
        parent,
        placement,
        axis,
        kinds,
        mass,
        com,
        principal,
        tip_link,
        tip,
        rng.uniform(1.0, 12.0) * g / np.linalg.norm(g),
    )


# ---------------------------------------------------------------------------------------
# The chain-bits fixture: every output of the compiled core on chains, saved once with the
# code before trees (tests/data/chain_bits.npz) and compared bit for bit ever since.


def _generated_chain_models():
    """The random chains of the fixture as generated (scipy's expm and numpy's products:
    their last bits depend on the machine and library versions, hence CHAIN_MODELS)."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from random_chains import random_chain

    out = []
    for seed, n in ((11, 1), (12, 3), (13, 6), (14, 9)):
        ch = random_chain(seed, n)
        out.append(
            (f"chain{seed}", dict(M=ch.M, A=ch.A, G=ch.G, M_tip=ch.M_tip, gravity=ch.gravity))
        )
        rng = np.random.default_rng(seed)
        G = ch.G.copy()
        for i in range(0, n, 2):  # a frame off the centre of mass: the full product
            T = np.eye(4)
            T[:3, 3] = rng.uniform(-0.3, 0.3, 3)
            Ad = lie.adjoint(T)
            G[i] = Ad.T @ G[i] @ Ad
        out.append(
            (
                f"chain{seed}-terms",
                dict(
                    M=ch.M,
                    A=ch.A,
                    G=G,
                    M_tip=ch.M_tip,
                    gravity=ch.gravity,
                    armature=rng.uniform(0.01, 0.2, n),
                    viscous=rng.uniform(0, 0.5, n),
                    coulomb=rng.uniform(0, 2.0, n),
                    coulomb_velocity=rng.uniform(0.01, 0.5, n),
                ),
            )
        )
    return out


def _rigid(model):
    """``model`` without the joint friction its URDF's <dynamics> gave it after the fixture
    was made (the panda's and the double pendulum's): the fixture is of their rigid bodies
    and armature."""
    d = model.to_dict()
    for link in d["links"]:
        for key in (
            "viscous",
            "coulomb",
            "coulomb_velocity",
            "coulomb_pos",
            "coulomb_neg",
            "offset",
        ):
            link.pop(key, None)
    return rnea.from_dict(d)


def chain_bits_models():
    """(key, Model): the built-in robots and random chains, with and without joint terms
    and with general 6x6 inertias; the random chains' arrays read from CHAIN_MODELS."""
    # The built-ins the fixture has (a robot built in since has no pre-tree output).
    before = {k.split("/")[0] for k in np.load(CHAIN_BITS).files}
    out = [(name, _rigid(rnea.load_robot(name))) for name in rnea.builtin_names() if name in before]
    saved = np.load(CHAIN_MODELS)
    keys = sorted({k.split(":")[0] for k in saved.files}, key=lambda k: (len(k), k))
    for key in keys:
        arrays = {k.split(":")[1]: saved[k] for k in saved.files if k.split(":")[0] == key}
        out.append((key, rnea.Model(name="random", **arrays)))
    return out


def chain_bits_outputs(compiled=True) -> dict:
    """Every quantity on every chain_bits_models() model, keyed "model/quantity"."""
    out = {}
    for key, model in chain_bits_models():
        n = model.n
        rng = np.random.default_rng(len(key) * 7 + n)
        N = 67  # a whole SIMD lane block of 64 and a remainder
        q, qd, qdd = (rng.uniform(-2.5, 2.5, (N, n)) for _ in range(3))
        ftip = rng.normal(0, 3, (N, 6))
        r = rnea.newton_euler(model, q[:9], qd[:9], qdd[:9], ftip[:9], compiled=compiled)
        for f in ("tau", "T", "V", "Vdot", "F"):
            out[f"{key}/dump.{f}"] = getattr(r, f)
        out[f"{key}/tau"] = rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=compiled)
        out[f"{key}/tau.ftip0"] = rnea.inverse_dynamics(
            model, q, qd, qdd, ftip[0], compiled=compiled
        )
        out[f"{key}/mass"] = rnea.mass_matrix(model, q[:7], compiled=compiled)
        out[f"{key}/gravity"] = rnea.gravity_torques(model, q, compiled=compiled)
        out[f"{key}/bias"] = rnea.bias_torques(model, q, qd, compiled=compiled)
        out[f"{key}/tip"] = rnea.tip_torques(model, q, ftip, compiled=compiled)
        tau = out[f"{key}/tau"]
        out[f"{key}/forward"] = rnea.forward_dynamics(
            model, q[:20], qd[:20], tau[:20], ftip[:20], compiled=compiled
        )
        t = np.cumsum(rng.uniform(0.002, 0.01, 6)) - 0.002
        sim = rnea.simulate(
            model,
            t,
            rng.normal(0, 2, (6, n)),
            q[0],
            qd[0],
            dt=0.003,
            ftip=ftip[:6],
            compiled=compiled,
        )
        out[f"{key}/sim.q"] = sim.q
        out[f"{key}/sim.qd"] = sim.qd
        out[f"{key}/sim.qdd"] = sim.qdd
    return out


if __name__ == "__main__":  # regenerate the fixtures (models first, then their outputs)
    np.savez_compressed(
        CHAIN_MODELS,
        **{
            f"{key}:{name}": np.asarray(a, dtype=np.float64)
            for key, d in _generated_chain_models()
            for name, a in d.items()
        },
    )
    np.savez_compressed(CHAIN_BITS, **chain_bits_outputs())
