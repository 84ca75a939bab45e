"""rlnotes.fast.baird.baird_fast: the same runs as rlnotes.baird.baird, up to rounding.

baird_fast only changes how the work is done (the linear updates applied as matrices: powers
of the expected update M for DP; for off-policy TD only the solid steps, since a dashed step has
rho = 0 and so an update of 0; divergence checked per chunk of 256 steps), so every array must
equal baird's to rounding (relative 1e-10 here), and the flags, divergence steps and messages
exactly (but for a last digit of noise once v has reached 0).
"""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.baird import baird
from rlnotes.fast.baird import baird_fast

pytestmark = pytest.mark.filterwarnings("error")


def assert_same(a, b):
    np.testing.assert_allclose(b.weights, a.weights, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(b.values, a.values, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(b.norms, a.norms, rtol=1e-10, atol=1e-12)
    assert (a.diverged, a.diverged_at, a.steps) == (b.diverged, b.diverged_at, b.steps)
    # the message's last number, max|v - v_pi|, is rounding noise (1e-14) once v reaches 0
    head_a, _, tail_a = a.message.partition("max|v - v_pi| = ")
    head_b, _, tail_b = b.message.partition("max|v - v_pi| = ")
    assert head_a == head_b
    if tail_a:
        assert float(tail_b) == pytest.approx(float(tail_a), rel=1e-2, abs=1e-12)
    assert a.spectral_radius == b.spectral_radius
    assert (a.method, a.features, a.bootstrap, a.alpha, a.gamma) == (
        b.method,
        b.features,
        b.bootstrap,
        b.alpha,
        b.gamma,
    )


@pytest.mark.parametrize("method", ["td", "dp", "on-policy-dp"])
@pytest.mark.parametrize("alpha", [0.01, 0.05, 0.3, 0.77, 1.0])
def test_same_as_baird(method, alpha):
    """S&B's setting (alpha = 0.01, gamma = 0.99): dp passes 1e6 at sweep 4190, td (seed 0) at
    step 4752, on-policy dp stays bounded; larger alpha diverges sooner; identical in both."""
    slow = baird(method, 5000, alpha, 0.99, rng=0)
    fast = baird_fast(method, 5000, alpha, 0.99, rng=0)
    assert_same(slow, fast)
    if alpha == 0.01:
        expected = {"td": 4752, "dp": 4190, "on-policy-dp": None}[method]
        assert fast.diverged_at == expected


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_td_other_seeds_and_short_runs(seed):
    """Other seeds, and runs that stop before diverging (300 steps) or right at the chunk
    boundary of the expected sweeps (256)."""
    for steps in (300, 256, 257):
        assert_same(baird("td", steps, 0.02, 0.99, seed), baird_fast("td", steps, 0.02, 0.99, seed))
        assert_same(baird("dp", steps, 0.02, 0.99), baird_fast("dp", steps, 0.02, 0.99))


def test_on_policy_td_is_baird_itself():
    assert_same(
        baird("on-policy-td", 500, 0.1, 0.9, 4), baird_fast("on-policy-td", 500, 0.1, 0.9, 4)
    )


def test_divergence_in_the_middle_of_a_chunk_and_no_overflow_warning():
    """alpha = 1: dp passes 1e6 at sweep 47 (spectral radius 1.2393) and td (seed 3) at step
    39, inside their first chunk; the rest of the chunk (which for td overflows, silently under
    np.errstate) is dropped: all rows finite."""
    res = baird_fast("dp", 5000, 1.0, 0.99)
    assert res.diverged_at == 47 and res.weights.shape == (48, 8)
    assert np.all(np.isfinite(res.weights))
    res = baird_fast("td", 5000, 1.0, 0.99, rng=3)
    assert res.diverged_at == 39 and res.weights.shape == (40, 8)
    assert np.all(np.isfinite(res.weights))
    assert res.spectral_radius == pytest.approx(1.2393, abs=1e-4)


def test_validation_is_baird_s():
    with pytest.raises(ValueError, match="method"):
        baird_fast("mc", 10)
    with pytest.raises(ValueError, match="alpha"):
        baird_fast("td", 10, alpha=0.0)
    with pytest.raises(ValueError, match="divergence_threshold"):
        baird_fast("dp", 10, divergence_threshold=-1)


def test_best_fit_error_on_the_grid():
    """V* of the 11x11 grid with gamma = 1 is the plane (11 - x) + (11 - y): linear and
    quadratic features fit it exactly (0 to rounding). A constant fits the mean cost,
    1210 / 120 = 10.083 (the distances sum to 2 * 11 * 55 over the 120 non-goal cells), so it
    is 20 - 10.083 = 9.917 off at (1, 1). (In this file as best_fit_error was appended to
    rlnotes.approx with baird_fast, for notebook 07.)"""
    from rlnotes.approx import best_fit_error, polynomial_features
    from rlnotes.envs import boyan_moore_grid
    from rlnotes.mdp import value_iteration

    mdp = boyan_moore_grid(11)
    V = value_iteration(mdp, 1.0).V
    assert best_fit_error(mdp, polynomial_features(mdp, 1), V) < 1e-9
    assert best_fit_error(mdp, polynomial_features(mdp, 2), V) < 1e-9
    assert best_fit_error(mdp, polynomial_features(mdp, 0), V) == pytest.approx(20 - 1210 / 120)
    with pytest.raises(ValueError, match="features"):
        best_fit_error(mdp, np.ones((3, 1)), V)
