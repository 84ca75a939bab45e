"""A live figure: a persistent Agg figure rendered to PNG bytes into an ``ipywidgets.Image``,
redrawn in place (blitting only the artists that change) whenever a slider moves."""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import ipywidgets as widgets
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from rlnotes._validate import check_int
from rlnotes.plots import to_png
from rlnotes.plots._stamp import cache_glyphs

from .cache import RunCache
from .static import StaticPicture

Update = Callable[..., Iterable[Artist] | None]
DPI = 96  # the image is figsize[0] * DPI CSS pixels wide, so it does not stretch in a slideshow


class LiveFigure(StaticPicture, widgets.VBox):
    """Sliders above a figure that redraws in place whenever a slider moves.

    Its notebook output carries the PNG of the figure as drawn beside the widget view,
    with ``alt`` as its alt text (see :mod:`rlnotes.widgets.static`): the notebook reads
    without a kernel. ``alt`` is a string, a function of the slider values, or ``None`` (the
    figure's titles and the slider values).

    With a PNG ``cache`` and ``ahead=True``, a figure in a running kernel draws the next
    setting ahead: right after a move, once the new image has gone out, the slider's next
    value in the same direction (one ``step`` on) is drawn into the cache while the kernel
    waits, so the next key press only sends a PNG. Only for a figure whose drawing depends on
    the slider values alone (the figure's artists may then show the setting drawn ahead).

    Attributes: ``figure`` (the matplotlib Figure), ``image`` (the ``ipywidgets.Image``),
    ``sliders`` (``{name: widget}``), ``redraw_ms`` (measured time of every redraw: drawing,
    PNG encoding and setting the image), ``last_error`` (the exception of the last failed
    redraw, else ``None``).

    A failing redraw (e.g. a parameter out of range) shows the exception's type and message in
    the image instead of a traceback; the first drawing, at construction, raises as usual.
    """

    def __init__(
        self,
        fn: Callable[..., Update | None],
        sliders: Mapping[str, Any],
        *,
        figsize: tuple[float, float] = (7, 5),
        subplots: tuple[int, int] | None = (1, 1),
        blit: bool = True,
        cache: int = 0,
        alt: str | Callable[..., str] | None = None,
        ahead: bool = False,
    ) -> None:
        self.fn = fn
        self.alt = alt
        self.sliders = {k: v for k, v in sliders.items() if isinstance(v, widgets.ValueWidget)}
        self.fixed = {k: v for k, v in sliders.items() if k not in self.sliders}
        self.figure = Figure(figsize=figsize, dpi=DPI, layout="constrained")
        self.canvas = FigureCanvasAgg(self.figure)
        self.redraw_ms: list[float] = []
        self.last_error: BaseException | None = None
        self._blit = blit
        self._cache = RunCache(cache) if check_int("cache", cache, minimum=0) else None
        self._ahead = bool(ahead) and self._cache is not None
        self._update: Update | None = None
        self._animated: list[Artist] = []
        self._background: Any = None
        self._positions: list[Any] = []
        self._main_axes = self.figure if subplots is None else self.figure.subplots(*subplots)
        width = f"{round(figsize[0] * DPI)}px"
        layout = widgets.Layout(width=width, height="auto", max_width="100%")
        self.image = widgets.Image(format="png", layout=layout)
        super().__init__(children=[*self.sliders.values(), self.image])
        self.image.value = self._first_drawing(self.values)  # the author's bug raises here
        for slider in self.sliders.values():
            slider.observe(self._on_change, names="value")

    # -- public -------------------------------------------------------------------------------
    @property
    def values(self) -> dict[str, Any]:
        """The current keyword arguments of ``fn``: slider values and fixed values."""
        return {**self.fixed, **{k: s.value for k, s in self.sliders.items()}}

    def redraw(self) -> None:
        """Draw for the current slider values and put the PNG into the image."""
        self._show(lambda: self._png(self.values), self.figure.get_size_inches(), DPI)

    def static_png(self) -> bytes:
        """The PNG shown now (at construction: the initial slider values)."""
        return self.image.value

    def alt_text(self) -> str:
        """What the picture shows (the ``alt`` of the stored notebook output)."""
        values = self.values
        if callable(self.alt):
            return str(self.alt(**values))
        if self.alt is not None:
            return str(self.alt)
        titles = [self.figure.get_suptitle()] + [ax.get_title() for ax in self.figure.axes]
        shown = "; ".join(t.strip() for t in titles if t and t.strip())
        settings = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                             for k, v in values.items())  # fmt: skip
        return f"Figure ({settings}): {shown}" if shown else f"Figure ({settings})"

    def __repr__(self) -> str:  # stable text/plain for nbval: no PNG bytes, no ids
        args = ", ".join(f"{k}={v!r}" for k, v in self.values.items())
        return f"LiveFigure({args})"

    # -- the PNG cache and drawing ahead ------------------------------------------------------
    def _png(self, values: Mapping[str, Any]) -> bytes:
        """The PNG of ``values``: from the cache, else drawn (and kept in the cache). The key
        is the slider values, floats to 9 decimals (the front end's 0.11000000000000001 is
        0.11)."""
        if self._cache is None:
            return self._render(values)
        key = tuple(round(v, 9) if isinstance(v, float) else v
                    for v in (values[k] for k in self.sliders))  # fmt: skip
        png = self._cache.get(key)
        if png is None:
            png = self._render(values)
            self._cache.put(key, png)
        return png

    def _on_change(self, change: Mapping[str, Any]) -> None:
        """Redraw; with ``ahead``, draw the next setting in the direction of this move once
        the kernel is idle."""
        self.redraw()
        slider, new = change["owner"], change["new"]
        step = getattr(slider, "step", None)
        if not (self._ahead and self.last_error is None and step and isinstance(new, int | float)):
            return  # e.g. ToggleButtons have no next value
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:  # no event loop (a script, the tests): nothing is drawn ahead
            return
        nxt = new + (step if new > change["old"] else -step)
        if isinstance(nxt, float):
            nxt = round(nxt, 9)
        if slider.min <= nxt <= slider.max:
            name = next(k for k, s in self.sliders.items() if s is slider)
            # 10 ms later: the image message has left through the IOPub thread first
            loop.call_later(0.01, self._draw_ahead, self.values, name, nxt)

    def _draw_ahead(self, now: Mapping[str, Any], name: str, value: Any) -> None:
        """Draw ``now`` with slider ``name`` at ``value`` into the cache, unless moved since."""
        if self.values == now:  # else the slider moved again meanwhile: that move drew already
            with contextlib.suppress(Exception):  # the move itself will show the error
                self._png({**now, name: value})

    # -- drawing ------------------------------------------------------------------------------
    def _first_drawing(self, values: Mapping[str, Any]) -> bytes:
        cache_glyphs(self.canvas.get_renderer())
        result = self.fn(self._main_axes, **values)
        self._freeze_layout()
        if not callable(result):  # the simple way (None, or a view): draw again next time
            return to_png(self.figure)
        self._update = result
        return self._render(values)

    def _render(self, values: Mapping[str, Any]) -> bytes:
        cache_glyphs(self.canvas.get_renderer())  # text drawn again only composites bitmaps
        if self._update is None:
            return self._redraw_simple(values)
        artists = self._update(**values)
        if artists is None or not self._blit:
            # a full redraw: artists animated by earlier blitted frames must be drawn again
            for artist in self._animated:
                artist.set_animated(False)
            self._animated = []
            self._background = None
            return to_png(self.figure)
        return self._blit_png(list(artists))

    def _redraw_simple(self, values: Mapping[str, Any]) -> bytes:
        """Clear the Axes (drop colour bars and other added Axes), call ``fn`` again, and put
        every Axes back where the first layout put it; a different set of Axes is laid out anew.
        """
        main = self._main_axes
        if isinstance(main, Figure):
            keep = []
        else:
            keep = [main] if isinstance(main, Axes) else list(np.ravel(main))
        for ax in list(self.figure.axes):
            if not any(ax is k for k in keep):
                ax.remove()
        for ax in keep:
            ax.clear()
        if not keep:  # fn draws on the Figure itself
            self.figure.clear()
        self.fn(main, **values)
        axes = self.figure.axes
        if len(axes) == len(self._positions):
            for ax, pos in zip(axes, self._positions, strict=True):
                ax.set_position(pos)
        else:
            self.figure.set_layout_engine("constrained")
            self._freeze_layout()
        return to_png(self.figure)

    def _freeze_layout(self) -> None:
        """Lay out once (constrained), then keep the positions: later draws skip the solver.
        Only the layout is computed, nothing drawn (the next draw is the first)."""
        self.figure.get_layout_engine().execute(self.figure)
        self._positions = [ax.get_position() for ax in self.figure.axes]
        self.figure.set_layout_engine("none")

    def _blit_png(self, artists: list[Artist]) -> bytes:
        known = set(map(id, self._animated))
        new = [a for a in artists if id(a) not in known]
        self._animated = [a for a in self._animated if a.get_figure(root=True) is not None]
        if new or self._background is None:
            for artist in new:
                artist.set_animated(True)
            self._animated = sorted(  # whole Axes first, then the other artists by zorder
                [*self._animated, *new], key=lambda a: (not isinstance(a, Axes), a.get_zorder())
            )
            self.canvas.draw()  # the background: everything but the animated artists
            self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        else:
            self.canvas.restore_region(self._background)
        renderer = self.canvas.get_renderer()
        for artist in self._animated:
            artist.draw(renderer)
        return to_png(self.figure, draw=False)


#: The keywords of :func:`live` that are options of the figure, not sliders.
_OPTIONS = ("figsize", "subplots", "blit", "cache", "alt", "ahead")


def live(fn: Callable[..., Update | None], **kwargs: Any) -> LiveFigure:
    """A live figure: ``fn(ax, **values)`` redrawn whenever one of the sliders moves.

    The options of :class:`LiveFigure` (``figsize``, ``subplots``, ``blit``, ``cache``, ``alt``,
    ``ahead``) by name; every other keyword is a slider: ``name=widget`` (any ipywidgets value
    widget) or ``name=fixed_value``; ``fn`` gets ``name=value`` for each. ``fn`` receives one
    ``Axes`` (``subplots=(1, 1)``), an array of Axes (``subplots=(r, c)``) or the ``Figure``
    (``subplots=None``). It returns ``None`` (simple way) or an ``update(**values)`` that
    returns the changed artists (fast way, see :mod:`rlnotes.widgets`). The image is
    ``figsize[0]`` x 96 CSS pixels wide, so it does not stretch in a slideshow. ``alt``: the alt
    text of the picture the notebook stores beside the widget (a string or a function of the
    slider values).

    >>> from rlnotes import plots, widgets
    >>> def draw(ax, gamma):
    ...     view = plots.grid_values(ax, {(1, 1): gamma}, vmin=-1, vmax=1)
    ...     return lambda gamma: view.update({(1, 1): gamma})
    >>> fig = widgets.live(draw, gamma=widgets.gamma_slider(0.5))
    >>> fig.sliders["gamma"].value = 0.7
    >>> fig.figure.axes[0].texts[0].get_text()
    '+0.70'
    """
    options = {k: kwargs.pop(k) for k in _OPTIONS if k in kwargs}
    return LiveFigure(fn, kwargs, **options)
