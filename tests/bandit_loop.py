"""The testbed as plain loops over runs of the readable :func:`rlnotes.bandits.simple_bandit`:
the reference the fast twin (:mod:`rlnotes.fast.bandits`) is tested against, and the baseline
of ``benchmarks/bench_bandits.py``. Test tooling: not part of the package."""

from __future__ import annotations

import numpy as np

from rlnotes.bandits import _finish, _setup, bandit_streams, simple_bandit


def run_testbed_loop(
    methods, runs=2000, steps=1000, k=None, rng=None, *, q_star=None, reward_std=1.0
):
    """:func:`rlnotes.bandits.run_testbed` one run and one step at a time. Same ``q*`` and the
    same streams (drawn one number at a time), so with ``runs=1`` the result equals
    ``run_testbed``'s bit for bit; with more runs the loop takes each run's numbers
    consecutively (the twin takes them step by step), so they then agree in distribution only
    (run 0 still matches)."""
    s = _setup(methods, runs, steps, k, rng, q_star, reward_std)
    M = len(s.methods)
    sums = np.zeros((3, M, s.steps))  # sums over runs of R, [optimal], max q* - q*(A)
    counts = np.empty((M, s.runs, s.k), dtype=np.int64)
    for m, method in enumerate(s.methods):
        streams = bandit_streams(s)
        for run in range(s.runs):
            *curves, counts[m, run] = simple_bandit(
                method, s.q_star[run].tolist(), s.steps, streams, s.sigma
            )
            sums[:, m] += curves
    return _finish(s, *(sums / s.runs), counts)
