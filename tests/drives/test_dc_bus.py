"""dc bus: hand-checked energies, energy closure with losses, separate vs shared bus."""

import numpy as np
import pytest

from hymac.drives.dc_bus import bus_cycle, compare_buses, electrical_power
from hymac.drives.pmsm import PMSM
from hymac.errors import InputError

N, T, P0 = 720, 0.3, 400.0
t = np.arange(N) * T / N
SINE = P0 * np.sin(2 * np.pi * t / T)
# rectangle sum of max(-P0 sin, 0) over the samples: P0 dt sum sin over the negative half
REGEN = P0 * (T / N) * np.sum(np.clip(-np.sin(2 * np.pi * t / T), 0, None))


def test_regeneration_of_a_sine_by_hand():
    assert REGEN == pytest.approx(P0 * T / np.pi, rel=1e-5)       # rectangle rule, O(1/N^2)
    big = bus_cycle(SINE, T, 1e-3, 540.0, 800.0)                  # E_cap = 174 J >> 38 J
    assert not big.needs_resistor and big.resistor_J == 0.0
    assert big.capacitor_swing_J == pytest.approx(REGEN, rel=1e-12)
    assert big.mains_J == pytest.approx(big.motoring_J - REGEN, rel=1e-12)
    v_max = np.sqrt(540.0 ** 2 + 2 * REGEN / 1e-3)
    assert big.voltage_max == pytest.approx(v_max) and big.voltage_min == pytest.approx(540.0)
    small = bus_cycle(SINE, T, 5e-5, 540.0, 600.0)                # E_cap = 1.71 J
    ecap = 0.5 * 5e-5 * (600 ** 2 - 540 ** 2)
    assert small.needs_resistor
    assert small.resistor_J == pytest.approx(REGEN - ecap, rel=1e-12)
    assert small.mains_J == pytest.approx(small.motoring_J - ecap, rel=1e-12)
    assert small.resistor_peak_W == pytest.approx(P0, rel=1e-4)
    assert small.voltage_max == pytest.approx(600.0)


def test_energy_closure_with_copper_and_iron_losses():
    m = PMSM(torque_constant=0.8, resistance=1.2, inductance=0.005, pole_pairs=3, inertia=1e-4,
             stall_torque=3.0, rated_torque=2.5, rated_speed=300.0, peak_torque=9.0,
             max_speed=600.0, bus_voltage=560.0)
    w = 250 * np.sin(2 * np.pi * t / T)
    torque = 4.0 * np.cos(2 * np.pi * t / T) + 0.5
    mech, cu, fe = torque * w, m.copper_loss(torque), m.speed_loss(w)
    p1 = electrical_power(mech, cu, fe)
    p2 = electrical_power(-0.8 * mech + 30.0, 0.2 * cu, 0.0)
    dt = T / N
    demand = (np.sum(mech + cu + fe) + np.sum(-0.8 * mech + 30.0 + 0.2 * cu)) * dt
    for cap in (2e-5, 1e-3):
        c = compare_buses([p1, p2], T, [cap, cap], 540.0, 700.0)
        for bus in [c.shared]:
            assert bus.mains_J == pytest.approx(demand + bus.resistor_J, rel=1e-12)
        sep_mains = sum(b.mains_J for b in c.separate)
        sep_res = sum(b.resistor_J for b in c.separate)
        assert sep_mains == pytest.approx(demand + sep_res, rel=1e-12)
        assert c.shared.resistor_J <= sep_res + 1e-12
        assert c.recirculated_J > 0


def test_shared_bus_recirculates_the_mirror_image():
    c = compare_buses([SINE, -SINE + 50.0], T, [1e-4, 1e-4], 540.0, 560.0)
    p = np.array([SINE, -SINE + 50.0])
    expect = np.sum(np.minimum(np.clip(-p, 0, None).sum(0), np.clip(p, 0, None).sum(0))) * T / N
    assert c.recirculated_J == pytest.approx(expect, rel=1e-14)
    # whenever one motor regenerates the other motors more (P0 |sin| + 50 > P0 |sin|), so
    # every joule regenerated recirculates
    assert c.regenerated_J[0] == pytest.approx(REGEN, rel=1e-12)
    assert c.recirculated_J == pytest.approx(c.regenerated_J.sum(), rel=1e-12)
    assert not c.shared.needs_resistor and c.shared.resistor_J == 0.0
    assert all(b.needs_resistor for b in c.separate)
    assert c.resistor_saving_J > 0


def test_a_motor_on_the_mains_shares_no_bus():
    # the second motor on the mains: no bus of its own, no shared bus, nothing recirculated
    # through a bus; the servo's bus is the one it has alone
    c = compare_buses([SINE, -SINE + 50.0], T, [1e-4, 1e-4], 540.0, 560.0,
                      on_drive=(True, False))
    alone = bus_cycle(SINE, T, 1e-4, 540.0, 560.0)
    assert c.shared is None and c.recirculated_J is None and c.resistor_saving_J is None
    assert c.separate[1] is None
    assert c.separate[0].resistor_J == alone.resistor_J and c.separate[0].needs_resistor
    assert c.regenerated_J[0] == pytest.approx(REGEN, rel=1e-12)    # energies still per motor


def test_bus_input_errors():
    with pytest.raises(InputError) as e:
        bus_cycle(SINE, T, 1e-3, 540.0, 500.0)
    assert e.value.field == "chopper_voltage"
    with pytest.raises(InputError):
        compare_buses([SINE], T, [1e-3, 1e-3], 540.0, 700.0)
