"""Outputs never destroy what is not theirs, on every command: a device or FIFO at an
output path is written in place (never replaced by a file), no output may be an input
(stdin's file, a bag directory's files, the files a model pulls in, the job file), every
output of a run is one commit (``rnea run --record`` included: all or none), a failure
leaves no temporary file, and messages name the user's path, never a temporary one.
Outputs that are one file under two names collide; a replaced output keeps its mode and
its symbolic link; a full disk names the output, not its temporary file.
"""

from __future__ import annotations

import errno
import os
import stat
import subprocess
import tempfile
import threading
from pathlib import Path

import numpy as np
import pytest
from conftest import (
    PLANAR,
    PLANAR_TABLE_COMMANDS,
    RUN,
    assert_one_line_error,
    invoke,
    ok,
    planar_trajectory,
    snapshot,
    temporaries,
    write_log,
    write_trajectory,
)

import rnea
from rnea.io import outputs, writer

DATA = Path(__file__).resolve().parent / "data"
URDF = DATA / "urdf" / "double_pendulum.urdf"


def measured(path="log.csv", rows=300, seed=0):
    """A planar-2r log: t, q, qd, qdd and its exact torques as tau_meas (identify's input),
    and the torques table tau.csv (stats' and plot's)."""
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-2, 2, (rows, 2)) for _ in range(3))
    t = np.arange(rows) * 0.01
    tau = rnea.inverse_dynamics(PLANAR, q, qd, qdd)
    write_log(path, t, q, qd, qdd, tau)
    np.savetxt(
        "tau.csv",
        np.column_stack([t, tau, qd]),
        delimiter=",",
        header="t,tau1,tau2,qd1,qd2",
        comments="",
    )
    return path


MJCF = """<mujoco model="one">
  <include file="arm.xml"/>
</mujoco>
"""
MJCF_ARM = """<mujocoinclude>
  <worldbody>
    <body name="l1">
      <joint name="j1" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.05" mass="1"/>
    </body>
  </worldbody>
</mujocoinclude>
"""


def setup_inputs():
    """Every command's inputs in the current directory; returns nothing."""
    measured()
    Path("main.xml").write_text(MJCF)
    Path("arm.xml").write_text(MJCF_ARM)
    Path("job.yaml").write_text(
        "command: torques\nrobot: planar-2r\ninput: log.csv\noutput: out.csv\n"
    )


#: (command line with {out} for the output, the output's extension). Every command that
#: writes a file.
WRITERS = [
    (["import-urdf", str(URDF), "-o", "{out}"], "yaml"),
    (["import-mjcf", "main.xml", "-o", "{out}"], "yaml"),
    (["identify", "planar-2r", "log.csv", "-o", "{out}"], "yaml"),
    (["identify", "planar-2r", "log.csv", "-o", "id.yaml", "--report", "{out}"], "txt"),
    (["stats", "tau.csv", "-o", "{out}"], "csv"),
    (["stats", "tau.csv", "--intervals", "{out}"], "csv"),
    (["plot", "tau.csv", "-o", "{out}"], "png"),
    (["run", "job.yaml", "--record", "{out}"], "yaml"),
    (["torques", "planar-2r", "log.csv", "-o", "{out}"], "csv"),
]
IDS = [" ".join(a[:1] + [x for x in a if x.startswith("-") and x != "-o"]) for a, _ in WRITERS]


@pytest.mark.skipif(os.geteuid() != 0, reason="mknod needs root")
@pytest.mark.parametrize(("args", "ext"), WRITERS, ids=IDS)
def test_a_device_at_an_output_path_stays_a_device(workdir, args, ext):
    setup_inputs()
    os.mkdir("x")
    dev = f"x/null.{ext}"
    os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # a /dev/null of our own
    ok([a.replace("{out}", dev) for a in args])
    assert stat.S_ISCHR(os.stat(dev).st_mode), "the device was replaced by a file"
    assert os.listdir("x") == [f"null.{ext}"]


SENTINEL = b"\0rnea-test-end\0"


def drain(path):
    """Read the FIFO ``path`` in a thread; returns a function that ends the reading and
    gives the bytes read. The FIFO is held open for reading and writing here, so a writer
    never blocks on the open and the end is our own sentinel, not a timeout."""
    fd = os.open(path, os.O_RDWR)
    got = []

    def read():
        buf = b""
        while not buf.endswith(SENTINEL):
            buf += os.read(fd, 1 << 16)
        got.append(buf[: -len(SENTINEL)])

    th = threading.Thread(target=read, daemon=True)
    th.start()

    def finish() -> bytes:
        os.write(fd, SENTINEL)
        th.join()
        os.close(fd)
        return got[0]

    return finish


@pytest.mark.parametrize(
    ("args", "ext"),
    [WRITERS[0], WRITERS[3], WRITERS[5], WRITERS[7]],
    ids=[IDS[0], IDS[3], IDS[5], IDS[7]],
)
def test_a_fifo_at_an_output_path_is_written_in_place(workdir, args, ext):
    setup_inputs()
    fifo = f"pipe.{ext}"
    os.mkfifo(fifo)
    finish = drain(fifo)
    ok([a.replace("{out}", fifo) for a in args])
    data = finish()
    assert stat.S_ISFIFO(os.stat(fifo).st_mode), "the FIFO was replaced by a file"
    assert len(data) > 10
    assert temporaries(workdir) == []


@pytest.mark.parametrize("ext", ["png", "pdf"])
def test_a_figure_is_written_in_place_into_a_fifo(workdir, ext):
    # matplotlib's PNG and PDF writers seek in the file they write: a FIFO cannot
    setup_inputs()
    fifo = f"figure.{ext}"
    os.mkfifo(fifo)
    finish = drain(fifo)
    ok(["plot", "tau.csv", "-o", fifo])
    data = finish()
    assert stat.S_ISFIFO(os.stat(fifo).st_mode), "the FIFO was replaced by a file"
    assert data.startswith(b"\x89PNG" if ext == "png" else b"%PDF")
    assert data.rstrip().endswith(b"IEND\xaeB`\x82" if ext == "png" else b"%%EOF")
    assert temporaries(workdir) == []


# ---------------------------------------------------------------------------------------
# No output is an input


def test_an_output_inside_an_input_bag_directory_is_refused(fails):
    pytest.importorskip("rosbags")
    from test_bags import messages, truth, write_bag

    bag = str(write_bag("run_mcap", messages(*truth(), messy=False), "mcap"))
    for out in (f"{bag}/metadata.yaml", f"{bag}/x.mcap", f"{bag}/new.csv"):
        fails(["import-bag", bag, "--robot", "ur5", "-o", out], out, "bag directory")
    fails(["torques", "ur5", bag, "--derive", "-o", f"{bag}/x.db3"], "x.db3", "bag directory")
    mcap = next(Path(bag).glob("*.mcap"))
    fails(["import-bag", bag, "--robot", "ur5", "-o", str(mcap)], mcap.name)


def test_a_bag_directory_is_an_input_through_its_own_file_and_hard_links(fails):
    pytest.importorskip("rosbags")
    from test_bags import messages, truth, write_bag

    bag = str(write_bag("run_mcap", messages(*truth(), messy=False), "mcap"))
    mcap = next(Path(bag).glob("*.mcap"))
    # BAG as the bag's .mcap file alone: its metadata.yaml is still part of the bag
    fails(
        ["import-bag", str(mcap), "--robot", "ur5", "-o", f"{bag}/metadata.yaml"],
        "metadata.yaml",
        "bag directory",
    )
    os.link(f"{bag}/metadata.yaml", "meta-link.yaml")
    os.link(mcap, "mcap-link.mcap")
    for out in ("meta-link.yaml", "mcap-link.mcap"):
        fails(["import-bag", bag, "--robot", "ur5", "-o", out], out, "same as the input")


def test_a_job_cannot_write_over_its_own_job_file(fails):
    measured()
    Path("j.yaml").write_text(
        "command: torques\nrobot: planar-2r\ninput: log.csv\noutput: j.yaml\n"
    )
    fails(["run", "j.yaml"], "j.yaml", "input")
    Path("k.yaml").write_text("command: stats\ninput: tau.csv\nintervals: k.yaml\n")
    fails(["run", "k.yaml"], "k.yaml", "input")
    # The record may not be another output either.
    Path("r.yaml").write_text(
        "command: torques\nrobot: planar-2r\ninput: log.csv\noutput: out.csv\n"
    )
    fails(["run", "r.yaml", "--record", "out.csv"], "out.csv")


def test_a_record_over_one_of_the_commands_dumps_is_refused(fails):
    # the dumps are named as the command runs, inside --dump-dir: not in the job's outputs
    measured()
    os.mkdir("dd")
    Path("d.yaml").write_text(
        "command: torques\nrobot: planar-2r\ninput: log.csv\noutput: out.csv\ndump_dir: dd\n"
    )
    fails(["run", "d.yaml", "--record", "dd/twists.csv"], "dd/twists.csv", "two outputs")


def test_a_record_over_a_file_of_an_input_directory_is_refused(fails):
    measured()
    os.mkdir("logs")
    Path("logs/a.csv").write_bytes(Path("log.csv").read_bytes())
    Path("b.yaml").write_text("command: torques\nrobot: planar-2r\ninputs: [logs]\nout_dir: out\n")
    fails(["run", "b.yaml", "--record", "logs/a.csv"], "logs/a.csv", "same as the input")
    assert not os.path.exists("out")


def test_stdin_redirected_from_the_output_file_is_refused(workdir):
    measured()
    before = Path("log.csv").read_bytes()
    for args in (["torques", "planar-2r", "-", "-o", "log.csv"], ["stats", "-", "-o", "log.csv"]):
        with open("log.csv", "rb") as f:
            p = subprocess.run(RUN + args, stdin=f, capture_output=True, timeout=120)
        err = p.stderr.decode().splitlines()
        assert p.returncode == 1, err
        assert len(err) == 1, err
        assert err[0].startswith(
            "rnea: error: log.csv: output path is the same as the input file (stdin's file)"
        ), err
        assert Path("log.csv").read_bytes() == before
    # Redirected from another file, and from /dev/null to /dev/null, it runs.
    with open("log.csv", "rb") as f:
        p = subprocess.run(
            [*RUN, "torques", "planar-2r", "-", "-o", "t.csv"],
            stdin=f,
            capture_output=True,
            timeout=120,
        )
    assert p.returncode == 0, p.stderr


URDF_WITH_MESH = """<robot name="r">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><origin xyz="0.5 0 0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="meshes/l1.stl"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit effort="10" velocity="1" lower="-1" upper="1"/></joint>
</robot>
"""


def test_files_a_model_pulls_in_are_inputs(fails):
    setup_inputs()
    # An MJCF's <include>d file: for import-mjcf and for a command taking it as ROBOT.
    fails(["import-mjcf", "main.xml", "-o", "arm.xml"], "arm.xml", "main.xml")
    Path("q.csv").write_text("q1,qd1,qdd1\n0.1,0.2,0.3\n")
    fails(["torques", "main.xml", "q.csv", "-o", "arm.xml"], "arm.xml", "main.xml")
    # A URDF's mesh.
    Path("meshes").mkdir()
    Path("meshes/l1.stl").write_bytes(b"solid l1\nendsolid l1\n")
    Path("m.urdf").write_text(URDF_WITH_MESH)
    fails(["import-urdf", "m.urdf", "-o", "meshes/l1.stl"], "l1.stl", "m.urdf")
    fails(["gravity", "m.urdf", "q.csv", "-o", "meshes/l1.stl"], "l1.stl")
    # stats and plot take a robot too.
    fails(["stats", "tau.csv", "--robot", "m.urdf", "-o", "m.urdf"], "m.urdf")


def test_the_files_a_model_pulls_in_are_listed_as_mujoco_and_urdf_resolve_them(workdir):
    from rnea.model import mjcf, urdf

    Path("sub").mkdir()
    Path("m.xml").write_text(
        '<mujoco><compiler meshdir="meshes" texturedir="tex"/>'
        '<include file="sub/a.xml"/><asset><mesh file="base.stl"/>'
        '<texture name="t" type="2d" file="wood.png"/></asset></mujoco>'
    )
    Path("sub/a.xml").write_text(
        '<mujocoinclude><asset><hfield name="h" file="h.png"/></asset></mujocoinclude>'
    )
    here = os.getcwd()
    assert sorted(mjcf.referenced_files("m.xml")) == sorted(
        os.path.join(here, f)
        for f in ("sub/a.xml", "meshes/base.stl", "tex/wood.png", "meshes/h.png")
    )
    Path("r.urdf").write_text(
        '<robot name="r"><link name="a"><visual><geometry>'
        '<mesh filename="package://p/x.stl"/></geometry></visual>'
        '<collision><geometry><mesh filename="file:///abs/y.stl"/>'
        "</geometry></collision><visual><geometry>"
        '<mesh filename="m/z.dae"/></geometry></visual></link></robot>'
    )
    assert urdf.referenced_files("r.urdf") == ["/abs/y.stl", os.path.join(here, "m/z.dae")]


ROBOT_COMMANDS = [
    ["torques", "arm.yaml", "log.csv"],
    ["simulate", "arm.yaml", "tau.csv", "--q0", "0,0"],
    ["derive", "--robot", "arm.yaml", "log.csv"],
    ["parameters", "arm.yaml"],
    ["regressor", "arm.yaml", "log.csv"],
    ["identify", "arm.yaml", "log.csv"],
    ["stats", "tau.csv", "--robot", "arm.yaml"],
    ["plot", "tau.csv", "--robot", "arm.yaml"],
]


@pytest.mark.parametrize("args", ROBOT_COMMANDS, ids=lambda a: a[0])
def test_the_robot_file_is_an_input_of_every_command(fails, args):
    measured()
    Path("arm.yaml").write_bytes(rnea.model.builtin.builtin_path("planar-2r").read_bytes())
    fails([*args, "-o", "arm.yaml"], "arm.yaml", "same as the input")


def test_the_robot_file_is_an_input_of_import_bag(fails):
    pytest.importorskip("rosbags")
    from test_bags import messages, truth, write_bag

    bag = str(write_bag("run.bag", messages(*truth(), messy=False), "ros1"))
    Path("arm.yaml").write_bytes(rnea.model.builtin.builtin_path("ur5").read_bytes())
    fails(["import-bag", bag, "--robot", "arm.yaml", "-o", "arm.yaml"], "arm.yaml")


def test_a_robot_given_as_a_pipe_is_read_once_in_a_batch(workdir):
    for k in range(2):
        write_trajectory(f"logs/f{k}.csv", 20, seed=k, n=2)
    text = rnea.model.builtin.builtin_path("planar-2r").read_bytes()
    r, w = os.pipe()
    p = subprocess.Popen(
        [*RUN, "torques", f"/dev/fd/{r}", "logs", "--out-dir", "out", "-j", "1"],
        pass_fds=(r,),
        stderr=subprocess.PIPE,
    )
    os.close(r)
    os.write(w, text)
    os.close(w)
    err = p.communicate(timeout=120)[1].decode()
    assert p.returncode == 0, err
    for k in range(2):
        ok(["torques", "planar-2r", f"logs/f{k}.csv", "-o", f"ref{k}.csv"])
        assert Path(f"out/f{k}.csv").read_bytes() == Path(f"ref{k}.csv").read_bytes()


# ---------------------------------------------------------------------------------------
# One commit for a run, its record included


def test_a_bad_record_destination_leaves_every_output_unwritten(fails):
    setup_inputs()
    fails(["run", "job.yaml", "--record", "nodir/r.job.yaml"], "nodir")
    assert not Path("out.csv").exists()


def test_a_batch_jobs_record_in_a_directory_nobody_makes_writes_nothing(fails):
    # a batch commits each file as it is done: the record is checked before it runs
    measured()
    Path("b.yaml").write_text(
        "command: torques\nrobot: planar-2r\ninputs: [log.csv]\nout_dir: made\n"
    )
    fails(["run", "b.yaml", "--record", "made/sub/r.yaml"], "made/sub/r.yaml", "does not exist")
    assert not os.path.exists("made")


def test_a_record_that_cannot_be_put_in_place_takes_back_the_outputs(workdir, monkeypatch):
    setup_inputs()
    Path("out.csv").write_text("old\n")
    real = outputs.install

    def install(tmp, target):
        if target.endswith(".job.yaml"):
            raise OSError(errno.EIO, "Input/output error", tmp)
        return real(tmp, target)

    monkeypatch.setattr(outputs, "install", install)
    r = invoke(["run", "job.yaml"])
    assert r.exit_code == 1
    assert r.stderr.startswith("rnea: error: ")
    assert "out.job.yaml: Input/output error" in r.stderr
    assert ".rnea-" not in r.stderr
    assert Path("out.csv").read_text() == "old\n"
    assert not Path("out.job.yaml").exists()
    assert temporaries(workdir) == []


# ---------------------------------------------------------------------------------------
# Messages name the user's path


@pytest.mark.parametrize(("args", "ext"), WRITERS, ids=IDS)
def test_a_read_only_directory_is_named_by_the_users_path(workdir, monkeypatch, args, ext):
    setup_inputs()
    os.mkdir("ro")
    real = tempfile.mkstemp

    def mkstemp(suffix=None, prefix=None, dir=None, text=False):
        if prefix == ".rnea-":  # an output's temporary file, in a read-only file system
            raise OSError(
                errno.EROFS, "Read-only file system", os.path.join(dir, f".rnea-abcd1234{suffix}")
            )
        return real(suffix, prefix, dir, text)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    out = f"ro/out.{ext}"
    before = snapshot(workdir)
    r = invoke([a.replace("{out}", out) for a in args])
    assert r.exit_code == 1, r.output
    lines = r.stderr.splitlines()
    assert lines[-1] == f"rnea: error: {out}: Read-only file system", lines
    assert snapshot(workdir) == before


def test_a_batch_into_a_read_only_directory_names_each_output(workdir, monkeypatch):
    setup_inputs()
    os.mkdir("logs")
    os.mkdir("ro")
    for name in ("a.csv", "b.csv"):
        Path(f"logs/{name}").write_bytes(Path("log.csv").read_bytes())
    real = tempfile.mkstemp

    def mkstemp(suffix=None, prefix=None, dir=None, text=False):
        if prefix == ".rnea-":
            raise OSError(
                errno.EROFS, "Read-only file system", os.path.join(dir, f".rnea-abcd1234{suffix}")
            )
        return real(suffix, prefix, dir, text)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    r = invoke(["torques", "planar-2r", "logs", "--out-dir", "ro", "-j", "1"])
    assert r.exit_code == 1, r.output
    errors = [x for x in r.stderr.splitlines() if x.startswith("rnea: error: ")]
    assert errors == [f"rnea: error: ro/{n}: Read-only file system" for n in ("a.csv", "b.csv")]
    assert os.listdir("ro") == []


@pytest.mark.parametrize(
    "args", [["-o", "ro/id.yaml"], ["-o", "id.yaml", "--report", "ro/r.md"]], ids=["o", "report"]
)
def test_identify_checks_its_destinations_before_the_fit(workdir, monkeypatch, fails, args):
    """A read-only destination of identify is one line before any log is read (it once
    fitted, printed the whole report, then failed at the commit)."""
    setup_inputs()
    os.mkdir("ro")
    real = tempfile.mkstemp

    def mkstemp(suffix=None, prefix=None, dir=None, text=False):
        if prefix == ".rnea-" and os.path.basename(dir) == "ro":
            raise OSError(
                errno.EROFS, "Read-only file system", os.path.join(dir, f".rnea-abcd1234{suffix}")
            )
        return real(suffix, prefix, dir, text)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    from rnea.jobs import identify

    def unread(*a, **k):
        raise AssertionError("a log was read before the destinations were checked")

    monkeypatch.setattr(identify._Reader, "read", unread)
    line = fails(["identify", "planar-2r", "log.csv", *args], "Read-only file system")
    assert line == f"rnea: error: {args[-1]}: Read-only file system"


# ---------------------------------------------------------------------------------------
# Interrupting a batch


def test_a_batch_job_records_into_the_output_directory_it_makes(workdir):
    for k in range(2):
        write_trajectory(f"logs/f{k}.csv", 10, seed=k, n=2)
    Path("b.yaml").write_text("command: torques\nrobot: planar-2r\ninputs: [logs]\nout_dir: out\n")
    ok(["run", "b.yaml"])
    assert sorted(os.listdir("out")) == ["b.job.yaml", "f0.csv", "f1.csv"]
    assert temporaries(workdir) == []


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize(
    "command",
    [
        ["import-urdf", str(DATA / "urdf" / "double_pendulum.urdf")],
        ["excite", "ur5", "--q-limits", "-3:3", "--duration", "2", "--harmonics", "2"],
    ],
)
def test_a_full_disk_behind_a_whole_file_output_names_it(command):
    """A full disk behind an output written whole (a YAML, a table) names the user's file,
    as the streamed tables do, not <stdout>."""
    res = invoke([*command, "-o", "/dev/full"])
    assert res.exit_code == 1, res.output
    assert res.stderr.strip() == "rnea: error: /dev/full: No space left on device"


# ---------------------------------------------------------------------------------------
# Outputs that collide


def test_an_output_inside_the_dump_dir_collides(fails):
    Path("in.csv").write_text(planar_trajectory())
    Path("D").mkdir()
    fails(
        ["torques", "planar-2r", "in.csv", "-o", "D/twists.csv", "--dump-dir", "D"],
        "D/twists.csv",
        "one file",
    )
    fails(
        ["torques", "planar-2r", "in.csv", "-o", "D/../D/wrenches.csv", "--dump-dir", "D"],
        "one file",
    )


@pytest.mark.parametrize("command", [*PLANAR_TABLE_COMMANDS, ["plot"]], ids=lambda c: c[0])
@pytest.mark.parametrize("link", ["hard", "symbolic"])
def test_an_output_that_is_the_input_under_another_name(fails, command, link):
    Path("in.csv").write_text(planar_trajectory())
    name = "alias.png" if command == ["plot"] else "alias.csv"
    (os.link if link == "hard" else os.symlink)("in.csv", name)
    fails([*command, "in.csv", "-o", name], "same as the input")


def test_batch_outputs_that_are_inputs_by_hard_link(workdir):
    Path("logs").mkdir()
    Path("logs/a.csv").write_text(planar_trajectory())
    Path("out").mkdir()
    os.link("logs/a.csv", "out/a.csv")
    before = snapshot(workdir)
    r = invoke(["torques", "planar-2r", "logs/a.csv", "--out-dir", "out"])
    assert_one_line_error(r, "overwrite an input")
    assert snapshot(workdir) == before


# ---------------------------------------------------------------------------------------
# All outputs of a run, or none


def _old_outputs():
    Path("tau.csv").write_text("old tau\n")
    Path("dr").mkdir()
    for f in ("twists.csv", "accelerations.csv", "transforms.csv", "joint_torques.csv"):
        Path("dr", f).write_text(f"old {f}\n")


def test_a_directory_appearing_at_a_dump_leaves_every_output_as_it_was(workdir, monkeypatch):
    Path("in.csv").write_text(planar_trajectory(50))
    _old_outputs()
    from rnea.jobs import torques as pipeline

    real = pipeline.newton_euler_rows

    def appear(*a, **k):
        os.makedirs("dr/wrenches.csv", exist_ok=True)
        return real(*a, **k)

    monkeypatch.setattr(pipeline, "newton_euler_rows", appear)
    r = invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dr"])
    assert_one_line_error(r, "dr/wrenches.csv", "directory")
    assert Path("tau.csv").read_text() == "old tau\n"
    assert Path("dr/twists.csv").read_text() == "old twists.csv\n"
    assert Path("dr/accelerations.csv").read_text() == "old accelerations.csv\n"
    assert temporaries(workdir) == []


def install_fails_at(monkeypatch, k: int, code: int, text: str):
    """Putting outputs in place fails at the k-th output with OSError(code, text)."""
    real = outputs.install
    calls = []

    def failing(tmp, target):
        calls.append(target)
        if len(calls) == k:
            raise OSError(code, text, target)
        return real(tmp, target)

    monkeypatch.setattr(outputs, "install", failing)


@pytest.mark.parametrize("exchange", [True, False])
def test_a_rename_that_fails_rolls_back_the_others(workdir, monkeypatch, exchange):
    Path("in.csv").write_text(planar_trajectory(50))
    _old_outputs()
    if not exchange:
        monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)
    install_fails_at(monkeypatch, 4, errno.EACCES, "Permission denied")
    before = snapshot(workdir)
    r = invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dr"])
    line = assert_one_line_error(r, "Permission denied")
    assert ".rnea-" not in line
    assert snapshot(workdir) == before  # the three renamed are back, no temporary left


def test_a_new_output_renamed_before_a_failure_is_removed(workdir, monkeypatch):
    Path("in.csv").write_text(planar_trajectory(50))
    install_fails_at(monkeypatch, 2, errno.ENOSPC, "No space left on device")
    before = snapshot(workdir)
    r = invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv", "--dump-dir", "dr"])
    assert_one_line_error(r, "No space left")
    assert snapshot(workdir) == before


# ---------------------------------------------------------------------------------------
# Modes, links and full disks


@pytest.mark.parametrize("command", [*PLANAR_TABLE_COMMANDS, ["plot"]], ids=lambda c: c[0])
def test_a_replaced_output_keeps_its_mode_and_its_link(workdir, command):
    if command == ["plot"]:
        pytest.importorskip("matplotlib")
    Path("in.csv").write_text(planar_trajectory())
    ext = "png" if command == ["plot"] else "csv"
    Path("real").mkdir()
    Path(f"real/out.{ext}").write_text("old\n")
    os.chmod(f"real/out.{ext}", 0o640)
    os.symlink(f"real/out.{ext}", f"link.{ext}")
    ok([*command, "in.csv", "-o", f"link.{ext}"])
    assert os.path.islink(f"link.{ext}")
    assert Path(f"real/out.{ext}").read_bytes() != b"old\n"
    assert stat.S_IMODE(os.stat(f"real/out.{ext}").st_mode) == 0o640
    assert temporaries(workdir) == []
    Path(f"plain.{ext}").write_text("old\n")
    os.chmod(f"plain.{ext}", 0o600)
    ok([*command, "in.csv", "-o", f"plain.{ext}"])
    assert stat.S_IMODE(os.stat(f"plain.{ext}").st_mode) == 0o600


def test_dump_tables_keep_their_modes(workdir):
    Path("in.csv").write_text(planar_trajectory())
    Path("dd").mkdir()
    Path("dd/twists.csv").write_text("old\n")
    os.chmod("dd/twists.csv", 0o604)
    ok(["torques", "planar-2r", "in.csv", "--dump-dir", "dd", "-o", "t.csv"])
    assert stat.S_IMODE(os.stat("dd/twists.csv").st_mode) == 0o604


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize(
    "command", [*PLANAR_TABLE_COMMANDS, ["robots"], ["check", "ur5"]], ids=lambda c: c[0]
)
def test_a_full_disk_on_stdout_is_one_line_naming_stdout(workdir, command):
    Path("in.csv").write_text(planar_trajectory(2000))
    args = command + (["in.csv"] if command in PLANAR_TABLE_COMMANDS else [])
    with open("/dev/full", "wb") as full:
        p = subprocess.run(RUN + args, stdout=full, stderr=subprocess.PIPE, timeout=120)
    err = p.stderr.decode().splitlines()
    assert p.returncode == 1, err
    assert len(err) == 1, err
    assert err[0].startswith("rnea: error: <stdout>: No space left"), err


def test_a_full_disk_on_a_file_output_names_the_file_not_the_temporary(workdir, monkeypatch):
    Path("in.csv").write_text(planar_trajectory(50))
    real = writer.TableWriter._write_unnamed

    def full(self, columns):
        real(self, columns)
        if self._tmp:
            raise OSError(28, "No space left on device", self._tmp)

    monkeypatch.setattr(writer.TableWriter, "_write_unnamed", full)
    before = snapshot(workdir)
    line = assert_one_line_error(
        invoke(["torques", "planar-2r", "in.csv", "-o", "tau.csv"]),
        "tau.csv: No space left on device",
    )
    assert ".rnea-" not in line
    assert snapshot(workdir) == before
