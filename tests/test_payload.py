"""--payload MASS[:x,y,z] and --gravity X,Y,Z (rnea.with_payload, rnea.with_gravity): the
planar 2R arm's closed form with the payload as another point mass, Pinocchio with the
payload's inertia added to the tip joint's body, and the command line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import assert_one_line_error, invoke, planar_2r_closed_form, read_csv, write_csv

import rnea

try:
    import pinocchio as pin
except ImportError:  # test-only dependency (pip package `pin`)
    pin = None

UR5 = Path(__file__).parent / "data" / "urdf" / "ur5_robot.urdf"
L1, L2, M1, M2, G = 1.0, 0.8, 2.0, 1.5, 9.81


def rows(n, N=50, seed=0):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-2, 2, (N, n)) for _ in range(3))


def closed_form(q, qd, qdd, mp, p, g=G):
    """tau (N, 2) of the 2R arm with a point mass mp at p = (x, y) in {3} (= {2}, at the end
    of link 2, x along the link): the arm's closed form plus that of a link 2 of length
    |L2 + x, y| turned by atan2(y, L2 + x), carrying mp alone (torque is linear in the
    masses)."""
    base = np.array(planar_2r_closed_form(q.T, qd.T, qdd.T, L1, L2, M1, M2, g)).T
    length = np.hypot(L2 + p[0], p[1])
    phi = np.arctan2(p[1], L2 + p[0])
    q2 = np.stack([q[:, 0], q[:, 1] + phi])
    extra = np.array(planar_2r_closed_form(q2, qd.T, qdd.T, L1, length, 0.0, mp, g)).T
    return base + extra


@pytest.mark.parametrize(
    ("mp", "p"), [(3.0, (0.0, 0.0, 0.0)), (0.7, (0.25, 0.0, 0.0)), (1.9, (-0.1, 0.3, 0.0))]
)
def test_planar_2r_closed_form(mp, p):
    model = rnea.load_robot("planar-2r")
    q, qd, qdd = rows(2, seed=int(10 * mp))
    loaded = rnea.with_payload(model, mp, p)
    tau = rnea.inverse_dynamics(loaded, q, qd, qdd)
    np.testing.assert_allclose(tau, closed_form(q, qd, qdd, mp, p), rtol=1e-10, atol=1e-10)
    assert not np.allclose(tau, rnea.inverse_dynamics(model, q, qd, qdd), atol=0.1)
    assert loaded.total_mass() == pytest.approx(model.total_mass() + mp)
    # The model itself is unchanged (immutable), and a zero payload changes nothing.
    assert model.G[1, 3, 3] == M2
    np.testing.assert_allclose(
        rnea.inverse_dynamics(rnea.with_payload(model, 0.0), q, qd, qdd),
        rnea.inverse_dynamics(model, q, qd, qdd),
        rtol=1e-14,
        atol=1e-12,
    )


def test_gravity_closed_form_and_kernel_argument():
    model = rnea.load_robot("planar-2r")
    q, qd, qdd = rows(2, seed=3)
    moved = rnea.with_gravity(model, [0.0, -3.5, 0.0])
    np.testing.assert_allclose(
        rnea.inverse_dynamics(moved, q, qd, qdd),
        closed_form(q, qd, qdd, 0.0, (0, 0, 0), g=3.5),
        rtol=1e-10,
        atol=1e-10,
    )
    ur5 = rnea.load_robot("ur5")
    g = np.array([1.0, -2.0, -8.0])
    q, qd, qdd = rows(6, seed=4)
    np.testing.assert_allclose(
        rnea.inverse_dynamics(rnea.with_gravity(ur5, g), q, qd, qdd),
        rnea.inverse_dynamics(ur5, q, qd, qdd, gravity=g),
        rtol=1e-12,
        atol=1e-12,
    )


@pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")
@pytest.mark.parametrize("tip", ["wrist_3_link", "tool0", "ee_link"])
def test_ur5_urdf_against_pinocchio(tip):
    model = rnea.load_robot(UR5, tip=tip)
    mp, p = 2.5, np.array([0.03, -0.05, 0.12])
    loaded = rnea.with_payload(model, mp, p)
    pm = pin.buildModelFromUrdf(str(UR5))
    # Pinocchio: the point mass added to the body of the joint the tip link hangs from, at
    # p carried from the tip link's frame into the joint's frame.
    frame = pm.frames[pm.getFrameId(tip)]
    jid = frame.parentJoint
    pm.inertias[jid] = pm.inertias[jid] + pin.Inertia(mp, frame.placement.act(p), np.zeros((3, 3)))
    data = pm.createData()
    q, qd, qdd = rows(6, N=20, seed=5)
    ref = np.array([pin.rnea(pm, data, *r) for r in zip(q, qd, qdd)])
    np.testing.assert_allclose(rnea.inverse_dynamics(loaded, q, qd, qdd), ref, rtol=1e-9, atol=1e-9)


def test_command_line(tmp_path, workdir):
    q, qd, qdd = rows(6, N=7, seed=6)
    header = [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 7)]
    src = write_csv(tmp_path / "x.csv", header, np.column_stack([q, qd, qdd]))
    model = rnea.with_payload(
        rnea.with_gravity(rnea.load_robot("ur5"), [0, 0, -9.7]), 3.0, [0, 0, 0.1]
    )
    r = invoke(["torques", "ur5", src, "--payload", "3:0,0,0.1", "--gravity", "0,0,-9.7"])
    assert r.exit_code == 0, r.stderr
    np.testing.assert_allclose(
        read_csv(r.stdout)[1], rnea.inverse_dynamics(model, q, qd, qdd), rtol=1e-12, atol=1e-12
    )
    r = invoke(["gravity", "ur5", src, "--payload", "3"])
    ref = rnea.gravity_torques(rnea.with_payload(rnea.load_robot("ur5"), 3.0), q)
    np.testing.assert_allclose(read_csv(r.stdout)[1], ref, rtol=1e-12, atol=1e-12)
    for args, fragment in (
        (["--payload", "-1"], "--payload: expected MASS"),
        (["--payload", "2:0,1"], "--payload: expected MASS"),
        (["--gravity", "0,0"], "--gravity: expected X,Y,Z"),
        (["--gravity", "a,b,c"], "--gravity: expected X,Y,Z"),
    ):
        assert_one_line_error(invoke(["gravity", "ur5", src, *args]), fragment)
