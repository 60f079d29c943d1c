"""rnea identify and validate on robots with mimic and ball joints: the logs' columns are
the independent coordinates' (a master's torque includes its mimics', Pinocchio's
convention), the fit recovers a perturbed robot's base parameters from noise-free torques
and the written robot keeps its mimic keys and ball joints."""

from pathlib import Path

import numpy as np
import pytest
from conftest import run, write_csv

import rnea
from rnea.io.columns import ColumnMap, joint_columns, output_columns
from rnea.jobs.identify import combination_values, identify
from rnea.jobs.validate import validate
from rnea.kernel import regressor as reg
from rnea.model.model import from_dict

DATA = Path(__file__).resolve().parent / "data"
MIMIC = DATA / "mimic-arm.yaml"
BALL = DATA / "ball_chain.xml"


def _perturbed(model, seed):
    """``model`` with every link's body scaled, moved a little and made rounder (a physical
    body off the boundary of the consistent set, where a planar link of the prior is):
    the robot the logs are measured on."""
    rng = np.random.default_rng(seed)
    d = model.to_dict()
    for link in d["links"]:
        pi = reg.inertial_parameters(np.asarray(link["G"]))
        T = np.eye(4)
        T[:3, 3] = 0.03 * rng.normal(size=3)
        pi = reg.transform_parameters(pi * rng.uniform(0.7, 1.4), T)
        pi[[4, 6, 9]] += 0.2 * pi[[4, 6, 9]].mean()  # strictly inside the physical set
        link["G"] = reg.spatial_inertia(pi).tolist()
    return from_dict(d)


def _rows(model, N, seed):
    rng = np.random.default_rng(seed)
    c = model.coordinates
    q = _unit_balls(model, rng.uniform(-1.5, 1.5, size=(N, c.nq)), rng)
    return q, rng.normal(size=(N, c.nv)), rng.normal(size=(N, c.nv))


def _unit_balls(model, q, rng):
    """q with each ball's four columns a random unit quaternion."""
    header = joint_columns(ColumnMap(), "q", model)
    for a, name in enumerate(header):
        if name.endswith("_qw"):
            x = rng.normal(size=(q.shape[0], 4))
            q[:, a : a + 4] = x / np.linalg.norm(x, axis=1, keepdims=True)
    return q


def _log(path, model, q, qd, qdd, tau):
    header = [c for g in ("q", "qd", "qdd") for c in joint_columns(ColumnMap(), g, model)]
    header += output_columns(model, "tau_meas")
    return write_csv(path, header, np.hstack([q, qd, qdd, tau]))


def _no_mimic_torques(model, q, qd, qdd):
    """The mimic arm's coordinates' torques from the same robot without mimic keys at
    hand-mapped kernel rows (j3 = -0.5 j2 + 0.02, j5 = 2 j3 - 0.1), tau_u = P^T tau_k: the
    reference, independent of rnea's coordinate map."""
    d = model.to_dict()
    for link in d["links"]:
        link.pop("mimic", None)
    plain = from_dict(d)
    P = np.array([[1, 0, 0], [0, 1, 0], [0, -0.5, 0], [0, 0, 1], [0, -1, 0]], dtype=float)
    off = np.array([0, 0, 0.02, 0, 2 * 0.02 - 0.1])
    tau_k = rnea.inverse_dynamics(plain, q @ P.T + off, qd @ P.T, qdd @ P.T)
    return tau_k @ P


def test_mimic_torques_reference_agrees():
    model = rnea.load_robot(str(MIMIC))
    q, qd, qdd = _rows(model, 20, 1)
    np.testing.assert_allclose(
        rnea.inverse_dynamics(model, q, qd, qdd), _no_mimic_torques(model, q, qd, qdd), atol=1e-12
    )


#: The prior's pull (the default 1e-10 moves the identified combinations by about 1e-5
#: of their size on these logs; the pull is linear in the weight).
WEIGHT = 1e-14


def test_identify_mimic_recovers_base_parameters(tmp_path):
    prior = rnea.load_robot(str(MIMIC))
    truth = _perturbed(prior, 3)
    fit = _log(
        tmp_path / "fit.csv", prior, *(x := _rows(prior, 300, 4)), _no_mimic_torques(truth, *x)
    )
    held_rows = _rows(prior, 200, 5)
    held_tau = _no_mimic_torques(truth, *held_rows)
    held = _log(tmp_path / "held.csv", prior, *held_rows, held_tau)
    out = tmp_path / "id.yaml"
    result = identify(prior, fit, str(out), prior_weight=WEIGHT, report=str(tmp_path / "r.json"))
    assert result.names == reg.parameter_names(prior)  # 10 per link, the mimics' too
    pi_true = reg.parameters(truth)
    scale = np.abs(result.base_values).max()
    np.testing.assert_allclose(
        result.base_values, combination_values(result.combinations, pi_true), atol=1e-6 * scale
    )
    ident = rnea.load_robot(str(out))
    assert [j.get("mimic") for j in ident.to_dict()["links"]] == [
        j.get("mimic") for j in prior.to_dict()["links"]
    ]
    assert ident.coordinates.nv == 3
    v = validate(ident, [held], prior=prior)
    assert v.joints == ["j1", "j2", "j4"]
    assert (v.metrics.nrms < 1e-6).all(), v.metrics.nrms
    assert (v.prior_metrics.nrms > 1e-3).all()
    # validate's RMS is numpy's on the same columns
    pred = rnea.inverse_dynamics(ident, *held_rows)
    np.testing.assert_allclose(
        v.metrics.rms, np.sqrt(((held_tau - pred) ** 2).mean(axis=0)), rtol=1e-9, atol=1e-15
    )


def test_identify_mimic_friction_per_independent_joint(tmp_path):
    prior = rnea.load_robot(str(MIMIC))
    d = _perturbed(prior, 7).to_dict()
    d["links"][1]["viscous"] = 0.55  # j2, a master
    d["links"][3]["coulomb"] = 0.2  # j4
    truth = from_dict(d)
    x = _rows(prior, 300, 8)
    fit = _log(tmp_path / "fit.csv", prior, *x, rnea.inverse_dynamics(truth, *x))
    result = identify(prior, fit, str(tmp_path / "id.yaml"), friction=True, prior_weight=WEIGHT)
    terms = [n for n in result.names if n.split("_", 1)[1] in reg.FRICTION_TERMS]
    assert {n.split("_", 1)[0] for n in terms} == {"1", "2", "4"}  # j3, j5 are mimics
    notes = [str(w) for _, w in result.warnings]
    assert any("j3, j5" in w and "stay the model's" in w for w in notes), notes
    got = dict(zip(result.names, result.parameters))
    assert got["2_viscous"] == pytest.approx(0.55, abs=1e-6)
    assert got["4_coulomb"] == pytest.approx(0.2, abs=1e-6)
    ident = rnea.load_robot(str(tmp_path / "id.yaml"))
    y = _rows(prior, 50, 9)
    want = rnea.inverse_dynamics(truth, *y)
    np.testing.assert_allclose(
        rnea.inverse_dynamics(ident, *y), want, atol=1e-6 * np.abs(want).max()
    )


def test_validate_mimic_rms_is_numpys(tmp_path):
    model = rnea.load_robot(str(MIMIC))
    x = _rows(model, 80, 11)
    noise = 0.01 * np.random.default_rng(12).normal(size=(80, 3))
    tau = _no_mimic_torques(model, *x) + noise
    v = validate(model, [_log(tmp_path / "log.csv", model, *x, tau)])
    np.testing.assert_allclose(v.metrics.rms, np.sqrt((noise**2).mean(axis=0)), rtol=1e-9)
    np.testing.assert_allclose(v.metrics.max, np.abs(noise).max(axis=0), rtol=1e-9)


def test_identify_ball_chain(tmp_path):
    prior = rnea.load_robot(str(BALL))
    truth = _perturbed(prior, 21)
    x = _rows(prior, 300, 22)
    fit = _log(tmp_path / "fit.csv", prior, *x, rnea.inverse_dynamics(truth, *x))
    y = _rows(prior, 100, 23)
    held_tau = rnea.inverse_dynamics(truth, *y)
    held = _log(tmp_path / "held.csv", prior, *y, held_tau)
    result = identify(prior, fit, str(tmp_path / "id.yaml"), prior_weight=WEIGHT)
    assert len(result.names) == 40  # the four bodies' ten; the virtual links have none
    scale = np.abs(result.base_values).max()
    np.testing.assert_allclose(
        result.base_values,
        combination_values(result.combinations, reg.parameters(truth)),
        atol=1e-6 * scale,
    )
    ident = rnea.load_robot(str(tmp_path / "id.yaml"))
    assert [link.get("type") for link in ident.to_dict()["links"]] == ["ball"] * 3 + [None]
    v = validate(ident, [held])
    assert v.joints[:3] == ["s1_mx", "s1_my", "s1_mz"]
    assert (v.metrics.nrms < 1e-6).all(), v.metrics.nrms


def test_cli_identify_and_validate_mimic(tmp_path):
    prior = rnea.load_robot(str(MIMIC))
    truth = _perturbed(prior, 31)
    x = _rows(prior, 200, 32)
    log = _log(tmp_path / "log.csv", prior, *x, _no_mimic_torques(truth, *x))
    out = tmp_path / "id.yaml"
    r = run("identify", MIMIC, log, "-o", out, "--prior-weight", WEIGHT)
    assert r.exit_code == 0, r.output
    assert "3 independent" in r.stderr
    r = run("validate", out, log)
    assert r.exit_code == 0, r.output
    lines = [line.split() for line in r.stdout.splitlines()[2:]]
    assert [line[0] for line in lines] == ["j1", "j2", "j4"]
    assert all(float(line[-1]) < 1e-6 for line in lines), r.stdout  # NRMS


def test_identify_refuses_a_virtual_link_and_an_effort_scale(workdir, fails):
    prior = rnea.load_robot(str(BALL))
    x = _rows(prior, 40, 41)
    log = _log(workdir / "log.csv", prior, *x, rnea.inverse_dynamics(prior, *x))
    fails(
        ["identify", BALL, log, "-o", "OUT", "--only", "b1_rx"],
        "'b1_rx' is a massless virtual link of a ball joint",
    )
    mimic = rnea.load_robot(str(MIMIC))
    y = _rows(mimic, 40, 42)
    log = _log(workdir / "m.csv", mimic, *y, rnea.inverse_dynamics(mimic, *y))
    for command in (["identify", MIMIC, log, "-o", "OUT"], ["validate", MIMIC, log]):
        fails([*command, "--effort-scale", "2,2,2,2,2"], "with mimic or ball joints (mimic-arm)")


def test_identify_friction_that_differs_between_joints(tmp_path):
    """A selection with other terms on one joint (viscous on all, asymmetric Coulomb on
    joint 1): each joint's rows fitted over its own terms' columns, so the noise-free
    torques give the true terms back."""
    prior = rnea.load_robot("ur5")
    d = _perturbed(prior, 51).to_dict()
    for link in d["links"]:
        link["viscous"] = 0.3
    d["links"][0].update(coulomb_pos=0.5, coulomb_neg=0.2)
    truth = from_dict(d)
    x = _rows(prior, 300, 52)
    fit = _log(tmp_path / "fit.csv", prior, *x, rnea.inverse_dynamics(truth, *x))
    sel = "viscous;coulomb_pos,coulomb_neg,viscous@1"
    result = identify(prior, fit, str(tmp_path / "id.yaml"), friction=sel, prior_weight=WEIGHT)
    got = dict(zip(result.names, result.parameters))
    assert got["1_coulomb_pos"] == pytest.approx(0.5, abs=1e-6)
    assert got["1_coulomb_neg"] == pytest.approx(0.2, abs=1e-6)
    for i in range(1, 7):
        assert got[f"{i}_viscous"] == pytest.approx(0.3, abs=1e-6)


def test_identify_urdf_chain_of_mimics(tmp_path):
    """A URDF's chain of mimics with offsets (and a mimic on a branch): the written YAML
    keeps every mimic rule and predicts held-out torques to round-off."""
    prior = rnea.load_robot(str(DATA / "urdf" / "mimic_chain.urdf"))
    truth = _perturbed(prior, 61)
    x = _rows(prior, 300, 62)
    fit = _log(tmp_path / "fit.csv", prior, *x, rnea.inverse_dynamics(truth, *x))
    y = _rows(prior, 100, 63)
    held = _log(tmp_path / "held.csv", prior, *y, rnea.inverse_dynamics(truth, *y))
    identify(prior, fit, str(tmp_path / "id.yaml"), prior_weight=WEIGHT)
    ident = rnea.load_robot(str(tmp_path / "id.yaml"))
    rules = [link.get("mimic") for link in ident.to_dict()["links"]]
    assert rules == [link.get("mimic") for link in prior.to_dict()["links"]]
    assert sum(r is not None for r in rules) == 4
    v = validate(ident, [held])
    assert v.joints == [j.name for j in prior.coordinates.joints]
    assert (v.metrics.nrms < 1e-6).all(), v.metrics.nrms
