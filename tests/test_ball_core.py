"""Inverse dynamics of a robot with ball joints maps its rows inside the compiled core
(rnea.kernel.core.coordinate_map with balls): the positioning angles are numpy's arctan2 of
the arguments the core computes as rnea.model.ball.angles does, the velocity joints' rows
(w, dw less the velocity product) are staged into the lanes, and the recursion skips the
terms that are zero by construction (still positioning joints, velocity joints at angle 0
whose transform is the identity, massless virtual links). So the bits are those of the
numpy map around the kernel (Coordinates.kernel_rows, the kernel, reduced.forces), with
loads, tip wrenches, gravity vectors, a floating base and joint terms, on every thread
count, lane position and batch split; with a Coulomb term 1e-13 relative (libm's tanh in
the core, numpy's in the map). The Python reference kernel (compiled=False) is the
independent check, to 1e-13 relative.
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
def test_the_cores_ball_map_gives_the_bits_of_the_numpy_map(name):
    model, kw = _case(name)
    assert core.coordinate_map(model).balls == len(model.coordinates.balls) > 0
    q, qd, qdd = _rows(model, 149, 3)
    ftip = kw.pop("ftip", None)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, **kw)
    ref = _numpy_map(model, q, qd, qdd, ftip, **kw)
    if name == "coulomb":  # libm's tanh in the core, numpy's in the map
        assert _close(tau, ref)
    else:
        np.testing.assert_array_equal(tau, ref)
    # The independent check: the Python reference kernel on the numpy map.
    py = rnea.inverse_dynamics(model, q, qd, qdd, ftip, compiled=False, **kw)
    assert _close(tau, py)


def test_the_angles_are_those_of_ball_angles():
    """The core's atan2 arguments give ball.angles's bits, at gimbal lock and for a zero
    quaternion too; without a locked row in the call, the same with one row at a time."""
    from rnea.model import ball

    model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
    c = model.coordinates
    q, _, _ = _rows(model, 40, 5)
    cmap = core.coordinate_map(model)
    quats = np.stack([q[:, b.q0 : b.q0 + 4] for b in c.balls], axis=1)
    np.testing.assert_array_equal(core.ball_angles(cmap, q), ball.angles(quats))
    free = q[3:]
    np.testing.assert_array_equal(
        core.ball_angles(cmap, free), ball.angles(quats[3:])
    )  # fmt: skip
    R = ball.rotation(quats[1:2, 0])[0]
    a, b, g = core.ball_angles(cmap, q)[1, 0]
    Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    Rz = np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])
    np.testing.assert_allclose(Rx @ Ry @ Rz, R, rtol=0, atol=1e-15)


def test_bits_do_not_depend_on_threads_lanes_or_batches():
    model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
    q, qd, qdd = _rows(model, 67, 9)
    # No locked row: a row's bits then do not depend on the rows beside it.
    q[1:3] = q[5:7]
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
    K = core.model(reduced.kernel_model(model))
    cmap = core.coordinate_map(model)
    N = 2
    rows = (np.zeros((N, 13)), np.zeros((N, 10)), np.zeros((N, 10)))
    ends = (model.vdot0, np.zeros((1, 6)), None)
    dump = (np.empty((1, 1, 1)),) * 4
    with pytest.raises(ValueError, match="needs angles"):
        K.newton_euler(*rows, *ends, np.empty((N, 10)), *dump, False, 1, coordinates=cmap)


def test_every_instruction_set_gives_the_same_bits():
    """The atan2 arguments and the recursion on each instruction set the CPU runs, a
    locked row included (the division branch)."""
    from rnea.kernel import _core

    model = rnea.load_robot(str(DATA / "ball_humanoid.xml"))
    q, qd, qdd = _rows(model, 45, 13)
    ref = _numpy_map(model, q, qd, qdd)
    chosen = _core.isa()
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            np.testing.assert_array_equal(rnea.inverse_dynamics(model, q, qd, qdd), ref)
    finally:
        _core._use_isa(chosen)


def test_balls_beside_a_mimic_joint_and_joint_terms():
    """A mimic joint after a ball (its q and v columns differ), viscous friction on its
    master and armature on it: the bits of the numpy map, the mimic's own torque too."""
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
    np.testing.assert_array_equal(tau, reduced.forces(model, tau_k))
    np.testing.assert_array_equal(own, tau_k[:, [m.joint for m in c.mimics]])
    assert _close(tau, rnea.inverse_dynamics(model, q, qd, qdd, compiled=False))
