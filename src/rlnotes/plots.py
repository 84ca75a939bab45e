"""Lecture figures: grid worlds, named states, learning curves, bandits, tables.

One style for every notebook: large fonts (14-16 pt), a diverging colour map centred at 0 for
values (``RdBu``: blue = good), the Okabe-Ito palette for lines. The views never compute
learning: they draw results given to them.

Conventions
-----------
* Every function draws onto a given ``ax``; ``ax=None`` makes a new
  :class:`matplotlib.figure.Figure` (never pyplot, so no stray figure is stored in a notebook).
* Grid states are ``(x, y)``: column ``x`` from 1 at the left, row ``y`` from 1 at the bottom;
  any other key (the absorbing end state ``"x"``, names) is not drawn on a grid.
* **Costs**: the caller passes numbers already in the convention to display, e.g.
  ``mdp.table(mdp.to_display(res.V))``, and says ``cost=mdp.convention == "cost"``. ``cost=True``
  only changes the look: the colour bar reads ``cost (min)`` instead of ``value (max)`` and the
  colours flip so that the better end (low cost, high value) is blue in both.
* Every function returns a small view object (:class:`Drawn`) holding the ``ax`` and its artists;
  ``view.update(new_data)`` changes those artists in place and returns them. This is the fast
  path of :func:`rlnotes.widgets.live`. A view whose figure it made itself shows as a PNG when it
  is the last expression of a notebook cell.
"""

from __future__ import annotations

import functools
import math
import struct
import textwrap
import weakref
import zlib
from collections.abc import Hashable, Iterable, Mapping, Sequence
from numbers import Real
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.colors import Colormap, ListedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrow
from matplotlib.text import Text

from ._validate import check_int

__all__ = [
    "ACTION_DIRECTIONS",
    "CROSS_POSITIONS",
    "OKABE_ITO",
    "CellTable",
    "CurvesView",
    "Drawn",
    "PolicyView",
    "TableView",
    "TriangleTable",
    "bandit_distributions",
    "grid_counts",
    "grid_policy",
    "grid_q_values",
    "grid_values",
    "learning_curves",
    "named_values",
    "new_figure",
    "no_answer",
    "q_dict",
    "row_positions",
    "show",
    "table",
    "to_png",
]

# ----------------------------------------------------------------------------- style
FONT_SIZE = 14  # ticks, legends
LABEL_SIZE = 15  # axis labels, numbers in cells
TITLE_SIZE = 16
SMALL_SIZE = 12  # four numbers per cell (Q-values), corner names

#: Okabe & Ito (2008) colour-blind-safe palette.
OKABE_ITO = {
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "bluish green": "#009E73",
    "orange": "#E69F00",
    "reddish purple": "#CC79A7",
    "sky blue": "#56B4E9",
    "yellow": "#F0E442",
    "black": "#000000",
}
LINE_COLORS = [OKABE_ITO[k] for k in ("blue", "vermillion", "bluish green", "orange")] + [
    OKABE_ITO[k] for k in ("reddish purple", "sky blue", "black", "yellow")
]
LINE_STYLES = ["-", "--", "-.", ":"]
VALUE_CMAP = "RdBu"  # red = low value, blue = high value
COST_CMAP = "RdBu_r"  # red = high cost, blue = low cost
COUNT_CMAP = "Blues"
WALL_COLOR = "#404040"
MISSING_COLOR = "#d9d9d9"
EDGE_COLOR = "#333333"

#: Unit step of each grid action: north = up = +y, east = right = +x.
ACTION_DIRECTIONS = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
GRID_ACTIONS = (*ACTION_DIRECTIONS, "exit")

#: Layout of the decks' cross-shaped example: A above C; B, C, D in a row; E below C.
CROSS_POSITIONS = {"A": (2, 3), "B": (1, 2), "C": (2, 2), "D": (3, 2), "E": (2, 1)}

State = Hashable
Cell = tuple[int, int]


def row_positions(names: Iterable[Hashable]) -> dict[Hashable, Cell]:
    """Positions for a chain (random walk): the names left to right in one row."""
    return {name: (i + 1, 1) for i, name in enumerate(names)}


def is_cell(state: object) -> bool:
    """True for a grid state ``(x, y)`` with integer coordinates."""
    return (
        isinstance(state, tuple)
        and len(state) == 2
        and all(isinstance(c, (int, np.integer)) and not isinstance(c, bool) for c in state)
    )


# ----------------------------------------------------------------------------- figures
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
    axes = fig.subplots(nrows, ncols, squeeze=True)
    return fig, axes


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
    opaque = bool(np.all(rgba[:, :, 3] == 255))
    pixels = rgba[:, :, :3] if opaque else rgba
    h, w, c = pixels.shape
    raw = np.empty((h, w * c + 1), dtype=np.uint8)
    raw[:, 0] = 0
    raw[:, 1:] = pixels.reshape(h, w * c)
    header = struct.pack(">IIBBBBB", w, h, 8, 2 if opaque else 6, 0, 0, 0)
    return b"".join(
        (
            b"\x89PNG\r\n\x1a\n",
            _png_chunk(b"IHDR", header),
            _png_chunk(b"IDAT", zlib.compress(raw.tobytes(), level)),
            _png_chunk(b"IEND", b""),
        )
    )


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


def _style_axes(ax: Axes) -> None:
    ax.tick_params(labelsize=FONT_SIZE)
    ax.xaxis.label.set_size(LABEL_SIZE)
    ax.yaxis.label.set_size(LABEL_SIZE)
    ax.title.set_size(TITLE_SIZE)


def _set_title(ax: Axes, title: str | None) -> None:
    if title is not None:
        ax.set_title(title, fontsize=TITLE_SIZE)


def _text_color(rgba: Sequence[float]) -> str:
    """Black on light cells, white on dark ones (relative luminance)."""
    r, g, b = rgba[:3]
    return "white" if 0.299 * r + 0.587 * g + 0.114 * b < 0.5 else "black"


def _format(fmt: str, value: float) -> str:
    return fmt.format(value + 0.0)  # -0.0 -> 0.0, so "+0.00" not "-0.00"


# ----------------------------------------------------------------------------- colour scales
def _value_limits(data: np.ndarray, vmin: float | None, vmax: float | None) -> tuple[float, float]:
    """Colour limits: given ones, else the data range widened to include 0; (-1, 1) if empty."""
    finite = data[np.isfinite(data)]
    lo = min(0.0, float(finite.min())) if finite.size else 0.0
    hi = max(0.0, float(finite.max())) if finite.size else 0.0
    lo = lo if vmin is None else float(vmin)
    hi = hi if vmax is None else float(vmax)
    if lo == hi:
        lo, hi = lo - 1.0, hi + 1.0
    return lo, hi


def _set_limits(
    mappable: Any,
    data: np.ndarray,
    fixed: tuple[float | None, float | None],
    colorbar: Any,
    diverging: str | None,
) -> list[Artist]:
    """Set the colour limits for ``data``; return the colour bar's Axes if it has to redraw.

    A diverging map is cut to the part that ``[vmin, vmax]`` covers of ``[-h, h]``,
    ``h = max(|vmin|, |vmax|)``: 0 stays white and the colour bar spans only ``[vmin, vmax]``
    (costs in ``[0, 30]`` show the white-to-red half, values in ``[-1, 1]`` the whole map).
    """
    lo, hi = _value_limits(data, *fixed)
    norm = mappable.norm
    if (norm.vmin, norm.vmax) == (lo, hi):
        return []
    with norm.callbacks.blocked():
        norm.vmin, norm.vmax = lo, hi
    if diverging is not None:
        mappable.set_cmap(_centered_cmap(diverging, lo, hi))  # one 'changed': colour bar follows
    else:
        mappable.changed()
    return [colorbar.ax] if colorbar is not None else []


@functools.lru_cache(maxsize=256)
def _centered_cmap(name: str, lo: float, hi: float) -> Colormap:
    h = max(abs(lo), abs(hi))
    part = mpl.colormaps[name](np.linspace(0.5 + 0.5 * lo / h, 0.5 + 0.5 * hi / h, 256))
    return ListedColormap(part, name=f"{name}[{lo:g}, {hi:g}]").with_extremes(bad=MISSING_COLOR)


def _cmap(name: str | Colormap) -> Colormap:
    base = mpl.colormaps[name] if isinstance(name, str) else name
    return base.with_extremes(bad=MISSING_COLOR)


# ----------------------------------------------------------------------------- grid axes
_GRIDS: weakref.WeakKeyDictionary[Axes, Drawn] = weakref.WeakKeyDictionary()


def _bounds(cells: Iterable[Cell]) -> tuple[int, int, int, int]:
    xs, ys = zip(*cells, strict=True)
    return min(1, *xs), max(xs), min(1, *ys), max(ys)


def _setup_grid_axes(ax: Axes, bounds: tuple[int, int, int, int], ticks: bool) -> None:
    x0, x1, y0, y1 = bounds
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    if ticks:
        ax.set_xticks(range(x0, x1 + 1))
        ax.set_yticks(range(y0, y1 + 1))
        ax.tick_params(length=0, labelsize=FONT_SIZE)
    else:
        ax.set_xticks([])
        ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)


def _layout_bounds(
    cells: Iterable[Cell], walls: Iterable[Cell], layout_shape: tuple[int, int] | None
) -> tuple[int, int, int, int]:
    if layout_shape is not None:
        w, h = layout_shape
        return 1, int(w), 1, int(h)
    every = [*cells, *walls]
    if not every:
        raise ValueError(
            "nothing to draw: no grid cells (x, y) in the data and no walls; pass a dict "
            "{(x, y): value} such as res.table() or mdp.table(V), not an array"
        )
    return _bounds(every)


def _square(x: float, y: float, half: float = 0.5) -> np.ndarray:
    return np.array(
        [[x - half, y - half], [x + half, y - half], [x + half, y + half], [x - half, y + half]]
    )


def _draw_walls(ax: Axes, walls: Iterable[Cell]) -> PolyCollection | None:
    walls = [tuple(w) for w in walls]
    if not walls:
        return None
    coll = PolyCollection(
        [_square(x, y) for x, y in walls],
        facecolors=WALL_COLOR,
        edgecolors=EDGE_COLOR,
        linewidths=1.5,
        zorder=1,
    )
    ax.add_collection(coll, autolim=False)
    return coll


def _add_colorbar(ax: Axes, mappable: Any, label: str) -> Any:
    cbar = ax.get_figure(root=True).colorbar(mappable, ax=ax, shrink=0.85, pad=0.03)
    cbar.set_label(label, fontsize=LABEL_SIZE)
    cbar.ax.tick_params(labelsize=FONT_SIZE - 1)
    return cbar


class CellTable(Drawn):
    """Coloured square cells with a number written in each (values, costs, counts)."""

    def __init__(
        self,
        ax: Axes,
        values: Mapping[State, float],
        positions: Mapping[State, Cell],
        *,
        walls: Iterable[Cell] = (),
        bounds: tuple[int, int, int, int],
        fmt: str,
        cmap: str,
        diverging: bool,
        fixed_limits: tuple[float | None, float | None],
        colorbar_label: str | None,
        labels: Mapping[State, str] | None = None,
        missing: str = "–",
        ticks: bool = True,
        title: str | None = None,
        owns_figure: bool = False,
    ) -> None:
        super().__init__(ax, owns_figure)
        self.positions = dict(positions)
        self.keys = list(self.positions)
        self.fmt, self.missing = fmt, missing
        self._fixed = fixed_limits
        self._diverging = cmap if diverging else None
        self.colorbar = None
        _setup_grid_axes(ax, bounds, ticks)
        self.walls = _draw_walls(ax, walls)
        self.cells = PolyCollection(
            [_square(*self.positions[k]) for k in self.keys],
            cmap=_cmap(cmap),
            norm=Normalize(),
            edgecolors=EDGE_COLOR,
            linewidths=1.5,
            zorder=1,
        )
        ax.add_collection(self.cells, autolim=False)
        self.texts: dict[State, Text] = {
            k: ax.text(*self.positions[k], "", ha="center", va="center", fontsize=LABEL_SIZE)
            for k in self.keys
        }
        self.labels: dict[State, Text] = {}
        for k, name in (labels or {}).items():
            if k in self.positions:
                x, y = self.positions[k]
                self.labels[k] = ax.text(
                    x - 0.44, y + 0.44, name, ha="left", va="top", fontsize=SMALL_SIZE
                )
        self.update(values)
        self.colorbar = (
            _add_colorbar(ax, self.cells, colorbar_label) if colorbar_label is not None else None
        )
        _set_title(ax, title)
        _GRIDS[ax] = self

    def _array(self, values: Mapping[State, float]) -> np.ma.MaskedArray:
        data = np.array([_as_float(values.get(k, math.nan)) for k in self.keys], dtype=float)
        return np.ma.masked_invalid(data)

    @property
    def artists(self) -> list[Artist]:
        return [self.cells, *self.texts.values(), *self.labels.values()]

    def update(self, values: Mapping[State, float], title: str | None = None) -> list[Artist]:
        """Write new numbers and colours in place; return the changed artists.

        With auto colour limits the colour bar changes too: its Axes is then returned as well.
        """
        arr = self._array(values)
        changed = self.artists  # the corner names too: they sit on the (redrawn) cells
        changed += _set_limits(
            self.cells, arr.filled(np.nan), self._fixed, self.colorbar, self._diverging
        )
        self.cells.set_array(arr)
        colors = self.cells.to_rgba(arr)
        for i, k in enumerate(self.keys):
            text = self.texts[k]
            if arr.mask is not np.ma.nomask and arr.mask[i]:
                text.set_text(self.missing)
                text.set_color("black")
            else:
                text.set_text(_format(self.fmt, float(arr[i])))
                text.set_color(_text_color(colors[i]))
        for k, label in self.labels.items():
            label.set_color(self.texts[k].get_color())
        if title is not None:
            self.ax.set_title(title, fontsize=TITLE_SIZE)
            changed.append(self.ax.title)
        return changed


def _as_float(value: object) -> float:
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"values must be numbers, got {type(value).__name__} {value!r}")
    return float(value)


def grid_values(
    ax: Axes | None,
    values: Mapping[State, float],
    walls: Iterable[Cell] = (),
    *,
    layout_shape: tuple[int, int] | None = None,
    cells: Iterable[Cell] | None = None,
    cost: bool = False,
    fmt: str = "{:+.2f}",
    title: str | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
    colorbar: bool = True,
    missing: str = "–",
) -> CellTable:
    """State values ``V(s)`` of a grid world as a coloured table with the numbers written in.

    ``values``: ``{(x, y): V}`` in the convention to display (non-grid keys such as ``"x"`` are
    skipped; ``NaN``/``None``/absent cells listed in ``cells`` show ``missing``). Walls are dark
    grey. The colour map is centred at 0; pass ``vmin``/``vmax`` to keep it fixed across slider
    moves. ``cost=True`` labels the colour bar ``cost (min)`` (else ``value (max)``).

    >>> view = grid_values(None, {(1, 1): 0.5, (2, 1): -1.0})
    >>> [t.get_text() for t in view.ax.texts]
    ['+0.50', '-1.00']
    """
    ax, owns = _axes(ax)
    grid = [s for s in values if is_cell(s)]
    if cells is not None:
        grid = list(dict.fromkeys([*grid, *(tuple(c) for c in cells)]))
    walls = [tuple(w) for w in walls]
    bounds = _layout_bounds(grid, walls, layout_shape)
    return CellTable(
        ax,
        values,
        {s: s for s in grid},
        walls=walls,
        bounds=bounds,
        fmt=fmt,
        cmap=COST_CMAP if cost else VALUE_CMAP,
        diverging=True,
        fixed_limits=(vmin, vmax),
        colorbar_label=("cost (min)" if cost else "value (max)") if colorbar else None,
        missing=missing,
        title=title,
        owns_figure=owns,
    )


def grid_counts(
    ax: Axes | None,
    counts: Mapping[Any, float],
    walls: Iterable[Cell] = (),
    *,
    layout_shape: tuple[int, int] | None = None,
    cells: Iterable[Cell] | None = None,
    fmt: str = "{:.0f}",
    title: str | None = None,
    vmax: float | None = None,
    colorbar: bool = True,
) -> CellTable | TriangleTable:
    """Visit counts: ``{(x, y): n}`` as cells, or ``{((x, y), action): n}`` as triangles.

    A sequential colour map from 0 (white) to the largest count (dark blue).
    """
    ax, owns = _axes(ax)
    label = "visits" if colorbar else None
    if counts and all(_is_state_action(k) for k in counts):
        return _triangles(
            ax,
            _q_table(counts),
            walls,
            layout_shape,
            fmt,
            COUNT_CMAP,
            "sequential",
            (0.0, vmax),
            label,
            title,
            owns,
            best=None,
        )
    grid = [s for s in counts if is_cell(s)]
    if cells is not None:
        grid = list(dict.fromkeys([*grid, *(tuple(c) for c in cells)]))
    walls = [tuple(w) for w in walls]
    return CellTable(
        ax,
        counts,
        {s: s for s in grid},
        walls=walls,
        bounds=_layout_bounds(grid, walls, layout_shape),
        fmt=fmt,
        cmap=COUNT_CMAP,
        diverging=False,
        fixed_limits=(0.0, vmax),
        colorbar_label=label,
        title=title,
        owns_figure=owns,
    )


def named_values(
    ax: Axes | None,
    values: Mapping[Hashable, float],
    positions: Mapping[Hashable, Cell] | None = None,
    *,
    cost: bool = False,
    fmt: str = "{:+.2f}",
    title: str | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
    colorbar: bool = False,
    names: bool = True,
    missing: str = "–",
) -> CellTable:
    """Values of named states, each drawn as a cell at ``positions[name] = (col, row)``.

    ``positions=None`` puts the names in one row in the order given (the random-walk chain);
    :data:`CROSS_POSITIONS` is the decks' A-E cross (A above C; B, C, D in a row; E below C).
    States without a position (the end state ``"x"``) are not drawn. ``names=True`` writes each
    name in the top-left corner of its cell, as on the slides (``-10 A``).
    """
    ax, owns = _axes(ax)
    if positions is None:
        positions = row_positions([k for k in values if k != "x"])
    positions = {k: tuple(p) for k, p in positions.items()}
    return CellTable(
        ax,
        values,
        positions,
        bounds=_bounds(positions.values()),
        fmt=fmt,
        cmap=COST_CMAP if cost else VALUE_CMAP,
        diverging=True,
        fixed_limits=(vmin, vmax),
        colorbar_label=("cost (min)" if cost else "value (max)") if colorbar else None,
        labels={k: str(k) for k in positions} if names else None,
        missing=missing,
        ticks=False,
        title=title,
        owns_figure=owns,
    )


# ----------------------------------------------------------------------------- policies
class PolicyView(Drawn):
    """Arrows for every tied action of a policy; a circle for ``exit``."""

    def __init__(
        self,
        ax: Axes,
        placement: str,
        color: str,
        owns_figure: bool = False,
    ) -> None:
        super().__init__(ax, owns_figure)
        if placement not in ("center", "edge"):
            raise ValueError(f"placement must be 'center' or 'edge', got {placement!r}")
        self.placement, self.color = placement, color
        self.marks: dict[tuple[Cell, str], FancyArrow | Circle] = {}

    def _mark(self, cell: Cell, action: str) -> FancyArrow | Circle:
        key = (cell, action)
        if key not in self.marks:
            x, y = cell
            style = {"facecolor": self.color, "edgecolor": "white", "linewidth": 0.8, "zorder": 4}
            if action == "exit":
                if self.placement == "center":
                    mark = Circle((x, y), 0.12, **style)
                else:
                    mark = Circle((x, y), 0.33, fill=False, edgecolor=self.color, lw=2.5, zorder=4)
            else:
                dx, dy = ACTION_DIRECTIONS[action]
                start, length = (0.0, 0.38) if self.placement == "center" else (0.28, 0.18)
                mark = FancyArrow(
                    x + start * dx,
                    y + start * dy,
                    length * dx,
                    length * dy,
                    width=0.05 if self.placement == "center" else 0.04,
                    head_width=0.17 if self.placement == "center" else 0.13,
                    head_length=0.13 if self.placement == "center" else 0.08,
                    length_includes_head=True,
                    **style,
                )
            mark.set_visible(False)
            self.ax.add_patch(mark)
            self.marks[key] = mark
        return self.marks[key]

    @property
    def artists(self) -> list[Artist]:
        return list(self.marks.values())

    def update(self, policy: Mapping[State, Any], title: str | None = None) -> list[Artist]:
        """Show the arrows of the new policy (ties: all tied actions), hide the others."""
        shown = set()
        for state, acts in policy.items():
            if not is_cell(state):
                continue
            cell = (int(state[0]), int(state[1]))
            for action in (acts,) if isinstance(acts, str) else tuple(acts):
                if action not in GRID_ACTIONS:
                    raise ValueError(
                        f"grid_policy draws the actions {list(GRID_ACTIONS)}, got {action!r}"
                    )
                shown.add((cell, action))
                if action == "exit":
                    continue
                for other in ACTION_DIRECTIONS:  # pre-create a cell's arrows: no new artists later
                    self._mark(cell, other)
        for key in shown:
            self._mark(*key)
        for key, mark in self.marks.items():
            mark.set_visible(key in shown)
        changed = self.artists
        if title is not None:
            self.ax.set_title(title, fontsize=TITLE_SIZE)
            changed.append(self.ax.title)
        return changed


def grid_policy(
    ax: Axes | None,
    policy: Mapping[State, Any],
    walls: Iterable[Cell] = (),
    *,
    layout_shape: tuple[int, int] | None = None,
    placement: str | None = None,
    color: str = "black",
    title: str | None = None,
) -> PolicyView:
    """A policy on a grid: ``{(x, y): action or tuple of tied actions}``.

    Arrows point the way of their action (north = up = +y, east = right = +x); ``exit`` is a
    dot. On an ``ax`` that already shows :func:`grid_values` / :func:`grid_q_values`, the arrows
    sit at the cell edges (``placement="edge"``, exit = a ring) so the numbers stay readable;
    alone they start at the cell centre (``placement="center"``) over light cell outlines.
    """
    ax, owns = _axes(ax)
    background = _GRIDS.get(ax)
    on_table = background is not None and any(a in ax.collections for a in background.artists)
    placement = placement or ("edge" if on_table else "center")
    if not on_table:
        grid = [s for s in policy if is_cell(s)]
        walls = [tuple(w) for w in walls]
        _setup_grid_axes(ax, _layout_bounds(grid, walls, layout_shape), ticks=True)
        _draw_walls(ax, walls)
        outline = PolyCollection(
            [_square(*s) for s in grid], facecolors="white", edgecolors="#999999", lw=1, zorder=1
        )
        ax.add_collection(outline, autolim=False)
    view = PolicyView(ax, placement, color, owns)
    view.update(policy)
    _set_title(ax, title)
    return view


# ----------------------------------------------------------------------------- Q-values
def _is_state_action(key: object) -> bool:
    return isinstance(key, tuple) and len(key) == 2 and isinstance(key[1], str)


def _q_table(Q: Mapping[Any, Any]) -> dict[Cell, dict[str, float]]:
    """``{(s, a): q}`` or ``{s: {a: q}}`` -> ``{cell: {action: q}}`` (grid cells only)."""
    table: dict[Cell, dict[str, float]] = {}
    for key, val in Q.items():
        if isinstance(val, Mapping):
            if is_cell(key):
                table.setdefault(key, {}).update(val)
        elif _is_state_action(key):
            if is_cell(key[0]):
                table.setdefault(key[0], {})[key[1]] = val
        else:
            raise ValueError(
                "Q must map (state, action) -> q or state -> {action: q}, "
                f"got key {key!r} -> {val!r}"
            )
    for acts in table.values():
        for action in acts:
            if action not in GRID_ACTIONS:
                raise ValueError(
                    f"grid Q-values know the actions {list(GRID_ACTIONS)}, got {action!r}"
                )
    return table


def q_dict(mdp: Any, Q: Any, *, display: bool = True) -> dict[tuple[State, Any], float]:
    """``{(state, action): q}`` of an ``(S, A)`` array such as ``res.Q``, legal actions only.

    ``display=True`` turns a cost world's values into costs (``mdp.to_display``), so the result
    goes straight into ``grid_q_values(ax, q_dict(mdp, res.Q), cost=mdp.is_cost)``.
    """
    arr = np.asarray(Q, dtype=float)
    if arr.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(
            f"Q must have shape (S, A) = {(mdp.n_states, mdp.n_actions)}, got {arr.shape}"
        )
    shown = mdp.to_display(arr) if display else arr
    return {
        (s, a): float(shown[i, j])
        for i, s in enumerate(mdp.states)
        for j, a in enumerate(mdp.actions)
        if mdp.available[i, j] and np.isfinite(arr[i, j])
    }


def _triangle(cell: Cell, action: str) -> np.ndarray:
    x, y = cell
    c = (x, y)
    corners = {
        "north": [(x - 0.5, y + 0.5), (x + 0.5, y + 0.5), c],
        "south": [(x - 0.5, y - 0.5), (x + 0.5, y - 0.5), c],
        "east": [(x + 0.5, y - 0.5), (x + 0.5, y + 0.5), c],
        "west": [(x - 0.5, y - 0.5), (x - 0.5, y + 0.5), c],
    }
    return np.array(corners[action], dtype=float)


_Q_TEXT_OFFSET = {"north": (0, 0.3), "south": (0, -0.3), "east": (0.28, 0), "west": (-0.28, 0)}


class TriangleTable(Drawn):
    """Each grid cell cut into four triangles (north on top ...), coloured and labelled."""

    def __init__(
        self,
        ax: Axes,
        table: Mapping[Cell, Mapping[str, float]],
        *,
        fmt: str,
        cmap: str,
        diverging: bool,
        fixed_limits: tuple[float | None, float | None],
        best: str | None,
        owns_figure: bool = False,
    ) -> None:
        super().__init__(ax, owns_figure)
        self.fmt, self.best, self._fixed = fmt, best, fixed_limits
        self._diverging = cmap if diverging else None
        self.colorbar = None
        self.keys: list[tuple[Cell, str]] = []
        polys = []
        for cell, acts in table.items():
            if set(acts) == {"exit"}:
                self.keys.append((cell, "exit"))
                polys.append(_square(*cell))
            else:
                for action in ACTION_DIRECTIONS:
                    self.keys.append((cell, action))
                    polys.append(_triangle(cell, action))
        self.cells = PolyCollection(
            polys,
            cmap=_cmap(cmap),
            norm=Normalize(),
            edgecolors=EDGE_COLOR,
            linewidths=1.0,
            zorder=1,
        )
        ax.add_collection(self.cells, autolim=False)
        self.texts: dict[tuple[Cell, str], Text] = {}
        for cell, action in self.keys:
            dx, dy = _Q_TEXT_OFFSET.get(action, (0, 0))
            size = LABEL_SIZE if action == "exit" else SMALL_SIZE
            self.texts[(cell, action)] = ax.text(
                cell[0] + dx, cell[1] + dy, "", ha="center", va="center", fontsize=size
            )
        self.update(table)

    @property
    def artists(self) -> list[Artist]:
        return [self.cells, *self.texts.values()]

    def update(self, Q: Mapping[Any, Any], title: str | None = None) -> list[Artist]:
        """New Q-values (either input form) in place; return the changed artists."""
        table = _q_table(Q)
        data = np.array(
            [_as_float(table.get(c, {}).get(a, math.nan)) for c, a in self.keys], dtype=float
        )
        data[np.isinf(data)] = np.nan  # unavailable actions (-inf) show as missing
        arr = np.ma.masked_invalid(data)
        changed: list[Artist] = [self.cells, *self.texts.values()]
        changed += _set_limits(self.cells, data, self._fixed, self.colorbar, self._diverging)
        self.cells.set_array(arr)
        colors = self.cells.to_rgba(arr)
        best = self._best_actions(table)
        for i, key in enumerate(self.keys):
            text = self.texts[key]
            if arr.mask is not np.ma.nomask and arr.mask[i]:
                text.set_text("")
                continue
            text.set_text(_format(self.fmt, float(arr[i])))
            text.set_color(_text_color(colors[i]))
            text.set_fontweight("bold" if key in best else "normal")
        if title is not None:
            self.ax.set_title(title, fontsize=TITLE_SIZE)
            changed.append(self.ax.title)
        return changed

    def _best_actions(self, table: Mapping[Cell, Mapping[str, float]]) -> set[tuple[Cell, str]]:
        if self.best is None:
            return set()
        pick = max if self.best == "max" else min
        best = set()
        for cell, acts in table.items():
            finite = {a: float(q) for a, q in acts.items() if np.isfinite(float(q))}
            if len(finite) > 1:
                target = pick(finite.values())
                best |= {(cell, a) for a, q in finite.items() if abs(q - target) <= 1e-12}
        return best


def _triangles(
    ax: Axes,
    table: Mapping[Cell, Mapping[str, float]],
    walls: Iterable[Cell],
    layout_shape: tuple[int, int] | None,
    fmt: str,
    cmap: str,
    kind: str,
    fixed: tuple[float | None, float | None],
    label: str | None,
    title: str | None,
    owns: bool,
    best: str | None,
) -> TriangleTable:
    walls = [tuple(w) for w in walls]
    _setup_grid_axes(ax, _layout_bounds(list(table), walls, layout_shape), ticks=True)
    _draw_walls(ax, walls)
    view = TriangleTable(
        ax,
        table,
        fmt=fmt,
        cmap=cmap,
        diverging=kind == "diverging",
        fixed_limits=fixed,
        best=best,
        owns_figure=owns,
    )
    if label is not None:
        view.colorbar = _add_colorbar(ax, view.cells, label)
    _set_title(ax, title)
    _GRIDS[ax] = view
    return view


def grid_q_values(
    ax: Axes | None,
    Q: Mapping[Any, Any],
    walls: Iterable[Cell] = (),
    *,
    layout_shape: tuple[int, int] | None = None,
    cost: bool = False,
    fmt: str = "{:+.2f}",
    title: str | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
    colorbar: bool = True,
    highlight_best: bool = True,
) -> TriangleTable:
    """Q-values ``Q(s, a)`` of a grid world: four triangles per cell, each coloured and labelled.

    ``Q``: ``{((x, y), action): q}`` or ``{(x, y): {action: q}}``. The north triangle is on top,
    east on the right...; a cell whose only action is ``exit`` is one square. ``-inf`` (an
    unavailable action) is left blank. ``highlight_best`` writes the best action's number in bold
    (max, or min with ``cost=True``).
    """
    ax, owns = _axes(ax)
    label = ("cost (min)" if cost else "value (max)") if colorbar else None
    best = ("min" if cost else "max") if highlight_best else None
    cmap = COST_CMAP if cost else VALUE_CMAP
    return _triangles(
        ax,
        _q_table(Q),
        walls,
        layout_shape,
        fmt,
        cmap,
        "diverging",
        (vmin, vmax),
        label,
        title,
        owns,
        best,
    )


# ----------------------------------------------------------------------------- curves
class CurvesView(Drawn):
    """Mean lines with bands over runs; ``update`` replaces the data in place."""

    def __init__(
        self,
        ax: Axes,
        band: str,
        quantiles: tuple[float, float],
        smooth: int,
        ylim: tuple[float, float] | None,
        x: Any,
        owns_figure: bool = False,
    ) -> None:
        super().__init__(ax, owns_figure)
        self.band, self.quantiles, self.smooth, self.ylim, self.x = band, quantiles, smooth, ylim, x
        self.lines: dict[str, Any] = {}
        self.bands: dict[str, Any] = {}

    @property
    def artists(self) -> list[Artist]:
        return [*self.lines.values(), *self.bands.values()]

    def _stats(
        self, data: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
        arr = np.asarray(data, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] == 0:
            raise ValueError(f"a curve must be an array (runs, T) or (T,), got shape {arr.shape}")
        if self.smooth > 1:
            kernel = np.ones(self.smooth) / self.smooth
            arr = np.array([np.convolve(row, kernel, mode="valid") for row in arr])
        runs, T = arr.shape
        x = np.arange(1, T + 1) + (self.smooth - 1) if self.x is None else np.asarray(self.x)[-T:]
        mean = arr.mean(axis=0)
        if runs == 1:
            return x, mean, None, None
        if self.band == "std":
            half = arr.std(axis=0, ddof=1)
            return x, mean, mean - half, mean + half
        if self.band == "sem":
            half = arr.std(axis=0, ddof=1) / math.sqrt(runs)
            return x, mean, mean - half, mean + half
        lo, hi = np.quantile(arr, self.quantiles, axis=0)
        return x, mean, lo, hi

    def update(self, curves: Mapping[str, Any], title: str | None = None) -> list[Artist]:
        """New curve data for the same labels; returns the artists (and the Axes if it rescaled)."""
        changed: list[Artist] = []
        lows, highs = [], []
        for i, (label, data) in enumerate(curves.items()):
            x, mean, lo, hi = self._stats(data)
            if label not in self.lines:
                color = LINE_COLORS[i % len(LINE_COLORS)]
                (self.lines[label],) = self.ax.plot(
                    x, mean, color=color, ls=LINE_STYLES[i % len(LINE_STYLES)], lw=2.2, label=label
                )
            else:
                self.lines[label].set_data(x, mean)
            if lo is not None:
                if label not in self.bands:
                    self.bands[label] = self.ax.fill_between(
                        x, lo, hi, color=self.lines[label].get_color(), alpha=0.2, lw=0
                    )
                else:
                    self.bands[label].set_data(x, lo, hi)
                lows.append(np.nanmin(lo))
                highs.append(np.nanmax(hi))
            lows.append(np.nanmin(mean))
            highs.append(np.nanmax(mean))
            changed.append(self.lines[label])
            if label in self.bands:
                changed.append(self.bands[label])
        if self.ylim is None and lows:
            lo, hi = float(min(lows)), float(max(highs))
            pad = 0.05 * (hi - lo) or 0.5
            new = (lo - pad, hi + pad)
            xs = [ln.get_xdata() for ln in self.lines.values()]
            xlim = (min(float(np.min(v)) for v in xs), max(float(np.max(v)) for v in xs))
            if xlim[0] == xlim[1]:
                xlim = (xlim[0] - 0.5, xlim[1] + 0.5)
            if new != self.ax.get_ylim() or xlim != self.ax.get_xlim():
                self.ax.set_ylim(*new)
                self.ax.set_xlim(*xlim)
                changed.append(self.ax)
        legend = self.ax.get_legend()
        if legend is not None:
            changed.append(legend)  # drawn over the lines again
        if title is not None:
            self.ax.set_title(title, fontsize=TITLE_SIZE)
            changed.append(self.ax.title)
        return changed


def learning_curves(
    ax: Axes | None,
    curves: Mapping[str, Any],
    *,
    band: str = "std",
    quantiles: tuple[float, float] = (0.1, 0.9),
    xlabel: str = "episode",
    ylabel: str | None = None,
    cost: bool = False,
    x: Any = None,
    smooth: int = 1,
    ylim: tuple[float, float] | None = None,
    title: str | None = None,
    legend: bool = True,
) -> CurvesView:
    """Mean over runs of each curve, with a band: ``curves = {label: (runs, T) or (T,) array}``.

    ``band``: ``"std"`` (mean ± sample standard deviation over runs), ``"sem"`` (mean ± standard
    error, std / sqrt(runs)) or ``"quantile"`` (the ``quantiles`` of the runs, default 10-90 %).
    One run draws no band. ``smooth=w`` averages each run over a trailing window of ``w`` steps
    first. The y label says the convention: ``cost per episode (min)`` with ``cost=True``, else
    ``return per episode (max)``. x starts at 1 (the first episode or step).
    """
    if band not in ("std", "sem", "quantile"):
        raise ValueError(f"band must be 'std', 'sem' or 'quantile', got {band!r}")
    smooth = check_int("smooth", smooth, 1)
    ax, owns = _axes(ax)
    view = CurvesView(ax, band, quantiles, smooth, ylim, x, owns)
    view.update(curves)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if ylabel is None:
        ylabel = "cost per episode (min)" if cost else "return per episode (max)"
    ax.set_xlabel(xlabel, fontsize=LABEL_SIZE)
    ax.set_ylabel(ylabel, fontsize=LABEL_SIZE)
    ax.grid(True, alpha=0.3)
    ax.set_axisbelow(True)  # grid under the bands, as a blitted live figure draws them too
    _style_axes(ax)
    if legend and curves:
        ax.legend(fontsize=FONT_SIZE, frameon=False)
    _set_title(ax, title)
    return view


# ----------------------------------------------------------------------------- bandits
def bandit_distributions(
    ax: Axes | None,
    q_star: Sequence[float],
    samples: Any = None,
    *,
    sd: float = 1.0,
    title: str | None = None,
) -> Drawn:
    """Reward distribution of each arm as a violin (Sutton & Barto, Fig. 2.1).

    ``q_star``: the true action values ``q*(a)``, ``a = 1..k``. ``samples``: an array
    ``(n, k)`` of observed rewards per arm, drawn as sampled violins; ``None`` draws the exact
    densities of ``N(q*(a), sd^2)`` instead (the testbed's reward model).
    """
    ax, owns = _axes(ax, figsize=(8, 5))
    q = np.asarray(q_star, dtype=float)
    k = q.size
    positions = np.arange(1, k + 1)
    if samples is None:
        stats = []
        for mu in q:
            coords = np.linspace(mu - 3.5 * sd, mu + 3.5 * sd, 200)
            vals = np.exp(-0.5 * ((coords - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi))
            stats.append(
                {
                    "coords": coords,
                    "vals": vals,
                    "mean": mu,
                    "median": mu,
                    "min": coords[0],
                    "max": coords[-1],
                }
            )
        parts = ax.violin(stats, positions=positions, widths=0.8, showextrema=False)
    else:
        data = np.asarray(samples, dtype=float)
        if data.ndim != 2 or data.shape[1] != k:
            raise ValueError(f"samples must have shape (n, {k}), got {data.shape}")
        parts = ax.violinplot(data, positions=positions, widths=0.8, showextrema=False)
    for body in parts["bodies"]:
        body.set_facecolor(OKABE_ITO["sky blue"])
        body.set_edgecolor(OKABE_ITO["blue"])
        body.set_alpha(0.7)
    ax.hlines(q, positions - 0.4, positions + 0.4, colors="black", lw=2)
    if k <= 10:
        for a, mu in zip(positions, q, strict=True):
            ax.text(a + 0.42, mu, f"$q_*({a})$", va="center", fontsize=SMALL_SIZE - 2)
    ax.axhline(0.0, color="grey", ls="--", lw=1)
    ax.set_xticks(positions)
    ax.set_xlim(0.4, k + 0.9)
    ax.set_xlabel("action", fontsize=LABEL_SIZE)
    ax.set_ylabel("reward distribution", fontsize=LABEL_SIZE)
    _style_axes(ax)
    _set_title(ax, title)
    return Drawn(ax, owns)


# ----------------------------------------------------------------------------- tables
class TableView(Drawn):
    """A text table; ``update(cells)`` rewrites the body in place."""

    def __init__(
        self, ax: Axes, mpl_table: Any, fmt: str, shape: tuple[int, int], owns_figure: bool = False
    ) -> None:
        super().__init__(ax, owns_figure)
        self.table, self.fmt, self.shape = mpl_table, fmt, shape

    @property
    def artists(self) -> list[Artist]:
        return [self.table]

    def cell_text(self, row: int, col: int) -> str:
        """The text in body cell (row, col), counting from 0."""
        return self.table[row + 1, col].get_text().get_text()

    def update(self, cells: Sequence[Sequence[Any]]) -> list[Artist]:
        body = _table_body(cells, self.fmt, self.shape)
        for r, row in enumerate(body):
            for c, text in enumerate(row):
                self.table[r + 1, c].get_text().set_text(text)
        return self.artists


def _table_body(
    cells: Sequence[Sequence[Any]], fmt: str, shape: tuple[int, int]
) -> list[list[str]]:
    body = [[c if isinstance(c, str) else _format(fmt, float(c)) for c in row] for row in cells]
    if len(body) != shape[0] or any(len(row) != shape[1] for row in body):
        got = (len(body), [len(r) for r in body])
        raise ValueError(f"cells must be {shape[0]} rows of {shape[1]}, got {got}")
    return body


def table(
    ax: Axes | None,
    rows: Sequence[Any],
    cols: Sequence[Any],
    cells: Sequence[Sequence[Any]],
    *,
    fmt: str = "{:g}",
    title: str | None = None,
) -> TableView:
    """A table of counts or estimates: ``cells[i][j]`` at row ``rows[i]``, column ``cols[j]``.

    Numbers are written with ``fmt``; strings as they are.
    """
    ax, owns = _axes(ax, figsize=(7, 0.6 * (len(rows) + 2)))
    body = _table_body(cells, fmt, (len(rows), len(cols)))
    mpl_table = ax.table(
        cellText=body,
        rowLabels=[str(r) for r in rows],
        colLabels=[str(c) for c in cols],
        loc="center",
        cellLoc="center",
    )
    mpl_table.auto_set_font_size(False)
    mpl_table.set_fontsize(FONT_SIZE)
    mpl_table.scale(1.0, 1.8)
    for (r, c), cell in mpl_table.get_celld().items():
        if r == 0 or c == -1:
            cell.set_facecolor("#eeeeee")
            cell.get_text().set_fontweight("bold")
    ax.axis("off")
    _set_title(ax, title)
    return TableView(ax, mpl_table, fmt, (len(rows), len(cols)), owns)


# ----------------------------------------------------------------------------- messages
def no_answer(ax: Axes | None, message: str, *, hide: Iterable[Drawn] = ()) -> Text:
    """Write an explanation in the middle of the plot where there is no answer to draw.

    For extreme settings, e.g. ``no_answer(ax, "γ = 1 and a policy that never ends: the values
    do not converge")``. The views in ``hide`` are hidden; on an empty Axes the frame is turned
    off. Returns the Text (``set_visible(False)`` removes the message again).
    """
    ax, _ = _axes(ax)
    for view in hide:
        view.set_visible(False)
    empty = not (ax.lines or ax.collections or ax.patches or ax.images or ax.texts or ax.tables)
    if empty:
        ax.set_axis_off()
    fig = ax.get_figure(root=True)
    width_in = ax.get_position().width * fig.get_figwidth()
    chars = max(12, int(width_in * 72 / (0.6 * LABEL_SIZE)) - 4)  # ~0.6 em per character
    text = "\n".join(textwrap.fill(part, chars) for part in message.split("\n"))
    return ax.text(
        0.5,
        0.5,
        text,
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=LABEL_SIZE,
        zorder=10,
        bbox={"boxstyle": "round,pad=0.6", "facecolor": "#fff8e1", "edgecolor": "#999999"},
    )
