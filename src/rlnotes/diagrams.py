"""Diagrams of the decks drawn with matplotlib (no data, no learning): boxes, arrows, trees.

Each function returns a :class:`matplotlib.figure.Figure` made without pyplot (show it with
:func:`rlnotes.plots.show`). The figure keeps what it drew as attributes a test can read:
``fig.boxes`` (label -> centre), ``fig.arrows`` (list of ``(from, to, label)``), and for the
tree ``fig.nodes`` (``[(kind, level, x)]``, ``kind`` ``"state"`` or ``"action"``).
"""

from __future__ import annotations

from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyBboxPatch

from ._validate import check_int
from .plots import new_figure

__all__ = ["agent_environment_loop", "backup_tree", "goal_directed_system"]

FONT = 14
BOX = {"boxstyle": "round,pad=0.02,rounding_size=0.08", "linewidth": 2}


# ----------------------------------------------------------------------------- notebook 00
def _box(ax, fig: Figure, label: str, xy: tuple[float, float], size=(2.6, 1.0), color="#dbe9f6"):
    (x, y), (w, h) = xy, size
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, facecolor=color, **BOX))
    ax.text(x, y, label, ha="center", va="center", fontsize=FONT + 2, weight="bold")
    fig.boxes[label] = (x, y)


def _arrow(
    ax,
    fig: Figure,
    path: list[tuple[float, float]],
    label: str,
    ends: tuple[str, str],
    text_at: tuple[float, float],
    **text_kw,
):
    """A polyline arrow through ``path`` (corners), its label at ``text_at``."""
    for a, b in zip(path[:-2], path[1:-1]):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="black", linewidth=2)
    ax.annotate(
        "",
        xy=path[-1],
        xytext=path[-2],
        arrowprops={
            "arrowstyle": "-|>",
            "linewidth": 2,
            "color": "black",
            "mutation_scale": 22,
            "shrinkA": 0,
            "shrinkB": 0,
        },
    )
    ax.text(*text_at, label, fontsize=FONT, **text_kw)
    fig.arrows.append((ends[0], ends[1], label))


def _canvas(figsize, xlim, ylim) -> tuple[Figure, object]:
    fig, ax = new_figure(figsize)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.axis("off")
    fig.boxes, fig.arrows, fig.nodes = {}, [], []
    return fig, ax


def agent_environment_loop() -> Figure:
    """Sutton & Barto's Fig. 3.1: the agent sends action ``A_t`` to the environment, which
    answers with reward ``R_{t+1}`` and state ``S_{t+1}``; the dashed line is the step from
    ``t + 1`` back to ``t`` (the agent then sees ``S_t``, ``R_t``)."""
    fig, ax = _canvas((8.5, 4.6), (-1.6, 10.6), (0, 6))
    _box(ax, fig, "Agent", (5, 5))
    _box(ax, fig, "Environment", (5, 1), size=(3.4, 1.0), color="#e6f2e1")
    _arrow(
        ax,
        fig,
        [(6.3, 5), (9, 5), (9, 1), (6.7, 1)],
        "action\n$A_t$",
        ("Agent", "Environment"),
        (9.2, 3),
        va="center",
    )
    _arrow(
        ax,
        fig,
        [(3.3, 0.85), (0.6, 0.85), (0.6, 5.1), (3.7, 5.1)],
        "state\n$S_t$",
        ("Environment", "Agent"),
        (-0.4, 3),
        va="center",
        ha="right",
    )
    _arrow(
        ax,
        fig,
        [(3.3, 1.2), (1.2, 1.2), (1.2, 4.8), (3.7, 4.8)],
        "reward\n$R_t$",
        ("Environment", "Agent"),
        (1.4, 3),
        va="center",
    )
    ax.plot([0.2, 1.8], [1.9, 1.9], color="gray", linestyle="--", linewidth=1.5)
    ax.text(1.9, 1.9, "$S_{t+1}$, $R_{t+1}$", fontsize=FONT - 2, va="center", color="gray")
    ax.set_title("The agent-environment loop (Sutton & Barto, Fig. 3.1)", fontsize=FONT)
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
    ax.text(3, 5.85, "goal", ha="center", fontsize=FONT, weight="bold")
    _arrow(ax, fig, [(3, 5.7), (3, 5.1)], "", ("goal", "compare"), (3, 5.4))
    _arrow(
        ax, fig, [(4.2, 4.6), (8.0, 4.6)], "difference", ("compare", "act"), (6.1, 4.8), ha="center"
    )
    _arrow(ax, fig, [(9, 4.1), (9, 1.7)], "action", ("act", "environment"), (9.2, 2.9))
    _arrow(
        ax,
        fig,
        [(7.4, 1.2), (4.1, 1.2)],
        "state",
        ("environment", "sense"),
        (5.75, 1.4),
        ha="center",
    )
    _arrow(ax, fig, [(3, 1.7), (3, 4.1)], "perception", ("sense", "compare"), (3.2, 2.9))
    _arrow(ax, fig, [(11.6, 2.4), (10.4, 1.75)], "", ("disturbances", "environment"), (11.6, 2.4))
    ax.text(11.6, 2.55, "disturbances", fontsize=FONT - 2, color="gray", ha="center")
    ax.set_title("A simple goal-directed system (feedback)", fontsize=FONT)
    return fig


def backup_tree(n_actions: int = 2, n_outcomes: int = 2) -> Figure:
    """The (s) - (s, a) - (s') - (s', a') tree of value / Q-value iteration (deck 000,
    "Reminder: V, Q-value iteration"): open circles are states, black dots actions.

    ``V_{k+1}(s) = max_a sum_s' p(s'|s,a) [r(s,a,s') + gamma V_k(s')]`` reads from the top:
    a max over the actions below ``s``, an expectation over the outcomes below ``(s, a)``; one
    level down, ``V_k(s') = max_a' Q_k(s', a')``. ``n_actions`` actions per state and
    ``n_outcomes`` next states per action (1 to 4 each)."""
    n_actions = check_int("n_actions", n_actions, 1, 4)
    n_outcomes = check_int("n_outcomes", n_outcomes, 1, 4)
    width = n_actions * n_outcomes
    fig, ax = _canvas((9, 5.6), (-0.8, width + 1.6), (-0.6, 4.8))
    ys = {0: 4.2, 1: 3.0, 2: 1.6, 3: 0.2}

    def node(kind: str, level: int, x: float) -> tuple[float, float]:
        y = ys[level]
        fill = "white" if kind == "state" else "black"
        ax.add_patch(
            Circle(
                (x, y),
                0.22 if kind == "state" else 0.1,
                facecolor=fill,
                edgecolor="black",
                linewidth=2,
                zorder=3,
            )
        )
        fig.nodes.append((kind, level, x))
        return x, y

    def edge(a, b):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="black", linewidth=1.5, zorder=1)

    centre = (width - 1) / 2
    root = node("state", 0, centre)
    for i in range(n_actions):
        xa = i * n_outcomes + (n_outcomes - 1) / 2
        sa = node("action", 1, xa)
        edge(root, sa)
        for j in range(n_outcomes):
            xs = i * n_outcomes + j
            s2 = node("state", 2, xs)
            edge(sa, s2)
            for dx in (-0.25, 0.25):
                edge(s2, node("action", 3, xs + dx))
    label = {"fontsize": FONT, "va": "center"}
    ax.text(centre + 0.4, ys[0], "$s$", **label)
    ax.text(width - 0.3, ys[1], "$(s, a)$: $\\sum_{s'} p(s'|s,a)\\,[\\,\\cdot\\,]$", **label)
    ax.text(width - 0.3, ys[2], "$s'$, reward $r(s,a,s')$ on the edge", **label)
    ax.text(width - 0.3, ys[3], "$(s', a')$: $\\max_{a'} Q_k(s', a')$", **label)
    ax.text(centre - 0.4, ys[0] + 0.1, "$\\max_a$", ha="right", **label)
    ax.set_title("one backup: max over actions, expectation over next states", fontsize=FONT)
    return fig
