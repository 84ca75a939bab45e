"""Exercises of notebook 03, direct (Monte-Carlo) evaluation (deck 000 "Direct evaluation
algorithm", its first-visit version; deck 001's constant step): :data:`returns_backwards`,
:data:`first_visit_mc`, :data:`constant_alpha_value` (expected values from :mod:`rlnotes.mc`),
:data:`v_32` (predict, then run) and :data:`m_and_n` (the deck's quiz on ``N`` and ``M``).

The checks show episodes by name (``AE_EPISODES``, ``RN_EPISODES``: the decks' A-E episodes
and Russell & Norvig's trials; ``SAMPLED_4X3``: 30 seeded episodes of the deck's policy in the
4x3 world).
"""

from __future__ import annotations

from collections.abc import Sequence

from rlnotes.envs import AIMA_4X3_POLICY, aima_4x3
from rlnotes.exercises import Choice, Exercise, checkers, exercise, prediction
from rlnotes.experience import Episode, Transition, parse_episodes
from rlnotes.mc import DECK_AE, RN_TRIALS, episode_returns, mc_evaluate
from rlnotes.rollouts import rollouts

__all__ = [
    "AE_EPISODES",
    "EXERCISES",
    "EpisodeSet",
    "RN_EPISODES",
    "SAMPLED_4X3",
    "constant_alpha_value",
    "first_visit_mc",
    "m_and_n",
    "returns_backwards",
    "v_32",
]


class EpisodeSet(Sequence):
    """A read-only list of episodes with a short name, so a check prints ``AE_EPISODES``
    instead of every transition. Iterate it: ``for episode in episodes:`` and then
    ``for s, a, s_next, r in episode:``."""

    def __init__(self, name: str, episodes: Sequence[Episode]) -> None:
        self.name = name
        self._episodes = list(episodes)

    def __getitem__(self, i):  # type: ignore[override]
        return self._episodes[i]

    def __len__(self) -> int:
        return len(self._episodes)

    def __repr__(self) -> str:
        return self.name


#: Deck 000's four A-E episodes (``B, east, C, -1`` ...), gamma = 1 on the slides.
AE_EPISODES = EpisodeSet("AE_EPISODES", parse_episodes(DECK_AE))
#: Deck 000's three Russell & Norvig trials in the 4x3 world (-0.04 per move).
RN_EPISODES = EpisodeSet("RN_EPISODES", parse_episodes(RN_TRIALS))
#: 30 episodes of the deck's policy in the 4x3 world, sampled from the true model (seed 3).
SAMPLED_4X3 = EpisodeSet("SAMPLED_4X3", rollouts(aima_4x3().mdp, AIMA_4X3_POLICY, 30, rng=3))

_TRIAL = [-0.04] * 7 + [1.0]  # trial 1: seven moves, then the exit's +1


@exercise(
    [
        ((_TRIAL, 1.0), {}),  # .72, .76, ..., .96, 1
        (([-1.0, -1.0, 10.0], 1.0), {}),  # A-E episode 1: B 8, C 9, D 10
        (([-1.0, -1.0, 10.0], 0.5), {}),  # B 1, C 4, D 10
        (([-0.04, -0.04, -0.04, -0.04, -1.0], 0.9), {}),  # trial 3 discounted
        (([5.0, 3.0], 0.0), {}),  # gamma = 0: G_t = R_{t+1}
    ],
    hint=(
        "start with G = 0 and walk the rewards from the last to the first: "
        "G = r + gamma * G, collect each G, then reverse the list so that it starts with G_0"
    ),
)
def returns_backwards(rewards: Sequence[float], gamma: float) -> list[float]:
    """The returns ``G_0, ..., G_{T-1}`` of one episode by the deck's backward loop
    ``G <- R_{t+1} + gamma G`` (:func:`rlnotes.mc.episode_returns`)."""
    steps = [Transition(t, "a", t + 1, r) for t, r in enumerate(rewards)]
    return episode_returns(steps, gamma)


@exercise(
    [
        ((AE_EPISODES, 1.0), {}),  # A -10, B 8, C (9 + 9 + 9 - 11) / 4 = 4, D 10, E -2
        ((RN_EPISODES, 1.0), {}),  # (3, 2): (0.92 - 1.04) / 2 = -0.06; (1, 2): 0.76, not 0.787
        ((RN_EPISODES, 0.9), {}),
        ((SAMPLED_4X3, 1.0), {}),
        ((SAMPLED_4X3, 0.9), {}),
    ],
    hint=(
        "for each episode: G = 0, walk the steps backwards (t = T-1, ..., 0) with "
        "G = r + gamma * G, and append G to returns[s] only when s does not appear among the "
        "states S_0, ..., S_{t-1} before step t; at the end V[s] = mean of returns[s] for every "
        "state that has a return (no entry for the others)"
    ),
)
def first_visit_mc(episodes: Sequence[Episode], gamma: float) -> dict:
    """The whole first-visit MC loop: ``{state: V(state)}`` from a list of episodes, the mean of
    the returns after each state's first visit (:func:`rlnotes.mc.mc_evaluate`)."""
    return mc_evaluate(list(episodes), gamma, first_visit=True).V


@exercise(
    [
        (([9.0, 9.0, 9.0, -11.0], 0.5), {}),  # 4.5, 6.75, 7.875, -1.5625
        (([9.0, 9.0, 9.0, -11.0], 1.0), {}),  # alpha = 1: the last return, -11
        (([9.0, 9.0, 9.0, -11.0], 0.25), {"v0": 4.0}),
        (([0.72, 0.72, -1.16], 0.1), {}),
    ],
    hint=(
        "start from V = v0 and, for each return G in the given order, move V a step alpha "
        "towards it: V = V + alpha * (G - V); return the final V"
    ),
)
def constant_alpha_value(returns: Sequence[float], alpha: float, v0: float = 0.0) -> float:
    """``V(s) <- V(s) + alpha (G - V(s))`` over a list of returns, from ``V = v0``: each return
    as a one-step episode of state ``s``, run through :func:`rlnotes.mc.mc_evaluate`."""
    episodes = [[Transition("s", "a", "x", G, True)] for G in returns]
    return mc_evaluate(episodes, 1.0, alpha=alpha, V0=v0).V["s"]


@prediction(
    tol=0.005,
    explain=(
        "Trial 1 never visits (3, 2). Trial 2: (3, 2) -> (3, 3) -> (4, 3) -> exit, "
        "G = -0.04 - 0.04 + 1 = 0.92. Trial 3: (3, 2) -> (4, 2) -> exit, G = -0.04 - 1 = -1.04. "
        "v(3, 2) = (0.92 - 1.04) / 2 = -0.06."
    ),
)
def v_32() -> float:
    """``v(3, 2)`` after the three trials (first-visit, gamma 1): ``-0.06``."""
    return first_visit_mc.reference(RN_EPISODES, 1.0)[(3, 2)]


m_and_n = Choice(
    "m_and_n",
    """
    A) N = M
        Only for a state that every episode visits, such as the start (1, 1). In the A-E example A
        is reached in one episode of four: N(A) = 1 < M = 4.
    B) N <= M
        First-visit MC takes at most one return per episode, and none from an episode that never
        reaches the state: N(s) = the number of episodes through s <= M.
    C) N >= M
        That would need a return from every episode, but a state need not be visited in every
        episode (A: N = 1, M = 4).
    D) N has no relation to M
        Right for every-visit MC (trial 1 alone gives N(1, 2) = 2 > M = 1), but first-visit takes
        one return per episode at most, so N <= M.
    """,
    correct="B",
)


EXERCISES = checkers(globals(), Exercise)
