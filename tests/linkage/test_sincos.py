"""The kernels' shared sin/cos (hymac.linkage._sincos) against 50-digit mpmath values."""

import math

import mpmath
import numpy as np
import pytest

from hymac.linkage._sincos import TABLE_SIZE, sincos


def _ulp_errors(xs, pairs=None):
    """The largest error of ``pairs`` (default ``sincos`` at ``xs``) in units of the last
    place."""
    pairs = [sincos(float(x)) for x in xs] if pairs is None else pairs
    worst = 0.0
    for x, (s, c) in zip(xs, pairs):
        with mpmath.workdps(50):
            es, ec = mpmath.sin(mpmath.mpf(float(x))), mpmath.cos(mpmath.mpf(float(x)))
        for got, exact in ((s, es), (c, ec)):
            # error in units of the last place of a result of magnitude max(|exact|, 2^-10)
            # (near a zero of sin or cos the absolute error is what matters)
            scale = math.ulp(max(abs(float(exact)), 2.0 ** -10))
            worst = max(worst, float(abs(mpmath.mpf(float(got)) - exact)) / scale)
    return worst


@pytest.mark.parametrize("span", [1.0, 2 * math.pi, 100.0, 1e4, 1.3e7, 1e10, 9e13])
def test_within_two_ulp_of_the_exact_values(span):
    xs = np.random.default_rng(7).uniform(-span, span, 3000)
    assert _ulp_errors(xs) <= 2.0


def test_table_points_quadrants_and_interval_edges():
    step = 2 * math.pi / TABLE_SIZE
    xs = [k * step for k in range(-300, 600)] + [(k + 0.5) * step for k in range(-300, 600)]
    xs += [0.0, -0.0, math.pi / 2, math.pi, 1.5 * math.pi, 2 * math.pi, 1e-300, -1e-300]
    assert _ulp_errors(xs) <= 2.0
    assert sincos(0.0) == (0.0, 1.0)


def test_non_finite_and_unresolvable_angles_give_nan():
    for x in (math.inf, -math.inf, math.nan, 2e14, -1e300):
        s, c = sincos(x)
        assert math.isnan(s) and math.isnan(c)


def test_python_and_compiled_give_the_same_bits():
    """The numpy twin of the engine calls the kernels' Python functions."""
    for x in np.random.default_rng(3).uniform(-50.0, 50.0, 500):
        assert sincos.py_func(float(x)) == sincos(float(x))


@pytest.mark.parametrize("span", [20.0, 1e4, 9e13])
def test_the_reduction_survives_a_fast_math_caller(span):
    """The kernels inline sincos into code compiled with fast-math reassociation
    (``compiled._FAST``), which folded the former three-part reduction into one product:
    an absolute error of up to |k| half-units of the step's last place (1.4e-15 at 20 rad,
    the cranks' angles after three turns); on that form this test measured 2.5e3, 1.5e6
    and 1.3e16 units (at 20, 1e4, 9e13 rad; the units of a result of at least 2^-10, so
    more near a zero).  The reduction is emitted with its own flags: within 2 units in
    such a caller too."""
    import numba

    from hymac.linkage.two_input.compiled import _FAST

    @numba.njit(fastmath=_FAST, error_model="numpy")
    def fast(xs):
        out = np.empty((xs.shape[0], 2))
        for i in range(xs.shape[0]):
            out[i, 0], out[i, 1] = sincos(xs[i])
        return out

    xs = np.random.default_rng(11).uniform(-span, span, 2000)
    assert _ulp_errors(xs, fast(xs)) <= 2.0   # (the polynomial may be reassociated)
