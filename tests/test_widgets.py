"""Tests of rlnotes.widgets: one look for the sliders, a live figure that redraws in place.

The realistic live figure is the 4x3 world of Russell & Norvig (AIMA 3rd ed., Fig. 17.3) solved
by value iteration for the slider's gamma: at gamma = 1, V(3, 3) = 0.918 -> "+0.92".
"""

from __future__ import annotations

import asyncio
import functools
import gc
import io
import threading
import tracemalloc

import ipywidgets
import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from rlnotes import plots, widgets
from rlnotes.envs import aima_4x3
from rlnotes.mdp import value_iteration
from tests.sweep import time_redraws

ENV = aima_4x3()


@functools.lru_cache(maxsize=64)
def solve(gamma: float):
    res = value_iteration(ENV.mdp, gamma)
    return ENV.mdp.table(res.V), res.policy


def draw_fast(ax, gamma):
    """The update protocol: draw once, return update(**values) -> changed artists."""
    V, pi = solve(gamma)
    values = plots.grid_values(ax, V, walls=ENV.walls, vmin=-1, vmax=1, title=f"γ = {gamma:.2f}")
    policy = plots.grid_policy(ax, pi)

    def update(gamma):
        V, pi = solve(gamma)
        return [*values.update(V, title=f"γ = {gamma:.2f}"), *policy.update(pi)]

    return update


def draw_simple(ax, gamma):
    """The simple way: everything drawn again (with a new colour bar) every time."""
    V, pi = solve(gamma)
    plots.grid_values(ax, V, walls=ENV.walls, vmin=-1, vmax=1, title=f"γ = {gamma:.2f}")
    plots.grid_policy(ax, pi)


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)


@pytest.fixture(autouse=True)
def no_pyplot_figures():
    before = plt.get_fignums()
    yield
    assert plt.get_fignums() == before  # nothing here ever makes a pyplot figure


# ------------------------------------------------------------------------------ sliders
@pytest.mark.parametrize(
    ("make", "low", "high", "value", "description"),
    [
        (widgets.alpha_slider, 0.01, 1.0, 0.5, "α learning rate"),
        (widgets.gamma_slider, 0.0, 1.0, 0.9, "γ discount"),
        (widgets.epsilon_slider, 0.0, 1.0, 0.1, "ε explore"),
        (widgets.noise_slider, 0.0, 1.0, 0.2, "noise"),
    ],
)
def test_float_sliders_have_one_look(make, low, high, value, description):
    s = make()
    assert isinstance(s, ipywidgets.FloatSlider)
    assert (s.min, s.max, s.step, s.value) == (low, high, 0.01, value)
    assert s.description == description
    assert s.readout_format == ".2f"
    assert s.continuous_update is True
    assert s.style.description_width == "initial"


def test_slider_values_are_validated():
    assert widgets.alpha_slider(1.0).value == 1.0
    with pytest.raises(ValueError, match=r"alpha must be in \[0.01, 1\], got 0"):
        widgets.alpha_slider(0)
    with pytest.raises(ValueError, match="gamma"):
        widgets.gamma_slider(1.5)
    with pytest.raises(TypeError, match="epsilon"):
        widgets.epsilon_slider("0.1")


def test_int_slider():
    s = widgets.int_slider("iterations", 0, 100, 5, "k iterations")
    assert isinstance(s, ipywidgets.IntSlider)
    assert (s.min, s.max, s.value, s.step, s.description) == (0, 100, 5, 1, "k iterations")
    assert widgets.int_slider("episodes", 1, 50).description == "episodes"
    assert widgets.int_slider("episodes", 1, 50).value == 1
    with pytest.raises(ValueError, match="episodes"):
        widgets.int_slider("episodes", 1, 50, 51)


def test_button_row_calls_back_with_the_label():
    clicked = []
    row = widgets.button_row(["door 1", "door 2", "door 3"], clicked.append)
    assert [b.description for b in row.children] == ["door 1", "door 2", "door 3"]
    row.children[1].click()
    row.children[2].click()
    assert clicked == ["door 2", "door 3"]


# ------------------------------------------------------------------------------ live figure
def test_live_figure_redraws_in_place_on_slider_change():
    lf = widgets.live(draw_fast, gamma=widgets.gamma_slider(1.0))
    assert isinstance(lf, ipywidgets.VBox)
    assert lf.children == (lf.sliders["gamma"], lf.image)
    assert lf.image.layout.width == "672px"  # 7 in x 96 dpi, so it does not stretch
    first = bytes(lf.image.value)
    assert first.startswith(b"\x89PNG")
    ax = lf.figure.axes[0]
    texts = {t.get_position(): t for t in ax.texts}
    assert texts[(3, 3)].get_text() == "+0.92"  # AIMA Fig. 17.3: U(3,3) = 0.918
    lf.sliders["gamma"].value = 0.5
    assert bytes(lf.image.value) != first
    # gamma = 0.5: V(3,3) = 0.8 (-0.04 + 0.5 * 1) + 0.1 (-0.04 + 0.5 V(3,3))
    #                       + 0.1 (-0.04 + 0.5 V(3,2)), V(3,2) = 0.066  =>  V(3,3) = 0.3824,
    # written into the same Text object
    assert texts[(3, 3)].get_text() == "+0.38"
    assert ax.get_title() == "γ = 0.50"
    assert len(lf.redraw_ms) == 1 and lf.redraw_ms[0] > 0
    assert lf.last_error is None


def test_blitted_frame_equals_a_full_redraw():
    fast = widgets.live(draw_fast, gamma=widgets.gamma_slider(0.9))
    full = widgets.live(draw_fast, blit=False, gamma=widgets.gamma_slider(0.9))
    for gamma in (0.6, 0.95):
        fast.sliders["gamma"].value = gamma
        full.sliders["gamma"].value = gamma
        a, b = pixels(fast.image.value), pixels(full.image.value)
        assert a.shape == b.shape == (480, 672, 3)
        assert np.mean(np.any(a != b, axis=2)) < 0.002  # identical up to a few edge pixels


def test_simple_way_keeps_one_colour_bar_and_the_layout():
    lf = widgets.live(draw_simple, gamma=widgets.gamma_slider(0.9))
    positions = [a.get_position().bounds for a in lf.figure.axes]
    for gamma in (0.8, 0.7, 0.6):
        lf.sliders["gamma"].value = gamma
    assert len(lf.figure.axes) == 2  # the grid and one colour bar
    assert [a.get_position().bounds for a in lf.figure.axes] == positions
    assert "+1.00" in [t.get_text() for t in lf.figure.axes[0].texts]
    assert lf.figure.axes[0].get_title() == "γ = 0.60"


def test_fifty_redraws_leave_figure_and_memory_stable():
    lf = widgets.live(draw_fast, gamma=widgets.gamma_slider(0.9))
    gammas = [round(0.5 + 0.01 * i, 2) for i in range(50)]
    for g in gammas[:5]:
        lf.sliders["gamma"].value = g
    gc.collect()
    ax = lf.figure.axes[0]
    counts = (len(lf.figure.axes), len(ax.get_children()), len(lf._animated))
    tracemalloc.start()
    start = tracemalloc.get_traced_memory()[0]
    for g in gammas[::-1]:
        lf.sliders["gamma"].value = g
    gc.collect()
    grown = tracemalloc.get_traced_memory()[0] - start
    tracemalloc.stop()
    assert (len(lf.figure.axes), len(ax.get_children()), len(lf._animated)) == counts
    assert grown < 1_000_000, f"memory grew by {grown} bytes over 50 redraws"
    assert len(lf.redraw_ms) == 55


def _fails_above_095(ax, gamma):
    """A live figure of one cell whose update raises for gamma > 0.95."""
    view = plots.grid_values(ax, {(1, 1): gamma}, vmin=-1, vmax=1)

    def update(gamma):
        if gamma > 0.95:
            raise ValueError(f"gamma too close to 1, got {gamma}")
        return view.update({(1, 1): gamma})

    return update


def test_error_in_fn_is_shown_in_the_image_not_raised():
    lf = widgets.live(_fails_above_095, gamma=widgets.gamma_slider(0.5))
    good = lf.image.value
    lf.sliders["gamma"].value = 0.99
    assert isinstance(lf.last_error, ValueError)
    assert lf.image.value != good
    lf.sliders["gamma"].value = 0.5
    assert lf.last_error is None and lf.image.value == good


def test_a_cached_setting_after_an_error_clears_last_error():
    """With a PNG cache, moving back to a setting drawn before shows its cached PNG, and the
    error of the failed setting in between is no longer reported (nor blocks draw-ahead)."""

    lf = widgets.live(_fails_above_095, cache=4, gamma=widgets.gamma_slider(0.5))
    lf.sliders["gamma"].value = 0.6
    drawn = lf.image.value
    lf.sliders["gamma"].value = 0.99
    assert isinstance(lf.last_error, ValueError)
    lf.sliders["gamma"].value = 0.6  # from the cache
    assert lf.last_error is None and lf.image.value == drawn


def test_first_drawing_raises_for_the_author():
    def broken(ax, gamma):
        raise KeyError("no such state")

    with pytest.raises(KeyError):
        widgets.live(broken, gamma=widgets.gamma_slider())


def test_png_cache_and_fixed_values():
    calls = []

    def draw(ax, gamma, label):
        view = plots.grid_values(ax, {(1, 1): gamma}, vmin=-1, vmax=1, title=label)

        def update(gamma, label):
            calls.append(gamma)
            return view.update({(1, 1): gamma})

        return update

    lf = widgets.live(draw, cache=8, gamma=widgets.gamma_slider(0.5), label="fixed")
    assert lf.values == {"label": "fixed", "gamma": 0.5}
    lf.sliders["gamma"].value = 0.6
    png = lf.image.value
    lf.sliders["gamma"].value = 0.7
    lf.sliders["gamma"].value = 0.6
    assert lf.image.value == png
    assert calls == [0.5, 0.6, 0.7]  # 0.6 again came from the cache


def run_in_own_loop(coro) -> None:
    """``asyncio.run(coro)`` in a thread of its own, as a kernel's event loop: a loop that
    another test left in this worker's thread (IPython, nbclient) cannot get in the way."""
    failed: list[BaseException] = []

    def target() -> None:
        try:
            asyncio.run(coro)
        except BaseException as err:  # re-raised in the test's thread
            failed.append(err)

    thread = threading.Thread(target=target)
    thread.start()
    thread.join(60)
    assert not thread.is_alive(), "the event loop did not finish in 60 s"
    if failed:
        raise failed[0]


def test_next_setting_is_drawn_ahead_while_the_kernel_waits():
    """ahead=True in a running event loop (as in a kernel): after a move from 0.50 to 0.51 the
    figure draws 0.52 once idle; pressing on to 0.52 then draws nothing and shows the same
    pixels as a figure drawn at 0.52 directly. Without a loop nothing is drawn ahead."""
    calls = []

    def draw(ax, gamma):
        update = draw_fast(ax, gamma)
        return lambda gamma: calls.append(gamma) or update(gamma)

    lf = widgets.live(draw, cache=8, ahead=True, gamma=widgets.gamma_slider(0.5))

    async def press(value):
        lf.sliders["gamma"].value = value
        await asyncio.sleep(0.2)  # the kernel idle: the next setting is drawn ahead

    run_in_own_loop(press(0.51))
    assert calls == [0.5, 0.51, 0.52]
    assert len(lf.redraw_ms) == 1  # a draw ahead is not a redraw
    lf.sliders["gamma"].value = 0.52  # outside the loop: a cache hit, nothing drawn ahead
    assert calls == [0.5, 0.51, 0.52]
    direct = widgets.live(draw_fast, gamma=widgets.gamma_slider(0.52))
    assert np.array_equal(pixels(lf.image.value), pixels(direct.image.value))
    run_in_own_loop(press(0.51))  # moving back: 0.50 is drawn ahead (0.51 is in the cache)
    assert calls == [0.5, 0.51, 0.52, 0.5]
    shown = ipywidgets.ToggleButtons(options=["a", "b"])  # no next value: nothing drawn ahead
    lf = widgets.live(lambda ax, shown: None, cache=8, ahead=True, shown=shown)

    async def toggle():
        shown.value = "b"
        await asyncio.sleep(0.05)

    run_in_own_loop(toggle())
    assert lf.last_error is None and len(lf.redraw_ms) == 1


def test_figure_argument_and_several_axes():
    def draw(axes, gamma):
        for i, ax in enumerate(axes):
            plots.grid_values(ax, {(1, 1): gamma * (i + 1)}, vmin=-2, vmax=2, colorbar=False)

    lf = widgets.live(draw, subplots=(1, 2), figsize=(8, 3), gamma=widgets.gamma_slider(0.5))
    lf.sliders["gamma"].value = 0.25
    assert [ax.texts[0].get_text() for ax in lf.figure.axes] == ["+0.25", "+0.50"]

    def on_figure(fig, gamma):
        fig.add_subplot().set_title(f"{gamma:.2f}")

    lf = widgets.live(on_figure, subplots=None, gamma=widgets.gamma_slider(0.5))
    lf.sliders["gamma"].value = 0.3
    assert lf.figure.axes[0].get_title() == "0.30" and len(lf.figure.axes) == 1


def test_repr_is_stable_text_for_nbval():
    lf = widgets.live(draw_fast, gamma=widgets.gamma_slider(0.9))
    assert repr(lf) == "LiveFigure(gamma=0.9)"
    bundle, meta = lf._repr_mimebundle_()
    assert bundle["text/plain"] == "LiveFigure(gamma=0.9)"
    # the picture for front ends without a kernel (nbval does not compare image/png)
    assert set(bundle) == {"text/plain", "image/png", "application/vnd.jupyter.widget-view+json"}
    assert set(meta) == {"image/png"}


def test_time_redraws_returns_one_time_per_value():
    lf = widgets.live(draw_fast, gamma=widgets.gamma_slider(0.9))
    times = time_redraws(lf, "gamma", [0.8, 0.7, 0.6])
    assert len(times) == 3 and all(t > 0 for t in times)


def test_returning_a_view_means_the_simple_way():
    def draw(ax, gamma):
        return plots.grid_values(ax, {(1, 1): gamma}, vmin=-1, vmax=1)  # a view, not callable

    lf = widgets.live(draw, gamma=widgets.gamma_slider(0.5))
    lf.sliders["gamma"].value = 0.25
    assert [t.get_text() for t in lf.figure.axes[0].texts] == ["+0.25"]
    assert lf._update is None


def test_full_redraw_after_blitted_frames_draws_every_artist():
    """An ``update`` that returns ``None`` (asking for a full redraw) after blitted frames must
    still draw the artists that earlier frames animated (regression: the image came out blank)."""
    from rlnotes.widgets import live

    calls = {"n": 0}

    def draw(ax, k):
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        (line,) = ax.plot([0, 1], [0, 1], lw=8, color="black")

        def update(k):
            calls["n"] += 1
            line.set_ydata([0, k / 10])
            return None if k == 5 else [line]

        return update

    slider = ipywidgets.IntSlider(min=0, max=10, value=1)
    lf = live(draw, k=slider)
    slider.value = 2  # blitted
    slider.value = 5  # full redraw
    assert lf.last_error is None
    png = np.asarray(Image.open(io.BytesIO(lf.image.value)).convert("RGB"))
    ax = lf.figure.axes[0]
    x, y = ax.transData.transform((0.5, 0.25))  # a point on the line (0, 0) -> (1, 0.5)
    row, col = png.shape[0] - int(round(y)), int(round(x))
    assert png[row - 2 : row + 3, col - 2 : col + 3].max() < 60  # black: the line is drawn


# ----------------------------------------------------------------------------- slider caches
def test_slider_key_merges_float_noise():
    from rlnotes.widgets import slider_key

    assert slider_key(0.1 + 0.2) == slider_key(0.3) == 0.3
    assert slider_key(0.07000000000000001) == 0.07


def test_run_cache_drops_least_recently_used():
    from rlnotes.widgets import RunCache

    cache = RunCache(2)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1  # "a" is now the most recent
    cache.put("c", 3)  # drops "b"
    assert "b" not in cache and cache.get("a") == 1 and cache.get("c") == 3
    assert len(cache) == 2 and cache.get("missing") is None
    with pytest.raises(ValueError, match="size"):
        RunCache(0)


def test_slider_window_and_moved_slider():
    from rlnotes.widgets import LINE_STEPS, moved_slider, slider_window

    s = widgets.epsilon_slider(0.5)  # 0 .. 1 step 0.01
    # moving up from 0.49: 1 value behind (8 // 8), 6 ahead, and the value itself
    assert slider_window(0.5, 0.49, s, 8) == [0.49, 0.5, 0.51, 0.52, 0.53, 0.54, 0.55, 0.56]
    # moving down: the other way round; at the top end the window stays inside [0, 1]
    assert slider_window(0.5, 0.51, s, 8) == [0.44, 0.45, 0.46, 0.47, 0.48, 0.49, 0.5, 0.51]
    assert slider_window(1.0, 0.99, s, 4) == [0.97, 0.98, 0.99, 1.0]
    sliders = {"epsilon": s, "gamma": widgets.gamma_slider(0.9)}
    last = {"epsilon": 0.5, "gamma": 0.9}
    assert moved_slider({"epsilon": 0.52, "gamma": 0.9}, last, sliders) == "epsilon"
    far = 0.5 + (LINE_STEPS + 1) * 0.01
    assert moved_slider({"epsilon": far, "gamma": 0.9}, last, sliders) is None  # a jump
    assert moved_slider({"epsilon": 0.52, "gamma": 0.8}, last, sliders) is None  # two moved
    assert moved_slider(last, None, sliders) is None


# ----------------------------------------------------------------------------- static picture
def _bundle_png(obj):
    import base64

    data, meta = obj._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in data  # the live view stays first
    png = base64.b64decode(data["image/png"])
    return data, meta, Image.open(io.BytesIO(png))


def test_live_figure_output_carries_a_png_with_alt_text():
    def draw(ax, gamma):
        view = plots.grid_values(ax, {(1, 1): gamma}, vmin=-1, vmax=1, title="one cell")
        return lambda gamma: view.update({(1, 1): gamma})

    lf = widgets.live(draw, figsize=(3, 2), gamma=widgets.gamma_slider(0.5))
    data, meta, im = _bundle_png(lf)
    assert im.size == (288, 192)  # 3 x 2 inches at 96 dpi
    assert data["text/plain"] == "LiveFigure(gamma=0.5)"
    assert meta == {"image/png": {"alt": "Figure (gamma = 0.5): one cell"}}
    # the picture is the figure shown now: moving the slider changes it
    lf.sliders["gamma"].value = -0.0 + 0.9
    _, meta, im2 = _bundle_png(lf)
    assert meta["image/png"]["alt"] == "Figure (gamma = 0.9): one cell"
    assert np.asarray(im2).tobytes() != np.asarray(im).tobytes()
    named = widgets.live(draw, alt=lambda gamma: f"V = {gamma}", gamma=widgets.gamma_slider(0.2))
    assert _bundle_png(named)[1] == {"image/png": {"alt": "V = 0.2"}}


def test_notebook_png_keeps_the_pixels():
    fig, ax = plots.new_figure((2, 2))
    plots.grid_values(ax, {(1, 1): 0.25})
    png = plots.to_png(fig)
    small = widgets.notebook_png(png)
    assert len(small) < len(png)
    same = np.asarray(Image.open(io.BytesIO(small)).convert("RGB"))
    assert np.array_equal(same, np.asarray(Image.open(io.BytesIO(png)).convert("RGB")))
    assert widgets.notebook_png(png) == small  # the same bytes every time (stored outputs)


@pytest.mark.parametrize(
    "module", ["rlnotes.widgets.live", "rlnotes.widgets.stepper", "rlnotes.plots.grids"]
)
def test_docstring_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0
