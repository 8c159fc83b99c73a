"""The import contract of graspbo, read from its source with ``ast`` (docs/architecture.md).

Every module of ``src/graspbo`` is parsed (nothing is imported) and each of its imports is
recorded with where it runs: at module level, inside a function (it runs when the function is
called) or under ``if TYPE_CHECKING:`` (never at run time). The rules:

- **Layers.** :data:`LAYERS` orders the packages and top-level modules of graspbo, top first.
  No import, of any kind, reaches a unit of a higher layer; the units of a layer marked
  independent (``sim | robot``, ``service | dashboard``, ``bo | store | ycb``) do not import
  each other. Every unit has a layer, so a new package must take its place here.
- **No cycles** between packages at module level, and none between modules at run time (module
  and function level).
- **No simulator below it.** ``bo``, ``grasp``, ``store`` and ``ycb`` reach nothing of
  ``graspbo.sim``, PyBullet or MuJoCo, through any chain of run-time imports (parent packages
  included, as importing ``a.b.c`` runs ``a`` and ``a.b``); only ``graspbo.sim`` and
  ``graspbo.engines`` import a simulator.

An import that breaks a rule today is waived only as a named entry of :data:`ALLOWED`, with its
reason and issue; an entry that no longer matches an import fails, so the list only shrinks.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Literal

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "graspbo"

#: Where an import runs: on import of its module, when a function runs, or never (type checking).
Kind = Literal["module", "function", "typing"]
RUN_TIME: frozenset[Kind] = frozenset({"module", "function"})

#: External packages that are simulators: only ``graspbo.sim`` may import them.
SIMULATORS = frozenset({"pybullet", "pybullet_data", "mujoco"})
#: The packages that may import a simulator.
SIMULATOR_HOMES = ("sim", "engines")
#: The packages that must run without a simulator anywhere in their imports.
SIMULATOR_FREE = ("bo", "grasp", "store", "ycb")


@dataclass(frozen=True)
class Layer:
    """One layer of the contract.

    Parameters
    ----------
    units : tuple of str
        Subpackages or top-level modules of graspbo (``"graspbo"`` is the package's own
        ``__init__``).
    independent : bool
        Whether the units are alternatives that must not import each other; otherwise units of
        the layer may import each other (the cycle rule keeps that one-way).
    """

    units: tuple[str, ...]
    independent: bool = False


#: The layers, top first (README "Use the pieces as a library", DESIGN.md).
LAYERS: tuple[Layer, ...] = (
    Layer(("__main__",)),
    Layer(("cli",)),
    Layer(("service", "dashboard"), independent=True),
    Layer(("experiments",)),
    Layer(("optimize",)),
    Layer(("objective",)),
    # Engines other than PyBullet: they reuse sim's engine-neutral parts (hand spec, object
    # decomposition, taxel model, closing and lift settings) until those move below both.
    Layer(("engines",)),
    Layer(("sim", "robot"), independent=True),
    # The contracts between producers and consumers of grasps: outcomes, the executor
    # protocol, worlds as data (graspbo.world's specs; its factory is waived below).
    Layer(("outcome", "executor", "world")),
    # Robots as data: descriptions (TOML + URDF) and the hands read from them, no simulator.
    Layer(("robots",)),
    Layer(("grasp",)),
    Layer(("bo", "store", "ycb"), independent=True),
    # Small helpers of the standard library and NumPy only.
    Layer(("graspbo", "arrays", "validation", "transforms", "files", "choices", "cache",
           "workers")),
)


@dataclass(frozen=True)
class Allowed:
    """A named exception to the layer and cycle rules: the imports by ``importer`` of
    ``target`` (each a module, or a package and its modules).

    Parameters
    ----------
    name : str
        What the exception is, in a few words.
    importer : str
        Dotted module or package name.
    target : str
        Dotted module or package name imported.
    reason : str
        Why the import is there and what removes it.
    issue : int
        The issue that tracks it.
    """

    name: str
    importer: str
    target: str
    reason: str
    issue: int

    def covers(self, importer: str, target: str) -> bool:
        """Whether an import of ``target`` by ``importer`` (module names) is waived."""
        return _within(importer, self.importer) and _within(target, self.target)


ALLOWED: tuple[Allowed, ...] = (
    Allowed(
        name="the world factory binds the engine",
        importer="graspbo.world.build",
        target="graspbo.sim",
        reason="build_world imports the PyBullet executors inside the function, so that the "
        "specs beside it stay importable without a simulator and sim may read them; the arrow "
        "goes away when the factory moves above sim or dispatches to engines registered there",
        issue=33,
    ),
    Allowed(
        name="the world factory binds the MuJoCo engine",
        importer="graspbo.world.build",
        target="graspbo.engines",
        reason="build_world imports the MuJoCo executor inside the function, as it does the "
        "PyBullet one; the arrow goes away with the same move",
        issue=34,
    ),
)


@dataclass(frozen=True)
class Import:
    """One import statement's target.

    Parameters
    ----------
    importer : str
        Dotted name of the importing module.
    target : str
        Dotted name of the graspbo module imported, or the top-level name of an external one.
    kind : {"module", "function", "typing"}
        Where the import runs.
    line : int
        Its line in the importer.
    """

    importer: str
    target: str
    kind: Kind
    line: int

    def __str__(self) -> str:
        return f"{self.importer}:{self.line} imports {self.target} ({self.kind} level)"


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def unit_of(module: str) -> str:
    """The contract's unit of a graspbo module: its subpackage or top-level module."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def module_files(src: Path) -> dict[str, Path]:
    """Every module of the package under ``src``, by dotted name."""
    names = {}
    for path in sorted((src / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(parts)] = path
    return names


def _targets(node: ast.Import | ast.ImportFrom, importer: str, is_package: bool,
             modules: Mapping[str, Path]) -> list[str]:
    """The dotted names an import statement loads (``from m import n`` loads ``m.n`` when that
    is a module, else ``m``); external ones by their top-level name."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        base = node.module or ""
        if node.level:
            package = importer.split(".")[: None if is_package else -1]
            package = package[: len(package) - node.level + 1]
            base = ".".join([*package, base] if base else package)
        names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                 for alias in node.names]
    return [name if _within(name, PACKAGE) else name.split(".")[0] for name in names]


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports_of(importer: str, path: Path, modules: Mapping[str, Path]) -> list[Import]:
    """The imports of one module, each with where it runs."""
    found: list[Import] = []
    is_package = path.name == "__init__.py"

    def visit(nodes: Iterable[ast.AST], kind: Kind) -> None:
        for node in nodes:
            if isinstance(node, ast.Import | ast.ImportFrom):
                found.extend(Import(importer, target, kind, node.lineno)
                             for target in _targets(node, importer, is_package, modules))
            elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                visit(ast.iter_child_nodes(node), "typing" if kind == "typing" else "function")
            elif isinstance(node, ast.If) and _is_type_checking(node):
                visit(node.body, "typing")
                visit(node.orelse, kind)
            else:
                visit(ast.iter_child_nodes(node), kind)

    visit(ast.parse(path.read_text(encoding="utf-8"), str(path)).body, "module")
    return found


@cache
def graph() -> tuple[tuple[str, ...], tuple[Import, ...]]:
    """The modules of ``src/graspbo`` and all their imports."""
    modules = module_files(SRC)
    found = [item for name, path in modules.items() for item in imports_of(name, path, modules)]
    return tuple(modules), tuple(found)


def internal(imports: Iterable[Import]) -> list[Import]:
    """The imports of graspbo modules, self-imports left out."""
    return [item for item in imports
            if _within(item.target, PACKAGE) and item.target != item.importer]


def waived(imports: Iterable[Import], allowed: Iterable[Allowed]) -> list[Import]:
    """The imports no entry of ``allowed`` covers."""
    allowed = tuple(allowed)
    return [item for item in imports
            if not any(entry.covers(item.importer, item.target) for entry in allowed)]


def layer_violations(imports: Iterable[Import], layers: Iterable[Layer]) -> list[Import]:
    """The imports of a unit of a higher layer, or of an independent peer's."""
    rank: dict[str, int] = {}
    independent: dict[str, bool] = {}
    for index, layer in enumerate(layers):
        for name in layer.units:
            rank[name] = index
            independent[name] = layer.independent
    bad = []
    for item in internal(imports):
        source, target = unit_of(item.importer), unit_of(item.target)
        if source == target:
            continue
        if rank[target] < rank[source] or (rank[target] == rank[source] and independent[source]):
            bad.append(item)
    return bad


def cycles(edges: Iterable[tuple[str, str]]) -> list[list[str]]:
    """The strongly connected groups of more than one node of a directed graph, sorted."""
    successors: dict[str, set[str]] = defaultdict(set)
    for source, target in edges:
        if source != target:
            successors[source].add(target)
    reach = {node: _reachable(successors, node) for node in list(successors)}
    groups = {frozenset(other for other in reach if node in reach[other] and other in reach[node])
              | {node} for node in reach if node in reach[node]}
    return sorted(sorted(group) for group in groups if len(group) > 1)


def _reachable(successors: Mapping[str, Iterable[str]], start: str) -> set[str]:
    """The nodes reachable from ``start`` in one step or more."""
    seen: set[str] = set()
    stack = list(successors.get(start, ()))
    while stack:
        node = stack.pop()
        if node not in seen:
            seen.add(node)
            stack.extend(successors.get(node, ()))
    return seen


def _parents(module: str) -> list[str]:
    """The packages that importing ``module`` runs first (``a.b.c``: ``a``, ``a.b``)."""
    parts = module.split(".")
    return [".".join(parts[:end]) for end in range(1, len(parts))]


def run_time_closure(imports: Iterable[Import], start: str) -> set[str]:
    """Everything that importing ``start`` and calling its functions can load: graspbo modules
    and external top-level names."""
    successors: dict[str, set[str]] = defaultdict(set)
    for item in imports:
        if item.kind in RUN_TIME:
            targets = [item.target, *_parents(item.target)] if _within(item.target, PACKAGE) \
                else [item.target]
            successors[item.importer].update(targets)
    return _reachable(successors, start) | set(_parents(start))


def simulator_reach(imports: Iterable[Import], modules: Iterable[str],
                    packages: Iterable[str]) -> dict[str, list[str]]:
    """For each module of ``packages``, what of the simulator its run-time imports reach."""
    imports = tuple(imports)
    found = {}
    for module in modules:
        if unit_of(module) in packages:
            reached = sorted(name for name in run_time_closure(imports, module)
                             if name in SIMULATORS or _within(name, f"{PACKAGE}.sim"))
            if reached:
                found[module] = reached
    return found


def _lines(items: Iterable[object]) -> str:
    return "\n".join(f"  {item}" for item in items)


# --- the contract on today's code ---------------------------------------------------------------


def test_every_unit_has_a_layer() -> None:
    modules, _ = graph()
    placed = [name for layer in LAYERS for name in layer.units]
    assert len(placed) == len(set(placed)), "a unit is in two layers"
    missing = sorted({unit_of(name) for name in modules} - set(placed))
    assert not missing, f"give these a layer in LAYERS (docs/architecture.md): {missing}"


def test_no_import_reaches_a_higher_layer() -> None:
    _, imports = graph()
    bad = waived(layer_violations(imports, LAYERS), ALLOWED)
    assert not bad, "imports against the layers (docs/architecture.md):\n" + _lines(bad)


def test_no_package_cycle_at_module_level() -> None:
    _, imports = graph()
    edges = [(unit_of(item.importer), unit_of(item.target))
             for item in internal(imports) if item.kind == "module"]
    assert not cycles(edges)


def test_no_package_cycle_at_run_time_but_the_allowed() -> None:
    _, imports = graph()
    edges = [(unit_of(item.importer), unit_of(item.target))
             for item in waived(internal(imports), ALLOWED) if item.kind in RUN_TIME]
    assert not cycles(edges)


def test_no_module_cycle_at_run_time() -> None:
    _, imports = graph()
    edges = [(item.importer, item.target)
             for item in waived(internal(imports), ALLOWED) if item.kind in RUN_TIME]
    assert not cycles(edges)


def test_bo_grasp_store_and_ycb_reach_no_simulator() -> None:
    modules, imports = graph()
    assert simulator_reach(imports, modules, SIMULATOR_FREE) == {}


def test_only_sim_imports_a_simulator() -> None:
    _, imports = graph()
    bad = [item for item in imports
           if item.target in SIMULATORS and not any(
               _within(item.importer, f"{PACKAGE}.{unit}") for unit in SIMULATOR_HOMES)]
    assert not bad, _lines(bad)


@pytest.mark.parametrize("entry", ALLOWED, ids=lambda entry: entry.name)
def test_allowed_entries_still_match_an_import(entry: Allowed) -> None:
    _, imports = graph()
    assert not _within(entry.importer, entry.target)
    assert entry.reason and entry.issue > 0
    assert any(entry.covers(item.importer, item.target) for item in internal(imports)), (
        f"{entry.name!r} waives nothing any more: remove it from ALLOWED")


# --- the checker catches what it is for ---------------------------------------------------------


def _fake_tree(tmp_path: Path) -> dict[str, Path]:
    """A package ``graspbo`` of four modules with every kind of import."""
    files = {
        "__init__.py": "",
        "bo/__init__.py": "from .gp import fit\n",
        "bo/gp.py": (
            "from typing import TYPE_CHECKING\n"
            "import numpy\n"
            "if TYPE_CHECKING:\n"
            "    from graspbo.optimize import loop\n"
            "else:\n"
            "    from graspbo import arrays\n"
            "def fit():\n"
            "    import graspbo.sim.scene as scene\n"
            "class Model:\n"
            "    from graspbo.bo import gp\n"
        ),
        "arrays.py": "",
        "sim/__init__.py": "",
        "sim/scene.py": "import pybullet\n",
    }
    for name, text in files.items():
        path = tmp_path / PACKAGE / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return module_files(tmp_path)


def test_the_reader_tells_where_each_import_runs(tmp_path: Path) -> None:
    modules = _fake_tree(tmp_path)
    found = {(item.target, item.kind, item.line)
             for item in imports_of("graspbo.bo.gp", modules["graspbo.bo.gp"], modules)}
    assert found == {("typing", "module", 1), ("numpy", "module", 2),
                     ("graspbo.optimize", "typing", 4), ("graspbo.arrays", "module", 6),
                     ("graspbo.sim.scene", "function", 8), ("graspbo.bo.gp", "module", 10)}
    relative = imports_of("graspbo.bo", modules["graspbo.bo"], modules)
    assert [item.target for item in relative] == ["graspbo.bo.gp"]


def test_a_function_level_reach_into_the_simulator_is_caught(tmp_path: Path) -> None:
    modules = _fake_tree(tmp_path)
    imports = [item for name, path in modules.items() for item in imports_of(name, path, modules)]
    assert simulator_reach(imports, modules, ("bo",)) == {
        "graspbo.bo": ["graspbo.sim", "graspbo.sim.scene", "pybullet"],
        "graspbo.bo.gp": ["graspbo.sim", "graspbo.sim.scene", "pybullet"],
    }


def test_upward_and_peer_imports_are_violations() -> None:
    upward = Import("graspbo.bo.gp", "graspbo.sim.scene", "function", 3)
    peer = Import("graspbo.sim.scene", "graspbo.robot.adapter", "module", 4)
    typed = Import("graspbo.grasp.gws", "graspbo.objective", "typing", 5)
    downward = Import("graspbo.optimize.loop", "graspbo.bo", "module", 6)
    inside = Import("graspbo.optimize.loop", "graspbo.optimize.problem", "module", 7)
    assert layer_violations([upward, peer, typed, downward, inside], LAYERS) == [
        upward, peer, typed]
    entry = Allowed("test", "graspbo.bo", "graspbo.sim", "a test", 1)
    assert waived([upward, peer], [entry]) == [peer]


def test_cycles_are_found() -> None:
    edges = [("a", "b"), ("b", "c"), ("c", "a"), ("c", "d"), ("d", "e"), ("e", "d"), ("f", "a")]
    assert cycles(edges) == [["a", "b", "c"], ["d", "e"]]
    assert cycles([("a", "b"), ("b", "c"), ("a", "a")]) == []
