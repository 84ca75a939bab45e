"""Notebook 05's exploration demo (deck 000 "How to explore?"): Q-learning on the CS188
DiscountGrid with ε-greedy, ε lowered to 0, and the exploration function ``f(u, n) = u + k/n``;
how many runs' greedy path finds the far +10 exit. Runs are cached per setting and computed a
stretch of slider line at a time (see :mod:`rlnotes.demos.q_learning`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import plots, widgets
from .._validate import check_alpha, check_epsilon, check_gamma, check_int, check_real
from ..control import ControlResult, q_learning
from ..exploration import decaying
from ..widgets import RunCache, moved_slider, slider_key, slider_window
from ._common import named_world, run_streams
from .q_tables import greedy_path

__all__ = ["exploration_batch", "exploration_demo", "exploration_runs", "found_far_exit"]

#: Settings kept in the run cache (least recently used dropped first).
RUN_CACHE = 256
#: Slider values computed together on a miss, per slider (x its runs; the ε line has two
#: methods).
LINE_EXPLORATION = {"epsilon": 4, "k": 8}
#: Time limit of an episode in the live runs and the exploration runs (see
#: :func:`rlnotes.demos.q_learning.agent_run`).
MAX_STEPS = 25
#: PNGs kept per live figure.
PNG_CACHE = 256


# ----------------------------------------------------------------------------- exploration
def found_far_exit(res: ControlResult, world: str = "discount_grid") -> np.ndarray:
    """``(runs,)`` bool: the run's greedy path from the start ends at the +10 exit."""
    env = named_world(world)
    far = env.mdp.index((5, 3))
    out = []
    for i in range(res.runs):
        states, _, _ = greedy_path(env.mdp, res.Q[i], max_steps=50)
        out.append(env.mdp.index(states[-2]) == far if len(states) > 1 else False)
    return np.array(out, dtype=bool)


_EXPLORATION_CACHE = RunCache(RUN_CACHE)


def _exploration_group(items: list[tuple[str, float]], episodes: int) -> dict:
    """The learner's keywords for ``(method, value)`` items of one kind, one entry per run."""
    if items[0][0] == "exploration":
        return {"epsilon": None, "exploration": [v for _, v in items]}
    eps: list = []
    for method, value in items:
        if method == "decaying" and value > 0:
            eps.append(decaying(value, 0.0, steps=episodes, kind="linear"))
        else:
            eps.append(value)
    return {"epsilon": eps}


def _exploration_batch(
    items: list[tuple[str, float]], gamma, alpha, episodes, runs, rng, max_steps
) -> list[tuple[np.ndarray, int]]:
    """``items`` of one kind (ε-greedy / lowered ε, or the exploration function) in ONE call."""
    env = named_world("discount_grid")
    kw = {
        k: np.repeat(v, runs) if k == "exploration" else v
        for k, v in _exploration_group(items, episodes).items()
    }
    if kw["epsilon"] is not None:
        kw["epsilon"] = [e for e in kw["epsilon"] for _ in range(runs)]
    res = q_learning(
        env,
        episodes,
        alpha,
        gamma,
        runs=len(items) * runs,
        rng=run_streams(rng, len(items), runs),
        max_steps=max_steps,
        **kw,
    )
    found = found_far_exit(res).reshape(len(items), runs).sum(axis=1)
    return [(res.returns[j * runs : (j + 1) * runs], int(found[j])) for j in range(len(items))]


def exploration_batch(
    items: Sequence[tuple[str, float]],
    gamma: float = 0.9,
    alpha: float = 0.5,
    episodes: int = 200,
    runs: int = 20,
    rng: int = 0,
    max_steps: int = MAX_STEPS,
    ahead: Sequence[tuple[str, float]] = (),
) -> list[tuple[np.ndarray, int]]:
    """:func:`exploration_runs` for many ``(method, value)`` items: those not cached yet are
    computed in one batched call per kind (ε-greedy and lowered ε together; the exploration
    function), each item's runs on fresh streams ``default_rng(rng).spawn(runs)`` (bit for bit
    the item alone), and cached. ``ahead``: more items computed (and cached) in the same calls
    when one of ``items`` is not cached; the results are those of ``items``."""
    common = (
        slider_key(check_gamma(gamma)),
        slider_key(check_alpha(alpha)),
        check_int("episodes", episodes, 1),
        check_int("runs", runs, 1),
        rng,
        check_int("max_steps", max_steps, 1),
    )
    keys = []
    for method, value in [*items, *ahead]:
        if method not in ("epsilon", "decaying", "exploration"):
            raise ValueError(
                f"method must be 'epsilon', 'decaying' or 'exploration', got {method!r}"
            )
        value = check_epsilon(value) if method != "exploration" else check_real("k", value)
        keys.append((method, slider_key(value), *common))
    found = {k: hit for k in keys if (hit := _EXPLORATION_CACHE.get(k)) is not None}
    missing = list(dict.fromkeys(k for k in keys if k not in found))
    if all(k in found for k in keys[: len(items)]):
        missing = []
    for kind in (False, True):
        group = [k for k in missing if (k[0] == "exploration") == kind]
        if group:
            new = _exploration_batch([k[:2] for k in group], *common)
            for k, value in zip(group, new, strict=True):
                _EXPLORATION_CACHE.put(k, value)
                found[k] = value
    return [found[k] for k in keys[: len(items)]]


def exploration_runs(
    method: str,
    value: float,
    gamma: float = 0.9,
    alpha: float = 0.5,
    episodes: int = 200,
    runs: int = 20,
    rng: int = 0,
    max_steps: int = MAX_STEPS,
) -> tuple[np.ndarray, int]:
    """Q-learning on :func:`discount_grid` with one way to explore, cached per setting.

    ``method``: ``"epsilon"`` (ε-greedy, ε = ``value``), ``"decaying"`` (ε lowered linearly
    from ``value`` to 0 over the episodes) or ``"exploration"`` (``argmax_a f(Q(s, a),
    N(s, a))``, ``f(u, n) = u + k / n`` with ``k = value``). Returns ``(returns, found)``: the
    return of every episode ``(runs, episodes)`` and how many runs' greedy path ends at +10.
    """
    return exploration_batch([(method, value)], gamma, alpha, episodes, runs, rng, max_steps)[0]


def exploration_demo(
    epsilon: float = 0.1,
    k: int = 10,
    *,
    episodes: int = 150,
    runs: int = 20,
    smooth: int = 5,
) -> widgets.LiveFigure:
    """Three ways to explore on the DiscountGrid (noise 0, γ = 0.9, α = 0.5), as learning
    curves (return per episode, mean over runs, smoothed): ε-greedy with the slider's ε, ε
    lowered linearly from it to 0, and the exploration function ``f(u, n) = u + k / n``. The
    legend says how many runs' greedy path ends at the far +10 exit (the best one)."""
    x = np.arange(1, episodes + 1)
    labels = ("ε-greedy", "ε lowered to 0", "f(u, n) = u + k/n")
    sliders = {
        "epsilon": widgets.epsilon_slider(epsilon),
        "k": widgets.int_slider("k", 0, 20, check_int("k", k, 0, 20), "k bonus"),
    }
    last: dict = {}

    def curves_for(epsilon, k):
        now = {"epsilon": epsilon, "k": k}
        axis = moved_slider(now, last.get("v"), sliders)
        items = [("epsilon", epsilon), ("decaying", epsilon), ("exploration", float(k))]
        ahead = []
        if axis is not None:  # on a miss: this slider's stretch of line, in the same calls
            vals = slider_window(now[axis], last["v"][axis], sliders[axis], LINE_EXPLORATION[axis])
            methods = ("epsilon", "decaying") if axis == "epsilon" else ("exploration",)
            ahead = [(m, v) for v in vals for m in methods]
        last["v"] = now
        runs_ = exploration_batch(items, episodes=episodes, runs=runs, ahead=ahead)
        return {lab: r[0] for lab, r in zip(labels, runs_, strict=True)}, [r[1] for r in runs_]

    def draw(ax, epsilon, k):
        data, found = curves_for(epsilon, k)
        view = plots.learning_curves(
            ax,
            data,
            band="sem",
            smooth=smooth,
            x=x,
            ylim=(-10.5, 10.5),
            xlabel=f"episode (mean of {runs} runs, smoothed over {smooth})",
        )
        ax.axhline(10.0, color="black", ls=":", lw=1)
        ax.text(1.5, 9.2, "+10: the far exit", fontsize=plots.FONT_SIZE - 2)
        ax.text(1.5, 1.6, "+1: the close exit", fontsize=plots.FONT_SIZE - 2)
        ax.axhline(1.0, color="black", ls=":", lw=1)
        legend = ax.legend(fontsize=plots.FONT_SIZE - 2, frameon=False, loc="lower right")
        ax.set_title("DiscountGrid: how to explore?", fontsize=plots.TITLE_SIZE)

        def update(epsilon, k):
            data, found = curves_for(epsilon, k)
            changed = [a for a in view.update(data) if a is not ax]
            texts = legend.get_texts()
            texts[0].set_text(f"ε-greedy, ε = {epsilon:.2f}: {found[0]}/{runs} find +10")
            texts[1].set_text(f"ε from {epsilon:.2f} to 0: {found[1]}/{runs} find +10")
            texts[2].set_text(f"f(u, n) = u + {k}/n: {found[2]}/{runs} find +10")
            return [*changed, legend]

        return update

    return widgets.live(
        draw,
        figsize=(10, 5.2),
        cache=PNG_CACHE,
        **sliders,
    )
