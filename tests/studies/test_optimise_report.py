"""The optimise report's verdict follows both statuses: hymac's check of the design it
reports (``success``) and the optimiser's own (``converged``) — never "feasible optimum"
under an optimiser that says its solution does not satisfy the constraints."""

from types import SimpleNamespace

import pytest

from hymac.studies.optimise_report import optimisation_verdict

MAXCV = "differential_evolution: The solution does not satisfy the constraints, MAXCV = 0.88"


def _result(success, converged, interrupted=False, message=MAXCV, archive=()):
    # the interface of OptimisationResult the verdict reads (its bound notes: no base
    # outside the bounds, no optimum at a bound)
    return SimpleNamespace(success=success, converged=converged, interrupted=interrupted,
                           message=message, archive=list(archive), objectives=["f"],
                           base={"f": 2.0}, best={"f": 1.0}, outside=(), at_bounds=lambda: ())


@pytest.mark.parametrize("success, converged, interrupted, status, words", [
    (True, True, False, "pass", "Feasible optimum"),
    (True, False, False, "warn", "did not report convergence"),
    (False, False, False, "fail", "No feasible optimum"),
    (False, True, False, "fail", "No feasible optimum"),
    (True, False, True, "warn", "Interrupted"),
    (False, False, True, "fail", "does not meet the constraints"),
])
def test_the_verdict_follows_both_statuses(success, converged, interrupted, status, words):
    v = optimisation_verdict(_result(success, converged, interrupted))
    assert v.status == status and words in v.headline
    assert any("MAXCV = 0.88" in d for d in v.details)      # the optimiser's words are shown
    if not (success and converged):
        assert "Feasible optimum" not in v.headline and "success" not in v.headline.lower()


def test_designs_that_could_not_be_evaluated_are_named_in_the_verdict():
    bad = {"error": "crank2 = 0.5: the five-bar does not assemble"}
    v = optimisation_verdict(_result(False, False, archive=[bad, bad]))
    assert v.status == "fail" and "No design could be evaluated (2 tried)" in v.headline
    assert "does not assemble" in v.headline
    v = optimisation_verdict(_result(False, False, archive=[bad, {"error": ""}]))
    assert "No feasible optimum" in v.headline
    assert any("1 of 2 designs could not be evaluated" in d and "assemble" in d
               for d in v.details)
