"""Energy and dc-bus balance of the last period of a drive-machine run
(:mod:`hymac.simulation.drive_machine`): each motor's motoring and regenerated energy, its
losses, and the drives' dc buses (:mod:`hymac.drives.dc_bus`), separate and shared.

Electrical power of each motor on the run's logging intervals (the position-loop period,
0.5 ms by default) as interval means of its energy quadrature, so that the intervals' energies
sum exactly to the quadrature's (no sampling error in the balance)::

    p_k = (E_el(t_k+1) - E_el(t_k)) / (t_k+1 - t_k)

with ``E_el`` the PMSM's ``int 3/2 (v_q i_q + v_d i_d) dt``, the dc motors' ``int v I dt``
and the induction motor's air-gap energy plus the stator-side losses the dynamic model does
not carry (:mod:`hymac.simulation.drive_thermal`).  Each motor's mechanical energy is what
is left: ``E_mech = E_el - E_cu - E_fe (- E_rotor - E_stator) - Delta W_mag``.

Supplies: a PMSM drive and an induction motor on an inverter sit on a drive's dc bus (diode
rectifier at ``V_0``, capacitor ``C``, braking chopper at ``V_ch = chopper_ratio V_0``; eq.
(B) of :mod:`hymac.drives.dc_bus` in its periodic state); the induction motor on the mains,
the thesis' dc shunt motor on its supply and the thesis' PD servo on its amplifier exchange
their energy with the supply directly (reported, no bus).  ``V_0`` is the PMSM's bus voltage
and ``sqrt 2`` times the induction motor's rated line voltage (a six-pulse rectifier with
capacitor, no load).  With separate drives each bus runs on its motor's power; with both
motors on drives a shared bus (the servo's ``V_0``, the two capacitances) runs on their sum,
and the energy passed directly from the regenerating to the motoring motor is the
recirculated energy.  The bus voltage the current loop sees stays the nominal one (a higher
bus only widens the voltage limit).

Closure (:attr:`DriveEnergy.closure_J`), for each bus arrangement::

    E_supplied - E_resistor = W_load + E_friction + sum(E_cu + E_fe + E_rotor + E_stator)
                              + E_mm + Delta(T + W_mag) + Delta E_capacitor              (C)

``E_mm`` the PMSM's constant mismatch (back-EMF power from Ke less shaft power from Kt,
:mod:`hymac.drives.pmsm`; zero when Kt = sqrt 3 Ke, signed, it heats nothing).

``E_supplied`` the rectifiers' energy plus the direct supplies' net energy; the bus's cycle is
periodic (``Delta E_capacitor = 0`` to 1e-12 of its clamp energy), so (C) closes to the
integrator's error of the run's own energy balance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hymac._validate import positive
from hymac.drives.dc_bus import BusCycle, bus_cycle, bus_flows, recirculated_energy
from hymac.errors import InputError
from hymac.results.energy_words import ELECTRICAL, MECHANICAL
from hymac.simulation import drive_kernel as K
from hymac.simulation.drive_thermal import stator_side_loss

__all__ = ["BusSpec", "MotorEnergy", "DriveEnergy", "PERIODIC_SHARE", "ENERGIES",
           "drive_energy", "energy_columns",
           "induction_energy", "rectifier_voltages", "bus_balance"]


@dataclass(frozen=True)
class BusSpec:
    """The drives' dc buses.

    Parameters
    ----------
    capacitance : float
        Each drive's bus capacitance (a shared bus has the sum). [F]
    chopper_ratio : float
        Braking-chopper threshold over the rectifier voltage, V_ch / V_0 (default the
        sizing's 780 V / 540 V). [-]
    """

    capacitance: float = 470e-6
    chopper_ratio: float = 780.0 / 540.0

    def __post_init__(self) -> None:
        positive("bus.capacitance", self.capacitance, "F")
        if self.capacitance > 1.0:
            raise InputError("bus.capacitance", self.capacitance, "must be at most 1 F")
        if not (math.isfinite(self.chopper_ratio) and 1.0 < self.chopper_ratio <= 3.0):
            raise InputError("bus.chopper_ratio", self.chopper_ratio, "must be in (1, 3]")


@dataclass(frozen=True)
class MotorEnergy:
    """One motor's energy over the last period.

    Attributes
    ----------
    motor : str
    supply : {"drive", "mains", "supply"}
        A drive's dc bus, the mains directly, or the thesis' fixed supply / amplifier.
    power : ndarray
        Interval-mean electrical power (module docstring). [W]
    copper_J, iron_J, rotor_J, stator_J : float
        Winding copper loss (dc motors: armature; PMSM: stator), PMSM iron loss, induction
        rotor slip loss, induction stator-side losses. [J]
    magnetic_change_J : float
        Change of the motor's winding energy over the period. [J]
    mismatch_J : float
        PMSM: back-EMF energy less shaft energy, ``int 3/2 w_e (psi - psi_T) i_q dt``, from
        the datasheet's Ke and Kt not obeying Kt = sqrt 3 Ke (:mod:`hymac.drives.pmsm`):
        signed, no heat, stated beside the losses so that the balance closes. [J]
    """

    motor: str
    supply: str
    power: np.ndarray
    copper_J: float = 0.0
    iron_J: float = 0.0
    rotor_J: float = 0.0
    stator_J: float = 0.0
    magnetic_change_J: float = 0.0
    dt: float = 0.0
    mismatch_J: float = 0.0

    @property
    def electrical_J(self) -> float:
        """Net electrical energy drawn. [J]"""
        return float(np.sum(self.power) * self.dt)

    @property
    def motoring_J(self) -> float:
        """int max(p, 0) dt. [J]"""
        return float(np.sum(np.clip(self.power, 0.0, None)) * self.dt)

    @property
    def regenerated_J(self) -> float:
        """int max(-p, 0) dt (positive). [J]"""
        return float(np.sum(np.clip(-self.power, 0.0, None)) * self.dt)

    @property
    def losses_J(self) -> float:
        return self.copper_J + self.iron_J + self.rotor_J + self.stator_J

    @property
    def mechanical_J(self) -> float:
        """Shaft work delivered: E_el - losses - mismatch - Delta W_mag. [J]"""
        return self.electrical_J - self.losses_J - self.mismatch_J - self.magnetic_change_J

    def to_dict(self) -> dict:
        return {"motor": self.motor, "supply": self.supply, "electrical_J": self.electrical_J,
                "motoring_J": self.motoring_J, "regenerated_J": self.regenerated_J,
                "mechanical_J": self.mechanical_J, "copper_J": self.copper_J,
                "iron_J": self.iron_J, "rotor_J": self.rotor_J, "stator_J": self.stator_J,
                "magnetic_change_J": self.magnetic_change_J,
                "constant_mismatch_J": self.mismatch_J,
                "peak_motoring_W": float(max(np.max(self.power), 0.0)),
                "peak_regenerating_W": float(max(-np.min(self.power), 0.0))}


#: What each energy of a motor in ``energy_per_cycle`` is (its ``energies``).
ENERGIES = (f"motoring_J, regenerated_J, electrical_J and the peak powers: {ELECTRICAL}, the "
            f"interval means of the motor's electrical power; mechanical_J: {MECHANICAL}, "
            "electrical less the losses, the Kt/Ke mismatch and the change of winding energy")


#: The periodic state's limit (:attr:`DriveEnergy.periodic`, one rule for every run and
#: for ``hymac two-input-size``'s confirmation): the kinetic energy's change over one cycle
#: of the machine, over the energy turned over. [-]
PERIODIC_SHARE = 0.01


@dataclass(frozen=True)
class DriveEnergy:
    """Energy and bus balance of the last period of a run (module docstring).

    Attributes
    ----------
    time : ndarray
        Start of each interval from the start of the period. [s]
    dt : float
        Interval. [s]
    motors : dict
        ``"servo"``, ``"constant"`` -> :class:`MotorEnergy`.
    separate : dict
        Side -> :class:`~hymac.drives.dc_bus.BusCycle` of each motor on a drive.
    shared : BusCycle or None
        Both motors on one bus (when both are on drives).
    recirculated_J : float or None
    rectifier_voltage : dict
        Side (and ``"shared"``) -> V_0. [V]
    spec : BusSpec
    load_work_J, friction_J, kinetic_change_J : float
        Process work, friction loss and the change of kinetic energy. [J]
    notes : tuple of str
    potential_change_J : float
        Change of the linkage's potential energy (gravity; the two-input machine's
        :func:`hymac.simulation.two_input_ac.energy_balance`; 0 for the slider-crank). [J]
    turn_kinetic_change_J : float or None
        The change of kinetic energy over the last turn of the constant-speed crank, between
        two instants at the same crank angle (the two-input ac run,
        :func:`hymac.simulation.two_input_ac_energy.turn_kinetic_change`: its induction
        motor slips, so the crank's turn is not the design period and the periodic state
        repeats per turn); None: the period is the machine's cycle (the slider-crank's
        runs, whose records are the crank's turns) or the record holds no whole turn. [J]
    obtained : str
        The span the figures cover (summary.json ``energy_per_cycle.obtained``).
    record : tuple or None
        ``(t, y)``: the two-input ac run's energy-grid state rows ``y`` (the cumulative
        energies included) at their times ``t`` on the run's clock, the period's end
        included (:func:`hymac.simulation.two_input_ac_energy.turn_drive_results` cuts the
        crank's turn from them); None for the others. [s, state]
    """

    time: np.ndarray
    dt: float
    motors: dict
    separate: dict
    shared: BusCycle | None
    recirculated_J: float | None
    rectifier_voltage: dict
    spec: BusSpec
    load_work_J: float
    friction_J: float
    kinetic_change_J: float
    notes: tuple = field(default_factory=tuple)
    potential_change_J: float = 0.0
    turn_kinetic_change_J: float | None = None
    obtained: str = "the last design period"
    record: tuple | None = field(default=None, repr=False, compare=False)

    @property
    def duration(self) -> float:
        return self.dt * self.time.size

    @property
    def turnover_J(self) -> float:
        """Energy turned over by the motors in the period, sum of motoring + regenerated. [J]"""
        return sum(m.motoring_J + m.regenerated_J for m in self.motors.values())

    @property
    def periodicity_change_J(self) -> float:
        """The kinetic energy's change over one cycle of the machine: over the crank's last
        turn where known (:attr:`turn_kinetic_change_J`), else over the period. [J]"""
        return (self.kinetic_change_J if self.turn_kinetic_change_J is None
                else self.turn_kinetic_change_J)

    @property
    def periodicity_basis(self) -> str:
        """What :attr:`periodicity_change_J` is taken over, in words."""
        return ("the design period" if self.turn_kinetic_change_J is None else
                "the last crank turn (at equal crank angles)")

    @property
    def periodic(self) -> bool:
        """The run is (nearly) periodic: its kinetic energy changed by at most
        :data:`PERIODIC_SHARE` of the period's energy turned over in one cycle of the
        machine (:attr:`periodicity_change_J`; else the figures are those of a
        transient)."""
        return abs(self.periodicity_change_J) <= PERIODIC_SHARE * max(self.turnover_J, 1e-300)

    def _out(self) -> float:
        return (self.load_work_J + self.friction_J + self.kinetic_change_J
                + self.potential_change_J + sum(m.losses_J + m.mismatch_J + m.magnetic_change_J
                      for m in self.motors.values()))

    def _direct(self) -> float:
        return sum(m.electrical_J for m in self.motors.values() if m.supply != "drive")

    @property
    def closure_J(self) -> dict:
        """Residual of eq. (C) for separate drives and (if any) the shared bus. [J]"""
        sep = (sum(float(b.mains_J) - float(b.resistor_J) for b in self.separate.values())
               + self._direct() - self._out())
        out = {"separate": sep}
        if self.shared is not None:
            out["shared"] = (float(self.shared.mains_J) - float(self.shared.resistor_J)
                             + self._direct() - self._out())
        return out

    def voltage(self, cycle: BusCycle, v0: float, capacitance: float) -> np.ndarray:
        """Bus voltage on the intervals, V = sqrt(V_0^2 + 2 e / C). [V]"""
        return np.sqrt(v0 ** 2 + 2.0 * cycle.energy / capacitance)

    def to_dict(self) -> dict:
        """JSON-ready (summary.json ``energy_per_cycle``)."""
        def bus(b: BusCycle, v0: float, cap: float) -> dict:
            return {"rectifier_voltage_V": v0, "chopper_voltage_V": v0 * self.spec.chopper_ratio,
                    "capacitance_F": cap, "mains_J": float(b.mains_J),
                    "braking_resistor_J": float(b.resistor_J),
                    "braking_resistor_peak_W": float(b.resistor_peak_W),
                    "braking_resistor_average_W": float(b.resistor_average_W),
                    "resistor_needed": bool(b.needs_resistor),
                    "capacitor_swing_J": float(b.capacitor_swing_J),
                    "capacitor_limit_J": float(b.capacitor_limit_J),
                    "voltage_min_V": float(b.voltage_min), "voltage_max_V": float(b.voltage_max),
                    "voltage_ripple_V": float(b.voltage_ripple)}
        c = self.spec.capacitance
        d = {"obtained": self.obtained, "duration_s": self.duration, "interval_s": self.dt,
             "motors": {s: m.to_dict() for s, m in self.motors.items()},
             "load_work_J": self.load_work_J, "friction_J": self.friction_J,
             "kinetic_change_J": self.kinetic_change_J,
             **({"potential_change_J": self.potential_change_J}
                if self.potential_change_J != 0.0 else {}),
             "separate_drives": {s: bus(b, self.rectifier_voltage[s], c)
                                 for s, b in self.separate.items()},
             **({"turn_kinetic_change_J": self.turn_kinetic_change_J}
                if self.turn_kinetic_change_J is not None else {}),
             "closure_J": self.closure_J, "periodic": self.periodic,
             "turnover_J": self.turnover_J, "energies": ENERGIES, "notes": list(self.notes)}
        if self.shared is not None:
            d["shared_bus"] = {**bus(self.shared, self.rectifier_voltage["shared"],
                                     c * len(self.separate)),
                               "recirculated_J": float(self.recirculated_J),
                               "resistor_saving_J": float(sum(b.resistor_J for b in
                                                              self.separate.values())
                                                          - self.shared.resistor_J)}
        return d


def _supplies(m) -> dict:
    out = {"servo": "drive" if m.pmsm is not None else "supply"}
    if m.setup.plant.constant_present:
        out["constant"] = ("supply" if m.induction is None else
                           "drive" if m.constant_drive.supply == "inverter" else "mains")
    return out


def induction_energy(im, supply: str, air_gap_power, rotor_J: float, current, dt: float
                     ) -> MotorEnergy:
    """An induction motor's :class:`MotorEnergy` on the logging intervals: the simulated
    air-gap power ``air_gap_power`` (interval means) [W] plus the stator-side losses the slip
    model does not carry, ``P_s,N (I / I_N)^2`` with the stator current ``current`` [A RMS]
    at the interval ends (trapezoid; :func:`hymac.simulation.drive_thermal.stator_side_loss`),
    its rotor slip loss ``rotor_J`` [J] over the intervals of ``dt`` [s]."""
    i2 = np.asarray(current, float) ** 2
    ps = stator_side_loss(im) / im.rated_current ** 2 * 0.5 * (i2[1:] + i2[:-1])
    return MotorEnergy(im.name, supply, np.asarray(air_gap_power, float) + ps,
                       rotor_J=float(rotor_J), stator_J=float(np.sum(ps) * dt), dt=dt)


def rectifier_voltages(supplies: dict, pmsm, induction) -> dict:
    """Side -> ``V_0`` of each motor on a drive's dc bus (module docstring): the PMSM's bus
    voltage, ``sqrt 2`` times the induction motor's rated line voltage. [V]"""
    v0 = {}
    if supplies.get("servo") == "drive":
        v0["servo"] = pmsm.bus_voltage
    if supplies.get("constant") == "drive":
        v0["constant"] = math.sqrt(2.0) * induction.voltage
    return v0


def bus_balance(time, dt: float, motors: dict, v0: dict, spec: BusSpec, load_work_J: float,
                friction_J: float, kinetic_change_J: float, potential_change_J: float = 0.0,
                notes=()) -> DriveEnergy:
    """The dc buses of motors whose energy is known (module docstring): separate buses
    for the sides of ``v0`` (:func:`rectifier_voltages`), a shared one when both motors are
    on drives, and the balance (C) with the machine's ``load_work_J``, ``friction_J`` and
    changes of kinetic and potential energy [J] over the intervals starting at ``time``
    (from the period's start) of ``dt`` [s] (the step shared by the slider-crank's and the
    two-input machine's runs, :mod:`hymac.simulation.two_input_ac_energy`)."""
    notes = list(notes)
    dur = dt * len(time)
    cap, ratio = spec.capacitance, spec.chopper_ratio
    v0 = dict(v0)
    separate = {s: bus_cycle(motors[s].power, dur, cap, v0[s], ratio * v0[s]) for s in v0}
    shared = recirc = None
    if len(separate) == 2:
        v0["shared"] = v0["servo"]
        if abs(v0["constant"] - v0["servo"]) > 0.1 * v0["servo"]:
            notes.append(f"shared bus at the servo drive's {v0['servo']:.0f} V; the induction "
                         f"motor's inverter rectifies to {v0['constant']:.0f} V: a common dc "
                         "link needs drives of one voltage class")
        both = np.stack([motors["servo"].power, motors["constant"].power])
        shared = bus_cycle(both.sum(axis=0), dur, 2 * cap, v0["shared"], ratio * v0["shared"])
        recirc = float(recirculated_energy(both, dt))
    notes.append(f"powers are interval means over {dt * 1e3:.3g} ms (the logging interval); "
                 "peaks and the capacitor swing within an interval are not resolved")
    return DriveEnergy(np.asarray(time, float), dt, motors, separate, shared, recirc, v0,
                       spec, float(load_work_J), float(friction_J), float(kinetic_change_J),
                       tuple(notes), float(potential_change_J))


def drive_energy(run, spec: BusSpec = BusSpec()) -> DriveEnergy:
    """The energy and bus balance of the last period of ``run`` (module docstring)."""
    m, k = run.machine, run.last_cycle()
    y, t = run.states[k], run.time[k]
    dts = np.diff(t)
    dt = float(np.mean(dts))
    if np.max(np.abs(dts - dt)) > 1e-9 * dt:
        raise InputError("run.time", "unevenly spaced", "must be sampled at one interval")
    dy = np.diff(y, axis=0)
    sup = _supplies(m)
    mag0, mag1 = _magnetic(m, y[0]), _magnetic(m, y[-1])
    motors = {}
    if m.pmsm is not None:
        name = m.pmsm.name
    else:
        name = "thesis dc servo (PD amplifier)"
    motors["servo"] = MotorEnergy(name, sup["servo"], dy[:, 10] / dt,
                                  copper_J=float(np.sum(dy[:, 11])),
                                  iron_J=float(np.sum(dy[:, 14])),
                                  magnetic_change_J=mag1[1] - mag0[1], dt=dt,
                                  mismatch_J=float(np.sum(dy[:, 15])))
    if "constant" in sup:
        if m.induction is None:
            motors["constant"] = MotorEnergy("thesis dc shunt motor", "supply", dy[:, 8] / dt,
                                             copper_J=float(np.sum(dy[:, 9])),
                                             magnetic_change_J=mag1[0] - mag0[0], dt=dt)
        else:
            motors["constant"] = induction_energy(m.induction, sup["constant"], dy[:, 8] / dt,
                                                  float(np.sum(dy[:, 9])),
                                                  run.series["constant_current_A"][k], dt)
    ke = m.kinetic_energy(np.stack([y[0], y[-1]]))
    return bus_balance(t[:-1] - t[0], dt, motors, rectifier_voltages(sup, m.pmsm, m.induction),
                       spec, float(np.sum(dy[:, 13])), float(np.sum(dy[:, 12])),
                       float(ke[1] - ke[0]))


def _magnetic(m, y) -> tuple:
    """(constant side, servo) winding energies of the state ``y``. [J]"""
    p = m.params
    e1 = 0.5 * p[K.L1] * y[2] ** 2 if p[K.CKIND] == 0.0 else 0.0
    if p[K.SKIND] == 0.0:
        e2 = 0.5 * p[K.L2] * y[6] ** 2
    else:
        e2 = 0.75 * p[K.LS] * (y[6] ** 2 + y[7] ** 2)
    if not m.setup.plant.constant_present:
        e1 = 0.0 * e1
    return float(e1), float(e2)


def energy_columns(energy: DriveEnergy) -> dict:
    """CSV columns of the last period's interval powers and bus voltages. [s], [W], [V]"""
    cols = {"time_s": energy.time}
    for s, me in energy.motors.items():
        cols[f"{s}_electrical_power_W"] = me.power
    cap = energy.spec.capacitance
    for s, b in energy.separate.items():
        mains, res = bus_flows(energy.motors[s].power, b, energy.duration)
        cols[f"{s}_bus_mains_W"], cols[f"{s}_bus_resistor_W"] = mains, res
        cols[f"{s}_bus_voltage_V"] = energy.voltage(b, energy.rectifier_voltage[s], cap)
    if energy.shared is not None:
        total = sum(me.power for me in energy.motors.values())
        mains, res = bus_flows(total, energy.shared, energy.duration)
        cols["shared_bus_mains_W"], cols["shared_bus_resistor_W"] = mains, res
        cols["shared_bus_voltage_V"] = energy.voltage(energy.shared,
                                                      energy.rectifier_voltage["shared"],
                                                      cap * len(energy.separate))
    return cols
