"""The two-input figures drawn the fast way are the pictures the full drawing gives.

* The animation's frames, drawn once as a background and then only the moving links,
  the spines and the title a frame (blitting), are every pixel the frames of a full
  drawing of the figure a frame (as ``FuncAnimation`` drew them).
* The GIF's one palette (:func:`write_gif`) shows the frames about as well as
  matplotlib's ``PillowWriter`` (a palette cut for each frame by Pillow), which wrote these
  GIFs before: the bound is stated below, measured on the bundled press and five-bar.
* A figure saved by :func:`save` (drawn on a text-caching canvas, encoded by
  ``encode_png``) decodes to the pixels ``savefig`` writes for a pyplot figure.
"""

from io import BytesIO
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")
from PIL import Image, ImageSequence  # noqa: E402

from hymac.analysis.two_input import analyse_two_input  # noqa: E402
from hymac.config_two_input import load_two_input  # noqa: E402
from hymac.report import two_input_figures as T  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CASES = [("seven-link-press.toml", "dwell_press"), ("five-bar.toml", "lift"),
         ("five-bar-path.toml", "loop")]
_CACHE: dict = {}


def _motion(file, motion):
    if (file, motion) not in _CACHE:
        _CACHE[file, motion] = analyse_two_input(load_two_input(EXAMPLES / file), [motion],
                                                 120).motions[motion]
    return _CACHE[file, motion]


def _decoded(path):
    with Image.open(path) as im:
        return np.stack([np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)])


@pytest.mark.parametrize("file, motion", CASES)
def test_blitted_frames_are_the_full_drawings(file, motion):
    m = _motion(file, motion)
    fast = T.animation_frames(m, 7)
    full = T.animation_frames(m, 7, blit=False)
    assert len(fast) == len(full) == 7
    for k, (a, b) in enumerate(zip(fast, full)):
        assert a.shape == b.shape and np.array_equal(a, b), f"frame {k}"
    # the frames do move (a test of the comparison itself)
    assert not np.array_equal(fast[0], fast[3])


def test_blitted_frames_are_funcanimation_frames():
    """The first frames against matplotlib's own FuncAnimation + PillowWriter drawing
    (each frame's artists removed and drawn anew), as the code before drew them."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    m = _motion(*CASES[0])
    frames = 4
    ours = T.animation_frames(m, frames)
    fig, ax = plt.subplots(figsize=(5.5, 5))
    T._frame(ax, m)
    idx = np.linspace(0, len(m.t), frames, endpoint=False).astype(int)
    arts, title = [], ax.set_title("")

    def update(k):
        for a in arts:
            a.remove()
        arts.clear()
        arts.extend(T._draw(ax, T._points(m, idx[k])))
        title.set_text(f"{m.name}   t = {m.t[idx[k]] * 1e3:5.0f} ms   "
                       f"u = {m.x[idx[k]] * 1e3:6.1f} mm")
        return arts

    grabbed = []

    class Capture(PillowWriter):
        def finish(self):
            grabbed.extend(np.asarray(f) for f in self._frames)

    FuncAnimation(fig, update, frames=frames, blit=False).save("unused.gif", writer=Capture(fps=15))
    plt.close(fig)
    assert len(grabbed) == frames
    for k in range(frames):
        assert np.array_equal(grabbed[k][..., :3], ours[k][..., :3]), f"frame {k}"


@pytest.mark.parametrize("file, motion", CASES)
def test_gif_palette_no_worse_than_pillowwriter(file, motion, tmp_path):
    """Error of each channel [levels of 255] of the decoded GIF against the drawn frames.
    PillowWriter's (Pillow's median cut a frame) on 12 frames of these drawings
    (2026-12-17): mean 0.019 ... 0.031, largest 60 ... 69; the one palette's: mean within
    20 % of it (measured +1, +14, +6 %; at 60 frames +5, +9, +6 %), largest not above it
    (measured 55, 50, 58 against 62, 69, 60)."""
    frames = np.stack(T.animation_frames(_motion(file, motion), 12))
    rgb = frames[..., :3].astype(int)
    ours = _decoded(T.write_gif(frames, tmp_path / "a.gif", 15))
    images = [Image.fromarray(np.ascontiguousarray(f[..., :3]), "RGB") for f in frames]
    buf = BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=66, loop=0)
    theirs = _decoded(buf)
    e_ours, e_theirs = np.abs(ours - rgb), np.abs(theirs - rgb)
    assert ours.shape == rgb.shape
    assert e_ours.mean() <= 1.2 * e_theirs.mean(), (e_ours.mean(), e_theirs.mean())
    assert e_ours.max() <= e_theirs.max(), (e_ours.max(), e_theirs.max())
    with Image.open(tmp_path / "a.gif") as im:        # timing and loop as before
        assert im.n_frames == 12 and im.info["loop"] == 0 and im.info["duration"] == 60


def test_gif_of_few_colours_is_exact(tmp_path):
    rng = np.random.default_rng(3)
    palette = rng.integers(0, 256, (200, 3), dtype=np.uint8)
    frames = np.full((5, 30, 40, 4), 255, np.uint8)
    frames[..., :3] = palette[rng.integers(0, 200, (5, 30, 40))]
    assert np.array_equal(_decoded(T.write_gif(frames, tmp_path / "e.gif", 10)),
                          frames[..., :3])


def test_gif_needs_opaque_frames(tmp_path):
    frames = np.zeros((2, 4, 4, 4), np.uint8)
    with pytest.raises(ValueError, match="opaque"):
        T.write_gif(frames, tmp_path / "t.gif", 10)


@pytest.mark.parametrize("kind", ["mechanism_positions", "output_path", "input_motions",
                                  "torques_and_powers"])
def test_saved_png_is_savefig_of_a_pyplot_figure(kind, tmp_path, monkeypatch):
    """The figure built on the caching canvas and encoded by encode_png against the same
    figure built by pyplot and written by savefig (the code before)."""
    import matplotlib.pyplot as plt

    m = _motion(*CASES[1])
    ours = T.save(getattr(T, kind)(m), tmp_path / "ours")

    def pyplot_subplots(nrows=1, ncols=1, **kw):
        return plt.subplots(nrows, ncols, **kw)

    monkeypatch.setattr(T, "_subplots", pyplot_subplots)
    f = getattr(T, kind)(m)
    assert type(f.canvas).__name__ == "FigureCanvasAgg"
    theirs = T.save(f, tmp_path / "theirs")          # not the caching canvas: savefig
    with Image.open(ours) as a, Image.open(theirs) as b:
        x, y = np.asarray(a.convert("RGBA")), np.asarray(b.convert("RGBA"))
    assert x.shape == y.shape and np.array_equal(x, y)
