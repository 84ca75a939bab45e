"""Step through it live: a Step and a Reset button that walk through a list of updates.

An instructor clicks through the slide's example one update at a time; the figure follows and
each update is written out with its numbers. The buttons only move a ``k`` slider ("updates
done"), so the figure redraws through :class:`~rlnotes.widgets.LiveFigure` (blitting, PNG
cache) and the slider can also be dragged. A click is handled in the kernel, so it works the
same in JupyterLab and in the jupyterlab-slideshow (Deck) presentation.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from typing import Any

import ipywidgets as widgets

from rlnotes._validate import check_int

from .live import LiveFigure
from .sliders import int_slider
from .static import StaticPicture


class Stepper(StaticPicture, widgets.VBox):
    """Step / Reset buttons, a ``k`` slider (updates done), the figure and the updates so far.

    ``draw(ax, k)`` follows the live-figure protocol (draw once, return ``update(k)``);
    ``explain(i)`` writes update ``i`` (counting from 0) out with its numbers. Attributes:
    ``live`` (the :class:`LiveFigure` behind the image), ``slider``, ``step_button``,
    ``reset_button``, ``updates`` (an ``HTML`` widget: one line per update done, the last one
    bold). :meth:`step` and :meth:`reset` do what the buttons do.

    The notebook output stores the picture after the last update (:meth:`static_png`), and all
    the updates written out as its alt text. Options: ``figsize``, ``subplots``, ``title`` (a
    bold line above the updates).

    >>> from rlnotes import plots, widgets
    >>> values = [0.0, 0.5, 0.75]
    >>> def draw(ax, k):
    ...     view = plots.grid_values(ax, {(1, 1): values[k]}, vmin=-1, vmax=1)
    ...     return lambda k: view.update({(1, 1): values[k]})
    >>> st = widgets.stepper(draw, 2, lambda i: f"V <- {values[i + 1]}")
    >>> st.step(); st.step(); st.step()  # the third does nothing
    >>> st.lines(), st.live.figure.axes[0].texts[0].get_text()
    (['1. V <- 0.5', '2. V <- 0.75'], '+0.75')
    """

    def __init__(
        self,
        draw: Callable[..., Any],
        n_steps: int,
        explain: Callable[[int], str],
        *,
        figsize: tuple[float, float] = (7, 5),
        subplots: tuple[int, int] | None = (1, 1),
        title: str = "",
    ) -> None:
        self.n_steps = check_int("n_steps", n_steps, minimum=1)
        self.explain = explain
        self.title = title
        self.slider = int_slider("k", 0, self.n_steps, 0, "updates done")
        # every k's PNG is kept, and the next one drawn while the presenter reads the update
        self.live = LiveFigure(draw, {"k": self.slider}, figsize=figsize, subplots=subplots,
                               cache=self.n_steps + 1, ahead=True)  # fmt: skip
        self.step_button = widgets.Button(description="Step", button_style="primary", icon="play")
        self.reset_button = widgets.Button(description="Reset", icon="undo")
        self.step_button.on_click(lambda _b: self.step())
        self.reset_button.on_click(lambda _b: self.reset())
        self.updates = widgets.HTML()
        self.slider.observe(lambda _change: self._write_log(), names="value")
        self._write_log()
        row = widgets.HBox([self.step_button, self.reset_button, self.slider])
        super().__init__([row, self.live.image, self.updates])

    @property
    def k(self) -> int:
        """How many updates are done (0 .. ``n_steps``)."""
        return int(self.slider.value)

    def step(self) -> None:
        """Apply the next update (nothing after the last one)."""
        if self.k < self.n_steps:
            self.slider.value = self.k + 1

    def reset(self) -> None:
        """Back to the values before the first update."""
        self.slider.value = 0

    def lines(self, k: int | None = None) -> list[str]:
        """The first ``k`` updates written out (default: those done)."""
        k = self.k if k is None else check_int("k", k, 0, self.n_steps)
        return [f"{i + 1}. {self.explain(i)}" for i in range(k)]

    def _write_log(self) -> None:
        self.step_button.disabled = self.k >= self.n_steps
        lines = [html.escape(line) for line in self.lines()]
        if lines:
            lines[-1] = f"<b>{lines[-1]}</b>"
        else:
            lines = [f"before the first update: press Step ({self.n_steps} updates)"]
        head = f"<b>{html.escape(self.title)}</b><br>" if self.title else ""
        self.updates.value = head + "<br>".join(f"<code>{line}</code>" for line in lines)

    def __repr__(self) -> str:  # stable text/plain for nbval
        return f"Stepper(k={self.k} of {self.n_steps})"

    def static_png(self) -> bytes:
        """The figure after the last update; the slider is put back where it was."""
        k = self.k
        self.slider.value = self.n_steps
        png = self.live.image.value
        self.slider.value = k
        return png

    def alt_text(self) -> str:
        return " ".join([self.title or "Updates, one at a time:", *self.lines(self.n_steps)])


#: ``stepper(draw, n_steps, explain, **options)``: a :class:`Stepper` (named like :func:`live`).
stepper = Stepper
