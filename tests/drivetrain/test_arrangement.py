"""Arrangements of the two motors (thesis 1.2, 7.4, 9.2(iii))."""

import math

import pytest

from hymac.analysis.split import ideal_constant_speed
from hymac.drivetrain import ARRANGEMENTS, Differential, coupling
from hymac.errors import InputError

D = Differential(828 / 1120, 1 / 1.875, annulus_inertia=0.029)
JM, JS = 0.0062, 0.0012


def test_hybrid_is_eq_4_5_with_reflected_annulus():
    c = coupling(D, JM, JS, "hybrid")
    assert c.k_constant == pytest.approx((1 - D.basic_ratio) * D.belt_ratio)
    assert c.k_servo == pytest.approx(D.basic_ratio)
    assert c.inertia_constant == pytest.approx(JM + 0.029 * D.belt_ratio ** 2)   # eq. (4.2)
    assert c.inertia_servo == JS


def test_reversed_swaps_the_members():
    h, r = coupling(D, JM, JS, "hybrid"), coupling(D, JM, JS, "reversed")
    assert (r.k_constant, r.k_servo) == pytest.approx((h.k_servo, h.k_constant))
    assert r.inertia_servo == pytest.approx(JS + 0.029 * D.belt_ratio ** 2)
    assert r.servo_member == "casing" and r.constant_member == "sleeve"


def test_programmable_and_constant_have_one_motor():
    p, c = coupling(D, JM, JS, "programmable"), coupling(D, JM, JS, "constant")
    assert not p.constant_present and p.servo_present and p.k_constant == 0.0
    assert c.constant_present and not c.servo_present and c.k_servo == 0.0


def test_ideal_constant_motor_speeds_of_the_rig_readme():
    # reference README: w1 = 2 pi / (period (1 - rho) g) = 150.6 rad/s (300 ms), 75.3 rad/s (600 ms)
    c = coupling(D, JM, JS, "hybrid")
    assert ideal_constant_speed(c, 1.0, 0.300) == pytest.approx(150.6, abs=0.05)
    assert ideal_constant_speed(c, 1.0, 0.600) == pytest.approx(75.3, abs=0.05)
    # about 1500 rpm and 750 rpm (thesis 2.3.1, 2.3.2)
    assert ideal_constant_speed(c, 1.0, 0.300) * 60 / (2 * math.pi) == pytest.approx(1438, abs=1)


def test_unknown_arrangement():
    with pytest.raises(InputError, match="arrangement"):
        coupling(D, JM, JS, "hybird")
    assert set(ARRANGEMENTS) == {"hybrid", "programmable", "reversed", "constant"}
