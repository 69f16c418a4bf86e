"""Brent's root finder and Brent's bounded minimiser as coroutines, many run in lock step.

Locating a singularity event on the motion (:mod:`.singularity`) is a scalar search --
a root of the event's measure in a sample step, or the smallest ``|measure|`` over two --
and each of its iterates is one evaluation of the analysis chain at one time: a Newton
solve of the servo angle and the linkage's kinematics, whose cost is almost all per call
(numpy's overhead on one-element arrays), hardly per point.  So the searches of all of a
motion's events are run together: each is a generator that yields the times it needs
and is sent their values, and :func:`run_together` advances every unfinished search by
one step a round, evaluating the round's times in one vectorised call.  A motion's events
then cost as many chain evaluations as its longest search, not as all of them.

The iterates are those of the scalar algorithms, step for step:

* :func:`brent_root` -- scipy's ``brentq`` (``scipy/optimize/Zeros/brentq.c``: Brent's
  method, inverse quadratic extrapolation or secant, else bisection), the same ``xtol``,
  ``rtol`` and iteration limit (100);
* :func:`brent_minimum` -- scipy's ``minimize_scalar(method="bounded")``
  (``_minimize_scalar_bounded``, Brent's ``fminbound``: golden section and parabolic
  interpolation), the same ``xatol`` and limit (500 evaluations).

Given the same function values they return the same numbers (``tests/linkage/two_input/
test_batch_search.py`` checks bit for bit against scipy); the values a batched
evaluation gives differ from one-point evaluations at most by round-off (an element of
a vectorised Newton solve may take one more, converged, step).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["brent_root", "brent_minimum", "run_together", "ROOT_ITERATIONS",
           "MINIMUM_EVALUATIONS"]

#: scipy's ``brentq`` iteration limit (``maxiter``'s default).
ROOT_ITERATIONS = 100
#: scipy's bounded minimiser's evaluation limit (``maxiter``'s default).
MINIMUM_EVALUATIONS = 500
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))
_SQRT_EPS = math.sqrt(2.2e-16)          # scipy's, literally


def brent_root(xa: float, xb: float, xtol: float, rtol: float = 4 * np.finfo(float).eps,
               fa: float | None = None, fb: float | None = None):
    """Generator: the root of ``f`` in ``[xa, xb]`` by Brent's method (scipy's ``brentq``).

    Yields a tuple of abscissae, is sent a sequence of their values; returns (as
    ``StopIteration.value``) the root, or ``None`` when ``f`` has the same sign (or a
    non-finite value) at both ends.  ``fa``, ``fb``: the end values, when known (then
    nothing is yielded for them).  Units: those of ``xa``.
    """
    xpre, xcur = float(xa), float(xb)
    if fa is None or fb is None:
        v = yield (xpre, xcur)
        fpre, fcur = float(v[0]), float(v[1])
    else:
        fpre, fcur = float(fa), float(fb)
    if not (math.isfinite(fpre) and math.isfinite(fcur)):
        return None
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        return None
    xblk = fblk = spre = scur = 0.0
    for _ in range(ROOT_ITERATIONS):
        if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre)
                                            != math.copysign(1.0, fcur)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:                       # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:                                  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry            # good short step
            else:
                spre = scur = sbis                 # bisect
        else:
            spre = scur = sbis                     # bisect
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        v = yield (xcur,)
        fcur = float(v[0])
    return xcur


def brent_minimum(x1: float, x2: float, xatol: float, objective=None):
    """Generator: the smallest ``objective(f)`` over ``[x1, x2]`` by Brent's bounded method
    (scipy's ``minimize_scalar(method="bounded")``).

    Yields a tuple of one abscissa, is sent its value ``f``; ``objective`` (default the
    identity) maps ``f`` to what is minimised.  Returns ``(x, f(x), objective(f(x)),
    success)`` at the best abscissa; ``success`` as scipy's (within the evaluation limit,
    no NaN met).  Units: ``x`` those of ``x1``.
    """
    obj = (lambda v: v) if objective is None else objective
    a, b = float(x1), float(x2)
    fulc = a + _GOLDEN * (b - a)
    nfc = xf = fulc
    rat = e = 0.0
    x = xf
    v = yield (x,)
    raw = float(v[0])
    fx = obj(raw)
    raw_xf = raw
    num = 1
    fu = math.inf
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    flag = 0
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:                          # a parabolic fit
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a - xf) and p < q * (b - xf):
                rat = (p + 0.0) / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    rat = tol1 * (float(np.sign(xm - xf)) + ((xm - xf) == 0))
            else:
                golden = True
        if golden:                                 # a golden-section step
            e = (a - xf) if xf >= xm else (b - xf)
            rat = _GOLDEN * e
        si = float(np.sign(rat)) + (rat == 0)
        x = xf + si * max(abs(rat), tol1)
        v = yield (x,)
        raw = float(v[0])
        fu = obj(raw)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx, raw_xf = x, fu, raw
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= MINIMUM_EVALUATIONS:
            flag = 1
            break
    if math.isnan(xf) or math.isnan(fx) or math.isnan(fu):
        flag = 2
    return xf, raw_xf, fx, flag == 0


def run_together(searches, evaluate) -> list:
    """Run the searches in lock step; their results, in order.

    Parameters
    ----------
    searches : list of (key, generator)
        Each generator (:func:`brent_root`, :func:`brent_minimum`) yields tuples of
        abscissae and is sent their values; ``key`` names the function it searches.
    evaluate : callable
        ``evaluate(keys, x) -> values``: the functions ``keys[i]`` at ``x[i]``, one call a
        round for every abscissa the unfinished searches ask for (arrays of equal length).
    """
    out = [None] * len(searches)
    asked = {}
    for i, (_, gen) in enumerate(searches):
        try:
            asked[i] = next(gen)
        except StopIteration as stop:
            out[i] = stop.value
    while asked:
        order = list(asked)
        keys = [searches[i][0] for i in order for _ in asked[i]]
        x = np.array([v for i in order for v in asked[i]], float)
        values = np.asarray(evaluate(keys, x), float)
        at = 0
        for i in order:
            m = len(asked[i])
            try:
                asked[i] = searches[i][1].send(values[at:at + m])
            except StopIteration as stop:
                out[i] = stop.value
                del asked[i]
            at += m
    return out
