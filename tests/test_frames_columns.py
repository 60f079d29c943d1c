"""A DataFrame's columns as the table functions read them: float64 columns taken over the
frame's own memory give the table pyarrow's conversion gives (NaN as NaN), every kind of
column alike."""

from __future__ import annotations

import numpy as np
import pytest

import rnea
from rnea.jobs.frames import to_arrow

pd = pytest.importorskip("pandas")
pa = pytest.importorskip("pyarrow")
pc = pytest.importorskip("pyarrow.compute")


def by_pyarrow(frame):
    """The table of pyarrow's own conversion, pandas' NaN (a null there) NaN again."""
    arrow = pa.Table.from_pandas(frame.rename(columns=str), preserve_index=False)
    cols = [
        pc.fill_null(c, float("nan")) if pa.types.is_floating(c.type) and c.null_count else c
        for c in arrow.columns
    ]
    return pa.Table.from_arrays(cols, names=arrow.column_names)


def same_bits(a, b):
    assert a.column_names == b.column_names
    assert a.schema.types == b.schema.types
    for x, y in zip(a.columns, b.columns):
        x, y = x.combine_chunks(), y.combine_chunks()
        assert x.null_count == y.null_count
        if pa.types.is_float64(x.type) and not x.null_count:
            bx = np.frombuffer(x.buffers()[1], np.uint64, len(x), x.offset * 8)
            by = np.frombuffer(y.buffers()[1], np.uint64, len(y), y.offset * 8)
            assert np.array_equal(bx, by)
        else:
            assert x.equals(y)


def frames():
    rng = np.random.default_rng(5)
    N = 23
    x = rng.normal(size=(N, 4))
    nan = x[:, 1].copy()
    nan[[2, 7]] = np.nan
    neg = x[:, 2].copy()
    neg[3] = -np.nan  # a NaN of the other sign: made canonical as pyarrow's route does
    yield "floats", pd.DataFrame(x, columns=["t", "q1", "q2", "q3"])
    yield "nan", pd.DataFrame({"t": x[:, 0], "q1": nan, "q2": neg})
    yield (
        "mixed",
        pd.DataFrame(
            {
                "t": np.arange(N),
                "q1": x[:, 0].astype(np.float32),
                "q2": x[:, 1],
                "q3": pd.array(x[:, 2], dtype="Float64"),
                7: x[:, 3],
            }
        ),
    )
    sliced = pd.DataFrame(x, columns=["a", "b", "c", "d"]).iloc[::2]
    yield "strided rows", sliced
    yield "no rows", pd.DataFrame({"q1": np.empty(0), "q2": np.empty(0, np.int64)})
    levels = pd.MultiIndex.from_tuples([("q1", "a"), ("q2", "b")])
    yield "two levels", pd.DataFrame(x[:, :2], columns=levels)


@pytest.mark.parametrize(("name", "frame"), list(frames()), ids=[n for n, _ in frames()])
def test_a_frame_reads_as_pyarrow_converts_it(name, frame):
    got, kind, index = to_arrow(frame)
    assert kind == "pandas"
    assert index is frame.index
    same_bits(got, by_pyarrow(frame))


def test_duplicate_names_are_refused_as_before():
    frame = pd.DataFrame(np.ones((3, 2)), columns=["q1", "q1"])
    with pytest.raises(rnea.RneaError, match=r"cannot read the DataFrame's columns.*Duplicate"):
        to_arrow(frame)


def test_torques_of_a_frame_read_over_its_memory():
    """The torques of a frame read over its own memory and of the table of pyarrow's
    conversion are the same bits, and the frame is left as it was."""
    model = rnea.load_robot("ur5")
    rng = np.random.default_rng(9)
    x = rng.uniform(-2, 2, (31, 18))
    cols = [f"{g}{j}" for g in ("q", "qd", "qdd") for j in range(1, 7)]
    frame = pd.DataFrame(x, columns=cols)
    keep = frame.copy()
    got = rnea.torques(model, frame)
    want = rnea.torques(model, by_pyarrow(frame))
    assert np.array_equal(got.to_numpy(), want.to_pandas().to_numpy())
    assert list(got.columns) == [f"tau{j}" for j in range(1, 7)]
    pd.testing.assert_frame_equal(frame, keep)
