"""Write tests/data/dh_rtb.json: the Robotics Toolbox's DH Puma560 and modified-DH Panda, and
a random arm of revolute and prismatic joints in either convention, as rnea ``dh:``/``mdh:``
rows, with the toolbox's rne, inertia, gravload, fkine_all at a few
random states, the reference values of tests/test_dh.py.

roboticstoolbox-python (Peter Corke et al., MIT licence) is not a dependency of rnea; run
this in a separate environment:

    python3 -m venv /tmp/rtbvenv && /tmp/rtbvenv/bin/pip install roboticstoolbox-python
    /tmp/rtbvenv/bin/python tests/data/dh_rtb_generate.py

(written with roboticstoolbox-python 1.5.0). Each robot's references come twice: ``rigid``
with the motor inertia Jm and the friction B, Tc removed (the rigid links alone), and
``motor`` as the toolbox's rne computes them by default (with G^2 Jm qdd and the friction
G^2 B qd + |G| Tc). The joint velocities are at least 0.3 rad/s in magnitude, where rnea's
smoothed Coulomb term tanh(qd / 0.01) is 1 to the last bit. rne is checked against the
toolbox's own pure-Python rne_python (the two must agree), and the tip wrench fext is given
for the Puma560 (no tool: it acts at the last DH frame, which is rnea's {n+1}).
"""

import json
import sys
from pathlib import Path

import numpy as np
import roboticstoolbox as rtb

N = 4  # states per robot
SEED = 20261224


def rows(robot) -> list[dict]:
    """The robot's links as rnea DH rows (theta or d at q = 0 include the joint offset)."""
    out = []
    for link in robot.links:
        prismatic = link.isprismatic
        row = {
            "a": float(link.a),
            "alpha": float(link.alpha),
            "d": float(link.offset if prismatic else link.d),
            "theta": float(link.theta if prismatic else link.offset),
            "type": "P" if prismatic else "R",
            "mass": float(link.m),
            "com": [float(x) for x in np.ravel(link.r)],
            "inertia": np.asarray(link.I, dtype=float).tolist(),
        }
        if link.Jm or link.B or np.any(link.Tc):
            row.update(
                Jm=float(link.Jm),
                G=float(link.G),
                B=float(link.B),
                Tc=[float(x) for x in np.ravel(link.Tc)],
            )
        if link.qlim is not None:
            row["qlim"] = [float(x) for x in link.qlim]
        out.append(row)
    return out


def rigid(robot):
    """A copy without motor inertia or friction."""
    r = robot.nofriction(coulomb=True, viscous=True)
    for link in r.links:
        link.Jm = 0.0
    return r


def references(robot, q, qd, qdd, fext=None) -> dict:
    tau = np.array([robot.rne(q[k], qd[k], qdd[k], fext=fext) for k in range(len(q))])
    tau_py = np.asarray(robot.rne_python(q, qd, qdd, fext=fext)).reshape(tau.shape)
    gap = np.abs(tau - tau_py).max() / max(1.0, np.abs(tau).max())
    if gap > 1e-10:
        sys.exit(f"{robot.name}: rne and rne_python differ by {gap:.3g} (relative)")
    return {
        "tau": tau.tolist(),
        "M": [np.asarray(robot.inertia(q[k])).tolist() for k in range(len(q))],
        "gravload": [np.asarray(robot.gravload(q[k])).tolist() for k in range(len(q))],
    }


def robot_entry(robot, key: str, rng, fext=None) -> dict:
    n = robot.n
    lo, hi = robot.qlim
    q = rng.uniform(lo, hi, (N, n))
    qd = rng.uniform(0.3, 2.0, (N, n)) * rng.choice([-1.0, 1.0], (N, n))
    qdd = rng.uniform(-3.0, 3.0, (N, n))
    entry = {
        "name": robot.name,
        key: rows(robot),
        "base": np.asarray(robot.base.A).tolist(),
        "tool": np.asarray(robot.tool.A).tolist(),
        "gravity": np.asarray(robot.gravity, dtype=float).tolist(),
        "q": q.tolist(),
        "qd": qd.tolist(),
        "qdd": qdd.tolist(),
        # each link's DH frame and the tool frame in {0}, (N, n + 1, 4, 4)
        "fkine_all": [
            [*[T.A.tolist() for T in robot.fkine_all(q[k])][1:], robot.fkine(q[k]).A.tolist()]
            for k in range(N)
        ],
        "rigid": references(rigid(robot), q, qd, qdd),
        "motor": references(robot, q, qd, qdd),
    }
    if fext is not None:
        entry["fext"] = list(fext)
        entry["rigid_fext_tau"] = references(rigid(robot), q, qd, qdd, fext=fext)["tau"]
    return entry


def random_robot(modified: bool, rng):
    """A 5-joint arm of revolute and prismatic joints with random parameters (angles off
    right angles, joint offsets, products of inertia, motor terms with a negative gear
    ratio and asymmetric Coulomb friction), a base and a tool pose, and tilted gravity."""
    from spatialmath import SE3

    R, P = (rtb.RevoluteMDH, rtb.PrismaticMDH) if modified else (rtb.RevoluteDH, rtb.PrismaticDH)
    links = []
    for j, kind in enumerate("RPRRP"):
        L = rng.normal(size=(3, 3))
        dyn = {
            "m": float(rng.uniform(0.5, 5.0)),
            "r": rng.uniform(-0.2, 0.2, 3).tolist(),
            "I": (L @ L.T * 0.02 + np.eye(3) * 0.01).tolist(),
            "Jm": float(rng.uniform(1e-5, 3e-4)),
            "G": float(rng.uniform(20, 100) * (-1 if j == 2 else 1)),
            "B": float(rng.uniform(1e-4, 2e-3)),
            "Tc": [float(rng.uniform(0.01, 0.4)), -float(rng.uniform(0.01, 0.4))],
        }
        a, alpha = float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-np.pi, np.pi))
        if kind == "R":
            links.append(
                R(
                    d=float(rng.uniform(-0.3, 0.3)),
                    a=a,
                    alpha=alpha,
                    offset=float(rng.uniform(-1, 1)),
                    qlim=[-np.pi, np.pi],
                    **dyn,
                )
            )
        else:
            links.append(
                P(
                    theta=float(rng.uniform(-1, 1)),
                    a=a,
                    alpha=alpha,
                    offset=float(rng.uniform(-0.2, 0.2)),
                    qlim=[-0.5, 0.5],
                    **dyn,
                )
            )
    base = SE3(0.1, -0.2, 0.3) * SE3.RPY(0.3, -0.5, 1.1)
    tool = SE3(0.02, 0.05, 0.12) * SE3.RPY(-0.7, 0.2, 0.4)
    name = "random_mdh" if modified else "random_dh"
    robot = rtb.DHRobot(links, name=name, base=base, tool=tool)
    robot.gravity = [0.8, -1.5, -9.6]
    return robot


def main():
    rng = np.random.default_rng(SEED)
    data = {
        "generator": f"tests/data/dh_rtb_generate.py, roboticstoolbox-python {rtb.__version__}",
        "licence": "reference values of roboticstoolbox-python (MIT licence, Peter Corke)",
        "puma560": robot_entry(
            rtb.models.DH.Puma560(), "dh", rng, fext=[10.0, -5.0, 20.0, 1.0, -2.0, 0.5]
        ),
        "panda": robot_entry(rtb.models.DH.Panda(), "mdh", rng),
        "random_dh": robot_entry(random_robot(False, rng), "dh", rng),
        "random_mdh": robot_entry(random_robot(True, rng), "mdh", rng),
    }
    out = Path(__file__).with_name("dh_rtb.json")
    out.write_text(json.dumps(data) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
