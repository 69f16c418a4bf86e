"""The two-input machine's drive sizing (hymac.studies.two_input_drive_sizing): the
requirements are the two-input analysis', the selection is the slider-crank sizing's rules
(cheapest passing set ranked first), every choice is confirmed in the machine's ac
simulation (whose verdict can overrule the static checks), and the command writes a
summary that validates, refusing bad options by name."""

import dataclasses
import json

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import parse_two_input
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.drives.gearbox import DIRECT
from hymac.drives.selection import SelectionRules, check_combinations
from hymac.io import read_bundled_toml
from hymac.studies.drive_sizing import DriveSizingRules
from hymac.studies.two_input_drive_sizing import (size_two_input_drives, two_input_parts)

RULES = DriveSizingRules(belt_efficiency=1.0)


@pytest.fixture(scope="module")
def press():
    data, _ = read_bundled_toml("config", "seven-link-press.toml")
    return parse_two_input(data)


@pytest.fixture(scope="module")
def catalogue():
    return load_drive_catalogue("drives-sourced.toml", "drives-example.toml")


@pytest.fixture(scope="module")
def sized(press, catalogue):
    return size_two_input_drives(press, catalogue, ["dwell_press", "drawing"], RULES, 90)


def test_the_requirements_are_the_two_input_analysis(press, catalogue):
    a = analyse_two_input(press, ["dwell_press"], 90).motions["dwell_press"]
    cat = dataclasses.replace(catalogue, gearboxes=())
    fixed, c = two_input_parts(press, a, cat, RULES, thermal=False)
    req, n2 = a.hybrid["servo"], press.servo_drive.reduction
    # the servo's shaft is the motor side of the machine's reduction: n2 q2'
    assert np.allclose(fixed.load.speed, n2 * a.motion.w2, rtol=1e-12, atol=0)
    assert np.array_equal(fixed.load.torque, req.torque)
    mm = a.linkage.mass_matrix(a.motion.q1, a.motion.q2)
    # the load inertia J_sv + m22 / n2^2 is the motion's largest, not the 90 samples'
    # (0.00743812 kg m^2 there; 0.00743825 the motion's): against 40,000 points of the
    # motion (q1, q2 by the analysis' chain) refined by 4,001 more over two steps about
    # the largest: a maximum missed by at most |g'| 1e-3 h (~1e-14 kg m^2 here)
    sampled = float(np.max(press.servo_drive.inertia + mm.m22 / n2 ** 2))

    def j(t):
        return press.servo_drive.inertia + a.linkage.mass_matrix(*a.angles_at(t)).m22 / n2 ** 2
    h = a.period / 40_000
    td = a.t[0] + np.arange(40_000) * h
    k = int(np.argmax(j(td)))            # then 4,001 points over the two steps about it
    dense = float(np.max(j(td[k] + np.linspace(-2 * h, 2 * h, 4001))))
    # (the refinement to 1e-6 T, two_input_margins: the refined value lies below the
    # maximum by g'' (1e-6 T)^2 / 2)
    assert fixed.load.load_inertia > sampled
    assert fixed.load.load_inertia == pytest.approx(dense, abs=1e-13)
    # the constant-speed crank: tau1 at the design speed, the belt ratio at that speed
    k = fixed.constant
    assert np.array_equal(k.load_torque, a.torques.tau1) and k.speed == c["w_nom"]
    # the machine's inertia on the crank (its drive, the analysis' flywheel, mean m11)
    # lowers every running motor's speed fluctuation against the motor alone (alone, the
    # smallest motors without a flywheel stall: a mean speed below zero, fluctuation < 0)
    from hymac.studies.drive_sizing import fixed_parts
    alone = fixed_parts(fixed.load, cat, RULES, False, a.torques.tau1, c["w_nom"]).constant
    f0, f1 = alone.figures["fluctuation"], k.figures["fluctuation"]
    ok = np.isfinite(f0) & np.isfinite(f1) & (f0 > 0)
    assert ok.sum() > 50
    assert np.all(f1[ok] < f0[ok])
    assert np.all(f1[np.isfinite(f1)] > 0)


def test_the_selection_is_the_slider_cranks_rules(sized, catalogue):
    s = sized.sizings["dwell_press"]
    combos = s.servo.combinations
    sel = SelectionRules(**{**RULES.selection.__dict__,
                            "capacitor_energy": RULES.capacitor_energy})
    again = check_combinations(s.servo.load, catalogue.servos, (DIRECT,), sel)
    assert np.array_equal(again.passed, combos.passed)
    m, g = s.servo.ranked
    assert combos.passed[m, g]
    # ranked first = the cheapest passing set
    assert combos.cost[m, g] == np.min(combos.cost[combos.passed])
    for k, need in combos.required.items():
        assert combos.margin[k][m, g] >= need - 1e-12, k


def test_each_choice_is_confirmed_in_the_ac_simulation_or_says_why(sized):
    # dwell_press: a set confirmed by the ac run on every rule
    s, walk = sized.sizings["dwell_press"], sized.walks["dwell_press"]
    assert s.servo.confirmed is True and sized.confirmed("dwell_press")
    sim = walk["sim"]
    assert sim.model == "ac"
    assert sim.drives["servo"]["motor"] == s.servo.combinations.servos[s.servo.chosen[0]]
    assert sim.drives["servo"]["current_limited_share"] <= RULES.max_limited_share
    assert sim.drives["servo"]["voltage_limited_share"] <= RULES.max_limited_share
    assert all(h.to_dict()["within_limit"] for h in sim.heating.values())
    assert sim.speed_fluctuation <= RULES.max_speed_fluctuation
    assert abs(sim.energy["closure_J"]) <= sim.energy["closure_bound_J"]
    # drawing (90 points, runs judged from 3 cycles, the drift bounded): the static checks
    # pass nine sets; the two cheapest run their windings above the limit (the static
    # winding check takes the inverse analysis' mean losses, the run's cascade adds its
    # current ripple), the others fail the rotor-fit rule `hymac two-input` warns on
    # (their own rotors take over half the simulated peak torque) or the voltage limit:
    # none is confirmed, and each attempt names the rule it failed, over 1 in its use
    s = sized.sizings["drawing"]
    att = s.servo.attempts
    assert s.servo.confirmed is False and not sized.confirmed("drawing")
    assert att and all(a["result"].startswith("not confirmed") for a in att)
    assert all("servo winding" in a["result"] for a in att[:2])
    assert all(a["binding_use"] > 1.0 for a in att)


def test_a_rule_no_set_meets_leaves_the_motion_unconfirmed(press, catalogue):
    rules = dataclasses.replace(RULES, max_following_error=1e-9, max_confirmation_runs=2)
    r = size_two_input_drives(press, catalogue, ["dwell_press"], rules, 64)
    s = r.sizings["dwell_press"]
    assert s.servo.confirmed is False and not r.confirmed("dwell_press")
    ran = [a for a in s.servo.attempts if "following_error_shaft_rad" in a]
    assert len(ran) == 2 and all("following error" in a["result"] for a in ran)
    summ = r.summary()["motions"]["dwell_press"]
    assert "not_run" in summ["arrangements"]["hybrid"]["machine_closed_loop"]
    assert "simulation" not in summ


def test_the_command_writes_a_valid_summary(tmp_path, validator, capsys):
    from hymac.cli import main
    out = tmp_path / "out"
    assert main(["two-input-size", "--motion", "dwell_press", "--points", "64", "--out",
                 str(out), "-q"]) == 0
    text = capsys.readouterr().out
    assert "confirmed in the ac simulation" in text
    s = json.loads((out / "summary.json").read_text())
    validator.validate(s)
    # audit11 #6: the two speed fluctuations under two names, each the figure it names
    m = s["motions"]["dwell_press"]
    k = m["arrangements"]["hybrid"]["constant_speed_motor"]["chosen"]
    assert (f"speed fluctuation (static estimate, slip model) "
            f"{k['figures']['fluctuation'] * 100:.2g} %") in text
    assert (f"speed fluctuation (ac run) "
            f"{m['simulation']['constant_speed_fluctuation'] * 100:.4g} %") in text
    # audit11 #5: one statement about the catalogue in the summary, the report (and on
    # stderr, not shown with -q): the bundled catalogues are mixed, the picks sourced
    assert s["catalogue_kind"] == "mixed"
    assert s["catalogue_note"].startswith("the catalogue is mixed (sourced and example "
                                          "(invented values) entries); every pick is a "
                                          "sourced entry")
    import html as _html
    page = _html.unescape((out / "report.html").read_text())
    assert s["catalogue_note"] in page and "not products" not in page
    m = s["motions"]["dwell_press"]
    assert m["arrangements"]["hybrid"]["machine_closed_loop"]["verdict"] == "confirmed"
    assert m["simulation"]["model"] == "ac" and "thermal" in m["simulation"]
    for f in ("dwell_press-simulation.csv", "dwell_press-thermal.csv", "dwell_press-energy.csv"):
        assert (out / f).is_file()
    # the confirming run's files are hymac two-input's one list (simulation_files): the
    # names summary.json gives, each file's columns and the report's description of it
    from hymac.simulation.two_input_output import FILE_CONTENTS
    assert m["simulation"]["csv"] == "dwell_press-simulation.csv"
    assert m["simulation"]["files"] == {"thermal": "dwell_press-thermal.csv",
                                        "energy": "dwell_press-energy.csv"}
    page = _html.unescape((out / "report.html").read_text())
    for kind, text in FILE_CONTENTS.items():
        assert f"dwell_press: the confirming ac run: {text}" in page, kind
    # the report: the requirement, the walk, the chosen set and both figures, embedded
    html = (out / "report.html").read_text()
    for text in ("Requirement", "Candidates walked", "Chosen set", "binding limit (use)",
                 m["arrangements"]["hybrid"]["servo"]["chosen"]["motor"],
                 "torque_speed_dwell_press.png", "heating_dwell_press.png"):
        assert text in html, text
    assert html.count("<img") == 2 == len(list(out.glob("*.png")))
    # unmeetable rule: exit status 3, summary still written
    out3 = tmp_path / "out3"
    assert main(["two-input-size", "--motion", "dwell_press", "--points", "32",
                 "--max-following-error", "1e-9", "--max-confirmation-runs", "1", "--out",
                 str(out3), "-q"]) == 3
    validator.validate(json.loads((out3 / "summary.json").read_text()))


def test_the_summary_names_the_files_of_the_one_list(sized):
    """Without the command's names the summary names the files of ``simulation_files``
    (formerly a hard-coded simulation CSV and no thermal or energy file)."""
    from hymac.simulation.two_input_output import simulation_files
    for name, entry in sized.summary()["motions"].items():
        sim = sized.walks[name].get("sim")
        if sim is None:
            continue
        files = {k: f.name for k, f in simulation_files(name, sim).items()}
        assert entry["simulation"]["csv"] == files.pop("simulation")
        assert entry["simulation"]["files"] == files and set(files) == {"thermal", "energy"}


def test_the_writer_goes_through_output_file(tmp_path, monkeypatch):
    """Every file of the one list is written through ``io.output_file``, which refuses a
    name outside the folder."""
    import hymac.io
    from hymac.errors import InputError
    from hymac.simulation.two_input_output import SimulationFile, write_simulation_files
    seen = []
    real = hymac.io.output_file
    monkeypatch.setattr(hymac.io, "output_file", lambda out, f: seen.append(f) or real(out, f))
    cols = {"t_s": np.array([0.0, 1.0])}
    files = {"simulation": SimulationFile("m-simulation.csv", "", cols),
             "energy": SimulationFile("m-energy.csv", "", cols)}
    assert write_simulation_files(tmp_path, files) == ("m-simulation.csv",
                                                        {"energy": "m-energy.csv"})
    assert seen == ["m-simulation.csv", "m-energy.csv"]
    assert (tmp_path / "m-energy.csv").read_text().splitlines()[0] == "t_s"
    with pytest.raises(InputError):
        write_simulation_files(tmp_path / "o", {"simulation": SimulationFile(
            "../escaped.csv", "", cols)})
    assert not (tmp_path / "escaped.csv").exists()


@pytest.mark.parametrize("argv,field", [
    (["--cycles", "0"], "--cycles"),
    (["--cycles", "11"], "--cycles"),
    (["--max-confirmation-runs", "51"], "--max-confirmation-runs"),
    (["--points", "8"], "--points"),
    (["--catalogue", "/nonexistent/drives.toml"], "catalogue"),
    (["--motion", "nope"], "--motion"),
    (["--flywheels", "a"], "--flywheels"),
    (["--bus-capacitance", "-1"], "--bus-capacitance"),
    # audit11 #4: beyond the plausible range (or 1e100 SI), not only NaN / inf / < 0
    (["--flywheels", "1e200"], "--flywheels = 1e+200: must be at most 10000"),
    (["--flywheels", "0,0.1,2e4"], "--flywheels = 20000: must be at most 10000"),
    (["--torque-margin", "1e200"], "--torque-margin = 1e+200: must be at most 10"),
    (["--rms-margin", "11"], "--rms-margin = 11: must be at most 10"),
    (["--speed-margin", "inf"], "argument --speed-margin: 'inf': must be a number written"),
    (["--flywheels", "0,０.1"], "--flywheels = '０.1': must be a number written in ASCII"),
    (["--flywheels", "0,nan"], "--flywheels = 'nan': must be a number written in ASCII"),
    (["--max-inertia-ratio", "1e5"], "--max-inertia-ratio = 100000: must be at most 1000"),
    (["--max-following-error", "7"], "--max-following-error = 7: must be at most 6.28319"),
    (["--max-following-error", "0"], "--max-following-error = 0: must be > 0"),
    (["--bus-capacitance", "1e200"], "--bus-capacitance"),
    (["--chopper-ratio", "1e200"], "--chopper-ratio"),
])
def test_bad_options_are_refused_by_name(tmp_path, capsys, argv, field):
    from hymac.cli import main
    try:
        rc = main(["two-input-size", "--out", str(tmp_path / "o"), "-q", *argv])
    except SystemExit as exit_:           # refused while parsing: a usage error
        rc = exit_.code
    assert rc == 2
    assert field in capsys.readouterr().err


def test_every_number_of_the_rules_is_bounded(press, catalogue):
    # the API refuses the same before any analysis: the plausible bounds of RULE_BOUNDS,
    # the rest at 1e100 in SI (hymac.units.MAX_MAGNITUDE), named as the rules' fields
    from hymac.drives.selection import SelectionRules
    from hymac.errors import InputError
    from hymac.studies.two_input_drive_sizing import MAX_FLYWHEEL, check_rules
    assert check_rules(RULES) is RULES
    assert check_rules(dataclasses.replace(RULES, flywheels=(0.0, MAX_FLYWHEEL)))
    for rules, field in (
            (dataclasses.replace(RULES, flywheels=(0.1, 1e200)), "sizing.flywheels"),
            (dataclasses.replace(RULES, duty_period=1e200), "sizing.duty_period"),
            (dataclasses.replace(RULES, max_speed_fluctuation=3.0),
             "sizing.max_speed_fluctuation"),
            (dataclasses.replace(RULES, selection=SelectionRules(capacitor_energy=1e101)),
             "sizing.capacitor_energy"),
            (dataclasses.replace(RULES, selection=SelectionRules(temperature_margin=20.0)),
             "sizing.temperature_margin")):
        with pytest.raises(InputError) as e:
            size_two_input_drives(press, catalogue, ["dwell_press"], rules, 16)
        assert e.value.field == field and "must be at most" in e.value.constraint


def test_a_net_generating_constant_side_runs_above_synchronous_speed(catalogue):
    # the five-bar's path: crank 1's mean torque is slightly generating (the linkage gives
    # the motor ~0.1 W), so the belt ratio puts the induction motor's steady speed just above
    # its synchronous speed, where on the mains it runs as a generator (negative slip, the
    # odd Kloss curve): the ac model accepts it, and the cheapest pick is confirmed with the
    # first servo set, the mean motor speed simulated above synchronous (before, every motor
    # was refused as "would not motor" and the walk ended unconfirmed)
    from pathlib import Path
    from hymac.config_two_input import load_two_input
    mach = load_two_input(Path(__file__).resolve().parents[2] / "examples" / "five-bar-path.toml")
    mains = size_two_input_drives(mach, catalogue, None, RULES, 64)
    (name,) = mains.sizings
    s, walk = mains.sizings[name], mains.walks[name]
    assert mains.confirmed(name) and walk["constant_tried"] == [] and walk["runs"] == 1
    assert float(np.mean(mains.analyses[name].torques.tau1)) < 0     # net generating
    i, _ = s.constant.chosen
    ind = catalogue.inductions[i].motor
    assert s.constant.belt_ratio[i] * s.constant.speed > ind.synchronous_speed
    sim = walk["sim"]
    wm = sim.reductions[0] * np.asarray(sim.w1, float)
    assert np.mean(wm) > ind.synchronous_speed
    assert float(np.mean(sim.motor_torque)) < 0           # generating on the mains


def test_the_mains_slip_takes_the_sign_of_the_mean_torque():
    # the design speed's slip must lie on the stable branch |s| < s_k, on the side of the
    # synchronous speed the mean torque puts the steady speed (odd Kloss curve)
    from hymac.drives.induction import InductionMotor
    from hymac.errors import InputError
    from hymac.simulation.two_input_ac import default_gear_ratio, mains_slip_check
    m = InductionMotor(1500.0, 2 * np.pi * 1440 / 60, 9.95, 2, 50.0, 3.4, 0.8, 0.85, 2.5,
                       0.004, name="m")
    ws, sk = m.synchronous_speed, m.breakdown_slip
    assert mains_slip_check(m, 1.0, ws * (1 - 0.5 * sk), 3.0) == pytest.approx(0.5 * sk)
    assert mains_slip_check(m, 1.0, ws * (1 + 0.5 * sk), -3.0) == pytest.approx(-0.5 * sk)
    assert mains_slip_check(m, 1.0, ws, 0.0) == 0.0
    for wm, t, field, words in ((ws * (1 + 1e-6), 3.0, "constant_drive.gear_ratio",
                                 "would not motor"),
                                (ws * (1 - 1e-6), -3.0, "constant_drive.gear_ratio",
                                 "as a generator"),
                                (ws * (1 - 1.01 * sk), 3.0, "constant_drive.gear_ratio",
                                 "breakdown slip"),
                                (ws * (1 - 0.5 * sk), 1.01 * m.breakdown_torque,
                                 "constant_drive.motor", "no steady speed")):
        with pytest.raises(InputError) as e:
            mains_slip_check(m, 1.0, wm, t)
        assert e.value.field == field and words in e.value.constraint
    # the default ratio: the rated slip, mirrored for a generating mean load on the mains
    c = {"w_nom": 15.0, "t1_mean": 2.0}
    assert default_gear_ratio(m, c) == pytest.approx(m.rated_speed / 15.0)
    gen = default_gear_ratio(m, {**c, "t1_mean": -2.0})
    assert 1 - gen * 15.0 / ws == pytest.approx(-m.rated_slip)
    assert default_gear_ratio(m, {**c, "t1_mean": -2.0}, "inverter") == \
        pytest.approx(m.rated_speed / 15.0)


def test_a_walk_whose_every_pick_fails_chooses_none(press, catalogue, monkeypatch, validator):
    # every constant-speed pick refused by the ac run's set-up: the summary's and the
    # printed line's constant-speed choice is none, with the reason -- not the last pick
    # tried presented as the choice
    import hymac.simulation.two_input_ac as ac
    from hymac.errors import InputError
    from hymac.studies.two_input_drive_sizing_cli import _lines

    def refusing(machine, analysis, sd, cd, **kw):
        raise InputError("constant_drive.motor", cd.motor, "refused by the test")

    monkeypatch.setattr(ac, "simulate_two_input_ac", refusing)
    rules = dataclasses.replace(RULES, max_confirmation_runs=2)
    r = size_two_input_drives(press, catalogue, ["dwell_press"], rules, 16)
    assert not r.confirmed("dwell_press")
    summ = r.summary()
    cs = summ["motions"]["dwell_press"]["arrangements"]["hybrid"]["constant_speed_motor"]
    assert cs["chosen"] is None and "refused by the test" in cs["not_chosen"]
    assert cs["not_chosen"].startswith("the constant-speed side fails in the ac simulation")
    lines = [x for x in _lines(summ) if " constant  " in x]
    assert len(lines) == 1 and "NONE chosen" in lines[0]
    validator.validate(json.loads(json.dumps(summ)))


def test_the_walk_goes_on_to_the_next_constant_speed_pick_and_confirms(press, catalogue,
                                                                       monkeypatch):
    # the press' cheapest induction motor refused by the ac run's set-up (as the five-bar's
    # synchronous speed above; here injected for that motor): the walk takes the next
    # motor's first pick with the same servo set, confirms it, and the sizing's
    # constant-speed choice, heating and summary are that pick's
    import hymac.simulation.two_input_ac as ac
    from hymac.errors import InputError
    from hymac.studies.drive_sizing import constant_order
    real = ac.simulate_two_input_ac
    first = {}

    def refusing(machine, analysis, sd, cd, **kw):
        first.setdefault("pick", (cd.motor, cd.flywheel))
        if cd.motor == first["pick"][0]:
            raise InputError("constant_drive.motor", cd.motor, "refused by the test")
        return real(machine, analysis, sd, cd, **kw)

    monkeypatch.setattr(ac, "simulate_two_input_ac", refusing)
    r = size_two_input_drives(press, catalogue, ["dwell_press"], RULES, 64)
    s, walk = r.sizings["dwell_press"], r.walks["dwell_press"]
    assert r.confirmed("dwell_press") and "constant_failed" not in walk
    assert walk["runs"] == len(s.servo.attempts)         # the refused one, then the walk
    cat = dataclasses.replace(catalogue, gearboxes=())
    order = constant_order(cat, s.constant, RULES)
    # refused at its set-up: the motor is passed over with its other flywheels
    i0, f0 = order[0]
    i1, f1 = next(p for p in order if p[0] != i0)
    assert first["pick"] == (cat.inductions[i0].name, s.constant.flywheels[f0])
    assert s.constant.chosen == (i1, f1)
    assert [t["constant"] for t in walk["constant_tried"]] == [
        f"{cat.inductions[i0].name}, flywheel {s.constant.flywheels[f0]:g} kg m^2"]
    a0, a1, *more = s.servo.attempts
    assert a0["rank"] == a1["rank"] == 1 and "refused by the test" in a0["result"]
    # the same servo set with the next pick, then (a servo's own failure: the rotor-fit
    # rule, say) the next sets with that pick, until one is confirmed
    *failed, last = [a1, *more]
    assert last["result"] == "confirmed"
    assert all(a["result"].startswith("not confirmed") and "refused" not in a["result"]
               and a["constant"] == a1["constant"] for a in failed)
    assert walk["sim"].drives["constant_speed_motor"]["motor"] == cat.inductions[i1].name
    # the constant side's power and heating are the new pick's (with_constant recomputes
    # them): the same as the first pick's parts moved on to it
    from hymac.studies.drive_sizing import with_constant
    moved = with_constant(dataclasses.replace(s.fixed, constant=dataclasses.replace(
        s.constant, chosen=(i0, f0))), cat, (i1, f1))
    assert s.fixed.constant_index == i1 == moved.constant_index
    assert np.array_equal(s.constant_power, moved.constant_power)
    assert s.constant_thermal.steady_winding == moved.constant_thermal.steady_winding
    summ = r.summary()["motions"]["dwell_press"]["arrangements"]["hybrid"]
    assert summ["constant_speed_motor"]["chosen"]["flywheel_kg_m2"] == s.constant.flywheels[f1]
    assert summ["machine_closed_loop"]["verdict"] == "confirmed"


def test_the_choice_passes_the_two_input_runs_rotor_fit_rule(sized):
    # one rule: a set whose simulated rotor takes more than ROTOR_SHARE_LIMIT of the peak
    # torque (what `hymac two-input` warns of as "mismatched to the machine") is not
    # confirmed; the confirming run carries no such warning
    from hymac.simulation.two_input_ac import ROTOR_FIT_RULE, ROTOR_SHARE_LIMIT, rotor_mismatch
    judged = over = 0
    for name, walk in sized.walks.items():
        for a in sized.sizings[name].servo.attempts:
            if "rotor_torque_share" not in a:
                continue
            judged += 1
            if a["rotor_torque_share"] > ROTOR_SHARE_LIMIT:
                over += 1
                assert a["result"].startswith("not confirmed")
                assert "mismatched to the machine" in a["result"]
        sim = walk.get("sim")
        if sim is not None:
            sv = sim.drives["servo"]
            assert sv["rotor_fit"]["rotor_torque_share"] <= ROTOR_SHARE_LIMIT
            assert rotor_mismatch(sv["motor"], sv["rotor_fit"]) is None
            assert ROTOR_FIT_RULE not in {getattr(w, "rule", None) for w in sim.warnings}
    assert judged and over and sized.confirmed("dwell_press")


def test_the_constant_side_is_stated_as_simulated(sized, catalogue):
    # the ac run carries the analysis' flywheel and the [constant_speed_drive] inertia at the
    # machine's reduction besides the induction motor and its flywheel at the belt ratio:
    # summary.json, the printed line and the report's table say so (not "flywheel 0" alone),
    # and the crank inertia they add up to is the run's
    from hymac.studies.two_input_drive_sizing_cli import _lines
    summ = sized.summary()
    lines = _lines(summ)
    for name, walk in sized.walks.items():
        cs = summ["motions"][name]["arrangements"]["hybrid"]["constant_speed_motor"]
        shaft = cs["machine_shaft"]
        a, drive = sized.analyses[name], sized.machine.constant_speed_drive
        assert shaft["flywheel_kg_m2"] == a.flywheel["inertia_kg_m2"] > 0
        assert shaft["reduction"] == drive.reduction
        line = next(x for x in lines if x.startswith(f"{name:12} constant"))
        assert f"the analysis' flywheel {shaft['flywheel_kg_m2']:.4g} kg m^2" in line
        assert f"replaces [constant_speed_drive].reduction {drive.reduction:g}" in line
        sim = walk.get("sim")
        if sim is None:
            continue
        c = cs["chosen"]
        ind = next(e for e in catalogue.inductions if e.name == c["motor"]).motor
        assert sim.inertias[0] == pytest.approx(
            shaft["inertia_on_crank_kg_m2"]
            + c["belt_ratio"] ** 2 * (ind.inertia + c["flywheel_kg_m2"]), rel=1e-12)


def test_the_walk_names_the_limit_that_binds(sized):
    # use = the run's figure over its rule: above 1 exactly where the set failed on it, and
    # the confirmed set's binding use at most 1; a winding's use is its steady rise over the
    # permitted rise (drawing's rank 1 at 360 points: 150.8 degC against 140 degC)
    att = sized.sizings["drawing"].servo.attempts + sized.sizings["dwell_press"].servo.attempts
    for a in att:
        if a["result"] == "confirmed":
            assert a["binding_use"] <= 1.0
        else:
            assert a["binding_use"] > 1.0
            if a["binding_limit"] == "servo winding":
                assert a["binding_limit"] in a["result"]
            else:
                assert a["binding_limit"] in ("rotor share", "voltage limit"), a
    att = sized.sizings["drawing"].servo.attempts
    assert att[0]["binding_limit"] == "servo winding"
    a = att[0]
    from hymac.drives.drive_catalogue import load_drive_catalogue
    net = next(e for e in load_drive_catalogue("drives-sourced.toml", "drives-example.toml"
                                               ).servos if e.name == a["motor"]).thermal
    assert a["binding_use"] == pytest.approx(
        (a["servo_winding_degC"] - net.ambient) / (a["servo_winding_limit_degC"] - net.ambient),
        rel=1e-12)


def test_the_cycle_point_is_the_time_rms_on_uneven_samples():
    # RMS torque and mean |speed| over a cycle on unevenly spaced samples (the ac run's):
    # T = A sin(2 pi t / D) has mean square A^2 / 2, |w| = W |cos(2 pi t / D)| mean 2 W / pi.
    # Trapezoids' error bounds (h the widest interval): the mean square within
    # h^2 max|f''| / 12 = h^2 (A^2 / 2) (4 pi / D)^2 / 12; the mean |w| within
    # h^2 W (2 pi / D)^2 / 12 plus, at its two kinks (slope jump 2 W 2 pi / D), h^2 / 8 of
    # the jump each over D
    from hymac.studies.two_input_drive_sizing_report import cycle_point
    rng = np.random.default_rng(7)
    d, a, w = 0.6, 5.0, 3.0
    t = np.sort(np.concatenate([[0.0, d], rng.uniform(0.0, d, 3998)]))
    h = float(np.max(np.diff(t)))
    w_mean, t_rms = cycle_point(w * np.cos(2 * np.pi * t / d), a * np.sin(2 * np.pi * t / d), t)
    ms_bound = h ** 2 * (a ** 2 / 2) * (4 * np.pi / d) ** 2 / 12
    assert abs(t_rms ** 2 - a ** 2 / 2) <= ms_bound
    w_bound = h ** 2 * w * (2 * np.pi / d) ** 2 / 12 + 2 * (2 * w * 2 * np.pi / d) * h ** 2 / 8 / d
    assert abs(w_mean - 2 * w / np.pi) <= w_bound
    # the bounds are tight enough to mean something: under 0.1 % here
    assert ms_bound / (a ** 2 / 2) < 1e-3 and w_bound / (2 * w / np.pi) < 1e-3
    # evenly spaced (t None): the plain means
    assert cycle_point([1.0, -3.0], [3.0, 4.0]) == (2.0, pytest.approx(np.sqrt(12.5)))


def test_a_constant_speed_limit_broken_in_the_run_takes_the_next_pair(press, catalogue,
                                                                     monkeypatch):
    # the first pair's run reporting a speed fluctuation over the rule (injected into the
    # real run's result): its own limit, so the next pair in the ranking is tried (the same
    # motor's larger flywheel may mend it), with the same servo set
    import hymac.simulation.two_input_ac as ac
    from hymac.studies.drive_sizing import constant_order
    real = ac.simulate_two_input_ac
    seen = []

    from hymac.simulation.two_input_machine import EVERY_STEP_SAMPLES

    def fluctuating(machine, analysis, sd, cd, **kw):
        sim = real(machine, analysis, sd, cd, **kw)
        if kw.get("samples") == EVERY_STEP_SAMPLES:
            return sim                     # the settling test's records
        seen.append((cd.motor, cd.flywheel))
        return dataclasses.replace(sim, speed_fluctuation=0.5) if len(seen) == 1 else sim

    monkeypatch.setattr(ac, "simulate_two_input_ac", fluctuating)
    r = size_two_input_drives(press, catalogue, ["dwell_press"], RULES, 64)
    s, walk = r.sizings["dwell_press"], r.walks["dwell_press"]
    cat = dataclasses.replace(catalogue, gearboxes=())
    order = constant_order(cat, s.constant, RULES)
    assert r.confirmed("dwell_press") and s.constant.chosen == order[1]
    assert walk["runs"] == len(seen) == len(s.servo.attempts)
    # the first pair, then the next with the same servo set and every further set (the
    # rotor-fit rule may refuse the first set) with it
    names = [(cat.inductions[i].name, s.constant.flywheels[f]) for i, f in order[:2]]
    assert seen[:2] == names and set(seen[1:]) == {names[1]}
    a0, a1, *_ = s.servo.attempts
    assert a0["rank"] == a1["rank"] == 1 and "speed fluctuation 50 %" in a0["result"]
    assert s.servo.attempts[-1]["result"] == "confirmed"
    assert a0["binding_limit"] == "speed fluctuation" and a0["binding_use"] == pytest.approx(
        0.5 / RULES.max_speed_fluctuation)
    assert "speed fluctuation" in walk["constant_tried"][0]["result"]


def test_a_limit_use_against_a_rule_of_zero():
    # max_limited_share = 0 is allowed (no sample at a limit): a share of 0 uses none of it,
    # any other share is over it without bound (no division by zero)
    from hymac.studies.two_input_drive_sizing import _use
    assert _use(0.005, 0.01) == pytest.approx(0.5) and _use(0.0, 0.0) == 0.0
    assert _use(0.001, 0.0) == float("inf")


def test_a_run_is_extended_until_its_last_cycle_has_settled():
    # the cycles doubled from the first run's until the simulation's settling test says
    # settled, at most MAX_SETTLE_CYCLES, from 3 cycles at least (the drift's bound needs
    # three turns); a run that never settles is returned as the last made, for the caller
    from types import SimpleNamespace
    from hymac.studies.two_input_drive_sizing import MAX_SETTLE_CYCLES, settled_run
    made, judged = [], []

    def run(n):
        made.append(n)
        return SimpleNamespace(cycles=n)

    def settle(when):
        def f(n):
            judged.append(n)
            return SimpleNamespace(settled=None if n == 1 else when(n))
        return f
    sim, st = settled_run(run, 3, settle(lambda n: n >= 12))
    assert sim.cycles == 12 and made == judged == [3, 6, 12] and st.settled
    made.clear(), judged.clear()
    # fewer than 3 cycles bound no drift (DRIFT_TURNS): the run starts at 3
    assert settled_run(run, 1, settle(lambda n: True))[0].cycles == 3 and made == [3]
    made.clear()
    sim, st = settled_run(run, 3, settle(lambda n: False))
    assert made == [3, 6, 12, MAX_SETTLE_CYCLES] and st.settled is False


def test_a_set_is_confirmed_only_on_a_settled_cycle(sized):
    # the confirming run's last cycle has settled by the simulation's own test (the one
    # `hymac two-input --simulate` prints), which summary.json carries
    for name, walk in sized.walks.items():
        sim = walk.get("sim")
        ran = [a for a in sized.sizings[name].servo.attempts if "cycles" in a]
        assert ran
        if sim is None:
            continue
        st = walk["settling"]
        assert st.settled is True and st.cycles == sim.cycles and len(st.turns) >= 2
        conf = ran[-1]
        assert conf["result"] == "confirmed" and conf["cycles"] == sim.cycles
        assert conf["periodic"] is True and conf["settling"] == st.text()
        assert conf["servo_winding_degC"] == sim.heating["servo"].to_dict()[
            "winding_steady_degC"]
        mc = sized.summary()["motions"][name]["arrangements"]["hybrid"]["machine_closed_loop"]
        assert mc["periodic"] is True and mc["cycles"] == sim.cycles
        assert mc["settling"] == st.to_dict()


def test_a_run_that_does_not_settle_confirms_nothing(press, catalogue, monkeypatch):
    # the simulation's settling test reporting not settled (patched in its module, which
    # `hymac two-input --simulate` uses too): from 3 cycles, extended to MAX_SETTLE_CYCLES (here 4) and
    # still not: not confirmed, the test's words named; the summary has no confirmed run
    # (before, the sizing judged by its own kinetic-energy share and confirmed it)
    import hymac.simulation.two_input_settling as settling
    import hymac.studies.two_input_drive_sizing as tis
    seen = []

    def never(run, cycles, analysis, q1_start, max_cycles):
        seen.append(cycles)
        return settling.Settling(int(cycles), False, 0.0, note="patched by the test")

    monkeypatch.setattr(settling, "settling_of_runs", never)
    monkeypatch.setattr(tis, "MAX_SETTLE_CYCLES", 4)
    rules = dataclasses.replace(RULES, max_confirmation_runs=1)
    r = size_two_input_drives(press, catalogue, ["dwell_press"], rules, 32)
    assert seen == [3, 4] and not r.confirmed("dwell_press")
    (a,) = [a for a in r.sizings["dwell_press"].servo.attempts if "cycles" in a]
    assert a["periodic"] is False and a["cycles"] == 4
    assert "the last of 4 cycles has not settled" in a["result"]
    assert "patched by the test" in a["result"]
    summ = r.summary()["motions"]["dwell_press"]
    assert "not_run" in summ["arrangements"]["hybrid"]["machine_closed_loop"]
