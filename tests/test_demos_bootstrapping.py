"""The live plots of notebook 07 (rlnotes.demos.bootstrapping): every slider to its extremes
and a few interior values, no error, no warning, no NaN/inf handed to a plot, redraws fast.

Numbers in the figures come from rlnotes.approx (tested in tests/test_approx.py); here we check
the wiring: what each panel shows for a slider value.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rlnotes.demos import all_demos, bootstrapping
from tests.sweep import BUDGET_MS

pytestmark = pytest.mark.filterwarnings("error")

SWEEP = {
    "fitted_value_iteration": {"k": [0, 200, 1, 16, 20, 193, 194, 195, 100]},
    "tsitsiklis_van_roy": {
        "gamma": [0.0, 1.0, 0.01, 0.83, 0.84, 0.9],
        "epsilon": [0.0, 1.0, 0.25, 0.24, 0.5, 0.1],
    },
    "baird": {"alpha": [0.01, 1.0, 0.02, 0.1, 0.5, 0.99]},
}


@pytest.fixture(scope="module")
def built():
    return {name: factory() for name, factory in bootstrapping.DEMOS.items()}


def finite_plot_data(lf) -> None:
    """Every line and mesh of the figure holds finite numbers only."""
    for ax in lf.figure.axes:
        for line in ax.lines:
            for data in (line.get_xdata(), line.get_ydata()):
                assert np.all(np.isfinite(np.asarray(data, dtype=float))), line.get_label()
        for coll in ax.collections:
            arr = coll.get_array()
            if arr is not None:
                assert np.all(np.isfinite(np.asarray(arr, dtype=float)))


def test_registry_is_found_by_all_demos():
    found = {k for k in all_demos() if k.startswith("bootstrapping.")}
    assert found == {f"bootstrapping.{k}" for k in bootstrapping.DEMOS}


@pytest.mark.parametrize("name", list(SWEEP))
def test_every_slider_min_max_and_inside(built, name):
    lf = built[name]
    assert set(lf.sliders) == set(SWEEP[name])
    for slider, values in SWEEP[name].items():
        s = lf.sliders[slider]
        assert s.min == min(values) or slider == "k" and s.min == 0
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for v in values:
                s.value = v
                assert lf.last_error is None, f"{name} {slider}={v}: {lf.last_error!r}"
                finite_plot_data(lf)
    times = sorted(lf.redraw_ms[1:])
    assert times and max(times) < BUDGET_MS, times  # a 10x regression, never a busy machine


def title(ax) -> str:
    return ax.get_title()


def test_fvi_panels_follow_the_sweep():
    """Sweep 16: the quadratic's closest approach (13.9, measured in test_approx), tabular not
    yet done (states 17..20 moves away still at 16, 4 off); from sweep 194 on the quadratic
    panel says it diverged and keeps showing its last finite sweep. (A fresh figure: one whose
    PNG cache holds a setting shows it without drawing, so its artists may show another.)"""
    lf = bootstrapping.fvi_demo()
    ax_tab, ax_quad, ax_sc, ax_err = lf.figure.axes[:4]
    lf.sliders["k"].value = 16
    assert title(ax_quad).startswith("quadratic, sweep 16: max|Vₖ − V*| = 13.9\n")
    assert title(ax_tab).startswith("tabular, sweep 16: max|Vₖ − V*| = 4\n")
    lf.sliders["k"].value = 20
    assert "tabular, sweep 20: max|Vₖ − V*| = 0\nVₖ in [1, 20]; 0 greedy" in title(ax_tab)
    lf.sliders["k"].value = 200
    assert title(ax_quad) == (
        "quadratic: diverged at sweep 194\nmax|Vₖ − V*| = 1.08e6 (max|V| > 1e6)"
    )
    mesh = ax_quad.collections[0].get_array()
    assert np.all(np.isfinite(mesh)) and mesh.min() < -1e6
    # the moving error marker sits on the last finite sweep
    mdp, tab, quad = bootstrapping.fvi_runs(11, 1.0, 200)
    x, y = ax_err.lines[3].get_data()
    assert (x[0], y[0]) == (194, quad.errors[194])


def test_tvr_titles_give_the_factor():
    """(6 - 4 eps)/5 * gamma: gamma 0.9 -> 1.08 (diverges), 0.8 -> 0.96; eps = 0.5 -> 5/4.
    (A fresh figure, as in test_fvi_panels_follow_the_sweep.)"""
    lf = bootstrapping.tvr_demo()
    ax_w, ax_f = lf.figure.axes[:2]
    lf.sliders["epsilon"].value = 0.0
    lf.sliders["gamma"].value = 0.9
    assert title(ax_w).startswith("wₖ₊₁ = 1.08 · wₖ")
    assert title(ax_f) == "factor 1.080: diverges"
    lf.sliders["gamma"].value = 1.0
    assert "diverged at iteration 76" in [t.get_text() for t in ax_w.texts]  # 1.2^76 > 1e6
    lf.sliders["gamma"].value = 0.8
    assert title(ax_f) == "factor 0.960: converges to 0"
    lf.sliders["epsilon"].value = 0.5
    assert any("1.250 > 1" in t.get_text() for t in ax_f.texts)
    lf.sliders["gamma"].value = 0.0
    assert any("w₁ = w₂" in t.get_text() for t in ax_w.texts)


def test_baird_labels(built):
    """alpha = 0.01: DP passes 1e6 at sweep 4190, TD (seed 0) at step 4752; on-policy DP
    stays bounded (numbers of rlnotes.baird.baird's docstring)."""
    lf = built["baird"]
    ax = lf.figure.axes[0]
    lf.sliders["alpha"].value = 0.01
    texts = [t.get_text() for t in ax.texts]
    assert "off-policy TD(0): diverged at iteration 4752" in texts
    assert "off-policy DP: diverged at iteration 4190" in texts
    assert "on-policy DP: bounded, ||w₅₀₀₀|| = 8.68" in texts
    assert title(ax).endswith("1.0024")


def test_fvi_outcome_phrases():
    """The notebook's table words: measured runs of tests/test_approx.py (quadratic diverges at
    194 with gamma = 1 and settles 0.67 off with gamma = 0.9; the table converges)."""
    mdp, tab, quad = bootstrapping.fvi_runs(11, 1.0, 200)
    assert bootstrapping.fvi_outcome(quad) == "DIVERGED at sweep 194"
    assert bootstrapping.fvi_outcome(tab) == "converged, error 0"
    from rlnotes import approx

    q9 = approx.fitted_value_iteration(mdp, approx.polynomial_features(mdp, 2), 0.9, 250)
    assert bootstrapping.fvi_outcome(q9) == "converged, error 0.67"
    lin = approx.fitted_value_iteration(mdp, approx.polynomial_features(mdp, 1), 1.0, 250)
    assert bootstrapping.fvi_outcome(lin) == "still moving, error 0.00016"
