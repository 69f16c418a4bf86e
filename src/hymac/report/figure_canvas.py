"""An Agg canvas whose renderer remembers the text it drew: each string's glyph layout and
each glyph's bitmap, so that a tick label, axis label or legend entry drawn again (in the
next figure of a report, or the same figure drawn for the next motion) is not laid out and
rasterised again.  Pixels are those of matplotlib's own Agg renderer (a test compares the
report's figures drawn by both).

matplotlib 3.11's Agg renderer lays out each string (``FT2Font._layout``, ~1 ms a string)
and rasterises each glyph at its sub-pixel position (``FT2Font._render_glyph``) at every
drawing; together with the Python loop around them that is ~30 % of drawing a report
figure.  Here:

* the fonts of a font description (``FontProperties``: the font files matplotlib's font
  manager finds for it) are kept by the description's values and matplotlib's font
  family settings; the size of a string (its width, height and descent, which
  matplotlib keeps for each renderer, so for each new figure measures again) by the
  description, resolution, string and hinting; the font's line metrics (ascent, descent,
  line gap, which matplotlib reads from the font's tables for every text it lays out)
  by the description and resolution;
* the layout of a string is kept by font object, size, resolution, string, hinting,
  features and language (what ``_layout`` reads);
* a glyph's bitmap is kept by font, size, resolution, glyph, slant, extension, angle,
  hinting, anti-aliasing and the *fractional* part (in FreeType's 1/64 pixel) of its
  position: FreeType places the (hinted, transformed) outline by the 26.6 fixed-point
  offset, so a whole-pixel shift moves the bitmap by whole pixels and leaves its content
  as it is; the cache stores the bitmap with its corner relative to the whole-pixel part.

Where the private calls it relies on (``_layout``, ``_render_glyph``, ``_set_transform``)
are missing (another matplotlib), :class:`CachingCanvas` is matplotlib's own canvas.
The caches are bounded (:data:`MAX_ENTRIES` each, emptied when full).
"""

from __future__ import annotations

import math

import matplotlib as mpl
import numpy as np
from matplotlib.backends import backend_agg
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.ft2font import FT2Font

__all__ = ["CachingCanvas", "CachingRenderer", "MAX_ENTRIES", "SUPPORTED"]

#: Entries kept in each cache (layouts, glyph bitmaps) before it is emptied.
MAX_ENTRIES = 20_000
#: Whether this matplotlib has the renderer internals the caches stand in for.
SUPPORTED = all(hasattr(FT2Font, a) for a in ("_layout", "_render_glyph", "_set_transform")) \
    and hasattr(RendererAgg, "_draw_text_glyphs_and_boxes") \
    and all(hasattr(backend_agg, a) for a in ("get_hinting_flag", "RenderMode", "get_font",
                                             "_fontManager"))

_LAYOUTS: dict = {}
_GLYPHS: dict = {}
_FONTS: dict = {}
_SIZES: dict = {}
_HEIGHTS: dict = {}
_FAMILIES = ("font.serif", "font.sans-serif", "font.cursive", "font.fantasy",
             "font.monospace", "font.family")


def _font_key(prop) -> tuple:
    """What the fonts found for ``prop`` depend on: its values (what its hash is made of)
    and matplotlib's font family settings."""
    rc = mpl.rcParams
    return tuple(prop.__dict__.values()) + tuple(tuple(rc[k]) for k in _FAMILIES)


def _remember(cache: dict, key, value):
    if len(cache) >= MAX_ENTRIES:
        cache.clear()
    cache[key] = value
    return value


class CachingRenderer(RendererAgg):
    """matplotlib's Agg renderer, with its text layout and glyph rasterisation cached (see
    the module's docstring)."""

    def _prepare_font(self, font_prop):
        # RendererAgg's, the font manager's search looked up first
        font = backend_agg.get_font(self._font_paths(font_prop))
        font.clear()
        font.set_size(font_prop.get_size_in_points(), self.dpi)
        return font

    def _font_paths(self, prop):
        key = _font_key(prop)
        paths = _FONTS.get(key)
        if paths is None:
            paths = _remember(_FONTS, key, backend_agg._fontManager._find_fonts_by_props(prop))
        return paths

    def _get_font_height_metrics(self, prop):
        # matplotlib's Text._get_layout asks a renderer for these first, else reads them
        # from the font's tables itself at each layout: the same reading, kept
        key = (_font_key(prop), self.dpi)
        hit = _HEIGHTS.get(key)
        if hit is None:
            font = backend_agg.get_font(self._font_paths(prop))
            hit = (None, None, None)
            for table_name, linegap_key, ascent_key, descent_key in (
                    ("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"),
                    ("hhea", "lineGap", "ascent", "descent")):
                table = font.get_sfnt_table(table_name)
                if table is None:
                    continue
                fontsize = prop.get_size_in_points()
                units_per_em = font.get_sfnt_table("head")["unitsPerEm"]
                scale = 1 / units_per_em * fontsize * self.dpi / 72
                hit = (table[ascent_key] * scale, -table[descent_key] * scale,
                       table[linegap_key] * scale)
                break
            _remember(_HEIGHTS, key, hit)
        return hit

    def get_text_width_height_descent(self, s, prop, ismath):
        if ismath:
            return super().get_text_width_height_descent(s, prop, ismath)
        key = (_font_key(prop), self.dpi, s, backend_agg.get_hinting_flag())
        hit = _SIZES.get(key)
        if hit is None:
            hit = _remember(_SIZES, key, super().get_text_width_height_descent(s, prop, ismath))
        return hit

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
        # the body of RendererAgg.draw_text, the layout looked up first
        if ismath:
            return self.draw_mathtext(gc, x, y, s, prop, angle)
        font = self._prepare_font(prop)
        flags = backend_agg.get_hinting_flag()
        features = mtext.get_fontfeatures() if mtext is not None else None
        language = mtext.get_language() if mtext is not None else None
        size = prop.get_size_in_points()
        key = (id(font), size, self.dpi, s, flags, repr(features), repr(language))
        hit = _LAYOUTS.get(key)
        if hit is None:
            items = font._layout(s, flags=flags, features=features, language=language)
            hit = _remember(_LAYOUTS, key, (font, tuple(
                (item.ft_object, item.glyph_index, item.x, item.y) for item in items)))
        self._draw_text_glyphs_and_boxes(
            gc, x, y, angle, ((ft, size, g, 0, 1, gx, gy) for ft, g, gx, gy in hit[1]), [])

    def _draw_text_glyphs_and_boxes(self, gc, x, y, angle, glyphs, boxes):
        # RendererAgg's, each glyph's bitmap looked up by its sub-pixel position first
        if boxes:
            boxes = list(boxes)
        cos = math.cos(math.radians(angle))
        sin = math.sin(math.radians(angle))
        flags = backend_agg.get_hinting_flag()
        aa = bool(gc.get_antialiased())
        height = self.height
        rest = []
        for glyph in glyphs:
            font, size, index, slant, extend, dx, dy = glyph
            px = round(0x40 * (x + dx * cos - dy * sin))
            py = round(0x40 * (height - y + dx * sin + dy * cos))
            key = (id(font), size, self.dpi, index, slant, extend, angle, flags, aa,
                   px & 63, py & 63)
            hit = _GLYPHS.get(key)
            if hit is None:
                font.set_size(size, self.dpi)
                font._set_transform(
                    (0x10000 * np.array([[cos, -sin], [sin, cos]])
                     @ [[extend, extend * slant], [0, 1]]).round().astype(int), [px, py])
                bitmap = font._render_glyph(
                    index, flags,
                    backend_agg.RenderMode.NORMAL if aa else backend_agg.RenderMode.MONO)
                buffer = np.array(bitmap.buffer)
                if not aa:
                    buffer *= 0xff
                hit = _remember(_GLYPHS, key, (font, buffer, bitmap.left - (px >> 6),
                                               bitmap.top - (py >> 6)))
            _font, buffer, left, top = hit
            # draw_text_image's y is downwards & the bitmap's bottom side
            self._renderer.draw_text_image(
                buffer, (px >> 6) + left, int(height) - ((py >> 6) + top) + buffer.shape[0],
                0, gc)
        if boxes:                  # rules of mathtext / TeX: matplotlib's own drawing
            super()._draw_text_glyphs_and_boxes(gc, x, y, angle, rest, boxes)


class CachingCanvas(FigureCanvasAgg):
    """matplotlib's Agg canvas drawing with a :class:`CachingRenderer` (matplotlib's own
    renderer where :data:`SUPPORTED` is False)."""

    def get_renderer(self):
        if not SUPPORTED:
            return super().get_renderer()
        w, h = self.get_width_height(physical=True)
        key = w, h, self.figure.dpi
        if self._lastKey != key:
            self.renderer = CachingRenderer(w, h, self.figure.dpi)
            self._lastKey = key
        return self.renderer
