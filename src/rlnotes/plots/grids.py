"""Grid-world views: state values and counts as coloured cells, named states, policies."""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Mapping
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize
from matplotlib.patches import Circle, FancyArrow
from matplotlib.text import Text

from ._base import Drawn, _axes
from ._grid import (
    _GRIDS,
    _add_colorbar,
    _as_float,
    _bounds,
    _draw_walls,
    _layout_bounds,
    _setup_grid_axes,
    _square,
)
from ._stamp import stamp_text
from ._style import (
    ACTION_DIRECTIONS,
    COST_CMAP,
    COUNT_CMAP,
    EDGE_COLOR,
    GRID_ACTIONS,
    LABEL_SIZE,
    SMALL_SIZE,
    TITLE_SIZE,
    VALUE_CMAP,
    Cell,
    State,
    _cmap,
    _format,
    _set_limits,
    _set_title,
    _text_color,
    is_cell,
    row_positions,
)
from .qvalues import TriangleTable, _is_state_action, _q_table, _triangles

__all__ = ["CellTable", "PolicyView", "grid_counts", "grid_policy", "grid_values", "named_values"]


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
            k: stamp_text(ax, *self.positions[k], "", ha="center", va="center", fontsize=LABEL_SIZE)
            for k in self.keys
        }
        self.labels: dict[State, Text] = {}
        for k, name in (labels or {}).items():
            if k in self.positions:
                x, y = self.positions[k]
                self.labels[k] = stamp_text(
                    ax, x - 0.44, y + 0.44, name, ha="left", va="top", fontsize=SMALL_SIZE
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
    exits: Mapping[Cell, float] | None = None,
) -> PolicyView:
    """A policy on a grid: ``{(x, y): action or tuple of tied actions}``.

    Arrows point the way of their action (north = up = +y, east = right = +x); ``exit`` is a
    dot. On an ``ax`` that already shows :func:`grid_values` / :func:`grid_q_values`, the arrows
    sit at the cell edges (``placement="edge"``, exit = a ring) so the numbers stay readable;
    alone they start at the cell centre (``placement="center"``) over light cell outlines.
    ``exits``: ``{(x, y): reward}`` (e.g. ``env.exits``) writes each exit's reward in its cell
    (``+1``, ``-1`` on the 4x3 world), under the exit's dot.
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
    for (x, y), reward in (exits or {}).items():
        ax.text(x, y - 0.3, _format("{:+g}", float(reward)), ha="center", va="center",
                fontsize=LABEL_SIZE, fontweight="bold", color=color, zorder=5)  # fmt: skip
    _set_title(ax, title)
    return view
