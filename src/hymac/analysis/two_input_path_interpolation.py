"""Path mode's interpolation bound: how far the figures of the spline through a path's
points may be from those of the path the points sample.

The figures of :mod:`.two_input_path_exact` are exact for the spline
(:class:`~hymac.linkage.two_input.path.ClosedPath`), but the spline is not the path the
points sample: it misses it by its interpolation error, which the inverse kinematics'
Jacobian ``[P_2, -X']`` amplifies into the servo's rates (the acceleration takes the
spline's second derivative).  The error is estimated against the splines of the same
degree through every other point (both halves: the even and the odd points), followed at
the same times: with ``F`` a quantity of the motion (a drive's speed, acceleration, torque
or power at time ``t``), ``F_n`` from the spline of all points, ``F_h`` from a half's and
``F`` the path's,

    B = max over both halves of  sup_t |F_h(t) - F_n(t)|

bounds ``sup_t |F_n(t) - F(t)|`` whenever the half's error is at least twice the full
spline's, ``sup |F_h - F| >= 2 sup |F_n - F|`` (then ``sup |F_h - F_n| >= sup |F_h - F| -
sup |F_n - F| >= sup |F_n - F|``): the assumption is that the points resolve the path, so
that doubling their spacing at least doubles the error (a spline of degree ``k`` converges
like ``h^(k-1)`` in its second derivative where the path is smooth; on the bundled example
the halves' error is 3-5 times the full spline's).  An extreme moves by at most the sup
of its quantity's change, ``|max F_n - max F| <= sup |F_n - F|``, so ``B`` is each
extreme's bound; the integrals' follow from the same differences on the grid (Minkowski
for the RMS torque, ``|max(a, 0) - max(b, 0)| <= |a - b|`` for the energies, twice the
integral of ``|P_1|``'s change for the flywheel's energy fluctuation).  The sup is taken on
the figures' grid (:attr:`~.two_input_path_exact.PathChain.t_s`, at least four points a
piece of the spline), outside the passage cores of either spline (inside, the rates are
the passage fits', their own bound in the figures); the integrals include the cores.

It is an estimate under that stated assumption, not a proof; the figures stay the
spline's, reported with it (``summary.json`` ``path_interpolation_bound``, the stdout line
under the table, the report).  Where a half's spline is refused (too few points, a shape
the half does not resolve) or cannot be followed or evaluated, no bound is given and the
reason is said: the points are then too sparse for an estimate.
"""

from __future__ import annotations

import numpy as np

from hymac.errors import FeasibilityError, InputError
from hymac.linkage.two_input.path import ClosedPath, follow_path
from hymac.linkage.two_input.path_follower import PathFollower

__all__ = ["interpolation_bound", "QUANTITIES", "interpolation_text"]

#: The quantities whose extremes get a bound, with their units (the drives' figures).
QUANTITIES = {"speed": "rad/s", "acceleration": "rad/s^2", "torque": "N m", "power": "W"}
_SERVO = ("hybrid", "servo")
_MOTOR = ("hybrid", "constant_speed_motor")


def _half_chain(chain, half, run):
    """The chain of the spline through ``half`` (every other point), followed at the
    samples of ``chain`` (``run``: ``(t, q1, w1, q2_start, allow_branch_change)``)."""
    from hymac.analysis.two_input_path_exact import PathChain
    t, q1, w1, q2s, allow = run
    pm = follow_path(chain.link, half, t, q1, np.full_like(t, w1), np.zeros_like(t), q2s,
                     allow_branch_change=allow)
    if pm.unrepaired:
        raise FeasibilityError("path", "every other point", "a passage of its spline no "
                               "smooth fit joins")
    return PathChain(chain.link, PathFollower(chain.link, half, pm), chain.drives)


def interpolation_bound(chain, path, run) -> dict:
    """The interpolation bound of path mode's figures (module docstring).

    Parameters
    ----------
    chain : PathChain
        The analysis of the spline through all of ``path``'s points.
    path : ClosedPath
    run : tuple
        ``(t, q1, w1, q2_start, allow_branch_change)``: the samples, the constant-speed
        crank (angles and its constant speed) and the servo's start, as the path was
        followed. [s, rad, rad/s, rad, -]

    Returns
    -------
    dict
        ``{"estimated": True, "method", "points", "half_points", "degree", "drives":
        {"hybrid.servo": {"speed_rad_s", ..., "torque_rms_Nm", "energy_motoring_J",
        "energy_regenerating_J"}, ...}, "flywheel": {"mean_power_W",
        "energy_fluctuation_J"}}``, or ``{"estimated": False, "reason"}``.
    """
    n = len(path.points)
    method = (f"the splines of degree {path.degree} through every other point (both halves, "
              f"{(n + 1) // 2} and {n // 2} points) against the spline through all {n}, "
              "followed at the same times, the largest change on the figures' grid; a bound "
              "if halving the points at least doubles the error")
    tg = chain.t_s
    try:
        base, st = chain.evaluate(tg), chain.state(tg)
        changes, core = [], st.in_passage.copy()
        for j in (0, 1):
            where = None if path.where is None else tuple(path.where)[j::2]
            half = ClosedPath(path.points[j::2], where, path.degree)
            other = _half_chain(chain, half, run)
            vals, sh = other.evaluate(tg), other.state(tg)
            if not np.all(sh.resolved) or not all(np.all(np.isfinite(v)) for v in vals.values()):
                raise FeasibilityError("path", "every other point", "its spline could not "
                                       "be followed at every point of the grid")
            core |= sh.in_passage
            changes.append({k: vals[k] - base[k] for k in base})
    except (InputError, FeasibilityError, ValueError) as e:
        why = getattr(e, "constraint", None) or str(e)
        return {"estimated": False, "method": method,
                "reason": f"the spline of degree {path.degree} through every other point is "
                          f"not usable ({why}): the points are too sparse for an estimate of "
                          "their interpolation error at this degree"}
    period = chain.period
    out = {"estimated": True, "method": method, "points": n, "half_points": n // 2,
           "degree": int(path.degree), "drives": {}}
    keep = ~core if np.any(~core) else np.ones_like(core)
    for key in {k[0] for k in base}:
        d = {q: max(float(np.max(np.abs(c[(key, q)][keep]))) for c in changes)
             for q in QUANTITIES}
        rows = {f"{q}_{u.replace(' ', '').replace('/', '_').replace('^', '')}": v
                for (q, u), v in zip(QUANTITIES.items(), d.values())}
        rows["torque_rms_Nm"] = max(float(np.sqrt(np.mean(c[(key, "torque")] ** 2)))
                                    for c in changes)
        energy = max(float(np.mean(np.abs(c[(key, "power")]))) * period for c in changes)
        rows["energy_motoring_J"] = rows["energy_regenerating_J"] = energy
        out["drives"][".".join(key)] = rows
    dp1 = max(float(np.mean(np.abs(c[(_MOTOR, "power")]))) for c in changes)
    out["flywheel"] = {"mean_power_W": dp1, "energy_fluctuation_J": 2.0 * dp1 * period}
    return out


def interpolation_text(bound: dict) -> str:
    """The bound in one line (stdout, the report): the hybrid servo's figures."""
    if not bound.get("estimated"):
        return ("path interpolation: the figures are the spline's; no bound of the points' "
                "interpolation error: " + bound["reason"])
    s = bound["drives"][".".join(_SERVO)]
    return ("path interpolation: the figures are the spline's through the "
            f"{bound['points']} points; the path they sample may move them by up to (hybrid "
            f"servo) peak speed {s['speed_rad_s']:.2g} rad/s, acceleration "
            f"{s['acceleration_rad_s2']:.2g} rad/s^2, peak torque {s['torque_Nm']:.2g} N m, "
            f"peak power {s['power_W']:.2g} W, RMS torque {s['torque_rms_Nm']:.2g} N m, "
            f"energies {s['energy_motoring_J']:.2g} J (estimated from {bound['method']}; "
            "every drive's in summary.json, path_interpolation_bound)")
