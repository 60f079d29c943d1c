"""Closed-loop mechanisms for tests/test_loops.py, as rnea descriptions (dicts) with their
independent references: the planar four-bar's closed form (loop closure in complex
numbers, torques by virtual power), and a parallel-jaw gripper.

Links are planar rods in the xy plane (joints about z, gravity along -y), each link frame
{i} at the rod's centre of mass with x along the rod; a joint's home angle is 0 at the
assembled pose the description is written at.
"""

from __future__ import annotations

import numpy as np

import rnea

G_Y = 9.81
RATIO = 0.1


def _pose(x, y, angle) -> list:
    c, s = np.cos(angle), np.sin(angle)
    return [[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1]]


def _frame(x) -> list:
    return [[1, 0, 0, x], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]


def rod(name, joint, start, angle, length, mass, parent=None, com=0.5) -> dict:
    """A rod from ``start`` (its joint, about z) at ``angle`` in {0}, centre of mass at
    ``com`` of its length."""
    r = com * length
    c = np.asarray(start) + r * np.array([np.cos(angle), np.sin(angle)])
    link = {
        "name": name,
        "joint": joint,
        "M": _pose(c[0], c[1], angle),
        "A": [0, 0, 1, 0, r, 0],  # about z through (-r, 0, 0) in {i}: v = -w x p
        "mass": mass,
        "inertia": [0.01 * mass, mass * length**2 / 12, mass * length**2 / 12 + 0.002],
    }
    if parent is not None:
        link["parent"] = parent
    return link


class FourBar:
    """Ground pivots O = (0, 0) and C = (d, 0); crank OA (l1), coupler AB (l2), rocker CB
    (l3); masses m, centres of mass at r = com x length from each rod's first joint."""

    l1, l2, l3, d = 0.3, 1.0, 0.8, 1.0
    m = (1.0, 2.0, 1.5)
    com = (0.5, 0.4, 0.6)
    theta0 = 1.0  # the crank's angle at home

    def closure(self, theta):
        """(phi2, phi3): the coupler's and rocker's angles in {0} for crank angles theta
        (the assembly mode with B above the line AC)."""
        A = self.l1 * np.exp(1j * theta)
        C = self.d + 0j
        AC = C - A
        dist = np.abs(AC)
        # B on the circles |B - A| = l2, |B - C| = l3
        along = (self.l2**2 - self.l3**2 + dist**2) / (2 * dist)
        h = np.sqrt(self.l2**2 - along**2)
        u = AC / dist
        B = A + along * u + h * 1j * u
        return np.angle(B - A), np.angle(B - C)

    def home(self):
        return (self.theta0, *self.closure(self.theta0))

    def motion(self, theta, w1, a1):
        """Absolute angles, rates and accelerations (3 each, (N,)) of the three rods."""
        p2, p3 = self.closure(theta)
        e1, e2, e3 = np.exp(1j * theta), np.exp(1j * p2), np.exp(1j * p3)
        l1, l2, l3 = self.l1, self.l2, self.l3
        # l1 w1 i e1 + l2 w2 i e2 - l3 w3 i e3 = 0: real and imaginary parts, for w2, w3
        M = np.stack(
            [np.stack([(1j * l2 * e2).real, (-1j * l3 * e3).real], -1),
             np.stack([(1j * l2 * e2).imag, (-1j * l3 * e3).imag], -1)], -2
        )  # fmt: skip
        rhs = -l1 * w1 * 1j * e1
        w2, w3 = np.linalg.solve(M, np.stack([rhs.real, rhs.imag], -1)[..., None])[..., 0].T
        # l1 (i a1 - w1^2) e1 + l2 (i a2 - w2^2) e2 - l3 (i a3 - w3^2) e3 = 0
        rhs = -(l1 * (1j * a1 - w1**2) * e1 - l2 * w2**2 * e2 + l3 * w3**2 * e3)
        a2, a3 = np.linalg.solve(M, np.stack([rhs.real, rhs.imag], -1)[..., None])[..., 0].T
        return (theta, p2, p3), (w1, w2, w3), (a1, a2, a3)

    def torque_and_pin_force(self, theta, w1, a1):
        """(tau (N,) at the crank, F (N, 2): the coupler's force on the rocker at B, in {0}),
        by virtual power and the two rods' moment balances."""
        (t1, p2, p3), (w1, w2, w3), (a1, a2, a3) = self.motion(theta, w1, a1)
        l1, l2, l3 = self.l1, self.l2, self.l3
        r1, r2, r3 = (c * x for c, x in zip(self.com, (l1, l2, l3)))
        m1, m2, m3 = self.m
        inertia = [m * x**2 / 12 + 0.002 for m, x in zip(self.m, (l1, l2, l3))]
        e1, e2, e3 = np.exp(1j * t1), np.exp(1j * p2), np.exp(1j * p3)

        def acc(r, w, a, e):
            return r * (1j * a - w**2) * e

        c_acc = [
            acc(r1, w1, a1, e1),
            acc(l1, w1, a1, e1) + acc(r2, w2, a2, e2),
            acc(r3, w3, a3, e3),
        ]
        # velocity ratios at w1 = 1
        _, (_, k2, k3), _ = self.motion(theta, np.ones_like(w1), np.zeros_like(w1))
        c_vel = [r1 * 1j * e1, l1 * 1j * e1 + r2 * k2 * 1j * e2, r3 * k3 * 1j * e3]
        g = -1j * G_Y
        tau = 0.0
        for m, I, ca, cv, alpha, k in zip(
            (m1, m2, m3), inertia, c_acc, c_vel, (a1, a2, a3), (1.0, k2, k3)
        ):
            f = m * (ca - g)
            tau = tau + (f.conjugate() * cv).real + I * alpha * k

        def cross(a, b):
            return (a.conjugate() * b).imag

        B = self.d + l3 * e3
        A = l1 * e1
        c2, c3 = A + r2 * e2, self.d + r3 * e3
        # rocker about C: (B - C) x F = I3 a3 + (c3 - C) x m3 (a3 - g)
        # coupler about A: (B - A) x (-F) = I2 a2 + (c2 - A) x m2 (a2 - g)
        rows = np.stack(
            [np.stack([-(B - self.d).imag, (B - self.d).real], -1),
             np.stack([(B - A).imag, -(B - A).real], -1)], -2
        )  # fmt: skip
        rhs = np.stack(
            [inertia[2] * a3 + cross(c3 - self.d, m3 * (c_acc[2] - g)),
             inertia[1] * a2 + cross(c2 - A, m2 * (c_acc[1] - g))], -1
        )  # fmt: skip
        F = np.linalg.solve(rows, rhs[..., None])[..., 0]
        return tau, F

    def tree(self) -> dict:
        """Crank and rocker on the base, the coupler on the crank; the loop a point between
        the coupler's end and the rocker's end."""
        t1, p2, p3 = self.home()
        A = (self.l1 * np.cos(t1), self.l1 * np.sin(t1))
        links = [
            rod("crank", "crank", (0, 0), t1, self.l1, self.m[0], com=self.com[0]),
            rod("coupler", "elbow", A, p2, self.l2, self.m[1], com=self.com[1]),
            rod("rocker", "rocker", (self.d, 0), p3, self.l3, self.m[2], "base", self.com[2]),
        ]
        return {
            "name": "four-bar",
            "gravity": [0, -G_Y, 0],
            "links": links,
            "frames": [
                {
                    "name": "coupler_end",
                    "link": "coupler",
                    "M": _frame((1 - self.com[1]) * self.l2),
                },
                {"name": "rocker_end", "link": "rocker", "M": _frame((1 - self.com[2]) * self.l3)},
            ],
            "loops": [{"name": "pin", "type": "point", "a": "coupler_end", "b": "rocker_end"}],
            "independent": ["crank"],
        }

    def chain(self, kind: str = "hinge") -> dict:
        """Crank, coupler and rocker as one serial chain from O; the rocker's end closed on
        the ground pivot C (a frame on the base) by a hinge about z, or (``weld``) a fourth
        joint at C closed by a weld on the base."""
        t1, p2, p3 = self.home()
        A = np.array([self.l1 * np.cos(t1), self.l1 * np.sin(t1)])
        B = A + self.l2 * np.array([np.cos(p2), np.sin(p2)])
        back = p3 + np.pi  # from B to C
        links = [
            rod("crank", "crank", (0, 0), t1, self.l1, self.m[0], com=self.com[0]),
            rod("coupler", "elbow", A, p2, self.l2, self.m[1], com=self.com[1]),
            rod("rocker", "knee", B, back, self.l3, self.m[2], com=1 - self.com[2]),
        ]
        end = _frame(self.com[2] * self.l3)  # C, in the rocker's frame
        d = {
            "name": "four-bar-chain",
            "gravity": [0, -G_Y, 0],
            "links": links,
            "frames": [
                {"name": "ground", "link": "base", "M": _pose(self.d, 0, back)},
                {"name": "rocker_end", "link": "rocker", "M": end},
            ],
            "independent": ["crank"],
        }
        if kind == "hinge":
            d["loops"] = [
                {"name": "c", "type": "hinge", "a": "ground", "b": "rocker_end", "axis": [0, 0, 1]}
            ]
        else:
            stub = rod("stub", "ankle", (self.d, 0), back, 0.2, 0.5, "rocker", 0.5)
            stub["M"] = _pose(self.d, 0, back)
            stub["A"] = [0, 0, 1, 0, 0, 0]
            links.append(stub)
            d["frames"][1] = {"name": "rocker_end", "link": "stub", "M": _frame(0)}
            d["loops"] = [{"name": "c", "type": "weld", "a": "ground", "b": "rocker_end"}]
        return d


def random_mechanism(seed: int, kind: str):
    """A random spatial chain (revolute and prismatic joints about arbitrary axes) whose
    last link is closed on the base by a ``kind`` loop, assembled at a random pose q* where
    the dependent joints are well conditioned (the smallest singular value of the loop's
    Jacobian in them over 0.3 of the largest): (description, tree (its Pinocchio twin:
    tests/tree_models.Tree), q*, frame a's pose in its joint frame, frame b's in {0}, the
    hinge axis in a)."""
    from tree_models import random_tree

    from rnea.model import lie

    n = {"point": 4, "hinge": 6, "weld": 7}[kind]
    tree = random_tree(seed, n, chain=True)
    rng = np.random.default_rng(seed + 100)
    for _ in range(1000):
        q_star = rng.uniform(-1.0, 1.0, n)
        Fa = np.eye(4)
        Fa[:3, :3] = lie.exp_se3(np.r_[rng.standard_normal(3), 0, 0, 0])[:3, :3]
        Fa[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        T = np.eye(4)
        for i in range(n):
            screw = (
                np.r_[tree.axis[i], 0, 0, 0]
                if tree.kinds[i] == "revolute"
                else np.r_[0, 0, 0, tree.axis[i]]
            )
            T = T @ tree.placement[i] @ lie.exp_twist(screw, q_star[i])
        Fb = T @ Fa  # b on the base where a is at q*
        d = tree.to_dict(tip=False)
        d["frames"] = [
            {"name": "a", "link": f"b{n - 1}", "M": (lie.inv_se3(tree.com[n - 1]) @ Fa).tolist()},
            {"name": "b", "link": "base", "M": Fb.tolist()},
        ]
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        loop = {"name": "close", "type": kind, "a": "a", "b": "b"}
        if kind == "hinge":
            loop["axis"] = axis.tolist()
        d["loops"] = [loop]
        d["independent"] = ["j0"]
        d["actuated"] = [f"j{n - 1}"]  # a dependent joint drives the mechanism
        J = rnea.frame_jacobians(rnea.from_dict(d), q_star, "a", "aligned")[:, 1:]
        rows = {"point": J[3:], "weld": J}.get(kind)
        if kind == "hinge":
            e = np.linalg.svd((Fa[:3, :3] @ axis)[None])[2][1:]  # across the axis, in {0}
            rows = np.r_[e @ J[:3], J[3:]]
        s = np.linalg.svd(rows, compute_uv=False)
        if s[-1] > RATIO * s[0]:
            return d, tree, q_star, Fa, Fb, axis
    raise AssertionError("no well-conditioned pose")


class Gripper:
    """A parallel-jaw gripper: a crank (a disc about z at the palm's centre, the actuated
    joint) drives two jaws sliding along x, at y = +h and y = -h, by a rod each from pins
    at +r and -r on the crank (two slider-cranks, point-symmetric); each rod's end is
    closed on its jaw's pin by a point loop. Planar, gravity off."""

    r, L, h = 0.02, 0.06, 0.03
    masses = (0.05, 0.01, 0.1)  # crank, each rod, each jaw (kg)

    @property
    def x0(self) -> float:
        return self.r + np.sqrt(self.L**2 - self.h**2)

    def jaw(self, theta):
        """(x_a, dx_a/dtheta): jaw a's pin along x (jaw b's is -x_a)."""
        y = self.h - self.r * np.sin(theta)
        s = np.sqrt(self.L**2 - y**2)
        return self.r * np.cos(theta) + s, -self.r * np.sin(theta) + y * self.r * np.cos(theta) / s

    def description(self) -> dict:
        r, L, h, x0 = self.r, self.L, self.h, self.x0
        phi = np.arctan2(h, x0 - r)
        mc, mr, mj = self.masses
        links = [
            {"name": "crank", "joint": "crank", "M": _pose(0, 0, 0), "A": [0, 0, 1, 0, 0, 0],
             "mass": mc, "inertia": [1e-5, 1e-5, mc * r**2 / 2]},
            rod("rod_a", "pin_a", (r, 0), phi, L, mr, "crank"),
            {"name": "jaw_a", "joint": "slide_a", "parent": "base", "M": _pose(x0, h, 0),
             "A": [0, 0, 0, 1, 0, 0], "mass": mj, "inertia": [1e-5, 1e-5, 1e-5]},
            rod("rod_b", "pin_b", (-r, 0), phi + np.pi, L, mr, "crank"),
            {"name": "jaw_b", "joint": "slide_b", "parent": "base", "M": _pose(-x0, -h, 0),
             "A": [0, 0, 0, 1, 0, 0], "mass": mj, "inertia": [1e-5, 1e-5, 1e-5]},
        ]  # fmt: skip
        return {
            "name": "gripper",
            "gravity": [0, 0, 0],
            "links": links,
            "frames": [
                {"name": "rod_a_end", "link": "rod_a", "M": _frame(L / 2)},
                {"name": "rod_b_end", "link": "rod_b", "M": _frame(L / 2)},
            ],
            "loops": [
                {"name": "a", "type": "point", "a": "rod_a_end", "b": "jaw_a"},
                {"name": "b", "type": "point", "a": "rod_b_end", "b": "jaw_b"},
            ],
            "actuated": ["crank"],
        }
