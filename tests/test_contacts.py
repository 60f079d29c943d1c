"""rnea.contact_wrenches against Pinocchio: a quadruped (point feet) and a biped (soles as
free 6-D wrenches) on a free-flyer. The motion comes from ``pin.aba`` with known joint
torques and known contact wrenches as ``fext``; rnea must recover the wrenches and the
torques where they are unique, and otherwise wrenches that reproduce the motion in
``pin.aba`` (and are the minimum-norm ones, checked by a least-squares solve built from
Pinocchio's frame placements)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mujoco_contacts import body_wrenches, check_right_sole, contact_loads

import rnea
from rnea.kernel.contacts import Contact

pin = pytest.importorskip("pinocchio")

DATA = Path(__file__).parent / "data" / "urdf"
QUAD = DATA / "quadruped_contacts.urdf"
BIPED = DATA / "biped_soles.urdf"
FEET = ["FL_foot", "FR_foot", "HL_foot", "HR_foot"]
SOLES = ["left_sole_link", "right_sole_link"]


class Pin:
    """Pinocchio's free-flyer model of a URDF and the maps between its coordinates and
    rnea's (pose (x, y, z, qw, qx, qy, qz), twist (w, v) in {b}, joints in rnea's order)."""

    def __init__(self, path):
        self.model = rnea.load_robot(str(path), floating=True)
        self.pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        self.data = self.pm.createData()
        self.iv = [self.pm.joints[self.pm.getJointId(j)].idx_v for j in self.model.joint_names]
        self.iq = [self.pm.joints[self.pm.getJointId(j)].idx_q for j in self.model.joint_names]

    def q(self, pose, q):
        x = np.zeros(self.pm.nq)
        x[:7] = np.r_[pose[:3], pose[4:7], pose[3]]
        x[self.iq] = q
        return x

    def v(self, twist, qd):
        x = np.zeros(self.pm.nv)
        x[:6] = np.r_[twist[3:], twist[:3]]
        x[self.iv] = qd
        return x

    def split(self, a):
        """(dtwist (w, v), joints) of Pinocchio's a."""
        return np.r_[a[3:6], a[:3]], a[self.iv]

    def points(self, pq, frames, points):
        """Each frame's contact point in {0}, its rotation, and the base origin."""
        pin.framesForwardKinematics(self.pm, self.data, pq)
        out = []
        for f, p in zip(frames, points):
            M = self.data.oMf[self.pm.getFrameId(f)]
            out.append((M.translation + M.rotation @ p, M.rotation.copy()))
        return out, self.data.oMi[1].translation.copy(), self.data.oMi[1].rotation.copy()

    def fext(self, pq, frames, points, wrenches):
        """Pinocchio's fext (per joint, local) of wrenches (m about the point, f) in {0}."""
        pts, _, _ = self.points(pq, frames, points)
        fx = [pin.Force.Zero() for _ in range(self.pm.njoints)]
        for f, (p, _), w in zip(frames, pts, wrenches):
            j = self.pm.frames[self.pm.getFrameId(f)].parentJoint
            world = pin.Force(w[3:], w[:3] + np.cross(p, w[3:]))
            fx[j] = fx[j] + self.data.oMi[j].actInv(world)
        return fx

    def aba(self, pq, pv, tau, frames, points, wrenches):
        full = np.zeros(self.pm.nv)
        full[self.iv] = tau
        return pin.aba(self.pm, self.data, pq, pv, full, self.fext(pq, frames, points, wrenches))


def _cone_force(rng, R):
    """A force in the friction cone (mu 0.5) about R's z axis, 20..80 N along it."""
    fn = rng.uniform(20, 80)
    t = rng.uniform(-0.35, 0.35, 2) * fn
    return R @ np.r_[t, fn]


def _motion(tw: Pin, seed: int, frames, points, kinds, N=6):
    """N rows: random pose, twist, q, qd, tau and contact wrenches (free: a force in a cone
    and a moment; point: the force alone); Pinocchio's a with them."""
    rng = np.random.default_rng(seed)
    n = tw.model.n
    rows = []
    for _ in range(N):
        quat = rng.standard_normal(4)
        pose = np.r_[rng.uniform(-1, 1, 3), quat / np.linalg.norm(quat)]
        twist, q, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        tau = rng.uniform(-5, 5, n)
        pq, pv = tw.q(pose, q), tw.v(twist, qd)
        pts, _, _ = tw.points(pq, frames, points)
        W = []
        for (_, R), kind in zip(pts, kinds):
            f = _cone_force(rng, R)
            m = np.zeros(3) if kind == "point" else rng.uniform(-3, 3, 3)
            W.append(np.r_[m, f])
        a = tw.aba(pq, pv, tau, frames, points, W)
        dtwist, qdd = tw.split(a)
        rows.append((pose, twist, dtwist, q, qd, qdd, tau, np.array(W), pq, pv, a))
    return [np.array(x) for x in zip(*rows)]


def _solve(tw, frames, points, kinds, seed, N=6, weights=None):
    pose, twist, dtwist, q, qd, qdd, tau, W, pq, pv, a = _motion(tw, seed, frames, points, kinds, N)
    contacts = [
        Contact(f"c{i}", f, p, kind="free" if kd == "free" else "point", mu=5.0)
        for i, (f, p, kd) in enumerate(zip(frames, points, kinds))
    ]
    res = rnea.contact_wrenches(
        tw.model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist), contacts=contacts,
        active=np.ones((N, len(frames)), bool), weights=weights,
    )  # fmt: skip
    return res, dict(tau=tau, W=W, pq=pq, pv=pv, a=a)


def _rel(x, y):
    return np.abs(x - y).max() / max(np.abs(y).max(), 1.0)


def _reproduces(tw, res, truth, frames, points):
    """Pinocchio's aba with rnea's torques and wrenches gives the motion back."""
    for r in range(len(truth["a"])):
        a = tw.aba(truth["pq"][r], truth["pv"][r], res.tau[r], frames, points, res.wrenches[r])
        assert _rel(a, truth["a"][r]) < 1e-8


def _min_norm_reference(tw, pq, frames, points, kinds, b_res, weights):
    """x = W^-1 lstsq(A W^-1, b) built from Pinocchio's placements: the base equations
    sum (m_c + (p_c - p_b) x f_c, f_c) = R_b r."""
    pts, pb, Rb = tw.points(pq, frames, points)
    cols = []
    for (p, _), kd, w in zip(pts, kinds, weights):
        d = p - pb
        D = np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]])
        force = np.r_[D, np.eye(3)]
        block = force if kd == "point" else np.c_[np.r_[np.eye(3), np.zeros((3, 3))], force]
        cols.append(block / w)
    A = np.concatenate(cols, axis=1)
    b = np.r_[Rb @ b_res[:3], Rb @ b_res[3:]]
    y = np.linalg.lstsq(A, b, rcond=1e-12)[0]
    out, o = [], 0
    for kd, w in zip(kinds, weights):
        size = 3 if kd == "point" else 6
        x = y[o : o + size] / w
        out.append(np.r_[np.zeros(3), x] if kd == "point" else x)
        o += size
    return np.array(out)


@pytest.mark.parametrize(
    ("robot", "frames", "points", "kinds"),
    [
        (BIPED, SOLES[:1], [(0.0, 0.0, 0.0)], ["free"]),
        (BIPED, SOLES[1:], [(0.03, -0.01, -0.005)], ["free"]),
        (QUAD, FEET[:1], [(0.0, 0.0, 0.0)], ["point"]),
        (QUAD, FEET[2:3], [(0.01, 0.0, -0.02)], ["point"]),
    ],
    ids=["left-sole", "right-sole-offset", "one-foot", "one-foot-offset"],
)
def test_unique_wrenches_and_torques_are_recovered(robot, frames, points, kinds):
    """One sole (6 unknowns, full rank) or one point foot (3 unknowns, six equations):
    the wrench and the joint torques are unique and recovered to 1e-8 relative."""
    tw = Pin(robot)
    res, truth = _solve(tw, frames, points, kinds, seed=len(frames) + len(points[0]) + 3)
    assert res.ok.all()
    assert _rel(res.wrenches, truth["W"]) < 1e-8
    assert _rel(res.tau, truth["tau"]) < 1e-8
    assert np.abs(res.residual).max() < 1e-8


@pytest.mark.parametrize(
    ("robot", "frames", "kinds", "weights"),
    [
        (BIPED, SOLES, ["free", "free"], None),
        (BIPED, SOLES, ["free", "free"], [1.0, 3.0]),
        (QUAD, FEET, ["point"] * 4, None),
        (QUAD, FEET[:3], ["point"] * 3, [2.0, 1.0, 0.5]),
        (QUAD, [FEET[0], FEET[3]], ["point"] * 2, None),
        (QUAD, [FEET[1], FEET[2]], ["point"] * 2, [1.0, 4.0]),
        (QUAD, [FEET[0], "trunk"], ["point", "free"], None),
    ],
    ids=["two-soles", "two-soles-weighted", "four-feet", "three-feet-weighted",
         "diagonal", "diagonal-weighted", "foot-and-trunk"],
)  # fmt: skip
def test_minimum_norm_wrenches_reproduce_the_motion(robot, frames, kinds, weights):
    """More unknowns than the base's six equations (or two points: the force along the
    line between them is free): rnea's wrenches and torques reproduce Pinocchio's motion;
    they are the weighted minimum-norm solution (a least-squares solve of the base
    equations built from Pinocchio's placements) where that one lies inside the points'
    cones (mu 5), and otherwise inside the cones and no larger than the true wrenches
    (inside cones of mu 0.5: a feasible solution)."""
    tw = Pin(robot)
    points = [(0.0, 0.0, 0.0)] * len(frames)
    res, truth = _solve(tw, frames, points, kinds, seed=11 + len(frames), weights=weights)
    assert res.ok.all()
    assert np.abs(res.residual).max() < 1e-8
    _reproduces(tw, res, truth, frames, points)
    w = np.ones(len(frames)) if weights is None else np.asarray(weights)
    point = np.array([kd == "point" for kd in kinds])
    for r in range(len(truth["a"])):
        # The base residual without contacts is what the contacts supply.
        rp = pin.rnea(tw.pm, tw.data, truth["pq"][r], truth["pv"][r], truth["a"][r])
        b = np.r_[rp[3:6], rp[:3]]
        ref = _min_norm_reference(tw, truth["pq"][r], frames, points, kinds, b, w)
        pts, _, _ = tw.points(truth["pq"][r], frames, points)
        local = np.array([R.T @ x[3:] for (_, R), x in zip(pts, ref)])
        inside = local[:, 2] >= np.hypot(local[:, 0], local[:, 1]) / 5.0
        if inside[point].all():
            assert _rel(res.wrenches[r], ref) < 1e-8
        else:
            got = np.array([R.T @ x[3:] for (_, R), x in zip(pts, res.wrenches[r])])
            fn = got[point, 2]
            assert (np.abs(got[point, :2]) <= 5.0 * fn[:, None] + 1e-8 * 80).all()
            norm = (w[:, None] ** 2 * res.wrenches[r] ** 2).sum()
            assert norm <= (w[:, None] ** 2 * truth["W"][r] ** 2).sum() * (1 + 1e-9)
    if len(frames) == 2 and kinds == ["point", "point"]:
        # The truth differs from the minimum norm only by an internal force along the line.
        pts = [tw.points(truth["pq"][r], frames, points)[0] for r in range(len(truth["a"]))]
        for r, ((p0, _), (p1, _)) in enumerate(pts):
            e = (p1 - p0) / np.linalg.norm(p1 - p0)
            d = res.wrenches[r, :, 3:] - truth["W"][r, :, 3:]
            np.testing.assert_allclose(d[0] + d[1], 0, atol=1e-8 * 80)
            np.testing.assert_allclose(np.cross(d[0], e), 0, atol=1e-8 * 80)


def test_activity_from_height_and_speed():
    """Without ``active``: a contact is active where its point is at most ``height`` above
    z = 0 and at most ``speed`` fast in {0} (Pinocchio's frame placement and velocity at
    the point); inactive contacts carry nothing; with no contact active the residual is the
    base residual itself and the row is not explained."""
    tw = Pin(QUAD)
    m = tw.model
    rng = np.random.default_rng(5)
    N = 40
    quat = np.tile([1.0, 0, 0, 0], (N, 1))
    pose = np.c_[rng.uniform(-0.1, 0.1, (N, 2)), rng.uniform(0.3, 0.5, N), quat]
    twist = rng.uniform(-0.3, 0.3, (N, 6))
    q, qd, qdd = rng.uniform(-1, 1, (N, m.n)), rng.uniform(-1, 1, (N, m.n)), np.zeros((N, m.n))
    base = rnea.BaseState(pose, twist, np.zeros((N, 6)))
    pts = [(0.0, 0.0, 0.0)] * 4
    h, s = 0.1, 1.0
    res = rnea.contact_wrenches(m, q, qd, qdd, base=base, contacts=[
        Contact(f, f) for f in FEET], height=h, speed=s)  # fmt: skip
    want = np.zeros((N, 4), bool)
    for r in range(N):
        pq, pv = tw.q(pose[r], q[r]), tw.v(twist[r], qd[r])
        pin.forwardKinematics(tw.pm, tw.data, pq, pv)
        pin.updateFramePlacements(tw.pm, tw.data)
        for c, f in enumerate(FEET):
            fid = tw.pm.getFrameId(f)
            z = tw.data.oMf[fid].translation[2]
            v = pin.getFrameVelocity(
                tw.pm, tw.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            ).linear
            want[r, c] = z <= h and np.linalg.norm(v) <= s
        np.testing.assert_allclose(
            res.points[r], [tw.points(pq, FEET, pts)[0][c][0] for c in range(4)], atol=1e-12
        )
    assert want.any()
    assert not want.all()
    np.testing.assert_array_equal(res.active, want)
    assert (res.wrenches[~res.active] == 0).all()
    none = ~res.active.any(axis=1)
    assert none.any()
    base_res = rnea.inverse_dynamics(m, q, qd, qdd, base=base)
    np.testing.assert_allclose(res.residual[none], base_res[none, :6], rtol=1e-12, atol=1e-9)
    assert not res.ok[none].any()


def test_measured_loads_and_one_row():
    """A measured load (``fext``) acts besides the contacts: a sole's wrench split into a
    measured half and an estimated rest gives the rest back; one row drops the row axis."""
    tw = Pin(BIPED)
    frames, points = SOLES[:1], [(0.0, 0.0, 0.0)]
    pose, twist, dtwist, q, qd, qdd, tau, W, _pq, _pv, _a = _motion(tw, 4, frames, points, ["free"])
    m = tw.model
    slot = m.link_names.index("left_shank") + 1
    res0 = rnea.contact_wrenches(
        m,
        q,
        qd,
        qdd,
        base=(pose, twist, dtwist),
        contacts=["s=left_sole_link"],
        active=np.ones((6, 1)),
    )
    fext = np.zeros((6, m.n + 1, 6))
    half = W[:, 0] / 2
    fext[:, slot, :3] = half[:, :3] + np.cross(res0.points[:, 0], half[:, 3:])
    fext[:, slot, 3:] = half[:, 3:]
    res = rnea.contact_wrenches(
        m,
        q,
        qd,
        qdd,
        base=(pose, twist, dtwist),
        contacts=["s=left_sole_link"],
        fext=fext,
        active=np.ones((6, 1)),
    )
    assert _rel(res.wrenches[:, 0], half) < 1e-8
    assert _rel(res.tau, tau) < 1e-8
    one = rnea.contact_wrenches(
        m,
        q[2],
        qd[2],
        qdd[2],
        base=(pose[2], twist[2], dtwist[2]),
        contacts=["s=left_sole_link"],
        active=[True],
    )
    assert one.wrenches.shape == (1, 6)
    assert one.tau.shape == (m.n,)
    np.testing.assert_allclose(one.wrenches, res0.wrenches[2], rtol=1e-12, atol=1e-12)


def test_friction_cone_flags_rows():
    """A point contact whose only wrench that meets the base equations is outside its
    friction cone (here mu 0: any tangential force) flags the row: the force stays in the
    cone (normal to the foot) and a residual remains; with mu 0.6 (the truth's cone is
    0.5) the rows are explained."""
    tw = Pin(QUAD)
    pose, twist, dtwist, q, qd, qdd, _tau, W, pq, _pv, _a = _motion(
        tw, 9, FEET[:1], [(0, 0, 0)], ["point"]
    )
    base = rnea.BaseState(pose, twist, dtwist)
    act = np.ones((6, 1), bool)

    def solve(mu):
        contact = Contact("f", FEET[0], kind="point", mu=mu)
        return rnea.contact_wrenches(
            tw.model, q, qd, qdd, base=base, contacts=[contact], active=act
        )

    loose, tight = solve(0.6), solve(0.0)
    assert loose.ok.all()
    assert _rel(loose.wrenches, W) < 1e-8
    assert not tight.ok.any()
    assert (np.linalg.norm(tight.residual, axis=1) > 1e-3).all()
    for r in range(6):
        ((_, R),) = tw.points(pq[r], FEET[:1], [(0, 0, 0)])[0]
        local = R.T @ tight.wrenches[r, 0, 3:]
        np.testing.assert_allclose(local[:2], 0, atol=1e-9 * abs(local[2]) + 1e-12)


@pytest.mark.parametrize(
    ("call", "fragment"),
    [
        (lambda m: dict(contacts=["x=FL_fot"]), "did you mean 'FL_foot'"),
        (lambda m: dict(contacts=["x=FL_foot:1,2"]), "x,y,z"),
        (lambda m: dict(contacts=["FL_foot"]), "NAME=LINK"),
        (lambda m: dict(contacts=["a=FL_foot", "a=FR_foot"]), "given twice"),
        (lambda m: dict(contacts=["a=FL_foot"], weights=[0.0]), "positive"),
        (lambda m: dict(contacts=["a=FL_foot"], active=np.ones((3, 2))), "shape"),
    ],
)
def test_bad_input_is_one_line(call, fragment):
    m = rnea.load_robot(str(QUAD), floating=True)
    z = np.zeros((2, m.n))
    with pytest.raises(rnea.RneaError, match=fragment):
        rnea.contact_wrenches(m, z, z, z, base=None, **call(m))


def test_fixed_base_is_refused():
    m = rnea.load_robot("ur5")
    z = np.zeros((2, m.n))
    with pytest.raises(rnea.RneaError, match="floating base"):
        rnea.contact_wrenches(m, z, z, z, base=None, contacts=["a=wrist_3_link"])
    with pytest.raises(rnea.RneaError, match="surface"):
        Contact("a", "b", kind="surface")
    with pytest.raises(rnea.RneaError, match="x0 < x1"):
        Contact("a", "b", kind="surface", sole=(0.1, 0.0, -1, 1))


def _sole_wrench(rng, R, sole, inside=True):
    """A sole's wrench (m about the point, f) in {0}: a force in the cone of mu 0.4, its
    centre of pressure inside the rectangle ``sole`` (or outside it, along x), a small yaw
    moment."""
    x0, x1, y0, y1 = sole
    fn = rng.uniform(100, 300)
    f = np.r_[rng.uniform(-0.25, 0.25, 2) * fn, fn]
    px = rng.uniform(x0 + 0.2 * (x1 - x0), x1 - 0.2 * (x1 - x0)) if inside else x1 + 0.05
    py = rng.uniform(y0 + 0.2 * (y1 - y0), y1 - 0.2 * (y1 - y0))
    m = np.cross([px, py, 0.0], f)
    m[2] += rng.uniform(-0.01, 0.01) * fn * (x1 - x0)
    return np.r_[R @ m, R @ f]


@pytest.mark.parametrize("inside", [True, False])
def test_sole_as_a_surface_contact(inside):
    """A sole as a surface contact (its rectangle, mu 0.7): a wrench whose centre of
    pressure is inside is the unique one and recovered with the torques; one whose centre
    of pressure is outside flags every row (contact_ok False, a residual left) and the
    wrench found keeps its centre of pressure on the rectangle."""
    tw = Pin(BIPED)
    sole = (-0.05, 0.12, -0.04, 0.05)
    rng = np.random.default_rng(17)
    m = tw.model
    N = 5
    rows = []
    for _ in range(N):
        quat = rng.standard_normal(4)
        pose = np.r_[rng.uniform(-1, 1, 3), quat / np.linalg.norm(quat)]
        twist, q, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, m.n), rng.uniform(-1, 1, m.n)
        tau = rng.uniform(-5, 5, m.n)
        pq, pv = tw.q(pose, q), tw.v(twist, qd)
        ((_, R),) = tw.points(pq, SOLES[:1], [(0, 0, 0)])[0]
        W = _sole_wrench(rng, R, sole, inside)
        dtwist, qdd = tw.split(tw.aba(pq, pv, tau, SOLES[:1], [(0, 0, 0)], [W]))
        rows.append((pose, twist, dtwist, q, qd, qdd, tau, W, R))
    pose, twist, dtwist, q, qd, qdd, tau, W, R = (np.array(x) for x in zip(*rows))
    contact = Contact("ls", SOLES[0], kind="surface", sole=sole)
    res = rnea.contact_wrenches(
        m, q, qd, qdd, base=(pose, twist, dtwist), contacts=[contact], active=np.ones((N, 1))
    )
    if inside:
        assert res.ok.all()
        assert _rel(res.wrenches[:, 0], W) < 1e-8
        assert _rel(res.tau, tau) < 1e-8
        return
    assert not res.ok.any()
    assert (np.linalg.norm(res.residual, axis=1) > 1e-3).all()
    for r in range(N):
        mm = R[r].T @ res.wrenches[r, 0, :3]
        ff = R[r].T @ res.wrenches[r, 0, 3:]
        cop = np.r_[-mm[1], mm[0]] / ff[2]
        assert sole[0] - 1e-9 <= cop[0] <= sole[1] + 1e-9
        assert sole[2] - 1e-9 <= cop[1] <= sole[3] + 1e-9


WALKER = Path(__file__).parent / "data" / "walker_contacts.xml"


def _simulate_walker(steps=400):
    """MuJoCo's walker (tests/data/walker_contacts.xml) standing on its right foot under a
    PD controller, its left leg lifted: per step the state before it (qpos, qvel), the
    acceleration and actuator forces mj_step computed there, and each foot body's contact
    wrench (mj_contactForce summed per body, (m, f) about {0}'s origin) and contact count."""
    mujoco = pytest.importorskip("mujoco")
    mm = mujoco.MjModel.from_xml_path(str(WALKER))
    d = mujoco.MjData(mm)
    ref = np.array([-0.5, 0.0, 1.0, -0.5, 0.05, 0.0, 0.1, -0.05])
    d.qpos[7:] = ref
    mujoco.mj_forward(mm, d)
    g = mm.geom("right_sole").id
    R, c, s = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], mm.geom_size[g]
    low = min((c + R @ (s * [x, y, z]))[2] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1))
    d.qpos[2] -= low - 0.0005  # the right sole just touches the floor
    mujoco.mj_forward(mm, d)
    feet = [mm.body("left_foot").id, mm.body("right_foot").id]
    kp, kd = np.tile([300.0, 300, 200, 40], 2), np.tile([8.0, 8, 4, 0.4], 2)
    rows = []
    for _ in range(steps):
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        d.ctrl[:] = kp * (ref - d.qpos[7:]) - kd * d.qvel[6:]
        mujoco.mj_step(mm, d)
        W, count = body_wrenches(contact_loads(mujoco, mm, d, feet), 2)
        rows.append((qpos, qvel, d.qacc.copy(), d.qfrc_actuator.copy(), W, count))
    return [np.array(x) for x in zip(*rows)]


def test_mujoco_walker_contact_wrenches_and_torques():
    """MuJoCo's walker with contacts on: where only the right foot touches (a determined
    contact set: one free 6-D wrench), rnea's wrench of that foot is MuJoCo's summed
    contact wrench, and its joint torques are qfrc_actuator (the issue's margin is 2 % of
    the body weight RMS; they agree to rounding, 1e-9 of it, as MuJoCo's rows satisfy
    M qacc + c = qfrc_actuator + J^T f exactly)."""
    qpos, qvel, qacc, actuator, W, count = _simulate_walker()
    model = rnea.load_robot(str(WALKER))
    res = check_right_sole(model, qpos, qvel, qacc, actuator, W, count)
    assert np.abs(res.wrenches[:, 0]).max() == 0  # the left foot never touches


def test_mimic_joints_on_a_floating_base():
    """A floating chain with mimic joints (the user's coordinates differ from the kernel's):
    the motion from rnea's forward dynamics (ABA) with a known wrench on the last link and
    known torques; contact_wrenches gives both back (one free contact: unique)."""
    d = rnea.load_robot(str(DATA / "mimic_chain.urdf"), floating=True).to_dict()
    d["base_link"] = {"name": "base", "mass": 2.0, "inertia": [0.1, 0.2, 0.3]}
    model = rnea.from_dict(d, "heavy.yaml")
    c = model.coordinates
    assert not c.trivial
    rng = np.random.default_rng(8)
    N = 4
    q, qd = rng.uniform(-1, 1, (N, c.nq)), rng.uniform(-1, 1, (N, c.nv))
    quat = rng.standard_normal((N, 4))
    pose = np.c_[rng.uniform(-1, 1, (N, 3)), quat / np.linalg.norm(quat, axis=1, keepdims=True)]
    twist = rng.uniform(-1, 1, (N, 6))
    tau = np.c_[np.zeros((N, 6)), rng.uniform(-3, 3, (N, c.nv))]
    link = model.link_names[-1]
    point = np.array([0.02, -0.01, 0.03])
    T = rnea.frame_placements(model, q, link, base=rnea.BaseState(pose))
    p = T[:, :3, 3] + T[:, :3, :3] @ point
    W = rng.uniform(-5, 5, (N, 6))
    fext = np.zeros((N, model.n + 1, 6))
    fext[:, model.n, :3] = W[:, :3] + np.cross(p, W[:, 3:])
    fext[:, model.n, 3:] = W[:, 3:]
    acc = rnea.forward_dynamics(model, q, qd, tau, base=rnea.BaseState(pose, twist), fext=fext)
    base = rnea.BaseState(pose, twist, acc[:, :6])
    res = rnea.contact_wrenches(
        model, q, qd, acc[:, 6:], base=base, contacts=[Contact("tip", link, tuple(point))],
        active=np.ones((N, 1)),
    )  # fmt: skip
    assert res.ok.all()
    assert _rel(res.wrenches[:, 0], W) < 1e-8
    assert _rel(res.tau, tau[:, 6:]) < 1e-8
