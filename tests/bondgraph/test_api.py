"""The ``hymac bondgraph`` job: files, summary.json, the CLI delegation, failure safety."""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import pytest

from hymac.bondgraph import dump
from hymac.bondgraph.api import add_arguments, main_from_args, run
from hymac.errors import HymacError, HymacWarning, InputError

from . import graphs

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "bondgraph" / "dc_motor_position.toml"


def test_run_hybrid_writes_everything(tmp_path):
    msgs = []
    res = run("hybrid", tmp_path, msgs.append, t_end=0.1, samples=101)
    names = {p.name for p in tmp_path.iterdir()}
    for stem in ("hybrid_word", "hybrid_power", "hybrid_causal", "hybrid_simulation"):
        assert {f"{stem}.svg", f"{stem}.png"} <= names
    assert {"hybrid.toml", "hybrid_equations.txt", "hybrid_equations.tex", "hybrid_simulation.csv",
            "summary.json"} <= names
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s == res.summary and s["status"] == "ok"
    assert s["states"] == ["p_L1", "p_J1", "p_L2", "p_J2", "theta2", "theta3"]
    kinds = {(c["kind"], tuple(c["elements"])) for c in s["causality"]["conflicts"]}
    assert kinds == {("derivative_causality", ("Jc",)), ("derivative_causality", ("mb",))}
    assert 0.0 < s["max_deviation_from_lagrange"] < 1e-7
    prod = s["production_simulation_check"]
    if prod["available"]:
        assert s["max_deviation_from_production_simulation"] < 1e-7
    rows = list(csv.reader((tmp_path / "hybrid_simulation.csv").read_text().splitlines()))
    assert rows[0][:3] == ["t", "p_L1", "p_J1"] and "omega1_lagrange" in rows[0] and len(rows) == 102
    assert "derivative causality : Jc, mb" in (tmp_path / "hybrid_equations.txt").read_text()
    graph_txt = (tmp_path / "hybrid_graph.txt").read_text()
    assert "servo motor ..signal..> PD controller" in graph_txt
    assert "b21: 1 j_w3 --> I Jc" in graph_txt and "| at j_w3" in graph_txt
    assert any("Lagrange" in m for m in msgs)
    assert set(res.files) >= {tmp_path / n for n in names}


def test_run_simplified_reports_the_two_input_defect(tmp_path):
    res = run("hybrid-simplified", tmp_path, t_end=0.05, samples=51)
    s = res.summary
    assert s["max_deviation_from_lagrange"] is None
    assert s["graphs"]["constant-speed-motor"]["derived"] and s["graphs"]["servo-motor"]["derived"]
    assert not s["graphs"]["two-input"]["derived"]
    assert any(c["graph"] == "two-input" and c["kind"] == "not_derivable" for c in s["causality"]["conflicts"])
    assert (tmp_path / "two-input_causal.png").exists()  # drawn although not derivable
    assert "servo-motor.theta2" in s["states"]


def test_run_a_toml_file_and_the_cli_delegation(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(["--model", str(EXAMPLE), "--out", str(tmp_path), "--t-end", "0.2", "--quiet"])
    assert main_from_args(args) == 0
    out = capsys.readouterr().out
    assert "states: p_La, p_Jl, theta" in out
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["causality"]["conflicts"] == [] and s["status"] == "ok"
    assert (tmp_path / "dc-motor-position_simulation.png").exists()


def test_bad_model_is_an_input_error(tmp_path, capsys):
    with pytest.raises(InputError, match="model"):
        run("flywheel", tmp_path)
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    with pytest.raises(InputError, match="model = 'nope.toml'"):   # the CLI exits 2
        main_from_args(parser.parse_args(["--model", "nope.toml", "--out", str(tmp_path)]))
    with pytest.raises(InputError, match="t_end"):
        run("hybrid", tmp_path, t_end=0.0)
    with pytest.raises(InputError, match=r"t_end = 1e\+09: must be a time in \(0, 10\] s"):
        run("hybrid", tmp_path, t_end=1e9)        # ran for hours before


def test_a_failing_step_keeps_what_was_written(tmp_path):
    # two flow sources on one 1-junction: drawings are written, equations cannot be derived
    from hymac.bondgraph import Bond, BondGraph, I, One, Sf

    g = BondGraph([Sf("A", "1"), Sf("B", "2"), One("j"), I("m", inertance="1")],
                  [Bond("A", "j"), Bond("B", "j"), Bond("j", "m")], name="bad")
    path = dump(g, tmp_path / "bad.toml")
    out = tmp_path / "out"
    with pytest.raises(HymacError, match="j"):
        run(str(path), out)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and "j" in s["error"]
    assert any(c["kind"] == "junction_conflict" for c in s["causality"]["conflicts"])
    for name in ("bad.toml", "bad_word.png", "bad_power.svg", "bad_causal.png"):
        assert (out / name).stat().st_size > 0


def test_user_graph_without_states(tmp_path):
    path = dump(graphs.resistor_ladder(), tmp_path / "ladder.toml")
    res = run(path, tmp_path / "o")  # a Path is accepted as well as a str
    assert res.summary["states"] == []
    assert res.summary["causality"]["conflicts"][0]["kind"] == "algebraic_loop"


def test_walkthrough_example_runs(tmp_path, capsys):
    import runpy
    import sys

    script = EXAMPLE.parent / "walkthrough.py"
    old = sys.argv
    sys.argv = [str(script), str(tmp_path)]
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.argv = old
    out = capsys.readouterr().out
    assert "dp_La/dt" in out and "derivative causality: ('Jc', 'mb')" in out
    assert (tmp_path / "hybrid.png").exists() and (tmp_path / "dc_motor.svg").exists()


def test_cli_rig_gains_and_command(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(["--model", "hybrid", "--out", str(tmp_path), "--t-end", "0.05", "--samples", "51",
                              "--gains", "rdr", "--command", "0", "--slider-force", "1000*x", "--quiet"])
    assert main_from_args(args) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["lagrange_check"]["command"] == "0" and s["max_deviation_from_lagrange"] < 1e-7
    assert "Kg1 = 85" in (tmp_path / "hybrid_equations.txt").read_text()
    assert s["states"][-1] == "x"  # the slider position is a state of the loaded rig
    bad = parser.parse_args([str(tmp_path / "none.toml"), "--out", str(tmp_path / "x")])
    with pytest.raises(InputError, match="none.toml': no such file"):  # the CLI exits 2
        main_from_args(bad)
    with pytest.warns(HymacWarning, match="--rig is deprecated"):  # the old spelling still works
        old = parser.parse_args(["--rig", str(tmp_path / "none.toml"), "--out", str(tmp_path / "x")])
    with pytest.raises(InputError, match="none.toml': no such file"):
        main_from_args(old)
