"""The README's performance tables, in Markdown, from the benchmarks' JSON files.

``python benchmarks/readme_tables.py`` (after ``make bench`` and ``make bench-widgets``) prints
the table of ``artifacts/bench.json`` and the slider table of ``artifacts/bench-widgets.json``
with their date, machine and load average, for pasting into README "Performance".
"""

from __future__ import annotations

import datetime
import json
import sys
from pathlib import Path

ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"


def _stamp(path: Path) -> str:
    return datetime.date.fromtimestamp(path.stat().st_mtime).isoformat()


def bench_table(path: Path = ARTIFACTS / "bench.json") -> str:
    """``make bench``: the testbed, cliff walking, value iteration, large grids, Run All."""
    b = json.loads(path.read_text())
    m, band, ctl = b["machine"], b["bandits"], b["control"]["methods"]
    rows = [
        (
            "bandit testbed, S&B Fig. 2.2 (3 methods x 2000 runs x 1000 steps)",
            f"{band['run_testbed_s']:.2f} s, {band['ratio_to_plain_numpy']:.2f}x plain numpy,"
            f" {band['speedup_vs_loop']:.0f}x the readable loop",
        ),
    ]
    for name, r in ctl.items():
        rows.append(
            (
                f"cliff walking, 50 runs x 500 episodes, {name} (fast twin)",
                f"{r['batched_cpu_s']:.2f} s CPU, {r['speedup_cpu']:.0f}x the readable loop,"
                f" bit-identical: {r['loop_equals_batched_bit_for_bit']}",
            )
        )
    vi = b["value_iteration"]
    speed = f"{vi['ours_sweeps_per_s']:.0f} sweeps/s, {vi['speedup']:.0f}x a loop over states"
    rows.append((f"value iteration, {vi['grid']} grid ({vi['states']} states)", speed))
    for g in b["large_grids"]:
        took = (
            f"build {g['build_s']:.2f} s + solve {g['solve_s']:.2f} s ({g['sweeps']} sweeps,"
            f" {g['sweeps_per_s']:.0f} sweeps/s), peak {g['peak_rss_mb']:.0f} MB"
        )
        rows.append((f"{g['grid']} grid ({g['states']} states): build + value iteration", took))
    runs = b["notebooks"]
    peaks = [r["peak_rss_mb"] for r in runs]
    times = "; ".join(f"{r['notebook'][:2]}: {r['run_all_s']:.1f} s" for r in runs)
    rows.append(
        (
            "Run All in a fresh kernel (kernel start included), peak kernel memory",
            f"{times}; {min(peaks):.0f}-{max(peaks):.0f} MB",
        )
    )
    head = (
        f"`make bench`, {_stamp(path)}: {m['cpus']} cores, Python {m['python']}, numpy"
        f" {m['numpy']}, load average {m['load_average_1min']:.1f} before,"
        f" {m['load_average_after']:.1f} after.\n\n"
    )
    return head + "| what | figure |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)


def slider_table(path: Path = ARTIFACTS / "bench-widgets.json") -> str:
    """``make bench-widgets``: median / p90 per slider and the naive baseline of the same run."""
    d = json.loads(path.read_text())
    base = d["baseline"][0]
    head = (
        f"`make bench-widgets`, {_stamp(path)}: {d['meta']['cpus']} cores,"
        f" {d['meta']['moves']} moves per slider, load average"
        f" {d['meta']['load_average_1min']:.1f} at the end; the naive baseline took"
        f" {base['median_ms']:.0f} / {base['p90_ms']:.0f} ms in the same run.\n\n"
    )
    lines = ["| notebook | slider | median | p90 |", "|---|---|---|---|"]
    for r in d["results"]:
        if r["kind"] == "notebook":
            name = Path(r["notebook"]).stem
            lines.append(
                f"| {name} | {r['description']} | {r['median_ms']:.0f} | {r['p90_ms']:.0f} |"
            )
    return head + "\n".join(lines)


def main() -> int:
    print(bench_table(), end="\n\n")
    print(slider_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
