"""Drive figures: the one set of cycle figures of a motor (or the crank) that every command
reports, computed once by one rule.

From the samples of torque T [N m], speed w [rad/s] (and acceleration [rad/s^2]) over one
cycle, :func:`drive_figures` gives

* the ranges of torque, speed, acceleration and power P = T w -- the exact extremes when
  the caller has them (``extremes``), else the samples' extremes marked ``"sampled"`` with
  the sampling stated (:mod:`hymac.results.extremes`);
* the RMS (thermal) torque, sqrt(1/T_c integral T^2 dt);
* the energy delivered (motoring) and taken back (regenerating) per cycle, both positive:
  E_mot = integral max(P, 0) dt, E_reg = integral max(-P, 0) dt, so that
  E_mot - E_reg = integral P dt;
* the share of the cycle spent in each torque-speed quadrant.

One integration rule, time-weighted over the cycle: every series is taken as piecewise
linear between its samples (the trapezoid rule); a *periodic* series (samples of one period,
end point excluded, as in the inverse analysis) is closed by its first sample at t0 + T_c.
The positive and negative parts of the power are integrated over the linear pieces exactly,
split at their zero crossings (so no sign change is smeared over a step), and the quadrant
shares are the time shares of the linear pieces of w and T, split at their zero crossings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hymac.results.extremes import Extreme, Range

__all__ = ["DriveFigures", "drive_figures", "QUADRANTS", "INTEGRATION_RULE", "sampled_range",
           "periodic_energies", "positive_part_integral", "summary_schema"]

#: Torque-speed quadrants: I forward motoring, II reverse braking, III reverse motoring,
#: IV forward braking (speed, torque signs (+,+), (-,+), (-,-), (+,-)).
QUADRANTS = ("I", "II", "III", "IV")
_SIGNS = ((1, 1), (-1, 1), (-1, -1), (1, -1))

#: How the integral figures (RMS, energies, quadrant shares) are obtained.
INTEGRATION_RULE = ("time-weighted over the cycle: trapezoid over the samples (a periodic "
                    "series closed at t0 + T), power's positive and negative parts "
                    "integrated over the linear pieces split at their zero crossings")


@dataclass(frozen=True)
class DriveFigures:
    """Cycle figures of one drive (a motor, or the crank).

    Attributes
    ----------
    torque : Range
        Torque the drive generates. [N m]
    torque_rms : float
        RMS torque over the cycle, sqrt(1/T_c integral T^2 dt). [N m]
    speed : Range
        [rad/s]
    acceleration : Range or None
        [rad/s^2]; None where not known (a simulation reports speeds and torques).
    power : Range
        Mechanical power T w; > 0 motoring, < 0 regenerating. [W]
    energy_motoring : float
        Energy delivered per cycle, integral of max(P, 0) dt; >= 0. [J]
    energy_regenerating : float
        Energy taken back per cycle (braking), integral of max(-P, 0) dt; >= 0. [J]
    quadrants : dict of str -> float
        Time share of the cycle in each quadrant (:data:`QUADRANTS`); they sum to 1. [-]
    inertia : float or None
        Inertia on the drive's shaft. [kg m^2]
    inertia_obtained : str or None
        How the inertia was obtained (e.g. ``"rotor + J_a g^2 (eq. 4.2)"``).
    sampling : str
        The samples the figures were computed from, e.g. ``"360 points a cycle"``.
    integration : str
        The integration rule of the RMS, energy and quadrant figures
        (:data:`INTEGRATION_RULE`).
    duration : float
        The time integrated over (the cycle). [s]
    """

    torque: Range
    torque_rms: float
    speed: Range
    acceleration: Range | None
    power: Range
    energy_motoring: float
    energy_regenerating: float
    quadrants: dict
    inertia: float | None
    inertia_obtained: str | None
    sampling: str
    integration: str
    duration: float

    @property
    def mean_power(self) -> float:
        """Mean power over the cycle, (E_mot - E_reg) / T_c. [W]"""
        return (self.energy_motoring - self.energy_regenerating) / self.duration

    def to_dict(self) -> dict:
        """The ``summary.json`` form (units in the key names; see the package schema
        ``hymac/results/summary.schema.json``, definition ``drive_figures``)."""
        out = {"torque_Nm": {**_range_dict(self.torque), "rms": float(self.torque_rms)},
               "speed_rad_s": _range_dict(self.speed)}
        if self.acceleration is not None:
            out["acceleration_rad_s2"] = _range_dict(self.acceleration)
        out["power_W"] = _range_dict(self.power)
        out["energy_J"] = {"motoring": float(self.energy_motoring),
                           "regenerating": float(self.energy_regenerating)}
        out["quadrants"] = {k: float(v) for k, v in self.quadrants.items()}
        out["inertia_kg_m2"] = None if self.inertia is None else float(self.inertia)
        if self.inertia_obtained is not None:
            out["inertia_obtained"] = self.inertia_obtained
        out["obtained"] = {"sampling": self.sampling, "integration": self.integration,
                           "duration_s": float(self.duration)}
        return out


def _range_dict(r: Range) -> dict:
    return {"min": float(r.min.value), "max": float(r.max.value), "obtained": r.obtained,
            "extremes": {"min": r.min.to_dict(), "max": r.max.to_dict()}}


def sampled_range(t, y, sampling: str) -> Range:
    """The samples' extremes of ``y`` at times ``t``, marked ``"sampled"`` at ``sampling``."""
    y = np.asarray(y, float)
    i, j = int(np.argmin(y)), int(np.argmax(y))
    return Range(Extreme(float(y[i]), float(t[i]), "sampled", sampling=sampling),
                 Extreme(float(y[j]), float(t[j]), "sampled", sampling=sampling))


def positive_part_integral(h, p0, p1):
    """Integral of max(p, 0) over linear pieces from p0 to p1 of lengths h (exact)."""
    both = (p0 >= 0) & (p1 >= 0)
    out = np.where(both, 0.5 * h * (p0 + p1), 0.0)
    cross = (p0 > 0) != (p1 > 0)
    cross &= ~both & ~((p0 <= 0) & (p1 <= 0))
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(cross, p0 / (p0 - p1), 0.0)          # zero crossing, fraction of h
    out = out + np.where(cross & (p0 > 0), 0.5 * h * s * p0, 0.0)
    out = out + np.where(cross & (p1 > 0), 0.5 * h * (1.0 - s) * p1, 0.0)
    return out


def periodic_energies(power, step: float):
    """Motoring and regenerating energy per cycle of periodic power samples on an equal
    grid (end point excluded), along the last axis: the rule of :func:`drive_figures`
    for many designs at once (the batch routes).

    Parameters
    ----------
    power : array_like, shape (..., n)
        [W]
    step : float
        Sample spacing. [s]

    Returns
    -------
    (ndarray, ndarray)
        E_mot, E_reg, both >= 0, shape (...). [J]
    """
    p = np.asarray(power, float)
    p1 = np.roll(p, -1, axis=-1)
    h = np.full(p.shape, float(step))
    return (np.sum(positive_part_integral(h, p, p1), axis=-1),
            np.sum(positive_part_integral(h, -p, -p1), axis=-1))


def _crossing(a0, a1):
    """Fraction in (0, 1) where the linear piece a0 -> a1 changes sign, else NaN."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s = a0 / (a0 - a1)
    ok = (a0 * a1 < 0)
    return np.where(ok, s, np.nan)


def _quadrant_shares(h, w0, w1, q0, q1) -> dict:
    """Time shares of the quadrants for linear pieces of speed (w0 -> w1) and torque
    (q0 -> q1) of lengths h.  A stretch with zero speed (or torque) counts half to each
    neighbouring quadrant."""
    n = h.size
    br = np.column_stack([np.zeros(n), _crossing(w0, w1), _crossing(q0, q1), np.ones(n)])
    br = np.where(np.isnan(br), 1.0, br)
    br.sort(axis=1)
    mid = 0.5 * (br[:, :-1] + br[:, 1:])
    length = np.diff(br, axis=1) * h[:, None]
    wm = np.sign(w0[:, None] + mid * (w1 - w0)[:, None])
    qm = np.sign(q0[:, None] + mid * (q1 - q0)[:, None])
    total = float(np.sum(h))
    shares = {}
    for q, (sw, sq) in zip(QUADRANTS, _SIGNS):
        ww = np.where(wm == sw, 1.0, np.where(wm == 0, 0.5, 0.0))
        wq = np.where(qm == sq, 1.0, np.where(qm == 0, 0.5, 0.0))
        shares[q] = float(np.sum(ww * wq * length) / total)
    return shares


def drive_figures(t, torque, speed, acceleration=None, *, periodic: bool,
                  period: float | None = None, extremes: dict | None = None,
                  inertia: float | None = None, inertia_obtained: str | None = None,
                  sampling: str | None = None, integrals: dict | None = None) -> DriveFigures:
    """The :class:`DriveFigures` of one drive over one cycle.

    Parameters
    ----------
    t : array_like
        Sample times, increasing. [s]
    torque, speed : array_like
        Torque [N m] and speed [rad/s] at ``t``.
    acceleration : array_like or None
        [rad/s^2]
    periodic : bool
        True: the samples cover one period with the end point excluded, and the series is
        closed by its first sample at ``t[0] + period``.  False: the samples span the
        cycle with both ends included (a simulated cycle).
    period : float or None
        The period of a periodic series; None = ``len(t) * (t[1] - t[0])`` (equal steps). [s]
    extremes : dict of str -> Range, or None
        Exact ranges where the caller has them, keyed ``"torque"``, ``"speed"``,
        ``"acceleration"``, ``"power"``; the others are the samples' extremes.
    inertia : float or None
        Inertia on the shaft. [kg m^2]
    inertia_obtained : str or None
        How the inertia was obtained.
    sampling : str or None
        How the samples were taken, e.g. ``"every 1.667 ms"``; None = stated from ``t``.
    integrals : dict or None
        The RMS torque and the energies where the caller integrated the motion itself
        (``torque_rms``, ``energy_motoring``, ``energy_regenerating``, ``integration``: the
        rule and its bound; optionally ``quadrants``, the shares so integrated); None = the
        trapezoid over the samples (the quadrant shares: the samples' unless given).

    Returns
    -------
    DriveFigures
    """
    t = np.asarray(t, float)
    q = np.asarray(torque, float)
    w = np.asarray(speed, float)
    if t.ndim != 1 or t.size < 2 or q.shape != t.shape or w.shape != t.shape:
        raise ValueError("t, torque and speed must be 1-D arrays of the same length >= 2")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must increase")
    a = None if acceleration is None else np.asarray(acceleration, float)
    p = q * w
    if periodic:
        T = float(len(t) * (t[1] - t[0])) if period is None else float(period)
        if not T > t[-1] - t[0]:
            raise ValueError(f"period = {T!r}: must exceed the span of the samples")
        tc = np.append(t, t[0] + T)
        qc, wc, pc = np.append(q, q[0]), np.append(w, w[0]), np.append(p, p[0])
        if sampling is None:
            sampling = f"{len(t)} points a cycle"
    else:
        tc, qc, wc, pc = t, q, w, p
        if sampling is None:
            step = float(np.mean(np.diff(t)))
            sampling = f"{len(t) - 1} steps a cycle, every {step * 1e3:.4g} ms"
    h = np.diff(tc)
    duration = float(tc[-1] - tc[0])
    rms = float(np.sqrt(np.sum(0.5 * h * (qc[:-1] ** 2 + qc[1:] ** 2)) / duration))
    e_mot = float(np.sum(positive_part_integral(h, pc[:-1], pc[1:])))
    e_reg = float(np.sum(positive_part_integral(h, -pc[:-1], -pc[1:])))
    shares = _quadrant_shares(h, wc[:-1], wc[1:], qc[:-1], qc[1:])
    integration = INTEGRATION_RULE
    if integrals is not None:
        rms, e_mot, e_reg = (float(integrals[k]) for k in
                             ("torque_rms", "energy_motoring", "energy_regenerating"))
        integration = str(integrals["integration"])
        if "quadrants" in integrals:
            shares = {k: float(integrals["quadrants"][k]) for k in QUADRANTS}
    ex = dict(extremes or {})
    unknown = set(ex) - {"torque", "speed", "acceleration", "power"}
    if unknown:
        raise ValueError(f"extremes: unknown quantity {sorted(unknown)}")
    for key, r in ex.items():
        if not isinstance(r, Range):
            raise ValueError(f"extremes[{key!r}] must be a Range")

    def rng(key, y):
        return ex[key] if key in ex else sampled_range(t, y, sampling)

    return DriveFigures(
        torque=rng("torque", q), torque_rms=rms, speed=rng("speed", w),
        acceleration=None if a is None else rng("acceleration", a),
        power=rng("power", p), energy_motoring=e_mot, energy_regenerating=e_reg,
        quadrants=shares, inertia=None if inertia is None else float(inertia),
        inertia_obtained=inertia_obtained, sampling=sampling, integration=integration,
        duration=duration)


def summary_schema() -> dict:
    """The JSON Schema of ``summary.json`` shipped with the package
    (``hymac/results/summary.schema.json``; definition ``drive_figures`` is
    :meth:`DriveFigures.to_dict`)."""
    import json
    from importlib.resources import files
    return json.loads(files("hymac.results").joinpath("summary.schema.json").read_text())
