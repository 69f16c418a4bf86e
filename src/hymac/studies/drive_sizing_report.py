"""Outputs of the drive sizing (:mod:`hymac.studies.drive_sizing`): ``summary.json``,
``combinations.csv`` (every servo x gearbox combination with each check's margin) and the
figures (matplotlib, Agg, only here, imported when a figure is drawn):

* ``envelope_<motion>_<arrangement>.png``: the chosen servo's peak and continuous
  torque-speed envelopes at its bus voltage (motoring and braking) with the cycle's
  operating trajectory (motor speed, motor torque), and the induction motor's steady Kloss
  characteristic with its trajectory;
* ``thermal_<motion>.png``: winding temperature over repeated cycles to the thermal steady
  state, against the permitted temperature;
* ``energy_<motion>_<arrangement>.png``: the two motors' electrical power over the cycle
  and the energies per cycle on separate drives and on a shared dc bus;
* ``following_<motion>.png``: the following error of the chosen servos under their drive
  cascades (:mod:`hymac.drives.cascade`).

Each figure is laid out by :func:`hymac.pages.figures.fit_layout`, its legend below the
axes (:func:`~hymac.pages.figures.legend_below`), outside the data.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import numpy as np

from hymac.drives.gearbox import DIRECT
from hymac.drives.selection import CHECKS
from hymac.io import atomic_write_text, output_file, write_json
from hymac.pages.figures import fit_layout, legend_below
from hymac.studies.drive_sizing import servo_operation

__all__ = ["write_drive_sizing", "envelope_figure", "thermal_figure", "energy_figure",
           "following_figure", "finish_heating_axes"]

RPM = 30.0 / np.pi


def _plt():
    """matplotlib's pyplot on the Agg backend, imported when a figure is drawn (the data
    and the report of ``--no-figures`` import no matplotlib)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out_dir: Path, stem: str) -> Path:
    path = output_file(out_dir, f"{stem}.png")
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)                 # laid out when drawn: the size as made
    _plt().close(fig)
    os.replace(tmp, path)
    return path


def _pick(sizing):
    c = sizing.servo.combinations
    return sizing.servo.chosen or tuple(int(x) for x in c.closest())


def envelope_figure(result, motion: str, arrangement: str):
    """Torque-speed envelopes of the chosen motors with the cycle's trajectory."""
    cat = result.catalogue
    s = result.motions[motion][arrangement]
    m_i, g_i = _pick(s)
    entry = cat.servos[m_i]
    gear = ((DIRECT,) + tuple(cat.gearboxes))[g_i]
    wm, tm, _ = servo_operation(s.servo.load, entry, gear)
    motor = entry.motor
    ncols = 2 if s.constant is not None and s.constant.chosen is not None else 1
    fig, axes = _plt().subplots(1, ncols, figsize=(6.2 * ncols, 5.0), squeeze=False)
    ax = axes[0, 0]
    wlim = max(motor.max_speed, 1.05 * float(np.max(np.abs(wm))))
    w = np.linspace(-wlim, wlim, 801)
    for sign, ls in ((1.0, "-"), (-1.0, "-")):      # torque sign: quadrants I+II, III+IV
        pk = sign * motor.peak_envelope(w, sign)
        ct = sign * motor.continuous_envelope(w, sign)
        ax.plot(w * RPM, pk, "C3", ls=ls, lw=1.5, label="servo: peak" if sign > 0 else None)
        ax.plot(w * RPM, ct, "C0", ls="--", lw=1.5, label="continuous (S1)" if sign > 0 else None)
    ax.plot(wm * RPM, tm, "k.", ms=2.5, label="servo's cycle")
    t_rms = float(np.sqrt(np.mean(tm ** 2)))
    w_avg = float(np.mean(np.abs(wm)))
    ax.plot([w_avg * RPM], [t_rms], "C2D", ms=7, label=f"RMS {t_rms:.3g} N m at mean |n|")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlabel("motor speed [rpm]")
    ax.set_ylabel("motor torque [N m]")
    chosen = "chosen" if s.servo.chosen else "closest, none passes"
    ax.set_title(f"{motion} {arrangement}: servo {entry.name}\n+ {gear.name} ({chosen}; "
                 f"bus {motor.bus_voltage:.0f} V)", fontsize=9)
    ax.grid(alpha=0.3)
    if ncols == 2:
        k = s.constant
        i, f = k.chosen
        im = cat.inductions[i].motor
        r = k.responses[i]
        w_i, t_i = r.speed[f], r.torque[f]
        ax2 = axes[0, 1]
        lo = min(float(w_i.min()), im.rated_speed) - 0.5 * im.rated_slip * im.synchronous_speed
        wk = np.linspace(max(0.0, im.synchronous_speed * (1 - 1.3 * im.breakdown_slip)),
                         im.synchronous_speed * 1.02, 600)
        ax2.plot(wk * RPM, im.torque(wk), "C3", lw=1.5, label="induction motor: Kloss (steady)")
        ax2.axhline(im.breakdown_torque, color="C3", ls=":", lw=1, label="breakdown T_k")
        ax2.axhline(im.rated_torque, color="C0", ls="--", lw=1, label="rated T_N")
        ax2.plot(w_i * RPM, t_i, "k-", lw=1, label="its cycle (dynamic slip model)")
        ax2.set_xlim(lo * RPM, im.synchronous_speed * 1.01 * RPM)
        ax2.set_xlabel("motor speed [rpm]")
        ax2.set_ylabel("electromagnetic torque [N m]")
        ax2.set_title(f"constant-speed: {cat.inductions[i].name}, flywheel "
                      f"{k.flywheels[f]:g} kg m^2,\nbelt {k.belt_ratio[i]:.3g}, fluctuation "
                      f"{r.fluctuation[f] * 100:.2g} %", fontsize=9)
        ax2.grid(alpha=0.3)
    legend_below(fig, list(axes.flat), fontsize=7, rows_by_axes=True)   # a row a motor
    fit_layout(fig)
    return fig


def thermal_figure(result, motion: str):
    """Winding temperature over cycles of the chosen motors of every arrangement."""
    fig, ax = _plt().subplots(figsize=(6.5, 4.2))
    limits = set()
    for k, (arr, s) in enumerate(result.motions[motion].items()):
        for h, role, ls in ((s.servo_thermal, "servo", "-"), (s.constant_thermal, "constant", "--")):
            if h is None:
                continue
            ax.plot(h.time / 60.0, h.winding, ls=ls, color=f"C{k}",
                    label=f"{arr} {role}: {h.steady_winding:.0f} degC steady")
            limits.add(h.limit)
    for lim in sorted(limits):
        ax.axhline(lim, color="C3", lw=0.8, ls=":")
        ax.annotate(f"limit {lim:.0f} degC", (0, lim), fontsize=7, color="C3", va="bottom")
    return finish_heating_axes(fig, ax, f"{motion}: winding temperature to the thermal "
                               "steady state")


def finish_heating_axes(fig, ax, title: str):
    """The axes of a winding-temperature figure over repeated cycles (``hymac size``'s and
    ``hymac two-input-size``'s): labels, ``title``, grid, the legend below; returns
    ``fig``."""
    ax.set_xlabel("time [min] (repeated cycles)")
    ax.set_ylabel("winding temperature [degC]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    legend_below(fig, ax, fontsize=7)
    fit_layout(fig)
    return fig


def energy_figure(result, motion: str, arrangement: str):
    """Electrical power of both motors over a cycle and the energy per cycle."""
    s = result.motions[motion][arrangement]
    b = s.bus
    t = s.servo.load.t
    fig, (ax, ax2) = _plt().subplots(1, 2, figsize=(12, 4.2))
    ax.plot(t * 1e3, s.servo_power, "C0", label="servo drive")
    ax.plot(t * 1e3, s.constant_power, "C1", label="constant-speed motor")
    if b.shared is not None:
        ax.plot(t * 1e3, s.servo_power + s.constant_power, "k", lw=0.8,
                label="sum (shared bus)")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("electrical power drawn [W] (< 0: regenerating)")
    ax.set_title(f"{motion} {arrangement}: power of the two motors", fontsize=9)
    ax.grid(alpha=0.3)
    buses = [x for x in b.separate if x is not None]
    sep_res = float(sum(x.resistor_J for x in buses))
    sep_mains = float(sum(x.mains_J for x in buses))
    # horizontal bars: each label on one line beside its bar, its value at the bar's end
    bars = [("servo motoring", b.motoring_J[0], "C0"),
            ("servo regenerated", b.regenerated_J[0], "C0"),
            ("constant-speed motoring", b.motoring_J[1], "C1"),
            ("constant-speed regenerated", b.regenerated_J[1], "C1")]
    if b.shared is not None:
        bars += [("recirculated (shared bus)", b.recirculated_J, "C2"),
                 ("mains, separate", sep_mains, "0.5"),
                 ("mains, shared bus", b.shared.mains_J, "0.3"),
                 ("resistor, separate", sep_res, "C3"),
                 ("resistor, shared bus", b.shared.resistor_J, "C3")]
        title = (f"energy per cycle; shared-bus capacitor swing "
                 f"{float(b.shared.capacitor_swing_J):.3g} J, ripple "
                 f"{float(b.shared.voltage_ripple):.3g} V")
    else:
        # the constant-speed motor on the mains: only the servo drive has a bus
        bars += [("mains, servo drive", sep_mains, "0.5"),
                 ("resistor, servo drive", sep_res, "C3")]
        sv = b.separate[0]
        title = (f"energy per cycle; constant-speed motor on the {result.rules.supply} "
                 f"(no shared bus); servo-bus swing {float(sv.capacitor_swing_J):.3g} J")
    labels = [x[0] for x in bars]
    vals = [float(x[1]) for x in bars]
    cols = [x[2] for x in bars]
    rows = np.arange(len(vals))[::-1]                      # the first label on top
    ax2.barh(rows, vals, color=cols)
    for y, v in zip(rows, vals):
        ax2.annotate(f"{v:.3g}", (v, y), xytext=(3, 0), textcoords="offset points",
                     ha="left", va="center", fontsize=7)
    if max(vals) > 0:                                      # room for the values
        ax2.set_xlim(0.0, 1.2 * max(vals))
    ax2.set_yticks(rows, labels, fontsize=7)
    ax2.set_xlabel("energy per cycle [J]")
    ax2.set_title(title, fontsize=9)
    ax2.grid(alpha=0.3, axis="x")
    legend_below(fig, ax, fontsize=7)
    fit_layout(fig)
    return fig


def following_figure(result, motion: str):
    """Following error at the driven shaft of the chosen servos under their cascades."""
    fig, ax = _plt().subplots(figsize=(6.5, 4.0))
    gears = (DIRECT,) + tuple(result.catalogue.gearboxes)
    for k, (arr, s) in enumerate(result.motions[motion].items()):
        if s.closed_loop is None:
            continue
        r, g = s.closed_loop
        ratio = gears[_pick(s)[1]].ratio
        ax.plot(r.t * 1e3, r.following_error / ratio * 1e3, color=f"C{k}",
                label=f"{arr}: peak {r.error_peak(s.servo.load.period) / ratio * 1e3:.3g} mrad "
                      f"(2nd cycle)")
    ax.set_xlabel("time [ms] (two cycles from rest on the reference)")
    ax.set_ylabel("following error at the shaft [mrad]")
    ax.set_title(f"{motion}: chosen servos under their drive cascades (auto-tuned, "
                 f"feed-forward on)", fontsize=9)
    ax.grid(alpha=0.3)
    legend_below(fig, ax, fontsize=7)
    fit_layout(fig)
    return fig


def write_drive_sizing(result, out_dir, figures: bool = True, reproduce: str = "") -> dict:
    """Write ``summary.json``, ``combinations.csv``, (``figures``) the PNGs of the module
    docstring and ``report.html`` (:func:`drive_sizing_report`; without ``figures`` it says
    they were skipped) into ``out_dir``; returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = {"summary": write_json(out / "summary.json", result.summary())}
    cols: dict = {k: [] for k in ("motion", "arrangement", "motor", "gearbox", "passed", "cost")}
    for c in CHECKS:
        cols[f"{c}_margin"] = []
    for name, arrs in result.motions.items():
        for arr, s in arrs.items():
            c = s.servo.combinations
            for m in range(len(c.servos)):
                for g in range(len(c.gears)):
                    cols["motion"].append(name)
                    cols["arrangement"].append(arr)
                    cols["motor"].append(c.servos[m])
                    cols["gearbox"].append(c.gears[g])
                    cols["passed"].append(bool(c.passed[m, g]))
                    cols["cost"].append(float(c.cost[m, g]))
                    for k in CHECKS:
                        cols[f"{k}_margin"].append(float(c.margin[k][m, g]))
    buf = io.StringIO()
    wr = csv.writer(buf)
    wr.writerow(list(cols))
    for row in zip(*cols.values()):
        wr.writerow([repr(v) if isinstance(v, float) and np.isfinite(v) else
                     ("" if isinstance(v, float) else v) for v in row])
    written["table"] = atomic_write_text(out / "combinations.csv", buf.getvalue())
    pngs = []
    if figures:
        for name, arrs in result.motions.items():
            for arr, s in arrs.items():
                pngs.append(_save(envelope_figure(result, name, arr), out, f"envelope_{name}_{arr}"))
                if s.bus is not None and s.constant_power is not None:
                    pngs.append(_save(energy_figure(result, name, arr), out, f"energy_{name}_{arr}"))
            if any(s.closed_loop is not None for s in arrs.values()):
                pngs.append(_save(following_figure(result, name), out, f"following_{name}"))
            if any(s.servo_thermal is not None for s in arrs.values()):
                pngs.append(_save(thermal_figure(result, name), out, f"thermal_{name}"))
    written["figures"] = pngs
    from hymac.pages.render import write_report
    written["report"] = write_report(drive_sizing_report(result, pngs, reproduce,
                                                         figures_skipped=not figures), out)
    return written


#: Short headings of the margin table's columns (hymac.drives.selection.CHECKS).
_SHORT = {"peak_envelope": "peak", "rms_torque": "rms", "max_speed": "speed",
          "winding_temp": "winding temp.", "inertia_ratio": "inertia ratio",
          "gear_peak": "gear peak", "gear_nominal": "gear nominal", "bus": "bus"}


_CAPTIONS = {"envelope": "torque-speed envelopes of the chosen servo (peak and S1, motoring "
                         "and braking) with the cycle's operating points; the induction motor's "
                         "Kloss characteristic with its trajectory",
             "energy": "electrical power of the two motors over the cycle and the energies "
                       "per cycle on the drives' dc buses (a bus shared by both motors "
                       "only with the induction motor on an inverter)",
             "following": "following error of the chosen servos under their drive cascades",
             "thermal": "winding temperature over repeated cycles to the thermal steady state"}


def _caption(path: Path) -> str:
    kind, _, rest = Path(path).stem.partition("_")
    return f"{rest.replace('_', ' ')}: {_CAPTIONS.get(kind, kind)}"


def drive_sizing_report(result, pngs=(), reproduce: str = "", figures_skipped: bool = False):
    """The :class:`hymac.pages.Report` of a drive sizing: per motion and arrangement the
    servo and gearbox chosen (or the closest, when none passes) with every check's margin,
    the constant-speed induction motor and flywheel, the energy on the dc bus, the figures
    (``figures_skipped``: written without them, ``--no-figures``, saying so)."""
    from hymac.pages import (Column, DataFile, Figure, Finding, Paragraph, Report, Section,
                             Table, Verdict, skipped_figures_note)

    summ = result.summary()
    rows, crows, missing, found, conf_rows, unconfirmed = [], [], [], [], [], []
    margin_rows = []
    mrows, machine_failed = [], []
    for name, m in summ["motions"].items():
        for arr, d in m["arrangements"].items():
            sv = d["servo"]
            key = "chosen" if "chosen" in sv else "closest (none passes)"
            c = sv[key]
            (found if key == "chosen" else missing).append(f"{name} {arr}")
            label = key
            if key == "chosen" and sv.get("confirmation", {}).get("status") == "not confirmed":
                label = "chosen, not confirmed"
            rows.append([name, arr, label, c["motor"], c["gearbox"],
                         f"{sv['passing']} of {sv['combinations']}",
                         c["binding_check"].replace("_", " "),
                         sv.get("closed_loop", {}).get("following_error_shaft_rad")])
            margin_rows.append([name, arr] + [c["margins"][k] for k in CHECKS])
            conf = sv.get("confirmation")
            if conf:
                criteria = conf["criteria"]
                r = conf["ranked_first"]
                why = next((a["result"] for a in conf["attempts"] if a["motor"] == r["motor"]),
                           "confirmed")
                conf_rows.append([name, arr, conf["status"], f"{r['motor']} + {r['gearbox']}",
                                  why, (f"{c['motor']} + {c['gearbox']}"
                                        if conf["status"] == "confirmed" else "none"),
                                  sv.get("closed_loop", {}).get("following_error_shaft_rad")])
                if conf["status"] != "confirmed":
                    unconfirmed.append(f"{name} {arr}")
            mc = d.get("machine_closed_loop")
            if mc and "not_run" not in mc:
                verdict_text = mc.get("verdict", "not judged")
                mrows.append([name, arr, f"{mc['servo']} + {mc['gearbox']}",
                              mc["constant"] or "none (programmable)",
                              mc["following_error_rad"]["max"],
                              mc["current_limited_share"] * 100,
                              mc["voltage_limited_share"] * 100, verdict_text])
                if verdict_text.startswith("not confirmed"):
                    machine_failed.append(f"{name} {arr}")
            elif mc:
                mrows.append([name, arr, "", "", None, None, None, mc["not_run"]])
            k = d.get("constant_speed_motor")
            if k:
                ck = "chosen" if "chosen" in k else "closest (none passes)"
                if ck in k:
                    crows.append((name, arr, ck, k[ck]["motor"], k[ck]["flywheel_kg_m2"],
                                  k[ck]["belt_ratio"], k["speed_rad_s"], k["passing"],
                                  k["combinations"]))
    # two tables, so that each fits 800-1600 px without scrolling: the choice, then the
    # margins of every check (the same rows; combinations.csv has every combination's)
    sections = [Section("Servo and gearbox", (
        Table(["motion", "arrangement", "", "servo", "gearbox", "passing",
               "binding check", Column("following error at the shaft", "rad")], rows),
        Table(["motion", "arrangement"] + [Column(_SHORT.get(k, k.replace("_", " ")), "-")
                                           for k in CHECKS], margin_rows,
              title="Margin of each check of the servo set above",
              note="A margin is the relative headroom available / required - 1 "
                   "(hymac.drives.selection): peak = peak torque within the peak envelope "
                   "at its speed; rms = RMS torque within the derated continuous torque; "
                   "gear = the gearbox's peak and nominal output torque; bus = the "
                   "regenerated energy the drive's bus absorbs."),))]
    if conf_rows:
        sections.append(Section("Closed-loop confirmation", (Table(
            ["motion", "arrangement", "status", "ranked first", "its closed loop",
             "confirmed (the choice)", Column("following error at the shaft", "rad")],
            conf_rows, note="The passing sets are simulated cheapest first under their "
            "drive's auto-tuned cascade (hymac.studies.drive_sizing.confirm_servo); a set "
            "whose entry gives no winding R and L cannot be simulated and gives way to the "
            "next. Criteria: " + criteria + "."),)))
    if mrows:
        sections.append(Section("The chosen sets in the whole machine", (Table(
            ["motion", "arrangement", "servo + gearbox", "constant-speed motor",
             Column("following error at the servo shaft", "rad"),
             Column("at the current limit", "%"), Column("at the voltage limit", "%"),
             "verdict"], mrows,
            note="The chosen sets run together in the closed-loop model of the whole machine "
                 "(hymac.studies.machine_check; gearbox lossless, its inertia added), judged "
                 "by the confirmation's rules; the last simulated period."),)))
    if crows:
        sections.append(Section("Constant-speed induction motor", (Table(
            ("motion", "arrangement", "", "motor", Column("flywheel", "kg m²"),
             Column("belt ratio", "-"), Column("speed", "rad/s"), "passing", "combinations"),
            crows),)))
    figs = [Figure(Path(p), _caption(p), alt="Chart: " + _caption(p)) for p in pngs]
    if figs:
        sections.append(Section("Figures", tuple(figs)))
    notes = []
    if unconfirmed:
        notes.append(Finding("no servo set is confirmed in the closed loop for: "
                             + ", ".join(unconfirmed) + " (the best-ranked passing set is "
                             "shown, unconfirmed)", "warning"))
    if machine_failed:
        notes.append(Finding("confirmed on its own shaft but not in the whole machine (at its "
                             "limits there): " + ", ".join(machine_failed), "warning"))
    if "catalogue_note" in summ:            # the statement stderr and summary.json make
        notes.append(Finding(summ["catalogue_note"], "note"))
    if figures_skipped:
        notes.append(skipped_figures_note())
    verdict = Verdict(
        ("A servo and gearbox pass every check for every motion and arrangement"
         if not missing else f"No servo and gearbox pass every check for: {', '.join(missing)} "
                             "(the closest is shown)")
        + (f"; none is confirmed in the closed loop for: {', '.join(unconfirmed)}."
           if unconfirmed else "; each chosen set is confirmed in the closed loop on its own shaft."
           if conf_rows else ".")
        + (f" In the whole machine not confirmed: {', '.join(machine_failed)}."
           if machine_failed else ""),
        "pass" if not missing and not unconfirmed and not machine_failed
        else "fail" if not found else "warn")
    return Report("size", result.rig.name, reproduce=reproduce, config=result.rig.source,
                  verdict=verdict, findings=notes,
                  sections=[Section("Catalogue", (Paragraph(
                      f"{summ['catalogue']} ({summ['catalogue_kind']}); servo combinations "
                      f"ranked by {summ['cost']}."),)), _duty_section(result, summ)]
                  + sections,
                  data=[DataFile("summary.json", "the chosen drives, margins, energies"),
                        DataFile("combinations.csv", "every servo x gearbox combination "
                                                     "with each check's margin")])


def _duty_section(result, summ):
    """The IEC 60034-1 duty the drives are sized for and, for S3, each chosen motor's
    peak winding temperature in the periodic S3 state."""
    from hymac.pages import Column, Paragraph, Section, Table
    from hymac.studies.drive_sizing import duty_text

    r = result.rules
    text = (f"{duty_text(r.duty_factor, r.duty_period)} (IEC 60034-1, --duty). The checks "
            "use the S1 steady winding temperature (conservative)")
    if r.duty_factor >= 1.0:
        return Section("Duty", (Paragraph(text + "."),))
    rows = [[name, arr, d["duty_type"].get("servo_peak_winding_degC"),
             d["duty_type"].get("constant_peak_winding_degC")]
            for name, m in summ["motions"].items() for arr, d in m["arrangements"].items()]
    return Section("Duty", (Paragraph(text + "; the S3 peak in its periodic state is stated "
                                      "beside it (hymac.drives.thermal.s3_peak_rise)."),
                            Table(["motion", "arrangement",
                                   Column("servo peak winding", "°C"),
                                   Column("constant-speed peak winding", "°C")], rows)))
