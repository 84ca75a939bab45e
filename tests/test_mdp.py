"""Exact planning: hand-solved MDPs, published grid values, and Bellman properties."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlnotes.envs import aima_4x3, book_grid, swamp
from rlnotes.mdp import (
    TabularMDP,
    bellman_residual,
    finite_horizon_value_iteration,
    policy_evaluation,
    policy_iteration,
    q_value_iteration,
    value_iteration,
)


def two_state_chain() -> TabularMDP:
    """s0 --go(-1)--> s1 --go(+10)--> end (terminal); s0 also has 'stay' (0, loops).

    Hand solution with gamma = 1: V(s1) = 10, Q(s0, go) = -1 + 10 = 9, Q(s0, stay) = 0 + V(s0),
    so V(s0) = max(9, V(s0)) = 9 is the least fixed point reached from V0 = 0:
    sweep 1: V = (max(-1+0, 0), 10) = (0, 10); sweep 2: (max(-1+10, 0), 10) = (9, 10).
    """
    S, A = 3, 2
    P = np.zeros((S, A, S))
    R = np.zeros((S, A, S))
    P[0, 0, 1] = 1.0
    R[0, 0, 1] = -1.0  # go
    P[0, 1, 0] = 1.0  # stay
    P[1, :, 2] = 1.0
    R[1, :, 2] = 10.0
    P[2, :, 2] = 1.0
    avail = np.array([[True, True], [True, False], [False, False]])
    return TabularMDP(["s0", "s1", "end"], ["go", "stay"], P, R, [False, False, True], None, avail)


def test_hand_solved_gamma_one_with_absorbing_exit():
    res = value_iteration(two_state_chain(), gamma=1.0)
    assert res.converged
    np.testing.assert_allclose(res.history[:3], [[0, 0, 0], [0, 10, 0], [9, 10, 0]])
    assert res.table() == {"s0": 9.0, "s1": 10.0, "end": 0.0}
    # with gamma = 1, Q(s0, stay) = 0 + V(s0) = 9 ties with Q(s0, go): both are kept
    assert res.ties == {"s0": ("go", "stay"), "s1": ("go",), "end": ()}
    assert res.policy == {"s0": "go", "s1": "go", "end": None}
    assert value_iteration(two_state_chain(), gamma=0.9).policy["s0"] == "go"


def test_hand_solved_discounted():
    """gamma = 0.5: V(s1) = 10, V(s0) = max(-1 + 0.5*10, 0 + 0.5 V(s0)) = 4."""
    res = value_iteration(two_state_chain(), gamma=0.5)
    np.testing.assert_allclose(res.V, [4.0, 10.0, 0.0], atol=1e-9)
    ex = policy_evaluation(two_state_chain(), {"s0": "go", "s1": "go"}, 0.5, method="exact")
    np.testing.assert_allclose(ex.V, [4.0, 10.0, 0.0])


def test_aima_4x3_matches_russell_norvig_fig_17_3():
    """AIMA 3rd ed. Fig. 17.3: utilities of the 4x3 world, gamma = 1, R = -0.04, noise 0.2."""
    res = value_iteration(aima_4x3().mdp, gamma=1.0)
    expected = {
        (1, 3): 0.812, (2, 3): 0.868, (3, 3): 0.918, (4, 3): 1.0,
        (1, 2): 0.762, (3, 2): 0.660, (4, 2): -1.0,
        (1, 1): 0.705, (2, 1): 0.655, (3, 1): 0.611, (4, 1): 0.388,
    }  # fmt: skip
    table = res.table()
    for s, v in expected.items():
        assert table[s] == pytest.approx(v, abs=6e-4), s
    # AIMA Fig. 17.2(a): the optimal policy for R = -0.04.
    assert res.policy[(1, 1)] == "north"
    assert res.policy[(3, 1)] == "west"
    assert res.policy[(4, 1)] == "west"
    assert res.policy[(3, 2)] == "north"


def test_book_grid_matches_cs188_values():
    """Berkeley CS188 project 3, BookGrid, discount 0.9, noise 0.2, 100 iterations:
    0.64 0.74 0.85 1.00 / 0.57 ## 0.57 -1.00 / 0.49 0.43 0.48 0.28 (printed to 2 decimals)."""
    res = value_iteration(book_grid().mdp, gamma=0.9)
    t = res.table()
    expected = [0.64, 0.74, 0.85, 1.00, 0.57, 0.57, -1.00, 0.49, 0.43, 0.48, 0.28]
    cells = [(1, 3), (2, 3), (3, 3), (4, 3), (1, 2), (3, 2), (4, 2), (1, 1), (2, 1), (3, 1), (4, 1)]
    assert [round(t[c], 2) for c in cells] == expected


def test_q_value_iteration_agrees_with_value_iteration():
    mdp = book_grid().mdp
    v = value_iteration(mdp, 0.9)
    q = q_value_iteration(mdp, 0.9)
    np.testing.assert_allclose(q.V, v.V, atol=1e-8)
    assert q.policy == v.policy
    assert len(q.extra["Q_history"]) == q.iterations + 1


def test_gamma_one_without_termination_stops_at_bound_and_warns():
    """A single state that loops forever with reward 1: V_k = k grows without bound."""
    P = np.ones((1, 1, 1))
    R = np.ones((1, 1, 1))
    mdp = TabularMDP(["s"], ["stay"], P, R)
    with pytest.warns(UserWarning, match="bound of 50 sweeps"):
        res = value_iteration(mdp, 1.0, max_iterations=50)
    assert not res.converged and res.iterations == 50 and res.V[0] == 50.0
    with pytest.raises(ValueError, match="no unique solution with gamma = 1"):
        policy_evaluation(mdp, {"s": "stay"}, 1.0, method="exact")


def test_policy_iteration_swamp_costs():
    """The swamp (our layout, costs, min): policy iteration stabilises in a few iterations and
    agrees with value iteration; printed as costs (positive numbers)."""
    env = swamp()
    pi = policy_iteration(env.mdp, 0.95)
    vi = value_iteration(env.mdp, 0.95)
    assert pi.converged and 1 <= pi.iterations <= 10
    np.testing.assert_allclose(pi.V, vi.V, atol=1e-7)
    costs = pi.table()
    assert costs[(5, 2)] == 0.0 and costs[(4, 2)] == pytest.approx(
        1.0 + 0.95 * (0.1 * costs[(4, 1)] + 0.1 * costs[(4, 3)]), abs=1e-9
    )
    assert all(c >= 0 for c in costs.values())
    assert len(pi.extra["policies"]) == pi.iterations + 1


def test_swamp_finite_horizon_prefers_the_safe_way():
    """T = 30, gamma = 1. A swamp cell costs 1 per remaining step: V_30(W) = 30 (cost).
    From (2, 2) the short way east risks 0.1 per step of a slip into the swamp, so the
    optimal 30-step policy goes north to the safe row 3."""
    env = swamp()
    res = finite_horizon_value_iteration(env.mdp, 30, gamma=1.0)
    cost = res.table()
    assert cost[(2, 1)] == 30.0
    assert res.policy[(2, 2)] == "north"
    assert res.history.shape == (31, env.mdp.n_states)
    # with one step to go every non-goal, non-swamp state costs exactly 1
    one = env.mdp.to_display(res.history[1])
    assert one[env.mdp.index((1, 2))] == 1.0


@st.composite
def random_mdps(draw):
    S = draw(st.integers(2, 5))
    A = draw(st.integers(1, 3))
    seed = draw(st.integers(0, 2**16))
    rng = np.random.default_rng(seed)
    P = rng.random((S + 1, A, S + 1)) ** 3
    P[:, :, -1] += 0.05  # every action may end the episode
    P /= P.sum(axis=2, keepdims=True)
    P[-1] = 0.0
    P[-1, :, -1] = 1.0
    R = rng.normal(size=(S + 1, A, S + 1))
    term = np.zeros(S + 1, bool)
    term[-1] = True
    gamma = draw(st.sampled_from([0.0, 0.5, 0.9, 1.0]))
    return TabularMDP(list(range(S + 1)), list(range(A)), P, R, term), gamma


@settings(max_examples=40, deadline=None)
@given(random_mdps())
def test_properties_bellman_and_agreement(case):
    mdp, gamma = case
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0, atol=1e-12)
    vi = value_iteration(mdp, gamma, tol=1e-12, max_iterations=100_000)
    assert vi.converged
    assert bellman_residual(mdp, vi.V, gamma) < 1e-9
    pi = policy_iteration(mdp, gamma)
    np.testing.assert_allclose(pi.V, vi.V, atol=1e-6)
    pol = {s: a for s, a in vi.policy.items() if a is not None}
    it = policy_evaluation(mdp, pol, gamma, tol=1e-12, max_iterations=100_000)
    ex = policy_evaluation(mdp, pol, gamma, method="exact")
    np.testing.assert_allclose(it.V, ex.V, atol=1e-7)


@pytest.mark.parametrize("gamma", [-0.1, 1.01, float("nan"), float("inf")])
def test_bad_gamma_names_parameter(gamma):
    with pytest.raises(ValueError, match="gamma"):
        value_iteration(book_grid().mdp, gamma)


def test_bad_gamma_type():
    with pytest.raises(TypeError, match=r"gamma must be a real number in \[0, 1\], got str"):
        value_iteration(book_grid().mdp, "0.9")


def test_malformed_model_rejected():
    P = np.full((2, 1, 2), 0.4)
    with pytest.raises(ValueError, match=r"P\['a', 'go', :\] must sum to 1"):
        TabularMDP(["a", "b"], ["go"], P, np.zeros((2, 1, 2)))
    with pytest.raises(ValueError, match="R must be finite"):
        TabularMDP(["a"], ["go"], np.ones((1, 1, 1)), np.full((1, 1, 1), np.nan))
    with pytest.raises(ValueError, match="shape"):
        TabularMDP(["a"], ["go"], np.ones((1, 1, 2)), np.zeros((1, 1, 2)))


def test_planners_take_the_environment_as_well_as_its_mdp():
    """Issue #12: ``value_iteration(aima_4x3(), 0.9)`` is the same as with ``.mdp`` (one shared
    ``as_mdp``); the 4x3 values are Russell & Norvig's Fig. 17.3 (gamma = 1, R = -0.04),
    e.g. U(1, 1) = 0.705."""
    env = aima_4x3()
    for plan in (value_iteration, q_value_iteration):
        a, b = plan(env, 1.0), plan(env.mdp, 1.0)
        np.testing.assert_array_equal(a.V, b.V)
    assert round(value_iteration(env, 1.0).table()[(1, 1)], 3) == 0.705
    pol = {s: a for s, a in value_iteration(env, 1.0).policy.items() if a is not None}
    np.testing.assert_array_equal(
        policy_evaluation(env, pol, 0.9).V, policy_evaluation(env.mdp, pol, 0.9).V
    )
    np.testing.assert_array_equal(policy_iteration(env, 0.9).V, policy_iteration(env.mdp, 0.9).V)
    fh = finite_horizon_value_iteration(swamp(), 30)
    np.testing.assert_array_equal(fh.V, finite_horizon_value_iteration(swamp().mdp, 30).V)
    assert bellman_residual(env, value_iteration(env, 0.9).V, 0.9) < 1e-9


def test_policy_iteration_with_gamma_one_needs_a_policy_that_ends():
    """Noiseless 4x3, gamma = 1: the default first policy ('north' everywhere) bumps into the
    top wall forever, so its value is undefined; the message points to ``policy0``, and a
    proper ``policy0`` gives V(1, 1) = 1 - 5 * 0.04 = 0.80 (five steps to the +1 exit)."""
    env = aima_4x3(noise=0.0)
    with pytest.raises(ValueError, match="the default starting policy .* pass policy0="):
        policy_iteration(env, 1.0)
    res = policy_iteration(env, 1.0, policy0=value_iteration(env, 0.9).policy)
    assert res.converged and round(res.table()[(1, 1)], 10) == 0.80


def test_start_distribution_is_checked_and_copied():
    m = aima_4x3().mdp
    start = np.zeros(m.n_states)
    start[0] = 1.0
    built = TabularMDP(m.states, m.actions, m.P, m.R, m.terminal, start)
    start[0] = 0.5  # the caller's array stays writable and the model keeps its own copy
    assert built.start[0] == 1.0


def test_finite_horizon_value_iteration_discounts():
    """Finite horizon with gamma < 1, by hand on two_state_chain (s0 --go(-1)--> s1
    --go(+10)--> end; stay pays 0): one step to go V_1 = (max(-1, 0), 10) = (0, 10); two steps
    V_2(s0) = max(-1 + gamma * 10, 0 + gamma * 0) = 4 at gamma = 0.5 and 9 at gamma = 1 (a
    planner ignoring gamma would give 9 both times)."""
    half = finite_horizon_value_iteration(two_state_chain(), 2, gamma=0.5)
    one = finite_horizon_value_iteration(two_state_chain(), 2, gamma=1.0)
    assert half.table()["s0"] == 4.0 and one.table()["s0"] == 9.0
    assert half.table()["s1"] == one.table()["s1"] == 10.0
