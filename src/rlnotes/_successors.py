"""Successor tables: how a :class:`~rlnotes.mdp.TabularMDP` stores its model.

Each ``(s, a)`` has only a handful of possible next states (a grid cell at most 3, whatever the
size of the grid), so a model is three ``(S, A, K)`` arrays instead of two ``(S, A, S)`` ones:

    next[s, a, k]     a next-state index s'
    prob[s, a, k]     p(s' | s, a)
    reward[s, a, k]   r(s, a, s')

Memory grows as ``S A K``, not ``S^2 A``: a 100 x 100 grid needs 3.4 MB instead of 7.5 GB.
A row lists its real outcomes first (``prob > 0``, by ascending ``s'``), then padding
(``prob = 0``, ``reward = 0``, ``next = s``), so ``K`` is the largest number of outcomes of any
``(s, a)``. One ``s'`` appears twice in a row only when it is reached with two different
rewards (a noisy step beside a cliff); outcomes with the same ``s'`` and reward are merged.

Private helpers of ``mdp.py`` and ``envs/``; the public face is ``TabularMDP.successors``.
"""

from __future__ import annotations

import numpy as np

#: The largest dense ``(S, A, S)`` view (``mdp.P``, ``mdp.R``) or ``(S, S)`` system built on
#: demand, per array; a larger one is refused with a ValueError before it is allocated.
MAX_DENSE_BYTES = 256 * 2**20
#: The largest model (successor tables) built; larger is refused before allocating.
MAX_MODEL_BYTES = 2 * 2**30
#: Bytes per ``(s, a, k)`` entry: an index, a probability and a reward.
ENTRY_BYTES = 8 + 8 + 8


def size_text(n_bytes: float) -> str:
    """``"3.7 GB"``, ``"240 MB"``, ``"12 kB"``: a size for an error message."""
    for unit, scale in (("GB", 2**30), ("MB", 2**20), ("kB", 2**10)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{int(n_bytes)} bytes"


def check_size(what: str, n_bytes: float, limit: int, advice: str) -> None:
    """Raise ``ValueError`` when ``what`` would take more than ``limit`` bytes (say how many)."""
    if n_bytes > limit:
        raise ValueError(
            f"{what} would take {size_text(n_bytes)} (the limit is {size_text(limit)}); {advice}"
        )


def check_tables(successors, S: int, A: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(next, prob, reward)`` as arrays after checking shapes, indices and values."""
    nxt, prob, rew = (np.asarray(x) for x in successors)
    K = prob.shape[-1] if prob.ndim else 0
    for nm, arr in (("next", nxt), ("prob", prob), ("reward", rew)):
        if arr.shape != (S, A, K) or K == 0:
            raise ValueError(
                f"successors: {nm} must have shape (S, A, K) = {(S, A, K)}, got {arr.shape}"
            )
    if not np.issubdtype(nxt.dtype, np.integer) or nxt.min() < 0 or nxt.max() >= S:
        raise ValueError(f"successors: next must hold state indices in [0, {S - 1}]")
    prob, rew = prob.astype(float), rew.astype(float)
    if not np.all(np.isfinite(prob)) or np.any(prob < 0):
        raise ValueError("successors: prob must have finite entries >= 0")
    if not np.all(np.isfinite(rew)):
        raise ValueError("successors: reward must be finite")
    return nxt, prob, rew


def from_transitions(
    n_states: int,
    n_actions: int,
    s: np.ndarray,
    a: np.ndarray,
    s_next: np.ndarray,
    prob: np.ndarray,
    reward: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Successor tables from a flat list of outcomes ``(s, a, s', p, r)`` (indices, floats).

    Outcomes with ``p = 0`` are dropped; outcomes of one ``(s, a)`` with the same ``s'`` and
    ``r`` are merged, their probabilities added in the order given (as ``P[s, a, s'] += p``).
    """
    s, a, s_next = (np.asarray(x, dtype=np.intp).ravel() for x in (s, a, s_next))
    prob, reward = (np.asarray(x, dtype=float).ravel() for x in (prob, reward))
    keep = prob > 0
    s, a, s_next, prob, reward = (x[keep] for x in (s, a, s_next, prob, reward))
    order = np.lexsort((reward, s_next, a, s))  # stable: equal outcomes keep their order
    row = (s * n_actions + a)[order]
    s_next, prob, reward = s_next[order], prob[order], reward[order]
    new = np.ones(row.size, bool)
    new[1:] = (row[1:] != row[:-1]) | (s_next[1:] != s_next[:-1]) | (reward[1:] != reward[:-1])
    group = np.cumsum(new) - 1
    first = np.flatnonzero(new)
    merged = np.zeros(first.size)
    np.add.at(merged, group, prob)
    row, s_next, reward = row[first], s_next[first], reward[first]
    rank = np.arange(row.size) - np.searchsorted(row, row)  # row is sorted: k within its row
    K = int(rank.max()) + 1 if rank.size else 1
    check_size(
        f"successor tables of shape (S, A, K) = {(n_states, n_actions, K)}",
        n_states * n_actions * K * ENTRY_BYTES,
        MAX_MODEL_BYTES,
        "use a smaller world",
    )
    nxt = np.repeat(np.arange(n_states, dtype=np.intp), n_actions * K).reshape(-1, K)
    p_out, r_out = np.zeros((n_states * n_actions, K)), np.zeros((n_states * n_actions, K))
    nxt[row, rank], p_out[row, rank], r_out[row, rank] = s_next, merged, reward
    shape = (n_states, n_actions, K)
    return nxt.reshape(shape), p_out.reshape(shape), r_out.reshape(shape)


def from_dense(P: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Successor tables of dense ``(S, A, S)`` arrays (``R`` where ``P = 0`` is dropped)."""
    S, A, _ = P.shape
    i, j, k = np.nonzero(P > 0)
    return from_transitions(S, A, i, j, k, P[i, j, k], R[i, j, k])


def from_tables(
    next_: np.ndarray, prob: np.ndarray, reward: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Successor tables given in any order, with any padding, in the canonical layout."""
    if _canonical(next_, prob, reward):
        return next_.astype(np.intp, copy=False), prob, reward
    S, A, K = prob.shape
    i, j = np.divmod(np.arange(S * A * K) // K, A)
    return from_transitions(S, A, i, j, next_, prob, reward)


def _canonical(next_: np.ndarray, prob: np.ndarray, reward: np.ndarray) -> bool:
    """Already in the layout of the module docstring (as :func:`from_transitions` makes it)?"""
    real = prob > 0
    own = np.arange(prob.shape[0])[:, None, None]
    step = next_[..., 1:] - next_[..., :-1]
    rising = (step > 0) | ((step == 0) & (reward[..., 1:] > reward[..., :-1]))
    return bool(
        real[..., -1].any()  # no column of padding only
        and not (real[..., 1:] & ~real[..., :-1]).any()  # real outcomes first
        and (rising | ~real[..., 1:]).all()  # by ascending (s', r)
        and ((next_ == own) & (reward == 0) | real).all()  # padding: s' = s, r = 0
    )


def to_dense(
    next_: np.ndarray, prob: np.ndarray, reward: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The dense ``(P, R)``, each ``(S, A, S)``. Where one ``s'`` is reached with two rewards,
    ``R[s, a, s']`` is their probability-weighted mean (the expected reward is kept)."""
    S, A, _ = prob.shape
    check_size(
        f"a dense view (S, A, S) = {(S, A, S)} of this model (mdp.P or mdp.R)",
        S * A * S * 8,
        MAX_DENSE_BYTES,
        "a world this large is stored by successors only: use mdp.successors "
        "(next, prob, reward), each of shape (S, A, K)",
    )
    i, j, k = np.nonzero(prob > 0)
    at = (i, j, next_[i, j, k])
    P, R = np.zeros((S, A, S)), np.zeros((S, A, S))
    np.add.at(P, at, prob[i, j, k])
    R[at] = reward[i, j, k]
    count = np.zeros((S, A, S), np.intp)
    np.add.at(count, at, 1)
    twice = count > 1
    if twice.any():
        PR = np.zeros((S, A, S))
        np.add.at(PR, at, prob[i, j, k] * reward[i, j, k])
        R[twice] = PR[twice] / P[twice]
    return P, R


def expected_next(tables: tuple, pi: np.ndarray, V: np.ndarray) -> np.ndarray:
    """``sum_a pi(a|s) sum_s' p(s'|s,a) V(s')`` for every state ``s``."""
    nxt, prob, _ = tables
    return np.einsum("ij,ijk,ijk->i", pi, prob, V[nxt])


def transition_matrix(tables: tuple, pi: np.ndarray) -> np.ndarray:
    """The dense ``(S, S)`` matrix ``P_pi[s, s'] = sum_a pi(a|s) p(s'|s,a)`` (for an exact
    solve); a ValueError saying how large it would be when it does not fit."""
    nxt, prob, _ = tables
    S = nxt.shape[0]
    check_size(
        f"exact policy evaluation of {S} states solves a dense {S} x {S} system that",
        S * S * 8,
        MAX_DENSE_BYTES,
        "use policy_evaluation(..., method='iterative') or value_iteration",
    )
    P_pi = np.zeros((S, S))
    rows = np.broadcast_to(np.arange(S)[:, None, None], nxt.shape)
    np.add.at(P_pi, (rows, nxt), pi[:, :, None] * prob)
    return P_pi
