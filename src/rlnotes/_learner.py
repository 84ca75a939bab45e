"""Plumbing of the control learners: argument checks, the record of a run, the result.

Nothing here is an algorithm: :mod:`rlnotes.control` holds the loops a student reads, and
:mod:`rlnotes.fast.control` their fast twin; both check their arguments and build their result
here, so they cannot drift apart.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from . import tabular_mdp
from ._validate import as_streams, check_alpha, check_epsilon, check_gamma, check_int, check_real
from .exploration import VisitCountAlpha
from .mdp import TabularMDP
from .qtable import QViews, initial_q, max_q

DEFAULT_MAX_STEPS = 10_000
"""Episode step bound when neither ``max_steps`` nor the env gives one (never hangs)."""

OPTIONS = ("Q0", "exploration", "max_steps", "record_Q_every", "trace")


class Update(NamedTuple):
    """One update of a learner: ``Q(s, a)`` went from ``old`` to ``new`` towards ``sample``."""

    s: Any
    a: Any
    r: float
    s_next: Any
    old: float
    sample: float
    new: float


# --------------------------------------------------------------------------------------------
# The environment
# --------------------------------------------------------------------------------------------
def find_mdp(env: Any) -> TabularMDP | None:
    """The exact model of one of our environments (``env.mdp``), or None."""
    if isinstance(env, TabularMDP):
        raise TypeError(
            "env must be an environment with reset() and step(), got a TabularMDP: pass the"
            " world itself (e.g. aima_4x3()), or rlnotes.envs.TabularEnv(mdp)"
        )
    return tabular_mdp.find_mdp(env)


def time_limit(env: Any) -> int | None:
    """The env's own episode time limit (``max_steps`` or Gymnasium's spec), if any."""
    for obj in (env, getattr(env, "unwrapped", None)):
        ms = getattr(obj, "max_steps", None)
        if isinstance(ms, int) and not isinstance(ms, bool) and ms >= 1:
            return ms
    ms = getattr(getattr(env, "spec", None), "max_episode_steps", None)
    return ms if isinstance(ms, int) and ms >= 1 else None


def env_tables(env: Any) -> tuple[TabularMDP | None, list, list, np.ndarray]:
    """``(mdp, states, actions, available)`` of a Gymnasium-style env with Discrete spaces."""
    mdp = find_mdp(env)
    if not (callable(getattr(env, "reset", None)) and callable(getattr(env, "step", None))):
        raise TypeError(f"env must have reset() and step(), got {type(env).__name__}")
    if mdp is not None:
        return mdp, list(mdp.states), list(mdp.actions), mdp.available
    n_s = getattr(getattr(env, "observation_space", None), "n", None)
    n_a = getattr(getattr(env, "action_space", None), "n", None)
    if n_s is None or n_a is None:
        raise TypeError(
            "env must have Discrete observation and action spaces (a tabular world),"
            f" got {getattr(env, 'observation_space', None)} and"
            f" {getattr(env, 'action_space', None)}"
        )
    return None, list(range(int(n_s))), list(range(int(n_a))), np.ones((int(n_s), int(n_a)), bool)


# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------
def alpha_rule(alpha: Any, name: str = "alpha") -> Callable[[int], float]:
    """``alpha(N)``: a constant, or a function of the visit count checked at every call."""
    if alpha is None:
        raise ValueError(f"{name} is required: a number in (0, 1] or a function of N(s, a)")
    if not callable(alpha):
        value = check_alpha(alpha, name)
        return lambda n: value
    if isinstance(alpha, VisitCountAlpha):  # in (0, 1] for every N >= 1 by construction
        return alpha

    def checked(n: int) -> float:
        n = int(n)
        return check_alpha(alpha(n), f"{name}(N={n})")

    return checked


def epsilon_table(epsilon: Any, episodes: int, k: float | None, name: str = "epsilon"):
    """Epsilon of every episode, from a number or a function of the episode number."""
    if epsilon is None:
        if k is None:
            raise ValueError(f"{name} is required: a number in [0, 1] or a function of the episode")
        epsilon = 0.0
    if callable(epsilon):
        return np.array([check_epsilon(epsilon(e), f"{name}({e})") for e in range(episodes)])
    return np.full(episodes, check_epsilon(epsilon, name))


def check_k(k: Any, name: str = "exploration") -> float | None:
    if k is None:
        return None
    k = check_real(name, k)
    if k < 0:
        raise ValueError(f"{name} must be >= 0 (k of f(u, n) = u + k/n), got {k}")
    return k


def check_options(env: Any, options: Mapping) -> tuple[int, int | None]:
    """Refuse unknown options; return ``(max_steps, record_every)``: the episode step bound
    (the option, at most the env's own time limit, else :data:`DEFAULT_MAX_STEPS`) and the
    interval of the ``Q`` snapshots."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise TypeError(f"unknown option {unknown[0]!r}; the options are {', '.join(OPTIONS)}")
    ms, rec = options.get("max_steps"), options.get("record_Q_every")
    limit = time_limit(env) or DEFAULT_MAX_STEPS
    max_steps = limit if ms is None else min(check_int("max_steps", ms, 1), limit)
    return max_steps, None if rec is None else check_int("record_Q_every", rec, 1)


class ControlParams:
    """The checked parameters of one run (see :func:`rlnotes.control.q_learning`): ``alpha(N)``
    the step size of the N-th update of a pair, ``epsilon(episode)``, ``k`` the bonus of the
    exploration function (None without one), ``seed`` the env's seed (the first draw of
    ``rng``), ``given`` the parameters as given."""

    def __init__(self, env, episodes, alpha, gamma, epsilon, rng, options: Mapping) -> None:
        self.max_steps, self.record_every = check_options(env, options)
        self.mdp, self.states, self.actions, self.available = env_tables(env)
        self.episodes = check_int("episodes", episodes, 1)
        self.k = check_k(options.get("exploration"))
        eps = epsilon_table(epsilon, self.episodes, self.k)
        self.epsilon: Callable[[int], float] = lambda e: eps[e]
        self.rng = as_streams(rng, 1)[0]
        self.alpha = alpha_rule(alpha)
        self.gamma = check_gamma(gamma)
        self.trace = bool(options.get("trace", False))
        self.Q0 = initial_q(options.get("Q0", 0.0), self.available)
        self.seed = int(self.rng.integers(2**63))
        self.given = {"alpha": alpha, "gamma": gamma, "epsilon": epsilon, **options}


def start_run(method, env, episodes, alpha, gamma, epsilon, rng, options):
    """``(p, Q, N, log)`` of one run: the checked parameters, ``Q = Q0``, ``N = 0`` and the
    :class:`Recorder` of ``method``."""
    p = ControlParams(env, episodes, alpha, gamma, epsilon, rng, options)
    return p, p.Q0.copy(), np.zeros(p.Q0.shape, np.int64), Recorder(method, p)


# --------------------------------------------------------------------------------------------
# The record of a run, and the result
# --------------------------------------------------------------------------------------------
class Recorder:
    """Collects what a run returns: the return and length of every episode, the snapshots
    of ``Q`` and, with ``trace=True``, every update."""

    def __init__(self, method: str, p: ControlParams) -> None:
        self.method, self.p = method, p
        self.ret, self.returns, self.lengths, self.truncated = 0.0, [], [], []
        self.snaps = None if p.record_every is None else [p.Q0.copy()]
        self.trace: list[Update] | None = [] if p.trace else None

    def update(self, s, a, r, s2, old, sample, new) -> None:
        self.ret += r
        if self.trace is not None:
            p = self.p
            self.trace.append(
                Update(p.states[s], p.actions[a], float(r), p.states[s2], old, sample, new)
            )

    def end_episode(self, Q: np.ndarray, length: int, terminated: bool) -> None:
        self.returns.append(self.ret)
        self.lengths.append(length)
        self.truncated.append(not terminated)
        self.ret = 0.0
        if self.snaps is not None and len(self.returns) % self.p.record_every == 0:
            self.snaps.append(Q.copy())

    def result(self, Q: np.ndarray, N: np.ndarray) -> ControlResult:
        returns, lengths = np.array(self.returns, dtype=float), np.array(self.lengths, np.int64)
        truncated = np.array(self.truncated, dtype=bool)
        snaps = None if self.snaps is None else np.stack(self.snaps)
        return control_result(
            self.method, self.p, Q, N, returns, lengths, truncated, 1, snaps, self.trace
        )


def control_result(
    method, p, Q, N, returns, lengths, truncated, runs, snaps, trace=None
) -> ControlResult:
    """The :class:`ControlResult` of ``runs`` runs of ``method`` with the checked parameters
    ``p`` (a :class:`ControlParams`, or the fast twin's ``_Batch``)."""
    every = p.record_every
    return ControlResult(
        method,
        list(p.states),
        list(p.actions),
        p.available,
        Q,
        N,
        returns,
        lengths,
        truncated,
        {**p.given, "episodes": p.episodes, "runs": runs, "max_steps": p.max_steps},
        p.mdp,
        snaps,
        None if every is None else np.arange(0, p.episodes + 1, every),
        trace,
    )


@dataclass(repr=False)
class ControlResult(QViews):
    """What :func:`~rlnotes.control.q_learning` and :func:`~rlnotes.control.sarsa` return.

    One run: ``Q`` and ``visits`` (the counts ``N(s, a)``) are ``(S, A)`` (``-inf`` where an
    action is unavailable), ``returns``, ``lengths`` and ``truncated`` are ``(episodes,)``.
    ``runs > 1`` puts a leading ``runs`` axis on each. ``policy[s]`` is the greedy action of
    ``Q`` (of ``Q_mean`` for many runs; the first of tied actions, all of them in ``ties``),
    ``values[s] = max_a Q(s, a)`` (``V`` the same as an array), ``q_table[(s, a)]`` every
    available pair. ``Q_snapshots`` (with
    ``record_Q_every``) and ``trace`` (with ``trace=True``) are None unless asked for.
    In a cost world ``costs = -returns``: min over costs is max over rewards.
    """

    method: str
    states: list
    actions: list
    available: np.ndarray
    Q: np.ndarray
    visits: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray
    truncated: np.ndarray
    params: dict
    mdp: TabularMDP | None = None
    Q_snapshots: np.ndarray | None = None
    snapshot_episodes: np.ndarray | None = None
    trace: list | None = None

    @property
    def runs(self) -> int:
        return 1 if self.Q.ndim == 2 else self.Q.shape[0]

    @property
    def episodes(self) -> int:
        return self.returns.shape[-1]

    @property
    def convention(self) -> str:
        return "reward" if self.mdp is None else self.mdp.convention

    @property
    def Q_mean(self) -> np.ndarray:
        """``(S, A)``: ``Q`` averaged over the runs (``Q`` itself for one run)."""
        return self.Q if self.Q.ndim == 2 else self.Q.mean(axis=0)

    @property
    def mean_returns(self) -> np.ndarray:
        """``(episodes,)``: the return of each episode averaged over the runs."""
        return self.returns if self.returns.ndim == 1 else self.returns.mean(axis=0)

    @property
    def costs(self) -> np.ndarray | None:
        """``-returns`` in a cost world (cost per episode, to be minimised), else None."""
        return -self.returns if self.convention == "cost" else None

    @property
    def V(self) -> np.ndarray:
        """``(S,)`` or ``(runs, S)``: ``max_a Q(s, a)`` (0 where no action is available)."""
        return max_q(self.Q, self.available)

    def _table(self) -> np.ndarray:  # policy, ties, values, q_table (QViews) read the mean
        return self.Q_mean

    def __repr__(self) -> str:
        world = self.mdp.name if self.mdp is not None and self.mdp.name else "env"
        tail = max(1, self.episodes // 10)
        sign = -1 if self.convention == "cost" else 1
        word = "cost" if sign < 0 else "return"
        last = sign * self.returns[..., -tail:].mean()
        return (
            f"ControlResult({self.method} on {world}, runs={self.runs}, episodes={self.episodes},"
            f" mean {word} of the last {tail} episodes {last:.4g})"
        )
