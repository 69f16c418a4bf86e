"""Test helpers: synthetic crank motions mapped to exact slider motions, and quintic slider
motions from knots (x, v, a) as in thesis eq. (2.6)-(2.13)."""

from __future__ import annotations

import numpy as np

from hymac.linkage import kinematics as kin


def slider_from_crank(sc, th, thd, thdd, thddd):
    """Exact (x, v, a, j) of the slider for a crank motion given with its derivatives."""
    r, l, y = sc.crank_radius, sc.rod_length, sc.offset
    x1, x2, x3 = kin.slider_derivatives(th, r, l, y)
    x = sc.position(th)
    v = x1 * thd
    a = x2 * thd ** 2 + x1 * thdd
    j = x3 * thd ** 3 + 3 * x2 * thd * thdd + x1 * thddd
    return x, v, a, j


def wobbly_crank(t, theta0, w, b, period):
    """theta = theta0 + w t + b sin(2 pi t / T) and its first three derivatives."""
    k = 2 * np.pi / period
    return (theta0 + w * t + b * np.sin(k * t), w + b * k * np.cos(k * t),
            -b * k ** 2 * np.sin(k * t), -b * k ** 3 * np.cos(k * t))


def quintic_motion(knots, t):
    """x, v, a, j at times ``t`` of the piecewise quintic through ``knots`` = rows (t, x, v, a)."""
    knots = np.asarray(knots, float)
    out = np.zeros((4, t.size))
    for (t0, x0, v0, a0), (t1, x1, v1, a1) in zip(knots[:-1], knots[1:]):
        h = t1 - t0
        m = np.array([[h ** 3, h ** 4, h ** 5], [3 * h ** 2, 4 * h ** 3, 5 * h ** 4],
                      [6 * h, 12 * h ** 2, 20 * h ** 3]])
        rhs = np.array([x1 - x0 - v0 * h - 0.5 * a0 * h * h, v1 - v0 - a0 * h, a1 - a0])
        c3, c4, c5 = np.linalg.solve(m, rhs)
        sel = (t >= t0) & ((t < t1) | ((t1 == knots[-1, 0]) & (t <= t1)))
        s = t[sel] - t0
        out[0, sel] = x0 + v0 * s + 0.5 * a0 * s ** 2 + c3 * s ** 3 + c4 * s ** 4 + c5 * s ** 5
        out[1, sel] = v0 + a0 * s + 3 * c3 * s ** 2 + 4 * c4 * s ** 3 + 5 * c5 * s ** 4
        out[2, sel] = a0 + 6 * c3 * s + 12 * c4 * s ** 2 + 20 * c5 * s ** 3
        out[3, sel] = 6 * c3 + 24 * c4 * s + 60 * c5 * s ** 2
    return out
