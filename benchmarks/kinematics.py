"""The frame kinematics target (issue: "kinematics of 4 frames with Jacobians within 2x of
ID"): rnea.frame_jacobians of four frames of panda beside rnea.inverse_dynamics of the same
rows, and the other frame quantities (poses, twists, accelerations, the centroidal
momentum matrix) beside it; plus Pinocchio's joint Jacobians of the frames' joints in a
Python loop for scale. Each pair is timed interleaved (common.best_interleaved).
"""

from __future__ import annotations

import numpy as np

import rnea

from .common import best, best_interleaved, section
from .references import pinocchio_reference

ROBOT = "panda"
FRAMES = ["panda_link3", "panda_link5", "panda_hand", "panda_hand_tcp"]


def bench_kinematics(rep, N, thread_counts):
    """At 10 000 rows (the Jacobians, 13 MB, fit in a server's last-level cache) and at N
    (more rows: writing the Jacobians, 1344 bytes a row against the torques' 56, is then
    bound by memory bandwidth)."""
    model = rnea.load_robot(ROBOT)
    sizes = sorted({min(N, 10_000), N})
    section(
        f"kinematics: {sizes} in-memory rows of {model.name}, 4 frames, threads {thread_counts}"
    )
    rng = np.random.default_rng(0)
    q_all, qd_all, qdd_all = (rng.uniform(-1, 1, (N, model.n)) for _ in range(3))
    rnea.frame_jacobians(model, q_all[:100], FRAMES)  # the core model made once
    for rows in sizes:
        q, qd, qdd = q_all[:rows], qd_all[:rows], qdd_all[:rows]
        for k in thread_counts:
            _bench_rows(rep, model, q, qd, qdd, k)
    _bench_pinocchio(rep, model, q_all)


def _bench_rows(rep, model, q, qd, qdd, k):
    N = len(q)
    t = best_interleaved(
        {
            "ID": lambda: rnea.inverse_dynamics(model, q, qd, qdd, threads=k),
            "J": lambda: rnea.frame_jacobians(model, q, FRAMES, threads=k),
            "poses": lambda: rnea.frame_placements(model, q, FRAMES, threads=k),
            "twists": lambda: rnea.frame_velocities(model, q, qd, FRAMES, threads=k),
            "accelerations": lambda: rnea.frame_accelerations(model, q, qd, qdd, FRAMES, threads=k),
            "CMM": lambda: rnea.centroidal_map(model, q, threads=k),
        },
        5,
    )
    ratio = t["J"] / t["ID"]
    rep.add(
        f"frame_jacobians of 4 frames vs inverse_dynamics, {N:,} rows, {k} thread(s)",
        f"{t['J'] / N * 1e9:.0f} ns/row",
        f"{t['ID'] / N * 1e9:.0f} ns/row",
        f"{ratio:.2f}x",
        "<= 2x" if N <= 10_000 else "",
        ratio <= 2.0 if N <= 10_000 else None,
    )
    for name in ("poses", "twists", "accelerations", "CMM"):
        what = "centroidal_map" if name == "CMM" else "4 frames"
        rep.add(
            f"{name} ({what}) vs inverse_dynamics, {N:,} rows, {k} thread(s)",
            f"{t[name] / N * 1e9:.0f} ns/row",
            f"{t['ID'] / N * 1e9:.0f} ns/row",
            f"{t[name] / t['ID']:.2f}x",
        )


def _bench_pinocchio(rep, model, q):
    """Pinocchio's computeJointJacobians and four getJointJacobian (the frames' joints) per
    row in a Python loop (its only batch API), for scale."""
    pm = pinocchio_reference(rep, model, "frame Jacobian")
    if pm is None:
        return
    import pinocchio as pin

    pd = pm.createData()
    joints = [3, 5, 7, 7]  # the joints of FRAMES' links
    rows = min(len(q), 5_000)

    def loop():
        for r in range(rows):
            pin.computeJointJacobians(pm, pd, q[r])
            for j in joints:
                pin.getJointJacobian(pm, pd, j, pin.LOCAL)

    secs = best(loop, 3) / rows
    one = best(lambda: rnea.frame_jacobians(model, q[:rows], FRAMES, threads=1), 3) / rows
    rep.add(
        f"frame_jacobians of 4 frames vs Pinocchio's in a Python loop, {rows:,} rows, 1 thread",
        f"{one * 1e9:.0f} ns/row",
        f"{secs * 1e9:.0f} ns/row",
        f"{secs / one:.1f}x faster",
    )
