"""The report of ``hymac simulate`` as a :class:`hymac.pages.Report`: every run's following
and slider (or output) error and settling, the motors' and the crank's peaks from the dense
RK4 solution with how each was obtained, the runs that diverged, the studies' results and
every figure — rendered by :func:`hymac.pages.render.write_report`."""

from __future__ import annotations

from pathlib import Path

from hymac.pages import Column, DataFile, Figure, Finding, Paragraph, Report, Section, Table
from hymac.pages import Verdict, skipped_figures_note
from hymac.pages.render import write_report

__all__ = ["simulation_report", "write_simulation_report", "FIGURE_CAPTIONS", "drive_tables"]

#: Figure file suffix -> what it shows.
FIGURE_CAPTIONS = {
    "motor-response": "constant-speed motor: speed, current and armature voltage",
    "servo-response": "servo-motor: command and response, following error, current and voltage",
    "crank-response": "crank and slider: designed and simulated motion, slider error",
    "torques": "torques of the motors, the differential members and the crank",
    "powers": "power of the motors and the crank",
    "servo-pulse": "servo-motor alone, finite pulse at each derivative gain (thesis 4.4.2)",
    "servo-square": "servo-motor alone, square wave at each derivative gain (thesis 4.4.2)",
    "motor-characteristics-constant": "constant-speed motor: speed-torque characteristics "
                                      "(thesis fig. 4.4), simulated and the steady line",
    "motor-characteristics-servo": "servo-motor: speed-torque characteristics (thesis fig. 4.4)",
    "temperatures": "drives: winding and housing temperatures over repeated cycles against "
                    "the insulation class",
    "power-flows": "drives: electrical power of each motor, mains and braking resistor, and "
                   "the dc-bus voltage over the last cycle",
}


def _caption(path: Path) -> str:
    stem = Path(path).stem
    for key in sorted(FIGURE_CAPTIONS, key=len, reverse=True):
        if stem.endswith(key):
            run = stem[: -len(key)].rstrip("-")
            return (f"{run}: " if run else "") + FIGURE_CAPTIONS[key]
    return stem


def _error_cells(s: dict) -> tuple:
    """(output error max, its unit, relative error max) of a run's summary."""
    if "output_error_rad" in s:
        return s["output_error_rad"]["max"] * 1e3, "mrad", None
    e = s.get("slider_error_m", {}).get("max")
    rel = s.get("slider_relative_error", {}).get("max")
    return (None if e is None else e * 1e3), "mm", (None if rel is None else rel * 100)


def _runs_table(summaries: list) -> Table:
    rows = []
    for s in summaries:
        err, unit, rel = _error_cells(s)
        sv = s["servo"]
        steady = s["cycles_to_steady_state"]
        rows.append((s["run"], s["cycles_simulated"], steady if steady is not None else "not yet",
                     s["following_error_rad"]["max"] * 1e3, s["following_error_rad"]["rms"] * 1e3,
                     f"{err:.4g} {unit}" if err is not None else None, rel,
                     sv["torque_Nm"]["min"], sv["torque_Nm"]["max"], sv["torque_Nm"]["rms"]))
    return Table(("run", "cycles", "steady from cycle", Column("following error max", "mrad"),
                  Column("following error rms", "mrad"), "slider (output) error max",
                  Column("slider error / stroke", "%"), Column("servo T min", "N m"),
                  Column("servo T max", "N m"), Column("servo T rms", "N m")), rows,
                 title="Runs: errors and settling (last simulated cycle)",
                 note="Errors sampled at the outer steps; the following error is the servo's "
                      "angle against its command.")


def _peaks_table(summaries: list) -> Table:
    rows = []
    for s in summaries:
        for key, label in (("servo", "servo"), ("constant_speed_motor", "constant-speed motor"),
                           ("crank", "crank")):
            d = s.get(key)
            if not d:
                continue
            rows.append((s["run"], label, d["torque_Nm"]["min"], d["torque_Nm"]["max"],
                         d["speed_rad_s"]["min"], d["speed_rad_s"]["max"],
                         d["power_W"]["min"], d["power_W"]["max"],
                         d["energy_J"]["motoring"], d["energy_J"]["regenerating"],
                         d["torque_Nm"].get("obtained")))
    return Table(("run", "drive", Column("T min", "N m"), Column("T max", "N m"),
                  Column("ω min", "rad/s"), Column("ω max", "rad/s"), Column("P min", "W"),
                  Column("P max", "W"), Column("E motoring", "J"),
                  Column("E regenerating", "J"), "peaks obtained"), rows,
                 title="Peaks of the motors and the crank (last simulated cycle)",
                 note="Motor peaks from the dense RK4 solution (every inner step, "
                      "Hermite-refined) unless stated as sampled.")


def _studies(extra: dict) -> list:
    out = []
    tests = extra.get("servo_tests")
    if tests:
        rows = [(sig, t["Kg2"], t["Kv2"], t["natural_frequency_rad_s"],
                 t["damping_ratio_closed_form"], t["overshoot_simulated"] * 100,
                 t["overshoot_closed_form"] * 100) for sig, ts in tests.items() for t in ts]
        out.append(Table(("signal", "Kg2", "Kv2",
                          Column("natural frequency", "rad/s"), Column("damping ratio", "-"),
                          Column("overshoot simulated", "%"),
                          Column("overshoot closed form", "%")), rows,
                         title="Servo test signals (thesis 4.4.2)"))
    chars = extra.get("motor_characteristics")
    if chars:
        rows = [(k, min(v["speed_rad_s"]), max(v["speed_rad_s"]), min(v["torque_Nm"]),
                 max(v["torque_Nm"])) for k, v in chars.items()]
        out.append(Table(("motor at voltage", Column("ω min", "rad/s"), Column("ω max", "rad/s"),
                          Column("T min", "N m"), Column("T max", "N m")), rows,
                         title="Motor characteristics (thesis fig. 4.4): the ranges simulated"))
    return out


def _drive_sections(drives: dict) -> list:
    """Sections of the drive-machine runs (:mod:`hymac.simulation.drive_command`)."""
    if not drives:
        return []
    runs = []
    for name, d in drives.items():
        sv = d["servo"]
        runs.append((name, sv.get("motor", "thesis dc servo"), d["following_error_rad"]["max"] * 1e3,
                     sv["torque_Nm"]["rms"], sv.get("voltage_limited_share"),
                     sv.get("current_limited_share"), sv.get("peak_envelope_margin_Nm")))
    content = [Table(("run", "servo motor", Column("following error max", "mrad"),
                      Column("servo T rms", "N m"), Column("at voltage limit", "-"),
                      Column("at current limit", "-"), Column("peak-envelope margin", "N m")),
                     runs, title="Runs with the drives (last simulated cycle)")]
    return [Section("Drives", tuple(content + drive_tables(drives)))]


def drive_tables(drives: dict) -> list:
    """The heating, energy and dc-bus tables of drive runs: ``{run: entry}`` with the
    entries' ``thermal`` and ``energy_per_cycle`` (``hymac simulate``'s drive runs, the
    two-input machine's ac runs)."""
    heat, energy, buses = [], [], []
    for name, d in drives.items():
        for side, h in d.get("thermal", {}).items():
            if isinstance(h, str):
                heat.append((name, side, h, None, None, None, None, None, None, None))
            else:
                heat.append((name, side, h["motor"], h["winding_loss_W"], h["housing_loss_W"],
                             h["winding_steady_degC"] if not h["thermal_runaway"] else
                             f"runaway (limit at cycle {h['cycles_to_limit']})",
                             h["housing_steady_degC"],
                             f"{h['limit_degC']:.0f} (class {h['insulation_class']})",
                             h["margin"] * 100, h["cycles"]))
        e = d.get("energy_per_cycle")
        if not e:
            continue
        for side, m in e["motors"].items():
            energy.append((name, side, m["motor"], m["supply"], m["motoring_J"],
                           m["regenerated_J"], m["mechanical_J"], m["copper_J"],
                           m["iron_J"] + m["rotor_J"] + m["stator_J"],
                           m.get("constant_mismatch_J", 0.0)))
        rows = [(f"separate: {side}", b) for side, b in e["separate_drives"].items()]
        if "shared_bus" in e:
            rows.append(("shared", e["shared_bus"]))
        for label, b in rows:
            buses.append((name, label, b["rectifier_voltage_V"], b["capacitance_F"] * 1e6,
                          b["mains_J"], b["braking_resistor_J"], b["braking_resistor_peak_W"],
                          "yes" if b["resistor_needed"] else "no", b["capacitor_swing_J"],
                          b["voltage_ripple_V"], b.get("recirculated_J")))
    content = []
    if heat:
        content.append(Table(("run", "motor", "model", Column("winding loss", "W"),
                              Column("housing loss", "W"), Column("winding steady", "degC"),
                              Column("housing steady", "degC"), "limit [degC]",
                              Column("margin", "%"), "cycles run"), heat,
                             title="Heating: the two-node network over repeated cycles",
                             note="Losses of the simulated last cycle (copper at 20 degC, "
                                  "scaled with the winding temperature where the network has "
                                  "R(T)); margin = (limit - ambient) / (steady rise) - 1."))
    if energy:
        from hymac.results.energy_words import ELECTRICAL, MECHANICAL
        content.append(Table(("run", "motor", "model", "supply",
                              Column(f"motoring, {ELECTRICAL}", "J"),
                              Column(f"regenerated, {ELECTRICAL}", "J"),
                              Column(MECHANICAL, "J"),
                              Column("copper", "J"), Column("iron, rotor, stator", "J"),
                              Column("Kt/Ke mismatch", "J")),
                             energy, title="Energy per cycle of each motor",
                             note="Motoring and regenerated: the electrical energy at the "
                                  "motor's terminals, its power as interval means of the "
                                  "run's energy quadratures (a run's printed and summary "
                                  "servo energy_J is mechanical, at the shaft); "
                                  "mechanical = electrical - losses - Kt/Ke "
                                  "mismatch - change of winding energy. The mismatch is the "
                                  "power between a PMSM's back-EMF (from its datasheet Ke) and "
                                  "its torque (from its datasheet Kt): not a loss, it changes "
                                  "sign with the power flow (hymac.drives.pmsm); 0 for the "
                                  "other motors."))
    if buses:
        content.append(Table(("run", "bus", Column("V_0", "V"), Column("C", "uF"),
                              Column("from mains", "J"), Column("braking resistor", "J"),
                              Column("resistor peak", "W"), "resistor needed",
                              Column("capacitor swing", "J"), Column("voltage ripple", "V"),
                              Column("recirculated", "J")), buses,
                             title="DC buses per cycle: separate drives and a shared bus",
                             note="Periodic state of the bus (rectifier, capacitor, braking "
                                  "chopper; hymac.drives.dc_bus)."))
    return content


def _drive_verdict(drives: dict, failures: dict) -> Verdict:
    """Headline of a ``hymac simulate`` run with the drives only."""
    worst = max(drives, key=lambda n: drives[n]["following_error_rad"]["max"])
    text = (f"{len(drives)} run(s) with the drives; the largest following error is "
            f"{drives[worst]['following_error_rad']['max'] * 1e3:.3g} mrad ({worst}).")
    details, status = [], "pass"
    for name, d in drives.items():
        for side, h in d.get("thermal", {}).items():
            if isinstance(h, dict):
                details.append(f"{name} {side} {h['motor']}: " + (
                    f"thermal runaway, the {h['limit_degC']:.0f} degC limit passed at cycle "
                    f"{h['cycles_to_limit']}" if h["thermal_runaway"] else
                    f"winding {h['winding_steady_degC']:.1f} degC steady against "
                    f"{h['limit_degC']:.0f} degC"))
                if not h["within_limit"]:
                    status = "fail"
        e = d.get("energy_per_cycle", {})
        needed = [k for k, b in e.get("separate_drives", {}).items() if b["resistor_needed"]]
        if needed:
            details.append(f"{name}: braking resistor needed on the separate {', '.join(needed)} "
                           "drive(s)")
        if "shared_bus" in e:
            details.append(f"{name}: shared bus " + ("needs a braking resistor" if
                           e["shared_bus"]["resistor_needed"] else "needs no braking resistor"))
        if d.get("warnings"):
            status = "warn" if status == "pass" else status
    if failures:
        text += f" {len(failures)} run(s) diverged: {', '.join(failures)}."
        status = "fail"
    return Verdict(text, status, tuple(details))


def simulation_report(results, figures, rig, notes=(), failures=None, extra=None,
                      reproduce: str = "", figures_skipped: bool = False) -> Report:
    """The :class:`~hymac.pages.Report` of a ``hymac simulate`` run.

    Parameters
    ----------
    results : list of SimulationResults
        The runs that finished.
    figures : list of Path
        Figure files written (captions from :data:`FIGURE_CAPTIONS`).
    rig : Rig
    notes : sequence of str
        Notes of the set-ups (e.g. the command a variant uses).
    failures : dict
        ``{run: message}`` of the runs that diverged.
    extra : dict
        ``summary.json``'s ``studies`` block.
    reproduce : str
        The command line that reproduces the run.
    figures_skipped : bool
        Written without figures (``--no-figures``): the report says so.
    """
    failures = failures or {}
    summaries = [{"run": r.name, "csv": f"{r.name}.csv", **r.summary()} for r in results]
    findings = [Finding(f"{name} diverged: {msg}", "error") for name, msg in failures.items()]
    findings += [Finding(f"{r.name}: {w}") for r in results for w in r.warnings]
    findings += [Finding(f"{name}: {w}") for name, d in ((extra or {}).get("drives") or {}).items()
                 for w in d.get("warnings", ())]
    findings += [Finding(n, "note") for n in sorted(set(notes))]
    if summaries:
        worst = max(summaries, key=lambda s: s["following_error_rad"]["max"])
        err, unit, _ = _error_cells(worst)
        headline = (f"{len(summaries)} run(s) simulated; the largest following error is "
                    f"{worst['following_error_rad']['max'] * 1e3:.3g} mrad ({worst['run']})"
                    + (f", slider error {err:.3g} {unit}" if err is not None else "") + ".")
        if failures:
            headline += f" {len(failures)} run(s) diverged: {', '.join(failures)}."
        unsettled = [s["run"] for s in summaries if s["cycles_to_steady_state"] is None]
        details = ([f"not yet in periodic steady state: {', '.join(unsettled)} "
                    "(--until-steady continues cycle by cycle)"] if unsettled else [])
        status = "fail" if failures else "warn" if unsettled else "pass"
        verdict = Verdict(headline, status, tuple(details))
    elif (extra or {}).get("drives"):
        verdict = _drive_verdict(extra["drives"], failures)
    else:
        verdict = Verdict("No run finished: every simulation diverged.", "fail")
    sections = []
    if summaries:
        integ = summaries[0]["integration"]
        sections.append(Section("Runs", (
            Paragraph(f"Integration: {integ['method']}, outer step "
                      f"{integ['outer_step'] * 1e3:.4g} ms, {integ['inner_steps']} inner steps "
                      f"({integ['inner_step'] * 1e3:.4g} ms), {integ['backend']} backend; servo "
                      f"command indexed by {'the master angle' if integ.get('command') == 'master' else 'time'}.",
                      small=True),
            _runs_table(summaries), _peaks_table(summaries))))
    sections += _drive_sections((extra or {}).get("drives", {}))
    studies = _studies(extra or {})
    if studies:
        sections.append(Section("Studies", tuple(studies)))
    figs = [Figure(Path(p), _caption(p), alt="Chart: " + _caption(p)) for p in figures]
    by_run: dict = {}
    for f in figs:
        by_run.setdefault(f.caption.split(":")[0] if ":" in f.caption else "", []).append(f)
    for run, fs in by_run.items():
        sections.append(Section(f"Figures — {run}" if run else "Figures", tuple(fs)))
    data = [DataFile("summary.json", "settled-cycle figures per run, keyed "
                                     "motions.<m>.arrangements.<arr>.<cam|time>")]
    data += [DataFile(s["csv"], f"{s['run']}: time histories, SI units in the header")
             for s in summaries if s.get("csv")]
    for name, d in ((extra or {}).get("drives") or {}).items():
        data.append(DataFile(d["csv"], f"{name}: time histories with the drives"))
        for key, what in (("thermal", "temperatures at the end of each recorded cycle"),
                          ("energy", "the last cycle's power flows and bus voltages")):
            if key in d.get("files", {}):
                data.append(DataFile(d["files"][key], f"{name}: {what}"))
    if figures_skipped:
        findings.append(skipped_figures_note())
    else:
        data.append(DataFile("figures", "every figure (PNG)"))
    return Report("simulate", rig.name, reproduce=reproduce, config=rig.source,
                  verdict=verdict, findings=findings, sections=sections, data=data)


def write_simulation_report(out, results, figures, rig, notes=(), failures=None, extra=None,
                            reproduce: str = "", figures_skipped: bool = False) -> Path:
    """Write ``report.html`` of ``hymac simulate`` into ``out`` (and refresh the indexes);
    ``figures_skipped``: without figures (``--no-figures``), saying so."""
    return write_report(simulation_report(results, figures, rig, notes, failures, extra,
                                          reproduce, figures_skipped), out)
