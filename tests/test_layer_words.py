"""Layers keep their words: the library's errors name its arguments (the CLI rewords them
into its flags), one options object goes from the command line to the jobs, and the jobs
return what they found (warnings, a floating base's residual) instead of filling lists."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import RUN, invoke, read_csv, trajectory_text

import rnea
from rnea.cli import options as cli_options
from rnea.errors import RneaError, Worded, reword
from rnea.io.columns import BASE_GROUPS, ColumnMap
from rnea.jobs.table import RobotOptions, TableOptions

SRC = Path(__file__).resolve().parents[1] / "src" / "rnea"

URDF = """<robot name="hop">
  <link name="body">
    <inertial><mass value="4.0"/><origin xyz="0.01 0.02 0.03"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.25"/></inertial>
  </link>
  <link name="leg">
    <inertial><mass value="1.5"/><origin xyz="0 0 -0.2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="hip" type="revolute">
    <parent link="body"/><child link="leg"/><origin xyz="0 0.1 -0.05"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="5"/>
  </joint>
</robot>
"""


# ---------------------------------------------------------------------------------------
# Library errors name library arguments


@pytest.mark.parametrize(
    ("call", "param", "text"),
    [
        (lambda: rnea.with_gravity(rnea.load_robot("ur5"), [0, 1]), "gravity", "`gravity`:"),
        (lambda: TableOptions(start=2.0, end=1.0), "start", "`start` 2.0 is after `end` 1.0"),
        (lambda: TableOptions(every=0), "every", "`every`: expected a whole number"),
        (lambda: ColumnMap.parse(["q"]), "columns", "`columns`: expected KEY=NAME"),
        (lambda: rnea.load_robot("ur5", tip="tool0"), "tip", "`tip` only applies to a URDF"),
        (lambda: rnea.effort_scale(None, "a=1"), "effort_scale", "`effort_scale` NAME=VALUE"),
    ],
)
def test_a_library_error_names_the_argument_not_a_flag(call, param, text):
    with pytest.raises(RneaError) as info:
        call()
    assert text in str(info.value)
    assert param in info.value.params
    assert not re.search(r"(?<![\w-])--[a-z]", str(info.value)), str(info.value)


def test_the_cli_rewords_the_arguments_into_its_flags():
    """One table: the default flag is -- and the name with dashes; the exceptions and the
    per-command spellings come from it."""
    exc = RneaError("`start` 2.0 is after `end` 1.0", "t.csv", params=("start", "end"))
    assert str(exc.reworded(cli_options.flag)) == "t.csv: --start 2.0 is after --end 1.0"
    assert cli_options.flag("time_unit") == "--time-unit"
    assert cli_options.flag("allow_nonfinite") == "--allow-nan"
    assert cli_options.flag("loads") == "--load"
    assert cli_options.flag("q", "excite") == "--q-limits"
    # Only the declared arguments, written in backquotes, are reworded.
    assert reword("`start` and start", ("start",), cli_options.flag) == "--start and start"
    assert reword("`start`", (), cli_options.flag) == "`start`"
    note = Worded("`lock` mimic: none", ("lock",))
    assert note.reworded(cli_options.flag) == "--lock mimic: none"


def test_the_cli_messages_stay_as_they_were(fails, workdir):
    Path("t.csv").write_text(trajectory_text(rnea.load_robot("ur5")))
    fails(
        ["gravity", "ur5", "t.csv", "--start", "2", "--end", "1"], "--start 2.0 is after --end 1.0"
    )
    fails(["gravity", "ur5", "t.csv", "--gravity", "1,2"], "--gravity: expected X,Y,Z")
    fails(["gravity", "ur5", "t.csv", "--tip", "tool0"], "--tip only applies to a URDF robot")
    fails(["gravity", "ur5", "t.csv", "-c", "q"], "--columns: expected KEY=NAME, got 'q'")
    fails(["torques", "ur5", "t.csv", "--load", "x"], "--load: expected NAME=LINK, got 'x'")


def test_a_warning_of_the_library_is_reworded_on_the_cli(workdir):
    Path("hop.urdf").write_text(URDF)
    model = rnea.load_robot("hop.urdf", lock=["mimic"])
    assert any("`lock` mimic: no mimic joint" in w for w in model.warnings)
    result = invoke(["check", "hop.urdf", "--lock", "mimic"])
    assert "warning: --lock mimic: no mimic joint below the base link 'body'" in result.output


def test_a_warning_about_the_table_names_the_argument_and_the_cli_the_flag(workdir):
    """Angles that look like degrees: an RneaWarning naming ``degrees`` to a Python caller,
    the line with --degrees on the command line (in a worker process of a batch too)."""
    from rnea.errors import RneaWarning
    from rnea.jobs.commands import gravity

    rows = ["t,q1,q2,qd1,qd2,qdd1,qdd2"] + [f"{0.01 * i},{30 * i},45,0,0,0,0" for i in range(70)]
    Path("in").mkdir()
    for name in ("a.csv", "b.csv"):
        Path("in", name).write_text("\n".join(rows) + "\n")
    with pytest.warns(RneaWarning, match="give `degrees` if they are degrees"):
        gravity(rnea.load_robot("planar-2r"), "in/a.csv", "g.csv")
    result = invoke(["gravity", "planar-2r", "in/a.csv", "-o", "h.csv"])
    assert result.exit_code == 0, result.output
    assert result.stderr.startswith("rnea: warning: in/a.csv: q1 reaches ")
    assert result.stderr.endswith("(give --degrees if they are degrees)\n")
    # Workers write to the process's stderr, which CliRunner does not capture: a real run.
    batch = subprocess.run(
        [*RUN, "torques", "planar-2r", "in", "--out-dir", "o", "-j", "2"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert batch.returncode == 0, batch.stderr
    warned = [line for line in batch.stderr.splitlines() if "give --degrees" in line]
    assert len(warned) == 2, batch.stderr
    assert all(line.startswith("rnea: warning: ") for line in warned)


def test_no_flag_names_in_the_library_messages():
    """The library's raise statements and warnings below cli/ name no ``--flag`` (the
    kernel's own are the core's to reword; job files are command lines)."""
    allowed = {"jobs/jobfile.py", "explain/symbolic.py"}
    found = []
    for layer in ("model", "io", "jobs", "explain"):
        for path in sorted((SRC / layer).glob("*.py")):
            rel = path.relative_to(SRC).as_posix()
            if rel in allowed:
                continue
            text = path.read_text(encoding="utf-8")
            for m in re.finditer(
                r"(?:Error|Worded|Note|warn)\((?:[^()]|\([^()]*\))*?\)", text, re.S
            ):
                if re.search(r"[\"'][^\"']*(?<![\w-])--[a-z]", m.group()):
                    found.append(f"{rel}: {m.group()[:70]}")
    assert not found, found


# ---------------------------------------------------------------------------------------
# One options object


def test_the_cli_hands_the_jobs_one_options_object(workdir):
    seen = []

    @click.command()
    @cli_options.robot_argument
    @cli_options.table_options
    @cli_options.handle_errors
    def probe(robot, output, debug, options):
        seen.append(options)

    args = ["ur5", "--degrees", "--start", "0.5", "--every", "2", "--names", "joints"]
    args += ["-c", "q={joint}_pos", "--precision", "9", "--threads", "2", "--ignore-extra"]
    args += ["--allow-nan", "--time-unit", "ms", "--lock", "a", "--lock-off-chain"]
    args += ["--gravity", "0,0,-1", "--payload", "2"]
    result = CliRunner().invoke(probe, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    (o,) = seen
    assert isinstance(o, TableOptions)
    assert (o.degrees, o.start, o.end, o.every, o.names) == (True, 0.5, None, 2, "joints")
    assert o.time_unit == "ms"
    assert o.time_unit_given
    assert o.columns == ColumnMap.parse(["q={joint}_pos"])
    assert (o.precision, o.threads, o.ignore_extra, o.allow_nonfinite) == (9, 2, True, True)
    assert o.robot == RobotOptions(lock=("*", "a"), gravity="0,0,-1", payload="2")
    assert o.robot.edits == (("gravity", "0,0,-1"), ("payload", "2"))
    loaded = o.robot.edit(rnea.load_robot("ur5"))
    assert np.array_equal(loaded.gravity, [0.0, 0.0, -1.0])
    assert abs(loaded.total_mass() - rnea.load_robot("ur5").total_mass() - 2.0) < 1e-12
    assert "ctx.meta" not in (SRC / "cli" / "options.py").read_text()
    for path in SRC.rglob("*.py"):
        assert not re.search(r"\.meta\b[.\[]", path.read_text(encoding="utf-8")), path


def test_the_derivation_is_part_of_the_options_object():
    from rnea.jobs.differentiate import Derivation

    seen = []

    @click.command()
    @cli_options.derive_options
    @cli_options.units_options
    @cli_options.handle_errors
    def probe(options):
        seen.append(options)

    for args, want in (
        ([], None),
        (["--derive", "--derive-window", "21"], Derivation("local", 21, 3, what="auto")),
        (["--derive", "all", "--derive-method", "central"], Derivation("central", what="all")),
    ):
        result = CliRunner().invoke(probe, args, catch_exceptions=False)
        assert result.exit_code == 0, result.output
        assert seen.pop().derive == want
    result = CliRunner().invoke(probe, ["--derive-order", "4"])
    assert result.exit_code == 1
    assert "--derive-method, --derive-window and --derive-order need --derive" in result.output


def test_a_job_takes_its_settings_from_the_options_object(workdir):
    """The object's precision and column map reach the output: the same bytes as the
    keyword arguments give."""
    from rnea.jobs.commands import gravity

    model = rnea.load_robot("planar-2r")
    text = trajectory_text(model, rows=4).replace("q1", "a_pos").replace("q2", "b_pos")
    Path("t.csv").write_text(text)
    cm = ColumnMap.parse(["q={joint}_pos"])
    renamed = Path("t.csv").read_text().replace("a_pos", "j1_pos").replace("b_pos", "j2_pos")
    Path("t.csv").write_text(renamed)
    gravity(model, "t.csv", "a.csv", columns=cm, precision=5)
    gravity(model, "t.csv", "b.csv", options=TableOptions(columns=cm, precision=5))
    assert Path("a.csv").read_bytes() == Path("b.csv").read_bytes()
    # The keyword wins over the object, as a caller of the job expects.
    gravity(model, "t.csv", "c.csv", precision=5, options=TableOptions(columns=cm, precision=9))
    assert Path("c.csv").read_bytes() == Path("a.csv").read_bytes()


# ---------------------------------------------------------------------------------------
# Results returned


def _floating_table(model, path, rows=6, seed=3):
    rng = np.random.default_rng(seed)
    quat = rng.normal(size=(rows, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    cols = {
        "t": np.arange(rows) * 0.01,
        **dict(zip(BASE_GROUPS["base_pose"][:3], rng.normal(size=(3, rows)))),
        **dict(zip(BASE_GROUPS["base_pose"][3:], quat.T)),
        **dict(zip(BASE_GROUPS["base_twist"], rng.normal(size=(6, rows)))),
        **dict(zip(BASE_GROUPS["base_dtwist"], rng.normal(size=(6, rows)))),
        **{f"{g}1": rng.normal(size=rows) for g in ("q", "qd", "qdd")},
    }
    lines = [",".join(cols)] + [
        ",".join(repr(float(cols[c][r])) for c in cols) for r in range(rows)
    ]
    Path(path).write_text("\n".join(lines) + "\n")


def test_torques_returns_the_rows_the_residual_and_the_warnings(workdir):
    from rnea.jobs.differentiate import Derivation
    from rnea.jobs.torques import TorquesRun, torques

    Path("hop.urdf").write_text(URDF)
    model = rnea.load_robot("hop.urdf", floating=True)
    _floating_table(model, "f.csv")
    done = torques(model, "f.csv", "out.csv")
    assert isinstance(done, TorquesRun)
    assert done == done.rows == 6
    header, data = read_csv("out.csv")
    f = data[:, header.index("base_fx") : header.index("base_fz") + 1]
    m = data[:, header.index("base_mx") : header.index("base_mz") + 1]
    # The RMS of the residual columns written, computed here from the output.
    assert done.residual["rows"] == 6
    assert abs(done.residual["rms_force"] - np.sqrt(np.mean(np.sum(f**2, axis=1)))) < 1e-9
    assert abs(done.residual["rms_moment"] - np.sqrt(np.mean(np.sum(m**2, axis=1)))) < 1e-9
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    assert abs(done.residual["weight"] - weight) < 1e-12
    fixed = rnea.load_robot("planar-2r")
    Path("t.csv").write_text(trajectory_text(fixed, rows=40))
    derived = torques(fixed, "t.csv", "d.csv", derive=Derivation())
    assert derived.residual is None
    assert any("window" in str(w) for w in derived.warnings), derived.warnings
    # The CLI prints them from the result: the same lines as before.
    result = invoke(["torques", "planar-2r", "t.csv", "-o", "e.csv", "--derive"])
    assert result.exit_code == 0, result.output
    for w in derived.warnings:
        assert str(w) in result.stderr


def test_derive_table_returns_its_warnings(workdir):
    from rnea.jobs.differentiate import derive_table

    Path("t.csv").write_text(trajectory_text(rnea.load_robot("planar-2r"), rows=40))
    done = derive_table("t.csv", "d.csv")
    rows, replaced = done
    assert rows == 40
    assert set(replaced) == {"qdd1", "qdd2"}  # the measured qd are kept
    assert done.warnings
    assert all(isinstance(w, str) for w in done.warnings)


def test_identify_reports_in_the_callers_words(workdir):
    """The report's advice and method lines name the arguments (in backquotes) for a Python
    caller, and the flags for the command line (``words``)."""
    from rnea.jobs.identify import identify
    from rnea.trajectory import sine_trajectory

    model = rnea.load_robot("planar-2r")
    t, q, qd, qdd = sine_trajectory(2, 200, seed=1)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    tau = tau + np.random.default_rng(0).normal(0, 1e-3, tau.shape)
    header = ["t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau_meas1", "tau_meas2"]
    rows = np.column_stack([t, q, qd, qdd, tau])
    Path("log.csv").write_text(
        ",".join(header) + "\n" + "\n".join(",".join(map(repr, map(float, r))) for r in rows)
    )
    identify(model, "log.csv", "a.yaml", report="a.md")
    identify(model, "log.csv", "b.yaml", report="b.md", words=cli_options.flag)
    a, b = Path("a.md").read_text(), Path("b.md").read_text()
    assert "(`weights` joint: 1 over" in a
    assert "(--weights joint: 1 over" in b
    assert a.replace("`weights`", "--weights") == b
