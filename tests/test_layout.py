"""The package layout (issue 15): every import of an rnea module resolves, and the modules
import each other without a cycle, counting the lazy imports inside functions too."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
EXTENSIONS = {"rnea.kernel._core"}


def modules() -> dict:
    found = {}
    for p in (SRC / "rnea").rglob("*.py"):
        name = ".".join(p.relative_to(SRC).with_suffix("").parts)
        found[name.removesuffix(".__init__")] = p
    return found


def imports(mods: dict) -> dict:
    """Module -> the rnea modules it imports (a package's __init__ included)."""
    graph = {}
    for m, p in mods.items():
        pkg = m if p.name == "__init__.py" else m.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1] if node.level else []
                mod = ".".join(base + ([node.module] if node.module else []))
                if mod.split(".")[0] == "rnea":
                    targets |= {
                        f"{mod}.{a.name}"
                        if f"{mod}.{a.name}" in mods or f"{mod}.{a.name}" in EXTENSIONS
                        else mod
                        for a in node.names
                    }
            elif isinstance(node, ast.Import):
                targets |= {a.name for a in node.names if a.name.split(".")[0] == "rnea"}
        graph[m] = set()
        for t in targets:
            assert t in mods or t in EXTENSIONS, f"{m} imports {t}, which does not exist"
            parts = t.split(".")
            graph[m] |= {
                ".".join(parts[:i]) for i in range(2, len(parts) + 1) if ".".join(parts[:i]) in mods
            }
        graph[m] -= {m} | {q for q in graph[m] if m.startswith(q + ".")}
    return graph


def test_no_import_cycles():
    graph = imports(modules())
    state, cycles = {}, []

    def visit(m, path):
        state[m] = "open"
        for t in sorted(graph[m]):
            if state.get(t) == "open":
                cycles.append([*path[path.index(t) :], t])
            elif t not in state:
                visit(t, [*path, t])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert cycles == []
