"""The sizing orchestrator: for each motion of a rig and each arrangement, the smallest
catalogue servo and constant-speed motor that pass the checks of
:mod:`hymac.studies.sizing`, and a verdict: hybrid against programmable servo rating
(thesis 7.4, 9.2(ii)), and what the constant-speed motor must supply.

The thesis' own conclusion to compare with (9.2, summary table): the hybrid servo
requirement is *reduced* for R-R, *doubled* for R-D-R and *increased* for R-R-D; the
reversed configuration (9.2(iii)) is "not good" for every motion.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence


from hymac.analysis.analyse import MotionAnalysis, analyse_motion
from hymac.rig import Rig
from hymac.drives.catalogue import Catalogue
from hymac.errors import InputError
from hymac.studies.sizing import Selection, SizingRules, load_inertia, select_motor

__all__ = ["MotionSizing", "SizingResult", "size_motion", "size_rig", "THESIS_9_2",
           "SIZED_ARRANGEMENTS"]

#: The servo requirement of the hybrid against the programmable drive, thesis 9.2 table.
THESIS_9_2 = {"rr": "reduced", "rdr": "doubled", "rrd": "increased"}
SIZED_ARRANGEMENTS = ("programmable", "hybrid", "reversed")


@dataclass(frozen=True)
class MotionSizing:
    """Motor choices for one motion.

    Attributes
    ----------
    name : str
        Motion key.
    analysis : MotionAnalysis
    servo : dict of Selection
        Per arrangement.
    constant_speed_motor : dict of Selection
        Per arrangement that has one.
    verdict : dict
        Hybrid vs programmable and what the constant-speed motor supplies.
    """

    name: str
    analysis: MotionAnalysis
    servo: dict
    constant_speed_motor: dict
    verdict: dict

    def summary(self) -> dict:
        arr = {}
        for a, sel in self.servo.items():
            entry = {"servo": sel.as_dict()}
            if a in self.constant_speed_motor:
                entry["constant_speed_motor"] = self.constant_speed_motor[a].as_dict()
            arr[a] = entry
        return {"period_s": self.analysis.period, "warnings": list(self.analysis.warnings),
                "arrangements": arr, "verdict": self.verdict}


@dataclass(frozen=True)
class SizingResult:
    """Result of :func:`size_rig`."""

    rig: Rig
    catalogue: Catalogue
    rules: SizingRules
    motions: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """The content of ``summary.json`` of ``hymac size``."""
        r = self.rules
        return {"rig": self.rig.name, "catalogue": self.catalogue.source,
                "rules": {"torque_margin": r.torque_margin, "rms_margin": r.rms_margin,
                          "speed_margin": r.speed_margin, "max_inertia_ratio": r.max_inertia_ratio,
                          "capacitor_energy_J": r.capacitor_energy, "order": r.order},
                "motions": {k: m.summary() for k, m in self.motions.items()}}


def _peak_power(req) -> float:
    """Peak |power| of a drive from its figures (exact where the analysis has them). [W]"""
    return abs(req.figures().power.peak.value)


def _rating(sel: Selection) -> dict | None:
    if sel.chosen is None:
        return None
    m = sel.chosen.motor
    return {"motor": m.name, "rated_torque_Nm": m.rated_torque, "peak_torque_Nm": m.peak_torque,
            "rated_power_W": m.rated_power, "illustrative": m.illustrative}


def _binding(sel: Selection) -> str | None:
    """The check with the least margin of the chosen motor (what sized it)."""
    if sel.chosen is None:
        return None
    return min(sel.chosen.checks.values(), key=lambda c: c.margin).name


def _verdict(name: str, m: MotionAnalysis, servo: dict, constant: dict) -> dict:
    out: dict = {}
    prog, hyb = m.arrangements.get("programmable"), m.arrangements.get("hybrid")
    if prog is not None and hyb is not None:
        p_prog, p_hyb = _peak_power(prog.servo), _peak_power(hyb.servo)
        ratio = p_hyb / p_prog if p_prog > 0 else None
        rp, rh = _rating(servo["programmable"]), _rating(servo["hybrid"])
        if rp is None or rh is None:
            rating = "not comparable: no catalogue motor passes for " + \
                     " and ".join(a for a, r in (("programmable", rp), ("hybrid", rh)) if r is None)
        elif rh["rated_power_W"] < rp["rated_power_W"]:
            rating = "the hybrid needs a smaller servo than the programmable drive"
        elif rh["rated_power_W"] > rp["rated_power_W"]:
            rating = "the hybrid needs a larger servo than the programmable drive"
        else:
            rating = "the hybrid and the programmable drive need the same servo"
        word = None if ratio is None else ("reduced" if ratio < 0.9 else
                                           "about the same" if ratio <= 1.1 else "increased")
        binding = {a: _binding(servo[a]) for a in ("programmable", "hybrid")}
        out["hybrid_vs_programmable"] = {
            "binding_check": binding,
            "servo_peak_power_W": {"programmable": p_prog, "hybrid": p_hyb},
            "peak_power_ratio": ratio, "requirement": word,
            "servo_rms_torque_Nm": {"programmable": prog.servo.torque_rms,
                                    "hybrid": hyb.servo.torque_rms},
            "chosen": {"programmable": rp, "hybrid": rh}, "rating": rating,
            "thesis_9_2": THESIS_9_2.get(name),
            # a dwell singularity makes every peak a figure of the sampling (thesis 6.3.3)
            "sampling_dependent": bool(m.singularities)}
        c = hyb.constant_speed_motor.figures()
        out["constant_speed_motor_supplies"] = {
            "speed_rad_s": hyb.constant_speed,
            "mean_power_W": c.mean_power,
            "peak_power_W": c.power.max.value, "peak_torque_Nm": abs(c.torque.peak.value),
            "rms_torque_Nm": c.torque_rms, "energy_motoring_J": c.energy_motoring,
            "energy_regenerating_J": c.energy_regenerating,
            "obtained": c.power.obtained if c.power.obtained == "exact" else f"sampled at {c.sampling}",
            "chosen": _rating(constant["hybrid"])}
    if "reversed" in servo and "hybrid" in servo and hyb is not None:
        rev = m.arrangements["reversed"]
        out["reversed_vs_hybrid"] = {
            "servo_peak_power_ratio": _peak_power(rev.servo) / max(_peak_power(hyb.servo), 1e-300),
            "chosen": _rating(servo["reversed"])}
    return out


def size_motion(rig: Rig, analysis: MotionAnalysis, catalogue: Catalogue,
                rules: SizingRules = SizingRules()) -> MotionSizing:
    """Select motors for every sized arrangement present in ``analysis``.

    Parameters
    ----------
    rig : Rig
        The rig the analysis was made on (its motors' rotor inertias are in the requirements).
    analysis : MotionAnalysis
        From :func:`~hymac.analysis.analyse.analyse_motion`.
    catalogue : Catalogue
    rules : SizingRules
    """
    servo, constant = {}, {}
    for a in SIZED_ARRANGEMENTS:
        res = analysis.arrangements.get(a)
        if res is None:
            continue
        c = res.coupling
        js, jm = rig.servo_motor.inertia, rig.constant_speed_motor.inertia
        servo[a] = select_motor(res.servo, js,
                                load_inertia(analysis.inertia, c.k_servo, c.inertia_servo, js),
                                catalogue, analysis.period, rules)
        if res.constant_speed_motor is not None:
            constant[a] = select_motor(
                res.constant_speed_motor, jm,
                load_inertia(analysis.inertia, c.k_constant, c.inertia_constant, jm),
                catalogue, analysis.period, rules, inertia_check=False,
                drive="constant-speed")
    return MotionSizing(analysis.name, analysis, servo, constant,
                        _verdict(analysis.name, analysis, servo, constant))


def size_rig(rig: Rig, catalogue: Catalogue, motions: Sequence[str] | None = None,
             rules: SizingRules = SizingRules(), points: int | None = None) -> SizingResult:
    """Analyse and size every motion in ``motions`` (default: all of the rig's) for the
    programmable, hybrid and reversed arrangements."""
    names = list(rig.motions) if motions is None else list(motions)
    out = {}
    for n in names:
        if n not in rig.motions:
            raise InputError("motion", n, f"must be one of {', '.join(rig.motions)}")
        m = analyse_motion(rig, rig.motions[n], arrangements=list(SIZED_ARRANGEMENTS),
                           points=points, step_study=False)
        out[n] = size_motion(rig, m, catalogue, rules)
    return SizingResult(rig, catalogue, rules, out)
