"""Exercises of notebook 02, model-based learning (deck 000 "(Transition) Model-based learning",
"Learning transition model", "Learning reward function", "Model based vs model-free:
Expected age"): :data:`t_hat`, :data:`r_hat`, :data:`expected_age_two_ways`, and
:data:`learned_v_b` (predict, then run). The expected answers come from
:mod:`rlnotes.model_based` (``estimate_model``, ``expected_age``).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence

from rlnotes.envs import CROSS_POLICY, cross_grid
from rlnotes.exercises import Exercise, checkers, exercise, prediction
from rlnotes.experience import Transition, parse_episodes
from rlnotes.mc import DECK_AE
from rlnotes.mdp import value_iteration
from rlnotes.model_based import estimate_model, expected_age, sample_ages
from rlnotes.rollouts import rollouts

__all__ = ["EXERCISES", "expected_age_two_ways", "learned_v_b", "r_hat", "t_hat"]

_DECK_COUNTS = estimate_model(DECK_AE).counts
_CROSS_COUNTS = estimate_model(rollouts(cross_grid().mdp, dict(CROSS_POLICY), 20, rng=2)).counts
_C_NORTH_COUNTS = {
    ("C", "north", "A"): 7,
    ("C", "north", "B"): 2,
    ("C", "north", "D"): 1,
    ("C", "east", "D"): 5,
}
_DECK_TRANSITIONS = [tuple(t) for ep in parse_episodes(DECK_AE) for t in ep]
_NOISY = [
    ("C", "east", "D", -1.0),
    ("C", "east", "D", -3.0),
    ("C", "east", "A", 2.0),
    ("C", "east", "D", -5.0),
]


@exercise(
    [
        ((_DECK_COUNTS, "C", "east"), {}),
        ((_DECK_COUNTS, "B", "east"), {}),
        ((_C_NORTH_COUNTS, "C", "north"), {}),
        ((_CROSS_COUNTS, "C", "east"), {}),
    ],
    hint=(
        "T̂(s, a, s') = N(s, a, s') / N(s, a) with N(s, a) = sum over s' of N(s, a, s'); "
        "use only the keys (s, a, s') whose first two entries are the given s and a, and "
        "return {s': probability} for the s' that were observed."
    ),
)
def t_hat(counts: Mapping[tuple, int], s: Hashable, a: Hashable) -> dict:
    """``{s': T_hat(s, a, s') = N(s, a, s') / N(s, a)}`` over the observed ``s'``, from a dict
    of counts: counts -> transitions -> :func:`rlnotes.model_based.estimate_model`."""
    ts = [Transition(s0, a0, s1, 0.0) for (s0, a0, s1), n in counts.items() for _ in range(n)]
    model = estimate_model(ts, terminal=())
    return {s1: p for (s0, a0, s1), p in model.T_hat.items() if (s0, a0) == (s, a)}


@exercise(
    [
        ((_DECK_TRANSITIONS, "C", "east", "D"), {}),
        ((_DECK_TRANSITIONS, "A", "exit", "x"), {}),
        ((_NOISY, "C", "east", "D"), {}),
        ((_NOISY, "C", "east", "A"), {}),
    ],
    hint=(
        "collect the rewards r of every transition (s, a, s', r) that matches the given "
        "(s, a, s') and return their average (sum / count)."
    ),
)
def r_hat(transitions: Sequence[tuple], s: Hashable, a: Hashable, s_next: Hashable) -> float:
    """``R_hat(s, a, s')``: the mean reward observed on ``(s, a, s')``."""
    return estimate_model([Transition(*t) for t in transitions], terminal=()).R_hat[(s, a, s_next)]


@exercise(
    [
        (([20, 21, 21, 30],), {}),
        (([18, 18, 18, 65],), {}),
        (([int(a) for a in sample_ages(40, rng=1)],), {}),
    ],
    hint=(
        "return (P_hat, model_based, model_free): P_hat = {age: num(age) / N}, "
        "model_based = sum over ages of P_hat[a] * a, model_free = sum(samples) / N."
    ),
)
def expected_age_two_ways(samples: Sequence[float]) -> tuple[dict, float, float]:
    """``P_hat(a) = num(a) / N``, then ``sum_a P_hat(a) a`` (model based) and
    ``(1/N) sum_i a_i`` (model free)."""
    est = expected_age(samples)
    return est.P_hat, est.model_based, est.model_free


@prediction(
    tol=0.05,
    explain=(
        "The learned model knows one action per state. V(D) = +10, V(A) = -10, "
        "V(C) = 0.75 (-1 + 10) + 0.25 (-1 - 10) = 4, and B goes east to C for sure: "
        "V(B) = -1 + V(C) = 3. Both of B's own returns were +8, but the model uses what all four "
        "episodes taught about C."
    ),
)
def learned_v_b() -> float:
    """``V(B)`` of the model learned from the slides' four episodes, solved with gamma = 1:
    ``-1 + 0.75 (-1 + 10) + 0.25 (-1 - 10) = 3``."""
    return float(value_iteration(estimate_model(DECK_AE).mdp, 1.0).table()["B"])


EXERCISES = checkers(globals(), Exercise)
