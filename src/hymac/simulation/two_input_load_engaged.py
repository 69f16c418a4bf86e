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
zero, the state before the cycle's first switch that after its last (the cycle is
periodic). Both are compared on the grid of :data:`~hymac.analysis.load_band.GRID` cells a
cycle (the cells' mid instants; the simulation's clock from its last cycle's start, the
design's from the profile's first knot). Each way is a warning where the load's impulse
``sum |F| dt`` over its cells exceeds :data:`ENGAGED_SHARE` of the period at the band's
largest force: the cells where the simulated load is engaged and the design's released, its
force the band's at the run's output there (the last cycle's samples interpolated: the
sliding force to that interpolation, an upper bound in a stick), and those where the
design's is engaged and the simulated released, the design's force there. The impulse, not
the time: a band whose force is ramped to zero at its end (the cure this warning names) has
the design engaged, at a vanishing force, for as long as the design takes to creep into its
dwell, and a run that gets there first releases its load early without a load's difference
worth a warning (the press' ``dwell_press`` on dc: released 14.7 ms early, the design's
impulse there 9.4 N s against the 120 N s of 1 % of the cycle at the band's 20 kN). A
warning names the motion, the spans, the output's place there against the band's end, and
what the engagement changes, apart from every other difference of the run from the design:
the time the load acts a cycle, the run's against the design's, and the work it takes, the
run's energy balance's ``W_ld = int -F u' dt`` over its span (through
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

__all__ = ["ENGAGED_SHARE", "ENGAGED_RULE", "simulated_engaged", "design_work",
           "engaged_warning"]

#: The rule id of :func:`engaged_warning` (:class:`hymac.errors.RuleWarning`).
ENGAGED_RULE = "load.engaged"

#: The load's impulse where the simulated and the design's engagement differ (each way
#: summed over the cycle) beyond this share of the period at the band's largest force is a
#: warning (5 ms at 49 N, 0.245 N s, on the five-bar's 500 ms). [-]
ENGAGED_SHARE = 0.01


def simulated_engaged(switches, period: float, n: int = GRID) -> np.ndarray | None:
    """The grid's cells where the simulated load is engaged (module docstring), from the
    run's :class:`~hymac.simulation.two_input.LoadSwitches`; None without a switch in the
    cycle (the record does not say which region the cycle runs in). [bool]"""
    events = sorted(getattr(switches, "events", None) or (), key=lambda e: e["time_s"])
    if not events:
        return None
    times = np.array([e["time_s"] for e in events], float)
    on = np.array([e["force_N"] != 0.0 for e in events], bool)
    k = np.searchsorted(times, grid(period, n), side="right") - 1     # -1: before the first
    return on[k]                     # on[-1]: the state after the last switch (periodic)


def _position_in(sim, start: float, end: float):
    """``(lowest, highest)`` output [m] of the run's samples in the span (the last cycle's
    clock), or None without a sample there."""
    t = np.asarray(sim.t, float) - float(sim.t[0])
    u = np.asarray(sim.u, float)
    inside = ((t >= start) & (t < end)) | ((t + sim.period >= start) & (t + sim.period < end))
    if not inside.any():
        return None
    return float(u[inside].min()), float(u[inside].max())


#: The two ways the simulated load's engagement departs from the design's: ``(whose load
#: acts there, what the run does, the design's state there, why and what to do)``.
_WAYS = (
    ("the run's", "stays engaged where the design has it released", "released",
     "the output lags the design and stays inside the load's band, and the part holds it "
     "there (a stick) or keeps resisting its creep: the servo holds a load the design's "
     "figures do not have; end the band short of where the output rests, or ramp its "
     "force to zero there"),
    ("the design's", "is released where the design has it engaged", "engaged",
     "the output is out of the band, or off the load's stroke, where the design is on it "
     "(it leads the design out of the band or lags it into it): the design's figures hold "
     "a load the run does not meet; ramp the band's force in and out where the output's "
     "timing is uncertain, or tighten the tracking"),
)


def _spans_text(sim, cells, period, band, x, state: str) -> str:
    """The spans of ``cells`` [bool, the grid's] with the output's place there against the
    band's nearer end and the design's (its load ``state``)."""
    h = period / len(cells)
    parts = []
    for a, b in sorted(spans(cells, period)):
        if b - a < 1e-3 * period:
            continue
        text = f"{a * 1e3:.4g} ... {b * 1e3:.4g} ms"
        at = _position_in(sim, a, b)
        cell = min(int(a / h), len(cells) - 1)
        if at is not None:
            end = band[np.argmin(np.abs(band[[0, -1]] - x[cell])) * (len(band) - 1)]
            gap = min(abs(at[0] - end), abs(at[1] - end))
            text += (f" (the output at {at[0] * 1e3:.6g} ... {at[1] * 1e3:.6g} mm, "
                     f"{gap * 1e6:.3g} um from the band's end {end * 1e3:.4g} mm; the design "
                     f"at {x[cell] * 1e3:.4g} mm with the load {state})")
        parts.append(text)
    return "; ".join(parts) or "short spans"


def design_work(spec, period: float, n: int = GRID) -> float:
    """The work the design's load takes a cycle, ``-sum F v dt`` over the grid's ``n``
    cells (midpoints; as :attr:`hymac.analysis.analyse.MotionAnalysis.process_load_work`,
    the kernel's ``W_ld = int -F u' dt``). [J]"""
    _, v, force = designed(spec, period, n)
    return -float(np.sum(force * v)) * period / n


def _effect(sim, spec, period: float, on_sim: float, on_design: float) -> str:
    """What the load's engagement changes, without the run's other differences: the time
    the load acts a cycle and the work it takes, the run's against the design's."""
    text = (f"engaged {on_sim * 1e3:.4g} ms a cycle ({on_sim / period:.1%}) against the "
            f"design's {on_design * 1e3:.4g} ms ({on_design / period:.1%})")
    energy = getattr(sim, "energy", None) or {}
    if "load_work_J" in energy:
        from hymac.simulation.two_input_output import energy_span
        text += (f"; the load takes {energy['load_work_J']:.4g} J over "
                 f"{energy_span(sim)} against the design's {design_work(spec, period):.4g} J "
                 f"a cycle (-sum F v dt on {GRID} cells)")
    return text


def _band_force(sim, spec, period: float, n: int = GRID) -> np.ndarray:
    """The band's force magnitude ``|F(u)|`` [N] at the run's output at the grid's cells
    (the last cycle's samples interpolated periodically; zero outside the band): the
    simulated load's force where it is engaged while sliding, an upper bound of it in a
    stick (the holding force lies in ``[F+, F-]``)."""
    t = np.asarray(sim.t, float) - float(sim.t[0])
    u = np.interp(grid(period, n), t, np.asarray(sim.u, float), period=period)
    load = spec.load
    return np.abs(np.interp(u, load.position, load.force, left=0.0, right=0.0))


def engaged_warning(sim, analysis, spec) -> tuple:
    """``()`` or the warnings of the module docstring for the run ``sim`` (a
    :class:`~hymac.simulation.two_input.SimulationResult` with ``load_switches``) of the
    analysed motion ``analysis`` (its ``spec``, a :class:`~hymac.motion.spec.MotionSpec`
    with the load): one for the spans where the simulated load is engaged and the
    design's released, one for the spans where the design's is engaged and the simulated
    released, each where the load's impulse there exceeds :data:`ENGAGED_SHARE` of the
    period at the band's largest force."""
    if spec is None or spec.load is None or not sim.period > 0:
        return ()
    period = float(sim.period)
    got = simulated_engaged(getattr(sim, "load_switches", None), period)
    if got is None:
        return ()
    x, _, force = designed(spec, period)
    design_on = force != 0.0
    h = period / GRID
    band = np.asarray(spec.load.position, float)
    largest = float(np.max(np.abs(spec.load.force)))
    effect = _effect(sim, spec, period, got.sum() * h, design_on.sum() * h)
    design_impulse = float(np.sum(np.abs(force))) * h
    out = ()
    for (whose, does, state, why), cells, acting in zip(
            _WAYS, (got & ~design_on, design_on & ~got),
            (_band_force(sim, spec, period), np.abs(force))):
        impulse = float(np.sum(acting[cells])) * h
        if not impulse > ENGAGED_SHARE * period * largest:
            continue
        out += (RuleWarning(
            f"load: the process load of motion {analysis.name} {does}, "
            f"{cells.sum() * h * 1e3:.4g} ms of the {period * 1e3:.4g} ms cycle, {whose} "
            f"load's impulse there {impulse:.3g} N s (more than {ENGAGED_SHARE:.0%} of the "
            f"cycle at the band's {largest:.4g} N; the design's a cycle "
            f"{design_impulse:.3g} N s): {_spans_text(sim, cells, period, band, x, state)}; "
            f"{effect}: {why}", ENGAGED_RULE),)
    return out
