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

from hymac.io import output_file
from hymac.results.extremes import Extreme, Range
from hymac.results.figures import positive_part_integral as _pos_part
from hymac.results.figures import drive_figures
from hymac.simulation import model as m

__all__ = ["SimulationResults", "cycle_figures", "dense_range", "run_key", "steady_cycle", "steady_master_cycle", "write_outputs",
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
    dense : dict
        The settled cycle at every inner RK4 step (the run's own steps, re-integrated from
        the state at the start of that cycle): ``time``, ``torque1..3``, ``omega1..3``,
        ``alpha1..3``, the torque rates ``dtorque1``, ``dtorque2`` (Kt dI/dt from the
        model), ``inner_step`` and the shaft inertias ``inertia1``, ``inertia2`` [kg m^2]
        (None for an absent motor); empty when not recorded.  The peaks and integrals of
        :meth:`figures` are read from it.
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
    dense: dict = field(default_factory=dict)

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

    def figures(self, dense: bool = True) -> dict:
        """Settled-cycle :class:`~hymac.results.figures.DriveFigures` of ``servo``,
        ``constant_speed_motor`` and ``crank``.

        From the dense solution (:attr:`dense`) when recorded: the motors' torque, speed
        and power extremes are those of the cubic Hermite interpolant of the inner-step
        RK4 solution (value and model derivative at every inner step), marked ``"exact"``
        with that stated; the crank's (whose torque rate the model does not give) and
        every acceleration are the inner-step samples' extremes (``"sampled"``); the RMS
        and energies are integrated over the inner steps.  Without it (or with ``dense``
        False), everything is read from the outer-step samples (``"sampled"``).
        """
        d = self.dense if dense else {}
        if d:
            t, h = d["time"], d["inner_step"]
            step = f"RK4 inner steps every {h * 1e3:.4g} ms"
            herm = f"dense RK4 solution: cubic Hermite interpolant of the {step}"
            out = {}
            for key, k in (("servo", "2"), ("constant_speed_motor", "1")):
                q, w, a, dq = d["torque" + k], d["omega" + k], d["alpha" + k], d["dtorque" + k]
                ex = {"torque": dense_range(t, q, dq, herm),
                      "speed": dense_range(t, w, a, herm),
                      "power": dense_range(t, q * w, dq * w + q * a, herm)}
                out[key] = drive_figures(
                    t, q, w, a, periodic=False, extremes=ex, sampling=step,
                    inertia=d.get("inertia" + k),
                    inertia_obtained=("the plant's: all inertia turning with the shaft "
                                      "(rotor, reflected annulus J_a g^2 where it drives the "
                                      "casing)") if d.get("inertia" + k) is not None else None)
            out["crank"] = drive_figures(t, d["torque3"], d["omega3"], d["alpha3"],
                                         periodic=False, sampling=step)
            return out
        sl = self.settled()
        s, t = self.series, self.time[sl]
        step = f"outer steps every {(t[1] - t[0]) * 1e3:.4g} ms"
        return {key: drive_figures(t, s["torque" + k][sl], s["omega" + k][sl],
                                   s["alpha" + k][sl] if "alpha" + k in s else None,
                                   periodic=False, sampling=step)
                for key, k in (("servo", "2"), ("constant_speed_motor", "1"), ("crank", "3"))}

    def summary(self) -> dict:
        """Settled-cycle figures (the ``summary.json`` entry of this run)."""
        sl = self.settled()
        s = self.series
        t = self.time[sl]
        out = {key: f.to_dict() for key, f in self.figures().items()}
        fe = s["following_error"][sl]
        obtained = f"sampled at the outer steps, every {(t[1] - t[0]) * 1e3:.4g} ms"
        out["following_error_rad"] = {"max": float(np.max(np.abs(fe))),
                                      "rms": float(np.sqrt(_mean(t, fe * fe))),
                                      "obtained": obtained}
        if "slider_error" in s:
            key = "slider_error_m" if self.output_unit == "m" else "output_error_rad"
            out[key] = {"max": float(np.max(np.abs(s["slider_error"][sl]))),
                        "obtained": obtained}
            out["slider_relative_error"] = {
                "max": float(np.max(np.abs(s["slider_relative_error"][sl]))),
                "obtained": obtained}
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
    ``t`` [s] (both ends of the cycle included), ``torque`` [N m] and ``speed`` [rad/s]:
    :func:`hymac.results.figures.drive_figures` in its ``summary.json`` form (regenerating
    energy positive, the samples' extremes marked ``"sampled"``)."""
    return drive_figures(np.asarray(t, float), np.asarray(torque, float),
                         np.asarray(speed, float), periodic=False).to_dict()


def dense_range(t, y, dy, sampling: str) -> Range:
    """Extremes of the cubic Hermite interpolant through values ``y`` and derivatives
    ``dy`` at ``t`` (the dense output of a fixed-step RK4 solution): the sample extreme
    refined by the roots of the interpolant's derivative on its two neighbouring steps.

    Returns
    -------
    Range
        Marked ``"exact"`` (the extreme of the dense solution) with ``sampling`` stating
        how it was read.
    """
    t, y, dy = (np.asarray(a, float) for a in (t, y, dy))

    def best(sign):
        i = int(np.argmax(sign * y))
        val, at = y[i], t[i]
        for j in (i - 1, i):
            if j < 0 or j + 1 >= t.size:
                continue
            hh = t[j + 1] - t[j]
            f0, f1, m0, m1 = y[j], y[j + 1], hh * dy[j], hh * dy[j + 1]
            c2 = 6 * f0 + 3 * m0 - 6 * f1 + 3 * m1
            c1 = -6 * f0 - 4 * m0 + 6 * f1 - 2 * m1
            for u in np.roots([c2, c1, m0]) if (c2 or c1) else ():
                if abs(u.imag) > 1e-12 or not 0.0 < u.real < 1.0:
                    continue
                u = u.real
                v = ((2 * u ** 3 - 3 * u ** 2 + 1) * f0 + (u ** 3 - 2 * u ** 2 + u) * m0
                     + (-2 * u ** 3 + 3 * u ** 2) * f1 + (u ** 3 - u ** 2) * m1)
                if sign * v > sign * val:
                    val, at = v, t[j] + u * hh
        return Extreme(float(val), float(at), "exact", sampling=sampling)

    return Range(best(-1.0), best(1.0))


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


#: Arrangement names a run name may carry (``<motion>-<arrangement>[-<variant>...]``).
_ARRANGEMENTS = ("hybrid", "programmable", "reversed", "constant")


def run_key(result) -> tuple[str, str, str]:
    """(motion, arrangement, command variant) of a run ``result`` (a
    :class:`SimulationResults`), the keys of ``summary.json``
    (``motions.<m>.arrangements.<arr>.<variant>``).  From a run named
    ``<motion>-<arrangement>[-<extra>...][-cam]`` (:func:`hymac.simulation.cases.motion_setup`
    names its runs so): the variant is ``"cam"`` (electronic cam) or ``"time"``
    (time-indexed command), followed by any extra parts (``"cam-Ja2"``); a name without an
    arrangement part keys its motion by the whole name under ``"hybrid"``."""
    parts = result.name.split("-")
    kind = "cam" if result.integration.get("command") == "master" else "time"
    i = next((j for j in range(1, len(parts)) if parts[j] in _ARRANGEMENTS), None)
    if i is not None:       # a motion name may itself contain '-'
        motion, arrangement = "-".join(parts[:i]), parts[i]
        extra = [x for x in parts[i + 1:] if x != "cam"]
    else:
        motion, arrangement, extra = result.name, "hybrid", []
    return motion, arrangement, "-".join([kind, *extra])


def write_outputs(results, directory) -> dict[str, Path]:
    """Write one ``<name>.csv`` per run of ``results`` (every series, SI units in the
    header) and a ``summary.json`` keyed ``motions.<m>.arrangements.<arr>.<variant>``
    (:func:`run_key`; each entry names its ``run`` and ``csv``) into ``directory``.
    Returns the written paths by run name (and ``"summary"``)."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    summary = {"motions": {}}
    for r in results:
        keys = ["time"] + [k for k in SERIES_UNITS if k in r.series and k != "time"]
        path = output_file(out, f"{r.name}.csv")
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([f"{k} [{series_unit(k, r.output_unit)}]" for k in keys])
            cols = [r.time] + [r.series[k] for k in keys[1:]]
            for row in zip(*cols):
                w.writerow([f"{v:.9g}" for v in row])
        written[r.name] = path
        motion, arrangement, variant = run_key(r)
        entry = {"run": r.name, "csv": path.name, **r.summary()}
        summary["motions"].setdefault(motion, {"arrangements": {}})["arrangements"] \
            .setdefault(arrangement, {})[variant] = entry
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
    th3 = m.crank_angle(p, y[:, m.THETA1], y[:, m.THETA2])
    w3 = m.crank_speed(p, y[:, m.OMEGA1], y[:, m.OMEGA2])
    a3 = m.crank_speed(p, accel[:, m.OMEGA1], accel[:, m.OMEGA2])     # d/dt of w3 = k1 w1 + k2 w2
    v2 = np.clip(p[m.KG2] * (theta2c - y[:, m.THETA2]) + p[m.KV2] * (omega2c - y[:, m.OMEGA2]),
                 -p[m.VMAX2], p[m.VMAX2])
    f3 = m.friction(w3, p[m.B3], p[m.C3], p[m.WS])
    t1 = p[m.KT1] * y[:, m.CURRENT1]
    t2 = p[m.KT2] * y[:, m.CURRENT2]
    t3 = J * a3 + 0.5 * dJ * w3 * w3 - load_torque + f3
    return {
        "theta1": y[:, m.THETA1], "omega1": y[:, m.OMEGA1], "current1": y[:, m.CURRENT1],
        "theta2": y[:, m.THETA2], "omega2": y[:, m.OMEGA2], "current2": y[:, m.CURRENT2],
        "voltage1": np.full(time.size, p[m.V1]), "voltage2": v2,
        "theta2_command": theta2c, "omega2_command": omega2c,
        "following_error": theta2c - y[:, m.THETA2],
        "alpha1": accel[:, m.OMEGA1], "alpha2": accel[:, m.OMEGA2],
        "theta3": th3, "omega3": w3, "alpha3": a3,
        "torque1": t1, "torque2": t2, "torque3": t3,
        "power1": t1 * y[:, m.OMEGA1], "power2": t2 * y[:, m.OMEGA2], "power3": t3 * w3,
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
        ``servo_torque_rms_Nm`` (the rule of :func:`hymac.results.figures.drive_figures`,
        trapezoid over the cycle), ``servo_torque_peak_Nm`` (largest |T2|),
        ``servo_speed_peak_rad_s`` (largest |w2|), ``servo_power_max_W``,
        ``servo_energy_motoring_J``, ``servo_energy_regenerating_J`` (>= 0),
        ``following_error_max_rad``, ``constant_speed_min_rad_s``,
        ``constant_speed_max_rad_s``, ``diverged`` (bool); NaN for diverged runs; and
        ``sampling`` (str): the batch records only the outer steps, so its extremes are
        those samples' (``"sampled"``), not the dense solution's of
        :meth:`SimulationResults.figures`.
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
    h = np.diff(ts)
    e_mot = np.array([np.sum(_pos_part(h, pw[:-1], pw[1:])) for pw in power])
    e_reg = np.array([np.sum(_pos_part(h, -pw[:-1], -pw[1:])) for pw in power])
    out = {
        "servo_torque_rms_Nm": np.sqrt(np.trapezoid(torque * torque, ts, axis=1) / span),
        "servo_torque_peak_Nm": np.max(np.abs(torque), axis=1),
        "servo_speed_peak_rad_s": np.max(np.abs(ys[:, :, 4]), axis=1),
        "servo_power_max_W": np.max(power, axis=1),
        "servo_energy_motoring_J": e_mot,
        "servo_energy_regenerating_J": e_reg,
        "following_error_max_rad": np.max(np.abs(fe), axis=1),
        "constant_speed_min_rad_s": np.min(ys[:, :, 1], axis=1),
        "constant_speed_max_rad_s": np.max(ys[:, :, 1], axis=1),
    }
    bad = output.status != 0
    for v in out.values():
        v[bad] = np.nan
    out["diverged"] = bad
    out["sampling"] = f"sampled at the outer steps, every {output.outer_step * 1e3:.4g} ms"
    return out
