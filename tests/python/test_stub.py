"""The hand-written stub ``_native.pyi`` matches the native module exactly."""

from __future__ import annotations

import ast
from pathlib import Path

import colavgym
import pytest
from colavgym import _native

STUB = Path(colavgym.__file__).with_name("_native.pyi")


def _stub_names() -> tuple[set[str], dict[str, set[str]]]:
    tree = ast.parse(STUB.read_text())
    names: set[str] = set()
    members: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            # A class's members include those of its stubbed bases (defined above it).
            inherited = [
                members[b.id]
                for b in node.bases
                if isinstance(b, ast.Name) and b.id in members
            ]
            members[node.name] = set().union(
                {n.name for n in node.body if isinstance(n, ast.FunctionDef)},
                *inherited,
            )
    return names, members


def _public(names: set[str]) -> set[str]:
    return {n for n in names if not n.startswith("_") or n == "__version__"}


def test_every_module_name_is_in_the_stub_and_back() -> None:
    stub, _ = _stub_names()
    module = {n for n in dir(_native) if not n.startswith("__") or n == "__version__"}
    module -= {"__all__"}
    assert _public(module) == _public(stub)
    # Private helpers that are stubbed must exist too.
    assert {n for n in stub if n.startswith("_") and n != "__version__"} <= set(
        dir(_native)
    )


@pytest.mark.parametrize("name", ["NativeVecEnv", "NativeMultiAgentVecEnv"])
def test_every_method_of_the_native_class_is_in_the_stub_and_back(name: str) -> None:
    _, members = _stub_names()
    cls = getattr(_native, name)
    native = {n for n in dir(cls) if not n.startswith("_") or n == "__init__"}
    stubbed = members[name]
    assert native - {"__init__"} == {n for n in stubbed if not n.startswith("_")}
    assert all(hasattr(cls, n) for n in stubbed if n != "__init__")


def test_the_stubbed_base_is_the_runtime_base() -> None:
    # The shared methods are stubbed once, on the class both envs derive from at run time.
    for cls in (_native.NativeVecEnv, _native.NativeMultiAgentVecEnv):
        assert cls.__mro__[1:] == (_native._NativeBatch, object)
    _, members = _stub_names()
    shared = {n for n in dir(_native._NativeBatch) if not n.startswith("_")}
    assert shared == {n for n in members["_NativeBatch"] if not n.startswith("_")}


def test_exception_classes_have_the_stubbed_bases() -> None:
    assert issubclass(_native.ColavError, Exception)
    assert issubclass(_native.InvalidInputError, _native.ColavError)
    assert issubclass(_native.InvalidInputError, ValueError)
    assert issubclass(_native.ConfigError, _native.InvalidInputError)
    assert colavgym.ConfigError is _native.ConfigError
