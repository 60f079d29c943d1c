"""Command-line mistakes: unknown robots and commands, missing or unreadable files,
option values that are not finite, malformed column templates; --debug and `rnea check`.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from conftest import RNEA, assert_one_line_error, invoke, trajectory_text, write_csv

import rnea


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


# ---------------------------------------------------------------------------------------
# Non-finite option values


NAN_FTIP = ["--ftip", "nan", 0, 0, 0, 0, 0]


@pytest.mark.parametrize("command", [["torques"], ["tip-forces"], ["forward"]], ids=lambda c: c[0])
def test_nonfinite_ftip_needs_allow_nan(fails, workdir, mr3, command):
    text = trajectory_text(mr3, rows=2)
    header, rest = text.split("\n", 1)
    (workdir / "t.csv").write_text(
        header + ",tau1,tau2,tau3\n" + "".join(r + ",1,2,3\n" for r in rest.splitlines())
    )
    fails(
        [command[0], "mr-3link", "t.csv", "-o", "OUT", *NAN_FTIP], "--ftip", "finite", "--allow-nan"
    )
    result = invoke([command[0], "mr-3link", "t.csv", *NAN_FTIP, "--allow-nan"])
    assert result.exit_code == 0
    assert "NaN" in result.stdout


def test_nonfinite_option_values_are_always_refused(fails, workdir):
    write_csv(workdir / "tau.csv", ["t", "tau1", "tau2", "tau3"], [[0, 0, 0, 0], [0.1, 0, 0, 0]])
    base = ["simulate", "mr-3link", "tau.csv", "-o", "OUT"]
    fails([*base, "--q0", "0,0,0", "--ftip", "inf", 0, 0, 0, 0, 0], "--ftip", "finite")
    fails([*base, "--q0", "nan,0,0"], "--q0", "finite")
    fails([*base, "--q0", "0,0,0", "--qd0", "0,inf,0"], "--qd0", "finite")
    fails([*base, "--q0", "0,0,0", "--dt", "nan"], "dt")
    fails(["explain", "mr-3link", "--q", "0,0,0", *NAN_FTIP], "--ftip", "finite")
    fails(["explain", "planar-2r", "--symbolic", *NAN_FTIP], "--ftip", "finite")


# ---------------------------------------------------------------------------------------
# Column templates


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("q={i", "expected '}'"),
        ("q={i:Z}", "format 'Z'"),
        ("q={}", "empty placeholder"),
        ("q={0}", "unknown placeholder {0}"),
        ("q={foo}", "unknown placeholder {foo}"),
        ("q={i!r}", "conversion !r"),
        ("q={i!x}", "conversion"),
        ("q=}", "Single '}'"),
        ("q={i:>{i0}}", "format"),
        ("ftip={c:d}", "format 'd'"),
        ("q={i:1000000000}", "format"),
        ("q={{i}}", "no placeholder"),
        ("q={i.real}", "unknown placeholder"),
        ("q={i[0]}", "unknown placeholder"),
        ("qd={joint:%}", "format '%'"),
    ],
)
def test_malformed_column_templates(fails, traj, spec, fragment):
    fails(["gravity", "mr-3link", traj, "-c", spec, "-o", "OUT"], "--columns", fragment)


def test_a_width_in_a_template_is_allowed(workdir):
    write_csv(workdir / "p.csv", ["q01", "q02", "q03"], [[0, 0, 0]])
    assert invoke(["gravity", "mr-3link", "p.csv", "-c", "q=q{i:02}"]).exit_code == 0
