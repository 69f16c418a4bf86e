"""The analysis orchestrator: from designed slider motions to the servo requirements of every
arrangement (thesis chapters 2, 3, 6.3, 7.4).

Pipeline for one motion::

    profile x(t) --sample--> x, v, a, j
      --linkage.inverse_kinematics--> theta_3, w_3, alpha_3            (3.2.1)
      --linkage.crank_torque--> T_3 = J alpha_3 + 1/2 J' w_3^2          (3.3.3, 4.2)
      --analyse_arrangement, each arrangement--> theta_1, theta_2, T_1, T_2, P_1, P_2  (3.4, 6.3, 7.4)

:func:`analyse` returns an :class:`AnalysisResult`; the CLI and the report read only that.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from hymac.analysis.extremes import motion_extremes, sampled_extremes
from hymac.analysis.feasibility import (cure_text, dead_centre_speed_steps,
                                        dwell_singularities, jump_findings, step_dependence)
from hymac.analysis.split import analyse_arrangement
from hymac.rig import MotionSpec, Rig
from hymac.drivetrain.arrangement import ARRANGEMENTS, coupling
from hymac.errors import InputError
from hymac._validate import COUNT_LIMITS
from hymac.results.figures import drive_figures

__all__ = ["MotionAnalysis", "AnalysisResult", "analyse", "analyse_motion", "METHODS",
           "comparison", "reversed_comparison", "REVERSED_RATIOS", "motion_energies"]

METHODS = ("analytic", "forward", "backward", "central", "five-point")


@dataclass(frozen=True)
class MotionAnalysis:
    """Everything hymac computed for one designed motion.

    Arrays are on ``points`` equally spaced samples of one period (end point excluded).

    Attributes
    ----------
    name : str
        Motion key.
    spec : MotionSpec
        The motion as configured.
    t, x, v, a, j : ndarray
        Designed slider motion. [s, m, m/s, m/s^2, m/s^3]
    theta, omega, alpha : ndarray
        Crank motion that makes it. [rad, rad/s, rad/s^2]
    singular : ndarray of bool
        Samples where the crank acceleration is unbounded.
    inertia, inertia_slope : ndarray
        Effective crank inertia J(theta) and dJ/dtheta. [kg m^2, kg m^2/rad]
    crank_torque : ndarray
        Inverse-dynamics torque on the crank. [N m]
    revolutions : float
        Crank revolutions per cycle.
    arrangements : dict
        :class:`ArrangementResult` per arrangement name.
    uniform : dict
        The fundamental motion (crank at its mean speed): ``theta, omega, x, crank_torque``.
    warnings : list of str
        Everything a designer must know before trusting the figures.
    singularities : list of DwellSingularity
    step_study : dict or None
        Peak figures against the sampling step when the motion is singular.
    extremes : dict
        ``{"speed", "acceleration", "torque", "power": Range}`` of the crank: the motion's
        extremes (:mod:`hymac.analysis.extremes`), sampled (with the sampling) where there
        is none (an unbounded acceleration, a finite-difference ``method``).
    jumps : list of Jump
        Where the crank's quantities jump (at knots), both one-sided values.
    reversed_programmable : ArrangementResult or None
        The servo alone on the casing (the reversed arrangement's like-with-like basis,
        :func:`comparison`), with its extremes; None when ``reversed`` was not analysed.
    """

    name: str
    spec: MotionSpec
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    singular: np.ndarray
    inertia: np.ndarray
    inertia_slope: np.ndarray
    crank_torque: np.ndarray
    revolutions: float
    arrangements: dict
    uniform: dict
    warnings: list
    singularities: list = field(default_factory=list)
    step_study: dict | None = None
    method: str = "analytic"
    output_unit: str = "m"
    extremes: dict = field(default_factory=dict)
    jumps: list = field(default_factory=list)
    reversed_programmable: object = None

    @property
    def period(self) -> float:
        return self.spec.profile.period

    @property
    def process_load_work(self) -> float | None:
        """Work the motion's process load takes per cycle, -sum F v dt over the periodic
        samples (None without a load). [J] (a rocker: [N m rad] = [J])"""
        if self.spec.load is None:
            return None
        force = np.asarray(self.spec.load(self.t, self.x, self.v), float)
        return -float(np.sum(force * self.v)) * self.period / len(self.t)


@dataclass(frozen=True)
class AnalysisResult:
    """Result of :func:`analyse`: the rig and one :class:`MotionAnalysis` per motion."""

    rig: Rig
    motions: dict

    def summary(self) -> dict:
        """The content of ``summary.json`` (see the README for its shape)."""
        out = {"rig": {"name": self.rig.name, "source": self.rig.source,
                       "basic_ratio": self.rig.differential.basic_ratio,
                       "belt_ratio": self.rig.differential.belt_ratio,
                       "servo_reduction": self.rig.differential.servo_reduction,
                       "casing_reduction": self.rig.differential.casing_reduction,
                       "stroke_m": self.rig.linkage.stroke},
               "motions": {}}
        for name, m in self.motions.items():
            comp = comparison(m)
            arr = {}
            for key, res in m.arrangements.items():
                entry = {"constant_speed_rad_s": res.constant_speed,
                         "follows_design": res.follows_design}
                for role in ("servo", "constant_speed_motor"):
                    req = getattr(res, role)
                    if req is not None:
                        entry[role] = req.metrics()
                arr[key] = entry
            out["motions"][name] = {
                "period_s": m.period, "points": int(len(m.t)), "method": m.method,
                "crank_revolutions": m.revolutions,
                # the crank as a drive (torque it needs, its speed and power), by the one
                # rule of every drive figure
                "crank": {**drive_figures(m.t, m.crank_torque, m.omega, m.alpha, periodic=True,
                                          period=m.period, extremes=m.extremes or None).to_dict(),
                          "jumps": [j.to_dict() for j in m.jumps]},
                "warnings": list(m.warnings),
                "process_load": None if m.spec.load is None else {
                    "position": list(m.spec.load.position), "force": list(m.spec.load.force),
                    "stroke": m.spec.load.stroke, "work_per_cycle_J": m.process_load_work},
                "singularities": [s.__dict__ for s in m.singularities],
                "step_study": m.step_study,
                "arrangements": arr,
                "comparison": comp,
                "reversed_comparison": reversed_comparison(m, comp),
            }
        return out


def _servo_row(req) -> dict:
    """Peak and RMS servo figures of one drive (its :meth:`DriveRequirement.figures`, so
    exact extremes where the analysis has them) and how the peaks were obtained."""
    f = req.figures()
    ranges = (f.torque, f.speed, f.power)
    obtained = "exact" if all(r.obtained == "exact" for r in ranges) else \
        f"sampled at {f.sampling}"
    return {"peak_torque_Nm": abs(f.torque.peak.value), "rms_torque_Nm": f.torque_rms,
            "peak_speed_rad_s": abs(f.speed.peak.value), "peak_power_W": abs(f.power.peak.value),
            "energy_motoring_J": f.energy_motoring, "obtained": obtained}


#: Figure -> its ratio's name in :func:`comparison`.
_RATIOS = {"peak_torque_Nm": "peak_torque_ratio", "rms_torque_Nm": "rms_torque_ratio",
           "peak_speed_rad_s": "peak_speed_ratio", "peak_power_W": "peak_power_ratio",
           "energy_motoring_J": "energy_motoring_ratio"}

#: The like-with-like comparisons of the reversed arrangement (thesis 9.2(iii)):
#: name -> (numerator, denominator).
REVERSED_RATIOS = {
    "hybrid/programmable": ("hybrid", "programmable"),
    "reversed/reversed-programmable": ("reversed", "reversed-programmable"),
    "reversed-programmable/programmable": ("reversed-programmable", "programmable"),
    "reversed/hybrid": ("reversed", "hybrid"),
}


def _reversed_programmable(m: MotionAnalysis):
    """The servo alone on the casing through the belt, the sleeve held still: the
    programmable drive of the reversed configuration (its servo carries J_a g^2, eq. 4.2),
    so that the reversed hybrid is compared with the like drive (thesis 9.2(iii))."""
    if m.reversed_programmable is not None:
        return m.reversed_programmable
    rev = m.arrangements.get("reversed")
    if rev is None or rev.servo is None:
        return None
    return analyse_arrangement(_reversed_programmable_coupling(rev.coupling), m.t, m.theta,
                               m.omega, m.alpha, m.crank_torque, m.period, m.revolutions)


def _reversed_programmable_coupling(reversed_coupling):
    """The reversed arrangement's coupling with the constant-speed motor taken away."""
    return replace(reversed_coupling, arrangement="reversed-programmable", k_constant=0.0,
                   inertia_constant=0.0, constant_member=None)


def comparison(m: MotionAnalysis) -> dict:
    """Servo figures of each arrangement and their ratios (thesis 7.4 table, 9.2(iii)).

    One row per arrangement with a servo, plus ``reversed-programmable`` (the servo alone
    on the casing, :func:`_reversed_programmable`) when ``reversed`` was analysed.  Each row
    has the peak torque, RMS torque, peak speed, peak |power| and motoring energy, how the
    peaks were obtained, and each figure's ratio to the like programmable drive: the
    reversed rows to ``reversed-programmable``, the others to ``programmable`` (None when
    that was not analysed); ``ratio_to`` names it.
    """
    reqs = {k: r.servo for k, r in m.arrangements.items() if r.servo is not None}
    rp = _reversed_programmable(m)
    if rp is not None:
        reqs["reversed-programmable"] = rp.servo
    rows = {k: _servo_row(r) for k, r in reqs.items()}
    out = {}
    for key, row in rows.items():
        basis = "reversed-programmable" if key.startswith("reversed") else "programmable"
        base = rows.get(basis)
        out[key] = {**row, "ratio_to": basis if base is not None else None}
        for fig, ratio in _RATIOS.items():
            ref = None if base is None else base[fig]
            out[key][ratio] = row[fig] / ref if ref else None
    return out


def reversed_comparison(m: MotionAnalysis, comp: dict | None = None) -> dict | None:
    """The reversed arrangement like with like (thesis 9.2(iii)): the speed, torque and
    power ratios of :data:`REVERSED_RATIOS`, which of them the thesis' "nearly 6 times"
    is, and why the dwell-motion ratios depend on the sampling; None without ``reversed``.

    The thesis' "the requirements from the servo-motor was increased nearly 6 times for
    the reversed configuration" follows its gear argument: the servo's reduction to the
    crank is 1/((1-rho) g) on the casing against 1/rho on the sleeve, rho/((1-rho) g) =
    5.3 times more, so the servo must turn 5.3 times faster for the same crank motion --
    the peak *speed* ratio of the reversed to the original drive.  Torque and power do not
    scale by it (the servo then also carries the annulus, J_a g^2, and the crank torque
    reaches it through a larger ratio).
    """
    comp = comparison(m) if comp is None else comp
    if "reversed" not in comp:
        return None
    ratios = {}
    for name, (num, den) in REVERSED_RATIOS.items():
        if num in comp and den in comp:
            a, b = comp[num], comp[den]
            ratios[name] = {
                "speed": a["peak_speed_rad_s"] / b["peak_speed_rad_s"] if b["peak_speed_rad_s"] else None,
                "torque": a["peak_torque_Nm"] / b["peak_torque_Nm"] if b["peak_torque_Nm"] else None,
                "rms_torque": a["rms_torque_Nm"] / b["rms_torque_Nm"] if b["rms_torque_Nm"] else None,
                "power": a["peak_power_W"] / b["peak_power_W"] if b["peak_power_W"] else None}
    d = m.arrangements["reversed"].coupling.differential
    gear = d.basic_ratio / ((1.0 - d.basic_ratio) * d.belt_ratio)
    out = {"ratios": ratios, "gear_ratio": gear,
           "thesis_nearly_6_times": (
               f"thesis 9.2(iii): the servo's requirements 'increased nearly 6 times' in the "
               f"reversed configuration; that is its gear argument, rho/((1-rho) g) = {gear:.3g}: "
               "the servo on the casing must turn that much faster, i.e. the peak-speed "
               "ratio of the reversed to the original drive (reversed/hybrid speed "
               + (f"{ratios['reversed/hybrid']['speed']:.3g}" if "reversed/hybrid" in ratios else "-")
               + ", reversed-programmable/programmable speed "
               + (f"{ratios['reversed-programmable/programmable']['speed']:.3g}"
                  if "reversed-programmable/programmable" in ratios else "-")
               + "); the torque and power ratios are not that number"),
           "sampling": None}
    if m.singularities:
        out["sampling"] = (
            f"{m.name}: the motion dwells at a dead centre, where the crank acceleration (and "
            "so the servo torque and power) is unbounded or nearly so; the sampled peak torque "
            f"and power grow as the {len(m.t)} samples approach the dead centre, so the torque "
            "and power ratios here depend on the sampling; the speed ratio, bounded, does not")
    return out


def analyse_motion(rig: Rig, spec: MotionSpec, arrangements: Sequence[str] = ARRANGEMENTS,
                   points: int | None = None, method: str = "analytic",
                   slider_force: Callable | None = None, step_study: bool = True,
                   exact: bool = True, findings: bool = True) -> MotionAnalysis:
    """Analyse one motion on ``rig`` for the given arrangements.

    Parameters
    ----------
    rig : Rig
        Machine parameters.
    spec : MotionSpec
        The designed motion.
    arrangements : sequence of str
        Any of :data:`~hymac.drivetrain.arrangement.ARRANGEMENTS`.
    points : int or None
        Samples per cycle (>= 16).  None: 360, or with a finite-difference ``method`` the
        thesis' step ``spec.numerical_step`` when the motion gives one.
    method : str
        ``"analytic"`` (default) or one of the thesis' finite-difference routes (3.2.1).
    slider_force : callable or None
        External force on the slider, ``F(t, x, v) -> N`` (positive along +x); None uses
        the motion's configured process load, if any. [N]
    step_study : bool
        Also evaluate the peaks at finer steps when the motion has a dwell singularity.
    exact : bool
        Dead-centre-exact samples (split about their knots) and the motion's exact
        extremes (:mod:`hymac.analysis.extremes`); False: the previous route (samples of
        ``x`` alone, extremes of the samples), kept for comparison and benchmarks.
    findings : bool
        Look for the motion's feasibility findings (its discontinuities, dwell
        singularities and dead-centre speed steps: ``warnings`` and ``singularities``).
        False (a preview, e.g. the designer while a knot is dragged): ``warnings`` holds
        only what the computation itself meets (crank reversals, a non-whole turn, the
        jumps the exact extremes find), no step study is run, and
        ``singularities`` is found only when ``exact`` needs it (empty otherwise); the
        samples are the same either way.
    """
    if not isinstance(findings, bool):
        raise InputError("findings", findings, "must be true or false")
    if method not in METHODS:
        raise InputError("method", method, f"must be one of {', '.join(METHODS)}")
    if points is None:
        points = (int(round(spec.profile.period / spec.numerical_step))
                  if method != "analytic" and spec.numerical_step else 360)
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 16:
        raise InputError("points", points, "must be a whole number >= 16 (samples per cycle)")
    most, why = COUNT_LIMITS["--points"][1:]
    if points > most:
        raise InputError("points", points, f"must be <= {most:,} samples per cycle ({why})")
    for a in arrangements:
        if a not in ARRANGEMENTS:
            raise InputError("arrangement", a, f"must be one of {', '.join(ARRANGEMENTS)}")
    if slider_force is None:
        slider_force = spec.load
    core = _crank_side(rig, spec, points, method, slider_force, exact, findings)
    linkage = rig.linkage
    warnings = list(core["warnings"])
    # the exact extremes need the dwell singularities (their one-sided limits) either way
    singular_knots = (dwell_singularities(spec.profile, linkage.stroke)
                      if findings or exact else [])
    if findings:
        for s in singular_knots:
            warnings.append(s.describe())
        for s in dead_centre_speed_steps(spec.profile, linkage):
            warnings.append(s.describe())
    study = None
    if singular_knots and findings:
        warnings.append("cure: " + cure_text())
        if step_study:
            study = _step_study(rig, spec, points, slider_force)
            warnings.append(_study_text(study))
    turning = abs(core["revolutions"]) > 0.5
    if not turning:
        warnings.append("the crank swings back and forth (no net turn per cycle): a periodic "
                        "servo command needs the constant-speed motor at rest, so the hybrid "
                        "and reversed arrangements reduce to servo-only drives; set "
                        f"motions.{spec.name}.constant_speed to study a turning motor (the "
                        "servo command then drifts every cycle)"
                        + ("; the constant arrangement cannot make such a motion and is left "
                           "out" if "constant" in arrangements else ""))
    results, couplings = _arrangement_results(rig, spec, core, arrangements)
    crank_ext, crank_jumps, results = _with_extremes(rig, spec, core, results, singular_knots,
                                                     couplings, method, warnings, exact)
    results = _with_speed_steps(linkage, spec, core, results)
    basis = results.pop("reversed-programmable", None)
    return MotionAnalysis(
        name=spec.name, spec=spec, t=core["t"], x=core["x"], v=core["v"], a=core["a"],
        j=core["j"], theta=core["theta"], omega=core["omega"], alpha=core["alpha"],
        singular=core["singular"], inertia=core["J"], inertia_slope=core["dJ"],
        crank_torque=core["torque"], revolutions=core["revolutions"], arrangements=results,
        uniform=core["uniform"], warnings=warnings, singularities=singular_knots,
        step_study=study, method=method,
        output_unit=getattr(rig.linkage, "output_unit", "m"), extremes=crank_ext,
        jumps=crank_jumps, reversed_programmable=basis)


def _arrangement_results(rig, spec, core, arrangements) -> tuple:
    """``(results, couplings)``: every arrangement's :class:`ArrangementResult` on the
    samples ``core`` (:func:`_crank_side`) and its coupling, keyed by name; the constant
    arrangement left out of a crank that does not turn, the reversed arrangement's
    programmable basis (``"reversed-programmable"``) added to a reversed one with a
    servo."""
    results, couplings = {}, {}
    period = spec.profile.period
    turning = abs(core["revolutions"]) > 0.5
    for name in arrangements:
        c = coupling(rig.differential, rig.constant_speed_motor.inertia,
                     rig.servo_motor.inertia, name)
        if name == "constant" and not turning:
            continue
        couplings[name] = c
        if name == "constant":
            u = core["uniform"]
            results[name] = analyse_arrangement(
                c, core["t"], u["theta"], u["omega"], np.zeros_like(core["t"]),
                u["crank_torque"], period, core["revolutions"], spec.constant_speed)
        else:
            results[name] = analyse_arrangement(
                c, core["t"], core["theta"], core["omega"], core["alpha"], core["torque"],
                period, core["revolutions"], spec.constant_speed)
    if "reversed" in results and results["reversed"].servo is not None:
        # the reversed arrangement's basis, with the others so that its extremes are exact too
        c = _reversed_programmable_coupling(couplings["reversed"])
        couplings[c.arrangement] = c
        results[c.arrangement] = analyse_arrangement(
            c, core["t"], core["theta"], core["omega"], core["alpha"], core["torque"],
            period, core["revolutions"])
    return results, couplings


def motion_energies(rig: Rig, spec: MotionSpec, arrangement: str, points: int = 360) -> dict:
    """``{role: (motoring, regenerating)}`` [J]: the cycle energies of the drives of
    ``arrangement`` that :func:`analyse_motion` (``hymac analyse``) gives for ``spec`` on
    ``rig`` with ``points`` samples, the motion's integrals
    (:func:`.extremes.motion_integrals`; the graded quadrature at a dwell singularity) with
    each drive's impulse work at the crank's speed jumps (:func:`_with_speed_steps`),
    without the extremes' search: the same functions on the same samples, so the same
    values; the study routes' energies of a design with a speed jump or a dwell singularity
    (:mod:`hymac.studies.evaluate`)."""
    from hymac.analysis.extremes import motion_integrals
    core = _crank_side(rig, spec, points, "analytic", spec.load, True, False)
    results, couplings = _arrangement_results(rig, spec, core, [arrangement])
    singular = dwell_singularities(spec.profile, rig.linkage.stroke)
    integrals = motion_integrals(rig, spec, core, results, singular, couplings)
    results = {name: replace(res, **{role: replace(getattr(res, role),
                                                   integrals=integrals.get((name, role), {}))
                                     for role in ("servo", "constant_speed_motor")
                                     if getattr(res, role) is not None})
               for name, res in results.items()}
    res = _with_speed_steps(rig.linkage, spec, core, results)[arrangement]
    out = {}
    for role in ("servo", "constant_speed_motor"):
        req = getattr(res, role)
        if req is not None:
            f = req.figures()
            out[role] = (f.energy_motoring, f.energy_regenerating)
    return out


def _with_extremes(rig, spec, core, results, singular_knots, couplings, method, warnings,
                   exact=True):
    """The crank's and every drive's extremes and jumps (:mod:`hymac.analysis.extremes`;
    sampled for a finite-difference ``method`` or a linkage without exact gaps); the jumps
    are added to ``warnings``, one line per knot."""
    lk = rig.linkage
    exact = exact and method == "analytic" and \
        "x_ref" in inspect.signature(lk.inverse_kinematics).parameters
    if exact:
        ext = motion_extremes(rig, spec, core, results, singular_knots, couplings)
    else:
        ext = sampled_extremes(core, results, f"{len(core['t'])} points a cycle")
    out = {}
    for name, res in results.items():
        kw = {}
        for role in ("servo", "constant_speed_motor"):
            req = getattr(res, role)
            if req is not None:
                ranges, jumps = ext.drives[(name, role)]
                kw[role] = replace(req, extremes=ranges, jumps=jumps,
                                   integrals=getattr(ext, "integrals", {}).get((name, role), {}))
        out[name] = replace(res, **kw)
    # findings: the crank's jumps and the servo's torque and power jumps, one line per
    # knot (every drive's jumps are in its DriveRequirement.jumps and the report's table)
    every = list(ext.crank_jumps) + [j for (_, role), (_, js) in ext.drives.items()
                                     if role == "servo" for j in js
                                     if j.quantity.startswith(("servo torque", "servo power"))]
    for tk in sorted({j.time for j in every}):
        here = [j for j in every if j.time == tk]
        warnings.append(f"at t = {tk * 1e3:.6g} ms (a knot) " + "; ".join(
            f"the {j.quantity} jumps {j.left:.6g} -> {j.right:.6g} {j.unit}" for j in here)
            + ": the extremes there are one-sided limits (exact)")
    return ext.crank, list(ext.crank_jumps), out


def _speed_steps(linkage, spec, core) -> list:
    """``[(w3-, w3+, J)]``: the crank's speed jumps at the slider-crank's dead centres
    (:func:`.two_input_balance.signed_speed_steps`) with the crank's effective inertia
    ``J`` there. [rad/s, kg m^2]"""
    from hymac.analysis.two_input_balance import signed_speed_steps
    out = []
    for _, (before, after), theta in signed_speed_steps(spec.profile, linkage, core["t"],
                                                        core["omega"]):
        J = float(np.asarray(linkage.effective_inertia(np.array([theta]))[0]).ravel()[0])
        out.append((before, after, J))
    return out


def _with_speed_steps(linkage, spec, core, results) -> dict:
    """``results`` with each drive's energies holding its impulse work at the crank's
    speed jumps (:func:`.two_input_balance.crank_jump_energies`, the same shares as
    ``hymac two-input``'s 2-DOF impulse); the motion's energies only (drives with
    ``integrals``), the samples' stay as they are (labelled so)."""
    steps = _speed_steps(linkage, spec, core)
    if not steps:
        return results
    from hymac.analysis.two_input_balance import crank_jump_energies, with_jump_energies
    out = {}
    for name, res in results.items():
        total = {}
        for before, after, J in steps:
            for role, (m, r) in crank_jump_energies(res.coupling, J, res.constant_speed,
                                                    before, after).items():
                a, b = total.get(role, (0.0, 0.0))
                total[role] = (a + m, b + r)
        kw = {role: with_jump_energies(getattr(res, role), *mr) for role, mr in total.items()
              if getattr(res, role) is not None}
        out[name] = replace(res, **kw) if kw else res
    return out


def _crank_side(rig: Rig, spec: MotionSpec, points: int, method: str, slider_force,
                exact: bool = True, findings: bool = True) -> dict:
    """Sample the motion, invert the linkage and compute the crank torque, on ``points``
    samples of one period (the end point is used for the revolution count, then dropped);
    ``findings`` False skips the search for the motion's discontinuities."""
    profile, linkage = spec.profile, rig.linkage
    period = profile.period
    t = profile.knot_times[0] + np.arange(points + 1) * (period / points)
    if exact:
        s = profile.evaluate_split(t, wrap=True)
        crank = linkage.inverse_kinematics(s.t, s.x, s.v, s.a, s.j, **exact_gaps(linkage, s))
    else:
        s = profile.evaluate(t, wrap=True)
        crank = linkage.inverse_kinematics(s.t, s.x, s.v, s.a, s.j)
    revolutions = float((crank.theta[-1] - crank.theta[0]) / (2.0 * math.pi))
    omega, alpha = crank.omega, crank.alpha
    if method != "analytic":          # the thesis' route: differences of theta at the step
        fd = linkage.inverse_kinematics(s.t[:-1], s.x[:-1], s.v[:-1], s.a[:-1], s.j[:-1],
                                        method=method, periodic=True)
        omega, alpha = np.append(fd.omega, fd.omega[0]), np.append(fd.alpha, fd.alpha[0])
    J, dJ = linkage.effective_inertia(crank.theta)
    force = None if slider_force is None else np.asarray(slider_force(s.t, s.x, s.v), float)
    if method != "analytic":
        crank = replace(crank, omega=omega, alpha=alpha, method=method)
    torque = linkage.crank_torque(crank, slider_force=force).torque
    warnings = []
    if abs(revolutions - round(revolutions)) > 1e-6:
        warnings.append(f"the crank turns {revolutions:.6g} revolutions per cycle (not a whole "
                        "number): the motion does not repeat on the linkage")
    if findings:
        warnings += jump_findings(profile, unit=getattr(linkage, "output_unit", "m"))
    for event in crank.dead_centres:
        if event.kind == "reversed":
            warnings.append(f"at t = {event.time * 1e3:.4g} ms the slider turns back "
                            f"{event.gap * 1e3:.3g} mm short of the {event.dead_centre} dead "
                            "centre: the crank reverses there (its speed passes through zero)")
    # the fundamental motion: the same crank at its mean speed (thesis fig. 2.2, dotted)
    w_mean = 2.0 * math.pi * revolutions / period
    theta_u = crank.theta[0] + w_mean * (t - t[0])
    Ju, dJu = linkage.effective_inertia(theta_u)
    x_u, ratio_u = linkage.position(theta_u), linkage.ratio(theta_u)
    torque_u = 0.5 * dJu * w_mean ** 2
    if slider_force is not None:       # the process load acts on the uniform motion too
        torque_u = torque_u - np.asarray(slider_force(t, x_u, ratio_u * w_mean), float) * ratio_u
    uniform = {"theta": theta_u[:-1], "omega": np.full(points, w_mean), "x": x_u[:-1],
               "crank_torque": torque_u[:-1]}
    branch = crank.branch if crank.branch is not None else np.zeros(points + 1, int)
    cut = slice(0, points)
    return {"t": s.t[cut], "x": s.x[cut], "v": s.v[cut], "a": s.a[cut], "j": s.j[cut],
            "theta": crank.theta[cut], "omega": crank.omega[cut], "alpha": crank.alpha[cut],
            "singular": np.asarray(crank.singular)[cut], "J": J[cut], "dJ": dJ[cut],
            "torque": np.asarray(torque)[cut], "revolutions": round(revolutions, 9),
            "uniform": uniform, "warnings": warnings, "branch": np.asarray(branch)[cut],
            "passages": _passage_times(crank, profile.knot_times, period / points),
            "uniform_law": {"theta0": float(crank.theta[0]), "w": w_mean}}


def _passage_times(crank, knots, step) -> list:
    """Times of the crank's dead-centre passages, each on its knot where one lies within a
    sample step (the estimate from the samples is only that good; the designed motions put
    their dead centres on knots)."""
    out = []
    for ev in crank.dead_centres:
        if ev.kind == "passed":
            k = knots[np.argmin(np.abs(knots - ev.time))]
            out.append(float(k) if abs(k - ev.time) < step else float(ev.time))
    return out


def exact_gaps(linkage, s) -> dict:
    """Keyword arguments that make ``linkage.inverse_kinematics`` dead-centre exact: the
    samples ``s`` (a :class:`~hymac.motion.profile.SplitSample`) split about their nearer
    knot, and the snap (none for a linkage that does not take them)."""
    if "x_ref" not in inspect.signature(linkage.inverse_kinematics).parameters:
        return {}
    return {"x_ref": s.ref, "dx": s.dx, "snap": s.snap}


def _step_study(rig, spec, points, slider_force) -> dict:
    """Peaks of the crank acceleration, crank torque and hybrid servo power against the
    sampling step (the dwell singularity makes them grow as step^-0.5)."""
    base = spec.numerical_step or spec.profile.period / points

    def peaks(step: float) -> dict:
        n = max(16, int(round(spec.profile.period / step)))
        core = _crank_side(rig, spec, n, "analytic", slider_force)
        c = coupling(rig.differential, rig.constant_speed_motor.inertia,
                     rig.servo_motor.inertia, "hybrid")
        res = analyse_arrangement(c, core["t"], core["theta"], core["omega"], core["alpha"],
                                  core["torque"], spec.profile.period, core["revolutions"],
                                  spec.constant_speed)
        return {"peak_crank_acceleration_rad_s2": float(np.max(np.abs(core["alpha"]))),
                "peak_crank_torque_Nm": float(np.max(np.abs(core["torque"]))),
                "peak_servo_power_W": float(np.max(np.abs(res.servo.power)))}

    return step_dependence(peaks, base)


def _study_text(study: dict) -> str:
    p = study.get("peak_crank_acceleration_rad_s2_exponent")
    first, last = study["peak_crank_acceleration_rad_s2"][0], study["peak_crank_acceleration_rad_s2"][-1]
    return (f"the peak crank acceleration grows from {first:.4g} to {last:.4g} rad/s^2 as the "
            f"step shrinks from {study['step_s'][0] * 1e3:.4g} to {study['step_s'][-1] * 1e3:.4g} ms"
            + (f" (~ step^{p:.2f})" if p is not None else "")
            + ": quoted peaks are those of the sampling, not of the motion")


def analyse(rig: Rig, motions: Sequence[str] | None = None,
            arrangements: Sequence[str] = ARRANGEMENTS, points: int | None = None,
            method: str = "analytic", progress: Callable[[str], None] | None = None,
            slider_force: Callable | None = None) -> AnalysisResult:
    """Analyse ``motions`` (default: all of the rig's) on ``rig``.

    Returns
    -------
    AnalysisResult
    """
    names = list(rig.motions) if motions is None else list(motions)
    for n in names:
        if n not in rig.motions:
            raise InputError("motion", n, f"must be one of {', '.join(rig.motions)}")
    out = {}
    for n in names:
        if progress:
            progress(f"analysing motion {n}")
        out[n] = analyse_motion(rig, rig.motions[n], arrangements, points, method,
                                slider_force)
    return AnalysisResult(rig=rig, motions=out)
