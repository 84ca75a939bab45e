"""The live plots of the notebooks, one module per notebook.

Each module exposes factories that return a ready :class:`rlnotes.widgets.LiveFigure`
(sliders + image) and a registry ``DEMOS = {name: factory}``. A notebook shows one with a
single call (``demos.mdp_recap.value_iteration_demo()``); the slider-sweep tests walk every
registry and drive every slider to its extremes. Computation lives in the learners; these
modules only wire results to views and cache what a slider does not change.
"""

import importlib
import pkgutil


def all_demos() -> dict:
    """``{"module.name": factory}`` over the ``DEMOS`` registry of every module of this package."""
    out = {}
    for info in pkgutil.iter_modules(__path__):
        module = importlib.import_module(f"{__name__}.{info.name}")
        out |= {f"{info.name}.{key}": f for key, f in getattr(module, "DEMOS", {}).items()}
    return out
