"""The live plots of notebook 04 (rlnotes.demos.td_learning): the numbers drawn (every slider of
every demo is swept in test_slider_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.demos import all_demos
from rlnotes.demos import td_learning as demos


def test_registry():
    assert set(demos.DEMOS) == {"ema", "td_gridworld", "mc_vs_td"}
    assert "td_learning.mc_vs_td" in all_demos()


def test_ema_demo_weights_sum_to_one():
    """alpha = 1/2, 20 bars: the bars sum to 1 - 2^-20 = 1.000 (3 decimals) and the residual
    2^-20 is 0.000; alpha = 0.05: 1 - 0.95^20 = 0.642, residual 0.358."""
    lf = demos.ema_demo()
    ax_w = lf.figure.axes[0]
    lf.sliders["alpha"].value = 0.5
    assert [p.get_height() for p in ax_w.patches[:3]] == [0.5, 0.25, 0.125]
    note = next(t for t in ax_w.texts if "sum of these" in t.get_text()).get_text()
    assert "= 1.000" in note and "x̄0 = 0.000" in note
    lf.sliders["alpha"].value = 0.05
    note = next(t for t in ax_w.texts if "sum of these" in t.get_text()).get_text()
    assert "sum of these 20 = 0.642" in note and "= 0.358" in note and note.endswith("= 1.000")


def below(ax):
    """The text under a grid (an Axes text at y < 0)."""
    (text,) = [t for t in ax.texts if t.get_position()[1] < 0]
    return text.get_text()


def test_gridworld_exact_values_are_russell_norvig():
    """gamma = 1: exact v_pi of the optimal policy is R&N Fig. 17.3 (0.812 0.868 0.918 /
    0.762 0.660 / 0.705 0.655 0.611 0.388), written in brackets under each TD value; the
    right panel marks the RMS error after the chosen number of episodes (TD is within 0.1 of
    v_pi after all 500); before any episode V = 0 and the error is the RMS of v_pi."""
    lf = demos.td_gridworld_demo(gamma=1.0, episodes=500)
    ax_v, ax_e = lf.figure.axes[0], lf.figure.axes[1]
    brackets = {t.get_text().split("\n")[-1] for t in ax_v.texts if "\n" in t.get_text()}
    expected = {"(+0.81)", "(+0.87)", "(+0.92)", "(+0.76)", "(+0.66)", "(+0.71)", "(+0.61)"}
    assert expected | {"(+0.39)", "(+1.00)", "(-1.00)"} <= brackets
    values, exact, rms = demos.gridworld_td(1.0)
    env, _, episodes = demos.gridworld_setup()
    assert values.shape == (501, env.mdp.n_states) and len(episodes) == 500
    assert exact[env.mdp.index((1, 1))] == pytest.approx(0.705, abs=5e-4)
    grid = [i for i, s in enumerate(env.mdp.states) if s != "x"]
    assert rms[-1] == pytest.approx(np.sqrt(np.mean((values[-1, grid] - exact[grid]) ** 2)))
    assert rms[-1] < 0.1
    note = next(t for t in ax_e.texts if t.get_text().startswith("after"))
    assert note.get_text() == f"after 500 episodes: {rms[-1]:.3f}"
    assert below(ax_v) == "γ = 1.00, after 500 episodes"
    lf.sliders["episodes"].value = 0
    assert rms[0] == pytest.approx(np.sqrt(np.mean(exact[grid] ** 2)))
    assert note.get_text() == f"after 0 episodes: {rms[0]:.3f}"
    lf.sliders["gamma"].value = 0.0  # gamma = 0: v_pi = expected immediate reward
    brackets = {t.get_text().split("\n")[-1] for t in ax_v.texts if "\n" in t.get_text()}
    assert {"(-0.04)", "(+1.00)", "(-1.00)"} == brackets
    assert below(ax_v) == "γ = 0.00, after 0 episodes"
    # the policy arrows are redrawn over the (blitted) cells
    assert all(p.get_animated() for p in ax_v.patches if p.get_visible())


def test_random_walk_curves_match_mc_vs_td_random_walk():
    """The slider grid's curves equal a direct call for the same alpha (the same walks for
    every alpha): S&B Fig. 6.2 setup, 100 runs x 100 episodes, V0 = 0.5, initial RMS
    sqrt(mean((0.5 - i/6)^2)) = 0.236."""
    from rlnotes.td import mc_vs_td_random_walk

    x, td = demos.random_walk_rms("TD", 0.1)
    _, mc = demos.random_walk_rms("MC", 0.02)
    direct = mc_vs_td_random_walk((0.1,), (0.02,), rng=0)
    np.testing.assert_allclose(td, direct.rms[("TD", 0.1)])
    np.testing.assert_allclose(mc, direct.rms[("MC", 0.02)])
    assert td[0] == pytest.approx(np.sqrt(np.mean((0.5 - np.arange(1, 6) / 6) ** 2)))
    assert td[-1] < mc[-1] < td[0]  # TD(0.1) ends below MC(0.02) after 100 episodes (book)
    # an alpha off the grid is computed alone, on the same walks
    _, td_off = demos.random_walk_rms("TD", 0.105)
    assert td_off[0] == pytest.approx(td[0]) and td_off.shape == td.shape
    with pytest.raises(ValueError, match="method"):
        demos.random_walk_rms("SARSA", 0.1)


def test_mc_vs_td_demo_legend_and_off_plot_note():
    lf = demos.mc_vs_td_demo()
    ax_v, ax_e = lf.figure.axes[:2]
    _, td = demos.random_walk_rms("TD", 0.1)
    labels = [t.get_text() for t in ax_e.get_legend().get_texts()]
    assert labels[0] == f"TD(0), α = 0.10: {td[-1]:.3f}"
    note = next(t for t in ax_e.texts if t.get_text() == "" or "above" in t.get_text())
    assert note.get_text() == ""
    lf.sliders["mc_alpha"].value = 1.0  # MC with alpha = 1 copies the last return: off scale
    assert note.get_text().startswith("above the plot:\nMC up to")
    # the left panel: one TD run's values after 0 and 100 episodes
    vals = demos.random_walk_td(0.1)
    assert vals.shape == (101, 5) and vals[0].tolist() == [0.5] * 5
    np.testing.assert_allclose(ax_v.lines[3].get_ydata(), vals[100])


def test_grid_text_is_the_slides_layout():
    """Top row first, walls '#', missing cells '-': the exact 4x3 values of R&N Fig. 17.3."""
    from rlnotes.mdp import policy_evaluation

    env, policy, _ = demos.gridworld_setup()
    exact = policy_evaluation(env.mdp, policy, 1.0, method="exact").table()
    assert demos.grid_text(env, exact).splitlines() == [
        "+0.812  +0.868  +0.918  +1.000",
        "+0.762    #     +0.660  -1.000",
        "+0.705  +0.655  +0.611  +0.388",
    ]
    assert demos.grid_text(env, {(1, 1): -0.0}, fmt="{:+.1f}").splitlines()[2] == (
        "+0.0   -     -     -  "
    )


def test_gamma_slider_uses_the_twin_and_an_off_grid_gamma_runs_alone():
    """On the slider's grid the values are the fast twin's row (tests/test_fast_td.py proves it
    equal to td0_episode_values); off the grid the readable function runs alone."""
    from rlnotes.td import td0_episode_values

    env, _, episodes = demos.gridworld_setup()
    values, _, _ = demos.gridworld_td(0.37)
    assert np.array_equal(values, demos._td_gamma_line(0.1, 500, 0)[37], equal_nan=True)
    values, _, _ = demos.gridworld_td(0.375)  # off the grid: computed alone
    alone = td0_episode_values(episodes, 0.1, 0.375, env.mdp.states)[1]
    assert np.array_equal(values, alone, equal_nan=True)


def test_gridworld_arrows_keep_clear_of_the_two_line_labels():
    """04's TD gridworld writes two lines a cell ("+0.75" over "(+0.81)"): every policy arrow,
    drawn at the cell's edge, must not overlap a label in the drawn figure (pixels). Before the
    sideways arrows started 0.33 of a cell out, the east arrows touched "(+0.81)"."""
    lf = demos.td_gridworld_demo()
    ax = lf.figure.axes[0]
    renderer = lf.figure.canvas.get_renderer()
    labels = [t.get_window_extent(renderer) for t in ax.texts if "\n(" in t.get_text()]
    arrows = [p for p in ax.patches if type(p).__name__ == "FancyArrow" and p.get_visible()]
    assert len(labels) == 11 and len(arrows) == 9  # 11 states, 9 of them not exits
    for arrow in arrows:
        box = arrow.get_window_extent(renderer)
        gaps = [max(box.x0 - t.x1, t.x0 - box.x1, box.y0 - t.y1, t.y0 - box.y1) for t in labels]
        assert min(gaps) >= 2, f"an arrow at {box} is {min(gaps):.1f} px from a label"
