"""Closed-form joint torques: the kernel's recursion run on polynomials.

The recursion is not re-implemented here: the reference's passes
(:func:`rnea.kernel.reference.forward_pass`, :func:`rnea.kernel.reference.backward_pass`)
use + - * only, so they run on object arrays of :class:`Poly` values, sparse polynomials in
s_j = sin(k_j q_j), c_j = cos(k_j q_j), q_j, qd_j and qdd_j with c_j**2 written 1 - s_j**2
(the passes take this module's sin and cos, the polynomials' variables s_j and c_j).
Nothing is expanded by sympy: the torque comes out as a polynomial, and is grouped as
sum_j M_j(q) qdd_j + sum_jk c_jk(q) qd_j qd_k + g(q) before it becomes a sympy expression.

Two kinds of coefficients:

- exact (a robot with ``parameters:``): the description read a second time with every
  numeric field a sympy expression: a declared parameter with a numeric value becomes a
  symbol (``L1``, ``m2``, ``g``), one declared as an expression stays that expression of the
  others, and literals become exact rationals (``0.8`` -> 4/5); the model preparation of
  :mod:`rnea.model` and :func:`rnea.model.lie.exp_twist_coefficients` is redone in exact
  arithmetic, and small coefficients are simplified by sympy;
- floats (any other robot): the numeric model's kernel constants, the numbers ``rnea
  torques`` computes with; terms below :data:`TOLERANCE` of the torque's largest dropped.

Joint variables are the symbols ``q1..qn``, ``qd1..qdn``, ``qdd1..qddn``. A run is bounded
(:data:`MAX_TERMS`, :data:`MAX_SECONDS` of CPU time, checked within each product): past
either, a one-line :class:`RneaError`.

sympy is an optional extra (``pip install 'rnea[symbolic]'``), imported on first use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError, RobotError, visible
from ..kernel import reference as kernel
from ..model import expressions


def require_sympy():
    """The sympy module, or a one-line error saying how to install it."""
    try:
        import sympy
    except ImportError:
        raise RneaError(
            "symbolic torques need sympy, which is not installed: pip install 'rnea[symbolic]'"
        ) from None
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
        self.functions = {
            "sin": sp.sin,
            "cos": sp.cos,
            "tan": sp.tan,
            "sqrt": sp.sqrt,
            "asin": sp.asin,
            "acos": sp.acos,
            "atan": sp.atan,
            "atan2": sp.atan2,
            "exp": sp.exp,
            "log": sp.log,
            "abs": sp.Abs,
            "radians": lambda x: x * sp.pi / 180,
            "degrees": lambda x: x * 180 / sp.pi,
        }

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
                return self.sp.sympify(
                    expressions.fold(tree, self.number, name, self.functions.__getitem__)
                )
            except (ArithmeticError, ValueError, TypeError) as exc:
                raise RobotError(f"cannot evaluate '{x}': {exc}", self.source, where) from None
        return self.number(x)

    def matrix(self, x, rows: int, cols: int, where: str):
        return self.sp.Matrix(
            rows,
            cols,
            [self.scalar(x[r][c], f"{where}[{r}][{c}]") for r in range(rows) for c in range(cols)],
        )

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
            sym = sp.Symbol(name, positive=True) if values[name] > 0 else sp.Symbol(name, real=True)
            exprs[name] = sym
            numeric[sym] = values[name]
    return exprs, numeric


# ---------------------------------------------------------------------------------------
# The model's constants in exact arithmetic (mirrors rnea.model.lie and rnea.model)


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
    """sympy form of :func:`rnea.model.lie.exp_twist_coefficients`: (k, [E0, E1, E2, E3], 3x4
    each)."""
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
    numeric: object = None  # the rnea.Model of the same description (its floats)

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
    from ..model.dh import table_kind

    if table_kind(d):  # a DH table: the links it converted to, in numbers
        d = numeric.to_dict()
    sp = require_sympy()
    exprs, values = parameter_symbols(sp, d.get("parameters") or {}, source)
    ex = Exact(sp, source, exprs)
    gravity = ex.vector(d.get("gravity", list(DEFAULT_GRAVITY)), 3, "gravity")
    M, A, G = [], [], []
    from ..model.model import DEFAULT_COULOMB_VELOCITY, JOINT_TERM_KEYS

    defaults = {**{key: 0 for key in JOINT_TERM_KEYS}, "coulomb_velocity": DEFAULT_COULOMB_VELOCITY}
    terms = {key: [] for key in defaults}
    for i, link in enumerate(d["links"]):
        where = f"links[{i}]"
        for key, default in defaults.items():
            terms[key].append(
                ex.scalar(link[key], f"{where}.{key}") if key in link else ex.number(default)
            )
        Mi = ex.matrix(link["M"], 4, 4, f"{where}.M")
        if "A" in link:
            Ai = ex.vector(link["A"], 6, f"{where}.A")
        else:
            Ai = sp.simplify(_adjoint(sp, _inv_se3(sp, Mi)) * ex.vector(link["S"], 6, f"{where}.S"))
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
    M_tip = (
        ex.matrix(tip["M"], 4, 4, "tip.M")
        if tip is not None and "M" in tip
        else M[numeric.tip_link]
    )
    return SymbolicModel(
        numeric.name,
        tuple(M),
        tuple(A),
        tuple(G),
        M_tip,
        gravity,
        exprs,
        values,
        numeric.joint_names,
        numeric.kinds,
        {key: tuple(v) for key, v in terms.items()},
        tuple(int(p) for p in numeric.parent),
        numeric.tip_link,
        numeric,
    )


def load(spec, *, tip=None, lock=False, base=None, floating=False) -> SymbolicModel:
    """The :class:`SymbolicModel` of a YAML or URDF file or a built-in robot's name; ``tip``,
    ``lock`` and ``base`` as for :func:`rnea.load_robot` (a URDF's numbers stay numbers: it
    has no parameters to keep as symbols)."""
    from ..model.builtin import check_no_urdf_options, resolve, urdf_options

    path = resolve(spec)
    source = str(spec)
    if floating:  # the symbolic recursion is written for a fixed base
        from ..errors import RneaError

        raise RneaError(
            "rnea explain does not handle a floating base yet (`floating`)",
            source,
            params=("floating",),
        )
    from ..model.files import read_text, robot_format

    text = read_text(path, source)
    kind = robot_format(path, text)
    if kind == "urdf":
        from ..model.urdf import import_urdf

        return model_from_dict(import_urdf(text, source, **urdf_options(tip, lock, base)), source)
    check_no_urdf_options(source, tip, lock, base)
    if kind == "mjcf":
        from ..model.mjcf import import_mjcf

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


# ---------------------------------------------------------------------------------------
# The recursion on polynomials in sin, cos, q, qd, qdd

#: Bounds of one closed form: terms in any quantity of the recursion, and CPU seconds.
MAX_TERMS = 100_000
MAX_SECONDS = 60.0
#: In the float closed form, a term below this fraction of the largest term of its torque
#: is dropped: it is below what the robot's float numbers resolve (rounding leaves 1e-17
#: terms where exact arithmetic cancels, and a URDF's pi/2 written to 10 digits 5e-12).
TOLERANCE = 1e-10
SERVES = (
    "`symbolic` serves up to about 7 joints with axes along their frames' axes (as "
    "from DH parameters or most URDFs) and 4 in general (see docs/debugging.md)"
)
#: Coefficients of at most this many terms are simplified with sympy (exact form only).
SIMPLIFY_TERMS = 8

_BITS = 16  # bits per exponent in a packed monomial
_FIELDS = 5  # per joint j: sin(k_j q_j), cos(k_j q_j), q_j, qd_j, qdd_j
_MASK = (1 << _BITS) - 1
_CHECK_EVERY = 50_000  # term products between two looks at the clock


class _Ring:
    """Packed monomials of one run: an int with a field of _BITS per joint and variable.

    The recursion's quantities are polynomials in s_j = sin(k_j q_j), c_j = cos(k_j q_j),
    q_j, qd_j and qdd_j whose coefficients are floats (the model's numbers) or exact sympy
    expressions of the parameters. Products replace c_j**2 by 1 - s_j**2, so that a
    polynomial is unique and cancellations show as missing terms; nothing else is expanded
    later (no sympy ``expand`` of a large expression).
    """

    def __init__(
        self, sp, n: int, exact: bool, name: str, max_terms: int, seconds: float, progress=None
    ):
        import time

        self.sp, self.n, self.exact, self.name = sp, n, exact, name
        self.max_terms, self.seconds, self.progress = max_terms, seconds, progress
        self.c2 = [(2 << self.shift(j, 1), 2 << self.shift(j, 0)) for j in range(n)]
        self.c2mask = sum(c for c, _ in self.c2)
        self.dynamic = sum(_MASK << self.shift(j, f) for j in range(n) for f in (3, 4))
        self.clock = time.process_time
        self.start = self.clock()
        self.work = 0
        self.next_check = _CHECK_EVERY
        self.stage = "starting"
        self.done, self.total = 0, 4 * n

    @staticmethod
    def shift(j: int, f: int) -> int:
        return (_FIELDS * j + f) * _BITS

    def gen(self, j: int, f: int) -> Poly:
        return Poly(self, {1 << self.shift(j, f): 1})

    def step(self, stage: str):
        """One step of the run done (progress) and the bounds checked."""
        self.stage = stage
        self.done += 1
        self.check()

    def tick(self, work: int):
        self.work += work
        if self.work >= self.next_check:
            self.next_check = self.work + _CHECK_EVERY
            self.check()

    def check(self, terms: int = 0):
        if terms > self.max_terms:
            raise RneaError(
                f"the closed form grows past {self.max_terms} terms in one "
                f"quantity ({self.stage}): too large; {SERVES}",
                self.name,
                params=("symbolic",),
            )
        if self.clock() - self.start > self.seconds:
            raise RneaError(
                f"the closed form takes more than {self.seconds:g} s of CPU time "
                f"({self.stage}): too large; {SERVES}",
                self.name,
                params=("symbolic",),
            )
        if self.progress is not None:
            self.progress(self.done, self.total)

    def multiply(self, c1, c2):
        c = c1 * c2
        if self.exact and (getattr(c1, "is_Add", False) or getattr(c2, "is_Add", False)):
            c = self.sp.expand(c)
        return c


class Poly:
    """A polynomial of a :class:`_Ring`: ``terms`` maps a packed monomial to its (non-zero)
    coefficient. Supports what the kernel does with its values: +, -, * with polynomials
    and scalars (floats or sympy)."""

    __slots__ = ("ring", "terms")

    def __init__(self, ring: _Ring, terms: dict):
        self.ring = ring
        self.terms = terms

    def _of(self, x) -> dict:
        if isinstance(x, Poly):
            return x.terms
        return {0: x} if x else {}

    def __add__(self, other):
        b = self._of(other)
        if not b:
            return self
        a = self.terms
        if len(a) < len(b):
            a, b = b, a
        out = dict(a)
        for m, c in b.items():
            v = out.get(m)
            if v is None:
                out[m] = c
            else:
                v = v + c
                if v:
                    out[m] = v
                else:
                    del out[m]
        return Poly(self.ring, out)

    __radd__ = __add__

    def __neg__(self):
        return Poly(self.ring, {m: -c for m, c in self.terms.items()})

    def __sub__(self, other):
        return self + (-other)

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, other):
        ring = self.ring
        if not isinstance(other, Poly):
            if not other:
                return Poly(ring, {})
            if other == 1:
                return self
            return Poly(
                ring,
                {
                    m: c
                    for m, c in ((m, ring.multiply(c, other)) for m, c in self.terms.items())
                    if c
                },
            )
        a, b = self.terms, other.terms
        out = {}
        mask, mul, limit, width = ring.c2mask, ring.multiply, ring.max_terms, len(b)
        for m1, c1 in a.items():
            ring.tick(width)  # the bounds hold within one large product too
            if len(out) > limit:
                ring.check(len(out))
            for m2, c2 in b.items():
                m, c = m1 + m2, mul(c1, c2)
                if m & mask:  # some c_j**2 = 1 - s_j**2
                    parts = [(m, c)]
                    for c2bit, s2bit in ring.c2:
                        if m & c2bit:
                            parts = [
                                x
                                for mm, cc in parts
                                for x in ((mm - c2bit, cc), (mm - c2bit + s2bit, -cc))
                            ]
                else:
                    parts = ((m, c),)
                for mm, cc in parts:
                    v = out.get(mm)
                    v = cc if v is None else v + cc
                    if v:
                        out[mm] = v
                    else:
                        out.pop(mm, None)
        if len(out) > limit:
            ring.check(len(out))
        return Poly(ring, out)

    __rmul__ = __mul__


class _Convert:
    """Polynomials of a :class:`_Ring` to sympy expressions in sin(k q), cos(k q), q, qd, qdd."""

    def __init__(self, ring: _Ring, k, q, qd, qdd):
        sp = ring.sp
        self.ring, self.sp = ring, sp
        self.vars = []
        for j in range(ring.n):
            kj = k[j] if ring.exact else float(k[j])
            arg = q[j] if kj == 1 else (sp.Float(kj) if not ring.exact else kj) * q[j]
            self.vars.append((sp.sin(arg), sp.cos(arg), q[j], qd[j], qdd[j]))
        self.powers = {}

    def coefficient(self, c):
        return self.sp.Float(c) if isinstance(c, float) else self.sp.sympify(c)

    def monomial(self, m: int) -> list:
        factors = []
        j = 0
        while m:
            for f in range(_FIELDS):
                e = (m >> (f * _BITS)) & _MASK
                if e:
                    key = (j, f, e)
                    x = self.powers.get(key)
                    if x is None:
                        x = self.powers[key] = self.vars[j][f] ** e
                    factors.append(x)
            m >>= _FIELDS * _BITS
            j += 1
        return factors

    def __call__(self, x):
        sp = self.sp
        if not isinstance(x, Poly):
            return sp.sympify(x)
        return sp.Add(*[sp.Mul(self.coefficient(c), *self.monomial(m)) for m, c in x.terms.items()])


def joint_symbols(sp, n: int) -> tuple:
    """(q, qd, qdd): three tuples of n real symbols q1.., qd1.., qdd1.."""
    return tuple(
        tuple(sp.Symbol(f"{g}{i}", real=True) for i in range(1, n + 1)) for g in ("q", "qd", "qdd")
    )


class SymbolicResult:
    """The recursion's quantities as sympy expressions (unsimplified, as the kernel built them;
    converted on first access).

    tau (n,); T (n, 12) T_{i,i-1} as [R | p] row-major; V, Vdot, F (n, 6); all object arrays.
    q, qd, qdd: the joint symbols. ``exact``: coefficients are exact sympy numbers and the
    parameters' symbols (else floats, the numeric model's).
    """

    def __init__(self, model, raw: dict, convert: _Convert, q, qd, qdd, exact: bool):
        self.model, self.q, self.qd, self.qdd, self.exact = model, q, qd, qdd, exact
        self._raw, self._convert, self._done = raw, convert, {}

    def _get(self, key):
        if key not in self._done:
            raw = self._raw[key]
            self._done[key] = np.vectorize(self._convert, otypes=[object])(raw)
        return self._done[key]

    tau = property(lambda self: self._get("tau"))
    T = property(lambda self: self._get("T"))
    V = property(lambda self: self._get("V"))
    Vdot = property(lambda self: self._get("Vdot"))
    F = property(lambda self: self._get("F"))


def _recursion(sm: SymbolicModel, ftip, exact: bool, max_terms: int, seconds: float, progress):
    """(ring, raw quantities as Polys, converter, joint symbols) of the kernel's recursion."""
    sp = require_sympy()
    n = sm.n
    source = (sm.numeric.source if sm.numeric is not None else None) or sm.name
    ring = _Ring(sp, n, exact, source, max_terms, seconds, progress)
    if exact:
        C, k, A, G, Ttip = kernel_constants(sm)
        vdot0 = [sp.Integer(0)] * 3 + list(-sm.gravity)
        ex = Exact(sp, None, {})
        ft = [sp.Integer(0)] * 6 if ftip is None else [ex.number(f) for f in ftip]
    else:
        kc = sm.numeric.kernel_constants
        C, k, A, G, Ttip = (
            np.array(np.asarray(a).tolist(), dtype=object)
            for a in (kc.C, kc.k, kc.A, kc.G, kc.Ttip)
        )
        vdot0 = [0.0] * 3 + [-float(g) for g in sm.numeric.gravity]
        ft = [0.0] * 6 if ftip is None else [float(f) for f in ftip]
    q, qd, qdd = joint_symbols(sp, n)
    pq, pqd, pqdd = ([ring.gen(j, f) for j in range(n)] for f in (2, 3, 4))
    one = lambda x: np.array([x], dtype=object)  # noqa: E731  (one row)

    def sincos(j, qj):
        s, c = one(ring.gen(j, 0)), one(ring.gen(j, 1))
        ring.step(f"forward pass, link {j + 1} of {n}")
        return s, c

    def step(i):
        ring.step(f"backward pass, link {i} of {n}")

    pl = kernel.plan(G, sm.parent, sm.tip_link)
    zero = np.full((1, 6), 0.0, dtype=object)
    Ts, Vs, Vds = kernel.forward_pass(
        C, k, A, pl.parent, one(pq), one(pqd), one(pqdd), zero, one(vdot0), sincos
    )
    Fs, taus = kernel.backward_pass(A, G, pl, Ts, Vs, Vds, Ttip, one(ft), step=step)
    tau = np.array([t[0] for t in taus], dtype=object)
    T, V, Vd, F = (np.array([x[0] for x in slots[1:]], dtype=object) for slots in (Ts, Vs, Vds, Fs))
    raw = {"tau": tau, "T": T, "V": V, "Vdot": Vd, "F": F}
    return ring, raw, _Convert(ring, k, q, qd, qdd), (q, qd, qdd), (pqd, pqdd)


def newton_euler(sm: SymbolicModel, ftip=None, exact: bool | None = None) -> SymbolicResult:
    """Run the reference's passes (:mod:`rnea.kernel.reference`) on symbols. ``ftip``: 6
    numbers or None. ``exact``: as for :func:`torques`."""
    exact = _exact(sm, exact)
    _, raw, convert, (q, qd, qdd), _ = _recursion(sm, ftip, exact, MAX_TERMS, MAX_SECONDS, None)
    return SymbolicResult(sm, raw, convert, q, qd, qdd, exact)


def _exact(sm: SymbolicModel, exact):
    if exact is None:
        return bool(sm.parameters) or sm.numeric is None
    if not exact and sm.numeric is None:
        raise RneaError(
            "a float closed form needs the numeric model (load the robot with "
            "rnea.explain.symbolic.load)",
            sm.name,
        )
    return bool(exact)


def simplify_torque(expr, qd, qdd):
    """A torque grouped as sum_j M_j(q) qdd_j + sum_jk c_jk(q) qd_j qd_k + g(q), each
    coefficient simplified (the structure of the equations of motion). For small
    expressions: it expands ``expr`` (:func:`torques` groups its polynomials instead)."""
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
    :func:`rnea.inverse_dynamics` adds them to the rigid-body torque (the YAML's exact
    values)."""
    sp = require_sympy()
    jt = sm.joint_terms
    if not jt:
        return (sp.Integer(0),) * sm.n
    return tuple(
        jt["armature"][i] * qdd[i]
        + jt["viscous"][i] * qd[i]
        + jt["coulomb"][i] * sp.tanh(qd[i] / jt["coulomb_velocity"][i])
        for i in range(sm.n)
    )


def _float_joint_terms(sp, model, qd, pqd, pqdd) -> tuple:
    """The numeric model's joint terms: (polynomial part armature qdd + viscous qd, the
    Coulomb and offset part as sympy), per joint, as :func:`rnea.inverse_dynamics` adds them."""
    n = model.n
    if not model.has_joint_terms:
        return [0] * n, [sp.Integer(0)] * n
    poly, other = [], []
    for i in range(n):
        poly.append(pqdd[i] * float(model.armature[i]) + pqd[i] * float(model.viscous[i]))
        cp, cn = float(model.coulomb_pos[i]), float(model.coulomb_neg[i])
        tanh = sp.tanh(qd[i] / sp.Float(float(model.coulomb_velocity[i])))
        if cp == cn:
            coulomb = sp.Float(cp) * tanh if cp else sp.Integer(0)
        else:
            coulomb = sp.Piecewise((sp.Float(cp), qd[i] >= 0), (sp.Float(cn), True)) * tanh
        offset = float(model.offset[i])
        other.append(coulomb + (sp.Float(offset) if offset else 0))
    return poly, other


def _grouped(ring: _Ring, convert: _Convert, p, tolerance: float, simplify: bool):
    """A torque's polynomial as sum over the monomials d of qd and qdd of coefficient(q) * d,
    terms below ``tolerance`` of the largest dropped (float form), each coefficient
    simplified when small (exact form)."""
    sp = ring.sp
    if not isinstance(p, Poly):
        return sp.sympify(p)
    floor, digits = 0.0, None
    if not ring.exact and tolerance > 0 and p.terms:
        largest = max(abs(c) for c in p.terms.values())
        floor = tolerance * largest
        # Rounded to 1e-13 of the largest: the sums' rounding, 0.0014469000000000287 where
        # the robot says 0.0014469, is below that and would only lengthen the text.
        digits = 13 - math.floor(math.log10(largest)) if largest > 0 else None
    groups = {}
    for m, c in p.terms.items():
        if ring.exact or abs(c) >= floor:
            c = round(c, digits) if digits is not None else c
            groups.setdefault(m & ring.dynamic, {})[m - (m & ring.dynamic)] = c
    out = []
    for d in sorted(groups):
        terms = groups[d]
        coeff = convert(Poly(ring, terms))
        if ring.exact and simplify:
            ring.check()
            coeff = sp.factor_terms(sp.simplify(coeff) if len(terms) <= SIMPLIFY_TERMS else coeff)
        out.append(coeff * sp.Mul(*convert.monomial(d)))
    return sp.Add(*out)


def torques(
    spec_or_model,
    ftip=None,
    simplify: bool = True,
    *,
    exact: bool | None = None,
    tolerance: float = TOLERANCE,
    max_terms: int | None = None,
    seconds: float | None = None,
    progress=None,
) -> tuple:
    """(SymbolicResult, tau) for a YAML path, built-in name or :class:`SymbolicModel`.

    tau: n sympy expressions, the rigid-body torque of the recursion plus the joint terms
    (what ``rnea torques`` computes), grouped as sum_j M_j(q) qdd_j + sum_jk c_jk(q) qd_j
    qd_k + g(q) (plus Coulomb friction) unless ``simplify`` is false (then as the kernel
    built it, expanded).

    ``exact``: coefficients in exact arithmetic with the YAML's ``parameters`` as symbols
    (each small coefficient then simplified by sympy); False: the numeric model's floats,
    terms below ``tolerance`` times the torque's largest dropped. None (the
    default): exact when the robot has parameters. A run is bounded by ``max_terms`` (in any
    quantity of the recursion; default :data:`MAX_TERMS`) and ``seconds`` of CPU time
    (:data:`MAX_SECONDS`): past either, a one-line :class:`RneaError`. ``progress(done,
    total)`` is called as the run goes.
    """
    sm = spec_or_model if isinstance(spec_or_model, SymbolicModel) else load(spec_or_model)
    exact = _exact(sm, exact)
    ring, raw, convert, (q, qd, qdd), (pqd, pqdd) = _recursion(
        sm,
        ftip,
        exact,
        MAX_TERMS if max_terms is None else max_terms,
        MAX_SECONDS if seconds is None else seconds,
        progress,
    )
    r = SymbolicResult(sm, raw, convert, q, qd, qdd, exact)
    sp = ring.sp
    if exact:
        polys = list(raw["tau"])
        extra = joint_terms(sm, qd, qdd)
    else:
        add, extra = _float_joint_terms(sp, sm.numeric, qd, pqd, pqdd)
        polys = [t + a for t, a in zip(raw["tau"], add)]
    taus = []
    for i, (p, e) in enumerate(zip(polys, extra), start=1):
        ring.stage = f"grouping tau{i}"
        ring.check()
        taus.append(
            (_grouped(ring, convert, p, tolerance, simplify) if simplify else convert(p)) + e
        )
        ring.step(f"tau{i} done")
    ring.done = ring.total
    ring.check()
    return r, tuple(taus)


@dataclass(frozen=True)
class MimicForm:
    """The closed form of a robot with mimic joints in its independent coordinates.

    ``q``, ``qd``, ``qdd``: the coordinates' symbols (q1.. counting the independent joints,
    as the trajectory's columns); ``names``, ``kinds`` their joints'; ``rules`` one line per
    mimic joint, its substitution q_j = a q_m + b; ``tau`` the coordinates' forces, each
    sum_k P[k, i] tau_k with the kernel joints' symbols substituted."""

    q: tuple
    qd: tuple
    qdd: tuple
    names: tuple
    kinds: tuple
    rules: tuple
    tau: tuple


def mimic_torques(r: SymbolicResult, taus) -> MimicForm:
    """The kernel joints' closed form ``taus`` (of :func:`torques`) as the independent
    coordinates' generalised forces tau_u = P^T tau_k: each mimic joint's symbols replaced
    by q_j = a q_m + b, qd_j = a qd_m, qdd_j = a qdd_m (a and b exact decimals in exact
    form, floats otherwise), each force regrouped by the coordinates' qdd and qd
    products. Ball joints have no such form (an error)."""
    sp = require_sympy()
    model = r.model.numeric
    c = model.coordinates
    if c.balls:
        raise RneaError(
            f"a closed form of {model.name}'s ball joints is not written "
            f"({', '.join(b.name for b in c.balls)}): explain a row of them instead",
            model.source or None,
        )
    number = (lambda x: sp.Rational(repr(float(x)))) if r.exact else sp.Float
    q, qd, qdd = joint_symbols(sp, c.nv)
    sub = {}
    rules = []
    for k in range(c.n):
        v, a, b = int(c.vsource[k]), float(c.scale[k]), float(c.shift[k])
        one = a == 1.0
        sub[r.q[k]] = (q[v] if one else number(a) * q[v]) + (number(b) if b else 0)
        sub[r.qd[k]] = qd[v] if one else number(a) * qd[v]
        sub[r.qdd[k]] = qdd[v] if one else number(a) * qdd[v]
    for m in c.mimics:
        rules.append(
            f"{model.joint_names[m.joint]} (kernel joint {m.joint + 1}): "
            f"q = {_text(sp, sub[r.q[m.joint]])}, qd = {_text(sp, sub[r.qd[m.joint]])}, "
            f"qdd = {_text(sp, sub[r.qdd[m.joint]])}"
        )
    products = list(qdd) + [a * b for j, a in enumerate(qd) for b in qd[j:]]
    out = []
    for v in range(c.nv):
        total = sp.Add(
            *[
                (taus[k] if c.P[k, v] == 1 else number(c.P[k, v]) * taus[k]).xreplace(sub)
                for k in np.flatnonzero(c.P[:, v])
            ]
        )
        parts = sp.collect(sp.expand(total), products, evaluate=False)
        out.append(sp.Add(*[coeff * term for term, coeff in parts.items()]))
    kinds = tuple(model.kinds[c.carrier[v]] for v in range(c.nv))
    return MimicForm(q, qd, qdd, tuple(c.names), kinds, tuple(rules), tuple(out))


def _latex_names(q, qd, qdd) -> dict:
    names = {}
    for i, (a, b, c) in enumerate(zip(q, qd, qdd), start=1):
        names[a] = f"q_{{{i}}}"
        names[b] = f"\\dot{{q}}_{{{i}}}"
        names[c] = f"\\ddot{{q}}_{{{i}}}"
    return names


def _text(sp, expr) -> str:
    """sympy's text form, floats as Python writes them (the shortest form that reads back)."""
    from sympy.printing.str import StrPrinter

    class Printer(StrPrinter):
        def _print_Float(self, e):
            return repr(float(e))

    return Printer().doprint(expr)


def format_torques(r: SymbolicResult, taus, latex: bool = False, mimic=None) -> str:
    """The closed form as text (one ``tau_i = ...`` line per joint, sympy syntax) or LaTeX;
    with ``mimic`` (a :class:`MimicForm`) the independent coordinates' forces instead."""
    sp = require_sympy()
    sm = r.model
    symbols = (r.q, r.qd, r.qdd) if mimic is None else (mimic.q, mimic.qd, mimic.qdd)
    if mimic is not None:
        taus = mimic.tau
    if latex:
        names = _latex_names(*symbols)
        lines = [
            f"\\tau_{{{i}}} &= {sp.latex(t, symbol_names=names)}"
            for i, t in enumerate(taus, start=1)
        ]
        return "\\begin{aligned}\n" + " \\\\\n".join(lines) + "\n\\end{aligned}\n"
    unit = {
        "revolute": ("rad", "rad/s", "rad/s^2", "N m"),
        "prismatic": ("m", "m/s", "m/s^2", "N"),
        "helical": ("rad", "rad/s", "rad/s^2", "N m"),
    }
    head = [
        f"{visible(sm.name)}: joint torques in closed form (the rnea kernel run on sympy symbols)"
    ]
    names, kinds = (sm.joint_names, sm.kinds) if mimic is None else (mimic.names, mimic.kinds)
    if mimic is not None:
        head[0] += (
            ", in the independent joints' coordinates: tau_u = P^T tau_k, a master's "
            "including its mimics'"
        )
    for i, kind in enumerate(kinds, start=1):
        u = unit[kind]
        head.append(
            f"  joint {i} ({visible(names[i - 1])}, {kind}): q{i} [{u[0]}], "
            f"qd{i} [{u[1]}], qdd{i} [{u[2]}], tau{i} [{u[3]}]"
        )
    for rule in mimic.rules if mimic is not None else ():
        head.append(f"  mimic {visible(rule)}")
    if sm.parameters:
        shown = ", ".join(
            f"{name} = {sm.values[e]:g}" if e in sm.values else f"{name} = {e}"
            for name, e in sm.parameters.items()
        )
        head.append(f"  parameters (kept as symbols; values in the YAML): {visible(shown)}")
    if not r.exact:
        head.append(
            f"  numbers: the model's floats; terms below {TOLERANCE:g} of the "
            "torque's largest dropped, the others rounded to 1e-13 of it"
        )
    g = list(sm.gravity) if r.exact else [float(x) for x in sm.numeric.gravity]
    head.append(f"  gravity in {{0}}: {g}; F_tip as given (default 0)")
    body = [f"tau{i} = {_text(sp, t)}" for i, t in enumerate(taus, start=1)]
    return "\n".join([*head, "", *body]) + "\n"
