"""A quintic through sparse or sharply turning points overshoots (issue 14, left open
7b): :func:`hymac.linkage.two_input.path_shape.check_shape` refuses a spline that turns
back between two points (a loop or cusp the points do not have) or leaves their polygon's
neighbourhood, naming the two points as the user wrote them (the file's lines), the value
and the constraint with the remedy; smooth shapes, sparse ones included, pass."""

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.path import ClosedPath
from hymac.linkage.two_input.path_shape import OVERSHOOT, SLACK, WARN_OVERSHOOT, check_shape

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _ring(n, shape):
    th = np.linspace(0.0, 2 * np.pi, n + 1)[:-1]
    return shape(th)


SMOOTH = {
    "circle, 8 points": lambda th: np.c_[0.1 * np.cos(th), 0.1 * np.sin(th)],
    "ellipse 5:1, 6 points": lambda th: np.c_[0.1 * np.cos(th), 0.02 * np.sin(th)],
    "limacon with an inner loop, 10 points":
        lambda th: np.c_[(0.05 + 0.1 * np.cos(th)) * np.cos(th),
                         (0.05 + 0.1 * np.cos(th)) * np.sin(th)],
    "five-petal rose, 15 points":
        lambda th: np.c_[(1 + 0.3 * np.cos(5 * th)) * np.cos(th),
                         (1 + 0.3 * np.cos(5 * th)) * np.sin(th)] * 0.1,
}


@pytest.mark.parametrize("name", sorted(SMOOTH))
def test_smooth_shapes_pass_sparse_ones_too(name):
    n = int(name.split(", ")[-1].split()[0])
    for degree in (3, 5):
        path = ClosedPath(_ring(n, SMOOTH[name]), degree=degree)
        # not refused; but where the points are too sparse to pin the spline's bulge it
        # is warned of (the 5:1 ellipse's long sides: 6.6 mm off the chord for the quintic
        # where the ellipse itself is 2.7 mm off it and a shape-preserving arc 5.0 mm; the
        # rose's 15 points straddle its petals); the circle's and limacon's bulge below
        # the shape-preserving arc (a smooth curve resolved by its points)
        warned = bool(path.shape_warnings)
        assert warned == (name in ("ellipse 5:1, 6 points", "five-petal rose, 15 points"))
        assert check_shape(path) == list(path.shape_warnings)


def test_the_bundled_path_passes():
    path = load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path
    assert check_shape(path) == [] and path.shape_warnings == ()


def _sparse_stretch(degree=5):
    # a three-lobed ring, 30 points on its first half and 15 on its second: at the change
    # of spacing (points 31 -> 32 -> 33) the spline bulges beyond the shape-preserving arc
    a = np.concatenate([np.linspace(0, np.pi, 30, endpoint=False),
                        np.linspace(np.pi, 2 * np.pi, 15, endpoint=False)])
    r = 0.05 + 0.01 * np.cos(3 * a)
    pts = np.c_[r * np.cos(a), r * np.sin(a)]
    return pts, ClosedPath(pts, tuple(f"p.csv, line {k + 2}" for k in range(len(pts))),
                           degree)


def test_a_moderate_overshoot_is_warned_of_naming_the_lines():
    pts, path = _sparse_stretch()
    (w,) = path.shape_warnings
    assert w.startswith("the path's quintic spline overshoots the polygon of its points")
    assert "p.csv, line 32 -> p.csv, line 33" in w and f"{WARN_OVERSHOOT * 100:g} %" in w
    assert "add points there" in w
    # the number it names is the spline's: its largest distance from the chord's line
    # (17 samples an interval: within 0.2 % of a 4001-sample maximum), beyond the
    # shape-preserving bulge by more than WARN_OVERSHOOT of the chord (and within the
    # refusal's limit: the path was not refused)
    import re
    k = 30
    p0, p1 = pts[k], pts[k + 1]
    c = float(np.hypot(*(p1 - p0)))
    u = (p1 - p0) / c
    xy = path.at(np.linspace(path.knots[k], path.knots[k] + c, 4001))
    d = float(np.max(np.abs((xy[0] - p0[0]) * u[1] - (xy[1] - p0[1]) * u[0])))
    got = re.search(r"line 33: ([0-9.]+) mm off the chord of ([0-9.]+) mm, [0-9.]+ % of it "
                    r"beyond the shape-preserving arc's ([0-9.]+) mm", w)
    assert float(got[1]) * 1e-3 == pytest.approx(d, rel=2e-3)
    assert float(got[2]) * 1e-3 == pytest.approx(c, rel=1e-3)
    assert d - float(got[3]) * 1e-3 > WARN_OVERSHOOT * c
    # the same ring evenly spaced: no warning
    a = np.linspace(0, 2 * np.pi, 45, endpoint=False)
    r = 0.05 + 0.01 * np.cos(3 * a)
    assert ClosedPath(np.c_[r * np.cos(a), r * np.sin(a)]).shape_warnings == ()


def test_the_cubic_is_warned_of_by_its_name():
    _, path = _sparse_stretch(3)
    (w,) = path.shape_warnings
    assert w.startswith("the path's cubic spline overshoots")


def test_the_overshoot_warning_reaches_the_analysis():
    import dataclasses

    from hymac.analysis.two_input import analyse_path_two_input
    machine = load_two_input(EXAMPLES / "five-bar-path.toml")
    spec = machine.paths["loop"]
    path = dataclasses.replace(spec.path)
    object.__setattr__(path, "shape_warnings", ("the path's quintic spline overshoots X",))
    a = analyse_path_two_input(machine, dataclasses.replace(spec, path=path), 90,
                               interpolation=False)
    assert "the path's quintic spline overshoots X" in a.warnings
    assert a.interpolation is None


def test_a_star_turns_back_and_is_refused_naming_the_points():
    # ten points alternating between radii 1 and 0.4: the polygon turns by 142 deg at the
    # outer points, and the quintic through them makes loops at the tips
    th = np.linspace(0, 2 * np.pi, 11)[:-1]
    r = np.where(np.arange(10) % 2, 0.04, 0.1)
    with pytest.raises(InputError) as e:
        ClosedPath(np.c_[r * np.cos(th), r * np.sin(th)])
    assert e.value.field == "path" and e.value.value == "point 1 -> point 2"
    assert "turns back" in e.value.constraint and "add points" in e.value.constraint


def test_a_long_thin_loop_drawn_by_its_corners_is_refused_as_overshoot():
    # a 3 x 0.1 m strip given by 8 points 1 m apart: the spline swings 0.19 m off its
    # long sides (the strip is 0.1 m wide); the error names the interval and both numbers
    pts = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [3, 0.1], [2, 0.1], [1, 0.1], [0, 0.1]],
                   float)
    with pytest.raises(InputError) as e:
        ClosedPath(pts, tuple(f"p.csv, line {k + 4}" for k in range(8)))
    assert e.value.value == "p.csv, line 5 -> p.csv, line 6"
    c = e.value.constraint
    assert "leaves their polygon" in c and "189.8 mm off the chord" in c
    assert f"allowed {OVERSHOOT:g} times" in c and "1000 mm apart" in c
    # the number is the spline's: the periodic quintic in the chord length through the
    # points (scipy's, built here), its largest distance from the chord's line y = 0
    closed = np.vstack([pts, pts[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
    spline = make_interp_spline(s, closed, k=5, bc_type="periodic")
    assert np.max(np.abs(spline(np.linspace(1.0, 2.0, 2001))[:, 1])) == pytest.approx(
        0.1898, abs=2e-4)


def test_the_same_strip_with_points_along_it_passes():
    # the remedy the error gives: points along the sides, spaced like their neighbours,
    # and the ends rounded by points on an arc
    x = np.linspace(0.0, 3.0, 31)
    arc = np.linspace(-np.pi / 2, np.pi / 2, 7)[1:-1]
    right = np.c_[3 + 0.05 * np.cos(arc), 0.05 + 0.05 * np.sin(arc)]
    left = np.c_[-0.05 * np.cos(arc), 0.05 - 0.05 * np.sin(arc)]
    pts = np.vstack([np.c_[x, 0 * x], right, np.c_[x[::-1], 0.1 + 0 * x], left])
    check_shape(ClosedPath(pts))


def test_a_straight_stretch_after_a_corner_may_not_wave_beyond_the_slack():
    # a D: half a circle closed by its diameter, 12 + 10 points; the quintic rings on the
    # straight side (4.0 mm on a 182 mm chord: 2.2 %, the slack 2 %)
    arc = np.linspace(0, np.pi, 12)
    line = np.linspace(-1, 1, 12)[1:-1]
    pts = np.vstack([np.c_[np.cos(arc), np.sin(arc)], np.c_[line, 0 * line]])
    with pytest.raises(InputError) as e:
        ClosedPath(pts)
    assert "shape-preserving arc through them bulges 0 mm" in e.value.constraint
    assert SLACK == 0.02


def test_the_file_route_names_the_lines(tmp_path):
    head = (EXAMPLES / "five-bar-path.csv").read_text().splitlines()[:3]
    # a star around the bundled path's centre, within the five-bar's reach
    base = load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path.points
    c = base.mean(axis=0)
    th = np.linspace(0, 2 * np.pi, 11)[:-1]
    r = np.where(np.arange(10) % 2, 0.004, 0.012)
    rows = (c + np.c_[r * np.cos(th), r * np.sin(th)]).tolist()
    (tmp_path / "p.csv").write_text("\n".join(head + [f"{x!r},{y!r}" for x, y in rows]) + "\n")
    text = (EXAMPLES / "five-bar-path.toml").read_text()
    (tmp_path / "m.toml").write_text(text.replace('"five-bar-path.csv"', '"p.csv"'))
    with pytest.raises(InputError) as e:
        load_two_input(tmp_path / "m.toml")
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == "p.csv, line 4 -> p.csv, line 5"
    assert "turns back" in e.value.constraint


@pytest.mark.parametrize("scale", [1e90, 1e-90])
def test_a_spline_that_is_not_finite_is_refused_not_followed(scale):
    # within the 1e100 m bound of every value, but the quintic's coefficients overflow
    # (1e90 m: powers of the spacing to the fifth) or underflow: refused, not NaN
    th = np.linspace(0, 2 * np.pi, 9)[:-1]
    with pytest.raises(InputError) as e:
        ClosedPath(scale * np.c_[np.cos(th), np.sin(th)])
    assert e.value.field == "path" and "cannot be evaluated in double precision" in \
        e.value.constraint


def test_the_overshoot_warning_names_the_files_lines(tmp_path):
    # the sparse stretch of test_a_moderate_overshoot... scaled to 10 mm around the bundled
    # path's centre (within the five-bar's reach), written as a CSV after its header
    head = (EXAMPLES / "five-bar-path.csv").read_text().splitlines()[:3]
    base = load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path.points
    pts, _ = _sparse_stretch()
    rows = (base.mean(axis=0) + 0.2 * pts).tolist()
    (tmp_path / "p.csv").write_text("\n".join(head + [f"{x!r},{y!r}" for x, y in rows]) + "\n")
    text = (EXAMPLES / "five-bar-path.toml").read_text()
    (tmp_path / "m.toml").write_text(text.replace('"five-bar-path.csv"', '"p.csv"'))
    (w,) = load_two_input(tmp_path / "m.toml").paths["loop"].path.shape_warnings
    # the file's line of point k (from 0) is k + 4 (two comments and the header first)
    assert "p.csv, line 34 -> p.csv, line 35" in w and "overshoots the polygon" in w
