"""The fast twin rlnotes.fast.td.td0_gamma_line against its readable function
rlnotes.td.td0_episode_values: the same episodes (seeded rollouts of the 4x3 world's optimal
policy), the same numbers bit for bit for every gamma (the twin applies the readable loop's
float operations in the same order, one row of V per gamma)."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.envs import aima_4x3
from rlnotes.fast.td import td0_gamma_line
from rlnotes.mdp import value_iteration
from rlnotes.rollouts import rollouts
from rlnotes.td import td0_episode_values

START = [(1, 1), (2, 1), (3, 1), (4, 1), (1, 2), (3, 2), (1, 3), (2, 3), (3, 3)]


@pytest.mark.parametrize(("alpha", "seed"), [(0.1, 0), (0.5, 3)])
def test_every_gamma_row_is_td0_episode_values_alone(alpha, seed):
    env = aima_4x3(start=START)
    policy = value_iteration(env.mdp, 1.0).policy
    episodes = rollouts(env.mdp, policy, 200, rng=seed)
    gammas = np.round(np.arange(0, 101) / 100, 2)
    line = td0_gamma_line(episodes, alpha, gammas, env.mdp.states)
    assert line.shape == (101, 201, env.mdp.n_states)
    for g in (0, 37, 90, 100):
        alone = td0_episode_values(episodes, alpha, float(gammas[g]), env.mdp.states)[1]
        assert np.array_equal(line[g], alone, equal_nan=True)


def test_a_hand_worked_episode():
    """One episode (1,1) -> (1,2) r=-0.04, then (1,2) -> x r=+1 (done), alpha = 0.5, from 0:
    V(1,1) = 0.5 * (-0.04 + gamma * 0) = -0.02 (V(1,2) is still 0 when (1,1) is updated),
    V(1,2) = 0.5 * 1 = 0.5, for every gamma; a state never reached stays NaN."""
    from rlnotes.experience import Transition

    ep = [Transition((1, 1), "north", (1, 2), -0.04), Transition((1, 2), "exit", "x", 1.0, True)]
    line = td0_gamma_line([ep], 0.5, np.array([0.0, 0.9]), [(1, 1), (1, 2), (3, 3), "x"])
    for row in line:
        assert row[1, 0] == pytest.approx(-0.02) and row[1, 1] == 0.5 and row[1, 3] == 0.0
        assert np.isnan(row[1, 2])
