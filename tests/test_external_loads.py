"""OpenSim ExternalLoads files (``--external-loads``, ``external_loads=``) as measured loads:
an OpenSim-like walker's gait .mot, a ground-reaction .mot and the ExternalLoads XML written
here from known loads; rnea's joint moments and pelvis residuals against those of the
library's inverse dynamics with the loads placed independently (the compiled frame
kinematics, rnea.frame_placements), and the one-line errors."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea.io import external_loads as opensim_loads

sys.path.insert(0, str(Path(__file__).parent))
from conftest import invoke
from conftest import read_csv as read_table

BIPED = Path(__file__).parent / "data" / "gait_biped.yaml"
#: The same walker with OpenSim's pelvis: six coordinates on a fixed base (pelvis_tx ...).
BIPED_6DOF = Path(__file__).parent / "data" / "gait_biped_6dof.yaml"
BASE = ["base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz"]
TWIST = ["base_wx", "base_wy", "base_wz", "base_vx", "base_vy", "base_vz"]
DTWIST = ["base_d" + c[5:] for c in TWIST]

# (name, applied_to_body, force_expressed_in_body, point_expressed_in_body, force id,
# point id, torque id): ground reactions as OpenSim writes them, a force measured in a
# foot's own axes, one on a named frame, and a torque alone (a harness on the torso).
FORCES = [
    ("right", "calcn_r", "ground", "ground", "ground_force_v", "ground_force_p", "ground_torque_"),
    ("left", "calcn_l", "calcn_l", "calcn_l", "1_ground_force_v", "1_ground_force_p",
     "1_ground_torque_"),
    ("toe", "toes_r", "toes_r", "ground", "toe_force_", "toe_point_", ""),
    ("harness", "torso", "pelvis", "ground", "", "", "harness_torque_"),
]  # fmt: skip


def write_mot(path, name, header, table):
    lines = [name, "version=1", f"nRows={len(table)}", f"nColumns={len(header)}"]
    lines += ["inDegrees=no", "endheader", "\t".join(header)]
    lines += ["\t".join(repr(float(x)) for x in row) for row in table]
    Path(path).write_text("\n".join(lines) + "\n")


def write_xml(path, datafile, forces=FORCES):
    objects = "".join(
        f"""
      <ExternalForce name="{name}">
        <appliesForce>true</appliesForce>
        <applied_to_body>{body}</applied_to_body>
        <force_expressed_in_body>{fin}</force_expressed_in_body>
        <point_expressed_in_body>{pin}</point_expressed_in_body>
        <force_identifier>{fid}</force_identifier>
        <point_identifier>{pid}</point_identifier>
        <torque_identifier>{tid}</torque_identifier>
        <data_source_name>Unassigned</data_source_name>
      </ExternalForce>"""
        for name, body, fin, pin, fid, pid, tid in forces
    )
    Path(path).write_text(
        f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ExternalLoads name="externalloads">
    <objects>{objects}
    </objects>
    <groups />
    <datafile>{datafile}</datafile>
  </ExternalLoads>
</OpenSimDocument>
"""
    )


def gait(model, N, seed, dt=0.01):
    """t (N,), q, qd, qdd (N, n) (sinusoids, their exact rates), a base pose (N, 7), twist
    and its derivative (N, 6): a walk-like motion."""
    rng = np.random.default_rng(seed)
    n = model.n
    t = np.arange(N) * dt
    a, w, phi = rng.uniform(0.1, 0.7, n), rng.uniform(3, 9, n), rng.uniform(0, 6, n)
    s, c = np.sin(w * t[:, None] + phi), np.cos(w * t[:, None] + phi)
    q, qd, qdd = a * s, a * w * c, -a * w * w * s
    yaw = 0.2 * np.sin(2.0 * t) + rng.uniform(-1, 1)
    tilt = 0.1 * np.cos(5.0 * t)
    quat = np.stack(
        [np.cos(yaw / 2) * np.cos(tilt / 2), np.sin(tilt / 2) * np.cos(yaw / 2),
         np.sin(yaw / 2) * np.cos(tilt / 2), -np.sin(yaw / 2) * np.sin(tilt / 2)], 1
    )  # fmt: skip
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pos = np.stack([1.3 * t, 0.95 + 0.03 * np.sin(7 * t), 0.02 * np.cos(3 * t)], 1)
    twist = rng.normal(size=(N, 6)) * 0.5
    dtwist = rng.normal(size=(N, 6)) * 2.0
    return t, q, qd, qdd, np.hstack([pos, quat]), twist, dtwist


def grf(t, seed):
    """The data table's columns {name: (N,)} of FORCES at the times t: smooth, foot-like."""
    rng = np.random.default_rng(seed + 7)
    out = {}
    for prefix, scale in (
        ("ground_force_v", 600.0), ("ground_force_p", 0.4), ("ground_torque_", 8.0),
        ("1_ground_force_v", 500.0), ("1_ground_force_p", 0.1), ("1_ground_torque_", 6.0),
        ("toe_force_", 80.0), ("toe_point_", 0.5), ("harness_torque_", 20.0),
    ):  # fmt: skip
        for c in "xyz":
            a, w, phi = rng.uniform(0.2, 1.0), rng.uniform(2, 8), rng.uniform(0, 6)
            out[prefix + c] = scale * (a * np.sin(w * t + phi) + rng.uniform(-0.5, 0.5))
    return out


def true_fext(model, q, base, cols):
    """The kernel's loads (N, n + 1, 6) of FORCES (a fixed base: (N, n, 6)), each frame
    placed by the compiled frame kinematics (rnea.frame_placements), not the loads' own
    link poses."""
    N = q.shape[0]
    names = ([model.base_name] if model.floating else []) + list(model.link_names)
    fe = np.zeros((N, len(names), 6))
    bodies = sorted({b for f in FORCES for b in f[1:4] if b != "ground"})
    T = dict(zip(bodies, np.moveaxis(rnea.frame_placements(model, q, bodies, base=base), 1, 0)))
    T["ground"] = np.broadcast_to(np.eye(4), (N, 4, 4))
    fixed_to = {"toes_r": "calcn_r"}
    for _, body, fin, pin, fid, pid, tid in FORCES:
        row = names.index(fixed_to.get(body, body))

        def vec(prefix):
            return np.stack([cols[prefix + c] for c in "xyz"], 1)

        m = np.zeros((N, 3))
        if fid:
            f = np.einsum("nij,nj->ni", T[fin][:, :3, :3], vec(fid))
            p = (
                T[pin][:, :3, 3] + np.einsum("nij,nj->ni", T[pin][:, :3, :3], vec(pid))
                if pid
                else T[body][:, :3, 3]
            )
            m += np.cross(p, f)
            fe[:, row, 3:] += f
        if tid:
            m += np.einsum("nij,nj->ni", T[fin][:, :3, :3], vec(tid))
        fe[:, row, :3] += m
    return fe


def write_gait(directory, seed, N=60, grf_every=1, grf_rows=None, robot=BIPED):
    """(model, the true (N, 6 + n) output: base_mx..base_fz, tau; a fixed base's tau):
    gait.mot, grf.mot and loads.xml in ``directory``, the ground reactions sampled every
    ``grf_every``-th of the coordinates' steps or at ``grf_rows`` (then linear between the
    samples, as rnea takes them)."""
    model = rnea.load_robot(robot)
    t, q, qd, qdd, pose, twist, dtwist = gait(model, N, seed)
    base = [*BASE, *TWIST, *DTWIST] if model.floating else []
    header = ["time", *base, *model.joint_names, *(j + "_u" for j in model.joint_names)]
    header += [j + "_dudt" for j in model.joint_names]
    motion = [pose, twist, dtwist] if model.floating else []
    write_mot(directory / "gait.mot", "gait", header, np.hstack([t[:, None], *motion, q, qd, qdd]))
    step = (t[1] - t[0]) / grf_every
    tg = np.arange((N - 1) * grf_every + 1) * step + t[0] if grf_rows is None else grf_rows
    cols = grf(tg, seed)
    write_mot(directory / "grf.mot", "grf", ["time", *cols], np.column_stack([tg, *cols.values()]))
    write_xml(directory / "loads.xml", "grf.mot")
    at_t = {k: np.interp(t, tg, v) for k, v in cols.items()}
    base = rnea.BaseState(pose, twist, dtwist) if model.floating else None
    fe = true_fext(model, q, base, at_t)
    return model, rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fe)


def with_loads(robot, directory, out, *more):
    """rnea torques ROBOT DIR/gait.mot --external-loads DIR/loads.xml -o OUT (and ``more``)."""
    args = ["torques", robot, directory / "gait.mot", "--external-loads", directory / "loads.xml"]
    return invoke([*args, *more, "-o", out])


def read_csv(path) -> dict:
    header, values = read_table(path)
    return dict(zip(header, values.T))


def rel(a, b) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


@pytest.mark.parametrize("seed", [1, 2])
def test_gait_moments_and_pelvis_residuals(tmp_path, seed):
    """rnea torques WALKER gait.mot --external-loads loads.xml: the joint moments and the
    pelvis residuals of the true loads, to 1e-9, and the note on stderr."""
    model, truth = write_gait(tmp_path, seed)
    out = tmp_path / "out.csv"
    r = with_loads(BIPED, tmp_path, out)
    assert r.exit_code == 0, r.output
    got = read_csv(out)
    names = [*(f"base_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz"))]
    names += [f"tau{i}" for i in range(1, model.n + 1)]
    values = np.column_stack([got[c] for c in names])
    assert rel(values, truth) < 1e-9
    assert "rnea: note:" in r.stderr
    assert "every row at one of its times" in r.stderr
    # The loads matter: without them the residual is far from the loaded one.
    invoke(["torques", BIPED, tmp_path / "gait.mot", "-o", tmp_path / "bare.csv"])
    assert rel(np.column_stack([read_csv(tmp_path / "bare.csv")[c] for c in names]), truth) > 0.1


def test_with_load_columns(tmp_path):
    """--external-loads with --load: both act (the inverse dynamics is linear in the
    loads: the load's own share from the library added to the true torques)."""
    model, truth = write_gait(tmp_path, 8, N=30)
    names, t, data = opensim_loads.read_table(tmp_path / "gait.mot", "gait.mot")
    push = np.random.default_rng(0).normal(size=(t.size, 3)) * 40.0
    header = ["time", *names, "push_fx", "push_fy", "push_fz"]
    write_mot(tmp_path / "gait.mot", "gait", header, np.column_stack([t, data, push]))
    out = tmp_path / "o.csv"
    r = with_loads(BIPED, tmp_path, out, "--load", "push=torso")
    assert r.exit_code == 0, r.output
    _, q, qd, qdd, pose, twist, dtwist = gait(model, t.size, 8)
    base = rnea.BaseState(pose, twist, dtwist)
    fe = np.zeros((t.size, model.n + 1, 6))
    at = rnea.frame_placements(model, q, ["torso"], base=base)[:, 0, :3, 3]
    fe[:, 1 + model.link_names.index("torso")] = np.hstack([np.cross(at, push), push])
    share = rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fe)
    share -= rnea.inverse_dynamics(model, q, qd, qdd, base=base)
    got = read_csv(out)
    assert rel(np.column_stack([got[c] for c in got if c != "time"]), truth + share) < 1e-9


def test_opensim_pelvis_coordinates(tmp_path):
    """The walker with OpenSim's six pelvis coordinates, written as OpenSim's inverse
    dynamics names its output (.sto): pelvis_tx_force ... pelvis_tilt_moment ..., each
    joint's moment, to 1e-9."""
    _, truth = write_gait(tmp_path, 6, robot=BIPED_6DOF)
    out = tmp_path / "inverse_dynamics.sto"
    r = with_loads(BIPED_6DOF, tmp_path, out)
    assert r.exit_code == 0, r.output
    names, _, values = opensim_loads.read_table(out, "inverse_dynamics.sto")
    assert names[:4] == [
        "pelvis_tx_force",
        "pelvis_ty_force",
        "pelvis_tz_force",
        "pelvis_tilt_moment",
    ]
    assert names[-1] == "lumbar_extension_moment"
    assert rel(values, truth) < 1e-9


def test_interpolated_between_samples(tmp_path):
    """Ground reactions sampled at a third of the coordinates' rate (and past their end):
    linear between the samples; the note counts the interpolated rows."""
    t = np.arange(40) * 0.01
    tg = np.arange(-1, 15) * 0.03  # every third row's time, and beyond both ends
    _, truth = write_gait(tmp_path, 5, N=40, grf_rows=tg)
    r = with_loads(BIPED, tmp_path, tmp_path / "o.csv")
    assert r.exit_code == 0, r.output
    got = read_csv(tmp_path / "o.csv")
    values = np.column_stack([got[c] for c in got if c != "time"])
    assert rel(values, truth) < 1e-9
    exact = np.isin(t, tg).sum()
    assert 10 <= exact <= 14
    assert f"{40 - exact} of 40 rows interpolated linearly" in r.stderr


def test_library(tmp_path):
    """The torques job and rnea.torques on a table take ``external_loads=``: the command
    line's numbers."""
    model, truth = write_gait(tmp_path, 3, N=20)
    from rnea.jobs.torques import torques

    said = []
    xml = tmp_path / "loads.xml"
    torques(
        model,
        str(tmp_path / "gait.mot"),
        str(tmp_path / "o.csv"),
        external_loads=xml,
        warnings=said,
    )
    got = read_csv(tmp_path / "o.csv")
    assert rel(np.column_stack([got[c] for c in got if c != "time"]), truth) < 1e-9
    assert any("external loads right, left, toe, harness" in str(w) for w in said)
    names, t, data = opensim_loads.read_table(tmp_path / "gait.mot", "gait.mot")
    table = {"time": t, **{c: data[:, k] for k, c in enumerate(names)}}
    cols = {"q": "{joint}", "qd": "{joint}_u", "qdd": "{joint}_dudt"}
    out = rnea.torques(model, table, columns=cols, external_loads=xml)
    assert rel(np.column_stack([np.asarray(out[c]) for c in out.column_names[1:]]), truth) < 1e-9


def test_large_datafile(tmp_path, monkeypatch):
    write_gait(tmp_path, 1, N=5)
    monkeypatch.setattr(opensim_loads, "MAX_DATA_BYTES", 100)
    with pytest.raises(rnea.RneaError, match=r"grf.mot: larger than 0 MiB: .* read whole"):
        opensim_loads.read(tmp_path / "loads.xml")


def test_read_identifiers(tmp_path):
    """Columns found by prefix, in the file's order; a disabled force left out."""
    write_mot(tmp_path / "g.mot", "g", ["time", "a_vx", "a_vy", "a_vz", "b_z"], [[0, 1, 2, 3, 4]])
    forces = [
        ("a", "calcn_r", "ground", "ground", "a_v", "", ""),
        ("b", "calcn_l", "ground", "ground", "", "", "b_"),
    ]
    write_xml(tmp_path / "l.xml", "g.mot", forces[:1])
    ld = opensim_loads.read(tmp_path / "l.xml")
    assert ld.forces[0].force == (0, 1, 2)
    assert ld.forces[0].point is None
    np.testing.assert_array_equal(ld.values([0.0]), [[1, 2, 3, 4]])


def edit(path, old, new):
    path.write_text(path.read_text().replace(old, new))


def one_force(directory, rows):
    """grf.mot of ``rows`` (time, a force) and loads.xml with that one force on calcn_r."""
    cols = ["time", "ground_force_vx", "ground_force_vy", "ground_force_vz"]
    lines = ["grf", "version=1", f"nRows={len(rows)}", f"nColumns={len(cols)}", "inDegrees=no"]
    lines += ["endheader", "\t".join(cols), *("\t".join(map(str, r)) for r in rows)]
    (directory / "grf.mot").write_text("\n".join(lines) + "\n")
    write_xml(directory / "loads.xml", "grf.mot", [(*FORCES[0][:5], "", "")])


def force_xml(directory, body="calcn_r", fin="ground", fid="ground_force_v", pid=""):
    """loads.xml with one force x of FORCES' data columns."""
    write_xml(directory / "loads.xml", "grf.mot", [("x", body, fin, "ground", fid, pid, "")])


@pytest.mark.parametrize(
    ("change", "fragments"),
    [
        (lambda d: (d / "grf.mot").unlink(), ["loads.xml", "datafile", "grf.mot: no such file"]),
        (lambda d: force_xml(d, body="calcn_rr"),
         ["loads.xml: ExternalForce x", "applied_to_body 'calcn_rr'", "did you mean 'calcn_r'"]),
        (lambda d: force_xml(d, fin="femurr_l"),
         ["ExternalForce x", "force_expressed_in_body 'femurr_l'"]),
        (lambda d: force_xml(d, fid="ground_force_q"),
         ["grf.mot: header", "force_identifier 'ground_force_q'", "exactly 3", "found none"]),
        (lambda d: force_xml(d, pid="ground_force"),
         ["grf.mot: header", "point_identifier 'ground_force'", "found ground_force_vx"]),
        (lambda d: force_xml(d, body="ground"), ["ExternalForce x", "is the ground"]),
        (lambda d: (d / "loads.xml").write_text("<OpenSimDocument><Model/></OpenSimDocument>"),
         ["loads.xml", "no <ExternalLoads>"]),
        (lambda d: (d / "loads.xml").write_text("<ExternalLoads><objects/>"),
         ["loads.xml", "not XML"]),
        (lambda d: one_force(d, [[5.0, 1, 2, 3], [6.0, 1, 2, 3]]),
         ["gait.mot: line 8 (row 1)", "time 0 s is outside the external loads' times, 5 to 6 s",
          "--start"]),
        (lambda d: one_force(d, [[0.0, 1, 2, 3], [0.0, 1, 2, 3]]),
         ["grf.mot: line 9", "time 0 does not follow 0: the times must increase"]),
        (lambda d: one_force(d, [[0.0, 1, 2, "x"]]), ["grf.mot: line 8", "'x' is not a number"]),
        (lambda d: one_force(d, [[0.0, 1, 2, float("nan")]]), ["grf.mot: line 8", "not finite"]),
        (lambda d: (d / "loads.xml").write_text("<ExternalLoads><objects/></ExternalLoads>"),
         ["loads.xml", "no <datafile>"]),
        (lambda d: edit(d / "grf.mot", "nRows=5", "nRows=6"),
         ["grf.mot", "nRows=6 in the header, but 5 data rows"]),
    ],
)  # fmt: skip
def test_errors(tmp_path, fails, change, fragments):
    """Bad ExternalLoads: one line naming the file; no output written."""
    write_gait(Path("."), 4, N=5)
    change(Path("."))
    fails(["torques", BIPED, "gait.mot", "--external-loads", "loads.xml", "-o", "OUT"], *fragments)


def test_no_time_column(fails):
    write_gait(Path("."), 4, N=5)
    text = Path("gait.mot").read_text().replace("\ntime\t", "\nstamp\t")
    Path("gait.mot").write_text(text)
    fails(
        ["torques", BIPED, "gait.mot", "--external-loads", "loads.xml", "-o", "OUT"],
        "gait.mot: header: no time column",
        "--external-loads",
    )


class Walk:
    """A walk made by the forward dynamics (ABA): known torques ``tau`` (N, n) and a known
    wrench ``left`` (N, 6) on the left foot (m about the foot frame's origin, f; ON the
    robot, in {0}), the base free (no wrench on it); ``fe`` (N, n + 1, 6) the loads in
    {0} about its origin, ``more`` added to them."""

    def __init__(self, model, N, seed):
        self.model = model
        self.t, self.q, self.qd, _, self.pose, twist, _ = gait(model, N, seed)
        rng = np.random.default_rng(seed)
        self.tau = rng.normal(size=(N, model.n)) * 20.0
        self.left = np.hstack([rng.normal(size=(N, 3)) * 10.0, rng.normal(size=(N, 3)) * 200.0])
        self.base = rnea.BaseState(self.pose, twist)
        p = rnea.frame_placements(model, self.q, ["calcn_l"], base=self.base)[:, 0, :3, 3]
        self.left0 = np.hstack([self.left[:, :3] + np.cross(p, self.left[:, 3:]), self.left[:, 3:]])
        self.fe = np.zeros((N, model.n + 1, 6))
        self.fe[:, 1 + model.link_names.index("calcn_l")] = self.left0

    def write(self, path):
        """The walk's .mot: the motion ABA gives (the base's twist derivative and qdd)."""
        m, N = self.model, self.t.size
        tau = np.hstack([np.zeros((N, 6)), self.tau])
        acc = rnea.forward_dynamics(m, self.q, self.qd, tau, base=self.base, fext=self.fe)
        header = ["time", *BASE, *TWIST, *DTWIST, *m.joint_names]
        header += [j + "_u" for j in m.joint_names] + [j + "_dudt" for j in m.joint_names]
        motion = [self.pose, self.base.twist, acc[:, :6], self.q, self.qd, acc[:, 6:]]
        write_mot(path, "walk", header, np.hstack([self.t[:, None], *motion]))


def measured_walk(directory, N, seed, left=False) -> Walk:
    """A :class:`Walk` with a measured ground reaction on the right foot too (FORCES[0]):
    gait.mot, grf.mot and loads.xml (that one force; ``left``: the left foot's wrench as
    a second one, force and torque in ground at the foot's origin) in ``directory``."""
    walk = Walk(rnea.load_robot(BIPED), N, seed)
    cols = grf(walk.t, seed)
    forces = FORCES[:1]
    if left:
        for k, c in enumerate(("lf_mx", "lf_my", "lf_mz", "lf_fx", "lf_fy", "lf_fz")):
            cols[c] = walk.left[:, k]
        forces = [*forces, ("left", "calcn_l", "ground", "ground", "lf_f", "", "lf_m")]
    table = np.column_stack([walk.t, *cols.values()])
    write_mot(directory / "grf.mot", "grf", ["time", *cols], table)
    write_xml(directory / "loads.xml", "grf.mot", forces)
    fr, pr, mr = (
        np.stack([cols[f"{prefix}{x}"] for x in "xyz"], 1)
        for prefix in ("ground_force_v", "ground_force_p", "ground_torque_")
    )
    row = 1 + walk.model.link_names.index("calcn_r")
    walk.fe[:, row] = np.hstack([np.cross(pr, fr) + mr, fr])
    walk.write(directory / "gait.mot")
    return walk


def test_simulated_walk(tmp_path):
    """A walk simulated by the forward dynamics (ABA) from known joint torques and both
    feet's ground reactions, the pelvis free; both reactions as ExternalForces: rnea
    torques gives back the simulation's joint torques and zero pelvis residuals, to 1e-9."""
    walk = measured_walk(tmp_path, 30, 13, left=True)
    r = with_loads(BIPED, tmp_path, tmp_path / "o.csv")
    assert r.exit_code == 0, r.output
    got = read_csv(tmp_path / "o.csv")
    tau = np.column_stack([got[f"tau{i}"] for i in range(1, walk.model.n + 1)])
    assert rel(tau, walk.tau) < 1e-9
    residual = np.column_stack([got[f"base_{c}"] for c in ("mx", "my", "mz", "fx", "fy", "fz")])
    assert np.abs(residual).max() < 1e-9 * np.abs(walk.fe).max()
    assert "rnea: residual: RMS force" in r.stderr


def test_measured_and_estimated_contacts(tmp_path):
    """--external-loads with --contact: the right foot's ground reaction measured, the left
    foot's wrench estimated (a free contact: unique). The motion is made by the forward
    dynamics (ABA) from known torques and both feet's wrenches, the base free; rnea
    recovers the left wrench and the torques, nothing left of the residual."""
    walk = measured_walk(tmp_path, 25, 11)
    model = walk.model
    out = tmp_path / "o.csv"
    more = ["--contact", "ls=calcn_l", "--contact-height", "1e9", "--contact-speed", "1e9"]
    r = with_loads(BIPED, tmp_path, out, *more)
    assert r.exit_code == 0, r.output
    got = read_csv(out)
    wrench = np.column_stack([got[f"ls_{c}"] for c in ("mx", "my", "mz", "fx", "fy", "fz")])
    assert rel(wrench, walk.left) < 1e-8
    assert rel(np.column_stack([got[f"tau{i}"] for i in range(1, model.n + 1)]), walk.tau) < 1e-8
    residual = np.column_stack([got[c] for c in got if c.startswith("residual_")])
    assert np.abs(residual).max() < 1e-8 * np.abs(walk.fe).max()


def test_job_file(tmp_path, monkeypatch):
    """external_loads in a job file: a path relative to the job file's directory."""
    job = tmp_path / "job"
    job.mkdir()
    _, truth = write_gait(job, 9, N=15)
    (job / "walk.yaml").write_text(
        f"command: torques\nrobot: {BIPED}\ninput: gait.mot\noutput: out.csv\n"
        "external_loads: loads.xml\n"
    )
    monkeypatch.chdir(tmp_path)
    r = invoke(["run", job / "walk.yaml"])
    assert r.exit_code == 0, r.output
    got = read_csv(job / "out.csv")
    assert rel(np.column_stack([got[c] for c in got if c != "time"]), truth) < 1e-9


def test_not_taken_yet(fails):
    """Batches and closed loops: one line, not loads silently dropped."""
    write_gait(Path("."), 2, N=5)
    args = ["gait.mot", "--external-loads", "loads.xml"]
    fails(["torques", BIPED, *args, "--out-dir", "outs"], "--external-loads is for one TRAJ")
    loop = Path(__file__).parent / "data" / "four_bar_loop.yaml"
    fails(["torques", loop, *args, "-o", "OUT"], "--external-loads is not for a robot with closed")
