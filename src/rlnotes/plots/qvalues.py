"""Q-values on a grid: each cell cut into four triangles (north on top), coloured, labelled."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from matplotlib.axes import Axes

from ._base import _axes
from ._grid import ColouredCells, _as_float, _grid_axes, _square, _value_look
from ._style import (
    ACTION_DIRECTIONS,
    GRID_ACTIONS,
    LABEL_SIZE,
    SMALL_SIZE,
    Cell,
    State,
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


#: Per action: the two outer corners of its triangle (the third is the centre) and where its
#: number is written, relative to the cell's centre.
_TRIANGLES = {
    "north": (((-0.5, 0.5), (0.5, 0.5)), (0, 0.3)),
    "south": (((-0.5, -0.5), (0.5, -0.5)), (0, -0.3)),
    "east": (((0.5, -0.5), (0.5, 0.5)), (0.28, 0)),
    "west": (((-0.5, -0.5), (-0.5, 0.5)), (-0.28, 0)),
}


def _triangle(cell: Cell, action: str) -> np.ndarray:
    x, y = cell
    corners = [(x + dx, y + dy) for dx, dy in _TRIANGLES[action][0]]
    return np.array([*corners, (x, y)], dtype=float)


class TriangleTable(ColouredCells):
    """Each grid cell cut into four triangles (north on top ...), coloured and labelled; a cell
    whose only action is ``exit`` is one square. ``best`` (``"max"``, ``"min"`` or ``None``)
    writes the best action's number of each cell in bold."""

    def __init__(
        self,
        ax: Axes,
        table: Mapping[Cell, Mapping[str, float]],
        *,
        best: str | None,
        colorbar_label: str | None = None,
        title: str | None = None,
        **look: Any,
    ) -> None:
        self.best = best
        keys = [
            (cell, action)
            for cell, acts in table.items()
            for action in (("exit",) if set(acts) == {"exit"} else ACTION_DIRECTIONS)
        ]
        polygons = [_square(*c) if a == "exit" else _triangle(c, a) for c, a in keys]
        offsets = [_TRIANGLES[a][1] if a in _TRIANGLES else (0, 0) for _, a in keys]
        anchors = [(c[0] + dx, c[1] + dy) for (c, _), (dx, dy) in zip(keys, offsets)]
        sizes = [LABEL_SIZE if a == "exit" else SMALL_SIZE for _, a in keys]
        super().__init__(ax, keys, polygons, anchors, sizes, missing="", linewidth=1.0, **look)
        self._first_draw(table, colorbar_label, title)

    def update(self, Q: Mapping[Any, Any], title: str | None = None) -> list:
        """New Q-values (either input form) in place; return the changed artists."""
        table = _q_table(Q)
        data = np.array(
            [_as_float(table.get(c, {}).get(a, math.nan)) for c, a in self.keys], dtype=float
        )
        changed = self._paint(data, title)  # unavailable actions (-inf) show as missing
        best = self._best_actions(table)
        for key, text in self.texts.items():
            text.set_fontweight("bold" if key in best else "normal")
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


def grid_q_values(
    ax: Axes | None,
    Q: Mapping[Any, Any],
    walls: Iterable[Cell] = (),
    *,
    layout_shape: tuple[int, int] | None = None,
    cost: bool = False,
    highlight_best: bool = True,
    fmt: str = "{:+.2f}",
    title: str | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
    colorbar: bool = True,
) -> TriangleTable:
    """Q-values ``Q(s, a)`` of a grid world: four triangles per cell, each coloured and labelled.

    ``Q``: ``{((x, y), action): q}`` or ``{(x, y): {action: q}}``. The north triangle is on top,
    east on the right...; a cell whose only action is ``exit`` is one square. ``-inf`` (an
    unavailable action) is left blank. ``highlight_best`` writes the best action's number in bold
    (max, or min with ``cost=True``).
    """
    ax, owns = _axes(ax)
    table = _q_table(Q)
    walls = _grid_axes(ax, list(table), walls, layout_shape)
    best = ("min" if cost else "max") if highlight_best else None
    return TriangleTable(ax, table, best=best, walls=walls, fmt=fmt, title=title,
                         owns_figure=owns, **_value_look(cost, colorbar, vmin, vmax))  # fmt: skip
