"""How each figure of the two-input comparison was obtained: the motion's or the samples'.

The comparison (:meth:`hymac.analysis.two_input.TwoInputAnalysis.comparison`) reads the
drives' peaks from their extremes and its RMS torques and energies from their integrals;
``summary.json`` marks each extreme ``"exact"`` or ``"sampled"`` and names the integration
rule.  The stdout table and the report say the same from here:

* a **peak** (torque, speed, installed power) is exact when the extreme that gives it, of
  every servo summed or compared, is the motion's (:attr:`Range.peak`'s ``obtained``);
* an **integral** (RMS torque, energies) is exact when every servo's
  :attr:`~hymac.analysis.requirements.DriveRequirement.integrals` holds the quadrature's
  (Gauss-Kronrod with its bound, :mod:`.two_input_exact`), else it is the samples'
  trapezoid rule.
"""

from __future__ import annotations

__all__ = ["PEAKS", "INTEGRALS", "figure_obtained", "comparison_obtained", "obtained_note"]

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
    """``"exact"`` or ``"sampled"``: how comparison figure ``key`` of the drives
    ``requirements`` (a sequence of :class:`~hymac.analysis.requirements.DriveRequirement`)
    was obtained (module docstring)."""
    if key in PEAKS:
        ranges = [r.range(PEAKS[key]) for r in requirements]
        ok = all(g is not None and g.peak.obtained == "exact" for g in ranges)
    elif key in INTEGRALS:
        ok = all(bool(r.integrals) for r in requirements)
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
    if any(ob[k][a] == "exact" for k in PEAKS for a in ob[k]):
        kinds.append("peaks: one-sided limits at the knots and refined interior extrema")
    if any(ob[k][a] == "exact" for k in INTEGRALS for a in ob[k]):
        kinds.append("RMS and energies: Gauss-Kronrod quadrature, bounds in summary.json")
    exact = "the motion's (" + "; ".join(kinds) + ")"
    if not sampled:
        return "figures: all " + exact
    if len(sampled) == len(ob):
        return f"figures: all sampled at {len(analysis.t)} points a cycle (not the motion's)"
    return (f"figures sampled at {len(analysis.t)} points a cycle (not the motion's): "
            + ", ".join(sampled) + "; the others " + exact)
