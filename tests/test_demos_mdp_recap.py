"""The live plots and printed tables of notebook 00 (rlnotes.demos.mdp_recap).

Numbers checked:
- 4x3 world, gamma = 1, living reward -0.04, noise 0.2: Russell & Norvig (AIMA 3rd ed.)
  Fig. 17.3, 0.812 0.868 0.918 / 0.762 0.660 / 0.705 0.655 0.611 0.388.
- BookGrid, gamma = 0.9, noise 0.2: Berkeley CS188 gridworld, V_2(3, 3) = 0.8 * 0.9 * 1 = 0.72,
  and V* = 0.64 0.74 0.85 1.00 / 0.57 0.57 -1.00 / 0.49 0.43 0.48 0.28.
- Swamp, policy iteration's Iter: 0 (north everywhere) at gamma = 0.97: (1, 3) steps into the
  top wall for ever, cost 1 / (1 - 0.97) = 33.33 (hand-derived). Finite horizon: with t = 1 step
  to go every state but the goal costs 1; a swamp cell costs t (one per step, trapped).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rlnotes import plots
from rlnotes.demos import all_demos
from rlnotes.demos import mdp_recap as demos
from rlnotes.envs import aima_4x3, book_grid, swamp
from rlnotes.mdp import value_iteration
from tests.sweep import BUDGET_MS, time_redraws


def slider_values(slider) -> list:
    """min, max and a few interior values of a slider, ending at its start value."""
    lo, hi, start = slider.min, slider.max, slider.value
    if isinstance(start, int):
        inner = sorted({lo + (hi - lo) // 3, lo + 2 * (hi - lo) // 3, lo + 1})
    else:
        inner = [round(lo + f * (hi - lo), 2) for f in (0.05, 0.5, 0.9, 0.99)]
    return [lo, hi, *inner, hi, lo, start]


def texts(lf) -> list[str]:
    return [t.get_text() for t in lf.figure.axes[0].texts if t.get_visible()]


@pytest.mark.parametrize("name", sorted(demos.DEMOS))
def test_every_slider_at_its_extremes(name):
    """Every demo: each slider to min, max and inside; no error, no warning, and no redraw
    slower than tests.sweep.BUDGET_MS (10x the 200 ms budget: only a 10x regression fails;
    the latency itself is measured by make bench-widgets)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lf = demos.DEMOS[name]()
        for sname, slider in lf.sliders.items():
            times = time_redraws(lf, sname, slider_values(slider))
            assert lf.last_error is None, f"{name}.{sname}: {lf.last_error!r}"
            assert max(times) < BUDGET_MS, f"{name}.{sname}: redraw took {max(times):.0f} ms"
        for g, n in ((0.0, 0.0), (1.0, 1.0), (0.0, 1.0), (1.0, 0.0)):  # both at their extremes
            lf.sliders["gamma"].value, lf.sliders["noise"].value = g, n
            assert lf.last_error is None, f"{name} gamma={g} noise={n}: {lf.last_error!r}"
    assert bytes(lf.image.value).startswith(b"\x89PNG")


def test_registered_for_the_sweep_tests():
    found = {k for k in all_demos() if k.startswith("mdp_recap.")}
    assert found == {f"mdp_recap.{k}" for k in demos.DEMOS}


def test_value_iteration_demo_shows_fig_17_3():
    lf = demos.value_iteration_demo()
    # opens after 5 sweeps: something to see in the stored picture (issue #13)
    assert lf.values == {"k": 5, "gamma": 1.0, "noise": 0.2}
    assert len(set(texts(lf))) > 5
    lf.sliders["k"].value = 0
    assert set(texts(lf)) == {"0.00"}  # V_0 = 0
    lf.sliders["k"].value = 50  # converged after 41 sweeps
    shown = texts(lf)
    for v in (
        "0.81",
        "0.87",
        "0.92",
        "1.00",
        "0.76",
        "0.66",
        "-1.00",
        "0.71",
        "0.66",
        "0.61",
        "0.39",
    ):
        assert v in shown
    assert "converged after 41 sweeps" in lf.figure.axes[0].get_title()


def test_value_iteration_demo_book_grid_second_sweep():
    lf = demos.value_iteration_demo("book_grid", k=2)
    assert lf.sliders["gamma"].value == 0.9
    assert "0.72" in texts(lf)  # V_2(3, 3) = 0.8 * 0.9 * 1


def test_q_value_iteration_demo_bold_best_action():
    lf = demos.q_value_iteration_demo(k=50)
    view = plots._grid._GRIDS[lf.figure.axes[0]]
    best = {key for key, t in view.texts.items() if t.get_fontweight() == "bold"}
    assert ((3, 3), "east") in best and ((1, 1), "north") in best  # R&N Fig. 17.2 policy
    assert view.texts[((3, 3), "east")].get_text() == "0.92"  # Q*((3,3), east) = V*(3, 3)


def test_policy_iteration_demo_iter_0_and_gamma_one():
    lf = demos.policy_iteration_demo()
    assert lf.values == {"iteration": 0, "gamma": 0.97, "noise": 0.2}
    assert "33.3" in texts(lf)  # 1 / (1 - 0.97): bumping into the top wall for ever
    assert "Iter: 0" in lf.figure.axes[0].get_title()
    lf.sliders["iteration"].value = 6
    assert "done at Iter: 3" in lf.figure.axes[0].get_title()
    lf.sliders["gamma"].value = 1.0
    assert lf.last_error is None
    assert len(texts(lf)) == 1  # numbers and corner names hidden: only the message
    assert texts(lf)[0].startswith("γ = 1: the swamp costs 1 per step")
    lf.sliders["gamma"].value = 0.5
    assert len(texts(lf)) > 1 and not any(t.startswith("γ = 1") for t in texts(lf))


def test_finite_horizon_demo():
    lf = demos.finite_horizon_demo(t=1)
    shown = texts(lf)
    assert shown.count("1.0") == 14 and "0.0" in shown  # 14 non-goal cells cost 1, goal 0
    lf.sliders["t"].value = 30
    assert texts(lf).count("30.0") == 3  # the three swamp cells: trapped, 1 per step
    assert "start cost" in lf.figure.axes[0].get_title()


def test_value_grid_text_fig_17_3():
    env = aima_4x3()
    res = value_iteration(env.mdp, 1.0)
    assert demos.value_grid_text(env, res.V) == (
        "         x=1     x=2     x=3     x=4\n"
        "y=3    0.812   0.868   0.918   1.000\n"
        "y=2    0.762    ####   0.660  -1.000\n"
        "y=1    0.705   0.655   0.611   0.388"
    )
    assert demos.policy_grid_text(env, res.policy).splitlines()[1:] == [  # R&N Fig. 17.2
        "y=3     east    east    east    exit",
        "y=2    north    ####   north    exit",
        "y=1    north    west    west    west",
    ]
    ties = demos.policy_grid_text(env, {(1, 1): ("north", "east")})
    assert ties.splitlines()[3].split()[1] == "N/E"


def test_book_grid_text_cs188():
    env = book_grid()
    res = value_iteration(env.mdp, 0.9)
    lines = demos.value_grid_text(env, res.V, fmt="{:.2f}").splitlines()
    assert lines[1].split() == ["y=3", "0.64", "0.74", "0.85", "1.00"]
    assert lines[2].split() == ["y=2", "0.57", "####", "0.57", "-1.00"]
    assert lines[3].split() == ["y=1", "0.49", "0.43", "0.48", "0.28"]


def test_swamp_text_names_goal_and_swamp():
    env = swamp()
    text = demos.policy_grid_text(env, {})
    assert text.splitlines()[2].split()[-1] == "goal"
    assert text.splitlines()[3].split()[2:5] == ["swamp"] * 3
    costs = demos.value_grid_text(env, np.zeros(env.mdp.n_states), fmt="{:.1f}")
    assert "-0.0" not in costs


def test_layout_text():
    assert demos.layout_grid_text(swamp()).splitlines()[1:] == [
        "y=3        .       .       .       .       .",
        "y=2    start       .       .       .    goal",
        "y=1        .   swamp   swamp   swamp       .",
    ]
    assert demos.layout_grid_text(aima_4x3()).splitlines()[1].split() == [
        "y=3",
        ".",
        ".",
        ".",
        "+1",
    ]


def test_bad_world_and_noise():
    with pytest.raises(ValueError, match="world must be one of"):
        demos.value_iteration_demo("nowhere")
    with pytest.raises(ValueError, match="noise must be in"):
        demos.grid_world("aima_4x3", 1.5)
