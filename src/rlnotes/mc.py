"""Direct (Monte-Carlo) evaluation of a fixed policy from complete episodes.

Deck 000, "Direct evaluation algorithm": for each episode ``S_0, A_0, R_1, ..., S_{T-1},
A_{T-1}, R_T``, set ``G <- 0`` and loop backwards ``t = T-1, ..., 0``:

    G <- R_{t+1} + gamma G
    (first-visit only: skip unless S_t does not appear in S_0, ..., S_{t-1})
    append G to Returns(S_t);  V(S_t) <- average(Returns(S_t))

With a constant step size (deck 001, "First Visit Monte Carlo") the average is replaced by
``V(S_t) <- V(S_t) + alpha (G - V(S_t))``.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ._validate import check_alpha, check_bool, check_gamma, check_real
from .experience import END_STATE, Episode, Transition, _fmt_label, _label_order, as_episodes
from .qtable import initial_values

__all__ = [
    "DECK_AE",
    "EpisodeArrays",
    "MCCurves",
    "MCQResult",
    "MCResult",
    "RN_TRIALS",
    "episode_arrays",
    "episode_returns",
    "mc_curves",
    "mc_evaluate",
    "mc_evaluate_q",
    "step_note",
    "trial_text",
]


@dataclass
class MCResult:
    """Result of :func:`mc_evaluate`.

    ``V`` ``{state: value}`` (states with at least one return, plus the keys of a dict ``V0``);
    ``N`` ``{state: number of returns used}`` (the slides' N; ``n_episodes`` is their M);
    ``returns`` ``{state: [G, ...]}`` in the order appended (backwards within an episode);
    ``history`` ``V`` after each episode; ``n_truncated`` episodes cut by a time limit (their
    returns are incomplete, hence biased).
    """

    V: dict
    N: dict
    returns: dict
    gamma: float
    first_visit: bool
    alpha: float | None
    n_episodes: int
    n_truncated: int
    history: list[dict] = field(repr=False, default_factory=list)


class MCQResult(MCResult):
    """Result of :func:`mc_evaluate_q`: as :class:`MCResult`, keyed by ``(s, a)``; ``Q`` is
    ``V`` under its own name (``{(s, a): value}``)."""

    @property
    def Q(self) -> dict:
        return self.V


def episode_returns(episode: Sequence[Transition], gamma: float) -> list[float]:
    """``[G_0, ..., G_{T-1}]`` by the backward loop ``G <- R_{t+1} + gamma G`` from ``G = 0``."""
    gamma = check_gamma(gamma)
    ep = as_episodes([list(episode)])[0]
    G, out = 0.0, []
    for t in reversed(ep):
        G = t.r + gamma * G
        out.append(G)
    return out[::-1]


def _checked_episodes(episodes, terminal) -> list[Episode]:
    eps = as_episodes(episodes, terminal)
    if not any(eps):
        raise ValueError("episodes must contain at least one transition, got none")
    return eps


def mc_evaluate(
    episodes,
    gamma: float,
    first_visit: bool = True,
    alpha: float | None = None,
    V0: Mapping | float | None = None,
    terminal: Sequence[Hashable] = (END_STATE,),
) -> MCResult:
    """Direct (Monte-Carlo) evaluation of the policy that generated ``episodes`` (deck 000
    "Direct evaluation"; S&B section 5.1, "First-visit MC prediction")::

        G <- 0;  for t = T-1, ..., 0:  G <- R_{t+1} + gamma G
            unless first-visit and S_t appears in S_0 .. S_{t-1}:
                append G to Returns(S_t);  V(S_t) <- average(Returns(S_t))

    ``alpha`` given: ``V(S_t) <- V(S_t) + alpha (G - V(S_t))`` instead of the average, from
    ``V0`` (a dict, or one number for every state; default 0). ``episodes``: a list of
    episodes, one episode, or the slides' text. ``gamma`` in [0, 1], ``alpha`` in (0, 1].
    """
    gamma, alpha, first_visit, eps = _mc_inputs(episodes, gamma, first_visit, alpha, terminal)
    V, default = initial_values(V0)
    returns, history = {}, []
    for episode in eps:
        first = {}  # the time of the first visit of each state in this episode
        for t, step in enumerate(episode):
            first.setdefault(step.s, t)
        G = 0.0
        for t in range(len(episode) - 1, -1, -1):
            G = episode[t].r + gamma * G
            s = episode[t].s
            if first_visit and first[s] != t:
                continue  # a later visit of s: first-visit MC skips it
            returns.setdefault(s, []).append(G)
            if alpha is None:
                V[s] = sum(returns[s]) / len(returns[s])
            else:
                V[s] = V.get(s, default) + alpha * (G - V.get(s, default))
        history.append(dict(V))
    N = {s: len(g) for s, g in returns.items()}
    n_trunc = sum(bool(getattr(ep, "truncated", False)) for ep in eps)
    return MCResult(V, N, returns, gamma, first_visit, alpha, len(eps), n_trunc, history)


def _mc_inputs(episodes, gamma, first_visit, alpha, terminal):
    gamma = check_gamma(gamma)
    alpha = None if alpha is None else check_alpha(alpha)
    first_visit = check_bool("first_visit", first_visit)
    return gamma, alpha, first_visit, _checked_episodes(episodes, terminal)


def mc_evaluate_q(
    episodes, gamma: float, first_visit: bool = True, alpha=None, Q0=None, terminal=(END_STATE,)
) -> MCQResult:
    """Monte-Carlo evaluation of ``Q(s, a)``: :func:`mc_evaluate` with the pair ``(S_t, A_t)``
    in place of ``S_t`` ("instead of visiting S_t we consider visiting of a pair S_t, A_t",
    deck 000). ``Q0`` is a dict ``{(s, a): value}`` or one number."""
    eps = _checked_episodes(episodes, terminal)
    pairs = [
        Episode([replace(t, s=(t.s, t.a)) for t in ep], getattr(ep, "truncated", False))
        for ep in eps
    ]
    return MCQResult(**vars(mc_evaluate(pairs, gamma, first_visit, alpha, Q0, terminal=())))


# --------------------------------------------------------------------------------------------
# The decks' worked examples, in the slides' notation (read them with ``parse_episodes``)
# --------------------------------------------------------------------------------------------
#: Deck 000 "Direct evaluation: Grid example" (and "Model-based learning: Grid example"): the
#: four A-E episodes under the input policy (B, C east; E north; A, D exit), gamma = 1.
DECK_AE = """
Episode 1
B, east, C, -1
C, east, D, -1
D, exit, x, +10

Episode 2
B, east, C, -1
C, east, D, -1
D, exit, x, +10

Episode 3
E, north, C, -1
C, east, D, -1
D, exit, x, +10

Episode 4
E, north, C, -1
C, east, A, -1
A, exit, x, -10
"""

#: Deck 000 "Direct evaluation from episodes": the three Russell & Norvig trials (AIMA
#: Fig. 21.1) in the 4x3 world, -0.04 per move, +1 / -1 paid by the exit into ``x``. The book
#: lists only the states; the action written is the one the fixed policy takes there (deck
#: 000's input policy, ``AIMA_4X3_POLICY``), and a move that went elsewhere is marked as a slip
#: (noise 0.2: 0.8 intended, 0.1 to each side). Trial 3 *as printed* cannot happen under this
#: policy: at (2, 1) the policy says west, which reaches (1, 1) or stays put (north is the wall,
#: south the edge), never (3, 1). From (3, 2) on it is possible (north slipped east, p = 0.1),
#: so the return of (3, 2), and the slide's v(3, 2) = -0.06, are honest samples.
RN_TRIALS = """
Trial 1
(1, 1), north, (1, 2), -0.04
(1, 2), north, (1, 3), -0.04
(1, 3), east, (1, 2), -0.04   # east slipped south
(1, 2), north, (1, 3), -0.04
(1, 3), east, (2, 3), -0.04
(2, 3), east, (3, 3), -0.04
(3, 3), east, (4, 3), -0.04
(4, 3), exit, x, +1

Trial 2
(1, 1), north, (1, 2), -0.04
(1, 2), north, (1, 3), -0.04
(1, 3), east, (2, 3), -0.04
(2, 3), east, (3, 3), -0.04
(3, 3), east, (3, 2), -0.04   # east slipped south
(3, 2), north, (3, 3), -0.04
(3, 3), east, (4, 3), -0.04
(4, 3), exit, x, +1

Trial 3
(1, 1), north, (2, 1), -0.04   # north slipped east
(2, 1), west, (3, 1), -0.04   # impossible: p((3, 1) | (2, 1), west) = 0
(3, 1), west, (3, 2), -0.04   # west slipped north
(3, 2), north, (4, 2), -0.04   # north slipped east
(4, 2), exit, x, -1
"""

_MOVES = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}


def _is_cell(s: Hashable) -> bool:
    return isinstance(s, tuple) and len(s) == 2 and all(isinstance(v, int) for v in s)


def step_note(step: Transition, mdp=None) -> str:
    """What happened on a grid step, for a comment: ``"east slipped south"`` when the move
    went elsewhere than the action points, ``"east stayed put"`` when it did not move although
    the action points elsewhere, ``""`` when it went as intended (or the step is not a move
    between grid cells). With ``mdp`` (a ``TabularMDP`` of the world) a step the model gives
    probability 0 is ``"impossible: p(s' | s, a) = 0"``."""
    s, a, s2 = step.s, step.a, step.s_next
    if mdp is not None and s in mdp.states and s2 in mdp.states and a in mdp.actions:
        if mdp.P[mdp.index(s), mdp.actions.index(a), mdp.index(s2)] == 0:
            return f"impossible: p({_fmt_label(s2)} | {_fmt_label(s)}, {a}) = 0"
    if a not in _MOVES or not (_is_cell(s) and _is_cell(s2)):
        return ""
    moved = (s2[0] - s[0], s2[1] - s[1])
    if moved == _MOVES[a]:
        return ""
    if moved == (0, 0):
        return f"{a} stayed put"
    went = [name for name, d in _MOVES.items() if d == moved]
    return f"{a} slipped {went[0]}" if went else ""


def trial_text(episode: Sequence[Transition], mdp=None) -> str:
    """One episode in the slides' notation, one ``s, a, s', r`` line per step, each slip (and,
    with ``mdp``, each impossible step) written as a comment, as in :data:`RN_TRIALS`:
    ``(1, 3), east, (1, 2), -0.04   # east slipped south``. ``parse_episodes`` reads it back."""
    lines = []
    for step in as_episodes([list(episode)])[0]:
        note = step_note(step, mdp)
        lines.append(f"{step}   # {note}" if note else str(step))
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Estimates after every episode, as arrays (for live figures: one call per gamma)
# --------------------------------------------------------------------------------------------
@dataclass
class MCCurves:
    """Result of :func:`mc_curves`: the estimates after every episode, as arrays.

    ``V[k, i]``: the estimate of ``V(states[i])`` after episodes ``1..k+1`` (NaN while the
    state has no return yet); ``N[k, i]``: the number of returns used so far (the slides' N
    after ``k+1`` of M episodes). Row ``k`` equals ``mc_evaluate(episodes[:k+1], ...).V``.
    """

    states: list
    V: np.ndarray = field(repr=False)
    N: np.ndarray = field(repr=False)
    gamma: float
    first_visit: bool
    alpha: float | None

    def table(self, k: int = -1) -> dict:
        """``{state: V}`` after episode ``k + 1`` (default: after the last), visited states."""
        return {s: float(v) for s, v in zip(self.states, self.V[k]) if not np.isnan(v)}


@dataclass
class EpisodeArrays:
    """Episodes as padded arrays, made once by :func:`episode_arrays` for many
    :func:`mc_curves` calls: ``S_idx`` ``(M, T_max)`` index into ``states`` of ``S_t`` (-1 after
    an episode's end), ``R`` ``(M, T_max)`` the rewards ``R_{t+1}`` (0 after the end)."""

    states: list
    S_idx: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)

    @property
    def n_episodes(self) -> int:
        return int(self.S_idx.shape[0])


def episode_arrays(
    episodes,
    states: Sequence[Hashable] | None = None,
    terminal: Sequence[Hashable] = (END_STATE,),
) -> EpisodeArrays:
    """Pad ``episodes`` (a list of episodes, one episode, or the slides' text) into arrays.

    ``states``: the columns, in order (default: order of first appearance as ``S_t``); every
    visited state must be among them.
    """
    eps = _checked_episodes(episodes, terminal)
    states = _label_order((t.s for ep in eps for t in ep), states, "states", "visited")
    index = {s: i for i, s in enumerate(states)}
    T = max(len(ep) for ep in eps)
    S_idx = np.full((len(eps), T), -1, dtype=np.int64)
    R = np.zeros((len(eps), T))
    for m, ep in enumerate(eps):
        if ep:
            S_idx[m, : len(ep)] = [index[t.s] for t in ep]
            R[m, : len(ep)] = [t.r for t in ep]
    return EpisodeArrays(states, S_idx, R)


def mc_curves(
    episodes,
    gamma: float,
    states: Sequence[Hashable] | None = None,
    first_visit: bool = True,
    alpha: float | None = None,
    V0: float = 0.0,
    terminal: Sequence[Hashable] = (END_STATE,),
) -> MCCurves:
    """Direct evaluation as :func:`mc_evaluate`, returning the estimate after every episode.

    The same rule: backwards over each episode ``G <- R_{t+1} + gamma G``; append ``G`` to
    ``Returns(S_t)`` (first visit only, or every visit); ``V(S_t) <- average(Returns(S_t))``,
    or with ``alpha`` ``V(S_t) <- V(S_t) + alpha (G - V(S_t))`` from ``V0`` (one number).
    Vectorised over episodes (the sample average needs no Python loop over steps), so a live
    figure can recompute it on every slider move: pass ``episodes`` as :func:`episode_arrays`
    made once (about 0.5 ms per call for 500 episodes of the 4x3 world, instead of 3 ms).

    ``states``: the columns, in order (default: order of first appearance as ``S_t``); every
    visited state must be among them. Returns :class:`MCCurves`.
    """
    gamma = check_gamma(gamma)
    alpha = None if alpha is None else check_alpha(alpha)
    V0 = check_real("V0", V0)
    first_visit = check_bool("first_visit", first_visit)
    if isinstance(episodes, EpisodeArrays):
        if states is not None and list(states) != episodes.states:
            raise ValueError("states differ from the states of the given EpisodeArrays")
        arrays = episodes
    else:
        arrays = episode_arrays(episodes, states, terminal)
    G, use = _returns(arrays, gamma, first_visit)
    if alpha is None:
        V, N = _running_average(arrays, G, use)
    else:
        V, N = _running_alpha(arrays, G, use, alpha, V0)
    return MCCurves(arrays.states, V, N, gamma, first_visit, alpha)


def _returns(arrays: EpisodeArrays, gamma: float, first_visit: bool):
    """``(G, use)`` (M, T): the return of every step, and the steps whose return is used."""
    S_idx, R = arrays.S_idx, arrays.R
    M, T = S_idx.shape
    G = np.zeros((M, T))
    g = np.zeros(M)
    for t in range(T - 1, -1, -1):  # G <- R_{t+1} + gamma G, all episodes at once
        g = R[:, t] + gamma * g
        G[:, t] = g
    valid = S_idx >= 0
    if not first_visit:
        return G, valid
    keys = np.where(valid, np.arange(M)[:, None] * len(arrays.states) + S_idx, -1).ravel()
    use = np.zeros(M * T, dtype=bool)
    use[np.unique(keys, return_index=True)[1]] = True
    return G, use.reshape(M, T) & valid


def _running_average(arrays: EpisodeArrays, G: np.ndarray, use: np.ndarray):
    """``(V, N)`` after every episode: ``V(s) = average(Returns(s))``, NaN before any return."""
    M, S = arrays.S_idx.shape[0], len(arrays.states)
    m_idx, t_idx = np.nonzero(use)
    s_idx = arrays.S_idx[m_idx, t_idx]
    counts, sums = np.zeros((M, S), dtype=np.int64), np.zeros((M, S))
    np.add.at(counts, (m_idx, s_idx), 1)
    np.add.at(sums, (m_idx, s_idx), G[m_idx, t_idx])
    N = np.cumsum(counts, axis=0)
    V = np.full((M, S), np.nan)
    np.divide(np.cumsum(sums, axis=0), N, out=V, where=N > 0)
    return V, N


def _running_alpha(arrays: EpisodeArrays, G: np.ndarray, use: np.ndarray, alpha, V0):
    """``(V, N)`` after every episode: ``V(S_t) <- V(S_t) + alpha (G - V(S_t))`` from ``V0``."""
    M, S = arrays.S_idx.shape[0], len(arrays.states)
    V, N = np.full((M, S), np.nan), np.zeros((M, S), dtype=np.int64)
    cur, n = [math.nan] * S, [0] * S
    for m in range(M):
        ts = np.nonzero(use[m])[0][::-1]  # backwards within the episode, as mc_evaluate
        for s, ret in zip(arrays.S_idx[m, ts].tolist(), G[m, ts].tolist()):
            old = V0 if math.isnan(cur[s]) else cur[s]
            cur[s] = old + alpha * (ret - old)
            n[s] += 1
        V[m], N[m] = cur, n
    return V, N
