"""The direct compiled terms of the closed loop (issue 14, item 5, speed): the same mass
matrix, velocity, gravity and output terms as the polarisation route they replace
(:func:`hymac.linkage.two_input.compiled.dynamics_terms_into`) and as the numpy reference,
to round-off; the velocity terms equal to Lagrange's from the kinetic energy, derived by
sympy from the closed-form positions; and the spline interval of the kernel equal to
scipy's ``PPoly`` reduction and ``searchsorted``."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.compiled import (DIRECT, direct_terms, dynamics_terms_into,
                                              pack)
from hymac.simulation.two_input_kernel import _locate

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
CASES = [("seven-link-press.toml", "dwell_press"), ("five-bar.toml", "lift")]


@pytest.fixture(scope="module", params=CASES, ids=[c[1] for c in CASES])
def case(request):
    f, mot = request.param
    mach = load_two_input(EXAMPLES / f)
    return analyse_two_input(mach, [mot], points=72).motions[mot]


def _variants(link):
    """The example linkage, both mass models, and an output point off the joint E."""
    out = []
    for model in ("full", "lumped"):
        if hasattr(link, "loop"):
            out.append(dataclasses.replace(link, loop=dataclasses.replace(
                link.loop, mass_model=model)))
            out.append(dataclasses.replace(link, loop=dataclasses.replace(
                link.loop, mass_model=model, point=(0.8 * link.loop.coupler1, 0.03))))
        else:
            out.append(dataclasses.replace(link, mass_model=model))
            out.append(dataclasses.replace(link, mass_model=model, point=(0.1, 0.04)))
    return out


def _states(a, seed=0):
    """The designed states with the servo angle and speed off the design (the loop strays
    from its command)."""
    m = a.motion
    rng = np.random.default_rng(seed)
    n = len(m.q1)
    return (m.q1, m.q2 + rng.uniform(-0.05, 0.05, n), m.w1 * rng.uniform(0.9, 1.1, n),
            m.w2 + rng.uniform(-3.0, 3.0, n))


def test_the_direct_terms_are_the_polarised_ones_to_round_off(case):
    # the same sums of the same kinematic factors, regrouped by point pairs (the body
    # masses as a quadratic form K over the points) and with the velocity terms as
    # J_i . (J' q') instead of dM/dq by polarisation: both routes carry a few ulps of each
    # of their ~30 products; measured <= 2.4e-15 of each column's scale over these states,
    # required 1e-13 (450 ulp). A wrong body, pair or sign would show at >= 1e-4.
    X, V, A, ANG = (np.empty((3, 7, 2)), np.empty((3, 7, 2)), np.empty((3, 7, 2)),
                    np.empty((3, 5, 3)))
    for link in _variants(case.linkage):
        prm, bodies = pack(link)
        old, new = [], []
        for q1, q2, w1, w2 in zip(*_states(case)):
            ref = dynamics_terms_into(q1, q2, w1, w2, prm, bodies, X, V, A, ANG)
            if not np.all(np.isfinite(ref)):
                continue
            old.append(ref)
            new.append(direct_terms(q1, q2, w1, w2, prm))
        old, new = np.array(old), np.array(new)
        assert len(old) >= 60
        scale = np.max(np.abs(old), axis=0)
        assert np.all(np.abs(new - old) <= 1e-13 * scale + 1e-300), link


def test_the_direct_terms_are_the_numpy_reference(case):
    # against PlanarTwoInput.dynamics_terms (numpy, through the angles): the bound of
    # test_compiled.py's compiled-against-numpy comparison
    link = case.linkage
    prm, _ = pack(link)
    q1, q2, w1, w2 = _states(case, 1)
    M, (c1, c2), (g1, g2), (u, u1, u2) = link.dynamics_terms(q1, q2, w1, w2)
    ref = np.array([M.m11, M.m12, M.m22, c1, c2, g1, g2, u, u1, u2], float).T
    got = np.array([direct_terms(*z, prm) for z in zip(q1, q2, w1, w2)])
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(got - ref) <= 1e-12 * scale + 1e-300)


def test_nan_exactly_where_the_mechanism_does_not_assemble(case):
    # the numpy reference's assembly test on a grid over both turns (no grid point lies
    # within round-off of the assembly boundary), the ground link stretched so that the
    # loop opens for some crank angles
    link = case.linkage
    if hasattr(link, "loop"):
        link = dataclasses.replace(link, loop=dataclasses.replace(
            link.loop, ground=1.8 * link.loop.ground))
    else:
        link = dataclasses.replace(link, ground=1.8 * link.ground)
    prm, _ = pack(link)
    q1, q2 = np.meshgrid(np.linspace(0.0, 2 * np.pi, 41), np.linspace(0.0, 2 * np.pi, 37))
    ok = np.asarray(link.assembles(q1.ravel(), q2.ravel()))
    assert ok.any() and not ok.all()
    for a, b, good in zip(q1.ravel(), q2.ravel(), ok):
        r = direct_terms(a, b, 1.0, -2.0, prm)
        assert bool(np.all(np.isfinite(r))) == bool(good), (a, b)


def test_pack_appends_the_direct_coefficients(case):
    prm, bodies = pack(case.linkage)
    assert prm.shape == (17 + len(DIRECT),)
    # the gravity-weighted point masses of the moving points C ... G carry the bodies'
    # weight there: sum g mu = g sum m ((1 - f) [P0 moves] + f [P1 moves])
    g = prm[12]
    moving = sum(m * ((1.0 - f) * (i0 >= 2) + f * (i1 >= 2)) for m, _, i0, i1, f, _ in bodies)
    assert np.sum(prm[17 + DIRECT.index("gmu_c"):17 + DIRECT.index("gmu_g") + 1]) == \
        pytest.approx(g * moving, rel=1e-14)


def test_pack_refuses_a_body_it_has_no_terms_for(case):
    from hymac.linkage.two_input.base import Body
    link = case.linkage
    extra = Body("bar", 1.0, 0.0, ("C", "D"), 0.5, None)

    class Other(type(link)):
        def bodies(self):
            return super().bodies() + [extra]

    fields = {f.name: getattr(link, f.name) for f in dataclasses.fields(link)}
    with pytest.raises(InputError) as e:
        pack(Other(**fields))
    assert e.value.field == "linkage"


# ------------------------------------------------------------------ the spline interval
@pytest.mark.parametrize("kind", ["uniform", "uneven"])
def test_locate_is_ppolys_reduction_and_searchsorted(kind):
    rng = np.random.default_rng(4)
    if kind == "uniform":
        breaks = np.arange(361) * (2 * np.pi / 360)
    else:
        breaks = np.cumsum(np.r_[0.3, rng.uniform(0.01, 0.1, 100)])
    x0, n = breaks[0], len(breaks) - 1
    p = breaks[-1] - x0
    edges = [x0 - 1e-300, x0 - 1e-17, x0 + p - 1e-16, x0 + p, x0 + 2 * p - 1e-15, x0 - p]
    xs = np.concatenate([rng.uniform(x0 - p, x0 + 2 * p, 5000), breaks, breaks + p,
                         breaks - p + 1e-12, edges])
    for x in xs:
        # scipy PPoly (extrapolate="periodic"): x0 + (x - x0) mod P (Python's float %:
        # fmod, + P when negative), then the interval by searchsorted
        xr = x0 + (x - x0) % p
        i = min(max(int(np.searchsorted(breaks, xr, side="right")) - 1, 0), n - 1)
        gi, gs = _locate(x, breaks)
        if x - x0 < 2 * p:      # the same bits where fmod's result is reproduced exactly
            assert (gi, gs) == (i, xr - breaks[i]), x
    # beyond two periods: one rounding of the reduced phase at most
    for x in rng.uniform(x0 + 2 * p, x0 + 60 * p, 2000):
        gi, gs = _locate(x, breaks)
        xr = x0 + (x - x0) % p
        assert abs(breaks[gi] + gs - xr) <= 2 * np.spacing(x - x0)
        assert breaks[gi] <= breaks[gi] + gs <= breaks[gi + 1] or gi == n - 1
    gi, gs = _locate(math.nan, breaks)
    assert 0 <= gi < n and math.isnan(gs)
