"""The CSV number codec (rnea.io.codec over rnea.io._csv, csv.cpp): CSV numbers in and
out without pyarrow or polars.

Its contract: every number it reads is the one pyarrow reads from the same text, every
piece it does not take whole is left to pyarrow (so that what is an error, and its message,
stay pyarrow's and rnea's), every number it writes is the text polars writes, and with a
precision the text "%.{p}g" gives, as rnea wrote it through pyarrow before. polars stays
here as the reference of the bytes only (the test extra).
"""

from __future__ import annotations

import io
import os
import subprocess
import sys

import numpy as np
import pyarrow as pa
import pyarrow.csv as pc
import pytest
from click.testing import CliRunner

import rnea
from rnea.cli.main import cli
from rnea.io import codec, reader, writer

try:  # the reference writer; the suite also runs without it (its byte tests skip)
    import polars as pl
except ImportError:
    pl = None


class Codec:
    """The codec's functions as the tests call them (rnea.io.codec's, patchable)."""

    max_field = codec.max_field()

    @staticmethod
    def parse(*args, **kwargs):
        return codec.parse(*args, **kwargs)

    @staticmethod
    def format_rows(columns, lo, hi, buf, threads=1, precision=None):
        return codec.format_rows(columns, lo, hi, buf, threads, precision)


@pytest.fixture
def lib():
    return Codec


def polars_text(x: np.ndarray) -> bytes:
    buf = io.BytesIO()
    pl.DataFrame({"a": x}).write_csv(buf, include_header=False)
    return buf.getvalue()


def arrow_values(text: bytes, ncol: int) -> np.ndarray | None:
    """pyarrow's float64 reading of headerless CSV text, (ncol, rows); None if it refuses."""
    names = [f"c{j}" for j in range(ncol)]
    try:
        t = pc.read_csv(
            pa.py_buffer(text),
            read_options=pc.ReadOptions(column_names=names),
            convert_options=pc.ConvertOptions(
                column_types={c: pa.float64() for c in names},
                null_values=[],
                strings_can_be_null=False,
            ),
        )
    except pa.ArrowInvalid:
        return None
    return np.array([t.column(c).to_numpy() for c in names])


def awkward_floats(rng, n: int) -> np.ndarray:
    """Random bit patterns (every exponent, subnormals, NaNs of both signs, infinities),
    powers of ten and their neighbours at the layout's edges, integers, plain values."""
    bits = rng.integers(0, 2**63, n, dtype=np.uint64) | (
        rng.integers(0, 2, n, dtype=np.uint64) << np.uint64(63)
    )
    tens = 10.0 ** np.arange(-30, 31)
    edges = np.concatenate([tens, np.nextafter(tens, 0), np.nextafter(tens, np.inf)])
    return np.concatenate(
        [
            bits.view(np.float64),
            edges,
            -edges,
            np.round(rng.standard_normal(n) * 10.0 ** rng.integers(0, 18, n)),
            rng.standard_normal(n) * 10.0 ** rng.integers(-12, 20, n),
            [
                0.0,
                -0.0,
                np.nan,
                -np.nan,
                np.inf,
                -np.inf,
                5e-324,
                -5e-324,
                2.2250738585072014e-308,
                1.7976931348623157e308,
                0.1,
                0.3,
                1 / 3,
            ],
        ]
    )


def formatted(lib, columns, precision=None, threads=1) -> bytes:
    columns = [np.ascontiguousarray(c, dtype=np.float64) for c in columns]
    buf = np.empty(len(columns[0]) * len(columns) * codec.max_field(precision), np.uint8)
    return bytes(lib.format_rows(columns, 0, len(columns[0]), buf, threads, precision))


needs_polars = pytest.mark.skipif(
    pl is None, reason="polars (the reference bytes) is not installed"
)


@needs_polars
def test_numbers_are_written_as_polars_writes_them(lib):
    x = awkward_floats(np.random.default_rng(20261213), 100_000)
    assert formatted(lib, [x]) == polars_text(x)
    assert formatted(lib, [x], threads=3) == polars_text(x)


def pyarrow_text(columns, precision) -> bytes:
    """What rnea wrote for ``--precision`` before the codec: writer.format_columns' strings
    through pyarrow's CSV writer, unquoted."""
    strings = writer.format_columns(list(columns), precision)
    table = pa.table({f"c{j}": pa.array(c) for j, c in enumerate(strings)})
    buf = io.BytesIO()
    pc.write_csv(table, buf, pc.WriteOptions(include_header=False, quoting_style="none"))
    return buf.getvalue()


@pytest.mark.parametrize("precision", [1, 2, 6, 9, 12, 15, 16, 17])
def test_numbers_to_a_precision_are_the_bytes_rnea_wrote_before(lib, precision):
    x = awkward_floats(np.random.default_rng(precision), 20_000)
    cols = [x, x[::-1].copy()]
    assert formatted(lib, cols, precision) == pyarrow_text(cols, precision)
    assert formatted(lib, cols, precision, threads=4) == pyarrow_text(cols, precision)


def test_precision_option_of_a_job(tmp_path):
    """--precision N: the output bytes as before (format_columns' strings, by pyarrow)."""
    model = rnea.load_robot("ur5")
    X = write_trajectory(tmp_path / "traj.csv", model, 300)
    run(
        [
            "torques",
            "ur5",
            str(tmp_path / "traj.csv"),
            "-o",
            str(tmp_path / "tau.csv"),
            "--precision",
            "5",
        ]
    )
    n = model.n
    tau = rnea.inverse_dynamics(model, X[:, 1 : 1 + n], X[:, 1 + n : 1 + 2 * n], X[:, 1 + 2 * n :])
    text = (tmp_path / "tau.csv").read_bytes()
    header = b"t," + ",".join(f"tau{i}" for i in range(1, n + 1)).encode() + b"\n"
    assert text == header + pyarrow_text([X[:, 0], *list(tau.T)], 5)


def test_numbers_written_read_back_exactly_in_the_fewest_digits(lib):
    """Without polars too: every number written reads back (Python's float) to the same
    double, in no more significant digits than Python's shortest repr."""
    x = awkward_floats(np.random.default_rng(20261220), 20_000)
    x = x[np.isfinite(x)]
    lines = formatted(lib, [x]).decode().splitlines()
    assert len(lines) == x.size
    back = np.array([float(t) for t in lines])
    assert np.array_equal(back.view(np.uint64), x.view(np.uint64))

    def digits(text):
        mantissa = text.lower().split("e")[0].lstrip("-").replace(".", "").lstrip("0")
        return len(mantissa.rstrip("0")) or 1

    assert all(digits(t) <= digits(repr(float(v))) for t, v in zip(lines, x))


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_the_formatter_writes_nothing_past_the_room_it_was_given(lib, threads):
    """The formatter stores some bytes past a number's text (fixed-size copies), and parts
    of the rows side by side: none of it may reach past the room the contract names, even
    when every number takes the most room (negative, 17 digits, a 3-digit exponent)."""
    rng = np.random.default_rng(20261222 + threads)
    widest = -(1 + rng.random(3000)) * 10.0 ** rng.integers(-307, -100, 3000)
    mixed = awkward_floats(rng, 1000)[:3000]
    cols = [widest, mixed, np.sort(widest)]
    room = len(widest) * len(cols) * lib.max_field
    arena = np.full(room + 4096, 0xA5, np.uint8)
    text = bytes(lib.format_rows(cols, 0, len(widest), arena[:room], threads))
    assert np.all(arena[room:] == 0xA5)
    assert text == formatted(lib, cols)
    assert max(len(line.split(b",")[0]) for line in text.splitlines()) == 24  # the most


@needs_polars
def test_rows_of_several_columns(lib):
    rng = np.random.default_rng(3)
    cols = [rng.standard_normal(1000) * 10.0**k for k in (-7, 0, 3, 17)]
    buf = io.BytesIO()
    pl.DataFrame({f"c{j}": c for j, c in enumerate(cols)}).write_csv(buf, include_header=False)
    assert formatted(lib, cols) == buf.getvalue()
    # A part of the rows, into a buffer of just the size the contract names.
    small = np.empty(10 * 4 * lib.max_field, np.uint8)
    part = bytes(lib.format_rows(cols, 500, 510, small))
    assert part.splitlines() == buf.getvalue().splitlines()[500:510]
    with pytest.raises(ValueError, match="too small"):
        lib.format_rows(cols, 0, 11, small)
    with pytest.raises(ValueError, match="shorter"):
        lib.format_rows(cols, 0, 1001, np.empty(1001 * 4 * lib.max_field, np.uint8))
    with pytest.raises(ValueError, match="float64"):
        lib.format_rows([c.astype(np.float32) for c in cols], 0, 10, small)


def test_numbers_read_are_pyarrows_to_the_bit(lib):
    rng = np.random.default_rng(11)
    x = awkward_floats(rng, 50_000)
    x = x[np.isfinite(x)]
    text = formatted(lib, [x[: len(x) // 3 * 3].reshape(3, -1)[j] for j in range(3)])
    got = lib.parse(text, 3, np.array([0, 1, 2]), 3)
    assert got is not None
    assert np.array_equal(got.view(np.uint64), arrow_values(text, 3).view(np.uint64))


def short_decimals(rng, n: int) -> list:
    """Decimal cells of every shape the codec's short-number reader takes or hands on:
    signs, 1 to 9 digits before the point (leading zeros too), 0 to 20 after it (the
    16 and 17 at its edges often), no point, and the shortest digits of values at every
    magnitude the positional layout gives."""
    digits = np.array(list("0123456789"))
    cells = []
    for _ in range(n):
        sign = "-" if rng.random() < 0.5 else ""
        whole = "".join(rng.choice(digits, int(rng.integers(1, 10))))
        after = int(rng.choice([rng.integers(0, 21), 15, 16, 17, 18]))
        frac = "".join(rng.choice(digits, after))
        cells.append(sign + whole + ("." + frac if rng.random() < 0.95 else ""))
    x = rng.standard_normal(n) * 10.0 ** rng.integers(-6, 9, n)
    cells += [repr(float(v)) for v in x]
    return cells


def test_short_decimals_are_read_to_the_bit(lib):
    """Every decimal shape the short-number reader may take, in pieces long enough for it
    (it reads some bytes ahead): the parse is Python's correctly rounded float() of each
    cell, bit for bit, and is not handed back."""
    rng = np.random.default_rng(20261224)
    cells = short_decimals(rng, 20_000)
    cells = cells[: len(cells) // 4 * 4]
    text = "\n".join(",".join(cells[i : i + 4]) for i in range(0, len(cells), 4)).encode()
    got = lib.parse(text + b"\n", 4, np.arange(4), 4)
    assert got is not None
    want = np.array([float(c) for c in cells]).reshape(-1, 4).T
    assert np.array_equal(got.view(np.uint64), want.view(np.uint64))


# Tokens of every kind a number cell may hold, good and bad.
TOKENS = [
    "0",
    "1",
    "-1",
    "+1",
    "1.",
    ".5",
    "-.5",
    "1.5e3",
    "1E3",
    "1e+3",
    "1e-3",
    "1e",
    "e3",
    "1.2.3",
    "--1",
    "-",
    ".",
    "",
    " 1",
    "1 ",
    "nan",
    "NaN",
    "-inf",
    "inf",
    "Infinity",
    "1e400",
    "-1e400",
    "1e-400",
    "0x10",
    "1,5",
    '"1"',
    "007",
    "1_000",
    "１",
    "0.1f",
    "123456789012345678901234567890",
    "0." + "0" * 30 + "1",
    "4.9e-324",
    "2e-324",
    "1.7976931348623157e308",
    "1.7976931348623159e308",
    "\t1",
]


def test_token_fuzz_the_library_takes_only_what_pyarrow_reads_alike(lib):
    """Random lines of random tokens: where the library takes a piece, pyarrow takes it
    too, with the same bits; pieces of only numbers it takes."""
    rng = np.random.default_rng(20261213)
    taken = 0
    for _trial in range(3000):
        ncol = int(rng.integers(1, 4))
        lines = []
        for _ in range(int(rng.integers(1, 4))):
            cells = [
                TOKENS[int(rng.integers(len(TOKENS)))]
                if rng.random() < 0.6
                else repr(float(rng.standard_normal() * 10.0 ** rng.integers(-8, 8)))
                for _ in range(ncol)
            ]
            lines.append(",".join(cells))
        end = ["\n", "\r\n"][int(rng.integers(2))]
        text = (end.join(lines) + (end if rng.random() < 0.7 else "")).encode()
        if not text:
            continue  # the reader never gives an empty piece
        got = lib.parse(text, ncol, np.arange(ncol), ncol)
        if got is not None:
            taken += 1
            ref = arrow_values(text, ncol)
            assert ref is not None, text
            assert np.array_equal(got.view(np.uint64), ref.view(np.uint64)), text
    assert taken > 300  # the fuzz did reach the library's side


@pytest.mark.parametrize(
    "text",
    [
        b"1,2\n\n3,4\n",  # a blank line
        b"1,2\r3,4\n",  # a bare CR
        b"1,2\n3\n",  # a short line
        b"1,2,3\n",  # a long line
        b'1,"2"\n',  # quotes
        b"1, 2\n",  # a space
        b"1,nan\n",  # not finite
        b"1,1e999\n",  # out of range
    ],
    ids=["blank", "cr", "short", "long", "quoted", "space", "nan", "overflow"],
)
def test_pieces_not_plain_are_handed_back(lib, text):
    assert lib.parse(text, 2, np.array([0, 1]), 2) is None


def test_skipped_fields_and_line_ends(lib):
    text = b"1,skip me,2\r\n3,x,4\n5,,6"  # CRLF, LF, no final newline; a field not read
    got = lib.parse(text, 3, np.array([1, -1, 0]), 2)
    assert got.tolist() == [[2.0, 4.0, 6.0], [1.0, 3.0, 5.0]]
    assert lib.parse(b'1,"a,b",2\n', 3, np.array([0, -1, 1]), 2) is None  # a quoted field
    assert lib.parse(b"", 2, np.array([0, 1]), 2).shape == (2, 0)


@pytest.mark.parametrize(
    "text",
    [
        b"1,2\r3,4\n",
        b"1,2\n3,4\r",
        b"1,2\r",
        b"1\r,2\n",
        b"\r1,2\n",
        b"1,2\r\r\n3,4\n",
        b"1,2\n\r3,4\n",
    ],
)
def test_a_lone_cr_anywhere_is_handed_back(lib, text):
    """The reader gives the plain parser its pieces as read and converts a lone CR (an old
    Mac line end) only for a piece the parser hands back: so the parser must hand back
    every piece with one, never join two rows."""
    assert lib.parse(text, 2, np.array([0, 1]), 2) is None
    three = text.replace(b"1,", b"1,skip,")
    assert lib.parse(three, 3, np.array([0, -1, 1]), 2) is None


def test_threads_give_the_rows_of_one(lib):
    rng = np.random.default_rng(5)
    x = rng.standard_normal((3, 200_000))
    text = formatted(lib, list(x))
    assert len(text) > 2 << 20  # big enough to be cut into parts
    for threads in (2, 3, 7):
        assert np.array_equal(lib.parse(text, 3, np.arange(3), 3, threads=threads), x)


def test_row_blocks_hold_the_numbers_of_the_columns(lib):
    """parse_blocks lays fields out row by row, several groups in one allocation: each
    block C-contiguous and equal to the columns parse gives, on one thread or several."""
    rng = np.random.default_rng(8)
    x = awkward_floats(rng, 30_000)
    x = x[np.isfinite(x)][: 6 * 40_000 // 6 * 6]
    x = np.resize(x, (6, 40_000))
    text = formatted(lib, list(x))
    for threads in (1, 2, 3):
        got = codec.parse_blocks(text, 6, [[4, 1], [0], [5, 3]], threads)
        assert [b.shape for b in got] == [(40_000, 2), (40_000, 1), (40_000, 2)]
        assert all(b.flags.c_contiguous for b in got)
        for b, fields in zip(got, ([4, 1], [0], [5, 3])):
            assert np.array_equal(b, x[fields].T)
    assert codec.parse_blocks(b'1,"2"\n', 2, [[0, 1]]) is None
    assert codec.parse_blocks(b"", 2, [[0, 1]])[0].shape == (0, 2)


def test_columns_of_any_stride_are_formatted_in_place(lib):
    """Strided columns (a row-major block's, reversed) give the bytes of their copies."""
    rng = np.random.default_rng(9)
    X = rng.standard_normal((5000, 4)) * 10.0 ** rng.integers(-8, 18, (5000, 4))
    views = [*X.T, X[::-1, 2], X[::3, 1]]
    rows = len(views[-1])
    copies = [np.ascontiguousarray(v[:rows]) for v in views]
    buf = np.empty(rows * len(views) * lib.max_field, np.uint8)
    for threads in (1, 3):
        text = bytes(lib.format_rows([v[:rows] for v in views], 0, rows, buf, threads))
        assert text == formatted(lib, copies)


def test_a_chunk_hands_out_its_parsed_blocks_once(tmp_path):
    """The jobs' groups come straight from the parser; asked twice (two groups of the same
    columns), the second is a copy, so that changing one in place leaves the other."""
    path = tmp_path / "t.csv"
    path.write_text("t,a,b\n0.0,1.0,2.0\n1.0,3.0,4.0\n")
    with reader.TableReader(path) as r:
        (chunk,) = r.chunks(["t", "a", "b"], groups=[["a", "b"], ["a", "b"]])
    first, second = chunk.block(["a", "b"]), chunk.block(["a", "b"])
    first *= 10
    assert np.array_equal(second, [[1.0, 2.0], [3.0, 4.0]])
    assert np.array_equal(chunk.columns["t"], [0.0, 1.0])


def test_parquet_groups_are_copied_into_row_blocks_and_checked(tmp_path, fails):
    """Parquet columns come to the jobs as row-major blocks (codec.interleave, which checks
    the values as it copies them): the torques of the same numbers as from CSV, and a
    value not finite named as before, the first column in the table's order, its first
    row; with --allow-nan it goes through."""
    import pyarrow.parquet as pq

    model = rnea.load_robot("ur5")
    X = write_trajectory(tmp_path / "traj.csv", model, 70_000, seed=4)
    table = pc.read_csv(tmp_path / "traj.csv")
    pq.write_table(table, tmp_path / "traj.parquet")
    for src in ("traj.csv", "traj.parquet"):
        run(["torques", "ur5", str(tmp_path / src), "-o", str(tmp_path / f"{src}.tau.csv")])
    got = (tmp_path / "traj.parquet.tau.csv").read_bytes()
    assert got == (tmp_path / "traj.csv.tau.csv").read_bytes()
    n = model.n
    tau = rnea.inverse_dynamics(model, X[:, 1 : 1 + n], X[:, 1 + n : 1 + 2 * n], X[:, 1 + 2 * n :])
    assert np.array_equal(np.loadtxt(io.BytesIO(got), delimiter=",", skiprows=1)[:, 1:], tau)
    cols = {c: table.column(c).to_numpy().copy() for c in table.column_names}
    cols["qdd1"][66_000] = np.nan  # the second batch; an earlier row than q3's
    cols["q3"][66_100] = np.inf
    pq.write_table(pa.table(cols), tmp_path / "bad.parquet")
    fails(
        ["torques", "ur5", str(tmp_path / "bad.parquet"), "-o", "OUT"],
        "row 66101, column q3",
        "not finite",
    )
    run(
        [
            "torques",
            "ur5",
            str(tmp_path / "bad.parquet"),
            "-o",
            str(tmp_path / "nan.csv"),
            "--allow-nan",
        ]
    )


def write_trajectory(path, model, rows, seed=0):
    rng = np.random.default_rng(seed)
    n = model.n
    X = np.hstack([np.arange(rows)[:, None] * 1e-3, rng.uniform(-2, 2, (rows, 3 * n))])
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]
    body = formatted_lines(X)
    path.write_text(",".join(header) + "\n" + body)
    return X


def formatted_lines(X) -> str:
    return "".join(",".join(repr(float(v)) for v in row) + "\n" for row in X)


def run(args):
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result


def test_a_job_with_pieces_not_plain_gives_the_bytes_of_the_plain_file(lib, tmp_path, monkeypatch):
    """Plain pieces, and a piece with a quoted cell and one with a blank line (handed to
    pyarrow), in one file: every output byte as from the same numbers all plain, dumps
    included."""
    model = rnea.load_robot("ur5")
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 16)
    X = write_trajectory(tmp_path / "plain.csv", model, 3000)
    text = (tmp_path / "plain.csv").read_text().splitlines(keepends=True)
    cells = text[1500].split(",")
    text[1500] = ",".join([cells[0], f'"{cells[1]}"', *cells[2:]])
    text.insert(2500, "\n")
    (tmp_path / "mixed.csv").write_text("".join(text))
    calls = []

    def counting(parse):
        def counted(*a, **k):
            got = parse(*a, **k)
            calls.append(got is not None)
            return got

        return counted

    # The jobs parse into row blocks (parse_blocks); other readers into columns (parse).
    for name in ("parse", "parse_blocks"):
        monkeypatch.setattr(codec, name, counting(getattr(codec, name)))
    outs = {}
    for name in ("mixed", "plain"):
        calls.clear()
        run(
            [
                "torques",
                "ur5",
                str(tmp_path / f"{name}.csv"),
                "-o",
                str(tmp_path / f"{name}-tau.csv"),
                "--dump-dir",
                str(tmp_path / f"dump-{name}"),
            ]
        )
        outs[name] = [(tmp_path / f"{name}-tau.csv").read_bytes()] + [
            (tmp_path / f"dump-{name}" / f).read_bytes()
            for f in sorted(os.listdir(tmp_path / f"dump-{name}"))
        ]
        if name == "mixed":
            assert calls.count(False) == 2
            assert calls.count(True) >= 3
        else:
            assert all(calls)
    assert outs["mixed"] == outs["plain"]
    tau = np.loadtxt(tmp_path / "mixed-tau.csv", delimiter=",", skiprows=1)[:, 1:]
    n = model.n
    # The torques of the very numbers written: the parser read every one of them exactly.
    ref = rnea.inverse_dynamics(model, X[:, 1 : 1 + n], X[:, 1 + n : 1 + 2 * n], X[:, 1 + 2 * n :])
    assert np.array_equal(tau, ref)


def test_errors_name_the_line_and_column(tmp_path, monkeypatch):
    """A bad cell far into a file: the piece goes to pyarrow, and the message names the
    line and column; no output is left."""
    model = rnea.load_robot("mr-3link")
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 15)
    write_trajectory(tmp_path / "traj.csv", model, 2000)
    lines = (tmp_path / "traj.csv").read_text().splitlines(keepends=True)
    lines[1700] = lines[1700].replace(lines[1700].split(",")[5], "oops", 1)
    (tmp_path / "traj.csv").write_text("".join(lines))
    result = CliRunner().invoke(
        cli, ["torques", "mr-3link", str(tmp_path / "traj.csv"), "-o", str(tmp_path / "out.csv")]
    )
    assert result.exit_code != 0
    assert "line 1701" in result.output, result.output
    assert "column qd2" in result.output, result.output
    assert not (tmp_path / "out.csv").exists()


@pytest.mark.parametrize("precision", [[], ["--precision", "4"]], ids=["shortest", "precision"])
def test_a_csv_run_imports_neither_numba_pyarrow_nor_polars(tmp_path, precision):
    model = rnea.load_robot("ur5")
    write_trajectory(tmp_path / "traj.csv", model, 5000)
    args = [
        "torques",
        "ur5",
        str(tmp_path / "traj.csv"),
        "-o",
        str(tmp_path / "tau.csv"),
        *precision,
    ]
    code = (
        "import sys; from rnea.cli.main import cli\n"
        f"cli({args!r}, standalone_mode=False)\n"
        "print([m for m in ('numba', 'pyarrow', 'polars', 'pandas') if m in sys.modules])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["[]"], done.stderr
    assert len((tmp_path / "tau.csv").read_text().splitlines()) == 5001


def test_the_io_layer_reads_and_writes_csv_without_the_kernel():
    """The codec is rnea.io's own (rnea.io._csv): the readers and writers import nothing
    of rnea.kernel, the layer above them."""
    code = (
        "import sys; import rnea.io.codec, rnea.io.reader, rnea.io.writer\n"
        "print([m for m in sys.modules if m.startswith('rnea.kernel')])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["[]"], done.stderr


def test_the_codec_stub_names_the_bound_functions_and_parameters():
    """io/_csv.pyi (for type checkers; shipped in the wheel) as nanobind binds the module."""
    import ast
    import re
    from pathlib import Path

    from rnea.io import _csv

    stub = ast.parse((Path(codec.__file__).parent / "_csv.pyi").read_text(encoding="utf-8"))
    stubbed = {f.name: [a.arg for a in f.args.args] for f in stub.body if hasattr(f, "args")}
    bound = {
        name: re.findall(r"[(,]\s*(\w+):", getattr(_csv, name).__nb_signature__[0][0])
        for name in dir(_csv)
        if hasattr(getattr(_csv, name), "__nb_signature__")
    }
    assert set(bound) == {
        "csv_lines",
        "csv_parse",
        "csv_parse_into",
        "csv_max_field",
        "csv_format",
        "keep_freed_memory",
        "interleave",
    }
    assert stubbed == bound


def test_parquet_one_row_group_is_read_a_batch_at_a_time(tmp_path):
    """A Parquet file of one large row group is read through a small buffer per column: at
    its first chunk pyarrow holds some batches' worth, not also the row group's columns as
    stored, whole (which pre-buffering reads before the first batch), and the chunks
    still give every value."""
    import pyarrow.parquet as pq

    rows, names = 400_000, [f"c{j}" for j in range(19)]
    X = np.random.default_rng(5).standard_normal((rows, len(names)))
    table = pa.table(dict(zip(names, X.T)))
    pq.write_table(
        table,
        tmp_path / "one.parquet",
        row_group_size=rows,
        use_dictionary=False,
        compression="none",
    )
    del table
    size = (tmp_path / "one.parquet").stat().st_size
    assert pq.ParquetFile(tmp_path / "one.parquet").metadata.num_row_groups == 1
    got, held = [], []
    before = pa.total_allocated_bytes()
    with reader.TableReader(str(tmp_path / "one.parquet")) as r:
        for chunk in r.chunks(names):
            held.append(pa.total_allocated_bytes() - before)
            got.append(np.column_stack([chunk.columns[c] for c in names]))
    assert held[0] < 0.8 * size, (held[0], size)  # pre-buffered: 1.2 times the file
    assert np.array_equal(np.vstack(got), X)
