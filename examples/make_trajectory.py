"""Write a smooth example trajectory for a robot: t, q1..qn, qd1..qdn, qdd1..qddn.

Each joint follows q_j(t) = a_j sin(2 pi f_j t + phi_j) with velocities and accelerations
differentiated exactly, so the table is self-consistent (useful for `rnea derive` too).

    python examples/make_trajectory.py ur5 -o examples/ur5_trajectory.csv --rows 200
"""

import argparse
import math

import numpy as np

import rnea


def trajectory(n: int, rows: int, dt: float, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.arange(rows) * dt
    a = rng.uniform(0.3, 1.0, n)
    f = rng.uniform(0.2, 0.8, n)
    phi = rng.uniform(0, 2 * math.pi, n)
    arg = 2 * math.pi * f * t[:, None] + phi
    w = 2 * math.pi * f
    return t, a * np.sin(arg), a * w * np.cos(arg), -a * w * w * np.sin(arg)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robot")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--rows", type=int, default=200)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    n = rnea.load_robot(args.robot).n
    t, q, qd, qdd = trajectory(n, args.rows, args.dt, args.seed)
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]
    with open(args.output, "w") as f:
        f.write(",".join(header) + "\n")
        for r in range(args.rows):
            f.write(",".join(repr(float(x)) for x in (t[r], *q[r], *qd[r], *qdd[r])) + "\n")


if __name__ == "__main__":
    main()
