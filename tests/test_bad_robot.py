"""Bad robot descriptions: one line naming the file and the place, exit 1, nothing written.

Each case is run through ``rnea torques ROBOT traj.csv -o OUT`` (with OUT new and OUT
existing, see conftest.fails) and through ``rnea check ROBOT``. Numbers, expressions,
nesting, aliases, link counts and file sizes beyond their bounds are refused before the
work they would cost (YAML bombs are never expanded, powers never taken).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import EYE, assert_one_line_error, hostile_urdf, invoke, one_link, trajectory_text

import rnea
from rnea.errors import RobotError
from rnea.model import builtin_path, expressions
from rnea.model import files as robot_files

BASE = yaml.safe_load(builtin_path("mr-3link").read_text())
TRAJ = trajectory_text(rnea.load_robot("mr-3link"))


def mutated(change):
    d = copy.deepcopy(BASE)
    change(d)
    return yaml.safe_dump(d, sort_keys=False)


def link(i, **items):
    def change(d):
        for k, v in items.items():
            if v is DELETE:
                d["links"][i].pop(k)
            else:
                d["links"][i][k] = v

    return change


DELETE = object()
ROT_X_180 = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.1], [0, 0, 0, 1]]
BOX_G = np.diag([0.01, 0.02, 0.025, 2.0, 2.0, 2.0]).tolist()


def _set(path, value):
    def change(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value

    return change


def _rename(old, new, where=()):
    def change(d):
        node = d
        for k in where:
            node = node[k]
        node[new] = node.pop(old)

    return change


def _not_orthonormal(d):
    d["links"][0]["M"][0][0] = 1.01


def _reflection(d):
    d["links"][0]["M"][2][2] = -1  # orthonormal, det -1


def _G(i, r, c, value, symmetric=True):
    def change(d):
        G = d["links"][i]["G"]
        G[r][c] = value
        if symmetric:
            G[c][r] = value

    return change


# (id, YAML text or a change to the base description, fragments the message must hold)
CASES = [
    # Not YAML, or not the right YAML.
    (
        "syntax-error",
        "name: x\nlinks: [\n  - a: 1\n b: 2\n",
        ["robot.yaml", "line 3", "not valid YAML"],
    ),
    (
        "unclosed-quote",
        'name: "x\nlinks: []\n',
        ["robot.yaml", "line 3", "quoted scalar at line 1"],
    ),
    ("tab-indent", "links:\n\t- M: 1\n", ["robot.yaml", "line 2", "not valid YAML"]),
    ("plain-text", "just some words\n", ["robot.yaml", "expected a mapping"]),
    ("empty-file", "", ["robot.yaml", "expected a mapping"]),
    ("top-level-list", "- 1\n- 2\n", ["robot.yaml", "expected a mapping"]),
    ("no-links", mutated(lambda d: d.pop("links")), ["robot.yaml", "missing 'links'"]),
    ("links-empty", mutated(_set(["links"], [])), ["robot.yaml", "links", "non-empty list"]),
    ("links-not-list", mutated(_set(["links"], "arm")), ["robot.yaml", "links", "list"]),
    ("link-not-mapping", mutated(_set(["links", 1], 3)), ["robot.yaml", "links[1]", "mapping"]),
    # A key given twice: PyYAML alone would keep the last value without a word.
    (
        "duplicate-key",
        "name: x\nname: y\nlinks: []\n",
        ["robot.yaml", "line 2", "duplicate key 'name'"],
    ),
    # YAML tags that would construct Python objects (and must not run anything).
    (
        "python-object-apply",
        "!!python/object/apply:os.system ['touch pwned']\n",
        ["robot.yaml", "line 1", "tags that construct Python objects are not allowed"],
    ),
    (
        "python-object",
        "name: x\nlinks: !!python/object:collections.OrderedDict {}\n",
        ["robot.yaml", "line 2", "not allowed"],
    ),
    (
        "python-name",
        "name: !!python/name:os.system\nlinks: []\n",
        ["robot.yaml", "line 1", "not allowed"],
    ),
    # Shapes and numbers.
    (
        "M-3x3",
        mutated(link(0, M=np.eye(3).tolist())),
        ["robot.yaml", "links[0].M", "4 entries, got 3"],
    ),
    (
        "M-row-short",
        mutated(_set(["links", 2, "M", 1], [0, 1, 0])),
        ["links[2].M[1]", "4 entries, got 3"],
    ),
    ("M-scalar", mutated(link(1, M=1.0)), ["links[1].M", "expected a list of 4"]),
    ("S-5", mutated(link(1, S=[0, 1, 0, 0, 0])), ["links[1].S", "6 entries, got 5"]),
    ("G-5x6", mutated(link(2, G=BOX_G[:5])), ["links[2].G", "6 entries, got 5"]),
    (
        "G-text",
        mutated(_G(1, 2, 2, "abc", symmetric=False)),
        ["robot.yaml", "links[1].G[2][2]", "abc"],
    ),
    (
        "M-bool",
        mutated(_set(["links", 0, "M", 0, 0], True)),
        ["links[0].M[0][0]", "expected a number"],
    ),
    (
        "M-null",
        mutated(_set(["links", 0, "M", 0, 3], None)),
        ["links[0].M[0][3]", "expected a number"],
    ),
    ("M-nan", mutated(_set(["links", 0, "M", 0, 3], float("nan"))), ["links[0].M[0][3]", "finite"]),
    (
        "mass-text",
        mutated(link(0, G=DELETE, mass="heavy", inertia=[1, 1, 1])),
        ["links[0].mass", "heavy"],
    ),
    # M not in SE(3), saying by how much.
    ("M-not-orthonormal", mutated(_not_orthonormal), ["links[0].M", "not orthonormal", "0.0201"]),
    ("M-det-minus-1", mutated(_reflection), ["links[0].M", "determinant -1", "reflection"]),
    (
        "M-last-row",
        mutated(_set(["links", 1, "M", 3], [0, 0, 0.5, 1])),
        ["links[1].M", "last row must be [0, 0, 0, 1]", "0.5"],
    ),
    ("tip-M-scaled", mutated(_set(["tip", "M"], (2 * np.eye(4)).tolist())), ["tip.M", "last row"]),
    (
        "tip-M-reflection",
        mutated(_set(["tip", "M"], np.diag([1, 1, -1, 1]).tolist())),
        ["tip.M", "determinant"],
    ),
    # Screws and inertias: exactly one of each pair.
    ("A-and-S", mutated(link(0, A=[0, 0, 1, 0, 0, 0])), ["links[0]", "exactly one of A", "or S"]),
    ("neither-A-nor-S", mutated(link(2, S=DELETE)), ["links[2]", "exactly one of A", "or S"]),
    ("G-and-mass", mutated(link(0, mass=1.0)), ["links[0]", "either G or mass"]),
    ("neither-G-nor-mass", mutated(link(1, G=DELETE)), ["links[1]", "missing inertia"]),
    (
        "inertia-without-mass",
        mutated(link(1, G=DELETE, inertia=[1, 1, 1])),
        ["links[1]", "without mass"],
    ),
    ("zero-screw", mutated(link(1, S=[0] * 6)), ["links[1].S", "screw axis is zero"]),
    ("zero-A", mutated(link(1, S=DELETE, A=[0.0] * 6)), ["links[1].A", "screw axis is zero"]),
    (
        "G-not-symmetric",
        mutated(_G(0, 0, 1, 0.5, symmetric=False)),
        ["links[0].G", "not symmetric", "0.5"],
    ),
    ("G-not-psd", mutated(_G(1, 2, 2, -0.1)), ["links[1].G", "not positive semi-definite", "-0.1"]),
    (
        "G-negative-mass",
        mutated(link(0, G=np.diag([0.1, 0.1, 0.1, -1, -1, -1]).tolist())),
        ["links[0].G", "not positive semi-definite"],
    ),
    (
        "negative-mass",
        mutated(link(0, G=DELETE, mass=-1.0, inertia=[0.1, 0.1, 0.1])),
        ["links[0].mass", "mass must be >= 0", "-1"],
    ),
    (
        "inertia-not-psd",
        mutated(link(0, G=DELETE, mass=1.0, inertia=[0.1, -0.1, 0.1])),
        ["links[0].inertia", "not positive semi-definite"],
    ),
    (
        "inertia-not-symmetric",
        mutated(link(0, G=DELETE, mass=1.0, inertia=[[1, 0.2, 0], [0, 1, 0], [0, 0, 1]])),
        ["links[0].inertia", "not symmetric"],
    ),
    # Typos are not silently ignored.
    (
        "grvity",
        mutated(_rename("gravity", "grvity")),
        ["robot.yaml", "top level", "unknown key 'grvity'", "did you mean 'gravity'"],
    ),
    (
        "inertia_tensor",
        mutated(link(0, G=DELETE, mass=1.0, inertia_tensor=[0.1, 0.1, 0.1])),
        ["robot.yaml", "links[0]", "unknown key 'inertia_tensor'", "did you mean 'inertia'"],
    ),
    ("lnks", mutated(_rename("links", "lnks")), ["unknown key 'lnks'", "did you mean 'links'"]),
    (
        "tip-typo",
        mutated(_rename("M", "m", ("tip",))),
        ["tip", "unknown key 'm'", "did you mean 'M'"],
    ),
    (
        "key-far-from-all",
        mutated(_set(["links", 0, "colour"], "red")),
        ["links[0]", "unknown key 'colour'", "expected one of"],
    ),
    # Gravity must be 3 numbers.
    (
        "gravity-2",
        mutated(_set(["gravity"], [0, -9.81])),
        ["robot.yaml", "gravity", "3 entries, got 2"],
    ),
    ("gravity-4", mutated(_set(["gravity"], [0, 0, -9.81, 0])), ["gravity", "3 entries, got 4"]),
    ("gravity-text", mutated(_set(["gravity"], "down")), ["gravity", "expected a list of 3"]),
    ("gravity-scalar", mutated(_set(["gravity"], -9.81)), ["gravity", "expected a list of 3"]),
    ("gravity-null", mutated(_set(["gravity"], None)), ["gravity", "expected a list of 3"]),
    ("gravity-nested", mutated(_set(["gravity"], [[0], [0], [-9.81]])), ["gravity[0]", "number"]),
    ("gravity-word", mutated(_set(["gravity"], [0, 0, "g"])), ["gravity[2]", "'g'"]),
    ("gravity-inf", mutated(_set(["gravity"], [0, 0, float("-inf")])), ["gravity[2]", "finite"]),
    # Names.
    (
        "duplicate-joint",
        mutated(_set(["links", 1, "joint"], "j1")),
        ["links[1].joint", "duplicate joint name 'j1' (also links[0])"],
    ),
    (
        "duplicate-link",
        mutated(_set(["links", 2, "name"], "link1")),
        ["links[2].name", "duplicate link name 'link1'"],
    ),
]


@pytest.fixture
def robot_file(workdir):
    def write(text):
        Path("robot.yaml").write_text(text, encoding="utf-8")
        Path("traj.csv").write_text(TRAJ, encoding="utf-8")
        return "robot.yaml"

    return write


@pytest.mark.parametrize(("text", "fragments"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_robot(robot_file, fails, text, fragments):
    robot = robot_file(text)
    fails(["torques", robot, "traj.csv", "-o", "OUT"], *fragments)
    fails(["check", robot], *fragments)


def test_yaml_tags_run_nothing(robot_file, fails, workdir):
    robot = robot_file("!!python/object/apply:os.system ['touch pwned']\n")
    fails(["check", robot], "not allowed")
    assert not (workdir / "pwned").exists()


def test_the_base_description_is_valid(robot_file):
    """The cases above break a description that is otherwise accepted."""
    robot = robot_file(mutated(lambda d: None))
    result = invoke(["check", robot])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("mr-3link (robot.yaml): valid, 3 joints (3 revolute)")


@pytest.mark.parametrize(
    ("change", "where"),
    [
        (link(0, G=DELETE, mass=1.0, inertia=[0.1, 0.1, 0.3]), "links[0].inertia"),
        (link(1, G=np.diag([0.1, 0.1, 0.3, 2, 2, 2]).tolist()), "links[1].G"),
    ],
    ids=["mass-inertia", "G"],
)
def test_triangle_inequality_is_a_warning(robot_file, workdir, change, where):
    robot = robot_file(mutated(change))
    result = invoke(["torques", robot, "traj.csv", "-o", "out.csv"])
    assert result.exit_code == 0
    assert result.stderr.splitlines() == [
        f"rnea: warning: robot.yaml: {where}: principal moments 0.1, 0.1, 0.3 break the "
        "triangle inequality (no rigid body has them)"
    ]
    assert (workdir / "out.csv").read_text().startswith("t,tau1,tau2,tau3\n")

    result = invoke(["check", robot])
    assert result.exit_code == 0
    assert f"warning: {where}: principal moments 0.1, 0.1, 0.3" in result.stdout

    strict = invoke(["check", "--strict", robot])
    assert_one_line_error(strict, "robot.yaml", "1 warning", "--strict")


def test_G_off_centre_of_mass_is_a_warning(robot_file):
    G = np.diag([0.1, 0.1, 0.1, 2, 2, 2])
    G[0, 4] = G[4, 0] = 0.05  # a frame off the centre of mass
    robot = robot_file(mutated(link(0, G=G.tolist())))
    result = invoke(["check", robot])
    assert result.exit_code == 0
    assert "warning: links[0].G: the off-diagonal blocks are not zero" in result.stdout


@pytest.mark.parametrize(
    ("make", "fragments"),
    [
        (lambda p: None, ["nosuch.yaml", "no such file"]),
        (lambda p: p.mkdir(), ["nosuch.yaml", "is a directory"]),
        (lambda p: p.write_bytes(b"name: \xff\xfe\x00robot\n"), ["nosuch.yaml", "cannot read"]),
    ],
    ids=["missing", "directory", "not-utf8"],
)
def test_unreadable_robot_file(workdir, fails, make, fragments):
    make(workdir / "nosuch.yaml")
    Path("traj.csv").write_text(TRAJ)
    fails(["torques", "nosuch.yaml", "traj.csv", "-o", "OUT"], *fragments)
    fails(["check", "nosuch.yaml"], *fragments)


# ---------------------------------------------------------------------------------------
# Numbers, expressions and nesting out of bounds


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
    with pytest.raises(RobotError, match=r"r\.yaml: line 1: nested more than 1000"):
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


# ---------------------------------------------------------------------------------------
# Bombs


def test_billion_laughs_in_name_or_description(fails, workdir, monkeypatch):
    """Refused on the node graph, before PyYAML builds a value from it: the 9**9 strings
    of the expansion are never constructed (a counter stops a run that would)."""
    constructed = []
    construct = yaml.constructor.BaseConstructor.construct_object

    def counted(self, node, deep=False):
        constructed.append(node)
        assert len(constructed) < 10**5, "the aliases are being expanded"
        return construct(self, node, deep)

    monkeypatch.setattr(yaml.constructor.BaseConstructor, "construct_object", counted)
    bomb = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
        f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi")
    )
    for key in ("name", "description"):
        (workdir / "r.yaml").write_text(bomb + f"{key}: *i\n" + one_link())
        fails(["check", "r.yaml"], "r.yaml: line 2", "aliases")
        fails(["explain", "r.yaml", "--symbolic"], "r.yaml: line 2", "aliases")
    assert len(constructed) < 1000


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
    """Refused by a bound checked before the power is taken (0.5**(10**12) is exact in
    sympy: a terabit), which the message names."""
    (workdir / "r.yaml").write_text(one_link(mass, extra="parameters: {m: 1.0}\n"))
    if "3**100" in mass:
        bound = f"the exact power has more than {expressions.MAX_EXACT_BITS} bits"
    else:
        bound = f"beyond the limit of {expressions.MAX_EXPONENT}"
    if mass in ('"2**1001"',):  # finite as a float? no: overflows; yes: refused
        fails(["check", "r.yaml"], "r.yaml: links[0].mass", bound)
    fails(["explain", "r.yaml", "--symbolic"], "r.yaml: links[0].mass", bound)


def test_exact_numbers_are_bounded_in_symbolic_evaluation():
    from rnea.explain.symbolic import Exact, require_sympy

    sp = require_sympy()
    ex = Exact(sp, "r.yaml", {})
    assert ex.scalar("2**10", "x") == 1024
    with pytest.raises(RobotError, match=r"r\.yaml: x: .*bits"):
        ex.scalar("(3**500 + 1)**9", "x")
    with pytest.raises(RobotError, match=r"r\.yaml: x: .*bits"):
        ex.scalar("(3**800+1)*(3**800+1)*(3**800+1)*(3**800+1)*(3**800+1)*(3**800+1)", "x")
    with pytest.raises(RobotError, match="exponent"):
        ex.scalar("x_**1001".replace("x_", "2"), "x")
    assert expressions.MAX_EXPONENT == 1000
