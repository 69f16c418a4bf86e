"""The whole-machine walk (:func:`hymac.studies.machine_check.confirm_in_machine`) carries
its shaft records through the re-sizings: no servo set is simulated twice on its shaft, and
``max_confirmation_runs`` is one budget for the whole walk of a motion x arrangement.

The closed loops are the real ones (:func:`hymac.studies.drive_sizing.servo_closed_loop`)
wrapped in a spy that counts them and scripts which sets fail on the shaft; the machine
(:func:`hymac.studies.machine_check.machine_check`) is replaced by one that refuses every
set, so that the walk re-sizes as often as the ranking and the budget let it."""

from collections import Counter
from dataclasses import replace

import pytest

import hymac.studies.drive_sizing as ds
import hymac.studies.machine_check as mc
from hymac.config import load_rig
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.studies.drive_sizing import DriveSizingRules, size_drives


class _Limited:
    """A closed-loop result whose current-limited share is scripted (the rest real)."""

    def __init__(self, r, share):
        self._r, self.current_limited = r, share

    def __getattr__(self, name):
        return getattr(self._r, name)


def _walk(monkeypatch, budget, fail_every=2):
    calls = Counter()
    real = ds.servo_closed_loop

    def spy(load, entry, gear, cycles=2):
        key = (entry.name, gear.name)
        calls[key] += 1
        r, gains = real(load, entry, gear, cycles)
        # every fail_every-th distinct set fails on its shaft (at the current limit 5 %)
        share = 0.05 if len(calls) % fail_every == 1 else 0.0
        return _Limited(r, share), gains

    def refusing_machine(rig, motion, arrangement, sizing, catalogue, supply, cycles=2,
                         rules=None):
        m, g = sizing.servo.chosen
        gear = ((ds.DIRECT,) + tuple(catalogue.gearboxes))[int(g)]
        return {"servo": catalogue.servos[int(m)].name, "gearbox": gear.name,
                "verdict": "not confirmed: at its current limit 2 % of the samples "
                           "(rule <= 1 %)"}

    def counted(name):
        real_f = getattr(ds, name)

        def f(*a, **k):
            calls[name] += 1
            return real_f(*a, **k)
        return f

    monkeypatch.setattr(ds, "servo_closed_loop", spy)
    monkeypatch.setattr(mc, "machine_check", refusing_machine)
    for name in ("check_combinations", "_constant_side"):
        monkeypatch.setattr(ds, name, counted(name))
    rig = load_rig(None)
    cat = load_drive_catalogue("drives-example.toml")
    rules = DriveSizingRules(max_confirmation_runs=budget)
    first = size_drives(rig, cat, ["rr"], rules)
    first = replace(first, motions={"rr": {"hybrid": first.motions["rr"]["hybrid"]}})
    calls.clear()
    before = dict(first.motions["rr"]["hybrid"].servo.shaft_runs)
    out = mc.confirm_in_machine(first)
    # the re-sizings reuse the static checks and the constant-speed side: never redone
    assert calls.pop("check_combinations", 0) == 0 and calls.pop("_constant_side", 0) == 0
    return first, before, out, calls


def test_no_set_is_simulated_twice_on_its_shaft(monkeypatch):
    first, before, out, calls = _walk(monkeypatch, budget=8)
    s = out.motions["rr"]["hybrid"].servo
    check = out.machine_checks["rr"]["hybrid"]
    assert check["refused_in_machine"] >= 2            # the walk re-sized more than once
    assert calls and max(calls.values()) == 1          # each set once in the whole walk
    # nor again after the first sizing: the sets it ran are carried, not re-run
    cat = first.catalogue
    gears = (ds.DIRECT,) + tuple(cat.gearboxes)
    ran_first = {(cat.servos[m].name, gears[g].name) for m, g in before}
    assert not ran_first & set(calls)
    # the carried records keep their result: a set that failed on its shaft says so once
    results = [a["result"] for a in s.attempts if "following_error_shaft_rad" in a]
    assert any(r.startswith("not confirmed: at its current limit 5 %") for r in results)
    assert sum(r.startswith("confirmed on its shaft; in the whole machine not confirmed")
               for r in results) == check["refused_in_machine"]


@pytest.mark.parametrize("budget", [3, 6])
def test_the_budget_is_one_for_the_whole_walk(monkeypatch, budget):
    first, before, out, calls = _walk(monkeypatch, budget=budget)
    s = out.motions["rr"]["hybrid"].servo
    # every set simulated on the shaft over the first sizing and every re-sizing together
    assert len(s.shaft_runs) == len(before) + sum(calls.values()) <= budget
    # the ranking is long enough that the budget, not the catalogue, ended the walk
    assert s.combinations.passed.sum() > budget
    assert s.attempts[-1]["result"] == (f"not tried: {budget} sets simulated "
                                        "(max_confirmation_runs) confirmed none")
    check = out.machine_checks["rr"]["hybrid"]
    assert not check["verdict"].startswith("confirmed")
    assert check["walk"] == {"sets_simulated_on_shaft": budget,
                             "machine_runs": check["refused_in_machine"],
                             "max_confirmation_runs": budget}


def test_a_resizing_reusing_the_fixed_parts_equals_one_computed_afresh():
    """``reuse`` lends only what does not depend on the servo set: the re-sizing with it
    and without it give the same choice, attempts and summary."""
    rig = load_rig(None)
    cat = load_drive_catalogue("drives-example.toml")
    r = size_drives(rig, cat, ["rr"])
    s = r.motions["rr"]["hybrid"]
    excluded = {tuple(int(v) for v in s.servo.chosen): "refused (test)"}
    args = (rig, r.analyses["rr"], "hybrid", cat, r.rules)
    fresh = ds.size_arrangement(*args, excluded=excluded, earlier=s.servo.shaft_runs)
    again = ds.size_arrangement(*args, excluded=excluded, earlier=s.servo.shaft_runs,
                                reuse=s)
    assert again.fixed is s.fixed and fresh.fixed is not s.fixed
    assert again.servo.chosen == fresh.servo.chosen != s.servo.chosen
    assert again.servo.attempts == fresh.servo.attempts
    summ = ds._arrangement_summary
    assert summ(cat, again, r.rules) == summ(cat, fresh, r.rules)


def test_the_default_budget_reaches_the_26_sets_of_r_d_r_reversed():
    # measured (README, sizing): with the sourced catalogue R-D-R reversed is confirmed in
    # the whole machine at the 26th set simulated on its shaft (15 machine refusals); the
    # default budget must reach it, and the CLI's help and the README state that default
    import argparse
    from pathlib import Path
    from hymac.studies.command import add_size_arguments
    assert DriveSizingRules().max_confirmation_runs >= 26
    p = argparse.ArgumentParser()
    add_size_arguments(p)
    n = DriveSizingRules().max_confirmation_runs
    assert f"default {n})" in " ".join(p.format_help().split())
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert f"`--max-confirmation-runs N` (default {n})" in " ".join(readme.split())
