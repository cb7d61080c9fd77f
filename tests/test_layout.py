"""The layout of docs/ARCHITECTURE.md, held against the code: which package may import which, and no import cycle.

Read from the source with ast (nothing is imported), so a forbidden import fails here even if it sits inside a
function. Two rules over every module of ship/, envs/, mpc/, agents/ and the command lines (evaluate.py, train.py):

* the arrows point down the layers: a module imports only what docs/ARCHITECTURE.md's "may import" column allows its
  folder (``LAYERS`` writes that column down; ``test_the_document_states_these_layers`` holds the two together), so
  e.g. ``mpc`` never imports ``agents`` and the model (ship/*.py) never imports ``ship.studies``;
* the independent MMG reference (ship/studies/mmg_reference.py) imports nothing of the project at all;
* the module graph (an edge for every import of a project module, function-local ones included) has no cycle, between
  any two modules of any package (``import_cycles``: every strongly connected component, printed as a cycle).
"""
from __future__ import annotations

import ast
import re
from collections import deque
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("ship", "envs", "mpc", "agents")
SCRIPTS = ("evaluate.py", "train.py")

# docs/ARCHITECTURE.md's "may import" column: the folders each folder may import besides itself. ship/ is the model
# (ship/*.py), ship/studies/ is its own layer; tests/ (everything) is not checked.
LAYERS: dict[str, frozenset[str]] = {
    "ship/": frozenset(),
    "ship/studies/": frozenset({"ship/"}),
    "envs/": frozenset({"ship/"}),
    "mpc/": frozenset({"ship/"}),
    "agents/": frozenset({"envs/", "mpc/", "ship/"}),
    "evaluate.py": frozenset({"agents/", "ship/studies/"}),
    "train.py": frozenset({"agents/", "ship/studies/"}),
}

# Modules that import nothing of the project: the independent reference the model is compared with.
INDEPENDENT = ("ship/studies/mmg_reference.py",)


def imported_modules(path: Path, package: str) -> set[str]:
    """Absolute names of the modules ``path`` imports anywhere in its body (relative imports resolved against
    ``package``, the package the file belongs to; for an ``__init__.py`` the package itself)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    base = package.split(".")
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                prefix = ".".join(base[: len(base) - node.level + 1])
                module = f"{prefix}.{node.module}" if node.module else prefix
                if node.module is None:  # from . import a, b: each name is a module of the package
                    found.update(f"{prefix}.{alias.name}" for alias in node.names)
                    continue
            else:
                module = node.module or ""
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def module_name(path: Path, root: Path = ROOT) -> tuple[str, str]:
    """(dotted module name, the package its relative imports resolve against) of a source file under ``root``."""
    parts = path.relative_to(root).with_suffix("").parts
    if parts[-1] == "__init__":
        name = ".".join(parts[:-1])
        return name, name
    return ".".join(parts), ".".join(parts[:-1])


def source_files(root: Path = ROOT, packages: tuple[str, ...] = PACKAGES, scripts: tuple[str, ...] = SCRIPTS) -> list[Path]:
    """Every module of ``packages`` (recursively) and the top-level ``scripts`` under ``root``."""
    files = [p for pkg in packages for p in sorted((root / pkg).rglob("*.py")) if "__pycache__" not in p.parts]
    return files + [root / s for s in scripts if (root / s).is_file()]


def layer_of(module: str) -> str | None:
    """The row of docs/ARCHITECTURE.md's table a module belongs to (``ship/``, ``ship/studies/``, ``envs/``, ``mpc/``,
    ``agents/``, ``tests/``, ``evaluate.py``, ``train.py``); None for a module outside the project."""
    parts = module.split(".")
    if parts[0] == "ship":
        return "ship/studies/" if len(parts) > 1 and parts[1] == "studies" else "ship/"
    if parts[0] in ("envs", "mpc", "agents", "tests"):
        return f"{parts[0]}/"
    if len(parts) == 1 and f"{parts[0]}.py" in SCRIPTS:
        return f"{parts[0]}.py"
    return None


def wrong_arrows(module: str, imports: set[str]) -> list[str]:
    """The imports of ``module`` that LAYERS does not allow its layer (a higher or a sibling layer, the tests, a script)."""
    own = layer_of(module)
    allowed = LAYERS[own] | {own}
    return sorted(m for m in imports if layer_of(m) is not None and layer_of(m) not in allowed)


def module_graph(root: Path = ROOT, packages: tuple[str, ...] = PACKAGES, scripts: tuple[str, ...] = SCRIPTS) -> dict[str, set[str]]:
    """module -> the project modules it imports (anywhere in its body), over ``source_files``."""
    names = {}
    for path in source_files(root, packages, scripts):
        names[module_name(path, root)[0]] = path
    graph = {}
    for name, path in names.items():
        imports = imported_modules(path, module_name(path, root)[1])
        graph[name] = {m for m in imports if m in names and m != name}
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (a path back to its first module) per strongly connected component of more than one module, sorted.

    Tarjan's algorithm finds the components; in each, a breadth-first search from its first module (by name) inside
    the component gives the shortest way back to it (``_shortest_cycle``)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[set[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(component)

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return sorted(_shortest_cycle(graph, component, min(component)) for component in components)


def _shortest_cycle(graph: dict[str, set[str]], component: set[str], start: str) -> list[str]:
    """The shortest path from ``start`` back to it inside ``component`` (breadth first)."""
    paths = {start: [start]}
    queue = deque([start])
    while queue:
        v = queue.popleft()
        for w in sorted(graph[v] & component):
            if w == start:
                return paths[v] + [start]
            if w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    raise AssertionError(f"{sorted(component)} is strongly connected, so a cycle runs through {start}")


# ------------------------------------------------------------------------------------------- the project
@pytest.mark.parametrize("path", source_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_point_down_the_layers(path):
    module, package = module_name(path)
    bad = wrong_arrows(module, imported_modules(path, package))
    own = layer_of(module)
    assert not bad, (f"{path.relative_to(ROOT)} ({own}) imports {bad}; docs/ARCHITECTURE.md lets {own} import only "
                     f"{sorted(LAYERS[own]) or 'itself'}: move the code that needs a higher layer into that layer")


@pytest.mark.parametrize("relative", INDEPENDENT)
def test_the_independent_reference_imports_nothing_of_the_project(relative):
    path = ROOT / relative
    module, package = module_name(path)
    ours = sorted(m for m in imported_modules(path, package) if layer_of(m) is not None)
    assert not ours, f"{relative} is the independent reference the model is compared with, yet imports {ours}"


def test_no_import_cycle_between_the_project_s_modules():
    """The import graph of every module (function-local imports included) has no cycle, within a package or across."""
    cycles = import_cycles(module_graph())
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def _may_import_column() -> dict[str, frozenset[str]]:
    """docs/ARCHITECTURE.md's table: first-column folder -> the folders its "may import" column names, leaving out
    the folder itself and any folder written after "never" or "not"."""
    rows = {}
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or not cells[0].startswith("`"):
            continue
        column = re.sub(r"\b(?:never|not)\s+`[^`]+`", "", cells[2])
        named = frozenset(re.findall(r"`([^`]+)`", column))
        for folder in re.findall(r"`([^`]+)`", cells[0]):
            rows[folder] = named - {folder}
    return rows


def test_the_document_states_these_layers():
    """LAYERS is the "may import" column of docs/ARCHITECTURE.md, row by row."""
    rows = _may_import_column()
    for folder, allowed in LAYERS.items():
        assert folder in rows, f"docs/ARCHITECTURE.md has no table row for {folder}"
        assert rows[folder] == allowed, (f"docs/ARCHITECTURE.md lets {folder} import {sorted(rows[folder])}, "
                                         f"tests/test_layout.py LAYERS {sorted(allowed)}: make them agree")


def test_architecture_document_names_every_package():
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    for folder in ("ship/", "ship/studies/", "envs/", "mpc/", "agents/", "configs/", "tests/", "docs/"):
        assert f"`{folder}`" in text, f"docs/ARCHITECTURE.md does not describe {folder}"


# ------------------------------------------------------------------------------------------- the checkers themselves
def test_the_checker_sees_a_forbidden_import(tmp_path):
    """A relative import of the studies from a model module is found, as is a function-local import of agents in mpc."""
    probe = tmp_path / "probe.py"
    probe.write_text("def f():\n    from .studies import manoeuvre\n    from envs import core\n")
    assert wrong_arrows("ship.probe", imported_modules(probe, "ship")) == ["envs", "envs.core", "ship.studies",
                                                                         "ship.studies.manoeuvre"]
    probe.write_text("import numpy as np\nfrom ship import units\n\ndef run():\n    import agents\n"
                     "    from agents.mpc_controller import MPCController\n    from envs.vector import TrackKeepingVectorEnv\n")
    assert wrong_arrows("mpc.probe", imported_modules(probe, "mpc")) == [
        "agents", "agents.mpc_controller", "agents.mpc_controller.MPCController", "envs.vector",
        "envs.vector.TrackKeepingVectorEnv"]
    assert wrong_arrows("agents.probe", imported_modules(probe, "agents")) == []


def test_the_cycle_detector_finds_every_cycle_and_only_cycles():
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a"}}) == []
    assert import_cycles({"a": {"b"}, "b": {"c", "a"}, "c": {"a"}, "d": {"a"}, "x": {"y"}, "y": {"x"}}) == [
        ["a", "b", "a"], ["x", "y", "x"]]
    assert import_cycles({"p": {"q"}, "q": {"r"}, "r": {"p"}}) == [["p", "q", "r", "p"]]


def test_the_module_graph_sees_a_cycle_through_a_function_local_import(tmp_path):
    """Two modules of a package, one importing the other at the top and the other importing back inside a function
    (ship/studies/manoeuvre.py and plots.py did): the graph has the cycle."""
    pkg = tmp_path / "pkg" / "sub"
    pkg.mkdir(parents=True)
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "study.py").write_text("def main():\n    from . import plots\n")
    (pkg / "plots.py").write_text("from .study import numbers\n")
    (pkg / "other.py").write_text("from pkg.sub import plots\n")
    graph = module_graph(tmp_path, ("pkg",), ())
    assert graph["pkg.sub.study"] == {"pkg.sub.plots"} and graph["pkg.sub.other"] == {"pkg.sub", "pkg.sub.plots"}
    assert import_cycles(graph) == [["pkg.sub.plots", "pkg.sub.study", "pkg.sub.plots"]]
