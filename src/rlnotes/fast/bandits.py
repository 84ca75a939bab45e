"""The fast twin of the bandit loop: every run (and every method) of the testbed at once.

:func:`rlnotes.bandits.simple_bandit` is the loop a student reads (S&B's "A simple bandit
algorithm", one run, one step at a time). :func:`testbed` plays the same steps for every run and
method as arrays, from the same streams (``explore``, ``choice``, ``noise``, each drawn step by
step), so that run 0 equals :func:`~rlnotes.bandits.simple_bandit` bit for bit
(tests/test_bandits.py). :func:`rlnotes.bandits.run_testbed` calls it.
"""

from __future__ import annotations

import math

import numpy as np

from ..bandits import STEP_STREAMS, UCB, EpsilonGreedy, Method, Setup, bandit_streams

__all__ = ["testbed"]


def testbed(s: Setup) -> tuple[np.ndarray, ...]:
    """``(reward, optimal, regret, counts)`` of ``s.methods``, one row per method in their
    order (played with the EpsilonGreedy ones first)."""
    order = sorted(range(len(s.methods)), key=lambda i: isinstance(s.methods[i], UCB))
    back = np.argsort(order)
    return tuple(a[back] for a in _Vectorised(s, [s.methods[i] for i in order]).run())


class _ArgmaxTies:
    """Index along axis 0 of ``V`` (``(k, *shape)``) of the maximum, ties uniformly at random:
    among the ``m`` entries equal to the maximum (ascending index) the ``floor(m u)``-th.

    With ``e[i] = [V[i] == max]``: if every column has one maximum, the index is
    ``sum_i i e[i]``. Otherwise ``c[i]`` = number of maxima among ``0..i`` (prefix sums in
    ``log2 k`` vector steps) and the index is the number of ``i`` with ``c[i] <= floor(m u)``.
    Buffers are kept between calls."""

    def __init__(self, k: int, shape: tuple[int, ...]) -> None:
        self.k, self.ct = k, (np.uint8 if k < 256 else np.int64)
        self.m = np.empty(shape)
        self.eq = np.empty((k, *shape), dtype=bool)
        self.c = self.eq.view(np.uint8) if self.ct is np.uint8 else np.empty((k, *shape), self.ct)
        self.le = np.empty((k, *shape), dtype=bool)
        self.arange = np.arange(k, dtype=self.ct)

    def __call__(self, V: np.ndarray, u: np.ndarray, out: np.ndarray) -> np.ndarray:
        k, c = self.k, self.c
        np.maximum.reduce(V, axis=0, out=self.m)
        np.equal(V, self.m, out=self.eq)
        if self.ct is not np.uint8:
            c[...] = self.eq
        m = np.add.reduce(c, axis=0, dtype=self.ct)  # number of maxima per column
        if m.max() == 1:  # no ties anywhere (the usual case after the first steps)
            out[...] = np.einsum("i,i...->...", self.arange, c)
            return out
        shift = 1
        while shift < k:
            c[shift:] += c[:-shift]  # numpy buffers the overlapping operand
            shift *= 2
        j = (u * m).astype(self.ct)  # u <= 1 - 2**-53 gives u * m < m: j < m
        np.less_equal(c, j, out=self.le)
        out[...] = np.add.reduce(self.le.view(np.uint8), axis=0, dtype=self.ct)
        return out


class _Vectorised:
    """All methods at once: arrays ``(k, M, runs)``, EpsilonGreedy columns first, then UCB.

    Per step, with ``idx`` the flat positions of the chosen arms: ``q*(A) = q[idx]``,
    ``N[idx] += 1`` and ``Q[idx] += step (R - Q[idx])``; ``1/n`` and ``sqrt(n)`` come from
    exact tables (the same floats as the loop's ``1.0 / n`` and ``math.sqrt(n)``)."""

    def __init__(self, s: Setup, methods: list[Method]) -> None:
        self.s, M, runs, k = s, len(methods), s.runs, s.k
        self.M, self.me = M, sum(isinstance(m, EpsilonGreedy) for m in methods)
        me = self.me
        self.eps = np.array([m.epsilon for m in methods[:me]]).reshape(me, 1)
        self.explores = bool(np.any(self.eps > 0))
        self.sample_avg = np.array([m.alpha is None for m in methods]).reshape(M, 1)
        self.alpha = np.array([m.alpha or 0.0 for m in methods]).reshape(M, 1)
        self.all_sample_avg = bool(self.sample_avg.all())
        self.c = np.array([m.c for m in methods[me:]]).reshape(M - me, 1)
        self.Q = np.empty((k, M, runs))
        self.Q[...] = np.array([getattr(m, "Q0", 0.0) for m in methods]).reshape(M, 1)
        self.N = np.zeros((k, M, runs), dtype=np.int32 if s.steps < 2**31 else np.int64)
        self.S = np.zeros((k, M - me, runs))  # sqrt(N) of the UCB columns
        q3 = np.broadcast_to(s.q_star.T[:, None, :], (k, M, runs))
        self.qf = np.ascontiguousarray(q3).reshape(-1)
        self.qmax = s.q_star.max(axis=1)
        n = np.arange(s.steps + 1, dtype=float)
        self.inv = np.divide(1.0, n, out=np.zeros_like(n), where=n > 0)
        self.sqrt = np.sqrt(n)
        self.cols = np.arange(M * runs).reshape(M, runs)
        self.cols_ucb = np.arange((M - me) * runs).reshape(M - me, runs)
        self.A = np.empty((M, runs), dtype=np.intp)
        self.idx = np.empty((M, runs), dtype=np.intp)
        self.ties_eps = _ArgmaxTies(k, (me, runs))
        self.ties_ucb = _ArgmaxTies(k, (M - me, runs))
        self.buf = {"N": np.empty((M, runs), self.N.dtype), "step": np.empty((M, runs))}
        self.buf |= {"Q": np.empty((M, runs)), "d": np.empty((M, runs))}

    def run(self) -> tuple[np.ndarray, ...]:
        s, M, runs, me = self.s, self.M, self.s.runs, self.me
        gens = bandit_streams(s)
        block = max(1, min(s.steps, (1 << 16) // (M * runs)))  # steps per block, cache-sized
        u = {name: np.empty((block, runs)) for name in STEP_STREAMS}
        ra = np.empty((block, runs), dtype=np.intp)
        explore = np.empty((block, me, runs), dtype=bool)
        qa = np.empty((block, M, runs))
        reward, optimal, regret = (np.empty((M, s.steps)) for _ in range(3))
        qmax_sum = self.qmax.sum()
        for t0 in range(0, s.steps, block):
            nb = min(block, s.steps - t0)
            z = u["noise"][:nb]
            gens["explore"].random(out=u["explore"][:nb])
            gens["choice"].random(out=u["choice"][:nb])
            gens["noise"].standard_normal(out=z)
            if s.sigma != 1.0:
                z *= s.sigma
            np.less(u["explore"][:nb, None, :], self.eps, out=explore[:nb])
            np.minimum(u["choice"][:nb] * s.k, s.k - 1, out=ra[:nb], casting="unsafe")
            for i in range(nb):
                self._step(t0 + i + 1, explore[i], ra[i], u["choice"][i], z[i], qa[i])
            # per step: mean of R = q*(A) + z, of [q*(A) = max q*], of max q* - q*(A)
            sl = slice(t0, t0 + nb)
            qa_sum = qa[:nb].sum(axis=2).T
            reward[:, sl] = (qa_sum + z.sum(axis=1)) / runs
            optimal[:, sl] = np.count_nonzero(qa[:nb] == self.qmax, axis=2).T / runs
            regret[:, sl] = (qmax_sum - qa_sum) / runs
        return reward, optimal, regret, self.N.transpose(1, 2, 0).astype(np.int64)

    def _step(self, t, explore, ra, v, z, qa) -> None:
        """Choose ``A``, pull (``R = q*(A) + z``; ``qa`` receives ``q*(A)``), update."""
        me, A, idx, k = self.me, self.A, self.idx, self.s.k
        if me:
            self.ties_eps(self.Q[:, :me], v, A[:me])
            if self.explores:
                np.copyto(A[:me], ra, where=explore)
        if me < self.M:
            if t <= k:  # untried arms first: at step t every run has tried t - 1 arms
                V = self.N[:, me:] == 0
            else:
                V = self.c * math.sqrt(math.log(t)) / self.S + self.Q[:, me:]
            self.ties_ucb(V, v, A[me:])
        np.multiply(A, A.size, out=idx)
        idx += self.cols
        Nf, Qf, b = self.N.reshape(-1), self.Q.reshape(-1), self.buf
        self.qf.take(idx, out=qa, mode="clip")  # indices are valid: "clip" skips the checks
        Na = Nf.take(idx, out=b["N"], mode="clip")
        Na += 1
        Nf[idx] = Na
        step = self.inv.take(Na, out=b["step"], mode="clip")
        if not self.all_sample_avg:
            step = np.where(self.sample_avg, step, self.alpha)
        Qa = Qf.take(idx, out=b["Q"], mode="clip")
        d = np.add(qa, z, out=b["d"])  # R
        d -= Qa
        d *= step
        Qa += d
        Qf[idx] = Qa
        if me < self.M:
            iu = A[me:] * self.cols_ucb.size + self.cols_ucb
            self.S.reshape(-1)[iu] = self.sqrt.take(Na[me:], mode="clip")
