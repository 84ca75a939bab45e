"""The small helpers of :mod:`rlnotes.bandits` added for notebook 01: ``incremental_estimates``
(S&B eqs. 2.3-2.5), ``ucb_scores`` (S&B eq. 2.10) and ``final_averages``.

Numbers derived by hand: the sample averages of 1, 2, 3, 6 are 1, 1.5, 2, 3; with alpha = 0.5
from Q1 = 0: 0.5, 1.25, 2.125, 4.0625 (each Q = (Q + R) / 2); the UCB bonus at t = 8, c = 2,
N = 2 is 2 sqrt(ln 8 / 2) = 2.039334.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlnotes import bandits as bd
from rlnotes.bandits import EpsilonGreedy, final_averages, incremental_estimates, ucb_scores


def test_incremental_sample_average_by_hand():
    np.testing.assert_allclose(incremental_estimates([1.0, 2.0, 3.0, 6.0]), [1, 1.5, 2, 3])
    # Q0 is forgotten after the first update with step 1/1
    np.testing.assert_allclose(incremental_estimates([4.0, 0.0], Q0=100.0), [4.0, 2.0])


def test_incremental_constant_alpha_by_hand():
    got = incremental_estimates([1.0, 2.0, 3.0, 6.0], alpha=0.5)
    np.testing.assert_allclose(got, [0.5, 1.25, 2.125, 4.0625])
    # exponential recency-weighted average: Q_{n+1} = (1-a)^n Q1 + sum a (1-a)^(n-i) R_i
    R, a, Q1 = np.array([0.3, -1.2, 2.0, 0.7, 1.1]), 0.2, 5.0
    n = R.size
    closed = (1 - a) ** n * Q1 + np.sum(a * (1 - a) ** (n - 1 - np.arange(n)) * R)
    assert incremental_estimates(R, alpha=a, Q0=Q1)[-1] == pytest.approx(closed, abs=1e-12)


def test_incremental_equals_running_mean():
    R = np.random.default_rng(3).normal(size=200)
    np.testing.assert_allclose(
        incremental_estimates(R), np.cumsum(R) / np.arange(1, 201), rtol=1e-12, atol=1e-12
    )


def test_incremental_validation():
    with pytest.raises(ValueError, match="rewards"):
        incremental_estimates([[1.0, 2.0]])
    with pytest.raises(ValueError, match="alpha"):
        incremental_estimates([1.0], alpha=0.0)
    assert incremental_estimates([]).shape == (0,)


def test_ucb_scores_by_hand():
    got = ucb_scores([1.0, 0.5, 0.0], [5, 2, 0], t=8, c=2.0)
    assert got[0] == pytest.approx(1.0 + 2 * math.sqrt(math.log(8) / 5))
    assert got[1] == pytest.approx(0.5 + 2.039334, abs=1e-6)
    assert got[2] == math.inf
    # t = 1: ln 1 = 0, no bonus
    np.testing.assert_allclose(ucb_scores([0.3, 0.1], [1, 1], 1), [0.3, 0.1])


def test_ucb_scores_argmax_is_the_testbed_choice():
    """The arm the testbed's UCB picks (no ties) is the argmax of ucb_scores."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        Q, N = rng.normal(size=10), rng.integers(1, 30, size=10)
        t = int(N.sum())
        assert bd.ucb_choice(Q.tolist(), N.tolist(), t, 2.0, 0.5) == int(
            np.argmax(ucb_scores(Q, N, t))
        )


def test_ucb_scores_validation():
    with pytest.raises(ValueError, match="equal length"):
        ucb_scores([1.0, 2.0], [1], 3)
    with pytest.raises(ValueError, match="counts"):
        ucb_scores([1.0], [-1], 3)
    with pytest.raises(ValueError, match="t must"):
        ucb_scores([1.0], [1], 0)


def test_final_averages_match_the_curves():
    res = bd.run_testbed([EpsilonGreedy(0.0), EpsilonGreedy(0.1)], runs=50, steps=120, rng=1)
    got = final_averages(res, last=20)
    assert list(got) == ["ε = 0 (greedy)", "ε = 0.1"]
    r, o = got["ε = 0.1"]
    assert r == pytest.approx(res.mean_reward[1, 100:].mean())
    assert o == pytest.approx(res.optimal_action[1, 100:].mean())
    with pytest.raises(ValueError, match="last"):
        final_averages(res, last=121)
