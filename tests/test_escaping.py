"""Text from the user's files reaches the terminal escaped: control characters (an escape
sequence, a bell, a tab, a line end) and bidi controls (a right-to-left override) in table
headers and cells, file names, robot, joint and link names, are shown as backslash escapes
by check and explain, in error messages and in warnings."""

from __future__ import annotations

from pathlib import Path

import yaml
from conftest import assert_one_line_error, invoke, named_robot, one_link, planar_trajectory

from rnea.model import builtin_path

# ---------------------------------------------------------------------------------------
# Control characters


def test_control_characters_from_a_file_are_escaped(fails):
    Path("h.csv").write_text("t,q1,q1\x1b[31m,q1\x1b[31m\n1,2,3,4\n")
    line = fails(["torques", "planar-2r", "h.csv", "-o", "OUT"], "h.csv", "\\x1b")
    assert "\x1b" not in line
    lines = planar_trajectory(4).splitlines()
    lines[2] = lines[2].replace(lines[2].split(",")[1], "1\x1b[2J\x07", 1)
    Path("c.csv").write_text("\n".join(lines) + "\n")
    line = fails(["torques", "planar-2r", "c.csv", "-o", "OUT"], "c.csv", "line 3", "\\x1b")
    assert "\x1b" not in line
    assert "\x07" not in line
    line = fails(["torques", "planar-2r", "no\x1bsuch.csv"], "no\\x1bsuch.csv")
    assert "\x1b" not in line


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


# ---------------------------------------------------------------------------------------
# Names that would reorder a terminal's text


BIDI = "\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f\u061c"


def test_bidi_controls_in_names_are_escaped(workdir):
    """A right-to-left override (or any bidi control) in a robot's, joint's or link's name
    is shown escaped by check and explain, as in error messages."""
    d = yaml.safe_load(builtin_path("mr-3link").read_text())
    d["name"] = "arm\u202eevil"
    for i, link in enumerate(d["links"]):
        link["name"] = f"link{i}{BIDI[2 * i]}x"
        link["joint"] = f"joint{i}{BIDI[2 * i + 1]}y"
    (workdir / "bidi.yaml").write_text(yaml.safe_dump(d, allow_unicode=True))
    for args in (
        ["check", "bidi.yaml"],
        ["explain", "bidi.yaml", "--q", "0.1,0.2,0.3"],
        ["explain", "bidi.yaml", "--symbolic"],
    ):
        result = invoke(args)
        assert result.exit_code == 0, result.output
        assert not any(c in result.output for c in BIDI), (args, result.output)
        assert "\\u202e" in result.stdout, args
    assert "joint0\\u202ay" not in invoke(["check", "bidi.yaml"]).stdout  # joint0 has U+202B
    assert "joint0\\u202by" in invoke(["check", "bidi.yaml"]).stdout
    d["links"][0]["mass"] = "m\u2067"
    (workdir / "bad\u202e.yaml").write_text(yaml.safe_dump(d, allow_unicode=True))
    line = assert_one_line_error(invoke(["check", "bad\u202e.yaml"]), "bad\\u202e.yaml")
    assert not any(c in line for c in BIDI)


def test_bidi_controls_in_warnings_are_escaped(workdir):
    """The warnings a command prints about a robot name its file (here with a U+202E in
    the path) escaped too."""
    d = yaml.safe_load(builtin_path("mr-3link").read_text())
    d["links"][0]["G"][2][2] = 0.05  # breaks the triangle inequality: a warning
    (workdir / "w\u202e.yaml").write_text(yaml.safe_dump(d))
    result = invoke(["explain", "w\u202e.yaml", "--q", "0,0,0"])
    assert result.exit_code == 0, result.output
    assert "rnea: warning: w\\u202e.yaml" in result.stderr, result.stderr
    assert not any(c in result.output for c in BIDI)
