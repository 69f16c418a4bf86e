"""Energy of the drives over one cycle: motoring and regenerated energy of each motor, the
dc bus with its capacitor, the braking resistor, and a shared bus on which one motor's
regenerated energy feeds the other.

Electrical power a motor draws from its dc bus (> 0 motoring, < 0 regenerating), with its
mechanical power ``P = T w``, copper loss ``P_cu`` and speed-dependent loss ``P_fe``
(inverter losses neglected)::

    p = P + P_cu + P_fe                                                      (P)

A bus is fed by a diode rectifier (it cannot return energy to the mains) and holds a
capacitor ``C`` at the rectifier voltage ``V_0``; regenerated energy charges it, and a
braking chopper clamps it at ``V_ch`` by dissipating the excess in a resistor.  With ``e``
the energy above ``V_0``, ``0 <= e <= E_cap = C (V_ch^2 - V_0^2) / 2``::

    de/dt = -p     inside (0, E_cap);   the mains supplies p at e = 0;
                                        the resistor takes -p at e = E_cap        (B)

Over the periodic steady state of (B) the energy closes exactly::

    E_mains = sum over motors (E_mech + E_cu + E_fe) + E_resistor            (closure)

(:func:`bus_cycle`; tested).  Separate drives run (B) per motor; a shared bus runs it once on
the sum of the motors' ``p`` with the sum of the capacitances, and the energy that passes
from a regenerating motor to a motoring one without touching capacitor, mains or resistor
is ``int min(sum max(-p_i, 0), sum max(p_i, 0)) dt`` (the recirculated energy).  The
capacitor's voltage is ``V = sqrt(V_0^2 + 2 e / C)``; its ripple over the cycle is
``V_max - V_min``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hymac._validate import positive
from hymac.errors import InputError

__all__ = ["BusCycle", "bus_cycle", "electrical_power", "recirculated_energy",
           "BusComparison", "compare_buses", "bus_flows"]


def electrical_power(mechanical_power, copper_loss=0.0, speed_loss=0.0):
    """Eq. (P): p = P + P_cu + P_fe. [W]"""
    return (np.asarray(mechanical_power, float) + np.asarray(copper_loss, float)
            + np.asarray(speed_loss, float))


def recirculated_energy(powers, dt: float):
    """Energy passed directly from regenerating to motoring motors per cycle. [J]

    Parameters
    ----------
    powers : array_like, shape (m, ..., n)
        Electrical power of each of m motors on one bus. [W]
    dt : float
        Sample step. [s]
    """
    p = np.asarray(powers, float)
    regen = np.clip(-p, 0.0, None).sum(axis=0)
    motor = np.clip(p, 0.0, None).sum(axis=0)
    return np.minimum(regen, motor).sum(axis=-1) * dt


@dataclass(frozen=True)
class BusCycle:
    """Periodic steady state of one dc bus over a cycle (eq. B); leading shape of the
    power given.

    Attributes
    ----------
    mains_J : ndarray
        Energy from the rectifier per cycle. [J]
    resistor_J, resistor_peak_W, resistor_average_W : ndarray
        Braking-resistor energy per cycle, its peak and mean power. [W]
    motoring_J, regenerated_J : ndarray
        int max(p, 0) dt and int max(-p, 0) dt of the bus's net power. [J]
    capacitor_swing_J : ndarray
        Largest minus smallest stored energy above V_0 in the cycle. [J]
    voltage_min, voltage_max : ndarray
        Bus voltage extremes. [V]
    needs_resistor : ndarray of bool
        True when the clamp is reached (the capacitor alone cannot take the energy).
    capacitor_limit_J : float
        E_cap. [J]
    energy : ndarray
        e on the samples, shape (..., n). [J]
    """

    mains_J: np.ndarray
    resistor_J: np.ndarray
    resistor_peak_W: np.ndarray
    resistor_average_W: np.ndarray
    motoring_J: np.ndarray
    regenerated_J: np.ndarray
    capacitor_swing_J: np.ndarray
    voltage_min: np.ndarray
    voltage_max: np.ndarray
    needs_resistor: np.ndarray
    capacitor_limit_J: float
    energy: np.ndarray

    @property
    def voltage_ripple(self) -> np.ndarray:
        """V_max - V_min over the cycle. [V]"""
        return self.voltage_max - self.voltage_min

    def to_dict(self, rectifier_voltage: float, chopper_voltage: float,
                capacitance: float) -> dict:
        """JSON-ready, for a scalar cycle (``summary.schema.json`` definition
        ``dc_bus_cycle``), with the bus's V_0, V_ch [V] and C [F] it was run with."""
        return {"rectifier_voltage_V": float(rectifier_voltage),
                "chopper_voltage_V": float(chopper_voltage),
                "capacitance_F": float(capacitance), "mains_J": float(self.mains_J),
                "braking_resistor_J": float(self.resistor_J),
                "braking_resistor_peak_W": float(self.resistor_peak_W),
                "braking_resistor_average_W": float(self.resistor_average_W),
                "resistor_needed": bool(self.needs_resistor),
                "capacitor_swing_J": float(self.capacitor_swing_J),
                "capacitor_limit_J": float(self.capacitor_limit_J),
                "voltage_min_V": float(self.voltage_min),
                "voltage_max_V": float(self.voltage_max),
                "voltage_ripple_V": float(self.voltage_ripple)}


def bus_cycle(power, period: float, capacitance: float, rectifier_voltage: float,
              chopper_voltage: float, max_cycles: int = 50) -> BusCycle:
    """Run eq. (B) over repeated cycles of ``power`` until the stored energy at the start of
    a cycle repeats (it does after the first cycle in which a clamp is reached).

    Parameters
    ----------
    power : array_like, shape (..., n)
        Electrical power drawn from the bus on n equally spaced samples (eq. P). [W]
    period : float
        [s]
    capacitance : float
        Bus capacitance. [F]
    rectifier_voltage, chopper_voltage : float
        V_0 and the braking-chopper threshold V_ch > V_0. [V]
    max_cycles : int
        1 ... 1000.
    """
    p = np.asarray(power, float)
    positive("period", period, "s")
    positive("capacitance", capacitance, "F")
    positive("rectifier_voltage", rectifier_voltage, "V")
    if not chopper_voltage > rectifier_voltage:
        raise InputError("chopper_voltage", chopper_voltage,
                         f"must exceed the rectifier voltage {rectifier_voltage:g} V")
    if not isinstance(max_cycles, (int, np.integer)) or not 1 <= max_cycles <= 1000:
        raise InputError("max_cycles", max_cycles, "must be an integer in [1, 1000]")
    n = p.shape[-1]
    dt = period / n
    ecap = 0.5 * capacitance * (chopper_voltage ** 2 - rectifier_voltage ** 2)
    e = np.zeros(p.shape[:-1])
    hist = np.empty_like(p)
    for _ in range(max_cycles):
        start = e.copy()
        mains = np.zeros_like(e)
        res = np.zeros_like(e)
        res_peak = np.zeros_like(e)
        for k in range(n):
            hist[..., k] = e
            x = e - p[..., k] * dt
            low = np.clip(-x, 0.0, None)           # shortfall: the rectifier supplies it
            high = np.clip(x - ecap, 0.0, None)    # excess: the resistor takes it
            mains += low
            res += high
            res_peak = np.maximum(res_peak, np.where(high > 0, -p[..., k], 0.0))
            e = np.clip(x, 0.0, ecap)
        if np.all(np.abs(e - start) <= 1e-12 * max(ecap, 1e-300)):
            break
    v = np.sqrt(rectifier_voltage ** 2 + 2.0 * hist / capacitance)
    return BusCycle(mains, res, res_peak, res / period,
                    np.clip(p, 0.0, None).sum(axis=-1) * dt,
                    np.clip(-p, 0.0, None).sum(axis=-1) * dt,
                    hist.max(axis=-1) - hist.min(axis=-1), v.min(axis=-1), v.max(axis=-1),
                    res > 0.0, ecap, hist)


@dataclass(frozen=True)
class BusComparison:
    """Separate drives against a shared bus for the motors of one machine.

    Attributes
    ----------
    separate : list of BusCycle or None
        One per motor, each with its own capacitance; None for a motor not on a drive (an
        induction motor on the mains exchanges its energy with the supply directly).
    shared : BusCycle or None
        Summed power on the summed capacitance; None unless every motor (two or more) is on
        a drive (the rule of :func:`hymac.simulation.drive_energy.drive_energy`: a motor on
        the mains cannot share a dc bus).
    recirculated_J : ndarray or None
        Energy passed between the motors on the shared bus per cycle (None without it). [J]
    motoring_J, regenerated_J : ndarray, shape (m, ...)
        Per motor. [J]
    """

    separate: list
    shared: BusCycle | None
    recirculated_J: np.ndarray | None
    motoring_J: np.ndarray
    regenerated_J: np.ndarray

    @property
    def resistor_saving_J(self) -> np.ndarray | None:
        """Braking energy the shared bus saves per cycle (None without one). [J]"""
        if self.shared is None:
            return None
        return sum(b.resistor_J for b in self.separate) - self.shared.resistor_J


def compare_buses(powers, period: float, capacitances, rectifier_voltage: float,
                  chopper_voltage: float, on_drive=None) -> BusComparison:
    """Separate buses and a shared bus for motors with electrical powers ``powers``
    (shape (m, ..., n), eq. P) and bus capacitances ``capacitances`` (m values) [F].

    ``on_drive`` (m booleans, default all True) marks the motors on a drive's dc bus; a
    motor off it (on the mains) has no bus of its own, and the shared bus (with its
    recirculated energy) exists only when every one of two or more motors is on a drive."""
    p = np.asarray(powers, float)
    caps = np.asarray(capacitances, float).ravel()
    if p.ndim < 2 or len(caps) != p.shape[0]:
        raise InputError("capacitances", list(caps), f"must give one value per motor ({p.shape[0]})")
    on = [True] * p.shape[0] if on_drive is None else [bool(x) for x in on_drive]
    if len(on) != p.shape[0]:
        raise InputError("on_drive", list(on), f"must give one flag per motor ({p.shape[0]})")
    sep = [bus_cycle(p[i], period, float(caps[i]), rectifier_voltage, chopper_voltage)
           if on[i] else None for i in range(p.shape[0])]
    dt = period / p.shape[-1]
    shared = recirc = None
    if all(on) and p.shape[0] >= 2:
        shared = bus_cycle(p.sum(axis=0), period, float(caps.sum()), rectifier_voltage,
                           chopper_voltage)
        recirc = recirculated_energy(p, dt)
    return BusComparison(sep, shared, recirc,
                         np.clip(p, 0.0, None).sum(axis=-1) * dt,
                         np.clip(-p, 0.0, None).sum(axis=-1) * dt)


def bus_flows(power, cycle: BusCycle, period: float):
    """Mains and braking-resistor power on each sample of the periodic cycle ``cycle`` of
    :func:`bus_cycle` run on ``power`` (the same samples): the shortfall the rectifier
    supplies and the excess the resistor takes in each step of eq. (B), divided by the
    step.  Their sums times the step are ``cycle.mains_J`` and ``cycle.resistor_J``.

    Returns
    -------
    (mains, resistor) : ndarray, ndarray
        Shape of ``power``. [W]
    """
    p = np.asarray(power, float)
    positive("period", period, "s")
    dt = period / p.shape[-1]
    x = cycle.energy - p * dt
    mains = np.clip(-x, 0.0, None) / dt
    resistor = np.clip(x - cycle.capacitor_limit_J, 0.0, None) / dt
    return mains, resistor

