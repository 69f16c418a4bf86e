"""The torques figure of ``hymac two-input`` draws the motion's peaks, not the samples'
(:func:`hymac.report.two_input_figures.torques_and_powers`,
:mod:`hymac.report.exact_series`): every curve passes through the exact extremes and the
one-sided limits at the knots, so the largest value drawn is the peak the comparison table
prints (to round-off: the same numbers, scaled by the axis' unit), and the table's peaks
are marked where the motion has them."""

from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input, peak
from hymac.config_two_input import load_two_input
from hymac.report import two_input_figures as T
from hymac.report.exact_series import exact_series, peak_point
from hymac.results.extremes import Extreme, Jump, Range

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[2]
CASES = {"press": (ROOT / "examples" / "seven-link-press.toml", None, 120),
         "five-bar": (ROOT / "examples" / "five-bar.toml", None, 120),
         "path": (ROOT / "examples" / "five-bar-path.toml", None, 120),
         "thesis rig": (ROOT / "src" / "hymac" / "data" / "thesis-rig.toml", ["rr", "rrd"], 360)}
#: The comparison's figure of each panel's quantity.
TABLE = {"torque": "peak_torque_Nm", "power": "peak_power_W", "speed": "peak_speed_rad_s"}
LABELLED = {"servo (crank 2)": ("hybrid", "servo"),
            "two servos: servo 1 (same as the motor: no acceleration)": ("two_servo", "servo_1")}
CURVES = {**LABELLED, "constant-speed motor (crank 1)": ("hybrid", "constant_speed_motor")}


@pytest.fixture(scope="module", params=sorted(CASES))
def motions(request):
    path, names, points = CASES[request.param]
    return analyse_two_input(load_two_input(path), names, points=points).motions


def _curves(ax):
    return {ln.get_label(): ln for ln in ax.get_lines() if ln.get_label() in CURVES}


def test_the_drawn_peaks_are_the_tables(motions):
    import matplotlib.pyplot as plt
    for name, m in motions.items():
        fig = T.torques_and_powers(m)
        c = m.comparison()
        k = T.power_unit(max(peak(r, "power") for r in
                             (m.hybrid["servo"], m.hybrid["constant_speed_motor"],
                              m.two_servo["servo_1"])))[0]
        for ax, q in zip(fig.axes, ("torque", "power", "speed")):
            scale = k if q == "power" else 1.0
            lines = _curves(ax)
            assert set(lines) == set(CURVES), (name, q)
            for label, (arr, role) in CURVES.items():
                r = getattr(m, arr)[role]
                y = np.asarray(lines[label].get_ydata(), float) * scale
                # the largest magnitude drawn is the peak (the motion's, or the samples'
                # where the motion has none: then the samples are drawn unchanged)
                assert np.max(np.abs(y)) == pytest.approx(peak(r, q), rel=1e-12, abs=1e-300), \
                    (name, q, label)
                rng = r.range(q)
                if rng.obtained == "exact":        # both ends drawn, not only the peak
                    assert np.max(y) == pytest.approx(rng.max.value, rel=1e-12, abs=1e-300)
                    assert np.min(y) == pytest.approx(rng.min.value, rel=1e-12, abs=1e-300)
                if label in LABELLED:
                    table = c[arr][role][TABLE[q]]
                    assert np.max(np.abs(y)) == pytest.approx(table, rel=1e-12), (name, q)
            # one labelled marker a labelled drive, at its peak
            texts = [t.get_text() for t in ax.texts]
            for label, (arr, role) in LABELLED.items():
                pk = getattr(m, arr)[role].range(q).peak
                assert any(t.startswith(f"{pk.value / scale:.4g}") for t in texts), \
                    (name, q, texts)
            assert len(texts) == len(LABELLED)     # nothing else labelled: no clutter
        plt.close(fig)


def test_the_differentials_knot_is_drawn_as_two_limits():
    # the brief's case (NOTE9): the thesis rig's R-R motion, the hybrid servo's torque
    # steps at the 112 ms knot (the top dead centre), -2.382 -> -3.415 N m; the drawn
    # curve steps there vertically between both limits (left first) and reaches -3.415
    m = analyse_two_input(load_two_input(CASES["thesis rig"][0]), ["rr"]).motions["rr"]
    t, y = T.drive_series(m, "hybrid", "servo", "torque")
    r = m.hybrid["servo"]
    j, = [j for j in r.jumps if j.quantity.startswith("servo torque") and
          abs(j.time - 0.112) < 1e-9]
    at = np.flatnonzero(np.abs(t - j.time) <= 1e-12)
    assert list(y[at]) == [j.left, j.right]
    assert np.min(y) == r.range("torque").min.value == j.right
    assert -3.416 < j.right < -3.414                  # the table's 3.415 N m
    pk = peak_point(r.t, r.range("torque"), [j])
    assert (pk.side, pk.other, pk.time) == ("right", j.left, j.time)
    # the samples alone stop short of it (what the figure drew before)
    assert np.min(r.torque) > j.right + 0.05            # -3.36 N m (NOTE9)


def _range(lo, hi):
    return Range(min=lo, max=hi)


def test_exact_series_places_limits_and_extremes():
    t = np.arange(10) * 0.1                            # a period of 1 s, 10 samples
    v = np.sin(2 * np.pi * t)
    jumps = [Jump("q", 0.5, 3.0, -3.0, "-"), Jump("q", 0.0, 7.0, 5.0, "-")]
    rng = _range(Extreme(-3.0, 0.5, "exact", "right"), Extreme(7.0, 0.0, "exact", "left"))
    tt, yy = exact_series(t, v, rng, jumps)
    assert np.all(np.diff(tt) >= 0)
    assert tt[0] == 0.0 and yy[0] == 5.0              # the right limit at the start
    assert tt[-1] == 1.0 and yy[-1] == 7.0            # the left limit at the cycle's end
    at = np.flatnonzero(tt == 0.5)
    assert list(yy[at]) == [3.0, -3.0]                # left before right; no sample there
    # an interior extreme between samples is inserted at its time
    rng = _range(Extreme(-1.2, 0.77, "exact"), Extreme(1.1, 0.23, "exact"))
    tt, yy = exact_series(t, v, rng)
    assert yy[np.flatnonzero(tt == 0.23)] == [1.1] and yy[np.flatnonzero(tt == 0.77)] == [-1.2]
    assert tt.size == t.size + 3                      # the two extremes and the end
    # a sampled extreme is a sample: nothing inserted; an open cycle is not closed
    rng = _range(Extreme(-1.0, 0.7, "sampled", None, "10 points"), Extreme(1.0, 0.2, "sampled",
                                                                           None, "10 points"))
    tt, yy = exact_series(t, v, rng, closed=False)
    assert np.array_equal(tt, t) and np.array_equal(yy, v)
    # an open cycle is not closed with its first sample, but a left limit at t0 (the limit
    # at the cycle's end) is drawn at the end
    rng = _range(Extreme(-3.0, 0.5, "exact", "right"), Extreme(7.0, 0.0, "exact", "left"))
    tt, yy = exact_series(t, v, rng, jumps, closed=False)
    assert tt[-1] == 1.0 and yy[-1] == 7.0 and np.count_nonzero(tt == 1.0) == 1
    tt, yy = exact_series(t, v, closed=False)
    assert np.array_equal(tt, t)


def test_the_inputs_figure_draws_the_servo_crank_s_peak_speed(motions):
    # the inputs figure's servo crank speed passes through the motion's extremes: its
    # largest magnitude drawn is the table's peak servo speed over the servo's reduction
    # (the same number divided once: 1e-12 relative), marked there
    for name, m in motions.items():
        fig = T.input_motions(m)
        ax = fig.axes[1]
        red = [ln for ln in ax.get_lines() if ln.get_color() == "#d62728"
               and ln.get_linestyle() == "-"]
        y = np.asarray(red[0].get_ydata(), float)
        r = m.hybrid["servo"]
        n = m.chain.drives[("hybrid", "servo")][0] if m.chain is not None else 1.0
        assert np.max(np.abs(y)) == pytest.approx(peak(r, "speed") / n, rel=1e-12), name
        marks = [ln for ln in ax.get_lines() if ln.get_marker() == "o"
                 and len(ln.get_xdata()) and ln.get_label().startswith("_")]
        if r.range("speed").peak.obtained != "sampled":
            assert any(np.isclose(abs(float(ln.get_ydata()[0])), np.max(np.abs(y)),
                                  rtol=1e-12) for ln in marks), name
        import matplotlib.pyplot as plt
        plt.close(fig)


def test_the_servo_crank_s_peak_speed_is_a_root_of_its_acceleration():
    # independent of the analysis' Newton refinement: Brent's method on the servo
    # crank's acceleration (the speed's derivative) between the samples next to the rig's
    # R-R peak (11.21 rad/s at ~92 ms, an interior maximum), the speed there by the chain
    from scipy.optimize import brentq
    path, _, points = CASES["thesis rig"]
    m = analyse_two_input(load_two_input(path), ["rr"], points=points).motions["rr"]
    key = ("hybrid", "servo")
    n = m.chain.drives[key][0]
    e = m.hybrid["servo"].range("speed").max
    assert e.obtained == "exact" and e.side is None
    h = m.period / len(m.t)

    def acc(t):
        return float(m.chain.evaluate(np.array([t]))[(key, "acceleration")][0])
    root = brentq(acc, e.time - h, e.time + h, xtol=1e-15)
    ref = float(m.chain.evaluate(np.array([root]))[(key, "speed")][0])
    # at a smooth maximum a time off by dt moves the value by |w''| dt^2 / 2: nothing here
    assert e.value == pytest.approx(ref, rel=1e-13)
    t, y, _ = T.servo_crank_series(m, "speed")
    assert np.max(y) == pytest.approx(ref / n, rel=1e-13)
