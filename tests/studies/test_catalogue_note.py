"""The catalogue note of ``hymac two-input-size`` names the catalogue each pick came from
(audit: with the bundled sourced + example catalogues it said "the catalogue is example
(invented values)" although the servo and the induction motor picked were sourced)."""

import pytest

from hymac.drives.drive_catalogue import load_drive_catalogue
from hymac.studies.catalogue_note import (KINDS, catalogue_kind, catalogue_note,
                                         catalogue_statement, picks)
from hymac.studies.two_input_drive_sizing_cli import DEFAULT_CATALOGUE


@pytest.fixture(scope="module")
def catalogue():
    return load_drive_catalogue(*DEFAULT_CATALOGUE.split(","))


def _summary(servo, induction, kind="mixed"):
    arr = {"servo": {"chosen": {"motor": servo}},
           "constant_speed_motor": {"closest (none passes)": {"motor": induction}}}
    return {"catalogue_kind": kind,
            "motions": {"press": {"arrangements": {"hybrid": arr}},
                        "slow": {"arrangements": {"hybrid": arr}}}}


def _entry(items, example):
    return next(e for e in items if e.example is example and not e.generated)


def test_sourced_picks_are_not_called_invented(catalogue):
    s, i = _entry(catalogue.servos, False), _entry(catalogue.inductions, False)
    note = catalogue_note(_summary(s.name, i.name), catalogue)
    assert "every pick is a sourced entry" in note
    assert f"servo {s.name}: sourced" in note and f"constant-speed motor {i.name}: sourced" in note
    assert "the catalogue is example" not in note and "not products" not in note
    assert note.startswith("note: the catalogue is mixed (sourced and example (invented "
                           "values) entries); every pick")


def test_an_example_pick_is_named_as_such(catalogue):
    s, i = _entry(catalogue.servos, False), _entry(catalogue.inductions, True)
    note = catalogue_note(_summary(s.name, i.name), catalogue)
    assert f"constant-speed motor {i.name}: example (invented values)" in note
    assert f"servo {s.name}: sourced" in note and "not products" in note


def test_picks_are_listed_once_and_a_sourced_catalogue_has_no_note(catalogue):
    assert picks(_summary("a", "b")) == [("servo", "a"), ("constant-speed motor", "b")]
    assert catalogue_note(_summary("a", "b", "sourced"), catalogue) is None
    assert "not products" in catalogue_note(_summary("a", "b", KINDS[1]), catalogue)
    assert "no motor was picked" in catalogue_note(_summary("a", "b"), catalogue)


def test_the_kind_is_the_entries_own(catalogue):
    # audit11 #5: the bundled sourced + example catalogues were called "example (invented
    # values)" in summary.json and the report (the merged file flag: any file's) while
    # every pick was sourced; the kind is now the entries': one kind, or mixed
    import dataclasses
    from hymac.drives.drive_catalogue import load_drive_catalogue
    assert catalogue.example is True                   # the merged file flag, as before
    assert catalogue_kind(catalogue) == "mixed"
    assert catalogue_kind(load_drive_catalogue("drives-sourced.toml")) == "sourced"
    assert catalogue_kind(load_drive_catalogue("drives-example.toml")) == KINDS[1]
    only = dataclasses.replace(catalogue, servos=tuple(e for e in catalogue.servos if e.example),
                               inductions=tuple(e for e in catalogue.inductions if e.example))
    assert catalogue_kind(only) == KINDS[1]
    empty = dataclasses.replace(catalogue, servos=(), inductions=())
    assert catalogue_kind(empty) == KINDS[1]           # no motors: the file flags
    assert catalogue_note(_summary("a", "b"), catalogue) == \
        "note: " + catalogue_statement(_summary("a", "b"), catalogue)
