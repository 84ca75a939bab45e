"""Deck 001's doors game (exploration vs exploitation): a few doors with unknown reward
distributions, opened by hand in notebook 01 or by an epsilon-greedy player that learns
``Q(A) <- Q(A) + step [R - Q(A)]`` (``step = 1/N(A)`` or a constant alpha, S&B eqs. 2.3-2.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ._validate import RngLike, as_rng, check_int, check_interval, check_real
from .bandits import EpsilonGreedy
from .exploration import epsilon_greedy

__all__ = ["DEFAULT_DOOR_MEANS", "DEFAULT_DOOR_STDS", "Doors", "DoorsPlay", "play_epsilon_greedy"]


DEFAULT_DOOR_MEANS = (5.0, 6.0, 2.0)
DEFAULT_DOOR_STDS = (1.0, 4.0, 0.5)


class Doors:
    """Deck 001's doors game: door ``d`` (0-based) pays ``R ~ N(means[d], stds[d])``.

    The default three doors: a steady one (5 +- 1), a risky one that is best on average
    (6 +- 4) and a poor one (2 +- 0.5); ``means`` and ``stds`` (read-only arrays) and
    ``n_doors`` describe them. ``open(door)`` plays once and records it; ``regret`` is the
    expected regret so far, ``sum over plays of (max_d means[d] - means[door])``.
    """

    def __init__(
        self,
        means: ArrayLike | None = None,
        stds: ArrayLike | float | None = None,
        rng: RngLike = None,
    ) -> None:
        if means is None:
            means = DEFAULT_DOOR_MEANS
            stds = DEFAULT_DOOR_STDS if stds is None else stds
        mu = np.array([check_real(f"means[{i}]", v) for i, v in enumerate(np.ravel(means))])
        if mu.size == 0:
            raise ValueError("means must hold at least one door, got none")
        sd = np.asarray(1.0 if stds is None else stds, dtype=float)
        if sd.ndim > 1 or sd.size not in (1, mu.size):
            raise ValueError(f"stds must be one number or one per door ({mu.size}), got {sd.shape}")
        sd = np.broadcast_to(sd, mu.shape)
        for i, v in enumerate(sd):
            check_interval(f"stds[{i}]", float(v), 0.0, math.inf)
        self._means, self._stds = mu, sd.copy()
        self._means.flags.writeable = self._stds.flags.writeable = False
        self._rng = as_rng(rng)
        self._choices: list[int] = []
        self._rewards: list[float] = []

    def __repr__(self) -> str:  # no spoilers: the means stay hidden
        return f"Doors(n_doors={self.n_doors}, opened={len(self._choices)})"

    @property
    def means(self) -> np.ndarray:
        """The doors' mean rewards (read-only)."""
        return self._means

    @property
    def stds(self) -> np.ndarray:
        """The doors' reward standard deviations (read-only)."""
        return self._stds

    @property
    def n_doors(self) -> int:
        return int(self._means.size)

    @property
    def best_door(self) -> int:
        """The door with the largest mean (the first of equals)."""
        return int(np.argmax(self.means))

    def open(self, door: int) -> float:
        """Open ``door`` (0-based), record and return its reward."""
        door = check_int("door", door, 0, self.n_doors - 1)
        reward = float(self._rng.normal(self.means[door], self.stds[door]))
        self._choices.append(door)
        self._rewards.append(reward)
        return reward

    def reset(self) -> None:
        """Forget the history (the doors stay the same)."""
        self._choices.clear()
        self._rewards.clear()

    @property
    def history(self) -> list[tuple[int, float]]:
        """``[(door, reward), ...]`` in the order played."""
        return list(zip(self._choices, self._rewards, strict=True))

    @property
    def choices(self) -> np.ndarray:
        return np.array(self._choices, dtype=int)

    @property
    def rewards(self) -> np.ndarray:
        return np.array(self._rewards, dtype=float)

    @property
    def counts(self) -> np.ndarray:
        """Times each door was opened."""
        return np.bincount(self.choices, minlength=self.n_doors)

    @property
    def estimates(self) -> np.ndarray:
        """Sample-average reward per door; NaN for a door never opened."""
        sums = np.bincount(self.choices, weights=self.rewards, minlength=self.n_doors)
        n = self.counts
        return np.divide(sums, n, out=np.full(self.n_doors, np.nan), where=n > 0)

    @property
    def total_reward(self) -> float:
        return float(sum(self._rewards))

    @property
    def regret(self) -> float:
        """Expected regret so far: ``sum over plays of (max_d means[d] - means[door])``."""
        return float(np.sum(self.means.max() - self.means[self.choices]))


@dataclass(frozen=True, eq=False)
class DoorsPlay:
    """Result of :func:`play_epsilon_greedy`: per step the door chosen, the reward, the
    estimates ``Q`` after the update (``(steps, n_doors)``) and the cumulative expected regret;
    ``counts`` at the end."""

    choices: np.ndarray = field(repr=False)
    rewards: np.ndarray = field(repr=False)
    estimates: np.ndarray = field(repr=False)
    regret: np.ndarray = field(repr=False)
    counts: np.ndarray
    epsilon: float


def play_epsilon_greedy(
    doors: Doors,
    steps: int,
    epsilon: float,
    rng: RngLike = None,
    *,
    Q0: float = 0.0,
    alpha: float | None = None,
) -> DoorsPlay:
    """Play ``doors`` for ``steps`` steps epsilon-greedily, learning ``Q`` from ``Q0`` with
    ``Q(A) <- Q(A) + step [R - Q(A)]`` (``step = 1/N(A)``, or ``alpha``). ``rng`` drives the
    player's choices (the doors draw rewards with their own generator); the plays are also
    recorded in ``doors.history``."""
    method = EpsilonGreedy(epsilon, alpha, Q0)
    steps = check_int("steps", steps)
    g = as_rng(rng)
    Q, N = [method.Q0] * doors.n_doors, [0] * doors.n_doors
    choices, rewards, estimates = [], [], []
    for _ in range(steps):
        a = epsilon_greedy(np.array(Q), method.epsilon, g)
        R = doors.open(a)
        N[a] += 1
        Q[a] += (1.0 / N[a] if method.alpha is None else method.alpha) * (R - Q[a])
        choices.append(a)
        rewards.append(R)
        estimates.append(list(Q))
    ch = np.array(choices, dtype=int)
    regret = np.cumsum(doors.means.max() - doors.means[ch])
    est = np.array(estimates)
    return DoorsPlay(ch, np.array(rewards), est, regret, np.array(N), method.epsilon)
