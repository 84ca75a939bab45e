"""Text tables of counts or estimates, and the message drawn where there is no answer."""

from __future__ import annotations

import textwrap
from collections.abc import Iterable, Sequence
from typing import Any

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.text import Text

from ._base import Drawn, _axes
from ._style import FONT_SIZE, LABEL_SIZE, _format, _set_title

__all__ = ["TableView", "no_answer", "table"]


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
