"""Design study: the optimiser never returns a design worse than the start, and its best
design satisfies the margins it was given."""

import math
from pathlib import Path

import numpy as np
import pytest

from hymac.errors import InputError
from hymac.analysis.two_input import analyse_motion_two_input, peak
from hymac.config_two_input import load_two_input
from hymac.studies.two_input_design import evaluate_design, optimise_design

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def machine():
    return load_two_input(EXAMPLES / "five-bar.toml")


def test_optimiser_improves_and_respects_margins(machine):
    bounds = {"crank2": (0.03, 0.08), "crank2_start": (0.0, 1.0)}
    r = optimise_design(machine, "lift", bounds, evaluations=15, points=60)
    assert r.evaluations <= 15
    assert r.objective <= r.start_objective
    for k, (lo, hi) in bounds.items():
        assert lo <= r.values[k] <= hi
    # re-analyse the best design independently: its peak servo power is the objective
    a = analyse_motion_two_input(r.machine, r.machine.motions["lift"], 60)
    assert peak(a.hybrid["servo"], "power") == pytest.approx(r.objective, rel=1e-12)
    j = r.machine.linkage.loop_jacobians(a.motion.q1, a.motion.q2)
    assert np.min(np.abs(j.direct)) >= math.sin(math.radians(30))
    u2 = np.abs(r.machine.linkage.output_derivatives(a.motion.q1, a.motion.q2).u2)
    assert np.min(u2) >= 0.1 * np.max(u2)


def test_infeasible_candidates_score_inf(machine):
    # a servo crank so long that the loop cannot close over the cycle
    assert evaluate_design(machine, "lift", {"crank2": 0.5}, points=60) == math.inf
    # the margins can exclude the example itself
    assert evaluate_design(machine, "lift", {}, transmission_min=math.radians(89),
                           points=60) == math.inf


@pytest.mark.parametrize("kw, field", [({"bounds": {"colour": (0, 1)}}, "bounds.colour"),
                                       ({"bounds": {"crank2": (0.1, 0.05)}}, "bounds.crank2"),
                                       ({"objective": "price"}, "objective"),
                                       ({"evaluations": 0}, "evaluations")])
def test_bad_input(machine, kw, field):
    args = {"bounds": {"crank2": (0.03, 0.08)}, **kw}
    with pytest.raises(InputError) as e:
        optimise_design(machine, "lift", **args)
    assert e.value.field == field
