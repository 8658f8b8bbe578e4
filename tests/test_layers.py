"""The layers' contracts: the protocol the hooks see of a colony is the colony's own fields, and
`acokit.solve` names one thing, the function."""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import attrs
import pytest

import acokit
from acokit.problem import ColonyView


def test_the_colony_view_lists_exactly_the_public_fields_of_the_colony():
    public = {f.name for f in attrs.fields(acokit.Colony) if not f.name.startswith("_")}
    assert set(inspect.get_annotations(ColonyView)) == public


def test_acokit_solve_is_the_function_and_no_module():
    assert inspect.isfunction(acokit.solve)
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("acokit.solve")


def _imports_of_acokit(path: Path, name: str) -> set[str]:
    """The acokit modules that the module ``name`` (file ``path``) imports, at any depth of its
    code: ``from acokit.pkg import x`` counts as ``acokit.pkg.x`` where that is a module."""
    found = set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("acokit")}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                                + ([node.module] if node.module else []))  # fmt: skip
            if base.split(".")[0] != "acokit":
                continue
            subs = {f"{base}.{a.name}" for a in node.names} & _MODULES.keys()
            found |= subs or {base}
    return found - {name}


SRC = Path(acokit.__file__).parent
_MODULES = {
    ".".join(("acokit", *p.relative_to(SRC).with_suffix("").parts)).removesuffix(".__init__"): p
    for p in SRC.rglob("*.py")
}


def test_no_modules_of_acokit_import_each_other_in_a_loop():
    graph = {name: _imports_of_acokit(path, name) & _MODULES.keys()
             for name, path in _MODULES.items()}  # fmt: skip
    # A package imports its submodules to hand their names on; a submodule that imports its own
    # package's face runs that face first anyway, so only the faces' hand-ons are left out.
    for name, path in _MODULES.items():
        if path.name == "__init__.py":
            graph[name] = {m for m in graph[name] if not m.startswith(name + ".")}
    loops = [c for c in _strongly_connected(graph) if len(c) > 1]
    assert loops == []


def _strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components (recursive: the graph is a few dozen modules)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    components = []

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
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            components.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return components
