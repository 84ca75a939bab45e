"""What every view shares: a new figure without pyplot, the ``ax=None`` rule, :class:`Drawn`,
PNG bytes written straight from the Agg buffer (the live figures' encoder), and the message
drawn where there is no answer (extreme settings of a live figure)."""

from __future__ import annotations

import struct
import textwrap
import zlib
from collections.abc import Iterable
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text

from ._style import LABEL_SIZE

__all__ = ["Drawn", "describe", "new_figure", "no_answer", "show", "to_png"]


def new_figure(
    figsize: tuple[float, float] = (7, 5),
    *,
    nrows: int = 1,
    ncols: int = 1,
    dpi: float = 96,
    layout: str | None = "constrained",
) -> tuple[Figure, Any]:
    """A new ``Figure`` with an Agg canvas (not pyplot) and its axes (one, or an array)."""
    fig = Figure(figsize=figsize, dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, squeeze=True)


def to_png(fig: Figure, *, compress_level: int = 1, draw: bool = True) -> bytes:
    """PNG bytes of ``fig`` (drawn now unless ``draw=False``): fast, for live figures.

    Written directly from the Agg buffer: RGB (RGBA only if some pixel is transparent), no
    PNG row filter, zlib at ``compress_level`` (1: about 4 ms for 672 x 480 pixels, half the
    time of Pillow's encoder at the same level and the same size, ~45 KiB for a grid world).
    """
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    if draw:
        canvas.draw()
    return _encode_png(np.asarray(canvas.buffer_rgba()), compress_level)


def _png_chunk(tag: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(tag + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", crc)


def _encode_png(rgba: np.ndarray, level: int) -> bytes:
    """An 8-bit RGB(A) PNG of an (h, w, 4) uint8 array; every row with filter type 0 (none)."""
    opaque = int(rgba[:, :, 3].min()) == 255
    h, w, c = rgba.shape[0], rgba.shape[1], 3 if opaque else 4
    raw = np.empty((h, w * c + 1), dtype=np.uint8)
    raw[:, 0] = 0
    rows = raw[:, 1:].reshape(h, w, c)  # a view of raw: no temporary
    for channel in range(c):  # channel by channel: 3-4x faster than one strided RGB copy
        rows[:, :, channel] = rgba[:, :, channel]
    header = struct.pack(">IIBBBBB", w, h, 8, 2 if opaque else 6, 0, 0, 0)
    chunks = (b"IHDR", header), (b"IDAT", zlib.compress(raw, level)), (b"IEND", b"")
    return b"\x89PNG\r\n\x1a\n" + b"".join(_png_chunk(tag, data) for tag, data in chunks)


def show(obj: Figure | Axes | Drawn, alt: str | None = None) -> Any:
    """An ``IPython.display.Image`` of a figure (or of the figure of an Axes or a view).

    Use it as the last line of a cell to show a figure made without pyplot. ``alt`` says what
    it shows (stored as the output's ``metadata["image/png"]["alt"]``, the static site's alt
    text); by default :func:`describe` of the figure.
    """
    from IPython.display import Image as IPyImage

    fig = obj.figure if not isinstance(obj, Figure) else obj
    return IPyImage(data=to_png(fig), format="png", alt=describe(fig) if alt is None else alt)


def describe(fig: Figure) -> str:
    """A one-line description of ``fig`` from its texts: the suptitle, then per Axes its title
    and axis labels, e.g. ``"Figure: Fig. 2.2; average reward (x: steps, y: reward)"``."""
    parts = [fig.get_suptitle()] if fig.get_suptitle() else []
    for ax in fig.axes:
        title = " ".join(t for t in (ax.get_title(loc) for loc in ("left", "center", "right")) if t)
        labels = [f"{n}: {t}" for n, t in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())) if t]
        text = " ".join([title, f"({', '.join(labels)})" if labels else ""]).strip()
        if text:
            parts.append(text)
    return "Figure: " + "; ".join(parts) if parts else "Figure"


def _axes(ax: Axes | None, figsize: tuple[float, float] = (7, 5)) -> tuple[Axes, bool]:
    if ax is None:
        _, ax = new_figure(figsize)
        return ax, True
    if not isinstance(ax, Axes):
        raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    return ax, False


class Drawn:
    """What a plotting function drew: ``ax``, its artists, and ``update`` for live figures."""

    def __init__(self, ax: Axes, owns_figure: bool = False) -> None:
        self.ax = ax
        self._owns_figure = owns_figure

    @property
    def figure(self) -> Figure:
        return self.ax.get_figure(root=True)

    @property
    def artists(self) -> list[Artist]:
        """The artists an ``update`` may change (drawn on top of the static rest)."""
        return []

    def set_visible(self, visible: bool) -> list[Artist]:
        """Show or hide every artist of this view (e.g. to make room for :func:`no_answer`)."""
        for artist in self.artists:
            artist.set_visible(visible)
        return self.artists

    def _repr_png_(self) -> bytes | None:
        return to_png(self.figure) if self._owns_figure else None

    def __repr__(self) -> str:
        return f"<{type(self).__name__}>"


def no_answer(ax: Axes | None, message: str, *, hide: Iterable[Drawn] = ()) -> Text:
    """Write an explanation in the middle of the plot where there is no answer to draw.

    For extreme settings, e.g. ``no_answer(ax, "γ = 1 and a policy that never ends: the values
    do not converge")``. The views in ``hide`` are hidden; on an empty Axes the frame is turned
    off. Returns the Text (``set_visible(False)`` removes the message again).
    """
    ax, _ = _axes(ax)
    for view in hide:
        view.set_visible(False)
    if not (ax.lines or ax.collections or ax.patches or ax.images or ax.texts or ax.tables):
        ax.set_axis_off()  # an empty Axes: no frame
    fig = ax.get_figure(root=True)
    width_in = ax.get_position().width * fig.get_figwidth()
    chars = max(12, int(width_in * 72 / (0.6 * LABEL_SIZE)) - 4)  # ~0.6 em per character
    text = "\n".join(textwrap.fill(part, chars) for part in message.split("\n"))
    box = {"boxstyle": "round,pad=0.6", "facecolor": "#fff8e1", "edgecolor": "#999999"}
    return ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
                   fontsize=LABEL_SIZE, zorder=10, bbox=box)  # fmt: skip
