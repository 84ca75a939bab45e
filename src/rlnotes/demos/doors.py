"""Deck 001's doors game (notebook 01): played by an ε-greedy player with sliders
(:func:`doors_player_demo`), and by hand with buttons next to such a player
(:func:`doors_game`, a :class:`DoorsGame`). Rewards are rewards (maximised)."""

from __future__ import annotations

import functools

import ipywidgets as ipw
import numpy as np

from rlnotes import plots, widgets
from rlnotes._validate import check_epsilon, check_int
from rlnotes.doors import Doors, DoorsPlay, play_epsilon_greedy
from rlnotes.plots._stamp import stamp_line
from rlnotes.widgets import slider_key

from ._common import AHEAD, BLUE, RED, label_axes

__all__ = ["DOOR_COLORS", "DoorsGame", "doors_game", "doors_player_demo"]

#: One colour per door (the estimate lines of the doors player).
DOOR_COLORS = (BLUE, RED, plots.OKABE_ITO["bluish green"])
#: The runs (seeds) of the doors player's slider.
RUNS = 20


def _door_rng(seed: int, run: int, who: int) -> np.random.Generator:
    return np.random.default_rng([seed, run, who])


@functools.lru_cache(maxsize=256)
def _doors_play(epsilon: float, run: int, steps: int, seed: int) -> tuple[DoorsPlay, Doors]:
    doors = Doors(rng=_door_rng(seed, run, 0))
    play = play_epsilon_greedy(doors, steps, epsilon, rng=_door_rng(seed, run, 1))
    return play, doors


def _player_panels(axes, means: np.ndarray, steps: int) -> tuple[list, list]:
    """Left: one estimate line per door over its true mean (dotted); right: the cumulative
    regret of this epsilon, of greedy and of random. Every line zero until updated."""
    ax_q, ax_r = axes
    t, zeros = np.arange(1, steps + 1), np.zeros(steps)
    lines = []
    for d, mean in enumerate(means):
        color = DOOR_COLORS[d % len(DOOR_COLORS)]
        ax_q.axhline(mean, color=color, ls=":", lw=1.5)
        lines += ax_q.plot(t, zeros, color=color, lw=2, label=f"Q(door {d + 1})")
    ax_q.set_ylim(-2, 12)
    regrets = [
        *ax_r.plot(t, zeros, color="black", lw=2.5, label="regret, this ε"),
        *ax_r.plot(t, zeros, color="grey", ls="--", lw=1.5, label="ε = 0 (greedy)"),
        *ax_r.plot(t, zeros, color="grey", ls=":", lw=1.5, label="ε = 1 (random)"),
    ]
    # fixed scale (no rescaling per move): 1.2 x what a random player loses on average; a
    # greedy player stuck on a poor door leaves the plot at the top (the title has its number)
    ax_r.set_ylim(0, 1.2 * float(np.mean(means.max() - means)) * steps)
    for ax, title, ylabel in (
        (ax_q, "estimates (dotted: true means)", "estimate Q(door) (reward, max)"),
        (ax_r, "the cost of exploring, and of not exploring", "cumulative regret"),
    ):
        ax.set_xlim(1, steps)
        label_axes(ax, title, xlabel="plays", ylabel=ylabel, grid=True)
    return lines, regrets


def doors_player_demo(epsilon: float = 0.1, run: int = 0, steps: int = 300, seed: int = 0):
    """An epsilon-greedy player of deck 001's doors (three doors, 5 +- 1, 6 +- 4, 2 +- 0.5):
    its estimates ``Q_t(door)`` (sample averages from ``Q1 = 0``) against the true means, and its
    cumulative regret next to greedy (epsilon = 0) and random (epsilon = 1) players of the same
    run. Sliders ``epsilon`` and ``run`` (the seed of doors and player); the first move of
    ``run`` plays the greedy and random players of every run (so a later run move plays only
    the slider's epsilon)."""
    steps = check_int("steps", steps)
    pending = [[(r, e) for r in range(RUNS) for e in (0.0, 1.0)]]  # greedy and random players

    def plays(epsilon, run):
        return [_doors_play(e, int(run), steps, seed)[0] for e in (slider_key(epsilon), 0.0, 1.0)]

    def headline(epsilon, run, play) -> str:
        counts = ", ".join(str(int(n)) for n in play.counts)
        return (
            f"ε = {slider_key(epsilon):g}, run {int(run)}: doors opened N = ({counts}), "
            f"total reward {play.rewards.sum():.0f} (reward, max), regret {play.regret[-1]:.0f}"
        )

    def draw(axes, epsilon, run):
        lines, regrets = _player_panels(axes, Doors().means, steps)
        fig = axes[0].get_figure(root=True)
        fig.legend(handles=[*lines, *regrets], loc="outside lower center", ncols=6,
                   fontsize=plots.SMALL_SIZE, frameon=False)  # fmt: skip
        head = stamp_line(fig.suptitle(headline(epsilon, run, plays(epsilon, run)[0]),
                                       fontsize=plots.TITLE_SIZE))  # fmt: skip
        first_run = run

        def update(epsilon, run):
            if pending and run != first_run:  # the first move of run: every run's references
                for r, e in pending.pop():
                    _doors_play(e, r, steps, seed)
            got = plays(epsilon, run)
            for d, line in enumerate(lines):
                line.set_ydata(got[0].estimates[:, d])
            for line, play in zip(regrets, got):
                line.set_ydata(play.regret)
            head.set_text(headline(epsilon, run, got[0]))
            return [*lines, *regrets, head]

        return update

    run_slider = widgets.int_slider("run", 0, RUNS - 1, run, description="run (seed)")
    return widgets.live(draw, figsize=(13, 5.2), subplots=(1, 2), **AHEAD,
                        epsilon=widgets.epsilon_slider(epsilon), run=run_slider)  # fmt: skip


class DoorsGame(widgets.StaticPicture, ipw.VBox):
    """Deck 001's doors, played by hand: one button per door, "reveal" (true means and regret),
    "new game". An epsilon-greedy player (:func:`rlnotes.doors.play_epsilon_greedy`) plays the
    same doors as often as you do, with its own rewards.

    Attributes: ``doors`` (your :class:`rlnotes.doors.Doors`), ``player`` (the player's whole
    game, a :class:`rlnotes.doors.DoorsPlay`), ``plays`` (game length), ``revealed``,
    ``buttons`` (``{label: Button}``), ``image``, ``redraw_ms``, ``last_error``.
    ``click(label)`` does what the button does.

    The notebook output also stores a picture (see :mod:`rlnotes.widgets.static`): an example
    game on other doors (:data:`PREVIEW_GAME`), half played and revealed, so that the
    notebook shows what the game looks like without a kernel and without giving away the
    doors of the real game.
    """

    #: The game number of the stored example picture (never reached by "new game" in class).
    PREVIEW_GAME = 1000

    DOOR_LABELS = ("door 1", "door 2", "door 3")

    def __init__(self, seed: int = 0, epsilon: float = 0.1, plays: int = 30) -> None:
        self.seed, self.epsilon = int(seed), check_epsilon(epsilon)
        self.plays = check_int("plays", plays)
        self.game = 0
        self.redraw_ms: list[float] = []
        self.last_error: BaseException | None = None
        labels = [*self.DOOR_LABELS, "reveal", "new game"]
        row = widgets.button_row(labels, self.click)
        self.buttons = dict(zip(labels, row.children, strict=True))
        for label in self.DOOR_LABELS:
            self.buttons[label].button_style = "info"
        self.fig, (self.ax_q, self.ax_t, self.ax_r) = plots.new_figure((14, 4.6), ncols=3)
        self.image = ipw.Image(format="png", layout=ipw.Layout(width="1344px", max_width="100%"))
        self._new_game()
        self._build()
        self._lay_out()
        self.redraw()
        super().__init__([row, self.image])

    def _lay_out(self) -> None:
        """Lay out once, for the widest tick labels a game reaches (a total reward of a few
        hundred), then keep the positions: later draws skip the solver and no tick label
        grows into its axis label."""
        self._update()
        self.ax_t.set_ylim(-10, 300)
        self.fig.get_layout_engine().execute(self.fig)
        self.fig.set_layout_engine("none")

    def __repr__(self) -> str:
        return f"DoorsGame(plays={len(self.doors.history)} of {self.plays})"

    def static_png(self) -> bytes:
        """An example game (other doors), its first half played as the ε-greedy player
        would, revealed; the game in progress is left as it was."""
        saved = (self.game, self.doors, self.player, self.revealed)
        try:
            self.game = self.PREVIEW_GAME
            self._new_game()
            for door in self.player.choices[: self.plays // 2]:
                self.doors.open(int(door))
            self.revealed = True
            self._update()
            self.head.set_text("example game: " + self.head.get_text())
            return plots.to_png(self.fig)
        finally:
            self.game, self.doors, self.player, self.revealed = saved
            self._update()

    def alt_text(self) -> str:
        return (
            f"The doors game, an example half played ({self.plays // 2} of {self.plays} plays) "
            "and revealed: the estimate and count of each door for you and for the ε-greedy "
            "player, the total reward and the regret of both."
        )

    # -- game ---------------------------------------------------------------------------------
    def _new_game(self) -> None:
        self.doors = Doors(rng=_door_rng(self.seed, self.game, 0))
        player_doors = Doors(rng=_door_rng(self.seed, self.game, 1))
        self.player = play_epsilon_greedy(
            player_doors, self.plays, self.epsilon, rng=_door_rng(self.seed, self.game, 2)
        )
        self.revealed = False

    def click(self, label: str) -> None:
        """A door ("door 1".."door 3"), "reveal" or "new game"."""
        if label in self.DOOR_LABELS:
            if len(self.doors.history) >= self.plays:
                return
            self.doors.open(self.DOOR_LABELS.index(label))
            if len(self.doors.history) == self.plays:  # the last play reveals the doors
                self.revealed = True
        elif label == "reveal":
            self.revealed = True
        elif label == "new game":
            self.game += 1
            self._new_game()
        else:
            raise ValueError(f"unknown button {label!r}")
        for name in self.DOOR_LABELS:
            self.buttons[name].disabled = len(self.doors.history) >= self.plays
        self.redraw()

    # -- view: one bar, one count text and two lines per player (you, the ε-greedy player) ----
    def _build(self) -> None:
        n = self.doors.n_doors
        x = np.arange(1, n + 1)
        ax = self.ax_q
        eg = f"ε-greedy (ε = {self.epsilon:g})"
        self.bars = [
            ax.bar(x - 0.2, np.zeros(n), 0.38, color=BLUE, label="you"),
            ax.bar(x + 0.2, np.zeros(n), 0.38, color=RED, alpha=0.8, label=eg),
        ]
        box = {"facecolor": "white", "alpha": 0.85, "edgecolor": "none", "pad": 1}
        label = {"ha": "center", "va": "bottom", "fontsize": plots.SMALL_SIZE, "zorder": 5}
        self.texts = [
            [ax.text(xi + dx, 0, "", **label, bbox=box) for xi in x] for dx in (-0.2, 0.2)
        ]
        self.true_means = ax.hlines(self.doors.means, x - 0.45, x + 0.45, colors="black",
                                    lw=2.5, ls="--", label="true mean (on reveal)")  # fmt: skip
        ax.axhline(0, color="grey", lw=1)
        ax.set_xticks(x, [f"door {i}" for i in x])
        ax.set_xlim(0.4, n + 0.6)
        label_axes(ax, "sample averages, N = times opened", ylabel="estimate Q (reward, max)")
        self.lines = {}
        for ax_, kind, ylabel, title in (
            (self.ax_t, "total", "total reward (max)", "what you collected"),
            (self.ax_r, "regret", "cumulative regret", "regret: reward lost to the best door"),
        ):
            ax_.set_xlim(0, self.plays)
            label_axes(ax_, title, xlabel="plays", ylabel=ylabel, grid=True)
            self.lines[kind] = (
                ax_.plot([0], [0.0], color=BLUE, lw=2.5, marker="o", ms=4, label="you")[0],
                ax_.plot([0], [0.0], color=RED, lw=2, marker="o", ms=3, label="ε-greedy")[0],
            )
        self.fig.legend(handles=[*self.bars, self.true_means], loc="outside lower center",
                        ncols=3, fontsize=plots.FONT_SIZE, frameon=False)  # fmt: skip
        self.hidden = plots.no_answer(
            self.ax_r, "press “reveal”: the regret tells which door is best"
        )
        self.head = self.fig.suptitle("", fontsize=plots.TITLE_SIZE)

    def _update(self) -> None:
        n = len(self.doors.history)
        means, eg = self.doors.means, self.player
        # each pair below: [you, the ε-greedy player]
        q = [self.doors.estimates, eg.estimates[n - 1] if n else np.zeros(means.size)]
        counts = [self.doors.counts, np.bincount(eg.choices[:n], minlength=means.size)]
        heights = []
        for bars, texts, q_, counts_ in zip(self.bars, self.texts, q, counts, strict=True):
            for bar, text, qi, ni in zip(bars, texts, q_, counts_, strict=True):
                h = float(qi) if ni > 0 else 0.0
                bar.set_height(h)
                text.set_position((text.get_position()[0], max(h, 0.0) + 0.1))
                text.set_text(f"{h:.1f}\nN={int(ni)}" if ni > 0 else "–\nN=0")
                heights.append(h)
        self.true_means.set_visible(self.revealed)
        hi = max(8.0, max(heights) + 2.5)
        if self.revealed:
            hi = max(hi, float(means.max()) + 1.0)
        self.ax_q.set_ylim(min(0.0, *heights) - 0.5, hi)

        steps = np.arange(0, n + 1)
        gap = means.max() - means
        total = [np.cumsum(np.r_[0.0, self.doors.rewards]), np.cumsum(np.r_[0.0, eg.rewards[:n]])]
        regret = [np.cumsum(np.r_[0.0, gap[self.doors.choices]]), np.r_[0.0, eg.regret[:n]]]
        for kind, ys in (("total", total), ("regret", regret)):
            for line, y in zip(self.lines[kind], ys, strict=True):
                line.set_data(steps, y)
                line.set_visible(kind == "total" or self.revealed)
        both = np.concatenate(total)
        self.ax_t.set_ylim(min(0.0, both.min()) - 1, max(10.0, both.max() * 1.08))
        self.hidden.set_visible(not self.revealed)
        you_regret, eg_regret = regret[0][-1], regret[1][-1]
        top = max(5.0, 1.1 * max(you_regret, eg_regret)) if self.revealed else 5.0
        self.ax_r.set_ylim(0, top)  # hidden: a fixed scale that gives nothing away

        text = f"click a door: {self.plays} plays; the ε-greedy player plays as often as you"
        if n:
            door, r = self.doors.history[-1]
            text = (
                f"play {n} of {self.plays}: door {door + 1} paid {r:.1f}; total reward: you "
                f"{total[0][-1]:.1f}, ε-greedy {total[1][-1]:.1f}"
            )
        if n and self.revealed:
            text += f"; regret: you {you_regret:.0f}, ε-greedy {eg_regret:.0f}"
        self.head.set_text(text)

    def redraw(self) -> None:
        """Update every artist, draw, put the PNG into the image (errors shown, not raised)."""
        self._show(self._drawn_png, (14, 4.6), self.fig.dpi, layout="constrained")

    def _drawn_png(self) -> bytes:
        self._update()
        return plots.to_png(self.fig)


def doors_game(seed: int = 0, epsilon: float = 0.1, plays: int = 30) -> DoorsGame:
    """The doors game by hand next to an epsilon-greedy player (a :class:`DoorsGame`)."""
    return DoorsGame(seed=seed, epsilon=epsilon, plays=plays)
