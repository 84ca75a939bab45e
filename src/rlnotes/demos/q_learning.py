"""Live plots, figures and printed tables of notebook 05, Q-learning (deck 000 "Q-learning",
"How to explore?"; deck 001 "Q-learning: Learning off-policy", "Is this ... magic?").

* :func:`q_agent_demo` (sliders episodes, α, γ, ε): the Q-learning agent on the Berkeley
  BookGrid. Left: ``Q(s, a)`` of one run after ``k`` episodes as four triangles per cell (the
  best action bold); right: the greedy value of the start ``max_a Q(start, a)`` averaged over
  the runs, against ``V*(start)`` of Q-value iteration. Every episode's ``Q`` is recorded
  (``record_Q_every=1``), so the episodes slider only selects.
* :func:`exploration_demo` (sliders ε, k): learning curves on the CS188 DiscountGrid
  (:func:`discount_grid`) of ε-greedy, ε lowered to 0, and the exploration function
  ``f(u, n) = u + k / n``; how many runs found the far +10 exit.

Runs are cached per slider setting and use **fewer runs and episodes than the printed results**
of the notebook (``LIVE_RUNS`` runs x ``LIVE_EPISODES`` episodes). A move to an uncached value
of one slider computes a whole stretch of that slider's line at once (``LINE_AGENT`` /
``LINE_EXPLORATION`` grid values, most of them ahead in the direction of the move, the other
sliders fixed) in ONE batched call of the learner with per-run parameters
(:func:`agent_runs`, :func:`exploration_batch`); the next key presses along the slider are
cache hits that only redraw. Each setting's runs use their own fresh streams
``default_rng(rng).spawn(runs)``, so every result is bit for bit the one computed alone. Moving
back costs nothing (the PNG of each setting is kept, ``PNG_CACHE``).

Also the text and figure helpers of the notebook: :func:`q_update_lines` (one Q-learning update
written out with its numbers), :func:`value_text` / :func:`policy_text` (grids as text, top row
first), :func:`greedy_path` (follow ``argmax_a Q`` in a deterministic world),
:func:`cliff_figure` (Sutton & Barto, Example 6.6 / Figure 6.4), :func:`exploration_runs`.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import plots, widgets
from .._validate import check_alpha, check_epsilon, check_gamma, check_int
from ..control import ControlResult, q_learning
from ..envs import DISCOUNT_GRID, discount_grid
from ..mdp import PlanResult, q_value_iteration
from ..widgets import RunCache, moved_slider, slider_key, slider_window
from ._common import named_world, run_streams
from .exploration import (
    LINE_EXPLORATION,
    MAX_STEPS,
    PNG_CACHE,
    RUN_CACHE,
    exploration_batch,
    exploration_demo,
    exploration_runs,
    found_far_exit,
)
from .q_tables import (
    cliff_figure,
    cost_q_figure,
    greedy_path,
    max_q_error,
    path_text,
    policy_text,
    q_update_lines,
    value_text,
)
from .steps import q_step_demo

__all__ = [
    "q_step_demo",
    "DEMOS",
    "DISCOUNT_GRID",
    "LINE_AGENT",
    "LINE_EXPLORATION",
    "LIVE_EPISODES",
    "LIVE_RUNS",
    "MAX_STEPS",
    "agent_run",
    "agent_runs",
    "cliff_figure",
    "cost_q_figure",
    "discount_grid",
    "exploration_batch",
    "exploration_demo",
    "exploration_runs",
    "found_far_exit",
    "greedy_path",
    "max_q_error",
    "path_text",
    "planner",
    "policy_text",
    "q_agent_demo",
    "q_update_lines",
    "value_text",
]

BLUE = plots.OKABE_ITO["blue"]
RED = plots.OKABE_ITO["vermillion"]
GREEN = plots.OKABE_ITO["bluish green"]
ORANGE = plots.OKABE_ITO["orange"]

#: Runs x episodes of the live plots (the printed results use more).
LIVE_RUNS = 8
LIVE_EPISODES = 80
#: Slider values computed together when a move lands on an uncached value: the agent demo
#: (x LIVE_RUNS runs) and the exploration demo per slider (x its runs; the ε line has two
#: methods). Sized so that a miss stays well under the 200 ms redraw budget (~80 runs x 80
#: episodes, ~160 runs x 150 episodes: 70-90 ms of CPU on a quiet core).
LINE_AGENT = 10
_NAMES = {"book_grid": "BookGrid", "cross_grid": "A–E grid", "discount_grid": "DiscountGrid"}


def _split(res: ControlResult, j: int, runs: int, params: dict) -> ControlResult:
    """Setting ``j`` of a batched result (its runs ``j runs .. (j + 1) runs - 1``)."""
    sl = slice(j * runs, (j + 1) * runs)
    snaps = None if res.Q_snapshots is None else res.Q_snapshots[:, sl]
    return dataclasses.replace(
        res,
        Q=res.Q[sl],
        returns=res.returns[sl],
        lengths=res.lengths[sl],
        truncated=res.truncated[sl],
        visits=res.visits[sl],
        params={**res.params, "runs": runs, **params},
        Q_snapshots=snaps,
    )


@functools.lru_cache(maxsize=256)
def _planner(world: str, gamma: float) -> PlanResult:
    return q_value_iteration(named_world(world).mdp, gamma)


def planner(world: str, gamma: float) -> PlanResult:
    """Q-value iteration on the named world (``"book_grid"``, ``"cross_grid"``,
    ``"discount_grid"``), cached per γ: the ``Q*`` the agent should learn."""
    return _planner(world, slider_key(check_gamma(gamma)))


# ----------------------------------------------------------------------------- the agent
_AGENT_CACHE = RunCache(RUN_CACHE)


def _agent_batch(
    world: str, settings: list[tuple], episodes: int, runs: int, rng: int, max_steps: int
) -> list[tuple[ControlResult, np.ndarray]]:
    """Q-learning for every ``(alpha, gamma, epsilon)`` of ``settings`` in ONE batched call
    (``runs`` runs each, per-run parameters)."""
    env = named_world(world)
    per = np.repeat(np.array(settings, dtype=float), runs, axis=0)  # (settings x runs, 3)
    res = q_learning(
        env,
        episodes,
        per[:, 0],
        per[:, 1],
        per[:, 2],
        per.shape[0],
        run_streams(rng, len(settings), runs),
        record_Q_every=1,
        max_steps=max_steps,
    )
    s0 = int(np.argmax(env.mdp.start))
    legal = env.mdp.available[s0]
    v_all = res.Q_snapshots[:, :, s0, legal].max(axis=-1).T  # (runs, episodes + 1)
    out = []
    for j, (a, g, e) in enumerate(settings):
        one = _split(res, j, runs, {"alpha": a, "gamma": g, "epsilon": e})
        out.append((one, v_all[j * runs : (j + 1) * runs]))
    return out


def agent_runs(
    settings: Sequence[tuple[float, float, float]],
    world: str = "book_grid",
    episodes: int = LIVE_EPISODES,
    runs: int = LIVE_RUNS,
    rng: int = 0,
    max_steps: int = MAX_STEPS,
) -> list[tuple[ControlResult, np.ndarray]]:
    """:func:`agent_run` for many ``(alpha, gamma, epsilon)`` settings: those not cached yet
    are computed together in ONE call of :func:`~rlnotes.control.q_learning` with per-run
    parameters (each setting's runs on fresh streams ``default_rng(rng).spawn(runs)``, so each
    result is bit for bit the one of the setting alone), and cached."""
    episodes = check_int("episodes", episodes, 1)
    runs = check_int("runs", runs, 1)
    max_steps = check_int("max_steps", max_steps, 1)
    keys = []
    for a, g, e in settings:
        abc = (slider_key(check_alpha(a)), slider_key(check_gamma(g)), slider_key(check_epsilon(e)))
        keys.append((world, *abc, episodes, runs, rng, max_steps))
    found = {k: hit for k in keys if (hit := _AGENT_CACHE.get(k)) is not None}
    missing = list(dict.fromkeys(k for k in keys if k not in found))
    if missing:
        new = _agent_batch(world, [k[1:4] for k in missing], episodes, runs, rng, max_steps)
        for k, value in zip(missing, new, strict=True):
            _AGENT_CACHE.put(k, value)
            found[k] = value
    return [found[k] for k in keys]


def agent_run(
    alpha: float,
    gamma: float,
    epsilon: float,
    world: str = "book_grid",
    episodes: int = LIVE_EPISODES,
    runs: int = LIVE_RUNS,
    rng: int = 0,
    max_steps: int = MAX_STEPS,
) -> tuple[ControlResult, np.ndarray]:
    """Q-learning on the named world with every episode's ``Q`` recorded, cached per setting.

    An episode is cut after ``max_steps`` steps (a time limit: the last update bootstraps).
    Without it, ε = 0 can walk into a wall for ever: when bumping has the largest ``Q`` the
    greedy agent repeats it, and Q(s, bump) <- γ Q(s, bump) keeps it the largest.

    Returns ``(result, v_start)``: the :class:`~rlnotes.control.ControlResult` (its
    ``Q_snapshots[k]`` is ``Q`` after ``k`` episodes, ``(runs, S, A)``) and ``v_start``
    ``(runs, episodes + 1)``, the greedy value of the start ``max_a Q(start, a)`` after every
    episode.
    """
    return agent_runs([(alpha, gamma, epsilon)], world, episodes, runs, rng, max_steps)[0]


def _headline(ax, static: str) -> Any:
    ax.get_figure(root=True).suptitle(static, fontsize=plots.TITLE_SIZE)
    ax.set_title(" ", fontsize=plots.FONT_SIZE)
    return ax.title


def q_agent_demo(
    world: str = "book_grid",
    *,
    episodes: int = 10,
    alpha: float = 0.5,
    gamma: float = 0.9,
    epsilon: float = 0.3,
    n_episodes: int = LIVE_EPISODES,
    runs: int = LIVE_RUNS,
    rng: int = 0,
) -> widgets.LiveFigure:
    """The Q-learning agent: ``Q(s, a)`` after ``episodes`` episodes and the value it learns.

    Sliders: the number of episodes (``0 .. n_episodes``, selects a recorded ``Q``), α, γ, ε
    (an uncached step along one slider computes ``LINE_AGENT`` values of its line at once, each
    ``runs`` x ``n_episodes``, then they are cached). Left: the Q
    triangles of run 1 (reward convention, max; the best action bold). Right: ``max_a Q(start,
    a)`` after every episode, mean ± sd over the runs, and the planner's ``V*(start)``.
    """
    env = named_world(world)
    mdp = env.mdp
    n_episodes = check_int("n_episodes", n_episodes, 1, 2000)
    runs = check_int("runs", runs, 1)
    s0 = int(np.argmax(mdp.start))
    start = mdp.states[s0]
    start_text = f"{start}" if isinstance(start, tuple) else f"({start})"
    lim = max(1.0, float(np.abs(mdp.R).max()))
    x = np.arange(n_episodes + 1)
    sliders = {
        "alpha": widgets.alpha_slider(alpha),
        "gamma": widgets.gamma_slider(gamma),
        "epsilon": widgets.epsilon_slider(epsilon),
    }
    last: dict = {}

    def run_for(alpha, gamma, epsilon):
        """The runs of this setting; an uncached move of one slider computes LINE_AGENT
        values of that slider's line in one call."""
        now = {"alpha": alpha, "gamma": gamma, "epsilon": epsilon}
        axis = moved_slider(now, last.get("v"), sliders)
        prev = None if axis is None else last["v"][axis]
        last["v"] = now
        key = (
            world,
            slider_key(alpha),
            slider_key(gamma),
            slider_key(epsilon),
            n_episodes,
            runs,
            rng,
            MAX_STEPS,
        )
        if axis is None or key in _AGENT_CACHE:
            return agent_run(alpha, gamma, epsilon, world, n_episodes, runs, rng)
        settings = [
            tuple(v if name == axis else now[name] for name in now)
            for v in slider_window(now[axis], prev, sliders[axis], LINE_AGENT)
        ]
        agent_runs(settings, world, n_episodes, runs, rng)
        return agent_run(alpha, gamma, epsilon, world, n_episodes, runs, rng)

    def state(episodes, alpha, gamma, epsilon):
        res, v_start = run_for(alpha, gamma, epsilon)
        # rounded as shown, so that -0.001 is drawn 0.00, not -0.00
        Q = {
            k: round(v, 2) + 0.0 for k, v in plots.q_dict(mdp, res.Q_snapshots[episodes, 0]).items()
        }
        return Q, v_start, float(planner(world, gamma).V[s0])

    def draw(axes, episodes, alpha, gamma, epsilon):
        ax_q, ax_v = axes
        Q, v_start, v_star = state(episodes, alpha, gamma, epsilon)
        view = plots.grid_q_values(
            ax_q, Q, env.walls, vmin=-lim, vmax=lim, colorbar=False, fmt="{:.2f}"
        )
        ax_q.set_xticks([])
        ax_q.set_yticks([])
        line = _headline(
            ax_q,
            f"Q-learning on the {_NAMES[world]} (left: run 1 of {runs}; bold: the best action)",
        )
        curves = plots.learning_curves(
            ax_v,
            {"mean ± sd over runs": v_start},
            x=x,
            xlabel="episodes",
            ylabel="max_a Q(s₀, a)",
            ylim=(-lim * 1.05, lim * 1.05),
            legend=False,
        )
        (star,) = ax_v.plot([0, n_episodes], [v_star, v_star], color="black", ls="--", lw=1.5)
        (mark,) = ax_v.plot([episodes], [v_start[0, episodes]], "o", color=RED, ms=9)
        ax_v.set_xlim(0, n_episodes)
        legend = ax_v.legend(
            [curves.lines["mean ± sd over runs"], star, mark],
            [f"mean ± sd over {runs} runs", "V* (Q-value iteration)", "run 1, now"],
            fontsize=plots.FONT_SIZE - 2,
            frameon=False,
            loc="lower right",
        )
        ax_v.set_title(f"greedy value of the start s₀ = {start_text}", fontsize=plots.FONT_SIZE)
        note = ax_v.text(  # lower left: the curves rarely go below 0 there
            0.03,
            0.04,
            "",
            transform=ax_v.transAxes,
            ha="left",
            va="bottom",
            fontsize=plots.FONT_SIZE - 1,
        )

        def update(episodes, alpha, gamma, epsilon):
            Q, v_start, v_star = state(episodes, alpha, gamma, epsilon)
            line.set_text(
                f"after {episodes} episodes · α = {alpha:.2f} · γ = {gamma:.2f} · ε = {epsilon:.2f}"
            )
            star.set_ydata([v_star, v_star])
            mark.set_data([episodes], [v_start[0, episodes]])
            mean = float(v_start[:, episodes].mean())
            note.set_text(f"after {episodes}: mean {mean:+.3f}\nV*{start_text} = {v_star:+.3f}")
            changed = [*view.update(Q), line, star, mark, note]
            new = curves.update({"mean ± sd over runs": v_start})
            return changed + [a for a in new if a is not ax_v and a is not legend]

        return update

    return widgets.live(
        draw,
        figsize=(12, 4.8),
        subplots=(1, 2),
        cache=PNG_CACHE,
        episodes=widgets.int_slider("episodes", 0, n_episodes, episodes, "episodes"),
        **sliders,
    )


DEMOS = {"q_agent": q_agent_demo, "exploration": exploration_demo}
