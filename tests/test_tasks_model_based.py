"""Exercises of notebook 02 (rlnotes.tasks.model_based): the reference passes, a wrong answer
fails with the hint, an untouched stub prints 'not attempted yet'."""

from __future__ import annotations

import pytest

from rlnotes.tasks import model_based as tasks


def stub(*args, **kwargs):
    raise NotImplementedError  # your code here


def test_registry():
    assert set(tasks.EXERCISES) == {"t_hat", "r_hat", "expected_age_two_ways"}


def test_deck_cases_are_the_slides_numbers():
    """Deck 000 slides 12-13: p_hat(D | C, east) = 0.75 (3 of 4), p_hat(A | C, east) = 0.25;
    r_hat(C, east, D) = -1; slide 14's kind of sample 20, 21, 21, 30: E[A] = 23 both ways."""
    assert tasks.t_hat.cases[0][2] == {"D": 0.75, "A": 0.25}
    assert tasks.t_hat.cases[2][2] == pytest.approx({"A": 0.7, "B": 0.2, "D": 0.1})
    assert tasks.r_hat.cases[0][2] == -1.0
    assert tasks.r_hat.cases[2][2] == -3.0  # (-1 - 3 - 5) / 3
    assert tasks.expected_age_two_ways.cases[0][2] == ({20: 0.25, 21: 0.5, 30: 0.25}, 23.0, 23.0)


def t_hat(counts, s, a):
    n_sa = sum(n for (s0, a0, _), n in counts.items() if (s0, a0) == (s, a))
    return {s1: n / n_sa for (s0, a0, s1), n in counts.items() if (s0, a0) == (s, a)}


def r_hat(transitions, s, a, s_next):
    rs = [r for (s0, a0, s1, r) in transitions if (s0, a0, s1) == (s, a, s_next)]
    return sum(rs) / len(rs)


def expected_age_two_ways(samples):
    N = len(samples)
    P_hat = {a: samples.count(a) / N for a in sorted(set(samples))}
    return P_hat, sum(p * a for a, p in P_hat.items()), sum(samples) / N


@pytest.mark.parametrize(
    "name, solution",
    [("t_hat", t_hat), ("r_hat", r_hat), ("expected_age_two_ways", expected_age_two_ways)],
)
def test_solution_passes_stub_not_attempted(name, solution, capsys):
    ex = tasks.EXERCISES[name]
    assert ex.check(solution).ok
    out = capsys.readouterr().out
    assert out.startswith(f"{name}: all {len(ex.cases)} cases passed.")
    res = ex.check(stub)
    assert not res.attempted
    assert capsys.readouterr().out == (
        f"{name}: not attempted yet (it still raises NotImplementedError).\n"
    )


def test_wrong_answers_fail_with_the_hint(capsys):
    # counts instead of probabilities
    def counts_only(counts, s, a):
        return {s1: n for (s0, a0, s1), n in counts.items() if (s0, a0) == (s, a)}

    assert not tasks.t_hat.check(counts_only).ok
    out = capsys.readouterr().out
    assert "FAILED" in out and "Hint: T̂(s, a, s') = N(s, a, s') / N(s, a)" in out

    # the last reward seen instead of the mean
    def last_reward(transitions, s, a, s_next):
        return [r for (s0, a0, s1, r) in transitions if (s0, a0, s1) == (s, a, s_next)][-1]

    res = tasks.r_hat.check(last_reward)
    assert res.passed == 3 and res.total == 4  # only the noisy (C, east, D) case differs
    assert "Hint: collect the rewards" in capsys.readouterr().out

    # a model-free answer without the model P_hat
    res = tasks.expected_age_two_ways.check(lambda x: ({}, sum(x) / len(x), sum(x) / len(x)))
    assert res.passed == 0
    out = capsys.readouterr().out
    assert "missing keys" in out and "Hint: return (P_hat, model_based, model_free)" in out


def test_learned_v_b_prediction(capsys):
    """Deck 000 slide 11's learned model, gamma 1: V(C) = 0.75 * 9 + 0.25 * (-11) = 4,
    V(B) = -1 + 4 = 3 (by hand); direct evaluation's 8 is outside the tolerance."""
    assert tasks.learned_v_b.compute() == pytest.approx(3.0)
    assert tasks.learned_v_b.check(3).ok and not tasks.learned_v_b.check(8).ok
    assert "V(B) = -1 + V(C) = 3" in capsys.readouterr().out
