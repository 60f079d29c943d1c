"""End-to-end targets of the ``rnea torques`` command, each beside an I/O floor timed in
the same run: CSV to CSV, Parquet and .csv.gz in and out, ``--dump-dir``, peak memory in
the row count, and start-up on a tiny file (plus the progress bar's behaviour).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from . import data
from .common import RNEA, have, run_cli, run_command, run_python, scratch, section
from .references import cold_csv_floor, cold_parquet_floor, io_floor, read_floor, write_floor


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
    with scratch() as out:
        args = ["torques", model.name, src, "-o", out / "tau.csv", "--threads", threads]
        run_cli(args)  # warms the file cache
        ours, _, cpu = run_cli(args, repeat=3, cpu=True)
        # The floor writes an N x n table, as the old script's did (rnea also writes t).
        floor, how = io_floor(src, N, model.n)
        rep.add(
            f"end to end, {N:,} rows, CSV",
            f"{ours:.2f} s",
            f"I/O floor {floor:.2f} s ({how})",
            f"{ours / floor:.2f}x the floor",
            "<= 1.3x (goal 1.0x)",
            ours / floor <= 1.3,
        )
        check_output(rep, model, out / "tau.csv", N)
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
            run_cli(args)
            ours, _ = run_cli(args, repeat=2)
            if ext == ".parquet":
                # The target's reference is pyarrow itself: read the file, write the table.
                floor, how = io_floor(src, N, model.n + 1, only="pyarrow")
                rep.add(
                    f"parquet in and out, {N:,} rows",
                    f"{ours:.2f} s",
                    f"pyarrow {floor:.2f} s ({how})",
                    f"{ours / floor:.2f}x",
                    "<= 2x",
                    ours / floor <= 2.0,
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
            else:
                floor, how = io_floor(src, N, model.n)
                rep.add(
                    f"csv.gz in and out, {N:,} rows",
                    f"{ours:.2f} s",
                    f"I/O floor {floor:.2f} s ({how})",
                    f"{ours / floor:.2f}x the floor",
                )
            check_output(rep, model, out / dest, N)


def bench_dumps(rep, model, data_dir: Path, N, threads):
    section(f"--dump-dir on {N:,} rows")
    src = data.trajectory_file(model, data_dir, N)
    with scratch() as out:
        args = [
            "torques",
            model.name,
            src,
            "-o",
            out / "tau.csv",
            "--dump-dir",
            out / "d",
            "--threads",
            threads,
        ]
        run_cli(args)
        ours, _ = run_cli(args, repeat=3)
        widths = {}
        for p in sorted((out / "d").iterdir()):
            with open(p) as f:
                widths[p.name] = len(f.readline().split(","))
    # The floor: read the input, write tau and every dump table (same shapes, floats), one
    # file each, with the fastest library.
    read, rname = read_floor(src)
    write, wname = write_floor(N, [model.n + 1, *list(widths.values())])
    floor = read + write
    rep.add(
        f"--dump-dir, {N:,} rows ({len(widths)} tables, {sum(widths.values())} columns)",
        f"{ours:.2f} s",
        f"I/O floor {floor:.2f} s (read {rname} {read:.2f} s + write {wname} {write:.2f} s)",
        f"{ours / floor:.2f}x the floor",
        "<= 1.5x",
        ours / floor <= 1.5,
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
    with scratch() as out:
        args = ["torques", model.name, small, "-o", out / "tau.csv"]
        run_cli(args)
        ours, _ = run_cli(args, repeat=7)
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
