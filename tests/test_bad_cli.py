"""Command-line mistakes, --debug, `rnea check`, and real processes: a closed pipe and Ctrl-C.

The subprocess tests run the installed ``rnea`` the way a shell pipeline does.
"""

from __future__ import annotations

import glob
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import assert_one_line_error, invoke, snapshot, trajectory_text

import rnea

RNEA = [sys.executable, "-m", "rnea.cli.main"] if shutil.which("rnea") is None else ["rnea"]


@pytest.fixture
def traj(workdir, mr3):
    Path("traj.csv").write_text(trajectory_text(mr3, rows=4))
    return "traj.csv"


def test_unknown_robot_lists_the_builtin_ones(fails, traj):
    line = fails(["torques", "ur9000", traj, "-o", "OUT"], "unknown robot 'ur9000'")
    for name in rnea.builtin_names():
        assert name in line
    fails(["check", "ur9000"], "unknown robot 'ur9000'", *rnea.builtin_names())


def test_missing_files(fails, traj):
    fails(
        ["torques", "mr-3link", "nosuch.csv", "-o", "OUT"],
        "nosuch.csv",
        "cannot read",
        "No such file",
    )
    fails(
        ["torques", "robots/nosuch.yaml", traj, "-o", "OUT"], "robots/nosuch.yaml", "no such file"
    )
    fails(["check", "nosuch.yaml"], "nosuch.yaml", "no such file")


def test_directory_as_input(fails, traj, workdir):
    (workdir / "adir").mkdir()
    fails(["torques", "mr-3link", "adir", "-o", "OUT"], "adir", "is a directory")
    fails(["torques", "adir/", traj, "-o", "OUT"], "adir", "is a directory")


@pytest.mark.skipif(
    hasattr(os, "geteuid") and os.geteuid() == 0,
    reason="root reads files whatever their permissions",
)
def test_unreadable_files(fails, traj, workdir):
    Path("secret.csv").write_text(Path(traj).read_text())
    Path("secret.yaml").write_text(rnea.model.builtin_path("mr-3link").read_text())
    os.chmod("secret.csv", 0)
    os.chmod("secret.yaml", 0)
    try:
        fails(["torques", "mr-3link", "secret.csv", "-o", "OUT"], "secret.csv", "ermission denied")
        fails(["torques", "secret.yaml", traj, "-o", "OUT"], "secret.yaml", "ermission denied")
    finally:
        os.chmod("secret.csv", 0o644)
        os.chmod("secret.yaml", 0o644)


def test_unreadable_file_message_without_permissions(fails, traj, monkeypatch):
    """The same path for root too: open() refusing is reported as one line."""
    import builtins

    real_open = builtins.open

    def refusing_open(file, *args, **kwargs):
        if str(file).endswith("traj.csv"):
            raise PermissionError(13, "Permission denied", str(file))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", refusing_open)
    fails(
        ["torques", "mr-3link", traj, "-o", "OUT"], "traj.csv", "cannot read", "Permission denied"
    )


def test_output_equal_to_input(fails, traj, workdir):
    fails(["torques", "mr-3link", traj, "-o", traj], "traj.csv", "same as the input")
    fails(["torques", "mr-3link", traj, "-o", f"./{traj}"], "same as the input")
    fails(["torques", "mr-3link", traj, "-o", str(workdir / traj)], "same as the input")
    os.symlink(traj, "link.csv")
    fails(["torques", "mr-3link", traj, "-o", "link.csv"], "link.csv", "same as the input")
    # The robot file is an input too.
    Path("arm.yaml").write_text(rnea.model.builtin_path("mr-3link").read_text())
    fails(["torques", "arm.yaml", traj, "-o", "arm.yaml"], "arm.yaml", "same as the input")


def test_output_directory_missing(fails, traj, workdir):
    fails(
        ["torques", "mr-3link", traj, "-o", "nodir/out.csv"],
        "nodir/out.csv",
        "output directory does not exist",
    )
    fails(
        ["torques", "mr-3link", traj, "-o", "OUT", "--dump-dir", "no/such/dir"],
        "no/such/dir",
        "cannot create the dump directory",
    )
    (workdir / "outdir").mkdir()
    fails(["torques", "mr-3link", traj, "-o", "outdir"], "outdir", "is a directory")


def test_debug_shows_the_traceback(workdir, traj):
    Path("bad.yaml").write_text("links: []\n")
    plain = invoke(["torques", "bad.yaml", traj])
    assert_one_line_error(plain, "bad.yaml", "links")
    for flag in ("--debug", "-v"):
        r = subprocess.run(
            [*RNEA, "torques", "bad.yaml", traj, flag], capture_output=True, text=True, timeout=120
        )
        assert r.returncode != 0
        assert "Traceback (most recent call last)" in r.stderr
        assert (
            r.stderr.rstrip()
            .splitlines()[-1]
            .endswith("bad.yaml: links: expected a non-empty list of links")
        )


def test_check_valid_robot(workdir):
    result = invoke(["check", "mr-3link"])
    assert result.exit_code == 0
    assert result.stderr == ""
    lines = result.stdout.splitlines()
    assert lines[0] == "mr-3link: valid, 3 joints (3 revolute)"
    assert lines[1].split() == ["j1", "revolute", "link1", "mass", "3.7", "kg"]
    assert "total mass: 14.368 kg" in lines
    assert lines[-1] == "warnings: none"


def test_check_names_every_joint_kind(workdir):
    import yaml
    from random_chains import random_chain

    chain = random_chain(5, 4, ["revolute", "prismatic", "helical", "prismatic"])
    Path("mixed.yaml").write_text(yaml.safe_dump(chain.to_dict("A")))
    result = invoke(["check", "mixed.yaml"])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.splitlines()[0] == (
        "random (mixed.yaml): valid, 4 joints (1 revolute, 2 prismatic, 1 helical)"
    )
    kinds = [line.split()[1] for line in result.stdout.splitlines()[1:5]]
    assert kinds == ["revolute", "prismatic", "helical", "prismatic"]
    total = float(chain.G[:, 3, 3].sum())
    assert f"total mass: {total:.6g} kg" in result.stdout


def test_check_invalid_robot_status(workdir):
    Path("bad.yaml").write_text("links:\n  - M: [[1, 0, 0, 0]]\n")
    assert_one_line_error(invoke(["check", "bad.yaml"]), "bad.yaml", "links[0]")
    assert invoke(["check", "planar-2r"]).exit_code == 0


# ---------------------------------------------------------------------------------------
# Real processes


@pytest.fixture(scope="module")
def big_trajectory(tmp_path_factory):
    """150k rows (26 MB, two chunks): long enough that a pipe fills and a run can be
    interrupted while it writes."""
    model = rnea.load_robot("mr-3link")
    block = trajectory_text(model, rows=1000, seed=1, time=False)
    header, body = block.split("\n", 1)
    path = tmp_path_factory.mktemp("big") / "big.csv"
    with open(path, "w") as f:
        f.write(header + "\n")
        for _ in range(150):
            f.write(body)
    return path


def test_closed_pipe_ends_quietly(big_trajectory, tmp_path):
    """`rnea torques ... | head -3`: head exits after 3 lines, rnea gets EPIPE, no traceback."""
    for stdin in (None, big_trajectory):
        args = " ".join([*RNEA, "torques", "mr-3link", "-" if stdin else str(big_trajectory)])
        cmd = f"{args} {'< ' + str(stdin) if stdin else ''} 2>{tmp_path}/err | head -3"
        r = subprocess.run(
            ["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True, timeout=300
        )
        assert r.stdout.splitlines()[0] == "tau1,tau2,tau3"
        assert len(r.stdout.splitlines()) == 3
        err = (tmp_path / "err").read_text()
        assert err == "", err
        assert r.returncode == 0  # pipefail: rnea itself exited 0


def test_ctrl_c_leaves_no_partial_file(big_trajectory, tmp_path):
    out = tmp_path / "out.csv"
    before = snapshot(tmp_path)
    p = subprocess.Popen(
        [*RNEA, "torques", "mr-3link", str(big_trajectory), "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=tmp_path,
    )
    deadline = time.monotonic() + 120
    parts = []
    # Interrupt only once rows are being written to the temporary file beside the target.
    while time.monotonic() < deadline and p.poll() is None:
        parts = glob.glob(str(tmp_path / ".rnea-*.part"))
        if parts and os.path.getsize(parts[0]) > 0:
            break
        time.sleep(0.002)
    assert p.poll() is None and parts, "the run ended before it could be interrupted"
    p.send_signal(signal.SIGINT)
    _stdout, stderr = p.communicate(timeout=120)
    assert p.returncode == 130
    assert stderr.decode().splitlines() == ["rnea: interrupted"]
    assert not out.exists()
    assert glob.glob(str(tmp_path / ".rnea-*")) == []
    assert snapshot(tmp_path) == before


def test_ctrl_c_keeps_an_existing_output(big_trajectory, tmp_path):
    out = tmp_path / "out.csv"
    out.write_bytes(b"t,tau1\n0,42\n")
    p = subprocess.Popen(
        [*RNEA, "torques", "mr-3link", str(big_trajectory), "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and p.poll() is None:
        parts = glob.glob(str(tmp_path / ".rnea-*.part"))
        if parts and os.path.getsize(parts[0]) > 0:
            break
        time.sleep(0.002)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=120)
    assert p.returncode == 130
    assert out.read_bytes() == b"t,tau1\n0,42\n"
    assert glob.glob(str(tmp_path / ".rnea-*")) == []


@pytest.mark.parametrize(
    ("typed", "meant"),
    [
        ("torqes", "torques"),
        ("Torques", "torques"),
        ("mass_matrix", "mass-matrix"),
        ("stat", "stats"),
    ],
)
def test_a_mistyped_command_suggests_the_one_meant(typed, meant):
    """A usage error, as every unknown option or bad option value: exit 2 (click's), and
    the command meant named."""
    result = invoke([typed, "ur5", "x.csv"])
    assert result.exit_code == 2
    assert f"No such command '{typed}': did you mean '{meant}'?" in result.stderr
    assert "Traceback" not in result.output


@pytest.mark.parametrize(
    "args", [["torques", "UR5", "x.csv"], ["robots", "show", "UR5"], ["gravity", "ur-5", "x.csv"]]
)
def test_a_mistyped_robot_suggests_the_one_meant(fails, args):
    fails(
        args,
        f"unknown robot '{args[-2] if args[0] != 'robots' else args[-1]}'",
        "did you mean 'ur5'?",
    )
    with pytest.raises(rnea.RobotError, match="did you mean 'ur5'"):
        rnea.load_robot("UR5")
