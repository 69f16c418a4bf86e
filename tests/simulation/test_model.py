"""The equations of motion: numpy model vs an independent sympy (LagrangesMethod) derivation,
parameter validation, and the reductions of the thesis (4.4: uncoupled motors; ch. 7:
casing held still)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hymac.errors import InputError
from hymac.simulation import model as m
from hymac.simulation.symbolic import derive

from .sim_fixtures import (CONSTANT_MOTOR, G, J_C, L, M_A, M_B, R, RHO, SERVO_MOTOR, SLIDER_CRANK,
                           plant, slider_crank_kernel)

SYM = derive()


def _sym_params(p, offset=0.0, r=R, l=L, ma=M_A, mb=M_B, jc=J_C):
    return (p[m.K1], p[m.K2], p[m.J1], p[m.J2], r, l, offset, ma, mb, jc, p[m.TH30])


finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["hybrid", "reversed", "programmable"]),
       st.floats(-50, 50), st.floats(-50, 50), st.floats(-300, 300), st.floats(-300, 300),
       st.floats(-20, 20), st.floats(-20, 20), st.floats(-20, 20))
def test_accelerations_agree_with_sympy_lagrange(arr, q1, q2, u1, u2, t1, t2, t3):
    p = plant(arr).to_vector()
    th3 = p[m.K1] * q1 + p[m.K2] * q2 + p[m.TH30]
    J, dJ = slider_crank_kernel(th3, SLIDER_CRANK)
    a = m.accelerations(p, J, dJ, u1, u2, t1, t2, t3)
    b = SYM.accelerations(q1, q2, u1, u2, t1, t2, t3, _sym_params(p))
    scale = 1.0 + max(abs(b[0]), abs(b[1]))
    assert abs(a[0] - b[0]) <= 1e-11 * scale
    assert abs(a[1] - b[1]) <= 1e-11 * scale


def test_kinetic_energy_agrees_with_sympy():
    rng = np.random.default_rng(7)
    p = plant().to_vector()
    for _ in range(50):
        q1, q2, u1, u2 = rng.normal(size=4) * [20, 5, 150, 30]
        th3 = p[m.K1] * q1 + p[m.K2] * q2
        J, _ = slider_crank_kernel(th3, SLIDER_CRANK)
        y = np.zeros(m.N_STATE)
        y[[0, 1, 3, 4]] = q1, u1, q2, u2
        t_model = m.kinetic_energy(y, p, J)
        t_sym = float(SYM.energy_function(q1, q2, u1, u2, 0, 0, 0, *_sym_params(p)))
        assert t_model == pytest.approx(t_sym, rel=1e-12)


def test_offset_slider_crank_against_linkage_kernel():
    """With an offset slide the sympy energy (eq. A.3.8 with y) must match hymac.linkage's
    compiled kernel through the model: a check of the kernel interface, not of a fixture."""
    linkage = pytest.importorskip("hymac.linkage")
    sc = linkage.SliderCrank(0.06, 0.2, 0.02, linkage.LumpedInertia(M_A, M_B, J_C))
    fn, kp = sc.kernel()
    p = plant().to_vector()
    rng = np.random.default_rng(3)
    for _ in range(30):
        q1, q2, u1, u2, t1, t2, t3 = rng.normal(size=7) * [20, 5, 150, 30, 1, 1, 1]
        th3 = p[m.K1] * q1 + p[m.K2] * q2
        J, dJ = fn(th3, kp)
        a = m.accelerations(p, J, dJ, u1, u2, t1, t2, t3)
        b = SYM.accelerations(q1, q2, u1, u2, t1, t2, t3, _sym_params(p, offset=0.02))
        assert a == pytest.approx(b, rel=1e-10, abs=1e-9)


def test_casing_held_reduces_to_one_degree_of_freedom():
    """programmable: (J_s + rho^2 J) th2'' = Kt I - rho (1/2 J' (rho w2)^2 - tau) -- the
    1-DOF equation written out by hand."""
    pl = plant("programmable")
    p = pl.to_vector()
    rng = np.random.default_rng(11)
    for _ in range(20):
        q2, u2, tq, tau = rng.normal(size=4) * [5, 30, 2, 1]
        J, dJ = slider_crank_kernel(RHO * q2, SLIDER_CRANK)
        a1, a2 = m.accelerations(p, J, dJ, 0.0, u2, 0.0, tq, tau)
        expected = (tq + RHO * (tau - 0.5 * dJ * (RHO * u2) ** 2)) / (pl.inertia_servo + RHO ** 2 * J)
        assert a1 == 0.0
        assert a2 == pytest.approx(expected, rel=1e-13)


def test_uncoupled_motors_eq_4_21_4_23():
    """Zero linkage inertia and k = 0 coupling leaves J_m th1'' = Kt1 I1 (4.21)."""
    p = plant("constant").to_vector()
    a1, a2 = m.accelerations(p, 0.0, 0.0, 10.0, 0.0, 2.0, 0.0, 0.0)
    assert a1 == pytest.approx(2.0 / p[m.J1])
    assert a2 == 0.0


def test_rhs_armature_equations():
    p = plant(supply_voltage=171.0, proportional_gain=80.0, derivative_gain=3.0).to_vector()
    y = np.zeros(m.N_STATE)
    y[[1, 2, 3, 4, 5]] = 100.0, 3.0, 0.1, 5.0, -2.0
    d = m.rhs(y, p, 0.03, 0.001, 0.2, 4.0, 0.0)
    assert d[2] == pytest.approx((171.0 - 1.93 * 3.0 - 1.146 * 100.0) / 0.040)
    v2 = 80.0 * (0.2 - 0.1) + 3.0 * (4.0 - 5.0)
    assert d[5] == pytest.approx((v2 - 0.46 * -2.0 - 0.2435 * 5.0) / 1e-4)
    assert d[7] == pytest.approx(v2 * -2.0)
    assert d[8] == pytest.approx(1.93 * 9.0 + 0.46 * 4.0)


@pytest.mark.parametrize("kw, field", [
    (dict(viscous_servo=-1.0), "plant.viscous_servo"),
    (dict(coulomb_smoothing_speed=0.0), "plant.coulomb_smoothing_speed"),
    (dict(servo_voltage_limit=0.0), "plant.servo_voltage_limit"),
    (dict(servo_voltage_limit=float("nan")), "plant.servo_voltage_limit"),
    (dict(proportional_gain=float("nan")), "plant.proportional_gain"),
    (dict(inertia_servo=0.0), "plant.inertia_servo"),
])
def test_bad_parameters_raise_input_error(kw, field):
    with pytest.raises(InputError) as e:
        plant(**kw)
    assert e.value.field == field


def test_absent_motor_needs_zero_ratio_and_inductance_positive():
    with pytest.raises(InputError, match="absent motor"):
        plant("programmable", k_constant=0.1)
    from hymac.drives.dc_motor import DCMotor
    bad = DCMotor(0.46, 0.0, 0.2435, 0.244, 0.0012, name="servo_motor")
    with pytest.raises(InputError, match="inductance"):
        m.PlantParameters(0.1, 0.7, 0.01, 0.001, CONSTANT_MOTOR, bad)


def test_from_coupling_matches_local_table():
    arrangement = pytest.importorskip("hymac.drivetrain.arrangement")
    from hymac.drivetrain.differential import Differential
    d = Differential(RHO, G, 0.029)
    for name in ("hybrid", "programmable", "reversed", "constant"):
        c = arrangement.coupling(d, 0.0062, 0.0012, name)
        pa = m.PlantParameters.from_coupling(c, CONSTANT_MOTOR, SERVO_MOTOR)
        a, b = pa.to_vector(), plant(name).to_vector()
        np.testing.assert_allclose(a[:m.ETA], b[:m.ETA], rtol=1e-12)
        assert pa.differential_efficiency == 1.0 and pa.basic_ratio == RHO and pa.belt_ratio == G
        members = {"hybrid": ("servo", "constant"), "programmable": ("servo", None),
                   "reversed": ("constant", "servo"), "constant": (None, "constant")}[name]
        assert (pa.sleeve_motor, pa.casing_motor) == members
