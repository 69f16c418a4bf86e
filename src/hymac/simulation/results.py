"""The results object of a forward simulation and its derived quantities (thesis 4.5, 6.3.3,
7.2.2), cycle-by-cycle figures, periodic steady state, and the CSV / ``summary.json`` writer.

Torque and power conventions (thesis 6.3.3 uses eq. 6.5 and 6.7):

* ``T1 = Kt_1 I_1`` and ``T2 = Kt_2 I_2`` are the generated (electromagnetic) motor
  torques, ``P1 = T1 w_1``, ``P2 = T2 w_2`` the powers they deliver [W] -- positive when
  motoring, negative when regenerating.
* ``T3`` is the torque delivered to the crankshaft, computed from the crank side,
  ``T3 = J_eff th3'' + 1/2 J_eff' th3'^2 - tau_load + f_3`` -- finite at a dwell, where
  eq. (6.7) divides by th3' = 0 (the thesis switched to exactly this form there).
  ``P3 = T3 th3'``.  The thesis counts P3 into the differential, so its P3 is ours negated.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hymac.simulation import model as m

__all__ = ["SimulationResults", "cycle_figures", "steady_cycle", "steady_master_cycle", "write_outputs",
           "batch_figures", "steady_boundary"]


@dataclass(frozen=True, eq=False)
class SimulationResults:
    """Time histories of one simulated run (all SI).

    Attributes
    ----------
    name : str
        Motion / run name used in file names.
    time : ndarray
        Outer-step instants. [s]
    period : float
        Cycle time. [s]
    states : ndarray, shape (n, N_STATE)
        Raw states (:mod:`hymac.simulation.model`).
    series : dict of str -> ndarray
        Named histories (see :data:`SERIES_UNITS`).
    cycles_to_steady_state : int or None
        First cycle (1-based) that ends in the state it started from, within
        ``steady_tolerance`` of each component's size (speeds, currents, following error,
        crank angle mod 2 pi; master cycles of theta_1 for an electronic cam); None if none
        did -- e.g. a time-indexed command with the constant-speed motor off its design
        speed makes the crank drift against the command, so no cycle repeats.
    steady_tolerance : float
        Relative tolerance of that test. [-]
    integration : dict
        ``outer_step``, ``inner_step`` [s], ``method``, and ``estimated_error`` (per
        state, the Richardson estimate from a run at half the inner step) and, when asked
        for, ``reference_error`` (against DOP853 rtol 1e-12).
    output_unit : {"m", "rad"}
        Unit of the linkage's output (``slider*`` series): a slider's position [m] or a
        rocker's angle [rad] (a four-bar).
    warnings : tuple of str
        What a designer must know before trusting the figures (e.g. a stalled motor).
    """

    name: str
    time: np.ndarray
    period: float
    states: np.ndarray
    series: dict
    cycles_to_steady_state: int | None
    steady_tolerance: float
    integration: dict = field(default_factory=dict)
    output_unit: str = "m"
    warnings: tuple = ()

    @property
    def cycles(self) -> int:
        return int(round((self.time[-1] - self.time[0]) / self.period))

    def cycle(self, k: int) -> slice:
        """Sample slice of cycle ``k`` (0-based), both ends included."""
        n = (self.time.size - 1) // self.cycles
        return slice(k * n, (k + 1) * n + 1)

    def settled(self) -> slice:
        """The last simulated cycle (the settled one when steady state was reached)."""
        return self.cycle(self.cycles - 1)

    def summary(self) -> dict:
        """Settled-cycle figures (the ``summary.json`` entry of this run)."""
        sl = self.settled()
        s = self.series
        t = self.time[sl]
        out = {}
        for key, motor in (("servo", "2"), ("constant_speed_motor", "1")):
            out[key] = cycle_figures(t, s["torque" + motor][sl], s["omega" + motor][sl])
        out["crank"] = cycle_figures(t, s["torque3"][sl], s["omega3"][sl])
        fe = s["following_error"][sl]
        out["following_error_rad"] = {"max": float(np.max(np.abs(fe))),
                                      "rms": float(np.sqrt(_mean(t, fe * fe)))}
        if "slider_error" in s:
            key = "slider_error_m" if self.output_unit == "m" else "output_error_rad"
            out[key] = {"max": float(np.max(np.abs(s["slider_error"][sl])))}
            out["slider_relative_error"] = {
                "max": float(np.max(np.abs(s["slider_relative_error"][sl])))}
        out["cycles_to_steady_state"] = self.cycles_to_steady_state
        out["cycles_simulated"] = self.cycles
        out["warnings"] = list(self.warnings)
        out["integration"] = _jsonable(self.integration)
        return out


#: Units of :attr:`SimulationResults.series`.
SERIES_UNITS = {
    "time": "s", "theta1": "rad", "omega1": "rad/s", "current1": "A", "theta2": "rad",
    "omega2": "rad/s", "current2": "A", "alpha1": "rad/s^2", "alpha2": "rad/s^2",
    "voltage1": "V", "voltage2": "V",
    "theta2_command": "rad", "omega2_command": "rad/s", "following_error": "rad",
    "theta3": "rad", "omega3": "rad/s", "alpha3": "rad/s^2", "slider": "m",
    "theta3_design": "rad", "omega3_design": "rad/s", "slider_design": "m",
    "slider_error": "m", "slider_relative_error": "-", "torque1": "N m", "torque2": "N m",
    "torque3": "N m", "power1": "W", "power2": "W", "power3": "W",
    "load_torque": "N m",
}
_OUTPUT_SERIES = ("slider", "slider_design", "slider_error")


def series_unit(name: str, output_unit: str = "m") -> str:
    """Unit of series ``name``; the output series take the linkage's output unit."""
    return output_unit if name in _OUTPUT_SERIES else SERIES_UNITS[name]


def _mean(t, y) -> float:
    span = t[-1] - t[0]
    return float(np.trapezoid(y, t) / span) if span > 0 else float(np.mean(y))


def cycle_figures(t, torque, speed) -> dict:
    """Torque, speed, power and energy figures of a motor over one cycle, from samples
    ``t`` [s], ``torque`` [N m] and ``speed`` [rad/s].

    ``energy_J.motoring`` is the integral of max(P, 0), ``regenerating`` of min(P, 0)
    (<= 0), by the trapezoidal rule on the outer-step samples.
    """
    p = torque * speed
    return {
        "torque_Nm": {"min": float(np.min(torque)), "max": float(np.max(torque)),
                      "rms": float(math.sqrt(_mean(t, torque * torque)))},
        "speed_rad_s": {"min": float(np.min(speed)), "max": float(np.max(speed))},
        "power_W": {"min": float(np.min(p)), "max": float(np.max(p))},
        "energy_J": {"motoring": float(np.trapezoid(np.maximum(p, 0.0), t)),
                     "regenerating": float(np.trapezoid(np.minimum(p, 0.0), t))},
    }


def steady_cycle(time, period, histories, tolerance) -> int | None:
    """First cycle (1-based) that repeats its predecessor: for every history h,
    ``max |h_k - h_(k-1)| <= tolerance * max(max |h_k|, floor)``; None if none does.

    Parameters
    ----------
    time : ndarray
        Outer-step instants spanning whole cycles. [s]
    period : float
        [s]
    histories : sequence of ndarray
        Periodic quantities (speeds, currents, following error).
    tolerance : float
        Relative tolerance. [-]
    """
    cycles = int(round((time[-1] - time[0]) / period))
    if cycles < 2:
        return None
    n = (time.size - 1) // cycles
    for k in range(1, cycles):
        ok = True
        for h in histories:
            a, b = h[k * n:(k + 1) * n + 1], h[(k - 1) * n:k * n + 1]
            scale = max(float(np.max(np.abs(a))), 1e-9)
            if float(np.max(np.abs(a - b))) > tolerance * scale:
                ok = False
                break
        if ok:
            return k + 1
    return None


def steady_boundary(boundaries, scales, tolerance, wrapped=()) -> int | None:
    """Periodic steady state from the states at the cycle boundaries (a Poincare section).

    The model is periodic in time (time command) or autonomous in the master angle
    (electronic cam), so a cycle that ends in the state it started from repeats for ever:
    cycle j (1-based) is steady when ``|b_j - b_(j-1)| <= tolerance * scale`` for every
    component, ``b_j`` the state at its end.

    Parameters
    ----------
    boundaries : ndarray, shape (cycles + 1, m)
        States at the cycle boundaries (row 0: the start).
    scales : ndarray, shape (m,)
        Size of each component (e.g. its largest magnitude over the last cycle).
    tolerance : float
        Relative tolerance. [-]
    wrapped : sequence of int
        Components that are angles compared modulo 2 pi (their scale is 2 pi).

    Returns
    -------
    int or None
        The first steady cycle; None if none is.
    """
    b = np.asarray(boundaries, dtype=float)
    sc = np.maximum(np.asarray(scales, dtype=float), 1e-9)
    for j in range(1, b.shape[0]):
        d = b[j] - b[j - 1]
        for w in wrapped:
            d[w] = (d[w] + math.pi) % (2 * math.pi) - math.pi
        if np.all(np.abs(d) <= tolerance * sc):
            return j
    return None


def steady_master_cycle(theta1, master_period, histories, tolerance, points=360) -> int | None:
    """:func:`steady_cycle` for an electronic cam: cycles are master cycles of ``theta1``
    [rad] (``master_period`` [rad]) and the ``histories`` are compared on a grid of
    ``points`` per cycle (linear interpolation) to ``tolerance``; None if theta_1 does not
    increase monotonically."""
    theta1 = np.asarray(theta1, dtype=float)
    if np.any(np.diff(theta1) <= 0):
        return None
    cycles = int(math.floor((theta1[-1] - theta1[0]) / master_period + 1e-9))
    if cycles < 2:
        return None
    u = np.linspace(0.0, master_period, points + 1)
    prev = None
    for k in range(cycles):
        grid = theta1[0] + k * master_period + u
        cur = [np.interp(grid, theta1, h) for h in histories]
        if prev is not None:
            ok = all(float(np.max(np.abs(a - b))) <= tolerance * max(float(np.max(np.abs(a))), 1e-9)
                     for a, b in zip(cur, prev))
            if ok:
                return k + 1
        prev = cur
    return None


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_outputs(results, directory) -> dict[str, Path]:
    """Write one ``<name>.csv`` per run of ``results`` (every series, SI units in the
    header) and a ``summary.json`` keyed by run name into ``directory``. Returns the written
    paths by name."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    summary = {}
    for r in results:
        keys = ["time"] + [k for k in SERIES_UNITS if k in r.series and k != "time"]
        path = out / f"{r.name}.csv"
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([f"{k} [{series_unit(k, r.output_unit)}]" for k in keys])
            cols = [r.time] + [r.series[k] for k in keys[1:]]
            for row in zip(*cols):
                w.writerow([f"{v:.9g}" for v in row])
        written[r.name] = path
        summary[r.name] = r.summary()
    path = out / "summary.json"
    path.write_text(json.dumps(_jsonable(summary), indent=2) + "\n")
    written["summary"] = path
    return written


def derived_series(time, states, plant_vector, J, dJ, theta2c, omega2c, load_torque,
                   accel) -> dict:
    """Named histories from the raw states (used by the orchestrator).

    ``accel`` is the state derivative at the samples (from :func:`model.rhs`).
    """
    p = plant_vector
    y = states
    k1, k2 = p[m.K1], p[m.K2]
    th3 = k1 * y[:, 0] + k2 * y[:, 3] + p[m.TH30]
    w3 = k1 * y[:, 1] + k2 * y[:, 4]
    a3 = k1 * accel[:, 1] + k2 * accel[:, 4]
    v2 = np.clip(p[m.KG2] * (theta2c - y[:, 3]) + p[m.KV2] * (omega2c - y[:, 4]),
                 -p[m.VMAX2], p[m.VMAX2])
    f3 = m.friction(w3, p[m.B3], p[m.C3], p[m.WS])
    t1 = p[m.KT1] * y[:, 2]
    t2 = p[m.KT2] * y[:, 5]
    t3 = J * a3 + 0.5 * dJ * w3 * w3 - load_torque + f3
    return {
        "theta1": y[:, 0], "omega1": y[:, 1], "current1": y[:, 2],
        "theta2": y[:, 3], "omega2": y[:, 4], "current2": y[:, 5],
        "voltage1": np.full(time.size, p[m.V1]), "voltage2": v2,
        "theta2_command": theta2c, "omega2_command": omega2c,
        "following_error": theta2c - y[:, 3],
        "alpha1": accel[:, 1], "alpha2": accel[:, 4],
        "theta3": th3, "omega3": w3, "alpha3": a3,
        "torque1": t1, "torque2": t2, "torque3": t3,
        "power1": t1 * y[:, 1], "power2": t2 * y[:, 4], "power3": t3 * w3,
        "load_torque": load_torque,
    }


def batch_figures(output, plants, command, period: float) -> dict:
    """Last-cycle figures of every run of a batch (:func:`hymac.simulation.api.simulate_batch`).

    Parameters
    ----------
    output : EngineOutput
        States of n runs spanning whole cycles.
    plants : ndarray, shape (n, N_PLANT)
        The plant rows of the runs.
    command : ServoCommand or sequence of ServoCommand
        The shared command or one per run.
    period : float
        [s]

    Returns
    -------
    dict of ndarray, shape (n,)
        ``servo_torque_rms``, ``servo_torque_max`` (largest |T2|) [N m], ``servo_speed_max``
        (largest |w2|) [rad/s], ``servo_power_max`` [W], ``following_error_max`` [rad],
        ``constant_speed_min``, ``constant_speed_max`` [rad/s], ``diverged`` (bool); NaN for
        diverged runs.
    """
    P = np.atleast_2d(np.asarray(plants, dtype=float))
    y = output.states
    t = output.time
    cycles = int(round((t[-1] - t[0]) / period))
    n_per = (t.size - 1) // cycles
    sl = slice((cycles - 1) * n_per, cycles * n_per + 1)
    ts, ys = t[sl], y[:, sl]
    cmds = list(command) if isinstance(command, (list, tuple)) else [command] * P.shape[0]
    fe = np.empty((P.shape[0], ts.size))
    for i, c in enumerate(cmds):
        thc, _ = c.evaluate(ts, ys[i, :, 0], ys[i, :, 1])
        fe[i] = thc - ys[i, :, 3]
    torque = P[:, m.KT2, None] * ys[:, :, 5]
    power = torque * ys[:, :, 4]
    span = ts[-1] - ts[0]
    out = {
        "servo_torque_rms": np.sqrt(np.trapezoid(torque * torque, ts, axis=1) / span),
        "servo_torque_max": np.max(np.abs(torque), axis=1),
        "servo_speed_max": np.max(np.abs(ys[:, :, 4]), axis=1),
        "servo_power_max": np.max(power, axis=1),
        "following_error_max": np.max(np.abs(fe), axis=1),
        "constant_speed_min": np.min(ys[:, :, 1], axis=1),
        "constant_speed_max": np.max(ys[:, :, 1], axis=1),
    }
    bad = output.status != 0
    for v in out.values():
        v[bad] = np.nan
    out["diverged"] = bad
    return out
