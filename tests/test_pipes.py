"""Inputs and outputs through pipes: a FIFO, a pipe or stdin is read once and works like
the file it carries (CSV, gzip, Parquet; errors name it, never the spooled copy); a closed
output pipe ends a plain run quietly, as ``| head`` expects, but is an error when other
outputs (dumps) are still to be written."""

from __future__ import annotations

import fcntl
import gzip
import os
import subprocess
import threading
from pathlib import Path

import pytest
from conftest import (
    PLANAR_TABLE_COMMANDS,
    RNEA,
    RUN,
    assert_one_line_error,
    invoke,
    ok,
    pipe_bytes,
    planar_trajectory,
    temporaries,
    wait_until,
)


def pipe_full(f) -> bool:
    """Whether the pipe read through ``f`` holds as much as it can (within a page): its
    writer then waits inside a write."""
    fd = f.fileno()
    capacity = fcntl.fcntl(fd, fcntl.F_GETPIPE_SZ) if hasattr(fcntl, "F_GETPIPE_SZ") else 1 << 16
    return pipe_bytes(fd) >= capacity - 4096


# ---------------------------------------------------------------------------------------
# Inputs through a pipe or a FIFO are read once


def _fifo(path, data: bytes):
    os.mkfifo(path)

    def feed():
        with open(path, "wb") as f:
            f.write(data)

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    return t


@pytest.mark.parametrize(
    "command",
    [*PLANAR_TABLE_COMMANDS, ["plot"], ["explain", "planar-2r", "-r", "3"]],
    ids=lambda c: c[0],
)
def test_a_fifo_input_works_like_a_file(workdir, command):
    pytest.importorskip("matplotlib") if command == ["plot"] else None
    Path("in.csv").write_text(planar_trajectory(20))
    out = ["-o", "p.png"] if command == ["plot"] else []
    ref = ok([*command, "in.csv", *out]).stdout
    feeder = _fifo("pipe.csv", Path("in.csv").read_bytes())
    assert ok([*command, "pipe.csv", *out]).stdout.replace("pipe.csv", "in.csv") == ref
    feeder.join(5)


def test_gzip_and_parquet_through_a_fifo(workdir):
    Path("in.csv").write_text(planar_trajectory(20))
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
    r = ok(["plot", "-", "-o", "p.png"], input=planar_trajectory(20))
    assert Path("p.png").stat().st_size > 0
    assert "wrote p.png" in r.stderr


def test_process_substitution_and_a_pipe_in_a_real_process(workdir):
    Path("in.csv").write_text(planar_trajectory(2000))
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
    lines = planar_trajectory(10).splitlines()
    lines[7] = lines[7].replace(lines[7].split(",")[2], "x", 1)
    _fifo("pipe.csv", ("\n".join(lines) + "\n").encode())
    line = assert_one_line_error(invoke(["torques", "planar-2r", "pipe.csv"]), "pipe.csv: line 8")
    assert "rnea-" not in line
    assert "/tmp" not in line


# ---------------------------------------------------------------------------------------
# A closed output pipe


def test_a_closed_stdout_with_dumps_requested_is_an_error(workdir):
    Path("in.csv").write_text(planar_trajectory(20000))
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
    assert len(lines) == 1, err
    assert "pipe closed" in lines[0], err
    assert "twists.csv" in lines[0], err
    assert not Path("dd").exists()
    assert temporaries(workdir) == []


@pytest.mark.parametrize("unbuffered", ["", "1"])
def test_a_pipe_closed_during_a_long_write_is_seen_under_pythonunbuffered(workdir, unbuffered):
    """Under PYTHONUNBUFFERED (python -u) stdout's binary layer is the raw file, whose
    write can take part of a table and return: a reader that goes away while rnea waits
    in a write must still make the run an error, not a quiet end with the rest dropped.
    The reader closes once the pipe is full, so that rnea is inside its long write then."""
    Path("in.csv").write_text(planar_trajectory(20000))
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
    wait_until(lambda: pipe_full(p.stdout), p, deadline=30)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(60) == 1, err
    assert "pipe closed" in err
    assert not Path("dd").exists()


def test_a_closed_stdout_alone_still_ends_quietly(workdir):
    Path("in.csv").write_text(planar_trajectory(20000))
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "in.csv"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    p.stdout.readline()
    p.stdout.close()
    assert p.wait(60) == 0
    assert p.stderr.read() == b""


def test_closed_pipe_ends_quietly(big_trajectory, tmp_path):
    """`rnea torques ... | head -3`: head exits after 3 lines, rnea gets EPIPE, no traceback."""
    for stdin in (None, big_trajectory):
        args = " ".join([*RNEA, "torques", "mr-3link", "-" if stdin else str(big_trajectory)])
        cmd = f"{args} {'< ' + str(stdin) if stdin else ''} 2>{tmp_path}/err | head -3"
        r = subprocess.run(
            ["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True, timeout=300
        )
        assert r.stdout.splitlines()[0] == "tau1,tau2,tau3"
        assert len(r.stdout.splitlines()) == 3
        err = (tmp_path / "err").read_text()
        assert err == "", err
        assert r.returncode == 0  # pipefail: rnea itself exited 0
