"""Every public callable of hymac.bondgraph is documented, and names each of its arguments."""

from __future__ import annotations

import importlib
import inspect

import pytest

MODULES = ["api", "causality", "crosscheck", "draw", "elements", "equations", "expressions", "graph", "layout", "rig",
           "lagrange", "linear", "models", "ordering", "printing", "simulate", "toml_io"]


def _public():
    for mod_name in MODULES:
        mod = importlib.import_module(f"hymac.bondgraph.{mod_name}")
        assert mod.__doc__ and mod.__doc__.strip(), mod_name
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{mod_name}.{name}", obj


@pytest.mark.parametrize("name, obj", list(_public()), ids=lambda v: v if isinstance(v, str) else "")
def test_documented(name, obj):
    doc = inspect.getdoc(obj)
    assert doc and len(doc) > 20, f"{name} has no docstring"
    if inspect.isfunction(obj):
        for p in inspect.signature(obj).parameters.values():
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or p.name.startswith("_"):
                continue
            assert p.name in doc, f"{name}: argument {p.name!r} not documented"
