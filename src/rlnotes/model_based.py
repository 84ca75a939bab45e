"""Model-based learning: count ``(s, a, s')``, normalise, then solve as if the model was right.

Deck 000, "(Transition) Model-based learning": in ``s`` try ``a``, observe ``s'``, count
``(s, a, s')``; normalise to get ``p_hat(s' | s, a) = N(s, a, s') / N(s, a)``; discover each
``r(s, a, s')`` when experienced (``r_hat`` = the mean reward observed on that triple). The
learned model is a :class:`~rlnotes.mdp.TabularMDP`, ready for ``value_iteration`` or
``policy_evaluation``.

Also the deck's "expected age" example: the model-based route estimates ``P_hat(a)`` and
weights, the model-free route averages the samples.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from ._validate import as_rng, check_gamma, check_int
from .experience import END_STATE, _label_order, as_episodes, terminal_labels
from .mdp import TabularMDP

__all__ = [
    "ModelEstimate",
    "estimate_model",
    "AgeEstimate",
    "expected_age",
    "AgeCurve",
    "expected_age_curve",
    "ModelCurve",
    "model_curve",
    "age_distribution",
    "sample_ages",
]


@dataclass
class ModelEstimate:
    """The model learned by :func:`estimate_model`.

    Dicts over observed triples: ``counts`` ``{(s, a, s'): N(s, a, s')}``, ``T_hat``
    ``{(s, a, s'): N(s, a, s') / N(s, a)}``, ``R_hat`` ``{(s, a, s'): mean observed reward}``.
    Arrays over ``states`` x ``actions`` x ``states``: ``N`` (counts), ``N_sa`` (S, A), ``P``
    (``T_hat``; an unobserved ``(s, a)`` is a self-loop), ``R`` (``R_hat``, 0 where unobserved).
    ``terminal`` (S,): the end state / states given as terminal / states reached by a ``done``
    transition / states never left; ``unexplored`` lists those terminal only because never left.
    ``available`` (S, A): the observed ``(s, a)``. ``pi_hat`` (S, A) the observed action
    frequencies and ``policy`` ``{state: most frequent action}``. ``start`` the empirical start
    distribution. ``mdp`` the learned :class:`TabularMDP` (``P``, ``R``, ``terminal``,
    ``available`` and ``start`` are its arrays).
    """

    states: list
    actions: list
    counts: dict
    T_hat: dict
    R_hat: dict
    N: np.ndarray = field(repr=False)
    pi_hat: np.ndarray = field(repr=False)
    policy: dict = field(repr=False)
    unexplored: list = field(repr=False)
    n_episodes: int = 0
    mdp: TabularMDP | None = field(repr=False, default=None)

    N_sa = property(lambda self: self.N.sum(axis=2), doc="``N(s, a)``, (S, A).")
    P = property(lambda self: self.mdp.P, doc="``T_hat`` as an (S, A, S) array.")
    R = property(lambda self: self.mdp.R, doc="``R_hat`` as an (S, A, S) array.")
    terminal = property(lambda self: self.mdp.terminal, doc="(S,) bool.")
    available = property(lambda self: self.mdp.available, doc="(S, A) bool, observed pairs.")
    start = property(lambda self: self.mdp.start, doc="The empirical start distribution.")

    def T(self, s: Hashable, a: Hashable, s_next: Hashable) -> float:
        """``T_hat(s, a, s')``: 0 for an unobserved triple."""
        return self.T_hat.get((s, a, s_next), 0.0)


def _labels(ts: list, states, actions) -> tuple[list, list, dict, dict]:
    """``(states, actions, state index, action index)`` of the transitions ``ts``."""
    S_lab = _label_order([x for t in ts for x in (t.s, t.s_next)], states, "states", "observed")
    A_lab = _label_order([t.a for t in ts], actions, "actions", "observed")
    return S_lab, A_lab, {s: i for i, s in enumerate(S_lab)}, {a: i for i, a in enumerate(A_lab)}


def _declared_terminal(ts: list, S_lab: list, terminal, left: np.ndarray) -> np.ndarray:
    """(S,) bool: given as terminal or entered by a ``done`` transition; such a state that the
    episodes leave (``left``) is an error."""
    term = terminal_labels(terminal) | {t.s_next for t in ts if t.done}
    declared = np.array([s in term for s in S_lab])
    bad = declared & left
    if bad.any():
        raise ValueError(
            f"state {S_lab[int(np.argmax(bad))]!r} is terminal but the episodes leave it"
        )
    return declared


def estimate_model(
    episodes,
    states: Sequence[Hashable] | None = None,
    actions: Sequence[Hashable] | None = None,
    terminal: Sequence[Hashable] = (END_STATE,),
    name: str = "learned model",
) -> ModelEstimate:
    """Learn ``T_hat`` and ``R_hat`` by counting (deck 000 "Model-based learning")::

           T_hat(s, a, s') = N(s, a, s') / N(s, a)
           R_hat(s, a, s') = average of the rewards observed on (s, a, s')
    ``episodes``: a list of episodes, a flat list of transitions,
       or the slides' text. ``states`` / ``actions`` fix the order of the arrays (e.g.
       ``env.mdp.states`` to compare with the true model; default: order of first appearance).

       In the learned MDP only observed ``(s, a)`` are available; a state is terminal if it is in
       ``terminal`` (default the end state ``x``), is reached by a ``done`` transition, or is
       never left (nothing is known about what follows it: ``V = 0``).
    """
    eps = as_episodes(episodes, terminal)
    transitions = [t for ep in eps for t in ep]
    if not transitions:
        raise ValueError("episodes must contain at least one transition, got none")
    count, reward_sum, count_sa = Counter(), Counter(), Counter()
    for s, a, s_next, r in transitions:
        count[s, a, s_next] += 1  # N(s, a, s')
        count_sa[s, a] += 1  # N(s, a)
        reward_sum[s, a, s_next] += r
    T_hat = {(s, a, s2): n / count_sa[s, a] for (s, a, s2), n in count.items()}
    R_hat = {key: reward_sum[key] / n for key, n in count.items()}
    return _estimate(eps, dict(count), T_hat, R_hat, states, actions, terminal, name)


def _estimate(eps, counts, T_hat, R_hat, states, actions, terminal, name) -> ModelEstimate:
    """The counts as arrays, and the learned MDP (what the slide's tables mean as a model)."""
    ts = [t for ep in eps for t in ep]
    S_lab, A_lab, si, ai = _labels(ts, states, actions)
    S, A = len(S_lab), len(A_lab)
    N, P, R = np.zeros((S, A, S), dtype=np.int64), np.zeros((S, A, S)), np.zeros((S, A, S))
    for (s, a, s2), n in counts.items():
        i, j, k = si[s], ai[a], si[s2]
        N[i, j, k], P[i, j, k], R[i, j, k] = n, T_hat[s, a, s2], R_hat[s, a, s2]
    N_sa = N.sum(axis=2)
    left = N_sa.sum(axis=1) > 0
    declared = _declared_terminal(ts, S_lab, terminal, left)
    term = declared | ~left
    unexplored = [s for s, d, lft in zip(S_lab, declared, left) if not d and not lft]
    loops = np.nonzero(N_sa == 0)
    P[loops[0], loops[1], loops[0]] = 1.0  # an unobserved (s, a) stays put
    n_s = N_sa.sum(axis=1, keepdims=True)
    pi_hat = np.divide(N_sa, n_s, out=np.zeros((S, A)), where=n_s > 0)
    policy = {S_lab[i]: A_lab[int(np.argmax(N_sa[i]))] for i in range(S) if left[i]}
    start = np.bincount([si[ep[0].s] for ep in eps if ep], minlength=S) / sum(map(bool, eps))
    available = (N_sa > 0) & ~term[:, None]
    mdp = TabularMDP(S_lab, A_lab, P, R, terminal=term, start=start, available=available, name=name)
    order = [(S_lab[i], A_lab[j], S_lab[k]) for i, j, k in np.argwhere(N > 0)]
    tables = ({key: d[key] for key in order} for d in (counts, T_hat, R_hat))
    return ModelEstimate(S_lab, A_lab, *tables, N, pi_hat, policy, unexplored, len(eps), mdp)


# --------------------------------------------------------------------------------------------
# Expected age: model-based vs model-free
# --------------------------------------------------------------------------------------------
def _samples(samples: Sequence[float] | np.ndarray) -> np.ndarray:
    x = np.asarray(samples, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(
            f"samples must be a non-empty 1-d sequence of numbers, got shape {x.shape}"
        )
    if not np.all(np.isfinite(x)):
        raise ValueError("samples must be finite numbers")
    return x


class AgeEstimate(NamedTuple):
    """``(model_based, model_free, P_hat)`` with ``P_hat`` ``{age: num(age) / N}`` (sorted)."""

    model_based: float
    model_free: float
    P_hat: dict


def expected_age(samples: Sequence[float] | np.ndarray) -> AgeEstimate:
    """Estimate ``E[A] = sum_a P(A = a) a`` from samples ``a_1, ..., a_N`` two ways (deck 000).

    Model based: ``P_hat(a) = num(a) / N``, then ``E[A] ~ sum_a P_hat(a) a``.
    Model free: ``E[A] ~ (1/N) sum_i a_i``.
    On the same samples the two are equal (``sum_a num(a) a = sum_i a_i``; up to float
    rounding): the difference is the route, a learned model vs direct averaging.
    """
    x = _samples(samples)
    ages, num = np.unique(x, return_counts=True)
    p = num / x.size
    P_hat = {(int(a) if float(a).is_integer() else float(a)): float(q) for a, q in zip(ages, p)}
    return AgeEstimate(float(np.dot(p, ages)), float(x.mean()), P_hat)


@dataclass
class AgeCurve:
    """Running estimates after the first ``n`` samples, for ``n`` in ``n``.

    ``model_based[i] = sum_a P_hat[i, a] ages[a]`` with ``P_hat[i]`` the relative frequencies in
    the first ``n[i]`` samples; ``model_free[i]`` their plain average.
    """

    n: np.ndarray
    model_based: np.ndarray
    model_free: np.ndarray
    ages: np.ndarray
    P_hat: np.ndarray = field(repr=False)


def expected_age_curve(
    samples: Sequence[float] | np.ndarray, checkpoints: Sequence[int] | None = None
) -> AgeCurve:
    """How both estimates of ``E[A]`` settle as the sample grows.

    ``checkpoints``: the sample sizes ``n`` to report (default: every n up to 1000 samples,
    else about 200 log-spaced sizes ending at N).
    """
    x = _samples(samples)
    ns = _checkpoints(checkpoints, x.size)
    ages, codes = np.unique(x, return_inverse=True)
    P_hat = np.array([np.bincount(codes[:n], minlength=ages.size) / n for n in ns])
    model_based = P_hat @ ages
    model_free = np.cumsum(x)[ns - 1] / ns
    return AgeCurve(ns, model_based, model_free, ages, P_hat)


# --------------------------------------------------------------------------------------------
# How the learned model settles as episodes come in (notebook 02)
# --------------------------------------------------------------------------------------------
@dataclass
class ModelCurve:
    """The model learned from the first ``n[k]`` episodes, for every checkpoint ``k``.

    ``N`` (K, S, A, S) the counts ``N(s, a, s')``; ``N_sa`` (K, S, A); ``observed`` (K, S, A)
    ``N(s, a) > 0``; ``P_hat`` (K, S, A, S) ``T_hat(s, a, s') = N(s, a, s') / N(s, a)`` (0 on
    an unobserved ``(s, a)``); ``R_hat`` (K, S, A, S) the mean reward seen on each triple (0 if
    unseen). ``error`` (K,) ``max |T_hat(s, a, s') - T(s, a, s')|`` over the observed ``(s, a)``
    and all ``s'`` (NaN without a true model or before any transition). ``V_hat`` (K, S): the
    learned model solved for the observed behaviour ``pi_hat(a | s) = N(s, a) / N(s)``:
    ``V(s) = sum_a pi_hat(a|s) sum_s' T_hat(s, a, s') [R_hat(s, a, s') + gamma V(s')]``, with
    ``V = 0`` in terminal and never-left states (NaN where that system has no unique solution).
    """

    n: np.ndarray
    states: list
    actions: list
    gamma: float
    N: np.ndarray
    R_hat: np.ndarray
    V_hat: np.ndarray
    terminal: np.ndarray
    error: np.ndarray

    def __repr__(self) -> str:
        return (
            f"ModelCurve({self.n.size} checkpoints up to {self.n[-1]} episodes,"
            f" {len(self.states)} states, {len(self.actions)} actions, gamma={self.gamma})"
        )

    @cached_property
    def N_sa(self) -> np.ndarray:
        return self.N.sum(axis=3)

    @cached_property
    def observed(self) -> np.ndarray:
        return self.N_sa > 0

    @cached_property
    def P_hat(self) -> np.ndarray:
        N, seen = self.N, self.observed[..., None]
        return np.divide(N, self.N_sa[..., None], out=np.zeros(N.shape), where=seen)


def _checkpoints(checkpoints: Sequence[int] | None, total: int) -> np.ndarray:
    if checkpoints is None:
        if total <= 1000:
            return np.arange(1, total + 1)
        ns = np.unique(np.geomspace(1, total, 200).astype(np.int64))
        ns[-1] = total
        return ns
    return np.array(
        [check_int(f"checkpoints[{i}]", c, 1, total) for i, c in enumerate(checkpoints)],
        dtype=np.int64,
    )


def model_curve(
    episodes,
    true_mdp: TabularMDP | None = None,
    *,
    gamma: float = 1.0,
    checkpoints: Sequence[int] | None = None,
    states: Sequence[Hashable] | None = None,
    actions: Sequence[Hashable] | None = None,
    terminal: Sequence[Hashable] = (END_STATE,),
) -> ModelCurve:
    """Learn ``T_hat`` and ``R_hat`` by counting, as :func:`estimate_model`, after each prefix.

    ``n[k]`` episodes of ``episodes`` (default checkpoints: every ``n`` up to 1000 episodes,
    else about 200 log-spaced ones ending at all of them); the counts are cumulated once, so a
    slider over ``n`` only selects. With ``true_mdp`` the arrays follow its state and action
    order and ``error`` measures ``max |T_hat - T|`` over the observed ``(s, a)``: it shrinks
    roughly like ``1 / sqrt(N(s, a))``. The last checkpoint equals ``estimate_model`` on all
    episodes (on the observed ``(s, a)``), and ``V_hat[k]`` equals
    ``policy_evaluation(est.mdp, est.pi_hat, gamma, method="exact")`` on that estimate.
    """
    gamma = check_gamma(gamma)
    eps = as_episodes(episodes, terminal)
    if not eps:
        raise ValueError("episodes must contain at least one episode, got none")
    ts = [t for ep in eps for t in ep]
    if not ts:
        raise ValueError("episodes must contain at least one transition, got none")
    if true_mdp is not None:
        states = true_mdp.states if states is None else states
        actions = true_mdp.actions if actions is None else actions
    S_lab, A_lab, si, ai = _labels(ts, states, actions)
    shape = (len(S_lab), len(A_lab), len(S_lab))
    if true_mdp is not None and np.shape(true_mdp.P) != shape:
        raise ValueError(f"true_mdp.P has shape {np.shape(true_mdp.P)}, expected {shape}")
    N_ep, R_ep = _episode_counts(eps, si, ai, shape)
    declared = _declared_terminal(ts, S_lab, terminal, N_ep.sum(axis=(0, 2, 3)) > 0)
    ns = _checkpoints(checkpoints, len(eps))
    N = np.cumsum(N_ep, axis=0)[ns - 1]
    Rsum = np.cumsum(R_ep, axis=0)[ns - 1]
    R_hat = np.divide(Rsum, N, out=np.zeros(N.shape), where=N > 0)
    V_hat, fixed = _behaviour_values(N, Rsum, declared, gamma)
    curve = ModelCurve(ns, S_lab, A_lab, gamma, N, R_hat, V_hat, fixed, np.full(ns.size, np.nan))
    if true_mdp is not None:
        diff = np.abs(curve.P_hat - np.asarray(true_mdp.P, dtype=float)[None]).max(axis=3)
        curve.error = np.where(curve.observed, diff, -np.inf).max(axis=(1, 2))
        curve.error[~np.isfinite(curve.error)] = np.nan
    return curve


def _episode_counts(eps: list, si: dict, ai: dict, shape: tuple) -> tuple[np.ndarray, ...]:
    """``(N_ep, R_ep)`` (E, S, A, S): the counts and the summed rewards of each episode."""
    idx = np.array([(e, si[t.s], ai[t.a], si[t.s_next]) for e, ep in enumerate(eps) for t in ep])
    N_ep = np.zeros((len(eps), *shape), dtype=np.int64)
    R_ep = np.zeros((len(eps), *shape))
    np.add.at(N_ep, tuple(idx.T), 1)
    np.add.at(R_ep, tuple(idx.T), [t.r for ep in eps for t in ep])
    return N_ep, R_ep


def _behaviour_values(N: np.ndarray, Rsum: np.ndarray, declared: np.ndarray, gamma: float):
    """``(V_hat, fixed)``: each checkpoint's learned chain under ``pi_hat``,
    ``V = r_pi + gamma P_pi V``, solved exactly with ``V = 0`` where ``fixed`` (declared
    terminal, or never left); NaN where that system is singular."""
    K, S = N.shape[:2]
    N_s = N.sum(axis=(2, 3))  # (K, S) transitions out of s
    left = N_s > 0
    P_pi = np.divide(N.sum(axis=2), N_s[..., None], out=np.zeros((K, S, S)), where=left[..., None])
    r_pi = np.divide(Rsum.sum(axis=(2, 3)), N_s, out=np.zeros((K, S)), where=left)
    fixed = declared[None] | ~left
    M = np.eye(S)[None] - gamma * P_pi
    M[fixed] = np.eye(S)[np.nonzero(fixed)[1]]
    r = np.where(fixed, 0.0, r_pi)
    V = np.full((K, S), np.nan)
    good = np.linalg.cond(M) < 1e12
    if good.any():
        V[good] = np.linalg.solve(M[good], r[good][..., None])[..., 0]
    return V, fixed


# --------------------------------------------------------------------------------------------
# A synthetic age distribution for the expected-age example (deck 000 slide 14)
# --------------------------------------------------------------------------------------------
AGES = np.arange(18, 71)


def age_distribution() -> tuple[np.ndarray, np.ndarray]:
    """``(ages, P)``: our synthetic ``P(A = a)`` for the ages 18..70 of a lecture audience.

    The slides give no distribution, so this one is ours: a mixture of students,
    ``0.7 N(21, 2^2)`` on 18..30, and everybody else, ``0.3 N(45, 10^2)`` on 25..70, each part
    discretised on the integers and normalised. Bimodal, so the most frequent ages are not the
    mean: ``E[A] = sum_a P(a) a = 28.43`` (rounded), while the most probable age is 21.
    """
    a = AGES.astype(float)
    students = np.where(a <= 30, np.exp(-0.5 * ((a - 21) / 2) ** 2), 0.0)
    others = np.where(a >= 25, np.exp(-0.5 * ((a - 45) / 10) ** 2), 0.0)
    p = 0.7 * students / students.sum() + 0.3 * others / others.sum()
    return AGES.copy(), p / p.sum()


def sample_ages(n: int, rng=None) -> np.ndarray:
    """``n`` ages drawn from :func:`age_distribution` (integers), reproducible with ``rng``."""
    n = check_int("n", n, 1)
    ages, p = age_distribution()
    return as_rng(rng).choice(ages, size=n, p=p)
