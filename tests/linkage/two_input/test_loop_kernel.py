"""The compiled closed loop of the two-input machine (issue 14, item 5): the same RK4 steps
as the Python loop (its reference) to round-off, on the compiled and on the numpy linkage
terms; a 4th-order approximation of the same ODE, checked against scipy's DOP853 at tight
tolerance; its spline and process-load pieces equal to scipy's and ProcessLoad's."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.motion.spec import ProcessLoad
from hymac.simulation.two_input import loop_rhs, loop_setup, simulate_two_input
from hymac.simulation.two_input_kernel import STROKE_CODES, ppoly_periodic, process_force

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
CASES = [("seven-link-press.toml", "dwell_press"), ("five-bar.toml", "lift")]
STATES = ("q1", "q2", "w1", "w2", "servo_torque", "motor_torque", "u")


@pytest.fixture(scope="module", params=CASES, ids=[c[1] for c in CASES])
def case(request):
    f, mot = request.param
    mach = load_two_input(EXAMPLES / f)
    return mach, analyse_two_input(mach, [mot], points=72).motions[mot]


def _diff(a, b, k):
    x, y = getattr(a, k), getattr(b, k)
    return float(np.max(np.abs(x - y))), max(1.0, float(np.max(np.abs(y))))


def test_the_compiled_loop_is_the_python_loop(case):
    # the same operations in the same order on the same compiled linkage terms, scipy's
    # PPoly arithmetic for the splines: a difference could only come from the compiler's
    # rounding (a few ulps a step); over 2 x 240 steps of the stable loop that stays below
    # 480 * 4 * 2.2e-16 ~ 4e-13 of each quantity's size
    mach, a = case
    # without the process load: the compiled loop locates its switches, the Python loop
    # does not (test_load_switches.py); their plain RK4 steps are compared here
    spec = mach.motions.get(a.name)
    kw = dict(cycles=2, samples=24, steps=240,
              **({} if spec is None else {"spec": dataclasses.replace(spec, load=None)}))
    s = {e: simulate_two_input(mach, a, engine=e, **kw) for e in ("numba", "python")}
    for k in STATES:
        d, scale = _diff(s["numba"], s["python"], k)
        assert d <= 1e-12 * scale, k
    np.testing.assert_array_equal(s["numba"].t, s["python"].t)


def test_the_compiled_loop_is_the_numpy_terms_loop():
    # the numpy linkage terms differ from the compiled ones by <= 1e-12 of their scale
    # (test_compiled.py); the loop carries such a perturbation at most linearly over one
    # cycle (stable servo loop, neutral phase of the constant-speed crank): 240 steps x
    # 1e-12 < 1e-9 of each quantity's size
    mach = load_two_input(EXAMPLES / "five-bar.toml")
    a = analyse_two_input(mach, ["lift"], points=72).motions["lift"]
    # without its process load (located in the compiled loop only, test_load_switches.py)
    kw = dict(cycles=1, samples=24, steps=240,
              spec=dataclasses.replace(mach.motions["lift"], load=None))
    s = {e: simulate_two_input(mach, a, engine=e, **kw) for e in ("numba", "numpy")}
    for k in STATES:
        d, scale = _diff(s["numba"], s["numpy"], k)
        assert d <= 1e-9 * scale, k


def test_the_compiled_loop_converges_to_dop853():
    # without the process load (it switches with the sign of the ram's speed and makes an
    # adaptive method stall in the dwell, where u' ~ 0) the loop is a smooth ODE (C2 cubic
    # splines): RK4's error falls ~16x a halving of the step (measured 10-35x per halving
    # over 240 -> 480 -> 960 steps), so |y_240 - y_480| estimates the error of y_240
    # within 16/15; required: error(240) <= 1.5 |y_240 - y_480| and error(480) <=
    # error(240) / 6 (order >= 2.6), the reference DOP853 at rtol = atol = 1e-12 (its own
    # error ~1e-11 rad, far below RK4's 1e-8 ... 1e-5 here)
    mach = load_two_input(EXAMPLES / "seven-link-press.toml")
    a = analyse_two_input(mach, ["dwell_press"], points=72).motions["dwell_press"]
    spec = dataclasses.replace(mach.motions["dwell_press"], load=None)
    runs = {n: simulate_two_input(mach, a, cycles=1, samples=24, steps=n, spec=spec)
            for n in (240, 480)}
    st = loop_setup(mach, a, cycles=1, samples=24, steps=240, spec=spec)
    sol = solve_ivp(loop_rhs(st), (0.0, st.period), st.y0, method="DOP853", rtol=1e-12,
                    atol=1e-12, t_eval=runs[240].t)
    assert sol.status == 0
    for j, k in enumerate(("q1", "q2", "w1", "w2")):
        ref = sol.y[j]
        e240 = np.max(np.abs(getattr(runs[240], k) - ref))
        e480 = np.max(np.abs(getattr(runs[480], k) - ref))
        rich = np.max(np.abs(getattr(runs[240], k) - getattr(runs[480], k)))
        assert e240 <= 1.5 * rich + 1e-10, k
        assert e480 <= e240 / 6.0, k


def test_a_load_without_compiled_form_runs_the_python_loop(case):
    # a process load that is not a ProcessLoad (any callable) takes the Python loop; the
    # same force as a ProcessLoad in the Python loop gives the same motion (round-off).
    # (The compiled loop locates a ProcessLoad's switches, the Python loop does not:
    # test_load_switches.py compares those.)
    mach, a = case
    spec = mach.motions[a.name]

    class Wrapped:
        def __call__(self, t, x, v):
            return spec.load(t, x, v)

    kw = dict(cycles=1, samples=24, steps=240)
    s0 = simulate_two_input(mach, a, engine="python", **kw)
    s1 = simulate_two_input(mach, a, spec=dataclasses.replace(spec, load=Wrapped()), **kw)
    assert loop_setup(mach, a, spec=dataclasses.replace(spec, load=Wrapped()),
                      **kw).compiled is None
    for k in STATES:
        d, scale = _diff(s0, s1, k)
        assert d <= 1e-12 * scale, k


def test_divergence_is_an_input_error_naming_the_time(case):
    # a position loop of 2e4 rad/s sampled at h = T/16 (h w_c ~ 600 >> 2.8, RK4's
    # stability bound) blows up within the first cycle
    mach, a = case
    with pytest.raises(InputError) as e:
        simulate_two_input(mach, a, cycles=1, samples=16, steps=16, bandwidth=2e4)
    assert e.value.field == "simulation"
    assert "ms" in str(e.value)


def test_the_spline_is_scipys():
    x = np.linspace(0.0, 2 * np.pi, 37)
    y = np.sin(3 * x) + 0.2 * np.cos(x)
    y[-1] = y[0]
    cs = CubicSpline(x, y, bc_type="periodic")
    c = np.ascontiguousarray(cs.c)
    # inside, on the knots, beyond one period and below it (periodic extrapolation)
    for xv in np.concatenate([np.linspace(-7.0, 14.0, 401), x]):
        for nu in (0, 1):
            assert ppoly_periodic(xv, cs.x, c, nu) == pytest.approx(float(cs(xv, nu)),
                                                                  rel=1e-13, abs=1e-13)


@pytest.mark.parametrize("stroke", sorted(STROKE_CODES))
def test_the_process_force_is_processloads(stroke):
    load = ProcessLoad((0.095, 0.099, 0.1), (2e4, 2e4, 0.0), stroke)
    pos, force = np.array(load.position), np.array(load.force)
    for u in np.concatenate([np.linspace(0.09, 0.105, 61), pos]):
        for v in (-0.3, 0.0, 0.2):
            want = float(load(0.0, np.array(u), np.array(v)))
            assert process_force(u, v, pos, force, STROKE_CODES[stroke]) == \
                pytest.approx(want, rel=1e-15, abs=0.0)
