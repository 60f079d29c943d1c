"""Shared test helpers: CSV tables in and out, running the CLI, and the bad-input fixtures.

``fails(args, *fragments)`` runs ``rnea`` in-process (click's CliRunner) in a scratch
directory and asserts what every bad input must give: exit status 1, exactly one line on
stderr, ``rnea: error: ...``, containing every fragment (the file and the place), no
traceback, and not one byte changed in the directory (no output file appeared, an existing
one is untouched, no temporary file is left).
"""

from __future__ import annotations

import csv
import fcntl
import io
import json
import os
import shutil
import struct
import subprocess
import sys
import termios
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

import rnea
from rnea.cli.main import cli
from rnea.io import codec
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


def run(*args, input=None):
    """:func:`invoke` with the arguments spread: ``run("torques", "ur5", path)``."""
    return invoke(list(args), input)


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


def joint(prefix, n) -> list:
    """The column names prefix1..prefixn: ``joint("qd", 3)`` is qd1, qd2, qd3."""
    return [f"{prefix}{i}" for i in range(1, n + 1)]


def write_log(path, t, q, qd, qdd, tau, prefix="tau_meas", fmt="%.18e") -> str:
    """A log as ``rnea identify`` reads it, as CSV: t, q, qd, qdd of the n joints and the
    measured torques prefix1..prefixn, numbers written with ``fmt``."""
    n = np.shape(q)[1]
    header = ["t", *joint("q", n), *joint("qd", n), *joint("qdd", n), *joint(prefix, n)]
    data = np.column_stack([t, q, qd, qdd, tau])
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt=fmt)
    return str(path)


def in_degrees(model, x) -> np.ndarray:
    """Rows ``x`` (rows, n) of joint values with the angles (revolute and helical joints)
    in degrees; prismatic joints' values as they are."""
    out = np.array(x, dtype=float)
    for j, k in enumerate(model.kinds):
        if k in ("revolute", "helical"):
            out[:, j] = np.degrees(out[:, j])
    return out


def in_radians(model, x) -> np.ndarray:
    """The inverse of :func:`in_degrees`."""
    out = np.array(x, dtype=float)
    for j, k in enumerate(model.kinds):
        if k in ("revolute", "helical"):
            out[:, j] = np.radians(out[:, j])
    return out


def table_columns(path) -> dict:
    """{column name: values} of a CSV table."""
    header, values = read_csv(path)
    return {c: values[:, i] for i, c in enumerate(header)}


def chain_robot(directory, seed, kinds=("revolute", "prismatic", "revolute", "helical")):
    """(file, model) of a random chain of the joint ``kinds``, written as chain.yaml."""
    from random_chains import random_chain

    path = Path(directory) / "chain.yaml"
    path.write_text(yaml.safe_dump(random_chain(seed, len(kinds), kinds).to_dict()))
    return str(path), rnea.load_robot(str(path))


def link_error(directory, items: dict, robot="mr-3link") -> str:
    """The one-line error of ``robot``'s file with ``items`` set on its links[1], loaded
    as bad.yaml in ``directory``."""
    d = rnea.load_robot(robot).to_dict()
    d["links"][1].update(items)
    path = Path(directory) / "bad.yaml"
    path.write_text(yaml.safe_dump(d))
    with pytest.raises(rnea.RobotError) as info:
        rnea.load_robot(str(path))
    message = str(info.value)
    assert "\n" not in message, message
    return message


def file_tree(root) -> dict:
    """Relative path -> bytes for every file below ``root`` (hidden ones included)."""
    root = Path(root)
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def robot_error(d) -> str:
    """The one-line error of the robot description ``d`` (a dict) read as robot.yaml."""
    with pytest.raises(rnea.RobotError) as info:
        rnea.from_dict(d, "robot.yaml")
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith("robot.yaml: ")
    return text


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


#: The CLI as a real process (signals, pipes, file descriptors), whatever is on PATH.
RUN = [sys.executable, "-c", "from rnea.cli.main import main; main()"]

#: The installed ``rnea`` command, as a shell pipeline runs it (the module where none is).
RNEA = [sys.executable, "-m", "rnea.cli.main"] if shutil.which("rnea") is None else ["rnea"]


def ok(args, input=None):
    """Run the CLI in-process (:func:`invoke`) and require exit status 0."""
    result = invoke([str(a) for a in args], input)
    assert result.exit_code == 0, result.output
    return result


def temporaries(root) -> list:
    """The temporary files and directories of rnea's (outputs in progress, spooled copies
    of stdin or of a pipe) left anywhere under ``root``."""
    markers = (".rnea-", "rnea-part-", "rnea-stdin", "rnea-input")
    found = []
    for dirpath, dirnames, filenames in os.walk(root):  # names only: a FIFO is never opened
        for name in dirnames + filenames:
            if any(m in name for m in markers):
                found.append(os.path.relpath(os.path.join(dirpath, name), root))
    return sorted(found)


def wait_until(condition, process=None, deadline: float = 120.0) -> bool:
    """Poll ``condition()`` until it holds (True) or, a guard against a hang only, until
    ``process`` ends or ``deadline`` seconds pass (False). Between polls it waits on the
    process (or an event nobody sets), so an ending process is seen at once."""
    pause = threading.Event()
    for _ in range(int(deadline / 0.005)):
        if condition():
            return True
        if process is not None:
            try:
                process.wait(0.005)
            except subprocess.TimeoutExpired:
                continue
            return bool(condition())
        pause.wait(0.005)
    return bool(condition())


def pipe_bytes(f) -> int:
    """The bytes waiting in the pipe ``f`` (a file object or descriptor of either end)."""
    fd = f if isinstance(f, int) else f.fileno()
    return struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]


PLANAR = rnea.load_robot("planar-2r")

#: The table commands that read a planar-2r trajectory (t, q, qd, qdd, and tau for forward).
PLANAR_TABLE_COMMANDS = [
    ["torques", "planar-2r"],
    ["mass-matrix", "planar-2r"],
    ["gravity", "planar-2r"],
    ["bias", "planar-2r"],
    ["tip-forces", "planar-2r", "--ftip", "0", "0", "0", "1", "2", "0"],
    ["forward", "planar-2r"],
    ["derive", "--robot", "planar-2r"],
    ["derivatives", "planar-2r"],
    ["regressor", "planar-2r"],
]


def planar_trajectory(rows=15, seed=0, eol="\n") -> str:
    """t, q, qd, qdd and tau columns for planar-2r (every table command takes it), as CSV
    text with lines ending in ``eol``."""
    rng = np.random.default_rng(seed)
    header = ["t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1", "tau2"]
    data = np.column_stack([np.arange(rows) * 0.01, rng.uniform(-2, 2, (rows, 8))])
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in data]
    return eol.join(lines) + eol


@pytest.fixture(params=["core", "pyarrow"])
def parser(request, monkeypatch):
    """Both CSV paths: the compiled core's codec, and pyarrow (the core handing every piece
    back, as it does with a piece that is not plain)."""
    if request.param == "pyarrow":
        monkeypatch.setattr(codec, "parse", lambda *args, **kwargs: None)
        monkeypatch.setattr(codec, "parse_blocks", lambda *args, **kwargs: None)
    return request.param


@pytest.fixture(scope="session")
def big_trajectory(tmp_path_factory):
    """150k rows of mr-3link (26 MB, two chunks): long enough that a pipe fills and a run
    can be interrupted while it writes."""
    model = rnea.load_robot("mr-3link")
    block = trajectory_text(model, rows=1000, seed=1, time=False)
    header, body = block.split("\n", 1)
    path = tmp_path_factory.mktemp("big") / "big.csv"
    with open(path, "w") as f:
        f.write(header + "\n")
        for _ in range(150):
            f.write(body)
    return path


EYE = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"


def one_link(mass="1.0", extra="") -> str:
    """A robot file of one revolute link of ``mass`` (YAML text), ``extra`` before it."""
    return (
        f"{extra}links:\n  - M: {EYE}\n    A: [0, 0, 1, 0, 0, 0]\n    mass: {mass}\n"
        "    inertia: [0.1, 0.1, 0.1]\n"
    )


def named_robot(workdir, joint_names, link_names=None, name="arm") -> str:
    """arm.yaml in ``workdir``: a chain of revolute joints with these names (and links')."""
    links = "".join(
        f"  - M: [[1, 0, 0, {0.3 * (k + 1)}], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
        f"    S: [0, 0, 1, 0, {-0.3 * (k + 1) * 0}, 0]\n    mass: 1.0\n"
        f"    inertia: [0.01, 0.01, 0.01]\n    joint: {json.dumps(j)}\n"
        + (f"    name: {json.dumps(link_names[k])}\n" if link_names else "")
        for k, j in enumerate(joint_names)
    )
    (workdir / "arm.yaml").write_text(f"name: {json.dumps(name)}\nlinks:\n{links}")
    return "arm.yaml"


def hostile_urdf(names) -> str:
    """A chain of len(names) revolute joints whose link and joint names end in ``names``,
    every character other than a letter or digit written as an XML character reference."""

    def attr(s):
        return "".join(c if c.isalnum() else f"&#{ord(c)};" for c in s)

    link_names = ["Lbase"] + [f"L{k + 1}{s}" for k, s in enumerate(names)]
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" '
        'ixz="0" iyz="0"/></inertial>'
    )
    parts = [f'<robot name="{attr("robot:#1 - x")}">']
    parts += [f'<link name="{attr(name)}">{inertial}</link>' for name in link_names]
    for k, s in enumerate(names):
        parts.append(
            f'<joint name="{attr(f"J{k}{s}")}" type="revolute">'
            f'<parent link="{attr(link_names[k])}"/>'
            f'<child link="{attr(link_names[k + 1])}"/><origin xyz="0 0 0.1"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" '
            'velocity="1"/></joint>'
        )
    return "".join(parts) + "</robot>"
