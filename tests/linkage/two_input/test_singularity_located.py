"""Singular configurations are located on the motion, not at its samples (audit 11, item 1).

The audit: ``hymac two-input ex/seven-link-press.toml --motion dwell_press`` said "at t =
319.6 ms passes through: the constant-speed crank comes within 0.201 deg of line with
coupler 1" at 360 points and "within 0.00252 deg" at 5000 -- the nearest sample's angle --
and its cycle-end entry quoted the t = 0 sample (0.0272 deg) for a crossing at 599.964 ms.
A passage (the measure changes sign) is now Brent's root of the measure on the motion's
exact kinematics (the analysis chain's ``angles``), its measure 0; a near miss is a
bounded minimiser's smallest ``|measure|`` between the samples.

Bounds: Brent's ``xtol`` is 1e-10 of a sample step (1.7e-13 s at 360 points over 600 ms)
and the chain's Newton solve meets the output to round-off, so a crossing's time agrees
between 360 and 5000 points to ~1e-12 s; 1e-9 s is asserted (against the sample step,
1.7 ms, of the old error).  A near miss's minimum is flat: its measure agrees to the
minimiser's tolerance squared times the curvature (< 1e-12), its time to ~sqrt(1e-12 /
curvature) ~ 1e-6 of a step: 1e-8 s is asserted.  The differential's dead centres are
solved through the slider-crank's inverse, whose crank angle is good to ~sqrt(eps) there
(x = stroke - O(dtheta^2)): 1e-7 s.  In path mode the follower's smooth fit across a
type-I passage bounds the time (its error 2.9e-5 rad/s): 1e-6 s.
"""

from pathlib import Path

import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _events(name, motions=None, margin=None, points=(360, 5000)):
    m = load_two_input(EXAMPLES / name)
    kw = {} if margin is None else {"margin": margin}
    return {n: {k: a.events for k, a in analyse_two_input(m, motions, n, **kw).motions.items()}
            for n in points}


@pytest.fixture(scope="module")
def press():
    return _events("seven-link-press.toml", ["dwell_press"])


def test_the_press_passages_are_located_independent_of_the_points(press):
    a, b = press[360]["dwell_press"], press[5000]["dwell_press"]
    assert [e.kind for e in a] == [e.kind for e in b] == ["inverse_constant"] * 2
    for e, f in zip(a, b):
        assert e.passed and f.passed and e.obtained == f.obtained == "exact"
        assert e.measure == f.measure == 0.0
        assert abs(e.time - f.time) < 1e-9
    # the cycle-end entry is the crossing's, 0.036 ms before the cycle's end, not t = 0's
    assert a[1].time == pytest.approx(0.599963793, abs=1e-9)
    assert a[0].time == pytest.approx(0.319554407, abs=1e-9)


def test_the_press_warning_says_in_line_at_the_located_time():
    m = load_two_input(EXAMPLES / "seven-link-press.toml")
    w = [w for w in analyse_two_input(m, ["dwell_press"]).motions["dwell_press"].warnings
         if "coupler 1" in w]
    assert w[0].startswith("at t = 319.554 ms passes through: the constant-speed crank comes "
                           "in line with coupler 1")
    assert w[1].startswith("at t = 599.964 ms passes through")
    assert not any("within 0" in x or "0.201 deg" in x or "0.0272 deg" in x for x in w)


def test_the_summary_measure_is_the_motions():
    m = load_two_input(EXAMPLES / "seven-link-press.toml")
    s = analyse_two_input(m, ["dwell_press"]).summary()["motions"]["dwell_press"]
    assert [(e["measure"], e["obtained"]) for e in s["singularities"]] == [(0.0, "exact")] * 2


def test_the_five_bar_passage_near_its_start():
    ev = _events("five-bar.toml")
    for e, f in zip(ev[360]["lift"], ev[5000]["lift"]):
        assert e.measure == f.measure == 0.0 and abs(e.time - f.time) < 1e-9
    # the audit's "t = 0.04627 ms ... 0.0243 deg": the crossing is at 0.0464416 ms
    assert ev[360]["lift"][0].time == pytest.approx(4.64416e-5, abs=1e-10)


def test_a_near_miss_is_the_motions_minimum():
    # at a 0.6 margin the five-bar's servo leverage dips to 35.8 % of its peak at 107.4 ms
    # without crossing zero: the minimum between the samples, not the nearest sample's
    ev = _events("five-bar.toml", margin=0.6)
    a = [e for e in ev[360]["lift"] if not e.passed]
    b = [e for e in ev[5000]["lift"] if not e.passed]
    assert len(a) == len(b) == 1 and a[0].kind == b[0].kind == "servo_leverage"
    assert a[0].obtained == "exact"
    assert abs(a[0].measure - b[0].measure) < 1e-12
    assert abs(a[0].time - b[0].time) < 1e-8


def test_the_differential_dead_centre_is_located():
    ev = _events("thesis-rig.toml", ["rr"])
    a, b = ev[360]["rr"], ev[5000]["rr"]
    assert [e.kind for e in a] == [e.kind for e in b] == ["dead_centre"] * 2
    for e, f in zip(a, b):
        assert e.measure == f.measure == 0.0 and abs(e.time - f.time) < 1e-7
    assert a[1].time == pytest.approx(0.112, abs=1e-7)     # the R-R's top dead centre knot


def test_without_the_kinematics_the_sample_is_labelled():
    from hymac.linkage.two_input.singularity import SingularityEvent
    e = SingularityEvent(0.3196, "inverse_constant", 3.5e-3, True)
    assert e.obtained == "sampled"
    assert e.describe(0.6).endswith("(at the samples: the nearest sample's value, not the "
                                    "motion's closest approach)")


@pytest.mark.parametrize("name, motion, margin, most", [
    ("five-bar.toml", "lift", None, 2), ("five-bar.toml", "lift", 0.9, 2),
    ("seven-link-press.toml", "dwell_press", 0.7, 2), ("thesis-rig.toml", "rr", None, 4)])
def test_the_events_are_located_together_in_few_chain_evaluations(name, motion, margin, most):
    # each round of the searches is one chain evaluation for all events (batch_search):
    # where the measures are smooth, two (the interpolant's nodes, then the probes) -- the
    # scalar searches before took ~8 evaluations a passage and 10-25 a near miss, each.  The
    # R-R's top dead centre lies on a knot of its motion law (t = 112 ms), where the slider's
    # inverse resolves the crank to ~sqrt(eps) only: its probes fall back to Brent's method
    from hymac.linkage.two_input.singularity import DEFAULT_MARGIN, singularity_events
    m = load_two_input(EXAMPLES / name)
    a = analyse_two_input(m, [motion], 360,
                          **({} if margin is None else {"margin": margin})).motions[motion]
    calls = []

    def angles_at(s):
        calls.append(len(s))
        return a.chain.angles(s)

    ev = singularity_events(a.linkage, a.motion, margin or DEFAULT_MARGIN, periodic=True,
                            angles_at=angles_at)
    assert [(e.kind, e.time, e.measure) for e in ev] == [(e.kind, e.time, e.measure)
                                                         for e in a.events]
    assert len(ev) >= 2 and all(e.obtained == "exact" for e in ev)
    assert len(calls) <= most
