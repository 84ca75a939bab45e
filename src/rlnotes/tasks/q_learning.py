"""Exercises of notebooks 05 and 06, Q-learning (deck 000 "Q-learning (one episode of)", "How
to explore?", "Q-learning: algorithm"; notebook 06: the cliff).

:data:`q_update` and :data:`epsilon_greedy_probs` (one update, one action's probability);
:data:`q_learning_grid`, the whole loop over ``env.reset()`` / ``env.step()`` on the BookGrid
without noise with a stated use of the random numbers, checked on seeded runs against a loop
written the same way (which reaches ``Q*`` of :func:`rlnotes.mdp.q_value_iteration`, see
tests/test_tasks_q_learning.py); :data:`q_after_two` (predict, then run); the choices
:data:`untried_first` (what an exploration function ``f(u, n) = u + k / n`` does first in a new
state) and :data:`cliff_online` (which learner earns more while it explores on the cliff).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence

import numpy as np

from ..control_batch import q_learning_from_batch
from ..envs.gridworld import GridWorld
from ..envs.worlds import AIMA_4X3
from ..exercises import Choice, Exercise, Prediction, checkers, exercise, prediction

__all__ = [
    "EXERCISES",
    "NoiselessBookGrid",
    "cliff_online",
    "epsilon_greedy_probs",
    "q_after_two",
    "q_learning_grid",
    "q_update",
    "untried_first",
]

_CROSS = {
    "B": {"north": 0.0, "south": 0.0, "east": 0.0, "west": 0.0},
    "C": {"north": 0.0, "south": 0.0, "east": 0.0, "west": 0.0},
    "D": {"exit": 0.0},
}
_CROSS_LATER = {
    "B": {"north": 0.0, "south": 0.0, "east": -0.5, "west": 0.0},
    "C": {"north": 0.0, "south": 0.0, "east": -0.5, "west": 0.0},
    "D": {"exit": 5.0},
}
_S_T = {"s": {"left": 1.0, "right": 2.0}, "t": {"left": -1.0, "right": 3.0, "up": 0.5}}


@exercise(
    [
        # deck 000's A-E grid, gamma = 1, alpha = 1/2: the first episode B -> C -> D -> exit
        ((_CROSS, "B", "east", -1.0, "C"), {"alpha": 0.5, "gamma": 1.0, "terminal": False}),
        ((_CROSS, "D", "exit", 10.0, "x"), {"alpha": 0.5, "gamma": 1.0, "terminal": True}),
        # the second episode: max_a Q(D, a) = 5 now
        ((_CROSS_LATER, "C", "east", -1.0, "D"), {"alpha": 0.5, "gamma": 1.0, "terminal": False}),
        # the max runs over all actions of s' (not the one taken, not the mean)
        ((_S_T, "s", "right", 0.5, "t"), {"alpha": 0.1, "gamma": 0.9, "terminal": False}),
        # a self-loop: the max uses Q(s, .) before the update
        (({"s": {"stay": 2.0, "go": 3.0}}, "s", "stay", 1.0, "s"), {"alpha": 0.25, "gamma": 0.5}),
        # terminal: no bootstrapping, whatever Q says about s'
        (
            ({"s": {"go": 1.0}, "G": {"go": 4.0}}, "s", "go", -1.0, "G"),
            {"alpha": 0.5, "gamma": 1.0, "terminal": True},
        ),
    ],
    hint=(
        "sample = r if terminal else r + gamma * max(Q[s_next].values()); then "
        "Q[s][a] = Q[s][a] + alpha * (sample - Q[s][a]), and return Q."
    ),
)
def q_update(
    Q: Mapping[Hashable, Mapping[Hashable, float]],
    s: Hashable,
    a: Hashable,
    r: float,
    s_next: Hashable,
    alpha: float,
    gamma: float,
    terminal: bool = False,
) -> dict:
    """``Q`` (``{state: {action: value}}``) after one Q-learning update for ``(s, a, r, s')``.

    ``sample = r`` if ``terminal`` else ``r + gamma max_a' Q[s'][a']``;
    ``Q[s][a] <- Q[s][a] + alpha (sample - Q[s][a])``. Computed by
    :func:`rlnotes.control_batch.q_learning_from_batch` on the one transition, with the pairs of
    ``Q`` as the legal actions.
    """
    states = list(dict.fromkeys([*Q, s_next]))
    actions = list(dict.fromkeys(b for row in Q.values() for b in row))
    rows = [Q.get(st, {}) for st in states]
    res = q_learning_from_batch(
        [(s, a, s_next, r, bool(terminal))],
        alpha,
        gamma,
        states=states,
        actions=actions,
        Q0=np.array([[row.get(b, 0.0) for b in actions] for row in rows]),
        terminal_states=(),
        available=np.array([[b in row for b in actions] for row in rows]),
    )
    new = {st: dict(row) for st, row in Q.items()}
    new[s][a] = float(res.Q[states.index(s), actions.index(a)])
    return new


@exercise(
    [
        (([1.0, 3.0, 2.0], 0.1), {}),
        (([1.0, 3.0, 2.0, 0.0], 0.2), {}),
        (([5.0, 5.0, 1.0], 0.3), {}),
        (([0.0, 0.0, 0.0, 0.0], 0.2), {}),
        (([-1.0, 2.0], 0.0), {}),
        (([-1.0, 2.0, 0.5], 1.0), {}),
    ],
    hint=(
        "every action gets epsilon / len(q_values) (the random choice); the greedy action gets "
        "1 - epsilon on top, shared equally when several actions tie at the maximum."
    ),
)
def epsilon_greedy_probs(q_values: Sequence[float], epsilon: float) -> list[float]:
    """``p(a) = eps / |A| + (1 - eps) / |greedy|`` for the actions tied at ``max Q``, else
    ``eps / |A|`` (the rule of :func:`rlnotes.exploration.epsilon_greedy`)."""
    q = np.asarray(q_values, dtype=float)
    greedy = q == q.max()
    p = np.full(q.size, epsilon / q.size) + np.where(greedy, (1 - epsilon) / greedy.sum(), 0.0)
    return p.tolist()


# ----------------------------------------------------------------------------- the whole loop
class NoiselessBookGrid(GridWorld):
    """The checker's small grid: the Berkeley BookGrid (the 4x3 world, living reward 0) without
    noise, episodes cut after 100 steps; a short ``repr`` for the checker's report.

    Observations are the indices of ``env.mdp.states``, actions those of ``env.mdp.actions``
    (north, south, east, west, exit); ``env.mdp.available[s, a]`` says whether ``a`` can be
    taken in ``s`` (the two exits have only ``exit``, the end state none)."""

    def __init__(self) -> None:
        super().__init__(AIMA_4X3, noise=0.0, living_reward=0.0, max_steps=100, name="book_grid")

    def __repr__(self) -> str:
        return "book_grid(noise=0)"


@exercise(
    [
        ((NoiselessBookGrid(), 1, 0.5, 0.9, 0.3, 0), {}),  # one episode
        ((NoiselessBookGrid(), 50, 0.5, 0.9, 0.3, 1), {}),
        ((NoiselessBookGrid(), 50, 1.0, 0.9, 1.0, 2), {}),  # always random, alpha = 1
        ((NoiselessBookGrid(), 20, 0.2, 1.0, 0.1, 3), {}),  # gamma = 1, little exploration
    ],
    hint=(
        "rng = np.random.default_rng(seed); legal = env.mdp.available; Q = np.where(legal, 0.0, "
        "-np.inf). Per episode: s, _ = env.reset(seed=seed) the first time, env.reset() after; "
        "per step exactly one rng.random(): below epsilon a = rng.choice(np.flatnonzero("
        "legal[s])), else a = np.argmax(Q[s]); then s_next, r, terminated, truncated, _ = "
        "env.step(a); sample = r if terminated else r + gamma * max(Q[s_next]); "
        "Q[s, a] += alpha * (sample - Q[s, a]); s = s_next; stop when terminated or truncated."
    ),
)
def q_learning_grid(
    env: GridWorld, episodes: int, alpha: float, gamma: float, epsilon: float, seed: int
) -> np.ndarray:
    """Q-learning (deck 000, "Q-learning: algorithm") with the exercise's use of randomness.

    ``rng = np.random.default_rng(seed)``; ``Q[s, a] = 0`` where ``a`` is available in ``s``,
    ``-inf`` elsewhere. Each episode starts with ``env.reset(seed=seed)`` (the first) or
    ``env.reset()``; each step draws ``rng.random()`` once: below ``epsilon`` the action is
    ``rng.choice`` of the available ones, else ``np.argmax(Q[s])`` (the first largest). Then
    ``sample = r`` if ``terminated`` else ``r + gamma max_a Q[s', a]`` and
    ``Q[s, a] += alpha (sample - Q[s, a])``, until terminated or truncated. Returns ``Q``.
    """
    rng = np.random.default_rng(seed)
    legal = env.mdp.available
    Q = np.where(legal, 0.0, -np.inf)
    for episode in range(episodes):
        s, _ = env.reset(seed=seed) if episode == 0 else env.reset()
        done = False
        while not done:
            if rng.random() < epsilon:
                a = int(rng.choice(np.flatnonzero(legal[s])))
            else:
                a = int(np.argmax(Q[s]))
            s_next, r, terminated, truncated, _ = env.step(a)
            sample = r if terminated else r + gamma * np.max(Q[s_next])
            Q[s, a] += alpha * (sample - Q[s, a])
            s, done = s_next, terminated or truncated
    return Q


# ----------------------------------------------------------------------------- predictions
@prediction(
    tol=0.01,
    explain=(
        "First pass: Q(B, east) = -0.5, Q(C, east) = -0.5 (max_a Q(D, a) is still 0), "
        "Q(D, exit) = 5. Second pass: sample = -1 + 1 · 5 = 4, so "
        "Q(C, east) = -0.5 + 0.5 · (4 - (-0.5)) = 1.75. One pass moves the +10 back one step."
    ),
)
def q_after_two() -> float:
    """``Q(C, east)`` after deck 000's first episode twice (alpha = 1/2, gamma = 1, Q0 = 0)."""
    Q = {s: dict(row) for s, row in _CROSS.items()}
    episode = [("B", "east", -1.0, "C", False), ("C", "east", -1.0, "D", False)]
    episode += [("D", "exit", 10.0, "x", True)]
    for s, a, r, s_next, terminal in episode + episode:
        Q = q_update.reference(Q, s, a, r, s_next, 0.5, 1.0, terminal)
    return Q["C"]["east"]


untried_first = Choice(
    "untried_first",
    """
    a) the action with the largest Q(s, a)
        Not while some action is untried: its n = 0 gives f = +inf, larger than any u + k/n of a
        tried one.
    b) every untried action once, before it repeats any
        An untried action has f(u, 0) = +inf, so the greedy choice on f takes each untried action
        first; afterwards the bonus k/n shrinks with every try.
    c) a random action with probability ε
        That is ε-greedy. The exploration function needs no random numbers: it is greedy on the
        optimistic values f(u, n).
    d) the action it has tried most often
        The other way round: k/n is largest for the least tried actions.
    """,
    correct="b",
)

cliff_online = Choice(
    "cliff_online",
    """
    a) Q-learning
        Q-learning learns the values of the optimal path along the edge, but it still explores with
        ε = 0.1 there, and an exploring step next to the edge falls in (-100). Its return while
        learning is the worse one.
    b) SARSA
        SARSA's target uses the action it really takes next, exploration included, so it learns that
        the edge is dangerous for an ε-greedy walker and takes the safer path along the top: fewer
        falls, a better return while it explores.
    c) both the same: they learn the same Q
        They learn different things: Q-learning the optimal Q*, SARSA the Q of the ε-greedy policy
        it follows. The paths differ, so do the returns.
    d) neither learns anything with a fixed ε
        Both learn good paths with a fixed ε; what a fixed ε prevents is the return reaching the
        optimum -13 while exploring.
    """,
    correct="b",
)


EXERCISES = checkers(globals(), Exercise, Prediction, Choice)
