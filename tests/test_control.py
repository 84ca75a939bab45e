"""Model-free control: epsilon-greedy, exploration functions, schedules, the readable Q-learning
and SARSA loops, batch Q-learning, and Gymnasium's toy-text worlds.

Every number below is worked by hand in the test's docstring, or published: deck 000
("Q-learning", "How to explore?"), deck 001 ("Q-learning: learning off-policy", "It's not
magic"), Sutton & Barto, *Reinforcement Learning: An Introduction*, 2nd ed. (S&B), Example 6.6 /
Figure 6.4, and the Gymnasium 1.x toy-text sources. The fast twin of the learners is proved
equal to these loops in tests/test_fast_control.py.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlnotes._learner import DEFAULT_MAX_STEPS
from rlnotes.control import q_learning, sarsa
from rlnotes.control_batch import q_learning_from_batch
from rlnotes.envs import TabularEnv, book_grid, cliff_walking, cross_grid, swamp
from rlnotes.envs.toy_text import mdp_from_gymnasium
from rlnotes.exploration import (
    decaying,
    epsilon_greedy,
    exploration_function,
    visit_count_alpha,
)
from rlnotes.mdp import TabularMDP, q_value_iteration
from rlnotes.model_based import estimate_model
from rlnotes.rollouts import rollouts

LEARNERS = [q_learning, sarsa]


def _chain(reward: float, terminal: bool, n_actions: int = 1, rewards=None) -> TabularEnv:
    """One state ``A`` (start). Every action pays ``reward`` (or ``rewards[a]``) and goes to the
    terminal end state ``x`` (``terminal=True``) or stays in ``A`` (a loop that never ends)."""
    acts = [f"a{i}" for i in range(n_actions)]
    P = np.zeros((2, n_actions, 2))
    R = np.zeros((2, n_actions, 2))
    P[1, :, 1] = 1.0
    k = 1 if terminal else 0
    P[0, :, k] = 1.0
    R[0, :, k] = reward if rewards is None else rewards
    return TabularEnv(TabularMDP(["A", "x"], acts, P, R, [False, True], [1.0, 0.0]))


def _coin() -> TabularEnv:
    """One state ``A``, one action to the end: reward 1 or 0 with probability 1/2 each (two
    terminal states ``win``, ``lose``)."""
    P = np.zeros((3, 1, 3))
    R = np.zeros((3, 1, 3))
    P[0, 0, 1] = P[0, 0, 2] = 0.5
    R[0, 0, 1] = 1.0
    P[1, 0, 1] = P[2, 0, 2] = 1.0
    mdp = TabularMDP(["A", "win", "lose"], ["go"], P, R, [False, True, True], [1.0, 0, 0])
    return TabularEnv(mdp)


def _greedy_rollout(mdp: TabularMDP, policy: dict, max_steps: int = 100):
    """Follow the greedy action from the start of a deterministic world: (return, path)."""
    s = int(np.argmax(mdp.start))
    ret, path = 0.0, [mdp.states[s]]
    for _ in range(max_steps):
        if mdp.terminal[s]:
            return ret, path
        a = mdp.action_index(policy[mdp.states[s]])
        s2 = int(np.argmax(mdp.P[s, a]))
        ret += mdp.R[s, a, s2]
        s = s2
        path.append(mdp.states[s])
    return None, path


def _legal_max_err(Q: np.ndarray, Q_star: np.ndarray, legal: np.ndarray) -> float:
    return float(np.max(np.abs(Q[..., legal] - Q_star[legal])))


def _policy_of_run(res, i: int) -> dict:
    """The greedy policy of run ``i`` of a many-run result (first of tied actions)."""
    from rlnotes.qtable import policy_of

    return policy_of(res.Q[i], res.available, res.states, res.actions)[0]


# --------------------------------------------------------------------------------------------
# epsilon-greedy and the exploration function
# --------------------------------------------------------------------------------------------
def test_epsilon_greedy_greedy_action_frequency():
    """Deck 000 "How to explore?" (epsilon-greedy): the greedy action has probability
    1 - eps + eps/|A| = 1 - 0.2 + 0.2/4 = 0.85, every other action eps/|A| = 0.05. 100 000
    independent choices (seed 1); tolerance 4 sigma, sigma = sqrt(p (1 - p) / n)."""
    n = 100_000
    a = epsilon_greedy(np.tile([1.0, 3.0, 2.0, 0.0], (n, 1)), 0.2, rng=1)
    freq = np.bincount(a, minlength=4) / n
    p = np.array([0.05, 0.85, 0.05, 0.05])
    assert np.all(np.abs(freq - p) <= 4 * np.sqrt(p * (1 - p) / n))
    one = epsilon_greedy([1.0, 3.0, 2.0, 0.0], 0.0, rng=0)
    assert isinstance(one, int) and one == 1


def test_epsilon_greedy_draws_coin_then_pick():
    """The documented draws: ``coin, pick = rng.random(2)``; explore if coin < epsilon, then
    the floor(pick * m)-th of the m candidates. Q = [5, -inf, 5, 1]. Seed 1 draws
    (0.512, 0.950): with eps = 0.7 it explores among the 3 available actions [0, 2, 3] and
    takes index floor(0.950 * 3) = 2, action 3; with eps = 0.5 it exploits the tie [0, 2] and
    takes index floor(0.950 * 2) = 1, action 2. Seed 0 draws (0.637, 0.270): exploit, index 0."""
    q = [5.0, -np.inf, 5.0, 1.0]
    assert np.random.default_rng(1).random(2).round(3).tolist() == [0.512, 0.95]
    assert epsilon_greedy(q, 0.7, rng=1) == 3
    assert epsilon_greedy(q, 0.5, rng=1) == 2
    assert np.random.default_rng(0).random(2).round(3).tolist() == [0.637, 0.27]
    assert epsilon_greedy(q, 0.5, rng=0) == 0


def test_epsilon_greedy_ties_uniform_and_unavailable_actions():
    """Ties in argmax broken uniformly (DESIGN.md): Q = [2, 2, 0, 2], eps = 0 gives actions 0,
    1, 3 with 1/3 each, action 2 never (4 sigma = 0.006 for n = 100 000); ``-inf`` marks an
    unavailable action, never drawn even with eps = 1."""
    n = 100_000
    tol = 4 * math.sqrt(1 / 3 * 2 / 3 / n)
    freq = np.bincount(epsilon_greedy(np.tile([2.0, 2.0, 0.0, 2.0], (n, 1)), 0.0, 2), minlength=4)
    assert freq[2] == 0 and np.all(np.abs(freq[[0, 1, 3]] / n - 1 / 3) <= tol)
    freq = np.bincount(epsilon_greedy(np.tile([0.0, -np.inf, 5.0], (1000, 1)), 1.0, 4), minlength=3)
    assert freq[1] == 0 and freq.sum() == 1000
    with pytest.raises(ValueError, match=r"epsilon must be in \[0, 1\], got 1.5"):
        epsilon_greedy([1.0, 2.0], 1.5)
    with pytest.raises(ValueError, match="at least one available action"):
        epsilon_greedy([-np.inf, -np.inf], 0.1)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.integers(-3, 3), min_size=1, max_size=6),
    st.lists(st.booleans(), min_size=6, max_size=6),
    st.sampled_from([0.0, 0.3, 1.0]),
    st.integers(0, 2**16),
)
def test_epsilon_greedy_only_legal_and_greedy_among_ties(q, mask, eps, seed):
    """Property: the choice is always an available action; with eps = 0 always one of the tied
    maxima over the available actions (integer-valued Q, so ties are frequent)."""
    legal = np.array(mask[: len(q)])
    legal[0] |= not legal.any()
    q = np.where(legal, np.array(q, dtype=float), -np.inf)
    a = epsilon_greedy(np.tile(q, (20, 1)), eps, seed)
    assert legal[a].all()
    if eps == 0.0:
        assert np.all(q[a] == q[legal].max())


def test_learners_choose_with_the_same_rule():
    """Inside the learners: one state, 4 actions to the end state with rewards [1, 3, 2, 0],
    Q0 = those rewards, so every target equals Q (terminal: target = r) and Q never moves; the
    choice is epsilon-greedy with eps = 0.2 throughout. 5000 one-step episodes (seed 5): the
    greedy action 1 is taken 0.85 of the time, within 4 sigma = 0.0202."""
    rewards = np.array([1.0, 3.0, 2.0, 0.0])
    env = _chain(0.0, True, 4, rewards)
    Q0 = np.array([rewards, np.zeros(4)])
    for learner in LEARNERS:
        res = learner(env, 5000, 0.5, 0.9, 0.2, rng=5, Q0=Q0)
        assert np.array_equal(res.Q[0], rewards)
        freq = res.visits[0] / 5000
        assert abs(freq[1] - 0.85) <= 4 * math.sqrt(0.85 * 0.15 / 5000)
        assert np.array_equal(res.lengths, np.ones(5000))


def test_exploration_function_by_hand():
    """Deck 000 "How to explore?": f(u, n) = u + k/n. f(0.5, 4; k = 2) = 1; n = 0 is +inf (an
    untried action is tried first); an unavailable action (u = -inf) stays -inf."""
    assert exploration_function(0.5, 4, 2.0) == 1.0
    f = exploration_function(np.array([1.0, 1.0, -np.inf, -np.inf]), np.array([0, 1, 0, 3]), 2.0)
    assert f.tolist() == [np.inf, 3.0, -np.inf, -np.inf]
    assert exploration_function(np.zeros((2, 3)), np.ones(3), 1.5).shape == (2, 3)
    with pytest.raises(ValueError, match="k must be >= 0"):
        exploration_function(0.0, 1, -1.0)


def test_exploration_bonus_is_k_over_n_in_the_learners():
    """f(u, n) = u + k/n inside the learners, where n = 1, 2 tell k/n from k/(n + 1) and k*n.
    One state, actions a0 (reward 1) and a1 (reward 0.5) to the end, alpha = 1 (Q = the last
    reward), k = 2, epsilon 0. Episodes 1-2 try each action once (n = 0 is +inf). Then
    f = (1 + 2/1, 0.5 + 2/1) = (3, 2.5): a0; N = (2, 1): f = (1 + 2/2, 2.5) = (2, 2.5): a1;
    so after 4 episodes N = (2, 2). With k/(n + 1) it would be (2, 1.5) -> a0, (1.67, 1.5) -> a0:
    N = (3, 1); with k*n: (3, 2.5) -> a0, (5, 2.5) -> a0: N = (3, 1)."""
    env = _chain(0.0, True, 2, np.array([1.0, 0.5]))
    for learner in LEARNERS:
        for seed in range(4):
            res = learner(env, 4, 1.0, 0.9, None, rng=seed, exploration=2.0)
            assert res.visits[0].tolist() == [2, 2]
            assert learner(env, 2, 1.0, 0.9, None, rng=seed, exploration=2.0).visits[
                0
            ].tolist() == [1, 1]


# --------------------------------------------------------------------------------------------
# schedules
# --------------------------------------------------------------------------------------------
def test_schedules_by_hand():
    """Deck 000: "we can think about lowering epsilon as the learning progresses".
    Exponential 1 -> 0.1 in 10 steps: rate 0.1^(1/10), value 0.1^(5/10) = 0.3162 at 5, 0.1 from
    10 on. Inverse (1/t) 1 -> 0.1 in 9 steps: 1 / (1 + e). Linear 1 -> 0 in 4 steps: 1, 0.75,
    0.5, 0.25, 0. visit_count_alpha: alpha = 1/N (1, 1/2, 1/3; deck 001 "learning rate must be
    annealed"), 1/N^0.8; power 0.5 is not Robbins-Monro (sum alpha^2 = sum 1/n diverges)."""
    e = decaying(1.0, 0.1, steps=10)
    assert e(0) == 1.0 and e(5) == pytest.approx(math.sqrt(0.1)) and e(10) == pytest.approx(0.1)
    assert e(50) == 0.1 and e(np.arange(3)).shape == (3,)
    inv = decaying(1.0, 0.1, steps=9, kind="inverse")
    assert [inv(k) for k in (0, 1, 3, 9, 20)] == pytest.approx([1.0, 0.5, 0.25, 0.1, 0.1])
    lin = decaying(1.0, 0.0, steps=4, kind="linear")
    assert lin(np.arange(6)).tolist() == [1.0, 0.75, 0.5, 0.25, 0.0, 0.0]
    assert decaying(0.5, 0.0, rate=0.5)(2) == 0.125
    assert visit_count_alpha()(np.array([1, 2, 3])) == pytest.approx([1, 1 / 2, 1 / 3])
    assert visit_count_alpha(0.8)(32) == pytest.approx(32**-0.8)
    with pytest.raises(ValueError, match=r"power must be in \(0.5, 1\], got 0.5"):
        visit_count_alpha(0.5)
    with pytest.raises(ValueError, match="exactly one of steps or rate"):
        decaying(1.0, 0.1)
    with pytest.raises(ValueError, match="never reaches end = 0"):
        decaying(1.0, 0.0, steps=10)


def test_epsilon_schedule_is_used_per_episode():
    """A decaying epsilon reaches the learner per episode: with epsilon 1 for episode 0 and 0
    after (linear, 1 step), a one-state world with rewards [1, 3, 2, 0] and Q0 = those rewards
    takes only the greedy action 1 from episode 1 on."""
    rewards = np.array([1.0, 3.0, 2.0, 0.0])
    env = _chain(0.0, True, 4, rewards)
    sched = decaying(1.0, 0.0, steps=1, kind="linear")
    for learner in LEARNERS:
        for seed in range(4):
            res = learner(env, 50, 0.5, 0.9, sched, rng=seed, Q0=np.array([rewards, [0] * 4]))
            assert res.visits[0, 1] >= 49 and res.visits[0].sum() == 50


def test_step_size_is_a_plain_function_of_the_visit_count():
    """alpha = 1/N(s, a), N counting this visit, makes Q(s, a) the plain average of its samples
    (S&B eq. 2.3). In the coin world (reward 1 or 0, then the end) Q(A, go) after 25 episodes
    is the fraction of wins among the 25 rewards recorded in the trace (to 1e-12); with
    1/(N + 1) it would be 25/26 of that. ``alpha=lambda n: 0.1`` and
    ``lambda n: min(1, 1/n)`` are accepted; a schedule leaving (0, 1] is an error naming N."""
    env = _coin()
    for learner in LEARNERS:
        for alpha in (visit_count_alpha(), lambda n: 1 / n, lambda n: min(1, 1 / n)):
            res = learner(env, 25, alpha, 0.9, 0.0, rng=4, trace=True)
            wins = [u.r for u in res.trace]
            assert len(wins) == 25 and 0 < sum(wins) < 25
            assert res.Q[0, 0] == pytest.approx(np.mean(wins), abs=1e-12)
            assert res.trace[0].new == res.trace[0].sample  # alpha(1) = 1
        res = learner(env, 3, lambda n: 0.1, 0.9, 0.0, rng=4, trace=True)
        assert res.trace[0].new == pytest.approx(0.1 * res.trace[0].sample)
        with pytest.raises(ValueError, match=r"alpha\(N=2\) must be in \(0, 1\], got 2"):
            learner(env, 3, lambda n: n, 0.9, 0.0, rng=4)


# --------------------------------------------------------------------------------------------
# the update, by hand: termination vs truncation, SARSA vs Q-learning
# --------------------------------------------------------------------------------------------
def test_terminal_transition_never_bootstraps_with_optimistic_q0():
    """DESIGN.md "terminal transitions never bootstrap (target = r, even with optimistic initial
    values)". Deck 000's ``D, exit, x, +10`` (cross_grid started in D), Q0 = +10, alpha = 0.5,
    gamma = 0.9: Q(D, exit) <- 10 + 0.5 (10 - 10) = 10 (bootstrapping Q0(x) = 10 would give
    10 + 0.5 (10 + 9 - 10) = 14.5). With r = +1: 10 + 0.5 (1 - 10) = 5.5, then
    5.5 + 0.5 (1 - 5.5) = 3.25 after a second episode."""
    env = cross_grid(start=["D"])
    d, ex = env.mdp.index("D"), env.mdp.action_index("exit")
    chain = _chain(1.0, True)
    for learner in LEARNERS:
        res = learner(env, 1, 0.5, 0.9, 0.0, Q0=10.0)
        assert res.Q[d, ex] == 10.0 and res.returns.tolist() == [10.0]
        assert np.all(np.isneginf(res.Q[env.mdp.index("x")]))  # terminal: no action
        assert learner(chain, 1, 0.5, 0.9, 0.0, Q0=10.0).Q[0, 0] == 5.5
        assert learner(chain, 2, 0.5, 0.9, 0.0, Q0=10.0).Q[0, 0] == 3.25
    assert q_learning_from_batch([("D", "exit", "x", 10.0)], 0.5, 0.9, Q0=10.0).Q[0, 0] == 10.0
    assert q_learning_from_batch([("D", "exit", "x", 1.0)], 0.5, 0.9, Q0=10.0).Q[0, 0] == 5.5


def test_truncation_bootstraps_termination_does_not():
    """Two hand examples, alpha = 0.5, gamma = 0.9, reward 1 per step, one step per episode.
    A -> A cut by the time limit max_steps = 1 (truncation) bootstraps: from Q0 = 0,
    Q = 0.5 (1 + 0.9 * 0) = 0.5, then 0.5 + 0.5 (1 + 0.9 * 0.5 - 0.5) = 0.975; from Q0 = 10,
    10 + 0.5 (1 + 9 - 10) = 10. A -> x (termination): 0.5, then 0.75; from Q0 = 10: 5.5."""
    loop, end = _chain(1.0, False), _chain(1.0, True)
    for learner in LEARNERS:
        res = learner(loop, 2, 0.5, 0.9, 0.3, rng=0, max_steps=1)
        assert res.Q[0, 0] == 0.975
        assert res.truncated.tolist() == [True, True] and res.lengths.tolist() == [1, 1]
        assert learner(loop, 1, 0.5, 0.9, 0.3, rng=0, max_steps=1, Q0=10.0).Q[0, 0] == 10.0
        res = learner(end, 2, 0.5, 0.9, 0.3, rng=0, max_steps=1)
        assert res.Q[0, 0] == 0.75 and not res.truncated.any()
        assert learner(end, 1, 0.5, 0.9, 0.3, rng=0, Q0=10.0).Q[0, 0] == 5.5


def test_sarsa_bootstraps_from_the_next_action_q_learning_from_the_max():
    """One state A, actions a0, a1 looping with r = 1, Q0 = (10, 0), epsilon = 1 (uniform),
    alpha = 0.5, gamma = 0.9, one step per episode (max_steps = 1, a truncation). SARSA's
    sample is 1 + 0.9 Q(A, A') with A' its next action: 10 (A' = a0) or 1 (A' = a1), so a0 goes
    to 10 or 10 + 0.5 (1 - 10) = 5.5 and a1 to 0 + 0.5 (10 - 0) = 5 or 0.5. Q-learning's
    sample is 1 + 0.9 max = 10 always: a0 stays 10, a1 goes to 5. Over seeds 0-19 SARSA shows
    all four outcomes (a SARSA that bootstrapped with the max would show only 10 and 5)."""
    env = _chain(1.0, False, 2)
    Q0 = np.array([[10.0, 0.0], [0.0, 0.0]])
    seen_sarsa, seen_q = set(), set()
    for seed in range(20):
        u = sarsa(env, 1, 0.5, 0.9, 1.0, rng=seed, Q0=Q0, max_steps=1, trace=True).trace[0]
        seen_sarsa.add((u.a, u.new))
        u = q_learning(env, 1, 0.5, 0.9, 1.0, rng=seed, Q0=Q0, max_steps=1, trace=True).trace[0]
        seen_q.add((u.a, u.new))
    assert seen_sarsa == {("a0", 10.0), ("a0", 5.5), ("a1", 5.0), ("a1", 0.5)}
    assert seen_q == {("a0", 10.0), ("a1", 5.0)}


def test_the_trace_writes_out_every_update():
    """deck 000 "Q-learning (one episode of)": on the deterministic cross world started in D,
    Q0 = 0: the only update is D, exit, x, +10: old 0, sample 10, new 0 + 0.5 (10 - 0) = 5."""
    res = q_learning(cross_grid(noise=0.0, start=["D"]), 1, 0.5, 1.0, 0.0, rng=0, trace=True)
    assert [tuple(u) for u in res.trace] == [("D", "exit", 10.0, "x", 0.0, 10.0, 5.0)]


# --------------------------------------------------------------------------------------------
# Q-learning reaches Q*; cliff walking; the readable loop on Gymnasium's own env
# --------------------------------------------------------------------------------------------
def test_q_learning_reaches_q_star_on_book_grid():
    """Q-learning with random behaviour (epsilon = 1: off-policy, deck 001 "can learn from any
    data") and the annealed alpha = 1 / N(s, a)^0.8 (Robbins-Monro; deck 001 "each
    state-action visited infinitely often, learning rate annealed") on the CS188 BookGrid,
    gamma = 0.9, noise 0.2, approaches the planner's Q* (q_value_iteration). 4 runs x 2000
    episodes, seed 7: measured max error over all legal (s, a) and runs 0.071 (0.034-0.071 per run);
    asserted < 0.1."""
    env = book_grid()
    plan = q_value_iteration(env.mdp, 0.9)
    res = q_learning(env, 2000, visit_count_alpha(0.8), 0.9, 1.0, runs=4, rng=7)
    assert _legal_max_err(res.Q, plan.Q, env.mdp.available) < 0.1
    assert res.visits[:, env.mdp.available].min() > 100


def test_cliff_walking_sarsa_safer_than_q_learning():
    """S&B Example 6.6 / Figure 6.4 (cliff walking, epsilon = 0.1, alpha = 0.5, gamma = 1):
    online, SARSA's sum of rewards per episode is about -25, Q-learning's about -50; Q-learning
    learns the optimal path along the cliff edge (13 steps, return -13), SARSA the longer, safer
    path. 50 runs x 500 episodes, seed 2026. Measured: mean return over episodes 400-500 SARSA
    -26.4, Q-learning -49.8; every Q-learning run's greedy path returns -13 (row
    y = 2 along the cliff); SARSA's run-averaged greedy path goes up to the top row y = 4."""
    env = cliff_walking()
    mdp = env.mdp
    ql = q_learning(env, 500, 0.5, 1.0, 0.1, runs=50, rng=2026)
    sa = sarsa(env, 500, 0.5, 1.0, 0.1, runs=50, rng=2026)
    q_late, s_late = ql.returns[:, 400:500].mean(), sa.returns[:, 400:500].mean()
    assert s_late > q_late
    assert -30 < s_late < -20 and -55 < q_late < -45
    for i in range(50):
        assert _greedy_rollout(mdp, _policy_of_run(ql, i))[0] == -13
    ret, path = _greedy_rollout(mdp, ql.policy)
    assert ret == -13 and path[1:12] == [(x, 2) for x in range(1, 12)]
    ret, path = _greedy_rollout(mdp, sa.policy)
    assert ret < -13 and max(y for x, y in path if 2 < x < 11) == 4
    assert ql.policy[(1, 1)] == "north" and ql.ties[(1, 1)] == ("north",)


def test_readable_q_learning_on_gymnasium_cliff_walking_by_interaction():
    """The same function on Gymnasium's own CliffWalking-v1 through env.reset / env.step (no
    model read): 4 x 12, start 36, goal 47; the cliff pays -100 and returns to the start.
    After 300 episodes (alpha 0.5, eps 0.1, gamma 1, seed 3) the greedy path is S&B Example
    6.6's optimal one, return -13: max_a Q(36, a) = -13 exactly (deterministic world)."""
    env = gym.make("CliffWalking-v1")
    res = q_learning(env, 300, 0.5, 1.0, 0.1, rng=3)
    assert res.mdp is None and res.Q.shape == (48, 4)
    assert res.values[36] == -13.0 and res.V[36] == -13.0
    s, _ = env.reset(seed=0)
    ret = 0
    while s != 47:
        s, r, term, trunc, _ = env.step(res.policy[s])
        ret += r
    assert ret == -13


# --------------------------------------------------------------------------------------------
# results, cost worlds, validation
# --------------------------------------------------------------------------------------------
def test_result_fields_snapshots_and_cost_view():
    """Shapes and views. One run: ``Q`` (S, A), ``returns``/``lengths`` (episodes,), ``visits``
    summing to the steps taken, snapshots every 10 episodes (0 = Q0, the last = the final Q).
    Many runs: a leading runs axis. The swamp (deck 001: "cost of each state is 1 till you
    reach the goal", horizon 30) is a cost world: ``costs = -returns`` is the number of steps of
    each episode; a reward world has ``costs = None``."""
    env = swamp()
    mdp = env.mdp
    S, A = mdp.n_states, mdp.n_actions
    one = q_learning(env, 30, 0.5, 1.0, 0.2, rng=0, record_Q_every=10)
    assert one.Q.shape == (S, A) and one.returns.shape == one.lengths.shape == (30,)
    assert one.visits.sum() == one.lengths.sum() and one.runs == 1
    assert one.snapshot_episodes.tolist() == [0, 10, 20, 30]
    assert np.array_equal(one.Q_snapshots[0], np.where(mdp.available, 0.0, -np.inf))
    assert np.array_equal(one.Q_snapshots[-1], one.Q)
    assert one.convention == "cost" and np.array_equal(one.costs, one.lengths)
    assert one.params["max_steps"] == 30 and one.lengths.max() <= 30
    assert set(one.policy) == set(mdp.states) and one.policy[(5, 2)] is None
    assert one.values[(5, 2)] == 0.0 and ((1, 2), "east") in one.q_table
    many = q_learning(env, 30, 0.5, 1.0, 0.2, runs=2, rng=0)
    assert many.Q.shape == (2, S, A) and many.Q_mean.shape == (S, A)
    assert many.returns.shape == (2, 30) and many.mean_returns.shape == (30,)
    assert q_learning(cross_grid(), 2, 0.5, 0.9, 0.1).costs is None
    assert DEFAULT_MAX_STEPS == 10_000
    assert repr(one).startswith("ControlResult(q_learning on swamp, runs=1, episodes=30")


def test_validation_messages():
    env = cross_grid()
    cases = [
        (dict(alpha=1.5), ValueError, r"alpha must be in \(0, 1\], got 1.5"),
        (dict(alpha=0.0), ValueError, r"alpha must be in \(0, 1\], got 0.0"),
        (dict(gamma=1.1), ValueError, r"gamma must be in \[0, 1\], got 1.1"),
        (dict(epsilon=-0.1), ValueError, r"epsilon must be in \[0, 1\], got -0.1"),
        (dict(episodes=0), ValueError, r"episodes must be an int in \[1, inf\), got 0"),
        (dict(runs=1.5), TypeError, "runs must be an int, got float 1.5"),
        (dict(max_steps=0), ValueError, r"max_steps must be an int in \[1, inf\), got 0"),
        (dict(epsilon=lambda e: 2.0), ValueError, r"epsilon\(0\) must be in \[0, 1\]"),
        (dict(exploration=-1.0), ValueError, "exploration must be >= 0"),
        (dict(Q0=np.zeros(3)), ValueError, "Q0 must be a number or an"),
        (dict(rng=[np.random.default_rng(0)], runs=2), ValueError, "must hold runs = 2"),
        (dict(rng=[0, 1], runs=2), TypeError, "item 0 is int 0"),
        (dict(epsilon=None), ValueError, "epsilon is required"),
        (dict(colour="red"), TypeError, "unknown option 'colour'"),
        (dict(alpha=[0.5, 0.5, 0.5], runs=2), ValueError, "alpha per run must be 1-d with runs"),
    ]
    for learner in LEARNERS:
        for change, err, msg in cases:
            kw = dict(env=env, episodes=2, alpha=0.5, gamma=0.9, epsilon=0.1)
            kw.update(change)
            with pytest.raises(err, match=msg):
                learner(**kw)
    with pytest.raises(TypeError, match="reset"):
        q_learning(object(), 1, 0.5, 0.9, 0.1)
    with pytest.raises(TypeError, match="got a TabularMDP"):
        q_learning(env.mdp, 1, 0.5, 0.9, 0.1)


# --------------------------------------------------------------------------------------------
# batch (off-policy) Q-learning
# --------------------------------------------------------------------------------------------
DECK_AE = """
B, east, C, -1
C, east, D, -1
D, exit, x, +10

B, east, C, -1
C, east, D, -1
D, exit, x, +10

E, north, C, -1
C, east, D, -1
D, exit, x, +10

E, north, C, -1
C, east, A, -1
A, exit, x, -10
"""


def test_batch_q_learning_on_the_decks_episodes_by_hand():
    """Deck 000's four A-E episodes (slide 11), one sweep, alpha = 1/2, gamma = 1, Q0 = 0; max
    over the actions seen in each state. Episode 1: Q(B,e) = -1/2, Q(C,e) = -1/2, Q(D,x) = 5.
    Episode 2: Q(B,e) = -1/2 + 1/2 (-1 - 1/2 + 1/2) = -1, Q(C,e) = -1/2 + 1/2 (-1 + 5 + 1/2) =
    1.75, Q(D,x) = 7.5. Episode 3: Q(E,n) = 1/2 (-1 + 1.75) = 0.375, Q(C,e) = 1.75 + 1/2 (6.5 -
    1.75) = 4.125, Q(D,x) = 8.75. Episode 4: Q(E,n) = 0.375 + 1/2 (3.125 - 0.375) = 1.75,
    Q(C,e) = 4.125 + 1/2 (-1 + 0 - 4.125) = 1.5625, Q(A,x) = -5."""
    res = q_learning_from_batch(DECK_AE, 0.5, 1.0)
    assert res.q_table == {
        ("B", "east"): -1.0,
        ("C", "east"): 1.5625,
        ("D", "exit"): 8.75,
        ("E", "north"): 1.75,
        ("A", "exit"): -5.0,
    }
    assert res.terminal[res.states.index("x")] and res.policy["x"] is None
    assert res.visits.sum() == 12 and res.n_transitions == 12


def _random_data(env, n: int, seed: int):
    mdp = env.mdp
    uniform = mdp.available / np.maximum(mdp.available.sum(axis=1, keepdims=True), 1)
    return rollouts(env, uniform, n, rng=seed)


def test_batch_q_learning_recovers_q_star_from_random_data():
    """Deck 001 "Q-learning: learning off-policy ... can learn from any data". Data: episodes
    of the uniformly random policy (seed 1). Deterministic cross_grid (noise 0), 100 episodes:
    alpha = 1, 50 sweeps give the planner's Q* (gamma = 0.9) to 1e-9 (measured 0). Noisy
    BookGrid (noise 0.2), 150 episodes: alpha = 1 / N^0.6, 60 sweeps converge to the Q* of the
    model estimated from the same data (certainty equivalence; measured max error 0.011,
    asserted < 0.02), within sampling error of the true Q* (measured 0.104, asserted < 0.15),
    with the planner's greedy policy."""
    env = cross_grid(noise=0.0)
    mdp = env.mdp
    kw = dict(states=mdp.states, actions=mdp.actions, available=mdp.available)
    res = q_learning_from_batch(_random_data(env, 100, 1), 1.0, 0.9, sweeps=50, **kw)
    assert _legal_max_err(res.Q, q_value_iteration(mdp, 0.9).Q, mdp.available) < 1e-9
    env = book_grid()
    mdp = env.mdp
    kw = dict(states=mdp.states, actions=mdp.actions, available=mdp.available)
    data = _random_data(env, 150, 1)
    res = q_learning_from_batch(data, visit_count_alpha(0.6), 0.9, sweeps=60, **kw)
    plan = q_value_iteration(mdp, 0.9)
    learned = q_value_iteration(estimate_model(data, mdp.states, mdp.actions).mdp, 0.9)
    assert _legal_max_err(res.Q, learned.Q, mdp.available) < 0.02
    assert _legal_max_err(res.Q, plan.Q, mdp.available) < 0.15
    assert res.policy == plan.policy


def test_batch_validation():
    with pytest.raises(ValueError, match="at least one transition"):
        q_learning_from_batch([], 0.5, 0.9)
    with pytest.raises(ValueError, match="not in states/actions"):
        q_learning_from_batch([("A", "go", "B", 1.0)], 0.5, 0.9, states=["A"])
    with pytest.raises(ValueError, match=r"sweeps must be an int in \[1, inf\)"):
        q_learning_from_batch([("A", "go", "B", 1.0)], 0.5, 0.9, sweeps=0)
    with pytest.raises(TypeError, match="expected a Transition"):
        q_learning_from_batch([3], 0.5, 0.9)


# --------------------------------------------------------------------------------------------
# Gymnasium toy-text worlds
# --------------------------------------------------------------------------------------------
def test_frozen_lake_model_and_learning():
    """Gymnasium 1.4 frozen_lake.py, FrozenLake-v1 (4x4, is_slippery, success_rate 1/3): each
    move goes the intended way or to either side with 1/3. From the start 0, LEFT (action 0):
    left and up hit the edge (stay in 0), down goes to 4: P = 2/3, 1/3. Holes 5, 7, 11, 12 and
    the goal 15 are terminal (entered with done=True); the start is 0; the episode limit is the
    spec's 100 steps. Q-learning runs on the converted model: 2 runs x 300 episodes, returns 0
    or 1 (the goal pays 1)."""
    env = gym.make("FrozenLake-v1")
    mdp = mdp_from_gymnasium(env)
    assert mdp.n_states == 16 and mdp.actions == ["left", "down", "right", "up"]
    assert np.allclose(mdp.P.sum(axis=2), 1.0, atol=1e-12)
    assert mdp.P[0, 0, 0] == pytest.approx(2 / 3) and mdp.P[0, 0, 4] == pytest.approx(1 / 3)
    assert np.flatnonzero(mdp.terminal).tolist() == [5, 7, 11, 12, 15]
    assert mdp.start.tolist() == [1.0] + [0.0] * 15
    assert mdp.R[14, 2, 15] == 1.0 and mdp.R.sum() == pytest.approx(mdp.R[:, :, 15].sum())
    res = q_learning(env, 300, 0.1, 0.99, 0.1, runs=2, rng=0)
    assert res.params["max_steps"] == 100 and set(np.unique(res.returns)) <= {0.0, 1.0}
    assert res.returns.sum() > 0 and res.lengths.max() <= 100


def test_cliff_walking_v1_model_and_learning():
    """Gymnasium 1.4 cliffwalking.py, CliffWalking-v1: 4 x 12, start 36, goal 47 (terminal);
    stepping into the cliff pays -100 and returns to the start with done=False (not terminal),
    as in S&B Example 6.6, whose optimal return is -13. After 300 episodes of Q-learning
    (alpha 0.5, eps 0.1, seed 3, 2 runs) both runs' greedy path is that -13 path."""
    env = gym.make("CliffWalking-v1")
    mdp = mdp_from_gymnasium(env)
    assert np.flatnonzero(mdp.terminal).tolist() == [47] and mdp.start[36] == 1.0
    up, right = mdp.action_index("up"), mdp.action_index("right")
    assert mdp.P[36, right, 36] == 1.0 and mdp.R[36, right, 36] == -100.0
    assert mdp.P[36, up, 24] == 1.0 and mdp.R[36, up, 24] == -1.0
    res = q_learning(env, 300, 0.5, 1.0, 0.1, runs=2, rng=3)
    for i in range(2):
        assert _greedy_rollout(res.mdp, _policy_of_run(res, i))[0] == -13


def test_taxi_done_transitions_get_terminal_copies():
    """Gymnasium 1.4 taxi.py, Taxi-v4: ``done`` belongs to the successful dropoff, but its
    state (passenger delivered at the destination) is also entered by moving back into it
    (done=False). The 4 such states (one per destination: 0, 85, 410, 475) get terminal copies
    ``("done", s)``: 500 + 4 states, rows sum to 1, dropoff at the destination pays +20."""
    env = gym.make("Taxi-v4")
    mdp = mdp_from_gymnasium(env)
    assert mdp.n_states == 504 and mdp.states[500:] == [("done", s) for s in (0, 85, 410, 475)]
    assert np.flatnonzero(mdp.terminal).tolist() == [500, 501, 502, 503]
    assert np.allclose(mdp.P.sum(axis=2), 1.0, atol=1e-12)
    s, a = 16, mdp.action_index("dropoff")  # taxi at R (0, 0), passenger in taxi, going to R
    taxi = env.unwrapped
    assert list(taxi.decode(s)) == [0, 0, 4, 0] and taxi.P[s][a] == [(1.0, 0, 20, True)]
    assert mdp.P[s, a, mdp.index(("done", 0))] == 1.0 and mdp.R[s, a, 500] == 20.0
    res = q_learning(env, 3, 0.5, 0.9, 0.1, runs=2, rng=0)
    assert res.params["max_steps"] == 200 and res.Q.shape == (2, 504, 6)


class _NoModel(gym.Env):
    """A Gymnasium env without a tabular model: our cliff, its ``mdp`` hidden."""

    def __init__(self) -> None:
        self._env = cliff_walking()
        self.observation_space = self._env.observation_space
        self.action_space = self._env.action_space

    def reset(self, *, seed=None, options=None):
        return self._env.reset(seed=seed)

    def step(self, action):
        return self._env.step(action)


def test_env_without_model_is_stepped():
    """An env with no tabular model is stepped with env.step, one run after the other; the
    learner still finds the cliff's -13 path (2 runs x 200 episodes, seed 0; actions are the
    indices 0..3 = north, south, east, west). Deterministic for a seed."""
    mdp = cliff_walking().mdp
    a = q_learning(_NoModel(), 200, 0.5, 1.0, 0.1, runs=2, rng=0)
    assert a.mdp is None and a.Q.shape == (2, mdp.n_states, 4)
    b = q_learning(_NoModel(), 10, 0.5, 1.0, 0.1, runs=2, rng=0)
    c = q_learning(_NoModel(), 10, 0.5, 1.0, 0.1, runs=2, rng=0)
    assert np.array_equal(b.Q, c.Q) and np.array_equal(b.returns, c.returns)
    for i in range(2):
        pol = {mdp.states[s]: mdp.actions[k] for s, k in _policy_of_run(a, i).items()}
        assert _greedy_rollout(mdp, pol)[0] == -13
    res = sarsa(_NoModel(), 30, 0.5, 1.0, 0.1, rng=1, max_steps=20)
    assert res.truncated.any() and res.lengths.max() == 20


def test_tabular_env_time_limit_is_the_default():
    env = TabularEnv(cross_grid().mdp, max_steps=3)
    res = sarsa(env, 20, 0.5, 0.9, 0.5, runs=2, rng=0)
    assert res.params["max_steps"] == 3 and res.lengths.max() <= 3


class _NanReward(_NoModel):
    """Our cliff, but every step pays NaN (a broken environment)."""

    def step(self, action):
        s, _, terminated, truncated, info = self._env.step(action)
        return s, float("nan"), terminated, truncated, info


@pytest.mark.parametrize("learner", LEARNERS)
def test_nan_reward_is_a_clear_error(learner):
    """A NaN reward makes Q(s, a) NaN; the next greedy choice there has no best action and says
    so (a ValueError, not an IndexError or a silently wrong table)."""
    with pytest.raises(ValueError, match=r"has no greedy action \(a NaN reward"):
        learner(_NanReward(), 5, 0.5, 1.0, 0.0, rng=0)
