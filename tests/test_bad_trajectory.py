"""Bad trajectory tables: one line naming the file, the line/row and the column, exit 1, no
output written; and the harmless variations (BOM, CRLF, spaces, gzip) accepted as they are.
"""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import numpy as np
import pytest
from conftest import invoke, snapshot, trajectory_text

import rnea
from rnea.io import writer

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
