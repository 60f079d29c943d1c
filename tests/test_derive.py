"""Velocities and accelerations from positions: rnea derive and rnea torques --derive.

Reference: the analytic derivatives of q = sin(2 pi t) (and of a second, slower joint),
sampled at 1 kHz, uniformly and with jittered time stamps. Errors are relative to the
amplitude of the true derivative (2 pi and (2 pi)^2), measured away from the first and last
window (11 samples: the default savgol window).
"""

from __future__ import annotations

import csv

import numpy as np
import pytest
from conftest import invoke

import rnea
from rnea.errors import RneaError
from rnea.jobs.differentiate import Derivation, Window, derive

pytest.importorskip("scipy")

W = 2 * np.pi
EDGE = 11


def sine(t):
    return np.sin(W * t), W * np.cos(W * t), -W * W * np.sin(W * t)


def errors(t, how, edge=EDGE):
    q, qd_true, qdd_true = sine(t)
    qd, qdd = derive(t, q, how)
    inner = slice(edge, len(t) - edge)
    return (np.abs(qd - qd_true)[inner].max() / W, np.abs(qdd - qdd_true)[inner].max() / W**2)


@pytest.mark.parametrize(
    "how",
    [
        Derivation(),
        Derivation("savgol", "21", 4),
        Derivation("savgol", "0.02s"),
        Derivation("spline"),
        Derivation("spline", "50ms"),
        Derivation("central"),
    ],
    ids=str,
)
def test_sine_at_1khz_is_accurate(how):
    """Away from the ends: the default savgol window (0.1 s, 101 samples here) evaluates
    off-centre fits in its first and last half-window."""
    t = np.arange(2001) / 1000.0
    e_qd, e_qdd = errors(t, how, 51 if how.window is None else EDGE)
    assert e_qd < 1e-4, (e_qd, e_qdd)
    assert e_qdd < 1e-2, (e_qd, e_qdd)


@pytest.mark.parametrize("method", ["spline", "central"])
def test_jittered_time_stamps(method):
    rng = np.random.default_rng(7)
    t = (np.arange(2001) + rng.uniform(-0.3, 0.3, 2001)) / 1000.0
    e_qd, e_qdd = errors(t, Derivation(method))
    assert e_qd < 1e-4, (e_qd, e_qdd)
    assert e_qdd < 1e-2, (e_qd, e_qdd)


def test_several_joints_at_once_and_window_in_seconds():
    t = np.arange(1001) / 1000.0
    q = np.column_stack([np.sin(W * t), 0.5 * np.cos(3 * t)])
    qd, qdd = derive(t, q, Derivation("savgol", "0.021s"))
    same = derive(t, q, Derivation("savgol", 21))
    assert np.array_equal(qd, same[0])
    assert np.array_equal(qdd, same[1])
    assert np.allclose(qd[EDGE:-EDGE, 1], -1.5 * np.sin(3 * t[EDGE:-EDGE]), atol=1e-8)
    assert Window.parse("20ms").samples(0.001) == 21
    assert Window.parse(15).samples(0.001) == 15


def test_savgol_smooths_noise_that_differences_amplify():
    rng = np.random.default_rng(1)
    t = np.arange(4001) / 1000.0
    q = np.sin(W * t) + rng.normal(0, 1e-4, t.size)
    qd_true = W * np.cos(W * t)
    inner = slice(50, -50)
    noisy = np.abs(np.gradient(q, t) - qd_true)[inner].std()  # central differences
    smooth = np.abs(derive(t, q, Derivation("savgol", 41))[0] - qd_true)[inner].std()
    assert smooth < noisy / 10


@pytest.mark.parametrize(
    ("t", "fragment"),
    [
        (
            [0.0, 0.1, 0.1, 0.3, 0.4],
            "row 3, column t: time is not strictly increasing: 0.1 after 0.1",
        ),
        ([0.0, 0.1, 0.05, 0.3, 0.4], "row 3, column t: time is not strictly increasing"),
        ([0.0, 0.1, np.nan, 0.3, 0.4], "row 3, column t: time nan is not finite"),
    ],
)
def test_bad_time_is_one_line(t, fragment):
    with pytest.raises(RneaError) as info:
        derive(np.array(t), np.zeros(5), Derivation("central"), "log.csv")
    assert str(info.value).startswith("log.csv: ")
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_bad_options():
    t = np.arange(100) * 0.01
    q = np.sin(t)
    with pytest.raises(RneaError, match="must be an odd number"):
        derive(t, q, Derivation("savgol", 10))
    with pytest.raises(RneaError, match="longer than order"):
        derive(t, q, Derivation("savgol", 3, 3))
    with pytest.raises(RneaError, match="longer than the table"):
        derive(t, q, Derivation("savgol", 101))
    with pytest.raises(RneaError, match="central differences"):
        Derivation("central", 5)
    with pytest.raises(RneaError, match="unknown derivation method"):
        Derivation("fourier")
    with pytest.raises(RneaError, match="window: expected"):
        Derivation("savgol", "ten")
    jitter = t + np.r_[0, 0.002, np.zeros(98)]
    with pytest.raises(RneaError, match="row 2, column t: savgol needs uniformly sampled"):
        derive(jitter, q, Derivation("savgol"))


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def write(path, header, data):
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in data]
    path.write_text("\n".join(lines) + "\n")


def test_cli_derive_adds_columns(workdir):
    t = np.arange(301) / 1000.0
    q1, q2 = np.sin(W * t), np.cos(2 * t)
    write(workdir / "log.csv", ["t", "q1", "q2", "temp"], np.column_stack([t, q1, q2, t * 0 + 20]))
    result = invoke(["derive", "log.csv", "-o", "out.csv"])
    assert result.exit_code == 0, result.output
    header, data = read(workdir / "out.csv")
    assert header == ["t", "q1", "q2", "temp", "qd1", "qd2", "qdd1", "qdd2"]
    qd, qdd = derive(t, np.column_stack([q1, q2]))
    assert np.array_equal(data[:, 4:6], qd)
    assert np.array_equal(data[:, 6:8], qdd)
    assert np.array_equal(data[:, :4], read(workdir / "log.csv")[1])
    # Existing columns are replaced with --derive all, and said so; no time column needs --dt.
    write(workdir / "old.csv", ["q1", "qd1"], np.column_stack([q1, q1]))
    result = invoke(
        [
            "derive",
            "old.csv",
            "--dt",
            "0.001",
            "--method",
            "central",
            "--derive",
            "all",
            "-o",
            "out2.csv",
        ]
    )
    assert result.exit_code == 0, result.output
    assert "replaced the existing columns qd1" in result.stderr
    header, data = read(workdir / "out2.csv")
    assert header == ["q1", "qd1", "qdd1"]
    assert np.array_equal(data[:, 1], derive(np.arange(301) * 0.001, q1, Derivation("central"))[0])
    # By default measured qd columns are kept, and qdd is their derivative.
    result = invoke(["derive", "old.csv", "--dt", "0.001", "--method", "central", "-o", "out3.csv"])
    assert result.exit_code == 0, result.output
    header, data = read(workdir / "out3.csv")
    assert header == ["q1", "qd1", "qdd1"]
    assert np.array_equal(data[:, 1], q1)
    assert np.array_equal(data[:, 2], np.gradient(q1, np.arange(301) * 0.001, edge_order=2))


def test_cli_derive_with_column_map(workdir):
    t = np.arange(101) / 100.0
    write(
        workdir / "log.csv",
        ["stamp", "j1_pos", "j2_pos"],
        np.column_stack([t, np.sin(t), np.cos(t)]),
    )
    result = invoke(
        [
            "derive",
            "log.csv",
            "--columns",
            "t=stamp,q=j{i}_pos,qd=j{i}_vel,qdd=j{i}_acc",
            "--method",
            "spline",
            "-o",
            "out.csv",
        ]
    )
    assert result.exit_code == 0, result.output
    header, data = read(workdir / "out.csv")
    assert header[3:] == ["j1_vel", "j2_vel", "j1_acc", "j2_acc"]
    assert np.allclose(data[10:-10, 3], np.cos(t[10:-10]), atol=1e-6)


@pytest.mark.parametrize(
    ("args", "text", "fragments"),
    [
        (
            ["derive", "log.csv", "--method", "spline", "-o", "OUT"],
            "t,q1\n0,1\n0.1,2\n0.1,3\n0.3,4\n0.4,5\n0.5,6\n0.6,7\n",
            [
                "log.csv: row 3, column t: time is not strictly increasing",
                "spline needs distinct",
                "the default method, local, takes repeated stamps",
            ],
        ),
        (
            ["derive", "log.csv", "-o", "OUT"],
            "t,q1\n0,1\n0.1,2\n0.05,3\n0.3,4\n",
            ["log.csv: row 3, column t: time is not increasing"],
        ),
        (
            ["derive", "log.csv", "-o", "OUT"],
            "t,q1\n0,1\n0.1,2\n0.1,3\n0.3,4\n",
            ["log.csv: rows 1-4, column t: 3 distinct time stamps", "too few"],
        ),
        (["derive", "log.csv", "-o", "OUT"], "q1\n0\n1\n2\n", ["no time column", "--dt"]),
        (
            ["derive", "log.csv", "--dt", "0.1", "-o", "OUT"],
            "t,q1\n0,0\n1,1\n2,2\n",
            ["--dt given", "'t'"],
        ),
        (["derive", "log.csv", "-o", "OUT"], "t,x\n0,0\n1,1\n2,2\n", ["no joint position columns"]),
        (
            ["derive", "log.csv", "--method", "central", "--window", "5", "-o", "OUT"],
            "t,q1\n0,0\n1,1\n2,2\n",
            ["--window applies to local, savgol and spline"],
        ),
        (
            ["torques", "planar-2r", "log.csv", "--derive", "-o", "OUT"],
            "q1,q2\n0,0\n1,1\n2,2\n",
            ["log.csv: header: --derive needs a time column"],
        ),
        (
            ["torques", "planar-2r", "log.csv", "--derive-window", "5", "-o", "OUT"],
            "t,q1,q2\n0,0,0\n1,1,1\n2,2,2\n",
            ["need --derive"],
        ),
    ],
)
def test_cli_errors_are_one_line(fails, workdir, args, text, fragments):
    (workdir / "log.csv").write_text(text)
    fails(args, *fragments)


def test_torques_derive_is_derive_then_torques(workdir, monkeypatch):
    t = np.arange(1201) / 1000.0
    q = np.column_stack([np.sin(W * t), 0.5 * np.cos(3 * t)])
    write(workdir / "log.csv", ["t", "q1", "q2"], np.column_stack([t, q]))
    assert invoke(["derive", "log.csv", "-o", "full.csv"]).exit_code == 0
    assert invoke(["torques", "planar-2r", "full.csv", "-o", "a.csv"]).exit_code == 0
    result = invoke(
        ["torques", "planar-2r", "log.csv", "--derive", "-o", "b.csv", "--dump-dir", "dump"]
    )
    assert result.exit_code == 0, result.output
    a, b = read(workdir / "a.csv")[1], read(workdir / "b.csv")[1]
    assert np.array_equal(a, b)
    # Small chunks: the window reaches across chunk boundaries, the result does not change.
    from rnea.io.reader import TableReader

    chunks = TableReader.chunks
    monkeypatch.setattr(
        TableReader,
        "chunks",
        lambda self, wanted, chunk_bytes=2000, **kw: chunks(self, wanted, chunk_bytes, **kw),
    )
    assert invoke(["torques", "planar-2r", "log.csv", "--derive", "-o", "c.csv"]).exit_code == 0
    assert np.array_equal(read(workdir / "c.csv")[1], a)
    # And the torques are those of the analytic velocities and accelerations, to the
    # accuracy of the derivatives (relative to the torque range).
    model = rnea.load_robot("planar-2r")
    qd = np.column_stack([W * np.cos(W * t), -1.5 * np.sin(3 * t)])
    qdd = np.column_stack([-W * W * np.sin(W * t), -4.5 * np.cos(3 * t)])
    exact = rnea.inverse_dynamics(model, q, qd, qdd)
    # Away from the default window's off-centre ends (0.1 s); the 0.1 s cubic passes this
    # 1 Hz motion's acceleration to 0.7 % (docs/debugging.md, what the filters do).
    inner = slice(51, -51)
    assert np.abs(a[inner, 1:] - exact[inner]).max() < 1e-2 * np.abs(exact).max()
