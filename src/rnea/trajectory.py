"""Smooth test trajectories: sines with exact derivatives, and a CSV writer for them.

One generator shared by the examples, the benchmarks and the tests, so that they all move
the robots the same way::

    from rnea.trajectory import sine_trajectory, write_csv
    t, q, qd, qdd = sine_trajectory(6, rows=200)          # dt = 0.01 s, seed 0
    write_csv("ur5_trajectory.csv", t, q, qd, qdd)

Joint j follows q_j(t) = a_j sin(2 pi f_j t + phi_j), with amplitude a_j in [0.3, 1.0),
frequency f_j in [0.2, 0.8) Hz and phase phi_j in [0, 2 pi), drawn from ``seed``. qd and qdd
are differentiated exactly, so the table is self-consistent (``rnea derive`` recovers them,
``rnea simulate`` under its torques retraces it).
"""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = ["sine_trajectory", "trajectory_header", "write_csv"]


def sine_trajectory(n: int, rows: int, dt: float = 0.01, seed: int = 0, start: int = 0):
    """Rows ``start .. start + rows`` of a smooth motion of ``n`` joints.

    Returns ``(t, q, qd, qdd)``: ``t`` of shape (rows,) equal to ``(start + k) * dt``, and
    three (rows, n) arrays. The joints' amplitudes, frequencies and phases depend on ``n``
    and ``seed`` only, so consecutive blocks (``start = 0, B, 2B, ...``) join into the same
    trajectory as one call: large files can be written a block at a time.
    """
    rng = np.random.default_rng(seed)
    # The draws and the arithmetic keep the order of the examples' original generator:
    # examples/*_trajectory.csv are byte-identical to what this writes.
    a = rng.uniform(0.3, 1.0, n)
    f = rng.uniform(0.2, 0.8, n)
    phi = rng.uniform(0, 2 * math.pi, n)
    t = np.arange(start, start + rows) * dt
    arg = 2 * math.pi * f * t[:, None] + phi
    w = 2 * math.pi * f
    return t, a * np.sin(arg), a * w * np.cos(arg), -a * w * w * np.sin(arg)


def trajectory_header(n: int) -> list[str]:
    """The column names ``t, q1..qn, qd1..qdn, qdd1..qddn`` that ``rnea torques`` reads."""
    return ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]


def write_csv(path, t, q, qd, qdd, *, append: bool = False) -> None:
    """Write ``t, q1..qn, qd1..qdn, qdd1..qddn`` to the CSV file ``path``.

    Each value is written in Python's shortest round-trip form (``repr``), so the file reads
    back to exactly these floats. With ``append``, the rows are added to an existing file
    without a header (to write a long trajectory block by block).
    """
    q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
    table = np.column_stack([np.asarray(t, dtype=float), q, qd, qdd])
    with open(os.fspath(path), "a" if append else "w") as f:
        if not append:
            f.write(",".join(trajectory_header(q.shape[1])) + "\n")
        # Blocks bound the memory of the text while keeping Python's per-row overhead low.
        for lo in range(0, len(table), 65536):
            block = table[lo : lo + 65536].tolist()
            f.write("".join(",".join(map(repr, row)) + "\n" for row in block))
