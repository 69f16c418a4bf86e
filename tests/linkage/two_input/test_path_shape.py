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
from hymac.linkage.two_input.path_shape import OVERSHOOT, SLACK, check_shape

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
    check_shape(ClosedPath(_ring(n, SMOOTH[name])))


def test_the_bundled_path_passes():
    check_shape(load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path)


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
