"""Joint position limits: the YAML's per-link ``position_limit: [lower, upper]``, imported
from a URDF's <limit lower upper> as Pinocchio reads them, written back by the YAML writer,
the default q limits of ``rnea excite`` and a sign of degrees read as radians."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import RUN, invoke, read_csv

import rnea
from rnea.model.urdf import import_urdf_file
from rnea.model.yaml_writer import to_yaml
from rnea.trajectory import write_csv

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - Pinocchio is a test dependency
    pin = None

URDF_DIR = Path(__file__).resolve().parent / "data" / "urdf"
ERD = (
    "panda_description/urdf/panda.urdf",
    "ur_description/urdf/ur5_robot.urdf",
    "ur_description/urdf/ur5_joint_limited_robot.urdf",
)

CONTINUOUS = """<robot name="mixed">
  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <link name="c"><inertial><mass value="2"/><inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2"
    iyz="0" izz="0.2"/></inertial></link>
  <link name="d"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0"
    iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="2" lower="-2.5" upper="1.25"/></joint>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
    <origin xyz="0 0.3 0"/><limit effort="10" velocity="2" lower="0.1" upper="0.4"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/><axis xyz="0 1 0"/>
    <origin xyz="0.2 0 0"/><limit effort="10" velocity="2"/></joint>
</robot>"""


def _urdfs():
    out = [URDF_DIR / "panda.urdf", URDF_DIR / "ur5_robot.urdf"]
    if pin is not None:
        robots = Path(pin.__file__).resolve().parents[4] / "share" / "example-robot-data" / "robots"
        out += [robots / p for p in ERD if (robots / p).exists()]
    return out


@pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")
@pytest.mark.parametrize("path", _urdfs(), ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_urdf_position_limits_are_pinocchios(path):
    model = rnea.load_robot(path, lock="mimic" if "panda" in path.name else False)
    pm = pin.buildModelFromUrdf(str(path))
    ids = [pm.getJointId(j) for j in model.joint_names]
    assert all(pm.joints[i].nq == 1 for i in ids)
    lower = np.array([pm.lowerPositionLimit[pm.joints[i].idx_q] for i in ids])
    upper = np.array([pm.upperPositionLimit[pm.joints[i].idx_q] for i in ids])
    assert model.position_limit.shape == (model.n, 2)
    np.testing.assert_array_equal(model.position_limit, np.stack([lower, upper], axis=1))
    assert model.has_position_limits


def test_continuous_joints_and_placeholders_have_no_position_limit(tmp_path):
    (tmp_path / "m.urdf").write_text(CONTINUOUS)
    model = rnea.load_robot(tmp_path / "m.urdf")
    np.testing.assert_array_equal(
        model.position_limit, [[-2.5, 1.25], [0.1, 0.4], [-np.inf, np.inf]]
    )
    if pin is not None:  # the revolute and prismatic ranges as Pinocchio reads them
        pm = pin.buildModelFromXML(CONTINUOUS)
        for j, name in enumerate(("j1", "j2")):
            k = pm.joints[pm.getJointId(name)].idx_q
            assert [pm.lowerPositionLimit[k], pm.upperPositionLimit[k]] == model.position_limit[
                j
            ].tolist()
    # The double pendulum's exporter wrote lower = upper = 0 (and effort, velocity 0): none.
    pendulum = rnea.load_robot(URDF_DIR / "double_pendulum.urdf")
    assert not pendulum.has_position_limits
    assert not np.isfinite(pendulum.position_limit).any()
    bad = CONTINUOUS.replace('lower="0.1" upper="0.4"', 'lower="0.4" upper="0.1"')
    (tmp_path / "bad.urdf").write_text(bad)
    with pytest.raises(rnea.RobotError, match="lower is above upper") as e:
        rnea.load_robot(tmp_path / "bad.urdf")
    assert "joint 'j2'" in str(e.value)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("name", ["panda", "panda-arm", "ur5"])
def test_builtin_robots_carry_their_urdfs_position_limits(name):
    model = rnea.load_robot(name)
    source = yaml.safe_load(rnea.model.builtin_path(name).read_text())["source"]
    urdf = rnea.load_robot(
        Path(__file__).resolve().parents[1] / source["file"],
        tip=source["tip"],
        lock=bool(source.get("locked")),
    )
    assert model.joint_names == urdf.joint_names
    np.testing.assert_array_equal(model.position_limit, urdf.position_limit)
    assert np.isfinite(model.position_limit).all()


def test_writer_round_trip(tmp_path):
    d = import_urdf_file(URDF_DIR / "panda.urdf", lock=True)
    assert d["links"][3]["position_limit"] == [-3.0718, -0.0698]
    (tmp_path / "p.yaml").write_text(to_yaml(d))
    model = rnea.load_robot(tmp_path / "p.yaml")
    np.testing.assert_array_equal(
        model.position_limit, rnea.load_robot(URDF_DIR / "panda.urdf", lock=True).position_limit
    )
    again = rnea.from_dict(model.to_dict())
    np.testing.assert_array_equal(again.position_limit, model.position_limit)
    # A joint without one stays without one.
    d["links"][2].pop("position_limit")
    back = rnea.from_dict(yaml.safe_load(to_yaml(rnea.from_dict(d).to_dict())))
    assert np.isinf(back.position_limit[2]).all()
    assert "position_limit" not in back.to_dict()["links"][2]
    np.testing.assert_array_equal(back.position_limit[3], [-3.0718, -0.0698])


def test_model_refuses_bad_ranges():
    model = rnea.load_robot("planar-2r")
    d = dict(M=model.M, A=model.A, G=model.G, M_tip=model.M_tip, gravity=model.gravity)
    ok = rnea.Model(**d, position_limit=[[-1.0, 1.0], [-np.inf, np.inf]])
    assert ok.position_limit.flags.writeable is False
    assert np.isinf(rnea.Model(**d).position_limit).all()
    for bad in ([[1.0, -1.0], [0, 1]], [[-np.inf, 1.0], [0, 1]], [[np.nan, 1], [0, 1]], [[0, 1]]):
        with pytest.raises(rnea.RobotError, match="position_limit"):
            rnea.Model(**d, position_limit=bad)


@pytest.mark.parametrize(
    ("value", "fragment"),
    [
        ("[1, 0]", "lower 1 is above upper 0"),
        ("[1]", "expected [lower, upper]"),
        ("0.5", "expected [lower, upper]"),
        ("[-1, .inf]", "expected a finite number"),
        ("[-1, x]", "links[0].position_limit[1]"),
    ],
)
def test_yaml_position_limit_errors_are_one_line(fails, value, fragment):
    text = Path(rnea.model.builtin_path("planar-2r")).read_text()
    lines = text.splitlines()
    at = next(k for k, line in enumerate(lines) if line.strip().startswith("- name:"))
    indent = len(lines[at]) - len(lines[at].lstrip()) + 2
    lines.insert(at + 1, " " * indent + f"position_limit: {value}")
    Path("r.yaml").write_text("\n".join(lines) + "\n")
    line = fails(["check", "r.yaml"], "r.yaml", fragment)
    assert "links[0]" in line


def test_excite_panda_uses_the_yamls_position_limits(workdir):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    p = subprocess.run(
        [
            *RUN,
            "excite",
            "panda",
            "-o",
            "t.csv",
            "--harmonics",
            "2",
            "--rate",
            "10",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert p.returncode == 0, p.stderr
    assert "rnea excite: panda:" in p.stderr
    _header, data = read_csv("t.csv")
    model = rnea.load_robot("panda")
    q = data[:, 1 : 1 + model.n]
    lo, hi = model.position_limit.T
    assert (q >= lo).all()
    assert (q <= hi).all()
    # Joint 4's range lies below 0: the trajectory is inside it, not around 0.
    assert (q[:, 3] < 0).all()
    qd = data[:, 1 + model.n : 1 + 2 * model.n]
    assert (np.abs(qd) <= model.velocity_limit).all()


def test_excite_library_limits_come_from_the_model():
    from rnea.jobs.excite import joint_limits

    model = rnea.load_robot("ur5")
    limits = joint_limits(model)
    np.testing.assert_array_equal(np.stack([limits.lower, limits.upper], 1), model.position_limit)
    given = joint_limits(model, "-1:1")
    assert (given.lower == -1).all()
    assert (given.upper == 1).all()


def _slow_sine(n, amplitude, N=200):
    """Small slow motions in radians: (t, q, qd, qdd), q up to ``amplitude`` rad."""
    t = np.arange(N) * 0.01
    w = np.linspace(0.02, 0.05, n)
    phase = np.linspace(0.3, 1.3, n)
    s, c = np.sin(np.outer(t, w) + phase), np.cos(np.outer(t, w) + phase)
    return t, amplitude * s + 0.1, amplitude * w * c, -amplitude * w * w * s


def test_degrees_warning_from_positions_beyond_the_limits(workdir):
    # Under 18 degrees, turning slowly: not many turns (6 pi), rates far under the velocity
    # limits, not whole numbers; only the panda's position limits (at most 3.75 rad) tell.
    t, q, qd, qdd = _slow_sine(7, 0.2)
    write_csv("rad.csv", t, q, qd, qdd)
    write_csv("deg.csv", t, *(np.degrees(x) for x in (q, qd, qdd)))
    quiet = invoke(["torques", "panda", "rad.csv", "-o", "a.csv"])
    assert quiet.exit_code == 0
    assert quiet.stderr == ""
    r = invoke(["torques", "panda", "deg.csv", "-o", "b.csv"])
    assert r.exit_code == 0, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("rnea: warning: deg.csv: ")
    assert "times its position limit" in lines[0]
    assert "--degrees" in lines[0]
    assert invoke(["torques", "panda", "deg.csv", "-o", "c.csv", "--degrees"]).stderr == ""
    # The same robot without position limits has nothing to go by: no warning.
    d = rnea.load_robot("panda").to_dict()
    for link in d["links"]:
        link.pop("position_limit")
    Path("free.yaml").write_text(to_yaml(d))
    r = invoke(["torques", "free.yaml", "deg.csv", "-o", "d.csv"])
    assert r.exit_code == 0, r.stderr
    assert r.stderr == "", r.stderr
