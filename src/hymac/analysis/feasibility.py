"""Feasibility of a designed motion on a linkage: reported, not hidden.

The checks, each with the thesis passage it answers:

* the motion stays inside the stroke (a slider-crank cannot go past its dead centres);
* a dwell at a dead centre (R-D-R's top dead centre, R-R-D's bottom dead centre, thesis
  2.3.2-2.3.3) is reached or left with non-zero slider jerk.  Near a dead centre
  x_dc - x ~ c delta^2 (delta the crank angle from it), while a law with zero velocity and
  acceleration at the dwell gives x_dc - x ~ |j| tau^3 / 6 (tau the time to the dwell), so
  delta ~ tau^1.5, the crank speed ~ tau^0.5 and the crank acceleration ~ tau^-0.5: it is
  unbounded, the required torque has no finite peak, and any finite figure is set by the
  sampling step (the thesis' "numerical problem", 6.3.3, and its "step change" remark in
  2.3.2).  The cure is a law with zero jerk at the dwell (a septic through x, v, a, j);
* the designed motion jumps at a knot (:func:`jump_findings`): a position jump needs an
  infinite output velocity, a velocity jump an infinite acceleration (neither is
  realisable; the figures either side are one-sided limits), an acceleration jump a torque
  step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DwellSingularity", "dwell_singularities", "SpeedStep", "dead_centre_speed_steps",
           "step_dependence", "cure_text", "jump_findings"]


@dataclass(frozen=True)
class DwellSingularity:
    """A knot where the slider meets a dead centre with v = a = 0 and jerk != 0.

    Attributes
    ----------
    knot : int
        Knot index in the profile.
    time : float
        Knot time. [s]
    dead_centre : str
        ``"outer"`` (x = 0) or ``"inner"`` (x = stroke).
    side : str
        ``"arriving"`` (jerk from the left, the crank stops) or ``"leaving"`` (from the right).
    jerk : float
        The one-sided slider jerk. [m/s^3]
    """

    knot: int
    time: float
    dead_centre: str
    side: str
    jerk: float

    def describe(self) -> str:
        where = "bottom (x = 0)" if self.dead_centre == "outer" else "top (x = stroke)"
        verb = "comes to rest at" if self.side == "arriving" else "leaves, from rest,"
        return (f"at t = {self.time * 1e3:.4g} ms (knot {self.knot}) the slider {verb} the "
                f"{where} dead centre with v = a = 0 and jerk {self.jerk:.4g} m/s^3 != 0: the crank "
                "acceleration is unbounded there (crank angle ~ tau^1.5), so the peak crank "
                "acceleration, torques and servo power depend on the sampling step")


def dwell_singularities(profile, stroke: float, *, rel_tol: float = 1e-9) -> list[DwellSingularity]:
    """Find the knots where a dead-centre dwell is met with non-zero jerk.

    Parameters
    ----------
    profile : MotionProfile
        The designed slider motion.
    stroke : float
        Linkage stroke; x = 0 and x = stroke are the dead centres. [m]
    rel_tol : float
        Tolerance relative to the stroke (and to the profile's scales) for "at the dead
        centre" and "zero velocity/acceleration". [-]
    """
    period = profile.period
    x_tol = rel_tol * stroke + 1e-12
    v_tol = rel_tol * stroke / period + 1e-12
    a_tol = rel_tol * stroke / period ** 2 + 1e-12
    j_tol = 1e-6 * stroke / period ** 3
    found = []
    for i, t in enumerate(profile.knot_times[:-1] if _closes(profile) else profile.knot_times):
        left, right = profile.one_sided(i)
        for side, vals in (("arriving", left), ("leaving", right)):
            x, v, a, j = vals[0], vals[1], vals[2], vals[3]
            if abs(v) > v_tol or abs(a) > a_tol:
                continue
            if abs(x) <= x_tol:
                dc = "outer"
            elif abs(x - stroke) <= x_tol:
                dc = "inner"
            else:
                continue
            if abs(j) > j_tol:
                found.append(DwellSingularity(i, float(t), dc, side, float(j)))
    return found


@dataclass(frozen=True)
class SpeedStep:
    """A knot where the slider rests at a dead centre and its acceleration steps, so the
    crank speed must step: near the dead centre x_dc - x ~ c delta^2 and a ~ 2 c w^2,
    hence w = sqrt(a / c) on each side.  A speed step needs an infinite crank acceleration
    (a torque impulse); the thesis' R-R-D does this when it leaves its final dwell.

    Attributes
    ----------
    knot : int
    time : float  [s]
    dead_centre : str  ``"outer"`` or ``"inner"``
    speed_before, speed_after : float  crank speed magnitudes either side. [rad/s]
    """

    knot: int
    time: float
    dead_centre: str
    speed_before: float
    speed_after: float

    def describe(self) -> str:
        where = "bottom (x = 0)" if self.dead_centre == "outer" else "top (x = stroke)"
        return (f"at t = {self.time * 1e3:.4g} ms (knot {self.knot}) the slider rests at the "
                f"{where} dead centre while its acceleration steps, so the crank speed must jump "
                f"from {self.speed_before:.4g} to {self.speed_after:.4g} rad/s: an infinite crank "
                "acceleration (a torque impulse) that no sampled figure shows; make the "
                "acceleration continuous there")


def dead_centre_speed_steps(profile, linkage, *, rel_tol: float = 1e-6) -> list[SpeedStep]:
    """Find the knots where the crank speed must step (see :class:`SpeedStep`).

    Parameters
    ----------
    profile : MotionProfile
    linkage : Linkage
        Needs ``stroke``, ``dead_centres`` (crank angles of x = 0 and x = stroke) and
        ``ratio_derivative``.
    rel_tol : float
        Tolerance on the speed difference, relative to the larger speed or to the mean
        speed of one turn per cycle, whichever is larger. [-]
    """
    stroke = linkage.stroke
    curvature = [abs(float(linkage.ratio_derivative(th))) for th in linkage.dead_centres]
    x_tol, v_tol = 1e-9 * stroke + 1e-12, 1e-9 * stroke / profile.period + 1e-12
    found = []
    n = len(profile.knot_times) - (1 if _closes(profile) else 0)
    for i in range(n):
        left, right = profile.one_sided(i)
        if abs(left[1]) > v_tol or abs(right[1]) > v_tol or abs(left[0] - right[0]) > x_tol:
            continue
        if abs(left[0]) <= x_tol:
            dc, c = "outer", curvature[0]
        elif abs(left[0] - stroke) <= x_tol:
            dc, c = "inner", curvature[1]
        else:
            continue
        w = [float(np.sqrt(max(abs(side[2]), 0.0) / c)) for side in (left, right)]
        if abs(w[1] - w[0]) > rel_tol * max(w[0], w[1], 2.0 * np.pi / profile.period):
            found.append(SpeedStep(i, float(profile.knot_times[i]), dc, w[0], w[1]))
    return found


def _closes(profile) -> bool:
    """True when the last knot is the periodic image of knot 0 (t_last = period)."""
    return abs(profile.knot_times[-1] - (profile.knot_times[0] + profile.period)) < 1e-12


def step_dependence(evaluate_peak, base_step: float, factors=(1, 2, 4, 8, 16)) -> dict:
    """How a peak figure changes with the sampling step.

    Parameters
    ----------
    evaluate_peak : callable
        ``evaluate_peak(step) -> dict[str, float]`` of peak figures at sampling step ``step``.
    base_step : float
        The coarsest step (e.g. the thesis' numerical step). [s]
    factors : sequence of int
        The step is divided by each.

    Returns
    -------
    dict
        ``{"step_s": [...], "<figure>": [...], "<figure>_exponent": p}`` where p is the
        least-squares slope of log(peak) against log(step); a bounded figure has p ~ 0, the
        dwell singularity gives p ~ -0.5.
    """
    steps = [base_step / f for f in factors]
    rows = [evaluate_peak(s) for s in steps]
    out: dict = {"step_s": steps}
    for key in rows[0]:
        values = np.array([r[key] for r in rows], float)
        out[key] = values.tolist()
        if np.all(values > 0):
            out[f"{key}_exponent"] = float(np.polyfit(np.log(steps), np.log(values), 1)[0])
    return out


def cure_text() -> str:
    """The remedy hymac suggests for a dwell singularity."""
    return ("use a law with zero jerk where the slider comes to rest at the dead centre, e.g. "
            "septic segments through (t, x, v, a, j) with j = 0 there (knot rows of 5 values "
            "in the config) or a 4-5-6-7 polynomial cam law (cycloidal and modified-sine laws "
            "have non-zero end jerk); see dwell-cure.toml from `hymac examples`")


def jump_findings(profile, output: str = "slider", unit: str = "m",
                  torque: str = "crank") -> list[str]:
    """The designed motion's jumps at its knots (:meth:`MotionProfile.discontinuities
    <hymac.motion.profile.MotionProfile.discontinuities>`, the periodic wrap at knot 0), one
    warning each, worded for the linkage: ``output`` names what moves (``"slider"``, the
    two-input machines' ``"output"``), ``unit`` its position unit and ``torque`` the drive
    whose torque steps with the acceleration.

    Returns
    -------
    list of str
        ``"the designed slider position jumps at t = ... ms (knot k): a -> b m -- the motion
        is not realisable (infinite velocity)"``; a velocity jump: ``(infinite
        acceleration)``; an acceleration jump: the torque steps there.
    """
    out = []
    for d in profile.discontinuities():
        if d.order > 2:
            continue
        what = ("position", "velocity", "acceleration")[d.order]
        units = (unit, f"{unit}/s", f"{unit}/s^2")[d.order]
        out.append(f"the designed {output} {what} jumps at t = {d.time * 1e3:.4g} ms "
                   f"(knot {d.knot_index}): {d.left:.6g} -> {d.right:.6g} {units}"
                   + (f" — the {torque} torque steps there" if d.order == 2 else
                      " — the motion is not realisable (infinite "
                      + ("velocity)" if d.order == 0 else "acceleration)")))
    return out
