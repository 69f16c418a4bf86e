"""Motor heating of a drive-machine run (:mod:`hymac.simulation.drive_machine`): the losses
of the simulated currents over the last period, repeated over cycles through each motor's
two-node thermal network (:mod:`hymac.drives.thermal`) to the thermal steady state.

Losses over the last simulated period of duration ``D`` (from the run's energy quadratures,
exact to the integrator's error, not from samples)::

    PMSM:   P_cu,20 = Delta E_cu2 / D = < 3/2 R (i_q^2 + i_d^2) >      (R at 20 degC)
            P_fe    = Delta E_fe2 / D = < T_fe w_m >                  (rotor drag of the
                                                                       kernel: the derating's
                                                                       speed loss, winding hot)
    induction: P_w  = Delta E_loss1 / D + < P_s,N (I / I_N)^2 >,  P_h = 0
            (the simulated rotor slip loss plus the stator-side losses the dynamic model does
            not carry, ``P_s,N = P_N (1/eta - 1) - s_N w_s T_N`` at the rated point scaled by
            the simulated RMS stator current squared, as the sizing scales its losses)

The copper loss enters the network at 20 degC and the network scales it by the winding
resistance at the winding temperature of each recorded step (:func:`hymac.drives.thermal.
simulate_cycles`: exact zero-order hold of the cycle-mean losses, the cycle being far
shorter than the thermal time constants).  The cycles run until ``fraction`` of the slowest
mode has decayed (:func:`~hymac.drives.thermal.cycles_to_steady_state`, at most
:data:`MAX_CYCLES`), or until the winding exceeds twice its permitted rise; the steady state
is the network's closed form (SS), none (thermal runaway) when the copper loss grows with the
winding resistance faster than the network sheds it, ``alpha (R_wh + R_ha) P_cu,20 >= 1``.  The thesis' dc
motors carry no thermal data: no temperatures for them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from hymac._validate import in_open_interval
from hymac.drives.thermal import ThermalHistory, ThermalNetwork, cycles_to_steady_state, \
    simulate_cycles

__all__ = ["MotorHeating", "drive_heating", "last_cycle_losses", "heating_columns", "MAX_CYCLES",
           "motor_heating", "stator_side_loss", "PMSM_BASIS", "INDUCTION_BASIS"]

#: How a PMSM's losses are obtained (the ``basis`` of its :class:`MotorHeating`).
PMSM_BASIS = ("PMSM: copper 3/2 R <i_q^2 + i_d^2> at 20 degC (scaled with the winding "
              "temperature), iron the rotor drag of the derating's speed loss, from the "
              "simulated last period")
#: How an induction motor's losses are obtained.
INDUCTION_BASIS = ("induction: simulated rotor slip loss + stator-side losses P_s,N (I/I_N)^2 "
                   "of the simulated stator current, all into the winding node")

#: Most thermal cycles run. [-]
MAX_CYCLES = 1_000_000


@dataclass(frozen=True)
class MotorHeating:
    """One motor's heating over repeated cycles.

    Attributes
    ----------
    motor : str
    network : ThermalNetwork
    winding_loss_20, housing_loss : float
        Cycle-mean loss into the winding node (copper, at 20 degC where the network scales
        it with temperature) and into the housing node (iron, friction). [W]
    history : ThermalHistory
        Winding and housing temperatures at the end of each recorded cycle.
    period : float
        Cycle time. [s]
    basis : str
        How the losses were obtained.
    """

    motor: str
    network: ThermalNetwork
    winding_loss_20: float
    housing_loss: float
    history: ThermalHistory
    period: float
    basis: str

    @property
    def cycles(self) -> np.ndarray:
        """Cycle number of each history point. [-]"""
        return np.rint(self.history.time / self.period).astype(int)

    def to_dict(self) -> dict:
        """JSON-ready (summary.json ``thermal.<side>``)."""
        h, n = self.history, self.network
        finite = math.isfinite(h.steady_winding)
        over = np.nonzero(h.winding >= h.limit)[0]
        return {"motor": self.motor, "winding_loss_W": self.winding_loss_20,
                "winding_loss_at": ("20 degC, scaled with the winding temperature"
                                    if n.alpha > 0 else "any temperature (not scaled)"),
                "housing_loss_W": self.housing_loss,
                "winding_steady_degC": h.steady_winding if finite else None,
                "housing_steady_degC": h.steady_housing if finite else None,
                "thermal_runaway": not finite,
                "cycles_to_limit": int(self.cycles[over[0]]) if over.size else None,
                "winding_last_degC": float(h.winding[-1]),
                "housing_last_degC": float(h.housing[-1]),
                "cycles": int(self.cycles[-1]), "limit_degC": h.limit,
                "insulation_class": n.insulation_class, "ambient_degC": h.ambient,
                "margin": h.margin, "within_limit": bool(finite and h.steady_winding <= h.limit),
                "basis": self.basis}


def last_cycle_losses(run) -> dict:
    """Cycle-mean losses of the last period of ``run`` from its energy states (module
    docstring): ``{"servo": (P_w20, P_h), "constant": (P_w, P_h)}`` for the motors whose
    model gives them. [W]"""
    m, k = run.machine, run.last_cycle()
    y, t = run.states[k], run.time[k]
    dur = float(t[-1] - t[0])
    d = (y[-1] - y[0]) / dur
    out = {}
    if m.pmsm is not None:
        out["servo"] = (float(d[11]), float(d[14]))
    if m.induction is not None:
        im = m.induction
        i = run.series["constant_current_A"][k]
        i2 = float(np.trapezoid(i * i, t) / dur)
        out["constant"] = (float(d[9]) + stator_side_loss(im) * i2 / im.rated_current ** 2, 0.0)
    return out


def stator_side_loss(im) -> float:
    """The induction motor's stator-side losses at its rated point, which the dynamic slip
    model does not carry: ``P_s,N = P_N (1/eta - 1) - s_N w_s T_N`` (all losses at the rated
    point less the rotor's slip loss), at least zero (module docstring). [W]"""
    loss_n = im.rated_power * (1.0 / im.efficiency - 1.0)
    rotor_n = im.rated_slip * im.synchronous_speed * im.rated_torque
    return max(loss_n - rotor_n, 0.0)


def drive_heating(run, fraction: float = 0.99) -> dict:
    """Heating of each motor of ``run`` with a thermal network (module docstring).

    Parameters
    ----------
    run : DriveRun
    fraction : float
        Share of the slowest thermal mode's decay at which the cycles stop, in (0, 1).

    Returns
    -------
    dict
        ``{"servo": MotorHeating | str, "constant": MotorHeating | str}``; a string says why
        a motor has no temperatures.
    """
    m = run.machine
    losses = last_cycle_losses(run)
    out, todo = {}, {}          # out: side -> why it has no temperatures (or None)
    for side, net, motor, basis in (("servo", m.servo_thermal, m.pmsm, PMSM_BASIS),
                                    ("constant", m.constant_thermal, m.induction,
                                     INDUCTION_BASIS)):
        if side == "constant" and not m.setup.plant.constant_present:
            continue
        if motor is None:
            out[side] = "the thesis' dc motor: no thermal data"
        elif net is None:
            out[side] = f"{motor.name}: no thermal network given"
        else:
            out[side] = None
            todo[side] = (motor.name, net, *losses[side], basis)
    heated = motor_heating(todo, float(m.setup.period), fraction)
    return {side: heated.get(side, why) for side, why in out.items()}


def motor_heating(motors: dict, period: float, fraction: float = 0.99) -> dict:
    """Heating of motors with thermal networks over repeated cycles of their cycle-mean
    losses (module docstring): the step shared by the slider-crank's and the two-input
    machine's drive runs (:mod:`hymac.simulation.two_input_ac_energy`).

    Parameters
    ----------
    motors : dict
        Side -> ``(name, network, P_w20, P_h, basis)``: the motor's name, its
        :class:`~hymac.drives.thermal.ThermalNetwork`, the cycle-mean winding loss at 20 degC
        (scaled by the network with the winding temperature) and housing loss [W], and how
        the losses were obtained.
    period : float
        Cycle time. [s]
    fraction : float
        Share of the slowest thermal mode's decay at which the cycles stop, in (0, 1).

    Returns
    -------
    dict
        Side -> :class:`MotorHeating`, the histories on shared record points.
    """
    in_open_interval("fraction", fraction, 0.0, 1.0)
    # one cycle count for every motor (the slowest network's), so that the histories share
    # their record points
    n = max([min(max(cycles_to_steady_state(net, period, fraction), 1), MAX_CYCLES)
             for _, net, *_ in motors.values()], default=1)
    hists = {side: simulate_cycles(net, pw, ph, period, n)
             for side, (_, net, pw, ph, _) in motors.items()}
    # a winding that heats beyond twice its permitted rise (or runs away: the copper loss
    # growing with R(T) faster than the network sheds it) is followed no further; every
    # motor's history stops there, so that they keep sharing their record points
    stop = min([int(np.nonzero(hists[s].winding - net.ambient
                               > 2.0 * (net.limit - net.ambient))[0][0]) + 1
                for s, (_, net, *_) in motors.items()
                if np.any(hists[s].winding - net.ambient > 2.0 * (net.limit - net.ambient))],
               default=None)
    out = {}
    for side, (name, net, pw, ph, basis) in motors.items():
        hist = hists[side]
        if stop is not None:
            hist = replace(hist, time=hist.time[:stop], winding=hist.winding[:stop],
                           housing=hist.housing[:stop])
        out[side] = MotorHeating(name, net, pw, ph, hist, period, basis)
    return out


def heating_columns(heating: dict) -> dict:
    """CSV columns of the temperatures at the end of each recorded cycle (the motors of
    :func:`drive_heating` share their record points). [-], [degC]"""
    motors = {s: h for s, h in heating.items() if isinstance(h, MotorHeating)}
    if not motors:
        return {}
    cols = {"cycle": next(iter(motors.values())).cycles}
    for side, h in motors.items():
        cols[f"{side}_winding_degC"] = h.history.winding
        cols[f"{side}_housing_degC"] = h.history.housing
    return cols
