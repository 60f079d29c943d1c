"""Bad robot descriptions: one line naming the file and the place, exit 1, nothing written.

Each case is run through ``rnea torques ROBOT traj.csv -o OUT`` (with OUT new and OUT
existing, see conftest.fails) and through ``rnea check ROBOT``.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import assert_one_line_error, invoke, trajectory_text

import rnea
from rnea.model import builtin_path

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
