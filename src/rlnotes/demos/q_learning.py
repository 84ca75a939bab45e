"""Live plots, figures and printed tables of notebooks 05 and 06, Q-learning (deck 000
"Q-learning", "How to explore?"; deck 001 "Q-learning: Learning off-policy", "Is this ...
magic?").

* :func:`q_agent_demo` (sliders episodes, α, γ, ε): the Q-learning agent on the Berkeley
  BookGrid. Left: ``Q(s, a)`` of one run after ``k`` episodes as four triangles per cell (the
  best action bold); right: the greedy value of the start ``max_a Q(start, a)`` averaged over
  the runs, against ``V*(start)`` of Q-value iteration.
* :func:`exploration_demo` (sliders ε, k; :mod:`.exploration`): learning curves on the CS188
  DiscountGrid of ε-greedy, ε lowered to 0, and the exploration function ``f(u, n) = u + k/n``;
  how many runs found the far +10 exit.

The live runs are **fewer than the printed results** of the notebook (``LIVE_RUNS`` runs x
``LIVE_EPISODES`` episodes) and cached per setting. Every episode's ``Q`` is recorded, so the
episodes slider only selects; a move to an uncached value of another slider computes a
stretch of its line at once (``LINE_AGENT`` values, most of them ahead) in ONE batched call
(:func:`agent_run`), so the next key presses only redraw. The PNG of each setting is kept
(``PNG_CACHE``), and the next setting along a move is drawn while the kernel waits.

The notebook also finds here its printed tables and static figures (:mod:`.q_tables`:
:func:`q_update_lines`, :func:`value_text`, :func:`policy_text`, :func:`greedy_path`,
:func:`cliff_figure`, ...) and its exploration runs (:mod:`.exploration`).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence

import numpy as np

from .. import plots, widgets
from .._validate import check_alpha, check_epsilon, check_gamma
from ..control import ControlResult, q_learning
from ..envs import discount_grid
from ..mdp import PlanResult, q_value_iteration
from ..plots._stamp import stamp_line
from ..widgets import RunCache, line_settings, slider_key
from ._common import RED, named_world, note, run_streams
from .exploration import (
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
    path_text,
    policy_text,
    q_update_lines,
    value_text,
)

__all__ = ["DEMOS", "LINE_AGENT", "LIVE_EPISODES", "LIVE_RUNS", "agent_run", "planner"]
__all__ += ["q_agent_demo", "discount_grid"]
# what the notebook uses of .exploration and .q_tables
__all__ += ["MAX_STEPS", "exploration_batch", "exploration_demo", "exploration_runs"]
__all__ += ["found_far_exit", "cliff_figure", "cost_q_figure", "greedy_path"]
__all__ += ["path_text", "policy_text", "q_update_lines", "value_text"]

#: Runs x episodes of the live plots (the printed results use more).
LIVE_RUNS = 8
LIVE_EPISODES = 80
#: Slider values of the agent demo computed together when a move lands on an uncached value
#: (x LIVE_RUNS runs): 18 ahead, one miss per 19 key presses, in one call (~130 ms of CPU).
LINE_AGENT = 21
_NAMES = {"book_grid": "BookGrid", "cross_grid": "A–E grid", "discount_grid": "DiscountGrid"}


@functools.lru_cache(maxsize=256)
def _planner(world: str, gamma: float) -> PlanResult:
    return q_value_iteration(named_world(world).mdp, gamma)


def planner(world: str, gamma: float) -> PlanResult:
    """Q-value iteration on the named world (``"book_grid"``, ``"cross_grid"``,
    ``"discount_grid"``), cached per γ: the ``Q*`` the agent should learn."""
    return _planner(world, slider_key(check_gamma(gamma)))


# ----------------------------------------------------------------------------- the agent
_AGENT_CACHE = RunCache(RUN_CACHE)


def _agent_batch(world: str, keys: list[tuple]) -> list[tuple[ControlResult, np.ndarray]]:
    """Q-learning for the ``(alpha, gamma, epsilon)`` of every cache key in ONE batched call
    (``runs`` runs each, per-run parameters), split into one result per key."""
    env = named_world(world)
    episodes, runs, rng, max_steps = keys[0][4:]  # the same for every key of one demo
    per = np.repeat(np.array([k[1:4] for k in keys], dtype=float), runs, axis=0)
    res = q_learning(env, episodes, *per.T, per.shape[0], run_streams(rng, len(keys), runs),
                     record_Q_every=1, max_steps=max_steps)  # fmt: skip
    s0 = int(np.argmax(env.mdp.start))
    v_all = res.Q_snapshots[:, :, s0, env.mdp.available[s0]].max(axis=-1).T  # (runs, episodes+1)
    out = []
    for j, (_, a, g, e, *_) in enumerate(keys):
        sl = slice(j * runs, (j + 1) * runs)
        one = dataclasses.replace(
            res, Q=res.Q[sl], returns=res.returns[sl], lengths=res.lengths[sl],
            truncated=res.truncated[sl], visits=res.visits[sl], Q_snapshots=res.Q_snapshots[:, sl],
            params={**res.params, "runs": runs, "alpha": a, "gamma": g, "epsilon": e},
        )  # fmt: skip
        out.append((one, v_all[sl]))
    return out


def agent_run(
    alpha: float,
    gamma: float,
    epsilon: float,
    world: str = "book_grid",
    ahead: Sequence[tuple[float, float, float]] = (),
) -> tuple[ControlResult, np.ndarray]:
    """Q-learning on the named world, ``LIVE_RUNS`` runs x ``LIVE_EPISODES`` episodes with every
    episode's ``Q`` recorded, cached per setting.

    An episode is cut after ``MAX_STEPS`` steps (a time limit: the last update bootstraps).
    Without it, ε = 0 can walk into a wall for ever: when bumping has the largest ``Q`` the
    greedy agent repeats it, and Q(s, bump) <- γ Q(s, bump) keeps it the largest.

    On a cache miss, the setting and the uncached ``(alpha, gamma, epsilon)`` settings of
    ``ahead`` are computed together in ONE call of :func:`~rlnotes.control.q_learning` with
    per-run parameters (each setting's runs on fresh streams ``default_rng(0).spawn(runs)``,
    so each result is bit for bit the one of the setting alone), and cached.

    Returns ``(result, v_start)``: the :class:`~rlnotes.control.ControlResult` (its
    ``Q_snapshots[k]`` is ``Q`` after ``k`` episodes, ``(runs, S, A)``) and ``v_start``
    ``(runs, episodes + 1)``, the greedy value of the start ``max_a Q(start, a)`` after every
    episode.
    """

    def key(a: float, g: float, e: float) -> tuple:
        """``(world, alpha, gamma, epsilon, episodes, runs, rng, max_steps)``, checked."""
        abc = slider_key(check_alpha(a)), slider_key(check_gamma(g)), slider_key(check_epsilon(e))
        return (world, *abc, LIVE_EPISODES, LIVE_RUNS, 0, MAX_STEPS)

    compute = functools.partial(_agent_batch, world)
    return _AGENT_CACHE.fetch([key(alpha, gamma, epsilon)], compute, [key(*s) for s in ahead])[0]


def _shown(env, Q: np.ndarray) -> dict:
    """``{(s, a): q}`` rounded as shown, so that -0.001 is drawn 0.00, not -0.00."""
    return {k: round(v, 2) + 0.0 for k, v in plots.q_dict(env.mdp, Q).items()}


def _q_panel(ax, env, Q: np.ndarray, lim: float, title: str):
    """The Q-triangles of run 1 and the line under the figure title that says the setting;
    returns ``update``."""
    view = plots.grid_q_values(ax, _shown(env, Q), env.walls, vmin=-lim, vmax=lim,
                               colorbar=False, fmt="{:.2f}")  # fmt: skip
    ax.set_xticks([])
    ax.set_yticks([])
    ax.get_figure(root=True).suptitle(title, fontsize=plots.TITLE_SIZE)
    stamp_line(ax.set_title(" ", fontsize=plots.FONT_SIZE))  # only the changed words redrawn

    def update(Q: np.ndarray, episodes, alpha, gamma, epsilon) -> list:
        q = _shown(env, Q)
        ax.title.set_text(f"after {episodes} episodes · α = {alpha:.2f} · γ = {gamma:.2f} · "
                          f"ε = {epsilon:.2f}")  # fmt: skip
        return [*view.update(q), ax.title]

    return update


def _value_panel(ax, v_start: np.ndarray, runs: int, start, lim: float):
    """``max_a Q(s0, a)`` after every episode (mean ± sd over the runs), ``V*(s0)`` dashed, run
    1 now as a dot, and the numbers in a corner; returns ``update``."""
    start_text = f"{start}" if isinstance(start, tuple) else f"({start})"
    label, n_episodes = "mean ± sd over runs", v_start.shape[1] - 1
    curves = plots.learning_curves(ax, {label: v_start},
                                   x=np.arange(n_episodes + 1), xlabel="episodes",
                                   ylabel="max_a Q(s₀, a)", ylim=(-lim * 1.05, lim * 1.05),
                                   legend=False)  # fmt: skip
    (star,) = ax.plot([0, n_episodes], [0, 0], color="black", ls="--", lw=1.5)
    (mark,) = ax.plot([0], [0.0], "o", color=RED, ms=9)
    ax.set_xlim(0, n_episodes)
    legend = ax.legend([curves.lines[label], star, mark],
                       [f"mean ± sd over {runs} runs", "V* (Q-value iteration)", "run 1, now"],
                       fontsize=plots.FONT_SIZE - 2, frameon=False, loc="lower right")  # fmt: skip
    ax.set_title(f"greedy value of the start s₀ = {start_text}", fontsize=plots.FONT_SIZE)
    corner = note(ax, 0.03, 0.04, ha="left", va="bottom")  # the curves rarely go below 0 there

    def update(v_start: np.ndarray, v_star: float, episodes: int) -> list:
        star.set_ydata([v_star, v_star])
        mark.set_data([episodes], [v_start[0, episodes]])
        mean = float(v_start[:, episodes].mean())
        corner.set_text(f"after {episodes}: mean {mean:+.3f}\nV*{start_text} = {v_star:+.3f}")
        new = curves.update({label: v_start})
        return [star, mark, corner, *(a for a in new if a is not ax and a is not legend)]

    return update


def q_agent_demo(
    world: str = "book_grid",
    *,
    episodes: int = 10,
    alpha: float = 0.5,
    gamma: float = 0.9,
    epsilon: float = 0.3,
) -> widgets.LiveFigure:
    """The Q-learning agent: ``Q(s, a)`` after ``episodes`` episodes and the value it learns.

    Sliders: the number of episodes (``0 .. LIVE_EPISODES``, selects a recorded ``Q``), α, γ,
    ε (an uncached step along one slider computes ``LINE_AGENT`` values of its line at once,
    each ``LIVE_RUNS`` x ``LIVE_EPISODES``, then they are cached). Left: the Q triangles of
    run 1 (reward convention, max; the best action bold). Right: ``max_a Q(start, a)`` after
    every episode, mean ± sd over the runs, and the planner's ``V*(start)``.
    """
    env = named_world(world)
    s0 = int(np.argmax(env.mdp.start))
    lim = max(1.0, float(np.abs(env.mdp.R).max()))
    sliders = {"alpha": widgets.alpha_slider(alpha), "gamma": widgets.gamma_slider(gamma),
               "epsilon": widgets.epsilon_slider(epsilon)}  # fmt: skip
    last: dict = {}

    def draw(axes, episodes, alpha, gamma, epsilon):
        res, v_start = agent_run(alpha, gamma, epsilon, world)
        title = f"Q-learning on the {_NAMES[world]} (left: run 1 of {LIVE_RUNS}; bold: the best "
        q_panel = _q_panel(axes[0], env, res.Q_snapshots[episodes, 0], lim, title + "action)")
        v_panel = _value_panel(axes[1], v_start, LIVE_RUNS, env.mdp.states[s0], lim)

        def update(episodes, **now):
            ahead = line_settings(now, last.get("v"), sliders, LINE_AGENT)
            last["v"] = now
            setting = (now["alpha"], now["gamma"], now["epsilon"])
            line = [(s["alpha"], s["gamma"], s["epsilon"]) for s in ahead]
            res, v_start = agent_run(*setting, world, ahead=line)
            v_star = float(planner(world, now["gamma"]).V[s0])
            changed = q_panel(res.Q_snapshots[episodes, 0], episodes, *setting)
            return [*changed, *v_panel(v_start, v_star, episodes)]

        return update

    episodes_slider = widgets.int_slider("episodes", 0, LIVE_EPISODES, episodes, "episodes")
    return widgets.live(draw, figsize=(12, 4.8), subplots=(1, 2), cache=PNG_CACHE, ahead=True,
                        episodes=episodes_slider, **sliders)  # fmt: skip


DEMOS = {"q_agent": q_agent_demo, "exploration": exploration_demo}
