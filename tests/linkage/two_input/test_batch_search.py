"""The batched searches are scipy's scalar algorithms step for step (``batch_search``).

Given the same function values, :func:`brent_root` must return scipy's ``brentq`` root and
:func:`brent_minimum` scipy's bounded minimiser's ``x`` and ``fun`` bit for bit (the ports
make the same floating-point operations in the same order), with the same number of
evaluations; run together, each search sees only its own function.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from hymac.linkage.two_input.batch_search import (brent_minimum, brent_root, interpolated_minimum,
                                                  interpolated_root, run_together)

ROOTS = [  # (f, a, b): smooth, flat, steep, a root at an end, polynomial of odd order
    (lambda x: math.sin(3.0 * x) - 0.2, 0.0, 0.9),
    (lambda x: (x - 0.3) ** 3, 0.0, 1.0),
    (lambda x: math.tanh(50.0 * (x - 0.71)), 0.5, 1.0),
    (lambda x: x * x - 2.0, 0.0, 2.0),
    (lambda x: math.exp(x) - 1.0, 0.0, 1.0),
    (lambda x: 1e-9 * (x - 1e-4), -1e-3, 2e-3),
]
MINIMA = [  # (f, a, b, objective)
    (lambda x: math.cos(x), 2.0, 4.5, None),
    (lambda x: (x - 0.37) ** 2 + 0.358, 0.0, 1.0, None),
    (lambda x: math.sin(x) - 0.1, -0.5, 0.5, abs),
    (lambda x: x ** 4 - x, -1.0, 2.0, None),
    (lambda x: 2.0 + math.sin(40.0 * x), 0.0, 0.1, lambda v: -abs(v)),
    (lambda x: x, 0.0, 1.0, None),                       # the minimum at an end
]


def _scalar(gen, f, rounds=False):
    """Drive one search alone; its result and its number of evaluations (``rounds``: of
    the times it asked)."""
    count = asks = 0
    try:
        xs = next(gen)
        while True:
            count += len(xs)
            asks += 1
            xs = gen.send([f(x) for x in xs])
    except StopIteration as stop:
        return stop.value, asks if rounds else count


@pytest.mark.parametrize("k", range(len(ROOTS)))
def test_root_is_brentqs_bit_for_bit(k):
    f, a, b = ROOTS[k]
    for xtol in (2e-12, 1e-10 * (b - a), 1e-3):
        want, r = brentq(f, a, b, xtol=xtol, full_output=True)
        got, n = _scalar(brent_root(a, b, xtol), f)
        assert got == want
        assert n == r.function_calls


def test_root_without_a_sign_change_is_none():
    assert _scalar(brent_root(0.0, 1.0, 1e-12), lambda x: x + 1.0)[0] is None
    assert _scalar(brent_root(0.0, 1.0, 1e-12), lambda x: math.nan)[0] is None
    assert _scalar(brent_root(0.0, 1.0, 1e-12, fa=0.0, fb=1.0), lambda x: 1 / 0)[0] == 0.0


@pytest.mark.parametrize("k", range(len(MINIMA)))
def test_minimum_is_minimize_scalar_bounded_bit_for_bit(k):
    f, a, b, obj = MINIMA[k]
    g = f if obj is None else (lambda x: obj(f(x)))
    for xatol in (1e-5, 1e-10 * (b - a)):
        r = minimize_scalar(g, bounds=(a, b), method="bounded", options={"xatol": xatol})
        (x, raw, fun, ok), n = _scalar(brent_minimum(a, b, xatol, obj), f)
        assert (x, fun, ok) == (float(r.x), float(r.fun), bool(r.success))
        assert raw == f(x) and n == r.nfev


def test_searches_run_together_see_their_own_functions():
    funcs = {("root", i): ROOTS[i][0] for i in range(len(ROOTS))}
    funcs.update({("min", i): MINIMA[i][0] for i in range(len(MINIMA))})
    searches = [(("root", i), brent_root(a, b, 1e-9)) for i, (_, a, b) in enumerate(ROOTS)]
    searches += [(("min", i), brent_minimum(a, b, 1e-10, o))
                 for i, (_, a, b, o) in enumerate(MINIMA)]
    rounds = []

    def evaluate(keys, x):
        rounds.append(len(x))
        return np.array([funcs[k](v) for k, v in zip(keys, x)])

    got = run_together(searches, evaluate)
    for i, (f, a, b) in enumerate(ROOTS):
        assert got[i] == brentq(f, a, b, xtol=1e-9)
    for i, (f, a, b, o) in enumerate(MINIMA):
        g = f if o is None else (lambda x, f=f, o=o: o(f(x)))
        r = minimize_scalar(g, bounds=(a, b), method="bounded", options={"xatol": 1e-10})
        assert got[len(ROOTS) + i][0] == r.x
    # as many rounds as the longest search's steps, each holding every unfinished search
    longest = max([_scalar(brent_minimum(a, b, 1e-10, o), f, True)[1] for f, a, b, o in MINIMA]
                  + [_scalar(brent_root(a, b, 1e-9), f, True)[1] for f, a, b in ROOTS])
    assert len(rounds) == longest and rounds[0] == 2 * len(ROOTS) + len(MINIMA)


# -- the interpolating searches: few rounds where f is smooth, Brent's guarantee where not

def _rounds(gen, f):
    """Drive one search; its result and how many rounds (batches of abscissae) it asked."""
    return _scalar(gen, f, rounds=True)


SMOOTH_ROOTS = [  # (f, a, b, root): a sample step of the examples' size and time scale
    (lambda t: math.sin(40.0 * t) - math.sin(40.0 * 0.3102), 0.3095, 0.3112, 0.3102),
    (lambda t: math.exp(t) - math.exp(1e-3), 0.0, 1.7e-3, 1e-3),
    (lambda t: (t - 0.1) * (1.0 + 30.0 * t * t), 0.0995, 0.1007, 0.1),
]


@pytest.mark.parametrize("k", range(len(SMOOTH_ROOTS)))
def test_interpolated_root_takes_two_rounds_to_brents_tolerance(k):
    f, a, b, root = SMOOTH_ROOTS[k]
    xtol = 1e-10 * (b - a)                     # singularity.REFINE_XTOL of a sample step
    got, rounds = _rounds(interpolated_root(a, b, xtol), f)
    assert rounds == 2
    # the sign change across the probes proves the root within delta = (xtol + rtol x) / 2;
    # the functions' own round-off (~1e-16 / |f'|) is far below
    assert abs(got - root) <= 0.5 * (xtol + 4 * np.finfo(float).eps * root) + 1e-15


def test_interpolated_root_falls_back_to_brent_where_f_is_not_smooth():
    # a step-like measure (not resolved by 9 points): Brent's from the narrowest bracket
    f = lambda t: math.tanh(2e4 * (t - 0.3001))          # noqa: E731
    got, rounds = _rounds(interpolated_root(0.3, 0.302, 1e-13), f)
    assert abs(got - 0.3001) < 1e-13 and rounds > 2
    # no sign change, a non-finite end: None, as brent_root
    assert _rounds(interpolated_root(0.0, 1.0, 1e-12), lambda t: t + 1.0)[0] is None
    assert _rounds(interpolated_root(0.0, 1.0, 1e-12),
                   lambda t: math.nan if t == 1.0 else t - 0.5)[0] is None


SMOOTH_MINIMA = [  # (f, a, b, objective, x*, objective at x*)
    (lambda t: 0.5 + 3e2 * (t - 0.1074) ** 2 + 4e3 * (t - 0.1074) ** 3, 0.1060, 0.1093, abs,
     0.1074, 0.5),
    (lambda t: -0.4 + 0.1 * math.cos(60.0 * (t - 0.4993)), 0.4975, 0.5008, abs, 0.4993, 0.3),
    (lambda t: 2.0 + math.sin(40.0 * t), 0.035, 0.0435, lambda v: -abs(v),
     math.pi / 80.0, -3.0),                                # a peak, as singularity's
]


@pytest.mark.parametrize("k", range(len(SMOOTH_MINIMA)))
def test_interpolated_minimum_in_at_most_three_rounds(k):
    f, a, b, obj, x_min, v_min = SMOOTH_MINIMA[k]
    (x, raw, fun, ok), rounds = _rounds(interpolated_minimum(a, b, 1e-10 * (b - a), obj), f)
    assert ok and rounds <= 3
    assert raw == f(x) and fun == obj(raw)               # the function's value, evaluated
    # the value is f's at an evaluated abscissa, so never below the minimum; it is off by
    # f_tt / 2 (x - x*)^2: with |x - x*| < 1e-9 s that is < 1e-12 here (f_tt < 1e4)
    assert abs(x - x_min) < 1e-9
    assert v_min - 1e-15 <= fun <= v_min + 1e-13


def test_interpolated_minimum_of_a_kink():
    # |f| through a root between the samples: the root (the interpolant's), value ~0
    (x, raw, fun, ok), _ = _rounds(interpolated_minimum(0.0, 1.0, 1e-10, abs),
                                   lambda t: t - 0.3)
    assert ok and abs(x - 0.3) < 1e-12 and fun < 1e-12
    # a corner of f itself, not resolved by the interpolant: Brent's fallback, as accurate
    # as brent_minimum on the same bracket
    f = lambda t: 1.0 + abs(t - 0.37)                     # noqa: E731
    (x, raw, fun, ok), _ = _rounds(interpolated_minimum(0.2, 0.5, 1e-10), f)
    (xb, _, fb, _), _ = _rounds(brent_minimum(0.2, 0.5, 1e-10), f)
    assert ok and fun <= fb and abs(x - 0.37) <= abs(xb - 0.37) + 1e-15


def test_a_non_finite_iterate_is_no_root():
    # scipy raises there; the event keeps its samples' linear zero (singularity._Pending)
    f = lambda x: math.nan if 0.45 < x < 0.55 else x - 0.5       # noqa: E731
    assert _scalar(brent_root(0.0, 1.0, 1e-12), f)[0] is None
    assert _scalar(interpolated_root(0.0, 1.0, 1e-12), f)[0] is None
