"""inverse_dynamics(..., fma=True): the recursion's fused multiply-add build.

It is opt-in and its bits are not the exact recursion's, so the checks are a stated
tolerance against the exact compiled path and the numpy reference (independent code), on
every instruction set this CPU runs and on any split of the rows; where a set has no such
build (the baseline), fma=True is the exact path bit for bit.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_floating import states as floating_states
from test_floating import tree_case as floating_tree_case
from tree_models import random_tree

import rnea
from rnea.kernel import _core, core

# |tau_fma - tau| per joint, relative to that joint's largest |tau| over the rows: the
# recursion's roundings in another order (a few ulp of the terms it sums).
TOLERANCE = 1e-12


def _rows(n, N, seed):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-2.0, 2.0, (N, n)) for _ in range(3))


def _within(a, b):
    scale = np.maximum(np.abs(b).max(axis=0), 1e-300)
    return float((np.abs(a - b).max(axis=0) / scale).max())


def _models():
    out = [rnea.load_robot(name) for name in ("ur5", "panda", "puma560")]
    out += [random_tree(seed, n).model() for seed, n in ((3, 7), (11, 12), (5, 20))]
    return out


def _each_isa():
    chosen = _core.isa()
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            yield isa
    finally:
        _core._use_isa(chosen)


@pytest.mark.parametrize("index", range(6))
def test_fma_torques_are_the_exact_torques_within_the_tolerance(index):
    model = _models()[index]
    N = 1000
    q, qd, qdd = _rows(model.n, N, index)
    ftip = np.random.default_rng(index).normal(0, 5, (N, 6))
    reference = rnea.inverse_dynamics(
        model, q[:200], qd[:200], qdd[:200], ftip[:200], compiled=False
    )
    for isa in _each_isa():
        exact = rnea.inverse_dynamics(model, q, qd, qdd, ftip, threads=2)
        fused = rnea.inverse_dynamics(model, q, qd, qdd, ftip, threads=2, fma=True)
        assert _within(fused, exact) <= TOLERANCE, isa
        assert _within(fused[:200], reference) <= TOLERANCE, isa
        if core.fma_isa() == "":  # no fused build for this set: the exact path itself
            assert np.array_equal(fused, exact), isa
        # Its bits may depend on a row's place among the lanes (a vectorised loop and its
        # remainder contract alike only up to rounding): within the tolerance, on any split.
        one = rnea.inverse_dynamics(
            model, q[:300], qd[:300], qdd[:300], ftip[:300], threads=1, fma=True
        )
        assert _within(one, exact[:300]) <= TOLERANCE, isa


def test_fma_runs_the_fused_build_where_the_cpu_has_one():
    """Where a set has a fused build, fma=True runs it (some bits differ from the exact
    path's on enough rows); the default stays the exact path."""
    model = rnea.load_robot("ur5")
    q, qd, qdd = _rows(model.n, 5000, 1)
    builds = []
    for isa in _each_isa():
        build = core.fma_isa()
        builds.append(build)
        exact = rnea.inverse_dynamics(model, q, qd, qdd)
        fused = rnea.inverse_dynamics(model, q, qd, qdd, fma=True)
        assert np.array_equal(rnea.inverse_dynamics(model, q, qd, qdd, fma=False), exact)
        if build:
            assert build == f"{isa}_fma"
            assert not np.array_equal(fused, exact), isa
        else:
            assert isa == "default"
    if not any(builds):
        pytest.skip("this CPU has no instruction set with a fused multiply-add build")


def test_fma_with_a_floating_base_and_loads():
    _, _, model, _, _ = floating_tree_case(23, 6)
    N = 400
    base, q, qd, qdd = floating_states(model.n, N, 23)
    rng = np.random.default_rng(23)
    fext = rng.normal(0, 5, (N, model.n + 1, 6))
    exact = rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fext)
    fused = rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fext, fma=True)
    reference = rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fext, compiled=False)
    assert _within(fused, exact) <= TOLERANCE
    assert _within(fused, reference) <= TOLERANCE


@pytest.mark.parametrize("value", ["yes", 1, None])
def test_fma_takes_only_a_bool(value):
    model = rnea.load_robot("ur5")
    q = np.zeros((3, model.n))
    with pytest.raises(rnea.RneaError, match="fma must be True or False"):
        rnea.inverse_dynamics(model, q, q, q, fma=value)
