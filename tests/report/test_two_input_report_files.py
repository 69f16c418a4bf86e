"""The two-input report's "Data of this run" lists the files the run wrote: the list of
:func:`hymac.simulation.two_input_output.simulation_files`, which the command writes,
``summary.json`` names and ``manifest.json`` lists (an ac run's ``<motion>-thermal.csv``
and ``<motion>-energy.csv`` were missing from the report)."""

import json
import re

from hymac.cli import main

SERVO, INDUCTION = "Siemens 1FK7105-2AC7", "EX-IM 1.5 kW 4p (example)"


def test_the_report_lists_every_data_file_the_manifest_lists(tmp_path):
    out = tmp_path / "out"
    assert main(["two-input", "--motion", "dwell_press", "--points", "64", "--simulate", "1",
                 "--drive", "ac", "--servo-motor", SERVO, "--constant-motor", INDUCTION,
                 "--no-figures", "--frames", "0", "--out", str(out), "-q"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())["files"]
    data = set(manifest) - {"report.html", "index.html"}
    html = (out / "report.html").read_text()
    section = html[html.index("Data of this run"):]
    listed = set(re.findall(r'<a href="([^"]+)">', section[:section.index("</section>")]))
    assert listed == data
    sim = json.loads((out / "summary.json").read_text())["motions"]["dwell_press"]["simulation"]
    named = {sim["csv"], *sim["files"].values()}
    assert named == {"dwell_press-simulation.csv", "dwell_press-thermal.csv",
                     "dwell_press-energy.csv"}
    assert named <= listed
