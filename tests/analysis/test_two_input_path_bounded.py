"""Path mode's "bounded" extremes (:func:`hymac.analysis.two_input_path_exact.fit_errors`):
an extreme that lies inside a passage fit's core is the motion's only to within the fit's
estimated error, so it is reported ``"bounded"``, ``value +- bound``, the bound the fit's
error carried into the quantity (:func:`~hymac.analysis.two_input_path_exact.fit_bound`),
in the summary, on stdout, in the report and on the figure.

The case: the traced path of ``tests/linkage/two_input/path_reference.py`` (no spline: the
exact motion is the tracing one, ``q2 = q20 + A sin(q1 - q10)``, ``q1 = q10 + w1 t``) with
``q10 = 0.4``, ``q20 = 2.05``: the servo passes a dead centre (a rank loss of the path's
Jacobian) at 5.72 ms, and the servo's largest speed, ``n A w1`` at ``t = 0`` of the
tracing motion (6.37 ms of the analysis' clock), lies in that passage's core
(4.18 to 7.26 ms), as does the servo torque's maximum."""

from dataclasses import replace

import numpy as np
import pytest

from hymac.analysis.two_input import TwoInputResult, analyse_two_input
from hymac.analysis.two_input_obtained import bounded_peaks, comparison_obtained, obtained_note
from hymac.linkage.two_input.path import PathSpec
from hymac.results.extremes import Extreme
from tests.linkage.two_input.helpers import (PATH_PERIOD, PATH_W1, five_bar_path,
                                             traced_servo)
from tests.linkage.two_input.path_reference import TracedPath

W1 = PATH_W1
Q10, Q20, AMP = 0.4, 2.05, 0.1


@pytest.fixture(scope="module")
def traced():
    mach = five_bar_path()
    link = replace(mach.linkage, output_origin=0.0)
    spec = PathSpec("traced", TracedPath(link, Q10, Q20, AMP), PATH_PERIOD,
                    allow_branch_change=True)
    mach = replace(mach, paths={"traced": spec})
    return mach, link, analyse_two_input(mach, ["traced"], points=360)


def test_an_extreme_in_a_core_is_bounded_and_its_bound_holds(traced):
    mach, link, res = traced
    servo = res.motions["traced"].hybrid["servo"]
    # the exact tracing motion on 2^16 points of its own clock (t = 0 at q1 = q10)
    f, h, _ = traced_servo(mach, link, Q10, Q20, AMP)
    for q in ("speed", "torque"):
        e = servo.extremes[q].max
        assert e.obtained == "bounded" and e.bound > 0, q
        assert "core of the smooth fit" in e.sampling
        assert servo.extremes[q].obtained == "bounded"
        # the exact maximum: for the speed n A w1 in closed form; for the torque between
        # the largest of the dense samples and that plus the parabola's rise within half
        # a step, max|f''| (h/2)^2 / 2
        y = f[q]
        curv = np.max(np.abs(np.diff(np.concatenate([y[-1:], y, y[:1]]), 2))) / h ** 2
        lo, hi = np.max(y), np.max(y) + curv * (h / 2) ** 2 / 2
        if q == "speed":
            lo = hi = mach.servo_drive.reduction * AMP * W1
        # the motion's maximum lies in value +- bound (round-off of the reference: 1e-13)
        tol = 1e-13 * np.max(np.abs(y))
        assert e.value - e.bound - tol <= hi and lo <= e.value + e.bound + tol, (q, e, lo, hi)
        # and the bound is the fit's error, not a wide margin: well below 1e-8 of the peak
        assert e.bound < 1e-8 * abs(e.value), q
    # the speed's bound is the fit's speed error through the reduction (the speed is n w2)
    n = mach.servo_drive.reduction
    assert servo.extremes["speed"].max.bound == pytest.approx(
        n * float(servo.extremes["speed"].max.sampling.split("error ")[1].split(" rad/s")[0]),
        rel=0.05)
    # the other extremes (outside every core) keep their kind
    assert servo.extremes["speed"].min.obtained == "exact"
    assert servo.extremes["torque"].min.obtained == "exact"


def test_bounded_is_carried_to_summary_stdout_and_report(traced, tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    from hymac.results.figures import summary_schema
    mach, _, res = traced
    m = res.motions["traced"]
    s = TwoInputResult(mach, {"traced": m}).summary()
    jsonschema.validate(s, summary_schema())
    sp = s["motions"]["traced"]["arrangements"]["hybrid"]["servo"]["speed_rad_s"]
    assert sp["obtained"] == "bounded"
    assert sp["extremes"]["max"]["obtained"] == "bounded"
    assert sp["extremes"]["max"]["bound"] == m.hybrid["servo"].extremes["speed"].max.bound
    assert "bound" not in sp["extremes"]["min"]          # an exact one has none
    # the schema refuses a bounded extreme without its bound, and a bound on another kind
    bad = dict(sp["extremes"]["max"])
    del bad["bound"]
    sp["extremes"]["max"] = bad
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(s, summary_schema())
    # the comparison: the peak servo speed is bounded (the hybrid's and servo 2's), the
    # peak torque exact (its peak is the minimum, outside the core)
    ob = comparison_obtained(m)
    assert ob["peak_speed_rad_s"] == {"hybrid": "bounded", "two_servo": "bounded"}
    assert ob["peak_torque_Nm"] == {"hybrid": "exact", "two_servo": "exact"}
    (label, e, unit), = bounded_peaks(m)
    assert label == "peak servo speed (hybrid servo)" and unit == "rad/s"
    note = obtained_note(m)
    assert f"peak servo speed (hybrid servo) {e.value:.4g} +- {e.bound:.2g} rad/s" in note
    assert note.startswith("figures: all the motion's")
    # stdout: the note and the warning of the passage
    from hymac.cli.two_input import _table
    text = _table(res)
    assert note in text
    assert "the maximum of the servo speed (hybrid) lies in the fit's core" in text
    # the report: the obtained column and the note
    from hymac.report.two_input_page import write_two_input_report
    html = write_two_input_report(tmp_path, res).read_text()
    assert ">bounded<" in html and f"{e.value:.4g} +- {e.bound:.2g} rad/s" in html


def test_the_figure_labels_a_bounded_peak_with_its_bound(traced):
    from hymac.report import two_input_figures as Tf
    _, _, res = traced
    m = res.motions["traced"]
    fig = Tf.torques_and_powers(m)
    e = m.hybrid["servo"].extremes["speed"].max
    texts = [t.get_text() for t in fig.axes[2].texts]
    assert f"{e.value:.4g} ± {e.bound:.2g}" in texts
    labels = fig.legends[0].get_texts()
    assert any("± bound" in t.get_text() for t in labels)
    # and the drawn curve passes through the bounded peak
    line, = [ln for ln in fig.axes[2].get_lines() if ln.get_label() == "servo (crank 2)"]
    assert np.max(line.get_ydata()) == e.value


def test_an_extreme_says_bounded_only_with_a_bound():
    with pytest.raises(ValueError):
        Extreme(1.0, 0.0, "bounded")
    with pytest.raises(ValueError):
        Extreme(1.0, 0.0, "exact", bound=0.1)
    with pytest.raises(ValueError):
        Extreme(1.0, 0.0, "bounded", bound=float("nan"))
    e = Extreme(1.0, 0.0, "bounded", None, "a fit", 0.25)
    assert e.to_dict()["bound"] == 0.25 and "bound" not in Extreme(1.0, 0.0).to_dict()
    assert e.describe("N m") == "1 +- 0.25 N m"
