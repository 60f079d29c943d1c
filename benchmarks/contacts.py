"""The contacts target: "exactly determined cases at the speed of torques with the base
residual (within 1.5x)": rnea torques --floating LOG --contact ... beside rnea torques
--floating LOG on the same rows (the quadruped of tests/data/urdf/quadruped_contacts.urdf,
random rows, every contact active), end to end on a CSV, and rnea.contact_wrenches beside
rnea.inverse_dynamics with the base on rows in memory.

Cases: one free contact (a sole: 6 unknowns, the base's 6 equations: unique) and two free
contacts (12 unknowns: the minimum norm, still a closed form per row). The per-row QP
(point feet in cones) is the part contacts-qp.
"""

from __future__ import annotations

import numpy as np

import rnea

from .common import ROOT, best_interleaved, run_cli, scratch, section

ROBOT = ROOT / "tests" / "data" / "urdf" / "quadruped_contacts.urdf"
CASES = {"one free contact": ["a=FL_foot"], "two free contacts": ["a=FL_foot", "b=HR_foot"]}


def _rows(model, N, rng):
    q, qd, qdd = (rng.uniform(-1, 1, (N, model.n)) for _ in range(3))
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.c_[rng.uniform(-1, 1, (N, 3)), quat]
    return (
        q,
        qd,
        qdd,
        rnea.BaseState(pose, rng.standard_normal((N, 6)), rng.standard_normal((N, 6))),
    )


def _write(path, q, qd, qdd, base):
    from rnea.io.columns import BASE_GROUPS

    n = q.shape[1]
    names = ["t", *(c for g in BASE_GROUPS.values() for c in g)]
    names += [f"{p}{i + 1}" for p in ("q", "qd", "qdd") for i in range(n)]
    t = np.arange(q.shape[0]) * 1e-3
    data = np.column_stack([t, base.pose, base.twist, base.dtwist, q, qd, qdd])
    import pyarrow as pa
    import pyarrow.csv as pc

    pc.write_csv(pa.table(dict(zip(names, data.T))), str(path))


def bench_contacts(rep, N=200_000, threads=None, rounds=6):
    if isinstance(threads, (list, tuple)):  # run.py's thread counts: the largest
        threads = max(threads)
    section(f"contacts: contact wrenches beside torques with the base residual, {N:,} rows")
    model = rnea.load_robot(str(ROBOT), floating=True)
    q, qd, qdd, base = _rows(model, N, np.random.default_rng(0))
    for name, contacts in CASES.items():
        act = np.ones((N, len(contacts)), bool)
        t = best_interleaved(
            {
                "id": lambda: rnea.inverse_dynamics(model, q, qd, qdd, base=base, threads=threads),
                "contacts": lambda c=contacts, a=act: rnea.contact_wrenches(
                    model, q, qd, qdd, base=base, contacts=c, active=a, threads=threads
                ),
            },
            5,
        )
        ratio = t["contacts"] / t["id"]
        rep.add(
            f"rnea.contact_wrenches, {name}, vs inverse_dynamics with the base (in memory)",
            f"{N / t['contacts']:,.0f} rows/s",
            f"{N / t['id']:,.0f} rows/s",
            f"{ratio:.2f}x",
            "(the kernel alone; no target)",
        )
    with scratch() as d:
        log = d / "quadruped.csv"
        _write(log, q, qd, qdd, base)
        # CSV out: the contacts' 13 or 19 more columns are formatted and written too;
        # Parquet out leaves the solve's own share. The runs with and without contacts
        # take turns, round after round (best of each of six): they see the same machine.
        for out, what in (("csv", "CSV in and out"), ("parquet", "CSV in, Parquet out")):
            runs = {None: ["torques", ROBOT, "--floating", log, "-o", d / f"plain.{out}"]}
            for name, contacts in CASES.items():
                args = ["torques", ROBOT, "--floating", log, "-o", d / f"contacts.{out}"]
                for c in contacts:
                    args += ["--contact", c]
                runs[name] = [*args, "--contact-height", "1e9", "--contact-speed", "1e9"]
            walls = {name: [] for name in runs}
            cpus = {name: [] for name in runs}  # every thread's, beside: the load shows less
            for _ in range(rounds):
                for name, args in runs.items():
                    wall, _, secs = run_cli(args, repeat=1, cpu=True)
                    walls[name].append(wall)
                    cpus[name].append(secs)
            wall0, cpu0 = min(walls[None]), min(cpus[None])
            for name in CASES:
                wall = min(walls[name])
                ratio = wall / wall0
                rep.add(
                    f"rnea torques --floating --contact, {name} ({what})",
                    f"{wall:.2f} s ({N / wall:,.0f} rows/s; CPU {min(cpus[name]) / cpu0:.2f}x)",
                    f"{wall0:.2f} s without contacts",
                    f"{ratio:.2f}x",
                    "<= 1.5x",
                    ratio <= 1.5,
                )
