"""`python/deorbit/_native.pyi` against the compiled module: the same public names both ways, the same
parameter names, kinds and defaults where the module's signatures can be read, the same class members and
exception bases."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest
from deorbit import _native

STUB = Path(_native.__file__).with_name("_native.pyi")
if not STUB.exists():  # an installed (not editable) package: the source tree's copy
    STUB = Path(__file__).resolve().parents[2] / "python" / "deorbit" / "_native.pyi"

EXCEPTION_MEMBERS = set(dir(Exception))


def stub_items(body: list[ast.stmt]) -> dict[str, ast.stmt]:
    items: dict[str, ast.stmt] = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            items[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            items[node.target.id] = node
        elif isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
            items[node.targets[0].id] = node
    return items


STUBS = stub_items(ast.parse(STUB.read_text(encoding="utf-8")).body)
TYPE_ALIASES = {k for k, v in STUBS.items() if isinstance(v, ast.AnnAssign) and "TypeAlias" in ast.unparse(v)}


def public(names) -> set[str]:
    return {n for n in names if not n.startswith("_")}


def stub_parameters(fn: ast.FunctionDef, method: bool = False) -> list[tuple[str, str, bool]]:
    """(name, kind, has default) of a stub function, `self` left out."""
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [False] * (len(positional) - len(a.defaults)) + [True] * len(a.defaults)
    out = [(p.name if hasattr(p, "name") else p.arg, "positional", d) for p, d in zip(positional, defaults)]
    out += [(p.arg, "keyword", d is not None) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    return out[1:] if method else out


def module_parameters(obj) -> list[tuple[str, str, bool]] | None:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    kinds = {inspect.Parameter.KEYWORD_ONLY: "keyword"}
    return [
        (p.name, kinds.get(p.kind, "positional"), p.default is not inspect.Parameter.empty)
        for p in sig.parameters.values()
        if p.name != "self"
    ]


def test_every_public_name_is_in_the_stub_and_back():
    module = public(dir(_native)) | {"__version__"}
    stub = {n for n in STUBS if n not in TYPE_ALIASES and (not n.startswith("_") or n == "__version__")}
    assert sorted(module - stub) == [], "in _native but not in _native.pyi"
    assert sorted(stub - module) == [], "in _native.pyi but not in _native"


FUNCTIONS = sorted(k for k, v in STUBS.items() if isinstance(v, ast.FunctionDef) and hasattr(_native, k))


@pytest.mark.parametrize("name", FUNCTIONS)
def test_function_parameters_match(name):
    got = module_parameters(getattr(_native, name))
    assert got is not None, f"_native.{name} has no readable signature"
    assert stub_parameters(STUBS[name]) == got


CLASSES = sorted(k for k, v in STUBS.items() if isinstance(v, ast.ClassDef) and hasattr(_native, k))


@pytest.mark.parametrize("name", CLASSES)
def test_class_members_match(name):
    cls, node = getattr(_native, name), STUBS[name]
    members = stub_items(node.body)
    if issubclass(cls, BaseException):
        bases = [ast.unparse(b) for b in node.bases]
        assert bases == [cls.__base__.__name__], f"{name} derives from {cls.__base__.__name__}"
        assert public(dir(cls)) - EXCEPTION_MEMBERS == public(members)
        return
    assert public(dir(cls)) == public(members), f"members of {name}"
    init = members.get("__init__")
    got = module_parameters(cls)
    if init is None:
        assert got is None, f"{name} can be constructed but the stub has no __init__"
    else:
        assert got is not None and stub_parameters(init, method=True) == got, f"{name}.__init__"
    for member, stub in members.items():
        if isinstance(stub, ast.FunctionDef) and not member.startswith("_"):
            is_property = any(ast.unparse(d) == "property" for d in stub.decorator_list)
            attr = inspect.getattr_static(cls, member)
            if is_property:
                assert not callable(attr), f"{name}.{member} is a method, the stub says property"
                continue
            got = module_parameters(getattr(cls, member))
            assert got is not None and stub_parameters(stub, method=True) == got, f"{name}.{member}"


def test_the_check_sees_a_missing_stub():
    fake = {**STUBS}
    fake.pop("p1_simulate")
    assert "p1_simulate" in public(dir(_native)) - set(fake)
    assert stub_parameters(ast.parse("def f(a, b=..., *, c): ...").body[0]) == [
        ("a", "positional", False),
        ("b", "positional", True),
        ("c", "keyword", False),
    ]
