"""The message drawn where there is no answer (extreme settings of a live figure)."""

from __future__ import annotations

import textwrap
from collections.abc import Iterable

from matplotlib.axes import Axes
from matplotlib.text import Text

from ._base import Drawn, _axes
from ._style import LABEL_SIZE

__all__ = ["no_answer"]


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
