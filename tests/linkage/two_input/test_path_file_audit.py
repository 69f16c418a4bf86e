"""A path CSV as hostile or careless users write it (audit: "input is data"): huge
values, a far outlier whose spacing the chord length cannot resolve, a header with the
columns' unit, an unknown header, a point the linkage cannot reach and a stray point that
it can -- each an InputError naming ``paths.loop.points_file`` and the file's line, exit 2."""

from pathlib import Path

import numpy as np
import pytest

from hymac.config_two_input import HEADER_FORMS, load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.path import checked_points
from hymac.units import MAX_MAGNITUDE

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
CSV = (EXAMPLES / "five-bar-path.csv").read_text().splitlines()   # 2 comments, x_m,y_m


def _machine(tmp_path, lines):
    (tmp_path / "p.csv").write_text("\n".join(lines) + "\n")
    text = (EXAMPLES / "five-bar-path.toml").read_text()
    (tmp_path / "m.toml").write_text(text.replace('"five-bar-path.csv"', '"p.csv"'))
    return tmp_path / "m.toml"


def _with_line(n, text):
    """The example CSV with its line ``n`` (from 1) replaced by ``text``."""
    out = list(CSV)
    out[n - 1] = text
    return out


@pytest.fixture(scope="module")
def original():
    return load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path


@pytest.mark.parametrize("value", ["1e308", "1e200", "1e160", "-1e101"])
def test_a_huge_value_is_refused_by_the_magnitude_bound(tmp_path, value):
    # 1e308 used to overflow hypot (internal error: x must contain only finite values),
    # 1e160 and 1e200 left the chord length stuck (x must be strictly increasing)
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, _with_line(100, f"{value},0.2")))
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == "p.csv, line 100"
    assert f"x = {value} is beyond any machine" in e.value.constraint
    assert f"{MAX_MAGNITUDE:g}" in e.value.constraint     # the bound of the TOML route


def test_the_cli_exits_2_on_a_huge_value(tmp_path, capsys):
    from hymac.cli import main
    f = _machine(tmp_path, _with_line(100, "1e308,1e308"))
    assert main(["two-input", str(f), "--no-figures", "-q", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "paths.loop.points_file" in err and "line 100" in err and "internal" not in err


def test_a_far_outlier_below_round_off_is_named_by_its_line(tmp_path):
    # 1e50 m passes the magnitude bound, but the 0.15 mm spacing after it is below the
    # round-off of the chord length so far (~2.8e50 m * 2.2e-16): two knots would be one
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, _with_line(100, "1e50,1e50")))
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == "p.csv, line 102"
    assert "stops increasing" in e.value.constraint and "p.csv, line 101" in e.value.constraint


def test_the_chord_length_check_in_the_api():
    pts = np.array([[0.0, 0.0], [1e20, 0.0], [1e20, 1.0], [0.0, 1.0]])
    with pytest.raises(InputError) as e:
        checked_points(pts, ["a", "b", "c", "d"])
    assert e.value.value == "c" and "stops increasing" in e.value.constraint
    with pytest.raises(InputError, match="beyond any machine"):
        checked_points(np.array([[0, 0], [1e300, 0], [1, 1], [0, 1.0]]))


@pytest.mark.parametrize("header,scale", [("x_mm,y_mm", 1e-3), ("x [mm],y [mm]", 1e-3),
                                          ("X (cm), Y (cm)", 1e-2), ("x_m,y_m", 1.0),
                                          ("x,y", 1.0), ('"x_um","y_um"', 1e-6)])
def test_the_header_gives_the_columns_unit(tmp_path, original, header, scale):
    rows = [f"{float(x) / scale!r},{float(y) / scale!r}" for x, y in original.points]
    path = load_two_input(_machine(tmp_path, [header] + rows)).paths["loop"].path
    np.testing.assert_allclose(path.points, original.points, rtol=1e-14, atol=0)


@pytest.mark.parametrize("header", ["x_furlong,y_furlong", "x_kg,y_kg"])
def test_a_header_with_a_unit_that_is_no_length_is_refused(tmp_path, header):
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, [header] + CSV[3:]))
    assert e.value.field.startswith("paths.loop.points_file (p.csv, line 1, column")
    assert "length" in e.value.constraint


@pytest.mark.parametrize("header", ["lon,lat", "y_mm,x_mm", "x_mm,y_mm,z_mm", "time,x"])
def test_an_unknown_header_is_refused_naming_the_accepted_forms(tmp_path, header):
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, [header] + CSV[3:]))
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == "p.csv, line 1"
    # audit 14: not even a short header is echoed ("(read 'vm')" showed /etc/hostname)
    assert header not in str(e.value) and "(read" not in str(e.value)
    n = header.count(",") + 1
    assert e.value.constraint.endswith(f"never echoed; it has {n} comma-separated cells)")
    assert all(repr(f) in e.value.constraint for f in HEADER_FORMS)


@pytest.mark.parametrize("content", ["vm", "db-primary-7", "1.5"])
def test_a_file_elsewhere_that_is_no_points_csv_is_named_not_echoed(tmp_path, content):
    # audit 14, item 3: points_file = "../../../../etc/hostname" was read (any readable
    # regular file may hold a point table) and its first word echoed: "(read 'vm')"
    elsewhere = tmp_path / "etc"
    elsewhere.mkdir()
    (elsewhere / "hostname").write_text(content + "\n")
    machine = tmp_path / "deep" / "er"
    machine.mkdir(parents=True)
    text = (EXAMPLES / "five-bar-path.toml").read_text()
    (machine / "m.toml").write_text(text.replace('"five-bar-path.csv"',
                                                 '"../../etc/hostname"'))
    with pytest.raises(InputError) as e:
        load_two_input(machine / "m.toml")
    assert e.value.field == "paths.loop.points_file" and e.value.value == "hostname, line 1"
    assert content not in str(e.value).replace("hostname", "")
    assert "the line is not shown" in e.value.constraint


@pytest.mark.parametrize("line", ["root:*:20228:0:99999:7:::", "x" * 41,
                                  "ssh-ed25519 AAAAC3NzaC1lZDI1NTE5 me@host",
                                  "<script>alert(1)</script>"])
def test_a_file_that_is_not_a_points_csv_is_not_echoed(tmp_path, line):
    # audit 13: points_file = "/etc/shadow" printed the file's first line in the error
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, [line] + CSV[3:]))
    assert e.value.value == "p.csv, line 1"
    assert line not in str(e.value) and line[:8] not in str(e.value)
    assert "the line is not shown" in e.value.constraint
    assert "should be a CSV of x, y points" in e.value.constraint
    with pytest.raises(InputError) as e:                  # a bad line after the numbers
        load_two_input(_machine(tmp_path, CSV[:10] + [line] + CSV[11:]))
    assert e.value.value == "p.csv, line 10" or e.value.value == "p.csv, line 11"
    assert line not in str(e.value) and "the line is not shown" in e.value.constraint


def test_a_control_character_in_a_points_file_is_named_not_echoed(tmp_path):
    line = "\x1b[2J\x1b[31m0.1,0.2"                  # a terminal escape sequence
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, [line] + CSV[3:]))
    assert e.value.value == "p.csv, line 1"
    assert "the character '\\x1b' (U+001B)" in e.value.constraint
    assert "[2J" not in str(e.value)


# ------------------------------------------------------------------ reach and spikes
@pytest.mark.parametrize("row,where", [("5.0,5.0", "7071.07 mm from the crank pivot A"),
                                       ("0.3,0.3", "424.264 mm from the crank pivot A")])
def test_a_point_out_of_reach_is_named_before_the_follower(tmp_path, row, where):
    # (5, 5) used to be met by the follower as "a type I singular configuration, the
    # solution folds back" at 309 ms; the coupler point P (202.2 mm from C on coupler 1,
    # crank 1 60 mm) reaches only 142.2 ... 262.2 mm from A
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, _with_line(100, row)))
    assert e.value.field == "paths.loop.points_file" and e.value.value == "p.csv, line 100"
    assert "out of the five_bar's reach" in e.value.constraint and where in e.value.constraint
    assert "142.237 mm ... 262.237 mm from A" in e.value.constraint


def test_the_servo_dyads_reach_is_named(tmp_path):
    # a point within A's annulus whose joint E the servo dyad cannot reach: found on a grid
    link = load_two_input(EXAMPLES / "five-bar-path.toml").linkage
    g = np.linspace(-0.4, 0.6, 201)
    X, Y = np.meshgrid(g, g)
    reached, ap, be = link.point_reach(np.array([X.ravel(), Y.ravel()]))
    k = int(np.argmax(~reached & np.isfinite(be)))
    assert not reached[k] and np.isfinite(be[k])
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, _with_line(100, f"{X.ravel()[k]},{Y.ravel()[k]}")))
    assert e.value.value == "p.csv, line 100"
    assert "joint E is (at best)" in e.value.constraint
    assert "reach 140 mm ... 300 mm" in e.value.constraint      # |80 - 220|, 80 + 220 mm


def _q2_for(link, q1, P):
    """The servo angles that put the output point at ``P`` with crank 1 at ``q1`` (E from
    C and P, D on the circles about B and E), or []."""
    p, h = link.point_offsets
    C = link.crank1 * np.array([np.cos(q1), np.sin(q1)])
    phi1 = np.arctan2(*(P - C)[::-1]) - np.arctan2(h, p)
    E = C + link.coupler1 * np.array([np.cos(phi1), np.sin(phi1)])
    B = np.array([link.ground, 0.0])
    d = np.hypot(*(E - B))
    c = (link.crank2 ** 2 + d * d - link.coupler2 ** 2) / (2 * link.crank2 * d)
    if abs(c) > 1:
        return []
    base = np.arctan2(*(E - B)[::-1])
    return [base + sg * np.arccos(c) for sg in (1, -1)]


def test_point_reach_is_the_workspace():
    # forwards: every point the loop puts P at (random angles, both assemblies) is reached;
    # backwards: for every grid point called reached, a configuration puts P there to 1e-12 m
    from dataclasses import replace
    link = load_two_input(EXAMPLES / "five-bar-path.toml").linkage
    rng = np.random.default_rng(7)
    q1, q2 = rng.uniform(-np.pi, np.pi, (2, 5000))
    for assembly in (1, -1):
        P = replace(link, assembly=assembly).state(q1, q2).points["P"][0]
        ok = np.isfinite(P[0])
        assert ok.sum() > 1000 and np.all(link.point_reach(P[:, ok])[0])
    g = np.linspace(-0.3, 0.5, 41)
    X, Y = np.meshgrid(g, g)
    pts = np.array([X.ravel(), Y.ravel()])
    reached = link.point_reach(pts)[0]
    assert 50 < reached.sum() < reached.size - 50
    p, h = link.point_offsets
    r = np.hypot(p, h)
    for P in pts[:, reached].T:
        ap = np.hypot(*P)
        beta = np.arccos(np.clip((link.crank1 ** 2 + ap ** 2 - r ** 2)
                                 / (2 * link.crank1 * ap), -1, 1))
        best = np.inf
        for q1 in (np.arctan2(P[1], P[0]) + beta, np.arctan2(P[1], P[0]) - beta):
            for q2 in _q2_for(link, q1, P):
                for assembly in (1, -1):
                    got = replace(link, assembly=assembly).state(q1, q2).points["P"][0]
                    if np.all(np.isfinite(got)):
                        best = min(best, float(np.hypot(*(got - P))))
        assert best < 1e-9, P


def test_a_reachable_stray_point_is_a_spike(tmp_path):
    # (100, 200) mm is inside the workspace but 44 mm off the path whose points lie 0.32 mm
    # apart: the spline would loop out to it and back
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, _with_line(100, "0.1,0.2")))
    assert e.value.field == "paths.loop.points_file" and e.value.value == "p.csv, line 100"
    assert "is a spike" in e.value.constraint
    assert "(p.csv, line 99, p.csv, line 101)" in e.value.constraint


def test_the_bundled_path_is_no_spike_and_a_needle_is(original):
    from hymac.linkage.two_input.path import check_spikes
    check_spikes(original.points)
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])          # four corners: no spike
    check_spikes(sq)
    needle = np.vstack([sq, [[0.0, 0.5], [-20.0, 0.5], [0.0, 0.51]]])
    with pytest.raises(InputError, match="spike"):
        check_spikes(needle)


def test_the_toml_route_is_checked_for_reach_too():
    from hymac.config_two_input import parse_two_input
    from hymac.io import read_toml
    d = read_toml("config", EXAMPLES / "five-bar-path.toml")[0]
    loop = d["paths"]["loop"]
    loop.pop("points_file")
    pts = load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path.points[::10]
    loop["points"] = [[f"{float(x) * 1e3!r} mm", f"{float(y) * 1e3!r} mm"] for x, y in pts]
    parse_two_input(d)                                     # the example's points: reached
    loop["points"][7] = ["5 m", "5 m"]
    with pytest.raises(InputError) as e:
        parse_two_input(d)
    assert e.value.field == "paths.loop.points" and e.value.value == "points[7]"
    assert "out of the five_bar's reach" in e.value.constraint


def _with_degree(tmp_path, value):
    """The example with ``degree = value`` (TOML text) next to its points file."""
    text = (EXAMPLES / "five-bar-path.toml").read_text()
    (tmp_path / "five-bar-path.csv").write_text("\n".join(CSV) + "\n")
    (tmp_path / "m.toml").write_text(text.replace(
        'points_file = "five-bar-path.csv"',
        f'points_file = "five-bar-path.csv"\ndegree = {value}'))
    return tmp_path / "m.toml"


@pytest.mark.parametrize("value", ["4", "7", "1", "3.0", '"5"', "true", "-5"])
def test_a_degree_other_than_3_or_5_is_refused_naming_the_field(tmp_path, value):
    with pytest.raises(InputError) as e:
        load_two_input(_with_degree(tmp_path, value))
    assert e.value.field == "paths.loop.degree"
    assert str(e.value.value) in (value.strip('"'), "True") or e.value.value == float(value)
    assert "must be 3 (a cubic spline) or 5 (a quintic, the default)" in e.value.constraint


def test_the_cli_exits_2_on_a_bad_degree(tmp_path, capsys):
    from hymac.cli import main
    f = _with_degree(tmp_path, "4")
    assert main(["two-input", str(f), "--no-figures", "-q", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "paths.loop.degree" in err and "internal" not in err


@pytest.mark.parametrize("degree", [3, 5])
def test_the_degree_sets_the_spline(tmp_path, original, degree):
    from scipy.interpolate import make_interp_spline
    path = load_two_input(_with_degree(tmp_path, degree)).paths["loop"].path
    assert path.degree == degree and original.degree == 5        # the default: quintic
    assert path._spline.c.shape[0] == degree + 1                  # its pieces' coefficients
    # the periodic spline of that degree in the chord length through the points
    closed = np.vstack([path.points, path.points[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
    ref = make_interp_spline(s, closed, k=degree, bc_type="periodic")
    q = np.linspace(0.0, s[-1], 777)
    for order in (0, 2):
        assert np.allclose(path.at(q, order).T, ref(q, order), rtol=1e-7,
                           atol=1e-9 * np.max(np.abs(ref(q, order))))


def test_the_closed_path_checks_its_degree():
    from hymac.linkage.two_input.path import ClosedPath
    th = np.linspace(0, 2 * np.pi, 9)[:-1]
    with pytest.raises(InputError) as e:
        ClosedPath(np.c_[np.cos(th), np.sin(th)] * 0.1, degree=4)
    assert e.value.field == "degree" and e.value.value == 4
