"""Transitions, the slides' episode notation, and rollouts of a policy."""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlnotes.envs import aima_4x3, cross_grid, random_walk
from rlnotes.experience import Episode, Transition, as_episodes, format_episodes, parse_episodes
from rlnotes.mdp import value_iteration
from rlnotes.rollouts import rollout, rollouts

# Deck 000, slide 11/39 "Model-based learning: Grid example", "Observed Episodes (Training)",
# copied as extracted from the slide (headers, blank lines).
DECK_AE = """Episode 1

B, east, C, -1
C, east, D, -1
D, exit, x, +10

Episode 2

B, east, C, -1
C, east, D, -1
D, exit, x, +10

Episode 3

E, north, C, -1
C, east, D, -1
D, exit, x, +10

Episode 4

E, north, C, -1
C, east, A, -1
A, exit, x, -10
"""

SLIDE_POLICY = {"B": "east", "C": "east", "D": "exit", "E": "north", "A": "exit"}


def test_parse_deck_000_grid_example():
    """Deck 000 slide 11: four episodes, 3 transitions each; ``x`` is the end state."""
    eps = parse_episodes(DECK_AE)
    assert len(eps) == 4 and [len(e) for e in eps] == [3, 3, 3, 3]
    assert eps[0] == [
        Transition("B", "east", "C", -1.0),
        Transition("C", "east", "D", -1.0),
        Transition("D", "exit", "x", 10.0, done=True),
    ]
    assert eps[3][1] == Transition("C", "east", "A", -1.0)
    assert eps[3][2] == Transition("A", "exit", "x", -10.0, done=True)
    assert all(e.terminated and not e.truncated for e in eps)
    assert eps[2].states == ["E", "C", "D", "x"] and eps[2].rewards == [-1.0, -1.0, 10.0]


def test_transition_unpacks_to_the_slides_four_fields_and_prints_like_the_slide():
    t = Transition("D", "exit", "x", 10.0, done=True)
    s, a, s_next, r = t
    assert (s, a, s_next, r) == ("D", "exit", "x", 10.0)
    assert str(t) == "D, exit, x, +10"
    assert str(Transition((3, 2), "north", (3, 3), -0.04)) == "(3, 2), north, (3, 3), -0.04"


def test_transition_reward_must_be_a_number():
    assert Transition("B", "east", "C", -2).r == -2.0
    with pytest.raises(TypeError, match="r must be a real number, got str '-1'"):
        Transition("B", "east", "C", "-1")
    with pytest.raises(ValueError, match="r must be a finite number, got inf"):
        Transition("B", "east", "C", float("inf"))


def test_parse_cells_comments_headers_and_signed_numbers():
    """R&N 4x3 cells ``(x, y)`` become int tuples; ``#`` comments, ``Trial N`` headers,
    several blank lines and a unicode minus (PDF extraction) are tolerated."""
    text = """
    # Russell & Norvig trial 3 (deck 000, direct evaluation)
    Trial 3:
    (1, 1), east, (2, 1), -0.04   # slipped
    (2,1), east, (3,1), \u22120.04


    (4, 2), exit, x, -1
    """
    eps = parse_episodes(text)
    assert eps == [
        [Transition((1, 1), "east", (2, 1), -0.04), Transition((2, 1), "east", (3, 1), -0.04)],
        [Transition((4, 2), "exit", "x", -1.0, True)],
    ]
    assert parse_episodes("") == [] and parse_episodes("# nothing\n\n") == []


def test_integer_states_and_actions_parse_as_ints():
    """Gymnasium observations/actions are ints: ``4, 2, 8, 0`` parses to ints."""
    (ep,) = parse_episodes("4, 2, 8, 0\n8, 1, 9, +1")
    assert ep == [Transition(4, 2, 8, 0.0), Transition(8, 1, 9, 1.0)]


@pytest.mark.parametrize(
    ("text", "lineno", "quoted"),
    [
        ("B, east, C, -1\nC, east, D\n", 2, "'C, east, D'"),
        ("B, east, C, -1\n\nC, east, D, ten\n", 3, "'C, east, D, ten'"),
        ("Episode 1\n(3, a), north, (3, 3), -0.04\n", 2, "'(3, a), north, (3, 3), -0.04'"),
        ("(3, 2, north, (3, 3), -0.04", 1, "'(3, 2, north, (3, 3), -0.04'"),
        ("B, east, C, nan", 1, "'B, east, C, nan'"),
        ("B, go east, C, -1", 1, "'B, go east, C, -1'"),
    ],
)
def test_malformed_line_names_line_number_and_quotes_it(text, lineno, quoted):
    with pytest.raises(ValueError) as err:
        parse_episodes(text)
    msg = str(err.value)
    assert msg.startswith(f"line {lineno}: {quoted}")
    assert "state, action, next_state, reward" in msg


def test_truncation_marker_needs_a_transition_before_it():
    with pytest.raises(ValueError, match=r"^line 2: '\.\.\.': '\.\.\.' must follow a transition"):
        parse_episodes("Episode 1\n...\n")


def test_format_is_the_inverse_of_parse():
    """``format_episodes`` writes the slide's text back, byte for byte (canonical spacing)."""
    eps = parse_episodes(DECK_AE)
    text = format_episodes(eps)
    blocks = DECK_AE.split("\n\nEpisode")
    canonical = "\n\nEpisode".join(b.replace("\n\n", "\n", 1) for b in blocks)
    assert canonical.startswith("Episode 1\nB, east, C, -1\nC, east, D, -1\nD, exit, x, +10\n\n")
    assert text == canonical
    assert parse_episodes(text) == eps
    assert [t.done for e in parse_episodes(text) for t in e] == [t.done for e in eps for t in e]


def test_format_marks_truncation_and_parse_reads_it_back():
    ep = Episode([Transition("C", "walk", "D", 0.0)], truncated=True)
    text = format_episodes([ep], headers=False)
    assert text == "C, walk, D, 0\n...\n"
    (back,) = parse_episodes(text)
    assert back == ep and back.truncated and not back.terminated


def test_format_refuses_what_the_notation_cannot_hold():
    with pytest.raises(ValueError, match="state 'two words' cannot be written"):
        format_episodes([[Transition("two words", "a", "x", 1.0)]])
    with pytest.raises(ValueError, match=r"state \(1.5, 2\) cannot be written"):
        format_episodes([[Transition((1.5, 2), "a", "x", 1.0)]])


NAMES = st.text(alphabet="ABCDEabcxyz_'+-.0123456789", min_size=1, max_size=4)
ALLOWED = st.one_of(
    NAMES.filter(lambda n: not re.fullmatch(r"[+-]?\d+", n)),  # "12" would read back as 12
    st.integers(-(10**6), 10**6),
    st.tuples(st.integers(-9, 9), st.integers(0, 9)),
)
ANY_LABEL = st.one_of(ALLOWED, st.text(max_size=4), st.booleans(), st.floats(-5, 5))
REWARDS = st.one_of(st.integers(-100, 100).map(float), st.floats(-1e6, 1e6, allow_nan=False))


def _episodes(label):
    """Episodes as a student can write them: every step but the last moves to a non-terminal
    state; the last may end in ``x`` (``done=True``) or be cut by a time limit (``...``)."""
    step = st.builds(Transition, label, label, label.filter(lambda s: s != "x"), REWARDS)
    last = st.builds(Transition, label, label, st.just("x"), REWARDS, st.just(True))

    def episode(draw_steps, end, truncated):
        ts = draw_steps + ([end] if end is not None else [])
        return Episode(ts, truncated=truncated and end is None)

    one = st.builds(episode, st.lists(step, max_size=4), st.none() | last, st.booleans()).filter(
        len
    )
    return st.lists(one, min_size=1, max_size=4)


@settings(max_examples=150, deadline=None)
@given(_episodes(ALLOWED))
def test_round_trip_property(eps):
    """parse_episodes(format_episodes(x)) == x for any episodes whose labels are allowed
    (names without spaces, commas, parentheses or '#', ints, cells of ints), done and
    truncated flags included."""
    back = parse_episodes(format_episodes(eps))
    assert back == eps
    assert [t.done for e in back for t in e] == [t.done for e in eps for t in e]
    assert [e.truncated for e in back] == [e.truncated for e in eps]


@settings(max_examples=150, deadline=None)
@given(_episodes(ANY_LABEL))
def test_format_refuses_what_cannot_round_trip(eps):
    """Any label at all: format_episodes writes text that reads back the same, or refuses."""
    try:
        text = format_episodes(eps)
    except ValueError as err:
        assert "cannot be written in the slides' notation" in str(err)
        return
    assert parse_episodes(text) == eps


@pytest.mark.parametrize("label", ["a,b", "#x", "a#b", "(", "two words", "", "−1", "12", True])
def test_format_refuses_labels_that_would_read_back_differently(label):
    with pytest.raises(ValueError, match="cannot be written in the slides' notation"):
        format_episodes([[Transition(label, "east", "x", 1.0)]])


def test_a_transition_after_a_terminal_one_starts_a_new_episode():
    """Deck 000's A-E episodes 2 and 3 without the blank line between them: two episodes, so
    the Monte-Carlo return of D is +10 (as on the slide), not -2 (running into episode 3)."""
    from rlnotes.mc import mc_evaluate

    text = "B, east, C, -1\nC, east, D, -1\nD, exit, x, +10\nE, north, C, -1\nC, east, D, -1\n"
    text += "D, exit, x, +10\n"
    eps = parse_episodes(text)
    assert [len(e) for e in eps] == [3, 3] and all(e.terminated for e in eps)
    assert eps == parse_episodes(text.replace("+10\nE", "+10\n\nE"))
    V = mc_evaluate(text, 1.0).V
    assert V["D"] == 10.0 and V["B"] == 8.0 and V["E"] == 8.0
    flat = [tuple(t) for e in eps for t in e]  # a flat stream is split the same way
    assert as_episodes(flat) == eps


def test_truncation_marker_after_a_terminal_transition_is_refused():
    with pytest.raises(ValueError, match=r"^line 2: '\.\.\.': the episode already ended .* line 1"):
        parse_episodes("D, exit, x, +10\n...")


def test_one_terminal_state_given_as_a_string():
    """terminal="end" is the state end, not the states e, n and d."""
    eps = parse_episodes("A, go, e, -1\ne, go, end, +1\n", terminal="end")
    assert [len(e) for e in eps] == [2] and eps[0].terminated
    assert [t.done for t in eps[0]] == [False, True]
    assert as_episodes([("A", "go", "end", 1)], terminal="end")[0].terminated
    with pytest.raises(TypeError, match="terminal must be a state label given as a string"):
        parse_episodes("A, go, end, 1", terminal=3)


def test_as_episodes_accepts_text_flat_stream_and_plain_tuples():
    flat = [("B", "east", "C", -2), ("C", "east", "D", -2)]
    (ep,) = as_episodes(flat)
    assert ep == [Transition("B", "east", "C", -2), Transition("C", "east", "D", -2)]
    (ep,) = as_episodes([("D", "exit", "x", 10)])
    assert ep[0].done
    assert as_episodes(DECK_AE) == parse_episodes(DECK_AE)
    with pytest.raises(TypeError, match="Transition or a tuple"):
        as_episodes([["B", "east", "C", -1]])


def test_rollout_cross_grid_uses_labels_and_ends_in_x():
    """The slides' policy on the A-E world: every episode starts in B or E and ends with an
    exit into ``x`` (B -> C -> {D, A, E} ...)."""
    env = cross_grid()
    eps = rollouts(env, SLIDE_POLICY, 30, rng=5)
    for ep in eps:
        assert ep[0].s in ("B", "E")
        assert ep.terminated and not ep.truncated
        assert ep[-1].a == "exit" and ep[-1].s_next == "x" and ep[-1].r in (10.0, -10.0)
        assert all(t.r == -1.0 for t in ep[:-1]) and not any(t.done for t in ep[:-1])
        assert all(t.a == SLIDE_POLICY[t.s] for t in ep)
    assert rollouts(env, SLIDE_POLICY, 30, rng=5) == eps
    assert rollouts(env, SLIDE_POLICY, 30, rng=6) != eps


def test_rollout_policy_kinds_agree_on_a_deterministic_world():
    """noise = 0: the dict, the callable and the one-hot array policy give the same path
    B -> C -> D -> x (returns -1, -1, +10)."""
    env = cross_grid(noise=0.0, start=["B"])
    mdp = env.mdp
    pi = np.zeros((mdp.n_states, mdp.n_actions))
    for s, a in SLIDE_POLICY.items():
        pi[mdp.index(s), mdp.action_index(a)] = 1.0
    expected = parse_episodes(DECK_AE)[0]
    for policy in (SLIDE_POLICY, SLIDE_POLICY.get, pi):
        assert rollout(env, policy, rng=0) == expected
        assert rollout(mdp, policy, rng=0) == expected  # sampling the TabularMDP directly


def test_rollout_with_tied_planner_policy_and_probability_array():
    """``value_iteration(...).policy`` holds tuples of tied actions: they are sampled."""
    env = aima_4x3()
    plan = value_iteration(env.mdp, 1.0)
    ep = rollout(env, plan.policy, rng=3)
    assert ep.terminated and ep[0].s == (1, 1) and ep[-1].s in ((4, 3), (4, 2))
    uniform = env.mdp.available / env.mdp.available.sum(axis=1, keepdims=True).clip(1)
    eps = rollouts(env.mdp, uniform, 20, rng=2, max_steps=500)
    moves = [t for e in eps for t in e if t.a != "exit"]
    assert moves and all(t.r == pytest.approx(-0.04) for t in moves)
    assert rollouts(env.mdp, uniform, 20, rng=2, max_steps=500) == eps


def test_truncation_by_max_steps_and_by_the_env_time_limit():
    """From C the random walk needs >= 3 steps to end: 2 steps always truncate, and the
    truncated last transition is not ``done`` (TD bootstraps through it)."""
    walk = {s: "walk" for s in "ABCDE"}
    ep = rollout(random_walk(), walk, rng=0, max_steps=2)
    assert len(ep) == 2 and ep.truncated and not ep.terminated and not ep[-1].done
    ep = rollout(random_walk(max_steps=2), walk, rng=0)
    assert len(ep) == 2 and ep.truncated
    ep = rollout(random_walk(), walk, rng=0)
    assert ep.terminated and not ep.truncated and ep[-1].s_next == "x"


def test_rollout_plain_gymnasium_env_uses_raw_obs_and_int_actions():
    """FrozenLake-v1 (4x4, slippery, TimeLimit 100): observations 0..15, actions 0..3."""
    env = gym.make("FrozenLake-v1", is_slippery=True)
    uniform = np.full((16, 4), 0.25)
    eps = rollouts(env, uniform, 10, rng=1)
    assert all(isinstance(t.s, int) and 0 <= t.s < 16 and t.a in range(4) for e in eps for t in e)
    assert all(e.terminated != e.truncated for e in eps)
    assert rollouts(env, uniform, 10, rng=1) == eps
    ep = rollout(env, lambda s: 1, rng=0, max_steps=3)  # always "down"
    assert len(ep) <= 3 and all(t.a == 1 for t in ep)


def test_rollout_errors():
    env = cross_grid()
    with pytest.raises(ValueError, match="max_steps must be an int in \\[1, inf\\), got 0"):
        rollout(env, SLIDE_POLICY, max_steps=0)
    with pytest.raises(ValueError, match="policy has no action for state"):
        rollout(env, {"B": "east"}, rng=0)
    with pytest.raises(ValueError, match="unknown action 'up'"):
        rollout(env, lambda s: "up", rng=0)
    with pytest.raises(TypeError, match="policy must be"):
        rollout(env, 3, rng=0)
    from_b = cross_grid(start=["B"])
    with pytest.raises(ValueError, match="policy action 'exit' is not available in state 'B'"):
        rollout(from_b, dict(SLIDE_POLICY, B="exit"), rng=0)
    with pytest.raises(ValueError, match="policy action 'exit' is not available in state 'B'"):
        rollout(from_b.mdp, dict(SLIDE_POLICY, B="exit"), rng=0)
    with pytest.raises(ValueError, match="n must be an int"):
        rollouts(env, SLIDE_POLICY, 0)
