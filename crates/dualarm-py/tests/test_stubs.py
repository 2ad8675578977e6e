"""The type stubs (`_dualarm.pyi`) describe the module as it is: every public name, every member of
every class, every parameter name and default, every exception's base."""

import ast
import inspect
from pathlib import Path

import pytest

import dualarm
from dualarm import _dualarm

STUB = Path(dualarm.__file__).with_name("_dualarm.pyi")
TREE = ast.parse(STUB.read_text())
CLASSES = {n.name: n for n in TREE.body if isinstance(n, ast.ClassDef)}
FUNCTIONS = {n.name: n for n in TREE.body if isinstance(n, ast.FunctionDef)}


def stub_parameters(node):
    """[(name, default source or None)] of a stub function, without self."""
    args = node.args.args
    defaults = [None] * (len(args) - len(node.args.defaults)) + list(node.args.defaults)
    pairs = list(zip(args, defaults)) + list(zip(node.args.kwonlyargs, node.args.kw_defaults))
    return [(a.arg, None if d is None else ast.unparse(d)) for a, d in pairs if a.arg != "self"]


def runtime_parameters(obj):
    return [
        (p.name, None if p.default is inspect.Parameter.empty else repr(p.default))
        for p in inspect.signature(obj).parameters.values()
        if p.name != "self"
    ]


def test_the_stub_ships_with_the_package_and_is_typed():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_every_public_name_has_a_stub():
    defined = set(CLASSES) | set(FUNCTIONS) | {
        n.target.id for n in TREE.body if isinstance(n, ast.AnnAssign)
    }
    assert set(dualarm.__all__) <= defined
    assert set(dualarm.__all__) == {n for n in dir(_dualarm) if not n.startswith("_")} | {
        "__version__"
    }


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_function_signatures_match(name):
    assert stub_parameters(FUNCTIONS[name]) == runtime_parameters(getattr(_dualarm, name))


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_class_members_match(name):
    runtime = getattr(_dualarm, name)
    node = CLASSES[name]
    bases = [ast.unparse(b) for b in node.bases]
    if issubclass(runtime, BaseException):
        assert bases == [runtime.__bases__[0].__name__]
        return
    stub_members = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
    runtime_members = {m for m in vars(runtime) if not m.startswith("_")}
    assert set(stub_members) - {"__init__"} == runtime_members
    for member, stub in stub_members.items():
        attribute = vars(runtime).get(member)
        is_property = any(ast.unparse(d) == "property" for d in stub.decorator_list)
        if member == "__init__":
            assert stub_parameters(stub) == runtime_parameters(runtime)
        elif is_property:
            assert inspect.isdatadescriptor(attribute), member
            assert attribute.__doc__, f"{name}.{member} has no docstring"
        else:
            assert stub_parameters(stub) == runtime_parameters(attribute), member
            assert attribute.__doc__, f"{name}.{member} has no docstring"
