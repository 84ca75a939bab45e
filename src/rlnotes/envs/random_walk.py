"""Sutton & Barto's random walk (Example 6.2): a chain for value prediction."""

from __future__ import annotations

import string

import numpy as np

from .._validate import check_int
from ..mdp import TabularMDP
from .tabular import TabularEnv

END = "x"


def random_walk(n: int = 5, max_steps: int | None = None) -> TabularEnv:
    """The random-walk chain of Sutton & Barto, Example 6.2.

    States ``A .. E`` (for ``n = 5``) and the end state ``x`` beyond either end; every episode
    starts in the middle (``C``). One action, ``"walk"``: left or right with probability 1/2.
    Leaving on the right pays +1, everything else 0; with gamma = 1 the true values are
    ``v(k) = k / (n + 1)``: 1/6, 2/6, ..., 5/6. ``env.true_values`` holds them.
    """
    n = check_int("n", n, 1, 25)
    if n % 2 == 0:
        raise ValueError(f"n must be odd so that the walk starts in the middle, got {n}")
    states = list(string.ascii_uppercase[:n]) + [END]
    S = n + 1
    P, R = np.zeros((S, 1, S)), np.zeros((S, 1, S))
    for i in range(n):
        left = i - 1 if i > 0 else n
        right = i + 1 if i < n - 1 else n
        P[i, 0, left] += 0.5
        P[i, 0, right] += 0.5
    R[n - 1, 0, n] = 1.0
    P[n, 0, n] = 1.0
    terminal = np.arange(S) == n  # the end state x
    start = (np.arange(S) == n // 2).astype(float)  # the middle
    mdp = TabularMDP(states, ["walk"], P, R, terminal, start, name="random_walk")
    env = TabularEnv(
        mdp, max_steps=max_steps, positions={s: (i + 1, 1) for i, s in enumerate(states[:-1])}
    )
    env.true_values = {s: (i + 1) / (n + 1) for i, s in enumerate(states[:-1])}
    return env
