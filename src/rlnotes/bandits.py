"""Multi-armed bandits: the 10-armed testbed, epsilon-greedy, optimistic starts, UCB, and the
cost deck's doors game.

Deck 000, "(Multi-armed) Bandits" (Sutton & Barto, 2nd ed., sections 2.2-2.3): ``k`` arms;
pulling arm ``a`` pays ``R ~ N(q*(a), 1)`` with unknown ``q*(a)``, drawn once per run as
``q*(a) ~ N(0, 1)``. Deck 001, "Doors" (exploration vs exploitation): a few doors with unknown
reward distributions, played by hand or by an epsilon-greedy player.

Action values are estimated incrementally (S&B eqs. 2.3-2.5)::

    N(A) <- N(A) + 1
    Q(A) <- Q(A) + step [R - Q(A)],   step = 1 / N(A) (sample average) or a constant alpha

starting from ``Q(a) = Q0`` (``Q0 > 0``: optimistic initial values, S&B 2.6); actions come
from :class:`EpsilonGreedy` or :class:`UCB` (S&B eq. 2.10). Ties in every argmax are broken
uniformly at random among the entries exactly equal to the maximum. Rewards here are rewards
(maximised), also for the doors game (:mod:`rlnotes.doors`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ._validate import (
    RngLike,
    as_rng,
    check_alpha,
    check_epsilon,
    check_int,
    check_interval,
    check_real,
)
from .exploration import choose_epsilon_greedy
from .qtable import greedy_actions

__all__ = [
    "EXPECTED_BEST_Q_STAR_10",
    "EpsilonGreedy",
    "UCB",
    "Method",
    "TestbedResult",
    "run_testbed",
    "simple_bandit",
    "ucb_choice",
    "sample_q_star",
    "sample_reward_distributions",
    "greedy_probability",
    "final_averages",
    "incremental_estimates",
    "ucb_scores",
]

#: ``E[max of 10 independent N(0, 1)]`` (the expected best ``q*`` of the 10-armed testbed), the
#: upper bound of the average-reward curves; the expected maximum of 10 standard normal order
#: statistics, 1.538753 (Harter 1961, "Expected values of normal order statistics", Biometrika
#: 48, table 1, n = 10).
EXPECTED_BEST_Q_STAR_10 = 1.538753

STEP_STREAMS = ("explore", "choice", "noise")


# ---------------------------------------------------------------------------------- methods
@dataclass(frozen=True)
class EpsilonGreedy:
    """Epsilon-greedy: ``A = argmax_a Q(a)`` (ties uniformly at random) with probability
    ``1 - epsilon``, a uniformly random arm otherwise; then ``N(A) <- N(A) + 1`` and
    ``Q(A) <- Q(A) + step [R - Q(A)]`` with ``step = 1/N(A)`` (``alpha=None``, sample averages)
    or ``alpha``, from ``Q(a) = Q0``. S&B Fig. 2.2: ``EpsilonGreedy(0)``, ``(0.01)``,
    ``(0.1)``; Fig. 2.3, optimistic greedy: ``EpsilonGreedy(0, alpha=0.1, Q0=5)``."""

    epsilon: float = 0.1
    alpha: float | None = None
    Q0: float = 0.0
    name: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "epsilon", check_epsilon(self.epsilon))
        if self.alpha is not None:
            object.__setattr__(self, "alpha", check_alpha(self.alpha))
        object.__setattr__(self, "Q0", check_real("Q0", self.Q0))

    @property
    def label(self) -> str:
        """Legend text, e.g. ``"ε = 0.1"``, ``"Q₁ = 5, ε = 0 (greedy), α = 0.1"``."""
        if self.name is not None:
            return self.name
        parts = [f"Q₁ = {self.Q0:g}"] if self.Q0 != 0 else []
        parts.append(f"ε = {self.epsilon:g}" + (" (greedy)" if self.epsilon == 0 else ""))
        if self.alpha is not None:
            parts.append(f"α = {self.alpha:g}")
        return ", ".join(parts)


@dataclass(frozen=True)
class UCB:
    """Upper-confidence-bound selection ``A_t = argmax_a [Q_t(a) + c sqrt(ln t / N_t(a))]``
    (S&B eq. 2.10; Fig. 2.4 uses ``c = 2``; ``t`` counts steps from 1), an untried arm first
    (uniformly among them); estimates ``Q(A) <- Q(A) + step [R - Q(A)]`` as for
    :class:`EpsilonGreedy`, from ``Q0 = 0``."""

    c: float = 2.0
    alpha: float | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "c", check_interval("c", self.c, 0.0, math.inf))
        if self.alpha is not None:
            object.__setattr__(self, "alpha", check_alpha(self.alpha))

    @property
    def label(self) -> str:
        """Legend text, e.g. ``"UCB c = 2"``."""
        if self.name is not None:
            return self.name
        return f"UCB c = {self.c:g}" + ("" if self.alpha is None else f", α = {self.alpha:g}")


Method = EpsilonGreedy | UCB


def greedy_probability(epsilon: float, k: int) -> float:
    """Probability that epsilon-greedy takes the (unique) greedy arm: ``1 - eps + eps / k``."""
    epsilon = check_epsilon(epsilon)
    k = check_int("k", k)
    return 1.0 - epsilon + epsilon / k


# ----------------------------------------------------------------------------------- result
@dataclass(frozen=True, eq=False)
class TestbedResult:
    """Curves of :func:`run_testbed`, one row per method (in the order given).

    ``mean_reward[m, t]``: reward at step ``t + 1`` averaged over runs; ``optimal_action[m, t]``:
    fraction of runs whose action at step ``t + 1`` had the largest ``q*``; ``regret[m, t]``:
    cumulative expected regret ``sum_{s <= t+1} (max_a q*(a) - q*(A_s))`` averaged over runs;
    ``counts[m, run, a]``: ``N(a)`` at the end of each run; ``q_star`` ``(runs, k)``: the arm
    values, shared by every method.
    """

    __test__ = False  # not a pytest test class

    methods: tuple[Method, ...]
    labels: tuple[str, ...]
    mean_reward: np.ndarray = field(repr=False)
    optimal_action: np.ndarray = field(repr=False)
    regret: np.ndarray = field(repr=False)
    counts: np.ndarray = field(repr=False)
    q_star: np.ndarray = field(repr=False)
    runs: int
    steps: int
    k: int
    reward_std: float = 1.0

    def curves(self, which: str = "mean_reward") -> dict[str, np.ndarray]:
        """``{label: curve}`` of ``which`` (``"mean_reward"``, ``"optimal_action"`` or
        ``"regret"``), e.g. for :func:`rlnotes.plots.learning_curves`; a repeated label gets
        `` (2)``, `` (3)``, ..."""
        if which not in ("mean_reward", "optimal_action", "regret"):
            raise ValueError(
                f"which must be 'mean_reward', 'optimal_action' or 'regret', got {which!r}"
            )
        out: dict[str, np.ndarray] = {}
        for label, curve in zip(self.labels, getattr(self, which), strict=True):
            name, i = label, 1
            while name in out:
                i += 1
                name = f"{label} ({i})"
            out[name] = curve
        return out

    @property
    def best_mean(self) -> float:
        """``max_a q*(a)`` averaged over runs: the best possible average reward (about
        :data:`EXPECTED_BEST_Q_STAR_10` = 1.5388 for the 10-armed testbed)."""
        return float(self.q_star.max(axis=1).mean())


# ---------------------------------------------------------------------------- shared set-up
@dataclass(frozen=True)
class Setup:
    methods: tuple[Method, ...]
    runs: int
    steps: int
    k: int
    q_star: np.ndarray  # (runs, k)
    sigma: float
    seeds: dict[str, np.random.SeedSequence]


def generator(seed: np.random.SeedSequence) -> np.random.Generator:
    return np.random.Generator(np.random.SFC64(seed))


def _check_q_star(q_star: ArrayLike, runs: int, k: int | None) -> np.ndarray:
    q = np.array(q_star, dtype=float)
    if q.ndim == 1:
        q = np.broadcast_to(q, (runs, q.size)).copy()
    if q.ndim != 2 or q.shape[0] != runs or q.shape[1] == 0:
        raise ValueError(f"q_star must have shape (k,) or (runs, k) = ({runs}, k), got {q.shape}")
    if k is not None and q.shape[1] != k:
        raise ValueError(f"k must equal q_star's number of arms {q.shape[1]}, got {k}")
    if not np.all(np.isfinite(q)):
        raise ValueError("q_star must be finite")
    return q


def _setup(methods, runs, steps, k, rng, q_star, reward_std) -> Setup:
    methods = (methods,) if isinstance(methods, EpsilonGreedy | UCB) else tuple(methods)
    if not methods:
        raise ValueError("methods must hold at least one method, got an empty sequence")
    for i, m in enumerate(methods):
        if not isinstance(m, EpsilonGreedy | UCB):
            raise TypeError(f"methods[{i}] must be EpsilonGreedy or UCB, got {type(m).__name__}")
    runs = check_int("runs", runs)
    steps = check_int("steps", steps)
    if k is not None:
        k = check_int("k", k)
    sigma = check_interval("reward_std", reward_std, 0.0, math.inf)
    root = np.random.SeedSequence(int(as_rng(rng).integers(2**63)))
    names = ("q_star", *STEP_STREAMS)
    seeds = dict(zip(names, root.spawn(len(names)), strict=True))
    if q_star is None:
        k = 10 if k is None else k
        q = generator(seeds["q_star"]).standard_normal((runs, k))
    else:
        q = _check_q_star(q_star, runs, k)
        k = q.shape[1]
    return Setup(methods, runs, steps, k, q, sigma, seeds)


def _finish(s: Setup, reward, optimal, regret_step, counts) -> TestbedResult:
    arrays = [reward, optimal, np.cumsum(regret_step, axis=1), counts, s.q_star]
    for a in arrays:
        a.flags.writeable = False
    return TestbedResult(
        s.methods, tuple(m.label for m in s.methods), *arrays, s.runs, s.steps, s.k, s.sigma
    )


def run_testbed(
    methods: Method | Sequence[Method],
    runs: int = 2000,
    steps: int = 1000,
    k: int | None = None,
    rng: RngLike = None,
    *,
    q_star: ArrayLike | None = None,
    reward_std: float = 1.0,
) -> TestbedResult:
    """The k-armed testbed of S&B section 2.3 (Figs. 2.2-2.4), vectorised over runs.

    Each run draws ``q*(a) ~ N(0, 1)`` for ``k`` arms (``k = 10`` unless given; or takes the
    fixed ``q_star`` of shape ``(k,)`` or ``(runs, k)``) and plays ``steps`` steps with rewards
    ``R = q*(A) + reward_std z``, ``z ~ N(0, 1)``.

    Random numbers, and common random numbers: ``rng`` gives one seed, split into independent
    streams for ``q*`` and for three numbers per (run, step): ``u, v ~ U[0, 1)`` and
    ``z ~ N(0, 1)``. Epsilon-greedy explores iff ``u < eps`` and then takes arm
    ``floor(k v)``; a greedy (or UCB) choice takes the ``floor(m v)``-th of the ``m`` arms tied
    at the maximum (ascending order); the reward is ``q*(A) + reward_std z``. Every method sees
    the same ``q*`` and the same ``(u, v, z)``: a method's curve does not depend on which other
    methods are listed, two equal methods give equal curves, and differences between methods
    are less noisy than with independent draws (the curves are correlated, not independent).
    The same seed gives bit-identical results. The arrays come from the fast twin
    :mod:`rlnotes.fast.bandits`; run 0 equals :func:`simple_bandit` on the same streams.
    """
    from .fast.bandits import testbed

    s = _setup(methods, runs, steps, k, rng, q_star, reward_std)
    return _finish(s, *testbed(s))


# ------------------------------------------------------------------- the loop a student reads
def simple_bandit(
    method: Method, q_star: Sequence[float], steps: int, streams: dict, reward_std: float = 1.0
) -> tuple[list, list, list, list]:
    """S&B's "A simple bandit algorithm" (section 2.4), one run, one step at a time::

        A <- epsilon-greedy on Q (or UCB: argmax_a Q(a) + c sqrt(ln t / N(a)))
        R <- bandit(A)
        N(A) <- N(A) + 1
        Q(A) <- Q(A) + step [R - Q(A)]        step = 1/N(A), or a constant alpha

    ``streams``: the generators ``explore``, ``choice`` and ``noise`` (see
    :func:`bandit_streams`). Returns the lists ``(rewards, optimal, regret, N)`` of the run.
    """
    Q, N = [getattr(method, "Q0", 0.0)] * len(q_star), [0] * len(q_star)
    best = max(q_star)
    rewards, optimal, regret = [], [], []
    for t in range(1, steps + 1):
        coin, pick = streams["explore"].random(), streams["choice"].random()
        if isinstance(method, UCB):
            A = ucb_choice(Q, N, t, method.c, pick)
        else:
            A = choose_epsilon_greedy(np.array(Q), method.epsilon, coin, pick)
        R = q_star[A] + reward_std * streams["noise"].standard_normal()
        N[A] += 1
        step = 1.0 / N[A] if method.alpha is None else method.alpha
        Q[A] += step * (R - Q[A])
        rewards.append(R)
        optimal.append(q_star[A] == best)
        regret.append(best - q_star[A])
    return rewards, optimal, regret, N


def ucb_choice(Q: Sequence[float], N: Sequence[int], t: int, c: float, pick: float) -> int:
    """``argmax_a`` of :func:`ucb_scores` (an untried arm first), the ``floor(m pick)``-th of
    the ``m`` tied arms. No argument checks: it runs on every step of the readable loop."""
    ties = greedy_actions(_ucb(np.asarray(Q, dtype=float), np.asarray(N), t, c))
    return int(ties[int(pick * len(ties))])


def bandit_streams(s: Setup) -> dict:
    """The step streams of a testbed set-up: ``explore``, ``choice``, ``noise``."""
    return {name: generator(s.seeds[name]) for name in STEP_STREAMS}


# ---------------------------------------------------------------------- reward distributions
def sample_q_star(k: int = 10, rng: RngLike = None) -> np.ndarray:
    """One testbed problem: ``q*(a) ~ N(0, 1)`` for ``k`` arms (S&B Fig. 2.1)."""
    return as_rng(rng).standard_normal(check_int("k", k))


def sample_reward_distributions(
    q_star: ArrayLike, n: int = 1000, rng: RngLike = None, reward_std: float = 1.0
) -> np.ndarray:
    """``n`` rewards per arm, ``(n, k)``, ``R ~ N(q*(a), reward_std)``: the data of the violin
    plot of S&B Fig. 2.1 (plotting lives in :mod:`rlnotes.plots`)."""
    q = np.asarray(q_star, dtype=float)
    if q.ndim != 1 or q.size == 0 or not np.all(np.isfinite(q)):
        raise ValueError(f"q_star must be a non-empty finite 1-d array, got shape {q.shape}")
    n = check_int("n", n)
    sigma = check_interval("reward_std", reward_std, 0.0, math.inf)
    return q + sigma * as_rng(rng).standard_normal((n, q.size))


# ------------------------------------------------------------ small helpers (notebook 01)
def incremental_estimates(
    rewards: ArrayLike, alpha: float | None = None, Q0: float = 0.0
) -> np.ndarray:
    """The estimate after each reward of one arm, updated incrementally (S&B eqs. 2.3, 2.5):

    ``Q_{n+1} = Q_n + (1/n) [R_n - Q_n]`` (``alpha=None``: the sample average of
    ``R_1..R_n``, whatever ``Q_1 = Q0`` was) or ``Q_{n+1} = Q_n + alpha [R_n - Q_n]`` (an
    exponential recency-weighted average that keeps ``(1 - alpha)^n Q_1``). Returns
    ``[Q_2, ..., Q_{n+1}]``, one per reward.
    """
    R = np.asarray(rewards, dtype=float)
    if R.ndim != 1 or not np.all(np.isfinite(R)):
        raise ValueError(f"rewards must be a finite 1-d array, got shape {R.shape}")
    if alpha is not None:
        alpha = check_alpha(alpha)
    Q = check_real("Q0", Q0)
    out = np.empty_like(R)
    for n, r in enumerate(R.tolist(), start=1):
        Q += (1.0 / n if alpha is None else alpha) * (r - Q)
        out[n - 1] = Q
    return out


def ucb_scores(Q: ArrayLike, N: ArrayLike, t: int, c: float = 2.0) -> np.ndarray:
    """UCB scores ``Q_t(a) + c sqrt(ln t / N_t(a))`` (S&B eq. 2.10), ``+inf`` for an arm with
    ``N_t(a) = 0`` (an untried arm counts as maximising). ``t`` counts steps from 1."""
    q = np.asarray(Q, dtype=float)
    n = np.asarray(N)
    if q.ndim != 1 or n.shape != q.shape:
        raise ValueError(f"Q and N must be 1-d of equal length, got {q.shape} and {n.shape}")
    if n.dtype.kind not in "iu" or np.any(n < 0):
        raise ValueError("N must hold non-negative integer counts")
    return _ucb(q, n, check_int("t", t), check_interval("c", c, 0.0, math.inf))


def _ucb(q: np.ndarray, n: np.ndarray, t: int, c: float) -> np.ndarray:
    """:func:`ucb_scores` without its checks."""
    bonus = c * math.sqrt(math.log(t))
    tried = n > 0
    out = np.full(q.shape, math.inf)
    out[tried] = q[tried] + bonus / np.sqrt(n[tried])
    return out


def final_averages(result: TestbedResult, last: int = 100) -> dict[str, tuple[float, float]]:
    """``{label: (average reward, fraction of optimal actions)}`` over the ``last`` steps of a
    :class:`TestbedResult` (averaged over runs and those steps), e.g. the right end of S&B
    Fig. 2.2."""
    last = check_int("last", last, 1, result.steps)
    reward = result.curves("mean_reward")
    optimal = result.curves("optimal_action")
    return {
        label: (float(reward[label][-last:].mean()), float(optimal[label][-last:].mean()))
        for label in reward
    }
