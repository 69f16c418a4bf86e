"""Cam tables: vendor-style formats, limits, round trips (FIELD.md)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hymac.config import load_rig
from hymac.control import camtable as ct
from hymac.control.api import export_cams
from hymac.errors import InputError

DEG = 180 / math.pi
COUNTS = 10000 / (2 * math.pi)


def command(n=721):
    x = np.linspace(0.0, 2 * math.pi * 525 / 73, n)          # master angle over a cycle [rad]
    u = x / x[-1]
    y = 1.2 * (1 - np.cos(2 * math.pi * u)) / 2 + 0.1 * np.sin(4 * math.pi * u)
    return x, y


@pytest.mark.parametrize("fmt", ct.FORMATS)
def test_round_trip(tmp_path, fmt):
    x, y = command()
    t = ct.cam_table(x, y, 257, master_scale=DEG, slave_scale=COUNTS)
    p = ct.write_cam_table(t, tmp_path / f"cam{ct.EXTENSIONS[fmt]}", fmt)
    back = ct.read_cam_table(p, fmt)
    assert back.points == 257 and back.periodic
    assert back.master == pytest.approx(t.master, rel=1e-9, abs=1e-9)
    assert back.slave == pytest.approx(t.slave, rel=1e-9, abs=1e-7)
    assert back.master[0] == 0.0 and back.master[-1] == pytest.approx(360 * 525 / 73)
    assert back.slave[0] == pytest.approx(back.slave[-1])
    err = ct.verify(p, fmt, x, y, master_scale=DEG, slave_scale=COUNTS, tolerance=1.0)
    assert err < 1.0


def test_layouts(tmp_path):
    x, y = command()
    t = ct.cam_table(x, y, 65, master_scale=DEG, slave_scale=COUNTS)
    k = ct.write_cam_table(t, tmp_path / "k.csv", "kollmorgen").read_text().splitlines()
    assert k[0] == "CYCLIC;YES;" and k[1] == "TABLE_BEGIN;;" and k[-1] == "TABLE_END;;"
    assert all(r.endswith(";SPLINE") and r.count(";") == 2 for r in k[2:-1]) and len(k) == 65 + 3
    s = ct.write_cam_table(t, tmp_path / "s.txt", "sew").read_text().splitlines()
    assert s[0] == "65" and len(s) == 66 and all(r.count(";") == 1 for r in s[1:])
    c = ct.write_cam_table(t, tmp_path / "c.txt", "codesys").read_text().splitlines()
    assert len(c) == 65 and all(len(r.split("\t")) == 4 for r in c)
    g = ct.write_cam_table(t, tmp_path / "g.csv", "csv").read_text().splitlines()
    assert "# periodic: yes" in g and g[5].startswith("master_deg,slave_counts,velocity")


def test_velocity_and_acceleration_columns():
    x, y = command(4001)
    t = ct.cam_table(x, y, 513, master_scale=DEG, slave_scale=COUNTS)
    u = t.master / t.master[-1]
    L = t.master[-1]
    dy = COUNTS * (1.2 * np.pi * np.sin(2 * np.pi * u) + 0.4 * np.pi * np.cos(4 * np.pi * u)) / L
    assert t.velocity == pytest.approx(dy, rel=1e-4, abs=1e-3)


def test_point_counts_and_interpolation():
    x, y = command(2001)
    n_spline = ct.points_for_tolerance(x, y, 0.5, "csv", master_scale=DEG, slave_scale=COUNTS)
    n_linear = ct.points_for_tolerance(x, y, 0.5, "sew", master_scale=DEG, slave_scale=COUNTS)
    assert n_linear > n_spline >= 5
    assert ct.points_for_tolerance(x, y, 0.05, "csv", master_scale=DEG,
                                   slave_scale=COUNTS) > n_spline
    with pytest.raises(InputError, match="not reached"):
        ct.points_for_tolerance(x, y, 1e-9, "sew", master_scale=DEG, slave_scale=COUNTS,
                                max_points=128)


def test_limits_and_ascending(tmp_path):
    x, y = command()
    small = ct.cam_table(x, y, 32, master_scale=DEG, slave_scale=COUNTS)
    with pytest.raises(InputError, match=r"\[64, 16384\]"):
        ct.write_cam_table(small, tmp_path / "a.txt", "codesys")
    ct.write_cam_table(small, tmp_path / "a.csv", "csv")              # the generic CSV takes it
    t = ct.cam_table(x, y, 300, master_scale=DEG, slave_scale=COUNTS)
    with pytest.raises(InputError, match=r"\[64, 256\]"):
        ct.write_cam_table(t, tmp_path / "b.txt", "sew", max_points=256)
    bad = ct.CamTable(t.master[::-1].copy(), t.slave, t.velocity, t.acceleration)
    with pytest.raises(InputError, match="ascending"):
        ct.write_cam_table(bad, tmp_path / "c.csv", "csv")
    with pytest.raises(InputError, match="periodic"):
        ct.cam_table(x, y + x, 100)
    with pytest.raises(InputError, match="format"):
        ct.write_cam_table(t, tmp_path / "d.x", "siemens")


def test_bad_files(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text("5\n0;1\n1;2\n")
    with pytest.raises(InputError, match="announces"):
        ct.read_cam_table(p, "sew")
    p.write_text("CYCLIC;YES;\nTABLE_BEGIN;;\n0;1;LINEAR\nTABLE_END;;\n")
    with pytest.raises(InputError, match="X;Y;SPLINE"):
        ct.read_cam_table(p, "kollmorgen")
    p.write_text("0\t1\n0\t2\n")
    with pytest.raises(InputError, match="ascending"):
        ct.read_cam_table(p, "codesys")
    with pytest.raises(InputError, match="no such file"):
        ct.read_cam_table(tmp_path / "none.csv", "csv")


def test_export_of_the_rig_command(tmp_path):
    res = export_cams(load_rig(), "rr", tmp_path, tolerance=0.5)
    assert set(res["files"]) == {"csv", "codesys", "kollmorgen", "sew", "slider_csv"}
    assert all(e <= 0.5 for e in res["max_error_counts"].values())
    assert 64 <= res["points"] <= 16384
    sl = ct.read_cam_table(res["files"]["slider_csv"], "csv")
    assert sl.slave_unit == "mm" and sl.slave.max() == pytest.approx(120.0, abs=0.05)
    with pytest.raises(InputError, match="tolerance"):
        export_cams(load_rig(), "rr", tmp_path, formats=("sew",), points=65, tolerance=0.01)



@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
       st.sampled_from(ct.FORMATS), st.integers(65, 400))
def test_any_periodic_command_round_trips(tmp_path_factory, amps, fmt, points):
    x = np.linspace(0.0, 10.0, 801)
    y = sum(a * np.sin(2 * np.pi * (k + 1) * x / 10.0) for k, a in enumerate(amps))
    t = ct.cam_table(x, y, points, master_scale=DEG, slave_scale=COUNTS)
    p = ct.write_cam_table(t, tmp_path_factory.mktemp("cam") / f"t{ct.EXTENSIONS[fmt]}", fmt)
    back = ct.read_cam_table(p, fmt)
    assert np.all(np.diff(back.master) > 0)
    assert back.slave == pytest.approx(t.slave, rel=1e-9, abs=1e-6)
    err = ct.verify(p, fmt, x, y, master_scale=DEG, slave_scale=COUNTS)
    # linear interpolation: h^2 y''/8; spline: far below
    h = t.master[1] - t.master[0]
    ypp = COUNTS * sum(abs(a) * (2 * np.pi * (k + 1) / 10.0) ** 2 for k, a in enumerate(amps)) / DEG ** 2
    assert err <= h * h * ypp / 8 * 1.05 + 1e-6
