"""Grid axes shared by the cell, policy and Q-value views: limits, walls, colour scales, bars."""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Iterable
from numbers import Real
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.colors import Colormap, ListedColormap, Normalize
from matplotlib.text import Text

from ._base import Drawn
from ._stamp import stamp_text
from ._style import (
    COST_CMAP,
    EDGE_COLOR,
    FONT_SIZE,
    LABEL_SIZE,
    MISSING_COLOR,
    VALUE_CMAP,
    WALL_COLOR,
    Cell,
    _format,
    _set_title,
    _text_color,
)

#: The value or Q view drawn on each Axes (a policy drawn over it puts its arrows at the edges).
_GRIDS: weakref.WeakKeyDictionary[Axes, Drawn] = weakref.WeakKeyDictionary()


def _bounds(cells: Iterable[Cell]) -> tuple[int, int, int, int]:
    xs, ys = zip(*cells, strict=True)
    return min(1, *xs), max(xs), min(1, *ys), max(ys)


def _square(x: float, y: float, half: float = 0.5) -> np.ndarray:
    return np.array(
        [[x - half, y - half], [x + half, y - half], [x + half, y + half], [x - half, y + half]]
    )


def _grid_axes(
    ax: Axes,
    cells: list[Cell],
    walls: Iterable[Cell] = (),
    layout_shape: tuple[int, int] | None = None,
    ticks: bool = True,
) -> PolyCollection | None:
    """Limits (and ``ticks``) for ``cells`` and ``walls`` (or the whole ``layout_shape``); the
    walls drawn (returned)."""
    walls = [tuple(w) for w in walls]
    if layout_shape is not None:
        x0, x1, y0, y1 = 1, int(layout_shape[0]), 1, int(layout_shape[1])
    elif cells or walls:
        x0, x1, y0, y1 = _bounds([*cells, *walls])
    else:
        raise ValueError(
            "nothing to draw: no grid cells (x, y) in the data and no walls; pass a dict "
            "{(x, y): value} such as res.table() or mdp.table(V), not an array"
        )
    ax.set(xlim=(x0 - 0.5, x1 + 0.5), ylim=(y0 - 0.5, y1 + 0.5), aspect="equal")
    if ticks:
        ax.set(xticks=range(x0, x1 + 1), yticks=range(y0, y1 + 1))
        ax.tick_params(length=0, labelsize=FONT_SIZE)
    else:
        ax.set(xticks=[], yticks=[])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if not walls:
        return None
    coll = PolyCollection([_square(x, y) for x, y in walls], facecolors=WALL_COLOR,
                          edgecolors=EDGE_COLOR, linewidths=1.5, zorder=1)  # fmt: skip
    ax.add_collection(coll, autolim=False)
    return coll


def _as_float(value: object) -> float:
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"values must be numbers, got {type(value).__name__} {value!r}")
    return float(value)


def _value_look(
    cost: bool, colorbar: bool, vmin: float | None, vmax: float | None
) -> dict[str, Any]:
    """Colour map, limits and colour-bar label of values (max) or costs (min)."""
    label = ("cost (min)" if cost else "value (max)") if colorbar else None
    return {"cmap": COST_CMAP if cost else VALUE_CMAP, "diverging": True,
            "fixed_limits": (vmin, vmax), "colorbar_label": label}  # fmt: skip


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


@functools.lru_cache(maxsize=256)
def _centered_cmap(name: str, lo: float, hi: float) -> Colormap:
    h = max(abs(lo), abs(hi))
    part = mpl.colormaps[name](np.linspace(0.5 + 0.5 * lo / h, 0.5 + 0.5 * hi / h, 256))
    return ListedColormap(part, name=f"{name}[{lo:g}, {hi:g}]").with_extremes(bad=MISSING_COLOR)


class ColouredCells(Drawn):
    """Polygons (cells or triangles) coloured by a number written in each: the base of the
    cell and Q-value views. ``NaN`` is missing: a grey polygon with ``missing`` written in."""

    def __init__(
        self,
        ax: Axes,
        keys: Iterable[Any],
        polygons: list[np.ndarray],
        anchors: Iterable[tuple[float, float]],
        sizes: Iterable[float],
        *,
        fmt: str,
        cmap: str,
        diverging: bool,
        fixed_limits: tuple[float | None, float | None],
        missing: str,
        linewidth: float,
        walls: PolyCollection | None = None,
        owns_figure: bool = False,
    ) -> None:
        super().__init__(ax, owns_figure)
        self.keys = list(keys)
        self.fmt, self.missing, self.walls = fmt, missing, walls
        self._fixed, self._diverging = fixed_limits, (cmap if diverging else None)
        self.colorbar = None
        self.cells = PolyCollection(
            polygons, cmap=mpl.colormaps[cmap].with_extremes(bad=MISSING_COLOR), norm=Normalize(),
            edgecolors=EDGE_COLOR, linewidths=linewidth, zorder=1,
        )  # fmt: skip
        ax.add_collection(self.cells, autolim=False)
        self.texts: dict[Any, Text] = {
            k: stamp_text(ax, x, y, "", ha="center", va="center", fontsize=size)
            for k, (x, y), size in zip(self.keys, anchors, sizes, strict=True)
        }
        _GRIDS[ax] = self

    @property
    def artists(self) -> list[Artist]:
        return [self.cells, *self.texts.values()]

    def _first_draw(self, values: Any, colorbar_label: str | None, title: str | None) -> None:
        """The first ``update``, then the colour bar (if it has a label) and the title."""
        self.update(values)
        if colorbar_label is not None:
            fig = self.ax.get_figure(root=True)
            self.colorbar = fig.colorbar(self.cells, ax=self.ax, shrink=0.85, pad=0.03)
            self.colorbar.set_label(colorbar_label, fontsize=LABEL_SIZE)
            self.colorbar.ax.tick_params(labelsize=FONT_SIZE - 1)
        _set_title(self.ax, title)

    def _paint(self, values: Iterable[object], title: str | None) -> list[Artist]:
        """Colour and write ``values`` (one number or ``None`` per key); return the changed
        artists (with auto colour limits the colour bar's Axes too)."""
        data = np.array([_as_float(v) for v in values], dtype=float)
        arr = np.ma.masked_invalid(data)
        changed = self.artists + self._set_limits(arr.filled(np.nan))
        self.cells.set_array(arr)
        colors = self.cells.to_rgba(arr)
        for key, value, absent, rgba in zip(self.keys, data, np.ma.getmaskarray(arr), colors):
            text = self.texts[key]
            text.set_text(self.missing if absent else _format(self.fmt, float(value)))
            text.set_color("black" if absent else _text_color(rgba))
        return changed + _set_title(self.ax, title)

    def _set_limits(self, data: np.ndarray) -> list[Artist]:
        """Set the colour limits for ``data``; return the colour bar's Axes if it has to redraw.

        A diverging map is cut to the part that ``[vmin, vmax]`` covers of ``[-h, h]``,
        ``h = max(|vmin|, |vmax|)``: 0 stays white and the colour bar spans only ``[vmin, vmax]``
        (costs in ``[0, 30]`` show the white-to-red half, values in ``[-1, 1]`` the whole map).
        """
        lo, hi = _value_limits(data, *self._fixed)
        norm = self.cells.norm
        if (norm.vmin, norm.vmax) == (lo, hi):
            return []
        with norm.callbacks.blocked():
            norm.vmin, norm.vmax = lo, hi
        if self._diverging is not None:  # one 'changed': the colour bar follows
            self.cells.set_cmap(_centered_cmap(self._diverging, lo, hi))
        else:
            self.cells.changed()
        return [self.colorbar.ax] if self.colorbar is not None else []
