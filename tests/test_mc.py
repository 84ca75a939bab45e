"""Direct (Monte-Carlo) evaluation: the decks' worked examples, first- vs every-visit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlnotes.envs import random_walk
from rlnotes.experience import Episode, Transition, parse_episodes
from rlnotes.mc import episode_returns, mc_evaluate, mc_evaluate_q
from rlnotes.rollouts import rollouts
from tests.slides import DECK_AE, RN_TRIALS  # noqa: E402  (the slides' text)


def test_direct_evaluation_grid_example_deck_000():
    """Deck 000 slide 19 (notes): A = -10, B = +8, C = +4, D = +10, E = -2 with gamma = 1.
    Slide 20: the returns of C are 9, 9, 9, -11 and v(C) = (9 + 9 + 9 - 11) / 4 = 4."""
    res = mc_evaluate(parse_episodes(DECK_AE), gamma=1.0)
    assert res.V == {"A": -10.0, "B": 8.0, "C": 4.0, "D": 10.0, "E": -2.0}
    assert res.returns["C"] == [9.0, 9.0, 9.0, -11.0]
    assert res.returns["E"] == [8.0, -12.0]
    assert res.N == {"A": 1, "B": 2, "C": 4, "D": 3, "E": 2}
    assert res.n_episodes == 4 and res.n_truncated == 0
    assert len(res.history) == 4 and res.history[-1] == res.V
    assert res.history[0] == {"D": 10.0, "C": 9.0, "B": 8.0}
    # nothing is revisited within an episode: every-visit gives the same numbers
    ev = mc_evaluate(parse_episodes(DECK_AE), gamma=1.0, first_visit=False)
    assert ev.V == res.V and ev.N == res.N


def test_first_visit_n_is_at_most_m_deck_000_quiz():
    """Deck 000 slide 20 quiz: "For first-visit variant, B (N <= M) is correct": N(s) is the
    number of episodes that visit s, never more than M = 4."""
    res = mc_evaluate(parse_episodes(DECK_AE), gamma=1.0, first_visit=True)
    assert all(n <= res.n_episodes for n in res.N.values())
    assert res.N["A"] == 1 < res.n_episodes


def test_russell_norvig_trials_value_of_3_2():
    """Deck 000 slide 18 (notes): (3, 2) is not visited in trial 1, returns
    -0.04 - 0.04 + 1 = 0.92 in trial 2 and -0.04 - 1 = -1.04 in trial 3:
    v(3, 2) = (0.92 - 1.04) / 2 = -0.06."""
    res = mc_evaluate(parse_episodes(RN_TRIALS), gamma=1.0)
    assert res.returns[(3, 2)] == pytest.approx([0.92, -1.04])
    assert res.V[(3, 2)] == pytest.approx(-0.06)
    assert res.N[(3, 2)] == 2


def test_russell_norvig_first_vs_every_visit():
    """Deck 000 slide 21 (first- vs every-visit algorithm), gamma = 1, by hand.

    Trials 1 and 2 have 7 moves then the exit, so G_t = 1 - 0.04 (7 - t):
    trial 1: (1,1) .72, (1,2) .76, (1,3) .80, (1,2) .84, (1,3) .88, (2,3) .92, (3,3) .96;
    trial 2: (1,1) .72, (1,2) .76, (1,3) .80, (2,3) .84, (3,3) .88, (3,2) .92, (3,3) .96;
    trial 3: (1,1) -1.16, (2,1) -1.12, (3,1) -1.08, (3,2) -1.04, (4,2) -1.

    First visit:  v(1,2) = (.76 + .76) / 2 = .76,  v(1,3) = (.80 + .80) / 2 = .80,
                  v(3,3) = (.96 + .88) / 2 = .92;   N(1,2) = N(1,3) = N(3,3) = 2 <= M = 3.
    Every visit:  v(1,2) = (.76 + .84 + .76) / 3 = 2.36 / 3 = .78667,
                  v(1,3) = (.80 + .88 + .80) / 3 = 2.48 / 3 = .82667,
                  v(3,3) = (.96 + .88 + .96) / 3 = 2.80 / 3 = .93333;  N = 3 each.
    Both: v(1,1) = (.72 + .72 - 1.16) / 3 = .28 / 3 = .09333.
    """
    eps = parse_episodes(RN_TRIALS)
    fv = mc_evaluate(eps, gamma=1.0, first_visit=True)
    ev = mc_evaluate(eps, gamma=1.0, first_visit=False)
    assert fv.V[(1, 2)] == pytest.approx(0.76)
    assert fv.V[(1, 3)] == pytest.approx(0.80)
    assert fv.V[(3, 3)] == pytest.approx(0.92)
    assert ev.V[(1, 2)] == pytest.approx(2.36 / 3)
    assert ev.V[(1, 3)] == pytest.approx(2.48 / 3)
    assert ev.V[(3, 3)] == pytest.approx(2.80 / 3)
    assert fv.V[(1, 1)] == ev.V[(1, 1)] == pytest.approx(0.28 / 3)
    assert fv.V[(3, 2)] == ev.V[(3, 2)] == pytest.approx(-0.06)
    assert fv.N[(1, 2)] == fv.N[(1, 3)] == fv.N[(3, 3)] == 2
    assert ev.N[(1, 2)] == ev.N[(1, 3)] == ev.N[(3, 3)] == 3
    # returns are appended while looping backwards: trial 1's later visit comes first
    assert ev.returns[(1, 2)] == pytest.approx([0.84, 0.76, 0.76])


def test_every_visit_n_has_no_relation_to_m():
    """Deck 000 slide 20 (notes): "For every-visit variant, N can be higher than M".
    Trial 1 alone (M = 1) visits (1, 2) twice: every-visit N = 2 > M, first-visit N = 1."""
    trial1 = parse_episodes(RN_TRIALS)[:1]
    assert mc_evaluate(trial1, 1.0, first_visit=False).N[(1, 2)] == 2
    assert mc_evaluate(trial1, 1.0, first_visit=True).N[(1, 2)] == 1
    assert (3, 2) not in mc_evaluate(trial1, 1.0).N  # and N = 0 < M for unvisited states


def test_episode_returns_backward_loop():
    """G <- R + gamma G (deck 000 slide 21) on trial 1: .72, .76, ..., .96, then 1 at (4, 3)."""
    G = episode_returns(parse_episodes(RN_TRIALS)[0], gamma=1.0)
    assert G == pytest.approx([0.72, 0.76, 0.80, 0.84, 0.88, 0.92, 0.96, 1.0])
    # gamma = 0.5 on episode 1 of the A-E example: D 10, C -1 + 5 = 4, B -1 + 2 = 1
    assert episode_returns(parse_episodes(DECK_AE)[0], 0.5) == [1.0, 4.0, 10.0]


def test_constant_alpha_first_visit_mc_deck_001():
    """Deck 001 "First Visit Monte Carlo": V(s) <- V(s) + alpha (G_t - V(s)); alpha = 1/2,
    V0 = 0, gamma = 1, the A-E episodes backwards within each episode:
    ep 1: D 5, C 4.5, B 4;  ep 2: D 7.5, C 6.75, B 6;  ep 3: D 8.75, C 7.875, E 4;
    ep 4: A -5, C 7.875 + (-11 - 7.875) / 2 = -1.5625, E 4 + (-12 - 4) / 2 = -4."""
    res = mc_evaluate(parse_episodes(DECK_AE), gamma=1.0, alpha=0.5)
    assert res.V == {"D": 8.75, "C": -1.5625, "B": 6.0, "E": -4.0, "A": -5.0}
    assert res.history[1] == {"D": 7.5, "C": 6.75, "B": 6.0}
    assert res.alpha == 0.5 and res.N["C"] == 4
    # alpha = 1 keeps only the last return; V0 is where the constant-alpha estimate starts
    assert mc_evaluate(DECK_AE, 1.0, alpha=1.0).V["C"] == -11.0
    assert mc_evaluate(DECK_AE, 1.0, alpha=0.5, V0={"A": 10.0}).V["A"] == 0.0
    assert mc_evaluate(DECK_AE, 1.0, alpha=0.5, V0=2.0).V["A"] == -4.0


def test_sample_average_ignores_v0_for_visited_states():
    res = mc_evaluate(DECK_AE, 1.0, V0={"C": 100.0, "Z": 7.0})
    assert res.V["C"] == 4.0 and res.V["Z"] == 7.0 and "Z" not in res.N


def test_q_variant_counts_state_action_pairs():
    """Deck 000 slide 21 (notes): "expanded to Q(S_t, A_t)": here one action per state, so
    Q(s, pi(s)) = v(s): Q(C, east) = 4 from 4 returns."""
    res = mc_evaluate_q(DECK_AE, gamma=1.0)
    assert res.Q[("C", "east")] == 4.0 and res.N[("C", "east")] == 4
    assert res.Q == {
        ("D", "exit"): 10.0,
        ("C", "east"): 4.0,
        ("B", "east"): 8.0,
        ("E", "north"): -2.0,
        ("A", "exit"): -10.0,
    }
    # every-visit over pairs: the policy's (1, 2) north and (1, 3) east, twice each in trial 1
    ev = mc_evaluate_q(RN_TRIALS, 1.0, first_visit=False)
    assert ev.N[((1, 2), "north")] == 3 and ev.N[((1, 3), "east")] == 3
    assert ((1, 3), "south") not in ev.N  # a slip is not an action


def test_truncated_episodes_are_counted():
    eps = [Episode([Transition("C", "walk", "D", 0.0)], truncated=True)]
    res = mc_evaluate(eps, 1.0)
    assert res.n_truncated == 1 and res.V == {"C": 0.0}


def test_validation_names_parameter_value_and_range():
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\], got 1.5"):
        mc_evaluate(DECK_AE, 1.5)
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\], got 0"):
        mc_evaluate(DECK_AE, 1.0, alpha=0)
    with pytest.raises(ValueError, match="at least one transition"):
        mc_evaluate([], 1.0)
    with pytest.raises(TypeError, match="first_visit must be a bool"):
        mc_evaluate(DECK_AE, 1.0, first_visit="yes")
    with pytest.raises(TypeError, match="gamma must be a real number"):
        mc_evaluate(DECK_AE, "1")


state_seqs = st.lists(
    st.lists(st.sampled_from("ABCD"), min_size=1, max_size=8), min_size=1, max_size=6
)


@settings(max_examples=80, deadline=None)
@given(state_seqs, st.sampled_from([0.0, 0.5, 1.0]))
def test_visit_counts_property(seqs, gamma):
    """First-visit N(s) = number of episodes containing s (<= M); every-visit N(s) = number of
    visits (any size); both average the same number of returns in total as their counts."""
    eps = [
        [Transition(s, "go", "x" if i == len(q) - 1 else q[i + 1], 1.0) for i, s in enumerate(q)]
        for q in seqs
    ]
    fv = mc_evaluate(eps, gamma, first_visit=True)
    ev = mc_evaluate(eps, gamma, first_visit=False)
    for s in set("".join("".join(q) for q in seqs)):
        assert fv.N[s] == sum(s in q for q in seqs) <= len(seqs)
        assert ev.N[s] == sum(q.count(s) for q in seqs)
    assert sum(ev.N.values()) == sum(len(q) for q in seqs)


def test_mc_on_random_walk_approaches_true_values():
    """Sutton & Barto Example 6.2: v = 1/6 .. 5/6. First-visit sample-average MC from 1000
    seeded episodes: measured max error 0.012 (seed 0; 0.011-0.026 over seeds 0-4); bound 0.05."""
    env = random_walk()
    eps = rollouts(env, {s: "walk" for s in "ABCDE"}, 1000, rng=0)
    res = mc_evaluate(eps, gamma=1.0)
    err = max(abs(res.V[s] - v) for s, v in env.true_values.items())
    assert err < 0.05
    assert res.N["C"] == 1000  # every episode starts in C
    assert mc_evaluate(rollouts(env, {s: "walk" for s in "ABCDE"}, 1000, rng=0), 1.0).V == res.V
    np.testing.assert_allclose(list(env.true_values.values()), np.arange(1, 6) / 6)
