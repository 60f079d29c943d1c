"""ROS bags of sensor_msgs/JointState (``rnea import-bag``, a bag given to ``rnea torques``):
bags written here with rosbags' writers (ROS 2 sqlite3 and MCAP, ROS 1), with joints out of
order, messages carrying subsets, a duplicate, an out-of-order stamp and a gap; the table
equals the values written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import invoke, read_csv

import rnea

rosbags = pytest.importorskip("rosbags")

from rosbags.typesys import Stores, get_typestore  # noqa: E402

JOINTS = rnea.load_robot("ur5").joint_names
T0 = 1_700_000_000 * 10**9 + 123_456_000  # ns
DT = 2_000_000  # 2 ms


def truth(rows=100, seed=4):
    """Stamps (ns) and the joint values per row, in the robot's order."""
    rng = np.random.default_rng(seed)
    t = T0 + DT * np.arange(rows)
    s = (t - T0) * 1e-9
    a, f, p = rng.uniform(0.2, 1, 6), rng.uniform(0.5, 2, 6), rng.uniform(0, 6, 6)
    q = a * np.sin(2 * np.pi * f * s[:, None] + p)
    qd = a * 2 * np.pi * f * np.cos(2 * np.pi * f * s[:, None] + p)
    tau = rng.normal(0, 10, (rows, 6))
    return t, q, qd, tau


def messages(t, q, qd, tau, *, messy=True):
    """(receive time, stamp, names, pos, vel, eff) in write order. messy: rows 10..19 as
    two subset messages 0.1 ms apart, row 30 twice, rows 40 and 41 swapped, rows 60..69
    left out (a gap), and a joint the robot has not."""
    order = [3, 0, 5, 1, 4, 2]  # the bag's own order of the joints
    names = [JOINTS[i] for i in order]
    out = []
    k = 0
    rows = list(range(len(t)))
    if messy:
        rows = [r for r in rows if not 60 <= r < 70]
        i40 = rows.index(40)
        rows[i40], rows[i40 + 1] = rows[i40 + 1], rows[i40]
    for r in rows:
        recv = T0 + DT * k + 777_000
        k += 1
        if messy and 10 <= r < 20:
            for part, shift in ((order[:3], 0), (order[3:], 100_000)):
                out.append(
                    (
                        recv + shift,
                        int(t[r]) + shift,
                        [JOINTS[i] for i in part],
                        q[r, part],
                        qd[r, part],
                        tau[r, part],
                    )
                )
            continue
        extra = ["gripper_joint"] if messy else []
        out.append(
            (
                recv,
                int(t[r]),
                names + extra,
                np.r_[q[r, order], [0.5] * len(extra)],
                np.r_[qd[r, order], [0.0] * len(extra)],
                np.r_[tau[r, order], [0.0] * len(extra)],
            )
        )
        if messy and r == 30:
            out.append((recv + 1000, *out[-1][1:]))
    return out


def write_bag(path, msgs, kind, stamps=True):
    """A bag of ``msgs`` on /joint_states: kind 'sqlite3', 'mcap' or 'ros1'."""
    if kind == "ros1":
        from rosbags.rosbag1 import Writer

        ts = get_typestore(Stores.ROS1_NOETIC)
        serialize = ts.serialize_ros1
        writer = Writer(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        ts = get_typestore(Stores.ROS2_HUMBLE)
        serialize = ts.serialize_cdr
        plugin = StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(path, version=8, storage_plugin=plugin)
    JS = ts.types["sensor_msgs/msg/JointState"]
    H = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    with writer as w:
        conn = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=ts)
        other = w.add_connection("/other", "std_msgs/msg/String", typestore=ts)
        for k, (recv, stamp, names, pos, vel, eff) in enumerate(msgs):
            stamp = stamp if stamps else 0
            header = dict(stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id="")
            if kind == "ros1":
                header["seq"] = k
            m = JS(
                header=H(**header),
                name=list(names),
                position=np.asarray(pos, float),
                velocity=np.asarray(vel, float),
                effort=np.asarray(eff, float),
            )
            w.write(conn, recv, serialize(m, "sensor_msgs/msg/JointState"))
            if k == 3:
                S = ts.types["std_msgs/msg/String"]
                w.write(other, recv, serialize(S(data="x"), "std_msgs/msg/String"))
    return Path(path)


def expected_rows(messy=True):
    t, q, qd, tau = truth()
    keep = np.array([not (messy and 60 <= r < 70) for r in range(len(t))])
    return ((t[keep] - t[keep][0]) * 1e-9, q[keep], qd[keep], tau[keep])


BAG_NAMES = {"sqlite3": "run_sqlite", "mcap": "run_mcap", "ros1": "run.bag"}


@pytest.mark.parametrize("kind", ["sqlite3", "mcap", "ros1"])
@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_import_bag_merges_sorts_and_reports(workdir, monkeypatch, kind, fmt):
    from rnea.io import bags

    monkeypatch.setattr(bags, "_BLOCK", 7)  # the messages' arrays grow across blocks
    bag = write_bag(BAG_NAMES[kind], messages(*truth()), kind)
    result = invoke(["import-bag", bag, "--robot", "ur5", "-o", f"traj.{fmt}"])
    assert result.exit_code == 0, result.output
    err = result.stderr
    assert "1 duplicate message(s) dropped" in err
    assert "1 message(s) out of order by stamp, sorted" in err
    assert "1 gap(s) longer than 5 times the median step 0.002 s" in err
    assert "0.022 s long" in err
    assert "1 joint(s) the robot has not, left out: gripper_joint" in err
    assert "no header stamp" not in err
    assert "dropped that lack" not in err
    assert len(err.splitlines()) == 4
    if fmt == "csv":
        header, data = read_csv("traj.csv")
        cols = {h: data[:, j] for j, h in enumerate(header)}
    else:
        import pyarrow.parquet as pq

        tab = pq.read_table("traj.parquet")
        header = tab.column_names
        cols = {h: tab.column(h).to_numpy() for h in header}
    assert header == (
        ["t"]
        + [f"q{i}" for i in range(1, 7)]
        + [f"qd{i}" for i in range(1, 7)]
        + [f"tau_meas{i}" for i in range(1, 7)]
    )
    t, q, qd, tau = expected_rows()
    assert len(cols["t"]) == 90
    np.testing.assert_allclose(cols["t"], t, rtol=0, atol=1e-12)
    for i in range(6):
        np.testing.assert_array_equal(cols[f"q{i + 1}"], q[:, i])
        np.testing.assert_array_equal(cols[f"qd{i + 1}"], qd[:, i])
        np.testing.assert_array_equal(cols[f"tau_meas{i + 1}"], tau[:, i])


def test_zero_stamps_take_the_receive_time_and_absolute_time(workdir):
    msgs = messages(*truth(), messy=False)
    bag = write_bag("zero.bag", msgs, "ros1", stamps=False)
    result = invoke(["import-bag", bag, "--robot", "ur5", "-o", "z.csv", "--absolute-time"])
    assert result.exit_code == 0, result.output
    assert (
        "100 of 100 messages have no header stamp (zero): the bag's receive time" in result.stderr
    )
    _header, data = read_csv("z.csv")
    recv = np.array([m[0] for m in msgs]) * 1e-9
    np.testing.assert_allclose(data[:, 0], recv, rtol=1e-15)


def test_torques_reads_a_bag_as_import_bag_writes_it(workdir):
    """rnea torques ur5 BAG --derive equals import-bag then torques on the table."""
    bag = write_bag("clean_mcap", messages(*truth(), messy=False), "mcap")
    r1 = invoke(["import-bag", bag, "-r", "ur5", "-o", "traj.csv"])
    assert r1.exit_code == 0, r1.output
    assert r1.stderr == "", r1.output
    r2 = invoke(["torques", "ur5", "traj.csv", "--derive", "-o", "a.csv"])
    r3 = invoke(["torques", "ur5", bag, "--derive", "--topic", "/joint_states", "-o", "b.csv"])
    assert r2.exit_code == 0, (r2.output, r3.output)
    assert r3.exit_code == 0, (r2.output, r3.output)
    assert Path("a.csv").read_bytes() == Path("b.csv").read_bytes()
    # The .mcap file itself, and a messy bag's notes on stderr through torques.
    mcap = next(Path("clean_mcap").glob("*.mcap"))
    assert invoke(["torques", "ur5", mcap, "--derive", "-o", "c.csv"]).exit_code == 0
    assert Path("c.csv").read_bytes() == Path("a.csv").read_bytes()
    write_bag("messy.bag", messages(*truth()), "ros1")
    r4 = invoke(
        ["torques", "ur5", "messy.bag", "--derive", "--derive-method", "central", "-o", "d.csv"]
    )
    assert r4.exit_code == 0, r4.output
    assert "rnea: warning: messy.bag: /joint_states: 1 duplicate" in r4.stderr


def test_velocity_missing_in_some_rows_leaves_qd_out(workdir):
    msgs = messages(*truth(), messy=False)
    recv, stamp, names, pos, _vel, eff = msgs[5]
    msgs[5] = (recv, stamp, names, pos, [], eff)
    write_bag("v.bag", msgs, "ros1")
    result = invoke(["import-bag", "v.bag", "-r", "ur5", "-o", "v.csv"])
    assert result.exit_code == 0, result.output
    assert "velocity missing in 1 of 100 rows (first at t=0.01 s)" in result.stderr
    header, _ = read_csv("v.csv")
    assert not any(h.startswith("qd") for h in header)
    assert "tau_meas1" in header


def test_bag_errors(fails, workdir):
    t, q, qd, tau = truth()
    msgs = messages(t, q, qd, tau, messy=False)
    write_bag("ok.bag", msgs, "ros1")
    fails(
        ["import-bag", "ok.bag", "-r", "ur5", "--topic", "/js", "-o", "OUT"],
        "ok.bag: no topic /js in the bag (JointState topics: /joint_states)",
    )
    fails(
        ["import-bag", "ok.bag", "-r", "ur5", "--topic", "/other", "-o", "OUT"],
        "carries std_msgs/msg/String",
    )
    # A robot joint the bag never names.
    short = [(m[0], m[1], m[2][1:], m[3][1:], m[4][1:], m[5][1:]) for m in msgs]
    write_bag("short.bag", short, "ros1")
    fails(
        ["import-bag", "short.bag", "-r", "ur5", "-o", "OUT"],
        f"short.bag: robot joint {JOINTS[3]} not in any message on /joint_states",
    )
    # NaN: refused unless --allow-nan, as in tables.
    recv, stamp, names, pos, vel, eff = msgs[7]
    vel = np.array(vel, float)
    vel[2] = np.nan
    msgs[7] = (recv, stamp, names, pos, vel, eff)
    write_bag("nan.bag", msgs, "ros1")
    fails(
        ["import-bag", "nan.bag", "-r", "ur5", "-o", "OUT"],
        "nan.bag: /joint_states message 8: velocity nan of joint",
        "--allow-nan",
    )
    result = invoke(["import-bag", "nan.bag", "-r", "ur5", "-o", "n.csv", "--allow-nan"])
    assert result.exit_code == 0, result.output
    Path("notabag.bag").write_bytes(b"hello")
    fails(
        ["import-bag", "notabag.bag", "-r", "ur5", "-o", "OUT"],
        "notabag.bag: not a readable ROS bag",
    )
    fails(["torques", "ur5", "short.bag", "--derive", "-o", "OUT"], "short.bag: robot joint")


def test_bags_are_not_for_batches(fails, workdir):
    write_bag("a.bag", messages(*truth(rows=10), messy=False), "ros1")
    fails(
        ["torques", "ur5", "a.bag", "--derive", "--out-dir", "out"],
        "a.bag: a ROS bag is read as one TRAJ",
    )


def test_effort_in_some_messages_only_is_said_when_left_out(workdir):
    """The arm's messages carry efforts, the wrist's (merged into the same rows) do not:
    no row has every effort, and the tau_meas columns left out are said so."""
    t, q, qd, tau = truth(rows=40)
    msgs = []
    for r in range(len(t)):
        arm, wrist = [0, 1, 2], [3, 4, 5]
        recv = T0 + DT * r + 777_000
        msgs.append((recv, int(t[r]), [JOINTS[i] for i in arm], q[r, arm], qd[r, arm], tau[r, arm]))
        msgs.append(
            (
                recv + 50_000,
                int(t[r]) + 50_000,
                [JOINTS[i] for i in wrist],
                q[r, wrist],
                qd[r, wrist],
                [],
            )
        )
    write_bag("e.bag", msgs, "ros1")
    result = invoke(["import-bag", "e.bag", "-r", "ur5", "-o", "e.csv"])
    assert result.exit_code == 0, result.output
    line = [x for x in result.stderr.splitlines() if "effort" in x]
    assert len(line) == 1, result.stderr
    assert line[0].startswith(
        "rnea: warning: e.bag: /joint_states: effort in 40 of 80 "
        "messages only (never for wrist_1_joint, wrist_2_joint, "
        "wrist_3_joint)"
    )
    assert "tau_meas columns are left out" in line[0]
    header, data = read_csv("e.csv")
    assert "tau_meas1" not in header
    assert "qd6" in header
    assert len(data) == 40
    np.testing.assert_array_equal(data[:, header.index("qd4")], qd[:, 3])


@pytest.mark.parametrize("tolerance", ["inf", "1e300", "1e10"])
def test_a_huge_merge_tolerance_merges_every_message(workdir, tolerance):
    write_bag("m.bag", messages(*truth(), messy=True), "ros1")
    default = invoke(["import-bag", "m.bag", "-r", "ur5"])
    huge = invoke(["import-bag", "m.bag", "-r", "ur5", "--merge-tolerance", tolerance])
    assert huge.exit_code == 0, huge.output
    # Every message names every joint or merges with the next: the same rows.
    assert huge.stdout == default.stdout
    from rnea.io.bags import read_bag

    with pytest.raises(rnea.RneaError, match="`merge_tolerance` must be >= 0 s"):
        read_bag("m.bag", JOINTS, merge_tolerance="soon")


def test_import_bag_shows_progress_on_a_terminal(workdir, monkeypatch):
    import io
    import sys

    from rnea.io import bags

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    write_bag("p.bag", messages(*truth(rows=30), messy=False), "ros1")
    monkeypatch.setattr(bags, "PROGRESS_DELAY", 0.0)
    term = Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    table = bags.read_bag("p.bag", JOINTS)
    assert table.rows == 30
    assert "rnea import-bag" in term.getvalue()
    assert term.getvalue().endswith("\r\x1b[2K")
    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    bags.read_bag("p.bag", JOINTS)
    assert pipe.getvalue() == ""
