"""`rnea torques` and `rnea robots` end to end: CliRunner and a real subprocess.

Every test re-reads what the command wrote and compares it with the library's result; a
run with no home directory (nothing to cache in) works and prints nothing on stderr.
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import RUN, invoke, read_csv, trajectory_text, write_csv

import rnea
from rnea.cli.main import cli
from rnea.jobs.table import dump_headers

ROOT = Path(__file__).resolve().parent.parent


def trajectory(model, N, seed, time=True):
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-2, 2, (N, model.n)) for _ in range(3))
    t = np.arange(N) * 0.01
    header = (
        [f"q{i}" for i in range(1, model.n + 1)]
        + [f"qd{i}" for i in range(1, model.n + 1)]
        + [f"qdd{i}" for i in range(1, model.n + 1)]
    )
    data = np.hstack([q, qd, qdd])
    if time:
        header = ["t", *header]
        data = np.column_stack([t, data])
    return header, data, (t, q, qd, qdd)


def test_torques_file_to_file(tmp_path, mr3):
    header, data, (t, q, qd, qdd) = trajectory(mr3, 50, seed=1)
    src = write_csv(tmp_path / "traj.csv", header, [[repr(float(x)) for x in r] for r in data])
    out = tmp_path / "tau.csv"
    res = invoke(["torques", "mr-3link", src, "-o", str(out)])
    assert res.exit_code == 0, res.output
    head, got = read_csv(out)
    assert head == ["t", "tau1", "tau2", "tau3"]
    np.testing.assert_array_equal(got[:, 0], t)
    # Shortest round-trip output: the values read back are bit-identical to the library's.
    np.testing.assert_array_equal(got[:, 1:], rnea.inverse_dynamics(mr3, q, qd, qdd))


def test_columns_in_any_order_extra_columns_and_time_name(tmp_path, mr3):
    header, data, (_t, q, qd, qdd) = trajectory(mr3, 10, seed=2, time=False)
    perm = np.random.default_rng(0).permutation(len(header))
    header = [header[j] for j in perm] + ["notes"]
    data = np.column_stack([data[:, perm], np.arange(10)])
    rows = [[repr(float(x)) for x in r[:-1]] + [f"x{int(r[-1])}"] for r in data]
    header = ["time", *header]
    rows = [[str(k), *r] for k, r in enumerate(rows)]
    src = write_csv(tmp_path / "traj.csv", header, rows)
    res = invoke(["torques", "mr-3link", src])
    assert res.exit_code == 0, res.stderr
    head, got = read_csv(res.stdout)
    assert head == ["time", "tau1", "tau2", "tau3"]
    np.testing.assert_array_equal(got[:, 0], np.arange(10))
    np.testing.assert_array_equal(got[:, 1:], rnea.inverse_dynamics(mr3, q, qd, qdd))


def test_integer_cells_give_float_torques(tmp_path):
    src = write_csv(
        tmp_path / "t.csv",
        ["q1", "q2", "qd1", "qd2", "qdd1", "qdd2"],
        [[0, 0, 0, 0, 0, 0], [1, 2, 3, 4, 5, 6]],
    )
    res = invoke(["torques", "planar-2r", src])
    _head, got = read_csv(res.stdout)
    model = rnea.load_robot("planar-2r")
    np.testing.assert_array_equal(got[1], rnea.inverse_dynamics(model, [1, 2], [3, 4], [5, 6]))
    # Exactly (m1 + m2) g L1 + m2 g (L1 + L2) at q = 0, written as a float.
    assert float(res.stdout.splitlines()[1].split(",")[0]) == pytest.approx(46.107, abs=1e-12)


def test_tip_wrench_columns_and_constant_option(tmp_path, mr3):
    import json

    ref = json.loads((ROOT / "tests/data/modern_robotics_examples.json").read_text())
    base = ["q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3"]
    values = ref["q"] + ref["qd"] + ref["qdd"]
    ftip_cols = ["ftip_mx", "ftip_my", "ftip_mz", "ftip_fx", "ftip_fy", "ftip_fz"]
    src = write_csv(tmp_path / "a.csv", base + ftip_cols, [values + ref["Ftip"]])
    _, got = read_csv(invoke(["torques", "mr-3link", src]).stdout)
    assert np.abs(got[0] - ref["InverseDynamics"]).max() < 1e-8
    src2 = write_csv(tmp_path / "b.csv", base, [values])
    _, got2 = read_csv(invoke(["torques", "mr-3link", src2, "--ftip", *["1"] * 6]).stdout)
    assert np.abs(got2[0] - ref["InverseDynamics"]).max() < 1e-8
    _, no_tip = read_csv(invoke(["torques", "mr-3link", src2]).stdout)
    assert np.abs(no_tip[0] - got2[0]).max() > 0.1


def test_column_map_by_joint_name_template_and_single_rename(tmp_path):
    model = rnea.load_robot("ur5")
    _header, data, (_t, q, qd, qdd) = trajectory(model, 5, seed=3)
    names = model.joint_names
    mapped = (
        ["stamp"]
        + [f"{j}_pos" for j in names]
        + [f"vel_{i}" for i in range(6)]
        + [f"qdd{i}" for i in range(1, 7)]
    )
    mapped[-1] = "last_acc"
    src = write_csv(tmp_path / "log.csv", mapped, [[repr(float(x)) for x in r] for r in data])
    res = invoke(
        [
            "torques",
            "ur5",
            src,
            "--columns",
            "q={joint}_pos,qd=vel_{i0}",
            "-c",
            "qdd6=last_acc",
            "-c",
            "t=stamp",
        ]
    )
    assert res.exit_code == 0, res.stderr
    head, got = read_csv(res.stdout)
    assert head[0] == "stamp"
    np.testing.assert_array_equal(got[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))


def test_precision_option(tmp_path, mr3):
    header, data, _ = trajectory(mr3, 3, seed=4)
    src = write_csv(tmp_path / "t.csv", header, [[repr(float(x)) for x in r] for r in data])
    res = invoke(["torques", "mr-3link", src, "--precision", "4"])
    exact = invoke(["torques", "mr-3link", src])
    _, a = read_csv(res.stdout)
    _, b = read_csv(exact.stdout)
    for line in res.stdout.splitlines()[1:]:
        for cell in line.split(",")[1:]:
            assert len(cell.lstrip("-").replace(".", "").split("e")[0].lstrip("0")) <= 4
    np.testing.assert_allclose(a, b, rtol=1e-3)


def test_dump_dir_matches_library_and_torques(tmp_path, mr3):
    header, data, (t, q, qd, qdd) = trajectory(mr3, 20, seed=5)
    src = write_csv(tmp_path / "t.csv", header, [[repr(float(x)) for x in r] for r in data])
    dump = tmp_path / "dump"
    res = invoke(
        ["torques", "mr-3link", src, "-o", str(tmp_path / "tau.csv"), "--dump-dir", str(dump)]
    )
    assert res.exit_code == 0, res.stderr
    r = rnea.newton_euler(mr3, q, qd, qdd)
    expect = {
        "twists.csv": r.V,
        "accelerations.csv": r.Vdot,
        "wrenches.csv": r.F,
        "transforms.csv": r.T[:, :, :3, :],
    }
    headers = dump_headers(3)
    for name, arr in expect.items():
        head, got = read_csv(dump / name)
        assert head == ["t"] + headers[name]
        np.testing.assert_array_equal(got[:, 0], t)
        np.testing.assert_array_equal(got[:, 1:], arr.reshape(20, -1))
    _, tau = read_csv(tmp_path / "tau.csv")
    # tau_i = F_i . A_i, row for row, from the dumped wrenches
    _, F = read_csv(dump / "wrenches.csv")
    F = F[:, 1:].reshape(20, 3, 6)
    np.testing.assert_allclose(tau[:, 1:], np.einsum("rij,ij->ri", F, mr3.A), atol=1e-12)
    assert headers["twists.csv"][:6] == ["V1_wx", "V1_wy", "V1_wz", "V1_vx", "V1_vy", "V1_vz"]
    assert headers["wrenches.csv"][6] == "F2_mx"
    assert headers["accelerations.csv"][-1] == "Vdot3_vz"


def test_robots_list_and_show():
    res = invoke(["robots"])
    assert res.exit_code == 0
    for name in ("planar-2r", "mr-3link", "ur5"):
        assert name in res.stdout
    shown = invoke(["robots", "show", "planar-2r"]).stdout
    assert rnea.parse_yaml(shown).n == 2
    bad = CliRunner().invoke(cli, ["robots", "show", "nosuch"])
    assert bad.exit_code == 1
    assert "built-in: " in bad.stderr
    assert "planar-2r" in bad.stderr


def test_every_builtin_robot_runs_its_example_trajectory(tmp_path):
    for name in rnea.builtin_names():
        example = ROOT / "examples" / f"{name}_trajectory.csv"
        assert example.is_file(), f"no example trajectory for {name}"
        res = invoke(["torques", name, str(example), "-o", str(tmp_path / f"{name}.csv")])
        assert res.exit_code == 0, res.stderr
        head, got = read_csv(tmp_path / f"{name}.csv")
        assert head[0] == "t"
        assert len(head) == rnea.load_robot(name).n + 1
        assert np.isfinite(got).all()
        assert len(got) > 10


def test_bad_inputs_give_one_line(tmp_path):
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("links:\n  - M: [[1, 0, 0, 0]]\n    A: [0, 0, 1, 0, 0, 0]\n    G: 1\n")
    res = CliRunner().invoke(cli, ["torques", str(bad_yaml), "-"], input="q1\n")
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1
    assert "links[0].M" in res.stderr
    src = write_csv(
        tmp_path / "t.csv",
        ["q1", "q2", "qd1", "qd2", "qdd1", "qdd2"],
        [[0, 0, 0, 0, 0, 0], [0, "abc", 0, 0, 0, 0]],
    )
    out = tmp_path / "tau.csv"
    res = CliRunner().invoke(cli, ["torques", "planar-2r", src, "-o", str(out)])
    assert res.exit_code == 1
    assert not out.exists()
    assert res.stderr.strip() == (
        f"rnea: error: {src}: line 3 (row 2), column q2: expected a number, got 'abc'"
    )
    assert "Traceback" not in res.stderr


def test_subprocess_stdin_to_stdout():
    model = rnea.load_robot("mr-3link")
    header, data, (_t, q, qd, qdd) = trajectory(model, 30, seed=7)
    text = (
        ",".join(header)
        + "\n"
        + "\n".join(",".join(repr(float(x)) for x in r) for r in data)
        + "\n"
    )
    proc = subprocess.run(
        [
            *RUN,
            "torques",
            "mr-3link",
            "-",
        ],
        input=text,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    _head, got = read_csv(proc.stdout)
    np.testing.assert_array_equal(got[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))
    # and the installed console script
    proc2 = subprocess.run(
        ["rnea", "torques", "mr-3link"], input=text, capture_output=True, text=True, timeout=120
    )
    assert proc2.returncode == 0
    assert proc2.stdout == proc.stdout


def test_an_existing_pipe_or_device_is_written_in_place(tmp_path):
    """-o onto a FIFO (or /dev/null, /dev/stdout) writes into it: it is not replaced by a
    file, which root could do to /dev/null itself. /dev/full says the disk is full."""
    import os
    import stat
    import threading

    model = rnea.load_robot("mr-3link")
    header, data, (_t, q, qd, qdd) = trajectory(model, 200, seed=9)
    src = write_csv(tmp_path / "t.csv", header, data)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    invoke(["torques", "mr-3link", src, "-o", str(fifo)])
    reader.join(30)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    _, values = read_csv(got[0])
    np.testing.assert_array_equal(values[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))
    if os.path.exists("/dev/full"):
        res = CliRunner().invoke(cli, ["torques", "mr-3link", src, "-o", "/dev/full"])
        assert res.exit_code == 1
        assert res.stderr.strip() == "rnea: error: /dev/full: No space left on device"
        assert stat.S_ISCHR(os.stat("/dev/full").st_mode)
    assert sorted(tmp_path.iterdir()) == sorted([tmp_path / "t.csv", fifo])


# ---------------------------------------------------------------------------------------
# No home directory, no cache


def test_no_home_and_no_cache_runs_cleanly(tmp_path):
    """With HOME=/nonexistent and no XDG directories (nowhere to cache anything), a run
    works and prints nothing on stderr: the compiled core needs no cache."""
    import subprocess

    traj = tmp_path / "traj.csv"
    traj.write_text(trajectory_text(rnea.load_robot("mr-3link"), rows=300))
    env = {k: v for k, v in os.environ.items() if not k.startswith("XDG_")}
    env["HOME"] = "/nonexistent"
    done = subprocess.run(
        [
            *RUN,
            "torques",
            "mr-3link",
            str(traj),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    assert len(done.stdout.splitlines()) == 301
