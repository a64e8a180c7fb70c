"""The type stubs (_dsmc.pyi) describe the compiled module. ``python -m mypy.stubtest dsmc._dsmc``
(run by tests/run_all.sh) checks every name, member and parameter against the module; what it
cannot see is the keywords behind ``Controller(**settings)`` and ``reconfigure(**settings)``,
checked here against the binding's own list."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import dsmc

STUB = Path(dsmc.__file__).with_name("_dsmc.pyi")


def stub_keywords(class_name: str, method: str) -> list[list[str]]:
    """The keyword-only parameters of each definition (each overload) of `method` in the stub."""
    (cls,) = [n for n in ast.parse(STUB.read_text()).body if isinstance(n, ast.ClassDef) and n.name == class_name]
    return [[a.arg for a in f.args.kwonlyargs] for f in cls.body if isinstance(f, ast.FunctionDef) and f.name == method]


def accepted_keywords(call) -> list[str]:
    """The keywords a callable with **settings accepts, in order, from the message it gives an
    unknown one ("the settings are gains, terminal_time, ...")."""
    with pytest.raises(dsmc.DsmcTypeError, match="the settings are") as info:
        call(__probe__=1.0)
    return [name for name in str(info.value).split("the settings are ", 1)[1].split(", ") if name != "gains"]


def test_stubs_ship_with_the_package():
    assert STUB.is_file() and STUB.with_name("py.typed").is_file()


def test_the_stub_names_every_keyword_controller_takes():
    """Both overloads of Controller (scalar and N channels) and reconfigure name the binding's
    keywords, which must be the study options' too."""
    from dsmc.studies.common import CONTROLLER_KEYWORDS

    keywords = accepted_keywords(dsmc.Controller)
    assert keywords == accepted_keywords(dsmc.Controller().reconfigure) == list(CONTROLLER_KEYWORDS)
    overloads = stub_keywords("Controller", "__new__")
    assert len(overloads) == 2 and all(names == ["channels", *keywords] for names in overloads)
    assert stub_keywords("Controller", "reconfigure") == [keywords]
