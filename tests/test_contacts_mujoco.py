"""rnea.contact_wrenches against MuJoCo with contacts on: an ant (four legs of two hinges,
point-like feet) and a humanoid (ball hips, box feet, arms) simulated with ``mj_step`` under
a PD controller. Per step the state before it, MuJoCo's acceleration and actuator forces,
and each foot body's contact wrench (``mj_contactForce`` summed per body, about {0}'s
origin). Where the contact set is determined (one sole down: one free 6-D wrench) rnea's
wrench and torques are MuJoCo's; where it is not (point feet or two soles down: internal
forces between the feet are not observable) the net contact wrench is MuJoCo's and the
torques are consistent with it: tau_rnea + J^T f_rnea = qfrc_actuator + J^T f_mujoco in the
joint rows, with MuJoCo's own contact Jacobians."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mujoco_contacts import base_state, body_wrenches, check_right_sole, contact_loads

import rnea
from rnea.kernel.contacts import Contact

mujoco = pytest.importorskip("mujoco")

DATA = Path(__file__).parent / "data"
ANT = DATA / "ant_contacts.xml"
HUMANOID = DATA / "humanoid_contacts.xml"
LEGS = ["fl", "fr", "hl", "hr"]


def _ball_error(mm, d, ref):
    """The PD error of every joint after the free one (nv - 6,): a hinge's ref - q, a
    ball's rotation vector from its quaternion to the ref's (in its child frame)."""
    err = np.zeros(mm.nv - 6)
    for j in range(1, mm.njnt):
        a, v = mm.jnt_qposadr[j], mm.jnt_dofadr[j] - 6
        if mm.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            conj, dq = np.zeros(4), np.zeros(4)
            mujoco.mju_negQuat(conj, d.qpos[a : a + 4])
            mujoco.mju_mulQuat(dq, conj, ref[a - 7 : a - 3])
            mujoco.mju_quat2Vel(err[v : v + 3], dq, 1.0)
        else:
            err[v] = ref[a - 7] - d.qpos[a]
    return err


def _simulate(path, ref, kp, kd, feet, touching, steps=400):
    """MuJoCo's robot at ``path`` from the joint positions ``ref`` (nq - 7,), lowered until
    the geoms ``touching`` just touch the floor, then ``steps`` steps under the PD
    controller ctrl = kp err - kd qvel (per velocity coordinate, one motor each). Per step:
    qpos, qvel before it, qacc and qfrc_actuator mj_step computed there, each body of
    ``feet``'s contact wrench W (N, k, 6) ((m, f) about {0}'s origin), its contact count
    (N, k) and the contacts' points and forces on the feet as (step, foot, point, force)."""
    mm = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(mm)
    d.qpos[7:] = ref
    mujoco.mj_forward(mm, d)
    low = np.inf
    for name in touching:
        g = mm.geom(name).id
        R, c, s = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], mm.geom_size[g]
        if mm.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
            low = min(low, c[2] - s[0])
        else:
            corners = [c + R @ (s * [x, y, z]) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
            low = min(low, min(p[2] for p in corners))
    d.qpos[2] -= low - 0.0005
    mujoco.mj_forward(mm, d)
    bodies = [mm.body(name).id for name in feet]
    rows, forces = [], []
    for step in range(steps):
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        d.ctrl[:] = kp * _ball_error(mm, d, ref) - kd * d.qvel[6:]
        mujoco.mj_step(mm, d)
        loads = contact_loads(mujoco, mm, d, bodies)
        W, count = body_wrenches(loads, len(feet))
        forces += [(step, k, p, f, t) for k, p, f, t in loads]
        rows.append((qpos, qvel, d.qacc.copy(), d.qfrc_actuator.copy(), W, count))
    return mm, [np.array(x) for x in zip(*rows)], forces


def _joint_forces(mm, qpos, bodies, loads):
    """The generalised forces (N, nv) of wrenches on MuJoCo's bodies: ``loads`` holds
    (step, foot, point in {0}, force, moment) and J^T (m, f) is taken with mj_jac at the
    point (MuJoCo's own Jacobians)."""
    d = mujoco.MjData(mm)
    out = np.zeros((len(qpos), mm.nv))
    jp, jr = np.zeros((3, mm.nv)), np.zeros((3, mm.nv))
    last = None
    for step, k, p, f, m in loads:
        if step != last:
            d.qpos[:] = qpos[step]
            mujoco.mj_kinematics(mm, d)
            mujoco.mj_comPos(mm, d)
            last = step
        mujoco.mj_jac(mm, d, jp, jr, p, bodies[k])
        out[step] += jp.T @ f + jr.T @ m
    return out


def _rms(x):
    return np.sqrt((np.asarray(x) ** 2).sum(axis=-1).mean())


def _check_undetermined(mm, sim, forces, model, res, feet, rows):
    """Where internal forces are not observable: rnea's net contact wrench about {0}'s
    origin is MuJoCo's, and its torques plus J^T of its wrenches are qfrc_actuator plus
    J^T of MuJoCo's contact forces (joint rows, MuJoCo's Jacobians)."""
    qpos, _qvel, _qacc, actuator, W, _count = sim
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    net = res.wrenches.copy()
    net[..., :3] += np.cross(res.points, net[..., 3:])  # about {0}'s origin
    err = net[rows].sum(axis=1) - W[rows].sum(axis=1)
    assert _rms(err) < 1e-8 * weight
    bodies = [mm.body(name).id for name in feet]
    mine = [
        (r, k, res.points[r, k], res.wrenches[r, k, 3:], res.wrenches[r, k, :3])
        for r in np.flatnonzero(rows)
        for k in range(len(feet))
        if res.active[r, k]
    ]
    theirs = [x for x in forces if rows[x[0]]]
    lhs = res.tau + _joint_forces(mm, qpos, bodies, mine)[:, 6:]
    rhs = actuator[:, 6:] + _joint_forces(mm, qpos, bodies, theirs)[:, 6:]
    assert _rms(lhs[rows] - rhs[rows]) < 1e-8 * weight
    return weight


def test_ant_on_four_point_feet():
    """The ant standing on its four point feet (12 unknowns for the base's 6 equations):
    the net wrench and the torques' consistency with MuJoCo's; the feet carry the weight,
    every row is explained inside the friction cones."""
    ref = np.tile([0.0, 0.3], 4)
    feet = [f"{leg}_shank" for leg in LEGS]
    mm, sim, forces = _simulate(
        ANT, ref, np.full(8, 60.0), np.full(8, 2.0), feet, [f"{leg}_foot" for leg in LEGS]
    )
    qpos, qvel, qacc, _actuator, W, count = sim
    model = rnea.load_robot(str(ANT))
    # The foot sphere's lowest point in its shank's frame with the knee at ref (the contact
    # point MuJoCo reports moves by at most the radius, 15 mm, from it).
    point = (0.15 + 0.015 * np.sin(0.3), 0.0, -0.3 - 0.015 * np.cos(0.3))
    contacts = [Contact(leg, f"{leg}_shank", point, kind="point", mu=1.0) for leg in LEGS]
    res = rnea.contact_wrenches(
        model, qpos[:, 7:], qvel[:, 6:], qacc[:, 6:], base=base_state(qpos, qvel, qacc),
        contacts=contacts, active=count > 0,
    )  # fmt: skip
    rows = (count > 0).all(axis=1)
    assert rows.sum() > 300
    weight = _check_undetermined(mm, sim, forces, model, res, feet, rows)
    assert res.ok[rows].all()
    assert np.median(W[rows, :, 5].sum(axis=1)) > 0.9 * weight
    assert (res.wrenches[rows, :, 5] > 0).all()  # unilateral


def _humanoid(left_up, steps=400):
    """The humanoid on both soles, or on its right sole with its left leg lifted."""
    hip = np.array([np.cos(0.25), 0.0, -np.sin(0.25), 0.0])  # a ball's pitch of -0.5
    ref = np.r_[0.2, -0.2, hip, 1.0, -0.5, 0.0, hip, 1.0, -0.5, 0.0]
    touching = ["left_sole", "right_sole"]
    if left_up:
        lifted = np.array([np.cos(0.4), 0.0, -np.sin(0.4), 0.0])
        ref[2:9] = np.r_[lifted, 1.4, -0.5, 0.05]
        touching = ["right_sole"]
    kp = np.r_[50.0, 50, np.tile([900.0, 900, 900, 600, 120, 120], 2)]
    kd = np.r_[1.0, 1, np.tile([14.0, 14, 14, 7, 0.7, 0.7], 2)]
    return _simulate(HUMANOID, ref, kp, kd, ["left_foot", "right_foot"], touching, steps)


def test_humanoid_on_one_sole():
    """The humanoid on its right sole (a determined set: one free 6-D wrench): rnea's
    wrench of that foot is MuJoCo's summed contact wrench and its torques (the balls' three
    among them) are qfrc_actuator, well within the issue's 2 % of the body weight RMS."""
    _mm, sim, _forces = _humanoid(left_up=True)
    model = rnea.load_robot(str(HUMANOID))
    assert not model.coordinates.trivial
    check_right_sole(model, *sim)


def test_humanoid_on_two_soles():
    """The humanoid on both soles (12 unknowns): the net wrench and the torques'
    consistency with MuJoCo's."""
    mm, sim, forces = _humanoid(left_up=False)
    qpos, qvel, qacc, _actuator, W, count = sim
    model = rnea.load_robot(str(HUMANOID))
    active = count > 0
    res = rnea.contact_wrenches(
        model, qpos[:, 7:], qvel[:, 6:], qacc[:, 6:], base=base_state(qpos, qvel, qacc),
        contacts=["lf=left_foot", "rf=right_foot"], active=active,
    )  # fmt: skip
    rows = active.all(axis=1)
    assert rows.sum() > 300
    feet = ["left_foot", "right_foot"]
    weight = _check_undetermined(mm, sim, forces, model, res, feet, rows)
    assert res.ok[rows].all()
    assert np.median(W[rows, :, 5].sum(axis=1)) > 0.9 * weight


def test_cli_on_the_humanoid_log(workdir):
    """``rnea torques --floating --contact`` on the humanoid's MuJoCo rows (a ball's
    quaternion, rate and its derivative in its named columns; NAME_active columns): the
    stance sole's wrench and the torques (a ball's NAME_mx..mz among them) are MuJoCo's
    and the library's."""
    from conftest import ok, read_csv

    from rnea.io.columns import BASE_GROUPS, ColumnMap, joint_columns, output_columns

    _mm, sim, _forces = _humanoid(left_up=True, steps=120)
    qpos, qvel, qacc, actuator, W, count = sim
    model = rnea.load_robot(str(HUMANOID))
    header = ["t", *(c for g in BASE_GROUPS.values() for c in g)]
    header += [c for g in ("q", "qd", "qdd") for c in joint_columns(ColumnMap(), g, model)]
    header += ["lf_active", "rf_active"]
    # MuJoCo's rows as they are: qvel, qacc of the free joint (linear first) as
    # --base-velocity mujoco reads them.
    twist, dtwist = np.c_[qvel[:, 3:6], qvel[:, :3]], np.c_[qacc[:, 3:6], qacc[:, :3]]
    time = np.arange(len(qpos)) * 1e-3
    data = np.column_stack(
        [time, qpos[:, :7], twist, dtwist, qpos[:, 7:], qvel[:, 6:], qacc[:, 6:], count > 0]
    )
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in data]
    Path("walk.csv").write_text("\n".join(lines) + "\n")
    args = ["torques", str(HUMANOID), "walk.csv", "--base-velocity", "mujoco", "-o", "out.csv"]
    ok([*args, "--contact", "lf=left_foot", "--contact", "rf=right_foot"])
    out, got = read_csv("out.csv")
    rows = (count[:, 1] > 0) & (count[:, 0] == 0)
    assert rows.sum() > 60
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    res = rnea.contact_wrenches(
        model, qpos[:, 7:], qvel[:, 6:], qacc[:, 6:],
        base=base_state(qpos, qvel, qacc), contacts=["lf=left_foot", "rf=right_foot"],
        active=count > 0,
    )  # fmt: skip
    tau = got[:, [out.index(c) for c in output_columns(model, "tau")]]
    np.testing.assert_allclose(tau, res.tau, atol=1e-9 * weight)
    assert _rms(tau[rows] - actuator[rows, 6:]) < 1e-9 * weight
    cols = [f"rf_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")]
    np.testing.assert_allclose(
        got[:, [out.index(c) for c in cols]], res.wrenches[:, 1], atol=1e-9 * weight
    )
    mj = W[:, 1].copy()
    mj[:, :3] -= np.cross(res.points[:, 1], mj[:, 3:])
    assert _rms(got[rows][:, [out.index(c) for c in cols]] - mj[rows]) < 1e-9 * weight
    assert (got[rows, out.index("contact_ok")] == 1).all()
