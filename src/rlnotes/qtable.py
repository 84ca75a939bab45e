"""Tables of action values ``Q[s, a]``: the one home of max, greedy-with-ties and ``Q0``.

An ``(S, A)`` table holds ``-inf`` where an action is not available in a state (the exit cell
of a grid has only ``exit``; the absorbing end state has none). Every planner and learner reads
its tables through these few functions, so "max over the legal actions" and "the tied best
actions" mean the same thing everywhere.
"""

from __future__ import annotations

from collections.abc import Mapping
from numbers import Real
from typing import TYPE_CHECKING, Any

import numpy as np

from ._validate import check_real

if TYPE_CHECKING:
    from .tabular_mdp import TabularMDP

__all__ = [
    "greedy_actions",
    "greedy_mask",
    "initial_q",
    "initial_values",
    "max_q",
    "max_q_error",
    "policy_of",
    "QViews",
]


def max_q(Q: np.ndarray, available: np.ndarray | None = None) -> np.ndarray:
    """``max_a Q(s, a)`` over the available actions of every state; 0 where none is available
    (a terminal state: ``V(terminal) = 0``). ``Q`` is ``(S, A)`` or ``(..., S, A)``."""
    Q = np.asarray(Q, dtype=float)
    legal = ~np.isneginf(Q) if available is None else np.broadcast_to(available, Q.shape)
    best = np.where(legal, Q, -np.inf).max(axis=-1, initial=-np.inf)
    return np.where(legal.any(axis=-1), best, 0.0)


def max_q_error(mdp: TabularMDP, Q: np.ndarray, Q_star: np.ndarray) -> tuple[float, tuple]:
    """How far a learned table is from the optimal one: ``(max |Q - Q*|, (state, action) where
    it is)`` over the legal actions of the non-terminal states (``-inf`` entries are not
    compared)."""
    legal = mdp.available & ~mdp.terminal[:, None]
    diff = np.zeros(legal.shape)
    diff[legal] = np.abs(np.asarray(Q, dtype=float)[legal] - np.asarray(Q_star, dtype=float)[legal])
    i, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
    return float(diff[i, j]), (mdp.states[i], mdp.actions[j])


def greedy_actions(q: np.ndarray, atol: float = 0.0) -> np.ndarray:
    """Indices of the actions tied at ``max_a q[a]`` in one row (``-inf`` = unavailable).

    ``atol=0`` (the learners' action choice) keeps exact ties only; the planners pass a small
    relative tolerance so that ``0.6561`` and ``0.6561000000001`` count as a tie.
    """
    q = np.asarray(q, dtype=float)
    best = q.max()
    tol = atol * max(1.0, abs(best)) if atol else 0.0
    return ((q > -np.inf) & (q >= best - tol)).nonzero()[0]


def greedy_mask(Q: np.ndarray, available: np.ndarray, atol: float = 1e-9) -> np.ndarray:
    """``(S, A)`` bool: the available actions tied at ``max_a Q(s, a)`` (relative ``atol``)."""
    best = max_q(Q, available)
    tol = atol * np.maximum(1.0, np.abs(best))
    return available & (np.abs(Q - best[:, None]) <= tol[:, None])


def policy_of(Q: np.ndarray, available: np.ndarray, states: list, actions: list, atol=1e-9):
    """``(policy, ties)`` of a table: ``policy[s]`` the first of the tied best actions (in the
    order of ``actions``) or ``None`` where no action is available; ``ties[s]`` all of them."""
    tied = greedy_mask(Q, available, atol)
    ties = {s: tuple(a for a, t in zip(actions, tied[i]) if t) for i, s in enumerate(states)}
    return {s: (t[0] if t else None) for s, t in ties.items()}, ties


def initial_q(Q0: Any, available: np.ndarray) -> np.ndarray:
    """The starting table: ``Q0`` (a number or an ``(S, A)`` array) on the available pairs,
    ``-inf`` elsewhere."""
    if isinstance(Q0, Real | np.number) and not isinstance(Q0, bool | np.bool_):
        q = np.full(available.shape, check_real("Q0", float(Q0)))
    else:
        q = np.array(Q0, dtype=float)
        if q.shape != available.shape:
            raise ValueError(
                f"Q0 must be a number or an (S, A) = {available.shape} array, got shape {q.shape}"
            )
    if not np.all(np.isfinite(q[available])):
        raise ValueError("Q0 must be finite on the available actions")
    return np.where(available, q, -np.inf)


def initial_values(V0: Any, name: str = "V0") -> tuple[dict, float]:
    """``(values, default)`` of the evaluation learners' ``V0``: a dict of starting values (every
    other state starts at 0), one number for every state, or None (all 0)."""
    if V0 is None:
        return {}, 0.0
    if isinstance(V0, Mapping):
        return {k: check_real(f"{name}[{k!r}]", v) for k, v in V0.items()}, 0.0
    return {}, check_real(name, V0)


class QViews:
    """``policy``, ``ties``, ``values`` and ``q_table`` of a result with ``Q``, ``available``,
    ``states`` and ``actions`` (a result of many runs overrides ``_table`` with their mean)."""

    def _table(self) -> np.ndarray:
        return self.Q

    @property
    def policy(self) -> dict:
        """``{state: greedy action}`` (the first of tied ones; None where none is available)."""
        return policy_of(self._table(), self.available, self.states, self.actions)[0]

    @property
    def ties(self) -> dict:
        """``{state: tuple of the tied best actions}``."""
        return policy_of(self._table(), self.available, self.states, self.actions)[1]

    @property
    def values(self) -> dict:
        """``{state: max_a Q(s, a)}`` (0 for terminal states and states without actions)."""
        return {s: float(v) for s, v in zip(self.states, max_q(self._table(), self.available))}

    @property
    def q_table(self) -> dict:
        """``{(state, action): Q}`` over the available pairs."""
        Q, pairs = self._table(), np.argwhere(self.available)
        return {(self.states[i], self.actions[j]): float(Q[i, j]) for i, j in pairs}
