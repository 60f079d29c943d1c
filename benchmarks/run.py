"""Measure rnea against its performance targets, each beside its reference, in one run.

    python benchmarks/run.py                 # all targets, UR5, 1M rows, a fresh venv
    python benchmarks/run.py --quick         # smaller sizes, no fresh venv: a smoke test
    python benchmarks/run.py --only kernel --threads 2

The data (trajectories of the UR5 from rnea.trajectory.sine_trajectory) is generated into
--data (default bench-data/ at the repository root, which git ignores) and reused by later
runs. Every ratio compares two figures measured in this same run, on this machine: timings
on a shared machine are noisy, so each figure is the best of a few repetitions, and the
load average is printed with the results. Nothing is asserted: the report says for each
target whether it is met. References that are not installed are skipped with a note:
Pinocchio (pip package ``pin``), Modern Robotics (``modern_robotics``), polars, pandas.

The parts (``--only``): kernel, algorithms (M by the CRBA, forward dynamics by the ABA and
a 10 s simulation, vs inverse dynamics and Pinocchio), trees (a 32-joint humanoid URDF),
install (with --fresh-venv), first-use, e2e, formats, dumps, memory, startup, progress,
regressor, kinematics (frame Jacobians and the centroidal momentum matrix of panda vs
inverse dynamics), joints (mimic joints vs the same tree without them, ball joints vs three
hinges each), contacts-qp (the per-row contact QP of four point feet, beside per-row QP
libraries), contacts (rnea torques --contact with free contacts beside torques with the
base residual), identify (a consistent identification of a 7-joint arm's log), codegen (the
kernel against the recursion generated as C by casadi for UR5, Panda and TALOS; needs the
``bench`` extra and gcc), tables (each table function on pandas, polars and pyarrow tables
vs its array function, 1 and 2 threads; rnea.torques also on a floating humanoid).
Modules: common (timing, launching, the Report), data (input files), references
(Pinocchio, Modern Robotics, the I/O floor), kernel, algorithms, trees, end_to_end,
first_use, kinematics, joints, contacts_qp, contacts, codegen (the generated-code peer),
tables.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

if __package__ in (None, ""):
    # Run as a script: import the sibling modules as the package ``benchmarks``.
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    __package__ = "benchmarks"

import rnea
from benchmarks import algorithms, end_to_end, first_use, identify, kernel, regressor, trees
from benchmarks.common import ROOT, CommandFailed, Report, have

PARTS = [
    "kernel",
    "algorithms",
    "trees",
    "install",
    "first-use",
    "e2e",
    "formats",
    "dumps",
    "memory",
    "startup",
    "progress",
    "regressor",
    "derivatives",
    "kinematics",
    "joints",
    "contacts-qp",
    "contacts",
    "identify",
    "codegen",
    "tables",
]


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            return next(
                (line.split(":", 1)[1].strip() for line in f if line.startswith("model name")),
                platform.machine(),
            )
    except OSError:
        return platform.processor() or platform.machine()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="ur5")
    p.add_argument("--rows", type=int, default=1_000_000)
    p.add_argument("--big-rows", type=int, default=5_000_000)
    p.add_argument("--dump-rows", type=int, default=200_000)
    p.add_argument(
        "--threads",
        type=int,
        default=os.cpu_count(),
        help="threads of the CLI runs; the kernel is measured at 1, 2 and this",
    )
    p.add_argument("--data", type=Path, default=ROOT / "bench-data")
    p.add_argument("--quick", action="store_true", help="small sizes (a smoke test)")
    p.add_argument(
        "--fresh-venv",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="first use and install time in fresh venvs (default: on, off with --quick)",
    )
    p.add_argument(
        "--isolated-build",
        action="store_true",
        help="with --fresh-venv, also time `pip install .` with build isolation "
        "(downloads the build dependencies)",
    )
    p.add_argument("--only", nargs="*", default=None, choices=PARTS)
    p.add_argument("--markdown", type=Path, default=None, help="also write the table here")
    a = p.parse_args(argv)
    if a.quick:
        a.rows, a.big_rows, a.dump_rows = 100_000, 300_000, 20_000
    fresh = (not a.quick) if a.fresh_venv is None else a.fresh_venv
    # Sized so that each run takes about a second: the first-use ratio needs the run to
    # dwarf the noise of starting a process.
    sizes = {"torques": 200_000, "mass-matrix": 60_000, "forward": 60_000, "simulate": 2_000}
    a.data.mkdir(parents=True, exist_ok=True)
    model = rnea.load_robot(a.robot)
    only = set(a.only or PARTS)
    threads = sorted({1, 2, a.threads})
    rep = Report()
    load = os.getloadavg()
    print(
        f"rnea {rnea.__version__}, {model.name} ({model.n} joints), {os.cpu_count()} cores "
        f"({cpu_name()}), CLI threads {a.threads}, load average {load[0]:.1f}"
    )
    steps = [
        ("kernel", lambda: kernel.bench_kernel(rep, model, a.rows, threads)),
        (
            "algorithms",
            lambda: algorithms.bench_algorithms(
                rep, model, 50_000 if a.quick else 200_000, a.threads
            ),
        ),
        ("trees", lambda: trees.bench_trees(rep, a.rows // 5, threads)),
        (
            "derivatives",
            lambda: __import__("benchmarks.derivatives").derivatives.bench_derivatives(
                rep, model, min(a.rows, 100_000), threads
            ),
        ),
        # first-use measures the install itself when it makes fresh venvs.
        (
            "install",
            lambda: (
                first_use.bench_install(rep, a.isolated_build)
                if fresh and "first-use" not in only
                else None
            ),
        ),
        (
            "first-use",
            lambda: first_use.bench_first_use(rep, model, a.data, sizes, fresh, a.isolated_build),
        ),
        ("e2e", lambda: end_to_end.bench_csv(rep, model, a.data, a.rows, a.threads)),
        ("formats", lambda: end_to_end.bench_formats(rep, model, a.data, a.rows, a.threads)),
        ("dumps", lambda: end_to_end.bench_dumps(rep, model, a.data, a.dump_rows, a.threads)),
        (
            "memory",
            lambda: end_to_end.bench_memory(rep, model, a.data, a.rows, a.big_rows, a.threads),
        ),
        ("startup", lambda: end_to_end.bench_startup(rep, model, a.data)),
        # A long run: the bar waits a second before it shows.
        (
            "progress",
            lambda: end_to_end.bench_progress(rep, model, a.data, max(a.big_rows, 1_000_000)),
        ),
        ("regressor", lambda: regressor.bench_regressor(rep, model, a.rows // 10)),
        (
            "kinematics",
            lambda: __import__("benchmarks.kinematics").kinematics.bench_kinematics(
                rep, min(a.rows, 100_000), threads
            ),
        ),
        (
            "joints",
            lambda: __import__("benchmarks.joints").joints.bench_joints(rep, min(a.rows, 10_000)),
        ),
        (
            "contacts-qp",
            lambda: __import__("benchmarks.contacts_qp").contacts_qp.bench_contacts_qp(
                rep, min(a.rows, 200_000), threads
            ),
        ),
        (
            "contacts",
            lambda: __import__("benchmarks.contacts").contacts.bench_contacts(
                rep, min(a.rows, 200_000), threads
            ),
        ),
        ("identify", lambda: identify.bench_identify(rep, a.data, a.rows)),
        (
            "codegen",
            lambda: __import__("benchmarks.codegen").codegen.bench_codegen(
                rep, max(a.rows // 5, 1000)
            ),
        ),
        (
            "tables",
            lambda: __import__("benchmarks.tables").tables.bench_tables(
                rep, min(a.rows, 100_000), [1, 2]
            ),
        ),
    ]
    for name, step in steps:
        if name not in only:
            continue
        try:
            step()
        except CommandFailed as e:
            rep.add(name, "failed", "", "", "", False)
            rep.note(f"{name}: {str(e)[-400:]}")
    end = os.getloadavg()
    rep.note(
        f"load average {load[0]:.1f} at the start, {end[0]:.1f} at the end, on "
        f"{os.cpu_count()} cores; the ratios compare figures of this one run"
    )
    if not have("polars"):
        rep.note("polars is not installed: the I/O floor is pyarrow's")
    print("\n" + rep.markdown())
    if a.markdown:
        a.markdown.write_text(rep.markdown())


if __name__ == "__main__":
    main()
