"""rnea plot and rnea import-bag on robots with mimic and ball joints: plot labels the
independent joints' columns by their kinds (a ball counts as one joint), import-bag leaves a
bag's mimic joints out as such and refuses ball joints in one line (a JointState message
holds one position per joint name)."""

from pathlib import Path

import numpy as np
import pytest
from conftest import invoke, write_csv

import rnea
from rnea.io import bags
from rnea.io.columns import ColumnMap, joint_columns

DATA = Path(__file__).resolve().parent / "data"
BALLS = DATA / "ball_chain.xml"


def test_plot_takes_a_ball_robot_and_its_joint_kinds(workdir, monkeypatch):
    pytest.importorskip("matplotlib")
    model = rnea.load_robot(str(BALLS))
    names = joint_columns(ColumnMap(), "q", model)
    q = np.tile([1.0, 0, 0, 0], (4, 3))
    write_csv("q.csv", ["t", *names], np.column_stack([np.arange(4) * 0.1, q, np.zeros(4)]))
    result = invoke(["plot", "q.csv", "--robot", BALLS, "-o", "p.png"])
    assert result.exit_code == 0, result.output
    assert Path("p.png").stat().st_size > 0
    from rnea.explain import plot

    seen = {}
    real = plot.plot_table

    def spy(*args, **kw):
        seen["kinds"] = kw["kinds"]
        return real(*args, **kw)

    monkeypatch.setattr(plot, "plot_table", spy)
    assert invoke(["plot", "q.csv", "--robot", BALLS, "-o", "p2.png"]).exit_code == 0
    # One kind per joint index i (s1, s2, s3, h4): q4 is the hinge's, in rad.
    assert seen["kinds"] == ("revolute",) * 4
    assert plot.Column.parse("q4").unit(seen["kinds"]) == "rad"


def _messages(unknown):
    m, n = 5, 3
    rng = np.random.default_rng(0)
    stamp = np.arange(m, dtype=np.int64) * 2_000_000 + 10**9
    return bags._Messages(
        stamp,
        stamp.copy(),
        np.ones((m, n), bool),
        *rng.random((3, m, n)),
        np.ones(m, bool),
        np.ones(m, bool),
        dict(unknown),
    )


def test_a_bags_mimic_joints_are_left_out_as_mimics():
    msgs = _messages({"j3": 1, "j5": 1, "gripper": 2})
    table = bags._table(msgs, ["j1", "j2", "j4"], "x.bag", "/js", 1e-3, False, ("j3", "j5"))
    assert table.notes[0] == "/js: 2 mimic joint(s) left out (they follow their masters): j3, j5"
    assert table.notes[1] == "/js: 1 joint(s) the robot has not, left out: gripper"
    assert [c for c in table.columns if c.startswith("q")][:3] == ["q1", "q2", "q3"]
    # Without followers every name the robot lacks is reported alike (as before).
    plain = bags._table(_messages({"j3": 1}), ["j1", "j2", "j4"], "x.bag", "/js", 1e-3, False)
    assert plain.notes == ["/js: 1 joint(s) the robot has not, left out: j3"]


def test_import_bag_refuses_ball_joints_in_one_line(workdir, fails):
    Path("run.bag").write_bytes(b"")
    fails(
        ["import-bag", "run.bag", "-r", BALLS, "-o", "OUT"],
        "does not take ball joints (ball_chain has s1, s2, s3)",
        "JointState holds one position per joint name",
    )
