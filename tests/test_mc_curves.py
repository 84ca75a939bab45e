"""rlnotes.mc additions for notebook 03: the decks' episodes as text constants, and
``mc_curves`` (the MC estimate after every episode, as arrays) agreeing with ``mc_evaluate``."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlnotes.envs import random_walk
from rlnotes.experience import Episode, Transition, parse_episodes
from rlnotes.mc import (
    DECK_AE,
    RN_TRIALS,
    EpisodeArrays,
    episode_arrays,
    mc_curves,
    mc_evaluate,
)
from rlnotes.rollouts import rollouts


def _test_mc_module():
    path = Path(__file__).with_name("test_mc.py")
    spec = importlib.util.spec_from_file_location("_test_mc_encoding", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_constants_are_the_learner_tests_encoding():
    """The text constants are the encoding of tests/test_mc.py (deck 000 slides 11, 17-21)."""
    ref = _test_mc_module()
    assert parse_episodes(DECK_AE) == parse_episodes(ref.DECK_AE)
    assert parse_episodes(RN_TRIALS) == parse_episodes(ref.RN_TRIALS)
    assert [len(ep) for ep in parse_episodes(DECK_AE)] == [3, 3, 3, 3]
    assert [len(ep) for ep in parse_episodes(RN_TRIALS)] == [8, 8, 5]


def _same_as_history(episodes, gamma, first_visit, alpha):
    curves = mc_curves(episodes, gamma, first_visit=first_visit, alpha=alpha)
    res = mc_evaluate(episodes, gamma, first_visit=first_visit, alpha=alpha)
    assert curves.V.shape == curves.N.shape == (res.n_episodes, len(curves.states))
    for k, hist in enumerate(res.history):
        table = curves.table(k)
        assert set(table) == set(hist)
        for s, v in hist.items():
            assert table[s] == pytest.approx(v, abs=1e-12)
    assert dict(zip(curves.states, curves.N[-1].tolist())) == {
        s: res.N.get(s, 0) for s in curves.states
    }


@pytest.mark.parametrize("text", [DECK_AE, RN_TRIALS])
@pytest.mark.parametrize("gamma", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("first_visit", [True, False])
@pytest.mark.parametrize("alpha", [None, 0.5, 1.0])
def test_mc_curves_equal_mc_evaluate_history(text, gamma, first_visit, alpha):
    _same_as_history(parse_episodes(text), gamma, first_visit, alpha)


def test_mc_curves_deck_numbers():
    """Deck 000 slide 20: v(C) = 4 after the 4 A-E episodes; A has no return before
    episode 4 (NaN), then -10. Slide 18: v(3, 2) = -0.06 after the three trials, none after
    trial 1. Every-visit after trial 1: N(1, 2) = 2 > M = 1 (slide 20 notes)."""
    ae = mc_curves(DECK_AE, 1.0)
    C, A = ae.states.index("C"), ae.states.index("A")
    assert ae.V[:, C].tolist() == [9.0, 9.0, 9.0, 4.0]
    assert np.isnan(ae.V[:3, A]).all() and ae.V[3, A] == -10.0
    assert ae.N[:, C].tolist() == [1, 2, 3, 4]
    rn = mc_curves(RN_TRIALS, 1.0, first_visit=False)
    j = rn.states.index((3, 2))
    assert math.isnan(rn.V[0, j]) and rn.V[2, j] == pytest.approx(-0.06)
    assert rn.N[0, rn.states.index((1, 2))] == 2
    # constant alpha = 1/2 (deck 001): C 4.5, 6.75, 7.875, -1.5625 (tests/test_mc.py)
    assert mc_curves(DECK_AE, 1.0, alpha=0.5).V[:, C].tolist() == [4.5, 6.75, 7.875, -1.5625]
    assert ae.table() == {"B": 8.0, "C": 4.0, "D": 10.0, "E": -2.0, "A": -10.0}


def test_mc_curves_on_rollouts_and_reused_arrays():
    """Sutton & Barto's random walk (one action, "walk"): episodes revisit states often."""
    env = random_walk()
    eps = rollouts(env, lambda s: "walk", 40, rng=1)
    for fv in (True, False):
        for alpha in (None, 0.1):
            _same_as_history(eps, 0.9, fv, alpha)
    arrays = episode_arrays(eps, env.mdp.states)
    assert isinstance(arrays, EpisodeArrays) and arrays.n_episodes == 40
    a = mc_curves(arrays, 0.9)
    b = mc_curves(eps, 0.9, states=env.mdp.states)
    np.testing.assert_array_equal(a.N, b.N)
    np.testing.assert_allclose(a.V, b.V, equal_nan=True)
    assert a.states == list(env.mdp.states)


def test_truncated_and_empty_episodes():
    eps = [
        Episode([Transition("C", "w", "D", 1.0), Transition("D", "w", "E", 2.0)], truncated=True),
        Episode(),
        Episode([Transition("D", "w", "x", 3.0, True)]),
    ]
    c = mc_curves(eps, 1.0)
    assert c.states == ["C", "D"]
    assert c.V[:, 0].tolist() == [3.0, 3.0, 3.0] and c.V[:, 1].tolist() == [2.0, 2.0, 2.5]


def test_validation():
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\], got 2"):
        mc_curves(DECK_AE, 2)
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\], got 0"):
        mc_curves(DECK_AE, 1.0, alpha=0)
    with pytest.raises(TypeError, match="first_visit must be a bool"):
        mc_curves(DECK_AE, 1.0, first_visit=1)
    with pytest.raises(ValueError, match=r"visited states \['E'\] are not in the given"):
        mc_curves(DECK_AE, 1.0, states=["A", "B", "C", "D"])
    with pytest.raises(ValueError, match="at least one transition"):
        mc_curves([], 1.0)
    arrays = episode_arrays(DECK_AE)
    with pytest.raises(ValueError, match="states differ"):
        mc_curves(arrays, 1.0, states=["E", "D", "C", "B", "A"])


state_seqs = st.lists(
    st.lists(st.sampled_from("ABCD"), min_size=1, max_size=8), min_size=1, max_size=6
)


@settings(max_examples=60, deadline=None)
@given(
    state_seqs,
    st.sampled_from([0.0, 0.5, 1.0]),
    st.booleans(),
    st.sampled_from([None, 0.3, 1.0]),
    st.integers(-3, 3),
)
def test_mc_curves_property(seqs, gamma, first_visit, alpha, r0):
    """Random episodes over A-D with rewards r0 + t: mc_curves row k == mc_evaluate history."""
    eps = [
        [
            Transition(s, "a", seq[t + 1] if t + 1 < len(seq) else "x", float(r0 + t))
            for t, s in enumerate(seq)
        ]
        for seq in seqs
    ]
    _same_as_history(eps, gamma, first_visit, alpha)


def test_trials_write_the_policys_action_and_mark_slips():
    """The R&N trials under deck 000's policy (-> -> -> +1 / ^ ^ -1 / ^ <- <- <-): every
    action is the policy's; the moves elsewhere are slips (p = 0.1 each under noise 0.2),
    except trial 3's (2, 1) -> (3, 1): west there reaches (1, 1) with 0.8 and stays put with
    0.2 (wall north, edge south), so p((3, 1) | (2, 1), west) = 0."""
    from rlnotes.envs import AIMA_4X3_POLICY, aima_4x3
    from rlnotes.mc import step_note, trial_text

    mdp = aima_4x3().mdp
    trials = parse_episodes(RN_TRIALS)
    for trial in trials:
        assert all(t.a == AIMA_4X3_POLICY[t.s] for t in trial)
    notes = [[step_note(t, mdp) for t in trial] for trial in trials]
    assert notes[0][2] == "east slipped south" and notes[1][4] == "east slipped south"
    assert notes[2] == [
        "north slipped east",
        "impossible: p((3, 1) | (2, 1), west) = 0",
        "west slipped north",
        "north slipped east",
        "",
    ]
    assert sum(n != "" for trial in notes for n in trial) == 6
    P = {
        (t.s, t.s_next): mdp.P[mdp.index(t.s), mdp.actions.index(t.a), mdp.index(t.s_next)]
        for trial in trials
        for t in trial
    }
    assert P[((1, 3), (1, 2))] == pytest.approx(0.1) and P[((2, 1), (3, 1))] == 0.0
    # the text is the package constant, line for line, and reads back to the same trials
    texts = [trial_text(trial, mdp) for trial in trials]
    body = [ln for ln in RN_TRIALS.strip().splitlines() if ln and not ln.startswith("Trial")]
    assert "\n".join(texts).splitlines() == body
    assert [parse_episodes(t)[0] for t in texts] == trials
    # without a model a slip is still a slip; the impossible step reads as "west slipped east"
    assert step_note(trials[2][1]) == "west slipped east"
    assert step_note(Transition((1, 1), "west", (1, 1), -0.04)) == "west stayed put"
    assert step_note(Transition("B", "east", "C", -1.0)) == ""
