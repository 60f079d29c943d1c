"""Signals: Ctrl-C (SIGINT), SIGTERM and SIGHUP end a run with the shell's status
(130, 143, 129) and clean up as an error does: no partial output, an existing output kept,
no temporary file or spooled copy of stdin left, a batch commits nothing unfinished.

Each test runs rnea as a real process and signals it once the event it is about has been
seen (a temporary file growing, the spooled copy of stdin begun and rnea waiting for the
rest); the timeouts only guard against a hang.
"""

from __future__ import annotations

import contextlib
import glob
import os
import signal
import subprocess
from pathlib import Path

import pytest
from conftest import (
    RNEA,
    RUN,
    pipe_bytes,
    planar_trajectory,
    snapshot,
    temporaries,
    wait_until,
    write_trajectory,
)


def reading_a_pipe(pid) -> bool:
    """Whether a thread of process ``pid`` sleeps in a read of a pipe (Linux's
    /proc/PID/task/*/wchan; where that cannot tell, True)."""
    try:
        where = [w.read_text().strip() for w in Path(f"/proc/{pid}/task").glob("*/wchan")]
    except OSError:
        return True
    return not where or any(w in ("", "0") or "pipe_read" in w for w in where)


def writing_a_part(directory, parts):
    """Whether a temporary output beside its target (.rnea-*.part) has rows in it; its
    names in ``parts``."""
    parts[:] = glob.glob(str(Path(directory) / ".rnea-*.part"))
    try:
        return bool(parts) and os.path.getsize(parts[0]) > 0
    except FileNotFoundError:  # put in place meanwhile
        return False


# ---------------------------------------------------------------------------------------
# Ctrl-C on a single run


def test_ctrl_c_leaves_no_partial_file(big_trajectory, tmp_path):
    out = tmp_path / "out.csv"
    before = snapshot(tmp_path)
    p = subprocess.Popen(
        [*RNEA, "torques", "mr-3link", str(big_trajectory), "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=tmp_path,
    )
    parts = []
    # Interrupt only once rows are being written to the temporary file beside the target.
    wait_until(lambda: writing_a_part(tmp_path, parts), p)
    assert p.poll() is None, "the run ended before it could be interrupted"
    assert parts, "no rows were written to interrupt"
    p.send_signal(signal.SIGINT)
    _stdout, stderr = p.communicate(timeout=120)
    assert p.returncode == 130
    assert stderr.decode().splitlines() == ["rnea: interrupted"]
    assert not out.exists()
    assert glob.glob(str(tmp_path / ".rnea-*")) == []
    assert snapshot(tmp_path) == before


def test_ctrl_c_keeps_an_existing_output(big_trajectory, tmp_path):
    out = tmp_path / "out.csv"
    out.write_bytes(b"t,tau1\n0,42\n")
    p = subprocess.Popen(
        [*RNEA, "torques", "mr-3link", str(big_trajectory), "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    wait_until(lambda: writing_a_part(tmp_path, []), p)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=120)
    assert p.returncode == 130
    assert out.read_bytes() == b"t,tau1\n0,42\n"
    assert glob.glob(str(tmp_path / ".rnea-*")) == []


# ---------------------------------------------------------------------------------------
# SIGTERM and SIGHUP clean up like Ctrl-C


#: The one line each signal leaves on stderr.
SAID = {
    signal.SIGTERM: "rnea: terminated by SIGTERM",
    signal.SIGHUP: "rnea: terminated by SIGHUP",
    signal.SIGINT: "rnea: interrupted",
}


def writer_of(fifo, process):
    """The write end of ``fifo`` once ``process`` has opened it for reading (a write-only
    open that does not block fails while there is no reader), so that the test never
    blocks on a FIFO nobody reads."""
    end = []

    def opened():
        with contextlib.suppress(OSError):  # ENXIO: no reader yet
            end.append(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        return bool(end)

    assert wait_until(opened, process), "rnea never opened the FIFO"
    os.set_blocking(end[0], True)
    return os.fdopen(end[0], "wb")


@pytest.mark.parametrize("route", ["stdin", "fifo"])
@pytest.mark.parametrize(
    ("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGINT, 130)]
)
def test_a_signal_while_stdin_is_spooled_leaves_nothing(workdir, sig, code, route):
    """The pipe (stdin, or a FIFO named as the input) stays open, rnea blocked reading it:
    the signal alone must end the run, before the writer closes."""
    Path("tmp").mkdir()
    Path("tau.csv").write_text("old\n")
    env = dict(os.environ, TMPDIR=str(workdir / "tmp"))
    source = "-" if route == "stdin" else "in.csv"
    if route == "fifo":
        os.mkfifo("in.csv")
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", source, "-o", "tau.csv"],
        env=env,
        stdin=subprocess.PIPE if route == "stdin" else subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    feed = p.stdin
    try:
        if route == "fifo":
            feed = writer_of("in.csv", p)
        feed.write(planar_trajectory(2000).encode())
        feed.flush()
        # Signalled once the copy has begun and rnea, all that was sent read, waits for more.
        assert wait_until(
            lambda: os.listdir("tmp") and pipe_bytes(feed) == 0 and reading_a_pipe(p.pid), p
        ), "the spooled copy never appeared"
        p.send_signal(sig)
        # The writer closes only after rnea has ended (or this guard against a hang expired).
        assert p.wait(30) == code
    finally:
        if p.poll() is None:
            p.kill()
        if feed is not None:
            feed.close()
    assert p.stderr.read().decode().splitlines() == [SAID[sig]]
    assert os.listdir("tmp") == []
    assert Path("tau.csv").read_text() == "old\n"
    assert temporaries(workdir) == []


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_a_signal_mid_run_removes_the_partial_outputs(workdir, sig, code):
    Path("in.csv").write_text(planar_trajectory(400_000))
    Path("tau.csv").write_text("old\n")
    os.chmod("tau.csv", 0o640)
    p = subprocess.Popen(
        [*RUN, "torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dd"],
        stderr=subprocess.PIPE,
    )
    wait_until(
        lambda: any(
            ".part" in f
            for f in os.listdir(".") + (os.listdir("dd") if os.path.isdir("dd") else [])
        ),
        p,
    )
    assert p.poll() is None, "the run ended before it could be signalled"
    p.send_signal(sig)
    assert p.wait(60) == code, p.stderr.read()
    assert Path("tau.csv").read_text() == "old\n"
    assert temporaries(workdir) == []
    assert not Path("dd").exists()


# ---------------------------------------------------------------------------------------
# Interrupting a batch


@pytest.mark.parametrize(
    ("sig", "group", "code"),
    [(signal.SIGINT, True, 130), (signal.SIGTERM, False, 143)],
    ids=["ctrl-c", "sigterm"],
)
def test_an_interrupted_parallel_batch_stops_at_once_and_commits_nothing(workdir, sig, group, code):
    write_trajectory("logs/f0.csv", 40_000, seed=0, n=6)
    # f1 is a FIFO that never ends: a run that waits for the files in progress never
    # stops (the timeout below is only a guard against a hang).
    os.mkfifo("logs/f1.csv")
    feed = os.open("logs/f1.csv", os.O_RDWR)
    os.write(feed, Path("logs/f0.csv").read_bytes()[:20_000])
    p = subprocess.Popen(
        [*RUN, "torques", "ur5", "logs", "--out-dir", "out", "--dump-dir", "dump", "-j", "2"],
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        wait_until(lambda: bool(temporaries(workdir)), p)  # until a file is being written
        assert p.poll() is None, "the batch ended before it could be interrupted"
        assert temporaries(workdir), "no file in progress to interrupt"
        if group:
            os.killpg(p.pid, sig)  # Ctrl-C reaches the whole process group
        else:
            p.send_signal(sig)
        err = p.communicate(timeout=60)[1].decode()
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        os.close(feed)
    assert p.returncode == code, err
    assert temporaries(workdir) == []
    # Both files were in progress: neither is put in place, nor any of its dumps.
    assert [
        f for d in ("out", "dump") if os.path.isdir(d) for _, _, fs in os.walk(d) for f in fs
    ] == []
