"""Step through it live (issue #13): the slides' updates one click at a time.

* :func:`td_step_demo` (notebook 04): TD(0) on deck 000's A-E example ("B, east, C, -2" then
  "C, east, D, -2", alpha = 0.5, gamma = 1, V(D) = 8 before), from the per-update trace of
  :func:`rlnotes.td.td0_evaluate`.
* :func:`q_step_demo` (notebook 05): one Q-learning episode on the 4x3 grid, from a list of
  update records with the fields ``s, a, r, s_next, old, sample, new`` (what
  ``rlnotes.control.q_learning(..., trace=True).trace`` gives).

Each is a :class:`rlnotes.widgets.Stepper`: Step applies the next update, Reset goes back; the
figure marks the value that changed and writes the update out (old value, sample, new value).
"""

from __future__ import annotations

from collections.abc import Sequence
from types import SimpleNamespace
from typing import Any

import numpy as np
from matplotlib.patches import Polygon

from .. import plots, widgets
from .._validate import check_alpha, check_gamma
from ..control import q_learning
from ..envs import GridWorld, aima_4x3
from ..experience import num, operand
from ..plots._stamp import stamp_line
from ..td import TDResult, td0_evaluate

__all__ = ["q_episode_trace", "q_step_demo", "td_step_demo"]

#: Deck 000's TD example on the A-E cross: two transitions, V(D) = 8 before (reward, max).
TD_EXAMPLE = "B, east, C, -2\nC, east, D, -2"
TD_EXAMPLE_V0 = {"A": 0.0, "B": 0.0, "C": 0.0, "D": 8.0, "E": 0.0}

MARK_COLOR = plots.OKABE_ITO["orange"]


def _marked_stepper(view, values: list, corners, headline, explain, stamp: bool, **options):
    """A :class:`rlnotes.widgets.Stepper` over ``len(values) - 1`` updates: ``view(ax,
    values[k])`` draws the values after ``k`` updates (a view with ``update(values, title=)``),
    the part update ``i`` changed (``corners(i)``) outlined, ``headline(k)`` the title (drawn
    from cached words with ``stamp``), ``explain(i)`` update ``i`` written out."""

    def draw(ax, k):
        shown = view(ax, values[k])
        mark = Polygon(corners(0), closed=True, fill=False, edgecolor=MARK_COLOR, lw=5, zorder=6)
        mark.set_visible(False)
        ax.add_patch(mark)
        title = ax.set_title(headline(k), fontsize=plots.TITLE_SIZE)
        if stamp:
            stamp_line(title)  # changed words only

        def update(k):
            if k:
                mark.set_xy(corners(k - 1))
            mark.set_visible(k > 0)
            return [*shown.update(values[k], title=headline(k)), mark]

        return update

    return widgets.stepper(draw, len(values) - 1, explain, **options)


# ----------------------------------------------------------------------------- TD(0)
def td_explain(res: TDResult, i: int) -> str:
    """Update ``i`` of a TD(0) trace with its numbers: old value, sample, new value."""
    st = res.trace[i]
    if st.done:
        sample = f"sample = R = {num(st.r)}"
    else:
        sample = (
            f"sample = R + γ V({st.s_next}) = {num(st.r)} + {num(res.gamma)} · "
            f"{operand(st.v_next)} = {num(st.sample)}"
        )
    return (
        f"{st.s}, {st.a}, {st.s_next}, {num(st.r)}: old V({st.s}) = {num(st.old)}; {sample}; "
        f"new V({st.s}) = {num(st.old)} + {num(res.alpha)} ({num(st.sample)} − {operand(st.old)}) "
        f"= {num(st.new)}"
    )


def td_step_demo(
    experience: Any = TD_EXAMPLE,
    alpha: float = 0.5,
    gamma: float = 1.0,
    V0: Any = None,
    positions: dict | None = None,
) -> widgets.Stepper:
    """TD(0), ``V(S) <- V(S) + α [R + γ V(S') − V(S)]``, one update per click on the A-E
    cross (deck 000, "TD learning example"): the values after ``k`` updates, the state just
    updated outlined, the update written out above the figure and below it."""
    res = td0_evaluate(experience, alpha, gamma, V0=TD_EXAMPLE_V0 if V0 is None else V0)
    positions = dict(plots.CROSS_POSITIONS if positions is None else positions)
    values = [res.values_at(k) for k in range(len(res.trace) + 1)]
    lim = max(1.0, *(abs(v) for V in values for v in V.values()))

    def headline(k: int) -> str:
        if k == 0:
            return f"before the first update (α = {num(res.alpha)}, γ = {num(res.gamma)})"
        return (
            f"update {k} of {len(res.trace)}: V({res.trace[k - 1].s}) = {num(res.trace[k - 1].new)}"
        )

    return _marked_stepper(
        lambda ax, V: plots.named_values(ax, V, positions, vmin=-lim, vmax=lim, fmt="{:+.1f}"),
        values,
        lambda i: plots.cell_polygon(positions[res.trace[i].s], half=0.47),
        headline,
        lambda i: td_explain(res, i),
        stamp=False,
        figsize=(6.5, 5.2),
        title="TD(0): V(S) ← V(S) + α [R + γ V(S') − V(S)]",
    )


# ----------------------------------------------------------------------------- Q-learning


def q_episode_trace(
    env: GridWorld,
    alpha: float,
    gamma: float,
    epsilon: float,
    rng: int = 0,
    max_steps: int = 100,
) -> list:
    """One Q-learning episode from ``Q = 0``, every update as a record (``s, a, r, s_next,
    old, sample, new``): the trace of :func:`rlnotes.control.q_learning` itself."""
    return q_learning(env, 1, alpha, gamma, epsilon, rng=rng, max_steps=max_steps, trace=True).trace


def q_explain(step: Any, alpha: float, gamma: float, terminal: bool) -> str:
    """One Q-learning update record written out: old value, sample (the target), new value."""
    s, a = step.s, step.a
    old, sample, new = (num(round(x, 6)) for x in (step.old, step.sample, step.new))
    minus_old = operand(round(step.old, 6))
    if terminal:
        target = f"{step.s_next} is terminal: sample = r = {num(step.r)}"
    else:
        boot = (step.sample - step.r) / gamma if gamma else 0.0
        target = (
            f"sample = r + γ max Q({step.s_next}, ·) = {num(step.r)} + {num(gamma)} · "
            f"{operand(round(boot, 6))} = {sample}"
        )
    return (
        f"{s}, {a}, {step.s_next}, {num(step.r)}: old Q({s}, {a}) = {old}; {target}; "
        f"new Q = {old} + {num(alpha)} ({sample} − {minus_old}) = {new}"
    )


def _q_tables(env: GridWorld, steps: Sequence[Any]) -> list[dict]:
    """``{(s, a): q}`` after each number of updates (0 .. len(steps)), legal actions only."""
    table = plots.q_dict(env.mdp, np.zeros((env.mdp.n_states, env.mdp.n_actions)), display=False)
    out = [dict(table)]
    for st in steps:
        table[(st.s, st.a)] = float(st.new)
        out.append(dict(table))
    return out


def q_step_demo(
    env: GridWorld | None = None,
    steps: Sequence[Any] | None = None,
    *,
    alpha: float = 0.5,
    gamma: float = 0.9,
    epsilon: float = 0.3,
    rng: int = 0,
) -> widgets.Stepper:
    """Q-learning, ``Q(S, A) <- Q(S, A) + α (sample − Q(S, A))``, one update per click: one
    episode on the 4x3 grid (living reward −0.04) from ``Q = 0``. ``steps``: the update
    records (fields ``s, a, r, s_next, old, sample, new``), default one episode of
    :func:`q_episode_trace` (the learner's own ``trace``). The Q-triangles after ``k``
    updates, the triangle just updated outlined, each update written out with its numbers."""
    env = aima_4x3() if env is None else env
    alpha, gamma = check_alpha(alpha), check_gamma(gamma)
    steps = list(q_episode_trace(env, alpha, gamma, epsilon, rng) if steps is None else steps)
    if not steps:
        raise ValueError("steps must hold at least one update, got none")
    terminal = {s for s, t in zip(env.mdp.states, env.mdp.terminal, strict=True) if t}
    lim = max(1.0, float(np.abs(env.mdp.R).max()))

    def headline(k: int) -> str:
        if k == 0:
            return f"Q = 0 before the episode (α = {num(alpha)}, γ = {num(gamma)})"
        st = steps[k - 1]
        return f"update {k} of {len(steps)}: Q({st.s}, {st.a}) = {num(round(st.new, 4))}"

    def view(ax, table):
        q_view = plots.grid_q_values(ax, table, env.walls, vmin=-lim, vmax=lim, fmt="{:.2f}",
                                     colorbar=False)  # fmt: skip
        labels = [ax.text(x, y - 0.3, f"exit {reward:+g}", ha="center", va="center",
                          fontsize=plots.FONT_SIZE, color="0.2", zorder=7)
                  for (x, y), reward in env.exits.items()]  # fmt: skip

        def update(values, title):  # the labels go over their (redrawn) exit squares again
            return [*q_view.update(values, title=title), *labels]

        return SimpleNamespace(update=update)

    return _marked_stepper(
        view,
        _q_tables(env, steps),
        lambda i: plots.cell_polygon(env.cell_of(steps[i].s), steps[i].a, half=0.47),
        headline,
        lambda i: q_explain(steps[i], alpha, gamma, steps[i].s_next in terminal),
        stamp=True,
        figsize=(8.0, 5.6),
        title="Q-learning: sample = r + γ max_a' Q(s', a');  "
        "Q(s, a) ← Q(s, a) + α (sample − Q(s, a))",
    )
