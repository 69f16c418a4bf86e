"""Objectives of a slider-crank study that make no sense to minimise (issue 14, "left open"
9, as two-input studies refuse margins and counts): the signed extremes of a quantity
that takes both signs over the cycle -- ``servo_torque_min_Nm`` minimised drives the
servo torque more negative, a larger magnitude -- are refused with an InputError naming
the field as written, the value and why, and the peaks (magnitudes) they stand for
remain the objectives."""

import tomllib
from pathlib import Path

import pytest

from hymac.errors import InputError
from hymac.studies.evaluate import DERIVED, NOT_OBJECTIVES, figure_names
from hymac.studies.optimise import options
from hymac.studies.study import parse_study

STUDIES = Path(__file__).resolve().parents[2] / "examples" / "studies"


def _study(name="rr-servo-vs-constant.toml", **optimise):
    data = tomllib.loads((STUDIES / name).read_text())
    data["optimise"].pop("objective", None)
    data["optimise"].pop("objectives", None)
    data["optimise"].update(optimise)
    return parse_study(data, STUDIES, optimiser=True)


@pytest.mark.parametrize("figure", sorted(NOT_OBJECTIVES))
def test_a_signed_extreme_is_no_objective(figure):
    assert figure in figure_names(_study(objective="servo_peak_power_W"))
    with pytest.raises(InputError) as e:
        options(_study(objective=figure))
    assert e.value.field == "optimise.objective" and e.value.value == figure
    assert NOT_OBJECTIVES[figure] in e.value.constraint and "minimised" in e.value.constraint
    peak = NOT_OBJECTIVES[figure].split("magnitude, ")[1].split(" ")[0]
    assert peak in figure_names(_study(objective="servo_peak_power_W")) and \
        peak not in NOT_OBJECTIVES
    with pytest.raises(InputError) as e:              # in a pair, named by its key
        options(_study(objectives=["servo_peak_power_W", figure]))
    assert e.value.field == "optimise.objectives" and e.value.value == figure


def test_the_peaks_and_costs_remain_objectives():
    s = _study(objective="servo_peak_power_W")
    allowed = [f for f in figure_names(s) if f not in NOT_OBJECTIVES]
    assert set(DERIVED) <= set(allowed)
    assert {"servo_torque_rms_Nm", "servo_energy_motoring_J", "constant_power_max_W"} <= set(allowed)
    for f in allowed:
        assert options(_study(objective=f))["objectives"] == [f]


def test_the_bundled_studies_still_read():
    # every bundled slider-crank optimisation keeps its objective
    for p in sorted(STUDIES.glob("*.toml")):
        data = tomllib.loads(p.read_text())
        if "optimise" in data and data.get("study", {}).get("kind", "analysis") not in ("two_input",):
            options(parse_study(data, STUDIES, optimiser=True))
