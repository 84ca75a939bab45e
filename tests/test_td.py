"""TD(0) value learning, the exponential moving average, and MC vs TD on the random walk."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlnotes.envs import random_walk
from rlnotes.experience import Episode, Transition
from rlnotes.mc import mc_evaluate
from rlnotes.mdp import policy_evaluation
from rlnotes.rollouts import rollouts
from rlnotes.td import ema, ema_weights, mc_vs_td_random_walk, td0_evaluate


def test_td_example_deck_000():
    """Deck 000 slide 27 "Example: TD Value learning" (Berkeley CS188): gamma = 1,
    alpha = 1/2, initial values 0 except V(D) = 8.
    (B, east, C, -2): V(B) <- (1 - 1/2) 0 + 1/2 (-2 + 0) = -1;
    (C, east, D, -2): V(C) <- (1 - 1/2) 0 + 1/2 (-2 + 8) = 3."""
    res = td0_evaluate("B, east, C, -2\nC, east, D, -2", alpha=0.5, gamma=1.0, V0={"D": 8.0})
    assert res.V == {"D": 8.0, "B": -1.0, "C": 3.0}
    b, c = res.trace
    assert (b.s, b.sample, b.old, b.new, b.r, b.s_next) == ("B", -2.0, 0.0, -1.0, -2.0, "C")
    assert (c.s, c.v_next, c.sample, c.old, c.new, c.td_error) == ("C", 8.0, 6.0, 0.0, 3.0, 6.0)
    assert res.values_at(0) == {"D": 8.0, "B": 0.0, "C": 0.0}
    assert res.values_at(1) == {"D": 8.0, "B": -1.0, "C": 0.0}
    assert res.values_at(2) == res.V
    assert res.explain(0) == "B, east, C, -2:  V(B) <- 0 + 0.5 (-2 + 1 * 0 - 0) = -1"
    assert res.explain(1) == "C, east, D, -2:  V(C) <- 0 + 0.5 (-2 + 1 * 8 - 0) = 3"
    # the same from plain tuples
    flat = [("B", "east", "C", -2), ("C", "east", "D", -2)]
    assert td0_evaluate(flat, 0.5, 1.0, V0={"D": 8.0}).V == res.V


def test_terminal_transition_never_bootstraps_even_with_nonzero_v0():
    """Deck 000 slide 28: "V(terminal) = 0". (D, exit, x, +10) with V0(x) = 100: the target is
    +10 alone, V(D) <- 0 + 1/2 (10 - 0) = 5; with V0 = 100 everywhere (optimistic),
    V(D) <- 100 + 1/2 (10 - 100) = 55. x is never updated and not listed."""
    res = td0_evaluate("D, exit, x, +10", alpha=0.5, gamma=1.0, V0={"x": 100.0})
    assert res.V == {"D": 5.0} and res.trace[0].sample == 10.0 and res.trace[0].done
    res = td0_evaluate("D, exit, x, +10", alpha=0.5, gamma=1.0, V0=100.0)
    assert res.V == {"D": 55.0}
    # a Gymnasium-style terminal (int state, done flag, not a terminal label)
    res = td0_evaluate([Transition(14, 2, 15, 1.0, done=True)], 0.5, 1.0, V0={15: 7.0})
    assert res.V == {14: 0.5} and 15 in res.terminal


def test_truncated_last_transition_bootstraps():
    """A time-limit cut is not terminal: (C, walk, D, 0) cut after one step, V0(D) = 0.6:
    target 0 + 1 * 0.6, V(C) <- 0.5 + 1/2 (0.6 - 0.5) = 0.55."""
    ep = Episode([Transition("C", "walk", "D", 0.0)], truncated=True)
    res = td0_evaluate([ep], alpha=0.5, gamma=1.0, V0={"C": 0.5, "D": 0.6})
    assert res.trace[0].sample == pytest.approx(0.6) and not res.trace[0].done
    assert res.V["C"] == pytest.approx(0.55)


def test_updates_are_sequential_and_epochs_replay():
    """alpha = 1, gamma = 1: each update copies its target. Pass 1 over
    (B, east, C, -1), (C, east, D, -1), (D, exit, x, +10): B = -1 + 0, C = -1 + 0, D = 10;
    pass 2: B = -1 + (-1) = -2, C = -1 + 10 = 9, D = 10; pass 3: B = 8, C = 9, D = 10."""
    text = "B, east, C, -1\nC, east, D, -1\nD, exit, x, +10"
    assert td0_evaluate(text, 1.0, 1.0).V == {"B": -1.0, "C": -1.0, "D": 10.0}
    assert td0_evaluate(text, 1.0, 1.0, epochs=2).V == {"B": -2.0, "C": 9.0, "D": 10.0}
    res = td0_evaluate(text, 1.0, 1.0, epochs=3)
    assert res.V == {"B": 8.0, "C": 9.0, "D": 10.0} and len(res.trace) == 9
    # gamma = 0.5 discounts the bootstrap: pass 2, C = -1 + 0.5 * 10 = 4
    assert td0_evaluate(text, 1.0, 0.5, epochs=2).V["C"] == 4.0


def test_validation():
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\], got 0"):
        td0_evaluate("B, east, C, -2", 0, 1.0)
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\], got 1.2"):
        td0_evaluate("B, east, C, -2", 1.2, 1.0)
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\], got -0.1"):
        td0_evaluate("B, east, C, -2", 0.5, -0.1)
    with pytest.raises(ValueError, match="at least one transition"):
        td0_evaluate("", 0.5, 1.0)
    with pytest.raises(ValueError, match="leaves the terminal state 'x'"):
        td0_evaluate("x, exit, B, 0", 0.5, 1.0)
    with pytest.raises(ValueError, match=r"epochs must be an int in \[1, inf\), got 0"):
        td0_evaluate("B, east, C, -2", 0.5, 1.0, epochs=0)


# --- exponential moving average (deck 000 slide 26) ----------------------------------------
def test_ema_recursion_by_hand():
    """xbar_n = (1 - alpha) xbar_{n-1} + alpha x_n, alpha = 1/2, xbar_0 = 0:
    x = 4, 8, 0 -> 2, 5, 2.5; with xbar_0 = x_1 = 4: 4, 6, 3."""
    np.testing.assert_allclose(ema([4, 8, 0], 0.5), [2.0, 5.0, 2.5])
    np.testing.assert_allclose(ema([4, 8, 0], 0.5, x0=4.0), [4.0, 6.0, 3.0])
    np.testing.assert_array_equal(ema([3.0, -1.0, 7.0], 1.0), [3.0, -1.0, 7.0])


def test_ema_weights_by_hand():
    """Deck 000 slide 26 (notes): xbar_n = alpha [x_n + (1-alpha) x_{n-1} + (1-alpha)^2 ...].
    alpha = 1/2, n = 3: weights 1/2, 1/4, 1/8 on x_3, x_2, x_1 and 1/8 left on xbar_0."""
    w = ema_weights(0.5, 3)
    np.testing.assert_array_equal(w.weights, [0.5, 0.25, 0.125])
    assert w.residual == 0.125 and w.total == 1.0
    # 1/alpha = 1 + (1-alpha) + (1-alpha)^2 + ...: for large n the residual vanishes
    w = ema_weights(0.1, 400)
    assert w.residual < 1e-18 and w.weights.sum() == pytest.approx(1.0, abs=1e-15)
    assert ema_weights(0.3, 0).weights.size == 0 and ema_weights(0.3, 0).residual == 1.0


@settings(max_examples=100, deadline=None)
@given(
    st.floats(1e-3, 1.0),
    st.lists(st.floats(-1e3, 1e3), min_size=0, max_size=40),
    st.floats(-1e3, 1e3),
)
def test_ema_weights_sum_to_one_and_reproduce_the_ema(alpha, xs, x0):
    """sum_k alpha (1-alpha)^k + (1-alpha)^n = 1, and xbar_n = sum_k w_k x_{n-k} + r xbar_0."""
    w = ema_weights(alpha, len(xs))
    assert math.fsum([*w.weights, w.residual]) == pytest.approx(1.0, abs=1e-12)
    if xs:
        direct = float(np.dot(w.weights, xs[::-1]) + w.residual * x0)
        assert ema(xs, alpha, x0)[-1] == pytest.approx(direct, abs=1e-9)


# --- random walk (Sutton & Barto Example 6.2) ----------------------------------------------
WALK = dict.fromkeys("ABCDE", "walk")


def test_random_walk_true_values_are_k_over_six():
    """S&B Example 6.2: v(A..E) = 1/6, 2/6, 3/6, 4/6, 5/6 (exact policy evaluation)."""
    env = random_walk()
    ev = policy_evaluation(env.mdp, WALK, 1.0, method="exact")
    np.testing.assert_allclose(ev.V[:5], np.arange(1, 6) / 6)
    np.testing.assert_allclose(
        mc_vs_td_random_walk(runs=1, episodes=1, rng=0).true_values, ev.V[:5]
    )


def test_td0_on_random_walk_rollouts_approaches_true_values():
    """TD(0), alpha = 0.02, V0 = 0.5, 1000 seeded episodes: RMS over A..E measured 0.020
    (seed 0; 0.013-0.025 over seeds 0-4); bound 0.05 (the initial RMS is sqrt(1/18) = 0.236)."""
    env = random_walk()
    eps = rollouts(env, WALK, 1000, rng=0)
    res = td0_evaluate(eps, alpha=0.02, gamma=1.0, V0=0.5)
    err = np.array([res.V[s] - v for s, v in env.true_values.items()])
    assert np.sqrt(np.mean(err**2)) < 0.05
    assert "x" not in res.V and res.n_episodes == 1000
    assert td0_evaluate(rollouts(env, WALK, 1000, rng=0), 0.02, 1.0, V0=0.5).V == res.V


def test_mc_vs_td_matches_the_sutton_barto_picture():
    """S&B Figure 6.2 (left), 100 runs x 100 episodes, V0 = 0.5, seed 0.
    Initial RMS sqrt(mean((1/2 - k/6)^2)) = sqrt(10/36 / 5) = sqrt(1/18) = 0.2357 for all.
    Measured final RMS: TD .05 0.038, .10 0.058, .15 0.073; MC (first visit) .01 0.129,
    .02 0.079, .03 0.061, .04 0.060. The figure's lesson: the best TD beats the best MC and the
    small-alpha TD ends lower than large-alpha TD; MC alpha = .01 is still far off."""
    res = mc_vs_td_random_walk(rng=0)
    assert set(res.rms) == {
        ("TD", 0.05),
        ("TD", 0.1),
        ("TD", 0.15),
        ("MC", 0.01),
        ("MC", 0.02),
        ("MC", 0.03),
        ("MC", 0.04),
    }
    for curve in res.rms.values():
        assert curve.shape == (101,) and curve[0] == pytest.approx(math.sqrt(1 / 18))
    final = {k: v[-1] for k, v in res.rms.items()}
    assert final[("TD", 0.05)] < 0.05
    assert min(final[k] for k in final if k[0] == "TD") < min(
        final[k] for k in final if k[0] == "MC"
    )
    assert final[("TD", 0.05)] < final[("TD", 0.15)]
    assert final[("MC", 0.01)] > 0.1
    assert res.label(("TD", 0.1)) == "TD(0), alpha = 0.1"
    again = mc_vs_td_random_walk(rng=0)
    assert all(np.array_equal(again.rms[k], res.rms[k]) for k in res.rms)
    assert not np.array_equal(mc_vs_td_random_walk(rng=1).rms[("TD", 0.1)], res.rms[("TD", 0.1)])


def _same_walks(seed: int, episodes: int) -> list[list[Transition]]:
    """Replay the vectorised kernel's random stream for runs = 1: one rng.integers(0, 2, 1)
    per step, start at C (position 3), +1 on leaving right."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(episodes):
        s, ep = 3, []
        while 1 <= s <= 5:
            s2 = s + 2 * int(rng.integers(0, 2, 1)[0]) - 1
            lab = "ABCDE"[s2 - 1] if 1 <= s2 <= 5 else "x"
            ep.append(Transition("ABCDE"[s - 1], "walk", lab, float(s2 == 6), lab == "x"))
            s = s2
        out.append(ep)
    return out


@pytest.mark.parametrize("first_visit", [True, False])
def test_vectorised_kernel_equals_td0_evaluate_and_mc_evaluate(first_visit):
    """With runs = 1 the vectorised experiment must give exactly what td0_evaluate and
    constant-alpha mc_evaluate give on the same walks (V0 = 0.5, gamma = 1)."""
    res = mc_vs_td_random_walk((0.1,), (0.05,), runs=1, episodes=30, first_visit=first_visit, rng=7)
    eps = _same_walks(7, 30)
    td = td0_evaluate(eps, 0.1, 1.0, V0=0.5)
    mc = mc_evaluate(eps, 1.0, first_visit=first_visit, alpha=0.05, V0=0.5)
    np.testing.assert_allclose(res.final_values[("TD", 0.1)], [td.V[s] for s in "ABCDE"])
    np.testing.assert_allclose(res.final_values[("MC", 0.05)], [mc.V.get(s, 0.5) for s in "ABCDE"])
    true = np.arange(1, 6) / 6
    rms = np.sqrt(np.mean((np.array([td.V[s] for s in "ABCDE"]) - true) ** 2))
    assert res.rms[("TD", 0.1)][-1] == pytest.approx(rms)


def test_mc_vs_td_validation():
    with pytest.raises(ValueError, match=r"td_alphas\[1\] must be in \(0, 1\], got 0"):
        mc_vs_td_random_walk(td_alphas=(0.1, 0))
    with pytest.raises(ValueError, match=r"runs must be an int in \[1, inf\), got 0"):
        mc_vs_td_random_walk(runs=0)
    with pytest.raises(ValueError, match="must not both be empty"):
        mc_vs_td_random_walk((), ())
    with pytest.raises(ValueError, match="n_states must be odd"):
        mc_vs_td_random_walk(n_states=4)
