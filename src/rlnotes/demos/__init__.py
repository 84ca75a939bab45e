"""The live plots of the notebooks, one module per notebook.

Each module exposes factories that return a ready :class:`rlnotes.widgets.LiveFigure`
(sliders + image) and a registry ``DEMOS = {name: factory}``. A notebook shows one with a
single call (``demos.mdp_recap.value_iteration_demo()``); the slider-sweep tests walk every
registry and drive every slider to its extremes. Computation lives in the learners; these
modules only wire results to views and cache what a slider does not change.
"""

import importlib

MODULES = [
    "mdp_recap",
    "bandits",
    "model_based",
    "direct_evaluation",
    "td_learning",
    "q_learning",
    "bootstrapping",
]


def all_demos() -> dict:
    """``{"module.name": factory}`` over the registries of every notebook's demos module."""
    return {
        f"{name}.{key}": factory
        for name in MODULES
        for key, factory in importlib.import_module(f"{__name__}.{name}").DEMOS.items()
    }
