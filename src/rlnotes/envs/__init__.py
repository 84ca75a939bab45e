"""The problems: grid worlds, the random-walk chain, and a Gymnasium face for tabular models.

Each environment knows its exact model (``env.mdp``) and can be sampled (``reset``/``step``).
Bandits live in :mod:`rlnotes.bandits`.
"""

from .boyan_moore import boyan_moore_grid
from .gridworld import END, MOVES, GridWorld, parse_layout
from .random_walk import random_walk
from .tabular import TabularEnv, sample_step
from .toy_text import mdp_from_gymnasium
from .worlds import (
    AIMA_4X3_POLICY,
    CROSS_POLICY,
    DISCOUNT_GRID,
    aima_4x3,
    book_grid,
    cliff_walking,
    cross_grid,
    discount_grid,
    swamp,
)

__all__ = [
    "AIMA_4X3_POLICY",
    "CROSS_POLICY",
    "DISCOUNT_GRID",
    "END",
    "MOVES",
    "GridWorld",
    "TabularEnv",
    "aima_4x3",
    "book_grid",
    "boyan_moore_grid",
    "cliff_walking",
    "cross_grid",
    "discount_grid",
    "mdp_from_gymnasium",
    "parse_layout",
    "random_walk",
    "sample_step",
    "swamp",
]
