"""The inputs' impulse work at the thesis rig's R-R-D velocity jump
(:func:`hymac.analysis.two_input_balance.impulse_split`), cross-checked by regularising the
jump: the servo's prescribed rate ramps from ``w2-`` to ``w2+`` over a time ``eps``
(``3 x^2 - 2 x^3``, monotone), the constant-speed crank is held at ``w1``, and the input
torques come from Lagrange's equations derived by sympy from the kinetic energy ``T = 1/2
J(theta) theta'^2 + 1/2 I1 q1'^2 + 1/2 I2 q2'^2`` (``theta = theta0 + k1 q1 + k2 q2``, ``J``
the slider-crank's effective inertia, an undefined function for sympy), independent of the
analysis' mass matrix.  mpmath integrates the powers over the ramp; as ``eps -> 0`` each
input's motoring and regenerating work converges to the analysis' shares (measured
errors 1.4e-5, 1.4e-7, 1.4e-9 J at eps = 1e-3, 1e-4, 1e-5 s),
and ``hymac analyse``'s 1-DOF route gives the same figures."""

from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from hymac.analysis.two_input import analyse_motion_two_input
from hymac.analysis.two_input_balance import jump_energies
from hymac.config_two_input import load_two_input

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def rrd():
    rig = load_two_input(EXAMPLES / "thesis-rig.toml")
    return rig, analyse_motion_two_input(rig, rig.motions["rrd"], 360)


def _torques(k1, k2, i1, i2):
    """``(tau1, tau2)(J, dJ, w1, w2, a1, a2)`` by sympy's Lagrange equations."""
    t = sp.symbols("t")
    q1, q2 = sp.Function("q1")(t), sp.Function("q2")(t)
    theta0 = sp.symbols("theta0")
    Jf = sp.Function("J")
    th = theta0 + k1 * q1 + k2 * q2
    T = (sp.Rational(1, 2) * Jf(th) * sp.diff(th, t) ** 2
         + sp.Rational(1, 2) * i1 * sp.diff(q1, t) ** 2
         + sp.Rational(1, 2) * i2 * sp.diff(q2, t) ** 2)
    J, dJ, w1, w2, a1, a2 = sp.symbols("J dJ w1 w2 a1 a2")
    out = []
    for q in (q1, q2):
        e = sp.diff(sp.diff(T, sp.diff(q, t)), t) - sp.diff(T, q)
        e = e.subs({sp.diff(q1, t, 2): a1, sp.diff(q2, t, 2): a2}).doit()
        e = e.subs({sp.diff(q1, t): w1, sp.diff(q2, t): w2})
        e = e.replace(lambda x: isinstance(x, sp.Subs), lambda x: dJ)
        e = e.replace(lambda x: isinstance(x, sp.Derivative), lambda x: dJ)
        e = e.replace(lambda x: x.func == Jf, lambda x: J)
        assert not e.atoms(sp.Function), e
        out.append(sp.lambdify((J, dJ, w1, w2, a1, a2), sp.expand(e), "mpmath"))
    return out


def _regularised(rig, a, eps):
    """``{"constant_speed_motor": (motoring, regenerating), "servo": (...)}`` [J] of the
    ramp over ``eps`` [s] by mpmath."""
    link, sv = a.linkage, rig.servo_drive
    (j,) = a.velocity_jumps
    i2 = link.inertia2 + sv.inertia * sv.reduction ** 2
    tau1, tau2 = _torques(link.k1, link.k2, link.inertia1, i2)
    w1, b, d = j.before[0], j.before[1], j.after[1] - j.before[1]
    q10, q20 = float(a.motion.q1[0]), float(a.motion.q2[0])
    eff = link.linkage.effective_inertia

    def state(x):
        x = float(x)
        q1 = q10 + w1 * eps * x
        q2 = q20 + eps * (b * x + d * (x ** 3 - 0.5 * x ** 4))
        w2 = b + d * (3 * x * x - 2 * x ** 3)
        a2 = d / eps * (6 * x - 6 * x * x)
        J, dJ = (float(np.asarray(v).ravel()[0])
                 for v in eff(np.array([link.crank(np.array([q1]), np.array([q2]))[0]])))
        return J, dJ, w2, a2

    def p1(x):
        J, dJ, w2, a2 = state(x)
        return tau1(J, dJ, w1, w2, 0.0, a2) * w1 * eps

    def p2(x):
        J, dJ, w2, a2 = state(x)
        return tau2(J, dJ, w1, w2, 0.0, a2) * w2 * eps

    # the servo's speed passes 0 at s(x0) = -b / d: the only sign change of its power
    # (the impulsive torque M22 w2' keeps one sign over the ramp)
    x0 = float(mpmath.findroot(lambda x: 3 * x * x - 2 * x ** 3 + b / d, 0.9))
    out = {}
    for role, p, cuts in (("constant_speed_motor", p1, [0, 1]), ("servo", p2, [0, x0, 1])):
        parts = [float(mpmath.quad(p, [lo, hi])) for lo, hi in zip(cuts[:-1], cuts[1:])]
        out[role] = (sum(v for v in parts if v > 0), -sum(v for v in parts if v < 0))
    return out


def test_the_regularised_jump_converges_to_the_impulse_shares(rrd):
    rig, a = rrd
    want = jump_energies(a.velocity_jumps)
    errs = []
    for eps in (1e-3, 1e-4, 1e-5):
        got = _regularised(rig, a, eps)
        errs.append(max(abs(g - w) for role in want for g, w in zip(got[role], want[role])))
    # the bounded torques' work over the ramp vanishes with eps (measured: a hundredth of
    # the error for each tenth of eps); asserted: at least first order
    assert errs[1] < 0.2 * errs[0] and errs[2] < 0.2 * errs[1], errs
    assert errs[2] < 1e-4 * abs(want["constant_speed_motor"][0]), errs


def test_both_commands_give_each_input_the_same_energies(rrd):
    """``hymac analyse`` (the 1-DOF crank and the differential's coupling,
    ``two_input_balance.crank_jump_energies``) and ``hymac two-input`` (the 2-DOF mass
    matrix) print the same drive energies for R-R-D, impulse shares included (measured
    equal to 4e-16 J)."""
    from hymac.analysis.analyse import analyse_motion
    from hymac.config import load_rig
    rig, a = rrd
    one = load_rig(EXAMPLES / "thesis-rig.toml")
    m = analyse_motion(one, one.motions["rrd"], ("hybrid",), step_study=False)
    h = m.arrangements["hybrid"]
    for role in ("servo", "constant_speed_motor"):
        x, y = getattr(h, role), a.hybrid[role]
        assert x.energy_motoring == pytest.approx(y.energy_motoring, abs=1e-12), role
        assert x.energy_regenerating == pytest.approx(y.energy_regenerating, abs=1e-12), role
        assert x.integrals["jump_energy_motoring"] == pytest.approx(
            y.integrals["jump_energy_motoring"], rel=1e-12)
    # the constant-speed motor's mean power: hymac analyse's net energy over the period is
    # hymac two-input's flywheel mean (-0.2895 W), the verdict's one figure
    cs = h.constant_speed_motor
    assert (cs.energy_motoring - cs.energy_regenerating) / a.period == pytest.approx(
        a.flywheel["mean_power_W"], abs=a.flywheel["mean_power_bound_W"] + 1e-12)
    assert a.flywheel["mean_power_W"] == pytest.approx(-0.2895, abs=5e-5)
