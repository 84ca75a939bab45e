"""Bandits: the 10-armed testbed against Sutton & Barto (2nd ed., ch. 2), exact tie-breaking and
epsilon-greedy probabilities, the loop reference, determinism, validation, and the doors game.

Book facts used (S&B = Sutton & Barto, Reinforcement Learning: An Introduction, 2nd ed., 2018):
- section 2.3, Fig. 2.2 (2000 runs x 1000 steps, sample averages): greedy "achieved a
  reward-per-step of only about 1, compared with the best possible of about 1.55", it "found
  the optimal action in only approximately one-third of the tasks"; eps = 0.1 "never selected
  that action more than 91% of the time" (1 - 0.1 + 0.1/10); at 1000 steps eps = 0.1 is ahead
  of eps = 0.01, which is ahead of greedy, on both measures (the figure);
- section 2.6, Fig. 2.3: optimistic greedy (Q1 = 5, eps = 0, alpha = 0.1) ends above realistic
  eps-greedy (Q1 = 0, eps = 0.1, alpha = 0.1) in % optimal action; Exercise 2.6: its early
  spike;
- section 2.7, Fig. 2.4: UCB (c = 2) "generally performs better than eps-greedy action
  selection (eps = 0.1), except in the first k steps, when it selects randomly among the
  as-yet-untried actions"; Exercise 2.8: its spike on the 11th step.

Statistical tolerances are stated at each assertion (sd = standard deviation of the estimate
over the runs); the seeds are fixed, so the tests are deterministic, and the bounds hold for
every seed tried (0-5) with the margins given.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rlnotes import bandits as bd
from rlnotes.bandits import (
    UCB,
    EpsilonGreedy,
    greedy_probability,
    run_testbed,
    sample_q_star,
    sample_reward_distributions,
)
from rlnotes.doors import Doors, play_epsilon_greedy
from tests.bandit_loop import run_testbed_loop

LAST = slice(900, 1000)  # the last 100 of 1000 steps


@pytest.fixture(scope="module")
def fig22():
    """S&B Fig. 2.2 at full size: eps = 0, 0.01, 0.1, sample averages, 2000 x 1000."""
    return run_testbed([EpsilonGreedy(0), EpsilonGreedy(0.01), EpsilonGreedy(0.1)], rng=2018)


# ------------------------------------------------------------------------ S&B Figure 2.2
def expected_max_of_normals(n: int) -> float:
    """E[max of n iid N(0, 1)] = int x n phi(x) Phi(x)^(n-1) dx, by the trapezoidal rule."""
    x = np.linspace(-9.0, 9.0, 36001)
    phi = np.exp(-0.5 * x**2) / math.sqrt(2 * math.pi)
    Phi = 0.5 * (1.0 + np.array([math.erf(v / math.sqrt(2)) for v in x]))
    y = x * n * phi * Phi ** (n - 1)
    return float(np.sum((y[1:] + y[:-1]) * np.diff(x)) / 2)


def test_expected_best_q_star_is_the_normal_order_statistic():
    """1.538753 is E[max of 10 N(0,1)] (Harter 1961, table 1, n = 10); checked by quadrature;
    S&B's "best possible of about 1.55" is this value."""
    assert expected_max_of_normals(10) == pytest.approx(bd.EXPECTED_BEST_Q_STAR_10, abs=1e-6)
    assert expected_max_of_normals(2) == pytest.approx(1 / math.sqrt(math.pi), abs=1e-9)


def test_fig22_best_possible_reward(fig22):
    """Mean over 2000 runs of max q*: 1.5388 +- 4 sd (sd of max of 10 N(0,1) is 0.587, so the
    sd of the mean is 0.587 / sqrt(2000) = 0.013); every curve stays below it in the last 100
    steps (the noise on a 100-step average of 2000 runs is < 0.01)."""
    assert fig22.best_mean == pytest.approx(bd.EXPECTED_BEST_Q_STAR_10, abs=4 * 0.013)
    assert np.all(fig22.mean_reward[:, LAST].mean(axis=1) < fig22.best_mean - 0.1)


def test_fig22_greedy_gets_stuck(fig22):
    """Greedy: reward about 1 and optimal action in about 1/3 of the tasks (S&B p. 29).
    Tolerances: reward 1.0 +- 0.1 (sd of the run average 0.7 / sqrt(2000) = 0.016, plus the
    book's "about"); optimal 1/3 +- 0.07 (sd sqrt(0.35 * 0.65 / 2000) = 0.011)."""
    reward = fig22.mean_reward[0, LAST].mean()
    optimal = fig22.optimal_action[0, LAST].mean()
    assert reward == pytest.approx(1.0, abs=0.1)
    assert optimal == pytest.approx(1 / 3, abs=0.07)


def test_fig22_epsilon_01(fig22):
    """eps = 0.1 at steps 901-1000: reward in 1.3-1.45 and optimal action in 0.75-0.85
    (Fig. 2.2 shows about 1.35 and 80%; sds 0.015 and 0.009), and never above the cap
    1 - eps + eps/k = 0.91 at any step (S&B p. 29; per-step sd 0.0064, the margin is 0.02)."""
    assert 1.3 < fig22.mean_reward[2, LAST].mean() < 1.45
    assert 0.75 < fig22.optimal_action[2, LAST].mean() < 0.85
    assert fig22.optimal_action[2].max() < greedy_probability(0.1, 10) + 0.02
    assert greedy_probability(0.1, 10) == pytest.approx(0.91)


def test_fig22_ordering_at_1000_steps(fig22):
    """At 1000 steps: eps = 0.1 > eps = 0.01 > greedy in reward and in % optimal (Fig. 2.2).
    Gaps over seeds 0-5: reward 0.045-0.065 and 0.27-0.31; optimal 0.19-0.22 and 0.22-0.26;
    the asserted margins are (at most) half the smallest gaps."""
    r = fig22.mean_reward[:, LAST].mean(axis=1)
    p = fig22.optimal_action[:, LAST].mean(axis=1)
    assert r[2] - r[1] > 0.02 and r[1] - r[0] > 0.13
    assert p[2] - p[1] > 0.09 and p[1] - p[0] > 0.11


def test_fig22_regret_identity(fig22):
    """regret[t] = sum of mean(max q* - q*(A_s)), so best_mean - regret[-1] / steps is the mean
    of q*(A); it differs from the mean reward by the mean noise z, which every method shares
    (common random numbers) and which is N(0, 1/(2000 * 1000)): |z| < 5 sd = 0.0035."""
    assert np.all(np.diff(fig22.regret, axis=1) >= 0)
    mean_q = fig22.best_mean - fig22.regret[:, -1] / fig22.steps
    noise = fig22.mean_reward.mean(axis=1) - mean_q
    assert np.allclose(noise, noise[0], atol=1e-12)
    assert abs(noise[0]) < 5 / math.sqrt(2000 * 1000)


def test_counts_add_up(fig22):
    """Each run pulls exactly ``steps`` arms: sum_a N(a) = 1000."""
    assert fig22.counts.shape == (3, 2000, 10)
    assert np.all(fig22.counts.sum(axis=2) == 1000)


# ------------------------------------------------------------------ S&B Figures 2.3 and 2.4
def test_fig23_optimistic_beats_realistic():
    """Fig. 2.3: % optimal over steps 801-1000, optimistic greedy (Q1 = 5, alpha = 0.1) vs
    realistic eps = 0.1 (alpha = 0.1): about 0.85 vs 0.75 over seeds 0-5, asserted gap > 0.05
    (sd of each 0.008). Exercise 2.6 spike: in steps 1-10 every arm is tried once (each
    estimate falls below 5 after one pull), so the optimal arm is taken with probability 1/10
    per step; on step 11 the arm with the best single sample wins: 0.42-0.44 over seeds."""
    res = run_testbed([EpsilonGreedy(0, alpha=0.1, Q0=5), EpsilonGreedy(0.1, alpha=0.1)], rng=2018)
    late = res.optimal_action[:, 800:].mean(axis=1)
    assert late[0] - late[1] > 0.05
    assert res.optimal_action[0, :10].mean() == pytest.approx(0.1, abs=0.005)
    assert 0.35 < res.optimal_action[0, 10] < 0.5
    assert res.optimal_action[0, 10] == res.optimal_action[0, :50].max()


def test_fig24_ucb_beats_epsilon_greedy():
    """Fig. 2.4: UCB c = 2 vs eps = 0.1 (sample averages), mean reward over steps 201-1000:
    1.43-1.49 vs 1.33-1.38 over seeds 0-5, asserted gap > 0.05 (sds 0.01). First k = 10
    steps: each arm exactly once, so exactly one optimal pull per run (mean 1/10 exactly);
    Exercise 2.8: the spike on step 11 (about 1.1, above eps-greedy's 0.8 and UCB's step 12)."""
    res = run_testbed([UCB(2), EpsilonGreedy(0.1)], rng=2018)
    late = res.mean_reward[:, 200:].mean(axis=1)
    assert late[0] - late[1] > 0.05
    first = run_testbed([UCB(2)], runs=2000, steps=10, rng=3)
    assert np.all(first.counts == 1)
    assert first.optimal_action[0].mean() == pytest.approx(0.1, abs=1e-12)
    spike = res.mean_reward[0, 10]
    assert spike > res.mean_reward[1, 10] + 0.1 and spike > res.mean_reward[0, 11]
    assert spike > res.mean_reward[0, :10].max() + 0.5


# --------------------------------------------------------------------- ties and epsilon
def test_ties_uniform_when_all_estimates_equal():
    """q* = 0 for every arm and no noise: sample averages stay exactly 0, so every greedy
    choice is a 10-way tie. Frequencies over 2000 runs x 50 steps = 100 000 choices: 1/10 each,
    sd sqrt(0.1 * 0.9 / 100000) = 0.00095, tolerance 5 sd."""
    res = run_testbed(EpsilonGreedy(0), runs=2000, steps=50, q_star=np.zeros(10), reward_std=0.0)
    freq = res.counts[0].sum(axis=0) / (2000 * 50)
    assert np.allclose(freq, 0.1, atol=5 * 0.00095)


def test_ties_uniform_among_a_subset():
    """q* = 0 on arms 0, 2, 4 and -1 elsewhere, no noise, greedy from Q0 = 0: an arm at -1 is
    left after one pull (exactly at most once per run); the three arms at 0 stay tied forever
    and share the pulls equally: 1/3 each +- 5 sd (sd sqrt(2/9 / 100000) = 0.0015)."""
    q = np.array([0, -1, 0, -1, 0, -1, -1, -1, -1, -1], dtype=float)
    res = run_testbed(EpsilonGreedy(0), runs=2000, steps=50, q_star=q, reward_std=0.0)
    n = res.counts[0]
    assert np.all(n[:, q < 0] <= 1)
    tied = n[:, q == 0].sum(axis=0)
    assert np.allclose(tied / tied.sum(), 1 / 3, atol=5 * 0.0015)


def test_epsilon_greedy_takes_the_greedy_arm_with_1_minus_eps_plus_eps_over_k():
    """q* = (1, 0, 0, 0, 0), no noise, eps = 0.3: once arm 0 is found (Q = 1 > 0 = the others)
    it is greedy for good, and it is taken with probability 1 - 0.3 + 0.3/5 = 0.76.
    Steps 101-400 of 1000 runs: 300 000 choices, sd 0.0008, tolerance 5 sd."""
    assert greedy_probability(0.3, 5) == pytest.approx(0.76)
    res = run_testbed(
        EpsilonGreedy(0.3),
        runs=1000,
        steps=400,
        q_star=[1.0, 0, 0, 0, 0],
        reward_std=0.0,
        rng=5,
    )
    assert res.optimal_action[0, 100:].mean() == pytest.approx(0.76, abs=5 * 0.0008)
    assert greedy_probability(1.0, 4) == 0.25 and greedy_probability(0.0, 4) == 1.0


def test_epsilon_one_is_uniform_and_k1_is_always_optimal():
    """eps = 1: the optimal arm 1/k of the time (0.1 +- 5 sd, sd 0.0013); with k = 1 every pull
    is optimal and the regret is 0."""
    res = run_testbed(EpsilonGreedy(1.0), runs=1000, steps=50, rng=1)
    assert res.optimal_action.mean() == pytest.approx(0.1, abs=5 * 0.0013)
    one = run_testbed([EpsilonGreedy(0.1), UCB(1)], runs=10, steps=20, k=1, rng=1)
    assert np.all(one.optimal_action == 1.0) and np.all(one.regret == 0.0)


# -------------------------------------------------------- loop reference, determinism, CRN
ALL_KINDS = [
    EpsilonGreedy(0),
    EpsilonGreedy(0.1),
    EpsilonGreedy(0.01, alpha=0.1),
    EpsilonGreedy(0, alpha=0.1, Q0=5),
    UCB(2),
    UCB(0),
    UCB(1, alpha=0.2),
]


def assert_same(a, b):
    for name in ("mean_reward", "optimal_action", "regret", "counts", "q_star"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_loop_reference_matches_vectorised_exactly_for_one_run(seed):
    """The loop consumes the same random numbers in the same order when runs = 1, so every
    number agrees bit for bit, for every kind of method (300 steps, 7 methods)."""
    assert_same(
        run_testbed(ALL_KINDS, runs=1, steps=300, rng=seed),
        run_testbed_loop(ALL_KINDS, runs=1, steps=300, rng=seed),
    )


@pytest.mark.parametrize("k", [1, 3, 300])
def test_loop_reference_matches_for_other_k(k):
    """Exact agreement for one run also with k = 1, 3 and 300 (k >= 256 takes the int64 path of
    the tie-breaking counts)."""
    methods = [EpsilonGreedy(0), EpsilonGreedy(0.2, alpha=0.3, Q0=1), UCB(1.5)]
    assert_same(
        run_testbed(methods, runs=1, steps=60, k=k, rng=k),
        run_testbed_loop(methods, runs=1, steps=60, k=k, rng=k),
    )


def test_loop_reference_agrees_in_distribution():
    """With 300 runs the two take different numbers; eps = 0.1 mean reward over steps 101-200
    agrees within 0.15 (sd of the difference about sqrt(2) * 0.75 / sqrt(300) = 0.06). The
    first run of the loop is the one-run result (same q* and streams)."""
    m = [EpsilonGreedy(0.1)]
    vec = run_testbed(m, runs=300, steps=200, rng=11)
    loop = run_testbed_loop(m, runs=300, steps=200, rng=11)
    assert np.array_equal(vec.q_star, loop.q_star)
    diff = vec.mean_reward[0, 100:].mean() - loop.mean_reward[0, 100:].mean()
    assert abs(diff) < 0.15
    one = run_testbed(m, runs=1, steps=200, rng=11)
    assert np.array_equal(loop.counts[0, 0], one.counts[0, 0])


def test_same_seed_same_numbers_different_seed_different():
    a = run_testbed(ALL_KINDS, runs=50, steps=100, rng=7)
    assert_same(a, run_testbed(ALL_KINDS, runs=50, steps=100, rng=7))
    assert_same(a, run_testbed(ALL_KINDS, runs=50, steps=100, rng=np.random.default_rng(7)))
    b = run_testbed(ALL_KINDS, runs=50, steps=100, rng=8)
    assert not np.array_equal(a.mean_reward, b.mean_reward)
    assert not np.array_equal(a.q_star, b.q_star)


def test_common_random_numbers():
    """Every method sees the same q* and random numbers: a method's curves do not depend on
    the other methods or their order, and a method listed twice gives equal curves."""
    alone = run_testbed(EpsilonGreedy(0.1), runs=100, steps=100, rng=3)
    mixed = run_testbed(
        [UCB(2), EpsilonGreedy(0.1), EpsilonGreedy(0.1)], runs=100, steps=100, rng=3
    )
    assert np.array_equal(mixed.mean_reward[1], alone.mean_reward[0])
    assert np.array_equal(mixed.mean_reward[2], alone.mean_reward[0])
    assert np.array_equal(mixed.q_star, alone.q_star)
    assert mixed.labels == ("UCB c = 2", "ε = 0.1", "ε = 0.1")


def test_fixed_q_star_and_no_noise_give_exact_rewards():
    """Without noise the reward is q*(A): greedy from Q0 = 0 on q* = (0.5, -1): it either picks
    arm 0 first (reward 0.5 forever) or arm 1 (Q = -1 < 0), then arm 0: the regret is 0 or 1.5."""
    res = run_testbed(EpsilonGreedy(0), runs=500, steps=20, q_star=[0.5, -1.0], reward_std=0.0)
    per_run_regret = res.counts[0, :, 1] * 1.5
    assert set(np.unique(per_run_regret)) <= {0.0, 1.5}
    assert res.regret[0, -1] == pytest.approx(per_run_regret.mean())
    assert np.all(res.mean_reward[0, 1:] == 0.5)


# ------------------------------------------------------------------------------ methods
def test_labels_and_frozen_methods():
    assert EpsilonGreedy(0.1).label == "ε = 0.1"
    assert EpsilonGreedy(0).label == "ε = 0 (greedy)"
    assert EpsilonGreedy(0, alpha=0.1, Q0=5).label == "Q₁ = 5, ε = 0 (greedy), α = 0.1"
    assert UCB(2).label == "UCB c = 2"
    assert UCB(2, name="mine").label == "mine"
    with pytest.raises(dataclasses.FrozenInstanceError):
        EpsilonGreedy(0.1).epsilon = 0.2
    res = run_testbed(EpsilonGreedy(0.1), runs=2, steps=3, rng=0)
    with pytest.raises(ValueError):
        res.mean_reward[0, 0] = 1.0  # read-only
    assert list(res.curves("optimal_action")) == ["ε = 0.1"]


@pytest.mark.parametrize(
    ("make", "exc", "text"),
    [
        (lambda: EpsilonGreedy(1.5), ValueError, r"epsilon must be in \[0, 1\], got 1.5"),
        (lambda: EpsilonGreedy(-0.1), ValueError, "epsilon"),
        (lambda: EpsilonGreedy(0.1, alpha=0), ValueError, r"alpha must be in \(0, 1\], got 0"),
        (lambda: EpsilonGreedy(0.1, alpha=1.5), ValueError, "alpha"),
        (lambda: EpsilonGreedy("0.1"), TypeError, "epsilon"),
        (lambda: EpsilonGreedy(0.1, Q0=math.nan), ValueError, "Q0"),
        (lambda: UCB(-1), ValueError, r"c must be in \[0, inf\], got -1"),
        (lambda: run_testbed(UCB(2), runs=0), ValueError, r"runs must be an int in \[1, inf\)"),
        (lambda: run_testbed(UCB(2), steps=2.5), TypeError, "steps must be an int"),
        (lambda: run_testbed(UCB(2), k=0), ValueError, "k must be an int"),
        (lambda: run_testbed([], runs=1), ValueError, "methods"),
        (lambda: run_testbed(["greedy"], runs=1), TypeError, r"methods\[0\]"),
        (lambda: run_testbed(UCB(2), runs=1, reward_std=-1), ValueError, "reward_std"),
        (lambda: run_testbed(UCB(2), runs=1, k=3, q_star=[0, 1]), ValueError, "k must equal"),
        (lambda: run_testbed(UCB(2), runs=2, q_star=np.zeros((3, 4))), ValueError, "q_star"),
        (lambda: run_testbed_loop(UCB(2), runs=-1), ValueError, "runs"),
        (lambda: run_testbed(UCB(2), rng="seed"), TypeError, "rng"),
        (lambda: greedy_probability(0.1, 0), ValueError, "k"),
        (lambda: Doors([1, 2], [1, -1]), ValueError, r"stds\[1\] must be in \[0, inf\]"),
        (lambda: Doors([]), ValueError, "means"),
        (lambda: Doors().open(3), ValueError, r"door must be an int in \[0, 2\], got 3"),
        (lambda: play_epsilon_greedy(Doors(), 10, 2.0), ValueError, "epsilon"),
        (lambda: play_epsilon_greedy(Doors(), 0, 0.1), ValueError, "steps"),
    ],
)
def test_validation_names_parameter_value_and_range(make, exc, text):
    with pytest.raises(exc, match=text):
        make()


def test_doors_means_and_stds_are_read_only():
    """A student cannot change the doors' means by assignment (nor their arrays in place):
    means, stds, n_doors and the regret stay consistent."""
    doors = Doors()
    with pytest.raises(AttributeError):
        doors.means = np.array([9.0, 0.0, 0.0])
    with pytest.raises(AttributeError):
        doors.n_doors = 7
    with pytest.raises(ValueError):
        doors.means[0] = 9.0
    assert doors.n_doors == 3 and doors.best_door == 1  # means (5, 6, 2)


# ----------------------------------------------------------------- reward distributions
def test_reward_distribution_samples():
    """Violin data for S&B Fig. 2.1: column a ~ N(q*(a), 1); 4000 samples: column means within
    5 sd = 5 / sqrt(4000) = 0.08 of q*, column sds within 0.06 of 1 (sd of the sd is
    1 / sqrt(2 * 4000) = 0.011)."""
    q = sample_q_star(10, rng=1)
    assert q.shape == (10,) and np.array_equal(q, sample_q_star(10, rng=1))
    samples = sample_reward_distributions(q, 4000, rng=2)
    assert samples.shape == (4000, 10)
    assert np.allclose(samples.mean(axis=0), q, atol=0.08)
    assert np.allclose(samples.std(axis=0), 1.0, atol=0.06)
    assert np.array_equal(sample_reward_distributions(q, 5, reward_std=0.0), np.tile(q, (5, 1)))


# ---------------------------------------------------------------------------- doors game
def test_doors_by_hand_regret_and_history():
    """Default doors: means (5, 6, 2); regret of a play = 6 - mean of the door opened:
    door 1 (best) 0, door 0 adds 1, door 2 adds 4."""
    doors = Doors(rng=0)
    assert doors.n_doors == 3 and doors.best_door == 1
    assert "5.0" not in repr(doors)  # the means stay hidden
    doors.open(1)
    assert doors.regret == 0.0
    doors.open(0)
    doors.open(2)
    doors.open(2)
    assert doors.regret == pytest.approx(1 + 4 + 4)
    assert doors.counts.tolist() == [1, 1, 2]
    assert [d for d, _ in doors.history] == [1, 0, 2, 2]
    assert doors.total_reward == pytest.approx(sum(r for _, r in doors.history))
    doors.reset()
    assert doors.history == [] and doors.regret == 0.0


def test_doors_deterministic_rewards_and_estimates():
    doors = Doors([1.0, 2.0, 3.0], stds=0.0)
    assert [doors.open(d) for d in (2, 0, 2)] == [3.0, 1.0, 3.0]
    est = doors.estimates
    assert est[0] == 1.0 and est[2] == 3.0 and math.isnan(est[1])
    assert Doors([0.0, 0.0], rng=4).open(0) == Doors([0.0, 0.0], rng=4).open(0)


def test_greedy_player_gets_stuck_optimistic_player_finds_the_best_door():
    """Deck 001, exploration vs exploitation, with deterministic doors (means 1, 2, 3):
    greedy from Q0 = 0 keeps the first door it opens (its estimate > 0 = the others);
    greedy from Q0 = 10 opens every door once (each estimate falls to its mean < 10), then
    stays with door 2 for good: regret 2 + 1 + 0 in some order, then 0."""
    for seed in range(5):
        stuck = play_epsilon_greedy(Doors([1.0, 2.0, 3.0], 0.0), 20, 0.0, rng=seed)
        assert np.all(stuck.choices == stuck.choices[0])
    doors = Doors([1.0, 2.0, 3.0], 0.0)
    opt = play_epsilon_greedy(doors, 20, 0.0, rng=1, Q0=10.0)
    assert sorted(opt.choices[:3].tolist()) == [0, 1, 2]
    assert np.all(opt.choices[3:] == 2)
    assert opt.regret[-1] == 3.0 == doors.regret
    assert opt.estimates[-1].tolist() == [1.0, 2.0, 3.0]
    assert opt.counts.tolist() == [1, 1, 18]


def test_epsilon_greedy_player_frequencies():
    """Doors with means (1, 0, 0, 0, 0), no noise, eps = 0.3: after door 0 is found it is
    greedy, taken with probability 0.76; steps 101-20000: sd 0.003, tolerance 5 sd."""
    play = play_epsilon_greedy(Doors([1.0, 0, 0, 0, 0], 0.0), 20000, 0.3, rng=9)
    assert np.mean(play.choices[100:] == 0) == pytest.approx(0.76, abs=5 * 0.003)
    assert play.rewards.shape == (20000,) and play.estimates.shape == (20000, 5)


def test_play_epsilon_greedy_uses_a_constant_alpha():
    """One door paying exactly 1 (std 0), Q0 = 0, epsilon 0. With alpha = 0.5 the estimates
    after each play are 0.5, 0.75, 0.875 (Q <- Q + 0.5 (1 - Q)); with the sample average
    (alpha=None) 1, 1, 1 (S&B eqs. 2.3 and 2.5)."""
    play = play_epsilon_greedy(Doors([1.0], 0.0), 3, 0.0, rng=0, alpha=0.5)
    assert play.estimates[:, 0].tolist() == [0.5, 0.75, 0.875]
    play = play_epsilon_greedy(Doors([1.0], 0.0), 3, 0.0, rng=0)
    assert play.estimates[:, 0].tolist() == [1.0, 1.0, 1.0]


def test_ucb_choice_by_hand_with_float_counts():
    """Q = (0.1, 0.5, 0.2), N = (1, 2, 3) as floats (a student's np.zeros counts), t = 5,
    c = 2: the bonus c sqrt(ln 5) = 2.537, scores 0.1 + 2.537 = 2.64, 0.5 + 2.537 / sqrt(2)
    = 2.29, 0.2 + 2.537 / sqrt(3) = 1.66: arm 0. An untried arm goes first."""
    from rlnotes.bandits import ucb_choice

    assert ucb_choice([0.1, 0.5, 0.2], np.array([1.0, 2.0, 3.0]), 5, 2.0, 0.3) == 0
    assert ucb_choice([0.1, 0.5, 0.2], [1, 2, 3], 5, 0.0, 0.3) == 1  # c = 0: greedy
    assert ucb_choice([0.1, 0.5, 0.2], [1, 0, 3], 5, 2.0, 0.9) == 1
