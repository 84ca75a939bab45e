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
from ..mdp import policy_evaluation, value_iteration
from ..rollouts import rollouts
from ..td import ema, ema_weights, mc_vs_td_random_walk, td0_episode_values
from ..widgets import slider_key
from ._common import lookup, values_text
from .steps import td_step_demo

__all__ = [
    "td_step_demo",
    "ALPHA_GRID",
    "DEMOS",
    "GRID_START",
    "ema_demo",
    "ema_signal",
    "gridworld_setup",
    "grid_text",
    "gridworld_td",
    "mc_vs_td_demo",
    "random_walk_rms",
    "random_walk_td",
    "td_gridworld_demo",
]

BLUE = plots.OKABE_ITO["blue"]
RED = plots.OKABE_ITO["vermillion"]
GREY = "#8c8c8c"

#: The α values the random-walk curves are precomputed for (the alpha slider's grid).
ALPHA_GRID = np.round(np.arange(1, 101) / 100, 2)

#: Start cells of the 4x3 runs: every cell that is not an exit, uniformly, so that every
#: state is visited (from (1, 1) alone the optimal policy never reaches (3, 1) and (4, 1)).
GRID_START = [(1, 1), (2, 1), (3, 1), (4, 1), (1, 2), (3, 2), (1, 3), (2, 3), (3, 3)]


def _style(ax, xlabel: str, ylabel: str) -> None:
    ax.set_xlabel(xlabel, fontsize=plots.LABEL_SIZE)
    ax.set_ylabel(ylabel, fontsize=plots.LABEL_SIZE)
    ax.tick_params(labelsize=plots.FONT_SIZE)
    ax.grid(True, alpha=0.3)
    ax.set_axisbelow(True)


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
    k = np.arange(n_weights)

    def draw(axes, alpha):
        ax_w, ax_x = axes
        w = ema_weights(alpha, n_weights)
        bars = ax_w.bar(k, w.weights, width=0.75, color=BLUE, label="weights")
        (cum,) = ax_w.step(
            k, np.cumsum(w.weights), where="mid", color=RED, lw=2.2, label="running sum"
        )
        ax_w.axhline(1.0, color="black", ls=":", lw=1)
        ax_w.set_ylim(0, 1.08)
        ax_w.set_xlim(-0.6, n_weights - 0.4)
        ticks = list(range(0, n_weights, 5))
        ax_w.set_xticks(ticks, ["$x_n$"] + [f"$x_{{n-{t}}}$" for t in ticks[1:]])
        _style(ax_w, "sample (newest first)", "weight in $\\bar{x}_n$")
        ax_w.set_title("weight $\\alpha(1-\\alpha)^k$ on $x_{n-k}$", fontsize=plots.TITLE_SIZE)
        legend_w = ax_w.legend(fontsize=plots.FONT_SIZE - 1, frameon=False, loc="center right")
        note = ax_w.text(
            0.97,
            0.88,
            "",
            transform=ax_w.transAxes,
            ha="right",
            va="top",
            fontsize=plots.FONT_SIZE - 1,
        )

        ax_x.plot(n, x, "o", color=GREY, ms=4, label="samples $x_n$")
        ax_x.step(n, mean, where="mid", color="black", ls="--", lw=1.5, label="true mean")
        (avg,) = ax_x.plot(n, ema(x, alpha), color=BLUE, lw=2.5, label="EMA $\\bar{x}_n$")
        ax_x.set_ylim(-1.3, 2.3)
        _style(ax_x, "n", "x")
        ax_x.legend(fontsize=plots.FONT_SIZE - 1, frameon=False, loc="upper left")
        ax_x.set_title(
            "$\\bar{x}_n = (1-\\alpha)\\,\\bar{x}_{n-1} + \\alpha\\,x_n$", fontsize=plots.TITLE_SIZE
        )

        def update(alpha):
            w = ema_weights(alpha, n_weights)
            for bar, h in zip(bars, w.weights, strict=True):
                bar.set_height(h)
            cum.set_ydata(np.cumsum(w.weights))
            note.set_text(  # plain text: mathtext would be parsed again on every move
                f"α = {alpha:.2f}\n"
                f"sum of these {n_weights} = {w.weights.sum():.3f}\n"
                f"+ (1−α)^{n_weights} left on x̄0 = {w.residual:.3f}\n"
                f"= {w.total:.3f}"
            )
            avg.set_ydata(ema(x, alpha))
            return [*bars, cum, legend_w, note, avg]

        return update

    return widgets.live(
        draw, figsize=(10.5, 4.2), subplots=(1, 2), alpha=widgets.alpha_slider(alpha)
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


@functools.lru_cache(maxsize=512)
def _gridworld_td(gamma: float, alpha: float, n_episodes: int, rng: int):
    env, policy, episodes = gridworld_setup(n_episodes, rng)
    _, values = td0_episode_values(episodes, alpha, gamma, env.mdp.states)
    try:
        exact = policy_evaluation(env.mdp, policy, gamma, method="exact").V
    except ValueError as err:  # gamma = 1 with a policy that need not end (not this one)
        return values, str(err), None
    cells = [i for i, s in enumerate(env.mdp.states) if plots.is_cell(s)]
    rms = np.sqrt(np.mean((values[:, cells] - exact[cells]) ** 2, axis=1))
    return values, exact, rms


def gridworld_td(
    gamma: float, alpha: float = 0.1, n_episodes: int = 500, rng: int = 0
) -> tuple[np.ndarray, np.ndarray | str, np.ndarray | None]:
    """TD(0) on :func:`gridworld_setup`'s episodes for γ, cached per (γ, α).

    Returns ``(values, exact, rms)``: the TD values after every episode (``(n_episodes + 1, S)``,
    states ``env.mdp.states``), the exact ``v_π`` (or the reason there is none, then ``rms`` is
    None) and the RMS error over the grid cells after every episode.
    """
    gamma, alpha = check_gamma(gamma), check_alpha(alpha)
    return _gridworld_td(slider_key(gamma), slider_key(alpha), n_episodes, rng)


def grid_text(env, values, fmt: str = "{:+.3f}") -> str:
    """A grid world's values as text, top row first (as on the slides); walls ``#``.

    ``values``: ``{(x, y): number}`` (e.g. ``PlanResult.table()`` or ``TDResult.V``); a cell
    without a value shows ``-``.
    """
    return values_text(env, lambda cell, _label: lookup(values, cell), fmt)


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
    mdp = env.mdp
    grid = [i for i, s in enumerate(mdp.states) if plots.is_cell(s)]
    cells = [mdp.states[i] for i in grid]
    x = np.arange(n_episodes + 1)

    def draw(fig, gamma, episodes):
        ax_v, ax_e = fig.subplots(1, 2, width_ratios=(1.35, 1))
        values, _, _ = gridworld_td(gamma, alpha, n_episodes, rng)
        view = plots.grid_values(
            ax_v,
            {s: float(values[episodes, i]) for s, i in zip(cells, grid, strict=True)},
            env.walls,
            cells=cells,
            vmin=-1.0,
            vmax=1.0,
            title=f"TD(0), α = {alpha:g}   (exact vπ)",
        )
        arrows = plots.grid_policy(ax_v, policy).artists  # drawn over the (animated) cells
        for text in view.texts.values():
            text.set_fontsize(plots.LABEL_SIZE - 2)  # two lines per cell
        ax_v.set_xticks([])
        ax_v.set_yticks([])
        ax_v.set_xlabel(" ", fontsize=plots.LABEL_SIZE)  # room for the text below the grid
        below = ax_v.text(  # an Axes text: the axis would draw its label into the background
            0.5,
            -0.03,
            "",
            transform=ax_v.transAxes,
            ha="center",
            va="top",
            fontsize=plots.LABEL_SIZE,
        )

        (curve,) = ax_e.plot(x, np.zeros_like(x, dtype=float), color=BLUE, lw=2)
        (mark,) = ax_e.plot([episodes], [0.0], "o", color=RED, ms=9)
        note = ax_e.text(
            0.97,
            0.95,
            "",
            transform=ax_e.transAxes,
            ha="right",
            va="top",
            fontsize=plots.FONT_SIZE,
            color=RED,
        )
        ax_e.set_xlim(0, n_episodes)
        ax_e.set_ylim(0, 1.0)
        _style(ax_e, "episodes", "RMS error")
        ax_e.set_title("RMS error of TD(0) vs exact vπ", fontsize=plots.TITLE_SIZE)
        message = plots.no_answer(ax_e, "")
        message.set_visible(False)

        def update(gamma, episodes):
            values, exact, rms = gridworld_td(gamma, alpha, n_episodes, rng)
            row = values[episodes]
            changed = view.update({s: float(row[i]) for s, i in zip(cells, grid, strict=True)})
            below.set_text(f"γ = {gamma:.2f}, after {episodes} episodes")
            if rms is None:  # no exact answer: say why instead of numbers
                message.set_text(exact)
                message.set_visible(True)
                curve.set_visible(False)
                mark.set_visible(False)
                note.set_text("")
            else:
                for s, i in zip(cells, grid, strict=True):  # TD value, and v_pi in brackets
                    view.texts[s].set_text(f"{row[i] + 0.0:+.2f}\n({exact[i] + 0.0:+.2f})")
                message.set_visible(False)
                curve.set_visible(True)
                mark.set_visible(True)
                curve.set_ydata(rms)
                mark.set_data([episodes], [rms[episodes]])
                note.set_text(f"after {episodes} episodes: {rms[episodes]:.3f}")
            return [*changed, *arrows, below, curve, mark, note, message]

        return update

    return widgets.live(
        draw,
        figsize=(10.5, 4.4),
        subplots=None,
        gamma=widgets.gamma_slider(gamma),
        episodes=widgets.int_slider("episodes", 0, n_episodes, episodes),
    )


# ----------------------------------------------------------------------------- random walk
@functools.lru_cache(maxsize=2)
def _rms_grid(runs: int, episodes: int, rng: int):
    cmp = mc_vs_td_random_walk(ALPHA_GRID, ALPHA_GRID, runs=runs, episodes=episodes, rng=rng)
    rows = {(m, slider_key(a)): cmp.rms[(m, float(a))] for m in ("TD", "MC") for a in ALPHA_GRID}
    return cmp.episodes, rows


@functools.lru_cache(maxsize=64)
def _rms_single(method: str, alpha: float, runs: int, episodes: int, rng: int) -> np.ndarray:
    td, mc = ((alpha,), ()) if method == "TD" else ((), (alpha,))
    cmp = mc_vs_td_random_walk(td, mc, runs=runs, episodes=episodes, rng=rng)
    return cmp.rms[(method, alpha)]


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
    x, rows = _rms_grid(runs, episodes, rng)
    if (method, alpha) in rows:
        return x, rows[(method, alpha)]
    return x, _rms_single(method, alpha, runs, episodes, rng)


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


def mc_vs_td_demo(
    td_alpha: float = 0.1,
    mc_alpha: float = 0.02,
    runs: int = 100,
    episodes: int = 100,
    rng: int = 0,
) -> widgets.LiveFigure:
    """Sutton & Barto's random walk (Example 6.2, Figure 6.2) with one α slider per method.

    Left: one TD(0) run with the TD α, values after 0, 1, 10, 100 episodes against the true
    values 1/6 .. 5/6. Right: RMS error (over the 5 states, averaged over ``runs`` runs) after
    each episode, TD(0) and constant-α Monte-Carlo (first visit), each with its own α.
    """
    episodes = check_int("episodes", episodes, max(SNAPSHOTS), 1000)
    snaps = [e for e in SNAPSHOTS if e <= episodes]
    true = np.arange(1, 6) / 6
    xs = np.arange(1, 6)
    colors = [GREY, plots.OKABE_ITO["orange"], plots.OKABE_ITO["bluish green"], BLUE]

    top = 0.3  # a fixed scale (as the book's 0.25): the axes are never redrawn on a move

    def draw(axes, td_alpha, mc_alpha):
        ax_v, ax_e = axes
        vals = random_walk_td(td_alpha, episodes, rng)
        lines = []
        for e, c in zip(snaps, colors, strict=False):
            (ln,) = ax_v.plot(xs, vals[e], "o-", color=c, lw=2, ms=6, label=f"{e}")
            lines.append(ln)
        ax_v.plot(xs, true, "s--", color="black", lw=1.5, ms=5, label="true vπ")
        ax_v.set_xticks(xs, ["A", "B", "C", "D", "E"])
        ax_v.set_ylim(0, 1)
        _style(ax_v, "state", "estimated value (max)")
        ax_v.legend(
            title="after episodes",
            fontsize=plots.FONT_SIZE - 2,
            title_fontsize=plots.FONT_SIZE - 2,
            frameon=False,
            loc="lower right",
        )

        x, td = random_walk_rms("TD", td_alpha, runs, episodes, rng)
        _, mc = random_walk_rms("MC", mc_alpha, runs, episodes, rng)
        curves = plots.learning_curves(
            ax_e,
            {"TD(0)": td, "MC": mc},
            x=x,
            xlabel="episodes",
            ylabel="RMS error",
            ylim=(0.0, top),
            legend=False,
        )
        legend = ax_e.legend(
            title=f"RMS after {episodes} episodes",
            fontsize=plots.FONT_SIZE - 1,
            title_fontsize=plots.FONT_SIZE - 1,
            frameon=True,  # readable over a curve that stays high
            framealpha=0.85,
            edgecolor="none",
            loc="upper right",
        )
        ax_v.set_title("one TD(0) run (α of TD, V0 = 0.5)", fontsize=plots.TITLE_SIZE)
        ax_e.set_title(f"RMS error over A..E, mean of {runs} runs", fontsize=plots.TITLE_SIZE)
        off = ax_e.text(  # lower left: the curves start high and fall later
            0.03,
            0.04,
            "",
            transform=ax_e.transAxes,
            ha="left",
            va="bottom",
            fontsize=plots.FONT_SIZE - 1,
            color=RED,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8},
        )

        def update(td_alpha, mc_alpha):
            vals = random_walk_td(td_alpha, episodes, rng)
            for e, ln in zip(snaps, lines, strict=True):
                ln.set_ydata(vals[e])
            _, td = random_walk_rms("TD", td_alpha, runs, episodes, rng)
            _, mc = random_walk_rms("MC", mc_alpha, runs, episodes, rng)
            changed = list(lines)  # the legend (lower right) is static
            changed += curves.update({"TD(0)": td, "MC": mc})
            high = [f"{n} up to {float(c.max()):.2f}" for n, c in (("TD", td), ("MC", mc))]
            high = [h for h, c in zip(high, (td, mc), strict=True) if c.max() > top]
            off.set_text("above the plot:\n" + ", ".join(high) if high else "")
            legend.get_texts()[0].set_text(f"TD(0), α = {td_alpha:.2f}: {td[-1]:.3f}")
            legend.get_texts()[1].set_text(f"MC, α = {mc_alpha:.2f}: {mc[-1]:.3f}")
            return list(dict.fromkeys([*changed, legend, off]))

        return update

    td_slider = widgets.alpha_slider(td_alpha)
    td_slider.description = "α TD(0)"
    mc_slider = widgets.alpha_slider(mc_alpha)
    mc_slider.description = "α MC"
    return widgets.live(
        draw, figsize=(10.5, 4.4), subplots=(1, 2), td_alpha=td_slider, mc_alpha=mc_slider
    )


DEMOS = {
    "ema": ema_demo,
    "td_gridworld": td_gridworld_demo,
    "mc_vs_td": mc_vs_td_demo,
}
