"""docs/api.md is generated from the real signatures, and everything public is typed and documented."""

import inspect
from pathlib import Path

import simplan
from simplan import apidoc

DOCS = Path(__file__).resolve().parents[1] / "docs" / "api.md"


def test_api_page_matches_the_code():
    assert DOCS.read_text() == apidoc.render(), "docs/api.md is stale: python -m simplan.apidoc > docs/api.md"


def test_every_public_name_is_on_the_page_and_importable():
    documented = set(apidoc.FUNCTIONS) | set(apidoc.CLASSES)
    assert documented == set(simplan.__all__)
    for name in simplan.__all__:
        assert getattr(simplan, name) is not None


def _check_typed(name, fn):
    sig = inspect.signature(fn)
    assert inspect.getdoc(fn), f"{name}: no docstring"
    for p in sig.parameters.values():
        if p.name == "self" or p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
            continue
        assert p.annotation is not p.empty, f"{name}: parameter {p.name} has no type hint"
    assert sig.return_annotation is not sig.empty, f"{name}: no return type"


def test_public_functions_and_methods_have_type_hints_and_docstrings():
    for name in apidoc.FUNCTIONS:
        _check_typed(name, getattr(simplan, name))
    for cname in apidoc.CLASSES:
        cls = getattr(simplan, cname)
        assert inspect.getdoc(cls), f"{cname}: no docstring"
        for mname, member in apidoc.public_methods(cls):
            if isinstance(member, property):
                assert inspect.getdoc(member.fget), f"{cname}.{mname}: no docstring"
                assert "return" in member.fget.__annotations__, f"{cname}.{mname}: no return type"
            else:
                _check_typed(f"{cname}.{mname}", member)
