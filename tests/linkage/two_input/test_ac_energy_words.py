"""One word, one quantity (session 14's audit, finding 7), and the load's engagement at the
crank's phase on an ac mains run (finding 2), on the smallest ac case: the five-bar, 2
cycles, the induction motor on the mains (its crank turns in 461 ms, not 500 ms).

The run's printed line said "servo energy 1.395 J motoring / 1.348 J regenerated", the
mechanical energy ``k_T i_q w``, while the report's "Energy per cycle of each motor" had a
"motoring [J]" of 2.578 J, the electrical energy at the terminals.  Each now says which it
is, in the same words (:data:`~hymac.results.energy_words.MECHANICAL`,
:data:`~hymac.results.energy_words.ELECTRICAL`) in the line, ``summary.json`` and the
report."""

import contextlib
import io
import json
import re

import pytest

from hymac.cli import main
from hymac.results.energy_words import ELECTRICAL, MECHANICAL
from hymac.simulation.drive_energy import ENERGIES
from hymac.simulation.report import drive_tables

from .helpers import EXAMPLES


@pytest.fixture(scope="module")
def ac_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("fb-ac")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["two-input", str(EXAMPLES / "five-bar.toml"), "--simulate", "2",
                     "--drive", "ac", "--servo-motor", "Kollmorgen AKM42C 400 V",
                     "--constant-motor", "Motive Delphi 63C-4 0.25 kW", "--no-figures",
                     "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    return buf.getvalue(), summary, (out / "report.html").read_text()


def test_each_energy_says_which_it_is(ac_run, validator):
    text, summary, html = ac_run
    validator.validate(summary)                     # energy_per_cycle's energies included
    sim = summary["motions"]["lift"]["simulation"]
    line = [x for x in text.splitlines() if x.startswith("simulated lift")][0]
    mot = float(re.search(rf"servo energy, {re.escape(MECHANICAL)}, ([\d.]+) J motoring",
                          line).group(1))
    assert f"{ELECTRICAL}: energy_per_cycle" in line
    # the line's is the summary's mechanical servo energy, not the electrical one
    assert f"{sim['servo']['energy_J']['motoring']:.4g}" == f"{mot:.4g}"
    e = sim["energy_per_cycle"]
    assert e["energies"] == ENERGIES and f"regenerated_J, electrical_J and the peak powers: " \
        f"{ELECTRICAL}" in ENERGIES and f"mechanical_J: {MECHANICAL}" in ENERGIES
    assert e["motors"]["servo"]["motoring_J"] > 1.5 * mot      # electrical: the losses too
    assert "mechanical (at the shaft)" in sim["figures_obtained"]
    for words in (f"motoring, {ELECTRICAL}", f"regenerated, {ELECTRICAL}", MECHANICAL):
        assert words in html
    cols = [c.name for c in drive_tables({"lift": {"energy_per_cycle": e}})[0].columns]
    assert cols[4:7] == [f"motoring, {ELECTRICAL}", f"regenerated, {ELECTRICAL}", MECHANICAL]


def test_the_ac_mains_run_s_stick_is_one_span_at_the_crank_phase(ac_run):
    """On the design's clock the stick at the dwell read 200 ... 224.9 ms, with a false
    span 423.6 ... 500 ms (the next rise, begun 39 ms of the clock early); at the phase it
    is one span from the dwell, the output behind the design."""
    sim = ac_run[1]["motions"]["lift"]["simulation"]
    (w,) = [w for w in sim["warnings"] if w.startswith("load: the process load of motion")]
    spans = re.findall(r"([\d.]+) \.\.\. ([\d.]+) ms at the crank phase", w)
    assert len(spans) == 1 and 200 <= float(spans[0][0]) < 205 and float(spans[0][1]) > 280
    assert "into its last crank turn (2, " in w and "of the run's 461 ms crank turn" in w
    assert ": the output lags the design and stays inside" in w
