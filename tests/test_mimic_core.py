"""Inverse dynamics of a robot with mimic joints maps its rows inside the compiled core
(rnea.kernel.core.coordinate_map): the kernel rows q_k = a q[src] + b are staged straight
into the lanes and the torques stored as P^T tau_k, in the order of the numpy map around
the kernel (Coordinates.kernel_rows, the kernel on those rows, reduced.forces). So the bits
are that map's, with loads, tip wrenches, gravity vectors, a floating base, joint terms and
the mimics' own torques, on every thread count, lane position, batch split and instruction
set; with a Coulomb term (libm's tanh in the core, numpy's in the map) 1e-13 relative. The
Python reference kernel (compiled=False) is the independent check, to 1e-13 relative.
"""

from __future__ import annotations

import numpy as np
import pytest
from floating_models import ROBOTS, random_pose
from test_mimic import CHAIN

import rnea
from rnea.kernel import _core, core, reduced

#: Max |a - b| / max(1, max |b|), the tolerance of tests/test_compiled.py.
TOL = 1e-13


def _close(a, b, tol=TOL):
    return np.abs(a - b).max() / max(1.0, np.abs(b).max()) <= tol


def _rows(model, N, seed):
    rng = np.random.default_rng(seed)
    c = model.coordinates
    return tuple(rng.uniform(-1.5, 1.5, size=(N, w)) for w in (c.nq, c.nv, c.nv))


def _numpy_map(model, q, qd, qdd, ftip=None, **kw):
    """The map in numpy around the compiled kernel on the kernel tree: (tau_u, own)."""
    c = model.coordinates
    tau_k = rnea.inverse_dynamics(
        reduced.kernel_model(model), *c.kernel_rows(q, qd, qdd), ftip, **kw
    )
    o = 6 if model.floating else 0
    return reduced.forces(model, tau_k), tau_k[:, [o + m.joint for m in c.mimics]]


def _with_terms(model, coulomb: bool):
    """Armature, viscous friction and an offset on every joint (mimics too), and
    asymmetric Coulomb friction with ``coulomb``."""
    d = model.to_dict()
    for k, link in enumerate(d["links"]):
        link.update(armature=0.01 * (k + 1), viscous=0.2 - 0.02 * k, offset=0.05 * (k - 3))
        if coulomb:
            link.update(coulomb_pos=0.3, coulomb_neg=0.1 + 0.02 * k, coulomb_velocity=0.5)
    return rnea.from_dict(d, "terms.yaml")


def _case(name):
    """(model, keyword arguments of inverse_dynamics) for each case."""
    rng = np.random.default_rng(len(name))
    if name == "pr2":
        path = ROBOTS / "pr2_description" / "urdf" / "pr2.urdf"
        if not path.exists():
            pytest.skip("needs example-robot-data's PR2 (pip install pin)")
        model = rnea.load_robot(str(path))  # viscous friction on its joints
        return model, {"gravity": np.array([0.3, -0.2, -9.7])}
    if name == "floating":
        model = rnea.load_robot(CHAIN, floating=True)
        N = 149
        base = rnea.BaseState(random_pose(rng, N), rng.normal(size=(N, 6)), rng.normal(size=6))
        return model, {"base": base, "fext": rng.normal(size=(model.n + 1, 6))}
    model = rnea.load_robot(CHAIN)
    if name in ("terms", "coulomb"):
        model = _with_terms(model, name == "coulomb")
    return model, {"fext": rng.normal(size=(149, model.n, 6)), "gravity": False}


CASES = ["chain", "floating", "terms", "coulomb", "pr2"]


@pytest.mark.parametrize("name", CASES)
def test_the_cores_map_gives_the_bits_of_the_numpy_map(name):
    model, kw = _case(name)
    assert model.coordinates.mimics
    assert not model.coordinates.balls
    N = 149  # two whole lanes of 72 and a remainder
    q, qd, qdd = _rows(model, N, seed=3)
    ftip = np.random.default_rng(4).normal(size=(N, 6))
    tau, own = rnea.inverse_dynamics(model, q, qd, qdd, ftip, mimic_torques=True, **kw)
    ref, ref_own = _numpy_map(model, q, qd, qdd, ftip, **kw)
    if name == "coulomb":  # libm's tanh against numpy's
        assert _close(tau, ref)
        assert _close(own, ref_own)
    else:
        np.testing.assert_array_equal(tau, ref)
        np.testing.assert_array_equal(own, ref_own)
    # The Python reference kernel (the map in numpy around it).
    slow, slow_own = rnea.inverse_dynamics(
        model, q, qd, qdd, ftip, mimic_torques=True, compiled=False, **kw
    )
    assert _close(tau, slow)
    assert _close(own, slow_own)
    # out, one row, and no rows.
    out = np.empty_like(tau)
    assert rnea.inverse_dynamics(model, q, qd, qdd, ftip, out=out, **kw) is out
    np.testing.assert_array_equal(out, tau)
    if "base" not in kw and np.ndim(kw.get("fext")) < 3:
        one = rnea.inverse_dynamics(model, q[5], qd[5], qdd[5], ftip[5], **kw)
        np.testing.assert_array_equal(one, tau[5])
    if "base" not in kw:
        none = rnea.inverse_dynamics(model, q[:0], qd[:0], qdd[:0], **{**kw, "fext": None})
        assert none.shape == (0, tau.shape[1])


def test_the_same_bits_on_every_thread_count_lane_split_and_instruction_set():
    model, kw = _case("floating")
    N = 149
    q, qd, qdd = _rows(model, N, seed=5)
    base = kw["base"]

    def torques(rows, threads):
        b = rnea.BaseState(*(x[rows] for x in (base.pose, base.twist)), base.dtwist)
        args = (q[rows], qd[rows], qdd[rows])
        return rnea.inverse_dynamics(
            model, *args, base=b, fext=kw["fext"], threads=threads, mimic_torques=True
        )

    whole = torques(slice(None), 1)
    chosen = _core.isa()
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            for threads in (1, 2, 3):
                got = torques(slice(None), threads)
                assert all(np.array_equal(a, b) for a, b in zip(got, whole)), (isa, threads)
            # Other lane positions: rows 7.. in lane 0, and each of some rows alone.
            got = torques(slice(7, None), 2)
            assert all(np.array_equal(a, b[7:]) for a, b in zip(got, whole)), isa
            for r in (0, 71, 72, 148):
                got = torques(slice(r, r + 1), 1)
                assert all(np.array_equal(a, b[r : r + 1]) for a, b in zip(got, whole)), isa
    finally:
        _core._use_isa(chosen)


def test_the_map_is_made_once_and_checked():
    model = rnea.load_robot(CHAIN)
    c = model.coordinates
    cmap = core.coordinate_map(model)
    assert core.coordinate_map(model) is cmap
    assert (cmap.n, cmap.nu, cmap.mimics) == (c.n, c.nv, len(c.mimics))
    source, carrier = (np.ascontiguousarray(x, dtype=np.int32) for x in (c.source, c.carrier))
    with pytest.raises(ValueError, match="carrier"):
        _core.CoordinateMap(source, c.scale, None, carrier[::-1].copy())
    with pytest.raises(ValueError, match="source"):
        _core.CoordinateMap(source + 9, c.scale, None, carrier)
    with pytest.raises(ValueError, match="all four"):
        _core.CoordinateMap(source, c.scale, None, carrier, model.armature)
    K = reduced.kernel_model(model)
    cm = core.model(K)
    N, nv, n = 3, c.nv, c.n
    rows = (np.zeros((N, nv)),) * 3
    ends = (K.vdot0, np.zeros((1, 6)), None)
    dump = (np.empty((1, 1, 1)),) * 4
    cm.newton_euler(*rows, *ends, np.empty((N, nv)), *dump, False, 1, coordinates=cmap)
    with pytest.raises(ValueError, match="q must be"):  # the kernel's width is not the map's
        cm.newton_euler(*(np.zeros((N, n)),) * 3, *ends, np.empty((N, nv)), *dump, False, 1,
                        coordinates=cmap)  # fmt: skip
    with pytest.raises(ValueError, match="tau must be"):
        cm.newton_euler(*rows, *ends, np.empty((N, n)), *dump, False, 1, coordinates=cmap)
    with pytest.raises(ValueError, match="own must be"):
        cm.newton_euler(*rows, *ends, np.empty((N, nv)), *dump, False, 1, coordinates=cmap,
                        own=np.empty((N, 1)))  # fmt: skip
    with pytest.raises(ValueError, match="own and kernel_tau need a coordinate map"):
        cm.newton_euler(*(np.zeros((N, n)),) * 3, *ends, np.empty((N, n)), *dump, False, 1,
                        own=np.empty((N, 4)))  # fmt: skip
    with pytest.raises(ValueError, match="own and kernel_tau need a coordinate map"):
        cm.newton_euler(*(np.zeros((N, n)),) * 3, *ends, np.empty((N, n)), *dump, False, 1,
                        kernel_tau=np.empty((N, n)))  # fmt: skip
    other = core.model(rnea.load_robot("ur5"))
    with pytest.raises(ValueError, match="another model"):
        other.newton_euler(*rows, *ends, np.empty((N, nv)), *dump, False, 1, coordinates=cmap)
    ball = core.coordinate_map(rnea.load_robot(str(CHAIN.parents[1] / "ball_chain.xml")))
    assert (ball.n, ball.nu, ball.mimics, ball.balls) == (19, 10, 0, 3)
