"""No import cycle between the modules of the colavgym package.

A pure scan of ``python_pkg/python/colavgym`` with :mod:`ast` (the extension is not
needed): every ``import`` and ``from ... import`` of a colavgym module counts, at module
level and inside functions alike, so a deferred import cannot hide a cycle. Importing a
submodule runs its parent package's ``__init__`` first; that implicit step is not an
edge (it is how every package with submodules works), only what a module names is.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2] / "python_pkg" / "python"
PACKAGE = "colavgym"


def _modules() -> dict[str, Path]:
    """Dotted name → file of every module of the package (the extension ``_native`` by
    its stub ``_native.pyi``: a module, with no import of the package's own)."""
    out = {}
    paths = (ROOT / PACKAGE).rglob("*.py")
    stubs = (ROOT / PACKAGE).rglob("*.pyi")
    for path in sorted(
        [*paths, *(p for p in stubs if not p.with_suffix(".py").exists())]
    ):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules that ``name`` imports anywhere in its file."""
    is_package = path.name == "__init__.py"
    base = name.split(".") if is_package else name.split(".")[:-1]
    found: set[str] = set()
    if path.suffix == ".pyi":
        return found
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name in modules)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[: len(base) - node.level + 1]
                target = ".".join(anchor + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            subs = [f"{target}.{a.name}" for a in node.names]
            found.update(s for s in subs if s in modules)
            # `from P import name` where name is not a module reads P itself.
            if target in modules and any(s not in modules for s in subs):
                found.add(target)
    found.discard(name)
    return found


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as ``[a, b, ..., a]``, or None."""
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def import_graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def test_the_scan_finds_the_package_and_its_imports() -> None:
    graph = import_graph()
    assert "colavgym.cli.throughput" in graph["colavgym.cli._commands"]
    assert "colavgym._numpy_plant" in graph["colavgym.cli.throughput"]


def test_find_cycle_names_a_cycle() -> None:
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_between_the_package_modules() -> None:
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])
