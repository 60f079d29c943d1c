"""MJCF sites as frames: every named site of an imported MJCF is a frame on its body's link
(rnea.model.mjcf), checked against MuJoCo's site_xpos / site_xmat after mj_kinematics, and
named by the options that name a link (``--load``, ``--contact``, ``--frames``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ok, read_csv, write_csv

import rnea
from rnea.io.columns import BASE_GROUPS

mujoco = pytest.importorskip("mujoco")

DATA = Path(__file__).parent / "data"
HUMANOID = DATA / "site_humanoid.xml"
FREE = '<body name="torso" pos="0 0 1.2">'


def _states(mm, N, seed):
    """N random qpos of an MJCF model (ball quaternions unit) and rnea's q of them (q =
    qpos - qpos0, a ball's quaternion as is)."""
    rng = np.random.default_rng(seed)
    qpos = mm.qpos0 + rng.normal(size=(N, mm.nq))
    q = qpos - mm.qpos0
    for j in range(mm.njnt):
        a = mm.jnt_qposadr[j]
        if mm.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            qpos[:, a : a + 4] /= np.linalg.norm(qpos[:, a : a + 4], axis=1, keepdims=True)
            q[:, a : a + 4] = qpos[:, a : a + 4]
        elif mm.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            qpos[:, a + 3 : a + 7] /= np.linalg.norm(qpos[:, a + 3 : a + 7], axis=1, keepdims=True)
    return qpos, q


def _site_poses(mm, qpos, names):
    """MuJoCo's site poses (N, k, 4, 4) in the world after mj_kinematics."""
    d = mujoco.MjData(mm)
    out = np.tile(np.eye(4), (len(qpos), len(names), 1, 1))
    for r, row in enumerate(qpos):
        d.qpos[:] = row
        mujoco.mj_kinematics(mm, d)
        for k, name in enumerate(names):
            out[r, k, :3, :3] = d.site(name).xmat.reshape(3, 3)
            out[r, k, :3, 3] = d.site(name).xpos
    return out


def test_the_named_sites_are_frames_at_mujocos_site_poses():
    """Sites on a ball link, a two-hinge body, a body welded to a jointed one, the torso
    welded to the world and the world itself: MuJoCo's poses at random qpos to 1e-12."""
    model = rnea.load_robot(HUMANOID)
    mm = mujoco.MjModel.from_xml_path(str(HUMANOID))
    sites = ["world_mark", "chest", "head", "tool_l", "sole_l", "toe_tip_l"]
    frames = [*sites[:2], "head_site", *sites[3:]]
    assert [f.name for f in model.frames] == frames
    qpos, q = _states(mm, 7, seed=3)
    ours = rnea.frame_placements(model, q, frames)
    np.testing.assert_allclose(ours, _site_poses(mm, qpos, sites), rtol=0, atol=1e-12)
    # The compiled core and the numpy recursion agree on them too.
    slow = rnea.frame_placements(model, q, frames, compiled=False)
    np.testing.assert_allclose(slow, ours, rtol=0, atol=1e-12)


def test_sites_on_a_floating_robot_are_on_its_links_and_base(tmp_path):
    """The humanoid on a free joint: the torso's site is on {b}, the world's site is left
    out (a warning), the others at MuJoCo's poses with the base pose qpos[:7]."""
    from rnea.model.mjcf import import_mjcf

    path = tmp_path / "free.xml"
    path.write_text(HUMANOID.read_text().replace(FREE, FREE + "<freejoint/>"))
    desc, warnings = import_mjcf(path)
    assert any("site 'world_mark'" in w and "left out" in w for w in warnings)
    parents = {f["name"]: f["link"] for f in desc["frames"]}
    assert parents == {
        "chest": "base",
        "head_site": "head",
        "tool_l": "hand_l",
        "sole_l": "foot_l",
        "toe_tip_l": "foot_l",
    }
    model = rnea.load_robot(path)
    mm = mujoco.MjModel.from_xml_path(str(path))
    qpos, q = _states(mm, 6, seed=5)
    frames = list(parents)
    sites = ["head" if f == "head_site" else f for f in frames]
    ours = rnea.frame_placements(model, q[:, 7:], frames, base=rnea.BaseState(qpos[:, :7]))
    np.testing.assert_allclose(ours, _site_poses(mm, qpos, sites), rtol=0, atol=1e-12)


def test_site_names_unnamed_sites_and_models_without_sites():
    """A site named like a link becomes NAME_site (a warning naming both); an unnamed site
    is no frame; a model without sites or loops writes no frames at all."""
    from rnea.model.mjcf import import_mjcf

    desc, warnings = import_mjcf(HUMANOID)
    assert "site 'head': the name is taken (a link or frame); frame 'head_site'" in warnings
    mm = mujoco.MjModel.from_xml_path(str(HUMANOID))
    assert mm.nsite == 7
    assert len(desc["frames"]) == 6
    plain, _ = import_mjcf(DATA / "ball_humanoid.xml")
    assert "frames" not in plain


def _walker(tmp_path, floating: bool) -> Path:
    """walker_contacts.xml with a site under the left sole, on a free joint or fixed."""
    text = (DATA / "walker_contacts.xml").read_text()
    text = text.replace(
        'mass="0.8" contype="1" conaffinity="1"/>',
        'mass="0.8" contype="1" conaffinity="1"/>'
        '<site name="heel" pos="-0.05 0.01 -0.04" quat="0.9 0.2 -0.3 0.1"/>',
        1,
    )
    if not floating:
        text = text.replace('<freejoint name="root"/>', "")
    path = tmp_path / ("walker_free.xml" if floating else "walker_fixed.xml")
    path.write_text(text)
    return path


def _joint_table(path, n, N, seed, extra=()):
    rng = np.random.default_rng(seed)
    header = ["t"] + [f"{p}{i + 1}" for p in ("q", "qd", "qdd") for i in range(n)]
    cols = [np.arange(N) * 0.01, rng.uniform(-1, 1, (N, 3 * n))]
    for name in extra:
        header.append(name)
        cols.append(rng.normal(0, 5, N))
    write_csv(path, header, np.column_stack(cols))
    return path


def test_rnea_kinematics_frames_a_site(workdir):
    """``rnea kinematics MODEL.xml TRAJ --frames SITE``: the site's position and rotation
    (quaternion) are MuJoCo's."""
    path = _walker(workdir, floating=False)
    mm = mujoco.MjModel.from_xml_path(str(path))
    traj = _joint_table(workdir / "traj.csv", mm.nq, 5, seed=2)
    ok(["kinematics", path, traj, "--frames", "heel", "-o", "k.csv"])
    header, data = read_csv("k.csv")
    _, table = read_csv(traj)
    ref = _site_poses(mm, table[:, 1 : 1 + mm.nq], ["heel"])[:, 0]
    pos = data[:, [header.index(f"heel_{c}") for c in "xyz"]]
    np.testing.assert_allclose(pos, ref[:, :3, 3], rtol=0, atol=1e-12)
    quat = data[:, [header.index(f"heel_q{c}") for c in "wxyz"]]
    R = np.empty(9)
    for r in range(len(quat)):
        mujoco.mju_quat2Mat(R, quat[r])
        np.testing.assert_allclose(R.reshape(3, 3), ref[r, :3, :3], rtol=0, atol=1e-12)


def test_a_load_on_a_site_is_the_same_load_on_its_link(workdir):
    """``--load x=SITE`` and ``--load x=LINK`` give the same torques: the load's force,
    moment and point are in {0} about {0}'s origin, whichever frame names it."""
    path = _walker(workdir, floating=False)
    model = rnea.load_robot(path)
    cols = [f"x_{p}{c}" for p in "fmp" for c in "xyz"]
    traj = _joint_table(workdir / "traj.csv", model.n, 6, seed=4, extra=cols)
    ok(["torques", path, traj, "--load", "x=heel", "-o", "site.csv"])
    ok(["torques", path, traj, "--load", "x=left_foot", "-o", "link.csv"])
    ok(["torques", path, traj, "-o", "none.csv"])
    assert Path("site.csv").read_bytes() == Path("link.csv").read_bytes()
    assert Path("site.csv").read_bytes() != Path("none.csv").read_bytes()


def test_a_contact_at_a_site_on_a_floating_robot(workdir):
    """``rnea torques --contact f=SITE`` on an MJCF with a free joint (floating already:
    ``--floating`` is for a URDF): one free contact is unique, so the
    joint torques equal those of the contact on the site's link, the residual is zero and
    the site's wrench is the link's moved to the site (the adjoint of their offset)."""
    path = _walker(workdir, floating=True)
    model = rnea.load_robot(path)
    n, N = model.n, 5
    rng = np.random.default_rng(6)
    header = ["t", *(c for g in BASE_GROUPS.values() for c in g)]
    header += [f"{p}{i + 1}" for p in ("q", "qd", "qdd") for i in range(n)]
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.c_[rng.normal(0, 0.2, (N, 3)), quat]
    data = np.column_stack([np.arange(N) * 0.01, pose, rng.normal(size=(N, 12 + 3 * n))])
    write_csv("log.csv", header, data)
    for name, at in (("site", "heel"), ("link", "left_foot")):
        args = ["torques", path, "log.csv", "--contact", f"f={at}"]
        ok([*args, "--contact-height", "100", "--contact-speed", "100", "-o", f"{name}.csv"])
    hs, site = read_csv("site.csv")
    hl, link = read_csv("link.csv")
    assert hs == hl
    taus = [hs.index(f"tau{i + 1}") for i in range(n)]
    scale = max(1.0, np.abs(link[:, taus]).max())
    np.testing.assert_allclose(site[:, taus], link[:, taus], rtol=0, atol=1e-9 * scale)
    res = [k for k, c in enumerate(hs) if c.startswith("residual_")]
    assert np.abs(site[:, res]).max() < 1e-8 * scale
    assert (site[:, hs.index("contact_ok")] == 1).all()
    # The same force (in {0}'s axes); the moment is about the contact point: the site's
    # is the link's moved from the link's origin to the site's, m_s = m_l + (p_l - p_s) x f.
    force = [hs.index(f"f_f{c}") for c in "xyz"]
    moment = [hs.index(f"f_m{c}") for c in "xyz"]
    f = link[:, force]
    np.testing.assert_allclose(site[:, force], f, rtol=0, atol=1e-9 * scale)
    q = data[:, [header.index(f"q{i + 1}") for i in range(n)]]
    T = rnea.frame_placements(model, q, ["heel", "left_foot"], base=rnea.BaseState(pose))
    shift = np.cross(T[:, 1, :3, 3] - T[:, 0, :3, 3], f)
    np.testing.assert_allclose(site[:, moment], link[:, moment] + shift, rtol=0, atol=1e-9 * scale)
    assert np.abs(shift).max() > 1e-3


LOOP = """<mujoco model="sites_and_loop">
  <worldbody>
    <body name="crank">
      <joint name="crank" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" mass="0.2"/>
      <site name="crank" pos="0.05 0 0"/>
      <site name="crank_site" pos="0.1 0 0"/>
      <body name="coupler" pos="0.1 0 0">
        <joint name="coupler" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.01" mass="0.3"/>
        <site name="pin_a" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="rocker" pos="0.3 0 0">
      <joint name="rocker" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.01" mass="0.25"/>
    </body>
  </worldbody>
  <equality><connect name="pin" body1="coupler" body2="rocker" anchor="0.3 0 0"/></equality>
  <actuator><motor joint="crank"/></actuator>
</mujoco>
"""


def test_sites_named_like_links_or_loop_frames_are_renamed(tmp_path):
    """Sites called like a link (crank, and then crank_site is taken by another site) or a
    loop's frame (pin_a) get the next free NAME_site name; the loops keep their frames and
    the robot loads with them all."""
    from rnea.model.mjcf import import_mjcf

    path = tmp_path / "loop.xml"
    path.write_text(LOOP)
    desc, warnings = import_mjcf(path)
    names = [f["name"] for f in desc["frames"]]
    assert names == ["pin_a", "pin_b", "crank_site2", "crank_site", "pin_a_site"]
    assert desc["loops"] == [{"name": "pin", "type": "point", "a": "pin_a", "b": "pin_b"}]
    assert sum("the name is taken" in w for w in warnings) == 2
    model = rnea.load_robot(path)
    assert [f.name for f in model.frames] == names
