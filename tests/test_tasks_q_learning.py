"""Exercises of notebooks 05 and 06 (rlnotes.tasks.q_learning): the expected answers are the ones
derived by hand, the references pass, wrong answers fail with the hint, untouched stubs print
"not attempted yet"."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.exercises import Exercise
from rlnotes.exploration import epsilon_greedy
from rlnotes.mdp import q_value_iteration
from rlnotes.tasks import q_learning as tasks


def good_q_update(Q, s, a, r, s_next, alpha, gamma, terminal=False):
    sample = r if terminal else r + gamma * max(Q[s_next].values())
    Q[s][a] = Q[s][a] + alpha * (sample - Q[s][a])
    return Q


def good_epsilon_greedy_probs(q_values, epsilon):
    best = max(q_values)
    ties = sum(q == best for q in q_values)
    n = len(q_values)
    return [epsilon / n + ((1 - epsilon) / ties if q == best else 0.0) for q in q_values]


def good_q_learning_grid(env, episodes, alpha, gamma, epsilon, seed):
    """A student's loop, written independently of the reference (a dict of rows, the update
    in the (1 - alpha) Q + alpha sample form)."""
    rng = np.random.default_rng(seed)
    legal = env.mdp.available
    Q = np.where(legal, 0.0, -np.inf)
    for e in range(episodes):
        s = env.reset(seed=seed)[0] if e == 0 else env.reset()[0]
        while True:
            explore = rng.random() < epsilon
            a = rng.choice(np.flatnonzero(legal[s])) if explore else np.argmax(Q[s])
            s2, r, terminated, truncated, _ = env.step(a)
            sample = r if terminated else r + gamma * Q[s2].max()
            Q[s, a] = (1 - alpha) * Q[s, a] + alpha * sample
            s = s2
            if terminated or truncated:
                break
    return Q


def test_registry():
    assert tasks.EXERCISES == {
        "q_update": tasks.q_update,
        "epsilon_greedy_probs": tasks.epsilon_greedy_probs,
        "q_learning_grid": tasks.q_learning_grid,
        "q_after_two": tasks.q_after_two,
        "untried_first": tasks.untried_first,
        "cliff_online": tasks.cliff_online,
    }


def test_q_update_expected_values_by_hand():
    """Deck 000 "Q-learning (one episode of)" on the A-E grid, gamma = 1, alpha = 1/2, Q0 = 0:
    (B, east, C, -1): sample = -1 + max_a Q(C, a) = -1, Q(B, east) = 0 + 1/2 (-1 - 0) = -0.5;
    (D, exit, x, +10), x terminal: Q(D, exit) = 1/2 * 10 = 5; in the second episode
    (C, east, D, -1): sample = -1 + 5 = 4, Q(C, east) = -0.5 + 1/2 (4 + 0.5) = 1.75.
    Max over all actions: 2 + 0.1 (0.5 + 0.9 * 3 - 2) = 2.12. Self-loop: 2 + 1/4 (1 + 1/2 * 3
    - 2) = 2.125. Terminal G (Q(G) = 4 ignored): 1 + 1/2 (-1 - 1) = 0."""
    got = [c[2] for c in tasks.q_update.cases]
    assert got[0]["B"]["east"] == -0.5 and got[0]["C"] == tasks._CROSS["C"]
    assert got[1]["D"]["exit"] == 5.0
    assert got[2]["C"]["east"] == 1.75 and got[2]["B"]["east"] == -0.5
    assert got[3]["s"] == pytest.approx({"left": 1.0, "right": 2.12})
    assert got[4]["s"] == {"stay": 2.125, "go": 3.0}
    assert got[5]["s"]["go"] == 0.0 and got[5]["G"]["go"] == 4.0


def test_epsilon_greedy_probs_by_hand():
    """eps = 0.1, 3 actions: 0.1/3 each + 0.9 on the greedy one = 0.9333; two tied greedy
    actions, eps = 0.3: 0.1 + 0.35 = 0.45 each, 0.1 for the third; eps = 0: greedy only;
    eps = 1: uniform. Every row sums to 1."""
    got = [c[2] for c in tasks.epsilon_greedy_probs.cases]
    assert got[0] == pytest.approx([0.1 / 3, 0.9 + 0.1 / 3, 0.1 / 3])
    assert got[2] == pytest.approx([0.45, 0.45, 0.1])
    assert got[4] == [0.0, 1.0] and got[5] == pytest.approx([1 / 3] * 3)
    assert all(sum(p) == pytest.approx(1.0) for p in got)


@pytest.mark.parametrize("case", range(6))
def test_epsilon_greedy_probs_match_the_package_sampler(case):
    """The reference is the rule of rlnotes.exploration.epsilon_greedy: 20 000 seeded draws
    (many rows at once) give frequencies within 0.015 of it (about 5 standard errors)."""
    (q, eps), _, expected = tasks.epsilon_greedy_probs.cases[case]
    rows = np.tile(np.asarray(q, dtype=float), (20_000, 1))
    picks = epsilon_greedy(rows, eps, rng=case)
    freq = np.bincount(picks, minlength=len(q)) / picks.size
    np.testing.assert_allclose(freq, expected, atol=0.015)


def test_q_learning_grid_reference_by_hand():
    """One episode on the noiseless BookGrid from Q0 = 0 (alpha 1/2, gamma 0.9): every
    living reward is 0 and every bootstrapped max is 0, so only the last update, the exit,
    changes Q: Q(exit cell, exit) = 1/2 * (+1 or -1); all other legal pairs stay 0."""
    Q = tasks.q_learning_grid.cases[0][2]
    env = tasks.NoiselessBookGrid()
    legal = env.mdp.available
    changed = np.argwhere(legal & (Q != 0))
    assert len(changed) == 1
    s, a = changed[0]
    assert env.mdp.actions[a] == "exit" and abs(Q[s, a]) == 0.5
    assert np.all(np.isneginf(Q[~legal]))


def test_q_learning_grid_reference_reaches_q_star():
    """Noiseless grid, alpha = 1, always random (epsilon = 1), 300 episodes: asynchronous value
    iteration on a deterministic world with every pair tried many times gives Q* of
    rlnotes.mdp.q_value_iteration exactly (gamma 0.9: Q*((1, 1), north) = 0.9^5 = 0.59049,
    five moves to (4, 3) before the exit pays +1)."""
    env = tasks.NoiselessBookGrid()
    Q = tasks.q_learning_grid.reference(env, 300, 1.0, 0.9, 1.0, seed=0)
    plan = q_value_iteration(env.mdp, gamma=0.9)
    legal = env.mdp.available
    np.testing.assert_allclose(Q[legal], plan.Q[legal], atol=1e-12)
    i, j = env.mdp.index((1, 1)), env.mdp.action_index("north")
    assert Q[i, j] == pytest.approx(0.9**5)


def test_q_learning_grid_cases_are_seeded():
    """The same seed gives the same table; a different seed a different one."""
    a = tasks.q_learning_grid.reference(tasks.NoiselessBookGrid(), 50, 0.5, 0.9, 0.3, seed=1)
    b = tasks.q_learning_grid.reference(tasks.NoiselessBookGrid(), 50, 0.5, 0.9, 0.3, seed=1)
    c = tasks.q_learning_grid.reference(tasks.NoiselessBookGrid(), 50, 0.5, 0.9, 0.3, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_q_learning_grid_wrong_loops_fail(capsys):
    def bootstraps_terminal(env, episodes, alpha, gamma, epsilon, seed):
        rng = np.random.default_rng(seed)
        legal = env.mdp.available
        Q = np.where(legal, 0.0, -np.inf)
        for e in range(episodes):
            s = env.reset(seed=seed)[0] if e == 0 else env.reset()[0]
            done = False
            while not done:
                explore = rng.random() < epsilon
                a = rng.choice(np.flatnonzero(legal[s])) if explore else np.argmax(Q[s])
                s2, r, terminated, truncated, _ = env.step(a)
                nxt = Q[s2].max() if legal[s2].any() else 0.5  # V(x) = 0.5: wrong
                Q[s, a] += alpha * (r + gamma * nxt - Q[s, a])
                s, done = s2, terminated or truncated
        return Q

    result = tasks.q_learning_grid.check(bootstraps_terminal)
    out = capsys.readouterr().out
    assert not result.ok and "FAILED" in out and "Hint: rng = np.random.default_rng(seed)" in out

    def no_rng(env, episodes, alpha, gamma, epsilon, seed):
        return np.zeros((env.observation_space.n, env.action_space.n))

    assert tasks.q_learning_grid.check(no_rng).passed == 0
    capsys.readouterr()


def test_predictions_and_choices(capsys):
    """Q(C, east) after the slides' episode twice: -0.5 + 1/2 (-1 + 5 + 0.5) = 1.75 (derived in
    the notebook's update trace); the choices' right options with feedback on every option."""
    assert tasks.q_after_two.compute() == 1.75
    assert tasks.q_after_two.check(1.75).ok and not tasks.q_after_two.check(-0.75).ok
    assert not tasks.q_after_two.check(None).attempted
    for choice, right in [(tasks.untried_first, "b"), (tasks.cliff_online, "b")]:
        assert choice.correct == right
        assert all(feedback for _, feedback in choice.options.values())
        assert choice.check(right).ok
        assert not any(choice.check(k).ok for k in choice.options if k != right)
    out = capsys.readouterr().out
    assert "q_after_two: not attempted yet" in out and ": right." in out


@pytest.mark.parametrize(
    ("exercise", "fn"),
    [
        (tasks.q_update, good_q_update),
        (tasks.q_update, tasks.q_update.reference),
        (tasks.epsilon_greedy_probs, good_epsilon_greedy_probs),
        (tasks.epsilon_greedy_probs, tasks.epsilon_greedy_probs.reference),
        (tasks.q_learning_grid, good_q_learning_grid),
        (tasks.q_learning_grid, tasks.q_learning_grid.reference),
    ],
)
def test_correct_answers_pass(exercise, fn, capsys):
    result = exercise.check(fn)
    out = capsys.readouterr().out
    assert result.ok, out
    assert out.startswith(f"{exercise.name}: all {len(exercise.cases)} cases passed.")


def test_q_update_wrong_answers_fail_with_hint(capsys):
    def bootstraps_terminal(Q, s, a, r, s_next, alpha, gamma, terminal=False):
        sample = r + gamma * max(Q.get(s_next, {"-": 0.0}).values())
        Q[s][a] = Q[s][a] + alpha * (sample - Q[s][a])
        return Q

    result = tasks.q_update.check(bootstraps_terminal)
    out = capsys.readouterr().out
    assert result.passed == 5 and "q_update: 5 of 6 cases passed." in out
    assert "Hint: sample = r if terminal" in out

    def sarsa_like_mean(Q, s, a, r, s_next, alpha, gamma, terminal=False):
        vals = list(Q.get(s_next, {"-": 0.0}).values())
        sample = r if terminal else r + gamma * sum(vals) / len(vals)
        Q[s][a] = Q[s][a] + alpha * (sample - Q[s][a])
        return Q

    result = tasks.q_update.check(sarsa_like_mean)
    out = capsys.readouterr().out
    assert not result.ok and "FAILED" in out and "Hint:" in out

    def terminal_key_error(Q, s, a, r, s_next, alpha, gamma, terminal=False):
        Q[s][a] += alpha * (r + gamma * max(Q[s_next].values()) - Q[s][a])
        return Q

    result = tasks.q_update.check(terminal_key_error)
    out = capsys.readouterr().out
    assert "raised KeyError: 'x'" in out and result.passed == 4


def test_epsilon_greedy_probs_wrong_answer_fails(capsys):
    def forgot_random_share(q_values, epsilon):  # greedy gets 1 - eps only
        best = max(q_values)
        return [(1 - epsilon) if q == best else epsilon / len(q_values) for q in q_values]

    result = tasks.epsilon_greedy_probs.check(forgot_random_share)
    out = capsys.readouterr().out
    assert not result.ok and "Hint: every action gets epsilon / len(q_values)" in out


@pytest.mark.parametrize(
    "exercise", [e for e in tasks.EXERCISES.values() if isinstance(e, Exercise)]
)
def test_stub_is_not_attempted(exercise, capsys):
    def stub(*args, **kwargs):
        raise NotImplementedError  # your code here

    result = exercise.check(stub)
    assert capsys.readouterr().out == (
        f"{exercise.name}: not attempted yet (it still raises NotImplementedError).\n"
    )
    assert not result.attempted
