"""The layout of ``plant``: no import circle between its modules, lazy imports included.

The graph is read from the source with ``ast``: an edge for every ``import`` and ``from ... import`` anywhere in a
module (at the top, inside functions, under ``TYPE_CHECKING``), with ``from plant import X`` resolved through the
lazy names of ``plant/__init__.py``, and for every other string that names a submodule of ``plant`` in full
(``"plant.sea.seaway"``: the targets of ``importlib.import_module``, the lazy-name table, ``BUILT_IN`` of
``load_vessel``). Docstrings are not code; a bare ``"plant"`` is a folder name (``plant.hulls.interface``'s own
package directories), not an import.
"""

from __future__ import annotations

import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "plant"


def modules() -> dict[str, pathlib.Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _docstrings(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                ids.add(id(first.value))
    return ids


def lazy_names(mods: dict[str, pathlib.Path]) -> dict[str, str]:
    """``plant.__getattr__``'s table: public name -> module."""
    tree = ast.parse(mods["plant"].read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "_NAMES" for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError("plant/__init__.py has no _NAMES table")


def import_graph() -> dict[str, set[str]]:
    mods = modules()
    lazy = lazy_names(mods)
    graph = {}
    for name, path in mods.items():
        tree = ast.parse(path.read_text())
        docs = _docstrings(tree)
        deps = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                deps.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                deps.add(node.module)
                for a in node.names:
                    deps.add(f"{node.module}.{a.name}")
                    if node.module == "plant" and a.name in lazy:
                        deps.add(lazy[a.name])
            elif isinstance(node, ast.ImportFrom):
                raise AssertionError(f"{name}: relative import (the graph reads absolute ones only)")
            elif (isinstance(node, ast.Constant) and isinstance(node.value, str) and "." in node.value
                  and id(node) not in docs):
                deps.add(node.value)
        graph[name] = {d for d in deps if d in mods and d != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(v: str) -> list[str] | None:
        state[v] = 1
        stack.append(v)
        for w in sorted(graph[v]):
            if state.get(w) == 1:
                return stack[stack.index(w):] + [w]
            if w not in state and (cycle := visit(w)):
                return cycle
        stack.pop()
        state[v] = 2
        return None

    for v in sorted(graph):
        if v not in state and (cycle := visit(v)):
            return cycle
    return None


def test_the_graph_sees_lazy_imports():
    """The reader finds imports inside functions, the lazy-name table and the built-in hulls by name."""
    graph = import_graph()
    assert "plant.hulls.naval" in graph["plant"]                  # _NAMES
    assert "plant.hulls.naval" in graph["plant.hulls.interface"]  # BUILT_IN
    assert "plant.simulation" in graph["plant.hulls.checks"]      # inside check_vessel
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_plant_has_no_import_circle():
    assert find_cycle(import_graph()) is None


def test_one_module_per_hull_and_the_template_needs_only_numpy():
    hulls = {p.stem for p in (PACKAGE / "hulls").glob("*.py")} - {"__init__", "interface", "checks", "linearize"}
    assert hulls == {"naval", "container", "template"}
    tree = ast.parse((PACKAGE / "hulls" / "template.py").read_text())
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert imported <= {"__future__", "math", "dataclasses", "warnings", "numpy"}
