"""Command motion tuning (thesis 5.5, eq. 5.1), its pause, the robust law and the
frequency-domain prediction."""

import numpy as np
import pytest

from hymac.control.tuning import LearningLaw, design_robust_law, learning_factor, tune
from hymac.errors import InputError

N = 288


def circulant_plant(P_bins, disturbance=None):
    """A cycle-periodic linear loop R = P C + d, P given at the DFT bins."""
    d = np.zeros(N) if disturbance is None else disturbance

    def run(c):
        return np.fft.irfft(np.fft.rfft(np.asarray(c, float)) * P_bins, n=N) + d
    return run


def bins():
    return 2 * np.pi * np.arange(N // 2 + 1) / N


def nominal():
    i = np.arange(N)
    return np.rint(1000 * (1 - np.cos(2 * np.pi * i / N)) + 80 * np.sin(6 * np.pi * i / N))


def test_update_is_eq_5_1():
    law = LearningLaw(gain=0.5)
    assert law.plain
    d = law.update(np.zeros(5), np.array([4.0, -3, 0, 1, 2]))
    assert d == pytest.approx([2.0, -1.5, 0, 0.5, 1.0])


def test_binary_shift_as_the_assembly_program():
    law = LearningLaw(gain=0.25, integer_shift=True)
    d = law.update(np.zeros(4, dtype=np.int64), np.array([9, -9, 3, -1]))
    assert d.dtype == np.int64
    assert d.tolist() == [2, -3, 0, -1]        # arithmetic right shift by 2 (floor)
    with pytest.raises(InputError, match="binary shift"):
        LearningLaw(gain=0.3, integer_shift=True)


def test_q_filter_is_zero_phase():
    law = LearningLaw(gain=1.0, q_cutoff=20.0, q_order=2)
    i = np.arange(N)
    low = np.sin(2 * np.pi * 3 * i / N)
    high = np.sin(2 * np.pi * 60 * i / N)
    out = law.update(np.zeros(N), low + high)
    q3, q60 = 1 / (1 + (3 / 20) ** 4), 1 / (1 + 3 ** 4)
    assert out == pytest.approx(q3 * low + q60 * high, abs=1e-12)   # scaled, not shifted
    lead = LearningLaw(gain=1.0, lead=5).update(np.zeros(N), low)
    assert lead == pytest.approx(np.roll(low, -5))


def test_converges_where_it_must():
    # a loop with a real, positive response 0 < P <= 1 (zero-phase lag): |1 - G P| < 1
    w = bins()
    P = 1.0 / (1.0 + (w / 0.05) ** 2)
    law = LearningLaw(gain=1.0)
    assert np.max(learning_factor(P, law, N)) < 1.0
    res = tune(circulant_plant(P), nominal(), law, cycles=40, pause=False)
    assert res.peak_error[0] > 50
    assert res.peak_error[-1] < 1.0
    assert np.all(np.diff(res.rms_error) <= 1e-6 + 0.5)      # falls (rounding to counts aside)


def test_divergence_predicted_and_seen():
    # a pure delay of 3 samples: |1 - G e^{-3jw}| > 1 for 3w > pi/3 -> plain learning diverges
    w = bins()
    P = np.exp(-3j * w) / (1.0 + (w / 1.5) ** 2) ** 0.5
    plain = LearningLaw(gain=1.0)
    f = learning_factor(P, plain, N)
    assert np.max(f) > 1.0
    rng = np.random.default_rng(1)
    run = circulant_plant(P, disturbance=rng.normal(0, 0.5, N))   # measurement noise seeds it
    res = tune(run, nominal(), plain, cycles=60, pause=False)
    k_best = int(np.argmin(res.peak_error))
    assert res.peak_error[-1] > 3 * res.peak_error[k_best]
    # the pause keeps the best cycle's command
    paused = tune(run, nominal(), plain, cycles=60, pause=True, patience=3)
    assert paused.paused_at_cycle is not None
    # a repeatable loop run with the kept command repeats the best cycle exactly
    assert paused.peak_error[-20:] == pytest.approx(paused.peak_error[paused.paused_at_cycle - 1])
    assert paused.paused_at_cycle == 1 + int(np.argmin(paused.peak_error[:paused.paused_at_cycle + 3]))
    # the robust law for the same loop converges
    robust = design_robust_law(P, N, gain=0.5)
    assert robust.lead >= 1 and robust.q_cutoff is not None
    assert np.max(learning_factor(P, robust, N)) <= 0.98 + 1e-12
    r = tune(run, nominal(), robust, cycles=60, pause=False)
    assert r.peak_error[-1] < 0.5 * r.peak_error[0]
    assert r.peak_error[-1] < 1.5 * np.min(r.peak_error) + 2


def test_learning_factor_is_the_per_harmonic_growth():
    # the lifted matrix of a periodic loop is circulant: the predicted factor is exact
    w = bins()
    P = 0.9 * np.exp(-2j * w) / (1 + 1j * w / 0.5)
    law = LearningLaw(gain=0.5, lead=1, q_cutoff=30.0)
    run = circulant_plant(P)
    delta = np.random.default_rng(2).normal(0, 10, N)
    e = -run(delta)                               # error change caused by delta (C^N = 0)
    new = law.update(delta, e)
    ratio = np.abs(np.fft.rfft(new)) / np.abs(np.fft.rfft(delta))
    # (the Nyquist bin of a real signal cannot carry a complex response: left out)
    assert ratio[:-1] == pytest.approx(learning_factor(P, law, N)[:-1], rel=1e-9)


def test_robust_law_impossible():
    P = -np.ones(N // 2 + 1, dtype=complex)      # anti-phase everywhere: nothing helps
    with pytest.raises(InputError, match="no lead"):
        design_robust_law(P, N, gain=0.5, max_lead=4)


@pytest.mark.parametrize("call, match", [
    (lambda: LearningLaw(gain=0.0), "gain"),
    (lambda: LearningLaw(gain=2.5), "<= 2"),
    (lambda: LearningLaw(lead=-1), "lead"),
    (lambda: LearningLaw(q_cutoff=-3.0), "q_cutoff"),
    (lambda: tune(lambda c: c, np.ones(8), LearningLaw(), cycles=0), "cycles"),
    (lambda: tune(lambda c: c[:4], np.ones(8), LearningLaw(), cycles=2), "run_cycle"),
    (lambda: tune(lambda c: c * np.nan, np.ones(8), LearningLaw(), cycles=2), "run_cycle"),
    (lambda: learning_factor(np.ones(3), LearningLaw(), N), "bins"),
])
def test_bad_input(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_rig_prediction_and_behaviour():
    """On the sampled rig loop (R-R, 40 ppr, 2 kHz): eq. (5.1) with G = 1 first falls, then
    grows again (the thesis saw oscillation from about the 20th cycle) -- as the linearised
    loop predicts -- while the robust law keeps falling."""
    from hymac.config import load_rig
    from hymac.control.api import tuning_study
    st = tuning_study(load_rig(), "rr", gains=(1.0,), cycles=40)
    plain = st.results["G=1 never paused"]
    paused = st.results["G=1"]
    robust = next(v for k, v in st.results.items() if k.startswith("robust"))
    assert np.max(st.factors["G=1"]) > 1.0
    assert np.max(next(v for k, v in st.factors.items() if k.startswith("robust"))) < 1.0
    k = int(np.argmin(plain.peak_error))
    assert plain.peak_error[k] < 0.5 * plain.peak_error[0]           # tuning helps first
    assert plain.peak_error[-1] > 1.3 * plain.peak_error[k]          # then diverges
    assert 5 <= paused.paused_at_cycle <= 25
    assert robust.peak_error[-1] < plain.peak_error[k]
    assert robust.peak_error[-1] < 0.2 * robust.peak_error[0]
    s = st.summary()
    assert len(s["peak_error_counts"]) == 40 and s["paused_at_cycle"] == paused.paused_at_cycle


def test_linearised_loop_matches_the_sampled_loop():
    """The frequency-domain check rests on P; measured on the sampled rig loop (multisine on
    the command) it agrees with the linearised model where the response is above the
    encoder's count."""
    from hymac.config import load_rig
    from hymac.control.api import tuning_study
    st = tuning_study(load_rig(), "rr", gains=(1.0,), cycles=2, robust=False, unpaused=False)
    idf = st.identified
    keep = idf["harmonics"] <= 14
    m, p = idf["measured"][keep], idf["predicted"][keep]
    assert np.abs(m) == pytest.approx(np.abs(p), rel=0.15)
    dphi = np.degrees(np.angle(m / p))
    assert np.all(np.abs(dphi) < 10.0)
    assert "loop_response_check" in st.summary()


def test_identification_on_a_known_loop():
    from hymac.control.linearised import identify_response
    w = bins()
    P = 0.8 * np.exp(-1j * w * 2) / (1 + 1j * w / 0.2)
    run = circulant_plant(P)
    h = np.array([1, 4, 9, 30])
    got = identify_response(run, nominal(), h, amplitude=200.0, repeats=1)
    assert got == pytest.approx(P[h], rel=0.02, abs=2e-3)
    with pytest.raises(InputError, match="harmonics"):
        identify_response(run, nominal(), [0, 3])


def test_higher_loop_gain_diverges_sooner():
    """5.5.1: "When the same algorithm is tried with higher system gains, this happened
    quicker" -- the predicted growth per cycle of eq. (5.1) rises with Kg2."""
    from hymac.analysis.analyse import analyse_motion
    from hymac.config import load_rig
    from hymac.control.api import rig_plant
    from hymac.control.linearised import effective_servo_inertia, harmonic_response
    rig = load_rig()
    ma = analyse_motion(rig, rig.motions["rr"], arrangements=["hybrid"], points=360, step_study=False)
    pv = rig_plant(rig, "rr").to_vector()
    J = effective_servo_inertia(pv, float(np.mean(ma.inertia)))
    growth = []
    for kg in (80.0, 160.0, 320.0):
        P = harmonic_response(N, 0.3 / 287.67, plant_vector=pv, inertia=J, Kg2=kg, Kv2=3.0,
                              poll_interval=0.5e-3)
        growth.append(float(np.max(learning_factor(P, LearningLaw(gain=1.0), N))))
    assert 1.0 < growth[0] < growth[1] < growth[2]
