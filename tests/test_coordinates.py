"""The coordinates of a model (rnea.model.coordinates): trivial for today's robots, the map
of mimic joints to kernel rows, chains and cycles of mimics, the YAML ``mimic`` key."""

from __future__ import annotations

import numpy as np
import pytest

import rnea
from rnea.errors import RobotError
from rnea.model.coordinates import Coordinates, Mimic


def test_todays_robots_have_trivial_coordinates():
    model = rnea.load_robot("ur5")
    c = model.coordinates
    assert c.trivial
    assert c.n == c.nq == c.nv == model.n
    assert c.names == model.joint_names
    np.testing.assert_array_equal(c.P, np.eye(model.n))
    q = np.ones((3, model.n))
    assert c.kernel_rows(q, q, q) == (q, q, q)  # the same arrays: today's paths
    assert c.user_forces(q) is q


def test_a_chain_of_mimics_composes():
    # j2 = 2 j1 + 0.1; j4 = -j2 + 0.5 = -2 j1 + 0.4; j5 = 3 j4 (a mimic of a mimic of a mimic)
    mimic = [Mimic(1, 0, 2.0, 0.1), Mimic(3, 1, -1.0, 0.5), Mimic(4, 3, 3.0, 0.0)]
    c = Coordinates.build(5, ["j1", "j2", "j3", "j4", "j5"], mimic)
    assert not c.trivial
    assert c.nq == c.nv == 2
    assert c.names == ("j1", "j3")
    q = np.array([[0.7, -0.2], [1.5, 3.0]])
    qd = np.array([[0.3, 0.4], [-1.0, 2.0]])
    q_k, qd_k, qdd_k = c.kernel_rows(q, qd, 2 * qd)
    a = q[:, 0]
    expect = np.stack([a, 2 * a + 0.1, q[:, 1], -2 * a + 0.4, 3 * (-2 * a + 0.4)], axis=1)
    np.testing.assert_allclose(q_k, expect, rtol=0, atol=1e-15)
    np.testing.assert_allclose(qd_k, qd @ c.P.T)
    np.testing.assert_allclose(qdd_k, 2 * qd_k)
    np.testing.assert_allclose(c.P[:, 0], [1, 2, 0, -2, -6])
    tau_k = np.arange(10.0).reshape(2, 5)
    np.testing.assert_allclose(c.user_forces(tau_k), tau_k @ c.P)
    one = c.kernel_rows(q[0])[0]
    assert one.shape == (5,)


def test_mimic_cycles_and_self_are_errors():
    with pytest.raises(RobotError, match="cycle"):
        Coordinates.build(3, ["a", "b", "c"], [Mimic(1, 2, 1, 0), Mimic(2, 1, 1, 0)])
    with pytest.raises(RobotError, match="itself"):
        Coordinates.build(2, ["a", "b"], [Mimic(1, 1, 1, 0)])


def _ur5_with(mimic: dict, link: int = 2) -> dict:
    d = rnea.load_robot("ur5").to_dict()
    d["links"][link]["mimic"] = mimic
    return d


def test_yaml_mimic_key_round_trips():
    d = _ur5_with({"joint": "shoulder_lift_joint", "multiplier": -0.5, "offset": 0.25})
    model = rnea.from_dict(d)
    assert model.coordinates.mimics == (Mimic(2, 1, -0.5, 0.25),)
    assert "elbow_joint" not in model.coordinates.names
    again = rnea.from_dict(model.to_dict())
    assert again.coordinates.mimics == model.coordinates.mimics


@pytest.mark.parametrize(
    ("mimic", "fragment"),
    [
        ({"joint": "shoulder_lift"}, "did you mean 'shoulder_lift_joint'"),
        ({"joint": "elbow_joint"}, "itself"),
        ({"joint": "shoulder_lift_joint", "ratio": 2}, "unknown key 'ratio'"),
        ("shoulder_lift_joint", "expected a mapping"),
        ({"joint": "shoulder_lift_joint", "multiplier": "x"}, "links[2].mimic.multiplier"),
    ],
)
def test_bad_mimic_keys_are_one_line_errors(mimic, fragment):
    with pytest.raises(RobotError) as err:
        rnea.from_dict(_ur5_with(mimic), "arm.yaml")
    text = str(err.value)
    assert fragment in text
    assert "\n" not in text
    assert "arm.yaml" in text
