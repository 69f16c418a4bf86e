"""A two-input motion whose designed output jumps (audit 12): the jump is diagnosed as
``hymac analyse`` diagnoses it on the slider-crank (:func:`hymac.analysis.feasibility.
jump_findings`: a warning naming the knot, the time and both values -- "the motion is not
realisable"), not as a branch change of the servo's solution; a two-input study refuses
the design (as a slider-crank study flags it ``discontinuous``); a velocity jump is still
accepted with its warning; and the inverse's branch-change warning still fires where no
designed jump explains it."""

import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import hymac
from hymac.analysis.two_input import _jump_findings
from hymac.config_two_input import load_two_input
from hymac.studies.two_input_design import design_row

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
FIVE_BAR = (EXAMPLES / "five-bar.toml").read_text()
#: audit repro 1: the dwell 10 mm below the end of the rise (jumps at knots 1 and 2)
DWELL_BELOW = FIVE_BAR.replace('t1 = "280 ms", x = "60 mm"', 't1 = "280 ms", x = "50 mm"')
#: audit repro 2: the return ends at 10 mm, the cycle starts at 0 (a jump at the wrap)
OPEN_CYCLE = FIVE_BAR.replace('x0 = "60 mm", x1 = "0 mm"}', 'x0 = "60 mm", x1 = "10 mm"}')
BRANCH = "the solution changed branch"


def _write(tmp_path, text, name="rig.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _knot_lift(tmp_path, last):
    """The five-bar with its lift as a knot table ending at ``last`` (the wrap's row)."""
    i, j = FIVE_BAR.index("segments = ["), FIVE_BAR.index("]\n", FIVE_BAR.index("modified_sine"))
    knots = ("knots = [[0.0, 0.0, 0.0, 0.0], [0.2, 0.06, 0.0, 0.0], [0.28, 0.06, 0.0, 0.0], "
             f"[0.4, 0.02, -0.4, 0.0], {last}]\n")
    return load_two_input(_write(tmp_path, FIVE_BAR[:i] + knots + FIVE_BAR[j + 2:]))


def _position_jumps(warnings):
    return [w for w in warnings if "output position jumps" in w]


def test_the_repros_are_diagnosed_through_the_api(tmp_path):
    a = hymac.analyse_machine(hymac.load_machine(_write(tmp_path, DWELL_BELOW)), "lift")
    w = a.motions["lift"].warnings
    assert _position_jumps(w) == [
        "the designed output position jumps at t = 200 ms (knot 1): 0.06 -> 0.05 m \u2014 the "
        "motion is not realisable (infinite velocity)",
        "the designed output position jumps at t = 280 ms (knot 2): 0.05 -> 0.06 m \u2014 the "
        "motion is not realisable (infinite velocity)"]
    assert not [x for x in w if BRANCH in x]
    b = hymac.analyse_machine(hymac.load_machine(_write(tmp_path, OPEN_CYCLE)), "lift")
    w = b.motions["lift"].warnings
    assert _position_jumps(w) == [
        "the designed output position jumps at t = 0 ms (knot 0): 0.01 -> 0 m \u2014 the motion "
        "is not realisable (infinite velocity)"]
    assert not [x for x in w if BRANCH in x]


def test_the_repros_are_diagnosed_by_the_cli(tmp_path):
    for text, knots in ((DWELL_BELOW, ("knot 1", "knot 2")), (OPEN_CYCLE, ("knot 0",))):
        cfg = _write(tmp_path, text)
        r = subprocess.run([sys.executable, "-m", "hymac", "two-input", str(cfg),
                            "--no-figures", "-q", "--out", str(tmp_path / "out")],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        lines = [x for x in r.stdout.splitlines() if "output position jumps" in x]
        assert [k for k in knots if any(k in x for x in lines)] == list(knots), r.stdout
        assert all("the motion is not realisable" in x for x in lines)
        assert BRANCH not in r.stdout


def test_the_press_and_the_differential_are_diagnosed_alike(tmp_path):
    press = (EXAMPLES / "seven-link-press.toml").read_text()
    press = press.replace('x = "100 mm"},', 'x = "90 mm"},', 1)
    a = hymac.analyse_machine(hymac.load_machine(_write(tmp_path, press)), "dwell_press")
    assert len(_position_jumps(a.motions["dwell_press"].warnings)) == 2
    rig = (EXAMPLES / "thesis-rig.toml").read_text()
    rig = rig.replace("[0.300, 0.000,  0.00,  34.20],", "[0.300, 0.002,  0.00,  34.20],")
    b = hymac.analyse_machine(hymac.load_machine(_write(tmp_path, rig)), "rr")
    assert _position_jumps(b.motions["rr"].warnings) == [
        "the designed output position jumps at t = 0 ms (knot 0): 0.002 -> 0 m \u2014 the motion "
        "is not realisable (infinite velocity)"]


def test_a_two_input_study_refuses_the_jump_with_the_diagnosis(tmp_path):
    row = design_row(load_two_input(_write(tmp_path, DWELL_BELOW)), "lift", {})
    assert not row["feasible"]
    assert row["error"].startswith("the designed output position jumps at t = 200 ms (knot 1)")


def test_a_continuous_motion_is_unaffected(tmp_path):
    m = load_two_input(EXAMPLES / "five-bar.toml")
    w = hymac.analyse_machine(m, "lift").motions["lift"].warnings
    assert not [x for x in w if "designed output" in x or BRANCH in x]
    assert design_row(m, "lift", {})["feasible"]


def test_a_velocity_jump_is_still_accepted(tmp_path):
    # a knot table whose wrap steps the output's velocity (-0.1 -> 0 m/s at x = 0)
    a = hymac.analyse_machine(_knot_lift(tmp_path, "[0.5, 0.0, -0.1, 0.0]"),
                              "lift").motions["lift"]
    assert [x for x in a.warnings if "designed output" in x] == [
        "the designed output velocity jumps at t = 0 ms (knot 0): -0.1 -> 0 m/s \u2014 the "
        "motion is not realisable (infinite acceleration)"]
    assert not _position_jumps(a.warnings)
    assert np.isfinite(a.hybrid["servo"].torque_rms) and a.verdict()


def test_the_branch_warning_fires_where_no_designed_jump_explains_it(tmp_path):
    m = load_two_input(EXAMPLES / "five-bar.toml")
    spec = m.motions["lift"]
    link = m.linkage.measured_from(m.crank1_start, m.crank2_start, 0.0)
    # the inverse's own warning: the continuous lift on a time warp tau(t) that runs 10 ms
    # of it within 0.1 ms between two of 361 samples (at t = 100 and 101.4 ms) -- the servo
    # angle steps there by more than four times its speeds carry it
    T = spec.profile.period
    t = np.linspace(0.0, T, 361)
    d, tc, width = 0.01, 0.5 * (t[72] + t[73]), 1e-4
    th = np.tanh((t - tc) / width)
    tau = t + d * (th + 1.0) / 2.0 - d * t / T
    dtau = 1.0 + d / (2.0 * width) * (1.0 - th * th) - d / T
    ddtau = -d / width ** 2 * th * (1.0 - th * th)
    s = spec.profile.evaluate(tau)
    w1 = 2.0 * math.pi / T
    mo = link.inverse(t, s.x, s.v * dtau, s.a * dtau ** 2 + s.v * ddtau,
                      m.crank1_start + w1 * t, np.full_like(t, w1), np.zeros_like(t),
                      m.crank2_start)
    said = [x for x in mo.warnings if BRANCH in x]
    assert len(said) == 1 and "at t = 100 ms" in said[0]
    # the analysis keeps it for a continuous motion, and away from a designed jump
    found, kept = _jump_findings(link, spec, mo, T / 360)
    assert found == [] and kept is mo
    jumpy = load_two_input(_write(tmp_path, DWELL_BELOW)).motions["lift"]
    found, kept = _jump_findings(link, jumpy, mo, T / 360)       # jumps at 200, 280 ms
    assert len(found) == 2 and kept is mo
    at_jump = replace(mo, warnings=[f"the servo angle jumps by 0.274 rad at t = 198.6 ms: {BRANCH}"])
    assert _jump_findings(link, jumpy, at_jump, 0.5 / 360)[1].warnings == []



def test_a_study_accepts_an_acceleration_step_and_refuses_a_velocity_jump(tmp_path):
    # the knot-table lift with its wrap stepping the acceleration 2 -> 0 m/s^2 (the servo
    # torque steps, as the slider-crank's crank torque does: accepted) or the velocity
    # (not realisable, as a slider-crank study's ``discontinuous``: refused)
    def row(last):
        return design_row(_knot_lift(tmp_path, last), "lift", {})

    w = hymac.analyse_machine(_knot_lift(tmp_path, "[0.5, 0.0, 0.0, 2.0]"), "lift").motions["lift"].warnings
    assert [x for x in w if "designed output" in x] == [
        "the designed output acceleration jumps at t = 0 ms (knot 0): 2 -> 0 m/s^2 \u2014 the "
        "servo torque steps there"]
    steps = row("[0.5, 0.0, 0.0, 2.0]")
    assert steps["feasible"], steps["error"]
    jump = row("[0.5, 0.0, -0.1, 0.0]")
    assert not jump["feasible"]
    assert jump["error"].startswith("the designed output velocity jumps at t = 0 ms (knot 0)")
