"""I/O and sizes (issue 11, item 3): broken files, unusable --out and absurd counts are
exit 2 with one line naming the path or option and the reason -- before any computing."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from hymac._validate import COUNT_LIMITS, count
from hymac.cli import main
from hymac.drivetrain.differential import Differential
from hymac.errors import InputError
from hymac.io import check_output_dir, read_text, write_json
from hymac.studies.sweep import check_scheduler

ROOT = Path(__file__).resolve().parents[1]
RIG = (ROOT / "src/hymac/data/thesis-rig.toml").read_bytes()


def _files(tmp_path: Path) -> dict[str, bytes]:
    return {
        "latin1.toml": "# caf\u00e9 du coin\n".encode("latin-1") + RIG,
        "utf16.toml": RIG.decode().encode("utf-16"),
        "binary.toml": bytes(range(256)) * 4,
        "empty-but-bom.toml": b"\xef\xbb\xbf",
    }


@pytest.mark.parametrize("name,reason", [("latin1.toml", "not UTF-8 text (byte 0xe9 on line 1)"),
                                         ("utf16.toml", "UTF-16 encoded"),
                                         ("binary.toml", "not a text file")])
def test_undecodable_files_are_named(tmp_path, name, reason, capsys):
    p = tmp_path / name
    p.write_bytes(_files(tmp_path)[name])
    with pytest.raises(InputError, match=re.escape(reason)) as info:
        read_text("config", p)
    assert info.value.field == "config" and str(p) in str(info.value)
    assert main(["analyse", str(p), "--no-figures", "-q", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert reason.split(" (")[0] in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
    assert main(["size", "--catalogue", str(p), "--out", str(tmp_path / "o")]) == 2
    assert "catalogue" in capsys.readouterr().err


def test_utf8_bom_is_accepted(tmp_path):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + RIG)
    assert read_text("config", p) == RIG.decode()
    from hymac.config import load_rig
    assert load_rig(p).name == "bom"


def test_directory_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="is a directory, not a file"):
        read_text("config", tmp_path)
    with pytest.raises(InputError, match="no such file"):
        read_text("config", tmp_path / "missing.toml")


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_unreadable_file(tmp_path):
    p = tmp_path / "secret.toml"
    p.write_bytes(RIG)
    p.chmod(0)
    with pytest.raises(InputError, match="permission denied"):
        read_text("config", p)


def test_out_that_is_a_file_or_under_a_file_is_refused_before_computing(tmp_path, capsys):
    f = tmp_path / "a-file"
    f.write_text("keep me")
    for out, why in ((f, "is a file"), (f / "sub", "lies under the file")):
        with pytest.raises(InputError, match=why):
            check_output_dir(out)
        # analyse would take seconds; the refusal is immediate and leaves the file alone
        assert main(["analyse", "--out", str(out), "-q"]) == 2
        assert why in capsys.readouterr().err
    assert f.read_text() == "keep me"


def test_out_check_creates_nothing(tmp_path):
    target = tmp_path / "new" / "deeper"
    assert check_output_dir(target) == target
    assert not (tmp_path / "new").exists()
    with pytest.raises(InputError, match="cannot be written"):
        check_output_dir("/proc/hymac-cannot-be-here")


@pytest.mark.parametrize("argv", [
    ["analyse", "--points", "1000000000"], ["motion", "--points", "1000000000"],
    ["simulate", "--cycles", "1000000000"], ["simulate", "--inner-steps", "1000000000"],
    ["simulate", "--kernel-table", "1000000000"], ["simulate", "--max-cycles", "1000000000"],
    ["control", "--cycles", "1000000000"], ["tune", "--cycles", "1000000000"],
    ["export-cam", "--points", "1000000000"],
    ["bondgraph", "--samples", "1000000000"], ["analyse", "--points", "3"],
])
def test_every_count_option_has_a_limit(argv, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and argv[1] in err
    assert not (tmp_path / "o").exists()


def test_limits_are_documented_and_enforced():
    for option, (lo, hi, why) in COUNT_LIMITS.items():
        assert lo <= hi and why
        assert count(option, hi) == hi
        with pytest.raises(InputError, match=f"<= {hi:,}"):
            count(option, hi + 1)
        with pytest.raises(InputError, match="whole number"):
            count(option, "10")


def test_tooth_counts_must_be_numbers():
    with pytest.raises(InputError, match=r"differential.teeth.A = '40'"):
        Differential.from_teeth("40", 23, 31, 62)
    with pytest.raises(InputError, match="teeth.b"):
        Differential.from_teeth(40, 23.5, 31, 62)


@pytest.mark.parametrize("address,why", [("nohost", "with a port"), ("tcp://host", "with a port"),
                                         ("tcp://host:99999", "port must be"), ("", "with a port"),
                                         (None, "with a port")])
def test_scheduler_addresses(address, why):
    with pytest.raises(InputError, match=why) as info:
        check_scheduler(address)
    assert info.value.field == "--scheduler"
    assert check_scheduler("tcp://127.0.0.1:8786") == "tcp://127.0.0.1:8786"
    assert check_scheduler("[::1]:8786") == "[::1]:8786"


def test_unreachable_scheduler_is_one_line(tmp_path):
    study = ROOT / "examples/studies/rr-gear-ratios.toml"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    p = subprocess.run([sys.executable, "-m", "hymac", "sweep", str(study), "--scheduler",
                        "tcp://127.0.0.1:9", "--out", str(tmp_path / "o"), "--no-figures"],
                       env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("hymac")]
    assert len(lines) == 1 and "cannot be reached" in lines[0]
    assert "Traceback" not in p.stderr


def test_json_never_holds_nan(tmp_path):
    import json
    import math
    path = write_json(tmp_path / "s.json", {"a": math.inf, "b": [1.0, math.nan]})
    assert json.loads(path.read_text()) == {"a": None, "b": [1.0, None]}


# ------------------------------------------------------------------ names that name files
# audit 13, item 1: a motion or path name (a TOML key) became a file name as written, so
# [motions."/tmp/x/ABSOLUTE"] wrote ABSOLUTE.csv/.png/.gif into /tmp/x (exit 0, not in the
# manifest) and "../../x" escaped the staging folder.  Names are checked when parsed
# (hymac._validate.file_name) and every writer builds its path with hymac.io.output_file.
EXAMPLES = ROOT / "examples"
_HOSTILE_NAMES = ["/tmp/hymac-audit/ABSOLUTE", "../../../../tmp/hymac-audit/UP", "a/b", "..",
                  ".hidden", "a..b", "<b>x</b>", "x" * 65, "", "caf\u00e9", "-lead"]


@pytest.mark.parametrize("name", _HOSTILE_NAMES)
def test_a_name_that_is_not_a_plain_file_name_is_refused(name):
    from hymac._validate import NAME_RULE, file_name
    with pytest.raises(InputError) as info:
        file_name("[motions] key", name)
    assert info.value.field == "[motions] key" and info.value.value == name
    assert info.value.constraint == NAME_RULE


def test_every_bundled_and_example_name_is_a_file_name():
    import tomllib
    from hymac._validate import file_name
    files = [*EXAMPLES.glob("*.toml"), *(ROOT / "src/hymac/data").glob("*.toml")]
    seen = set()
    for f in files:
        data = tomllib.loads(f.read_text())
        for table in ("motions", "paths"):
            for key in data.get(table, {}):
                seen.add(file_name(f"{f.name} [{table}]", key))
    assert {"rr", "rdr", "lift", "press", "loop"} <= seen


def _example_with_key(tmp_path, example, table, old, new):
    text = (EXAMPLES / example).read_text()
    assert f"[{table}.{old}]" in text
    p = tmp_path / example
    p.write_text(text.replace(f"[{table}.{old}]", f'[{table}."{new}"]')
                 .replace(f"[{table}.{old}.", f'[{table}."{new}".'))
    for extra in EXAMPLES.glob("*.csv"):                  # a path's points_file
        (tmp_path / extra.name).write_bytes(extra.read_bytes())
    return p


@pytest.mark.parametrize("example,table,old", [("five-bar.toml", "motions", "lift"),
                                               ("five-bar-path.toml", "paths", "loop")])
@pytest.mark.parametrize("name", ["ABSOLUTE", "../../../../UP"])
def test_two_input_writes_nothing_outside_out_for_a_hostile_name(tmp_path, capsys, example,
                                                                  table, old, name):
    target = tmp_path / "elsewhere"
    target.mkdir()
    name = str(target / name) if name == "ABSOLUTE" else name
    p = _example_with_key(tmp_path, example, table, old, name)
    out = tmp_path / "deep" / "o"
    assert main(["two-input", str(p), "-q", "--frames", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"[{table}] key = {name!r}: must be a name of letters" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(target.iterdir()) == [] and not (tmp_path / "UP.csv").exists()
    assert not any(tmp_path.glob("**/*UP*")) and not out.exists()


def test_analyse_refuses_an_absolute_motion_name_of_a_rig(tmp_path, capsys):
    target = tmp_path / "elsewhere"
    target.mkdir()
    p = tmp_path / "rig.toml"
    text = RIG.decode()
    assert "[motions.rr]" in text
    p.write_text(text.replace("[motions.rr]", f'[motions."{target}/ANALYSE_ABS"]')
                 .replace("[motions.rr.", f'[motions."{target}/ANALYSE_ABS".'))
    assert main(["analyse", str(p), "-q", "--no-figures", "--out", str(tmp_path / "o")]) == 2
    assert "[motions] key = " in capsys.readouterr().err
    assert list(target.iterdir()) == []


# audit 14, item 1: a study's [study] name became the folder under hymac-out/<command>/
# unchecked: name = "/tmp/x/EVIL" wrote the report there, "../../../../tmp/x/EVIL" climbed
# out of hymac-out.  It is a file name as the keys of [motions], and the default folder is
# built by output_file.
_STUDY = """
[study]
name = {name!r}
motion = "rr"
points = 90
{extra}
[[parameter]]
field = "differential.basic_ratio"
{bounds}
"""


@pytest.mark.parametrize("command", ["sweep", "optimise"])
@pytest.mark.parametrize("name", ["ABSOLUTE", "../../../../UP", "a/b", ".."])
def test_a_study_name_writes_nothing_outside_hymac_out(tmp_path, monkeypatch, capsys, command,
                                                       name):
    target = tmp_path / "elsewhere"
    target.mkdir()
    name = str(target / "EVIL") if name == "ABSOLUTE" else name
    work = tmp_path / "a" / "b" / "c" / "d"
    work.mkdir(parents=True)
    extra, bounds = (("[sampling]\nmethod = 'grid'", "values = [0.7]") if command == "sweep"
                     else ("", "low = 0.6\nhigh = 0.8\n[optimise]\nmaxiter = 1"))
    (work / "s.toml").write_text(_STUDY.format(name=name, extra=extra, bounds=bounds))
    monkeypatch.chdir(work)
    argv = [command, "s.toml", "-q", "--no-figures"]
    assert main(argv + (["--scheduler", "synchronous"] if command == "sweep" else [])) == 2
    err = capsys.readouterr().err
    assert f"study.name = {name!r}: must be a name of letters" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(target.iterdir()) == [] and not any(tmp_path.glob("**/UP"))
    assert not (work / "hymac-out").exists()


def test_the_default_study_folder_is_built_by_the_writers_check():
    # a Study built without parse_study (the API) cannot leave hymac-out either
    from types import SimpleNamespace
    from hymac.studies.command import _default_out
    with pytest.raises(InputError) as info:
        _default_out("sweep", SimpleNamespace(name="../../../../tmp/UP"))
    assert info.value.field == "study.name" and "must stay inside" in info.value.constraint
    assert _default_out("optimise", SimpleNamespace(name="ok")) == Path("hymac-out/optimise/ok")


@pytest.mark.parametrize("name", ["ABSOLUTE", "../../../../UP"])
def test_a_bond_graph_name_writes_nothing_outside_out(tmp_path, capsys, name):
    # [graph] name = ... names <name>.toml, <name>_causal.svg ... in --out
    target = tmp_path / "elsewhere"
    target.mkdir()
    name = str(target / "EVIL") if name == "ABSOLUTE" else name
    text = (EXAMPLES / "bondgraph/dc_motor_position.toml").read_text()
    assert 'name = "dc-motor-position"' in text
    model = tmp_path / "g.toml"
    model.write_text(text.replace('name = "dc-motor-position"', f"name = {name!r}", 1))
    out = tmp_path / "a" / "b" / "o"
    assert main(["bondgraph", "--model", str(model), "--out", str(out), "-q",
                 "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert f"graph.name = {name!r}: must be a name of letters" in err
    assert list(target.iterdir()) == [] and not any(tmp_path.glob("**/UP*"))


def test_every_example_study_name_is_a_file_name():
    import tomllib
    from hymac._validate import file_name
    studies = [tomllib.loads(f.read_text()) for f in (EXAMPLES / "studies").glob("*.toml")]
    names = [file_name("study.name", s["study"]["name"]) for s in studies if "study" in s]
    assert len(names) >= 10

@pytest.mark.parametrize("name", ["../x.csv", "/tmp/x.csv", "a/b.csv", "..", ".", ""])
def test_the_writer_refuses_a_file_outside_its_folder(tmp_path, name):
    from hymac.io import output_file
    with pytest.raises(InputError, match="must stay inside the output folder"):
        output_file(tmp_path, name)
    assert output_file(tmp_path, "lift-positions") == tmp_path / "lift-positions"


def test_the_writer_refuses_a_symbolic_link_out_of_its_folder(tmp_path):
    from hymac.io import output_file
    out, elsewhere = tmp_path / "o", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / "lift.csv").symlink_to(elsewhere / "lift.csv")
    with pytest.raises(InputError, match="must stay inside the output folder"):
        output_file(out, "lift.csv")


# ------------------------------------------------------------- files that are not files
# audit 13, item 3: points_file naming a FIFO hung for ever; --drive-catalogue /dev/zero
# said "no such file".  read_text opens without blocking and refuses anything but a
# regular file, naming what it is.
def test_a_fifo_is_refused_at_once_not_waited_on(tmp_path):
    fifo = tmp_path / "points.csv"
    os.mkfifo(fifo)
    code = ("import sys\nfrom hymac.io import read_text\nfrom hymac.errors import InputError\n"
            "try:\n    read_text('paths.loop.points_file', sys.argv[1])\n"
            "except InputError as e:\n    print(e)\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    p = subprocess.run([sys.executable, "-c", code, str(fifo)], env=env, capture_output=True,
                       text=True, timeout=60)
    assert p.stdout.strip() == (f"paths.loop.points_file = {str(fifo)!r}: is a named pipe "
                                "(FIFO), not a regular file")


def test_a_fifo_as_a_path_points_file_exits_2(tmp_path):
    text = (ROOT / "examples/five-bar-path.toml").read_text()
    assert '"five-bar-path.csv"' in text
    os.mkfifo(tmp_path / "fifo.csv")
    (tmp_path / "m.toml").write_text(text.replace('"five-bar-path.csv"', '"fifo.csv"'))
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    p = subprocess.run([sys.executable, "-m", "hymac", "two-input", str(tmp_path / "m.toml"),
                        "-q", "--no-figures", "--out", str(tmp_path / "o")], env=env,
                       capture_output=True, text=True, timeout=120)     # it used to hang
    assert p.returncode == 2
    assert p.stderr.strip().endswith("fifo.csv': is a named pipe (FIFO), not a regular file")


@pytest.mark.parametrize("path,what", [("/dev/zero", "a character device"),
                                       ("/dev/null", "a character device")])
def test_a_device_is_named_as_one(path, what):
    from hymac.drives.drive_catalogue import load_drive_catalogue
    with pytest.raises(InputError) as info:
        read_text("config", path)
    assert info.value.constraint == f"is {what}, not a regular file"
    with pytest.raises(InputError) as info:
        load_drive_catalogue(path)
    assert (info.value.field, info.value.constraint) == ("catalogue",
                                                         f"is {what}, not a regular file")
