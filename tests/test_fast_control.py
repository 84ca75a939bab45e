"""The fast twin (rlnotes.fast.control) equals the readable loops (rlnotes.control), bit for bit.

Run ``i`` of a call with ``runs=R, rng=seed`` goes to the twin, which steps all runs as arrays;
the readable loop ``q_learning(env, ..., rng=default_rng(seed).spawn(R)[i])`` (one run, plain
``env.reset`` / ``env.step``) must give exactly the same ``Q``, visit counts, returns, lengths
and truncation flags. The streams line up because both draw the env's seed first, two uniforms
per epsilon-greedy choice, and let the env draw one uniform per reset and per step (the twin's
docstring). Covered: every world kind (cliff, noisy 4x3-type grids, two start states, a cost
world with a horizon), epsilon 0 / mixed / 1 and schedules, alpha constant and 1/N, the
exploration function, truncation, snapshots, and parameters given one per run.
"""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.control import q_learning, sarsa
from rlnotes.envs import TabularEnv, book_grid, cliff_walking, cross_grid, swamp
from rlnotes.exploration import decaying, visit_count_alpha
from rlnotes.mdp import TabularMDP
from tests.test_control import _NoModel  # a Gymnasium env without a tabular model

LEARNERS = [q_learning, sarsa]
FIELDS = ("Q", "returns", "lengths", "visits", "truncated")


def _check_runs(learner, env, per_run: dict, fixed: dict, episodes: int = 20, seed: int = 5):
    """The twin with per-run ``per_run`` parameters equals the readable loop, run by run."""
    runs = len(next(iter(per_run.values())))
    res = learner(env, episodes, runs=runs, rng=seed, **per_run, **fixed)
    kids = np.random.default_rng(seed).spawn(runs)
    for i in range(runs):
        one_kw = {name: values[i] for name, values in per_run.items()}
        one = learner(env, episodes, rng=kids[i], **one_kw, **fixed)
        assert one.Q.ndim == 2  # the readable loop ran
        for f in FIELDS:
            assert np.array_equal(getattr(one, f), getattr(res, f)[i]), (per_run, i, f)
        if res.Q_snapshots is not None:
            assert np.array_equal(one.Q_snapshots, res.Q_snapshots[:, i])
    return res


@pytest.mark.parametrize("learner", LEARNERS)
def test_per_run_alpha_is_each_scalar_run(learner):
    """alpha = [0.1, 0.5, 1.0] on the cliff (runs end at different steps, so the per-run alphas
    are sliced when runs drop out) and on BookGrid with truncation (max_steps = 7) and
    snapshots; the runs really differ (alpha changes Q)."""
    fixed = dict(gamma=0.9, epsilon=0.1)
    res = _check_runs(learner, cliff_walking(), {"alpha": [0.1, 0.5, 1.0]}, fixed)
    assert len(set(res.lengths.sum(axis=1).tolist())) == 3
    fixed = dict(gamma=0.9, epsilon=0.2, max_steps=7, record_Q_every=5)
    res = _check_runs(learner, book_grid(), {"alpha": np.array([0.2, 0.8])}, fixed)
    assert res.truncated.any() and not np.array_equal(res.Q[0], res.Q[1])
    np.testing.assert_array_equal(res.params["alpha"], [0.2, 0.8])


@pytest.mark.parametrize("learner", LEARNERS)
def test_per_run_gamma_is_each_scalar_run(learner):
    """gamma = [0, 0.5, 0.9, 1] on the swamp (a cost world, horizon 30) and cross_grid."""
    fixed = dict(alpha=0.5, epsilon=0.2)
    _check_runs(learner, swamp(), {"gamma": [0.0, 0.5, 0.9, 1.0]}, fixed)
    _check_runs(learner, cross_grid(), {"gamma": np.array([0.3, 0.99])}, fixed)


@pytest.mark.parametrize("learner", LEARNERS)
def test_per_run_epsilon_is_each_scalar_run(learner):
    """epsilon = [0, 0.3, 1] (the greedy, mixed and random special cases of the choice),
    per-run schedules mixed with numbers, and all three parameters per run at once."""
    fixed = dict(alpha=0.5, gamma=0.9)
    _check_runs(learner, cliff_walking(), {"epsilon": [0.0, 0.3, 1.0]}, {**fixed, "max_steps": 50})
    eps = [decaying(1.0, 0.0, steps=20, kind="linear"), 0.2, decaying(0.5, 0.1, steps=10)]
    _check_runs(learner, book_grid(), {"epsilon": eps}, {**fixed, "max_steps": 9})
    both = {"alpha": [0.3, 0.9], "gamma": [0.8, 1.0], "epsilon": [0.05, 0.4]}
    _check_runs(learner, cliff_walking(), both, {"max_steps": 60})


@pytest.mark.parametrize("learner", LEARNERS)
def test_per_run_exploration_is_each_scalar_run(learner):
    """exploration k = [0, 2, 10] with epsilon 0 and 0.1, visit-count alpha (N read while
    learning) on cross_grid (two start states)."""
    for epsilon in (None, 0.1):
        fixed = dict(alpha=visit_count_alpha(), gamma=0.9, epsilon=epsilon, max_steps=15)
        _check_runs(learner, cross_grid(), {"exploration": [0.0, 2.0, 10.0]}, fixed)


def test_per_run_parameters_of_a_stepped_env():
    """The env.step fallback takes per-run parameters too (run i alone is the same)."""
    per_run = {"alpha": [0.2, 0.9], "gamma": [0.5, 1.0], "epsilon": [0.1, 0.3]}
    _check_runs(q_learning, _NoModel(), per_run, dict(max_steps=30), episodes=5)
    _check_runs(sarsa, _NoModel(), per_run, dict(max_steps=30), episodes=5)


def test_per_run_validation_messages():
    """Every entry is checked, the message names the entry; the count must be ``runs``."""
    env = cross_grid()
    kw = dict(env=env, episodes=2, alpha=0.5, gamma=0.9, epsilon=0.1, runs=2)
    cases = [
        (dict(alpha=[0.5, 1.5]), ValueError, r"alpha\[1\] must be in \(0, 1\], got 1.5"),
        (dict(alpha=[0.0, 0.5]), ValueError, r"alpha\[0\] must be in \(0, 1\], got 0.0"),
        (dict(gamma=[0.9, 1.1]), ValueError, r"gamma\[1\] must be in \[0, 1\], got 1.1"),
        (dict(epsilon=[-0.1, 0.1]), ValueError, r"epsilon\[0\] must be in \[0, 1\], got -0.1"),
        (dict(epsilon=[0.1, lambda e: 2.0]), ValueError, r"epsilon\[1\]\(0\) must be"),
        (dict(exploration=[1.0, -1.0]), ValueError, r"exploration\[1\] must be >= 0"),
        (
            dict(alpha=[0.5, 0.5, 0.5]),
            ValueError,
            "alpha per run must be 1-d with runs = 2 entries",
        ),
        (dict(gamma=np.full((2, 1), 0.9)), ValueError, r"gamma per run must be 1-d"),
        (dict(alpha=[0.5, "a"]), TypeError, r"alpha\[1\] must be a real number"),
    ]
    for learner in LEARNERS:
        for change, err, msg in cases:
            with pytest.raises(err, match=msg):
                learner(**{**kw, **change})


def _next_to_the_end() -> TabularEnv:
    """Start ``A``: ``stay`` (reward 0) keeps you in ``A``, ``end`` (reward 1, or 0 with
    probability 1/2) ends the episode. A SARSA run restarts in the very state whose ``Q(S, A)``
    its terminal step updates, so its first choice must see that update."""
    P, R = np.zeros((3, 2, 3)), np.zeros((3, 2, 3))
    P[0, 0, 0] = 1.0
    P[0, 1, 1] = P[0, 1, 2] = 0.5
    R[0, 1, 1] = 1.0
    P[1:, :, 0] = 1.0  # never taken: the ends are terminal
    mdp = TabularMDP(["A", "win", "lose"], ["stay", "end"], P, R, [False, True, True], [1, 0, 0])
    return TabularEnv(mdp)


@pytest.mark.parametrize("learner", LEARNERS)
def test_twin_equals_the_readable_loop_on_every_kind_of_world(learner):
    """One parameter for all runs: the cliff (runs end at different steps), the noisy cliff
    (two outcomes of one (s, a) can land in the same state with different rewards), cross_grid with
    1/N alpha and the exploration function (two start states), BookGrid with a decaying
    epsilon and truncation at 7 steps, the swamp (costs, horizon 30) with snapshots; and a
    result does not depend on how many runs there are (runs=3 is a prefix of runs=5), and a
    world whose start state can end the episode in one step, with the exploration function."""
    cases = [
        (_next_to_the_end(), dict(alpha=0.5, epsilon=0.3, exploration=1.0, max_steps=6)),
        (cliff_walking(), dict(alpha=0.5, epsilon=0.1)),
        (cliff_walking(noise=0.2), dict(alpha=0.5, epsilon=0.1, max_steps=40)),
        (cross_grid(), dict(alpha=visit_count_alpha(), epsilon=0.05, exploration=2.0)),
        (cross_grid(), dict(alpha=visit_count_alpha(0.8), epsilon=0.2)),
        (book_grid(), dict(alpha=0.3, epsilon=decaying(1.0, 0.1, steps=20), max_steps=7)),
        (swamp(), dict(alpha=0.5, epsilon=0.2, record_Q_every=10)),
    ]
    for env, kw in cases:
        res = _check_runs(learner, env, {"gamma": [0.9, 0.9, 0.9]}, kw)
    res = learner(cliff_walking(), 20, 0.5, 0.9, 0.1, runs=3, rng=11)
    assert len(set(res.lengths.sum(axis=1).tolist())) == 3  # the runs end at different steps
    five = learner(cliff_walking(), 20, 0.5, 0.9, 0.1, runs=5, rng=11)
    for f in FIELDS:
        assert np.array_equal(getattr(five, f)[:3], getattr(res, f))


def test_same_seed_same_results_other_seed_differs():
    env = cliff_walking()
    for learner in LEARNERS:
        a = learner(env, 30, 0.5, 1.0, 0.1, runs=4, rng=99)
        b = learner(env, 30, 0.5, 1.0, 0.1, runs=4, rng=np.random.default_rng(99))
        c = learner(env, 30, 0.5, 1.0, 0.1, runs=4, rng=100)
        assert np.array_equal(a.Q, b.Q) and np.array_equal(a.returns, b.returns)
        assert not np.array_equal(a.returns, c.returns)


def test_rows_of_epsilon_greedy_are_the_calls_one_row_at_a_time():
    """``epsilon_greedy`` on rows (the vectorised pick of the twin) gives, row by row, the
    choices of one-row calls on the same generator: ties, unavailable actions (-inf), the
    exploration function's +inf for untried actions, epsilon 0, 0.3 and 1."""
    from rlnotes.exploration import epsilon_greedy

    rows = np.array(
        [[1.0, 1.0, 0.0], [-np.inf, 2.0, 2.0], [np.inf, 0.0, np.inf], [0.5, -np.inf, -np.inf]]
    )
    q = np.tile(rows, (50, 1))
    for eps in (0.0, 0.3, 1.0):
        many = epsilon_greedy(q, eps, np.random.default_rng(4))
        gen = np.random.default_rng(4)
        one = [epsilon_greedy(row, eps, gen) for row in q]
        assert many.tolist() == one


def test_rows_without_ties_are_the_calls_one_row_at_a_time():
    """A batch where every row has one best (the argmax, no subset table) chooses as one-row
    calls do: epsilon 0, 0.3 and 1, an unavailable action (-inf) and +inf."""
    from rlnotes.exploration import epsilon_greedy

    rows = np.array([[1.0, 2.0, 0.0], [-np.inf, 2.0, 3.0], [np.inf, 0.0, 1.0], [0.5, -np.inf, 0.4]])
    q = np.tile(rows, (50, 1))
    for eps in (0.0, 0.3, 1.0):
        many = epsilon_greedy(q, eps, np.random.default_rng(6))
        gen = np.random.default_rng(6)
        assert many.tolist() == [epsilon_greedy(row, eps, gen) for row in q]


def test_prepared_coins_choose_as_pick_does():
    """With one epsilon and one set of available actions the twin keeps each coin as the action
    it explores (or -1): the choice from such pairs equals ``pick`` from the raw pairs, with and
    without ties, for epsilon 0, 0.3 and 1 (rows of ties, untried +inf, -inf unavailable)."""
    from functools import partial

    from rlnotes.fast.control import Streams, _explorations, _pick_prepared, _subsets, pick

    rows = np.array(
        [[1.0, 1.0, 0.0, -np.inf], [np.inf, 0.0, np.inf, -np.inf], [0.5, 2.0, 0.1, -np.inf]]
    )
    avail = int((rows[0] > -np.inf) @ _subsets(4)[0])
    for q in (np.tile(rows, (40, 1)), np.tile(rows[2:], (120, 1))):  # ties, and none
        for eps in (0.0, 0.3, 1.0):
            u = np.random.default_rng(8).random((len(q), 2))
            explore = partial(_explorations, eps, avail, 4)
            stream = Streams([np.random.default_rng(8)], size=16, prepare=explore)  # refills too
            prepared = np.stack([stream.all(2)[0].copy() for _ in range(len(q))])
            assert _pick_prepared(q, prepared).tolist() == pick(q, eps, u, avail).tolist()
