"""The dc and ac loops' stick with the state law's load feed-forward
(:func:`hymac.simulation.two_input_dc_kernel.stick_feed`): the amplifier (cascade) feeds the
holding force ``F_eq`` forward as ``-F_eq u_2 / n2``, as it feeds a side's force outside a
stick.  On the both-strokes drawing (:func:`~tests.linkage.two_input.helpers.both_strokes_drawing`)
the dc run sticks at the bottom dwell; its lift-off is where the constrained loop
(:func:`~tests.linkage.two_input.helpers.constrained_dc_stick`, numpy terms) puts it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hymac.config_two_input import parse_two_input
from hymac.io import read_bundled_toml
from hymac.simulation import two_input_ac_kernel as AK
from hymac.simulation import two_input_dc_kernel as K
from hymac.simulation.two_input_dc import dc_setup, simulate_two_input_dc
from hymac.simulation.two_input_load import STICK, fed_stick_force
from tests.linkage.two_input.helpers import both_strokes_drawing, constrained_dc_stick

#: The drawing run: 2 cycles, 1440 samples, 5760 RK4 steps a cycle.
RUN = dict(cycles=2, samples=1440, steps=5760)


@pytest.fixture(scope="module")
def drawing():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    m2, a = both_strokes_drawing(parse_two_input(data))
    runs = {n: simulate_two_input_dc(m2, a, energy_bound=False, **dict(RUN, steps=n))
            for n in (5760, 11520)}
    return m2, a, runs, dc_setup(m2, a, **RUN)


def _lift_off(r):
    """The end [s] of the run's last stick (the lift-off at ``F-``) and the stick."""
    k = r.load_switches.sticks[-1]
    ends = [e for e in r.load_switches.events if abs(e["time_s"] - k["end_s"]) < 1e-15]
    assert ends and ends[0]["kind"] == "stick ends (F-)"
    return k["end_s"], k


def _inside(r, k):
    t_rel = r.t - r.t[0]
    return np.nonzero((t_rel > k["start_s"] + 1e-9) & (t_rel < k["end_s"]))[0]


def _state(r, i):
    e = r.electrical
    return np.array([r.q1[i], r.q2[i], r.w1[i], r.w2[i], e["current1"][i], e["current2"][i]])


def test_the_dc_ram_lifts_off_where_the_constrained_loop_says(drawing):
    # From the first sample inside the stick the constrained dc loop (the holding force
    # from the bordered solve, fed forward through the amplifier) is integrated by DOP853
    # at 1e-12 to where the holding force reaches F- = +8 kN.  The kernel's lift-off agrees
    # within twice its step-halving change plus 1e-11 s for the reference (measured
    # 1.4e-12 s; change 4.9e-14 s).  With the former zero load term in the stick the
    # same reference lifts off 17.0 ms later (the former kernel: 0.3812 s, 17.9 ms after
    # the fed reference from its own stick, output error 0.83 mm; now 0.10 mm).
    m2, a, runs, st = drawing
    r = runs[5760]
    t_lift, k = _lift_off(r)
    change = abs(t_lift - _lift_off(runs[11520])[0])
    i0 = _inside(r, k)[0]
    t0, y0 = r.t[i0] - r.t[0], _state(r, i0)
    assert -8000.0 < constrained_dc_stick(st, y0)[1] < 8000.0     # the part holds the ram
    t_ref = {}
    for fed in (True, False):
        def reach(t, y, fed=fed):
            return constrained_dc_stick(st, y, fed)[1] - 8000.0
        reach.terminal = True
        sol = solve_ivp(lambda t, y: constrained_dc_stick(st, y, fed)[0], (t0, t0 + 0.1), y0,
                        method="DOP853", rtol=1e-12, atol=1e-12, events=reach)
        t_ref[fed] = float(sol.t_events[0][0])
    assert abs(t_lift - t_ref[True]) <= 2.0 * change + 1e-11, (t_lift, t_ref, change)
    assert t_ref[False] - t_ref[True] > 0.01          # the zero term's delay, resolved
    assert r.tracking_error < 2e-4


def test_in_a_dc_stick_the_amplifier_feeds_the_holding_force_forward(drawing):
    # the reported servo voltage in the stick is the amplifier's with -F u2 / n2 of the
    # bordered solve's holding force (to 1e-9 of the voltage limit's scale: numpy against
    # compiled terms); the stick holds the output to round-off, no leverage warning
    m2, a, runs, st = drawing
    r = runs[5760]
    _, k = _lift_off(r)
    inside = _inside(r, k)
    assert len(inside) > 50 and np.ptp(r.u[inside]) <= 1e-10
    _, breaks, cc, fc, *_ = st.args()
    d = a.linkage.output_derivatives(r.q1, r.q2)
    v_fed, v_zero = [], []
    for i in inside:
        y = _state(r, i)
        F = constrained_dc_stick(st, y)[1]
        v_fed.append(K.servo_voltage(*y[:4], st.p, breaks, cc, fc, -F * d.u2[i] / st.p[K.N2])[0])
        v_zero.append(K.servo_voltage(*y[:4], st.p, breaks, cc, fc, 0.0)[0])
    v2 = r.electrical["voltage2"][inside]
    scale = float(np.max(np.abs(v2)))
    np.testing.assert_allclose(v2, v_fed, rtol=0, atol=1e-9 * scale)
    assert float(np.max(np.abs(np.array(v_fed) - v_zero))) > 1e-3 * scale
    assert not [w for w in r.warnings if "leverage" in w]


def test_the_ac_sample_feeds_the_holding_force_forward_in_a_stick():
    # sample_load_ff in a stick region: -F u2 / n2 with F the force that holds u'' = 0 on
    # the sample's terms (bordered solve), the currents' torque unchanged by the held
    # voltages (zero where 1 / m_s <= 0, fed_stick_force's test: none of these states)
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    m2, a = both_strokes_drawing(parse_two_input(data))
    from hymac.drives.machine_drives import ConstantDrive, ServoDrive
    from hymac.simulation.two_input_ac import ac_setup
    st = ac_setup(m2, a, ServoDrive("cascade", "Siemens 1FK7105-2AC7"),
                  ConstantDrive("induction", "mains", "EX-IM 1.5 kW 4p (example)"),
                  cycles=1, samples=90, load_feedforward="state")
    p = st.p
    prm, _, _, _, _, lpos, lforce, stroke = st.args()
    rng = np.random.default_rng(12)
    n_fed = 0
    for _ in range(40):
        y = st.y0.copy()
        y[0] += rng.uniform(0, 2 * np.pi)
        y[1] += rng.normal(0, 0.3)
        y[6] += rng.normal(0, 5.0)
        reg = np.array([STICK, 0.0])
        tld = AK.sample_load_ff(y, p, prm, reg, False, lpos, lforce, stroke)
        a11, a12, a22, f1, f2, u, u1, u2, uvv = AK._stick_terms(y, p, prm, 3.0, -7.0)
        assert AK._stick_terms(y, p, prm) == (a11, a12, a22, f1, f2, u, u1, u2, uvv)
        x = np.linalg.solve(np.array([[a11, a12, -u1], [a12, a22, -u2], [u1, u2, 0.0]]),
                            np.array([f1, f2, -uvv]))
        ims = fed_stick_force(a11, a12, a22, f1, f2, u1, u2, uvv)[1]
        want = -x[2] * u2 / p[AK.D.N2] if ims > 0.0 else 0.0
        n_fed += ims > 0.0
        assert tld == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert n_fed > 0
