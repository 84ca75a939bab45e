"""rlnotes: a small, tested helper package behind the lecture notebooks.

Layers (data flows one way): ``envs`` -> ``mdp`` (exact model, planning) and ``experience``
-> learners (``model_based``, ``mc``, ``td``, ``control``, ``bandits``, ``approx``) -> views
(``plots``, ``widgets``) -> notebooks. ``show(fn)`` displays a learner's source.
"""

from .source import show

__all__ = ["show"]
__version__ = "0.1.0"
