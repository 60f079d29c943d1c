"""Issue 20, hardening of input and output: line ends, pipes, colliding outputs, a commit
that fails half-way, broken pipes, unreadable directories, long lines, signals, messages.

Each test reproduces one item of the issue, on every command it concerns.
"""

from __future__ import annotations

import gzip
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import invoke, snapshot

import rnea
from rnea.io import outputs, reader, writer
from rnea.kernel import core

PLANAR = rnea.load_robot("planar-2r")
RUN = [sys.executable, "-c", "from rnea.cli.main import main; main()"]

#: (command arguments before the input, whether it needs a time column); torques-like
#: table commands that read a trajectory of t, q, qd, qdd (plus tau, for forward).
TABLE_COMMANDS = [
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


def trajectory(rows=15, seed=0, eol="\n") -> str:
    """t, q, qd, qdd and tau columns for planar-2r (every table command takes it)."""
    rng = np.random.default_rng(seed)
    header = ["t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1", "tau2"]
    data = np.column_stack([np.arange(rows) * 0.01, rng.uniform(-2, 2, (rows, 8))])
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in data]
    return eol.join(lines) + eol


def ok(args, input=None):
    r = invoke([str(a) for a in args], input)
    assert r.exit_code == 0, r.output
    return r


def one_line(r, code=1, *fragments):
    assert r.exit_code == code, (r.exit_code, r.output)
    assert "Traceback" not in r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1, lines
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


def temporaries(root) -> list:
    return [p for p in snapshot(root) if ".rnea-" in p or "rnea-stdin" in p or "rnea-input" in p]


@pytest.fixture(params=["core", "pyarrow"])
def parser(request, monkeypatch):
    """Both CSV paths: the compiled core's codec, and pyarrow (the core handing every piece
    back, as it does with a piece that is not plain)."""
    if request.param == "pyarrow":
        monkeypatch.setattr(core, "parse", lambda *args, **kwargs: None)
    return request.param


# ---------------------------------------------------------------------------------------
# 1. CR, LF, CRLF and mixed line ends


@pytest.mark.parametrize("command", TABLE_COMMANDS, ids=lambda c: c[0])
def test_every_line_end_gives_every_row(workdir, parser, command):
    Path("lf.csv").write_text(trajectory(15))
    ref = ok([*command, "lf.csv"]).stdout
    assert ref.count("\n") == 16
    text = trajectory(15)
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
    body = trajectory(3000).replace("\n", "\r")
    Path("cr.csv").write_bytes(body.encode())
    Path("lf.csv").write_text(trajectory(3000))
    ok(["torques", "planar-2r", "cr.csv", "-o", "a.csv"])
    ok(["torques", "planar-2r", "lf.csv", "-o", "b.csv"])
    assert Path("a.csv").read_bytes() == Path("b.csv").read_bytes()
    assert Path("a.csv").read_text().count("\n") == 3001


def test_cr_100k_rows_read_whole(workdir):
    Path("cr.csv").write_bytes(trajectory(100_000).replace("\n", "\r").encode())
    ok(["gravity", "planar-2r", "cr.csv", "-o", "g.csv"])
    assert Path("g.csv").read_text().count("\n") == 100_001


def test_batch_reads_cr_files_whole(workdir):
    from rnea.jobs import plan as jobs_plan
    from rnea.jobs import pool as jobs_pool

    Path("logs").mkdir()
    Path("logs/a.csv").write_bytes(trajectory(50).replace("\n", "\r").encode())
    Path("logs/b.csv").write_bytes(trajectory(50).replace("\n", "\r\n").encode())
    summary = jobs_pool.run(
        jobs_plan.Robot.load("planar-2r"),
        ["logs"],
        "out",
        split_bytes=100,
        options=jobs_plan.Options(),
    )
    assert all(r.ok for r in summary.results), summary
    assert Path("out/a.csv").read_text().count("\n") == 51
    assert Path("out/b.csv").read_text() == Path("out/a.csv").read_text()


@pytest.mark.parametrize("eol", ["\r", "\r\n", "\n"])
def test_line_numbers_stay_right_with_any_line_end(fails, parser, eol):
    lines = trajectory(6).splitlines()
    lines[4] = lines[4].replace(lines[4].split(",")[3], "oops", 1)
    Path("bad.csv").write_bytes((eol.join(lines) + eol).encode())
    fails(["torques", "planar-2r", "bad.csv", "-o", "OUT"], "bad.csv", "line 5", "qd1", "oops")


# ---------------------------------------------------------------------------------------
# 2. Outputs that collide


def test_an_output_inside_the_dump_dir_collides(fails):
    Path("in.csv").write_text(trajectory())
    Path("D").mkdir()
    fails(
        ["torques", "planar-2r", "in.csv", "-o", "D/twists.csv", "--dump-dir", "D"],
        "D/twists.csv",
        "one file",
    )
    fails(
        ["torques", "planar-2r", "in.csv", "-o", "D/../D/wrenches.csv", "--dump-dir", "D"],
        "one file",
    )


@pytest.mark.parametrize("command", [*TABLE_COMMANDS, ["plot"]], ids=lambda c: c[0])
@pytest.mark.parametrize("link", ["hard", "symbolic"])
def test_an_output_that_is_the_input_under_another_name(fails, command, link):
    Path("in.csv").write_text(trajectory())
    name = "alias.png" if command == ["plot"] else "alias.csv"
    (os.link if link == "hard" else os.symlink)("in.csv", name)
    fails([*command, "in.csv", "-o", name], "same as the input")


def test_batch_outputs_that_are_inputs_by_hard_link(workdir):
    Path("logs").mkdir()
    Path("logs/a.csv").write_text(trajectory())
    Path("out").mkdir()
    os.link("logs/a.csv", "out/a.csv")
    before = snapshot(workdir)
    r = invoke(["torques", "planar-2r", "logs/a.csv", "--out-dir", "out"])
    one_line(r, 1, "overwrite an input")
    assert snapshot(workdir) == before


# ---------------------------------------------------------------------------------------
# 3. All outputs of a run, or none


def _old_outputs():
    Path("tau.csv").write_text("old tau\n")
    Path("dr").mkdir()
    for f in ("twists.csv", "accelerations.csv", "transforms.csv", "joint_torques.csv"):
        Path("dr", f).write_text(f"old {f}\n")


def test_a_directory_appearing_at_a_dump_leaves_every_output_as_it_was(workdir, monkeypatch):
    Path("in.csv").write_text(trajectory(50))
    _old_outputs()
    from rnea.jobs import torques as pipeline

    real = pipeline.newton_euler_rows

    def appear(*a, **k):
        os.makedirs("dr/wrenches.csv", exist_ok=True)
        return real(*a, **k)

    monkeypatch.setattr(pipeline, "newton_euler_rows", appear)
    r = invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dr"])
    one_line(r, 1, "dr/wrenches.csv", "directory")
    assert Path("tau.csv").read_text() == "old tau\n"
    assert Path("dr/twists.csv").read_text() == "old twists.csv\n"
    assert Path("dr/accelerations.csv").read_text() == "old accelerations.csv\n"
    assert temporaries(workdir) == []


@pytest.mark.parametrize("exchange", [True, False])
def test_a_rename_that_fails_rolls_back_the_others(workdir, monkeypatch, exchange):
    Path("in.csv").write_text(trajectory(50))
    _old_outputs()
    if not exchange:
        monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)
    real = outputs.install
    calls = []

    def failing(tmp, target):
        calls.append(target)
        if len(calls) == 4:
            raise PermissionError(13, "Permission denied", target)
        return real(tmp, target)

    monkeypatch.setattr(outputs, "install", failing)
    before = snapshot(workdir)
    r = invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dr"])
    line = one_line(r, 1, "Permission denied")
    assert ".rnea-" not in line
    assert snapshot(workdir) == before  # the three renamed are back, no temporary left


def test_a_new_output_renamed_before_a_failure_is_removed(workdir, monkeypatch):
    Path("in.csv").write_text(trajectory(50))
    real = outputs.install
    calls = []

    def failing(tmp, target):
        calls.append(target)
        if len(calls) == 2:
            raise OSError(28, "No space left on device", target)
        return real(tmp, target)

    monkeypatch.setattr(outputs, "install", failing)
    before = snapshot(workdir)
    r = invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dr"])
    one_line(r, 1, "No space left")
    assert snapshot(workdir) == before


# ---------------------------------------------------------------------------------------
# 4. Inputs through a pipe are read once


def _fifo(path, data: bytes):
    os.mkfifo(path)

    def feed():
        with open(path, "wb") as f:
            f.write(data)

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    return t


@pytest.mark.parametrize(
    "command", [*TABLE_COMMANDS, ["plot"], ["explain", "planar-2r", "-r", "3"]], ids=lambda c: c[0]
)
def test_a_fifo_input_works_like_a_file(workdir, command):
    pytest.importorskip("matplotlib") if command == ["plot"] else None
    Path("in.csv").write_text(trajectory(20))
    out = ["-o", "p.png"] if command == ["plot"] else []
    ref = ok([*command, "in.csv", *out]).stdout
    feeder = _fifo("pipe.csv", Path("in.csv").read_bytes())
    assert ok([*command, "pipe.csv", *out]).stdout.replace("pipe.csv", "in.csv") == ref
    feeder.join(5)


def test_gzip_and_parquet_through_a_fifo(workdir):
    Path("in.csv").write_text(trajectory(20))
    ref = ok(["torques", "planar-2r", "in.csv"]).stdout
    _fifo("gz", gzip.compress(Path("in.csv").read_bytes()))
    assert ok(["torques", "planar-2r", "gz"]).stdout == ref
    ok(["derive", "in.csv", "-o", "in.parquet"])
    _fifo("pq", Path("in.parquet").read_bytes())
    assert (
        ok(["gravity", "planar-2r", "pq"]).stdout
        == ok(["gravity", "planar-2r", "in.parquet"]).stdout
    )


def test_plot_reads_stdin_once(workdir):
    pytest.importorskip("matplotlib")
    r = ok(["plot", "-", "-o", "p.png"], input=trajectory(20))
    assert Path("p.png").stat().st_size > 0
    assert "wrote p.png" in r.stderr


def test_process_substitution_and_a_pipe_in_a_real_process(workdir):
    Path("in.csv").write_text(trajectory(2000))
    ref = ok(["torques", "planar-2r", "in.csv"]).stdout
    r, w = os.pipe()
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", f"/dev/fd/{r}"],
        pass_fds=[r],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    os.close(r)
    with os.fdopen(w, "wb") as f:
        f.write(Path("in.csv").read_bytes())
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert out.decode() == ref


def test_a_bad_line_in_a_piped_input_is_located_without_the_temporary_name(workdir):
    lines = trajectory(10).splitlines()
    lines[7] = lines[7].replace(lines[7].split(",")[2], "x", 1)
    _fifo("pipe.csv", ("\n".join(lines) + "\n").encode())
    line = one_line(invoke(["torques", "planar-2r", "pipe.csv"]), 1, "pipe.csv: line 8")
    assert "rnea-" not in line
    assert "/tmp" not in line


# ---------------------------------------------------------------------------------------
# 5. A closed output pipe with file outputs; unreadable directories in a batch


def test_a_closed_stdout_with_dumps_requested_is_an_error(workdir):
    Path("in.csv").write_text(trajectory(20000))
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "in.csv", "--dump-dir", "dd"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    p.stdout.readline()
    p.stdout.close()
    err = p.stderr.read().decode()
    code = p.wait(60)
    assert code == 1, (code, err, sorted(p.name for p in Path(".").rglob("*")))
    lines = err.splitlines()
    assert len(lines) == 1 and "pipe closed" in lines[0] and "twists.csv" in lines[0], err
    assert not Path("dd").exists()
    assert temporaries(workdir) == []


@pytest.mark.parametrize("unbuffered", ["", "1"])
def test_a_pipe_closed_during_a_long_write_is_seen_under_pythonunbuffered(workdir, unbuffered):
    """Under PYTHONUNBUFFERED (python -u) stdout's binary layer is the raw file, whose
    write can take part of a table and return: a reader that goes away while rnea waits
    in a write must still make the run an error, not a quiet end with the rest dropped.
    The reader waits before closing, so that rnea is inside its long write then."""
    Path("in.csv").write_text(trajectory(20000))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if unbuffered:
        env["PYTHONUNBUFFERED"] = unbuffered
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "in.csv", "--dump-dir", "dd"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    )
    p.stdout.readline()
    time.sleep(0.5)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(60) == 1, err
    assert "pipe closed" in err
    assert not Path("dd").exists()


def test_a_closed_stdout_alone_still_ends_quietly(workdir):
    Path("in.csv").write_text(trajectory(20000))
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "in.csv"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    p.stdout.readline()
    p.stdout.close()
    assert p.wait(60) == 0
    assert p.stderr.read() == b""


def test_a_batch_over_an_unreadable_directory_is_an_error(workdir, monkeypatch):
    Path("logs/secret").mkdir(parents=True)
    Path("logs/a.csv").write_text(trajectory())
    Path("logs/secret/b.csv").write_text(trajectory())
    real = os.scandir

    def scandir(path="."):
        if os.path.basename(str(path)) == "secret":
            raise PermissionError(13, "Permission denied", str(path))
        return real(path)

    monkeypatch.setattr(os, "scandir", scandir)
    before = snapshot(workdir)
    one_line(
        invoke(["torques", "planar-2r", "logs", "--out-dir", "out"]),
        1,
        "logs/secret",
        "Permission denied",
    )
    assert snapshot(workdir) == before


# ---------------------------------------------------------------------------------------
# 8, 9. Long fields and lines, bombs


def test_a_header_field_over_128_kib_is_one_line(fails):
    Path("h.csv").write_text("t," + "q" * 200_000 + "\n1,2\n")
    fails(["torques", "planar-2r", "h.csv", "-o", "OUT"], "h.csv", "header", "missing")


def test_a_cell_over_128_kib_is_one_line(fails, parser):
    lines = trajectory(4).splitlines()
    cells = lines[2].split(",")
    cells[1] = "9" * 200_000 + "x"
    lines[2] = ",".join(cells)
    Path("c.csv").write_text("\n".join(lines) + "\n")
    fails(["torques", "planar-2r", "c.csv", "-o", "OUT"], "c.csv", "line 3", "q1")


@pytest.mark.parametrize("where", ["header", "data"])
def test_a_line_over_the_limit_names_the_file_and_line(fails, monkeypatch, parser, where):
    monkeypatch.setattr(reader, "MAX_LINE_BYTES", 2000)
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 12)
    lines = trajectory(40).splitlines()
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


def test_a_gzip_of_zeros_is_refused_quickly(fails):
    Path("z.csv.gz").write_bytes(gzip.compress(b"q1,q2\n" + b"\0" * (64 << 20), 9))
    start = time.monotonic()
    fails(["gravity", "planar-2r", "z.csv.gz", "-o", "OUT"], "z.csv.gz", "line 2", "longer than")
    assert time.monotonic() - start < 10


def test_an_endless_header_line_is_refused_quickly(fails):
    Path("e.csv.gz").write_bytes(gzip.compress(b"q" * (64 << 20), 9))
    fails(["gravity", "planar-2r", "e.csv.gz", "-o", "OUT"], "e.csv.gz", "line 1", "longer than")


def test_a_long_line_is_read_in_linear_time(workdir, monkeypatch):
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 10)  # the line spans a thousand reads
    lines = trajectory(5).splitlines()
    lines[3] += " " * (reader.MAX_LINE_BYTES - len(lines[3]) - 10)
    Path("l.csv").write_text("\n".join(lines) + "\n")
    start = time.monotonic()
    ok(["gravity", "planar-2r", "l.csv", "-o", "g.csv"])
    assert time.monotonic() - start < 2
    assert Path("g.csv").read_text().count("\n") == 6


# ---------------------------------------------------------------------------------------
# 11. SIGTERM and SIGHUP clean up like Ctrl-C


@pytest.mark.parametrize(
    ("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGINT, 130)]
)
def test_a_signal_while_stdin_is_spooled_leaves_nothing(workdir, sig, code):
    Path("tmp").mkdir()
    Path("tau.csv").write_text("old\n")
    env = dict(os.environ, TMPDIR=str(workdir / "tmp"))
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "-", "-o", "tau.csv"],
        env=env,
        stdin=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    p.stdin.write(trajectory(2000).encode())
    p.stdin.flush()
    deadline = time.monotonic() + 30
    while not os.listdir("tmp") and time.monotonic() < deadline:
        time.sleep(0.02)
    assert os.listdir("tmp"), "the spooled copy never appeared"
    time.sleep(0.2)
    p.send_signal(sig)
    assert p.wait(30) == code
    p.stdin.close()
    assert os.listdir("tmp") == []
    assert Path("tau.csv").read_text() == "old\n"
    assert temporaries(workdir) == []


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_a_signal_mid_run_removes_the_partial_outputs(workdir, sig, code):
    Path("in.csv").write_text(trajectory(400_000))
    Path("tau.csv").write_text("old\n")
    os.chmod("tau.csv", 0o640)
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dd"],
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and p.poll() is None:
        if any(
            ".part" in f
            for f in os.listdir(".") + (os.listdir("dd") if os.path.isdir("dd") else [])
        ):
            break
        time.sleep(0.005)
    assert p.poll() is None, "the run ended before it could be signalled"
    p.send_signal(sig)
    assert p.wait(60) == code, p.stderr.read()
    assert Path("tau.csv").read_text() == "old\n"
    assert temporaries(workdir) == []
    assert not Path("dd").exists()


# ---------------------------------------------------------------------------------------
# 12. Messages, permissions, symbolic links, full disks


def test_control_characters_from_a_file_are_escaped(fails):
    Path("h.csv").write_text("t,q1,q1\x1b[31m,q1\x1b[31m\n1,2,3,4\n")
    line = fails(["torques", "planar-2r", "h.csv", "-o", "OUT"], "h.csv", "\\x1b")
    assert "\x1b" not in line
    lines = trajectory(4).splitlines()
    lines[2] = lines[2].replace(lines[2].split(",")[1], "1\x1b[2J\x07", 1)
    Path("c.csv").write_text("\n".join(lines) + "\n")
    line = fails(["torques", "planar-2r", "c.csv", "-o", "OUT"], "c.csv", "line 3", "\\x1b")
    assert "\x1b" not in line
    assert "\x07" not in line
    line = fails(["torques", "planar-2r", "no\x1bsuch.csv"], "no\\x1bsuch.csv")
    assert "\x1b" not in line


def test_a_time_message_shows_plain_numbers(fails):
    text = "t,tau1,tau2\n0,1,1\n0.5,1,1\n0.5,1,1\n"
    Path("s.csv").write_text(text)
    line = fails(
        ["simulate", "planar-2r", "s.csv", "--q0", "0,0", "-o", "OUT"], "s.csv", "0.5 after 0.5"
    )
    assert "np." not in line


def test_a_quoted_cell_with_a_line_end_names_its_first_line(fails, parser):
    lines = trajectory(5).splitlines()
    cells = lines[3].split(",")
    cells[2] = '"1\n2"'
    lines[3] = ",".join(cells)
    Path("q.csv").write_text("\n".join(lines) + "\n")
    fails(["torques", "planar-2r", "q.csv", "-o", "OUT"], "q.csv", "line 4", "q2")


@pytest.mark.parametrize("command", [*TABLE_COMMANDS, ["plot"]], ids=lambda c: c[0])
def test_a_replaced_output_keeps_its_mode_and_its_link(workdir, command):
    if command == ["plot"]:
        pytest.importorskip("matplotlib")
    Path("in.csv").write_text(trajectory())
    ext = "png" if command == ["plot"] else "csv"
    Path("real").mkdir()
    Path(f"real/out.{ext}").write_text("old\n")
    os.chmod(f"real/out.{ext}", 0o640)
    os.symlink(f"real/out.{ext}", f"link.{ext}")
    ok([*command, "in.csv", "-o", f"link.{ext}"])
    assert os.path.islink(f"link.{ext}")
    assert Path(f"real/out.{ext}").read_bytes() != b"old\n"
    assert stat.S_IMODE(os.stat(f"real/out.{ext}").st_mode) == 0o640
    assert temporaries(workdir) == []
    Path(f"plain.{ext}").write_text("old\n")
    os.chmod(f"plain.{ext}", 0o600)
    ok([*command, "in.csv", "-o", f"plain.{ext}"])
    assert stat.S_IMODE(os.stat(f"plain.{ext}").st_mode) == 0o600


def test_dump_tables_keep_their_modes(workdir):
    Path("in.csv").write_text(trajectory())
    Path("dd").mkdir()
    Path("dd/twists.csv").write_text("old\n")
    os.chmod("dd/twists.csv", 0o604)
    ok(["torques", "planar-2r", "in.csv", "--dump-dir", "dd", "-o", "t.csv"])
    assert stat.S_IMODE(os.stat("dd/twists.csv").st_mode) == 0o604


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize(
    "command", [*TABLE_COMMANDS, ["robots"], ["check", "ur5"]], ids=lambda c: c[0]
)
def test_a_full_disk_on_stdout_is_one_line_naming_stdout(workdir, command):
    Path("in.csv").write_text(trajectory(2000))
    args = command + (["in.csv"] if command in TABLE_COMMANDS else [])
    with open("/dev/full", "wb") as full:
        p = subprocess.run(RUN + args, stdout=full, stderr=subprocess.PIPE, timeout=120)
    err = p.stderr.decode().splitlines()
    assert p.returncode == 1 and len(err) == 1, err
    assert err[0].startswith("rnea: error: <stdout>: No space left"), err


def test_a_full_disk_on_a_file_output_names_the_file_not_the_temporary(workdir, monkeypatch):
    Path("in.csv").write_text(trajectory(50))
    real = writer.TableWriter._write_unnamed

    def full(self, columns):
        real(self, columns)
        if self._tmp:
            raise OSError(28, "No space left on device", self._tmp)

    monkeypatch.setattr(writer.TableWriter, "_write_unnamed", full)
    before = snapshot(workdir)
    line = one_line(
        invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv"]),
        1,
        "tau.csv: No space left on device",
    )
    assert ".rnea-" not in line
    assert snapshot(workdir) == before


def test_out_of_memory_names_the_input(workdir, monkeypatch):
    Path("in.csv").write_text(trajectory(50))

    def oom(*a, **k):
        raise MemoryError

    monkeypatch.setattr(reader.TableReader, "_pieces", oom)
    one_line(
        invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv"]), 1, "in.csv: out of memory"
    )


@pytest.mark.parametrize("where", ["table", "kernel"])
def test_out_of_memory_after_the_reader_names_the_table(workdir, monkeypatch, where):
    """Out of memory while the rows are made (jobs/table.py) or computed, after the reader
    closed, names the table as the readers' own out-of-memory errors do."""
    from conftest import assert_one_line_error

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
