"""Measure rnea against its performance targets, each beside its reference, in one run.

    python benchmarks/run.py                 # all targets, UR5, 1M rows, all cores
    python benchmarks/run.py --quick         # smaller sizes, a smoke test of this script
    python benchmarks/run.py --threads 1 --only kernel

The data (trajectories of the UR5, smooth joint motions) is generated into --data
(default bench-data/ at the repository root, which git ignores) and reused by later runs.
Every ratio compares two figures measured in this same run, on this machine: timings on a
shared machine are noisy, so each figure is the best of a few repetitions, and the load
average is printed with the results. References that are not installed are skipped with a
note: Pinocchio (pip package ``pin``), Modern Robotics (``modern_robotics``), polars.
"""

from __future__ import annotations

import argparse
import gzip
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import rnea  # noqa: E402
from rnea import dynamics  # noqa: E402

RNEA: list[str] = []  # the command line of the rnea CLI, set in main()


# ---------------------------------------------------------------------------------------
# Helpers


def best(fn, repeat=3):
    """The shortest wall time of ``repeat`` calls of fn (seconds)."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


# Runs a command and reports its wall time and its own peak RSS. Measured from this small
# process: a child forked from the benchmark (which holds a million rows in memory) would
# report the benchmark's RSS as its own peak, since ru_maxrss survives exec.
_LAUNCHER = """
import resource, subprocess, sys, time
t = time.perf_counter()
code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode
wall = time.perf_counter() - t
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
print(f"@@ {wall} {ru.ru_maxrss} {ru.ru_utime + ru.ru_stime}", file=sys.stderr)
sys.exit(code)
"""


def run_cli(args, repeat=1, env=None, check=True, cpu=False):
    """(best wall seconds, peak RSS in MB of the last run) of ``rnea ARGS`` in a subprocess;
    with ``cpu``, also the CPU seconds (user + system) of the fastest run."""
    return run_command(RNEA + [str(a) for a in args], repeat, env, check, cpu)


def run_command(argv, repeat=1, env=None, check=True, cpu=False):
    runs, rss = [], 0.0
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-c", _LAUNCHER] + argv,
                              stderr=subprocess.PIPE, text=True, env=env)
        lines = proc.stderr.splitlines()
        wall, kb, secs = lines[-1].split()[1:]
        if check and proc.returncode != 0:
            raise SystemExit(f"{' '.join(map(str, argv))} failed: " + "\n".join(lines[:-1]))
        runs.append((float(wall), float(secs)))
        rss = int(kb) / 1024.0
    wall, secs = min(runs)
    return (wall, rss, secs) if cpu else (wall, rss)


def run_python(code, repeat=5):
    def once():
        subprocess.run([sys.executable, "-c", code], check=True)
    return best(once, repeat)


def have(module):
    try:
        __import__(module)
        return True
    except ImportError:
        return False


class Report:
    """The results table: one row per figure, with its reference and the goal."""

    def __init__(self):
        self.rows = []
        self.notes = []

    def add(self, target, measured, reference="", ratio="", goal="", ok=None):
        mark = "" if ok is None else ("yes" if ok else "NO")
        self.rows.append((target, measured, reference, ratio, goal, mark))
        print(f"  {target}: {measured}" + (f"  | ref {reference}" if reference else "")
              + (f"  | {ratio}" if ratio else "") + (f"  [{mark}]" if mark else ""),
              flush=True)

    def note(self, text):
        self.notes.append(text)
        print(f"  note: {text}", flush=True)

    def markdown(self):
        head = ("| target | rnea | reference | ratio | goal | met |\n"
                "| --- | --- | --- | --- | --- | --- |\n")
        body = "".join("| " + " | ".join(r) + " |\n" for r in self.rows)
        notes = "".join(f"- {n}\n" for n in self.notes)
        return head + body + ("\n" + notes if notes else "")


# ---------------------------------------------------------------------------------------
# Data


def trajectory(model, N, seed=0, dt=1e-3, start=0):
    """Rows start..start+N of smooth joint motions q = a sin(w t + phi), exact qd, qdd."""
    rng = np.random.default_rng(seed)
    n = model.n
    a = rng.uniform(0.5, 2.0, n)
    w = rng.uniform(0.5, 3.0, n)
    phi = rng.uniform(0.0, 2 * np.pi, n)
    t = np.arange(start, start + N) * dt
    arg = np.outer(t, w) + phi
    q = a * np.sin(arg)
    qd = a * w * np.cos(arg)
    qdd = -a * w * w * np.sin(arg)
    return t, q, qd, qdd


def write_trajectory(model, path: Path, N, block=500_000):
    """t, q1..qn, qd1..qdn, qdd1..qddn to ``path`` (CSV, .csv.gz or .parquet)."""
    if path.exists():
        return path
    from rnea.tables import OutputSet, TableWriter

    n = model.n
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]
    tmp = path.with_name(path.name + ".tmp" + "".join(path.suffixes))
    with OutputSet() as out:
        w = out.add(TableWriter(tmp, header))
        for lo in range(0, N, block):
            t, q, qd, qdd = trajectory(model, min(block, N - lo), seed=0, start=lo)
            w.write(np.column_stack([t, q, qd, qdd]))
    tmp.rename(path)
    return path


# ---------------------------------------------------------------------------------------
# Reference implementations


def pinocchio_model(model):
    """The same robot as a Pinocchio model (revolute/prismatic unit joints, G = diag(I, m))."""
    import pinocchio as pin

    pm = pin.Model()
    parent, prev = 0, np.eye(4)
    for i in range(model.n):
        w, v = model.A[i, :3], model.A[i, 3:]
        k = np.linalg.norm(w)
        J = np.eye(4)  # the joint frame: {i}'s axes, origin on the joint axis
        if k > 0:
            if abs(k - 1) > 1e-12 or abs(w @ v) > 1e-9:
                return None
            J[:3, 3] = np.cross(w, v)
            joint = pin.JointModelRevoluteUnaligned(w)
        else:
            joint = pin.JointModelPrismaticUnaligned(v / np.linalg.norm(v))
        home = model.M[i] @ J
        P = np.linalg.inv(prev) @ home
        jid = pm.addJoint(parent, joint, pin.SE3(P[:3, :3], P[:3, 3]), f"j{i + 1}")
        G = model.G[i]
        if np.abs(G[:3, 3:]).max() > 0:
            return None
        pm.appendBodyToJoint(jid, pin.Inertia(G[3, 3], -J[:3, 3], G[:3, :3]),
                             pin.SE3.Identity())
        parent, prev = jid, home
    pm.gravity.linear = np.asarray(model.gravity)
    return pm


def mr_arguments(model):
    """Mlist, Glist, Slist of Modern Robotics' InverseDynamics for the same robot."""
    from rnea import lie

    Mlist = [model.M_im1_i[i] for i in range(model.n)]
    Mlist.append(lie.inv_se3(model.M[-1]) @ model.M_tip)
    Slist = np.column_stack([lie.adjoint(model.M[i]) @ model.A[i] for i in range(model.n)])
    return Mlist, list(model.G), Slist


# ---------------------------------------------------------------------------------------
# The targets


def bench_kernel(rep, model, N, threads):
    print(f"\n1. kernel: {N:,} in-memory rows of {model.name}, {threads} thread(s)")
    t, q, qd, qdd = trajectory(model, N, seed=1)
    dynamics.set_threads(threads)
    rnea.inverse_dynamics(model, q[:1000], qd[:1000], qdd[:1000], threads=threads)  # load
    tau = rnea.inverse_dynamics(model, q, qd, qdd, threads=threads)
    secs = best(lambda: rnea.inverse_dynamics(model, q, qd, qdd, threads=threads), 5)
    ours = N / secs
    one = best(lambda: rnea.inverse_dynamics(model, q[:200_000], qd[:200_000],
                                             qdd[:200_000], threads=1), 3)
    rep.add(f"kernel, {threads} thread(s)", f"{ours / 1e6:.2f} M rows/s "
            f"({secs / N * 1e9:.0f} ns/row)")
    rep.add("kernel, 1 thread", f"{200_000 / one / 1e6:.2f} M rows/s ({one / 2e5 * 1e9:.0f} ns/row)")
    if not have("pinocchio"):
        rep.note("Pinocchio is not installed (pip install pin): no kernel reference")
        return
    import pinocchio as pin

    pm = pinocchio_model(model)
    if pm is None:
        rep.note(f"{model.name} has joints Pinocchio's unaligned joints cannot express")
        return
    pd = pm.createData()
    ref = np.array([pin.rnea(pm, pd, q[r], qd[r], qdd[r]) for r in range(1000)])
    agree = np.abs(ref - tau[:1000]).max()
    Q, V, A = (np.asfortranarray(x.T) for x in (q, qd, qdd))
    out = np.empty((model.n, N), order="F")
    pool = pin.ModelPool(pm, threads)
    pin.rneaInParallel(threads, pool, Q[:, :1000], V[:, :1000], A[:, :1000],
                       out[:, :1000])
    psecs = best(lambda: pin.rneaInParallel(threads, pool, Q, V, A, out), 5)
    theirs = N / psecs
    rep.add(f"kernel vs Pinocchio rneaInParallel ({threads} thread(s))",
            f"{ours / 1e6:.2f} M rows/s", f"{theirs / 1e6:.2f} M rows/s",
            f"{ours / theirs:.2f}x faster", ">= 2x", ours / theirs >= 2.0)
    pool1 = pin.ModelPool(pm, 1)
    p1 = best(lambda: pin.rneaInParallel(1, pool1, Q[:, :200_000], V[:, :200_000],
                                         A[:, :200_000], out[:, :200_000]), 3)
    rep.add("kernel vs Pinocchio rneaInParallel (1 thread)",
            f"{200_000 / one / 1e6:.2f} M rows/s", f"{200_000 / p1 / 1e6:.2f} M rows/s",
            f"{p1 / one:.2f}x faster", "")
    loop_rows = 20_000

    def loop():
        for r in range(loop_rows):
            pin.rnea(pm, pd, q[r], qd[r], qdd[r])
    lsecs = best(loop, 3)
    rep.add("kernel vs Pinocchio rnea in a Python loop", f"{secs / N * 1e6:.3f} us/row",
            f"{lsecs / loop_rows * 1e6:.2f} us/row", f"{lsecs / loop_rows / (secs / N):.0f}x")
    rep.note(f"rnea and Pinocchio torques agree to {agree:.1e} N m on 1000 rows")
    if have("modern_robotics"):
        import modern_robotics as mr

        Mlist, Glist, Slist = mr_arguments(model)
        g = np.asarray(model.gravity)
        rows = 300
        mref = [None] * rows

        def mr_loop():
            for r in range(rows):
                mref[r] = mr.InverseDynamics(q[r], qd[r], qdd[r], g, np.zeros(6), Mlist,
                                             Glist, Slist)
        msecs = best(mr_loop, 2)
        rep.add(f"kernel vs Modern Robotics InverseDynamics ({rows} rows)",
                f"{secs / N * 1e6:.3f} us/row", f"{msecs / rows * 1e6:.0f} us/row",
                f"{msecs / rows / (secs / N):.0f}x")
        rep.note(f"rnea and Modern Robotics agree to "
                 f"{np.abs(np.array(mref) - tau[:rows]).max():.1e} N m")
    else:
        rep.note("modern_robotics is not installed: no Modern Robotics reference")


def io_floor(path: Path, N, ncols=6, repeat=3):
    """(seconds, how): the fastest available reader of ``path`` plus the fastest writer of
    an N x ncols float table, each timed here."""
    import pyarrow as pa
    import pyarrow.csv as pc
    import pyarrow.parquet as pq

    readers = {}
    name = path.name
    if name.endswith(".parquet"):
        readers["pyarrow"] = lambda: pq.read_table(path)
        if have("polars"):
            import polars as pl
            readers["polars"] = lambda: pl.read_parquet(path)
    else:
        readers["pyarrow"] = lambda: pc.read_csv(path)
        if have("polars"):
            import polars as pl
            readers["polars"] = lambda: pl.read_csv(path)
    rtimes = {k: best(f, repeat) for k, f in readers.items()}
    X = np.random.default_rng(0).standard_normal((N, ncols)) * 50.0
    out = Path(tempfile.mkdtemp(prefix="rnea-floor-"))
    try:
        writers = {}
        table = pa.table({f"c{j}": X[:, j] for j in range(ncols)})
        if name.endswith(".parquet"):
            writers["pyarrow"] = lambda: pq.write_table(table, out / "w.parquet")
            if have("polars"):
                import polars as pl
                df = pl.DataFrame({f"c{j}": X[:, j] for j in range(ncols)})
                writers["polars"] = lambda: df.write_parquet(out / "w.parquet")
        elif name.endswith(".gz"):
            from rnea.tables import GZIP_LEVEL

            def pa_gz():
                with gzip.open(out / "w.csv.gz", "wb", compresslevel=GZIP_LEVEL) as f:
                    pc.write_csv(table, f)
            writers["pyarrow"] = pa_gz
            if have("polars"):
                import polars as pl
                df = pl.DataFrame({f"c{j}": X[:, j] for j in range(ncols)})

                def pl_gz():  # at rnea's level
                    with gzip.open(out / "w.csv.gz", "wb", compresslevel=GZIP_LEVEL) as f:
                        df.write_csv(f)
                writers["polars"] = pl_gz
        else:
            writers["pyarrow"] = lambda: pc.write_csv(table, out / "w.csv")
            if have("polars"):
                import polars as pl
                df = pl.DataFrame({f"c{j}": X[:, j] for j in range(ncols)})
                writers["polars"] = lambda: df.write_csv(out / "w.csv")
        wtimes = {k: best(f, repeat) for k, f in writers.items()}
    finally:
        shutil.rmtree(out, ignore_errors=True)
    r = min(rtimes, key=rtimes.get)
    w = min(wtimes, key=wtimes.get)
    how = f"read {r} {rtimes[r]:.2f} s + write {w} {wtimes[w]:.2f} s"
    return rtimes[r] + wtimes[w], how


def bench_end_to_end(rep, model, data: Path, N, threads):
    print(f"\n2. end to end: rnea torques {model.name} traj.csv -o tau.csv, {N:,} rows")
    src = write_trajectory(model, data / f"{model.name}-{N}.csv", N)
    out = Path(tempfile.mkdtemp(prefix="rnea-bench-"))
    try:
        args = ["torques", model.name, src, "-o", out / "tau.csv", "--threads", threads]
        run_cli(args)  # warm the file cache
        ours, rss, cpu = run_cli(args, repeat=3, cpu=True)
        floor, how = io_floor(src, N)
        rep.add(f"end to end, {N:,} rows, CSV", f"{ours:.2f} s", f"I/O floor {floor:.2f} s "
                f"({how})", f"{ours / floor:.2f}x the floor", "<= 1.3x", ours / floor <= 1.3)
        check_output(model, src, out / "tau.csv", N, rep)
        # The floor as a command: a fresh Python that imports the fastest reader, reads the
        # file and writes an N x 6 float table. What any command line pays before it
        # computes anything (interpreter, imports), beside what rnea pays.
        if have("polars"):
            code = ("import sys, numpy as np, polars as pl\n"
                    "df = pl.read_csv(sys.argv[1])\n"
                    "X = np.random.default_rng(0).standard_normal((df.height, 6)) * 50.0\n"
                    "pl.DataFrame({f'c{j}': X[:, j] for j in range(6)}).write_csv(sys.argv[2])")
            cmd = [sys.executable, "-c", code, str(src), str(out / "floor.csv")]
            run_command(cmd)
            pfloor, _, pcpu = run_command(cmd, repeat=3, cpu=True)
            rep.add(f"end to end, {N:,} rows, vs the floor as a command", f"{ours:.2f} s, "
                    f"{cpu:.2f} CPU s", f"python -c 'read polars, write polars' {pfloor:.2f} s,"
                    f" {pcpu:.2f} CPU s", f"{ours / pfloor:.2f}x")
            imports = run_python("import numpy, polars", 5)
            rep.note(f"`python -c 'import numpy, polars'` alone takes {imports:.2f} s, "
                     f"{imports / floor:.0%} of the I/O floor")
        # The same job inside this process, once its fixed costs are paid (Python started,
        # the modules imported): the streaming pipeline alone.
        from rnea.pipeline import torques

        torques(model, src, out / "tau2.csv", threads=threads)
        steady = best(lambda: torques(model, src, out / "tau2.csv", threads=threads), 2)
        rep.add(f"same, in one process after a first run", f"{steady:.2f} s",
                f"I/O floor {floor:.2f} s", f"{steady / floor:.2f}x the floor")
    finally:
        shutil.rmtree(out, ignore_errors=True)
    return src


def check_output(model, src: Path, tau_path: Path, N, rep):
    """The written torques parse back to exactly the kernel's (sampled rows)."""
    from rnea.tables import TableReader

    with TableReader(tau_path) as r:
        cols = [c for c in r.header if c.startswith("tau")]
        got = np.concatenate([np.column_stack([c.columns[k] for k in cols])
                              for c in r.chunks(cols)])
    t, q, qd, qdd = trajectory(model, min(N, 500_000), seed=0)
    want = rnea.inverse_dynamics(model, q, qd, qdd)
    exact = np.array_equal(got[:len(want)], want)
    if not exact:
        rep.note(f"the CSV output differs from the kernel by "
                 f"{np.abs(got[:len(want)] - want).max():.2e}")


def bench_memory(rep, model, data: Path, N1, N5, threads):
    print(f"\n3. memory: peak RSS for {N1:,} and {N5:,} rows")
    small = write_trajectory(model, data / f"{model.name}-{N1}.csv", N1)
    big = write_trajectory(model, data / f"{model.name}-{N5}.csv", N5)
    out = Path(tempfile.mkdtemp(prefix="rnea-bench-"))
    try:
        _, rss1 = run_cli(["torques", model.name, small, "-o", out / "a.csv",
                           "--threads", threads])
        secs5, rss5 = run_cli(["torques", model.name, big, "-o", out / "b.csv",
                               "--threads", threads])
    finally:
        shutil.rmtree(out, ignore_errors=True)
    rep.add(f"peak RSS, {N5:,} rows vs {N1:,}", f"{rss5:.0f} MB", f"{rss1:.0f} MB",
            f"{rss5 / rss1:.2f}x", "<= 1.2x and < 500 MB", rss5 / rss1 <= 1.2 and rss5 < 500)
    rep.add(f"end to end, {N5:,} rows, CSV", f"{secs5:.2f} s ({N5 / secs5 / 1e6:.2f} M rows/s)")


def bench_dumps(rep, model, data: Path, N, threads):
    print(f"\n4. dumps: --dump-dir on {N:,} rows")
    src = write_trajectory(model, data / f"{model.name}-{N}.csv", N)
    out = Path(tempfile.mkdtemp(prefix="rnea-bench-"))
    try:
        args = ["torques", model.name, src, "-o", out / "tau.csv", "--dump-dir", out / "d",
                "--threads", threads]
        run_cli(args)
        ours, _ = run_cli(args, repeat=3)
        files = sorted(p.name for p in (out / "d").iterdir())
        widths = {}
        for p in (out / "d").iterdir():
            with open(p) as f:
                widths[p.name] = len(f.readline().split(","))
    finally:
        shutil.rmtree(out, ignore_errors=True)
    # The floor: read the input, write tau and every dump table (same shapes, floats).
    read, how_read = io_floor(src, 1, 1)  # reading (+ a 1x1 write)
    total_cols = model.n + 1 + sum(widths.values())
    write_all, how = io_floor_write(N, total_cols)
    floor = read + write_all
    rep.add(f"--dump-dir, {N:,} rows ({len(files)} tables, {total_cols} columns)",
            f"{ours:.2f} s", f"I/O floor {floor:.2f} s (read {read:.2f} s + {how})",
            f"{ours / floor:.2f}x the floor", "<= 1.5x", ours / floor <= 1.5)


def io_floor_write(N, ncols, repeat=3):
    """The fastest writer of an N x ncols float table (one file), seconds."""
    import pyarrow as pa
    import pyarrow.csv as pc

    X = np.random.default_rng(0).standard_normal((N, ncols)) * 50.0
    out = Path(tempfile.mkdtemp(prefix="rnea-floor-"))
    try:
        times = {"pyarrow": best(lambda: pc.write_csv(
            pa.table({f"c{j}": X[:, j] for j in range(ncols)}), out / "w.csv"), repeat)}
        if have("polars"):
            import polars as pl
            df = pl.DataFrame({f"c{j}": X[:, j] for j in range(ncols)})
            times["polars"] = best(lambda: df.write_csv(out / "w.csv"), repeat)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    w = min(times, key=times.get)
    return times[w], f"write {w} {times[w]:.2f} s"


def bench_startup(rep, model, data: Path, threads):
    print("\n5. start-up: a 10-row file end to end")
    small = write_trajectory(model, data / f"{model.name}-10.csv", 10)
    out = Path(tempfile.mkdtemp(prefix="rnea-bench-"))
    try:
        args = ["torques", model.name, small, "-o", out / "tau.csv"]
        run_cli(args)
        ours, _ = run_cli(args, repeat=7)
        ref = run_python("import numpy, pandas", 7) if have("pandas") else None
        if ref:
            rep.add("start-up, 10 rows end to end", f"{ours:.3f} s",
                    f"python -c 'import numpy, pandas' {ref:.3f} s", f"{ours / ref:.2f}x",
                    "<= 1.5x", ours / ref <= 1.5)
        else:
            rep.note("pandas is not installed: no start-up reference")
        mods = subprocess.run(
            [sys.executable, "-c", "import sys, rnea.cli.main, rnea.pipeline; print(' '.join("
             "m for m in ('numba', 'llvmlite', 'polars', 'pandas', 'scipy', 'sympy', "
             "'matplotlib', 'dask') if m in sys.modules))"],
            capture_output=True, text=True, check=True).stdout.split()
        rep.add("heavy modules imported by `import rnea.cli.main, rnea.pipeline`",
                ", ".join(mods) or "none", "", "", "none", not mods)
    finally:
        shutil.rmtree(out, ignore_errors=True)


def bench_progress(rep, model, data: Path, N):
    """The bar shows on a terminal's stderr, and nothing shows when stderr is a file."""
    print("\n6. progress bar")
    import pty

    src = write_trajectory(model, data / f"{model.name}-{N}.csv", N)
    out = Path(tempfile.mkdtemp(prefix="rnea-bench-"))
    try:
        cmd = RNEA + ["torques", model.name, str(src), "-o", str(out / "tau.csv")]
        master, slave = pty.openpty()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=slave)
        os.close(slave)
        seen = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
        proc.wait()
        os.close(master)
        quiet = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE).stderr
    finally:
        shutil.rmtree(out, ignore_errors=True)
    shown = b"rnea torques" in seen and b"%" in seen
    rep.add(f"progress bar, {N:,} rows", f"terminal: {'shown' if shown else 'not shown'}; "
            f"file: {len(quiet)} bytes on stderr", "", "", "shown; 0 bytes",
            shown and not quiet)


def bench_formats(rep, model, data: Path, src_csv: Path, N, threads):
    print(f"\n7. Parquet and .csv.gz, {N:,} rows")
    import pyarrow.csv as pc
    import pyarrow.parquet as pq

    pq_src = data / f"{model.name}-{N}.parquet"
    gz_src = data / f"{model.name}-{N}.csv.gz"
    if not pq_src.exists():
        pq.write_table(pc.read_csv(src_csv), pq_src)
    if not gz_src.exists():
        with open(src_csv, "rb") as f, gzip.open(gz_src, "wb", compresslevel=6) as g:
            shutil.copyfileobj(f, g, 1 << 20)
    out = Path(tempfile.mkdtemp(prefix="rnea-bench-"))
    try:
        for src, dest in ((pq_src, "tau.parquet"), (gz_src, "tau.csv.gz")):
            args = ["torques", model.name, src, "-o", out / dest, "--threads", threads]
            run_cli(args)
            ours, _ = run_cli(args, repeat=2)
            floor, how = io_floor(src, N)
            rep.add(f"{src.name.split('.', 1)[1]} in and out, {N:,} rows", f"{ours:.2f} s",
                    f"I/O floor {floor:.2f} s ({how})", f"{ours / floor:.2f}x the floor")
            check_output(model, src, out / dest, N, rep)
    finally:
        shutil.rmtree(out, ignore_errors=True)


# ---------------------------------------------------------------------------------------


def main(argv=None):
    global RNEA
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="ur5")
    p.add_argument("--rows", type=int, default=1_000_000)
    p.add_argument("--big-rows", type=int, default=5_000_000)
    p.add_argument("--dump-rows", type=int, default=200_000)
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--data", type=Path, default=ROOT / "bench-data")
    p.add_argument("--quick", action="store_true", help="small sizes (a smoke test)")
    p.add_argument("--only", nargs="*", default=None,
                   choices=["kernel", "e2e", "memory", "dumps", "startup", "progress",
                            "formats"])
    p.add_argument("--markdown", type=Path, default=None, help="also write the table here")
    a = p.parse_args(argv)
    if a.quick:
        a.rows, a.big_rows, a.dump_rows = 100_000, 300_000, 20_000
    exe = shutil.which("rnea")
    RNEA = [exe] if exe else [sys.executable, "-c", "from rnea.cli.main import main; main()"]
    a.data.mkdir(parents=True, exist_ok=True)
    model = rnea.load_robot(a.robot)
    only = set(a.only or ["kernel", "e2e", "memory", "dumps", "startup", "progress",
                          "formats"])
    rep = Report()
    load = os.getloadavg()
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f
                        if line.startswith("model name")), cpu)
    except OSError:
        pass
    print(f"rnea {rnea.__version__}, {model.name} ({model.n} joints), {os.cpu_count()} cores "
          f"({cpu}), threads {a.threads}, core ISA {rnea.core.isa()}, "
          f"load average {load[0]:.1f}")
    if "kernel" in only:
        bench_kernel(rep, model, a.rows, a.threads)
    src = None
    if "e2e" in only:
        src = bench_end_to_end(rep, model, a.data, a.rows, a.threads)
    if "memory" in only:
        bench_memory(rep, model, a.data, a.rows, a.big_rows, a.threads)
    if "dumps" in only:
        bench_dumps(rep, model, a.data, a.dump_rows, a.threads)
    if "startup" in only:
        bench_startup(rep, model, a.data, a.threads)
    if "progress" in only:
        # A long run: the bar waits a second before it shows, and 1M rows take about one.
        bench_progress(rep, model, a.data, a.big_rows)
    if "formats" in only:
        src = src or write_trajectory(model, a.data / f"{model.name}-{a.rows}.csv", a.rows)
        bench_formats(rep, model, a.data, src, a.rows, a.threads)
    rep.note(f"load average at the end {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
             f"(at the start {load[0]:.1f}); the ratios compare figures of this one run")
    if not have("polars"):
        rep.note("polars is not installed: the floor uses pyarrow's CSV writer")
    print("\n" + rep.markdown())
    if a.markdown:
        a.markdown.write_text(rep.markdown())


if __name__ == "__main__":
    main()
