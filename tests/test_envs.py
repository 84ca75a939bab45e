"""The named worlds: each model matches its docstring, and each passes Gymnasium's checker."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rlnotes
from rlnotes.envs import (
    GridWorld,
    aima_4x3,
    book_grid,
    cliff_walking,
    cross_grid,
    random_walk,
    sample_step,
    swamp,
)

WORLDS = [aima_4x3, book_grid, cross_grid, cliff_walking, swamp, random_walk]


def p(env, s, a, s2):
    m = env.mdp
    return m.P[m.index(s), m.action_index(a), m.index(s2)]


def r(env, s, a, s2):
    m = env.mdp
    return m.R[m.index(s), m.action_index(a), m.index(s2)]


@pytest.mark.parametrize("make", WORLDS, ids=lambda f: f.__name__)
def test_gymnasium_check_env(make):
    env = make()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # checker's advice on Box spaces etc.
        check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)


def test_aima_noise_walls_and_exits():
    """Deck 000 / AIMA 4x3: north from (1,1) -> (1,2) 0.8, east (2,1) 0.1, west is the edge so
    it stays in (1,1) with 0.1. East from (1,2) hits the wall (2,2): stays with 0.8."""
    env = aima_4x3()
    assert p(env, (1, 1), "north", (1, 2)) == pytest.approx(0.8)
    assert p(env, (1, 1), "north", (2, 1)) == pytest.approx(0.1)
    assert p(env, (1, 1), "north", (1, 1)) == pytest.approx(0.1)
    assert p(env, (1, 2), "east", (1, 2)) == pytest.approx(0.8)
    assert r(env, (1, 1), "north", (1, 2)) == -0.04
    assert env.mdp.actions_in((4, 3)) == ["exit"]
    assert p(env, (4, 3), "exit", "x") == 1.0 and r(env, (4, 3), "exit", "x") == 1.0
    assert r(env, (4, 2), "exit", "x") == -1.0
    assert (2, 2) not in env.mdp.states and env.walls == [(2, 2)]
    assert env.mdp.terminal[env.mdp.index("x")]
    assert env.mdp.start[env.mdp.index((1, 1))] == 1.0


def test_book_grid_living_reward_zero():
    assert r(book_grid(), (1, 1), "north", (1, 2)) == 0.0


def test_cross_grid_allows_the_slides_episodes():
    """Deck 000 episodes: B east C, C east D (0.8) or A (0.1), E north C, exits +-10, moves -1."""
    env = cross_grid()
    assert set(env.mdp.states) == {"A", "B", "C", "D", "E", "x"}
    assert p(env, "B", "east", "C") == pytest.approx(0.8)
    assert p(env, "C", "east", "D") == pytest.approx(0.8)
    assert p(env, "C", "east", "A") == pytest.approx(0.1)
    assert p(env, "E", "north", "C") == pytest.approx(0.8)
    assert r(env, "C", "east", "A") == -1.0
    assert r(env, "D", "exit", "x") == 10.0 and r(env, "A", "exit", "x") == -10.0
    assert env.cell_of("C") == (2, 2) and env.cell_of("A") == (2, 3)
    assert env.mdp.start[env.mdp.index("B")] == 0.5 == env.mdp.start[env.mdp.index("E")]


def test_cliff_returns_to_start():
    """S&B Example 6.6: -1 per step, -100 and back to the start from the cliff."""
    env = cliff_walking()
    assert env.mdp.n_states == 4 * 12 - 10
    assert p(env, (1, 1), "east", (1, 1)) == 1.0
    assert r(env, (1, 1), "east", (1, 1)) == -100.0
    assert r(env, (1, 1), "north", (1, 2)) == -1.0
    assert p(env, (12, 2), "south", (12, 1)) == 1.0
    assert env.mdp.terminal[env.mdp.index((12, 1))]


def test_swamp_is_absorbing_and_costs():
    env = swamp()
    m = env.mdp
    assert m.convention == "cost" and m.value_word == "cost (min)"
    assert p(env, (2, 2), "east", (2, 1)) == pytest.approx(0.1)  # a slip into the swamp
    for a in ["north", "south", "east", "west"]:
        assert p(env, (3, 1), a, (3, 1)) == 1.0 and r(env, (3, 1), a, (3, 1)) == -1.0
    assert m.terminal[m.index((5, 2))] and not m.terminal[m.index((3, 1))]
    assert env.max_steps == 30


def test_random_walk_true_values():
    """S&B Example 6.2: v = 1/6 .. 5/6 (checked with the exact solve of its model)."""
    from rlnotes.mdp import policy_evaluation

    env = random_walk()
    v = policy_evaluation(env.mdp, {s: "walk" for s in "ABCDE"}, 1.0, method="exact").table()
    for k, s in enumerate("ABCDE", start=1):
        assert v[s] == pytest.approx(k / 6) == env.true_values[s]


def test_episode_ends_and_truncates():
    env = aima_4x3(max_steps=3)
    obs, _ = env.reset(seed=0)
    exit_a = env.mdp.action_index("exit")
    env.s = env.mdp.index((4, 3))
    obs, rew, term, trunc, _ = env.step(exit_a)
    assert (env.mdp.states[obs], rew, term, trunc) == ("x", 1.0, True, False)
    env.reset(seed=0)
    north = env.mdp.action_index("west")
    outs = [env.step(north) for _ in range(3)]
    assert [o[3] for o in outs] == [False, False, True]


def test_sampling_is_seeded_and_matches_model():
    env = aima_4x3()
    m = env.mdp
    s, a = m.index((1, 1)), m.action_index("north")
    rng = np.random.default_rng(0)
    draws = [sample_step(m, s, a, rng)[0] for _ in range(20_000)]
    freq = np.bincount(draws, minlength=m.n_states) / len(draws)
    # 4 sigma of a binomial with p = 0.8, n = 20000 is 0.011
    assert abs(freq[m.index((1, 2))] - 0.8) < 0.011
    assert [sample_step(m, s, a, 5) for _ in range(3)] == [sample_step(m, s, a, 5)] * 3


@pytest.mark.parametrize(
    "layout, match",
    [
        ("", "at least one non-empty row"),
        ("..\n...", "equal length"),
        ("..?", r"row 1, column 3: unknown cell '\?'"),
        ("##", "at least one cell that is not a wall"),
        ("S.S", "at most one start"),
        ("C.1", "must have a start cell"),
    ],
)
def test_malformed_layouts(layout, match):
    with pytest.raises(ValueError, match=match):
        GridWorld(layout)


@pytest.mark.parametrize("noise", [-0.1, 1.5, float("nan")])
def test_bad_noise(noise):
    with pytest.raises(ValueError, match="noise must be in"):
        aima_4x3(noise=noise)


def test_step_takes_an_index_or_a_label_and_nothing_else():
    """Issue #12/#14: ``step("north")`` is ``step(0)``; numpy ints are indices; ``1.9`` and
    ``True`` are refused (they used to run action 1)."""
    a, b = aima_4x3(), aima_4x3()
    a.reset(seed=3)
    b.reset(seed=3)
    assert a.step("north") == b.step(0)
    assert a.step(np.int64(2)) == b.step("east")
    for bad in (1.9, True, np.float64(1.0)):
        with pytest.raises(TypeError, match=r"action must be an int in \[0, 4\]"):
            a.step(bad)
    assert "terminated" in type(a).step.__doc__ and "info" in type(a).reset.__doc__


def test_gridworld_start_takes_one_state_or_a_list():
    """``start=(1, 1)`` is one state (not the states 1 and 1); a list is uniform over it."""
    env = GridWorld("S..\n..1", start=(1, 1))
    assert env.mdp.start[env.mdp.index((1, 1))] == 1.0
    env = GridWorld("S..\n..1", start=[(1, 1), (2, 1)])
    assert env.mdp.start[env.mdp.index((2, 1))] == 0.5


def test_ascii_policy_takes_labels_or_indices():
    env = aima_4x3()
    assert env.ascii({(2, 1): "west"}) == env.ascii({(2, 1): 3})


def test_envs_do_not_import_gymnasium_until_used():
    """Planning and learning on our worlds never loads Gymnasium; an env made after
    ``import gymnasium`` is a ``gymnasium.Env`` and its spaces are Gymnasium's."""
    code = (
        "import sys, rlnotes, rlnotes.envs, rlnotes.mdp, rlnotes.td\n"
        "env = rlnotes.envs.aima_4x3(); env.reset(seed=1); env.step('north')\n"
        "rlnotes.mdp.value_iteration(env, 0.9)\n"
        "assert 'gymnasium' not in sys.modules\n"
        "import gymnasium\n"
        "assert isinstance(rlnotes.envs.aima_4x3(), gymnasium.Env)\n"
        "assert isinstance(env.action_space, gymnasium.spaces.Discrete)\n"
        "import pickle\n"
        "again = pickle.loads(pickle.dumps(rlnotes.envs.aima_4x3()))\n"
        "assert isinstance(again, gymnasium.Env) and again.mdp.states == env.mdp.states\n"
    )
    src = str(pathlib.Path(rlnotes.__file__).parents[1])  # the rlnotes this session tests
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
