"""Drive sizing of a hybrid machine from an AC drive catalogue: for every motion and the
programmable, hybrid and reversed arrangements, the servo x gearbox that passes every check
of :mod:`hymac.drives.selection` at the least cost, the induction motor x flywheel for the
constant-speed side, their temperatures over repeated cycles and the energy that flows
between the two motors on separate drives and on a shared dc bus.

Loads come from the inverse analysis (:func:`hymac.analysis.analyse.analyse_motion`): the
servo's shaft needs ``T_L = T - J_s alpha`` (the requirement without the rig's servo rotor
J_s, annulus and crank inertia included), the constant-speed motor's shaft its requirement
torque at constant speed.  The constant-speed motor drives its shaft through a belt of
efficiency ``belt_efficiency`` whose ratio makes the motor's steady speed at the mean load
match the analysis' constant speed; its speed fluctuation perturbs the crank motion, which
this sizing does not feed back (the closed-loop simulation does).

The choice is the best-ranked servo set that passes every check *and* the closed-loop
confirmation (:func:`confirm_servo`): the passing sets are walked cheapest first and each is
simulated under its drive's auto-tuned cascade; a set whose entry gives no winding R and L
cannot be simulated (none is invented), so it is listed with that reason and the next
confirmable set is simulated.  The summary names both (``servo.confirmation``:
``ranked_first``, ``attempts``, ``status``); where no set is confirmed the best-ranked
passing set stays the choice with ``status`` "not confirmed".

Induction checks (margins as ``available / required - 1``): ``breakdown`` T_k / max |T_e|,
``rms_current`` I_N / I_rms, ``fluctuation`` max_fluctuation / ((w_max - w_min)/w_mean),
``winding_temp`` of its network with the rated loss P_N (1/eta - 1) scaled by
(I_rms / I_N)^2 (every loss taken as current-dependent: conservative).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from hymac._validate import in_closed_interval, in_open_interval, non_negative, positive
from hymac.analysis.analyse import MotionAnalysis, analyse_motion
from hymac.rig import Rig
from hymac.drives.dc_bus import compare_buses
from hymac.drives.drive_catalogue import DriveCatalogue
from hymac.drives.gearbox import DIRECT, motor_torque, optimal_ratio
from hymac.drives.induction import cyclic_response
from hymac.drivetrain.ratio_limits import ToothLimits, check_basic_ratio
from hymac.drives.selection import (CHECKS, SelectionRules, ShaftLoad, check_combinations)
from hymac.drives.thermal import (cycles_to_steady_state, s3_peak_rise, simulate_cycles,
                                  steady_state)
from hymac.errors import InputError
from hymac.studies.catalogue_note import catalogue_kind, catalogue_statement
from hymac.studies.sizing import load_inertia

__all__ = ["DriveSizingRules", "ServoChoice", "ConstantSpeedChoice", "ArrangementSizing",
           "DriveSizingResult", "size_drives", "size_arrangement", "servo_load", "fixed_parts",
           "size_with_parts", "arrangement_summary",
           "servo_operation", "servo_closed_loop", "confirm_servo", "confirmation_failures",
           "NOT_CONFIRMABLE", "skip_unconfirmable", "constant_order", "with_constant",
           "ARRANGEMENTS"]

ARRANGEMENTS = ("programmable", "hybrid", "reversed")


#: IEC 60034-1's usual S3 cyclic duration factors (named as typical, not enforced). [%]
TYPICAL_S3_FACTORS = (15, 25, 40, 60)


def parse_duty(text, field: str = "duty") -> float:
    """The cyclic duration factor [-] of an IEC 60034-1 duty written ``S1`` (continuous,
    1.0) or ``S3:<factor>%`` (intermittent periodic, e.g. ``S3:40%``; the ``%`` may be left
    out), the factor in (0, 100] % (the standard's usual 15, 25, 40 and 60 % are typical,
    others accepted).  ``field`` names the option in the :class:`InputError`."""
    want = (f"must be 'S1' or 'S3:<factor>%' with the factor in (0, 100] % (typical "
            f"{', '.join(f'{x}' for x in TYPICAL_S3_FACTORS)} %), e.g. 'S3:40%'")
    t = str(text).strip().upper().replace(" ", "")
    if t == "S1":
        return 1.0
    kind, sep, factor = t.partition(":")
    if kind != "S3" or not sep:
        raise InputError(field, text, want)
    try:
        pct = float(factor[:-1] if factor.endswith("%") else factor)
    except ValueError:
        raise InputError(field, text, want) from None
    if not (math.isfinite(pct) and 0.0 < pct <= 100.0):
        raise InputError(field, text, want)
    return pct / 100.0


def duty_text(duty_factor: float, duty_period: float) -> str:
    """``S1`` or ``S3 40 % of 600 s`` (what the stdout and the report state)."""
    if duty_factor >= 1.0:
        return "S1 (continuous)"
    return f"S3 {duty_factor * 100:.3g} % of {duty_period:.3g} s"


@dataclass(frozen=True)
class DriveSizingRules:
    """Rules of the drive sizing.

    Parameters
    ----------
    selection : SelectionRules
        Servo acceptance rules and the cost.
    flywheels : tuple of float
        Flywheel inertias tried on the constant-speed motor's shaft. [kg m^2]
    supply : {"mains", "inverter"}
        Of the induction motor.
    belt_efficiency : float
        Of the constant-speed motor's belt. [-]
    max_speed_fluctuation : float
        Largest (w_max - w_min) / w_mean of the constant-speed motor. [-]
    bus_capacitance : float
        Each drive's dc-bus capacitance. [F]
    rectifier_voltage, chopper_voltage : float
        V_0 and the braking-chopper threshold of the buses. [V]
    duty_factor : float
        Cyclic duration factor of the machine's duty (IEC 60034-1): 1 = S1 (runs
        continuously); < 1 = S3, running ``duty_factor * duty_period`` then standing.  The
        selection checks the S1 temperature (conservative); for S3 the chosen motors' peak
        winding temperature in the periodic S3 state is reported beside it. [-]
    duty_period : float
        S3 duty period (IEC: 10 min). [s]
    tooth_limits : ToothLimits
        Limits of the differential's tooth counts; the rig's basic ratio is checked against
        them (:mod:`hymac.drivetrain.ratio_limits`) and the verdict reported.
    max_following_error : float or None
        Largest peak following error at the servo shaft (after the first simulated cycle)
        the closed-loop confirmation accepts; None: reported, not judged. [rad]
    max_limited_share : float
        Largest share of the closed loop's samples at the current limit (velocity-loop
        samples) or at the voltage limit (current-loop samples) the confirmation accepts
        (the share above which the drive simulation warns, 1 %). [-]
    max_confirmation_runs : int
        Servo sets simulated down the ranking, over the whole walk of one motion x
        arrangement, before the sizing says no set is confirmed: each set is simulated at
        most once on its shaft and, when confirmed there, once in the whole machine
        (:func:`hymac.studies.machine_check.confirm_in_machine`); the re-sizings after a
        machine refusal share the budget (1 ... 50; a set without R and L costs no run). [-]
    """

    selection: SelectionRules = SelectionRules()
    flywheels: tuple = (0.0, 0.01, 0.03, 0.1)
    supply: str = "mains"
    belt_efficiency: float = 0.97
    max_speed_fluctuation: float = 0.05
    bus_capacitance: float = 470e-6
    rectifier_voltage: float = 540.0
    chopper_voltage: float = 780.0
    duty_factor: float = 1.0
    duty_period: float = 600.0
    tooth_limits: ToothLimits = ToothLimits()
    max_following_error: float | None = None
    max_limited_share: float = 0.01
    max_confirmation_runs: int = 30

    def __post_init__(self) -> None:
        if self.max_following_error is not None:
            positive("sizing.max_following_error", self.max_following_error, "rad")
        in_closed_interval("sizing.max_limited_share", self.max_limited_share, 0.0, 1.0)
        if (isinstance(self.max_confirmation_runs, bool)
                or not isinstance(self.max_confirmation_runs, int)
                or not 1 <= self.max_confirmation_runs <= 50):
            raise InputError("sizing.max_confirmation_runs", self.max_confirmation_runs,
                             "must be an integer in [1, 50]")
        in_open_interval("sizing.duty_factor", self.duty_factor, 0.0, 1.0 + 1e-12)
        positive("sizing.duty_period", self.duty_period, "s")
        if not self.flywheels or len(self.flywheels) > 50:
            raise InputError("sizing.flywheels", list(self.flywheels),
                             "must list 1 to 50 flywheel inertias")
        for f in self.flywheels:
            non_negative("sizing.flywheels", f, "kg m^2")
        if self.supply not in ("mains", "inverter"):
            raise InputError("sizing.supply", self.supply, "must be 'mains' or 'inverter'")
        in_open_interval("sizing.belt_efficiency", self.belt_efficiency, 0.0, 1.0 + 1e-12)
        positive("sizing.max_speed_fluctuation", self.max_speed_fluctuation)
        positive("sizing.bus_capacitance", self.bus_capacitance, "F")
        positive("sizing.rectifier_voltage", self.rectifier_voltage, "V")
        if not self.chopper_voltage > self.rectifier_voltage:
            raise InputError("sizing.chopper_voltage", self.chopper_voltage,
                             f"must exceed rectifier_voltage = {self.rectifier_voltage:g} V")

    @property
    def capacitor_energy(self) -> float:
        """C (V_ch^2 - V_0^2) / 2. [J]"""
        return 0.5 * self.bus_capacitance * (self.chopper_voltage ** 2 - self.rectifier_voltage ** 2)


@dataclass(frozen=True)
class ServoChoice:
    """The servo side of one arrangement: every combination and the chosen one.

    Attributes
    ----------
    load : ShaftLoad
    combinations : Combinations
    chosen : tuple or None
        (motor index, gear index): the best-ranked set that passes every check and the
        closed-loop confirmation; where no set is confirmed (or the confirmation was not
        run), the best-ranked passing set, ``confirmed`` saying which.
    optimal_ratio : float
        Inertia-matching reduction for the chosen motor (:func:`optimal_ratio`). [-]
    ranked : tuple or None
        The best-ranked set of the static checks (before the confirmation).
    attempts : tuple of dict
        The confirmation's walk down the ranking (:func:`confirm_servo`): each set tried,
        with its rank and the result.
    confirmed : bool or None
        True: ``chosen`` passed the closed loop; False: no set did; None: not run.
    shaft_runs : dict
        (motor index, gear index) -> record of every set simulated on the shaft in the
        walk so far (:func:`confirm_servo`).
    """

    load: ShaftLoad
    combinations: object
    chosen: tuple | None
    optimal_ratio: float | None
    ranked: tuple | None = None
    attempts: tuple = ()
    confirmed: bool | None = None
    shaft_runs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ConstantSpeedChoice:
    """The induction motor x flywheel table of one arrangement.

    Attributes
    ----------
    motor_names : tuple
    flywheels : tuple
    belt_ratio : ndarray, shape (I,)
    margin : dict of ndarray, shape (I, F)
    passed : ndarray of bool, shape (I, F)
    figures : dict of ndarray, shape (I, F)
    chosen : tuple or None
    responses : list of CyclicResponse
        One per motor (all flywheels).
    load_torque : ndarray
        On the constant-speed shaft (before the belt). [N m]
    speed : float
        The analysis' constant speed. [rad/s]
    """

    motor_names: tuple
    flywheels: tuple
    belt_ratio: np.ndarray
    margin: dict
    passed: np.ndarray
    figures: dict
    chosen: tuple | None
    responses: list
    load_torque: np.ndarray
    speed: float


@dataclass(frozen=True)
class ArrangementSizing:
    """Servo and constant-speed choices of one arrangement, their thermal histories, the
    energy flows (``bus``: a :class:`~hymac.drives.dc_bus.BusComparison` or None) and the
    chosen servo's closed-loop run (``closed_loop``: (CascadeResult, CascadeGains) or None);
    ``fixed`` the parts a re-sizing may reuse (:func:`size_arrangement`)."""

    servo: ServoChoice
    constant: ConstantSpeedChoice | None
    servo_thermal: object | None
    constant_thermal: object | None
    bus: object | None
    servo_power: np.ndarray | None
    constant_power: np.ndarray | None
    closed_loop: object | None = None
    duty: dict = field(default_factory=dict)
    fixed: object | None = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class DriveSizingResult:
    """Result of :func:`size_drives`: ``motions[name][arrangement]`` is an
    :class:`ArrangementSizing`; ``analyses[name]`` the :class:`MotionAnalysis`;
    ``machine_checks[name][arrangement]`` the whole-machine run of the chosen set
    (:func:`hymac.studies.machine_check.confirm_in_machine`; empty until it is run)."""

    rig: Rig
    catalogue: DriveCatalogue
    rules: DriveSizingRules
    analyses: dict = field(default_factory=dict)
    motions: dict = field(default_factory=dict)
    machine_checks: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """The content of ``summary.json``: ``catalogue_kind`` and ``catalogue_note`` the one
        statement about the catalogue, its kind from its entries' own flags and the kind
        each pick came from (:mod:`hymac.studies.catalogue_note`; no note for a sourced
        one), which stderr and the report make too."""
        out = {"rig": self.rig.name, "catalogue": self.catalogue.source,
               "catalogue_kind": catalogue_kind(self.catalogue),
               "cost": self.rules.selection.cost, "motions": {},
               "differential": check_basic_ratio(self.rig.differential.basic_ratio,
                                                 self.rules.tooth_limits).as_dict()}
        for name, arrs in self.motions.items():
            keyed = {a: arrangement_summary(self.catalogue, s, self.rules)
                     for a, s in arrs.items()}
            for a, check in self.machine_checks.get(name, {}).items():
                keyed[a]["machine_closed_loop"] = check
            out["motions"][name] = {"arrangements": keyed}
        note = catalogue_statement(out, self.catalogue)
        if note is not None:
            out["catalogue_note"] = note
        return out


def arrangement_summary(cat: DriveCatalogue, s: ArrangementSizing,
                        rules: DriveSizingRules) -> dict:
    """The ``summary.json`` entry of one sized arrangement (schema ``drive_size_arrangement``)."""
    c = s.servo.combinations
    d: dict = {"servo": {"combinations": int(c.passed.size), "passing": int(c.passed.sum())}}
    pick = s.servo.chosen or c.closest()
    m, g = int(pick[0]), int(pick[1])
    d["servo"]["chosen" if s.servo.chosen else "closest (none passes)"] = {
        "motor": c.servos[m], "gearbox": c.gears[g], "cost": float(c.cost[m, g]),
        "cost_unit": c.cost_unit,
        "margins": {k: float(c.margin[k][m, g]) for k in CHECKS},
        "required_margins": dict(c.required), "binding_check": c.binding(m, g),
        "figures": {k: float(v[m, g]) for k, v in c.figures.items()},
        "assumed": list(cat.servos[m].assumed), "source": cat.servos[m].source,
        "inertia_matching_ratio": s.servo.optimal_ratio}
    if s.constant is not None:
        k = s.constant
        pick = k.chosen
        d["constant_speed_motor"] = {"speed_rad_s": k.speed,
                                     "passing": int(k.passed.sum()),
                                     "combinations": int(k.passed.size)}
        if pick is None and k.passed.size:
            worst = np.min(np.stack(list(k.margin.values())), axis=0)
            pick = np.unravel_index(int(np.argmax(worst)), worst.shape)
            label = "closest (none passes)"
        else:
            label = "chosen"
        if pick is not None:
            i, f = int(pick[0]), int(pick[1])
            d["constant_speed_motor"][label] = {
                "motor": k.motor_names[i], "flywheel_kg_m2": float(k.flywheels[f]),
                "belt_ratio": float(k.belt_ratio[i]),
                "margins": {n: float(v[i, f]) for n, v in k.margin.items()},
                "figures": {n: float(v[i, f]) for n, v in k.figures.items()},
                "assumed": list(cat.inductions[i].assumed)}
    if s.bus is not None:
        b = s.bus
        v0, vch, cap = rules.rectifier_voltage, rules.chopper_voltage, rules.bus_capacitance
        d["energy_per_cycle"] = {
            "basis": "the inverse analysis' electrical power of each chosen motor over one "
                     "cycle (hymac.drives.dc_bus; not simulated)",
            "motors": {role: {"motoring_J": float(b.motoring_J[i]),
                              "regenerated_J": float(b.regenerated_J[i])}
                       for i, role in enumerate(("servo", "constant"))},
            "separate_drives": {role: b.separate[i].to_dict(v0, vch, cap)
                                for i, role in enumerate(("servo", "constant"))
                                if b.separate[i] is not None}}
        if b.shared is not None:
            d["energy_per_cycle"]["shared_bus"] = {
                **b.shared.to_dict(v0, vch, 2 * cap),
                "recirculated_J": float(b.recirculated_J),
                "resistor_saving_J": float(b.resistor_saving_J)}
        else:
            d["energy_per_cycle"]["notes"] = [
                f"the induction motor on the {rules.supply} exchanges its energy with the "
                "supply directly: no dc bus of its own and none shared with the servo drive "
                "(--supply inverter for a shared bus)"]
    if s.closed_loop is not None:
        r, gains = s.closed_loop
        ratio = ((DIRECT,) + tuple(cat.gearboxes))[g].ratio
        e = r.error_peak(s.servo.load.period)
        d["servo"]["closed_loop"] = {
            "following_error_motor_rad": e,
            "following_error_shaft_rad": e / ratio,
            "following_error_encoder_counts": e / (2 * math.pi / gains.counts),
            "voltage_limited_share": r.voltage_limited,
            "current_limited_share": r.current_limited,
            "gains": {"current_rate_Hz": gains.current_rate,
                      "velocity_rate_Hz": gains.velocity_rate,
                      "position_rate_Hz": gains.position_rate, "kp_i_V_per_A": gains.kp_i,
                      "ti_i_s": gains.ti_i, "kp_v_A_s_per_rad": gains.kp_v,
                      "ti_v_s": gains.ti_v, "kv_per_s": gains.kv,
                      "encoder_counts": gains.counts},
            "rules": "current: modulus optimum; velocity: symmetrical optimum; position: "
                     "K_v = 1/(4 T_sv); velocity and torque feed-forward"}
    elif s.servo.chosen is not None:
        m, _ = s.servo.chosen
        d["servo"]["closed_loop"] = {"not_run": (
            "no passing set is confirmed in the closed loop (confirmation.attempts)"
            if s.servo.confirmed is False else
            "the sizing ran without the closed-loop confirmation (thermal=False)")}
    if s.servo.ranked is not None:
        m, g = s.servo.ranked
        d["servo"]["confirmation"] = {
            "status": {True: "confirmed", False: "not confirmed", None: "not run"}[
                s.servo.confirmed],
            "ranked_first": {"motor": c.servos[m], "gearbox": c.gears[g],
                             "cost": float(c.cost[m, g])},
            "attempts": [dict(a) for a in s.servo.attempts],
            "criteria": "simulated under its drive's cascade (the entry gives R and L); "
                        "current- and voltage-limited shares <= max_limited_share; peak "
                        "following error at the shaft after the first cycle <= "
                        "max_following_error when set",
            "max_limited_share": rules.max_limited_share,
            "max_following_error_rad": rules.max_following_error}
    d["duty_type"] = dict(s.duty)
    if s.constant_thermal is not None and "constant_speed_motor" in d:
        h = s.constant_thermal
        d["constant_speed_motor"]["thermal"] = {
            "steady_winding_degC": h.steady_winding, "limit_degC": h.limit,
            "cycles": int(round(h.time[-1] / s.servo.load.period))}
    if s.servo_thermal is not None:
        d["servo"]["thermal"] = {"steady_winding_degC": s.servo_thermal.steady_winding,
                                 "limit_degC": s.servo_thermal.limit,
                                 "cycles": int(round(s.servo_thermal.time[-1] /
                                                     s.servo.load.period))}
    return d


#: The former private name (tests and callers of the slider-crank's sizing).
_arrangement_summary = arrangement_summary


def servo_load(req, rotor_inertia: float, load_inertia_max: float, period: float) -> ShaftLoad:
    """The shaft load of a servo requirement without the rig's rotor:
    ``T_L = T - J_s alpha`` (module docstring)."""
    return ShaftLoad(req.t, req.speed, req.acceleration,
                     req.torque - rotor_inertia * req.acceleration, load_inertia_max, period,
                     req.angle)


def servo_closed_loop(load: ShaftLoad, entry, gear, cycles: int = 2):
    """The chosen servo under its drive's cascade (:mod:`hymac.drives.cascade`, auto-tuned
    on the motor + gearbox inertia) following the motor angle ``i theta`` with the shaft
    load replayed through the gearbox; None when the catalogue gives no R and L.

    Returns
    -------
    (CascadeResult, gains) or None
    """
    from hymac.drives.cascade import auto_tune, simulate_cascade

    m = entry.motor
    if m.resistance <= 0 or m.inductance <= 0 or load.angle is None:
        return None
    j = m.inertia + gear.inertia
    tl = motor_torque(gear.ratio, gear.efficiency, 0.0, load.torque, load.speed, 0.0)
    gains = auto_tune(m, j)
    r = simulate_cascade(m, gains, j, load.t - load.t[0], gear.ratio * load.angle,
                         gear.ratio * load.speed, gear.ratio * load.acceleration, tl,
                         cycles * load.period)
    return r, gains


NOT_CONFIRMABLE = "no R/L in its datasheet: closed loop not confirmable"


def skip_unconfirmable(entry, m: int, rec: dict, skipped: dict, attempts: list) -> bool:
    """Whether the set of servo ``entry`` (motor index ``m``) cannot be simulated: its
    entry gives no winding R and L (none is invented).  Such a set costs no run and is
    listed once per motor: the first as ``rec`` with ``result`` :data:`NOT_CONFIRMABLE`
    and ``sets_skipped`` 1 (appended to ``attempts``, kept in ``skipped[m]``), each later
    one counted in that record's ``sets_skipped``.  The skip of :func:`confirm_servo` and
    of the two-input machine's ac walk (:mod:`hymac.studies.two_input_drive_sizing`)."""
    if entry.motor.resistance > 0 and entry.motor.inductance > 0:
        return False
    if m in skipped:
        skipped[m]["sets_skipped"] += 1
    else:
        rec.update(result=NOT_CONFIRMABLE, sets_skipped=1)
        skipped[m] = rec
        attempts.append(rec)
    return True


def confirmation_failures(current_share: float, voltage_share: float,
                          following_error: float, rules: DriveSizingRules) -> list[str]:
    """The rules a closed-loop run breaks (empty: confirmed), in words.

    Parameters
    ----------
    current_share, voltage_share : float
        Shares of the run's samples at the current limit (velocity-loop samples) and at
        the voltage limit (current-loop samples), judged against ``max_limited_share``. [-]
    following_error : float
        Peak following error at the servo shaft after the first cycle, judged against
        ``max_following_error`` when that is set. [rad]
    rules : DriveSizingRules
        The sizing's rules.
    """
    share = rules.max_limited_share
    fails = [f"at its {what} limit {v * 100:.3g} % of the samples (rule <= "
             f"{share * 100:.3g} %)" for what, v in (("current", current_share),
                                                  ("voltage", voltage_share))
             if v > share]
    if rules.max_following_error is not None and not following_error <= rules.max_following_error:
        fails.append(f"following error {following_error:.3g} rad > "
                     f"{rules.max_following_error:.3g} rad")
    return fails


def confirm_servo(load: ShaftLoad, combos, servos, gears, rules: DriveSizingRules,
                  excluded: dict | None = None, earlier: dict | None = None):
    """Walk the passing sets cheapest first (``combos.order``) and run each under its
    drive's cascade (:func:`servo_closed_loop`) until one is confirmed.

    A set is confirmed when its closed loop ran (the entry gives R and L: without them no
    current loop can be simulated, and none is invented), at most ``max_limited_share`` of
    its samples sat at the current or the voltage limit (else the torque the static checks
    granted was not delivered), and, when ``max_following_error`` is set, its peak
    following error at the servo shaft after the first cycle is within it.  Sets without
    R and L cost no run and are listed once per motor.

    ``excluded`` ((motor index, gear index) -> reason) and ``earlier`` ((motor index, gear
    index) -> record of its shaft run) carry a walk over re-sizings
    (:func:`hymac.studies.machine_check.confirm_in_machine`): a set in ``excluded`` (the
    whole machine refused it) is listed with its reason, a set in ``earlier`` with the
    result of its earlier run, neither is simulated again.  The walk's budget is one:
    at most ``max_confirmation_runs`` sets are simulated on the shaft over the whole walk,
    the sets of ``earlier`` and ``excluded`` counted.

    Returns
    -------
    attempts : tuple of dict
        ``rank`` (1 = cheapest passing set), ``motor``, ``gearbox``, ``cost``, ``result``
        (``"confirmed"``, :data:`NOT_CONFIRMABLE` or ``"not confirmed: ..."``) and, for a
        simulated set, its figures; a skipped motor's ``sets_skipped``.
    found : tuple or None
        (motor index, gear index) of the confirmed set.
    loop : (CascadeResult, CascadeGains) or None
        Its closed-loop run.
    runs : dict
        (motor index, gear index) -> record of every set simulated on the shaft in the walk
        (``earlier`` and this call's runs): the ``earlier`` of the next re-sizing.
    """
    excluded, runs = dict(excluded or {}), dict(earlier or {})
    spent = len(set(runs) | set(excluded))
    attempts, skipped = [], {}
    for rank, (m, g) in enumerate(combos.order, 1):
        m, g = int(m), int(g)
        entry, gear = servos[m], gears[g]
        rec = {"rank": rank, "motor": entry.name, "gearbox": gear.name,
               "cost": float(combos.cost[m, g])}
        if (m, g) in excluded:
            attempts.append({**runs.get((m, g), {}), **rec, "result": excluded[(m, g)]})
            continue
        if (m, g) in runs:
            attempts.append({**runs[(m, g)], **rec})
            continue
        if skip_unconfirmable(entry, m, rec, skipped, attempts):
            continue
        if load.angle is None:
            rec["result"] = "not confirmed: the load has no angle to follow"
            attempts.append(rec)
            break
        if spent >= rules.max_confirmation_runs:
            attempts.append({**rec, "result": f"not tried: {spent} sets simulated "
                             "(max_confirmation_runs) confirmed none"})
            break
        spent += 1
        r, gains = servo_closed_loop(load, entry, gear)
        e = r.error_peak(load.period) / gear.ratio
        rec.update(following_error_shaft_rad=e, current_limited_share=r.current_limited,
                   voltage_limited_share=r.voltage_limited)
        fails = confirmation_failures(r.current_limited, r.voltage_limited, e, rules)
        rec["result"] = "not confirmed: " + "; ".join(fails) if fails else "confirmed"
        attempts.append(rec)
        runs[(m, g)] = {k: v for k, v in rec.items() if k != "rank"}
        if not fails:
            return tuple(attempts), (m, g), (r, gains), runs
    return tuple(attempts), None, None, runs


def servo_operation(load: ShaftLoad, entry, gear):
    """Motor speed, torque and electrical power of one combination over the cycle
    (:mod:`hymac.drives.selection` docstring). [rad/s], [N m], [W]"""
    m = entry.motor
    wm = gear.ratio * load.speed
    tm = motor_torque(gear.ratio, gear.efficiency, m.inertia + gear.inertia, load.torque,
                      load.speed, load.acceleration)
    p = tm * wm + m.copper_loss(tm) + m.speed_loss(wm)
    return wm, tm, p


def _servo_losses(entry, tm, wm):
    """Cycle-mean copper loss at 20 degC and speed loss in the network's scale
    (:mod:`hymac.drives.selection`). [W]"""
    m, net = entry.motor, entry.thermal
    i2 = float(np.mean(tm * tm)) / m.torque_constant ** 2
    p20 = entry.rated_loss * i2 / m.stall_current ** 2
    hot = 1.0 + net.alpha * (net.limit - 20.0)
    frac = float(np.mean((np.abs(wm) / m.rated_speed) ** m.iron_loss_exponent))
    pfe = entry.rated_loss * hot * (1.0 - (m.rated_current / m.stall_current) ** 2) * frac
    return p20, pfe


def _servo_thermal(entry, tm, wm, period):
    net = entry.thermal
    p20, pfe = _servo_losses(entry, tm, wm)
    n = min(cycles_to_steady_state(net, period, 0.99), 200_000)
    return simulate_cycles(net, p20, pfe, period, max(n, 1))


def _constant_side(cat: DriveCatalogue, tl, speed: float, period: float,
                   rules: DriveSizingRules, shaft_inertia: float = 0.0
                   ) -> ConstantSpeedChoice | None:
    """The induction motor x flywheel table for the shaft torque ``tl`` [N m] at the
    constant ``speed`` [rad/s]; ``shaft_inertia`` [kg m^2] turns with the shaft besides the
    motor and its flywheel (on the motor: / belt ratio^2; the slider-crank's: none)."""
    if not cat.inductions:
        return None
    flyw = tuple(float(f) for f in rules.flywheels)
    names, ratios, resp = [], [], []
    nm, nf = len(cat.inductions), len(flyw)
    margin = {k: np.full((nm, nf), -np.inf) for k in
              ("breakdown", "rms_current", "fluctuation", "winding_temp")}
    figs = {k: np.full((nm, nf), np.nan) for k in
            ("torque_peak", "current_rms", "fluctuation", "winding_temperature", "mean_speed")}
    tm_margin = rules.selection.torque_margin
    for i, e in enumerate(cat.inductions):
        m = e.motor
        names.append(e.name)
        ratio = m.rated_speed / speed
        ok = True
        for _ in range(4):       # belt ratio that puts the steady speed on the analysis' speed
            t_mean = float(np.mean(motor_torque(ratio, rules.belt_efficiency, 0.0, tl, speed, 0.0)))
            if abs(t_mean) >= m.breakdown_torque:
                ok = False
                break
            ratio = float(m.speed_at(t_mean)) / speed
        if ok:       # the mean load at the last ratio, too, below the breakdown torque
            t_mean = float(np.mean(motor_torque(ratio, rules.belt_efficiency, 0.0, tl, speed, 0.0)))
            ok = abs(t_mean) < m.breakdown_torque
        ratios.append(ratio)
        if not ok:
            resp.append(None)
            continue
        load = motor_torque(ratio, rules.belt_efficiency, 0.0, tl, speed, 0.0)
        r = cyclic_response(m, load, period, flywheel=np.array(flyw) + shaft_inertia / ratio ** 2,
                            supply=rules.supply)
        resp.append(r)
        pk = r.torque_peak
        figs["torque_peak"][i] = pk
        figs["current_rms"][i] = r.current_rms
        figs["fluctuation"][i] = r.fluctuation
        figs["mean_speed"][i] = r.mean_speed
        with np.errstate(divide="ignore"):
            margin["breakdown"][i] = m.breakdown_torque / pk - 1.0
            margin["rms_current"][i] = m.rated_current / r.current_rms - 1.0
            margin["fluctuation"][i] = rules.max_speed_fluctuation / r.fluctuation - 1.0
        loss_n = m.rated_power * (1.0 / m.efficiency - 1.0)
        tw, _ = steady_state(e.thermal, loss_n * (r.current_rms / m.rated_current) ** 2, 0.0)
        figs["winding_temperature"][i] = tw
        rise = tw - e.thermal.ambient
        margin["winding_temp"][i] = (e.thermal.limit - e.thermal.ambient) / rise - 1.0
    need = {"breakdown": tm_margin, "rms_current": rules.selection.rms_margin,
            "fluctuation": 0.0, "winding_temp": rules.selection.temperature_margin}
    passed = np.ones((nm, nf), bool)
    for k, v in margin.items():
        passed &= v >= need[k] - 1e-12
    order = _constant_ranking(cat, passed, flyw, rules)
    return ConstantSpeedChoice(tuple(names), flyw, np.array(ratios), margin, passed, figs,
                               order[0] if order else None, resp, tl, speed)


def _constant_ranking(cat: DriveCatalogue, passed, flyw, rules: DriveSizingRules) -> tuple:
    if not passed.any():
        return ()
    if rules.selection.cost == "price" and all(e.price is not None for e in cat.inductions):
        cost = np.array([e.price for e in cat.inductions])
    else:
        cost = np.array([e.rated_power for e in cat.inductions])
    cand = np.argwhere(passed)
    keys = np.lexsort((np.array(flyw)[cand[:, 1]], cost[cand[:, 0]]))
    return tuple(tuple(int(x) for x in cand[k]) for k in keys)


def constant_order(cat: DriveCatalogue, k: ConstantSpeedChoice,
                   rules: DriveSizingRules) -> tuple:
    """The passing (motor index, flywheel index) pairs of ``k``, cheapest motor first
    (``rated_power`` or ``price`` as ``rules.selection.cost``), then the smallest flywheel:
    ``k.chosen`` is the first.  The order in which the two-input machine's ac walk tries
    the constant-speed side (:mod:`hymac.studies.two_input_drive_sizing`)."""
    return _constant_ranking(cat, k.passed, k.flywheels, rules)


@dataclass(frozen=True)
class _FixedParts:
    """The parts of an arrangement's sizing that do not depend on the servo set chosen
    (:func:`size_arrangement`'s ``reuse``)."""

    thermal: bool
    load: ShaftLoad
    combos: object
    constant: ConstantSpeedChoice | None
    constant_thermal: object | None
    constant_power: np.ndarray | None
    constant_loss: float | None
    constant_index: int | None


def _fixed_parts(rig: Rig, analysis: MotionAnalysis, arrangement: str, cat: DriveCatalogue,
                 rules: DriveSizingRules, thermal: bool) -> _FixedParts:
    res = analysis.arrangements[arrangement]
    c = res.coupling
    js = rig.servo_motor.inertia
    jl = float(np.max(load_inertia(analysis.inertia, c.k_servo, c.inertia_servo, js)))
    load = servo_load(res.servo, js, jl, analysis.period)
    creq = res.constant_speed_motor
    return fixed_parts(load, cat, rules, thermal, None if creq is None else creq.torque,
                       res.constant_speed)


def fixed_parts(load: ShaftLoad, cat: DriveCatalogue, rules: DriveSizingRules, thermal: bool,
                constant_torque=None, constant_speed: float | None = None,
                shaft_inertia: float = 0.0) -> _FixedParts:
    """The parts of a sizing that do not depend on the servo set chosen, from the servo's
    shaft load and the constant-speed shaft's torque ``constant_torque`` [N m] at
    ``constant_speed`` [rad/s] (None: no constant-speed motor), ``shaft_inertia`` [kg m^2]
    on that shaft besides the motor (:func:`_constant_side`): every servo combination's
    static checks, the induction motor x flywheel choice, its electrical power and
    heating.  Shared by the slider-crank's sizing and the two-input machine's
    (:mod:`hymac.studies.two_input_drive_sizing`)."""
    analysis_period = load.period
    sel = SelectionRules(**{**rules.selection.__dict__,
                            "capacitor_energy": rules.capacitor_energy})
    combos = check_combinations(load, cat.servos, (DIRECT,) + tuple(cat.gearboxes), sel)
    const = c_th = c_pow = c_loss = c_index = None
    if constant_torque is not None:
        const = _constant_side(cat, np.asarray(constant_torque, float), constant_speed,
                               analysis_period, rules, shaft_inertia)
        if const is not None and const.passed.size:
            c_th, c_pow, c_loss, c_index = _constant_parts(cat, const, thermal,
                                                           analysis_period)
    return _FixedParts(thermal, load, combos, const, c_th, c_pow, c_loss, c_index)


def _constant_parts(cat: DriveCatalogue, const: ConstantSpeedChoice, thermal: bool,
                    period: float):
    """Heating, electrical power [W], mean loss [W] and motor index of ``const.chosen``
    (None: the pair closest to passing)."""
    c_th = c_pow = c_loss = None
    pk = const.chosen
    if pk is None:
        worst = np.min(np.stack(list(const.margin.values())), axis=0)
        pk = np.unravel_index(int(np.argmax(worst)), worst.shape)
    i, f = int(pk[0]), int(pk[1])
    r = const.responses[i]
    if r is not None:
        e = cat.inductions[i]
        m = e.motor
        w_i = r.speed[f] if r.speed.ndim > 1 else r.speed
        t_i = r.torque[f] if r.torque.ndim > 1 else r.torque
        cur = r.current[f] if r.current.ndim > 1 else r.current
        loss_n = m.rated_power * (1.0 / m.efficiency - 1.0)
        c_pow = t_i * w_i + loss_n * (cur / m.rated_current) ** 2
        c_loss = loss_n * (float(np.sqrt(np.mean(cur ** 2))) / m.rated_current) ** 2
        if thermal:
            n = min(cycles_to_steady_state(e.thermal, period, 0.99), 200_000)
            c_th = simulate_cycles(e.thermal, c_loss, 0.0, period, max(n, 1))
    return c_th, c_pow, c_loss, i


def with_constant(fixed: _FixedParts, cat: DriveCatalogue, pick: tuple) -> _FixedParts:
    """``fixed`` with the passing induction motor x flywheel ``pick`` (motor index,
    flywheel index) as the constant-speed choice, its heating, power and loss recomputed
    (the servo's parts kept): the two-input walk's next constant-speed pick."""
    if fixed.constant is None or not fixed.constant.passed[pick]:
        raise ValueError(f"{pick} is not a passing induction motor x flywheel")
    const = dataclasses.replace(fixed.constant, chosen=(int(pick[0]), int(pick[1])))
    c_th, c_pow, c_loss, c_index = _constant_parts(cat, const, fixed.thermal,
                                                   fixed.load.period)
    return dataclasses.replace(fixed, constant=const, constant_thermal=c_th,
                               constant_power=c_pow, constant_loss=c_loss,
                               constant_index=c_index)


def size_arrangement(rig: Rig, analysis: MotionAnalysis, arrangement: str,
                     cat: DriveCatalogue, rules: DriveSizingRules,
                     thermal: bool = True, excluded: dict | None = None,
                     earlier: dict | None = None,
                     reuse: ArrangementSizing | None = None) -> ArrangementSizing:
    """Size one arrangement of one analysed motion (module docstring).  ``thermal`` False
    skips the thermal histories and the closed-loop run (the checks stay complete).
    ``excluded`` maps (motor index, gear index) to the reason a set may not be chosen (the
    whole machine refused it, :func:`hymac.studies.machine_check.confirm_in_machine`) and
    ``earlier`` to the record of its shaft run earlier in the walk (``servo.shaft_runs`` of
    the previous sizing): the confirmation lists them without a run, counts them against
    the walk's one ``max_confirmation_runs`` budget and goes on down the ranking
    (:func:`confirm_servo`).  ``reuse``, an earlier sizing of the same motion, arrangement,
    catalogue and rules, lends the parts that do not depend on which servo set is chosen
    (the static checks of every combination, the constant-speed side and its heating), so
    a re-sizing computes only the confirmation and the chosen set's figures."""
    fixed = reuse.fixed if reuse is not None else None
    if fixed is None or fixed.thermal != thermal:
        fixed = _fixed_parts(rig, analysis, arrangement, cat, rules, thermal)
    return size_with_parts(fixed, cat, rules, thermal, excluded, earlier)


def size_with_parts(fixed: _FixedParts, cat: DriveCatalogue, rules: DriveSizingRules,
                    thermal: bool = True, excluded: dict | None = None,
                    earlier: dict | None = None, confirm=None) -> ArrangementSizing:
    """The sizing of :func:`size_arrangement` from its :func:`fixed_parts`: the
    confirmation walk, the chosen set's figures, heating, buses and duty.  ``confirm``
    replaces :func:`confirm_servo` (same arguments and returns; the two-input machine's
    confirms in its ac simulation, :mod:`hymac.studies.two_input_drive_sizing`)."""
    confirm = confirm_servo if confirm is None else confirm
    load, combos = fixed.load, fixed.combos
    period = load.period
    gears = (DIRECT,) + tuple(cat.gearboxes)
    ranked = chosen = combos.best()
    attempts, confirmed, loop, shaft_runs = (), None, None, {}
    if thermal and ranked is not None:
        attempts, found, loop, shaft_runs = confirm(load, combos, cat.servos, gears,
                                                    rules, excluded, earlier)
        confirmed = found is not None
        chosen = found if confirmed else ranked
    s_th = None
    pick = chosen or combos.closest()
    entry, gear = cat.servos[int(pick[0])], gears[int(pick[1])]
    a_rms = float(np.sqrt(np.mean(load.acceleration ** 2)))
    tl_rms = float(np.sqrt(np.mean(load.torque ** 2)))
    opt = optimal_ratio(tl_rms, a_rms, entry.motor.inertia + gear.inertia)
    wm, tm, s_pow = servo_operation(load, entry, gear)
    if thermal:
        s_th = _servo_thermal(entry, tm, wm, period)
    const, c_th, c_pow = fixed.constant, fixed.constant_thermal, fixed.constant_power
    c_loss, c_index = fixed.constant_loss, fixed.constant_index
    bus = None
    if c_pow is not None:
        # the induction motor on the mains has no dc bus and shares none with the servo
        # drive (the rule of hymac.simulation.drive_energy)
        bus = compare_buses([s_pow, c_pow], period,
                            [rules.bus_capacitance, rules.bus_capacitance],
                            rules.rectifier_voltage, rules.chopper_voltage,
                            on_drive=(True, rules.supply == "inverter"))
    duty = {"type": "S1" if rules.duty_factor >= 1.0 else "S3",
            "duty_factor": rules.duty_factor, "duty_period_s": rules.duty_period}
    if thermal and rules.duty_factor < 1.0:
        net = entry.thermal
        p20, pfe = _servo_losses(entry, tm, wm)
        # resistance at the S1 steady temperature (an upper bound of the S3 temperatures)
        hot = 1.0 + net.alpha * (s_th.steady_winding - 20.0)
        duty["servo_peak_winding_degC"] = net.ambient + s3_peak_rise(
            net, (p20 * hot, pfe), rules.duty_factor, rules.duty_period)
        if c_th is not None:
            e = cat.inductions[c_index]
            duty["constant_peak_winding_degC"] = e.thermal.ambient + s3_peak_rise(
                e.thermal, (c_loss, 0.0), rules.duty_factor, rules.duty_period)
    return ArrangementSizing(ServoChoice(load, combos, chosen, opt, ranked, attempts,
                                         confirmed, shaft_runs), const, s_th, c_th, bus,
                             s_pow, c_pow, loop, duty, fixed)


def size_drives(rig: Rig, catalogue: DriveCatalogue, motions: Sequence[str] | None = None,
                rules: DriveSizingRules = DriveSizingRules(), points: int | None = None,
                thermal: bool = True, analyses: dict | None = None) -> DriveSizingResult:
    """Analyse every motion (default: all of the rig's) and size its programmable, hybrid
    and reversed arrangements against ``catalogue``.

    ``analyses`` (motion -> :class:`MotionAnalysis`) skips the analysis (benchmarks)."""
    if not catalogue.servos:
        raise InputError("catalogue", catalogue.source, "has no [[servo]] entries to size")
    names = list(rig.motions) if motions is None else list(motions)
    out, an = {}, {}
    for n in names:
        if n not in rig.motions:
            raise InputError("motion", n, f"must be one of {', '.join(rig.motions)}")
        m = analyses[n] if analyses and n in analyses else analyse_motion(
            rig, rig.motions[n], arrangements=list(ARRANGEMENTS), points=points,
            step_study=False)
        an[n] = m
        out[n] = {a: size_arrangement(rig, m, a, catalogue, rules, thermal)
                  for a in ARRANGEMENTS if a in m.arrangements}
    return DriveSizingResult(rig, catalogue, rules, an, out)
