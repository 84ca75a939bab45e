"""Models stored by successors (issue #15): the layout, the dense views, and large worlds."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.envs import GridWorld, aima_4x3, cliff_walking, random_walk
from rlnotes.mdp import TabularMDP, policy_evaluation, value_iteration


def open_grid(n: int) -> GridWorld:
    """n x n free cells, start bottom-left, one exit +1 bottom-right (as benchmarks/run.py)."""
    rows = ["." * n] * (n - 1) + ["S" + "." * (n - 2) + "1"]
    return GridWorld(rows, noise=0.2, living_reward=-0.01)


def test_grid_successors_hold_three_outcomes_per_move():
    m = aima_4x3().mdp
    nxt, prob, reward = m.successors
    assert nxt.shape == prob.shape == reward.shape == (m.n_states, m.n_actions, 3)
    # (1, 1) north: 0.8 to (1, 2), 0.1 east to (2, 1), 0.1 west into the edge: stays (1, 1)
    i, j = m.index((1, 1)), m.action_index("north")
    got = sorted((m.states[k], p) for k, p in zip(nxt[i, j], prob[i, j]))
    assert got == sorted([((1, 1), pytest.approx(0.1)), ((1, 2), 0.8), ((2, 1), 0.1)])
    assert np.all(reward[i, j] == -0.04)
    # an exit: one outcome, padded with probability 0, reward 0 and s' = s
    e = m.index((4, 3))
    assert list(prob[e, m.action_index("exit")]) == [1.0, 0.0, 0.0]
    assert list(nxt[e, 0]) == [m.index("x"), e, e] and list(reward[e, 0]) == [1.0, 0.0, 0.0]
    assert not prob.flags.writeable and not m.P.flags.writeable


def test_dense_view_equals_the_model_it_was_built_from():
    rng = np.random.default_rng(0)
    P = rng.random((4, 2, 4)) * (rng.random((4, 2, 4)) < 0.6)
    P[:, :, 0] += 0.1
    P /= P.sum(axis=2, keepdims=True)
    R = np.where(P > 0, rng.normal(size=P.shape), 0.0)
    m = TabularMDP(list("abcd"), ["l", "r"], P, R)
    np.testing.assert_array_equal(m.P, P)
    np.testing.assert_array_equal(m.R, R)
    # the same model given by successors, in another order and with extra padding
    nxt, prob, rew = m.successors
    perm = np.array([2, 0, 1] + list(range(3, nxt.shape[2])))[: nxt.shape[2]]
    pad = np.zeros((4, 2, 1))
    again = TabularMDP(
        list("abcd"),
        ["l", "r"],
        successors=(
            np.concatenate([nxt[:, :, perm], pad.astype(int)], axis=2),
            np.concatenate([prob[:, :, perm], pad], axis=2),
            np.concatenate([rew[:, :, perm], pad], axis=2),
        ),
    )
    for a, b in zip(again.successors, m.successors):
        np.testing.assert_array_equal(a, b)


def test_cliff_with_noise_keeps_both_rewards_of_one_next_state():
    # S = (1, 1), east with noise 0.2: 0.8 into the cliff (back to S, -100), 0.1 north to
    # (1, 2) (-1), 0.1 south off the grid (stays in S, -1). By hand: expected reward
    # 0.8 * -100 + 0.1 * -1 + 0.1 * -1 = -80.2; R[S, east, S] = (-80 - 0.1) / 0.9 = -89.
    m = cliff_walking(noise=0.2).mdp
    i, j = m.index((1, 1)), m.action_index("east")
    nxt, prob, reward = m.successors
    got = {(int(k), float(r)): p for k, r, p in zip(nxt[i, j], reward[i, j], prob[i, j]) if p}
    assert got == {(i, -100.0): 0.8, (i, -1.0): pytest.approx(0.1), (m.index((1, 2)), -1.0): 0.1}
    assert m.expected_reward[i, j] == pytest.approx(-80.2)
    assert m.P[i, j, i] == pytest.approx(0.9) and m.R[i, j, i] == pytest.approx(-89.0)


def test_sampling_draws_each_outcome_with_its_reward():
    env = cliff_walking(noise=0.2)
    counts: dict = {}
    for seed in range(400):
        env.reset(seed=seed)
        s2, r, *_ = env.step(env.mdp.action_index("east"))
        counts[(s2, r)] = counts.get((s2, r), 0) + 1
    S = env.mdp.index((1, 1))
    assert set(counts) == {(S, -100.0), (S, -1.0), (env.mdp.index((1, 2)), -1.0)}
    assert 280 < counts[(S, -100.0)] < 360  # 0.8 * 400 = 320, about 4 standard deviations


def test_large_grid_is_stored_small_and_its_dense_view_refused():
    m = open_grid(100).mdp
    assert m.n_states == 100 * 100 + 1
    assert sum(a.nbytes for a in m.successors) < 4 * 2**20  # 3.4 MB; dense P alone: 3.7 GB
    with pytest.raises(ValueError, match=r"\(10001, 5, 10001\).*3\.73 GB.*mdp\.successors"):
        _ = m.P
    with pytest.raises(ValueError, match=r"dense 10001 x 10001 system .*763 MB.*iterative"):
        policy_evaluation(m, {s: m.actions_in(s)[0] for s in m.states[:-1]}, 0.9, "exact")


def test_large_grid_solves_and_steps():
    env = open_grid(100)
    res = value_iteration(env.mdp, 0.9, tol=1e-8)
    assert res.converged
    # the exit cell's neighbour: east pays 0.8 * (-0.01 + 0.9 * 1) + 0.1 * (-0.01 + 0.9 * V(.))
    assert res.V[env.mdp.index((100, 1))] == 1.0 and res.policy[(99, 1)] == "east"
    env.reset(seed=1)
    s2, r, *_ = env.step(env.mdp.action_index("north"))
    assert r == -0.01 and env.mdp.states[s2] in {(1, 2), (2, 1), (1, 1)}


def test_a_layout_too_large_is_refused_before_it_is_built():
    with pytest.raises(ValueError, match=r"900 x 900 grid world.*2\.32 GB.*smaller layout"):
        GridWorld(["." * 900] * 900)


def test_bad_successor_tables():
    one = np.ones((1, 1, 1))
    with pytest.raises(ValueError, match="either P and R, or successors"):
        TabularMDP(["a"], ["go"], one, one, successors=(one.astype(int) * 0, one, one))
    with pytest.raises(ValueError, match=r"next must hold state indices in \[0, 0\]"):
        TabularMDP(["a"], ["go"], successors=(one.astype(int), one, one))
    with pytest.raises(ValueError, match=r"next must have shape \(S, A, K\) = \(1, 1, 1\), got"):
        TabularMDP(["a"], ["go"], successors=(np.zeros((1, 1, 2), int), one, one))
    with pytest.raises(ValueError, match=r"P\['a', 'go', :\] must sum to 1"):
        TabularMDP(["a"], ["go"], successors=(np.zeros((1, 1, 1), int), one / 2, one))
    with pytest.raises(ValueError, match="reward must be finite"):
        TabularMDP(["a"], ["go"], successors=(np.zeros((1, 1, 1), int), one, one * np.nan))


def test_random_walk_model_unchanged():
    m = random_walk().mdp
    nxt, prob, _ = m.successors
    assert prob.shape == (6, 1, 2) and np.all(prob[:5] == 0.5)
    assert m.P[0, 0, 5] == 0.5 and m.R[4, 0, 5] == 1.0
