"""Write everything ``hymac analyse`` produces into a results folder.

Order matters for a run that fails half way: ``summary.json`` and the CSVs first (the
numbers), then the figures, then ``report.html`` — each file written atomically, so what was
finished is kept and nothing is left truncated.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from hymac.report import figures as F
from hymac.report.data import motion_table, write_csv, write_json
from hymac.report.html import render_report

__all__ = ["write_analysis"]


def write_analysis(result, out: Path, command: str = "hymac analyse",
                   progress: Callable[[str], None] | None = None,
                   figures: bool = True) -> dict:
    """Write data, figures and the HTML report of an :class:`AnalysisResult`.

    Returns
    -------
    dict
        ``{"summary": path, "csv": [paths], "figures": [paths], "report": path or None}``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda s: None)
    written = {"summary": write_json(out / "summary.json", result.summary()), "csv": [],
               "figures": [], "report": None}
    for name, m in result.motions.items():
        written["csv"].append(write_csv(out / f"{name}.csv", motion_table(m)))
    if not figures:
        return written
    rated_t, rated_w = result.rig.servo_motor.rated_torque, result.rig.servo_motor.rated_speed
    fig_paths: dict = {}
    for name, m in result.motions.items():
        say(f"figures for motion {name}")
        title = F.MOTION_TITLES.get(name, name)
        items = [
            (F.designed_motion(m), f"{name}-motion", f"Designed slider motion {title} (cf. thesis fig. 2.3/2.5/2.7)"),
            (F.crank_motion(m), f"{name}-crank", f"Crank motion {title} (cf. figs. 3.2-3.4)"),
            (F.crank_torque(m), f"{name}-crank-torque", f"Crank torque {title} (cf. figs. 3.6-3.8)"),
        ]
        if "hybrid" in m.arrangements:
            items += [
                (F.separate_inputs(m), f"{name}-inputs", f"Separate crank inputs {title} (cf. figs. 3.9-3.11)"),
                (F.torques_and_powers(m), f"{name}-power-flow", f"Torques and power flow, hybrid, {title} (cf. figs. 6.2-6.7)"),
            ]
        if any(r.servo is not None for r in m.arrangements.values()):
            items += [
                (F.servo_requirements(m), f"{name}-servo", f"Servo requirements {title} (cf. figs. 7.9, 7.11, 7.12)"),
                (F.torque_speed(m, rated_t, rated_w), f"{name}-torque-speed", f"Servo torque-speed, four quadrants, {title} (cf. figs. 7.8, 7.10)"),
            ]
        if m.step_study:
            items.append((F.step_study(m), f"{name}-step-study", f"Peaks against the sampling step, {title}"))
        fig_paths[name] = []
        for fig, stem, caption in items:
            png, svg = F.save(fig, out / "figures", stem)
            written["figures"] += [png, svg]
            fig_paths[name].append((png, caption))
    if any(m.arrangements.get(a) is not None and m.arrangements[a].servo is not None
           for m in result.motions.values() for a in ("programmable", "hybrid", "reversed")):
        png, svg = F.save(F.comparison(result), out / "figures", "comparison")
        written["figures"] += [png, svg]
        fig_paths["_all"] = [(png, "Servo requirements of every motion and arrangement")]
    say("report.html")
    written["report"] = render_report(result, fig_paths, out, command)
    return written
