"""The report of ``hymac two-input-size`` (:mod:`hymac.studies.two_input_drive_sizing`):
``report.html`` in the project's one report template (:mod:`hymac.pages`) and its figures
(matplotlib, Agg, only here, imported when a figure is drawn):

* ``torque_speed_<motion>.png``: the chosen servo's peak and continuous (S1) torque-speed
  envelopes at its bus voltage over the speed range the cycle uses, with the cycle's
  operating points as the ac run simulated them (motor speed ``n2 q2'``, torque
  ``k_T i_q``) and as the inverse analysis required them (the static checks' points), the
  RMS torque at the mean speed against the S1 torque there, and the peak point; beside it
  the induction motor's steady Kloss characteristic with its simulated trajectory;
* ``heating_<motion>.png``: both motors' winding temperatures over repeated cycles of the
  ac run's losses to the thermal steady state (the confirmation's verdict), the static
  estimate of the selection beside each, against each motor's permitted temperature.

The page: the requirement of each motion (servo shaft and constant-speed crank), the
candidates walked (each set's static verdict, its simulated figures and the limit that
binds), the chosen set, the figures.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from hymac.pages.figures import fit_layout, legend_below
from hymac.studies.drive_sizing_report import finish_heating_axes

__all__ = ["write_two_input_sizing_report", "two_input_sizing_report", "torque_speed_figure",
           "heating_figure"]

RPM = 30.0 / np.pi


def _plt():
    """pyplot on Agg, imported when a figure is drawn (``--no-figures`` imports none)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out_dir: Path, stem: str) -> Path:
    path = Path(out_dir) / f"{stem}.png"
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    _plt().close(fig)
    os.replace(tmp, path)
    return path


def _time_mean(y, t) -> float:
    """Time mean of samples ``y`` at times ``t`` (trapezoids: the ac run's samples may be
    unevenly spaced by a current-loop sample)."""
    t = np.asarray(t, float)
    return float(np.trapezoid(y, t) / (t[-1] - t[0]))


def cycle_point(speed, torque, t=None) -> tuple:
    """(mean |speed|, RMS torque) of a cycle [rad/s, N m]: the point a sizing guide sets
    against the S1 curve (the RMS torque below the continuous torque at the mean speed).
    ``t`` the sample times (None: evenly spaced)."""
    speed, torque = np.abs(np.asarray(speed, float)), np.asarray(torque, float)
    if t is None:
        return float(np.mean(speed)), float(np.sqrt(np.mean(torque ** 2)))
    return _time_mean(speed, t), float(np.sqrt(_time_mean(torque ** 2, t)))


def _beside(w, lo, hi, dy) -> dict:
    """Annotation placement beside a point at speed ``w`` in the view [lo, hi]: towards
    the middle of the axes (its text stays inside them)."""
    right = w > 0.5 * (lo + hi)
    return {"xytext": (-8 if right else 8, dy), "textcoords": "offset points",
            "ha": "right" if right else "left"}


def _servo_entry(result, motion):
    s = result.sizings[motion]
    pick = s.servo.chosen or tuple(int(x) for x in s.servo.combinations.closest())
    return s, result.catalogue.servos[int(pick[0])]


def torque_speed_figure(result, motion: str):
    """The chosen servo's torque-speed envelopes with the cycle's operating points and,
    beside it, the induction motor's characteristic with its trajectory (module
    docstring)."""
    from hymac.drives.gearbox import DIRECT
    from hymac.studies.drive_sizing import servo_operation

    s, entry = _servo_entry(result, motion)
    motor = entry.motor
    sim = result.walks[motion].get("sim")
    wm_req, tm_req, _ = servo_operation(s.servo.load, entry, DIRECT)
    k = s.constant
    ncols = 2 if k is not None and k.chosen is not None else 1
    fig, axes = _plt().subplots(1, ncols, figsize=(6.4 * ncols, 5.2), squeeze=False)
    ax = axes[0, 0]
    if sim is not None:
        n2 = float(sim.reductions[1])
        wm, tm, t = n2 * np.asarray(sim.w2), np.asarray(sim.servo_torque), sim.t
        label = "cycle, ac run (last cycle)"
    else:
        wm, tm, t = wm_req, tm_req, None
        label = "cycle, required"
    top = float(max(np.max(np.abs(wm)), np.max(np.abs(wm_req))))
    # the speed range the cycle uses (both signs when it reverses), with room for the
    # envelopes' bend when the cycle comes near it
    hi = min(motor.max_speed, 1.4 * top)
    lo = -hi if float(min(np.min(wm), np.min(wm_req))) < -0.02 * top else -0.05 * hi
    w = np.linspace(lo, hi, 801)
    for sign in (1.0, -1.0):                # torque sign: above and below the axis
        ax.plot(w * RPM, sign * motor.peak_envelope(w, sign), "C3", lw=1.6,
                label="peak (voltage-limited)" if sign > 0 else None)
        ax.plot(w * RPM, sign * motor.continuous_envelope(w, sign), "C0", ls="--", lw=1.6,
                label="continuous S1" if sign > 0 else None)
    ax.plot(wm_req * RPM, tm_req, color="0.55", lw=1.0, label="required (inverse analysis)")
    ax.plot(wm * RPM, tm, "k.", ms=2.2, label=label)
    w_avg, t_rms = cycle_point(wm, tm, t)
    s1 = float(motor.continuous_envelope(np.array([w_avg]), 1.0)[0])
    ax.plot([w_avg * RPM], [t_rms], "D", color="C2", ms=8, mec="k",
            label="RMS torque at the mean |speed|")
    ax.annotate(f"RMS {t_rms:.3g} N m at {w_avg * RPM:.0f} rpm:\n{t_rms / s1 * 100:.0f} % of "
                f"S1 ({s1:.3g} N m)", (w_avg * RPM, t_rms), **_beside(w_avg, lo, hi, 6),
                fontsize=7, color="C2",
                bbox={"boxstyle": "round", "fc": "white", "ec": "C2", "alpha": 0.85})
    kp = int(np.argmax(np.abs(tm)))
    sign = 1.0 if tm[kp] >= 0 else -1.0
    pk_avail = float(motor.peak_envelope(np.array([wm[kp]]), sign)[0])
    ax.plot([wm[kp] * RPM], [tm[kp]], "^" if sign > 0 else "v", color="C1", ms=9, mec="k",
            label="peak torque of the cycle")
    ax.annotate(f"peak {abs(tm[kp]):.3g} N m at {wm[kp] * RPM:.0f} rpm:\n"
                f"{abs(tm[kp]) / pk_avail * 100:.0f} % of the peak there ({pk_avail:.3g} N m)",
                (wm[kp] * RPM, tm[kp]), **_beside(wm[kp], lo, hi, -24 if sign < 0 else 6),
                fontsize=7, color="C1",
                bbox={"boxstyle": "round", "fc": "white", "ec": "C1", "alpha": 0.85})
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlim(lo * RPM, hi * RPM)
    ax.set_ylim(-1.1 * motor.peak_torque, 1.1 * motor.peak_torque)
    ax.set_xlabel("motor speed [rpm]")
    ax.set_ylabel("motor torque [N m]")
    chosen = ("chosen, confirmed" if s.servo.confirmed else
              "chosen, not confirmed" if s.servo.chosen else "closest, none passes")
    ax.set_title(f"{motion}: servo {entry.name} ({chosen})\non the machine's reduction "
                 f"{result.machine.servo_drive.reduction:g}; "
                 f"bus {motor.bus_voltage:.0f} V", fontsize=9)
    ax.grid(alpha=0.3)
    if ncols == 2:
        i, f = k.chosen
        ind = result.catalogue.inductions[int(i)]
        im = ind.motor
        ax2 = axes[0, 1]
        if sim is not None:
            w_i, t_i = float(sim.reductions[0]) * np.asarray(sim.w1), np.asarray(sim.motor_torque)
            lab = "its cycle, ac run"
        else:
            r = k.responses[int(i)]
            w_i, t_i = r.speed[f], r.torque[f]
            lab = "its cycle (slip model)"
        wk = np.linspace(im.synchronous_speed * (1 - 1.3 * im.breakdown_slip),
                         im.synchronous_speed * 1.02, 600)
        ax2.plot(wk * RPM, im.torque(wk), "C3", lw=1.5, label="Kloss (steady)")
        ax2.axhline(im.breakdown_torque, color="C3", ls=":", lw=1, label="breakdown T_k")
        ax2.axhline(im.rated_torque, color="C0", ls="--", lw=1, label="rated T_N")
        ax2.plot(w_i * RPM, t_i, "k-", lw=0.9, label=lab)
        span = max(float(np.ptp(w_i)), im.rated_slip * im.synchronous_speed)
        ax2.set_xlim((min(float(w_i.min()), im.rated_speed) - 0.6 * span) * RPM,
                     max(im.synchronous_speed * 1.005, float(w_i.max()) + 0.1 * span) * RPM)
        # (a net-generating crank runs the motor above its synchronous speed)
        ax2.set_ylim(min(0.0, 1.15 * float(t_i.min())), 1.1 * im.breakdown_torque)
        ax2.set_xlabel("motor speed [rpm]")
        ax2.set_ylabel("electromagnetic torque [N m]")
        fl, how = ((sim.speed_fluctuation, "ac run") if sim is not None else
                   (k.figures["fluctuation"][i, f], "static estimate"))
        ax2.set_title(f"constant speed: {ind.name}, flywheel {k.flywheels[f]:g} kg m^2 on "
                      "the motor,\n"
                      f"belt {k.belt_ratio[i]:.4g}, speed fluctuation ({how}) "
                      f"{fl * 100:.4g} %", fontsize=9)
        ax2.grid(alpha=0.3)
    legend_below(fig, list(axes.flat), fontsize=7, rows_by_axes=True)
    fit_layout(fig)
    return fig


def heating_figure(result, motion: str):
    """Both motors' winding temperature over repeated cycles: the ac run's losses (the
    confirmation) and the selection's static estimate, against the permitted temperature."""
    s = result.sizings[motion]
    sim = result.walks[motion].get("sim")
    fig, ax = _plt().subplots(figsize=(7.0, 4.4))
    sides = (("servo", s.servo_thermal, "C0"), ("constant", s.constant_thermal, "C1"))
    for side, static, colour in sides:
        h = sim.heating.get(side) if sim is not None else None
        if h is not None and not isinstance(h, str):
            hh = h.history
            ax.plot(hh.time / 60.0, hh.winding, color=colour, lw=1.6,
                    label=f"{side} {h.motor}: ac run, steady {hh.steady_winding:.0f} degC")
            limit = hh.limit
        else:
            limit = None
        if static is not None:
            ax.plot(static.time / 60.0, static.winding, color=colour, ls="--", lw=1.0,
                    label=f"{side}: static estimate, steady {static.steady_winding:.0f} degC")
            limit = static.limit if limit is None else limit
        if limit is not None:
            ax.axhline(limit, color=colour, ls=":", lw=1.0)
            ax.annotate(f"{side} limit {limit:.0f} degC", (0, limit), xytext=(2, 2),
                        textcoords="offset points", fontsize=7, color=colour)
    return finish_heating_axes(fig, ax, f"{motion}: winding temperatures to the thermal "
                               "steady state")


_CAPTIONS = {"torque_speed": "the chosen servo's torque-speed envelopes with the cycle's "
                             "operating points, its RMS and peak points; the induction motor's "
                             "characteristic with its trajectory",
             "heating": "winding temperatures over repeated cycles of the ac run's losses "
                        "(solid) and the selection's static estimate (dashed)"}


def _caption(path: Path) -> str:
    stem = Path(path).stem
    kind = next(k for k in _CAPTIONS if stem.startswith(k + "_"))
    return f"{stem[len(kind) + 1:]}: {_CAPTIONS[kind]}"


def _requirement(result, motion, d):
    """The requirement section's table rows of one motion."""
    from hymac.analysis.two_input import peak
    s = result.sizings[motion]
    load = s.servo.load
    a = result.analyses[motion]
    # the load is the analysis' servo requirement (no rotor in it: servo_load with 0), so
    # its peaks and RMS are the analysis' -- the motion's (hymac two-input's table)
    req = a.hybrid["servo"]
    rows = [[motion, "servo shaft (motor side of n2)", peak(req, "torque"),
             float(req.torque_rms), peak(req, "speed") * RPM, peak(req, "acceleration"),
             load.load_inertia]]
    k = s.constant
    if k is not None:
        # tau_1 = n1 x the constant-speed motor's torque (its crank turns at constant speed)
        cs = a.hybrid["constant_speed_motor"]
        n1 = result.machine.constant_speed_drive.reduction
        rows.append([motion, "constant-speed crank (before the belt)",
                     n1 * peak(cs, "torque"), n1 * float(cs.torque_rms),
                     k.speed * RPM, None, None])
    return rows


def _steady(thermal: dict, side: str):
    """A side's steady winding temperature in the summary's ``thermal`` (None: none)."""
    h = thermal.get(side)
    return h.get("winding_steady_degC") if isinstance(h, dict) else None


def _tried(result, motion) -> int:
    """How many constant-speed picks failed in the motion's ac walk."""
    return len(result.walks[motion].get("constant_tried", ()))


def _walk_rows(result, motion):
    s = result.sizings[motion]
    combos = s.servo.combinations
    rows = []
    for a in s.servo.attempts:
        m, g = (int(x) for x in combos.order[a["rank"] - 1])
        b = combos.binding(m, g)
        static = (f"pass; binding {b.replace('_', ' ')} {combos.margin[b][m, g]:.3g} "
                  f"(rule {combos.required.get(b, 0.0):.3g})")
        lim = a.get("binding_limit")
        use = a.get("binding_use")
        rows.append([a["rank"], a["motor"], a.get("constant", ""), static,
                     a.get("servo_winding_degC"), a.get("constant_winding_degC"),
                     None if a.get("current_limited_share") is None
                     else a["current_limited_share"] * 100,
                     None if a.get("voltage_limited_share") is None
                     else a["voltage_limited_share"] * 100,
                     a.get("following_error_shaft_rad"),
                     None if a.get("constant_speed_fluctuation") is None
                     else a["constant_speed_fluctuation"] * 100, a.get("cycles"),
                     (f"{lim} ({use * 100:.0f} %)" if use is not None else
                      f"{lim} (runs away)" if lim.endswith("winding") else
                      f"{lim} (over a rule of 0)") if lim else
                     "set-up refused" if "simulation failed" in a["result"] else "",
                     a["result"]])
    return rows


def two_input_sizing_report(result, summary: dict, pngs=(), reproduce: str = "",
                            figures_skipped: bool = False, data=()):
    """The :class:`hymac.pages.Report` of a two-input drive sizing (module docstring);
    ``summary`` its ``summary.json`` content, ``data`` the data files written
    (:class:`hymac.pages.DataFile`)."""
    from hymac.pages import (Column, Figure, Finding, Paragraph, Report, Section, Table,
                             Verdict, skipped_figures_note)
    from hymac.studies.two_input_drive_sizing import CRITERIA, MODEL, constant_shaft_text

    r = result.rules
    req_rows, walk_sections, chosen_rows, notes, missing = [], [], [], [], []
    for name, m in summary["motions"].items():
        d = m["arrangements"]["hybrid"]
        req_rows += _requirement(result, name, d)
        sv, k = d["servo"], d.get("constant_speed_motor", {})
        key = "chosen" if "chosen" in sv else "closest (none passes)"
        c = sv[key]
        kk = "chosen" if "chosen" in k else "closest (none passes)"
        if k.get(kk, False) is None:
            kk = None                      # every pick tried failed in the ac run
        mc = d.get("machine_closed_loop", {})
        sim = m.get("simulation", {})
        th = sim.get("thermal", {})
        confirmed = result.confirmed(name)
        if not confirmed:
            missing.append(name)
        chosen_rows.append([
            name, "confirmed" if confirmed else "NOT confirmed", c["motor"],
            f"{sv['passing']} of {sv['combinations']}",
            f"{k[kk]['motor']}, "
            + constant_shaft_text(k[kk], k.get("machine_shaft")).replace("kg m^2", "kg m²")
            + (" (the last tried)" if not confirmed and _tried(result, name) else "")
            if kk in k else "none chosen (every pick tried failed in the ac run)"
            if kk is None else "none",
            k[kk]["belt_ratio"] if kk in k else None,
            _steady(th, "servo"), _steady(th, "constant"),
            mc.get("following_error_rad", {}).get("max"),
            sim["output_error_m"]["max"] * 1e3 if sim else None,
            sim["constant_speed_fluctuation"] * 100 if sim else None,
            k[kk]["figures"]["fluctuation"] * 100 if kk in k else None,
            mc.get("cycles")])
        rows = _walk_rows(result, name)
        walk = result.walks[name]
        content = [Table(
            ["#", "servo", "constant-speed pick", "static checks",
             Column("servo winding", "°C"), Column("constant winding", "°C"),
             Column("at current limit", "%"), Column("at voltage limit", "%"),
             Column("following error", "rad"), Column("speed fluctuation (ac run)", "%"),
             Column("cycles run", "-"), "binding limit (use)", "verdict"], rows,
            title=f"{len(rows)} candidate{'s' if len(rows) != 1 else ''} walked, "
                  f"{walk.get('runs', 0)} ac run{'s' if walk.get('runs', 0) != 1 else ''}",
            note="# = rank among the passing servo sets, cheapest first. The static checks "
                 "are the selection's (hymac.drives.selection; a margin is available / "
                 "required - 1). Use = the run's figure over its rule: a winding's steady "
                 "rise over its permitted rise, a limited share over max_limited_share "
                 f"({r.max_limited_share * 100:g} %), the speed fluctuation over "
                 f"{r.max_speed_fluctuation * 100:g} %"
                 + (f", the following error over {r.max_following_error:g} rad"
                    if r.max_following_error is not None else
                    " (the following error is reported, not judged: no --max-following-error)")
                 + "; above 100 % the set fails. The runs' figures (windings, limited "
                 "shares, the following error, the speed fluctuation) are the ac run's "
                 "last cycle at its recorded steps (sampled), not a motion's extremes.")]
        tried = walk.get("constant_tried", ())
        if tried:
            content.append(Finding(
                f"{len(tried)} constant-speed pick{'s' if len(tried) != 1 else ''} failed in "
                f"the ac run ({'; '.join(t['constant'] for t in tried)}), each on the "
                "constant-speed side (the verdicts above): the next induction motor x "
                "flywheel was taken each time", "note"))
        if "not_run" in mc:
            content.append(Finding(f"{name}: not confirmed: {mc['not_run']}", "warning"))
        walk_sections.append(Section(name, tuple(content)))
        for w in sim.get("warnings", ()):
            notes.append(Finding(f"{name} (ac run of the chosen set): {w}", "note"))
    sections = [
        Section("Requirement", (Table(
            ["motion", "shaft", Column("peak torque", "N m"), Column("RMS torque", "N m"),
             Column("speed (servo: peak; crank: design)", "rpm"),
             Column("peak acceleration", "rad/s^2"),
             Column("load inertia (max)", "kg m²")], req_rows,
            note="From the two-input analysis (hymac.analysis.two_input; peaks and RMS "
                 "the motion's, as hymac two-input prints them, sampled where it says so): "
                 "the servo's torque "
                 "T_2 on the motor side of the machine's reduction n2 (the catalogue rotor "
                 "not in it; each motor adds its own), its load inertia J_sv + m22 / n2² "
                 "(largest over the cycle); the constant-speed crank's torque tau_1 at the "
                 "design speed. Rules: peak-"
                 f"torque margin {r.selection.torque_margin:g}, RMS margin "
                 f"{r.selection.rms_margin:g}, speed margin {r.selection.speed_margin:g}, "
                 f"inertia ratio <= {r.selection.max_inertia_ratio:g}; the induction motor on "
                 f"the {r.supply}, flywheels tried "
                 f"{', '.join(f'{x:g}' for x in r.flywheels)} kg m²."),)),
        Section("Chosen set", (Table(
            ["motion", "verdict", "servo", "passing statically", "induction motor",
             Column("belt ratio", "-"), Column("servo winding", "°C"),
             Column("constant winding", "°C"), Column("following error", "rad"),
             Column("output error", "mm"), Column("speed fluctuation (ac run)", "%"),
             Column("speed fluctuation (static estimate)", "%"),
             Column("cycles run", "-")], chosen_rows,
            note="The figures of the confirming ac run (" + MODEL + "), its last cycle, "
                 "settled by the simulation's test (hymac two-input --simulate's: the last "
                 "crank turn against the turns before, at every current-loop sample, its drift "
                 "bounded; the run starts at 3 cycles at least and is made again with twice "
                 "the cycles until it is, up to 16), "
                 "its windings in the thermal steady state of repeated cycles of it. The "
                 "static estimate of the speed fluctuation is the selection's (the induction "
                 "motor's slip model with the crank's torque), beside the run's."),)),
        Section("Candidates walked", tuple(walk_sections) + (Paragraph(
            "Each passing servo set is simulated, cheapest first, in the machine's ac model "
            "with the cheapest passing induction motor x flywheel; a failure on the "
            "constant-speed side takes the next induction motor x flywheel with the same "
            "servo set. Criteria: " + CRITERIA + ".", small=True),)),
    ]
    figs = [Figure(Path(p), _caption(p), alt="Chart: " + _caption(p)) for p in pngs]
    if figs:
        sections.append(Section("Figures", tuple(figs)))
    if "catalogue_note" in summary:         # the statement stdout and summary.json make
        notes.insert(0, Finding(summary["catalogue_note"], "note"))
    if figures_skipped:
        notes.append(skipped_figures_note())
    verdict = Verdict(
        "Every motion's servo and induction motor are confirmed in the ac simulation"
        if not missing else f"Not confirmed in the ac simulation: {', '.join(missing)}",
        "pass" if not missing else "fail" if len(missing) == len(summary["motions"]) else "warn")
    return Report("two-input-size", result.machine.name, reproduce=reproduce,
                  config=getattr(result.machine, "source", None), verdict=verdict,
                  findings=notes, sections=[Section("Catalogue", (Paragraph(
                      f"{summary['catalogue']} ({summary['catalogue_kind']}); servo sets "
                      f"ranked by {summary['cost']}."),))] + sections, data=list(data))


def write_two_input_sizing_report(result, summary: dict, out_dir, figures: bool = True,
                                  reproduce: str = "", data=()) -> dict:
    """Draw the figures (``figures``) and write ``report.html`` into ``out_dir``; returns
    ``{"figures": [paths], "report": path}``."""
    from hymac.pages.render import write_report

    out = Path(out_dir)
    pngs = []
    if figures:
        for name in result.sizings:
            pngs.append(_save(torque_speed_figure(result, name), out, f"torque_speed_{name}"))
            s = result.sizings[name]
            if result.walks[name].get("sim") is not None or s.servo_thermal is not None:
                pngs.append(_save(heating_figure(result, name), out, f"heating_{name}"))
    report = two_input_sizing_report(result, summary, pngs, reproduce,
                                     figures_skipped=not figures, data=data)
    return {"figures": pngs, "report": write_report(report, out)}
