"""The package's import graph: no cycle, no upward import, no private name across modules.

The layers (docs/architecture.md), from the top:

    cli  ->  studies  ->  api  ->  core          io, plotting  ->  core
    problems, sources, riemann (the built-ins, plugins of the core)  ->  core

Every import counts, including those inside functions (a lazy import is still a
dependency). The test reads the source with ``ast``; it imports nothing. Each
rule is also checked against a small hand-made graph that breaks it, so that a
rule that could never fail is caught too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Folders of the repository and the package names they install as (pyproject.toml).
PACKAGES = {"clawlike": "clawlike", "problems": "clawlike.problems",
            "sources": "clawlike.sources", "riemann": "clawlike.riemann"}

#: Layer of a module, by the longest matching prefix; the core is everything else.
LAYERS = {
    "clawlike": "facade",
    "clawlike.xarray_hook": "facade",  # registers ds.claw (io) when xarray is imported
    "clawlike.cli": "cli",
    "clawlike.studies": "studies",
    "clawlike.api": "api",
    "clawlike.io": "io",
    "clawlike.plotting": "plotting",
    "clawlike.animation": "plotting",
    "clawlike.plot_files": "plotting",
    "clawlike.problems": "builtins",
    "clawlike.sources": "builtins",
    "clawlike.riemann": "builtins",
    "clawlike.ahead": "studies",  # clawlike ahead runs problems to see their kernels
    "clawlike.ahead.library": "core",  # read by clawlike.jit, imports nothing of clawlike
}
#: The layers each layer may import (besides itself).
ALLOWED = {
    "facade": {"api", "io", "studies", "core"},  # clawlike.sweep(...): studies, imported lazily
    "cli": {"facade", "studies", "api", "io", "plotting", "core"},
    "studies": {"api", "io", "plotting", "core"},
    "api": {"core"},
    "io": {"plotting", "core"},  # the ds.claw accessor draws with plotting
    "plotting": {"core"},
    "builtins": {"core"},
    "core": set(),
}


def module_files() -> dict[str, Path]:
    """Module name -> file, for every module of the package."""
    found = {}
    for folder, package in PACKAGES.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            parts = path.relative_to(ROOT / folder).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((package, *parts))] = path
    return found


def layer(module: str) -> str:
    if module == "clawlike":
        return "facade"
    matches = [p for p in LAYERS if p != "clawlike" and (module == p or module.startswith(p + "."))]
    best = max(matches, key=len, default=None)
    return LAYERS[best] if best else "core"


def imports(module: str, path: Path, known: set[str]) -> list[tuple[str, str, int]]:
    """``(imported module, imported name or "", line)`` of every import in one file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(alias.name, "", node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                submodule = f"{base}.{alias.name}"
                if submodule in known:  # ``from package import module``
                    out.append((submodule, "", node.lineno))
                else:
                    out.append((base, alias.name, node.lineno))
    return [(target, name, line) for target, name, line in out
            if target == "clawlike" or target.startswith("clawlike.")]


def import_graph() -> dict[str, list[tuple[str, str, int]]]:
    files = module_files()
    known = set(files)
    return {module: imports(module, path, known) for module, path in files.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph.get(node, ()):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def upward(graph: dict[str, list[tuple[str, str, int]]]) -> list[str]:
    bad = []
    for module, edges in graph.items():
        for target, _, line in edges:
            source, goal = layer(module), layer(target)
            if goal != source and goal not in ALLOWED[source]:
                bad.append(f"{module}:{line} ({source}) imports {target} ({goal})")
    return bad


def private_imports(graph: dict[str, list[tuple[str, str, int]]]) -> list[str]:
    return [f"{module}:{line} imports {name} from {target}"
            for module, edges in graph.items() for target, name, line in edges
            if name.startswith("_") and not name.startswith("__") and target != module]


def module_edges(graph) -> dict[str, set[str]]:
    return {module: {target for target, _, _ in edges if target in graph and target != module}
            for module, edges in graph.items()}


# -- the package ---------------------------------------------------------------------------------
def test_the_walk_sees_the_whole_package():
    graph = import_graph()
    # modules from each installed folder, and imports of each kind (top level, inside a function)
    assert {"clawlike.timeloop.simulation", "clawlike.io.runfile", "clawlike.problems.collapse",
            "clawlike.riemann.shallow_water", "clawlike.sources.friction"} <= set(graph)
    targets = {target for target, _, _ in graph["clawlike.timeloop.simulation"]}
    assert {"clawlike.timeloop.kernels", "clawlike.wavestep"} <= targets
    lazy = {target for target, _, _ in graph["clawlike.io.accessor"]}
    assert "clawlike.plotting" in lazy  # imported inside a method


def test_no_import_cycle():
    assert cycles(module_edges(import_graph())) == []


def test_no_upward_import():
    assert upward(import_graph()) == []


def test_no_private_name_imported_from_another_module():
    assert private_imports(import_graph()) == []


def test_no_module_imports_the_package_facade():
    """``import clawlike`` (the facade) from inside the package would depend on everything."""
    graph = import_graph()
    assert [m for m, edges in graph.items() if m != "clawlike"
            and any(target == "clawlike" for target, _, _ in edges)] == []


# -- the rules can fail ---------------------------------------------------------------------------
def test_cycle_rule_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


@pytest.mark.parametrize("source, target", [
    ("clawlike.timeloop.simulation", "clawlike.io.runfile"),   # core -> io
    ("clawlike.timeloop.simulation", "clawlike.studies.sweep"),  # core -> studies
    ("clawlike.grid", "clawlike.cli"),                         # core -> cli
    ("clawlike.io.reader", "clawlike.cli"),                    # io -> cli
    ("clawlike.plotting", "clawlike.io"),                      # plotting -> io
    ("clawlike.studies.scaling", "clawlike.cli"),              # studies -> cli
    ("clawlike.problems.collapse", "clawlike.io.metadata"),    # a built-in -> io
])
def test_upward_rule_finds_an_upward_import(source, target):
    assert upward({source: [(target, "", 1)]})


def test_private_rule_finds_a_private_import():
    graph = {"clawlike.studies.sweep.plan": [("clawlike.parsing", "_helper", 3)]}
    assert private_imports(graph) == [
        "clawlike.studies.sweep.plan:3 imports _helper from clawlike.parsing"]


def test_import_clawlike_does_not_import_numba_and_to_dataset_still_works():
    """Kernels are handed to Numba on first use (clawlike/jit.py), not at import; the IO
    package is found by RunResult.to_dataset through the name the facade gives it (the
    core never imports it), in a fresh process that never imported it."""
    import subprocess
    import sys

    code = ("import sys, clawlike; print('numba' in sys.modules, 'clawlike.io' in sys.modules);"
            "ds = clawlike.run('dam-break', nx=20, frames=1).to_dataset();"
            "print(ds.claw.summary['cells'])")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True)
    assert done.stdout.split() == ["False", "False", "20"]


def test_the_architecture_map_names_every_module():
    """docs/architecture.md is the map of where things live: every module file of the package
    is named in it (as ``name.py``), so that a move or a new module cannot leave it stale."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    unnamed = sorted(f"{path.relative_to(ROOT)}" for path in module_files().values()
                     if path.name != "__init__.py" and path.name not in text)
    assert unnamed == []


#: STYLE.md: modules of a few hundred lines (~400), functions that fit on a screen (~60).
MAX_MODULE_LINES = 420
MAX_FUNCTION_LINES = 60


def _code_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of a function from its first statement after the docstring to its end."""
    body = node.body
    first = body[0]
    if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
            and isinstance(first.value.value, str) and len(body) > 1):
        first = body[1]
    return node.end_lineno - first.lineno + 1


def test_modules_and_functions_stay_short():
    long_modules, long_functions = [], []
    for path in module_files().values():
        source = path.read_text(encoding="utf-8")
        if source.count("\n") > MAX_MODULE_LINES:
            long_modules.append(f"{path.relative_to(ROOT)}: {source.count(chr(10))} lines")
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                if _code_lines(node) > MAX_FUNCTION_LINES:
                    long_functions.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} "
                                          f"({_code_lines(node)} lines)")
    assert long_modules == [] and long_functions == []


def test_the_length_check_can_fail():
    tree = ast.parse("def f():\n    '''doc'''\n" + "    x = 1\n" * 61)
    assert _code_lines(tree.body[0]) == 61 > MAX_FUNCTION_LINES


def test_every_package_is_installed():
    """pyproject.toml lists every package folder (a folder left out is missing from a
    non-editable install: `clawlike.cli` once was, so `pip install .` had no command line)."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    found = set()
    for folder, package in PACKAGES.items():
        for init in (ROOT / folder).rglob("__init__.py"):
            parts = init.parent.relative_to(ROOT / folder).parts
            found.add(".".join((package, *parts)))
    assert found == listed, (sorted(found - listed), sorted(listed - found))
