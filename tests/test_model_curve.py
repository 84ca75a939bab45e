"""model_curve (the learned model after every prefix of episodes) and the synthetic ages."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.envs import cross_grid
from rlnotes.experience import parse_episodes
from rlnotes.mc import DECK_AE
from rlnotes.mdp import policy_evaluation
from rlnotes.model_based import (
    age_distribution,
    estimate_model,
    expected_age,
    model_curve,
    sample_ages,
)
from rlnotes.rollouts import rollouts

SLIDE_POLICY = {"B": "east", "C": "east", "D": "exit", "E": "north", "A": "exit"}


def test_curve_on_the_deck_episodes_by_hand():
    """Deck 000 slide 11, gamma = 1, the learned model solved after 1..4 episodes.
    After episode 1 (B, C, D): V(B) = -1 - 1 + 10 = 8, V(C) = 9, V(D) = 10; E, A unseen (0).
    Episode 2 repeats it. Episode 3 adds E -> C: V(E) = -1 + 9 = 8. Episode 4 adds C -> A:
    T(C, east, D) = 0.75, V(C) = 0.75 * 9 + 0.25 * (-11) = 4, V(B) = V(E) = 3, V(A) = -10."""
    c = model_curve(DECK_AE)
    assert c.n.tolist() == [1, 2, 3, 4]
    assert c.states == ["B", "C", "D", "x", "E", "A"]
    V = {s: c.V_hat[:, i].tolist() for i, s in enumerate(c.states)}
    assert V["B"] == pytest.approx([8, 8, 8, 3])
    assert V["C"] == pytest.approx([9, 9, 9, 4])
    assert V["E"] == pytest.approx([0, 0, 8, 3])
    assert V["A"] == pytest.approx([0, 0, 0, -10])
    assert V["x"] == [0, 0, 0, 0]
    i, j = c.states.index("C"), c.actions.index("east")
    assert c.N_sa[:, i, j].tolist() == [1, 2, 3, 4]
    assert c.P_hat[-1, i, j, c.states.index("D")] == 0.75
    assert c.P_hat[-1, i, j, c.states.index("A")] == 0.25
    assert np.isnan(c.error).all()  # no true model given
    m = estimate_model(DECK_AE)
    np.testing.assert_array_equal(c.N[-1], m.N)
    np.testing.assert_allclose(c.R_hat[-1], m.R)


def test_curve_matches_estimate_model_and_policy_evaluation():
    """Last checkpoint = estimate_model on all episodes; V_hat = policy_evaluation of the
    learned MDP under the observed behaviour pi_hat (exact), at every checkpoint asked."""
    mdp = cross_grid().mdp
    eps = rollouts(mdp, SLIDE_POLICY, 200, rng=3)
    c = model_curve(eps, mdp, checkpoints=[5, 50, 200])
    for k, n in enumerate(c.n):
        m = estimate_model(eps[:n], states=mdp.states, actions=mdp.actions)
        np.testing.assert_array_equal(c.N[k], m.N)
        np.testing.assert_allclose(c.P_hat[k][m.available], m.P[m.available])
        ev = policy_evaluation(m.mdp, m.pi_hat, 1.0, method="exact")
        np.testing.assert_allclose(c.V_hat[k], ev.V, atol=1e-9)
        err = np.abs(m.P - mdp.P)[m.available].max()
        assert c.error[k] == pytest.approx(err)


def test_t_hat_converges_to_cross_grid_true_model():
    """cross_grid (0.8 intended, 0.1 to each side), the slides' policy, 1000 episodes, seed 0.
    max |T_hat - T| over the observed (s, a): measured 0.0818 (10 episodes), 0.0571 (100),
    0.0132 (1000). The solved model approaches the true v^pi(C) = 6.528 (exact: C east reaches
    D 0.8, A 0.1, E 0.1 and E north loops 0.2): 6.308 after 1000 episodes."""
    mdp = cross_grid().mdp
    c = model_curve(rollouts(mdp, SLIDE_POLICY, 1000, rng=0), mdp)
    assert c.n[0] == 1 and c.n[-1] == 1000 and c.n.size == 1000
    err = c.error[[9, 99, 999]]
    np.testing.assert_allclose(err, [0.0818, 0.0571, 0.0132], atol=5e-4)
    true = policy_evaluation(mdp, SLIDE_POLICY, 1.0, method="exact").table()
    assert true["C"] == pytest.approx(6.5278, abs=1e-4)
    assert c.V_hat[-1, c.states.index("C")] == pytest.approx(6.308, abs=1e-3)
    assert c.observed[-1].sum() == 5  # only the policy's (s, pi(s)) pairs are ever tried


def test_curve_validation():
    with pytest.raises(ValueError, match="gamma must be in"):
        model_curve(DECK_AE, gamma=1.5)
    with pytest.raises(ValueError, match=r"checkpoints\[0\] must be an int in \[1, 4\], got 5"):
        model_curve(DECK_AE, checkpoints=[5])
    with pytest.raises(ValueError, match="at least one episode"):
        model_curve([])
    with pytest.raises(ValueError, match="terminal but the episodes leave it"):
        model_curve("x, exit, B, 0\nB, east, x, 1")
    with pytest.raises(ValueError, match="expected"):
        model_curve(DECK_AE, cross_grid().mdp, states=["B", "C", "D", "x", "E", "A", "F"])


def test_curve_default_checkpoints_are_log_spaced_for_many_episodes():
    eps = parse_episodes(DECK_AE) * 400  # 1600 episodes
    c = model_curve(eps)
    assert c.n[0] == 1 and c.n[-1] == 1600 and c.n.size <= 200
    assert np.all(np.diff(c.n) > 0)


def test_age_distribution_and_samples():
    """Our synthetic audience: ages 18..70, 0.7 students N(21, 2^2) on 18..30 + 0.3 others
    N(45, 10^2) on 25..70: part means 21.176 and 45.342, E[A] = 0.7 * 21.176 + 0.3 * 45.342
    = 28.4254;
    the most probable age is 21."""
    ages, p = age_distribution()
    assert ages[0] == 18 and ages[-1] == 70 and p.sum() == pytest.approx(1.0)
    assert float(ages @ p) == pytest.approx(28.4254, abs=1e-4)
    assert ages[np.argmax(p)] == 21
    x = sample_ages(5000, rng=0)
    np.testing.assert_array_equal(x, sample_ages(5000, rng=0))
    assert set(np.unique(x)) <= set(ages.tolist())
    est = expected_age(x)
    assert est.model_based == pytest.approx(est.model_free, rel=1e-12)
    assert est.model_based == pytest.approx(28.4316, abs=1e-4)  # seed 0, 5000 samples
    with pytest.raises(ValueError, match="n must be"):
        sample_ages(0)


def test_curve_without_an_end_has_no_value_at_gamma_1():
    """B -> C -> B, cut by a time limit: with gamma = 1 the learned chain never ends, so
    V = r + V has no unique solution (NaN, as documented); gamma = 0.5 gives V = 0 (r = 0)."""
    text = "B, east, C, 0\nC, west, B, 0\n..."
    assert np.isnan(model_curve(text).V_hat).all()
    assert model_curve(text, gamma=0.5).V_hat.tolist() == [[0.0, 0.0]]
