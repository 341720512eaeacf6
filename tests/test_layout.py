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
    assert {"ssrs_torchrl.train.loop", "ssrs_torchrl.analysis.results", "ssrs_torchrl.ssrs.component"} <= set(graph)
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


#: the package's layers, lowest first: a module imports only from its own layer or below (the method, ssrs/,
#: drops into any TorchRL loop because nothing of the loop's wing, train/, is under it)
LAYERS = (
    ("ssrs_torchrl", "ssrs_torchrl.errors", "ssrs_torchrl.rules", "ssrs_torchrl.seeding", "ssrs_torchrl.optim",
     "ssrs_torchrl.quiet", "ssrs_torchrl.vector", "ssrs_torchrl.models"),  # ssrs_torchrl: __version__, lazy names
    ("ssrs_torchrl.ssrs",),  # the method
    ("ssrs_torchrl.schema", "ssrs_torchrl.registry", "ssrs_torchrl.envs", "ssrs_torchrl.algos"),  # the config's world
    ("ssrs_torchrl.train",),  # the loop's wing
    ("ssrs_torchrl.analysis",),  # what reads run directories
    ("ssrs_torchrl.__main__", "ssrs_torchrl.evaluate", "ssrs_torchrl.status"),  # the commands
)


def layer(module: str) -> int:
    """The layer of ``module``: that of the longest prefix listed in :data:`LAYERS`."""
    best = max((p for names in LAYERS for p in names if module == p or module.startswith(f"{p}.")), key=len)
    return next(i for i, names in enumerate(LAYERS) if best in names)


def test_no_module_imports_from_a_layer_above_its_own():
    graph = import_graph()
    assert layer("ssrs_torchrl.ssrs.component") == 1 and layer("ssrs_torchrl.train.shaping.sors") == 3
    upward = sorted(f"{m} -> {d}" for m, deps in graph.items() for d in deps if layer(d) > layer(m))
    assert upward == []


def test_the_check_sees_an_import_back_up():
    """The method's labelled store used to be dumped by the loop's checkpointing module (ssrs/ -> train/)."""
    graph = import_graph()
    graph["ssrs_torchrl.ssrs.component"].add("ssrs_torchrl.train.checkpointing")
    assert any(layer(d) > layer(m) for m, deps in graph.items() for d in deps)


def test_a_saved_run_naming_a_module_from_before_the_loops_wing_still_loads():
    """Committed runs' config.yaml name ``ssrs_torchrl.shaping.ssrs:SSRSShaping``, ``ssrs_torchrl.baselines.sors:...``
    (registry.MOVED reads them where the code is now)."""
    from ssrs_torchrl.registry import load
    from ssrs_torchrl.train.shaping import sors, ssrs

    assert load("ssrs_torchrl.shaping.ssrs:SSRSShaping") is ssrs.SSRSShaping
    assert load("ssrs_torchrl.baselines.sors:SORSShaping") is sors.SORSShaping
    assert load("ssrs_torchrl.shaping:NoShaping").__module__ == "ssrs_torchrl.train.shaping.base"
