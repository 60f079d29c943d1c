"""Symbolic torques: the kernel run on sympy symbols.

References: the planar-2R closed form of the seed (NOTES.md; the difference must simplify
to 0), and the numeric kernel (`rnea.inverse_dynamics`) at seeded random points for robots
with 3-D rotations, a non-unit screw, S-form screws, a prismatic joint and joint terms.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import rnea
from rnea.errors import RneaError

sp = pytest.importorskip("sympy")
from conftest import invoke, planar_2r_closed_form  # noqa: E402

from rnea.explain import symbolic  # noqa: E402


def closed_form(P, q, qd, qdd):
    """NOTES.md: the seed's tau_1, tau_2 (g > 0, gravity along -y), in sympy."""
    return planar_2r_closed_form(q, qd, qdd, *(P[k] for k in ("L1", "L2", "m1", "m2", "g")),
                                 cos=sp.cos, sin=sp.sin)


def test_planar_2r_reproduces_the_seed_closed_form():
    r, taus = symbolic.torques("planar-2r")
    P = r.model.parameters
    assert set(P) == {"L1", "L2", "m1", "m2", "g"}
    assert all(isinstance(v, sp.Symbol) for v in P.values())
    for mine, seed in zip(taus, closed_form(P, r.q, r.qd, r.qdd)):
        assert sp.simplify(mine - seed) == 0
    # The unsimplified kernel output is the same function too.
    for raw, seed in zip(r.tau, closed_form(P, r.q, r.qd, r.qdd)):
        assert sp.simplify(raw - seed) == 0
    # Only the joint variables and the parameters appear.
    free = set().union(*(t.free_symbols for t in taus))
    assert free <= set(P.values()) | set(r.q) | set(r.qd) | set(r.qdd)


def test_cli_symbolic_text_and_latex(workdir):
    result = invoke(["explain", "planar-2r", "--symbolic"])
    assert result.exit_code == 0, result.output
    lines = {ln.split(" = ", 1)[0]: ln.split(" = ", 1)[1]
             for ln in result.stdout.splitlines() if ln.startswith("tau")}
    assert set(lines) == {"tau1", "tau2"}
    r, _ = symbolic.torques(symbolic.load("planar-2r"), simplify=False)
    names = {str(s): s for s in (*r.q, *r.qd, *r.qdd, *r.model.parameters.values())}
    printed = [sp.sympify(lines[k], locals=names) for k in ("tau1", "tau2")]
    for mine, seed in zip(printed, closed_form(r.model.parameters, r.q, r.qd, r.qdd)):
        assert sp.simplify(mine - seed) == 0
    assert "q1 [rad]" in result.stdout and "tau1 [N m]" in result.stdout
    latex = invoke(["explain", "planar-2r", "--symbolic", "--latex"]).stdout
    assert latex.startswith("\\begin{aligned}") and latex.rstrip().endswith("\\end{aligned}")
    assert "\\tau_{1} &=" in latex and "\\tau_{2} &=" in latex
    assert "\\ddot{q}_{1}" in latex and "\\dot{q}_{2}" in latex and "L_{1}" in latex


def _numeric_check(spec, seed=0, points=3, ftip=None):
    model = rnea.load_robot(spec)
    r, taus = symbolic.torques(spec, ftip=ftip, simplify=False)
    args = (*r.q, *r.qd, *r.qdd)
    f = sp.lambdify(args, [t.subs(r.model.values) for t in taus], "math")
    rng = np.random.default_rng(seed)
    for _ in range(points):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, model.n))
        want = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
        got = np.array(f(*q, *qd, *qdd), dtype=float)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (got, want)


def test_numeric_robot_matches_the_kernel():
    # No parameters, a non-unit first screw, rotated frames, decimals as exact rationals.
    _numeric_check("mr-3link", ftip=[0.5, -1, 2, 3, -4, 1])


def test_parameters_expressions_prismatic_and_joint_terms(workdir):
    (workdir / "rp.yaml").write_text("""
name: rp
parameters:
  a: 0.4
  m: 1.5
  m_tip: m / 3          # a parameter that is an expression of another
  c: sqrt(2) / 2
gravity: [0, 0, -9.81]
links:
  - M: [[1, 0, 0, a], [0, c, -c, 0], [0, c, c, 0.1], [0, 0, 0, 1]]
    S: [0, 0, 1, 0, 0, 0]
    mass: m
    inertia: [0.01, 0.02, m * a**2 / 12]
    viscous: 0.1
    coulomb: 0.2
  - M: [[0, 0, 1, a + 0.2], [0, 1, 0, 0], [-1, 0, 0, 0.1], [0, 0, 0, 1]]
    S: [0, 0, 0, 1, 0, 0]
    mass: m_tip
    inertia: [0.001, 0.001, 0.002]
    armature: 0.05
tip:
  M: [[1, 0, 0, a + 0.3], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]]
""")
    sm = symbolic.load("rp.yaml")
    assert sm.kinds == ("revolute", "prismatic")
    a, m = sm.parameters["a"], sm.parameters["m"]
    assert sm.parameters["m_tip"] == m / 3 and sm.parameters["c"] == sp.sqrt(2) / 2
    assert sm.M[1][0, 3] == a + sp.Rational(1, 5)
    _numeric_check("rp.yaml", seed=4, ftip=[0.1, 0.2, 0.3, 1, 2, 3])


def test_fields_become_exact_sympy():
    ex = symbolic.Exact(sp, "x.yaml", {"L1": sp.Symbol("L1"), "m1": sp.Symbol("m1")})
    L1, m1 = sp.symbols("L1 m1")
    assert ex.scalar(0.1, "f") == sp.Rational(1, 10)
    assert ex.scalar(3, "f") == 3
    assert ex.scalar("L1 + 0.25", "f") == L1 + sp.Rational(1, 4)
    assert ex.scalar("-m1/2", "f") == -m1 / 2
    assert ex.scalar("pi/2", "f") == sp.pi / 2
    assert ex.scalar("cos(radians(90))", "f") == 0
    with pytest.raises(RneaError, match=r"x.yaml: f: unknown name 'L3'"):
        ex.scalar("L3 * 2", "f")
    with pytest.raises(RneaError, match="not allowed"):
        ex.scalar("__import__('os')", "f")


def test_missing_sympy_is_one_line(monkeypatch, fails):
    monkeypatch.setitem(sys.modules, "sympy", None)
    with pytest.raises(RneaError, match=r"pip install 'rnea\[symbolic\]'"):
        symbolic.require_sympy()
    fails(["explain", "planar-2r", "--symbolic"], "need sympy", "rnea[symbolic]")
