"""The servo-side singularity warnings say what the solved motion does (issue 14 audit,
item 3): near a type-I singularity or the servo's dead centre the servo speed
w2 = (v - u_1 w1)/u_2 is finite where the motion makes the numerator vanish with u_2 and
unbounded where it does not; the warning reads which from w2, it does not assume it."""

import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.base import TwoInputMotion
from hymac.linkage.two_input.five_bar import FiveBar
from hymac.linkage.two_input.singularity import singularity_events

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
GEOM = dict(ground=0.25, crank1=0.06, crank2=0.08, coupler1=0.25, coupler2=0.22)


@pytest.mark.parametrize("points", [360, 2000])
def test_the_path_example_passes_its_type_i_singularities_at_a_finite_servo_speed(points):
    # five-bar-path.csv was traced by q2 = 2.0 + 0.1 sin(w1 t): |w2| <= 0.1 w1 = 1.5708
    # rad/s through both passages of the servo crank's line with coupler 2 (~13 and ~120
    # ms); the solved speed stays within 1 % of it at any sampling (the path's spline
    # through 1000 points), so "grows without bound" would be false
    m = analyse_two_input(load_two_input(EXAMPLES / "five-bar-path.toml"), ["loop"],
                          points).motions["loop"]
    w1 = 2 * math.pi / 0.4
    assert float(np.max(np.abs(m.motion.w2))) == pytest.approx(0.1 * w1, rel=0.01)
    type_i = [e for e in m.events if e.kind == "inverse_servo"]
    # two passages, two events (one run of |sin| < margin held both before)
    assert [round(e.time * 1e3) for e in type_i] == [13, 120]
    assert all(e.passed for e in type_i)
    servo_side = [e for e in m.events if e.kind in ("inverse_servo", "servo_leverage")]
    for e in servo_side:
        assert e.servo_speed_rad_s <= e.servo_speed_elsewhere_rad_s
        assert "finite speed" in e.describe()
    # no servo-leverage event repeats a type-I event at its time (type I implies du/dq2 = 0)
    lev = [e.time for e in servo_side if e.kind == "servo_leverage"]
    assert not any(abs(t - e.time) < 0.4 / points * 1.5 for t in lev for e in type_i)
    assert not any("without bound" in w for w in m.warnings)


def test_a_servo_speed_that_peaks_at_the_dead_centre_is_called_unbounded():
    # q1 held, q2 swept across the servo crank's line with coupler 2, and w2 = c / sin(...)
    # as a motion that does not vanish with u_2 gives (v - u_1 w1 = c): it peaks there
    fb = FiveBar(**GEOM)
    t = np.linspace(0.0, 1.0, 2001)
    q1 = np.full_like(t, 1.0)
    q2 = np.linspace(0.2, 2.8, len(t))
    ok = fb.assembles(q1, q2)
    t, q1, q2 = t[ok], q1[ok], q2[ok]
    sin = fb.loop_jacobians(q1, q2).inverse_servo
    w2 = 0.01 / np.maximum(np.abs(sin), 1e-4)
    m = TwoInputMotion(t, q1, 0 * q1, 0 * q1, q2, w2, 0 * q2, np.zeros(len(t), bool))
    e = next(e for e in singularity_events(fb, m) if e.kind == "inverse_servo")
    assert e.servo_speed_rad_s > 5 * e.servo_speed_elsewhere_rad_s
    assert "rise without bound" in e.describe() and "finite" not in e.describe()
    # the same passage at a speed the motion keeps finite says so
    m0 = TwoInputMotion(t, q1, 0 * q1, 0 * q1, q2, np.full_like(t, 2.6), 0 * q2,
                        np.zeros(len(t), bool))
    e0 = next(e for e in singularity_events(fb, m0) if e.kind == "inverse_servo")
    assert "carries it through at a finite speed" in e0.describe()


def test_a_servo_speed_equal_to_its_peak_elsewhere_is_finite():
    # the bundled path example at 20,000 samples: near the type-I passage at 13.4 ms the
    # servo turns at its cycle peak 0.1 w1 = 1.5708 rad/s, read 3e-7 above the peak
    # elsewhere (the path's spline); that is a finite speed, not one rising without bound
    # (which exceeds the speed elsewhere ~1/margin = 6x at the default margin)
    from hymac.linkage.two_input.singularity import SingularityEvent
    e = SingularityEvent(0.0134, "inverse_servo", 1e-5, True, 1.5707968, 1.5707963)
    assert "finite speed" in e.describe() and "without bound" not in e.describe()
    e = SingularityEvent(0.0134, "inverse_servo", 1e-5, True, 6 * 1.5707963, 1.5707963)
    assert "without bound" in e.describe()
