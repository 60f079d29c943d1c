"""The built-in robots: each says what it includes (rnea robots, rnea check), and the Panda
comes with its hand (panda) and without (panda-arm), both against Pinocchio."""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import rnea_cli

import rnea
from rnea.model import builtin_names

try:
    import pinocchio as pin
except ImportError:
    pin = None

URDF = Path(__file__).resolve().parent / "data" / "urdf"
PANDA = URDF / "panda.urdf"
PANDA_ARM = URDF / "panda_arm.urdf"
HAND = ("panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger")


def _elements(path):
    """The URDF's links and joints by name, as XML text (the joints with their child)."""
    root = ET.parse(path).getroot()
    for el in root:
        el.tail = None  # the white space after an element, which a deletion moves
    return (
        {el.get("name"): ET.tostring(el) for el in root.iter("link")},
        {
            el.get("name"): (el.find("child").get("link"), ET.tostring(el))
            for el in root.iter("joint")
        },
    )


def test_the_arm_only_urdf_is_panda_urdf_without_the_hand():
    links, joints = _elements(PANDA)
    arm_links, arm_joints = _elements(PANDA_ARM)
    assert arm_links == {k: v for k, v in links.items() if k not in HAND}
    assert arm_joints == {k: v for k, v in joints.items() if v[0] not in HAND}


def test_every_builtin_robot_says_what_it_includes():
    out = rnea_cli("robots").stdout
    for name in builtin_names():
        d = rnea.load_robot(name).description
        assert d, name
        assert "nothing attached" in d or "alone" in d or "+" in d, name
        line = next(ln for ln in out.splitlines() if ln.split()[0] == name)
        assert d.splitlines()[0] in line
        assert f"description: {d}" in rnea_cli("check", name).stdout.splitlines()
    assert "panda-arm" in builtin_names()


def test_panda_says_its_hand_mass_and_panda_arm_is_lighter_by_it():
    """The hand's mass in the description is the URDF's (hand and fingers), and what
    panda-arm lacks."""
    root = ET.parse(PANDA).getroot()
    hand = sum(
        float(link.find("inertial/mass").get("value"))
        for link in root.iter("link")
        if link.get("name") in HAND and link.find("inertial/mass") is not None
    )
    with_hand, arm = rnea.load_robot("panda"), rnea.load_robot("panda-arm")
    assert with_hand.total_mass() - arm.total_mass() == pytest.approx(hand, abs=1e-9)
    assert f"Franka Hand ({hand:.2f} kg" in with_hand.description
    assert "no hand" in arm.description
    # Only the last link differs.
    np.testing.assert_array_equal(with_hand.G[:6], arm.G[:6])
    assert not np.allclose(with_hand.G[6], arm.G[6])


@pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")
def test_panda_arm_matches_pinocchio_on_the_arm_only_urdf():
    pm = pin.buildModelFromUrdf(str(PANDA_ARM))
    assert pm.nv == 7
    data = pm.createData()
    arm = rnea.load_robot("panda-arm")
    rng = np.random.default_rng(26)
    q, qd, qdd = (rng.uniform(-2, 2, (300, 7)) for _ in range(3))
    # Pinocchio's rigid body; rnea's viscous term (URDF damping) added to it.
    ref = np.array([pin.rnea(pm, data, q[r], qd[r], qdd[r]) for r in range(300)])
    ref += arm.viscous * qd
    got = rnea.inverse_dynamics(arm, q, qd, qdd)
    assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()
    # The tip frame is the flange: panda_link8's pose in Pinocchio.
    fid = pm.getFrameId("panda_link8")
    pin.framesForwardKinematics(pm, data, np.zeros(7))
    np.testing.assert_allclose(arm.M_tip, data.oMf[fid].homogeneous, atol=1e-12)
    assert math.isclose(
        arm.total_mass(), sum(pm.inertias[i].mass for i in range(1, 8)), rel_tol=1e-12
    )
