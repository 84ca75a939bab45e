"""Bad input, table-driven: every public function that takes alpha, gamma, epsilon, noise, a
count, a probability, a layout, an episode text or a seed rejects each bad value with a
``ValueError`` or ``TypeError`` whose message names the parameter, the value and the allowed
range (or the allowed types / the offending line).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial

import numpy as np
import pytest

from rlnotes import (
    approx,
    baird,
    bandits,
    control,
    control_batch,
    doors,
    experience,
    exploration,
    mc,
    mdp,
    model_based,
    plots,
    rollouts,
    td,
    widgets,
)
from rlnotes._validate import as_streams
from rlnotes.envs import GridWorld, aima_4x3, book_grid, cliff_walking, random_walk, swamp

BOOK = book_grid()
EPISODE = experience.parse_episodes("B, east, C, -1\nC, east, D, -1\nD, exit, x, +10")
ENV = cliff_walking()

#: the kinds of parameter, each with its bad values: (value, exception type)
BAD = {
    "alpha": [(0.0, ValueError), (-0.1, ValueError), (1.5, ValueError), (math.nan, ValueError),
              (math.inf, ValueError), ("0.5", TypeError)],
    "gamma": [(-0.1, ValueError), (1.01, ValueError), (math.nan, ValueError), ("0.9", TypeError)],
    "prob": [(-0.01, ValueError), (1.5, ValueError), (math.nan, ValueError), ("0.1", TypeError)],
    "count": [(0, ValueError), (-3, ValueError), (2.5, TypeError), (True, TypeError),
              ("10", TypeError)],
    "required": [(None, TypeError)],
    "count0": [(-1, ValueError), (2.5, TypeError), (True, TypeError), ("10", TypeError)],
    "seed": [(-1, ValueError), ("seed", TypeError), (1.5, TypeError)],
}  # fmt: skip

#: (label, function of the bad value, parameter name as the message must say it, kind)
CASES: list[tuple[str, Callable, str, str]] = [
    # mdp
    ("value_iteration", lambda v: mdp.value_iteration(BOOK.mdp, v), "gamma", "gamma"),
    ("value_iteration", lambda v: mdp.value_iteration(BOOK.mdp, 0.9, max_iterations=v),
     "max_iterations", "count"),
    ("q_value_iteration", lambda v: mdp.q_value_iteration(BOOK.mdp, v), "gamma", "gamma"),
    ("policy_evaluation", lambda v: mdp.policy_evaluation(
        BOOK.mdp, {s: a for s, a in mdp.value_iteration(BOOK.mdp, 0.9).policy.items() if a},
        v), "gamma", "gamma"),
    ("policy_iteration", lambda v: mdp.policy_iteration(BOOK.mdp, v), "gamma", "gamma"),
    ("finite_horizon", lambda v: mdp.finite_horizon_value_iteration(BOOK.mdp, v), "horizon",
     "count"),
    ("finite_horizon", lambda v: mdp.finite_horizon_value_iteration(BOOK.mdp, 5, v), "gamma",
     "gamma"),
    # envs
    ("GridWorld", lambda v: GridWorld("S.1", noise=v), "noise", "prob"),
    ("aima_4x3", lambda v: aima_4x3(noise=v), "noise", "prob"),
    ("swamp", lambda v: swamp(noise=v), "noise", "prob"),
    ("swamp", lambda v: swamp(max_steps=v), "max_steps", "count"),
    ("random_walk", lambda v: random_walk(n=v), "n", "count"),
    # experience
    ("rollout", lambda v: rollouts.rollout(BOOK, {s: "north" for s in BOOK.mdp.states}, v),
     "rng", "seed"),
    ("rollout", lambda v: rollouts.rollout(BOOK, {s: "north" for s in BOOK.mdp.states}, 0,
                                             max_steps=v), "max_steps", "count"),
    ("rollouts", lambda v: rollouts.rollouts(BOOK, {s: "north" for s in BOOK.mdp.states}, v,
                                               0), "n", "count"),
    # learners
    ("mc_evaluate", lambda v: mc.mc_evaluate(EPISODE, v), "gamma", "gamma"),
    ("mc_evaluate", lambda v: mc.mc_evaluate(EPISODE, 1.0, alpha=v), "alpha", "alpha"),
    ("td0_evaluate", lambda v: td.td0_evaluate(EPISODE, v, 1.0), "alpha", "alpha"),
    ("td0_evaluate", lambda v: td.td0_evaluate(EPISODE, v, 1.0), "alpha", "required"),
    ("td0_evaluate", lambda v: td.td0_evaluate(EPISODE, 0.5, v), "gamma", "gamma"),
    ("ema", lambda v: td.ema([1.0, 2.0], v), "alpha", "alpha"),
    ("ema_weights", lambda v: td.ema_weights(v, 3), "alpha", "alpha"),
    ("ema_weights", lambda v: td.ema_weights(0.5, v), "n", "count0"),
    ("mc_vs_td_random_walk", lambda v: td.mc_vs_td_random_walk(runs=v), "runs", "count"),
    ("mc_vs_td_random_walk", lambda v: td.mc_vs_td_random_walk(episodes=v), "episodes", "count"),
    ("mc_vs_td_random_walk", lambda v: td.mc_vs_td_random_walk(rng=v, runs=2, episodes=2),
     "rng", "seed"),
    ("sample_ages", lambda v: model_based.sample_ages(v), "n", "count"),
    ("q_learning", lambda v: control.q_learning(ENV, 5, v, 1.0, 0.1), "alpha", "alpha"),
    ("q_learning", lambda v: control.q_learning(ENV, 5, 0.5, v, 0.1), "gamma", "gamma"),
    ("q_learning", lambda v: control.q_learning(ENV, 5, 0.5, 1.0, v), "epsilon", "prob"),
    ("q_learning", lambda v: control.q_learning(ENV, v, 0.5, 1.0, 0.1), "episodes", "count"),
    ("q_learning", lambda v: control.q_learning(ENV, 5, 0.5, 1.0, 0.1, runs=v), "runs", "count"),
    ("q_learning", lambda v: control.q_learning(ENV, 5, 0.5, 1.0, 0.1, rng=v), "rng", "seed"),
    ("sarsa", lambda v: control.sarsa(ENV, 5, v, 1.0, 0.1), "alpha", "alpha"),
    ("sarsa", lambda v: control.sarsa(ENV, 5, 0.5, 1.0, v), "epsilon", "prob"),
    ("sarsa", lambda v: control.sarsa(ENV, 5, 0.5, 1.0, 0.1, max_steps=v), "max_steps",
     "count"),
    ("epsilon_greedy", lambda v: exploration.epsilon_greedy([1.0, 2.0], v, 0), "epsilon", "prob"),
    ("epsilon_greedy", lambda v: exploration.epsilon_greedy([1.0, 2.0], 0.1, v), "rng", "seed"),
    ("q_learning_from_batch", lambda v: control_batch.q_learning_from_batch(EPISODE, v, 1.0),
     "alpha", "alpha"),
    ("q_learning_from_batch", lambda v: control_batch.q_learning_from_batch(EPISODE, 0.5, v),
     "gamma", "gamma"),
    ("q_learning_from_batch", lambda v: control_batch.q_learning_from_batch(EPISODE, 0.5, 1.0, v),
     "sweeps", "count"),
    ("EpsilonGreedy", lambda v: bandits.EpsilonGreedy(v), "epsilon", "prob"),
    ("EpsilonGreedy", lambda v: bandits.EpsilonGreedy(0.1, alpha=v), "alpha", "alpha"),
    ("run_testbed", lambda v: bandits.run_testbed(bandits.EpsilonGreedy(0.1), runs=v, steps=2),
     "runs", "count"),
    ("run_testbed", lambda v: bandits.run_testbed(bandits.EpsilonGreedy(0.1), runs=2, steps=v),
     "steps", "count"),
    ("run_testbed", lambda v: bandits.run_testbed(bandits.EpsilonGreedy(0.1), 2, 2, rng=v),
     "rng", "seed"),
    ("play_epsilon_greedy", lambda v: doors.play_epsilon_greedy(doors.Doors(rng=0), 5, v),
     "epsilon", "prob"),
    ("play_epsilon_greedy", lambda v: doors.play_epsilon_greedy(doors.Doors(rng=0), v, 0.1),
     "steps", "count"),
    ("greedy_probability", lambda v: bandits.greedy_probability(v, 10), "epsilon", "prob"),
    ("tsitsiklis_van_roy", lambda v: approx.tsitsiklis_van_roy(v, 5), "gamma", "gamma"),
    ("tsitsiklis_van_roy", lambda v: approx.tsitsiklis_van_roy(0.9, v), "iterations", "count"),
    ("tsitsiklis_van_roy", lambda v: approx.tsitsiklis_van_roy(0.9, 5, epsilon=v), "epsilon",
     "prob"),
    ("baird", lambda v: baird.baird("td", 5, alpha=v), "alpha", "alpha"),
    ("baird", lambda v: baird.baird("td", 5, gamma=v), "gamma", "gamma"),
    ("baird", lambda v: baird.baird("td", v), "steps", "count"),
    ("baird", lambda v: baird.baird("td", 5, rng=v), "rng", "seed"),
    ("fitted_value_iteration", lambda v: approx.fitted_value_iteration(
        BOOK.mdp, approx.tabular_features(BOOK.mdp), v, 5), "gamma", "gamma"),
    ("fitted_value_iteration", lambda v: approx.fitted_value_iteration(
        BOOK.mdp, approx.tabular_features(BOOK.mdp), 0.9, v), "iterations", "count"),
    ("polynomial_features", lambda v: approx.polynomial_features(BOOK.mdp, v), "degree",
     "count0"),
    ("alpha_slider", lambda v: widgets.alpha_slider(v), "alpha", "alpha"),
    ("gamma_slider", lambda v: widgets.gamma_slider(v), "gamma", "gamma"),
    ("epsilon_slider", lambda v: widgets.epsilon_slider(v), "epsilon", "prob"),
    ("noise_slider", lambda v: widgets.noise_slider(v), "noise", "prob"),
]  # fmt: skip

TABLE = [
    pytest.param(fn, name, value, exc, id=f"{label}-{name}={value!r}")
    for label, fn, name, kind in CASES
    for value, exc in BAD[kind]
]


def _shows(value, msg: str) -> bool:
    if isinstance(value, float) and math.isnan(value):
        return "nan" in msg
    return any(s in msg for s in (repr(value), str(value), f"{value:g}" if
                                  isinstance(value, float) else str(value)))  # fmt: skip


@pytest.mark.parametrize("fn, name, value, exc", TABLE)
def test_bad_value_is_rejected_with_a_clear_message(fn, name, value, exc):
    with pytest.raises(exc) as info:
        fn(value)
    msg = str(info.value)
    assert name in msg, f"message does not name {name!r}: {msg}"
    assert _shows(value, msg), f"message does not show the value {value!r}: {msg}"
    if exc is ValueError:
        assert any(t in msg for t in ("[", "(", "one of", "allowed")), f"no range in: {msg}"


# --------------------------------------------------------------------------------------------
# Issue #14 ("No silent wrong result"): inputs that used to be accepted, or failed deep inside
# numpy, or said something misleading. One row each: (label, call, exception type, the
# parameter the message must name, the allowed values it must state).
# --------------------------------------------------------------------------------------------
AIMA = aima_4x3()
M4 = AIMA.mdp
G3 = GridWorld("S.1")
M3 = G3.mdp
_NAN4 = [math.nan] * M3.n_states
_POLICY = {s: a for s, a in mdp.value_iteration(M4, 0.9).policy.items() if a}


def _mdp3(start):
    return mdp.TabularMDP(M3.states, M3.actions, M3.P, M3.R, M3.terminal, start)


def _step(action):
    env = aima_4x3()
    env.reset(seed=0)
    return env.step(action)


def _curves(smooth):
    return plots.learning_curves(None, {"a": np.zeros((2, 4))}, smooth=smooth)


SPECIFIC: list[tuple[str, Callable, type, str, str]] = [
    # episodes: nothing follows a terminal transition in the same episode
    ("dots after terminal", lambda: experience.parse_episodes("D, exit, x, +10\n..."),
     ValueError, "line 2", "'...' marks an episode cut by a time limit"),
    ("terminal int", lambda: experience.parse_episodes("A, go, end, 1", terminal=3), TypeError,
     "terminal", "a state label given as a string or a list"),
    ("td terminal int", lambda: td.td0_evaluate(EPISODE, 0.5, 1.0, terminal_states=3),
     TypeError, "terminal", "a string or a list"),
    # distributions, checked when the model is built
    ("GridWorld start=[]", lambda: GridWorld("S.1", start=[]), ValueError, "start",
     "non-empty list of the non-terminal states"),
    ("GridWorld start wall", lambda: GridWorld("S#1", start=[(2, 1)]), ValueError, "start",
     "the non-terminal states [(1, 1)"),
    ("GridWorld start end", lambda: GridWorld("S.1", start=["x"]), ValueError, "start",
     "non-terminal states"),
    ("GridWorld start=5", lambda: GridWorld("S.1", start=5), TypeError, "start",
     "a state or a non-empty list"),
    ("GridWorld start='Z'", lambda: GridWorld("S.1", start="Z"), ValueError, "start",
     "a state or a non-empty list"),
    ("TabularMDP start nan", lambda: _mdp3(_NAN4), ValueError, "start", "in [0, 1]"),
    ("TabularMDP start []", lambda: _mdp3([]), ValueError, "start", "4 entries"),
    ("TabularMDP start short", lambda: _mdp3([1.0]), ValueError, "start", "4 entries"),
    ("TabularMDP start <0", lambda: _mdp3([1.5, -0.5, 0, 0]), ValueError, "start", "in [0, 1]"),
    ("TabularMDP start sum", lambda: _mdp3([0.5, 0.6, 0, 0]), ValueError, "start", "sum to 1"),
    ("TabularMDP start inf", lambda: _mdp3([math.inf, 0, 0, 0]), ValueError, "start",
     "in [0, 1]"),
    ("TabularMDP start str", lambda: _mdp3("uniform"), TypeError, "start",
     "probability vector"),
    # actions: an int index in range or a label, nothing else
    ("step(1.9)", lambda: _step(1.9), TypeError, "action", "an int in [0, 4] or one of"),
    ("step(True)", lambda: _step(True), TypeError, "action", "Discrete(5)"),
    ("step(np.bool_)", lambda: _step(np.bool_(True)), TypeError, "action", "[0, 4]"),
    ("step(5)", lambda: _step(5), ValueError, "action", "an int in [0, 4]"),
    ("step(-1)", lambda: _step(-1), ValueError, "action", "an int in [0, 4]"),
    ("step('up')", lambda: _step("up"), ValueError, "action", "'north', 'south'"),
    ("step(None)", lambda: _step(None), TypeError, "action", "'north', 'south'"),
    ("step(array)", lambda: _step(np.array([1, 2])), TypeError, "action", "[0, 4]"),
    ("ascii policy 'up'", lambda: AIMA.ascii({(2, 1): "up"}), ValueError, "policy[(2, 1)]",
     "'north', 'south'"),
    # planners and their helpers: the model, V0, Q, policies, gamma
    ("value_iteration V0 shape", lambda: mdp.value_iteration(M4, 0.9, V0=np.zeros(3)),
     ValueError, "V0", "shape (12,)"),
    ("value_iteration V0 nan", lambda: mdp.value_iteration(M4, 0.9, V0=np.full(12, np.nan)),
     ValueError, "V0", "finite"),
    ("value_iteration V0 inf", lambda: mdp.value_iteration(M4, 0.9, V0=[math.inf] * 12),
     ValueError, "V0", "finite"),
    ("value_iteration V0 str", lambda: mdp.value_iteration(M4, 0.9, V0="zeros"), TypeError,
     "V0", "12 numbers"),
    ("value_iteration mdp", lambda: mdp.value_iteration([M4], 0.9), TypeError, "mdp",
     "TabularMDP or an environment"),
    ("value_iteration None", lambda: mdp.value_iteration(None, 0.9), TypeError, "mdp",
     "TabularMDP or an environment"),
    ("bellman_residual gamma", lambda: mdp.bellman_residual(M4, np.zeros(12), 5), ValueError,
     "gamma", "[0, 1]"),
    ("bellman_residual V shape", lambda: mdp.bellman_residual(M4, np.zeros(3), 0.9),
     ValueError, "V", "shape (12,)"),
    ("bellman_residual V nan", lambda: mdp.bellman_residual(M4, np.full(12, np.nan), 0.9),
     ValueError, "V", "finite"),
    ("q_from_v gamma", lambda: mdp.q_from_v(M4, np.zeros(12), -0.5), ValueError, "gamma",
     "[0, 1]"),
    ("q_from_v V shape", lambda: mdp.q_from_v(M4, np.zeros(4), 0.9), ValueError, "V",
     "shape (12,)"),
    ("greedy_policy Q shape", lambda: mdp.greedy_policy(M4, np.zeros((12, 4))), ValueError,
     "Q", "shape (12, 5)"),
    ("policy_evaluation str", lambda: mdp.policy_evaluation(M4, "north", 0.9), TypeError,
     "policy", "a dict {state: action}"),
    ("policy_evaluation 'up'", lambda: mdp.policy_evaluation(
        M4, {**_POLICY, (1, 1): "up"}, 0.9), ValueError, "policy[(1, 1)]", "'north', 'south'"),
    ("policy_evaluation exit", lambda: mdp.policy_evaluation(
        M4, {**_POLICY, (4, 3): "north"}, 0.9), ValueError, "policy[(4, 3)]", "one of ['exit']"),
    ("policy_evaluation missing", lambda: mdp.policy_evaluation(M4, {(1, 1): "north"}, 0.9),
     ValueError, "(1, 3)", "an action (or a tuple of tied actions) for every non-terminal"),
    ("policy_evaluation strs", lambda: mdp.policy_evaluation(M4, [["north"] * 5] * 12, 0.9),
     TypeError, "policy", "(12, 5) probabilities"),
    ("policy_evaluation shape", lambda: mdp.policy_evaluation(M4, np.ones((12, 4)) / 4, 0.9),
     ValueError, "policy", "shape (12, 5)"),
    ("policy_iteration policy0", lambda: mdp.policy_iteration(M4, 0.9,
                                                              policy0={**_POLICY, (1, 1): 7}),
     ValueError, "policy[(1, 1)]", "'north', 'south'"),
    ("policy_iteration gamma=1", lambda: mdp.policy_iteration(aima_4x3(noise=0.0), 1.0),
     ValueError, "policy0", "gamma < 1"),
    ("finite_horizon mdp", lambda: mdp.finite_horizon_value_iteration("swamp", 5), TypeError,
     "mdp", "TabularMDP or an environment"),
    # the slides' notation: refuse labels that would not read back the same
    ("format 'a,b'", lambda: experience.format_episodes([[experience.Transition(
        "a,b", "n", "x", 1.0)]]), ValueError, "state 'a,b'", "without spaces, commas"),
    ("format '#x'", lambda: experience.format_episodes([[experience.Transition(
        "#x", "n", "x", 1.0)]]), ValueError, "state '#x'", "or '#'"),
    ("format action ' n'", lambda: experience.format_episodes([[experience.Transition(
        "A", " n", "x", 1.0)]]), ValueError, "action ' n'", "without spaces"),
    # flags and counts: numpy bools and ints are accepted (see test_numpy_scalars_...)
    ("mc_evaluate first_visit", lambda: mc.mc_evaluate(EPISODE, 1.0, first_visit="yes"),
     TypeError, "first_visit", "True or False"),
    ("mc_curves first_visit", lambda: mc.mc_curves(EPISODE, 1.0, first_visit=1), TypeError,
     "first_visit", "True or False"),
    ("mc_vs_td first_visit", lambda: td.mc_vs_td_random_walk(runs=1, episodes=1,
                                                             first_visit=None), TypeError,
     "first_visit", "True or False"),
    ("learning_curves smooth=0", lambda: _curves(0), ValueError, "smooth", "[1, inf)"),
    ("learning_curves smooth=2.5", lambda: _curves(2.5), TypeError, "smooth", "an int"),
    ("learning_curves smooth='3'", lambda: _curves("3"), TypeError, "smooth", "an int"),
    # one stream per run
    ("as_streams ints", lambda: as_streams([0, 1], 2), TypeError, "rng",
     "2 numpy.random.Generator objects; item 0 is int 0 (pass rng=0"),
    ("as_streams length", lambda: as_streams([np.random.default_rng(0)], 2), ValueError,
     "rng", "runs = 2 numpy.random.Generator objects, got a list of 1"),
    ("as_streams str", lambda: as_streams("seed", 2), TypeError, "rng",
     "None, an int seed, a numpy.random.Generator or a list of 2 Generators"),
    ("as_streams seed<0", lambda: as_streams(-1, 2), ValueError, "rng", "[0, inf)"),
    ("as_streams runs", lambda: as_streams(0, 0), ValueError, "runs", "[1, inf)"),
    # a view
    ("grid_values array", lambda: plots.grid_values(None, mdp.value_iteration(M4, 0.9).V),
     ValueError, "{(x, y): value}", "res.table()"),
]  # fmt: skip


@pytest.mark.parametrize(
    "call, exc, name, allowed",
    [pytest.param(c, e, n, a, id=label) for label, c, e, n, a in SPECIFIC],
)
def test_issue_14_inputs_are_refused_with_a_clear_message(call, exc, name, allowed):
    with pytest.raises(exc) as info:
        call()
    assert type(info.value) is exc, f"{type(info.value).__name__}: {info.value}"
    msg = str(info.value)
    assert name in msg, f"message does not name {name!r}: {msg}"
    assert allowed in msg, f"message does not state {allowed!r}: {msg}"


def test_the_table_is_large():
    """Counted in the closing note of the hardening issues (#14: 282 rows before, 282 + the
    SPECIFIC rows after)."""
    assert len(TABLE) >= 282 and len(SPECIFIC) >= 55


@pytest.mark.parametrize(
    "call, match",
    [
        (partial(GridWorld, ""), "at least one non-empty row"),
        (partial(GridWorld, "S.\n..."), "equal length"),
        (partial(GridWorld, "S.?"), r"row 1, column 3: unknown cell '\?'"),
        (partial(GridWorld, 42), "layout must be a string"),
        (partial(experience.parse_episodes, "B, east, C"), r"line 1: 'B, east, C'"),
        (
            partial(experience.parse_episodes, "B, east, C, -1\nC, east, D, ten"),
            r"line 2: 'C, east, D, ten'",
        ),  # fmt: skip
        (partial(mc.mc_evaluate, [], 1.0), "episodes"),
        (partial(td.td0_evaluate, [], 0.5, 1.0), "experience"),
        (partial(model_based.expected_age, []), "samples"),
        (partial(baird.baird, "sideways", 5), "method"),
        (partial(bandits.UCB, -1.0), "c"),
    ],
)
def test_bad_layouts_texts_and_empty_inputs(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_rng_accepts_generator_and_seed_alike():
    a = exploration.epsilon_greedy(np.zeros(4), 1.0, np.random.default_rng(3))
    b = exploration.epsilon_greedy(np.zeros(4), 1.0, 3)
    assert a == b


def test_numpy_scalars_are_accepted_where_python_ones_are():
    """Issue #14: ``first_visit=np.bool_(False)`` and ``smooth=np.int64(3)`` used to be refused.
    Every-visit MC on the deck's B-C-D episode (gamma = 1): the returns are B 8, C 9, D 10."""
    a = mc.mc_evaluate(EPISODE, 1.0, first_visit=np.bool_(False))
    assert a.V == mc.mc_evaluate(EPISODE, 1.0, first_visit=False).V == {"B": 8, "C": 9, "D": 10}
    assert td.mc_vs_td_random_walk(runs=1, episodes=1, first_visit=np.bool_(True), rng=0)
    view = plots.learning_curves(None, {"a": np.arange(8.0)[None]}, smooth=np.int64(3))
    np.testing.assert_allclose(view.ax.lines[0].get_ydata(), [1, 2, 3, 4, 5, 6])
    with pytest.warns(UserWarning, match="gamma = 0.9 more sweeps converge: raise max_iter"):
        assert mdp.value_iteration(BOOK, 0.9, max_iterations=np.int64(5)).iterations == 5


def test_streams_from_a_seed_a_generator_or_a_list():
    """``as_streams`` (for the control learners' ``rng``): a seed or a Generator is spawned
    into ``runs`` children (the same seed gives the same streams), a list is used as is."""
    a, b = as_streams(7, 3), as_streams(7, 3)
    assert [g.random() for g in a] == [g.random() for g in b]
    gens = [np.random.default_rng(i) for i in range(2)]
    assert as_streams(gens, 2) == gens
    assert len(as_streams(None, 4)) == 4 and len(as_streams(np.random.default_rng(0), 2)) == 2


@pytest.mark.parametrize("port", ["70000", "-1", "0", "abc", "1e3"])
def test_lab_port_out_of_range_is_one_line_and_exit_status_2(port, capsys):
    from rlnotes.cli.main import main

    with pytest.raises(SystemExit) as info:
        main(["lab", f"--port={port}"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    shown = port if port.lstrip("-").isdigit() else repr(port)
    assert err[-1].endswith(f"argument --port: must be an int in [1, 65535], got {shown}")
    assert "Traceback" not in "\n".join(err)
