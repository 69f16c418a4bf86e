"""``hymac examples [DIR]`` and the packaging of ``examples/`` as ``hymac.examples``
(issue "One front door", item 1)."""

import tomllib
from pathlib import Path

import pytest
from setuptools import find_namespace_packages

from hymac import cli
from hymac.errors import InputError
from hymac.examples_command import SUFFIXES, copy_examples, example_files, examples_root

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _on_disk() -> list[str]:
    return sorted(p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*")
                  if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts
                  and p.name != "__init__.py")


def test_every_example_file_is_listed():
    assert Path(str(examples_root())) == EXAMPLES
    assert example_files() == _on_disk()
    assert "dwell-cure.toml" in example_files() and "studies/rr-gear-ratios.toml" in example_files()


def test_copy_then_refuse_then_force(tmp_path, capsys):
    dest = tmp_path / "ex"
    assert cli.main(["examples", str(dest), "-q"]) == 0
    for rel in _on_disk():
        assert (dest / rel).read_bytes() == (EXAMPLES / rel).read_bytes()
    (dest / "dwell-cure.toml").write_text("# edited\n")
    capsys.readouterr()
    assert cli.main(["examples", str(dest)]) == 2           # nothing overwritten
    err = capsys.readouterr().err
    assert "--force" in err and "already holds" in err and "Traceback" not in err
    assert (dest / "dwell-cure.toml").read_text() == "# edited\n"
    assert cli.main(["examples", str(dest), "--force", "-q"]) == 0
    assert (dest / "dwell-cure.toml").read_bytes() == (EXAMPLES / "dwell-cure.toml").read_bytes()


def test_a_file_as_target_and_the_source_itself_are_refused(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(InputError, match="DIR.*is a file"):
        copy_examples(f)
    with pytest.raises(InputError, match="bundled examples folder itself"):
        copy_examples(EXAMPLES, force=True)


def test_a_copied_study_runs_from_its_copy(tmp_path):
    """The study files name their rig relative to themselves: the copy keeps that."""
    from hymac.studies.study import load_study
    copy_examples(tmp_path)
    study = load_study(tmp_path / "studies" / "four-bar-swing-lhs.toml")
    assert study.name


def test_the_listed_packages_are_the_source_tree():
    """pyproject lists the packages (package-dir maps hymac.examples onto examples/): a
    package added under src/ or examples/ must be added to the list."""
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert conf["package-dir"] == {"": "src", "hymac.examples": "examples"}
    expected = set(find_namespace_packages(str(ROOT / "src"), include=["hymac*"]))
    expected |= {"hymac.examples"} | {f"hymac.examples.{p}" for p in
                                      find_namespace_packages(str(EXAMPLES))
                                      if "__pycache__" not in p}
    assert set(conf["packages"]) == expected, "update [tool.setuptools] packages in pyproject.toml"


def test_the_package_data_globs_take_every_example():
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    globs = conf["package-data"]["hymac.examples"]
    taken = {p.relative_to(EXAMPLES).as_posix() for g in globs for p in EXAMPLES.glob(g)}
    assert set(_on_disk()) <= taken


def test_the_wheel_ships_every_example(tmp_path):
    """Build the wheel as a user would (no isolation: the build tools of this environment)
    and look inside: every example file is there under hymac/examples/."""
    import subprocess
    import sys
    import zipfile
    out = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                          "-q", str(ROOT), "-w", str(tmp_path)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    (wheel,) = tmp_path.glob("hymac-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for rel in _on_disk():
        assert f"hymac/examples/{rel}" in names, rel
    assert "hymac/examples/__init__.py" in names and "hymac/py.typed" in names
    assert "hymac/data/thesis-rig.toml" in names


def test_list_copies_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["examples", "--list"]) == 0
    assert capsys.readouterr().out.split() == _on_disk()
    assert list(tmp_path.iterdir()) == []


def test_bundled_rigs_equal_their_example_copies():
    """The rigs a command uses by default (hymac.data) are the files `hymac examples`
    copies (examples/), byte for byte: a user editing the copy starts from the default."""
    root = Path(__file__).resolve().parents[1]
    for name in ("thesis-rig.toml", "seven-link-press.toml"):
        assert (root / "src/hymac/data" / name).read_bytes() == \
            (root / "examples" / name).read_bytes(), name


def _every_file() -> list[str]:
    """Every file of examples/ but caches and the package marker, whatever its suffix (not
    filtered by SUFFIXES: a data file an example reads must be copied too)."""
    return sorted(p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts
                  and not any(part.startswith(".") for part in p.relative_to(EXAMPLES).parts)
                  and p.name != "__init__.py")


def _file_names(value):
    """String values of a parsed TOML that name a file (a path with a file suffix)."""
    if isinstance(value, dict):
        for v in value.values():
            yield from _file_names(v)
    elif isinstance(value, list):
        for v in value:
            yield from _file_names(v)
    elif isinstance(value, str) and Path(value).suffix in (".toml", ".csv", ".json", ".py") \
            and " " not in value:
        yield value


def test_every_example_and_every_file_it_reads_is_copied_and_loads(tmp_path):
    """The copy is complete: every file of examples/ is there, every file an example names
    (a study's config, a path's points_file) exists beside it, and every copied rig, machine,
    study and bond graph loads from the copy."""
    from hymac.bondgraph.toml_io import load as load_graph
    from hymac.config import load_rig
    from hymac.config_two_input import load_two_input
    from hymac.studies.study import load_study
    copy_examples(tmp_path)
    copied = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")
                    if p.is_file())
    assert copied == _every_file()
    assert "five-bar-path.csv" in copied
    kinds = set()
    for p in sorted(tmp_path.rglob("*.toml")):
        data = tomllib.loads(p.read_text())
        for name in _file_names(data):
            assert (p.parent / name).is_file(), f"{p.name} names {name}, not copied"
        if "five_bar" in data or "seven_link" in data:
            load_two_input(p)
            kinds.add("two-input")
        elif "slider_crank" in data or "four_bar" in data:
            load_rig(p)
            kinds.add("rig")
        elif "study" in data:
            load_study(p, optimiser="optimise" in data)
            kinds.add("study")
        elif "graph" in data:
            load_graph(p)
            kinds.add("bond graph")
        else:
            raise AssertionError(f"{p.name}: not a rig, machine, study or bond graph")
    assert kinds == {"two-input", "rig", "study", "bond graph"}
