"""The closed-loop figure of ``hymac two-input --simulate`` (``simulation`` of
:mod:`hymac.report.two_input_figures`): every run's panels on one time axis, from the
last crank turn's start (the ac power-flow figure's convention), and every text inside
the figure (the ideal run's x label ran off its right edge)."""

from pathlib import Path

import numpy as np
import pytest

import hymac

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
plt = pytest.importorskip("matplotlib.pyplot")


def _inside(fig):
    """Every drawn artist (labels, titles, legend) lies inside the figure, to a pixel."""
    fig.canvas.draw()
    box = fig.get_tightbbox(fig.canvas.get_renderer())       # inches
    px = 1.0 / fig.dpi
    w, h = fig.get_size_inches()
    assert box.x0 >= -px and box.y0 >= -px and box.x1 <= w + px and box.y1 <= h + px, \
        (box, (w, h))


def _from_the_turn_start(fig, sim):
    """The shared x axis is ``[0, turn length]`` [ms] and every curve starts at 0."""
    pk = sim.peaks
    span = (0.0, (pk.end - pk.start) * 1e3)
    for ax in fig.axes:
        assert ax.get_xlim() == pytest.approx(span, rel=0, abs=1e-9)
        for line in ax.lines:
            x = np.asarray(line.get_xdata(), float)
            if x.size > 2:
                assert x[0] == pytest.approx(0.0, abs=1e-9)
    assert "from the last crank turn's start [ms]" in fig.axes[-1].get_xlabel()


def test_an_ac_run_s_axis_starts_at_its_turn_not_before_it():
    """Two ac cycles of the press: the induction motor's slip puts the crank ahead of the
    design period, so turn 2 begins before the last cycle does (the axis started at
    -32 ms on the bundled press, 3 cycles, where the power-flow figure starts at 0)."""
    from hymac.analysis.two_input import analyse_two_input
    from hymac.drives.machine_drives import ConstantDrive, ServoDrive
    from hymac.report.two_input_figures import simulation

    press = hymac.load_machine()
    s = hymac.simulate_machine(press, "drawing", drive="ac", cycles=2, points=64,
                               servo_drive=ServoDrive("cascade", "Siemens 1FK7105-2AC7"),
                               constant_drive=ConstantDrive("induction", "mains",
                                                            "EX-IM 1.5 kW 4p (example)"))
    assert s.peaks.turn == 2 and s.peaks.start < s.t[0]      # the case of the defect
    m = analyse_two_input(press, ["drawing"], points=64).motions["drawing"]
    fig = simulation(m, s)
    _from_the_turn_start(fig, s)
    # the printed peak's marker at its instant in the turn
    e = s.peaks.servo_torque.peak
    marks = [ln for ln in fig.axes[2].lines if len(ln.get_xdata()) == 1]
    assert marks and float(marks[0].get_xdata()[0]) == pytest.approx(
        (e.time - s.peaks.start) * 1e3, abs=1e-9)
    _inside(fig)
    plt.close(fig)


@pytest.mark.parametrize("drive", ["ideal", "dc"])
def test_the_five_bar_s_figure_keeps_its_labels_inside(drive):
    from hymac.analysis.two_input import analyse_two_input
    from hymac.report.two_input_figures import simulation

    machine = hymac.load_machine(EXAMPLES / "five-bar.toml")
    s = hymac.simulate_machine(machine, "lift", drive=drive, cycles=1, points=64)
    m = analyse_two_input(machine, ["lift"], points=64).motions["lift"]
    fig = simulation(m, s)
    _inside(fig)
    _from_the_turn_start(fig, s)
    plt.close(fig)
