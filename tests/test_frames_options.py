"""Frames wherever an option names a link: ``--load NAME=FRAME`` (the README's floating
example), ``--tip FRAME``, the YAML ``frames`` entries' ``link`` key, and ``--lock`` given a
link's name.

The robot is tests/data/urdf/biped_soles.urdf: a pelvis, two legs of two revolute joints,
a sole frame fixed under each shank and a toe frame fixed to the left sole (a frame on a
frame). Each option on a frame is checked against the same load or tip given on the
frame's link with the equivalent pose, that pose taken from Pinocchio's frame placements.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml
from conftest import invoke, read_csv, write_csv

import rnea

BIPED = Path(__file__).resolve().parent / "data" / "urdf" / "biped_soles.urdf"


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / max(1.0, np.abs(b).max()))


def wrench_in(T, F):
    """The wrench (m, f) F given in frame {b} as the same wrench in {a}, T = T_ab."""
    R, p = T[:3, :3], T[:3, 3]
    f = R @ F[3:]
    return np.r_[R @ F[:3] + np.cross(p, f), f]


def _walk(model, N, seed):
    """Floating-base rows: joints, base pose (unit quaternion), twist and its derivative."""
    rng = np.random.default_rng(seed)
    cols = {"t": np.arange(N) * 0.01}
    for g in ("q", "qd", "qdd"):
        for i, v in enumerate(rng.uniform(-1, 1, (model.n, N)), 1):
            cols[f"{g}{i}"] = v
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    for c, v in zip(("x", "y", "z"), rng.normal(size=(3, N))):
        cols[f"base_{c}"] = v
    for c, v in zip(("qw", "qx", "qy", "qz"), quat.T):
        cols[f"base_{c}"] = v
    for c in ("wx", "wy", "wz", "vx", "vy", "vz"):
        cols[f"base_{c}"] = rng.normal(size=N)
        cols[f"base_d{c}"] = rng.normal(size=N)
    for c, v in zip(("fx", "fy", "fz"), rng.normal(0, 50, (3, N))):
        cols[f"lf_{c}"] = v
    return cols


def test_the_readme_floating_load_on_a_sole_frame(workdir):
    """`rnea torques talos.urdf --floating walk.parquet --load lf=left_sole_link` as the
    README writes it (its talos.urdf a biped with a fixed sole link): the load acts on
    left_shank at the sole's origin, so the same force on left_shank with point columns
    at that origin (Pinocchio's free-flyer oMf) gives the same table, base residual and
    torques."""
    shutil.copy(BIPED, "talos.urdf")
    model = rnea.load_robot("talos.urdf", floating=True)
    assert "left_sole_link" in {f.name for f in model.frames}
    N = 7
    cols = _walk(model, N, 3)
    pq.write_table(pa.table(cols), "walk.parquet")
    res = invoke(
        ["torques", "talos.urdf", "--floating", "walk.parquet", "--load", "lf=left_sole_link"]
    )
    assert res.exit_code == 0, res.stderr
    on_frame = read_csv(res.stdout)[1]

    pm = pin.buildModelFromUrdf(str(BIPED), pin.JointModelFreeFlyer())
    data = pm.createData()
    sole = pm.getFrameId("left_sole_link")
    assert pm.names[pm.frames[sole].parentJoint] == "left_knee"
    at = np.empty((N, 3))
    for r in range(N):
        x = np.r_[
            [cols[f"base_{c}"][r] for c in ("x", "y", "z", "qx", "qy", "qz", "qw")],
            [cols[f"q{i}"][r] for i in range(1, model.n + 1)],
        ]
        pin.framesForwardKinematics(pm, data, x)
        at[r] = data.oMf[sole].translation
    cols.update({f"lf_p{c}": at[:, k] for k, c in enumerate("xyz")})
    pq.write_table(pa.table(cols), "walk_p.parquet")
    res = invoke(
        ["torques", "talos.urdf", "--floating", "walk_p.parquet", "--load", "lf=left_shank"]
    )
    assert res.exit_code == 0, res.stderr
    on_link = read_csv(res.stdout)[1]
    assert rel(on_frame, on_link) < 1e-12
    # The frame's origin is not the link's: the load there is another load.
    del cols["lf_px"], cols["lf_py"], cols["lf_pz"]
    pq.write_table(pa.table(cols), "walk_c.parquet")
    res = invoke(
        ["torques", "talos.urdf", "--floating", "walk_c.parquet", "--load", "lf=left_shank"]
    )
    assert res.exit_code == 0, res.stderr
    assert rel(read_csv(res.stdout)[1], on_frame) > 1e-3


def _fixed_rows(model, N, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.2, 1.2, (N, model.n))
    header = [f"q{i}" for i in range(1, model.n + 1)]
    write_csv("q.csv", header, q)
    return q


@pytest.mark.parametrize("frame", ["left_sole_link", "left_toe"])
def test_tip_on_a_frame_is_the_frames_jacobian_and_the_links_tip(workdir, frame):
    """`--tip FRAME` puts {n+1} at the frame: tip-forces is J_f^T F (J_f Pinocchio's LOCAL
    frame Jacobian), and the same torques as `--tip left_shank` (the shank's URDF frame)
    with F carried from the frame to the shank by the frames' relative pose."""
    model = rnea.load_robot(BIPED, tip=frame)
    q = _fixed_rows(model, 5, 11)
    F = np.array([0.3, -1.2, 0.7, 4.0, -2.5, 9.0])
    res = invoke(["tip-forces", BIPED, "q.csv", "--tip", frame, "--ftip", *map(str, F)])
    assert res.exit_code == 0, res.stderr
    tau = read_csv(res.stdout)[1]

    pm = pin.buildModelFromUrdf(str(BIPED))
    data = pm.createData()
    fid, shank = pm.getFrameId(frame), pm.getFrameId("left_shank")
    ref, carried = [], []
    for r in range(q.shape[0]):
        pin.framesForwardKinematics(pm, data, q[r])
        J = pin.computeFrameJacobian(pm, data, q[r], fid, pin.ReferenceFrame.LOCAL)
        ref.append(J.T @ np.r_[F[3:], F[:3]])  # Pinocchio: (v, w) rows, (f, m)
        carried.append(wrench_in((data.oMf[shank].inverse() * data.oMf[fid]).homogeneous, F))
    assert rel(tau, np.array(ref)) < 1e-12
    # The relative pose is constant: one wrench on the shank's frame for every row.
    assert rel(carried, np.array([carried[0]] * len(carried))) < 1e-12
    res = invoke(
        ["tip-forces", BIPED, "q.csv", "--tip", "left_shank", "--ftip", *map(str, carried[0])]
    )
    assert res.exit_code == 0, res.stderr
    assert rel(read_csv(res.stdout)[1], tau) < 1e-12
    res = invoke(["tip-forces", BIPED, "q.csv", "--tip", "left_shank", "--ftip", *map(str, F)])
    assert rel(read_csv(res.stdout)[1], tau) > 1e-3


def _yaml_with_frames(entries) -> str:
    d = rnea.load_robot(BIPED).to_dict()
    d.pop("frames", None)
    d["frames"] = entries
    return yaml.safe_dump(d, sort_keys=False)


def test_yaml_frames_take_link_and_earlier_frames(workdir):
    """A YAML frame's `link` is its `parent` (the issue's spelling); a frame on an earlier
    frame is fixed to that frame's link with the poses composed: a load there is the load
    at the composed origin (the URDF's toe, as rnea merged it)."""
    urdf = rnea.load_robot(BIPED)
    sole = next(f for f in urdf.frames if f.name == "left_sole_link")
    toe = next(f for f in urdf.frames if f.name == "left_toe")
    step = np.linalg.inv(sole.M) @ toe.M
    Path("b.yaml").write_text(
        _yaml_with_frames(
            [
                {"name": "sole", "link": "left_shank", "M": sole.M.tolist()},
                {"name": "toe", "link": "sole", "M": step.tolist()},
                {"name": "tool", "parent": "toe", "M": np.eye(4).tolist()},
            ]
        )
    )
    model = rnea.load_robot("b.yaml")
    got = {f.name: f for f in model.frames}
    assert got["sole"].parent == got["toe"].parent == got["tool"].parent == sole.parent
    assert rel(got["toe"].M, toe.M) < 1e-12
    assert rel(got["tool"].M, toe.M) < 1e-12
    assert {"parent": "left_shank"}.items() <= model.to_dict()["frames"][1].items()
    q = _fixed_rows(model, 4, 5)
    write_csv(
        "l.csv",
        [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 5)] + ["lf_fx", "lf_fy", "lf_fz"],
        np.column_stack([q, q * 0.5, -q, np.tile([1.0, -2.0, 30.0], (4, 1))]),
    )
    a = invoke(["torques", "b.yaml", "l.csv", "--load", "lf=tool"])
    b = invoke(["torques", BIPED, "l.csv", "--load", "lf=left_toe"])
    assert a.exit_code == b.exit_code == 0, a.stderr + b.stderr
    assert rel(read_csv(a.stdout)[1], read_csv(b.stdout)[1]) < 1e-12


@pytest.mark.parametrize(
    ("entries", "fragments"),
    [
        (
            [{"name": "s", "link": "left_shnak", "M": np.eye(4).tolist()}],
            ("frames[0].link", "unknown parent link 'left_shnak'", "did you mean 'left_shank'"),
        ),
        (
            [{"name": "s", "link": "left_shank", "parent": "left_shank", "M": np.eye(4).tolist()}],
            ("frames[0].link", "parent or link"),
        ),
        (
            [
                {"name": "s", "parent": "t", "M": np.eye(4).tolist()},
                {"name": "t", "parent": "left_shank", "M": np.eye(4).tolist()},
            ],
            ("frames[0].parent", "an earlier frame's name"),
        ),
    ],
)
def test_bad_yaml_frames(fails, entries, fragments):
    Path("b.yaml").write_text(_yaml_with_frames(entries))
    fails(["check", "b.yaml"], "b.yaml", *fragments)


def test_lock_given_a_link_or_a_frame_locks_the_joint_that_moves_it():
    """--lock takes joints; a link's or a merged frame's name locks the joint that moves
    it, and says so: the same robot as locking that joint by name."""
    by_joint = rnea.load_robot(str(BIPED), lock=["left_knee"])
    for name in ("left_toe", "left_shank"):
        by_frame = rnea.load_robot(str(BIPED), lock=[name])
        assert by_frame.joint_names == by_joint.joint_names
        np.testing.assert_array_equal(by_frame.G, by_joint.G)
        np.testing.assert_array_equal(by_frame.M, by_joint.M)
        said = [str(w) for w in by_frame.warnings]
        assert any(f"{name}: a link, not a joint; locked 'left_knee'" in w for w in said)


def test_lock_of_an_unknown_name_is_one_line(fails):
    fails(["torques", BIPED, "t.csv", "--lock", "left_tow"], "cannot lock 'left_tow'")


def test_identify_only_takes_a_frame_for_its_link(workdir):
    """`identify --only tool0` (UR5's flange, a frame on wrist_3_link) fits wrist_3_link's
    ten parameters: the same robot as `--only wrist_3_link`, and not that of another link."""
    from test_identify import measured_log

    path, *_ = measured_log("log.csv", rnea.load_robot("ur5"), rows=801, seed=4)
    written = {}
    for only in ("tool0", "wrist_3_link", "wrist_2_link"):
        res = invoke(["identify", "ur5", path, "--only", only, "-o", f"{only}.yaml"])
        assert res.exit_code == 0, res.stderr
        written[only] = Path(f"{only}.yaml").read_text().split("\n", 3)[-1]
    assert written["tool0"] == written["wrist_3_link"]
    assert written["tool0"] != written["wrist_2_link"]
