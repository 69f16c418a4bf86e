"""A path's points as users write them (audit of issue 14): a closing point repeating the
first is dropped, a repeated point is named by its line, too few points are counted, an
open path is refused as open (not closed by a chord and refused at a singularity)."""

from pathlib import Path

import numpy as np
import pytest

from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.path import OPEN_GAP, ClosedPath, checked_points

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _machine(tmp_path, rows):
    """The path example with its CSV replaced by ``rows`` (after its 3 header lines)."""
    head = (EXAMPLES / "five-bar-path.csv").read_text().splitlines()[:3]
    (tmp_path / "p.csv").write_text("\n".join(head + [f"{x!r},{y!r}" for x, y in rows]) + "\n")
    text = (EXAMPLES / "five-bar-path.toml").read_text()
    (tmp_path / "m.toml").write_text(text.replace('"five-bar-path.csv"', '"p.csv"'))
    return tmp_path / "m.toml"


@pytest.fixture(scope="module")
def original():
    return load_two_input(EXAMPLES / "five-bar-path.toml").paths["loop"].path


def test_a_closing_point_repeating_the_first_is_dropped(tmp_path, original):
    pts = original.points
    closed = np.vstack([pts, pts[:1]])
    path = load_two_input(_machine(tmp_path, closed.tolist())).paths["loop"].path
    np.testing.assert_array_equal(path.points, pts)
    assert path.length == original.length
    assert np.array_equal(ClosedPath(closed).points, pts)      # the API alike


def test_a_repeated_point_is_named_by_its_line(tmp_path, original):
    pts = original.points.tolist()
    rows = pts[:5] + [pts[4]] + pts[5:]         # data row 6 repeats row 5: lines 9 and 8
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, rows))
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == "p.csv, line 9"
    assert "repeats the point before it (p.csv, line 8)" in e.value.constraint
    assert "drop the repeated point" in e.value.constraint


def test_too_few_points_are_counted(tmp_path, original):
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, original.points[:3].tolist()))
    assert e.value.value == "3 points" and "must be 4" in e.value.constraint


def test_an_open_path_is_refused_as_open(tmp_path, original):
    half = original.points[:500]
    with pytest.raises(InputError) as e:
        load_two_input(_machine(tmp_path, half.tolist()))
    assert e.value.field == "paths.loop.points_file"
    assert e.value.value == "p.csv, line 503 -> p.csv, line 4"
    assert e.value.constraint.startswith("the path is open")
    gap = np.hypot(*(half[-1] - half[0]))
    assert f"{gap * 1e3:.4g} mm" in e.value.constraint


def test_the_open_gap_threshold():
    # a square of four points (the closing side as long as the others) is closed; the same
    # square missing most of its last side is open only beyond OPEN_GAP spacings
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    assert np.array_equal(checked_points(sq), sq)
    dense = np.array([[x, 0.0] for x in np.linspace(0, 1, 11)] + [[1.0, 1.0], [0.0, 1.0]])
    checked_points(dense)                 # gap 1 = spacing 1: closed
    line = np.array([[x, 0.01 * x * x] for x in np.linspace(0, 1, 11)])
    gap, spacing = np.hypot(*(line[-1] - line[0])), np.max(np.hypot(*np.diff(line, axis=0).T))
    assert gap > OPEN_GAP * spacing
    with pytest.raises(InputError, match="the path is open"):
        checked_points(line)
    with pytest.raises(InputError) as e:
        checked_points([[0, 0], [1, 0], [1, 0], [0, 1.0]], ["a", "b", "c", "d"])
    assert e.value.value == "c" and "(b)" in e.value.constraint
