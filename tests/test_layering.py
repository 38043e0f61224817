"""The layer table of DESIGN.md §1: a module imports only from its own layer or the layers above it;
no import cycle; the edge-only libraries only in the edges.

"Above" in the table means lower layer numbers (base = 0). The checks read every module's imports
with ``ast`` (nothing is imported) and count as an import:

- upward import: any ``import``/``from ... import`` of a layline module, at module level or inside a
  function, that reaches into a higher-numbered layer;
- edge-only library: any import, at module level or inside a function, of matplotlib, Pillow, the web
  server libraries (starlette, uvicorn, aiohttp, websockets, fastapi) or playwright in a module below
  the edges (layer 5: io/, viz/, play/, cli.py);
- import cycle: an edge A -> B for each import in A of module B (``from P import n`` is an edge to the
  submodule P.n when there is one, else to P; a package is its ``__init__``). Imports under
  ``if TYPE_CHECKING:`` never run and are no edges. A cycle over the imports that run when a module is
  imported (module level, including class bodies, ``if`` and ``try`` blocks) is the hard error: Python
  may fail on it with a half-initialised module. A cycle that closes only through an import inside a
  function body (deferred until called) is also a cycle of the design (issue 15: "no import cycle
  anywhere in src/") and fails too.

The same detector functions are run on small fake packages written to tmp_path, to show that they
catch a deliberate cycle, a deliberate upward import and a deliberate matplotlib import.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import NamedTuple

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "layline"

# DESIGN.md §1, the layer of each module (path relative to src/layline, without .py).
LAYERS = {
    "units": 0,
    "errors": 0,
    "inputs": 0,
    "events": 0,
    "files": 0,
    "frames": 0,
    "yacht": 1,
    "integrate": 1,
    "wind": 1,
    "course": 1,
    "laylines": 1,
    "interaction": 1,
    "crew": 2,
    "kernel": 3,
    "race": 3,
    "precompile": 3,
    "vpp": 3,
    "scenario": 4,
    "targets": 4,
    "results": 4,
    "decision": 4,
    "experiment": 4,
    "fit": 4,
    "debrief": 4,
    "io": 5,
    "viz": 5,
    "cli": 5,
    "cli_guards": 5,
    "cli_polars": 5,
    "cli_play": 5,
    "play": 5,
    "cli_race": 5,
    "cli_results": 5,
    "__main__": 5,
    "__init__": 0,
}
EDGES = 5  # io/, viz/, play/, cli.py
EDGE_ONLY = ("matplotlib", "mpl_toolkits", "PIL", "starlette", "uvicorn", "aiohttp", "websockets", "fastapi",
             "playwright")

# --- the detectors (pure functions of a package directory) ----------------------------------------


class Import(NamedTuple):
    target: str  # dotted name of a module or package inside the scanned package
    line: int
    deferred: bool  # inside a function body: runs when the function is called, not at import


def package_modules(root: Path, name: str) -> dict[str, Path]:
    """Every module of the package at ``root`` (imported as ``name``) by dotted name; a package is its __init__."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join((name, *parts))] = path
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _import_nodes(tree: ast.AST):
    """(node, deferred) for every Import/ImportFrom that can run: not under ``if TYPE_CHECKING:``."""

    def walk(node, deferred):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child.test):
                for sub in child.orelse:
                    yield from walk_one(sub, deferred)
                continue
            yield from walk_one(child, deferred)

    def walk_one(node, deferred):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node, deferred
        yield from walk(node, deferred or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    yield from walk(tree, False)


def _known_prefix(dotted: str, known) -> str | None:
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        cand = ".".join(parts[:n])
        if cand in known:
            return cand
    return None


def imports_of(module: str, path: Path, known) -> list[Import]:
    """The imports in ``module`` (file ``path``) of modules in ``known`` (dotted names)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node, deferred in _import_nodes(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                target = _known_prefix(alias.name, known)
                if target:
                    out.append(Import(target, node.lineno, deferred))
            continue
        if node.level:
            base = package.split(".")
            base = base[: len(base) - (node.level - 1)]
            full = ".".join(base + (node.module.split(".") if node.module else []))
        else:
            full = node.module or ""
        for alias in node.names:
            target = f"{full}.{alias.name}" if f"{full}.{alias.name}" in known else _known_prefix(full, known)
            if target:
                out.append(Import(target, node.lineno, deferred))
    return out


def third_party_imports(path: Path) -> list[tuple[str, int]]:
    """(top-level name, line) of every absolute import in ``path`` that can run."""
    tree = ast.parse(path.read_text(), filename=str(path))
    out = []
    for node, _ in _import_nodes(tree):
        if isinstance(node, ast.Import):
            out += [(a.name.split(".")[0], node.lineno) for a in node.names]
        elif not node.level and node.module:
            out.append((node.module.split(".")[0], node.lineno))
    return out


def import_graph(root: Path, name: str, deferred: bool = True) -> dict[str, dict[str, int]]:
    """module -> {imported module: first line}; with ``deferred=False`` only the imports that run at import."""
    mods = package_modules(root, name)
    graph = {}
    for mod, path in mods.items():
        edges = {}
        for imp in imports_of(mod, path, mods):
            if imp.target != mod and (deferred or not imp.deferred):
                edges.setdefault(imp.target, imp.line)
        graph[mod] = edges
    return graph


def import_cycles(graph: dict[str, dict[str, int]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan), sorted."""
    index, low, on_stack, stack, comps = {}, {}, set(), [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(frozenset(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(comps, key=sorted)


def describe(cycle: frozenset[str], graph: dict[str, dict[str, int]]) -> str:
    """The edges inside one cycle, with their lines: 'a -> b (line 3)'."""
    return "; ".join(
        f"{a} -> {b} (line {graph[a][b]})" for a in sorted(cycle) for b in sorted(graph[a]) if b in cycle
    )


def layer_of(module: str, name: str, layers: dict[str, int]) -> int:
    """The layer of a dotted module name, from its first part under the package (KeyError if unknown)."""
    parts = module.split(".")[1:]
    return layers[parts[0] if parts else "__init__"]


def upward_imports(root: Path, name: str, layers: dict[str, int], module: str) -> list[str]:
    """Every import in ``module`` of a module in a higher-numbered layer, one line each."""
    mods = package_modules(root, name)
    own = layer_of(module, name, layers)
    bad = []
    for imp in imports_of(module, mods[module], mods):
        try:
            theirs = layer_of(imp.target, name, layers)
        except KeyError:
            continue
        if theirs > own:
            bad.append(f"line {imp.line}: imports {imp.target} (layer {theirs}) from layer {own}")
    return bad


def edge_library_imports(root: Path, name: str, layers: dict[str, int], module: str, edges: int = EDGES,
                         libraries=EDGE_ONLY) -> list[str]:
    """Every import of an edge-only library in ``module`` if it lies below the edges layer, one line each."""
    own = layer_of(module, name, layers)
    if own >= edges:
        return []
    path = package_modules(root, name)[module]
    return [f"line {line}: imports {lib} in layer {own}" for lib, line in third_party_imports(path) if lib in libraries]


# --- the real package ------------------------------------------------------------------------------

MODULES = package_modules(SRC, "layline")


def _rel(module: str) -> str:
    return str(MODULES[module].relative_to(SRC))


def modules():
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        yield path, rel.parts


def test_every_module_has_a_layer():
    unknown = [p for _, p in modules() if p[0] not in LAYERS and p != ("__init__",)]
    assert not unknown, f"modules outside the layer table of DESIGN.md §1: {unknown}"


def _module_name(parts: tuple[str, ...]) -> str:
    return ".".join(("layline", *(parts[:-1] if parts[-1] == "__init__" else parts)))


@pytest.mark.parametrize("path,parts", list(modules()), ids=lambda v: "/".join(v) if isinstance(v, tuple) else "")
def test_no_upward_import(path, parts):
    bad = upward_imports(SRC, "layline", LAYERS, _module_name(parts))
    assert not bad, f"{path.relative_to(SRC)}: " + "; ".join(bad)


@pytest.mark.parametrize("module", MODULES)
def test_no_edge_only_library_below_the_edges(module):
    bad = edge_library_imports(SRC, "layline", LAYERS, module)
    assert not bad, f"{_rel(module)}: " + "; ".join(bad)


def test_no_import_cycle_at_import_time():
    graph = import_graph(SRC, "layline", deferred=False)
    cycles = import_cycles(graph)
    assert not cycles, "import cycles over module-level imports: " + " | ".join(describe(c, graph) for c in cycles)


def test_no_import_cycle_anywhere():
    graph = import_graph(SRC, "layline")
    cycles = import_cycles(graph)
    assert not cycles, "import cycles (counting imports inside functions): " + " | ".join(
        describe(c, graph) for c in cycles
    )


def test_first_docstring_line_says_what_the_module_owns():
    missing = []
    for path, parts in modules():
        doc = ast.get_docstring(ast.parse(path.read_text()))
        if not doc or not doc.strip():
            missing.append("/".join(parts))
    assert not missing, f"modules without a docstring: {missing}"


# --- the detectors catch what they are for (fake packages in tmp_path) -----------------------------


def _fake_package(root: Path, files: dict[str, str]) -> Path:
    pkg = root / "fake"
    for rel, text in {"__init__.py": '"""A fake package."""\n', **files}.items():
        path = pkg / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return pkg


def test_the_cycle_detector_catches_a_deliberate_cycle(tmp_path):
    pkg = _fake_package(
        tmp_path,
        {
            # a three-module cycle at import time, through absolute, relative and package imports
            "ring/__init__.py": "from fake.ring import d\n",
            "ring/d.py": "from . import e\n",
            "ring/e.py": "from .f import g\n",
            "ring/f.py": "import fake.ring.d\n\ng = 1\n",
            # a cycle closed only by an import inside a function (deferred)
            "a.py": "from fake import b\n",
            "b.py": "def later():\n    from fake.a import x\n    return x\n",
            # no cycle: the back edge is for the type checker only
            "g.py": "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n    from fake import h\n",
            "h.py": "import fake.g\n",
            # no cycle: a chain into the ring
            "top.py": "from fake.ring.d import e\nimport fake.a\n",
        },
    )
    at_import = import_graph(pkg, "fake", deferred=False)
    assert import_cycles(at_import) == [frozenset({"fake.ring.d", "fake.ring.e", "fake.ring.f"})]
    assert describe(import_cycles(at_import)[0], at_import) == (
        "fake.ring.d -> fake.ring.e (line 1); fake.ring.e -> fake.ring.f (line 1); "
        "fake.ring.f -> fake.ring.d (line 1)"
    )
    everything = import_graph(pkg, "fake")
    assert import_cycles(everything) == [
        frozenset({"fake.a", "fake.b"}),
        frozenset({"fake.ring.d", "fake.ring.e", "fake.ring.f"}),
    ]
    assert everything["fake.b"] == {"fake.a": 2}
    assert everything["fake.g"] == {} and everything["fake.h"] == {"fake.g": 1}


def test_the_upward_and_edge_library_checks_catch_deliberate_imports(tmp_path):
    pkg = _fake_package(
        tmp_path,
        {
            "low.py": "import math\n\n\ndef f():\n    from fake.high import x\n    import matplotlib.pyplot as plt\n"
            "    return x, plt\n",
            "mid.py": "from fake import low\nfrom PIL import Image\n",
            "high.py": "from . import low, mid\nimport matplotlib\n\nx = 1\n",
        },
    )
    layers = {"__init__": 0, "low": 0, "mid": 1, "high": 2}
    assert upward_imports(pkg, "fake", layers, "fake.low") == ["line 5: imports fake.high (layer 2) from layer 0"]
    assert upward_imports(pkg, "fake", layers, "fake.mid") == []
    assert upward_imports(pkg, "fake", layers, "fake.high") == []
    assert edge_library_imports(pkg, "fake", layers, "fake.low", edges=2) == ["line 6: imports matplotlib in layer 0"]
    assert edge_library_imports(pkg, "fake", layers, "fake.mid", edges=2) == ["line 2: imports PIL in layer 1"]
    assert edge_library_imports(pkg, "fake", layers, "fake.high", edges=2) == []  # the edges may draw
