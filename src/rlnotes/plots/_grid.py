"""Grid axes shared by the cell, policy and Q-value views: limits, walls, colour bars."""

from __future__ import annotations

import math
import weakref
from collections.abc import Iterable
from numbers import Real
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection

from ._base import Drawn
from ._style import EDGE_COLOR, FONT_SIZE, LABEL_SIZE, WALL_COLOR, Cell

#: The value or Q view drawn on each Axes (a policy drawn over it puts its arrows at the edges).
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


def _as_float(value: object) -> float:
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"values must be numbers, got {type(value).__name__} {value!r}")
    return float(value)
