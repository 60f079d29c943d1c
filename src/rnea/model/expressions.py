"""Arithmetic expressions in robot descriptions, evaluated safely (never with eval).

A description may declare ``parameters: {L1: 0.5, m2: "2 * m1"}`` and write numeric fields as
expressions over them (``"L1 + L2"``, ``"-m1/2"``, ``"pi/2"``, ``"sqrt(2)/2"``). Only numbers,
names of parameters and constants, + - * / ** %, unary signs and a few math functions are
accepted; anything else is a one-line error naming the field.
"""

from __future__ import annotations

import ast
import math
import operator

from ..errors import RobotError

CONSTANTS = {"pi": math.pi, "e": math.e, "tau": math.tau}
FUNCTIONS = {
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "sqrt": math.sqrt,
    "asin": math.asin,
    "acos": math.acos,
    "atan": math.atan,
    "atan2": math.atan2,
    "exp": math.exp,
    "log": math.log,
    "abs": abs,
    "radians": math.radians,
    "degrees": math.degrees,
}
_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
    ast.Mod: operator.mod,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}

# Bounds, so that no expression takes unbounded time, memory or recursion to evaluate.
#: Longest expression, characters.
MAX_EXPRESSION_CHARS = 2000
#: Deepest nesting of operations (1 + 1 + ... is nested as deep as it has terms).
MAX_EXPRESSION_DEPTH = 200
#: Largest |exponent| of **.
MAX_EXPONENT = 1000
#: Largest exact number (numerator or denominator) in symbolic evaluation, bits.
MAX_EXACT_BITS = 4096


def parse(text: str, source=None, where=None) -> ast.AST:
    """The syntax tree of an expression, after checking that it uses only allowed forms."""
    if len(text) > MAX_EXPRESSION_CHARS:
        raise RobotError(
            f"expression of {len(text)} characters: at most {MAX_EXPRESSION_CHARS} are allowed",
            source,
            where,
        )
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        # ValueError: an integer literal beyond Python's digit limit.
        raise RobotError(
            f"not a number or an arithmetic expression: '{text}'", source, where
        ) from None
    depth: dict[ast.AST, int] = {tree: 0}
    for node in ast.walk(tree):  # breadth first: parents before children
        for child in ast.iter_child_nodes(node):
            depth[child] = depth[node] + 1
        if depth[node] > MAX_EXPRESSION_DEPTH:
            raise RobotError(
                f"expression nested more than {MAX_EXPRESSION_DEPTH} levels deep: '{text[:40]}...'",
                source,
                where,
            )
        if (
            isinstance(node, ast.Constant)
            and isinstance(node.value, int)
            and not isinstance(node.value, bool)
            and node.value.bit_length() > 1100
        ):
            raise RobotError(f"integer literal too large in '{text[:40]}...'", source, where)
        ok = isinstance(
            node,
            (
                ast.Expression,
                ast.BinOp,
                ast.UnaryOp,
                ast.Name,
                ast.Load,
                ast.Call,
                ast.Constant,
                *_BINARY,
                *_UNARY,
            ),
        )
        if isinstance(node, ast.Constant) and (
            isinstance(node.value, bool) or not isinstance(node.value, (int, float))
        ):
            ok = False
        if isinstance(node, ast.Call) and not (
            isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS and not node.keywords
        ):
            ok = False
        if not ok:
            raise RobotError(
                f"'{text}' is not allowed in an expression (only numbers, "
                "parameters, + - * / ** and math functions)",
                source,
                where,
            )
    return tree


def fold(tree: ast.AST, number, name, function):
    """Reduce a tree from :func:`parse` bottom-up with the arithmetic operators of Python.

    ``number(value)`` turns a numeric literal (int or float) into a value, ``name(id)`` a
    name, ``function(id)`` a function name into a callable. The operators are those of
    :mod:`operator`, so the values may be floats or any type that overloads them (sympy).
    """

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return number(node.value)
        if isinstance(node, ast.Name):
            return name(node.id)
        if isinstance(node, ast.BinOp):
            left, right = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Pow):
                check_power(left, right)
            value = _BINARY[type(node.op)](left, right)
            if _exact_bits(value) > MAX_EXACT_BITS:  # products of exact numbers grow too
                raise ArithmeticError(f"an exact number of more than {MAX_EXACT_BITS} bits")
            return value
        if isinstance(node, ast.UnaryOp):
            return _UNARY[type(node.op)](ev(node.operand))
        if isinstance(node, ast.Call):
            return function(node.func.id)(*[ev(a) for a in node.args])
        raise AssertionError(node)  # parse() admits nothing else

    return ev(tree)


def _exact_bits(x) -> int:
    """Bits of an exact rational's numerator or denominator (sympy Rational, int), else 0."""
    p, q = getattr(x, "p", None), getattr(x, "q", None)
    if isinstance(x, int):
        p, q = x, 1
    if not (isinstance(p, int) and isinstance(q, int)):
        return 0
    return max(abs(p).bit_length(), q.bit_length())


def check_power(base, exponent):
    """Refuse ``base ** exponent`` beyond :data:`MAX_EXPONENT`, or an exact power of more
    than :data:`MAX_EXACT_BITS` bits (0.5**(10**12) is exact in sympy: a terabit)."""
    try:
        e = float(exponent)
    except (TypeError, ValueError):
        return  # a symbolic exponent: nothing is expanded
    if not abs(e) <= MAX_EXPONENT:
        raise ArithmeticError(f"exponent {exponent} beyond the limit of {MAX_EXPONENT}")
    if _exact_bits(base) * abs(e) > MAX_EXACT_BITS:
        raise ArithmeticError(f"the exact power has more than {MAX_EXACT_BITS} bits")


def unknown_name(name: str, text: str, parameters, source=None, where=None) -> RobotError:
    known = ", ".join(sorted(parameters)) or "none declared"
    return RobotError(f"unknown name '{name}' in '{text}' (parameters: {known})", source, where)


def evaluate(text: str, parameters: dict, source=None, where=None) -> float:
    """The value of ``text`` with the given parameter values."""
    tree = parse(text, source, where)

    def name(id_):
        if id_ in parameters:
            return parameters[id_]
        if id_ in CONSTANTS:
            return CONSTANTS[id_]
        raise unknown_name(id_, text, parameters, source, where)

    try:
        return float(fold(tree, float, name, FUNCTIONS.__getitem__))
    except RobotError:
        raise
    except OverflowError:
        raise RobotError(f"cannot evaluate '{text}': the value overflows", source, where) from None
    except (ArithmeticError, ValueError, TypeError) as exc:
        raise RobotError(f"cannot evaluate '{text}': {exc}", source, where) from None


def evaluate_parameters(params: dict, source=None) -> dict:
    """Values of the declared parameters; each may use those declared before it."""
    values: dict[str, float] = {}
    for name, raw in params.items():
        where = f"parameters.{name}"
        if not isinstance(name, str) or not name.isidentifier() or name in CONSTANTS:
            raise RobotError(
                "a parameter name must be an identifier other than pi, e, tau", source, where
            )
        if isinstance(raw, bool) or not isinstance(raw, (int, float, str)):
            raise RobotError(f"expected a number or an expression, got {raw!r}", source, where)
        value = float(raw) if not isinstance(raw, str) else evaluate(raw, values, source, where)
        if not math.isfinite(value):
            raise RobotError(f"expected a finite value, got {raw!r}", source, where)
        values[name] = value
    return values
