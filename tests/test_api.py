"""The Python front door (issue "One front door", item 3): ``import hymac`` stays light,
``dir(hymac)`` lists the API, and each function does what its command does."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hymac
from hymac.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numpy", "numba", "scipy", "sympy", "matplotlib", "dask", "pyarrow", "pandas")
KNOTS = [[0, 0, 0, 0], [0.3, 0.12, 0, 0], [0.6, 0, 0, 0]]


def test_import_hymac_is_light_and_dir_lists_the_front_door():
    probe = ("import sys, hymac; names = dir(hymac); "
             f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))); "
             "print(names)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out[0] == "[]"
    for name in ("load_rig", "with_motion", "analyse", "simulate", "size", "to_dataframe",
                 "load_machine", "analyse_machine", "simulate_machine", "Rig", "InputError"):
        assert name in out[1]


def test_the_lazy_names_are_the_real_objects():
    from hymac.analysis.analyse import AnalysisResult
    from hymac.rig import Rig
    assert hymac.Rig is Rig
    assert isinstance(hymac.analyse(None, "rr", points=64), AnalysisResult)
    with pytest.raises(AttributeError):
        hymac.no_such_name  # noqa: B018


def test_help_points_at_docs_that_exist():
    doc = hymac.__doc__
    for rel in re.findall(r"``(docs/[^`]+)``", doc):
        assert (ROOT / rel).is_file(), rel


def test_with_motion_equals_the_same_motion_in_a_config():
    """A motion given to with_motion and the same table in a TOML parse to the same
    profile (same validation path, thesis eq. 2.13 quintics)."""
    from hymac.config import parse_motions
    rig = hymac.load_rig().with_motion("slow", knots=KNOTS, period=0.6)
    ref = parse_motions({"slow": {"knots": KNOTS, "period": 0.6}})["slow"]
    t = np.linspace(0, 0.6, 97)
    a, b = rig.motions["slow"].profile.evaluate(t), ref.profile.evaluate(t)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.a, b.a)
    assert "rr" in rig.motions and "slow" not in hymac.load_rig().motions


def test_with_motion_units_and_numpy_rows():
    rig = hymac.load_rig()
    a = hymac.with_motion(rig, "m", knots=np.array(KNOTS, float))
    b = hymac.with_motion(rig, "m", knots=[[0, 0, 0, 0], ["300 ms", "120 mm", 0, 0], ["0.6 s", 0, 0, 0]])
    c = hymac.with_motion(rig, "m", knots=[[0, 0, 0, 0], [300, 120, 0, 0], [600, 0, 0, 0]],
                          knot_units=["ms", "mm", "mm/s", "m/s^2"])
    t = np.linspace(0, 0.6, 31)
    for r in (b, c):
        assert np.allclose(r.motions["m"].profile.evaluate(t).x,
                           a.motions["m"].profile.evaluate(t).x, rtol=0, atol=1e-15)


@pytest.mark.parametrize("kw, field", [
    ({"knots": [[0, 0, 0, 0], [0.3, 0.12, 0, -40], [0.6, 0, 0, 0]]}, "motions.bad.knots"),
    ({"knots": [[0, 0, 0, 0], [0.3, "12 kg", 0, 0], [0.6, 0, 0, 0]]}, r"motions.bad.knots\[1\]\[1\]"),
    ({"knots": [[0, 0, 0]]}, "motions.bad.knots"),
    ({}, "motions.bad"),
    ({"knots": KNOTS, "gains": "nope"}, "gains"),
    ({"knots": KNOTS, "gains": {"Kg1": 1}}, "gains"),
    ({"knots": KNOTS, "constant_speed": -1.0}, "motions.bad.constant_speed"),
])
def test_with_motion_names_the_field(kw, field):
    with pytest.raises(InputError, match=f"^{field}"):
        hymac.with_motion(None, "bad", **kw)


def test_with_motion_gains_by_name_and_mapping():
    rig = hymac.load_rig()
    r1 = rig.with_motion("m", knots=KNOTS, gains="rdr")
    r2 = rig.with_motion("m", knots=KNOTS, gains={"Kg1": "100 V", "Kg2": 100, "Kv2": 0.4})
    assert r1.gains["m"] == rig.gains["rdr"]
    assert (r2.gains["m"].Kg1, r2.gains["m"].Kg2, r2.gains["m"].Kv2) == (100.0, 100.0, 0.4)


def test_analyse_equals_the_orchestrator():
    from hymac.analysis.analyse import analyse
    rig = hymac.load_rig()
    a = hymac.analyse(rig, "rr,rdr", arrangements="hybrid,programmable", points=90)
    b = analyse(rig, ["rr", "rdr"], arrangements=["hybrid", "programmable"], points=90)
    assert list(a.motions) == ["rr", "rdr"]
    for n in a.motions:
        assert np.array_equal(a.motions[n].arrangements["hybrid"].servo.torque,
                              b.motions[n].arrangements["hybrid"].servo.torque)


def test_a_bad_motion_selection_names_the_argument_not_a_cli_option():
    rig = hymac.load_rig()
    for motions in ("nonexistent", ["nonexistent"]):
        with pytest.raises(InputError, match=r"^motions = 'nonexistent'"):
            hymac.analyse(rig, motions)


def test_analyse_writes_the_report_on_request(tmp_path):
    hymac.analyse(None, "rr", points=64, out=tmp_path, figures=False)
    assert (tmp_path / "summary.json").is_file()


@pytest.mark.parametrize("kw, field", [
    ({"motion": "nope"}, "motion"), ({"arrangement": "constant"}, "arrangement"),
    ({"command": "x"}, "command"), ({"start": "x"}, "start"), ({"cycles": 0}, "cycles"),
    ({"cycles": 10**6}, "cycles"), ({"inner_steps": 2.5}, "inner_steps"),
    ({"kernel_table": 4}, "kernel_table"),
])
def test_simulate_refuses_bad_arguments(kw, field):
    with pytest.raises(InputError, match=f"^{field} ="):
        hymac.simulate(None, **kw)


def test_simulate_is_the_command_route():
    """hymac.simulate builds the run as `hymac simulate` does (motion_setup + run):
    the same run to the bit."""
    from hymac.simulation.cases import motion_setup
    rig = hymac.load_rig()
    a = hymac.simulate(rig, "rr", cycles=1)
    b = motion_setup(rig, "rr", "hybrid", cam=True).run(start="rest", cycles=1)
    assert a.name == b.name == "rr-hybrid-cam"
    assert np.array_equal(a.series["torque2"], b.series["torque2"])


def test_size_picks_motors():
    res = hymac.size(None, motions="rr", points=90)
    assert res.motions["rr"].servo["hybrid"].chosen is not None
    with pytest.raises(InputError, match="^bogus"):
        hymac.size(None, motions="rr", bogus=1)


def test_the_rig_argument_is_checked():
    with pytest.raises(InputError, match="^rig ="):
        hymac.analyse(42)


def test_the_readme_script_runs(capsys):
    """The script of the README's "Scripting" section, as written."""
    pytest.importorskip("pandas")
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Scripting"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 12
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "peak_power_ratio" in out and "rms" in out


def test_numpy_scalars_and_a_load_are_taken():
    rig = hymac.with_motion(None, "m", knots=[[np.int64(0), 0, 0, 0], [np.float32(0.3), 0.12, 0, 0],
                                              [0.6, 0, 0, 0]],
                            load={"position": np.array([0.0, 0.06, 0.12]), "force": [0, 100, 0]})
    assert rig.motions["m"].load.force == (0.0, 100.0, 0.0)
    with pytest.raises(InputError, match=r"^motions.m.load.force\[1\]"):
        hymac.with_motion(None, "m", knots=KNOTS, load={"position": [0, 0.1], "force": [0, -1]})


@pytest.mark.parametrize("module", ["hymac.api", "hymac.report.frames", "hymac.examples_command",
                                    "hymac.units"])
def test_public_functions_have_numpydoc_docstrings(module):
    import importlib
    import inspect
    mod = importlib.import_module(module)
    for name in mod.__all__:
        obj = getattr(mod, name)
        if inspect.isfunction(obj):
            doc = inspect.getdoc(obj) or ""
            assert len(doc) > 40, f"{module}.{name}"
            params = [p for p in inspect.signature(obj).parameters if p not in ("options", "rules")]
            if len(params) > 2:
                assert "Parameters\n----------" in doc or "See :func:" in doc, f"{module}.{name}"


def test_two_input_machines_have_their_front_door(tmp_path):
    from hymac.config_two_input import load_two_input

    press = hymac.load_machine()
    assert press.name == load_two_input().name and list(press.motions) == ["dwell_press", "drawing"]
    result = hymac.analyse_machine(press, "drawing", points=64)
    assert list(result.motions) == ["drawing"]
    with pytest.raises(InputError, match="^motion = 'nope'"):
        hymac.simulate_machine(press, "nope")
    with pytest.raises(InputError, match="^drive = 'hydraulic'"):
        hymac.simulate_machine(press, "drawing", drive="hydraulic")
    # the ac drives need their motors: the bundled press has no [servo] table
    with pytest.raises(InputError, match="^servo_drive = not given"):
        hymac.simulate_machine(press, "drawing", drive="ac")
    with pytest.raises(InputError, match="^cycles"):
        hymac.simulate_machine(press, "drawing", cycles=0)
    with pytest.raises(InputError, match="^machine"):
        hymac.analyse_machine(42)
