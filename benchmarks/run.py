"""``make bench``: every speed figure of rlnotes in one run, printed and written as JSON.

- the bandit testbed of Sutton & Barto Fig. 2.2 against a per-step loop and a plain-numpy
  version (``bench_bandits.py``);
- cliff walking, SARSA and Q-learning, batched against one run at a time (``bench_control.py``);
- value iteration on a 50 x 50 grid world: sweeps per second, ours against a loop over states;
- 100 x 100 and 300 x 300 grid worlds built and solved, each in a fresh process: time, sweeps
  per second and peak memory (``bench_grid.py``);
- each notebook's Run All time in a fresh kernel, and the kernel's peak memory after it;
- with ``--test-command``: the README's test command (``make test``) end to end.

None of this is a timed test: the figures are for the README's performance section.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_bandits  # noqa: E402
import bench_control  # noqa: E402
import bench_grid  # noqa: E402

from rlnotes.envs import GridWorld  # noqa: E402
from rlnotes.mdp import _max_q, q_from_v, value_iteration  # noqa: E402


def machine() -> dict:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "cpus": os.cpu_count(),
        "processor": platform.machine(),
        "load_average_1min": load,
    }


def loop_value_iteration(mdp, gamma: float, sweeps: int) -> np.ndarray:
    """The textbook loop: for each sweep, for each state, for each action, for each s'."""
    S, A = mdp.n_states, mdp.n_actions
    V = np.zeros(S)
    nxt, prob, rew = mdp.successors
    succ = [[np.flatnonzero(prob[s, a]) for a in range(A)] for s in range(S)]
    for _ in range(sweeps):
        new = np.zeros(S)
        for s in range(S):
            best = None
            for a in range(A):
                if not mdp.available[s, a]:
                    continue
                q = 0.0
                for k in succ[s][a]:
                    q += prob[s, a, k] * (rew[s, a, k] + gamma * V[nxt[s, a, k]])
                best = q if best is None or q > best else best
            new[s] = 0.0 if best is None else best
        V = new
    return V


def bench_value_iteration(n: int = 50, sweeps: int = 100, loop_sweeps: int = 3) -> dict:
    layout = "\n".join(" ".join("." for _ in range(n)) for _ in range(n - 1))
    layout += "\n" + " ".join(["S"] + ["."] * (n - 2) + ["1"])
    mdp = GridWorld(layout, noise=0.2, living_reward=-0.01).mdp
    # exactly `sweeps` Bellman backups (the body of value_iteration), timed alone
    V = np.zeros(mdp.n_states)
    t = time.perf_counter()
    for _ in range(sweeps):
        V = _max_q(mdp, q_from_v(mdp, V, 0.99))
    ours = (time.perf_counter() - t) / sweeps
    t = time.perf_counter()
    V_loop = loop_value_iteration(mdp, 0.99, loop_sweeps)
    loop = (time.perf_counter() - t) / loop_sweeps
    V3 = np.zeros(mdp.n_states)
    for _ in range(loop_sweeps):
        V3 = _max_q(mdp, q_from_v(mdp, V3, 0.99))
    t = time.perf_counter()
    res = value_iteration(mdp, 0.99)
    solve = time.perf_counter() - t
    return {
        "grid": f"{n}x{n}",
        "states": mdp.n_states,
        "ours_sweeps_per_s": 1.0 / ours,
        "loop_sweeps_per_s": 1.0 / loop,
        "speedup": loop / ours,
        "loop_agrees": bool(np.allclose(V_loop, V3)),
        "full_solve_s": solve,
        "full_solve_sweeps": res.iterations,
    }


def bench_notebooks() -> list[dict]:
    import nbformat

    sys.path.insert(0, str(ROOT))
    from tools.execute_notebooks import run_in_fresh_kernel

    out = []
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        nb.cells.append(
            nbformat.v4.new_code_cell(
                # VmHWM: the kernel's own peak (ru_maxrss would carry this process's over exec)
                "print(next(ln.split()[1] for ln in open('/proc/self/status')"
                " if ln.startswith('VmHWM')))"
            )
        )
        total = run_in_fresh_kernel(nb, path.parent, timeout=300)
        rss_kb = int(nb.cells[-1].outputs[0]["text"].strip())
        out.append({"notebook": path.name, "run_all_s": total, "peak_rss_mb": rss_kb / 1024})
    return out


def bench_test_command() -> dict:
    t = time.perf_counter()
    proc = subprocess.run(["make", "test"], cwd=ROOT, capture_output=True, text=True)
    return {"make_test_s": time.perf_counter() - t, "exit_code": proc.returncode}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=str(ROOT / "artifacts" / "bench.json"))
    ap.add_argument("--test-command", action="store_true", help="also time `make test`")
    args = ap.parse_args(argv)
    figures: dict = {"machine": machine()}
    print("== bandit testbed (S&B Fig. 2.2)")
    figures["bandits"] = bench_bandits.main([])
    print("\n== cliff walking (S&B Example 6.6)")
    figures["control"] = bench_control.main([])
    print("\n== value iteration, 50 x 50 grid")
    vi = bench_value_iteration()
    figures["value_iteration"] = vi
    print(
        f"  {vi['states']} states: ours {vi['ours_sweeps_per_s']:.0f} sweeps/s, loop over states "
        f"{vi['loop_sweeps_per_s']:.2f} sweeps/s ({vi['speedup']:.0f}x); full solve "
        f"{vi['full_solve_s']:.2f} s in {vi['full_solve_sweeps']} sweeps"
    )
    print("\n== large grid worlds: build + value iteration (targets: 100 x 100 < 1 s, < 600 MB)")
    figures["large_grids"] = bench_grid.main([])
    print("\n== notebooks: Run All in a fresh kernel (target <= 5 s)")
    figures["notebooks"] = bench_notebooks()
    for row in figures["notebooks"]:
        print(
            f"  {row['notebook']:<32} {row['run_all_s']:5.2f} s   peak {row['peak_rss_mb']:.0f} MB"
        )
    if args.test_command:
        print("\n== make test (target <= 3 min)")
        figures["test_command"] = bench_test_command()
        print(f"  {figures['test_command']['make_test_s']:.0f} s, exit code "
              f"{figures['test_command']['exit_code']}")  # fmt: skip
    figures["machine"]["load_average_after"] = os.getloadavg()[0]
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(figures, indent=2, default=float))
    print(f"\nwrote {path}")
    return figures


if __name__ == "__main__":
    main()
