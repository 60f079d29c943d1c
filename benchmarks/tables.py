"""The tables target: each table function of the library (rnea.torques, mass_matrix_table,
gravity_table, bias_table, tip_forces_table, forward_table, kinematics_table,
simulate_table) on a pandas DataFrame, a polars DataFrame and a pyarrow Table against its
array function on the same numbers (rnea.inverse_dynamics, mass_matrix, gravity_torques,
bias_torques, tip_torques, forward_dynamics, frame_poses + frame_velocities +
frame_accelerations, simulate), at 1 and 2 threads: the table call may cost at most
``TARGET`` times the array call. The UR5 on ``N`` rows, and rnea.torques also on the
floating humanoid of benchmarks/trees.py (TALOS on a free base, where Pinocchio's
example-robot-data is installed).

The tables are built once, as a user's are (a DataFrame from one 2-D array, polars and
pyarrow from the columns); the array calls get the prepared (N, n) arrays. Each pair is
timed interleaved, best of ``ROUNDS``, in this one process; the ratio is of CPU time (the
process's, every thread's), the wall-time ratio beside it (on a shared machine the wall
time also counts the waits for a core another process holds).
"""

from __future__ import annotations

import statistics
import time

import numpy as np

import rnea
from rnea.trajectory import sine_trajectory

from .common import have, section

TARGET = 1.2
#: Rounds of each pair: the best of 21 (15 moved a ratio by 0.05 between runs at load 6 on
#: the 2 shared cores, the table calls' Python more than the array calls').
ROUNDS = 21
FTIP = np.array([0.5, -0.3, 0.2, 3.0, -2.0, 5.0])


def kinds(cols: dict) -> dict:
    """The table kinds of ``cols`` ({name: (N,) array}) that are installed."""
    import pandas as pd
    import pyarrow as pa

    out = {"pandas": pd.DataFrame(np.column_stack(list(cols.values())), columns=list(cols))}
    if have("polars"):
        import polars as pl

        out["polars"] = pl.DataFrame(cols)
    out["pyarrow"] = pa.table(cols)
    return out


def columns(model, N: int, seed: int = 1, base: bool = False) -> tuple[dict, dict]:
    """({name: column} of t, q, qd, qdd, tau (and a floating base's pose, twist, dtwist),
    {group: (N, k) array} of the same numbers)."""
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=seed)
    arrays = {"q": q, "qd": qd, "qdd": qdd}
    cols = {"t": np.arange(N) * 1e-3}
    if base:
        rng = np.random.default_rng(seed)
        quat = rng.normal(size=(N, 4))
        quat /= np.linalg.norm(quat, axis=1)[:, None]
        pose = np.column_stack([rng.normal(size=(N, 3)), quat])
        twist, dtwist = rng.normal(size=(N, 6)) * 0.3, rng.normal(size=(N, 6))
        arrays["base"] = rnea.BaseState(pose, twist, dtwist)
        names = ("x", "y", "z", "qw", "qx", "qy", "qz")
        cols.update({f"base_{c}": pose[:, k] for k, c in enumerate(names)})
        for k, c in enumerate(("wx", "wy", "wz", "vx", "vy", "vz")):
            cols[f"base_{c}"] = twist[:, k]
            cols[f"base_d{c}"] = dtwist[:, k]
    tau = rnea.inverse_dynamics(model, q, qd, qdd, base=arrays.get("base"))[:, model.nv - model.n :]
    arrays["tau"] = tau
    for g in ("q", "qd", "qdd", "tau"):
        cols.update({f"{g}{j + 1}": arrays[g][:, j] for j in range(model.n)})
    return cols, arrays


def pairs(model, a: dict, frame: str) -> dict:
    """{name: (array call(threads), table call(table, threads))} for the UR5's rows."""
    q, qd, qdd, tau = a["q"], a["qd"], a["qdd"], a["tau"]

    def kin(k):
        rnea.frame_poses(model, q, [frame], threads=k)
        rnea.frame_velocities(model, q, qd, [frame], threads=k)
        rnea.frame_accelerations(model, q, qd, qdd, [frame], threads=k)

    return {
        "torques": (
            lambda k: rnea.inverse_dynamics(model, q, qd, qdd, threads=k),
            lambda t, k: rnea.torques(model, t, threads=k),
        ),
        "mass_matrix_table": (
            lambda k: rnea.mass_matrix(model, q, threads=k),
            lambda t, k: rnea.mass_matrix_table(model, t, threads=k),
        ),
        "gravity_table": (
            lambda k: rnea.gravity_torques(model, q, threads=k),
            lambda t, k: rnea.gravity_table(model, t, threads=k),
        ),
        "bias_table": (
            lambda k: rnea.bias_torques(model, q, qd, threads=k),
            lambda t, k: rnea.bias_table(model, t, threads=k),
        ),
        "tip_forces_table": (
            lambda k: rnea.tip_torques(model, q, FTIP, threads=k),
            lambda t, k: rnea.tip_forces_table(model, t, ftip=FTIP, threads=k),
        ),
        "forward_table": (
            lambda k: rnea.forward_dynamics(model, q, qd, tau, threads=k),
            lambda t, k: rnea.forward_table(model, t, threads=k),
        ),
        "kinematics_table": (
            kin,
            lambda t, k: rnea.kinematics_table(model, t, [frame], threads=k),
        ),
    }


def best_both(fns: dict, repeat: int) -> dict:
    """{name: (shortest wall time, median CPU time of the process)} (s) over ``repeat``
    rounds calling each of ``fns`` once per round, in turn. The CPU time (every thread's,
    user and system) leaves out the time the process waits for a core another process
    holds, which on a shared machine moves the wall time by tens of percent. Its median,
    not its least: a call's worker threads that have just ended may not be counted yet
    (Linux adds an ended thread's time to its process's a moment after a join returns),
    so that the least CPU time of a few rounds can be about one thread's alone."""
    wall = {k: [] for k in fns}
    cpu = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t, c = time.perf_counter(), time.process_time()
            fn()
            cpu[k].append(time.process_time() - c)
            wall[k].append(time.perf_counter() - t)
    return {k: (min(wall[k]), statistics.median(cpu[k])) for k in fns}


def _row(rep, name, kind, k, N, got, ref):
    ratio = got[1] / ref[1]
    rep.add(
        f"{name} on a {kind} table vs its array function, {N:,} rows, {k} thread(s)",
        f"{got[1] / N * 1e9:.0f} ns/row CPU ({got[0] / N * 1e9:.0f} wall)",
        f"{ref[1] / N * 1e9:.0f} ns/row CPU ({ref[0] / N * 1e9:.0f} wall)",
        f"{ratio:.2f}x (wall {got[0] / ref[0]:.2f}x)",
        f"<= {TARGET}x",
        ratio <= TARGET,
    )


def _bench(rep, name, array, table, tables, N, thread_counts):
    for k in thread_counts:
        array(k)  # first use: the core model, the workspaces
        fns = {"array": lambda k=k: array(k)}
        for kind, t in tables.items():
            table(t, k)
            fns[kind] = lambda t=t, k=k: table(t, k)
        got = best_both(fns, ROUNDS)
        for kind in tables:
            _row(rep, name, kind, k, N, got[kind], got["array"])


def bench_tables(rep, N: int, thread_counts):
    if not (have("pandas") and have("pyarrow")):
        rep.note("pandas or pyarrow is missing: no table benchmark")
        return
    model = rnea.load_robot("ur5")
    section(f"tables: the table functions vs the array functions, {model.name}, {N:,} rows")
    cols, arrays = columns(model, N)
    tables = kinds(cols)
    for name, (array, table) in pairs(model, arrays, model.link_names[-1]).items():
        _bench(rep, name, array, table, tables, N, thread_counts)
    # The simulation runs its rows in sequence (one thread): a shorter table.
    K = max(N // 100, 10)
    sim = {c: x[:K] for c, x in cols.items() if c == "t" or c.startswith("tau")}
    q0, qd0 = arrays["q"][0], arrays["qd"][0]
    _bench(
        rep,
        "simulate_table",
        lambda k: rnea.simulate(model, sim["t"], arrays["tau"][:K], q0, qd0),
        lambda t, k: rnea.simulate_table(model, t, q0, qd0),
        kinds(sim),
        K,
        [1],
    )
    _bench_humanoid(rep, max(N // 5, 1000), thread_counts)


def _bench_humanoid(rep, N: int, thread_counts):
    from .trees import humanoid_urdf

    path = humanoid_urdf()
    if path is None:
        rep.note("example-robot-data's TALOS URDF is missing: no floating humanoid table")
        return
    model = rnea.load_robot(path, floating=True)
    section(
        f"tables: rnea.torques on {model.name} on a floating base ({model.n} joints), {N:,} rows"
    )
    cols, a = columns(model, N, base=True)
    name = f"torques ({model.n}-joint floating humanoid)"
    _bench(
        rep,
        name,
        lambda k: rnea.inverse_dynamics(
            model, a["q"], a["qd"], a["qdd"], base=a["base"], threads=k
        ),
        lambda t, k: rnea.torques(model, t, threads=k),
        kinds(cols),
        N,
        thread_counts,
    )
