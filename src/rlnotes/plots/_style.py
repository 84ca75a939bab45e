"""One look for every figure: font sizes, the Okabe-Ito palette, colour maps.

Also the grid conventions shared by every view: ``(x, y)`` cells, the unit step of each
action, the decks' A-E cross layout.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes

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


def _style_axes(ax: Axes) -> None:
    ax.tick_params(labelsize=FONT_SIZE)
    ax.xaxis.label.set_size(LABEL_SIZE)
    ax.yaxis.label.set_size(LABEL_SIZE)
    ax.title.set_size(TITLE_SIZE)


def _set_title(ax: Axes, title: str | None) -> list[Artist]:
    """A new Axes title, if one is given; the changed artists."""
    if title is None:
        return []
    ax.set_title(title, fontsize=TITLE_SIZE)
    return [ax.title]


def _text_color(rgba: Sequence[float]) -> str:
    """Black on light cells, white on dark ones (relative luminance)."""
    r, g, b = rgba[:3]
    return "white" if 0.299 * r + 0.587 * g + 0.114 * b < 0.5 else "black"


def _format(fmt: str, value: float) -> str:
    return fmt.format(value + 0.0)  # -0.0 -> 0.0, so "+0.00" not "-0.00"
