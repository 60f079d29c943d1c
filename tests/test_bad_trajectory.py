"""Bad trajectory tables: one line naming the file, the line/row and the column, exit 1, no
output written; and the harmless variations (BOM, CR, CRLF or mixed line ends, spaces,
gzip) accepted as they are. Lines and fields beyond the limit, and compressed bombs, are
refused in time and memory linear in what was read; out of memory names the table.
"""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import numpy as np
import pytest
from conftest import (
    PLANAR_TABLE_COMMANDS,
    assert_one_line_error,
    invoke,
    ok,
    planar_trajectory,
    snapshot,
    trajectory_text,
)

import rnea
from rnea.io import reader, writer

GOOD = None  # the clean trajectory text for mr-3link, built once


def good_text():
    global GOOD
    if GOOD is None:
        GOOD = trajectory_text(rnea.load_robot("mr-3link"), rows=6, seed=3)
    return GOOD


def lines_of(text):
    return text.splitlines()


def with_line(k, new):
    """The good text with line k (1-based; 1 is the header) replaced."""
    lines = lines_of(good_text())
    lines[k - 1] = new
    return "\n".join(lines) + "\n"


def with_cell(k, column, value):
    lines = lines_of(good_text())
    header = lines[0].split(",")
    cells = lines[k - 1].split(",")
    cells[header.index(column)] = value
    lines[k - 1] = ",".join(cells)
    return "\n".join(lines) + "\n"


def without_columns(*names):
    lines = [line.split(",") for line in lines_of(good_text())]
    keep = [j for j, h in enumerate(lines[0]) if h not in names]
    return "\n".join(",".join(row[j] for j in keep) for row in lines) + "\n"


def expected_output(text: str) -> str:
    """What `rnea torques mr-3link` writes for a clean trajectory text (via a file)."""
    Path("clean.csv").write_text(text)
    result = invoke(["torques", "mr-3link", "clean.csv"])
    assert result.exit_code == 0, result.stderr
    Path("clean.csv").unlink()
    return result.stdout


CASES = [
    ("empty-file", "", ["traj.csv", "empty input"]),
    ("only-blank-lines", "\n\n\n", ["traj.csv", "empty input"]),
    (
        "missing-one-column",
        lambda: without_columns("qd2"),
        ["traj.csv", "header", "missing column qd2"],
    ),
    (
        "missing-columns-all-named",
        lambda: without_columns("q3", "qd1", "qdd2"),
        ["traj.csv", "header", "missing columns q3, qd1, qdd2", "mr-3link (3 joints)"],
    ),
    (
        "wrong-names",
        lambda: with_line(1, "t,a,b,c,d,e,f,g,h,i"),
        ["missing columns q1, q2, q3, qd1, qd2, qd3, qdd1, qdd2, qdd3"],
    ),
    (
        "duplicate-column",
        lambda: with_line(1, "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,q2"),
        ["traj.csv", "header", "duplicate column name 'q2' (columns 3 and 10)"],
    ),
    (
        "duplicate-after-strip",
        lambda: with_line(1, "t,q1, q1,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3"),
        ["header", "duplicate column name 'q1'"],
    ),
    (
        "non-numeric",
        lambda: with_cell(4, "qd2", "fast"),
        ["traj.csv", "line 4 (row 3), column qd2", "expected a number, got 'fast'"],
    ),
    (
        "empty-cell",
        lambda: with_cell(6, "qdd3", ""),
        ["line 6 (row 5), column qdd3", "cell is empty"],
    ),
    ("comma-decimal", lambda: with_cell(2, "q1", '"0,5"'), ["line 2 (row 1), column q1", "'0,5'"]),
    (
        "nan",
        lambda: with_cell(5, "q2", "nan"),
        ["traj.csv", "line 5 (row 4), column q2", "not finite", "--allow-nan"],
    ),
    (
        "NaN-capitals",
        lambda: with_cell(3, "qd1", "NaN"),
        ["line 3 (row 2), column qd1", "not finite"],
    ),
    (
        "inf",
        lambda: with_cell(7, "qdd1", "inf"),
        ["line 7 (row 6), column qdd1", "inf", "not finite"],
    ),
    (
        "minus-infinity",
        lambda: with_cell(2, "q3", "-Infinity"),
        ["line 2 (row 1), column q3", "not finite"],
    ),
    ("overflow", lambda: with_cell(4, "q1", "1e400"), ["line 4 (row 3), column q1", "not finite"]),
    (
        "ragged-short",
        lambda: with_line(5, "0.04,1,2"),
        ["traj.csv", "line 5", "expected 10 fields like the header, got 3"],
    ),
    ("ragged-long", lambda: with_line(3, good_text().splitlines()[2] + ",7"), ["line 3", "got 11"]),
    (
        "blank-lines-count",
        lambda: (
            good_text()
            .replace("\n", "\n\n", 2)
            .replace(lines_of(good_text())[4], lines_of(good_text())[4][:-1] + "x")
        ),
        ["line 7 (row 4)", "expected a number"],
    ),
    ("binary", "\x00\x01\x02,\x03\n\x04\n", ["traj.csv"]),
]


@pytest.mark.parametrize(("text", "fragments"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_trajectory_file(fails, text, fragments):
    text = text() if callable(text) else text
    Path("traj.csv").write_text(text, encoding="utf-8", newline="")
    fails(["torques", "mr-3link", "traj.csv", "-o", "OUT"], *fragments)


@pytest.mark.parametrize(
    ("text", "fragments"),
    [c[1:] for c in CASES[:3] + CASES[7:9]],
    ids=[c[0] for c in CASES[:3] + CASES[7:9]],
)
def test_bad_trajectory_on_stdin(fails, text, fragments):
    """The same errors on stdin name <stdin> (and the same line numbers)."""
    text = text() if callable(text) else text
    fragments = [f.replace("traj.csv", "<stdin>") for f in fragments]
    fails(["torques", "mr-3link", "-", "-o", "OUT"], *fragments, input=text)


def test_bad_gzip_input(fails, workdir):
    Path("traj.csv.gz").write_bytes(gzip.compress(with_cell(4, "qd2", "fast").encode()))
    fails(
        ["torques", "mr-3link", "traj.csv.gz", "-o", "OUT"],
        "traj.csv.gz",
        "line 4 (row 3), column qd2",
        "'fast'",
    )
    Path("truncated.csv.gz").write_bytes(gzip.compress(good_text().encode() * 50)[:300])
    fails(
        ["torques", "mr-3link", "truncated.csv.gz", "-o", "OUT"], "truncated.csv.gz", "cannot read"
    )
    Path("plain.csv.gz").write_text(good_text())
    fails(
        ["torques", "mr-3link", "plain.csv.gz", "-o", "OUT"], "plain.csv.gz", "not gzip-compressed"
    )
    Path("zipped.csv").write_bytes(gzip.compress(good_text().encode()))
    fails(["torques", "mr-3link", "zipped.csv", "-o", "OUT"], "zipped.csv", "does not end in .gz")


def big_text(rows: int, last: str | None = None) -> str:
    """A long valid trajectory (the good rows repeated), optionally with a bad last line."""
    body = "".join(line + "\n" for line in lines_of(good_text())[1:])
    reps = rows // 6 + 1
    text = lines_of(good_text())[0] + "\n" + body * reps
    return text + (last + "\n" if last else "")


@pytest.mark.parametrize(
    ("last", "fragments"),
    [
        ("1,2,3", ["got 3"]),
        ("0.5,1,2,3,4,5,nan,7,8,9", ["column qd3", "not finite"]),
    ],
    ids=["ragged", "nan"],
)
def test_error_far_into_a_long_file_writes_nothing(fails, monkeypatch, last, fragments):
    """A bad row after the first chunk (16 MB) was read, computed and written to the
    temporary file: the temporary goes, the target is not created or stays as it was."""
    from rnea.io.writer import TableWriter

    partial = []
    abort = TableWriter.abort

    def recording_abort(self):
        partial.append(os.path.getsize(self._tmp) if self._tmp else 0)
        abort(self)

    monkeypatch.setattr(TableWriter, "abort", recording_abort)
    monkeypatch.setattr(writer, "WRITE_BATCH_VALUES", 1)  # each chunk written as it comes
    rows = 100_000
    Path("traj.csv").write_text(big_text(rows, last))
    assert Path("traj.csv").stat().st_size > 16 << 20
    line = rows // 6 * 6 + 6 + 2
    fails(["torques", "mr-3link", "traj.csv", "-o", "OUT"], f"line {line}", *fragments)
    assert len(partial) == 2
    assert min(partial) > 1 << 20


def test_dumps_are_atomic_too(fails, workdir):
    Path("traj.csv").write_text(with_cell(6, "q1", "oops"))
    (workdir / "dumps").mkdir()
    (workdir / "dumps" / "twists.csv").write_text("old twists\n")
    fails(
        ["torques", "mr-3link", "traj.csv", "-o", "OUT", "--dump-dir", "dumps"],
        "line 6 (row 5), column q1",
    )
    # A dump directory the failed run would have created is not left behind either.
    fails(
        ["torques", "mr-3link", "traj.csv", "-o", "OUT", "--dump-dir", "newdumps"],
        "line 6 (row 5), column q1",
    )
    assert not (workdir / "newdumps").exists()


def test_allow_nan_lets_them_through(workdir):
    text = with_cell(5, "q2", "nan")
    lines = text.splitlines()
    lines[2] = lines[2].rsplit(",", 1)[0] + ",-inf"  # qdd3 of row 2
    Path("traj.csv").write_text("\n".join(lines) + "\n")
    result = invoke(["torques", "mr-3link", "traj.csv", "--allow-nan"])
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""
    out = np.loadtxt(result.stdout.splitlines()[1:], delimiter=",")
    assert out.shape == (6, 4)
    assert np.isnan(out[3, 1:]).all()  # q2 = nan reaches every torque
    assert not np.isfinite(out[1, 1:]).all()  # qdd3 = -inf
    assert np.isfinite(out[[0, 2, 4, 5]]).all()


def test_header_only_gives_a_valid_empty_table(workdir):
    header = lines_of(good_text())[0]
    for text in (header, header + "\n", header + "\r\n", "\ufeff" + header + "\n"):
        Path("traj.csv").write_text(text, newline="")
        result = invoke(["torques", "mr-3link", "traj.csv", "-o", "out.csv"])
        assert result.exit_code == 0, result.stderr
        assert Path("out.csv").read_text() == "t,tau1,tau2,tau3\n"
    result = invoke(["torques", "mr-3link", "-"], input="q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3\n")
    assert result.exit_code == 0
    assert result.stdout == "tau1,tau2,tau3\n"


def _bom(t):
    return "\ufeff" + t


def _crlf(t):
    return t.replace("\n", "\r\n")


def _spaces(t):
    spaced = (" , ".join(f" {c}\t" for c in line.split(",")) for line in t.splitlines())
    return "\n".join(spaced) + "\n"


@pytest.mark.parametrize(
    "variant",
    [
        _bom,
        _crlf,
        _spaces,
        lambda t: _bom(_crlf(_spaces(t))),
        lambda t: t.rstrip("\n"),  # no newline at the end
        lambda t: t.replace("\n", "\n\n"),  # blank lines
    ],
    ids=["bom", "crlf", "spaces", "all-three", "no-final-newline", "blank-lines"],
)
def test_harmless_variations_are_accepted(workdir, variant):
    expected = expected_output(good_text())
    Path("traj.csv").write_text(variant(good_text()), encoding="utf-8", newline="")
    result = invoke(["torques", "mr-3link", "traj.csv"])
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""
    assert result.stdout == expected


def test_gzip_input_file_and_stdin(workdir):
    expected = expected_output(good_text())
    data = gzip.compress(_crlf(_bom(good_text())).encode())
    Path("traj.csv.gz").write_bytes(data)
    for args, stdin in ((["traj.csv.gz"], None), (["-"], data), ([], data)):
        result = invoke(["torques", "mr-3link", *args], input=stdin)
        assert result.exit_code == 0, result.stderr
        assert result.stdout == expected


def test_stdin_copy_is_removed(workdir, monkeypatch, tmp_path_factory):
    """stdin is spooled to a temporary file to locate errors; no run leaves it behind."""
    spool = tmp_path_factory.mktemp("spool")
    monkeypatch.setenv("TMPDIR", str(spool))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    for text in ("", without_columns("q1"), with_cell(3, "q1", "x"), good_text()):
        invoke(["torques", "mr-3link", "-", "-o", "out.csv"], input=text)
    assert snapshot(spool) == {}


# ---------------------------------------------------------------------------------------
# Line ends: CR, LF, CRLF and mixed


@pytest.mark.parametrize("command", PLANAR_TABLE_COMMANDS, ids=lambda c: c[0])
def test_every_line_end_gives_every_row(workdir, parser, command):
    Path("lf.csv").write_text(planar_trajectory(15))
    ref = ok([*command, "lf.csv"]).stdout
    assert ref.count("\n") == 16
    text = planar_trajectory(15)
    lines = text.splitlines()
    variants = {
        "cr": "\r".join(lines) + "\r",
        "crlf": "\r\n".join(lines) + "\r\n",
        "cr-header-lf-rows": lines[0] + "\r" + "\n".join(lines[1:]) + "\n",
        "mixed": "".join(line + ("\r", "\n", "\r\n")[k % 3] for k, line in enumerate(lines)),
        "cr-no-final": "\r".join(lines),
    }
    for name, body in variants.items():
        Path(f"{name}.csv").write_bytes(body.encode())
        assert ok([*command, f"{name}.csv"]).stdout == ref, name


def test_cr_only_big_file_through_the_core_and_pyarrow(workdir, parser, monkeypatch):
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 16)  # many pieces, cut at CRs
    body = planar_trajectory(3000).replace("\n", "\r")
    Path("cr.csv").write_bytes(body.encode())
    Path("lf.csv").write_text(planar_trajectory(3000))
    ok(["torques", "planar-2r", "cr.csv", "-o", "a.csv"])
    ok(["torques", "planar-2r", "lf.csv", "-o", "b.csv"])
    assert Path("a.csv").read_bytes() == Path("b.csv").read_bytes()
    assert Path("a.csv").read_text().count("\n") == 3001


def test_cr_100k_rows_read_whole(workdir):
    Path("cr.csv").write_bytes(planar_trajectory(100_000).replace("\n", "\r").encode())
    ok(["gravity", "planar-2r", "cr.csv", "-o", "g.csv"])
    assert Path("g.csv").read_text().count("\n") == 100_001


@pytest.mark.parametrize("eol", ["\r", "\r\n", "\n"])
def test_line_numbers_stay_right_with_any_line_end(fails, parser, eol):
    lines = planar_trajectory(6).splitlines()
    lines[4] = lines[4].replace(lines[4].split(",")[3], "oops", 1)
    Path("bad.csv").write_bytes((eol.join(lines) + eol).encode())
    fails(["torques", "planar-2r", "bad.csv", "-o", "OUT"], "bad.csv", "line 5", "qd1", "oops")


def test_a_quoted_cell_with_a_line_end_names_its_first_line(fails, parser):
    lines = planar_trajectory(5).splitlines()
    cells = lines[3].split(",")
    cells[2] = '"1\n2"'
    lines[3] = ",".join(cells)
    Path("q.csv").write_text("\n".join(lines) + "\n")
    fails(["torques", "planar-2r", "q.csv", "-o", "OUT"], "q.csv", "line 4", "q2")


# ---------------------------------------------------------------------------------------
# Long fields and lines, compressed bombs


def test_a_header_field_over_128_kib_is_one_line(fails):
    Path("h.csv").write_text("t," + "q" * 200_000 + "\n1,2\n")
    fails(["torques", "planar-2r", "h.csv", "-o", "OUT"], "h.csv", "header", "missing")


def test_a_cell_over_128_kib_is_one_line(fails, parser):
    lines = planar_trajectory(4).splitlines()
    cells = lines[2].split(",")
    cells[1] = "9" * 200_000 + "x"
    lines[2] = ",".join(cells)
    Path("c.csv").write_text("\n".join(lines) + "\n")
    fails(["torques", "planar-2r", "c.csv", "-o", "OUT"], "c.csv", "line 3", "q1")


@pytest.mark.parametrize("where", ["header", "data"])
def test_a_line_over_the_limit_names_the_file_and_line(fails, monkeypatch, parser, where):
    monkeypatch.setattr(reader, "MAX_LINE_BYTES", 2000)
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 12)
    lines = planar_trajectory(40).splitlines()
    if where == "header":
        lines[0] += "," + "x" * 3000
    else:
        lines[30] = lines[30] + " " * 3000
    Path("long.csv").write_text("\n".join(lines) + "\n")
    fails(
        ["torques", "planar-2r", "long.csv", "-o", "OUT"],
        "long.csv",
        "line 1:" if where == "header" else "line 31:",
        "longer than 2000 bytes",
    )


class CountingGzip(gzip.GzipFile):
    """A gzip reader that counts the bytes it decompresses (all instances together)."""

    decompressed = 0

    def read(self, size=-1):
        data = super().read(size)
        CountingGzip.decompressed += len(data)
        return data

    def read1(self, size=-1):
        data = super().read1(size)
        CountingGzip.decompressed += len(data)
        return data


def test_a_gzip_of_zeros_is_refused_after_a_few_lines_worth(fails, monkeypatch):
    """64 MiB of zeros in a 64 kB gzip: refused at the line limit (1 MiB) having
    decompressed a piece or two (4 MiB each), never the whole stream."""
    Path("z.csv.gz").write_bytes(gzip.compress(b"q1,q2\n" + b"\0" * (64 << 20), 9))
    monkeypatch.setattr(CountingGzip, "decompressed", 0)
    monkeypatch.setattr(gzip, "GzipFile", CountingGzip)
    fails(["gravity", "planar-2r", "z.csv.gz", "-o", "OUT"], "z.csv.gz", "line 2", "longer than")
    assert 0 < CountingGzip.decompressed <= (64 << 20) // 4


def test_an_endless_header_line_is_refused_quickly(fails):
    Path("e.csv.gz").write_bytes(gzip.compress(b"q" * (64 << 20), 9))
    fails(["gravity", "planar-2r", "e.csv.gz", "-o", "OUT"], "e.csv.gz", "line 1", "longer than")


def test_a_long_line_is_read_in_linear_time(workdir, monkeypatch):
    """A line just under the limit, in pieces of 1 kB: the buffer grows by doubling, so the
    bytes scanned for line ends stay a small multiple of the file's (growing by a piece at
    a time would scan the line a thousand times)."""
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 10)  # the line spans a thousand reads
    lines = planar_trajectory(5).splitlines()
    lines[3] += " " * (reader.MAX_LINE_BYTES - len(lines[3]) - 10)
    Path("l.csv").write_text("\n".join(lines) + "\n")
    scanned = []
    check = reader.TableReader._check_line_lengths

    def counted(self, buf, lo, hi, offset):
        scanned.append(hi - lo)
        return check(self, buf, lo, hi, offset)

    monkeypatch.setattr(reader.TableReader, "_check_line_lengths", counted)
    ok(["gravity", "planar-2r", "l.csv", "-o", "g.csv"])
    assert Path("g.csv").read_text().count("\n") == 6
    assert 0 < sum(scanned) <= 4 * Path("l.csv").stat().st_size


# ---------------------------------------------------------------------------------------
# Messages: plain numbers, out of memory


def test_a_time_message_shows_plain_numbers(fails):
    text = "t,tau1,tau2\n0,1,1\n0.5,1,1\n0.5,1,1\n"
    Path("s.csv").write_text(text)
    line = fails(
        ["simulate", "planar-2r", "s.csv", "--q0", "0,0", "-o", "OUT"], "s.csv", "0.5 after 0.5"
    )
    assert "np." not in line


def test_out_of_memory_names_the_input(workdir, monkeypatch):
    Path("in.csv").write_text(planar_trajectory(50))

    def oom(*a, **k):
        raise MemoryError

    monkeypatch.setattr(reader.TableReader, "_pieces", oom)
    assert_one_line_error(
        invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv"]), "in.csv: out of memory"
    )


@pytest.mark.parametrize("where", ["table", "kernel"])
def test_out_of_memory_after_the_reader_names_the_table(workdir, monkeypatch, where):
    """Out of memory while the rows are made (jobs/table.py) or computed, after the reader
    closed, names the table as the readers' own out-of-memory errors do."""
    from rnea.jobs import table, torques

    def no_memory(*args, **kwargs):
        raise MemoryError

    if where == "table":
        monkeypatch.setattr(table, "Rows", no_memory)
    else:
        monkeypatch.setattr(torques.dynamics, "inverse_dynamics", no_memory)
    Path("traj.csv").write_bytes(
        (Path(__file__).parents[1] / "examples" / "ur5_trajectory.csv").read_bytes()
    )
    r = invoke(["torques", "ur5", "traj.csv", "-o", "tau.csv"])
    assert assert_one_line_error(r, "out of memory") == "rnea: error: traj.csv: out of memory"
    assert not Path("tau.csv").exists()
    if where == "table":  # every command's rows; stdin named as it is elsewhere
        r = invoke(["gravity", "ur5", "-", "-o", "g.csv"], input=Path("traj.csv").read_text())
        print(assert_one_line_error(r, "<stdin>: out of memory"))
    assert reader.used_inputs is None
    assert reader.open_inputs == []
