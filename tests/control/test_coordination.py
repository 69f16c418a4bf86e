"""Coordination of the master and the servo (thesis 5.2.2)."""

import pytest

from hymac.config import load_rig
from hymac.control.coordination import (coordinate, master_revolutions_per_cycle,
                                        ppr_for_samples, samples_for_sample_time,
                                        whole_cycle_ppr)
from hymac.errors import InputError

RIG = load_rig()
REVS = master_revolutions_per_cycle(RIG.differential.basic_ratio, RIG.differential.belt_ratio)


def test_master_revolutions_per_cycle():
    # rho = 828/1120, g = 1/1.875: one crank turn is 525/73 = 7.19 master revolutions
    assert REVS == pytest.approx(525 / 73, rel=1e-12)
    assert master_revolutions_per_cycle(0.5, 0.5, crank_revolutions=2.0) == pytest.approx(8.0)


def test_thesis_40_ppr_gives_288_samples():
    rr = coordinate(40, 0.300, REVS)
    assert rr.pulses_per_cycle == pytest.approx(287.67, abs=0.005)
    assert rr.samples_per_cycle == 288
    # thesis: "a sampling time of 1.041 ms for 300 ms overall cycle time"
    assert 1.041e-3 <= rr.sample_time < 1.042e-3
    # 600 ms / 288 = 2.083 ms (the thesis prints 2.04 ms, see the reference notes)
    rdr = coordinate(40, 0.600, REVS)
    assert rdr.samples_per_cycle == 288
    assert rdr.sample_time == pytest.approx(2.0833e-3, abs=1e-7)


def test_thesis_100_samples_need_14_ppr():
    # "the bandwidth criterion dictates 3 ms ... 100 data points ... 14 ppr"
    assert samples_for_sample_time(0.300, 0.003) == 100
    assert ppr_for_samples(100, REVS) == 14
    assert coordinate(14, 0.300, REVS).samples_per_cycle == 101   # 14 x 7.19 = 100.7


def test_drift_warning_and_whole_encoders():
    c = coordinate(40, 0.300, REVS)
    assert not c.whole
    assert c.drift_per_cycle == pytest.approx(288 - 21000 / 73)
    assert len(c.warnings) == 1 and "drifts in phase" in c.warnings[0] and "73" in c.warnings[0]
    assert whole_cycle_ppr(REVS) == 73
    for ppr in (73, 146):
        w = coordinate(ppr, 0.300, REVS)
        assert w.whole and w.warnings == () and w.samples_per_cycle == ppr * 525 // 73
    s = c.summary()
    assert s["master_ppr"] == 40 and s["samples_per_cycle"] == 288
    assert s["sample_time_s"] == pytest.approx(0.3 / 288)


def test_inverse_round_trip():
    for samples in (50, 100, 288, 1000):
        ppr = ppr_for_samples(samples, REVS)
        assert coordinate(ppr, 0.3, REVS).pulses_per_cycle >= samples
        assert (ppr - 1) * REVS < samples


@pytest.mark.parametrize("call, match", [
    (lambda: coordinate(0, 0.3, REVS), "master_ppr"),
    (lambda: coordinate(40.5, 0.3, REVS), "master_ppr"),
    (lambda: coordinate(40, -0.3, REVS), "period"),
    (lambda: master_revolutions_per_cycle(1.2, 0.5), "basic_ratio"),
    (lambda: master_revolutions_per_cycle(0.7, 0.0), "belt_ratio"),
    (lambda: ppr_for_samples(0, REVS), "samples"),
    (lambda: samples_for_sample_time(0.3, 0.0), "sample_time"),
    (lambda: whole_cycle_ppr(2 ** 0.5, max_ppr=100), "divides the cycle"),
])
def test_bad_input(call, match):
    with pytest.raises(InputError, match=match):
        call()
