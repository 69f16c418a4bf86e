"""Structure-aware fuzzing of every input file kind (issue 11, item 2).

Valid files -- the thesis rig (with its motion knots), a study, the motor catalogue, the
two example bond graphs -- are parsed to a tree; hypothesis picks a node and mutates it
(delete, duplicate into a sibling key, retype, rescale by powers of ten, negate, zero,
NaN/inf/1e300), the tree is written back as TOML and read through hymac's own file reader.
The only outcomes allowed are a result or an :class:`~hymac.errors.InputError` naming a
field: never another exception.  Each case is bounded in time (hypothesis ``deadline``) and
the number of cases tried is printed.  Cam-export options are fuzzed through the command
line (exit 0 or 2 only), and a few mutated rigs go through ``hymac analyse`` end to end
(exit 0 or 2, and never NaN/Infinity in ``summary.json``).
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hymac.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
RIG = tomllib.loads((ROOT / "src/hymac/data/thesis-rig.toml").read_text())
CATALOGUE = tomllib.loads((ROOT / "src/hymac/data/motors-example.toml").read_text())
STUDY = tomllib.loads((ROOT / "examples/studies/rr-gear-ratios.toml").read_text())
GRAPHS = [tomllib.loads(p.read_text()) for p in sorted((ROOT / "examples/bondgraph").glob("*.toml"))]
_COMMON = dict(derandomize=True, database=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def fast(n: int):
    """A fuzz case must end within 5 s (hypothesis' deadline; a case takes milliseconds, the
    margin is for a loaded machine): no hang passes."""
    return settings(max_examples=n, deadline=5000, **_COMMON)
COUNTS: dict[str, int] = {}


def _warm_up() -> None:
    """Import and first-use costs (sympy, the parsers) are paid once, not by a fuzz case."""
    from hymac.bondgraph import toml_io
    for p in sorted((ROOT / "examples/bondgraph").glob("*.toml")):
        toml_io.loads(p.read_text())


_warm_up()


# ------------------------------------------------------------------ TOML writing
def _scalar(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)             # a TOML basic string (JSON escapes are TOML's)
    if isinstance(v, list):
        return "[" + ", ".join(_scalar(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_scalar(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(tree: dict) -> str:
    """TOML text of ``tree`` (every table inline, which TOML reads back to the same tree)."""
    return "".join(f"{json.dumps(str(k))} = {_scalar(v)}\n" for k, v in tree.items())


def test_writer_round_trips():
    for tree in (RIG, CATALOGUE, STUDY, *GRAPHS):
        assert tomllib.loads(to_toml(tree)) == tree


# ------------------------------------------------------------------ mutations
def _paths(node, prefix=()):
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append(prefix + (i,))
            out += _paths(v, prefix + (i,))
    return out


OPS = ("delete", "duplicate", "string", "bool", "list", "table", "scale", "negate", "zero",
       "nan", "inf", "huge", "tiny", "int-string", "empty-string")


def mutate(tree: dict, path: tuple, op: str, exponent: int) -> dict:
    t = copy.deepcopy(tree)
    parent = t
    for k in path[:-1]:
        parent = parent[k]
    key = path[-1]
    value = parent[key]
    if op == "delete":
        del parent[key]
        return t
    if op == "duplicate":
        if isinstance(parent, list):
            parent.insert(key, copy.deepcopy(value))
        else:
            parent[f"{key}_copy"] = copy.deepcopy(value)
        return t
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    new = {
        "string": "abc", "bool": True, "list": [value], "table": {"x": value},
        "scale": value * 10.0**exponent if number else value,
        "negate": -value if number else value, "zero": 0, "nan": math.nan, "inf": math.inf,
        "huge": 1e300, "tiny": 1e-300, "int-string": str(value), "empty-string": "",
    }[op]
    parent[key] = new
    return t


def cases(tree: dict):
    paths = _paths(tree)
    return st.tuples(st.sampled_from(paths), st.sampled_from(OPS), st.integers(-12, 12))


def _check(kind: str, run, tree: dict, case) -> None:
    path, op, exponent = case
    COUNTS[kind] = COUNTS.get(kind, 0) + 1
    mutated = mutate(tree, path, op, exponent)
    try:
        run(mutated)
    except InputError as exc:
        assert isinstance(exc.field, str) and exc.field, (path, op, exc)
        assert "\n" not in str(exc)


# ------------------------------------------------------------------ the file kinds
def _load_rig(tree, tmp: Path):
    from hymac.config import load_rig
    p = tmp / "rig.toml"
    p.write_text(to_toml(tree))
    load_rig(p)


@fast(400)
@given(case=cases(RIG))
def test_fuzz_rig_and_knots(tmp_path_factory, case):
    tmp = tmp_path_factory.mktemp("rig", numbered=True)
    _check("rig", lambda t: _load_rig(t, tmp), RIG, case)


@fast(200)
@given(case=cases(CATALOGUE))
def test_fuzz_catalogue(tmp_path_factory, case):
    from hymac.drives.catalogue import load_catalogue
    tmp = tmp_path_factory.mktemp("cat", numbered=True)

    def run(t):
        p = tmp / "motors.toml"
        p.write_text(to_toml(t))
        load_catalogue(p)
    _check("catalogue", run, CATALOGUE, case)


@fast(200)
@given(case=cases(STUDY))
def test_fuzz_study(tmp_path_factory, case):
    from hymac.studies.study import load_study
    tmp = tmp_path_factory.mktemp("study", numbered=True)

    def run(t):
        p = tmp / "study.toml"
        p.write_text(to_toml(t))
        load_study(p)
    _check("study", run, STUDY, case)


@fast(300)
@given(which=st.integers(0, len(GRAPHS) - 1), data=st.data())
def test_fuzz_bond_graph(which, data):
    from hymac.bondgraph import toml_io
    graph = GRAPHS[which]
    case = data.draw(cases(graph))
    _check("bond graph", lambda t: toml_io.loads(to_toml(t)), graph, case)


# options every version of ``hymac export-cam`` has (its format options have changed)
CAM_OPTIONS = st.lists(st.sampled_from([
    ("--points", st.sampled_from(["2", "16", "0", "-1", "abc", "1e3", "99999999999"])),
    ("--tolerance", st.sampled_from(["0.5", "0", "-1", "nan", "inf", "1e300", "x"])),
    ("--motion", st.sampled_from(["rr", "", "zz", "rr,rr", "all"])),
]), min_size=1, max_size=3, unique_by=lambda o: o[0])


@settings(max_examples=20, deadline=None, **_COMMON)
@given(options=CAM_OPTIONS, data=st.data())
def test_fuzz_cam_export_options(tmp_path_factory, capsys, options, data):
    from hymac.cli import main
    argv = ["export-cam", "-q", "--out", str(tmp_path_factory.mktemp("cam", numbered=True))]
    for name, values in options:
        argv += [name, data.draw(values)]
    if not any(name == "--motion" for name, _ in options):
        argv += ["--motion", "rr"]
    COUNTS["cam options"] = COUNTS.get("cam options", 0) + 1
    try:
        status = main(argv)
    except SystemExit as exc:             # argparse: a malformed option is exit 2
        status = exc.code
    err = capsys.readouterr().err
    assert status in (0, 2), (argv, err)
    assert "internal error" not in err and "Traceback" not in err


@settings(max_examples=10, deadline=None, **_COMMON)
@given(case=cases(RIG))
def test_fuzz_rig_through_analyse(tmp_path_factory, capsys, case):
    """End to end: exit 0 or 2, and a summary without NaN or Infinity."""
    from hymac.cli import main
    tmp = tmp_path_factory.mktemp("an", numbered=True)
    path, op, exponent = case
    p = tmp / "rig.toml"
    p.write_text(to_toml(mutate(RIG, path, op, exponent)))
    COUNTS["analyse"] = COUNTS.get("analyse", 0) + 1
    status = main(["analyse", str(p), "--motion", "rr", "--no-figures", "-q", "--out", str(tmp / "o")])
    err = capsys.readouterr().err
    assert status in (0, 2), err
    assert "internal error" not in err
    if status == 0:
        text = (tmp / "o" / "summary.json").read_text()
        assert "NaN" not in text and "Infinity" not in text


@pytest.fixture(scope="module", autouse=True)
def _print_counts():
    yield
    print("\nfuzz cases tried: " + ", ".join(f"{k} {v}" for k, v in COUNTS.items())
          + f" (total {sum(COUNTS.values())})")
