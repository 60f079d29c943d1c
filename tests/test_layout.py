"""The package layout and the names the docs give it.

Every import of an rnea module resolves; the modules import each other without a cycle
(the lazy imports inside functions counted too) and only downward, in the layer order
model -> kernel -> io -> jobs -> explain -> cli; every Sphinx-style target (``:mod:``,
``:func:``, ``:class:``, ``:data:``, ``:attr:``, ``:meth:``) in the sources resolves; every
source path the sources and the docs name exists; docs/internals.md lists every module and
holds the current drawing of the house.

``python tests/test_layout.py`` prints the drawing (paste it into docs/internals.md).
"""

from __future__ import annotations

import ast
import importlib
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
EXTENSIONS = {"rnea.kernel._core"}
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
INTERNALS = ROOT / "docs" / "internals.md"
#: The comment in docs/internals.md before the drawing of the house.
HOUSE_MARK = "<!-- the house: python tests/test_layout.py -->"

#: The layers, lowest first: a module imports only from its own layer and those before it.
LAYERS = ("model", "kernel", "io", "jobs", "explain", "cli")
#: Modules outside the layers: any layer may import them, and they import only each other
#: (the package's ``__init__``, the public API, re-exports every layer and is exempt).
BASE = ("rnea.errors", "rnea.threads", "rnea.trajectory")
#: Upward imports the layout still has, each with its reason; a test fails once one is
#: gone, so that the list cannot outlive its entries.
UPWARD: dict[tuple[str, str], str] = {}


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


def layer(module: str) -> int | None:
    """The index of a module's layer in :data:`LAYERS`; None outside the layers."""
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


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


def test_layers_import_only_downward():
    graph = imports(modules())
    wrong, used = [], set()
    for m, targets in sorted(graph.items()):
        if m == "rnea":
            continue
        for t in sorted(targets):
            if t == "rnea":
                wrong.append(f"{m} imports the public API (rnea); import the defining module")
            elif m in BASE or layer(m) is None:
                if t not in BASE:
                    wrong.append(f"{m} (a base module) imports {t}")
            elif t not in BASE and layer(t) > layer(m):
                if (m, t) in UPWARD:
                    used.add((m, t))
                elif not any(a == m and b.startswith(t + ".") for a, b in UPWARD):  # its package
                    wrong.append(f"{m} ({LAYERS[layer(m)]}) imports {t} ({LAYERS[layer(t)]})")
    assert wrong == []
    assert set(UPWARD) - used == set(), "upward imports gone: remove them from UPWARD"


#: The kernel's algorithm modules (the Python references of the compiled core's drivers).
ALGORITHMS = ("reference", "crba", "aba", "derivatives", "regressor")


def test_every_algorithm_stands_on_the_spatial_layer():
    graph = imports(modules())
    kernel = [f"rnea.kernel.{a}" for a in ALGORITHMS]
    assert [m for m in kernel if "rnea.kernel.spatial" not in graph[m]] == []
    below = {m for m in graph["rnea.kernel.spatial"] if layer(m) == LAYERS.index("kernel")}
    assert below <= {"rnea.kernel"}, "the spatial layer imports no other kernel module"


def test_every_module_is_in_a_layer_or_the_base():
    assert [m for m in modules() if m != "rnea" and m not in BASE and layer(m) is None] == []


# Targets of the Sphinx roles, and what they resolve to.

ROLE = re.compile(r":(mod|func|class|data|attr|meth|exc|obj):`~?\.?([A-Za-z_][\w.]*)(?:\(\))?`")


def defined_names(path: Path) -> set:
    """Every name a module defines at any depth (functions, classes, their members and
    attributes, assigned names): the targets a docstring may name without its module."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
    return names


def has_member(obj, name: str) -> bool:
    if hasattr(obj, name):
        return True
    if isinstance(obj, type):  # dataclass fields and annotated attributes without defaults
        return any(name in getattr(k, "__annotations__", {}) for k in obj.__mro__)
    return False


def lookup(dotted: str) -> bool:
    """Whether ``a.b.c`` names a module or an attribute reached from one."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for j, name in enumerate(parts[i:], start=i):
            if not has_member(obj, name):
                return False
            if j < len(parts) - 1:
                obj = getattr(obj, name)
        return True
    return False


#: Libraries a docstring may point to; their names are theirs to keep.
EXTERNAL = {"numpy", "scipy", "sympy", "pandas", "polars", "pyarrow", "click", "mujoco", "dask"}


def resolves(target: str, module: str, local: set, everywhere: set) -> bool:
    """A target resolves as written (``rnea.…``), from its module or its package (as
    Sphinx resolves it), or, bare, as a name its own module defines (a lazily imported
    one included) or one defined somewhere in rnea."""
    if target.split(".")[0] in EXTERNAL:
        return True
    candidates = [target] if target.startswith("rnea") else []
    candidates += [f"{module}.{target}", f"{module.rpartition('.')[0]}.{target}"]
    candidates += [f"rnea.{target}"]
    if any(lookup(c) for c in candidates):
        return True
    head = target.split(".")[0]
    return "." not in target and (head in local or head in everywhere)


def test_docstring_targets_resolve():
    mods = modules()
    defined = {m: defined_names(p) for m, p in mods.items()}
    everywhere = set().union(*defined.values())
    wrong = []
    for m, p in sorted(mods.items()):
        for line_no, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            for role, target in ROLE.findall(line):
                if not resolves(target, m, defined[m], everywhere):
                    wrong.append(f"{p.relative_to(ROOT)}:{line_no}: :{role}:`{target}`")
    assert wrong == []


def test_a_stale_target_is_seen():
    assert not resolves("rnea.core.isa", "rnea.kernel.dynamics", set(), set())
    assert not resolves("rnea.lie.exp_twist_coefficients", "rnea.explain.symbolic", set(), set())
    assert resolves("rnea.model.lie.exp_twist_coefficients", "rnea.explain.symbolic", set(), set())
    assert resolves("Model.kernel_constants", "rnea.kernel.reference", set(), set())


# Paths named in the sources and the docs.

SOURCE_PATH = re.compile(
    r"(?<![\w/.])((?:src|tests|benchmarks)/[\w./*{}-]*[\w*}/]|examples/[\w*{}-]+\.\w+)"
)
#: Paths in backquotes in the docs, relative to src/rnea (``kernel/reference.py``).
PACKAGE_PATH = re.compile(r"`((?:model|kernel|io|jobs|explain|cli)/[\w./*-]*)`")


def named_paths() -> list:
    """(file, line number, path relative to the repository) for every path named."""
    texts = [p for p in (SRC / "rnea").rglob("*") if p.suffix in {".py", ".pyi", ".cpp", ".hpp"}]
    texts = [p for p in texts if "third_party" not in p.parts]
    found = []
    for p in [*texts, *DOCS, ROOT / "CMakeLists.txt"]:
        for line_no, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            found += [(p, line_no, m) for m in SOURCE_PATH.findall(line)]
            if p in DOCS:
                found += [(p, line_no, f"src/rnea/{m}") for m in PACKAGE_PATH.findall(line)]
    return found


def exists(path: str) -> bool:
    # Placeholders stand for any name: build/{wheel_tag}, cli/NAME.py.
    path = re.sub(r"\{[^}]*\}|(?<![a-z])[A-Z]{3,}(?![a-z])", "*", path)
    if path.startswith("build/"):
        return True
    return any(ROOT.glob(path)) if "*" in path else (ROOT / path).exists()


def test_named_source_paths_exist():
    paths = named_paths()
    assert len(paths) > 20
    wrong = [f"{p.relative_to(ROOT)}:{n}: {path}" for p, n, path in paths if not exists(path)]
    assert wrong == []


# docs/internals.md: every module, and the house drawn from the imports.


def listed_modules(text: str) -> set:
    """The paths of the layout listing in docs/internals.md (the ``src/rnea/`` block):
    folders by their indentation, files by their name."""
    block = text.split("```text\nsrc/rnea/\n", 1)[1].split("```", 1)[0]
    folders: list = []
    listed = set()
    for line in block.splitlines():
        name = line.strip().split(" ", 1)[0]
        depth = (len(line) - len(line.lstrip())) // 2 - 1
        if not name or depth < 0:
            continue
        del folders[depth:]
        if name.endswith("/"):
            folders.append(name.rstrip("/"))
        else:
            listed.add("/".join([*folders, name]))
    return listed


def test_internals_lists_every_module():
    listed = listed_modules(INTERNALS.read_text(encoding="utf-8"))
    files = {str(p.relative_to(SRC / "rnea")) for p in modules().values()}
    files -= {f for f in files if f.endswith("__init__.py") and f != "__init__.py"}
    assert sorted(files - listed) == [], "modules missing from docs/internals.md's layout"
    gone = {f for f in listed if f.endswith(".py") and f not in files}
    assert sorted(gone) == [], "docs/internals.md lists modules that do not exist"


def house(width: int = 88) -> str:
    """The layers from the imports, top to bottom, and inside the kernel each module
    above the kernel modules it imports (lowest last), with what it imports."""
    graph = imports(modules())
    short = {m: m.split(".", 2)[-1] for m in graph}
    kernel = {m for m in graph if layer(m) == 1 and m != "rnea.kernel"}
    height: dict = {}

    def rank(m):
        if m not in height:
            height[m] = 0  # a cycle (test_no_import_cycles names it) stops here
            height[m] = 1 + max((rank(t) for t in graph[m] & kernel), default=-1)
        return height[m]

    lines = []
    for i in reversed(range(len(LAYERS))):
        names = sorted(short[m] for m in graph if layer(m) == i and m != f"rnea.{LAYERS[i]}")
        if i == 1:
            label = "kernel"
            for m in sorted(kernel, key=lambda m: (-rank(m), short[m])):
                below = " ".join(sorted(short[t] for t in graph[m] & kernel))
                lines.append(f"{label:8} {short[m]:12} {'-> ' + below if below else ''}".rstrip())
                label = ""
            continue
        row, label = [], LAYERS[i]
        for name in names:
            if row and len(" ".join([f"{label:8}", *row, name])) > width:
                lines.append(" ".join([f"{label:8}", *row]))
                row, label = [], ""
            row.append(name)
        lines.append(" ".join([f"{label:8}", *row]))
    lines.append(" ".join([f"{'base':8}", *(b.split(".", 1)[1] for b in BASE)]))
    return "\n".join(lines)


def test_internals_draws_the_current_house():
    text = INTERNALS.read_text(encoding="utf-8")
    drawn = text.split(HOUSE_MARK, 1)[1].split("```text\n", 1)[1].split("\n```", 1)[0]
    assert drawn == house(), "the house changed: python tests/test_layout.py > docs/internals.md"


if __name__ == "__main__":
    sys.exit(print(house()))
