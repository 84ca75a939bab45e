"""Large grid worlds: build the model and solve it by value iteration (issue #15).

Each size runs in a fresh Python process, so its peak memory (``ru_maxrss``, the resident
set's high-water mark) is that of building and solving this one world and nothing else.
The grid: ``n x n`` free cells, start bottom-left, one exit +1 bottom-right, noise 0.2,
living reward -0.01, gamma 0.99 (the 50 x 50 world of ``run.py``, larger). Times are wall
clock and CPU (``process_time``); on a shared machine the CPU time is the steadier figure.

    python benchmarks/bench_grid.py [--sizes 100 300]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time


def layout(n: int) -> list[str]:
    return ["." * n] * (n - 1) + ["S" + "." * (n - 2) + "1"]


def measure(n: int) -> dict:
    """Build and solve the ``n x n`` grid in this process; times, sweeps and peak memory."""
    from rlnotes.envs import GridWorld
    from rlnotes.mdp import value_iteration

    t0, c0 = time.perf_counter(), time.process_time()
    mdp = GridWorld(layout(n), noise=0.2, living_reward=-0.01).mdp
    t1, c1 = time.perf_counter(), time.process_time()
    res = value_iteration(mdp, 0.99)
    t2, c2 = time.perf_counter(), time.process_time()
    return {
        "grid": f"{n}x{n}",
        "states": mdp.n_states,
        "model_mb": sum(a.nbytes for a in mdp.successors) / 2**20,
        "build_s": t1 - t0,
        "build_cpu_s": c1 - c0,
        "solve_s": t2 - t1,
        "solve_cpu_s": c2 - c1,
        "sweeps": res.iterations,
        "converged": res.converged,
        "sweeps_per_s": res.iterations / (t2 - t1),
        "sweeps_per_cpu_s": res.iterations / (c2 - c1),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "V_start": float(res.V[mdp.index((1, 1))]),
        "load_average_1min": os.getloadavg()[0],
    }


def run(n: int) -> dict:
    """:func:`measure` in a fresh interpreter."""
    code = f"import json, bench_grid; print(json.dumps(bench_grid.measure({n})))"
    env = {**os.environ, "PYTHONPATH": os.path.dirname(os.path.abspath(__file__))}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 300])
    args = ap.parse_args(argv)
    rows = []
    for n in args.sizes:
        row = run(n)
        rows.append(row)
        print(
            f"  {row['grid']:>7} ({row['states']} states, model {row['model_mb']:.1f} MB): "
            f"build {row['build_s']:.2f} s, value iteration {row['solve_s']:.2f} s "
            f"({row['sweeps']} sweeps, {row['sweeps_per_s']:.0f} sweeps/s; CPU "
            f"{row['build_cpu_s'] + row['solve_cpu_s']:.2f} s in all), "
            f"peak {row['peak_rss_mb']:.0f} MB; load {row['load_average_1min']:.1f}"
        )
    return rows


if __name__ == "__main__":
    main()
