"""Columns a command would leave unread are an error, never ignored: a floating base's
base_* columns given for a fixed-base robot (on every table command, in the CLI and the
Python table API), unless --ignore-extra / ignore_extra=True reads the table anyway."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import invoke, read_csv, write_csv

import rnea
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
