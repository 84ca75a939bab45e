"""The fast twin of :func:`rlnotes.control.q_learning` and :func:`rlnotes.control.sarsa`.

All runs step together as arrays (one step of every unfinished run per iteration). Run ``i``
uses the random numbers the readable loop would use with ``rng=gens[i]``:

* the agent's stream ``gens[i]``: first the env's seed ``integers(2**63)``, then two uniforms
  ``(coin, pick)`` per epsilon-greedy choice, in the order the loop makes its choices;
* the env's stream ``default_rng(seed)`` (what Gymnasium's ``reset(seed=...)`` makes): one
  uniform per ``reset`` and per ``step``, turned into a state by inverse CDF exactly as
  ``Generator.choice(S, p=row)`` does inside :class:`rlnotes.envs.TabularEnv`.

So run ``i`` of ``q_learning(env, ..., runs=R, rng=seed)`` equals
``q_learning(env, ..., rng=np.random.default_rng(seed).spawn(R)[i])`` bit for bit
(``tests/test_fast_control.py``). This holds for our worlds (``env.mdp``); Gymnasium's
toy-text worlds sample differently, so many runs on them follow the model of their
``env.unwrapped.P`` with our sampling.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Any

import numpy as np

from .._learner import (
    ControlResult,
    alpha_rule,
    check_k,
    check_options,
    control_result,
    epsilon_table,
    find_mdp,
)
from .._validate import as_streams, check_alpha, check_gamma, check_int
from ..envs.tabular import sampling_tables
from ..envs.toy_text import mdp_from_gymnasium
from ..exploration import VisitCountAlpha
from ..mdp import TabularMDP
from ..qtable import initial_q
from ._streams import Streams

__all__ = ["learn"]

# 0-d arrays for the numbers the loops combine with their short arrays: numpy 2 takes them in
# about half the time of Python numbers (the same results)
_ZERO, _ONE, _INF, _NEG_INF = np.array(0.0), np.array(1), np.array(np.inf), np.array(-np.inf)


class Model:
    """A world's successors for inverse-CDF sampling by the pairs ``q = (run * S + s) * A + a``
    of ``runs`` runs' stacked ``Q``: ``nxt`` (the row ``run * S + s'``), ``cdf`` (the table
    :class:`~rlnotes.envs.TabularEnv` draws from, as ``Generator.choice`` computes it), ``rew``,
    each ``(runs * S * A, K)``; ``terminal`` by row; the start states and their CDF."""

    def __init__(self, mdp: TabularMDP, runs: int) -> None:
        nxt, prob, reward = mdp.successors  # (S, A, K): what TabularEnv.step draws from
        S, self.A, self.K = mdp.n_states, mdp.n_actions, prob.shape[2]
        cdf, _, start_cdf = sampling_tables(mdp)
        rows = np.arange(runs)[:, None, None, None] * S
        self.nxt = (rows + nxt.astype(np.intp)).reshape(-1, self.K)
        self.rew, self.cdf = (np.tile(x, (runs, 1, 1)).reshape(-1, self.K) for x in (reward, cdf))
        self.nxt0, self.rew0 = self.nxt[:, 0].copy(), self.rew[:, 0].copy()
        self.stride = np.array(self.K)  # K as a 0-d array (see _ONE)
        self.start_states = np.flatnonzero(mdp.start > 0)
        self.start_cdf = start_cdf[self.start_states]
        self.terminal = np.tile(mdp.terminal, runs)
        first = prob[self.start_states] > 0  # can an episode end in one step from a start?
        self.start_next_to_end = bool(mdp.terminal[nxt[self.start_states][first]].any())
        # no draw of the env changes anything: one outcome per (s, a), one start state
        self.deterministic = bool((prob[..., 1:] == 0).all()) and self.start_states.size == 1

    def step(self, q: np.ndarray, u: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """``(row of s', r)`` of the pairs ``q`` from one uniform each (None: deterministic)."""
        if u is None or self.K == 1:
            return self.nxt0.take(q), self.rew0.take(q)
        first_above_u = (self.cdf.take(q, axis=0) > u[:, None]).argmax(axis=1)
        j = q * self.stride + first_above_u
        return self.nxt.take(j), self.rew.take(j)


def pick(values: np.ndarray, eps: float | np.ndarray, u: np.ndarray, avail=None) -> np.ndarray:
    """Epsilon-greedy on rows ``values`` (``-inf`` = unavailable) from uniforms ``u`` ``(n, 2)``:
    :func:`rlnotes.exploration.epsilon_greedy` row by row. The candidates (the tied best, or if
    ``coin < eps`` the available actions, code ``avail`` if known) as a :func:`_subsets` code:
    its size ``m`` and its ``floor(pick * m)``-th member come from a table (a unique best is
    its row's argmax: the 0-th of one)."""
    A = values.shape[1]
    explore = u[:, 0] < eps
    if A > 10:  # too many subsets for a table: the j-th candidate by a running count
        pool = values == row_max(values)[:, None]  # the greedy actions (never -inf)
        pool[explore] = values[explore] > -np.inf
        j = (u[:, 1] * pool.sum(axis=1)).astype(np.intp)
        return (np.cumsum(pool, axis=1) > j[:, None]).argmax(axis=1)
    bits = _subsets(A)[0]
    if avail is None:
        avail = (values > -np.inf) @ bits
    a = values.argmax(axis=1)
    pool = _ties(values, _at(values, a))
    if pool is not None:
        return _member(A, np.where(explore, avail, pool @ bits), u[:, 1])
    return np.where(explore, _member(A, avail, u[:, 1]), a)


def _explorations(eps: float, avail: int, A: int, x: np.ndarray) -> np.ndarray:
    """Uniform pairs ``(coin, pick)``, each coin replaced by the action epsilon-greedy explores
    (``coin < eps``: the ``floor(pick * m)``-th of the ``m`` actions of code ``avail``), or -1."""
    x[0::2] = np.where(x[0::2] < eps, _member(A, avail, x[1::2]), -1.0)
    return x


def _pick_prepared(values: np.ndarray, u: np.ndarray, table=None, starts=None) -> np.ndarray:
    """:func:`pick` from pairs prepared by :func:`_explorations`: the explored action
    ``u[:, 0]``, or if -1 the greedy one, the argmax unless the best are tied. The best values
    are read from ``values``, or from the flat ``table`` whose entries ``starts`` begin the rows
    (the twin's ``Qa`` at ``g * A``: one operation less)."""
    a = values.argmax(axis=1)
    pool = _ties(values, _at(values, a) if table is None else table.take(starts + a))
    if pool is not None:  # the floor(pick * m)-th of the m best
        A = values.shape[1]
        a = _member(A, pool @ _subsets(A)[0], u[:, 1])
    coin = u[:, 0]
    np.copyto(a, coin, casting="unsafe", where=coin >= _ZERO)
    return a


def _ties(values: np.ndarray, best: np.ndarray) -> np.ndarray | None:
    """The best actions of every row (``best`` its largest value), if some row has several;
    else None: every row's best is its argmax. (Compared flat: cheaper than broadcasting.)"""
    n, A = values.shape
    pool = values.reshape(-1) == best.take(_entry_rows(n, A))
    return pool.reshape(n, A) if np.count_nonzero(pool) > n else None


def row_max(values: np.ndarray) -> np.ndarray:
    """``values.max(axis=1)``, read at ``argmax`` (cheaper on short rows)."""
    return _at(values, values.argmax(axis=1))


def _at(values: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``values[i, a[i]]`` of every row ``i``."""
    n, A = values.shape
    return values.reshape(-1).take(_row_starts(n, A) + a)


@functools.cache
def _row_starts(n: int, A: int) -> np.ndarray:
    return np.arange(n) * A


@functools.cache
def _entry_rows(n: int, A: int) -> np.ndarray:
    """The row of each entry of ``n`` rows of ``A``, flat: ``0 (A times), 1, ...``."""
    return np.repeat(np.arange(n), A)


def _member(A: int, code, pick: np.ndarray) -> np.ndarray:
    """The ``floor(pick * m)``-th member (ascending) of the subset ``code`` of ``m`` actions,
    by :func:`_subsets`: how epsilon-greedy picks among its candidates."""
    _, size, nth = _subsets(A)
    return nth.take(code + (pick * size.take(code)).astype(np.intp))


@functools.cache
def _subsets(A: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The subsets of ``A`` actions by code ``A * sum(2**a for a in subset)``: the code of each
    action, and by code the size (``size[code]``, a float) and the members in ascending order
    (``nth[code + j]``; the non-members follow, never read)."""
    members = (np.arange(2**A)[:, None] >> np.arange(A)) & 1
    nth = np.argsort(1 - members, axis=1, kind="stable")  # members first, each part ascending
    size = np.repeat(members.sum(axis=1).astype(float), A)
    return A << np.arange(A), size, nth.reshape(-1)


def _each(name: str, value: Any, runs: int) -> list[tuple[str, Any]]:
    """``[(name[i], value of run i)]``: one value for all runs, or a list of ``runs`` values."""
    if isinstance(value, list | tuple | np.ndarray):
        if np.ndim(value) != 1 or len(value) != runs:
            raise ValueError(
                f"{name} per run must be 1-d with runs = {runs} entries,"
                f" got shape {np.shape(value)}"
            )
        return [(f"{name}[{i}]", v) for i, v in enumerate(value)]
    return [(name, value)] * runs


# --------------------------------------------------------------------------------------------
# The batched loops
# --------------------------------------------------------------------------------------------
def learn(method, env, episodes, alpha, gamma, epsilon, runs, rng, options) -> ControlResult:
    """``runs`` runs of ``method`` ("q_learning" or "sarsa") at once."""
    gymnasium_model = isinstance(getattr(getattr(env, "unwrapped", env), "P", None), dict)
    if find_mdp(env) is None and not gymnasium_model:
        return _one_by_one(method, env, episodes, alpha, gamma, epsilon, runs, rng, options)
    batch = _Batch(env, episodes, alpha, gamma, epsilon, runs, rng, options)
    return batch.run_sarsa() if method == "sarsa" else batch.run_q_learning()


def _one_by_one(method, env, episodes, alpha, gamma, epsilon, runs, rng, options):
    """An env without a model: the readable loop, once per run, each with its own stream."""
    from .. import control

    runs = check_int("runs", runs, 1)
    named = {"alpha": alpha, "gamma": gamma, "epsilon": epsilon}
    per_run = [[v for _, v in _each(n, x, runs)] for n, x in named.items()]
    per_run.append([v for _, v in _each("exploration", options.get("exploration"), runs)])
    one = [
        getattr(control, method)(env, episodes, a, g, e, rng=gen, **{**options, "exploration": k})
        for a, g, e, k, gen in zip(*per_run, as_streams(rng, runs))
    ]
    fields = ("Q", "visits", "returns", "lengths", "truncated")
    stack = {f: np.stack([getattr(r, f) for r in one]) for f in fields}
    snaps = None if one[0].Q_snapshots is None else np.stack([r.Q_snapshots for r in one], 1)
    params = {**one[0].params, "runs": runs}
    return replace(one[0], **stack, params=params, Q_snapshots=snaps, trace=None)


class _Batch:
    """The checked parameters and the tables of all runs of one batched call.

    The tables are stacked: row ``g = run * S + s`` of ``Qf`` / ``Nf`` ``(R * S, A)``, entry
    ``q = g * A + a`` of ``Qa`` / ``Na``; each active run is at a row ``g``. The per-run arrays
    (:data:`_PER_RUN`) hold the active runs (with episodes left); a parameter given once for
    every run stays one 0-d array. Episode ``ep`` is column ``ep + 1`` of ``returns`` / ``ended_at``
    / ``truncated`` (column 0: ``ended_at = 0``), flat entry ``cursor + 1`` (``ep = cursor -
    gE``). Every active run steps once per iteration ``it``: an episode that started at ``t0 =
    ended_at[cursor]`` has ``it - t0`` steps, its length the distance between two ends."""

    def __init__(self, env, episodes, alpha, gamma, epsilon, runs, rng, options) -> None:
        self.max_steps, self.record_every = check_options(env, options)
        mdp = find_mdp(env) or mdp_from_gymnasium(env)
        R = self.R = check_int("runs", runs, 1)
        self.mdp, self.model = mdp, Model(mdp, R)
        self.states, self.actions, self.available = mdp.states, mdp.actions, mdp.available
        E = self.episodes = check_int("episodes", episodes, 1)
        self.gamma = _common(np.array([check_gamma(g, n) for n, g in _each("gamma", gamma, R)]))
        self.undiscounted = self.gamma is not None and self.gamma.ndim == 0 and self.gamma == 1
        ks = [check_k(k, n) for n, k in _each("exploration", options.get("exploration"), R)]
        self.k = None if ks[0] is None else np.array(ks, dtype=float)[:, None]
        eps = _each("epsilon", epsilon, R)
        eps = np.stack([epsilon_table(e, E, ks[i], n) for i, (n, e) in enumerate(eps)])
        self.eps_table = np.pad(eps, ((0, 0), (0, 1)), mode="edge")  # SARSA looks one ahead
        self.eps = _common(self.eps_table)
        rules = _each("alpha", alpha, R)
        self.alphas = [alpha_rule(a, n) for n, a in rules]
        self.alpha = self.alpha_fn = None  # alpha: the constants, alpha_fn: one schedule
        if not any(callable(a) for _, a in rules):
            self.alpha = _common(np.array([check_alpha(a, n) for n, a in rules]))
        elif all(a is rules[0][1] for _, a in rules):
            self.alpha_fn = rules[0][1]
        if options.get("trace"):
            raise ValueError("trace=True records one run: call with runs=1")
        Q0 = initial_q(options.get("Q0", 0.0), mdp.available)
        gens = as_streams(rng, R)  # the env's seeds first, then the agent's numbers
        self.env = Streams([np.random.default_rng(int(g.integers(2**63))) for g in gens])
        self.given = {"alpha": alpha, "gamma": gamma, "epsilon": epsilon, **options}
        self._tables(Q0, gens)

    def _tables(self, Q0: np.ndarray, gens: list[np.random.Generator]) -> None:
        """``Q = Q0``, ``N = 0`` for every run, the per-run arrays, the agent's streams (coins as
        explored actions if epsilon and the actions are one for all), the first start rows."""
        R, E, (S, A) = self.R, self.episodes, Q0.shape
        self.A, self.A0 = A, np.array(A)  # A0: see _ONE
        self.Q = np.broadcast_to(Q0, (R, S, A)).copy()
        self.N = np.zeros(self.Q.shape, np.int64)
        self.Qf, self.Nf = self.Q.reshape(R * S, A), self.N.reshape(R * S, A)
        self.Qa, self.Na = self.Q.reshape(-1), self.N.reshape(-1)
        # nobody reads N while learning: log the visited entries, count them at the end
        self.visits_log = [] if self.alpha is not None and self.k is None else None
        self.returns, self.ended_at = np.zeros((R, E + 1)), np.zeros((R, E + 1), np.int64)
        self.truncated = np.zeros((R, E + 1), bool)
        self.snaps = None
        if self.record_every is not None:
            self.snaps = np.empty((E // self.record_every + 1, *self.Q.shape))
            self.snaps[0] = self.Q
        self.rid = np.arange(R)
        self.rows, self.gE = self.rid * S, self.rid * (E + 1)
        self.start_rows = self.rows + self.model.start_states[0]  # with one start state
        self.cursor, self.ret = self.gE.copy(), np.zeros(R)
        self.it, self.next_limit, self.ends_to_done = 0, self.max_steps, E
        self.avail = self.avail_g = None  # the subset code of the available actions: one for
        if A <= 10:  # every state where runs choose (not terminal, or a start), or one per row
            codes = (Q0 > -np.inf) @ _subsets(A)[0]
            live = codes[~self.mdp.terminal | (self.mdp.start > 0)]
            same = np.all(live == live[0])
            self.avail, self.avail_g = (int(live[0]), None) if same else (None, np.tile(codes, R))
        self.prepared = self.avail is not None and self.eps is not None
        explore = functools.partial(_explorations, self.eps, self.avail, A)
        self.agent = Streams(gens, prepare=explore if self.prepared else None)
        self.g = self._starts(None)

    # ---- the pieces of a step ----------------------------------------------------------------
    def _starts(self, idx: np.ndarray | None) -> np.ndarray:
        """Start rows ``run * S + s0`` for the active runs at ``idx`` (None: all), one reset
        each: one uniform of the env's stream (unread with one start state)."""
        m = self.model
        if m.deterministic and idx is not None:  # one start state, nothing to draw
            return self.start_rows.take(idx)
        if m.start_states.size > 1:  # by inverse CDF
            u = self.env.all(1) if idx is None else self.env.some(idx, 1)
            rows = self.rows if idx is None else self.rows.take(idx)
            return rows + m.start_states[(m.start_cdf[None, :] > u[:, None]).argmax(axis=1)]
        if not m.deterministic:
            self.env.skip(idx, 1)
        return self.start_rows.copy() if idx is None else self.start_rows.take(idx)

    def choose(self, g: np.ndarray, ep, idx: np.ndarray | None = None) -> np.ndarray:
        """The entries ``q = g * A + a`` of epsilon-greedy actions ``a`` in rows ``g`` (in
        episodes ``ep``; None: one epsilon) for every active run, or for those at ``idx`` (who
        then leave the agent streams' lockstep)."""
        every = idx is None
        gA, v = g * self.A0, self.Qf.take(g, axis=0)
        if self.k is not None:  # the exploration function f(u, n) = u + k / n
            n = self.Nf.take(g, axis=0)
            k = self.k if every else self.k[idx]
            v = np.where(v > _NEG_INF, np.where(n > 0, v + k / np.maximum(n, _ONE), _INF), _NEG_INF)
        u = self.agent.all(2) if every else self.agent.some(idx, 2)
        if self.prepared:  # the best values: read in Q unless f(u, n) changed them
            return gA + _pick_prepared(v, u, self.Qa if self.k is None else None, gA)
        eps = self.eps if ep is None else self.eps_table[self.rid if every else self.rid[idx], ep]
        avail = self.avail if self.avail_g is None else self.avail_g.take(g)
        return gA + pick(v, eps, u, avail)

    def _step_size(self, q: np.ndarray) -> tuple[np.ndarray | None, float | np.ndarray]:
        """``(N(q) + 1, alpha(N(q) + 1))`` of the entries ``q``, the count written by
        :meth:`_update`; the count is None if nobody reads N: ``q`` is logged."""
        if self.visits_log is not None:  # constant alphas
            self.visits_log.append(q)
            return None, self.alpha
        n = self.Na.take(q) + _ONE
        return n, self._alphas(n)

    def _alphas(self, n: np.ndarray | None) -> float | np.ndarray:
        """``alpha(N)`` of every active run for its visit count ``n`` (None: constant alphas)."""
        if self.alpha is not None:
            return self.alpha
        if isinstance(self.alpha_fn, VisitCountAlpha):  # in (0, 1] by construction
            return self.alpha_fn(n)
        if self.alpha_fn is not None:  # one schedule for every run: try it on the whole array
            try:
                v = np.asarray(self.alpha_fn(n), dtype=float)
            except (TypeError, ValueError):
                v = None
            if v is not None and v.shape == n.shape and np.all((v > 0) & (v <= 1)):
                return v
        return np.array([self.alphas[r](x) for r, x in zip(self.rid, n)])

    def _update(self, q, n, old, r, boot, alpha) -> None:
        """``Q(q) <- old + alpha (R + gamma boot - old)``, ``N(q) <- n`` (``gamma = 1``: no
        product; a terminal step has ``boot = 0``, which gives the ``Q`` of ``sample = R``)."""
        sample = r + boot if self.undiscounted else r + self.gamma * boot
        if n is not None:
            self.Na[q] = n
        self.Qa[q] = old + alpha * (sample - old)

    def _ended(self, term: np.ndarray, et: np.ndarray) -> np.ndarray:
        """Positions of the episodes that end at this step: terminal (``et``), or at the time
        limit; the loops ask only from ``next_limit`` on (a lower bound of the limit's next
        step: the episodes' starts only move on)."""
        t0 = self.ended_at.take(self.cursor)
        self.next_limit = int(t0.min()) + self.max_steps
        if self.it >= self.next_limit:
            return np.flatnonzero(term | (self.it - t0 >= self.max_steps))
        return et

    def _record(self, e: np.ndarray, term: np.ndarray) -> np.ndarray | None:
        """Record the episodes that ended at positions ``e``; drop the runs that are done (the
        mask of those kept, or None when every run goes on)."""
        cursor, ret, it = self.cursor, self.ret, self.it
        cursor[e] = at = cursor.take(e) + _ONE  # (run, episode), flat
        self.returns.put(at, ret.take(e))
        self.ended_at.put(at, it)
        if it >= self.next_limit:  # some may be truncated
            self.truncated.put(at, ~term.take(e))
        ret[e] = _ZERO
        if self.snaps is not None:
            rid, ep = self.rid[e], at - self.gE.take(e)
            hit = ep % self.record_every == 0
            self.snaps[ep[hit] // self.record_every, rid[hit]] = self.Q[rid[hit]]
        self.ends_to_done -= 1  # no run is done before: episodes grow by one a call at most
        if self.ends_to_done <= 0:
            self.ends_to_done = self.episodes - int((self.cursor - self.gE).max())
        if self.ends_to_done > 0:
            return None
        keep = self.cursor - self.gE < self.episodes
        for name in _PER_RUN:
            x = getattr(self, name)
            if isinstance(x, np.ndarray) and x.ndim:
                setattr(self, name, x[keep])
        self.agent.keep(keep)
        self.env.keep(keep)
        return keep

    # ---- the two loops -----------------------------------------------------------------------
    def run_q_learning(self) -> ControlResult:
        """Q-learning for every run: choose ``A`` (epsilon-greedy), step, and
        ``Q(S, A) <- Q(S, A) + alpha (R + gamma max_a' Q(S', a') - Q(S, A))`` (``R`` alone when
        ``S'`` is terminal)."""
        m, A, Qa, Qf = self.model, self.A0, self.Qa, self.Qf
        while self.rid.size:
            g = self.g
            q = self.choose(g, None if self.eps is not None else self.cursor - self.gE)
            g2, r = m.step(q, None if m.deterministic else self.env.all(1))
            self.ret += r
            term = m.terminal.take(g2)
            et = term.nonzero()[0]  # the runs whose episode ends in a terminal state
            boot = Qa.take(g2 * A + Qf.take(g2, axis=0).argmax(axis=1))  # max_a' Q(S', a')
            if et.size:
                boot[et] = _ZERO
            n, alpha = self._step_size(q)
            self._update(q, n, Qa.take(q), r, boot, alpha)
            self.it += 1
            e = et if self.it < self.next_limit else self._ended(term, et)
            if e.size:
                g2[e] = self._starts(e)  # (a run that is done draws one too: unused)
                keep = self._record(e, term)
                g2 = g2 if keep is None else g2[keep]
            self.g = g2
        return self._result("q_learning")

    def run_sarsa(self) -> ControlResult:
        """SARSA for every run, one epsilon-greedy choice per step: ``A'`` in ``S'`` before the
        update, or after a terminal step the next episode's first action (after the update:
        only a run restarting in ``S`` itself can see it, so only its update goes first); then
        ``Q(S, A) <- Q(S, A) + alpha (R + gamma Q(S', A') - Q(S, A))`` (``R`` alone when ``S'``
        is terminal). The agent streams stay in lockstep until a time limit makes a run choose
        twice; ``q`` (the entry ``Q(S, A)`` in ``Qa``) carries over to the next step."""
        m, Qa = self.model, self.Qa
        ep = None if self.eps is not None else self.cursor - self.gE
        q = self.choose(self.g, ep)
        while self.rid.size:
            g2, r = m.step(q, None if m.deterministic else self.env.all(1))
            self.ret += r
            term = m.terminal.take(g2)
            et = term.nonzero()[0]  # the runs whose episode ends in a terminal state
            (n, alpha), old = self._step_size(q), Qa.take(q)
            c, ep = g2, None if self.eps is not None else self.cursor - self.gE  # where, when
            if et.size:  # terminal: reset, the next episode's first action
                c[et] = self._starts(et)
                ep = ep if ep is None else ep + term
                if m.start_next_to_end:  # restarts in S: its update goes first
                    first = (term & (c == self.g)).nonzero()[0]
                    if n is not None:
                        self.Na[q[first]] = n[first]
                    Qa[q[first]] = (old + alpha * (r - old))[first]
            q2 = self.choose(c, ep)
            boot = Qa.take(q2)  # Q(S', A') (c = S' but after a terminal step)
            if et.size:
                boot[et] = _ZERO
            self._update(q, n, old, r, boot, alpha)
            self.it += 1
            e = et if self.it < self.next_limit else self._ended(term, et)
            if e.size:
                # truncated: A' was not taken; reset, and choose again after the update
                tr = e[~term[e]] if self.it >= self.next_limit else None
                if tr is not None and tr.size:
                    c[tr] = self._starts(tr)
                    q2[tr] = self.choose(c[tr], None if ep is None else ep[tr] + 1, tr)
                keep = self._record(e, term)
                if keep is not None:
                    c, q2 = c[keep], q2[keep]
            self.g, q = c, q2
        return self._result("sarsa")

    def _result(self, method: str) -> ControlResult:
        if self.visits_log:
            self.Na += np.bincount(np.concatenate(self.visits_log), minlength=self.Na.size)
        lengths, returns = np.diff(self.ended_at, axis=1), self.returns[:, 1:].copy()
        Q, N, truncated = self.Q, self.N, self.truncated[:, 1:].copy()
        return control_result(method, self, Q, N, returns, lengths, truncated, self.R, self.snaps)


def _common(values: np.ndarray) -> np.ndarray | None:
    """The one value of every run (a 0-d array, see ``_ONE``), else the per-run values (a table
    per run: None)."""
    first = values.flat[0]
    if np.all(values == first):
        return np.array(first)
    return values if values.ndim == 1 else None


#: The per-run arrays of :class:`_Batch`, dropped together when runs are done.
_PER_RUN = ("rid", "rows", "start_rows", "gE", "cursor", "ret", "alpha", "gamma", "k")
