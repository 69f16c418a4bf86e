"""The compiled dynamics terms (issue 14, item 5): the same mass matrix, velocity, gravity
and output terms as the numpy reference to round-off, an energy-consistent set (the
velocity terms do no work: q'.c = 1/2 q'.(dM/dt).q', and the gravity terms are dV/dq), and
the closed loop run with them equal to the numpy-terms loop to round-off."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.compiled import CompiledTerms, pack
from hymac.simulation.two_input import simulate_two_input

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
CASES = [("seven-link-press.toml", "dwell_press"), ("five-bar.toml", "lift")]


@pytest.fixture(scope="module", params=CASES, ids=[c[1] for c in CASES])
def case(request):
    f, mot = request.param
    mach = load_two_input(EXAMPLES / f)
    return mach, analyse_two_input(mach, [mot], points=72).motions[mot]


def _terms(fn, q1, q2, w1, w2):
    M, c, g, o = fn(q1, q2, w1, w2)
    return np.array([M.m11, M.m12, M.m22, *c, *g, *o], float)


def test_the_terms_are_the_numpy_ones_to_round_off(case):
    _, a = case
    link, m = a.linkage, a.motion
    ct = CompiledTerms(link)
    ref = np.array([_terms(link.dynamics_terms, *z) for z in zip(m.q1, m.q2, m.w1, m.w2)])
    got = np.array([_terms(ct, *z) for z in zip(m.q1, m.q2, m.w1, m.w2)])
    # each column to 1e-12 of its own scale over the cycle: the same ~10-term sums in the
    # same order, the centroid's second-order terms combined before (not after) the
    # polarisation, so a few ulps of each term's size
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(got - ref) <= 1e-12 * scale + 1e-300)


def test_the_terms_are_energy_consistent(case):
    _, a = case
    link, m = a.linkage, a.motion
    ct = CompiledTerms(link)
    h = 1e-6
    for q1, q2, w1, w2 in list(zip(m.q1, m.q2, m.w1, m.w2))[::9]:
        M, (c1, c2), (g1, g2), _ = ct(q1, q2, w1, w2)
        Mp, *_ = ct(q1 + h * w1, q2 + h * w2, w1, w2)
        Mm, *_ = ct(q1 - h * w1, q2 - h * w2, w1, w2)
        md = [(getattr(Mp, k) - getattr(Mm, k)) / (2 * h) for k in ("m11", "m12", "m22")]
        half = 0.5 * (md[0] * w1 * w1 + 2 * md[1] * w1 * w2 + md[2] * w2 * w2)
        # central differences: truncation h^2/6 |M'''| and round-off eps |M| / h, both
        # < 1e-8 of the kinetic power scale |M| w^2 at these sizes
        tscale = (abs(M.m11) + abs(M.m22)) * (w1 * w1 + w2 * w2)
        assert w1 * c1 + w2 * c2 == pytest.approx(half, abs=1e-7 * tscale)
        vp = link.potential_energy(q1 + h, q2) - link.potential_energy(q1 - h, q2)
        vq = link.potential_energy(q1, q2 + h) - link.potential_energy(q1, q2 - h)
        gscale = abs(float(link.potential_energy(q1, q2))) + 1.0
        assert g1 == pytest.approx(float(vp) / (2 * h), abs=1e-7 * gscale)
        assert g2 == pytest.approx(float(vq) / (2 * h), abs=1e-7 * gscale)


def test_the_compiled_loop_is_the_numpy_loop(case):
    mach, a = case
    # without the process load: the compiled loop locates its switches, the Python loop
    # does not (test_load_switches.py); their plain RK4 steps are compared here
    spec = mach.motions.get(a.name)
    kw = {} if spec is None else {"spec": dataclasses.replace(spec, load=None)}
    s = {e: simulate_two_input(mach, a, cycles=1, samples=24, steps=240, engine=e, **kw)
         for e in ("numba", "python")}
    # the same RK4 steps on terms equal to round-off: 240 steps of a stable loop keep the
    # difference at round-off of the angles (~1e-16 rad a step, far below 1e-12)
    for k in ("q1", "q2", "w1", "w2", "servo_torque"):
        x, y = getattr(s["numba"], k), getattr(s["python"], k)
        assert np.max(np.abs(x - y)) <= 1e-12 * max(1.0, np.max(np.abs(y)))


def test_only_planar_machines_pack():
    with pytest.raises(InputError) as e:
        pack(object())
    assert e.value.field == "linkage"


def test_bad_engine(case):
    mach, a = case
    with pytest.raises(InputError) as e:
        simulate_two_input(mach, a, cycles=1, engine="fortran")
    assert e.value.field == "engine"
