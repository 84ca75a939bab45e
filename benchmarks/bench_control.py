"""Benchmark of batched Q-learning and SARSA on the cliff (Sutton & Barto, Example 6.6).

Cliff walking, epsilon = 0.1, alpha = 0.5, gamma = 1, ``--runs`` (50) runs x ``--episodes``
(500) episodes, for ``rlnotes.control.sarsa`` and ``rlnotes.control.q_learning``:

1. batched: all runs in one call (``runs=50``: the fast twin, ``rlnotes.fast.control``), best
   of ``--repeat`` (default 3);
2. one run at a time: a plain Python loop over the runs calling the readable loop (one run)
   with ``rng=child_i``, the run's own stream (child ``i`` of
   ``np.random.default_rng(seed).spawn(runs)``), timed once over ``--loop-runs`` runs (default
   all) and scaled to ``--runs``. Every looped run must equal the batched run with the same
   index bit for bit (``Q``, ``returns``, ``lengths``), which is checked.

The batched call takes as many iterations as the *longest* run has steps (all runs step
together, finished runs drop out), the loop as many as all runs together: both step counts are
reported. Both clocks are recorded: CPU time of this process (``time.process_time``) and wall
time (``time.perf_counter``). On a shared, loaded machine wall times swing with the other
processes, so the targets are judged on CPU time (the load average is recorded too).
Targets: batched <= 0.4 s CPU for each method (issue #12: no slower than the engine the
twin replaced, 0.3-0.4 s), >= 20x faster than one run at a time.
Run: ``python benchmarks/bench_control.py [--json PATH]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable

import numpy as np

from rlnotes.control import q_learning, sarsa
from rlnotes.envs import cliff_walking

RUNS, EPISODES, SEED = 50, 500, 2026
ALPHA, GAMMA, EPSILON = 0.5, 1.0, 0.1


def _timed(fn: Callable[[], object]) -> tuple[float, float, object]:
    """``(cpu seconds, wall seconds, result)`` of one call."""
    c, w = time.process_time(), time.perf_counter()
    out = fn()
    return time.process_time() - c, time.perf_counter() - w, out


def _best_of(fn: Callable[[], object], repeat: int) -> tuple[float, float, object]:
    best_c = best_w = float("inf")
    out = None
    for _ in range(repeat):
        c, w, out = _timed(fn)
        best_c, best_w = min(best_c, c), min(best_w, w)
    return best_c, best_w, out


def _one_method(learner: Callable, runs: int, episodes: int, loop_runs: int, repeat: int) -> dict:
    env = cliff_walking()

    def batched():
        return learner(env, episodes, ALPHA, GAMMA, EPSILON, runs=runs, rng=SEED)

    c_batch, w_batch, res = _best_of(batched, repeat)
    kids = np.random.default_rng(SEED).spawn(runs)[:loop_runs]
    same = True

    def loop():
        return [learner(env, episodes, ALPHA, GAMMA, EPSILON, rng=k) for k in kids]

    c_loop, w_loop, singles = _timed(loop)
    for i, one in enumerate(singles):
        same &= bool(
            np.array_equal(one.Q, res.Q[i])
            and np.array_equal(one.returns, res.returns[i])
            and np.array_equal(one.lengths, res.lengths[i])
        )
    scale = runs / loop_runs
    steps = res.lengths.sum(axis=1)
    return {
        "batched_cpu_s": c_batch,
        "batched_wall_s": w_batch,
        "loop_runs": loop_runs,
        "loop_cpu_s": c_loop * scale,
        "loop_wall_s": w_loop * scale,
        "speedup_cpu": c_loop * scale / c_batch,
        "speedup_wall": w_loop * scale / w_batch,
        "loop_equals_batched_bit_for_bit": same,
        "iterations_batched": int(steps.max()),
        "steps_all_runs": int(steps.sum()),
        "mean_return_episodes_400_500": float(res.returns[:, 400:500].mean()),
    }


def main(argv: list[str] | None = None) -> dict:
    """Run the benchmark, print a summary and return the figures as a dict.

    ``argv``: command-line style options (``--json PATH``, ``--repeat N``, ``--runs N``,
    ``--episodes N``, ``--loop-runs N``); ``None`` means the defaults."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="PATH", help="also write the figures as JSON to PATH")
    ap.add_argument("--repeat", type=int, default=3, help="batched: best of this many")
    ap.add_argument("--runs", type=int, default=RUNS)
    ap.add_argument("--episodes", type=int, default=EPISODES)
    ap.add_argument("--loop-runs", type=int, default=None, help="runs timed one at a time")
    args = ap.parse_args([] if argv is None else argv)
    loop_runs = min(args.runs, args.loop_runs or args.runs)
    load_before = os.getloadavg()[0]
    methods = {}
    for name, learner in (("sarsa", sarsa), ("q_learning", q_learning)):
        methods[name] = _one_method(learner, args.runs, args.episodes, loop_runs, args.repeat)
    figures = {
        "config": {
            "env": "cliff_walking (Sutton & Barto, Example 6.6)",
            "runs": args.runs,
            "episodes": args.episodes,
            "alpha": ALPHA,
            "gamma": GAMMA,
            "epsilon": EPSILON,
            "seed": SEED,
            "repeat": args.repeat,
            "baseline": "Python loop over runs, same function with runs=1 and the run's stream",
            "load_average_1min_before": round(load_before, 2),
            "cpus": os.cpu_count(),
        },
        "methods": methods,
    }
    figures["targets_met"] = {
        f"{name}_{what}": ok
        for name, m in methods.items()
        for what, ok in (
            ("at_most_0.4s", m["batched_cpu_s"] <= 0.4),
            ("at_least_20x", m["speedup_cpu"] >= 20),
        )
    }
    print(
        f"Cliff walking, {args.runs} runs x {args.episodes} episodes, eps = {EPSILON}, "
        f"alpha = {ALPHA} (load average before: {load_before:.2f} on {os.cpu_count()} CPUs)"
    )
    for name, m in methods.items():
        print(
            f"  {name:10s} batched {m['batched_cpu_s']:.3f} s cpu / {m['batched_wall_s']:.3f} s "
            f"wall ({m['iterations_batched']} iterations) | one at a time {m['loop_cpu_s']:.2f} s"
            f" cpu / {m['loop_wall_s']:.2f} s wall ({m['steps_all_runs']} steps) | "
            f"{m['speedup_cpu']:.1f}x cpu, {m['speedup_wall']:.1f}x wall"
        )
        print(
            f"  {'':10s} bit-identical: {m['loop_equals_batched_bit_for_bit']} | mean return, "
            f"episodes 400-500: {m['mean_return_episodes_400_500']:.1f}"
        )
    print("  targets:", ", ".join(f"{k}={v}" for k, v in figures["targets_met"].items()))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(figures, fh, indent=2, ensure_ascii=False)
    return figures


if __name__ == "__main__":
    main(sys.argv[1:])
