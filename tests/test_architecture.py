"""Architecture rules of src/ptc_ndof, checked on the source (``ast``), without importing it.

- no import cycle between modules, counting imports inside functions too (only
  ``if TYPE_CHECKING:`` blocks are left out: they never run);
- every part (a top-level package or module) imports only the parts its rule in
  :data:`ALLOWED` lists, inside functions too: arrows point down, as docs/design.md draws them;
- every part's ``__init__`` has a docstring saying what it is;
- no module over 500 lines;
- every exception and warning class is defined in :mod:`ptc_ndof.errors`, one name each.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "ptc_ndof"
MAX_LINES = 500
MATHS = ("surface", "reaching", "rbf", "actor", "critic", "regressor")

# Each part → the parts it may import (itself always). The tooling is below everything; the
# command line above everything; the root package re-exports the public API.
_TOOLING = {"errors", "support"}
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "support": {"errors"},
    "numerics": set(),
    "model": _TOOLING,
    "laws": _TOOLING | {"numerics"},
    "controllers": _TOOLING | {"numerics", "laws", "model"},
    "plant": _TOOLING | {"numerics", "model"},
    "simulation": _TOOLING | {"numerics", "model", "controllers", "plant"},
    "design": _TOOLING | {"model", "laws", "controllers", "plant", "simulation"},
    "scenario": _TOOLING | {"model", "controllers", "plant", "simulation", "design"},
    "viz": _TOOLING | {"model", "controllers", "simulation"},
    "studies": _TOOLING
    | {"model", "laws", "controllers", "plant", "simulation", "design", "scenario", "viz"},
    "cli": _TOOLING
    | {"root", "model", "controllers", "plant", "simulation", "design", "scenario", "viz"}
    | {"studies"},
    # the pre-layout module paths users may import: each re-exports one part
    "gains": {"design"},
    "result": {"simulation"},
    "__main__": {"cli"},
    "root": _TOOLING
    | {"model", "laws", "controllers", "plant", "simulation", "design", "scenario", "viz"}
    | {"studies"},
}
EXCEPTION_BASES = ("Exception", "BaseException", "Warning")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


@cache
def _tree(name: str) -> ast.Module:
    return ast.parse(_modules()[name].read_text(encoding="utf-8"))


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _targets(name: str, node: ast.Import | ast.ImportFrom) -> set[str]:
    """The ptc_ndof modules an import statement of module ``name`` loads."""
    modules = _modules()
    if isinstance(node, ast.Import):
        return {a.name for a in node.names if a.name in modules}
    base = node.module or ""
    if node.level:
        package = name if modules[name].name == "__init__.py" else name.rpartition(".")[0]
        parts = package.split(".")[: len(package.split(".")) - node.level + 1]
        base = ".".join(parts + ([base] if base else []))
    out = set()
    for alias in node.names:
        full = f"{base}.{alias.name}"
        out.add(full if full in modules else base)  # `from pkg import submodule` or a name
    return {m for m in out if m in modules}


def _imports(name: str, *, lazy: bool) -> set[str]:
    """Modules imported by ``name``: at import time, plus inside functions when ``lazy``."""
    found: set[str] = set()

    def visit(body: list[ast.stmt] | list[ast.AST]) -> None:
        for node in body:
            if isinstance(node, ast.If) and _is_type_checking(node):
                visit(node.orelse)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                if lazy:
                    visit(list(ast.iter_child_nodes(node)))
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                found.update(_targets(name, node))
            else:
                visit(list(ast.iter_child_nodes(node)))

    visit(_tree(name).body)
    return found - {name}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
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
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return out


def _is_exception_class(node: ast.ClassDef, known: set[str]) -> bool:
    for base in node.bases:
        name = base.attr if isinstance(base, ast.Attribute) else getattr(base, "id", "")
        if name in EXCEPTION_BASES or name in known or name.endswith(("Error", "Warning")):
            return True
    return False


def _errors_module_classes() -> set[str]:
    return {n.name for n in ast.walk(_tree("ptc_ndof.errors")) if isinstance(n, ast.ClassDef)}


# --------------------------------------------------------------------------------------------


def test_the_graph_sees_the_package() -> None:
    graph = {m: _imports(m, lazy=False) for m in _modules()}
    assert "ptc_ndof.model.registry" in graph["ptc_ndof.model"]
    assert "ptc_ndof.errors" in graph["ptc_ndof.model.registry"]
    # `from ptc_ndof.simulation import metrics` names the module
    assert "ptc_ndof.simulation.metrics" in graph["ptc_ndof"]
    # robot.py imports the registry inside a function (and under TYPE_CHECKING) only
    assert "ptc_ndof.model.registry" in _imports("ptc_ndof.model.robot", lazy=True)
    assert "ptc_ndof.model.registry" not in _imports("ptc_ndof.model.robot", lazy=False)
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def _part(module: str) -> str:
    """The part a module belongs to: its top-level package or module under ptc_ndof."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "root"


def test_no_import_cycle() -> None:
    """No circle, counting imports inside functions (only TYPE_CHECKING blocks are left out)."""
    graph = {m: _imports(m, lazy=True) for m in _modules()}
    assert _cycles(graph) == []


def test_every_part_has_a_rule() -> None:
    assert {_part(m) for m in _modules()} <= set(ALLOWED)


@pytest.mark.parametrize("name", sorted(_modules()))
def test_imports_point_down(name: str) -> None:
    """A module imports only its own part and the parts its part's rule allows."""
    own = _part(name)
    allowed = ALLOWED[own] | {own}
    wrong = sorted(m for m in _imports(name, lazy=True) if _part(m) not in allowed)
    assert wrong == [], f"{name} ({own}) may import only {sorted(allowed)}; it imports {wrong}"


@pytest.mark.parametrize(
    "name", sorted(m for m, p in _modules().items() if p.name == "__init__.py" and "." in m)
)
def test_every_package_says_what_it_is(name: str) -> None:
    doc = ast.get_docstring(_tree(name))
    assert doc and len(doc.split()) >= 12, f"{name}/__init__.py needs a one-paragraph docstring"


def test_the_rules_catch_a_circle_and_an_upward_import() -> None:
    """The checks can fail: a made-up circle is found and an upward arrow is not allowed."""
    assert _cycles({"x": {"y"}, "y": {"x"}}) == [["x", "y"]]
    assert "scenario" not in ALLOWED["design"] and "viz" not in ALLOWED["simulation"]
    assert "plant" not in ALLOWED["controllers"] and "controllers" not in ALLOWED["plant"]


# Modules being split right now by another change; remove an entry once it is done.
PENDING_SPLIT: dict[str, str] = {}


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(m, marks=pytest.mark.xfail(reason=PENDING_SPLIT[m]))
        if m in PENDING_SPLIT
        else m
        for m in sorted(_modules())
    ],
)
def test_module_under_500_lines(name: str) -> None:
    lines = len(_modules()[name].read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_LINES, f"{name} has {lines} lines; split it by concept"


@pytest.mark.parametrize("name", MATHS)
def test_maths_modules_import_no_application_code(name: str) -> None:
    outside = {_part(m) for m in _imports(f"ptc_ndof.laws.{name}", lazy=True)} - {"laws"}
    assert outside <= _TOOLING | {"numerics"}


def test_result_does_not_import_the_viewer() -> None:
    imported = _imports("ptc_ndof.simulation.result", lazy=True)
    assert not {m for m in imported if m.startswith("ptc_ndof.viz")}


def test_exceptions_and_warnings_live_in_errors() -> None:
    known = _errors_module_classes()
    outside = []
    for name in _modules():
        if name == "ptc_ndof.errors":
            continue
        for node in ast.walk(_tree(name)):
            # A private control-flow signal caught in its own module is not a library error.
            if (
                isinstance(node, ast.ClassDef)
                and _is_exception_class(node, known)
                and not node.name.startswith("_")
            ):
                outside.append(f"{name}.{node.name}")
    assert outside == []


def test_one_name_per_error() -> None:
    """errors.py binds each exception class once (no ``Alias = SomeError`` assignments)."""
    known = _errors_module_classes()
    aliases = [
        t.id
        for n in _tree("ptc_ndof.errors").body
        if isinstance(n, ast.Assign) and isinstance(n.value, ast.Name) and n.value.id in known
        for t in n.targets
        if isinstance(t, ast.Name)
    ]
    assert aliases == []
    assert "ReferenceError_" not in known
