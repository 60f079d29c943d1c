"""The table commands in Python (rnea.torques, rnea.mass_matrix_table, ...): a pandas,
polars or pyarrow table in, the same kind out, equal bit for bit to the command's output on
the same table written as CSV; repr(model); load_robot's URDF choices."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest
from conftest import read_csv, rnea_cli, write_csv

import rnea

try:  # polars tables are tested where polars is installed
    import polars as pl
except ImportError:
    pl = None

DATA = Path(__file__).parent / "data"


def joint(prefix, n):
    return [f"{prefix}{i}" for i in range(1, n + 1)]


def frame(n=6, K=40, seed=5, groups=("q", "qd", "qdd"), time=True):
    rng = np.random.default_rng(seed)
    cols = {}
    if time:
        cols["t"] = np.arange(K) * 0.01
    for g in groups:
        for c in joint(g, n):
            cols[c] = rng.uniform(-2, 2, K)
    # An index of its own, kept by the table functions.
    return pd.DataFrame(cols, index=pd.Index(np.arange(K) * 10 + 7, name="sample"))


def cli_table(tmp_path, df, *args):
    """The command's output on df written as CSV: (header, values)."""
    src = write_csv(tmp_path / "in.csv", list(df.columns), df.to_numpy())
    out = tmp_path / "out.csv"
    rnea_cli(*args[:2], src, *args[2:], "-o", out)
    return read_csv(out)


def assert_same(out: pd.DataFrame, cli):
    header, values = cli
    assert list(out.columns) == header
    np.testing.assert_array_equal(out.to_numpy(), values)  # bit for bit


CASES = [
    ("torques", "torques", ("q", "qd", "qdd"), {}, ()),
    ("mass_matrix_table", "mass-matrix", ("q",), {}, ()),
    ("gravity_table", "gravity", ("q",), {}, ()),
    ("bias_table", "bias", ("q", "qd"), {}, ()),
    (
        "tip_forces_table",
        "tip-forces",
        ("q",),
        {"ftip": [0.1, -0.2, 0.3, 1.0, 2.0, -3.0]},
        ("--ftip", "0.1", "-0.2", "0.3", "1.0", "2.0", "-3.0"),
    ),
    ("forward_table", "forward", ("q", "qd", "tau"), {}, ()),
]


@pytest.mark.parametrize(("function", "command", "groups", "kwargs", "flags"), CASES)
@pytest.mark.parametrize("robot", ["ur5", "mr-3link"])
def test_each_command_equals_the_cli(tmp_path, function, command, groups, kwargs, flags, robot):
    model = rnea.load_robot(robot)
    df = frame(model.n, groups=groups, seed=len(function))
    out = getattr(rnea, function)(model, df, **kwargs)
    assert isinstance(out, pd.DataFrame)
    assert out.index.equals(df.index)
    assert out.columns[0] == "t"
    assert_same(out, cli_table(tmp_path, df, command, robot, *flags))


def test_torques_against_the_array_function():
    model = rnea.load_robot("ur5")
    df = frame()
    out = rnea.torques(model, df)
    tau = rnea.inverse_dynamics(
        model,
        df[joint("q", 6)].to_numpy(),
        df[joint("qd", 6)].to_numpy(),
        df[joint("qdd", 6)].to_numpy(),
    )
    np.testing.assert_allclose(out[joint("tau", 6)].to_numpy(), tau, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(out["t"].to_numpy(), df["t"].to_numpy())


def test_simulate_table(tmp_path):
    model = rnea.load_robot("mr-3link")
    df = frame(3, K=25, groups=("tau",))
    q0 = [0.1, -0.2, 0.3]
    out = rnea.simulate_table(model, df, q0, dt=2e-3)
    assert out.index.equals(df.index)
    assert_same(
        out,
        cli_table(tmp_path, df, "simulate", "mr-3link", "--q0", "0.1,-0.2,0.3", "--dt", "0.002"),
    )


def test_polars_pyarrow_and_dict_give_their_kind(tmp_path):
    model = rnea.load_robot("ur5")
    df = frame()
    ref = rnea.torques(model, df)
    if pl is not None:
        out = rnea.torques(model, pl.from_pandas(df.reset_index(drop=True)))
        assert isinstance(out, pl.DataFrame)
        assert out.columns == list(ref.columns)
        np.testing.assert_array_equal(out.to_numpy(), ref.to_numpy())
    tbl = pa.Table.from_pandas(df, preserve_index=False)
    out = rnea.torques(model, tbl)
    assert isinstance(out, pa.Table)
    assert out.column_names == list(ref.columns)
    np.testing.assert_array_equal(
        np.column_stack([c.to_numpy() for c in out.columns]), ref.to_numpy()
    )
    out = rnea.torques(model, {c: df[c].to_numpy() for c in df.columns})
    assert isinstance(out, pa.Table)
    assert out.num_rows == len(df)

    class Capsule:  # only the Arrow PyCapsule interface
        def __arrow_c_stream__(self, requested_schema=None):
            return tbl.__arrow_c_stream__(requested_schema)

    out = rnea.torques(model, Capsule())
    assert isinstance(out, pa.Table)
    assert out.num_rows == len(df)


def test_columns_ranges_units_and_derive(tmp_path):
    model = rnea.load_robot("ur5")
    df = frame()
    named = df.rename(
        columns={"t": "stamp", **{f"q{i + 1}": f"{j}_pos" for i, j in enumerate(model.joint_names)}}
    )
    spec = {"q": "{joint}_pos", "t": "stamp"}
    out = rnea.torques(model, named, columns=spec)
    assert list(out.columns) == ["stamp", *joint("tau", 6)]
    np.testing.assert_array_equal(out.to_numpy()[:, 1:], rnea.torques(model, df).to_numpy()[:, 1:])
    same = rnea.torques(model, named, columns=["q={joint}_pos", "t=stamp"])
    np.testing.assert_array_equal(same.to_numpy(), out.to_numpy())
    # A range and --every: the CLI's rows, the input's index at them.
    part = rnea.torques(model, df, start=0.055, end=0.3, every=4, names="joints")
    keep = np.flatnonzero((df["t"] >= 0.055) & (df["t"] <= 0.3))[::4]
    assert part.index.equals(df.index[keep])
    assert_same(
        part,
        cli_table(
            tmp_path,
            df,
            "torques",
            "ur5",
            "--start",
            "0.055",
            "--end",
            "0.3",
            "--every",
            "4",
            "--names",
            "joints",
        ),
    )
    # Degrees and milliseconds.
    deg = df.copy()
    deg["t"] *= 1000.0
    for g in ("q", "qd", "qdd"):
        deg[joint(g, 6)] = np.degrees(deg[joint(g, 6)])
    out = rnea.torques(model, deg, degrees=True, time_unit="ms")
    np.testing.assert_array_equal(out["t"].to_numpy(), deg["t"].to_numpy())
    np.testing.assert_allclose(
        out.to_numpy()[:, 1:], rnea.torques(model, df).to_numpy()[:, 1:], rtol=1e-10, atol=1e-10
    )
    # --derive.
    qonly = df[["t", *joint("q", 6)]]
    qonly = qonly.assign(
        **{c: np.sin(np.arange(len(df)) * 0.05 * (k + 1)) for k, c in enumerate(joint("q", 6))}
    )
    out = rnea.torques(model, qonly, derive=True)
    assert_same(out, cli_table(tmp_path, qonly, "torques", "ur5", "--derive"))


def test_errors():
    model = rnea.load_robot("ur5")
    df = frame()
    with pytest.raises(rnea.RneaError, match=r"rnea\.torques\(model, table\)"):
        rnea.inverse_dynamics(model, df)
    bad = df.copy()
    bad.iloc[3, 2] = np.nan
    with pytest.raises(rnea.RneaError, match=r"<table>: row 4, column q2: value nan is not "):
        rnea.torques(model, bad)
    assert np.isnan(rnea.torques(model, bad, allow_nonfinite=True).iloc[3, 1:]).any()
    with pytest.raises(rnea.RneaError, match="missing columns qd1"):
        rnea.torques(model, df[["t", *joint("q", 6)]])
    with pytest.raises(rnea.RneaError, match="expected a table"):
        rnea.torques(model, df.to_numpy())
    with pytest.raises(rnea.RneaError, match="expected a robot model"):
        rnea.torques("ur5", df)


def test_repr_and_load_robot():
    model = rnea.load_robot("ur5")
    text = repr(model)
    assert text == f"Model('ur5', 6 joints RRRRRR, {model.total_mass():.4g} kg)"
    assert "\n" not in text
    assert str(model) == text
    urdf = DATA / "urdf" / "ur5_robot.urdf"
    full = rnea.load_robot(urdf)
    locked = rnea.load_robot(urdf, lock=["wrist_3_joint"])
    assert locked.n == full.n - 1
    assert "wrist_3_joint" not in locked.joint_names
    short = rnea.load_robot(urdf, tip="forearm_link", lock=True)
    assert short.joint_names == full.joint_names[:3]
    assert repr(locked).startswith(f"Model({locked.name!r}, {locked.n} joints ")
    with pytest.raises(rnea.RobotError, match="`tip`"):
        rnea.load_robot("ur5", tip="tool0")


def test_a_table_run_writes_no_file(tmp_path, monkeypatch):
    """The output is held in memory: nothing appears in the working or temporary
    directory."""
    work, tmp = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    tmp.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("TMPDIR", str(tmp))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp))

    def refuse(*args, **kwargs):
        raise AssertionError("a table run made a temporary file")

    for name in ("mkstemp", "mkdtemp", "TemporaryDirectory", "NamedTemporaryFile"):
        monkeypatch.setattr(tempfile, name, refuse)
    model = rnea.load_robot("ur5")
    rng = np.random.default_rng(5)
    frame = pd.DataFrame(
        {f"{g}{i}": rng.normal(size=40) for g in ("q", "qd", "qdd") for i in range(1, 7)}
    )
    out = rnea.torques(model, frame)
    assert out.shape == (40, 6)
    assert not list(work.iterdir())
    assert not list(tmp.iterdir())


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda df: df["q1"], "got a pandas Series (one column)"),
        (lambda df: pa.chunked_array([df["q1"].to_numpy()]), "cannot read the ChunkedArray"),
        (lambda df: df.assign(q2=df["q2"] + 1e-3j), "column q2 holds complex numbers"),
        (
            lambda df: {**{c: df[c].to_numpy() for c in df}, "q1": df["q1"].to_numpy() * 1j},
            "column q1 holds complex numbers",
        ),
        (
            lambda df: {c: df[c].to_numpy() for c in df} | {"q1": [1j] * len(df)},
            "column q1 holds complex numbers",
        ),
    ],
)
def test_tables_that_are_not_tables_of_reals_are_one_line_errors(make, fragment):
    model = rnea.load_robot("ur5")
    with pytest.raises(rnea.RneaError, match=re.escape(fragment)):
        rnea.torques(model, make(frame()))


@pytest.mark.parametrize("threads", [1.5, "2", True, 0, -3])
def test_a_thread_count_is_a_whole_number(threads):
    """The library names its argument (threads=), never the CLI's --threads."""
    model = rnea.load_robot("ur5")
    q = np.zeros((3, 6))
    said = r"^threads must be a whole number >= 1 \(or None\), got "
    with pytest.raises(rnea.RneaError, match=said):
        rnea.torques(model, frame(), threads=threads)
    with pytest.raises(rnea.RneaError, match=said):
        rnea.inverse_dynamics(model, q, q, q, threads=threads)
    with pytest.raises(rnea.RneaError, match=said):
        rnea.mass_matrix(model, q, threads=threads)
    np.testing.assert_array_equal(
        rnea.inverse_dynamics(model, q, q, q, threads=np.int64(2)),
        rnea.inverse_dynamics(model, q, q, q, threads=1),
    )


@pytest.mark.parametrize(
    ("function", "args"),
    [
        ("inverse_dynamics", 3),
        ("mass_matrix", 1),
        ("gravity_torques", 1),
        ("forward_dynamics", 3),
        ("newton_euler", 3),
        ("friction_torques", 1),
    ],
)
def test_complex_arrays_are_refused_not_cut_to_their_real_part(function, args):
    model = rnea.load_robot("ur5")
    z = np.full((2, 6), 0.3)
    for k in range(args):
        given = [z] * args
        given[k] = z + 1e-9j
        with pytest.raises(rnea.RneaError, match="complex values are not taken"):
            getattr(rnea, function)(model, *given)
    # A complex dtype with a zero imaginary part too: the caller meant something else.
    with pytest.raises(rnea.RneaError, match="ftip: complex"):
        rnea.inverse_dynamics(model, z, z, z, ftip=np.zeros(6, complex))


def test_a_decimal_column_reads_as_its_floats():
    import decimal

    model = rnea.load_robot("ur5")
    df = frame()
    as_decimal = df.assign(q2=[decimal.Decimal(repr(float(v))) for v in df["q2"]])
    pd.testing.assert_frame_equal(rnea.torques(model, as_decimal), rnea.torques(model, df))
