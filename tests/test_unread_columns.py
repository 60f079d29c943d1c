"""Columns a command would leave unread are an error, never ignored: a floating base's
base_* columns given for a fixed-base robot, joint columns past the robot's joints (on
every table command, simulate, explain, derive with a robot and a batch; in the CLI and
the Python API), unless --ignore-extra / ignore_extra=True reads the table anyway."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import invoke, read_csv, write_csv

import rnea
from rnea.errors import RneaError
from rnea.io.columns import BASE_GROUPS

BASE = [c for g in BASE_GROUPS.values() for c in g]


def floating_table(path, n=6, rows=5, seed=1, base=True):
    """q, qd, qdd of n joints (and, with ``base``, the 19 base columns of a floating
    base at rest at the identity but for its twist) as CSV; the columns as a dict."""
    rng = np.random.default_rng(seed)
    cols = {"t": np.arange(rows) * 0.01}
    for g in ("q", "qd", "qdd", "tau"):
        cols.update({f"{g}{i + 1}": rng.uniform(-1, 1, rows) for i in range(n)})
    if base:
        for c in BASE:
            cols[c] = rng.uniform(-1, 1, rows)
        cols.update(
            base_qw=np.ones(rows),
            base_qx=np.zeros(rows),
            base_qy=np.zeros(rows),
            base_qz=np.zeros(rows),
        )
    names = list(cols)
    write_csv(path, names, np.column_stack([cols[c] for c in names]))
    return cols


COMMANDS = [
    ["torques", "ur5"],
    ["gravity", "ur5"],
    ["bias", "ur5"],
    ["mass-matrix", "ur5"],
    ["forward", "ur5"],
    ["tip-forces", "ur5"],
    ["derivatives", "ur5"],
    ["regressor", "ur5"],
    ["stats", "--robot", "ur5"],
    ["derive", "--robot", "ur5"],
]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_base_columns_on_a_fixed_base_are_an_error(fails, workdir, command):
    floating_table(workdir / "fb.csv")
    line = fails(
        command + ["fb.csv"] + (["-o", "OUT"] if command[0] != "stats" else []),
        "fb.csv",
        "19 floating-base columns",
        "base_x",
        "ur5 has a fixed base",
        "--floating",
        "--ignore-extra",
    )
    assert "ignore_extra=True" not in line


def test_ignore_extra_reads_the_table_without_them(workdir):
    floating_table(workdir / "fb.csv")
    floating_table(workdir / "plain.csv", base=False)
    with_base = invoke(["torques", "ur5", "fb.csv", "--ignore-extra"])
    plain = invoke(["torques", "ur5", "plain.csv"])
    assert with_base.exit_code == 0
    assert plain.exit_code == 0
    assert with_base.stdout == plain.stdout
    assert invoke(["stats", "--robot", "ur5", "fb.csv", "--ignore-extra"]).exit_code == 0


def test_a_floating_robot_reads_them(workdir):
    """The same columns are the input of a floating base (no error there)."""
    from floating_models import floating_tree_dict, random_base
    from tree_models import random_tree

    model = rnea.from_dict(floating_tree_dict(random_tree(2, 3), random_base(2)))
    df = pd.DataFrame(floating_table(workdir / "fb.csv", n=3))
    out = rnea.torques(model, df.drop(columns=[f"tau{i + 1}" for i in range(3)]))
    assert "base_fz" in out.columns


def test_library_names_its_arguments(workdir):
    model = rnea.load_robot("ur5")
    df = pd.DataFrame(floating_table(workdir / "fb.csv"))
    with pytest.raises(rnea.RneaError) as err:
        rnea.torques(model, df)
    text = str(err.value)
    assert "floating=True" in text
    assert "ignore_extra=True" in text
    assert "--" not in text
    out = rnea.torques(model, df, ignore_extra=True)
    plain = rnea.torques(model, df.drop(columns=BASE))
    pd.testing.assert_frame_equal(out, plain)
    assert read_csv(invoke(["torques", "ur5", "fb.csv", "--ignore-extra"]).stdout)[1].shape[0] == 5


# ---------------------------------------------------------------------------------------
# Extra joint columns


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
