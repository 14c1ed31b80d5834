"""The package's module-level import graph, from the source (AST; nothing is imported).

An edge ``a -> b`` means that importing ``a`` imports ``b`` at once: an ``import`` or
``from ... import`` outside functions and outside ``if TYPE_CHECKING:``, plus the packages
of ``b`` that do not contain ``a`` (``tribodem.x.y`` runs ``tribodem/x/__init__.py``
first; a package of ``a`` itself is already being imported, so a package ``__init__`` that
re-exports its own submodules is no circle).
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src" / "tribodem"


def module_name(path: Path) -> str:
    """``src/tribodem/x/y.py`` -> ``tribodem.x.y``; ``x/__init__.py`` -> ``tribodem.x``."""
    parts = ["tribodem", *path.relative_to(SRC).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of the package (data folders without ``__init__.py`` are left out)."""
    found = {}
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC)
        if all(
            (SRC / Path(*rel.parts[:i]) / "__init__.py").is_file() for i in range(len(rel.parts))
        ):
            found[module_name(path)] = path
    return found


def _top_level_imports(tree: ast.Module, package: str) -> list[str]:
    """Names ``tree`` imports when it runs (relative imports resolved against ``package``)."""
    names: list[str] = []

    def visit(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, ast.Import):
                names.extend(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*up, base] if base else up)
                names.append(base)
                names.extend(f"{base}.{a.name}" for a in node.names)
            elif isinstance(node, ast.If):
                test = node.test
                guarded = (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
                    isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
                )
                if not guarded:
                    visit(node.body)
                visit(node.orelse)
            elif isinstance(node, ast.Try):
                visit(node.body)
                for handler in node.handlers:
                    visit(handler.body)
                visit(node.orelse)
                visit(node.finalbody)
            elif isinstance(node, ast.With):
                visit(node.body)

    visit(tree.body)
    return names


@cache
def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports when imported (see the module docstring;
    parsed once per session: do not change the result)."""
    mods = modules()
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = set()
        for target in _top_level_imports(ast.parse(path.read_text()), package):
            parts = target.split(".")
            for i in range(1, len(parts) + 1):  # the packages of the target run first
                prefix = ".".join(parts[:i])
                if prefix in mods and prefix != name and not name.startswith(prefix + "."):
                    edges.add(prefix)
        graph[name] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return found
