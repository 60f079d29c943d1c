"""Mutated job files, torques tables, ROS bags (ROS 1, and ROS 2 directories of MCAP or
SQLite), MJCF models, OpenSim .mot files and identification logs: ``rnea run``, ``stats``,
``import-bag``, ``torques`` on a bag, a .mot or an MJCF robot, ``import-mjcf`` and
``identify`` exit 0 (3 for limits), or 1 with one ``rnea: error:`` line, never a traceback,
and a failed run leaves the directory as it was."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_fuzz import FUZZ, TABLE_TEXT, check_mutated_run

import rnea

JOB = (
    b"command: stats\ninput: tau.csv\nrobot: ur5\noutput: s.csv\ncheck_limits: true\n"
    b"columns: {t: t}\nintervals: iv.csv\n"
)
# A torques job: the robot, table, loads of options and the record, all from the file.
TORQUES_JOB = (
    b"command: torques\nrobot: planar-2r\ninput: traj.csv\noutput: out.csv\n"
    b"dump_dir: dump\nftip: [0, 0, 0, 1, 2, 3]\n"
)

MJCF = b"""<mujoco model="arm">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="upper" pos="0 0 0.1">
      <joint name="shoulder" type="hinge" axis="0 1 0" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1.2"/>
      <body name="fore" pos="0.3 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0" range="-2 2"/>
        <inertial pos="0.15 0 0" mass="0.8" diaginertia="0.01 0.008 0.004"/>
        <site name="tip" pos="0.3 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _tau_text() -> bytes:
    rng = np.random.default_rng(0)
    rows = np.column_stack([np.arange(12) * 0.01, rng.normal(0, 100, (12, 6))])
    head = "t," + ",".join(f"tau{i}" for i in range(1, 7))
    return (
        head + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in rows) + "\n"
    ).encode()


def _mot_text() -> bytes:
    """An OpenSim coordinates file of ur5 (the layout of tests/test_opensim.py), in degrees."""
    model = rnea.load_robot("ur5")
    t = np.arange(15) * 0.01
    q = 0.6 * np.sin(np.outer(t, np.arange(1, 7)) + 0.3)
    lines = [
        "walk",
        "version=1",
        f"nRows={len(t)}",
        "nColumns=7",
        "inDegrees=yes",
        "",
        "endheader",
        "\t".join(["time", *model.joint_names]),
    ]
    lines += ["\t".join(f"{x:.10g}" for x in [t[r], *np.degrees(q[r])]) for r in range(len(t))]
    return ("\n".join(lines) + "\n").encode()


def _identify_log() -> bytes:
    """A short planar-2r log with measured torques (tau_meas1, tau_meas2)."""
    model = rnea.load_robot("planar-2r")
    rng = np.random.default_rng(3)
    t = np.arange(40) * 0.01
    q, qd, qdd = rng.uniform(-2, 2, (3, len(t), 2))
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    head = "t,q1,q2,qd1,qd2,qdd1,qdd2,tau_meas1,tau_meas2"
    rows = np.column_stack([t, q, qd, qdd, tau])
    return (
        head + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in rows) + "\n"
    ).encode()


def _bag_files(tmp_path, kind) -> dict:
    """{relative path: bytes} of a small clean bag: one .bag file (ros1) or a directory."""
    from test_bags import messages, truth, write_bag

    t, q, qd, tau = truth(rows=12)
    name = "in.bag" if kind == "ros1" else "inbag"
    (tmp_path / kind).mkdir()
    path = write_bag(tmp_path / kind / name, messages(t, q, qd, tau, messy=False), kind)
    if path.is_file():
        return {name: path.read_bytes()}
    return {f"{name}/{f.name}": f.read_bytes() for f in sorted(path.iterdir())}


# name: (command line, the file the fuzz mutates (None: any of the bag's files), needs)
CASES = {
    "run": (["run", "job.yaml"], "job.yaml", None),
    "run-torques": (["run", "torques-job.yaml"], "torques-job.yaml", None),
    "stats": (["stats", "tau.csv", "--robot", "ur5", "-o", "s.csv"], "tau.csv", None),
    "import-bag": (["import-bag", "in.bag", "--robot", "ur5", "-o", "t.csv"], "in.bag", "ros1"),
    "import-bag-mcap": (["import-bag", "inbag", "--robot", "ur5", "-o", "t.csv"], None, "mcap"),
    "torques-bag-sqlite": (
        ["torques", "ur5", "inbag", "--derive", "-o", "tau-out.csv"],
        None,
        "sqlite3",
    ),
    "import-mjcf": (["import-mjcf", "arm.xml", "-o", "arm.yaml"], "arm.xml", None),
    "torques-mjcf": (["torques", "arm.xml", "traj.csv", "-o", "out.csv"], "arm.xml", None),
    "mot": (["torques", "ur5", "walk.mot", "--derive", "-o", "forces.sto"], "walk.mot", None),
    "identify": (
        ["identify", "planar-2r", "log.csv", "-o", "id.yaml", "--report", "r.txt"],
        "log.csv",
        None,
    ),
}


def _originals(tmp_path, name) -> dict:
    _args, _target, bag = CASES[name]
    if bag:
        pytest.importorskip("rosbags")
    if "mjcf" in name:
        pytest.importorskip("mujoco")
    originals = {
        "job.yaml": JOB,
        "torques-job.yaml": TORQUES_JOB,
        "tau.csv": _tau_text(),
        "arm.xml": MJCF,
        "traj.csv": TABLE_TEXT.encode(),
        "walk.mot": _mot_text(),
        "log.csv": _identify_log(),
    }
    if bag:
        originals.update(_bag_files(tmp_path, bag))
    return originals


@pytest.mark.parametrize("name", list(CASES))
def test_clean_inputs_run(tmp_path, monkeypatch, name):
    """The unmutated inputs are valid (so that the fuzz below starts from working runs)."""
    from conftest import invoke

    for fname, content in _originals(tmp_path, name).items():
        (tmp_path / "w" / fname).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "w" / fname).write_bytes(content)
    monkeypatch.chdir(tmp_path / "w")
    result = invoke(CASES[name][0])
    assert result.exit_code in (0, 3), result.output


@pytest.mark.parametrize("name", list(CASES))
def test_mutated_inputs(tmp_path, name):
    args, target, _bag = CASES[name]
    originals = _originals(tmp_path, name)
    targets = [target] if target else [f for f in originals if f.startswith("inbag/")]
    counter = itertools.count()

    @settings(FUZZ, max_examples=25)
    @given(st.data())
    def run(data):
        check_mutated_run(
            data,
            tmp_path / f"case{next(counter)}",
            originals,
            data.draw(st.sampled_from(targets)),
            args,
            ok=(0, 3),
            warnings_allowed=True,
        )

    run()
