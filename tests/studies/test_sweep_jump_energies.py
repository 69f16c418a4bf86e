"""A study row of a design whose crank speed jumps (the thesis rig's R-R-D) or that meets
a dwell singularity (its R-D-R) carries ``hymac analyse``'s servo energies (the jump's
impulse share, the graded quadrature at the singular knots) on every route; a smooth
design keeps the samples' energies, bit for bit."""

import numpy as np
import pytest

from hymac.analysis.analyse import analyse_motion
from hymac.analysis.batch import servo_requirements_batch
from hymac.config import parse_rig
from hymac.studies.evaluate import evaluate_designs
from hymac.studies.study import apply_design, design_matrix, parse_study

ENERGIES = ("servo_energy_motoring_J", "servo_energy_regenerating_J")


def _study(motion, params, **st):
    data = {"study": {"name": "t", "motion": motion, "chunk_size": 4, **st},
            "sampling": {"method": "grid"}, "parameter": list(params)}
    return parse_study(data)


def _analysed(study, x):
    """The servo energies `hymac analyse` prints for design ``x`` of ``study``."""
    rig = parse_rig(apply_design(study, x), source=study.config_source)
    m = analyse_motion(rig, rig.motions[study.motion], [study.arrangement],
                       points=study.points, step_study=False)
    f = m.arrangements[study.arrangement].servo.figures()
    return f.energy_motoring, f.energy_regenerating


def _sampled(study, x):
    """The servo energies of the batch kernel on the samples of design ``x`` (hybrid)."""
    rig = parse_rig(apply_design(study, x), source=study.config_source)
    m = analyse_motion(rig, rig.motions[study.motion], ["hybrid"], points=study.points,
                       step_study=False)
    d = rig.differential
    e = servo_requirements_batch(m.omega, m.alpha, m.crank_torque, m.period, m.revolutions,
                                 basic_ratio=d.basic_ratio, belt_ratio=d.belt_ratio,
                                 servo_inertia=rig.servo_motor.inertia)
    return tuple(float(e[k][0]) for k in ENERGIES)


DRIVE = [{"field": "differential.belt_ratio", "values": [0.45, 0.6]},
         {"field": "servo_motor.inertia", "values": [0.0008, 0.002]}]
KNOTS = [{"field": "motions.rrd.knots[3][3]", "values": [-16.0, -12.0]},
         {"field": "motions.rrd.knots[0][3]", "values": [8.0, 9.0]}]
SCALAR = [{"field": "slider_crank.rod_length", "values": [0.20, 0.24]}]


@pytest.mark.parametrize("params, route, arrangement", [
    (DRIVE, "drive", "hybrid"), (DRIVE, "drive", "reversed"), (KNOTS, "motion", "hybrid"),
    (KNOTS, "motion", "programmable"), (SCALAR, "scalar", "hybrid")])
def test_a_jump_designs_energies_are_hymac_analyses(params, route, arrangement):
    s = _study("rrd", params, arrangement=arrangement, points=180)
    X = design_matrix(s)
    out = evaluate_designs(s, np.arange(len(X)), X)
    assert set(out["route"]) == {route} and out["speed_step"].all()
    for i, x in enumerate(X):
        want = _analysed(s, x)
        # the same functions on the same samples: equal to round-off (here bit for bit)
        for k, w in zip(ENERGIES, want):
            assert out[k][i] == pytest.approx(w, rel=1e-12, abs=1e-15), (k, x)


def test_the_thesis_rrd_design_prints_hymac_analyses_energies():
    """The base design of the rig: 1.054 J motoring, 0.8802 J regenerating (hymac analyse
    examples/thesis-rig.toml --motion rrd), not the samples' energies without the
    impulse (which differ by more than the figures' error)."""
    s = _study("rrd", [{"field": "servo_motor.inertia", "values": [0.0012]}])
    x = design_matrix(s)
    out = evaluate_designs(s, [0], x)
    want = _analysed(s, x[0])
    assert (out[ENERGIES[0]][0], out[ENERGIES[1]][0]) == want
    assert round(want[0], 3) == 1.054 and round(want[1], 4) == 0.8802
    # `hymac analyse` analyses every arrangement: its mesh is also cut at their powers'
    # zero crossings, so it agrees to round-off (3e-16 J measured), not bit for bit
    rig = parse_rig(apply_design(s, x[0]), source=s.config_source)
    every = analyse_motion(rig, rig.motions["rrd"], points=s.points,
                           step_study=False).arrangements["hybrid"].servo.figures()
    assert out[ENERGIES[0]][0] == pytest.approx(every.energy_motoring, rel=1e-13)
    assert out[ENERGIES[1]][0] == pytest.approx(every.energy_regenerating, rel=1e-13)
    assert abs(_sampled(s, x[0])[0] - want[0]) > 1e-2


def test_designs_without_a_jump_keep_the_samples_energies():
    """R-R has no speed jump: the drive route's energies are the batch kernel's, bit for
    bit (the kernel on the base motion's samples)."""
    s = _study("rr", DRIVE, points=180)
    X = design_matrix(s)
    out = evaluate_designs(s, np.arange(len(X)), X)
    assert not out["speed_step"].any()
    rig = parse_rig(apply_design(s, X[0]), source=s.config_source)
    m = analyse_motion(rig, rig.motions["rr"], ["hybrid"], points=180, step_study=False)
    d = rig.differential
    ref = servo_requirements_batch(m.omega, m.alpha, m.crank_torque, m.period, m.revolutions,
                                   basic_ratio=d.basic_ratio, belt_ratio=X[:, 0],
                                   servo_inertia=X[:, 1])
    for k in ENERGIES:
        assert np.array_equal(out[k], ref[k]), k


RDR_KNOTS = [{"field": "motions.rdr.knots[1][0]", "values": [0.26, 0.275]},
             {"field": "motions.rdr.knots[2][0]", "values": [0.325, 0.34]}]


@pytest.mark.parametrize("params, route, arrangement", [
    (DRIVE, "drive", "hybrid"), (DRIVE, "drive", "reversed"), (RDR_KNOTS, "motion", "hybrid"),
    (RDR_KNOTS, "motion", "programmable"), (SCALAR, "scalar", "hybrid")])
def test_a_dwell_singular_designs_energies_are_hymac_analyses(params, route, arrangement):
    """R-D-R meets its top dead-centre dwell with jerk +-252.8 m/s^3 and no speed jump: the
    row's servo energies are those `hymac analyse` prints for the design (the same
    functions on the same samples of the study's arrangement: bit for bit)."""
    s = _study("rdr", params, arrangement=arrangement, points=180)
    X = design_matrix(s)
    out = evaluate_designs(s, np.arange(len(X)), X)
    assert set(out["route"]) == {route}
    assert out["singular"].all() and not out["speed_step"].any()
    for i, x in enumerate(X):
        assert tuple(out[k][i] for k in ENERGIES) == _analysed(s, x), x


def test_the_thesis_rdr_design_prints_hymac_analyses_energies():
    """The base R-D-R design: 0.5897 J motoring (hymac analyse examples/thesis-rig.toml
    --motion rdr), not the samples' 0.4298 J, which miss the energy near the two singular
    knots (the crank acceleration ~ 1/sqrt|t - t_k| there)."""
    s = _study("rdr", [{"field": "servo_motor.inertia", "values": [0.0012]}])
    x = design_matrix(s)
    out = evaluate_designs(s, [0], x)
    want = _analysed(s, x[0])
    assert (out[ENERGIES[0]][0], out[ENERGIES[1]][0]) == want
    assert round(want[0], 4) == 0.5897
    assert want[0] - _sampled(s, x[0])[0] > 0.1


def test_smooth_knot_designs_keep_the_samples_energies():
    """R-R on the motion route (neither a jump nor a dwell singularity): the row's energies
    are the batch kernel's on the design's own samples, bit for bit."""
    from hymac.analysis.batch import motion_requirements_batch
    s = _study("rr", [{"field": "motions.rr.knots[2][3]", "values": [-2.0, 0.0, 2.0]}],
               points=180)
    X = design_matrix(s)
    out = evaluate_designs(s, np.arange(len(X)), X)
    assert set(out["route"]) == {"motion"}
    assert not (out["singular"] | out["speed_step"]).any()
    rig = parse_rig(apply_design(s, X[0]), source=s.config_source)
    knots = np.repeat(np.asarray(s.base["motions"]["rr"]["knots"], float)[None], len(X), 0)
    knots[:, 2, 3] = X[:, 0]
    d = rig.differential
    n = len(X)
    ref = motion_requirements_batch(
        rig.linkage, knots, points=180, basic_ratio=np.full(n, d.basic_ratio),
        belt_ratio=np.full(n, d.belt_ratio), servo_inertia=np.full(n, rig.servo_motor.inertia),
        efficiency=np.full(n, d.efficiency), arrangement="hybrid",
        slider_load=rig.motions["rr"].load)
    for k in ENERGIES:
        assert np.array_equal(out[k], ref[k]), k
