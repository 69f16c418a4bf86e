"""The motor torques of the inverse analysis are Lagrange's generalised forces.

With q = (theta_1, theta_2), theta_3 = k1 theta_1 + k2 theta_2 and the kinetic energy
T = 1/2 J1 th1'^2 + 1/2 J2 th2'^2 + 1/2 J(th3) th3'^2 (rig README, thesis eq. 4.2, A.3.7),
Lagrange's equations (3.11) give Q_i = d/dt dT/dq_i' - dT/dq_i.  sympy derives them here;
the analysis computes Q_i as J_i q_i'' + k_i (J th3'' + 1/2 J' th3'^2).
"""

import numpy as np
import pytest
import sympy as sp

from hymac.analysis.split import analyse_arrangement
from hymac.drivetrain import Differential, coupling


def lagrange_forces():
    t = sp.symbols("t")
    J1, J2, k1, k2 = sp.symbols("J1 J2 k1 k2", positive=True)
    q1, q2 = sp.Function("q1")(t), sp.Function("q2")(t)
    Jf = sp.Function("J")
    th3 = k1 * q1 + k2 * q2
    T = (J1 * q1.diff(t) ** 2 + J2 * q2.diff(t) ** 2 + Jf(th3) * th3.diff(t) ** 2) / 2
    Q = [sp.simplify(T.diff(q.diff(t)).diff(t) - T.diff(q)) for q in (q1, q2)]
    return t, (J1, J2, k1, k2), (q1, q2), Jf, Q


def test_motor_torques_are_the_generalised_forces():
    t, (J1, J2, k1, k2), (q1, q2), Jf, Q = lagrange_forces()
    rng = np.random.default_rng(5)
    d = Differential(0.739285714285714, 0.533333333333333, annulus_inertia=0.029)
    c = coupling(d, 0.0062, 0.0012, "hybrid")
    # a crank motion with a known effective inertia J(th) = a + b cos(2 th)
    a_, b_ = 0.0062, 0.0021
    n, period = 64, 0.3
    ts = np.arange(n) * period / n
    w = 2 * np.pi / period
    th3 = w * ts + 0.3 * np.sin(w * ts)
    om3 = w + 0.3 * w * np.cos(w * ts)
    al3 = -0.3 * w * w * np.sin(w * ts)
    J = a_ + b_ * np.cos(2 * th3)
    dJ = -2 * b_ * np.sin(2 * th3)
    torque3 = J * al3 + 0.5 * dJ * om3 ** 2
    res = analyse_arrangement(c, ts, th3, om3, al3, torque3, period, 1.0)
    w1 = res.constant_speed
    s = sp.symbols("s")
    subs_J = {Jf: sp.Lambda(s, a_ + b_ * sp.cos(2 * s))}
    for i in rng.choice(n, 8, replace=False):
        # q1 = w1 t (constant speed), q2 from the split at sample i, as polynomials in t
        th2, om2, al2 = res.servo.angle[i], res.servo.speed[i], res.servo.acceleration[i]
        motion = {q1: w1 * t, q2: th2 + om2 * (t - ts[i]) + al2 * (t - ts[i]) ** 2 / 2}
        values = {J1: c.inertia_constant, J2: c.inertia_servo, k1: c.k_constant, k2: c.k_servo}
        for k, (Qk, req) in enumerate(zip(Q, (res.constant_speed_motor, res.servo))):
            expr = Qk.subs(subs_J).subs(motion).doit().subs(values).subs(t, ts[i])
            assert float(expr) == pytest.approx(req.torque[i], rel=1e-9, abs=1e-12)
