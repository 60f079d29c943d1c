"""The physically consistent identification: the convex program against an SDP solver
(cvxpy) and against linear least squares where no constraint binds, the targets on
simulated arms (recovery, held-out RMS at the noise floor, never worse than the plain
fit), payload only, derived rates, several logs, the report's formats, and the real
TIAGo log."""

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from conftest import run, write_log
from test_identify import (
    assert_recovered,
    excitation,
    measured_log,
    perturbed,
    ur5_with_friction,
)

import rnea
from rnea.jobs import consistent as cons
from rnea.jobs import identify as ident
from rnea.kernel import regressor as reg

SHARED = Path(__file__).resolve().parents[2] / "shared"
TIAGO = SHARED / "data" / "tiago-identification"


def problem(model, rows, seed, noise, friction=False):
    """(acc, Y (N, n, p), tau (N, n)) of ``model`` along an excitation with Gaussian torque
    noise of ``noise`` times the RMS torque."""
    _, q, qd, qdd = excitation(model.n, rows, seed)
    Y = reg.regressor(model, q, qd, qdd, friction=friction)
    tau = Y @ reg.parameters(model, friction)
    rng = np.random.default_rng(seed)
    tau = tau + noise * np.sqrt((tau**2).mean()) * rng.standard_normal(tau.shape)
    acc = ident.Accumulator(model.n, Y.shape[2], ident.joint_support(model, Y.shape[2]))
    acc.add(Y, tau)
    return acc, Y, tau


def test_pseudo_inertias_and_projection():
    rng = np.random.default_rng(3)
    pi = rng.normal(size=(6, 10))
    J = cons.pseudo_inertias(pi)
    for j in range(6):
        np.testing.assert_array_equal(J[j], reg.pseudo_inertia(pi[j]))
    np.testing.assert_allclose(cons.parameters_of(J), pi, rtol=0, atol=1e-15)
    s = np.ones((6, 10))
    projected = cons.project(pi, s)
    assert (cons.consistency_margin(projected, s) >= cons.PROJECT_EPS * (1 - 1e-6)).all()
    # A consistent body is its own projection; an inconsistent one moves to the boundary,
    # no nearer point being consistent (the eigenvalue clip is the nearest in that metric).
    good = cons.consistency_margin(pi, s) >= cons.PROJECT_EPS
    np.testing.assert_array_equal(projected[good], pi[good])
    bad = np.flatnonzero(~good)[0]
    K = cons.pseudo_inertias(pi[bad : bad + 1])[0] / np.sqrt(
        np.outer([0.5, 0.5, 0.5, 1], [0.5, 0.5, 0.5, 1])
    )
    w = np.linalg.eigvalsh(K)
    dist = np.sqrt(np.sum(np.minimum(w - cons.PROJECT_EPS, 0) ** 2))
    Kp = cons.pseudo_inertias(projected[bad : bad + 1])[0] / np.sqrt(
        np.outer([0.5, 0.5, 0.5, 1], [0.5, 0.5, 0.5, 1])
    )
    assert np.linalg.norm(Kp - K) == pytest.approx(dist, rel=1e-9)


def sdp_reference(R, z, total, prior, s, links, terms, weight):
    """The same problem by cvxpy's SDP solver (Clarabel)."""
    cp = pytest.importorskip("cvxpy")
    x = cp.Variable(len(prior))
    c = 1 / np.sqrt(total)
    objective = cp.sum_squares(c * (R @ x - z)) + weight * cp.sum_squares(
        cp.multiply(1 / s, x - prior)
    )
    constraints = []
    for j in links:
        m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz = [x[10 * j + i] for i in range(10)]
        h = (Ixx + Iyy + Izz) / 2
        constraints.append(
            cp.bmat(
                [
                    [h - Ixx, -Ixy, -Ixz, hx],
                    [-Ixy, h - Iyy, -Iyz, hy],
                    [-Ixz, -Iyz, h - Izz, hz],
                    [hx, hy, hz, m],
                ]
            )
            >> 0
        )
    constraints += [x[i] >= lo for i, lo in terms if lo is not None]
    free = {10 * j + k for j in links for k in range(10)} | {i for i, _ in terms}
    constraints += [x[i] == prior[i] for i in range(len(prior)) if i not in free]
    prob = cp.Problem(cp.Minimize(objective), constraints)
    prob.solve(solver="CLARABEL")
    return x.value, prob.value


@pytest.mark.parametrize("seed", [1, 2])
def test_binding_constraints_agree_with_an_sdp_solver(seed):
    """Few rows, much noise, friction: the plain fit is inconsistent; the barrier method
    reaches the SDP solver's optimum (or below it), its links consistent, its friction
    >= 0."""
    truth = rnea.load_robot("ur5")
    d = truth.to_dict()
    for link in d["links"]:
        link.update(viscous=0.05, coulomb=0.1)
    truth = rnea.from_dict(d)
    acc, Y, _tau = problem(truth, 60, seed, noise=0.3, friction=True)
    prior = reg.parameters(perturbed(truth, seed), True)
    names = reg.parameter_names(truth, True)
    s = ident.parameter_scales(prior, 6, True)
    ols = ident.solve(acc, prior, names, scales=s)
    assert not all(
        ident.is_consistent(lo, hi) for _, lo, hi in ident.consistency(truth, ols.parameters)
    )
    R, total = acc.R, acc.tt.sum()
    D = np.sqrt((R[:-1, :-1] ** 2).sum(axis=0))
    s = ident._fill_scales(s, total, D)
    terms = ident.term_bounds(names, 6, range(len(names)))
    fit = cons.fit(
        R[:-1, :-1],
        R[:-1, -1],
        total,
        prior,
        s,
        range(6),
        terms,
        weight=1e-6,
        starts=[ols.parameters],
    )
    x, best = sdp_reference(R[:-1, :-1], R[:-1, -1], total, prior, s, range(6), terms, 1e-6)
    assert fit.start == "barrier"
    assert fit.cost <= best * (1 + 1e-6) + 1e-12, (fit.cost, best)
    assert fit.cost >= best * (1 - 1e-4)  # the solver's own accuracy
    assert all(
        ident.is_consistent(lo, hi) for _, lo, hi in ident.consistency(truth, fit.parameters)
    )
    assert (fit.parameters[60:] >= 0).all()
    # The same torques as the SDP's solution (the problem is strictly convex with w > 0).
    np.testing.assert_allclose(Y @ fit.parameters, Y @ x, rtol=0, atol=1e-3 * np.abs(Y @ x).max())


def test_where_nothing_binds_it_is_regularised_least_squares():
    """A well-excited log: the consistent fit is the linear least squares with the prior
    term, computed here from the raw rows (not the streamed factor)."""
    truth = rnea.load_robot("mr-3link")
    acc, Y, tau = problem(truth, 3000, 4, noise=0.01)
    prior = reg.parameters(perturbed(truth, 4))
    s = ident.parameter_scales(prior, 3)
    w = 1e-4
    fit = cons.fit(acc.R[:-1, :-1], acc.R[:-1, -1], acc.tt.sum(), prior, s, range(3), weight=w)
    A = np.vstack([Y.reshape(-1, 30) / np.sqrt((tau**2).sum()), np.sqrt(w) * np.diag(1 / s)])
    b = np.concatenate([tau.ravel() / np.sqrt((tau**2).sum()), np.sqrt(w) * prior / s])
    ref = np.linalg.lstsq(A, b, rcond=None)[0]
    assert fit.start == "unconstrained"
    np.testing.assert_allclose(fit.parameters, ref, rtol=1e-7, atol=1e-9)


@pytest.fixture(scope="module")
def arm_with_friction(tmp_path_factory):
    """A UR5 with armature, viscous and Coulomb friction, a log at 1 % noise, and a prior
    30 % off with no motor terms."""
    tmp = tmp_path_factory.mktemp("friction")
    truth = ur5_with_friction()
    path, tau, *_ = measured_log(tmp / "log.csv", truth, rows=30001, seed=2)
    prior_d = perturbed(truth, 3).to_dict()
    for link in prior_d["links"]:
        link.update(armature=0.0, viscous=0.0, coulomb=0.0, coulomb_velocity=0.05)
    return truth, rnea.from_dict(prior_d), path, tau, tmp


def test_known_parameters_and_friction_recovered_to_one_percent(arm_with_friction):
    truth, prior, path, _tau, tmp = arm_with_friction
    result = ident.identify(
        prior, path, str(tmp / "id.yaml"), friction=True, report=str(tmp / "r.json")
    )
    assert result.method == "consistent"
    assert result.consistent.all()
    assert_recovered(result, reg.parameters(truth, True), tol=0.01)
    model = rnea.load_robot(str(tmp / "id.yaml"))
    np.testing.assert_allclose(
        reg.parameters(model, True, frames=prior.M), result.parameters, rtol=0, atol=1e-12
    )


def test_held_out_at_the_noise_floor_and_never_worse_than_the_plain_fit(arm_with_friction):
    _truth, prior, path, tau, tmp = arm_with_friction
    sigma = 0.01 * np.sqrt((tau**2).mean())
    runs = {
        m: ident.identify(
            prior,
            path,
            str(tmp / f"{m}.yaml"),
            friction=True,
            report=str(tmp / f"{m}.md"),
            holdout="30%",
            method=m,
        )
        for m in ("consistent", "ols")
    }
    held = {m: r.held_out["identified"].rms for m, r in runs.items()}
    prior_rms = runs["consistent"].held_out["prior"].rms
    assert (held["consistent"] < prior_rms).all()
    assert (held["consistent"] < 1.1 * sigma).all(), held["consistent"] / sigma
    assert (held["consistent"] <= 1.05 * held["ols"]).all()
    assert runs["consistent"].held_out["identified"].rows == 9000
    assert runs["consistent"].rows == 21001
    text = (tmp / "consistent.md").read_text()
    assert "## Held-out rows" in text
    assert "prior RMS" in text


@pytest.mark.parametrize("name", ["panda", "puma560"])
def test_simulated_arms_identified_consistent_at_the_noise_floor(tmp_path, name):
    truth = rnea.load_robot(name)
    path, _tau, *_ = measured_log(tmp_path / "log.csv", truth, rows=6001, seed=7)
    val, tau_val, *_ = measured_log(tmp_path / "val.csv", truth, rows=3001, seed=8)
    prior = perturbed(truth, 9)
    r = ident.identify(
        prior, path, str(tmp_path / "id.yaml"), report=str(tmp_path / "r.txt"), validate=[val]
    )
    assert r.consistent.all()
    v = r.validation
    # Below the prior's on every joint, but for the Puma's wrist joints whose torques are
    # below the noise (both robots at the floor there, a hair apart).
    assert (v["identified"].rms < v["prior"].rms * 1.001).all()
    assert np.sum(v["identified"].rms ** 2) < 0.5 * np.sum(v["prior"].rms ** 2)
    floor = 0.01 * np.sqrt((tau_val**2).mean())  # the validation log's noise
    assert (v["identified"].rms < 1.1 * floor).all(), v["identified"].rms / floor
    assert "validation logs" in (tmp_path / "r.txt").read_text()


def test_payload_only(tmp_path):
    """An unknown tool on the UR5's last link: --only identifies that link's ten, every
    other parameter stays the prior's exactly."""
    base = rnea.load_robot("ur5")
    d = base.to_dict()
    tool = reg.spatial_inertia([1.5, 0.0, 0.0, 0.15, 0.02, 0.0, 0.02, 0.0, 0.0, 0.01])
    d["links"][-1]["G"] = (np.array(d["links"][-1]["G"]) + tool).tolist()
    truth = rnea.from_dict(d)
    path, *_ = measured_log(tmp_path / "log.csv", truth, rows=6001, seed=3)
    out = tmp_path / "id.yaml"
    res = run("identify", "ur5", path, "--only", "-o", out, "--report", tmp_path / "r.json")
    assert res.exit_code == 0, res.stderr
    got = reg.parameters(rnea.load_robot(str(out)), frames=base.M)
    np.testing.assert_array_equal(got[:50], reg.parameters(base)[:50])
    rep = json.loads((tmp_path / "r.json").read_text())
    assert rep["fitted"] == sorted(f"6_{p}" for p in reg.INERTIAL_NAMES)
    pt = reg.parameters(truth)
    # The last link's mass is identifiable from a wrist that tilts (gravity on its moment).
    for name in ("6_m", "6_mcz"):
        k = list(rep["parameters"]).index(name)
        assert got[k] == pytest.approx(pt[k], rel=0.02), name
    # The same by name, and a name that is not a link.
    res = run("identify", "ur5", path, "--only", "wrist_3_link", "-o", tmp_path / "b.yaml")
    assert res.exit_code == 0, res.stderr
    np.testing.assert_array_equal(
        reg.parameters(rnea.load_robot(str(tmp_path / "b.yaml")), frames=base.M), got
    )
    # A first guess of the tool (--payload) as the prior: the same identifiable values.
    res = run(
        "identify", "ur5", path, "--payload", "1.0:0,0,0.05", "--only", "-o", tmp_path / "g.yaml"
    )
    assert res.exit_code == 0, res.stderr
    guessed = reg.parameters(rnea.load_robot(str(tmp_path / "g.yaml")), frames=base.M)
    np.testing.assert_array_equal(guessed[:50], reg.parameters(base)[:50])
    k = list(rep["parameters"]).index("6_m")
    assert guessed[k] == pytest.approx(pt[k], rel=0.02)
    res = run("identify", "ur5", path, "--only", "gripper", "-o", tmp_path / "c.yaml")
    assert res.exit_code == 1
    assert "--only: no link 'gripper'" in res.stderr
    assert not (tmp_path / "c.yaml").exists()


def test_derived_rates_and_several_logs(tmp_path):
    """--derive takes qd and qdd from t and q; two halves of a log give the fit of the whole
    (the streamed problem is the sum of its rows)."""
    truth = rnea.load_robot("mr-3link")
    path, tau, q, qd, qdd = measured_log(tmp_path / "log.csv", truth, rows=4001, seed=5, noise=0.0)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    with open(path) as f:
        header = f.readline().strip().split(",")
    keep = [0, 1, 2, 3, *list(range(10, 13))]
    only_q = tmp_path / "q.csv"
    np.savetxt(
        only_q, data[:, keep], delimiter=",", header=",".join(header[i] for i in keep), comments=""
    )
    prior = tmp_path / "prior.yaml"
    from rnea.model.yaml_writer import to_yaml

    prior.write_text(to_yaml(perturbed(truth, 2).to_dict()))
    res = run("identify", prior, only_q, "-o", tmp_path / "a.yaml")
    assert res.exit_code == 1
    assert "--derive" in res.stderr
    res = run(
        "identify",
        prior,
        only_q,
        "--derive",
        "--derive-method",
        "central",
        "-o",
        tmp_path / "d.yaml",
    )
    assert res.exit_code == 0, res.stderr
    derived = reg.parameters(rnea.load_robot(str(tmp_path / "d.yaml")), frames=truth.M)
    err = reg.regressor(truth, q, qd, qdd) @ derived - tau
    assert np.sqrt((err**2).mean()) < 2e-3 * np.sqrt((tau**2).mean())
    halves = []
    for k, rows in enumerate((slice(0, 2000), slice(2000, None))):
        halves.append(tmp_path / f"h{k}.csv")
        np.savetxt(halves[-1], data[rows], delimiter=",", header=",".join(header), comments="")
    for args, name in (([path], "whole"), (halves, "halves")):
        res = run("identify", prior, *args, "--method", "ols", "-o", tmp_path / f"{name}.yaml")
        assert res.exit_code == 0, res.stderr
    assert ": 4001 rows," in res.stderr
    np.testing.assert_allclose(
        reg.parameters(rnea.load_robot(str(tmp_path / "halves.yaml"))),
        reg.parameters(rnea.load_robot(str(tmp_path / "whole.yaml"))),
        rtol=1e-8,
        atol=1e-10,
    )


def test_report_formats(tmp_path):
    truth = rnea.load_robot("planar-2r")
    path, *_ = measured_log(tmp_path / "log.csv", truth, rows=2001, seed=1)
    for suffix in ("md", "html", "json", "txt"):
        res = run(
            "identify",
            "planar-2r",
            path,
            "-o",
            tmp_path / "id.yaml",
            "--report",
            tmp_path / f"r.{suffix}",
            "--holdout",
            "0.25",
        )
        assert res.exit_code == 0, res.stderr
        assert (
            f"rnea: note: {path}: --holdout 25%: fitted on the first 75 % of each log's "
            "rows (1501 rows), held out the last 25 % (500 rows)" in res.stderr
        )
    html = (tmp_path / "r.html").read_text()
    assert html.startswith("<!DOCTYPE html>")
    assert "http" not in html.split("</style>")[1]
    assert "Physical consistency" in html
    assert "Held-out rows" in html
    assert "| joint | RMS | R^2 | nRMS | prior RMS |" in (tmp_path / "r.md").read_text()
    d = json.loads((tmp_path / "r.json").read_text())
    for key in (
        "condition",
        "rank",
        "base",
        "residual_rms",
        "links",
        "not_identified",
        "advice",
        "held_out",
        "parameters",
        "prior",
    ):
        assert key in d, key
    assert d["held_out"]["identified"]["rows"] == 500
    assert "held out: the last 25 %" in (tmp_path / "r.txt").read_text()
    res = run("identify", "planar-2r", path, "-o", tmp_path / "x.yaml", "--holdout", "130%")
    assert res.exit_code == 1
    assert "--holdout" in res.stderr
    res = run("identify", "planar-2r", path, "-o", tmp_path / "x.yaml", "--prior-weight", "-1")
    assert res.exit_code == 1
    assert "--prior-weight" in res.stderr
    assert not (tmp_path / "x.yaml").exists()


def tiago_log(dest: Path) -> Path:
    """The TIAGo log's three CSVs joined by t, rows 921..6791 (as FIGAROH), efforts made
    joint torques (effort x k_motor x ratio, per the data's README)."""

    def load(name):
        with open(TIAGO / f"tiago_{name}.csv") as fh:
            rows = list(csv.reader(fh))
        return np.array(rows[1:], dtype=float)

    P, E = load("position"), load("effort")
    assert (P[:, 0] == E[:, 0]).all()
    ratio = np.array([1, 100, 100, 100, 100, 336, 336, 336.0])
    k = np.array([1, 0.136, 0.136, -0.087, -0.087, -0.0613, -0.0613, -0.0613])
    rows = slice(921, 6792)
    names = ["t"] + [f"q{i}" for i in range(1, 9)] + [f"tau_meas{i}" for i in range(1, 9)]
    np.savetxt(
        dest,
        np.column_stack([P[rows], (E[:, 1:] * k * ratio)[rows]]),
        delimiter=",",
        header=",".join(names),
        comments="",
    )
    return dest


@pytest.mark.skipif(not TIAGO.is_dir(), reason="needs ../shared/data/tiago-identification")
def test_tiago_real_log(tmp_path):
    """The real TIAGo log: the plain fit leaves links inconsistent (and its prior has one
    that is not); the default fit never fails for that, and predicts the held-out rows
    better than the URDF's parameters on every joint."""
    log = tiago_log(tmp_path / "tiago.csv")
    urdf = TIAGO / "tiago_48_schunk.urdf"
    args = [
        "identify",
        urdf,
        log,
        "--tip",
        "arm_7_link",
        "--lock-off-chain",
        "--derive",
        "--derive-method",
        "spline",
        "--derive-window",
        "0.1s",
        "--friction",
        "--holdout",
        "30%",
    ]
    res = run(*args, "-o", tmp_path / "id.yaml", "--report", tmp_path / "r.json")
    assert res.exit_code == 0, res.stderr
    d = json.loads((tmp_path / "r.json").read_text())
    assert all(x["consistent"] for x in d["links"])
    assert not d["links"][1]["prior_consistent"]  # arm_1_link in the URDF
    ident_rms = [j["rms"] for j in d["held_out"]["identified"]["joints"]]
    prior_rms = [j["rms"] for j in d["held_out"]["prior"]["joints"]]
    assert all(a < b for a, b in zip(ident_rms, prior_rms)), (ident_rms, prior_rms)
    model = rnea.load_robot(str(tmp_path / "id.yaml"))
    assert model.n == 8
    assert (model.viscous >= 0).all()
    assert (model.coulomb >= 0).all()
    np.testing.assert_allclose(
        reg.parameters(model, True),
        ident.written_parameters(model, np.array([d["parameters"][k] for k in d["parameters"]])),
        rtol=1e-12,
        atol=1e-12,
    )


def test_friction_terms_and_effort_scale(tmp_path):
    """--friction TERMS identifies those terms (asymmetric Coulomb >= 0, an offset of either
    sign) and writes them into the robot; --effort-scale turns logged currents into
    torques first."""
    d = rnea.load_robot("mr-3link").to_dict()
    values = [(0.3, 0.8, 0.5, -0.4), (0.2, 0.4, 0.9, 0.25), (0.5, 0.6, 0.3, 0.0)]
    for link, (v, cp, cn, off) in zip(d["links"], values):
        link.update(viscous=v, coulomb_pos=cp, coulomb_neg=cn, offset=off, coulomb_velocity=0.05)
    truth = rnea.from_dict(d)
    path, _tau, *_ = measured_log(tmp_path / "log.csv", truth, rows=8001, seed=3, noise=0.002)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    with open(path) as f:
        header = f.readline().strip()
    scale = np.array([2.0, -3.0, 4.0])
    data[:, -3:] /= scale  # what the drives log: currents
    np.savetxt(path, data, delimiter=",", header=header, comments="")
    prior_d = perturbed(truth, 4, spread=0.1).to_dict()
    for link in prior_d["links"]:
        for key in ("viscous", "coulomb_pos", "coulomb_neg", "offset"):
            link.pop(key, None)
        link["coulomb_velocity"] = 0.05
    from rnea.model.yaml_writer import to_yaml

    prior = tmp_path / "prior.yaml"
    prior.write_text(to_yaml(prior_d))
    out = tmp_path / "id.yaml"
    res = run(
        "identify",
        prior,
        path,
        "--friction",
        "viscous,coulomb_pos,coulomb_neg,offset",
        "--effort-scale",
        "2,-3,4",
        "-o",
        out,
    )
    assert res.exit_code == 0, res.stderr
    model = rnea.load_robot(str(out))
    for i, (v, cp, cn, off) in enumerate(values):
        assert model.viscous[i] == pytest.approx(v, rel=0.05, abs=0.02)
        assert model.coulomb_pos[i] == pytest.approx(cp, rel=0.05, abs=0.02)
        assert model.coulomb_neg[i] == pytest.approx(cn, rel=0.05, abs=0.02)
        assert model.offset[i] == pytest.approx(off, abs=0.03)
    assert model.offset[0] < 0  # an offset is not held >= 0
    # Without the scale the same log is far off (the torques are a third of the currents).
    res = run(
        "identify",
        prior,
        path,
        "--friction",
        "viscous,coulomb_pos,coulomb_neg,offset",
        "-o",
        tmp_path / "raw.yaml",
        "--report",
        tmp_path / "raw.json",
    )
    assert res.exit_code == 0, res.stderr
    raw = json.loads((tmp_path / "raw.json").read_text())
    assert any("effort scale" in a for a in raw["advice"])
    # A robot whose links carry their transmissions scales its logs so by default.
    for link, k in zip(prior_d["links"], scale):
        link["transmission"] = {"ratio": float(2 * k), "torque_constant": 0.5}
    geared = tmp_path / "geared.yaml"
    geared.write_text(to_yaml(prior_d))
    res = run(
        "identify",
        geared,
        path,
        "--friction",
        "viscous,coulomb_pos,coulomb_neg,offset",
        "-o",
        tmp_path / "geared-id.yaml",
    )
    assert res.exit_code == 0, res.stderr
    assert "rnea: note:" in res.stderr
    assert "transmissions" in res.stderr
    again = rnea.load_robot(str(tmp_path / "geared-id.yaml"))
    for key in ("viscous", "coulomb_pos", "coulomb_neg", "offset", "G"):
        np.testing.assert_allclose(getattr(again, key), getattr(model, key), rtol=1e-9, atol=1e-12)


def per_joint_noise_log(path, model, rows, seed, share=0.01):
    """A log of ``model`` whose torque noise on each joint is ``share`` of that joint's RMS
    torque (a small-torque joint has small noise). Returns (path, sigma (n,))."""
    t, q, qd, qdd = excitation(model.n, rows, seed)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    sigma = share * np.sqrt((tau**2).mean(axis=0))
    meas = tau + sigma * np.random.default_rng(seed + 1000).standard_normal(tau.shape)
    return write_log(path, t, q, qd, qdd, meas), sigma


def test_joint_weights_bring_every_joint_to_its_noise_floor(tmp_path):
    """Noise of 1 % of each joint's own RMS torque on the panda: unweighted, the wrist's
    tiny torques weigh nothing and its held-out RMS stays about twice its noise; weighted by
    joint (the default), every joint is within 10 % of its noise on the held-out rows."""
    truth = rnea.load_robot("panda")
    path, sigma = per_joint_noise_log(tmp_path / "log.csv", truth, 12001, 7)
    prior = perturbed(truth, 6)
    ratio = {}
    for mode in ("joint", "none"):
        result = ident.identify(
            prior,
            path,
            str(tmp_path / f"{mode}.yaml"),
            holdout="30%",
            weights=mode,
            report=str(tmp_path / f"{mode}.json"),
        )
        ratio[mode] = result.held_out["identified"].rms / sigma
        d = json.loads((tmp_path / f"{mode}.json").read_text())
        assert d["weights"]["mode"] == mode
    assert (ratio["joint"] < 1.1).all(), ratio
    assert ratio["none"].max() > 1.3, ratio  # the case the weights are for
    assert result.weights is None
    w = json.loads((tmp_path / "joint.json").read_text())["weights"]
    # The weights: 1 over each joint's first-fit residual, relative (the lightest joint's
    # residual is the smallest: its weight the largest).
    assert np.argmax(w["weights"]) == np.argmin(w["sigma"]) == np.argmin(sigma)
    np.testing.assert_allclose(
        np.array(w["weights"]) * w["sigma"], np.sqrt(np.mean(np.square(w["sigma"]))), rtol=1e-12
    )
    # Alike noise on every joint: weights about 1, the unweighted fit's held-out figures.
    same, *_ = measured_log(tmp_path / "same.csv", truth, rows=6001, seed=3)
    a, b = (
        ident.identify(
            prior,
            same,
            str(tmp_path / "s.yaml"),
            holdout="30%",
            weights=m,
            report=str(tmp_path / "s.txt"),
        )
        for m in ("joint", "none")
    )
    np.testing.assert_allclose(
        a.held_out["identified"].rms, b.held_out["identified"].rms, rtol=0.02
    )


def test_weights_option_and_report(tmp_path):
    truth = rnea.load_robot("planar-2r")
    path, _ = per_joint_noise_log(tmp_path / "log.csv", truth, 2001, 2)
    res = run("identify", "planar-2r", path, "-o", tmp_path / "a.yaml")
    assert res.exit_code == 0, res.stderr
    assert "weights by joint (--weights joint" in res.stderr
    assert "link frames are moved to the identified centres of mass" in res.stderr
    res = run("identify", "planar-2r", path, "--weights", "none", "-o", tmp_path / "b.yaml")
    assert res.exit_code == 0
    assert "weights: none (every joint's rows alike" in res.stderr
    res = run("identify", "planar-2r", path, "--weights", "rows", "-o", tmp_path / "c.yaml")
    assert res.exit_code == 2
    assert not (tmp_path / "c.yaml").exists()
    # Noise-free torques: nothing to weigh by, and the report says so.
    clean, *_ = measured_log(tmp_path / "clean.csv", truth, rows=2001, noise=0.0)
    result = ident.identify(truth, clean, str(tmp_path / "d.yaml"), report=str(tmp_path / "r"))
    assert result.weights is None
    assert "noise-free" in result.weights_note
    assert "weights: none (the first fit leaves no residual" in (tmp_path / "r").read_text()
    with pytest.raises(rnea.RneaError, match="`weights`: expected joint or none"):
        ident.identify(truth, clean, str(tmp_path / "e.yaml"), weights="rows")


def test_a_link_pinned_to_the_boundary_ends_the_barrier_with_a_consistent_robot(tmp_path):
    """Four rows of a point-mass arm: the barrier drives a link's pseudo-inertia to the
    edge of what float64 resolves (condition 1e16), where no Newton step is computable;
    the fit stops at its last feasible point and the robot is written, consistent."""
    from test_fuzz import ROBOT_TEXT

    (tmp_path / "robot.yaml").write_text(ROBOT_TEXT)
    rows = [
        (0.01, 1.188277715008185, -0.1282601886251169, -0.7878702927227459,
         -0.8862975515969067, -0.9805216493835016, -0.2196947764694137,
         0.018193035831813198, 0.21398940829796986),
        (0.02, 1.9820011337375707, 1.1706476768550123, 0.48871691776465065,
         1.9558405907275396, -1.1387652070576042, -1.3591518645686218,
         0.4501584170921231, -1.8242319681544665),
        (0.03, -1.8572788849056154, 0.05955528108548114, -0.1351758986988436,
         1.668671092771409, 0.5169050179640418, 0.05647058639805547,
         -0.012506258425982963, -1.0099403118906767),
        (0.04, -1.9528238978299766, -1.2303914240587575, 0.7681284835273567,
         -1.1975731040520192, -0.5218547575911732, -1.9850630317916962,
         1.3201909192069823, -1.3821556757542406),
    ]  # fmt: skip
    header = "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n"
    text = header + "".join(",".join(repr(v) for v in r) + "\n" for r in rows)
    (tmp_path / "traj.csv").write_text(text)
    out = tmp_path / "out.yaml"
    res = run("identify", tmp_path / "robot.yaml", tmp_path / "traj.csv", "--tau", "tau",
              "-o", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    model = rnea.load_robot(str(out))
    pi = reg.parameters(model)
    for j in range(model.n):
        J = reg.pseudo_inertia(pi[10 * j : 10 * j + 10])
        assert np.linalg.eigvalsh(J).min() >= -1e-9 * np.abs(J).max()
