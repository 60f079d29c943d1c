"""Hardening (issue 20): robot files, expressions, options, simulate and explain.

Every bad input gives one ``rnea: error:`` line naming the file and the place (or the
option), exit status 1, no traceback and no file changed (the ``fails`` fixture), in bounded
time and memory; nothing is silently ignored.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest
from conftest import assert_one_line_error, invoke, trajectory_text, write_csv

import rnea
from rnea.errors import RneaError, RobotError
from rnea.kernel import terms as derived
from rnea.model import expressions
from rnea.model import files as robot_files
from rnea.model.urdf import import_urdf
from rnea.model.yaml_writer import to_yaml

EYE = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"


def one_link(mass="1.0", extra="") -> str:
    return (
        f"{extra}links:\n  - M: {EYE}\n    A: [0, 0, 1, 0, 0, 0]\n    mass: {mass}\n"
        "    inertia: [0.1, 0.1, 0.1]\n"
    )


@pytest.fixture
def traj(workdir, mr3):
    (workdir / "traj.csv").write_text(trajectory_text(mr3, rows=3))
    return "traj.csv"


# ---------------------------------------------------------------------------------------
# 5. Silently ignored input: extra joint columns, non-finite option values


def extra_table(workdir, n=3, extra_groups=("q", "qd", "qdd", "tau")):
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd", "tau") for i in range(1, n + 1)]
    header += [f"{g}{n + 1}" for g in extra_groups]
    return write_csv(workdir / "extra.csv", header, np.full((2, len(header)), 0.1))


TABLE_COMMANDS = [
    ["torques"],
    ["mass-matrix"],
    ["gravity"],
    ["bias"],
    ["tip-forces", "--ftip", 0, 0, 0, 0, 0, 1],
    ["forward"],
]


@pytest.mark.parametrize("command", TABLE_COMMANDS, ids=lambda c: c[0])
def test_extra_joint_columns_are_an_error_unless_ignore_extra(fails, workdir, command):
    extra_table(workdir)
    line = fails(
        [command[0], "mr-3link", "extra.csv", "-o", "OUT", *command[1:]],
        "extra.csv: header",
        "q4",
        "qd4",
        "qdd4",
        "tau4",
        "--ignore-extra",
    )
    assert "3 of mr-3link" in line
    result = invoke(
        [command[0], "mr-3link", "extra.csv", "-o", "out.csv", *command[1:], "--ignore-extra"]
    )
    assert result.exit_code == 0, result.stderr


def test_one_extra_column_is_named(fails, workdir):
    extra_table(workdir, extra_groups=("q",))
    line = fails(["gravity", "mr-3link", "extra.csv"], "extra.csv: header", "column q4 ")
    assert "qd4" not in line


def test_extra_columns_with_a_template_and_in_simulate_and_explain(fails, workdir):
    write_csv(workdir / "pos.csv", ["t", "pos_0", "pos_1", "pos_2", "pos_3"], [[0, 1, 2, 3, 4]])
    fails(["gravity", "mr-3link", "pos.csv", "-c", "q=pos_{i0}"], "pos.csv: header", "pos_3")
    assert (
        invoke(["gravity", "mr-3link", "pos.csv", "-c", "q=pos_{i0}", "--ignore-extra"]).exit_code
        == 0
    )
    write_csv(
        workdir / "tau.csv",
        ["t", "tau1", "tau2", "tau3", "tau4"],
        [[0, 0, 0, 0, 0], [0.01, 0, 0, 0, 0]],
    )
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "-o", "OUT"], "tau.csv: header", "tau4"
    )
    assert (
        invoke(["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--ignore-extra"]).exit_code
        == 0
    )
    extra_table(workdir)
    fails(["explain", "mr-3link", "extra.csv", "--row", 1], "extra.csv: header", "q4")
    assert invoke(["explain", "mr-3link", "extra.csv", "--row", 1, "--ignore-extra"]).exit_code == 0


def test_derive_with_a_robot_refuses_extra_columns(fails, workdir):
    write_csv(
        workdir / "q.csv", ["t", "q1", "q2", "q3", "q4"], [[0.01 * k, 0, 0, 0, 0] for k in range(5)]
    )
    fails(
        ["derive", "q.csv", "--robot", "mr-3link", "--method", "central", "-o", "OUT"],
        "q.csv: header",
        "q4",
        "3 of mr-3link",
        "--ignore-extra",
    )
    assert (
        invoke(
            ["derive", "q.csv", "--robot", "mr-3link", "--method", "central", "--ignore-extra"]
        ).exit_code
        == 0
    )
    # Without a robot, the joints are those of the table: nothing is extra.
    assert invoke(["derive", "q.csv", "--method", "central"]).exit_code == 0
    write_csv(workdir / "qonly.csv", ["q1", "q2", "q3"], [[0, 0, 0]] * 5)
    fails(
        ["derive", "qonly.csv", "--dt", "inf", "--method", "central", "-o", "OUT"], "--dt", "finite"
    )


def test_batch_refuses_extra_columns_unless_ignore_extra(workdir):
    (workdir / "in").mkdir()
    extra_table(workdir / "in")
    result = invoke(["torques", "mr-3link", "in", "--out-dir", "out", "-j", 1])
    assert result.exit_code == 1
    assert "q4" in result.stderr
    assert "--ignore-extra" in result.stderr
    result = invoke(["torques", "mr-3link", "in", "--out-dir", "out", "-j", 1, "--ignore-extra"])
    assert result.exit_code == 0, result.stderr


def test_library_functions_take_ignore_extra(workdir, mr3):
    path = extra_table(workdir)
    from rnea.jobs import commands as jobs
    from rnea.jobs import torques as pipeline

    with pytest.raises(RneaError, match="q4"):
        pipeline.torques(mr3, path, str(workdir / "a.csv"))
    pipeline.torques(mr3, path, str(workdir / "a.csv"), ignore_extra=True)
    for run in (jobs.gravity, jobs.mass_matrix, jobs.bias, jobs.forward):
        with pytest.raises(RneaError, match="q4"):
            run(mr3, path, str(workdir / "b.csv"))
        run(mr3, path, str(workdir / "b.csv"), ignore_extra=True)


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
# 6 and 10. simulate: substep counts without overflow, a stated limit, interruptible


@pytest.mark.parametrize(("dt", "stamps"), [("1e-300", "0.1"), ("1e-20", "0.1"), ("0.001", "1e9")])
def test_simulate_refuses_step_counts_beyond_the_limit(fails, workdir, dt, stamps):
    write_csv(workdir / "tau.csv", ["t", "tau1", "tau2", "tau3"], [[0, 0, 0, 0], [stamps, 0, 0, 0]])
    start = time.perf_counter()
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--dt", dt, "-o", "OUT"],
        "tau.csv: line 3 (row 2), column t",
        "RK4 substeps",
        "limit of 1e+08",
        "--dt",
    )
    assert time.perf_counter() - start < 2


def test_simulate_library_refuses_too_many_steps(mr3):
    with pytest.raises(RneaError, match="limit of 1e"):
        derived.simulate(mr3, [0.0, 1.0], np.zeros((2, 3)), np.zeros(3), dt=1e-300)


def test_the_step_limit_counts_across_chunks(monkeypatch, workdir, fails):
    monkeypatch.setattr(derived, "MAX_SIMULATE_STEPS", 50)
    from rnea.io import reader

    monkeypatch.setattr(reader, "CHUNK_BYTES", 64)  # many chunks of a few rows
    rows = [[0.01 * k, 0, 0, 0] for k in range(80)]
    write_csv(workdir / "tau.csv", ["t", "tau1", "tau2", "tau3"], rows)
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--dt", "0.01", "-o", "OUT"],
        "tau.csv: line 53 (row 52), column t",
        "limit",
    )


def test_simulate_in_pieces_gives_the_same_bits(monkeypatch, mr3):
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.001, 0.02, 60))
    tau = rng.normal(size=(60, 3))
    whole = derived.simulate(mr3, t, tau, np.zeros(3), dt=1e-3, compiled=True)
    monkeypatch.setattr(derived, "CALL_STEPS", 5)
    pieces = derived.simulate(mr3, t, tau, np.zeros(3), dt=1e-3, compiled=True)
    for a, b in ((whole.q, pieces.q), (whole.qd, pieces.qd), (whole.qdd, pieces.qdd)):
        assert np.array_equal(a, b)


def test_simulate_compiled_call_is_interruptible(monkeypatch):
    """The compiled loop runs in a worker the main thread waits on: an exception (Ctrl-C)
    reaches the caller, and a worker's error is re-raised."""
    calls = []

    def work(x):
        calls.append(x)
        return x + 1

    assert derived._interruptible(work, 1) == 2
    assert calls == [1]

    def boom():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        derived._interruptible(boom)


def test_substeps_do_not_overflow():
    counts = derived.interval_substeps(np.array([0.0, 1.0, 2.0]), 1e-300)
    assert np.all(counts >= 1e299)


# ---------------------------------------------------------------------------------------
# 6. import-urdf: hostile names round-trip through the YAML

HOSTILE = [
    "new\nline",
    "tab\there",
    'dq"uote',
    "sq'uote",
    "colon: x",
    "#hash",
    "- lead",
    "ünï ☃ 𝄞",
    "back\\slash",
    "yes",
    "null",
    "1e3",
    "[x]",
    "{a: 1}",
    "&anchor",
    "*ref",
    "!tag",
    "%pct",
    "@at",
    " pad ",
    "cr\rhere",
    "\u2028sep",
    "\x85nel",
]


def hostile_urdf(names) -> str:
    """A chain of len(names) revolute joints whose link and joint names end in ``names``,
    every character other than a letter or digit written as an XML character reference."""

    def attr(s):
        return "".join(c if c.isalnum() else f"&#{ord(c)};" for c in s)

    link_names = ["Lbase"] + [f"L{k + 1}{s}" for k, s in enumerate(names)]
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" '
        'ixz="0" iyz="0"/></inertial>'
    )
    parts = [f'<robot name="{attr("robot:#1 - x")}">']
    parts += [f'<link name="{attr(name)}">{inertial}</link>' for name in link_names]
    for k, s in enumerate(names):
        parts.append(
            f'<joint name="{attr(f"J{k}{s}")}" type="revolute">'
            f'<parent link="{attr(link_names[k])}"/>'
            f'<child link="{attr(link_names[k + 1])}"/><origin xyz="0 0 0.1"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" '
            'velocity="1"/></joint>'
        )
    return "".join(parts) + "</robot>"


def test_import_urdf_yaml_round_trips_hostile_names(workdir):
    names = HOSTILE
    text = hostile_urdf(names)
    d = import_urdf(text, "h.urdf")
    model = rnea.parse_yaml(to_yaml(d), "h.yaml")
    assert model.name == "robot:#1 - x"
    assert list(model.joint_names) == [f"J{k}{s}" for k, s in enumerate(names)]
    assert model.link_names == tuple(d_link["name"] for d_link in d["links"])


def test_import_urdf_cli_with_a_hostile_file_name(workdir):
    name = "we\nird\t#:name.urdf"
    (workdir / name).write_text(hostile_urdf(["a\nb", "c\x85d"]))
    result = invoke(["import-urdf", name, "-o", "out.yaml"])
    assert result.exit_code == 0, result.stderr
    model = rnea.load_robot("out.yaml")
    assert model.joint_names == ("J0a\nb", "J1c\x85d")
    for line in (workdir / "out.yaml").read_text().splitlines():
        assert line.startswith(
            ("#", " ", "name", "description", "gravity", "links", "tip", "source")
        ), line


# ---------------------------------------------------------------------------------------
# 8. One line instead of a traceback


@pytest.mark.parametrize(
    ("mass", "fragments"),
    [
        ('"' + " + ".join(["1"] * 1500) + '"', ["links[0].mass", "at most 2000"]),
        ('"' + "+".join(["1"] * 900) + '"', ["links[0].mass", "nested more than 200"]),
        ("9" * 400, ["line 4, column 11", "more than 320 digits"]),
        ("9" * 5000, ["line 4, column 11", "more than 320 digits"]),
        ("9" * 310, ["links[0].mass", "finite"]),
        ('"' + "9" * 400 + '"', ["links[0].mass", "too large"]),
        ('"' + "9" * 5000 + '"', ["links[0].mass"]),
        ('"(2**1000)**1000"', ["links[0].mass", "overflows"]),
    ],
    ids=[
        "1500 terms",
        "900 nested",
        "400 digits",
        "5000 digits",
        "310 digits",
        "400-digit literal",
        "5000-digit literal",
        "overflow",
    ],
)
def test_numbers_and_expressions_out_of_bounds(fails, workdir, mass, fragments):
    (workdir / "r.yaml").write_text(one_link(mass))
    fails(["check", "r.yaml"], "r.yaml: ", *fragments)


def test_nested_aliases_in_the_description(fails, workdir):
    lines = ["a0: &a0 x"] + [f"a{i}: &a{i} [*a{i - 1}]" for i in range(1, 1000)]
    (workdir / "r.yaml").write_text(one_link(extra="\n".join(lines) + "\n"))
    fails(["check", "r.yaml"], "r.yaml: line 2: YAML aliases")


@pytest.mark.parametrize(
    "text",
    [
        "a: " + "[" * 100000 + "]" * 100000,
        "a: " + "- " * 100000 + "x",
        "a: " + "{a: " * 100000 + "}" * 100000,
    ],
)
def test_nesting_that_would_crash_libyaml_is_refused_first(text):
    """libyaml recurses while it composes: 10^5 levels crash the process (no exception)."""
    with pytest.raises(RobotError, match="r.yaml: line 1: nested more than 1000"):
        rnea.parse_yaml(text, "r.yaml")


def test_names_must_be_text(fails, workdir):
    (workdir / "r.yaml").write_text(one_link().replace("    mass", "    name: [a, b]\n    mass"))
    fails(["check", "r.yaml"], "r.yaml: links[0].name: expected a string, got list")
    (workdir / "r.yaml").write_text("description: {a: 1}\n" + one_link())
    fails(["check", "r.yaml"], "r.yaml: description: expected a string")


def test_deep_nesting_is_refused(fails, workdir):
    (workdir / "r.yaml").write_text(one_link(extra="description: " + "[" * 500 + "]" * 500 + "\n"))
    fails(["check", "r.yaml"], "r.yaml: description: expected a string")
    (workdir / "r.yaml").write_text(
        one_link(extra="description: " + "[" * 1001 + "]" * 1001 + "\n")
    )
    fails(["check", "r.yaml"], "r.yaml: line 1: nested more than 1000")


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


def test_no_home_and_no_cache_runs_cleanly(tmp_path):
    """Once 'RuntimeError: cannot cache function' (numba, with HOME=/nonexistent): the
    compiled core needs no cache, so such a run works and prints nothing on stderr."""
    import subprocess
    import sys

    traj = tmp_path / "traj.csv"
    traj.write_text(trajectory_text(rnea.load_robot("mr-3link"), rows=300))
    env = {k: v for k, v in os.environ.items() if not k.startswith("XDG_")}
    env["HOME"] = "/nonexistent"
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "from rnea.cli.main import main; main()",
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


# ---------------------------------------------------------------------------------------
# 9. Bombs


def test_billion_laughs_in_name_or_description(fails, workdir):
    bomb = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
        f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi")
    )
    for key in ("name", "description"):
        (workdir / "r.yaml").write_text(bomb + f"{key}: *i\n" + one_link())
        start = time.perf_counter()
        fails(["check", "r.yaml"], "r.yaml: line 2", "aliases")
        fails(["explain", "r.yaml", "--symbolic"], "r.yaml: line 2", "aliases")
        assert time.perf_counter() - start < 2


def test_a_single_alias_is_refused(workdir):
    text = one_link().replace("inertia: [0.1, 0.1, 0.1]", "inertia: &i [0.1, 0.1, 0.1]")
    text += "tip: {M: *i}\n"
    with pytest.raises(RobotError, match="line 6: YAML aliases"):
        rnea.parse_yaml(text, "r.yaml")


def test_many_links_are_refused_and_checks_are_linear():
    # Refused before any link is looked at.
    with pytest.raises(RobotError, match="10001 links: at most 10000"):
        rnea.parse_yaml("links:\n" + "  - {}\n" * 10001, "big.yaml")
    link = f"  - M: {EYE}\n    A: [0, 0, 1, 0, 0, 0]\n    mass: 1\n"
    big = "links:\n" + "".join(link + f"    name: l{i}\n    joint: j{i}\n" for i in range(1500))
    dup = big.replace("name: l1499\n", "name: l3\n")
    with pytest.raises(
        RobotError,
        match=r"links\[1499\].name: duplicate link name 'l3' "
        r"\(also links\[3\]\)",
    ):
        rnea.parse_yaml(dup, "big.yaml")


def test_robot_file_size_is_limited(monkeypatch, fails, workdir):
    monkeypatch.setattr(robot_files, "MAX_ROBOT_BYTES", 1000)
    (workdir / "r.yaml").write_text(one_link() + "#" * 1000 + "\n")
    fails(["check", "r.yaml"], "r.yaml: ", "larger than")
    (workdir / "r.urdf").write_text(hostile_urdf(["a"]) + " " * 1000)
    fails(["check", "r.urdf"], "r.urdf: ", "larger than")
    fails(["import-urdf", "r.urdf", "-o", "OUT"], "r.urdf: ", "larger than")


@pytest.mark.parametrize(
    "mass", ['"1 + 0.5**(10**12)"', '"2**1001"', '"9**9**9"', '"1 + (1/3**100)**100"']
)
def test_exponents_are_bounded_numeric_and_symbolic(fails, workdir, mass):
    (workdir / "r.yaml").write_text(one_link(mass, extra="parameters: {m: 1.0}\n"))
    start = time.perf_counter()
    if mass in ('"2**1001"',):  # finite as a float? no: overflows; yes: refused
        fails(["check", "r.yaml"], "r.yaml: links[0].mass")
    fails(["explain", "r.yaml", "--symbolic"], "r.yaml: links[0].mass")
    assert time.perf_counter() - start < 2


def test_exact_numbers_are_bounded_in_symbolic_evaluation():
    from rnea.explain.symbolic import Exact, require_sympy

    sp = require_sympy()
    ex = Exact(sp, "r.yaml", {})
    assert ex.scalar("2**10", "x") == 1024
    with pytest.raises(RobotError, match="r.yaml: x: .*bits"):
        ex.scalar("(3**500 + 1)**9", "x")
    with pytest.raises(RobotError, match="r.yaml: x: .*bits"):
        ex.scalar("(3**800+1)*(3**800+1)*(3**800+1)*(3**800+1)*(3**800+1)*(3**800+1)", "x")
    with pytest.raises(RobotError, match="exponent"):
        ex.scalar("x_**1001".replace("x_", "2"), "x")
    assert expressions.MAX_EXPONENT == 1000


# ---------------------------------------------------------------------------------------
# 12. explain and check: aligned whatever the names, control characters escaped


def named_robot(workdir, joint_names, link_names=None, name="arm") -> str:
    links = "".join(
        f"  - M: [[1, 0, 0, {0.3 * (k + 1)}], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
        f"    S: [0, 0, 1, 0, {-0.3 * (k + 1) * 0}, 0]\n    mass: 1.0\n"
        f"    inertia: [0.01, 0.01, 0.01]\n    joint: {json.dumps(j)}\n"
        + (f"    name: {json.dumps(link_names[k])}\n" if link_names else "")
        for k, j in enumerate(joint_names)
    )
    (workdir / "arm.yaml").write_text(f"name: {json.dumps(name)}\nlinks:\n{links}")
    return "arm.yaml"


def test_explain_joint_table_is_aligned_for_long_names(workdir):
    names = ["shoulder_pan_joint_with_a_very_long_name", "j2", "elbow"]
    robot = named_robot(workdir, names)
    result = invoke(["explain", robot, "--q", "0.1,0.2,0.3"])
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    start = lines.index("Joint inputs") + 1
    table = lines[start : start + 4]
    kind_at = table[0].index("kind")
    for row in table[1:]:
        assert row[kind_at - 1] == " " and row[kind_at:].split()[0] in ("revolute", "prismatic"), (
            row
        )
    ends = {len(row.rsplit("   ", 1)[0]) for row in table[1:]}
    assert len(ends) == 1


def test_explain_numbers_never_touch(workdir):
    robot = named_robot(workdir, ["a", "b", "c"])
    small = ",".join(["-1.2345678e-100"] * 3)
    result = invoke(["explain", robot, "--q", small, "--qd", small, "--qdd", small])
    assert result.exit_code == 0
    assert "-1.23457e-100 -1.23457e-100" in result.stdout
    assert "e-100-" not in result.stdout


def test_control_characters_in_names_are_escaped(workdir):
    robot = named_robot(
        workdir,
        ["a\x1b[31mred", "tab\there", "bell\x07"],
        ["l\nnew", "l2", "l3"],
        name="evil\x1b]0;title\x07",
    )
    for args in (["check", robot], ["explain", robot, "--q", "0,0,0"]):
        result = invoke(args)
        assert result.exit_code == 0, result.stderr
        assert not any(c in result.stdout for c in "\x1b\x07\t"), result.stdout
        assert "\\x1b" in result.stdout
    assert "l\\nnew" in invoke(["check", robot]).stdout


def test_control_characters_in_error_messages_are_escaped(workdir):
    (workdir / "r.yaml").write_text(one_link().replace("links:", 'links:\n  - "x\\e[2J"'))
    result = invoke(["check", "r.yaml"])
    line = assert_one_line_error(result, "r.yaml")
    assert "\x1b" not in result.stderr
    bad = one_link() + "\n"
    bad = bad.replace("mass: 1.0", 'mass: "m\\e"')
    (workdir / "r.yaml").write_text(bad)
    line = assert_one_line_error(invoke(["check", "r.yaml"]), "r.yaml: links[0].mass")
    assert "\\x1b" in line
