"""Exercises of notebook 07: when function approximation meets bootstrapping.

:data:`tvr_update` (the student redoes the derivation of one sweep of Tsitsiklis & Van Roy's
two-state example); :data:`tvr_sweeps` (predict, then run); the choices :data:`why_quadratic`
(why value iteration with a quadratic diverges although the quadratic can represent ``V*``
exactly) and :data:`triad` (which of four learning set-ups can diverge: the deadly triad, S&B
section 11.3). The triad's answer agrees with the eight runs of
:func:`rlnotes.baird.deadly_triad` (tests/test_tasks_bootstrapping.py checks
:data:`TRIAD_CASES` against those runs).
"""

from __future__ import annotations

from itertools import product

import numpy as np

from rlnotes.approx import tsitsiklis_van_roy
from rlnotes.exercises import Choice, Exercise, Prediction, checkers, exercise, prediction

__all__ = ["EXERCISES", "TRIAD_CASES", "triad", "tvr_sweeps", "tvr_update", "why_quadratic"]


@exercise(
    [
        ((0.9, 0.0, 1.0), {}),  # the book's features (phi = 2): 1.08
        ((0.8, 0.0, 1.0), {}),  # 0.96: below the threshold 5/6
        ((0.9, 0.1, 2.0), {}),  # 2 * 0.9 * 5.6 / 5 = 2.016
        ((1.0, 0.25, -3.0), {}),  # exactly at the threshold: w stays -3
        ((0.0, 0.0, 7.0), {}),  # gamma = 0: every target is 0
        ((1.0, 0.0, 1.0, 1.0), {}),  # phi = 1: 1 * (1 + 1) / 2 = 1, w stays
        ((1.0, 0.0, 1.0, 0.5), {}),  # phi = 1/2: 0.5 * 1.5 / 1.25 = 0.6
        ((1.0, 0.0, 1.0, 4.0), {}),  # phi = 4: 4 * 5 / 17 = 1.176...
        ((1.0, 0.5, 1.0, 3.0), {}),  # 3 * (1 + 1.5) / 10 = 0.75
    ],
    hint=(
        "the targets are y1 = gamma * phi * w (state 1 moves to state 2, value phi * w) and "
        "y2 = (1 - epsilon) * gamma * phi * w (state 2); minimise (v - y1)^2 + (phi v - y2)^2: "
        "the derivative 2 (v - y1) + 2 phi (phi v - y2) = 0 gives v = (y1 + phi y2) / (1 + phi^2)."
    ),
)
def tvr_update(gamma: float, epsilon: float, w: float, phi: float = 2.0) -> float:
    """One least-squares sweep with features ``1`` and ``phi`` (values ``w`` and ``phi w``).

    Targets ``y_1 = gamma phi w`` (state 1 moves to state 2) and ``y_2 = (1 - epsilon) gamma
    phi w`` (state 2 stays, else terminates with value 0); the new weight is
    ``argmin_v (v - y_1)^2 + (phi v - y_2)^2``, solved with ``np.linalg.lstsq``. For
    ``phi = 2`` it is one sweep of :func:`rlnotes.approx.tsitsiklis_van_roy` (tested).
    """
    X = np.array([[1.0], [phi]])
    y = np.array([gamma * phi * w, (1 - epsilon) * gamma * phi * w])
    return float(np.linalg.lstsq(X, y, rcond=None)[0][0])


@prediction(
    tol=2,
    explain=(
        "Each sweep multiplies w by (6 - 4ε)/5 · γ = 1.2 · 0.9 = 1.08, so w_k = 1.08^k: "
        "k = ln 10 / ln 1.08 = 29.9, the 30th sweep. A growth of 8 % per sweep looks harmless "
        "and still runs away: w_100 = 2200."
    ),
)
def tvr_sweeps() -> int:
    """The first sweep k with w_k > 10, from w_0 = 1, gamma = 0.9, epsilon = 0 (lstsq runs)."""
    weights = np.asarray(tsitsiklis_van_roy(0.9, 100, 0.0, w0=1.0).weights)
    return int(np.argmax(weights > 10))


why_quadratic = Choice(
    "why_quadratic",
    """
    a) six features are too few to hold V*
        They are enough: the best quadratic fit of V* has error 0 (printed above). The problem is
        not what the quadratic can represent but where the iteration goes.
    b) each fit moves every state at once, and the next targets bootstrap from it
        The least-squares fit of one sweep's targets bends below 0 next to the goal; those states
        now look cheaper than the goal, the min picks them in the next targets (c + V(s') for a bump
        into the wall), and the next fit spreads the error further. A table would have changed only
        the one state.
    c) γ = 1: without discounting nothing converges
        With a table γ = 1 is exact after 20 sweeps, and the quadratic still diverges at γ = 0.99
        (the table of runs above).
    d) rounding errors of the least-squares solver
        The first sweeps are already far off (error 13.9 at best, at sweep 16): the drift is
        systematic, not round-off.
    """,
    correct="b",
)


#: (function_approximation, bootstrapping, off_policy) -> can it diverge? In our Baird runs
#: (rlnotes.baird.deadly_triad) exactly the cell with all three diverged.
TRIAD_CASES = {combo: all(combo) for combo in product((True, False), repeat=3)}

triad = Choice(
    "triad",
    """
    a) tabular Q-learning from a replay buffer of old episodes
        Bootstrapping and off-policy, but a table: every update changes one entry, and Q-learning
        with a table converges when every pair keeps being updated and α is annealed (notebook 06).
    b) linear TD(0) on the data of the policy it evaluates
        Function approximation and bootstrapping, but on-policy: linear TD(0) converges there
        (Tsitsiklis & Van Roy 1997), as the on-policy runs of Baird's example stay bounded.
    c) a neural network fitted to Monte-Carlo returns from a replay buffer
        Function approximation and off-policy data, but no bootstrapping: the targets are actual
        returns, which the fit cannot change. A regression may be poor, it does not feed on itself.
    d) Q-learning with a neural network from a replay buffer (DQN, QT-Opt)
        Function approximation + bootstrapping (the max/min over its own Q) + off-policy data, the
        whole deadly triad. It works in practice with care (target networks, lots of data), not by
        guarantee.
    """,
    correct="d",
)


EXERCISES = checkers(globals(), Exercise, Prediction, Choice)
