"""The two-input analysis reports the motion's figures, not its samples' (issue 14's audit,
item 1): peaks, jumps, means and energies of ``hymac two-input`` through the slider-crank's
extremes machinery (:func:`hymac.analysis.extremes.function_extremes`) and the quadrature
of :mod:`hymac.analysis.quadrature`."""

import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.quadrature import (G7_WEIGHTS, GK15_NODES, GK15_WEIGHTS, bracketed_roots,
                                       cycle_quadrature)
from hymac.analysis.two_input import analyse_two_input, peak
from hymac.config_two_input import load_two_input
from hymac.studies.two_input_design import design_row

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
DRIVES = (("hybrid", "constant_speed_motor"), ("hybrid", "servo"), ("two_servo", "servo_1"))
#: The process work per cycle, integral of F dx over the rise, from the load tables of
#: seven-link-press.toml by hand: dwell_press 20 kN x 4 mm + (20 + 0)/2 kN x 1 mm = 90 J;
#: drawing 8 kN x 40 mm = 320 J.
PROCESS_WORK = {"dwell_press": 90.0, "drawing": 320.0}


@pytest.fixture(scope="module")
def press():
    return load_two_input(EXAMPLES / "seven-link-press.toml")


@pytest.fixture(scope="module")
def runs(press):
    return {n: analyse_two_input(press, points=n) for n in (360, 20000)}


def _drive(a, key):
    return (a.hybrid if key[0] == "hybrid" else a.two_servo)[key[1]]


def test_gauss_kronrod_constants():
    # K15 integrates degree 22 exactly and not 24, G7 degree 13 and not 14
    for k in range(0, 26, 2):
        exact = 2.0 / (k + 1)
        assert (abs(GK15_WEIGHTS @ GK15_NODES ** k - exact) < 1e-14) == (k <= 22)
        assert (abs(G7_WEIGHTS @ GK15_NODES ** k - exact) < 1e-14) == (k <= 13)


def test_quadrature_of_a_kinked_function_and_its_bound():
    # |sin t| over [0, 2 pi] cut at its kink pi: 4, to the bound the rule states
    q = cycle_quadrature([0.0, math.pi, 2 * math.pi], 2 * math.pi / 7)
    value, bound = q.integral(np.abs(np.sin(q.t)))
    assert abs(value - 4.0) <= bound + 1e-14 and bound < 1e-10
    roots = bracketed_roots(np.cos, [1.0, 4.0], [2.0, 5.0], np.cos([1.0, 4.0]),
                            np.cos([2.0, 5.0]), 1e-13)
    np.testing.assert_allclose(roots, [math.pi / 2, 3 * math.pi / 2], atol=1e-12)


def test_peaks_at_360_points_are_the_motions(runs):
    """The extremes at 360 points are those at 20000 (both the motion's) and bracket the
    20000-point sampled extremes from outside, within what one sample step can hide:
    the true extreme lies within one step h of a sample, and on the smooth side of it the
    quantity changes over a step by at most max |q(t_i+1) - q(t_i)| over the steps that
    straddle no jump (a jump's one-sided limit is approached from its own side)."""
    for name in PROCESS_WORK:
        a, b = runs[360].motions[name], runs[20000].motions[name]
        for key in DRIVES:
            ra, rb = _drive(a, key), _drive(b, key)
            for q in ("speed", "acceleration", "torque", "power"):
                ea, eb = ra.range(q), rb.range(q)
                assert ea.obtained == "exact" and eb.obtained == "exact", (name, key, q)
                y = np.append(getattr(rb, q), getattr(rb, q)[0])
                t = np.append(rb.t, rb.t[0] + b.period)
                jumps = [j.time for j in rb.jumps if j.quantity.startswith(
                    {"constant_speed_motor": "constant-speed", "servo": "servo",
                     "servo_1": "crank-1"}[key[1]] + " " + q)]
                smooth = np.ones(t.size - 1, bool)
                for tj in jumps:
                    smooth &= ~((t[:-1] <= tj + 1e-12) & (t[1:] >= tj - 1e-12))
                step = float(np.max(np.abs(np.diff(y))[smooth]))
                scale = float(np.max(np.abs(y)))
                for end, sign in (("max", 1.0), ("min", -1.0)):
                    va, vb = getattr(ea, end).value, getattr(eb, end).value
                    sampled = sign * float(np.max(sign * y))
                    assert va == pytest.approx(vb, rel=1e-9, abs=1e-9 * scale)
                    assert 0.0 <= sign * (va - sampled) + 1e-9 * scale <= step + 1e-9 * scale
    # the audit's numbers: 5273 W / 846.6 W sampled at 360 points, 5389 / 892.2 W at 20000
    assert peak(runs[360].motions["dwell_press"].hybrid["servo"], "power") > 5389.3
    assert peak(runs[360].motions["drawing"].hybrid["servo"], "power") > 892.16


def test_jumps_at_the_load_breakpoint_and_the_knot(runs):
    a = runs[360].motions["dwell_press"]
    # crank 2's torque steps where the ram reaches x = 95 mm, the force table's first row
    x95 = [j for j in a.hybrid["servo"].jumps if j.quantity == "servo torque (hybrid)"]
    assert len(x95) == 1
    spec_x = np.interp(x95[0].time, a.t, a.x)
    assert spec_x == pytest.approx(0.095, abs=1e-4)
    assert x95[0].left > 0 > x95[0].right
    # and the analysis says so (the audit: "no warning")
    assert any("crosses a breakpoint of the load table" in w and "servo torque (hybrid) steps"
               in w for w in a.warnings)
    metrics = a.hybrid["servo"].metrics()
    assert metrics["jumps"] and metrics["power_W"]["obtained"] == "exact"
    # drawing: the force stops at the 340 ms knot (the dwell): the peak is its left limit
    d = runs[360].motions["drawing"].hybrid["servo"].range("power")
    assert d.max.side == "left" and d.max.time == pytest.approx(0.340, abs=1e-12)


def test_energy_balance_closes_at_360_points(runs):
    """Over a cycle the kinetic and potential energies and the motors' inertia return to
    their start, so the motors' net work is the process work, integral of F dx by hand."""
    for n, r in runs.items():
        for name, work in PROCESS_WORK.items():
            a = r.motions[name]
            net = {k: _drive(a, k).energy_motoring - _drive(a, k).energy_regenerating
                   for k in DRIVES}
            f = a.flywheel
            bound = f["mean_power_bound_W"] * a.period + 1e-9 * work + 1e-6
            servo = net[("hybrid", "servo")]
            assert f["mean_power_W"] * a.period + servo == pytest.approx(work, abs=bound)
            assert net[("hybrid", "constant_speed_motor")] + servo == pytest.approx(work, abs=bound)
            assert net[("two_servo", "servo_1")] + servo == pytest.approx(work, abs=bound)
    # 360 and 20000 points: the same mean power and flywheel (the motion's)
    for name in PROCESS_WORK:
        f1, f2 = runs[360].motions[name].flywheel, runs[20000].motions[name].flywheel
        assert f1["mean_power_W"] == pytest.approx(f2["mean_power_W"], rel=1e-9)
        assert f1["energy_fluctuation_J"] == pytest.approx(f2["energy_fluctuation_J"], rel=1e-9)


def test_the_study_reports_the_number_the_command_prints(press, runs):
    for points in (60, 120):
        row = design_row(press, "dwell_press", {}, points=points)
        assert row["servo_peak_power_W"] == pytest.approx(
            peak(runs[360].motions["dwell_press"].hybrid["servo"], "power"), rel=1e-9)


def test_the_summary_says_how_the_figures_were_obtained(runs):
    jsonschema = pytest.importorskip("jsonschema")
    from hymac.results.figures import summary_schema
    s = runs[360].summary()
    jsonschema.validate(s, summary_schema())
    hybrid = s["motions"]["dwell_press"]["arrangements"]["hybrid"]
    servo = hybrid["servo"]
    assert servo["power_W"]["obtained"] == "exact" and servo["torque_Nm"]["obtained"] == "exact"
    assert any(j["quantity"] == "servo torque (hybrid)" for j in servo["jumps"])
    assert "Gauss-Kronrod" in servo["obtained"]["integration"]
    fly = hybrid["flywheel"]
    assert 0 <= fly["mean_power_bound_W"] < 1e-6 * fly["mean_power_W"]
    assert 0 <= fly["energy_fluctuation_bound_J"] < 1e-6 * fly["energy_fluctuation_J"]
