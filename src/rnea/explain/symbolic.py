"""Closed-form joint torques: the kernel's recursion run on sympy expressions.

The robot description is read a second time with every numeric field turned into a sympy
expression: a declared parameter with a numeric value becomes a symbol (``L1``, ``m2``,
``g``), a parameter declared as an expression stays that expression of the others, and
literals become exact rationals (``0.8`` -> 4/5). Joint variables are the symbols
``q1..qn``, ``qd1..qdn``, ``qdd1..qddn``.

The recursion is not re-implemented here: :mod:`rnea.kernel` is plain Python on scalars, so
it is loaded once more with ``sin``/``cos`` bound to sympy's and run on object arrays of
expressions. What this module adds is the model preparation of :mod:`rnea.model` and
:func:`rnea.lie.exp_twist_coefficients` in exact arithmetic, and the simplification.

sympy is an optional extra (``pip install 'rnea[symbolic]'``), imported on first use.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError, RobotError
from ..kernel import reference as kernel
from ..model import expressions


def require_sympy():
    """The sympy module, or a one-line error saying how to install it."""
    try:
        import sympy
    except ImportError:
        raise RneaError("symbolic torques need sympy, which is not installed: "
                        "pip install 'rnea[symbolic]'") from None
    return sympy


# ---------------------------------------------------------------------------------------
# Fields of the description as sympy expressions


class Exact:
    """Turns YAML values (numbers, expression strings) into exact sympy expressions."""

    def __init__(self, sp, source, parameters: dict):
        self.sp = sp
        self.source = source
        self.parameters = parameters
        self.constants = {"pi": sp.pi, "e": sp.E, "tau": 2 * sp.pi}
        self.functions = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "sqrt": sp.sqrt,
                          "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
                          "atan2": sp.atan2, "exp": sp.exp, "log": sp.log, "abs": sp.Abs,
                          "radians": lambda x: x * sp.pi / 180,
                          "degrees": lambda x: x * 180 / sp.pi}

    def number(self, value):
        # The decimal the user wrote, exactly: 0.1 is 1/10, not the nearest binary double.
        if isinstance(value, int):
            return self.sp.Integer(value)
        return self.sp.Rational(repr(float(value)))

    def scalar(self, x, where: str):
        if isinstance(x, str):
            tree = expressions.parse(x, self.source, where)

            def name(id_):
                if id_ in self.parameters:
                    return self.parameters[id_]
                if id_ in self.constants:
                    return self.constants[id_]
                raise expressions.unknown_name(id_, x, self.parameters, self.source, where)

            try:
                return self.sp.sympify(expressions.fold(tree, self.number, name,
                                                        self.functions.__getitem__))
            except (ArithmeticError, ValueError, TypeError) as exc:
                raise RobotError(f"cannot evaluate '{x}': {exc}", self.source, where) from None
        return self.number(x)

    def matrix(self, x, rows: int, cols: int, where: str):
        return self.sp.Matrix(rows, cols, [self.scalar(x[r][c], f"{where}[{r}][{c}]")
                                           for r in range(rows) for c in range(cols)])

    def vector(self, x, n: int, where: str):
        return self.sp.Matrix(n, 1, [self.scalar(x[j], f"{where}[{j}]") for j in range(n)])


def parameter_symbols(sp, params: dict, source=None) -> tuple[dict, dict]:
    """(name -> expression, symbol -> numeric value) for the ``parameters:`` mapping.

    A parameter given as a number is a symbol (positive if its value is, which lets sympy
    simplify sqrt(L**2) to L); one given as an expression is that expression.
    """
    values = expressions.evaluate_parameters(params, source)
    exprs, numeric = {}, {}
    exact = Exact(sp, source, exprs)
    for name, raw in params.items():
        if isinstance(raw, str):
            exprs[name] = exact.scalar(raw, f"parameters.{name}")
        else:
            sym = sp.Symbol(name, positive=True) if values[name] > 0 else sp.Symbol(name,
                                                                                 real=True)
            exprs[name] = sym
            numeric[sym] = values[name]
    return exprs, numeric


# ---------------------------------------------------------------------------------------
# The model's constants in exact arithmetic (mirrors rnea.lie and rnea.model)


def _skew(sp, w):
    return sp.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _inv_se3(sp, T):
    R, p = T[:3, :3], T[:3, 3]
    out = sp.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T * p
    return out


def _adjoint(sp, T):
    R, p = T[:3, :3], T[:3, 3]
    Ad = sp.zeros(6, 6)
    Ad[:3, :3] = R
    Ad[3:, 3:] = R
    Ad[3:, :3] = _skew(sp, p) * R
    return Ad


def _exp_twist_coefficients(sp, A):
    """sympy form of :func:`rnea.lie.exp_twist_coefficients`: (k, [E0, E1, E2, E3], 3x4 each)."""
    w, v = A[:3, 0], A[3:, 0]
    E = [sp.zeros(3, 4) for _ in range(4)]
    k = sp.simplify(sp.sqrt(w.dot(w)))
    if k == 0:
        E[0][:, :3] = sp.eye(3)
        E[3][:, 3] = -v
        return sp.Integer(0), E
    W = _skew(sp, w / k)
    W2 = sp.simplify(W * W)
    vh = v / k
    E[0][:, :3] = sp.eye(3) + W2
    E[1][:, :3] = -W
    E[2][:, :3] = -W2
    E[0][:, 3] = W * vh
    E[1][:, 3] = W2 * vh
    E[2][:, 3] = -W * vh
    E[3][:, 3] = -k * (sp.eye(3) + W2) * vh
    return k, [sp.simplify(e) for e in E]


@dataclass(frozen=True)
class SymbolicModel:
    """A robot description in exact arithmetic (sympy Matrices; frames and units as in Model).

    M: n 4x4 home poses in {0}; A: n 6x1 screws in {i}; G: n 6x6 inertias in {i};
    M_tip: 4x4; gravity: 3x1 in {0}. ``parameters`` maps each parameter's name to its
    symbol or expression, ``values`` each symbol to the number the YAML gives it.
    """

    name: str
    M: tuple
    A: tuple
    G: tuple
    M_tip: object
    gravity: object
    parameters: dict
    values: dict
    joint_names: tuple
    kinds: tuple
    joint_terms: dict = None  # armature, viscous, coulomb, coulomb_velocity -> n expressions
    parent: tuple = None  # lambda(i) per link, 0-based, -1 the base (None: a chain)
    tip_link: int = None  # the link {n+1} is attached to (None: the last)

    @property
    def n(self) -> int:
        return len(self.M)


def model_from_dict(d: dict, source=None) -> SymbolicModel:
    """The :class:`SymbolicModel` of a parsed YAML description.

    The description is first built and validated as a numeric :class:`rnea.Model`, so that
    every problem is reported the same way as for ``rnea torques``.
    """
    from ..model.model import DEFAULT_GRAVITY, from_dict

    numeric = from_dict(d, source)
    sp = require_sympy()
    exprs, values = parameter_symbols(sp, d.get("parameters") or {}, source)
    ex = Exact(sp, source, exprs)
    gravity = ex.vector(d.get("gravity", list(DEFAULT_GRAVITY)), 3, "gravity")
    M, A, G = [], [], []
    from ..model.model import DEFAULT_COULOMB_VELOCITY, JOINT_TERM_KEYS

    defaults = {**{key: 0 for key in JOINT_TERM_KEYS},
                "coulomb_velocity": DEFAULT_COULOMB_VELOCITY}
    terms = {key: [] for key in defaults}
    for i, link in enumerate(d["links"]):
        where = f"links[{i}]"
        for key, default in defaults.items():
            terms[key].append(ex.scalar(link[key], f"{where}.{key}") if key in link
                              else ex.number(default))
        Mi = ex.matrix(link["M"], 4, 4, f"{where}.M")
        if "A" in link:
            Ai = ex.vector(link["A"], 6, f"{where}.A")
        else:
            Ai = sp.simplify(_adjoint(sp, _inv_se3(sp, Mi)) * ex.vector(link["S"], 6,
                                                                       f"{where}.S"))
        if "G" in link:
            Gi = ex.matrix(link["G"], 6, 6, f"{where}.G")
        else:
            raw = link.get("inertia", [0, 0, 0])
            if len(raw) == 3 and not any(isinstance(r, (list, tuple)) for r in raw):
                I = sp.diag(*ex.vector(raw, 3, f"{where}.inertia"))
            else:
                I = ex.matrix(raw, 3, 3, f"{where}.inertia")
            Gi = sp.diag(I, ex.scalar(link["mass"], f"{where}.mass") * sp.eye(3))
        M.append(Mi)
        A.append(Ai)
        G.append(Gi)
    tip = d.get("tip")
    M_tip = (ex.matrix(tip["M"], 4, 4, "tip.M") if tip is not None and "M" in tip
             else M[numeric.tip_link])
    return SymbolicModel(numeric.name, tuple(M), tuple(A), tuple(G), M_tip, gravity, exprs,
                         values, numeric.joint_names, numeric.kinds,
                         {key: tuple(v) for key, v in terms.items()},
                         tuple(int(p) for p in numeric.parent), numeric.tip_link)


def load(spec, *, tip=None, lock=False, base=None, floating=False) -> SymbolicModel:
    """The :class:`SymbolicModel` of a YAML or URDF file or a built-in robot's name; ``tip``,
    ``lock`` and ``base`` as for :func:`rnea.load_robot` (a URDF's numbers stay numbers: it
    has no parameters to keep as symbols)."""
    from ..model.builtin import check_no_urdf_options, resolve, urdf_options

    path = resolve(spec)
    source = str(spec)
    if floating:  # the symbolic recursion is written for a fixed base
        from ..errors import RneaError

        raise RneaError("rnea explain does not handle a floating base yet (--floating)", source)
    if path.suffix.lower() == ".urdf":
        from ..model.urdf import import_urdf_file

        return model_from_dict(import_urdf_file(path, **urdf_options(tip, lock, base)), source)
    check_no_urdf_options(source, tip, lock, base)
    from ..model.files import read_text

    text = read_text(path, source)
    if path.suffix.lower() == ".xml":
        from ..model.mjcf import import_mjcf, is_mjcf

        if is_mjcf(text):
            return model_from_dict(import_mjcf(path, source)[0], source)
    from ..model.model import load_yaml_data

    return model_from_dict(load_yaml_data(text, source), source)


def kernel_constants(sm: SymbolicModel):
    """The kernel's constant arrays (see :mod:`rnea.kernel`) as object arrays of sympy."""
    sp = require_sympy()
    n = sm.n
    C = np.empty((n, 4, 12), dtype=object)
    k = np.empty(n, dtype=object)
    parent = sm.parent if sm.parent is not None else tuple(range(-1, n - 1))
    tip = sm.tip_link if sm.tip_link is not None else n - 1
    for i in range(n):
        M_im1_i = _inv_se3(sp, sp.eye(4) if parent[i] < 0 else sm.M[parent[i]]) * sm.M[i]
        k[i], E = _exp_twist_coefficients(sp, sm.A[i])
        Minv = _inv_se3(sp, M_im1_i)
        for t in range(4):
            C[i, t] = list(sp.expand(E[t] * Minv))  # row-major 3x4, as the kernel reads it
    A = np.array([list(a) for a in sm.A], dtype=object)
    G = np.array([[list(Gi.row(r)) for r in range(6)] for Gi in sm.G], dtype=object)
    T_tip_n = _inv_se3(sp, sm.M_tip) * sm.M[tip]
    Ttip = np.array(list(sp.expand(T_tip_n[:3, :])), dtype=object)
    return C, k, A, G, Ttip


_KERNEL = None


def _kernel():
    """rnea.kernel loaded once more, with sin and cos taken from sympy."""
    global _KERNEL
    if _KERNEL is None:
        sp = require_sympy()
        spec = importlib.util.spec_from_file_location("rnea._kernel_symbolic", kernel.__file__)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        # The kernel's functions look these names up in their module at call time; sines
        # and cosines come from one function (a polynomial on floats).

        def sincos_lanes(k, q, s, c, nl):
            for r in range(nl):
                s[r] = sp.sin(k * q[r])
                c[r] = sp.cos(k * q[r])

        module._sincos_lanes = sincos_lanes
        _KERNEL = module
    return _KERNEL


def joint_symbols(sp, n: int) -> tuple:
    """(q, qd, qdd): three tuples of n real symbols q1.., qd1.., qdd1.."""
    return tuple(tuple(sp.Symbol(f"{g}{i}", real=True) for i in range(1, n + 1))
                 for g in ("q", "qd", "qdd"))


@dataclass(frozen=True)
class SymbolicResult:
    """The recursion's quantities as sympy expressions (unsimplified, as the kernel built them).

    tau (n,); T (n, 12) T_{i,i-1} as [R | p] row-major; V, Vdot, F (n, 6); all object arrays.
    q, qd, qdd: the joint symbols.
    """

    model: SymbolicModel
    tau: np.ndarray
    T: np.ndarray
    V: np.ndarray
    Vdot: np.ndarray
    F: np.ndarray
    q: tuple
    qd: tuple
    qdd: tuple


def newton_euler(sm: SymbolicModel, ftip=None) -> SymbolicResult:
    """Run :func:`rnea.kernel.newton_euler_row` on symbols. ``ftip``: 6 numbers or None."""
    sp = require_sympy()
    n = sm.n
    q, qd, qdd = joint_symbols(sp, n)
    C, k, A, G, Ttip = kernel_constants(sm)
    vdot0 = np.array([sp.Integer(0)] * 3 + list(-sm.gravity), dtype=object)
    ex = Exact(sp, None, {})
    ft = np.array([sp.Integer(0) if ftip is None else ex.number(f)
                   for f in (ftip if ftip is not None else range(6))], dtype=object)
    tau = np.empty(n, dtype=object)
    T = np.empty((n, 12), dtype=object)
    V = np.empty((n, 6), dtype=object)
    Vd = np.empty((n, 6), dtype=object)
    F = np.empty((n, 6), dtype=object)
    _kernel().newton_euler_row(C, k, A, G, Ttip, sm.parent, sm.tip_link,
                               np.array(q, dtype=object), np.array(qd, dtype=object),
                               np.array(qdd, dtype=object), vdot0, ft, tau, T, V, Vd, F)
    return SymbolicResult(sm, tau, T, V, Vd, F, q, qd, qdd)


def simplify_torque(expr, qd, qdd):
    """A torque grouped as sum_j M_j(q) qdd_j + sum_jk c_jk(q) qd_j qd_k + g(q), each
    coefficient simplified (the structure of the equations of motion)."""
    sp = require_sympy()
    expr = sp.expand(expr)
    terms = list(qdd) + [a * b for j, a in enumerate(qd) for b in qd[j:]]
    parts = sp.collect(expr, terms, evaluate=False)
    out = sp.Integer(0)
    for term, coeff in parts.items():
        out += sp.factor_terms(sp.simplify(coeff)) * term
    return out


def joint_terms(sm: SymbolicModel, qd, qdd) -> tuple:
    """armature qdd + viscous qd + coulomb tanh(qd / coulomb_velocity), per joint, as
    :func:`rnea.inverse_dynamics` adds them to the rigid-body torque."""
    sp = require_sympy()
    jt = sm.joint_terms
    if not jt:
        return (sp.Integer(0),) * sm.n
    return tuple(jt["armature"][i] * qdd[i] + jt["viscous"][i] * qd[i]
                 + jt["coulomb"][i] * sp.tanh(qd[i] / jt["coulomb_velocity"][i])
                 for i in range(sm.n))


def torques(spec_or_model, ftip=None, simplify: bool = True) -> tuple:
    """(SymbolicResult, tau) for a YAML path, built-in name or :class:`SymbolicModel`.

    tau: n expressions, the rigid-body torque of the recursion plus the joint terms (what
    ``rnea torques`` computes), simplified unless ``simplify`` is false.
    """
    sm = spec_or_model if isinstance(spec_or_model, SymbolicModel) else load(spec_or_model)
    r = newton_euler(sm, ftip)
    taus = tuple(t + j for t, j in zip(r.tau, joint_terms(sm, r.qd, r.qdd)))
    if not simplify:
        return r, taus
    return r, tuple(simplify_torque(t, r.qd, r.qdd) for t in taus)


def _latex_names(r: SymbolicResult) -> dict:
    names = {}
    for i, (a, b, c) in enumerate(zip(r.q, r.qd, r.qdd), start=1):
        names[a] = f"q_{{{i}}}"
        names[b] = f"\\dot{{q}}_{{{i}}}"
        names[c] = f"\\ddot{{q}}_{{{i}}}"
    return names


def format_torques(r: SymbolicResult, taus, latex: bool = False) -> str:
    """The closed form as text (one ``tau_i = ...`` line per joint, sympy syntax) or LaTeX."""
    sp = require_sympy()
    sm = r.model
    if latex:
        names = _latex_names(r)
        lines = [f"\\tau_{{{i}}} &= {sp.latex(t, symbol_names=names)}"
                 for i, t in enumerate(taus, start=1)]
        return "\\begin{aligned}\n" + " \\\\\n".join(lines) + "\n\\end{aligned}\n"
    unit = {"revolute": ("rad", "rad/s", "rad/s^2", "N m"),
            "prismatic": ("m", "m/s", "m/s^2", "N"),
            "helical": ("rad", "rad/s", "rad/s^2", "N m")}
    head = [f"{sm.name}: joint torques in closed form (the rnea kernel run on sympy symbols)"]
    for i, kind in enumerate(sm.kinds, start=1):
        u = unit[kind]
        head.append(f"  joint {i} ({sm.joint_names[i - 1]}, {kind}): q{i} [{u[0]}], "
                    f"qd{i} [{u[1]}], qdd{i} [{u[2]}], tau{i} [{u[3]}]")
    if sm.parameters:
        shown = ", ".join(f"{name} = {sm.values[e]:g}" if e in sm.values else f"{name} = {e}"
                          for name, e in sm.parameters.items())
        head.append(f"  parameters (kept as symbols; values in the YAML): {shown}")
    head.append(f"  gravity in {{0}}: {list(sm.gravity)}; F_tip as given (default 0)")
    body = [f"tau{i} = {sp.sstr(t)}" for i, t in enumerate(taus, start=1)]
    return "\n".join(head + [""] + body) + "\n"
