"""The differential: kinematics, torque distribution, power flow, losses (thesis 6.3)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.drivetrain.differential import (Differential, crank_speed,
                                           crank_torque_from_input_torques, member_torques,
                                           power_loss, sleeve_speed, overall_efficiency)
from hymac.errors import InputError

RHO = 828 / 1120          # thesis 4.3.1, eq. (4.5)
G = 1 / 1.875


def test_basic_ratio_from_tooth_counts():
    # thesis 1.2.2: rho = Ab/aB; eq. (4.5): rho = 828/1120
    assert Differential.from_teeth(828, 1, 1120, 1).basic_ratio == pytest.approx(RHO, rel=1e-15)
    assert Differential.from_teeth(36, 23, 28, 40).basic_ratio == pytest.approx(36 * 23 / (28 * 40))


def test_gear_reductions_of_section_9_2():
    # thesis 9.2(iii): 1/rho "nearly 1.3528", 1/((1-rho) g) "nearly 7.1898", ratio "nearly 5.3".
    # The thesis rounded 1 - rho to 0.2608 (2.3.2 prints 0.260); exact values differ by < 3e-4.
    d = Differential(RHO, G)
    assert d.servo_reduction == pytest.approx(1.3528, rel=2e-4)
    assert d.casing_reduction == pytest.approx(7.1898, rel=5e-4)
    assert d.casing_reduction / d.servo_reduction == pytest.approx(5.3, rel=0.01)


def test_kinematics_round_trip():
    w_c, w_3 = 20.0, 15.0
    w_s = sleeve_speed(w_3, w_c, RHO)
    assert crank_speed(w_c, w_s, RHO) == pytest.approx(w_3)
    assert crank_speed(0.0, 1.0, RHO) == pytest.approx(RHO)          # casing held: ratio rho
    assert crank_speed(1.0, 0.0, RHO) == pytest.approx(1 - RHO)      # sleeve held: 1 - rho


@settings(max_examples=200, deadline=None)
@given(t3=st.floats(-50, 50), w_c=st.floats(-300, 300), w_s=st.floats(-300, 300),
       rho=st.floats(0.05, 0.95))
def test_lossless_power_balance(t3, w_c, w_s, rho):
    # eq. (6.2), (6.3): T_c + T_s + T_3 = 0 and sum of powers = 0 without losses
    t_c, t_s = member_torques(t3, w_c, w_s, rho)
    w_3 = crank_speed(w_c, w_s, rho)
    assert t_c + t_s - t3 == pytest.approx(0.0, abs=1e-12)
    assert power_loss(t_c, t_s, -t3, w_c, w_s, w_3) == pytest.approx(0.0, abs=1e-9 * (1 + abs(t3) * 300))


def test_lossless_torque_distribution_eq_6_4():
    t_c, t_s = member_torques(10.0, 5.0, 7.0, RHO)
    assert t_s == pytest.approx(RHO * 10.0)            # -T3 = T2 / rho
    assert t_c == pytest.approx((1 - RHO) * 10.0)      # -T3 = T_casing / (1 - rho)


@settings(max_examples=200, deadline=None)
@given(t3=st.floats(-50, 50).filter(lambda v: abs(v) > 1e-6), w_c=st.floats(-300, 300),
       w_s=st.floats(-300, 300), eta=st.floats(0.5, 0.999))
def test_loss_is_one_minus_eta_of_rolling_input_power(t3, w_c, w_s, eta):
    t_c, t_s = member_torques(t3, w_c, w_s, RHO, eta)
    w_3 = crank_speed(w_c, w_s, RHO)
    loss = power_loss(t_c, t_s, -t3, w_c, w_s, w_3)
    rolling_sleeve = t_s * (w_s - w_c)
    rolling_shaft = -t3 * (w_3 - w_c)
    rolling_input = max(rolling_sleeve, rolling_shaft)
    assert loss >= -1e-9
    assert loss == pytest.approx((1 - eta) * rolling_input, rel=1e-9, abs=1e-9)


def test_casing_held_single_input_efficiency():
    # casing still: the sleeve drives the shaft through an ordinary gear of efficiency eta
    eta = 0.9
    t_c, t_s = member_torques(10.0, 0.0, 100.0, RHO, eta)
    p_in = t_s * 100.0
    p_out = 10.0 * RHO * 100.0
    assert p_out / p_in == pytest.approx(eta)


def test_ratio_form_eq_6_7_agrees_with_equilibrium_and_masks_dwell():
    w1 = np.array([150.0, 150.0, 150.0])
    w3 = np.array([20.0, 5.0, 0.0])
    w2 = (w3 - (1 - RHO) * G * w1) / RHO
    t3 = np.array([3.0, -2.0, 1.5])
    t_c, t_s = member_torques(t3, G * w1, w2, RHO)
    t1 = G * t_c                                      # casing torque reflected to the motor
    minus_t3, valid = crank_torque_from_input_torques(t1, t_s, w1, w2, RHO, G)
    assert valid.tolist() == [True, True, False]      # thesis 6.3.3: 0/0 at the dwell
    assert minus_t3[:2] == pytest.approx(t3[:2])
    assert minus_t3[2] == 0.0 and np.all(np.isfinite(minus_t3))


def test_overall_efficiency_eq_6_14():
    assert overall_efficiency(100.0, 50.0, 15.0) == pytest.approx(0.9)
    with pytest.raises(InputError, match="power_in"):
        overall_efficiency(-10.0, 5.0, 1.0)


@pytest.mark.parametrize("kwargs, field", [
    (dict(basic_ratio=1.0), "basic_ratio"),
    (dict(basic_ratio=0.0), "basic_ratio"),
    (dict(basic_ratio=math.nan), "basic_ratio"),
    (dict(basic_ratio=0.7, belt_ratio=-1.0), "belt_ratio"),
    (dict(basic_ratio=0.7, annulus_inertia=-0.01), "annulus_inertia"),
    (dict(basic_ratio=0.7, efficiency=1.2), "efficiency"),
    (dict(basic_ratio=0.7, efficiency=0.0), "efficiency"),
])
def test_bad_differential_parameters(kwargs, field):
    with pytest.raises(InputError, match=f"differential.{field}"):
        Differential(**kwargs)


def test_bad_tooth_count():
    with pytest.raises(InputError, match="teeth.a"):
        Differential.from_teeth(30, 20, 0, 40)
