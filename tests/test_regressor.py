"""The joint-torque regressor: Y pi against the kernel's torques on random chains and trees,
the parameters and their change of frame against Pinocchio's."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from random_chains import joint_values, random_chain
from tree_models import random_tree

import rnea
from rnea.kernel import regressor as reg
from rnea.model import lie

UR5 = Path(__file__).parent / "data" / "urdf" / "ur5_robot.urdf"


def chain_model(seed, n, **terms):
    c = random_chain(seed, n)
    return rnea.Model(M=c.M, A=c.A, G=c.G, M_tip=c.M_tip, gravity=c.gravity, **terms)


def shifted(model, seed):
    """The same robot with each link frame {i} moved off the centre of mass (a random
    rigid transform): a G with off-diagonal blocks, the same torques."""
    rng = np.random.default_rng(seed)
    M, A, G = model.M.copy(), model.A.copy(), model.G.copy()
    for i in range(model.n):
        X = lie.exp_twist(rng.standard_normal(6), 0.5)  # {i'} in {i}
        M[i] = model.M[i] @ X
        Ad = lie.adjoint(lie.inv_se3(X))  # twists {i} -> {i'}
        A[i] = Ad @ model.A[i]
        G[i] = lie.adjoint(X).T @ model.G[i] @ lie.adjoint(X)
    return rnea.Model(
        M=M,
        A=A,
        G=G,
        M_tip=model.M_tip,
        gravity=model.gravity,
        parent=model.parent,
        tip_link=model.tip_link,
    )


def check(model, q, qd, qdd, ftip=None, friction=False):
    Y, tau0 = reg.regressor(model, q, qd, qdd, ftip, friction=friction, offset=True)
    pi = reg.parameters(model, friction)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    if not friction and model.has_joint_terms:
        tau = rnea.newton_euler(model, q, qd, qdd, ftip).tau
    err = np.abs(Y @ pi + tau0 - tau).max()
    assert err <= 1e-12 * np.abs(tau).max(), err
    return Y


@pytest.mark.parametrize("seed", range(6))
def test_y_pi_is_the_torque_on_random_chains_with_ftip_and_gravity(seed):
    n = 1 + seed % 6
    model = chain_model(seed, n)
    q, qd, qdd = joint_values(seed, n, 40)
    ftip = np.random.default_rng(seed).standard_normal((40, 6))
    Y = check(model, q, qd, qdd, ftip)
    assert Y.shape == (40, n, 10 * n)
    check(model, q, qd, qdd, ftip[0])  # one tip wrench for every row
    check(model, q[3], qd[3], qdd[3], ftip[3])  # one row: (n, 10 n)
    assert reg.regressor(model, q[3], qd[3], qdd[3]).shape == (n, 10 * n)


@pytest.mark.parametrize("seed", range(6))
def test_y_pi_is_the_torque_on_random_trees(seed):
    tree = random_tree(100 + seed, 3 + seed)
    model = tree.model()
    q, qd, qdd = joint_values(seed, model.n, 30)
    ftip = np.random.default_rng(seed).standard_normal(6)
    Y = check(model, q, qd, qdd, ftip)
    # Link j moves no joint outside the path from the base to it.
    for j in range(model.n):
        ancestors, i = set(), j
        while i >= 0:
            ancestors.add(i)
            i = model.parent[i]
        others = [i for i in range(model.n) if i not in ancestors]
        assert not Y[:, others, 10 * j : 10 * j + 10].any()


def test_frames_off_the_centre_of_mass_and_no_gravity():
    model = shifted(random_tree(7, 6).model(), 7)
    assert np.abs(model.G[:, :3, 3:]).max() > 0.01  # truly off the centre of mass
    q, qd, qdd = joint_values(7, model.n, 30)
    check(model, q, qd, qdd, np.ones(6))
    Y = reg.regressor(model, q, qd, qdd, gravity=False)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, gravity=False)
    assert np.abs(Y @ reg.parameters(model) - tau).max() <= 1e-12 * np.abs(tau).max()


def test_a_general_g_is_projected_on_the_rigid_body_form():
    model = chain_model(3, 3)
    G = model.G.copy()
    G[1, 3:, 3:] += np.diag([0.3, 0.0, -0.1])  # no rigid body has this
    G[1, :3, 3:] += np.eye(3) * 0.01  # a symmetric part: projected away
    G[1, 3:, :3] = G[1, :3, 3:].T
    general = rnea.Model(M=model.M, A=model.A, G=G, M_tip=model.M_tip, gravity=model.gravity)
    pi = reg.parameters(general)
    assert pi[10] == pytest.approx(np.trace(G[1, 3:, 3:]) / 3)
    rigid = rnea.Model(
        M=model.M,
        A=model.A,
        M_tip=model.M_tip,
        gravity=model.gravity,
        G=np.array([reg.spatial_inertia(pi[10 * j : 10 * j + 10]) for j in range(3)]),
    )
    q, qd, qdd = joint_values(3, 3, 20)
    tau = rnea.inverse_dynamics(rigid, q, qd, qdd)
    assert np.abs(reg.regressor(general, q, qd, qdd) @ pi - tau).max() < 1e-12 * abs(tau).max()


def test_joint_terms_columns():
    model = chain_model(
        4,
        4,
        armature=[0.1, 0.0, 0.3, 0.2],
        viscous=[0.5, 1.0, 0.0, 0.2],
        coulomb=[1.0, 0.0, 2.0, 0.5],
        coulomb_velocity=[0.01, 0.1, 0.02, 1.0],
    )
    q, qd, qdd = joint_values(4, 4, 25, scale=0.2)
    Y = check(model, q, qd, qdd, friction=True)
    assert Y.shape == (25, 4, 52)
    check(model, q, qd, qdd)  # the rigid body alone
    names = reg.regressor_names(model, True)
    k = names.index("Y3_3_coulomb")
    np.testing.assert_array_equal(Y.reshape(25, -1)[:, k], np.tanh(qd[:, 2] / 0.02))
    assert not Y.reshape(25, -1)[:, names.index("Y2_3_viscous")].any()
    assert names[:2] == ["Y1_1_m", "Y1_1_mcx"]
    assert "Y2_3_mcx" in names
    assert reg.parameter_names(model, True)[-3:] == ["4_armature", "4_viscous", "4_coulomb"]
    np.testing.assert_array_equal(reg.parameters(model, True)[-3:], [0.2, 0.2, 0.5])


def test_parameters_in_another_frame_equal_those_of_the_transformed_inertia():
    rng = np.random.default_rng(11)
    for _ in range(10):
        G = shifted(chain_model(int(rng.integers(1000)), 1), int(rng.integers(1000))).G[0]
        T = lie.exp_twist(rng.standard_normal(6), 1.0)  # {b} in {a}
        Ga = lie.adjoint(lie.inv_se3(T)).T @ G @ lie.adjoint(lie.inv_se3(T))
        np.testing.assert_allclose(
            reg.transform_parameters(reg.inertial_parameters(G), T),
            reg.inertial_parameters(Ga),
            atol=1e-12,
        )
        np.testing.assert_allclose(reg.spatial_inertia(reg.inertial_parameters(G)), G, atol=1e-12)


def test_pseudo_inertia_is_positive_definite_exactly_for_a_body():
    model = random_tree(5, 5).model()
    for j in range(5):
        assert np.linalg.eigvalsh(reg.pseudo_inertia(reg.parameters(model)[10 * j :][:10]))[0] > 0
    pi = reg.inertial_parameters(lie.spatial_inertia(1.0, np.diag([0.1, 0.1, 0.3])))
    assert np.linalg.eigvalsh(reg.pseudo_inertia(pi))[0] < 0  # the triangle inequality broken


def _pin_frames(pm, pd, joint_ids):
    import pinocchio as pin

    pin.forwardKinematics(pm, pd, pin.neutral(pm))
    return np.array([pd.oMi[k].homogeneous for k in joint_ids])


def test_ur5_against_pinocchio_joint_frame_parameters_and_regressor():
    pin = pytest.importorskip("pinocchio")
    model = rnea.load_robot(str(UR5))
    pm = pin.buildModelFromUrdf(str(UR5))
    pd = pm.createData()
    ids = [pm.getJointId(name) for name in model.joint_names]
    pi_pin = reg.parameters(model, frames=_pin_frames(pm, pd, ids))
    ref = np.concatenate([pm.inertias[k].toDynamicParameters() for k in ids])
    np.testing.assert_allclose(pi_pin, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, (3, 6))
        tau = pin.rnea(pm, pd, q, qd, qdd)
        Yp = pin.computeJointTorqueRegressor(pm, pd, q, qd, qdd)
        assert np.abs(Yp @ pi_pin - tau).max() < 1e-11 * np.abs(tau).max()
        assert (
            np.abs(reg.regressor(model, q, qd, qdd) @ reg.parameters(model) - tau).max()
            < 1e-11 * np.abs(tau).max()
        )


def test_random_tree_against_pinocchio_joint_frame_parameters():
    pin = pytest.importorskip("pinocchio")
    tree = random_tree(21, 6)
    model = tree.model()
    pm, _, order = tree.pinocchio()
    pd = pm.createData()
    ids = [order.index(i) + 1 for i in range(tree.n)]  # our link i is Pinocchio's joint
    pi_pin = reg.parameters(model, frames=_pin_frames(pm, pd, ids))
    ref = np.concatenate([pm.inertias[k].toDynamicParameters() for k in ids])
    np.testing.assert_allclose(pi_pin, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    q, qd, qdd = np.random.default_rng(3).uniform(-1, 1, (3, 6))
    x = lambda v: v[order]  # noqa: E731
    Yp = pin.computeJointTorqueRegressor(pm, pd, x(q), x(qd), x(qdd))
    tau = pin.rnea(pm, pd, x(q), x(qd), x(qdd))
    perm = np.concatenate([np.arange(10 * i, 10 * i + 10) for i in order])
    assert np.abs(Yp @ pi_pin[perm] - tau).max() < 1e-11 * np.abs(tau).max()


def floating_case(seed, n, N):
    from floating_models import floating_tree_dict, random_base, random_pose

    tree = random_tree(seed, n)
    base = random_base(seed)
    model = rnea.from_dict(floating_tree_dict(tree, base))
    rng = np.random.default_rng(seed)
    bs = rnea.BaseState(random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 1, (N, 6)))
    q, qd, qdd = joint_values(seed, n, N)
    return tree, base, model, bs, q, qd, qdd


@pytest.mark.parametrize("seed", range(4))
def test_floating_base_rows_and_parameters(seed):
    n = 2 + seed
    _, _, model, bs, q, qd, qdd = floating_case(seed, n, 20)
    ftip = np.random.default_rng(seed).standard_normal((20, 6))
    Y, tau0 = reg.regressor(model, q, qd, qdd, ftip, base=bs, offset=True)
    assert Y.shape == (20, 6 + n, 10 * (n + 1))
    pi = reg.parameters(model)
    assert reg.parameter_names(model)[:2] == ["0_m", "0_mcx"]
    np.testing.assert_allclose(pi[:10], reg.inertial_parameters(model.base_G))
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, base=bs)
    assert np.abs(Y @ pi + tau0 - tau).max() <= 1e-12 * np.abs(tau).max()
    names = reg.regressor_names(model)
    assert names[0] == "Ybase_mx_0_m"
    assert names[-1] == f"Y{n}_{n}_Izz"
    assert len(names) == (6 + n) * 10 * (n + 1)


def test_floating_tree_against_pinocchio_free_flyer_regressor():
    pin = pytest.importorskip("pinocchio")
    from floating_models import floating_tree_pinocchio, from_pin_tau, to_pin_q, to_pin_v

    tree, base, model, bs, q, qd, qdd = floating_case(40, 5, 3)
    pm, order = floating_tree_pinocchio(tree, base)
    pd = pm.createData()
    ids = [order.index(i) + 2 for i in range(tree.n)]  # our link i is Pinocchio's joint
    pi = reg.parameters(model, frames=_pin_frames(pm, pd, ids))
    ref = np.concatenate(
        [pm.inertias[1].toDynamicParameters()] + [pm.inertias[k].toDynamicParameters() for k in ids]
    )
    np.testing.assert_allclose(pi, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    Y = reg.regressor(model, q, qd, qdd, base=bs)
    perm = np.r_[0:10, np.concatenate([np.arange(10 * (i + 1), 10 * (i + 2)) for i in order])]
    idx = np.r_[0:6, 6 + np.asarray(order)]
    for r in range(3):
        qp = np.r_[to_pin_q(bs.pose[r], q[r])[:7], q[r][order]]
        vp = np.r_[to_pin_v(bs.twist[r], qd[r])[:6], qd[r][order]]
        ap = np.r_[to_pin_v(bs.dtwist[r], qdd[r])[:6], qdd[r][order]]
        Yp = pin.computeJointTorqueRegressor(pm, pd, qp, vp, ap)
        tau = from_pin_tau(Yp @ pi[perm])  # Pinocchio's regressor, our pi
        assert np.abs(tau - (Y[r] @ reg.parameters(model))[idx]).max() < 1e-10 * abs(tau).max()


def test_refusals_are_one_line():
    model = chain_model(1, 2)
    q = np.zeros(2)
    with pytest.raises(rnea.RneaError, match="offset=True"):
        reg.regressor(model, q, q, q, np.ones(6))
    with pytest.raises(rnea.RneaError, match="frames must have shape"):
        reg.parameters(model, frames=np.eye(4))
    with pytest.raises(rnea.RneaError, match=r"shape \(N, 2\)"):
        reg.regressor(model, np.zeros(3), q, q)
    with pytest.raises(rnea.RneaError, match="fixed base"):
        reg.regressor(model, q, q, q, base=rnea.BaseState())


def test_exports():
    assert rnea.regressor is reg.regressor
    assert rnea.parameters is reg.parameters
    assert rnea.parameter_names is reg.parameter_names


def test_a_rigid_bodys_mass_is_its_own_number():
    """The parameters of a rigid-body G give its mass exactly, not a mean of three."""
    model = rnea.load_robot("ur5")
    pi = rnea.parameters(model).reshape(model.n, 10)
    assert pi[:, 0].tolist() == [float(G[3, 3]) for G in model.G]


# ---------------------------------------------------------------------------------------
# Selectable joint terms: asymmetric Coulomb, offset, per joint

#: Selections of joint terms, as the library and --friction take them.
SELECTIONS = [
    True,
    ("viscous", "offset"),
    {"armature", "coulomb_pos", "coulomb_neg"},
    "viscous,coulomb,offset,armature",
    "coulomb_pos",
    "offset",
    "viscous;coulomb_pos,coulomb_neg,offset@2,j4",
    {"*": ("viscous",), 3: ["coulomb"]},
]


def asymmetric_chain(seed=7, n=4):
    rng = np.random.default_rng(seed)
    pos, neg = rng.uniform(0.2, 2.0, n), rng.uniform(0.2, 2.0, n)
    pos[1] = neg[1] = 0.8  # one symmetric joint
    return chain_model(
        seed,
        n,
        armature=rng.uniform(0, 0.3, n),
        viscous=rng.uniform(0, 1, n),
        coulomb_pos=pos,
        coulomb_neg=neg,
        offset=rng.normal(0, 1, n),
        coulomb_velocity=rng.uniform(0.05, 0.5, n),
    )


@pytest.mark.parametrize("friction", SELECTIONS, ids=range(len(SELECTIONS)))
def test_selected_terms_y_pi_plus_the_known_terms_is_the_torque(friction):
    model = asymmetric_chain()
    q, qd, qdd = joint_values(8, 4, 40, scale=0.4)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    Y = reg.regressor(model, q, qd, qdd, friction=friction)
    pi = reg.parameters(model, friction)
    known = reg.known_joint_torques(model, qd, qdd, friction)
    names = reg.parameter_names(model, friction)
    assert Y.shape == (40, 4, len(pi))
    assert len(names) == len(pi)
    assert np.abs(Y @ pi + known - tau).max() <= 1e-12 * np.abs(tau).max()
    np.testing.assert_allclose(
        reg.regressor(model, q, qd, qdd, friction=friction, compiled=False), Y, rtol=0, atol=1e-12
    )
    # Each joint term's column is the torque's derivative in its parameter (linear: a
    # difference of the model with the parameter moved, independent of the columns' code).
    import dataclasses

    for c, name in enumerate(names[40:], start=40):
        i, term = int(name.split("_", 1)[0]) - 1, name.split("_", 1)[1]
        changes = {}
        fields = [term] if term != "coulomb" else ["coulomb_pos", "coulomb_neg"]
        for f in fields:
            v = getattr(model, f).copy()
            v[i] += 0.5
            changes[f] = v
        if term == "coulomb":
            changes["coulomb"] = None  # stays 0: the magnitudes are the asymmetric fields
        moved = dataclasses.replace(model, **changes)
        d = (rnea.inverse_dynamics(moved, q, qd, qdd) - tau) / 0.5
        assert np.abs(d - Y[:, :, c]).max() < 1e-12, name


def test_selection_names_order_and_without_the_asymmetry():
    model = asymmetric_chain()
    names = reg.parameter_names(model, "offset,viscous,coulomb_neg,coulomb_pos")
    assert names[40:44] == ["1_viscous", "1_coulomb_pos", "1_coulomb_neg", "1_offset"]
    assert reg.parameter_names(model, True) == reg.parameter_names(
        model, ["armature", "viscous", "coulomb"]
    )
    per = reg.friction_terms(model, "viscous;coulomb_pos,coulomb_neg@2,j4")
    assert per == (
        ("viscous",),
        ("coulomb_pos", "coulomb_neg"),
        ("viscous",),
        ("coulomb_pos", "coulomb_neg"),
    )
    assert reg.friction_terms(model, "") == (reg.JOINT_TERM_NAMES,) * 4
    assert reg.friction_terms(model, False) == ((),) * 4
    # "coulomb" of an asymmetric joint is the mean of its magnitudes.
    k = reg.parameter_names(model, True).index("1_coulomb")
    assert reg.parameters(model, True)[k] == 0.5 * (model.coulomb_pos[0] + model.coulomb_neg[0])
    # Without friction the known torque is all of the joint terms.
    _q, qd, qdd = joint_values(9, 4, 5)
    np.testing.assert_allclose(
        reg.known_joint_torques(model, qd, qdd),
        model.armature * qdd + rnea.friction_torques(model, qd),
        rtol=1e-15,
    )


@pytest.mark.parametrize(
    ("friction", "fragment"),
    [
        ("viscus", "did you mean viscous"),
        ("coulomb,coulomb_pos", "give one or the other"),
        ("viscous@nope", "unknown joint 'nope'"),
        ("viscous@", "no joint after '@'"),
        ("viscous;offset", "every joint is given twice"),
        ({"9": ["viscous"]}, "unknown joint '9'"),
    ],
)
def test_bad_selections_are_one_line_errors(friction, fragment):
    model = asymmetric_chain()
    with pytest.raises(rnea.RneaError, match=fragment) as info:
        reg.parameter_names(model, friction)
    assert "\n" not in str(info.value)


def test_friction_option_on_the_commands(tmp_path):
    from click.testing import CliRunner
    from conftest import read_csv

    from rnea.cli.main import cli

    model = rnea.load_robot("mr-3link")
    q, qd, qdd = joint_values(5, 3, 6)
    header = [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    src = tmp_path / "traj.csv"
    src.write_text(
        ",".join(header)
        + "\n"
        + "\n".join(",".join(repr(float(x)) for x in row) for row in np.column_stack([q, qd, qdd]))
        + "\n"
    )
    runner = CliRunner()
    spec = "viscous,coulomb_pos,coulomb_neg,offset"
    for args in (
        ["regressor", "mr-3link", src, "--friction", spec],
        ["regressor", "--friction", spec, "mr-3link", src],
        ["regressor", f"--friction={spec}", "mr-3link", src],
    ):
        res = runner.invoke(cli, [str(a) for a in args] + ["-o", str(tmp_path / "Y.csv")])
        assert res.exit_code == 0, res.output
        h, data = read_csv(tmp_path / "Y.csv")
        assert h == reg.regressor_names(model, spec)
        np.testing.assert_allclose(
            data.reshape(6, 3, -1), reg.regressor(model, q, qd, qdd, friction=spec), atol=1e-12
        )
    # A bare --friction before the robot leaves the robot as the robot: today's set.
    for args in (
        ["parameters", "--friction", "mr-3link"],
        ["parameters", "mr-3link", "--friction"],
    ):
        res = runner.invoke(cli, args)
        assert res.exit_code == 0, res.output
        assert res.stdout.splitlines()[0].split(",") == reg.parameter_names(model, True)
    for value, names in (
        ("false", reg.parameter_names(model)),
        ("true", reg.parameter_names(model, True)),
    ):  # as job files give it
        res = runner.invoke(cli, ["parameters", "mr-3link", f"--friction={value}"])
        assert res.stdout.splitlines()[0].split(",") == names
    res = runner.invoke(cli, ["parameters", "mr-3link", "--friction", "offset@2"])
    assert res.stdout.splitlines()[0].split(",")[30:] == ["2_offset"]
    res = runner.invoke(cli, ["parameters", "mr-3link", "--friction", "viscos"])
    assert res.exit_code == 1
    assert res.stderr.startswith("rnea: error: unknown friction term")
