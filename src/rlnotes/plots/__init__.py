"""Lecture figures: grid worlds, named states, learning curves, bandits.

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

Modules: :mod:`~rlnotes.plots.grids` (values, named states, Q-triangles, policies),
:mod:`~rlnotes.plots.curves` (learning curves, bandit violins), ``_style`` (sizes, colours),
``_base`` (:class:`Drawn`, figures without pyplot, fast PNG bytes, the no-answer message),
``_grid`` (grid axes, coloured cells), ``_stamp`` (cached text bitmaps). Everything a notebook
uses is re-exported here: ``from rlnotes import plots; plots.grid_values(...)``.
"""

from ._base import Drawn, describe, new_figure, no_answer, show, to_png
from ._style import (
    ACTION_DIRECTIONS,
    COST_CMAP,
    CROSS_POSITIONS,
    EDGE_COLOR,
    FONT_SIZE,
    GRID_ACTIONS,
    LABEL_SIZE,
    LINE_COLORS,
    LINE_STYLES,
    MISSING_COLOR,
    OKABE_ITO,
    SMALL_SIZE,
    TITLE_SIZE,
    VALUE_CMAP,
    WALL_COLOR,
    is_cell,
    row_positions,
)
from .curves import CurvesView, bandit_distributions, learning_curves
from .grids import (
    CellTable,
    PolicyView,
    TriangleTable,
    cell_polygon,
    grid_policy,
    grid_q_values,
    grid_values,
    named_values,
    q_dict,
)

__all__ = [
    "ACTION_DIRECTIONS", "COST_CMAP", "CROSS_POSITIONS", "EDGE_COLOR", "FONT_SIZE",
    "GRID_ACTIONS", "LABEL_SIZE", "LINE_COLORS", "LINE_STYLES", "MISSING_COLOR", "OKABE_ITO",
    "SMALL_SIZE", "TITLE_SIZE", "VALUE_CMAP", "WALL_COLOR",
    "CellTable", "CurvesView", "Drawn", "PolicyView", "TriangleTable",
    "bandit_distributions", "cell_polygon", "describe", "grid_policy",
    "grid_q_values", "grid_values", "is_cell", "learning_curves", "named_values", "new_figure",
    "no_answer", "q_dict", "row_positions", "show", "to_png",
]  # fmt: skip
