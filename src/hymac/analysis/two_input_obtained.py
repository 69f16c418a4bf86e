"""How each figure of the two-input comparison was obtained: the motion's or the samples'.

The comparison (:meth:`hymac.analysis.two_input.TwoInputAnalysis.comparison`) reads the
drives' peaks from their extremes and its RMS torques and energies from their integrals;
``summary.json`` marks each extreme ``"exact"``, ``"bounded"`` (with its ``bound``) or
``"sampled"`` and names the integration rule.  The stdout table and the report say the
same from here:

* a **peak** (torque, speed, installed power) is exact when the extreme that gives it, of
  every servo summed or compared, is the motion's (:attr:`Range.peak`'s ``obtained``);
  ``"bounded"`` when one of them is the motion's only to within a bound (path mode: it
  lies inside a passage fit's core) and none is sampled: :func:`bounded_peaks` gives each
  such peak with its bound;
* an **integral** (RMS torque, energies) is exact when every servo's
  :attr:`~hymac.analysis.requirements.DriveRequirement.integrals` holds the quadrature's
  (Gauss-Kronrod with its bound, :mod:`.two_input_exact`), else it is the samples'
  trapezoid rule; a motion with a dwell singularity has its energies so, but its RMS
  torque is the samples' (``torque_rms_obtained``: the motion's diverges,
  :mod:`.two_input_differential`).
"""

from __future__ import annotations

__all__ = ["PEAKS", "INTEGRALS", "figure_obtained", "comparison_obtained", "obtained_note",
           "bounded_peaks"]

#: Comparison keys read from the extremes, and the quantity each reads.
PEAKS = {"installed_peak_power_W": "power", "peak_torque_Nm": "torque",
         "peak_speed_rad_s": "speed"}
#: Comparison keys read from the cycle integrals.
INTEGRALS = ("rms_torque_Nm", "energy_motoring_J", "energy_regenerating_J")
_LABELS = {"installed_peak_power_W": "installed servo peak power",
           "peak_torque_Nm": "peak servo torque", "rms_torque_Nm": "RMS servo torque",
           "peak_speed_rad_s": "peak servo speed", "energy_motoring_J": "servo energy motoring",
           "energy_regenerating_J": "servo energy regenerated"}


def figure_obtained(requirements, key: str) -> str:
    """``"exact"``, ``"bounded"`` or ``"sampled"``: how comparison figure ``key`` of the
    drives ``requirements`` (a sequence of
    :class:`~hymac.analysis.requirements.DriveRequirement`) was obtained (module
    docstring)."""
    if key in PEAKS:
        ranges = [r.range(PEAKS[key]) for r in requirements]
        kinds = {"sampled" if g is None else g.peak.obtained for g in ranges}
        if "sampled" in kinds:
            return "sampled"
        return "bounded" if "bounded" in kinds else "exact"
    elif key in INTEGRALS:
        # a dwell singularity's RMS torque stays the samples' (it diverges for the motion)
        what = "torque_rms_obtained" if key == "rms_torque_Nm" else None
        ok = all(bool(r.integrals) and (what is None or
                                        r.integrals.get(what, "exact") == "exact")
                 for r in requirements)
    else:
        raise KeyError(key)
    return "exact" if ok else "sampled"


def comparison_obtained(analysis) -> dict:
    """``{key: {"hybrid": obtained, "two_servo": obtained}}`` for every figure of
    ``analysis.comparison()`` (a :class:`~hymac.analysis.two_input.TwoInputAnalysis`)."""
    drives = {"hybrid": [analysis.hybrid["servo"]],
              "two_servo": [analysis.two_servo["servo_1"], analysis.two_servo["servo_2"]]}
    return {k: {a: figure_obtained(reqs, k) for a, reqs in drives.items()}
            for k in (*PEAKS, *INTEGRALS)}


def obtained_note(analysis) -> str:
    """One line saying which figures of the comparison are the motion's and which the
    samples' (at ``len(analysis.t)`` points a cycle)."""
    ob = comparison_obtained(analysis)
    sampled = []
    for k, by in ob.items():
        where = [a for a, v in by.items() if v == "sampled"]
        if where:
            sampled.append(_LABELS[k] + ("" if len(where) == 2 else
                                         " (" + ("hybrid" if where == ["hybrid"]
                                                 else "two servos") + ")"))
    kinds = []
    if any(ob[k][a] != "sampled" for k in PEAKS for a in ob[k]):
        kinds.append("peaks: one-sided limits at the knots and refined interior extrema")
    if any(ob["rms_torque_Nm"][a] == "exact" for a in ob["rms_torque_Nm"]):
        kinds.append("RMS and energies: Gauss-Kronrod quadrature, bounds in summary.json")
    elif any(ob[k][a] == "exact" for k in INTEGRALS for a in ob[k]):
        # a dwell singularity: the energies the motion's, its RMS torque diverges
        kinds.append("energies: Gauss-Kronrod quadrature graded toward the dwell "
                     "singularities, bounds in summary.json"
                     + (", the velocity jumps' impulse work included "
                        "(energy_J.at_velocity_jumps)"
                        if getattr(analysis, "velocity_jumps", ()) else ""))
    exact = "the motion's (" + "; ".join(kinds) + ")"
    bounded = bounded_peaks(analysis)
    tail = "" if not bounded else (
        "; bounded (the motion's to within a passage fit's estimated error: the extreme lies "
        "in the fit's core): " + ", ".join(f"{label} {e.describe(unit)}"
                                           for label, e, unit in bounded))
    if not sampled:
        return "figures: all " + exact + tail
    if len(sampled) == len(ob):
        return f"figures: all sampled at {len(analysis.t)} points a cycle (not the motion's)"
    return (f"figures sampled at {len(analysis.t)} points a cycle (not the motion's): "
            + ", ".join(sampled) + "; the others " + exact + tail)


_UNITS = {"power": "W", "torque": "N m", "speed": "rad/s"}
_SERVOS = (("hybrid", "servo", "servo"), ("two_servo", "servo_1", "servo 1"))


def bounded_peaks(analysis) -> list:
    """``[(label, Extreme, unit)]``: each servo's peak (power, torque, speed) of the
    comparison that is ``"bounded"``, e.g. ``("peak servo torque (hybrid servo)",
    Extreme, "N m")``; servo 2 of the two servos, the hybrid's servo itself, is named
    once, as the hybrid's."""
    out = []
    for key, q in PEAKS.items():
        for arrangement, role, name in _SERVOS:
            g = getattr(analysis, arrangement)[role].range(q)
            if g is not None and g.peak.obtained == "bounded":
                what = "servo peak power" if q == "power" else _LABELS[key]
                side = "hybrid" if arrangement == "hybrid" else "two servos"
                out.append((f"{what} ({side} {name})", g.peak, _UNITS[q]))
    return out
