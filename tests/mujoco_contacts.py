"""MuJoCo rows for the contact tests (tests/test_contacts.py, tests/test_contacts_mujoco.py):
the contact loads on a model's bodies after ``mj_step`` and a free joint's rows as rnea's
base state."""

from __future__ import annotations

import numpy as np

import rnea


def contact_loads(mujoco, mm, d, bodies):
    """Every contact's load on the bodies ``bodies`` (ids) in ``d``: a list of (k, point,
    force, moment), body ``bodies[k]``, the point in {0} (m), force and moment on the body
    in {0}'s axes (N, N m; the moment about the point, from mj_contactForce)."""
    loads = []
    for i in range(d.ncon):
        con = d.contact[i]
        f6 = np.zeros(6)
        mujoco.mj_contactForce(mm, d, i, f6)
        frame = con.frame.reshape(3, 3)  # rows: the normal, then the tangents
        f, t = frame.T @ f6[:3], frame.T @ f6[3:]
        for k, body in enumerate(bodies):
            # The force acts on geom2 along the normal (from geom1 to geom2).
            for geom, sign in ((con.geom1, -1.0), (con.geom2, 1.0)):
                if mm.geom_bodyid[geom] == body:
                    loads.append((k, con.pos.copy(), sign * f, sign * t))
    return loads


def body_wrenches(loads, k):
    """Per body the summed wrench (k, 6) ((m, f) about {0}'s origin) of ``loads`` (as
    :func:`contact_loads` gives them) and its contact count (k,)."""
    W, count = np.zeros((k, 6)), np.zeros(k, int)
    for b, p, f, t in loads:
        W[b] += np.r_[t + np.cross(p, f), f]
        count[b] += 1
    return W, count


def base_state(qpos, qvel, qacc):
    """A free joint's rows (N, 7), (N, 6), (N, 6) as rnea's base state: MuJoCo's qvel holds
    the world velocity of the origin and w in {b}; rnea's twist is (w, v) in {b}, and its
    derivative in {b}."""
    from rnea.io.loads import quaternion_matrix

    R = quaternion_matrix(qpos[:, 3:7])
    w = qvel[:, 3:6]
    v = np.einsum("nji,nj->ni", R, qvel[:, :3])
    dv = np.einsum("nji,nj->ni", R, qacc[:, :3]) - np.cross(w, v)
    return rnea.BaseState(qpos[:, :7], np.c_[w, v], np.c_[qacc[:, 3:6], dv])


def check_right_sole(model, qpos, qvel, qacc, actuator, W, count):
    """A biped's rows from MuJoCo (``W``, ``count`` per foot body, left then right, as
    :func:`body_wrenches` gives them) where only its right foot touches (a determined set:
    one free 6-D wrench): rnea's wrench of that foot is MuJoCo's and its torques are
    qfrc_actuator, to 1e-9 of the body weight RMS (the issue's margin is 2 %; MuJoCo's rows
    satisfy M qacc + c = qfrc_actuator + J^T f exactly). Returns rnea's result."""
    active = count > 0
    res = rnea.contact_wrenches(
        model, qpos[:, 7:], qvel[:, 6:], qacc[:, 6:], base=base_state(qpos, qvel, qacc),
        contacts=["lf=left_foot", "rf=right_foot"], active=active,
    )  # fmt: skip
    rows = active[:, 1] & ~active[:, 0]
    assert rows.sum() > 300
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    mj = W[:, 1].copy()
    mj[:, :3] -= np.cross(res.points[:, 1], mj[:, 3:])  # about rnea's contact point
    err = res.wrenches[rows, 1] - mj[rows]
    assert np.sqrt((err**2).sum(axis=1).mean()) < 1e-9 * weight
    assert np.median(mj[rows, 5]) > 0.5 * weight  # the foot carries the robot
    terr = res.tau[rows] - actuator[rows, 6:]
    assert np.sqrt((terr**2).mean()) < 1e-9 * weight
    assert res.ok[rows].all()
    return res
