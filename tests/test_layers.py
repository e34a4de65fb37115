"""The layer order of :mod:`litholab`, stated once and enforced on every import.

The package is cut into layers; a module may import modules of its own layer or
of a lower one, never of a higher one, and no two modules (or two packages of
the table) may import each other, directly or round a longer loop. The table
:data:`LAYERS` below is the one statement of that order (the layer tables of
the README's "Layout" and of ``docs/architecture.md`` describe it, and a test
checks that they agree); every module of ``litholab/`` must fall in an entry of it.

The check reads the source with :mod:`ast` and imports nothing: every
``import`` and ``from ... import`` counts, at module level, inside functions and
under ``if TYPE_CHECKING:`` alike, relative imports resolved against the
importing module. Loading a family's modules by name with
:func:`importlib.import_module` (the registry's plugin loading) is not a static
import and is not checked.

Run this file as a script to print the table and the edges between packages.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1] / "litholab"

LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    # L0: the package root's constants and helpers that depend on nothing of litholab
    ("foundations", ("litholab", "litholab.validation", "litholab.registry", "litholab.parallel",
                     "litholab.persist")),
    # L1: the staggered grid with its operators, time-stepping weights and integrators
    ("grid", ("litholab.grid", "litholab.theta", "litholab.integrators")),
    # L2: what lives on the grid: markers, material properties, linear algebra, cooling ages
    ("markers", ("litholab.markers", "litholab.materials", "litholab.linalg", "litholab.thermochron")),
    # L3: the processes, each returning increments of the state
    ("processes", ("litholab.eulerian", "litholab.stokes", "litholab.thermal", "litholab.surface",
                   "litholab.column")),
    # L4: the 2D model that applies the processes' increments
    ("model", ("litholab.model",)),
    # L5: the Landlab components
    ("components", ("litholab.components",)),
    # L6: Datasets, NetCDF output and restart files
    ("io", ("litholab.io",)),
    # L7: the scene schema, kinds and runners
    ("scenes", ("litholab.scenes",)),
    # L8: what drives scenes and the cores from outside: sweeps, verification, benchmarks, the command line
    ("drivers", ("litholab.sweep", "litholab.verify", "litholab.bench", "litholab.cli")),
)
"""The layers from the bottom up: ``(name, entries)``; an entry is a module or package, matched by its dotted
name or as a prefix of its submodules (the longest entry wins; ``litholab`` itself matches only the root
``__init__``)."""

@dataclass(frozen=True)
class Edge:
    """One static import: ``importer`` (module) imports ``imported`` (module) at ``path:line``."""

    importer: str
    imported: str
    path: str
    line: int


def discover(root: Path) -> dict[str, Path]:
    """Map every module's dotted name to its file, for the package directory ``root``."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join(parts)] = path
    return modules


def _resolve(name: str, known: dict[str, Path]) -> str | None:
    """The longest known module that ``name`` names or lies in, or None outside the package."""
    while name:
        if name in known:
            return name
        name = name.rpartition(".")[0]
    return None


def imports(modules: dict[str, Path]) -> list[Edge]:
    """Every static import from one module of ``modules`` (from :func:`discover`) to another, self-imports left out."""
    top = {name.split(".")[0] for name in modules}
    base_dir = modules[min(modules, key=len)].parents[1]
    edges = []
    for module, path in modules.items():
        is_package = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = module.split(".")
                    drop = node.level - 1 if is_package else node.level
                    base = base[:len(base) - drop] if drop else base
                    stem = ".".join(base + ([node.module] if node.module else []))
                else:
                    stem = node.module
                # "from package import name" imports the submodule when there is one, else the package
                targets = [f"{stem}.{alias.name}" if f"{stem}.{alias.name}" in modules else stem
                           for alias in node.names]
            for target in targets:
                if target.split(".")[0] not in top:
                    continue
                imported = _resolve(target, modules)
                if imported is not None and imported != module:
                    edges.append(Edge(module, imported, path.relative_to(base_dir).as_posix(), node.lineno))
    return edges


@cache
def scan(root: Path) -> tuple[dict[str, Path], tuple[Edge, ...]]:
    """The modules of the package at ``root`` and their imports, read once per session."""
    modules = discover(root)
    return modules, tuple(imports(modules))


def layer_of(module: str, layers=LAYERS) -> tuple[int, str] | None:
    """``(layer index, entry)`` of ``module``: the longest entry that names it or contains it; None if none does."""
    best = None
    for index, (_, entries) in enumerate(layers):
        for entry in entries:
            root = entry.count(".") == 0
            if module == entry or (not root and module.startswith(entry + ".")):
                if best is None or len(entry) > len(best[1]):
                    best = (index, entry)
    return best


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One loop through each strongly connected component of more than one node (Tarjan's algorithm)."""
    index, low, stack, on_stack, components = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(set(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    loops = []
    for component in components:
        # the shortest loop from the component's first member back to it, by breadth-first search
        start = min(component)
        previous, frontier = {start: None}, [start]
        closing = None
        while frontier and closing is None:
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & component):
                    if w == start:
                        closing = v
                        break
                    if w not in previous:
                        previous[w] = v
                        nxt.append(w)
                if closing is not None:
                    break
            frontier = nxt
        loop = [closing]
        while loop[-1] != start:
            loop.append(previous[loop[-1]])
        loops.append([start, *reversed(loop[:-1]), start] if len(loop) > 1 else [start, closing, start])
    return loops


def check(root: Path = PACKAGE_ROOT, layers=LAYERS, extra: tuple[Edge, ...] = ()) -> list[str]:
    """Every breach of the layer order in the package at ``root``, one message each (empty when it holds).

    Parameters
    ----------
    root : Path
        The package directory.
    layers : tuple
        The layer table, as :data:`LAYERS`.
    extra : tuple of Edge
        Imports added to those found in the source (to show the check failing).
    """
    modules, found = scan(root)
    edges = [*found, *extra]
    problems = []
    for module in modules:
        if layer_of(module, layers) is None:
            problems.append(f"{module} ({modules[module].relative_to(root.parent)}) is in no layer")
    for _, entries in layers:
        for entry in entries:
            if not any(layer_of(m, layers) == (layer_of(entry, layers)[0], entry) for m in modules):
                problems.append(f"layer entry {entry} names no module")
    module_graph: dict[str, set[str]] = {m: set() for m in modules}
    entry_graph: dict[str, set[str]] = {}
    for e in edges:
        module_graph[e.importer].add(e.imported)
        a, b = layer_of(e.importer, layers), layer_of(e.imported, layers)
        if a is None or b is None:
            continue
        if b[0] > a[0]:
            problems.append(f"{e.path}:{e.line}: {e.importer} (L{a[0]} {layers[a[0]][0]}) imports "
                            f"{e.imported} (L{b[0]} {layers[b[0]][0]}), a higher layer")
        if a[1] != b[1]:
            entry_graph.setdefault(a[1], set()).add(b[1])
            entry_graph.setdefault(b[1], set())
    for loop in _cycles(module_graph):
        problems.append("import cycle between modules: " + " -> ".join(loop))
    for loop in _cycles(entry_graph):
        problems.append("import cycle between packages: " + " -> ".join(loop))
    return problems


def test_layers_hold():
    """Every module is in a layer, no import goes up, and no import loops."""
    problems = check()
    assert not problems, "the layer order is broken:\n" + "\n".join(problems)


def test_check_fails_on_an_upward_import():
    """One injected import from the grid up to the model breaks the order (and makes a loop)."""
    upward = Edge("litholab.grid", "litholab.model", "litholab/grid/__init__.py", 1)
    problems = check(extra=(upward,))
    assert any("litholab.grid (L1 grid) imports litholab.model (L4 model), a higher layer" in p for p in problems)
    assert any(p.startswith("import cycle between modules:") and "litholab.grid" in p for p in problems)


@pytest.mark.parametrize("document, row", [("README.md", r"^\| L(\d+) \|(.*)\|$"),
                                           ("docs/architecture.md", r"^\| (\d+) \| ([^|]*)\|")])
def test_the_documents_describe_the_table(document, row):
    """The layer tables of the README and the architecture page name every entry of :data:`LAYERS` in its layer."""
    rows = re.findall(row, (PACKAGE_ROOT.parent / document).read_text(encoding="utf-8"), flags=re.MULTILINE)
    assert sorted(int(i) for i, _ in rows) == list(range(len(LAYERS)))
    for i, text in rows:
        named = {n if n == "litholab" else f"litholab.{n}" for n in re.findall(r"`([\w.]+)`", text)}
        assert set(LAYERS[int(i)][1]) <= named, f"{document} layer {i} leaves out {set(LAYERS[int(i)][1]) - named}"
        assert all((layer_of(n) or (None,))[0] == int(i) for n in named), f"{document} layer {i} names {named}"


def _write(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root / "pkg"


SYNTHETIC_LAYERS = (("low", ("pkg", "pkg.low")), ("high", ("pkg.high",)))


def test_check_on_a_synthetic_package(tmp_path):
    """A clean package passes; a function-level upward import, a loop and a module outside the table fail."""
    clean = _write(tmp_path / "clean", {
        "pkg/__init__.py": "",
        "pkg/low.py": "X = 1\n",
        "pkg/high/__init__.py": "from ..low import X\n",
        "pkg/high/a.py": "from . import b\nfrom pkg.low import X\n",
        "pkg/high/b.py": "import pkg.low\n",
    })
    assert check(clean, SYNTHETIC_LAYERS) == []
    broken = _write(tmp_path / "broken", {
        "pkg/__init__.py": "",
        "pkg/low.py": "def f():\n    from pkg.high import a\n    return a\n",
        "pkg/high/__init__.py": "",
        "pkg/high/a.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .b import Y\n",
        "pkg/high/b.py": "from .a import TYPE_CHECKING\n",
        "pkg/stray.py": "",
    })
    problems = check(broken, SYNTHETIC_LAYERS)
    assert "pkg/low.py:2: pkg.low (L0 low) imports pkg.high.a (L1 high), a higher layer" in problems
    assert "import cycle between modules: pkg.high.a -> pkg.high.b -> pkg.high.a" in problems
    assert "pkg.stray (pkg/stray.py) is in no layer" in problems


if __name__ == "__main__":
    for i, (name, entries) in enumerate(LAYERS):
        print(f"L{i} {name}: {', '.join(entries)}")
    seen = set()
    for e in scan(PACKAGE_ROOT)[1]:
        a, b = layer_of(e.importer), layer_of(e.imported)
        if a and b and a[1] != b[1] and (a[1], b[1]) not in seen:
            seen.add((a[1], b[1]))
            print(f"  {a[1]} (L{a[0]}) -> {b[1]} (L{b[0]})  e.g. {e.path}:{e.line}")
    print("\n".join(check()) or "the layer order holds")
