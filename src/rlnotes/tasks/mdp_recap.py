"""Exercises of notebook 00 (MDP recap), in plain Python dicts so the slides' sums read as code.

A model is ``{state: {action: [(p, s_next, r), ...]}}`` -- ``p = p(s'|s,a)``, ``r = r(s,a,s')``
(a cost ``c`` for a cost world such as the swamp) -- with ``{}`` for a terminal state;
values are ``{state: V(s)}``; Q-values ``{state: {action: Q(s, a)}}``. :func:`model_dict`,
:func:`value_dict` and :func:`q_table` turn the package's arrays into these.

Exercises, their expected values from :mod:`rlnotes.mdp`, never typed in: :data:`bellman_backup`
(on the BookGrid, gamma 0.9: ``V_2(3, 3) = 0.8 * 0.9 * 1 = 0.72``, CS188; on the 4x3 world,
gamma 1: ``V*`` is a fixed point, ``0.705`` at (1, 1), Russell & Norvig Fig. 17.3);
:data:`greedy_policy_from_q` (``argmin`` of cost for the swamp); :data:`evaluation_sweep`
(deck 000's policy on the 4x3 world, policy iteration's swamp policy); :data:`v2_33` (predict,
then run).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping

import numpy as np

from rlnotes.envs import AIMA_4X3_POLICY, aima_4x3, book_grid, swamp
from rlnotes.exercises import Exercise, checkers, exercise, prediction
from rlnotes.mdp import (
    TabularMDP,
    greedy_policy,
    policy_evaluation,
    policy_iteration,
    q_value_iteration,
    value_iteration,
)

__all__ = [
    "DECK_POLICY_4X3",
    "EXERCISES",
    "bellman_backup",
    "evaluation_sweep",
    "greedy_policy_from_q",
    "model_dict",
    "q_table",
    "v2_33",
    "value_dict",
]

Model = dict[Hashable, dict[Hashable, list[tuple[float, Hashable, float]]]]


# ----------------------------------------------------------------------------- arrays -> dicts
def model_dict(mdp: TabularMDP) -> Model:
    """``{s: {a: [(p, s', r), ...]}}`` over the legal actions, outcomes with ``p > 0`` only; a
    cost world's ``r`` is the cost ``c = -r`` (the swamp pays 1 a step). Terminal states map to
    ``{}``."""
    sign = -1.0 if mdp.is_cost else 1.0
    out: Model = {s: {} for s in mdp.states}
    for i, j in zip(*np.nonzero(mdp.available), strict=True):
        out[mdp.states[i]][mdp.actions[j]] = [
            (float(mdp.P[i, j, k]), mdp.states[k], sign * float(mdp.R[i, j, k]) + 0.0)
            for k in np.flatnonzero(mdp.P[i, j] > 0)
        ]
    return out


def value_dict(mdp: TabularMDP, V: np.ndarray) -> dict:
    """``{s: V(s)}`` (costs for a cost world; ``-0.0`` written as ``0.0``)."""
    return {s: v + 0.0 for s, v in mdp.table(mdp.to_display(V)).items()}


def q_table(mdp: TabularMDP, Q: np.ndarray) -> dict:
    """``{s: {a: Q(s, a)}}`` over the legal actions (costs for a cost world); ``{}`` if none."""
    shown = mdp.to_display(Q)
    return {
        s: {a: float(shown[i, j]) + 0.0 for j, a in enumerate(mdp.actions) if mdp.available[i, j]}
        for i, s in enumerate(mdp.states)
    }


# ----------------------------------------------------------------------------- exercises
#: Deck 000's policy on the 4x3 world ("Direct evaluation from episodes"): → → → +1 / ↑ ↑ -1 /
#: ↑ ← ← ←.
DECK_POLICY_4X3 = dict(AIMA_4X3_POLICY)


def _backup_cases() -> list:
    cases = []
    for env, gamma, picks in (
        (book_grid(), 0.9, [((3, 3), 1), ((3, 3), 2), ((2, 3), 2), ((3, 2), 2)]),
        (aima_4x3(), 1.0, [((1, 1), 0), ((3, 1), 3), ((1, 1), -1)]),
    ):
        mdp = env.mdp
        hist = value_iteration(mdp, gamma).history
        model = model_dict(mdp)
        for s, k in picks:
            k = len(hist) - 1 if k == -1 else k  # -1: V* itself, a fixed point of the backup
            V = value_dict(mdp, hist[k])
            expected = float(hist[min(k + 1, len(hist) - 1)][mdp.index(s)])
            cases.append(((model[s], V), {"gamma": gamma}, expected))
    return cases


@exercise(
    _backup_cases(),
    hint=(
        "V_{k+1}(s) = max over actions a of [sum over (p, s_next, r) in transitions[a] of "
        "p * (r + gamma * V[s_next])]: the sum inside, the max outside"
    ),
)
def bellman_backup(transitions: Mapping, V: Mapping, gamma: float) -> float:
    """One backup of value iteration for one state,
    ``V_{k+1}(s) = max_a sum_{(p, s', r) in transitions[a]} p (r + gamma V_k(s'))``."""
    return max(sum(p * (r + gamma * V[s2]) for p, s2, r in out) for out in transitions.values())


def _greedy_cases() -> list:
    cases = []
    for mdp, gamma, solve, minimize in (
        (aima_4x3().mdp, 1.0, q_value_iteration, False),
        (book_grid().mdp, 0.9, q_value_iteration, False),
        (swamp().mdp, 0.97, policy_iteration, True),
    ):
        Q = solve(mdp, gamma).Q
        pi = {s: acts[0] for s, acts in greedy_policy(mdp, Q).items() if acts}
        cases.append(((q_table(mdp, Q),), {"minimize": minimize}, pi))
    return cases


@exercise(
    _greedy_cases(),
    hint=(
        "for each state s with a non-empty Q[s], take the action with the largest Q[s][a] "
        "(smallest with minimize=True): max(Q[s], key=Q[s].get); leave out states with no actions"
    ),
)
def greedy_policy_from_q(Q: Mapping, minimize: bool = False) -> dict:
    """``{s: argmax_a Q(s, a)}`` (``argmin`` if ``minimize``), states without actions left out;
    of tied actions the first in ``Q[s]``."""
    pick = min if minimize else max
    return {s: pick(q, key=q.get) for s, q in Q.items() if q}


def _sweep_cases() -> list:
    sw = swamp().mdp
    cases = []
    for mdp, policy, gamma, ks in (
        (aima_4x3().mdp, DECK_POLICY_4X3, 1.0, [0, 1, 5]),
        (sw, policy_iteration(sw, 0.97).extra["policies"][-1], 0.97, [0, 3]),
    ):
        hist = policy_evaluation(mdp, policy, gamma).history
        model = model_dict(mdp)
        for k in ks:
            V, expected = value_dict(mdp, hist[k]), value_dict(mdp, hist[k + 1])
            cases.append(((model, dict(policy), V), {"gamma": gamma}, expected))
    return cases


@exercise(
    _sweep_cases(),
    hint=(
        "new[s] = sum over (p, s_next, r) in model[s][policy[s]] of p * (r + gamma * V[s_next]), "
        "and 0 where model[s] is empty (terminal); read the OLD V on the right-hand side: build "
        "a new dict, do not change V in place"
    ),
)
def evaluation_sweep(model: Mapping, policy: Mapping, V: Mapping, gamma: float) -> dict:
    """One sweep of iterative policy evaluation,
    ``{s: sum_{(p, s', r) in model[s][pi(s)]} p (r + gamma V(s'))}``, 0 for terminal ``s``;
    every right-hand side uses the old ``V``."""
    return {
        s: sum(p * (r + gamma * V[s2]) for p, s2, r in acts[policy[s]]) if acts else 0.0
        for s, acts in model.items()
    }


@prediction(
    tol=0.005,
    explain=(
        "V_1 is -0.04 in every non-exit cell and +1 / -1 in the exits. From (3, 3) east reaches "
        "the +1 exit with 0.8: 0.8 (-0.04 + 1); it bumps into the top edge and stays with 0.1, "
        "or slips south to (3, 2) with 0.1, each worth -0.04 + V_1 = -0.08. "
        "V_2(3, 3) = 0.768 - 0.008 - 0.008 = 0.752."
    ),
)
def v2_33() -> float:
    """``V_2(3, 3)`` of the 4x3 world, gamma 1, by value iteration."""
    mdp = aima_4x3().mdp
    return float(value_iteration(mdp, 1.0).history[2][mdp.index((3, 3))])


EXERCISES = checkers(globals(), Exercise)
