"""The tabular MDP: states, actions, ``p(s' | s, a)`` and ``r(s, a, s')`` stored by successors.

A :class:`TabularMDP` keeps for every ``(s, a)`` its few possible next states
(:attr:`TabularMDP.successors`, three ``(S, A, K)`` arrays), so a 100 x 100 grid fits in a few
MB; the dense ``P[s, a, s']`` and ``R[s, a, s']`` are views built on demand for small worlds. A
cost world (deck 001) stores ``reward = -cost`` and has ``convention == "cost"``. The planners
are in :mod:`rlnotes.mdp`.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from functools import cached_property

import numpy as np

from . import _successors
from ._validate import bool_table, check_distribution

__all__ = ["TabularMDP", "as_mdp", "find_mdp"]

_ATOL = 1e-9


class TabularMDP:
    """A finite MDP with labelled states and actions.

    Parameters
    ----------
    states, actions:
        Labels (hashable). Grid cells are ``(x, y)`` tuples, other problems use names; the
        absorbing end state reached by ``exit`` is ``"x"`` as in the slides' ``D, exit, x, +10``.
    P:
        ``(S, A, S)`` array, ``P[s, a, s'] = p(s' | s, a)``; every row sums to 1 (within 1e-9).
    R:
        ``(S, A, S)`` array of finite rewards ``r(s, a, s')`` (``-cost`` for a cost world).
    successors:
        Instead of ``P`` and ``R`` (keyword only, for large worlds): ``(next, prob, reward)``,
        each ``(S, A, K)``, the ``K`` possible outcomes of every ``(s, a)`` (see
        :attr:`successors`); rows of ``prob`` sum to 1.
    terminal:
        ``(S,)`` bool, absorbing states: ``V(terminal) = 0`` and no action is available there.
    start:
        ``(S,)`` start distribution (default: uniform over non-terminal states).
    available:
        ``(S, A)`` bool, the legal actions of each state (default: all, none in terminals). An
        unavailable action's row must still be a distribution (a self-loop is customary).
    convention:
        ``"reward"`` (maximise) or ``"cost"`` (``R`` holds ``-cost``; shown as costs, min).
    """

    def __init__(
        self,
        states: Sequence[Hashable],
        actions: Sequence[Hashable],
        P: np.ndarray | None = None,
        R: np.ndarray | None = None,
        terminal: np.ndarray | Sequence[bool] | None = None,
        start: np.ndarray | Sequence[float] | None = None,
        available: np.ndarray | None = None,
        convention: str = "reward",
        name: str = "",
        *,
        successors: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    ) -> None:
        self.states = list(states)
        self.actions = list(actions)
        S, A = len(self.states), len(self.actions)
        if S == 0 or A == 0:
            raise ValueError(f"states and actions must be non-empty, got {S} states, {A} actions")
        for what, labels in (("states", self.states), ("actions", self.actions)):
            if len(set(labels)) != len(labels):
                raise ValueError(f"{what} must be distinct labels")
        self._next, self._prob, self._reward = self._tables(P, R, successors)
        sums = self._prob.sum(axis=2)
        bad = np.argwhere(np.abs(sums - 1.0) > _ATOL)
        if bad.size:
            s, a = bad[0]
            raise ValueError(
                f"P[{self.states[s]!r}, {self.actions[a]!r}, :] must sum to 1 (within 1e-9), "
                f"got {sums[s, a]:.12g}"
            )
        self.terminal = bool_table("terminal", terminal, (S,), False)
        self.available = bool_table("available", available, (S, A), True)
        self.available[self.terminal] = False
        if start is None:
            nt = ~self.terminal
            start = nt / nt.sum() if nt.any() else np.full(S, 1.0 / S)
        self.start = check_distribution("start", start, S, _ATOL)
        if convention not in ("reward", "cost"):
            raise ValueError(f"convention must be 'reward' or 'cost', got {convention!r}")
        self.convention = convention
        self.name = name
        for arr in (*self.successors, self.terminal, self.available, self.start):
            arr.setflags(write=False)  # the model is fixed: cached dense views stay valid
        self._sidx = {s: i for i, s in enumerate(self.states)}
        self._aidx = {a: i for i, a in enumerate(self.actions)}

    # -- lookups -----------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return len(self.states)

    @property
    def n_actions(self) -> int:
        return len(self.actions)

    def index(self, state: Hashable) -> int:
        """Index of ``state`` in :attr:`states`."""
        try:
            return self._sidx[state]
        except (KeyError, TypeError):
            raise KeyError(f"unknown state {state!r}; states are {self.states}") from None

    def action_index(self, action: Hashable) -> int:
        """Index of ``action`` in :attr:`actions`."""
        try:
            return self._aidx[action]
        except (KeyError, TypeError):
            raise KeyError(f"unknown action {action!r}; actions are {self.actions}") from None

    def actions_in(self, state: Hashable) -> list:
        """The legal actions of ``state`` (empty for a terminal state)."""
        return [a for a, ok in zip(self.actions, self.available[self.index(state)]) if ok]

    def table(self, values: np.ndarray | Sequence[float]) -> dict:
        """``{state: value}`` for an ``(S,)`` array of values."""
        v = np.asarray(values, dtype=float)
        if v.shape != (self.n_states,):
            raise ValueError(f"values must have shape ({self.n_states},), got {v.shape}")
        return {s: float(x) for s, x in zip(self.states, v)}

    def _tables(self, P, R, successors) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Check the model as given (dense ``P`` and ``R``, or ``successors``); store it by
        successors in the canonical layout (``_successors.py``)."""
        S, A = len(self.states), len(self.actions)
        if successors is not None:
            if P is not None or R is not None:
                raise ValueError("give either P and R, or successors, not both")
            return _successors.from_tables(*_successors.check_tables(successors, S, A))
        if P is None or R is None:
            raise ValueError("give the model: P and R, each of shape (S, A, S), or successors")
        P, R = np.asarray(P, dtype=float), np.asarray(R, dtype=float)
        for nm, arr in (("P", P), ("R", R)):
            if arr.shape != (S, A, S):
                raise ValueError(f"{nm} must have shape (S, A, S) = {(S, A, S)}, got {arr.shape}")
        if not np.all(np.isfinite(P)) or np.any(P < 0):
            raise ValueError("P must have finite entries >= 0")
        if not np.all(np.isfinite(R)):
            raise ValueError("R must be finite")
        return _successors.from_dense(P, R)

    @property
    def successors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(next, prob, reward)``, each ``(S, A, K)``: the model as stored. ``next[s, a, k]``
        is a state index ``s'``, ``prob[s, a, k] = p(s'|s, a)``, ``reward[s, a, k] =
        r(s, a, s')``; real outcomes first (by ascending ``s'``), then padding with
        probability 0. A backup costs ``O(S A K)`` instead of ``O(S A S)``: a grid has
        ``K <= 3`` whatever its size. Read-only."""
        return self._next, self._prob, self._reward

    @property
    def P(self) -> np.ndarray:
        """``(S, A, S)``: ``P[s, a, s'] = p(s'|s, a)``, a dense read-only view built on first
        use. A world too large for it raises a ``ValueError`` saying how large (use
        :attr:`successors`)."""
        return self._dense[0]

    @property
    def R(self) -> np.ndarray:
        """``(S, A, S)``: ``R[s, a, s'] = r(s, a, s')`` (0 where ``p(s'|s, a) = 0``), dense
        and read-only like :attr:`P`. Where one ``s'`` is reached with two rewards, their
        probability-weighted mean."""
        return self._dense[1]

    @cached_property
    def _dense(self) -> tuple[np.ndarray, np.ndarray]:
        P, R = _successors.to_dense(*self.successors)
        P.setflags(write=False)
        R.setflags(write=False)
        return P, R

    @property
    def expected_reward(self) -> np.ndarray:
        """``(S, A)``: ``sum_s' p(s'|s,a) r(s,a,s')``."""
        return np.einsum("ijk,ijk->ij", self._prob, self._reward)

    # -- the cost view -----------------------------------------------------------------------
    @property
    def is_cost(self) -> bool:
        return self.convention == "cost"

    def to_display(self, values: np.ndarray) -> np.ndarray:
        """Values as shown to a student: costs (``-values``) for a cost world, else unchanged."""
        v = np.asarray(values, dtype=float)
        return -v if self.is_cost else v

    @property
    def value_word(self) -> str:
        """``"cost (min)"`` or ``"value (max)"``: what printed numbers mean."""
        return "cost (min)" if self.is_cost else "value (max)"

    def __repr__(self) -> str:
        nm = f" {self.name!r}" if self.name else ""
        return (
            f"TabularMDP{nm}({self.n_states} states, {self.n_actions} actions, "
            f"{int(self.terminal.sum())} terminal, convention={self.convention!r})"
        )


def find_mdp(env: object) -> TabularMDP | None:
    """The exact model ``.mdp`` of one of our environments (also through Gymnasium
    wrappers), or None (a plain Gymnasium env)."""
    for obj in (env, getattr(env, "unwrapped", None)):
        model = getattr(obj, "mdp", None)
        if isinstance(model, TabularMDP):
            return model
    return None


def as_mdp(mdp_or_env: object, name: str = "mdp") -> TabularMDP:
    """The :class:`TabularMDP` itself, or the exact model ``.mdp`` of one of our environments
    (also through Gymnasium wrappers), so every planner takes ``aima_4x3()`` as well as
    ``aima_4x3().mdp``."""
    if isinstance(mdp_or_env, TabularMDP):
        return mdp_or_env
    model = find_mdp(mdp_or_env)
    if model is not None:
        return model
    raise TypeError(
        f"{name} must be a TabularMDP or an environment that has one as .mdp (e.g. aima_4x3() "
        f"or aima_4x3().mdp), got {type(mdp_or_env).__name__}"
    )
