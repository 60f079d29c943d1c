"""``rnea run job.yaml``: a job file runs its command as the command line would, with paths
relative to the job file; the resolved job beside the outputs runs again to the same
outputs; unknown keys are one-line errors naming the line."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import yaml
from conftest import invoke, rnea_cli, write_csv

from rnea.trajectory import sine_trajectory


def log_table(path, rows=300, n=6, seed=2):
    """A log with its own column names: stamp, <joint>_pos (the UR5's joints)."""
    import rnea

    joints = rnea.load_robot("ur5").joint_names
    t, q, _, _ = sine_trajectory(n, rows, 0.004, seed=seed)
    return write_csv(path, ["stamp"] + [f"{j}_pos" for j in joints], np.column_stack([t, q]))


def test_job_equals_command_line_and_resolved_job_reruns(workdir):
    os.makedirs("data")
    os.makedirs("jobs")
    log_table("data/log.csv")
    Path("jobs/job.yaml").write_text(
        "command: torques\n"
        "robot: ur5\n"
        "input: ../data/log.csv\n"
        "output: ../out/torques.csv\n"
        'columns: {t: stamp, q: "{joint}_pos"}\n'
        "derive: true\n"
        "derive-window: 0.05s\n"
        "dump_dir: ../out/dump\n"
        "ftip: [0, 0, 0, 1, 2, 3]\n"
    )
    os.makedirs("out")
    result = invoke(["run", "jobs/job.yaml"])
    assert result.exit_code == 0, result.output
    rnea_cli(
        "torques",
        "ur5",
        "data/log.csv",
        "-o",
        "direct.csv",
        "-c",
        "t=stamp",
        "-c",
        "q={joint}_pos",
        "--derive",
        "--derive-window",
        "0.05s",
        "--dump-dir",
        "direct_dump",
        "--ftip",
        "0",
        "0",
        "0",
        "1",
        "2",
        "3",
    )
    first = Path("out/torques.csv").read_bytes()
    assert first == Path("direct.csv").read_bytes()
    assert sorted(os.listdir("out/dump")) == sorted(os.listdir("direct_dump"))
    record = yaml.safe_load(Path("out/torques.job.yaml").read_text())
    assert record["command"] == "torques"
    assert record["inputs"] == ["../data/log.csv"]  # relative to the record's place
    assert record["output"] == "torques.csv"
    assert record["dump_dir"] == "dump"
    assert record["derive"] is True
    assert record["derive_window"] == "0.05s"
    assert record["derive_method"] == "local"
    assert record["derive_order"] == 3
    assert record["precision"] is None
    assert record["allow_nan"] is False
    assert record["columns"] == ["t=stamp", "q={joint}_pos"]
    assert record["rnea"]["version"] == __import__("rnea").__version__
    size = os.path.getsize("data/log.csv")
    assert record["files"]["../data/log.csv"]["size"] == size
    assert "mtime" in record["files"]["../data/log.csv"]
    # The resolved job runs again, from another directory, to the same bytes.
    os.remove("out/torques.csv")
    os.makedirs("elsewhere")
    os.chdir("elsewhere")
    result = invoke(["run", "../out/torques.job.yaml"])
    os.chdir("..")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    assert Path("out/torques.csv").read_bytes() == first
    # A changed input is named (the run still goes ahead).
    with open("data/log.csv", "a") as f:
        f.write("1.2" + ",0.1" * 6 + "\n")
    result = invoke(["run", "out/torques.job.yaml"])
    assert result.exit_code == 0, result.output
    assert "rnea: warning: out/torques.job.yaml: files: ../data/log.csv changed" in result.stderr


def test_columns_as_list_and_stdout_output(workdir):
    log_table("log.csv")
    Path("job.yaml").write_text(
        "command: gravity\nrobot: ur5\ninput: log.csv\ncolumns: [t=stamp, 'q={joint}_pos']\n"
    )
    result = invoke(["run", "job.yaml"])
    assert result.exit_code == 0, result.output
    direct = rnea_cli("gravity", "ur5", "log.csv", "-c", "t=stamp", "-c", "q={joint}_pos")
    assert result.stdout == direct.stdout
    assert "no resolved job written" in result.stderr
    assert sorted(os.listdir(".")) == ["job.yaml", "log.csv"]
    result = invoke(["run", "job.yaml", "--record", "g.job.yaml"])
    assert result.exit_code == 0
    assert result.stderr == ""
    again = invoke(["run", "g.job.yaml"])
    assert again.stdout == direct.stdout


def test_stats_job_records_with_limits_exceeded(workdir):
    t, q, qd, qdd = sine_trajectory(6, 200, 0.005, seed=3)
    from rnea.trajectory import write_csv as write_traj

    write_traj("traj.csv", t, 3 * q, 3 * qd, 9 * qdd)
    rnea_cli("torques", "ur5", "traj.csv", "-o", "tau.csv")
    Path("job.yaml").write_text(
        "command: stats\ninput: tau.csv\nrobot: ur5\n"
        "trajectory: traj.csv\ncheck-limits: true\noutput: s.csv\n"
    )
    result = invoke(["run", "job.yaml"])
    assert result.exit_code == 3
    assert Path("s.csv").exists()
    assert Path("s.job.yaml").exists()
    assert yaml.safe_load(Path("s.job.yaml").read_text())["check_limits"] is True


def test_job_errors(fails, workdir):
    log_table("log.csv")
    Path("a.yaml").write_text(
        "command: torques\nrobot: ur5\ninput: log.csv\n\nderive_windw: 0.05s\noutput: OUT.csv\n"
    )
    fails(
        ["run", "a.yaml"],
        "a.yaml: line 5: unknown key 'derive_windw'",
        "did you mean 'derive_window'",
    )
    Path("b.yaml").write_text("command: torqes\n")
    fails(["run", "b.yaml"], "b.yaml: line 1: unknown command 'torqes'", "did you mean")
    Path("c.yaml").write_text(
        "command: torques\nrobot: ur5\ninput: log.csv\nderive_method: nope\noutput: c.csv\n"
    )
    fails(["run", "c.yaml"], "c.yaml: line 4", "nope")
    Path("d.yaml").write_text("command: torques\nrobot: ur5\ninput: log.csv\nderive: 3\n")
    fails(["run", "d.yaml"], "d.yaml: line 4", "expected qdd or all")
    Path("e.yaml").write_text(
        "command: torques\nrobot: ur5\ninput: log.csv\noutput: x.csv\noutput: y.csv\n"
    )
    fails(["run", "e.yaml"], "e.yaml", "duplicate key 'output'")
    Path("f.yaml").write_text("robot: ur5\n")
    fails(["run", "f.yaml"], "f.yaml: missing 'command'")
    Path("g.yaml").write_text(
        "command: torques\nrobot: ur5\ninput: log.csv\n"
        "derive: true\nderive-window: 0.05s\nderive_window: 3\n"
    )
    fails(["run", "g.yaml"], "g.yaml: line 6", "same option")
    Path("i.yaml").write_text(
        "command: torques\nrobot: ur5\ninput: log.csv\ncolumns: {q: [a, b]}\n"
    )
    fails(["run", "i.yaml"], "i.yaml: line 4: columns: expected a mapping of KEY: NAME")
    # The command's own errors keep their one line (here: columns missing from the log).
    Path("h.yaml").write_text("command: torques\nrobot: ur5\ninput: log.csv\noutput: h.csv\n")
    fails(["run", "h.yaml"], "log.csv: header: missing columns")
    assert not Path("h.job.yaml").exists()


def test_every_option_of_a_table_command_is_a_key(workdir):
    """The keys come from the command's click parameters: each option of mass-matrix,
    given in the job, reaches the command line the job runs."""
    import click

    from rnea.cli.main import cli

    command = cli.get_command(click.Context(cli), "mass-matrix")
    lines = ["command: mass-matrix", "robot: ur5", "input: t.csv", "output: m.csv"]
    for p in command.params:
        if isinstance(p, click.Option) and p.name not in ("output",):
            value = "true" if p.is_flag else "[x=y]" if p.multiple else "3"
            lines.append(f"{p.name}: {value}")
    Path("job.yaml").write_text("\n".join(lines) + "\n")
    result = invoke(["run", "--dry-run", "job.yaml"])
    assert result.exit_code == 0, result.output
    argv = result.stdout.splitlines()[0]
    for p in command.params:
        if isinstance(p, click.Option):
            assert max(p.opts, key=len) in argv, (p.name, argv)


def test_numbers_lists_and_negative_values(workdir):
    """ftip's six numbers (negative too) and a one-value option given as a list (simulate's
    q0, joined with commas) reach the command as on the command line; the record keeps
    them as numbers."""
    log_table("log.csv")
    rnea_cli(
        "torques",
        "ur5",
        "log.csv",
        "-c",
        "t=stamp",
        "-c",
        "q={joint}_pos",
        "--derive",
        "-o",
        "tau.csv",
    )
    Path("sim.yaml").write_text(
        "command: simulate\nrobot: ur5\ninput: tau.csv\noutput: sim.csv\n"
        "q0: [0.1, -0.2, 0.3, 0, 0, 0]\ndt: 0.004\nftip: [-1, 0, 0, 0, 0, -5]\n"
        "columns: {t: stamp}\n"
    )
    result = invoke(["run", "sim.yaml"])
    assert result.exit_code == 0, result.output
    rnea_cli(
        "simulate",
        "ur5",
        "tau.csv",
        "--q0",
        "0.1,-0.2,0.3,0,0,0",
        "--dt",
        "0.004",
        "--ftip",
        "-1",
        "0",
        "0",
        "0",
        "0",
        "-5",
        "-c",
        "t=stamp",
        "-o",
        "direct.csv",
    )
    assert Path("sim.csv").read_bytes() == Path("direct.csv").read_bytes()
    record = yaml.safe_load(Path("sim.job.yaml").read_text())
    assert record["ftip"] == [-1, 0, 0, 0, 0, -5]
    assert record["q0"][1] == -0.2
    os.remove("sim.csv")
    assert invoke(["run", "sim.job.yaml"]).exit_code == 0
    assert Path("sim.csv").read_bytes() == Path("direct.csv").read_bytes()
