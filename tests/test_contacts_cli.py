"""rnea torques --contact: the contact wrenches of a floating-base log on the command line,
in the table API and in a job file, checked against Pinocchio's motion (the rows of
tests/test_contacts.py); activity from columns or from height and speed; bad input."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ok, read_csv

import rnea
from rnea.io.columns import BASE_GROUPS

pin = pytest.importorskip("pinocchio")
sys.path.insert(0, str(Path(__file__).parent))
from test_contacts import BIPED, FEET, QUAD, SOLES, Pin, _motion  # noqa: E402


def _write(path, pose, twist, dtwist, q, qd, qdd, extra=None):
    N, n = q.shape
    header = ["t", *(c for g in BASE_GROUPS.values() for c in g)]
    header += [f"{p}{i + 1}" for p in ("q", "qd", "qdd") for i in range(n)]
    data = np.column_stack([np.arange(N) * 0.01, pose, twist, dtwist, q, qd, qdd])
    for name, col in (extra or {}).items():
        header.append(name)
        data = np.column_stack([data, col])
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in data]
    Path(path).write_text("\n".join(lines) + "\n")
    return str(path)


@pytest.fixture
def sole_log(workdir):
    """A biped log whose left sole's wrench is known (one free contact: unique)."""
    tw = Pin(BIPED)
    pose, twist, dtwist, q, qd, qdd, tau, W, *_ = _motion(tw, 21, SOLES[:1], [(0, 0, 0)], ["free"])
    path = _write(workdir / "walk.csv", pose, twist, dtwist, q, qd, qdd)
    return path, tau, W


def _block(header, data, names):
    return data[:, [header.index(c) for c in names]]


def test_cli_recovers_a_soles_wrench_and_the_torques(sole_log):
    """One sole as a free contact: the columns in their order, the wrench (f, then m) and
    tau to 1e-8 of Pinocchio's truth, the residual that remains zero, contact_ok 1; the
    table API and a job file give the same numbers."""
    path, tau, W = sole_log
    args = ["torques", str(BIPED), "--floating", path, "--contact", "ls=left_sole_link"]
    r = ok([*args, "--contact-height", "100", "--contact-speed", "100", "-o", "out.csv"])
    header, data = read_csv("out.csv")
    want = ["t", "base_mx", "base_my", "base_mz", "base_fx", "base_fy", "base_fz"]
    want += ["ls_fx", "ls_fy", "ls_fz", "ls_mx", "ls_my", "ls_mz", "tau1", "tau2", "tau3"]
    want += ["tau4", "residual_mx", "residual_my", "residual_mz", "residual_fx"]
    want += ["residual_fy", "residual_fz", "contact_ok"]
    assert header == want
    scale = np.abs(W).max()
    np.testing.assert_allclose(_block(header, data, want[7:10]), W[:, 0, 3:], atol=1e-8 * scale)
    np.testing.assert_allclose(_block(header, data, want[10:13]), W[:, 0, :3], atol=1e-8 * scale)
    np.testing.assert_allclose(_block(header, data, want[13:17]), tau, atol=1e-8 * scale)
    assert np.abs(_block(header, data, want[17:23])).max() < 1e-8 * scale
    assert (data[:, -1] == 1).all()
    assert "ls 100%" in r.stderr
    assert "at most 100 m above z = 0" in r.stderr
    assert "--contact-height" in r.stderr
    model = rnea.load_robot(str(BIPED), floating=True)
    import pyarrow.csv as pc

    from rnea.jobs.contacts import setup

    plan = setup(["ls=left_sole_link"], contact_height=100, contact_speed=100)
    table = rnea.torques(model, pc.read_csv(path), contacts=plan)
    assert table.column_names[1:] == want[1:]
    got = np.column_stack([table.column(c).to_numpy() for c in want[1:]])
    np.testing.assert_allclose(got, data[:, 1:], rtol=1e-12, atol=1e-9)
    job = {"command": "torques", "robot": str(BIPED), "floating": True, "input": path}
    job.update(output="job.csv", contact=["ls=left_sole_link"], contact_height=100)
    job["contact_speed"] = 100
    Path("job.yaml").write_text(yaml.safe_dump(job))
    ok(["run", "job.yaml"])
    assert Path("job.csv").read_text() == Path("out.csv").read_text()


def test_active_columns_and_the_rows_not_explained(workdir):
    """NAME_active columns decide (the share per contact on stderr); a row without a
    contact active or with a point foot whose wrench would leave its cone (mu 0) is
    contact_ok 0, counted in one warning; with every contact explained no warning."""
    tw = Pin(QUAD)
    pose, twist, dtwist, q, qd, qdd, _, W, *_ = _motion(tw, 8, FEET[:1], [(0, 0, 0)], ["point"])
    act = np.array([1, 1, 0, 1, 1, 1.0])
    path = _write("feet.csv", pose, twist, dtwist, q, qd, qdd, {"fl_active": act})
    args = ["torques", str(QUAD), "--floating", path, "--contact", "fl=FL_foot"]
    r = ok([*args, "--point", "fl", "-o", "a.csv"])
    header, data = read_csv("a.csv")
    assert header[7:10] == ["fl_fx", "fl_fy", "fl_fz"]
    assert "fl_mx" not in header
    np.testing.assert_array_equal(data[:, -1], act)
    np.testing.assert_allclose(data[act == 1, 7:10], W[act == 1, 0, 3:], atol=1e-7)
    np.testing.assert_array_equal(data[act == 0, 7:10], 0)
    assert "from the NAME_active columns: rows in contact: fl 83.3%" in r.stderr
    assert "1 of 6 rows not explained by the contacts (contact_ok 0; first row 3)" in r.stderr
    r = ok([*args, "--point", "fl", "--mu", "0", "-o", "b.csv"])
    assert "6 of 6 rows not explained" in r.stderr
    assert (read_csv("b.csv")[1][:, -1] == 0).all()


@pytest.mark.parametrize(
    ("extra", "fragments"),
    [
        (["--contact", "fl=FL_fot"], ["--contact fl=FL_fot", "did you mean 'FL_foot'"]),
        (["--contact", "fl=FL_foot:1,x,3"], ["x,y,z", "'1,x,3'"]),
        (["--contact", "FL_foot"], ["NAME=LINK"]),
        (["--contact", "fl=FL_foot", "--sole", "fr=0,1,0,1"], ["--sole fr", "no contact"]),
        (["--contact", "fl=FL_foot", "--sole", "fl=0,1,0"], ["--sole fl", "x0,x1,y0,y1"]),
        (["--contact", "fl=FL_foot", "--mu", "fl=0.5"], ["--mu fl", "free contact"]),
        (["--contact", "fl=FL_foot", "--weights", "fl=-1"], ["--weights", "> 0"]),
        (["--sole", "fl=0,1,0,1"], ["--sole is for contacts", "--contact"]),
        (["--contact", "base=FL_foot"], ["--contact base", "base residual"]),
        (["--contact", "fl=FL_foot", "--contact", "fr=FR_foot"], ["fl_active", "fr_active"]),
    ],
)
def test_bad_contact_options_are_one_line(fails, extra, fragments):
    tw = Pin(QUAD)
    pose, twist, dtwist, q, qd, qdd, *_ = _motion(tw, 8, FEET[:1], [(0, 0, 0)], ["point"], N=2)
    path = _write("feet.csv", pose, twist, dtwist, q, qd, qdd, {"fl_active": np.ones(2)})
    fails(["torques", str(QUAD), "--floating", path, *extra, "-o", "OUT"], *fragments)


def test_contact_on_a_fixed_base_is_one_line(fails):
    Path("t.csv").write_text("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n")
    fails(
        ["torques", "planar-2r", "t.csv", "--contact", "a=link2", "-o", "OUT"],
        "--contact",
        "floating base",
    )


def test_sole_and_weights_options_reach_the_library(sole_log):
    """--sole makes a surface contact and --weights weighs one: the command's columns are
    rnea.contact_wrenches' with the same Contact objects and weights."""
    path, _, _ = sole_log
    args = ["torques", str(BIPED), "--floating", path, "--contact", "ls=left_sole_link"]
    args += ["--contact", "rs=right_sole_link:0.01,0,0", "--sole", "ls=-0.05,0.12,-0.04,0.05"]
    args += ["--weights", "rs=3", "--mu", "0.5", "--contact-height", "100"]
    ok([*args, "--contact-speed", "100", "-o", "out.csv"])
    header, data = read_csv("out.csv")
    model = rnea.load_robot(str(BIPED), floating=True)
    cols = read_csv(path)
    x = {c: cols[1][:, i] for i, c in enumerate(cols[0])}
    g = {k: np.column_stack([x[c] for c in v]) for k, v in BASE_GROUPS.items()}
    q = np.column_stack([x[f"q{i + 1}"] for i in range(model.n)])
    qd = np.column_stack([x[f"qd{i + 1}"] for i in range(model.n)])
    qdd = np.column_stack([x[f"qdd{i + 1}"] for i in range(model.n)])
    contacts = [
        rnea.Contact(
            "ls", "left_sole_link", kind="surface", mu=0.5, sole=(-0.05, 0.12, -0.04, 0.05)
        ),
        rnea.Contact("rs", "right_sole_link", (0.01, 0, 0)),
    ]
    res = rnea.contact_wrenches(
        model, q, qd, qdd, base=(g["base_pose"], g["base_twist"], g["base_dtwist"]),
        contacts=contacts, weights=[1.0, 3.0], height=100, speed=100,
    )  # fmt: skip
    names = ["ls_fx", "ls_fy", "ls_fz", "ls_mx", "ls_my", "ls_mz", "rs_fx", "rs_fy", "rs_fz"]
    want = np.column_stack([res.wrenches[:, 0, 3:], res.wrenches[:, 0, :3], res.wrenches[:, 1, 3:]])
    np.testing.assert_allclose(_block(header, data, names), want, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(data[:, -1], res.ok)
