"""What several notebooks' demos share: grids as text, action arrows, state keys, numbers.

One home each (issue #12): the text grids of notebooks 00, 04 and 05 walk the layout with
:func:`grid_cells`; arrows are :data:`rlnotes.envs.gridworld.ARROWS` (the ones of
``GridWorld.ascii``) plus Gymnasium's action names; slider keys are
:func:`rlnotes.widgets.slider_key`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .. import plots
from ..envs import GridWorld, book_grid, cross_grid, discount_grid
from ..envs.gridworld import ARROWS as GRID_ARROWS
from ..plots import FONT_SIZE, LABEL_SIZE, SMALL_SIZE, TITLE_SIZE

#: The live figures' options (:func:`rlnotes.widgets.live`): the PNGs of the last 128 settings
#: kept (moving back costs no drawing), and the next setting in the direction of a move drawn
#: ahead while the kernel waits (the next key press only sends a PNG).
AHEAD: dict[str, Any] = {"cache": 128, "ahead": True}

#: The figures' colours (Okabe & Ito, readable for colour-blind eyes).
BLUE, RED, ORANGE = (plots.OKABE_ITO[c] for c in ("blue", "vermillion", "orange"))
GREY = "#8c8c8c"

#: One character per action: the grid's ``^ v > <`` and ``*`` (exit), and Gymnasium's names.
ARROWS = {**GRID_ARROWS, "up": "^", "down": "v", "right": ">", "left": "<"}

#: The names of the marked cells of a layout (start, goal, swamp), as figures and tables write them.
CELL_NAMES = {"S": "start", "G": "goal", "W": "swamp"}


def grid_cells(env: GridWorld, cell_text: Callable[[tuple[int, int], str, Any], str]) -> list:
    """The text of every cell, rows top first (as on the slides), columns left to right:
    ``cell_text((x, y), token, label)``, ``label`` the state there (the cross grid's cells are
    named "A".."E"), ``None`` for a wall."""
    labels = {tuple(c): s for s, c in env.positions.items()}
    return [
        [
            cell_text((x, y), env.layout_cells[(x, y)], labels.get((x, y)))
            for x in range(1, env.width + 1)
        ]
        for y in range(env.height, 0, -1)
    ]


def values_text(
    env: GridWorld, value_at: Callable[[tuple[int, int], Any], float | None], fmt: str
) -> str:
    """Numbers on the grid, top row first; walls ``#``, cells without a number ``-``.

    ``value_at(cell, label)`` gives the number of a cell or ``None``.
    """
    width = len(fmt.format(0.0))

    def text(cell, token, label):
        if cell in env.walls:
            return "#".center(width)
        value = value_at(cell, label)
        return "-".center(width) if value is None else fmt.format(float(value) + 0.0)

    return "\n".join("  ".join(row) for row in grid_cells(env, text))


def lookup(values: Mapping, key: Any) -> float | None:
    """``values[key]``, or ``None`` when it is absent (or ``key`` is ``None``)."""
    return values[key] if key is not None and key in values else None


#: The worlds the Q-learning demos know by name.
WORLDS = {"book_grid": book_grid, "cross_grid": cross_grid, "discount_grid": discount_grid}


@functools.lru_cache(maxsize=8)
def named_world(world: str) -> GridWorld:
    """One shared instance per world name (``"book_grid"``, ``"cross_grid"``,
    ``"discount_grid"``), with the source's defaults."""
    if world not in WORLDS:
        raise ValueError(f"world must be one of {list(WORLDS)}, got {world!r}")
    return WORLDS[world]()


def run_streams(rng: int | None, settings: int, runs: int) -> list[np.random.Generator]:
    """``runs`` fresh child streams per setting, the same for every setting (so a setting's
    runs in a batch are bit for bit the runs of the setting alone)."""
    return [g for _ in range(settings) for g in np.random.default_rng(rng).spawn(runs)]


def label_axes(
    ax: Any,
    title: str | None = None,
    *,
    xlabel: str | None = None,
    ylabel: str | None = None,
    grid: bool | str = False,
    legend: str | None = None,
    **legend_kw: Any,
) -> None:
    """A demo's Axes in the lecture look: axis labels and ticks in the lecture sizes, a light
    grid (``grid="both"``: minor ticks too), a frameless legend at ``loc=legend`` of what is
    drawn so far (``legend_kw`` passed on), the title."""
    if xlabel is not None:
        ax.set_xlabel(xlabel, fontsize=LABEL_SIZE)
    if ylabel is not None:
        ax.set_ylabel(ylabel, fontsize=LABEL_SIZE)
    ax.tick_params(labelsize=FONT_SIZE)
    if grid:
        ax.grid(True, which="both" if grid == "both" else "major", alpha=0.3)
    if legend is not None:
        ax.legend(fontsize=SMALL_SIZE, frameon=False, loc=legend, **legend_kw)
    if title is not None:
        ax.set_title(title, fontsize=TITLE_SIZE)


def style(ax, xlabel: str, ylabel: str, ticks: float = plots.FONT_SIZE, below: bool = True):
    """Axis labels and tick labels in the notebooks' sizes, a light grid (under the data and
    the patches with ``below``, else under the lines only)."""
    label_axes(ax, xlabel=xlabel, ylabel=ylabel, grid=True)
    ax.tick_params(labelsize=ticks)
    ax.set_axisbelow(True if below else "line")


def note(ax, x: float, y: float, ha: str = "right", va: str = "top", **kw: Any):
    """An empty text at ``(x, y)`` in Axes coordinates (``FONT_SIZE - 1`` unless ``fontsize``
    says otherwise), set on every slider move."""
    kw.setdefault("fontsize", plots.FONT_SIZE - 1)
    return ax.text(x, y, "", transform=ax.transAxes, ha=ha, va=va, **kw)
