"""``rnea derive`` with --degrees, --start, --end, --every and --names: degrees give the
radian route's numbers in degrees, the range and --every select the rows before the
derivation (as ``torques --derive`` does), and ``derive`` then ``torques`` equals
``torques --derive`` with the same options, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import (
    assert_one_line_error,
    chain_robot,
    in_degrees,
    in_radians,
    invoke,
    joint,
    read_csv,
    rnea_cli,
    table_columns,
    write_csv,
)
from test_derive_se3 import floating_case, pose_table

import rnea


@pytest.fixture
def robot(tmp_path):
    """A random 4-joint chain with a prismatic and a helical joint (its file, its model)."""
    return chain_robot(tmp_path, 17)


def motion(n, K=240, dt=0.005, seed=5):
    rng = np.random.default_rng(seed)
    t = np.arange(K) * dt
    a, w, p = rng.uniform(0.2, 1.0, n), rng.uniform(1, 4, n), rng.uniform(0, 6, n)
    return t, a * np.sin(w * t[:, None] + p)


#: How close the degrees route comes to the radian route. The inputs differ by the round
#: trip radians(degrees(q)), an ulp, which qdd amplifies by about 1/dt^2 times the
#: method's noise gain, as it would any ulp of the input: savgol (smoothing) keeps it
#: within 1e-12 of the largest value, central differences within 2e-12 (at the one-sided
#: ends), the interpolating quintic spline 3e-10 (measured at dt = 5 ms).
TOL = {"savgol": 1e-12, "central": 1e-11, "spline": 1e-8}


@pytest.mark.parametrize("method", ["savgol", "spline", "central"])
def test_degrees_route_equals_the_radian_route(tmp_path, robot, method):
    path, model = robot
    n = model.n
    t, q = motion(n)
    header = ["t", *joint("q", n)]
    si = write_csv(tmp_path / "si.csv", header, np.column_stack([t, q]))
    deg = write_csv(tmp_path / "deg.csv", header, np.column_stack([t, in_degrees(model, q)]))
    # The radians --degrees reads: q's round trip through degrees.
    rt = write_csv(
        tmp_path / "rt.csv", header, np.column_stack([t, in_radians(model, in_degrees(model, q))])
    )
    rnea_cli("derive", si, "--robot", path, "-m", method, "-o", tmp_path / "a.csv")
    rnea_cli("derive", deg, "--robot", path, "-m", method, "--degrees", "-o", tmp_path / "b.csv")
    rnea_cli("derive", rt, "--robot", path, "-m", method, "-o", tmp_path / "c.csv")
    a, b, c = (table_columns(tmp_path / f"{x}.csv") for x in "abc")
    assert list(a) == list(b)
    tol = TOL[method]
    for g in ("qd", "qdd"):
        ref = in_degrees(model, np.column_stack([a[k] for k in joint(g, n)]))
        got = np.column_stack([b[k] for k in joint(g, n)])
        # Exactly the radian route on those radians, written in degrees.
        np.testing.assert_array_equal(
            got, in_degrees(model, np.column_stack([c[k] for k in joint(g, n)]))
        )
        np.testing.assert_allclose(got, ref, rtol=tol, atol=tol * np.abs(ref).max())
        # The prismatic joint stays in m/s, m/s^2: not scaled by 180/pi.
        np.testing.assert_allclose(
            got[:, 1], a[f"{g}2"], rtol=tol, atol=tol * np.abs(a[f"{g}2"]).max()
        )
    # derive --degrees | torques --degrees: the torques of the radian route.
    rnea_cli("torques", path, tmp_path / "a.csv", "-o", tmp_path / "ta.csv")
    rnea_cli("torques", path, tmp_path / "b.csv", "--degrees", "-o", tmp_path / "tb.csv")
    rnea_cli("torques", path, tmp_path / "c.csv", "-o", tmp_path / "tc.csv")
    ta, tb, tc = (read_csv(tmp_path / f"t{x}.csv")[1] for x in "abc")
    np.testing.assert_allclose(tb, tc, rtol=1e-12, atol=1e-12 * np.abs(tc).max())
    np.testing.assert_allclose(tb, ta, rtol=tol, atol=tol * np.abs(ta).max())
    # ... and a sizeable answer (degrees read as radians would be far off).
    rnea_cli("torques", path, tmp_path / "b.csv", "-o", tmp_path / "td.csv")
    assert np.abs(read_csv(tmp_path / "td.csv")[1] - ta).max() > 1e-3 * np.abs(ta).max()


def test_degrees_without_a_robot_treats_every_joint_as_an_angle(tmp_path):
    t, q = motion(3)
    header = ["t", *joint("q", 3)]
    si = write_csv(tmp_path / "si.csv", header, np.column_stack([t, q]))
    deg = write_csv(tmp_path / "deg.csv", header, np.column_stack([t, np.degrees(q)]))
    a = table_columns(rnea_cli("derive", si).stdout)
    b = table_columns(rnea_cli("derive", deg, "--degrees").stdout)
    # The end rows extrapolate, amplifying the ulp the degrees' round trip changes q by.
    for c in joint("qd", 3) + joint("qdd", 3):
        np.testing.assert_allclose(
            b[c], np.degrees(a[c]), rtol=1e-10, atol=1e-12 * np.abs(np.degrees(a[c])).max()
        )


def test_range_and_every_select_rows_before_deriving(tmp_path):
    """The kept rows are those of the range (inclusive, seconds after --time-unit) and
    every K-th of them; their columns are copied bit for bit (the time as it came in) and
    derived from the kept rows alone: the numbers of ``derive`` on a file of those rows.
    Where the method reaches only kept rows (central differences away from the ends of the
    range, without --every), they equal the full file's, bit for bit."""
    dt = 0.0078125  # exact in binary: the boundaries below are samples
    t, q = motion(3, K=200, dt=dt)
    header = ["t", *joint("q", 3)]
    src = write_csv(tmp_path / "x.csv", header, np.column_stack([t, q]))
    ms = write_csv(tmp_path / "ms.csv", header, np.column_stack([t * 1e3, q]))
    lo, hi = 40 * dt, 160 * dt
    for method in ("savgol", "spline", "central"):
        full = table_columns(rnea_cli("derive", src, "-m", method).stdout)
        for every in (1, 3):
            got = table_columns(
                rnea_cli(
                    "derive",
                    src,
                    "-m",
                    method,
                    "--start",
                    repr(lo),
                    "--end",
                    repr(hi),
                    "--every",
                    every,
                ).stdout
            )
            rows = np.arange(40, 161)[::every]
            np.testing.assert_array_equal(got["t"], t[rows])
            for c in joint("q", 3):
                np.testing.assert_array_equal(got[c], full[c][rows])
            sub = write_csv(tmp_path / "sub.csv", header, np.column_stack([t[rows], q[rows]]))
            alone = table_columns(rnea_cli("derive", sub, "-m", method).stdout)
            for c in got:
                np.testing.assert_array_equal(got[c], alone[c])
            if method == "central" and every == 1:
                inner = slice(2, -2)  # qdd of the second row uses the first's one-sided qd
                for c in joint("qd", 3) + joint("qdd", 3):
                    np.testing.assert_array_equal(got[c][inner], full[c][rows][inner])
            elif method == "savgol" and every == 1:
                # The fit differs near the range's ends, not inside (1e-9 of the signal).
                for c in joint("qdd", 3):
                    assert not np.array_equal(got[c][:3], full[c][rows][:3])
                    np.testing.assert_allclose(
                        got[c][15:-15],
                        full[c][rows][15:-15],
                        rtol=0,
                        atol=1e-9 * np.abs(full[c]).max(),
                    )
        # --time-unit ms: the same rows, the time column copied in ms.
        in_ms = table_columns(
            rnea_cli(
                "derive",
                ms,
                "-m",
                method,
                "--time-unit",
                "ms",
                "--start",
                repr(lo),
                "--end",
                repr(hi),
            ).stdout
        )
        ref = table_columns(
            rnea_cli("derive", src, "-m", method, "--start", repr(lo), "--end", repr(hi)).stdout
        )
        np.testing.assert_array_equal(in_ms["t"], t[40:161] * 1e3)
        for c in joint("qd", 3) + joint("qdd", 3):
            np.testing.assert_allclose(
                in_ms[c], ref[c], rtol=1e-9, atol=1e-9 * np.abs(ref[c]).max()
            )


def _same_torques(tmp_path, robot, traj, *opts, derive=()):
    """``derive ... | torques ...`` and ``torques --derive ...`` with the options ``opts``:
    their output tables (header, array)."""
    d = tmp_path / "d.csv"
    rnea_cli("derive", traj, "--robot", robot, *derive, *opts, "-o", d)
    a = rnea_cli("torques", robot, d, *_no_range(opts)).stdout
    dd = [x.replace("--", "--derive-", 1) for x in derive]
    b = rnea_cli("torques", robot, traj, "--derive", *dd, *opts).stdout
    return read_csv(a), read_csv(b)


def _no_range(opts):
    """``opts`` without --start, --end, --every and their values (derive applied them)."""
    out, skip = [], False
    for o in opts:
        if skip:
            skip = False
        elif o in ("--start", "--end", "--every"):
            skip = True
        else:
            out.append(o)
    return out


@pytest.mark.parametrize(
    ("opts", "derive"),
    [
        ((), ()),
        (("--start", "0.1", "--end", "0.9"), ()),
        (("--start", "0.1", "--every", "2"), ("--method", "spline")),
        (("--end", "0.7", "--every", "3"), ("--method", "central")),
        (("--time-unit", "ms", "--start", "0.2", "--end", "0.8"), ("--window", "31")),
    ],
)
def test_derive_then_torques_equals_torques_derive(tmp_path, opts, derive):
    t, q = motion(6, K=240, dt=0.005)
    ms = "ms" in opts
    traj = write_csv(
        tmp_path / "x.csv", ["t", *joint("q", 6)], np.column_stack([t * 1e3 if ms else t, q])
    )
    (ha, a), (hb, b) = _same_torques(tmp_path, "ur5", traj, *opts, derive=derive)
    assert ha == hb
    assert a.shape == b.shape
    assert a.shape[0] > 10
    np.testing.assert_array_equal(a, b)


def test_derive_then_torques_equals_torques_derive_in_degrees(tmp_path, robot):
    """Bit for bit but for the degrees' round trip (q in radians, derived, written in
    degrees, read back in radians: within a few ulps)."""
    path, model = robot
    t, q = motion(model.n)
    traj = write_csv(
        tmp_path / "x.csv", ["t", *joint("q", model.n)], np.column_stack([t, in_degrees(model, q)])
    )
    (ha, a), (hb, b) = _same_torques(
        tmp_path, path, traj, "--degrees", "--start", "0.3", "--every", "2"
    )
    assert ha == hb
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_floating_base_with_a_range(tmp_path):
    _model, path, t, pose, q, *_ = floating_case(tmp_path, N=300)
    traj = pose_table(tmp_path / "p.csv", t, pose, q)
    (ha, a), (hb, b) = _same_torques(
        tmp_path, str(path), traj, "--start", "0.1", "--end", "0.5", "--every", "2", "--degrees"
    )
    assert ha == hb
    assert a.shape[0] == 101
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    (ha, a), (hb, b) = _same_torques(
        tmp_path, str(path), traj, "--start", "0.1", "--end", "0.5", "--every", "2"
    )
    np.testing.assert_array_equal(a, b)


def test_names_joints(tmp_path):
    model = rnea.load_robot("ur5")
    t, q = motion(6, K=40)
    src = write_csv(
        tmp_path / "x.csv",
        ["t", *joint("q", 6), *joint("qd", 6)],
        np.column_stack([t, q, np.zeros_like(q)]),
    )
    r = rnea_cli("derive", src, "--robot", "ur5", "--names", "joints", "--derive", "all")
    h = r.stdout.splitlines()[0].split(",")
    assert h == (
        ["t"]
        + joint("q", 6)
        + [f"qd_{j}" for j in model.joint_names]
        + [f"qdd_{j}" for j in model.joint_names]
    )
    assert "qd1" in r.stderr  # the old qd columns were replaced, and said so
    plain = table_columns(rnea_cli("derive", src, "--robot", "ur5", "--derive", "all").stdout)
    named = table_columns(r.stdout)
    for i, j in enumerate(model.joint_names, 1):
        np.testing.assert_array_equal(named[f"qdd_{j}"], plain[f"qdd{i}"])


def test_errors(tmp_path):
    t, q = motion(3, K=40)
    no_t = write_csv(tmp_path / "no_t.csv", joint("q", 3), q)
    for opt in ("--start", "--end"):
        r = invoke(["derive", no_t, "--dt", "0.01", opt, "0.1"])
        assert_one_line_error(r, "no_t.csv", "--start and --end need a time column")
    # --every needs no time column: every 2nd row, the step 2 dt.
    got = table_columns(rnea_cli("derive", no_t, "--dt", "0.01", "--every", "2").stdout)
    ref = table_columns(
        rnea_cli(
            "derive", write_csv(tmp_path / "h.csv", joint("q", 3), q[::2]), "--dt", "0.02"
        ).stdout
    )
    for c in ref:
        np.testing.assert_array_equal(got[c], ref[c])
    src = write_csv(tmp_path / "x.csv", ["t", *joint("q", 3)], np.column_stack([t, q]))
    assert_one_line_error(
        invoke(["derive", src, "--names", "joints"]), "--names joints needs", "--robot"
    )
    assert_one_line_error(
        invoke(["derive", src, "--start", "0.5", "--end", "0.1"]), "--start 0.5 is after --end 0.1"
    )
    assert_one_line_error(
        invoke(["derive", src, "--start", "0.37"]), "x.csv", "need at least 3 rows"
    )
    assert invoke(["derive", src, "--every", "0"]).exit_code == 2
