"""One slider sweep for the per-notebook demo tests (the full sweep is test_slider_sweep.py).

Moves a slider through min, max and a few interior values; every redraw must raise nothing,
warn nothing and stay under ``BUDGET_MS`` of CPU time. That bound is not the latency target
(80 ms from key press to new image, measured by ``make bench-widgets``; 200 ms of CPU per
redraw in the lecture notebooks): it is 10x that, so it catches a regression of an order of
magnitude and never a busy machine (a 293 ms redraw was seen on an unchanged tree). Time
belongs in benchmarks; CPU time, not wall-clock, so other processes count for little.
"""

from __future__ import annotations

import time
import warnings

#: 10 x the 200 ms CPU a redraw may take: only a regression of 10x fails a test.
BUDGET_MS = 2000.0


def sweep_values(slider) -> list:
    lo, hi = slider.min, slider.max
    if isinstance(slider.value, int):
        return [lo, hi, lo + 1, (lo + hi) // 2, hi - 1, lo]
    return [lo, hi, 0.07, 0.5, 0.93, lo]


def move(lf, name, value) -> float:
    """Set slider ``name`` of LiveFigure ``lf`` to ``value``; return the redraw's CPU ms."""
    start = time.process_time()
    lf.sliders[name].value = value
    return 1000.0 * (time.process_time() - start)


def sweep(lf, name, values=None, budget_ms: float = BUDGET_MS):
    """Sweep slider ``name`` over ``values`` (default :func:`sweep_values`); return it."""
    slider = lf.sliders[name]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for v in sweep_values(slider) if values is None else values:
            ms = move(lf, name, v)
            assert lf.last_error is None, f"{name}={v}: {lf.last_error!r}"
            assert ms < budget_ms, f"{name}={v}: {ms:.0f} ms of CPU"
    return slider
