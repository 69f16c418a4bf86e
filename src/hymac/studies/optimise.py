"""Optimisation of a motion's free boundary values and knot times and/or the drive train,
for the least servo peak power or RMS torque (thesis 2.3: the boundary values were
"changed manually with guesses"; 9.3: the optimum gear ratios).

The free variables are the study's ``[[parameter]]`` fields with their bounds; ``[[tie]]``
rows keep the motion's required features (periodic closure, a constant-velocity segment's
duration and speed) and the fields not listed (the stroke knots, the dwell knots) stay as
designed, so stroke, dwells, constant-velocity segments and C2 continuity of the quintic
knots are kept by construction.  Two constraints are evaluated for every design:

* ``stroke``: the motion stays inside [0, stroke] (exact range of the profile); a violation
  is measured as the distance outside, relative to the stroke;
* ``dwell``: a dwell at a dead centre met with non-zero jerk makes the crank acceleration
  unbounded (:func:`hymac.analysis.feasibility.dwell_singularities`, thesis 6.3.3): the
  measure is the largest such one-sided jerk relative to stroke / period^3.  With
  ``dwell = "constraint"`` it must vanish (to ``dwell_tolerance``); with ``"penalty"`` it
  is added to the objective as ``penalty * f_base * measure``.

The features of the base knot motion (constant-velocity segments, dwells, reaching the
stroke; :func:`knot_features`) are checked for every design too: a design that loses one
(a freed field the ties do not hold) is infeasible, so no study can trade them away.
A design whose position or velocity jumps (an untied periodic knot) is infeasible; a crank
speed step at a dead-centre rest (a torque impulse the figures do not show) is reported in
the records (``speed_step``).

Methods (``[optimise] method``): ``differential_evolution`` (global, for multi-modal cases;
polished by SLSQP from its best point unless ``polish = false``), ``slsqp``, ``cobyla``
(local, from the base design) and ``nelder-mead`` (constraints as penalties).

Multi-objective (``objectives = [f1, f2]``): weighted sums of the normalised objectives
``w f1/f1_base + (1 - w) f2/f2_base`` for ``front_points`` weights, each solved as above;
every design evaluated on the way is kept, and the Pareto front is that of the archive.
Objectives may be any figure of the study's rows (inverse: e.g. ``servo_peak_power_W``,
``constant_power_max_W``; ``kind = "simulation"``: also ``slider_error_max_m``).

``kind = "two_input"`` (a five-bar or seven-link machine; link lengths and crank phase as
the free variables): the constraints are the machine's assembly over the cycle, the servo's
return and the transmission-angle and servo-leverage margins of the study
(:func:`hymac.studies.two_input_design.design_row`); a design that misses one is infeasible,
penalised by its ``margin`` shortfall so that the search is led back into the feasible set.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from hymac.errors import HymacError, HymacWarning, InputError
from hymac.tables import Table
from hymac.studies.study import Study, apply_design, parse_design

__all__ = ["OptimisationResult", "optimise", "Problem", "METHODS", "options", "knot_features",
           "feature_violation", "dwell_measure", "check_bounds"]

METHODS = ("differential_evolution", "slsqp", "cobyla", "nelder-mead")
_INFEASIBLE = 1e6


#: Largest counts of the ``[optimise]`` table, and why (an objective evaluation is one
#: design's analysis, ~2-20 ms: differential evolution evaluates ``popsize`` x parameters
#: designs an iteration, SLSQP/COBYLA a few per iteration, Nelder-Mead 20 x maxiter).
#: ``front_points``: the optimisations along a Pareto front.
OPTION_LIMITS = {"maxiter": 10_000, "popsize": 1_000, "front_points": 1_000}


def _real(t: Table, key: str, default: float, positive: bool) -> float:
    """The real number ``key`` of the ``[optimise]`` table, > 0 (``positive``) or >= 0."""
    value = t.raw(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value < 0 or (positive and value == 0):
        raise InputError(t.name(key), value,
                         f"must be a finite real number {'> 0' if positive else '>= 0'}")
    return float(value)


def options(study: Study) -> dict:
    """The ``[optimise]`` table with defaults, validated."""
    o = dict(study.optimise)
    allowed = {"objective", "objectives", "method", "dwell", "dwell_tolerance", "penalty",
               "maxiter", "popsize", "seed", "polish", "front_points", "tol"}
    extra = sorted(set(o) - allowed)
    if extra:
        raise InputError(f"optimise.{extra[0]}", o[extra[0]],
                         "unknown key; expected one of " + ", ".join(sorted(allowed)))
    from hymac.studies.evaluate import figure_names, not_objectives
    names = figure_names(study)
    objs = o.get("objectives", [o.get("objective", "servo_peak_power_W")])
    if not isinstance(objs, list) or not 1 <= len(objs) <= 2:
        raise InputError("optimise.objectives", objs, "must list one or two figure names")
    field = "optimise.objectives" if "objectives" in o else "optimise.objective"
    refused = not_objectives(study)          # signed extremes, margins, counts
    names = tuple(f for f in names if f not in refused)
    for f in objs:
        if f not in names:
            why = (f" ({f} is {refused[f]}; objectives are minimised)"
                   if isinstance(f, str) and f in refused else "")
            raise InputError(field, f, "must be one of " + ", ".join(names) + why)
    method = o.get("method", "differential_evolution")
    if method not in METHODS:
        raise InputError("optimise.method", method, f"must be one of {', '.join(METHODS)}")
    dwell = o.get("dwell", "constraint")
    if dwell not in ("constraint", "penalty"):
        raise InputError("optimise.dwell", dwell, "must be 'constraint' or 'penalty'")
    t = Table(o, "optimise")
    out = {"objectives": objs, "method": method, "dwell": dwell,
           "dwell_tolerance": _real(t, "dwell_tolerance", 1e-6, positive=True),
           "penalty": _real(t, "penalty", 1.0, positive=False),
           "tol": _real(t, "tol", 1e-6, positive=True)}
    for key, default in (("maxiter", 60), ("popsize", 12), ("front_points", 5)):
        out[key] = t.integer(key, default, minimum=1, maximum=OPTION_LIMITS[key])
    out["seed"] = t.integer("seed", 1, minimum=0, maximum=2**32 - 1)
    polish = t.raw("polish", True)
    if not isinstance(polish, bool):
        raise InputError("optimise.polish", polish, "must be true or false")
    out["polish"] = polish
    return out


@dataclass
class Problem:
    """Objective and constraint evaluation of a study's designs, with an archive of every
    design evaluated (``archive``: list of dicts)."""

    study: Study
    objectives: list
    archive: list = field(default_factory=list)
    _cache: dict = field(default_factory=dict)
    base_features: dict | None = None

    def __post_init__(self) -> None:
        if self.study.kind == "two_input":
            return                  # geometry is varied: the motion's features are kept as given
        mot = self.study.base["motions"][self.study.motion]
        knots = mot.get("knots")
        plain = isinstance(knots, list) and "knot_units" not in mot and all(
            isinstance(r, list) and len(r) == 4 and all(isinstance(v, (int, float)) for v in r)
            for r in knots)
        if plain:
            self.base_features = knot_features(knots, _stroke(self.study.base, self.study))

    def evaluate(self, x) -> dict:
        """Figures, ``feasible``, ``stroke`` and ``dwell`` measures of design ``x``."""
        return self.evaluate_many(np.asarray(x, float)[None, :])[0]

    def evaluate_many(self, X) -> list:
        """:meth:`evaluate` of the rows of ``X`` (one batch call for the figures)."""
        from hymac.config import parse_motions
        from hymac.studies.evaluate import evaluate_designs, figure_names
        s = self.study
        X = np.atleast_2d(np.asarray(X, float))
        keys = [tuple(np.round(x, 15)) for x in X]
        new = [i for i, k in enumerate(keys) if k not in self._cache]
        recs = {}
        for i in new if s.kind != "two_input" else ():
            x = X[i]
            rec = {"x": x.copy(), "feasible": False, "stroke": 1.0, "dwell": 0.0, "error": "",
                   "features": 0.0}
            try:
                mapping = apply_design(s, x)
                profile = parse_motions(mapping["motions"])[s.motion].profile
                stroke = _stroke(mapping, s)
                knots = mapping["motions"][s.motion].get("knots")
                if self.base_features is not None and knots is not None:
                    rec["features"] = feature_violation(self.base_features, knots, stroke)
                lo, hi = profile.position_range()
                rec["stroke"] = max(-lo, hi - stroke, 0.0) / stroke
                rec["dwell"] = dwell_measure(profile, stroke)
            except HymacError as exc:
                rec["error"] = str(exc)
                rec["bad"] = True
            recs[i] = rec
        if s.kind == "two_input":        # the rows carry the margins' shortfall
            recs = {i: {"x": X[i].copy(), "feasible": False, "stroke": 0.0, "dwell": 0.0,
                        "error": "", "features": 0.0} for i in new}
        todo = [i for i in new if not recs[i].get("bad")]
        if todo:
            rows = evaluate_designs(s, np.arange(len(todo)), X[todo])
            for k, i in enumerate(todo):
                rec = recs[i]
                rec["error"] = rows["error"][k]
                rec["feasible"] = bool(rows["feasible"][k])
                rec["singular"] = bool(rows["singular"][k])
                rec["speed_step"] = bool(rows["speed_step"][k])
                rec["discontinuous"] = bool(rows["discontinuous"][k])
                if "margin" in rows:
                    rec["margin"] = float(rows["margin"][k])
                if "obtained" in rows:     # exact / bounded / sampled figures
                    rec["obtained"] = str(rows["obtained"][k])
                # a two-input record keeps every figure: its margins are in them
                for f in figure_names(s) if s.kind == "two_input" else self.objectives:
                    rec[f] = float(rows[f][k])
        for i in new:
            rec = recs[i]
            rec.pop("bad", None)
            for f in self.objectives:
                rec.setdefault(f, np.nan)
            if keys[i] not in self._cache:
                self._cache[keys[i]] = rec
                self.archive.append(rec)
        return [self._cache[k] for k in keys]


def _stroke(mapping, study) -> float:
    """Stroke of the design's linkage [m or rad], parsed by the config's own linkage parser
    (the whole rig cannot be parsed when the motion leaves the stroke, which is what is
    measured)."""
    from hymac.config import parse_linkage
    return parse_linkage(mapping).stroke


def knot_features(knots, stroke: float) -> dict:
    """The required features of a quintic knot motion (B = 1, rows t, x, v, a): its
    constant-velocity segments (a = 0 at both ends, equal v, x1 - x0 = v h), its dwells
    (equal x, v = a = 0 at both ends) and whether it reaches the stroke (a knot at rest at
    x = stroke)."""
    k = np.asarray(knots, float)
    period = k[-1, 0] - k[0, 0]
    x_tol, v_tol, a_tol = 1e-9 * stroke, 1e-9 * stroke / period, 1e-9 * stroke / period ** 2
    cv, dwell = [], []
    for i in range(len(k) - 1):
        (t0, x0, v0, a0), (t1, x1, v1, a1) = k[i], k[i + 1]
        if abs(a0) <= a_tol and abs(a1) <= a_tol and abs(v0 - v1) <= v_tol and \
                abs(x1 - x0 - v0 * (t1 - t0)) <= x_tol:
            (dwell if abs(v0) <= v_tol else cv).append(i)
    top = any(abs(x - stroke) <= x_tol and abs(v) <= v_tol for x, v in k[:, 1:3])
    return {"constant_velocity": cv, "dwell": dwell, "reaches_stroke": top}


def feature_violation(base: dict, knots, stroke: float) -> float:
    """0 when the design keeps every feature of the base motion (:func:`knot_features`),
    else the number of features lost. [-]"""
    have = knot_features(knots, stroke)
    lost = sum(i not in have["constant_velocity"] for i in base["constant_velocity"])
    lost += sum(i not in have["dwell"] for i in base["dwell"])
    lost += int(base["reaches_stroke"] and not have["reaches_stroke"])
    return float(lost)


def dwell_measure(profile, stroke: float) -> float:
    """Largest one-sided slider jerk where the slider rests at a dead centre (v = a = 0),
    relative to stroke / period^3 (0 when no dwell is met there). [-]"""
    period = profile.period
    x_tol, v_tol, a_tol = 1e-9 * stroke + 1e-12, 1e-9 * stroke / period + 1e-12, \
        1e-9 * stroke / period ** 2 + 1e-12
    worst = 0.0
    for i in range(len(profile.knot_times)):
        for side in profile.one_sided(i):
            x, v, a, j = side[:4]
            at_dc = abs(x) <= x_tol or abs(x - stroke) <= x_tol
            if at_dc and abs(v) <= v_tol and abs(a) <= a_tol:
                worst = max(worst, abs(j) * period ** 3 / stroke)
    return worst


@dataclass(frozen=True)
class OptimisationResult:
    """Result of :func:`optimise`.

    Attributes
    ----------
    fields : list of str
    base, best : dict
        Evaluation records (figures, constraint measures) of the base design and the optimum.
    success : bool
        The optimum is feasible and meets the constraints (hymac's own check of the design
        reported).
    message : str
        The optimiser's own messages.
    converged : bool or None
        Whether the optimiser itself reported success (scipy's ``success``; for a weighted
        front, every run's): a feasible optimum with ``converged`` False is the best design
        evaluated, not a verified optimum.
    front : list of dict
        Multi-objective: the non-dominated feasible records of the archive.
    weighted : list of dict
        Multi-objective: the optimum of each weighted sum.
    evaluations : int
    archive : list of dict
    infeasibility : dict or None
        When no design evaluated meets the constraints (:func:`infeasibility`): how many
        were evaluated, which constraints bind and how often, and the closest design's
        violations; None when a feasible design was found.
    bounds : tuple of (float, float)
        The box ``(low, high)`` of each parameter.
    outside : tuple of dict
        The parameters whose base value (the config as written) lies outside the box:
        ``{"field", "value", "low", "high", "start"}``; ``base`` is that design all the
        same (its figures, the improvement's reference) and the search starts from it
        clamped into the box (``start``).
    start : dict or None
        The record of the clamped start when ``outside`` is not empty, else None.
    """

    fields: list
    objectives: list
    base: dict
    best: dict
    success: bool
    message: str
    front: list
    weighted: list
    evaluations: int
    archive: list
    interrupted: bool = False
    converged: bool | None = None
    infeasibility: dict | None = None
    bounds: tuple = ()
    outside: tuple = ()
    start: dict | None = None

    def at_bounds(self) -> list:
        """The parameters of ``best`` that sit on a bound of the box, as
        ``{"field", "bound" ("lower"/"upper"), "value"}``: the optimum may lie beyond it
        (widen the bounds).  On a bound: within 1e-9 of the parameter's range."""
        out = []
        for name, v, (low, high) in zip(self.fields, self.best["x"], self.bounds):
            tol = 1e-9 * (high - low)
            for bound, b in (("lower", low), ("upper", high)):
                if abs(float(v) - b) <= tol:
                    out.append({"field": name, "bound": bound, "value": float(b)})
        return out

    def summary(self) -> dict:
        def clean(r):
            return {"parameters": dict(zip(self.fields, map(float, r["x"]))),
                    **{k: v for k, v in r.items() if k != "x"}}
        out = {"objectives": self.objectives, "success": self.success, "message": self.message,
               "solver_converged": self.converged,
               "evaluations": self.evaluations, "interrupted": self.interrupted,
               "base": clean(self.base), "best": clean(self.best)}
        f = self.objectives[0]
        # an improvement is a feasible optimum's: an infeasible "best" improves on nothing
        if self.success and np.isfinite(self.base.get(f, np.nan)) and self.base[f] > 0:
            out["improvement"] = 1.0 - self.best[f] / self.base[f]
        if self.infeasibility is not None:
            out["infeasibility"] = self.infeasibility
        if self.outside:            # the base design as written lies outside the bounds
            out["base_outside_bounds"] = list(self.outside)
            out["start"] = clean(self.start) if self.start is not None else None
        if self.success:
            out["at_bounds"] = self.at_bounds()
        if self.front:
            out["pareto_front"] = [clean(r) for r in self.front]
            out["weighted_optima"] = [clean(r) for r in self.weighted]
        return out


def _violation(rec, opts) -> float:
    """Stroke excess, features lost and, as a constraint, the dwell jerk measure beyond its
    tolerance."""
    dwell = max(rec["dwell"] - opts["dwell_tolerance"], 0.0) if opts["dwell"] == "constraint" else 0.0
    return rec["stroke"] + rec.get("features", 0.0) + rec.get("margin", 0.0) + dwell


def _scalar_objective(problem: Problem, opts: dict, weights=None, scales=None):
    f_names = problem.objectives

    def f(x):
        rec = problem.evaluate(x)
        if not rec["feasible"] or rec["stroke"] > 0 or rec.get("discontinuous") or rec.get("features"):
            return _INFEASIBLE * (1.0 + rec["stroke"] + rec.get("features", 0.0)
                                  + rec.get("margin", 0.0))
        if weights is None:
            val = rec[f_names[0]]
            scale = scales[0]
        else:
            val = sum(w * rec[n] / s for w, n, s in zip(weights, f_names, scales))
            scale = 1.0
        if opts["dwell"] == "penalty":
            val += opts["penalty"] * scale * rec["dwell"]
        elif opts["method"] == "nelder-mead":
            val += 1e3 * scale * rec["dwell"] / opts["dwell_tolerance"] * (rec["dwell"] > opts["dwell_tolerance"])
        return float(val)
    return f


def _text(res) -> str:
    """scipy's message without its closing full stop (hymac's sentences add their own)."""
    return str(res.message).rstrip(". ")


def _solve(problem: Problem, opts: dict, x0, bounds, f):
    from scipy.optimize import NonlinearConstraint, differential_evolution, minimize

    lo, hi = np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])
    def cons_fun(x):
        r = problem.evaluate(x)
        return np.array([r["stroke"], r["dwell"]])

    def cons_many(X):                      # DE, vectorised: X has shape (N, S)
        recs = problem.evaluate_many(np.asarray(X, float).T)
        return np.array([[r["stroke"] for r in recs], [r["dwell"] for r in recs]])

    def f_many(X):
        X = np.asarray(X, float).T
        problem.evaluate_many(X)           # one batch call, then the cached records
        return np.array([f(x) for x in X])

    dwell_ub = opts["dwell_tolerance"] if opts["dwell"] == "constraint" else np.inf
    method = opts["method"]
    if method == "differential_evolution":
        nlc = NonlinearConstraint(cons_many, [-np.inf, -np.inf], [0.0, dwell_ub])
        res = differential_evolution(f_many, bounds, constraints=[nlc], seed=opts["seed"],
                                     maxiter=opts["maxiter"], popsize=opts["popsize"],
                                     tol=opts["tol"], polish=False, init="latinhypercube", x0=x0,
                                     vectorized=True, updating="deferred")
        x, msg, converged = res.x, f"differential_evolution: {_text(res)}", bool(res.success)
        if opts["polish"]:
            # SLSQP from the best few designs seen (least violation, then objective): the
            # stroke limit makes the objective a cliff, so one start may land outside it
            ranked = sorted(problem.archive, key=lambda r: (_violation(r, opts) > 0,
                                                            _violation(r, opts), f(r["x"])))
            starts = [res.x] + [r["x"] for r in ranked[:2]
                                if not np.array_equal(r["x"], res.x)][:1]
            cons = [{"type": "ineq", "fun": lambda z: -cons_fun(z)[0]}]
            if np.isfinite(dwell_ub):
                # aim at a tenth of the tolerance: SLSQP meets constraints only to its own
                cons.append({"type": "ineq", "fun": lambda z: 0.1 * dwell_ub - cons_fun(z)[1]})
            for x_start in starts:
                loc = minimize(f, np.clip(x_start, lo, hi), method="SLSQP", bounds=bounds,
                               constraints=cons, options={"maxiter": 40, "ftol": 1e-10})
                if _better(problem.evaluate(np.clip(loc.x, lo, hi)), problem.evaluate(x), f, opts):
                    x = np.clip(loc.x, lo, hi)
                    msg = f"differential_evolution: {_text(res)}; polished by SLSQP: {_text(loc)}"
                    converged = bool(loc.success)
        return np.clip(x, lo, hi), msg, converged
    if method in ("slsqp", "cobyla"):
        cons = [{"type": "ineq", "fun": lambda z: -cons_fun(z)[0]}]
        if np.isfinite(dwell_ub):
            cons.append({"type": "ineq", "fun": lambda z: 0.1 * dwell_ub - cons_fun(z)[1]})
        res = minimize(f, x0, method=method.upper(), bounds=bounds, constraints=cons,
                       options={"maxiter": opts["maxiter"] * 10})
        return np.clip(res.x, lo, hi), f"{method}: {_text(res)}", bool(res.success)
    res = minimize(f, x0, method="Nelder-Mead", bounds=bounds,
                   options={"maxiter": opts["maxiter"] * 20, "xatol": 1e-9, "fatol": 1e-12})
    return np.clip(res.x, lo, hi), f"nelder-mead: {_text(res)}", bool(res.success)


def _ok(rec, opts) -> bool:
    """Feasible, inside the stroke, continuous, and meeting the dwell constraint."""
    return bool(rec["feasible"] and rec["stroke"] <= 0 and not rec.get("discontinuous")
                and rec.get("features", 0.0) == 0 and
                (opts["dwell"] == "penalty" or rec["dwell"] <= opts["dwell_tolerance"]))


def _better(a, b, f, opts) -> bool:
    """Feasible beats infeasible; among infeasible the smaller violation; else the objective."""
    if _ok(a, opts) != _ok(b, opts):
        return _ok(a, opts)
    if not _ok(a, opts):
        va, vb = _violation(a, opts) + (not a["feasible"]), _violation(b, opts) + (not b["feasible"])
        if va != vb:
            return va < vb
    return f(a["x"]) < f(b["x"])


def optimise(study: Study) -> OptimisationResult:
    """Run the optimisation described by ``study`` (``[[parameter]]`` bounds, ``[[tie]]``
    and ``[optimise]``; module docstring)."""
    from hymac.studies.figures import pareto_mask
    from hymac.studies.study import get_field

    opts = options(study)
    bounds = []
    for i, p in enumerate(study.parameters):
        if p.values is not None or p.low is None:
            raise InputError(f"parameter[{i}].low", None, "the optimiser needs low and high bounds")
        bounds.append((p.low, p.high))
    written = []
    for i, p in enumerate(study.parameters):
        v = get_field(study.base, p.field, f"parameter[{i}].field")
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"parameter[{i}].field", p.field,
                             "must address a plain number (SI) of the base config to start from")
        written.append(float(v))
    written = np.array(written)
    x0 = np.clip(written, [b[0] for b in bounds], [b[1] for b in bounds])
    check_bounds(study, x0)
    outside = tuple({"field": p.field, "value": float(v), "low": p.low, "high": p.high,
                     "start": float(s)}
                    for p, v, s in zip(study.parameters, written, x0) if v != s)
    for o in outside:
        warnings.warn(HymacWarning(
            f"{o['field']} = {o['value']:g} of the base config lies outside the bounds "
            f"[{o['low']:g}, {o['high']:g}]: the base design is evaluated as written (the "
            f"improvement is against it) and the search starts from {o['start']:g}"),
            stacklevel=2)
    problem = Problem(study, opts["objectives"])
    start = problem.evaluate(x0)
    # the base as written: evaluated apart, so that the archive (the search, the front)
    # holds only designs inside the bounds
    base = Problem(study, opts["objectives"]).evaluate(written) if outside else start
    refs = [(f, base if np.isfinite(base[f]) else start) for f in opts["objectives"]]
    scales = [abs(r[f]) if np.isfinite(r[f]) and r[f] != 0 else 1.0 for f, r in refs]
    weighted = []
    interrupted = False
    try:
        if len(opts["objectives"]) == 1:
            f = _scalar_objective(problem, opts, None, scales)
            x, msg, converged = _solve(problem, opts, x0, bounds, f)
            best = problem.evaluate(x)
            if not outside and _ok(base, opts) and not _better(best, base, f, opts):
                best, msg = base, msg + "; no better design than the base one was found"
        else:
            msgs, converged = [], True
            for w in np.linspace(0.0, 1.0, opts["front_points"]):
                f = _scalar_objective(problem, opts, (w, 1.0 - w), scales)
                x, m, ok_w = _solve(problem, opts, x0, bounds, f)
                converged = converged and ok_w
                weighted.append(problem.evaluate(x))
                msgs.append(f"w = {w:.2f}: {m}")
            f = _scalar_objective(problem, opts, None, scales)
            best = min(weighted, key=lambda r: (not _ok(r, opts), f(r["x"])))
            msg = " | ".join(msgs)
    except KeyboardInterrupt:
        # stopped by the user: the designs evaluated so far are the result, not lost
        interrupted, converged = True, False
        f = _scalar_objective(problem, opts, None, scales)
        best = min(problem.archive, key=lambda r: (not _ok(r, opts), f(r["x"])))
        msg = (f"interrupted after {len(problem.archive)} evaluations: the best design "
               "evaluated so far")
    front = []
    if len(opts["objectives"]) == 2:
        ok = [r for r in problem.archive if _ok(r, opts)]
        if ok:
            a = np.array([r[opts["objectives"][0]] for r in ok])
            b = np.array([r[opts["objectives"][1]] for r in ok])
            m = pareto_mask(a, b)
            front = sorted([r for r, k in zip(ok, m) if k], key=lambda r: r[opts["objectives"][0]])
    none = not any(_ok(r, opts) for r in problem.archive)
    return OptimisationResult(study.fields, opts["objectives"], base, best,
                              _ok(best, opts) and not interrupted, msg, front, weighted,
                              len(problem.archive), problem.archive, interrupted, converged,
                              infeasibility(study, problem.archive, opts) if none else None,
                              tuple(bounds), outside, start if outside else None)


def check_bounds(study: Study, x0) -> None:
    """Refuse a bound that breaks its field's own constraint (a length <= 0, a ratio out of
    its range ...): each bound is set into the design ``x0`` (the start, inside the box)
    and the config parsed; an error the parser raises for that very field is the bound's.
    A constraint of the whole machine (it does not assemble, the motion leaves the
    stroke) is the search's to meet, not refused here.

    Raises
    ------
    hymac.errors.InputError
        ``parameter[i].low = -0.085: five_bar.crank2 must be > 0 m ...``.
    """
    for i, p in enumerate(study.parameters):
        for key, v in (("low", p.low), ("high", p.high)):
            x = np.array(x0, float)
            x[i] = v
            try:
                parse_design(study, apply_design(study, x))
            except InputError as exc:
                if type(exc) is InputError and exc.field == p.field:
                    raise InputError(f"parameter[{i}].{key}", v, f"{p.field} {exc.constraint}: "
                                     "the bounds must lie inside the values the field may "
                                     "take") from None
            except HymacError:
                pass


#: What each constraint of a study's records requires, as the verdict names it.
_CONSTRAINT_TEXT = {
    "runs": "the design runs the motion (assembles over the cycle, the servo returns)",
    "stroke": "the motion inside [0, stroke]",
    "dwell": "no jerk at a dwell on a dead centre (dwell <= dwell_tolerance)",
    "features": "the base motion's features kept",
    "discontinuous": "no position or velocity jump",
    "transmission_min": "transmission_angle_min_deg >= the study's transmission_min",
    "leverage_min": "servo_leverage_ratio >= the study's leverage_min",
    "rod_transmission_min": "rod_transmission_angle_min_deg >= the study's "
                            "rod_transmission_min",
}


def _shortfalls(study: Study, rec: dict, opts: dict) -> dict:
    """The constraints ``rec`` misses, each with its measure: ``{name: (value, required)}``
    (``runs``: the error), the names of :data:`_CONSTRAINT_TEXT`."""
    obj = rec.get(opts["objectives"][0], np.nan)
    if not (isinstance(obj, (int, float)) and math.isfinite(obj)):
        return {"runs": (rec.get("error") or "not evaluated", None)}
    out = {}
    if study.kind == "two_input":
        m = study.margins
        for name, fig, req in (
                ("transmission_min", "transmission_angle_min_deg",
                 math.degrees(m["transmission_min"])),
                ("leverage_min", "servo_leverage_ratio", m["leverage_min"]),
                ("rod_transmission_min", "rod_transmission_angle_min_deg",
                 math.degrees(m.get("rod_transmission_min", math.radians(30.0))))):
            v = rec.get(fig, np.nan)
            if isinstance(v, (int, float)) and math.isfinite(v) and v < req:
                out[name] = (float(v), float(req))
        if not out and not rec.get("feasible"):
            out["runs"] = (rec.get("error") or "infeasible", None)
        return out
    if rec.get("stroke", 0.0) > 0:
        out["stroke"] = (float(rec["stroke"]), 0.0)
    if opts["dwell"] == "constraint" and rec.get("dwell", 0.0) > opts["dwell_tolerance"]:
        out["dwell"] = (float(rec["dwell"]), opts["dwell_tolerance"])
    if rec.get("features", 0.0) > 0:
        out["features"] = (float(rec["features"]), 0.0)
    if rec.get("discontinuous"):
        out["discontinuous"] = (1.0, 0.0)
    if not out and not rec.get("feasible"):
        out["runs"] = (rec.get("error") or "infeasible", None)
    return out


def infeasibility(study: Study, archive: list, opts: dict) -> dict:
    """Why no design of ``archive`` is feasible: ``evaluated`` (the designs whose figures
    were computed: each met or missed the constraints), ``not_evaluated`` (those that could
    not be analysed, e.g. did not assemble), ``binding`` (per constraint, the number of
    evaluated designs that miss it, most first, with what it requires), ``closest`` (the
    design of least violation, :func:`_violation`: its parameters and each constraint it
    misses with the value and the requirement), ``not_evaluated_example`` (the first
    reason a design could not be analysed) and ``hint`` (what to change, '' if nothing is
    known)."""
    shorts = [_shortfalls(study, r, opts) for r in archive]
    evaluated = [(r, s) for r, s in zip(archive, shorts) if "runs" not in s or len(s) > 1]
    counts = {}
    for _, s in evaluated:
        for k in s:
            counts[k] = counts.get(k, 0) + 1
    binding = [{"constraint": k, "requires": _CONSTRAINT_TEXT[k], "missed_by": n}
               for k, n in sorted(counts.items(), key=lambda kv: -kv[1])]
    pool = evaluated or list(zip(archive, shorts))
    rec, short = min(pool, key=lambda rs: (_violation(rs[0], opts) + (not rs[0]["feasible"])))
    closest = {"parameters": dict(zip(study.fields, map(float, rec["x"]))),
               "violation": float(_violation(rec, opts)),
               "misses": {k: ({"value": v, "required": req} if req is not None
                              else {"error": v}) for k, (v, req) in short.items()}}
    hint = ""
    paths = (study.base.get("paths") or {}) if isinstance(study.base, dict) else {}
    if evaluated and counts.get("leverage_min") == len(evaluated):
        lev = study.margins["leverage_min"]
        least = max(r.get("servo_leverage_ratio", 0.0) for r, _ in evaluated)
        hint = (f"every design evaluated misses leverage_min = {lev:g} (the largest "
                f"servo_leverage_ratio was {least:.4g}): the "
                + ("path takes the servo crank through its type-I singular configuration "
                   "(in line with coupler 2, du/dq2 = 0), as the bundled five-bar path does "
                   "by design (allow_branch_change)" if study.motion in paths else
                   "motion takes the servo through its dead centre (du/dq2 = 0)")
                + "; du/dq2 = 0 there, so the ratio is near 0 for every design that follows "
                  "it that way.  To design for it, set "
                  "[study] leverage_min = 0: the servo then passes that configuration at the "
                  "finite speed the motion gives it (the analysis names each passage), its "
                  "speed and torque figures include the passage, and a design is still "
                  "refused where the servo would have to jump branches or the passage "
                  "folds back")
    failed = [s["runs"][0] for s in shorts if set(s) == {"runs"}]
    return {"evaluated": len(evaluated), "not_evaluated": len(failed),
            "not_evaluated_example": failed[0] if failed else "",
            "binding": binding, "closest": closest, "hint": hint}
