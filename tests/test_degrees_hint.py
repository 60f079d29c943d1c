"""A table in degrees read as radians gives torques some 16 times too large with exit 0:
every table command warns in one line that suggests --degrees (exit 0, the output as
without the warning), on rates over 3 times the robot's velocity limits, angles of many
turns, or angles that are all whole numbers (degree steps); never on a table in radians,
nor with --degrees."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from conftest import invoke

import rnea
from rnea.trajectory import write_csv


def sine(n=6, N=120, amplitude=(0.3, 1.2), seed=0):
    t = np.arange(N) * 0.01
    rng = np.random.default_rng(seed)
    A, w = rng.uniform(*amplitude, n), rng.uniform(0.5, 2, n)
    s, c = np.sin(np.outer(t, w)), np.cos(np.outer(t, w))
    return t, A * s, A * w * c, -A * w * w * s


def tables(workdir):
    t, q, qd, qdd = sine()
    write_csv("rad.csv", t, q, qd, qdd)
    write_csv("deg.csv", t, *(np.degrees(x) for x in (q, qd, qdd)))
    # Small angles (under 17 deg), fast: only the rates give it away (ur5: 3.15 rad/s).
    t, q, qd, qdd = sine(amplitude=(0.05, 0.3), seed=1)
    write_csv("deg-small.csv", t, *(np.degrees(8 * x) for x in (q / 8, qd, qdd)))
    # Degree steps, all under 17 deg, at rest: whole numbers only.
    steps = np.round(np.degrees(q) / 5) * 5
    steps[0, 0] = 15.0
    write_csv("deg-steps.csv", t, steps, 0 * q, 0 * q)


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
        write_csv("rad.csv", t, q, qd, qdd)
        result = invoke(["torques", "ur5", "rad.csv", "-o", "tau.csv"])
        assert result.exit_code == 0
        assert result.stderr == ""
    # The warned table's torques are the radian table's once --degrees is given.
    t, q, qd, qdd = sine()
    write_csv("rad.csv", t, q, qd, qdd)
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
    write_csv("wheel.csv", t, q, qd, qdd)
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
    write_csv("deg.csv", t, *(np.degrees(x) for x in (q, qd, qdd)))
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
