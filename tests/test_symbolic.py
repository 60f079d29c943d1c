"""Symbolic torques: the kernel run on sympy symbols.

References: the planar-2R closed form of the seed (NOTES.md; the difference must simplify
to 0), and the numeric kernel (`rnea.inverse_dynamics`) at seeded random points for robots
with 3-D rotations, a non-unit screw, S-form screws, a prismatic joint and joint terms, and
for every built-in robot (the printed closed form, read back, gives the same torques).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import rnea
from rnea.errors import RneaError
from rnea.model.builtin import builtin_names

sp = pytest.importorskip("sympy")
from conftest import invoke, planar_2r_closed_form  # noqa: E402

from rnea.explain import symbolic  # noqa: E402


def closed_form(P, q, qd, qdd):
    """NOTES.md: the seed's tau_1, tau_2 (g > 0, gravity along -y), in sympy."""
    return planar_2r_closed_form(
        q, qd, qdd, *(P[k] for k in ("L1", "L2", "m1", "m2", "g")), cos=sp.cos, sin=sp.sin
    )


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
    lines = {
        ln.split(" = ", 1)[0]: ln.split(" = ", 1)[1]
        for ln in result.stdout.splitlines()
        if ln.startswith("tau")
    }
    assert set(lines) == {"tau1", "tau2"}
    r, _ = symbolic.torques(symbolic.load("planar-2r"), simplify=False)
    names = {str(s): s for s in (*r.q, *r.qd, *r.qdd, *r.model.parameters.values())}
    printed = [sp.sympify(lines[k], locals=names) for k in ("tau1", "tau2")]
    for mine, seed in zip(printed, closed_form(r.model.parameters, r.q, r.qd, r.qdd)):
        assert sp.simplify(mine - seed) == 0
    assert "q1 [rad]" in result.stdout
    assert "tau1 [N m]" in result.stdout
    latex = invoke(["explain", "planar-2r", "--symbolic", "--latex"]).stdout
    assert latex.startswith("\\begin{aligned}")
    assert latex.rstrip().endswith("\\end{aligned}")
    assert "\\tau_{1} &=" in latex
    assert "\\tau_{2} &=" in latex
    assert "\\ddot{q}_{1}" in latex
    assert "\\dot{q}_{2}" in latex
    assert "L_{1}" in latex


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
    assert sm.parameters["m_tip"] == m / 3
    assert sm.parameters["c"] == sp.sqrt(2) / 2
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


def _texts_are_the_kernel(model, texts, values, seed, ftip=None, points=3):
    """The printed torques ``texts`` (with the parameters' ``values``) at random states are
    rnea.inverse_dynamics's torques."""
    values = {str(k): v for k, v in values.items()}
    rng = np.random.default_rng(seed)
    for _ in range(points):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.n))
        env = dict(values)
        for i in range(model.n):
            env[f"q{i + 1}"], env[f"qd{i + 1}"], env[f"qdd{i + 1}"] = q[i], qd[i], qdd[i]
        want = rnea.inverse_dynamics(model, q, qd, qdd, ftip)
        got = np.array([evaluate_text(t, env) for t in texts])
        assert np.abs(got - want).max() <= 1e-9 * (1 + np.abs(want).max()), (got, want)


def _evaluates_to_the_kernel(model, r, taus, seed, ftip=None):
    _texts_are_the_kernel(model, [symbolic._text(sp, t) for t in taus], r.model.values, seed, ftip)


def evaluate_text(text: str, env: dict) -> float:
    """The value of a printed expression (sympy's text form: + - * / **, parentheses,
    calls of sin, cos, tanh, sqrt) with the names in ``env``: a small reader of its own,
    independent of sympy, and flat (Python's eval recurses once per term of a long sum)."""
    import math
    import re

    tokens = re.findall(r"\d+\.?\d*(?:e[-+]?\d+)?|[A-Za-z_]\w*|\*\*|[-+*/()]", text)
    assert "".join(tokens) == text.replace(" ", ""), "unexpected characters"
    functions = {"sin": math.sin, "cos": math.cos, "tanh": math.tanh, "sqrt": math.sqrt}
    pos = 0

    def peek():
        return tokens[pos] if pos < len(tokens) else None

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def expr():
        total = 0.0
        sign = 1.0
        while True:
            while peek() in ("+", "-"):
                sign *= -1.0 if take() == "-" else 1.0
            total += sign * term()
            if peek() not in ("+", "-"):
                return total
            sign = 1.0

    def term():
        value = power()
        while peek() in ("*", "/"):
            value = value * power() if take() == "*" else value / power()
        return value

    def power():
        base = atom()
        if peek() == "**":
            take()
            if peek() == "-":  # x**-1 never printed bare by sympy, but cheap to read
                take()
                return base ** -atom()
            return base ** atom()
        return base

    def atom():
        tok = take()
        if tok == "(":
            value = expr()
            assert take() == ")"
            return value
        if tok == "-":
            return -power()
        if tok in functions:
            assert take() == "("
            value = functions[tok](expr())
            assert take() == ")"
            return value
        if tok[0].isdigit():
            return float(tok)
        return env[tok]

    value = expr()
    assert pos == len(tokens)
    return value


def _printed_closed_form_is_the_kernel(robot, text, seed):
    model = rnea.load_robot(robot)
    lines = dict(ln.split(" = ", 1) for ln in text.splitlines() if ln.startswith("tau"))
    assert list(lines) == [f"tau{i}" for i in range(1, model.n + 1)]
    _texts_are_the_kernel(model, list(lines.values()), symbolic.load(robot).values, seed)


# The 7-joint Pandas: 35 000 terms, some 15 s each; every other built-in about a second.
@pytest.mark.parametrize(
    "robot",
    [
        pytest.param(name, marks=pytest.mark.slow) if name.startswith("panda") else name
        for name in builtin_names()
    ],
)
def test_every_builtin_closed_form_is_the_kernel(robot, workdir):
    """``rnea explain ROBOT --symbolic`` finishes on every built-in robot, and its printed
    closed form, read back, is rnea's torque at random states."""
    result = invoke(["explain", robot, "--symbolic"])
    assert result.exit_code == 0, result.output
    _printed_closed_form_is_the_kernel(robot, result.stdout, seed=len(robot))


def test_the_text_reader_reads_what_sympy_prints():
    x, y = sp.symbols("x y")
    e = -2.5 * x**2 * sp.sin(y) / 3 + sp.cos(x + y) ** 3 - (x - y) * sp.tanh(x / 0.01) + 1e-20
    env = {"x": 0.3, "y": -1.1}
    assert evaluate_text(sp.sstr(e), env) == pytest.approx(float(e.subs(env)), rel=1e-14)


@pytest.mark.parametrize("robot", ["ur5", "puma560", "mr-3link"])
def test_float_closed_form_with_a_tip_wrench(robot):
    model = rnea.load_robot(robot)
    ftip = [0.5, -1, 2, 3, -4, 1]
    r, taus = symbolic.torques(robot, ftip=ftip)
    assert not r.exact
    _evaluates_to_the_kernel(model, r, taus, seed=7, ftip=ftip)
    # Grouped as M(q) qdd + velocity products + gravity: each term a coefficient of q
    # times one qdd_j, one qd_j qd_k, or neither.
    dynamic = set(r.qd) | set(r.qdd)
    for t in taus:
        for term in sp.Add.make_args(t):
            outside = [f for f in sp.Mul.make_args(term) if f.free_symbols & dynamic]
            assert sum(sp.degree(f, v) for f in outside for v in f.free_symbols) <= 2, term


def test_ur5_closed_form_groups_and_drops_rounding():
    """UR5 (the URDF's 1.570796325 for pi/2 leaves 5e-12 terms, rounding 1e-17 ones): the
    grouped form keeps no term below the tolerance, and far fewer than the raw expansion."""
    r, grouped = symbolic.torques("ur5")
    for g, raw in zip(grouped, r._raw["tau"]):
        floats = [abs(float(x)) for x in sp.preorder_traversal(g) if x.is_Float]
        assert min(floats) >= symbolic.TOLERANCE * max(floats)
        assert len(floats) < len(raw.terms) / 1.5
        assert min(abs(c) for c in raw.terms.values()) < 1e-15 * max(floats)


def test_progress_is_reported_to_the_end():
    seen = []
    symbolic.torques("ur5", progress=lambda done, total: seen.append((done, total)))
    assert seen
    assert all(t == seen[0][1] for _, t in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert seen[-1][0] == seen[-1][1] == 4 * 6


def test_bounds_are_one_line_errors(monkeypatch, fails):
    with pytest.raises(RneaError, match=r"ur5: the closed form grows past 50 terms"):
        symbolic.torques("ur5", max_terms=50)
    with pytest.raises(RneaError, match=r"more than 0 s of CPU time.*serves up to about 7"):
        symbolic.torques("ur5", seconds=0)
    monkeypatch.setattr(symbolic, "MAX_TERMS", 200)
    fails(["explain", "ur5", "--symbolic"], "ur5", "grows past 200 terms", "docs/debugging.md")


def _general_chain(path, n, seed=0):
    """A chain whose joint axes are turned by random rotations (no axis along another)."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    T, links = np.eye(4), []
    for _ in range(n):
        step = np.eye(4)
        step[:3, :3] = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
        step[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        T = T @ step
        w, p = T[:3, 2], T[:3, 3]
        links.append(
            f"  - M: {T.tolist()}\n    S: {np.r_[w, -np.cross(w, p)].tolist()}\n"
            "    mass: 1.0\n    inertia: [0.01, 0.02, 0.03]\n"
        )
    path.write_text(f"name: chain{n}\nlinks:\n" + "".join(links))


def test_a_general_chain_is_refused_in_one_line(fails, workdir, monkeypatch):
    """Beyond the sizes served the bound stops the run (a 9-joint chain; the bound lowered
    to keep the test short)."""
    monkeypatch.setattr(symbolic, "MAX_TERMS", 20_000)
    _general_chain(workdir / "chain.yaml", 9)
    fails(["explain", "chain.yaml", "--symbolic"], "chain.yaml", "grows past", "terms")


def test_a_small_general_chain_matches_the_kernel(workdir):
    _general_chain(workdir / "chain.yaml", 3, seed=3)
    model = rnea.load_robot("chain.yaml")
    r, taus = symbolic.torques("chain.yaml")
    _evaluates_to_the_kernel(model, r, taus, seed=3)


def test_float_joint_terms_asymmetric_coulomb_and_offset(workdir):
    (workdir / "f.yaml").write_text("""
name: f
links:
  - M: [[1, 0, 0, 0.3], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    S: [0, 1, 0, 0, 0, 0]
    mass: 1.2
    inertia: [0.01, 0.02, 0.03]
    armature: 0.05
    viscous: 0.2
    coulomb_pos: 0.4
    coulomb_neg: 0.3
    offset: -0.1
  - M: [[1, 0, 0, 0.6], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    S: [1, 0, 0, 0, 0, 0]
    mass: 0.7
    inertia: [0.01, 0.01, 0.02]
    coulomb: 0.25
""")
    model = rnea.load_robot("f.yaml")
    r, taus = symbolic.torques("f.yaml")
    f = sp.lambdify((*r.q, *r.qd, *r.qdd), list(taus), "math")
    rng = np.random.default_rng(5)
    for _ in range(6):  # both signs of qd: both Coulomb branches
        q, qd, qdd = rng.uniform(-2, 2, (3, 2))
        assert np.allclose(
            f(*q, *qd, *qdd), rnea.inverse_dynamics(model, q, qd, qdd), rtol=1e-12, atol=1e-12
        )


def test_cli_shows_progress_on_a_terminal(workdir, monkeypatch):
    """explain --symbolic feeds the terminal progress bar (rnea.io.progress.Progress, shown
    on a terminal after a second) from the run's steps, and closes it before printing."""
    from rnea.io import progress

    seen, closed = [], []

    class Recording(progress.Progress):
        def update(self, done, total):
            seen.append((done, total))

        def close(self):
            closed.append(len(seen))

    monkeypatch.setattr(progress, "Progress", Recording)
    result = invoke(["explain", "mr-3link", "--symbolic"])
    assert result.exit_code == 0, result.output
    assert seen[-1] == (12, 12)
    assert closed == [len(seen)]


def test_a_random_tree_with_full_inertias_matches_the_kernel(workdir):
    """A kinematic tree (branches, a tip on one of them, arbitrary axes, inertias off the
    centre of mass frame's axes, prismatic joints): the float closed form is the kernel's."""
    import yaml
    from tree_models import random_tree

    for seed in (11, 14):  # three roots; two children of one link; both kinds of joint
        tree = random_tree(seed, 4)
        (workdir / "tree.yaml").write_text(yaml.safe_dump(tree.to_dict()))
        model = rnea.load_robot("tree.yaml")
        assert not model.is_chain
        assert set(model.kinds) == {"revolute", "prismatic"}
        r, taus = symbolic.torques("tree.yaml", ftip=[0.1, -0.2, 0.3, 1, -2, 3])
        _evaluates_to_the_kernel(model, r, taus, seed=seed, ftip=[0.1, -0.2, 0.3, 1, -2, 3])


def test_ur5_urdf_closed_form_matches_pinocchio(workdir):
    """An independent reference: the closed form printed for the UR5 URDF, read back, is
    Pinocchio's rnea on the same URDF (plus its damping, which rnea reads as viscous)."""
    from pathlib import Path

    pin = pytest.importorskip("pinocchio")
    urdf = Path(__file__).resolve().parent / "data" / "urdf" / "ur5_robot.urdf"
    result = invoke(["explain", urdf, "--symbolic"])
    assert result.exit_code == 0, result.output
    lines = dict(ln.split(" = ", 1) for ln in result.stdout.splitlines() if ln.startswith("tau"))
    pm = pin.buildModelFromUrdf(str(urdf))
    data = pm.createData()
    model = rnea.load_robot(urdf)
    assert pm.nv == model.n == len(lines) == 6
    rng = np.random.default_rng(55)
    for _ in range(4):
        q, qd, qdd = rng.uniform(-2, 2, (3, 6))
        env = {
            f"{g}{i + 1}": v[i] for g, v in (("q", q), ("qd", qd), ("qdd", qdd)) for i in range(6)
        }
        want = pin.rnea(pm, data, q, qd, qdd) + model.viscous * qd
        got = np.array([evaluate_text(lines[f"tau{i}"], env) for i in range(1, 7)])
        assert np.abs(got - want).max() <= 1e-9 * np.abs(want).max(), (got, want)
