"""The type information rnea ships: py.typed, and the compiled core's stub (_core.pyi),
which must name the functions and parameters the extension binds."""

import ast
import re
from pathlib import Path

import rnea
from rnea.kernel import _core

KERNEL = Path(rnea.__file__).parent / "kernel"


def _stub_signatures() -> dict[str, list[str]]:
    tree = ast.parse((KERNEL / "_core.pyi").read_text(encoding="utf-8"))
    return {
        f.name: [a.arg for a in f.args.args] for f in tree.body if isinstance(f, ast.FunctionDef)
    }


def _bound_signatures() -> dict[str, list[str]]:
    """Each bound function's parameter names, from nanobind's signature text (``def f(a:
    T, b: ndarray[device='cpu'], ...) -> R``: the names are the words before a colon)."""
    out = {}
    for name in dir(_core):
        sig = getattr(getattr(_core, name), "__nb_signature__", None)
        if sig is not None:
            out[name] = re.findall(r"[(,]\s*(\w+):", sig[0][0])
    return out


def test_the_package_is_marked_typed():
    assert (Path(rnea.__file__).parent / "py.typed").is_file()


def test_the_core_stub_matches_the_bindings():
    bound = _bound_signatures()
    assert {"isa", "isas"} <= set(bound)  # the Model class's methods: tests/test_core.py
    assert _stub_signatures() == bound
