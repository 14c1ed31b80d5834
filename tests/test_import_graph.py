"""No import circle in the package, counting every import of a tribodem module.

``tests/engine/test_engine_imports.py`` checks the graph of what runs at import time; this
one is stricter: an ``import`` or ``from ... import`` anywhere in a module (at module level,
inside a function or a class, under ``if TYPE_CHECKING:``) is an edge, ``from . import x``
resolved against the module's package. A circle hidden inside a function is still two
modules that each need the other: the shared part belongs to one owner (or to a small
module of its own), and the rest import it.

Importing ``tribodem.x.y`` runs ``tribodem/x/__init__.py`` first, so the edge also goes to
every package of the target that does not contain the importing module itself (a package
``__init__`` that re-exports its own submodules is no circle). Nothing is imported: the
source is parsed with :mod:`ast`.
"""

from __future__ import annotations

import ast
import itertools
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "tribodem"


def module_name(path: Path) -> str:
    """``src/tribodem/x/y.py`` -> ``tribodem.x.y``; ``x/__init__.py`` -> ``tribodem.x``."""
    parts = ["tribodem", *path.relative_to(SRC).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_modules() -> dict[str, Path]:
    """Every module of the package (folders without ``__init__.py`` are data, left out)."""
    found = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC)
        if all(
            (SRC / Path(*rel.parts[:i]) / "__init__.py").is_file() for i in range(len(rel.parts))
        ):
            found[module_name(path)] = path
    return found


def imported_names(tree: ast.Module, package: str) -> list[tuple[int, str]]:
    """``(line, dotted name)`` of every import anywhere in ``tree``; a relative import is
    resolved against ``package``, and ``from a import b`` yields both ``a`` and ``a.b``
    (``b`` may be a submodule)."""
    names: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                up = parts[: len(parts) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            names.append((node.lineno, base))
            names += [(node.lineno, f"{base}.{a.name}") for a in node.names if a.name != "*"]
    return names


def full_import_graph() -> dict[str, dict[str, int]]:
    """Module -> {package module it imports anywhere: the first line that does}."""
    mods = package_modules()
    graph: dict[str, dict[str, int]] = {}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges: dict[str, int] = {}
        for line, target in imported_names(ast.parse(path.read_text()), package):
            parts = target.split(".")
            for i in range(1, len(parts) + 1):  # the packages of the target run first
                prefix = ".".join(parts[:i])
                if prefix in mods and prefix != name and not name.startswith(prefix + "."):
                    edges[prefix] = min(line, edges.get(prefix, line))
        graph[name] = edges
    return graph


def find_cycle(graph: dict[str, dict[str, int]]) -> list[str]:
    """One circle ``[a, b, ..., a]`` of ``graph`` (depth first, sorted order), or ``[]``."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(v: str) -> list[str]:
        state[v] = 1
        path.append(v)
        for w in sorted(graph.get(v, {})):
            if state.get(w) == 1:
                return [*path[path.index(w) :], w]
            if w not in state and (found := visit(w)):
                return found
        path.pop()
        state[v] = 2
        return []

    for v in sorted(graph):
        if v not in state and (found := visit(v)):
            return found
    return []


def describe(cycle: list[str], graph: dict[str, dict[str, int]]) -> str:
    """``a:12 -> b:40 -> a``: each module with the line of its import of the next one."""
    steps = [f"{a}:{graph[a][b]}" for a, b in itertools.pairwise(cycle)]
    return " -> ".join([*steps, cycle[-1]])


def test_the_cycle_finder_finds_a_circle():
    graph = {"a": {"b": 1}, "b": {"c": 2}, "c": {"a": 3}, "d": {"a": 4}}
    assert find_cycle(graph) == ["a", "b", "c", "a"]
    assert describe(["a", "b", "c", "a"], graph) == "a:1 -> b:2 -> c:3 -> a"
    assert find_cycle({"a": {"b": 1}, "b": {}, "c": {"b": 1}}) == []


def test_imports_inside_functions_and_relative_imports_are_edges():
    source = (
        "from . import render\n"
        "from .. import run_layout\n"
        "def f():\n"
        "    from tribodem.engine import liggghts\n"
        "    import tribodem.case\n"
    )
    names = {n for _, n in imported_names(ast.parse(source), "tribodem.deck")}
    assert {
        "tribodem.deck.render",
        "tribodem.run_layout",
        "tribodem.engine.liggghts",
        "tribodem.case",
    } <= names


def test_no_import_circle_in_the_package_counting_imports_inside_functions():
    graph = full_import_graph()
    assert {"tribodem.deck.render", "tribodem.engine.liggghts", "tribodem.cli"} <= set(graph)
    cycle = find_cycle(graph)
    assert not cycle, "import circle: " + describe(cycle, graph)
