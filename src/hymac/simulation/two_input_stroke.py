"""Does a closed-loop two-input run keep its output on the designed stroke and dwells, and
how accurate is its output error?  (``hymac two-input --simulate``.)

*Excursions.*  The designed output of a motion spans ``[x_min, x_max]`` (the stroke, from the
analysis' samples) and rests in its dwells (the samples where the designed velocity is
exactly 0, e.g. a press' bottom dead centre).  A simulated output ``u`` that leaves the stroke
by more than ``tolerance`` times the stroke (:data:`STROKE_TOLERANCE`) -- or, in a dwell,
leaves the dwell's position by more -- is a warning naming the time of the worst sample, the
overshoot and the samples' range.

*Likely cause.*  A feed-forward by phase -- the dc and ac loops', and the ideal loop's with
``load_feedforward="phase"`` (its default takes the load at the simulated state,
:mod:`hymac.simulation.two_input_load_feedforward`, and tracks the bundled press to 0.035 mm)
-- is the inverse analysis' torque at the designed phase of the constant-speed crank: it
contains the process load's share ``-F u_2`` of the design, ``F`` evaluated at the *designed* position and velocity.  The closed loop applies
the load at the *simulated* ones.  A position-triggered load (:class:`~hymac.motion.spec.ProcessLoad`)
that the simulated output reaches early, late or leaves early is then not balanced by the
feed-forward: where the output runs ahead and leaves the load's range (the ram at the stroke
end), the feed-forward still pushes against the designed load, unopposed, and drives the output
past the end.  The warning names this cause when the load at the simulated state differs from
the load at the designed state by more than :data:`LOAD_MISMATCH` of the load's peak at a sample
of the cycle up to the excursion; otherwise it names the loop's tracking.

*Accuracy.*  The run is repeated at half the RK4 step: ``bound = F |e(h) - e(h/2)|`` on the
output error ``e = max |u - u_design|`` (under
:func:`~hymac.simulation.two_input_machine.run_machine` both the last crank turn's at
every step, the printed one, :mod:`hymac.simulation.two_input_peaks`), ``F = 1 / (1 - 2^-1/2)`` (about 3.41,
:data:`hymac.simulation.steps.BOUND_FACTOR`) -- the error of ``e(h)`` for a method converging
at order ``p >= 1/2`` is ``|e(h) - e(h/2)| 2^p / (2^p - 1) <= F |e(h) - e(h/2)|`` (the dc and
ac models' energy-closure bounds are built the same way).  A position-triggered load switches
inside a fixed step that does not locate the switch, which makes the convergence first order
at best and not always monotone: the bound is then an estimate, which is said with it.
The compiled loops (ideal, dc, ac) locate the load's switches
(:mod:`hymac.simulation.two_input_load`, ``result.load_switches``): their convergence is RK4's
again (measured on the press: the q2 error falls 16-20x per halving from 720 steps) and
the bound is not an estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from hymac.errors import InputError
from hymac.simulation.steps import BOUND_FACTOR

__all__ = ["STROKE_TOLERANCE", "LOAD_MISMATCH", "Excursion", "OutputAccuracy",
           "output_excursions", "excursion_warnings", "output_accuracy", "checked_run"]

#: Share of the designed stroke by which the simulated output may leave the stroke or a
#: dwell before a warning (1 %: 1 mm on a 100 mm press stroke). [-]
STROKE_TOLERANCE = 0.01
#: Share of the load's peak by which the load at the simulated state may differ from the
#: load at the designed state before the warning names the load as the cause. [-]
LOAD_MISMATCH = 0.1


@dataclass(frozen=True)
class Excursion:
    """One run of samples outside the designed stroke or a dwell.

    Attributes
    ----------
    kind : str
        ``"stroke"`` (beyond ``x_max`` or below ``x_min``) or ``"dwell"``.
    time : float
        Time of the worst sample, in the last simulated cycle (from its start). [s]
    overshoot : float
        Its distance outside the stroke end or from the dwell's position. [m]
    limit : float
        The stroke end or dwell position left. [m]
    start, end : float
        First and last sample time of the run (from the cycle's start). [s]
    low, high : float
        The simulated output's range over the run. [m]
    load_cause : bool
        The process load at the simulated state differs from the design's (module
        docstring) at a sample up to the worst one.
    """

    kind: str
    time: float
    overshoot: float
    limit: float
    start: float
    end: float
    low: float
    high: float
    load_cause: bool

    def describe(self, tolerance: float, stroke: float) -> str:
        where = ("past the designed stroke's end" if self.kind == "stroke"
                 else "away from the designed dwell")
        cause = ("likely cause: the process load is position-triggered; a feed-forward by "
                 "phase (the dc and ac loops', or load_feedforward = 'phase') applies the "
                 "load's torque at the designed phase while the load acts at the simulated "
                 "position, and where the output runs ahead of its design and leaves the "
                 "load's range the unopposed feed-forward drives it on (the ideal loop's "
                 "default feed-forward takes the load at the simulated state; a stiffer servo "
                 "loop, i.e. a higher bandwidth, also reduces it)" if self.load_cause else
                 "likely cause: the closed loop does not hold the design there (the servo loop's "
                 "gains, or the drives' torque)")
        return (f"at t = {self.time * 1e3:.4g} ms of the last cycle the output is "
                f"{self.overshoot * 1e3:.3g} mm {where} at {self.limit * 1e3:.4g} mm "
                f"(from {self.start * 1e3:.4g} to {self.end * 1e3:.4g} ms it ranges "
                f"{self.low * 1e3:.4g} ... {self.high * 1e3:.4g} mm; tolerance "
                f"{100 * tolerance:.3g} % of the {stroke * 1e3:.4g} mm stroke); {cause}")


def _runs(mask):
    """``(first, last)`` index pairs of the runs of True in ``mask``."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    cut = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate(([idx[0]], idx[cut + 1]))
    ends = np.concatenate((idx[cut], [idx[-1]]))
    return list(zip(starts.tolist(), ends.tolist()))


def _designed_at(sim, analysis, values):
    """Periodic linear interpolation of a designed series at the simulated crank phase."""
    q1 = np.asarray(analysis.motion.q1, float)
    phase = np.asarray(sim.q1, float) - q1[0]
    ph = q1 - q1[0]
    turn = 2.0 * math.pi
    return np.interp(np.mod(phase, turn), np.append(ph, turn),
                     np.append(values, values[0]))


def output_excursions(sim, analysis, spec=None, tolerance: float = STROKE_TOLERANCE) -> list:
    """The :class:`Excursion` runs of a closed-loop run (module docstring).

    Parameters
    ----------
    sim : SimulationResult
        Of :func:`~hymac.simulation.two_input.simulate_two_input` (or the dc model).
    analysis : TwoInputAnalysis
        The analysis the run was built from (a path-mode analysis has no stroke: none).
    spec : MotionSpec or None
        For the process load (the cause); None: no load.
    tolerance : float
        Share of the stroke, in (0, 1). [-]
    """
    if not 0.0 < tolerance < 1.0:
        raise InputError("tolerance", tolerance, "must lie in (0, 1) (a share of the stroke)")
    if getattr(analysis, "path", None) is not None:
        return []
    x = np.asarray(analysis.x, float)
    lo, hi = float(np.min(x)), float(np.max(x))
    stroke = hi - lo
    if not stroke > 0.0:
        return []
    tol = tolerance * stroke
    u = np.asarray(sim.u, float)
    ud = np.asarray(sim.u_design, float)
    t = np.asarray(sim.t, float) - (sim.cycles - 1) * sim.period
    cause = _load_mismatch(sim, analysis, spec)
    out = []
    over = np.maximum(u - hi, lo - u)
    for a, b in _runs(over > tol):
        k = a + int(np.argmax(over[a:b + 1]))
        out.append(Excursion("stroke", float(t[k]), float(over[k]), hi if u[k] > hi else lo,
                             float(t[a]), float(t[b]), float(np.min(u[a:b + 1])),
                             float(np.max(u[a:b + 1])), bool(np.any(cause[:k + 1]))))
    # dwells: the designed velocity exactly 0 (a dwell segment), at the simulated phase
    v = np.asarray(analysis.v, float)
    rest = _designed_at(sim, analysis, (v == 0.0).astype(float)) == 1.0
    off = np.abs(u - ud)
    inside = (over <= tol)                  # a stroke excursion is reported once, as such
    for a, b in _runs(rest & (off > tol) & inside):
        k = a + int(np.argmax(off[a:b + 1]))
        out.append(Excursion("dwell", float(t[k]), float(off[k]), float(ud[k]), float(t[a]),
                             float(t[b]), float(np.min(u[a:b + 1])), float(np.max(u[a:b + 1])),
                             bool(np.any(cause[:k + 1]))))
    return sorted(out, key=lambda e: e.time)


def _load_mismatch(sim, analysis, spec) -> np.ndarray:
    """Per sample: the load at the simulated state differs from the design's by more than
    :data:`LOAD_MISMATCH` of its peak."""
    n = len(sim.t)
    load = None if spec is None else spec.load
    if load is None:
        return np.zeros(n, bool)
    link = analysis.linkage
    d = link.output_derivatives(np.asarray(sim.q1, float), np.asarray(sim.q2, float))
    v_sim = d.u1 * np.asarray(sim.w1, float) + d.u2 * np.asarray(sim.w2, float)
    v_des = _designed_at(sim, analysis, np.asarray(analysis.v, float))
    t = np.asarray(sim.t, float)
    f_sim = np.asarray(load(t, np.asarray(sim.u, float), v_sim), float)
    f_des = np.asarray(load(t, np.asarray(sim.u_design, float), v_des), float)
    peak = float(np.max(np.abs(analysis.force))) if np.size(analysis.force) else 0.0
    peak = max(peak, float(np.max(np.abs(f_des))), float(np.max(np.abs(f_sim))))
    if peak == 0.0:
        return np.zeros(n, bool)
    return np.abs(f_sim - f_des) > LOAD_MISMATCH * peak


def excursion_warnings(sim, analysis, spec=None, tolerance: float = STROKE_TOLERANCE) -> list:
    """The warnings of :func:`output_excursions`, one line each."""
    x = np.asarray(analysis.x, float)
    stroke = float(np.ptp(x)) if x.size else 0.0
    return [e.describe(tolerance, stroke)
            for e in output_excursions(sim, analysis, spec, tolerance)]


@dataclass(frozen=True)
class OutputAccuracy:
    """The output error of a run and its step-halving bound (module docstring).

    Attributes
    ----------
    error, error_halved : float
        ``max |u - u_design|`` at ``steps`` and at ``2 steps`` RK4 steps a cycle. [m]
    bound : float
        ``2 |error - error_halved|``: the integration error of ``error``. [m]
    steps : int
    load_switches : bool
        A position-triggered process load acts and its switches were not located (the
        Python loop, the dc and ac models: the bound is an estimate); the compiled ideal
        loop locates them (:mod:`hymac.simulation.two_input_load`) and keeps RK4's order.
    every_step : bool
        Both errors are their runs' last crank turn's at every step (the printed output
        error, :mod:`hymac.simulation.two_input_peaks`); False: the report samples'.
    """

    error: float
    error_halved: float
    bound: float
    steps: int
    load_switches: bool
    every_step: bool = False

    def text(self) -> str:
        return (f"RK4 at {self.steps} steps a cycle" +
                (" (max |u - u_design| over the last crank turn at every RK4 step)"
                 if self.every_step else " (max |u - u_design| at the report's samples)") +
                f"; at {2 * self.steps} it is "
                f"{self.error_halved * 1e3:.4g} mm: integration error <= 3.41 x the change = "
                f"{self.bound * 1e3:.3g} mm"
                + (" (an estimate: the process load switches at positions inside the fixed "
                   "steps, first-order convergence at best)" if self.load_switches else ""))

    def to_dict(self) -> dict:
        return {"max_halved_step": float(self.error_halved), "bound": float(self.bound),
                "steps_per_cycle": int(self.steps), "halved_steps_per_cycle": 2 * self.steps,
                "estimate": bool(self.load_switches), "obtained": self.text()}


def output_accuracy(machine, analysis, sim, simulate, every_step: bool = False,
                    **options) -> OutputAccuracy | None:
    """The :class:`OutputAccuracy` of ``sim``: ``simulate(machine, analysis, steps=2 steps,
    **options)`` repeats the run at half the step (``every_step``: both results'
    ``tracking_error`` are their last crank turn's at every step; None when ``2 steps`` exceeds the
    simulation's limit of 20000 steps a cycle, and for a run of the adaptive integrator,
    ``integrator="dop853"``, whose step is not the run's ``steps``: its error is held to its
    tolerance by its own step control)."""
    steps = int(sim.steps)
    if 2 * steps > 20000 or getattr(sim, "integrator", "rk4") != "rk4":
        return None
    half = simulate(machine, analysis, steps=2 * steps, **options)
    spec = machine.motions.get(analysis.name)
    from hymac.motion.spec import ProcessLoad
    switches = (spec is not None and isinstance(spec.load, ProcessLoad)
                and getattr(sim, "load_switches", None) is None)   # None: not located
    return OutputAccuracy(float(sim.tracking_error), float(half.tracking_error),
                          BOUND_FACTOR * abs(float(sim.tracking_error) - float(half.tracking_error)),
                          steps, switches, bool(every_step))


def checked_run(machine, analysis, sim, tolerance: float = STROKE_TOLERANCE):
    """``sim`` with the excursion warnings added to its ``warnings`` (the summary, the report
    and ``hymac two-input``'s stdout show them)."""
    spec = machine.motions.get(analysis.name)
    extra = excursion_warnings(sim, analysis, spec, tolerance)
    if not extra:
        return sim
    return replace(sim, warnings=tuple(sim.warnings) + tuple(extra))
