"""What ``hymac two-input --simulate`` writes of a closed-loop run: the last cycle's time
series as named columns (units in the names, for :func:`hymac.io.write_csv`) and its
``simulation`` entry of ``summary.json`` (schema ``two_input_simulation`` of
``hymac/results/summary.schema.json``).

The names are those of ``hymac simulate`` for the same quantities: ``servo`` and
``constant_speed_motor`` are :meth:`~hymac.results.figures.DriveFigures.to_dict` of the
motor shafts (torque, speed, power, energies), ``following_error_rad`` the servo's error
against its command, ``constant_speed_fluctuation`` ``(max - min) / mean`` of the
constant-speed crank's speed (the name of the closed-loop studies), and for the dc model the
energy balance with the names of the drives' (``electrical_J``, ``copper_J``,
``friction_J``, ``load_work_J``, ``kinetic_change_J``, ``magnetic_change_J``,
``closure_J``; the ac model adds ``iron_J``).  ``currents_A`` names each figure's quantity
(:data:`CURRENT_KEYS`): the ac servo's ``i_q`` in dq peak values (``iq_min_A``,
``iq_max_A``) with the phase current's RMS ``sqrt(mean(i_q^2 + i_d^2) / 2)``
(``phase_rms_A``), the induction motor's stator RMS current of the slip model
(``stator_*``), a dc motor's armature current (``armature_*``).  The output error is ``output_error_m`` (``hymac simulate`` says
``slider_error_m`` for its slider and ``output_error_rad`` for a rocker: the output's error
in the output's unit).

The ac model's heating and dc buses (:mod:`hymac.simulation.two_input_ac_energy`) carry the
names of ``hymac simulate``'s drive runs: ``thermal`` (per motor, ``motor_heating`` of the
schema, or why a motor has none), ``energy_per_cycle`` (``drive_energy``) and ``files``
(``<motion>-thermal.csv``, ``<motion>-energy.csv``: :func:`drive_columns`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hymac.results.figures import drive_figures
from hymac.results.energy_words import ELECTRICAL, MECHANICAL

#: The span of a run's energy balance (``energy``) where the balance does not name its own
#: (``energy["obtained"]``: the ac and dc runs through
#: :func:`~hymac.simulation.two_input_machine.run_machine` take it over the last crank
#: turn, :func:`~hymac.simulation.two_input_ac_energy.turn_energy`,
#: :func:`~hymac.simulation.two_input_dc_energy.turn_balance`).
ENERGY_SPAN = "the last design period (the model's own record)"

__all__ = ["simulation_columns", "simulation_summary", "sampling_text", "integration_summary",
           "drive_columns", "electrical_rule", "following_rule", "energy_span",
           "simulation_files", "write_simulation_files",
           "SimulationFile", "FILE_CONTENTS", "CURRENT_KEYS", "AC_SERVO_TORQUE"]

#: What an ac run's servo torque is (its figures, the CSV column and the printed line): the
#: PMSM's electromagnetic torque, not its shaft's (:mod:`hymac.simulation.two_input_ac`,
#: eq. (A1): the shaft carries ``k_T i_q - T_fe``).
AC_SERVO_TORQUE = (f"the ac servo's torque, power and energies, the energies {MECHANICAL}: "
                   "the PMSM's electromagnetic torque k_T i_q (its shaft's is that less the "
                   "iron-loss torque T_fe; the shaft's work: "
                   f"energy_per_cycle.motors.servo.mechanical_J; its energies {ELECTRICAL}: "
                   "energy_per_cycle.motors.servo.motoring_J, regenerated_J)")

#: What each CSV file of a run holds, by its kind (the name's suffix ``<motion>-<kind>.csv``).
FILE_CONTENTS = {"simulation": "the closed loop's last simulated cycle, the unit in the "
                               "column name",
                 "thermal": "the ac drives' winding and housing temperatures at the end of "
                            "each recorded cycle",
                 "energy": "the ac drives' electrical powers, dc-bus flows and voltages "
                           "over the span of summary.json's energy_per_cycle (its "
                           "obtained)"}


def sampling_text(sim) -> str:
    """How the last cycle's figures were obtained (the ``sampling`` of their extremes)."""
    h = sim.period / sim.steps if sim.steps else float("nan")
    name = getattr(sim, "integrator", "rk4")
    if name.startswith(("dop853", "dopri5")):
        return (f"{len(sim.t)} samples of the last cycle (the {name.split()[0].upper()} "
                f"solution's dense output "
                f"every {h * 1e3:.4g} ms, sampled)")
    return (f"{len(sim.t)} samples of the last cycle (the RK4 solution every "
            f"{h * 1e3:.4g} ms, sampled)")


def simulation_columns(sim) -> dict:
    """The last cycle of ``sim`` (a :class:`~hymac.simulation.two_input.SimulationResult`)
    as CSV columns, SI units in the names: time, both cranks, the servo command and error,
    the output and its design, both motors' torque, shaft speed and power, and for the dc
    model the armature currents and voltages (the ac model: the PMSM's dq currents, current command
    and voltages [A, V peak], the induction motor's stator current [A RMS])."""
    n1, n2 = sim.reductions
    cols = {"t_s": sim.t, "q1_rad": sim.q1, "w1_rad_s": sim.w1, "q2_rad": sim.q2,
            "w2_rad_s": sim.w2}
    if sim.q2_command is not None:
        cols["q2_command_rad"] = sim.q2_command
        cols["following_error_rad"] = sim.q2_command - sim.q2
    cols.update({"u_m": sim.u, "u_design_m": sim.u_design, "output_error_m": sim.u - sim.u_design,
                 "cs_motor_torque_Nm": sim.motor_torque, "cs_motor_speed_rad_s": n1 * sim.w1,
                 "cs_motor_power_W": sim.motor_torque * n1 * sim.w1,
                 "servo_torque_Nm": sim.servo_torque, "servo_speed_rad_s": n2 * sim.w2,
                 "servo_power_W": sim.servo_torque * n2 * sim.w2})
    if sim.model == "ac":
        e = sim.electrical
        cols.update({"cs_motor_current_A": e.get("stator_current1", e.get("current1")),
                     "servo_iq_A": e["iq"],
                     "servo_id_A": e["id"], "servo_iq_command_A": e["iq_command"],
                     "servo_vq_V": e["vq"], "servo_vd_V": e["vd"]})
        if "voltage1" in e:          # the dc shunt motor on the constant-speed crank
            cols["cs_motor_voltage_V"] = e["voltage1"]
    elif sim.electrical is not None:
        e = sim.electrical
        cols.update({"cs_motor_current_A": e["current1"], "cs_motor_voltage_V": e["voltage1"],
                     "servo_current_A": e["current2"], "servo_voltage_V": e["voltage2"]})
    return cols


def drive_columns(sim) -> dict:
    """The ac model's extra CSV files as columns: ``{"thermal": temperatures at the end of
    each recorded cycle, "energy": the last cycle's interval powers, bus flows and
    voltages}`` (:func:`hymac.simulation.drive_thermal.heating_columns`,
    :func:`hymac.simulation.drive_energy.energy_columns`); empty for the other models or a
    run without thermal networks."""
    from hymac.simulation.drive_energy import energy_columns
    from hymac.simulation.drive_thermal import heating_columns

    out = {}
    if getattr(sim, "heating", None):
        cols = heating_columns(sim.heating)
        if cols:
            out["thermal"] = cols
    if getattr(sim, "energy_per_cycle", None) is not None:
        out["energy"] = energy_columns(sim.energy_per_cycle)
    return out


#: What the simulated inertia on each motor's shaft holds, by model (``inertia_obtained``):
#: the run's own, ``J / n^2`` of the inertia its equations of motion carry on the crank.
_SIMULATED = "as simulated (the run's inertia on the crank / reduction^2): "
_INERTIA = {m: {"servo": _SIMULATED + "[servo_drive].inertia" + rotor,
                "constant_speed_motor": _SIMULATED + "[constant_speed_drive].inertia + the "
                                                     "flywheel" + other}
            for m, rotor, other in (
                ("ideal", "", ""), ("dc", "", ""),
                ("ac", " + the catalogue PMSM's rotor", " (at its reduction) + an induction "
                                                         "motor's catalogue rotor + "
                                                         "[constant_drive].flywheel"))}


class SimulationFile(NamedTuple):
    """One CSV file of a run: its ``name`` (in the output folder), what it holds
    (``description``, :data:`FILE_CONTENTS`) and its ``columns`` (units in the names)."""

    name: str
    description: str
    columns: dict


def simulation_files(motion: str, sim) -> dict:
    """``{kind: SimulationFile}`` of every CSV file the run ``sim`` of ``motion`` writes:
    ``simulation`` (:func:`simulation_columns`) and, the ac model, ``thermal`` and
    ``energy`` (:func:`drive_columns`).  The one list of a run's files: ``hymac two-input``
    writes them (the manifest lists what was written), ``summary.json`` names them
    (``csv``, ``files``: :func:`simulation_summary`) and the report's "Data of this run"
    shows them."""
    out = {"simulation": SimulationFile(f"{motion}-simulation.csv",
                                        FILE_CONTENTS["simulation"], simulation_columns(sim))}
    for kind, cols in drive_columns(sim).items():
        out[kind] = SimulationFile(f"{motion}-{kind}.csv", FILE_CONTENTS[kind], cols)
    return out


def write_simulation_files(out, files: dict) -> tuple[str, dict]:
    """Write the files ``files`` (:func:`simulation_files` of one run) into the folder
    ``out``, each through :func:`hymac.io.output_file` (a name that would land outside
    ``out`` is refused); returns ``(csv, names)``, what :func:`simulation_summary` takes:
    the ``simulation`` file's name and ``{kind: name}`` of the others.  The writer of
    ``hymac two-input --simulate`` and of ``hymac two-input-size``'s confirming runs."""
    from hymac.io import output_file, write_csv

    names = {k: write_csv(output_file(out, f.name), f.columns).name for k, f in files.items()}
    return names.pop("simulation"), names


def simulation_summary(sim, csv_name: str, files: dict | None = None) -> dict:
    """The ``simulation`` entry of one motion in the two-input ``summary.json``.

    Parameters
    ----------
    sim : SimulationResult
    csv_name : str
        The file the columns of :func:`simulation_columns` went to.
    files : dict or None
        ``{"thermal": name, "energy": name}`` of the files of :func:`drive_columns`.
    """
    n1, n2 = sim.reductions
    sampling = sampling_text(sim)
    pk = getattr(sim, "peaks", None)
    ig = getattr(sim, "integrals", None)
    # the extremes: the last crank turn's at every step where run_machine took them
    # (hymac.simulation.two_input_peaks); RMS, energies and quadrants: the same turn's
    # (hymac.simulation.two_input_integrals), else the samples'
    ext = {"servo": {}, "constant_speed_motor": {}}
    both = sampling
    if pk is not None:
        ext = {"servo": {"torque": pk.servo_torque, "speed": pk.servo_speed,
                         "power": pk.servo_power},
               "constant_speed_motor": {"torque": pk.motor_torque, "speed": pk.motor_speed,
                                        "power": pk.motor_power}}
        both = (f"extremes: {pk.sampling}; RMS, energies and quadrants: "
                f"{ig.obtained if ig is not None else sampling}")
    whole = {} if ig is None else {"servo": ig.servo, "constant_speed_motor": ig.motor}
    # the inertia the run carried on each crank, on the motor's shaft (J / n^2)
    j1, j2 = getattr(sim, "inertias", None) or (None, None)
    figs = {key: drive_figures(sim.t, torque, n * w, periodic=True, period=sim.period,
                               sampling=both, extremes=ext[key],
                               inertia=None if j is None else j / (n * n),
                               inertia_obtained=None if j is None else _INERTIA[sim.model][key],
                               integrals=(whole[key].to_integrals(ig.obtained)
                                          if key in whole else None)).to_dict()
            for key, torque, n, w, j in (("servo", sim.servo_torque, n2, sim.w2, j2),
                                         ("constant_speed_motor", sim.motor_torque, n1,
                                          sim.w1, j1))}
    if ig is not None:
        for key in figs:
            figs[key]["obtained"]["duration_s"] = float(ig.duration)
    out = {"model": sim.model, "csv": csv_name, "cycles_simulated": int(sim.cycles),
           **integration_summary(sim), "terms": sim.terms, **figs}
    obtained = f"sampled: {sampling}"
    out["figures_obtained"] = (
        f"output error, speed fluctuation and the drives' extremes: {pk.sampling}; "
        + (f"RMS torques, energies, quadrant shares, currents and voltages: {ig.obtained}"
           f" ({electrical_rule(ig)}); the following error: "
           + (following_rule(ig) if ig.following_error is not None else sampling)
           if ig is not None else f"the following error, currents and voltages: {sampling}")
        if pk is not None else f"every figure: {sampling}")
    ep = getattr(sim, "energy_per_cycle", None)
    if ep is not None:
        out["figures_obtained"] += (f"; heating and bus figures (thermal, energy_per_cycle): "
                                    f"{ep.obtained}")
    if sim.energy is not None:
        out["figures_obtained"] += f"; energy balance (energy): {energy_span(sim)}"
    if sim.model == "ac":
        out["figures_obtained"] += f"; {AC_SERVO_TORQUE}"
    if ig is not None and ig.following_error is not None:
        out["following_error_rad"] = {"max": float(ig.following_error["max"]),
                                      "rms": float(ig.following_error["rms"]),
                                      "obtained": following_rule(ig)}
    elif sim.q2_command is not None:
        fe = sim.q2_command - sim.q2
        out["following_error_rad"] = {"max": float(np.max(np.abs(fe))),
                                      "rms": float(np.sqrt(np.mean(fe * fe))),
                                      "obtained": obtained}
    out["output_error_m"] = {"max": float(sim.tracking_error),
                             "obtained": obtained if pk is None else f"sampled: {pk.sampling}"}
    out["constant_speed_fluctuation"] = float(sim.speed_fluctuation)
    if ig is not None and ig.currents:
        out["currents_A"] = _named_currents(sim, ig.currents)
        if ig.voltages:
            out["voltages_V"] = {side: {k: float(v[k]) for k in ("min", "max")}
                                 for side, v in ig.voltages.items()}
    elif sim.model == "ac":
        e = sim.electrical
        iq, i1 = e["iq"], e.get("stator_current1", e.get("current1"))
        out["currents_A"] = _named_currents(sim, {
            "constant_speed_motor": {"min": i1.min(), "max": i1.max(),
                                     "rms": np.sqrt(np.mean(i1 ** 2))},
            "servo": {"min": iq.min(), "max": iq.max(),
                      "rms": np.sqrt(np.mean((iq ** 2 + e["id"] ** 2) / 2.0))}})
    elif sim.electrical is not None:
        e = sim.electrical
        out["currents_A"] = _named_currents(sim, {
            k: {"min": np.min(e[c]), "max": np.max(e[c]), "rms": np.sqrt(np.mean(e[c] ** 2))}
            for k, c in (("constant_speed_motor", "current1"), ("servo", "current2"))})
        out["voltages_V"] = {k: {"min": float(np.min(e[c])), "max": float(np.max(e[c]))}
                             for k, c in (("constant_speed_motor", "voltage1"),
                                          ("servo", "voltage2"))}
    if sim.drives is not None:
        out["drives"] = sim.drives
    if sim.energy is not None:
        out["energy"] = {k: (float(v) if isinstance(v, (int, float, np.floating)) else v)
                         for k, v in sim.energy.items()}
        out["energy"]["obtained"] = energy_span(sim)
    if getattr(sim, "accuracy", None) is not None:
        out["output_error_accuracy_m"] = sim.accuracy.to_dict()
    if getattr(sim, "settling", None) is not None:
        out["settling"] = sim.settling.to_dict()
    if getattr(sim, "heating", None):
        out["thermal"] = {side: (h if isinstance(h, str) else h.to_dict())
                          for side, h in sim.heating.items()}
    if getattr(sim, "energy_per_cycle", None) is not None:
        out["energy_per_cycle"] = sim.energy_per_cycle.to_dict()
    if files:
        out["files"] = dict(files)
    if getattr(sim, "load_switches", None) is not None:
        out["load_switches"] = sim.load_switches.to_dict()
    if sim.warnings:
        out["warnings"] = list(sim.warnings)
    return out


def energy_span(sim) -> str:
    """The span of ``sim``'s energy balance: its own ``obtained``, else
    :data:`ENERGY_SPAN`."""
    return sim.energy.get("obtained", ENERGY_SPAN)


#: The summary's names of a motor's current figures, each saying its quantity: the
#: PMSM's ``i_q`` [A peak, dq] extremes and its phase current's RMS
#: ``sqrt(mean(i_q^2 + i_d^2) / 2)``; the induction motor's stator current [A RMS] (the
#: slip model's), its extremes and its RMS over the turn; a dc motor's armature current.
CURRENT_KEYS = {"pmsm": ("iq_min_A", "iq_max_A", "phase_rms_A"),
                "induction": ("stator_min_A", "stator_max_A", "stator_rms_A"),
                "armature": ("armature_min_A", "armature_max_A", "armature_rms_A")}


def _named_currents(sim, currents: dict) -> dict:
    """``currents_A`` of the summary: ``{side: {"min", "max", "rms"}}`` under the names of
    :data:`CURRENT_KEYS` for each side's motor."""
    e = sim.electrical or {}
    kind = {"servo": "pmsm" if sim.model == "ac" else "armature",
            "constant_speed_motor": "induction" if "stator_current1" in e else "armature"}
    return {side: {name: float(c[k]) for name, k in zip(CURRENT_KEYS[kind[side]],
                                                         ("min", "max", "rms"))}
            for side, c in currents.items()}


def electrical_rule(ig) -> str:
    """How the currents' and voltages' figures of ``ig`` (a
    :class:`~hymac.simulation.two_input_integrals.TurnIntegrals`) were taken: the extremes
    as the peaks', the RMS by the integrals' rule with its bound."""
    if not ig.currents:
        return "no electrical states"
    b = ", ".join(f"{side.replace('_', ' ')} {c['rms_bound']:.2g} A"
                  for side, c in ig.currents.items())
    return (f"extremes refined between the located switches as the peaks; RMS by "
            f"{ig.servo.rule}, quadrature error <= {b}")


def following_rule(ig) -> str:
    """How the following error's figures of ``ig`` (a
    :class:`~hymac.simulation.two_input_integrals.TurnIntegrals` with its
    ``following_error``) were taken: over its turn, the maximum refined between the
    located switches as the peaks, the RMS by the integrals' rule with its bound."""
    return (f"{ig.obtained}: the maximum refined between the located switches as the "
            f"peaks; RMS by {ig.servo.rule}, quadrature error <= "
            f"{ig.following_error['rms_bound']:.2g} rad")


def integration_summary(sim) -> dict:
    """How ``sim`` was integrated: ``integrator``, RK4's ``steps_per_cycle`` or an adaptive
    integrator's ``tolerance``, and the right-hand sides evaluated (``evaluations``, when
    the model counts them)."""
    name = getattr(sim, "integrator", "rk4")
    out = {"integrator": name}
    if name == "rk4":
        out["steps_per_cycle"] = int(sim.steps)
    elif getattr(sim, "tolerance", None) is not None:
        out["tolerance"] = float(sim.tolerance)
    if getattr(sim, "evaluations", None) is not None:
        out["evaluations"] = int(sim.evaluations)
    return out
