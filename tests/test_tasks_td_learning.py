"""Exercises of notebook 04 (rlnotes.tasks.td_learning): the references pass, wrong answers
fail with the hint, untouched stubs print "not attempted yet"."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.tasks import td_learning as tasks


def good_td_update(V, s, r, s_next, alpha, gamma):
    target = r + gamma * V.get(s_next, 0.0)
    V[s] = V[s] + alpha * (target - V[s])
    return V


def good_td0_random_walk(env, episodes, alpha, gamma, seed):
    """A student's loop over env.reset / env.step, written independently of the reference."""
    V = np.full(env.observation_space.n, 0.5)
    V[-1] = 0.0
    for e in range(episodes):
        s, _ = env.reset(seed=seed) if e == 0 else env.reset()
        while True:
            s_next, r, terminated, truncated, _ = env.step(0)
            target = r if terminated else r + gamma * V[s_next]
            V[s] = (1 - alpha) * V[s] + alpha * target
            s = s_next
            if terminated or truncated:
                break
    return V


def test_registry():
    assert tasks.EXERCISES == {
        "td_update": tasks.td_update,
        "td0_random_walk": tasks.td0_random_walk,
        "ema_start_weight": tasks.ema_start_weight,
        "first_episode_changes": tasks.first_episode_changes,
        "incomplete_episodes": tasks.incomplete_episodes,
    }


def test_td_update_expected_values_by_hand():
    """Deck 000 "Example: TD Value learning" (gamma = 1, alpha = 1/2, V(D) = 8):
    V(B) <- 0 + 1/2 (-2 + 0 - 0) = -1, then V(C) <- 0 + 1/2 (-2 + 8 - 0) = 3; the exit
    (D, exit, x, +10): V(D) <- 8 + 1/2 (10 - 8) = 9; the 4x3 case
    0.5 + 0.1 (-0.04 + 0.9 * 0.7 - 0.5) = 0.509; the self-loop 2 + 1/4 (1 + 1/2 * 2 - 2) = 2."""
    expected = [c[2] for c in tasks.td_update.cases]
    assert expected[0] == {"B": -1.0, "C": 0.0, "D": 8.0}
    assert expected[1] == {"B": -1.0, "C": 3.0, "D": 8.0}
    assert expected[2] == {"B": -1.0, "C": 3.0, "D": 9.0}
    assert expected[3] == pytest.approx({(1, 1): 0.509, (1, 2): 0.7})
    assert expected[4] == {"A": 2.0}


def test_td0_random_walk_by_hand():
    """Sutton & Barto's random walk, V = 0.5, alpha = 0.1, gamma = 1. One episode: inside the
    walk every TD error is 0 + 0.5 - 0.5 = 0; the last step into x has target 1 (right) or 0
    (left): one value becomes 0.55 or 0.45, the others stay 0.5, V(x) = 0. Seed 0's first
    episode leaves on the right (the notebook prints V(E) = 0.55 after it). After 10 episodes
    the values are those of notebook 04's TD(0) run with rollouts(rng=0):
    0.409, 0.496, 0.537, 0.594, 0.750."""
    one = tasks.td0_random_walk.cases[0][2]
    np.testing.assert_allclose(one, [0.5, 0.5, 0.5, 0.5, 0.55, 0.0])
    ten = tasks.td0_random_walk.cases[1][2]
    np.testing.assert_allclose(ten[:5], [0.409, 0.496, 0.537, 0.594, 0.750], atol=5e-4)


def test_td0_random_walk_replays_the_student_episodes():
    """record_episodes sees what a student's loop sees: same seed, same walks; each episode
    ends in x, starts in C."""
    a = tasks.record_episodes(tasks.RandomWalk(), 5, seed=3)
    b = tasks.record_episodes(tasks.RandomWalk(), 5, seed=3)
    assert [[str(t) for t in ep] for ep in a] == [[str(t) for t in ep] for ep in b]
    assert all(ep[0].s == "C" and ep[-1].s_next == "x" and ep[-1].done for ep in a)


def test_td0_random_walk_wrong_loops_fail(capsys):
    def monte_carlo(env, episodes, alpha, gamma, seed):  # waits for the return: not TD
        V = np.full(env.observation_space.n, 0.5)
        V[-1] = 0.0
        for e in range(episodes):
            s, _ = env.reset(seed=seed) if e == 0 else env.reset()
            visited, rewards, done = [], [], False
            while not done:
                s_next, r, terminated, truncated, _ = env.step(0)
                visited.append(s)
                rewards.append(r)
                s, done = s_next, terminated or truncated
            G = 0.0
            for s, r in zip(visited[::-1], rewards[::-1]):
                G = r + gamma * G
                V[s] += alpha * (G - V[s])
        return V

    result = tasks.td0_random_walk.check(monte_carlo)
    out = capsys.readouterr().out
    assert not result.ok and "FAILED" in out and "Hint: V = np.full" in out

    def end_state_at_half(env, episodes, alpha, gamma, seed):  # V(x) = 0.5 bootstrapped
        V = np.full(env.observation_space.n, 0.5)
        for e in range(episodes):
            s, _ = env.reset(seed=seed) if e == 0 else env.reset()
            done = False
            while not done:
                s_next, r, terminated, truncated, _ = env.step(0)
                V[s] += alpha * (r + gamma * V[s_next] - V[s])
                s, done = s_next, terminated or truncated
        return V

    assert tasks.td0_random_walk.check(end_state_at_half).passed == 0
    capsys.readouterr()


def test_predictions_and_choice(capsys):
    """alpha = 0.1: the start value keeps 0.9^n, 0.9^6 = 0.531 >= 1/2 > 0.9^7 = 0.478, so 7;
    the first TD(0) episode of the walk changes one value (see test_td0_random_walk_by_hand);
    TD(0) is the one method that needs no episode end."""
    assert tasks.ema_start_weight.compute() == 7
    assert tasks.first_episode_changes.compute() == 1
    assert tasks.ema_start_weight.check(7).ok and not tasks.ema_start_weight.check(10).ok
    assert not tasks.first_episode_changes.check(None).attempted
    choice = tasks.incomplete_episodes
    assert choice.correct == "c" and choice.check("c").ok
    assert not any(choice.check(k).ok for k in "abd")
    out = capsys.readouterr().out
    assert "first_episode_changes: not attempted yet" in out


@pytest.mark.parametrize(
    ("exercise", "fn"),
    [
        (tasks.td_update, good_td_update),
        (tasks.td_update, tasks.td_update.reference),
        (tasks.td0_random_walk, good_td0_random_walk),
        (tasks.td0_random_walk, tasks.td0_random_walk.reference),
    ],
)
def test_correct_answers_pass(exercise, fn, capsys):
    result = exercise.check(fn)
    out = capsys.readouterr().out
    assert result.ok, out
    assert out.startswith(f"{exercise.name}: all {len(exercise.cases)} cases passed.")


def test_td_update_wrong_answers_fail_with_hint(capsys):
    def forgot_gamma(V, s, r, s_next, alpha, gamma):
        V[s] = V[s] + alpha * (r + V.get(s_next, 0.0) - V[s])
        return V

    result = tasks.td_update.check(forgot_gamma)
    out = capsys.readouterr().out
    assert not result.ok and result.passed == 3  # the gamma = 1 cases still pass
    assert "td_update: 3 of 5 cases passed." in out and "FAILED" in out
    assert "Hint: target = r + gamma * V(s')" in out

    def no_terminal(V, s, r, s_next, alpha, gamma):  # V['x'] -> KeyError
        V[s] = V[s] + alpha * (r + gamma * V[s_next] - V[s])
        return V

    result = tasks.td_update.check(no_terminal)
    out = capsys.readouterr().out
    assert result.passed == 4 and "raised KeyError: 'x'" in out and "Hint:" in out


@pytest.mark.parametrize("exercise", [tasks.td_update, tasks.td0_random_walk])
def test_stub_is_not_attempted(exercise, capsys):
    def stub(*args, **kwargs):
        raise NotImplementedError  # your code here

    result = exercise.check(stub)
    assert capsys.readouterr().out == (
        f"{exercise.name}: not attempted yet (it still raises NotImplementedError).\n"
    )
    assert not result.attempted
