"""Bracketed root and minimum searches as coroutines, many run in lock step.

Locating a singularity event on the motion (:mod:`.singularity`) is a scalar search --
a root of the event's measure in a sample step, or the smallest ``|measure|`` over two --
and each of its iterates is one evaluation of the analysis chain: a Newton solve of the
servo angle and the linkage's kinematics, whose cost is almost all per call (numpy's
overhead on small arrays), hardly per point.  So the searches of all of a motion's events
are run together: each is a generator that yields the abscissae it needs and is sent
their values, and :func:`run_together` advances every unfinished search a step a round,
evaluating the round's abscissae in one vectorised call.  A motion's events then cost as
many chain evaluations as its longest search, not as all of them -- and a search may ask
for many abscissae a round at almost no cost, which the interpolating searches use:

* :func:`interpolated_root` -- 9 Chebyshev points, the root of their interpolant, then
  two probes ``delta`` either side that prove the root to Brent's tolerance: two rounds
  (Brent's method takes ~8); where the sign change is not proved (a measure not smooth
  over the bracket), Brent's method from the narrowest bracket found;
* :func:`interpolated_minimum` -- the interpolant's smallest value, then parabolas
  through probes about it until the vertex settles: two or three rounds (scipy's bounded
  minimiser takes 10 to 25), Brent's where they do not settle.

The fallbacks are the scalar algorithms step for step:

* :func:`brent_root` -- scipy's ``brentq`` (``scipy/optimize/Zeros/brentq.c``: Brent's
  method, inverse quadratic extrapolation or secant, else bisection), the same ``xtol``,
  ``rtol`` and iteration limit (100);
* :func:`brent_minimum` -- scipy's ``minimize_scalar(method="bounded")``
  (``_minimize_scalar_bounded``, Brent's ``fminbound``: golden section and parabolic
  interpolation), the same ``xatol`` and limit (500 evaluations);

given the same function values they return scipy's numbers bit for bit
(``tests/linkage/two_input/test_batch_search.py``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["brent_root", "brent_minimum", "interpolated_root", "interpolated_minimum",
           "run_together", "ROOT_ITERATIONS",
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
    non-finite value) at both ends or a non-finite value at an iterate.  ``fa``, ``fb``: the end values, when known (then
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
        if not math.isfinite(fcur):
            return None      # (scipy raises: f is not a measure there)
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


#: Chebyshev points (of the second kind, the ends included) of the first round of
#: :func:`interpolated_root` and :func:`interpolated_minimum`: their interpolant, of degree
#: 8, errs by ``~ (w/2)^9 |f^(9)| / (2^8 9!)`` over a bracket of width ``w`` -- far below
#: the measure's round-off for the examples' sample steps (``w`` a few ms against the
#: motions' time scales of tens of ms), where the measure is smooth; where it is not (a
#: knot of the motion law in the bracket) the later rounds correct the estimate or fall
#: back to Brent's method.
NODES = 9
#: Half-width of the probes about a minimum's estimate (:func:`interpolated_minimum`), as a
#: fraction of the bracket: wide enough that round-off hardly moves the parabola's vertex
#: (by ``~ eps |f| / (f_tt d)``), narrow enough that its cubic term does not (``~ d^2
#: f_ttt / f_tt``).
PROBE = 1e-4
#: Movement of a minimum's parabola vertex, as a fraction of the bracket, below which it
#: is not evaluated again: the value there is off the minimum by ``f_tt / 2`` times its
#: square, ``1e-14`` of ``f_tt w^2``, below round-off.
SETTLED = 1e-7


def _nodes(a: float, b: float) -> np.ndarray:
    x = np.sort(0.5 * (a + b) + 0.5 * (b - a) * np.cos(np.pi * np.arange(NODES)
                                                       / (NODES - 1)))
    x[0], x[-1] = a, b
    return x


def _interpolant(x, y, a, b):
    from numpy.polynomial import Chebyshev
    return Chebyshev.fit(x, y, NODES - 1, domain=[a, b])


def _real_in(z, a, b) -> np.ndarray:
    z = np.asarray(z)
    if np.iscomplexobj(z):
        z = z[np.abs(z.imag) <= 1e-9 * (b - a)].real
    return z[(z >= a) & (z <= b)]


def interpolated_root(xa: float, xb: float, xtol: float,
                      rtol: float = 4 * np.finfo(float).eps):
    """Generator: the root of ``f`` in ``[xa, xb]``, in two rounds where ``f`` is smooth,
    to the tolerance of :func:`brent_root` (``xtol + rtol |x|``) or better.

    Round 1 evaluates ``f`` at :data:`NODES` Chebyshev points of ``[xa, xb]``, its ends
    among them: ``None`` if ``f`` has the same sign (or a non-finite value) at both ends,
    as :func:`brent_root`; else the root of their interpolant in the node interval of the
    sign change (the one nearest the secant's root, if several).  Round 2 evaluates ``f``
    at that estimate ``+- delta``, ``delta = (xtol + rtol |x|) / 2``, and ``+- 1e4
    delta``: a sign change across the first pair proves a root within ``delta`` of the
    estimate, which is returned; otherwise :func:`brent_root` continues from the narrowest
    bracket found.  Units: those of ``xa``.
    """
    a, b = float(xa), float(xb)
    x = _nodes(a, b)
    y = np.asarray((yield tuple(x)), float)
    fa, fb = float(y[0]), float(y[-1])
    if (not np.all(np.isfinite(y)) or fa == 0.0 or fb == 0.0
            or math.copysign(1.0, fa) == math.copysign(1.0, fb)):
        return (yield from brent_root(a, b, xtol, rtol, fa, fb))
    if np.any(y == 0.0):
        return float(x[np.flatnonzero(y == 0.0)[0]])
    change = np.flatnonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))
    secant = a - fa * (b - a) / (fb - fa)
    i = int(change[np.argmin(np.abs(0.5 * (x[change] + x[change + 1]) - secant))])
    lo, hi, ylo, yhi = float(x[i]), float(x[i + 1]), float(y[i]), float(y[i + 1])
    roots = _real_in(_interpolant(x, y, a, b).roots(), lo, hi)
    r = (float(roots[np.argmin(np.abs(roots - 0.5 * (lo + hi)))]) if roots.size else
         lo - ylo * (hi - lo) / (yhi - ylo))
    delta = 0.5 * (xtol + rtol * abs(r))
    probes = [p for p in (r - 1e4 * delta, r - delta, r + delta, r + 1e4 * delta)
              if lo < p < hi]
    v = np.asarray((yield tuple(probes)), float) if probes else np.zeros(0)
    xs = np.concatenate(([lo], probes, [hi]))
    ys = np.concatenate(([ylo], v, [yhi]))
    if not np.all(np.isfinite(ys)):
        return (yield from brent_root(lo, hi, xtol, rtol, ylo, yhi))
    if np.any(ys == 0.0):
        return float(xs[np.flatnonzero(ys == 0.0)[0]])
    if (r - delta in probes and r + delta in probes
            and np.signbit(v[probes.index(r - delta)]) != np.signbit(v[probes.index(r + delta)])):
        return r
    change = np.flatnonzero(np.signbit(ys[:-1]) != np.signbit(ys[1:]))
    k = int(change[np.argmin(xs[change + 1] - xs[change])])
    return (yield from brent_root(float(xs[k]), float(xs[k + 1]), xtol, rtol,
                                  float(ys[k]), float(ys[k + 1])))


def interpolated_minimum(x1: float, x2: float, xatol: float, objective=None):
    """Generator: the smallest ``objective(f)`` over ``[x1, x2]``, in two or three rounds
    where ``f`` is smooth; returns as :func:`brent_minimum`.

    Round 1 evaluates ``f`` at :data:`NODES` Chebyshev points and takes the best of their
    interpolant's candidates (the ends, its stationary points and its roots inside); round
    2 evaluates ``f`` there and :data:`PROBE` of the bracket either side and moves to the
    vertex of the parabola of ``objective(f)`` through the three; if the vertex moved by
    more than ``max(xatol, SETTLED (x2 - x1))``, round 3 does the same about it.  A vertex
    that moves again by more, or three values without a parabola's minimum (a corner, a
    non-smooth ``f``), fall back to :func:`brent_minimum` on ``[x1, x2]``.
    The result is the best abscissa evaluated, so its value is ``f``'s, never the
    interpolant's: ``(x, f(x), objective(f(x)), success)``.  Units: ``x`` those of ``x1``.
    """
    obj = (lambda v: v) if objective is None else objective
    a, b = float(x1), float(x2)
    x = _nodes(a, b)
    y = np.asarray((yield tuple(x)), float)
    if not np.all(np.isfinite(y)):
        return (yield from brent_minimum(a, b, xatol, objective))
    seen = list(zip(x.tolist(), y.tolist()))
    p = _interpolant(x, y, a, b)
    cand = np.concatenate(([a, b], _real_in(p.deriv().roots(), a, b),
                           _real_in(p.roots(), a, b)))
    xs = float(cand[np.argmin([obj(float(v)) for v in p(cand)])])
    tol = max(xatol, SETTLED * (b - a))
    d = PROBE * (b - a)
    settled = False
    for _ in range(2):
        probes = [z for z in (xs - d, xs, xs + d) if a <= z <= b]
        v = np.asarray((yield tuple(probes)), float)
        seen += list(zip(probes, v.tolist()))
        if not np.all(np.isfinite(v)):
            break
        g = [obj(float(z)) for z in v]
        if len(probes) < 3:          # at an end: the end, if f rises from it
            settled = g[probes.index(xs)] <= min(g)
            break
        curv = g[0] - 2.0 * g[1] + g[2]
        if not curv > 0.0:           # no parabola's minimum here: not a smooth minimum
            break
        vertex = min(max(xs + 0.5 * d * (g[0] - g[2]) / curv, a), b)
        if abs(vertex - xs) <= tol:
            settled = True
            break
        xs = vertex
    if not settled:
        # not a smooth minimum to the interpolant and the parabolas: Brent's
        z, v, _, ok = yield from brent_minimum(a, b, xatol, objective)
        if ok:
            seen.append((z, v))
    seen = [(z, v) for z, v in seen if math.isfinite(v)]
    if not seen:
        return a, math.nan, math.nan, False
    z, v = min(seen, key=lambda s: obj(s[1]))
    return z, v, obj(v), True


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
