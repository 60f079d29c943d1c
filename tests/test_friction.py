"""Joint friction and rotor inertia: the YAML keys, the terms added to inverse dynamics,
their split in `rnea torques --dump-dir`, forward(inverse) with them, and closed forms."""

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import link_error, read_csv

import rnea
from rnea.cli.main import cli
from rnea.model.model import DEFAULT_COULOMB_VELOCITY

TERMS = {
    "armature": [0.4, 0.25, 0.1],
    "viscous": [1.5, 0.8, 0.3],
    "coulomb": [2.0, 1.2, 0.5],
    "coulomb_velocity": [0.05, 0.02, 0.1],
}
#: Asymmetric Coulomb friction (qd > 0, qd < 0) and an offset of each sign.
ASYMMETRIC = {
    "armature": [0.4, 0.25, 0.1],
    "viscous": [1.5, 0.8, 0.3],
    "coulomb_pos": [2.0, 0.4, 0.0],
    "coulomb_neg": [1.1, 1.2, 0.7],
    "offset": [0.3, -0.6, 0.0],
    "coulomb_velocity": [0.05, 0.02, 0.1],
}


def with_terms(name, terms=None, seed=None):
    """The built-in robot ``name`` with joint terms: ``terms`` (per joint lists) or random."""
    d = rnea.load_robot(name).to_dict()
    rng = np.random.default_rng(seed)
    for i, link in enumerate(d["links"]):
        if terms is not None:
            link.update({k: v[i] for k, v in terms.items()})
        else:
            link.update(
                armature=float(rng.uniform(0, 0.5)),
                viscous=float(rng.uniform(0, 2)),
                coulomb=float(rng.uniform(0, 3)),
                coulomb_velocity=float(rng.uniform(0.01, 0.2)),
            )
    return d


def test_yaml_keys_and_defaults():
    plain = rnea.load_robot("mr-3link")
    assert not plain.has_joint_terms
    assert (plain.armature == 0).all()
    assert (plain.viscous == 0).all()
    assert (plain.coulomb_velocity == DEFAULT_COULOMB_VELOCITY).all()
    model = rnea.from_dict(with_terms("mr-3link", TERMS))
    assert model.has_joint_terms
    for key, values in TERMS.items():
        np.testing.assert_array_equal(getattr(model, key), values)
        assert not getattr(model, key).flags.writeable
    # to_dict keeps them: a round trip gives the same model.
    again = rnea.from_dict(model.to_dict())
    for key in TERMS:
        np.testing.assert_array_equal(getattr(again, key), getattr(model, key))


@pytest.mark.parametrize(
    ("key", "value", "fragment"),
    [
        ("viscous", -1.0, "viscous must be >= 0, is -1"),
        ("armature", -0.5, "armature must be >= 0"),
        ("coulomb", [1, 2], "expected a number"),
        ("coulomb_velocity", 0.0, "coulomb_velocity must be > 0"),
        ("viscus", 1.0, "did you mean 'viscous'"),
    ],
)
def test_yaml_errors(tmp_path, key, value, fragment):
    message = link_error(tmp_path, {key: value})
    assert "links[1]" in message, message
    assert fragment in message, message


def test_inverse_dynamics_adds_the_joint_terms():
    model = rnea.from_dict(with_terms("mr-3link", TERMS))
    rng = np.random.default_rng(20)
    q, qd, qdd = (rng.normal(0, 1, (30, 3)) for _ in range(3))
    qd[0] = 0.0  # at rest the Coulomb term is zero, not +-F_c
    rigid = rnea.newton_euler(model, q, qd, qdd).tau
    a, b, fc, vs = (
        np.array(TERMS[k]) for k in ("armature", "viscous", "coulomb", "coulomb_velocity")
    )
    expected = rigid + a * qdd + b * qd + fc * np.tanh(qd / vs)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    assert np.abs(tau - expected).max() < 1e-12
    np.testing.assert_array_equal(tau[0], rigid[0] + a * qdd[0])
    # newton_euler stays the rigid-body recursion: same as the robot without joint terms.
    plain = rnea.load_robot("mr-3link")
    np.testing.assert_array_equal(rigid, rnea.inverse_dynamics(plain, q, qd, qdd))
    np.testing.assert_allclose(
        rnea.friction_torques(model, qd), b * qd + fc * np.tanh(qd / vs), rtol=1e-15
    )


def test_torques_dump_splits_rigid_body_and_joint_terms(tmp_path):
    d = with_terms("mr-3link", ASYMMETRIC)
    robot = tmp_path / "friction.yaml"
    robot.write_text(yaml.safe_dump(d))
    model = rnea.load_robot(str(robot))
    rng = np.random.default_rng(21)
    q, qd, qdd = (rng.normal(0, 1, (12, 3)) for _ in range(3))
    t = np.arange(12) * 0.1
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    lines = [",".join(header)] + [
        ",".join(repr(float(x)) for x in row) for row in np.column_stack([t, q, qd, qdd])
    ]
    traj = tmp_path / "traj.csv"
    traj.write_text("\n".join(lines) + "\n")
    runner = CliRunner()
    for args in (
        ["-o", tmp_path / "tau.csv"],
        ["-o", tmp_path / "tau_dump.csv", "--dump-dir", tmp_path / "dump"],
    ):
        result = runner.invoke(
            cli, ["torques", str(robot), str(traj)] + [str(a) for a in args], catch_exceptions=False
        )
        assert result.exit_code == 0, result.output
    _, tau = read_csv(tmp_path / "tau.csv")
    _, tau_dump = read_csv(tmp_path / "tau_dump.csv")
    np.testing.assert_array_equal(tau, tau_dump)
    np.testing.assert_array_equal(tau[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))
    header, parts = read_csv(tmp_path / "dump" / "joint_torques.csv")
    assert header == ["t"] + [
        f"tau_{p}{i}" for p in ("rb", "armature", "viscous", "coulomb", "offset") for i in (1, 2, 3)
    ]
    rb, arm, visc, coul, off = (parts[:, 1 + 3 * k : 4 + 3 * k] for k in range(5))
    T = {k: np.array(v) for k, v in ASYMMETRIC.items()}
    np.testing.assert_array_equal(rb, rnea.newton_euler(model, q, qd, qdd).tau)
    np.testing.assert_allclose(arm, T["armature"] * qdd, rtol=1e-15)
    np.testing.assert_allclose(visc, T["viscous"] * qd, rtol=1e-15)
    magnitude = np.where(qd > 0, T["coulomb_pos"], T["coulomb_neg"])
    np.testing.assert_allclose(coul, magnitude * np.tanh(qd / T["coulomb_velocity"]), rtol=1e-15)
    np.testing.assert_array_equal(off, np.broadcast_to(T["offset"], qd.shape))
    np.testing.assert_array_equal(rb + (arm + ((visc + coul) + off)), tau[:, 1:])


@pytest.mark.parametrize("name", rnea.builtin_names())
def test_forward_inverts_inverse_with_friction_and_armature(name):
    model = rnea.from_dict(with_terms(name, seed=22))
    rng = np.random.default_rng(23)
    N = 20
    q = rng.uniform(-np.pi, np.pi, (N, model.n))
    qd = rng.normal(0, 0.1, (N, model.n))  # across the Coulomb smoothing band too
    qdd = rng.normal(0, 5, (N, model.n))
    ftip = rng.normal(0, 3, 6)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    err = np.abs(rnea.forward_dynamics(model, q, qd, tau, ftip) - qdd).max()
    print(f"{name} with friction and armature: max |forward(inverse) - qdd| = {err:.3g}")
    assert err < 1e-9


def one_joint(inertia, armature=0.0, viscous=0.0, coulomb=0.0, coulomb_velocity=0.01):
    """A wheel about z, gravity along z: no gravity torque, constant inertia."""
    return rnea.from_dict(
        {
            "name": "wheel",
            "gravity": [0, 0, -9.81],
            "links": [
                {
                    "M": np.eye(4).tolist(),
                    "A": [0, 0, 1, 0, 0, 0],
                    "mass": 2.0,
                    "inertia": [1.0, 1.0, inertia],
                    "armature": armature,
                    "viscous": viscous,
                    "coulomb": coulomb,
                    "coulomb_velocity": coulomb_velocity,
                }
            ],
        }
    )


def test_armature_and_viscous_decay_closed_form():
    # (I + a) qdd = -b qd: qd = qd0 e^(-t/T), q = q0 + qd0 T (1 - e^(-t/T)), T = (I + a)/b.
    I, a, b = 0.3, 0.2, 1.0
    model = one_joint(I, armature=a, viscous=b)
    t = np.linspace(0.0, 2.0, 41)
    sim = rnea.simulate(model, t, np.zeros((41, 1)), [0.5], [3.0], dt=1e-3)
    T = (I + a) / b
    err_v = np.abs(sim.qd[:, 0] - 3.0 * np.exp(-t / T)).max()
    err_q = np.abs(sim.q[:, 0] - (0.5 + 3.0 * T * (1 - np.exp(-t / T)))).max()
    print(f"viscous decay: max error q {err_q:.3g}, qd {err_v:.3g}")
    assert err_v < 1e-9
    assert err_q < 1e-9
    np.testing.assert_allclose(sim.qdd[:, 0], -b * sim.qd[:, 0] / (I + a), rtol=1e-12)


def test_coulomb_is_smooth_and_saturates():
    model = one_joint(0.5, coulomb=2.0, coulomb_velocity=0.01)
    qd = np.array([[-1.0], [-0.01], [0.0], [0.01], [1.0]])
    f = rnea.friction_torques(model, qd)[:, 0]
    np.testing.assert_allclose(f, 2.0 * np.tanh(qd[:, 0] / 0.01), rtol=1e-15)
    assert f[2] == 0.0
    assert abs(f[4] - 2.0) < 1e-12
    assert abs(f[3] - 2.0 * np.tanh(1.0)) < 1e-15
    # Torque above F_c at speed: constant acceleration (tau - F_c) / I.
    qdd = rnea.forward_dynamics(model, [[0.0]], [[5.0]], [[3.0]])
    assert abs(qdd[0, 0] - (3.0 - 2.0) / 0.5) < 1e-12


# ---------------------------------------------------------------------------------------
# Asymmetric Coulomb friction, the offset, the transmission


def one_joint_asym(inertia, **terms):
    """The wheel of :func:`one_joint` with any joint terms (coulomb_pos, offset, ...)."""
    link = {
        "M": np.eye(4).tolist(),
        "A": [0, 0, 1, 0, 0, 0],
        "mass": 2.0,
        "inertia": [1.0, 1.0, inertia],
        **terms,
    }
    return rnea.from_dict({"name": "wheel", "gravity": [0, 0, -9.81], "links": [link]})


def test_asymmetric_keys_round_trip_and_form():
    model = rnea.from_dict(with_terms("mr-3link", ASYMMETRIC))
    assert model.has_joint_terms
    assert model.has_asymmetric_friction
    for key, values in ASYMMETRIC.items():
        np.testing.assert_array_equal(getattr(model, key), values)
    np.testing.assert_array_equal(model.coulomb, 0.0)  # only the symmetric key sets it
    from rnea.model.yaml_writer import to_yaml

    again = rnea.from_dict(yaml.safe_load(to_yaml(model.to_dict())))
    for key in ASYMMETRIC:
        np.testing.assert_array_equal(getattr(again, key), getattr(model, key))
    # A symmetric joint is written as one coulomb value.
    sym = rnea.from_dict(with_terms("mr-3link", TERMS))
    assert all("coulomb_pos" not in link and "coulomb" in link for link in sym.to_dict()["links"])
    np.testing.assert_array_equal(sym.coulomb_pos, sym.coulomb)
    np.testing.assert_array_equal(sym.coulomb_neg, sym.coulomb)
    # tau_f = viscous qd + (coulomb_pos if qd >= 0 else coulomb_neg) tanh(qd / v) + offset
    rng = np.random.default_rng(30)
    q, qd, qdd = (rng.normal(0, 1, (40, 3)) for _ in range(3))
    qd[0] = 0.0
    T = {k: np.array(v) for k, v in ASYMMETRIC.items()}
    f = (
        T["viscous"] * qd
        + T["offset"]
        + np.where(qd > 0, T["coulomb_pos"], T["coulomb_neg"]) * np.tanh(qd / T["coulomb_velocity"])
    )
    np.testing.assert_allclose(rnea.friction_torques(model, qd), f, rtol=1e-14, atol=1e-15)
    assert np.array_equal(rnea.friction_torques(model, qd[0]), T["offset"])  # at rest
    rigid = rnea.newton_euler(model, q, qd, qdd).tau
    for compiled in (True, False):
        tau = rnea.inverse_dynamics(model, q, qd, qdd, compiled=compiled)
        assert np.abs(tau - (rigid + T["armature"] * qdd + f)).max() < 1e-12


@pytest.mark.parametrize(
    ("link", "fragment", "where"),
    [
        ({"coulomb": 1.0, "coulomb_pos": 2.0}, "not both", "links[1].coulomb_pos"),
        ({"coulomb": 1.0, "coulomb_neg": 2.0}, "not both", "links[1].coulomb_neg"),
        ({"coulomb_neg": -0.5}, "coulomb_neg must be >= 0", "links[1].coulomb_neg"),
        ({"coulomb_pos": -1}, "coulomb_pos must be >= 0", "links[1].coulomb_pos"),
        ({"offset": "x"}, "", "links[1].offset"),
        ({"transmission": {"ratio": 0}}, "ratio must be non-zero", "links[1].transmission.ratio"),
        (
            {"transmission": {"torque_constant": 0.0}},
            "non-zero",
            "links[1].transmission.torque_constant",
        ),
        (
            {"transmission": {"ratio": 10, "rotor_inertia": -1e-5}},
            "rotor_inertia must be >= 0",
            "links[1].transmission.rotor_inertia",
        ),
        ({"transmission": {"ratio": 10, "gear": 2}}, "", "links[1].transmission"),
        ({"transmission": 100}, "expected a mapping", "links[1].transmission"),
        ({"transmission": {}}, "expected ratio", "links[1].transmission"),
    ],
)
def test_asymmetric_and_transmission_yaml_errors(tmp_path, link, fragment, where):
    message = link_error(tmp_path, link)
    assert where in message, message
    assert fragment in message, message


def test_negative_offset_and_model_arguments():
    model = one_joint_asym(0.5, offset=-0.7)
    assert rnea.friction_torques(model, [0.0])[0] == -0.7
    with pytest.raises(rnea.RobotError, match="not both"):
        rnea.Model(
            M=model.M,
            A=model.A,
            G=model.G,
            M_tip=model.M_tip,
            gravity=model.gravity,
            coulomb=[1.0],
            coulomb_pos=[2.0],
        )
    with pytest.raises(rnea.RobotError, match="torque_constant must be finite and non-zero"):
        rnea.Model(
            M=model.M,
            A=model.A,
            G=model.G,
            M_tip=model.M_tip,
            gravity=model.gravity,
            torque_constant=[0.0],
        )
    # A copy with another field keeps the friction (dataclasses.replace re-validates).
    import dataclasses

    asym = one_joint_asym(0.5, coulomb_pos=2.0, coulomb_neg=1.0)
    copy = dataclasses.replace(asym, gravity=[0.0, 0.0, -1.0])
    assert copy.coulomb_pos[0] == 2.0
    assert copy.coulomb_neg[0] == 1.0


def test_asymmetric_coulomb_decelerates_at_its_own_rate_each_way():
    # tau = 0, |qd| >> v_s: (I + a) qdd = -(coulomb_pos + offset) for qd > 0 and
    # +coulomb_neg - offset for qd < 0: qd(t) = qd0 -+ rate t, a straight line each way.
    I, cp, cn, off = 0.5, 2.0, 1.0, 0.25
    model = one_joint_asym(I, coulomb_pos=cp, coulomb_neg=cn, offset=off, coulomb_velocity=0.001)
    t = np.linspace(0.0, 0.5, 11)
    for qd0, rate in ((3.0, -(cp + off) / I), (-3.0, (cn - off) / I)):
        for compiled in (True, False):
            sim = rnea.simulate(
                model, t, np.zeros((11, 1)), [0.0], [qd0], dt=1e-3, compiled=compiled
            )
            err = np.abs(sim.qd[:, 0] - (qd0 + rate * t)).max()
            assert err < 1e-9, (qd0, compiled, err)
            err_q = np.abs(sim.q[:, 0] - (qd0 * t + 0.5 * rate * t**2)).max()
            assert err_q < 1e-9, (qd0, compiled, err_q)
    # Forward dynamics at speed, both signs, against the same closed form.
    qdd = rnea.forward_dynamics(model, [[0.0], [0.0]], [[5.0], [-5.0]], [[3.0], [3.0]])
    np.testing.assert_allclose(qdd[:, 0], [(3.0 - cp - off) / I, (3.0 + cn - off) / I], rtol=1e-12)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_forward_inverts_inverse_with_asymmetric_friction(name):
    d = rnea.load_robot(name).to_dict()
    rng = np.random.default_rng(31)
    for link in d["links"]:
        link.update(
            armature=float(rng.uniform(0, 0.5)),
            viscous=float(rng.uniform(0, 2)),
            coulomb_pos=float(rng.uniform(0, 3)),
            coulomb_neg=float(rng.uniform(0, 3)),
            offset=float(rng.normal(0, 1)),
            coulomb_velocity=float(rng.uniform(0.01, 0.2)),
        )
    model = rnea.from_dict(d)
    N = 30
    q = rng.uniform(-np.pi, np.pi, (N, model.n))
    qd = rng.normal(0, 0.1, (N, model.n))
    qdd = rng.normal(0, 5, (N, model.n))
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    fast = rnea.forward_dynamics(model, q, qd, tau)
    assert np.abs(fast - qdd).max() < 1e-9
    interp = rnea.forward_dynamics(model, q, qd, tau, compiled=False)  # the Python ABA
    assert np.abs(interp - qdd).max() < 1e-9


def test_derivatives_with_asymmetric_friction_match_finite_differences():
    d = rnea.load_robot("ur5").to_dict()
    rng = np.random.default_rng(32)
    for link in d["links"]:
        link.update(
            viscous=float(rng.uniform(0, 1)),
            coulomb_pos=float(rng.uniform(0.5, 3)),
            coulomb_neg=float(rng.uniform(0.5, 3)),
            offset=float(rng.normal()),
            coulomb_velocity=float(rng.uniform(0.3, 1.0)),
        )
    model = rnea.from_dict(d)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (6, 6)) for _ in range(3))
    qd[np.abs(qd) < 0.05] = 0.3  # away from the kink at qd = 0
    der = rnea.id_derivatives(model, q, qd, qdd)
    ref = rnea.id_derivatives(model, q, qd, qdd, compiled=False)
    assert np.abs(der.dtau_dqd - ref.dtau_dqd).max() < 1e-11
    h = 1e-6
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        fd = (
            rnea.inverse_dynamics(model, q, qd + e, qdd)
            - rnea.inverse_dynamics(model, q, qd - e, qdd)
        ) / (2 * h)
        assert np.abs(fd - der.dtau_dqd[:, :, j]).max() < 1e-6
    # The friction's own slope: the side of qd = 0 decides the magnitude.
    from rnea.kernel.derivatives import friction_derivative

    one = one_joint_asym(0.5, coulomb_pos=2.0, coulomb_neg=1.0, coulomb_velocity=0.5)
    slope = friction_derivative(one, np.array([[1e-9], [-1e-9]]))[:, 0]
    np.testing.assert_allclose(slope, [2.0 / 0.5, 1.0 / 0.5], rtol=1e-12)


def test_transmission_keys_scale_and_rotor_inertia():
    # The TIAGo arm's published drive (FIGAROH): ratio 100, k_motor -0.087 (a sign) on
    # arm_3; ratio 336, k_motor -0.0613 on arm_5; the torso's effort as it is.
    d = rnea.load_robot("mr-3link").to_dict()
    d["links"][0]["armature"] = 0.01
    d["links"][0]["transmission"] = {"ratio": 100, "torque_constant": -0.087, "rotor_inertia": 2e-6}
    d["links"][1]["transmission"] = {"ratio": 336, "torque_constant": -0.0613}
    model = rnea.from_dict(d)
    np.testing.assert_allclose(rnea.effort_scale(model), [-8.7, 336 * -0.0613, 1.0], rtol=1e-15)
    assert model.armature[0] == 0.01 + 100**2 * 2e-6  # ratio^2 J joins the armature
    again = rnea.from_dict(model.to_dict())
    np.testing.assert_array_equal(rnea.effort_scale(again), rnea.effort_scale(model))
    np.testing.assert_array_equal(again.armature, model.armature)
    assert model.to_dict()["links"][0]["transmission"] == {
        "ratio": 100.0,
        "torque_constant": -0.087,
    }
    # Overrides: n numbers, NAME=VALUE pairs (the rest the robot's), "robot".
    j = model.joint_names
    np.testing.assert_array_equal(rnea.effort_scale(model, "1,2,3"), [1, 2, 3])
    np.testing.assert_array_equal(rnea.effort_scale(model, [1, 2, 3]), [1, 2, 3])
    np.testing.assert_allclose(
        rnea.effort_scale(model, f"{j[2]}=-2"), [-8.7, 336 * -0.0613, -2.0], rtol=1e-15
    )
    np.testing.assert_array_equal(rnea.effort_scale(model, "robot"), rnea.effort_scale(model))
    np.testing.assert_array_equal(rnea.effort_scale(None, "2,3"), [2, 3])
    for bad, fragment in (
        ("1,2", r"2 scale\(s\) for 3 joint\(s\)"),
        ("1,0,1", "non-zero"),
        ("1,x,1", "expected a number"),
        ("nope=2", "unknown joint"),
        (f"1,{j[0]}=2", "not both"),
        ("1,nan,1", "finite"),
    ):
        with pytest.raises(rnea.RneaError, match=fragment):
            rnea.effort_scale(model, bad)


def test_stats_scales_measured_efforts(tmp_path):
    d = rnea.load_robot("mr-3link").to_dict()
    d["links"][1]["transmission"] = {"ratio": 50, "torque_constant": 0.1}
    robot = tmp_path / "r.yaml"
    robot.write_text(yaml.safe_dump(d))
    table = tmp_path / "efforts.csv"
    table.write_text("t,tau1,tau2,tau3\n0,1,2,-3\n0.1,-2,1,0.5\n")
    runner = CliRunner()
    out = tmp_path / "s.csv"
    for args, peaks in (
        (["-r", robot], [2, 2, 3]),
        (["-r", robot, "--effort-scale", "robot"], [2, 10, 3]),
        (["--effort-scale", "10,1,-2"], [20, 2, 6]),
        (["-r", robot, "--effort-scale", "3=4"], [2, 10, 12]),
    ):
        result = runner.invoke(cli, ["stats", str(table), "-o", str(out)] + [str(a) for a in args])
        assert result.exit_code == 0, result.output
        rows = [line.split(",") for line in out.read_text().splitlines()]
        k = rows[0].index("peak_abs")
        np.testing.assert_allclose([float(r[k]) for r in rows[1:]], peaks, rtol=1e-15)


def test_tiago_motor_currents_become_joint_torques(tmp_path):
    """The real TIAGo log's efforts are motor currents: --effort-scale with the published
    reduction ratios and motor constants (README of the data) gives joint torques."""
    from pathlib import Path

    data = Path(__file__).resolve().parents[2] / "shared" / "data" / "tiago-identification"
    if not (data / "tiago_effort.csv").exists():
        pytest.skip("the shared TIAGo data is not beside the clone")
    ratio = np.array([1, 100, 100, 100, 100, 336, 336, 336])
    k = np.array([1, 0.136, 0.136, -0.087, -0.087, -0.0613, -0.0613, -0.0613])
    names = ["torso_lift_joint"] + [f"arm_{i}_joint" for i in range(1, 8)]
    links = [
        {
            "name": f"l{i}",
            "joint": j,
            "M": np.eye(4).tolist(),
            "A": [0, 0, 1, 0, 0, 0],
            "mass": 1.0,
            "inertia": [0.1, 0.1, 0.1],
        }
        | ({"transmission": {"ratio": int(ratio[i]), "torque_constant": float(k[i])}} if i else {})
        for i, j in enumerate(names)
    ]
    robot = tmp_path / "tiago8.yaml"
    robot.write_text(yaml.safe_dump({"name": "tiago8", "links": links}))
    model = rnea.load_robot(str(robot))
    np.testing.assert_allclose(rnea.effort_scale(model), ratio * k, rtol=1e-15)
    out = tmp_path / "stats.csv"
    result = CliRunner().invoke(
        cli,
        [
            "stats",
            str(data / "tiago_effort.csv"),
            "-r",
            str(robot),
            "--columns",
            "tau=- {joint}_effort",
            "--effort-scale",
            "robot",
            "-o",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    rows = [line.split(",") for line in out.read_text().splitlines()]
    peaks = np.array([float(r[rows[0].index("peak_abs")]) for r in rows[1:]])
    lines = (data / "tiago_effort.csv").read_text().splitlines()
    effort = np.array([[float(x) for x in line.split(",")[1:]] for line in lines[1:]])
    np.testing.assert_allclose(peaks, np.abs(effort * ratio * k).max(axis=0), rtol=1e-12)
    assert 20 < peaks[2] < 200  # the shoulder: tens of N m, not a current of a few A


def test_joint_terms_that_are_zero_everywhere_change_no_bit():
    """Inverse dynamics leaves out the joint terms that are zero on every joint (tanh is
    the costly part): the torques are those of the whole formula, bit for bit."""
    from rnea.kernel.reference import joint_friction

    rng = np.random.default_rng(5)
    qd = rng.normal(0, 2, (500, 4))
    qd[0] = 0.0
    v, c, vs = rng.uniform(0, 1, 4), rng.uniform(0, 1, 4), np.full(4, 0.01)
    zero = np.zeros(4)
    for cp, cn, off in ((zero, zero, zero), (c, zero, zero), (zero, zero, c), (c, c, zero)):
        whole = v * qd + np.where(qd >= 0.0, cp, cn) * np.tanh(qd / vs) + off
        assert np.array_equal(joint_friction(v, cp, cn, off, vs, qd), whole)
    model = rnea.load_robot("panda")  # viscous friction from its URDF, nothing else
    assert model.viscous.any()
    assert not model.armature.any()
    q, qdd = rng.uniform(-1, 1, (2, 300, 7))
    qd = rng.uniform(-1, 1, (300, 7))
    d = model.to_dict()
    for link in d["links"]:
        link.pop("viscous", None)
    rigid = rnea.inverse_dynamics(rnea.from_dict(d), q, qd, qdd)
    whole = rigid + (model.armature * qdd + (model.viscous * qd + 0.0 * np.tanh(qd / 0.01) + 0.0))
    assert np.array_equal(rnea.inverse_dynamics(model, q, qd, qdd), whole)
