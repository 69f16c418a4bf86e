"""The path's own equations solved in 60-digit arithmetic: the motion that keeps the
five-bar's point on the *spline through the points* exactly (issue 14, left open 7a).

:func:`true_solution` solves ``P(q1(t), q2) = X(s)`` for ``(q2, s)`` with mpmath at
:data:`DPS` digits: Newton's method from a given start, the five-bar's point in closed form
(:func:`point_mp`), its derivatives by central differences of steps ``1e-25`` (first) and
``1e-15`` rad (second, along ``(q1', q2')``) -- truncation and round-off ``~1e-30`` of the
values -- and the spline's from its piecewise polynomials, the coefficients exact as stored
(:func:`spline_mp`); the rates and accelerations from the same 2x2 systems as
:mod:`hymac.linkage.two_input.path`.  At 60 digits these hold to ``~1e-25`` of their size
down to ``1e-6`` of a passage core's width from the rank loss.

What it showed (test_path_bound.py): the spline's own motion is *not* crossable at a
finite acceleration through the bundled example's passages (two type-I, two where dP/dq
loses rank).  The points (12 digits) and the spline (its interpolation error, ~1e-10 m)
miss the curve that the servo's smooth swing traced by a little, and at a rank loss that
little turns the crossing into a sharp turn or a fold: at ``1e-2`` of the core's width
from the rank loss the acceleration departs from the smooth crossing by 33 to 3600
rad/s^2, growing like ``(delta / tau)^3`` (1.2e7 at ``1e-4`` at 281.76 ms); at ``1e-4`` the
angle is 1.3e-6 to 3.4e-6 rad off the fit's (59.23, 120.12 ms), and at 13.39 ms Newton's
method from the fit's finds no solution.  So the passage fits' figures are not those of
the spline; they are those of the smooth path the points sample, assumed crossable there
at a finite acceleration (:mod:`hymac.linkage.two_input.passage`).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np

from tests.linkage.two_input.mp_path import path_newton, path_rates, point_mp

__all__ = ["point_mp", "spline_mp", "true_solution", "DPS"]

#: Digits of the verification's arithmetic.
DPS = 60
#: Newton iterations at most; the start is within ``~1e-10`` of the solution (the fit's
#: gap from the path), quadratic convergence takes 4 or 5.
_NEWTON = 40


def _mp():
    return mpmath


def spline_mp(path, s, order: int = 0):
    """The path's spline (:class:`~hymac.linkage.two_input.path.ClosedPath`: its
    piecewise polynomials, coefficients exact as stored) or its ``order``-th derivative at
    the mpmath number ``s``, periodic. [m]"""
    mp = _mp()
    pp = path._spline
    x, c = pp.x, pp.c                       # c: (degree + 1, pieces, 2)
    x0, length = mp.mpf(float(x[0])), mp.mpf(float(x[-1])) - mp.mpf(float(x[0]))
    sw = x0 + mp.fmod(s - x0, length)
    if sw < x0:
        sw += length
    i = int(np.clip(np.searchsorted(x, float(sw), side="right") - 1, 0, c.shape[1] - 1))
    d = sw - mp.mpf(float(x[i]))
    deg = c.shape[0] - 1
    out = []
    for j in range(2):
        v = mp.mpf(0)
        for m in range(deg + 1 - order):
            k = deg - m                     # the power of (s - x_i) of coefficient m
            v += mp.mpf(float(c[m, i, j])) * mp.ff(k, order) * d ** (k - order)
        out.append(v)
    return out


class _Equations:
    """``P(q1, q2) - X(s)`` and its derivatives at :data:`DPS` digits."""

    def __init__(self, fb, path):
        mp = _mp()
        self.fb, self.path, self.mp = fb, path, mp
        self.h1 = mp.mpf(10) ** -25
        self.h2 = mp.mpf(10) ** -15

    def P(self, q1, q2):
        return point_mp(self.fb, q1, q2)

    def d_servo(self, q1, q2):
        h = self.h1
        a, b = self.P(q1, q2 + h), self.P(q1, q2 - h)
        return [(a[k] - b[k]) / (2 * h) for k in range(2)]

    def d_crank(self, q1, q2):
        h = self.h1
        a, b = self.P(q1 + h, q2), self.P(q1 - h, q2)
        return [(a[k] - b[k]) / (2 * h) for k in range(2)]

    def second(self, q1, q2, w1, w2):
        """``b = P_11 w1^2 + 2 P_12 w1 w2 + P_22 w2^2``: the second derivative along
        ``(w1, w2)``."""
        h = self.h2
        a, m, b = self.P(q1 + h * w1, q2 + h * w2), self.P(q1, q2), \
            self.P(q1 - h * w1, q2 - h * w2)
        return [(a[k] - 2 * m[k] + b[k]) / h ** 2 for k in range(2)]

    def point(self, q1, x, s):
        """``(q2, s)`` on the path by Newton's method from ``(x, s)``, or None."""
        x, s, ok = path_newton(self.P, self.d_servo, lambda v: spline_mp(self.path, v),
                               lambda v: spline_mp(self.path, v, 1), q1, x, s,
                               self.mp.mpf(10) ** -(DPS - 8), _NEWTON)
        return (x, s) if ok else None

    def rates(self, q1, w1, a1, x, s):
        """``(q2', s', q2'', s'')`` from the systems of :mod:`.path`."""
        return path_rates(self.d_crank(q1, x), self.d_servo(q1, x),
                          spline_mp(self.path, s, 1), spline_mp(self.path, s, 2),
                          lambda w2: self.second(q1, x, w1, w2), w1, a1)


def true_solution(linkage, path, times, crank, start):
    """The solution at ``times`` in :data:`DPS`-digit arithmetic: ``(q2, q2', q2'', s, s',
    s'')`` rows as floats, NaN where Newton's method does not converge or lands farther
    than ``1e-6`` rad from ``start`` (another branch).

    Parameters
    ----------
    linkage : FiveBar
    path : ClosedPath
    times : array_like
        [s] (for the rows only; the crank gives the motion).
    crank : tuple of array_like
        ``(q1, q1', q1'')`` at ``times``. [rad, rad/s, rad/s^2]
    start : tuple of array_like
        ``(q2, s)`` near the solution at ``times``. [rad, m]
    """
    mp = _mp()
    rows = []
    with mp.workdps(DPS):
        eq = _Equations(linkage, path)
        for k in range(len(times)):
            q1, w1, a1 = (mp.mpf(float(v[k])) for v in crank)
            x0, s0 = float(start[0][k]), float(start[1][k])
            try:
                got = eq.point(q1, mp.mpf(x0), mp.mpf(s0))
            except (ValueError, ZeroDivisionError):
                got = None
            if got is None or abs(float(got[0]) - x0) > 1e-6:
                rows.append((math.nan,) * 6)
                continue
            x, s = got
            try:
                w2, sd, a2, sdd = eq.rates(q1, w1, a1, x, s)
            except ZeroDivisionError:                   # at the rank loss itself
                rows.append((math.nan,) * 6)
                continue
            rows.append(tuple(float(v) for v in (x, w2, a2, s, sd, sdd)))
    return np.array(rows)
