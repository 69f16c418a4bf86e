"""The optimiser improves a known poor motion, keeps its required features and meets the
dwell-feasibility constraint."""

import numpy as np
import pytest

from hymac.analysis.feasibility import dwell_singularities
from hymac.config import parse_rig
from hymac.errors import InputError
from hymac.studies.optimise import dwell_measure, optimise
from hymac.studies.study import apply_design, parse_study

_TIE_PERIODIC = {"field": "motions.rr.knots[4][3]", "follows": "motions.rr.knots[0][3]"}
_TIES_CV = [{"field": "motions.rr.knots[3][2]", "follows": "motions.rr.knots[2][2]"},
            {"field": "motions.rr.knots[3][1]", "follows": "motions.rr.knots[2][2]",
             "scale": 0.05, "offset": 0.080}]


def _poor_rr(tmp_path):
    """The thesis rig with a poor R-R: a harsh top-dead-centre acceleration and a slow start."""
    from importlib import resources
    text = resources.files("hymac.data").joinpath("thesis-rig.toml").read_text()
    text = text.replace("[0.112, 0.120,  0.00, -35.00]", "[0.112, 0.120,  0.00, -62.00]")
    text = text.replace("[0.000, 0.000,  0.00,  34.20]", "[0.000, 0.000,  0.00,  14.00]")
    text = text.replace("[0.300, 0.000,  0.00,  34.20]", "[0.300, 0.000,  0.00,  14.00]")
    p = tmp_path / "poor.toml"
    p.write_text(text)
    return p


def test_optimiser_improves_a_poor_motion_and_keeps_its_features(tmp_path):
    cfg = _poor_rr(tmp_path)
    study = parse_study({
        "study": {"name": "poor", "config": str(cfg), "motion": "rr", "points": 90},
        "parameter": [{"field": "motions.rr.knots[1][3]", "low": -70.0, "high": -10.0},
                      {"field": "motions.rr.knots[0][3]", "low": 5.0, "high": 60.0},
                      {"field": "motions.rr.knots[2][2]", "low": -1.0, "high": -0.6}],
        "tie": [_TIE_PERIODIC] + _TIES_CV,
        "optimise": {"objective": "servo_peak_power_W", "maxiter": 5, "popsize": 5, "seed": 2}},
        optimiser=True)
    r = optimise(study)
    assert r.base["x"].tolist() == [-62.0, 14.0, -0.8]
    assert r.success and r.best["servo_peak_power_W"] < 0.8 * r.base["servo_peak_power_W"]
    lo = np.array([p.low for p in study.parameters])
    hi = np.array([p.high for p in study.parameters])
    assert np.all(r.best["x"] >= lo) and np.all(r.best["x"] <= hi)
    rig = parse_rig(apply_design(study, r.best["x"]))          # inside the stroke, valid
    k = np.asarray(apply_design(study, r.best["x"])["motions"]["rr"]["knots"], float)
    assert k[1, 1] == 0.12 and k[1, 2] == 0.0                   # the stroke is still reached
    assert k[2, 2] == k[3, 2] and k[3, 0] - k[2, 0] == pytest.approx(0.05)  # constant velocity
    assert k[3, 1] == pytest.approx(k[2, 1] + 0.05 * k[2, 2])
    assert k[4, 3] == k[0, 3]                                   # periodic closure
    prof = rig.motions["rr"].profile
    assert not [d for d in prof.discontinuities() if d.order <= 2]
    lo_x, hi_x = prof.position_range()
    assert lo_x >= -1e-12 and hi_x <= 0.12 + 1e-12


def test_dwell_constraint_gives_a_jerk_free_dwell():
    study = parse_study({
        "study": {"name": "rdr", "motion": "rdr", "points": 120},
        "parameter": [{"field": "motions.rdr.knots[0][3]", "low": 0.0, "high": 40.0}],
        "tie": [{"field": "motions.rdr.knots[3][3]", "follows": "motions.rdr.knots[0][3]"}],
        "optimise": {"maxiter": 4, "popsize": 5, "dwell": "constraint"}}, optimiser=True)
    r = optimise(study)
    assert r.base["dwell"] > 100                                # the thesis' R-D-R is singular
    assert r.success and r.best["dwell"] <= 1e-6
    rig = parse_rig(apply_design(study, r.best["x"]))
    assert dwell_singularities(rig.motions["rdr"].profile, rig.linkage.stroke) == []
    assert r.best["servo_peak_power_W"] < r.base["servo_peak_power_W"]


def test_two_objectives_give_a_non_dominated_front():
    study = parse_study({
        "study": {"name": "mo", "motion": "rr", "points": 120},
        "parameter": [{"field": "differential.basic_ratio", "low": 0.6, "high": 0.9}],
        "optimise": {"objectives": ["servo_peak_power_W", "servo_torque_rms_Nm"],
                     "method": "slsqp", "front_points": 3, "maxiter": 5}}, optimiser=True)
    r = optimise(study)
    f = np.array([[p["servo_peak_power_W"], p["servo_torque_rms_Nm"]] for p in r.front])
    assert len(f) >= 2
    for i in range(len(f)):      # nothing in the archive dominates a front point
        for rec in r.archive:
            if rec["feasible"]:
                a, b = rec["servo_peak_power_W"], rec["servo_torque_rms_Nm"]
                assert not (a <= f[i, 0] and b <= f[i, 1] and (a < f[i, 0] or b < f[i, 1]))
    assert f[0, 1] > f[-1, 1]                   # a trade-off: less power costs RMS torque


def test_dwell_measure_of_the_thesis_motions():
    from hymac.config import load_rig
    rig = load_rig()
    assert dwell_measure(rig.motions["rr"].profile, 0.12) == 0.0
    # R-D-R: jerk 252.8 m/s^3 at the top dwell (feasibility warning), x period^3 / stroke
    assert dwell_measure(rig.motions["rdr"].profile, 0.12) == pytest.approx(252.8 * 0.216 / 0.12, rel=1e-3)


@pytest.mark.parametrize("opt, field", [({"objective": "nope"}, "optimise.objective"),
                                        ({"method": "genetic"}, "optimise.method"),
                                        ({"colour": 1}, "optimise.colour"),
                                        # were int("abc") / a 67 GiB population / int(2.7)
                                        ({"maxiter": "abc"}, "optimise.maxiter"),
                                        ({"popsize": 10**9}, "optimise.popsize"),
                                        ({"seed": 2.7}, "optimise.seed"),
                                        ({"tol": float("nan")}, "optimise.tol"),
                                        ({"penalty": -1.0}, "optimise.penalty"),
                                        ({"polish": "yes"}, "optimise.polish")])
def test_bad_options_name_the_field(opt, field):
    study = parse_study({"study": {"motion": "rr"},
                         "parameter": [{"field": "differential.basic_ratio", "low": 0.6, "high": 0.9}],
                         "optimise": opt}, optimiser=True)
    with pytest.raises(InputError) as exc:
        optimise(study)
    assert exc.value.field == field


def test_closed_loop_objectives_slider_error_vs_servo_power():
    study = parse_study({
        "study": {"name": "cl", "motion": "rr", "kind": "simulation", "cycles": 2},
        "parameter": [{"field": "gains.rr.Kg2", "low": 20.0, "high": 200.0}],
        "optimise": {"objectives": ["slider_error_max_m", "servo_peak_power_W"],
                     "method": "slsqp", "maxiter": 3, "front_points": 2}}, optimiser=True)
    r = optimise(study)
    assert r.success and r.front
    # the slider-error optimum needs a stiffer loop than the thesis' Kg2 = 80 V/rad
    best_error = min(r.front, key=lambda p: p["slider_error_max_m"])
    assert best_error["slider_error_max_m"] < r.base["slider_error_max_m"]
    assert best_error["x"][0] > 80.0


def test_a_freed_field_cannot_trade_away_a_feature():
    # freeing only the speed at the end of the constant-velocity segment (no tie): every
    # other value breaks the segment, so the optimiser must keep the base value
    study = parse_study({
        "study": {"name": "cv", "motion": "rr", "points": 90},
        "parameter": [{"field": "motions.rr.knots[3][2]", "low": -1.0, "high": -0.6}],
        "optimise": {"method": "differential_evolution", "maxiter": 3, "popsize": 5}},
        optimiser=True)
    r = optimise(study)
    assert r.best["x"][0] == -0.8 and r.best["features"] == 0.0
    lost = [rec for rec in r.archive if rec["x"][0] != -0.8]
    assert lost and all(rec["features"] >= 1.0 for rec in lost)


def test_an_interrupted_optimisation_keeps_what_it_evaluated(tmp_path, monkeypatch):
    """Ctrl-C during the search: the best design evaluated so far is the result, written by
    ``hymac optimise`` like a finished one (exit status 130)."""
    import json
    from argparse import Namespace

    from hymac.studies import optimise as opt
    from hymac.studies.command import main_optimise

    real = opt.Problem.evaluate_many
    stopped = []

    def evaluate_then_stop(self, X):
        if len(self.archive) >= 3 and not stopped:      # the user's Ctrl-C, once
            stopped.append(True)
            raise KeyboardInterrupt
        return real(self, X)

    monkeypatch.setattr(opt.Problem, "evaluate_many", evaluate_then_stop)
    study_file = tmp_path / "study.toml"
    study_file.write_text(f'''[study]
name = "poor"
config = "{_poor_rr(tmp_path)}"
motion = "rr"
points = 90
[[parameter]]
field = "motions.rr.knots[1][3]"
low = -70.0
high = -10.0
[optimise]
objective = "servo_peak_power_W"
method = "slsqp"
''')
    out = tmp_path / "out"
    assert main_optimise(Namespace(study=str(study_file), out=str(out), no_figures=True)) == 130
    summary = json.loads(next(out.glob("*.json")).read_text())
    assert summary["interrupted"] is True and summary["success"] is False
    assert summary["evaluations"] == 3 and "interrupted after 3" in summary["message"]
