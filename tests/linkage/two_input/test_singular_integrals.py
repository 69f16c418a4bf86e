"""The thesis rig's motions with a dwell singularity (R-R-D, R-D-R): the drives' energies
and the flywheel, velocity jump included, are the motion's
(:func:`hymac.analysis.two_input_balance.graded_figures`), checked against mpmath's
quadrature; the RMS torque, whose motion's integral diverges, stays the samples' and is
labelled so."""

from pathlib import Path

import mpmath
import numpy as np
import pytest
from scipy.optimize import brentq

from hymac.analysis.two_input import analyse_motion_two_input
from hymac.analysis.two_input_balance import graded_figures
from hymac.config_two_input import load_two_input

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
SERVO = ("hybrid", "servo")
CS = ("hybrid", "constant_speed_motor")


@pytest.fixture(scope="module")
def rig():
    return load_two_input(EXAMPLES / "thesis-rig.toml")


@pytest.fixture(scope="module")
def analyses(rig):
    return {n: analyse_motion_two_input(rig, rig.motions[n], 360) for n in ("rrd", "rdr")}


def _f(chain, key, level=0.0):
    """The power of ``key`` less ``level`` at a time (``.many``: at an array of times)."""
    def f(t):
        return float(chain.evaluate(np.array([float(t)]))[(key, "power")][0]) - level
    f.many = lambda x: np.asarray(chain.evaluate(np.asarray(x, float))[(key, "power")],
                                  float) - level
    return f


def _segments(chain, f):
    """The cycle cut at the knots and at ``f``'s sign changes (a 4000-point grid inside
    each piece, Brent's roots)."""
    knots = np.asarray(chain.knot_times, float)
    cuts = []
    for a, b in zip(knots[:-1], knots[1:]):
        x = np.linspace(a, b, 4001)[1:-1]
        v = f.many(x)
        cuts += [a] + [brentq(f, x[i], x[i + 1], xtol=1e-15)
                       for i in range(len(x) - 1) if v[i] * v[i + 1] < 0]
    return np.array(cuts + [knots[-1]])


def _quad(f, a, b):
    """``int_a^b f`` by mpmath (Gauss-Legendre) with ``t = a + s^2`` on the first half and
    ``t = b - s^2`` on the second: a ``tau^-1/2`` end becomes a regular ``2 s f``."""
    m = 0.5 * (a + b)
    h = mpmath.sqrt(m - a)
    left = mpmath.quad(lambda s: 2 * s * f(a + s * s), [0, h], method="gauss-legendre")
    right = mpmath.quad(lambda s: 2 * s * f(b - s * s), [0, h], method="gauss-legendre")
    return float(left + right)


@pytest.mark.parametrize("name", ["rrd", "rdr"])
def test_the_singular_energies_are_mpmath_s_within_the_bound(analyses, name):
    """The servo's and the constant-speed motor's motoring and regenerating energies, on
    the graded mesh, against mpmath on the same chain (a substitution regularising the
    ``tau^-1/2`` ends); the analysis reports them (the samples' were 17 % (R-R-D) and 27 %
    (R-D-R) small for the servo's motoring energy, measured)."""
    a = analyses[name]
    chain = a.chain
    assert chain.singular
    got, _ = graded_figures(chain, [SERVO, CS])
    for key in (SERVO, CS):
        f = _f(chain, key)
        seg = _segments(chain, f)
        parts = [_quad(f, x, y) for x, y in zip(seg[:-1], seg[1:])]
        e_mot = sum(p for p in parts if p > 0)
        e_reg = -sum(p for p in parts if p < 0)
        g = got[key]
        assert abs(g["energy_motoring"] - e_mot) <= g["energy_motoring_bound"] + 1e-10, key
        assert abs(g["energy_regenerating"] - e_reg) <= \
            g["energy_regenerating_bound"] + 1e-10, key
        # the analysis reports them with the drive's impulse work at a velocity jump
        # (R-R-D), which its integrals name apart (two_input_balance.with_jump_energies)
        req = a.hybrid[key[1]]
        jm = req.integrals.get("jump_energy_motoring", 0.0)
        jr = req.integrals.get("jump_energy_regenerating", 0.0)
        assert (jm > 0.0) == (name == "rrd")
        assert req.energy_motoring == g["energy_motoring"] + jm
        assert req.energy_regenerating == g["energy_regenerating"] + jr
    # the samples' trapezoid was far off (graded 1.054 J against 0.8716 J on R-R-D)
    from hymac.results.figures import drive_figures
    sv = a.hybrid["servo"]
    sampled = drive_figures(sv.t, sv.torque, sv.speed, periodic=True,
                            period=len(sv.t) * sv.step)
    assert abs(sampled.energy_motoring - got[SERVO]["energy_motoring"]) > \
        0.1 * got[SERVO]["energy_motoring"]


def test_the_flywheel_holds_the_jump_s_impulse(analyses):
    """R-R-D leaves its final dwell with a velocity jump at t = 0: the constant-speed
    crank's impulse does W1 = 0.680 J there, out of the flywheel.  Its mean power is
    ``(int P1 + W1) / T`` and its energy fluctuation that of ``E(t) = int (P1 - P) +
    W1 H(t - 0)``, against mpmath: the extremes at the roots of ``P1 = P`` and at the
    knots, either side of the jump."""
    a = analyses["rrd"]
    chain = a.chain
    (j,) = a.velocity_jumps
    w1 = j.work_constant
    fly = a.flywheel
    assert fly["jump_work_J"] == w1 and w1 == pytest.approx(0.680, abs=1e-3)
    T = chain.period
    f = _f(chain, CS)
    seg = _segments(chain, f)
    work = sum(_quad(f, x, y) for x, y in zip(seg[:-1], seg[1:]))
    mean = (work + w1) / T
    assert abs(fly["mean_power_W"] - mean) <= fly["mean_power_bound_W"] + 1e-10
    g = _f(chain, CS, mean)
    seg = _segments(chain, g)
    e = np.concatenate(([0.0], np.cumsum([_quad(g, x, y) for x, y in zip(seg[:-1], seg[1:])])))
    assert abs(e[-1] + w1) < 1e-8               # periodic: the jump returns E to its start
    assert j.time == pytest.approx(float(seg[0]), abs=1e-12)
    values = np.concatenate(([0.0], e[1:] + w1))    # the jump at t0: E(t0-) = 0, then + W1
    fluct = float(np.max(values) - np.min(values))
    assert abs(fly["energy_fluctuation_J"] - fluct) <= fly["energy_fluctuation_bound_J"] + 1e-9
    # without the impulse it was 1.4085 J: the flywheel was 10 % small
    assert fly["energy_fluctuation_J"] > 1.4085 * 1.09


@pytest.mark.parametrize("name", ["rrd", "rdr"])
def test_the_rms_torque_is_the_samples_and_said_so(rig, analyses, name):
    """The torque grows like tau^-1/2 at the dwell singularity, so int T^2 dt diverges like
    log: the samples' mean square grows by the same step at each doubling of the samples,
    and the figure is labelled the samples'."""
    from hymac.analysis.two_input_obtained import comparison_obtained

    a = analyses[name]
    sv = a.hybrid["servo"]
    assert sv.integrals["torque_rms_obtained"] == "sampled"
    assert "diverges" in sv.integrals["integration"]
    ob = comparison_obtained(a)
    assert ob["rms_torque_Nm"]["hybrid"] == "sampled"
    assert ob["energy_motoring_J"]["hybrid"] == "exact"
    # the samples' sum of c^2 / tau near a knot adds c^2 log(2) / T per doubling of the
    # points, the same each time (measured on R-R-D: 0.0612, 0.0615 N^2 m^2 from 360 to
    # 1440; R-D-R 0.0990, 0.0998); a bounded torque's trapezoid would change by half or
    # less each doubling
    ms = [sv.torque_rms ** 2] + [
        analyse_motion_two_input(rig, rig.motions[name], n).hybrid["servo"].torque_rms ** 2
        for n in (720, 1440)]
    d1, d2 = ms[1] - ms[0], ms[2] - ms[1]
    assert d1 > 0.0 and 0.95 * d1 < d2 < 1.05 * d1
