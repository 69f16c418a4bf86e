"""The differential machine's two-input figures are the motion's and ``hymac analyse``'s
(issue 14 item 1, the audit of the differential rig: ``hymac two-input`` gave the hybrid
servo's sampled 3.363 N m and 34.79 W where ``hymac analyse`` gives the exact one-sided
limits at the 112 ms knot of R-R, 3.415 N m and 36.6 W).

Both routes evaluate the crank by the same functions at the same times
(:func:`hymac.linkage.inverse.crank_state` on the split samples, the branch of the
neighbouring sample) and the torques by two formulas that agree to a few ulps of ``|T|``
(``tests/linkage/two_input/test_differential_pipeline.py``): the candidates of the interior
extrema and their Newton iterates are the same, so the extremes agree to ~1e-15; the bound
below, 1e-9 relative, leaves room for a Newton step that settles one iteration apart
(``hymac.analysis.extremes``: it moves the value by < q'' (1e-9 T)^2)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import hymac
from hymac.analysis.analyse import analyse_motion
from hymac.analysis.two_input import analyse_two_input
from hymac.analysis.two_input_obtained import comparison_obtained, obtained_note
from hymac.cli import main
from hymac.linkage.two_input import differential_machine

REL = 1e-9
QUANTITIES = ("speed", "acceleration", "torque", "power")
POINTS = 360
RIG_TOML = Path(hymac.__file__).parent / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def rig():
    return hymac.load_rig()


@pytest.fixture(scope="module")
def runs(rig):
    return {arr: analyse_two_input(differential_machine(rig, arr), None, POINTS)
            for arr in ("hybrid", "reversed")}


@pytest.mark.parametrize("arrangement", ["hybrid", "reversed"])
@pytest.mark.parametrize("name", ["rr", "rdr", "rrd"])
def test_extremes_and_jumps_are_hymac_analyse_s(rig, runs, arrangement, name):
    # thesis ch. 2 motions R-R, R-D-R, R-R-D on the thesis rig, both arrangements with the
    # two motors on the crank: every extreme of the servo and of the constant-speed motor
    ref = analyse_motion(rig, rig.motions[name], [arrangement], points=POINTS,
                         step_study=False).arrangements[arrangement]
    a = runs[arrangement].motions[name]
    for role in ("servo", "constant_speed_motor"):
        mine, today = a.hybrid[role], getattr(ref, role)
        for q in QUANTITIES:
            m, t = mine.range(q), today.range(q)
            for side in ("min", "max"):
                em, et = getattr(m, side), getattr(t, side)
                assert em.obtained == et.obtained, (role, q, side)
                scale = max(abs(t.min.value), abs(t.max.value), 1e-12)
                assert abs(em.value - et.value) <= REL * scale, (role, q, side)
                if em.obtained == "exact":
                    assert em.time == pytest.approx(et.time, abs=1e-9 * a.period)
    # the servo's torque and power jumps at the knots: the same one-sided limits
    # (named "(hybrid)" in the two-input analysis, the drive, whatever the arrangement)
    def jumps(req):
        return {(j.quantity.split(" (")[0], round(j.time, 12)): (j.left, j.right)
                for j in req.jumps if j.quantity.startswith(("servo torque", "servo power"))}
    mj, tj = jumps(a.hybrid["servo"]), jumps(ref.servo)
    assert mj.keys() == tj.keys()
    for k in mj:
        np.testing.assert_allclose(mj[k], tj[k], rtol=REL)


def test_the_audit_s_figures_and_the_knot_warnings(runs):
    # R-R: the hybrid servo's peak torque and power are the right-hand limits at the 112 ms
    # knot (where the slider passes the top dead centre), as hymac analyse reports them
    a = runs["hybrid"].motions["rr"]
    c = a.comparison()["hybrid"]["servo"]
    assert c["peak_torque_Nm"] == pytest.approx(3.415019, abs=1e-6)
    assert c["peak_power_W"] == pytest.approx(36.6017, abs=1e-4)
    low = a.hybrid["servo"].range("torque").min
    assert (low.obtained, low.side, low.time) == ("exact", "right", pytest.approx(0.112))
    steps = [w for w in a.warnings if w.startswith("at t = 112 ms (a knot of the motion)")]
    assert len(steps) == 1 and "servo torque (hybrid) steps -2.38224 -> -3.41502 N m" in steps[0]
    assert all(v == {"hybrid": "exact", "two_servo": "exact"}
               for v in comparison_obtained(a).values())


def test_the_integrals_are_the_motion_s(rig, runs):
    # the quadrature of the motion does not depend on the sampling (to its bound), while
    # the samples' rectangle rule converges towards it
    a = runs["hybrid"].motions["rr"]
    fine = analyse_two_input(differential_machine(rig), ["rr"], 2000).motions["rr"]
    bound = a.flywheel["mean_power_bound_W"]
    assert 0 < bound < 1e-9
    assert abs(fine.flywheel["mean_power_W"] - a.flywheel["mean_power_W"]) <= 2 * bound + 1e-12
    assert fine.flywheel["energy_fluctuation_J"] == pytest.approx(
        a.flywheel["energy_fluctuation_J"], abs=2 * a.flywheel["energy_fluctuation_bound_J"] + 1e-12)
    for key in ("torque_rms", "energy_motoring", "energy_regenerating"):
        assert fine.hybrid["servo"].integrals[key] == pytest.approx(
            a.hybrid["servo"].integrals[key], rel=1e-10)
    exact = a.flywheel["mean_power_W"]
    coarse = float(np.mean(a.hybrid["constant_speed_motor"].power))
    assert abs(float(np.mean(fine.hybrid["constant_speed_motor"].power)) - exact) < \
        abs(coarse - exact)
    # energy closure: a lossless machine with no process load and periodic kinetic energy,
    # so the constant-speed motor's work and the servo's net energy sum to zero per cycle
    sv = a.hybrid["servo"].integrals
    net = exact * a.period + sv["energy_motoring"] - sv["energy_regenerating"]
    assert abs(net) <= 1e-12


@pytest.mark.parametrize("name", ["rdr", "rrd"])
def test_a_dwell_singularity_leaves_the_sampled_figures_marked(runs, name):
    # R-D-R and R-R-D rest on a dead centre with non-zero jerk (thesis ch. 2 laws): the
    # crank acceleration is unbounded there, so torque, power and acceleration keep the
    # samples' extremes, the RMS (integral of tau^2 diverges as log) the samples' rule; the
    # energies (of tau^-1/2) are the motion's, by the graded quadrature
    # (test_singular_integrals) -- and stdout, report and summary say so
    a = runs["hybrid"].motions[name]
    sv = a.hybrid["servo"]
    assert sv.range("speed").obtained == "exact"
    assert all(sv.range(q).obtained == "sampled" for q in ("acceleration", "torque", "power"))
    assert sv.integrals["torque_rms_obtained"] == "sampled"
    ob = comparison_obtained(a)
    assert ob["peak_speed_rad_s"]["hybrid"] == "exact"
    assert ob["peak_torque_Nm"] == {"hybrid": "sampled", "two_servo": "sampled"}
    assert ob["rms_torque_Nm"]["hybrid"] == "sampled"
    assert ob["energy_motoring_J"]["hybrid"] == "exact"
    note = obtained_note(a)
    assert note.startswith("figures sampled at 360 points a cycle") and "peak servo torque" in note
    assert "RMS servo torque" in note and "RMS and energies: Gauss-Kronrod" not in note
    assert "energies: Gauss-Kronrod quadrature graded toward the dwell" in note


def test_stdout_report_and_summary_agree(tmp_path, capsys):
    out = tmp_path / "o"
    rc = main(["two-input", str(RIG_TOML), "--motion", "rr,rdr",
               "--no-figures", "--frames", "0", "--out", str(out), "-q"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "peak servo torque [N m]              3.415" in text
    assert "figures: all the motion's" in text
    assert "figures sampled at 360 points a cycle (not the motion's): installed servo" in text
    s = json.loads((out / "summary.json").read_text())
    rr = s["motions"]["rr"]["arrangements"]["hybrid"]["servo"]
    rdr = s["motions"]["rdr"]["arrangements"]["hybrid"]["servo"]
    assert rr["torque_Nm"]["obtained"] == "exact" and rr["power_W"]["obtained"] == "exact"
    assert math.isclose(rr["torque_Nm"]["min"], -3.415019, abs_tol=1e-6)
    assert rr["obtained"]["integration"].startswith("Gauss-Kronrod")
    assert rdr["torque_Nm"]["obtained"] == "sampled"
    assert rdr["obtained"]["integration"].startswith("energies: Gauss-Kronrod")
    assert "RMS torque: the samples', the motion's diverges" in rdr["obtained"]["integration"]
    html = (out / "report.html").read_text()
    assert "<th>obtained</th>" in html or ">obtained<" in html
    assert "figures: all the motion" in html and "figures sampled at 360 points" in html
