"""The README's and docs' examples run as written.

Every command line of a ```sh or ```console block (and every ``$ rnea`` line of a ```text
block) in README.md and docs/*.md is collected. A line runs, in process through click's
CliRunner, in a scratch directory holding a copy of examples/, after the lines before it in
the same block (so a file an earlier line writes is there); it must exit 0, or the status its
comment documents (``# ..., exit 3``). A line is skipped only when it needs a file or a
service a user brings, each listed in :data:`USER_FILES` with the reason, or when it is not
an ``rnea`` command; a path that is neither shipped, made earlier in the block nor listed
fails the test (the docs must then name a shipped file, or the list say why).
"""

from __future__ import annotations

import itertools
import re
import shlex
import shutil
from pathlib import Path

import pytest
from conftest import invoke

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: Inputs a user brings, and why the docs name them rather than a shipped file.
USER_FILES = {
    "log.csv": "a user's own recorded log (names like shoulder_pan_joint_pos, a stamp column)",
    "traj.csv": "a user's trajectory table (the docs' placeholder for q, qd, qdd columns)",
    "tau.csv": "a user's torque table of ur5 (the README's own tau.csv is planar-2r's)",
    "measured.csv": "a user's measured q, qd and tau columns",
    "torques.csv": "a user's torque table to simulate from (or the logs.md walk-through's)",
    "sim.csv": "the output of the simulate line before it, which needs torques.csv",
    "logs": "a user's directory of logs",
    "logs/*.csv": "a user's logs, matched by the shell",
    "/shared/logs": "a shared directory of logs on a cluster",
    "my_arm.yaml": "a user's own robot description",
    "arm.urdf": "a user's URDF",
    "arm.yaml": "the output of importing a user's arm.urdf",
    "panda.urdf": "the Panda URDF from franka_description or example-robot-data",
    "ur5_robot.urdf": "the UR5 URDF from ur_description (the tests keep a copy in tests/data)",
    "ur5.urdf": "the UR5 URDF a user has (ur_description)",
    "baxter.urdf": "the Baxter URDF from baxter_common",
    "talos.urdf": "TALOS's URDF from example-robot-data (its left_sole_link frame)",
    "humanoid.urdf": "a user's humanoid URDF",
    "model.urdf": "the URDF of a user's OpenSim model",
    "walk.parquet": "a user's recording of a walk (base pose, twist, joints)",
    "walk.csv": "a user's recording of a walk",
    "walk.mot": "an OpenSim motion file a user has",
    "run.bag": "a user's ROS bag",
    "traj.parquet": "the output of importing a user's run.bag",
    "run_2024_05_01": "a user's ROS 2 bag directory",
    "job.yaml": "a user's job file (its keys are in docs/batches.md)",
    "jobs/walk.yaml": "a user's job file",
    "dump/twists.csv": "the dump of a torques line in another block (or the user's run)",
    "dump/wrenches.csv": "the dump of a torques line in another block (or the user's run)",
    "tiago_48_schunk.urdf": "the TIAGo URDF of FIGAROH's example (from-a-log.md's log)",
    "tiago.yaml": "the import of tiago_48_schunk.urdf, which the user brings",
    "log_d.csv": "from-a-log.md's TIAGo log with qdd derived (the log is not shipped)",
    "identified.yaml": "the robot identified from from-a-log.md's TIAGo log",
}
#: Options whose value is a service, not a file.
SERVICES = {"--scheduler": "needs a running dask scheduler on scheduler-host"}

OUTPUT_OPTIONS = {
    "-o",
    "--output",
    "--out-dir",
    "--dump-dir",
    "--report",
    "--intervals",
    "--plot",
    "--record",
}
FILE_LIKE = re.compile(
    r"(/|\.(csv|gz|yaml|yml|urdf|xml|parquet|mot|sto|bag|db3|mcap|json|"
    r"txt|png|pdf|svg|html|md)$)",
    re.I,
)


def _blocks():
    """(file, first line number, [(line number, command)]) per fenced block."""
    for path in DOCS:
        lines = path.read_text(encoding="utf-8").splitlines()
        i = 0
        while i < len(lines):
            m = re.match(r"^```(\w*)", lines[i])
            if not m:
                i += 1
                continue
            kind, start, body = m.group(1), i + 1, []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                text = lines[i].strip()
                if kind == "sh" and text and not text.startswith("#"):
                    body.append((i + 1, text))
                elif kind in ("console", "text") and text.startswith("$ "):
                    body.append((i + 1, text[2:]))
                i += 1
            i += 1
            if kind == "text":
                body = [(n, c) for n, c in body if c.startswith("rnea ")]
            if body:
                yield path.relative_to(ROOT).as_posix(), start, body


BLOCKS = list(_blocks())


def _expected_status(line: str) -> int:
    comment = line.split("#", 1)[1] if "#" in line else ""
    m = re.search(r"\bexit (\d+)", comment)
    return int(m.group(1)) if m else 0


def _commands(line: str) -> list[list[str]]:
    """The rnea commands of a line (``pip install . && rnea ...`` keeps the rnea part); a
    pipeline or a redirection is returned whole, to be skipped."""
    parts = [shlex.split(p, comments=True) for p in line.split("&&")]
    return (
        [p for p in parts if p and p[0] == "rnea"]
        if all("|" not in p and ">" not in p and "<" not in p for p in parts)
        else [["|"]]
    )


def _inputs(args: list[str]) -> list[str]:
    """The arguments that name files or directories read (not the outputs)."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in OUTPUT_OPTIONS:
            skip = True
            continue
        if a.startswith("-") or "=" in a or "://" in a:
            continue
        if FILE_LIKE.search(a) or a in USER_FILES:
            out.append(a.rstrip("/") if a != "/" else a)
    return out


def _skip_reason(args, made: set, work: Path) -> str | None:
    for option, why in SERVICES.items():
        if option in args:
            return why
    for path in _inputs(args):
        if path in made or (work / path).exists():
            continue
        if path in USER_FILES:
            return f"{path}: {USER_FILES[path]}"
        raise AssertionError(
            f"{path!r} is neither shipped, made earlier in the block, nor "
            "a listed user's file: name a shipped file in the docs, or "
            "list it in USER_FILES with the reason"
        )
    return None


def _made(args) -> set:
    out = set()
    for flag, value in itertools.pairwise(args):
        if flag in OUTPUT_OPTIONS:
            out.add(value.rstrip("/"))
    return out


@pytest.mark.parametrize(("path", "start", "body"), BLOCKS, ids=[f"{p}:{s}" for p, s, _ in BLOCKS])
def test_docs_block_runs(path, start, body, tmp_path, monkeypatch):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    made: set = set()
    ran = 0
    for number, line in body:
        for args in _commands(line):
            if args == ["|"]:
                continue  # a shell pipeline with a user's tools
            if _skip_reason(args, made, tmp_path) is not None:
                continue
            result = invoke(args[1:])
            want = _expected_status(line)
            assert result.exit_code == want, (
                f"{path}:{number}: {line}",
                result.exit_code,
                result.output[-2000:],
            )
            made |= _made(args)
            ran += 1
    if ran == 0:
        pytest.skip("every line needs a user's file or is not an rnea command")


def test_the_skip_list_is_used():
    """Every listed user's file is named by some docs line (the list stays short)."""
    named = {
        a
        for _, _, body in BLOCKS
        for _, line in body
        for args in _commands(line)
        for a in _inputs(args)
    }
    assert set(USER_FILES) <= named, set(USER_FILES) - named


def test_the_reader_of_docs_lines():
    """The documented exit status is read from the comment; an unknown input fails."""
    line = "rnea stats tau.csv --robot ur5 --trajectory traj.csv --check-limits   # sizing, exit 3"
    assert _expected_status(line) == 3
    assert _expected_status("rnea robots  # list") == 0
    assert _commands("pip install . && rnea robots") == [["rnea", "robots"]]
    assert _commands("cat traj.csv | rnea torques my_arm.yaml -") == [["|"]]
    args = shlex.split("rnea torques ur5 in.csv -o out.csv --dump-dir d/ --load lf=foot")
    assert _inputs(args) == ["in.csv"]
    assert _made(args) == {"out.csv", "d"}
    with pytest.raises(AssertionError, match="neither shipped"):
        _skip_reason(["rnea", "torques", "ur5", "nowhere.csv"], set(), ROOT)
    assert _skip_reason(["rnea", "torques", "ur5", "log.csv"], set(), ROOT).startswith("log")
    assert (
        _skip_reason(["rnea", "torques", "ur5", "examples/ur5_trajectory.csv"], set(), ROOT) is None
    )
