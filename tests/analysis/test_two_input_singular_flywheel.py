"""The flywheel of a differential motion with a dwell singularity is the motion's (issue 14,
"left open" 8): the thesis rig's R-D-R and R-R-D rest on a dead centre with non-zero jerk
(thesis ch. 2 laws), where the crank acceleration and so the constant-speed motor's power
grow like ``tau^-1/2``.  The samples' rectangle rule gave R-D-R 0.9959 J of energy
fluctuation and R-R-D 1.2929 J and a mean of -1.205 W; the motion's are 1.1246 J, 1.4085 J
and -1.4229 W (measured), so the sampled flywheel was 11 % and 8 % too small.

The reference here is independent of the analysis' quadrature and root search: QUADPACK's
adaptive ``qags`` (``scipy.integrate.quad``, which extrapolates over the end
singularities) on each piece between the knots, and Brent's method (``brentq``) on
``P1 - mean`` in the sign changes of a 20,000-point grid; both evaluate the same chain
(:class:`~hymac.analysis.two_input_differential.DifferentialChain`, itself checked against
``hymac analyse`` in ``test_two_input_differential_exact``).  Bounds: the analysis'
own quadrature bounds plus the reference's requested accuracy (``epsabs = 1e-11`` a
half-piece)."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from hymac.analysis.two_input import analyse_motion_two_input
from hymac.config_two_input import load_two_input

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CS = (("hybrid", "constant_speed_motor"), "power")


@pytest.fixture(scope="module")
def rig():
    return load_two_input(EXAMPLES / "thesis-rig.toml")


def _p1(chain, t):
    return float(chain.evaluate(np.array([t]))[CS][0])


def _integral(chain, a, b, shift=0.0):
    # each half in s = sqrt(|t - end|): int f dt = int f(end -+ s^2) 2 s ds, a bounded
    # integrand at an end where f ~ tau^-1/2 (QUADPACK would warn of it in t)
    m = 0.5 * (a + b)
    out = 0.0
    for end, sgn, half in ((a, 1.0, m - a), (b, -1.0, b - m)):
        out += quad(lambda s: (_p1(chain, end + sgn * s * s) - shift) * 2.0 * s, 0.0,
                    math.sqrt(half), epsabs=1e-11, epsrel=1e-12, limit=400)[0]
    return out


@pytest.mark.parametrize("name, fluctuation", [("rdr", 1.1246), ("rrd", 1.5516)])
def test_the_flywheel_is_the_motion_s(rig, name, fluctuation):
    # R-R-D: its velocity jump at t = 0 (the cycle's start) is a step W1 of E, the
    # constant-speed crank's impulse work (two_input_balance.graded_flywheel); without it
    # the fluctuation was 1.4085 J and the mean -1.4229 W
    a = analyse_motion_two_input(rig, rig.motions[name], 360)
    chain, fly, T = a.chain, a.flywheel, a.period
    assert chain.singular
    knots = np.asarray(chain.knot_times, float)
    w1 = sum(j.work_constant for j in a.velocity_jumps)
    assert all(j.time == knots[0] for j in a.velocity_jumps)
    assert (w1 > 0.6) == (name == "rrd")
    mean = (sum(_integral(chain, knots[i], knots[i + 1])
                for i in range(knots.size - 1)) + w1) / T
    tol_mean = fly["mean_power_bound_W"] + 2 * knots.size * 1e-11 / T
    assert abs(fly["mean_power_W"] - mean) <= tol_mean
    # E(t) = int (P1 - mean): its extremes at the roots of P1 - mean and at the knots
    grid = np.linspace(knots[0], knots[-1], 20001)
    f = chain.evaluate(grid)[CS] - mean
    cand = list(knots)
    for i in np.flatnonzero(f[:-1] * f[1:] < 0):
        lo, hi = grid[i], grid[i + 1]
        inside = knots[(knots > lo) & (knots < hi)]
        if inside.size:                      # a sign change across a knot: the knot's E
            continue
        cand.append(brentq(lambda t: _p1(chain, t) - mean, lo, hi, xtol=1e-14))
    cand = np.unique(cand)
    e = np.concatenate([[0.0], w1 + np.cumsum([_integral(chain, cand[i], cand[i + 1], mean)
                                               for i in range(cand.size - 1)])])
    ref = float(np.max(e) - np.min(e))
    tol = fly["energy_fluctuation_bound_J"] + 2 * cand.size * 1e-11 + 2 * tol_mean * T
    assert abs(fly["energy_fluctuation_J"] - ref) <= tol
    assert fly["energy_fluctuation_J"] == pytest.approx(fluctuation, abs=1e-4)
    # the samples' rectangle rule, what summary.json printed before, is well off
    p = a.hybrid["constant_speed_motor"].power
    es = np.cumsum(p - np.mean(p)) * (T / p.size)
    assert abs((es.max() - es.min()) - ref) > 0.05
    assert fly["inertia_kg_m2"] == pytest.approx(
        fly["energy_fluctuation_J"] / (0.05 * fly["motor_speed_rad_s"] ** 2), rel=1e-15)


def test_the_summary_carries_the_bounds(rig):
    from hymac.analysis.two_input import analyse_two_input
    s = analyse_two_input(rig, ["rrd"], 360).summary()
    fly = s["motions"]["rrd"]["arrangements"]["hybrid"]["flywheel"]
    # the constant-speed crank's impulse work at the jump included: -1.42292 W + 0.68003 J
    # / 0.6 s
    assert fly["mean_power_W"] == pytest.approx(-0.289541, abs=1e-5)
    assert 0 < fly["mean_power_bound_W"] < 1e-7 and 0 < fly["energy_fluctuation_bound_J"] < 1e-7
