"""A process load engaged where the design has it released
(:mod:`hymac.simulation.two_input_load_engaged`) and the load band ending at a dwell's height
(:mod:`hymac.analysis.load_band`).

The audit (session 13): the five-bar's dc loop creeps to 59.9956 mm in the dwell at 60 mm,
inside the load band ``[0, 60] mm`` (49 N on the rise), so the load stays on -- the output
creeping, then the part holding it (a stick) until 284.7 ms -- where the design released it
at 200 ms; the servo's RMS torque was 0.675 N m against the inverse analysis' 0.522 N m,
and nothing said so.  The warning now also says the other way (the design's load engaged,
the simulated released) and compares the load's time and work, not the servo's RMS."""

import json
import re
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from hymac.analysis.load_band import GRID, band_findings, dwells, spans
from hymac.cli import main
from hymac.config_two_input import load_two_input
from hymac.simulation.two_input_load_engaged import (ENGAGED_RULE, ENGAGED_SHARE,
                                                     design_work, engaged_warning,
                                                     simulated_engaged)

from .helpers import EXAMPLES

FIVE_BAR = EXAMPLES / "five-bar.toml"
PRESS = EXAMPLES / "seven-link-press.toml"


@pytest.fixture(scope="module")
def lift():
    return load_two_input(FIVE_BAR).motions["lift"]


def test_a_band_ending_at_a_dwell_height_with_a_force_is_a_finding(lift):
    assert dwells(lift, 0.5) == [pytest.approx((0.2, 0.28, 0.06), abs=1e-9)]
    (f,) = band_findings(lift)
    assert f.startswith("load: the load band ends at x = 60 mm with 49 N, the height of "
                        "the dwell at 200 ... 280 ms")
    # ended short of the dwell, or ramped to zero there: nothing to say
    short = replace(lift, load=replace(lift.load, position=(0.0, 0.059)))
    ramp = replace(lift, load=replace(lift.load, position=(0.0, 0.059, 0.06),
                                      force=(49.0, 49.0, 0.0)))
    assert band_findings(short) == [] and band_findings(ramp) == []
    press = load_two_input(PRESS).motions
    assert band_findings(press["dwell_press"]) == []          # 20 kN ramped to 0 at 100 mm
    assert "8000 N" in band_findings(press["drawing"])[0]     # 8 kN up to the dwell's 100 mm


def test_the_engaged_cells_follow_the_switches_periodically():
    t = (np.arange(100) + 0.5) * 0.005
    events = ({"time_s": 0.1, "force_N": -49.0}, {"time_s": 0.3, "force_N": 0.0},
              {"time_s": 0.45, "force_N": -6.5})
    # before the first switch the state after the last (-6.5 N: a stick) holds
    on = simulated_engaged(SimpleNamespace(events=events), 0.5, n=100)
    assert np.array_equal(on, (t < 0.3) | (t > 0.45))
    assert spans(on, 0.5) == [pytest.approx((0.45, 0.8))]       # across the cycle's end
    on = simulated_engaged(SimpleNamespace(events=events[:2]), 0.5, n=100)
    assert np.array_equal(on, (t > 0.1) & (t < 0.3))
    assert spans(on, 0.5) == [pytest.approx((0.1, 0.3))]
    assert simulated_engaged(SimpleNamespace(events=()), 0.5) is None


def _sim(off: float, on: float = 0.0, work: float | None = 2.9396):
    """A run of the lift whose load is engaged from ``on`` to ``off`` [s] (the output at
    59.9956 mm after 200 ms), the rest released; ``work``: its energy balance's load work
    over the last crank turn [J] (None: a model without a balance)."""
    t = 1.0 + np.arange(500) * 1e-3
    u = np.where(t - 1.0 < 0.2, 0.3 * (t - 1.0), 0.0599956)
    events = ({"time_s": on, "force_N": -49.0}, {"time_s": off, "force_N": 0.0})
    energy = None if work is None else {
        "load_work_J": work, "obtained": "the last crank turn (3), 1 ... 1.5 s (500 ms)"}
    return SimpleNamespace(period=0.5, t=t, u=u, servo_torque=np.full(500, 0.6752),
                           q1=2.0 * np.pi * t / 0.5, w1=np.full(500, 2.0 * np.pi / 0.5),
                           integrals=None, load_switches=SimpleNamespace(events=events),
                           energy=energy)


@pytest.fixture
def analysis():
    return SimpleNamespace(name="lift", hybrid={"servo": SimpleNamespace(torque_rms=0.5217)},
                           motion=SimpleNamespace(q1=np.array([0.0])))


def test_the_warning_names_the_span_the_position_and_what_the_engagement_changes(
        lift, analysis):
    """The warning compares what the load's engagement changes -- the time the load acts
    and the work it takes, the run's against the design's -- not the servo's RMS torque,
    which moves with every difference of the run from the design."""
    assert engaged_warning(_sim(0.2), analysis, lift) == ()           # as designed
    assert engaged_warning(_sim(0.2 + 0.9 * ENGAGED_SHARE * 0.5), analysis, lift) == ()
    (w,) = engaged_warning(_sim(0.2847), analysis, lift)
    assert w.rule == ENGAGED_RULE
    assert w.startswith("load: the process load of motion lift stays engaged where the "
                        "design has it released, 84.7 ms of the 500 ms cycle at the crank "
                        "phase (the run's 84.7 ms, from its last cycle's start at 1000 ms), "
                        "the run's load's impulse there 4.15 N s (more than 1% of the cycle "
                        "at the band's 49 N; the design's a cycle 9.8 N s)")
    assert "200 ... 284.7 ms at the crank phase, the run's 200 ... 284.7 ms (the output " in w
    assert "at 59.9956 ... " in w and "from the band's end 60 mm" in w
    assert ("engaged 284.7 ms of the run's 500 ms crank turn (56.9%) against the design's "
            "200 ms of its 500 ms cycle (40.0%)") in w
    assert ("the load takes 2.94 J over the last crank turn (3), 1 ... 1.5 s (500 ms) "
            "against the design's 2.94 J a cycle") in w
    assert "RMS" not in w
    # without an energy balance (the ideal model) the times only
    (w,) = engaged_warning(_sim(0.2847, work=None), analysis, lift)
    assert "(40.0%): the output lags" in w and "the load takes" not in w
    no_load = replace(lift, load=None)
    assert engaged_warning(_sim(0.2847), analysis, no_load) == ()


TURN = 0.97 * 0.5         # a crank turn 3 % shorter than the design's 500 ms (an ac mains run)


def _short_turn(lift, lead: float):
    """A run of the lift on the last of 3 design cycles (from 1 s) whose crank turns in
    :data:`TURN`, its output the design's ``lead`` [s of the design's clock] ahead at the
    crank phase; the load engaged from the output's entry into the band (its rise's start)
    to its reaching the band's end (the rise's end, 200 ms of the design), on the run's
    clock.  No energy balance."""
    t = 1.0 + np.arange(2000) * 0.25e-3
    phase = np.mod(t / TURN, 1.0) * 0.5                # the design's clock at the crank phase
    u = lift.profile.evaluate(np.mod(phase + lead, 0.5), wrap=True).x
    turns = 2.0 + (np.array([0.2, 0.5]) - lead) / 0.5       # in the last cycle's turn 3
    events = ({"time_s": turns[0] * TURN - 1.0, "force_N": 0.0},
              {"time_s": turns[1] * TURN - 1.0, "force_N": -49.0})
    return SimpleNamespace(period=0.5, t=t, u=np.asarray(u, float), q1=2 * np.pi * t / TURN,
                           w1=np.full(t.size, 2 * np.pi / TURN), integrals=None,
                           load_switches=SimpleNamespace(events=events), energy=None)


def test_a_run_whose_crank_turns_faster_is_compared_at_the_crank_phase(lift, analysis):
    """The audit (session 14): on ac mains runs the induction motor turns the crank in
    581.9 ms (the press) or 461 ms (the five-bar), not the design's period; the design's
    clock then puts the run's load 3 % of a turn off the design's a turn later.  A run
    exactly on the design at the crank phase, its turn 3 % short, is silent (on the clock
    it was released 36 ms early, 1.76 N s, and engaged 45 ms late)."""
    run = _short_turn(lift, 0.0)
    assert engaged_warning(run, analysis, lift) == ()
    # the clock's comparison, which the warning no longer makes, would differ by far more
    # than the 1 % of the cycle at 49 N
    clock = simulated_engaged(run.load_switches, 0.5)
    design = (np.arange(GRID) + 0.5) * (0.5 / GRID) < 0.2
    assert np.sum(design & ~clock) * 0.5 / GRID > 0.03


def _shifts(w: str) -> list:
    """The ``(ms, "ahead of" | "behind")`` of each span of a warning."""
    return [(float(a), b) for a, b in
            re.findall(r"\(the output ([0-9.]+) ms (ahead of|behind) the design", w)]


def test_lead_or_lag_is_the_data_s_on_a_short_turn(lift, analysis):
    """An output 10 ms of the design's clock ahead at the crank phase enters the band and
    leaves it first: both ways warn and both say the output leads the design (the warning
    said 'lags' whenever the run's load stayed engaged), the spans at the crank phase
    (490 ... 500 ms, 190 ... 200 ms) and on the run's clock, 3 % shorter.  The shift is the
    median over a span's first 10 cells (0.25 ms): where the output rests at the band's
    end and the design still moves, it changes by up to that window; and where the output
    has just left a rest its level (0.4 nm above it) is crossed by the design's cycloidal
    approach, ``x ~ s^3``, some 0.3 ms before the design rests: a tolerance of 0.5 ms."""
    late, early = engaged_warning(_short_turn(lift, 0.01), analysis, lift)
    assert "stays engaged where the design has it released, 10 ms of the 500 ms cycle at " \
        "the crank phase (the run's 9.7 ms, from its last cycle's start at 1000 ms)" in late
    assert "490 ... 500 ms at the crank phase, the run's 445.3 ... 455 ms" in late
    assert ": the output leads the design into the load's band" in late
    assert "is released where the design has it engaged, 10 ms of the 500 ms cycle" in early
    assert "190 ... 200 ms at the crank phase, the run's 154.3 ... 164 ms" in early
    assert ": the output leads the design out of the band" in early
    for w in (late, early):
        ((ms, way),) = _shifts(w)
        assert way == "ahead of" and ms == pytest.approx(10.0, abs=0.5)
    assert "lags" not in late + early
    # the same output 10 ms behind: it lags, both ways
    late, early = engaged_warning(_short_turn(lift, -0.01), analysis, lift)
    assert ": the output lags the design and stays inside" in late
    assert ": the output lags the design into the band" in early
    for w in (late, early):
        ((ms, way),) = _shifts(w)
        assert way == "behind" and ms == pytest.approx(10.0, abs=0.5)


def test_the_design_s_work_is_the_band_s_force_over_its_stroke(lift):
    """-sum F v dt of the design on the grid: 49 N over the rise 0 ... 60 mm, 2.94 J (the
    grid's midpoint sum, its error below 1e-6 of it where the motion starts and ends at
    rest)."""
    assert design_work(lift, float(lift.profile.period)) == pytest.approx(49 * 0.06, rel=1e-6)


def test_a_load_released_where_the_design_has_it_engaged_warns(lift, analysis):
    """The other way: the simulated load released at 150 ms where the design's acts until
    200 ms (the output out of the band, or off its stroke, early) is a warning too, of the
    same rule; a run that does both gets both."""
    (w,) = engaged_warning(_sim(0.15), analysis, lift)
    assert w.rule == ENGAGED_RULE
    assert w.startswith("load: the process load of motion lift is released where the "
                        "design has it engaged, 50 ms of the 500 ms cycle at the crank "
                        "phase (the run's 50 ms, ")
    assert "the design's load's impulse there 2.45 N s" in w
    assert "150 ... 200 ms at the crank phase, the run's 150 ... 200 ms (the output " in w
    assert "with the load engaged)" in w
    assert ("engaged 150 ms of the run's 500 ms crank turn (30.0%) against the design's "
            "200 ms of its 500 ms cycle (40.0%)") in w
    assert engaged_warning(_sim(0.2 - 0.9 * ENGAGED_SHARE * 0.5), analysis, lift) == ()
    late, early = engaged_warning(_sim(0.2847, on=0.03), analysis, lift)
    assert "stays engaged where the design has it released, 84.7 ms" in late
    assert "is released where the design has it engaged, 30 ms" in early
    assert "0 ... 30 ms at the crank phase" in early


def test_a_ramped_band_end_reached_early_is_not_a_warning(lift, analysis):
    """The impulse, not the time: with the band's force ramped to zero at its end (the
    cure the warning names), the design stays engaged at a vanishing force while it creeps
    into the dwell; a run that is there 16 ms early releases the load at almost no
    impulse, no warning (the time alone, 16 ms, is over the 1 %).  The bundled press'
    dc dwell_press: released 14.7 ms early where the design's force is ramped to 0 at
    100 mm, silent (it warned by the time)."""
    import hymac
    ramp = replace(lift, load=replace(lift.load, position=(0.0, 0.059, 0.06),
                                      force=(49.0, 49.0, 0.0)))
    assert engaged_warning(_sim(0.184), analysis, ramp) == ()
    assert engaged_warning(_sim(0.184), analysis, lift)            # a flat band: warned
    r = hymac.simulate_machine(PRESS, "dwell_press", drive="dc", cycles=3)
    assert not [w for w in r.warnings if w.startswith("load: the process load of motion")]
    ends = [e for e in r.load_switches.events if e["force_N"] == 0.0]
    # released at 245.7 ms, the design's (ramped) load engaged until 260 ms: over 1 % early
    assert ends[0]["time_s"] < 0.26 - 0.01 * r.period


def test_the_five_bar_dc_run_warns_in_stdout_summary_and_report(tmp_path, capsys):
    out = tmp_path / "fb"
    assert main(["two-input", str(FIVE_BAR), "--simulate", "3", "--drive", "dc",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "load: the process load of motion lift stays engaged where the design has it " \
        "released" in text
    assert "warning: load: the load band ends at x = 60 mm with 49 N" in text
    m = json.loads((out / "summary.json").read_text())["motions"]["lift"]
    (w,) = [w for w in m["simulation"]["warnings"]
            if w.startswith("load: the process load of motion lift")]
    # at the crank phase from the design's release; on the run's clock the stick's end
    assert "200 ... 283.4 ms at the crank phase, the run's " in w
    assert "... 284.7 ms (the output " in w and "from the band's end 60 mm" in w
    assert any(f.startswith("load: the load band ends at x = 60 mm") for f in m["warnings"])
    assert "the process load of motion lift stays engaged where the design has it " \
        "released" in (out / "report.html").read_text()


def test_the_ideal_five_bar_leads_the_design_out_of_the_band_and_says_so():
    """The ideal torque sources lead the design: the output reaches 60 mm at 194.8 ms of
    the last cycle (audit13's summary), and the load is released there, where the design's
    acts until 200 ms; at the crank phase (the last turn starts 1.05 ms after the cycle)
    that is 192.5 ms, 7.4 ms ahead; and the output enters the band 2.7 ms of the phase late:
    the load acts 10.15 ms (2 %) of the phase less a turn than the design's (on the design's
    clock it read 8.85 ms), the warning's other way; it does not stay engaged.  The same
    run's switches say why."""
    import hymac
    r = hymac.simulate_machine(FIVE_BAR, "lift", drive="ideal", cycles=3)
    ends = [e for e in r.load_switches.events if e["force_N"] == 0.0]
    assert ends and ends[0]["position_m"] == pytest.approx(0.06, abs=1e-12)
    (w,) = [w for w in r.warnings if w.startswith("load: the process load of motion")]
    assert w.startswith("load: the process load of motion lift is released where the design "
                        "has it engaged, 10.15 ms of the 500 ms cycle at the crank phase")
    into = (ends[0]["time_s"] + r.t[0] - r.peaks.start) * 1e3      # into the last turn
    assert f"192.5 ... 200 ms at the crank phase, the run's {into:.4g} ... " in w
    assert "0 ... 2.675 ms at the crank phase" in w
    assert ": the output leads the design out of the band" in w
    assert "stays engaged" not in w
