"""Our Boyan & Moore-style grid (deck 001, "When things fail!"): a small discrete analogue of
Boyan & Moore's (1995) benign world, where value iteration with a quadratic diverges although
the optimal cost-to-go is linear.

Action space: north, south, east, west (a move off the grid stays put). Rewards: -1 per move
(costs 1; ``convention="cost"``). Episode end: entering the goal cell (terminal, value 0).
"""

from __future__ import annotations

import numpy as np

from .._validate import check_int
from ..mdp import TabularMDP

__all__ = ["boyan_moore_grid"]


def boyan_moore_grid(n: int = 11, goal: tuple[int, int] | None = None) -> TabularMDP:
    """An ``n x n`` deterministic cost-to-goal grid: our own small discrete analogue.

    Boyan & Moore (NIPS 1994, "Generalization in RL: Safely approximating the value function")
    used continuous 2-D worlds (a grid world whose optimal cost-to-go is linear, the puddle
    world, car-on-the-hill) and showed that value iteration with a quadratic (and other
    approximators) can diverge even when ``J*`` is exactly representable. This is **not** their
    problem, only a discrete analogue in the same spirit: cells ``(x, y)``, ``1 <= x, y <= n``;
    actions north/south/east/west move one cell (a move off the grid stays put); every move
    costs 1; the goal cell (default the top-right corner ``(n, n)``) is terminal with value 0.

    Optimal cost-to-go = Manhattan distance to the goal (with ``gamma = 1``), which is linear in
    ``(x, y)``: linear and quadratic features can represent it exactly, yet fitted value
    iteration with the quadratic diverges for ``n >= 10`` (see :func:`fitted_value_iteration`).
    Stored as rewards ``-1`` with ``convention="cost"``.
    """
    n = check_int("n", n, 2)
    goal = (n, n) if goal is None else tuple(goal)
    cells = [(x, y) for y in range(1, n + 1) for x in range(1, n + 1)]
    if goal not in cells:
        raise ValueError(f"goal must be a cell (x, y) with 1 <= x, y <= {n}, got {goal!r}")
    idx = {c: i for i, c in enumerate(cells)}
    moves = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
    S, A = len(cells), len(moves)
    P, R = np.zeros((S, A, S)), np.zeros((S, A, S))
    terminal = np.array([c == goal for c in cells])
    for (x, y), i in idx.items():
        for a, (dx, dy) in enumerate(moves.values()):
            if terminal[i]:
                P[i, a, i] = 1.0
                continue
            j = idx.get((x + dx, y + dy), i)
            P[i, a, j], R[i, a, j] = 1.0, -1.0
    return TabularMDP(
        cells, list(moves), P, R, terminal=terminal, convention="cost", name=f"{n}x{n} cost grid"
    )
