"""Model-free control: Q-learning and SARSA, as on the slides.

Deck 000 "Q-learning (one episode of)": after every step ``(S, A, R, S')``

    sample = R + gamma max_a' Q(S', a')             Q-learning (off-policy)
    sample = R + gamma Q(S', A')                    SARSA (A' = the action taken next in S')
    Q(S, A) <- Q(S, A) + alpha (sample - Q(S, A))

Deck 001 writes the same update with costs and min: a cost world stores ``reward = -cost``, and
min over costs is max over rewards; its results also give ``costs = -returns``.

Both learners below are plain loops over ``env.reset()`` / ``env.step()``, so they run on our
worlds and on Gymnasium's (``gymnasium.make("CliffWalking-v1")``) alike. Averaging many runs
(``runs > 1``, or one parameter value per run) goes to the fast twin in
:mod:`rlnotes.fast.control`, which a test proves bit-identical to these loops.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._learner import ControlResult, start_run
from ._validate import check_int
from .exploration import choose_epsilon_greedy, exploration_function

__all__ = ["ControlResult", "q_learning", "sarsa"]


def choose(Q_s: np.ndarray, N_s: np.ndarray, epsilon: float, k: float | None, rng) -> int:
    """The behaviour policy: epsilon-greedy on ``Q(s, .)``, or on ``f(Q(s, .), N(s, .))``
    with the exploration function ``f(u, n) = u + k / n`` when ``k`` is given."""
    values = Q_s if k is None else exploration_function(Q_s, N_s, k)
    coin, pick = rng.random(2)  # what epsilon_greedy draws; its checks were made at the start
    return choose_epsilon_greedy(values, epsilon, coin, pick)


def q_learning(env, episodes, alpha, gamma, epsilon=None, runs=1, rng=None, **options):
    """Q-learning (deck 000 "Q-learning: algorithm"), off-policy TD control.

    For every step ``(S, A, R, S')`` of the epsilon-greedy behaviour policy::

        sample = R + gamma * max_a' Q(S', a')     (sample = R when S' is terminal)
        Q(S, A) <- Q(S, A) + alpha * (sample - Q(S, A))

    ``alpha``: a number in (0, 1] or a function of the visit count ``N(S, A)`` (this visit
    included), e.g. ``lambda n: 1 / n``. ``epsilon``: a number in [0, 1] or a function of the
    episode number (0-based). ``options``: ``Q0`` (a number or an ``(S, A)`` table),
    ``exploration=k`` (choose by ``f(u, n) = u + k / n``), ``max_steps`` (a time limit that
    bootstraps; default the env's own, else 10 000), ``record_Q_every``, ``trace=True`` (every
    update as a record ``s, a, r, s_next, old, sample, new``). ``runs > 1`` (or a list of
    values per run) averages independent runs: see :mod:`rlnotes.fast.control`. Returns a
    :class:`ControlResult`.
    """
    if _many_runs(runs, alpha, gamma, epsilon, options):
        return _fast().learn("q_learning", env, episodes, alpha, gamma, epsilon, runs, rng, options)
    # the checked parameters p, the tables Q = Q0 and N = 0, the record of the run
    p, Q, N, log = start_run("q_learning", env, episodes, alpha, gamma, epsilon, rng, options)
    for episode in range(episodes):
        s, _ = env.reset(seed=p.seed if episode == 0 else None)
        for t in range(p.max_steps):
            # ---- the slide: act epsilon-greedily, observe (S, A, R, S'), update Q(S, A) ----
            a = choose(Q[s], N[s], p.epsilon(episode), p.k, p.rng)
            s2, r, terminated, truncated, _ = env.step(a)
            sample = r if terminated else r + p.gamma * Q[s2].max()
            N[s, a] += 1
            old = Q[s, a]
            Q[s, a] = old + p.alpha(N[s, a]) * (sample - old)
            log.update(s, a, r, s2, old, sample, Q[s, a])
            s = s2
            if terminated or truncated:
                break
        log.end_episode(Q, t + 1, terminated)
    return log.result(Q, N)


def sarsa(env, episodes, alpha, gamma, epsilon=None, runs=1, rng=None, **options):
    """SARSA (deck 000: "SARSA takes Q(S_{t+1}, A_{t+1}) directly, not the max"), on-policy.

    For every ``(S, A, R, S', A')``, ``A'`` the epsilon-greedy action the agent will take in
    ``S'`` (chosen before the update)::

        sample = R + gamma * Q(S', A')            (sample = R when S' is terminal)
        Q(S, A) <- Q(S, A) + alpha * (sample - Q(S, A))

    At a time limit (truncation) ``A'`` is chosen but not taken, and the sample bootstraps from
    it. Parameters and result as for :func:`q_learning`.
    """
    if _many_runs(runs, alpha, gamma, epsilon, options):
        return _fast().learn("sarsa", env, episodes, alpha, gamma, epsilon, runs, rng, options)
    # the checked parameters p, the tables Q = Q0 and N = 0, the record of the run
    p, Q, N, log = start_run("sarsa", env, episodes, alpha, gamma, epsilon, rng, options)
    for episode in range(episodes):
        s, _ = env.reset(seed=p.seed if episode == 0 else None)
        a = choose(Q[s], N[s], p.epsilon(episode), p.k, p.rng)
        for t in range(p.max_steps):
            # ---- the slide: take A, observe R, S', choose A', update Q(S, A) ----
            s2, r, terminated, truncated, _ = env.step(a)
            if terminated:
                sample = r
            else:
                a2 = choose(Q[s2], N[s2], p.epsilon(episode), p.k, p.rng)
                sample = r + p.gamma * Q[s2, a2]
            N[s, a] += 1
            old = Q[s, a]
            Q[s, a] = old + p.alpha(N[s, a]) * (sample - old)
            log.update(s, a, r, s2, old, sample, Q[s, a])
            if terminated or truncated:
                break
            s, a = s2, a2
        log.end_episode(Q, t + 1, terminated)
    return log.result(Q, N)


# --------------------------------------------------------------------------------------------
# plumbing: many runs go to the fast twin
# --------------------------------------------------------------------------------------------
def _many_runs(runs: Any, alpha: Any, gamma: Any, epsilon: Any, options: dict) -> bool:
    """More than one run, or a parameter given as one value per run (a list or an array)?"""
    values = (alpha, gamma, epsilon, options.get("exploration"))
    many = any(isinstance(v, list | tuple | np.ndarray) for v in values)
    return check_int("runs", runs, 1) > 1 or many


def _fast():
    from .fast import control

    return control
