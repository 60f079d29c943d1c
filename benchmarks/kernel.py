"""The kernel target: rnea.inverse_dynamics on in-memory arrays vs Pinocchio's
rneaInParallel on the same robot and rows, at each thread count; plus the agreement of the
torques with Pinocchio and Modern Robotics, and Python-loop references for scale.
"""

from __future__ import annotations

import numpy as np

import rnea
from rnea.trajectory import sine_trajectory

from .common import best, have, section
from .references import mr_arguments, pinocchio_model

TARGET, GOAL = 4.0, 6.0


def bench_kernel(rep, model, N, thread_counts):
    section(f"kernel: {N:,} in-memory rows of {model.name}, threads {thread_counts}")
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=1)
    rnea.inverse_dynamics(model, q[:1000], qd[:1000], qdd[:1000])  # loads the kernel
    tau = rnea.inverse_dynamics(model, q, qd, qdd, threads=1)
    ours = {}
    for k in thread_counts:
        secs = best(lambda k=k: rnea.inverse_dynamics(model, q, qd, qdd, threads=k), 5)
        ours[k] = secs
        rep.add(
            f"kernel, {k} thread(s)", f"{N / secs / 1e6:.2f} M rows/s ({secs / N * 1e9:.0f} ns/row)"
        )
    pm = None
    if not have("pinocchio"):
        rep.note("Pinocchio is not installed (pip install pin): no kernel reference")
    else:
        pm = pinocchio_model(model)
        if pm is None:
            rep.note(f"{model.name} has joints Pinocchio's unaligned joints cannot express")
    if pm is not None:
        import pinocchio as pin

        pd = pm.createData()
        ref = np.array([pin.rnea(pm, pd, q[r], qd[r], qdd[r]) for r in range(1000)])
        rep.note(
            f"rnea and Pinocchio torques agree to "
            f"{np.abs(ref - tau[:1000]).max():.1e} N m on 1000 rows"
        )
        Q, V, A = (np.asfortranarray(x.T) for x in (q, qd, qdd))
        out = np.empty((model.n, N), order="F")
        for k in thread_counts:
            pool = pin.ModelPool(pm, k)
            pin.rneaInParallel(k, pool, Q[:, :1000], V[:, :1000], A[:, :1000], out[:, :1000])
            psecs = best(lambda k=k, pool=pool: pin.rneaInParallel(k, pool, Q, V, A, out), 5)
            ratio = psecs / ours[k]
            rep.add(
                f"kernel vs Pinocchio rneaInParallel, {k} thread(s)",
                f"{N / ours[k] / 1e6:.2f} M rows/s",
                f"{N / psecs / 1e6:.2f} M rows/s",
                f"{ratio:.2f}x faster",
                f">= {TARGET:.0f}x (goal {GOAL:.0f}x)",
                ratio >= TARGET,
            )
        rep.note(f"rneaInParallel agrees with rnea to {np.abs(out.T - tau).max():.1e} N m")
        loop_rows = min(N, 20_000)

        def loop():
            for r in range(loop_rows):
                pin.rnea(pm, pd, q[r], qd[r], qdd[r])

        lsecs = best(loop, 3)
        one = ours[min(ours)]
        rep.add(
            "kernel vs Pinocchio rnea in a Python loop",
            f"{one / N * 1e6:.3f} us/row",
            f"{lsecs / loop_rows * 1e6:.2f} us/row",
            f"{lsecs / loop_rows / (one / N):.0f}x",
        )
    if not have("modern_robotics"):
        rep.note("modern_robotics is not installed: no Modern Robotics reference")
        return
    import modern_robotics as mr

    Mlist, Glist, Slist = mr_arguments(model)
    g = np.asarray(model.gravity)
    rows = min(N, 300)
    mref = [None] * rows

    def mr_loop():
        for r in range(rows):
            mref[r] = mr.InverseDynamics(q[r], qd[r], qdd[r], g, np.zeros(6), Mlist, Glist, Slist)

    msecs = best(mr_loop, 2)
    one = ours[min(ours)]
    rep.add(
        f"kernel vs Modern Robotics InverseDynamics ({rows} rows)",
        f"{one / N * 1e6:.3f} us/row",
        f"{msecs / rows * 1e6:.0f} us/row",
        f"{msecs / rows / (one / N):.0f}x",
    )
    rep.note(
        f"rnea and Modern Robotics agree to "
        f"{np.abs(np.array(mref) - tau[:rows]).max():.1e} N m on {rows} rows"
    )
