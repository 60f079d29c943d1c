"""Shared test helpers: CSV tables in and out, running the CLI, and the bad-input fixtures.

``fails(args, *fragments)`` runs ``rnea`` in-process (click's CliRunner) in a scratch
directory and asserts what every bad input must give: exit status 1, exactly one line on
stderr, ``rnea: error: ...``, containing every fragment (the file and the place), no
traceback, and not one byte changed in the directory (no output file appeared, an existing
one is untouched, no temporary file is left).
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import rnea
from rnea.cli.main import cli
from rnea.jobs.plan import Robot
from rnea.trajectory import sine_trajectory, trajectory_header
from rnea.trajectory import write_csv as write_csv_table


def planar_2r_closed_form(q, qd, qdd, L1, L2, m1, m2, g, cos=np.cos, sin=np.sin):
    """(tau1, tau2) of the planar 2R arm with point masses: the seed's closed form, checked in
    NOTES.md; gravity g along -y. q, qd, qdd: pairs of numbers, numpy arrays or sympy
    expressions (with cos, sin from sympy)."""
    (q1, q2), (d1, d2), (a1, a2) = q, qd, qdd
    c2, s2 = cos(q2), sin(q2)
    tau1 = (
        (m1 * L1**2 + m2 * (L1**2 + 2 * L1 * L2 * c2 + L2**2)) * a1
        + m2 * (L1 * L2 * c2 + L2**2) * a2
        - m2 * L1 * L2 * s2 * (2 * d1 * d2 + d2**2)
        + (m1 + m2) * g * L1 * cos(q1)
        + m2 * g * L2 * cos(q1 + q2)
    )
    tau2 = (
        m2 * (L1 * L2 * c2 + L2**2) * a1
        + m2 * L2**2 * a2
        + m2 * L1 * L2 * s2 * d1**2
        + m2 * g * L2 * cos(q1 + q2)
    )
    return tau1, tau2


def snapshot(root) -> dict:
    """Every file under ``root``: relative path -> bytes (directories as None)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for d in dirnames:
            out[os.path.relpath(os.path.join(dirpath, d), root)] = None
        for f in filenames:
            p = os.path.join(dirpath, f)
            out[os.path.relpath(p, root)] = Path(p).read_bytes()
    return out


def write_csv(path, header, rows) -> str:
    """A CSV table; numbers as their shortest round-trip text, strings as given."""

    def cell(x):
        return x if isinstance(x, str) else repr(float(x))

    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(
            [
                [cell(x) for x in row]
                for row in (rows if isinstance(rows, list) else np.atleast_2d(rows))
            ]
        )
    return str(path)


def read_csv(path_or_text):
    """(header, float array (rows, columns)) of a CSV file, or of CSV text."""
    text = Path(path_or_text).read_text() if "\n" not in str(path_or_text) else str(path_or_text)
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array(rows[1:], dtype=float).reshape(len(rows) - 1, len(rows[0]))


def rnea_cli(*args, input=None):
    """Run the CLI in-process and require success."""
    result = CliRunner().invoke(cli, [str(a) for a in args], input=input, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result


def invoke(args, input=None):
    """Run the CLI in-process; an exception other than SystemExit fails the test."""
    result = CliRunner().invoke(cli, [str(a) for a in args], input=input)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(
            f"rnea {' '.join(map(str, args))} raised "
            f"{type(result.exception).__name__}: {result.exception}"
        ) from result.exception
    return result


def assert_one_line_error(result, *fragments) -> str:
    """The line on stderr, after checking the status, the form and the fragments."""
    assert result.exit_code == 1, (result.exit_code, result.stderr)
    assert "Traceback" not in result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, lines
    line = lines[0]
    assert line.startswith("rnea: error: "), line
    for fragment in fragments:
        assert fragment in line, f"{fragment!r} not in {line!r}"
    return line


def trajectory_text(model, rows: int = 5, seed: int = 0, time: bool = True, eol="\n") -> str:
    """A valid CSV trajectory for ``model``: t, q1..qn, qd1..qdn, qdd1..qddn (the shared
    sine generator, :func:`rnea.trajectory.sine_trajectory`)."""
    t, q, qd, qdd = sine_trajectory(model.n, rows, seed=seed)
    header = trajectory_header(model.n)
    data = np.column_stack([t, q, qd, qdd])
    if not time:
        header, data = header[1:], data[:, 1:]
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in data]
    return eol.join(lines) + eol


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A scratch directory, made the current one (error messages then name short paths)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def mr3():
    return rnea.load_robot("mr-3link")


@pytest.fixture
def fails(workdir):
    """fails(args, *fragments, input=None) -> the error line; see the module docstring.

    An ``"OUT"`` in ``args`` is run twice: as a file that does not exist (it must not
    appear) and as an existing file (it must stay byte-identical).
    """

    def check(args, *fragments, input=None):
        if "OUT" not in args:
            before = snapshot(workdir)
            line = assert_one_line_error(invoke(args, input), *fragments)
            assert snapshot(workdir) == before
            return line
        Path("existing.csv").write_bytes(b"t,tau1\n0,1.5\n")
        line = None
        for out in ("new.csv", "existing.csv"):
            before = snapshot(workdir)
            result = invoke([out if a == "OUT" else a for a in args], input)
            line = assert_one_line_error(result, *fragments)
            assert result.stdout == ""
            assert snapshot(workdir) == before
        return line

    return check


@dataclass(frozen=True)
class DyingRobot(Robot):
    """A robot whose first ``deaths`` uses, across all processes, kill the process (a pool
    worker or a Dask worker) using it; marker files in ``markers`` count them. A worker
    lost mid-task, on demand, for the batch and Dask tests."""

    markers: str = ""
    deaths: int = 0

    def model(self):
        for k in range(self.deaths):
            try:
                os.close(
                    os.open(
                        os.path.join(self.markers, f"death-{k}"),
                        os.O_CREAT | os.O_EXCL | os.O_WRONLY,
                    )
                )
            except FileExistsError:
                continue
            os._exit(1)
        return super().model()


def write_trajectory(path, rows, seed, n=3):
    """A seeded trajectory table (t, q, qd, qdd) of the shared sine generator
    (:func:`rnea.trajectory.sine_trajectory`), as CSV or Parquet."""
    t, q, qd, qdd = sine_trajectory(n, rows, seed=seed)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if str(path).endswith(".parquet"):
        import pyarrow as pa
        import pyarrow.parquet as pq

        data = np.column_stack([t, q, qd, qdd])
        header = trajectory_header(n)
        pq.write_table(pa.table({h: data[:, j] for j, h in enumerate(header)}), path)
    else:
        write_csv_table(path, t, q, qd, qdd)
    return path
