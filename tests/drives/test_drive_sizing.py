"""The drive-sizing orchestrator on the thesis rig with the example catalogue, and the CLI."""

import json

import numpy as np
import pytest

from hymac.config import load_rig
from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.drives.selection import CHECKS
from hymac.studies.drive_sizing import DriveSizingRules, size_drives
from hymac.errors import InputError


@pytest.fixture(scope="module")
def result():
    rig = load_rig(None)
    return size_drives(rig, load_drive_catalogue("drives-example.toml"), ["rr"])


def test_chosen_servo_passes_every_rule_and_is_the_cheapest(result):
    for arr, s in result.motions["rr"].items():
        c = s.servo.combinations
        assert s.servo.chosen is not None, arr
        m, g = s.servo.chosen
        assert c.passed[m, g]
        for k, need in c.required.items():
            assert c.margin[k][m, g] >= need - 1e-12
        assert c.cost[m, g] == pytest.approx(c.cost[c.passed].min())


def test_servo_load_removes_only_the_rig_rotor(result):
    rig = load_rig(None)
    an = result.analyses["rr"].arrangements["hybrid"].servo
    load = result.motions["rr"]["hybrid"].servo.load
    assert load.torque == pytest.approx(an.torque - rig.servo_motor.inertia * an.acceleration)


@pytest.fixture(scope="module")
def inverter():
    return size_drives(load_rig(None), load_drive_catalogue("drives-example.toml"), ["rr"],
                       DriveSizingRules(supply="inverter"), thermal=False)


def test_on_the_mains_no_bus_is_shared(result):
    # the default supply: the induction motor on the mains has no dc bus and shares none
    # with the servo drive (hymac.simulation.drive_energy's rule)
    for arr, s in result.motions["rr"].items():
        if s.bus is None:
            continue
        assert s.bus.shared is None and s.bus.recirculated_J is None, arr
        assert s.bus.separate[0] is not None and s.bus.separate[1] is None, arr
        e = result.summary()["motions"]["rr"]["arrangements"][arr]["energy_per_cycle"]
        assert "shared_bus" not in e and set(e["separate_drives"]) == {"servo"}, arr
        assert set(e["motors"]) == {"servo", "constant"}


def test_bus_energy_closes_for_the_chosen_pair(inverter):
    s = inverter.motions["rr"]["hybrid"]
    b = s.bus
    dt = s.servo.load.period / len(s.servo.load.t)
    demand = (np.sum(s.servo_power) + np.sum(s.constant_power)) * dt
    assert b.shared.mains_J == pytest.approx(demand + b.shared.resistor_J, rel=1e-10)
    sep = sum(x.mains_J for x in b.separate) - sum(x.resistor_J for x in b.separate)
    assert sep == pytest.approx(demand, rel=1e-10)


def test_constant_speed_side_holds_the_analysis_speed(result):
    k = result.motions["rr"]["hybrid"].constant
    i, f = k.chosen
    # the belt makes the mean motor speed i * w_1 (mean shaft speed = analysis speed)
    w_mean = k.figures["mean_speed"][i, f] / k.belt_ratio[i]
    assert w_mean == pytest.approx(k.speed, rel=2e-3)     # slip varies with the flywheel
    assert np.all(np.diff(k.figures["fluctuation"][i]) < 0)    # heavier flywheel, less


def test_rules_validation():
    with pytest.raises(InputError):
        DriveSizingRules(flywheels=())
    with pytest.raises(InputError):
        DriveSizingRules(chopper_voltage=500.0)


def test_cli_runs_and_writes_figures(tmp_path, capsys):
    from hymac.cli import main
    rc = main(["size", "--catalogue", "drives-example.toml", "--motion", "rr",
               "--out", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "rr    hybrid        servo" in out and "bus" in out
    assert "shared" not in out.replace("no shared bus", "")      # on the mains (default)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["catalogue_kind"].startswith("example")
    assert (tmp_path / "envelope_rr_hybrid.png").stat().st_size > 10_000
    assert (tmp_path / "energy_rr_hybrid.png").is_file() and (tmp_path / "thermal_rr.png").is_file()
    rows = (tmp_path / "combinations.csv").read_text().splitlines()
    assert len(rows) == 1 + 3 * 6 * 7
    assert all(f"{c}_margin" in rows[0] for c in CHECKS)


def test_cli_bad_flywheels_exit_2(tmp_path, capsys):
    from hymac.cli import main
    rc = main(["size", "--catalogue", "drives-example.toml", "--flywheels", "heavy",
               "--out", str(tmp_path)])
    assert rc == 2
    assert "--flywheels" in capsys.readouterr().err


def test_chosen_servo_runs_under_its_cascade(result):
    s = result.motions["rr"]["hybrid"]
    assert s.closed_loop is not None
    r, gains = s.closed_loop
    d = result.summary()["motions"]["rr"]["arrangements"]["hybrid"]["servo"]["closed_loop"]
    assert d["following_error_motor_rad"] == pytest.approx(r.error_peak(0.3))
    # the cascade follows the designed motion: the peak error in the second cycle stays
    # far below the motion itself (|theta| of the motor)
    m, g = s.servo.chosen
    amp = np.ptp(s.servo.load.angle) * result.catalogue.gearboxes[g - 1].ratio
    assert d["following_error_motor_rad"] < 0.01 * amp


def test_s3_duty_runs_cooler_than_s1():
    rig = load_rig(None)
    cat = load_drive_catalogue("drives-example.toml")
    r = size_drives(rig, cat, ["rr"], DriveSizingRules(duty_factor=0.4))
    s = r.motions["rr"]["reversed"]
    assert s.duty["type"] == "S3"
    s1 = s.servo_thermal.steady_winding
    s3 = s.duty["servo_peak_winding_degC"]
    amb = cat.servos[0].thermal.ambient
    assert amb < s3 < s1
    assert r.summary()["motions"]["rr"]["arrangements"]["reversed"]["duty_type"]["duty_factor"] == 0.4
    with pytest.raises(InputError):
        DriveSizingRules(duty_factor=0.0)


def test_catalogue_kind_dispatch(tmp_path):
    from hymac.studies.drive_sizing_cli import wants_drive_sizing
    assert wants_drive_sizing("drives-example.toml")
    assert wants_drive_sizing("drives-sourced.toml,drives-example.toml")
    assert not wants_drive_sizing(None)                    # the dc default stays
    dc = tmp_path / "dc.toml"
    dc.write_text('[[motor]]\nname = "m"\n')
    assert not wants_drive_sizing(str(dc))
    assert not wants_drive_sizing(f"drives-example.toml,{dc}")


def test_sizing_reports_the_differentials_tooth_count_check(result):
    """The rig's rho = 0.7393 (thesis 1.2.2) is buildable within the default limits
    (hymac.drivetrain.ratio_limits) and the summary says with which teeth."""
    d = result.summary()["differential"]
    assert d["buildable"] is True
    t = d["nearest_teeth"]
    assert t["A"] * t["b"] / (t["a"] * t["B"]) == pytest.approx(0.739285714285714, rel=1e-3)
    assert t["A"] + t["a"] == t["B"] + t["b"]


def test_chosen_sets_run_in_the_whole_machine(result):
    """The chosen servo + gearbox (and induction motor + flywheel + belt) of every
    arrangement run in the closed-loop machine model (hymac.studies.machine_check): they
    follow the R-R motion at their limits < 1 % of the time (the drive warns above), the
    constant-speed side named is the one
    chosen, and the whole-machine following error is of the order of the single-shaft
    cascade's (same drive and gains; the shaft model replays the analysis' load, the machine
    couples both motors: the two agree in order of magnitude, not to a tolerance -- measured
    0.22 mrad in the machine against 0.86 mrad on the shaft for R-R with t2 = 188 ms)."""
    from hymac.studies.machine_check import confirm_in_machine

    r = confirm_in_machine(result, cycles=2)
    summ = r.summary()["motions"]["rr"]["arrangements"]
    for arr, d in summ.items():
        mc = d["machine_closed_loop"]
        assert "not_run" not in mc, arr
        assert mc["servo"] == d["servo"]["chosen"]["motor"]
        assert mc["gearbox"] == d["servo"]["chosen"]["gearbox"]
        assert mc["following_error_rad"]["max"] < 2e-3
        assert mc["current_limited_share"] < 0.01 and mc["voltage_limited_share"] < 0.01
        if arr == "programmable":
            assert mc["constant"] is None
        else:
            assert mc["constant"] == d["constant_speed_motor"]["chosen"]["motor"]
        shaft = d["servo"]["closed_loop"]["following_error_shaft_rad"]
        assert 1 / 10 < mc["following_error_rad"]["max"] / shaft < 10


def test_sourced_servo_without_r_and_l_is_said_not_run():
    from hymac.studies.machine_check import machine_check

    rig = load_rig(None)
    cat = load_drive_catalogue("drives-sourced.toml")
    s = size_drives(rig, cat, ["rr"], thermal=False).motions["rr"]["hybrid"]
    m, _ = s.servo.chosen
    if cat.servos[m].motor.resistance > 0:
        pytest.skip("the chosen sourced servo has R and L")
    d = machine_check(rig, "rr", "hybrid", s, cat, "mains")
    assert "no R/L in its datasheet" in d["not_run"]


def test_sourced_sizing_ends_with_a_confirmed_set():
    """The bundled catalogue's cheapest passing servo for R-R hybrid is a Yaskawa Sigma-7
    (no R and L in its table): the sizing names it as ranked first and confirms the next set
    that can be simulated, one with R and L from its datasheet."""
    rig = load_rig(None)
    cat = load_drive_catalogue("drives-sourced.toml")
    s = size_drives(rig, cat, ["rr"]).motions["rr"]["hybrid"].servo
    assert cat.servos[s.ranked[0]].name.startswith("Yaskawa")
    assert s.confirmed is True
    m = cat.servos[s.chosen[0]].motor
    assert m.resistance > 0 and m.inductance > 0
    assert s.combinations.cost[s.chosen] >= s.combinations.cost[s.ranked]


def _example_without_rl(tmp_path, names):
    """drives-example.toml with the winding R and L of the servos ``names`` removed (all
    servos when ``names`` is None), written to ``tmp_path``."""
    from hymac.io import read_bundled_text

    text = read_bundled_text("drives-example.toml")
    out, current = [], None
    for line in text.splitlines():
        if line.startswith("name = "):
            current = line.split("=", 1)[1].strip().strip('"')
        if (line.startswith(("resistance_", "inductance_"))
                and (names is None or current in names)):
            continue
        out.append(line)
    path = tmp_path / "cat.toml"
    path.write_text("\n".join(out) + "\n")
    return path


def test_ranked_first_without_r_and_l_gives_way_to_the_next_confirmable_set(result, tmp_path):
    """The cheapest passing set whose motor has no R and L is listed with that reason and
    the next set in the ranking that can be simulated is simulated and chosen."""
    from hymac.studies.drive_sizing import NOT_CONFIRMABLE

    full = result.motions["rr"]["hybrid"].servo
    first = result.catalogue.servos[full.ranked[0]].name
    assert full.confirmed is True and full.chosen == full.ranked   # every example has R, L
    cat = load_drive_catalogue(str(_example_without_rl(tmp_path, {first})))
    r = size_drives(load_rig(None), cat, ["rr"])
    s = r.motions["rr"]["hybrid"].servo
    assert cat.servos[s.ranked[0]].name == first and cat.servos[s.ranked[0]].motor.resistance == 0
    assert s.confirmed is True and cat.servos[s.chosen[0]].name != first
    # the chosen set is the best-ranked one whose motor has R and L
    order = [tuple(int(v) for v in k) for k in s.combinations.order]
    with_rl = [k for k in order if cat.servos[k[0]].motor.resistance > 0]
    assert s.chosen == with_rl[0]
    assert s.combinations.passed[s.chosen]
    d = r.summary()["motions"]["rr"]["arrangements"]["hybrid"]["servo"]
    conf = d["confirmation"]
    assert conf["status"] == "confirmed" and conf["ranked_first"]["motor"] == first
    assert conf["attempts"][0]["motor"] == first
    assert conf["attempts"][0]["result"] == NOT_CONFIRMABLE
    assert conf["attempts"][-1]["result"] == "confirmed"
    assert d["chosen"]["motor"] == cat.servos[s.chosen[0]].name
    assert d["closed_loop"]["following_error_shaft_rad"] > 0


def test_no_set_confirmable_is_reported_and_exits_3(tmp_path, capsys):
    """Without R and L anywhere nothing can be confirmed: the summary says so, the best-
    ranked passing set stays named, stdout says NOT confirmed and the exit status is 3
    (hymac.console.NO_ANSWER: the run completed without an answer)."""
    from hymac import console
    from hymac.cli import main

    path = _example_without_rl(tmp_path, None)
    out = tmp_path / "out"
    rc = main(["size", "--catalogue", str(path), "--motion", "rr", "--no-figures", "-q",
               "--out", str(out)])
    assert rc == console.NO_ANSWER == 3
    text = capsys.readouterr().out
    assert "NOT confirmed: no passing set confirmable in the closed loop" in text
    assert "NOT CONFIRMED: no arrangement of rr" in text
    s = json.loads((out / "summary.json").read_text())
    for arr, d in s["motions"]["rr"]["arrangements"].items():
        conf = d["servo"]["confirmation"]
        assert conf["status"] == "not confirmed", arr
        assert all(a["result"].startswith("no R/L") for a in conf["attempts"])
        assert "not_run" in d["servo"]["closed_loop"]
        assert d["servo"]["chosen"]["motor"] == conf["ranked_first"]["motor"]


def test_confirmation_rules_judge_the_following_error(result):
    """A following-error rule below every set's error confirms none; the attempts say why
    and at most max_confirmation_runs sets are simulated."""
    rules = DriveSizingRules(max_following_error=1e-9, max_confirmation_runs=2)
    r = size_drives(load_rig(None), result.catalogue, ["rr"], rules)
    s = r.motions["rr"]["hybrid"].servo
    assert s.confirmed is False and s.chosen == s.ranked
    runs = [a for a in s.attempts if "following_error_shaft_rad" in a]
    assert len(runs) == 2
    assert all("following error" in a["result"] for a in runs)
    assert s.attempts[-1]["result"].startswith("not tried")
    for bad in ({"max_following_error": -1.0}, {"max_confirmation_runs": 0},
                {"max_limited_share": 2.0}):
        with pytest.raises(InputError):
            DriveSizingRules(**bad)


def test_confirmation_section_validates_against_the_schema(result):
    jsonschema = pytest.importorskip("jsonschema")
    from hymac.results.figures import summary_schema

    schema = summary_schema()
    sub = {"$defs": schema["$defs"], "$ref": "#/$defs/drive_size_servo"}
    v = jsonschema.Draft202012Validator(sub)
    for arr, d in result.summary()["motions"]["rr"]["arrangements"].items():
        v.validate(d["servo"])
    bad = dict(result.summary()["motions"]["rr"]["arrangements"]["hybrid"]["servo"])
    bad["confirmation"] = {**bad["confirmation"], "status": "maybe"}
    assert not v.is_valid(bad)


def test_confirmation_rules_judge_the_shaft_and_the_whole_machine_alike():
    """One set of rules (:func:`confirmation_failures`) for the servo-shaft confirmation and
    the whole-machine run: a share above ``max_limited_share`` or an error above
    ``max_following_error`` is named; an arrangement whose machine run breaks them does not
    count as confirmed for the exit status."""
    from hymac.studies.drive_sizing import DriveSizingRules, confirmation_failures
    from hymac.studies.drive_sizing_cli import unconfirmed_motions

    rules = DriveSizingRules(max_following_error=1e-3)
    assert confirmation_failures(0.01, 0.0, 1e-3, rules) == []          # at the rules: passes
    fails = confirmation_failures(0.0113, 0.0891, 2e-3, rules)
    assert len(fails) == 3 and "current limit 1.13 %" in fails[0]
    assert "voltage limit 8.91 %" in fails[1] and "following error 0.002 rad" in fails[2]

    ok = {"servo": {"confirmation": {"status": "confirmed"}}}
    machine_bad = {**ok, "machine_closed_loop": {"verdict": "not confirmed: at its ..."}}
    machine_ok = {**ok, "machine_closed_loop": {"verdict": "confirmed"}}
    summary = {"motions": {"a": {"arrangements": {"hybrid": machine_bad,
                                                  "reversed": machine_ok}},
                           "b": {"arrangements": {"hybrid": machine_bad}},
                           "c": {"arrangements": {"hybrid": ok}}}}
    assert unconfirmed_motions(summary) == ["b"]


def test_machine_check_gives_the_verdict_of_the_sizing_rules():
    from hymac.studies.drive_sizing import DriveSizingRules, confirmation_failures
    from hymac.studies.machine_check import machine_check

    rig = load_rig(None)
    cat = load_drive_catalogue("drives-sourced.toml")
    s = size_drives(rig, cat, ["rr"]).motions["rr"]["hybrid"]
    rules = DriveSizingRules()
    d = machine_check(rig, "rr", "hybrid", s, cat, "mains", rules=rules)
    fails = confirmation_failures(d["current_limited_share"], d["voltage_limited_share"],
                                  d["following_error_rad"]["max"], rules)
    assert d["verdict"] == ("not confirmed: " + "; ".join(fails) if fails else "confirmed")
    strict = DriveSizingRules(max_following_error=d["following_error_rad"]["max"] / 2)
    d2 = machine_check(rig, "rr", "hybrid", s, cat, "mains", rules=strict)
    assert d2["verdict"].startswith("not confirmed") and "following error" in d2["verdict"]


def test_a_set_the_whole_machine_refuses_gives_way_to_the_next():
    """R-R-D on the sourced catalogue: the cheapest sets confirmed on the servo's own shaft
    (Siemens 1FK7015 behind several gearboxes) reach their current limit on more than 1 %
    of the whole machine's samples; each is excluded with the machine's reason and the
    walk goes on down the ranking until a set is confirmed in the machine too."""
    from hymac.studies.machine_check import confirm_in_machine

    rig = load_rig(None)
    cat = load_drive_catalogue("drives-sourced.toml")
    result = confirm_in_machine(size_drives(rig, cat, ["rrd"]))
    s = result.motions["rrd"]["programmable"]
    check = result.machine_checks["rrd"]["programmable"]
    refused = [a for a in s.servo.attempts
               if a["result"].startswith("confirmed on its shaft; in the whole machine not")]
    assert refused and check["refused_in_machine"] == len(refused)
    assert check["verdict"] == "confirmed" and s.servo.confirmed
    from hymac.drives.gearbox import DIRECT
    chosen = (cat.servos[s.servo.chosen[0]].name,
              ((DIRECT,) + tuple(cat.gearboxes))[s.servo.chosen[1]].name)
    assert chosen not in {(a["motor"], a["gearbox"]) for a in refused}
    assert check["servo"] == chosen[0] and check["gearbox"] == chosen[1]
    assert check["current_limited_share"] <= result.rules.max_limited_share


def test_duty_is_parsed_and_refused_by_the_field_written():
    from hymac.studies.drive_sizing import parse_duty
    assert parse_duty("S1") == 1.0
    assert parse_duty("S3:40%") == pytest.approx(0.4, rel=1e-15)
    assert parse_duty("s3:25") == pytest.approx(0.25, rel=1e-15)
    assert parse_duty("S3:100%") == 1.0
    assert parse_duty("S3:33%") == pytest.approx(0.33)           # typical, not enforced
    for bad in ("S3:0%", "S3:120%", "S3", "S2:40%", "S3:forty", "S3:nan%"):
        with pytest.raises(InputError) as e:
            parse_duty(bad, "--duty")
        assert e.value.field == "--duty" and "(0, 100]" in e.value.constraint


def test_s3_duty_through_the_api_against_the_closed_form():
    # hymac.size(duty=...) reaches DriveSizingRules.duty_factor; the S3 peak winding
    # temperature it reports is the periodic fixed point of hymac.drives.thermal.s3_peak_rise
    # on the chosen servo's cycle-mean losses (copper at the S1 steady temperature's
    # resistance), and lies between the cold ambient and the S1 steady temperature
    import hymac
    from hymac.drives.thermal import s3_peak_rise
    from hymac.drives.gearbox import DIRECT
    from hymac.studies.drive_sizing import _servo_losses, servo_operation
    r = hymac.size(None, "drives-example.toml", "rr", duty="S3:40%")
    assert r.rules.duty_factor == pytest.approx(0.4)
    s = r.motions["rr"]["hybrid"]
    d = r.summary()["motions"]["rr"]["arrangements"]["hybrid"]["duty_type"]
    assert d["type"] == "S3" and d["duty_factor"] == pytest.approx(0.4)
    m, g = s.servo.chosen
    entry = r.catalogue.servos[m]
    gear = ((DIRECT,) + tuple(r.catalogue.gearboxes))[g]
    wm, tm, _ = servo_operation(s.servo.load, entry, gear)
    net = entry.thermal
    p20, pfe = _servo_losses(entry, tm, wm)
    hot = 1.0 + net.alpha * (s.servo_thermal.steady_winding - 20.0)
    expect = net.ambient + s3_peak_rise(net, (p20 * hot, pfe), 0.4, 600.0)
    assert d["servo_peak_winding_degC"] == pytest.approx(expect, rel=1e-12)
    assert net.ambient < d["servo_peak_winding_degC"] < s.servo_thermal.steady_winding
    # at a 100 % factor the S3 fixed point is the S1 steady state with the resistance at
    # that state's temperature (the same linear solve, to rounding: 1e-9 of the rise)
    s1 = net.ambient + s3_peak_rise(net, (p20 * hot, pfe), 1.0, 600.0)
    rise = s.servo_thermal.steady_winding - net.ambient
    assert s1 == pytest.approx(s.servo_thermal.steady_winding, abs=1e-9 * rise)
    with pytest.raises(InputError) as e:
        hymac.size(None, "drives-example.toml", "rr", duty="S3:0%")
    assert e.value.field == "duty"


def test_cli_states_the_duty(tmp_path, capsys):
    from hymac.cli import main
    rc = main(["size", "--catalogue", "drives-example.toml", "--motion", "rr", "--no-figures",
               "--duty", "S3:25%", "--out", str(tmp_path), "-q"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "duty: S3 25 % of 600 s" in out and "rr    hybrid        duty      S3 25 %" in out
    assert "S3 25 % of 600 s" in (tmp_path / "report.html").read_text()
    assert json.loads((tmp_path / "summary.json").read_text())["motions"]["rr"][
        "arrangements"]["hybrid"]["duty_type"]["type"] == "S3"
    assert main(["size", "--motion", "rr", "--duty", "S3:40%", "-q",
                 "--out", str(tmp_path / "dc")]) == 2


def test_a_mixed_catalogue_makes_one_statement(tmp_path, capsys):
    """audit11 #5 for ``hymac size``: with the sourced and the example catalogue given
    together it wrote ``catalogue_kind: "example (invented values)"`` (the merged file flag)
    and "its entries are not products" on stderr and in the report although every pick was
    sourced; now the kind is the entries' (mixed) and summary.json, stderr and report.html
    make the one statement of :func:`hymac.studies.catalogue_note.catalogue_statement`."""
    import html

    from hymac.cli import main
    from hymac.results.figures import summary_schema
    rc = main(["size", "--catalogue", "drives-sourced.toml,drives-example.toml", "--motion",
               "rr", "--no-figures", "--out", str(tmp_path)])
    assert rc == 0
    err = capsys.readouterr().err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["catalogue_kind"] == "mixed"
    note = summary["catalogue_note"]
    assert note.startswith("the catalogue is mixed (sourced and example (invented values) "
                           "entries); ")
    cat = load_drive_catalogue("drives-sourced.toml", "drives-example.toml")
    example = {e.name for e in (*cat.servos, *cat.inductions) if e.example}
    chosen = [a["servo"]["chosen"]["motor"] for a in
              summary["motions"]["rr"]["arrangements"].values()]
    assert chosen and all(f"servo {m}: " in note for m in chosen)
    # "not products" exactly when a pick is an example entry
    assert ("not products" in note) == any(m in example for m in chosen)
    assert "note: " + note in err and "the catalogue is example" not in err
    report = html.unescape((tmp_path / "report.html").read_text())
    assert note in report and "the catalogue is example" not in report
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.Draft202012Validator(summary_schema()).validate(summary)
