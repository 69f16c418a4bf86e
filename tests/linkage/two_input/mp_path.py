"""The multi-precision set-up shared by the path references (:mod:`.path_reference`, a
path in closed form at 40 digits; :mod:`.spline_reference`, the spline through the
points at 60): the five-bar's point in mpmath, and Newton's method and the rate systems
for ``P(q1, q2) = X(s)`` of :mod:`hymac.linkage.two_input.path`::

    [P_2  -X'(s)] (dq2, ds)^T = -(P(q1, q2) - X(s))                 (Newton's step)
    [P_2  -X'(s)] (q2', s')^T  = -P_1 q1'
    [P_2  -X'(s)] (q2'', s'')^T = X''(s) s'^2 - P_1 q1'' - b(q'),   b = P_11 q1'^2 +
                                                   2 P_12 q1' q2' + P_22 q2'^2

solved by Cramer's rule in the working precision (the caller's ``mpmath.workdps``).
"""

from __future__ import annotations

import mpmath as mp

__all__ = ["point_mp", "solve2", "path_newton", "path_rates"]


def point_mp(fb, q1, q2):
    """The five-bar's point P in mpmath: the circle intersection of :mod:`.five_bar`
    (``phi1 = atan2(D - C) + sigma g``, ``P = C + p e(phi1) + h n(phi1)``). [m]

    Raises
    ------
    ValueError
        Where the five-bar does not assemble.
    """
    r1, r2, b1, b2 = (mp.mpf(float(v)) for v in (fb.crank1, fb.crank2, fb.coupler1,
                                                 fb.coupler2))
    g = mp.mpf(float(fb.ground))
    p, h = (mp.mpf(float(v)) for v in fb.point_offsets)
    cx, cy = r1 * mp.cos(q1), r1 * mp.sin(q1)
    dx, dy = g + r2 * mp.cos(q2), r2 * mp.sin(q2)
    rx, ry = dx - cx, dy - cy
    s = mp.sqrt(rx ** 2 + ry ** 2)
    cg = (b1 ** 2 + s ** 2 - b2 ** 2) / (2 * b1 * s)
    if abs(cg) > 1:
        raise ValueError("the five-bar does not assemble")
    sg = fb.assembly * mp.sqrt(1 - cg ** 2)
    e1x, e1y = (rx * cg - sg * ry) / s, (ry * cg + sg * rx) / s
    return cx + p * e1x - h * e1y, cy + p * e1y + h * e1x


def solve2(a, b, rhs):
    """``z`` with ``[a b] z = rhs`` (2x2, columns ``a``, ``b``), by Cramer's rule."""
    det = a[0] * b[1] - a[1] * b[0]
    return (rhs[0] * b[1] - rhs[1] * b[0]) / det, (a[0] * rhs[1] - a[1] * rhs[0]) / det


def path_newton(P, P_servo, X, X_s, q1, x, s, tol, iterations):
    """Newton's method for ``(q2, s)`` on ``P(q1, q2) = X(s)`` from ``(x, s)`` (module
    docstring): ``P``, ``P_servo`` (``dP/dq2``), ``X``, ``X_s`` (``dX/ds``) callables
    returning pairs; stops when both steps are below ``tol``.

    Returns
    -------
    (q2, s, converged)
    """
    for _ in range(iterations):
        p, xs = P(q1, x), X(s)
        p2, t = P_servo(q1, x), X_s(s)
        dx, ds = solve2(p2, [-t[0], -t[1]], [xs[0] - p[0], xs[1] - p[1]])
        x, s = x + dx, s + ds
        if abs(dx) < tol and abs(ds) < tol:
            return x, s, True
    return x, s, False


def path_rates(p1, p2, t, tt, second, w1, a1):
    """``(q2', s', q2'', s'')`` from the rate systems (module docstring): ``p1``, ``p2`` the
    point's derivatives by the cranks, ``t``, ``tt`` the path's first two by ``s``,
    ``second(w2)`` the velocity-product term ``b`` along ``(w1, w2)``."""
    nt = [-t[0], -t[1]]
    w2, sd = solve2(p2, nt, [-p1[0] * w1, -p1[1] * w1])
    b = second(w2)
    a2, sdd = solve2(p2, nt, [tt[k] * sd ** 2 - p1[k] * a1 - b[k] for k in range(2)])
    return w2, sd, a2, sdd
