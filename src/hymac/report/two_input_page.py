"""The report of ``hymac two-input`` as a :class:`hymac.pages.Report`: per motion the
servo of the hybrid (constant-speed motor on one crank, servo on the other) against two
servos, with the ratios, the verdict, the singularity warnings, the closed-loop simulation
when run, and every figure — rendered by :func:`hymac.pages.render.write_report`."""

from __future__ import annotations

from pathlib import Path

from hymac.analysis.two_input_obtained import comparison_obtained, obtained_note
from hymac.pages import (Column, DataFile, Figure, Finding, Report, Section, Table, Verdict,
                         skipped_figures_note)
from hymac.pages.render import write_report
from hymac.analysis.two_input import RATIO_DEFINITION
from hymac.results.figures import drive_figures
from hymac.simulation.two_input_settling import DRIFT_TURNS
from hymac.simulation.two_input_output import integration_summary, sampling_text, \
    simulation_files

__all__ = ["two_input_report", "write_two_input_report", "FIGURE_CAPTIONS", "simulation_content"]

#: (per-servo key, total key or None where the figure does not add, label, unit)
_KEYS = (("peak_power_W", "installed_peak_power_W", "servo peak power (total: installed)", "W"),
         ("peak_torque_Nm", None, "peak servo torque", "N m"),
         ("rms_torque_Nm", None, "RMS servo torque", "N m"),
         ("peak_speed_rad_s", None, "peak servo speed", "rad/s"),
         ("energy_motoring_J", "energy_motoring_J", "servo energy motoring", "J"),
         ("energy_regenerating_J", "energy_regenerating_J", "servo energy regenerated", "J"))

#: Figure file suffix -> what it shows.
FIGURE_CAPTIONS = {"positions": "the mechanism at positions through the cycle",
                   "path": "the output point's path",
                   "inputs": "the two input cranks' motions",
                   "torques": "torques and powers: hybrid against two servos",
                   "simulation": "closed-loop simulation, last crank turn",
                   "temperatures": "ac drives: the motors' winding and housing temperatures "
                                   "over repeated cycles",
                   "power-flows": "ac drives: electrical powers and dc-bus flows, last cycle"}


def _obtained(by: dict) -> str:
    """``"exact"``, ``"bounded"``, ``"sampled"`` or two of them by arrangement
    (:func:`comparison_obtained`)."""
    h, s = by["hybrid"], by["two_servo"]
    return h if h == s else f"hybrid {h}, two servos {s}"


def _caption(path: Path) -> str:
    stem = Path(path).stem
    for key in sorted(FIGURE_CAPTIONS, key=len, reverse=True):   # "power-flows" has a "-"
        if stem.endswith("-" + key):
            return f"{stem[:-len(key) - 1]}: {FIGURE_CAPTIONS[key]}"
    motion, _, key = stem.rpartition("-")
    return f"{motion}: {key}"


_MODELS = {"ideal": "torque sources: the constant-speed motor a drooping torque-speed line, the "
                   "servo an ideal torque source (feed-forward + PD)",
           "dc": "the thesis' dc motors with their armatures: a dc shunt motor at constant "
                 "armature voltage on crank 1, the dc servo with its amplifier's voltage law "
                 "on crank 2 (currents as states)",
           "ac": "today's drives: an induction motor (slip model) on crank 1, a PMSM with its "
                 "drive's discrete cascade (current PI, velocity PI, position P with "
                 "feed-forward, encoder counts) on crank 2 (dq currents as states)"}


def _integration_rows(s) -> list:
    """The rows saying how ``s`` was integrated (:func:`integration_summary`'s figures)."""
    g = integration_summary(s)
    if g["integrator"] == "rk4":
        rows = [("integrator", "-", "RK4 (classical Runge-Kutta, fixed step)"),
                ("RK4 steps per cycle", "-", g["steps_per_cycle"])]
    else:
        rows = [("integrator", "-", f"{g['integrator']} (adaptive step)")]
        if "tolerance" in g:
            rows.append(("tolerance (rtol = atol)", "-", f"{g['tolerance']:g}"))
    if "evaluations" in g:
        rows.append(("right-hand side evaluations", "-", g["evaluations"]))
    return rows


def simulation_content(s) -> list:
    """The report's blocks of one closed-loop run ``s`` (a
    :class:`~hymac.simulation.two_input.SimulationResult`): which model ran, the last
    cycle's figures and, for the dc and ac models, its energy balance (the ac model: with
    its motors' heating and dc buses)."""
    n1, n2 = s.reductions
    w2, w1 = n2 * s.w2, n1 * s.w1
    p2 = s.servo_torque * w2
    pk = getattr(s, "peaks", None)

    def peak(r, y):
        """``max |y|``: the last turn's at every step (``r`` a Range of ``pk``), else the
        samples'."""
        return max(abs(r.min.value), abs(r.max.value)) if pk is not None else \
            float(abs(y).max())

    def most(r, y, sign):
        """The largest ``sign y`` (floored at 0), as :func:`peak`."""
        v = (r.max.value if sign > 0 else -r.min.value) if pk is not None else \
            float((sign * y).max())
        return float(max(v, 0.0))
    ig = getattr(s, "integrals", None)
    fe_too = ", the following error" if getattr(ig, "following_error", None) else ""
    got = (sampling_text(s) if pk is None else
           f"peaks and the output error: {pk.sampling}; RMS, mean power{fe_too} and the "
           "electrical rows: " + (f"{ig.obtained} ({ig.servo.rule})" if ig is not None else
                                  sampling_text(s)))
    rows = [("model", "-", _MODELS.get(s.model, s.model)),
            ("cycles simulated (last shown)", "-", s.cycles),
            *_integration_rows(s),
            ("peaks and RMS obtained", "-", got),
            ("constant-speed crank speed fluctuation", "%", 100 * s.speed_fluctuation),
            ("output error, max", "mm", s.tracking_error * 1e3)]
    fe = getattr(ig, "following_error", None)
    if fe is not None:          # the turn's, summary.json's following_error_rad
        rows.append(("servo following error, max", "mrad (crank)", fe["max"] * 1e3))
    elif s.q2_command is not None:
        rows.append(("servo following error, max", "mrad (crank)",
                     float(abs(s.q2_command - s.q2).max()) * 1e3))
    r = (lambda name: getattr(pk, name)) if pk is not None else (lambda name: None)
    # the RMS and mean power: the turn's integrals (summary.json's), else the samples'
    # trapezoid of drive_figures over the design period
    rms2 = ig.servo.torque_rms if ig is not None else \
        drive_figures(s.t, s.servo_torque, w2, periodic=True, period=s.period).torque_rms
    mean1 = ig.mean_power("motor") if ig is not None else \
        drive_figures(s.t, s.motor_torque, w1, periodic=True, period=s.period).mean_power
    rows += [("servo peak torque", "N m", s.servo_peak_torque),
             ("servo RMS torque", "N m", rms2),
             ("servo peak speed", "rad/s", peak(r("servo_speed"), w2)),
             ("servo peak power, motoring", "W", most(r("servo_power"), p2, 1.0)),
             ("servo peak power, regenerating", "W", most(r("servo_power"), p2, -1.0)),
             ("constant-speed motor peak torque", "N m",
              peak(r("motor_torque"), s.motor_torque)),
             ("constant-speed motor mean power", "W", mean1)]
    cur = (ig.currents if ig is not None else {}) or {}

    def top(side, y):
        """``max |i|`` of a motor's current: the turn's (``cur``), else the samples'."""
        c = cur.get(side)
        return max(abs(c["min"]), abs(c["max"])) if c is not None else float(abs(y).max())
    if s.model == "ac":
        e, d = s.electrical, s.drives or {}
        sv, cs = d.get("servo", {}), d.get("constant_speed_motor", {})
        vdq = (ig.servo_voltage_peak if ig is not None and ig.servo_voltage_peak is not None
               else float(((e["vq"] ** 2 + e["vd"] ** 2) ** 0.5).max()))
        rows += [("servo motor", "-", f"{sv.get('motor')} (reduction {sv.get('reduction', n2):g})"),
                 ("servo peak current i_q", "A (peak)", top("servo", e["iq"])),
                 ("servo peak voltage |v_dq|", "V (peak)", vdq),
                 ("servo at its voltage limit", "% of samples",
                  100 * sv.get("voltage_limited_share", 0.0)),
                 ("servo at its current limit", "% of velocity samples",
                  100 * sv.get("current_limited_share", 0.0)),
                 ("constant-speed motor", "-", f"{cs.get('motor')} on the {cs.get('supply')} "
                  f"(gear ratio {cs.get('gear_ratio', n1):.4g})"),
                 ("constant-speed motor peak stator current", "A (RMS)",
                  top("constant_speed_motor", e["stator_current1"]))
                 if "stator_current1" in e else
                 ("constant-speed motor peak armature current", "A",
                  top("constant_speed_motor", e["current1"]))]
        if (s.drives or {}).get("law"):     # the differential: what replaced the rig's motors
            rows.append(("drives", "-", s.drives["law"]))
    elif s.electrical is not None:
        e = s.electrical
        vol = (ig.voltages if ig is not None else {}) or {}
        v2 = vol.get("servo")
        if (s.drives or {}).get("law"):
            rows.append(("drives", "-", s.drives["law"]))
        rows += [("servo peak current", "A", top("servo", e["current2"])),
                 ("servo peak voltage", "V", max(abs(v2["min"]), abs(v2["max"])) if v2
                  else float(abs(e["voltage2"]).max())),
                 ("constant-speed motor armature voltage", "V", float(e["voltage1"].mean())),
                 ("constant-speed motor peak current", "A",
                  top("constant_speed_motor", e["current1"]))]
    st = getattr(s, "settling", None)
    if st is not None:
        v = st.verdict
        rows.append(("last cycle settled (its crank turn against the one before)", "-",
                     "not measured (one cycle)" if v == "not compared" else
                     f"yes: {st.text()}" if v == "settled" else
                     "not judged: settled between the last two turns; drift not bounded "
                     f"(needs {DRIFT_TURNS} turns; the warning below)"
                     if v == "drift not bounded" else
                     "no (the warning below)"))
        if v != "not compared":
            rows.append(("drift beyond the last cycle (geometric bound)", "-",
                         st.drift_text()))
    acc = getattr(s, "accuracy", None)
    if acc is not None:
        rows.append(("output error's integration error (step halving)", "mm",
                     acc.bound * 1e3))
    out = [Table(("simulated (the last cycle; each span in the row 'peaks and RMS obtained')",
                  "unit", "value"), rows, title="Closed-loop simulation")]
    if s.energy is not None:
        g = s.energy
        ac = s.model == "ac"
        labels = (("electrical_J", "electrical energy in (air gap + PMSM terminals)" if ac
                   else "electrical energy in (both armatures)"),
                  ("load_work_J", "work on the process load"),
                  ("copper_J", "copper loss (PMSM + induction rotor slip)" if ac
                   else "copper loss"),) + ((("iron_J", "PMSM iron loss"),) if ac else ()) + (
                  ("friction_J", "friction loss"),
                  ("kinetic_change_J", "change of kinetic energy"),
                  ("potential_change_J", "change of potential energy"),
                  ("magnetic_change_J", "change of magnetic energy"),
                  ("constant_mismatch_J", "PMSM back-EMF less shaft energy (Ke/Kt)" if ac
                   else "Ke/Kt mismatch, integral (Ke - Kt) w I"),
                  ("closure_J", "residual: electrical in - all the rest"),
                  ("closure_bound_J", "its bound from the RK4 step halving"))
        from hymac.simulation.two_input_output import energy_span
        out.append(Table((f"energy over {energy_span(s)}", "unit", "value"),
                         [(label, "J", g[k]) for k, label in labels],
                         title=f"Energy balance of the {s.model} model"))
        if abs(g["closure_J"]) > g["closure_bound_J"]:
            out.append(Finding("the energy residual exceeds its step-halving bound: the "
                               "integration is not converged (more --steps)"))
    if getattr(s, "energy_per_cycle", None) is not None:
        # the ac drives' heating and dc buses: the tables of hymac simulate's drive runs
        from hymac.simulation.report import drive_tables
        e = s.energy_per_cycle.to_dict()
        entry = {"thermal": {k: (h if isinstance(h, str) else h.to_dict())
                             for k, h in (s.heating or {}).items()}, "energy_per_cycle": e}
        span = "last crank turn" if e["obtained"].startswith("the last crank turn") \
            else "last cycle"           # the span of energy_per_cycle (and of energy)
        out += drive_tables({span: entry})
        worst = max(abs(v) for v in e["closure_J"].values())
        if worst > s.energy["closure_bound_J"] + 1e-9 * e["turnover_J"]:   # + round-off
            out.append(Finding(f"the dc-bus balance leaves {worst:.3g} J, more than the run's "
                               f"step-halving bound {s.energy['closure_bound_J']:.3g} J"))
    out += [Finding(w) for w in getattr(s, "warnings", ()) or ()]
    return out


def two_input_report(result, figures=(), sims=None, reproduce: str = "",
                     figures_skipped: bool = False, files=None) -> Report:
    """The report of a :func:`hymac.analysis.two_input.analyse_two_input` result.

    Parameters
    ----------
    figures : sequence of Path
        PNG files written (``<motion>-<kind>.png``).
    sims : dict
        ``{motion: simulation}`` of ``--simulate``.
    reproduce : str
        The command line that reproduces the run.
    figures_skipped : bool
        Written without figures or animations (``--no-figures``): the report says so.
    files : dict or None
        ``{motion: simulation_files(motion, sim)}`` of the CSV files the runs wrote
        (:func:`~hymac.simulation.two_input_output.simulation_files`, the list the command
        writes and ``summary.json`` names); None: that function's of ``sims``.
    """
    sims = sims or {}
    files = files if files is not None else {n: simulation_files(n, s)
                                             for n, s in sims.items()}
    sections, verdicts, ratios = [], [], []
    for name, m in result.motions.items():
        c = m.comparison()
        h, s = c["hybrid"], c["two_servo"]
        ob = comparison_obtained(m)           # keyed by the figure, "peak_power_W" installed
        rows = [(label, unit, h["servo"][k], s["servo_1"][k], s["servo_2"][k],
                 s["total"][tk] if tk else None, c["ratio"][tk] if tk else None,
                 _obtained(ob[tk or k])) for k, tk, label, unit in _KEYS]
        content = [Finding(w) for w in m.warnings]
        if not m.follows_design:
            content.insert(0, Finding(f"not rated: {m.repeat_problem} (the machine does not "
                                      "repeat its cycle; the figures are of this one cycle)"))
        content.append(Table(("figure", "unit", "hybrid: servo", "two servos: servo 1",
                              "two servos: servo 2", "two servos: total",
                              Column("hybrid / two-servo total", "-"), "obtained"), rows,
                             title="Servo: hybrid against two servos",
                             note="Each servo's own figures (servo 1 on crank 1, servo 2 on "
                                  "crank 2); the hybrid's constant-speed motor with its "
                                  "flywheel replaces servo 1. The ratio is "
                                  + RATIO_DEFINITION + ". " + obtained_note(m)))
        if m.interpolation is not None:
            content.append(_interpolation_content(m.interpolation))
        if name in sims:
            content += simulation_content(sims[name])
        content += [Figure(Path(p), _caption(p), alt="Chart: " + _caption(p))
                    for p in figures if Path(p).stem.startswith(f"{name}-")]
        sections.append(Section(f"Motion {name} — period {m.period * 1e3:.4g} ms, "
                                f"{len(m.t)} points", tuple(content)))
        verdicts.append(f"{name}: {m.verdict()}")
        ratios.append(c["ratio"]["installed_peak_power_W"] if m.follows_design else None)
    smaller = [r for r in ratios if r is not None and r < 1]
    machine = result.machine
    verdict = Verdict(verdicts[0] if len(verdicts) == 1 else
                      f"The hybrid needs the smaller servo for {len(smaller)} of "
                      f"{len(ratios)} motions.",
                      "pass" if len(smaller) == len(ratios) else
                      "fail" if not smaller else "warn",
                      () if len(verdicts) == 1 else tuple(verdicts))   # the headline, once
    data = [DataFile("summary.json", "per motion the drives' figures, the comparison and the "
                                     "singularities")]
    data += [DataFile(f"{n}.csv", f"{n}: time histories, the unit in the column name")
             for n in result.motions]
    data += [DataFile(f"{n}-animation.gif", f"{n}: the mechanism animated") for n in result.motions]
    data += [DataFile(f.name, f"{n}: {f.description}") for n, fs in files.items()
             for f in fs.values()]
    return Report("two-input", machine.name, reproduce=reproduce, config=machine.source,
                  verdict=verdict, findings=[skipped_figures_note()] if figures_skipped else [],
                  sections=sections, data=data)


def write_two_input_report(out, result, figures=(), sims=None, reproduce: str = "",
                           figures_skipped: bool = False, files=None) -> Path:
    """Write ``report.html`` of ``hymac two-input`` into ``out`` (and refresh the indexes);
    ``figures_skipped``: without figures (``--no-figures``), saying so; ``files``: the
    runs' CSV files (:func:`two_input_report`)."""
    return write_report(two_input_report(result, figures, sims, reproduce, figures_skipped,
                                         files), out)


def _interpolation_content(bound: dict):
    """Path mode: the bound of the points' interpolation error's effect on each drive's
    figures (:mod:`hymac.analysis.two_input_path_interpolation`), a table, or the reason
    there is none."""
    from hymac.analysis.two_input_path_interpolation import interpolation_text
    if not bound.get("estimated"):
        return Finding(interpolation_text(bound))
    cols = (("speed_rad_s", "peak speed", "rad/s"),
            ("acceleration_rad_s2", "acceleration", "rad/s^2"),
            ("torque_Nm", "peak torque", "N m"), ("power_W", "peak power", "W"),
            ("torque_rms_Nm", "RMS torque", "N m"), ("energy_motoring_J", "energies", "J"))
    names = {"hybrid.servo": "hybrid: servo",
             "hybrid.constant_speed_motor": "hybrid: constant-speed motor",
             "two_servo.servo_1": "two servos: servo 1"}
    rows = [(names.get(drive, drive), *(f"{v[k]:.2g}" for k, _, _ in cols))
            for drive, v in sorted(bound["drives"].items())]
    return Table(("drive", *(Column(label, unit) for _, label, unit in cols)), rows,
                 title="Path interpolation bound",
                 note=(f"The figures are the spline's through the {bound['points']} points; "
                       "the path the points sample may move each by up to these (estimated "
                       f"from {bound['method']}; summary.json path_interpolation_bound)."))
