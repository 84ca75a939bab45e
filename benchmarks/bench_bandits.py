"""Benchmark of the 10-armed testbed (Sutton & Barto, 2nd ed., Fig. 2.2).

Times, with ``time.perf_counter`` (best of ``--repeat``, default 3):

1. ``rlnotes.bandits.run_testbed`` on Fig. 2.2: epsilon = 0, 0.01, 0.1 (sample averages),
   2000 runs x 1000 steps;
2. :func:`plain_numpy_testbed`, the fastest minimal plain-numpy version written for this one
   case (epsilon-greedy, sample averages, ``Q0 = 0``, exact uniform tie-breaking): the yardstick
   ours should stay within 1.5x of. It uses the same random streams, so the curves must agree
   bit for bit, which is checked;
3. ``tests.bandit_loop.run_testbed_loop`` (pure Python, one step at a time) on ``--loop-runs``
   runs (default 20), extrapolated linearly to 2000 runs;
4. for information, Fig. 2.4 (UCB c = 2 and epsilon = 0.1, 2000 x 1000).

Wall times depend on the machine's load (recorded in the output): the ratios are the figures
to compare. Targets: ours < 1 s, <= 1.5x the plain-numpy version, >= 100x faster than the loop.
Run: ``python benchmarks/bench_bandits.py [--json PATH]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from rlnotes.bandits import UCB, EpsilonGreedy, run_testbed

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the loop reference is in tests/
from tests.bandit_loop import run_testbed_loop  # noqa: E402

RUNS, STEPS, K, SEED = 2000, 1000, 10, 2024
EPSILONS = (0.0, 0.01, 0.1)


def plain_numpy_testbed(
    epsilons: tuple[float, ...], runs: int, steps: int, k: int, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Epsilon-greedy with sample averages on the k-armed testbed, nothing else.

    Hand-optimised: arrays ``(k, M, runs)`` so that reductions over arms are elementwise
    operations on contiguous rows; random numbers drawn in cache-sized blocks of steps into
    reused buffers; the argmax as ``sum_i i [Q_i == max]`` when no column has a tie, else
    ties uniform among exact maxima through prefix sums over arms in log2(k) vector steps;
    1/n from a table; statistics per block; no validation, no result object; k < 256.
    Seeds and streams as in ``rlnotes.bandits`` (same q*, u, v, z), so the curves must come
    out identical. Returns ``(mean_reward, optimal_action)``, each ``(M, steps)``.
    """
    root = np.random.SeedSequence(int(np.random.default_rng(seed).integers(2**63)))
    g_q, g_u, g_v, g_z = (np.random.Generator(np.random.SFC64(s)) for s in root.spawn(4))
    q = g_q.standard_normal((runs, k))
    M, n = len(epsilons), len(epsilons) * runs
    eps = np.array(epsilons)[:, None]
    Q, N = np.zeros((k, M, runs)), np.zeros((k, M, runs), dtype=np.int32)
    Qf, Nf = Q.reshape(-1), N.reshape(-1)
    qf = np.ascontiguousarray(np.broadcast_to(q.T[:, None, :], (k, M, runs))).reshape(-1)
    qmax = q.max(axis=1)
    inv = np.zeros(steps + 1)
    inv[1:] = 1.0 / np.arange(1, steps + 1)
    cols = np.arange(n).reshape(M, runs)
    shifts = [1 << i for i in range((k - 1).bit_length())]
    arms = np.arange(k, dtype=np.uint8)
    B = max(1, (1 << 16) // n)
    U, V, Z = np.empty((B, runs)), np.empty((B, runs)), np.empty((B, runs))
    explore, rand_arm = np.empty((B, M, runs), dtype=bool), np.empty((B, runs), dtype=np.intp)
    qa, eq, le = np.empty((B, M, runs)), np.empty((k, M, runs), bool), np.empty((k, M, runs), bool)
    m, a, idx = np.empty((M, runs)), np.empty((M, runs), np.intp), np.empty((M, runs), np.intp)
    c = eq.view(np.uint8)
    reward, optimal = np.empty((M, steps)), np.empty((M, steps))
    for t0 in range(0, steps, B):
        nb = min(B, steps - t0)
        g_u.random(out=U[:nb])
        g_v.random(out=V[:nb])
        g_z.standard_normal(out=Z[:nb])
        np.less(U[:nb, None, :], eps, out=explore[:nb])
        np.minimum(V[:nb] * k, k - 1, out=rand_arm[:nb], casting="unsafe")
        for i in range(nb):
            np.maximum.reduce(Q, axis=0, out=m)
            np.equal(Q, m, out=eq)
            n_max = np.add.reduce(c, axis=0, dtype=np.uint8)
            if n_max.max() == 1:  # no ties: the index of the maximum is sum_i i [Q_i == max]
                a[...] = np.einsum("i,i...->...", arms, c)
            else:
                for shift in shifts:
                    c[shift:] += c[:-shift]  # c[i] = number of maxima among arms 0..i
                j = (V[i] * n_max).astype(np.uint8)  # take the j-th maximum, j = floor(v m)
                np.less_equal(c, j, out=le)
                a[...] = np.add.reduce(le.view(np.uint8), axis=0, dtype=np.uint8)
            np.copyto(a, rand_arm[i], where=explore[i])
            np.multiply(a, n, out=idx)
            idx += cols
            qf.take(idx, out=qa[i], mode="clip")
            Na = Nf.take(idx, mode="clip")
            Na += 1
            Nf[idx] = Na
            Qa = Qf.take(idx, mode="clip")
            Qf[idx] = Qa + inv.take(Na, mode="clip") * (qa[i] + Z[i] - Qa)
        reward[:, t0 : t0 + nb] = ((qa[:nb].sum(axis=2) + Z[:nb].sum(axis=1)[:, None]) / runs).T
        optimal[:, t0 : t0 + nb] = np.count_nonzero(qa[:nb] == qmax, axis=2).T / runs
    return reward, optimal


def best_of(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv: list[str] | None = None) -> dict:
    """Run the benchmark, print a summary and return the figures as a dict.

    ``argv``: command-line style options (``--json PATH``, ``--repeat N``, ``--loop-runs N``);
    ``None`` means the defaults (the command line is read only when run as a script)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="PATH", help="also write the figures as JSON to PATH")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many (default 3)")
    ap.add_argument("--loop-runs", type=int, default=20, help="runs for the pure-Python loop")
    args = ap.parse_args([] if argv is None else argv)
    load_before = os.getloadavg()[0]

    methods = [EpsilonGreedy(e) for e in EPSILONS]
    t_ours = t_plain = float("inf")
    for _ in range(args.repeat):  # interleaved, so both see the same machine load
        t, ours = best_of(lambda: run_testbed(methods, RUNS, STEPS, K, rng=SEED), 1)
        t_ours = min(t_ours, t)
        t, plain = best_of(lambda: plain_numpy_testbed(EPSILONS, RUNS, STEPS, K, SEED), 1)
        t_plain = min(t_plain, t)
    same_choices = bool(np.array_equal(ours.optimal_action, plain[1]))
    same_rewards = bool(np.array_equal(ours.mean_reward, plain[0]))
    t_loop, loop = best_of(
        lambda: run_testbed_loop(methods, args.loop_runs, STEPS, K, rng=SEED), args.repeat
    )
    t_loop_full = t_loop * RUNS / args.loop_runs
    t_ucb, _ = best_of(
        lambda: run_testbed([UCB(2), EpsilonGreedy(0.1)], RUNS, STEPS, K, rng=SEED), args.repeat
    )
    last = slice(STEPS - 100, STEPS)
    figures = {
        "config": {
            "methods": [m.label for m in methods],
            "runs": RUNS,
            "steps": STEPS,
            "k": K,
            "seed": SEED,
            "repeat": args.repeat,
            "load_average_1min_before": round(load_before, 2),
            "cpus": os.cpu_count(),
        },
        "run_testbed_s": t_ours,
        "plain_numpy_s": t_plain,
        "ratio_to_plain_numpy": t_ours / t_plain,
        "plain_numpy_same_optimal_action": same_choices,
        "plain_numpy_same_mean_reward": same_rewards,
        "loop_runs": args.loop_runs,
        "loop_s": t_loop,
        "loop_extrapolated_s": t_loop_full,
        "speedup_vs_loop": t_loop_full / t_ours,
        "run_testbed_fig24_ucb_s": t_ucb,
        "last100_mean_reward": dict(
            zip(ours.labels, ours.mean_reward[:, last].mean(axis=1).round(4).tolist(), strict=True)
        ),
        "last100_optimal_action": dict(
            zip(
                ours.labels,
                ours.optimal_action[:, last].mean(axis=1).round(4).tolist(),
                strict=True,
            )
        ),
        "loop_last100_mean_reward": loop.mean_reward[:, last].mean(axis=1).round(4).tolist(),
    }
    figures["targets_met"] = {
        "under_1s": t_ours < 1.0,
        "within_1.5x_plain_numpy": figures["ratio_to_plain_numpy"] <= 1.5,
        "at_least_100x_loop": figures["speedup_vs_loop"] >= 100,
    }
    print(
        f"Fig. 2.2 testbed: 3 methods x {RUNS} runs x {STEPS} steps, wall time best of "
        f"{args.repeat} (load average before: {load_before:.2f} on {os.cpu_count()} CPUs)"
    )
    print(f"  rlnotes.bandits.run_testbed    {t_ours:8.3f} s")
    print(
        f"  plain numpy (eps-greedy only)  {t_plain:8.3f} s   ours / plain = "
        f"{figures['ratio_to_plain_numpy']:.2f}; same choices: {same_choices}, "
        f"same rewards: {same_rewards}"
    )
    print(
        f"  pure-Python loop               {t_loop:8.3f} s for {args.loop_runs} runs, "
        f"extrapolated (x{RUNS / args.loop_runs:g}) to {RUNS} runs: {t_loop_full:.1f} s; "
        f"ours is {figures['speedup_vs_loop']:.0f}x faster"
    )
    print(f"  Fig. 2.4 (UCB c = 2, eps = 0.1) {t_ucb:7.3f} s")
    for label in ours.labels:
        print(
            f"  {label:16s} last 100 steps: reward {figures['last100_mean_reward'][label]:.3f}, "
            f"optimal action {figures['last100_optimal_action'][label]:.1%}"
        )
    print("  targets:", ", ".join(f"{k}={v}" for k, v in figures["targets_met"].items()))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(figures, fh, indent=2, ensure_ascii=False)
    return figures


if __name__ == "__main__":
    main(sys.argv[1:])
