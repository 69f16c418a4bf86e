"""Every public callable of hymac.motion (and every public method of its classes) has a
docstring that documents each of its arguments, numpydoc style."""

from __future__ import annotations

import inspect
import re

import pytest

import hymac.motion as motion


def _public_callables():
    for name in motion.__all__:
        obj = getattr(motion, name)
        if inspect.isclass(obj):
            yield name, obj, obj
            for attr, member in vars(obj).items():
                if not attr.startswith("_") and callable(getattr(obj, attr)):
                    yield f"{name}.{attr}", getattr(obj, attr), member
        elif callable(obj):
            yield name, obj, obj


def _documented(doc: str, param: str) -> bool:
    # "param : type", or a grouped "a, b, c : type" entry, or "param, other" in a list
    return re.search(rf"^\s*(\w+, )*{param}(, \w+)*( :|$)", doc, re.MULTILINE) is not None


CASES = list(_public_callables())


@pytest.mark.parametrize("qualname, obj, raw", CASES, ids=[c[0] for c in CASES])
def test_every_argument_is_documented(qualname, obj, raw):
    doc = inspect.getdoc(obj) or ""
    assert doc, f"{qualname} has no docstring"
    try:
        params = inspect.signature(obj).parameters
    except (TypeError, ValueError):
        return
    missing = [p for p in params if p not in ("self", "cls") and not _documented(doc, p)]
    # "Parameters and returns as :func:`cycloidal`" documents by reference
    if missing and "as :func:`cycloidal`" in doc:
        missing = [p for p in missing if p not in ("u", "snap")]
    if missing and "As :meth:`from_knots`" in doc:
        missing = [p for p in missing if p not in ("period", "name")]
    assert not missing, f"{qualname}: undocumented {missing}"


def test_the_docstring_check_can_fail():
    def f(alpha, beta):
        """Parameters
        ----------
        alpha : float
            Something. [m]
        """
    assert _documented(inspect.getdoc(f), "alpha") and not _documented(inspect.getdoc(f), "beta")
