"""The printed tables and static figures of notebooks 05 and 06, Q-learning: grids as text
(:func:`value_text`, :func:`policy_text`), one Q-learning update written out with its numbers
(:func:`q_update_lines`), greedy paths (:func:`greedy_path`, :func:`path_text`), the cliff
(:func:`cliff_figure`, Sutton & Barto Figure 6.4) and the swamp's costs (:func:`cost_q_figure`).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from .. import plots
from .._validate import check_alpha, check_gamma, check_int
from ..control import ControlResult
from ..control_batch import q_learning_from_batch
from ..envs import GridWorld
from ..experience import num, operand
from ..mdp import TabularMDP
from ._common import ARROWS, CELL_NAMES, grid_cells, lookup, values_text

__all__ = ["cliff_figure", "cost_q_figure", "greedy_path", "path_text"]
__all__ += ["policy_text", "q_update_lines", "value_text"]


# ----------------------------------------------------------------------------- text
def value_text(env: GridWorld, values: Mapping[Hashable, float], fmt: str = "{:+.3f}") -> str:
    """A grid world's values as text, top row first (as on the slides); walls ``#``, cells
    without a value ``-``. ``values``: ``{state: number}`` (e.g. ``result.values()``)."""
    return values_text(env, lambda _cell, label: lookup(values, label), fmt)


def policy_text(env: GridWorld, policy: Mapping[Hashable, Any], width: int = 3) -> str:
    """A policy ``{state: action or tuple of tied actions}`` as arrows ``^ v > <`` (exit ``*``)
    on the grid, top row first; walls ``#``, cliff ``C``, goal ``G``, swamp ``W``; ``?`` where
    every action is tied (more than two: no preference yet, e.g. a cell never visited)."""

    def text(_cell, tok, label):
        if tok in ("#", "C", "G", "W") or label is None:
            return tok.center(width)
        acts = policy.get(label, ())
        acts = (acts,) if isinstance(acts, str) else tuple(acts)
        if len(acts) > 2 and len(acts) == len(env.mdp.actions_in(label)):
            return "?".center(width)  # every action tied: no preference yet
        return ("".join(ARROWS.get(a, "?") for a in acts) or ".").center(width)

    return "\n".join(" ".join(row) for row in grid_cells(env, text))


def q_update_lines(
    mdp: TabularMDP,
    transitions: Sequence[tuple],
    alpha: float,
    gamma: float,
    Q0: np.ndarray | float = 0.0,
) -> tuple[list[str], np.ndarray]:
    """Each Q-learning update of ``transitions`` ``(s, a, s', r)`` written out with its numbers
    (deck 000 "Q-learning (one episode of)")::

        sample = R + gamma max_a Q(S', a);   Q(S, A) <- Q(S, A) + alpha (sample - Q(S, A))

    The updates are computed one at a time by :func:`rlnotes.control_batch.q_learning_from_batch`
    (the legal actions and terminal states of ``mdp``; ``max_a`` runs over the legal actions
    of ``S'``, and a terminal ``S'`` has no actions: ``sample = R``). Returns the lines and
    ``Q`` ``(S, A)`` after the last update.
    """
    alpha, gamma = check_alpha(alpha), check_gamma(gamma)
    Q = np.where(mdp.available, Q0, -np.inf).astype(float)
    terminals = [s for s, t in zip(mdp.states, mdp.terminal, strict=True) if t]
    model = {"states": mdp.states, "actions": mdp.actions, "terminal_states": terminals,
             "available": mdp.available}  # fmt: skip
    lines = []
    for s, a, s2, r in transitions:
        i, j, k = mdp.index(s), mdp.action_index(a), mdp.index(s2)
        old = float(Q[i, j])
        boot = 0.0 if mdp.terminal[k] else float(Q[k, mdp.available[k]].max())
        sample = r + gamma * boot
        if mdp.terminal[k]:
            lines.append(f"{s}, {a}, {s2}, {num(r)}:  {s2} is terminal: sample = R = {num(r)}")
        else:
            lines.append(f"{s}, {a}, {s2}, {num(r)}:  sample = R + γ max_a Q({s2}, a) = "
                         f"{num(r)} + {num(gamma)} · {operand(boot)} = {num(sample)}")  # fmt: skip
        Q = q_learning_from_batch([(s, a, s2, r)], alpha, gamma, Q0=Q, **model).Q
        lines.append(f"    Q({s}, {a}) <- {num(old)} + {num(alpha)} · ({num(sample)} - "
                     f"{operand(old)}) = {num(round(float(Q[i, j]), 6))}")  # fmt: skip
    return lines, Q


# ----------------------------------------------------------------------------- greedy paths
def greedy_path(
    mdp: TabularMDP, Q: np.ndarray, start: Hashable | None = None, max_steps: int = 200
) -> tuple[list, list, float]:
    """Follow ``argmax_a Q(s, a)`` from ``start`` (default: the start state) through the most
    likely successor of each step, until a terminal state or ``max_steps``.

    For a deterministic world (the cliff, noise 0) this is the path the greedy policy walks.
    Ties go to the first legal action in ``mdp.actions`` order. Returns ``(states, actions,
    total reward)``; ``states`` has one more entry than ``actions``.
    """
    Q = np.asarray(Q, dtype=float)
    max_steps = check_int("max_steps", max_steps, 1)
    s = int(np.argmax(mdp.start)) if start is None else mdp.index(start)
    states, actions, total = [mdp.states[s]], [], 0.0
    for _ in range(max_steps):
        if mdp.terminal[s] or not mdp.available[s].any():
            break
        a = int(np.argmax(np.where(mdp.available[s], Q[s], -np.inf)))
        s2 = int(np.argmax(mdp.P[s, a]))
        total += float(mdp.R[s, a, s2])
        actions.append(mdp.actions[a])
        states.append(mdp.states[s2])
        s = s2
    return states, actions, total


def path_text(states: Sequence, actions: Sequence) -> str:
    """A path as ``s0 -a0-> s1 -a1-> ...`` (the slides' arrows, one line)."""
    return " ".join([str(states[0]), *(f"-{a}-> {s}" for a, s in zip(actions, states[1:]))])


#: The cliff figure's margins and gaps (fractions of the figure; gaps of the mean panel).
_CLIFF_PLACES = {"left": 0.071, "right": 0.976, "bottom": 0.111, "top": 0.945, "wspace": 0.071,
                 "hspace": 0.15}  # fmt: skip
#: Where the swamp's Q-triangles and their colour bar sit (left, bottom, width, height).
_COST_PLACES = ((0.023, 0.127, 0.858, 0.815), (0.907, 0.145, 0.025, 0.78))

#: A light box behind a label drawn over lines or coloured cells.
_LABEL_BOX = {"boxstyle": "round,pad=0.15", "facecolor": "white", "alpha": 0.85, "lw": 0}
_CENTER = {"ha": "center", "va": "center"}


def cliff_figure(env: GridWorld, results: Mapping[str, ControlResult], smooth: int = 10):
    """Sutton & Barto, Figure 6.4 and Example 6.6: the learning curves (return per episode,
    mean over runs ± standard error, smoothed over ``smooth`` episodes) and, for each method,
    the path of the greedy policy of ``Q`` averaged over the runs (with its return). Returns
    the Figure."""
    fig = Figure(figsize=(13, 5.4))  # laid out by hand: as the constrained layout put it
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(len(results), 2, width_ratios=[0.39, 0.484], **_CLIFF_PLACES)
    xlabel = f"episode (mean of {next(iter(results.values())).runs} runs, smoothed over {smooth})"
    plots.learning_curves(fig.add_subplot(grid[:, 0]),
                          {label: r.returns for label, r in results.items()}, band="sem",
                          smooth=smooth, ylim=(-100, 0), xlabel=xlabel,
                          title="return per episode")  # fmt: skip
    cells = {s: () for s in env.mdp.states if plots.is_cell(s)}
    cliff_x = [c[0] for c in env.cliffs]
    for row, (label, res) in enumerate(results.items()):
        ax = fig.add_subplot(grid[row, 1])
        color = plots.LINE_COLORS[row % len(plots.LINE_COLORS)]
        states, actions, total = greedy_path(env.mdp, res.Q_mean)
        plots.grid_policy(ax, cells, env.cliffs, layout_shape=(env.width, env.height))
        xy = np.array([env.cell_of(s) for s in states if env.cell_of(s) is not None], float)
        ax.plot(xy[:-1, 0], xy[:-1, 1], color=color, lw=3.5, solid_capstyle="round", zorder=5)
        arrow = {"arrowstyle": "-|>", "color": color, "lw": 3.5, "mutation_scale": 22}
        ax.annotate("", xy=xy[-1], xytext=xy[-2], zorder=5, arrowprops=arrow)
        title = f"{label}: greedy path, {len(actions)} steps, return {total:+.0f}"
        ax.set_title(title, fontsize=plots.FONT_SIZE)
        ax.text((min(cliff_x) + max(cliff_x)) / 2, 1, "the cliff (−100)", color="white",
                fontsize=plots.FONT_SIZE, **_CENTER)  # fmt: skip
        for (x, y), name in ((env.cell_of(states[0]), "S"), (env.cell_of(states[-1]), "G")):
            ax.text(x, y, name, fontsize=plots.TITLE_SIZE, fontweight="bold", zorder=6,
                    bbox=_LABEL_BOX, **_CENTER)  # fmt: skip
        ax.set_xticks([])
        ax.set_yticks([])
    return fig


def _mark_cells(ax, env: GridWorld) -> None:
    """The goal named in its cell; swamp cells hatched and the start outlined, both in a
    legend below (a name inside a Q-cell would cover one of its four numbers)."""
    hatch = {"fill": False, "hatch": "///", "edgecolor": "#555555", "lw": 0, "zorder": 2}
    start = {"fill": False, "edgecolor": "black", "lw": 4, "zorder": 5}
    handles = {}
    for (x, y), tok in env.layout_cells.items():
        if tok == "G":  # a terminal cell has no actions: its name in the middle
            ax.text(x, y, "goal", fontsize=plots.LABEL_SIZE, **_CENTER)
        elif tok in ("W", "S"):
            style = hatch if tok == "W" else start
            ax.add_patch(Rectangle((x - 0.47, y - 0.47), 0.94, 0.94, **style))
            handles[CELL_NAMES[tok]] = Rectangle((0, 0), 1, 1, **style)
    if handles:
        ax.legend(handles.values(), handles.keys(), loc="upper center", ncols=len(handles),
                  bbox_to_anchor=(0.5, -0.06), frameon=False, fontsize=plots.FONT_SIZE)  # fmt: skip


def cost_q_figure(env: GridWorld, Q: np.ndarray, title: str, vmax: float | None = None):
    """``Q(s, a)`` of a cost world (the swamp) drawn as **costs** (``-Q``), four triangles per
    cell, the smallest cost of each cell bold (min); the start, goal and swamp cells named in
    a corner. Returns the view (``plots.show(view)`` displays it)."""
    # numbers stay >= 12 pt when a notebook shrinks it; laid out by hand (_COST_PLACES)
    _, ax = plots.new_figure((9.5, 6.0), layout=None)
    view = plots.grid_q_values(ax, plots.q_dict(env.mdp, Q), env.walls,
                               layout_shape=(env.width, env.height), fmt="{:.1f}",
                               cost=env.mdp.convention == "cost", vmin=0.0, vmax=vmax,
                               title=title)  # fmt: skip
    _mark_cells(view.ax, env)
    for axes, place in zip(view.figure.axes, _COST_PLACES):  # the Q-triangles, the colour bar
        axes.set_position(place)
    return view
