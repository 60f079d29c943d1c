"""--degrees, --time-unit, --start, --end, --every and --names on the table commands: a
table in degrees and milliseconds gives the answers of the same table in radians and
seconds; a range or --every gives the rows of the full run; errors name file rows.

A table in degrees read as radians gives torques some 16 times too large with exit 0:
every table command warns in one line that suggests --degrees (exit 0, the output as
without the warning), on rates over 3 times the robot's velocity limits, angles of many
turns, or angles that are all whole numbers (degree steps); never on a table in radians,
nor with --degrees."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from conftest import (
    assert_one_line_error,
    chain_robot,
    in_degrees,
    invoke,
    joint,
    read_csv,
    rnea_cli,
    write_csv,
)

import rnea
from rnea.trajectory import write_csv as write_trajectory_csv


@pytest.fixture
def robot(tmp_path):
    """A random 4-joint chain with a prismatic and a helical joint (its file, its model)."""
    return chain_robot(tmp_path, 11)


def motion(n, K=61, dt=0.01, seed=3):
    rng = np.random.default_rng(seed)
    t = np.arange(K) * dt
    a, w, p = rng.uniform(0.2, 1.0, n), rng.uniform(1, 4, n), rng.uniform(0, 6, n)
    q = a * np.sin(w * t[:, None] + p)
    qd = a * w * np.cos(w * t[:, None] + p)
    qdd = -a * w**2 * np.sin(w * t[:, None] + p)
    return t, q, qd, qdd


def test_degrees_and_ms_equal_radians_and_seconds(tmp_path, robot):
    path, model = robot
    n = model.n
    t, q, qd, qdd = motion(n)
    header = ["t", *joint("q", n), *joint("qd", n), *joint("qdd", n)]
    si = write_csv(tmp_path / "si.csv", header, np.column_stack([t, q, qd, qdd]))
    deg = write_csv(
        tmp_path / "deg.csv",
        header,
        np.column_stack([t * 1e3] + [in_degrees(model, x) for x in (q, qd, qdd)]),
    )
    rnea_cli("torques", path, si, "-o", tmp_path / "a.csv")
    rnea_cli("torques", path, deg, "--degrees", "--time-unit", "ms", "-o", tmp_path / "b.csv")
    ha, a = read_csv(tmp_path / "a.csv")
    hb, b = read_csv(tmp_path / "b.csv")
    assert ha == hb == ["t", *joint("tau", n)]
    # The time column is copied as it is (ms); the torques are the SI run's.
    np.testing.assert_array_equal(b[:, 0], read_csv(deg)[1][:, 0])
    np.testing.assert_allclose(b[:, 1:], a[:, 1:], rtol=1e-11, atol=1e-11)
    # Against the library on radians, an independent route.
    np.testing.assert_allclose(
        b[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd), rtol=1e-9, atol=1e-9
    )
    # forward: qdd out in degrees for the angular joints, m/s^2 for the prismatic one.
    tau = a[:, 1:]
    fh = ["t", *joint("q", n), *joint("qd", n), *joint("tau", n)]
    fdeg = write_csv(
        tmp_path / "fdeg.csv",
        fh,
        np.column_stack([t * 1e3, in_degrees(model, q), in_degrees(model, qd), tau]),
    )
    rnea_cli("forward", path, fdeg, "--degrees", "--time-unit", "ms", "-o", tmp_path / "f.csv")
    _, f = read_csv(tmp_path / "f.csv")
    np.testing.assert_allclose(f[:, 1:], in_degrees(model, qdd), rtol=1e-7, atol=1e-7)
    assert not np.allclose(f[:, 1:], qdd, atol=1e-3)  # the unit matters: the test can fail


def test_simulate_in_degrees_and_ms(tmp_path, robot):
    path, model = robot
    n = model.n
    t = np.arange(21) * 0.005
    tau = np.random.default_rng(4).normal(0, 0.3, (t.size, n))
    si = write_csv(tmp_path / "si.csv", ["t", *joint("tau", n)], np.column_stack([t, tau]))
    ms = write_csv(tmp_path / "ms.csv", ["t", *joint("tau", n)], np.column_stack([t * 1e3, tau]))
    q0 = np.array([0.1, 0.05, -0.2, 0.3])
    q0_deg = in_degrees(model, q0[None])[0]
    rnea_cli(
        "simulate", path, si, "--q0", ",".join(map(repr, q0.tolist())), "-o", tmp_path / "a.csv"
    )
    rnea_cli(
        "simulate",
        path,
        ms,
        "--q0",
        ",".join(map(repr, q0_deg.tolist())),
        "--degrees",
        "--time-unit",
        "ms",
        "-o",
        tmp_path / "b.csv",
    )
    _, a = read_csv(tmp_path / "a.csv")
    _, b = read_csv(tmp_path / "b.csv")
    np.testing.assert_array_equal(b[:, 0], t * 1e3)
    for k in range(3):
        cols = slice(1 + k * n, 1 + (k + 1) * n)
        np.testing.assert_allclose(b[:, cols], in_degrees(model, a[:, cols]), rtol=1e-8, atol=1e-9)


def test_range_and_every_are_the_rows_of_the_full_run(tmp_path):
    model = rnea.load_robot("ur5")
    t, q, qd, qdd = motion(6, K=200)
    header = ["t", *joint("q", 6), *joint("qd", 6), *joint("qdd", 6)]
    src = write_csv(tmp_path / "x.csv", header, np.column_stack([t, q, qd, qdd]))
    for cmd in ("torques", "gravity", "mass-matrix", "bias"):
        rnea_cli(cmd, "ur5", src, "-o", tmp_path / "full.csv")
        rnea_cli(
            cmd,
            "ur5",
            src,
            "--start",
            "0.305",
            "--end",
            "1.5",
            "--every",
            "7",
            "-o",
            tmp_path / "part.csv",
        )
        hf, full = read_csv(tmp_path / "full.csv")
        hp, part = read_csv(tmp_path / "part.csv")
        keep = np.flatnonzero((t >= 0.305) & (t <= 1.5))[::7]
        assert hf == hp
        assert len(keep) == part.shape[0] > 10
        np.testing.assert_array_equal(part, full[keep])
    # --every alone, no time column needed.
    src2 = write_csv(tmp_path / "y.csv", joint("q", 6), q)
    rnea_cli("gravity", "ur5", src2, "--every", "3", "-o", tmp_path / "g.csv")
    np.testing.assert_allclose(
        read_csv(tmp_path / "g.csv")[1], rnea.gravity_torques(model, q[::3]), rtol=1e-12, atol=1e-12
    )


def test_time_unit_before_derive(tmp_path):
    t, q, _, _ = motion(6, K=150, dt=0.004)
    header = ["t", *joint("q", 6)]
    s = write_csv(tmp_path / "s.csv", header, np.column_stack([t, q]))
    ms = write_csv(tmp_path / "ms.csv", header, np.column_stack([t * 1e3, q]))
    rnea_cli("torques", "ur5", s, "--derive", "-o", tmp_path / "a.csv")
    rnea_cli("torques", "ur5", ms, "--derive", "--time-unit", "ms", "-o", tmp_path / "b.csv")
    _, a = read_csv(tmp_path / "a.csv")
    _, b = read_csv(tmp_path / "b.csv")
    np.testing.assert_allclose(b[:, 1:], a[:, 1:], rtol=1e-8, atol=1e-8)
    # Read as seconds, it is another answer (or an error suggesting --time-unit).
    r = invoke(["torques", "ur5", ms, "--derive", "-o", tmp_path / "c.csv"])
    if r.exit_code == 0:
        assert np.abs(read_csv(tmp_path / "c.csv")[1][:, 1:] - a[:, 1:]).max() > 1.0
    else:
        assert "--time-unit" in r.stderr


def test_names_joints(tmp_path):
    model = rnea.load_robot("ur5")
    t, q, qd, qdd = motion(6, K=5)
    src = write_csv(
        tmp_path / "x.csv",
        ["t", *joint("q", 6), *joint("qd", 6), *joint("qdd", 6)],
        np.column_stack([t, q, qd, qdd]),
    )
    out = rnea_cli("torques", "ur5", src, "--names", "joints").stdout
    assert out.splitlines()[0].split(",") == ["t"] + [f"tau_{j}" for j in model.joint_names]
    out = rnea_cli("bias", "ur5", src, "--names", "joints").stdout
    assert out.splitlines()[0].split(",")[1] == "c_shoulder_pan_joint"
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    fsrc = write_csv(
        tmp_path / "f.csv",
        ["t", *joint("q", 6), *joint("qd", 6), *joint("tau", 6)],
        np.column_stack([t, q, qd, tau]),
    )
    out = rnea_cli("forward", "ur5", fsrc, "--names", "joints").stdout
    assert out.splitlines()[0].split(",")[-1] == "qdd_wrist_3_joint"


def test_errors(tmp_path, workdir):
    t, q, qd, qdd = motion(6, K=8)
    noq = write_csv(tmp_path / "noq.csv", joint("q", 6), q)
    r = invoke(["gravity", "ur5", noq, "--start", "0.1"])
    assert_one_line_error(r, "noq.csv", "--start and --end need a time column")
    r = invoke(["gravity", "ur5", noq, "--start", "0.5", "--end", "0.1"])
    assert_one_line_error(r, "--start 0.5 is after --end 0.1")
    r = invoke(["gravity", "ur5", noq, "--every", "0"])
    assert r.exit_code == 2  # click's own usage error
    only_q = write_csv(tmp_path / "tq.csv", ["t", *joint("q", 6)], np.column_stack([t, q]))
    r = invoke(["torques", "ur5", only_q])
    assert_one_line_error(r, "tq.csv", "missing columns qd1", "--derive")
    r = invoke(["forward", "ur5", only_q])  # forward has no --derive to suggest
    assert "--derive" not in assert_one_line_error(r, "tq.csv", "missing columns qd1")
    seven = write_csv(
        tmp_path / "q7.csv",
        ["t", *joint("q", 7), *joint("qd", 7), *joint("qdd", 7)],
        np.column_stack([t, q, q[:, :1], qd, qd[:, :1], qdd, qdd[:, :1]]),
    )
    r = invoke(["torques", "ur5", seven])
    line = assert_one_line_error(r, "q7.csv", "q7, qd7, qdd7", "--ignore-extra")
    assert "joints past the 6 of ur5" in line
    assert invoke(["torques", "ur5", seven, "--ignore-extra"]).exit_code == 0
    # The time must increase: the error names the file's line, not the kept row's index.
    tt = t.copy()
    tt[6] = tt[5]
    bad = write_csv(
        tmp_path / "bad.csv", ["t", *joint("tau", 6)], np.column_stack([tt, np.zeros((8, 6))])
    )
    r = invoke(["simulate", "ur5", bad, "--q0", "0,0,0,0,0,0", "--start", "0.02"])
    assert_one_line_error(r, "bad.csv", "line 8 (row 7)", "time must increase")
    r = invoke(["torques", "ur5", seven, "--time-unit", "min"])
    assert r.exit_code == 2


def test_floating_simulate_in_degrees_ms_and_a_range(tmp_path):
    from test_floating_cli import floating_robot

    model, path = floating_robot(tmp_path, 6, 3)
    assert repr(model).startswith(f"Model({model.name!r}, floating base + 3 joints ")
    K = 14
    t = np.arange(K) * 0.01
    tau = np.random.default_rng(9).normal(0, 2, (K, 3))
    si = write_csv(tmp_path / "si.csv", ["t", *joint("tau", 3)], np.column_stack([t, tau]))
    ms = write_csv(tmp_path / "ms.csv", ["t", *joint("tau", 3)], np.column_stack([t * 1e3, tau]))
    q0 = np.array([0.1, 0.2, -0.3])
    rnea_cli(
        "simulate",
        path,
        si,
        "--q0",
        ",".join(map(repr, q0.tolist())),
        "--start",
        "0.02",
        "-o",
        tmp_path / "a.csv",
    )
    rnea_cli(
        "simulate",
        path,
        ms,
        "--q0",
        ",".join(map(repr, in_degrees(model, q0[None])[0].tolist())),
        "--degrees",
        "--time-unit",
        "ms",
        "--start",
        "0.02",
        "-o",
        tmp_path / "b.csv",
    )
    ha, a = read_csv(tmp_path / "a.csv")
    hb, b = read_csv(tmp_path / "b.csv")
    assert ha == hb
    assert a.shape[0] == K - 2
    np.testing.assert_array_equal(b[:, 0], t[2:] * 1e3)
    ref = rnea.simulate(model, t[2:], tau[2:], q0)
    np.testing.assert_allclose(a[:, 14:17], ref.q, rtol=1e-12, atol=1e-12)
    for lo, hi in ((1, 14), (20, 26)):  # the base: SI
        np.testing.assert_allclose(b[:, lo:hi], a[:, lo:hi], rtol=1e-9, atol=1e-12)
    for lo in (14, 17, 26):  # q, qd, then qdd after the base's twist derivative
        np.testing.assert_allclose(
            b[:, lo : lo + 3], in_degrees(model, a[:, lo : lo + 3]), rtol=1e-8, atol=1e-9
        )


# ---------------------------------------------------------------------------------------
# A table in degrees read as radians warns


def sine(n=6, N=120, amplitude=(0.3, 1.2), seed=0):
    t = np.arange(N) * 0.01
    rng = np.random.default_rng(seed)
    A, w = rng.uniform(*amplitude, n), rng.uniform(0.5, 2, n)
    s, c = np.sin(np.outer(t, w)), np.cos(np.outer(t, w))
    return t, A * s, A * w * c, -A * w * w * s


def tables(workdir):
    t, q, qd, qdd = sine()
    write_trajectory_csv("rad.csv", t, q, qd, qdd)
    write_trajectory_csv("deg.csv", t, *(np.degrees(x) for x in (q, qd, qdd)))
    # Small angles (under 17 deg), fast: only the rates give it away (ur5: 3.15 rad/s).
    t, q, qd, qdd = sine(amplitude=(0.05, 0.3), seed=1)
    write_trajectory_csv("deg-small.csv", t, *(np.degrees(8 * x) for x in (q / 8, qd, qdd)))
    # Degree steps, all under 17 deg, at rest: whole numbers only.
    steps = np.round(np.degrees(q) / 5) * 5
    steps[0, 0] = 15.0
    write_trajectory_csv("deg-steps.csv", t, steps, 0 * q, 0 * q)


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("deg.csv", "turns"),
        ("deg-small.csv", "times its velocity limit"),
        ("deg-steps.csv", "every angle is a whole number"),
    ],
)
@pytest.mark.parametrize("command", ["torques", "gravity", "mass-matrix", "bias"])
def test_degrees_read_as_radians_warn(workdir, name, fragment, command):
    tables(workdir)
    if command in ("gravity", "mass-matrix") and fragment.startswith("times"):
        pytest.skip("reads no rates")
    result = invoke([command, "ur5", name, "-o", "out.csv"])
    assert result.exit_code == 0, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"rnea: warning: {name}: ")
    assert fragment in lines[0]
    assert "--degrees" in lines[0]
    # With --degrees: no warning.
    again = invoke([command, "ur5", name, "-o", "out2.csv", "--degrees"])
    assert again.exit_code == 0
    assert again.stderr == ""


def test_radians_and_degrees_given_are_quiet(workdir):
    tables(workdir)
    for seed in range(5):  # radians within the UR5's limits: no warning
        t, q, qd, qdd = sine(seed=seed, amplitude=(0.5, 2.5))
        write_trajectory_csv("rad.csv", t, q, qd, qdd)
        result = invoke(["torques", "ur5", "rad.csv", "-o", "tau.csv"])
        assert result.exit_code == 0
        assert result.stderr == ""
    # The warned table's torques are the radian table's once --degrees is given.
    t, q, qd, qdd = sine()
    write_trajectory_csv("rad.csv", t, q, qd, qdd)
    a = invoke(["torques", "ur5", "rad.csv"]).stdout
    b = invoke(["torques", "ur5", "deg.csv", "--degrees"]).stdout
    np.testing.assert_allclose(
        np.loadtxt(a.splitlines()[1:], delimiter=","),
        np.loadtxt(b.splitlines()[1:], delimiter=","),
        rtol=1e-9,
        atol=1e-9,
    )


def test_the_library_warns_too(workdir):
    model = rnea.load_robot("ur5")
    t, q, qd, qdd = sine()
    df = pd.DataFrame(
        {
            "t": t,
            **{
                f"{g}{i + 1}": np.degrees(a[:, i])
                for g, a in (("q", q), ("qd", qd), ("qdd", qdd))
                for i in range(6)
            },
        }
    )
    with pytest.warns(UserWarning, match="give degrees=True"):
        rnea.torques(model, df)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rnea.torques(model, df, degrees=True)


def test_a_wheel_turning_many_times_is_no_sign_of_degrees(workdir):
    """One continuous joint over 10 turns, the others small, in radians: no warning."""
    t, q, qd, qdd = sine()
    q[:, 5] = 6.0 * t * 2 * np.pi / t[-1] * 2  # 12 turns over the run
    qd[:, 5] = 24 * np.pi / t[-1]
    qdd[:, 5] = 0.0
    write_trajectory_csv("wheel.csv", t, q, qd, qdd)
    result = invoke(
        [
            "torques",
            "mr-3link",
            "wheel.csv",
            "--ignore-extra",
            "-c",
            "q3=q6",
            "-c",
            "qd3=qd6",
            "-c",
            "qdd3=qdd6",
            "-o",
            "tau.csv",
        ]
    )
    assert result.exit_code == 0, result.stderr
    assert result.stderr == "", result.stderr
    # The same table in degrees: every moving joint past 6 pi rad, the warning.
    write_trajectory_csv("deg.csv", t, *(np.degrees(x) for x in (q, qd, qdd)))
    result = invoke(["torques", "mr-3link", "deg.csv", "--ignore-extra", "-o", "tau.csv"])
    assert result.exit_code == 0
    assert "--degrees" in result.stderr


def test_a_file_name_with_bidi_controls_is_escaped_in_the_warning(workdir):
    """A warning names the table as errors do: a right-to-left override in the file's name
    is shown as an escape, never sent to the terminal."""
    import shutil

    tables(workdir)
    shutil.copy("deg.csv", "de\u202eg.csv")
    r = invoke(["torques", "ur5", "de\u202eg.csv"])
    assert r.exit_code == 0, r.stderr
    assert "\u202e" not in r.stderr
    assert "de\\u202eg.csv" in r.stderr


def test_the_peaks_per_column_are_those_of_the_plain_reduction():
    """The degrees check's blocked column maxima equal numpy's plain ones exactly, on any
    row count, with NaN and infinities left out."""
    from rnea.jobs.table import _peaks

    rng = np.random.default_rng(3)
    for n in (1, 63, 64, 65, 1000, 4099):
        for k in (1, 6):
            x = rng.normal(0, 3, (n, k))
            for bad in (None, np.nan, np.inf):
                if bad is not None:
                    x[n // 2, 0] = bad
                a = np.abs(x)
                with np.errstate(invalid="ignore"):
                    want = np.nanmax(np.where(np.isfinite(a), a, 0), 0)
                assert np.array_equal(_peaks(x), want)
