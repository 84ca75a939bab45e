"""Known pitfalls of peer projects, one test each (the others live beside their module):

- first- vs every-visit on revisiting episodes: tests/test_mc.py (russell_norvig_first_vs_every
  and every_visit_n_has_no_relation_to_m);
- argmax ties broken uniformly: tests/test_control.py and tests/test_bandits.py; ties kept by
  the planner: tests/test_mdp.py (hand_solved_gamma_one);
- terminal bootstrapping under optimistic initial values: tests/test_control.py and
  tests/test_td.py (terminal_transition_never_bootstraps...);
- truncation vs termination: tests/test_control.py (truncation_bootstraps_termination_does_not);
- here: V(terminal) = 0 in every planner and learner, and policy arrows drawn in the direction
  of their action in every world, as cells of that world.
"""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes import control, mc, plots, td
from rlnotes.envs import aima_4x3, book_grid, cliff_walking, cross_grid, random_walk, swamp
from rlnotes.mdp import policy_iteration, q_value_iteration, value_iteration
from rlnotes.rollouts import rollouts

GRIDS = [aima_4x3, book_grid, cliff_walking, swamp]
STEP = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}


@pytest.mark.parametrize("make", [*GRIDS, cross_grid, random_walk], ids=lambda f: f.__name__)
def test_terminal_value_is_zero_everywhere(make):
    env = make()
    m = env.mdp
    gamma = 0.9
    for res in (value_iteration(m, gamma), q_value_iteration(m, gamma), policy_iteration(m, gamma)):
        assert np.all(res.V[m.terminal] == 0.0)
        assert np.all(res.history[:, m.terminal] == 0.0)
    terminal = {s for s, t in zip(m.states, m.terminal) if t}
    eps = rollouts(env, {s: (m.actions_in(s) or [None])[0] for s in m.states}, 20, 0, 200)
    tdv = td.td0_evaluate(eps, 0.5, gamma, V0=5.0, terminal_states=tuple(terminal))
    assert all(tdv.V.get(s, 0.0) == 0.0 for s in terminal)
    mcv = mc.mc_evaluate(eps, gamma, terminal=tuple(terminal))
    assert all(mcv.V.get(s, 0.0) == 0.0 for s in terminal)
    if m.n_actions > 1:
        q = control.q_learning(env, 10, 0.5, gamma, 0.5, rng=0, Q0=10.0, max_steps=200)
        for s in terminal:
            assert np.all(q.Q[m.index(s)][m.available[m.index(s)]] == 0.0)


@pytest.mark.parametrize("make", GRIDS, ids=lambda f: f.__name__)
def test_arrows_point_the_way_of_their_action_in_every_world(make):
    """Draw the optimal policy of each world and check every arrow against the cell its action
    leads to: from cell (x, y), 'north' points to (x, y + 1) on screen, and so on."""
    env = make()
    res = value_iteration(env.mdp, 0.9)
    policy = {s: a for s, a in res.ties.items() if env.cell_of(s) is not None}
    policy = {env.cell_of(s): a for s, a in policy.items()}
    view = plots.grid_policy(None, policy, walls=env.walls, layout_shape=(env.width, env.height))
    shown = {k: m for k, m in view.marks.items() if m.get_visible()}
    expected = {(c, a) for c, acts in policy.items() for a in acts}
    assert set(shown) == expected
    for (cell, action), mark in shown.items():
        if action == "exit":
            assert np.allclose(mark.center, cell)
            continue
        xy = mark.get_xy()
        direction = np.array(STEP[action], float)
        tip = xy[np.argmax(xy @ direction)]
        assert (tip - np.array(cell)) @ direction > 0.3, (make.__name__, cell, action)
        assert abs((xy.mean(axis=0) - np.array(cell)) @ direction[::-1]) < 1e-9
