"""Derivatives from noisy logs: the default savgol window in time, the noise estimate from
a fit's residual, the warning with a window that helps, and time stamps that are not
seconds. The main case: a UR5 on a 500 Hz sine with 1e-4 rad of noise (seeded), where 11
samples give torque errors of 56 N m."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.errors import RneaError
from rnea.jobs.differentiate import Derivation, Note, _noise_sigma, derive, derive_log
from rnea.trajectory import sine_trajectory

sys.path.insert(0, str(Path(__file__).parent))
from conftest import assert_one_line_error, invoke, read_csv, write_csv

pytest.importorskip("scipy")

SIGMA = 1e-4
DT = 0.002  # 500 Hz


def noisy_ur5_log(seed=1):
    """(model, t, noisy q, exact torques) of a noisy log: UR5, 5 s at 500 Hz."""
    model = rnea.load_robot("ur5")
    t, q, qd, qdd = sine_trajectory(6, 2500, dt=DT, seed=0)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    noisy = q + np.random.default_rng(seed).normal(0, SIGMA, q.shape)
    return model, t, noisy, tau


def torque_error(model, t, q, tau, how):
    """(max |error| over the file, inside it (half a window in from each end)), N m."""
    qd, qdd = derive(t, q, how)
    e = np.abs(rnea.inverse_dynamics(model, q, qd, qdd) - tau)
    return float(e.max()), float(e[60:-60].max())


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_default_window_handles_a_noisy_500_hz_log(seed):
    """11 samples give 56 N m (peak torque 84 N m), a 0.1 s window 1.1 N m. The default
    (0.1 s of samples) keeps the error inside the file well below that, and the 11-sample
    window reproduces the 56 N m."""
    model, t, q, tau = noisy_ur5_log(seed)
    assert 60 < np.abs(tau).max() < 100
    whole, inside = torque_error(model, t, q, tau, Derivation())
    assert inside < 0.7, (whole, inside)
    assert whole < 1.6, (whole, inside)
    whole11, _ = torque_error(model, t, q, tau, Derivation("savgol", 11))
    assert whole11 > 30, whole11


def test_the_noise_is_estimated_from_the_fits_residual():
    """Within 10 % of the true sigma on every joint; on the clean log, far below it."""
    _, _t, q, _ = noisy_ur5_log()
    est = _noise_sigma(q)
    assert np.all(np.abs(est / SIGMA - 1) < 0.1), est
    clean = sine_trajectory(6, 2500, dt=DT, seed=0)[1]
    assert _noise_sigma(clean).max() < 1e-2 * SIGMA
    # Another level of noise, another estimate.
    q5 = clean + np.random.default_rng(9).normal(0, 5 * SIGMA, clean.shape)
    assert np.all(np.abs(_noise_sigma(q5) / (5 * SIGMA) - 1) < 0.1)


@pytest.mark.parametrize("how", [Derivation("savgol", 11), Derivation("savgol", "0.05s")], ids=str)
def test_a_window_that_amplifies_the_noise_warns_with_one_that_does_not(how):
    """The warning names the noise, its share, and a window; derived with that window the
    torque error is below 1 N m inside the file, and no warning is given."""
    model, t, q, tau = noisy_ur5_log()
    said = []
    derive(t, q, how, warnings=said)
    assert len(said) == 1, said
    m = re.search(r"window='([0-9.]+)s'", said[0])
    assert m, said[0]
    assert "q-double" not in said[0], said[0]
    assert "\n" not in said[0], said[0]
    sigma = re.search(r"noise of about ([0-9.e+-]+) in q[1-6] ", said[0])
    assert sigma, said[0]
    assert abs(float(sigma.group(1)) / SIGMA - 1) < 0.1, said[0]
    better = Derivation("savgol", f"{m.group(1)}s")
    again = []
    derive(t, q, better, warnings=again)
    assert again == []
    assert torque_error(model, t, q, tau, better)[1] < 1.0


@pytest.mark.parametrize("how", [Derivation("central"), Derivation("spline")], ids=str)
def test_a_method_whose_noise_exceeds_the_signal_is_refused(how):
    """Without a window, central differences and the interpolating spline put more noise
    into qdd than the motion has acceleration (the torques would be mostly noise): refused,
    naming the default method, which chooses a window for the noise."""
    _, t, q, _ = noisy_ur5_log()
    with pytest.raises(RneaError, match="refusing to derive: noise of about") as info:
        derive(t, q, how)
    assert "method='local'" in str(info.value)
    assert "\n" not in str(info.value)
    # On the same motion without noise they are fine, and say nothing.
    clean = sine_trajectory(6, 2500, dt=DT, seed=0)[1]
    said = []
    derive(t, clean, how, warnings=said)
    assert said == []


def test_no_warning_without_noise_or_with_the_default():
    _model, t, q, _tau = noisy_ur5_log()
    said = []
    derive(t, q, Derivation(), warnings=said)
    assert [w for w in said if not isinstance(w, Note)] == []
    assert len(said) == 1
    assert "chosen for the noise" in said[0]
    said = []
    clean = sine_trajectory(6, 2500, dt=DT, seed=0)[1]
    derive(t, clean, Derivation("savgol", 11), warnings=said)
    derive(t, clean, Derivation("central"), warnings=said)
    assert said == []


def test_the_warning_on_the_command_line(tmp_path):
    """One line, rnea: warning: FILE: ..., from derive and from torques --derive (which
    names --derive-window); the output is written all the same. The default says what it
    chose in a note."""
    _, t, q, _ = noisy_ur5_log()
    path = write_csv(
        tmp_path / "log.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([t, q])
    )
    r = invoke(["derive", path, "--method", "savgol", "--window", "11", "-o", tmp_path / "d.csv"])
    assert r.exit_code == 0, r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"rnea: warning: {path}: noise of about")
    assert "(--window 0." in lines[0]
    assert read_csv(tmp_path / "d.csv")[1].shape == (2500, 19)
    r = invoke(
        [
            "torques",
            "ur5",
            path,
            "--derive",
            "--derive-method",
            "savgol",
            "--derive-window",
            "11",
            "-o",
            tmp_path / "tau.csv",
        ]
    )
    assert r.exit_code == 0, r.output
    assert "rnea: warning:" in r.stderr
    assert "(--derive-window 0." in r.stderr
    r = invoke(["torques", "ur5", path, "--derive", "-o", tmp_path / "tau.csv"])
    assert r.exit_code == 0, r.stderr
    assert "rnea: warning" not in r.stderr, r.stderr
    (line,) = r.stderr.splitlines()
    assert line.startswith(f"rnea: note: {path}: derived qd and qdd from q by local cubic")
    assert re.search(
        r"window 0\.[0-9]+s \(about [0-9]+ samples of 0\.002s\), chosen for "
        r"the noise: noise about 0\.0001[0-9]? in q[1-6]",
        line,
    ), line


@pytest.mark.parametrize(
    ("scale", "unit", "word"),
    [(1000, "ms", "milliseconds"), (10**6, "us", "microseconds"), (10**9, "ns", "nanoseconds")],
)
def test_integer_stamps_in_ms_or_ns_are_an_error_suggesting_time_unit(tmp_path, scale, unit, word):
    t = np.arange(200) * 0.002
    q = np.sin(t)[:, None] * np.ones(6)
    stamps = np.round(t * scale + 1_700_000_000 * (scale > 1000) * 1000)
    path = write_csv(
        tmp_path / "log.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([stamps, q])
    )
    for args in (
        ["derive", path, "-o", tmp_path / "o.csv"],
        ["torques", "ur5", path, "--derive", "-o", tmp_path / "o.csv"],
    ):
        r = invoke(args)
        assert_one_line_error(r, "log.csv", f"looks like {word}", f"give --time-unit {unit}")
        assert not (tmp_path / "o.csv").exists()
    # Seconds, even integer ones at 1 s steps... are not refused when --dt gives the step.
    path = write_csv(tmp_path / "log2.csv", ["q1"], q[:, :1])
    assert invoke(["derive", path, "--dt", "1", "-o", tmp_path / "o.csv"]).exit_code == 0


def test_time_unit_ms_reads_the_same_log(tmp_path):
    """With --time-unit ms the same log in ms gives the numbers of the log in seconds
    (derive copies the time column as it is; torques --derive too)."""
    t = np.arange(300) * 0.002
    q = np.sin(3 * t)[:, None] * np.linspace(0.5, 1, 6)
    names = ["t"] + [f"q{i}" for i in range(1, 7)]
    s = write_csv(tmp_path / "s.csv", names, np.column_stack([t, q]))
    ms = write_csv(tmp_path / "ms.csv", names, np.column_stack([np.round(t * 1000), q]))
    assert invoke(["derive", s, "-o", tmp_path / "a.csv"]).exit_code == 0
    r = invoke(["derive", ms, "--time-unit", "ms", "-o", tmp_path / "b.csv"])
    assert r.exit_code == 0, r.output
    a, b = read_csv(tmp_path / "a.csv")[1], read_csv(tmp_path / "b.csv")[1]
    assert np.array_equal(b[:, 0], np.round(t * 1000))
    assert np.allclose(a[:, 1:], b[:, 1:], rtol=1e-9, atol=1e-9)
    r = invoke(["torques", "ur5", ms, "--derive", "--time-unit", "ms", "-o", tmp_path / "c.csv"])
    assert r.exit_code == 0, r.output
    r = invoke(["torques", "ur5", s, "--derive", "-o", tmp_path / "d.csv"])
    assert r.exit_code == 0, r.output
    c, d = read_csv(tmp_path / "c.csv")[1], read_csv(tmp_path / "d.csv")[1]
    assert np.allclose(c[:, 1:], d[:, 1:], rtol=1e-9, atol=1e-9)


# ---------------------------------------------------------------------------------------
# Real logs: jittered and non-uniform stamps, repeated samples, gaps, measured qd. The
# reference is a closed form: a multi-sine per joint (three harmonics, 0.2-0.8 Hz), whose
# q, qd, qdd are exact at every stamp, through the robot's inverse dynamics.


def multisine(t, n, seed=0):
    rng = np.random.default_rng(seed)
    w = 2 * np.pi * np.array([0.2, 0.45, 0.8])
    a = rng.uniform(0.15, 0.4, (n, 3))
    phase = rng.uniform(0, 2 * np.pi, (n, 3))
    arg = w * t[:, None, None] + phase
    return (
        (a * np.sin(arg)).sum(-1),
        (a * w * np.cos(arg)).sum(-1),
        (-a * w * w * np.sin(arg)).sum(-1),
    )


def real_log(
    robot="panda",
    seconds=6.0,
    dt=1e-3,
    jitter=0.1,
    repeat=0.03,
    same_stamp=0.005,
    sigma=SIGMA,
    seed=1,
):
    """(model, t, measured q, exact qd, exact tau): stamps jittered by +-jitter of a step,
    a share ``repeat`` of the rows a stale copy of the row before (new stamp, same q) and
    ``same_stamp`` an exact duplicate row, Gaussian noise sigma on q."""
    model = rnea.load_robot(robot)
    rng = np.random.default_rng(seed)
    N = round(seconds / dt)
    t = (np.arange(N) + rng.uniform(-jitter, jitter, N)) * dt
    q, qd, qdd = multisine(t, model.n)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    qm = q + rng.normal(0, sigma, q.shape)
    for r in np.flatnonzero(rng.random(N) < repeat):
        if r:
            qm[r] = qm[r - 1]
    for r in np.flatnonzero(rng.random(N) < same_stamp):
        if r:
            qm[r], t[r] = qm[r - 1], t[r - 1]
    return model, t, qm, qd, tau


def relative_error(model, q, qd, qdd, tau) -> float:
    """RMS over rows and joints of the torque error, over the largest |tau|."""
    e = rnea.inverse_dynamics(model, q, qd, qdd) - tau
    return float(np.sqrt((e**2).mean()) / np.abs(tau).max())


def test_the_default_derives_a_jittered_log_with_repeated_samples():
    """+-10 % stamp jitter, 3 % stale rows, exact duplicates, sigma = 1e-4 rad at 1 kHz:
    the torques are within 2 % of the peak (RMS), measured at 8e-4. The interpolating
    spline, whose torques would be off by far more than the peak, is refused."""
    model, t, q, _, tau = real_log()
    res = derive_log(t, q)
    err = relative_error(model, q, res.qd, res.qdd, tau)
    assert err < 0.02, err
    assert err < 2e-3, err
    assert 0.05 < res.window_s < 0.3
    assert res.method == "local"
    assert (~res.kept).sum() > 100  # the stale rows were left out
    (note,) = res.notes
    assert "repeated samples" in note
    assert "chosen for the noise" in note
    with pytest.raises(RneaError, match="savgol needs"):
        derive_log(t, q, None, Derivation("savgol"))
    with pytest.raises(RneaError, match="spline needs distinct times"):
        derive_log(t, q, None, Derivation("spline"))
    distinct = np.r_[True, np.diff(t) > 0]
    with pytest.raises(RneaError, match="refusing to derive"):
        derive_log(t[distinct], q[distinct], None, Derivation("spline"))


def test_on_the_same_log_uniform_the_default_is_no_worse_than_savgol():
    """Uniform stamps, no repeats: the local fit's window balances bias and noise; its
    torques are at least as close as those of the savgol 0.1 s default it replaces (on the
    seed-1 log of 10 s: 7.53e-4 before, 7.53e-4 now; 0.9 of it on seeds 2 to 4)."""
    from rnea.jobs.differentiate import _savgol

    for seed in (2, 3):
        model, t, q, _, tau = real_log(seconds=10.0, jitter=0, repeat=0, same_stamp=0, seed=seed)
        t = np.arange(t.shape[0]) * 1e-3
        res = derive_log(t, q)
        new = relative_error(model, q, res.qd, res.qdd, tau)
        old = relative_error(model, q, *_savgol(t, q, Derivation("savgol"), None, "t"), tau)
        assert new <= old < 1e-3, (new, old)


def test_a_ros_bag_with_microsecond_jitter(tmp_path):
    """2 ms steps with +-20 us of jitter (a ROS bag's receive stamps): savgol refused them,
    naming a flag (--method) that torques does not have. The default derives them."""
    model, t, q, _, tau = real_log(
        "ur5", seconds=4.0, dt=2e-3, jitter=0.01, repeat=0, same_stamp=0, seed=3
    )
    res = derive_log(t, q)
    assert relative_error(model, q, res.qd, res.qdd, tau) < 0.02
    path = write_csv(
        tmp_path / "bag.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([t, q])
    )
    r = invoke(["torques", "ur5", path, "--derive", "-o", tmp_path / "tau.csv"])
    assert r.exit_code == 0, r.output
    assert r.stderr.startswith(f"rnea: note: {path}: derived qd and qdd from q by local")
    tau_cli = read_csv(tmp_path / "tau.csv")[1][:, 1:]
    assert np.sqrt(((tau_cli - tau) ** 2).mean()) < 0.02 * np.abs(tau).max()
    # savgol on these stamps names the flags of the command it runs under.
    r = invoke(
        ["torques", "ur5", path, "--derive", "--derive-method", "savgol", "-o", tmp_path / "x.csv"]
    )
    line = assert_one_line_error(
        r, "savgol needs uniformly sampled time", "--derive-method local (the default)"
    )
    assert "--method " not in line
    r = invoke(["derive", path, "--method", "savgol", "-o", tmp_path / "x.csv"])
    assert_one_line_error(r, "--method local (the default)")
    assert not (tmp_path / "x.csv").exists()


def test_gaps_split_the_log_into_segments_derived_apart():
    """Two pauses of the logger (0.4 s and 1 s): each segment is derived alone (a fit never
    spans a gap), said in the note; the torques stay within 2 % of the peak."""
    model, t, q, _, tau = real_log(seconds=8.0, repeat=0.01, same_stamp=0, seed=4)
    keep = ~(((t > 2.0) & (t < 2.4)) | ((t > 5.0) & (t < 6.0)))
    t, q, tau = t[keep], q[keep], tau[keep]
    res = derive_log(t, q)
    assert len(res.segments) == 3
    assert "2 gaps" in res.notes[0]
    assert "3 segments derived apart" in res.notes[0]
    assert relative_error(model, q, res.qd, res.qdd, tau) < 0.02
    # Apart: the second segment alone gives the same numbers.
    s, e = res.segments[1]
    alone = derive_log(t[s:e], q[s:e], None, Derivation("local", f"{res.window_s!r}s"))
    np.testing.assert_allclose(alone.qdd, res.qdd[s:e], rtol=1e-9, atol=1e-9)


def test_measured_velocities_are_used_and_all_rederives_them(tmp_path):
    """With qd columns (noisy, as encoders give), qdd is derived from them and they are
    kept; --derive all derives both from q."""
    model, t, q, qd, tau = real_log("ur5", seconds=4.0, repeat=0, same_stamp=0, seed=5)
    qd_meas = qd + np.random.default_rng(6).normal(0, 2e-3, qd.shape)
    res = derive_log(t, q, qd_meas)
    assert res.qd_source == "measured"
    assert res.qd is qd_meas
    assert relative_error(model, q, res.qd, res.qdd, tau) < 0.02
    assert "qdd from the measured qd by local quadratic fits" in res.notes[0]
    names = ["t"] + [f"{g}{i}" for g in ("q", "qd") for i in range(1, 7)]
    path = write_csv(tmp_path / "log.csv", names, np.column_stack([t, q, qd_meas]))
    out = {}
    for args in ([], ["--derive", "all"]):
        r = invoke(["derive", path, *args, "-o", tmp_path / "d.csv"])
        assert r.exit_code == 0, r.output
        header, data = read_csv(tmp_path / "d.csv")
        out[tuple(args)] = dict(zip(header, data.T))
        assert ("replaced the existing columns qd1" in r.stderr) == bool(args)
    assert np.array_equal(out[()]["qd3"], qd_meas[:, 2])
    assert not np.array_equal(out[("--derive", "all")]["qd3"], qd_meas[:, 2])
    np.testing.assert_allclose(out[()]["qdd3"], res.qdd[:, 2], rtol=1e-12, atol=1e-9)
    # torques --derive (bare) uses them too, --derive all does not; --derive log.csv still
    # reads log.csv as the trajectory.
    a = invoke(["torques", "ur5", "--derive", path, "-o", tmp_path / "a.csv"])
    b = invoke(["torques", "ur5", path, "--derive", "all", "-o", tmp_path / "b.csv"])
    assert a.exit_code == 0, (a.output, b.output)
    assert b.exit_code == 0, (a.output, b.output)
    ta, tb = read_csv(tmp_path / "a.csv")[1][:, 1:], read_csv(tmp_path / "b.csv")[1][:, 1:]
    np.testing.assert_allclose(
        ta, rnea.inverse_dynamics(model, q, qd_meas, res.qdd), rtol=1e-9, atol=1e-9
    )
    assert not np.allclose(ta, tb)
    assert (
        invoke(["torques", "ur5", path, "--derive", "qdd", "-o", tmp_path / "c.csv"]).exit_code == 0
    )
    q_only = write_csv(tmp_path / "q.csv", names[:7], np.column_stack([t, q]))
    assert_one_line_error(
        invoke(["torques", "ur5", q_only, "--derive", "qdd", "-o", tmp_path / "c.csv"]),
        "--derive qdd derives qdd from measured qd",
        "--derive all",
    )


def test_the_local_fit_is_a_weighted_polynomial_fit_on_the_stamps():
    """Independent of the implementation: at an inner row, the derivatives are those of
    numpy.polyfit with weights sqrt(1 - u^2) over the window; a cubic is found exactly on
    any stamps (repeated ones too), at every row including the ends."""
    rng = np.random.default_rng(8)
    t = np.sort(rng.uniform(0, 2, 400))
    t[50] = t[49]
    y = np.sin(3 * t) + rng.normal(0, 1e-3, t.shape)
    res = derive_log(t, y[:, None], None, Derivation("local", "0.3s"))
    r = 200
    u = (t - t[r]) / 0.15
    inside = np.abs(u) < 1
    c = np.polyfit(t[inside] - t[r], y[inside], 3, w=np.sqrt(1 - u[inside] ** 2))
    assert abs(res.qd[r, 0] - c[2]) < 1e-9
    assert abs(res.qdd[r, 0] - 2 * c[1]) < 1e-7
    cubic = 1 - 2 * t + 0.5 * t**2 - 0.7 * t**3
    res = derive_log(t, cubic[:, None], None, Derivation("local", "0.1s"))
    np.testing.assert_allclose(res.qd[:, 0], -2 + t - 2.1 * t**2, atol=1e-9)
    np.testing.assert_allclose(res.qdd[:, 0], 1 - 4.2 * t, atol=1e-7)


def test_float_millisecond_stamps_are_refused_unless_the_unit_is_given(tmp_path):
    """pandas writes ms stamps as floats (0.0, 2.0, 4.0, ...): a median step of 0.5 or more
    with more than a few hundred rows is refused like integer stamps; --time-unit s takes
    them as seconds, --time-unit ms as milliseconds."""
    model, t, q, _, _ = real_log("ur5", seconds=1.0, dt=2e-3, jitter=0.0, repeat=0, same_stamp=0)
    path = write_csv(
        tmp_path / "ms.csv",
        ["t"] + [f"q{i}" for i in range(1, 7)],
        np.column_stack([t * 1000.0 + 0.25, q]),
    )
    for args in (["derive", path], ["torques", "ur5", path, "--derive"]):
        r = invoke([*args, "-o", tmp_path / "o.csv"])
        assert_one_line_error(
            r,
            "ms.csv",
            "time stamps 2 apart: t looks like milliseconds",
            "give --time-unit ms",
            "--time-unit s if they are seconds",
        )
        assert not (tmp_path / "o.csv").exists()
        assert invoke([*args, "--time-unit", "ms", "-o", tmp_path / "o.csv"]).exit_code == 0
        assert invoke([*args, "--time-unit", "s", "-o", tmp_path / "o.csv"]).exit_code == 0
        (tmp_path / "o.csv").unlink()
    with pytest.raises(RneaError, match=r"time_unit='ms' \(or derive=Derivation\(check_unit"):
        rnea.torques(
            model,
            __import__("pandas").DataFrame(
                dict(
                    zip(
                        ["t"] + [f"q{i}" for i in range(1, 7)],
                        np.column_stack([t * 1000.0 + 0.25, q]).T,
                    )
                )
            ),
            derive=True,
        )
    # A short table of slow float stamps is seconds (a 2 s step is a plausible slow log).
    short = np.arange(50) * 2.0 + 0.5
    derive_log(short, np.sin(0.01 * short)[:, None], None, Derivation("central"))


def test_whole_ms_stamps_off_by_rounding_are_integer_stamps(tmp_path):
    # seconds * 1000 in floating point: 70.00000000000001, a short table (not > 300 rows)
    t = np.arange(200) * 0.01 * 1000.0
    assert not np.all(t == np.round(t))
    q = np.sin(np.outer(t * 1e-3, np.arange(1, 7)))
    path = write_csv(
        tmp_path / "ms.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([t, q])
    )
    r = invoke(["torques", "ur5", path, "--derive", "-o", tmp_path / "o.csv"])
    assert_one_line_error(r, "integer time stamps 10 apart", "give --time-unit ms")
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (
            ["torques", "ur5", "{log}", "--derive", "--derive-window", "0.0001s"],
            "--derive-window 0.0001s weighs 1 sample",
        ),
        (["derive", "{log}", "--derive", "all", "--window", "3"], "--window 3"),
    ],
)
def test_a_fixed_window_too_small_to_fit_is_an_error(tmp_path, args, fragment):
    # the local fit's normal equations would be singular (a traceback)
    _model, t, q, _, _ = real_log("ur5", seconds=1.0, dt=1e-2, jitter=0.0, repeat=0, same_stamp=0)
    log = write_csv(
        tmp_path / "log.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([t, q])
    )
    r = invoke([a.replace("{log}", log) for a in args] + ["-o", tmp_path / "o.csv"])
    assert_one_line_error(r, "log.csv", fragment, "a local fit of degree", "needs at least")
    assert not (tmp_path / "o.csv").exists()


def test_irregular_stamps_with_stale_rows_and_measured_velocities():
    """Steps anywhere from 0.7 to 8.8 ms, 5 % stale rows (q and qd repeated), noise on q
    and qd: from q and from the measured qd, torques within 2 % of the peak (measured at
    1.2e-3 and 7e-4); the interpolating spline, whose torques are far off, is refused."""
    model = rnea.load_robot("panda")
    rng = np.random.default_rng(3)
    t = np.r_[0, np.cumsum(rng.uniform(0.7e-3, 8.8e-3, 3000))]
    q, qd, qdd = multisine(t, model.n)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    qm = q + rng.normal(0, SIGMA, q.shape)
    qdm = qd + rng.normal(0, 1e-3, q.shape)
    for r in np.flatnonzero(rng.random(t.shape[0]) < 0.05):
        if r:
            qm[r], qdm[r] = qm[r - 1], qdm[r - 1]
    for measured in (None, qdm):
        res = derive_log(t, qm, measured, Derivation(window="auto"))
        assert relative_error(model, qm, res.qd, res.qdd, tau) < 0.02
        assert "repeated samples" in res.notes[0]
    with pytest.raises(RneaError, match="refusing to derive"):
        derive_log(t, qm, None, Derivation("spline"))


def test_a_fixed_local_window_is_checked_against_the_noise(tmp_path):
    """--window on the default method: the same check as the other methods' (a warning
    past 2 %, naming the option to leave out, in the command's words)."""
    _, t, q, _ = noisy_ur5_log()
    res = derive_log(t, q, None, Derivation("local", "0.02s"))
    (w,) = res.warnings
    assert "with local over 0.02s" in w
    assert "leave out window to have the window chosen" in w
    assert derive_log(t, q, None, Derivation("local", "0.15s")).warnings == []
    path = write_csv(
        tmp_path / "log.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([t, q])
    )
    r = invoke(
        ["torques", "ur5", path, "--derive", "--derive-window", "20ms", "-o", tmp_path / "tau.csv"]
    )
    assert r.exit_code == 0, r.stderr
    assert "leave out --derive-window to have" in r.stderr, r.stderr
