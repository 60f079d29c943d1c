"""rnea excite: the Fourier series, its limits, the condition number it reaches, and the
command's one-line errors."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import RUN, read_csv, rnea_cli

import rnea
from rnea.jobs import excite as ex

pytest.importorskip("scipy")

PENDULUM = Path(__file__).resolve().parent / "data" / "urdf" / "double_pendulum.urdf"


def excite(*args):
    """``rnea excite`` in a process of its own, as a user runs it (the console script keeps
    BLAS to one thread; in this process a threaded BLAS would wait for busy cores on its
    small calls). Returns its stderr."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    p = subprocess.run(
        [*RUN, "excite", *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
    )
    assert p.returncode == 0, p.stderr
    return p.stderr


ARGS = [
    "--q-limits=-1.5:1.5,-2:1,-1:2",
    "--qd-limits",
    "1.5,2,2.5",
    "--qdd-limits",
    "4",
    "--harmonics",
    "3",
    "--rate",
    "200",
]


def _table(path, n):
    header, data = read_csv(path)
    assert header == ["t"] + [f"{c}{i}" for c in ("q", "qd", "qdd") for i in range(1, n + 1)]
    return data[:, 0], data[:, 1 : n + 1], data[:, n + 1 : 2 * n + 1], data[:, 2 * n + 1 :]


def _cond_from_regressor_table(path, model):
    """The condition number straight from `rnea regressor`'s table as identify defines it:
    columns scaled to unit norm, the largest singular value over the r-th, r the rank."""
    rnea_cli("regressor", model.name, path, "-o", "Y.csv")
    _, Y = read_csv("Y.csv")
    W = Y[:, 1:].reshape(-1, model.n, 10 * model.n).reshape(-1, 10 * model.n)
    d = np.linalg.norm(W, axis=0)
    W = W[:, d > 1e-9 * d.max()] / d[d > 1e-9 * d.max()]
    s = np.linalg.svd(W, compute_uv=False)
    r = int((s > 1e-6 * s[0]).sum())
    return s[0] / s[r - 1], r


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One optimised trajectory of mr-3link: (its path, stderr)."""
    path = tmp_path_factory.mktemp("excite") / "traj.csv"
    return path, excite("mr-3link", "-o", path, *ARGS)


def test_excite_keeps_the_limits_and_its_rates_are_those_of_q(run):
    path, err = run
    t, q, qd, qdd = _table(path, 3)
    assert t[0] == 0
    assert t[-1] == pytest.approx(10.0)
    assert len(t) == 2001
    lo, hi = np.array([-1.5, -2, -1]), np.array([1.5, 1, 2])
    assert (q >= lo).all()
    assert (q <= hi).all()
    assert (np.abs(qd) <= [1.5, 2, 2.5]).all()
    assert (np.abs(qdd) <= 4).all()
    # The limits are used, not left far away.
    assert (np.abs(qd) / [1.5, 2, 2.5]).max() > 0.5
    # qd and qdd are q's derivatives: central differences of the written rows.
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(q, dt, axis=0)[1:-1], qd[1:-1], atol=2e-4)
    np.testing.assert_allclose(np.gradient(qd, dt, axis=0)[1:-1], qdd[1:-1], atol=2e-3)
    # At rest at both ends (the series is periodic).
    np.testing.assert_allclose(np.vstack([qd[[0, -1]], qdd[[0, -1]]]), 0.0, atol=1e-9)
    np.testing.assert_allclose(q[0], q[-1], atol=1e-9)
    assert "condition number" in err


def test_excite_beats_random_feasible_series_and_reports_the_true_condition(run, workdir):
    model = rnea.load_robot("mr-3link")
    path, err = run
    reported = float(err.split("condition number ")[1].split()[0])
    cond, r = _cond_from_regressor_table(path, model)
    assert reported == pytest.approx(cond, rel=1e-3)
    assert f"{r} base parameters" in err
    # Random series inside the same limits (the generator's own, other seeds).
    limits = ex.joint_limits(model, "-1.5:1.5,-2:1,-1:2", "1.5,2,2.5", "4")
    series = ex.Fourier(3, 3, 0.1)
    t = np.arange(2001) / 200.0
    shape = ex.structure(model)
    for seed in range(5):
        x = ex.random_start(series, limits, np.random.default_rng(100 + seed), fill=0.9)
        x = ex.fit_inside(series, x, t, limits)
        q, qd, qdd = series.evaluate(x, t)
        assert (q >= limits.lower).all()
        assert (np.abs(qd) <= limits.qd).all()
        assert cond < ex.condition(model, q, qd, qdd, shape)


def test_excite_same_seed_same_bytes(workdir):
    args = ["--q-limits=-1:1", "--qd-limits", "1", "--harmonics", "2", "--rate", "20"]
    excite("mr-3link", "-o", "a.csv", *args)
    excite("mr-3link", "-o", "b.csv", *args)
    err = excite(
        "mr-3link",
        "-o",
        "c.csv",
        "--q-limits=-0.8765:0.8765",
        "--qd-limits",
        "0.9876",
        "--harmonics",
        "2",
        "--rate",
        "20",
        "--seed",
        "7",
        "--duration",
        "7.5",
        "--precision",
        "2",
    )
    assert "not a whole number of periods" in err
    # Two digits, and still inside limits that two digits do not write.
    _, q, qd, _ = _table("c.csv", 3)
    assert (np.abs(q) <= 0.8765).all()
    assert (np.abs(qd) <= 0.9876).all()
    assert np.abs(q).max() > 0.7
    a, b, c = (Path(f).read_bytes() for f in ("a.csv", "b.csv", "c.csv"))
    assert a == b
    assert a != c


def test_excite_takes_a_urdf_robots_limits(workdir):
    # The pendulum's URDF has lower = upper = 0: given a range, it is used.
    text = PENDULUM.read_text().replace('lower="0"', 'lower="-1.2"')
    Path("p.urdf").write_text(
        text.replace('upper="0"', 'upper="0.8"').replace('velocity="0"', 'velocity="1.5"')
    )
    excite("p.urdf", "-o", "p.csv", "--harmonics", "2", "--rate", "20")
    lim = ex.urdf_limits("p.urdf", ["joint1", "joint2"])
    assert lim == {"joint1": (-1.2, 0.8, 1.5), "joint2": (-1.2, 0.8, 1.5)}
    assert set(lim) == {"joint1", "joint2"}
    _, q, qd, _ = _table("p.csv", 2)
    for j, name in enumerate(("joint1", "joint2")):
        lo, hi, v = lim[name]
        assert lo <= q[:, j].min()
        assert q[:, j].max() <= hi
        assert np.abs(qd[:, j]).max() <= v


def test_excite_errors_are_one_line(fails, monkeypatch):
    fails(["excite", PENDULUM, "-o", "OUT"], "no joint position limits", "joint1, joint2")
    fails(["excite", "mr-3link", "-o", "OUT"], "no joint position limits", "--q-limits")
    fails(["excite", "mr-3link", "-o", "OUT", "--q-limits", "1:0"], "LO < HI")
    fails(["excite", "mr-3link", "-o", "OUT", "--q-limits=-1:1,0:1"], "3 of them")
    fails(
        ["excite", "mr-3link", "-o", "OUT", "--q-limits=-1:1"], "no joint velocity", "--qd-limits"
    )
    fails(["excite", "mr-3link", "-o", "OUT", "--q-limits=-1:1", "--qd-limits", "0"], "> 0")
    fails(
        ["excite", "mr-3link", "-o", "OUT", "--q-limits=-1:1", "--qd-limits", "1", "--rate", "0"],
        "--rate",
    )
    monkeypatch.setitem(sys.modules, "scipy.optimize", None)
    fails(
        ["excite", "mr-3link", "-o", "OUT", "--q-limits=-1:1", "--qd-limits", "1"],
        "needs scipy",
        "rnea[derive]",
    )


def test_excite_friction_terms_add_their_columns(workdir):
    """Viscous columns (qd_i) are independent of the rigid body's (quadratic in qd): three
    more base parameters than mr-3link's 17."""
    err = excite(
        "mr-3link",
        "-o",
        "f.csv",
        "--q-limits=-1:1",
        "--qd-limits",
        "1",
        "--harmonics",
        "2",
        "--rate",
        "20",
        "--friction",
        "viscous",
    )
    assert "20 base parameters" in err
    assert ex.structure(rnea.load_robot("mr-3link")).rank == 17
