"""Slider -> new image latency in a real JupyterLab + headless Chromium (``make bench-widgets``).

For every slider of every notebook (the fixture ``tests/browser/fixtures/slider_fixture.ipynb``
first, then ``notebooks/*.ipynb``): one warm-up move, then ``--moves`` key presses (ArrowRight;
ArrowLeft once the right end is reached), each timed *inside the page*: a capture-phase
``keydown`` listener stores ``performance.now()``, a ``MutationObserver`` on the slider's cell
output area stores the time an ``img`` ``src`` changes (a new image), and ``img.decode()`` the
time it is decoded. Reported: median and p90 of key -> new src, and of key -> decoded.

Baseline, in the same run: a notebook built on the fly in a temporary folder that draws the same
kind of figure as the fixture (the recipe's 4x3 grid world: coloured cells, 11 value labels,
policy arrows, colour bar, title; 6 x 4.5 in at 100 dpi) the naive way, ``interactive_output``
with a new ``plt.subplots`` + ``plt.show()`` per move. It is a generic comparable figure, not a
copy of each notebook's own figure: it compares the fixture's way of redrawing (a persistent
``Figure`` into an ``ipywidgets.Image``) with the naive one, and gives a scale for the
lecture notebooks' numbers.

    python benchmarks/widgets.py [--moves 15] [--json artifacts/bench-widgets.json] [--only 04_]

The JSON (written by default) holds ``meta`` (CPUs, load average), ``baseline`` (the naive
notebook's rows of this run) and ``results`` (every row, the baseline included).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import nbformat
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # the page driver lives with the browser tests

from rlnotes.cli.labserver import LabServer  # noqa: E402
from tests.browser.driver import BROWSER_SETTINGS, LabPage, launch_chromium  # noqa: E402

FIXTURE_DIR = REPO / "tests" / "browser" / "fixtures"

BASELINE_CODE = '''\
%matplotlib inline
import ipywidgets as widgets
import matplotlib.pyplot as plt
import numpy as np

WALL, EXITS = (2, 2), {(4, 3): 1.0, (4, 2): -1.0}
CELLS = [(x, y) for y in (3, 2, 1) for x in (1, 2, 3, 4) if (x, y) != WALL]
MOVES = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
FREE = [c for c in CELLS if c not in EXITS]


def values(gamma):
    return {c: EXITS.get(c, gamma ** (abs(4 - c[0]) + abs(3 - c[1]))) for c in CELLS}


def greedy(v, cell):
    nxt = {a: (cell[0] + dx, cell[1] + dy) for a, (dx, dy) in MOVES.items()}
    return max(MOVES, key=lambda a: v.get(nxt[a], -np.inf))


def draw(gamma):
    """The naive way: a new figure per move, shown by the inline backend."""
    v = values(gamma)
    grid = np.full((3, 4), np.nan)
    for (x, y), value in v.items():
        grid[3 - y, x - 1] = value
    fig, ax = plt.subplots(figsize=(6, 4.5), dpi=100)
    mesh = ax.imshow(grid, cmap="RdYlGn", vmin=-1, vmax=1)
    fig.colorbar(mesh, ax=ax, label="V(s)")
    for (x, y), value in v.items():
        ax.text(x - 1, 3 - y + 0.3, f"{value:.2f}", ha="center", va="center")
    u, w = zip(*(MOVES[greedy(v, c)] for c in FREE))
    ax.quiver([c[0] - 1 for c in FREE], [3 - c[1] for c in FREE], u, w, scale=8, width=0.01)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"gamma = {gamma:.2f}")
    plt.show()


slider = widgets.FloatSlider(value=0.9, min=0.5, max=1.0, step=0.01, description="gamma")
widgets.VBox([slider, widgets.interactive_output(draw, {"gamma": slider})])
'''


def write_baseline(folder: Path) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(BASELINE_CODE)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    path = folder / "naive_interactive_output.ipynb"
    nbformat.write(nb, path)
    return path


def serve_root(tmp: Path) -> Path:
    """A served folder: links to the repo's notebooks/ and the fixtures, plus the baseline."""
    root = tmp / "root"
    (root / "baseline").mkdir(parents=True)
    (root / "notebooks").symlink_to(REPO / "notebooks", target_is_directory=True)
    (root / "fixtures").symlink_to(FIXTURE_DIR, target_is_directory=True)
    write_baseline(root / "baseline")
    return root


def timed_moves(lab: LabPage, i: int, moves: int, timeout: float = 15.0) -> list[dict]:
    """``moves`` (+1 warm-up) key presses on slider ``i``, timed in the page. Milliseconds."""
    lab.page.evaluate("(i) => window.__rlnotes.startTimer(i)", i)
    key, samples = "ArrowRight", []
    try:
        for k in range(moves + 1):
            if not lab.press(i, key, timeout=1.0):
                key = "ArrowLeft" if key == "ArrowRight" else "ArrowRight"
                if not lab.press(i, key, timeout=1.0):
                    raise RuntimeError(f"slider {i} does not move")
            lab.page.wait_for_function(
                "() => window.__rlnotes.timer.t1 !== null && window.__rlnotes.timer.t2 !== null",
                polling=20,
                timeout=timeout * 1000,
            )
            t = lab.page.evaluate("() => window.__rlnotes.timer")
            if k:  # k == 0 is the warm-up
                samples.append({"src": t["t1"] - t["t0"], "decoded": t["t2"] - t["t0"]})
            lab.page.wait_for_timeout(100)  # let the kernel settle between moves
    finally:
        lab.page.evaluate("() => window.__rlnotes.stopTimer && window.__rlnotes.stopTimer()")
    return samples


def summarise(samples: list[float]) -> dict[str, float]:
    return {
        "median_ms": round(statistics.median(samples), 1),
        "p90_ms": round(float(np.percentile(samples, 90)), 1),
    }


def bench_notebook(lab: LabPage, relpath: str, kind: str, moves: int) -> list[dict]:
    lab.open(relpath)
    lab.run_all(timeout=180)
    errors = lab.unexplained_errors()
    if errors:
        print(f"  {relpath}: errors, skipped: {errors}", file=sys.stderr)
        return []
    count = lab.find_sliders(lab.kernel_report()["sliders"])
    rows = []
    for i in range(count):
        state = lab.slider_state(i)
        if state["disabled"] or not state["visible"]:
            continue
        if not state["imgs"]:
            print(f"  {relpath} slider {i}: no image in its output area, skipped", file=sys.stderr)
            continue
        try:
            samples = timed_moves(lab, i, moves)
        except Exception as err:  # a slider that never redraws: report, go on
            print(f"  {relpath} slider {i}: {type(err).__name__}: {err}", file=sys.stderr)
            continue
        src = [s["src"] for s in samples]
        decoded = [s["decoded"] for s in samples]
        rows.append(
            {
                "notebook": relpath,
                "kind": kind,
                "slider": i,
                "description": state["description"],
                "cell": state["cell"],
                "moves": len(samples),
                **summarise(src),
                **{f"decoded_{k}": v for k, v in summarise(decoded).items()},
                "samples_ms": [round(x, 1) for x in src],
            }
        )
    return rows


def print_table(rows: list[dict]) -> None:
    header = (
        f"{'notebook':<40} {'kind':<8} {'slider':<14} {'n':>3} {'median':>7} {'p90':>7}"
        f" {'decoded':>8} {'p90':>7}"
    )
    print(header)
    print("-" * len(header))
    for r in rows:
        label = f"{r['slider']} {r['description']}"[:14]
        print(
            f"{r['notebook']:<40} {r['kind']:<8} {label:<14} {r['moves']:>3}"
            f" {r['median_ms']:>7.1f} {r['p90_ms']:>7.1f}"
            f" {r['decoded_median_ms']:>8.1f} {r['decoded_p90_ms']:>7.1f}"
        )
    print("ms from key press to a new img src (median, p90) and to that image decoded")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--moves", type=int, default=15, help="timed moves per slider (>= 10)")
    parser.add_argument(
        "--json", type=Path, default=REPO / "artifacts" / "bench-widgets.json", help="results"
    )
    parser.add_argument("--no-baseline", action="store_true", help="skip the naive baseline")
    parser.add_argument(
        "--only", metavar="PATTERN", help="only the notebooks whose file name contains PATTERN"
    )
    args = parser.parse_args(argv)
    if args.moves < 10:
        parser.error("--moves must be >= 10")
    from playwright.sync_api import sync_playwright

    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="rlnotes-bench-") as tmp:
        root = serve_root(Path(tmp))
        targets = [("fixtures/slider_fixture.ipynb", "fixture")]
        if not args.no_baseline:
            targets.append(("baseline/naive_interactive_output.ipynb", "baseline"))
        targets += [
            (f"notebooks/{p.name}", "notebook")
            for p in sorted((REPO / "notebooks").glob("*.ipynb"))
            if args.only is None or args.only in p.name
        ]
        rows: list[dict] = []
        server = LabServer(root, expose_app=True, settings_overrides=BROWSER_SETTINGS)
        with server, sync_playwright() as pw:
            context = launch_chromium(pw, Path(tmp) / "chromium-profile")
            try:
                for relpath, kind in targets:
                    print(f"  {relpath} ...", file=sys.stderr, flush=True)
                    page = context.new_page()
                    try:
                        rows += bench_notebook(LabPage(page, server), relpath, kind, args.moves)
                    finally:
                        page.close()
                        server.shutdown_kernels()
            finally:
                context.close()
    print_table(rows)
    elapsed = time.monotonic() - start
    print(
        f"\n{len(rows)} slider(s), {args.moves} moves each, {elapsed:.0f} s; {os.cpu_count()} CPUs"
    )
    args.json.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "cpus": os.cpu_count(),
        "platform": platform.platform(),
        "moves": args.moves,
        "load_average_1min": os.getloadavg()[0],
    }
    baseline = [r for r in rows if r["kind"] == "baseline"]  # the naive way, same run
    out = {"meta": meta, "baseline": baseline, "results": rows}
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.json}")
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main())
