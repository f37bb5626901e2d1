"""The hand-written stub ``_native.pyi`` matches the native module exactly."""

from __future__ import annotations

import ast
from pathlib import Path

import colavgym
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
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            }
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


def test_every_method_of_the_native_class_is_in_the_stub_and_back() -> None:
    _, members = _stub_names()
    native = {
        n for n in dir(_native.NativeVecEnv) if not n.startswith("_") or n == "__init__"
    }
    stubbed = members["NativeVecEnv"]
    assert native - {"__init__"} == {n for n in stubbed if not n.startswith("_")}
    assert all(hasattr(_native.NativeVecEnv, n) for n in stubbed if n != "__init__")


def test_exception_classes_have_the_stubbed_bases() -> None:
    assert issubclass(_native.ColavError, Exception)
    assert issubclass(_native.InvalidInputError, _native.ColavError)
    assert issubclass(_native.InvalidInputError, ValueError)
    assert issubclass(_native.ConfigError, _native.InvalidInputError)
    assert colavgym.ConfigError is _native.ConfigError
