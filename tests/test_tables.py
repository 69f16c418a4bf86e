"""The one validation style of every file kind (hymac.tables): the field named as the user
wrote it, unknown keys refused in the same words, quantities through hymac.units."""

import pytest

from hymac.errors import InputError
from hymac.tables import Table, refuse_unknown


def test_a_table_names_fields_converts_units_and_refuses_what_it_did_not_read():
    top = Table({"servo_motor": {"resistance": "460 mohm", "colour": "red"}}, "")
    motor = top.sub("servo_motor")
    assert motor.quantity("resistance", "resistance") == pytest.approx(0.46, rel=1e-12)
    with pytest.raises(InputError) as info:
        motor.finish()
    assert info.value.field == "servo_motor.colour"
    assert info.value.constraint == "unknown key; expected one of resistance"
    with pytest.raises(InputError, match=r"^servo_motor.inertia = not given: is required"):
        motor.quantity("inertia", "inertia")


def test_refuse_unknown_speaks_as_table_finish():
    refuse_unknown({"a": 1}, ("a", "b"), "x")
    with pytest.raises(InputError) as info:
        refuse_unknown({"a": 1, "zz": 2}, ("b", "a"), "bond[1]")
    assert (info.value.field, info.value.value) == ("bond[1].zz", 2)
    assert info.value.constraint == "unknown key; expected one of a, b"
    with pytest.raises(InputError, match=r"^title2 = 'x': unknown key"):
        refuse_unknown({"title2": "x"}, ("title",), "")
    with pytest.raises(InputError, match="must be a table"):
        refuse_unknown([1], ("a",), "study")


def test_a_file_nested_deeper_than_the_limit_is_refused_naming_it(tmp_path):
    # audit 13: 20,000 nested tables [a.a.a...] ended in an internal RecursionError; arrays
    # nested 100,000 deep make the TOML parser itself recurse too deep
    from hymac.io import MAX_NESTING, read_toml
    cases = {"tables": "[" + ".".join(["a"] * 20_000) + "]\n",
             "arrays": "x = " + "[" * 100_000 + "]" * 100_000 + "\n",
             "just-over": "[" + ".".join(["a"] * MAX_NESTING) + "]\n"}
    for name, text in cases.items():
        p = tmp_path / f"{name}.toml"
        p.write_text(text)
        with pytest.raises(InputError) as info:
            read_toml("config", p)
        assert info.value.field == "config" and info.value.value == str(p)
        assert f"at most {MAX_NESTING} levels deep" in info.value.constraint
    ok = tmp_path / "ok.toml"
    ok.write_text("[" + ".".join(["a"] * (MAX_NESTING - 1)) + "]\nb = 1\n")
    assert read_toml("config", ok)[0]["a"]["a"]


def test_the_cli_refuses_deep_nesting_in_one_line(tmp_path, capsys):
    from hymac.cli import main
    p = tmp_path / "deep.toml"
    p.write_text('name = "x"\n[' + ".".join(["a"] * 20_000) + "]\n")
    assert main(["two-input", str(p), "-q", "--no-figures", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "levels deep" in err and "internal error" not in err
