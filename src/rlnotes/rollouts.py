"""Rollouts: run a policy in an environment and record the episodes it produces.

:func:`rollout` follows a policy (a dict ``{state: action}``, ``{state: tuple of tied actions}``
chosen from uniformly, an ``(S, A)`` matrix of probabilities, or a function of the state) in one
of our environments or their ``TabularMDP``, or in any Gymnasium env with discrete
observations, and returns an :class:`~rlnotes.experience.Episode` of
:class:`~rlnotes.experience.Transition` (the slides' ``s, a, s', r``).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from typing import Any

import numpy as np

from ._validate import RngLike, as_rng, check_int
from .experience import Episode, Transition
from .tabular_mdp import find_mdp

__all__ = ["rollout", "rollouts"]


Policy = Callable[[Hashable], Hashable] | Mapping | np.ndarray


def _is_mdp(obj: Any) -> bool:
    return all(hasattr(obj, n) for n in ("P", "R", "terminal", "start", "states", "actions"))


class _Chooser:
    """Turn a policy (callable, dict or (S, A) array) into ``choose(state, s_idx) -> a_idx``."""

    def __init__(
        self,
        policy: Policy,
        actions: list | None,
        rng: np.random.Generator,
        available: np.ndarray | None = None,
    ) -> None:
        self.rng = rng
        self.actions = actions
        self.available = available
        self.aidx = None if actions is None else {a: i for i, a in enumerate(actions)}
        if isinstance(policy, np.ndarray):
            pi = np.asarray(policy, dtype=float)
            if pi.ndim != 2 or (actions is not None and pi.shape[1] != len(actions)):
                raise ValueError(f"policy array must have shape (S, A), got {pi.shape}")
            if np.any(pi < 0) or not np.all(np.isfinite(pi)):
                raise ValueError("policy probabilities must be finite and >= 0")
            self.cdf = np.cumsum(pi, axis=1)
            self.kind = "array"
        elif isinstance(policy, Mapping):
            self.kind = "dict"
        elif callable(policy):
            self.kind = "callable"
        else:
            raise TypeError(
                "policy must be a callable state -> action, a dict {state: action} or an "
                f"(S, A) probability array, got {type(policy).__name__}"
            )
        self.policy = policy

    def _index(self, a: Hashable) -> int:
        if self.aidx is None:
            return int(a)
        try:
            return self.aidx[a]
        except (KeyError, TypeError):
            raise ValueError(
                f"policy returned unknown action {a!r}; actions: {self.actions}"
            ) from None

    def __call__(self, state: Hashable, s_idx: int) -> int:
        j = self._choose(state, s_idx)
        if self.available is not None and not self.available[s_idx, j]:
            raise ValueError(
                f"policy action {self.actions[j]!r} is not available in state {state!r}"
            )
        return j

    def _choose(self, state: Hashable, s_idx: int) -> int:
        if self.kind == "array":
            if not 0 <= s_idx < len(self.cdf):
                raise ValueError(f"state index {s_idx} outside the policy array")
            row = self.cdf[s_idx]
            if abs(row[-1] - 1.0) > 1e-9:
                raise ValueError(f"policy row for state {state!r} must sum to 1, got {row[-1]:g}")
            return int(
                min(np.searchsorted(row, self.rng.random() * row[-1], "right"), len(row) - 1)
            )
        if self.kind == "dict":
            try:
                a = self.policy[state]
            except (KeyError, TypeError):
                raise ValueError(f"policy has no action for state {state!r}") from None
        else:
            a = self.policy(state)
        if isinstance(a, list | tuple) and (self.aidx is None or a not in self.aidx):
            if not a:
                raise ValueError(f"policy gives no action for state {state!r}")
            a = a[int(self.rng.integers(len(a)))]  # tied best actions: uniform choice
        return self._index(a)


def _rollout_mdp(mdp: Any, choose: _Chooser, rng: np.random.Generator, max_steps: int) -> Episode:
    """Start from ``mdp.start``, then ``s' ~ P[s, a]`` by inverse CDF (P's running sums made once an
    episode), until a terminal state."""
    S, states, actions = len(mdp.states), mdp.states, mdp.actions
    cdfs, terminal, R = np.cumsum(mdp.P, axis=-1), np.asarray(mdp.terminal).tolist(), mdp.R
    s = int(min(np.searchsorted(np.cumsum(mdp.start), rng.random(), "right"), S - 1))
    ep = Episode()
    for _ in range(max_steps):
        if terminal[s]:
            return ep
        a = choose(states[s], s)
        cdf = cdfs[s, a]
        s2 = int(min(cdf.searchsorted(rng.random() * cdf[-1], "right"), S - 1))
        ep.append(Transition(states[s], actions[a], states[s2], float(R[s, a, s2]), terminal[s2]))
        s = s2
    ep.truncated = not terminal[s]
    return ep


def _rollout_env(env: Any, choose: _Chooser, rng: np.random.Generator, max_steps: int) -> Episode:
    mdp = find_mdp(env)
    label = (lambda o: mdp.states[int(o)]) if mdp is not None else (lambda o: o)
    act = (lambda i: mdp.actions[i]) if mdp is not None else (lambda i: i)
    obs, _ = env.reset(seed=int(rng.integers(2**32)))
    ep = Episode()
    for _ in range(max_steps):
        s = label(obs)
        a = choose(s, int(obs) if isinstance(obs, int | np.integer) else -1)
        obs, r, terminated, truncated, _ = env.step(a)
        ep.append(Transition(s, act(a), label(obs), float(r), bool(terminated)))
        if terminated:
            return ep
        if truncated:
            ep.truncated = True
            return ep
    ep.truncated = True
    return ep


def rollout(env: Any, policy: Policy, rng: RngLike = None, max_steps: int = 1000) -> Episode:
    """Run ``policy`` for one episode and return its transitions.

    ``env`` is one of our environments (a ``gymnasium.Env`` with ``.mdp``: transitions use the
    MDP's state and action labels), any Gymnasium env with ``Discrete`` observations (raw
    observations and integer actions), or a ``TabularMDP`` itself (sampled directly: start from
    ``mdp.start``, ``s' ~ P[s, a]``).

    ``policy`` is a callable ``state -> action``, a dict ``{state: action}`` (a tuple of tied
    actions, as in ``value_iteration(...).policy``, is chosen from uniformly), or an ``(S, A)``
    array of action probabilities indexed by state index. Actions are labels when the env has
    an MDP, else integers.

    Stops when a terminal state is reached (last transition ``done=True``), or after
    ``max_steps`` steps or the env's own truncation: then ``episode.truncated`` is True.
    Deterministic for a given ``rng`` (the env is reset with a seed drawn from it).
    """
    rng = as_rng(rng)
    max_steps = check_int("max_steps", max_steps, 1)
    if _is_mdp(env) and not hasattr(env, "step"):
        choose = _Chooser(policy, list(env.actions), rng, getattr(env, "available", None))
        return _rollout_mdp(env, choose, rng, max_steps)
    if not (hasattr(env, "reset") and hasattr(env, "step")):
        raise TypeError(f"env must be a gymnasium.Env or a TabularMDP, got {type(env).__name__}")
    mdp = find_mdp(env)
    if mdp is None:
        return _rollout_env(env, _Chooser(policy, None, rng), rng, max_steps)
    choose = _Chooser(policy, list(mdp.actions), rng, getattr(mdp, "available", None))
    return _rollout_env(env, choose, rng, max_steps)


def rollouts(
    env: Any, policy: Policy, n: int, rng: RngLike = None, max_steps: int = 1000
) -> list[Episode]:
    """``n`` episodes of :func:`rollout` drawn with one generator (deterministic for a seed)."""
    n = check_int("n", n, 1)
    rng = as_rng(rng)
    return [rollout(env, policy, rng, max_steps) for _ in range(n)]
