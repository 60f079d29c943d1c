"""`rnea torques ... --scheduler tcp://...` on a real Dask cluster started by the test.

A scheduler and two worker processes, all bound to 127.0.0.1, live for this module; the
outputs they write must be byte for byte those of a local serial run. Skipped when the
optional dependency (rnea[dask], i.e. dask[distributed]) is not installed.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")
pytestmark = pytest.mark.dask

# E402: imported after the importorskip above, so that without Dask the module is skipped.
from conftest import DyingRobot, file_tree, run, write_trajectory  # noqa: E402

from rnea.errors import RneaError  # noqa: E402
from rnea.jobs import dask as jobs_dask  # noqa: E402
from rnea.jobs import plan as jobs_plan  # noqa: E402
from rnea.jobs import pool as jobs_pool  # noqa: E402
from rnea.jobs import split as jobs_split  # noqa: E402

ROBOT = "mr-3link"
FILES = 20


def ROWS(i):
    return 45 + 7 * i


@pytest.fixture(scope="module")
def scheduler():
    # Loopback only, every port (the HTTP ones too) chosen free by the system.
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        worker_dashboard_address="127.0.0.1:0",
    )
    try:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        assert all(w.startswith("tcp://127.0.0.1:") for w in cluster.scheduler_info["workers"])
        yield cluster.scheduler_address
    finally:
        cluster.close()


@pytest.fixture
def logs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for i in range(FILES):  # enough for the groups of small files to hold two or more
        write_trajectory(f"logs/{'sub/' if i % 3 == 0 else ''}f{i:02d}.csv", ROWS(i), i)
    text = Path("logs/f05.csv").read_text().splitlines(keepends=True)
    cells = text[40].split(",")
    text[40] = ",".join([cells[0], "bad", *cells[2:]])  # line 41: t is fine, q1 is not
    Path("logs/f05.csv").write_text("".join(text))
    return tmp_path


def test_cluster_outputs_equal_a_local_run(logs, scheduler):
    local = run("torques", ROBOT, "logs", "--out-dir", "local", "--dump-dir", "ldump", "-j", "1")
    remote = run(
        "torques",
        ROBOT,
        "logs",
        "--out-dir",
        "remote",
        "--dump-dir",
        "rdump",
        "--scheduler",
        scheduler,
    )
    assert local.exit_code == remote.exit_code == 1
    assert remote.stderr == local.stderr
    assert remote.stderr.splitlines() == [
        "rnea: error: logs/f05.csv: line 41 (row 40), column q1: expected a number, got 'bad'",
        f"rnea: 19 files done ({sum(ROWS(i) for i in range(FILES) if i != 5)} rows), "
        "1 failed: logs/f05.csv",
    ]
    assert len(jobs_dask.bundles(jobs_plan.plan(["logs"], "x"), 2)[0]) == 2
    assert len(file_tree("remote")) == 19
    assert file_tree("remote") == file_tree("local")
    assert file_tree("rdump") == file_tree("ldump")

    # A rerun against the cluster skips what is up to date; --force redoes it, identically.
    again = run("torques", ROBOT, "logs", "--out-dir", "remote", "--scheduler", scheduler)
    assert "19 up to date" in again.stderr
    forced = run(
        "torques",
        ROBOT,
        "logs",
        "--out-dir",
        "remote",
        "--dump-dir",
        "rdump",
        "--scheduler",
        scheduler,
        "--force",
    )
    assert forced.stderr.splitlines()[-1] == local.stderr.splitlines()[-1]
    assert file_tree("remote") == file_tree("local")
    assert file_tree("rdump") == file_tree("ldump")


def test_big_files_split_into_tasks_on_the_cluster(logs, scheduler):
    write_trajectory("big/a.csv", 190, 100)
    write_trajectory("big/b.csv", 170, 101)
    text = Path("big/b.csv").read_text().splitlines(keepends=True)
    text[150] = ",".join(text[150].split(",")[:5]) + "\n"  # line 151: too few fields
    Path("big/b.csv").write_text("".join(text))
    whole = run("torques", ROBOT, "big/b.csv", "-o", "b.csv")
    local = run("torques", ROBOT, "big/a.csv", "--out-dir", "local", "--dump-dir", "ld")
    assert local.exit_code == 0
    jobs = jobs_plan.plan(["big/a.csv"], "remote")
    assert len(jobs_split.split(jobs[0], 2000)) >= 10
    s = jobs_pool.run(
        ROBOT,
        ["big/a.csv", "big/b.csv"],
        "remote",
        dump_dir="rd",
        scheduler=scheduler,
        split_bytes=2000,
    )
    assert s.results[0].ok
    assert s.results[0].rows == 190
    assert whole.stderr == f"rnea: error: {s.results[1].error}\n"
    assert "line 151: expected 10 fields like the header, got 5" in s.results[1].error
    assert file_tree("remote") == file_tree("local")  # no b.csv, no stage left behind
    assert file_tree("rd") == file_tree("ld")
    assert os.listdir("rd") == ["a"]


def test_an_unreachable_scheduler_is_one_line():
    with socket.socket() as s:  # a loopback port with nobody listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(
        RneaError,
        match=rf"^tcp://127.0.0.1:{port}: cannot reach the Dask "
        "scheduler",
    ) as info:
        jobs_dask.run_dask(
            jobs_plan.Robot.load(ROBOT),
            jobs_plan.Options(),
            [object()],
            f"tcp://127.0.0.1:{port}",
            print,
            timeout=1,
        )
    assert "\n" not in str(info.value)


def test_a_task_whose_worker_dies_runs_again(logs, scheduler):
    local = run("torques", ROBOT, "logs/f01.csv", "logs/f02.csv", "--out-dir", "local")
    assert local.exit_code == 0
    r = jobs_plan.Robot.load(ROBOT)
    Path("markers").mkdir()
    robot = DyingRobot(
        r.text, r.source, r.urdf, r.path, markers=os.path.abspath("markers"), deaths=1
    )
    s = jobs_pool.run(robot, ["logs/f01.csv", "logs/f02.csv"], "remote", scheduler=scheduler)
    assert Path("markers/death-0").exists()  # a worker did die ...
    assert [x.error for x in s.results] == [None, None]
    assert file_tree("remote") == file_tree("local")  # ... and its file was done again, elsewhere


def test_a_urdf_tree_with_locks_and_loads_on_the_cluster(tmp_path, monkeypatch, scheduler):
    """A URDF tree robot (--lock, --tip) with --load columns: the cluster's outputs, a big
    file split in parts included, are those of a local run, byte for byte."""
    import numpy as np
    from conftest import write_csv
    from test_urdf_trees import random_tree_urdf

    import rnea

    monkeypatch.chdir(tmp_path)
    Path("tree.urdf").write_text(random_tree_urdf(3, links=12))
    whole = rnea.load_robot("tree.urdf")
    lock = whole.joint_names[-1]
    model = rnea.load_robot("tree.urdf", lock=[lock])
    assert not model.is_chain
    n, link = model.n, model.link_names[-1]
    rng = np.random.default_rng(4)
    header = (
        [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]
        + [f"foot_{c}" for c in ("fx", "fy", "fz", "px", "py", "pz")]
        + ["hand_fx", "hand_fy", "hand_fz"]
    )
    Path("logs").mkdir()
    for k, rows in enumerate((30, 40, 3000)):
        write_csv(f"logs/f{k}.csv", header, rng.uniform(-1, 1, (rows, len(header))))
    args = ["--lock", lock, "--load", f"foot={link}", "--load", f"hand={model.link_names[0]}"]
    local = run("torques", "tree.urdf", "logs", "--out-dir", "local", "-j", "1", *args)
    assert local.exit_code == 0, local.output
    remote = jobs_pool.run(
        jobs_plan.Robot.load("tree.urdf", lock=[lock]),
        ["logs"],
        "remote",
        options=jobs_plan.Options(loads=(f"foot={link}", f"hand={model.link_names[0]}")),
        scheduler=scheduler,
        split_bytes=20000,
    )
    assert [r.error for r in remote.results] == [None] * 3
    assert file_tree("remote") == file_tree("local")
    cli_remote = run(
        "torques", "tree.urdf", "logs", "--out-dir", "remote2", "--scheduler", scheduler, *args
    )
    assert cli_remote.exit_code == 0, cli_remote.output
    assert file_tree("remote2") == file_tree("local")
