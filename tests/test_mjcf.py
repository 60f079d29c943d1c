"""MJCF import (``rnea import-mjcf``, an MJCF file as ROBOT) against MuJoCo's mj_inverse on
gymnasium's ant (free root), hopper, walker2d and half_cheetah (planar roots: several
joints in one body), through the CLI; the errors and warnings."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from conftest import assert_one_line_error, invoke, read_csv, write_csv

mujoco = pytest.importorskip("mujoco")
gym = pytest.importorskip("gymnasium")
ASSETS = Path(gym.__file__).parent / "envs" / "mujoco" / "assets"


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / max(1e-300, np.abs(b).max()))


@pytest.mark.parametrize("name", ["ant", "humanoid", "hopper", "walker2d", "half_cheetah"])
def test_mjcf_through_the_cli_equals_mj_inverse(tmp_path, name):
    """Random states (q = qpos - qpos0; the free joint's qvel/qacc with --base-velocity
    mujoco): rnea torques on the imported YAML and on the .xml itself equals qfrc_inverse
    with constraints, springs and fluid off (armature and damping kept), to 1e-9; the free
    joint's force (world) and torque (body) moved to {b}."""
    path = ASSETS / f"{name}.xml"
    if not path.exists():
        pytest.skip(f"gymnasium's {name}.xml is not installed")
    mm = mujoco.MjModel.from_xml_path(str(path))
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    mm.jnt_stiffness[:] = 0.0
    mm.opt.density = mm.opt.viscosity = 0.0
    free = mm.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    if free:  # rnea's base has no armature or damping (the importer warns)
        mm.dof_damping[:6] = mm.dof_armature[:6] = 0.0
    md = mujoco.MjData(mm)
    rng = np.random.default_rng(len(name))
    N, nb = 7, 7 if free else 0
    qpos = mm.qpos0 + rng.uniform(-1, 1, (N, mm.nq))
    if free:
        qpos[:, 3:7] /= np.linalg.norm(qpos[:, 3:7], axis=1, keepdims=True)
    qvel, qacc = rng.normal(0, 1, (N, mm.nv)), rng.normal(0, 2, (N, mm.nv))
    ref = np.empty((N, mm.nv))
    for r in range(N):
        md.qpos[:], md.qvel[:], md.qacc[:] = qpos[r], qvel[r], qacc[r]
        mujoco.mj_inverse(mm, md)
        f = md.qfrc_inverse.copy()
        if free:
            R = np.empty(9)
            mujoco.mju_quat2Mat(R, qpos[r, 3:7])
            f = np.r_[f[3:6], R.reshape(3, 3).T @ f[:3], f[6:]]
        ref[r] = f
    dv = 6 if free else 0
    n = mm.nv - dv
    cols = {"t": np.arange(N) * 0.01}
    cols.update({f"q{i + 1}": qpos[:, nb + i] - mm.qpos0[nb + i] for i in range(n)})
    cols.update({f"qd{i + 1}": qvel[:, dv + i] for i in range(n)})
    cols.update({f"qdd{i + 1}": qacc[:, dv + i] for i in range(n)})
    if free:
        for k, c in enumerate(("x", "y", "z", "qw", "qx", "qy", "qz")):
            cols[f"base_{c}"] = qpos[:, k]
        for k, c in enumerate(("vx", "vy", "vz", "wx", "wy", "wz")):
            cols[f"base_{c}"] = qvel[:, k]
            cols[f"base_d{c}"] = qacc[:, k]
    traj = write_csv(tmp_path / "in.csv", list(cols), np.column_stack(list(cols.values())))
    yaml_path = tmp_path / "robot.yaml"
    result = invoke(["import-mjcf", path, "-o", yaml_path])
    assert result.exit_code == 0, result.output
    extra = ["--base-velocity", "mujoco"] if free else []
    for robot in (yaml_path, path):
        result = invoke(["torques", robot, traj, "-o", tmp_path / "out.csv", *extra])
        assert result.exit_code == 0, result.output
        out = read_csv(tmp_path / "out.csv")[1][:, 1:]
        assert rel(out, ref) < 1e-9, rel(out, ref)


def test_springs_are_a_warning(tmp_path):
    path = ASSETS / "half_cheetah.xml"
    if not path.exists():
        pytest.skip("gymnasium's half_cheetah.xml is not installed")
    result = invoke(["import-mjcf", path, "-o", tmp_path / "c.yaml"])
    assert result.exit_code == 0
    assert "rnea: warning:" in result.stderr
    assert "stiffness 240" in result.stderr


BALL = """<mujoco><worldbody><body name="a"><joint name="j" type="ball"/>
<geom size="0.1" mass="1"/></body></worldbody></mujoco>"""
TENDON = """<mujoco><worldbody><body name="a"><joint name="j" type="hinge"/>
<geom size="0.1" mass="1"/><site name="s1"/><site name="s2" pos="0 0 1"/></body></worldbody>
<tendon><spatial name="t" stiffness="10"><site site="s1"/><site site="s2"/></spatial></tendon>
</mujoco>"""


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            BALL.replace('type="ball"', 'type="hinge"').replace(
                "</mujoco>", '<equality><joint joint1="j"/></equality></mujoco>'
            ),
            "holds the joint still",
        ),
        (TENDON, "tendon"),
        ("<mujoco><bad", "MuJoCo cannot compile"),
    ],
)
def test_unsupported_mjcf_is_a_one_line_error(tmp_path, text, fragment):
    path = tmp_path / "m.xml"
    path.write_text(text)
    assert_one_line_error(invoke(["import-mjcf", path]), "m.xml", fragment)
    assert_one_line_error(invoke(["check", path]), "m.xml", fragment)


def test_mujoco_warnings_are_ours_and_leave_no_log_file(tmp_path, monkeypatch):
    """MuJoCo writes MUJOCO_LOG.TXT into the working directory on a warning unless a
    handler is set: the warning must reach the user as rnea's, and no file appear."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "w.xml").write_text(
        '<mujoco><compiler settotalmass="5"/><worldbody><body name="a">'
        '<joint name="j" type="hinge" axis="0 0 1"/><geom type="sphere" size="0.1"/>'
        "</body></worldbody></mujoco>"
    )
    from rnea.model import mjcf

    _, said = mjcf.import_mjcf(tmp_path / "w.xml")
    assert any("settotalmass" in w for w in said), said
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.xml"]


def test_a_tendon_without_force_is_a_warning(tmp_path):
    """gymnasium's humanoid has two fixed tendons with no spring, damper, friction or limit
    (they apply no force): each is named in a warning, and the model loads."""
    path = tmp_path / "m.xml"
    path.write_text(TENDON.replace(' stiffness="10"', ""))
    result = invoke(["import-mjcf", path, "-o", tmp_path / "m.yaml"])
    assert result.exit_code == 0, result.output
    assert "rnea: warning:" in result.stderr
    assert "tendon 't': applies no force" in result.stderr


#: A free-floating box beside an arm whose hinge hangs off the world: two robots.
BESIDE = """<mujoco model="beside">
<worldbody>
  <body name="box" pos="0 0 1"><freejoint name="root"/><geom type="box" size="0.1 0.1 0.1"
    mass="6"/></body>
  <body name="arm" pos="1 0 0.5"><joint name="shoulder" type="hinge" axis="0 1 0"/>
    <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="2"/></body>
</worldbody></mujoco>"""


def _mj_inverse(path, qpos, qvel, qacc):
    mm = mujoco.MjModel.from_xml_path(str(path))
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    md = mujoco.MjData(mm)
    md.qpos[:], md.qvel[:], md.qacc[:] = qpos, qvel, qacc
    mujoco.mj_inverse(mm, md)
    return md.qfrc_inverse.copy()


def test_a_jointed_body_on_the_world_beside_a_free_body_is_refused(workdir):
    """The arm does not hang off the box: importing it as the box's branch gave tau ~ 0
    where MuJoCo gives the arm's gravity torque. Refused in one line, naming the body; the
    arm alone (no free body) is the fixed-base robot MuJoCo computes."""
    Path("beside.xml").write_text(BESIDE)
    for command in ("import-mjcf", "check"):
        assert_one_line_error(
            invoke([command, "beside.xml"]), "beside.xml: body 'arm'", "beside the free body 'box'"
        )
    alone = BESIDE.replace('<freejoint name="root"/>', "")
    Path("alone.xml").write_text(alone)
    import rnea

    model = rnea.load_robot("alone.xml")
    assert model.n == 1
    assert not model.floating
    q, qd, qdd = np.array([[0.3]]), np.array([[-0.7]]), np.array([[1.1]])
    ref = _mj_inverse("alone.xml", q[0], qd[0], qdd[0])
    assert rel(rnea.inverse_dynamics(model, q, qd, qdd)[0], ref) < 1e-9


def test_the_mjcf_robot_is_named_by_the_model_and_by_name(workdir):
    """<mujoco model="..."> names the robot (not the last tendon), --name overrides it."""
    Path("m.xml").write_text(
        TENDON.replace(' stiffness="10"', "").replace("<mujoco>", '<mujoco model="sling">')
    )
    import yaml

    import rnea

    assert rnea.load_robot("m.xml").name == "sling"
    out = invoke(["import-mjcf", "m.xml"])
    assert out.exit_code == 0
    assert yaml.safe_load(out.stdout)["name"] == "sling"
    out = invoke(["import-mjcf", "m.xml", "--name", "mine"])
    assert out.exit_code == 0
    assert yaml.safe_load(out.stdout)["name"] == "mine"


def test_an_imported_description_counts_its_joints_in_words(workdir):
    """One joint is "1 joint" in the MJCF's and the URDF's imported description."""
    import yaml

    Path("m.xml").write_text(BALL.replace('type="ball"', 'type="hinge"'))
    out = invoke(["import-mjcf", "m.xml"])
    assert out.exit_code == 0
    assert yaml.safe_load(out.stdout)["description"] == "m.xml: 1 joint"
    Path("r.urdf").write_text(
        '<robot name="r"><link name="a"/><link name="b"><inertial>'
        '<mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" '
        'iyz="0" izz="1"/></inertial></link><joint name="j" '
        'type="revolute"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/></joint></robot>'
    )
    out = invoke(["import-urdf", "r.urdf"])
    assert out.exit_code == 0
    assert yaml.safe_load(out.stdout)["description"].startswith("r from r.urdf: 1 joint, ")


@pytest.mark.parametrize(
    "head",
    [
        "\ufeff",
        "<!--" + "a long licence " * 300 + "-->\n",
        '\ufeff<?xml version="1.0"?>\n<!-- c -->\n',
    ],
)
def test_an_mjcf_is_sniffed_by_its_root_element(workdir, head):
    """A byte-order mark, a comment over 2 KB or a declaration before <mujoco>: still an
    MJCF (it was parsed as YAML: "expected a mapping with a 'links' list")."""
    Path("m.xml").write_bytes((head + BALL.replace('type="ball"', 'type="hinge"')).encode())
    out = invoke(["check", "m.xml"])
    assert out.exit_code == 0, out.output
    assert "1 joint (1 revolute)" in out.stdout


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        # A URDF is read as one, whatever its name: its own error.
        (
            '<?xml version="1.0"?>\n<robot name="r"><link name="a"/></robot>',
            "no movable joint below the base link 'a'",
        ),
        ("<!-- x -->\n<sdf version='1.6'/>", "root element <sdf>"),
    ],
)
def test_other_xml_is_named_by_its_root_not_taken_for_yaml(workdir, text, fragment):
    Path("r.xml").write_text(text)
    line = assert_one_line_error(invoke(["check", "r.xml"]), "r.xml", fragment)
    assert "links" not in line
