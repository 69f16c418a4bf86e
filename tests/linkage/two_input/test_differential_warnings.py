"""The differential machine's singularity warnings speak of the slider-crank's dead centres
as ``hymac analyse`` does (bottom (x = 0), top (x = stroke); a dwell met with non-zero
jerk, a speed step at a dead centre, the cure), not of a five-bar's leverages."""

import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.analyse import analyse_motion
from hymac.analysis.two_input import analyse_two_input
from hymac.config import load_rig
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.singularity import SingularityEvent

RIG_TOML = Path(__file__).resolve().parents[3] / "src" / "hymac" / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def result():
    return analyse_two_input(load_two_input(RIG_TOML), None, 360)


def _events(a):
    return [w for w in a.warnings if "dead centre (crank and rod in line" in w]


def test_dead_centres_are_named_by_the_slider_position(result):
    stroke = load_rig(RIG_TOML).linkage.stroke
    for name, a in result.motions.items():
        dc = [e for e in a.events if e.kind == "dead_centre"]
        assert dc and len(_events(a)) == len(dc), name
        for e in dc:
            k = int(np.argmin(np.abs(a.t - e.time)))
            x = float(a.x[k])
            # the named dead centre is the one the slider is at (x = 0 or x = stroke)
            want = "bottom (x = 0)" if x < 0.5 * stroke else "top (x = stroke)"
            assert e.where == want and min(abs(x), abs(x - stroke)) < 0.05 * stroke, (name, x)
        for w in a.warnings:
            assert "the output's dead centre" not in w and "du/dq of rank 0" not in w
    rr = result.motions["rr"]
    # R-R passes the top dead centre at 112 ms (its knot 1: x = stroke, v = 0) at speed
    top = [w for w in _events(rr) if "top (x = stroke)" in w]
    assert len(top) == 1 and top[0].startswith("at t = 112 ms the crank passes the slider "
                                               "through the top (x = stroke) dead centre")


def test_hymac_analyse_s_dwell_findings_are_the_differential_s(result):
    rig = load_rig(RIG_TOML)
    for name in ("rdr", "rrd"):
        a = result.motions[name]
        ref = analyse_motion(rig, rig.motions[name], ["hybrid"], points=360, step_study=False)
        want = [w for w in ref.warnings if "dead centre" in w and "(knot" in w]
        assert want and all(w in a.warnings for w in want), name
        assert any(w.startswith("cure: ") for w in a.warnings)
        # the inverse's own "comes to rest at" for the same knot is not said twice
        rest = [w for w in a.warnings if "comes to rest at" in w]
        assert len(rest) == sum("comes to rest at" in w for w in want)
    assert not any(w.startswith("cure: ") for w in result.motions["rr"].warnings)


def test_a_five_bar_event_keeps_its_own_wording():
    e = SingularityEvent(0.1, "dead_centre", 0.01, True, 1.0, 2.0)
    assert "the output's dead centre" in e.describe()
    s = SingularityEvent(0.1, "dead_centre", 0.01, True, 1.0, 2.0, "top (x = stroke)")
    assert s.describe().startswith("at t = 100 ms the crank passes the slider through the top")
    assert "1 % of their peaks; near it the servo crank turns at up to 1 rad/s (2 rad/s" \
        in s.describe()
    assert math.isclose(s.measure, 0.01)
