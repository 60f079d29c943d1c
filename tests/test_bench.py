"""``rnea bench``: the form of its table (no timing is asserted), its arithmetic, that it
writes nothing outside a temporary directory it removes, and its refusals."""

import tempfile

import pytest
from conftest import rnea_cli, snapshot

import rnea
from rnea.errors import RneaError
from rnea.jobs.bench import HEADER, KERNELS, Figure, bench, format_table

SCALE = {"k": 1e3, "M": 1e6}


def number(cell: str) -> float:
    """A rate of the table (640k, 1.3M, 12.5) as a float."""
    return float(cell[:-1]) * SCALE[cell[-1]] if cell[-1] in SCALE else float(cell)


def table_rows(text: str) -> list:
    """The table's lines as lists of cells (the figure's name may hold spaces)."""
    lines = text.splitlines()
    head = lines[0].split()
    assert tuple(head) == HEADER
    rows = []
    for line in lines[1:]:
        cells = line.split()
        k = len(cells) - (len(HEADER) - 1)
        rows.append([" ".join(cells[:k]), *cells[k:]])
    return rows


@pytest.fixture
def scratch_tmp(tmp_path, monkeypatch):
    """tempfile's directory, made a fresh one to see what is left in it."""
    d = tmp_path / "tmp"
    d.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(d))
    return d


@pytest.mark.parametrize("threads", [1, 2])
def test_bench_table(workdir, scratch_tmp, threads):
    before = snapshot(workdir)
    result = rnea_cli(
        "bench", "planar-2r", "--rows", "30", "--seconds", "0.001", "--threads", threads
    )
    counts = sorted({1, threads})
    rows = table_rows(result.stdout)
    expected = [(k, t) for k in KERNELS for t in counts] + [
        ("torques, CSV to CSV", threads),
        ("torques, Parquet to Parquet", threads),
    ]
    assert [(r[0], int(r[1])) for r in rows] == expected
    for name, t, n, rate, per_thread, us, mb in rows:
        assert int(n) == 30
        # Three significant figures each: the columns agree to their rounding.
        assert number(per_thread) * int(t) == pytest.approx(number(rate), rel=0.02)
        assert float(us) * 1e-6 * number(rate) == pytest.approx(1.0, rel=0.02)
        if name.startswith("torques"):
            assert float(mb) > 0
        else:
            assert mb == "-"
    assert "planar-2r (2 joints), " in result.stderr
    assert " cores" in result.stderr
    # Nothing written in the working directory; the temporary files are gone.
    assert snapshot(workdir) == before
    assert list(scratch_tmp.iterdir()) == []


def test_bench_floating_library(scratch_tmp):
    """A floating base: every figure measured (the random base rows are valid input to the
    torques job), none of the files left."""
    d = rnea.load_robot("planar-2r").to_dict()
    d["base"] = "floating"
    d["base_link"] = {"mass": 2.0, "inertia": [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]}
    model = rnea.from_dict(d, "floating-2r")
    assert model.floating
    figures = bench(model, rows=20, threads=1, seconds=0.001)
    assert [f.name for f in figures][:4] == list(KERNELS)
    assert all(f.rows == 20 and f.seconds > 0 for f in figures)
    assert list(scratch_tmp.iterdir()) == []


def test_figure_arithmetic():
    f = Figure("torques, CSV to CSV", 4, 2_000_000, 0.5, 150_000_000)
    assert f.rows_per_second == 4e6
    assert f.per_thread == 1e6
    assert f.mb_per_second == 300.0
    assert Figure("inverse dynamics", 1, 10, 1.0).mb_per_second is None
    text = format_table([f, Figure("inverse dynamics", 1, 1000, 0.002)])
    assert table_rows(text) == [
        ["torques, CSV to CSV", "4", "2000000", "4M", "1M", "0.25", "300"],
        ["inverse dynamics", "1", "1000", "500k", "500k", "2", "-"],
    ]


def test_bench_refuses(fails):
    model = rnea.load_robot("planar-2r")
    for kwargs, fragment in (
        ({"rows": 0}, "`rows`"),
        ({"seconds": 0.0}, "`seconds`"),
        ({"threads": 0}, "`threads`"),
    ):
        with pytest.raises(RneaError, match=fragment):
            bench(model, **kwargs)
    fails(["bench", "no-such-robot"], "no-such-robot")
