"""td0_episode_values, expected_td_error and random_walk_targets (added for notebook 04)."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.envs import aima_4x3, random_walk
from rlnotes.mdp import policy_evaluation, value_iteration
from rlnotes.td import expected_td_error, random_walk_targets, td0_episode_values, td0_evaluate

TWO_EPISODES = """
B, east, C, -1
C, east, D, -1
D, exit, x, +10

B, east, C, -1
C, east, D, -1
D, exit, x, +10
"""


def test_episode_values_deck_example():
    """Deck 000 "Example: TD Value learning": one episode (B, east, C, -2), (C, east, D, -2),
    gamma = 1, alpha = 1/2, V0(D) = 8: before it B = C = 0, D = 8; after it B = -1, C = 3."""
    res, vals = td0_episode_values(
        "B, east, C, -2\nC, east, D, -2", 0.5, 1.0, ["B", "C", "D"], V0={"D": 8.0}
    )
    assert vals.tolist() == [[0.0, 0.0, 8.0], [-1.0, 3.0, 8.0]]
    assert res.V == {"D": 8.0, "B": -1.0, "C": 3.0}


def test_episode_values_two_episodes_terminal_and_unseen():
    """alpha = gamma = 1 (each update copies its target). Episode 1: B = -1 + 0, C = -1 + 0,
    D = 10; episode 2: B = -1 + (-1) = -2, C = -1 + 10 = 9, D = 10. The end state x is 0, the
    never-seen Z is NaN."""
    _, vals = td0_episode_values(TWO_EPISODES, 1.0, 1.0, ["B", "C", "D", "x", "Z"])
    assert vals.shape == (3, 5)
    np.testing.assert_array_equal(vals[:, :4], [[0, 0, 0, 0], [-1, -1, 10, 0], [-2, 9, 10, 0]])
    assert np.isnan(vals[:, 4]).all()


def test_episode_values_last_row_is_td0_evaluate():
    """The last row equals td0_evaluate's V on sampled random-walk episodes (alpha 0.1, V0 0.5)."""
    from rlnotes.rollouts import rollouts

    env = random_walk()
    eps = rollouts(env, {s: "walk" for s in "ABCDE"}, 20, rng=3)
    res, vals = td0_episode_values(eps, 0.1, 1.0, list("ABCDE"), V0=0.5)
    assert vals.shape == (21, 5)
    assert vals[0].tolist() == [0.5] * 5
    assert vals[-1] == pytest.approx([td0_evaluate(eps, 0.1, 1.0, V0=0.5).V[s] for s in "ABCDE"])
    assert vals[-1] == pytest.approx([res.V[s] for s in "ABCDE"])


def test_expected_td_error_random_walk_by_hand():
    """Random walk, gamma = 1, V = 0.5 everywhere: from A the target is 0 (left end) or
    V(B) = 0.5, mean 0.25, error 0.25 - 0.5 = -0.25; B, C, D: 0.5 - 0.5 = 0; from E the target
    is V(D) = 0.5 or 1 + 0, mean 0.75, error +0.25. At the true values 1/6..5/6 it is 0."""
    env = random_walk()
    pi = {s: "walk" for s in "ABCDE"}
    err = expected_td_error(env.mdp, pi, [0.5] * 5 + [0.0], 1.0)
    assert err == pytest.approx([-0.25, 0, 0, 0, 0.25, 0])
    true = [i / 6 for i in range(1, 6)] + [0.0]
    assert np.abs(expected_td_error(env.mdp, pi, true, 1.0)).max() < 1e-12


def test_expected_td_error_zero_at_exact_policy_value_4x3():
    """At v_pi from exact policy evaluation (R&N Fig. 17.3 policy, gamma = 1 and 0.9) the mean
    TD error is 0 in every state (the Bellman equation); at V = 0 it is r_pi."""
    mdp = aima_4x3().mdp
    pi = value_iteration(mdp, 1.0).policy
    for gamma in (1.0, 0.9):
        v = policy_evaluation(mdp, pi, gamma, method="exact").V
        assert np.abs(expected_td_error(mdp, pi, v, gamma)).max() < 1e-10
    err0 = expected_td_error(mdp, pi, np.zeros(mdp.n_states), 0.9)
    assert err0[mdp.index((1, 1))] == pytest.approx(-0.04)
    assert err0[mdp.index((4, 3))] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="V must have shape"):
        expected_td_error(mdp, pi, [0.0, 1.0], 0.9)


def test_random_walk_targets_true_values():
    """At the true values (S&B Ex. 6.2): MC target G in {0, 1} with P(1) = v(i): variance
    v (1 - v) = 5/36, 8/36, 9/36, 8/36, 5/36; TD target V(left) or R + V(right), which differ
    by 2/6: variance (1/6)^2 = 1/36 everywhere; both unbiased."""
    t = random_walk_targets()
    assert t.states == list("ABCDE")
    assert t.mc_var == pytest.approx(np.array([5, 8, 9, 8, 5]) / 36)
    assert t.td_var == pytest.approx(np.full(5, 1 / 36))
    assert np.abs(t.td_bias).max() < 1e-15 and np.abs(t.mc_bias).max() == 0


def test_random_walk_targets_initial_values_biased():
    """V = 0.5 everywhere (the book's start): TD mean at A = (0 + 0.5) / 2 = 0.25, bias
    0.25 - 1/6 = +1/12; at E (0.5 + 1) / 2 = 0.75, bias -1/12; C: 0.5, unbiased. Variance at A
    ((0.5 - 0) / 2)^2 = 1/16, at C 0. MC is unbiased whatever V is."""
    t = random_walk_targets(0.5)
    assert t.td_mean == pytest.approx([0.25, 0.5, 0.5, 0.5, 0.75])
    assert t.td_bias[[0, 2, 4]] == pytest.approx([1 / 12, 0, -1 / 12])
    assert t.td_var == pytest.approx([1 / 16, 0, 0, 0, 1 / 16])
    assert t.mc_bias == pytest.approx(np.zeros(5))
    # consistent with the model: td_mean - V is the expected TD error
    env = random_walk()
    err = expected_td_error(env.mdp, {s: "walk" for s in "ABCDE"}, [0.5] * 5 + [0.0], 1.0)
    assert t.td_mean - 0.5 == pytest.approx(err[:5])
    assert random_walk_targets([0.5] * 5).td_mean == pytest.approx(t.td_mean)


def test_random_walk_targets_validation():
    with pytest.raises(ValueError, match="V must have 5 values"):
        random_walk_targets([0.1, 0.2])
    with pytest.raises(ValueError, match="n_states"):
        random_walk_targets(n_states=0)


def test_explain_puts_negative_operands_in_parentheses():
    """V(B) = -0.5 before (B, east, C, -2) with V(C) = -1, alpha = 1/2, gamma = 1:
    V(B) <- -0.5 + 0.5 (-2 + 1 * (-1) - (-0.5)) = -1.75."""
    from rlnotes.experience import Transition
    from rlnotes.td import td0_evaluate

    res = td0_evaluate([Transition("B", "east", "C", -2.0)], 0.5, 1.0, V0={"B": -0.5, "C": -1.0})
    assert res.explain(0).endswith("V(B) <- -0.5 + 0.5 (-2 + 1 * (-1) - (-0.5)) = -1.75")
