"""Names in and of URDF files: a URDF saved as robot.xml or with no suffix is a URDF
wherever one is taken (its --tip, --lock, --base and --floating give exactly what they
give on robot.urdf, and ``rnea check`` says where its friction came from); link and joint
names with any character, and a file name with line ends, round-trip through
``import-urdf``'s YAML."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import hostile_urdf, invoke

import rnea
from rnea.model.urdf import import_urdf
from rnea.model.yaml_writer import to_yaml

UR5 = Path(__file__).resolve().parent / "data" / "urdf" / "ur5_robot.urdf"
PENDULUM = Path(__file__).resolve().parent / "data" / "urdf" / "double_pendulum.urdf"
NAMES = ("robot.urdf", "robot.xml", "robot")


def _table(path, n, floating=False, N=4, seed=0):
    rng = np.random.default_rng(seed)
    cols = [f"{g}{i + 1}" for g in ("q", "qd", "qdd") for i in range(n)]
    base = []
    if floating:
        base = (
            [f"base_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
            + [f"base_{c}" for c in ("wx", "wy", "wz", "vx", "vy", "vz")]
            + [f"base_d{c}" for c in ("wx", "wy", "wz", "vx", "vy", "vz")]
        )
    rows = []
    for k in range(N):
        b = []
        if floating:
            quat = rng.normal(size=4)
            b = (
                list(rng.normal(size=3))
                + list(quat / np.linalg.norm(quat))
                + list(rng.normal(size=12))
            )
        rows.append(",".join(repr(float(x)) for x in [0.01 * k, *b, *rng.normal(size=3 * n)]))
    Path(path).write_text(",".join(["t", *base, *cols]) + "\n" + "\n".join(rows) + "\n")


@pytest.mark.parametrize(
    ("options", "n", "floating"),
    [
        (["--tip", "wrist_3_link"], 6, False),
        (["--tip", "forearm_link"], 6, False),
        (["--lock", "wrist_3_joint"], 5, False),
        (["--base", "shoulder_link", "--tip", "wrist_2_link"], 5, False),
        (["--floating"], 6, True),
    ],
)
def test_urdf_options_work_on_a_urdf_named_xml_or_without_suffix(workdir, options, n, floating):
    for name in NAMES:
        shutil.copy(UR5, name)
    _table("traj.csv", n, floating)
    outputs = []
    for name in NAMES:
        r = invoke(["torques", name, "traj.csv", *options, "-o", f"{name}.csv"])
        assert r.exit_code == 0, (name, r.stderr)
        outputs.append(Path(f"{name}.csv").read_bytes())
    assert outputs[0]
    assert outputs[1] == outputs[0]
    assert outputs[2] == outputs[0]


def test_check_says_friction_came_from_the_urdf_whatever_its_name(workdir):
    for name in NAMES:
        shutil.copy(PENDULUM, name)
    for name in NAMES:
        r = invoke(["check", name])
        assert r.exit_code == 0, r.stderr
        assert "from the URDF's <dynamics damping friction>" in r.stdout, (name, r.stdout)


def test_a_job_files_robot_path_without_suffix_is_a_urdf(workdir):
    """``robot: robot`` in a job file is the file beside it (a URDF by its root element),
    with the job's tip, as ``robot: robot.urdf`` is."""
    Path("sub").mkdir()
    _table("sub/traj.csv", 6)
    for name in NAMES:
        shutil.copy(UR5, Path("sub") / name)
        Path(f"sub/{name}.job.yaml").write_text(
            f"command: torques\nrobot: {name}\ninput: traj.csv\noutput: {name}.csv\n"
            "tip: forearm_link\nlock: [wrist_3_joint]\nignore_extra: true\n"
        )
        r = invoke(["run", f"sub/{name}.job.yaml"])
        assert r.exit_code == 0, (name, r.stderr)
    out = [Path(f"sub/{name}.csv").read_bytes() for name in NAMES]
    assert out[0]
    assert out[1] == out[0]
    assert out[2] == out[0]
    assert out[0].splitlines()[0].count(b",") == 5  # t and the 5 joints left unlocked


# ---------------------------------------------------------------------------------------
# Hostile link and joint names round-trip through the YAML


HOSTILE = [
    "new\nline",
    "tab\there",
    'dq"uote',
    "sq'uote",
    "colon: x",
    "#hash",
    "- lead",
    "ünï ☃ 𝄞",
    "back\\slash",
    "yes",
    "null",
    "1e3",
    "[x]",
    "{a: 1}",
    "&anchor",
    "*ref",
    "!tag",
    "%pct",
    "@at",
    " pad ",
    "cr\rhere",
    "\u2028sep",
    "\x85nel",
]


def test_import_urdf_yaml_round_trips_hostile_names(workdir):
    names = HOSTILE
    text = hostile_urdf(names)
    d = import_urdf(text, "h.urdf")
    model = rnea.parse_yaml(to_yaml(d), "h.yaml")
    assert model.name == "robot:#1 - x"
    assert list(model.joint_names) == [f"J{k}{s}" for k, s in enumerate(names)]
    assert model.link_names == tuple(d_link["name"] for d_link in d["links"])


def test_import_urdf_cli_with_a_hostile_file_name(workdir):
    name = "we\nird\t#:name.urdf"
    (workdir / name).write_text(hostile_urdf(["a\nb", "c\x85d"]))
    result = invoke(["import-urdf", name, "-o", "out.yaml"])
    assert result.exit_code == 0, result.stderr
    model = rnea.load_robot("out.yaml")
    assert model.joint_names == ("J0a\nb", "J1c\x85d")
    for line in (workdir / "out.yaml").read_text().splitlines():
        assert line.startswith(
            ("#", " ", "name", "description", "gravity", "links", "tip", "source")
        ), line
