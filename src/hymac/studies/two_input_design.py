"""Design study: link lengths and crank phase of a hybrid two-input machine that minimise
the servo's peak power (or RMS torque) for a prescribed output motion.

Variables are named fields of the machine: the loop's ``ground``, ``crank1``, ``crank2``,
``coupler1``, ``coupler2``, the press' ``rod`` and ``guide``, and the start angles
``crank1_start`` (the phase between the cranks) and ``crank2_start``, each within bounds.
A candidate is feasible when the linkage assembles over the whole cycle, the servo returns
to its start, the designed output neither jumps nor steps its velocity at a knot (not
realisable: :func:`hymac.analysis.feasibility.jump_findings`, a slider-crank study's
``discontinuous``), and the margins hold::

    min |sin(phi2 - phi1)| >= sin(transmission_min)        (type II, transmission angle)
    min |du/dq2| / max |du/dq2| >= leverage_min             (the servo's dead centre)
    min (-sin psi) >= sin(rod_transmission_min)             (the press: rod and guide)

These cover every singular configuration at which a figure of the drive is unbounded:
type II (couplers aligned: the input torques are unbounded), the servo's type I / dead
centre (``w2 = (v - u_1 w1) / u_2``: the servo speed divides by its leverage) and, for the
press, the rod perpendicular to the ram's guide (the rod's transmission angle ``asin(-sin
psi)``, eq. (G) of :mod:`hymac.linkage.two_input.seven_link`: the leverages ``du/dq_k``
divide by ``sin psi``, so the rod force and the torques are unbounded there).  The
constant-speed crank's dead centre (``du/dq1 = 0``: for the press, crank 1 in line with
coupler 1, the output pin at the joint E) is *not* constrained, and a design passing it
is feasible: nothing divides by ``u_1`` -- the servo speed above is finite, the crank
torques of Lagrange's equations ``tau = M q'' + c - F u_q`` are finite (the load's share
``F u_1`` vanishes there), and the crank keeps its constant speed on its flywheel, as a slider-crank's crank passes its two
dead centres every turn (the press example does, at its top and bottom dead centres).  The
row counts those events (``constant_crank_dead_centres``: passages or approaches within the
analysis' warning margin) and ``singular`` marks only the
unbounded kinds met within the analysis' warning margin.

The objective is minimised by Nelder-Mead on the bounded variables mapped to the unit cube,
with infeasible candidates given a penalty above every feasible value (``evaluations``
caps the runs of the analysis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize

from hymac.errors import HymacError, InputError
from hymac.analysis.two_input import analyse_motion_two_input, analyse_path_two_input, peak
from hymac.analysis.two_input_obtained import INTEGRALS, PEAKS, figure_obtained

__all__ = ["DesignResult", "evaluate_design", "design_row", "optimise_design", "VARIABLES",
           "OBJECTIVES", "FIGURES", "UNBOUNDED_KINDS", "CONSTANT_KINDS", "ROD_TRANSMISSION_MIN",
           "MAX_EVALUATIONS", "evaluate_study_designs", "NOT_OBJECTIVES",
           "OBJECTIVE_FIGURES"]

VARIABLES = ("ground", "crank1", "crank2", "coupler1", "coupler2", "rod", "guide",
             "crank1_start", "crank2_start")
OBJECTIVES = ("peak_servo_power", "rms_servo_torque")
MAX_EVALUATIONS = 2000


@dataclass(frozen=True)
class DesignResult:
    """Outcome of :func:`optimise_design`.

    Attributes
    ----------
    values : dict
        Best variable values. [m or rad]
    objective : float
        Its objective. [W or N m]
    start_objective : float
        The objective of the starting machine (inf if it was infeasible).
    machine : TwoInputMachine
        The best machine.
    evaluations : int
    history : list of (dict, float)
        Every candidate evaluated and its objective (inf: infeasible).
    """

    values: dict
    objective: float
    start_objective: float
    machine: object
    evaluations: int
    history: list


def _with(machine, values: dict):
    link = machine.linkage
    loop = getattr(link, "loop", link)
    loop_kw = {k: v for k, v in values.items() if k in ("ground", "crank1", "crank2",
                                                        "coupler1", "coupler2")}
    if loop_kw:
        if loop.point is None:
            loop = replace(loop, **loop_kw)
        else:   # keep the output point at the joint E when it was there
            pt = loop.point
            if math.isclose(pt[0], loop.coupler1) and pt[1] == 0.0 and "coupler1" in loop_kw:
                pt = (loop_kw["coupler1"], 0.0)
            loop = replace(loop, **loop_kw, point=pt)
    if link is not loop and hasattr(link, "loop"):
        link = replace(link, loop=loop, **{k: v for k, v in values.items()
                                           if k in ("rod", "guide")})
    else:
        link = loop
    return replace(machine, linkage=link,
                   **{k: v for k, v in values.items() if k in ("crank1_start", "crank2_start")})


#: Figures of a two-input design row (``hymac sweep`` / ``hymac optimise`` studies of
#: ``kind = "two_input"``): the hybrid's servo and constant-speed motor, the two-servo
#: drive's installed peak power, and the margins the constraints test.
FIGURES = ("servo_peak_power_W", "servo_torque_rms_Nm", "servo_peak_torque_Nm",
           "servo_peak_speed_rad_s", "servo_energy_motoring_J", "constant_torque_rms_Nm",
           "constant_mean_power_W", "flywheel_inertia_kg_m2", "two_servo_peak_power_W",
           "transmission_angle_min_deg", "servo_leverage_ratio", "rod_transmission_angle_min_deg",
           "constant_crank_dead_centres")
#: Figures of :data:`FIGURES` a study may not minimise (``[optimise] objective(s)``; the
#: study format minimises only), and why: the margins are better large and are the
#: study's constraints, the dead-centre count is a piecewise-constant tally of events.
NOT_OBJECTIVES = {
    "transmission_angle_min_deg": "a margin, better large: it is the constraint [study] "
                                  "transmission_min",
    "servo_leverage_ratio": "a margin, better large: it is the constraint [study] leverage_min",
    "rod_transmission_angle_min_deg": "a margin, better large: it is the constraint [study] "
                                      "rod_transmission_min",
    "constant_crank_dead_centres": "a count of the constant-speed crank's dead centres, "
                                   "piecewise constant (no slope to follow) and no cost: "
                                   "a slider-crank passes two every turn on its flywheel",
}
#: The figures a two-input study may minimise.
OBJECTIVE_FIGURES = tuple(f for f in FIGURES if f not in NOT_OBJECTIVES)
#: Figures a linkage may not have: NaN in its rows (a missing value in the CSV and Parquet
#: tables), never a constraint -- the rod's transmission angle of a five-bar or of the
#: differential machine (no rod).
MISSING_FIGURES = ("rod_transmission_angle_min_deg",)
#: Singularity kinds (:mod:`hymac.linkage.two_input.singularity`) at which a figure of the
#: drive is unbounded: a design meeting one is ``singular`` (module docstring).
UNBOUNDED_KINDS = ("direct", "inverse_servo", "servo_leverage", "dead_centre", "rod_guide")
#: Kinds of the constant-speed crank's dead centre, counted in ``constant_crank_dead_centres``.
CONSTANT_KINDS = ("inverse_constant", "constant_leverage")
#: Default least rod transmission angle of the press (``[study] rod_transmission_min``). [rad]
ROD_TRANSMISSION_MIN = math.radians(30.0)
#: ``margin`` of a design that does not assemble or repeat: above any margin shortfall (each
#: of the three shortfalls is below 1 for a design that runs: it has no couplers aligned, no
#: du/dq2 = 0 -- refused by the inverse kinematics -- and no rod perpendicular to its guide).
_NOT_RUNNABLE = 3.0


def design_row(machine, motion: str, values: dict, transmission_min: float = math.radians(30.0),
               leverage_min: float = 0.1, points: int = 120,
               rod_transmission_min: float = ROD_TRANSMISSION_MIN) -> dict:
    """Figures (:data:`FIGURES`) and feasibility of one candidate.

    Returns
    -------
    dict
        The figures (NaN when the design cannot run the motion), ``feasible`` (it assembles
        over the cycle, the servo returns to its start and the margins of the module
        docstring hold; the rod's only for the press), ``singular`` (an event of
        :data:`UNBOUNDED_KINDS` within the analysis' warning margin; the constant-speed
        crank's dead centres are counted in ``constant_crank_dead_centres`` instead),
        ``margin`` (0 when the margins hold, else the relative shortfalls summed,
        ``(sin t_min - min|sin(phi2 - phi1)|) / sin t_min + (l_min - ratio) / l_min +
        (sin r_min - min(-sin psi)) / sin r_min``; 3 when the design cannot run the motion)
        ``error`` (why it is infeasible, '' if not) and ``obtained`` (how the servo's
        figures were obtained, the least exact of its peaks and integrals:
        ``"exact"``, ``"bounded"`` -- a peak inside a passage fit's core, the motion's to
        the fit's estimated error -- or ``"sampled"``, the samples' figures, e.g. a path
        whose rank-loss passage no smooth fit joins; '' when the design cannot run).
        ``rod_transmission_angle_min_deg`` is NaN for a five-bar or the differential (no
        rod: :data:`MISSING_FIGURES`).
    """
    row = {k: math.nan for k in FIGURES}
    row.update(feasible=False, singular=False, margin=_NOT_RUNNABLE, error="", obtained="")
    try:
        cand = _with(machine, values)
        paths = getattr(cand, "paths", {}) or {}
        a = (analyse_path_two_input(cand, paths[motion], points, interpolation=False)
             if motion in paths
             else analyse_motion_two_input(cand, cand.motions[motion], points))
    except HymacError as exc:
        row["error"] = str(exc)
        return row
    # refused: the servo not returning, its angle jumping, or a designed position or
    # velocity jump (not realisable: a slider-crank study's ``discontinuous``)
    bad = [w for w in a.warnings if "does not return" in w or "the servo angle jumps" in w
           or "the motion is not realisable" in w]
    if not a.follows_design and not bad:     # a path not run a whole number of times
        bad = [a.repeat_problem]
    if bad:
        row["error"] = bad[0]
        return row
    jac = getattr(cand.linkage, "loop_jacobians", None)
    try:       # the motion's minima, refined between the samples (TwoInputAnalysis.margins)
        margins = a.margins()
        if jac is not None:
            sin_min = math.sin(margins["transmission"]["couplers"])
        else:  # the differential machine: its slider-crank's transmission angle
            sin_min = math.sin(margins["slider_crank"])
    except HymacError as exc:
        row["error"] = str(exc)
        return row
    ratio = margins["servo_leverage"]
    rod = margins["transmission"].get("rod")
    rod_min = math.nan if rod is None else float(rod)
    servo, cs = a.hybrid["servo"], a.hybrid["constant_speed_motor"]
    kinds = {figure_obtained([servo], k) for k in (*PEAKS, *INTEGRALS)}
    row["obtained"] = next(k for k in ("sampled", "bounded", "exact") if k in kinds or
                           k == "exact")
    two = a.comparison()["two_servo"]
    row.update(servo_peak_power_W=peak(servo, "power"),        # the motion's, refined
               servo_torque_rms_Nm=float(servo.torque_rms),
               servo_peak_torque_Nm=peak(servo, "torque"),
               servo_peak_speed_rad_s=peak(servo, "speed"),
               servo_energy_motoring_J=float(servo.energy_motoring),
               constant_torque_rms_Nm=float(cs.torque_rms),
               constant_mean_power_W=float(a.flywheel["mean_power_W"]),
               flywheel_inertia_kg_m2=float(a.flywheel["inertia_kg_m2"]),
               two_servo_peak_power_W=float(two["total"]["installed_peak_power_W"]),
               transmission_angle_min_deg=math.degrees(math.asin(min(sin_min, 1.0))),
               servo_leverage_ratio=ratio,
               rod_transmission_angle_min_deg=math.degrees(rod_min),
               constant_crank_dead_centres=float(sum(e.kind in CONSTANT_KINDS
                                                     for e in a.events)),
               singular=any(e.kind in UNBOUNDED_KINDS for e in a.events))
    s_req = math.sin(transmission_min)
    short_t = max(s_req - sin_min, 0.0) / s_req
    short_l = max(leverage_min - ratio, 0.0) / leverage_min if leverage_min > 0 else 0.0
    r_req = math.sin(rod_transmission_min)
    short_r = 0.0 if rod is None else max(r_req - math.sin(rod_min), 0.0) / r_req
    row["margin"] = short_t + short_l + short_r
    if short_t > 0:
        row["error"] = (f"transmission angle {row['transmission_angle_min_deg']:.4g} deg is below "
                        f"the required {math.degrees(transmission_min):.4g} deg")
    elif short_l > 0:
        row["error"] = (f"servo leverage min|du/dq2| / max|du/dq2| = {ratio:.4g} is below the "
                        f"required {leverage_min:.4g} (near the servo's dead centre)")
    elif short_r > 0:
        row["error"] = (f"rod transmission angle {math.degrees(rod_min):.4g} deg is below the "
                        f"required {math.degrees(rod_transmission_min):.4g} deg (the rod near "
                        "perpendicular to the ram's guide)")
    row["feasible"] = row["margin"] == 0.0
    return row


def evaluate_design(machine, motion: str, values: dict, objective: str = "peak_servo_power",
                    transmission_min: float = math.radians(30.0), leverage_min: float = 0.1,
                    points: int = 120,
                    rod_transmission_min: float = ROD_TRANSMISSION_MIN) -> float:
    """Objective of one candidate, ``inf`` when infeasible (module docstring,
    :func:`design_row`). [W or N m]"""
    row = design_row(machine, motion, values, transmission_min, leverage_min, points,
                     rod_transmission_min)
    if not row["feasible"]:
        return math.inf
    return row["servo_peak_power_W" if objective == "peak_servo_power" else "servo_torque_rms_Nm"]


def optimise_design(machine, motion: str, bounds: dict, objective: str = "peak_servo_power",
                    transmission_min: float = math.radians(30.0), leverage_min: float = 0.1,
                    points: int = 120, evaluations: int = 200,
                    rod_transmission_min: float = ROD_TRANSMISSION_MIN) -> DesignResult:
    """Minimise ``objective`` over the variables in ``bounds`` (module docstring).

    Parameters
    ----------
    machine : TwoInputMachine
        The starting design (its values are the first candidate, clipped to the bounds).
    motion : str
        Key of the motion to design for.
    bounds : dict
        Variable name (:data:`VARIABLES`) -> ``(low, high)``. [m or rad]
    objective : str
        One of :data:`OBJECTIVES`.
    transmission_min : float
        Smallest allowed angle between the couplers (and its supplement). [rad]
    leverage_min : float
        Smallest allowed ``|du/dq2|`` as a share of its peak. [-]
    rod_transmission_min : float
        Smallest allowed angle between the press' rod and the guide's normal. [rad]
    points : int
        Samples per cycle of each analysis.
    evaluations : int
        Most analyses (1 ... :data:`MAX_EVALUATIONS`).
    """
    if objective not in OBJECTIVES:
        raise InputError("objective", objective, f"must be one of {', '.join(OBJECTIVES)}")
    known = list(machine.motions) + list(getattr(machine, "paths", {}) or {})
    if motion not in known:
        raise InputError("motion", motion, f"must be one of {', '.join(known)} (motions and "
                         "paths)")
    if not bounds:
        raise InputError("bounds", bounds, "must name at least one variable")
    if isinstance(evaluations, bool) or not isinstance(evaluations, int) \
            or not 1 <= evaluations <= MAX_EVALUATIONS:
        raise InputError("evaluations", evaluations, f"must be in [1, {MAX_EVALUATIONS}]")
    if not 0.0 < transmission_min < math.pi / 2:
        raise InputError("transmission_min", transmission_min, "must lie in (0, pi/2) rad")
    if not 0.0 < rod_transmission_min < math.pi / 2:
        raise InputError("rod_transmission_min", rod_transmission_min,
                         "must lie in (0, pi/2) rad")
    names = list(bounds)
    lo, hi = [], []
    for k in names:
        if k not in VARIABLES:
            raise InputError(f"bounds.{k}", k, f"must be one of {', '.join(VARIABLES)}")
        a, b = (float(v) for v in bounds[k])
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise InputError(f"bounds.{k}", bounds[k], "must be (low, high) with low < high")
        lo.append(a)
        hi.append(b)
    lo, hi = np.array(lo), np.array(hi)
    link = machine.linkage
    loop = getattr(link, "loop", link)

    def current(k):
        if k in ("crank1_start", "crank2_start"):
            return getattr(machine, k)
        return getattr(link, k) if k in ("rod", "guide") else getattr(loop, k)

    x0 = np.clip((np.array([current(k) for k in names]) - lo) / (hi - lo), 0.0, 1.0)
    history = []
    penalty = [None]

    def f(z):
        if len(history) >= evaluations:
            return penalty[0] or 1e30
        z = np.clip(z, 0.0, 1.0)
        values = dict(zip(names, (lo + z * (hi - lo)).tolist()))
        v = evaluate_design(machine, motion, values, objective, transmission_min,
                            leverage_min, points, rod_transmission_min)
        history.append((values, v))
        finite = [h[1] for h in history if math.isfinite(h[1])]
        big = 10.0 * max(finite) if finite else 1e30
        penalty[0] = big
        return v if math.isfinite(v) else big

    minimize(f, x0, method="Nelder-Mead",
             options={"maxfev": evaluations, "initial_simplex": _simplex(x0),
                      "xatol": 1e-3, "fatol": 1e-6})
    start = history[0][1]
    feasible = [h for h in history if math.isfinite(h[1])]
    if not feasible:
        raise InputError("bounds", bounds, "no feasible design found within the bounds and "
                                           "margins (try wider bounds or smaller margins)")
    best = min(feasible, key=lambda h: h[1])
    return DesignResult(best[0], best[1], start, _with(machine, best[0]), len(history),
                        history)


def _simplex(x0):
    n = len(x0)
    pts = [x0]
    for i in range(n):
        e = np.array(x0, float)
        e[i] = e[i] + 0.15 if e[i] <= 0.5 else e[i] - 0.15
        pts.append(e)
    return np.array(pts)


def evaluate_study_designs(study, X, out: dict) -> None:
    """Fill ``out`` (the columns of :func:`hymac.studies.evaluate.evaluate_designs`) with the
    rows of a ``kind = "two_input"`` study: each design's machine is the base TOML with the
    design's values set, parsed by :func:`hymac.config_two_input.parse_two_input` (a value
    it refuses is the row's ``error``) and evaluated by :func:`design_row` with the study's
    margins (``[study] transmission_min``, ``leverage_min`` and ``rod_transmission_min``)."""
    from hymac.config_two_input import parse_two_input
    from hymac.studies.study import apply_design

    t_min, l_min = study.margins["transmission_min"], study.margins["leverage_min"]
    r_min = study.margins.get("rod_transmission_min", ROD_TRANSMISSION_MIN)
    for i, x in enumerate(np.atleast_2d(X)):
        out["route"][i] = "two_input"
        try:
            machine = parse_two_input(apply_design(study, x), source=study.config_source,
                                      base_dir=study.config_dir)
        except HymacError as exc:
            out["error"][i] = str(exc)
            out["margin"][i] = _NOT_RUNNABLE
            continue
        row = design_row(machine, study.motion, {}, t_min, l_min, study.points, r_min)
        for k in FIGURES:
            out[k][i] = row[k]
        for k in ("feasible", "singular", "margin", "error", "obtained"):
            out[k][i] = row[k]
