"""The action rules of the slides: epsilon-greedy, the exploration function, and schedules.

Deck 000 "How to explore?": random (epsilon-greedy) actions, lowering epsilon as learning
progresses, and favouring unexplored pairs with an exploration function ``f(u, n) = u + k / n``.
Learning-rate schedules for the convergence conditions of deck 001 ("learning rate must be
annealed"): decaying, and ``alpha = 1 / N(s, a)`` (a constant is a plain number).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validate import RngLike, as_rng, check_epsilon, check_int, check_interval, check_real
from .qtable import greedy_actions

__all__ = [
    "Decaying",
    "VisitCountAlpha",
    "choose_epsilon_greedy",
    "decaying",
    "epsilon_greedy",
    "exploration_function",
    "visit_count_alpha",
]


def epsilon_greedy(Q_s: Any, epsilon: float, rng: RngLike = None) -> int | np.ndarray:
    """Epsilon-greedy (deck 000 "How to explore?"): with probability ``epsilon`` a random
    available action, else a greedy one, ``argmax_a Q(s, a)`` with ties broken at random.

    ``Q_s`` is the row ``Q(s, .)`` (``-inf`` marks an unavailable action). The greedy action
    (when unique) is chosen with probability ``1 - eps + eps / |A(s)|``. Every choice draws two
    uniforms ``coin, pick`` from ``rng`` (the fast twin draws the same two). Rows ``(n, A)``
    give ``n`` independent choices.
    """
    eps = check_epsilon(epsilon)
    q = np.asarray(Q_s, dtype=float)
    if q.ndim not in (1, 2) or q.shape[-1] == 0 or np.isnan(q).any():
        raise ValueError(f"Q_s must be a row (A,) or rows (n, A) without NaN, got shape {q.shape}")
    if not (q > -np.inf).any(axis=-1).all():
        raise ValueError("Q_s needs at least one available action (a value above -inf)")
    rng = as_rng(rng)
    if q.ndim == 2:  # row i draws the numbers the i-th call with one row would draw
        from .fast.control import pick

        return pick(q, eps, rng.random((q.shape[0], 2)))
    coin, pick = rng.random(2)
    return choose_epsilon_greedy(q, eps, coin, pick)


def choose_epsilon_greedy(q: np.ndarray, epsilon: float, coin: float, pick: float) -> int:
    """Epsilon-greedy from two given uniforms: explore iff ``coin < epsilon``, then the
    ``floor(pick * m)``-th of the ``m`` candidates (available actions, or the tied best)."""
    if coin < epsilon:
        actions = (q > -np.inf).nonzero()[0]  # explore: any available action
    else:
        actions = greedy_actions(q)  # exploit: the best, ties at random
    if not len(actions):  # a NaN in Q(s, .), or no action available
        raise ValueError(f"Q(s, .) = {q} has no greedy action (a NaN reward or value?)")
    return int(actions[int(pick * len(actions))])


def exploration_function(u: Any, n: Any, k: float) -> float | np.ndarray:
    """The exploration function ``f(u, n) = u + k / n`` (deck 000 "How to explore?").

    ``u`` is the value estimate, ``n`` the visit count, ``k >= 0`` the optimism bonus (a
    constant here). ``n = 0`` gives ``+inf``: an untried action beats every tried one, so
    ``argmax_a f(Q(s, a), N(s, a))`` tries every action of a state first (ties among untried
    actions broken at random by the learners). ``u = -inf`` (an unavailable action) stays
    ``-inf``. Vectorised: ``u`` and ``n`` broadcast; scalars give a float.
    """
    k = check_real("k", k)
    if k < 0:
        raise ValueError(f"k must be >= 0 (the bonus of f(u, n) = u + k/n), got {k}")
    uu = np.asarray(u, dtype=float)
    nn = np.asarray(n)
    if nn.dtype.kind not in "iuf" or np.any(nn < 0) or np.isnan(nn).any():
        raise ValueError("n must hold visit counts >= 0")
    bonus = np.where(nn > 0, k / np.maximum(nn, 1), np.inf)
    uu, bonus = np.broadcast_arrays(uu, bonus)
    out = np.full(uu.shape, -np.inf)
    np.add(uu, bonus, out=out, where=~np.isneginf(uu))
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------------------------------
# Schedules: callables ``x -> value``, vectorised over numpy arrays. An epsilon schedule is
# called with the episode number (0-based); an alpha schedule with the visit count ``N(s, a)``
# including the current visit (so ``N >= 1``).
# --------------------------------------------------------------------------------------------
def _out(x: Any, v: np.ndarray) -> float | np.ndarray:
    return float(v) if np.ndim(x) == 0 else v


@dataclass(frozen=True)
class Decaying:
    """Decay from ``start`` to ``end`` (and stay): see :func:`decaying`."""

    start: float
    end: float
    rate: float
    kind: str = "exponential"

    def __call__(self, x: Any) -> float | np.ndarray:
        e = np.asarray(x, dtype=float)
        if self.kind == "exponential":
            v = self.start * self.rate**e
        elif self.kind == "inverse":
            v = self.start / (1.0 + self.rate * e)
        else:
            v = self.start - self.rate * e
        return _out(x, np.maximum(self.end, v))


@dataclass(frozen=True)
class VisitCountAlpha:
    """``alpha = 1 / N(s, a)**power``: see :func:`visit_count_alpha`."""

    power: float = 1.0

    def __call__(self, n: Any) -> float | np.ndarray:
        if np.ndim(n) == 0:  # one visit count (the readable learners): plain float arithmetic
            x = max(float(n), 1.0)
            return 1.0 / x if self.power == 1.0 else x ** (-self.power)
        nn = np.maximum(np.asarray(n, dtype=float), 1.0)
        if self.power == 1.0:
            return 1.0 / nn
        # element by element: numpy's vectorised pow may round differently from the scalar one
        return np.array([x ** (-self.power) for x in nn.ravel().tolist()]).reshape(nn.shape)


def decaying(
    start: float,
    end: float = 0.0,
    steps: int | None = None,
    rate: float | None = None,
    kind: str = "exponential",
) -> Decaying:
    """A schedule that decays from ``start`` to ``end`` and stays there (deck 000: "we can think
    about lowering epsilon as the learning progresses"). ``x`` is the episode (or visit count):

    * ``"exponential"``: ``max(end, start * rate**x)``, ``rate`` in (0, 1];
    * ``"inverse"`` (1/t): ``max(end, start / (1 + rate * x))``, ``rate >= 0``;
    * ``"linear"``: ``max(end, start - rate * x)``, ``rate >= 0``.

    Give ``rate`` or ``steps`` (not both): ``steps`` picks the rate that reaches ``end`` at
    ``x = steps`` (for exponential and inverse decay this needs ``end > 0``).
    Requires ``0 <= end <= start``.
    """
    start = check_real("start", start)
    end = check_real("end", end)
    if not 0.0 <= end <= start or start <= 0:
        raise ValueError(
            f"decaying needs 0 <= end <= start and start > 0, got start={start}, end={end}"
        )
    if kind not in ("exponential", "inverse", "linear"):
        raise ValueError(f"kind must be 'exponential', 'inverse' or 'linear', got {kind!r}")
    if (steps is None) == (rate is None):
        raise ValueError("decaying needs exactly one of steps or rate")
    if steps is not None:
        steps = check_int("steps", steps, 1)
        if kind != "linear" and end == 0:
            raise ValueError(f"{kind} decay never reaches end = 0; give rate, or end > 0")
        if kind == "exponential":
            rate = (end / start) ** (1.0 / steps)
        elif kind == "inverse":
            rate = (start / end - 1.0) / steps
        else:
            rate = (start - end) / steps
    elif kind == "exponential":
        rate = check_interval("rate", rate, 0.0, 1.0, low_open=True)
    else:
        rate = check_real("rate", rate)
        if rate < 0:
            raise ValueError(f"rate must be >= 0 for {kind} decay, got {rate}")
    return Decaying(start, end, float(rate), kind)


def visit_count_alpha(power: float = 1.0) -> VisitCountAlpha:
    """The annealed learning rate ``alpha = 1 / N(s, a)**power``, ``N`` = updates of ``(s, a)``
    so far including this one (the first update has ``alpha = 1``).

    ``power = 1`` makes ``Q(s, a)`` the plain average of its samples. Any power in (0.5, 1]
    satisfies Robbins-Monro (``sum alpha = inf``, ``sum alpha^2 < inf``), deck 001's
    "learning rate alpha must be annealed over time"; powers below 1 forget the early (poor)
    bootstrapped samples faster.
    """
    power = check_interval("power", power, 0.5, 1.0, low_open=True)
    return VisitCountAlpha(power)
