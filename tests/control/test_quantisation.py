"""Encoders, DAC, ADC and velocity by position counting (thesis 5.2.3, 5.3, 6.4.2)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hymac.control.quantisation import (ADC, DAC, Encoder, Potentiometer, counting_velocity,
                                        counting_velocity_resolution)
from hymac.errors import InputError


def test_encoder_resolution_and_counts():
    e = Encoder(10000)
    assert math.degrees(e.resolution) == pytest.approx(0.036)      # 5.2.3
    assert e.count(0.0) == 0
    assert e.count(e.resolution * 0.999) == 0
    assert e.count(e.resolution * 5) == 5                              # exact multiples
    assert e.count(-0.5 * e.resolution) == -1                          # floor, not truncation
    assert e.count(2 * math.pi) == 10000
    assert list(e.count(np.array([0.0, 1.0]))) == [0, 1591]


@settings(max_examples=60, deadline=None)
@given(st.floats(-50.0, 50.0))
def test_encoder_error_below_one_count(angle):
    e = Encoder(10000)
    err = angle - float(e.to_angle(e.count(angle)))
    assert -1e-9 <= err < e.resolution * (1 + 1e-6)


def test_dac_codes_rounding_and_saturation():
    d = DAC(12, -10.0, 10.0)
    assert d.codes == 4096
    assert d.lsb == pytest.approx(20.0 / 4095)
    assert d.convert(12.0) == pytest.approx(10.0) and d.saturated(12.0)
    assert d.convert(-30.0) == pytest.approx(-10.0) and d.saturated(-30.0)
    assert not d.saturated(9.999)
    assert d.code(-10.0) == 0 and d.code(10.0) == 4095
    v = np.linspace(-9.9, 9.9, 1001)
    assert np.max(np.abs(d.convert(v) - v)) <= 0.5 * d.lsb + 1e-12
    assert np.all(np.diff(d.convert(v)) >= 0)                          # monotone
    coarse = DAC(8, -5.0, 5.0)                                         # 8 bits: 256 codes (5.2.3)
    assert coarse.codes == 256 and coarse.lsb == pytest.approx(10.0 / 255)


@settings(max_examples=60, deadline=None)
@given(st.floats(-100.0, 100.0))
def test_dac_output_in_range_and_on_a_code(v):
    d = DAC()
    out = float(d.convert(v))
    assert -10.0 - 1e-12 <= out <= 10.0 + 1e-12
    k = (out - d.low) / d.lsb
    assert abs(k - round(k)) < 1e-9
    if -10.0 <= v <= 10.0:
        assert abs(out - v) <= 0.5 * d.lsb + 1e-12


def test_adc_and_potentiometer():
    a = ADC(12, 0.0, 10.0)
    pot = Potentiometer(0.12)
    assert a.code(pot.voltage(0.0)) == 0
    assert a.code(pot.voltage(0.12)) == 4095                           # clipped at full scale
    x = np.linspace(0.0, 0.1199, 500)
    back = pot.displacement(a.voltage(a.code(pot.voltage(x))))
    assert np.max(np.abs(back - x)) <= 0.5 * 0.12 / 4096 + 1e-12      # half an ADC step
    assert a.code(-1.0) == 0 and a.code(20.0) == 4095


def test_counting_velocity_eq_6_15_and_resolution_6_16():
    R, tc = 10000, 0.5e-3
    assert counting_velocity_resolution(R, tc) == pytest.approx(2 * math.pi / 5.0)   # 1.257 rad/s
    assert counting_velocity_resolution(R, 0.3 / 288) == pytest.approx(0.6032, abs=1e-4)
    e = Encoder(R)
    w = 37.3                                                           # rad/s
    t = np.arange(200) * tc
    n = e.count(w * t)
    v = counting_velocity(n, R, tc)
    assert np.mean(v) == pytest.approx(w, rel=2e-3)
    # each reading is a whole number of resolution steps, within one step of the truth
    res = counting_velocity_resolution(R, tc)
    assert np.allclose(v / res, np.rint(v / res))
    assert np.max(np.abs(v - w)) < res


@pytest.mark.parametrize("call, match", [
    (lambda: Encoder(0), "counts_per_rev"),
    (lambda: DAC(0), "bits"),
    (lambda: DAC(12, 5.0, -5.0), "must exceed"),
    (lambda: ADC(40), "bits"),
    (lambda: Potentiometer(0.0), "stroke"),
    (lambda: counting_velocity([1], 10000, 1e-3), "at least 2"),
    (lambda: counting_velocity_resolution(10000, 0.0), "cycle_time"),
    (lambda: DAC().code(float("nan")), "finite"),
    (lambda: Encoder(100).count(float("inf")), "finite"),
])
def test_bad_input(call, match):
    with pytest.raises(InputError, match=match):
        call()
