"""Files written by ``hymac size``: ``summary.json``, ``sizing.csv``, figures and its
``report.html`` (a :class:`hymac.pages.Report`, rendered by the one renderer), all written
atomically."""

from __future__ import annotations

from pathlib import Path

from hymac.io import atomic_write_text, write_json
from hymac.pages import Column, DataFile, Figure, Finding, Paragraph, Report, Section, Table
from hymac.pages import Verdict, skipped_figures_note
from hymac.pages.render import write_report

__all__ = ["write_sizing", "figure_blocks"]


def figure_blocks(pngs) -> list:
    """``(png, caption)`` pairs as report figures (the caption doubles as the alt text's
    subject)."""
    return [Figure(Path(p), c, alt="Chart: " + c) for p, c in pngs]


_CHECKS = ("peak_torque", "rms_torque", "max_speed", "inertia_ratio", "envelope")


def write_sizing(result, out_dir: Path, figures: bool = True, reproduce: str = "") -> dict:
    """Write the outputs of ``hymac size`` for a :class:`~hymac.studies.size_rig.SizingResult`:
    ``summary.json``, ``sizing.csv`` (one row per motion, arrangement, role and candidate:
    every check's margin), torque-speed figures of the chosen motors (``figures``) and
    ``report.html`` (without figures, saying they were skipped).

    Returns
    -------
    dict
        Paths written: ``summary``, ``table``, ``report``, ``figures`` (list).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cols: dict[str, list] = {"motion": [], "arrangement": [], "role": [], "rank": [],
                             "chosen": [], "passed": []}
    for c in _CHECKS:
        cols[f"{c}_margin"] = []
    cols["resistor_average_W"] = []
    pngs, sections, chosen = [], [], []
    for name, ms in result.motions.items():
        rows = []
        for role, table in (("servo", ms.servo), ("constant_speed_motor", ms.constant_speed_motor)):
            for arr, sel in table.items():
                for rank, cand in enumerate(sel.candidates):
                    cols["motion"].append(name)
                    cols["arrangement"].append(arr)
                    cols["role"].append(role)
                    cols["rank"].append(rank)
                    cols["chosen"].append(sel.chosen is cand)
                    cols["passed"].append(cand.passed)
                    for c in _CHECKS:
                        cols[f"{c}_margin"].append(cand.checks[c].margin)
                    cols["resistor_average_W"].append(cand.regeneration["resistor_average_W"])
                best = sel.chosen
                margins = [best.checks[c].margin if best else None for c in _CHECKS]
                if best and role == "constant_speed_motor":    # a flywheel is welcome there
                    margins[_CHECKS.index("inertia_ratio")] = f"{margins[3]:.3g} (not enforced)"
                chosen.append((name, arr, role, best))
                rows.append([f"{arr} — {role.replace('_', ' ')}",
                             best.motor.name if best else
                             f"none passes ({sel.shortfall()})"] + margins
                            + [best.regeneration["resistor_average_W"] if best else None])
                if figures and best is not None:
                    from hymac.studies import figures as fg
                    stem = f"torque_speed_{name}_{arr}_{role}"
                    pngs.append((fg.save(fg.torque_speed_envelope(
                        best, f"{name} {arr} {role.replace('_', ' ')}"), out_dir, stem),
                        f"{name}, {arr}: {role.replace('_', ' ')} against {best.motor.name}"))
        v = ms.verdict.get("hybrid_vs_programmable", {})
        text = []
        if v:
            ratio = v["peak_power_ratio"]
            thesis = f"; thesis 9.2: {v['thesis_9_2']}" if v["thesis_9_2"] else ""
            text.append(f"Servo peak power, hybrid / programmable: "
                        f"{ratio:.3g} ({v['requirement']}{thesis}). "
                        f"Catalogue choice: {v['rating']} (the check with the least margin: "
                        + ", ".join(f"{c} for the {a}" for a, c in v["binding_check"].items() if c)
                        + ").")
            c = ms.verdict["constant_speed_motor_supplies"]
            text.append(f"The constant-speed motor runs at {c['speed_rad_s']:.4g} rad/s and "
                        f"supplies {c['mean_power_W']:.4g} W on average, {c['peak_power_W']:.4g} W "
                        f"at peak, RMS torque {c['rms_torque_Nm']:.4g} N m.")
        sections.append(Section(f"Sizing — motion {name}", (
            *[Paragraph(t) for t in text], *[Finding(w) for w in ms.analysis.warnings],
            Table(["arrangement — drive", "chosen motor"]
                  + [Column(f"{c.replace('_', ' ')} margin", "-") for c in _CHECKS]
                  + [Column("braking resistor", "W")], rows,
                  note="A margin is the relative headroom available / required - 1; a check "
                       "passes at or above its rule's own margin (hymac.studies.sizing)."),
            *figure_blocks([p for p in pngs if p[1].startswith(f"{name},")]))))
    written = {"summary": write_json(out_dir / "summary.json", result.summary()),
               "table": _write_table(out_dir / "sizing.csv", cols),
               "figures": [p for p, _ in pngs]}
    illustrative = any(m.illustrative for m in result.catalogue.motors)
    note = illustrative_note(result)
    missing = [f"{n} {a} {r.replace('_', ' ')}" for n, a, r, b in chosen if b is None]
    verdict = Verdict(
        ("Every drive has a catalogue motor that passes every check." if not missing else
         f"No catalogue motor passes every check for: {', '.join(missing)}."),
        "pass" if not missing else "fail" if len(missing) == len(chosen) else "warn",
        tuple(f"{n} {a} {r.replace('_', ' ')}: {b.motor.name}" for n, a, r, b in chosen
              if b is not None))
    intro = Section("Catalogue", (Paragraph(
        f"{len(result.catalogue)} motors from {result.catalogue.source}."
        + (" Entries marked illustrative are invented typical data." if illustrative else "")),))
    written["report"] = write_report(Report(
        "size", result.rig.name, reproduce=reproduce, config=result.rig.source, verdict=verdict,
        findings=([Finding(note, "note")] if note else [])
        + ([] if figures else [skipped_figures_note()]), sections=[intro] + sections,
        data=[DataFile("summary.json", "the chosen motors and every check's margin"),
              DataFile("sizing.csv", "every candidate: motion, arrangement, role, rank, "
                                     "margins")]), out_dir)
    return written


def _write_table(path: Path, cols: dict) -> Path:
    """CSV with text columns (``write_csv`` is numeric only)."""
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf)
    names = list(cols)
    w.writerow(names)
    for i in range(len(cols[names[0]]) if names else 0):
        w.writerow([repr(float(cols[n][i])) if isinstance(cols[n][i], float) else cols[n][i]
                    for n in names])
    return atomic_write_text(path, buf.getvalue())


def illustrative_note(result) -> str:
    """One line saying which chosen motors of a dc sizing are illustrative (invented, not
    products) and where real ones are (``""`` when none is)."""
    names = sorted({sel.chosen.motor.name for ms in result.motions.values()
                    for table in (ms.servo, ms.constant_speed_motor)
                    for sel in table.values()
                    if sel.chosen is not None and sel.chosen.motor.illustrative})
    if not names:
        return ""
    return (f"illustrative (invented, not products): {', '.join(names)}; for real products "
            "size with --catalogue drives-sourced.toml")
