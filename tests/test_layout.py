"""The package's layout: its import graph (every import, at the top of a module or inside a function) has no
cycle, so each module can be read, tested and replaced below the ones that use it."""
import ast
import graphlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "ssrs_torchrl"


def import_graph() -> dict[str, set[str]]:
    """``module -> the package's modules it imports`` (``from a.b import c`` counts ``a.b.c`` where that is a module)."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in modules.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("ssrs_torchrl"):
                deps |= {f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                         for a in node.names}
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name.startswith("ssrs_torchrl")}
        graph[name] = {d for d in deps if d in modules and d != name}
    return graph


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert {"ssrs_torchrl.trainer", "ssrs_torchrl.analysis.results", "ssrs_torchrl.ssrs.component"} <= set(graph)
    assert "ssrs_torchrl.analysis.render" in graph["ssrs_torchrl.analysis.paired"]  # the walk sees imports
    order = list(graphlib.TopologicalSorter(graph).static_order())  # CycleError names the cycle
    assert len(order) == len(graph)


def test_the_check_fails_on_the_cycle_render_py_removed():
    """Before render.py, results -> paired -> results (paired imported results' table helper inside a function)."""
    import pytest

    graph = import_graph()
    graph["ssrs_torchrl.analysis.paired"].add("ssrs_torchrl.analysis.results")
    with pytest.raises(graphlib.CycleError):
        list(graphlib.TopologicalSorter(graph).static_order())
