"""A path known in closed form and a 40-digit reference solution of the path constraints.

:class:`TracedPath` is the coupler curve of a five-bar traced by ``q2 = g(q1) = q20 + amp
sin(q1 - q10)``, parametrised by the tracing crank angle ``sigma``: ``X(sigma) = P(sigma,
g(sigma))``, its derivatives from the five-bar's own velocity and acceleration equations
(``X' = P_1 + P_2 g'``, ``X'' = P_11 + 2 P_12 g' + P_22 g'^2 + P_2 g''``).  It stands in for
:class:`~hymac.linkage.two_input.path.ClosedPath` (``at``, ``length``, ``nearest``) without
a spline's interpolation error, so that the follower's own error shows.

:func:`reference` solves ``P(q1(t), q2) = X(sigma)`` with mpmath at 40 digits: positions by
Newton's method along a fine continuation, rates and accelerations from the same 2x2
systems as :mod:`hymac.linkage.two_input.path`, the derivatives of the closed-form five-bar
position by ``mpmath.diff`` (at 40 digits the systems are well-conditioned to within
``1e-30`` s of a rank loss).
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np

from tests.linkage.two_input.mp_path import path_newton, path_rates, point_mp

#: Digits of the reference: the tests that use it set them for their own duration
#: (``with mp.workdps(DPS)``, the fixture of test_path_passage); set globally at import they
#: would lower the 80 digits of ``tests/linkage/mp_reference.py`` for the whole session.
DPS = 40


class TracedPath:
    def __init__(self, fb, q10, q20, amp):
        self.fb, self.q10, self.q20, self.amp = fb, q10, q20, amp
        self.length = 2 * math.pi

    def _g(self, s):
        x = s - self.q10
        return (self.q20 + self.amp * np.sin(x), self.amp * np.cos(x), -self.amp * np.sin(x))

    def at(self, s, order=0):
        s = np.asarray(s, float)
        g, g1, g2 = self._g(s)
        st = self.fb.state(s, g, np.ones_like(s), g1, np.zeros_like(s), g2).points["P"]
        return st[order]

    def nearest(self, xy):
        s = np.linspace(0.0, self.length, 20001)
        d = self.at(s) - np.asarray(xy, float).reshape(2, 1)
        return float(s[np.argmin(np.hypot(*d))])


class Reference:
    """The 40-digit solution along the traced path at a constant crank speed ``w1``."""

    def __init__(self, fb, path: TracedPath, q10, w1):
        self.fb, self.path = fb, path
        self.q10, self.w1 = mp.mpf(float(q10)), mp.mpf(float(w1))
        self.a = (mp.mpf(float(path.q10)), mp.mpf(float(path.q20)), mp.mpf(float(path.amp)))

    def P(self, q1, q2):
        return mp.matrix(point_mp(self.fb, q1, q2))

    def X(self, s):
        q10, q20, amp = self.a
        return self.P(s, q20 + amp * mp.sin(s - q10))

    def _d(self, f, args, orders):
        return mp.matrix([mp.diff(lambda *a: f(*a)[k], args, orders) for k in range(2)])

    def solve(self, t, guess):
        """``(q2, s)`` at ``t`` by Newton's method from ``guess`` (40 digits)."""
        q1 = self.q10 + self.w1 * (t if isinstance(t, mp.mpf) else mp.mpf(float(t)))
        x, s, _ = path_newton(self.P, lambda a, b: self._d(self.P, (a, b), (0, 1)), self.X,
                              lambda v: self._d(self.X, (v,), (1,)), q1, *guess,
                              mp.mpf(10) ** -36, 60)
        return x, s

    def rates(self, t, x, s):
        """``(q2', s', q2'', s'')`` at a solved point (the systems of :mod:`.path`)."""
        q1 = self.q10 + self.w1 * (t if isinstance(t, mp.mpf) else mp.mpf(float(t)))
        w1 = self.w1

        def second(w2):
            return (self._d(self.P, (q1, x), (2, 0)) * w1 ** 2
                    + 2 * self._d(self.P, (q1, x), (1, 1)) * w1 * w2
                    + self._d(self.P, (q1, x), (0, 2)) * w2 ** 2)
        return path_rates(self._d(self.P, (q1, x), (1, 0)), self._d(self.P, (q1, x), (0, 1)),
                          self._d(self.X, (s,), (1,)), self._d(self.X, (s,), (2,)), second,
                          w1, 0)

    def along(self, t0, times, x0, s0, steps=8):
        """The solution at ``times`` (increasing, from ``t0`` where ``(x0, s0)`` is close),
        continued in ``steps`` steps between consecutive times with a first-order
        prediction; ``[(q2, q2', q2'', s, s', s'')]`` as floats."""
        x, s = self.solve(t0, (mp.mpf(float(x0)), mp.mpf(float(s0))))
        w2, sd, a2, sdd = self.rates(t0, x, s)
        out, tp, last = [], t0, mp.mpf(float(t0))
        for tq in times:
            for k in range(1, steps + 1):
                tn = mp.mpf(float(tp)) + (mp.mpf(float(tq)) - mp.mpf(float(tp))) * k / steps
                h = tn - last
                x, s = self.solve(tn, (x + w2 * h, s + sd * h))
                w2, sd, a2, sdd = self.rates(tn, x, s)
                last = tn
            tp = tq
            out.append(tuple(float(v) for v in (x, w2, a2, s, sd, sdd)))
        return out
