"""The settling verdict with too few turns to bound the drift
(:attr:`hymac.simulation.two_input_settling.Settling.verdict`): before, a run of two cycles
whose last turn repeated the one before within the limits read "settled" although the
drift's geometric bound needs turns 1 ... 3 (module docstring, *Drift*); the sizing's
confirmation took such runs (``drawing``'s at 2 cycles where the energy test had needed 8).
Now it reads "drift not bounded" (``settled`` None), says what was measured, warns, and
the sizing starts at 3 cycles."""

import math
from types import SimpleNamespace

from hymac.simulation.two_input_settling import DRIFT_TURNS, settling_of_runs

from .test_settling_turns import ANALYSIS, Q0, _bell, _runs


def _periodic():
    """A state periodic in the crank angle (a 0.05 rad slip a period): every turn's figures
    equal to the sampled extreme's error (6.4e-7 of a bell, test_settling_turns)."""
    return _runs(0.05, lambda p: 2e-3 * (0.5 + _bell(p)), lambda p: -100.0 * _bell(p))


def _settling_schema(validator):
    """The schema's ``settling`` object (summary.schema.json), as a validator."""
    import jsonschema
    defs = validator.schema["$defs"]
    node = next(v["properties"]["settling"] for v in defs.values()
                if isinstance(v, dict) and "settling" in v.get("properties", {}))
    return jsonschema.Draft202012Validator({**node, "$defs": defs})


def test_two_turns_within_the_limits_are_not_judged_settled(validator):
    two = settling_of_runs(_periodic(), 2, ANALYSIS, Q0, 50)
    assert two.turns == (1, 2) and two.remaining_drift is None
    assert two.consecutive is True and two.failures() == ()
    assert two.settled is None and two.verdict == "drift not bounded"
    text = two.text()
    assert text.endswith(f"settled between the last two turns; drift not bounded (needs "
                         f"{DRIFT_TURNS} turns), so not judged settled")
    assert not text.endswith(": settled")
    assert "simulate 3 or more cycles" in two.warning()
    d = two.to_dict()
    assert d["settled"] is None and d["verdict"] == "drift not bounded"
    assert d["consecutive_settled"] is True and d["drift"] is None
    _settling_schema(validator).validate(d)
    # the same state with three turns: the drift bounded, settled
    three = settling_of_runs(_periodic(), DRIFT_TURNS, ANALYSIS, Q0, 50)
    assert three.settled is True and three.verdict == "settled" and three.drift_bounded
    assert three.text().endswith(": settled")
    d = three.to_dict()
    assert d["verdict"] == "settled" and d["settled"] is True and d["drift"]["bounded"]
    _settling_schema(validator).validate(d)


def test_a_change_beyond_its_limit_with_two_turns_is_not_settled(validator):
    # a 1.5 % step of the servo peak between turns 1 and 2 (limit 1 %): measured, failed
    run = _runs(0.01, lambda p: 5e-3 * _bell(p),
                lambda p: -100.0 * (1 + 0.015 * (p >= 2 * math.pi)) * _bell(p))
    s = settling_of_runs(run, 2, ANALYSIS, Q0, 50)
    assert s.consecutive is False and s.settled is False and s.verdict == "not settled"
    assert "NOT settled: the servo peak torque's change" in s.text()
    d = s.to_dict()
    assert d["settled"] is False and d["consecutive_settled"] is False
    _settling_schema(validator).validate(d)


def test_one_cycle_is_not_compared(validator):
    one = settling_of_runs(_periodic(), 1, ANALYSIS, Q0, 50)
    assert one.settled is None and one.consecutive is None and one.verdict == "not compared"
    assert one.to_dict()["verdict"] == "not compared"
    _settling_schema(validator).validate(one.to_dict())
    bad = {**one.to_dict(), "verdict": "settled?"}
    assert not _settling_schema(validator).is_valid(bad)


def test_the_sizing_confirms_only_a_bounded_drift():
    # settled_run starts at DRIFT_TURNS cycles whatever --cycles says below it, and an
    # undecided verdict (None: two turns, the drift not bounded) does not end the doubling
    from hymac.studies.two_input_drive_sizing import MAX_SETTLE_CYCLES, settled_run
    made = []

    def run(n):
        made.append(n)
        return SimpleNamespace(cycles=n)

    for start in (1, 2, 3):
        made.clear()
        sim, st = settled_run(run, start, lambda n: SimpleNamespace(settled=True))
        assert made == [DRIFT_TURNS] and sim.cycles == DRIFT_TURNS
    made.clear()
    sim, st = settled_run(run, 2, lambda n: SimpleNamespace(settled=None))
    assert made == [3, 6, 12, MAX_SETTLE_CYCLES] and st.settled is None


def test_the_sizing_cli_default_starts_at_three():
    import argparse
    from hymac.studies.two_input_drive_sizing_cli import add_arguments
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert parser.parse_args([]).cycles == DRIFT_TURNS
