"""``rnea stats``: per-joint figures equal numpy's on the same table, limits from the robot
YAML and the URDF, and the exit status of --check-limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import invoke, link_error, read_csv, rnea_cli, write_csv

import rnea
from rnea.io import reader as reader_module
from rnea.jobs.stats import stats
from rnea.model import parse_yaml
from rnea.model.yaml_writer import to_yaml

URDF = Path(__file__).parent / "data" / "urdf" / "ur5_robot.urdf"


def limited_robot(tmp_path, effort, velocity) -> tuple[rnea.Model, str]:
    """mr-3link with the given limits (None: no limit), as a model and a YAML file."""
    d = rnea.load_robot("mr-3link").to_dict()
    for link, e, v in zip(d["links"], effort, velocity):
        if e is not None:
            link["effort_limit"] = e
        if v is not None:
            link["velocity_limit"] = v
    path = tmp_path / "limited.yaml"
    path.write_text(yaml.safe_dump(d))
    return rnea.load_robot(str(path)), str(path)


def numpy_runs(x, limit, t):
    """(start, end, rows, peak, t_peak) of each run of x > limit, by plain numpy."""
    over = np.abs(x) > limit
    out, k = [], 0
    while k < len(x):
        if not over[k]:
            k += 1
            continue
        e = k
        while e + 1 < len(x) and over[e + 1]:
            e += 1
        seg = np.abs(x[k : e + 1])
        out.append((t[k], t[e], e - k + 1, seg.max(), t[k + int(np.argmax(seg))]))
        k = e + 1
    return out


def table(rows, seed):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.001, 0.01, rows))
    tau = rng.normal(0, [30.0, 10.0, 3.0], (rows, 3)) + np.sin(t)[:, None] * [20, 5, 1]
    qd = rng.normal(0, [1.0, 2.0, 3.0], (rows, 3))
    return t, tau, qd


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
@pytest.mark.parametrize("seed", [0, 1])
def test_stats_equal_numpy_with_limits_and_intervals(tmp_path, monkeypatch, fmt, seed):
    # Parquet in batches of 7 rows: intervals and peaks cross batch boundaries.
    monkeypatch.setattr(reader_module, "PARQUET_BATCH_ROWS", 7)
    model, _ = limited_robot(tmp_path, [60.0, None, 6.0], [2.0, 3.5, None])
    t, tau, qd = table(503, seed)
    header = ["t"] + [f"tau{i}" for i in (1, 2, 3)] + [f"qd{i}" for i in (1, 2, 3)]
    data = np.column_stack([t, tau, qd])
    path = tmp_path / f"tau.{fmt}"
    if fmt == "csv":
        write_csv(path, header, data)
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq

        pq.write_table(pa.table({h: data[:, j] for j, h in enumerate(header)}), path)
    s = stats(str(path), model=model)
    c = s.columns
    assert list(c) == [
        "joint",
        "peak_abs",
        "t_peak",
        "rms",
        "mean_abs",
        "peak_power",
        "rms_power",
        "effort_limit",
        "effort_margin",
        "velocity_limit",
        "velocity_margin",
    ]
    assert c["joint"] == list(model.joint_names)
    A = np.abs(tau)
    np.testing.assert_array_equal(c["peak_abs"], A.max(axis=0))
    np.testing.assert_array_equal(c["t_peak"], t[A.argmax(axis=0)])
    np.testing.assert_allclose(c["rms"], np.sqrt(np.mean(tau**2, axis=0)), rtol=1e-13)
    np.testing.assert_allclose(c["mean_abs"], A.mean(axis=0), rtol=1e-13)
    P = tau * qd
    np.testing.assert_array_equal(c["peak_power"], np.abs(P).max(axis=0))
    np.testing.assert_allclose(c["rms_power"], np.sqrt(np.mean(P**2, axis=0)), rtol=1e-13)
    np.testing.assert_array_equal(c["effort_limit"], [60.0, np.inf, 6.0])
    np.testing.assert_array_equal(c["effort_margin"], np.array([60.0, np.inf, 6.0]) - A.max(axis=0))
    np.testing.assert_array_equal(
        c["velocity_margin"], np.array([2.0, 3.5, np.inf]) - np.abs(qd).max(axis=0)
    )
    expected = []
    for kind, x, limits in (
        ("effort", tau, (60.0, np.inf, 6.0)),
        ("velocity", qd, (2.0, 3.5, np.inf)),
    ):
        for j in range(3):
            if np.isfinite(limits[j]):
                expected += [
                    (model.joint_names[j], kind, *r) for r in numpy_runs(x[:, j], limits[j], t)
                ]
    order = {n: i for i, n in enumerate(model.joint_names)}
    expected.sort(key=lambda e: (order[e[0]], e[1], e[2]))
    got = [(iv.joint, iv.kind, iv.start, iv.end, iv.rows, iv.peak, iv.t_peak) for iv in s.intervals]
    assert len(expected) > 10  # the test table does cross the limits
    assert got == expected


def test_stats_without_robot_or_qd_and_without_time(tmp_path):
    rng = np.random.default_rng(5)
    tau = rng.normal(size=(40, 4))
    path = write_csv(tmp_path / "tau.csv", [f"tau{i}" for i in range(1, 5)], tau)
    s = stats(path)
    assert list(s.columns) == ["joint", "peak_abs", "t_peak", "rms", "mean_abs"]
    assert s.columns["joint"] == ["j1", "j2", "j3", "j4"]
    # No time column: the row index (0-based).
    np.testing.assert_array_equal(s.columns["t_peak"], np.abs(tau).argmax(axis=0))
    assert not s.intervals


def test_cli_torques_then_stats_with_trajectory(tmp_path):
    """The documented pipeline: rnea torques, then rnea stats with --trajectory for qd,
    against numpy on the two tables; UR5's URDF limits are crossed, so --check-limits
    gives exit status 3 and still writes the outputs."""
    from rnea.trajectory import sine_trajectory
    from rnea.trajectory import write_csv as write_traj

    t, q, qd, qdd = sine_trajectory(6, 400, 0.005, seed=3)
    traj = tmp_path / "traj.csv"
    write_traj(traj, t, 3 * q, 3 * qd, 9 * qdd)
    tau_path = tmp_path / "tau.csv"
    rnea_cli("torques", URDF, traj, "-o", tau_path)
    out, ivs = tmp_path / "stats.csv", tmp_path / "iv.csv"
    args = ["stats", tau_path, "--robot", URDF, "--trajectory", traj, "-o", out, "--intervals", ivs]
    result = invoke(args)
    assert result.exit_code == 0, result.output
    assert "rnea: limit: joint" in result.stderr
    result = invoke([*args, "--check-limits"])
    assert result.exit_code == 3, result.output
    assert result.stdout == ""
    _, tau = read_csv(tau_path)
    tau = tau[:, 1:]
    qd_read = read_csv(traj)[1][:, 7:13]
    lines = out.read_text().splitlines()
    assert lines[0] == (
        "joint,peak_abs,t_peak,rms,mean_abs,peak_power,rms_power,effort_limit,"
        "effort_margin,velocity_limit,velocity_margin"
    )
    values = np.array([line.split(",")[1:] for line in lines[1:]], dtype=float)
    assert [line.split(",")[0] for line in lines[1:]] == list(
        rnea.load_robot(str(URDF)).joint_names
    )
    np.testing.assert_array_equal(values[:, 0], np.abs(tau).max(axis=0))
    np.testing.assert_allclose(values[:, 2], np.sqrt(np.mean(tau**2, axis=0)), rtol=1e-13)
    np.testing.assert_array_equal(values[:, 4], np.abs(tau * qd_read).max(axis=0))
    np.testing.assert_array_equal(values[:, 6], [150, 150, 150, 28, 28, 28])
    np.testing.assert_array_equal(
        values[:, 9], np.array([3.15] * 3 + [3.2] * 3) - np.abs(qd_read).max(axis=0)
    )
    assert len(ivs.read_text().splitlines()) > 1
    # Within the limits: exit 0 with --check-limits, nothing on stderr, text on stdout.
    write_traj(traj, t, q / 3, qd / 3, qdd / 9)
    rnea_cli("torques", URDF, traj, "-o", tau_path)
    result = invoke(["stats", tau_path, "--robot", URDF, "--trajectory", traj, "--check-limits"])
    assert result.exit_code == 0
    assert result.stderr == ""
    assert result.stdout.splitlines()[0].split()[:3] == ["joint", "peak_abs", "t_peak"]
    assert len(result.stdout.splitlines()) == 7


def test_stats_errors(fails, tmp_path):
    write_csv("tau.csv", ["t", "tau1", "tau2"], [[0, 1, 2], [1, 3, 4]])
    write_csv("short.csv", ["t", "qd1", "qd2"], [[0, 1, 2]])
    write_csv("other.csv", ["t", "qd1", "qd2"], [[0, 1, 2], [2, 1, 2]])
    write_csv("none.csv", ["t", "x"], [[0, 1]])
    fails(["stats", "none.csv"], "none.csv: header: no torque columns")
    fails(["stats", "tau.csv", "--trajectory", "short.csv"], "short.csv", "fewer rows")
    fails(
        ["stats", "tau.csv", "--trajectory", "other.csv"], "other.csv: row 2, column t", "differs"
    )
    fails(["stats", "tau.csv", "-o", "tau.csv"], "same as the input")
    fails(["stats", "tau.csv", "--robot", "mr-3link"], "tau.csv: header", "tau3")


def test_urdf_limits_imported_for_ur5():
    model = rnea.load_robot(str(URDF))
    np.testing.assert_array_equal(model.effort_limit, [150, 150, 150, 28, 28, 28])
    np.testing.assert_array_equal(model.velocity_limit, [3.15, 3.15, 3.15, 3.2, 3.2, 3.2])
    assert model.has_limits
    # A locked joint's limit goes with it; the others keep theirs, by name.
    locked = rnea.load_robot(str(URDF), lock=["elbow_joint"])
    assert "elbow_joint" not in locked.joint_names
    np.testing.assert_array_equal(locked.effort_limit, [150, 150, 28, 28, 28])


URDF_TWO = """<robot name="two">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0"
    ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0"
    ixz="0" iyz="0"/></inertial></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0"
    ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit effort="0" velocity="2.5"/></joint>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
    <axis xyz="1 0 0"/><limit effort="40" lower="0" upper="1"/></joint>
</robot>"""


def test_urdf_zero_or_missing_limit_is_none(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(URDF_TWO)
    model = rnea.load_robot(str(path))
    np.testing.assert_array_equal(model.effort_limit, [np.inf, 40.0])
    np.testing.assert_array_equal(model.velocity_limit, [2.5, np.inf])


def test_limits_yaml_round_trip(tmp_path):
    model, _ = limited_robot(tmp_path, [60.0, None, 6.5], [None, 3.5, 1e-3])
    again = parse_yaml(to_yaml(model.to_dict()))
    np.testing.assert_array_equal(again.effort_limit, model.effort_limit)
    np.testing.assert_array_equal(again.velocity_limit, model.velocity_limit)
    assert "effort_limit" not in model.to_dict()["links"][1]
    ur5 = rnea.load_robot("ur5")  # the built-in file, imported from the URDF, keeps them
    np.testing.assert_array_equal(ur5.effort_limit, [150, 150, 150, 28, 28, 28])
    plain = rnea.load_robot("mr-3link")
    assert not plain.has_limits
    assert np.isinf(plain.effort_limit).all()


@pytest.mark.parametrize(
    ("key", "value", "fragment"),
    [
        ("effort_limit", 0.0, "effort_limit must be > 0"),
        ("velocity_limit", -2.0, "velocity_limit must be > 0"),
        ("effort_limit", [1, 2], "expected a number"),
        ("effort_limt", 1.0, "did you mean 'effort_limit'"),
    ],
)
def test_limit_yaml_errors(tmp_path, key, value, fragment):
    message = link_error(tmp_path, {key: value})
    assert "links[1]" in message, message
    assert fragment in message, message


MJCF_ACTUATED = """<mujoco>
  <worldbody>
    <body name="a"><joint name="j1" type="hinge" axis="0 0 1"/><geom size="0.1" mass="1"/>
      <body name="b" pos="0 0 0.5">
        <joint name="j2" type="hinge" axis="0 1 0" actuatorfrcrange="-7 9"
               actuatorfrclimited="true"/><geom size="0.1" mass="1"/>
        <body name="c" pos="0 0 0.5"><joint name="j3" type="slide" axis="1 0 0"/>
          <geom size="0.1" mass="1"/>
          <body name="d" pos="0 0 0.5"><joint name="j4" type="hinge" axis="1 0 0"/>
            <geom size="0.1" mass="1"/></body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="j1" gear="50" ctrlrange="-1 2" ctrllimited="true"/>
    <motor joint="j2" gear="3"/>
    <general joint="j3" gear="2" forcerange="-4 3" forcelimited="true"/>
    <position joint="j4" kp="10"/>
  </actuator>
</mujoco>"""


def test_mjcf_actuator_limits(tmp_path):
    """j1: a motor, |gear| max|ctrlrange| = 50 * 2; j2: the joint's actuatorfrcrange, 9;
    j3: |gear| max|forcerange| = 2 * 4; j4: a position servo without forcerange: none."""
    pytest.importorskip("mujoco")
    path = tmp_path / "act.xml"
    path.write_text(MJCF_ACTUATED)
    model = rnea.load_robot(str(path))
    np.testing.assert_array_equal(model.effort_limit, [100.0, 9.0, 8.0, np.inf])
    assert np.isinf(model.velocity_limit).all()


def test_stats_reads_columns_named_after_joints(tmp_path):
    """A table with tau_<joint> and qd_<joint> (as --names joints writes them), with
    --robot: the same figures as with tau1..n."""
    model = rnea.load_robot("mr-3link")
    rng = np.random.default_rng(9)
    tau, qd = rng.normal(size=(30, 3)), rng.normal(size=(30, 3))
    named = write_csv(
        tmp_path / "named.csv",
        [f"tau_{j}" for j in model.joint_names] + [f"qd_{j}" for j in model.joint_names],
        np.column_stack([tau, qd]),
    )
    plain = write_csv(
        tmp_path / "plain.csv",
        [f"tau{i}" for i in (1, 2, 3)] + [f"qd{i}" for i in (1, 2, 3)],
        np.column_stack([tau, qd]),
    )
    assert stats(named, model=model).columns == stats(plain, model=model).columns
    assert "peak_power" in stats(named, model=model).columns


def test_allow_nan_leaves_non_finite_values_out(tmp_path, fails):
    rng = np.random.default_rng(11)
    tau, qd = rng.normal(size=(50, 2)), rng.normal(size=(50, 2))
    tau[[3, 17], 0] = np.nan
    qd[8, 1] = np.inf
    path = write_csv(
        tmp_path / "tau.csv", ["tau1", "tau2", "qd1", "qd2"], np.column_stack([tau, qd])
    )
    s = stats(path, allow_nonfinite=True)
    assert s.skipped == 3
    np.testing.assert_array_equal(s.columns["peak_abs"], np.nanmax(np.abs(tau), axis=0))
    np.testing.assert_allclose(s.columns["rms"], np.sqrt(np.nanmean(tau**2, axis=0)), rtol=1e-13)
    P = tau * qd
    P[~np.isfinite(P)] = np.nan
    np.testing.assert_allclose(
        s.columns["rms_power"], np.sqrt(np.nanmean(P**2, axis=0)), rtol=1e-13
    )
    fails(["stats", path], "tau.csv: line 5 (row 4), column tau1", "not finite")
    result = invoke(["stats", path, "--allow-nan"])
    assert result.exit_code == 0
    assert "3 non-finite value(s) left out" in result.stderr


def test_stats_of_an_opensim_sto_from_torques(tmp_path):
    """rnea torques ... -o tau.sto (OpenSim's <joint>_moment columns, time), then stats with
    --robot: the figures of the CSV output's."""
    from rnea.trajectory import sine_trajectory
    from rnea.trajectory import write_csv as write_traj

    t, q, qd, qdd = sine_trajectory(6, 50, 0.01, seed=1)
    traj = tmp_path / "traj.csv"
    write_traj(traj, t, q, qd, qdd)
    rnea_cli("torques", "ur5", traj, "-o", tmp_path / "tau.csv")
    result = invoke(["torques", "ur5", traj, "-o", tmp_path / "tau.sto"])
    if result.exit_code != 0:
        pytest.skip("no OpenSim output in this build")
    model = rnea.load_robot("ur5")
    a = stats(str(tmp_path / "tau.csv"), model=model).columns
    b = stats(str(tmp_path / "tau.sto"), model=model).columns
    assert a["joint"] == b["joint"]
    np.testing.assert_allclose(b["peak_abs"], a["peak_abs"], rtol=1e-12)
    np.testing.assert_allclose(b["rms"], a["rms"], rtol=1e-12)


def test_fewer_torque_columns_than_joints_names_the_missing(fails, workdir):
    write_csv("tau4.csv", ["t"] + [f"tau{i + 1}" for i in range(4)], [[0, 1, 2, 3, 4]])
    fails(
        ["stats", "--robot", "ur5", "tau4.csv", "-o", "OUT"],
        "tau4.csv",
        "missing torque columns tau5, tau6",
        "ur5 (6 joints",
    )


def test_torque_columns_after_a_missing_one_are_not_left_unread(fails, workdir):
    # without a robot the joints are tau1..tauk: tau3.. past a missing tau2 would go unread
    write_csv("gap.csv", ["t", "tau1", "tau3", "tau4"], [[0, 1, 3, 4]])
    fails(
        ["stats", "gap.csv", "-o", "OUT"],
        "gap.csv",
        "missing torque column tau2",
        "tau3, tau4 after it",
    )
    r = invoke(["stats", "gap.csv", "--ignore-extra"])
    assert r.exit_code == 0
    assert r.stdout.split()[5:6] == ["j1"]
    assert "j2" not in r.stdout


@pytest.mark.parametrize(
    ("robot", "fragments"),
    [
        ([], ("no limit to check", "--robot")),
        (["--robot", "mr-3link"], ("no limit to check", "mr-3link has no effort or velocity")),
    ],
)
def test_check_limits_with_no_limit_to_check_says_so(fails, workdir, robot, fragments):
    write_csv("tau.csv", ["t"] + [f"tau{i + 1}" for i in range(3)], [[0, 1, 2, 3]])
    fails(["stats", "tau.csv", "--check-limits", "-o", "OUT", *robot], *fragments)
    # Without --check-limits the figures are all there is to give: no error.
    assert invoke(["stats", "tau.csv", *robot]).exit_code == 0
