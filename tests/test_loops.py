"""Closed loops: parsing, and inverse dynamics of closed mechanisms against independent
references (the four-bar's closed form, Pinocchio's dynamics and frame Jacobians, MuJoCo's
dynamics and equality constraints)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import robot_error, run, table_columns, write_csv
from loop_models import FourBar, Gripper, random_mechanism

import rnea
from rnea.kernel.loops import closed_loop_torques


def _crank_motion(N=40, seed=0):
    rng = np.random.default_rng(seed)
    theta = FourBar.theta0 + np.linspace(0.0, 2 * np.pi, N)  # a full turn of the crank
    return theta, rng.uniform(-3, 3, N), rng.uniform(-10, 10, N)


@pytest.mark.parametrize("variant", ["tree", "hinge", "weld"])
def test_four_bar_matches_its_closed_form(variant):
    fb = FourBar()
    d = fb.tree() if variant == "tree" else fb.chain(variant)
    model = rnea.from_dict(d)
    theta, w1, a1 = _crank_motion()
    q = (theta - fb.theta0)[:, None]
    r = closed_loop_torques(model, q, w1[:, None], a1[:, None])
    tau, F = fb.torque_and_pin_force(theta, w1, a1)
    assert not r.singular.any()
    assert r.residual.max() < 1e-12
    np.testing.assert_allclose(r.tau[:, 0], tau, rtol=0, atol=1e-9 * np.abs(tau).max())
    (_, p2, p3), (_, w2, w3), (_, a2, a3) = fb.motion(theta, w1, a1)
    t0, p20, p30 = fb.home()
    if variant == "tree":
        np.testing.assert_allclose(r.q[:, 1], np.unwrap(p2 - theta) - (p20 - t0), atol=1e-10)
        np.testing.assert_allclose(r.q[:, 2], np.unwrap(p3) - p30, atol=1e-10)
        np.testing.assert_allclose(r.qd[:, 1:], np.c_[w2 - w1, w3], atol=1e-9)
        np.testing.assert_allclose(r.qdd[:, 1:], np.c_[a2 - a1, a3], atol=1e-8)
        # the coupler's force on the rocker, in {0}: the loop's wrench on b in a's axes
        # (a the coupler's end: rotated by the coupler's angle)
        c, s = np.cos(p2), np.sin(p2)
        f = r.wrenches[:, 0, 3:]
        world = np.c_[c * f[:, 0] - s * f[:, 1], s * f[:, 0] + c * f[:, 1]]
        np.testing.assert_allclose(world, F, rtol=0, atol=1e-9 * np.abs(F).max())
        # a planar loop closed by a 3D point: the out-of-plane force is redundant, 0
        np.testing.assert_allclose(r.wrenches[:, 0, 5], 0.0, atol=1e-9)
        assert not r.wrenches[:, 0, :3].any()  # a point constraint carries no moment
    else:
        np.testing.assert_allclose(r.qd[:, 1], w2 - w1, atol=1e-9)
        np.testing.assert_allclose(r.qd[:, 2], w3 - w2, atol=1e-9)


def test_loops_round_trip_through_to_dict():
    d = FourBar().chain("hinge")
    d["loops"][0]["axis_b"] = [0, 0, 2]
    d["actuated"] = ["elbow"]
    model = rnea.from_dict(d)
    again = rnea.from_dict(model.to_dict())
    assert (
        again.to_dict()["loops"]
        == model.to_dict()["loops"]
        == [{"name": "c", "type": "hinge", "a": "ground", "b": "rocker_end", "axis": [0, 0, 1.0]}]
    )  # axis_b the same direction: not written
    assert list(again.loops.independent) == [0]
    assert list(again.loops.actuated) == [1]
    assert list(again.loops.dependent) == [1, 2]
    assert again.loops.column_names() == [
        f"loop_c_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")
    ]


def _branch(d):
    d["links"].append(dict(d["links"][1], name="hand", joint="wrist", parent="crank"))


def _with(change):
    d = FourBar().tree()
    change(d)
    return d


@pytest.mark.parametrize(
    ("change", "fragments"),
    [
        (
            lambda d: d["loops"][0].update(type="slider"),
            ["loops[0].type", "unknown loop type 'slider'", "point, hinge, weld"],
        ),
        (
            lambda d: d["loops"][0].update(b="rocker_edn"),
            ["loops[0].b", "unknown frame or link 'rocker_edn'", "did you mean 'rocker_end'"],
        ),
        (lambda d: d["loops"][0].update(b="coupler"), ["loops[0]", "both fixed to link 'coupler'"]),
        (lambda d: d["loops"][0].update(type="hinge"), ["loops[0]", "a hinge needs its axis"]),
        (
            lambda d: d["loops"][0].update(axis=[0, 0, 1]),
            ["loops[0]", "a point constraint takes no axis"],
        ),
        (
            lambda d: d["loops"][0].update(type="hinge", axis=[0, 0, 0]),
            ["loops[0].axis", "the axis is zero"],
        ),
        (lambda d: d["loops"][0].update(pivot=1), ["loops[0]", "unknown key 'pivot'"]),
        (
            lambda d: d["loops"].append(dict(d["loops"][0])),
            ["loops[1].name", "duplicate loop name 'pin'"],
        ),
        (lambda d: d.update(loops={}), ["loops", "expected a non-empty list"]),
        (lambda d: d.pop("independent"), ["needs 'independent'"]),
        (lambda d: d.update(independent=["crank", "crank"]), ["independent[1]", "listed twice"]),
        (
            lambda d: d.update(independent=["cranck"]),
            ["independent[0]", "unknown joint 'cranck'", "did you mean 'crank'"],
        ),
        (lambda d: d.update(actuated=["nope"]), ["actuated[0]", "unknown joint 'nope'"]),
        (lambda d: d.pop("loops"), ["independent", "is for a robot with 'loops'"]),
        (_branch, ["independent", "joint 'wrist' is in no loop, so nothing fixes it"]),
        (
            lambda d: d["links"][2].update(mimic={"joint": "crank"}),
            ["closed loops on a robot with mimic or ball joints are not supported"],
        ),
        (
            lambda d: d.update(base="floating", base_link={"mass": 1.0, "inertia": [1, 1, 1]}),
            ["closed loops on a robot with a floating base"],
        ),
    ],
)
def test_bad_loops_are_one_line_errors(change, fragments):
    text = robot_error(_with(change))
    for fragment in fragments:
        assert fragment in text, text


def test_too_few_equations_is_an_error():
    d = FourBar().chain("hinge")
    d["loops"][0] = {"type": "point", "a": "ground", "b": "rocker_end"}
    for k in (1, 2):  # two more joints between the rocker and its end
        d["links"].append(dict(d["links"][2], name=f"extra{k}", joint=f"extra{k}"))
    d["frames"][1]["link"] = "extra2"
    text = robot_error(d)
    assert "the loops give 3 equations for 4 dependent joints (elbow, knee, extra1, extra2)" in text
    d["independent"] = ["crank", "extra1"]
    assert rnea.from_dict(d).loops.dependent.tolist() == [1, 2, 4]


def test_a_mechanism_past_its_reach_is_flagged_singular():
    # A four-bar whose coupler and rocker straighten (|AC| = l2 + l3) as the crank turns:
    # there K_d loses rank, and past it the loop cannot close.
    class Stretched(FourBar):
        l1, l2, l3, d = 0.6, 0.5, 0.6, 1.0
        theta0 = 1.2

    fb = Stretched()
    model = rnea.from_dict(fb.tree())
    # |A - C| = l2 + l3 at the crank angle th*
    reach = fb.l2 + fb.l3
    th_star = np.arccos((fb.l1**2 + fb.d**2 - reach**2) / (2 * fb.l1 * fb.d))
    theta = np.r_[
        np.linspace(fb.theta0, th_star - 0.05, 10), th_star - 1e-6, th_star, th_star + 0.01
    ]
    q = (theta - fb.theta0)[:, None]
    zeros = np.zeros_like(q)
    with pytest.warns(rnea.errors.RneaWarning, match=r"3 of 13 rows .* singular .*first: index 10"):
        r = closed_loop_torques(model, q, zeros + 1.0, zeros, singular_tol=1e-2)
    assert list(np.flatnonzero(r.singular)) == [10, 11, 12]
    tau, _ = fb.torque_and_pin_force(theta[:10], np.ones(10), np.zeros(10))
    np.testing.assert_allclose(r.tau[:10, 0], tau, rtol=1e-9, atol=1e-9)
    # the default tolerance keeps the row 1e-6 rad before it: its values are right
    with pytest.warns(rnea.errors.RneaWarning, match="2 of 13 rows"):
        r = closed_loop_torques(model, q, zeros + 1.0, zeros)
    assert list(np.flatnonzero(r.singular)) == [11, 12]
    tau, _ = fb.torque_and_pin_force(theta[:11], np.ones(11), np.zeros(11))
    np.testing.assert_allclose(r.tau[:11, 0], tau, rtol=1e-6)  # 4.3e10 N m at row 10


# (Mechanisms whose dependent joints reach a fold within the motion are flagged singular,
# rightly: hinge seed 1 is one.)
@pytest.mark.parametrize(
    ("kind", "seed"),
    [("point", 1), ("point", 2), ("hinge", 2), ("hinge", 3), ("weld", 1), ("weld", 2)],
)
def test_spatial_loops_satisfy_pinocchios_kinematics_and_dynamics(kind, seed):
    pin = pytest.importorskip("pinocchio")
    d, tree, q_star, Fa, Fb, axis = random_mechanism(seed, kind)
    model = rnea.from_dict(d)
    t = np.linspace(0.0, 2.0, 25)
    q = q_star[0] + 0.1 * np.sin(2 * t)
    qd, qdd = 0.2 * np.cos(2 * t), -0.4 * np.sin(2 * t)
    r = closed_loop_torques(model, q[:, None], qd[:, None], qdd[:, None], guess=q_star[1:])
    assert not r.singular.any()
    np.testing.assert_allclose(r.q[:, 0], q)
    pm, _, order = tree.pinocchio()
    assert order == list(range(model.n))
    n = model.n
    fa = pm.addFrame(pin.Frame("a", n, 0, pin.SE3(Fa), pin.FrameType.OP_FRAME))
    fb = pm.addFrame(pin.Frame("b", 0, 0, pin.SE3(Fb), pin.FrameType.OP_FRAME))
    data = pm.createData()
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for k in range(len(t)):
        x, v, a = r.q[k], r.qd[k], r.qdd[k]
        pin.forwardKinematics(pm, data, x, v, a)
        pin.updateFramePlacements(pm, data)
        Ta, Tb = data.oMf[fa], data.oMf[fb]
        Va, Vb = (pin.getFrameVelocity(pm, data, f, LWA) for f in (fa, fb))
        Aa, Ab = (pin.getFrameClassicalAcceleration(pm, data, f, LWA) for f in (fa, fb))
        np.testing.assert_allclose(Ta.translation, Tb.translation, atol=1e-11)
        np.testing.assert_allclose(Va.linear, Vb.linear, atol=1e-10)
        np.testing.assert_allclose(Aa.linear, Ab.linear, atol=1e-9)
        u = Ta.rotation @ axis
        w, dw = Vb.angular - Va.angular, Ab.angular - Aa.angular
        if kind == "weld":
            np.testing.assert_allclose(Ta.rotation, Tb.rotation, atol=1e-11)
            np.testing.assert_allclose(w, 0.0, atol=1e-10)
            np.testing.assert_allclose(dw, 0.0, atol=1e-9)
        elif kind == "hinge":
            np.testing.assert_allclose(np.cross(u, Tb.rotation @ axis), 0.0, atol=1e-11)
            np.testing.assert_allclose(np.cross(u, w), 0.0, atol=1e-10)
            # w = s u: dw = ds u + s (w_a x u), across the axis
            s = w @ u
            across = dw - s * np.cross(Va.angular, u)
            np.testing.assert_allclose(across - (across @ u) * u, 0.0, atol=1e-9)
        # the equations of motion: M qdd + h = S_a^T tau_a + (J_b - J_a)^T F, F the loop's
        # wrench on b (in a's axes: rotated into {0}; Pinocchio's order force first)
        tau_tree = pin.rnea(pm, data, x, v, a)
        pin.computeJointJacobians(pm, data, x)
        Ja, Jb = (pin.getFrameJacobian(pm, data, f, LWA) for f in (fa, fb))
        m, f = r.wrenches[k, 0, :3], r.wrenches[k, 0, 3:]
        F = np.r_[Ta.rotation @ f, Ta.rotation @ m]
        applied = (Jb - Ja).T @ F
        applied[r.actuated] += r.tau[k]
        scale = np.abs(tau_tree).max()
        np.testing.assert_allclose(applied, tau_tree, rtol=0, atol=1e-9 * scale)
        if kind == "hinge":
            assert abs(m @ axis) < 1e-9 * scale  # no moment about the hinge's axis


KNEE = Path(__file__).parent / "data" / "knee_loop.xml"
WELD = Path(__file__).parent / "data" / "four_bar_weld.xml"


def _check_against_mujoco(path, q, qd, qdd, body_a, rows):
    """closed_loop_torques of the MJCF ``path`` against MuJoCo's M, bias and equality rows
    of efc_J at the solved motion: tau_tree = M qdd + bias split as S_a^T tau + efc_J^T f
    (least squares: the reference's own multipliers); and the loop's force on b, in {0},
    is MuJoCo's on body2, -f (its first three rows: the anchors' positions in {0})."""
    mujoco = pytest.importorskip("mujoco")
    model = rnea.load_robot(str(path))
    r = closed_loop_torques(model, q, qd, qdd)
    assert not r.singular.any()
    mm = mujoco.MjModel.from_xml_path(str(path))
    md = mujoco.MjData(mm)
    adr = [mm.joint(name).dofadr[0] for name in model.joint_names]
    act = [adr[i] for i in r.actuated]
    M = np.zeros((mm.nv, mm.nv))
    for k in range(q.shape[0]):
        md.qpos[adr], md.qvel[adr] = r.q[k], r.qd[k]
        mujoco.mj_forward(mm, md)
        eq = md.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert eq.sum() == rows
        np.testing.assert_allclose(md.efc_pos[eq], 0.0, atol=1e-11)  # the loop is closed
        Jc = md.efc_J.reshape(-1, mm.nv)[eq]
        np.testing.assert_allclose(Jc @ md.qvel, 0.0, atol=1e-10)
        mujoco.mj_fullM(mm, md, M)
        qacc = np.zeros(mm.nv)
        qacc[adr] = r.qdd[k]
        tau_tree = M @ qacc + md.qfrc_bias
        S = np.zeros((len(act), mm.nv))
        S[np.arange(len(act)), act] = 1.0
        x, *_ = np.linalg.lstsq(np.r_[S, Jc].T, tau_tree, rcond=1e-10)
        np.testing.assert_allclose(np.r_[S, Jc].T @ x, tau_tree, atol=1e-9)  # consistent
        scale = np.abs(tau_tree).max()
        np.testing.assert_allclose(r.tau[k], x[: len(act)], rtol=0, atol=1e-9 * scale)
        Ra = md.xmat[mm.body(body_a).id].reshape(3, 3)
        f = r.wrenches[k, 0, -3:]
        np.testing.assert_allclose(Ra @ f, -x[len(act) : len(act) + 3], atol=1e-8 * max(1, scale))
    return model, r


def test_knee_linkage_mjcf_matches_mujocos_constrained_dynamics():
    # The MJCF's equality connect closes the loop; its motors name the actuated (and so the
    # independent) joints.
    t = np.linspace(0.0, 3.0, 40)
    q = np.c_[0.4 * np.sin(t), 0.25 * np.sin(1.5 * t)]  # the knee's reach: about 0.3 rad
    qd = np.c_[0.4 * np.cos(t), 0.375 * np.cos(1.5 * t)]
    qdd = np.c_[-0.4 * np.sin(t), -0.5625 * np.sin(1.5 * t)]
    model, _ = _check_against_mujoco(KNEE, q, qd, qdd, "back", rows=3)
    names = model.joint_names
    assert [names[i] for i in model.loops.actuated] == ["hip", "front"]
    assert [names[i] for i in model.loops.independent] == ["hip", "front"]


def test_four_bar_welded_to_the_world_mjcf_matches_mujocos_constrained_dynamics():
    # a weld: 6 rows, 3 of them redundant in the plane; the crank turns a full turn
    t = np.linspace(0.0, 2 * np.pi, 60)
    q, qd, qdd = np.c_[t], np.c_[1.0 + 0.5 * np.sin(t)], np.c_[0.5 * np.cos(t)]
    model, r = _check_against_mujoco(WELD, q, qd, qdd, "stub", rows=6)
    assert model.loops.loops[0].type == "weld"
    assert [model.joint_names[i] for i in model.loops.dependent] == ["coupler", "rocker", "stub"]
    np.testing.assert_allclose(r.wrenches[:, 0, [0, 2, 4]], 0.0, atol=1e-9)  # out of the plane


FOUR_BAR = Path(__file__).parent / "data" / "four_bar_loop.yaml"


class FileFourBar(FourBar):
    """tests/data/four_bar_loop.yaml's four-bar."""

    l1, l2, l3, d = 0.2, 1.0, 1.0, 0.6
    m = (0.5, 2.0, 1.5)
    com = (0.5, 0.5, 0.5)
    theta0 = np.pi / 2


def test_torques_command_on_a_four_bar_writes_the_crank_torque_and_the_pin_force(workdir):
    fb = FileFourBar()
    theta, w1, a1 = _crank_motion(30, seed=3)
    t = np.linspace(0.0, 1.0, theta.size)
    write_csv("traj.csv", ["t", "q1", "qd1", "qdd1"], np.c_[t, theta - fb.theta0, w1, a1])
    result = run("torques", FOUR_BAR, "traj.csv", "-o", "tau.csv")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    out = table_columns("tau.csv")
    assert list(out) == ["t", "tau_crank", "loop_pin_fx", "loop_pin_fy", "loop_pin_fz", "singular"]
    tau, F = fb.torque_and_pin_force(theta, w1, a1)
    np.testing.assert_allclose(out["tau_crank"], tau, rtol=0, atol=1e-9 * np.abs(tau).max())
    np.testing.assert_array_equal(out["t"], t)
    assert not out["singular"].any()
    r = closed_loop_torques(
        rnea.load_robot(str(FOUR_BAR)), (theta - fb.theta0)[:, None], w1[:, None], a1[:, None]
    )
    np.testing.assert_array_equal(out["loop_pin_fx"], r.wrenches[:, 0, 3])
    (_, p2, _), _, _ = fb.motion(theta, w1, a1)
    f = np.c_[out["loop_pin_fx"], out["loop_pin_fy"]]
    world = np.c_[
        np.cos(p2) * f[:, 0] - np.sin(p2) * f[:, 1], np.sin(p2) * f[:, 0] + np.cos(p2) * f[:, 1]
    ]
    np.testing.assert_allclose(world, F, rtol=0, atol=1e-9 * np.abs(F).max())
    # the rocker driven instead: the same motion needs another torque, by virtual power
    # tau_rocker w3 = tau_crank w1
    result = run("torques", FOUR_BAR, "traj.csv", "--actuated", "rocker", "-o", "rocker.csv")
    assert result.exit_code == 0, result.output
    rocker = table_columns("rocker.csv")["tau_rocker"]
    _, (_, _, w3), _ = fb.motion(theta, w1, a1)
    np.testing.assert_allclose(rocker * w3, tau * w1, rtol=0, atol=1e-8 * np.abs(tau * w1).max())


def test_torques_command_flags_rows_past_the_mechanisms_reach(workdir):
    # the four-bar of the file with its rocker's pin 0.3 m from C: the loop closes only
    # while |A - C| >= l2 - 0.3, the crank's q in [0.385, 2.72] rad
    d = yaml.safe_load(FOUR_BAR.read_text())
    d["frames"][1]["M"][0][3] = -0.2
    Path("short.yaml").write_text(yaml.safe_dump(d))
    q = np.r_[1.0, 1.1, 3.0, 1.1]
    write_csv("traj.csv", ["q1", "qd1", "qdd1"], np.c_[q, 0 * q, 0 * q])
    result = run("torques", "short.yaml", "traj.csv", "-o", "tau.csv")
    assert result.exit_code == 0, result.output
    assert result.stderr.splitlines() == [
        "rnea: warning: traj.csv: 1 of 4 rows at or near a singular configuration of the "
        "loops (first: row 3); their torques are not the mechanism's (column singular = 1)"
    ]
    assert table_columns("tau.csv")["singular"].tolist() == [0, 0, 1, 0]


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--actuated", "nope"], ["--actuated: four-bar has no joint 'nope'"]),
        (["--load", "a=crank"], ["--load is not for a robot with closed loops (four-bar)"]),
        (["--dump-dir", "d"], ["--dump-dir is not for a robot with closed loops"]),
        (["--columns", "q1=angle"], ["missing column angle"]),
    ],
)
def test_torques_command_refuses_what_a_closed_loop_does_not_take(fails, args, fragments):
    write_csv("traj.csv", ["q1", "qd1", "qdd1"], np.zeros((2, 3)))
    fails(["torques", str(FOUR_BAR), "traj.csv", "-o", "OUT", *args], *fragments)


@pytest.mark.parametrize(
    "command",
    [
        ["gravity"],
        ["mass-matrix"],
        ["bias"],
        ["forward"],
        ["derivatives"],
        ["regressor"],
        ["kinematics", "--frames", "crank"],
    ],
)
def test_other_commands_refuse_a_closed_loop_rather_than_read_an_open_tree(fails, command):
    # Every joint's columns present: read as an open tree they would give the tree's numbers.
    names = [f"{g}{i}" for g in ("q", "qd", "qdd", "tau") for i in range(1, 4)]
    write_csv("traj.csv", names, np.zeros((2, len(names))))
    fails(
        [command[0], str(FOUR_BAR), "traj.csv", "-o", "OUT", *command[1:]],
        "four-bar has closed loops (pin): only rnea torques",
    )


def test_table_api_refuses_a_closed_loop():
    import pandas as pd

    model = rnea.load_robot(str(FOUR_BAR))
    frame = pd.DataFrame({f"{g}{i}": [0.0] for g in ("q", "qd", "qdd") for i in (1, 2, 3)})
    with pytest.raises(rnea.RneaError, match="has closed loops"):
        rnea.mass_matrix_table(model, frame)


def test_actuated_is_for_robots_with_loops(fails):
    write_csv("traj.csv", ["q1", "qd1", "qdd1"], np.zeros((2, 3)))
    fails(
        ["torques", "planar-2r", "traj.csv", "--actuated", "j1"],
        "--actuated is for a robot with closed loops; planar-2r has none",
    )


def test_parallel_jaw_gripper_grip_force_by_virtual_work():
    g = Gripper()
    model = rnea.from_dict(g.description())
    assert [model.joint_names[i] for i in model.loops.dependent] == [
        "pin_a", "slide_a", "pin_b", "slide_b"
    ]  # fmt: skip
    theta = np.linspace(-0.6, 0.9, 20)
    x, dx = g.jaw(theta)
    # the object pushes each jaw outwards with F at its pin (x_a, h) and (-x_a, -h)
    F = 15.0
    fext = np.zeros((theta.size, model.n, 6))
    for i, sign in ((2, 1.0), (4, -1.0)):
        p = np.c_[sign * x, np.full_like(x, sign * g.h), 0 * x]
        f = np.c_[sign * F + 0 * x, 0 * x, 0 * x]
        fext[:, i] = np.c_[np.cross(p, f), f]
    zeros = np.zeros((theta.size, 1))
    r = closed_loop_torques(model, theta[:, None], zeros, zeros, fext=fext)
    assert not r.singular.any()
    np.testing.assert_allclose(r.q[:, 2], x - g.x0, atol=1e-12)  # the jaws' slides
    np.testing.assert_allclose(r.q[:, 4], -(x - g.x0), atol=1e-12)
    # virtual work: tau dtheta + F dx_a - F dx_b = 0, x_b = -x_a
    np.testing.assert_allclose(r.tau[:, 0], -2 * F * dx, rtol=1e-10)
    # the two sides are the same by the half-turn symmetry: each rod's pin force, in the
    # rod's own axes
    np.testing.assert_allclose(r.wrenches[:, 0], r.wrenches[:, 1], atol=1e-10)


def test_gripper_in_motion_keeps_its_power_balance():
    # tau w = dE/dt: the loops do no work, so the crank's power is the kinetic energy's rate
    g = Gripper()
    model = rnea.from_dict(g.description())
    t = np.linspace(0.0, 1.0, 2001)
    theta = 0.6 * np.sin(3 * t)
    w, a = 1.8 * np.cos(3 * t), -5.4 * np.sin(3 * t)
    r = closed_loop_torques(model, theta[:, None], w[:, None], a[:, None])
    assert not r.singular.any()
    M = rnea.mass_matrix(model, r.q)
    E = 0.5 * np.einsum("ni,nij,nj->n", r.qd, M, r.qd)
    dE = np.gradient(E, t, edge_order=2)
    power = r.tau[:, 0] * w
    np.testing.assert_allclose(power[5:-5], dE[5:-5], rtol=0, atol=1e-5 * np.abs(power).max())
    # and the dependent joints' rates are the derivatives of their positions
    np.testing.assert_allclose(
        np.gradient(r.q, t, axis=0, edge_order=2)[5:-5], r.qd[5:-5], atol=1e-4 * np.abs(r.qd).max()
    )


def test_check_shows_the_loops_and_which_joints_are_read_solved_and_written():
    result = run("check", FOUR_BAR)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    at = lines.index(
        "loops: 1 closing the tree, 3 equations (pin: point coupler_end to rocker_end)"
    )
    assert lines[at + 1] == (
        "  rnea torques reads the independent joints (crank), solves the dependent ones "
        "(elbow, rocker) and writes the actuated ones (crank)"
    )


def test_a_table_with_every_joints_columns_is_refused_in_the_loops_words(fails):
    write_csv(
        "all.csv", [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)], np.zeros((2, 9))
    )
    fails(
        ["torques", str(FOUR_BAR), "all.csv", "-o", "OUT"],
        "all.csv: header: columns q2, q3, qd2, qd3, qdd2, qdd3 for joints past the 1 independent",
        "a column per independent joint (crank)",
        "--ignore-extra reads it anyway",
    )


def test_loop_tables_take_templates_and_degrees(workdir):
    theta = np.array([0.3, -0.2, 1.0])
    deg = np.degrees(theta)
    write_csv("log.csv", ["crank_pos", "crank_vel", "crank_acc"], np.c_[deg, deg / 2, -deg])
    templates = "q={joint}_pos,qd={joint}_vel,qdd={joint}_acc"
    result = run("torques", FOUR_BAR, "log.csv", "--columns", templates, "--degrees", "-o", "t.csv")
    assert result.exit_code == 0, result.output
    r = closed_loop_torques(
        rnea.load_robot(str(FOUR_BAR)), theta[:, None], theta[:, None] / 2, -theta[:, None]
    )
    np.testing.assert_allclose(table_columns("t.csv")["tau_crank"], r.tau[:, 0], rtol=1e-12)
    # one row, (n_i,) in: one row out
    one = closed_loop_torques(rnea.load_robot(str(FOUR_BAR)), theta[:1], theta[:1] / 2, -theta[:1])
    assert one.tau.shape == (1,)
    assert one.wrenches.shape == (1, 6)
    assert one.q.shape == (3,)
    np.testing.assert_allclose(one.tau, r.tau[0], rtol=1e-12)


def test_a_hinge_axis_given_in_each_frame():
    # the rocker's end frame turned a quarter about its x: the ground's z is its y there
    fb = FourBar()
    plain = rnea.from_dict(fb.chain("hinge"))
    d = fb.chain("hinge")
    M = np.array(d["frames"][1]["M"], dtype=float)
    M[:3, :3] = M[:3, :3] @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    d["frames"][1]["M"] = M.tolist()
    d["loops"][0]["axis_b"] = [0, 1, 0]
    turned = rnea.from_dict(d)
    theta, w1, a1 = _crank_motion(12, seed=5)
    q = (theta - fb.theta0)[:, None]
    r0 = closed_loop_torques(plain, q, w1[:, None], a1[:, None])
    r1 = closed_loop_torques(turned, q, w1[:, None], a1[:, None])
    assert not r1.singular.any()
    np.testing.assert_allclose(r1.tau, r0.tau, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(r1.q, r0.q, atol=1e-10)


def test_a_row_of_nan_gives_nan_and_the_rows_after_it_are_solved(workdir):
    model = rnea.load_robot(str(FOUR_BAR))
    q = np.array([[0.1], [np.nan], [0.2], [0.3]])
    qd = np.array([[0.0], [0.0], [np.inf], [0.0]])
    zeros = np.zeros_like(qd)
    r = closed_loop_torques(model, q, qd, zeros)
    good = closed_loop_torques(model, q[[0, 3]], qd[[0, 3]], zeros[[0, 3]])
    assert np.isnan(r.tau[1:3]).all()
    np.testing.assert_allclose(r.tau[[0, 3]], good.tau, rtol=1e-12)
    assert not r.singular.any()  # NaN in, NaN out: not a configuration of the loop
    write_csv("nan.csv", ["q1", "qd1", "qdd1"], np.c_[q, qd, zeros])
    result = run("torques", FOUR_BAR, "nan.csv", "--allow-nan", "-o", "tau.csv")
    assert result.exit_code == 0, result.output
    out = table_columns("tau.csv")
    assert np.isnan(out["tau_crank"][1:3]).all()
    np.testing.assert_allclose(out["tau_crank"][[0, 3]], good.tau[:, 0], rtol=1e-12)


def test_rows_continued_past_a_nan_row_where_rows_are_solved_one_by_one():
    # row 32 is one of those solved one after another (STRIDE); the rows after it are
    # continued from the last row that closed
    from rnea.kernel.loops import STRIDE

    model = rnea.load_robot(str(FOUR_BAR))
    q = np.linspace(0.0, 2.0, 3 * STRIDE)[:, None]
    bad = q.copy()
    bad[[STRIDE, 2 * STRIDE + 1]] = np.nan
    zeros = np.zeros_like(q)
    r = closed_loop_torques(model, bad, zeros, zeros)
    good = closed_loop_torques(model, q, zeros, zeros)
    ok = np.isfinite(bad[:, 0])
    np.testing.assert_allclose(r.tau[ok], good.tau[ok], rtol=1e-9, atol=1e-12)
    assert np.isnan(r.tau[~ok]).all()
    assert not r.singular.any()


def test_derive_takes_the_independent_joints_rates_from_their_positions(workdir):
    t = np.linspace(0.0, 2.0, 401)
    q = 0.5 * np.sin(2 * t)
    write_csv("pos.csv", ["t", "q1"], np.c_[t, q])
    write_csv(
        "full.csv", ["t", "q1", "qd1", "qdd1"], np.c_[t, q, np.cos(2 * t), -2 * np.sin(2 * t)]
    )
    derived = run("torques", FOUR_BAR, "pos.csv", "--derive", "-o", "d.csv")
    assert derived.exit_code == 0, derived.output
    assert derived.stderr.startswith("rnea: note: pos.csv: derived qd and qdd from q")
    assert run("torques", FOUR_BAR, "full.csv", "-o", "f.csv").exit_code == 0
    d, f = table_columns("d.csv")["tau_crank"], table_columns("f.csv")["tau_crank"]
    np.testing.assert_allclose(d[10:-10], f[10:-10], rtol=0, atol=1e-4 * np.abs(f).max())


def test_a_tip_wrench_on_a_loop_costs_its_virtual_work(workdir):
    # the four-bar's tip {n+1} is the rocker's frame (its centre of mass, 0.5 m from C):
    # pushing the environment with f (in {n+1}) costs the crank (R f) . dc/dtheta more
    fb = FileFourBar()
    theta, w1, a1 = _crank_motion(20, seed=7)
    f = np.array([0.0, 0.0, 0.0, 3.0, -2.0, 0.0])
    write_csv("traj.csv", ["q1", "qd1", "qdd1"], np.c_[theta - fb.theta0, w1, a1])
    plain = run("torques", FOUR_BAR, "traj.csv", "-o", "plain.csv")
    pushed = run("torques", FOUR_BAR, "traj.csv", "--ftip", *map(str, f), "-o", "f.csv")
    assert plain.exit_code == 0, plain.output
    assert pushed.exit_code == 0, pushed.output
    extra = table_columns("f.csv")["tau_crank"] - table_columns("plain.csv")["tau_crank"]
    (_, _, p3), _, _ = fb.motion(theta, w1, a1)
    _, (_, _, k3), _ = fb.motion(theta, np.ones_like(w1), np.zeros_like(w1))
    dc = fb.com[2] * fb.l3 * k3 * 1j * np.exp(1j * p3)  # the rocker's centre per crank rad
    push = (f[3] + 1j * f[4]) * np.exp(1j * p3)  # R f in {0}
    np.testing.assert_allclose(extra, (push.conjugate() * dc).real, rtol=0, atol=1e-9)
    # the same from ftip columns
    cols = [f"ftip_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")]
    write_csv(
        "with.csv",
        ["q1", "qd1", "qdd1", *cols],
        np.c_[theta - fb.theta0, w1, a1, np.tile(f, (20, 1))],
    )
    assert run("torques", FOUR_BAR, "with.csv", "-o", "c.csv").exit_code == 0
    np.testing.assert_array_equal(
        table_columns("c.csv")["tau_crank"], table_columns("f.csv")["tau_crank"]
    )


def test_loop_torques_to_parquet_and_opensim(workdir):
    write_csv("traj.csv", ["t", "q1", "qd1", "qdd1"], np.c_[np.arange(3.0), np.zeros((3, 3))])
    for out in ("tau.parquet", "tau.sto"):
        assert run("torques", FOUR_BAR, "traj.csv", "-o", out).exit_code == 0
    import pyarrow.parquet as pq

    names = ["tau_crank", "loop_pin_fx", "loop_pin_fy", "loop_pin_fz", "singular"]
    assert pq.read_table("tau.parquet").schema.names == ["t", *names]
    lines = Path("tau.sto").read_text().splitlines()
    assert lines[lines.index("endheader") + 1].split("\t") == ["time", *names]
