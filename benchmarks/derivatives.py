"""The derivatives target: rnea.id_derivatives (d tau / d q, d qd, d qdd) per row on in-memory
rows vs Pinocchio's computeRNEADerivatives called from a Python loop (its only batch API),
beside the cost of the same call on an empty Pinocchio model (the loop's and binding's
overhead alone); plus the agreement of the two.
"""

from __future__ import annotations

import numpy as np

import rnea
from rnea.trajectory import sine_trajectory

from .common import best, section
from .references import pinocchio_reference


def bench_derivatives(rep, model, N, thread_counts):
    section(f"derivatives: {N:,} in-memory rows of {model.name}, threads {thread_counts}")
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=1)
    d = rnea.id_derivatives(model, q[:1000], qd[:1000], qdd[:1000])  # loads the kernel
    ours = {}
    for k in thread_counts:
        secs = best(lambda k=k: rnea.id_derivatives(model, q, qd, qdd, threads=k), 3)
        ours[k] = secs
        rep.add(f"id_derivatives, {k} thread(s)", f"{secs / N * 1e9:.0f} ns/row")
    pm = pinocchio_reference(rep, model, "derivatives")
    if pm is None:
        return
    import pinocchio as pin

    pd = pm.createData()
    rows = min(N, 20_000)
    worst = 0.0
    for r in range(200):
        ref = pin.computeRNEADerivatives(pm, pd, q[r], qd[r], qdd[r])
        for a, b in zip(ref, (d.dtau_dq[r], d.dtau_dqd[r], d.dtau_dqdd[r])):
            a = np.array(a)
            if a is ref[2]:
                a = np.triu(a) + np.triu(a, 1).T
            worst = max(worst, float(np.abs(a - b).max() / max(1.0, np.abs(a).max())))
    rep.note(f"rnea and Pinocchio derivatives agree to {worst:.1e} (relative) on 200 rows")

    def loop():
        for r in range(rows):
            pin.computeRNEADerivatives(pm, pd, q[r], qd[r], qdd[r])

    empty = pin.Model()
    ed = empty.createData()
    z = np.zeros(0)

    def empty_loop():
        for _ in range(rows):
            pin.computeRNEADerivatives(empty, ed, z, z, z)

    psecs = best(loop, 3) / rows
    esecs = best(empty_loop, 3) / rows
    one = ours[1] / N if 1 in ours else ours[min(ours)] / N
    rep.add(
        "id_derivatives vs Pinocchio computeRNEADerivatives in a Python loop, 1 thread",
        f"{one * 1e9:.0f} ns/row",
        f"{psecs * 1e9:.0f} ns/row (empty call {esecs * 1e9:.0f} ns)",
        f"{psecs / one:.1f}x faster",
        "> 1x",
        psecs > one,
    )
    rep.add(
        "id_derivatives vs Pinocchio minus its empty call, 1 thread",
        f"{one * 1e9:.0f} ns/row",
        f"{(psecs - esecs) * 1e9:.0f} ns/row",
        f"{(psecs - esecs) / one:.1f}x",
    )
