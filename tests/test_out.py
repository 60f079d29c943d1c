"""inverse_dynamics(..., out=): the torques written into the caller's array, bit for bit
those of a new array, and an out that cannot take them refused in one line."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import rnea

sys.path.insert(0, str(Path(__file__).parent))
from floating_models import floating_tree_dict, random_base, random_pose
from tree_models import random_tree


def ur5_with_terms():
    d = rnea.load_robot("ur5").to_dict()
    rng = np.random.default_rng(3)
    for link in d["links"]:
        link["armature"] = float(rng.uniform(0.0, 0.3))
        link["viscous"] = float(rng.uniform(0.0, 0.5))
        link["coulomb"] = float(rng.uniform(0.0, 2.0))
        link["coulomb_velocity"] = float(rng.uniform(0.05, 0.5))
    return rnea.from_dict(d)


def case(kind, N=37):
    """(model, args, kwargs) of N seeded rows: the UR5, the UR5 with joint terms, a
    floating tree with tip and link loads."""
    rng = np.random.default_rng({"ur5": 1, "terms": 2, "floating": 3}[kind])
    if kind == "floating":
        model = rnea.from_dict(floating_tree_dict(random_tree(11, 6), random_base(11)))
    else:
        model = rnea.load_robot("ur5") if kind == "ur5" else ur5_with_terms()
    n = model.n
    q, qd, qdd = (rng.uniform(-2, 2, (N, n)) for _ in range(3))
    kw = {"ftip": rng.normal(0, 3, (N, 6))}
    if kind == "floating":
        kw["fext"] = rng.normal(0, 4, (N, n + 1, 6))
        kw["base"] = rnea.BaseState(
            random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
        )
    return model, (q, qd, qdd), kw


@pytest.mark.parametrize("kind", ["ur5", "terms", "floating"])
@pytest.mark.parametrize("compiled", [True, False])
def test_out_holds_the_bits_of_a_new_array_and_is_returned(kind, compiled):
    model, (q, qd, qdd), kw = case(kind)
    ref = rnea.inverse_dynamics(model, q, qd, qdd, compiled=compiled, **kw)
    # NaN first: every entry is written, none read (the joint terms are added in place).
    out = np.full((len(q), model.nv), np.nan)
    got = rnea.inverse_dynamics(model, q, qd, qdd, compiled=compiled, out=out, **kw)
    assert got is out
    assert np.array_equal(out, ref)
    # A C-contiguous view off a larger buffer's start (not aligned as numpy allocates).
    buf = np.full((len(q) + 1, model.nv), np.nan)
    view = buf[1:]
    assert rnea.inverse_dynamics(model, q, qd, qdd, compiled=compiled, out=view, **kw) is view
    assert np.array_equal(view, ref)
    assert np.isnan(buf[0]).all()


@pytest.mark.parametrize("kind", ["terms", "floating"])
def test_one_row_takes_an_out_of_the_result_shape(kind):
    """q (n,) gives tau (nv,): out is then (nv,), and (1, nv) is refused, as numpy's out=."""
    model, (q, qd, qdd), kw = case(kind)
    one = {k: (v[4] if isinstance(v, np.ndarray) else v) for k, v in kw.items()}
    if "base" in one:
        b = kw["base"]
        one["base"] = rnea.BaseState(b.pose[4], b.twist[4], b.dtwist[4])
    ref = rnea.inverse_dynamics(model, q[4], qd[4], qdd[4], **one)
    out = np.full(model.nv, np.nan)
    assert rnea.inverse_dynamics(model, q[4], qd[4], qdd[4], out=out, **one) is out
    assert np.array_equal(out, ref)
    with pytest.raises(rnea.RneaError, match=rf"out .* shape \({model.nv},\)"):
        rnea.inverse_dynamics(model, q[4], qd[4], qdd[4], out=np.empty((1, model.nv)), **one)


@pytest.mark.parametrize(
    "bad",
    [
        np.empty((37, 6), np.float32),
        np.empty((36, 6)),
        np.empty((37, 7)),
        np.empty((37, 6, 1)),
        np.empty((6, 37)).T,
        [[0.0] * 6] * 37,
    ],
)
def test_out_of_the_wrong_kind_is_refused(bad):
    model, (q, qd, qdd), _ = case("ur5")
    with pytest.raises(
        rnea.RneaError,
        match=r"^out must be a writeable C-contiguous float64 array of shape \(37, 6\)",
    ):
        rnea.inverse_dynamics(model, q, qd, qdd, out=bad)
    ro = np.empty((37, 6))
    ro.flags.writeable = False
    with pytest.raises(rnea.RneaError, match="writeable"):
        rnea.inverse_dynamics(model, q, qd, qdd, out=ro)


@pytest.mark.parametrize("name", ["q", "qd", "qdd"])
def test_out_sharing_an_input_is_refused_and_the_input_kept(name):
    model, rows, _ = case("ur5")
    rows = dict(zip(["q", "qd", "qdd"], (r.copy() for r in rows)))
    keep = rows[name].copy()
    with pytest.raises(rnea.RneaError, match=f"^out must not share memory with {name}$"):
        rnea.inverse_dynamics(model, **rows, out=rows[name])
    assert np.array_equal(rows[name], keep)


def test_no_rows_and_out():
    model = rnea.load_robot("ur5")
    z = np.empty((0, 6))
    out = np.empty((0, 6))
    assert rnea.inverse_dynamics(model, z, z.copy(), z.copy(), out=out) is out
