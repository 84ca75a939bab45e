"""The live plots of notebook 02 (rlnotes.demos.model_based): the numbers drawn (every slider of
every demo is swept in test_slider_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.demos import all_demos
from rlnotes.demos import model_based as demos


def test_registry():
    assert set(demos.DEMOS) == {"model_convergence_demo", "expected_age_demo"}
    assert "model_based.model_convergence_demo" in all_demos()


def test_model_convergence_demo_shows_the_counts():
    """After all 1000 episodes (seed 0): max |T_hat - T| = 0.013 and V_hat(C) = +6.31
    (true v^pi(C) = +6.53); with one episode the model is far off (error 0.900)."""
    lf = demos.model_convergence_demo()
    slider = lf.sliders["n"]
    slider.value = slider.max
    head = lf.figure.texts[0].get_text()
    assert head == "n = 1000 episodes: max |T̂ − T| = 0.013,  V̂(C) = +6.31 (true +6.53)"
    texts = [t.get_text() for t in lf.figure.axes[0].texts]
    assert "value (max); true $v^\\pi$: B +5.28, C +6.53, E +5.28" in texts
    slider.value = 1
    assert lf.figure.texts[0].get_text().startswith("n = 1 episode: max |T̂ − T| = 0.900")
    curve, mdp, V_true = demos.cross_grid_curve()
    assert V_true["B"] == pytest.approx(5.2778, abs=1e-4)
    # the bars show T_hat(s' | s, pi(s)): heights after 1 episode are the counted fractions
    bars = lf.figure.axes[1].patches
    C, east = curve.states.index("C"), curve.actions.index("east")
    D = curve.states.index("D")
    assert bars[2].get_height() == pytest.approx(curve.P_hat[0, C, east, D])


def test_expected_age_demo_shows_both_routes():
    """20 seeded ages (seed 0): both routes give 29.75; 5000 give 28.43 = the true 28.43."""
    lf = demos.expected_age_demo()
    assert "N = 20 samples: model based 29.75, model free 29.75" in lf.figure.texts[0].get_text()
    lf.sliders["N"].value = 5000
    head = lf.figure.texts[0].get_text()
    assert "model based 28.43, model free 28.43, true E[A] = 28.43" in head
    steps = lf.figure.axes[0].patches[0]
    assert np.sum(steps.get_data().values) == pytest.approx(1.0)
