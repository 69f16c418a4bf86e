"""Audit 14, item 2: the optimiser's base is the design as written, and its bounds are
checked.  A base value outside the bounds used to be clamped silently and the clamped
design reported as "base" (the improvement against a design nobody wrote); bounds that
break the field's own constraint (a length < 0) ran every evaluation and exited 3."""

import json
import re
import textwrap
import warnings

import numpy as np
import pytest

from hymac.cli import main
from hymac.errors import HymacWarning, InputError
from hymac.studies.optimise import optimise
from hymac.studies.optimise_report import bound_notes, optimisation_verdict
from hymac.studies.study import parse_study

BASIC_RATIO = 0.739285714285714          # the bundled thesis rig's rho


def _study(low, high, field="differential.basic_ratio", **opt):
    return parse_study({
        "study": {"name": "bounds", "motion": "rr", "points": 90},
        "parameter": [{"field": field, "low": low, "high": high}],
        "optimise": {"objective": "servo_peak_power_W", "method": "slsqp", "maxiter": 3, **opt}},
        optimiser=True)


def test_a_base_outside_the_bounds_is_reported_as_written():
    study = _study(0.80, 0.85)
    with pytest.warns(HymacWarning, match=r"differential\.basic_ratio = 0\.739286 of the base "
                      r"config lies outside the bounds \[0\.8, 0\.85\]"):
        r = optimise(study)
    # the base is the rig as written, evaluated; the search started clamped into the box
    assert r.base["x"].tolist() == [BASIC_RATIO]
    assert r.start["x"].tolist() == [0.80]
    assert r.outside == ({"field": "differential.basic_ratio", "value": BASIC_RATIO,
                          "low": 0.80, "high": 0.85, "start": 0.80},)
    assert np.isfinite(r.base["servo_peak_power_W"])
    assert r.base["servo_peak_power_W"] != r.start["servo_peak_power_W"]
    # the base is no design of the search: the archive holds only designs inside the box
    assert all(0.80 <= rec["x"][0] <= 0.85 for rec in r.archive)
    s = r.summary()
    assert s["improvement"] == pytest.approx(1 - r.best["servo_peak_power_W"]
                                             / r.base["servo_peak_power_W"], rel=1e-12)
    assert s["base_outside_bounds"][0]["field"] == "differential.basic_ratio"
    notes = bound_notes(r)
    assert notes[0].startswith("the base design (the config as written) has "
                               "differential.basic_ratio = 0.739286, outside the bounds "
                               "[0.8, 0.85]")
    assert all(n in optimisation_verdict(r).details for n in notes)


def test_a_base_inside_the_bounds_is_unchanged():
    with warnings.catch_warnings():
        warnings.simplefilter("error", HymacWarning)
        r = optimise(_study(0.6, 0.9))
    assert r.outside == () and r.start is None and r.base["x"].tolist() == [BASIC_RATIO]
    assert "base_outside_bounds" not in r.summary()


def test_an_optimum_on_a_bound_is_flagged():
    # the base (0.739) is the least servo power in [0.70, 0.74]? whichever end the search
    # ends at, a point on the box is named, one strictly inside is not
    r = optimise(_study(0.70, 0.74))
    on = r.at_bounds()
    x = float(r.best["x"][0])
    assert bool(on) == (abs(x - 0.70) <= 4e-11 or abs(x - 0.74) <= 4e-11)
    from dataclasses import replace
    pinned = replace(r, best=dict(r.best, x=np.array([0.74])), success=True)
    assert pinned.at_bounds() == [{"field": "differential.basic_ratio", "bound": "upper",
                                   "value": 0.74}]
    assert ("the optimum is at the upper bound of differential.basic_ratio (0.74): widen "
            "the bounds") in bound_notes(pinned)
    inside = replace(r, best=dict(r.best, x=np.array([0.72])), success=True)
    assert inside.at_bounds() == [] and bound_notes(inside) == ()


@pytest.mark.parametrize("key,low,high", [("low", -0.07, 0.07), ("low", -0.09, -0.05)])
def test_bounds_outside_the_fields_own_constraint_are_refused_up_front(key, low, high):
    study = _study(low, high, field="slider_crank.crank_radius")
    with pytest.raises(InputError) as info:
        optimise(study)
    e = info.value
    assert e.field == f"parameter[0].{key}" and e.value == (low if key == "low" else high)
    assert e.constraint.startswith("slider_crank.crank_radius must be > 0")
    assert e.constraint.endswith("the bounds must lie inside the values the field may take")


def test_the_cli_says_the_base_lies_outside_the_bounds(tmp_path, capsys):
    study = tmp_path / "o.toml"
    study.write_text(textwrap.dedent("""
        [study]
        name = "off"
        motion = "rr"
        points = 90
        [[parameter]]
        field = "differential.basic_ratio"
        low = 0.80
        high = 0.85
        [optimise]
        objective = "servo_peak_power_W"
        method = "slsqp"
        maxiter = 3
        """))
    with warnings.catch_warnings():
        warnings.simplefilter("default", HymacWarning)      # as the CLI runs: printed
        assert main(["optimise", str(study), "--out", str(tmp_path / "o"),
                     "--no-figures"]) == 0
    cap = capsys.readouterr()
    assert ("hymac: warning: differential.basic_ratio = 0.739286 of the base config lies "
            "outside the bounds [0.8, 0.85]") in cap.err
    assert "(the config as written, outside the bounds) -> optimum" in cap.out
    assert "the search started from differential.basic_ratio = 0.8" in cap.out
    assert "exceeded.." not in cap.out and ".;" not in cap.out
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["base"]["parameters"] == {"differential.basic_ratio": BASIC_RATIO}
    assert s["start"]["parameters"] == {"differential.basic_ratio": 0.8}
    report = (tmp_path / "o" / "report.html").read_text()
    status = re.search(r"own status: ([^<]*)<", report).group(1)
    assert "outside the bounds [0.8, 0.85]" in report
    assert status == "slsqp: Optimization terminated successfully."     # one full stop


def test_the_report_shows_no_raw_booleans(tmp_path):
    from hymac.studies.optimise_report import _cell
    assert (_cell(False), _cell(True), _cell(0.5)) == ("no", "yes", 0.5)
