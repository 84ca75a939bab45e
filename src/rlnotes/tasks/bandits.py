"""Exercises of notebook 01, bandits (deck 000 "(Multi-armed) Bandits", deck 001 "Exploration
vs Exploitation"; Sutton & Barto sections 2.4, 2.2-2.3 and 2.7).

:data:`incremental_average` and :data:`ucb_score`; :data:`greedy_share` (predict, then run: in
what fraction of 100 000 epsilon-greedy picks, ``eps = 0.1``, ``k = 10``, is the greedy arm
taken?); the choice :data:`drifting_arms` (which method for arms whose ``q*`` drifts, S&B 2.5).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rlnotes.bandits import incremental_estimates, ucb_scores
from rlnotes.exercises import Choice, Exercise, checkers, exercise, prediction
from rlnotes.exploration import epsilon_greedy

__all__ = ["EXERCISES", "drifting_arms", "greedy_share", "incremental_average", "ucb_score"]


def _rewards(n: int, seed: int) -> list[float]:
    """``n`` rewards of one testbed arm, ``N(0.5, 1)``, rounded to 2 decimals (readable)."""
    return np.round(np.random.default_rng(seed).normal(0.5, 1.0, n), 2).tolist()


@exercise(
    [
        (([4.0],), {}),
        (([1.0, 2.0, 3.0, 6.0],), {}),
        (([2.0, -1.0, 0.5],), {}),
        ((_rewards(12, 1),), {}),
    ],
    hint=(
        "start from Q = 0 and for n = 1, 2, ...: Q = Q + (1/n) * (R_n - Q); return the list of "
        "Q after each reward (the last one equals the mean of all rewards)"
    ),
)
def incremental_average(rewards: Sequence[float]) -> list[float]:
    """``Q_{n+1} = Q_n + (1/n) [R_n - Q_n]`` after each reward: the sample average without
    storing the rewards (:func:`rlnotes.bandits.incremental_estimates`)."""
    return incremental_estimates(rewards).tolist()


@prediction(
    tol=0.005,
    explain=(
        "With probability 1 - eps = 0.9 it exploits and takes the greedy arm; with eps = 0.1 it "
        "explores and picks one of the k = 10 arms at random, the greedy one among them "
        "(0.1 / 10 = 0.01). Together 1 - eps + eps / k = 0.91: S&B's \"never selected that "
        'action more than 91% of the time".'
    ),
)
def greedy_share(epsilon: float = 0.1, k: int = 10, picks: int = 100_000) -> float:
    """The fraction of ``picks`` epsilon-greedy choices (seed 0) that take the greedy arm:
    arm 1 of ``k`` is the unique best estimate, the others tie below it."""
    Q = np.zeros((picks, k))
    Q[:, 0] = 1.0
    return float(np.mean(epsilon_greedy(Q, epsilon, rng=0) == 0))


drifting_arms = Choice(
    "drifting_arms",
    """
    a) epsilon-greedy with sample averages (step 1/n)
        After n pulls a new reward moves the estimate by only 1/n: after 1000 pulls the estimate
        hardly follows a drift. It explores, but it does not forget.
    b) epsilon-greedy with a constant step alpha
        A constant alpha weighs reward i by alpha (1 - alpha)^(n - i): old rewards fade, the
        estimate follows q* as it moves (S&B 2.5), and epsilon keeps checking the others.
    c) greedy with optimistic initial values Q_1 = 5
        Optimism explores only at the start: once every estimate has dropped, greedy never revisits
        an arm that has since become the best (S&B 2.6: 'not well suited to nonstationary
        problems').
    d) greedy with sample averages
        Greedy sticks to one arm for ever: it never learns that another arm got better.
    """,
    correct="b",
)


@exercise(
    [
        (([1.0, 0.5, 0.0], [5, 2, 1], 8), {"c": 2.0}),
        (([0.2, 0.8], [10, 10], 20), {"c": 1.0}),
        (([1.0, 0.5, 0.0], [4, 0, 3], 7), {"c": 2.0}),
        (([0.3, -0.1, 0.6, 0.0], [3, 1, 6, 2], 12), {"c": 0.5}),
    ],
    hint=(
        "score = Q[a] + c * sqrt(ln(t) / N[a]) for every arm (math.log is ln), and "
        "float('inf') for an arm with N[a] == 0; return one score per arm"
    ),
)
def ucb_score(Q: Sequence[float], N: Sequence[int], t: int, c: float = 2.0) -> list[float]:
    """``Q_t(a) + c sqrt(ln t / N_t(a))``, ``inf`` for an untried arm
    (:func:`rlnotes.bandits.ucb_scores`)."""
    return ucb_scores(Q, N, t, c).tolist()


EXERCISES = checkers(globals(), Exercise)
