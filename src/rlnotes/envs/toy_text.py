"""Exact models of Gymnasium's toy-text environments (FrozenLake-v1, CliffWalking-v1, Taxi-v4).

They expose their dynamics as ``env.unwrapped.P``; :func:`mdp_from_gymnasium` turns that into a
:class:`~rlnotes.mdp.TabularMDP`, so the planners and the batched learners run on them.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from numbers import Integral
from typing import Any

import numpy as np

from .. import _successors
from ..mdp import TabularMDP

_GYM_ACTIONS = {
    "FrozenLakeEnv": ["left", "down", "right", "up"],
    "CliffWalkingEnv": ["up", "right", "down", "left"],
    "TaxiEnv": ["south", "north", "east", "west", "pickup", "dropoff"],
}


def _gym_entries(table: Mapping) -> list[tuple[int, int, float, int, float, bool]]:
    out = []
    for s, row in table.items():
        for a, outcomes in row.items():
            for p, s2, r, done in outcomes:
                if p > 0:
                    out.append((int(s), int(a), float(p), int(s2), float(r), bool(done)))
    if not out:
        raise ValueError("env.unwrapped.P holds no transitions")
    return out


def _gym_terminals(src, dst, done, S) -> tuple[np.ndarray, np.ndarray]:
    """``(terminal, mixed)`` over the gym states. A state is terminal when every transition
    into it (from a non-terminal state) has ``done=True``; *mixed* when it is entered both ways
    (it then gets a terminal copy for the ``done`` entries). Iterated to a fixed point because
    transitions out of terminal states do not count."""
    terminal = np.zeros(S, bool)
    for _ in range(S + 1):
        live = ~terminal[src]
        into_done = np.bincount(dst[live & done], minlength=S) > 0
        into_live = np.bincount(dst[live & ~done], minlength=S) > 0
        new = into_done & ~into_live
        if np.array_equal(new, terminal):
            break
        terminal = new
    return terminal, into_done & into_live


def mdp_from_gymnasium(env: Any, action_names: Sequence[Hashable] | None = None) -> TabularMDP:
    """The exact :class:`~rlnotes.mdp.TabularMDP` of a Gymnasium toy-text env (FrozenLake-v1,
    CliffWalking-v1, Taxi-v4, ...) from ``env.unwrapped.P``, ``{s: {a: [(p, s', r, done)]}}``.

    Gymnasium's ``done`` belongs to a *transition*; ours is a *state* property. A state entered
    only with ``done=True`` is terminal (FrozenLake's holes and goal, CliffWalking's goal);
    a state entered both ways (Taxi: the passenger-delivered states, reached by ``dropoff``
    with ``done=True`` and by moving back into them with ``done=False``) gets a terminal copy
    labelled ``("done", s')`` for its ``done`` entries, appended after the gym states, so state
    index = gym observation for every gym state. CliffWalking-v1's cliff is not terminal
    (``-100`` and back to the start, ``done=False``), as in Sutton & Barto, Example 6.6; its
    cliff cells stay in the model as states that are never entered.
    Outcomes of one ``(s, a)`` landing in the same ``s'`` with the same reward are merged (with
    different rewards they stay apart; the dense ``mdp.R`` shows their weighted mean). The
    model is stored by successors: its size grows with the number of outcomes, not ``S^2``.
    Start distribution: ``initial_state_distrib`` when the env has it, else the state of
    ``env.reset(seed=0)``. Action labels: ``action_names``, Gymnasium's names for the three
    envs above (lower case), else the integers.
    """
    u = getattr(env, "unwrapped", env)
    table = getattr(u, "P", None)
    if not isinstance(table, Mapping):
        raise TypeError(f"{type(u).__name__} has no tabular model env.unwrapped.P")
    spaces = (getattr(env, "observation_space", None), getattr(env, "action_space", None))
    if not all(isinstance(getattr(sp, "n", None), Integral) for sp in spaces):
        raise TypeError("mdp_from_gymnasium needs Discrete observation and action spaces")
    S, A = int(env.observation_space.n), int(env.action_space.n)
    s, a, p, s2, r, done = map(np.array, zip(*_gym_entries(table)))
    terminal, mixed = _gym_terminals(s, s2, done, S)
    copies = np.flatnonzero(mixed)
    copy_of = np.full(S, -1)
    copy_of[copies] = S + np.arange(copies.size)
    n = S + copies.size
    keep = ~terminal[s]
    tgt = np.where(done & mixed[s2], copy_of[s2], s2)
    term = np.concatenate([terminal, np.ones(copies.size, bool)])
    t = np.flatnonzero(term)  # absorbing: every action stays, pays 0
    successors = _successors.from_transitions(
        n,
        A,
        np.concatenate([s[keep], np.repeat(t, A)]),
        np.concatenate([a[keep], np.tile(np.arange(A), t.size)]),
        np.concatenate([tgt[keep], np.repeat(t, A)]),
        np.concatenate([p[keep], np.ones(t.size * A)]),
        np.concatenate([r[keep], np.zeros(t.size * A)]),
    )
    start = _gym_start(env, u, n)
    names = action_names if action_names is not None else _GYM_ACTIONS.get(type(u).__name__)
    actions = list(names) if names is not None and len(names) == A else list(range(A))
    states = list(range(S)) + [("done", int(c)) for c in copies]
    spec = getattr(env, "spec", None)
    name = spec.id if spec is not None else type(u).__name__
    return TabularMDP(states, actions, terminal=term, start=start, name=name, successors=successors)


def _gym_start(env: Any, u: Any, n: int) -> np.ndarray:
    dist = getattr(u, "initial_state_distrib", None)
    start = np.zeros(n)
    if dist is not None:
        dist = np.asarray(dist, dtype=float).ravel()
        start[: dist.size] = dist / dist.sum()
    else:
        obs, _ = env.reset(seed=0)
        start[int(obs)] = 1.0
    return start
