"""Every public function and method of the linkage package documents its arguments
(numpydoc) and units in square brackets."""

import inspect

import pytest

import hymac.linkage as pkg
from hymac.linkage import finite_difference, inertia, inverse, kinematics

FUNCTIONS = [getattr(m, n) for m in (kinematics, inertia, inverse, finite_difference) for n in m.__all__
             if inspect.isfunction(getattr(m, n))]
METHODS = [getattr(pkg.SliderCrank, n) for n in dir(pkg.SliderCrank)
           if not n.startswith("_") and inspect.isfunction(getattr(pkg.SliderCrank, n))]


@pytest.mark.parametrize("fn", FUNCTIONS + METHODS, ids=lambda f: f.__qualname__)
def test_documented(fn):
    doc = inspect.getdoc(fn) or ""
    assert doc, fn.__qualname__
    assert "[" in doc and "]" in doc, f"{fn.__qualname__}: no unit in square brackets"
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    if len(params) > 1 or fn in FUNCTIONS:
        missing = [p for p in params if p not in doc]
        assert not missing, f"{fn.__qualname__}: undocumented {missing}"


def test_public_names():
    assert set(pkg.__all__) == {"Linkage", "CrankMotion", "CrankTorque", "DeadCentreEvent", "SliderCrank",
                                "LumpedInertia", "LinkInertia", "inertia_kernel", "lumped_inertia_kernel",
                                "KERNEL_PARAMETERS"}
    for name in pkg.__all__:
        assert getattr(pkg, name).__doc__ if name != "KERNEL_PARAMETERS" else True


def test_docstring_examples_run():
    import doctest

    from hymac.linkage import slider_crank

    res = doctest.testmod(slider_crank)
    assert res.attempted > 0 and res.failed == 0
