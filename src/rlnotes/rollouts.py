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
Chooser = Callable[[Hashable, int], int]  # (state, state index) -> action index


def _is_mdp(obj: Any) -> bool:
    return all(hasattr(obj, n) for n in ("P", "R", "terminal", "start", "states", "actions"))


def _chooser(
    policy: Policy, actions: list | None, rng: np.random.Generator, available=None
) -> Chooser:
    """Turn a policy (callable, dict or (S, A) array) into ``choose(state, s_idx) -> a_idx``."""
    if isinstance(policy, np.ndarray):
        pi = np.asarray(policy, dtype=float)
        if pi.ndim != 2 or (actions is not None and pi.shape[1] != len(actions)):
            raise ValueError(f"policy array must have shape (S, A), got {pi.shape}")
        if np.any(pi < 0) or not np.all(np.isfinite(pi)):
            raise ValueError("policy probabilities must be finite and >= 0")
        cdf = np.cumsum(pi, axis=1)
    elif not (isinstance(policy, Mapping) or callable(policy)):
        raise TypeError(
            "policy must be a callable state -> action, a dict {state: action} or an "
            f"(S, A) probability array, got {type(policy).__name__}"
        )
    aidx = None if actions is None else {a: i for i, a in enumerate(actions)}

    def sample_row(state: Hashable, s_idx: int) -> int:
        if not 0 <= s_idx < len(cdf):
            raise ValueError(f"state index {s_idx} outside the policy array")
        row = cdf[s_idx]
        if abs(row[-1] - 1.0) > 1e-9:
            raise ValueError(f"policy row for state {state!r} must sum to 1, got {row[-1]:g}")
        return int(min(np.searchsorted(row, rng.random() * row[-1], "right"), len(row) - 1))

    def label_index(state: Hashable) -> int:
        if isinstance(policy, Mapping):
            try:
                a = policy[state]
            except (KeyError, TypeError):
                raise ValueError(f"policy has no action for state {state!r}") from None
        else:
            a = policy(state)
        if isinstance(a, list | tuple) and (aidx is None or a not in aidx):
            if not a:
                raise ValueError(f"policy gives no action for state {state!r}")
            a = a[int(rng.integers(len(a)))]  # tied best actions: uniform choice
        if aidx is None:
            return int(a)
        try:
            return aidx[a]
        except (KeyError, TypeError):
            raise ValueError(f"policy returned unknown action {a!r}; actions: {actions}") from None

    def choose(state: Hashable, s_idx: int) -> int:
        j = sample_row(state, s_idx) if isinstance(policy, np.ndarray) else label_index(state)
        if available is not None and not available[s_idx, j]:
            raise ValueError(f"policy action {actions[j]!r} is not available in state {state!r}")
        return j

    return choose


def _rollout_mdp(mdp: Any, choose: Chooser, rng: np.random.Generator, max_steps: int) -> Episode:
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


def _rollout_env(env: Any, choose: Chooser, rng: np.random.Generator, max_steps: int) -> Episode:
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
        if terminated or truncated:
            ep.truncated = not terminated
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
        mdp, run = env, _rollout_mdp
    elif hasattr(env, "reset") and hasattr(env, "step"):
        mdp, run = find_mdp(env), _rollout_env
    else:
        raise TypeError(f"env must be a gymnasium.Env or a TabularMDP, got {type(env).__name__}")
    actions = None if mdp is None else list(mdp.actions)
    return run(env, _chooser(policy, actions, rng, getattr(mdp, "available", None)), rng, max_steps)


def rollouts(
    env: Any, policy: Policy, n: int, rng: RngLike = None, max_steps: int = 1000
) -> list[Episode]:
    """``n`` episodes of :func:`rollout` drawn with one generator (deterministic for a seed)."""
    n = check_int("n", n, 1)
    rng = as_rng(rng)
    return [rollout(env, policy, rng, max_steps) for _ in range(n)]
