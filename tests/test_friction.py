"""Joint friction and rotor inertia: the YAML keys, the terms added to inverse dynamics,
their split in `rnea torques --dump-dir`, forward(inverse) with them, and closed forms."""


import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import read_csv

import rnea
from rnea.cli.main import cli
from rnea.model.model import DEFAULT_COULOMB_VELOCITY

TERMS = {"armature": [0.4, 0.25, 0.1], "viscous": [1.5, 0.8, 0.3], "coulomb": [2.0, 1.2, 0.5],
         "coulomb_velocity": [0.05, 0.02, 0.1]}
#: Asymmetric Coulomb friction (qd > 0, qd < 0) and an offset of each sign.
ASYMMETRIC = {"armature": [0.4, 0.25, 0.1], "viscous": [1.5, 0.8, 0.3],
              "coulomb_pos": [2.0, 0.4, 0.0], "coulomb_neg": [1.1, 1.2, 0.7],
              "offset": [0.3, -0.6, 0.0], "coulomb_velocity": [0.05, 0.02, 0.1]}


def with_terms(name, terms=None, seed=None):
    """The built-in robot ``name`` with joint terms: ``terms`` (per joint lists) or random."""
    d = rnea.load_robot(name).to_dict()
    rng = np.random.default_rng(seed)
    for i, link in enumerate(d["links"]):
        if terms is not None:
            link.update({k: v[i] for k, v in terms.items()})
        else:
            link.update(armature=float(rng.uniform(0, 0.5)), viscous=float(rng.uniform(0, 2)),
                        coulomb=float(rng.uniform(0, 3)),
                        coulomb_velocity=float(rng.uniform(0.01, 0.2)))
    return d




def test_yaml_keys_and_defaults():
    plain = rnea.load_robot("mr-3link")
    assert not plain.has_joint_terms
    assert (plain.armature == 0).all() and (plain.viscous == 0).all()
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


@pytest.mark.parametrize("key, value, fragment", [
    ("viscous", -1.0, "viscous must be >= 0, is -1"),
    ("armature", -0.5, "armature must be >= 0"),
    ("coulomb", [1, 2], "expected a number"),
    ("coulomb_velocity", 0.0, "coulomb_velocity must be > 0"),
    ("viscus", 1.0, "did you mean 'viscous'"),
])
def test_yaml_errors(tmp_path, key, value, fragment):
    d = rnea.load_robot("mr-3link").to_dict()
    d["links"][1][key] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(d))
    with pytest.raises(rnea.RobotError) as info:
        rnea.load_robot(str(path))
    message = str(info.value)
    assert "\n" not in message and "links[1]" in message and fragment in message, message


def test_inverse_dynamics_adds_the_joint_terms():
    model = rnea.from_dict(with_terms("mr-3link", TERMS))
    rng = np.random.default_rng(20)
    q, qd, qdd = (rng.normal(0, 1, (30, 3)) for _ in range(3))
    qd[0] = 0.0  # at rest the Coulomb term is zero, not +-F_c
    rigid = rnea.newton_euler(model, q, qd, qdd).tau
    a, b, fc, vs = (np.array(TERMS[k]) for k in ("armature", "viscous", "coulomb",
                                                 "coulomb_velocity"))
    expected = rigid + a * qdd + b * qd + fc * np.tanh(qd / vs)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    assert np.abs(tau - expected).max() < 1e-12
    np.testing.assert_array_equal(tau[0], rigid[0] + a * qdd[0])
    # newton_euler stays the rigid-body recursion: same as the robot without joint terms.
    plain = rnea.load_robot("mr-3link")
    np.testing.assert_array_equal(rigid, rnea.inverse_dynamics(plain, q, qd, qdd))
    np.testing.assert_allclose(rnea.friction_torques(model, qd), b * qd + fc * np.tanh(qd / vs),
                               rtol=1e-15)


def test_torques_dump_splits_rigid_body_and_joint_terms(tmp_path):
    d = with_terms("mr-3link", ASYMMETRIC)
    robot = tmp_path / "friction.yaml"
    robot.write_text(yaml.safe_dump(d))
    model = rnea.load_robot(str(robot))
    rng = np.random.default_rng(21)
    q, qd, qdd = (rng.normal(0, 1, (12, 3)) for _ in range(3))
    t = np.arange(12) * 0.1
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row)
                                  for row in np.column_stack([t, q, qd, qdd])]
    traj = tmp_path / "traj.csv"
    traj.write_text("\n".join(lines) + "\n")
    runner = CliRunner()
    for args in (["-o", tmp_path / "tau.csv"],
                 ["-o", tmp_path / "tau_dump.csv", "--dump-dir", tmp_path / "dump"]):
        result = runner.invoke(cli, ["torques", str(robot), str(traj)] + [str(a) for a in args],
                               catch_exceptions=False)
        assert result.exit_code == 0, result.output
    _, tau = read_csv(tmp_path / "tau.csv")
    _, tau_dump = read_csv(tmp_path / "tau_dump.csv")
    np.testing.assert_array_equal(tau, tau_dump)
    np.testing.assert_array_equal(tau[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))
    header, parts = read_csv(tmp_path / "dump" / "joint_torques.csv")
    assert header == ["t"] + [f"tau_{p}{i}" for p in ("rb", "armature", "viscous", "coulomb",
                                                      "offset") for i in (1, 2, 3)]
    rb, arm, visc, coul, off = (parts[:, 1 + 3 * k:4 + 3 * k] for k in range(5))
    T = {k: np.array(v) for k, v in ASYMMETRIC.items()}
    np.testing.assert_array_equal(rb, rnea.newton_euler(model, q, qd, qdd).tau)
    np.testing.assert_allclose(arm, T["armature"] * qdd, rtol=1e-15)
    np.testing.assert_allclose(visc, T["viscous"] * qd, rtol=1e-15)
    magnitude = np.where(qd > 0, T["coulomb_pos"], T["coulomb_neg"])
    np.testing.assert_allclose(coul, magnitude * np.tanh(qd / T["coulomb_velocity"]),
                               rtol=1e-15)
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
    return rnea.from_dict({
        "name": "wheel", "gravity": [0, 0, -9.81],
        "links": [{"M": np.eye(4).tolist(), "A": [0, 0, 1, 0, 0, 0], "mass": 2.0,
                   "inertia": [1.0, 1.0, inertia], "armature": armature, "viscous": viscous,
                   "coulomb": coulomb, "coulomb_velocity": coulomb_velocity}]})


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
    assert err_v < 1e-9 and err_q < 1e-9
    np.testing.assert_allclose(sim.qdd[:, 0], -b * sim.qd[:, 0] / (I + a), rtol=1e-12)


def test_coulomb_is_smooth_and_saturates():
    model = one_joint(0.5, coulomb=2.0, coulomb_velocity=0.01)
    qd = np.array([[-1.0], [-0.01], [0.0], [0.01], [1.0]])
    f = rnea.friction_torques(model, qd)[:, 0]
    np.testing.assert_allclose(f, 2.0 * np.tanh(qd[:, 0] / 0.01), rtol=1e-15)
    assert f[2] == 0.0 and abs(f[4] - 2.0) < 1e-12 and abs(f[3] - 2.0 * np.tanh(1.0)) < 1e-15
    # Torque above F_c at speed: constant acceleration (tau - F_c) / I.
    qdd = rnea.forward_dynamics(model, [[0.0]], [[5.0]], [[3.0]])
    assert abs(qdd[0, 0] - (3.0 - 2.0) / 0.5) < 1e-12
