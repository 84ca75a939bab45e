"""The live plots of notebook 03 (rlnotes.demos.direct_evaluation): the numbers drawn are the
learners' numbers (every slider of every demo is swept in test_slider_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.demos import all_demos
from rlnotes.demos import direct_evaluation as demos
from rlnotes.envs import aima_4x3
from rlnotes.mc import mc_curves, mc_evaluate
from rlnotes.mdp import value_iteration


def test_registry():
    assert set(demos.DEMOS) == {"mc_convergence_demo", "constant_alpha_demo"}
    assert "direct_evaluation.mc_convergence_demo" in all_demos()


def test_slides_policy_is_russell_norvig_optimal():
    """Deck 000 "Direct evaluation from episodes": the input policy (row 3 east, (1, 2) and
    (3, 2) north, (1, 1) north, the rest of row 1 west) is AIMA Fig. 17.2, the optimal policy
    of the 4x3 world with -0.04 per move (value iteration, gamma = 1)."""
    vi = value_iteration(aima_4x3().mdp, 1.0)
    best = {s: acts for s, acts in vi.ties.items() if s != "x"}
    assert best == {s: (a,) for s, a in demos.RN_POLICY.items()}  # one best action, no ties


def test_exact_values_are_aima_fig_17_3():
    """Policy evaluation of that optimal policy, gamma = 1: AIMA Fig. 17.3 utilities."""
    v = demos.exact_values(1.0)
    fig_17_3 = {(1, 3): 0.812, (2, 3): 0.868, (3, 3): 0.918, (1, 2): 0.762, (3, 2): 0.660,
                (1, 1): 0.705, (2, 1): 0.655, (3, 1): 0.611, (4, 1): 0.388}  # fmt: skip
    for s, u in fig_17_3.items():
        assert v[s] == pytest.approx(u, abs=5e-4)
    assert v[(4, 3)] == 1.0 and v[(4, 2)] == -1.0


def test_estimate_axis_holds_every_gamma():
    """The right panel's fixed y range holds the tracked estimates and v^pi for every gamma on
    the slider (a move never rescales it)."""
    lo, hi = demos.estimate_ylim()
    env, _, _ = demos.sampled_episodes()
    cols = [env.mdp.index(s) for s in demos.TRACKED]
    for g in np.linspace(0, 1, 101):
        for fv in (True, False):
            V = demos._curves(round(g, 2), fv, None, demos.N_EPISODES, 0).V[:, cols]
            assert lo <= np.nanmin(V) and np.nanmax(V) <= hi
    assert lo < -0.04 and hi > demos.exact_values(1.0)[(3, 2)]


def below(texts: dict, x: int, y: int) -> str:
    """The two small lines under cell (x, y)'s number: ``v^pi`` and ``N``, two spaces apart."""
    return f"{texts[(x, y - 0.2)]}  {texts[(x, y - 0.44)]}"


def test_convergence_demo_draws_the_learners_numbers():
    """After M = 500 seeded episodes, gamma = 1: the cell (1, 1) shows the first-visit average
    of its 500 returns (+0.72) and below it v^pi(1, 1) = +0.71 (AIMA) and N = 500; (3, 1) is
    never reached from (1, 1) under this policy: "–" and N = 0. Every-visit: N(1, 1) = 638 > M."""
    lf = demos.mc_convergence_demo()
    lf.sliders["episodes"].value = 500
    ax = lf.figure.axes[0]
    _, episodes, _ = demos.sampled_episodes()
    res = mc_evaluate(episodes, 1.0)
    texts = {t.get_position(): t.get_text() for t in ax.texts}
    assert texts[(1, 1.17)] == f"{res.V[(1, 1)]:+.2f}" == "+0.72"
    assert below(texts, 1, 1) == "vπ +0.71  N 500"
    assert texts[(3, 1.17)] == "–" and below(texts, 3, 1) == "vπ +0.61  N 0"
    assert ax.get_title() == "first-visit MC after M = 500"
    lf.sliders["visits"].value = "every-visit"
    texts = {t.get_position(): t.get_text() for t in ax.texts}
    every = mc_evaluate(episodes, 1.0, first_visit=False)
    assert below(texts, 1, 1) == f"vπ +0.71  N {every.N[(1, 1)]}" == "vπ +0.71  N 638"
    lf.sliders["gamma"].value = 0.0  # gamma = 0: G = R_{t+1}, exact after one return
    texts = {t.get_position(): t.get_text() for t in ax.texts}
    assert texts[(1, 1.17)] == "-0.04" and below(texts, 1, 1).startswith("vπ -0.04")
    v11 = lf.figure.axes[1].lines[0].get_ydata()  # V(1, 1) after every episode: R = -0.04
    assert np.allclose(v11, -0.04) and len(v11) == demos.N_EPISODES


def test_constant_alpha_demo_curves():
    """alpha = 1 keeps only the last return: the constant-alpha curve is V(1, 1)'s newest
    first-visit return; the sample-average curve is the running mean (deck 001)."""
    lf = demos.constant_alpha_demo(alpha=0.5)
    lf.sliders["alpha"].value = 1.0
    ax = lf.figure.axes[0]
    avg, const = ax.lines[0].get_ydata(), ax.lines[1].get_ydata()
    _, episodes, _ = demos.sampled_episodes()
    j = aima_4x3().mdp.index((1, 1))
    first_returns = mc_curves(episodes[:5], 1.0, states=aima_4x3().mdp.states, alpha=1.0)
    assert np.allclose(const[:5], first_returns.V[:, j])
    assert avg[-1] == pytest.approx(mc_evaluate(episodes, 1.0).V[(1, 1)])
    assert any(t.get_text() == "α = 1.00" for t in ax.texts)
    lo, hi = ax.get_ylim()
    assert lo <= np.nanmin(const) and np.nanmax(const) <= hi


def test_policy_figure_labels_the_exits():
    view = demos.policy_figure()
    assert sorted(t.get_text() for t in view.ax.texts) == ["+1", "-1"]  # AIMA Fig. 17.1
    assert [t.get_position() for t in view.ax.texts if t.get_text() == "+1"] == [(4, 2.7)]


def test_first_every_figure_shows_where_they_differ():
    from rlnotes.mc import mc_evaluate

    # trial 1 of the slides (gamma = 1, -0.04 a step) visits (1, 2) and (1, 3) twice:
    # returns of (1, 2) 0.76 and 0.84 (first-visit 0.76, every-visit 0.80),
    # of (1, 3) 0.80 and 0.88 (first-visit 0.80, every-visit 0.84)
    trials = (
        "(1,1), north, (1,2), -0.04\n(1,2), north, (1,3), -0.04\n(1,3), south, (1,2), -0.04\n"
        "(1,2), north, (1,3), -0.04\n(1,3), east, (2,3), -0.04\n(2,3), east, (3,3), -0.04\n"
        "(3,3), east, (4,3), -0.04\n(4,3), exit, x, +1"
    )
    first = mc_evaluate(trials, 1.0, first_visit=True)
    every = mc_evaluate(trials, 1.0, first_visit=False)
    fig = demos.first_every_figure(first, every)
    left, right = fig.axes[:2]
    assert len(left.patches) == len(right.patches) == 2  # (1, 2) and (1, 3) outlined
    deltas = sorted(t.get_text() for t in right.texts if t.get_text().startswith("Δ"))
    assert deltas == ["Δ +0.04", "Δ +0.04"]
