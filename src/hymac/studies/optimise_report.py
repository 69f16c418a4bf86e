"""Outputs of ``hymac optimise``: ``summary.json`` (base and optimum, constraint measures,
Pareto front), ``evaluations.csv`` (every design evaluated), figures (convergence, base vs
optimised motion and servo power, Pareto front) and ``report.html``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hymac.io import atomic_write_text, write_csv, write_json
from hymac.pages import DataFile, Paragraph, Report, Section, Table, Verdict, skipped_figures_note
from hymac.pages.render import write_report
from hymac.studies.outputs import figure_blocks

__all__ = ["write_optimisation", "optimisation_verdict", "bound_notes"]


def _analysis(study, x):
    from hymac.analysis.analyse import analyse_motion
    from hymac.config import parse_rig
    from hymac.studies.study import apply_design
    rig = parse_rig(apply_design(study, x), source=study.config_source)
    return analyse_motion(rig, rig.motions[study.motion], [study.arrangement],
                          points=study.points, step_study=False)


def write_optimisation(study, result, out_dir: Path, figures: bool = True,
                       reproduce: str = "") -> dict:
    """Write the outputs of an :class:`~hymac.studies.optimise.OptimisationResult`; without
    ``figures`` the report says they were skipped."""
    from hymac.errors import HymacError

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = result.summary()
    two_input = study.kind == "two_input"
    if two_input:       # the slider-crank motion's measures do not apply: the margins do
        for rec in [summary["base"], summary["best"], *summary.get("pareto_front", []),
                    *summary.get("weighted_optima", [])]:
            for k in _MOTION_MEASURES:
                rec.pop(k, None)
        summary["constraints"] = _two_input_constraints(study)
    # keyed as every command keys its results (hymac/results/summary.schema.json)
    summary["motions"] = {study.motion: {"arrangements": {study.arrangement: {
        "study": study.name, "base": summary["base"], "best": summary["best"],
        "objectives": summary["objectives"], "success": summary["success"]}}}}
    files = {"summary": write_json(out_dir / "summary.json", summary)}
    cols = {f: [r["x"][i] for r in result.archive] for i, f in enumerate(result.fields)}
    measures = _TWO_INPUT_MEASURES if two_input else ["stroke", "dwell"]
    for k in result.objectives + measures:
        cols[k] = [float(r.get(k, np.nan)) for r in result.archive]
    cols["feasible"] = [float(r["feasible"]) for r in result.archive]
    if two_input:       # how each design's figures were obtained (design_row)
        cols["obtained"] = [str(r.get("obtained", "")) for r in result.archive]
        files["table"] = _write_evaluations(out_dir / "evaluations.csv", cols)
    else:
        files["table"] = write_csv(out_dir / "evaluations.csv", cols)
    pngs = []
    if figures:
        from hymac.studies import figures as fg
        f0 = result.objectives[0]
        ok = [bool(r["feasible"] and r["stroke"] <= 0) for r in result.archive]
        pngs.append((fg.save(fg.convergence(cols[f0], ok, ylabel=f0, title=study.name),
                             out_dir, "convergence"), "objective of every evaluated design"))
        if study.kind == "inverse":
            try:
                fig = fg.motion_comparison(_analysis(study, result.base["x"]),
                                           _analysis(study, result.best["x"]), study.arrangement,
                                           title=f"{study.name}: base vs optimised")
                pngs.append((fg.save(fig, out_dir, "motion_comparison"),
                             "designed motion and servo power, base and optimum"))
            except HymacError:
                pass                          # the base design itself is not analysable
        if len(result.objectives) == 2:
            a, b = result.objectives
            arr = [r for r, k in zip(result.archive, ok) if k]
            fig = fg.pareto_front([r[a] for r in arr], [r[b] for r in arr], xlabel=a, ylabel=b,
                                  title=f"{study.name}: designs evaluated", highlight=(
                                      result.base[a], result.base[b], "base design"))
            pngs.append((fg.save(fig, out_dir, "pareto_front"), "Pareto front of the evaluated designs"))
    files["figures"] = [p for p, _ in pngs]
    rows = [[f, float(xb), float(xo)] for f, xb, xo in
            zip(result.fields, result.base["x"], result.best["x"])]
    rows += [[k, _cell(result.base.get(k)), _cell(result.best.get(k))]
             for k in result.objectives + measures]
    if two_input:
        c = summary["constraints"]
        note = ("Parameters in SI units as the study file names them; figures with the unit in "
                "their name. Constraints used: the machine assembles over the cycle and the "
                "servo returns to its start; transmission_angle_min_deg >= "
                f"{c['transmission_angle_min_deg']['min']:.4g} (type II: the couplers "
                "aligned); servo_leverage_ratio = min|du/dq2| / max|du/dq2| >= "
                f"{c['servo_leverage_ratio']['min']:.4g} (the servo's type I and dead "
                "centre); for the press rod_transmission_angle_min_deg >= "
                f"{c['rod_transmission_angle_min_deg']['min']:.4g} (the rod perpendicular to "
                "the ram's guide); margin is their summed shortfall (0: all met).")
        extra = [Paragraph(c["not_constrained"])]
    else:
        note = ("Parameters in SI units as the study file names them; figures with the unit "
                "in their name; stroke and dwell are the constraint measures (<= 0 and <= the "
                "dwell tolerance meet them).")
        extra = []
    files["report"] = write_report(Report(
        "optimise", study.name, reproduce=reproduce, config=study.config_source,
        verdict=optimisation_verdict(result),
        findings=[] if figures else [skipped_figures_note()],
        sections=[Section(f"Optimisation — {study.name}", (
            Paragraph(f"{result.evaluations} designs evaluated. The optimiser's own status: "
                      f"{result.message}."),
            Table(["parameter or figure", "base", "optimum" if result.success else
                   "closest (infeasible)" if result.infeasibility is not None else "best found"],
                  rows, note=note),
            *extra,
            *figure_blocks(pngs)))],
        data=[DataFile("summary.json", "base and optimum, constraint measures, Pareto front"),
              DataFile("evaluations.csv", "every design evaluated")]), out_dir)
    return files


#: The slider-crank motion's constraint measures (:mod:`hymac.studies.optimise`): 0 by
#: construction in a two-input study, which varies the geometry and keeps the motion.
_MOTION_MEASURES = ("stroke", "dwell", "features")
#: What a two-input study constrains and reports (:mod:`hymac.studies.two_input_design`).
_TWO_INPUT_MEASURES = ["transmission_angle_min_deg", "servo_leverage_ratio",
                       "rod_transmission_angle_min_deg", "margin", "singular",
                       "constant_crank_dead_centres"]


def _write_evaluations(path: Path, cols: dict) -> Path:
    """``evaluations.csv`` with the text column ``obtained`` (``write_csv`` is numeric
    only): numbers as :func:`hymac.io.write_csv` writes them (full precision, a missing
    value empty), text as it is."""
    import csv
    import io
    import math

    buf = io.StringIO()
    w = csv.writer(buf)
    names = list(cols)
    w.writerow(names)
    for i in range(len(cols[names[0]]) if names else 0):
        row = []
        for n in names:
            v = cols[n][i]
            if isinstance(v, str):
                row.append(v)
            else:
                v = float(v) + 0.0
                row.append(repr(v) if math.isfinite(v) else "")
        w.writerow(row)
    return atomic_write_text(path, buf.getvalue())


def _cell(v):
    return ("yes" if v else "no") if isinstance(v, bool) else v


def _two_input_constraints(study) -> dict:
    """The constraints of a two-input study and the singularity it leaves free, with why
    (:mod:`hymac.studies.two_input_design`)."""
    import math
    from hymac.linkage.two_input.singularity import DEFAULT_MARGIN
    from hymac.studies.two_input_design import UNBOUNDED_KINDS
    warn = math.degrees(math.asin(DEFAULT_MARGIN))
    t, lev = study.margins["transmission_min"], study.margins["leverage_min"]
    return {
        "assembly": "the machine assembles over the whole cycle and the servo returns to its "
                    "start",
        "transmission_angle_min_deg": {"min": math.degrees(t),
                                       "guards": "type II: the couplers aligned, the input "
                                                 "torques unbounded"},
        "servo_leverage_ratio": {"min": lev,
                                 "guards": "the servo's type I and dead centre: its speed "
                                           "(v - u_1 w1) / u_2 unbounded"},
        "rod_transmission_angle_min_deg": {
            "min": math.degrees(study.margins.get("rod_transmission_min", math.radians(30))),
            "guards": "the press: the rod perpendicular to the ram's guide, the rod force and "
                      "the input torques unbounded (no rod: not applied)"},
        "singular_kinds": list(UNBOUNDED_KINDS),
        "not_constrained": (
            "Not constrained: the constant-speed crank's dead centre (du/dq1 = 0: its type-I "
            "singularity, crank 1 in line with coupler 1, when the output pin is the joint E; "
            "constant_crank_dead_centres counts its passages and approaches a cycle). A design passing it is feasible: nothing divides by du/dq1 -- the servo "
            "speed (v - u_1 w1) / u_2 and the crank torques of Lagrange's equations stay "
            "finite (with the output at the joint E, as in the press, the load's share F u_1 "
            "vanishes there) and the crank keeps its speed on its flywheel, as a slider-crank's crank passes its two dead centres every turn. "
            "singular marks only the kinds that make a figure unbounded (type II, the servo's "
            f"type I or dead centre, the rod perpendicular to the ram's guide) within the analysis' {warn:.3g} deg warning margin."),
    }


def infeasibility_headline(inf: dict) -> str:
    """``No feasible design among N evaluated ...`` (:func:`hymac.studies.optimise.infeasibility`)."""
    n, k = inf["evaluated"], inf["not_evaluated"]
    bind = "; ".join(f"{b['constraint']} missed by {b['missed_by']} of {n}"
                     for b in inf["binding"])
    return (f"No feasible design among {n} evaluated"
            + (f" ({k} more could not be analysed)" if k else "")
            + (f": {bind}." if bind else "."))


def infeasibility_details(inf: dict) -> list:
    """The lines under the headline: each binding constraint with what it requires, the
    closest design's violations and the hint."""
    out = [f"{b['constraint']}: {b['requires']} -- missed by {b['missed_by']} of "
           f"{inf['evaluated']} designs" for b in inf["binding"]]
    c = inf["closest"]
    miss = "; ".join(f"{k} {v['value']:.4g} against {v['required']:.4g}" if "value" in v
                     else f"{k}: {v['error']}" for k, v in c["misses"].items())
    params = ", ".join(f"{k} = {v:.6g}" for k, v in c["parameters"].items())
    out.append(f"closest design ({params}): {miss} (summed violation {c['violation']:.4g})")
    if inf["not_evaluated"]:
        out.append(f"{inf['not_evaluated']} designs could not be analysed, e.g.: "
                   f"{inf['not_evaluated_example']}")
    if inf.get("hint"):
        out.append(inf["hint"])
    return out


def bound_notes(result) -> tuple:
    """What the bounds say about the result: a base value outside them (the base design is
    the config as written, the search started clamped into the box), a base better than
    every design found inside them, and an optimum on a bound (the optimum may lie beyond
    it).  ``result``: an :class:`~hymac.studies.optimise.OptimisationResult` or an object
    with its ``outside``, ``at_bounds()``, ``base``, ``best``, ``objectives`` and
    ``success``."""
    notes = []
    for o in getattr(result, "outside", ()):
        notes.append(f"the base design (the config as written) has {o['field']} = "
                     f"{o['value']:g}, outside the bounds [{o['low']:g}, {o['high']:g}]: its "
                     f"figures are the base ones; the search started from {o['field']} = "
                     f"{o['start']:g}")
    if not result.success:
        return tuple(notes)
    f = result.objectives[0]
    b, o = result.base.get(f, np.nan), result.best.get(f, np.nan)
    if getattr(result, "outside", ()) and np.isfinite(b) and np.isfinite(o) and b < o:
        notes.append(f"the base design, outside the bounds, is better than every design "
                     f"found inside them ({f} {b:.5g} against {o:.5g}, {o / b:.3g}x "
                     "the base): widen the bounds to include it")
    at = getattr(result, "at_bounds", None)
    for a in (at() if at is not None else ()):
        notes.append(f"the optimum is at the {a['bound']} bound of {a['field']} "
                     f"({a['value']:g}): widen the bounds")
    return tuple(notes)


def optimisation_verdict(result) -> Verdict:
    """The verdict, from both statuses: hymac's check of the design reported (``success``:
    feasible, inside the stroke, the dwell met) and the optimiser's own (``converged``),
    with the notes on the bounds (:func:`bound_notes`)."""
    v = _verdict(result)
    notes = bound_notes(result)
    if not notes:
        return v
    worse = any(n.startswith("the base design, outside the bounds, is better") for n in notes)
    return Verdict(v.headline, "warn" if worse and v.status == "pass" else v.status,
                   tuple(v.details) + notes)


def _verdict(result) -> Verdict:
    if result.interrupted:
        return Verdict("Interrupted: the design shown is the best evaluated so far"
                       + ("" if result.success else ", and it does not meet the constraints")
                       + ".", "warn" if result.success else "fail", (result.message,))
    inf = getattr(result, "infeasibility", None)
    if not result.success and inf is not None and inf["evaluated"]:
        return Verdict(infeasibility_headline(inf), "fail",
                       tuple(infeasibility_details(inf)) + (f"optimiser: {result.message}",))
    if not result.success:
        errors = [r["error"] for r in result.archive if r.get("error")]
        if errors and len(errors) == len(result.archive):
            return Verdict(f"No design could be evaluated ({len(errors)} tried): "
                           f"{errors[0]}", "fail", (f"optimiser: {result.message}",))
        return Verdict("No feasible optimum: the best design found violates a constraint.",
                       "fail", (f"optimiser: {result.message}",)
                       + ((f"{len(errors)} of {len(result.archive)} designs could not be "
                           f"evaluated, e.g.: {errors[0]}",) if errors else ()))
    if result.converged is False:
        return Verdict("The best design found meets every constraint (hymac's check), but the "
                       "optimiser did not report convergence: it is the best design evaluated, "
                       "not a verified optimum.", "warn", (f"optimiser: {result.message}",))
    return Verdict("Feasible optimum: the optimiser converged and the design meets every "
                   "constraint (hymac's check).", "pass", (f"optimiser: {result.message}",))
