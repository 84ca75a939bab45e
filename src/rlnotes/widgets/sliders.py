"""Sliders and buttons in one look for every notebook (fonts, widths, symbols α γ ε)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import ipywidgets as widgets

from rlnotes._validate import check_int, check_interval

SLIDER_STYLE = {"description_width": "initial"}
SLIDER_WIDTH = "480px"


def _look() -> dict[str, Any]:
    """What every slider shares: the style, the width and updates while it moves."""
    layout = widgets.Layout(width=SLIDER_WIDTH)
    return {"style": SLIDER_STYLE, "layout": layout, "continuous_update": True}


def _float_slider(
    value: float, low: float, high: float, step: float, description: str, name: str
) -> widgets.FloatSlider:
    value = check_interval(name, value, low, high)
    return widgets.FloatSlider(
        value=value, min=low, max=high, step=step, description=description,
        readout_format=".2f", **_look(),
    )  # fmt: skip


def alpha_slider(value: float = 0.5, *, step: float = 0.01) -> widgets.FloatSlider:
    """Learning rate α in [0.01, 1] (α = 0 would learn nothing, so it is not on the slider).

    All sliders use ``continuous_update=True``: a key press (arrow keys, PageUp/PageDown by 5
    steps, Home/End) sends one new value at once, a drag sends values while it moves; with
    ``False`` a drag would redraw only when the mouse is released.
    """
    return _float_slider(value, 0.01, 1.0, step, "α learning rate", "alpha")


def gamma_slider(value: float = 0.9, *, step: float = 0.01) -> widgets.FloatSlider:
    """Discount γ in [0, 1]."""
    return _float_slider(value, 0.0, 1.0, step, "γ discount", "gamma")


def epsilon_slider(value: float = 0.1, *, step: float = 0.01) -> widgets.FloatSlider:
    """Exploration rate ε in [0, 1] (ε-greedy)."""
    return _float_slider(value, 0.0, 1.0, step, "ε explore", "epsilon")


def noise_slider(value: float = 0.2, *, step: float = 0.01) -> widgets.FloatSlider:
    """Action noise in [0, 1]: the intended move with probability 1 - noise."""
    return _float_slider(value, 0.0, 1.0, step, "noise", "noise")


def int_slider(
    name: str,
    min: int,
    max: int,
    value: int | None = None,
    description: str | None = None,
    *,
    step: int = 1,
) -> widgets.IntSlider:
    """An integer slider (iterations ``k``, episodes, ...) in the same look.

    ``name`` is the parameter it sets (used in error messages, and as the description when no
    ``description`` is given); ``value`` defaults to ``min``.
    """
    low = check_int(f"{name} min", min, minimum=-(2**31))
    high = check_int(f"{name} max", max, minimum=low)
    value = low if value is None else check_int(name, value, minimum=low, maximum=high)
    step = check_int(f"{name} step", step)
    description = name if description is None else description
    return widgets.IntSlider(
        value=value, min=low, max=high, step=step, description=description, **_look()
    )


def button_row(
    labels: Sequence[str], on_click: Callable[[str], Any], *, button_style: str = ""
) -> widgets.HBox:
    """A row of buttons (e.g. the doors game); a click calls ``on_click(label)``."""
    buttons = []
    for label in labels:
        button = widgets.Button(description=str(label), button_style=button_style)
        button.on_click(lambda _b, label=label: on_click(label))
        buttons.append(button)
    return widgets.HBox(buttons)
