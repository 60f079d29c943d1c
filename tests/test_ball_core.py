"""Inverse dynamics of a robot with ball joints maps its rows inside the compiled core
(rnea.kernel.core.coordinate_map with balls): the positioning joints take sin and cos of
their angles straight from the quaternion's rotation (no angles, no atan2), the velocity
joints' rows (w, dw less the velocity product) are staged into the lanes, and the
recursion skips the terms that are zero by construction (still positioning joints,
velocity joints at angle 0 whose transform is the identity, massless virtual links). The
numpy map around the kernel (Coordinates.kernel_rows, the kernel, reduced.forces) and the
Python reference kernel (compiled=False) agree to 1e-13 relative, with loads, tip
wrenches, gravity vectors, a floating base and joint terms; the core's bits are the same on
every thread count, lane position, batch split and instruction set.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from floating_models import random_pose

import rnea
from rnea.kernel import core, reduced

DATA = Path(__file__).resolve().parent / "data"
TOL = 1e-13


def _close(a, b, tol=TOL):
    return np.abs(a - b).max() / max(1.0, np.abs(b).max()) <= tol


def _rows(model, N, seed):
    """Rows with quaternions of any norm, a zero one, and one at gimbal lock (b = pi/2
    exactly: R's third column (1, 0, 0), h = 0)."""
    rng = np.random.default_rng(seed)
    c = model.coordinates
    q, qd, qdd = (rng.uniform(-1.5, 1.5, size=(N, w)) for w in (c.nq, c.nv, c.nv))
    b = c.balls[0].q0
    q[1, b : b + 4] = [1.0, 0.0, 1.0, 0.0]
    q[2, b : b + 4] = 0.0
    return q, qd, qdd


def _numpy_map(model, q, qd, qdd, ftip=None, **kw):
    """The map in numpy around the compiled kernel on the kernel tree."""
    c = model.coordinates
    tau_k = rnea.inverse_dynamics(
        reduced.kernel_model(model), *c.kernel_rows(q, qd, qdd), ftip, **kw
    )
    return reduced.forces(model, tau_k)


def _floating_ball_arm():
    """A ball joint between two hinges on a floating base, its centre off the link origin
    and its link turned (tests/test_compiled.py's)."""
    eye = np.eye(4).tolist()
    return rnea.from_dict({
        "name": "ball-arm", "base": "floating",
        "base_link": {"mass": 3.0, "inertia": [0.2, 0.3, 0.4], "com": [0.1, 0, 0]},
        "links": [
            {"name": "l1", "joint": "j1", "M": eye, "A": [0, 0, 1, 0, 0, 0], "mass": 1.0,
             "inertia": [0.1, 0.2, 0.3]},
            {"name": "l2", "joint": "sh", "type": "ball", "center": [0.05, 0, -0.2],
             "M": [[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1]], "mass": 2.0,
             "inertia": [0.1, 0.2, 0.3]},
            {"name": "l3", "joint": "j3",
             "M": [[1, 0, 0, 0.3], [0, 1, 0, 0], [0, 0, 1, 0.7], [0, 0, 0, 1]],
             "A": [0, 1, 0, 0, 0, 0.2], "mass": 1.0, "inertia": [0.1, 0.2, 0.3]},
        ],
    }, "ball-arm.yaml")  # fmt: skip


def _with_terms(model, coulomb: bool):
    """Armature, viscous friction and an offset on every scalar joint (a ball takes none),
    and asymmetric Coulomb friction with ``coulomb``."""
    d = model.to_dict()
    for k, link in enumerate(d["links"]):
        if link.get("type") == "ball":
            continue
        link.update(armature=0.01 * (k + 1), viscous=0.2 - 0.02 * k, offset=0.05 * (k - 1))
        if coulomb:
            link.update(coulomb_pos=0.3, coulomb_neg=0.1 + 0.02 * k, coulomb_velocity=0.5)
    return rnea.from_dict(d, "terms.yaml")


def _case(name):
    """(model, keyword arguments of inverse_dynamics) for each case, N = 149 rows."""
    rng = np.random.default_rng(len(name))
    N = 149
    if name == "floating":
        model = _floating_ball_arm()
        base = rnea.BaseState(random_pose(rng, N), rng.normal(size=(N, 6)), rng.normal(size=6))
        return model, {"base": base, "fext": rng.normal(size=(model.n + 1, 6))}
    if name == "humanoid":
        model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
        return model, {"gravity": np.array([0.3, -0.2, -9.7]), "ftip": rng.normal(size=(N, 6))}
    model = rnea.load_robot(str(DATA / "ball_chain.xml"))
    if name in ("terms", "coulomb"):
        model = _with_terms(model, name == "coulomb")
    return model, {"fext": rng.normal(size=(N, model.n, 6)), "gravity": False}


CASES = ["chain", "humanoid", "floating", "terms", "coulomb"]


@pytest.mark.parametrize("name", CASES)
def test_the_cores_ball_map_agrees_with_the_numpy_map(name):
    model, kw = _case(name)
    assert core.coordinate_map(model).balls == len(model.coordinates.balls) > 0
    q, qd, qdd = _rows(model, 149, 3)
    ftip = kw.pop("ftip", None)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, **kw)
    # sin and cos from R in the core, of ball.angles's atan2 in the numpy map
    assert _close(tau, _numpy_map(model, q, qd, qdd, ftip, **kw))
    # The independent check: the Python reference kernel on the numpy map.
    py = rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=False, **kw)
    assert _close(tau, py)


def test_the_sines_and_cosines_are_those_of_ball_angles():
    """The core's sin and cos of the positioning angles: those of ball.angles to rounding
    (at gimbal lock and for a zero quaternion too), unit pairs, and the product of the three
    rotations is the quaternion's R; a row's values do not depend on the rows beside it."""
    from rnea.model import ball

    model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
    c = model.coordinates
    q, _, _ = _rows(model, 40, 5)
    q[3, c.balls[1].q0 : c.balls[1].q0 + 4] = [1.0, 0.0, -1.0, 0.0]  # b = -pi/2
    cmap = core.coordinate_map(model)
    quats = np.stack([q[:, b.q0 : b.q0 + 4] for b in c.balls], axis=1)
    S, C = core.ball_sincos(cmap, q)
    angles = ball.angles(quats)
    np.testing.assert_allclose(S, np.sin(angles), rtol=0, atol=1e-15)
    np.testing.assert_allclose(C, np.cos(angles), rtol=0, atol=1e-15)
    np.testing.assert_allclose(S * S + C * C, 1.0, rtol=0, atol=1e-15)
    R = ball.rotation(quats.reshape(-1, 4)).reshape(*quats.shape[:2], 3, 3)
    sa, sb, sg = np.moveaxis(S, -1, 0)
    ca, cb, cg = np.moveaxis(C, -1, 0)
    o, z = np.ones_like(sa), np.zeros_like(sa)
    Rx = np.stack([o, z, z, z, ca, -sa, z, sa, ca], -1).reshape(*sa.shape, 3, 3)
    Ry = np.stack([cb, z, sb, z, o, z, -sb, z, cb], -1).reshape(*sa.shape, 3, 3)
    Rz = np.stack([cg, -sg, z, sg, cg, z, z, z, o], -1).reshape(*sa.shape, 3, 3)
    np.testing.assert_allclose(Rx @ Ry @ Rz, R, rtol=0, atol=1e-15)
    for lo, hi in ((1, 2), (3, 4), (2, 9)):
        part = core.ball_sincos(cmap, q[lo:hi])
        np.testing.assert_array_equal(part[0], S[lo:hi])
        np.testing.assert_array_equal(part[1], C[lo:hi])


def test_bits_do_not_depend_on_threads_lanes_or_batches():
    model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
    q, qd, qdd = _rows(model, 67, 9)
    one = rnea.inverse_dynamics(model, q, qd, qdd, threads=1)
    np.testing.assert_array_equal(rnea.inverse_dynamics(model, q, qd, qdd, threads=3), one)
    for lo, hi in ((0, 1), (5, 6), (13, 41), (66, 67)):
        part = rnea.inverse_dynamics(model, q[lo:hi], qd[lo:hi], qdd[lo:hi], threads=1)
        np.testing.assert_array_equal(part, one[lo:hi])


def test_the_map_checks_its_balls():
    from rnea.kernel import _core

    model = rnea.load_robot(str(DATA / "ball_chain.xml"))
    c = model.coordinates
    index = [np.ascontiguousarray(x, dtype=np.int32) for x in (c.source, c.carrier, c.vsource)]
    balls = np.array([(b.q0, b.v0, *b.kernel) for b in c.balls], dtype=np.int32)
    _core.CoordinateMap(index[0], c.scale, None, index[1], vsource=index[2], balls=balls, nq=13)
    bad = balls.copy()
    bad[0, 0] = 12  # a quaternion past the 13 q columns
    with pytest.raises(ValueError, match="columns out of range"):
        _core.CoordinateMap(index[0], c.scale, None, index[1], vsource=index[2], balls=bad, nq=13)
    swapped = balls.copy()
    swapped[0, 2:] = swapped[0, [7, 3, 4, 5, 6, 2]]  # the velocity joints must carry
    with pytest.raises(ValueError, match=r"carrier|carry"):
        _core.CoordinateMap(
            index[0], c.scale, None, index[1], vsource=index[2], balls=swapped, nq=13
        )


def test_every_instruction_set_gives_the_same_bits():
    """The sines and cosines and the recursion on each instruction set the CPU runs, a
    locked row and a zero quaternion included (the second pass)."""
    from rnea.kernel import _core

    model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
    q, qd, qdd = _rows(model, 45, 13)
    ref = rnea.inverse_dynamics(model, q, qd, qdd)
    assert _close(ref, _numpy_map(model, q, qd, qdd))
    cmap = core.coordinate_map(model)
    S, C = core.ball_sincos(cmap, q)
    chosen = _core.isa()
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            np.testing.assert_array_equal(rnea.inverse_dynamics(model, q, qd, qdd), ref)
            for a, b in zip(core.ball_sincos(cmap, q), (S, C)):
                np.testing.assert_array_equal(a, b)
    finally:
        _core._use_isa(chosen)


def test_balls_beside_a_mimic_joint_and_joint_terms():
    """A mimic joint after a ball (its q and v columns differ), viscous friction on its
    master and armature on it: the numpy map's to 1e-13, the mimic's own torque too."""
    frame = [[1, 0, 0, 0.2], [0, 1, 0, 0], [0, 0, 1, 0.3], [0, 0, 0, 1]]
    model = rnea.from_dict({
        "name": "mix", "links": [
            {"name": "l1", "joint": "sh", "type": "ball", "center": [0.05, 0, -0.2],
             "M": [[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1]], "mass": 2.0,
             "inertia": [0.1, 0.2, 0.3]},
            {"name": "l2", "joint": "j2", "M": frame, "A": [0, 1, 0, 0, 0, 0.2], "mass": 1.0,
             "inertia": [0.1, 0.2, 0.3], "viscous": 0.3},
            {"name": "l3", "joint": "j3", "M": frame, "A": [1, 0, 0, 0, 0, 0], "mass": 0.7,
             "inertia": [0.1, 0.2, 0.3], "armature": 0.02,
             "mimic": {"joint": "j2", "multiplier": -1.5, "offset": 0.2}},
            {"name": "l4", "joint": "wr", "type": "ball", "M": frame, "mass": 0.4,
             "inertia": [0.01, 0.02, 0.03]},
        ],
    }, "mix.yaml")  # fmt: skip
    c = model.coordinates
    assert (c.nq, c.nv, len(c.mimics), len(c.balls)) == (9, 7, 1, 2)
    q, qd, qdd = _rows(model, 77, 21)
    tau, own = rnea.inverse_dynamics(model, q, qd, qdd, mimic_torques=True)
    tau_k = rnea.inverse_dynamics(reduced.kernel_model(model), *c.kernel_rows(q, qd, qdd))
    assert _close(tau, reduced.forces(model, tau_k))
    assert _close(own, tau_k[:, [m.joint for m in c.mimics]])
    assert _close(tau, rnea.inverse_dynamics(model, q, qd, qdd, compiled=False))


@pytest.mark.parametrize("name", ["terms", "floating"])
def test_newton_euler_maps_its_rows_as_inverse_dynamics(name):
    """rnea.newton_euler (and so rnea torques --dump-dir) on ball joints: the core's map,
    so its tau is inverse dynamics's of the rigid bodies bit for bit; every quantity the
    Python reference kernel's on the numpy map to 1e-13."""
    model, kw = _case(name)
    q, qd, qdd = _rows(model, 149, 7)
    r = rnea.newton_euler(model, q, qd, qdd, **kw)
    rigid = rnea.from_dict(
        {**model.to_dict(), "links": [
            {k: v for k, v in link.items() if k not in ("armature", "viscous", "offset")}
            for link in model.to_dict()["links"]
        ]}, "rigid.yaml",
    )  # fmt: skip
    np.testing.assert_array_equal(r.tau, rnea.inverse_dynamics(rigid, q, qd, qdd, **kw))
    np.testing.assert_array_equal(reduced.forces(model, r.kernel_tau), r.tau)
    py = rnea.newton_euler(model, q, qd, qdd, compiled=False, **kw)
    for field in ("tau", "kernel_tau", "T", "V", "Vdot", "F"):
        assert _close(getattr(r, field), getattr(py, field)), field
    if name == "terms":  # one row: (n,) kernel torques, that row's
        one = rnea.newton_euler(model, q[5], qd[5], qdd[5], fext=kw["fext"][5], gravity=False)
        np.testing.assert_array_equal(one.kernel_tau, r.kernel_tau[5])
