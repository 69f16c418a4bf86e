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
difference cannot hold the minimum and are skipped) and refined by scipy's bounded scalar minimiser (Brent's method with
golden sections) to ``xatol = 1e-6`` of the period (a smooth minimum's value then errs by
``g'' (1e-6 T)^2 / 2``: below 1e-10 rad on the examples); the result is never above the
samples' minimum.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from hymac.linkage.slider_crank import SliderCrank
from hymac.linkage.two_input.singularity import transmission_angles

__all__ = ["refined_minimum", "motion_margins", "REFINED_MINIMA", "servo_angle_range"]

#: The lowest discrete local minima of the samples refined (the motion's least may sit
#: near a sample minimum other than the lowest).
REFINED_MINIMA = 3


def refined_minimum(g, t, values, period: float, count: int = REFINED_MINIMA) -> tuple:
    """``(minimum, time)`` of ``g`` over one period: the samples ``values`` of ``g`` at the
    periodic times ``t`` (equally spaced, end point excluded), their ``count`` lowest
    local minima refined between their neighbours (module docstring). [unit of g, s]"""
    t = np.asarray(t, float)
    values = np.asarray(values, float)
    n = values.size
    h = period / n
    k0 = int(np.argmin(values))
    best, t_best = float(values[k0]), float(t[k0])
    left, right = np.roll(values, 1), np.roll(values, -1)
    local = np.flatnonzero((values <= left) & (values <= right))
    # a local minimum resolved by its samples lies below its sample by at most about its
    # second difference (a parabola's: h^2 g'' / 8 <= |g_-1 - 2 g_0 + g_+1|): the others
    # cannot hold the least value
    dd = np.abs(left - 2.0 * values + right)[local]
    local = local[values[local] - dd <= best]
    for k in local[np.argsort(values[local])][:count]:
        r = minimize_scalar(lambda s: float(np.asarray(g(np.array([s])), float)[0]),
                            bounds=(t[k] - h, t[k] + h), method="bounded",
                            options={"xatol": 1e-6 * period})
        if math.isfinite(r.fun) and r.fun < best:
            best, t_best = float(r.fun), float(r.x)
    return best, t_best


def motion_margins(link, angles_at, t, q1, q2, period: float) -> dict:
    """The margins of the motion ``(t, q1, q2)`` (samples) on ``link``, refined with
    ``angles_at(t) -> (q1, q2)`` (None: the samples' minima): ``transmission``
    (:func:`~hymac.linkage.two_input.singularity.transmission_angles`' names -> least
    angle [rad]), ``servo_leverage`` (``min |du/dq2| / max |du/dq2|`` [-]),
    ``slider_crank`` (the differential machine's: its slider-crank's least transmission
    angle [rad]; absent for the planar linkages) and ``refined`` (whether they are the
    motion's)."""
    sampled = transmission_angles(link, q1, q2)
    slider = _slider_crank_angle(link)
    u2 = np.abs(link.output_derivatives(q1, q2).u2)
    if angles_at is None:
        out = {"transmission": {k: float(np.min(v)) for k, v in sampled.items()},
               "servo_leverage": float(np.min(u2) / np.max(u2)) if np.max(u2) > 0 else 0.0,
               "refined": False}
        if slider is not None:
            out["slider_crank"] = float(np.min(slider(q1, q2)))
        return out
    out = {}
    for name, v in sampled.items():
        out[name] = refined_minimum(
            lambda s, name=name: transmission_angles(link, *angles_at(s))[name],
            t, v, period)[0]
    extra = {}
    if slider is not None:
        extra["slider_crank"] = refined_minimum(lambda s: slider(*angles_at(s)), t,
                                                slider(q1, q2), period)[0]

    def lever(s):
        return np.abs(link.output_derivatives(*angles_at(s)).u2)
    low = refined_minimum(lever, t, u2, period)[0]
    high = -refined_minimum(lambda s: -lever(s), t, -u2, period)[0]
    return {"transmission": out, "servo_leverage": low / high if high > 0 else 0.0,
            "refined": True, **extra}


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
