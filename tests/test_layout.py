"""The code's layout: small modules and classes, imports that run one way.

import-linter's contracts (``pyproject.toml``, run by ``.ci/run``) say which wing may import which;
these tests say what holds everywhere: no module over 400 lines, no class over 250, no import
cycle between modules, and no import of the project's own modules inside a function (the usual
way to dodge a cycle). Imports of heavy third-party packages inside a function stay allowed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("drill_env", "agents", "tuning")
MODULE_LINES = 400
CLASS_LINES = 250


def _sources() -> list[Path]:
    return sorted(path for package in PACKAGES for path in (ROOT / package).rglob("*.py"))


def test_the_tree_has_the_packages() -> None:
    assert len(_sources()) > 50  # the checks below see the code, not an empty folder


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_modules_and_classes_are_small(path: Path) -> None:
    text = path.read_text()
    assert text.count("\n") <= MODULE_LINES, f"{path.name}: {text.count(chr(10))} lines"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ClassDef):
            length = node.end_lineno - node.lineno + 1
            assert length <= CLASS_LINES, f"class {node.name}: {length} lines"


def _own(name: str | None) -> bool:
    return name is not None and name.split(".")[0] in PACKAGES


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_import_of_the_project_inside_a_function(path: Path) -> None:
    late = []
    for function in ast.walk(ast.parse(path.read_text())):
        if not isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(function):
            if isinstance(node, ast.ImportFrom) and (node.level > 0 or _own(node.module)):
                late.append(f"line {node.lineno}: from {node.module} import ...")
            elif isinstance(node, ast.Import) and any(_own(alias.name) for alias in node.names):
                late.append(f"line {node.lineno}: import {', '.join(a.name for a in node.names)}")
    assert not late, "\n".join(late)


def _cycles(graph: grimp.ImportGraph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(module: str) -> None:
        index[module] = low[module] = len(index)
        stack.append(module)
        on_stack.add(module)
        for imported in graph.find_modules_directly_imported_by(module):
            if imported not in index:
                visit(imported)
                low[module] = min(low[module], low[imported])
            elif imported in on_stack:
                low[module] = min(low[module], index[imported])
        if low[module] == index[module]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == module:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return found


def test_no_import_cycle_between_modules() -> None:
    graph = grimp.build_graph(*PACKAGES)
    assert len(graph.modules) > 50
    # A package's __init__ importing its own modules is how it re-exports them, not a cycle of
    # ideas; every other loop is.
    for package in [m for m in graph.modules if graph.find_children(m)]:
        for child in graph.find_descendants(package):
            if graph.direct_import_exists(importer=package, imported=child):
                graph.remove_import(importer=package, imported=child)
    assert _cycles(graph) == []


def test_every_module_is_in_the_layout_doc() -> None:
    """``docs/layout.md`` lists every module (a module may share a row with its neighbours), so
    that a newcomer finds each one there and the page cannot fall behind the code."""
    page = (ROOT / "docs" / "layout.md").read_text()
    missing = []
    for path in _sources():
        if path.name == "__init__.py":
            continue
        relative = path.relative_to(ROOT / path.relative_to(ROOT).parts[0]).as_posix()
        if f"`{relative}`" not in page:
            missing.append(path.relative_to(ROOT).as_posix())
    assert not missing, f"not in docs/layout.md: {', '.join(missing)}"
