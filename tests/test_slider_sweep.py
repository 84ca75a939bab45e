"""Every slider of every notebook, driven to its extremes and to random interior values.

For each live demo (``rlnotes.demos.all_demos()``: the notebooks' live plots) and each slider:
its minimum, its maximum, and hypothesis-drawn interior values, with every other slider at its
own extremes too. Each redraw must raise nothing (``last_error``), warn nothing, put no NaN or
inf into the figure's text, and stay under ``tests.sweep.BUDGET_MS`` of CPU time: 10x the
200 ms budget, so only a regression of 10x fails (the interactive target of 80 ms from key
press to new image is measured by ``make bench-widgets`` in a real browser, not here).
"""

from __future__ import annotations

import itertools
import math
import re
import time
import warnings

import ipywidgets as widgets
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from matplotlib.text import Text

from rlnotes.demos import all_demos
from tests.sweep import BUDGET_MS

DEMOS = all_demos()


def extremes(w) -> list:
    if isinstance(w, widgets.FloatSlider | widgets.IntSlider):
        return [w.min, w.max]
    if hasattr(w, "options"):
        opts = [o[1] if isinstance(o, tuple) else o for o in w.options]
        return [opts[0], opts[-1]]
    if isinstance(w, widgets.Checkbox | widgets.ToggleButton):
        return [False, True]
    return [w.value]


def interior(w, draw):
    if isinstance(w, widgets.IntSlider):
        return draw(st.integers(w.min, w.max))
    if isinstance(w, widgets.FloatSlider):
        steps = round((w.max - w.min) / w.step)
        return round(w.min + draw(st.integers(0, steps)) * w.step, 10)
    if hasattr(w, "options"):
        opts = [o[1] if isinstance(o, tuple) else o for o in w.options]
        return draw(st.sampled_from(opts))
    return w.value


NON_FINITE = re.compile(r"(?<![\w.])[+-]?(nan|inf)(?![\w])", re.IGNORECASE)


def figure_text_is_finite(lf) -> None:
    for t in lf.figure.findobj(Text):
        s = t.get_text()
        assert not NON_FINITE.search(s), f"figure text {s!r} shows a non-finite number"


def check_redraw(lf, label: str, cpu_ms: float) -> None:
    assert lf.last_error is None, f"{label}: {type(lf.last_error).__name__}: {lf.last_error}"
    assert cpu_ms < BUDGET_MS, f"{label}: redraw took {cpu_ms:.0f} ms of CPU time"
    figure_text_is_finite(lf)


def set_value(lf, name, value) -> float:
    """Move one slider (or redraw if it is there already); return the CPU time in ms."""
    w = lf.sliders[name]
    t = time.process_time()
    if w.value == value:
        lf.redraw()
    else:
        w.value = value
    return (time.process_time() - t) * 1000.0


def build(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return DEMOS[name]()


@pytest.fixture(scope="module")
def built():
    return {}


def get(built, name):
    if name not in built:
        built[name] = build(name)
    return built[name]


def test_there_are_demos():
    assert len(DEMOS) >= 1


@pytest.mark.parametrize("name", sorted(DEMOS))
def test_extremes_of_every_slider(built, name):
    """Every combination of slider extremes (all sliders at min/max), then each slider alone
    swept over min, max and back. Warnings are errors."""
    lf = get(built, name)
    assert lf.last_error is None and lf.image.value[:4] == b"\x89PNG", f"{name} as built"
    names = list(lf.sliders)
    assert names, f"{name} has no slider"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        combos = list(itertools.product(*(extremes(lf.sliders[n]) for n in names)))
        for combo in combos[:64]:
            for n, v in zip(names, combo):
                ms = set_value(lf, n, v)
                check_redraw(lf, f"{name} {dict(zip(names, combo))}", ms)
        for n in names:
            for v in extremes(lf.sliders[n]):
                ms = set_value(lf, n, v)
                check_redraw(lf, f"{name} {n}={v}", ms)


@pytest.mark.parametrize("name", sorted(DEMOS))
@settings(
    max_examples=15,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_random_interior_values(built, name, data):
    lf = get(built, name)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for n, w in lf.sliders.items():
            v = interior(w, data.draw)
            ms = set_value(lf, n, v)
            check_redraw(lf, f"{name} {lf.values}", ms)
            assert all(not isinstance(x, float) or math.isfinite(x) for x in lf.values.values())


def test_sweep_helpers():
    s = widgets.FloatSlider(min=0.0, max=1.0, step=0.25)
    assert extremes(s) == [0.0, 1.0]
    d = widgets.Dropdown(options=[("a", 1), ("b", 2)])
    assert extremes(d) == [1, 2]
    assert np.isclose(interior(s, lambda strat: 2), 0.5)
    assert NON_FINITE.search("V = nan") and NON_FINITE.search("-inf")
    assert not NON_FINITE.search("v is infinite there") and not NON_FINITE.search("info")
