"""The integral figures a two-input closed-loop run prints -- RMS torques, energies,
quadrant shares, the currents' RMS and the currents' and voltages' extremes, the servo's
following error -- taken over
its last crank turn at every step (:func:`last_turn_integrals`, called by
:func:`~hymac.simulation.two_input_machine.run_machine`), beside the extremes of
:mod:`hymac.simulation.two_input_peaks`.

*The turn and its pieces.*  The turn is the peaks' (``q1_start + 2 pi (k - 1) ...
q1_start + 2 pi k``, its ends located on the cubic Hermite interpolant of ``(t, q1, q1')``,
:func:`~hymac.simulation.two_input_settling._crossing`), in the same runs recorded at every
step.  A figure jumps or turns a corner only at the process load's located switches; the
record is cut there into pieces, each smooth, and every integral is a sum over the pieces'
parts inside the turn.  A turn's end is not a switch: the piece runs on across it, so the
samples beyond the end take part.

*The rule* (:func:`piece_integral`).  On each piece the samples are interpolated by the
not-a-knot cubic spline through the piece's samples (every step of the run), integrated
exactly between the cuts; at a switch the end polynomial is extrapolated from the piece's
own side (a one-sided rule: nothing of the other side's values is smeared across the
jump).  Its error is ``O(h^4)`` for a ``C^4`` integrand, the order of RK4's solution, so
the quadrature adds no error of a lower order than the trajectory's own.  The positive
and negative parts of the power (``E_mot = int max(P, 0) dt``, ``E_reg = int max(-P, 0)
dt``) are integrated between the interpolant's roots, and the quadrant shares are the
time shares between the roots of the speed's and the torque's interpolants; the RMS is
``sqrt(int T^2 dt / duration)`` with ``T^2`` interpolated.  The ac cascade's servo current
(and its torque and power) is the exception: its voltage is held between the current-loop
samples, so the current has a corner at every sample, and it is interpolated linearly
there (the trapezoid rule, ``O(h^2)``, split at the roots).

*The bound.*  Each integral is repeated with every other sample of each piece (the cuts
kept): ``bound = F |I(h) - I(2h)| + round-off``, ``F = 1 / (1 - 2^-1/2)``
(:data:`~hymac.simulation.steps.BOUND_FACTOR`, the project's step-halving factor, valid
for any order ``p >= 1/2``; here the quadrature's error at ``h`` is ``|I(h) - I(2h)| /
(2^p - 1)``, ``p = 4`` or ``2``, so ``F`` is generous).  It bounds the quadrature of the
recorded trajectory, not the integrator's error of that trajectory (the run's
step-halving line states that for the output error).  The RMS's bound is the integral's
carried through the square root: ``d(rms) = d(int T^2) / (2 rms duration)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hymac.results.figures import QUADRANTS
from hymac.simulation.steps import BOUND_FACTOR

__all__ = ["TurnIntegrals", "DriveIntegrals", "last_turn_integrals", "turn_integrals",
           "piece_integral", "turn_integral", "RULE", "HELD_RULE", "electrical_record"]

#: How the integrals are obtained on a smooth piece, and on the ac cascade's held series.
RULE = ("not-a-knot cubic spline through every step of each piece between the load's "
        "located switches (one-sided at them), integrated exactly, O(h^4)")
HELD_RULE = ("the servo's current, torque and power linear between the current-loop "
             "samples (held voltage: a corner at each), O(h^2)")

#: Share of ``int |y| dt`` added to every bound for round-off. [-]
_ROUNDOFF = 64.0 * np.finfo(float).eps


def _poly(tt, yy, linear: bool):
    """The interpolant of one piece's samples as a scipy ``PPoly``: the not-a-knot cubic
    spline (fewer samples: the polynomial through them), linear for ``linear``; one sample:
    the constant (for ``linear`` too: ``make_interp_spline(k=1)`` of one sample returned
    uninitialised coefficients, a random RMS up to 1e+119 N m)."""
    from scipy.interpolate import PPoly, make_interp_spline

    k = min(1 if linear else 3, len(tt) - 1)
    if k == 0:
        return PPoly(np.array([[float(yy[0])]]), np.array([tt[0], tt[0] + 1.0]))
    return PPoly.from_spline(make_interp_spline(tt, yy, k=k))


def _roots(p, t0: float, t1: float) -> np.ndarray:
    """The sign changes of the interpolant ``p`` inside ``(t0, t1)``, sorted."""
    r = np.asarray(p.roots(discontinuity=False, extrapolate=True), float)
    r = r[np.isfinite(r) & (r > t0) & (r < t1)]
    return np.unique(r)


def _rules(tt, yy, t0, t1, linear, want):
    """``want`` of the interpolant of ``(tt, yy)`` over ``[t0, t1]``: ``"int"`` its
    integral, ``"pos"`` / ``"neg"`` those of its positive and negative parts."""
    p = _poly(tt, yy, linear)
    out = {}
    if "int" in want:
        out["int"] = float(p.integrate(t0, t1, extrapolate=True))
    if "pos" in want or "neg" in want:
        cuts = np.concatenate(([t0], _roots(p, t0, t1), [t1]))
        parts = np.array([p.integrate(a, b, extrapolate=True)
                          for a, b in zip(cuts[:-1], cuts[1:])])
        out["pos"] = float(np.sum(parts[parts > 0]))
        out["neg"] = float(-np.sum(parts[parts < 0]))
    return out


def _coarse(n: int) -> np.ndarray:
    """Every other sample of ``n``, the last kept (the halved rule's nodes)."""
    idx = np.arange(0, n, 2)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def piece_integral(tt, yy, t0: float, t1: float, linear: bool = False,
                   want=("int",)) -> dict:
    """The integrals ``want`` (``"int"``, ``"pos"``, ``"neg"``: of ``y``, of ``max(y, 0)``,
    of ``max(-y, 0)``) over ``[t0, t1]`` of one smooth piece sampled at ``tt`` (increasing,
    the piece's samples; ``t0``, ``t1`` may lie beyond them: the end polynomials
    extrapolated, a one-sided rule), by the module docstring's rule, and each one's bound
    (``"int_bound"`` ...) from the rule on every other sample.  [unit of y times s]"""
    tt, yy = np.asarray(tt, float), np.asarray(yy, float)
    fine = _rules(tt, yy, t0, t1, linear, want)
    out = dict(fine)
    scale = float(np.sum(np.abs(yy))) * (t1 - t0) / max(len(yy), 1)
    if len(tt) >= 3:
        idx = _coarse(len(tt))
        coarse = _rules(tt[idx], yy[idx], t0, t1, linear, want)
    else:                          # too few samples to halve: the next lower rule
        coarse = _rules(tt, yy, t0, t1, True, want) if not linear and len(tt) > 1 else \
            {k: 0.0 for k in fine}
    for k in fine:
        out[k + "_bound"] = float(BOUND_FACTOR * abs(fine[k] - coarse[k]) + _ROUNDOFF * scale)
    return out


def _pieces(rec, ta: float, tb: float):
    """The pieces of the joined record ``rec`` between its located switches that overlap
    ``[ta, tb]``: ``(index array of the piece's samples near the overlap, lo, hi)``, the
    overlap ``[lo, hi]``."""
    t = rec["t"]
    sw = np.asarray(rec["switches"], float)
    edges = np.concatenate(([-np.inf], np.sort(sw), [np.inf]))
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        lo, hi = max(a, ta), min(b, tb)
        if not lo < hi:
            continue
        inside = np.nonzero((t > a) & (t < b))[0] if math.isfinite(a) else \
            np.nonzero(t < b)[0]
        if len(inside) == 0:
            continue
        # the samples over the overlap and three beyond each end (the piece's own)
        i0 = max(int(np.searchsorted(t, lo, side="right")) - 4, int(inside[0]))
        i1 = min(int(np.searchsorted(t, hi, side="left")) + 4, int(inside[-1]) + 1)
        out.append((np.arange(i0, i1), lo, hi))
    return out


def turn_integral(rec, y, ta: float, tb: float, linear: bool = False,
                  want=("int",)) -> dict:
    """:func:`piece_integral` of the series ``y`` (on ``rec["t"]``) summed over the pieces
    of ``[ta, tb]`` (:func:`_pieces`), bounds added."""
    t = rec["t"]
    y = np.asarray(y, float)
    tot = {}
    for idx, lo, hi in _pieces(rec, ta, tb):
        for k, v in piece_integral(t[idx], y[idx], lo, hi, linear, want).items():
            tot[k] = tot.get(k, 0.0) + v
    return tot


def _quadrant_times(rec, w, q, ta, tb, linear_q: bool) -> dict:
    """The time in each quadrant of (speed ``w``, torque ``q``) over ``[ta, tb]``: the
    pieces' intervals between the roots of both interpolants, classified at their
    midpoints (a zero stretch counts half to each side, as
    :func:`hymac.results.figures.drive_figures`), with their halving bounds. [s]"""
    from hymac.results.figures import _SIGNS

    t = rec["t"]

    def times(tt, ww, qq, lo, hi, linear):
        pw, pq = _poly(tt, ww, False), _poly(tt, qq, linear)
        cuts = np.unique(np.concatenate(([lo], _roots(pw, lo, hi), _roots(pq, lo, hi), [hi])))
        mid = 0.5 * (cuts[:-1] + cuts[1:])
        length = np.diff(cuts)
        sw, sq = np.sign(pw(mid, extrapolate=True)), np.sign(pq(mid, extrapolate=True))
        out = {}
        for name, (a, b) in zip(QUADRANTS, _SIGNS):
            ww_ = np.where(sw == a, 1.0, np.where(sw == 0, 0.5, 0.0))
            wq_ = np.where(sq == b, 1.0, np.where(sq == 0, 0.5, 0.0))
            out[name] = float(np.sum(ww_ * wq_ * length))
        return out
    fine = {k: 0.0 for k in QUADRANTS}
    bound = dict(fine)
    for idx, lo, hi in _pieces(rec, ta, tb):
        f = times(t[idx], w[idx], q[idx], lo, hi, linear_q)
        c = times(*(x[idx][_coarse(len(idx))] for x in (t, w, q)), lo, hi, linear_q) \
            if len(idx) >= 3 else f
        for k in QUADRANTS:
            fine[k] += f[k]
            bound[k] += BOUND_FACTOR * abs(f[k] - c[k])
    return fine, bound


@dataclass(frozen=True)
class DriveIntegrals:
    """One motor shaft's integral figures over the turn (module docstring).

    Attributes
    ----------
    torque_rms, torque_rms_bound : float
        ``sqrt(int T^2 dt / duration)`` and its quadrature bound. [N m]
    energy_motoring, energy_regenerating : float
        ``int max(P, 0) dt``, ``int max(-P, 0) dt``, ``P = T n q'``. [J]
    energy_motoring_bound, energy_regenerating_bound : float
        Their quadrature bounds. [J]
    quadrants, quadrants_bound : dict
        The time share of each quadrant (:data:`~hymac.results.figures.QUADRANTS`) and its
        bound. [-]
    rule : str
        The rule (:data:`RULE`, or with :data:`HELD_RULE` for the ac servo).
    speed_mean : float
        ``int |w| dt / duration``, the shaft's mean speed (the servo's continuous-torque
        rating's speed, :mod:`hymac.simulation.two_input_ratings`). [rad/s]
    """

    torque_rms: float
    torque_rms_bound: float
    energy_motoring: float
    energy_motoring_bound: float
    energy_regenerating: float
    energy_regenerating_bound: float
    quadrants: dict
    quadrants_bound: dict
    rule: str
    speed_mean: float = math.nan

    def integration(self, obtained: str) -> str:
        """The ``integration`` label of the drive's figures: how and their bounds."""
        return (f"{obtained}: {self.rule}; quadrature error (every other sample, x 3.41) "
                f"<= {self.torque_rms_bound:.2g} N m in the RMS torque, "
                f"{self.energy_motoring_bound:.2g} / {self.energy_regenerating_bound:.2g} J "
                f"in the motoring / regenerating energy, "
                f"{max(self.quadrants_bound.values()):.2g} in a quadrant share")

    def to_integrals(self, obtained: str) -> dict:
        """The ``integrals`` of :func:`hymac.results.figures.drive_figures`."""
        return {"torque_rms": self.torque_rms, "energy_motoring": self.energy_motoring,
                "energy_regenerating": self.energy_regenerating,
                "quadrants": dict(self.quadrants), "integration": self.integration(obtained)}


def _drive(rec, torque, power, speed, ta, tb, held: bool, duration: float) -> DriveIntegrals:
    """The :class:`DriveIntegrals` of one shaft (module docstring)."""
    sq = turn_integral(rec, torque * torque, ta, tb, held)
    en = turn_integral(rec, power, ta, tb, held, want=("pos", "neg"))
    rms = math.sqrt(max(sq["int"], 0.0) / duration)
    rms_b = sq["int_bound"] / (2.0 * rms * duration) if rms > 0 else \
        math.sqrt(sq["int_bound"] / duration)
    times, tbound = _quadrant_times(rec, speed, torque, ta, tb, held)
    total = sum(times.values())
    sp = turn_integral(rec, speed, ta, tb, False, want=("pos", "neg"))
    return DriveIntegrals(rms, rms_b, en["pos"], en["pos_bound"], en["neg"], en["neg_bound"],
                          {k: v / total for k, v in times.items()},
                          {k: v / total for k, v in tbound.items()},
                          RULE + ("; " + HELD_RULE if held else ""),
                          (sp["pos"] + sp["neg"]) / duration)


@dataclass(frozen=True)
class TurnIntegrals:
    """The integral figures of one crank turn at every step (module docstring).

    Attributes
    ----------
    turn : int
    start, end : float
        The turn's ends (the run's clock). [s]
    servo, motor : DriveIntegrals
        The servo's and the constant-speed motor's shaft.
    currents : dict
        Per ``"constant_speed_motor"`` / ``"servo"``: ``{"min", "max", "rms",
        "rms_bound"}`` [A] (the dc armatures; the ac servo's ``i_q`` peak values with the
        phase current's RMS ``sqrt(int (i_q^2 + i_d^2) / 2 dt / duration)``, the induction
        motor's stator RMS current); empty for the ideal model.
    voltages : dict
        The dc model's ``{"min", "max"}`` per motor [V]; empty for the others.
    servo_voltage_peak : float or None
        The ac servo's largest ``|v_dq| = sqrt(v_q^2 + v_d^2)`` over the turn (held between
        the current-loop samples: the samples' is the turn's) [V peak]; None for the
        others.
    obtained : str
        What the figures were taken over and at.
    voltage_limited_share : float
        The dc servo amplifier's time share of the turn at its voltage limit, ``|v_2| >=
        V_max (1 - 1e-12)`` (the clamped voltage held over the steps it starts; 0 for the
        others and without a limit). [-]
    following_error : dict or None
        The servo's following error ``q2* - q2`` on the crank over the turn: ``{"max"
        (of |q2* - q2|, refined between the switches as the peaks), "rms", "rms_bound"}``
        [rad] (the RMS by the module docstring's rule, linear between the ac cascade's
        samples); None where the runs record no command.
    """

    turn: int
    start: float
    end: float
    servo: DriveIntegrals
    motor: DriveIntegrals
    currents: dict
    voltages: dict
    servo_voltage_peak: float | None
    obtained: str
    voltage_limited_share: float = 0.0
    following_error: dict | None = None

    @property
    def duration(self) -> float:
        """The turn's duration. [s]"""
        return self.end - self.start

    def mean_power(self, side: str) -> float:
        """``(E_mot - E_reg) / duration`` of ``"servo"`` or ``"motor"``. [W]"""
        d = getattr(self, side)
        return (d.energy_motoring - d.energy_regenerating) / self.duration


def electrical_record(runs, model: str) -> dict:
    """The runs' electrical series end to end (:func:`~hymac.simulation.two_input_settling.
    joined`'s order): the dc armatures' ``current1``, ``current2``, ``voltage1``,
    ``voltage2``; the ac servo's ``iq``, ``id`` and the constant-speed motor's ``current1``
    (its stator RMS current, or the dc shunt motor's armature current). [A, V]"""
    if getattr(runs[0], "electrical", None) is None:
        return {}
    keys = ("iq", "id", "vq", "vd") if model == "ac" else ("current2", "voltage1", "voltage2")
    out = {k: np.concatenate([np.asarray(r.electrical[k], float) for r in runs]) for k in keys}
    if model == "ac":
        e0 = runs[0].electrical
        one = "stator_current1" if "stator_current1" in e0 else "current1"
        out["current1"] = np.concatenate([np.asarray(r.electrical[one], float) for r in runs])
    else:
        out["current1"] = np.concatenate([np.asarray(r.electrical["current1"], float)
                                          for r in runs])
    return out


def turn_integrals(rec, a, b, turn: int, obtained: str,
                   voltage_limit: float | None = None) -> TurnIntegrals:
    """The :class:`TurnIntegrals` of the joined record ``rec`` (with
    :func:`electrical_record`'s series) over the turn from ``a`` to ``b`` (``(instant,
    index)`` of its ends); ``voltage_limit``: the dc servo amplifier's [V] (None: none)."""
    from hymac.simulation.two_input_settling import turn_range

    (ta, ia), (tb, ib) = a, b
    held = bool(rec["held"])
    dur = tb - ta
    servo = _drive(rec, rec["T2"], rec["P2"], rec["S2"], ta, tb, held, dur)
    motor = _drive(rec, rec["T1"], rec["P1"], rec["S1"], ta, tb, False, dur)
    currents, voltages = {}, {}
    if "current1" in rec:
        for side, key, sq, lin in (
                ("constant_speed_motor", "current1", rec["current1"] ** 2, False),
                ("servo", "iq" if held else "current2",
                 (rec["iq"] ** 2 + rec["id"] ** 2) / 2.0 if held else rec["current2"] ** 2,
                 held)):
            (lo, _), (hi, _) = turn_range(rec, key, a, b)
            currents[side] = {"min": lo, "max": hi, **_rms(rec, sq, ta, tb, lin)}
        if not held:
            for side, key in (("constant_speed_motor", "voltage1"), ("servo", "voltage2")):
                (lo, _), (hi, _) = turn_range(rec, key, a, b)
                voltages[side] = {"min": lo, "max": hi}
    share = 0.0
    if voltage_limit is not None and math.isfinite(voltage_limit) and "voltage2" in rec:
        share = _limited_share(rec, abs(voltage_limit), ta, tb)
    fe = None
    if "fe" in rec:             # the servo's following error, as the currents' figures
        (lo, _), (hi, _) = turn_range(rec, "fe", a, b)
        fe = {"max": max(abs(lo), abs(hi)), **_rms(rec, rec["fe"] ** 2, ta, tb, held)}
    vpk = None
    if held and "vq" in rec:        # the voltage held over [t_i, t_i+1): samples ia ... ib
        v = np.hypot(rec["vq"][ia:ib + 1], rec["vd"][ia:ib + 1])
        vpk = float(np.max(v))
    return TurnIntegrals(int(turn), float(ta), float(tb), servo, motor, currents, voltages,
                         vpk, obtained, share, fe)


def _rms(rec, square, ta: float, tb: float, linear: bool) -> dict:
    """``{"rms", "rms_bound"}`` over ``[ta, tb]`` of the series whose square is ``square``
    (on ``rec["t"]``): ``sqrt(int y^2 dt / duration)`` by :func:`turn_integral`, its bound
    carried through the square root (module docstring)."""
    dur = tb - ta
    s = turn_integral(rec, square, ta, tb, linear)
    rms = math.sqrt(max(s["int"], 0.0) / dur)
    return {"rms": rms, "rms_bound": float(s["int_bound"] / (2.0 * rms * dur) if rms > 0
                                           else math.sqrt(s["int_bound"] / dur))}


def _limited_share(rec, limit: float, ta: float, tb: float) -> float:
    """The time share of ``[ta, tb]`` with the dc amplifier's ``voltage2`` at ``limit``:
    each step's interval ``[t_i, t_i+1)`` counted by its start's value (the record's
    steps), clipped to the turn. [-]"""
    t = rec["t"]
    at = np.abs(rec["voltage2"]) >= limit * (1 - 1e-12)
    lo, hi = np.clip(t[:-1], ta, tb), np.clip(t[1:], ta, tb)
    return float(np.sum((hi - lo)[at[:-1]]) / (tb - ta))


def last_turn_integrals(run, cycles: int, q1_start: float, max_cycles: int,
                        voltage_limit: float | None = None) -> TurnIntegrals | None:
    """The :class:`TurnIntegrals` of the last crank turn of ``run(cycles)``, the turn of
    :func:`~hymac.simulation.two_input_peaks.last_turn_peaks`, from the same memoised
    every-step runs ``run(c)`` (``voltage_limit``: the dc servo amplifier's [V]); None
    where the runs hold no whole turn."""
    from hymac.simulation.two_input_peaks import last_turn_record, recorded

    found = last_turn_record(run, cycles, q1_start, max_cycles)
    if found is None:
        return None
    k, rec, a, b, runs = found
    rec.update(electrical_record(runs, getattr(runs[0], "model", "ideal")))
    what = recorded(run(cycles), rec["held"])
    obtained = f"the last crank turn ({k}) at {what} ({len(run(cycles).t)} a cycle)"
    return turn_integrals(rec, a, b, k, obtained, voltage_limit)
