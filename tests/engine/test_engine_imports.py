"""No import circle in the package, and refdem (the reference DEM library) imports no deck."""

from __future__ import annotations

import ast

from import_graph import SRC, cycles, import_graph, modules


def test_the_cycle_finder_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_circle_in_the_package():
    graph = import_graph()
    assert "tribodem.engine.liggghts" in graph and "tribodem.engine.reference" in graph
    assert cycles(graph) == []


def test_the_engines_import_upstream_only():
    """Running is the engine's, rendering the deck's: the deck and refdem do not import the
    engines at module level (but for the two marked shims of the old import paths)."""
    graph = import_graph()
    shims = {"tribodem.deck.simulate", "tribodem.refdem.run"}
    runners = {"tribodem.engine.liggghts", "tribodem.engine.reference"}
    for name, edges in graph.items():
        if name.startswith(("tribodem.deck", "tribodem.refdem")) and name not in shims:
            assert not edges & runners, name
    assert graph["tribodem.deck.simulate"] == {"tribodem.engine", "tribodem.engine.liggghts"}
    assert graph["tribodem.refdem.run"] == {"tribodem.engine", "tribodem.engine.reference"}


def test_refdem_imports_no_deck_module_anywhere():
    """Also not inside a function: what refdem needs of a run directory is run_layout's."""
    found = []
    for name, path in modules().items():
        if not name.startswith("tribodem.refdem"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            found += [
                f"{name}:{node.lineno}: {t}" for t in targets if t.startswith("tribodem.deck")
            ]
    assert found == []
    assert (SRC / "refdem" / "run.py").is_file()  # the shim of the old path is still there
