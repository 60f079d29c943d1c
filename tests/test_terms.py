"""M(q), c, g, J^T F_tip and forward dynamics: the Modern Robotics reference through the CLI,
the identity tau = M qdd + c + g + J^T F_tip on every built-in robot, the modern_robotics
package on random rows, and the command-line contracts (columns, errors)."""

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv, rnea_cli, write_csv

import rnea
from rnea.jobs.commands import mass_matrix_header
from rnea.kernel import terms as derived

DATA = Path(__file__).resolve().parent / "data"
REF = json.loads((DATA / "modern_robotics_examples.json").read_text())
FTIP = ("ftip_mx", "ftip_my", "ftip_mz", "ftip_fx", "ftip_fy", "ftip_fz")


def joint(prefix, n):
    return [f"{prefix}{i}" for i in range(1, n + 1)]


def random_rows(model, N, seed):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (N, model.n)),
        rng.normal(0, 2, (N, model.n)),
        rng.normal(0, 5, (N, model.n)),
        rng.normal(0, 3, (N, 6)),
    )


# ---------------------------------------------------------------------------------------
# The Modern Robotics reference, through the command line


@pytest.fixture
def mr_table(tmp_path):
    """One row of the reference inputs, with a time column and the tip wrench."""
    header = ["t", *joint("q", 3), *joint("qd", 3), *joint("tau", 3), *list(FTIP)]
    row = [0.25] + REF["q"] + REF["qd"] + REF["ForwardDynamics_tau"] + REF["Ftip"]
    return write_csv(tmp_path / "mr.csv", header, [row])


@pytest.mark.parametrize(
    ("command", "prefix", "key"),
    [
        ("gravity", "g", "GravityForces"),
        ("bias", "c", "VelQuadraticForces"),
        ("tip-forces", "tau", "EndEffectorForces"),
        ("forward", "qdd", "ForwardDynamics"),
    ],
)
def test_modern_robotics_vectors_through_cli(tmp_path, mr_table, command, prefix, key):
    out = tmp_path / "out.csv"
    rnea_cli(command, "mr-3link", mr_table, "-o", out)
    header, data = read_csv(out)
    assert header == ["t", *joint(prefix, 3)]
    assert data[0, 0] == 0.25
    err = np.abs(data[0, 1:] - REF[key]).max()
    print(f"{command}: max |rnea - Modern Robotics {key}| = {err:.3g}")
    assert err < 1e-8


def test_modern_robotics_mass_matrix_through_cli(tmp_path, mr_table):
    out = tmp_path / "M.csv"
    rnea_cli("mass-matrix", "mr-3link", mr_table, "-o", out)
    header, data = read_csv(out)
    assert header == ["t", "M11", "M12", "M13", "M21", "M22", "M23", "M31", "M32", "M33"]
    err = np.abs(data[0, 1:].reshape(3, 3) - np.array(REF["MassMatrix"])).max()
    print(f"mass-matrix: max |rnea - Modern Robotics MassMatrix| = {err:.3g}")
    assert err < 1e-8


def test_tip_forces_constant_wrench_option(tmp_path):
    path = write_csv(tmp_path / "q.csv", joint("q", 3), [REF["q"]])
    out = tmp_path / "out.csv"
    rnea_cli("tip-forces", "mr-3link", path, "--ftip", *REF["Ftip"], "-o", out)
    header, data = read_csv(out)
    assert header == joint("tau", 3)
    assert np.abs(data[0] - REF["EndEffectorForces"]).max() < 1e-8


def test_library_matches_reference_single_row():
    m = rnea.load_robot("mr-3link")
    q, qd = np.array(REF["q"]), np.array(REF["qd"])
    assert derived.mass_matrix(m, q).shape == (3, 3)
    np.testing.assert_allclose(rnea.mass_matrix(m, q), REF["MassMatrix"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        rnea.forward_dynamics(m, q, qd, REF["ForwardDynamics_tau"], REF["Ftip"]),
        REF["ForwardDynamics"],
        rtol=0,
        atol=1e-12,
    )


# ---------------------------------------------------------------------------------------
# The identity, on every built-in robot (new ones included as they appear)


@pytest.mark.parametrize("name", rnea.builtin_names())
def test_tau_is_M_qdd_plus_c_plus_g(name):
    model = rnea.load_robot(name)
    q, qd, qdd, ftip = random_rows(model, 24, seed=6)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    M = rnea.mass_matrix(model, q)
    rebuilt = (
        np.einsum("rij,rj->ri", M, qdd)
        + rnea.bias_torques(model, q, qd)
        + rnea.gravity_torques(model, q)
        + rnea.tip_torques(model, q, ftip)
        + rnea.friction_torques(model, qd)
    )
    err = np.abs(rebuilt - tau).max()
    print(
        f"{name}: max |M qdd + c + g + J^T F - tau| = {err:.3g} (|tau| up to "
        f"{np.abs(tau).max():.3g})"
    )
    assert err < 1e-10


@pytest.mark.parametrize("name", rnea.builtin_names())
def test_mass_matrix_symmetric_positive_definite(name):
    model = rnea.load_robot(name)
    q = random_rows(model, 24, seed=7)[0]
    M = rnea.mass_matrix(model, q)
    scale = np.abs(M).max(axis=(1, 2))[:, None, None]
    asym = (np.abs(M - M.transpose(0, 2, 1)) / scale).max()
    low = np.linalg.eigvalsh(0.5 * (M + M.transpose(0, 2, 1))).min(axis=1)
    print(f"{name}: relative asymmetry {asym:.3g}, smallest eigenvalue {low.min():.3g}")
    assert asym < 1e-12
    assert (low > 0).all()


@pytest.mark.parametrize("name", rnea.builtin_names())
def test_forward_inverts_inverse(name):
    model = rnea.load_robot(name)
    q, qd, qdd, ftip = random_rows(model, 24, seed=8)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    err = np.abs(rnea.forward_dynamics(model, q, qd, tau, ftip) - qdd).max()
    print(f"{name}: max |forward(inverse(qdd)) - qdd| = {err:.3g}")
    assert err < 1e-9


def test_compiled_equals_interpreted():
    model = rnea.load_robot("ur5")
    q, qd, qdd, ftip = random_rows(model, 300, seed=9)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    M, a = (
        [rnea.mass_matrix(model, q, compiled=c) for c in (False, True)],
        [rnea.forward_dynamics(model, q, qd, tau, ftip, compiled=c) for c in (False, True)],
    )
    assert np.abs(M[1] - M[0]).max() < 1e-12
    assert np.abs(a[1] - a[0]).max() < 1e-9
    assert np.abs(a[1] - qdd).max() < 1e-9


def test_gravity_option_and_shapes():
    model = rnea.load_robot("planar-2r")
    q = np.array([0.3, -0.4])
    assert rnea.gravity_torques(model, q).shape == (2,)
    assert np.abs(rnea.gravity_torques(model, q, gravity=False)).max() == 0
    # Closed form of the seed (tests/test_core.py has the full one): m g L cos terms.
    L1, L2, m1, m2, g = 1.0, 0.8, 2.0, 1.5, 9.81
    expected = [
        (m1 + m2) * g * L1 * np.cos(q[0]) + m2 * g * L2 * np.cos(q.sum()),
        m2 * g * L2 * np.cos(q.sum()),
    ]
    np.testing.assert_allclose(rnea.gravity_torques(model, q), expected, rtol=1e-14)
    c2 = np.cos(q[1])
    M = [
        [m1 * L1**2 + m2 * (L1**2 + 2 * L1 * L2 * c2 + L2**2), m2 * (L1 * L2 * c2 + L2**2)],
        [m2 * (L1 * L2 * c2 + L2**2), m2 * L2**2],
    ]
    np.testing.assert_allclose(rnea.mass_matrix(model, q), M, rtol=1e-14)


# ---------------------------------------------------------------------------------------
# Against the modern_robotics package on random rows (an independent implementation)


def test_against_modern_robotics_package_random_rows():
    mr = pytest.importorskip("modern_robotics")
    model = rnea.load_robot("mr-3link")
    # modern_robotics takes M_{i-1,i} = M_{i-1}^-1 M_i for i = 1..n+1, M_0 = I.
    poses = [np.eye(4)] + [np.array(link["M"]) for link in REF["links"]] + [np.array(REF["tip_M"])]
    Mlist = [np.linalg.inv(poses[i - 1]) @ poses[i] for i in range(1, 5)]
    Glist = [np.array(link["G"]) for link in REF["links"]]
    Slist = np.array([link["S"] for link in REF["links"]]).T
    g = np.array(REF["gravity"])
    q, qd, _, ftip = random_rows(model, 5, seed=10)
    tau = np.random.default_rng(11).normal(0, 5, (5, 3))
    M = rnea.mass_matrix(model, q)
    c = rnea.bias_torques(model, q, qd)
    gr = rnea.gravity_torques(model, q)
    jt = rnea.tip_torques(model, q, ftip)
    a = rnea.forward_dynamics(model, q, qd, tau, ftip)
    worst = 0.0
    for r in range(5):
        for ours, theirs in (
            (M[r], mr.MassMatrix(q[r], Mlist, Glist, Slist)),
            (c[r], mr.VelQuadraticForces(q[r], qd[r], Mlist, Glist, Slist)),
            (gr[r], mr.GravityForces(q[r], g, Mlist, Glist, Slist)),
            (jt[r], mr.EndEffectorForces(q[r], ftip[r], Mlist, Glist, Slist)),
            (a[r], mr.ForwardDynamics(q[r], qd[r], tau[r], g, ftip[r], Mlist, Glist, Slist)),
        ):
            worst = max(worst, float(np.abs(ours - theirs).max()))
    print(f"max |rnea - modern_robotics| over 5 random rows, 5 functions: {worst:.3g}")
    assert worst < 1e-9


# ---------------------------------------------------------------------------------------
# Command-line contracts


def test_cli_batch_matches_library_and_passes_time(tmp_path):
    model = rnea.load_robot("ur5")
    q, qd, _, ftip = random_rows(model, 40, seed=12)
    tau = np.random.default_rng(13).normal(0, 20, (40, 6))
    t = np.arange(40) * 0.5
    path = write_csv(
        tmp_path / "in.csv",
        ["time", *joint("q", 6), *joint("qd", 6), *joint("tau", 6), *list(FTIP)],
        np.column_stack([t, q, qd, tau, ftip]),
    )
    expect = {
        "mass-matrix": rnea.mass_matrix(model, q).reshape(40, 36),
        "gravity": rnea.gravity_torques(model, q),
        "bias": rnea.bias_torques(model, q, qd),
        "tip-forces": rnea.tip_torques(model, q, ftip),
        "forward": rnea.forward_dynamics(model, q, qd, tau, ftip),
    }
    for command, values in expect.items():
        out = tmp_path / f"{command}.csv"
        rnea_cli(command, "ur5", path, "-o", out)
        header, data = read_csv(out)
        assert header[0] == "time"
        assert (data[:, 0] == t).all()
        np.testing.assert_array_equal(data[:, 1:], values)  # shortest round-trip: exact


def test_cli_column_mapping_and_no_time(tmp_path):
    path = write_csv(
        tmp_path / "in.csv",
        ["a1", "a2", "a3", "v1", "v2", "v3", "u1", "u2", "u3"],
        [REF["q"] + REF["qd"] + REF["ForwardDynamics_tau"]],
    )
    out = tmp_path / "out.csv"
    rnea_cli(
        "forward",
        "mr-3link",
        path,
        "-c",
        "q=a{i},qd=v{i},tau=u{i}",
        "--ftip",
        *REF["Ftip"],
        "-o",
        out,
    )
    header, data = read_csv(out)
    assert header == joint("qdd", 3)
    assert np.abs(data[0] - REF["ForwardDynamics"]).max() < 1e-8


def test_mass_matrix_header_past_nine_joints():
    assert mass_matrix_header(2) == ["M11", "M12", "M21", "M22"]
    h = mass_matrix_header(10)
    assert h[:2] == ["M1_1", "M1_2"]
    assert h[-1] == "M10_10"
    assert len(set(h)) == 100


def test_cli_errors(fails, workdir):
    write_csv("q.csv", joint("q", 3), [REF["q"]])
    fails(
        ["tip-forces", "mr-3link", "q.csv", "-o", "OUT"],
        "q.csv",
        "header",
        "no tip wrench",
        "--ftip",
    )
    fails(["bias", "mr-3link", "q.csv", "-o", "OUT"], "q.csv", "header", "qd1")
    fails(["forward", "mr-3link", "q.csv", "-o", "OUT"], "q.csv", "tau1")


def massless_tip_model():
    """mr-3link with nothing on link 3: M is singular, forward dynamics ill-posed."""
    d = rnea.load_robot("mr-3link").to_dict()
    d["links"][2]["G"] = np.zeros((6, 6)).tolist()
    return d


def test_not_positive_definite(fails, workdir):
    import yaml

    d = massless_tip_model()
    model = rnea.from_dict(d)
    with pytest.raises(
        rnea.RneaError, match=r"row 0.*not positive definite|not positive definite at row 0"
    ):
        rnea.forward_dynamics(model, [0.1, 0.2, 0.3], np.zeros(3), np.zeros(3))
    Path("massless.yaml").write_text(yaml.safe_dump(d))
    write_csv(
        "in.csv", joint("q", 3) + joint("qd", 3) + joint("tau", 3), [np.zeros(9), np.full(9, 0.1)]
    )
    fails(
        ["forward", "massless.yaml", "in.csv", "-o", "OUT"],
        "in.csv",
        "line 2 (row 1)",
        "not positive definite",
    )
    # Armature makes the same chain well posed.
    d["links"][2]["armature"] = 0.01
    qdd = rnea.forward_dynamics(rnea.from_dict(d), [0.1, 0.2, 0.3], np.zeros(3), np.zeros(3))
    assert np.isfinite(qdd).all()
