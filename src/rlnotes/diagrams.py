"""Diagrams of the decks drawn with matplotlib (no data, no learning): boxes, arrows, trees.

Each function returns a figure made without pyplot (show it with :func:`rlnotes.plots.show`).
The agent-environment loop and the goal-directed system are a :class:`matplotlib.figure.Figure`
that keeps what it drew as attributes a test can read (``fig.boxes``: label -> centre,
``fig.arrows``: ``(from, to, label)``); the backup tree is a :class:`Diagram`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import FancyBboxPatch

from .plots import FONT_SIZE, new_figure

__all__ = ["Diagram", "agent_environment_loop", "backup_tree", "goal_directed_system"]

BOX = {"boxstyle": "round,pad=0.02,rounding_size=0.08", "linewidth": 2}
ARROW = {"arrowstyle": "-|>", "linewidth": 2, "color": "black", "mutation_scale": 22,
         "shrinkA": 0, "shrinkB": 0}  # fmt: skip


# ----------------------------------------------------------------------------- notebook 00
def _box(ax, fig: Figure, label: str, xy: tuple[float, float], size=(2.6, 1.0), color="#dbe9f6"):
    (x, y), (w, h) = xy, size
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, facecolor=color, **BOX))
    ax.text(x, y, label, ha="center", va="center", fontsize=FONT_SIZE + 2, weight="bold")
    fig.boxes[label] = (x, y)


def _arrow(ax, fig: Figure, path: list, label: str, ends: tuple[str, str], text_at, **text_kw):
    """A polyline arrow through ``path`` (corners), its label at ``text_at``."""
    for a, b in zip(path[:-2], path[1:-1]):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="black", linewidth=2)
    ax.annotate("", xy=path[-1], xytext=path[-2], arrowprops=ARROW)
    ax.text(*text_at, label, fontsize=FONT_SIZE, **text_kw)
    fig.arrows.append((ends[0], ends[1], label))


def _canvas(figsize, xlim, ylim) -> tuple[Figure, object]:
    fig, ax = new_figure(figsize)
    ax.set(xlim=xlim, ylim=ylim, aspect="equal")
    ax.axis("off")
    fig.boxes, fig.arrows = {}, []
    return fig, ax


def agent_environment_loop() -> Figure:
    """Sutton & Barto's Fig. 3.1: the agent sends action ``A_t`` to the environment, which
    answers with reward ``R_{t+1}`` and state ``S_{t+1}``; the dashed line is the step from
    ``t + 1`` back to ``t`` (the agent then sees ``S_t``, ``R_t``)."""
    fig, ax = _canvas((8.5, 4.6), (-1.6, 10.6), (0, 6))
    _box(ax, fig, "Agent", (5, 5))
    _box(ax, fig, "Environment", (5, 1), size=(3.4, 1.0), color="#e6f2e1")
    for path, label, ends, text_at, ha in (
        ([(6.3, 5), (9, 5), (9, 1), (6.7, 1)], "action\n$A_t$", ("Agent", "Environment"),
         (9.2, 3), "left"),
        ([(3.3, 0.85), (0.6, 0.85), (0.6, 5.1), (3.7, 5.1)], "state\n$S_t$",
         ("Environment", "Agent"), (-0.4, 3), "right"),
        ([(3.3, 1.2), (1.2, 1.2), (1.2, 4.8), (3.7, 4.8)], "reward\n$R_t$",
         ("Environment", "Agent"), (1.4, 3), "left"),
    ):  # fmt: skip
        _arrow(ax, fig, path, label, ends, text_at, va="center", ha=ha)
    ax.plot([0.2, 1.8], [1.9, 1.9], color="gray", linestyle="--", linewidth=1.5)
    ax.text(1.9, 1.9, "$S_{t+1}$, $R_{t+1}$", fontsize=FONT_SIZE - 2, va="center", color="gray")
    ax.set_title("The agent-environment loop (Sutton & Barto, Fig. 3.1)", fontsize=FONT_SIZE)
    return fig


def goal_directed_system() -> Figure:
    """Deck 000's "A simple goal-directed system": a goal is compared with what the sensor
    reports; the difference drives the effector, which acts on the environment; the sensor
    measures the environment again (a feedback loop)."""
    fig, ax = _canvas((9.5, 4.6), (0.5, 13), (0, 6.2))
    _box(ax, fig, "compare", (3, 4.6), size=(2.4, 1.0))
    _box(ax, fig, "act", (9, 4.6), size=(2.0, 1.0))
    _box(ax, fig, "environment", (9, 1.2), size=(3.2, 1.0), color="#e6f2e1")
    _box(ax, fig, "sense", (3, 1.2), size=(2.2, 1.0))
    ax.text(3, 5.85, "goal", ha="center", fontsize=FONT_SIZE, weight="bold")
    for path, label, ends, text_at, ha in (
        ([(3, 5.7), (3, 5.1)], "", ("goal", "compare"), (3, 5.4), "left"),
        ([(4.2, 4.6), (8.0, 4.6)], "difference", ("compare", "act"), (6.1, 4.8), "center"),
        ([(9, 4.1), (9, 1.7)], "action", ("act", "environment"), (9.2, 2.9), "left"),
        ([(7.4, 1.2), (4.1, 1.2)], "state", ("environment", "sense"), (5.75, 1.4), "center"),
        ([(3, 1.7), (3, 4.1)], "perception", ("sense", "compare"), (3.2, 2.9), "left"),
        ([(11.6, 2.4), (10.4, 1.75)], "", ("disturbances", "environment"), (11.6, 2.4), "left"),
    ):  # fmt: skip
        _arrow(ax, fig, path, label, ends, text_at, ha=ha)
    ax.text(11.6, 2.55, "disturbances", fontsize=FONT_SIZE - 2, color="gray", ha="center")
    ax.set_title("A simple goal-directed system (feedback)", fontsize=FONT_SIZE)
    return fig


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


#: The rows of the backup tree, top to bottom, and what happens at each.
_TREE_TEXT = {
    "s": "s: the agent picks an action a",
    "(s, a)": "(s, a): the world picks s' with p(s' | s, a)",
    "s'": "s': reward r(s, a, s'), the next state",
    "(s', a')": "(s', a'): the next Q-values, max_a' Q(s', a')",
}


def _tree_edges(ax: Axes, levels: dict, on: dict) -> None:
    """Each node to its children; an edge of the sampled branch ``on`` thick and red."""
    names = list(levels)
    for upper, lower in zip(names, names[1:], strict=False):
        per = len(levels[lower]) // len(levels[upper])
        for i, (x0, y0) in enumerate(levels[upper]):
            for k in range(i * per, (i + 1) * per):
                x1, y1 = levels[lower][k]
                hit = i in on.get(upper, ()) and k in on.get(lower, ())
                color, lw = (_SAMPLE, 3.5) if hit else ("0.65", 1.5)
                ax.plot([x0, x1], [y0, y1], color=color, lw=lw, zorder=1)


def _tree_nodes(ax: Axes, levels: dict, on: dict) -> None:
    """States as blue triangles (max nodes), pairs as orange circles (chance nodes); a node of
    the sampled branch ``on`` ringed in red; each row's text on the right."""
    for name, points in levels.items():
        xs, ys = zip(*points, strict=True)
        state = name in ("s", "s'")
        edges = [_SAMPLE if k in on.get(name, ()) else "white" for k in range(len(points))]
        ax.scatter(xs, ys, s=420 if state else 200, marker="^" if state else "o", zorder=2,
                   c=_STATE if state else _CHANCE, edgecolors=edges, linewidths=2.5)  # fmt: skip
    for name, points in levels.items():
        ax.text(4.2, points[0][1], _TREE_TEXT[name], va="center", ha="left", fontsize=FONT_SIZE)


def backup_tree(sample: bool = False, ax: Axes | None = None) -> Diagram:
    """The ``(s) - (s, a) - (s') - (s', a')`` tree of the V / Q-value iteration reminder.

    Deck 000, "Reminder: V, Q-value iteration for MDPs" (note: "Draw the (s)-(s,a)-(s')-(s',a')
    tree"). Two actions per state, two outcomes per action. Q-value iteration backs up
    ``Q(s, a) = sum_s' p(s' | s, a) [r + gamma max_a' Q(s', a')]`` over *every* branch below
    ``(s, a)``; with ``sample=True`` the one branch a Q-learning step sees is drawn in red:
    the action the agent took, the one ``s'`` the environment chose, and the max over that
    ``s'``'s ``(s', a')``.
    """
    fig, ax = new_figure((11, 4.6)) if ax is None else (ax.figure, ax)
    levels = {
        "s": [(0.0, 3.0)],
        "(s, a)": [(x, 2.0) for x in _spread(2, 4.0)],
        "s'": [(x, 1.0) for x in _spread(4, 6.0)],
        "(s', a')": [(x, 0.0) for x in _spread(8, 7.0)],
    }
    on = {"s": {0}, "(s, a)": {1}, "s'": {2}, "(s', a')": {4, 5}} if sample else {}
    _tree_edges(ax, levels, on)
    _tree_nodes(ax, levels, on)
    if sample:
        ax.set_title("red: what one Q-learning step sees (the action taken, one sampled s')",
                     color=_SAMPLE, fontsize=FONT_SIZE, loc="left")  # fmt: skip
    ax.set(xlim=(-3.8, 11.5), ylim=(-0.4, 3.4))
    ax.axis("off")
    return Diagram(fig, ax, levels, [_TREE_TEXT[name] for name in levels])


# ------------------------------------------------------------------ end of notebooks 04-05
