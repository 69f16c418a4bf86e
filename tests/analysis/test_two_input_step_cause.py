"""The servo torque's step warnings name their cause (audit 11, item 9c): the five-bar's
steps at t = 0 and 200 ms are its 49 N rise load switching on and off at the rise's ends
(``stroke = "rise"``, the output turns there), not "a knot of the motion" -- the
cycloidal rise and the modified-sine return end with zero acceleration, so the knots add
no step of their own."""

from dataclasses import replace
from pathlib import Path

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _steps(a):
    return [w for w in a.warnings if "servo torque (hybrid) steps" in w]


def test_the_five_bar_names_its_load_switching_at_the_stroke_ends():
    a = analyse_two_input(load_two_input(EXAMPLES / "five-bar.toml")).motions["lift"]
    steps = _steps(a)
    assert len(steps) == 2
    on, off = sorted(steps, key=lambda w: float(w.split("t = ")[1].split(" ms")[0]))
    assert on.startswith("at t = 0 ms (the rise stroke starts, the output turning at x = 0 mm: "
                         "the 49 N load switches on)")
    assert off.startswith("at t = 200 ms (the rise stroke ends, the output turning at x = 60 "
                          "mm: the 49 N load switches off)")
    assert not any("knot of the motion" in w for w in steps)
    # the steps are the load's: without it they vanish
    no_load = load_two_input(EXAMPLES / "five-bar.toml")
    spec = no_load.motions["lift"]
    bare = replace(no_load, motions={"lift": replace(spec, load=None)})
    assert not _steps(analyse_two_input(bare).motions["lift"])


def test_the_press_names_a_breakpoint_and_a_stroke_end():
    a = analyse_two_input(load_two_input(EXAMPLES / "seven-link-press.toml"))
    drawing = _steps(a.motions["drawing"])
    assert any("(the rise stroke ends, the output turning at x = 100 mm: the 8000 N load "
               "switches off)" in w for w in drawing)
    assert any("crosses a breakpoint of the load table" in w for w in _steps(a.motions["dwell_press"]))


def test_a_knot_without_a_load_stays_a_knot():
    # the thesis rig's R-R: no process load; its acceleration steps at 0 and 112 ms
    a = analyse_two_input(load_two_input(EXAMPLES / "thesis-rig.toml"), ["rr"]).motions["rr"]
    steps = _steps(a)
    assert steps and all("(a knot of the motion)" in w for w in steps)
