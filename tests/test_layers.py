"""The import graph of the package has no circles and keeps the layer order of docs/layout.md (issue 17, item 4).

The graph is read from the sources (``ast``), not from ``sys.modules``: every ``import`` and
``from ... import`` of a module is an edge, at module level or inside a function (a lazy
import), relative ones resolved. ``from a import b`` names the module ``a.b`` where that is a
module, else ``a``; modules outside the package are left out, and so is the implicit import of
a module's parent packages (every module runs ``fsmm_gym/__init__.py`` first: that is Python's,
not the module's, dependency).

Imports under ``if TYPE_CHECKING:`` never run. They count for the layer order (a type may be
named from the same layer or one below, never from above) but not for circles: the
controller protocol names the law it returns and the observation layout its rig carries,
typing-only references inside one layer, while the law and the layout import the protocol.
Because the layer check includes them, a circle of typing imports can never leave one layer.
"""

from __future__ import annotations

import ast
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# The layers, lowest first: a module may import modules of its own layer and of those below it.
# ``name.*`` is the package ``name`` and every module under it, a plain name that one module;
# the longest entry that fits a module places it. Keep docs/layout.md saying the same.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundation", ("fsmm_gym.errors", "fsmm_gym.config", "fsmm_gym.configs.*", "fsmm_gym.io", "fsmm_gym.platform_info",
                    "fsmm_gym.identity", "fsmm_gym.preflight", "fsmm_gym.moved", "fsmm_gym.checks")),
    ("sim", ("fsmm_gym.sim.*",)),
    ("analysis", ("fsmm_gym.analysis.*",)),
    ("control", ("fsmm_gym.control.*",)),
    ("tasks", ("fsmm_gym.tasks.*",)),
    ("batch", ("fsmm_gym.batch.*",)),
    ("envs", ("fsmm_gym.envs.*", "fsmm_gym.video")),
    ("baselines", ("fsmm_gym.baselines.*",)),
    ("validation", ("fsmm_gym.validation.*",)),
    ("evaluation", ("fsmm_gym.evaluation.*",)),
    ("agents", ("fsmm_gym.agents.*",)),
    ("app", ("fsmm_gym", "fsmm_gym.cli", "fsmm_gym.demo")),
)

@dataclass(frozen=True)
class Import:
    """One import statement's edge: ``importer`` imports ``target`` at ``line``."""

    importer: str
    target: str
    line: int
    typing_only: bool  # under ``if TYPE_CHECKING:``

    def __str__(self) -> str:
        return f"{self.importer} -> {self.target} (line {self.line}{', TYPE_CHECKING' if self.typing_only else ''})"


def package_dirs(pyproject: Path) -> dict[str, Path]:
    """The installed package name of each source folder (``[tool.setuptools] package-dir``)."""
    table = tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["package-dir"]
    return {name: pyproject.parent / folder for name, folder in table.items()}


def module_files(packages: dict[str, Path]) -> dict[str, Path]:
    """Every module of ``packages`` by its dotted name (a package by its name: its ``__init__.py``)."""
    modules = {}
    for package, folder in packages.items():
        for path in folder.rglob("*.py"):
            parts = path.relative_to(folder).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            modules[".".join((package, *parts))] = path
    return modules


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _statements(body: Iterable[ast.AST], typing_only: bool = False) -> Iterable[tuple[ast.AST, bool]]:
    """Every node under ``body``, each with whether it sits under ``if TYPE_CHECKING:``."""
    for node in body:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            yield from _statements(node.body, True)
            yield from _statements(node.orelse, typing_only)
            continue
        yield node, typing_only
        yield from _statements(ast.iter_child_nodes(node), typing_only)


def _known(name: str, modules: dict[str, Path]) -> str | None:
    """``name``, or the nearest package above it, that is one of ``modules``."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def imports_of(module: str, modules: dict[str, Path]) -> list[Import]:
    """The edges from ``module`` to other modules of ``modules``, at any depth of its source."""
    path = modules[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    edges = []
    for node, typing_only in _statements(ast.parse(path.read_text(), str(path)).body):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.rsplit(".", node.level - 1)[0]  # level 1: this package, 2: its parent...
                base = f"{anchor}.{base}" if base else anchor
            names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base for alias in node.names]
        else:
            continue
        for name in names:
            target = _known(name, modules)
            if target is not None and target != module:
                edges.append(Import(module, target, node.lineno, typing_only))
    return edges


def import_graph(packages: dict[str, Path]) -> tuple[dict[str, Path], list[Import]]:
    """The modules of ``packages`` and every import edge between them."""
    modules = module_files(packages)
    return modules, [edge for module in sorted(modules) for edge in imports_of(module, modules)]


def circles(edges: Iterable[tuple[str, str]]) -> list[list[str]]:
    """One circle ``[a, b, ..., a]`` per strongly connected component of more than one module (Tarjan)."""
    graph: dict[str, list[str]] = {}
    for a, b in edges:
        graph.setdefault(a, []).append(b)
        graph.setdefault(b, [])
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    components: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while (w := stack.pop()) != v:
                component.add(w)
            components.append(component | {v})

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_circle_in(graph, c) for c in components if len(c) > 1]


def _circle_in(graph: dict[str, list[str]], component: set[str]) -> list[str]:
    """A shortest circle through the first module of ``component`` (breadth first inside it)."""
    start = min(component)
    came_from: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in graph[v]:
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(came_from[path[-1]])
                    return [*reversed(path), start]
                if w in component and w not in came_from:
                    came_from[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{sorted(component)} is no strongly connected component")


def layer_of(module: str, layers: tuple[tuple[str, tuple[str, ...]], ...]) -> int | None:
    """The index of the layer whose longest fitting entry names ``module`` (None: no layer does)."""
    best: tuple[int, int] | None = None
    for i, (_, entries) in enumerate(layers):
        for entry in entries:
            package = entry.removesuffix(".*")
            fits = module == package or (entry.endswith(".*") and module.startswith(package + "."))
            if fits and (best is None or len(entry) > best[0]):
                best = (len(entry), i)
    return None if best is None else best[1]


def upward_imports(edges: Iterable[Import], layers: tuple[tuple[str, tuple[str, ...]], ...]) -> list[Import]:
    """The edges whose target sits in a higher layer than the importer (typing-only ones included)."""
    return [e for e in edges if layer_of(e.target, layers) > layer_of(e.importer, layers)]


def runtime_circles(edges: Iterable[Import]) -> list[list[str]]:
    """The circles of the imports that run (not ``TYPE_CHECKING``)."""
    return circles({(e.importer, e.target) for e in edges if not e.typing_only})


MODULES, EDGES = import_graph(package_dirs(ROOT / "pyproject.toml"))


def test_the_graph_covers_the_installed_packages_and_their_lazy_imports():
    assert {"fsmm_gym", "fsmm_gym.baselines.base", "fsmm_gym.agents.envs", "fsmm_gym.evaluation.runner"} <= set(MODULES)
    found = {(e.importer, e.target, e.typing_only) for e in EDGES}
    assert ("fsmm_gym.evaluation.runner", "fsmm_gym.evaluation.ray_backend", False) in found  # inside evaluate()
    assert ("fsmm_gym.agents.envs", "fsmm_gym.agents.vec", False) in found  # relative, inside make_vec_env()
    assert ("fsmm_gym.control.controller", "fsmm_gym.control.law", True) in found  # under TYPE_CHECKING
    assert ("fsmm_gym", "fsmm_gym.baselines", False) in found  # the names resolver, inside a function


def test_no_import_circles_lazy_imports_included():
    found = runtime_circles(EDGES)
    assert not found, "import circles:\n" + "\n".join(" -> ".join(c) for c in found)


def test_every_module_has_a_layer():
    assert not [m for m in MODULES if layer_of(m, LAYERS) is None], "place these modules in LAYERS"


def test_no_module_imports_a_higher_layer():
    found = upward_imports(EDGES, LAYERS)
    names = [name for name, _ in LAYERS]
    assert not found, "upward imports:\n" + "\n".join(
        f"{e} ({names[layer_of(e.importer, LAYERS)]} imports {names[layer_of(e.target, LAYERS)]})" for e in found)


def test_evaluation_never_imports_agents():
    assert not [str(e) for e in EDGES if e.importer.startswith("fsmm_gym.evaluation")
                and e.target.startswith("fsmm_gym.agents")]


def test_the_layout_page_lists_the_enforced_layers_in_order():
    page = (ROOT / "docs" / "layout.md").read_text()
    positions = [page.find(f"**{name}**") for name, _ in LAYERS]
    assert -1 not in positions and positions == sorted(positions), dict(zip([n for n, _ in LAYERS], positions))
    for _, entries in LAYERS:
        for entry in entries:
            shown = entry.removeprefix("fsmm_gym.").removesuffix(".*") + ("/" if entry.endswith(".*") else "")
            assert f"`{shown if entry != 'fsmm_gym' else 'fsmm_gym/__init__.py'}`" in page, entry


# ---------------------------------------------------------------- the checker on a made-up package


def _fake_package(tmp_path: Path) -> dict[str, Path]:
    files = {
        "__init__.py": "",
        "low.py": "import os\n\ndef helper():\n    from pkg import high  # lazy and upward\n    return high\n",
        "high.py": "from . import low\nfrom .sub import leaf\n",
        "sub/__init__.py": "",
        "sub/leaf.py": "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n    from ..high import X\n"
                       "else:\n    from .. import low\n",
        "ring_a.py": "from pkg.ring_b import thing\n",
        "ring_b.py": "def thing():\n    from .ring_c import other\n",
        "ring_c.py": "import pkg.ring_a\n",
    }
    for name, text in files.items():
        (tmp_path / "pkg" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "pkg" / name).write_text(text)
    return {"pkg": tmp_path / "pkg"}


def test_the_checker_resolves_relative_lazy_and_typing_imports(tmp_path):
    modules, edges = import_graph(_fake_package(tmp_path))
    assert set(modules) == {"pkg", "pkg.low", "pkg.high", "pkg.sub", "pkg.sub.leaf", "pkg.ring_a", "pkg.ring_b",
                            "pkg.ring_c"}
    assert {(e.importer, e.target, e.typing_only) for e in edges} == {
        ("pkg.low", "pkg.high", False), ("pkg.high", "pkg.low", False), ("pkg.high", "pkg.sub.leaf", False),
        ("pkg.sub.leaf", "pkg.high", True), ("pkg.sub.leaf", "pkg.low", False),
        ("pkg.ring_a", "pkg.ring_b", False), ("pkg.ring_b", "pkg.ring_c", False), ("pkg.ring_c", "pkg.ring_a", False)}


def test_the_checker_reports_each_circle_with_its_path(tmp_path):
    _, edges = import_graph(_fake_package(tmp_path))
    found = sorted(runtime_circles(edges))
    assert found == [["pkg.high", "pkg.low", "pkg.high"], ["pkg.ring_a", "pkg.ring_b", "pkg.ring_c", "pkg.ring_a"]]
    # the typing-only edge leaf -> high makes no circle of its own (it is not in the list above)


def test_the_checker_reports_upward_imports_lazy_and_typing_ones_included(tmp_path):
    _, edges = import_graph(_fake_package(tmp_path))
    layers = (("bottom", ("pkg.low",)), ("middle", ("pkg.sub.*",)), ("top", ("pkg.*",)))
    assert [layer_of(m, layers) for m in ("pkg.low", "pkg.sub", "pkg.sub.leaf", "pkg.high", "pkg")] == [0, 1, 1, 2, 2]
    assert layer_of("other", layers) is None
    assert sorted(map(str, upward_imports(edges, layers))) == [
        "pkg.low -> pkg.high (line 4)", "pkg.sub.leaf -> pkg.high (line 4, TYPE_CHECKING)"]
