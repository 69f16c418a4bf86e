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

from hymac.linkage.two_input.batch_search import brent_minimum, brent_root, run_together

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
