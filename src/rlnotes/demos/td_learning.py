"""Live plots of notebook 04, TD value learning (deck 000 "Temporal-difference value learning",
"Exponential moving average"; deck 001 "TD learning", Monte-Carlo vs TD).

* :func:`ema_demo` (slider α): the weights ``α (1 - α)^k`` the exponential moving average puts
  on ``x_n, x_{n-1}, ...`` (and their running sum, which reaches 1 with the weight left on
  ``x̄_0``), next to a noisy signal with a jump and its moving average.
* :func:`td_gridworld_demo` (sliders γ, episodes): TD(0) on the 4x3 world under a fixed policy
  (the optimal one of Russell & Norvig, Fig. 17.2) after a number of sampled episodes, next to
  the exact ``v_π`` of policy evaluation.
* :func:`mc_vs_td_demo` (sliders α of TD(0), α of MC): Sutton & Barto's random walk, Example 6.2
  and Figure 6.2: the values of one TD(0) run after 0, 1, 10, 100 episodes, and the RMS error of
  TD(0) and constant-α MC averaged over 100 runs.

Every run is cached per slider value (``functools.lru_cache``); the random-walk curves are
computed once for every α on the slider's grid (0.01, 0.02, ..., 1), so a slider move only
draws.
"""

from __future__ import annotations

import functools
from collections.abc import Hashable

import numpy as np

from .. import plots, widgets
from .._validate import check_alpha, check_gamma, check_int
from ..envs import aima_4x3, random_walk
from ..fast.td import td0_gamma_line
from ..mdp import policy_evaluation, value_iteration
from ..rollouts import rollouts
from ..td import ema, ema_weights, mc_vs_td_random_walk, td0_episode_values
from ..widgets import slider_key
from ._common import AHEAD, BLUE, GREY, ORANGE, RED, lookup, note, style, values_text
from .steps import td_step_demo

__all__ = ["ALPHA_GRID", "DEMOS", "GRID_START", "ema_demo", "ema_signal", "gridworld_setup"]
__all__ += ["grid_text", "gridworld_td", "mc_vs_td_demo", "random_walk_rms", "random_walk_td"]
__all__ += ["td_gridworld_demo", "td_step_demo"]

#: The α values the random-walk curves are precomputed for (the alpha slider's grid).
ALPHA_GRID = np.round(np.arange(1, 101) / 100, 2)

#: Start cells of the 4x3 runs: every cell that is not an exit, uniformly, so that every
#: state is visited (from (1, 1) alone the optimal policy never reaches (3, 1) and (4, 1)).
GRID_START = [(1, 1), (2, 1), (3, 1), (4, 1), (1, 2), (3, 2), (1, 3), (2, 3), (3, 3)]


# ----------------------------------------------------------------------------- EMA
@functools.lru_cache(maxsize=4)
def ema_signal(
    n: int = 100, jump_at: int = 40, noise: float = 0.4, rng: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """A noisy signal ``x_1..x_n``: mean 0 up to ``jump_at``, then 1, plus Gaussian noise.

    Returns ``(x, mean)``. Like a TD target, what the average follows can move.
    """
    n = check_int("n", n, 2)
    mean = np.where(np.arange(1, n + 1) <= jump_at, 0.0, 1.0)
    x = mean + noise * np.random.default_rng(rng).standard_normal(n)
    return x, mean


def _weights_panel(ax, n_weights: int):
    """The bars ``α (1 - α)^k`` (newest first), their running sum and the note that adds the
    weight left on ``x̄_0``; returns ``update(alpha)``."""
    k = np.arange(n_weights)
    bars = ax.bar(k, np.zeros(n_weights), width=0.75, color=BLUE, label="weights")
    (cum,) = ax.step(k, np.zeros(n_weights), where="mid", color=RED, lw=2.2, label="running sum")
    ax.axhline(1.0, color="black", ls=":", lw=1)
    ax.set_ylim(0, 1.08)
    ax.set_xlim(-0.6, n_weights - 0.4)
    ticks = list(range(0, n_weights, 5))
    ax.set_xticks(ticks, ["$x_n$"] + [f"$x_{{n-{t}}}$" for t in ticks[1:]])
    style(ax, "sample (newest first)", "weight in $\\bar{x}_n$")
    ax.set_title("weight $\\alpha(1-\\alpha)^k$ on $x_{n-k}$", fontsize=plots.TITLE_SIZE)
    legend = ax.legend(fontsize=plots.FONT_SIZE - 1, frameon=False, loc="center right")
    sums = note(ax, 0.97, 0.88)

    def update(alpha):
        w = ema_weights(alpha, n_weights)
        for bar, h in zip(bars, w.weights, strict=True):
            bar.set_height(h)
        cum.set_ydata(np.cumsum(w.weights))
        sums.set_text(  # plain text: mathtext would be parsed again on every move
            f"α = {alpha:.2f}\nsum of these {n_weights} = {w.weights.sum():.3f}\n"
            f"+ (1−α)^{n_weights} left on x̄0 = {w.residual:.3f}\n= {w.total:.3f}"
        )
        return [*bars, cum, legend, sums]

    return update


def ema_demo(alpha: float = 0.3, n_weights: int = 20, rng: int = 0) -> widgets.LiveFigure:
    """The exponential moving average ``x̄_n = (1 - α) x̄_{n-1} + α x_n`` with an α slider.

    Left: the weights ``α (1 - α)^k`` on ``x_{n-k}`` (newest first) as bars, and their running
    sum; what the ``n_weights`` bars miss, ``(1 - α)^n_weights``, stays on ``x̄_0``, so all
    weights sum to 1. Right: a noisy signal that jumps from 0 to 1, and its moving average from
    ``x̄_0 = 0``.
    """
    n_weights = check_int("n_weights", n_weights, 2, 60)
    x, mean = ema_signal(rng=rng)
    n = np.arange(1, x.size + 1)

    def draw(axes, alpha):
        ax_w, ax_x = axes
        weights = _weights_panel(ax_w, n_weights)
        ax_x.plot(n, x, "o", color=GREY, ms=4, label="samples $x_n$")
        ax_x.step(n, mean, where="mid", color="black", ls="--", lw=1.5, label="true mean")
        (avg,) = ax_x.plot(n, ema(x, alpha), color=BLUE, lw=2.5, label="EMA $\\bar{x}_n$")
        ax_x.set_ylim(-1.3, 2.3)
        style(ax_x, "n", "x")
        ax_x.legend(fontsize=plots.FONT_SIZE - 1, frameon=False, loc="upper left")
        title = "$\\bar{x}_n = (1-\\alpha)\\,\\bar{x}_{n-1} + \\alpha\\,x_n$"
        ax_x.set_title(title, fontsize=plots.TITLE_SIZE)

        def update(alpha):
            avg.set_ydata(ema(x, alpha))
            return [*weights(alpha), avg]

        return update

    return widgets.live(
        draw, figsize=(10.5, 4.2), subplots=(1, 2), **AHEAD, alpha=widgets.alpha_slider(alpha)
    )


# ----------------------------------------------------------------------------- 4x3 world
@functools.lru_cache(maxsize=4)
def gridworld_setup(n_episodes: int = 500, rng: int = 0):
    """The 4x3 world started uniformly in :data:`GRID_START`, its fixed policy and experience.

    Returns ``(env, policy, episodes)``: ``policy`` is the optimal policy for γ = 1 (Russell &
    Norvig, Fig. 17.2; value iteration), ``episodes`` ``n_episodes`` rollouts of it
    (``rollouts(env.mdp, policy, n_episodes, rng=rng)``).
    """
    env = aima_4x3(start=GRID_START)
    policy = value_iteration(env.mdp, 1.0).policy
    return env, policy, rollouts(env.mdp, policy, n_episodes, rng=rng)


#: The γ values whose TD(0) runs are computed together (the gamma slider's grid).
GAMMA_GRID = np.round(np.arange(0, 101) / 100, 2)


@functools.lru_cache(maxsize=4)
def _td_gamma_line(alpha: float, n_episodes: int, rng: int) -> np.ndarray:
    """TD(0) of :func:`gridworld_setup`'s episodes for every γ of :data:`GAMMA_GRID` in one
    pass (the fast twin :func:`rlnotes.fast.td.td0_gamma_line`), off the slider's redraw path."""
    env, _, episodes = gridworld_setup(n_episodes, rng)
    return td0_gamma_line(episodes, alpha, GAMMA_GRID, env.mdp.states)


@functools.lru_cache(maxsize=512)
def _gridworld_td(gamma: float, alpha: float, n_episodes: int, rng: int):
    env, policy, episodes = gridworld_setup(n_episodes, rng)
    if gamma in GAMMA_GRID:  # the slider's values: one pass for all of them
        values = _td_gamma_line(alpha, n_episodes, rng)[int(round(gamma * 100))]
    else:
        values = td0_episode_values(episodes, alpha, gamma, env.mdp.states)[1]
    exact = policy_evaluation(env.mdp, policy, gamma, method="exact").V  # the policy ends
    cells = [i for i, s in enumerate(env.mdp.states) if plots.is_cell(s)]
    rms = np.sqrt(np.mean((values[:, cells] - exact[cells]) ** 2, axis=1))
    return values, exact, rms


def gridworld_td(
    gamma: float, alpha: float = 0.1, n_episodes: int = 500, rng: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """TD(0) on :func:`gridworld_setup`'s episodes for γ, cached per (γ, α).

    Returns ``(values, exact, rms)``: the TD values after every episode (``(n_episodes + 1, S)``,
    states ``env.mdp.states``), the exact ``v_π`` (the policy reaches an exit from every cell,
    so it exists for every γ, 1 included) and the RMS error over the grid cells after every
    episode.
    """
    gamma, alpha = check_gamma(gamma), check_alpha(alpha)
    return _gridworld_td(slider_key(gamma), slider_key(alpha), n_episodes, rng)


def grid_text(env, values, fmt: str = "{:+.3f}") -> str:
    """A grid world's values as text, top row first (as on the slides); walls ``#``.

    ``values``: ``{(x, y): number}`` (e.g. ``PlanResult.table()`` or ``TDResult.V``); a cell
    without a value shows ``-``.
    """
    return values_text(env, lambda cell, _label: lookup(values, cell), fmt)


def _td_grid_panel(ax, env, policy, alpha: float):
    """The TD(0) values on the grid (two lines a cell: TD value, exact ``v_π`` in brackets),
    the policy's arrows over them and the setting under the grid; returns ``update``."""
    cells = [s for s in env.mdp.states if plots.is_cell(s)]
    view = plots.grid_values(ax, dict.fromkeys(cells, 0.0), env.walls, cells=cells, vmin=-1.0,
                             vmax=1.0, title=f"TD(0), α = {alpha:g}   (exact vπ)")  # fmt: skip
    arrows = plots.grid_policy(ax, policy).artists  # drawn over the (animated) cells
    for text in view.texts.values():
        text.set_fontsize(plots.LABEL_SIZE - 2)  # two lines per cell
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel(" ", fontsize=plots.LABEL_SIZE)  # room for the text below the grid
    # an Axes text: the axis would draw its label into the background
    below = note(ax, 0.5, -0.03, ha="center", fontsize=plots.LABEL_SIZE)
    index = [env.mdp.index(s) for s in cells]

    def update(row: np.ndarray, exact, gamma: float, episodes: int) -> list:
        changed = view.update({s: float(row[i]) for s, i in zip(cells, index, strict=True)})
        below.set_text(f"γ = {gamma:.2f}, after {episodes} episodes")
        for s, i in zip(cells, index, strict=True):  # TD value, and v_pi in brackets
            view.texts[s].set_text(f"{row[i] + 0.0:+.2f}\n({exact[i] + 0.0:+.2f})")
        return [*changed, *arrows, below]

    return update


def _rms_panel(ax, n_episodes: int):
    """The RMS error against ``v_π`` after every episode, the current episode marked; returns
    ``update``."""
    x = np.arange(n_episodes + 1)
    (curve,) = ax.plot(x, np.zeros_like(x, dtype=float), color=BLUE, lw=2)
    (mark,) = ax.plot([0], [0.0], "o", color=RED, ms=9)
    corner = note(ax, 0.97, 0.95, fontsize=plots.FONT_SIZE, color=RED)
    ax.set_xlim(0, n_episodes)
    ax.set_ylim(0, 1.0)
    style(ax, "episodes", "RMS error")
    ax.set_title("RMS error of TD(0) vs exact vπ", fontsize=plots.TITLE_SIZE)

    def update(rms, episodes: int) -> list:
        corner.set_text(f"after {episodes} episodes: {rms[episodes]:.3f}")
        curve.set_ydata(rms)
        mark.set_data([episodes], [rms[episodes]])
        return [curve, mark, corner]

    return update


def td_gridworld_demo(
    gamma: float = 1.0, episodes: int = 100, alpha: float = 0.1, n_episodes: int = 500, rng: int = 0
) -> widgets.LiveFigure:
    """TD(0) on the 4x3 world under a fixed policy, against exact policy evaluation.

    Sliders: γ (the discount of both the TD run and the exact evaluation) and the number of
    episodes seen (0..``n_episodes``, the same sampled episodes for every γ). Left: the TD(0)
    values (step size ``alpha``; reward convention, max) with the exact ``v_π`` from solving
    the Bellman equation with the model in brackets, and the policy's arrows. Right: the RMS
    error against ``v_π`` after every episode, the current number of episodes marked.
    """
    alpha = check_alpha(alpha)
    n_episodes = check_int("n_episodes", n_episodes, 1, 5000)
    env, policy, _ = gridworld_setup(n_episodes, rng)

    def draw(fig, gamma, episodes):
        ax_v, ax_e = fig.subplots(1, 2, width_ratios=(1.35, 1))
        grid, errors = _td_grid_panel(ax_v, env, policy, alpha), _rms_panel(ax_e, n_episodes)

        def update(gamma, episodes):
            values, exact, rms = gridworld_td(gamma, alpha, n_episodes, rng)
            return [*grid(values[episodes], exact, gamma, episodes), *errors(rms, episodes)]

        return update

    return widgets.live(
        draw,
        figsize=(10.5, 4.4),
        subplots=None,
        **AHEAD,
        gamma=widgets.gamma_slider(gamma),
        episodes=widgets.int_slider("episodes", 0, n_episodes, episodes),
    )


# ----------------------------------------------------------------------------- random walk
@functools.lru_cache(maxsize=64)
def _rms_curves(alphas: tuple[float, ...], runs: int, episodes: int, rng: int):
    """``(episodes, {(method, α): rms})``: both methods for every α of ``alphas``, one call."""
    cmp = mc_vs_td_random_walk(alphas, alphas, runs=runs, episodes=episodes, rng=rng)
    return cmp.episodes, {(m, slider_key(a)): cmp.rms[(m, a)] for m in ("TD", "MC") for a in alphas}


def random_walk_rms(
    method: str, alpha: float, runs: int = 100, episodes: int = 100, rng: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """``(episodes, rms)`` of ``mc_vs_td_random_walk`` for ``method`` ("TD" or "MC") and α.

    The first call computes every α of :data:`ALPHA_GRID` at once (about 0.4 s; the same walks
    for every α, so a curve does not depend on which others were computed); an α off the grid
    is computed alone.
    """
    if method not in ("TD", "MC"):
        raise ValueError(f"method must be 'TD' or 'MC', got {method!r}")
    alpha = slider_key(check_alpha(alpha))
    x, rows = _rms_curves(tuple(ALPHA_GRID.tolist()), runs, episodes, rng)
    if (method, alpha) not in rows:  # off the slider's grid: computed alone
        x, rows = _rms_curves((alpha,), runs, episodes, rng)
    return x, rows[(method, alpha)]


@functools.lru_cache(maxsize=2)
def _walk_episodes(n_episodes: int, rng: int):
    env = random_walk()
    states: list[Hashable] = [s for s in env.states if s != "x"]
    return states, rollouts(env.mdp, {s: "walk" for s in states}, n_episodes, rng=rng)


@functools.lru_cache(maxsize=256)
def _walk_td(alpha: float, n_episodes: int, rng: int) -> np.ndarray:
    states, episodes = _walk_episodes(n_episodes, rng)
    return td0_episode_values(episodes, alpha, 1.0, states, V0=0.5)[1]


def random_walk_td(alpha: float, n_episodes: int = 100, rng: int = 0) -> np.ndarray:
    """One TD(0) run on the random walk (γ = 1, V0 = 0.5): values of A..E after every episode,
    shape ``(n_episodes + 1, 5)``; cached per α."""
    return _walk_td(slider_key(check_alpha(alpha)), n_episodes, rng)


SNAPSHOTS = (0, 1, 10, 100)
#: The RMS axis of the random walk: a fixed scale (as the book's 0.25), never redrawn on a move.
RMS_TOP = 0.3


def _walk_values_panel(ax):
    """One TD(0) run's values after 0, 1, 10, 100 episodes against the true values 1/6 .. 5/6;
    returns ``update(values)``."""
    xs = np.arange(1, 6)
    colors = [GREY, ORANGE, plots.OKABE_ITO["bluish green"], BLUE]
    lines = [ax.plot(xs, np.full(5, 0.5), "o-", color=c, lw=2, ms=6, label=f"{e}")[0]
             for e, c in zip(SNAPSHOTS, colors, strict=True)]  # fmt: skip
    ax.plot(xs, xs / 6, "s--", color="black", lw=1.5, ms=5, label="true vπ")
    ax.set_xticks(xs, ["A", "B", "C", "D", "E"])
    ax.set_ylim(0, 1)
    style(ax, "state", "estimated value (max)")
    size = plots.FONT_SIZE - 2
    ax.legend(title="after episodes", fontsize=size, title_fontsize=size, frameon=False,
              loc="lower right")  # fmt: skip
    ax.set_title("one TD(0) run (α of TD, V0 = 0.5)", fontsize=plots.TITLE_SIZE)

    def update(values: np.ndarray) -> list:
        for e, line in zip(SNAPSHOTS, lines, strict=True):
            line.set_ydata(values[e])
        return lines  # the legend (lower right) is static

    return update


def _walk_rms_panel(ax, x: np.ndarray, runs: int, episodes: int):
    """The RMS error of TD(0) and MC over the episodes, their last values in the legend and a
    note on what runs above the plot; returns ``update``."""
    curves = plots.learning_curves(ax, {"TD(0)": np.zeros(x.size), "MC": np.zeros(x.size)},
                                   x=x, xlabel="episodes", ylabel="RMS error",
                                   ylim=(0.0, RMS_TOP), legend=False)  # fmt: skip
    size = plots.FONT_SIZE - 1
    title = f"RMS after {episodes} episodes"
    legend = ax.legend(title=title, fontsize=size, title_fontsize=size, frameon=True,
                       framealpha=0.85, edgecolor="none", loc="upper right")  # fmt: skip
    ax.set_title(f"RMS error over A..E, mean of {runs} runs", fontsize=plots.TITLE_SIZE)
    # lower left: the curves start high and fall later; a box: readable over a curve
    box = {"facecolor": "white", "edgecolor": "none", "alpha": 0.8}
    off = note(ax, 0.03, 0.04, ha="left", va="bottom", color=RED, bbox=box)

    def update(td, mc, td_alpha: float, mc_alpha: float) -> list:
        changed = curves.update({"TD(0)": td, "MC": mc})
        high = [
            f"{n} up to {float(c.max()):.2f}"
            for n, c in (("TD", td), ("MC", mc))
            if c.max() > RMS_TOP
        ]
        off.set_text("above the plot:\n" + ", ".join(high) if high else "")
        legend.get_texts()[0].set_text(f"TD(0), α = {td_alpha:.2f}: {td[-1]:.3f}")
        legend.get_texts()[1].set_text(f"MC, α = {mc_alpha:.2f}: {mc[-1]:.3f}")
        return list(dict.fromkeys([*changed, legend, off]))

    return update


def mc_vs_td_demo(
    td_alpha: float = 0.1, mc_alpha: float = 0.02, runs: int = 100, episodes: int = 100,
    rng: int = 0,
) -> widgets.LiveFigure:  # fmt: skip
    """Sutton & Barto's random walk (Example 6.2, Figure 6.2) with one α slider per method.

    Left: one TD(0) run with the TD α, values after 0, 1, 10, 100 episodes against the true
    values 1/6 .. 5/6. Right: RMS error (over the 5 states, averaged over ``runs`` runs) after
    each episode, TD(0) and constant-α Monte-Carlo (first visit), each with its own α.
    """
    episodes = check_int("episodes", episodes, max(SNAPSHOTS), 1000)  # every snapshot shown

    def draw(axes, td_alpha, mc_alpha):
        values = _walk_values_panel(axes[0])
        x, _ = random_walk_rms("TD", td_alpha, runs, episodes, rng)
        errors = _walk_rms_panel(axes[1], x, runs, episodes)

        def update(td_alpha, mc_alpha):
            _, td = random_walk_rms("TD", td_alpha, runs, episodes, rng)
            _, mc = random_walk_rms("MC", mc_alpha, runs, episodes, rng)
            walk = random_walk_td(td_alpha, episodes, rng)
            return [*values(walk), *errors(td, mc, td_alpha, mc_alpha)]

        return update

    td_slider, mc_slider = widgets.alpha_slider(td_alpha), widgets.alpha_slider(mc_alpha)
    td_slider.description, mc_slider.description = "α TD(0)", "α MC"
    return widgets.live(
        draw, figsize=(10.5, 4.4), subplots=(1, 2), **AHEAD, td_alpha=td_slider, mc_alpha=mc_slider
    )


DEMOS = {"ema": ema_demo, "td_gridworld": td_gridworld_demo, "mc_vs_td": mc_vs_td_demo}
