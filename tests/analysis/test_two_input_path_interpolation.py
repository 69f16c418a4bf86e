"""Path mode's interpolation bound (issue 14 item 2, left open 6): the figures of the spline
through a path's points, against those of the path the points sample, on a path known in
closed form (:class:`tests.linkage.two_input.path_reference.TracedPath`, the coupler curve
the bundled example's servo swing traces): each figure from the points lies within the
bound (:mod:`hymac.analysis.two_input_path_interpolation`) of the curve's, for the quintic
and the cubic (the path's ``degree``), and the bound is the error's size, not a blanket."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.analysis.two_input_path_interpolation import QUANTITIES, interpolation_text
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.path import ClosedPath, PathSpec
from tests.linkage.two_input.path_reference import TracedPath

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
T = 0.4
DRIVES = (("hybrid", "servo"), ("hybrid", "constant_speed_motor"), ("two_servo", "servo_1"))
UNITS = {"speed": "rad_s", "acceleration": "rad_s2", "torque": "Nm", "power": "W"}


def _analyse(machine, path):
    spec = PathSpec("p", path, T, allow_branch_change=True)
    return analyse_two_input(replace(machine, paths={"p": spec}), ["p"], points=360).motions["p"]


@pytest.fixture(scope="module")
def runs():
    machine = load_two_input(EXAMPLES / "five-bar-path.toml")
    curve = TracedPath(replace(machine.linkage, output_origin=0.0), 0.3, 2.0, 0.1)
    exact = _analyse(machine, curve)
    out = {}
    # (the cubic needs more points than the quintic: at 1000 its half's passage fit does
    # not join, so no bound is given; at 400 the cubic's own does not, so no exact figures)
    for degree, n in ((5, 400), (3, 2000)):
        sigma = 0.3 + 2 * math.pi * np.arange(n) / n
        out[degree] = _analyse(machine, ClosedPath(curve.at(sigma).T, degree=degree))
    return exact, out


def _req(a, key):
    return (a.hybrid if key[0] == "hybrid" else a.two_servo)[key[1]]


@pytest.mark.parametrize("degree", [5, 3])
def test_the_curves_figures_lie_within_the_bound_of_the_points(runs, degree):
    exact, by = runs
    a = by[degree]
    b = a.interpolation
    assert b["estimated"] and b["degree"] == degree and b["points"] == len(a.path.points)
    for key in DRIVES:
        got, ref, bound = _req(a, key), _req(exact, key), b["drives"][".".join(key)]
        for q in QUANTITIES:
            e, r = got.extremes[q], ref.extremes[q]
            # (the curve's servo acceleration is left "sampled", its grid's extreme: the
            # rates' round-off next to a passage; the comparison holds all the same)
            assert e.obtained == "exact" and r.obtained in ("exact", "sampled"), (key, q)
            for end in ("min", "max"):
                err = abs(getattr(e, end).value - getattr(r, end).value)
                assert err <= bound[f"{q}_{UNITS[q]}"] + 1e-12, (degree, key, q, end)
        for k, unit in (("torque_rms", "Nm"), ("energy_motoring", "J"),
                        ("energy_regenerating", "J")):
            assert abs(got.integrals[k] - ref.integrals[k]) <= bound[f"{k}_{unit}"], (key, k)
    for k in ("mean_power_W", "energy_fluctuation_J"):
        assert abs(a.flywheel[k] - exact.flywheel[k]) <= b["flywheel"][k]


@pytest.mark.parametrize("degree", [5, 3])
def test_the_bound_holds_on_the_whole_cycle_and_is_the_errors_size(runs, degree):
    # what the bound rests on: the largest change of each quantity over the cycle outside
    # the passage cores (the figures' grid), which bounds every extreme's change; and it is
    # not a blanket: the servo acceleration's within 25 times its true largest error there
    # (measured 18 times for the quintic at 400 points, 4.2 for the cubic at 2000: the
    # halves' error is ~2^4 and ~2^2 times the full spline's)
    exact, by = runs
    a = by[degree]
    grid = a.chain.t_s
    got, ref = a.chain.evaluate(grid), exact.chain.evaluate(grid)
    outside = ~(a.chain.state(grid).in_passage | exact.chain.state(grid).in_passage)
    bound = a.interpolation["drives"]
    for key in DRIVES:
        for q in QUANTITIES:
            err = np.abs(got[(key, q)] - ref[(key, q)])[outside]
            assert np.max(err) <= bound[".".join(key)][f"{q}_{UNITS[q]}"] + 1e-12, (key, q)
    worst = float(np.max(np.abs(got[(DRIVES[0], "acceleration")]
                                - ref[(DRIVES[0], "acceleration")])[outside]))
    ratio = bound["hybrid.servo"]["acceleration_rad_s2"] / worst
    print(f"degree {degree}: bound / largest error {ratio:.3g}")
    assert ratio <= 25


def test_the_bound_is_reported_beside_the_figures(runs, validator):
    # stdout's line and summary.json's key (the report's table is written from the same)
    exact, by = runs
    a = by[5]
    text = interpolation_text(a.interpolation)
    s = a.interpolation["drives"]["hybrid.servo"]
    assert f"acceleration {s['acceleration_rad_s2']:.2g} rad/s^2" in text
    assert "path_interpolation_bound" in text and "400 points" in text
    from hymac.analysis.two_input import TwoInputResult
    machine = load_two_input(EXAMPLES / "five-bar-path.toml")
    whole = TwoInputResult(machine, {"p": a}).summary()
    summary = whole["motions"]["p"]
    assert summary["path_interpolation_bound"] is a.interpolation
    import json
    validator.validate(json.loads(json.dumps(whole)))
    from hymac.cli.two_input import _table              # the stdout table's line
    assert "  " + text in _table(TwoInputResult(machine, {"p": a})).splitlines()
    # a closed-form path has no points: no bound, no key
    assert exact.interpolation is None
    assert "path_interpolation_bound" not in TwoInputResult(
        machine, {"t": exact}).summary()["motions"]["t"]


def test_the_report_has_the_bounds_table(runs, tmp_path):
    from hymac.analysis.two_input import TwoInputResult
    from hymac.report.two_input_page import write_two_input_report
    _, by = runs
    a = by[5]
    machine = load_two_input(EXAMPLES / "five-bar-path.toml")
    html = write_two_input_report(tmp_path, TwoInputResult(machine, {"p": a})).read_text()
    s = a.interpolation["drives"]["hybrid.servo"]
    assert "Path interpolation bound" in html and "hybrid: servo" in html
    assert "two servos: servo 1" in html and "hybrid: constant-speed motor" in html
    i = html.index("Path interpolation bound")
    assert f"{s['acceleration_rad_s2']:.2g}" in html[i:] and "400 points" in html[i:]


def test_no_bound_is_the_reason_said():
    text = interpolation_text({"estimated": False, "reason": "the points are too sparse"})
    assert "no bound of the points' interpolation error: the points are too sparse" in text


def test_the_bundled_points_as_a_cubic_get_no_bound_and_the_reason():
    # at 1000 points the cubic's own passages are fitted, but its halves' (500 points) are
    # not joined by a smooth fit: no bound, and the reason, rather than a number
    from hymac.analysis.two_input import analyse_path_two_input
    machine = load_two_input(EXAMPLES / "five-bar-path.toml")
    spec = machine.paths["loop"]
    cubic = replace(spec, path=ClosedPath(spec.path.points, spec.path.where, 3))
    b = analyse_path_two_input(machine, cubic, 360).interpolation
    assert b["estimated"] is False and "drives" not in b
    assert "spline of degree 3 through every other point is not usable" in b["reason"]
    assert "no smooth fit joins" in b["reason"]
    assert interpolation_text(b).endswith("at this degree")
