"""Q-values on a grid: each cell cut into four triangles (north on top), coloured, labelled."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize
from matplotlib.text import Text

from ._base import Drawn, _axes
from ._grid import (
    _GRIDS,
    _add_colorbar,
    _as_float,
    _draw_walls,
    _layout_bounds,
    _setup_grid_axes,
    _square,
)
from ._stamp import stamp_text
from ._style import (
    ACTION_DIRECTIONS,
    COST_CMAP,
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
)

__all__ = ["TriangleTable", "grid_q_values", "q_dict"]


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
            self.texts[(cell, action)] = stamp_text(
                ax, cell[0] + dx, cell[1] + dy, "", ha="center", va="center", fontsize=size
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
