"""The algorithms target: M(q) by the CRBA and forward dynamics by the ABA against inverse
dynamics (the Newton-Euler recursion) on the same rows, and against Pinocchio's crba (in a
Python loop, beside the cost of an empty call from the same loop) and abaInParallel (at
the same thread count); and a 10 s simulation at 1 kHz (RK4, dt 1 ms, 10001 stamps).
"""

from __future__ import annotations

import time

import numpy as np

import rnea
from rnea.trajectory import sine_trajectory

from .common import best, best_interleaved, section
from .references import pinocchio_reference

#: Targets: M / ID and FD / ID per row (ratios of times), rnea vs Pinocchio's ABA, and the
#: seconds of compute of the simulation.
M_PER_ID, FD_PER_ID, VS_PINOCCHIO, SIMULATE_SECONDS = 1.5, 2.5, 4.0, 0.1


def bench_algorithms(rep, model, N, threads):
    section(f"algorithms: {N:,} in-memory rows of {model.name}, {threads} thread(s)")
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=1)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, threads=threads)
    rnea.mass_matrix(model, q[:1000])  # the first calls, outside the timings
    rnea.forward_dynamics(model, q[:1000], qd[:1000], tau[:1000])
    out = rnea.mass_matrix(model, q, threads=threads)
    secs = best_interleaved(
        {
            "ID": lambda: rnea.inverse_dynamics(model, q, qd, qdd, threads=threads),
            "M": lambda: rnea.mass_matrix(model, q, threads=threads),
            "M out": lambda: rnea.mass_matrix(model, q, out=out, threads=threads),
            "FD": lambda: rnea.forward_dynamics(model, q, qd, tau, threads=threads),
        },
        7,
    )
    per = {k: v / N for k, v in secs.items()}
    rep.add("inverse dynamics (RNEA)", f"{per['ID'] * 1e9:.0f} ns/row")
    rep.add(
        "mass matrix (CRBA) vs inverse dynamics",
        f"{per['M'] * 1e9:.0f} ns/row",
        f"{per['ID'] * 1e9:.0f} ns/row",
        f"{per['M'] / per['ID']:.2f}x the time",
        f"<= {M_PER_ID}x",
        per["M"] / per["ID"] <= M_PER_ID,
    )
    rep.add(
        "mass matrix (CRBA) into a reused out= array vs inverse dynamics",
        f"{per['M out'] * 1e9:.0f} ns/row",
        f"{per['ID'] * 1e9:.0f} ns/row",
        f"{per['M out'] / per['ID']:.2f}x the time",
        f"<= {M_PER_ID}x",
        per["M out"] / per["ID"] <= M_PER_ID,
    )
    rep.note(
        "a new M array each call also pays the system's zeroing of its pages on first "
        f"touch ({model.nv * model.nv * 8} bytes a row, against {model.nv * 8} for tau)"
    )
    rep.add(
        "forward dynamics (ABA) vs inverse dynamics",
        f"{per['FD'] * 1e9:.0f} ns/row",
        f"{per['ID'] * 1e9:.0f} ns/row",
        f"{per['FD'] / per['ID']:.2f}x the time",
        f"<= {FD_PER_ID}x",
        per["FD"] / per["ID"] <= FD_PER_ID,
    )
    back = rnea.forward_dynamics(model, q, qd, tau, threads=threads)
    rep.note(
        f"forward(inverse(q, qd, qdd)) gives back qdd to {np.abs(back - qdd).max():.1e} "
        f"rad/s^2 on {N:,} rows"
    )
    _pinocchio(rep, model, q, qd, tau, per, threads)
    _simulate(rep, model)


def _pinocchio(rep, model, q, qd, tau, per, threads):
    pm = pinocchio_reference(rep, model, "CRBA/ABA")
    if pm is None:
        return
    import pinocchio as pin

    pd = pm.createData()
    N = q.shape[0]
    loop_rows = min(N, 20_000)
    Mq = rnea.mass_matrix(model, q[:1000])
    ref = np.array([pin.crba(pm, pd, q[r]).copy() for r in range(1000)])
    ref = np.triu(ref) + np.swapaxes(np.triu(ref, 1), 1, 2)  # crba fills the upper triangle
    rep.note(f"rnea and Pinocchio mass matrices agree to {np.abs(ref - Mq).max():.1e} on 1000 rows")

    def crba_loop():
        for r in range(loop_rows):
            pin.crba(pm, pd, q[r])

    def empty_loop():  # the Python loop and one call into Pinocchio, doing nothing
        for _ in range(loop_rows):
            pin.neutral(pm)

    csecs = best(crba_loop, 3) / loop_rows
    esecs = best(empty_loop, 3) / loop_rows
    rep.add(
        "mass matrix vs Pinocchio crba in a Python loop",
        f"{per['M'] * 1e9:.0f} ns/row",
        f"{csecs * 1e9:.0f} ns/row (an empty call from the loop: {esecs * 1e9:.0f} ns)",
        f"{csecs / per['M']:.1f}x faster ({(csecs - esecs) / per['M']:.1f}x without the "
        "loop's own cost)",
    )
    Q, V, T = (np.asfortranarray(x.T) for x in (q, qd, tau))
    out = np.empty((model.n, N), order="F")
    pool = pin.ModelPool(pm, threads)
    pin.abaInParallel(threads, pool, Q[:, :1000], V[:, :1000], T[:, :1000], out[:, :1000])
    asecs = best(lambda: pin.abaInParallel(threads, pool, Q, V, T, out), 5) / N
    fd = rnea.forward_dynamics(model, q, qd, tau, threads=threads)
    rep.note(
        f"rnea and Pinocchio's abaInParallel agree to {np.abs(out.T - fd).max():.1e} "
        f"rad/s^2 on {N:,} rows"
    )
    rep.add(
        f"forward dynamics vs Pinocchio abaInParallel, {threads} thread(s)",
        f"{per['FD'] * 1e9:.0f} ns/row",
        f"{asecs * 1e9:.0f} ns/row",
        f"{asecs / per['FD']:.2f}x faster",
        f">= {VS_PINOCCHIO:.0f}x",
        asecs / per["FD"] >= VS_PINOCCHIO,
    )


def _simulate(rep, model):
    t = np.arange(10_001) * 1e-3
    q0 = np.zeros(model.n)
    hold = rnea.gravity_torques(model, q0)
    tau = hold + 0.5 * np.sin(2 * np.pi * 0.5 * t)[:, None]  # held against gravity, rocked
    rnea.simulate(model, t[:100], tau[:100], q0, dt=1e-3)
    wall = best(lambda: rnea.simulate(model, t, tau, q0, dt=1e-3), 3)
    cpu = []  # seconds of compute: this process's CPU time (the load of a shared machine
    for _ in range(3):  # stretches the wall time, not this)
        c = time.process_time()
        sim = rnea.simulate(model, t, tau, q0, dt=1e-3)
        cpu.append(time.process_time() - c)
    secs = min(cpu)
    back = rnea.inverse_dynamics(model, sim.q, sim.qd, sim.qdd)
    rep.add(
        "simulate 10 s at 1 kHz (RK4, dt 1 ms, 10001 stamps)",
        f"{secs:.3f} s of compute ({wall:.3f} s wall)",
        "",
        f"{4 * 10_000 / secs / 1e6:.2f} M ABA calls/s",
        f"< {SIMULATE_SECONDS} s",
        secs < SIMULATE_SECONDS,
    )
    rep.note(f"the simulated motion gives back its torques to {np.abs(back - tau).max():.1e} N m")
