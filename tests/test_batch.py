"""Batches of files (rnea.batch, `rnea torques ROBOT FILES... --out-dir DIR`).

The reference for every output is the single-file run (`rnea torques ROBOT FILE -o OUT`),
itself tested against closed forms elsewhere: a batch must reproduce it byte for byte,
whether it runs serially, in worker processes, or with big files cut into parts, whatever
the files' line ends; a directory it cannot read is an error, not a file skipped.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import pty
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import (
    RUN,
    DyingRobot,
    assert_one_line_error,
    file_tree,
    invoke,
    planar_trajectory,
    snapshot,
    write_trajectory,
)

from rnea.cli.main import cli
from rnea.errors import RneaError, RneaWarning
from rnea.jobs import dask as jobs_dask
from rnea.jobs import plan as jobs_plan
from rnea.jobs import pool as jobs_pool
from rnea.jobs import split as jobs_split
from rnea.jobs.table import DUMP_FILES
from rnea.model import builtin_path

ROBOT = "mr-3link"


def corrupt(path, line, column, text="oops"):
    """Replace the cell of 1-based ``line`` in the 0-based ``column`` of a CSV file."""
    lines = Path(path).read_text().splitlines(keepends=True)
    cells = lines[line - 1].rstrip("\n").split(",")
    cells[column] = text
    lines[line - 1] = ",".join(cells) + "\n"
    Path(path).write_text("".join(lines))


@dataclass
class Ran:
    returncode: int
    stdout: str
    stderr: str


def rnea(*args, cwd):
    """The CLI in-process (worker processes are spawned all the same), run in ``cwd``."""
    assert Path(cwd).resolve() == Path.cwd().resolve()
    result = CliRunner().invoke(cli, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return Ran(result.exit_code, result.stdout, result.stderr)


@pytest.fixture
def logs(tmp_path, monkeypatch):
    """A directory tree of logs: three levels, CSV and Parquet, and things to ignore."""
    monkeypatch.chdir(tmp_path)
    write_trajectory("logs/a.csv", 120, 1)
    write_trajectory("logs/b.csv", 7, 2)
    write_trajectory("logs/day1/c.csv", 150, 3)
    write_trajectory("logs/day1/deep/d.parquet", 40, 4)
    write_trajectory("logs/day2/e.csv", 1, 5)
    write_trajectory("logs/.hidden/x.csv", 5, 6)
    write_trajectory("logs/.y.csv", 5, 7)
    Path("logs/notes.txt").write_text("not a table\n")
    return tmp_path


EXPECTED = ["a.csv", "b.csv", "day1/c.csv", "day1/deep/d.parquet", "day2/e.csv"]


def reference(tmp_path, names, dumps=False):
    """Each file of ``logs/`` through the single-file command, the way a user runs it."""
    ref = tmp_path / "reference"
    for name in names:
        out = ref / "out" / name
        out.parent.mkdir(parents=True, exist_ok=True)
        args = ["torques", ROBOT, f"logs/{name}", "-o", out]
        if dumps:
            d = ref / "dumps" / name.split(".")[0]
            d.parent.mkdir(parents=True, exist_ok=True)
            args += ["--dump-dir", d]
        r = rnea(*args, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
    return ref


def test_plan_mirrors_a_directory_tree(logs):
    jobs = jobs_plan.plan(["logs"], "out", dump_dir="dumps")
    assert [j.name for j in jobs] == [os.path.join("logs", n) for n in EXPECTED]
    assert [os.path.relpath(j.dest, logs / "out") for j in jobs] == EXPECTED
    assert [os.path.relpath(j.dump_dir, logs / "dumps") for j in jobs] == [
        "a",
        "b",
        "day1/c",
        "day1/deep/d",
        "day2/e",
    ]
    # Files given one by one go to the top of the output directory.
    jobs = jobs_plan.plan(["logs/day1/c.csv", "logs/a.csv"], "out")
    assert [os.path.relpath(j.dest, logs / "out") for j in jobs] == ["c.csv", "a.csv"]


def test_plan_does_not_walk_its_own_outputs(logs):
    (logs / "logs/torques").mkdir()
    write_trajectory("logs/torques/a.csv", 3, 0)  # a previous run's output
    jobs = jobs_plan.plan(["logs"], "logs/torques")
    assert [os.path.relpath(j.source, logs / "logs") for j in jobs] == EXPECTED


def test_plan_refuses_collisions_and_overwriting_inputs(logs):
    write_trajectory("other/a.csv", 3, 0)
    with pytest.raises(RneaError, match=r"logs/a.csv and other/a.csv would both be written"):
        jobs_plan.plan(["logs/a.csv", "other/a.csv"], "out")
    with pytest.raises(RneaError, match="output would overwrite an input"):
        jobs_plan.plan(["logs/a.csv"], "logs")
    with pytest.raises(RneaError, match="stdin"):
        jobs_plan.plan(["-"], "out")


def test_parallel_equals_serial_equals_single_file_runs(logs):
    ref = reference(logs, EXPECTED, dumps=True)
    serial = rnea(
        "torques", ROBOT, "logs", "--out-dir", "s", "--dump-dir", "sd", "-j", "1", cwd=logs
    )
    parallel = rnea(
        "torques", ROBOT, "logs", "--out-dir", "p", "--dump-dir", "pd", "-j", "2", cwd=logs
    )
    for r in (serial, parallel):
        assert r.returncode == 0, r.stderr
        assert r.stdout == ""
        assert r.stderr == "rnea: 5 files done (318 rows)\n"
    assert file_tree(logs / "s") == file_tree(logs / "p") == file_tree(ref / "out")
    assert file_tree(logs / "sd") == file_tree(logs / "pd") == file_tree(ref / "dumps")
    names = sorted(os.listdir(ref / "dumps/a"))
    assert set(DUMP_FILES) <= set(names)
    assert sorted(file_tree(logs / "pd")) == sorted(
        f"{d}/{f}" for d in ("a", "b", "day1/c", "day1/deep/d", "day2/e") for f in names
    )


def test_a_corrupt_file_among_good_ones(logs):
    corrupt("logs/day1/c.csv", 88, 2)  # line 88 = row 87, column q2
    Path("logs/b.csv").write_text("t,q1,q2\n0,1,2\n")  # columns missing
    good = ["a.csv", "day1/deep/d.parquet", "day2/e.csv"]
    ref = reference(logs, good, dumps=True)
    for jobs in ("1", "2"):
        out, dumps = f"out{jobs}", f"dumps{jobs}"
        r = rnea(
            "torques", ROBOT, "logs", "--out-dir", out, "--dump-dir", dumps, "-j", jobs, cwd=logs
        )
        assert r.returncode == 1
        assert "Traceback" not in r.stderr
        lines = r.stderr.splitlines()
        assert lines[0].startswith("rnea: error: logs/b.csv: header: missing columns q3, ")
        assert lines[1] == (
            "rnea: error: logs/day1/c.csv: line 88 (row 87), column q2: "
            "expected a number, got 'oops'"
        )
        assert lines[2] == ("rnea: 3 files done (161 rows), 2 failed: logs/b.csv, logs/day1/c.csv")
        assert len(lines) == 3
        # The others are complete and right; the failed ones left nothing, not even a
        # temporary file or an empty dump directory.
        assert file_tree(out) == file_tree(ref / "out")
        assert file_tree(dumps) == file_tree(ref / "dumps")
        assert not (logs / dumps / "b").exists()
        assert not (logs / dumps / "day1/c").exists()


def test_a_missing_input_is_one_failure(logs):
    r = rnea("torques", ROBOT, "logs/a.csv", "nope.csv", "--out-dir", "out", cwd=logs)
    assert r.returncode == 1
    assert r.stderr.splitlines() == [
        "rnea: error: nope.csv: cannot read: No such file or directory",
        "rnea: 1 file done (120 rows), 1 failed: nope.csv",
    ]
    assert file_tree(logs / "out") == file_tree(reference(logs, ["a.csv"]) / "out")


NOW = int(time.time())  # later than the checkout of the built-in robot file


def set_mtime(path, seconds):
    os.utime(path, ns=(seconds * 10**9, seconds * 10**9))


def mtime(path):
    return Path(path).stat().st_mtime_ns // 10**9


def test_rerun_skips_what_is_up_to_date_and_force_redoes_it(logs):
    # The robot file counts as an input too: a copy with a known time, older than all else
    # (a built-in's file is as new as the installation, which may be seconds old).
    robot = logs / "robot.yaml"
    shutil.copyfile(builtin_path(ROBOT), robot)
    set_mtime(robot, NOW - 400)
    args = ("torques", str(robot), "logs", "--out-dir", "out", "--dump-dir", "dumps", "-j", "1")
    assert rnea(*args, cwd=logs).returncode == 0
    # Explicit times: the inputs at NOW - 300, their outputs newer, at NOW - 200.
    outputs = [
        p
        for p in list((logs / "out").rglob("*")) + list((logs / "dumps").rglob("*"))
        if p.is_file()
    ]
    for p in (logs / "logs").rglob("*"):
        set_mtime(p, NOW - 300)
    for p in outputs:
        set_mtime(p, NOW - 200)
    r = rnea(*args, cwd=logs)
    assert r.returncode == 0, r.stderr
    assert r.stderr == "rnea: 0 files done (0 rows), 5 up to date (skipped; --force to redo)\n"
    assert all(mtime(p) == NOW - 200 for p in outputs)

    # An input changed after its output, and a dump file gone: those two are redone.
    set_mtime(logs / "logs/day1/c.csv", NOW - 100)
    (logs / "dumps/b/twists.csv").unlink()
    r = rnea(*args, cwd=logs)
    assert r.stderr == ("rnea: 2 files done (157 rows), 3 up to date (skipped; --force to redo)\n")
    assert mtime(logs / "out/day1/c.csv") >= NOW - 1
    assert mtime(logs / "out/b.csv") >= NOW - 1
    assert mtime(logs / "out/a.csv") == NOW - 200

    r = rnea(*args, "--force", cwd=logs)
    assert r.stderr == "rnea: 5 files done (318 rows)\n"
    assert mtime(logs / "out/a.csv") >= NOW - 1
    assert file_tree(logs / "out") == file_tree(reference(logs, EXPECTED) / "out")


def test_a_robot_file_newer_than_the_outputs_redoes_them(logs):
    robot = logs / "arm.yaml"
    robot.write_text(Path(jobs_plan.Robot.load(ROBOT).path).read_text())
    args = ("torques", robot, "logs/a.csv", "--out-dir", "out", "-j", "1")
    assert rnea(*args, cwd=logs).returncode == 0
    set_mtime(logs / "logs/a.csv", NOW - 300)
    set_mtime(logs / "out/a.csv", NOW - 200)
    set_mtime(robot, NOW - 250)
    assert "1 up to date" in rnea(*args, cwd=logs).stderr
    set_mtime(robot, NOW - 100)
    assert rnea(*args, cwd=logs).stderr == "rnea: 1 file done (120 rows)\n"


def test_files_in_parts_join_to_the_whole(logs):
    """Byte ranges of a file (the Dask path for big files), here run in this process."""
    ref = reference(logs, ["a.csv", "day1/c.csv"], dumps=True)
    jobs = jobs_plan.plan(["logs/day1/c.csv"], "out")
    parts = jobs_split.split(jobs[0], 1000)
    assert len(parts) > 5
    data = Path("logs/day1/c.csv").read_bytes()
    assert parts[0].start == data.index(b"\n") + 1
    assert parts[-1].end == len(data)
    assert all(
        a.end == b.start and data[a.end - 1 : a.end] == b"\n" for a, b in itertools.pairwise(parts)
    )

    s = jobs_pool.run(
        ROBOT,
        ["logs/a.csv", "logs/day1/c.csv", "logs/day1/deep/d.parquet"],
        "out",
        dump_dir="dumps",
        jobs=1,
        split_bytes=1000,
    )
    assert [r.error for r in s.results] == [None] * 3
    assert [r.rows for r in s.results] == [120, 150, 40]
    got = file_tree(logs / "out")
    assert got.pop("d.parquet")
    assert got == {
        "a.csv": (ref / "out/a.csv").read_bytes(),
        "c.csv": (ref / "out/day1/c.csv").read_bytes(),
    }
    assert file_tree(logs / "dumps/c") == file_tree(ref / "dumps/day1/c")
    assert not [p for p in (logs / "out").iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("jobs", [1, 2])
def test_an_error_in_a_part_names_the_whole_files_line(logs, jobs):
    corrupt("logs/day1/c.csv", 131, 4, "")  # line 131 = row 130, qd1 empty
    whole = rnea("torques", ROBOT, "logs/day1/c.csv", "-o", "c.csv", cwd=logs)
    assert whole.returncode == 1
    s = jobs_pool.run(ROBOT, ["logs/day1/c.csv", "logs/a.csv"], "out", jobs=jobs, split_bytes=700)
    assert s.results[0].error == (
        "logs/day1/c.csv: line 131 (row 130), column qd1: expected a number, the cell is empty"
    )
    assert whole.stderr == f"rnea: error: {s.results[0].error}\n"
    assert s.results[1].ok
    assert sorted(os.listdir(logs / "out")) == ["a.csv"]  # no stage or temporary left


def test_one_trajectory_without_out_dir_is_unchanged(logs):
    r = rnea("torques", ROBOT, "logs/a.csv", cwd=logs)
    assert r.returncode == 0
    assert r.stderr == ""
    assert r.stdout.encode() == (reference(logs, ["a.csv"]) / "out/a.csv").read_bytes()
    for args, message in [
        (["logs/a.csv", "logs/b.csv"], "2 inputs given: several inputs need --out-dir"),
        (["logs"], "logs: is a directory: give --out-dir DIR"),
        (["logs/a.csv", "-j", "2"], "-j/--jobs, --force and --scheduler need --out-dir"),
        (["logs/a.csv", "--out-dir", "o", "-o", "x.csv"], "-o/--output is for one TRAJ"),
        (["--out-dir", "o"], "no input files"),
        (["logs/a.csv", "--out-dir", "no/such/dir"], "cannot create the output directory"),
    ]:
        r = rnea("torques", ROBOT, *args, cwd=logs)
        assert r.returncode == 1
        assert r.stderr.startswith("rnea: error: "), r.stderr
        assert message in r.stderr, r.stderr
        assert len(r.stderr.splitlines()) == 1


def test_progress_bar_only_on_a_terminal(logs):
    master, slave = pty.openpty()
    try:
        p = subprocess.run(
            [*RUN, "torques", ROBOT, "logs", "--out-dir", "out", "-j", "1"],
            cwd=logs,
            stdout=subprocess.PIPE,
            stderr=slave,
            timeout=120,
        )
        os.close(slave)
        slave = None
        chunks = []
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # the terminal is closed once the child is gone
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        if slave is not None:
            os.close(slave)
        os.close(master)
    shown = b"".join(chunks).decode()
    assert p.returncode == 0
    assert "5/5" in shown
    assert shown.rstrip().endswith("rnea: 5 files done (318 rows)")


def test_small_files_are_grouped_for_dask_but_keep_every_slot_busy(logs, monkeypatch):
    for i in range(40):
        write_trajectory(f"many/f{i:02d}.csv", 3, i)
    jobs = jobs_plan.plan(["many"], "out")
    assert [len(g) for g in jobs_dask.bundles(jobs, 2)] == [5] * 8  # 40 // (4 * 2)
    assert [len(g) for g in jobs_dask.bundles(jobs, 100)] == [1] * 40
    assert [j for g in jobs_dask.bundles(jobs, 1) for j in g] == jobs
    cap = 3 * os.path.getsize("many/f00.csv")
    monkeypatch.setattr(jobs_dask, "BUNDLE_BYTES", cap)
    groups = jobs_dask.bundles(jobs, 1)
    assert max(len(g) for g in groups) >= 2
    assert all(sum(os.path.getsize(j.source) for j in g) <= cap for g in groups)


def test_derived_velocities_in_a_batch_equal_the_single_file_run(logs):
    from rnea.jobs.differentiate import Derivation

    single = rnea("torques", ROBOT, "logs/a.csv", "--derive", "-o", "single.csv", cwd=logs)
    assert single.returncode == 0, single.stderr
    s = jobs_pool.run(
        ROBOT,
        ["logs/a.csv", "logs/day1/c.csv"],
        "out",
        jobs=2,
        options=jobs_plan.Options(derive=Derivation()),
        split_bytes=1000,
    )
    assert [r.error for r in s.results] == [None, None]
    assert (logs / "out/a.csv").read_bytes() == (logs / "single.csv").read_bytes()
    assert (logs / "out/a.csv").read_bytes() != (
        reference(logs, ["a.csv"]) / "out/a.csv"
    ).read_bytes()


def dying(markers, deaths):
    r = jobs_plan.Robot.load(ROBOT)
    Path(markers).mkdir(exist_ok=True)
    return DyingRobot(r.text, r.source, r.urdf, r.path, markers=str(markers), deaths=deaths)


def test_a_worker_process_that_dies_is_replaced_and_its_file_redone(logs):
    ref = reference(logs, EXPECTED)
    s = jobs_pool.run(dying(logs / "markers", 1), ["logs"], "out", jobs=2)
    assert (logs / "markers/death-0").exists()
    assert [r.error for r in s.results] == [None] * 5
    assert file_tree(logs / "out") == file_tree(ref / "out")


def test_a_file_that_kills_every_worker_is_given_up(logs):
    s = jobs_pool.run(dying(logs / "markers", 99), ["logs/a.csv", "logs/b.csv"], "out", jobs=2)
    assert [r.error for r in s.results] == [
        f"logs/{f}: the worker process died {jobs_plan.ATTEMPTS} times (killed, or out of memory)"
        for f in ("a.csv", "b.csv")
    ]
    assert os.listdir(logs / "out") == []


def test_a_batch_takes_units_ranges_names_and_model_edits(tmp_path):
    """--degrees, --time-unit, --start/--end, --every, --names, --gravity and --payload in
    --out-dir mode give each file's single-run output, byte for byte."""
    import numpy as np
    from conftest import write_csv

    rng = np.random.default_rng(21)
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 7)]
    src = tmp_path / "in"
    src.mkdir()
    for k in range(2):
        rows = np.column_stack([np.arange(300) * 2.0 + k, rng.normal(0, 40, (300, 18))])
        write_csv(src / f"log{k}.csv", header, rows)
    for extra in (
        [
            "--degrees",
            "--time-unit",
            "ms",
            "--names",
            "joints",
            "--gravity",
            "0,0,-3",
            "--payload",
            "2:0,0,0.1",
        ],
        ["--time-unit", "ms", "--start", "0.1", "--end", "0.4", "--every", "3"],
    ):
        out = tmp_path / f"out{len(extra)}"
        r = CliRunner().invoke(
            cli,
            ["torques", "ur5", str(src), "--out-dir", str(out), "-j", "1", *extra],
            catch_exceptions=False,
        )
        assert r.exit_code == 0, r.output
        for k in range(2):
            one = CliRunner().invoke(
                cli, ["torques", "ur5", str(src / f"log{k}.csv"), *extra], catch_exceptions=False
            )
            assert one.exit_code == 0, one.output
            assert (out / f"log{k}.csv").read_text() == one.stdout


def test_parts_of_a_cut_file_take_units_and_a_range_is_never_cut(tmp_path):
    """A big CSV cut into parts keeps --degrees per part; a --start/--every run is not cut
    (--every counts from the file's first row)."""
    import numpy as np
    from conftest import write_csv

    from rnea.jobs.table import TableOptions

    rng = np.random.default_rng(22)
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 7)]
    src = tmp_path / "in"
    src.mkdir()
    rows = np.column_stack([np.arange(2000) * 0.001, rng.normal(0, 40, (2000, 18))])
    write_csv(src / "big.csv", header, rows)
    robot = jobs_plan.Robot.load("ur5")
    for table, cut in (
        (TableOptions(degrees=True), True),
        (TableOptions(start=0.5, every=3), False),
    ):
        options = jobs_plan.Options(table=table)
        job = jobs_plan.Job("big.csv", str(src / "big.csv"), str(tmp_path / "o.csv"))
        assert jobs_split.splittable(job, 4096, options) is cut
        out = tmp_path / f"out-{cut}"
        # radians of up to 170: the run says they look like degrees (and reads them as asked)
        said = (
            contextlib.nullcontext()
            if table.degrees
            else pytest.warns(RneaWarning, match="look like degrees")
        )
        with said:
            summary = jobs_pool.run(
                robot, [str(src)], str(out), options=options, jobs=1, split_bytes=4096
            )
        assert not summary.failed
        one = CliRunner().invoke(
            cli,
            [
                "torques",
                "ur5",
                str(src / "big.csv"),
                *(["--degrees"] if cut else ["--start", "0.5", "--every", "3"]),
            ],
            catch_exceptions=False,
        )
        assert (out / "big.csv").read_text() == one.stdout


# ---------------------------------------------------------------------------------------
# Line ends and unreadable directories


def test_batch_reads_cr_files_whole(workdir):
    from rnea.jobs import plan as jobs_plan
    from rnea.jobs import pool as jobs_pool

    Path("logs").mkdir()
    Path("logs/a.csv").write_bytes(planar_trajectory(50).replace("\n", "\r").encode())
    Path("logs/b.csv").write_bytes(planar_trajectory(50).replace("\n", "\r\n").encode())
    summary = jobs_pool.run(
        jobs_plan.Robot.load("planar-2r"),
        ["logs"],
        "out",
        split_bytes=100,
        options=jobs_plan.Options(),
    )
    assert all(r.ok for r in summary.results), summary
    assert Path("out/a.csv").read_text().count("\n") == 51
    assert Path("out/b.csv").read_text() == Path("out/a.csv").read_text()


def test_a_batch_over_an_unreadable_directory_is_an_error(workdir, monkeypatch):
    Path("logs/secret").mkdir(parents=True)
    Path("logs/a.csv").write_text(planar_trajectory())
    Path("logs/secret/b.csv").write_text(planar_trajectory())
    real = os.scandir

    def scandir(path="."):
        if os.path.basename(str(path)) == "secret":
            raise PermissionError(13, "Permission denied", str(path))
        return real(path)

    monkeypatch.setattr(os, "scandir", scandir)
    before = snapshot(workdir)
    assert_one_line_error(
        invoke(["torques", "planar-2r", "logs", "--out-dir", "out"]),
        "logs/secret",
        "Permission denied",
    )
    assert snapshot(workdir) == before
