"""End-to-end targets of the ``rnea torques`` command, each beside an I/O floor timed in
the same run: CSV to CSV, Parquet and .csv.gz in and out, ``--dump-dir``, peak memory in
the row count, and start-up on a tiny file (plus the progress bar's behaviour).

The targets take the I/O at its floor, measured fairly (see docs/performance.md): the
*marginal* cost of a command, its wall time on the N-row file less the same command on a
10-row file of the same columns (start-up has a bound of its own), against a warm read of
the same input (the fastest of pyarrow and polars, in this process) plus a warm write of
the very tables rnea wrote (read back, time column included, written by the fastest
writer); the four timed in turn, :data:`ROUNDS` rounds, the best of each.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import rnea

from . import data
from .common import RNEA, have, run_cli, run_command, run_python, scratch, section
from .references import (
    cold_csv_floor,
    cold_parquet_floor,
    io_floor,
    read_floor,
    readers,
    write_floor,
    writers,
)

#: Rows of the small file whose run is taken off the big one's.
SMALL_ROWS = 10
#: Rounds of each timing (the best taken): on the shared 2-core machine the best of three
#: still moved by a third between runs.
ROUNDS = 5


@dataclass
class Marginal:
    """Wall seconds of a command on the big file (``big``) and on the small one
    (``small``), each the best of its runs; ``cost`` = big - small. ``rss``: the big runs'
    median peak RSS (MB); ``warm``: (wall, CPU seconds) of the same work called in the
    benchmark's process, warm (best of the rounds), when measured."""

    big: float
    small: float
    rss: float = 0.0
    warm: tuple | None = None

    @property
    def cost(self) -> float:
        return self.big - self.small

    def __str__(self):
        return f"{self.cost:.3f} s ({self.big:.3f} - {self.small:.3f} s on {SMALL_ROWS} rows)"


def _kind(path: Path) -> str:
    name = str(path)
    return "parquet" if name.endswith(".parquet") else "gz" if name.endswith(".gz") else "csv"


def _table_array(path: Path) -> np.ndarray:
    """Every column of a float table written by rnea (the time too), as (rows, k)."""
    if _kind(path) == "parquet":
        import pyarrow.parquet as pq

        table = pq.read_table(path)
    else:
        import pyarrow.csv as pc

        table = pc.read_csv(path)
    return np.column_stack([table.column(j).to_numpy() for j in range(table.num_columns)])


@dataclass
class Floor:
    """The I/O floor of a command: ``read`` s by ``reader``, ``write`` s by ``writer``;
    ``cpu``: the CPU seconds (user + system, every thread) of those two calls."""

    read: float
    reader: str
    write: float
    writer: str
    cpu: float = 0.0

    @property
    def seconds(self) -> float:
        return self.read + self.write

    def __str__(self):
        return (
            f"floor {self.seconds:.3f} s (read {self.reader} {self.read:.3f} s + write "
            f"{self.writer} {self.write:.3f} s)"
        )


def _rewriters(outputs: list[Path], out: Path) -> dict:
    """{library: function writing again, into ``out``, the tables rnea wrote to ``outputs``
    (read back whole now, each to a file of its own format)}, each library writing them
    all; for Parquet, pyarrow also as rnea writes (no dictionary pages), its fastest."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    per = []
    for i, path in enumerate(outputs):
        X, kind = _table_array(path), _kind(path)
        dest = out / f"w{i}{'.parquet' if kind == 'parquet' else '.csv'}"
        fns = writers(kind, X, dest)
        if kind == "parquet":
            t = pa.table({f"c{j}": X[:, j] for j in range(X.shape[1])})
            fns["pyarrow without dictionary"] = lambda t=t, d=dest: pq.write_table(
                t, d, use_dictionary=False
            )
        per.append(fns)
    names = set.intersection(*(set(p) for p in per))
    return {k: (lambda k=k: [p[k]() for p in per]) for k in sorted(names)}


def _seconds(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of ``fn()``, the CPU of every thread of this process."""
    c = resource.getrusage(resource.RUSAGE_SELF)
    t = time.perf_counter()
    fn()
    wall = time.perf_counter() - t
    d = resource.getrusage(resource.RUSAGE_SELF)
    return wall, (d.ru_utime - c.ru_utime) + (d.ru_stime - c.ru_stime)


def measure(
    big_args, small_args, src: Path, outputs, rounds=ROUNDS, warm=None
) -> tuple[Marginal, Floor]:
    """The command on the big file and on the small one, the floor's readers of ``src``
    and its writers of the tables the big run wrote (``outputs()``: their paths, asked
    after a warm-up run of each command, which also fills the file cache), all in turn
    for ``rounds`` rounds: the best of each, so that the figures compared see the same
    moments of a shared machine. ``warm``: the command's work as a call in this process,
    timed in the same rounds (after a first call), warm as the floor's calls are."""
    run_cli(big_args)
    run_cli(small_args)
    reads = readers(src)
    if warm is not None:
        warm()
    with scratch("rnea-floor-") as out:
        writes = _rewriters(outputs(), out)
        big, small, rss, hot = [], [], [], []
        r: dict = {k: [] for k in reads}
        w: dict = {k: [] for k in writes}
        for _ in range(rounds):
            secs, mb = run_cli(big_args)
            big.append(secs)
            rss.append(mb)
            small.append(run_cli(small_args)[0])
            for k, f in reads.items():
                r[k].append(_seconds(f))
            for k, f in writes.items():
                w[k].append(_seconds(f))
            if warm is not None:
                hot.append(_seconds(warm))
    rk = min(r, key=lambda k: min(r[k]))
    wk = min(w, key=lambda k: min(w[k]))
    read, write = min(r[rk]), min(w[wk])
    return (
        Marginal(min(big), min(small), float(np.median(rss)), min(hot) if hot else None),
        Floor(read[0], rk, write[0], wk, read[1] + write[1]),
    )


def add_marginal(rep, figure, m: Marginal, floor: Floor, target: float, goal: float | None):
    ratio = m.cost / floor.seconds
    rep.add(
        figure,
        str(m),
        str(floor),
        f"{ratio:.2f}x the floor",
        f"<= {target}x" + (f" (goal {goal}x)" if goal else ""),
        ratio <= target,
    )
    return ratio


def check_output(rep, model, tau_path: Path, N):
    """The written torques parse back to exactly the kernel's (the first rows)."""
    rows = min(N, 500_000)
    got = data.read_columns(tau_path, "tau", rows)
    want = data.expected_torques(model, rows)
    if got.shape != want.shape:
        rep.note(f"{tau_path.name}: {got.shape} torques read back, {want.shape} expected")
    elif not np.array_equal(got, want):
        rep.note(
            f"{tau_path.name} re-read differs from the kernel by {np.abs(got - want).max():.2e}"
        )
    else:
        rep.note(f"{tau_path.name} re-reads to exactly the kernel's torques ({rows:,} rows)")


def bench_csv(rep, model, data_dir: Path, N, threads):
    section(f"end to end: rnea torques {model.name} traj.csv -o tau.csv, {N:,} rows")
    src = data.trajectory_file(model, data_dir, N)
    small = data.trajectory_file(model, data_dir, SMALL_ROWS)
    with scratch() as out:
        args = ["torques", model.name, src, "-o", out / "tau.csv", "--threads", threads]
        m, floor = measure(
            args,
            ["torques", model.name, small, "-o", out / "small.csv", "--threads", threads],
            src,
            lambda: [out / "tau.csv"],
        )
        add_marginal(rep, f"end to end, {N:,} rows, CSV to CSV, marginal", m, floor, 0.8, 0.6)
        check_output(rep, model, out / "tau.csv", N)
        ours, _, cpu = run_cli(args, repeat=3, cpu=True)
        # The old method, kept for comparison: the whole command against an N x n table's
        # warm read and write (rnea also writes t), which start-up alone moves.
        floor, how = io_floor(src, N, model.n)
        rep.add(
            f"end to end, {N:,} rows, CSV (old method: whole command)",
            f"{ours:.2f} s",
            f"I/O floor {floor:.2f} s ({how})",
            f"{ours / floor:.2f}x the floor",
        )
        # The floor as a command: what any command line pays before it computes anything
        # (interpreter, imports), beside what rnea pays.
        if have("polars"):
            code = (
                "import sys, numpy as np, polars as pl\n"
                "df = pl.read_csv(sys.argv[1])\n"
                "X = np.random.default_rng(0).standard_normal((df.height, 6)) * 50.0\n"
                "pl.DataFrame({f'c{j}': X[:, j] for j in range(6)}).write_csv(sys.argv[2])"
            )
            cmd = [sys.executable, "-c", code, src, out / "floor.csv"]
            run_command(cmd)
            pfloor, _, pcpu = run_command(cmd, repeat=3, cpu=True)
            rep.add(
                f"end to end, {N:,} rows, vs the floor as a command",
                f"{ours:.2f} s, {cpu:.2f} CPU s",
                f"python -c 'read polars, write polars' {pfloor:.2f} s, {pcpu:.2f} CPU s",
                f"{ours / pfloor:.2f}x",
            )
            # As for Parquet below: the in-process floor is warm; a command reads once.
            cold = cold_csv_floor(src, N, model.n, out / "cold.csv")
            rep.add(
                f"end to end, {N:,} rows, vs polars cold",
                f"{ours:.2f} s",
                f"polars read + write, first calls of a new process {cold:.2f} s",
                f"{ours / cold:.2f}x",
            )
    return src


def bench_formats(rep, model, data_dir: Path, N, threads):
    section(f"Parquet and .csv.gz in and out, {N:,} rows")
    with scratch() as out:
        for ext, dest in ((".parquet", "tau.parquet"), (".csv.gz", "tau.csv.gz")):
            src = data.trajectory_file(model, data_dir, N, ext)
            args = ["torques", model.name, src, "-o", out / dest, "--threads", threads]
            if ext == ".parquet":
                small = data.trajectory_file(model, data_dir, SMALL_ROWS, ext)
                from rnea.jobs.torques import torques

                m, floor = measure(
                    args,
                    ["torques", model.name, small, "-o", out / f"small{ext}", "--threads", threads],
                    src,
                    lambda dest=dest: [out / dest],
                    warm=lambda src=src: torques(
                        model, str(src), str(out / "warm.parquet"), threads=threads
                    ),
                )
                add_marginal(rep, f"parquet to parquet, {N:,} rows, marginal", m, floor, 1.2, 1.0)
                _parquet_bounds(rep, model, N, m, floor)
                ours = m.big
                # The old method, kept for comparison: the whole command against pyarrow
                # reading the file and writing an N x (n + 1) table, warm.
                floor, how = io_floor(src, N, model.n + 1, only="pyarrow")
                rep.add(
                    f"parquet in and out, {N:,} rows (old method: whole command)",
                    f"{ours:.2f} s",
                    f"pyarrow {floor:.2f} s ({how})",
                    f"{ours / floor:.2f}x",
                )
                # The same floor as a command: the interpreter and pyarrow's import, which
                # any command pays before its first byte, beside what rnea pays.
                code = (
                    "import sys, numpy as np, pyarrow as pa, pyarrow.parquet as pq\n"
                    "t = pq.read_table(sys.argv[1])\n"
                    "X = np.random.default_rng(0).standard_normal((t.num_rows, 7)) * 50.0\n"
                    "pq.write_table(pa.table({f'c{j}': X[:, j] for j in range(7)}), "
                    "sys.argv[2], use_dictionary=False)"
                )
                cmd = [sys.executable, "-c", code, src, out / "floor.parquet"]
                run_command(cmd)
                pfloor, _ = run_command(cmd, repeat=2)
                rep.add(
                    f"parquet in and out, {N:,} rows, vs the floor as a command",
                    f"{ours:.2f} s",
                    f"python -c 'read pyarrow, write pyarrow' {pfloor:.2f} s",
                    f"{ours / pfloor:.2f}x",
                )
                # The in-process floor above is warm (its best of three calls reuses
                # pyarrow's pool and threads); a command reads the file once, cold. The
                # same two calls, timed once in a new process, imports not counted:
                cold = cold_parquet_floor(src, N, model.n + 1, out / "cold.parquet")
                rep.add(
                    f"parquet in and out, {N:,} rows, vs pyarrow cold",
                    f"{ours:.2f} s",
                    f"pyarrow read + write, first calls of a new process {cold:.2f} s",
                    f"{ours / cold:.2f}x",
                )
                # The marginal cost against that cold floor: both pay the first touch
                # of their memory and the first calls of pyarrow's threads, which the warm
                # floor of the target (its best of three in this process) does not.
                rep.add(
                    f"parquet to parquet, {N:,} rows, marginal, vs pyarrow cold",
                    str(m),
                    f"pyarrow read + write, first calls of a new process {cold:.3f} s",
                    f"{m.cost / cold:.2f}x",
                )
            else:
                run_cli(args)
                ours, _ = run_cli(args, repeat=2)
                floor, how = io_floor(src, N, model.n)
                rep.add(
                    f"csv.gz in and out, {N:,} rows",
                    f"{ours:.2f} s",
                    f"I/O floor {floor:.2f} s ({how})",
                    f"{ours / floor:.2f}x the floor",
                )
            check_output(rep, model, out / dest, N)


def _parquet_bounds(rep, model, N, m: Marginal, floor: Floor):
    """What the Parquet target compares, piece by piece: the same work warm in this
    process beside the warm floor (both warm), the floor's CPU and the kernel's, the
    best a command could do with both cores busy all along (the floor's CPU plus the
    kernel's, over 2), and the command's peak memory."""
    wall, cpu = m.warm
    rep.add(
        f"parquet to parquet, {N:,} rows, both warm (the job called in this process)",
        f"{wall:.3f} s, {cpu:.3f} CPU s",
        f"{floor}, {floor.cpu:.3f} CPU s",
        f"{wall / floor.seconds:.2f}x the floor",
    )
    _, q, qd, qdd = data.sine_trajectory(model.n, N)
    kernel = min(
        _seconds(lambda: rnea.inverse_dynamics(model, q, qd, qdd, threads=1))[1] for _ in range(3)
    )
    best = (floor.cpu + kernel) / 2
    rep.add(
        f"parquet to parquet, {N:,} rows, at best on 2 cores",
        f"(floor {floor.cpu:.3f} + kernel {kernel:.3f} CPU s) / 2 = {best:.3f} s",
        f"floor {floor.seconds:.3f} s",
        f"{best / floor.seconds:.2f}x the floor",
    )
    rep.add(f"parquet to parquet, {N:,} rows, peak RSS (median of {ROUNDS})", f"{m.rss:.0f} MB")


def bench_dumps(rep, model, data_dir: Path, N, threads):
    section(f"--dump-dir on {N:,} rows")
    src = data.trajectory_file(model, data_dir, N)
    small = data.trajectory_file(model, data_dir, SMALL_ROWS)
    with scratch() as out:

        def args(source, name):
            return [
                "torques",
                model.name,
                source,
                "-o",
                out / f"{name}.csv",
                "--dump-dir",
                out / name,
                "--threads",
                threads,
            ]

        def tables():
            return [out / "big.csv", *sorted((out / "big").iterdir())]

        m, floor = measure(args(src, "big"), args(small, "small"), src, tables)
        widths = {}
        for p in tables()[1:]:
            with open(p) as f:
                widths[p.name] = len(f.readline().split(","))
        shape = f"{len(widths)} tables, {sum(widths.values())} columns"
        add_marginal(rep, f"--dump-dir, {N:,} rows ({shape}), marginal", m, floor, 1.0, None)
    # The old method, kept for comparison: the whole command against reading the input
    # and writing random tables of the same shapes, tau and every dump table.
    read, rname = read_floor(src)
    write, wname = write_floor(N, [model.n + 1, *list(widths.values())])
    floor = read + write
    rep.add(
        f"--dump-dir, {N:,} rows (old method: whole command)",
        f"{m.big:.2f} s",
        f"I/O floor {floor:.2f} s (read {rname} {read:.2f} s + write {wname} {write:.2f} s)",
        f"{m.big / floor:.2f}x the floor",
    )


def bench_memory(rep, model, data_dir: Path, N1, N5, threads):
    section(f"memory: peak RSS for {N1:,} and {N5:,} rows")
    small = data.trajectory_file(model, data_dir, N1)
    big = data.trajectory_file(model, data_dir, N5)
    # The peak of one run moves by some 20 % with how the reader's, the kernel's and the
    # writer's buffers happen to overlap (the RSS rises and falls within a run, without
    # trend): the medians of three runs each are compared, the range printed beside them.
    rss1, rss5, secs = [], [], []
    with scratch() as out:
        for _ in range(3):
            rss1.append(
                run_cli(["torques", model.name, small, "-o", out / "a.csv", "--threads", threads])[
                    1
                ]
            )
            t5, r5 = run_cli(
                ["torques", model.name, big, "-o", out / "b.csv", "--threads", threads]
            )
            rss5.append(r5)
            secs.append(t5)
    m1, m5 = float(np.median(rss1)), float(np.median(rss5))
    rep.add(
        f"peak RSS, {N5:,} rows vs {N1:,} (median of 3)",
        f"{m5:.0f} MB ({min(rss5):.0f}-{max(rss5):.0f})",
        f"{m1:.0f} MB ({min(rss1):.0f}-{max(rss1):.0f})",
        f"{m5 / m1:.2f}x",
        "<= 1.2x and < 500 MB",
        m5 / m1 <= 1.2 and max(rss5) < 500,
    )
    secs5 = min(secs)
    rep.add(f"end to end, {N5:,} rows, CSV", f"{secs5:.2f} s ({N5 / secs5 / 1e6:.2f} M rows/s)")


HEAVY = ("numba", "llvmlite", "polars", "pandas", "scipy", "sympy", "matplotlib", "dask")


def bench_startup(rep, model, data_dir: Path):
    section("start-up: a 10-row file end to end")
    small = data.trajectory_file(model, data_dir, 10)
    # rnea with its modules' bytecode, as an installed package has it (pip compiles a
    # package when it installs it; the reference's numpy and pandas run from theirs): the
    # first run writes it into a scratch cache, outside the tree. Under
    # PYTHONDONTWRITEBYTECODE (this environment's) each run would compile every module of
    # an editable install anew: that figure is printed beside it.
    uncompiled = bool(os.environ.get("PYTHONDONTWRITEBYTECODE"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    with scratch() as out, scratch("rnea-pyc-") as pyc:
        env["PYTHONPYCACHEPREFIX"] = str(pyc)
        args = ["torques", model.name, small, "-o", out / "tau.csv"]
        run_cli(args, env=env)
        ours, _ = run_cli(args, repeat=7, env=env)
        bare = run_cli(args, repeat=7)[0] if uncompiled else None
    if have("pandas"):
        ref = run_python("import numpy, pandas", 7)
        rep.add(
            "start-up, 10 rows end to end",
            f"{ours:.3f} s",
            f"python -c 'import numpy, pandas' {ref:.3f} s",
            f"{ours / ref:.2f}x",
            "<= 0.5x",
            ours / ref <= 0.5,
        )
        if bare is not None:
            rep.add(
                "start-up, 10 rows, rnea's modules compiled in each run (PYTHONDONTWRITEBYTECODE)",
                f"{bare:.3f} s",
                f"python -c 'import numpy, pandas' {ref:.3f} s",
                f"{bare / ref:.2f}x",
            )
    else:
        rep.add("start-up, 10 rows end to end", f"{ours:.3f} s")
        rep.note("pandas is not installed: no start-up reference")
    code = (
        f"import sys, rnea, rnea.cli.main; print(' '.join(m for m in {HEAVY!r} "
        "if m in sys.modules))"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        rep.note(f"`import rnea, rnea.cli.main` failed: {proc.stderr.strip()[-200:]}")
        return
    mods = proc.stdout.split()
    rep.add(
        "heavy modules imported by `import rnea, rnea.cli.main`",
        ", ".join(mods) or "none",
        "",
        "",
        "none",
        not mods,
    )


def bench_progress(rep, model, data_dir: Path, N):
    """The bar shows on a terminal's stderr, and nothing shows when stderr is a file."""
    section("progress bar")
    import pty

    src = data.trajectory_file(model, data_dir, N)
    with scratch() as out:
        cmd = [*RNEA, "torques", model.name, str(src), "-o", str(out / "tau.csv")]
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
        quiet = subprocess.run(
            cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False
        ).stderr
    shown = b"rnea torques" in seen and b"%" in seen
    rep.add(
        f"progress bar, {N:,} rows",
        f"terminal: {'shown' if shown else 'not shown'}; file: {len(quiet)} bytes on stderr",
        "",
        "",
        "shown; 0 bytes",
        shown and not quiet,
    )
