"""Exercises of notebook 04, TD value learning (deck 000 "Example: TD Value learning", deck 001
"TD learning").

:data:`td_update` (one update on a dict of values); :data:`td0_random_walk`, the whole loop of
deck 000's algorithm box over ``env.reset()`` / ``env.step()`` on Sutton & Barto's random walk
(Example 6.2), checked against :func:`rlnotes.td.td0_evaluate` on the very same episodes;
:data:`ema_start_weight` and :data:`first_episode_changes` (predict, then run); the choice
:data:`incomplete_episodes` (which method learns from episodes that never end, deck 001 "Can we
do better than Monte Carlo?").
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping

import numpy as np

from ..envs import random_walk
from ..envs.tabular import TabularEnv
from ..exercises import Choice, Exercise, Prediction, checkers, exercise, prediction
from ..experience import Transition
from ..rollouts import rollouts
from ..td import ema_weights as _ema_weights
from ..td import td0_episode_values, td0_evaluate

__all__ = [
    "EXERCISES",
    "WALK_V0",
    "RandomWalk",
    "ema_start_weight",
    "first_episode_changes",
    "incomplete_episodes",
    "record_episodes",
    "td0_random_walk",
    "td_update",
]

#: Sutton & Barto's start value for every non-terminal state of the random walk.
WALK_V0 = 0.5


@exercise(
    [
        # deck 000, "Example: TD Value learning": gamma = 1, alpha = 1/2, V(D) = 8
        (({"B": 0.0, "C": 0.0, "D": 8.0}, "B", -2.0, "C"), {"alpha": 0.5, "gamma": 1.0}),
        (({"B": -1.0, "C": 0.0, "D": 8.0}, "C", -2.0, "D"), {"alpha": 0.5, "gamma": 1.0}),
        # the exit: x is terminal (not in V), the target is r alone
        (({"B": -1.0, "C": 3.0, "D": 8.0}, "D", 10.0, "x"), {"alpha": 0.5, "gamma": 1.0}),
        # the 4x3 world, discounted
        (({(1, 1): 0.5, (1, 2): 0.7}, (1, 1), -0.04, (1, 2)), {"alpha": 0.1, "gamma": 0.9}),
        # a self-loop: V(s') is V(s) before the update
        (({"A": 2.0}, "A", 1.0, "A"), {"alpha": 0.25, "gamma": 0.5}),
    ],
    hint=(
        "target = r + gamma * V(s'), with V(s') = 0 for a state that is not in V (the end "
        "state x); then V[s] = V[s] + alpha * (target - V[s]), and return V."
    ),
)
def td_update(
    V: Mapping[Hashable, float], s: Hashable, r: float, s_next: Hashable, alpha: float, gamma: float
) -> dict:
    """``V`` with ``V(s)`` replaced by one TD(0) update after observing ``(s, r, s')``.

    ``V(s) <- V(s) + alpha (r + gamma V(s') - V(s))``; a state not in ``V`` (the end state
    ``x``) has value 0. Computed by :func:`rlnotes.td.td0_evaluate` on the single transition.
    """
    new = dict(V)
    new[s] = td0_evaluate([(s, "a", s_next, r)], alpha, gamma, V0=dict(V)).V[s]
    return new


# ----------------------------------------------------------------------------- the whole loop
class RandomWalk(TabularEnv):
    """Sutton & Barto's random walk as the checker hands it to the student: the environment of
    :func:`rlnotes.envs.random_walk` (observations 0..4 = A..E, 5 = the end state x, one action
    0 = "walk") with a short ``repr`` for the checker's report."""

    def __init__(self) -> None:
        super().__init__(random_walk().mdp)

    def __repr__(self) -> str:
        return "random_walk()"


def record_episodes(env: TabularEnv, episodes: int, seed: int) -> list[list[Transition]]:
    """The episodes a student's loop sees: ``env.reset(seed=seed)`` before the first episode,
    ``env.reset()`` before the others, then ``env.step(0)`` until ``terminated``."""
    states, out = env.mdp.states, []
    for e in range(episodes):
        s, _ = env.reset(seed=seed) if e == 0 else env.reset()
        episode, done = [], False
        while not done:
            s_next, r, terminated, truncated, _ = env.step(0)
            episode.append(Transition(states[s], "walk", states[s_next], r, terminated))
            s, done = s_next, terminated or truncated
        out.append(episode)
    return out


@exercise(
    [
        ((RandomWalk(), 1, 0.1, 1.0, 0), {}),  # one episode: only the last state moves
        ((RandomWalk(), 10, 0.1, 1.0, 0), {}),
        ((RandomWalk(), 100, 0.1, 1.0, 1), {}),  # Sutton & Barto's Figure 6.2 setting
        ((RandomWalk(), 30, 0.5, 0.9, 2), {}),  # discounted, a large step
    ],
    hint=(
        "V = np.full(env.observation_space.n, 0.5) with V[-1] = 0 (the end state); for each "
        "episode s, _ = env.reset(seed=seed) the first time, env.reset() after that; then "
        "s_next, r, terminated, truncated, _ = env.step(0); target = r if terminated else "
        "r + gamma * V[s_next]; V[s] += alpha * (target - V[s]); s = s_next; stop when "
        "terminated or truncated. Return V."
    ),
)
def td0_random_walk(
    env: TabularEnv, episodes: int, alpha: float, gamma: float, seed: int
) -> np.ndarray:
    """``V`` (one value per observation, the end state last, 0) after ``episodes`` episodes of
    TD(0) from ``V = 0.5``: :func:`rlnotes.td.td0_evaluate` on :func:`record_episodes`."""
    states = env.mdp.states
    result = td0_evaluate(record_episodes(env, episodes, seed), alpha, gamma, V0=WALK_V0)
    return np.array([0.0 if s == "x" else result.V.get(s, WALK_V0) for s in states])


# ----------------------------------------------------------------------------- predictions
@prediction(
    tol=0,
    explain=(
        "After n samples the start value keeps (1 - α)^n: 0.9^6 = 0.531, 0.9^7 = 0.478. "
        "With α = 0.1 the average 'remembers' about 1/α = 10 samples; its start value "
        "has lost half of its weight after 7."
    ),
)
def ema_start_weight() -> int:
    """How many samples until the start value of the exponential moving average (alpha = 0.1)
    keeps less than half of its weight (deck 000 "Exponential moving average"): the smallest
    n with (1 - 0.1)^n < 1/2, read off :func:`rlnotes.td.ema_weights`."""
    n = 1
    while _ema_weights(0.1, n).residual >= 0.5:
        n += 1
    return n


incomplete_episodes = Choice(
    "incomplete_episodes",
    """
    a) first-visit Monte-Carlo
        It needs the return G_t, the discounted sum of the rewards up to the end of the episode.
        Without an end there is no G_t to average.
    b) every-visit Monte-Carlo
        Every visit still waits for G_t, and G_t needs the episode's end: same problem as
        first-visit.
    c) TD(0)
        Each update needs only one step (s, r, s') and the current estimate V(s'): it learns during
        the patrol, with γ < 1 so that the values stay finite.
    d) neither: without episodes nothing can be learned
        The Bellman equation relates V(s) to V(s') one step later; TD uses exactly that, no episode
        end needed.
    """,
    correct="c",
)


@prediction(
    tol=0,
    explain=(
        "Inside the walk every reward is 0 and every value 0.5, so each TD error is "
        "0 + 0.5 - 0.5 = 0. Only the last step, into the end state, has a different target "
        "(1 on the right, 0 on the left): one value moves, by α · (±0.5) = ±0.05."
    ),
)
def first_episode_changes() -> int:
    """How many of the random walk's five values the first TD(0) episode changes."""
    episodes = rollouts(random_walk().mdp, {s: "walk" for s in "ABCDE"}, 1, rng=0)
    _, values = td0_episode_values(episodes, 0.1, 1.0, states=list("ABCDE"), V0=WALK_V0)
    return int(np.sum(values[1] != values[0]))


EXERCISES = checkers(globals(), Exercise, Prediction, Choice)
