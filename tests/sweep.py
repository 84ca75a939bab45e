"""The CPU bound of a redraw in the slider tests (test_slider_sweep.py and the demo tests).

Each redraw there must raise nothing, warn nothing and stay under ``BUDGET_MS`` of CPU time.
That bound is not the latency target (80 ms from key press to new image, measured by
``make bench-widgets``; 200 ms of CPU per redraw in the lecture notebooks): it is 10x that, so
it catches a regression of an order of magnitude and never a busy machine (a 293 ms redraw was
seen on an unchanged tree). Time belongs in benchmarks; CPU time, not wall-clock, so other
processes count for little.
"""

from __future__ import annotations

#: 10 x the 200 ms CPU a redraw may take: only a regression of 10x fails a test.
BUDGET_MS = 2000.0


def time_redraws(figure, name: str, values) -> list[float]:
    """Set slider ``name`` of the live ``figure`` to each value in turn; the redraw times (ms)."""
    slider = figure.sliders[name]
    before = len(figure.redraw_ms)
    for value in values:
        slider.value = value
    return figure.redraw_ms[before:]
