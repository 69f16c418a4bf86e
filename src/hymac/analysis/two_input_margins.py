"""The two-input analysis' margins -- the least transmission angles and the servo's
leverage ratio -- as the motion's minima, not the samples'.

A margin measured on the samples misses the minimum between them (the seven-link press
study: 51.223 deg at its 60 points, 51.204 deg at 360), so a design near a study's
``transmission_min`` can pass on the samples and violate it between them.  Each margin is
a function ``g(t)`` of the crank angles at any time (the analysis' chain:
:meth:`~hymac.analysis.two_input_exact.TwoInputChain.angles`, or the path follower's
state); the lowest discrete local minima of its samples are each bracketed by their
neighbours ``[t_k - h, t_k + h]`` (a local minimum of the motion lies there when the
samples resolve it; those whose sample exceeds the least sample by more than their second
difference cannot hold the minimum and are skipped) and refined by
:func:`~hymac.linkage.two_input.batch_search.interpolated_minimum` (a Chebyshev
interpolant of 9 points, then parabolas through probes until the vertex settles; scipy's
bounded scalar minimiser, Brent's method with golden sections, where the margin is not
smooth there) to ``xatol = 1e-6`` of the period: a smooth minimum's value then errs by
``g'' (1e-6 T)^2 / 2``, below 1e-10 rad on the examples; the result is never above the
samples' minimum.  All the margins' searches run together
(:func:`~hymac.linkage.two_input.batch_search.run_together`): each round is one
evaluation of the angles at any time for every margin and bracket -- three rounds where
the margins are smooth, where the scalar minimiser took 8 to 25 evaluations a minimum.
"""

from __future__ import annotations

import math

import numpy as np

from hymac.linkage.slider_crank import SliderCrank
from hymac.linkage.two_input.batch_search import interpolated_minimum, run_together
from hymac.linkage.two_input.singularity import transmission_angles

__all__ = ["refined_minimum", "refined_minima", "motion_margins", "REFINED_MINIMA", "servo_angle_range"]

#: The lowest discrete local minima of the samples refined (the motion's least may sit
#: near a sample minimum other than the lowest).
REFINED_MINIMA = 3


def refined_minimum(g, t, values, period: float, count: int = REFINED_MINIMA) -> tuple:
    """``(minimum, time)`` of ``g`` over one period: the samples ``values`` of ``g`` at the
    periodic times ``t`` (equally spaced, end point excluded), their ``count`` lowest
    local minima refined between their neighbours (module docstring; one margin of
    :func:`refined_minima`). [unit of g, s]"""
    return refined_minima(lambda s: {"g": g(s)}, t, {"g": values}, period, count)["g"]


def refined_minima(evaluate, t, samples: dict, period: float,
                   count: int = REFINED_MINIMA) -> dict:
    """``{name: (minimum, time)}`` of several margins over one period, their searches run
    together (module docstring).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(s) -> {name: values}``: every margin at the times ``s`` [s] (an array),
        one call a round for all the margins' searches.
    t : array_like
        The periodic sample times (equally spaced, end point excluded) [s].
    samples : dict
        ``{name: values}``: each margin's samples at ``t``.
    period : float
        The cycle's period [s].
    count : int
        The lowest discrete local minima of each margin refined.
    """
    t = np.asarray(t, float)
    best, searches = {}, []
    for name, values in samples.items():
        values = np.asarray(values, float)
        h = period / values.size
        k0 = int(np.argmin(values))
        best[name] = (float(values[k0]), float(t[k0]))
        left, right = np.roll(values, 1), np.roll(values, -1)
        local = np.flatnonzero((values <= left) & (values <= right))
        # a local minimum resolved by its samples lies below its sample by at most about
        # its second difference (a parabola's: h^2 g'' / 8 <= |g_-1 - 2 g_0 + g_+1|): the
        # others cannot hold the least value
        dd = np.abs(left - 2.0 * values + right)[local]
        local = local[values[local] - dd <= best[name][0]]
        searches += [(name, interpolated_minimum(t[k] - h, t[k] + h, 1e-6 * period))
                     for k in local[np.argsort(values[local])][:count]]

    def values_at(keys, s):
        got = evaluate(s)
        return [float(np.asarray(got[name], float)[i]) for i, name in enumerate(keys)]
    for (name, _), (x, raw, _, _) in zip(searches, run_together(searches, values_at)):
        if math.isfinite(raw) and raw < best[name][0]:
            best[name] = (float(raw), float(x))
    return best


def motion_margins(link, angles_at, t, q1, q2, period: float) -> dict:
    """The margins of the motion ``(t, q1, q2)`` (samples) on ``link``, refined with
    ``angles_at(t) -> (q1, q2)`` (None: the samples' minima): ``transmission``
    (:func:`~hymac.linkage.two_input.singularity.transmission_angles`' names -> least
    angle [rad]), ``servo_leverage`` (``min |du/dq2| / max |du/dq2|`` [-]),
    ``slider_crank`` (the differential machine's: its slider-crank's least transmission
    angle [rad]; absent for the planar linkages) and ``refined`` (whether they are the
    motion's)."""
    slider = _slider_crank_angle(link)

    def margins(q1, q2):
        """Every margin at the angles ``(q1, q2)``, to be minimised: the transmission
        angles by name, ``slider_crank``, and ``|du/dq2|`` and its negative."""
        out = {("transmission", k): v for k, v in transmission_angles(link, q1, q2).items()}
        if slider is not None:
            out["slider_crank"] = slider(q1, q2)
        u2 = np.abs(np.broadcast_to(link.output_derivatives(q1, q2).u2, np.shape(q1)))
        out["lever_low"], out["lever_high"] = u2, -u2
        return out
    sampled = margins(q1, q2)
    if angles_at is None:
        least = {k: float(np.min(v)) for k, v in sampled.items()}
    else:
        least = {k: v[0] for k, v in refined_minima(lambda s: margins(*angles_at(s)), t,
                                                    sampled, period).items()}
    low, high = least.pop("lever_low"), -least.pop("lever_high")
    out = {"transmission": {k[1]: least.pop(k) for k in list(least)
                            if isinstance(k, tuple)},
           "servo_leverage": low / high if high > 0 else 0.0,
           "refined": angles_at is not None}
    out.update(least)
    return out


def _slider_crank_angle(link):
    """``(q1, q2) -> asin |sin mu|``, the transmission angle of the slider-crank behind a
    differential (:meth:`~hymac.linkage.two_input.differential.DifferentialLinkage
    .transmission_sine`) [rad]; None for a linkage without one."""
    sine = getattr(link, "transmission_sine", None)
    inner = getattr(link, "linkage", None)
    if sine is None or not isinstance(inner, SliderCrank):
        return None
    return lambda q1, q2: np.arcsin(np.clip(np.abs(sine(q1, q2)), 0.0, 1.0))


def servo_angle_range(analysis) -> dict:
    """The servo crank angle's least and greatest value over the cycle of ``analysis`` (a
    :class:`~hymac.analysis.two_input.TwoInputAnalysis`): ``{"min", "max"}`` [rad] and
    ``"obtained"``.  ``"exact"`` where the analysis has its chain and the servo returns to
    its start: ``q2`` is continuous (a velocity jump changes the rate, not the angle), so
    its extremes lie where ``w2`` changes sign -- between two samples, found by regula
    falsi on ``w2`` at any time (:func:`~.quadrature.bracketed_roots`, to ``1e-12 T``: an
    extreme misplaced by ``dt`` errs by ``|w2'| dt^2 / 2``, or by ``|w2| dt`` where the
    sign change is a jump, < 1e-10 rad at ``1e-12 T``) -- or at a knot, where ``w2`` may
    jump through zero; the angle there by the chain.  Else ``"sampled"``, the samples'."""
    from hymac.analysis.quadrature import bracketed_roots
    q2 = np.asarray(analysis.motion.q2, float)
    chain, angles_at = getattr(analysis, "chain", None), getattr(analysis, "angles_at", None)
    sampled = {"min": float(np.min(q2)), "max": float(np.max(q2)), "obtained": "sampled"}
    if chain is None or angles_at is None or not analysis.follows_design:
        return sampled
    T, t = analysis.period, np.asarray(analysis.t, float)
    key = (("hybrid", "servo"), "speed")
    w = np.asarray(analysis.motion.w2, float)
    n = t.size
    tt = np.append(t, t[0] + T)
    ww = np.append(w, w[0])
    i = np.flatnonzero(ww[:-1] * ww[1:] < 0)
    # the rate at any time: the servo's speed over its reduction (the sign is all)
    roots = bracketed_roots(lambda s: chain.evaluate(s)[key], tt[i], tt[i + 1], ww[i],
                            ww[i + 1], 1e-12 * T)
    knots = np.asarray(getattr(chain, "knot_times", ()), float)
    cand = np.concatenate([roots, knots[(knots >= t[0]) & (knots < t[0] + T)]])
    if cand.size == 0:
        values = q2
    else:
        _, q2c = angles_at(cand)
        # the angles at any time are the samples' continued (a whole servo turn kept)
        values = np.concatenate([q2, np.asarray(q2c, float)])
    if not np.all(np.isfinite(values)) or n == 0:
        return sampled
    return {"min": float(np.min(values)), "max": float(np.max(values)), "obtained": "exact"}
