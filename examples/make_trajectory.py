"""Write a smooth example trajectory for a robot: t, q1..qn, qd1..qdn, qdd1..qddn.

Each joint follows q_j(t) = a_j sin(2 pi f_j t + phi_j) with velocities and accelerations
differentiated exactly, so the table is self-consistent (useful for `rnea derive` too).
The generator is rnea.trajectory.sine_trajectory, shared with the tests and benchmarks.

    python examples/make_trajectory.py ur5 -o examples/ur5_trajectory.csv --rows 200
"""

import argparse

import rnea
from rnea.trajectory import sine_trajectory, write_csv


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robot")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--rows", type=int, default=200)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    n = rnea.load_robot(args.robot).n
    write_csv(args.output, *sine_trajectory(n, args.rows, args.dt, args.seed))


if __name__ == "__main__":
    main()
