"""The compiled result figures (:func:`hymac.simulation.two_input_kernel.sample_figures`):
one call gives the torques, the output, the designed output and the servo command of a
run's samples, the same numbers as the separate route it replaces (``loop_torques``, the
compiled ``outputs`` and scipy's ``CubicSpline`` calls) bit for bit: the same operations in
the same order (scipy's ``PPoly`` evaluation, Python's ``%`` for the period)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.linkage.two_input.compiled import outputs
from hymac.simulation.two_input import (SimulationResult, _build, _fields_of, _result,
                                        _run_compiled, loop_setup, simulate_two_input)
from hymac.simulation.two_input_kernel import loop_torques, sample_figures

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def press():
    mach = load_two_input(EXAMPLES / "seven-link-press.toml")
    a = analyse_two_input(mach, ["dwell_press"], points=72).motions["dwell_press"]
    return mach, a


def test_one_call_equals_the_separate_route(press):
    mach, a = press
    st = loop_setup(mach, a, cycles=2, samples=72, steps=720)
    out = _run_compiled(st)
    # phases over several turns and both sides of the knots: the states of the run shifted
    # by whole turns and by small offsets
    rows = [out]
    for shift in (-2 * np.pi, 2 * np.pi, 4 * np.pi, 1e-9, -1e-9):
        z = out.copy()
        z[:, 0] += shift
        rows.append(z)
    states = np.ascontiguousarray(np.vstack(rows))
    prm, _, breaks, cc, fc = st.compiled[:5]
    t1, t2, u, ud, q2c, (w_lo, w_hi, track) = sample_figures(
        states, st.control, breaks, cc, fc, st.designed_coef, prm)
    r1, r2 = loop_torques(states, st.control, breaks, cc, fc)
    q1, q2 = np.ascontiguousarray(states[:, 0]), np.ascontiguousarray(states[:, 1])
    np.testing.assert_array_equal(t1, r1)
    np.testing.assert_array_equal(t2, r2)
    np.testing.assert_array_equal(u, outputs(q1, q2, prm))
    np.testing.assert_array_equal(ud, st.designed(q1 - st.control[0]))
    np.testing.assert_array_equal(q2c, st.control[1] + st.command(q1 - st.control[0]))
    assert (w_lo, w_hi) == (states[:, 2].min(), states[:, 2].max())
    assert track == np.max(np.abs(u - ud))


def test_a_nan_output_gives_a_nan_tracking_error_as_numpy_does(press):
    # the output of a state without a position is NaN; the largest tracking error is then
    # NaN, as np.max's, not the largest of the others
    mach, a = press
    st = loop_setup(mach, a, cycles=1, samples=72, steps=720)
    out = _run_compiled(st)
    prm, _, breaks, cc, fc = st.compiled[:5]
    bad = out.copy()
    bad[5, 1] = np.nan                  # a servo angle without a position
    *_, u, ud, _q, (w_lo, w_hi, track) = sample_figures(bad, st.control, breaks, cc, fc,
                                                         st.designed_coef, prm)
    assert np.isnan(u[5]) and np.isnan(track) and np.isnan(np.max(np.abs(u - ud)))
    assert np.isfinite(w_lo) and np.isfinite(w_hi)


def test_the_result_is_the_same_either_way(press):
    # _result with the torques given (the Python route) and with the compiled figures
    mach, a = press
    spec = dataclasses.replace(mach.motions["dwell_press"], load=None)
    st = loop_setup(mach, a, cycles=2, samples=72, steps=720, spec=spec)
    out = _run_compiled(st)
    r1, r2 = loop_torques(out, st.control, *st.compiled[2:5])
    fast = _result(st, out, None, None)
    slow = _result(dataclasses.replace(st, designed_coef=None), out, None, None)
    given = _result(st, out, r1, r2)
    for f in ("u", "u_design", "servo_torque", "motor_torque", "q2_command"):
        np.testing.assert_array_equal(getattr(fast, f), getattr(slow, f))
        np.testing.assert_array_equal(getattr(fast, f), getattr(given, f))
    assert fast.tracking_error == slow.tracking_error == given.tracking_error
    full = simulate_two_input(mach, a, cycles=2, samples=72, steps=720, spec=spec)
    np.testing.assert_array_equal(full.u, fast.u)


def test_designed_coefficients_need_the_commands_knots(press):
    mach, a = press
    st = loop_setup(mach, a, cycles=1, samples=72, steps=720)
    assert st.designed_coef is not None
    np.testing.assert_array_equal(st.designed.x, st.command.x)


def test_the_result_built_at_once_is_the_dataclass(press):
    # _build fills the frozen result's dictionary at once: the same fields in the same
    # order as the dataclass' own __init__, replace() and a wrong name refused
    mach, a = press
    res = simulate_two_input(mach, a, cycles=1, samples=72, steps=720)
    names = [f.name for f in dataclasses.fields(SimulationResult)]
    again = SimulationResult(**{k: getattr(res, k) for k in names})
    assert list(vars(res)) == list(vars(again)) == names
    assert all(getattr(res, k) is getattr(again, k) for k in names)
    assert dataclasses.replace(res, steps=1).steps == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.steps = 2
    with pytest.raises(TypeError, match="stepz"):
        _build(SimulationResult, _fields_of(SimulationResult), {"stepz": 1})


def test_the_cached_sample_times_are_the_formula_in_a_new_array(press):
    # _sample_times copies a cache keyed on the numbers it depends on: the same bits as the
    # formula, a new writeable array each call, and a set-up with its own keep or another
    # period takes the formula, never the cache of another set-up
    from hymac.simulation.two_input import _sample_times
    mach, a = press
    st = loop_setup(mach, a, cycles=2, samples=72, steps=720)
    for s in (st, dataclasses.replace(st, keep=st.keep[1:].copy()),
              dataclasses.replace(st, period=st.period * 1.5, h=st.h * 1.5),
              dataclasses.replace(st, cycles=3)):
        want = (s.cycles - 1) * s.period + s.keep * s.h
        t1, t2 = _sample_times(s), _sample_times(s)
        assert t1.tobytes() == want.tobytes() and t1 is not t2 and t1.flags.writeable
        t1[0] = -1.0                                      # the caller's to write
        assert _sample_times(s).tobytes() == want.tobytes()


def test_the_set_up_caches_follow_the_drives_on_one_analysis(press):
    # the analysis part keeps the no-load compiled forms per feed-forward law and servo
    # reduction: runs with other drives on the same analysis object give the results of a
    # new analysis object each (its part built afresh for that run) bit for bit, in any order
    mach, a = press
    spec = dataclasses.replace(mach.motions["dwell_press"], load=None)
    sv = mach.servo_drive
    kw = dict(cycles=1, samples=72, steps=720, spec=spec)
    runs = [(1.0, "state"), (2.0, "state"), (2.0, "phase"), (1.0, "phase"), (0.5, "state")]
    for f, law in runs:
        m = dataclasses.replace(mach, servo_drive=dataclasses.replace(sv, reduction=sv.reduction * f))
        r = simulate_two_input(m, a, load_feedforward=law, flywheel_inertia=0.1 * f, **kw)
        fresh = analyse_two_input(mach, ["dwell_press"], points=72).motions["dwell_press"]
        ref = simulate_two_input(m, fresh, load_feedforward=law, flywheel_inertia=0.1 * f, **kw)
        for k in ("q1", "q2", "w1", "w2", "u", "servo_torque", "motor_torque"):
            assert getattr(r, k).tobytes() == getattr(ref, k).tobytes(), (f, law, k)
    s1, s2 = loop_setup(mach, a, **kw), loop_setup(mach, a, **kw)
    assert s1.y0 is not s2.y0 and s1.y0.flags.writeable
    assert s1.y0.tolist() == [a.motion.q1[0], a.motion.q2[0], a.motion.w1[0], a.motion.w2[0]]


def test_latest_switches_orders_the_ring_and_passes_one_row_or_none():
    from hymac.simulation.two_input_switching import latest_switches
    events = np.zeros((4, 5))
    events[:, 0] = [0.4, 0.5, 0.2, 0.3]                  # a ring that wrapped: 6 written
    got = latest_switches(events, np.array([6, 0, 0, 0]))
    assert got[:, 0].tolist() == [0.2, 0.3, 0.4, 0.5]
    assert latest_switches(events, np.array([0, 0, 0, 0])).shape == (0, 5)
    one = latest_switches(events, np.array([1, 0, 0, 0]))
    assert one.shape == (1, 5) and one[0, 0] == 0.4
    assert latest_switches(events, np.array([3, 0, 0, 0]))[:, 0].tolist() == [0.2, 0.4, 0.5]
