"""``hymac size`` with a drive catalogue writes a ``summary.json`` that validates as a whole
against the one schema of every command (``hymac/results/summary.schema.json``), keyed
``motions.<motion>.arrangements.<arrangement>`` as the other commands key theirs, and its
CSV and report say what the summary says."""

import copy
import csv
import json

import pytest

jsonschema = pytest.importorskip("jsonschema")

from hymac.cli import main  # noqa: E402
from hymac.results.figures import summary_schema  # noqa: E402



@pytest.fixture(scope="module", params=["drives-example.toml", "drives-sourced.toml"])
def sized(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("size") / request.param
    # the induction motor on an inverter: both drives on dc buses, which may be shared
    rc = main(["size", "--catalogue", request.param, "--motion", "rr", "--no-figures",
               "--supply", "inverter", "--out", str(out), "-q"])
    assert rc == 0
    return out, json.loads((out / "summary.json").read_text())


def test_the_whole_summary_validates(sized, validator):
    _, s = sized
    validator.validate(s)
    arrs = s["motions"]["rr"]["arrangements"]
    form = jsonschema.Draft202012Validator({"$defs": summary_schema()["$defs"],
                                            "$ref": "#/$defs/drive_size_arrangement"})
    assert set(arrs) == {"programmable", "hybrid", "reversed"}
    for arr, d in arrs.items():
        # the drive-sizing form of the arrangement, not another command's that happens to fit
        assert form.is_valid(d), arr
        assert d["machine_closed_loop"]["verdict"] == "confirmed", arr
    e = arrs["hybrid"]["energy_per_cycle"]
    # the names of hymac simulate's dc buses: the separate drives' mains energy less their
    # resistors' equals the shared bus's less its resistor (both close on the same powers;
    # the shared bus recirculates what one motor regenerates into the other)
    sep = e["separate_drives"]
    assert set(sep) == {"servo", "constant"}
    net_sep = sum(b["mains_J"] - b["braking_resistor_J"] for b in sep.values())
    net_shared = e["shared_bus"]["mains_J"] - e["shared_bus"]["braking_resistor_J"]
    scale = sum(m["motoring_J"] + m["regenerated_J"] for m in e["motors"].values())
    assert net_shared == pytest.approx(net_sep, abs=1e-9 * scale)


def test_the_schema_refuses_the_old_and_wrong_shapes(sized, validator):
    _, s = sized
    old = copy.deepcopy(s)
    old["motions"]["rr"] = old["motions"]["rr"]["arrangements"]    # no arrangements level
    assert not validator.is_valid(old)
    for path, bad in ((("duty_type", "type"), "S9"),
                      (("energy_per_cycle", "shared_bus", "mains_J"), -1.0),
                      (("machine_closed_loop", "current_limited_share"), 1.5),
                      (("servo", "confirmation", "status"), "maybe")):
        b = copy.deepcopy(s)
        node = b["motions"]["rr"]["arrangements"]["hybrid"]
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = bad
        assert not validator.is_valid(b), path
    b = copy.deepcopy(s)
    hyb = b["motions"]["rr"]["arrangements"]["hybrid"]
    hyb["duty"] = hyb.pop("duty_type")        # 'duty' is the load duty of the dc sizing
    assert not validator.is_valid(b)


def test_csv_and_report_agree_with_the_summary(sized):
    out, s = sized
    with open(out / "combinations.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    html = (out / "report.html").read_text()
    for arr, d in s["motions"]["rr"]["arrangements"].items():
        c = d["servo"]["chosen"]
        row = [r for r in rows if (r["motion"], r["arrangement"], r["motor"], r["gearbox"])
               == ("rr", arr, c["motor"], c["gearbox"])]
        assert len(row) == 1 and row[0]["passed"] == "True", arr
        assert float(row[0]["cost"]) == pytest.approx(c["cost"], rel=1e-12)
        for k, v in c["margins"].items():
            assert float(row[0][f"{k}_margin"]) == pytest.approx(v, rel=1e-12), (arr, k)
        assert sum(r["arrangement"] == arr and r["passed"] == "True" for r in rows) \
            == d["servo"]["passing"]
        for name in (c["motor"], c["gearbox"]):
            assert name in html
