"""Batch evaluation of many designs agrees with the one-design analysis."""

import numpy as np
import pytest

from hymac.analysis.analyse import analyse_motion
from hymac.analysis.batch import FIGURES, motion_requirements_batch, servo_requirements_batch
from hymac.config import load_rig
from hymac.rig import MotionSpec, ProcessLoad
from hymac.errors import InputError
from hymac.motion import MotionProfile
from hymac.motion.presets import thesis_knots


@pytest.fixture(scope="module")
def rig():
    return load_rig()


#: a press load on the rise, over the upper half of the stroke (thesis 9.3)
PRESS = ProcessLoad(position=(0.06, 0.09, 0.118), force=(0.0, 400.0, 150.0), stroke="rise")


def _scalar(rig, knots, rho, g, js, eta=1.0, load=None, arrangement="hybrid"):
    from dataclasses import replace
    from hymac.drivetrain import Differential
    spec = MotionSpec("x", MotionProfile.from_knots(knots), load=load)
    r = replace(rig, differential=Differential(rho, g, rig.differential.annulus_inertia,
                                               efficiency=eta),
                servo_motor=replace(rig.servo_motor, inertia=js))
    m = analyse_motion(r, spec, arrangements=[arrangement], step_study=False)
    h = m.arrangements[arrangement]
    # the batch routes state that their figures are sampled: compare with the samples
    sampled = lambda req: replace(req, extremes={}, integrals={}).metrics()
    if h.constant_speed_motor is None:
        s = sampled(h.servo)
        return m, {"servo_torque_min_Nm": s["torque_Nm"]["min"], "servo_torque_max_Nm": s["torque_Nm"]["max"],
                   "servo_torque_rms_Nm": s["torque_Nm"]["rms"],
                   "servo_power_min_W": s["power_W"]["min"], "servo_power_max_W": s["power_W"]["max"],
                   "servo_energy_motoring_J": s["energy_J"]["motoring"],
                   "servo_energy_regenerating_J": s["energy_J"]["regenerating"]}
    s, c = sampled(h.servo), sampled(h.constant_speed_motor)
    return m, {"servo_torque_min_Nm": s["torque_Nm"]["min"], "servo_torque_max_Nm": s["torque_Nm"]["max"],
               "servo_torque_rms_Nm": s["torque_Nm"]["rms"], "servo_speed_min_rad_s": s["speed_rad_s"]["min"],
               "servo_speed_max_rad_s": s["speed_rad_s"]["max"], "servo_power_min_W": s["power_W"]["min"],
               "servo_power_max_W": s["power_W"]["max"],
               "servo_energy_motoring_J": s["energy_J"]["motoring"],
               "servo_energy_regenerating_J": s["energy_J"]["regenerating"],
               "constant_torque_min_Nm": c["torque_Nm"]["min"], "constant_torque_max_Nm": c["torque_Nm"]["max"],
               "constant_torque_rms_Nm": c["torque_Nm"]["rms"], "constant_speed_rad_s": h.constant_speed}


@pytest.mark.parametrize("engine", ["numba", "numpy"])
def test_drive_train_batch_equals_the_scalar_analysis(rig, engine):
    rng = np.random.default_rng(3)
    rho, g, js = rng.uniform(0.6, 0.85, 5), rng.uniform(0.4, 0.7, 5), rng.uniform(5e-4, 3e-3, 5)
    m = analyse_motion(rig, rig.motions["rr"], arrangements=["hybrid"])
    batch = servo_requirements_batch(m.omega, m.alpha, m.crank_torque, m.period, m.revolutions,
                                     basic_ratio=rho, belt_ratio=g, servo_inertia=js, engine=engine)
    for b in range(5):
        _, ref = _scalar(rig, thesis_knots("rr"), rho[b], g[b], js[b])
        for name, value in ref.items():
            assert batch[name][b] == pytest.approx(value, rel=1e-10, abs=1e-12), name


@pytest.mark.parametrize("engine", ["numba", "numpy"])
@pytest.mark.parametrize("arrangement", ["hybrid", "programmable", "reversed"])
def test_drive_train_batch_with_losses_and_a_press_load(rig, engine, arrangement):
    """A lossy differential (eta = 0.9, 0.95) and a process load, as the scalar analysis has
    them; programmable = the hybrid kernel with w_1 = 0 (casing still); reversed = servo on
    the casing, with the annulus on its shaft."""
    rng = np.random.default_rng(5)
    rho, g, js = rng.uniform(0.6, 0.85, 4), rng.uniform(0.4, 0.7, 4), rng.uniform(5e-4, 3e-3, 4)
    eta = np.array([0.9, 0.95, 0.9, 1.0])
    spec = MotionSpec("rr", MotionProfile.from_knots(thesis_knots("rr")), load=PRESS)
    m = analyse_motion(rig, spec, arrangements=["hybrid"], step_study=False)
    w1 = np.zeros(4) if arrangement == "programmable" else None
    orient = "reversed" if arrangement == "reversed" else "hybrid"
    js_shaft = js + rig.differential.annulus_inertia * g * g if orient == "reversed" else js
    kw = dict(basic_ratio=rho, belt_ratio=g, servo_inertia=js_shaft, constant_speed=w1,
              arrangement=orient, engine=engine)
    batch = servo_requirements_batch(m.omega, m.alpha, m.crank_torque, m.period, m.revolutions,
                                     efficiency=eta, **kw)
    lossless = servo_requirements_batch(m.omega, m.alpha, m.crank_torque, m.period,
                                        m.revolutions, **kw)
    # the losses change the sleeve torque: the servo's in hybrid, the constant-speed motor's
    # in reversed (where the servo's torque is mostly the inertia of the annulus it turns)
    key = "constant_torque_rms_Nm" if orient == "reversed" else "servo_torque_rms_Nm"
    changed = np.abs(batch[key] / lossless[key] - 1) > 1e-3
    assert changed.tolist() == [True, True, True, False]          # eta = 1 in the last design
    for b in range(4):
        _, ref = _scalar(rig, thesis_knots("rr"), rho[b], g[b], js[b], eta[b], PRESS, arrangement)
        for name, value in ref.items():
            assert batch[name][b] == pytest.approx(value, rel=1e-10, abs=1e-12), name


@pytest.mark.parametrize("motion", ["rr", "rdr"])
def test_motion_batch_with_losses_and_a_press_load(rig, motion):
    rng = np.random.default_rng(11)
    knots = np.repeat(np.asarray(thesis_knots(motion), float)[None], 4, axis=0)
    knots[:, 1, 3] *= rng.uniform(0.9, 1.1, 4)
    rho, eta = rng.uniform(0.6, 0.85, 4), np.array([0.9, 0.93, 0.97, 1.0])
    load = PRESS if motion == "rr" else ProcessLoad((0.0, 0.05, 0.12), (80.0, 300.0, 0.0), "both")
    kw = dict(basic_ratio=rho, belt_ratio=0.5333, servo_inertia=0.0012, efficiency=eta,
              slider_load=load)
    fast = motion_requirements_batch(rig.linkage, knots, engine="numba", **kw)
    ref = motion_requirements_batch(rig.linkage, knots, engine="numpy", **kw)
    assert fast["feasible"].all() and not fast["needs_scalar"].any()
    for name in FIGURES:
        assert fast[name] == pytest.approx(ref[name], rel=1e-9, abs=1e-12), name
    for b in range(4):
        _, scalar = _scalar(rig, knots[b], rho[b], 0.5333, 0.0012, eta[b], load)
        for name, value in scalar.items():
            assert fast[name][b] == pytest.approx(value, rel=1e-6, abs=1e-9), name


@pytest.mark.parametrize("motion", ["rr", "rdr", "rrd"])
def test_motion_batch_engines_agree_with_the_scalar_analysis(rig, motion):
    rng = np.random.default_rng(7)
    k0 = np.asarray(thesis_knots(motion), float)
    knots = np.repeat(k0[None], 6, axis=0)
    if motion == "rr":     # move the knot times and boundary values
        knots[:, 1, 0] += rng.uniform(-0.01, 0.01, 6)
        knots[:, 2, 0] += rng.uniform(-0.01, 0.01, 6)
        knots[:, 3, 0] = knots[:, 2, 0] + 0.05
        knots[:, 1, 3] *= rng.uniform(0.8, 1.2, 6)
        knots[:, 2, 2] *= rng.uniform(0.9, 1.1, 6)
        knots[:, 3, 2] = knots[:, 2, 2]
    rho = rng.uniform(0.6, 0.85, 6)
    kw = dict(basic_ratio=rho, belt_ratio=0.5333, servo_inertia=0.0012)
    fast = motion_requirements_batch(rig.linkage, knots, engine="numba", **kw)
    ref = motion_requirements_batch(rig.linkage, knots, engine="numpy", **kw)
    assert fast["feasible"].all() and not fast["needs_scalar"].any()
    assert (fast["singular"] == ref["singular"]).all()
    assert fast["singular"].all() == (motion != "rr")
    for name in FIGURES:
        assert fast[name] == pytest.approx(ref[name], rel=1e-9, abs=1e-12), name
    for b in range(6):
        _, scalar = _scalar(rig, knots[b], rho[b], 0.5333, 0.0012)
        for name, value in scalar.items():
            # equal to round-off, but for the sample nearest a dead centre, where the
            # rounding of x (1e-16 m) over a gap of ~1e-10 m sets the last digits
            assert fast[name][b] == pytest.approx(value, rel=1e-6, abs=1e-9), name


def test_motion_batch_flags_motions_outside_the_stroke(rig):
    knots = np.asarray(thesis_knots("rr"), float)[None].repeat(2, axis=0)
    knots[1, 2, 1] = 0.125         # an intermediate knot beyond the 0.12 m stroke
    for engine in ("numba", "numpy"):
        out = motion_requirements_batch(rig.linkage, knots, basic_ratio=0.74, belt_ratio=0.53,
                                        servo_inertia=0.0012, engine=engine)
        assert out["feasible"].tolist() == [True, False]
        assert np.isnan(out["servo_power_max_W"][1]) and np.isfinite(out["servo_power_max_W"][0])


def test_batch_bad_input(rig):
    m = analyse_motion(rig, rig.motions["rr"], arrangements=["hybrid"])
    args = (m.omega, m.alpha, m.crank_torque, m.period, m.revolutions)
    with pytest.raises(InputError, match="basic_ratio"):
        servo_requirements_batch(*args, basic_ratio=[0.5, 1.0], belt_ratio=0.5, servo_inertia=1e-3)
    with pytest.raises(InputError, match="servo_inertia"):
        servo_requirements_batch(*args, basic_ratio=0.7, belt_ratio=0.5, servo_inertia=-1.0)
    with pytest.raises(InputError, match=r"efficiency = 1\.2: must lie in \(0, 1\]"):
        servo_requirements_batch(*args, basic_ratio=0.7, belt_ratio=0.5, servo_inertia=1e-3,
                                 efficiency=[0.9, 1.2])
    with pytest.raises(InputError, match="engine"):
        servo_requirements_batch(*args, basic_ratio=0.7, belt_ratio=0.5, servo_inertia=1e-3,
                                 engine="gpu")
    with pytest.raises(InputError, match="knots"):
        motion_requirements_batch(rig.linkage, np.zeros((2, 3)), basic_ratio=0.7,
                                  belt_ratio=0.5, servo_inertia=1e-3)
