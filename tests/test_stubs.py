"""The type stubs (_dsmc.pyi) describe the compiled module: the same names, the same members,
the same parameters, so that type checkers and editors tell users the truth."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

import dsmc
from dsmc import _dsmc

STUB = Path(dsmc.__file__).with_name("_dsmc.pyi")


def stub_tree():
    return ast.parse(STUB.read_text())


def stub_parameters(function: ast.FunctionDef) -> list[tuple[str, bool, object]]:
    """(name, keyword-only, default) of each parameter; the default as a literal, or ... when
    the stub writes ... (or gives none)."""
    args = function.args
    positional = args.posonlyargs + args.args
    defaults = [None] * (len(positional) - len(args.defaults)) + list(args.defaults)
    out = [(a.arg, False, d) for a, d in zip(positional, defaults)]
    out += [(a.arg, True, d) for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    literal = lambda d: inspect.Parameter.empty if d is None else ast.literal_eval(d)  # noqa: E731
    return [(name, kw, literal(d)) for name, kw, d in out if name != "self"]


def accepted_keywords(call) -> list[tuple[str, bool, object]]:
    """The keywords a callable with **settings accepts, in order, from the message it gives an
    unknown one ("the settings are gains, terminal_time, ..."), as keyword-only parameters whose
    default the stub must elide."""
    with pytest.raises(dsmc.DsmcTypeError, match="the settings are") as info:
        call(__probe__=1.0)
    names = str(info.value).split("the settings are ", 1)[1].split(", ")
    return [(name, True, ...) for name in names if name != "gains"]


def runtime_parameters(obj, stub, settings=None) -> list[tuple[str, bool, object]]:
    """The same, from the runtime signature; a default the stub elides (...) is not compared.
    A **settings parameter stands for the keywords ``settings`` (a callable) accepts."""
    parameters = [p for p in inspect.signature(obj).parameters.values() if p.name != "self"]
    out = []
    for p, (_, _, stub_default) in zip(parameters, stub + [(None, None, None)] * len(parameters)):
        if p.kind is inspect.Parameter.VAR_KEYWORD:
            assert settings is not None, f"{obj} takes **{p.name}: say which keywords"
            out += accepted_keywords(settings)
            continue
        default = ... if stub_default is ... else p.default
        out.append((p.name, p.kind is inspect.Parameter.KEYWORD_ONLY, default))
    return out


def test_stubs_ship_with_the_package():
    assert STUB.is_file() and STUB.with_name("py.typed").is_file()


def test_stub_names_are_the_module_names():
    tree = stub_tree()
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    runtime = {n for n in dir(_dsmc) if not n.startswith("_")}
    assert stubbed == runtime


def classes():
    return [n for n in stub_tree().body if isinstance(n, ast.ClassDef)]


@pytest.mark.parametrize("node", classes(), ids=lambda n: n.name)
def test_stub_class_members_and_parameters_match(node):
    cls = getattr(_dsmc, node.name)
    methods = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
    public = {n for n in methods if not n.startswith("_") or n in ("__init__", "__call__", "__len__")}
    runtime = {n for n in vars(cls) if not n.startswith("_")}
    if "__call__" in vars(cls):
        runtime.add("__call__")
    if "__len__" in vars(cls):
        runtime.add("__len__")
    if cls.__text_signature__ is not None:  # pyo3 gives a signature to classes with a constructor
        runtime.add("__init__")
    assert public == runtime
    for name in public - {"__len__", "__call__"}:
        method = methods[name]
        decorators = {d.id for d in method.decorator_list if isinstance(d, ast.Name)}
        if "property" in decorators:
            assert isinstance(vars(cls)[name], property) or hasattr(vars(cls)[name], "__get__"), name
            continue
        target = cls if name == "__init__" else getattr(cls, name)
        stub = stub_parameters(method)
        settings = cls if name == "__init__" else lambda **kw: getattr(cls(), name)(**kw)
        assert stub == runtime_parameters(target, stub, settings), f"{node.name}.{name}"


@pytest.mark.parametrize("name", ["simulate", "metrics", "sweep_local"])
def test_function_parameters_match(name):
    (node,) = [n for n in stub_tree().body if isinstance(n, ast.FunctionDef) and n.name == name]
    stub = stub_parameters(node)
    assert stub == runtime_parameters(getattr(_dsmc, name), stub)


def test_the_stub_names_every_keyword_controller_takes():
    """Controller(**settings) and reconfigure(**settings) are checked against the binding's own
    list of keywords (the message of an unknown one), which must be the study options' too."""
    from dsmc.studies.common import CONTROLLER_KEYWORDS

    assert [name for name, _, _ in accepted_keywords(dsmc.Controller)] == list(CONTROLLER_KEYWORDS)
    assert [name for name, _, _ in accepted_keywords(dsmc.Controller().reconfigure)] == list(CONTROLLER_KEYWORDS)
