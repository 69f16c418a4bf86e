"""Whether a two-input run's process load stays engaged where the design has it released, or
is released where the design has it engaged (:func:`engaged_warning`, added by
:func:`~hymac.simulation.two_input_machine.run_machine`), and the load band that invites it
(:func:`~hymac.analysis.load_band.band_findings`, an analysis finding).

*The load's engagement.*  The process load (:class:`~hymac.motion.spec.ProcessLoad`) acts
on the output ``u`` while ``u`` is inside its band ``[position[0], position[-1])`` and
moves on its stroke, and holds the output at rest inside the band with Filippov's sliding
force ``F_s`` in ``[F+, F-]`` (:mod:`hymac.simulation.two_input_load`).  The design's load
is ``F(t) = load(t, x(t), v(t))`` on the designed motion; it is *engaged* where ``F != 0``.
The simulated load is engaged between the located switches after which its force
(``LoadSwitches.events[...]["force_N"]``, in a stick the holding force at its entry) is not
zero, the state before the turn's first switch that after its last (the motion is
periodic). Both are compared on the grid of :data:`~hymac.analysis.load_band.GRID` cells a
cycle (the cells' mid instants, the design's clock from the profile's first knot) at the
crank's phase.

*The crank's phase.*  The design is a function of the constant-speed crank's angle: the
design's instant ``tau`` is the crank at ``q1_start + 2 pi tau / T``.  The run's crank
turns at its own speed (an induction motor on the mains slips ahead: the press' turn takes
581.9 ms, the five-bar's 461 ms, not 600 and 500 ms; a dc motor droops), so the run is
compared at the instant ``t_i`` it passes each cell's angle in its last crank turn
(:func:`turn_record`, the turn of the printed figures and of the simulation figure's
"output designed (at the crank phase)"; without a whole turn, the last cycle's samples),
its time in the cell ``dt_i = (2 pi / n) / q1'(t_i)``; on the design's clock the run's load
was a turn's slip off the design's (the ac press' forming band reached early read as a
stick, "the output lags").  Spans are named at the phase and on the run's clock (from its
turn's start), and whether the output leads or lags the design from the data: where a span
begins (the median over its first :data:`_SHIFT_CELLS` cells) the phase nearest it at
which the design is at the output's place (:func:`_shift`; later: it leads).

Each way is a warning where the load's impulse
``sum |F| dt`` over its cells exceeds :data:`ENGAGED_SHARE` of the period at the band's
largest force: the cells where the simulated load is engaged and the design's released, its
force the band's at the run's output there (the turn's samples interpolated: the
sliding force to that interpolation, an upper bound in a stick; ``dt`` the run's), and
those where the design's is engaged and the simulated released, the design's force there
(``dt`` the design's). The impulse, not
the time: a band whose force is ramped to zero at its end (the cure this warning names) has
the design engaged, at a vanishing force, for as long as the design takes to creep into its
dwell, and a run that gets there first releases its load early without a load's difference
worth a warning (the press' ``dwell_press`` on dc: released 14.7 ms early, the design's
impulse there 9.4 N s against the 120 N s of 1 % of the cycle at the band's 20 kN). A
warning names the motion, the spans, the output's place there against the band's end, and
what the engagement changes, apart from every other difference of the run from the design:
the time the load acts, the run's a crank turn against the design's a cycle, and the work
it takes, the run's energy balance's ``W_ld = int -F u' dt`` over its span (through
:func:`~hymac.simulation.two_input_machine.run_machine` the last crank turn) against the
design's ``-sum F v dt`` on the grid (:func:`design_work`; a model without an energy
balance, the ideal one, states the times only). A servo's RMS torque against the inverse
analysis' is not that comparison: it moves with every difference of the run from the design
(the drives' dynamics, the tracking error).

*The cause it names.*  A band whose end is the height of a dwell: the design comes to rest
exactly at the end, where its stroke's force stops (``v = 0``); a closed loop that lags by
any amount, however small, comes to rest inside the band, and the part holds the output
there with up to the band's force (the stick) until the loop moves it away.  The five-bar
example (``lift``, band ``[0, 60] mm`` of 49 N on the rise, dwell at 60 mm, 200 ... 280 ms):
the dc output creeps to 59.9956 mm and the stick ends at 284.7 ms, the load held 84.7 ms
longer than the design, while it takes the design's work (the stick does none).
:func:`~hymac.analysis.load_band.band_findings` names such a band before any simulation: a
band end at a dwell's height (to
:data:`~hymac.analysis.load_band.HEIGHT_SHARE` of the stroke) with a force there.
"""

from __future__ import annotations

import numpy as np

from hymac.analysis.load_band import GRID, designed, grid, spans
from hymac.errors import RuleWarning

__all__ = ["ENGAGED_SHARE", "ENGAGED_RULE", "simulated_engaged", "turn_record", "design_work",
           "engaged_warning"]

#: The rule id of :func:`engaged_warning` (:class:`hymac.errors.RuleWarning`).
ENGAGED_RULE = "load.engaged"

#: The load's impulse where the simulated and the design's engagement differ (each way
#: summed over the cycle) beyond this share of the period at the band's largest force is a
#: warning (5 ms at 49 N, 0.245 N s, on the five-bar's 500 ms). [-]
ENGAGED_SHARE = 0.01


def simulated_engaged(switches, period: float, n: int = GRID) -> np.ndarray | None:
    """The grid's cells where the simulated load is engaged on the run's clock from its
    last cycle's start (module docstring), from the run's
    :class:`~hymac.simulation.two_input.LoadSwitches`; None without a switch in the cycle
    (the record does not say which region the cycle runs in). [bool]"""
    events = sorted(getattr(switches, "events", None) or (), key=lambda e: e["time_s"])
    if not events:
        return None
    return _state_at(events, grid(period, n))


def _state_at(events, t) -> np.ndarray:
    """Whether the load is engaged at the instants ``t`` after the switches ``events``
    (sorted by ``time_s``, the same clock): the force after the latest switch at or before
    each instant is not zero; before the first, the state after the last (periodic). [bool]"""
    times = np.array([e["time_s"] for e in events], float)
    on = np.array([e["force_N"] != 0.0 for e in events], bool)
    return on[np.searchsorted(times, t, side="right") - 1]     # -1: before the first


def turn_record(found) -> dict:
    """The record the comparison runs on from a run's last crank turn ``found``
    (:func:`~hymac.simulation.two_input_peaks.last_turn_record`: ``(turn, record, a, b,
    runs)``): ``t``, ``q1``, ``w1``, ``u`` over the turn (its ends interpolated; the run's
    clock [s, rad, rad/s, m]), ``events`` every located switch of the runs joined (their
    ``time_s`` on the run's clock), ``start``, ``end`` [s] and ``turn``."""
    k, rec, (ta, ia), (tb, ib), runs = found
    inside = slice(ia + 1, ib + 1)
    cut = {key: np.concatenate(([np.interp(ta, rec["t"], rec[key])], rec[key][inside],
                                [np.interp(tb, rec["t"], rec[key])]))
           for key in ("t", "q1", "w1", "u")}
    events = sorted(({**e, "time_s": float(r.t[0]) + float(e["time_s"])} for r in runs
                     for e in (getattr(getattr(r, "load_switches", None), "events", None)
                               or ())), key=lambda e: e["time_s"])
    return {**cut, "events": events, "start": float(ta), "end": float(tb), "turn": int(k)}


def _cycle_record(sim) -> dict | None:
    """The record of :func:`turn_record` from the run's last cycle alone (no whole crank
    turn taken): its samples and its switches on the run's clock; None without a switch."""
    t0 = float(sim.t[0])
    events = sorted(({**e, "time_s": t0 + float(e["time_s"])} for e in
                     (getattr(getattr(sim, "load_switches", None), "events", None) or ())),
                    key=lambda e: e["time_s"])
    if not events:
        return None
    return {"t": np.asarray(sim.t, float), "q1": np.asarray(sim.q1, float),
            "w1": np.asarray(sim.w1, float), "u": np.asarray(sim.u, float),
            "events": events, "start": t0, "end": t0 + float(sim.period), "turn": None}


class _AtPhase:
    """The run's record at the design grid's crank phases (module docstring, *The crank's
    phase*): the design's cell ``i`` at ``tau_i`` is the crank at ``q1_start + 2 pi
    tau_i / T`` (``T`` the design's period), which the run passes at ``t_i`` in its record
    (the angle taken into the record's first turn, the record's ends held beyond it);
    ``dt_i = (2 pi / n) / q1'(t_i)`` the run's time in the cell."""

    def __init__(self, rec: dict, q1_start: float, period: float, n: int = GRID):
        self.rec, self.q1_start, self.period = rec, float(q1_start), float(period)
        self.t = self.time_of(grid(period, n))
        t_rec = rec["t"]
        self.dt = (2.0 * np.pi / n) / np.interp(self.t, t_rec, rec["w1"])
        self.u = np.interp(self.t, t_rec, rec["u"])
        self.on = _state_at(rec["events"], self.t)
        self.duration = float(np.sum(self.dt))

    def time_of(self, tau) -> np.ndarray:
        """The run's instants [s] at the crank phases of the design's instants ``tau``
        (from the profile's first knot) [s]."""
        q = self.rec["q1"]
        angle = self.q1_start + 2.0 * np.pi * np.asarray(tau, float) / self.period
        return np.interp(q[0] + np.mod(angle - q[0], 2.0 * np.pi), q, self.rec["t"])

    def phase(self) -> np.ndarray:
        """The design's instants [s] at the crank phase of the record's samples."""
        return np.mod(self.rec["q1"] - self.q1_start, 2.0 * np.pi) * self.period / (2 * np.pi)


def _position_in(at: _AtPhase, start: float, end: float):
    """``(lowest, highest)`` output [m] of the run's samples at the crank phases of the
    design's span ``start ... end`` [s], or None without a sample there."""
    tau, u, period = at.phase(), at.rec["u"], at.period
    inside = ((tau >= start) & (tau < end)) | ((tau + period >= start) & (tau + period < end))
    if not inside.any():
        return None
    return float(u[inside].min()), float(u[inside].max())


#: Cells at a span's start whose shifts :func:`_shift` takes the median of. [-]
_SHIFT_CELLS = 10


def _shift(x: np.ndarray, level: float, cell: int, period: float) -> float:
    """How far the output at ``level`` [m] in the grid's cell ``cell`` leads the design
    ``x`` [m, the grid's] at the crank phase [s]: the design reaches that level (its
    crossing, else the cells nearest it) nearest in phase at ``tau_cell + shift``, so
    ``shift > 0``: the output is there first (it leads), ``< 0``: it lags."""
    n = len(x)
    d = x - level
    cross = np.flatnonzero((d * np.roll(d, -1) <= 0.0) & ((d != 0.0) | (np.roll(d, -1) != 0.0)))
    if cross.size == 0:             # the level beyond the design's range: its nearest
        cross = np.flatnonzero(np.abs(d) <= np.min(np.abs(d)) + 1e-12 * np.ptp(x))
    else:                           # where in the crossing cell the design is at it
        d1 = np.roll(d, -1)[cross]
        cross = cross + np.where(d[cross] != d1, d[cross] / (d[cross] - d1), 0.0)
    h = period / n
    delta = (np.mod((cross - cell) * h + 0.5 * period, period) - 0.5 * period)
    return float(delta[np.argmin(np.abs(delta))])


def _span_shift(x, u, idx, period: float) -> float:
    """The median of :func:`_shift` over the first :data:`_SHIFT_CELLS` cells ``idx`` of a
    span: where its engagement first departs from the design's. [s]"""
    return float(np.median([_shift(x, float(u[i]), int(i), period)
                            for i in idx[:_SHIFT_CELLS]]))


#: The two ways the simulated load's engagement departs from the design's: ``(whose load
#: acts there, what the run does, the design's state there, {the output's place: why and
#: what to do})``; the place (lags or leads the design at the crank phase) from the data.
_WAYS = (
    ("the run's", "stays engaged where the design has it released", "released",
     {"lags": "the output lags the design and stays inside the load's band, and the part "
              "holds it there (a stick) or keeps resisting its creep: the servo holds a "
              "load the design's figures do not have; end the band short of where the "
              "output rests, or ramp its force to zero there",
      "leads": "the output leads the design into the load's band and meets the load "
               "before the design does: the servo holds a load the design's figures have "
               "later; ramp the band's force in where the output's timing is uncertain, "
               "or tighten the tracking"}),
    ("the design's", "is released where the design has it engaged", "engaged",
     {"leads": "the output leads the design out of the band, or off the load's stroke, "
               "where the design is on it: the design's figures hold a load the run does "
               "not meet; ramp the band's force in and out where the output's timing is "
               "uncertain, or tighten the tracking",
      "lags": "the output lags the design into the band, or onto the load's stroke: the "
              "design's figures hold a load the run does not meet yet; ramp the band's "
              "force in and out where the output's timing is uncertain, or tighten the "
              "tracking"}),
)


def _clock_text(at: _AtPhase) -> str:
    """The run's clock the spans' run times are on."""
    rec = at.rec
    if rec["turn"] is None:
        return f"from its last cycle's start at {rec['start'] * 1e3:.6g} ms"
    return (f"into its last crank turn ({rec['turn']}, {rec['start'] * 1e3:.6g} ... "
            f"{rec['end'] * 1e3:.6g} ms)")


def _spans_text(at: _AtPhase, cells, weight, period, band, x, state: str) -> tuple:
    """``(text, place)``: the spans of ``cells`` [bool, the grid's] at the crank phase, on
    the design's clock and the run's, with the output's place there against the band's
    nearer end and the design's (its load ``state``) and how far it leads or lags the
    design where the span begins (:func:`_span_shift`); ``place`` ``"leads"`` or
    ``"lags"``, that of the span of the largest impulse ``sum weight`` [N s]."""
    h = period / len(cells)
    parts, best = [], (-1.0, 0.0)
    for a, b in sorted(spans(cells, period)):
        first = min(int(round(a / h)), len(cells) - 1)
        idx = np.arange(first, first + int(round((b - a) / h))) % len(cells)
        shift = _span_shift(x, at.u, idx, period)
        best = max(best, (float(np.sum(weight[idx])), shift))
        if b - a < 1e-3 * period:
            continue
        run_a = float(at.t[first] - 0.5 * at.dt[first]) - at.rec["start"]
        text = (f"{a * 1e3:.4g} ... {b * 1e3:.4g} ms at the crank phase, the run's "
                f"{run_a * 1e3:.4g} ... {(run_a + float(np.sum(at.dt[idx]))) * 1e3:.4g} ms "
                f"(the output {abs(shift) * 1e3:.3g} ms {'ahead of' if shift > 0 else 'behind'}"
                " the design at the crank phase where it begins")
        pos = _position_in(at, a, b)
        if pos is not None:
            end = band[np.argmin(np.abs(band[[0, -1]] - x[first])) * (len(band) - 1)]
            gap = min(abs(pos[0] - end), abs(pos[1] - end))
            text += (f", at {pos[0] * 1e3:.6g} ... {pos[1] * 1e3:.6g} mm, "
                     f"{gap * 1e6:.3g} um from the band's end {end * 1e3:.4g} mm; the design "
                     f"at {x[first] * 1e3:.4g} mm with the load {state}")
        parts.append(text + ")")
    return "; ".join(parts) or "short spans", "leads" if best[1] > 0.0 else "lags"


def design_work(spec, period: float, n: int = GRID) -> float:
    """The work the design's load takes a cycle, ``-sum F v dt`` over the grid's ``n``
    cells (midpoints; as :attr:`hymac.analysis.analyse.MotionAnalysis.process_load_work`,
    the kernel's ``W_ld = int -F u' dt``). [J]"""
    _, v, force = designed(spec, period, n)
    return -float(np.sum(force * v)) * period / n


def _effect(sim, spec, at: _AtPhase, on_sim: float, on_design: float) -> str:
    """What the load's engagement changes, without the run's other differences: the time
    the load acts a crank turn and the work it takes, the run's against the design's."""
    period = at.period
    text = (f"engaged {on_sim * 1e3:.4g} ms of the run's {at.duration * 1e3:.4g} ms crank "
            f"turn ({on_sim / at.duration:.1%}) against the design's {on_design * 1e3:.4g} "
            f"ms of its {period * 1e3:.4g} ms cycle ({on_design / period:.1%})")
    energy = getattr(sim, "energy", None) or {}
    if "load_work_J" in energy:
        from hymac.simulation.two_input_output import energy_span
        text += (f"; the load takes {energy['load_work_J']:.4g} J over "
                 f"{energy_span(sim)} against the design's {design_work(spec, period):.4g} J "
                 f"a cycle (-sum F v dt on {GRID} cells)")
    return text


def _band_force(at: _AtPhase, spec) -> np.ndarray:
    """The band's force magnitude ``|F(u)|`` [N] at the run's output at the grid's crank
    phases (zero outside the band): the simulated load's force where it is engaged while
    sliding, an upper bound of it in a stick (the holding force lies in ``[F+, F-]``)."""
    load = spec.load
    return np.abs(np.interp(at.u, load.position, load.force, left=0.0, right=0.0))


def engaged_warning(sim, analysis, spec, turn: dict | None = None) -> tuple:
    """``()`` or the warnings of the module docstring for the run ``sim`` (a
    :class:`~hymac.simulation.two_input.SimulationResult` with ``load_switches``) of the
    analysed motion ``analysis`` (its ``spec``, a :class:`~hymac.motion.spec.MotionSpec`
    with the load; the crank's start angle ``analysis.motion.q1[0]``): one for the spans
    where the simulated load is engaged and the design's released, one for the spans
    where the design's is engaged and the simulated released, each where the load's
    impulse there exceeds :data:`ENGAGED_SHARE` of the period at the band's largest force;
    compared at the crank's phase over ``turn`` (:func:`turn_record`, the last crank
    turn), or without it over the run's last cycle."""
    if spec is None or spec.load is None or not sim.period > 0:
        return ()
    period = float(sim.period)
    rec = _cycle_record(sim) if turn is None else turn
    if rec is None or not rec["events"]:
        return ()
    at = _AtPhase(rec, float(analysis.motion.q1[0]), period)
    got = at.on
    x, _, force = designed(spec, period)
    design_on = force != 0.0
    h = period / GRID
    band = np.asarray(spec.load.position, float)
    largest = float(np.max(np.abs(spec.load.force)))
    effect = _effect(sim, spec, at, float(np.sum(at.dt[got])), design_on.sum() * h)
    design_impulse = float(np.sum(np.abs(force))) * h
    out = ()
    for (whose, does, state, why), cells, acting, dt in zip(
            _WAYS, (got & ~design_on, design_on & ~got),
            (_band_force(at, spec), np.abs(force)), (at.dt, np.full(GRID, h))):
        impulse = float(np.sum(acting[cells] * dt[cells]))
        if not impulse > ENGAGED_SHARE * period * largest:
            continue
        text, place = _spans_text(at, cells, acting * dt * cells, period, band, x, state)
        out += (RuleWarning(
            f"load: the process load of motion {analysis.name} {does}, "
            f"{cells.sum() * h * 1e3:.4g} ms of the {period * 1e3:.4g} ms cycle at the "
            f"crank phase (the run's {float(np.sum(at.dt[cells])) * 1e3:.4g} ms, "
            f"{_clock_text(at)}), {whose} load's impulse there {impulse:.3g} N s (more than "
            f"{ENGAGED_SHARE:.0%} of the cycle at the band's {largest:.4g} N; the design's "
            f"a cycle {design_impulse:.3g} N s): "
            f"{text}; {effect}: "
            f"{why[place]}", ENGAGED_RULE),)
    return out
