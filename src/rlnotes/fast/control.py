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
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._learner import (
    DEFAULT_MAX_STEPS,
    ControlResult,
    alpha_rule,
    check_k,
    check_options,
    epsilon_table,
    find_mdp,
    time_limit,
)
from .._validate import as_streams, check_alpha, check_gamma, check_int
from ..mdp import TabularMDP
from ..qtable import initial_q

__all__ = ["learn"]


class Streams:
    """Per-run buffers of uniforms, each consumed at its run's own pace: the numbers are those
    of calling ``gens[i].random()`` one at a time. While every active run has taken the same
    count (Q-learning's two per step), one position serves all (:meth:`take_all`)."""

    def __init__(self, gens: Sequence[np.random.Generator], size: int = 512) -> None:
        self.gens, self.size = list(gens), size
        self.buf = np.stack([g.random(size) for g in self.gens])
        self.flat = self.buf.reshape(-1)
        self.pos = np.zeros(len(self.gens), np.intp)
        self.high = 0  # an upper bound of max(pos)
        self.p: int | None = 0  # the common position while the runs are in lockstep

    def take_all(self, rid: np.ndarray, n: int) -> np.ndarray:
        """``(len(rid), n)`` uniforms for every active run ``rid`` (each takes ``n``)."""
        if self.p is None:
            return self.take(rid, n)
        if self.p + n > self.size:
            for i in rid:
                self.buf[i, : self.size - self.p] = self.buf[i, self.p :].copy()
                self.buf[i, self.size - self.p :] = self.gens[i].random(self.p)
            self.p = 0
        out = self.buf[rid, self.p : self.p + n]
        self.p += n
        return out

    def take(self, rid: np.ndarray, n: int) -> np.ndarray:
        """``(len(rid), n)`` uniforms for the runs ``rid`` (distinct run ids)."""
        if self.p is not None:  # leave lockstep: every run's own position from here on
            self.pos[:] = self.p
            self.high, self.p = self.p, None
        self.high += n
        if self.high > self.size:
            self._refill(n)
        pos = self.pos[rid]
        k = rid * self.size + pos
        self.pos[rid] = pos + n
        if n == 1:
            return self.flat.take(k)[:, None]
        return self.flat.take(k[:, None] + np.arange(n))

    def _refill(self, n: int) -> None:
        """Move the unused numbers of every run past half its buffer to the front and draw the
        rest anew (the same numbers the run's generator gives next)."""
        for i in np.flatnonzero(self.pos > self.size // 2):
            p = self.pos[i]
            self.buf[i, : self.size - p] = self.buf[i, p:].copy()
            self.buf[i, self.size - p :] = self.gens[i].random(p)
            self.pos[i] = 0
        self.high = int(self.pos.max()) + n


class Model:
    """A world's successors for inverse-CDF sampling: ``succ``, ``cdf``, ``rew`` ``(S, A, K)``
    (``cdf`` as ``Generator.choice`` computes it over ``mdp.successors``: running sums divided
    by the total, as :class:`~rlnotes.envs.TabularEnv` draws), the start states and their CDF."""

    def __init__(self, mdp: TabularMDP) -> None:
        nxt, prob, reward = mdp.successors  # (S, A, K): what TabularEnv.step draws from
        c = np.cumsum(prob, axis=-1)
        last = c[..., -1:]
        self.succ, self.rew = nxt.astype(np.intp), reward
        self.cdf = np.divide(c, last, out=np.full(c.shape, 2.0), where=last > 0)
        c = np.cumsum(mdp.start)
        self.start_states = np.flatnonzero(mdp.start > 0)
        self.start_cdf = (c / c[-1])[self.start_states]
        self.terminal = mdp.terminal.copy()

        self.A, self.K = mdp.n_actions, self.succ.shape[2]
        # no draw of the env changes anything: one outcome per (s, a), one start state
        self.deterministic = bool((prob[..., 1:] == 0).all()) and self.start_states.size == 1
        self.succ_f, self.rew_f = self.succ.reshape(-1, self.K), self.rew.reshape(-1, self.K)
        self.cdf_f = self.cdf.reshape(-1, self.K)

    def step(self, s: np.ndarray, a: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sa = s * self.A + a
        if self.K == 1:  # a deterministic world: the uniform is drawn, but not needed
            return self.succ_f[sa, 0], self.rew_f[sa, 0]
        j = (self.cdf_f[sa] <= u[:, None]).sum(axis=1)
        return self.succ_f[sa, j], self.rew_f[sa, j]

    def start(self, u: np.ndarray) -> np.ndarray:
        if self.start_states.size == 1:
            return np.full(u.shape, self.start_states[0])
        return self.start_states[(self.start_cdf[None, :] <= u[:, None]).sum(axis=1)]


def pick(values: np.ndarray, eps: float | np.ndarray, u: np.ndarray) -> np.ndarray:
    """Epsilon-greedy on rows ``values`` (``-inf`` = unavailable) from uniforms ``u`` ``(n, 2)``:
    :func:`rlnotes.exploration.epsilon_greedy` row by row."""
    pool = values == values.max(axis=1, keepdims=True)  # the greedy actions (never -inf)
    explore = np.flatnonzero(u[:, 0] < eps)
    if explore.size:
        pool[explore] = values[explore] > -np.inf  # explore: every available action
    A = pool.shape[1]
    if A <= 10:  # the pool as a bit code: its size and its j-th member from a table
        bits, count, nth = _subsets(A)
        code = pool @ bits
        return nth[code, (u[:, 1] * count[code]).astype(np.intp)]
    j = (u[:, 1] * pool.sum(axis=1)).astype(np.intp)
    return (np.cumsum(pool, axis=1) > j[:, None]).argmax(axis=1)


@functools.cache
def _subsets(A: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bit of each of ``A`` actions, and for every subset code its size and its members in
    ascending order."""
    codes = np.arange(2**A)
    members = (codes[:, None] >> np.arange(A)) & 1
    count = members.sum(axis=1)
    nth = np.zeros((2**A, A), np.intp)
    for c in codes:
        idx = np.flatnonzero(members[c])
        nth[c, : idx.size] = idx
    return (1 << np.arange(A)).astype(np.intp), count, nth


def alpha_at(alpha: float | np.ndarray, at: np.ndarray) -> float | np.ndarray:
    """The step sizes of the positions ``at`` (one number for all, or one per position)."""
    return alpha if np.ndim(alpha) == 0 else alpha[at]


class Runs:
    """The per-run parameters and tables of one batched call."""

    def __init__(self, env, episodes, alpha, gamma, epsilon, runs, rng, options) -> None:
        check_options(options)
        mdp = find_mdp(env) or _gymnasium_model(env)
        self.mdp, self.model = mdp, Model(mdp)
        R = self.R = check_int("runs", runs, 1)
        E = self.E = check_int("episodes", episodes, 1)
        self.gamma = np.array([check_gamma(g, n) for n, g in _each("gamma", gamma, R)])
        ks = [check_k(k, n) for n, k in _each("exploration", options.get("exploration"), R)]
        self.k = None if ks[0] is None else np.array(ks, dtype=float)
        self.eps = np.stack(
            [epsilon_table(e, E, ks[i], n) for i, (n, e) in enumerate(_each("epsilon", epsilon, R))]
        )
        rules = _each("alpha", alpha, R)
        self.alphas = [alpha_rule(a, n) for n, a in rules]
        self.alpha_const = self.alpha_fn = None
        if not any(callable(a) for _, a in rules):
            self.alpha_const = np.array([check_alpha(a, n) for n, a in rules])
        elif all(a is rules[0][1] for _, a in rules):
            self.alpha_fn = rules[0][1]
        ms = options.get("max_steps")
        limit = time_limit(env) or DEFAULT_MAX_STEPS
        self.max_steps = limit if ms is None else min(check_int("max_steps", ms, 1), limit)
        rec = options.get("record_Q_every")
        self.every = None if rec is None else check_int("record_Q_every", rec, 1)
        if options.get("trace"):
            raise ValueError("trace=True records one run: call with runs=1")
        self.Q0 = initial_q(options.get("Q0", 0.0), mdp.available)
        self.gens = as_streams(rng, R)
        seeds = [int(g.integers(2**63)) for g in self.gens]
        self.agent = Streams(self.gens)
        self.env = Streams([np.random.default_rng(sd) for sd in seeds])
        self.given = {"alpha": alpha, "gamma": gamma, "epsilon": epsilon, **options}

    def alpha(self, n: np.ndarray, rid: np.ndarray) -> np.ndarray:
        """``alpha(N)`` of the runs ``rid`` for their visit counts ``n``."""
        if self.alpha_const is not None:
            return self.alpha_const[rid]
        if self.alpha_fn is not None:  # one schedule for every run: try it on the whole array
            try:
                v = np.asarray(self.alpha_fn(n), dtype=float)
            except (TypeError, ValueError):
                v = None
            if v is not None and v.shape == n.shape and np.all((v > 0) & (v <= 1)):
                return v
        return np.array([self.alphas[r](x) for r, x in zip(rid, n)])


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


def _gymnasium_model(env: Any) -> TabularMDP:
    from ..envs.toy_text import mdp_from_gymnasium

    return mdp_from_gymnasium(env)


# --------------------------------------------------------------------------------------------
# The batched loops
# --------------------------------------------------------------------------------------------
def learn(method, env, episodes, alpha, gamma, epsilon, runs, rng, options) -> ControlResult:
    """``runs`` runs of ``method`` ("q_learning" or "sarsa") at once."""
    if find_mdp(env) is None and not _has_gymnasium_model(env):
        return _one_by_one(method, env, episodes, alpha, gamma, epsilon, runs, rng, options)
    b = Runs(env, episodes, alpha, gamma, epsilon, runs, rng, options)
    batch = _Batch(b)
    return batch.run_sarsa() if method == "sarsa" else batch.run_q_learning()


def _has_gymnasium_model(env: Any) -> bool:
    return isinstance(getattr(getattr(env, "unwrapped", env), "P", None), dict)


def _one_by_one(method, env, episodes, alpha, gamma, epsilon, runs, rng, options):
    """An env without a model: the readable loop, once per run, each with its own stream."""
    from .. import control

    runs = check_int("runs", runs, 1)
    gens = as_streams(rng, runs)
    learner = getattr(control, method)
    eps = [v for _, v in _each("epsilon", epsilon, runs)]
    k = [v for _, v in _each("exploration", options.get("exploration"), runs)]
    one = [
        learner(env, episodes, a, g, e, rng=gen, **{**options, "exploration": kk})
        for a, g, e, kk, gen in zip(
            [v for _, v in _each("alpha", alpha, runs)],
            [v for _, v in _each("gamma", gamma, runs)],
            eps,
            k,
            gens,
        )
    ]
    stack = {f: np.stack([getattr(r, f) for r in one]) for f in _FIELDS}
    first = one[0]
    snaps = None if first.Q_snapshots is None else np.stack([r.Q_snapshots for r in one], axis=1)
    params = {**first.params, "runs": runs}
    return ControlResult(
        method,
        first.states,
        first.actions,
        first.available,
        **stack,
        params=params,
        mdp=None,
        Q_snapshots=snaps,
        snapshot_episodes=first.snapshot_episodes,
    )


_FIELDS = ("Q", "visits", "returns", "lengths", "truncated")


class _Batch:
    """The tables of all runs, flat: row ``run * S + s`` of ``Qf`` / ``Nf`` ``(R * S, A)``."""

    def __init__(self, b: Runs) -> None:
        self.b, m = b, b.model
        R, E, S = b.R, b.E, b.Q0.shape[0]
        self.S = S
        self.Q = np.broadcast_to(b.Q0, (R, *b.Q0.shape)).copy()
        self.N = np.zeros(self.Q.shape, np.int64)
        self.Qf, self.Nf = self.Q.reshape(R * S, -1), self.N.reshape(R * S, -1)
        self.returns, self.lengths = np.zeros((R, E)), np.zeros((R, E), np.int64)
        self.truncated = np.zeros((R, E), bool)
        self.snaps = None
        if b.every is not None:
            self.snaps = np.empty((E // b.every + 1, *self.Q.shape))
            self.snaps[0] = self.Q
        self.rid, self.every = np.arange(R), np.arange(R)
        self.ends: list[tuple] = []  # (runs, episodes, returns, lengths, truncated) to fold
        self.ep, self.t, self.ret = np.zeros(R, np.intp), np.zeros(R, np.intp), np.zeros(R)
        self.zeros = np.zeros(R)
        self.s = m.start(self._env_uniforms(self.rid))
        e = b.eps
        self.eps_const = float(e[0, 0]) if np.all(e == e[0, 0]) else None
        g = b.gamma
        self.gamma = float(g[0]) if np.all(g == g[0]) else None
        ac = b.alpha_const
        self.alpha_c = float(ac[0]) if ac is not None and np.all(ac == ac[0]) else None

    def _env_uniforms(self, rid: np.ndarray) -> np.ndarray:
        """One uniform of the env's stream for each run ``rid`` (unused, and not drawn, when
        nothing in the world is random)."""
        if self.b.model.deterministic:
            return self.zeros[: rid.size]
        return self.b.env.take(rid, 1)[:, 0]

    def choose(self, idx: np.ndarray, s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Epsilon-greedy actions for the positions ``idx`` in states ``s`` (``idx=None``:
        every active run, in lockstep)."""
        rid = self.rid if idx is None else self.rid[idx]
        rows = rid * self.S + s if rows is None else rows
        v, n = self.Qf.take(rows, axis=0), None
        if self.b.k is not None:
            n = self.Nf.take(rows, axis=0)
        ep = self.ep if idx is None else self.ep[idx]
        return self._pick(rid, v, n, ep, lockstep=idx is None)

    def _pick(self, rid, v, n, ep, lockstep: bool) -> np.ndarray:
        """Epsilon-greedy on the rows ``v`` (visit counts ``n`` for the exploration function)
        of the runs ``rid`` in their episodes ``ep``."""
        b = self.b
        if b.k is not None:
            f = np.where(n > 0, v + b.k[rid, None] / np.maximum(n, 1), np.inf)
            v = np.where(v > -np.inf, f, -np.inf)
        eps = self.eps_const if self.eps_const is not None else b.eps[rid, ep]
        u = b.agent.take_all(rid, 2) if lockstep else b.agent.take(rid, 2)
        return pick(v, eps, u)

    def run_sarsa(self) -> ControlResult:
        """SARSA with one epsilon-greedy call per step for every run: ``A'`` in ``S'`` (before
        the update), or, after a terminal step, the first action of the next episode (after the
        update, as the readable loop chooses it). Every run then draws two uniforms per step,
        so the agent's streams stay in lockstep (until a time limit makes a run choose twice)."""
        b, m, S = self.b, self.b.model, self.S
        a = self.choose(None, self.s)
        while self.rid.size:
            rid, s = self.rid, self.s
            rows = rid * S + s
            s2, r = m.step(s, a, self._env_uniforms(rid))
            self.ret += r
            term = m.terminal[s2]
            self.t += 1
            ended = term | (self.t >= b.max_steps)
            n = self.Nf[rows, a] + 1
            alpha = self.alpha_c if self.alpha_c is not None else b.alpha(n, rid)
            old = self.Qf[rows, a]
            g = self.gamma if self.gamma is not None else b.gamma[rid]
            if not ended.any():  # every run goes on: A' chosen in S' before the update
                rows2 = rid * S + s2
                a2 = self.choose(None, s2, rows2)
                sample = r + g * self.Qf[rows2, a2]
                self.Nf[rows, a] = n
                self.Qf[rows, a] = old + alpha * (sample - old)
                self.s, a = s2, a2
                continue
            self.s, a = self._sarsa_step_with_ends(rows, a, s2, r, term, ended, n, alpha, old, g)
        return self._result("sarsa")

    def _sarsa_step_with_ends(self, rows, a, s2, r, term, ended, n, alpha, old, g):
        """A step in which some episodes end: one choice per run that goes on (``A'`` in ``S'``
        for a non-terminal step; the next episode's first action after a terminal one), the
        update, the episode records; a truncated run that restarts chooses again after."""
        b, m, S, rid = self.b, self.b.model, self.S, self.rid
        cont = self.ep + 1 < b.E  # another episode follows this one
        again = np.flatnonzero(ended & cont)
        s_next = s2.copy()
        s_next[again] = m.start(self._env_uniforms(rid[again]))
        rows_c = rid * S + np.where(term, s_next, s2)  # where each run chooses
        who_mask = ~term | cont  # the runs that choose now (the others end here)
        every = bool(who_mask.all())
        who = slice(None) if every else np.flatnonzero(who_mask)
        rows_w = rows_c[who]
        v = self.Qf.take(rows_w, axis=0)
        nn = self.Nf.take(rows_w, axis=0) if b.k is not None else None
        after = np.flatnonzero((term & (rows_c == rows))[who])  # restarts in the updated state
        if after.size:
            at = after if every else who[after]
            col = a[at]
            v[after, col] = old[at] + alpha_at(alpha, at) * (r[at] - old[at])
            if nn is not None:
                nn[after, col] = n[at]
        chosen = self._pick(rid[who], v, nn, (self.ep + term)[who], lockstep=b.agent.p is not None)
        if every:
            a2 = chosen
        else:
            a2 = np.zeros_like(a)
            a2[who] = chosen
        rows2 = rid * S + s2
        boot = np.where(term, 0.0, self.Qf[rows2, a2])
        sample = np.where(term, r, r + g * boot)
        self.Nf[rows, a] = n
        self.Qf[rows, a] = old + alpha * (sample - old)
        restart_tr = again[~term[again]]  # truncated, and another episode follows
        s_new, a_new = self._end(np.flatnonzero(ended), term, s_next, a2, restarted=True)
        if restart_tr.size:  # these choose their first action now, after the update
            pos = np.searchsorted(self.rid, rid[restart_tr])
            a_new[pos] = self.choose(pos, s_new[pos])
        return s_new, a_new

    def run_q_learning(self) -> ControlResult:
        """Q-learning for every run: choose ``A`` (epsilon-greedy), step, and
        ``Q(S, A) <- Q(S, A) + alpha (R + gamma max_a' Q(S', a') - Q(S, A))`` (``R`` alone when
        ``S'`` is terminal)."""
        b, m, S = self.b, self.b.model, self.S
        while self.rid.size:
            rid, s = self.rid, self.s
            rows = rid * S + s
            a = self.choose(None, s, rows)
            s2, r = m.step(s, a, self._env_uniforms(rid))
            self.ret += r
            term = m.terminal[s2]
            any_term = term.any()
            boot = self.Qf.take(rid * S + s2, axis=0).max(axis=1)
            if any_term:
                boot = np.where(term, 0.0, boot)
            g = self.gamma if self.gamma is not None else b.gamma[rid]
            sample = r + g * boot
            if any_term:
                sample = np.where(term, r, sample)
            n = self.Nf[rows, a] + 1
            self.Nf[rows, a] = n
            alpha = self.alpha_c if self.alpha_c is not None else b.alpha(n, rid)
            old = self.Qf[rows, a]
            self.Qf[rows, a] = old + alpha * (sample - old)
            self.t += 1
            ended = (self.t >= b.max_steps) | term if any_term else self.t >= b.max_steps
            if ended.any():
                s2, _ = self._end(np.flatnonzero(ended), term, s2, None)
            self.s = s2
        return self._result("q_learning")

    def _end(self, e: np.ndarray, term: np.ndarray, s, a, restarted: bool = False):
        """Record the episodes that ended at positions ``e``; restart or drop their runs
        (``restarted``: the caller has already drawn the new start states and actions)."""
        b, rid = self.b, self.rid[e]
        ep = self.ep[e]
        self.ends.append((rid, ep, self.ret[e], self.t[e], ~term[e]))
        self.ret[e], self.t[e] = 0.0, 0
        ep = ep + 1
        self.ep[e] = ep
        if self.snaps is not None:
            hit = e[ep % b.every == 0]
            self.snaps[self.ep[hit] // b.every, self.rid[hit]] = self.Q[self.rid[hit]]
        if ep.max() < b.E:
            again = e
        else:
            again = e[ep < b.E]
        if again.size and not restarted:
            s[again] = b.model.start(self._env_uniforms(self.rid[again]))
        if again.size < e.size:
            keep = self.ep < b.E
            self.rid, self.ep, self.t, self.ret = (
                x[keep] for x in (self.rid, self.ep, self.t, self.ret)
            )
            s, a = s[keep], None if a is None else a[keep]
        return s, a

    def _result(self, method: str) -> ControlResult:
        b = self.b
        rid, ep, ret, length, trunc = (np.concatenate(x) for x in zip(*self.ends))
        self.returns[rid, ep], self.lengths[rid, ep], self.truncated[rid, ep] = ret, length, trunc
        params = {**b.given, "episodes": b.E, "runs": b.R, "max_steps": b.max_steps}
        every = b.every
        return ControlResult(
            method,
            list(b.mdp.states),
            list(b.mdp.actions),
            b.mdp.available,
            self.Q,
            self.N,
            self.returns,
            self.lengths,
            self.truncated,
            params,
            b.mdp,
            self.snaps,
            None if every is None else np.arange(0, b.E + 1, every),
        )
