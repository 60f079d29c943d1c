"""The C++ text I/O library (rnea.textio): CSV numbers in and out without pyarrow or polars.

Its contract: every number it reads is the one pyarrow reads from the same text, every
piece it does not take whole is left to pyarrow (so that what is an error, and its message,
stay pyarrow's and rnea's), and every number it writes is the text polars writes. Jobs give
the same bytes with it and without it.
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys

import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.csv as pc
import pytest
from click.testing import CliRunner

import rnea
from rnea import native, tables, textio
from rnea.cli.main import cli
from conftest import library_user

HAVE_CXX = shutil.which(os.environ.get("CXX", "c++").split()[0]) is not None


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    """The library, built into a fresh cache directory."""
    if not HAVE_CXX or not native.enabled():
        pytest.skip("the text I/O library can't be built here")
    root = tmp_path_factory.mktemp("textio-cache")
    mp = pytest.MonkeyPatch()
    mp.setattr(native, "cache_dirs", lambda: [str(root)])
    mp.setattr(textio, "_tried_build", False)
    mp.setattr(textio, "_loaded", None)
    built = textio.build()
    mp.undo()
    assert built is not None and built.path == str(root / textio._file_name())
    return built


@pytest.fixture
def use(monkeypatch):
    """use(lib) makes jobs take ``lib`` (a Library, or None for pyarrow and polars)."""
    return library_user(monkeypatch, textio)


def polars_text(x: np.ndarray) -> bytes:
    buf = io.BytesIO()
    pl.DataFrame({"a": x}).write_csv(buf, include_header=False)
    return buf.getvalue()


def arrow_values(text: bytes, ncol: int) -> np.ndarray | None:
    """pyarrow's float64 reading of headerless CSV text, (ncol, rows); None if it refuses."""
    names = [f"c{j}" for j in range(ncol)]
    try:
        t = pc.read_csv(pa.py_buffer(text), read_options=pc.ReadOptions(column_names=names),
                        convert_options=pc.ConvertOptions(
                            column_types={c: pa.float64() for c in names}, null_values=[],
                            strings_can_be_null=False))
    except pa.ArrowInvalid:
        return None
    return np.array([t.column(c).to_numpy() for c in names])


def awkward_floats(rng, n: int) -> np.ndarray:
    """Random bit patterns (every exponent, subnormals, NaNs of both signs, infinities),
    powers of ten and their neighbours at the layout's edges, integers, plain values."""
    bits = rng.integers(0, 2**63, n, dtype=np.uint64) | (
        rng.integers(0, 2, n, dtype=np.uint64) << np.uint64(63))
    tens = 10.0 ** np.arange(-30, 31)
    edges = np.concatenate([tens, np.nextafter(tens, 0), np.nextafter(tens, np.inf)])
    return np.concatenate([
        bits.view(np.float64), edges, -edges,
        np.round(rng.standard_normal(n) * 10.0 ** rng.integers(0, 18, n)),
        rng.standard_normal(n) * 10.0 ** rng.integers(-12, 20, n),
        [0.0, -0.0, np.nan, -np.nan, np.inf, -np.inf, 5e-324, -5e-324,
         2.2250738585072014e-308, 1.7976931348623157e308, 0.1, 0.3, 1 / 3]])


def formatted(lib, columns) -> bytes:
    columns = [np.ascontiguousarray(c, dtype=np.float64) for c in columns]
    buf = np.empty(len(columns[0]) * len(columns) * lib.max_field, np.uint8)
    return bytes(lib.format_rows(columns, 0, len(columns[0]), buf))


def test_numbers_are_written_as_polars_writes_them(lib):
    x = awkward_floats(np.random.default_rng(20261213), 100_000)
    assert formatted(lib, [x]) == polars_text(x)


def test_rows_of_several_columns(lib):
    rng = np.random.default_rng(3)
    cols = [rng.standard_normal(1000) * 10.0 ** k for k in (-7, 0, 3, 17)]
    buf = io.BytesIO()
    pl.DataFrame({f"c{j}": c for j, c in enumerate(cols)}).write_csv(buf, include_header=False)
    assert formatted(lib, cols) == buf.getvalue()
    # A part of the rows, into a buffer of just the size the contract names.
    small = np.empty(10 * 4 * lib.max_field, np.uint8)
    part = bytes(lib.format_rows(cols, 500, 510, small))
    assert part.splitlines() == buf.getvalue().splitlines()[500:510]
    with pytest.raises(ValueError):
        lib.format_rows(cols, 0, 11, small)


def test_numbers_read_are_pyarrows_to_the_bit(lib):
    rng = np.random.default_rng(11)
    x = awkward_floats(rng, 50_000)
    x = x[np.isfinite(x)]
    text = formatted(lib, [x[: len(x) // 3 * 3].reshape(3, -1)[j] for j in range(3)])
    got = lib.parse(text, 3, np.array([0, 1, 2]), 3)
    assert got is not None
    assert np.array_equal(got.view(np.uint64), arrow_values(text, 3).view(np.uint64))


# Tokens of every kind a number cell may hold, good and bad.
TOKENS = ["0", "1", "-1", "+1", "1.", ".5", "-.5", "1.5e3", "1E3", "1e+3", "1e-3", "1e", "e3",
          "1.2.3", "--1", "-", ".", "", " 1", "1 ", "nan", "NaN", "-inf", "inf", "Infinity",
          "1e400", "-1e400", "1e-400", "0x10", "1,5", '"1"', "007", "1_000", "１", "0.1f",
          "123456789012345678901234567890", "0." + "0" * 30 + "1", "4.9e-324", "2e-324",
          "1.7976931348623157e308", "1.7976931348623159e308", "\t1"]


def test_token_fuzz_the_library_takes_only_what_pyarrow_reads_alike(lib):
    """Random lines of random tokens: where the library takes a piece, pyarrow takes it
    too, with the same bits; pieces of only numbers it takes."""
    rng = np.random.default_rng(20261213)
    taken = 0
    for trial in range(3000):
        ncol = int(rng.integers(1, 4))
        lines = []
        for _ in range(int(rng.integers(1, 4))):
            cells = [TOKENS[int(rng.integers(len(TOKENS)))] if rng.random() < 0.6 else
                     repr(float(rng.standard_normal() * 10.0 ** rng.integers(-8, 8)))
                     for _ in range(ncol)]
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


@pytest.mark.parametrize("text", [
    b"1,2\n\n3,4\n",  # a blank line
    b"1,2\r3,4\n",  # a bare CR
    b"1,2\n3\n",  # a short line
    b"1,2,3\n",  # a long line
    b'1,"2"\n',  # quotes
    b"1, 2\n",  # a space
    b"1,nan\n",  # not finite
    b"1,1e999\n",  # out of range
], ids=["blank", "cr", "short", "long", "quoted", "space", "nan", "overflow"])
def test_pieces_not_plain_are_handed_back(lib, text):
    assert lib.parse(text, 2, np.array([0, 1]), 2) is None


def test_skipped_fields_and_line_ends(lib):
    text = b"1,skip me,2\r\n3,x,4\n5,,6"  # CRLF, LF, no final newline; a field not read
    got = lib.parse(text, 3, np.array([1, -1, 0]), 2)
    assert got.tolist() == [[2.0, 4.0, 6.0], [1.0, 3.0, 5.0]]
    assert lib.parse(b'1,"a,b",2\n', 3, np.array([0, -1, 1]), 2) is None  # a quoted field
    assert lib.parse(b"", 2, np.array([0, 1]), 2).shape == (2, 0)


def test_threads_give_the_rows_of_one(lib):
    rng = np.random.default_rng(5)
    x = rng.standard_normal((3, 200_000))
    text = formatted(lib, list(x))
    assert len(text) > 2 << 20  # big enough to be cut into parts
    for threads in (2, 3, 7):
        assert np.array_equal(lib.parse(text, 3, np.arange(3), 3, threads=threads), x)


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


def test_a_job_gives_the_same_bytes_with_and_without_the_library(lib, use, tmp_path,
                                                                  monkeypatch):
    """Plain pieces, and a piece with a quoted cell and one with a blank line (handed to
    pyarrow), in one file: every output byte as without the library, dumps included."""
    model = rnea.load_robot("ur5")
    monkeypatch.setattr(tables, "CHUNK_BYTES", 1 << 16)
    X = write_trajectory(tmp_path / "traj.csv", model, 3000)
    text = (tmp_path / "traj.csv").read_text().splitlines(keepends=True)
    cells = text[1500].split(",")
    text[1500] = ",".join([cells[0], f'"{cells[1]}"'] + cells[2:])
    text.insert(2500, "\n")
    (tmp_path / "traj.csv").write_text("".join(text))
    calls = []
    parse = lib.parse

    def counting(*a, **k):
        got = parse(*a, **k)
        calls.append(got is not None)
        return got
    monkeypatch.setattr(lib, "parse", counting)
    outs = {}
    for name, library in (("with", lib), ("without", None)):
        use(library)
        run(["torques", "ur5", str(tmp_path / "traj.csv"), "-o", str(tmp_path / f"{name}.csv"),
             "--dump-dir", str(tmp_path / f"dump-{name}")])
        outs[name] = [(tmp_path / f"{name}.csv").read_bytes()] + [
            (tmp_path / f"dump-{name}" / f).read_bytes() for f in sorted(
                os.listdir(tmp_path / f"dump-{name}"))]
    assert calls.count(False) == 2 and calls.count(True) >= 3
    assert outs["with"] == outs["without"]
    tau = np.loadtxt(tmp_path / "with.csv", delimiter=",", skiprows=1)[:, 1:]
    n = model.n
    ref = rnea.inverse_dynamics(model, X[:, 1:1 + n], X[:, 1 + n:1 + 2 * n], X[:, 1 + 2 * n:],
                                compiled=False)
    assert np.allclose(tau, ref, rtol=0, atol=1e-9)


def test_errors_are_the_same_with_the_library(lib, use, tmp_path, monkeypatch):
    """A bad cell far into a file: the piece goes to pyarrow, and the message names the
    same line and column; no output is left."""
    model = rnea.load_robot("mr-3link")
    monkeypatch.setattr(tables, "CHUNK_BYTES", 1 << 15)
    write_trajectory(tmp_path / "traj.csv", model, 2000)
    lines = (tmp_path / "traj.csv").read_text().splitlines(keepends=True)
    lines[1700] = lines[1700].replace(lines[1700].split(",")[5], "oops", 1)
    (tmp_path / "traj.csv").write_text("".join(lines))
    messages = []
    for library in (lib, None):
        use(library)
        result = CliRunner().invoke(cli, ["torques", "mr-3link", str(tmp_path / "traj.csv"),
                                          "-o", str(tmp_path / "out.csv")])
        assert result.exit_code != 0
        messages.append(result.output)
    assert messages[0] == messages[1]
    assert "line 1701" in messages[0] and "column qd2" in messages[0], messages[0]
    assert not (tmp_path / "out.csv").exists()


def test_a_run_with_the_library_imports_neither_pyarrow_nor_polars(lib, tmp_path):
    model = rnea.load_robot("ur5")
    write_trajectory(tmp_path / "traj.csv", model, 100)
    code = ("import sys; from rnea.cli.main import cli\n"
            f"cli(['torques', 'ur5', {str(tmp_path / 'traj.csv')!r}, '-o', "
            f"{str(tmp_path / 'tau.csv')!r}], standalone_mode=False)\n"
            "print([m for m in ('pyarrow', 'polars', 'pandas') if m in sys.modules])")
    env = dict(os.environ, RNEA_CACHE_DIR=os.path.dirname(lib.path), RNEA_DEBUG_CACHE="1",
               RNEA_JIT="0")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, check=True)
    assert done.stdout.split() == ["[]"], done.stderr
    assert f"text I/O library loaded from {lib.path}" in done.stderr


def test_without_a_compiler_nothing_is_built_and_jobs_run(tmp_path, monkeypatch, use):
    monkeypatch.setenv("RNEA_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("CXX", "no-such-compiler-rnea")
    monkeypatch.setattr(textio, "_tried_build", False)
    monkeypatch.setattr(textio, "_loaded", None)
    monkeypatch.setattr(tables, "TEXTIO_BUILD_ROWS", 0)  # any job would build
    model = rnea.load_robot("mr-3link")
    write_trajectory(tmp_path / "traj.csv", model, 50)
    run(["torques", "mr-3link", str(tmp_path / "traj.csv"), "-o", str(tmp_path / "tau.csv")])
    assert textio.load() is None and not (tmp_path / "cache").exists()
    assert len((tmp_path / "tau.csv").read_text().splitlines()) == 51


def test_a_failed_build_is_remembered(tmp_path, monkeypatch):
    monkeypatch.setenv("RNEA_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CXX", "false")  # a compiler that fails
    monkeypatch.setattr(textio, "_tried_build", False)
    monkeypatch.setattr(textio, "_loaded", None)
    if not native.enabled():
        pytest.skip("the native libraries are off")
    assert textio.build() is None
    assert os.listdir(tmp_path) == [textio._file_name() + ".failed"]
    monkeypatch.setattr(textio, "_tried_build", False)  # as in a new process
    monkeypatch.setattr(textio, "_build_in", lambda *a: pytest.fail("built again"))
    assert textio.build() is None


def test_a_library_that_misreads_is_not_installed(tmp_path, monkeypatch):
    """The build's own check: a library whose numbers do not come back is refused."""
    if not HAVE_CXX or not native.enabled():
        pytest.skip("the text I/O library can't be built here")
    src = tmp_path / "bad.cpp"
    src.write_text(open(textio.SOURCE).read().replace("out[slot[j] * stride + row] = v;",
                                                      "out[slot[j] * stride + row] = v + 1;"))
    monkeypatch.setattr(textio, "SOURCE", str(src))
    monkeypatch.setenv("RNEA_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(textio, "_tried_build", False)
    monkeypatch.setattr(textio, "_loaded", None)
    assert textio.build() is None
    assert os.listdir(tmp_path / "cache") == [textio._file_name() + ".failed"]
