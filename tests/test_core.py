"""The core recursion against independent references.

- planar-2r: the closed form of the seed (re-derived by hand, see README);
- mr-3link: the Modern Robotics library's InverseDynamics docstring values;
- ur5: the `modern_robotics` package's InverseDynamics on random rows;
- the dumped quantities against the recursion's equations, evaluated with numpy and scipy.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

import rnea
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from conftest import planar_2r_closed_form

DATA = Path(__file__).parent / "data"


def closed_form_2r(q, qd, qdd, L1, L2, m1, m2, g):
    """tau (N, 2) of the planar 2R arm with point masses (seed, NOTES.md), gravity g along -y."""
    return np.column_stack(planar_2r_closed_form(q.T, qd.T, qdd.T, L1, L2, m1, m2, g))


def random_rows(n, N, seed, scale=(np.pi, 3.0, 10.0)):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-s, s, (N, n)) for s in scale)


@pytest.mark.parametrize("compiled", [False, True])
def test_planar_2r_closed_form(compiled):
    model = rnea.load_robot("planar-2r")
    q, qd, qdd = random_rows(2, 1000, seed=1)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, compiled=compiled)
    ref = closed_form_2r(q, qd, qdd, L1=1.0, L2=0.8, m1=2.0, m2=1.5, g=9.81)
    assert tau.dtype == np.float64
    assert tau.shape == (1000, 2)
    assert np.abs(tau - ref).max() < 1e-10


def test_planar_2r_parameters_match_closed_form_constants():
    """The built-in planar-2r is the seed's model: M_i, A_i, G_i of NOTES.md."""
    m = rnea.load_robot("planar-2r")
    L1, L2, m1, m2 = 1.0, 0.8, 2.0, 1.5
    np.testing.assert_array_equal(m.A, [[0, 0, 1, 0, L1, 0], [0, 0, 1, 0, L2, 0]])
    np.testing.assert_array_equal(m.M[1][:3, 3], [L1 + L2, 0, 0])
    np.testing.assert_array_equal(np.diag(m.G[1]), [0, 0, 0, m2, m2, m2])
    np.testing.assert_array_equal(np.diag(m.G[0]), [0, 0, 0, m1, m1, m1])
    np.testing.assert_array_equal(m.gravity, [0, -9.81, 0])


def mr_reference():
    return json.loads((DATA / "modern_robotics_examples.json").read_text())


def test_mr_3link_inverse_dynamics_reference():
    ref = mr_reference()
    model = rnea.load_robot("mr-3link")
    tau = rnea.inverse_dynamics(model, ref["q"], ref["qd"], ref["qdd"], ref["Ftip"])
    assert tau.shape == (3,)
    assert np.abs(tau - ref["InverseDynamics"]).max() < 1e-8
    # The YAML gives S; A = Ad_{M^-1} S must match the reference's A, non-unit S1 kept as is.
    np.testing.assert_allclose(model.A, [l["A"] for l in ref["links"]], atol=1e-12)
    assert np.linalg.norm(model.A[0, :3]) == pytest.approx(np.sqrt(2))


def mr_lists(model):
    """The model in the `modern_robotics` package's form (Mlist, Glist, Slist)."""
    Mlist = [*list(model.M_im1_i), lie.inv_se3(model.M[-1]) @ model.M_tip]
    Slist = np.column_stack([lie.adjoint(model.M[i]) @ model.A[i] for i in range(model.n)])
    return Mlist, list(model.G), Slist


@pytest.mark.parametrize("robot", ["ur5", "mr-3link"])
def test_against_modern_robotics_package(robot):
    mr = pytest.importorskip("modern_robotics")
    model = rnea.load_robot(robot)
    q, qd, qdd = random_rows(model.n, 1000, seed=2)
    rng = np.random.default_rng(3)
    ftip = rng.uniform(-5, 5, (1000, 6))
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    Mlist, Glist, Slist = mr_lists(model)
    ref = np.array(
        [
            mr.InverseDynamics(q[r], qd[r], qdd[r], model.gravity, ftip[r], Mlist, Glist, Slist)
            for r in range(1000)
        ]
    )
    scale = np.abs(ref).max()
    assert np.abs(tau - ref).max() < 1e-9 * max(1.0, scale)


def test_single_row_and_batch_shapes_and_dtype():
    model = rnea.load_robot("mr-3link")
    q, qd, qdd = (np.array([[1, 2, 3]]),) * 3  # integers in: float torques out
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    assert tau.dtype == np.float64
    assert tau.shape == (1, 3)
    tau1 = rnea.inverse_dynamics(model, [1, 2, 3], [1, 2, 3], [1, 2, 3])
    assert tau1.shape == (3,)
    np.testing.assert_array_equal(tau1, tau[0])
    with pytest.raises(rnea.RneaError, match=r"shape \(N, 3\)"):
        rnea.inverse_dynamics(model, np.zeros((4, 2)), np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(rnea.RneaError, match="rows"):
        rnea.inverse_dynamics(model, np.zeros((4, 3)), np.zeros((3, 3)), np.zeros((4, 3)))


def test_model_is_immutable():
    model = rnea.load_robot("mr-3link")
    with pytest.raises(ValueError, match="read-only"):
        model.M[0, 0, 0] = 2.0
    with pytest.raises(AttributeError):
        model.gravity = np.zeros(3)


@pytest.mark.parametrize("compiled", [False, True])
def test_dumps_follow_the_recursion(compiled):
    """Each dumped quantity satisfies its equation, evaluated independently with numpy."""
    ref = mr_reference()
    model = rnea.load_robot("mr-3link")
    q, qd, qdd = random_rows(model.n, 300, seed=4)
    ftip = np.asarray(ref["Ftip"])
    r = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=compiled)
    np.testing.assert_array_equal(
        r.tau, rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=compiled)
    )

    def hat(A):
        X = np.zeros((4, 4))
        X[:3, :3] = lie.skew(A[:3])
        X[:3, 3] = A[3:]
        return X

    for row in (0, 17, 299):
        V_prev, Vd_prev = np.zeros(6), model.vdot0
        for i in range(model.n):
            A = model.A[i]
            T = expm(-hat(A) * q[row, i]) @ lie.inv_se3(model.M_im1_i[i])
            np.testing.assert_allclose(r.T[row, i], T, atol=1e-12)
            Ad = lie.adjoint(T)
            V = Ad @ V_prev + A * qd[row, i]
            Vd = Ad @ Vd_prev + lie.ad(V) @ A * qd[row, i] + A * qdd[row, i]
            np.testing.assert_allclose(r.V[row, i], V, atol=1e-12)
            np.testing.assert_allclose(r.Vdot[row, i], Vd, atol=1e-10)
            V_prev, Vd_prev = V, Vd
        F_next, T_next = ftip, model.T_tip_n
        for i in reversed(range(model.n)):
            G, V = model.G[i], r.V[row, i]
            F = lie.adjoint(T_next).T @ F_next + G @ r.Vdot[row, i] - lie.ad(V).T @ (G @ V)
            np.testing.assert_allclose(r.F[row, i], F, atol=1e-10)
            assert r.tau[row, i] == pytest.approx(F @ model.A[i], abs=1e-10)
            F_next, T_next = r.F[row, i], r.T[row, i]
    # V_1 = A_1 qd_1 (the base is at rest)
    np.testing.assert_allclose(r.V[:, 0], qd[:, :1] * model.A[0], atol=1e-14)


def test_compiled_equals_interpreted():
    model = rnea.load_robot("ur5")
    q, qd, qdd = random_rows(model.n, 500, seed=5)
    a = rnea.newton_euler(model, q, qd, qdd, np.ones(6), compiled=False)
    b = rnea.newton_euler(model, q, qd, qdd, np.ones(6), compiled=True)
    for x, y in zip((a.tau, a.T, a.V, a.Vdot, a.F), (b.tau, b.T, b.V, b.Vdot, b.F)):
        assert np.abs(x - y).max() <= 1e-12 * max(1.0, np.abs(x).max())


def test_gravity_and_tip_wrench_arguments():
    model = rnea.load_robot("planar-2r")
    q, qd, qdd = random_rows(2, 20, seed=6)
    no_g = rnea.inverse_dynamics(model, q, qd, qdd, gravity=False)
    ref = closed_form_2r(q, qd, qdd, 1.0, 0.8, 2.0, 1.5, g=0.0)
    assert np.abs(no_g - ref).max() < 1e-12
    other = rnea.inverse_dynamics(model, q, qd, qdd, gravity=[0, -3.0, 0])
    assert np.abs(other - closed_form_2r(q, qd, qdd, 1.0, 0.8, 2.0, 1.5, g=3.0)).max() < 1e-12
    # A pure force pushing the tip along {3}'s +y needs tau = J^T F: (L1 c2 + L2, L2) * f.
    f = 2.5
    tau = rnea.inverse_dynamics(
        model, q, np.zeros_like(q), np.zeros_like(q), [0, 0, 0, 0, f, 0], gravity=False
    )
    expect = np.column_stack([(1.0 * np.cos(q[:, 1]) + 0.8) * f, np.full(20, 0.8 * f)])
    assert np.abs(tau - expect).max() < 1e-12


def test_the_cores_joint_terms_take_the_symmetric_and_the_asymmetric_form():
    """The compiled core's ``coulomb`` argument: (n,) the same both ways, or (3, n) the rows
    coulomb_pos, coulomb_neg, offset; equal magnitudes and a zero offset give the same
    bits as the (n,) form, and another shape is refused."""
    from rnea.kernel import core

    model = rnea.load_robot("ur5")
    n = model.n
    rng = np.random.default_rng(40)
    q, qd, tau = random_rows(n, 9, seed=41)
    arm, vis, c, vs = (
        rng.uniform(0, 0.3, n),
        rng.uniform(0, 1, n),
        rng.uniform(0, 2, n),
        rng.uniform(0.05, 0.5, n),
    )
    ftip, vdot0 = np.zeros((1, 6)), model.vdot0

    def fd(coulomb):
        qdd, ok = np.empty((9, n)), np.ones(9, dtype=np.uint8)
        core.forward_dynamics(
            model.kernel_constants,
            q,
            qd,
            tau,
            vdot0,
            ftip,
            None,
            arm,
            vis,
            np.ascontiguousarray(coulomb),
            vs,
            qdd,
            ok,
            1,
        )
        assert ok.all()
        return qdd

    same = fd(c)
    assert np.array_equal(fd(np.stack([c, c, np.zeros(n)])), same)
    # An offset is a torque taken off tau; asymmetric magnitudes pick their side of qd = 0.
    off = rng.normal(0, 1, n)
    assert (
        np.abs(
            fd(np.stack([c, c, off]))
            - rnea.forward_dynamics(
                rnea.Model(
                    M=model.M,
                    A=model.A,
                    G=model.G,
                    M_tip=model.M_tip,
                    gravity=model.gravity,
                    armature=arm,
                    viscous=vis,
                    coulomb=c,
                    coulomb_velocity=vs,
                ),
                q,
                qd,
                tau - off,
            )
        ).max()
        < 1e-9
    )
    neg = rng.uniform(0, 2, n)
    sign = np.where(qd >= 0, c, neg)
    expected = rnea.forward_dynamics(
        rnea.Model(
            M=model.M, A=model.A, G=model.G, M_tip=model.M_tip, gravity=model.gravity, armature=arm
        ),
        q,
        qd,
        tau - vis * qd - sign * np.tanh(qd / vs),
    )
    assert np.abs(fd(np.stack([c, neg, np.zeros(n)])) - expected).max() < 1e-9
    with pytest.raises(ValueError, match="coulomb"):
        fd(np.stack([c, c]))


def test_one_thread_setting():
    """set_threads is the one setting: the kernel's default count and the CSV codec's
    share (half of it) both follow it; a pool worker's setting is the same one."""
    from rnea import threads
    from rnea.kernel import core, dynamics

    try:
        assert dynamics.set_threads(1) == 1 == threads.get()
        assert dynamics.worker_count(None) == 1
        assert core.threads() == threads.codec_threads() == 1
        threads.set(4)
        assert dynamics.worker_count(None) == min(4, threads.cores())
        assert core.threads() == 2
        assert dynamics.worker_count(3) == min(3, threads.cores())
        for bad in (0, 1.5, "2", True, np.bool_(True), 2.0):
            with pytest.raises(rnea.RneaError, match="threads must be a whole number"):
                threads.set(bad)
    finally:
        threads.set(None)
    assert threads.get() is None
    assert core.threads() == max(1, threads.cores() // 2)
    assert dynamics.worker_count(None) == threads.cores()


def _stub_methods(cls_name: str) -> dict[str, list[str]]:
    import ast

    import rnea.kernel

    stub = Path(rnea.kernel.__file__).parent / "_core.pyi"
    tree = ast.parse(stub.read_text(encoding="utf-8"))
    (cls,) = [c for c in tree.body if isinstance(c, ast.ClassDef) and c.name == cls_name]
    return {
        f.name: [a.arg for a in f.args.args]
        for f in cls.body
        if isinstance(f, ast.FunctionDef) and not f.decorator_list
    }


def test_one_core_model_per_robot_with_one_entry_point_per_algorithm():
    """The binding is a Model object made once per rnea Model (its constants checked
    then), with one method per algorithm for either base; the stub names them as bound."""
    import re

    from rnea.kernel import _core, core

    model = rnea.load_robot("ur5")
    assert core.model(model) is core.model(model)
    assert core.model(rnea.load_robot("ur5")) is not core.model(model)
    cm = core.model(model)
    assert (cm.n, cm.nv, cm.floating) == (6, 6, False)
    methods = {
        name: re.findall(r"[(,]\s*(\w+):", getattr(_core.Model, name).__nb_signature__[0][0])
        for name in ("__init__", *(m for m in _stub_methods("Model") if m != "__init__"))
    }
    assert set(methods) - {"__init__"} == {
        "newton_euler",
        "newton_euler_columns",
        "mass_matrix",
        "mass_matrix_columns",
        "forward_dynamics",
        "forward_dynamics_columns",
        "simulate",
        "id_derivatives",
        "regressor",
        "kinematics",
        "contacts",
    }
    assert {k: ["self", *v] for k, v in methods.items()} == _stub_methods("Model")
    assert not any(n.startswith("floating_") for n in dir(_core))
    with pytest.raises(ValueError, match="tip must be a link"):
        _core.Model(*model.kernel_constants[:6], 6)
    with pytest.raises(ValueError, match="fixed base takes no pose"):
        cm.forward_dynamics(
            *(np.zeros((1, 6)),) * 3,
            model.vdot0,
            np.zeros((1, 6)),
            None,
            *model.joint_terms,
            np.empty((1, 6)),
            np.ones(1, np.uint8),
            1,
            g=np.zeros(3),
        )


def _every_algorithm(model, q, qd, qdd, base):
    ne = rnea.newton_euler(model, q, qd, qdd, base=base, threads=2)
    return [
        ne.tau,
        ne.F,
        rnea.mass_matrix(model, q, threads=2),
        rnea.forward_dynamics(model, q, qd, ne.tau, base=base, threads=2),
        *rnea.id_derivatives(model, q, qd, qdd, base=base, threads=2),
    ]


@pytest.mark.parametrize("floating", [False, True])
def test_kept_workspaces_give_the_bits_of_fresh_ones(floating):
    """A core model's per-thread workspaces are reused across calls: every algorithm gives,
    after other calls (with loads, on other row counts and thread counts), the bits it
    gave on a core model made for it."""
    from floating_models import floating_tree_dict, random_base, random_pose
    from tree_models import random_tree

    from rnea.kernel import core

    rng = np.random.default_rng(77)
    if floating:
        model = rnea.from_dict(floating_tree_dict(random_tree(5, 5), random_base(5)))
    else:
        model = rnea.load_robot("panda")
    n, N = model.n, 2 * core.LANES + 5
    q, qd, qdd = (rng.uniform(-2, 2, (N, n)) for _ in range(3))
    fext = rng.normal(size=(N, n + (1 if floating else 0), 6))
    pose, twist = random_pose(rng, N), rng.normal(size=(N, 6))
    bases = {
        k: rnea.BaseState(pose[:k], twist[:k], 0.5 * twist[:k]) if floating else None
        for k in (3, 9, N)
    }
    core._models.pop(model, None)
    fresh = _every_algorithm(model, q, qd, qdd, bases[N])
    for k, th in ((3, 1), (9, 2)):
        b = bases[k]
        rnea.newton_euler(model, 2 * q[:k], qd[:k], qdd[:k], fext=fext[:k], base=b)
        rnea.id_derivatives(model, q[:k], qd[:k], qdd[:k], fext=fext[:k], base=b)
        tau = rnea.inverse_dynamics(model, q[:k], qd[:k], qdd[:k], base=b)
        rnea.forward_dynamics(model, q[:k], qd[:k], tau, fext=fext[:k], base=b, threads=th)
    again = _every_algorithm(model, q, qd, qdd, bases[N])
    for x, y in zip(fresh, again, strict=True):
        assert np.array_equal(x, y, equal_nan=True)
