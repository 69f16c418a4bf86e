"""``hymac two-input-size`` refuses a bad option value before it loads the machine or the
catalogue or analyses anything (audit 14: the rules, ``--cycles`` and the bus were
checked after the machine's loading, seconds on a loaded machine)."""

import pytest

from hymac.cli import main

BAD = [(["--torque-margin", "-5"], "--torque-margin"),
       (["--max-inertia-ratio", "0"], "--max-inertia-ratio"),
       (["--flywheels", "0,1e9"], "--flywheels"),
       (["--max-following-error", "-1"], "--max-following-error"),
       (["--bus-capacitance", "-1"], "--bus-capacitance"),
       (["--chopper-ratio", "5"], "--chopper-ratio"),
       (["--catalogue", ","], "--catalogue")]


@pytest.mark.parametrize("extra, option", BAD)
def test_a_bad_option_is_refused_before_any_loading(extra, option, monkeypatch, tmp_path,
                                                    capsys):
    import hymac.config_two_input as config
    import hymac.drives.drive_catalogue as catalogue

    def loaded(*_a, **_k):
        raise AssertionError("loaded before the options were checked")

    monkeypatch.setattr(config, "load_two_input", loaded)
    monkeypatch.setattr(catalogue, "load_drive_catalogue", loaded)
    rc = main(["two-input-size", "-q", "--no-figures", "--out", str(tmp_path / "o")] + extra)
    err = capsys.readouterr().err
    assert rc == 2
    assert f"error: {option} = " in err
    assert "AssertionError" not in err and not (tmp_path / "o").exists()
