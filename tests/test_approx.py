"""Tests for rlnotes.approx: fitted value iteration, Tsitsiklis-Van Roy, Baird, the deadly triad.

Numbers are derived by hand in each test's docstring (S&B = Sutton & Barto, 2nd ed.) or are
measured on our own Boyan & Moore-style grid (then the test says "measured").
"""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.approx import (
    aggregation_features,
    fitted_value_iteration,
    polynomial_features,
    tabular_features,
    tsitsiklis_van_roy,
)
from rlnotes.baird import BAIRD_W0, baird, baird_features, deadly_triad
from rlnotes.envs import book_grid, boyan_moore_grid
from rlnotes.mdp import as_mdp, q_from_v, value_iteration
from rlnotes.qtable import greedy_mask

pytestmark = pytest.mark.filterwarnings("error")


@pytest.fixture(scope="module")
def grid11():
    return boyan_moore_grid(11)


def manhattan_cost(mdp, goal):
    return np.array([abs(goal[0] - x) + abs(goal[1] - y) for x, y in mdp.states])


# --------------------------------------------------------------------------------------------
# features
# --------------------------------------------------------------------------------------------
def test_features_shapes_and_rows(grid11):
    """Quadratic row of the bottom-left cell (1, 1), scaled to x = y = -1: [1, -1, -1, 1, 1, 1];
    the terminal goal (11, 11) has a zero row; one-hot has one column per non-terminal state."""
    X = polynomial_features(grid11, 2)
    assert X.shape == (121, 6)
    np.testing.assert_array_equal(X[grid11.index((1, 1))], [1, -1, -1, 1, 1, 1])
    np.testing.assert_array_equal(X[grid11.index((6, 1))], [1, 0, -1, 0, 0, 1])
    np.testing.assert_array_equal(X[grid11.index((11, 11))], 0)
    assert polynomial_features(grid11, 1).shape == (121, 3)
    T = tabular_features(grid11)
    assert T.shape == (121, 120) and T.sum() == 120 and not T[grid11.index((11, 11))].any()


def test_polynomial_features_of_a_chain_use_the_state_index():
    """Random walk A..E (+ terminal): index 0..4 scaled to -1, -0.5, 0, 0.5, 1."""
    from rlnotes.envs import random_walk

    mdp = random_walk(5).mdp
    X = polynomial_features(mdp, 2)
    nt = ~mdp.terminal
    np.testing.assert_allclose(X[nt, 1], [-1, -0.5, 0, 0.5, 1])
    np.testing.assert_allclose(X[nt, 2], [1, 0.25, 0, 0.25, 1])
    assert not X[mdp.terminal].any()


def test_aggregation_features_group_order():
    mdp = boyan_moore_grid(4)
    X = aggregation_features(mdp, lambda s: ((s[0] - 1) // 2, (s[1] - 1) // 2))
    assert X.shape == (16, 4)
    assert X[mdp.index((1, 1)), 0] == 1 and X[mdp.index((2, 2)), 0] == 1
    assert X[mdp.index((4, 4))].sum() == 0  # the terminal goal is in no group
    assert X.sum() == 15
    seq = [0] * 16
    np.testing.assert_array_equal(aggregation_features(mdp, seq), X.sum(axis=1, keepdims=True))


# --------------------------------------------------------------------------------------------
# fitted value iteration
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_tabular_fvi_equals_value_iteration_cost_grid(grid11, gamma):
    """One-hot features make the least-squares fit exact: fitted VI is value iteration. With
    gamma = 1 the cost-to-go is the Manhattan distance to the goal (11, 11), e.g. 20 at (1, 1)."""
    res = fitted_value_iteration(grid11, tabular_features(grid11), gamma, 60)
    V = value_iteration(grid11, gamma).V
    np.testing.assert_allclose(res.values[-1], V, atol=1e-8, rtol=0)
    assert res.converged and not res.diverged and res.errors[-1] < 1e-8
    assert res.policy_errors[-1] == 0
    if gamma == 1.0:
        np.testing.assert_allclose(res.display_values()[-1], manhattan_cost(grid11, (11, 11)))
        assert res.display_values()[-1][grid11.index((1, 1))] == 20


def test_tabular_fvi_equals_value_iteration_reward_world():
    """Reward convention (Russell & Norvig's noisy 4x3 world, gamma = 0.9)."""
    from rlnotes.envs import aima_4x3

    mdp = aima_4x3().mdp
    res = fitted_value_iteration(mdp, tabular_features(mdp), 0.9, 400)
    np.testing.assert_allclose(res.values[-1], value_iteration(mdp, 0.9).V, atol=1e-8, rtol=0)
    assert res.converged


def test_linear_fvi_is_exact_on_the_grid(grid11):
    """J* = (11 - x) + (11 - y) is linear, so linear features can hold it (measured: exact)."""
    res = fitted_value_iteration(grid11, polynomial_features(grid11, 1), 1.0, 1000)
    assert res.converged and res.errors[-1] < 1e-8


def test_state_aggregation_converges(grid11):
    """2x2 blocks: least squares over a partition averages each block's targets, an averager
    (Gordon 1995), so the fitted backup is a max-norm gamma-contraction and FVI converges.
    Measured: weights stop changing, max|V - V*| = 1.15, 19 of 120 greedy actions suboptimal."""
    X = aggregation_features(grid11, lambda s: ((s[0] - 1) // 2, (s[1] - 1) // 2))
    res = fitted_value_iteration(grid11, X, 0.9, 200)
    assert res.converged and not res.diverged
    assert np.max(np.abs(res.weights[-1] - res.weights[-2])) < 1e-8
    assert res.errors[-1] == pytest.approx(1.15, abs=0.01)
    assert res.policy_errors[-1] == 19


def test_quadratic_fvi_diverges_on_the_grid(grid11):
    """Boyan & Moore's point in our analogue (measured, 11x11, gamma = 1, w0 = 0).

    J* is linear, so the quadratic could represent it, but the fit bends above 0 next to the
    goal; states then prefer bumping into walls and the values run away. The error never comes
    within 13.9 of V* (minimum at sweep 16; V* spans [-20, 0]) and max|V| passes 1e6 at sweep
    194, when 56 of the 120 greedy actions are wrong. Tabular and linear fits are exact."""
    res = fitted_value_iteration(grid11, polynomial_features(grid11, 2), 1.0, 400)
    assert res.diverged and not res.converged
    assert res.diverged_at == 194 and res.iterations == 194
    assert "diverged at iteration 194" in res.message
    assert res.values.shape == (195, 121) and res.weights.shape == (195, 6)
    assert np.all(np.isfinite(res.values))
    assert res.errors.min() == pytest.approx(13.9, abs=0.01)
    assert int(res.errors.argmin()) == 16
    assert np.max(np.abs(res.values[-1])) > 1e6 > np.max(np.abs(res.values[-2]))
    assert res.policy_errors[-1] == 56
    # gamma = 0.99 does not rescue it (measured: passes 1e6 at sweep 211)
    res99 = fitted_value_iteration(grid11, polynomial_features(grid11, 2), 0.99, 400)
    assert res99.diverged_at == 211


def test_quadratic_fvi_wrong_fixed_point_with_small_gamma(grid11):
    """gamma = 0.9 (measured): the quadratic converges, but to a wrong fixed point,
    max|V - V*| = 0.67 (its greedy policy happens to be optimal)."""
    res = fitted_value_iteration(grid11, polynomial_features(grid11, 2), 0.9, 400)
    assert res.converged
    assert res.errors[-1] == pytest.approx(0.67, abs=0.01)
    assert res.policy_errors[-1] == 0


def test_fvi_small_grid_quadratic_is_fine():
    """On the 9x9 grid the same quadratic converges to V* (measured), so size matters."""
    mdp = boyan_moore_grid(9)
    res = fitted_value_iteration(mdp, polynomial_features(mdp, 2), 1.0, 400)
    assert res.converged and res.errors[-1] < 1e-8


def test_fvi_policy_errors_are_counted_per_sweep():
    """``policy_errors[k]`` is the number of non-terminal states where some action greedy for
    ``values[k]`` is not optimal, counted here one sweep at a time with ``q_from_v`` and
    ``greedy_mask``. The 25x25 grid has 2500 successor entries, so the linear features' 431
    sweeps are counted in two batches (of 419 and 12); the noisy book grid has three successors
    per action."""
    runs = [(boyan_moore_grid(25), 1, 1.0, 430), (as_mdp(book_grid()), 2, 0.9, 40)]
    for mdp, degree, gamma, sweeps in runs:
        res = fitted_value_iteration(mdp, polynomial_features(mdp, degree), gamma, sweeps)
        assert len(res.values) == sweeps + 1
        optimal = greedy_mask(q_from_v(mdp, res.V_exact, gamma), mdp.available)
        expected = []
        for V in res.values:
            greedy = greedy_mask(q_from_v(mdp, V, gamma), mdp.available)
            expected.append(int(np.sum(~mdp.terminal & np.any(greedy & ~optimal, axis=1))))
        assert res.policy_errors.tolist() == expected
        assert res.policy_errors.dtype == np.int64
        assert len(set(expected)) > 2  # the counts change over the run


# --------------------------------------------------------------------------------------------
# Tsitsiklis & Van Roy
# --------------------------------------------------------------------------------------------
def test_tvr_factor_above_threshold():
    """eps = 0: w_{k+1} = (6/5) gamma w_k; gamma = 0.9 -> factor 1.08 > 1 (threshold 5/6).
    |w_k| = 1.08^k passes 1e6 first at k = 180 (1.08^179 = 9.6e5, 1.08^180 = 1.04e6)."""
    res = tsitsiklis_van_roy(0.9, 200)
    assert res.factor == pytest.approx(1.08, rel=1e-15)
    assert res.threshold == pytest.approx(5 / 6, rel=1e-15)
    assert res.unstable
    np.testing.assert_allclose(res.weights, 1.08 ** np.arange(181), rtol=1e-12)
    np.testing.assert_allclose(res.values[:, 1], 2 * res.weights)
    assert res.diverged and res.diverged_at == 180 and "diverged at iteration 180" in res.message


def test_tvr_factor_below_threshold():
    """gamma = 0.8: factor 0.96, w_50 = 0.96^50 = 0.12989, no divergence."""
    res = tsitsiklis_van_roy(0.8, 50, w0=2.0)
    assert res.factor == pytest.approx(0.96, rel=1e-15) and not res.unstable
    np.testing.assert_allclose(res.weights, 2.0 * 0.96 ** np.arange(51), rtol=1e-12)
    assert res.weights[-1] == pytest.approx(2 * 0.1298857, rel=1e-6)
    assert not res.diverged and res.diverged_at is None


@pytest.mark.parametrize(
    ("gamma", "epsilon", "factor"),
    [(0.9, 0.1, 1.008), (0.89, 0.1, 0.9968), (1.0, 0.25, 1.0), (1.0, 1.0, 0.4)],
)
def test_tvr_with_termination(gamma, epsilon, factor):
    """factor = (6 - 4 eps) gamma / 5; threshold 5 / (6 - 4 eps): 0.892857 for eps = 0.1,
    exactly 1 for eps = 1/4, 2.5 for eps = 1 (never diverges)."""
    res = tsitsiklis_van_roy(gamma, 30, epsilon=epsilon)
    assert res.factor == pytest.approx(factor, rel=1e-12)
    assert res.threshold == pytest.approx(5 / (6 - 4 * epsilon), rel=1e-12)
    np.testing.assert_allclose(res.weights, factor ** np.arange(31), rtol=1e-12)
    assert res.unstable == (factor > 1)


# --------------------------------------------------------------------------------------------
# Baird
# --------------------------------------------------------------------------------------------
def test_baird_features_and_start():
    X = baird_features()
    np.testing.assert_array_equal(X @ BAIRD_W0, [3, 3, 3, 3, 3, 3, 12])
    assert np.linalg.matrix_rank(X) == 7


def test_baird_dp_first_sweep_by_hand():
    """S&B eq. 11.9 from v0 = (3,...,3, 12): every target is gamma v(lower) = 11.88, so the
    errors are 8.88 (upper) and -0.12 (lower). w_i += 0.01/7 * 2 * 8.88 = 0.0253714 (i < 6),
    w_6 += 0.01/7 * (-0.12) = -1.714e-4, w_7 += 0.01/7 * (6 * 8.88 - 2 * 0.12) = 0.0757714."""
    res = baird("dp", 1)
    d = 0.01 / 7
    expected = [2 * 8.88 * d] * 6 + [-0.12 * d, (6 * 8.88 - 0.24) * d]
    np.testing.assert_allclose(res.weights[1] - BAIRD_W0, expected, rtol=0, atol=1e-14)


def test_baird_dp_diverges():
    """Expected semi-gradient DP (S&B Figure 11.2, right): ||w|| 10.34 -> 436.86 in 1000 sweeps
    (42x, measured); the update matrix has spectral radius 1.00239 > 1."""
    res = baird("dp", 1000)
    assert res.norms[0] == pytest.approx(np.sqrt(107))
    assert res.norms[-1] == pytest.approx(436.856, abs=1e-3)
    assert res.growth > 40
    assert res.spectral_radius == pytest.approx(1.0023925, abs=1e-7)
    long = baird("dp", 6000)
    assert long.diverged and long.diverged_at == 4190 and long.weights.shape == (4191, 8)
    assert "diverged at iteration 4190" in long.message


@pytest.mark.parametrize("seed", range(5))
def test_baird_td_diverges(seed):
    """Semi-gradient off-policy TD(0) (S&B Figure 11.2, left): more than 20x in 1000 steps
    (measured 22x-66x over seeds 0-9)."""
    res = baird("td", 1000, rng=seed)
    assert res.growth > 20
    assert res.weights.shape == (1001, 8)


def test_baird_td_seed_is_prefix_consistent():
    a, b = baird("td", 300, rng=7), baird("td", 600, rng=7)
    np.testing.assert_array_equal(a.weights, b.weights[:301])


@pytest.mark.parametrize("seed", range(3))
def test_baird_on_policy_td_stays_bounded(seed):
    """On-policy (rho = 1, states from mu_pi): ||w|| never exceeds ||w0|| = 10.34 (measured)."""
    res = baird("on-policy-td", 2000, rng=seed)
    assert not res.diverged
    assert res.norms.max() <= res.norms[0] + 1e-9
    assert res.norms[-1] < res.norms[0]


def test_baird_on_policy_dp_converges_to_v_zero():
    """Expected on-policy updates move w only in X's row space, so w tends to w0's projection
    on X's null space n = (-1/2 x6, -2, 1): (w0.n / n.n) n = -22/6.5 n, where v = X w = 0."""
    res = baird("on-policy-dp", 100_000)
    n = np.r_[np.full(6, -0.5), -2.0, 1.0]
    np.testing.assert_allclose(res.weights[-1], -22 / 6.5 * n, atol=1e-5)
    assert np.max(np.abs(res.values[-1])) < 1e-5
    assert res.spectral_radius == pytest.approx(1.0, abs=1e-12)


# --------------------------------------------------------------------------------------------
# deadly triad
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("sampled", [False, True])
def test_deadly_triad_only_all_three_diverge(sampled):
    cells = deadly_triad(sampled=sampled, rng=0)
    assert len(cells) == 8
    combos = {(c.function_approximation, c.bootstrapping, c.off_policy) for c in cells}
    assert len(combos) == 8
    for c in cells:
        all_three = c.function_approximation and c.bootstrapping and c.off_policy
        assert c.diverged == all_three, c.description
        if all_three:
            assert c.spectral_radius > 1.002 and "diverged at iteration" in c.message
        else:
            assert c.spectral_radius <= 1 + 1e-12
            assert c.peak_value <= 12 + 1e-9  # max|v| never above its start
        assert c.description.startswith("Baird")


# --------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------
def test_validation_messages(grid11):
    X = tabular_features(grid11)
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\], got 1.5"):
        fitted_value_iteration(grid11, X, 1.5, 10)
    with pytest.raises(ValueError, match=r"iterations must be an int in \[1, inf\), got 0"):
        fitted_value_iteration(grid11, X, 0.9, 0)
    with pytest.raises(TypeError, match="iterations must be an int"):
        tsitsiklis_van_roy(0.9, 2.5)
    with pytest.raises(ValueError, match=r"features must have shape \(S, d\)"):
        fitted_value_iteration(grid11, X[:5], 0.9, 10)
    with pytest.raises(ValueError, match=r"epsilon must be in \[0, 1\], got -0.1"):
        tsitsiklis_van_roy(0.9, 10, epsilon=-0.1)
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\], got 0"):
        baird("dp", 10, alpha=0)
    with pytest.raises(ValueError, match=r"steps must be an int in \[1, inf\), got 0"):
        baird("dp", 0)
    with pytest.raises(ValueError, match=r"method must be one of 'td', 'dp', .*got 'sarsa'"):
        baird("sarsa", 10)
    with pytest.raises(ValueError, match="divergence_threshold must be > 0"):
        tsitsiklis_van_roy(0.9, 10, divergence_threshold=0)
    with pytest.raises(ValueError, match=r"degree must be an int in \[0, inf\), got -1"):
        polynomial_features(grid11, -1)
