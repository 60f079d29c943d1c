"""Parquet tables read column by column: the torques job hands each batch of decoded
columns to the compiled core where pyarrow put them and writes the torques' columns
without a copy. Its contract: the same output bytes as the general path (chunks of rows),
which are the kernel's bits; any table the general path says something of (a value not
finite, angles that look like degrees) is given to that path, so the words stay its own;
and nothing is left behind by a run that gives way.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import run, snapshot

import rnea
from rnea.errors import RneaWarning
from rnea.jobs import torques as job
from rnea.trajectory import sine_trajectory, trajectory_header


@pytest.fixture
def taken(monkeypatch):
    """The runs that went by the column path (True), gave way (False) or stopped with an
    error there ("error"), in order."""
    seen = []
    path = job._columns_torques

    def spy(*args, **kwargs):
        seen.append("error")
        done = path(*args, **kwargs)
        seen[-1] = done is not None
        return done

    monkeypatch.setattr(job, "_columns_torques", spy)
    return seen


def rows_path(monkeypatch):
    """From now on the job reads every table by the general path."""
    monkeypatch.setattr(job, "_by_columns", lambda *a: False)


def _table(n, rows, seed=0, **extra):
    t, q, qd, qdd = sine_trajectory(n, rows, seed=seed)
    X = np.column_stack([t, q, qd, qdd])
    cols = {h: X[:, j] for j, h in enumerate(trajectory_header(n))}
    cols.update(extra)
    return cols, q, qd, qdd


def _terms_model():
    """The UR5 with armature, viscous and asymmetric Coulomb friction and an offset."""
    d = rnea.load_robot("ur5").to_dict()
    for k, link in enumerate(d["links"]):
        link.update(
            armature=0.01 * (k + 1),
            viscous=0.2 - 0.02 * k,
            offset=0.05 * (k - 1),
            coulomb_pos=0.3,
            coulomb_neg=0.1 + 0.02 * k,
            coulomb_velocity=0.5,
        )
    return rnea.from_dict(d, "terms.yaml")


def _columns(path):
    t = pq.read_table(path) if str(path).endswith(".parquet") else None
    return {c: t.column(c).to_numpy() for c in t.column_names}


CASES = ["plain", "joint terms", "tip columns", "tip constant", "int time", "no time"]


@pytest.mark.parametrize("case", CASES)
def test_column_path_writes_the_general_paths_bytes_and_the_kernels_bits(
    tmp_path, monkeypatch, taken, case
):
    """Several batches (150,001 rows: the last one short), against the general path's
    file byte for byte and the array function's torques bit for bit."""
    model = _terms_model() if case == "joint terms" else rnea.load_robot("ur5")
    rows = 150_001
    rng = np.random.default_rng(3)
    extra = {}
    tip = None
    if case == "tip columns":
        extra = {f"ftip_{c}": rng.normal(size=rows) for c in ("mx", "my", "mz", "fx", "fy", "fz")}
    cols, q, qd, qdd = _table(model.n, rows, seed=2, **extra)
    if case == "int time":
        cols["t"] = np.arange(rows, dtype=np.int64)
    if case == "no time":
        del cols["t"]
    if case == "tip constant":
        tip = np.array([0.1, -0.2, 0.3, 4.0, -5.0, 6.0])
    src = tmp_path / "traj.parquet"
    pq.write_table(pa.table(cols), src)
    job.torques(model, str(src), str(tmp_path / "cols.parquet"), ftip=tip)
    assert taken == [True]
    rows_path(monkeypatch)
    job.torques(model, str(src), str(tmp_path / "rows.parquet"), ftip=tip)
    assert taken == [True]  # the second run did not try the column path
    got, want = _columns(tmp_path / "cols.parquet"), _columns(tmp_path / "rows.parquet")
    assert list(got) == list(want)
    for c in want:
        assert np.array_equal(got[c].view(np.int64), want[c].view(np.int64)), c
    ftip = (
        np.column_stack([extra[f"ftip_{c}"] for c in ("mx", "my", "mz", "fx", "fy", "fz")])
        if extra
        else tip
    )
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    assert np.array_equal(np.column_stack([got[f"tau{j + 1}"] for j in range(model.n)]), tau)
    if case != "no time":
        assert np.array_equal(got["t"], np.asarray(cols["t"], dtype=np.float64))


@pytest.mark.parametrize("dest", ["tau.csv", "tau.parquet"])
def test_column_path_to_a_precision_and_to_csv_as_the_general_path(
    tmp_path, monkeypatch, taken, dest
):
    model = rnea.load_robot("ur5")
    cols = _table(model.n, 1000, seed=5)[0]
    pq.write_table(pa.table(cols), tmp_path / "traj.parquet")
    for precision in (None, 6):
        job.torques(
            model, str(tmp_path / "traj.parquet"), str(tmp_path / dest), precision=precision
        )
        first = (
            (tmp_path / dest).read_bytes() if dest.endswith(".csv") else _columns(tmp_path / dest)
        )
        with monkeypatch.context() as m:
            rows_path(m)
            job.torques(
                model, str(tmp_path / "traj.parquet"), str(tmp_path / dest), precision=precision
            )
        again = (
            (tmp_path / dest).read_bytes() if dest.endswith(".csv") else _columns(tmp_path / dest)
        )
        if dest.endswith(".csv"):
            assert first == again
        else:
            assert list(first) == list(again)
            assert all(np.array_equal(first[c], again[c]) for c in first)
    assert taken == [True, True]


def test_a_value_not_finite_is_named_as_the_general_path_names_it(tmp_path, fails, taken):
    """The first column in the table's order that has one, at its first row, in the batch
    that has one (the second here); nothing written. With --allow-nan the general path
    reads the table (the peaks of the rows with it are not known), to the same bytes."""
    model = rnea.load_robot("ur5")
    cols = _table(model.n, 70_000, seed=4)[0]
    cols["qdd1"][66_000] = np.nan
    cols["q3"][66_100] = np.inf
    pq.write_table(pa.table(cols), tmp_path / "bad.parquet")
    fails(
        ["torques", "ur5", str(tmp_path / "bad.parquet"), "-o", "OUT"],
        "row 66101, column q3",
        "not finite",
    )
    assert taken == ["error", "error"]  # a new file and an existing one
    cols["t"][69_000] = np.nan  # the time column is checked too, and comes first
    pq.write_table(pa.table(cols), tmp_path / "bad.parquet")
    fails(["torques", "ur5", str(tmp_path / "bad.parquet"), "-o", "OUT"], "row 69001, column t")
    out = tmp_path / "nan.parquet"
    run("torques", "ur5", str(tmp_path / "bad.parquet"), "-o", str(out), "--allow-nan")
    assert taken[-1] is False
    got = _columns(out)
    assert np.isnan(got["t"][69_000])
    assert np.isnan(got["tau1"][66_100])
    assert np.isfinite(got["tau1"][:66_000]).all()


@pytest.mark.parametrize("how", ["turns", "whole"])
def test_angles_like_degrees_are_left_to_the_general_path_which_warns(tmp_path, taken, how):
    """Past three turns, or whole numbers up to 10 or more (degree steps, seen only at the
    end): the job's warning, once, and its output; the column path left nothing of its
    own."""
    model = rnea.load_robot("ur5")
    cols = _table(model.n, 90_000, seed=1)[0]
    if how == "turns":
        for j in range(1, model.n + 1):
            cols[f"q{j}"] = cols[f"q{j}"] * 57.29577951308232
    else:  # up to 12 (joint 3 to 8): within three turns and three times the limits
        for j in range(1, model.n + 1):
            x = cols[f"q{j}"]
            cols[f"q{j}"] = np.round(x / np.abs(x).max() * (8 if j == 3 else 12))
    pq.write_table(pa.table(cols), tmp_path / "deg.parquet")
    before = snapshot(tmp_path)
    with pytest.warns(RneaWarning, match="look like degrees") as said:
        job.torques(model, str(tmp_path / "deg.parquet"), str(tmp_path / "tau.parquet"))
    assert len([w for w in said if "degrees" in str(w.message)]) == 1
    assert taken == [False]
    after = snapshot(tmp_path)
    assert set(after) - set(before) == {"tau.parquet"}
    got = _columns(tmp_path / "tau.parquet")
    assert len(got["t"]) == 90_000


def test_stdout_devices_and_memory_go_by_the_general_path(tmp_path, taken):
    """Rows sent as they come cannot be taken back: only a file put in place at the end
    goes by the column path."""
    model = rnea.load_robot("ur5")
    pq.write_table(pa.table(_table(model.n, 50, seed=1)[0]), tmp_path / "traj.parquet")
    run("torques", "ur5", str(tmp_path / "traj.parquet"), "-o", "/dev/null")
    assert taken == []
    run("torques", "ur5", str(tmp_path / "traj.parquet"), "-o", str(tmp_path / "x.parquet"))
    assert taken == [True]
