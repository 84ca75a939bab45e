"""Sliders with one look for every notebook, and a live figure that redraws fast.

The live figure is a persistent :class:`matplotlib.figure.Figure` (Agg canvas, never pyplot)
rendered to PNG bytes into an ``ipywidgets.Image``: a cell that shows it stores only a widget
view, so nbval passes it, and nothing is printed.

Two ways to write the drawing function ``fn`` for :func:`live`:

* **simple**: ``fn(ax, **values)`` draws everything and returns ``None`` (or anything that is
  not callable); every slider move clears the Axes (colour bars go) and calls it again, the
  layout kept from the first drawing. A 4x3 grid world figure: ~70 ms in the kernel, ~125 ms
  from key press to new image in JupyterLab.
* **fast** (an update protocol): ``fn(ax, **values)`` draws once and returns a callable
  ``update(**values)`` that changes the artists in place and returns them (every view of
  :mod:`rlnotes.plots` has an ``update`` that does this). The live figure then draws only those
  artists over a cached background (blitting): ~15 ms in the kernel, ~60 ms in JupyterLab.
  Returned artists are drawn on top of everything else, in zorder; return every artist that can
  change (an Axes may be returned: it is then redrawn whole). ``update`` may return ``None`` to
  ask for a full redraw.

Example (fast way)::

    def draw(ax, gamma):
        V, pi = solve(gamma)
        values = plots.grid_values(ax, V, walls=env.walls, vmin=-1, vmax=1)
        policy = plots.grid_policy(ax, pi)

        def update(gamma):
            V, pi = solve(gamma)
            return [*values.update(V, title=f"γ = {gamma:.2f}"), *policy.update(pi)]

        return update

    widgets.live(draw, gamma=widgets.gamma_slider(0.9))

Caching: the figure does not cache computations. Wrap the solver, not the drawing, with
``functools.lru_cache`` on the slider values (floats and ints are hashable)::

    @functools.lru_cache(maxsize=512)
    def solve(gamma, noise):
        return value_iteration(aima_4x3(noise=noise).mdp, gamma)

``live(..., cache=128)`` additionally keeps the PNG of the last 128 slider settings, so moving
back to a setting seen before costs nothing (only if ``fn`` depends on the slider values alone).
"""

from .cache import LINE_STEPS, RunCache, line_settings, moved_slider, slider_key, slider_window
from .live import LiveFigure, live
from .sliders import (
    alpha_slider,
    button_row,
    epsilon_slider,
    gamma_slider,
    int_slider,
    noise_slider,
)
from .static import StaticPicture, notebook_png
from .stepper import Stepper, stepper

__all__ = [
    "LINE_STEPS",
    "LiveFigure",
    "RunCache",
    "StaticPicture",
    "Stepper",
    "alpha_slider",
    "button_row",
    "epsilon_slider",
    "gamma_slider",
    "int_slider",
    "line_settings",
    "live",
    "moved_slider",
    "noise_slider",
    "notebook_png",
    "slider_key",
    "slider_window",
    "stepper",
]
