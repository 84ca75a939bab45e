"""Temporal-difference value learning, the exponential moving average behind it, and the
Monte-Carlo vs TD comparison on the random walk.

TD(0) (deck 000, "Temporal difference value learning: algorithm"; deck 001 "TD Learning"), for
every observed ``(S, A, R, S')``:

    V(S) <- V(S) + alpha [R + gamma V(S') - V(S)]        (= (1 - alpha) V(S) + alpha sample)

with ``V(terminal) = 0``: a transition into a terminal state has the target ``R`` alone, whatever
initial value was given for that state. A transition cut by a time limit is not terminal and
bootstraps from ``V(S')``.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ._validate import (
    RngLike,
    as_rng,
    check_alpha,
    check_bool,
    check_gamma,
    check_int,
    check_real,
    check_values,
)
from .experience import END_STATE, as_episodes, operand, terminal_labels
from .qtable import initial_values

__all__ = [
    "TDStep",
    "TDResult",
    "td0_evaluate",
    "ema",
    "ema_weights",
    "EMAWeights",
    "RandomWalkComparison",
    "mc_vs_td_random_walk",
    "td0_episode_values",
    "expected_td_error",
    "TargetStats",
    "random_walk_targets",
]


class TDStep(NamedTuple):
    """One TD(0) update: ``V(s): old -> new`` towards ``sample = r + gamma v_next`` where
    ``v_next = V(s_next)`` before the update (0 when ``done``: the sample is ``r`` alone). ``k``
    counts updates from 0; ``episode`` is the episode's index."""

    k: int
    episode: int
    s: Hashable
    a: Hashable
    r: float
    s_next: Hashable
    done: bool
    v_next: float
    sample: float
    old: float
    new: float

    @property
    def td_error(self) -> float:
        """``delta = sample - V(s)``."""
        return self.sample - self.old


@dataclass
class TDResult:
    """Result of :func:`td0_evaluate`.

    ``V`` ``{state: value}`` for every non-terminal state seen (and the keys of a dict ``V0``);
    terminal states are not listed (``V(terminal) = 0``). ``trace`` has one :class:`TDStep` per
    update, in order; ``V_init`` the values before the first update; :meth:`values_at` replays
    the trace.
    """

    V: dict
    trace: list[TDStep] = field(repr=False)
    V_init: dict = field(repr=False)
    alpha: float
    gamma: float
    n_episodes: int
    terminal: frozenset = field(repr=False, default_factory=frozenset)

    def values_at(self, k: int) -> dict:
        """``V`` after the first ``k`` updates (``values_at(0) == V_init``)."""
        k = check_int("k", k, 0, len(self.trace))
        V = dict(self.V_init)
        for st in self.trace[:k]:
            V[st.s] = st.new
        return V

    def explain(self, k: int) -> str:
        """Update ``k`` written out, e.g. ``V(B) <- 0 + 0.5 (-2 + 1 * 0 - 0) = -1``."""
        k = check_int("k", k, 0, len(self.trace) - 1)
        st = self.trace[k]
        boot = "" if st.done else f" + {self.gamma:g} * {operand(st.v_next)}"
        return (
            f"{st.s}, {st.a}, {st.s_next}, {st.r:+g}:  V({st.s}) <- {st.old:g} + {self.alpha:g} "
            f"({st.r:g}{boot} - {operand(st.old)}) = {st.new:g}"
        )


def td0_evaluate(
    experience,
    alpha: float,
    gamma: float,
    V0: Mapping | float | None = None,
    terminal_states: Sequence[Hashable] = (END_STATE,),
    epochs: int = 1,
) -> TDResult:
    """TD(0) evaluation of the policy behind ``experience``.

    For every transition ``(S, A, S', R)`` in order (deck 000 "TD value learning")::

        sample = R + gamma V(S')             (sample = R when S' is terminal)
        V(S) <- V(S) + alpha (sample - V(S))

    ``S'`` is terminal when ``transition.done`` or in ``terminal_states``; terminal values are
    never updated or bootstrapped, even if ``V0`` gives them a value.

    ``experience``: a list of episodes, a flat list of transitions (or ``(s, a, s', r)``
    tuples), or the slides' text. ``V0``: dict of initial values (others 0) or one number for
    every state. ``epochs``: how many times the experience is replayed in order (1 = one pass,
    as on the slides). ``alpha`` in (0, 1], ``gamma`` in [0, 1].
    """
    alpha, gamma = check_alpha(alpha), check_gamma(gamma)
    epochs = check_int("epochs", epochs, 1)
    eps, V, terminal = _td_inputs(experience, V0, terminal_states)
    V_init, trace = dict(V), []
    for _ in range(epochs):
        for e, episode in enumerate(eps):
            for s, a, s_next, r in episode:
                done = s_next in terminal  # V(terminal) = 0: the sample is R alone
                sample = r if done else r + gamma * V[s_next]
                old = V[s]
                V[s] = old + alpha * (sample - old)
                v_next = 0.0 if done else V[s_next]
                trace.append(
                    TDStep(len(trace), e, s, a, r, s_next, done, v_next, sample, old, V[s])
                )
    return TDResult(V, trace, V_init, alpha, gamma, len(eps), frozenset(terminal))


def _td_inputs(experience, V0, terminal_states) -> tuple[list, dict, set]:
    """The episodes, the starting values ``V`` of every non-terminal state, the terminals."""
    eps = as_episodes(experience, terminal_states)
    if not any(eps):
        raise ValueError("experience must contain at least one transition, got none")
    init, default = initial_values(V0)
    term = set(terminal_labels(terminal_states, "terminal_states"))
    term |= {t.s_next for ep in eps for t in ep if t.done}
    V = {s: v for s, v in init.items() if s not in term}
    for ep in eps:
        for t in ep:
            if t.s in term:
                raise ValueError(f"transition {t} leaves the terminal state {t.s!r}")
            V.setdefault(t.s, default)
            if t.s_next not in term:
                V.setdefault(t.s_next, default)
    return eps, V, term


# --------------------------------------------------------------------------------------------
# Exponential moving average
# --------------------------------------------------------------------------------------------
def ema(xs: Sequence[float] | np.ndarray, alpha: float, x0: float = 0.0) -> np.ndarray:
    """Exponential moving average ``xbar_n = (1 - alpha) xbar_{n-1} + alpha x_n``.

    Returns ``[xbar_1, ..., xbar_n]`` starting from ``xbar_0 = x0`` (default 0, the slides'
    unrolled sum ``xbar_n = alpha [x_n + (1-alpha) x_{n-1} + ...]`` and TD's ``V0 = 0``); the
    initial value keeps weight ``(1 - alpha)^n`` (see :func:`ema_weights`). ``x0 = xs[0]``
    gives the other common convention ``xbar_1 = x_1``.
    """
    alpha = check_alpha(alpha)
    x0 = check_real("x0", x0)
    xs = np.asarray(xs, dtype=float)
    if xs.ndim != 1:
        raise ValueError(f"xs must be a 1-d sequence of numbers, got shape {xs.shape}")
    out = np.empty_like(xs)
    m = x0
    for i, x in enumerate(xs):
        m = (1.0 - alpha) * m + alpha * x
        out[i] = m
    return out


class EMAWeights(NamedTuple):
    """``weights[k] = alpha (1 - alpha)^k`` on ``x_{n-k}`` (``k = 0..n-1``: newest first) and
    ``residual = (1 - alpha)^n`` on the initial value ``xbar_0``; they sum to 1."""

    weights: np.ndarray
    residual: float

    @property
    def total(self) -> float:
        return float(self.weights.sum() + self.residual)


def ema_weights(alpha: float, n: int) -> EMAWeights:
    """The weights the EMA puts on ``x_n, x_{n-1}, ..., x_1`` after ``n`` samples.

    ``xbar_n = sum_k alpha (1-alpha)^k x_{n-k} + (1-alpha)^n xbar_0``: a weighted average that
    forgets the past exponentially; ``alpha sum_{k<n} (1-alpha)^k = 1 - (1-alpha)^n``, so with
    the residual weight on ``xbar_0`` the weights sum to 1.
    """
    alpha = check_alpha(alpha)
    n = check_int("n", n, 0)
    w = alpha * (1.0 - alpha) ** np.arange(n)
    return EMAWeights(w, float((1.0 - alpha) ** n))


# --------------------------------------------------------------------------------------------
# MC vs TD on the random walk (Sutton & Barto, Example 6.2)
# --------------------------------------------------------------------------------------------
@dataclass
class RandomWalkComparison:
    """Result of :func:`mc_vs_td_random_walk`.

    ``episodes`` ``[0, 1, ..., E]``; ``rms[(method, alpha)]`` the RMS error over the states,
    averaged over runs, after each number of episodes (``rms[...][0]`` is the initial error);
    ``final_values[(method, alpha)]`` the values after the last episode averaged over runs;
    ``true_values`` ``v(s) = i / (n + 1)`` for the states ``states``; methods ``"TD"``, ``"MC"``.
    """

    episodes: np.ndarray
    states: list
    true_values: np.ndarray
    rms: dict
    final_values: dict
    runs: int
    first_visit: bool

    @staticmethod
    def label(key: tuple[str, float]) -> str:
        method, alpha = key
        return f"{'TD(0)' if method == 'TD' else 'MC'}, alpha = {alpha:g}"


def _check_alphas(name: str, alphas: Sequence[float]) -> np.ndarray:
    if isinstance(alphas, int | float):
        alphas = (alphas,)
    return np.array([check_alpha(a, f"{name}[{i}]") for i, a in enumerate(alphas)], dtype=float)


def mc_vs_td_random_walk(
    td_alphas: Sequence[float] = (0.05, 0.1, 0.15),
    mc_alphas: Sequence[float] = (0.01, 0.02, 0.03, 0.04),
    runs: int = 100,
    episodes: int = 100,
    n_states: int = 5,
    first_visit: bool = True,
    rng: RngLike = None,
) -> RandomWalkComparison:
    """Sutton & Barto's Example 6.2 (Figure 6.2, left): RMS error of TD(0) and constant-alpha
    MC on the random walk, averaged over ``runs``.

    The chain ``A .. E`` (``n_states``, odd, the same chain as ``rlnotes.envs.random_walk(n)``)
    starts in the middle, steps left or right with probability 1/2 and ends off either side;
    reward +1 only when leaving on the right, 0 otherwise; ``gamma = 1``, so
    ``v(i) = i / (n + 1)`` (1/6 .. 5/6). Every value starts at 0.5, as in the book.
    TD: ``V(S) <- V(S) + alpha [R + V(S') - V(S)]`` after each step; MC:
    ``V(S_t) <- V(S_t) + alpha (G_t - V(S_t))`` at the end of each episode (first- or
    every-visit; ``G_t`` is the episode's outcome for every t since ``gamma = 1``). All methods
    see the same walks (common random numbers). Vectorised over runs and step sizes: the
    defaults (7 step sizes, 100 runs x 100 episodes) take about 0.1 s.
    """
    td = _check_alphas("td_alphas", td_alphas)
    mc = _check_alphas("mc_alphas", mc_alphas)
    if td.size + mc.size == 0:
        raise ValueError("td_alphas and mc_alphas must not both be empty")
    runs = check_int("runs", runs, 1)
    episodes = check_int("episodes", episodes, 1)
    n = check_int("n_states", n_states, 1, 25)
    if n % 2 == 0:
        raise ValueError(f"n_states must be odd so that the walk starts in the middle, got {n}")
    first_visit = check_bool("first_visit", first_visit)
    rng = as_rng(rng)
    V = np.full((td.size + mc.size, runs, n + 2), 0.5)  # positions 0 and n+1 are the two ends
    V[:, :, 0] = V[:, :, -1] = 0.0
    true = np.arange(1, n + 1) / (n + 1)
    rms = np.empty((V.shape[0], episodes + 1))
    rms[:, 0] = _rms(V, true)
    for e in range(1, episodes + 1):
        _walk_episode(V, td, mc, first_visit, rng)
        rms[:, e] = _rms(V, true)
    keys = [("TD", float(a)) for a in td] + [("MC", float(a)) for a in mc]
    mean_V = V[:, :, 1 : n + 1].mean(axis=1)
    return RandomWalkComparison(
        episodes=np.arange(episodes + 1),
        states=[chr(ord("A") + i) for i in range(n)],
        true_values=true,
        rms={k: rms[i] for i, k in enumerate(keys)},
        final_values={k: mean_V[i] for i, k in enumerate(keys)},
        runs=runs,
        first_visit=first_visit,
    )


def _rms(V: np.ndarray, true: np.ndarray) -> np.ndarray:
    """The RMS error over the states, averaged over the runs, of each method."""
    err = V[:, :, 1:-1] - true
    return np.sqrt((err**2).mean(axis=2)).mean(axis=1)


def _walk_episode(V: np.ndarray, td: np.ndarray, mc: np.ndarray, first_visit: bool, rng) -> None:
    """One walk per run, the same for every method: TD updates ``V[:len(td)]`` after each
    step, constant-alpha MC updates ``V[len(td):]`` at the end (``V`` is (methods, runs, n+2))."""
    K1, runs, n = td.size, V.shape[1], V.shape[2] - 2
    pos = np.full(runs, n // 2 + 1)  # the middle state (C for n = 5)
    counts = np.zeros((runs, n + 2), dtype=np.int64)
    idx = np.arange(runs)
    while idx.size:
        s = pos[idx]
        s2 = s + 2 * rng.integers(0, 2, idx.size) - 1
        counts[idx, s] += 1
        if K1:
            r = (s2 == n + 1).astype(float)
            old = V[:K1, idx, s]
            V[:K1, idx, s] = old + td[:, None] * (r + V[:K1, idx, s2] - old)
        pos[idx] = s2
        idx = idx[(s2 >= 1) & (s2 <= n)]
    if mc.size:
        a_mc = mc[:, None, None]
        G = (pos == n + 1).astype(float)[None, :, None]
        c = counts[None, :, 1 : n + 1]
        w = np.where(c > 0, a_mc, 0.0) if first_visit else 1.0 - (1.0 - a_mc) ** c
        Vm = V[K1:, :, 1 : n + 1]
        V[K1:, :, 1 : n + 1] = Vm + w * (G - Vm)


# --------------------------------------------------------------------------------------------
# Values after every episode, the expected TD error, and the MC and TD targets of the random
# walk (bias and variance)
# --------------------------------------------------------------------------------------------
def td0_episode_values(
    experience,
    alpha: float,
    gamma: float,
    states: Sequence[Hashable],
    V0: Mapping | float | None = None,
    terminal_states: Sequence[Hashable] = (END_STATE,),
) -> tuple[TDResult, np.ndarray]:
    """One pass of :func:`td0_evaluate` and ``V(states)`` after every episode.

    Returns ``(result, values)``: ``values[e]`` is ``V(states)`` after the first ``e`` episodes
    (``values[0]`` the initial values), shape ``(n_episodes + 1, len(states))``. Terminal states
    are 0 (``V(terminal) = 0``); a state the experience never reaches (and ``V0`` does not
    list) is NaN.
    """
    result = td0_evaluate(experience, alpha, gamma, V0, terminal_states)
    states = list(states)
    col = {s: j for j, s in enumerate(states)}
    row = np.array(
        [0.0 if s in result.terminal else result.V_init.get(s, np.nan) for s in states],
        dtype=float,
    )
    lengths = [len(ep) for ep in as_episodes(experience, terminal_states)]
    out = np.empty((len(lengths) + 1, len(states)))
    out[0] = row
    k = 0
    for e, n in enumerate(lengths, start=1):
        for st in result.trace[k : k + n]:
            j = col.get(st.s)
            if j is not None:
                row[j] = st.new
        k += n
        out[e] = row
    return result, out


def expected_td_error(mdp, policy, V: np.ndarray | Sequence[float], gamma: float) -> np.ndarray:
    """``E_pi[R + gamma V(S') - V(S) | S = s]`` for every state, from the exact model.

    The mean of TD's update direction: ``r_pi(s) + gamma sum_s' p(s'|s, pi(s)) V(s') - V(s)``
    (0 in terminal states). It is 0 everywhere exactly when ``V`` solves the Bellman equation
    ``v(s) = sum_s' p(s'|s,pi(s)) [r(s,pi(s),s') + gamma v(s')]``, i.e. ``V = v_pi``: TD(0)
    replaces this expectation by one sampled ``s'`` ("Did you spot the trick?", deck 001).
    ``policy``: ``{state: action}`` or an ``(S, A)`` matrix, as for ``policy_evaluation``.
    """
    from .mdp import as_mdp, policy_matrix

    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    V = check_values("V", V, mdp.n_states)
    pi = policy_matrix(mdp, policy)
    P_pi = np.einsum("ij,ijk->ik", pi, mdp.P)
    r_pi = np.einsum("ij,ij->i", pi, mdp.expected_reward)
    V = np.where(mdp.terminal, 0.0, V)
    return np.where(mdp.terminal, 0.0, r_pi + gamma * P_pi @ V - V)


class TargetStats(NamedTuple):
    """Mean and variance of the one-sample targets at every state of the random walk:
    Monte-Carlo ``G_t`` and TD ``R_{t+1} + V(S_{t+1})`` (gamma = 1), for the estimates ``V``.
    ``bias = mean - true``."""

    states: list
    true: np.ndarray
    mc_mean: np.ndarray
    mc_var: np.ndarray
    td_mean: np.ndarray
    td_var: np.ndarray

    @property
    def mc_bias(self) -> np.ndarray:
        return self.mc_mean - self.true

    @property
    def td_bias(self) -> np.ndarray:
        return self.td_mean - self.true


def random_walk_targets(V: Sequence[float] | float | None = None, n_states: int = 5) -> TargetStats:
    """Exact mean and variance of the MC and TD targets on Sutton & Barto's random walk.

    From state ``i`` (``v(i) = i / (n + 1)``) the MC target ``G_t`` is 1 (leave right) with
    probability ``v(i)``, else 0: mean ``v(i)`` whatever ``V`` is (no bias), variance
    ``v(i) (1 - v(i))``. The TD target ``R + V(S')`` is ``V(left)`` or ``R + V(right)`` with
    probability 1/2 each (``V`` of the end is 0, and leaving right pays ``R = 1``): mean
    ``(a + b) / 2``, variance ``((a - b) / 2)^2``. With ``V = v`` the TD mean is ``v(i)`` too
    (unbiased) and the variance ``1 / (n + 1)^2``; with other estimates it is biased.
    ``V``: the current estimates of the ``n_states`` states (or one number for all; default the
    true values).
    """
    n = check_int("n_states", n_states, 1, 25)
    true = np.arange(1, n + 1) / (n + 1)
    if V is None:
        est = true.copy()
    elif isinstance(V, int | float):
        est = np.full(n, check_real("V", V))
    else:
        est = np.array([check_real(f"V[{i}]", v) for i, v in enumerate(V)], dtype=float)
        if est.shape != (n,):
            raise ValueError(f"V must have {n} values, got {est.size}")
    ext = np.concatenate(([0.0], est, [0.0]))
    left = ext[:-2]
    right = ext[2:] + (np.arange(n) == n - 1)  # leaving on the right pays +1, V(end) = 0
    return TargetStats(
        states=[chr(ord("A") + i) for i in range(n)],
        true=true,
        mc_mean=true.copy(),
        mc_var=true * (1.0 - true),
        td_mean=(left + right) / 2.0,
        td_var=((right - left) / 2.0) ** 2,
    )
