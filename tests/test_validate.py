"""rnea validate: the per-joint metrics, the HTML report, and the command."""

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv, rnea_cli, write_csv

import rnea
from rnea.io.report import Figure, Section, Table, html_report, markdown_report
from rnea.jobs.validate import MetricsAccumulator, torque_metrics
from rnea.model.edit import with_payload
from rnea.model.yaml_writer import to_yaml

try:
    import pinocchio as pin
except ImportError:
    pin = None


def _direct(m, p):
    """The metrics straight from their definitions (whole arrays, no streaming)."""
    e = m - p
    ss_tot = ((m - m.mean(axis=0)) ** 2).sum(axis=0)
    return dict(
        rms=np.sqrt((e**2).mean(axis=0)),
        max=np.abs(e).max(axis=0),
        bias=e.mean(axis=0),
        r2=1 - (e**2).sum(axis=0) / ss_tot,
        nrms=np.sqrt((e**2).mean(axis=0)) / np.sqrt((m**2).mean(axis=0)),
    )


def test_metrics_match_their_definitions_streamed_in_any_blocks():
    rng = np.random.default_rng(3)
    m = 50.0 + rng.normal(size=(1001, 4)) * [1, 10, 0.1, 100]  # a large mean: cancellation
    p = m + rng.normal(size=m.shape) * 0.3 + 0.2
    want = _direct(m, p)
    whole = torque_metrics(m, p)
    acc = MetricsAccumulator(4)
    for a, b in ((0, 1), (1, 7), (7, 500), (500, 500), (500, 1001)):
        acc.add(m[a:b], p[a:b])
    streamed = acc.result()
    for got in (whole, streamed):
        assert got.rows == 1001
        for k, v in want.items():
            np.testing.assert_allclose(getattr(got, k), v, rtol=1e-9, err_msg=k)


def test_metrics_of_a_perfect_and_of_a_mean_prediction():
    m = np.sin(np.linspace(0, 6, 200))[:, None] * [1.0, 2.0]
    perfect = torque_metrics(m, m)
    assert (perfect.rms == 0).all()
    assert (perfect.r2 == 1).all()
    assert (perfect.nrms == 0).all()
    mean = torque_metrics(m, np.broadcast_to(m.mean(axis=0), m.shape))
    np.testing.assert_allclose(mean.r2, 0.0, atol=1e-12)
    flat = torque_metrics(np.ones((5, 1)), np.zeros((5, 1)))
    assert np.isnan(flat.r2[0])
    assert flat.nrms[0] == 1.0
    d = flat.as_dict(["j"])
    assert d["joints"][0]["r2"] is None
    assert d["joints"][0]["joint"] == "j"


def _png():
    from rnea.io.report import png_bytes

    plt = pytest.importorskip("matplotlib.pyplot")
    fig = plt.figure(figsize=(1, 1), dpi=20)
    return png_bytes(fig)


def test_html_report_is_self_contained():
    png = _png()
    page = html_report(
        "A <title>",
        [
            Section(
                "Figures",
                [
                    "text & more",
                    ["one", "two"],
                    Table(["joint", "rms"], [["j1", 0.123456], ["j2", float("nan")]], "per joint"),
                    Figure(png, "a plot"),
                ],
            ),
            ("Second", ["x"]),
        ],
    )
    assert page.startswith("<!DOCTYPE html>")
    assert "A &lt;title&gt;" in page
    assert "text &amp; more" in page
    assert "<li>two</li>" in page
    assert ">0.1235<" in page
    # Nothing fetched: no http(s) link, no external script or style sheet.
    assert not re.search(r"(src|href)=\"(?!data:)", page)
    assert "http" not in page
    data = re.search(r'src="data:image/png;base64,([^"]+)"', page).group(1)
    assert base64.b64decode(data) == png
    md = markdown_report("T", [Section("S", [Table(["a|b"], [[1]]), Figure(png, "c", "x.png")])])
    assert "| a\\|b |" in md
    assert "![c](x.png)" in md


# ---------------------------------------------------------------------------------------
# The command, end to end

UR5 = Path(__file__).resolve().parent / "data" / "urdf" / "ur5_robot.urdf"


def _motion(n, N, seed, dt=0.004):
    rng = np.random.default_rng(seed)
    t = np.arange(N) * dt
    w, ph, a = rng.uniform(0.5, 2.5, n), rng.uniform(0, 6, n), rng.uniform(0.3, 1.2, n)
    arg = np.outer(t, w) + ph
    return t, a * np.sin(arg), a * w * np.cos(arg), -a * w**2 * np.sin(arg)


def _pin_torques(q, qd, qdd):
    pm = pin.buildModelFromUrdf(str(UR5))
    data = pm.createData()
    return np.array([pin.rnea(pm, data, q[r], qd[r], qdd[r]).copy() for r in range(len(q))])


def _log(path, t, q, qd, qdd, tau, derive=False):
    n = q.shape[1]
    header = ["t"] + [f"q{i}" for i in range(1, n + 1)]
    cols = [t, q]
    if not derive:
        header += [f"qd{i}" for i in range(1, n + 1)] + [f"qdd{i}" for i in range(1, n + 1)]
        cols += [qd, qdd]
    header += [f"tau_meas{i}" for i in range(1, n + 1)]
    return write_csv(path, header, np.column_stack([*cols, tau]))


def _metrics_of(result):
    return {j["joint"]: j for j in result["joints"]}


@pytest.mark.skipif(pin is None, reason="needs Pinocchio (pip install pin)")
def test_validate_figures_against_pinocchio_and_the_prior(workdir):
    """Measured = Pinocchio's torques on the UR5 URDF + noise; the built-in ur5's figures
    are those of that noise, the prior's (2 kg heavier) those of its own prediction."""
    t, q, qd, qdd = _motion(6, 1500, seed=11)
    ref = _pin_torques(q, qd, qdd)
    rng = np.random.default_rng(5)
    meas = ref + rng.normal(size=ref.shape) * [0.5, 1, 0.3, 0.1, 0.05, 0.02]
    _log("log.csv", t, q, qd, qdd, meas)
    heavy = with_payload(rnea.load_robot("ur5"), 2.0)
    Path("heavy.yaml").write_text(to_yaml(heavy.to_dict()))
    out = rnea_cli("validate", "ur5", "log.csv", "--prior", "heavy.yaml", "--report", "r.json")
    assert "1500 rows" in out.stdout
    assert "prior heavy.yaml" in out.stdout
    got = json.loads(Path("r.json").read_text())
    assert got["robot"] == "ur5"
    assert got["rows"] == [1500]
    for key, g in (
        ("metrics", _direct(meas, ref)),
        ("prior_metrics", _direct(meas, rnea.inverse_dynamics(heavy, q, qd, qdd))),
    ):
        rows = got[key]["joints"]
        for k, v in g.items():
            np.testing.assert_allclose([r[k] for r in rows], v, rtol=1e-6, err_msg=(key, k))
    # The robot that made the torques beats the heavier prior on the loaded joints.
    assert all(
        a["rms"] < b["rms"]
        for a, b in zip(got["metrics"]["joints"][:3], got["prior_metrics"]["joints"][:3])
    )


def test_validate_several_logs_a_range_and_mapped_columns(workdir):
    """Two logs count as one; --start/--end and --columns select as torques does."""
    model = rnea.load_robot("mr-3link")
    parts = []
    for seed, name in ((1, "a.csv"), (2, "b.csv")):
        t, q, qd, qdd = _motion(3, 400, seed)
        meas = rnea.inverse_dynamics(model, q, qd, qdd) * 1.1 + 0.05
        _log(name, t, q, qd, qdd, meas)
        parts.append((t, q, qd, qdd, meas))
    got = json.loads(
        (
            rnea_cli("validate", "mr-3link", "a.csv", "b.csv", "--report", "r.json")
            and Path("r.json")
        ).read_text()
    )
    meas = np.concatenate([p[4] for p in parts])
    pred = rnea.inverse_dynamics(model, *(np.concatenate([p[k] for p in parts]) for k in (1, 2, 3)))
    np.testing.assert_allclose(
        [j["rms"] for j in got["metrics"]["joints"]], _direct(meas, pred)["rms"], rtol=1e-9
    )
    assert got["rows"] == [400, 400]
    # The same log with other column names, and a time range.
    header, data = read_csv("a.csv")
    renamed = [h.replace("tau_meas", "effort_") for h in header]
    write_csv("c.csv", renamed, data)
    rnea_cli(
        "validate",
        "mr-3link",
        "c.csv",
        "--tau",
        "effort_",
        "--start",
        "0.4",
        "--end",
        "1.0",
        "--report",
        "c.json",
    )
    keep = (data[:, 0] >= 0.4) & (data[:, 0] <= 1.0)
    t, q, qd, qdd, m = (x[keep] for x in parts[0])
    got = json.loads(Path("c.json").read_text())
    assert got["rows"] == [int(keep.sum())]
    np.testing.assert_allclose(
        [j["r2"] for j in got["metrics"]["joints"]],
        _direct(m, rnea.inverse_dynamics(model, q, qd, qdd))["r2"],
        rtol=1e-9,
    )


def test_validate_derive_is_torques_derive(workdir):
    """--derive gives the figures of the torques `rnea torques --derive` writes."""
    model = rnea.load_robot("mr-3link")
    t, q, qd, qdd = _motion(3, 600, seed=4, dt=0.002)
    meas = rnea.inverse_dynamics(model, q, qd, qdd)
    _log("log.csv", t, q, qd, qdd, meas, derive=True)
    rnea_cli(
        "validate",
        "mr-3link",
        "log.csv",
        "--derive",
        "--derive-window",
        "0.05s",
        "--report",
        "r.json",
    )
    rnea_cli(
        "torques",
        "mr-3link",
        "log.csv",
        "--derive",
        "--derive-window",
        "0.05s",
        "--ignore-extra",
        "-o",
        "tau.csv",
    )
    _, tau = read_csv("tau.csv")
    got = json.loads(Path("r.json").read_text())
    np.testing.assert_allclose(
        [j["rms"] for j in got["metrics"]["joints"]], _direct(meas, tau[:, 1:])["rms"], rtol=1e-9
    )


def test_validate_html_report_and_plots(workdir):
    pytest.importorskip("matplotlib")
    model = rnea.load_robot("planar-2r")
    t, q, qd, qdd = _motion(2, 300, seed=9)
    _log("log.csv", t, q, qd, qdd, rnea.inverse_dynamics(model, q, qd, qdd) + 0.01)
    rnea_cli(
        "validate",
        "planar-2r",
        "log.csv",
        "--prior",
        "planar-2r",
        "--report",
        "r.html",
        "--plot",
        "plots",
        "--report",
        "r.html",
    )
    assert sorted(p.name for p in Path("plots").iterdir()) == ["tau1.png", "tau2.png"]
    page = Path("r.html").read_text()
    imgs = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert [base64.b64decode(i) for i in imgs] == [
        Path("plots", f"tau{j}.png").read_bytes() for j in (1, 2)
    ]
    assert "http" not in page
    assert "prior RMS" in page


def test_validate_bad_inputs_are_one_line_and_write_nothing(fails, workdir):
    model = rnea.load_robot("mr-3link")
    t, q, qd, qdd = _motion(3, 50, seed=1)
    _log("log.csv", t, q, qd, qdd, rnea.inverse_dynamics(model, q, qd, qdd))
    header, data = read_csv("log.csv")
    write_csv("notau.csv", header[:10], data[:, :10])
    fails(
        ["validate", "mr-3link", "notau.csv", "--report", "r.json", "--plot", "p"],
        "notau.csv",
        "tau_meas1",
        "--tau PREFIX",
    )
    fails(
        ["validate", "mr-3link", "log.csv", "--prior", "ur5", "--report", "r.json"],
        "ur5 has 6 joints",
    )
    fails(["validate", "mr-3link", "log.csv", "--report", "r.txt"], ".html, .md or .json")
    fails(["validate", "mr-3link", "log.csv", "--derive-window", "0.1s"], "need --derive")
    fails(["validate", "mr-3link", "log.csv", "--plot", "no/such/dir"], "does not exist")
    fails(["validate", "mr-3link", "log.csv", "--start", "100"], "no data rows")


def test_validate_effort_scale_turns_currents_into_torques(workdir):
    """Currents = torque / scale: --effort-scale gives the figures of the torques."""
    model = rnea.load_robot("mr-3link")
    t, q, qd, qdd = _motion(3, 300, seed=8)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    meas = tau * 1.05 + 0.1
    scale = np.array([2.0, -3.0, 0.5])
    _log("currents.csv", t, q, qd, qdd, meas / scale)
    rnea_cli(
        "validate", "mr-3link", "currents.csv", "--effort-scale", "2,-3,0.5", "--report", "r.json"
    )
    got = json.loads(Path("r.json").read_text())
    want = _direct(meas, tau)
    for k in ("rms", "r2", "nrms"):
        np.testing.assert_allclose([j[k] for j in got["metrics"]["joints"]], want[k], rtol=1e-9)
    # A robot whose links carry the transmissions scales the currents so by default.
    d = model.to_dict()
    for link, k in zip(d["links"], scale):
        link["transmission"] = {"ratio": float(k), "torque_constant": 1.0}
    from rnea.model.yaml_writer import to_yaml

    Path("geared.yaml").write_text(to_yaml(d))
    r = rnea_cli("validate", "geared.yaml", "currents.csv", "--report", "g.json")
    assert "rnea: note:" in r.stderr
    assert "transmissions" in r.stderr
    geared = json.loads(Path("g.json").read_text())
    for k in ("rms", "r2", "nrms"):
        np.testing.assert_allclose([j[k] for j in geared["metrics"]["joints"]], want[k], rtol=1e-9)


def test_validate_reads_a_bag_as_import_bag_writes_it(workdir):
    """validate ur5 BAG --derive gives the figures of import-bag then validate."""
    pytest.importorskip("rosbags")
    from test_bags import messages, truth, write_bag

    bag = write_bag("clean.bag", messages(*truth(), messy=False), "ros1")
    rnea_cli("import-bag", bag, "-r", "ur5", "-o", "traj.csv")
    a = rnea_cli("validate", "ur5", "traj.csv", "--derive").stdout
    b = rnea_cli("validate", "ur5", bag, "--derive", "--topic", "/joint_states").stdout
    assert a.splitlines()[1:] == b.splitlines()[1:]
    assert "100 rows" in b


def test_validate_streams_many_chunks_and_bounds_the_plotted_rows(workdir, monkeypatch):
    """Small read chunks: the figures are those of the whole arrays, and the plots keep at
    most plot_rows evenly spaced rows."""
    from rnea.io import reader
    from rnea.jobs.validate import validate

    monkeypatch.setattr(reader, "CHUNK_BYTES", 1 << 12)
    model = rnea.load_robot("mr-3link")
    t, q, qd, qdd = _motion(3, 3000, seed=12)
    meas = rnea.inverse_dynamics(model, q, qd, qdd) * 0.9 - 0.2 * qd
    _log("log.csv", t, q, qd, qdd, meas)
    v = validate(model, "log.csv", plot_rows=500)
    want = _direct(meas, rnea.inverse_dynamics(model, q, qd, qdd))
    for k, w in want.items():
        np.testing.assert_allclose(getattr(v.metrics, k), w, rtol=1e-9, err_msg=k)
    rows = v.sample["row"]
    assert 250 <= rows.size <= 500
    assert len(set(np.diff(rows))) == 1
    np.testing.assert_array_equal(v.sample["t"], t[rows])
    np.testing.assert_array_equal(v.sample["measured"], meas[rows])


SHARED = Path(__file__).resolve().parents[2] / "shared"
TIAGO = SHARED / "data" / "tiago-identification"
#: FIGAROH's effort to joint torque, per joint (torso, arm_1 .. arm_7): ratio x k_motor.
TIAGO_SCALE = "1,13.6,13.6,-8.7,-8.7,-20.5968,-20.5968,-20.5968"


def test_validate_a_real_tiago_log(workdir):
    """The real TIAGo log (three CSVs joined on t), derived and scaled: the URDF's arm_4
    torque explains most of the measured one; the figures are those of `rnea torques`."""
    if not TIAGO.is_dir():
        pytest.skip("needs ../shared/data/tiago-identification")
    files = [
        np.genfromtxt(TIAGO / f"tiago_{k}.csv", delimiter=",", names=True)
        for k in ("position", "velocity", "effort")
    ]
    t = files[0]["t"]
    assert all((f["t"] == t).all() for f in files)
    joints = ["torso_lift_joint"] + [f"arm_{i}_joint" for i in range(1, 8)]
    cols = {"t": t}
    for name, f, key in (("q", 0, "position"), ("qd", 1, "velocity"), ("tau_meas", 2, "effort")):
        for i, j in enumerate(joints):
            cols[f"{name}{i + 1}"] = files[f][f"_{j}_{key}"]
    write_csv("log.csv", list(cols), np.column_stack(list(cols.values())))
    urdf = TIAGO / "tiago_48_schunk.urdf"
    chain = ["--tip", "arm_tool_link", "--lock-off-chain"]
    out = rnea_cli(
        "validate",
        urdf,
        *chain,
        "log.csv",
        "--derive",
        "--effort-scale",
        TIAGO_SCALE,
        "--report",
        "r.json",
    )
    got = _metrics_of(json.loads(Path("r.json").read_text())["metrics"])
    assert got["arm_4_joint"]["r2"] > 0.8
    assert "derived qdd from the measured qd" in out.stderr
    rnea_cli("torques", urdf, *chain, "log.csv", "--derive", "--ignore-extra", "-o", "tau.csv")
    _, tau = read_csv("tau.csv")
    scale = np.array(TIAGO_SCALE.split(","), dtype=float)
    meas = np.column_stack([cols[f"tau_meas{i}"] for i in range(1, 9)]) * scale
    want = _direct(meas, tau[:, 1:])
    np.testing.assert_allclose([got[j]["rms"] for j in joints], want["rms"], rtol=1e-9)
