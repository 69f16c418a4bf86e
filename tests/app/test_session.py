"""DesignSession and the HTTP server without a browser: edits go through the config's own
validation and the analysis' own functions; rejected edits keep the last valid design;
only the save path is ever written; the server refuses foreign hosts and paths."""

import http.client
import json
import tomllib

import numpy as np
import pytest

from hymac.analysis.analyse import analyse_motion, comparison
from hymac.app.command import save_path_for
from hymac.app.session import DesignSession, EditRejected, parse_cell
from hymac.config import load_rig, parse_rig
from hymac.errors import InputError


def _knots_text(session, motion):
    return [[str(c) for c in row] for row in session.editable(motion)["knots"]]


def test_parse_cell_keeps_numbers_and_unit_strings():
    assert parse_cell("0.112") == 0.112 and isinstance(parse_cell("3"), int)
    assert parse_cell(" 112 ms ") == "112 ms" and parse_cell("1e-3") == 1e-3
    assert parse_cell("nan") == "nan"      # left for the unit parser to refuse
    # Unicode digits are not a number (float("６０") is 60): left to the character whitelist
    assert parse_cell("６０") == "６０" and parse_cell("٣") == "٣" and parse_cell("1_0") == "1_0"


def test_an_edit_in_unicode_digits_is_refused_naming_the_character(rig_copy):
    s = DesignSession.from_file(rig_copy)
    with pytest.raises(EditRejected) as info:
        s.evaluate("rr", {"period": "６００"})
    assert info.value.error.field == "motions.rr.period"
    assert "'６' (U+FF16)" in info.value.error.constraint


def test_an_edit_gives_the_figures_of_the_edited_config(rig_copy):
    s = DesignSession.from_file(rig_copy)
    before = s.evaluate("rr")["figures"]
    knots = _knots_text(s, "rr")
    knots[2][1] = "0.09"
    after = s.evaluate("rr", {"knots": knots})["figures"]
    assert after != before
    data = tomllib.loads(rig_copy.read_text())
    data["motions"]["rr"]["knots"][2][1] = 0.09
    rig = parse_rig(data)
    assert after == comparison(analyse_motion(rig, rig.motions["rr"]))


@pytest.mark.parametrize("field, value, message", [
    ("t", "0.5", "motions.rr.knots[2][0] = 0.188: knot times must increase"),
    ("x", "0.2", "motions.rr.knots = 0.2: the motion leaves the stroke"),
    ("x", "12 furlong", "unknown unit 'furlong' for a length"),
])
def test_a_bad_knot_is_refused_with_the_config_message_and_the_design_stays(
        rig_copy, field, value, message):
    s = DesignSession.from_file(rig_copy)
    good = s.evaluate("rr")
    knots = _knots_text(s, "rr")
    knots[1][0 if field == "t" else 1] = value
    with pytest.raises(EditRejected) as info:
        s.evaluate("rr", {"knots": knots})
    assert message in str(info.value.error)
    assert s.revision == 0 and s.evaluate("rr")["figures"] == good["figures"]


def test_counts_from_the_page_are_limited(rig_copy):
    s = DesignSession.from_file(rig_copy)
    with pytest.raises(EditRejected, match="2 to 200 rows"):
        s.evaluate("rr", {"knots": [[0, 0, 0, 0]] * 201})
    with pytest.raises(InputError, match="motion"):
        s.evaluate("../etc", {})
    with pytest.raises(InputError, match="motion"):
        s.evaluate(["rr"], {})
    with pytest.raises(EditRejected, match="edit = 'path': unknown"):
        s.evaluate("rr", {"path": "/etc/passwd"})


def test_empty_fields_restore_the_defaults(rig_copy):
    s = DesignSession.from_file(rig_copy)
    s.evaluate("rr", {"constant_speed": "150"})
    assert s.rig.motions["rr"].constant_speed == 150.0
    s.evaluate("rr", {"constant_speed": ""})
    assert s.rig.motions["rr"].constant_speed is None
    assert "constant_speed" not in s.data["motions"]["rr"]


def test_save_writes_only_its_path_and_reloads_to_the_same_rig(tmp_path, rig_copy):
    s = DesignSession.from_file(rig_copy, save_path=tmp_path / "out.toml")
    knots = _knots_text(s, "rdr")
    knots[-1][0] = "650 ms"
    s.evaluate("rdr", {"period": "650 ms", "knots": knots})
    before = set(tmp_path.iterdir())
    path = s.save()
    assert set(tmp_path.iterdir()) - before == {path}
    saved = load_rig(path)
    assert saved.motions == s.rig.motions and saved.linkage == s.rig.linkage
    assert saved.motions["rdr"].profile.period == 0.65
    assert tomllib.loads(path.read_text())["motions"]["rdr"]["period"] == "650 ms"


def test_no_save_path_no_write():
    s = DesignSession.from_file(None)
    with pytest.raises(InputError, match="--save-to"):
        s.save()


def test_save_path_rules(tmp_path):
    assert save_path_for(None, None) is None
    assert save_path_for(tmp_path / "a.toml", None) == tmp_path / "a.toml"
    assert save_path_for(tmp_path / "a.toml", tmp_path) == tmp_path / "a.toml"
    assert save_path_for(None, tmp_path) == tmp_path / "thesis-rig.toml"
    with pytest.raises(InputError, match="--save-to"):
        save_path_for(None, tmp_path / "missing")


def test_findings_are_the_warnings_of_the_cli_with_times(rig_copy):
    s = DesignSession.from_file(rig_copy)
    f = s.findings("rrd")
    rig = load_rig(rig_copy)
    assert f["warnings"] == analyse_motion(rig, rig.motions["rrd"]).warnings
    kinds = {(m["kind"], m["time"]) for m in f["markers"]}
    assert ("dwell singularity", 0.54) in kinds and ("crank speed step", 0.0) in kinds


# ------------------------------------------------------------------ the HTTP server
def _request(srv, method, path, body=None, headers=None):
    conn = http.client.HTTPConnection("127.0.0.1", srv.server_address[1], timeout=30)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        r = conn.getresponse()
        return r.status, r.read()
    finally:
        conn.close()


def test_server_binds_localhost_and_guards(serve):
    srv = serve()
    assert srv.server_address[0] == "127.0.0.1"
    assert _request(srv, "GET", "/")[0] == 200
    assert _request(srv, "GET", "/static/app.js")[0] == 200
    assert _request(srv, "GET", "/static/../session.py")[0] == 404
    assert _request(srv, "GET", "/static/%2e%2e/server.py")[0] == 404
    assert _request(srv, "GET", "/", headers={"Host": "evil.example:80"})[0] == 403
    status, _ = _request(srv, "POST", "/api/save", body="{}",
                         headers={"Content-Type": "text/plain"})
    assert status == 415
    status, body = _request(srv, "POST", "/api/evaluate", body=json.dumps(
        {"motion": "rr", "edit": {"period": "-1"}}), headers={"Content-Type": "application/json"})
    res = json.loads(body)
    assert status == 200 and not res["ok"]
    assert res["error"]["field"] == "motions.rr.period"
    assert res["error"]["message"] == "motions.rr.period = -1: must be > 0 s"
    status, body = _request(srv, "GET", "/api/toml")
    back = parse_rig(tomllib.loads(body.decode()))
    assert status == 200 and back.motions == srv.session.rig.motions
    assert back.linkage == srv.session.rig.linkage and back.servo_motor == srv.session.rig.servo_motor


def test_page_ships_no_network_resource():
    from importlib import resources
    for name in ("index.html", "app.js", "app.css"):
        text = resources.files("hymac.app").joinpath("static", name).read_text()
        assert "http://" not in text and "https://" not in text and "//cdn" not in text


def test_a_new_period_stretches_the_motion_law_and_the_servo_scales_as_time_does(rig_copy):
    """x(t) -> x(t/k): the crank speed scales by 1/k, every torque (inertial only: the rr
    motion has no process load) by 1/k^2 and the power by 1/k^3; the samples fall at the
    same phases, so the peaks scale exactly up to the 12-digit rounding of the knot cells
    (relative 1e-11 on inputs -> a few 1e-11 on the peaks)."""
    s = DesignSession.from_file(rig_copy)
    base = s.evaluate("rr")["figures"]["programmable"]
    k = 2.0
    s.evaluate("rr", {"period": "600 ms", "stretch": True})
    knots = s.editable("rr")["knots"]
    assert knots[1] == [0.224, 0.12, 0.0, -8.75] and s.data["motions"]["rr"]["period"] == "600 ms"
    new = s.evaluate("rr")["figures"]["programmable"]
    assert new["peak_speed_rad_s"] == pytest.approx(base["peak_speed_rad_s"] / k, rel=1e-10)
    assert new["peak_torque_Nm"] == pytest.approx(base["peak_torque_Nm"] / k ** 2, rel=1e-10)
    assert new["peak_power_W"] == pytest.approx(base["peak_power_W"] / k ** 3, rel=1e-10)


def test_stretch_keeps_each_cell_unit(tmp_path):
    from hymac.app.session import _scaled
    assert _scaled("112 ms", 2.0) == "224 ms" and _scaled(0.8, 0.5) == 0.4
    assert _scaled("-0.8 m/s", 0.5) == "-0.4 m/s" and _scaled("abc", 2.0) == "abc"


def test_the_command_starts_fast_prints_its_url_and_serves(tmp_path):
    """``hymac design --no-browser``: the URL on stdout well within 2 s of the start on an
    idle machine (the limit here, 10 s, allows for a loaded test machine); the page is
    served there; Ctrl-C (SIGINT) ends it with status 0."""
    import os
    import signal
    import subprocess
    import sys
    import time
    import urllib.request
    from pathlib import Path

    src = str(Path(__file__).resolve().parents[2] / "src")
    env = {**os.environ, "PYTHONPATH": src}
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "hymac", "design", "--no-browser", "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=tmp_path)
    try:
        line = proc.stdout.readline()
        started = time.perf_counter() - t0
        assert line.startswith("hymac design: http://127.0.0.1:"), (line, proc.stderr.read())
        assert started < 10.0
        url = line.split(": ", 1)[1].strip()
        with urllib.request.urlopen(url, timeout=30) as r:
            assert b"hymac design" in r.read()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == 0
    assert list(tmp_path.iterdir()) == []        # nothing written


def test_a_bad_config_or_port_exits_2_with_the_message(tmp_path):
    import subprocess
    import sys
    from pathlib import Path
    import os
    src = str(Path(__file__).resolve().parents[2] / "src")
    env = {**os.environ, "PYTHONPATH": src}
    run = subprocess.run([sys.executable, "-m", "hymac", "design", str(tmp_path / "none.toml"),
                          "--no-browser"], capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2 and "config = " in run.stderr and "no such file" in run.stderr
    run = subprocess.run([sys.executable, "-m", "hymac", "design", "--port", "70000",
                          "--no-browser"], capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2 and "--port = 70000" in run.stderr


@pytest.mark.parametrize("config, motion", [(None, "rr"), (None, "rrd"),
                                            ("examples/dwell-cure.toml", "rrd_septic")])
def test_an_inserted_knot_leaves_the_motion_and_the_figures_unchanged(config, motion):
    """A quintic (septic) segment is the unique one through its 6 (8) end conditions, so a
    knot carrying the motion's own x, v, a (, j) splits it into the same two pieces; the
    cells are written to 12 digits, so the figures agree to ~1e-9 relative (peaks near a
    dwell singularity amplify the rounding, whence not tighter)."""
    from pathlib import Path
    path = None if config is None else Path(__file__).resolve().parents[2] / config
    s = DesignSession.from_file(path)
    base = s.evaluate(motion)
    n = len(s.editable(motion)["knots"])
    new = s.evaluate(motion, {"insert_after": 0})
    assert len(s.editable(motion)["knots"]) == n + 1
    for arr, row in base["figures"].items():
        for key, value in row.items():
            if isinstance(value, float):
                assert new["figures"][arr][key] == pytest.approx(value, rel=1e-9, abs=1e-12), (arr, key)
            else:                      # how the figures were obtained, the ratio's basis
                assert new["figures"][arr][key] == value, (arr, key)
    assert np.allclose(new["x"], base["x"], rtol=0, atol=1e-12)
    s.evaluate(motion, {"remove": 1})
    assert s.editable(motion)["knots"] == DesignSession.from_file(path).editable(motion)["knots"]
    with pytest.raises(EditRejected, match="remove must be a knot index"):
        s.evaluate(motion, {"remove": 0})


def test_segments_are_edited_and_validated_like_the_config():
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / "examples" / "dwell-cure.toml"
    s = DesignSession.from_file(path)
    ed = s.editable("cam_rdr")
    assert ed["kind"] == "segments" and "cycloidal" in ed["laws"]
    segs = [{k: str(v) for k, v in seg.items()} for seg in ed["segments"]]
    segs[0]["law"] = segs[2]["law"] = "cycloidal"
    d = s.evaluate("cam_rdr", {"segments": segs})
    data = tomllib.loads(path.read_text())
    for i in (0, 2):
        data["motions"]["cam_rdr"]["segments"][i]["law"] = "cycloidal"
    rig = parse_rig(data)
    assert d["figures"] == comparison(analyse_motion(rig, rig.motions["cam_rdr"]))
    segs[1]["x"] = "130 mm"
    with pytest.raises(EditRejected) as info:
        s.evaluate("cam_rdr", {"segments": segs})
    assert str(info.value.error).startswith("motions.cam_rdr.")
    segs[1]["x"] = "120 mm"
    segs[0]["law"] = "sinusoidal_wobble"
    with pytest.raises(EditRejected, match=r"motions\.cam_rdr\.segments\[0\]\.law = 'sinusoidal_wobble'"):
        s.evaluate("cam_rdr", {"segments": segs})
    # a new period stretches the segments
    s.evaluate("cam_rdr", {"period": "1200 ms", "stretch": True})
    assert s.editable("cam_rdr")["segments"][1] == {"type": "dwell", "t0": "550 ms",
                                                    "t1": "650 ms", "x": "120 mm"}


def test_segments_split_and_remove_keep_the_cells_units_and_the_motion():
    """Splitting a dwell leaves the motion as it was (the same x(t) on every sample);
    splitting a cam law gives two of the same law with half the lift each (rest at the
    middle), as the config would read them; removing gives the neighbour the time."""
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / "examples" / "dwell-cure.toml"
    s = DesignSession.from_file(path)
    base = s.evaluate("cam_rdr")
    d = s.evaluate("cam_rdr", {"split_segment": 1})
    assert s.editable("cam_rdr")["segments"][1:3] == [
        {"type": "dwell", "t0": "275 ms", "t1": "300 ms", "x": "120 mm"},
        {"type": "dwell", "t0": "300 ms", "t1": "325 ms", "x": "120 mm"}]
    assert d["x"] == base["x"] and d["v"] == base["v"]
    s.evaluate("cam_rdr", {"remove_segment": 2})
    assert s.editable("cam_rdr")["segments"] == DesignSession.from_file(path).editable(
        "cam_rdr")["segments"]
    d = s.evaluate("cam_rdr", {"split_segment": 0})
    segs = s.editable("cam_rdr")["segments"]
    assert segs[:2] == [
        {"law": "polynomial_4567", "t0": "0 ms", "t1": "137.5 ms", "x0": "0 mm", "x1": "60 mm"},
        {"law": "polynomial_4567", "t0": "137.5 ms", "t1": "275 ms", "x0": "60 mm", "x1": "120 mm"}]
    data = tomllib.loads(path.read_text())
    data["motions"]["cam_rdr"]["segments"] = segs
    rig = parse_rig(data)
    assert d["figures"] == comparison(analyse_motion(rig, rig.motions["cam_rdr"], step_study=False))
    # removing the first segment: the next one starts at its start
    s.evaluate("cam_rdr", {"remove_segment": 0})
    assert s.editable("cam_rdr")["segments"][0]["t0"] == "0 ms"
    with pytest.raises(EditRejected, match=r"split_segment must be a segment index 0\.\.2"):
        s.evaluate("cam_rdr", {"split_segment": 3})
    with pytest.raises(EditRejected, match="edit its knots"):
        s.evaluate("rdr_septic", {"split_segment": 0})


def test_a_constant_velocity_segment_splits_where_it_is():
    s = DesignSession.from_file(None)
    data = s.data
    data["motions"]["cv"] = {"period": 0.6, "segments": [
        {"law": "cycloidal", "t0": 0.0, "t1": 0.2, "x0": 0.0, "x1": 0.02},
        {"type": "constant_velocity", "t0": 0.2, "t1": 0.4, "x0": 0.02, "v": 0.4},
        {"law": "cycloidal", "t0": 0.4, "t1": 0.6, "x0": 0.1, "x1": 0.0}]}
    s = DesignSession(data)
    s.evaluate("cv", {"split_segment": 1})
    assert s.editable("cv")["segments"][1:3] == [
        {"type": "constant_velocity", "t0": 0.2, "t1": 0.3, "x0": 0.02, "v": 0.4},
        {"type": "constant_velocity", "t0": 0.3, "t1": 0.4, "x0": 0.06, "v": 0.4}]


def test_downloads_refuse_bad_arguments_with_the_cli_message(serve):
    """A bad format or slave is a 400 with the message 'hymac export-cam' gives; a
    download carries a safe file name and nothing stays on disk."""
    from hymac.export.cam.registry import resolve
    srv = serve()
    status, body = _request(srv, "GET", "/api/export-cam?motion=rr&format=bogus")
    with pytest.raises(InputError) as info:
        resolve("bogus")
    assert status == 400 and json.loads(body)["error"]["message"] == str(info.value)
    status, body = _request(srv, "GET", "/api/export-cam?motion=rr&format=csv&slave=crank")
    assert status == 400 and "must be 'servo' or 'slider'" in json.loads(body)["error"]["message"]
    status, body = _request(srv, "GET", "/api/export-cam?motion=nope&format=csv")
    assert status == 400 and json.loads(body)["error"]["field"] == "motion"
    conn = http.client.HTTPConnection("127.0.0.1", srv.server_address[1], timeout=60)
    conn.request("GET", "/api/export-cam?motion=rr&format=csv")
    r = conn.getresponse()
    assert r.status == 200 and r.getheader("Content-Disposition") == \
        'attachment; filename="rr-servo-cam-csv.zip"'
    r.read()
    conn.close()


def test_simulating_a_motion_without_gains_names_the_missing_table():
    s = DesignSession.from_file(None)
    data = s.data
    data["motions"]["slow"] = {**data["motions"]["rr"], "period": 0.3}
    with pytest.raises(InputError) as info:
        DesignSession(data).simulate("slow")
    assert "gains" in str(info.value)


@pytest.mark.parametrize("motion, edit", [
    ("rr", {"insert_after": 1}),
    ("rdr", {"period": "0.9 s", "stretch": True}),
    ("rrd", {"constant_speed": "700 rpm"}),
])
def test_an_edit_reparses_one_motion_and_gives_the_rig_of_the_whole_file(motion, edit):
    """The session parses only the edited motion again; the rig is the one parse_rig
    makes of the whole edited mapping (equal specs, the same order of motions)."""
    s = DesignSession.from_file(None)
    s.evaluate(motion, edit)
    whole = parse_rig(s.data, name=s.name, source=s.source)
    assert s.rig == whole and list(s.rig.motions) == list(whole.motions)
    assert s.rig.motions[motion] == whole.motions[motion]
    assert s.rig != DesignSession.from_file(None).rig      # the comparison can fail


def test_findings_and_sizing_of_a_replaced_design_are_not_computed(serve):
    srv = serve()
    status, body = _request(srv, "GET", "/api/findings?motion=rr&revision=0")
    assert status == 200 and "warnings" in json.loads(body)["findings"]
    srv.session.evaluate("rr", {"constant_speed": "1400 rpm"})
    for route in ("findings", "sizing"):
        status, body = _request(srv, "GET", f"/api/{route}?motion=rr&revision=0")
        assert status == 200 and json.loads(body) == {"ok": True, "stale": True, "revision": 1}
    status, body = _request(srv, "GET", "/api/sizing?motion=rr&revision=1")
    assert json.loads(body)["sizing"]["revision"] == 1


def test_drive_sizing_is_hymac_size_with_a_bundled_drive_catalogue():
    from hymac.api import size
    s = DesignSession.from_file(None)
    s.evaluate("rr", {"constant_speed": "1400 rpm"})
    got = s.drive_sizing("rr", "drives-example.toml")
    want = size(s.rig, "drives-example.toml", motions=["rr"]).summary()["motions"]["rr"][
        "arrangements"]
    assert got["revision"] == 1
    assert json.loads(json.dumps(got["sizing"], allow_nan=False)) == json.loads(
        json.dumps(want, default=lambda o: None).replace("Infinity", "null"))
    assert got["sizing"]["hybrid"]["servo"]["chosen"]["motor"]
    with pytest.raises(InputError, match="must be one of drives-example.toml"):
        s.drive_sizing("rr", "/etc/passwd")
