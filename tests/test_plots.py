"""Tests of rlnotes.plots: the numbers drawn, arrow directions, colours, labels.

Values of the 4x3 world are Russell & Norvig's (AIMA 3rd ed., Fig. 17.3: gamma = 1, living
reward -0.04, noise 0.2): U(1,1) = 0.705, U(4,1) = 0.388, U(3,3) = 0.918 ...; the cross example's
values (-10 A, +8 B, +4 C, +10 D, -2 E) are deck 000's direct-evaluation answer (slide 19).
"""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrow
from PIL import Image

from rlnotes import plots
from rlnotes.plots import new_figure

AIMA_V = {
    (1, 3): 0.812, (2, 3): 0.868, (3, 3): 0.918, (4, 3): 1.0,
    (1, 2): 0.762, (3, 2): 0.660, (4, 2): -1.0,
    (1, 1): 0.705, (2, 1): 0.655, (3, 1): 0.611, (4, 1): 0.388,
    "x": 0.0,
}  # fmt: skip
AIMA_PI = {
    (1, 3): ("east",), (2, 3): ("east",), (3, 3): ("east",), (4, 3): ("exit",),
    (1, 2): ("north",), (3, 2): ("north",), (4, 2): ("exit",),
    (1, 1): ("north",), (2, 1): ("west",), (3, 1): ("west",), (4, 1): ("west",),
    "x": (),
}  # fmt: skip
WALLS = [(2, 2)]


def texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts]


def cell_colors(view) -> np.ndarray:
    view.cells.update_scalarmappable()  # what a draw would paint
    return view.cells.get_facecolor()


def visible_marks(view) -> dict:
    return {key: m for key, m in view.marks.items() if m.get_visible()}


# ------------------------------------------------------------------------------ grid_values
def test_grid_values_writes_every_value_and_skips_the_end_state():
    view = plots.grid_values(None, AIMA_V, walls=WALLS)
    got = texts(view.ax)
    assert len(got) == 11  # 12 cells - 1 wall; "x" is not drawn
    assert got == [
        "+0.81", "+0.87", "+0.92", "+1.00",
        "+0.76", "+0.66", "-1.00",
        "+0.70", "+0.66", "+0.61", "+0.39",
    ]  # fmt: skip
    assert view.texts[(1, 1)].get_text() == "+0.70"  # 0.705 is 0.70499.. in binary
    assert view.texts[(4, 2)].get_position() == (4, 2)
    assert view.ax.get_xlim() == (0.5, 4.5) and view.ax.get_ylim() == (0.5, 3.5)
    assert [t.get_text() for t in view.ax.get_xticklabels()] == ["1", "2", "3", "4"]


def test_grid_values_format_and_zero_sign():
    view = plots.grid_values(None, {(1, 1): 0.5, (2, 1): -0.0, (3, 1): -2.25}, fmt="{:+.2f}")
    assert texts(view.ax) == ["+0.50", "+0.00", "-2.25"]


def test_walls_are_dark_grey_and_cells_match_values():
    view = plots.grid_values(None, AIMA_V, walls=WALLS)
    wall_rgba = view.walls.get_facecolor()[0]
    assert np.allclose(wall_rgba[:3], matplotlib.colors.to_rgb(plots.WALL_COLOR))
    assert len(view.cells.get_paths()) == 11


def test_colours_centred_at_zero_blue_good_red_bad():
    view = plots.grid_values(None, {(1, 1): 1.0, (2, 1): 0.0, (3, 1): -1.0}, colorbar=False)
    rgba = cell_colors(view)
    plus, zero, minus = rgba[0], rgba[1], rgba[2]
    assert plus[2] > plus[0]  # +1 blue
    assert minus[0] > minus[2]  # -1 red
    assert np.all(zero[:3] > 0.9)  # 0 white-ish
    # text contrast: white on the dark ends, black on the light middle
    assert [view.texts[c].get_color() for c in [(1, 1), (2, 1), (3, 1)]] == [
        "white",
        "black",
        "white",
    ]


def test_value_colourbar_label_and_cost_label():
    values = plots.grid_values(None, AIMA_V, walls=WALLS)
    assert values.colorbar.ax.get_ylabel() == "value (max)"
    costs = {s: 30 * abs(v) for s, v in AIMA_V.items()}
    cost = plots.grid_values(None, costs, walls=WALLS, cost=True, fmt="{:.1f}")
    assert cost.colorbar.ax.get_ylabel() == "cost (min)"
    assert cost.texts[(4, 3)].get_text() == "30.0"
    # costs: the bar spans only [0, 30] (0 white, 30 dark red), low cost is the good (blue) end
    assert cost.cells.norm.vmin == 0.0 and cost.cells.norm.vmax == 30.0
    high = cell_colors(cost)[cost.keys.index((4, 3))]
    assert high[0] > 0.35 and high[0] > 2 * high[2]


def test_fixed_limits_and_missing_values():
    view = plots.grid_values(
        None, {(1, 1): 0.25, (2, 1): float("nan")}, cells=[(3, 1)], vmin=-1, vmax=1
    )
    assert (view.cells.norm.vmin, view.cells.norm.vmax) == (-1.0, 1.0)
    assert texts(view.ax) == ["+0.25", "–", "–"]  # NaN and a listed cell without value


def test_update_changes_numbers_in_place():
    view = plots.grid_values(None, AIMA_V, walls=WALLS, vmin=-1, vmax=1)
    n_artists = len(view.ax.get_children())
    changed = view.update({**AIMA_V, (1, 1): -0.5}, title="k = 3")
    assert view.texts[(1, 1)].get_text() == "-0.50"
    assert view.ax.get_title() == "k = 3"
    assert view.cells in changed and view.ax.title in changed
    assert view.colorbar.ax not in changed  # fixed limits: the colour bar stays
    assert len(view.ax.get_children()) == n_artists


def test_update_with_auto_limits_returns_colourbar():
    view = plots.grid_values(None, {(1, 1): 0.5})
    changed = view.update({(1, 1): 4.0})
    assert view.colorbar.ax in changed
    assert view.cells.norm.vmax == 4.0


def test_non_numbers_raise_type_error():
    with pytest.raises(TypeError, match="values must be numbers"):
        plots.grid_values(None, {(1, 1): "high"})


def test_nothing_to_draw_raises():
    with pytest.raises(ValueError, match="nothing to draw"):
        plots.grid_values(None, {"x": 0.0})


# ------------------------------------------------------------------------------ policies
DIRECTIONS = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}


@pytest.mark.parametrize("placement", ["center", "edge"])
@pytest.mark.parametrize("action", list(DIRECTIONS))
def test_arrow_points_the_way_of_its_action(action, placement):
    view = plots.grid_policy(None, {(2, 2): (action,)}, placement=placement)
    (key, arrow), *rest = visible_marks(view).items()
    assert not rest and key == ((2, 2), action) and isinstance(arrow, FancyArrow)
    xy = arrow.get_xy()
    dx, dy = DIRECTIONS[action]
    centroid = xy.mean(axis=0) - (2, 2)
    tip = xy[np.argmax(xy @ np.array([dx, dy]))] - (2, 2)
    assert centroid @ np.array([dx, dy]) > 0.1  # along the action ...
    assert abs(centroid @ np.array([dy, -dx])) < 1e-9  # ... and not sideways
    assert 0.3 < tip @ np.array([dx, dy]) <= 0.5  # tip inside the cell, near its edge


def test_all_tied_actions_get_arrows_and_exit_is_a_circle():
    policy = AIMA_PI | {(4, 1): ("north", "west")}
    view = plots.grid_policy(None, policy, walls=WALLS)
    shown = visible_marks(view)
    assert set(shown) == {(c, a) for c, acts in policy.items() if c != "x" for a in acts}
    assert len(shown) == 12  # 11 cells, one of them with two tied actions
    exit_mark = shown[((4, 3), "exit")]
    assert isinstance(exit_mark, Circle) and exit_mark.center == (4, 3)
    assert view.placement == "center"


def test_policy_on_values_goes_to_the_edges_and_update_adds_no_artists():
    values = plots.grid_values(None, AIMA_V, walls=WALLS)
    view = plots.grid_policy(values.ax, AIMA_PI)
    assert view.placement == "edge"
    n = len(view.ax.get_children())
    view.update(AIMA_PI | {(1, 1): ("east", "north")})
    assert ((1, 1), "east") in visible_marks(view)
    view.update(AIMA_PI)
    assert ((1, 1), "east") not in visible_marks(view)
    assert len(view.ax.get_children()) == n


def test_a_single_action_string_is_accepted_and_unknown_actions_raise():
    view = plots.grid_policy(None, {(1, 1): "south"})
    assert list(visible_marks(view)) == [((1, 1), "south")]
    with pytest.raises(ValueError, match="'up'"):
        plots.grid_policy(None, {(1, 1): ("up",)})


# ------------------------------------------------------------------------------ Q-values
def test_q_triangles_sit_on_their_side_and_are_labelled():
    Q = {((1, 1), "north"): 0.5, ((1, 1), "south"): -0.5, ((1, 1), "east"): 0.25,
         ((1, 1), "west"): 0.0, ((2, 1), "exit"): 1.0}  # fmt: skip
    view = plots.grid_q_values(None, Q)
    for action, (dx, dy) in DIRECTIONS.items():
        i = view.keys.index(((1, 1), action))
        centroid = view.cells.get_paths()[i].vertices[:3].mean(axis=0) - (1, 1)
        assert centroid @ np.array([dx, dy]) > 0.3
        x, y = view.texts[((1, 1), action)].get_position()
        assert (x - 1) * dx + (y - 1) * dy > 0.2
    assert view.texts[((1, 1), "north")].get_text() == "+0.50"
    assert view.texts[((1, 1), "north")].get_fontweight() == "bold"  # the max
    assert view.texts[((1, 1), "south")].get_fontweight() == "normal"
    assert view.texts[((2, 1), "exit")].get_text() == "+1.00"  # one square for exit
    assert view.texts[((2, 1), "exit")].get_position() == (2, 1)
    assert view.colorbar.ax.get_ylabel() == "value (max)"


def test_q_nested_form_equals_pair_form_and_cost_bolds_the_min():
    pairs = {((1, 1), a): q for a, q in zip(DIRECTIONS, [3.0, 1.0, 2.0, 4.0], strict=True)}
    nested = {(1, 1): dict(zip(DIRECTIONS, [3.0, 1.0, 2.0, 4.0], strict=True))}
    a = plots.grid_q_values(None, pairs, cost=True, fmt="{:.1f}")
    b = plots.grid_q_values(None, nested, cost=True, fmt="{:.1f}")
    assert texts(a.ax) == texts(b.ax) == ["3.0", "1.0", "2.0", "4.0"]
    assert a.texts[((1, 1), "south")].get_fontweight() == "bold"  # min cost
    assert a.colorbar.ax.get_ylabel() == "cost (min)"


def test_q_minus_infinity_is_blank():
    view = plots.grid_q_values(None, {(1, 1): {"north": 1.0, "south": -np.inf}})
    assert view.texts[((1, 1), "south")].get_text() == ""
    assert view.texts[((1, 1), "east")].get_text() == ""


# ------------------------------------------------------------------------------ named states
def test_cross_example_positions_names_and_values():
    values = {"A": -10.0, "B": 8.0, "C": 4.0, "D": 10.0, "E": -2.0, "x": 0.0}
    view = plots.named_values(None, values, plots.CROSS_POSITIONS, fmt="{:+.0f}")
    assert [view.texts[k].get_text() for k in "ABCDE"] == ["-10", "+8", "+4", "+10", "-2"]
    pos = {k: view.texts[k].get_position() for k in "ABCDE"}
    assert pos["A"] == (2, 3) and pos["E"] == (2, 1)  # A above C, E below C
    assert pos["B"][1] == pos["C"][1] == pos["D"][1] == 2
    assert [view.labels[k].get_text() for k in "ABCDE"] == list("ABCDE")
    assert "x" not in view.texts


def test_chain_defaults_to_one_row():
    view = plots.named_values(None, {"A": 1 / 6, "B": 2 / 6, "C": 0.5, "x": 0.0})
    assert [view.texts[k].get_position() for k in "ABC"] == [(1, 1), (2, 1), (3, 1)]
    assert [view.texts[k].get_text() for k in "ABC"] == ["+0.17", "+0.33", "+0.50"]


# ------------------------------------------------------------------------------ curves
def test_learning_curves_mean_and_std_band():
    runs = np.array([[0.0, 1.0, 2.0], [2.0, 3.0, 4.0]])
    view = plots.learning_curves(None, {"Q-learning": runs, "single": np.array([1.0, 1.0, 1.0])})
    x, y = view.lines["Q-learning"].get_data()
    assert np.array_equal(x, [1, 2, 3]) and np.allclose(y, [1.0, 2.0, 3.0])
    verts = view.bands["Q-learning"].get_paths()[0].vertices
    std = np.std([0.0, 2.0], ddof=1)  # sample std of two runs = sqrt(2)
    assert np.isclose(verts[:, 1].max(), 3.0 + std) and np.isclose(verts[:, 1].min(), 1.0 - std)
    assert "single" not in view.bands  # one run: no band
    assert view.ax.get_ylabel() == "return per episode (max)"
    assert view.ax.get_xlabel() == "episode"
    assert [t.get_text() for t in view.ax.get_legend().get_texts()] == ["Q-learning", "single"]
    assert view.lines["Q-learning"].get_color() == plots.OKABE_ITO["blue"]


def test_learning_curves_sem_quantile_cost_and_smoothing():
    runs = np.array([[0.0, 0.0], [4.0, 4.0], [8.0, 8.0], [12.0, 12.0]])
    sem = plots.learning_curves(None, {"a": runs}, band="sem", cost=True)
    verts = sem.bands["a"].get_paths()[0].vertices[:, 1]
    half = np.std([0, 4, 8, 12], ddof=1) / 2  # std / sqrt(4)
    assert np.isclose(verts.max(), 6.0 + half)
    assert sem.ax.get_ylabel() == "cost per episode (min)"
    q = plots.learning_curves(None, {"a": runs}, band="quantile", quantiles=(0.0, 1.0))
    verts = q.bands["a"].get_paths()[0].vertices[:, 1]
    assert verts.min() == 0.0 and verts.max() == 12.0
    sm = plots.learning_curves(None, {"a": np.array([0.0, 2.0, 4.0, 6.0])}, smooth=2)
    x, y = sm.lines["a"].get_data()
    assert np.array_equal(x, [2, 3, 4]) and np.allclose(y, [1.0, 3.0, 5.0])
    with pytest.raises(ValueError, match="band"):
        plots.learning_curves(None, {"a": runs}, band="iqr")


def test_learning_curves_update_rescales():
    view = plots.learning_curves(None, {"a": np.array([0.0, 1.0])})
    changed = view.update({"a": np.array([0.0, 10.0])})
    assert view.ax in changed and view.ax.get_ylim()[1] > 10.0


# ------------------------------------------------------------------------------ bandits, tables
def test_bandit_violins_exact_and_sampled():
    q_star = [0.2, -0.8, 1.5]
    view = plots.bandit_distributions(None, q_star)
    assert len(view.ax.collections) >= 3
    assert "$q_*(2)$" in texts(view.ax)
    assert view.ax.get_xlabel() == "action"
    samples = np.random.default_rng(0).normal(q_star, 1.0, size=(200, 3))
    sampled = plots.bandit_distributions(None, q_star, samples)
    assert [t.get_text() for t in sampled.ax.get_xticklabels()] == ["1", "2", "3"]
    with pytest.raises(ValueError, match="shape"):
        plots.bandit_distributions(None, q_star, samples[:, :2])


def test_no_answer_writes_a_wrapped_message_and_hides_views():
    fig, (left, right) = new_figure((10, 4), ncols=2)
    view = plots.grid_values(left, AIMA_V, walls=WALLS)
    message = "γ = 1 and a policy that never ends: the values do not converge"
    text = plots.no_answer(left, message, hide=[view])
    assert text.get_text().replace("\n", " ") == message and "\n" in text.get_text()
    assert not view.cells.get_visible()
    empty = plots.no_answer(right, "no data")
    assert empty.get_text() == "no data" and not right.axison


# ------------------------------------------------------------------------------ figures, PNG
def test_new_figures_are_not_pyplot_figures():
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    view = plots.grid_values(None, AIMA_V)
    assert isinstance(view.figure, Figure)
    assert plt.get_fignums() == before
    png = view._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    fig, ax = new_figure()
    assert plots.grid_values(ax, AIMA_V)._repr_png_() is None  # someone else's figure


def test_to_png_is_a_valid_image_of_the_figure():
    fig, ax = new_figure((3, 2), dpi=50)
    plots.grid_values(ax, {(1, 1): 1.0})
    png = plots.to_png(fig)
    image = Image.open(io.BytesIO(png))
    image.load()
    assert image.size == (150, 100) and image.mode == "RGB"
    assert np.array_equal(np.asarray(image), np.asarray(fig.canvas.buffer_rgba())[:, :, :3])
    fig.patch.set_alpha(0.0)
    transparent = Image.open(io.BytesIO(plots.to_png(fig)))
    assert transparent.mode == "RGBA"


def test_works_with_the_real_4x3_world():
    from rlnotes.envs import aima_4x3
    from rlnotes.mdp import value_iteration

    env = aima_4x3()
    res = value_iteration(env.mdp, 1.0)
    view = plots.grid_values(None, env.mdp.table(res.V), walls=env.walls)
    plots.grid_policy(view.ax, res.policy)
    assert view.texts[(3, 3)].get_text() == "+0.92" and view.texts[(4, 1)].get_text() == "+0.39"


def test_show_gives_an_ipython_image():
    view = plots.grid_values(None, {(1, 1): 1.0})
    shown = plots.show(view)
    assert type(shown).__name__ == "Image" and shown.data.startswith(b"\x89PNG")


def test_q_dict_of_a_plan_result_draws_on_the_grid():
    """AIMA 4x3 at gamma = 1: Q((3,3), east) = 0.8 (-0.04 + 1) + 0.1 (-0.04 + 0.918)
    + 0.1 (-0.04 + 0.660) = 0.918 = V(3,3), the greedy action."""
    from rlnotes.envs import aima_4x3
    from rlnotes.mdp import value_iteration

    env = aima_4x3()
    res = value_iteration(env.mdp, 1.0)
    q = plots.q_dict(env.mdp, res.Q)
    assert ((4, 3), "north") not in q and ((4, 3), "exit") in q  # legal actions only
    assert np.isclose(
        q[((3, 3), "east")], 0.8 * 0.96 + 0.1 * (-0.04 + 0.918) + 0.1 * 0.62, atol=2e-3
    )
    view = plots.grid_q_values(None, q, walls=env.walls)
    assert view.texts[((3, 3), "east")].get_text() == "+0.92"
    assert view.texts[((3, 3), "east")].get_fontweight() == "bold"


# ----------------------------------------------------------------------------- stamped text
def test_stamped_numbers_look_like_plain_text():
    from rlnotes.plots._stamp import StampText, stamp_text

    def render(kind):
        fig, ax = new_figure((3, 1.5))
        ax.set_axis_off()
        kw = {"ha": "center", "va": "center", "fontsize": 15, "fontweight": "bold"}
        if kind == "stamp":
            t = stamp_text(ax, 0.5, 0.5, "+0.72\n(-1.00)", **kw)
            assert isinstance(t, StampText) and t in ax.texts
        else:
            ax.text(0.5, 0.5, "+0.72\n(-1.00)", **kw)
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].astype(int)

    plain, stamped = render("plain"), render("stamp")
    ink = (plain < 128).any(axis=2)
    assert ink.sum() > 200  # there is text to compare
    # the stamp's anchor is rounded to a whole pixel: at most a half-pixel shift, so the ink
    # lands in the same places (a shifted or flipped bitmap would miss most of it)
    overlap = (ink & (stamped < 128).any(axis=2)).sum() / ink.sum()
    assert overlap > 0.9


def test_stamped_text_too_large_for_a_stamp_draws_plainly():
    from rlnotes.plots import _stamp

    fig, ax = new_figure((12, 2))
    _stamp.stamp_text(ax, 0.5, 0.5, "x" * 150, ha="center", fontsize=14)
    fig.canvas.draw()  # wider than the scratch canvas: no stamp, drawn as a plain Text
    assert any(v is None for k, v in _stamp._STAMPS.items() if k[0] == "x" * 150)
    assert (np.asarray(fig.canvas.buffer_rgba())[:, :, :3] < 128).any()


def test_cell_polygon_is_the_triangle_of_q_or_the_square():
    """Cell (2, 1): Q(s, north)'s triangle has its outer edge on top (y = 1.5) and its tip at
    the centre; an exit cell (or no action) is the square, here inset to half-width 0.47."""
    np.testing.assert_array_equal(
        plots.cell_polygon((2, 1), "north"), [[1.5, 1.5], [2.5, 1.5], [2.0, 1.0]]
    )
    np.testing.assert_array_equal(
        plots.cell_polygon((2, 1), "west"), [[1.5, 0.5], [1.5, 1.5], [2.0, 1.0]]
    )
    np.testing.assert_allclose(
        plots.cell_polygon((2, 1), "exit", half=0.47),
        [[1.53, 0.53], [2.47, 0.53], [2.47, 1.47], [1.53, 1.47]],
    )
