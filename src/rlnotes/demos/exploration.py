"""Notebook 05's exploration demo (deck 000 "How to explore?"): Q-learning on the CS188
DiscountGrid with ε-greedy, ε lowered to 0, and the exploration function ``f(u, n) = u + k/n``;
how many runs' greedy path finds the far +10 exit. Runs are cached per setting and computed a
stretch of slider line at a time (see :mod:`rlnotes.demos.q_learning`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import plots, widgets
from .._validate import check_epsilon, check_int, check_real
from ..control import ControlResult, q_learning
from ..exploration import decaying
from ..plots._stamp import stamp_line
from ..widgets import RunCache, line_settings, slider_key
from ._common import named_world, run_streams
from .q_tables import greedy_path

__all__ = ["LINE_EXPLORATION", "MAX_STEPS", "exploration_batch", "exploration_demo"]
__all__ += ["exploration_runs", "found_far_exit"]

#: Settings kept in the run cache (least recently used dropped first).
RUN_CACHE = 256
#: Slider values computed together on a miss, per slider (x its runs; the ε line has two
#: methods): k's whole line (0..20) at once, 10 values of ε (20 items, 8 ahead).
LINE_EXPLORATION = {"epsilon": 10, "k": 21}
#: Time limit of an episode in the live runs and the exploration runs (see
#: :func:`rlnotes.demos.q_learning.agent_run`).
MAX_STEPS = 25
#: PNGs kept per live figure.
PNG_CACHE = 256
#: The DiscountGrid runs: noise 0 (the world's default), γ = 0.9, α = 0.5, seed 0.
GAMMA, ALPHA, RNG = 0.9, 0.5, 0
METHODS = ("epsilon", "decaying", "exploration")


def found_far_exit(res: ControlResult, world: str = "discount_grid") -> np.ndarray:
    """``(runs,)`` bool: the run's greedy path from the start ends at the +10 exit."""
    env = named_world(world)
    far = env.mdp.index((5, 3))
    paths = [greedy_path(env.mdp, res.Q[i], max_steps=50)[0] for i in range(res.runs)]
    return np.array([len(p) > 1 and env.mdp.index(p[-2]) == far for p in paths], dtype=bool)


_EXPLORATION_CACHE = RunCache(RUN_CACHE)


def _lowered(start: float, episodes: int):
    """ε lowered linearly from ``start`` to 0 over the episodes (:func:`decaying`), evaluated
    once per episode: the learner asks every run for every episode's ε."""
    table = [decaying(start, 0.0, steps=episodes, kind="linear")(e) for e in range(episodes)]
    return table.__getitem__


def _exploration_batch(keys: list[tuple]) -> list[tuple[np.ndarray, int]]:
    """The runs of every ``(method, value, episodes, runs)`` key: ε-greedy and lowered ε in
    ONE call, the exploration function in another (each item's runs on fresh streams
    ``default_rng(0).spawn(runs)``)."""
    out = {}
    for kind in (False, True):
        group = [k for k in keys if (k[0] == "exploration") == kind]
        if not group:
            continue
        _, _, episodes, runs = group[0]
        if kind:  # the learner's keywords, one entry per run
            ways = {"epsilon": None, "exploration": np.repeat([v for _, v, *_ in group], runs)}
        else:
            eps = [_lowered(v, episodes) if m == "decaying" and v > 0 else v for m, v, *_ in group]
            ways = {"epsilon": [e for e in eps for _ in range(runs)]}
        res = q_learning(named_world("discount_grid"), episodes, ALPHA, GAMMA,
                         runs=len(group) * runs, rng=run_streams(RNG, len(group), runs),
                         max_steps=MAX_STEPS, **ways)  # fmt: skip
        found = found_far_exit(res).reshape(len(group), runs).sum(axis=1)
        for j, k in enumerate(group):
            out[k] = (res.returns[j * runs : (j + 1) * runs], int(found[j]))
    return [out[k] for k in keys]


def _exploration_key(method: str, value: float, episodes: int, runs: int) -> tuple:
    if method not in METHODS:
        raise ValueError(f"method must be 'epsilon', 'decaying' or 'exploration', got {method!r}")
    value = check_epsilon(value) if method != "exploration" else check_real("k", value)
    return method, slider_key(value), check_int("episodes", episodes, 1), check_int("runs", runs, 1)


def exploration_batch(
    items: Sequence[tuple[str, float]],
    episodes: int = 200,
    runs: int = 20,
    ahead: Sequence[tuple[str, float]] = (),
) -> list[tuple[np.ndarray, int]]:
    """:func:`exploration_runs` for many ``(method, value)`` items: when one is not cached, it
    and the uncached ``ahead`` items are computed in one batched call per kind (ε-greedy and
    lowered ε together; the exploration function), each item's runs on fresh streams
    ``default_rng(0).spawn(runs)`` (bit for bit the item alone), and cached."""
    keys = [_exploration_key(m, v, episodes, runs) for m, v in items]
    more = [_exploration_key(m, v, episodes, runs) for m, v in ahead]
    return _EXPLORATION_CACHE.fetch(keys, _exploration_batch, more)


def exploration_runs(
    method: str, value: float, episodes: int = 200, runs: int = 20
) -> tuple[np.ndarray, int]:
    """Q-learning on :func:`discount_grid` (γ = 0.9, α = 0.5, episodes cut after
    ``MAX_STEPS``) with one way to explore, cached per setting.

    ``method``: ``"epsilon"`` (ε-greedy, ε = ``value``), ``"decaying"`` (ε lowered linearly
    from ``value`` to 0 over the episodes) or ``"exploration"`` (``argmax_a f(Q(s, a),
    N(s, a))``, ``f(u, n) = u + k / n`` with ``k = value``). Returns ``(returns, found)``: the
    return of every episode ``(runs, episodes)`` and how many runs' greedy path ends at +10.
    """
    return exploration_batch([(method, value)], episodes, runs)[0]


def _draw_curves(ax, data: dict, runs: int, smooth: int):
    """The three learning curves, the two exits marked, and the legend that counts the runs."""
    x = np.arange(1, next(iter(data.values())).shape[1] + 1)
    xlabel = f"episode (mean of {runs} runs, smoothed over {smooth})"
    view = plots.learning_curves(ax, data, band="sem", smooth=smooth, x=x, ylim=(-10.5, 10.5),
                                 xlabel=xlabel, legend=False)  # fmt: skip
    for y, text in ((10.0, "+10: the far exit"), (1.0, "+1: the close exit")):
        ax.axhline(y, color="black", ls=":", lw=1)
        ax.text(1.5, y - 0.8 if y > 5 else y + 0.6, text, fontsize=plots.FONT_SIZE - 2)
    legend = ax.legend(fontsize=plots.FONT_SIZE - 2, frameon=False, loc="lower right")
    for text in legend.get_texts():  # a move redraws only the words that changed
        stamp_line(text)
    ax.set_title("DiscountGrid: how to explore?", fontsize=plots.TITLE_SIZE)
    return view, legend


def exploration_demo(
    epsilon: float = 0.1, k: int = 10, *, episodes: int = 150, runs: int = 20, smooth: int = 5
) -> widgets.LiveFigure:
    """Three ways to explore on the DiscountGrid (noise 0, γ = 0.9, α = 0.5), as learning
    curves (return per episode, mean over runs, smoothed): ε-greedy with the slider's ε, ε
    lowered linearly from it to 0, and the exploration function ``f(u, n) = u + k / n``. The
    legend says how many runs' greedy path ends at the far +10 exit (the best one)."""
    labels = ("ε-greedy", "ε lowered to 0", "f(u, n) = u + k/n")
    k_slider = widgets.int_slider("k", 0, 20, check_int("k", k, 0, 20), "k bonus")
    sliders = {"epsilon": widgets.epsilon_slider(epsilon), "k": k_slider}
    last: dict = {}

    def items(epsilon, k):
        return [("epsilon", epsilon), ("decaying", epsilon), ("exploration", float(k))]

    def curves_for(epsilon, k):
        now = {"epsilon": epsilon, "k": k}
        line = line_settings(now, last.get("v"), sliders, LINE_EXPLORATION)  # on a miss
        last["v"] = now
        ahead = [item for s in line for item in items(**s)]
        got = exploration_batch(items(epsilon, k), episodes, runs, ahead)
        return {lab: r[0] for lab, r in zip(labels, got, strict=True)}, [r[1] for r in got]

    def draw(ax, epsilon, k):
        view, legend = _draw_curves(ax, curves_for(epsilon, k)[0], runs, smooth)

        def update(epsilon, k):
            data, found = curves_for(epsilon, k)
            texts = legend.get_texts()
            texts[0].set_text(f"ε-greedy, ε = {epsilon:.2f}: {found[0]}/{runs} find +10")
            texts[1].set_text(f"ε from {epsilon:.2f} to 0: {found[1]}/{runs} find +10")
            texts[2].set_text(f"f(u, n) = u + {k}/n: {found[2]}/{runs} find +10")
            return [*(a for a in view.update(data) if a is not ax), legend]

        return update

    return widgets.live(draw, figsize=(10, 5.2), cache=PNG_CACHE, ahead=True, **sliders)
