"""``hymac optimise`` when no design is feasible (audit of issue 14): no "optimum" is
printed, the verdict says how many designs were evaluated, which constraints bind and by
how many, and the closest design's violation; a path study that crosses the servo's type-I
singularity is told to set ``leverage_min = 0`` (the bundled path study does)."""

import json
from argparse import Namespace
from pathlib import Path
from types import SimpleNamespace

import pytest

from hymac.studies.optimise_report import optimisation_verdict
from hymac.studies.study import load_study
from hymac.studies.two_input_design import design_row

pytest.importorskip("pyarrow")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
STUDY = EXAMPLES / "studies" / "five-bar-path-design.toml"


def _path_study(tmp_path, **change) -> Path:
    text = STUDY.read_text().replace('"../five-bar-path.toml"',
                                     repr(str(EXAMPLES / "five-bar-path.toml")).replace("'", '"'))
    for old, new in change.items():
        assert old in text
        text = text.replace(old, new)
    f = tmp_path / "study.toml"
    f.write_text(text)
    return f


def test_a_path_study_under_the_default_leverage_says_no_feasible_design(tmp_path, capsys):
    from hymac.studies.command import main_optimise
    f = _path_study(tmp_path, **{"leverage_min = 0 ": "leverage_min = 0.1 ",
                                 "popsize = 5": "popsize = 2", "maxiter = 2": "maxiter = 1"})
    out = tmp_path / "out"
    assert main_optimise(Namespace(study=str(f), out=str(out), no_figures=True, quiet=True)) == 3
    text = capsys.readouterr().out
    assert "optimum" not in text.lower()
    summary = json.loads((out / "summary.json").read_text())
    inf = summary["infeasibility"]
    n = inf["evaluated"]
    assert n >= 1 and n + inf["not_evaluated"] == summary["evaluations"]
    assert f"No feasible design among {n} evaluated" in text
    assert [b["constraint"] for b in inf["binding"]] == ["leverage_min"]
    assert inf["binding"][0]["missed_by"] == n
    assert f"leverage_min missed by {n} of {n}" in text
    # the closest design's violation: its leverage against the required 0.1, the largest
    # of the designs evaluated, and the base design's error text is not the headline
    miss = inf["closest"]["misses"]["leverage_min"]
    assert miss["required"] == 0.1 and miss["value"] < 0.01
    assert "closest design" in text and "against 0.1" in text
    assert "No design could be evaluated" not in text
    assert "leverage_min = 0" in inf["hint"] and "type-I" in inf["hint"]
    assert "improvement" not in summary and summary["success"] is False
    report = (out / "report.html").read_text()
    assert "No feasible design among" in report and "closest (infeasible)" in report


def test_the_bundled_path_study_allows_the_passage(tmp_path):
    # leverage_min = 0 there: the base design (whose servo crosses its type I twice a
    # cycle, leverage ratio 0.00054) is feasible
    s = load_study(STUDY, optimiser=True)
    assert s.margins["leverage_min"] == 0.0
    from hymac.config_two_input import load_two_input
    m = load_two_input(EXAMPLES / "five-bar-path.toml")
    row = design_row(m, "loop", {}, s.margins["transmission_min"], 0.0, 90)
    assert row["feasible"] and row["servo_leverage_ratio"] < 1e-3
    assert not design_row(m, "loop", {}, s.margins["transmission_min"], 0.1, 90)["feasible"]


def test_the_verdict_of_designs_evaluated_and_infeasible():
    inf = {"evaluated": 8, "not_evaluated": 10, "not_evaluated_example": "does not assemble",
           "binding": [{"constraint": "leverage_min", "requires": "ratio >= 0.1",
                        "missed_by": 8},
                       {"constraint": "transmission_min", "requires": "angle >= 30",
                        "missed_by": 3}],
           "closest": {"parameters": {"a": 1.0}, "violation": 0.97,
                       "misses": {"leverage_min": {"value": 0.0024, "required": 0.1}}},
           "hint": "set leverage_min = 0"}
    bad = {"error": "servo leverage ... = 0.0005413 is below the required 0.1"}
    v = optimisation_verdict(SimpleNamespace(success=False, converged=False, interrupted=False,
                                             message="maxiter", archive=[bad] * 18,
                                             infeasibility=inf))
    assert v.status == "fail"
    assert v.headline == ("No feasible design among 8 evaluated (10 more could not be "
                          "analysed): leverage_min missed by 8 of 8; transmission_min missed "
                          "by 3 of 8.")
    assert any("closest design (a = 1)" in d and "leverage_min 0.0024 against 0.1" in d
               for d in v.details)
    assert any("10 designs could not be analysed" in d for d in v.details)
    assert "set leverage_min = 0" in v.details
