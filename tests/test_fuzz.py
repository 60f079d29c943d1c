"""Fuzzing the readers: every input gives a result or a clean RneaError, nothing else.

"Clean" means a one-line message, and for the trajectory pipeline that no output file was
left behind. Hypothesis runs derandomized (the same inputs on every run).
"""

from __future__ import annotations

import copy
import gzip
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rnea
from rnea.errors import RneaError
from rnea.jobs.torques import torques
from rnea.model import builtin_path

FUZZ = settings(
    derandomize=True,
    max_examples=100,
    deadline=None,
    database=None,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.filter_too_much,
        HealthCheck.function_scoped_fixture,
    ],
)

BASE_TEXT = builtin_path("mr-3link").read_text()
# planar-2r declares parameters and writes fields as expressions over them.
BASES = [yaml.safe_load(builtin_path(name).read_text()) for name in ("mr-3link", "planar-2r")]


def clean(exc: RneaError):
    text = str(exc)
    assert text, repr(text)
    assert "\n" not in text, repr(text)
    assert "\r" not in text, repr(text)
    assert "Traceback" not in text


def parse_or_clean_error(text):
    try:
        model = rnea.parse_yaml(text, "fuzz.yaml")
    except RneaError as exc:
        clean(exc)
        return None
    # Whatever is accepted is a usable model.
    assert np.isfinite(model.A).all()
    assert np.isfinite(model.G).all()
    assert np.isfinite(model.M).all()
    assert np.isfinite(model.gravity).all()
    tau = rnea.inverse_dynamics(
        model, np.zeros(model.n), np.zeros(model.n), np.zeros(model.n), compiled=False
    )
    assert tau.shape == (model.n,)
    return model


# ---------------------------------------------------------------------------------------
# Robot YAML

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(
        [
            "1 + ",
            "pi/2",
            "sqrt(-1)",
            "1/0",
            "9**9**9",
            "__import__('os')",
            "L1 * m1",
            "L1 +",
            "g ** 400",
            "log(0)",
            "-L2",
            "(L1",
            "m1 if 1 else 2",
            "L1.real",
            "M",
            "links",
            "",
            "nan",
            ".inf",
            "1e999",
            "0x10",
            "True",
            "{a: 1}",
        ]
    ),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=7),
        st.dictionaries(
            st.one_of(
                st.sampled_from(
                    [
                        "M",
                        "A",
                        "S",
                        "G",
                        "mass",
                        "inertia",
                        "name",
                        "joint",
                        "links",
                        "gravity",
                        "tip",
                        "parameters",
                        "armature",
                    ]
                ),
                st.text(max_size=6),
                st.integers(0, 3),
            ),
            inner,
            max_size=4,
        ),
    ),
    max_leaves=12,
)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


@st.composite
def mutated_descriptions(draw):
    """A built-in description with a few parts replaced, removed or added."""
    d = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(d) if p]
        path = draw(st.sampled_from(paths))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        action = draw(st.sampled_from(["replace", "delete", "add", "perturb"]))
        key = path[-1]
        if action == "replace":
            parent[key] = draw(values)
        elif action == "delete":
            del parent[key]
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(values)
        elif (
            action == "perturb"
            and isinstance(parent[key], (int, float))
            and not isinstance(parent[key], bool)
        ):
            parent[key] = parent[key] + draw(st.floats(-2, 2))
    return d


@pytest.mark.slow
@FUZZ
@given(mutated_descriptions())
def test_mutated_descriptions(d):
    try:
        text = yaml.safe_dump(d, sort_keys=False)
    except yaml.YAMLError:
        return
    parse_or_clean_error(text)


@FUZZ
@given(st.data())
def test_mutated_yaml_text(data):
    """Characters inserted, deleted or replaced anywhere in the text of a valid robot."""
    text = BASE_TEXT
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 8)))
        new = data.draw(
            st.one_of(
                st.text(max_size=4),
                st.sampled_from(
                    [
                        "[",
                        "]",
                        "{",
                        "}",
                        ":",
                        "- ",
                        "\t",
                        "!!python/object:os.system ",
                        "&a ",
                        "*a",
                        "'",
                        '"',
                        "#",
                        "\n",
                        "  ",
                        "%YAML 1.1\n",
                        "---\n",
                        "? ",
                        "|",
                        ">",
                    ]
                ),
            )
        )
        text = text[:i] + new + text[j:]
    parse_or_clean_error(text)


@FUZZ
@given(st.text(max_size=200))
def test_arbitrary_yaml_text(text):
    parse_or_clean_error(text)


@FUZZ
@given(values)
def test_arbitrary_parsed_values(value):
    """from_dict on any value a YAML document could hold."""
    try:
        rnea.from_dict(value, "fuzz.yaml")
    except RneaError as exc:
        clean(exc)


def test_yaml_bombs_are_refused_or_bounded():
    """Aliases nested a few levels deep (billion laughs) must not hang or crash."""
    text = (
        "a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
        "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\nlinks: [*c, *c, *c]\n"
    )
    with pytest.raises(RneaError) as err:
        rnea.parse_yaml(text, "bomb.yaml")
    clean(err.value)


# ---------------------------------------------------------------------------------------
# Trajectory CSV

COLUMNS = ["t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3"]
cells = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr),
    st.sampled_from(
        [
            "",
            " ",
            "nan",
            "NaN",
            "inf",
            "-inf",
            "1e400",
            "x",
            "1,5",
            '"1"',
            '"',
            "'",
            "+1",
            "-.5",
            ".",
            "1e",
            "0x1",
            "1_0",
            "\t2\t",
            "１",
            "１.5",
            "\x00",
            "true",
            "null",
            "N/A",
            "-",
            "--1",
            "1e-400",
            "١",
        ]
    ),
    st.text(max_size=4),
)


@st.composite
def csv_files(draw):
    header = list(COLUMNS)
    if draw(st.booleans()):
        header = draw(st.permutations(header))
    if draw(st.integers(0, 4)) == 0:
        header = draw(st.lists(st.sampled_from([*COLUMNS, "ftip_fx", "x", "", "q1 "]), max_size=12))
    rows = []
    for _ in range(draw(st.integers(0, 6))):
        width = len(header) if draw(st.integers(0, 5)) else draw(st.integers(0, 12))
        rows.append(
            [
                draw(cells) if draw(st.integers(0, 3)) == 0 else repr(draw(st.floats(-10, 10)))
                for _ in range(width)
            ]
        )
    eol = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    text = eol.join(",".join(r) for r in [header, *rows])
    if draw(st.booleans()):
        text += eol
    if draw(st.integers(0, 3)) == 0:
        text = "\ufeff" + text
    data = text.encode("utf-8", "surrogatepass")
    compress = draw(st.integers(0, 4)) == 0
    return (gzip.compress(data) if compress else data), compress


MODEL = rnea.load_robot("mr-3link")
PLACES = ("line ", "header", "empty input", "gzip", ".gz", "cannot read")


def refused(exc: RneaError, out) -> None:
    """A clean error that names its place, or is about the file as a whole; no output."""
    clean(exc)
    assert any(k in str(exc) for k in PLACES), str(exc)
    assert not out.exists()


def run_pipeline(path, out):
    try:
        n = torques(MODEL, str(path), str(out))
    except RneaError as exc:
        refused(exc, out)
        return None
    assert out.exists()
    lines = out.read_text().splitlines()
    assert len(lines) == n + 1
    return n


@FUZZ
@given(csv_files())
def test_fuzzed_trajectory_tables(tmp_path, file):
    run_bytes(tmp_path, *file)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".rnea-")] == []


@FUZZ
@given(st.binary(max_size=300), st.booleans())
def test_arbitrary_bytes_as_a_trajectory(tmp_path, data, gz_name):
    run_bytes(tmp_path, data, gz_name)


def run_bytes(tmp_path, data: bytes, gz_name: bool):
    """:func:`run_pipeline` on ``data`` saved as fuzz.csv (or fuzz.csv.gz), into out.csv."""
    path = tmp_path / ("fuzz.csv.gz" if gz_name else "fuzz.csv")
    path.write_bytes(data)
    out = tmp_path / "out.csv"
    if out.exists():
        out.unlink()
    run_pipeline(path, out)


def test_float_cells_that_parse_are_read_exactly(tmp_path):
    """The accepted spellings of numbers give the numbers Python's float() gives."""
    spellings = [
        "1",
        "-2.5",
        "+3",
        ".5",
        "5.",
        "1e3",
        "1E-3",
        " 7 ",
        "-0",
        "1.7976931348623157e308",
    ]
    body = "\n".join(",".join([s] * 9) for s in spellings)
    path = tmp_path / "t.csv"
    path.write_text(",".join(COLUMNS[1:]) + "\n" + body + "\n")
    from rnea.io.reader import TableReader

    with TableReader(str(path)) as reader:
        chunk = next(reader.chunks(["q1"]))
    assert chunk.columns["q1"].tolist() == [float(s) for s in spellings]
    assert math.copysign(1, chunk.columns["q1"][8]) == -1


# ---------------------------------------------------------------------------------------
# The commands, end to end, on mutated inputs

ROBOT_TEXT = builtin_path("planar-2r").read_text()
URDF_TEXT = (
    __import__("pathlib").Path(__file__).parent / "data" / "urdf" / "double_pendulum.urdf"
).read_text()


def _table_text() -> str:
    rng = np.random.default_rng(7)
    header = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd", "tau") for i in (1, 2)]
    data = np.column_stack([np.arange(5) * 0.01, rng.uniform(-2, 2, (5, 8))])
    return (
        "\n".join([",".join(header)] + [",".join(repr(float(x)) for x in r) for r in data]) + "\n"
    )


TABLE_TEXT = _table_text()

# command line, and the file it reads that the fuzz mutates
CLI_COMMANDS = {
    "torques": (
        ["torques", "robot.yaml", "traj.csv", "-o", "out.csv", "--dump-dir", "dump"],
        ("robot.yaml", "traj.csv"),
    ),
    "mass-matrix": (
        ["mass-matrix", "robot.yaml", "traj.csv", "-o", "out.csv"],
        ("robot.yaml", "traj.csv"),
    ),
    "gravity": (["gravity", "robot.yaml", "traj.csv", "-o", "out.csv"], ("traj.csv",)),
    "bias": (["bias", "robot.yaml", "traj.csv", "-o", "out.csv"], ("traj.csv",)),
    "tip-forces": (
        [
            "tip-forces",
            "robot.yaml",
            "traj.csv",
            "-o",
            "out.csv",
            "--ftip",
            "0",
            "0",
            "0",
            "1",
            "2",
            "3",
        ],
        ("robot.yaml", "traj.csv"),
    ),
    "forward": (["forward", "robot.yaml", "traj.csv", "-o", "out.csv"], ("robot.yaml", "traj.csv")),
    "simulate": (
        ["simulate", "robot.yaml", "traj.csv", "-o", "out.csv", "--q0", "0.1,0.2", "--dt", "0.01"],
        ("robot.yaml", "traj.csv"),
    ),
    "derivatives": (
        ["derivatives", "robot.yaml", "traj.csv", "-o", "out.csv"],
        ("robot.yaml", "traj.csv"),
    ),
    "regressor": (
        ["regressor", "robot.yaml", "traj.csv", "-o", "out.csv"],
        ("robot.yaml", "traj.csv"),
    ),
    "check": (["check", "robot.yaml"], ("robot.yaml",)),
    "explain": (["explain", "robot.yaml", "traj.csv", "--row", "2"], ("robot.yaml", "traj.csv")),
    "explain-symbolic": (["explain", "robot.yaml", "--symbolic"], ("robot.yaml",)),
    "explain-symbolic-urdf": (["explain", "robot.urdf", "--symbolic"], ("robot.urdf",)),
    "derive": (["derive", "traj.csv", "--method", "central", "-o", "out.csv"], ("traj.csv",)),
    "import-urdf": (["import-urdf", "robot.urdf", "-o", "out.yaml"], ("robot.urdf",)),
}
HUGE = [
    b"1e999",
    b"9" * 400,
    b"-1e308",
    b"nan",
    b"123456789",
    b"0",
    b"-0",
    b"1e-320",
    b"99999999999999999999",
    b"inf",
]
INSERTS = [
    b"\r",
    b"\r\n",
    b"\x00",
    b"\x1b",
    b"\t",
    b"\x7f",
    b"\xff",
    b"\xc3",
    b"\x85",
    b"\xe2\x80\xa8",
    b"\n",
    b",",
    b":",
    b"&a ",
    b"*a",
    b'"',
    b"<",
    b"&#10;",
]


@st.composite
def mutated_bytes(draw, data: bytes) -> bytes:
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["flip", "truncate", "insert", "dup-line", "del-line", "huge"]))
        i = draw(st.integers(0, max(0, len(data) - 1)))
        if kind == "flip" and data:
            data = data[:i] + bytes([data[i] ^ draw(st.integers(1, 255))]) + data[i + 1 :]
        elif kind == "truncate":
            data = data[:i]
        elif kind == "insert":
            new = draw(st.one_of(st.sampled_from(INSERTS), st.binary(min_size=1, max_size=3)))
            data = data[:i] + new + data[i:]
        elif kind in ("dup-line", "del-line"):
            lines = data.split(b"\n")
            k = draw(st.integers(0, len(lines) - 1))
            lines[k : k + 1] = [lines[k]] * (2 if kind == "dup-line" else 0)
            data = b"\n".join(lines)
        elif kind == "huge":
            # A number (a run of digits) replaced by a huge or special one.
            import re

            numbers = list(re.finditer(rb"-?\d+(\.\d+)?(e-?\d+)?", data))
            if numbers:
                m = numbers[draw(st.integers(0, len(numbers) - 1))]
                data = data[: m.start()] + draw(st.sampled_from(HUGE)) + data[m.end() :]
    return data


def check_mutated_run(
    data, work, originals: dict, target: str, args, ok=(0,), warnings_allowed=False
):
    """Write ``originals`` into the new directory ``work``, ``target`` mutated by
    :func:`mutated_bytes`, run ``args`` there: an exit status in ``ok``, or 1 with one
    ``rnea: error:`` line on stderr (besides warning, note and limit lines, with
    ``warnings_allowed``), no
    traceback, and not a byte changed in ``work``."""
    import os

    from conftest import invoke, snapshot

    work.mkdir()
    for fname, content in originals.items():
        (work / fname).parent.mkdir(parents=True, exist_ok=True)  # a bag directory's files
        (work / fname).write_bytes(
            data.draw(mutated_bytes(content)) if fname == target else content
        )
    before = snapshot(work)
    cwd = os.getcwd()
    os.chdir(work)
    try:
        result = invoke(args)
    finally:
        os.chdir(cwd)
    assert "Traceback" not in result.output
    if result.exit_code in ok:
        return
    assert result.exit_code == 1, (result.exit_code, result.output)
    lines = [
        x
        for x in result.stderr.splitlines()
        if not (warnings_allowed and x.startswith(("rnea: warning", "rnea: note", "rnea: limit")))
    ]
    assert len(lines) == 1, lines
    assert lines[0].startswith("rnea: error: "), lines
    assert snapshot(work) == before


CLI_EXAMPLES: dict = {}  # examples per command where 40 would take long


@pytest.mark.parametrize("name", list(CLI_COMMANDS))
def test_commands_on_mutated_inputs(tmp_path, monkeypatch, name):
    """Each command on mutated inputs: exit 0, or exit 1 with one ``rnea: error:`` line on
    stderr, no traceback, and not a byte changed in the directory."""
    import itertools

    from rnea.kernel import terms as derived

    # A mutated time stamp may ask for millions of RK4 steps: the limit, lowered, refuses.
    monkeypatch.setattr(derived, "MAX_SIMULATE_STEPS", 10**5)
    args, targets = CLI_COMMANDS[name]
    originals = {
        "robot.yaml": ROBOT_TEXT.encode(),
        "traj.csv": TABLE_TEXT.encode(),
        "robot.urdf": URDF_TEXT.encode(),
    }
    counter = itertools.count()

    @settings(FUZZ, max_examples=CLI_EXAMPLES.get(name, 40))
    @given(st.data())
    def run(data):
        check_mutated_run(
            data,
            tmp_path / f"case{next(counter)}",
            originals,
            data.draw(st.sampled_from(targets)),
            args,
        )

    run()


# ---------------------------------------------------------------------------------------
# Names that would reorder a terminal's text
