"""Numbers in cells drawn from cached bitmaps: the live figures' fastest text.

A grid figure redraws dozens of short numbers on every slider move, and matplotlib lays out
and rasterises each glyph every time (about 1 ms a number). :class:`StampText` renders each
distinct (string, colour, font, alignment) once into a small transparent bitmap and then
only composites that bitmap at the text's place (a few microseconds). Only on Agg, for
unrotated text without a box (several lines and mathtext are fine); anything else draws as a
plain ``Text``.
The anchor is rounded to a whole pixel (plain text is placed to 1/64 pixel): a shift of at
most half a pixel.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import IdentityTransform

__all__ = ["StampLine", "StampText", "cache_glyphs", "stamp_line", "stamp_text"]

_STAMPS: dict[tuple, tuple[np.ndarray, int, int] | None] = {}
_MAX_STAMPS = 4096


def _cached(store: dict, key: tuple, make: Callable[[], Any]) -> Any:
    """``store[key]``, made by ``make()`` the first time; a full store is emptied first."""
    if key not in store:
        if len(store) >= _MAX_STAMPS:
            store.clear()
        store[key] = make()
    return store[key]


def _key(text: Text, dpi: float) -> tuple:
    fp = text.get_fontproperties()
    return (
        text.get_text(),
        to_rgba(text.get_color(), text.get_alpha()),
        fp.get_family()[0] if fp.get_family() else "",
        fp.get_size_in_points(),
        fp.get_weight(),
        fp.get_style(),
        text.get_horizontalalignment(),
        text.get_verticalalignment(),
        float(dpi),
    )


_SCRATCH: dict[float, tuple[Text, Any]] = {}
_SCRATCH_PX = (640, 160)  # larger than any number in a cell


def _scratch(dpi: float) -> tuple[Text, Any]:
    """One transparent scratch canvas per dpi: a text artist on it and its renderer."""
    if dpi not in _SCRATCH:
        width, height = _SCRATCH_PX
        fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        fig.patch.set_alpha(0.0)
        text = Text()
        text.set_figure(fig)
        renderer = FigureCanvasAgg(fig).get_renderer()
        cache_glyphs(renderer)  # a number's glyphs are rasterised once, not once per number
        _SCRATCH[dpi] = (text, renderer)
    return _SCRATCH[dpi]


def _render(text: Text, dpi: float, piece: str | None = None) -> tuple[np.ndarray, int, int] | None:
    """The text alone on a transparent canvas: (RGBA rows top first, dx, dy) where (dx, dy)
    is the bitmap's lower-left corner relative to the anchor, in pixels (y up). A ``piece`` of
    a :class:`StampLine` is drawn instead, from its baseline's left end."""
    scratch, renderer = _scratch(dpi)
    width, height = _SCRATCH_PX
    cx, cy = width // 2, height // 2
    scratch.update_from(text)
    scratch.set_text(text.get_text() if piece is None else piece)
    if piece is not None:
        scratch.set_horizontalalignment("left")
        scratch.set_verticalalignment("baseline")
    scratch.set_position((cx, cy))
    scratch.set_transform(IdentityTransform())
    scratch.set_clip_on(False)
    renderer.clear()
    Text.draw(scratch, renderer)
    rgba = np.asarray(renderer.buffer_rgba())
    ink = rgba.view("<u4")[:, :, 0] > 0x00FFFFFF  # alpha > 0 (the high byte): 4x faster
    rows = np.flatnonzero(ink.any(axis=1))
    if rows.size == 0:
        return np.zeros((0, 0, 4), np.uint8), 0, 0
    cols = np.flatnonzero(ink[rows[0] : rows[-1] + 1].any(axis=0))
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    if r0 == 0 or c0 == 0 or r1 == height or c1 == width:
        return None  # larger than the scratch canvas: drawn as a plain Text
    return np.array(rgba[r0:r1, c0:c1]), int(c0 - cx), int((height - r1) - cy)


class StampText(Text):
    """A ``Text`` that draws on Agg from a cached bitmap of itself (see the module docs)."""

    def _stampable(self, renderer: Any) -> bool:
        return (
            isinstance(renderer, RendererAgg)
            and self.get_text() != ""
            and self.get_rotation() == 0
            and self.get_bbox_patch() is None
            and not self.get_path_effects()
            and not self.get_usetex()
        )

    def draw(self, renderer: Any) -> None:
        if renderer is not None:
            self._renderer = renderer
        if not self.get_visible():
            return
        if not self._stampable(renderer):
            super().draw(renderer)
            return
        stamp = _cached(_STAMPS, _key(self, renderer.dpi), lambda: _render(self, renderer.dpi))
        if stamp is None:
            super().draw(renderer)
            return
        x, y = self.get_transform().transform(self.get_unitless_position())
        self._paste(renderer, x, y, [stamp], [0.0])

    def _paste(self, renderer: Any, x: float, y: float, stamps: Sequence, widths: Sequence) -> None:
        """Composite the bitmaps ``stamps`` at whole pixels, the first at ``(x, y)``, each next
        one further right by the width of the one before."""
        gc = renderer.new_gc()
        self._set_gc_clip(gc)
        for stamp, width in zip(stamps, widths, strict=True):
            if stamp is not None and stamp[0].size:
                img, dx, dy = stamp
                renderer.draw_image(gc, round(x) + dx, round(y) + dy, img[::-1])
            x += width
        gc.restore()
        self.stale = False


def stamp_text(ax: Any, x: float, y: float, s: str, **kwargs: Any) -> StampText:
    """``ax.text(x, y, s, **kwargs)``, as a :class:`StampText`."""
    text = StampText(x, y, s, **kwargs)
    text.set_clip_path(ax.patch)
    ax.add_artist(text)
    return text


# ----------------------------------------------------------------------------- glyph bitmaps
_GLYPHS: dict[tuple, tuple[np.ndarray, int, int]] = {}


def cache_glyphs(renderer: Any) -> None:
    """Let ``renderer`` (Agg) keep every glyph bitmap it rasterises: text drawn again (a title,
    a legend, numbers that change on every slider move) then only composites the bitmaps.

    Bit for bit what Agg draws: a bitmap is kept per font, size, glyph and the position's
    fraction of a pixel (in FreeType's 1/64 units); the whole pixels only move it. A
    matplotlib without Agg's per-glyph path (``_draw_text_glyphs_and_boxes``) is left as is.
    """
    if getattr(renderer, "_rlnotes_glyphs", False):
        return
    draw = getattr(type(renderer), "_draw_text_glyphs_and_boxes", None)
    if not isinstance(renderer, RendererAgg) or draw is None:
        return
    from matplotlib.backends.backend_agg import get_hinting_flag
    from matplotlib.ft2font import RenderMode

    def cached(gc, x, y, angle, glyphs, boxes):
        if angle or boxes:
            return draw(renderer, gc, x, y, angle, glyphs, boxes)
        flags, anti = get_hinting_flag(), gc.get_antialiased()
        height = renderer.height
        for font, size, index, slant, extend, dx, dy in glyphs:
            tx, ty = round(0x40 * (x + dx)), round(0x40 * (height - y + dy))
            key = (font.fname, size, renderer.dpi, index, slant, extend, tx & 63, ty & 63, anti)
            if key not in _GLYPHS:
                if len(_GLYPHS) >= 8 * _MAX_STAMPS:
                    _GLYPHS.clear()
                font.set_size(size, renderer.dpi)
                matrix = 0x10000 * np.array([[extend, extend * slant], [0, 1]])
                font._set_transform(matrix.round().astype(int), [tx & 63, ty & 63])
                mode = RenderMode.NORMAL if anti else RenderMode.MONO
                bitmap = font._render_glyph(index, flags, mode)
                buffer = np.array(bitmap.buffer) * (1 if anti else 0xFF)
                _GLYPHS[key] = buffer.astype(np.uint8), bitmap.left, bitmap.top
            buffer, left, top = _GLYPHS[key]
            left, top = left + (tx >> 6), top + (ty >> 6)
            renderer._renderer.draw_text_image(
                buffer, left, int(height) - top + buffer.shape[0], 0, gc
            )

    renderer._draw_text_glyphs_and_boxes = cached
    renderer._rlnotes_glyphs = True


_PIECE = re.compile(r"\S+\s*|\s+")
_WIDTHS: dict[tuple, float] = {}


class StampLine(StampText):
    """A one-line title drawn word by word, each word (with the spaces after it) from its own
    cached bitmap: a headline whose numbers change on a slider move rasterises only the words
    that changed. The words sit on one baseline, advanced by their widths; the line is placed
    as matplotlib places it (alignment from the font's ``lp`` metrics). Several lines or
    mathtext draw as a :class:`StampText`."""

    def draw(self, renderer: Any) -> None:
        s = self.get_text()
        if not self.get_visible() or "\n" in s or "$" in s or not self._stampable(renderer):
            super().draw(renderer)
            return
        fp, dpi = self.get_fontproperties(), renderer.dpi
        pieces = _PIECE.findall(s)
        stamps = [self._stamp(p.rstrip(), dpi) for p in pieces]
        if any(stamp is None for p, stamp in zip(pieces, stamps) if p.strip()):
            super().draw(renderer)  # a word larger than the scratch canvas
            return
        self._renderer = renderer
        widths = [self._width(renderer, p, fp) for p in pieces]
        _, h, d = renderer.get_text_width_height_descent("lp", fp, ismath=False)
        x, y = self.get_transform().transform(self.get_unitless_position())
        ha, va = self.get_horizontalalignment(), self.get_verticalalignment()
        x -= {"left": 0.0, "center": sum(widths) / 2, "right": sum(widths)}[ha]
        y -= {"top": h - d, "center": h / 2 - d, "bottom": -d}.get(va, 0.0)
        self._paste(renderer, x, y, stamps, widths)

    def _width(self, renderer: Any, piece: str, fp: Any) -> float:
        key = (piece, *_key(self, renderer.dpi)[2:6], float(renderer.dpi))
        return _cached(
            _WIDTHS, key, lambda: renderer.get_text_width_height_descent(piece, fp, ismath=False)[0]
        )

    def _stamp(self, piece: str, dpi: float) -> tuple[np.ndarray, int, int] | None:
        if not piece:
            return None
        key = ("piece", piece, *_key(self, dpi)[1:6], float(dpi))
        return _cached(_STAMPS, key, lambda: _render(self, dpi, piece))


def stamp_line(text: Text) -> Text:
    """Draw an existing one-line ``Text`` (an Axes title, a suptitle) as a :class:`StampLine`
    from now on; returns it."""
    if type(text) in (Text, StampText):
        text.__class__ = StampLine
    return text
