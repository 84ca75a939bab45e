"""Live plots of notebook 03, direct (Monte-Carlo) evaluation of a fixed policy (deck 000
"Direct evaluation from episodes", deck 001 "Monte Carlo Evaluation").

The agent runs the slides' policy in Russell & Norvig's 4x3 world (:func:`rlnotes.envs.aima_4x3`,
noise 0.2, -0.04 per move); the value of a state is the average of the returns that followed
its visits. The episodes are drawn once (seeded), and a slider of :func:`mc_convergence_demo`
(the estimates after ``M`` episodes against the exact ``v^pi``) or :func:`constant_alpha_demo`
(the sample average against a constant step ``alpha``) only selects: one ``mc_curves`` call
per new slider value (~0.5 ms, cached), so a move costs the drawing.
"""

from __future__ import annotations

import functools
from typing import Any

import ipywidgets as ipw
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from rlnotes import plots, widgets
from rlnotes.envs import AIMA_4X3_POLICY, aima_4x3
from rlnotes.envs.gridworld import GridWorld
from rlnotes.experience import Episode
from rlnotes.mc import EpisodeArrays, MCCurves, episode_arrays, mc_curves
from rlnotes.mdp import policy_evaluation
from rlnotes.plots._stamp import stamp_line, stamp_text
from rlnotes.rollouts import rollouts
from rlnotes.widgets import slider_key

from ._common import AHEAD, note

__all__ = ["DEMOS", "N_EPISODES", "RN_POLICY", "constant_alpha_demo", "estimate_ylim"]
__all__ += ["exact_values", "first_every_figure", "mc_convergence_demo", "policy_figure"]
__all__ += ["sampled_episodes"]

#: The input policy of deck 000 "Direct evaluation from episodes" (Russell & Norvig's optimal
#: policy of the 4x3 world, Fig. 17.2): row 3 east to the +1, (1, 2) and (3, 2) north, row 1:
#: (1, 1) north, the rest west; exits exit.
RN_POLICY: dict[tuple[int, int], str] = dict(AIMA_4X3_POLICY)

#: Episodes drawn once per demo (all start in (1, 1), as the slides' trials).
N_EPISODES = 500

VARIANTS = {"first-visit": True, "every-visit": False}

#: The states whose estimates are drawn over the episodes: the start (1, 1), visited in every
#: episode, and (3, 2), which few episodes reach.
TRACKED = ((1, 1), (3, 2))


# ----------------------------------------------------------------------------- computations
@functools.lru_cache(maxsize=4)
def sampled_episodes(
    n: int = N_EPISODES, seed: int = 0
) -> tuple[GridWorld, list[Episode], EpisodeArrays]:
    """``n`` episodes of :data:`RN_POLICY` in ``aima_4x3()`` (seeded), and their arrays."""
    env = aima_4x3()
    episodes = rollouts(env.mdp, RN_POLICY, n, rng=seed)  # sampled from the true model
    return env, episodes, episode_arrays(episodes, env.mdp.states)


@functools.lru_cache(maxsize=128)
def exact_values(gamma: float) -> dict:
    """``{state: v^pi(s)}`` of :data:`RN_POLICY` in the true 4x3 model (exact solve)."""
    mdp = aima_4x3().mdp
    return mdp.table(policy_evaluation(mdp, RN_POLICY, gamma, method="exact").V)


@functools.lru_cache(maxsize=512)
def _curves(gamma: float, first_visit: bool, alpha: float | None, n: int, seed: int) -> MCCurves:
    _, _, arrays = sampled_episodes(n, seed)
    return mc_curves(arrays, gamma, first_visit=first_visit, alpha=alpha)


def estimate_ylim(
    states: tuple = TRACKED, n: int = N_EPISODES, seed: int = 0
) -> tuple[float, float]:
    """A fixed y range for the estimate curves (a move never rescales them, so the Axes is
    never redrawn whole): every estimate of ``states`` and their ``v^pi`` for gamma = 0, 0.1,
    ..., 1, both variants, padded by 5 % (the tests check that every slider position fits)."""
    env, _, _ = sampled_episodes(n, seed)
    cols = [env.mdp.index(s) for s in states]
    lo, hi = 0.0, 0.0
    for g in np.linspace(0.0, 1.0, 11):
        for fv in VARIANTS.values():
            V = _curves(slider_key(g), fv, None, n, seed).V[:, cols]
            lo, hi = min(lo, float(np.nanmin(V))), max(hi, float(np.nanmax(V)))
        exact = [exact_values(slider_key(g))[s] for s in states]
        lo, hi = min(lo, *exact), max(hi, *exact)
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


# ----------------------------------------------------------------------------- demo 1
def _cells_panel(ax, env: GridWorld, cells: list) -> tuple:
    """The estimates as a grid (numbers a little up), and under each number two small lines
    ``below[cell]``, the exact ``v^pi`` and the count ``N``: cached bitmaps, so that a move
    redraws only the strings it changes (gamma changes ``v^pi``, the episodes ``N``)."""
    grid = plots.grid_values(ax, {}, walls=env.walls, cells=cells, vmin=-1.0, vmax=1.0)
    small = {"va": "bottom", "ha": "center", "fontsize": plots.SMALL_SIZE}
    below = {}
    for x, y in cells:
        grid.texts[(x, y)].set_position((x, y + 0.17))
        below[(x, y)] = (stamp_text(ax, x, y - 0.2, "", **small),
                         stamp_text(ax, x, y - 0.44, "", **small))  # fmt: skip
    return grid, below


def _tracked_panel(ax, mc: MCCurves, exact: dict, cols: list, ylim, episodes: int) -> tuple:
    """The estimates of :data:`TRACKED` after every episode (log scale) and their exact
    ``v^pi`` (dashed), a static legend above; the curves, the dashed lines, a marker at M."""
    names = [f"V({x}, {y})" for x, y in TRACKED]
    curves = plots.learning_curves(ax, {n: mc.V[:, j] for n, j in zip(names, cols)},
                                   xlabel="episodes M", ylabel="estimate (value, max)",
                                   ylim=ylim, legend=False)  # fmt: skip
    ax.set_xscale("log")
    lines = [curves.lines[name] for name in names]
    exact_lines = [ax.axhline(exact[c], color=line.get_color(), ls="--", lw=1.5)
                   for c, line in zip(TRACKED, lines)]  # fmt: skip
    exact_key = Line2D([], [], color="grey", ls="--", lw=1.5)
    ax.legend([*lines, exact_key], [*names, "exact $v^\\pi$"], fontsize=plots.FONT_SIZE - 1,
              frameon=False, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3)  # fmt: skip
    return curves, exact_lines, ax.axvline(episodes, color="grey", lw=1.5, ls=":")


def mc_convergence_demo(
    gamma: float = 1.0, episodes: int = 20, n: int = N_EPISODES, seed: int = 0
) -> widgets.LiveFigure:
    """MC estimates of the 4x3 world under :data:`RN_POLICY` after ``M`` episodes vs the exact
    policy evaluation; right: the estimates of :data:`TRACKED` as ``M`` grows (log scale) with
    their exact ``v^pi`` (dashed).

    Each cell shows the estimate (large), and below it ``v^pi`` and the number ``N`` of returns
    averaged; "–" = no return yet. With every episode starting in (1, 1), the
    policy never reaches (3, 1) and (4, 1): no return, no estimate.
    """
    env, _, _ = sampled_episodes(n, seed)
    cells = [s for s in env.mdp.states if plots.is_cell(s)]
    index = {s: i for i, s in enumerate(env.mdp.states)}
    cols = [index[c] for c in TRACKED]

    def draw(axes: Any, gamma: float, episodes: int, visits: str) -> Any:
        grid, below = _cells_panel(axes[0], env, cells)
        stamp_line(axes[0].title)  # "first-visit MC after M = 20": only M's word redrawn
        mc0 = _curves(slider_key(gamma), VARIANTS[visits], None, n, seed)
        ylim = estimate_ylim(TRACKED, n, seed)
        exact = exact_values(slider_key(gamma))
        curves, exact_lines, marker = _tracked_panel(axes[1], mc0, exact, cols, ylim, episodes)
        legend = axes[1].get_legend()  # static, in the background

        def update(gamma: float, episodes: int, visits: str) -> list:
            g, k = slider_key(gamma), int(episodes)
            mc, exact = _curves(g, VARIANTS[visits], None, n, seed), exact_values(g)
            V, N = mc.V[k - 1], mc.N[k - 1]
            table = {c: V[index[c]] for c in cells if N[index[c]] > 0}
            changed = grid.update(table, title=f"{visits} MC after M = {k}")
            for c, (v_text, n_text) in below.items():
                v_text.set_text(f"vπ {round(exact[c], 2) + 0.0:+.2f}")  # never "-0.00"
                n_text.set_text(f"N {int(N[index[c]])}")
                for text in (v_text, n_text):
                    text.set_color(grid.texts[c].get_color())
                changed += [v_text, n_text]
            series = dict(zip(curves.lines, (mc.V[:, j] for j in cols)))
            changed += [a for a in curves.update(series) if a is not legend]
            for line, c in zip(exact_lines, TRACKED):
                line.set_ydata([exact[c], exact[c]])
            marker.set_xdata([k, k])
            return [*changed, *exact_lines, marker]

        return update

    sliders = {
        "gamma": widgets.gamma_slider(gamma),
        "episodes": widgets.int_slider("episodes", 1, n, episodes, description="M episodes"),
        "visits": ipw.ToggleButtons(
            options=list(VARIANTS), value="first-visit", description="visits"
        ),
    }
    return widgets.live(draw, figsize=(12.5, 4.6), subplots=(1, 2), **AHEAD, **sliders)


# ----------------------------------------------------------------------------- demo 2
def constant_alpha_demo(
    alpha: float = 0.1,
    state: tuple[int, int] = (1, 1),
    gamma: float = 1.0,
    n: int = N_EPISODES,
    seed: int = 0,
) -> widgets.LiveFigure:
    """One state's first-visit estimate over the episodes: the sample average
    ``average(Returns(s))`` vs the constant step ``V(s) <- V(s) + alpha (G_t - V(s))`` from
    ``V(s) = 0``, and the exact ``v^pi(s)`` (dashed). Slider: ``alpha``."""
    env, _, _ = sampled_episodes(n, seed)
    j = env.mdp.index(state)
    g = slider_key(gamma)
    exact = exact_values(g)[state]
    label = f"({state[0]}, {state[1]})"

    def estimates(alpha: float | None) -> np.ndarray:  # alpha None: sample averages
        return _curves(g, True, alpha, n, seed).V[:, j]

    every = estimates(1.0)  # alpha = 1: V is the last return
    lo, hi = min(0.0, float(np.nanmin(every))), max(0.0, float(np.nanmax(every)))
    pad = 0.05 * (hi - lo) or 0.5
    ylim = (lo - pad, hi + pad)  # every estimate is a mix of V0 = 0 and returns: inside

    def draw(ax: Any, alpha: float) -> Any:
        names = ("sample average (1/N)", "constant α")
        data = {names[0]: estimates(None), names[1]: estimates(slider_key(alpha))}
        title = f"first-visit MC of V{label}, γ = {g:.2f}: V(s) ← V(s) + α (G − V(s))"
        ylabel = f"V{label} (value, max)"
        curves = plots.learning_curves(ax, data, xlabel="episodes M", ylabel=ylabel, ylim=ylim,
                                       title=title, legend=False)  # fmt: skip
        ax.axhline(exact, color="black", ls="--", lw=1.5, label=f"exact $v^\\pi$ = {exact:+.3f}")
        # outside the Axes, right: the curves never cover it (it stays in the background)
        legend = ax.legend(fontsize=plots.FONT_SIZE - 1, frameon=False, loc="upper left",
                           bbox_to_anchor=(1.01, 1))  # fmt: skip
        color = curves.lines[names[1]].get_color()
        shown = note(ax, 1.03, 0.62, "left", "baseline", color=color, fontsize=plots.LABEL_SIZE)

        def update(alpha: float) -> list:  # the sample average never changes: background
            const = {names[1]: estimates(slider_key(alpha))}
            changed = [a for a in curves.update(const) if a is not legend]  # static: α in `shown`
            shown.set_text(f"α = {alpha:.2f}")
            return [*changed, shown]

        return update

    return widgets.live(draw, figsize=(11, 4.6), **AHEAD, alpha=widgets.alpha_slider(alpha))


# ----------------------------------------------------------------------------- static figures
def policy_figure(env: GridWorld | None = None):
    """The input policy :data:`RN_POLICY` on the 4x3 world, its exits labelled with their
    rewards (+1, -1). Returns the view (``plots.show(view)`` displays it)."""
    env = aima_4x3() if env is None else env
    return plots.grid_policy(None, RN_POLICY, walls=env.walls, title="input policy π",
                             exits=env.exits)  # fmt: skip


def first_every_figure(first: Any, every: Any, env: GridWorld | None = None, label: str = ""):
    """First-visit and every-visit values side by side (value, max; colours fixed to
    [-1, 1]); the cells where they differ are outlined in both panels, with the difference
    written under the number (on the slides' three trials: (1, 2) 0.76 vs 0.79, (1, 3) 0.80
    vs 0.83). Returns the Figure."""
    env = aima_4x3() if env is None else env
    fig, axes = plots.new_figure((12, 4.4), ncols=2)
    cells = [s for s in env.mdp.states if plots.is_cell(s)]
    differ = {s for s in cells if s in first.V and s in every.V
              and abs(every.V[s] - first.V[s]) >= 5e-3}  # fmt: skip
    for ax, res, name, bar in (
        (axes[0], first, "first-visit", False),
        (axes[1], every, "every-visit", True),
    ):
        plots.grid_values(ax, res.V, env.walls, cells=cells, vmin=-1, vmax=1, colorbar=bar,
                          title=f"{name}{', ' + label if label else ''}")  # fmt: skip
        for x, y in differ:
            ax.add_patch(Rectangle((x - 0.46, y - 0.46), 0.92, 0.92, fill=False, lw=4,
                                   edgecolor=plots.OKABE_ITO["orange"], zorder=5))  # fmt: skip
            if bar:
                d = every.V[(x, y)] - first.V[(x, y)]
                ax.text(x, y - 0.3, f"Δ {d:+.2f}", ha="center", va="center",
                        fontsize=plots.SMALL_SIZE, color="white", zorder=6)  # fmt: skip
    fig.suptitle("outlined: the states visited twice in a trial, where the two differ",
                 fontsize=plots.FONT_SIZE)  # fmt: skip
    return fig


DEMOS = {
    "mc_convergence_demo": mc_convergence_demo,
    "constant_alpha_demo": constant_alpha_demo,
}
