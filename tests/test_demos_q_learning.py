"""The live plots and helpers of notebooks 05 and 06 (rlnotes.demos.q_learning): the numbers
they show (every slider of every demo is swept in test_slider_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from rlnotes import envs, plots
from rlnotes.control import q_learning
from rlnotes.demos import all_demos
from rlnotes.demos import q_learning as demos
from rlnotes.exploration import decaying
from rlnotes.mdp import q_value_iteration
from rlnotes.qtable import max_q_error


def _texts(ax):
    return [t.get_text() for t in ax.texts]


def test_registry():
    assert set(demos.DEMOS) == {"q_agent", "exploration"}
    assert {"q_learning.q_agent", "q_learning.exploration"} <= set(all_demos())


def test_agent_run_records_every_episode():
    """Q_snapshots[0] = Q0 = 0 (so max_a Q(start, a) = 0), the last snapshot is the final Q,
    v_start is max over the start's legal actions of every snapshot; cached per setting."""
    res, v_start = demos.agent_run(0.5, 0.9, 0.3)
    runs, episodes = demos.LIVE_RUNS, demos.LIVE_EPISODES
    assert res.Q_snapshots.shape == (episodes + 1, runs, 12, 5)
    assert v_start.shape == (runs, episodes + 1)
    np.testing.assert_array_equal(v_start[:, 0], 0.0)
    np.testing.assert_array_equal(res.Q_snapshots[-1], res.Q)
    s0 = res.mdp.index((1, 1))
    np.testing.assert_allclose(v_start[:, -1], res.Q[:, s0, :4].max(axis=1))
    assert demos.agent_run(0.5 + 1e-12, 0.9, 0.3)[0] is res  # one cache entry per slider step
    assert res.lengths.max() <= demos.MAX_STEPS


def test_q_agent_demo_shows_the_planner_value():
    """V*(1, 1) of the CS188 BookGrid at gamma = 0.9 is 0.491 (Q-value iteration; CS188's
    value iteration gives 0.49); at gamma = 0 it is 0 (no reward next to the start)."""
    lf = demos.q_agent_demo(episodes=0)
    ax_q, ax_v = lf.figure.axes[:2]
    note = next(t for t in _texts(ax_v) if t.startswith("after"))
    assert note == "after 0: mean +0.000\nV*(1, 1) = +0.491"
    # before any episode every Q is 0: the triangles all read 0.00 (never -0.00)
    assert {t for t in _texts(ax_q) if t} == {"0.00"}
    lf.sliders["gamma"].value = 0.0
    note = next(t for t in _texts(ax_v) if t.startswith("after"))
    assert note.endswith("V*(1, 1) = +0.000")
    lf.sliders["episodes"].value = demos.LIVE_EPISODES
    assert "after 80 episodes · α = 0.50 · γ = 0.00 · ε = 0.30" in ax_q.get_title()
    # gamma = 0: Q(s, exit) -> the exit's reward; the other Q's of run 1 stay near 0
    res, _ = demos.agent_run(0.5, 0.0, 0.3)
    q = plots.q_dict(res.mdp, res.Q[0], display=False)
    assert q[((4, 3), "exit")] == pytest.approx(1.0, abs=0.01)  # 1 - 0.5^n after n exits
    assert q[((4, 2), "exit")] == pytest.approx(-1.0, abs=0.01)


def test_q_update_lines_are_the_deck_example():
    """Deck 000's A-E grid, gamma = 1, alpha = 1/2, Q0 = 0, episode B -> C -> D -> exit twice:
    Q(B, east) = -0.5, Q(C, east) = -0.5, Q(D, exit) = 5; then -0.75, 1.75, 7.5."""
    mdp = envs.cross_grid().mdp
    episode = [("B", "east", "C", -1), ("C", "east", "D", -1), ("D", "exit", "x", 10)]
    lines, Q = demos.q_update_lines(mdp, episode * 2, alpha=0.5, gamma=1.0)
    assert len(lines) == 12
    assert lines[0] == "B, east, C, -1:  sample = R + γ max_a Q(C, a) = -1 + 1 · 0 = -1"
    assert lines[1] == "    Q(B, east) <- 0 + 0.5 · (-1 - 0) = -0.5"
    assert lines[4] == "D, exit, x, 10:  x is terminal: sample = R = 10"
    assert lines[9] == "    Q(C, east) <- -0.5 + 0.5 · (4 - (-0.5)) = 1.75"
    get = {(s, a): Q[mdp.index(s), mdp.action_index(a)] for s, a, _, _ in episode}
    assert get == {("B", "east"): -0.75, ("C", "east"): 1.75, ("D", "exit"): 7.5}
    assert np.isneginf(Q[mdp.index("B"), mdp.action_index("exit")])


def test_greedy_path_of_the_cliff_planner_is_13_steps():
    """Sutton & Barto, Example 6.6: the optimal path runs along the cliff edge, 13 steps,
    return -13."""
    cliff = envs.cliff_walking()
    plan = q_value_iteration(cliff.mdp, gamma=1.0)
    states, actions, total = demos.greedy_path(cliff.mdp, plan.Q)
    assert total == -13.0 and len(actions) == 13 and len(states) == 14
    assert states[0] == (1, 1) and states[-1] == (12, 1) and states[1] == (1, 2)
    assert demos.path_text(states[:2], actions[:1]) == "(1, 1) -north-> (1, 2)"


def test_discount_grid_and_exploration_runs():
    """DiscountGrid, noise 0, gamma = 0.9: V*(start) = 10 * 0.9^5 = 5.9049 (five moves, then
    the exit pays 10); the planner's greedy path ends at the +10 exit. With the exploration
    function k = 10 every run finds it; purely greedy from Q0 = 0 hardly any does (only a run
    whose first random walks stumble onto +10; seeded, 20 runs x 150 episodes)."""
    plan = demos.planner("discount_grid", 0.9)
    env = demos.discount_grid()
    assert plan.V[env.mdp.index((1, 2))] == pytest.approx(10 * 0.9**5)
    assert plan.V[env.mdp.index((3, 3))] == pytest.approx(1.0)
    states, _, total = demos.greedy_path(env.mdp, plan.Q)
    assert states[-2] == (5, 3) and total == 10.0
    returns, found = demos.exploration_runs("exploration", 10.0, episodes=150, runs=20)
    assert returns.shape == (20, 150) and found == 20
    assert returns[:, -20:].mean() == pytest.approx(10.0)
    _, found_greedy = demos.exploration_runs("epsilon", 0.0, episodes=150, runs=20)
    assert found_greedy <= 2
    with pytest.raises(ValueError, match="method"):
        demos.exploration_runs("boltzmann", 1.0)


def test_exploration_demo_legend_counts():
    lf = demos.exploration_demo(epsilon=0.1, k=10)
    labels = [t.get_text() for t in lf.figure.axes[0].get_legend().get_texts()]
    _, found = demos.exploration_runs("exploration", 10.0, episodes=150, runs=20)
    assert labels[2] == f"f(u, n) = u + 10/n: {found}/20 find +10"
    assert labels[0].startswith("ε-greedy, ε = 0.10: ")
    lf.sliders["epsilon"].value = 0.0  # decaying from 0 is plain greedy: no schedule error
    assert lf.last_error is None
    labels = [t.get_text() for t in lf.figure.axes[0].get_legend().get_texts()]
    _, greedy = demos.exploration_runs("epsilon", 0.0, episodes=150, runs=20)
    assert labels[1] == f"ε from 0.00 to 0: {greedy}/20 find +10"


def test_text_helpers_and_errors():
    """The BookGrid's V* at gamma = 0.9 (CS188: 0.64 0.74 0.85 / 0.57 0.57 / 0.49 0.43 0.48
    0.28) as text, top row first; its policy as arrows; '?' where every action ties."""
    book = envs.book_grid()
    plan = q_value_iteration(book.mdp, 0.9)
    assert demos.value_text(book, plan.table()).splitlines() == [
        "+0.645  +0.744  +0.848  +1.000",
        "+0.566    #     +0.572  -1.000",
        "+0.491  +0.431  +0.475  +0.277",
    ]
    assert demos.policy_text(book, plan.policy).splitlines() == [
        " >   >   >   * ",
        " ^   #   ^   * ",
        " ^   <   ^   < ",
    ]
    tied = {s: tuple(book.mdp.actions_in(s)) for s in book.mdp.states}
    assert demos.policy_text(book, tied).splitlines()[2] == " ?   ?   ?   ? "
    assert max_q_error(book.mdp, plan.Q, plan.Q)[0] == 0.0
    Q = plan.Q.copy()
    Q[book.mdp.index((3, 1)), 1] += 0.25
    err, pair = max_q_error(book.mdp, Q, plan.Q)
    assert err == pytest.approx(0.25) and pair == ((3, 1), "south")


def test_cost_q_figure_draws_costs_with_min_bold():
    """The swamp is a cost world: the figure shows -Q (costs >= 0), the colour bar says
    "cost (min)", and in each cell the smallest cost is bold."""
    sw = envs.swamp()
    plan = q_value_iteration(sw.mdp, gamma=0.97)
    view = demos.cost_q_figure(sw, plan.Q, "Q*", vmax=34)
    assert view.colorbar.ax.get_ylabel() == "cost (min)"
    start = view.texts[((1, 2), "north")], view.texts[((1, 2), "east")]
    assert start[0].get_text() == "7.2" and start[0].get_fontweight() == "bold"
    assert float(start[1].get_text()) > 7.2 and start[1].get_fontweight() == "normal"
    assert "goal" in _texts(view.ax)  # the start and swamp cells: outline, hatch and legend
    assert [t.get_text() for t in view.ax.get_legend().get_texts()] == ["start", "swamp"]
    assert sum(p.get_hatch() == "///" for p in view.ax.patches) == 3  # three swamp cells


def test_cliff_figure_titles_give_the_greedy_returns():
    cliff = envs.cliff_walking()
    res = q_learning(cliff, 30, 0.5, 1.0, 0.1, runs=2, rng=0)
    fig = demos.cliff_figure(cliff, {"Q-learning": res})
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    _, actions, total = demos.greedy_path(cliff.mdp, res.Q_mean)
    assert fig.axes[1].get_title() == (
        f"Q-learning: greedy path, {len(actions)} steps, return {total:+.0f}"
    )


def test_a_slider_line_is_one_batched_call_with_the_same_numbers():
    """An uncached arrow-key move of α computes LINE_AGENT values of the α line at once (the
    other sliders fixed), most of them ahead; each setting is bit for bit the plain
    q_learning call with its own seed (runs on default_rng(0).spawn(runs)), so the cache holds
    the same numbers as before. A jump of more than LINE_STEPS steps computes one setting."""
    env = envs.book_grid()
    lf = demos.q_agent_demo(alpha=0.5, gamma=0.83, epsilon=0.27)
    key = ("book_grid", 0.51, 0.83, 0.27, demos.LIVE_EPISODES, demos.LIVE_RUNS, 0, 25)
    assert key not in demos._AGENT_CACHE
    lf.sliders["alpha"].value = 0.51
    assert lf.last_error is None
    n_ahead = demos.LINE_AGENT - 1 - demos.LINE_AGENT // 8  # slider_window's split
    ahead = [round(0.51 + 0.01 * j, 6) for j in range(n_ahead)]
    for a in ahead:
        assert ("book_grid", a, 0.83, 0.27, *key[4:]) in demos._AGENT_CACHE
    res, v_start = demos.agent_run(ahead[-1], 0.83, 0.27)
    one = q_learning(env, 80, ahead[-1], 0.83, 0.27, 8, 0, record_Q_every=1, max_steps=25)
    for f in ("Q", "returns", "lengths", "visits", "truncated", "Q_snapshots"):
        assert np.array_equal(getattr(res, f), getattr(one, f)), f
    assert res.params["alpha"] == ahead[-1] and res.runs == 8
    np.testing.assert_array_equal(v_start[:, -1], one.Q[:, env.mdp.index((1, 1)), :4].max(axis=1))
    lf.sliders["epsilon"].value = 0.9  # a jump: this setting only
    assert ("book_grid", 0.51, 0.83, 0.9, *key[4:]) in demos._AGENT_CACHE
    assert ("book_grid", 0.51, 0.83, 0.91, *key[4:]) not in demos._AGENT_CACHE


def test_exploration_batch_is_each_setting_alone():
    """exploration_batch computes ε-greedy and lowered-ε items in one call, the exploration
    function in another: each item equals its own plain q_learning call (seed 0)."""
    env = demos.discount_grid()
    items = [("epsilon", 0.13), ("decaying", 0.13), ("exploration", 3.0), ("epsilon", 0.0)]
    out = demos.exploration_batch(items, episodes=30, runs=4)
    kws = [
        {"epsilon": 0.13},
        {"epsilon": decaying(0.13, 0.0, steps=30, kind="linear")},
        {"epsilon": None, "exploration": 3.0},
        {"epsilon": 0.0},
    ]
    for (returns, found), kw in zip(out, kws, strict=True):
        one = q_learning(env, 30, 0.5, 0.9, runs=4, rng=0, max_steps=25, **kw)
        assert np.array_equal(returns, one.returns) and found == demos.found_far_exit(one).sum()
    assert demos.exploration_runs("decaying", 0.13, episodes=30, runs=4)[0] is out[1][0]
