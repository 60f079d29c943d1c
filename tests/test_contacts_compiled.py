"""rnea.contact_wrenches in the compiled core against its numpy reference
(``compiled=False``): the same contact points, activity, wrenches, torques, residuals and
verdicts to 1e-12 relative, on a quadruped (free, point and surface contacts, weights,
activity given or from height and speed, QP rows among closed-form ones), random chains of
revolute, prismatic and helical joints, and a chain with mimic joints (its torques from a
second inverse dynamics). tests/test_contacts*.py check the default (compiled) path against
Pinocchio, MuJoCo and the recursion with the wrenches as loads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_contacts_direct import floating_chain

import rnea
from rnea.kernel.contacts import Contact

DATA = Path(__file__).parent / "data" / "urdf"
QUAD = DATA / "quadruped_contacts.urdf"


def _base(rng, N):
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    return rnea.BaseState(
        np.c_[rng.uniform(-0.5, 0.5, (N, 3)), quat],
        rng.standard_normal((N, 6)),
        rng.standard_normal((N, 6)),
    )


def _rows(model, N, rng, nq=None, nv=None):
    nq, nv = nq or model.n, nv or model.n
    q = rng.uniform(-1, 1, (N, nq))
    return q, rng.uniform(-1, 1, (N, nv)), rng.uniform(-1, 1, (N, nv)), _base(rng, N)


def _agree(model, q, qd, qdd, **kw):
    """Both paths on the same call: every field the same to 1e-12 of its scale (the
    remaining residual, rounding where the contacts explain the row, to 1e-12 of the
    residual before the contacts)."""
    ref = rnea.contact_wrenches(model, q, qd, qdd, compiled=False, **kw)
    got = rnea.contact_wrenches(model, q, qd, qdd, **kw)
    for name, a, b in zip(ref._fields, ref, got):
        assert a.shape == b.shape, name
        if a.dtype == bool:
            assert (a == b).all(), name
            continue
        scale = np.abs(ref.required if name == "residual" else a).max(initial=0.0)
        assert np.abs(a - b).max(initial=0.0) <= 1e-12 * max(scale, 1.0), name
    return got


@pytest.fixture(scope="module")
def quadruped():
    return rnea.load_robot(str(QUAD), floating=True)


POINT = dict(kind="point", mu=0.6)
SOLE = dict(kind="surface", sole=(-0.04, 0.05, -0.03, 0.02), mu=0.8)
CASES = {
    "one free": ["a=FL_foot"],
    "two free, offsets": ["a=FL_foot:0.01,0.02,-0.03", "b=HR_foot:0,0,-0.02"],
    "free on the base": ["a=FL_foot", "b=HR_foot", "c=base:0.1,0,-0.1"],
    "points and a sole": [
        Contact("p", "FL_foot", **POINT),
        Contact("s", "HR_foot", (0.01, 0, 0), **SOLE),
        "f=FR_foot",
    ],
    "four points": [Contact(f, f"{f}_foot", **POINT) for f in ("FL", "FR", "HL", "HR")],
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("activity", ["given", "height and speed", "all"])
def test_compiled_is_the_numpy_reference(quadruped, case, activity):
    contacts = CASES[case]
    k = len(contacts)
    rng = np.random.default_rng(len(case) + len(activity))
    N = 700  # not a whole number of the core's blocks
    q, qd, qdd, base = _rows(quadruped, N, rng)
    kw = dict(base=base, contacts=contacts)
    if activity == "given":
        kw["active"] = rng.random((N, k)) < 0.6
    elif activity == "height and speed":
        kw.update(height=-0.1, speed=2.5)
    else:
        kw["active"] = np.ones((N, k))
    got = _agree(quadruped, q, qd, qdd, **kw)
    if activity == "height and speed":  # the test is exercised both ways
        assert 0.05 < got.active.mean() < 0.95
    assert got.ok.any()


def test_weights_tip_wrench_and_measured_loads(quadruped):
    rng = np.random.default_rng(5)
    N = 300
    q, qd, qdd, base = _rows(quadruped, N, rng)
    _agree(
        quadruped, q, qd, qdd, base=base, contacts=["a=FL_foot", "b=HL_foot:0,0.01,0"],
        weights=[0.5, 2.0], ftip=rng.standard_normal(6),
        fext=rng.standard_normal((N, quadruped.n + 1, 6)), active=rng.random((N, 2)) < 0.7,
    )  # fmt: skip


def test_one_row_no_rows_and_threads(quadruped):
    rng = np.random.default_rng(6)
    q, qd, qdd, base = _rows(quadruped, 1000, rng)
    contacts = ["a=FL_foot", "b=HR_foot:0.01,0,0"]
    one = rnea.BaseState(base.pose[3], base.twist[3], base.dtwist[3])
    row = _agree(quadruped, q[3], qd[3], qdd[3], base=one, contacts=contacts, active=[1, 1])
    assert row.wrenches.shape == (2, 6)
    assert row.tau.shape == (quadruped.n,)
    empty = rnea.BaseState(base.pose[:0], base.twist[:0], base.dtwist[:0])
    none = _agree(quadruped, q[:0], qd[:0], qdd[:0], base=empty, contacts=contacts)
    assert none.wrenches.shape == (0, 2, 6)
    kw = dict(base=base, contacts=contacts, height=0.0, speed=3.0)
    a = rnea.contact_wrenches(quadruped, q, qd, qdd, threads=1, **kw)
    b = rnea.contact_wrenches(quadruped, q, qd, qdd, threads=2, **kw)
    for name, x, y in zip(a._fields, a, b):
        assert np.array_equal(x, y), name  # rows are independent: the same bits


def test_contacts_on_the_base_alone(quadruped):
    """No contact on a moving link: the core runs on the robot's own model, the points'
    speeds from the frames' twists."""
    rng = np.random.default_rng(7)
    N = 400
    q, qd, qdd, base = _rows(quadruped, N, rng)
    contacts = ["c=base:0.1,0,-0.1", Contact("p", "base", (-0.1, 0.05, -0.1), kind="point")]
    got = _agree(quadruped, q, qd, qdd, base=base, contacts=contacts, height=0.0, speed=2.0)
    assert 0.05 < got.active.mean() < 0.95


@pytest.mark.parametrize("seed", [3, 11])
def test_random_chains(tmp_path, seed):
    model = floating_chain(tmp_path, seed)
    rng = np.random.default_rng(seed)
    N = 300
    q, qd, qdd, base = _rows(model, N, rng)
    links = model.link_names
    contacts = [f"a={links[2]}:0.1,-0.2,0.05", f"b={links[-1]}:0,0.03,0.2", f"c={links[3]}"]
    _agree(model, q, qd, qdd, base=base, contacts=contacts, active=rng.random((N, 3)) < 0.7)
    point = [Contact("p", links[-1], (0, 0, 0.1), kind="point"), f"f={links[1]}"]
    _agree(model, q, qd, qdd, base=base, contacts=point, active=np.ones((N, 2)))


def test_mimic_joints_second_inverse_dynamics():
    d = rnea.load_robot(str(DATA / "mimic_chain.urdf"), floating=True).to_dict()
    d["base_link"] = {"name": "base", "mass": 2.0, "inertia": [0.1, 0.2, 0.3]}
    model = rnea.from_dict(d, "heavy.yaml")
    c = model.coordinates
    assert not c.trivial
    rng = np.random.default_rng(9)
    N = 300
    q, qd, qdd, base = _rows(model, N, rng, c.nq, c.nv)
    link = model.link_names[-1]
    contacts = [Contact("tip", link, (0.02, -0.01, 0.03)), Contact("mid", model.link_names[1])]
    _agree(model, q, qd, qdd, base=base, contacts=contacts, active=rng.random((N, 2)) < 0.7)
    point = [Contact("tip", link, kind="point"), Contact("mid", model.link_names[1])]
    _agree(model, q, qd, qdd, base=base, contacts=point, height=0.0, speed=2.0)
