"""Live plots and figures of notebook 01, bandits (deck 000 "(Multi-armed) Bandits"; deck 001
"Exploration vs Exploitation", "Doors", "Two Ingredients of RL"; Sutton & Barto ch. 2).

The 10-armed testbed of S&B Figs. 2.2-2.4 at full size (:func:`book_testbed`, drawn by
:func:`testbed_figure` and :func:`regret_figure`); the live :func:`epsilon_alpha_demo`, whose
two slider grids (101 epsilons, 34 alphas) are computed on the first move in ONE testbed run
(:data:`LIVE_RUNS` runs, about 0.45 s), so every later move costs only the drawing (~20 ms);
and deck 001's doors game (:mod:`rlnotes.demos.doors`: :func:`doors_player_demo` with sliders,
:func:`doors_game` by hand). Rewards here are rewards (maximised), also in the doors game.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from rlnotes import plots, widgets
from rlnotes._validate import check_epsilon, check_int
from rlnotes.bandits import UCB, EpsilonGreedy, Method, TestbedResult, run_testbed
from rlnotes.plots._stamp import stamp_line
from rlnotes.widgets import slider_key

from ._common import AHEAD
from .doors import DoorsGame, doors_game, doors_player_demo

__all__ = ["BOOK_METHODS", "DEMOS", "FIG_2_2", "FIG_2_3", "FIG_2_4", "ALPHA_STEP", "EPSILON_STEP"]
__all__ += ["LIVE_RUNS", "DoorsGame", "book_testbed", "doors_game", "doors_player_demo"]
__all__ += ["epsilon_alpha_demo", "regret_figure", "testbed_curves", "testbed_figure"]

GREEDY = EpsilonGreedy(0.0)
EPS_001 = EpsilonGreedy(0.01)
EPS_01 = EpsilonGreedy(0.1)
OPTIMISTIC = EpsilonGreedy(0.0, alpha=0.1, Q0=5.0)
REALISTIC = EpsilonGreedy(0.1, alpha=0.1)
UCB_2 = UCB(2.0)

#: S&B Fig. 2.2: greedy and epsilon-greedy with sample averages.
FIG_2_2: tuple[Method, ...] = (GREEDY, EPS_001, EPS_01)
#: S&B Fig. 2.3: optimistic greedy (Q1 = 5) against realistic epsilon-greedy, both alpha = 0.1.
FIG_2_3: tuple[Method, ...] = (OPTIMISTIC, REALISTIC)
#: S&B Fig. 2.4: UCB (c = 2) against epsilon-greedy (epsilon = 0.1).
FIG_2_4: tuple[Method, ...] = (UCB_2, EPS_01)
#: Every method of the three figures, in one testbed run.
BOOK_METHODS: tuple[Method, ...] = (GREEDY, EPS_001, EPS_01, OPTIMISTIC, REALISTIC, UCB_2)

#: Runs per curve of the live plot. Its whole slider grid (135 methods) runs as rows of one
#: testbed: 135 x 100 runs x 1000 steps take about 0.45 s on a quiet 2-core machine (the cost
#: grows with methods x runs), once, on the first move; then every slider move only draws.
LIVE_RUNS = 100
#: Slider steps of the live plot (the grid precomputed on the first move): epsilon 0, 0.01, .., 1
#: (101 values, S&B's 0.01 and 0.1 on it); alpha 0.01, 0.04, .., 1 (34 values, 0.1 on it).
EPSILON_STEP = 0.01
ALPHA_STEP = 0.03

#: The panels of the testbed figures, by the result's curve (``which`` of
#: :func:`testbed_figure`): their y label, y range and scale (a fraction in %).
_PANELS = {
    "mean_reward": ("average reward (max)", (-0.1, 1.7), 1.0),
    "optimal_action": ("% optimal action", (0.0, 100.0), 100.0),
}


# ----------------------------------------------------------------------------- the testbed
@functools.lru_cache(maxsize=4)
def book_testbed(runs: int = 2000, steps: int = 1000, seed: int = 0) -> TestbedResult:
    """S&B Figs. 2.2-2.4 in one :func:`rlnotes.bandits.run_testbed` call: every method of
    :data:`BOOK_METHODS` on the same ``runs`` problems with the same random numbers (so a
    method's curve is the one it would have alone). About 0.5 s at full size; cached."""
    return run_testbed(BOOK_METHODS, runs=runs, steps=steps, rng=seed)


def _curves(result: TestbedResult, methods: Sequence[Method], what: str, scale=1.0) -> dict:
    """``{label: scale * curve}``: the curve ``what`` of each of ``methods`` in ``result``."""
    index = {m: i for i, m in enumerate(result.methods)}
    missing = [m.label for m in methods if m not in index]
    if missing:
        raise ValueError(f"methods not in this result: {missing}")
    return {result.labels[index[m]]: scale * getattr(result, what)[index[m]] for m in methods}


def testbed_figure(
    result: TestbedResult,
    methods: Sequence[Method] = FIG_2_2,
    which: Sequence[str] = ("mean_reward", "optimal_action"),
) -> Figure:
    """Average reward and/or % optimal action against steps for ``methods`` of ``result``
    (one panel per entry of ``which``), the best possible average reward dashed."""
    fig, axes = plots.new_figure((6.5 * len(which), 4.8), ncols=len(which))
    axes = np.atleast_1d(axes)
    for ax, what in zip(axes, which, strict=True):
        if what not in _PANELS:
            raise ValueError(f"which must hold 'mean_reward' or 'optimal_action', got {what!r}")
        ylabel, ylim, scale = _PANELS[what]
        curves = _curves(result, methods, what, scale)
        plots.learning_curves(ax, curves, xlabel="steps", ylabel=ylabel, ylim=ylim, legend=False)
        if what == "mean_reward":
            ax.axhline(result.best_mean, color="grey", ls=":", lw=1.5)
            ax.text(result.steps, result.best_mean, "best possible", ha="right", va="bottom",
                    fontsize=plots.SMALL_SIZE, color="grey")  # fmt: skip
        ax.legend(fontsize=plots.SMALL_SIZE + 1, frameon=False, loc="lower right")
    return fig


def regret_figure(result: TestbedResult, methods: Sequence[Method] = BOOK_METHODS) -> Figure:
    """Cumulative expected regret ``sum_t (max_a q*(a) - q*(A_t))`` (averaged over runs)
    against steps: the price of every sample that was not the best arm."""
    curves = _curves(result, methods, "regret")
    fig, ax = plots.new_figure((9, 5))
    plots.learning_curves(ax, curves, xlabel="steps", ylabel="cumulative regret (reward lost)",
                          legend=False)  # fmt: skip
    ax.set_ylim(0, None)
    ax.legend(fontsize=plots.SMALL_SIZE + 1, frameon=False, loc="upper left")
    return fig


_CURVES = widgets.RunCache(512)  # the entries of testbed_curves


def testbed_curves(
    methods: Sequence[Method], runs: int = LIVE_RUNS, steps: int = 1000, seed: int = 0
) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """``[(mean reward, % optimal action, best mean), ...]`` per method, each cached (least
    recently used, 512 entries) on ``(method, runs, steps, seed)``; the methods not yet cached
    run together in one :func:`run_testbed` call (common random numbers: a method's curve does
    not depend on the others)."""

    def run(keys: list) -> list:
        res = run_testbed([m for m, *_ in keys], runs=runs, steps=steps, rng=seed)
        return [(r, 100.0 * o, res.best_mean) for r, o in zip(res.mean_reward, res.optimal_action)]

    return _CURVES.fetch([(m, runs, steps, seed) for m in methods], run)


def _slider_grid(eps_slider, alpha_slider, a_eps: float) -> list[Method]:
    """Every method the two sliders can ask for: each epsilon (sample averages), each alpha
    (at epsilon ``a_eps``); the values ``min, min + step, .., max`` as cache keys."""

    def values(slider, step: float) -> list[float]:
        n = int(round((slider.max - slider.min) / step))
        return [slider_key(min(slider.max, slider.min + i * step)) for i in range(n + 1)]

    grid = [EpsilonGreedy(e) for e in values(eps_slider, EPSILON_STEP)]
    return grid + [EpsilonGreedy(a_eps, alpha=a) for a in values(alpha_slider, ALPHA_STEP)]


def _series(names: Sequence[str], got: list, i: int) -> dict:
    """``{name: curve}``: item ``i`` (0 reward, 1 % optimal) of each :func:`testbed_curves`."""
    return {name: g[i] for name, g in zip(names, got)}


def _headline(got: list, eps: float, alpha: float, a_eps: float, steps: int, runs: int) -> str:
    """The averages of the last 100 steps of the two learners' curves ``got``."""
    (r1, o1, _), (r2, o2, _) = got[:2]
    n = min(100, steps)
    return (
        f"last {n} steps: ε = {eps:g}, 1/n: {r1[-n:].mean():.2f} ({o1[-n:].mean():.0f} % "
        f"optimal); α = {alpha:g} (ε = {a_eps:g}): {r2[-n:].mean():.2f} ({o2[-n:].mean():.0f} %)"
        f"   [{runs} runs]"
    )


def _curves_panels(axes, names: Sequence[str], got: list, steps: int) -> tuple:
    """Average reward (with the best possible, dotted) and % optimal action of ``got`` (the
    :func:`testbed_curves` of the curves ``names``), one legend under both; the two views."""
    ax_r, ax_o = axes
    r_label, r_lim, _ = _PANELS["mean_reward"]
    o_label, o_lim, _ = _PANELS["optimal_action"]
    style = {"xlabel": "steps", "legend": False}
    reward = plots.learning_curves(ax_r, _series(names, got, 0), ylabel=r_label, ylim=r_lim,
                                   **style)  # fmt: skip
    optimal = plots.learning_curves(ax_o, _series(names, got, 1), ylabel=o_label, ylim=o_lim,
                                    **style)  # fmt: skip
    best = got[0][2]
    ax_r.axhline(best, color="grey", ls=":", lw=1.5)
    # at the left, where the curves are still low (the live curves are drawn over the text)
    ax_r.text(0.02 * steps, best, "best possible", ha="left", va="top",
              fontsize=plots.SMALL_SIZE, color="grey")  # fmt: skip
    fig = ax_r.get_figure(root=True)
    fig.legend(handles=list(reward.lines.values()), loc="outside lower center", ncols=3,
               fontsize=plots.FONT_SIZE, frameon=False)  # fmt: skip
    return reward, optimal


def epsilon_alpha_demo(
    epsilon: float = 0.1,
    alpha: float = 0.1,
    runs: int = LIVE_RUNS,
    steps: int = 1000,
    seed: int = 0,
    *,
    alpha_epsilon: float = 0.1,
    precompute: bool = True,
):
    """Epsilon-greedy on the 10-armed testbed, live: sliders ``epsilon`` (the sample-average
    learner) and ``alpha`` (the constant-step learner, at the fixed ``alpha_epsilon``).

    Curves: ``Q(A) <- Q(A) + (1/N(A)) [R - Q(A)]`` (sample averages, epsilon from the slider)
    and ``Q(A) <- Q(A) + alpha [R - Q(A)]`` (epsilon = ``alpha_epsilon``, shown in the title),
    both epsilon-greedy from ``Q1 = 0``, and greedy with sample averages for reference;
    ``runs`` x ``steps`` each (seeded). Creation runs only the three curves drawn; with
    ``precompute`` the first slider move runs every other value of both slider grids as rows
    of one :func:`testbed_curves` call (common random numbers: each curve is the one it would
    get alone), so every later move only draws. Returns a :class:`rlnotes.widgets.LiveFigure`.
    """
    runs, steps = check_int("runs", runs), check_int("steps", steps)
    a_eps = slider_key(check_epsilon(alpha_epsilon, "alpha_epsilon"))
    names = ("ε-greedy, 1/n (sample average)", f"ε-greedy (ε = {a_eps:g}), constant α",
             "greedy (ε = 0), 1/n")  # fmt: skip
    eps_slider = widgets.epsilon_slider(epsilon, step=EPSILON_STEP)
    alpha_slider = widgets.alpha_slider(alpha, step=ALPHA_STEP)
    pending = [_slider_grid(eps_slider, alpha_slider, a_eps)] if precompute else []

    def curves(eps: float, a: float) -> list:
        learners = EpsilonGreedy(slider_key(eps)), EpsilonGreedy(a_eps, alpha=slider_key(a))
        return testbed_curves([*learners, GREEDY], runs, steps, seed)

    def headline(epsilon, alpha, got) -> str:
        return _headline(got, slider_key(epsilon), slider_key(alpha), a_eps, steps, runs)

    def draw(axes, epsilon, alpha):
        got = curves(epsilon, alpha)
        reward, optimal = _curves_panels(axes, names, got, steps)
        fig = axes[0].get_figure(root=True)
        head = stamp_line(fig.suptitle(headline(epsilon, alpha, got), fontsize=plots.TITLE_SIZE))
        first = (epsilon, alpha)

        def update(epsilon, alpha):
            if pending and (epsilon, alpha) != first:  # the first move: both grids, one run
                testbed_curves(pending.pop(), runs, steps, seed)
            got = curves(epsilon, alpha)  # greedy's curves never change: in the background
            head.set_text(headline(epsilon, alpha, got))
            return [*reward.update(_series(names[:2], got, 0)),
                    *optimal.update(_series(names[:2], got, 1)), head]  # fmt: skip

        return update

    return widgets.live(draw, figsize=(13, 5), subplots=(1, 2), **AHEAD, epsilon=eps_slider,
                        alpha=alpha_slider)  # fmt: skip


#: Live figures with sliders (the slider sweep drives every one); the button game is not here.
DEMOS: dict[str, Any] = {
    "epsilon_alpha_demo": epsilon_alpha_demo,
    "doors_player_demo": doors_player_demo,
}
