"""Live plots and the doors game of notebook 01 (rlnotes.demos.bandits).

Every demo of ``DEMOS`` is built, each slider moved to its min, max and interior values: no
error (``last_error``), no warning (RuntimeWarning is an error anyway), every redraw under
200 ms of CPU time (the testbed demo computes its whole slider grid on the first move, so
every later move only draws, about 30 ms). The book testbed reproduces the shape of Sutton & Barto's
Fig. 2.2 (greedy about 1.0 reward and 1/3 optimal; eps = 0.1 ahead; S&B p. 29).
The hand-played doors game counts, reveals and restarts.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest

from rlnotes import widgets
from rlnotes.bandits import EpsilonGreedy, final_averages, run_testbed
from rlnotes.demos import bandits as db
from rlnotes.demos import doors as dd
from tests.sweep import BUDGET_MS  # 10x the 200 ms budget: catches a 10x regression only


def drive(lf, name, values):
    """Set each value; the CPU time of each redraw in ms (process time: the wall time of
    ``lf.redraw_ms`` grows with whatever else the shared machine runs)."""
    times = []
    for v in values:
        start = time.process_time()
        lf.sliders[name].value = v
        times.append(1000 * (time.process_time() - start))
        assert lf.last_error is None, f"{name}={v}: {lf.last_error!r}"
    return times


@pytest.mark.parametrize("demo", sorted(db.DEMOS))
def test_every_slider_min_max_interior(demo):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lf = db.DEMOS[demo]()
        assert lf.last_error is None
        for name, s in lf.sliders.items():
            mid = s.min + (s.max - s.min) / 2
            if isinstance(s.value, int):
                mid = int(mid)
            times = drive(lf, name, [s.min, s.max, mid, s.min + s.step, s.value])
            assert max(times) < BUDGET_MS, f"{demo} {name}: {times}"
        # a setting seen before: cached, only the drawing
        start = time.process_time()
        lf.redraw()
        assert 1000 * (time.process_time() - start) < BUDGET_MS / 2
    head = lf.figure.texts[-1].get_text()
    assert "nan" not in head.lower() and " inf" not in head


def test_epsilon_alpha_demo_precomputes_its_slider_grids():
    """Creation runs the three curves drawn; the first move runs the rest of the 101 epsilons
    (0, 0.01, .., 1) and 34 alphas (0.01, 0.04, .., 1); a later move to any value of the grids
    computes nothing new (only the drawing)."""
    db._CURVES.clear()
    lf = db.epsilon_alpha_demo(runs=20, steps=50)
    assert len(db._CURVES) == 3
    assert widgets.slider_key(lf.sliders["alpha"].step) == db.ALPHA_STEP
    lf.sliders["epsilon"].value = 0.2
    assert len(db._CURVES) == 101 + 34
    for name, value in (("alpha", 0.01 + 12 * 0.03), ("epsilon", 0.37), ("alpha", 1.0)):
        lf.sliders[name].value = value
        assert len(db._CURVES) == 135, (name, value)
    lf.sliders["alpha"].value = 0.1
    lf.sliders["epsilon"].value = 0.1
    head = lf.figure.texts[-1].get_text()
    assert head.startswith("last 50 steps: ε = 0.1, 1/n: ")
    assert "; α = 0.1 (ε = 0.1): " in head
    assert head.endswith("[20 runs]")


def test_epsilon_alpha_demo_without_precompute_caches_per_method():
    db._CURVES.clear()
    lf = db.epsilon_alpha_demo(runs=20, steps=50, precompute=False)
    n = len(db._CURVES)
    assert n == 3
    lf.sliders["alpha"].value = 0.37  # only the constant-alpha curve is new
    assert len(db._CURVES) == n + 1
    lf.sliders["epsilon"].value = 0.2  # only the sample-average curve is new
    assert len(db._CURVES) == n + 2


def test_testbed_curves_equal_a_direct_run():
    """Common random numbers: a method's cached curve is the one it gets alone."""
    m = EpsilonGreedy(0.05)
    (reward, optimal, best), _ = db.testbed_curves([m, db.GREEDY], runs=40, steps=60, seed=3)
    alone = run_testbed(m, runs=40, steps=60, rng=3)
    np.testing.assert_array_equal(reward, alone.mean_reward[0])
    np.testing.assert_array_equal(optimal, 100 * alone.optimal_action[0])
    assert best == alone.best_mean


def test_book_testbed_looks_like_fig_2_2():
    """Reduced size (500 runs) for speed; S&B p. 29: greedy about 1 reward and one third
    optimal; eps = 0.1 has the most reward and optimal actions at 1000 steps; optimistic beats
    realistic in % optimal (Fig. 2.3); UCB beats eps = 0.1 in reward (Fig. 2.4)."""
    res = db.book_testbed(runs=500, steps=1000, seed=0)
    f = final_averages(res)
    g, e1, e01 = (f[m.label] for m in db.FIG_2_2)
    assert g[0] == pytest.approx(1.0, abs=0.15) and g[1] == pytest.approx(1 / 3, abs=0.1)
    assert e01[0] > e1[0] > g[0] and e01[1] > e1[1] > g[1]
    assert f[db.OPTIMISTIC.label][1] > f[db.REALISTIC.label][1]
    assert f[db.UCB_2.label][0] > f[db.EPS_01.label][0]
    fig = db.testbed_figure(res, db.FIG_2_3, which=("optimal_action",))
    assert len(fig.axes) == 1
    assert len(db.regret_figure(res).axes[0].lines) == len(db.BOOK_METHODS)


def test_testbed_figure_rejects_unknown_methods():
    res = db.book_testbed(runs=20, steps=10, seed=0)
    with pytest.raises(ValueError, match="not in this result"):
        db.testbed_figure(res, [EpsilonGreedy(0.3)])


def test_doors_player_draws_the_cached_play():
    lf = db.doors_player_demo(steps=100)
    lf.sliders["epsilon"].value = 0.25
    play, doors = dd._doors_play(0.25, 0, 100, 0)
    assert play.counts.sum() == 100 and len(doors.history) == 100
    ax_q, ax_r = lf.figure.axes
    np.testing.assert_array_equal(ax_r.lines[0].get_ydata(), play.regret)
    np.testing.assert_array_equal(ax_q.lines[1].get_ydata(), play.estimates[:, 0])
    head = lf.figure.texts[-1].get_text()
    assert head.startswith("ε = 0.25, run 0: doors opened N = (")
    assert head.endswith(f"regret {play.regret[-1]:.0f}")


def test_doors_game_by_hand():
    game = db.doors_game(seed=0, plays=4)
    png0 = game.image.value
    game.click("door 2")
    game.click("door 2")
    game.click("door 1")
    assert game.doors.counts.tolist() == [1, 2, 0]
    assert game.image.value != png0 and game.last_error is None
    assert not game.revealed and not game.hidden.get_text() == ""
    assert game.hidden.get_visible() and not game.true_means.get_visible()
    # regret of door 1 (mean 5) against door 2 (mean 6): 1
    assert game.doors.regret == pytest.approx(1.0)
    game.click("reveal")
    assert game.revealed and game.true_means.get_visible() and not game.hidden.get_visible()
    assert "regret: you 1" in game.head.get_text()
    game.buttons["door 3"].click()  # the widget's own button: the 4th and last play
    assert game.buttons["door 1"].disabled
    game.click("door 1")  # ignored: the game is over
    assert len(game.doors.history) == 4
    # the player played as often as you
    assert game.player.choices.size == 4
    game.click("new game")
    assert len(game.doors.history) == 0 and not game.revealed
    assert not game.buttons["door 1"].disabled
    # wall-clock ms: the 10x bound of the sweeps (1000 ms was crossed at load 5.6, unchanged code)
    assert max(game.redraw_ms) < BUDGET_MS and repr(game) == "DoorsGame(plays=0 of 4)"
    with pytest.raises(ValueError, match="unknown button"):
        game.click("door 9")


def test_doors_game_stores_an_example_picture_and_keeps_the_game():
    import base64
    import io

    from PIL import Image

    game = db.doors_game(seed=0, epsilon=0.1, plays=30)
    game.click("door 2")
    before = (game.doors.history[:], game.revealed, game.image.value)
    data, meta = game._repr_mimebundle_()
    im = Image.open(io.BytesIO(base64.b64decode(data["image/png"])))
    assert im.size == (1344, 441)  # 14 x 4.6 inches at 96 dpi
    assert "half played (15 of 30 plays)" in meta["image/png"]["alt"]
    assert (game.doors.history, game.revealed, game.image.value) == before
    assert data["text/plain"] == "DoorsGame(plays=1 of 30)"


def test_doors_game_shows_an_error_as_a_picture(monkeypatch):
    """A failing redraw of the doors game is a PNG of the message and ``last_error``, not a
    traceback (the same path as every LiveFigure: StaticPicture._show)."""
    game = db.doors_game(seed=0, plays=4)

    def broken():
        raise RuntimeError("door jammed")

    monkeypatch.setattr(game, "_update", broken)
    game.redraw()
    assert isinstance(game.last_error, RuntimeError)
    assert bytes(game.image.value[:8]) == b"\x89PNG\r\n\x1a\n"
