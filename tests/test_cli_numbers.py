"""Every number option of every command reads its text by the one number grammar and
character whitelist (:func:`hymac._validate.number`), not by ``float()``/``int()``, which
take ``'６０'`` and other Unicode digits, ``'1_000'``, spaces, ``'nan'`` and ``'inf'``.  The
options are found in the parsers themselves, so a new option is covered without a list."""

import argparse
import importlib.util

import pytest

from hymac import cli, console

COMMANDS = ["analyse", "motion", *cli.EXTERNAL]

#: Text float() or int() took, and the words of the refusal (after the quoted value).
NOT_REAL = {"６０": "'６' (U+FF16) is not an ASCII character",          # full-width
            "٦٠": "'٦' (U+0666) is not an ASCII character",             # Arabic-Indic
            "१.5": "'१' (U+0967) is not an ASCII character",            # Devanagari
            "1_000": "not nan, inf or 1_000)", "nan": "not nan, inf or 1_000)",
            "inf": "not nan, inf or 1_000)", "-Infinity": "not nan, inf or 1_000)",
            " 60": "not nan, inf or 1_000)", "1e999": "must be finite (at most 1.8e308 in magnitude)"}
NOT_WHOLE = {"６０": "'６' (U+FF16) is not an ASCII character",
             "٣": "'٣' (U+0663) is not an ASCII character",
             "1_000": "(60, -2; not 1_000 or 1e3)", "1e3": "(60, -2; not 1_000 or 1e3)",
             "2.0": "(60, -2; not 1_000 or 1e3)", "+ 1": "(60, -2; not 1_000 or 1e3)"}


def _parser(name):
    extra, modules = cli.NEEDS_EXTRA.get(name, (None, ()))
    if any(importlib.util.find_spec(m) is None for m in modules):
        pytest.skip(f"{name} needs the {extra} extra")
    return cli.build_parser([name])


def _numbers(parser, name):
    """``(option, whole)`` of every number option of sub-command ``name``."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return [(a.option_strings[-1], a.type is console.whole_option)
            for a in sub.choices[name]._actions
            if a.option_strings and a.type in (console.real_option, console.whole_option)]


def _refusal(parser, argv, capsys) -> str:
    with pytest.raises(SystemExit) as exit_:
        parser.parse_known_args(argv)
    assert exit_.value.code == console.BAD_INPUT
    return capsys.readouterr().err.strip().splitlines()[-1]


def test_no_option_of_any_command_reads_a_number_with_float_or_int():
    found = {}
    for name in COMMANDS:
        extra, modules = cli.NEEDS_EXTRA.get(name, (None, ()))
        if any(importlib.util.find_spec(m) is None for m in modules):
            continue
        parser = cli.build_parser([name])
        stack = [parser]
        while stack:
            p = stack.pop()
            for a in p._actions:
                assert a.type not in (float, int), (name, a.option_strings)
                if isinstance(a, argparse._SubParsersAction):
                    stack.extend(c for n, c in a.choices.items() if n == name)
        found[name] = _numbers(parser, name)
    # the walk finds the options a person knows of (it does not only find nothing)
    assert ("--margin-deg", False) in found["two-input"]
    assert ("--points", True) in found["two-input"] and ("--gains", False) in found["tune"]
    assert sum(map(len, found.values())) >= 50


@pytest.mark.parametrize("name", COMMANDS)
def test_every_number_option_refuses_what_float_took(name, capsys):
    parser = _parser(name)
    options = _numbers(parser, name)
    if name in ("examples",):
        assert not options
    for option, whole in options:
        for text, says in (NOT_WHOLE if whole else NOT_REAL).items():
            line = _refusal(parser, [name, f"{option}={text}"], capsys)
            assert line.startswith(f"hymac {name}: error: argument {option}: {text!r}: must be "), line
            assert line.endswith(says), line


@pytest.mark.parametrize("name", COMMANDS)
def test_every_number_option_still_reads_plain_numbers(name):
    parser = _parser(name)
    for option, whole in _numbers(parser, name):
        for text, value in ((("1", 1), ("+1", 1), ("0", 0)) if whole else
                            (("60", 60.0), ("-1.5e-3", -1.5e-3), (".5", 0.5), ("2.", 2.0),
                             ("1E2", 100.0))):
            required = [a for a in _sub(parser, name)._actions
                        if not a.option_strings and a.nargs is None]   # STUDY of a sweep
            args, _ = parser.parse_known_args([name, f"{option}={text}", *("x" for _ in required)])
            got = getattr(args, next(a.dest for a in _sub(parser, name)._actions
                                     if option in a.option_strings))
            got = got[0] if isinstance(got, list) else got
            assert got == value and type(got) is type(value), (option, text, got)


def _sub(parser, name):
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def test_the_command_line_exits_2_naming_option_value_and_rule(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)             # float() took it: the run wrote hymac-out/ here
    with pytest.raises(SystemExit) as exit_:
        cli.main(["two-input", "--margin-deg", "６０", "--no-figures", "--out", str(tmp_path)])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "hymac two-input: error: argument --margin-deg: '６０': must be a number written in "
        "ASCII digits 0-9, with an optional sign, decimal point and exponent (60, -1.5, "
        "2e-3; not nan, inf or 1_000); '６' (U+FF16) is not an ASCII character")
