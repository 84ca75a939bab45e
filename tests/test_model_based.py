"""Model-based learning: counting T_hat and R_hat, solving the learned MDP; expected age."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.envs import aima_4x3, cross_grid
from rlnotes.experience import Episode, Transition, parse_episodes
from rlnotes.mdp import TabularMDP, policy_evaluation, value_iteration
from rlnotes.model_based import estimate_model, expected_age, expected_age_curve
from rlnotes.rollouts import rollouts
from tests.slides import DECK_AE  # noqa: E402  (deck 000 slide 11, as on the slide)


def test_learned_model_deck_000():
    """Deck 000 slide 11 "Learned Model": T(B, east, C) = 1.00, T(C, east, D) = 0.75,
    T(C, east, A) = 0.25; R(B, east, C) = -1, R(C, east, D) = -1, R(D, exit, x) = +10.
    Slide 12 (notes): (C, east) performed 4 times, 3 times landed in D, once in A."""
    m = estimate_model(parse_episodes(DECK_AE))
    assert m.T_hat[("B", "east", "C")] == 1.0
    assert m.T_hat[("C", "east", "D")] == 0.75
    assert m.T_hat[("C", "east", "A")] == 0.25
    assert m.T("C", "east", "E") == 0.0
    assert m.R_hat[("B", "east", "C")] == -1.0
    assert m.R_hat[("C", "east", "D")] == -1.0
    assert m.R_hat[("D", "exit", "x")] == 10.0
    assert m.R_hat[("A", "exit", "x")] == -10.0
    assert m.counts[("C", "east", "D")] == 3 and m.counts[("C", "east", "A")] == 1
    i, j = m.states.index("C"), m.actions.index("east")
    assert m.N_sa[i, j] == 4 and m.N[i, j].sum() == 4
    np.testing.assert_allclose(m.P[i, j, [m.states.index("D"), m.states.index("A")]], [0.75, 0.25])
    assert m.states == ["B", "C", "D", "x", "E", "A"]  # order of first appearance
    assert m.policy == {"B": "east", "C": "east", "D": "exit", "E": "north", "A": "exit"}
    assert dict(zip(m.states, m.start)) == {"B": 0.5, "C": 0, "D": 0, "x": 0, "E": 0.5, "A": 0}
    assert [s for s, t in zip(m.states, m.terminal) if t] == ["x"] and m.unexplored == []
    assert m.n_episodes == 4


def test_solve_the_learned_model():
    """Deck 000 slide 9: "Solve the learned MDP". gamma = 1 on the learned model:
    V(D) = 10, V(A) = -10, V(C) = 0.75 (-1 + 10) + 0.25 (-1 - 10) = 4,
    V(B) = -1 + V(C) = 3 and V(E) = -1 + V(C) = 3 (direct evaluation gave B = 8, E = -2)."""
    m = estimate_model(DECK_AE)
    assert isinstance(m.mdp, TabularMDP)
    expected = {"A": -10.0, "B": 3.0, "C": 4.0, "D": 10.0, "E": 3.0, "x": 0.0}
    ev = policy_evaluation(m.mdp, m.policy, gamma=1.0, method="exact")
    assert ev.table() == pytest.approx(expected)
    vi = value_iteration(m.mdp, gamma=1.0)  # one observed action per state: same values
    assert vi.converged and vi.table() == pytest.approx(expected)
    assert m.mdp.actions_in("C") == ["east"] and m.mdp.actions_in("x") == []
    assert policy_evaluation(m.mdp, m.pi_hat, 1.0).table() == pytest.approx(expected)


def test_states_never_left_are_terminal_and_reported():
    """A truncated episode ends in D without leaving it: nothing is known about D, so the
    learned MDP treats it as terminal (V = 0) and lists it as unexplored."""
    ep = Episode(
        [Transition("B", "east", "C", -1.0), Transition("C", "east", "D", -1.0)], truncated=True
    )
    m = estimate_model([ep])
    assert m.unexplored == ["D"] and m.terminal.tolist() == [False, False, True]
    assert value_iteration(m.mdp, 1.0).table() == {"B": -2.0, "C": -1.0, "D": 0.0}


def test_given_state_order_and_errors():
    env = cross_grid()
    m = estimate_model(DECK_AE, states=env.mdp.states, actions=env.mdp.actions)
    assert m.states == ["A", "B", "C", "D", "E", "x"] and m.N.shape == (6, 5, 6)
    with pytest.raises(ValueError, match=r"observed states \['B'\] are not in the given"):
        estimate_model("B, east, C, -1", states=["C", "x"])
    with pytest.raises(ValueError, match="state 'x' is terminal but the episodes leave it"):
        estimate_model("x, exit, B, 0\nB, east, x, 1")
    with pytest.raises(ValueError, match="at least one transition"):
        estimate_model([])


def test_reward_estimate_is_the_mean_of_observed_rewards():
    m = estimate_model("C, east, D, -1\n\nC, east, D, -3\n\nC, east, A, 2")
    assert m.R_hat[("C", "east", "D")] == -2.0 and m.T_hat[("C", "east", "D")] == pytest.approx(
        2 / 3
    )
    assert m.mdp.expected_reward[m.states.index("C"), 0] == pytest.approx(2 / 3 * -2 + 1 / 3 * 2)


def test_model_converges_to_true_aima_4x3():
    """Uniformly random policy in Russell & Norvig's 4x3 (noise 0.2, -0.04 per move), seed 0.
    max over observed (s, a, s') of |T_hat - T|: measured 0.30 (10 episodes), 0.158 (100),
    0.041 (1000); R_hat is exact (-0.04 / +1 / -1 are deterministic) up to rounding."""
    env = aima_4x3()
    mdp = env.mdp
    uniform = mdp.available / mdp.available.sum(axis=1, keepdims=True).clip(1)
    errs = []
    for n in (10, 100, 1000):
        eps = rollouts(mdp, uniform, n, rng=0)
        m = estimate_model(eps, states=mdp.states, actions=mdp.actions)
        assert (m.available == mdp.available).all()  # every legal (s, a) seen, even at n = 10
        errs.append(np.abs(m.P - mdp.P)[m.available].max())
        np.testing.assert_allclose(m.R[m.N > 0], mdp.R[m.N > 0], atol=1e-12)
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 0.06


def test_model_of_cross_grid_c_east():
    """cross_grid's true p(D | C, east) = 0.8 (A and E 0.1 each). Learned from the slides'
    policy, 1000 episodes, seed 0 (via the Gymnasium env): 0.781, within 0.05."""
    env = cross_grid()
    policy = {"B": "east", "C": "east", "D": "exit", "E": "north", "A": "exit"}
    m = estimate_model(rollouts(env, policy, 1000, rng=0))
    assert m.T("C", "east", "D") == pytest.approx(0.8, abs=0.05)
    assert m.T("C", "east", "A") + m.T("C", "east", "E") == pytest.approx(0.2, abs=0.05)


# --- expected age (deck 000 slide 14) ------------------------------------------------------
def test_expected_age_by_hand():
    """Deck 000 slide 14: samples 20, 21, 21, 30. Model based: P_hat = {20: 1/4, 21: 1/2,
    30: 1/4}, E[A] ~ 20/4 + 21/2 + 30/4 = 23. Model free: (20 + 21 + 21 + 30) / 4 = 23."""
    est = expected_age([20, 21, 21, 30])
    assert est.P_hat == {20: 0.25, 21: 0.5, 30: 0.25}
    assert est.model_based == est.model_free == 23.0
    mb, mf, P_hat = est  # a plain triple
    assert sum(P_hat.values()) == 1.0


def test_expected_age_routes_agree_and_converge():
    """Both routes give the same number on the same samples (sum_a num(a) a = sum_i a_i);
    they differ only by float rounding. Ages 18..65 with p(a) ~ exp(-((a - 30)/10)^2):
    E[A] = 30.614; 10_000 seeded samples (seed 0) give 30.600. The running estimate at
    n = 10, 100, 1000, 10000 approaches E[A]."""
    ages = np.arange(18, 66)
    p = np.exp(-(((ages - 30) / 10) ** 2))
    p /= p.sum()
    true = float(ages @ p)
    x = np.random.default_rng(0).choice(ages, size=10_000, p=p)
    est = expected_age(x)
    assert est.model_based == pytest.approx(est.model_free, rel=1e-12)
    assert est.model_based == pytest.approx(30.600, abs=1e-3) and true == pytest.approx(
        30.614, abs=1e-3
    )
    curve = expected_age_curve(x, checkpoints=[10, 100, 1000, 10_000])
    np.testing.assert_allclose(curve.model_based, curve.model_free, rtol=1e-12)
    assert curve.model_based[-1] == pytest.approx(est.model_based, rel=1e-12)
    err = np.abs(curve.model_based - true)
    assert err[-1] < 0.05 and err[-1] < err[0]
    np.testing.assert_allclose(curve.P_hat.sum(axis=1), 1.0)
    default = expected_age_curve(x)
    assert default.n[0] == 1 and default.n[-1] == 10_000 and len(default.n) <= 200
    assert expected_age_curve([20, 21, 21, 30]).model_free.tolist() == [20, 20.5, 62 / 3, 23]


def test_expected_age_validation():
    with pytest.raises(ValueError, match="samples must be a non-empty"):
        expected_age([])
    with pytest.raises(ValueError, match="finite"):
        expected_age([20, float("nan")])
    with pytest.raises(ValueError, match=r"checkpoints\[0\] must be an int in \[1, 4\], got 5"):
        expected_age_curve([20, 21, 21, 30], checkpoints=[5])
