"""Path mode reports the motion's figures, not its samples' (issue 14, path mode): the
five-bar's coupler point kept on a path, followed at any time
(:class:`hymac.linkage.two_input.path_follower.PathFollower`), through the extremes
machinery and the Gauss-Kronrod quadrature of motion mode
(:mod:`hymac.analysis.two_input_path_exact`)."""

from dataclasses import replace

import numpy as np
import pytest

import hymac.analysis.two_input as two_input_module
from hymac.analysis.two_input import analyse_two_input, peak
from hymac.linkage.two_input.path import PathSpec
from tests.linkage.two_input.helpers import PATH_PERIOD, five_bar_path, traced_servo
from tests.linkage.two_input.path_reference import TracedPath

DRIVES = (("hybrid", "constant_speed_motor"), ("hybrid", "servo"), ("two_servo", "servo_1"))
T = PATH_PERIOD


@pytest.fixture(scope="module")
def machine():
    return five_bar_path()


@pytest.fixture(scope="module")
def runs(machine):
    return {n: analyse_two_input(machine, ["loop"], points=n).motions["loop"]
            for n in (360, 20000)}


def _drive(a, key):
    return (a.hybrid if key[0] == "hybrid" else a.two_servo)[key[1]]


def test_the_peaks_are_the_motions_at_360_and_20000_points(runs):
    # the bundled path (a spline through 1000 points): the servo's torque and power peaks
    # are one-sided limits at knots of the spline or refined interior extrema, none in a
    # passage core, so they are the same at both samplings to the extremes' accuracy:
    # round-off, but next to a core (the servo acceleration's minimum at a knot 0.13 ms
    # from one) the rates carry the positions' round-off amplified by ~1/rho^2 (rho >=
    # 0.02), which the one-sided limits' Richardson step triples: 1e-8 relative
    # (measured 3e-9 there, 4e-14 on the servo torque's minimum) -- the samples' peaks
    # are not (the spline's curvature peaks at its knots, 0.4 ms apart, between the
    # samples at 360); and no sample lies beyond them
    a, b = runs[360], runs[20000]
    for key in DRIVES:
        ra, rb = _drive(a, key), _drive(b, key)
        for q in ("speed", "acceleration", "torque", "power"):
            ea, eb = ra.extremes[q], rb.extremes[q]
            assert ea.obtained == eb.obtained == "exact", (key, q)
            for end in ("min", "max"):
                va, vb = getattr(ea, end).value, getattr(eb, end).value
                assert va == pytest.approx(vb, rel=1e-8, abs=1e-12), (key, q, end)
            for r, e in ((ra, ea), (rb, eb)):
                values = getattr(r, q)
                # (the samples next to a core: the same round-off, 1e-9 of the peak)
                tol = 1e-9 * (np.max(np.abs(values)) or 1.0)
                assert e.max.value >= np.max(values) - tol and e.min.value <= np.min(values) + tol
    servo = a.hybrid["servo"]
    assert peak(servo, "torque") > np.max(np.abs(servo.torque)) * (1 + 1e-6)
    assert peak(servo, "torque") == pytest.approx(peak(b.hybrid["servo"], "torque"), rel=1e-8)
    assert peak(servo, "power") == pytest.approx(peak(b.hybrid["servo"], "power"), rel=1e-8)


def test_the_integrals_agree_across_samplings_within_their_bounds(runs):
    # RMS torques and energies by Gauss-Kronrod between the breaks (knots, cores' edges,
    # the powers' zero crossings): the same at 360 and 20,000 points within the stated
    # bounds, which include the passage fits' estimated error (the fits, and so the
    # motion inside the cores, differ between samplings by about that much)
    a, b = runs[360], runs[20000]
    for key in DRIVES:
        ra, rb = _drive(a, key), _drive(b, key)
        assert "path's knots" in ra.integrals["integration"]
        assert "passage fits" in ra.integrals["integration"]
        for k in ("energy_motoring", "energy_regenerating", "torque_rms"):
            assert ra.integrals[k] == pytest.approx(rb.integrals[k], rel=1e-4), (key, k)
    fa, fb = a.flywheel, b.flywheel
    tol = fa["mean_power_bound_W"] + fb["mean_power_bound_W"]
    assert abs(fa["mean_power_W"] - fb["mean_power_W"]) <= tol
    tol = fa["energy_fluctuation_bound_J"] + fb["energy_fluctuation_bound_J"]
    assert abs(fa["energy_fluctuation_J"] - fb["energy_fluctuation_J"]) <= tol


def test_the_energy_balance_closes(runs):
    # no process force and a periodic motion: the kinetic energy of the linkage and of the
    # drives' inertias returns, so the constant-speed motor's and the servo's mean powers
    # cancel, within the sum of their bounds (quadrature and the passage fits' estimate;
    # the fits' rates join the direct ones at the cores' edges only to the fits' error)
    for a in runs.values():
        servo = a.hybrid["servo"]
        mean_servo = (servo.integrals["energy_motoring"]
                      - servo.integrals["energy_regenerating"]) / T
        bound = 2 * a.flywheel["mean_power_bound_W"] + 1e-9
        assert abs(a.flywheel["mean_power_W"] + mean_servo) <= bound
        assert abs(a.flywheel["mean_power_W"]) > 100 * bound   # not trivially zero


def test_the_summary_says_exact_and_validates(runs):
    jsonschema = pytest.importorskip("jsonschema")
    from hymac.analysis.two_input import TwoInputResult
    from hymac.results.figures import summary_schema
    a = runs[360]
    s = TwoInputResult(five_bar_path(), {"loop": a}).summary()
    jsonschema.validate(s, summary_schema())
    servo = s["motions"]["loop"]["arrangements"]["hybrid"]["servo"]
    for k in ("torque_Nm", "power_W", "speed_rad_s"):
        assert servo[k]["obtained"] == "exact", k
    assert "Gauss-Kronrod" in servo["obtained"]["integration"]
    assert not any("could not be solved" in w for w in a.warnings)


def test_on_a_path_in_closed_form_the_peaks_are_the_exact_motions():
    # the traced path (no spline): the exact solution is the tracing motion q2 = 2 +
    # 0.1 sin(w1 t); its servo torque and power from 2^16 samples of it bracket the
    # motion's extremes within max|f''| (h/2)^2 / 2 (the parabola through an extreme);
    # the analysis' peaks at 360 points lie in that bracket (to 1e-7 of the peak: the
    # rates' accuracy through the passages, 1e-6 rad/s^2 in 24.7)
    mach = five_bar_path()
    link = replace(mach.linkage, output_origin=0.0)
    spec = PathSpec("traced", TracedPath(link, 0.3, 2.0, 0.1), T, allow_branch_change=True)
    mach = replace(mach, paths={"traced": spec})
    a = analyse_two_input(mach, ["traced"], points=360).motions["traced"]
    f, h, _ = traced_servo(mach, link, 0.3, 2.0, 0.1)
    torque = f["torque"]
    power = torque * f["speed"]
    servo = a.hybrid["servo"]
    for q, f in (("torque", torque), ("power", power)):
        curv = np.max(np.abs(np.diff(np.concatenate([f[-1:], f, f[:1]]), 2))) / h ** 2
        slack = curv * (h / 2) ** 2 / 2 + 1e-7 * np.max(np.abs(f))
        r = servo.extremes[q]
        assert r.obtained == "exact"
        assert np.max(f) - 1e-7 * np.max(np.abs(f)) <= r.max.value <= np.max(f) + slack
        assert np.min(f) - slack <= r.min.value <= np.min(f) + 1e-7 * np.max(np.abs(f))
    # and the RMS torque is the dense motion's (the rectangle rule on a periodic smooth
    # function: spectrally accurate at 2^16 points)
    assert servo.integrals["torque_rms"] == pytest.approx(np.sqrt(np.mean(torque ** 2)),
                                                          rel=1e-7)


def test_a_passage_without_a_smooth_fit_keeps_the_samples_figures(machine, monkeypatch):
    # a passage no smooth fit joins (stood in for by marking one unrepaired): the motion
    # between the samples is ill-conditioned there, so the figures stay the samples'
    # ("sampled", trapezoid) and a warning says why
    real = two_input_module.follow_path

    def follow(*args, **kwargs):
        pm = real(*args, **kwargs)
        return replace(pm, passages=pm.passages[1:], unrepaired=(pm.passages[0].te,))

    monkeypatch.setattr(two_input_module, "follow_path", follow)
    a = analyse_two_input(machine, ["loop"], points=120).motions["loop"]
    servo = a.hybrid["servo"]
    assert servo.extremes is None or servo.extremes == {}
    assert any("are the samples'" in w and "13.3" in w for w in a.warnings)
    assert "mean_power_bound_W" not in a.flywheel
