"""Motor heating and dc buses of the two-input machine's ac run
(:mod:`hymac.simulation.two_input_ac`): the slider-crank machine's steps
(:func:`hymac.simulation.drive_energy.bus_balance`,
:func:`hymac.simulation.drive_thermal.motor_heating`) on the two-input kernel's energy
quadratures (:mod:`hymac.simulation.two_input_ac_kernel`).

Intervals: the kernel records its state at every ``g``-th current-loop sample of the last
cycle (``g`` the position-loop period, more when the cycle would have more than
:data:`MAX_ENERGY_INTERVALS` intervals) and at its end.  When ``g`` divides the cycle's
``n`` samples these are ``n / g`` equal intervals; else the cumulative energies are
interpolated linearly onto ``ceil(n / g)`` equal intervals of the period (the sums over the
intervals stay the quadratures' exact totals; only the split inside one interval moves).
Each motor's interval-mean electrical power, as :mod:`hymac.simulation.drive_energy`::

    p_k = (E_el(t_k+1) - E_el(t_k)) / (t_k+1 - t_k)                                [W]

with the PMSM's ``E_el2 = int 3/2 (v_q i_q + v_d i_d) dt`` and the induction motor's air-gap
energy ``E_el1 = int T_e w_field dt`` plus the stator-side losses the slip model does not
carry (:func:`hymac.simulation.drive_energy.induction_energy`).  Supplies: the PMSM on its
drive's dc bus; the induction motor on the mains (no bus) or on an inverter (its own bus, and
with the servo's a shared bus).  The balance (C) of :mod:`hymac.simulation.drive_energy`
then closes to the run's own energy residual (:func:`hymac.simulation.two_input_ac.
energy_balance`: the same quadratures, the linkage's potential energy included) plus the
bus's periodic state (``Delta E_capacitor`` within 1e-12 of its clamp energy).

Periodicity (:attr:`hymac.simulation.drive_energy.DriveEnergy.periodic`): the kinetic
energy's change over the last crank turn, at equal crank angles
(:func:`turn_kinetic_change`), not over the period: the induction motor's slip makes the
crank's turn differ from the design period, and the run repeats per turn.

Span (:func:`turn_energy`): :func:`ac_bus_energy` takes the design period (the model's own
record, :data:`DESIGN_PERIOD`); through :func:`~hymac.simulation.two_input_machine.
run_machine` the heating, the buses and the energy balance (:func:`ac_balance`) are the
last crank turn's, all between the same two end rows cut from the energy grid
(:func:`turn_rows`), the balance's step-halving bound from the half-step run cut at the
same instants: one span for every figure of the summary's ``energy``, ``energy_per_cycle``
and ``thermal``.  The balance's closure::

    E_el1 + E_el2 = E_cu + E_fe + W_load + E_mm + dT + dV + dW_mag + r            [J]

with every term a difference of the two rows (or of their stored energies), so ``r`` is
the kernel's quadrature residual over the span (the cubic at the ends, linear in the
rows, takes ``r`` of the rows around them); each motor's shaft work
``E_el - E_cu - E_mm - dW_mag - E_fe`` is then its bus balance's ``mechanical_J``.

Heating: the cycle-mean losses are those of the balance, ``P_w20 = E_cu2 / D``,
``P_h = E_fe2 / D`` (PMSM, copper at 20 degC as the kernel's resistance) and
``P_w = (E_rotor + E_stator) / D`` (induction), ``D`` the span's duration, through each motor's
catalogue thermal network (:mod:`hymac.drives.thermal`) over repeated cycles.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hymac.errors import RuleWarning, without_rules
from hymac.simulation import drive_kernel as D
from hymac.simulation.drive_energy import BusSpec, MotorEnergy, bus_balance, induction_energy, \
    rectifier_voltages
from hymac.simulation.drive_thermal import INDUCTION_BASIS, PMSM_BASIS, motor_heating
from hymac.simulation.two_input_turn_ends import joined_rows, turn_ends, turn_span

__all__ = ["MAX_ENERGY_INTERVALS", "energy_grid", "stored_energy", "turn_kinetic_change",
           "ac_bus_energy", "ac_heating", "ac_drive_results", "turn_rows", "turn_drive_results",
           "periodic_warning", "PERIODIC_RULE", "DESIGN_PERIOD", "turn_energy",
           "BALANCE_REST", "balance_terms", "ac_balance"]

#: Most intervals of the last cycle's energy bookkeeping.
MAX_ENERGY_INTERVALS = 20_000


def energy_grid(n: int, npos: int) -> np.ndarray:
    """The current-loop samples of a cycle of ``n`` at which the energies are recorded:
    every ``g = max(npos, ceil(n / MAX_ENERGY_INTERVALS))``-th from 0 (module docstring)."""
    g = max(int(npos), -(-int(n) // MAX_ENERGY_INTERVALS), 1)
    return np.arange(0, int(n), g, dtype=np.int64)


def stored_energy(setup, y) -> dict:
    """Kinetic, potential and magnetic energy (both windings, and each: ``magnetic1`` the
    dc shunt motor's armature, ``magnetic2`` the PMSM's) of state row ``y``. [J]"""
    from hymac.linkage.two_input.compiled import dynamics_terms
    prm, bodies = setup.base.compiled[:2]
    q1, q2, w1, w2 = (float(v) for v in y[:4])
    m11, m12, m22, *_ = dynamics_terms(q1, q2, w1, w2, prm, bodies)
    p = setup.p
    kin = 0.5 * ((m11 + p[D.J1]) * w1 * w1 + 2.0 * m12 * w1 * w2 + (m22 + p[D.J2]) * w2 * w2)
    pot = getattr(setup.base.linkage, "potential_energy", None)
    # the dc shunt motor's armature (CKIND 0: y[4] its current), the PMSM's dq windings
    mag1 = 0.5 * p[D.L1] * float(y[4]) ** 2 if p[D.CKIND] == 0.0 else 0.0
    mag2 = 0.75 * p[D.LS] * (float(y[6]) ** 2 + float(y[7]) ** 2)
    return {"kinetic": kin, "potential": float(pot(q1, q2)) if pot is not None else 0.0,
            "magnetic": mag1 + mag2, "magnetic1": mag1, "magnetic2": mag2}


#: The energy balance's terms besides the electrical input (:func:`ac_balance`).
BALANCE_REST = ("copper_J", "iron_J", "friction_J", "load_work_J", "constant_mismatch_J",
                "kinetic_change_J", "potential_change_J", "magnetic_change_J")


def balance_terms(start, end, stored) -> dict:
    """The terms of the ac run's energy balance (:func:`ac_balance`) between the state rows
    ``start`` and ``end`` (their cumulative energies, :mod:`hymac.simulation.
    two_input_ac_kernel`'s columns 8 ... 14) with ``stored`` the stored energies ``(at
    start, at end)`` (:func:`stored_energy`'s dicts). [J]"""
    a, b = stored
    d = np.asarray(end, float) - np.asarray(start, float)
    return {"electrical_J": d[8] + d[10], "copper_J": d[9] + d[11], "iron_J": d[12],
            "friction_J": 0.0, "load_work_J": d[14], "constant_mismatch_J": d[13],
            "kinetic_change_J": b["kinetic"] - a["kinetic"],
            "potential_change_J": b["potential"] - a["potential"],
            "magnetic_change_J": b["magnetic"] - a["magnetic"], "_el": (d[8], d[10]),
            "_mag1": b["magnetic1"] - a["magnetic1"], "_d": d}


def ac_balance(ends, halved, duration: float, steps: int, obtained: str) -> dict:
    """The ac run's energy balance over one span (:func:`hymac.simulation.two_input_ac.
    energy_balance` gives the keys and the equation): ``ends`` ``(start, end, stored)`` the
    state rows at the span's ends and their stored energies (:func:`balance_terms`);
    ``halved`` the same of the run at half the RK4 step cut at the same instants (None: no
    bound, NaN); ``duration`` [s]; ``steps`` the run's RK4 steps (the bound's round-off
    floor); ``obtained`` the span in words.  Because every term is a difference of the same
    two rows, the balance's electrical input less all its other terms is the kernel's
    quadrature residual over the span, and each motor's shaft work is its
    :attr:`~hymac.simulation.drive_energy.MotorEnergy.mechanical_J` over the same ends."""
    from hymac.simulation.steps import balance_closure
    t = balance_terms(*ends)
    e1, e2 = t.pop("_el")
    mag1, d = t.pop("_mag1"), t.pop("_d")
    out = {"obtained": obtained, "duration_s": float(duration),
           **{k: float(v) for k, v in t.items()}}
    out["electrical_by_motor_J"] = {"constant_speed_motor": float(e1), "servo": float(e2)}
    em = {"constant_speed_motor": float(d[8] - d[9] - mag1),
          "servo": float(d[10] - d[11] - d[13] - (t["magnetic_change_J"] - mag1))}
    out["electromagnetic_work_by_motor_J"] = em
    out["shaft_work_by_motor_J"] = {"constant_speed_motor": em["constant_speed_motor"],
                                    "servo": float(em["servo"] - d[12])}
    th = None
    if halved is not None:
        th = balance_terms(*halved)
        del th["_el"], th["_mag1"], th["_d"]
    out["closure_J"], out["closure_bound_J"] = balance_closure(t, th, BALANCE_REST, steps)
    return out


def _divides(setup) -> bool:
    """The recording stride divides the cycle's samples (equal intervals, no interpolation)."""
    g = int(setup.grid[1] - setup.grid[0]) if len(setup.grid) > 1 else int(setup.n)
    return int(setup.n) % g == 0


def _uniform(setup, rows, end):
    """``(dt, y)``: the state rows on equal intervals of the period (module docstring):
    ``rows`` at the samples :attr:`ACSetup.grid`, ``end`` the state at the period's end."""
    period = float(setup.base.period)
    t = np.append(setup.grid * setup.ts, period)
    y = np.vstack([rows, end])
    m = len(setup.grid)
    if _divides(setup):
        return period / m, y
    tu = np.linspace(0.0, period, m + 1)
    return period / m, np.column_stack([np.interp(tu, t, y[:, j]) for j in range(y.shape[1])])


def turn_kinetic_change(setup, rows, end) -> float | None:
    """The kinetic energy's change over the last turn of the constant-speed crank [J]: at
    the period's end less at the instant the crank stood one turn (``2 pi``) before, both
    at the same crank angle; None when that instant is not in the last period's record (the
    crank lags: its turn is longer than the period).

    The induction motor's slip makes the crank's turn differ from the design period (the
    bundled ac press: 0.196 rad a period ahead, turns of 581.9 ms against 600 ms), and the
    cascade follows the crank, so the machine's steady state repeats per crank turn, as
    :mod:`hymac.simulation.two_input_settling` compares it; over a design period the
    kinetic energy changes even in that state (its ends lie at crank angles 0.196 rad
    apart).  The instant is located on the energy grid's state rows ``rows`` (one each
    position-loop period) and ``end``: the kinetic energy of the four rows around it
    interpolated by the cubic through them in ``q1`` (error ``O(h^4)``, ``h`` the rows'
    spacing in crank angle, ~0.3 mrad)."""
    y = np.vstack([rows, end])
    q1 = y[:, 0] if y[-1, 0] >= y[0, 0] else -y[:, 0]
    at = q1[-1] - 2.0 * np.pi
    if not q1[0] <= at or np.any(np.diff(q1) <= 0.0):
        return None
    i = int(np.searchsorted(q1, at))
    idx = np.arange(max(i - 2, 0), min(i + 2, len(q1)))
    ke = np.array([stored_energy(setup, y[j])["kinetic"] for j in idx])
    x = q1[idx] - at
    before = float(np.polyval(np.polyfit(x, ke, len(idx) - 1), 0.0))
    return float(stored_energy(setup, y[-1])["kinetic"]) - before


def _bus_energy(setup, dt: float, y, spec: BusSpec, notes=(), stored=None):
    """The :class:`~hymac.simulation.drive_energy.DriveEnergy` of the state rows ``y`` on
    equal intervals ``dt`` [s] (module docstring), ``notes`` added; ``stored``: the stored
    energies ``(start, end)`` (:func:`stored_energy`'s dicts; None: of ``y``'s ends)."""
    from hymac.drives.induction import stator_current
    dy = np.diff(y, axis=0)
    a, b = stored if stored is not None else (stored_energy(setup, y[0]),
                                              stored_energy(setup, y[-1]))
    dc = setup.induction is None
    sup = {"servo": "drive",
           "constant": "supply" if dc else
           "drive" if setup.constant_drive.supply == "inverter" else "mains"}
    motors = {"servo": MotorEnergy(setup.pmsm.name, "drive", dy[:, 10] / dt,
                                   copper_J=float(np.sum(dy[:, 11])),
                                   iron_J=float(np.sum(dy[:, 12])),
                                   magnetic_change_J=b["magnetic2"] - a["magnetic2"], dt=dt,
                                   mismatch_J=float(np.sum(dy[:, 13])))}
    if dc:     # the shunt motor's armature on its fixed supply: V1 I, copper R1 I^2
        motors["constant"] = MotorEnergy(setup.dc_motor.name or "dc shunt motor", "supply",
                                         dy[:, 8] / dt, copper_J=float(np.sum(dy[:, 9])),
                                         magnetic_change_J=b["magnetic1"] - a["magnetic1"],
                                         dt=dt)
        out = ["the dc shunt motor exchanges its energy with its armature supply directly "
               "(no dc bus, no shared bus)"]
    else:
        motors["constant"] = induction_energy(setup.induction, sup["constant"], dy[:, 8] / dt,
                                              float(np.sum(dy[:, 9])),
                                              stator_current(setup.induction, y[:, 4]), dt)
        out = [f"{setup.induction.name} on the mains: its energy is exchanged with the "
               "supply directly (no dc bus, no shared bus)"] if sup["constant"] == "mains" \
            else []
    return bus_balance(np.arange(len(dy)) * dt, dt, motors,
                       rectifier_voltages(sup, setup.pmsm, setup.induction), spec,
                       float(np.sum(dy[:, 14])), 0.0, b["kinetic"] - a["kinetic"],
                       b["potential"] - a["potential"], out + list(notes))


def ac_bus_energy(setup, rows, end, spec: BusSpec = BusSpec()):
    """The :class:`~hymac.simulation.drive_energy.DriveEnergy` of the last design period of
    an ac run (module docstring), its ``record`` the rows (for :func:`turn_drive_results`).

    Parameters
    ----------
    setup : ACSetup
    rows : ndarray
        The kernel's state rows at the samples ``setup.grid`` of the last cycle.
    end : ndarray
        The state row at the cycle's end.
    spec : BusSpec
    """
    dt, y = _uniform(setup, rows, end)
    notes = []
    if not _divides(setup):
        notes.append(f"the cycle's {setup.n} control samples do not divide into the "
                     f"{len(setup.grid)} intervals: the cumulative energies are interpolated "
                     "linearly onto them (their totals exact)")
    turn = turn_kinetic_change(setup, rows, end)
    if turn is None:
        notes.append("the constant-speed crank lags: the last period holds no whole crank "
                     "turn, so its periodicity is judged over the design period")
    period = float(setup.base.period)
    t = (int(setup.cycles) - 1) * period + np.append(setup.grid * setup.ts, period)
    return replace(_bus_energy(setup, dt, y, spec, notes), turn_kinetic_change_J=turn,
                   obtained=DESIGN_PERIOD, record=(t, np.vstack([rows, end]), setup))


#: The span of :func:`ac_bus_energy`'s figures.
DESIGN_PERIOD = "the last design period (the model's own record)"

#: The kernel's cumulative energy columns (``E_el1`` ... the load's work). [J]
_CUMULATIVE = slice(8, None)


def turn_rows(setup, records, ta: float, tb: float):
    """``(dt, y, stored, spread)``: the state rows on equal intervals of the crank's turn
    ``[ta, tb]`` (the run's clock) [s] from the energy-grid rows ``records``
    (:attr:`~hymac.simulation.drive_energy.DriveEnergy.record` ``(t, y)`` of runs of
    consecutive cycle counts): the ends by
    :func:`~hymac.simulation.two_input_turn_ends.turn_ends` (``stored`` their stored
    energies), the rows between interpolated linearly onto as many equal intervals as the
    grid has in the turn (the totals exact, as the design period's when its stride does
    not divide it; module docstring); ``spread`` [J] the largest change of a cumulative or
    stored energy at either end when the stencil moves one row either way (the ends'
    interpolation error's estimate)."""
    t, y = joined_rows(records, _CUMULATIVE)
    ends, spread = turn_ends(t, y, ta, tb, lambda row: stored_energy(setup, row), _CUMULATIVE)
    inside = (t > ta) & (t < tb)
    tt = np.concatenate(([ta], t[inside], [tb]))
    yy = np.vstack([ends[0][0], y[inside], ends[1][0]])
    m = max(int(round((tb - ta) / float(np.median(np.diff(t))))), 1)
    tu = np.linspace(ta, tb, m + 1)
    return ((tb - ta) / m, np.column_stack([np.interp(tu, tt, yy[:, j])
                                            for j in range(yy.shape[1])]),
            (ends[0][1], ends[1][1]), spread)


def turn_drive_results(runs, ta: float, tb: float, turn: int,
                       spec: BusSpec | None = None, halved=None):
    """``(heating, energy, balance)`` of the crank's turn ``turn`` from ``ta`` to ``tb`` [s]
    (the run's clock; :func:`~hymac.simulation.two_input_peaks.last_turn_record`'s turn) of
    the ac runs ``runs`` of consecutive cycle counts recorded with their energy grid
    (:func:`ac_bus_energy`'s ``record``): :func:`ac_heating` and the bus balance over the
    turn, its duration the cycle time of the heating; the kinetic energy's change between
    the turn's ends (equal crank angles) its periodicity; ``balance`` the energy balance
    (:func:`ac_balance`) between the same two end rows, so that each motor's shaft work is
    the bus balance's ``mechanical_J`` to round-off, with ``ends_interpolation_J`` the ends'
    interpolation estimate (:func:`turn_rows`' ``spread``: it moves single terms, not the
    closure, a linear combination of the rows' residuals).  ``halved(setup, first)``: the
    same records of the run at half the RK4 step from cycle ``first`` on
    (:func:`hymac.simulation.two_input_ac.halved_records`), cut at the same instants ``ta``,
    ``tb`` for the closure's step-halving bound (None: no bound, NaN).  None where a run
    has no record."""
    recs = [getattr(getattr(r, "energy_per_cycle", None), "record", None) for r in runs]
    if any(r is None for r in recs):
        return None
    setup = recs[-1][2]
    dt, y, stored, spread = turn_rows(setup, [r[:2] for r in recs], ta, tb)
    note = (f"the turn's ends lie between the energy grid's rows: there every cumulative "
            f"and stored energy is the cubic through the four rows around it (a stencil one "
            f"row over changes one by <= {spread:.2g} J)")
    energy = _bus_energy(setup, dt, y, BusSpec() if spec is None else spec, (note,), stored)
    energy = replace(energy, turn_kinetic_change_J=energy.kinetic_change_J,
                     obtained=turn_span(turn, ta, tb))
    half = None
    if halved is not None:
        # the runs' last cycles are cycles setup.cycles - len(recs) + 1 ... setup.cycles
        _, yh, sh, _ = turn_rows(setup, halved(setup, int(setup.cycles) - len(recs) + 1),
                                 ta, tb)
        half = (yh[0], yh[-1], sh)
    balance = ac_balance((y[0], y[-1], stored), half, tb - ta,
                         setup.n * setup.substeps * setup.cycles, energy.obtained)
    balance["ends_interpolation_J"] = float(spread)
    return ac_heating(setup, energy), energy, balance


def periodic_warning(energy) -> tuple:
    """The warning of an ac run whose ``energy`` (a :class:`~hymac.simulation.
    drive_energy.DriveEnergy`) is not periodic (``()`` when it is)."""
    if energy.periodic:
        return ()
    return (RuleWarning(
        f"the last cycle is not yet periodic (kinetic energy changed by "
        f"{energy.periodicity_change_J:.3g} J over {energy.periodicity_basis} "
        f"against {energy.turnover_J:.3g} J turned over): its heating and bus figures "
        "are those of a transient; simulate more cycles", PERIODIC_RULE),)


#: The rule id of :func:`periodic_warning` (:class:`hymac.errors.RuleWarning`).
PERIODIC_RULE = "energy.periodicity"


def turn_energy(sim, run, integrals, halved=None):
    """``sim`` (an ac run) with its ``heating``, ``energy_per_cycle`` and ``energy`` (the
    energy balance) those of the last crank turn of ``integrals``
    (:class:`~hymac.simulation.two_input_integrals.TurnIntegrals`: the turn
    :func:`~hymac.simulation.two_input_machine.run_machine` prints), by
    :func:`turn_drive_results` on the runs ``run(c)`` holding it (the run's bus spec;
    ``halved`` its half-step records, for the balance's bound), and its periodicity warning
    restated: one span for every figure.  ``sim`` unchanged where the runs hold no energy
    record."""
    import math
    period = float(sim.period)
    lo = max(int(integrals.start // period), 1)
    hi = max(int(math.ceil(integrals.end / period)), lo)
    found = turn_drive_results([run(c) for c in range(lo, hi + 1)], integrals.start,
                               integrals.end, integrals.turn, sim.energy_per_cycle.spec,
                               halved)
    if found is None:
        return sim
    heating, energy, balance = found
    kept = without_rules(sim.warnings, (PERIODIC_RULE,))
    return replace(sim, heating=heating, energy_per_cycle=energy, energy=balance,
                   warnings=kept + periodic_warning(energy))


def ac_heating(setup, energy, fraction: float = 0.99) -> dict:
    """Heating of the ac run's motors over repeated cycles of the losses of ``energy`` (the
    :func:`ac_bus_energy` of the design period or :func:`turn_drive_results`' of the crank's
    turn), the cycle time its duration (module docstring).

    Returns
    -------
    dict
        ``{"servo": MotorHeating | str, "constant": MotorHeating | str}``; a string says why
        a motor has no temperatures (no thermal network: a motor given directly, or a
        catalogue entry without one).
    """
    dur = energy.duration
    sv, cs = energy.motors["servo"], energy.motors["constant"]
    span = f"; cycle: {energy.obtained}, its {dur * 1e3:.6g} ms the cycle time"
    losses = {"servo": (setup.pmsm.name, setup.servo_thermal, sv.copper_J / dur,
                        sv.iron_J / dur, PMSM_BASIS.replace(", from the simulated last period",
                                                            "") + span)}
    if setup.induction is not None:
        losses["constant"] = (setup.induction.name, setup.constant_thermal,
                              (cs.rotor_J + cs.stator_J) / dur, 0.0, INDUCTION_BASIS + span)
    todo = {s: v for s, v in losses.items() if v[1] is not None}
    heated = motor_heating(todo, float(dur), fraction)
    out = {s: heated.get(s, f"{v[0]}: no thermal network given") for s, v in losses.items()}
    if setup.induction is None:
        out["constant"] = "the thesis' dc motor: no thermal data"
    return out


def ac_drive_results(setup, rows, end, spec: BusSpec | None = None):
    """``(heating, energy)`` of an ac run: :func:`ac_heating` and :func:`ac_bus_energy`."""
    energy = ac_bus_energy(setup, rows, end, BusSpec() if spec is None else spec)
    return ac_heating(setup, energy), energy
