"""Live plots and text tables of notebook 00 (the decks' MDP reminder).

Four live figures, each one call in the notebook:

* :func:`value_iteration_demo` -- the 4x3 world (or the Berkeley BookGrid): ``V_k`` after
  ``k`` sweeps of ``V_{k+1}(s) <- max_a sum_s' p(s'|s,a) [r(s,a,s') + gamma V_k(s')]`` and the
  greedy policy of ``V_k``; sliders ``k``, ``gamma``, ``noise``.
* :func:`q_value_iteration_demo` -- the same world, ``Q_k(s, a)`` as four triangles per cell,
  ``Q_{k+1}(s,a) <- sum_s' p [r + gamma max_a' Q_k(s',a')]``; the best action's number is bold.
* :func:`policy_iteration_demo` -- the cost deck's swamp: "Iter: 0, 1, ...", the policy
  ``pi_i`` and its cost ``V^pi_i(s) = c(s, pi(s)) + gamma E V^pi_i(s')`` (min).
* :func:`finite_horizon_demo` -- the swamp with horizon ``T = 30``: ``V_t`` (cost with ``t``
  steps to go) and the greedy policy with ``t`` steps to go.

Each solver runs once per (world, gamma, noise), every sweep kept, and is cached; the step
slider only selects a row. A move redraws only the numbers, arrows and one title line, and
each figure keeps the PNGs of its last settings and draws the next one ahead
(:data:`rlnotes.demos._common.AHEAD`).

Also :func:`value_grid_text`, :func:`policy_grid_text` and :func:`layout_grid_text`, the printed
tables of the notebook.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from rlnotes import plots, widgets
from rlnotes._validate import check_int, check_probability
from rlnotes.envs import GridWorld, aima_4x3, book_grid, swamp
from rlnotes.mdp import (
    PlanResult,
    finite_horizon_value_iteration,
    greedy_policy,
    policy_iteration,
    q_from_v,
    q_value_iteration,
    value_iteration,
)
from rlnotes.plots._stamp import stamp_line
from rlnotes.widgets import slider_key

from ._common import AHEAD, CELL_NAMES, grid_cells

__all__ = [
    "DEMOS",
    "GAMMA_ONE_SWAMP",
    "layout_grid_text",
    "finite_horizon_demo",
    "policy_grid_text",
    "policy_iteration_demo",
    "q_value_iteration_demo",
    "value_grid_text",
    "value_iteration_demo",
]

#: The grid worlds the value-iteration demos know, with their defaults (gamma of the source).
WORLDS: dict[str, tuple[Callable[..., GridWorld], float]] = {
    "aima_4x3": (aima_4x3, 1.0),  # Russell & Norvig, Fig. 17.3: gamma = 1
    "book_grid": (book_grid, 0.9),  # Berkeley CS188: discount 0.9
}
INITIALS = {"north": "N", "south": "S", "east": "E", "west": "W", "exit": "X"}

#: The last sweep of the k sliders; the last iteration of the policy-iteration slider.
K_MAX, MAX_SHOWN = 50, 6

#: Shown instead of the plot when policy iteration on the swamp has no answer.
GAMMA_ONE_SWAMP = (
    "γ = 1: the swamp costs 1 per step for ever, so Vπ is infinite there and policy "
    "evaluation has no solution.\nTake γ < 1, or the horizon T = 30 (next plot)."
)


# ----------------------------------------------------------------------------- worlds, solvers
@functools.lru_cache(maxsize=256)
def grid_world(world: str, noise: float) -> GridWorld:
    """The named world (``"aima_4x3"``, ``"book_grid"``, ``"swamp"``) with this noise."""
    noise = check_probability(noise, "noise")
    if world == "swamp":
        return swamp(noise=noise)
    if world not in WORLDS:
        raise ValueError(f"world must be one of {[*WORLDS, 'swamp']}, got {world!r}")
    return WORLDS[world][0](noise=noise)


@functools.lru_cache(maxsize=4096)  # 1024 settings for each of the four planners
def _plan(planner: Callable[..., PlanResult], world: str, gamma: float, noise: float, *args):
    """``planner(mdp, *args, gamma)`` on the named world: value iteration (``history[k]`` is
    ``V_k``), Q-value iteration (``extra["Q_history"][k]``), policy iteration (exact
    evaluation) or the finite horizon (``args = (T,)``, ``history[t]`` is ``V_t``)."""
    return planner(grid_world(world, noise).mdp, *args, gamma)


@functools.lru_cache(maxsize=4096)
def _vi_step(world: str, gamma: float, noise: float, k: int) -> tuple[dict, dict]:
    """``V_k`` as ``{state: value}`` and the greedy policy of ``V_k`` (all ties)."""
    run = _plan(value_iteration, world, gamma, noise)
    mdp = run.mdp
    V = run.history[min(k, len(run.history) - 1)]
    return mdp.table(V), greedy_policy(mdp, q_from_v(mdp, V, gamma))


def _sweeps_text(run: PlanResult, k: int, gamma: float, noise: float) -> str:
    """The changing line of the value- and Q-value-iteration figures."""
    n = run.iterations
    sweeps = f"converged after {n} sweeps" if k >= n else f"converges in {n} sweeps"
    return f"k = {k} · {_settings(gamma, noise)} · {sweeps}"


def _settings(gamma: float, noise: float) -> str:
    return f"γ = {gamma:.2f} · noise {noise:.2f}"


def _live(state, views, headline: str, figsize, step: tuple[str, Any], gamma, noise):
    """The live figure of a demo: sliders ``step`` (``(name, slider)``: k, Iter or t), then
    ``gamma`` and ``noise``. ``state(**values)`` gives the data to draw and the line that
    changes with the sliders; ``views(ax, *data)`` draws the data once and returns
    ``update(*data)``. The static ``headline`` (the figure's suptitle, drawn once in the
    background) stands over that line (the Axes title): only the line is redrawn on a move.
    """

    def draw(ax, **values):
        *data, text = state(**values)
        update_views = views(ax, *data)
        ax.get_figure(root=True).suptitle(headline, fontsize=plots.TITLE_SIZE)
        ax.set_title(text, fontsize=plots.FONT_SIZE - 1)
        line = stamp_line(ax.title)

        def update(**values):
            *data, text = state(**values)
            line.set_text(text)
            return [*update_views(*data), line]

        return update

    gamma, noise = widgets.gamma_slider(gamma), widgets.noise_slider(noise)
    return widgets.live(draw, figsize=figsize, **AHEAD, **dict([step]), gamma=gamma, noise=noise)


def _sweeps_live(state, views, headline, figsize, world, k, gamma, noise) -> widgets.LiveFigure:
    """The live figure of the value- and Q-value-iteration demos: sliders k, gamma, noise."""
    gamma = WORLDS[world][1] if gamma is None and world in WORLDS else gamma
    k_slider = widgets.int_slider("k", 0, K_MAX, check_int("k", k, 0, K_MAX), "k sweeps")
    return _live(state, views, headline, figsize, ("k", k_slider), gamma, noise)


# ----------------------------------------------------------------------------- 4x3: V_k
def value_iteration_demo(
    world: str = "aima_4x3",
    *,
    k: int = 5,
    gamma: float | None = None,
    noise: float = 0.2,
) -> widgets.LiveFigure:
    """``V_k`` and the greedy policy of ``V_k`` on the 4x3 world, ``k = 0 .. K_MAX``.

    ``world``: ``"aima_4x3"`` (living reward -0.04, default gamma 1) or ``"book_grid"``
    (living reward 0, default gamma 0.9). Sliders: ``k`` (sweeps), ``gamma``, ``noise``.
    Colours are fixed to [-1, 1] (value, max); all tied greedy actions get an arrow.
    """
    walls = grid_world(world, noise).walls

    def state(k, gamma, noise):
        g, p = slider_key(gamma), slider_key(noise)
        V, pi = _vi_step(world, g, p, k)
        return V, pi, _sweeps_text(_plan(value_iteration, world, g, p), k, gamma, noise)

    def views(ax, V, pi):
        values = plots.grid_values(ax, V, walls=walls, vmin=-1.0, vmax=1.0, fmt="{:.2f}")
        policy = plots.grid_policy(ax, pi)
        return lambda V, pi: [*values.update(V), *policy.update(pi)]

    headline = "Vₖ after k sweeps and its greedy policy"
    return _sweeps_live(state, views, headline, (8.0, 5.6), world, k, gamma, noise)


# ----------------------------------------------------------------------------- 4x3: Q_k
def q_value_iteration_demo(
    world: str = "aima_4x3",
    *,
    k: int = 5,
    gamma: float | None = None,
    noise: float = 0.2,
) -> widgets.LiveFigure:
    """``Q_k(s, a)`` of Q-value iteration on the 4x3 world, ``k = 0 .. K_MAX``.

    North triangle on top, east on the right, ...; an exit cell is one square (its one action);
    the best action of each cell is written in bold (``pi(s) = argmax_a Q_k(s, a)``).
    """
    walls = grid_world(world, noise).walls

    def state(k, gamma, noise):
        run = _plan(q_value_iteration, world, slider_key(gamma), slider_key(noise))
        qh = run.extra["Q_history"]
        return plots.q_dict(run.mdp, qh[min(k, len(qh) - 1)]), _sweeps_text(run, k, gamma, noise)

    def views(ax, Q):
        return plots.grid_q_values(ax, Q, walls=walls, vmin=-1.0, vmax=1.0, fmt="{:.2f}").update

    headline = "Qₖ(s, a) after k sweeps (bold: the best action)"
    return _sweeps_live(state, views, headline, (8.5, 5.8), world, k, gamma, noise)


# ----------------------------------------------------------------------------- swamp
def _moves_only(env: GridWorld, policy: Mapping[Any, Any]) -> dict:
    """The policy without the swamp cells (every action there stays: no arrow to draw)."""
    return {s: a for s, a in policy.items() if env.layout_cells.get(env.positions.get(s)) != "W"}


def _swamp_views(ax, env: GridWorld, costs: dict, pi: dict, vmax: float, cells=None):
    """The swamp's costs (min, colours fixed to [0, vmax]) with the names "start", "goal",
    "swamp" in the corners of their cells, and the policy's arrows."""
    names = {c: CELL_NAMES[t] for c, t in env.layout_cells.items() if t in CELL_NAMES}
    values = plots.grid_values(ax, costs, walls=env.walls, cells=cells, cost=True, fmt="{:.1f}",
                               vmin=0.0, vmax=float(vmax), labels=names)  # fmt: skip
    return values, plots.grid_policy(ax, pi)


def policy_iteration_demo(
    *,
    iteration: int = 0,
    gamma: float = 0.97,
    noise: float = 0.2,
) -> widgets.LiveFigure:
    """Policy iteration on the swamp (deck 001): "Iter: i", ``pi_i`` and its cost ``V^pi_i``.

    Iteration 0 is the first legal action everywhere (north); each next policy is
    ``pi+(s) = argmin_a c(s, a) + gamma E V^pi(s')``. Beyond the last iteration the stable policy
    stays. At gamma = 1 there is no answer (the swamp costs for ever): a message says so.
    The slider shows Iter 0 .. :data:`MAX_SHOWN`. Colours are fixed to [0, 30] (cost, min; 30
    as the horizon T): costs above are the darkest red, their numbers written in.
    """
    env = grid_world("swamp", noise)
    cells = [s for s in env.mdp.states if plots.is_cell(s)]

    def state(iteration, gamma, noise):
        """``(costs, policy, line)`` of "Iter: iteration"; ``None``s at gamma = 1."""
        if slider_key(gamma) >= 1.0:
            return None, None, f"Iter: {iteration} · {_settings(gamma, noise)} · no answer"
        run = _plan(policy_iteration, "swamp", slider_key(gamma), slider_key(noise))
        pols, vals = run.extra["policies"], run.extra["values"]
        last = len(pols) - 1
        i = min(iteration, last)
        costs = run.mdp.table(run.mdp.to_display(vals[i]))
        if iteration < last:
            status = "π+ ≠ π: go on"
        elif iteration == last:
            status = "π+ = π: done"
        else:
            status = f"done at Iter: {last}"
        text = f"Iter: {iteration} · {_settings(gamma, noise)} · start cost {costs[(1, 2)]:.2f} · "
        return costs, _moves_only(env, pols[i]), text + status

    def views(ax, costs, pi):
        values, policy = _swamp_views(ax, env, costs or {}, pi or {}, 30.0, cells)
        message = plots.no_answer(ax, GAMMA_ONE_SWAMP)

        def update(costs, pi):
            message.set_visible(costs is None)
            if costs is None:  # the numbers and corner names hidden: only the message
                return [*values.set_visible(False), *policy.set_visible(False), message]
            values.set_visible(True)
            return [*values.update(costs), *policy.update(pi), message]

        return update

    start = check_int("iteration", iteration, 0, MAX_SHOWN)
    step = ("iteration", widgets.int_slider("iteration", 0, MAX_SHOWN, start, "Iter"))
    headline = "Policy iteration: πᵢ and its cost Vπ(s) (min)"
    return _live(state, views, headline, (8.0, 4.6), step, gamma, noise)


def finite_horizon_demo(
    *,
    horizon: int = 30,
    t: int | None = None,
    gamma: float = 1.0,
    noise: float = 0.2,
) -> widgets.LiveFigure:
    """Finite-horizon value iteration on the swamp: ``V_t`` (cost with ``t`` steps to go).

    ``V_0 = 0``, ``V_{t+1}(s) = min_a c(s, a) + gamma E V_t(s')``; the arrows are the best first
    action with ``t`` steps to go. Colours fixed to [0, horizon] (cost, min).
    """
    horizon = check_int("horizon", horizon, 1)
    t = horizon if t is None else check_int("t", t, 0, horizon)
    env = grid_world("swamp", noise)

    def state(t, gamma, noise):
        plan = finite_horizon_value_iteration
        run = _plan(plan, "swamp", slider_key(gamma), slider_key(noise), horizon)
        costs = run.mdp.table(run.mdp.to_display(run.history[t]))
        pi = _moves_only(env, run.extra["policies"][t - 1]) if t > 0 else {}
        return costs, pi, f"t = {t} · {_settings(gamma, noise)} · start cost {costs[(1, 2)]:.2f}"

    def views(ax, costs, pi):
        values, policy = _swamp_views(ax, env, costs, pi, horizon)
        return lambda costs, pi: [*values.update(costs), *policy.update(pi)]

    headline = f"Horizon T = {horizon}: Vₜ, cost (min) with t steps to go"
    step = ("t", widgets.int_slider("t", 0, horizon, t, "t steps to go"))
    return _live(state, views, headline, (8.0, 4.6), step, gamma, noise)


DEMOS = {
    "value_iteration_demo": value_iteration_demo,
    "q_value_iteration_demo": q_value_iteration_demo,
    "policy_iteration_demo": policy_iteration_demo,
    "finite_horizon_demo": finite_horizon_demo,
}


# ----------------------------------------------------------------------------- printed tables
def _grid_rows(env: GridWorld, cell_text: Callable[[Any, str], str], width: int) -> str:
    """A table with ``x = ..`` columns and ``y = ..`` rows; walls ``####``."""

    def text(_cell, token, state):
        return "####" if token == "#" else cell_text(state, token)

    head = " " * 4 + "".join(f"{f'x={x}':>{width}}" for x in range(1, env.width + 1))
    rows = grid_cells(env, text)
    lines = [
        f"y={env.height - i} " + "".join(f"{t:>{width}}" for t in row) for i, row in enumerate(rows)
    ]
    return "\n".join([head, *lines])


def value_grid_text(env: GridWorld, values: np.ndarray, fmt: str = "{:.3f}", width: int = 8) -> str:
    """The values of a grid world as text, top row first, walls ``####``.

    ``values``: ``(S,)`` in the convention to show (``env.mdp.to_display(res.V)`` for costs).
    Columns ``x = 1 ..``, rows ``y = height .. 1``, as on the slides.
    """
    table = env.mdp.table(np.asarray(values, dtype=float))
    return _grid_rows(env, lambda s, _tok: fmt.format(table[s] + 0.0), width)


def policy_grid_text(env: GridWorld, policy: Mapping[Any, Any], width: int = 8) -> str:
    """A policy ``{state: action or tuple of tied actions}`` as text, top row first.

    One action is written as its name (``east``, ``exit``: unambiguous in any font, where
    arrow glyphs come out tiny); tied actions as initials, ``N/S/E/W``. The swamp's goal
    shows ``goal``, its swamp cells ``swamp``; ``.`` is a state without an action.
    """

    def text(state, token):
        if token in ("G", "W"):
            return CELL_NAMES[token]
        acts = policy.get(state, ())
        acts = (acts,) if isinstance(acts, str) else tuple(acts)
        if len(acts) == 1:
            return str(acts[0])
        return "/".join(INITIALS[a] for a in acts) or "."

    return _grid_rows(env, text, width)


def layout_grid_text(env: GridWorld, width: int = 8) -> str:
    """The layout as text: ``start``, ``goal``, ``swamp``, exits with their reward, ``.`` free."""

    def text(state, token):
        if token in CELL_NAMES:
            return CELL_NAMES[token]
        cell = env.positions[state]
        return f"{env.exits[cell]:+g}" if cell in env.exits else "."

    return _grid_rows(env, text, width)
