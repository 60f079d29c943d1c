"""Identification from logs: a simulated robot's parameters recovered on its identifiable
combinations, the prior kept elsewhere, the streamed fit, and the commands."""

import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv, run, write_csv, write_log

sys.path.insert(0, str(Path(__file__).parent))

from tree_models import random_tree

import rnea
from rnea.jobs import identify as ident
from rnea.kernel import regressor as reg
from rnea.model.yaml_writer import to_yaml


def excitation(n, rows, seed, duration=60.0, amplitude=(0.2, 0.6), omega=(0.8, 4.0)):
    """Sums of five sines per joint: (t, q, qd, qdd)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, duration, rows)
    q, qd, qdd = (np.zeros((rows, n)) for _ in range(3))
    for i in range(n):
        for _ in range(5):
            a, w, ph = rng.uniform(*amplitude), rng.uniform(*omega), rng.uniform(0, 2 * np.pi)
            q[:, i] += a * np.sin(w * t + ph)
            qd[:, i] += a * w * np.cos(w * t + ph)
            qdd[:, i] -= a * w * w * np.sin(w * t + ph)
    return t, q, qd, qdd


def measured_log(path, model, rows=12001, seed=1, noise=0.01, prefix="tau_meas"):
    """A CSV log of ``model`` along an excitation, torques with Gaussian noise of ``noise``
    times the RMS torque (seeded). Returns (path, the noise-free torques, q, qd, qdd)."""
    t, q, qd, qdd = excitation(model.n, rows, seed)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    rng = np.random.default_rng(seed + 1000)
    meas = tau + noise * np.sqrt((tau**2).mean()) * rng.standard_normal(tau.shape)
    return write_log(path, t, q, qd, qdd, meas, prefix), tau, q, qd, qdd


def perturbed(model, seed, spread=0.3):
    """The same robot with every link's G scaled by a random factor in 1 +- spread."""
    d = model.to_dict()
    rng = np.random.default_rng(seed)
    for link in d["links"]:
        link["G"] = (np.array(link["G"]) * rng.uniform(1 - spread, 1 + spread)).tolist()
    return rnea.from_dict(d)


def combination_values(result, pi):
    return np.array([sum(c * pi[i] for c, i in combo) for combo in result.combinations])


def unit_of(name):
    return (
        "m"
        if name.endswith("_m")
        else "mc"
        if "_mc" in name
        else ("I" if "_I" in name else name.split("_")[1])
    )


def assert_recovered(result, truth, tol=0.01, errors=True):
    """Each identifiable combination beta_k = sum c pi to ``tol`` of its true value, or of
    its typical size where the true value is about zero: sqrt(sum (c s)^2), s the RMS of
    the true parameters of the same unit (masses, first moments, inertias, ...; the first
    moments, zero with frames at the centres of mass, take sqrt(s_m s_I))."""
    true = combination_values(result, truth)
    units = [unit_of(n) for n in result.names]
    s = {
        u: np.sqrt(np.mean([truth[i] ** 2 for i, v in enumerate(units) if v == u]))
        for u in set(units)
    }
    s["mc"] = max(s["mc"], np.sqrt(s["m"] * s["I"]))  # zero at the centres of mass
    size = np.array(
        [np.sqrt(sum((c * s[units[i]]) ** 2 for c, i in combo)) for combo in result.combinations]
    )
    rel = np.abs(result.base_values - true) / np.maximum(np.abs(true), size)
    assert rel.max() < tol, (rel.max(), result.names[result.combinations[rel.argmax()][0][1]])
    if errors:  # (noise-free data: errors and standard errors are both round-off)
        assert_within_errors(result, truth)


def assert_within_errors(result, truth, k=5.0):
    """Each combination within ``k`` of its reported standard errors of the truth: the fit
    is unbiased and its error bars are honest."""
    z = np.abs(result.base_values - combination_values(result, truth)) / result.base_std
    assert z.max() < k, (z.max(), result.names[result.combinations[z.argmax()][0][1]])
    return z


@pytest.fixture(scope="module")
def ur5_case(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ur5")
    truth = rnea.load_robot("ur5")
    path, tau, q, qd, qdd = measured_log(tmp / "log.csv", truth)
    prior = perturbed(truth, 5)
    result = ident.identify(prior, path, str(tmp / "id.yaml"), report=str(tmp / "report.txt"))
    ols = ident.identify(
        prior, path, str(tmp / "ols.yaml"), report=str(tmp / "ols.txt"), method="ols"
    )
    return truth, prior, result, tmp, (tau, q, qd, qdd), ols


def test_ur5_recovered_on_its_identifiable_combinations(ur5_case):
    truth, prior, result, tmp, (tau, q, qd, qdd), _ols = ur5_case
    assert result.method == "consistent"
    assert result.consistent.all()
    assert result.rank == 36  # the UR5's base parameters, without friction
    assert_recovered(result, reg.parameters(truth))
    # The residual is the noise: 1 % of the RMS torque.
    sigma = 0.01 * np.sqrt((tau**2).mean())
    np.testing.assert_allclose(result.residual_rms, sigma, rtol=0.05)
    # The identified robot predicts the noise-free torques to well within the noise.
    # (the written robot's link frames are at the identified centres of mass: back in the
    # prior's, its parameters are the fit's)
    model = rnea.load_robot(str(tmp / "id.yaml"))
    np.testing.assert_allclose(
        reg.parameters(model, frames=prior.M), result.parameters, rtol=0, atol=1e-12
    )
    err = rnea.inverse_dynamics(model, q, qd, qdd) - tau
    assert np.sqrt((err**2).mean()) < 0.1 * sigma


@pytest.mark.parametrize("method", ["ols", "consistent"])
def test_unexcited_directions_keep_the_prior(ur5_case, method):
    _truth, prior, result, _tmp, _, ols = ur5_case
    result = ols if method == "ols" else result
    names = result.names
    un = {names[i] for i in result.unidentifiable}
    # Link 1 turns about the vertical: its mass and first moments move no torque.
    assert {"1_m", "1_mcx", "1_mcy", "1_mcz", "1_Ixx", "1_Iyy"} <= un
    pi0 = reg.parameters(prior)
    for name in ("1_m", "1_mcx", "1_mcy", "1_mcz", "1_Ixx", "1_Ixy", "1_Iyy", "1_Ixz", "1_Iyz"):
        k = names.index(name)
        assert result.parameters[k] == pytest.approx(pi0[k], abs=1e-9)
    if method == "consistent":
        # The null directions are also where a link is made consistent (link 5 here, which
        # the plain fit leaves inconsistent): only the plain fit is orthogonal to them.
        assert not ols.consistent.all()
        assert result.consistent.all()
        return
    # The change from the prior is orthogonal (in the weighted metric) to every direction
    # the data do not see: the null vector of Y of each dependent parameter d, e_d minus
    # its coefficient in each combination times that combination's base parameter.
    Y = reg.regressor(prior, *excitation(6, 50, 9)[1:])
    w = 1 / ident.parameter_scales(pi0, 6, False) ** 2
    delta = result.parameters - pi0
    for d in result.unidentifiable:
        null = np.zeros(len(names))
        null[d] = 1.0
        for combo in result.combinations:
            for c, i in combo[1:]:
                if i == d:
                    null[combo[0][1]] = -c
        assert np.abs(Y @ null).max() < 1e-9 * np.abs(Y).max(), names[d]
        assert abs(null @ (w * delta)) < 1e-8 * np.linalg.norm(null) * np.linalg.norm(w * delta)


def test_report_names_what_it_must(ur5_case):
    *_, tmp, _, _ = ur5_case
    text = (tmp / "report.txt").read_text()
    for what in (
        "condition number",
        "residual RMS per joint",
        "shoulder_pan_joint",
        "not identifiable from this trajectory (24",
        "1_mcx",
        "identifiable only in combination",
        "physical consistency",
        "link 6 (wrist_3_link)",
    ):
        assert what in text, what


@pytest.mark.parametrize("seed", [31, 32, 33])
def test_random_trees_recovered_exactly_without_noise_and_within_errors_with(tmp_path, seed):
    truth = random_tree(seed, 5).model()
    prior = perturbed(truth, seed)
    pt = reg.parameters(truth)
    log = measured_log(tmp_path / "a.csv", truth, 4001, seed, noise=0.0)[0]
    exact = ident.identify(
        prior, log, str(tmp_path / "a.yaml"), report=str(tmp_path / "r"), method="ols"
    )
    assert_recovered(exact, pt, tol=1e-9, errors=False)
    # The consistent fit: the same, but for the prior term's pull on the directions the
    # trajectory excites least (about the weight over their share of the torques).
    near = ident.identify(prior, log, str(tmp_path / "a.yaml"), report=str(tmp_path / "r"))
    assert_recovered(near, pt, tol=1e-3, errors=False)
    exact0 = ident.identify(
        prior, log, str(tmp_path / "a.yaml"), report=str(tmp_path / "r"), prior_weight=0.0
    )
    assert_recovered(exact0, pt, tol=1e-9, errors=False)
    noisy = ident.identify(
        prior,
        measured_log(tmp_path / "b.csv", truth, 4001, seed)[0],
        str(tmp_path / "b.yaml"),
        report=str(tmp_path / "r"),
    )
    assert noisy.rank == exact.rank
    z = assert_within_errors(noisy, pt)
    assert np.sqrt(np.mean(z**2)) < 2.0  # errors of the size reported, not far smaller only


def test_a_random_tree_streamed_in_small_chunks(tmp_path, monkeypatch):
    truth = random_tree(33, 5).model()
    path, *_ = measured_log(tmp_path / "log.csv", truth, rows=3001, seed=4)
    prior = perturbed(truth, 8)
    whole = ident.identify(prior, path, str(tmp_path / "a.yaml"), report=str(tmp_path / "r"))
    from rnea.io import reader

    monkeypatch.setattr(reader, "CHUNK_BYTES", 20_000)  # a few dozen rows per chunk
    monkeypatch.setattr(ident, "FIT_BLOCK_ROWS", 7)
    pieces = ident.identify(prior, path, str(tmp_path / "b.yaml"), report=str(tmp_path / "r"))
    # The consistent fit puts link 2 on the boundary of the physical bodies, in a direction
    # only the prior term sees: the solver's stop leaves it to about 1e-4 there, the fitted
    # torques to round-off.
    Y = reg.regressor(prior, *excitation(5, 200, 9)[1:])
    np.testing.assert_allclose(
        Y @ pieces.parameters,
        Y @ whole.parameters,
        rtol=0,
        atol=1e-7 * np.abs(Y @ whole.parameters).max(),
    )
    assert pieces.rank == whole.rank
    assert pieces.rows == whole.rows == 3001
    a, _b = (
        ident.identify(
            prior, path, str(tmp_path / "c.yaml"), report=str(tmp_path / "r"), method="ols"
        )
        for _ in range(2)
    )
    monkeypatch.setattr(ident, "FIT_BLOCK_ROWS", 4096)
    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 24)
    c = ident.identify(
        prior, path, str(tmp_path / "c.yaml"), report=str(tmp_path / "r"), method="ols"
    )
    np.testing.assert_allclose(a.parameters, c.parameters, rtol=1e-9, atol=1e-12)


def ur5_with_friction():
    """The UR5 with armature, viscous and Coulomb friction on every joint (seeded)."""
    d = rnea.load_robot("ur5").to_dict()
    rng = np.random.default_rng(6)
    for link in d["links"]:
        link.update(
            armature=rng.uniform(0.01, 0.2),
            viscous=rng.uniform(0.1, 1.0),
            coulomb=rng.uniform(0.2, 2.0),
            coulomb_velocity=0.05,
        )
    return rnea.from_dict(d)


def test_friction_identified_with_the_rigid_body(tmp_path):
    truth = ur5_with_friction()
    path, *_ = measured_log(tmp_path / "log.csv", truth, rows=8001, seed=2)
    prior_d = perturbed(truth, 3).to_dict()
    for link in prior_d["links"]:
        link.update(armature=0.0, viscous=0.0, coulomb=0.0)  # nothing known of the motors
        link["coulomb_velocity"] = 0.05
    prior = rnea.from_dict(prior_d)
    result = ident.identify(
        prior, path, str(tmp_path / "id.yaml"), friction=True, report=str(tmp_path / "r")
    )
    pt = reg.parameters(truth, True)
    # Friction columns correlate with the inertial ones: larger errors at the same noise
    # (within the reported standard errors all the same).
    assert_recovered(result, pt, tol=0.03)
    # The armatures of joints 1 and 2 go only with link inertias (in the report's
    # combinations); every other joint term is a base parameter of its own.
    assert result.rank == 36 + 16
    un = {result.names[i] for i in result.unidentifiable}
    mixed = {result.names[i] for c in result.combinations if len(c) > 1 for _, i in c}
    assert {"1_armature", "2_armature"} <= un | mixed  # which one leads is the pivot's
    alone = {result.names[c[0][1]] for c in result.combinations if len(c) == 1}
    assert {f"{i}_{p}" for i in range(1, 7) for p in ("viscous", "coulomb")} <= alone
    for name in [f"{i}_{p}" for i in range(1, 7) for p in ("viscous", "coulomb")]:
        k = result.names.index(name)
        assert result.parameters[k] == pytest.approx(pt[k], rel=0.03), name
    model = rnea.load_robot(str(tmp_path / "id.yaml"))
    np.testing.assert_allclose(model.coulomb_velocity, 0.05)
    np.testing.assert_allclose(
        reg.parameters(model, True, frames=prior.M), result.parameters, atol=1e-12
    )


# ---------------------------------------------------------------------------------------
# The commands


def test_regressor_command_columns_time_and_values(tmp_path):
    model = rnea.load_robot("mr-3link")
    t, q, qd, qdd = excitation(3, 20, 3)
    src = write_csv(
        tmp_path / "traj.csv",
        ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)],
        np.column_stack([t, q, qd, qdd]),
    )
    res = run("regressor", "mr-3link", src, "-o", tmp_path / "Y.csv")
    assert res.exit_code == 0, res.output
    header, data = read_csv(tmp_path / "Y.csv")
    assert header[0] == "t"
    assert len(header) == 1 + 3 * 30
    assert header[1:3] == ["Y1_1_m", "Y1_1_mcx"]
    assert header[-1] == "Y3_3_Izz"
    assert header.index("Y2_3_mcx") == 1 + 30 + 20 + 1
    Y = data[:, 1:].reshape(20, 3, 30)
    np.testing.assert_array_equal(data[:, 0], t)
    np.testing.assert_allclose(Y, reg.regressor(model, q, qd, qdd), rtol=0, atol=1e-12)
    # --friction, and a tip wrench: its torque in tau_tip columns.
    res = run("regressor", "mr-3link", src, "--friction", "--ftip", 1, 2, 3, 4, 5, 6)
    assert res.exit_code == 0, res.stderr
    header, data = read_csv(res.stdout)
    assert len(header) == 1 + 3 * 39 + 3
    assert header[-4:] == [
        "Y3_3_coulomb",
        "tau_tip1",
        "tau_tip2",
        "tau_tip3",
    ]
    assert "Y2_2_armature" in header
    assert "Y2_2_viscous" in header
    pi = reg.parameters(model, True)
    tau = data[:, 1:-3].reshape(20, 3, 39) @ pi + data[:, -3:]
    np.testing.assert_allclose(
        tau, rnea.inverse_dynamics(model, q, qd, qdd, np.arange(1, 7)), rtol=1e-12, atol=1e-12
    )


def test_parameters_command(tmp_path):
    res = run("parameters", "ur5", "-o", tmp_path / "p.csv")
    assert res.exit_code == 0, res.output
    header, data = read_csv(tmp_path / "p.csv")
    model = rnea.load_robot("ur5")
    assert header == reg.parameter_names(model)
    assert header[12] == "2_mcy"
    assert data.shape == (1, 60)
    np.testing.assert_array_equal(data[0], reg.parameters(model))
    res = run("parameters", "mr-3link", "--friction")
    assert res.stdout.splitlines()[0].endswith("3_armature,3_viscous,3_coulomb")


def test_identify_command_yaml_round_trip(tmp_path):
    truth = rnea.load_robot("mr-3link")
    path, tau, _q, _qd, _qdd = measured_log(tmp_path / "log.csv", truth, rows=3001, prefix="effort")
    (tmp_path / "prior.yaml").write_text(to_yaml(perturbed(truth, 2).to_dict()))
    out = tmp_path / "identified.yaml"
    res = run("identify", tmp_path / "prior.yaml", path, "--tau", "effort", "-o", out)
    assert res.exit_code == 0, res.stderr
    assert "condition number" in res.stderr
    assert "not identifiable" in res.stderr
    model = rnea.load_robot(str(out))
    assert model.joint_names == truth.joint_names
    res = run("torques", out, path, "--ignore-extra", "-o", tmp_path / "tau.csv")
    assert res.exit_code == 0, res.stderr
    _, data = read_csv(tmp_path / "tau.csv")
    sigma = 0.01 * np.sqrt((tau**2).mean())
    assert np.sqrt(((data[:, 1:] - tau) ** 2).mean()) < 0.2 * sigma
    for command in (
        ["gravity", out, path, "--ignore-extra"],
        ["parameters", out],
        ["mass-matrix", out, path, "--ignore-extra"],
    ):
        assert run(*command).exit_code == 0, command


def test_identify_bad_inputs_one_line(tmp_path):
    truth = rnea.load_robot("planar-2r")
    path, *_ = measured_log(tmp_path / "log.csv", truth, rows=200)
    out = tmp_path / "id.yaml"
    res = run("identify", "planar-2r", path, "--tau", "torque", "-o", out)
    assert res.exit_code == 1
    assert not out.exists()
    assert res.stderr.count("\n") == 1
    assert "Traceback" not in res.stderr
    assert res.stderr.startswith(f"rnea: error: {path}: header: missing columns torque1, torque2")
    res = run("identify", "planar-2r", path)  # no -o
    assert res.exit_code == 2
    assert "-o" in res.stderr
    res = run("identify", "planar-2r", path, "-o", path)  # over its input
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1
    res = run("identify", "planar-2r", path, "-o", out, "--rcond", "2")
    assert res.exit_code == 1
    assert "--rcond" in res.stderr
    assert not out.exists()
    empty = write_csv(
        tmp_path / "empty.csv",
        ["q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau_meas1", "tau_meas2"],
        [],
    )
    res = run("identify", "planar-2r", empty, "-o", out)
    assert res.exit_code == 1
    assert "no data rows" in res.stderr
    assert not out.exists()
    at_rest = write_csv(
        tmp_path / "rest.csv",
        ["q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau_meas1", "tau_meas2"],
        np.zeros((5, 8)),
    )
    # Torques of zero at rest: no mass holds the arm up. The plain fit is one no robot
    # file can hold: it fails, with its report written (and advice), no robot.
    res = run(
        "identify", "planar-2r", at_rest, "-o", out, "--report", tmp_path / "rep", "--method", "ols"
    )
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1
    assert not out.exists()
    assert "is not positive semi-definite" in res.stderr
    assert "condition number" in res.stderr
    text = (tmp_path / "rep").read_text()
    assert "FAILED: the identified inertia of link" in text
    assert "advice: link 1 (link1), link 2 (link2) not physically consistent" in text
    assert "drop --method ols" in text
    # The consistent fit (the default) gives a robot: as light as the data allow, real.
    res = run("identify", "planar-2r", at_rest, "-o", out, "--report", tmp_path / "rep.json")
    assert res.exit_code == 0, res.stderr
    import json

    d = json.loads((tmp_path / "rep.json").read_text())
    assert d["status"] == "ok"
    assert all(x["consistent"] for x in d["links"])
    model = rnea.load_robot(str(out))
    assert (np.linalg.eigvalsh(model.G) >= -1e-12).all()


def test_regressor_and_parameters_commands_on_a_floating_base(tmp_path):
    from floating_models import random_pose

    d = rnea.load_robot("planar-2r").to_dict()
    d["base"] = "floating"
    d["base_link"] = {"mass": 3.0, "inertia": [0.1, 0.2, 0.3], "com": [0.1, 0.0, 0.05]}
    (tmp_path / "f.yaml").write_text(to_yaml(d))
    model = rnea.load_robot(str(tmp_path / "f.yaml"))
    rng = np.random.default_rng(4)
    N = 15
    pose, twist, dtwist = random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 1, (N, 6))
    _, q, qd, qdd = excitation(2, N, 5)
    from rnea.io.columns import BASE_GROUPS

    header = (
        [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2)]
        + list(BASE_GROUPS["base_pose"])
        + list(BASE_GROUPS["base_twist"])
        + list(BASE_GROUPS["base_dtwist"])
    )
    src = write_csv(tmp_path / "t.csv", header, np.column_stack([q, qd, qdd, pose, twist, dtwist]))
    res = run("regressor", tmp_path / "f.yaml", src, "--ftip", 1, 0, 0, 0, 0, 2)
    assert res.exit_code == 0, res.stderr
    cols, data = read_csv(res.stdout)
    assert cols[0] == "Ybase_mx_0_m"
    assert cols[-8:-6] == ["tau_tip_base_mx", "tau_tip_base_my"]
    assert cols[-1] == "tau_tip2"
    assert len(cols) == 8 * 30 + 8
    res = run("parameters", tmp_path / "f.yaml")
    assert res.exit_code == 0, res.stderr
    names, pi = read_csv(res.stdout)
    assert names[:3] == ["0_m", "0_mcx", "0_mcy"]
    assert pi[0, 1] == pytest.approx(0.3)
    tau = data[:, :-8].reshape(N, 8, 30) @ pi[0] + data[:, -8:]
    ref = rnea.inverse_dynamics(
        model, q, qd, qdd, [1, 0, 0, 0, 0, 2], base=rnea.BaseState(pose, twist, dtwist)
    )
    np.testing.assert_allclose(tau, ref, rtol=1e-12, atol=1e-11)
    res = run("identify", tmp_path / "f.yaml", src, "-o", tmp_path / "id.yaml")
    assert res.exit_code == 1
    assert "floating base" in res.stderr
    assert res.stderr.count("\n") == 1


@pytest.mark.parametrize("name", ["regressor", "parameters", "identify"])
def test_commands_on_mutated_inputs(tmp_path, name):
    """As tests/test_fuzz.py's: exit 0, or exit 1 with one ``rnea: error:`` line on stderr,
    no traceback, and not a byte changed in the directory."""
    import itertools

    from hypothesis import given, settings
    from hypothesis import strategies as st
    from test_fuzz import FUZZ, ROBOT_TEXT, TABLE_TEXT, check_mutated_run

    args, targets = {
        "regressor": (
            ["regressor", "robot.yaml", "traj.csv", "-o", "out.csv", "--friction"],
            ("robot.yaml", "traj.csv"),
        ),
        "parameters": (["parameters", "robot.yaml", "-o", "out.csv"], ("robot.yaml",)),
        "identify": (
            [
                "identify",
                "robot.yaml",
                "traj.csv",
                "--tau",
                "tau",
                "-o",
                "out.yaml",
                "--report",
                "rep.txt",
            ],
            ("robot.yaml", "traj.csv"),
        ),
    }[name]
    originals = {"robot.yaml": ROBOT_TEXT.encode(), "traj.csv": TABLE_TEXT.encode()}
    counter = itertools.count()

    @settings(FUZZ, max_examples=25)
    @given(st.data())
    def run_case(data):
        check_mutated_run(
            data,
            tmp_path / f"case{next(counter)}",
            originals,
            data.draw(st.sampled_from(targets)),
            args,
        )

    run_case()


def test_identify_from_a_urdf_robot_to_stdout(tmp_path):
    urdf = Path(__file__).parent / "data" / "urdf" / "ur5_robot.urdf"
    truth = rnea.load_robot(str(urdf))
    path, tau, q, qd, qdd = measured_log(tmp_path / "log.csv", truth, rows=2001, noise=0.0)
    res = run("identify", urdf, path, "-o", "-")
    assert res.exit_code == 0, res.stderr
    model = rnea.parse_yaml(res.stdout, "identified.yaml")
    assert model.joint_names == truth.joint_names
    assert model.link_names == truth.link_names
    # Noise-free torques and a correct prior: the prior comes back, and so do the torques.
    np.testing.assert_allclose(
        reg.parameters(model),
        reg.parameters(truth),
        rtol=0,
        atol=1e-9 * np.abs(reg.parameters(truth)).max(),
    )
    np.testing.assert_allclose(
        rnea.inverse_dynamics(model, q, qd, qdd), tau, rtol=0, atol=1e-9 * np.abs(tau).max()
    )


def test_units_range_and_names_options(tmp_path):
    model = rnea.load_robot("ur5")
    t, q, qd, qdd = excitation(6, 30, 8)
    cols = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 7)]
    rad = write_csv(tmp_path / "rad.csv", cols, np.column_stack([t, q, qd, qdd]))
    deg = write_csv(
        tmp_path / "deg.csv",
        cols,
        np.column_stack([t, np.degrees(q), np.degrees(qd), np.degrees(qdd)]),
    )
    a = read_csv(run("regressor", "ur5", rad).stdout)
    b = read_csv(run("regressor", "ur5", deg, "--degrees", "--start", t[5], "--end", t[20]).stdout)
    assert a[0] == b[0]
    np.testing.assert_allclose(b[1], a[1][5:21], rtol=1e-12, atol=1e-12)
    header, _ = read_csv(
        run("regressor", "ur5", rad, "--names", "joints", "--ftip", *[0] * 6).stdout
    )
    assert header[1] == "Yshoulder_pan_joint_1_m"
    assert "Yelbow_joint_3_mcx" in header
    assert header[-1] == "tau_tip_wrist_3_joint"
    # identify reads a log in degrees over a range as it reads one in radians
    path, *_ = measured_log(tmp_path / "log.csv", model, rows=2001, noise=0.0)
    _, data = read_csv(path)
    data[:, 1:19] = np.degrees(data[:, 1:19])
    names = read_csv(path)[0]
    deg_log = write_csv(tmp_path / "log_deg.csv", names, data)
    r1 = run("identify", "ur5", path, "-o", tmp_path / "a.yaml", "--start", 10, "--every", 2)
    r2 = run(
        "identify",
        "ur5",
        deg_log,
        "-o",
        tmp_path / "b.yaml",
        "--degrees",
        "--start",
        10,
        "--every",
        2,
    )
    assert r1.exit_code == 0, r2.stderr
    assert r2.exit_code == 0, r2.stderr
    assert ": 834 rows," in r1.stderr  # t >= 10 of 0..60 s in 2001 rows, every other one
    np.testing.assert_allclose(
        reg.parameters(rnea.load_robot(str(tmp_path / "b.yaml"))),
        reg.parameters(rnea.load_robot(str(tmp_path / "a.yaml"))),
        rtol=1e-8,
        atol=1e-10,
    )
