"""Drawn diagrams of the decks (no data, no learning): matplotlib figures made without pyplot.

Each function returns a :class:`Diagram` (``fig``, ``ax`` and the positions it drew), shown in
a notebook with :func:`rlnotes.plots.show`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .plots import FONT_SIZE, new_figure

__all__ = ["Diagram", "backup_tree"]


@dataclass
class Diagram:
    """A drawn diagram: ``fig``, ``ax``, and ``nodes`` ``{level: [(x, y), ...]}``."""

    fig: Figure
    ax: Axes
    nodes: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    labels: list[str] = field(default_factory=list)


# ------------------------------------------------------------------ notebooks 04-05 (nb-b)
_STATE = "#4c72b0"  # states: blue triangles (max nodes)
_CHANCE = "#dd8452"  # (state, action) pairs: orange circles (chance nodes)
_SAMPLE = "#c44e52"  # the one sampled branch of Q-learning


def _spread(n: int, width: float) -> list[float]:
    """``n`` x positions spread evenly over ``[-width / 2, width / 2]``."""
    if n == 1:
        return [0.0]
    return [-width / 2 + i * width / (n - 1) for i in range(n)]


def backup_tree(sample: bool = False, ax: Axes | None = None) -> Diagram:
    """The ``(s) - (s, a) - (s') - (s', a')`` tree of the V / Q-value iteration reminder.

    Deck 000, "Reminder: V, Q-value iteration for MDPs" (note: "Draw the (s)-(s,a)-(s')-(s',a')
    tree"). Two actions per state, two outcomes per action. Q-value iteration backs up
    ``Q(s, a) = sum_s' p(s' | s, a) [r + gamma max_a' Q(s', a')]`` over *every* branch below
    ``(s, a)``; with ``sample=True`` the one branch a Q-learning step sees is drawn in red:
    the action the agent took, the one ``s'`` the environment chose, and the max over that
    ``s'``'s ``(s', a')``.
    """
    if ax is None:
        fig, ax = new_figure((11, 4.6))
    else:
        fig = ax.figure
    levels = {
        "s": [(0.0, 3.0)],
        "(s, a)": [(x, 2.0) for x in _spread(2, 4.0)],
        "s'": [(x, 1.0) for x in _spread(4, 6.0)],
        "(s', a')": [(x, 0.0) for x in _spread(8, 7.0)],
    }
    on = {"s": {0}, "(s, a)": {1}, "s'": {2}, "(s', a')": {4, 5}} if sample else {}
    names = list(levels)
    for upper, lower in zip(names, names[1:], strict=False):
        per = len(levels[lower]) // len(levels[upper])
        for i, (x0, y0) in enumerate(levels[upper]):
            for j in range(per):
                k = i * per + j
                x1, y1 = levels[lower][k]
                hit = i in on.get(upper, ()) and k in on.get(lower, ())
                color, lw = (_SAMPLE, 3.5) if hit else ("0.65", 1.5)
                ax.plot([x0, x1], [y0, y1], color=color, lw=lw, zorder=1)
    for name, points in levels.items():
        xs, ys = zip(*points, strict=True)
        state = name in ("s", "s'")
        edges = [_SAMPLE if k in on.get(name, ()) else "white" for k in range(len(points))]
        ax.scatter(
            xs,
            ys,
            s=420 if state else 200,
            marker="^" if state else "o",
            c=_STATE if state else _CHANCE,
            edgecolors=edges,
            linewidths=2.5,
            zorder=2,
        )
    text = {
        "s": "s: the agent picks an action a",
        "(s, a)": "(s, a): the world picks s' with p(s' | s, a)",
        "s'": "s': reward r(s, a, s'), the next state",
        "(s', a')": "(s', a'): the next Q-values, max_a' Q(s', a')",
    }
    labels = [text[name] for name in levels]
    for name, points in levels.items():
        ax.text(4.2, points[0][1], text[name], va="center", ha="left", fontsize=FONT_SIZE)
    if sample:
        ax.set_title(
            "red: what one Q-learning step sees (the action taken, one sampled s')",
            color=_SAMPLE,
            fontsize=FONT_SIZE,
            loc="left",
        )
    ax.set_xlim(-3.8, 11.5)
    ax.set_ylim(-0.4, 3.4)
    ax.axis("off")
    return Diagram(fig, ax, levels, labels)


# ------------------------------------------------------------------ end of notebooks 04-05
