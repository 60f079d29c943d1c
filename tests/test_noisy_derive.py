"""Derivatives from noisy logs (issue 19): the default savgol window in time, the noise
estimate from a fit's residual, the warning with a window that helps, and time stamps that
are not seconds. The case is the issue's: a UR5 on a 500 Hz sine with 1e-4 rad of noise
(seeded), where 11 samples gave torque errors of 56 N m."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.jobs.differentiate import Derivation, _noise_sigma, derive
from rnea.trajectory import sine_trajectory

sys.path.insert(0, str(Path(__file__).parent))
from conftest import assert_one_line_error, invoke, read_csv, write_csv  # noqa: E402

pytest.importorskip("scipy")

SIGMA = 1e-4
DT = 0.002  # 500 Hz


def issue_case(seed=1):
    """(model, t, noisy q, exact torques) of the issue's log: UR5, 5 s at 500 Hz."""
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
def test_the_default_window_handles_the_issues_noisy_log(seed):
    """The issue measured 56 N m with 11 samples (peak torque 84 N m) and 1.1 N m with a
    0.1 s window. The default (0.1 s of samples) keeps the error inside the file well below
    that, and the 11-sample window reproduces the issue's figure."""
    model, t, q, tau = issue_case(seed)
    assert 60 < np.abs(tau).max() < 100
    whole, inside = torque_error(model, t, q, tau, Derivation())
    assert inside < 0.7 and whole < 1.6, (whole, inside)
    whole11, _ = torque_error(model, t, q, tau, Derivation("savgol", 11))
    assert whole11 > 30, whole11


def test_the_noise_is_estimated_from_the_fits_residual():
    """Within 10 % of the true sigma on every joint; on the clean log, far below it."""
    _, t, q, _ = issue_case()
    est = _noise_sigma(q)
    assert np.all(np.abs(est / SIGMA - 1) < 0.1), est
    clean = sine_trajectory(6, 2500, dt=DT, seed=0)[1]
    assert _noise_sigma(clean).max() < 1e-2 * SIGMA
    # Another level of noise, another estimate.
    q5 = clean + np.random.default_rng(9).normal(0, 5 * SIGMA, clean.shape)
    assert np.all(np.abs(_noise_sigma(q5) / (5 * SIGMA) - 1) < 0.1)


@pytest.mark.parametrize("how", [Derivation("savgol", 11), Derivation("savgol", "0.05s"),
                                 Derivation("central"), Derivation("spline")], ids=str)
def test_a_window_that_amplifies_the_noise_warns_with_one_that_does_not(how):
    """The warning names the noise, its share, and a window; derived with that window the
    torque error is below 1 N m inside the file, and no warning is given."""
    model, t, q, tau = issue_case()
    said = []
    derive(t, q, how, warnings=said)
    assert len(said) == 1, said
    m = re.search(r"--window ([0-9.]+)s", said[0])
    assert m and "q-double" not in said[0] and "\n" not in said[0], said[0]
    sigma = re.search(r"noise of about ([0-9.e+-]+) in q[1-6] ", said[0])
    assert sigma and abs(float(sigma.group(1)) / SIGMA - 1) < 0.1, said[0]
    if how.method != "savgol":
        assert "--method savgol" in said[0]
    better = Derivation("savgol", f"{m.group(1)}s")
    again = []
    derive(t, q, better, warnings=again)
    assert again == []
    assert torque_error(model, t, q, tau, better)[1] < 1.0


def test_no_warning_without_noise_or_with_the_default():
    model, t, q, tau = issue_case()
    said = []
    derive(t, q, Derivation(), warnings=said)
    assert said == []
    clean = sine_trajectory(6, 2500, dt=DT, seed=0)[1]
    derive(t, clean, Derivation("savgol", 11), warnings=said)
    derive(t, clean, Derivation("central"), warnings=said)
    assert said == []


def test_the_warning_on_the_command_line(tmp_path):
    """One line, rnea: warning: FILE: ..., from derive and from torques --derive (which
    names --derive-window); the output is written all the same."""
    _, t, q, _ = issue_case()
    path = write_csv(tmp_path / "log.csv", ["t"] + [f"q{i}" for i in range(1, 7)],
                     np.column_stack([t, q]))
    r = invoke(["derive", path, "--window", "11", "-o", tmp_path / "d.csv"])
    assert r.exit_code == 0, r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"rnea: warning: {path}: noise of about")
    assert "--window" in lines[0]
    assert read_csv(tmp_path / "d.csv")[1].shape == (2500, 19)
    r = invoke(["torques", "ur5", path, "--derive", "--derive-window", "11", "-o",
                tmp_path / "tau.csv"])
    assert r.exit_code == 0, r.output
    assert "rnea: warning:" in r.stderr and "--derive-window" in r.stderr
    r = invoke(["torques", "ur5", path, "--derive", "-o", tmp_path / "tau.csv"])
    assert r.exit_code == 0 and "warning" not in r.stderr, r.stderr


@pytest.mark.parametrize("scale,unit,word", [(1000, "ms", "milliseconds"),
                                             (10 ** 6, "us", "microseconds"),
                                             (10 ** 9, "ns", "nanoseconds")])
def test_integer_stamps_in_ms_or_ns_are_an_error_suggesting_time_unit(tmp_path, scale, unit,
                                                                      word):
    t = np.arange(200) * 0.002
    q = np.sin(t)[:, None] * np.ones(6)
    stamps = np.round(t * scale + 1_700_000_000 * (scale > 1000) * 1000)
    path = write_csv(tmp_path / "log.csv", ["t"] + [f"q{i}" for i in range(1, 7)],
                     np.column_stack([stamps, q]))
    for args in (["derive", path, "-o", tmp_path / "o.csv"],
                 ["torques", "ur5", path, "--derive", "-o", tmp_path / "o.csv"]):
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
