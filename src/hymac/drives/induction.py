"""Squirrel-cage induction motor: steady-state equivalent circuit, Kloss slip characteristic
from the datasheet, and a dynamic slip model for a cyclic load, on the mains or on an
inverter with a speed loop, with an optional flywheel.

Steady state (per-phase T-equivalent circuit, stator R_s + jX_s, magnetising jX_m, rotor
R_r'/s + jX_r', synchronous mechanical speed ``w_s = 2 pi f / p``)::

    T(s) = 3 |I_r'|^2 R_r' / (s w_s)                                           (EC)

With R_s = 0 it is exactly the Kloss characteristic (:func:`kloss_torque`)::

    T(s) = 2 T_k / (s / s_k + s_k / s),    s_k = R_r' / (X_th + X_r'),
    T_k = 3 V_th^2 / (2 w_s (X_th + X_r')),   V_th = V X_m / (X_s + X_m),  X_th = X_s X_m / (X_s + X_m)

and from a datasheet's rated slip ``s_N = 1 - w_N / w_s`` and breakdown ratio
``lambda = T_k / T_N``, ``T_N = T(s_N)`` gives ``s_k = s_N (lambda + sqrt(lambda^2 - 1))``.

Dynamic slip model (:func:`cyclic_response`): the electromagnetic torque follows its
steady-state value with the rotor time constant ``tau_r = 1 / (2 pi f s_k)`` (the rotor
circuit's L_r'/R_r' in the Kloss approximation), and the shaft obeys Newton::

    tau_r dT_e/dt = T_kloss(s(w)) - T_e          (mains)
    tau_i dT_e/dt = sat(K_p e + K_i int e) - T_e (inverter speed loop, e = w_ref - w;
                                                  tau_i the field-oriented current loop's lag)
    (J + J_f) dw/dt = T_e - T_load(t)

The stator current (:func:`stator_current`) is modelled by a constant magnetising part, the
rated current's reactive component ``I_N sin(phi_N)``, and an active part proportional to
torque, ``I_N cos(phi_N) T / T_N`` (a datasheet gives no circuit data).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac._validate import in_open_interval, non_negative, positive
from hymac.errors import InputError

import numba

__all__ = ["InductionMotor", "circuit_torque", "kloss_torque", "breakdown_slip",
           "stator_current", "CyclicResponse", "cyclic_response"]


def breakdown_slip(rated_slip: float, breakdown_ratio: float) -> float:
    """s_k from s_N and lambda = T_k / T_N (module docstring). [-]"""
    if breakdown_ratio <= 1.0:
        raise InputError("breakdown_torque_ratio", breakdown_ratio, "must be > 1")
    return rated_slip * (breakdown_ratio + math.sqrt(breakdown_ratio ** 2 - 1.0))


def kloss_torque(slip, breakdown_torque: float, breakdown_slip_: float):
    """Kloss characteristic 2 T_k / (s/s_k + s_k/s), odd in s. [N m]"""
    s = np.asarray(slip, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = 2.0 * breakdown_torque / (s / breakdown_slip_ + breakdown_slip_ / s)
    return np.where(s == 0.0, 0.0, t)


def circuit_torque(slip, phase_voltage: float, frequency: float, pole_pairs: int,
                   rs: float, xs: float, rr: float, xr: float, xm: float):
    """Torque of the T-equivalent circuit, eq. (EC). [N m]

    Parameters
    ----------
    slip : array_like
        s (non-zero). [-]
    phase_voltage : float
        RMS phase voltage. [V]
    frequency : float
        Supply frequency. [Hz]
    pole_pairs : int
    rs, xs, rr, xr, xm : float
        Per-phase R_s, X_s, R_r', X_r', X_m at ``frequency``. [ohm]
    """
    s = np.asarray(slip, float)
    zr = rr / s + 1j * xr
    zm = 1j * xm
    z = rs + 1j * xs + zm * zr / (zm + zr)
    i_s = phase_voltage / z
    i_r = i_s * zm / (zm + zr)
    ws = 2 * math.pi * frequency / pole_pairs
    return 3.0 * np.abs(i_r) ** 2 * rr / (s * ws)


@dataclass(frozen=True)
class InductionMotor:
    """A squirrel-cage motor from its catalogue data (IEC datasheet values).

    Parameters
    ----------
    rated_power : float
        P_N. [W]
    rated_speed : float
        w_N. [rad/s]
    rated_torque : float
        T_N (datasheet; ~ P_N / w_N). [N m]
    pole_pairs : int
    frequency : float
        Rated supply frequency. [Hz]
    rated_current : float
        I_N at the rated voltage. [A]
    power_factor, efficiency : float
        cos(phi_N), eta_N at rated load. [-]
    breakdown_torque_ratio : float
        T_k / T_N. [-]
    inertia : float
        Rotor. [kg m^2]
    voltage : float
        Rated line voltage. [V]
    locked_rotor_torque_ratio : float or None
        T_LR / T_N (reported only). [-]
    name : str
    """

    rated_power: float
    rated_speed: float
    rated_torque: float
    pole_pairs: int
    frequency: float
    rated_current: float
    power_factor: float
    efficiency: float
    breakdown_torque_ratio: float
    inertia: float
    voltage: float = 400.0
    locked_rotor_torque_ratio: float | None = None
    name: str = "induction"

    def __post_init__(self) -> None:
        n = self.name
        for k in ("rated_power", "rated_speed", "rated_torque", "frequency", "rated_current",
                  "voltage"):
            positive(f"{n}.{k}", getattr(self, k))
        non_negative(f"{n}.inertia", self.inertia, "kg m^2")
        in_open_interval(f"{n}.power_factor", self.power_factor, 0.0, 1.0)
        in_open_interval(f"{n}.efficiency", self.efficiency, 0.0, 1.0)
        if not isinstance(self.pole_pairs, (int, np.integer)) or self.pole_pairs < 1:
            raise InputError(f"{n}.pole_pairs", self.pole_pairs, "must be an integer >= 1")
        if not self.rated_speed < self.synchronous_speed:
            raise InputError(f"{n}.rated_speed", self.rated_speed,
                             f"must be below the synchronous speed {self.synchronous_speed:.6g} rad/s")
        if self.breakdown_torque_ratio <= 1.0:
            raise InputError(f"{n}.breakdown_torque_ratio", self.breakdown_torque_ratio,
                             "must be > 1")

    @property
    def synchronous_speed(self) -> float:
        """w_s = 2 pi f / p. [rad/s]"""
        return 2 * math.pi * self.frequency / self.pole_pairs

    @property
    def rated_slip(self) -> float:
        """s_N = 1 - w_N / w_s. [-]"""
        return 1.0 - self.rated_speed / self.synchronous_speed

    @property
    def breakdown_torque(self) -> float:
        """T_k = lambda T_N. [N m]"""
        return self.breakdown_torque_ratio * self.rated_torque

    @property
    def breakdown_slip(self) -> float:
        """s_k (module docstring). [-]"""
        return breakdown_slip(self.rated_slip, self.breakdown_torque_ratio)

    @property
    def rotor_time_constant(self) -> float:
        """tau_r = 1 / (2 pi f s_k). [s]"""
        return 1.0 / (2 * math.pi * self.frequency * self.breakdown_slip)

    def torque(self, speed, synchronous_speed: float | None = None):
        """Steady Kloss torque at ``speed`` with the field at ``synchronous_speed`` (default
        the mains'; an inverter at constant V/f shifts the curve, keeping the slip speed
        ``s w_s`` of each torque). [N m]"""
        ws = self.synchronous_speed if synchronous_speed is None else synchronous_speed
        slip_speed = ws - np.asarray(speed, float)
        s = slip_speed / self.synchronous_speed
        return kloss_torque(s, self.breakdown_torque, self.breakdown_slip)

    def speed_at(self, torque):
        """Steady speed on the mains at ``torque`` (stable branch, ``|T| < T_k``): the small-slip
        root ``s = s_k (lambda' - sqrt(lambda'^2 - 1))`` with ``lambda' = T_k / |T|``. [rad/s]"""
        t = np.asarray(torque, float)
        with np.errstate(divide="ignore"):
            lam = np.where(t == 0, np.inf, self.breakdown_torque / np.abs(t))
        if np.any(lam < 1.0):
            raise InputError(f"{self.name}.torque", float(np.max(np.abs(t))),
                             f"exceeds the breakdown torque {self.breakdown_torque:g} N m")
        s = np.where(np.isinf(lam), 0.0, self.breakdown_slip / (lam + np.sqrt(lam ** 2 - 1.0)))
        return self.synchronous_speed * (1.0 - np.sign(t) * s)


def stator_current(motor: InductionMotor, torque):
    """RMS stator current at ``torque`` (module docstring). [A]"""
    t = np.asarray(torque, float)
    phi = math.acos(motor.power_factor)
    i_mag = motor.rated_current * math.sin(phi)
    i_act = motor.rated_current * motor.power_factor * t / motor.rated_torque
    return np.sqrt(i_mag ** 2 + i_act ** 2)


@dataclass(frozen=True)
class CyclicResponse:
    """Periodic steady state of a motor under a cyclic load (:func:`cyclic_response`).

    Attributes
    ----------
    t : ndarray
        Sample times of one cycle. [s]
    speed, torque : ndarray
        Shaft speed and electromagnetic torque, shape (..., n). [rad/s], [N m]
    current : ndarray
        RMS stator current (:func:`stator_current`). [A]
    mean_speed, fluctuation : ndarray
        Mean speed [rad/s] and the cyclic speed fluctuation (w_max - w_min) / w_mean [-].
    current_rms, torque_rms, torque_peak : ndarray
        Over the cycle. [A], [N m], [N m]
    cycles : int
        Cycles run until the start state repeated to ``tol``.
    converged : bool
    """

    t: np.ndarray
    speed: np.ndarray
    torque: np.ndarray
    current: np.ndarray
    mean_speed: np.ndarray
    fluctuation: np.ndarray
    current_rms: np.ndarray
    torque_rms: np.ndarray
    torque_peak: np.ndarray
    cycles: int
    converged: bool


def cyclic_response(motor: InductionMotor, load_torque, period: float, flywheel=0.0,
                    supply: str = "mains", speed_reference: float | None = None,
                    bandwidth: float = 50.0, torque_limit: float | None = None,
                    torque_lag: float = 0.002,
                    max_cycles: int = 400, tol: float = 1e-9) -> CyclicResponse:
    """Run the dynamic slip model (module docstring) over repeated cycles of
    ``load_torque`` until the state at the start of a cycle repeats.

    Parameters
    ----------
    motor : InductionMotor
    load_torque : array_like, shape (..., n)
        Load torque on the motor shaft on n equally spaced samples of one cycle (end point
        excluded); leading dimensions are independent cases. [N m]
    period : float
        [s]
    flywheel : array_like
        Flywheel inertia on the motor shaft, broadcast against the leading dimensions. [kg m^2]
    supply : {"mains", "inverter"}
        ``"inverter"``: a speed loop holds ``speed_reference`` (default: the mains steady
        speed at the mean load) with ``K_p = J w_c``, ``K_i = K_p w_c / 4`` (a
        well-damped PI for crossover ``w_c = bandwidth``), torque limited to
        ``torque_limit`` (default 0.9 T_k).
    bandwidth : float
        w_c of the speed loop, well below 1 / ``torque_lag``. [rad/s]
    torque_lag : float
        tau_i, the inverter's torque (current-loop) lag. [s]
    max_cycles : int
        1 ... 10000.
    tol : float
        Relative change of the start speed between cycles counted as periodic.
    """
    if supply not in ("mains", "inverter"):
        raise InputError("supply", supply, "must be 'mains' or 'inverter'")
    positive("period", period, "s")
    positive("bandwidth", bandwidth, "rad/s")
    positive("torque_lag", torque_lag, "s")
    if supply == "inverter" and bandwidth * torque_lag > 0.25:
        raise InputError("bandwidth", bandwidth,
                         f"must be <= 0.25 / torque_lag = {0.25 / torque_lag:g} rad/s for a "
                         "well-damped speed loop")
    if not isinstance(max_cycles, (int, np.integer)) or not 1 <= max_cycles <= 10_000:
        raise InputError("max_cycles", max_cycles, "must be an integer in [1, 10000]")
    tl = np.asarray(load_torque, float)
    n = tl.shape[-1]
    if n < 4:
        raise InputError("load_torque", n, "must have at least 4 samples per cycle")
    jf = np.asarray(flywheel, float)
    if np.any(jf < 0):
        raise InputError("flywheel", float(jf.min()), "must be >= 0 kg m^2")
    shape = np.broadcast_shapes(tl.shape[:-1], jf.shape)
    tl = np.broadcast_to(tl, shape + (n,))
    j = motor.inertia + np.broadcast_to(jf, shape)
    tau = motor.rotor_time_constant if supply == "mains" else torque_lag
    mean_load = tl.mean(axis=-1)
    w0 = motor.speed_at(mean_load)
    wref = w0 if speed_reference is None else np.full(shape, float(speed_reference))
    tmax = 0.9 * motor.breakdown_torque if torque_limit is None else float(torque_limit)
    # explicit RK4: substeps keep h below a fifth of the fastest time constant
    slope = motor.breakdown_torque * 2.0 / (motor.breakdown_slip * motor.synchronous_speed)
    tau_m = float(np.min(j)) / slope
    fastest = min(tau, tau_m, 1.0 / bandwidth if supply == "inverter" else math.inf)
    dt = period / n
    sub = max(1, int(math.ceil(dt / (0.2 * fastest))))
    h = dt / sub

    flat_tl = np.ascontiguousarray(tl.reshape(-1, n))
    flat_j = np.ascontiguousarray(np.broadcast_to(j, shape).reshape(-1))
    flat_wref = np.ascontiguousarray(np.broadcast_to(wref, shape).reshape(-1))
    ws, ts, cycles, converged = _integrate(
        flat_tl, flat_j, flat_wref, tau, motor.breakdown_torque, motor.breakdown_slip,
        motor.synchronous_speed, supply == "inverter", bandwidth, tmax, sub, h, max_cycles, tol)
    ws = ws.reshape(shape + (n,))
    ts = ts.reshape(shape + (n,))
    cur = stator_current(motor, ts)
    mean = ws.mean(axis=-1)
    return CyclicResponse(np.arange(n) * dt, ws, ts, cur, mean,
                          (ws.max(axis=-1) - ws.min(axis=-1)) / mean,
                          np.sqrt(np.mean(cur ** 2, axis=-1)),
                          np.sqrt(np.mean(ts ** 2, axis=-1)), np.max(np.abs(ts), axis=-1),
                          cycles, converged)


@numba.njit(cache=True)
def _integrate(tl, j, wref, tau, tk, sk, ws_sync, inverter, wc, tmax, sub, h, max_cycles, tol):
    """RK4 of the dynamic slip model (module docstring) for K independent cases over
    repeated cycles; returns speed and torque on the samples of the last cycle, the cycles
    run and whether the start speed repeated to ``tol`` in every case."""
    k_cases, n = tl.shape
    w_out = np.empty((k_cases, n))
    t_out = np.empty((k_cases, n))
    cycles_max = 0
    all_conv = True
    dw = np.empty(4)
    dt_ = np.empty(4)
    dz = np.empty(4)
    for c in range(k_cases):
        jc = j[c]
        kp = jc * wc
        ki = kp * wc / 4.0
        mean = 0.0
        for k in range(n):
            mean += tl[c, k]
        mean /= n
        w = wref[c]
        te = mean
        z = mean / ki if inverter else 0.0
        conv = False
        cyc = 0
        for cyc in range(1, max_cycles + 1):
            start = w
            for k in range(n):
                w_out[c, k] = w
                t_out[c, k] = te
                load = tl[c, k]
                for _ in range(sub):
                    for st in range(4):
                        if st == 0:
                            ww, tt, zz = w, te, z
                        elif st < 3:
                            ww = w + 0.5 * h * dw[st - 1]
                            tt = te + 0.5 * h * dt_[st - 1]
                            zz = z + 0.5 * h * dz[st - 1]
                        else:
                            ww = w + h * dw[2]
                            tt = te + h * dt_[2]
                            zz = z + h * dz[2]
                        if inverter:
                            e = wref[c] - ww
                            target = kp * e + ki * zz
                            if target > tmax:
                                target = tmax
                            elif target < -tmax:
                                target = -tmax
                            dz[st] = e
                        else:
                            s = (ws_sync - ww) / ws_sync
                            target = 0.0 if s == 0.0 else 2.0 * tk / (s / sk + sk / s)
                            dz[st] = 0.0
                        dw[st] = (tt - load) / jc
                        dt_[st] = (target - tt) / tau
                    w += h / 6.0 * (dw[0] + 2 * dw[1] + 2 * dw[2] + dw[3])
                    te += h / 6.0 * (dt_[0] + 2 * dt_[1] + 2 * dt_[2] + dt_[3])
                    z += h / 6.0 * (dz[0] + 2 * dz[1] + 2 * dz[2] + dz[3])
            if abs(w - start) <= tol * abs(start):
                conv = True
                break
        if cyc > cycles_max:
            cycles_max = cyc
        all_conv = all_conv and conv
    return w_out, t_out, cycles_max, all_conv
