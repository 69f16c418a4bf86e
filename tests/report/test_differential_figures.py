"""Drawings of the differential machine (hymac.report.differential_figures): the
slider-crank's points are its kinematics (crank radius, rod length, the slide, the
travel the analysis designed), the positions figure draws eight labelled instants with its
texts clear of one another, and the animation is one cycle of distinct frames; the CLI
writes both for a rig TOML."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from hymac.analysis.two_input import analyse_two_input  # noqa: E402
from hymac.cli import main  # noqa: E402
from hymac.config_two_input import load_two_input  # noqa: E402
from hymac.errors import InputError  # noqa: E402
from hymac.report import differential_figures as D  # noqa: E402

RIG_TOML = Path(__file__).resolve().parents[2] / "src" / "hymac" / "data" / "thesis-rig.toml"


@pytest.fixture(scope="module")
def machine():
    return load_two_input(RIG_TOML)


@pytest.fixture(scope="module")
def rdr(machine):
    return analyse_two_input(machine, ["rdr"], 120).motions["rdr"]


def test_the_points_are_the_slider_crank_s_kinematics(rdr):
    sc = rdr.linkage.linkage
    idx = np.arange(len(rdr.t))
    p = D.slider_crank_points(rdr, idx)
    r, l, y, h = sc.crank_radius, sc.rod_length, sc.offset, sc.stroke
    assert np.allclose(np.hypot(*p["C"]), r, rtol=0, atol=1e-15)
    assert np.allclose(np.hypot(*(p["G"] - p["C"])), l, rtol=0, atol=1e-15)
    assert np.allclose(p["G"][1], y, rtol=0, atol=1e-15)
    # the travel from the outer dead centre is the designed motion (eq. (3.1)), to round-off
    # of the 0.26 m slide position it is taken from
    assert np.max(np.abs(p["x"] - rdr.x)) < 1e-14
    assert np.ptp(p["x"]) == pytest.approx(h, rel=1e-12)
    th = rdr.linkage.crank(rdr.motion.q1, rdr.motion.q2)
    assert np.allclose(p["theta"], th, rtol=0, atol=0)


def test_the_positions_figure(rdr, machine):
    import matplotlib.pyplot as plt
    from matplotlib.text import Text
    fig = D.differential_positions(rdr, machine)
    try:
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        ax, ad = fig.axes
        labels = [t for t in ax.texts if t.get_text().endswith(" ms")]
        assert len(labels) == 8
        boxes = [Text.get_window_extent(t, r) for t in labels]
        for i, a in enumerate(boxes):
            assert ax.bbox.contains(a.x0, a.y0) and ax.bbox.contains(a.x1, a.y1)
            assert not any(a.overlaps(b) for b in boxes[:i]), labels[i].get_text()
        # axis labels clear of their tick labels and of the other axes (the equal aspect
        # moves the limits, not the box the layout measured)
        for a in (ax, ad):
            lab = a.xaxis.label.get_window_extent(r)
            ticks = [t.label1.get_window_extent(r) for t in a.xaxis.get_major_ticks()
                     if t.label1.get_visible() and t.label1.get_text()]
            assert ticks and not any(lab.overlaps(b) for b in ticks)
        assert not ax.get_window_extent(r).overlaps(ad.get_window_extent(r))
        # the right panel: the crank's angle is the sum of the two shares, as drawn
        lines = {ln.get_label(): ln.get_ydata() for ln in ad.lines}
        q1 = next(v for k, v in lines.items() if k.startswith("constant-speed share"))
        q2 = next(v for k, v in lines.items() if k.startswith("servo share"))
        th = next(v for k, v in lines.items() if k.startswith("crank theta_3"))
        assert np.allclose(q1 + q2, th, rtol=0, atol=1e-9)
        assert "casing, through the belt" in " ".join(lines)
    finally:
        plt.close(fig)
    with pytest.raises(InputError, match="positions"):
        D.differential_positions(rdr, machine, positions=1)


def test_the_animation_is_one_cycle_of_distinct_frames(rdr, machine, tmp_path):
    from PIL import Image, ImageChops
    path = D.differential_animation(rdr, tmp_path / "a.gif", machine, frames=6)
    frames = []
    with Image.open(path) as im:
        assert im.n_frames == 6 and im.size == (900, 440)
        for k in range(6):
            im.seek(k)
            frames.append(im.convert("RGB"))
    for a, b in zip(frames, frames[1:]):
        assert ImageChops.difference(a, b).getbbox() is not None
    for bad in (1, 401, 2.5):
        with pytest.raises(InputError, match="frames"):
            D.differential_animation(rdr, tmp_path / "b.gif", machine, frames=bad)
    press = load_two_input(None)
    pa = next(iter(analyse_two_input(press, None, 60).motions.values()))
    with pytest.raises(InputError, match="DifferentialLinkage"):
        D.differential_positions(pa)


def test_the_cli_draws_the_differential(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["two-input", str(RIG_TOML), "--motion", "rr", "--frames", "3", "--points",
                 "90", "--out", str(out), "-q"]) == 0
    capsys.readouterr()
    from PIL import Image
    with Image.open(out / "rr-positions.png") as im:
        assert im.size[0] > 500
    with Image.open(out / "rr-animation.gif") as im:
        assert im.n_frames == 3
    assert "rr-positions.png" in (out / "report.html").read_text()
