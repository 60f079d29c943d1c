"""rnea.id_derivatives and `rnea derivatives`: against Pinocchio's computeRNEADerivatives
(UR5 and Panda URDFs, random trees, floating trees), central finite differences of rnea's
own torques (random chains and trees with armature, friction, tip wrenches and loads,
floating bases), the mass matrix, and the command's table and errors."""

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import write_csv
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import rnea
from rnea.cli.main import cli
from rnea.model.urdf import model_from_urdf_text

sys.path.insert(0, str(Path(__file__).parent))
from floating_models import (
    floating_tree_dict,
    floating_tree_pinocchio,
    perm,
    random_base,
    random_pose,
    to_pin_q,
    to_pin_v,
)
from random_chains import random_chain, se3_matrix
from tree_models import random_tree

try:
    import pinocchio as pin
except ImportError:  # test-only dependency (pip package `pin`)
    pin = None
needs_pinocchio = pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")

URDF_DIR = Path(__file__).parent / "data" / "urdf"
TOL = 1e-7  # the brief's bound; the figures are near 1e-13 against Pinocchio


def rel(a, b) -> float:
    """max |a - b| relative to the size of b (at least 1)."""
    return float(np.abs(np.asarray(a) - b).max() / max(1.0, np.abs(b).max()))


def rows(n, N, seed, scale=1.5):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-scale, scale, (N, n)) for _ in range(3))


def with_terms(model, seed):
    """``model`` with random armature, viscous and Coulomb friction (and a Coulomb velocity
    of the order of the velocities, so that the sech^2 slope matters)."""
    rng = np.random.default_rng(seed)
    n = model.n
    return rnea.Model(
        M=model.M,
        A=model.A,
        G=model.G,
        M_tip=model.M_tip,
        gravity=model.gravity,
        name="terms",
        parent=model.parent,
        tip_link=model.tip_link,
        armature=rng.uniform(0.01, 0.3, n),
        viscous=rng.uniform(0.0, 0.8, n),
        coulomb=rng.uniform(0.1, 2.0, n),
        coulomb_velocity=rng.uniform(0.3, 1.5, n),
    )


# ---------------------------------------------------------------------------------------
# Pinocchio


def pin_derivatives(pm, q_pin, v, a):
    data = pm.createData()  # alive while its matrices are copied
    dq, dv, M = (np.array(x) for x in pin.computeRNEADerivatives(pm, data, q_pin, v, a))
    return dq, dv, np.triu(M) + np.triu(M, 1).T  # M: the upper triangle only


def pin_q(pm, names, q):
    """Pinocchio's q for our joint angles (continuous joints: cos, sin) and its v slots."""
    out, slots = pin.neutral(pm), []
    for k, name in enumerate(names):
        j = pm.joints[pm.getJointId(name)]
        if j.nq == 2:
            out[j.idx_q : j.idx_q + 2] = math.cos(q[k]), math.sin(q[k])
        else:
            out[j.idx_q] = q[k]
        slots.append(j.idx_v)
    return out, np.array(slots)


def check_urdf_against_pinocchio(model, pm, seed):
    assert pm.nv == model.n
    q, qd, qdd = rows(model.n, 5, seed, 2.0)
    d = rnea.id_derivatives(model, q, qd, qdd)
    for r in range(q.shape[0]):
        qp, s = pin_q(pm, model.joint_names, q[r])
        v, a = np.zeros(pm.nv), np.zeros(pm.nv)
        v[s], a[s] = qd[r], qdd[r]
        ref = pin_derivatives(pm, qp, v, a)
        for ours, theirs in zip(d, ref):
            assert rel(ours[r], theirs[np.ix_(s, s)]) < 1e-10


@needs_pinocchio
def test_ur5_matches_pinocchio():
    path = URDF_DIR / "ur5_robot.urdf"
    check_urdf_against_pinocchio(rnea.load_robot(str(path)), pin.buildModelFromUrdf(str(path)), 1)
    # The built-in UR5 is the same robot.
    model = rnea.load_robot("ur5")
    q, qd, qdd = rows(6, 3, 2)
    a = rnea.id_derivatives(model, q, qd, qdd)
    b = rnea.id_derivatives(rnea.load_robot(str(path)), q, qd, qdd)
    assert all(rel(x, y) < 1e-9 for x, y in zip(a, b))


@needs_pinocchio
def test_panda_matches_pinocchio():
    path = URDF_DIR / "panda.urdf"
    model = model_from_urdf_text(path.read_text(), str(path), lock=True)
    # Pinocchio's derivatives have no joint friction (the URDF's <dynamics damping>, which
    # rnea imports as viscous): the rigid-body parts are compared.
    assert model.viscous.any()
    assert not model.coulomb.any()
    model = dataclasses.replace(model, viscous=np.zeros(model.n))
    pm = pin.buildModelFromUrdf(str(path))
    lock = [pm.getJointId(n) for n in list(pm.names)[1:] if n not in model.joint_names]
    pm = pin.buildReducedModel(pm, lock, pin.neutral(pm))
    check_urdf_against_pinocchio(model, pm, 3)


@needs_pinocchio
@pytest.mark.parametrize(("seed", "n"), [(1, 1), (3, 4), (5, 7), (8, 12)])
def test_trees_match_pinocchio(seed, n):
    tree = random_tree(seed, n)
    model = tree.model()
    pm, _, order = tree.pinocchio()
    q, qd, qdd = rows(n, 4, seed)
    d = rnea.id_derivatives(model, q, qd, qdd)
    for r in range(4):
        ref = pin_derivatives(pm, q[r, order], qd[r, order], qdd[r, order])
        for ours, theirs in zip(d, ref):
            back = np.empty_like(theirs)
            back[np.ix_(order, order)] = theirs  # Pinocchio's joint k is our order[k]
            assert rel(ours[r], back) < TOL
            assert rel(ours[r], back) < 1e-11


@needs_pinocchio
@pytest.mark.parametrize(("seed", "n"), [(2, 3), (6, 8)])
def test_floating_trees_match_pinocchio(seed, n):
    tree = random_tree(seed, n)
    base = random_base(seed)
    model = rnea.from_dict(floating_tree_dict(tree, base))
    pm, order = floating_tree_pinocchio(tree, base)
    rng = np.random.default_rng(seed)
    N = 3
    pose, twist, dtwist = random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
    q, qd, qdd = rows(n, N, seed + 1)
    d = rnea.id_derivatives(model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist))
    assert d.dtau_dq.shape == (N, n + 6, n + 6)
    # Pinocchio's index of each of ours: base (w, v) -> its (v, w); joints by order.
    P = perm(n)
    P[6:] = 6 + np.argsort(order)
    for r in range(N):
        ref = pin_derivatives(
            pm,
            to_pin_q(pose[r], q[r, order]),
            to_pin_v(twist[r], qd[r, order]),
            to_pin_v(dtwist[r], qdd[r, order]),
        )
        for ours, theirs in zip(d, ref):
            assert rel(ours[r], theirs[np.ix_(P, P)]) < 1e-10


# ---------------------------------------------------------------------------------------
# Finite differences of rnea.inverse_dynamics


def central(f, x, h):
    """Columns d f / d x_j by central differences, f (rows,) -> (rows, m)."""
    cols = []
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.stack(cols, axis=-1)


def fixed_fd(model, q, qd, qdd, h=1e-6, **kw):
    def tau(a, b, c):
        return rnea.inverse_dynamics(model, a, b, c, **kw)

    return (
        central(lambda x: tau(x, qd, qdd), q, h),
        central(lambda x: tau(q, x, qdd), qd, h),
        central(lambda x: tau(q, qd, x), qdd, h),
    )


CASES = [("chain", 11, 1), ("chain", 12, 3), ("chain", 13, 7), ("tree", 4, 6), ("tree", 9, 10)]


def case_model(kind, seed, n):
    return random_chain(seed, n).model() if kind == "chain" else random_tree(seed, n).model()


@pytest.mark.parametrize(("kind", "seed", "n"), CASES)
def test_finite_differences_with_terms_tip_and_loads(kind, seed, n):
    model = with_terms(case_model(kind, seed, n), seed)
    rng = np.random.default_rng(seed)
    q, qd, qdd = rows(n, 3, seed + 5)
    for kw in (
        {},
        {"ftip": rng.normal(0, 5, 6)},
        {"fext": rng.normal(0, 5, (n, 6))},
        {
            "ftip": rng.normal(0, 5, 6),
            "fext": rng.normal(0, 5, (n, 6)),
            "gravity": rng.normal(0, 5, 3),
        },
    ):
        d = rnea.id_derivatives(model, q, qd, qdd, **kw)
        for r in range(3):
            ref = fixed_fd(model, q[r], qd[r], qdd[r], **kw)
            for ours, theirs in zip(d, ref):
                assert rel(ours[r], theirs) < TOL, (kw.keys(), r)


def test_friction_slope_on_the_diagonal():
    """The joint terms alone: armature on d/dqdd, viscous + coulomb / v_s sech^2 on d/dqd."""
    base = random_chain(21, 4).model()
    model = with_terms(base, 21)
    q, qd, qdd = rows(4, 5, 22)
    a = rnea.id_derivatives(model, q, qd, qdd)
    b = rnea.id_derivatives(base, q, qd, qdd)
    slope = (
        model.viscous
        + model.coulomb / model.coulomb_velocity / np.cosh(qd / model.coulomb_velocity) ** 2
    )
    assert np.allclose(a.dtau_dqd - b.dtau_dqd, slope[:, :, None] * np.eye(4), atol=1e-12)
    assert np.allclose(a.dtau_dqdd - b.dtau_dqdd, np.diag(model.armature), atol=1e-12)
    assert np.allclose(a.dtau_dq, b.dtau_dq, atol=1e-12)
    # far beyond the Coulomb velocity the slope is the viscous one, with no overflow
    big = rnea.id_derivatives(model, q, np.full_like(qd, 1e4), qdd)
    assert np.isfinite(big.dtau_dqd).all()


def test_rows_per_row_ftip_loads_threads_and_one_row():
    """67 rows (a lane block and a remainder), per-row tip wrenches and loads, any thread
    count: each row as its own call."""
    tree = random_tree(7, 9)
    model = with_terms(tree.model(), 7)
    n, N = model.n, 67
    rng = np.random.default_rng(8)
    q, qd, qdd = rows(n, N, 9)
    ftip, fext = rng.normal(0, 3, (N, 6)), rng.normal(0, 3, (N, n, 6))
    d1 = rnea.id_derivatives(model, q, qd, qdd, ftip, fext=fext, threads=1)
    d2 = rnea.id_derivatives(model, q, qd, qdd, ftip, fext=fext, threads=3)
    for a, b in zip(d1, d2):
        assert np.array_equal(a, b)
    for r in (0, 40, 66):
        one = rnea.id_derivatives(model, q[r], qd[r], qdd[r], ftip[r], fext=fext[r])
        assert isinstance(one, rnea.Derivatives)
        assert one.dtau_dq.shape == (n, n)
        for a, b in zip(one, d1):
            assert np.array_equal(a, b[r])
    ref = fixed_fd(model, q[66], qd[66], qdd[66], ftip=ftip[66], fext=fext[66])
    assert all(rel(a[66], b) < TOL for a, b in zip(d1, ref))
    empty = rnea.id_derivatives(model, q[:0], qd[:0], qdd[:0])
    assert empty.dtau_dq.shape == (0, n, n)


@pytest.mark.parametrize(("kind", "seed", "n"), CASES)
def test_dtau_dqdd_is_the_mass_matrix(kind, seed, n):
    model = with_terms(case_model(kind, seed, n), seed + 1)
    q, qd, qdd = rows(n, 70, seed)
    d = rnea.id_derivatives(model, q, qd, qdd, np.ones(6))
    assert np.allclose(d.dtau_dqdd, rnea.mass_matrix(model, q), rtol=0, atol=1e-12)


def pose_matrix(p):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([p[4], p[5], p[6], p[3]]).as_matrix()
    T[:3, 3] = p[:3]
    return T


def matrix_pose(T):
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return np.r_[T[:3, 3], w, x, y, z]


@pytest.mark.parametrize(("seed", "n"), [(3, 2), (5, 6)])
def test_floating_finite_differences(seed, n):
    """The base's columns: a body twist right-multiplying the pose (held twist), the body
    twist, its derivative; with a tip wrench and loads on the base and the links."""
    tree = random_tree(seed, n)
    model = rnea.from_dict(floating_tree_dict(tree, random_base(seed)))
    rng = np.random.default_rng(seed)
    q, qd, qdd = (x[0] for x in rows(n, 1, seed + 3))
    pose, tw, dtw = random_pose(rng, 1)[0], rng.normal(0, 1, 6), rng.normal(0, 1, 6)
    kw = {"ftip": rng.normal(0, 3, 6), "fext": rng.normal(0, 3, (n + 1, 6))}
    d = rnea.id_derivatives(model, q, qd, qdd, base=rnea.BaseState(pose, tw, dtw), **kw)

    def tau(q_, qd_, qdd_, pose_=pose, tw_=tw, dtw_=dtw):
        return rnea.inverse_dynamics(
            model, q_, qd_, qdd_, base=rnea.BaseState(pose_, tw_, dtw_), **kw
        )

    h = 1e-6
    turn = central(
        lambda xi: tau(q, qd, qdd, matrix_pose(pose_matrix(pose) @ expm(se3_matrix(xi)))),
        np.zeros(6),
        h,
    )
    ref_q = np.concatenate([turn, central(lambda x: tau(x, qd, qdd), q, h)], axis=1)
    ref_qd = np.concatenate(
        [
            central(lambda x: tau(q, qd, qdd, tw_=x), tw, h),
            central(lambda x: tau(q, x, qdd), qd, h),
        ],
        axis=1,
    )
    ref_qdd = np.concatenate(
        [
            central(lambda x: tau(q, qd, qdd, dtw_=x), dtw, h),
            central(lambda x: tau(q, qd, x), qdd, h),
        ],
        axis=1,
    )
    for ours, theirs in zip(d, (ref_q, ref_qd, ref_qdd)):
        assert ours.shape == (n + 6, n + 6)
        assert rel(ours, theirs) < TOL
    assert rel(d.dtau_dqdd, rnea.mass_matrix(model, q)) < 1e-12


def test_errors():
    model = rnea.load_robot("ur5")
    z = np.zeros(6)
    with pytest.raises(rnea.RneaError, match="qd must have shape"):
        rnea.id_derivatives(model, z, np.zeros(5), z)
    with pytest.raises(rnea.RneaError, match="fext"):
        rnea.id_derivatives(model, z, z, z, fext=np.zeros((5, 6)))
    with pytest.raises(rnea.RneaError, match="fixed base"):
        rnea.id_derivatives(model, z, z, z, base=rnea.BaseState())


# ---------------------------------------------------------------------------------------
# The command


def test_command_columns_time_and_values(tmp_path):
    model = rnea.load_robot("mr-3link")
    n = model.n
    q, qd, qdd = rows(n, 70, 4)
    t = np.arange(70) * 0.01
    names = [f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, n + 1)]
    src = write_csv(tmp_path / "traj.csv", ["t", *names], np.column_stack([t, q, qd, qdd]))
    out = tmp_path / "d.csv"
    res = CliRunner().invoke(cli, ["derivatives", "mr-3link", src, "-o", str(out)])
    assert res.exit_code == 0, res.output
    lines = out.read_text().splitlines()
    header = lines[0].split(",")
    assert header[:3] == ["t", "dtau1_dq1", "dtau1_dq2"]
    assert header[1:] == (
        [f"dtau{i}_dq{j}" for i in range(1, 4) for j in range(1, 4)]
        + [f"dtau{i}_dqd{j}" for i in range(1, 4) for j in range(1, 4)]
    )
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert table.shape == (70, 1 + 2 * n * n)
    d = rnea.id_derivatives(model, q, qd, qdd)
    assert np.array_equal(table[:, 0], t)
    assert np.allclose(table[:, 1 : 1 + n * n], d.dtau_dq.reshape(70, -1), rtol=1e-15, atol=0)
    assert np.allclose(table[:, 1 + n * n :], d.dtau_dqd.reshape(70, -1), rtol=1e-15, atol=0)


def test_command_tip_wrench_option_and_precision(tmp_path):
    model = rnea.load_robot("planar-2r")
    q, qd, qdd = rows(2, 4, 6)
    names = [f"{p}{i}" for p in ("q", "qd", "qdd") for i in (1, 2)]
    src = write_csv(tmp_path / "traj.csv", names, np.column_stack([q, qd, qdd]))
    out = tmp_path / "d.csv"
    res = CliRunner().invoke(
        cli,
        [
            "derivatives",
            "planar-2r",
            src,
            "-o",
            str(out),
            "--ftip",
            "0",
            "0",
            "1",
            "2",
            "3",
            "0",
            "--precision",
            "6",
        ],
    )
    assert res.exit_code == 0, res.output
    assert out.read_text().splitlines()[0].split(",")[0] == "dtau1_dq1"  # no time column
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    d = rnea.id_derivatives(model, q, qd, qdd, [0, 0, 1, 2, 3, 0])
    assert np.allclose(table[:, :4], d.dtau_dq.reshape(4, -1), rtol=1e-5, atol=1e-9)
    assert not np.allclose(d.dtau_dq, rnea.id_derivatives(model, q, qd, qdd).dtau_dq)


def test_command_bad_input_one_line_no_output(tmp_path):
    src = write_csv(
        tmp_path / "t.csv", ["q1", "q2", "qd1", "qd2", "qdd1", "qdd2"], [[0, 0, 0, 0, 0, 0]]
    )
    text = Path(src).read_text() + "0,abc,0,0,0,0\n"
    Path(src).write_text(text)
    out = tmp_path / "d.csv"
    res = CliRunner().invoke(cli, ["derivatives", "planar-2r", src, "-o", str(out)])
    assert res.exit_code == 1
    assert not out.exists()
    assert res.stderr.strip() == (
        f"rnea: error: {src}: line 3 (row 2), column q2: expected a number, got 'abc'"
    )
    missing = write_csv(tmp_path / "m.csv", ["q1", "q2", "qd1", "qd2"], [[0, 0, 0, 0]])
    res = CliRunner().invoke(cli, ["derivatives", "planar-2r", missing, "-o", str(out)])
    assert res.exit_code == 1
    assert not out.exists()
    assert res.stderr.count("\n") == 1
    assert "qdd1" in res.stderr
    assert "Traceback" not in res.stderr


def test_command_floating_base_and_loads(tmp_path):
    """A floating tree with a world-point load: the table equals the library (base first,
    (n+6)^2 columns per matrix); a load without point columns is refused in one line."""
    import yaml

    n, N = 3, 5
    d = floating_tree_dict(random_tree(2, n), random_base(2))
    robot = tmp_path / "floating.yaml"
    robot.write_text(yaml.safe_dump(d))
    model = rnea.load_robot(str(robot))
    rng = np.random.default_rng(3)
    pose, twist, dtwist = random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 1, (N, 6))
    q, qd, qdd = rows(n, N, 4)
    f, p = rng.normal(0, 5, (N, 3)), rng.uniform(-1, 1, (N, 3))
    cols = {
        **{f"base_{c}": pose[:, k] for k, c in enumerate(["x", "y", "z", "qw", "qx", "qy", "qz"])},
        **{f"base_{c}": twist[:, k] for k, c in enumerate(["wx", "wy", "wz", "vx", "vy", "vz"])},
        **{f"base_d{c}": dtwist[:, k] for k, c in enumerate(["wx", "wy", "wz", "vx", "vy", "vz"])},
        **{
            f"{x}{i + 1}": v[:, i]
            for x, v in (("q", q), ("qd", qd), ("qdd", qdd))
            for i in range(n)
        },
        **{f"w_f{c}": f[:, k] for k, c in enumerate("xyz")},
        **{f"w_p{c}": p[:, k] for k, c in enumerate("xyz")},
    }
    src = write_csv(tmp_path / "in.csv", list(cols), np.column_stack(list(cols.values())))
    out = tmp_path / "d.csv"
    link = model.link_names[1]
    res = CliRunner().invoke(
        cli, ["derivatives", str(robot), src, "-o", str(out), "--load", f"w={link}"]
    )
    assert res.exit_code == 0, res.output
    nv = n + 6
    header = out.read_text().splitlines()[0].split(",")
    assert len(header) == 2 * nv * nv
    assert header[0] == "dtau1_dq1"
    assert header[nv * nv - 1] == f"dtau{nv}_dq{nv}"
    assert header[-1] == f"dtau{nv}_dqd{nv}"
    fext = np.zeros((N, n + 1, 6))
    fext[:, 2] = np.c_[np.cross(p, f), f]
    ref = rnea.id_derivatives(
        model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist), fext=fext
    )
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert rel(table, np.c_[ref.dtau_dq.reshape(N, -1), ref.dtau_dqd.reshape(N, -1)]) < 1e-14
    plain = rnea.id_derivatives(model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist))
    assert rel(plain.dtau_dq, ref.dtau_dq) > 1e-6  # the load matters
    # the same load at the link's origin (no point columns): refused
    moving = write_csv(
        tmp_path / "m.csv",
        [c for c in cols if not c.startswith("w_p")],
        np.column_stack([v for c, v in cols.items() if not c.startswith("w_p")]),
    )
    res = CliRunner().invoke(
        cli, ["derivatives", str(robot), moving, "-o", str(out), "--load", f"w={link}"]
    )
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1
    assert "w_px, w_py, w_pz" in res.stderr
    assert "header" in res.stderr


def test_general_inertias_and_many_links():
    """Link frames off the centres of mass (the general 6x6 product) and a chain of 70 links
    (past the 62 links whose inertia form the kernel records): finite differences."""
    from rnea.model import lie

    ch = random_chain(31, 5)
    rng = np.random.default_rng(31)
    G = ch.G.copy()
    for i in range(5):
        T = np.eye(4)
        T[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        Ad = lie.adjoint(T)
        G[i] = Ad.T @ G[i] @ Ad
    off = rnea.Model(M=ch.M, A=ch.A, G=G, M_tip=ch.M_tip, gravity=ch.gravity, name="off")
    long = random_tree(32, 70, chain=True).model()
    for model in (off, long):
        q, qd, qdd = (x[0] for x in rows(model.n, 1, 33, 0.5))
        fext = rng.normal(0, 1, (model.n, 6))
        d = rnea.id_derivatives(model, q, qd, qdd, fext=fext)
        ref = fixed_fd(model, q, qd, qdd, fext=fext)
        assert all(rel(a, b) < TOL for a, b in zip(d, ref))


def test_every_instruction_set_gives_the_same_bits():
    from rnea.kernel import _core

    model = with_terms(random_tree(5, 8).model(), 5)
    q, qd, qdd = rows(8, 70, 6)
    fext = np.random.default_rng(7).normal(0, 2, (8, 6))
    first = _core.isa()
    try:
        outs = []
        for name in _core.isas():
            assert _core._use_isa(name)
            outs.append(rnea.id_derivatives(model, q, qd, qdd, fext=fext))
    finally:
        _core._use_isa(first)
    for other in outs[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(outs[0], other))


def test_command_blocks_of_a_chunk_with_tip_columns(tmp_path, monkeypatch):
    """A chunk computed in several blocks (a small block size) gives the library's rows, with
    per-row ftip_* columns and the time column in order."""
    import rnea.jobs.derivatives as job

    monkeypatch.setattr(job, "BLOCK_ENTRIES", 64 * 9)  # 64 rows of a 3-joint robot per block
    model = rnea.load_robot("mr-3link")
    N = 150
    q, qd, qdd = rows(3, N, 8)
    ftip = np.random.default_rng(9).normal(0, 2, (N, 6))
    t = np.arange(N) * 0.5
    names = [f"{p}{i}" for p in ("q", "qd", "qdd") for i in (1, 2, 3)] + [
        f"ftip_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")
    ]
    src = write_csv(tmp_path / "in.csv", ["time", *names], np.column_stack([t, q, qd, qdd, ftip]))
    out = tmp_path / "d.parquet"
    res = CliRunner().invoke(cli, ["derivatives", "mr-3link", src, "-o", str(out)])
    assert res.exit_code == 0, res.output
    import pyarrow.parquet as pq

    tab = pq.read_table(out)
    assert tab.column_names[0] == "time"
    assert tab.num_rows == N
    got = np.column_stack([tab.column(c).to_numpy() for c in tab.column_names])
    d = rnea.id_derivatives(model, q, qd, qdd, ftip)
    assert np.array_equal(got[:, 0], t)
    assert np.array_equal(got[:, 1:], np.c_[d.dtau_dq.reshape(N, -1), d.dtau_dqd.reshape(N, -1)])


def test_command_degrees_time_unit_and_every(tmp_path):
    """--degrees reads q, qd, qdd in degrees (the derivatives stay per rad); --every keeps
    every K-th row; --time-unit ms leaves the time column as it is in the input."""
    model = rnea.load_robot("planar-2r")
    N = 9
    q, qd, qdd = rows(2, N, 12)
    t = np.arange(N) * 10.0  # ms
    names = ["t"] + [f"{p}{i}" for p in ("q", "qd", "qdd") for i in (1, 2)]
    src = write_csv(
        tmp_path / "in.csv",
        names,
        np.column_stack([t, np.degrees(q), np.degrees(qd), np.degrees(qdd)]),
    )
    out = tmp_path / "d.csv"
    res = CliRunner().invoke(
        cli,
        [
            "derivatives",
            "planar-2r",
            src,
            "-o",
            str(out),
            "--degrees",
            "--time-unit",
            "ms",
            "--every",
            "3",
        ],
    )
    assert res.exit_code == 0, res.output
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    keep = np.arange(0, N, 3)
    d = rnea.id_derivatives(model, q[keep], qd[keep], qdd[keep])
    assert np.array_equal(table[:, 0], t[keep])
    assert rel(table[:, 1:], np.c_[d.dtau_dq.reshape(3, -1), d.dtau_dqd.reshape(3, -1)]) < 1e-13
