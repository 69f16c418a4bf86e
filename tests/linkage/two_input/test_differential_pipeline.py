"""The differential machine (the thesis rig: slider-crank behind its differential) runs
through the two-input pipeline -- analyse_two_input, the comparison, the closed-loop
simulation, ``hymac two-input`` and a two-input study -- and reproduces ``hymac analyse``
(issue 14, items 1 and 8).

The two routes compute the same crank motion from the same split samples (the
dead-centre-exact route of ``hymac analyse``) and the same torques by two formulas:
``hymac analyse`` the crank torque ``T3 = J alpha + 1/2 J' omega^2 - F x'`` through the
differential's member torques, the two-input analysis Lagrange's equations of the 2x2 mass
matrix ``M = J k k^T`` (``k = (1, 1)``, the inputs being the motors' shares of the crank
angle) reflected through the drives' reductions ``n = 1/k``.  Both are sums of a handful of
terms of size ``|T|``: they agree to a few ulps of the largest, the bound 64 eps max|T|
below (a few multiplications and one division per term, each off by <= 1 ulp)."""

import math
from pathlib import Path

import numpy as np
import pytest

import hymac
from hymac.analysis.analyse import analyse_motion
from hymac.analysis.two_input import analyse_two_input
from hymac.cli import main
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input import DifferentialLinkage, differential_machine
from hymac.linkage.two_input.machine import Drive, TwoInputMachine

EPS = np.finfo(float).eps
POINTS = 360
RIG_TOML = Path(hymac.__file__).parent / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def rig():
    return hymac.load_rig()


@pytest.fixture(scope="module")
def result(rig):
    return analyse_two_input(differential_machine(rig), None, POINTS)


def _close(mine, ref, scale=None):
    mine, ref = np.asarray(mine, float), np.asarray(ref, float)
    bound = 64 * EPS * (np.max(np.abs(ref)) if scale is None else scale)
    assert np.max(np.abs(mine - ref)) <= bound


def test_the_brief_s_construction_runs(rig):
    # the auditor's call: TypeError (output_origin) before; the protocol's measured_from now
    from hymac.drivetrain.arrangement import coupling
    c = coupling(rig.differential, rig.constant_speed_motor.inertia, rig.servo_motor.inertia,
                 "hybrid")
    m = TwoInputMachine("d", "differential", DifferentialLinkage.from_coupling(rig.linkage, c),
                        Drive(), Drive(), 0, 0, {"rr": rig.motions["rr"]})
    a = analyse_two_input(m, ["rr"]).motions["rr"]
    assert a.output_origin == 0.0 and np.all(np.isfinite(a.torques.tau2))


@pytest.mark.parametrize("name", ["rr", "rdr", "rrd"])
def test_the_inverse_analysis_reproduces_hymac_analyse(rig, result, name):
    # thesis 3.4 / 6.3: the hybrid arrangement's servo and constant-speed motor, R-R, R-D-R
    # and R-R-D of the thesis rig
    today = analyse_motion(rig, rig.motions[name], ["hybrid"], points=POINTS,
                           step_study=False).arrangements["hybrid"]
    a = result.motions[name]
    np.testing.assert_array_equal(a.t, analyse_motion(rig, rig.motions[name], ["hybrid"],
                                                      points=POINTS, step_study=False).t)
    for role in ("servo", "constant_speed_motor"):
        mine, ref = a.hybrid[role], getattr(today, role)
        for q in ("speed", "acceleration", "torque", "power"):
            _close(getattr(mine, q), getattr(ref, q),
                   scale=None if q != "acceleration" or role == "servo" else 1.0)
        # the angle differs by the servo's start only (the two-input angle is absolute)
        d = np.asarray(mine.angle) - np.asarray(ref.angle)
        assert np.ptp(d) <= 64 * EPS * np.max(np.abs(mine.angle))
    # the crank: the motors' shares sum to today's crank angle rate
    m = a.motion
    _close(m.w1 + m.w2, analyse_motion(rig, rig.motions[name], ["hybrid"], points=POINTS,
                                       step_study=False).omega)
    # the constant-speed motor runs at hymac analyse's speed, 2 pi / (period k1)
    assert a.flywheel["motor_speed_rad_s"] == pytest.approx(today.constant_speed, rel=4 * EPS)


def test_the_comparison_and_summary_of_the_differential(result):
    a = result.motions["rr"]
    c = a.comparison()
    # one servo of the hybrid against two: the hybrid's installed power is the smaller one
    assert c["hybrid"]["total"]["installed_peak_power_W"] < \
        c["two_servo"]["total"]["installed_peak_power_W"]
    s = result.summary()
    assert s["rig"]["kind"] == "differential"
    assert s["motions"]["rr"]["output_origin_m"] == 0.0


def test_a_rig_toml_is_the_differential_machine(tmp_path, rig, capsys):
    m = load_two_input(RIG_TOML)
    assert m.kind == "differential" and list(m.motions) == list(rig.motions)
    assert m.servo_drive.reduction == pytest.approx(1 / rig.differential.basic_ratio)
    # [two_input] arrangement: the reversed arrangement; a bad value names the field
    text = RIG_TOML.read_text()
    f = tmp_path / "rig.toml"
    f.write_text(text + '\n[two_input]\narrangement = "reversed"\n')
    assert load_two_input(f).servo_drive.reduction == pytest.approx(
        1 / ((1 - rig.differential.basic_ratio) * rig.differential.belt_ratio))
    f.write_text(text + '\n[two_input]\narrangement = "programmable"\n')
    with pytest.raises(InputError) as e:
        load_two_input(f)
    assert e.value.field == "two_input.arrangement"
    assert main(["two-input", str(RIG_TOML), "--motion", "rr", "--no-figures", "--frames", "0",
                 "--out", str(tmp_path / "o"), "-q"]) == 0
    out = capsys.readouterr().out
    assert "motion rr" in out and "verdict: hybrid" in out


def test_a_lossy_differential_is_refused(rig):
    from dataclasses import replace
    lossy = replace(rig, differential=replace(rig.differential, efficiency=0.95))
    with pytest.raises(InputError) as e:
        differential_machine(lossy)
    assert e.value.field == "differential.efficiency"


def test_the_two_input_simulation_runs_the_differential(rig, result):
    # ideal drives (torque sources, the feed-forward of the analysis and the PD law): the
    # Python loop on the differential's numpy terms (it has no compiled form)
    from hymac.simulation.two_input import simulate_two_input
    m = differential_machine(rig, motions=["rr"])
    a = result.motions["rr"]
    runs = [simulate_two_input(m, a, cycles=1, samples=180, steps=s) for s in (360, 720)]
    sim = runs[1]
    # the designed output at the simulated phase is the slider-crank's position law
    assert np.all(np.isfinite(sim.u)) and sim.terms == "exact"
    # the output follows the design: within 0.5 % of the stroke (0.066 mm of the 120 mm
    # stroke at the default gains); RK4's step halving moves it by far less (h^4)
    assert sim.tracking_error < 5e-3 * rig.linkage.stroke
    assert abs(runs[0].tracking_error - runs[1].tracking_error) < 1e-3 * sim.tracking_error
    # the constant-speed motor runs at the analysis' speed within its droop (5 %)
    assert np.mean(sim.motor_speed) == pytest.approx(a.flywheel["motor_speed_rad_s"], rel=0.05)


def test_a_two_input_study_on_the_differential_machine(tmp_path, rig):
    # a sweep of the differential's basic ratio: each row is the two-input analysis of that
    # design, and at the thesis' ratio the hybrid servo's peak power is hymac analyse's
    pytest.importorskip("pyarrow")
    from hymac.studies.evaluate import evaluate_designs
    from hymac.studies.study import design_matrix, parse_study
    rho = rig.differential.basic_ratio
    study = parse_study({
        "study": {"name": "diff", "config": str(RIG_TOML), "kind": "two_input",
                  "motion": "rr", "points": POINTS, "leverage_min": 0.0},
        "sampling": {"method": "grid"},
        "parameter": [{"field": "differential.basic_ratio", "values": [0.7, rho]}]})
    X = design_matrix(study)
    rows = evaluate_designs(study, [0, 1], X)
    assert list(rows["route"]) == ["two_input"] * 2
    assert all(rows["feasible"]) and list(rows["error"]) == ["", ""]
    # the slider-crank's transmission angle (rod against the slide's normal): least where
    # the crank is square to the slide, 90 deg - asin(r / l) of the in-line thesis rig
    sc = rig.linkage
    mu = 90.0 - math.degrees(math.asin(sc.crank_radius / sc.rod_length))
    assert rows["transmission_angle_min_deg"][1] == pytest.approx(mu, abs=0.05)
    assert rows["transmission_angle_min_deg"][1] >= mu - 1e-9
    today = analyse_motion(rig, rig.motions["rr"], ["hybrid"], points=POINTS,
                           step_study=False).arrangements["hybrid"].servo
    # the motion's peak (hymac analyse's exact extreme, tests/analysis/
    # test_two_input_differential_exact.py's bound) and the two-input analysis' RMS (the
    # motion's, by quadrature: hymac analyse's is the samples')
    peak = abs(today.range("power").peak.value)
    assert rows["servo_peak_power_W"][1] == pytest.approx(peak, rel=1e-9)
    mine = analyse_two_input(differential_machine(rig), ["rr"], POINTS).motions["rr"]
    assert rows["servo_torque_rms_Nm"][1] == pytest.approx(
        mine.hybrid["servo"].torque_rms, rel=64 * EPS)
    # another ratio is another design (the servo's share of the crank changes)
    assert abs(rows["servo_peak_power_W"][0] - peak) > 1e-3 * peak
