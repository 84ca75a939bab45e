"""Grid-world views: state values as coloured cells, named states, Q-values as four
triangles per cell (north on top), policies."""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Mapping
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.patches import Circle, FancyArrow
from matplotlib.text import Text

from ._base import Drawn, _axes
from ._grid import (
    _GRIDS,
    ColouredCells,
    _grid_axes,
    _square,
    _value_look,
)
from ._stamp import stamp_text
from ._style import (
    ACTION_DIRECTIONS,
    GRID_ACTIONS,
    LABEL_SIZE,
    SMALL_SIZE,
    Cell,
    State,
    _format,
    _set_title,
    is_cell,
    row_positions,
)

__all__ = [
    "CellTable", "PolicyView", "TriangleTable", "cell_polygon", "grid_policy",
    "grid_q_values", "grid_values", "named_values", "q_dict",
]  # fmt: skip


class CellTable(ColouredCells):
    """Coloured square cells with a number written in each (values, costs, counts); ``labels``
    writes names in the cells' top-left corners, in the colour of the cell's number."""

    def __init__(
        self,
        ax: Axes,
        values: Mapping[State, float],
        positions: Mapping[State, Cell],
        *,
        labels: Mapping[State, str] | None = None,
        colorbar_label: str | None = None,
        title: str | None = None,
        missing: str = "–",
        **look: Any,
    ) -> None:
        self.positions = dict(positions)
        cells = self.positions.values()
        squares = [_square(*p) for p in cells]
        super().__init__(ax, self.positions, squares, cells, [LABEL_SIZE] * len(cells),
                         missing=missing, linewidth=1.5, **look)  # fmt: skip
        self.labels: dict[State, Text] = {
            k: stamp_text(ax, self.positions[k][0] - 0.44, self.positions[k][1] + 0.44, name,
                          ha="left", va="top", fontsize=SMALL_SIZE)
            for k, name in (labels or {}).items()
            if k in self.positions
        }  # fmt: skip
        self._first_draw(values, colorbar_label, title)

    @property
    def artists(self) -> list[Artist]:
        return [*super().artists, *self.labels.values()]

    def update(self, values: Mapping[State, float], title: str | None = None) -> list[Artist]:
        """Write new numbers and colours in place; return the changed artists.

        With auto colour limits the colour bar changes too: its Axes is then returned as well.
        The corner names are returned too: they sit on the (redrawn) cells.
        """
        changed = self._paint([values.get(k, math.nan) for k in self.keys], title)
        for k, label in self.labels.items():
            label.set_color(self.texts[k].get_color())
        return changed


def _cell_table(ax: Axes, values: Mapping, cells, walls, layout_shape, **look: Any) -> CellTable:
    """A :class:`CellTable` of the grid cells among the keys of ``values``, then those of
    ``cells`` not yet listed, on grid axes with ``walls``."""
    grid = [s for s in values if is_cell(s)]
    grid = list(dict.fromkeys([*grid, *(tuple(c) for c in cells or ())]))
    walls = _grid_axes(ax, grid, walls, layout_shape)
    return CellTable(ax, values, {s: s for s in grid}, walls=walls, **look)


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
    labels: Mapping[Cell, str] | None = None,
) -> CellTable:
    """State values ``V(s)`` of a grid world as a coloured table with the numbers written in.

    ``values``: ``{(x, y): V}`` in the convention to display (non-grid keys such as ``"x"`` are
    skipped; ``NaN``/``None``/absent cells listed in ``cells`` show ``missing``). Walls are dark
    grey. The colour map is centred at 0; pass ``vmin``/``vmax`` to keep it fixed across slider
    moves. ``cost=True`` labels the colour bar ``cost (min)`` (else ``value (max)``).
    ``labels``: ``{(x, y): name}`` written in the cells' top-left corners (``start``, ``goal``).

    >>> view = grid_values(None, {(1, 1): 0.5, (2, 1): -1.0})
    >>> [t.get_text() for t in view.ax.texts]
    ['+0.50', '-1.00']
    """
    ax, owns = _axes(ax)
    return _cell_table(ax, values, cells, walls, layout_shape, fmt=fmt, missing=missing,
                       title=title, labels=labels, owns_figure=owns,
                       **_value_look(cost, colorbar, vmin, vmax))  # fmt: skip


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
    _grid_axes(ax, list(positions.values()), ticks=False)
    return CellTable(ax, values, positions, fmt=fmt, missing=missing, title=title,
                     labels={k: str(k) for k in positions} if names else None,
                     owns_figure=owns, **_value_look(cost, colorbar, vmin, vmax))  # fmt: skip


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
    unknown = [a for acts in table.values() for a in acts if a not in GRID_ACTIONS]
    if unknown:
        raise ValueError(f"grid Q-values know the actions {list(GRID_ACTIONS)}, got {unknown[0]!r}")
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


def cell_polygon(cell: Cell, action: str | None = None, half: float = 0.5) -> np.ndarray:
    """The corners of ``Q(cell, action)``'s triangle in a Q-value grid (the outer edge on the
    action's side, the tip at the centre), or of the cell's square (``half`` its half-width)
    when ``action`` is None or ``exit`` (an exit cell is one square)."""
    if action is None or action == "exit":
        return _square(*cell, half)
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
        polygons = [cell_polygon(c, a) for c, a in keys]
        offsets = [_TRIANGLES[a][1] if a in _TRIANGLES else (0, 0) for _, a in keys]
        anchors = [(c[0] + dx, c[1] + dy) for (c, _), (dx, dy) in zip(keys, offsets)]
        sizes = [LABEL_SIZE if a == "exit" else SMALL_SIZE for _, a in keys]
        super().__init__(ax, keys, polygons, anchors, sizes, missing="", linewidth=1.0, **look)
        self._first_draw(table, colorbar_label, title)

    def update(self, Q: Mapping[Any, Any], title: str | None = None) -> list:
        """New Q-values (either input form) in place; return the changed artists."""
        table = _q_table(Q)
        # unavailable actions (-inf) show as missing
        changed = self._paint([table.get(c, {}).get(a, math.nan) for c, a in self.keys], title)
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


# ----------------------------------------------------------------------------- policies
#: Arrow geometry per placement: start (from the centre), length, width, head width and length;
#: at the edge an east or west arrow starts further out, clear of a two-line "+0.75 (+0.81)" label.
_ARROWS = {
    "center": (0.0, 0.38, 0.05, 0.17, 0.13),
    "edge": (0.28, 0.18, 0.04, 0.13, 0.08),
    "edge-sideways": (0.33, 0.145, 0.04, 0.13, 0.08),
}


class PolicyView(Drawn):
    """Arrows for every tied action of a policy; a circle for ``exit``."""

    def __init__(self, ax: Axes, placement: str, color: str, owns_figure: bool = False) -> None:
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
                sideways = self.placement == "edge" and dx != 0
                geometry = _ARROWS["edge-sideways" if sideways else self.placement]
                start, length, width, head_width, head_length = geometry
                mark = FancyArrow(x + start * dx, y + start * dy, length * dx, length * dy,
                                  width=width, head_width=head_width, head_length=head_length,
                                  length_includes_head=True, **style)  # fmt: skip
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
        return self.artists + _set_title(self.ax, title)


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
        _grid_axes(ax, grid, walls, layout_shape)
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
