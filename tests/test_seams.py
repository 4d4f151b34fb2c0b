"""Seams of the package: no import cycles, and a pipeline that knows no built-in plugin by name."""

from __future__ import annotations

import ast
from pathlib import Path


PACKAGE = Path(__file__).resolve().parents[1] / "gsi_assess"

def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(path: Path, modules: set[str]) -> set[str]:
    """Modules of the package that ``path`` imports anywhere (at import time or inside functions), except
    under ``if TYPE_CHECKING:`` and inside the root package's lazy ``__getattr__`` (which runs only after
    the package has finished importing, so it cannot close a cycle)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            skip.update(id(n) for stmt in node.body for n in ast.walk(stmt))
        if name == "gsi_assess" and isinstance(node, ast.FunctionDef) and node.name == "__getattr__":
            skip.update(id(n) for n in ast.walk(node))
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            targets = [f"{stem}.{alias.name}" for alias in node.names] + [stem]
        else:
            continue
        for target in targets:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def import_graph() -> dict[str, set[str]]:
    """Every module of the package → the package modules it imports."""
    paths = sorted(PACKAGE.rglob("*.py"))
    modules = {_module_name(p) for p in paths}
    graph = {_module_name(p): _imports(p, modules) for p in paths}
    # Importing a.b.c first imports a and a.b: a package importing its own submodule closes no cycle by
    # itself, so edges from a package to the modules inside it stay, edges upward are implied by Python.
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_sees_lazy_imports():
    graph = import_graph()
    assert "gsi_assess.search.grid" in graph["gsi_assess.builtins.searches"]  # imported inside a function
    assert "gsi_assess.contract" in graph["gsi_assess.plugins"]


def test_no_import_cycles_among_the_package_modules():
    found = cycles(import_graph())
    assert not found, f"import cycles: {found}"


def _builtin_names() -> set[str]:
    from gsi_assess.contract import KINDS
    from gsi_assess.plugins import build_registry

    registry = build_registry(load_entry_points=False)
    return {e.name for k in KINDS for e in registry.entries(k.key) if e.provider.builtin}


def test_the_pipeline_names_no_builtin_plugin():
    source = (PACKAGE / "pipeline.py").read_text(encoding="utf-8")
    tree = ast.parse(source)
    names = _builtin_names()
    assert {"csv", "gsi_logic", "speed_thresholds", "pdf", "quadratic"} <= names  # the test can see them
    offending = []
    modes = {id(k.value) for node in ast.walk(tree) if isinstance(node, ast.Call) for k in node.keywords
             if k.arg == "mode"}  # model_dump(mode="json") is pydantic's, not the json writer
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            module = getattr(node, "module", None) or ""
            if "builtins" in module.split(".") or any("builtins" in a.name.split(".") for a in node.names):
                offending.append(f"line {node.lineno}: imports a built-in plugin module")
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in names \
                and id(node) not in modes:
            offending.append(f"line {node.lineno}: names {node.value!r}")
    assert not offending, offending


def test_every_public_name_resolves_and_is_documented():
    import gsi_assess

    for name in gsi_assess.__all__:
        value = getattr(gsi_assess, name)
        if callable(value) and name not in ("hookimpl",):
            assert (getattr(value, "__doc__", None) or "").strip(), f"gsi_assess.{name} has no docstring"


def test_importing_the_package_loads_nothing_heavy():
    import subprocess
    import sys

    code = ("import sys, gsi_assess; heavy = [m for m in ('numpy', 'pydantic', 'scipy', 'matplotlib') "
            "if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_package_declares_its_types():
    assert (PACKAGE / "py.typed").is_file()


def test_all_lists_exactly_the_public_names():
    import gsi_assess

    assert set(gsi_assess.__all__) == {"PROJECT_NAME", "__version__", "hookimpl", *gsi_assess._EXPORTS}
