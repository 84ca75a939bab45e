"""A picture beside the widget: what a notebook shows where no kernel runs (issue #13).

A widget's output in a notebook is a model id (``application/vnd.jupyter.widget-view+json``):
on GitHub, in an HTML export or in JupyterLab before Run All there is no model and nothing
to show. :class:`StaticPicture` adds ``image/png`` of the figure as it was drawn to the same
output, with alt text in ``metadata["image/png"]["alt"]``. Which one a front end shows:

* JupyterLab with the widget manager registers the widget view at rank -10, ahead of images
  (rank 90), for trusted outputs: a cell just run shows the live widget. An output that is
  not trusted (a notebook cloned or downloaded, not run here) can use only "safe" renderers;
  the widget renderer is not safe, so the picture shows.
* ``jupyter nbconvert --to html`` skips the widget view when the notebook has no stored
  widget state (``WidgetsDataTypeFilter``) and takes ``image/png``; GitHub shows the picture.
* nbval does not compare ``image/png`` (nor the widget view) unless ``--nbdime``: the stored
  output still passes strict nbval when the cell runs again.
"""

from __future__ import annotations

import base64
import io
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..plots._base import _encode_png


def notebook_png(png: bytes) -> bytes:
    """``png`` re-encoded for storing in a notebook: the same pixels, as :func:`~rlnotes.plots.
    to_png` writes them (no row filter) at zlib level 3. For these flat-coloured figures that
    is about as small as Pillow's level 6 with its row filters (the notebooks' 21 live
    pictures: 1.46 MB both ways) in half its time (~18 ms instead of ~40 ms for 1152 x 460
    pixels, decoding included); the same bytes for the same pixels."""
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        rgba = np.asarray(im.convert("RGBA"))
    return _encode_png(rgba, 3)


class StaticPicture:
    """Mixin for an ipywidgets widget: its rich output carries ``image/png`` too.

    A subclass gives :meth:`static_png` (the PNG bytes of an informative state) and
    :meth:`alt_text` (what the picture shows, in words).
    """

    def static_png(self) -> bytes | None:
        raise NotImplementedError

    def alt_text(self) -> str:
        raise NotImplementedError

    def _show(
        self, make_png: Callable[[], bytes], figsize: Any, dpi: float = 96, layout: Any = None
    ) -> None:
        """Put ``make_png()`` into ``self.image``, timed into ``self.redraw_ms``. An exception
        is shown as a picture of its message (a figure of ``figsize`` inches, ``dpi`` and
        ``layout`` like the widget's own) and kept in ``self.last_error``, never raised as a
        traceback; a successful draw sets ``last_error`` back to None."""
        start = time.perf_counter()
        try:
            png = make_png()
            self.last_error = None
        except Exception as exc:
            from ..plots import new_figure, no_answer, to_png

            self.last_error = exc
            fig, ax = new_figure(figsize, dpi=dpi, layout=layout)
            no_answer(ax, f"{type(exc).__name__}: {exc}")
            png = to_png(fig)
        self.image.value = png
        self.redraw_ms.append((time.perf_counter() - start) * 1000.0)

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        data = super()._repr_mimebundle_(**kwargs)  # type: ignore[misc]
        png = self.static_png()
        if not data or not png:
            return data
        data = {**data, "image/png": base64.b64encode(notebook_png(png)).decode("ascii")}
        return data, {"image/png": {"alt": self.alt_text()}}
