"""Sizing of the thesis rig: the chosen motors pass, nothing smaller does, the verdict
follows thesis 9.2, and ``hymac size`` writes its outputs."""

import argparse
import json

import pytest

from hymac.config import load_rig
from hymac.drives.catalogue import load_catalogue
from hymac.errors import InputError
from hymac.studies.command import add_size_arguments, main_size
from hymac.studies.size_rig import size_rig


@pytest.fixture(scope="module")
def result():
    return size_rig(load_rig(), load_catalogue())   # 360 points: the dwell peaks depend on it


def test_chosen_motor_is_the_smallest_that_passes(result):
    for ms in result.motions.values():
        for table in (ms.servo, ms.constant_speed_motor):
            for sel in table.values():
                if sel.chosen is None:
                    assert not any(c.passed for c in sel.candidates)
                    continue
                k = sel.candidates.index(sel.chosen)
                assert sel.chosen.passed and not any(c.passed for c in sel.candidates[:k])
                assert all(c.passed for c in sel.chosen.checks.values())


def test_verdict_follows_thesis_9_2(result):
    # 9.2 table: hybrid servo requirement reduced for R-R, doubled for R-D-R, increased for R-R-D
    v = {k: m.verdict["hybrid_vs_programmable"] for k, m in result.motions.items()}
    assert v["rr"]["peak_power_ratio"] < 1.0 and v["rr"]["requirement"] == "reduced"
    assert v["rdr"]["peak_power_ratio"] > 1.5
    assert v["rrd"]["peak_power_ratio"] > 1.1
    # 9.2(iii): the reversed configuration multiplies the servo requirement
    for m in result.motions.values():
        assert m.verdict["reversed_vs_hybrid"]["servo_peak_power_ratio"] > 5.0
    c = result.motions["rr"].verdict["constant_speed_motor_supplies"]
    assert c["speed_rad_s"] == pytest.approx(150.6, abs=0.1)     # rig README: 150.6 rad/s


def test_servo_torque_uses_the_candidates_rotor(result):
    sel = result.motions["rr"].servo["programmable"]
    rig_js = load_rig().servo_motor.inertia
    for cand in sel.candidates:
        acc = cand.duty.acceleration
        base = result.motions["rr"].analysis.arrangements["programmable"].servo.torque
        assert cand.duty.torque == pytest.approx(base + (cand.motor.inertia - rig_js) * acc)


def test_size_command_writes_summary_and_report(tmp_path, capsys):
    p = argparse.ArgumentParser()
    add_size_arguments(p)
    code = main_size(p.parse_args(["--motion", "rr", "--out", str(tmp_path), "--no-figures"]))
    assert code == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    hyb = s["motions"]["rr"]["arrangements"]["hybrid"]["servo"]
    assert hyb["passed"] and set(hyb["checks"]) == {"peak_torque", "rms_torque", "max_speed",
                                                    "inertia_ratio", "envelope"}
    assert all("margin" in c for c in hyb["checks"].values())
    assert (tmp_path / "report.html").read_text().count("<section>") >= 2
    assert "rr" in capsys.readouterr().out
    with pytest.raises(InputError, match="motion"):    # hymac.cli.main exits 2
        main_size(p.parse_args(["--motion", "zz", "--out", str(tmp_path)]))


def test_no_servo_is_the_shunt_motor_and_none_passes_says_why(result):
    # role (hymac.drives.catalogue): the thesis' dc shunt motor cannot reverse on its supply
    for ms in result.motions.values():
        for arr, sel in ms.servo.items():
            names = [c.motor.name for c in sel.candidates]
            assert "thesis constant-speed motor (dc shunt)" not in names, arr
            assert sel.excluded == ("thesis constant-speed motor (dc shunt)",)
            if sel.chosen is None:
                why = sel.shortfall()
                best = sel.closest
                bad = [k for k, c in best.checks.items() if not c.passed]
                assert bad and all(f"{k} margin {best.checks[k].margin:.3g}" in why for k in bad)
                assert sel.as_dict()["why_none_passes"] == why
        for sel in ms.constant_speed_motor.values():
            assert not sel.excluded


def test_stdout_and_report_say_which_choices_are_illustrative(tmp_path, capsys):
    from hymac.cli import main
    assert main(["size", "--motion", "rr", "--out", str(tmp_path), "--no-figures", "-q"]) == 0
    out = capsys.readouterr().out
    note = [ln for ln in out.splitlines() if ln.startswith("note: illustrative")]
    assert len(note) == 1 and "--catalogue drives-sourced.toml" in note[0]
    assert "TM-40 (illustrative low-speed torque motor)" in note[0]
    assert "rr    reversed      servo                 NONE passes (closest " in out
    html = (tmp_path / "report.html").read_text()
    assert "invented, not products" in html and "drives-sourced.toml" in html


def test_quadrants_of_the_rr_servo_follow_thesis_7_4(result):
    # 7.4.1: the programmable drive needs two quadrants, always turning one way; the hybrid
    # servo works in all four
    s = result.summary()["motions"]["rr"]["arrangements"]
    prog = s["programmable"]["servo"]["duty"]["quadrants"]
    hyb = s["hybrid"]["servo"]["duty"]["quadrants"]
    assert prog["II"] == prog["III"] == 0.0 and prog["I"] > 0 and prog["IV"] > 0
    assert all(hyb[q] > 0.05 for q in ("I", "II", "III", "IV"))
