"""The two-input figures name every figure's unit in the project's style (audit 14: the
torques figure's title ended "servo 2 23" without a unit, and the input motions' axis read
"rad/s²" where the project writes "rad/s^2" in its tables, reports and messages)."""

import re
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from hymac.analysis.two_input import analyse_two_input  # noqa: E402
from hymac.config_two_input import load_two_input  # noqa: E402
from hymac.report import two_input_figures as T  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def lift():
    return analyse_two_input(load_two_input(EXAMPLES / "five-bar.toml"), ["lift"],
                             120).motions["lift"]


def test_every_power_in_the_torques_title_has_its_unit(lift):
    import matplotlib.pyplot as plt
    fig = T.torques_and_powers(lift)
    try:
        title = fig._suptitle.get_text()
    finally:
        plt.close(fig)
    figures = re.sub(r"servo [12]\b", "servo", title.split(":", 1)[1])
    numbers = re.findall(r"\d[\d.e+-]* ?(\S*)", figures)
    assert len(numbers) == 4 and all(u.rstrip(",)") in ("W", "kW", "MW") for u in numbers), \
        title
    assert re.search(r"servo 2 [\d.]+ k?W\)", title), title


def test_the_input_motions_write_the_acceleration_unit_as_the_project_does(lift):
    import matplotlib.pyplot as plt
    fig = T.input_motions(lift)
    try:
        labels = [ax.get_ylabel() for ax in fig.axes]
    finally:
        plt.close(fig)
    assert any("[rad/s^2]" in s for s in labels) and not any("²" in s for s in labels)
