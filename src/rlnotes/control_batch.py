"""Off-policy Q-learning from a fixed batch of transitions (deck 001: "Can learn from any data!").

``Q(s, a) <- Q(s, a) + alpha (r + gamma max_a' Q(s', a') - Q(s, a))`` swept over the batch;
terminal transitions target ``r`` alone.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from ._learner import alpha_rule
from ._validate import bool_table, check_gamma, check_int, check_real
from .qtable import QViews, initial_q

__all__ = ["BatchQResult", "q_learning_from_batch"]


@dataclass
class BatchQResult(QViews):
    """What :func:`q_learning_from_batch` returns: ``Q`` ``(S, A)`` (``-inf`` where an action is
    unavailable), ``visits`` the updates per pair, the labels, and the ``terminal`` mask."""

    states: list
    actions: list
    Q: np.ndarray
    visits: np.ndarray
    available: np.ndarray
    terminal: np.ndarray
    sweeps: int
    n_transitions: int

    def __repr__(self) -> str:
        return (
            f"BatchQResult({len(self.states)} states, {len(self.actions)} actions, "
            f"{self.n_transitions} transitions x {self.sweeps} sweeps)"
        )


def _flatten(data: Any) -> list[tuple]:
    """``(s, a, s_next, r, done)`` tuples from Transitions, 4-/5-tuples or episodes of them."""
    if isinstance(data, str):
        from .experience import parse_episodes

        data = parse_episodes(data)
    out: list[tuple] = []

    def add(x: Any) -> None:
        if hasattr(x, "s_next"):
            out.append((x.s, x.a, x.s_next, check_real("r", x.r), bool(getattr(x, "done", False))))
        elif isinstance(x, tuple) and len(x) in (4, 5) and isinstance(x[3], Real):
            done = bool(x[4]) if len(x) == 5 else False
            out.append((x[0], x[1], x[2], check_real("r", x[3]), done))
        elif isinstance(x, Iterable) and not isinstance(x, str | bytes):
            for y in x:
                add(y)
        else:
            raise TypeError(
                f"expected a Transition, a tuple (s, a, s_next, r) or an episode, got {x!r}"
            )

    add(data)
    if not out:
        raise ValueError("transitions must hold at least one transition")
    return out


def q_learning_from_batch(
    transitions: Any,
    alpha: float | Callable,
    gamma: float,
    sweeps: int = 1,
    states: Sequence[Hashable] | None = None,
    actions: Sequence[Hashable] | None = None,
    Q0: float | np.ndarray = 0.0,
    terminal_states: Sequence[Hashable] = ("x",),
    available: np.ndarray | None = None,
) -> BatchQResult:
    """Off-policy Q-learning from a fixed batch (deck 001 "Q-learning: learning off-policy. For
    every (s_t, a_t, c_t, s_{t+1}): can learn from any data!").

    ``sweeps`` passes over the data in order; for each ``(s, a, s', r)``:
    ``Q(s, a) <- Q(s, a) + alpha (r + gamma max_a' Q(s', a') - Q(s, a))``, with target ``r``
    alone when ``s'`` is terminal (in ``terminal_states`` or the transition's ``done``). The
    cost form (``c`` and ``min``) is this with ``r = -c``.

    ``transitions``: :class:`~rlnotes.experience.Transition` objects (or anything with
    ``s, a, s_next, r`` attributes), ``(s, a, s_next, r)`` tuples, episodes (lists) of them, or
    the slides' text. ``alpha``: a number in (0, 1] or a schedule of ``N(s, a)``
    (:func:`visit_count_alpha`). ``states`` / ``actions``: label order (default: order of first
    appearance). ``available`` ``(S, A)`` bool: the legal actions (default: the pairs that occur
    in the data); ``max_a'`` runs over them, and a state without any has value 0.
    """
    data = _flatten(transitions)
    alpha_of = alpha_rule(alpha)
    gamma = check_gamma(gamma)
    sweeps = check_int("sweeps", sweeps, 1)
    if states is None:  # the order of first appearance
        states = dict.fromkeys(x for t in data for x in (t[0], t[2]))
    actions = dict.fromkeys(t[1] for t in data) if actions is None else actions
    states, actions = list(states), list(actions)
    rows, terminal = _rows(data, states, actions, set(terminal_states))
    legal = _legal(rows, available, terminal, states, actions)
    Q = initial_q(Q0, legal)
    N = np.zeros(legal.shape, np.int64)
    _batch_sweeps(Q, N, legal, rows, alpha_of, gamma, sweeps)
    return BatchQResult(states, actions, Q, N, legal, terminal, sweeps, len(rows))


def _rows(data: list, states: list, actions: list, term_set: set) -> tuple[list, np.ndarray]:
    """``(rows, terminal)``: the transitions as ``(i, j, k, r, done)`` indices, and the (S,)
    terminal mask (in ``term_set``, or entered with ``done`` and never left)."""
    sidx = {s: i for i, s in enumerate(states)}
    aidx = {a: i for i, a in enumerate(actions)}
    try:
        rows = [
            (sidx[s], aidx[a], sidx[s2], r, done or s2 in term_set) for s, a, s2, r, done in data
        ]
    except KeyError as e:
        raise ValueError(f"transition label {e.args[0]!r} is not in states/actions") from None
    terminal = np.array([s in term_set for s in states])
    sources = {i for i, *_ in rows}
    for _, _, k, _, done in rows:
        terminal[k] |= done and k not in sources  # entered with done, never left: terminal
    return rows, terminal


def _legal(rows: list, available, terminal: np.ndarray, states: list, actions: list) -> np.ndarray:
    """``(S, A)`` bool: ``available`` (default: the pairs in the data), none in terminals;
    every transition must use a legal pair."""
    legal = bool_table("available", available, (len(states), len(actions)), False)
    if available is None:
        for i, j, *_ in rows:
            legal[i, j] = True
    legal[terminal] = False
    for i, j, *_ in rows:
        if not legal[i, j]:
            raise ValueError(
                f"transition from {states[i]!r} with action {actions[j]!r}: not available"
            )
    return legal


def _batch_sweeps(Q, N, legal, rows, alpha_of, gamma, sweeps) -> None:
    """The updates of the slide, one per transition and sweep (on Python lists, for speed).

    ``max_a' Q(s', a')`` is the max of the row: ``Q = -inf`` off the legal actions. ``alpha(N)``
    is looked up in a table of ``alpha(1) .. alpha(most)``, the schedule at every visit count a
    pair reaches (each computed once)."""
    q, n = Q.tolist(), N.tolist()
    ends = [not row.any() for row in legal]  # no legal action: sample = r
    most = sweeps * max(Counter((s, a) for s, a, *_ in rows).values())
    alpha_at = [0.0] + [alpha_of(k) for k in range(1, most + 1)]
    for _ in range(sweeps):
        for s, a, s2, r, done in rows:
            sample = r if done or ends[s2] else r + gamma * max(q[s2])
            n[s][a] += 1
            q[s][a] += alpha_at[n[s][a]] * (sample - q[s][a])
    Q[...] = q
    N[...] = n
