"""Exercises of notebook 01 (rlnotes.tasks.bandits): each reference passes, a typical wrong
answer fails and shows the hint, an untouched stub prints "not attempted yet".

Hand-derived expectations: the running averages of 1, 2, 3, 6 are 1, 1.5, 2, 3; epsilon-greedy
with eps = 0.1, k = 10 takes the greedy arm with probability 0.9 + 0.01 = 0.91 (S&B p. 29: "never
selected that action more than 91% of the time"); the UCB score of Q = 1, N = 5 at t = 8, c = 2 is
1 + 2 sqrt(ln 8 / 5) = 2.289788.
"""

from __future__ import annotations

import math

import pytest

from rlnotes.tasks import bandits as tb


def stub(*args, **kwargs):
    raise NotImplementedError  # your code here


def running_mean(rewards):
    Q, out = 0.0, []
    for n, r in enumerate(rewards, start=1):
        Q += (r - Q) / n
        out.append(Q)
    return out


def ucb(Q, N, t, c=2.0):
    return [q + c * math.sqrt(math.log(t) / n) if n else math.inf for q, n in zip(Q, N)]


CORRECT = {
    "incremental_average": running_mean,
    "ucb_score": ucb,
}
WRONG = {
    # the final mean for every step (not incremental)
    "incremental_average": lambda rewards: [sum(rewards) / len(rewards)] * len(rewards),
    # an untried arm gets a finite score instead of inf
    "ucb_score": lambda Q, N, t, c=2.0: [
        q + c * math.sqrt(math.log(t) / max(n, 1)) for q, n in zip(Q, N)
    ],  # fmt: skip
}


def test_registry():
    assert set(tb.EXERCISES) == set(CORRECT)
    for name, ex in tb.EXERCISES.items():
        assert ex.name == name and ex.hint


def test_expected_values_by_hand():
    (expected,) = [c[2] for c in tb.incremental_average.cases if c[0] == ([1.0, 2.0, 3.0, 6.0],)]
    assert expected == pytest.approx([1.0, 1.5, 2.0, 3.0])
    assert tb.ucb_score.cases[0][2][0] == pytest.approx(2.289788, abs=1e-6)
    assert tb.ucb_score.cases[2][2][1] == math.inf


@pytest.mark.parametrize("name", sorted(CORRECT))
def test_correct_passes(name, capsys):
    res = tb.EXERCISES[name].check(CORRECT[name])
    out = capsys.readouterr().out
    assert res.ok, out
    assert out.startswith(f"{name}: all ")
    assert "Hint" not in out


@pytest.mark.parametrize("name", sorted(WRONG))
def test_wrong_fails_with_hint(name, capsys):
    res = tb.EXERCISES[name].check(WRONG[name])
    out = capsys.readouterr().out
    assert not res.ok and res.attempted
    assert "FAILED" in out
    assert f"Hint: {tb.EXERCISES[name].hint}" in out


@pytest.mark.parametrize("name", sorted(CORRECT))
def test_stub_not_attempted(name, capsys):
    res = tb.EXERCISES[name].check(stub)
    out = capsys.readouterr().out
    assert not res.attempted
    assert out == f"{name}: not attempted yet (it still raises NotImplementedError).\n"


def test_greedy_share_prediction(capsys):
    """S&B p. 28: eps = 0.1, k = 10 takes the greedy arm with 0.9 + 0.1 / 10 = 0.91; the run of
    100 000 seeded picks agrees to 0.002. Forgetting eps / k (0.9) is outside the tolerance."""
    assert tb.greedy_share.compute() == pytest.approx(0.91, abs=0.002)
    assert tb.greedy_share.compute(1.0, 4) == pytest.approx(0.25, abs=0.005)
    assert tb.greedy_share.check(0.91).ok
    assert not tb.greedy_share.check(0.9).ok
    out = capsys.readouterr().out
    assert "you predicted 0.91, the run gives 0.9" in out and "1 - eps + eps / k = 0.91" in out
    res = tb.greedy_share.check(None)
    assert not res.attempted
    assert (
        capsys.readouterr().out
        == "greedy_share: not attempted yet (write your prediction first).\n"
    )


def test_drifting_arms_choice(capsys):
    """S&B 2.5: a constant step size tracks a nonstationary q*; every other option has its own
    feedback."""
    assert tb.drifting_arms.correct == "b"
    assert tb.drifting_arms.check("B").ok
    for wrong in "acd":
        assert not tb.drifting_arms.check(wrong).ok
    out = capsys.readouterr().out
    assert out.count("not quite") == 3 and "S&B 2.5" in out
    assert not tb.drifting_arms.check(None).attempted
