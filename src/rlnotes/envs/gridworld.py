"""Grid worlds from an ASCII layout, as in the decks and the Berkeley CS188 gridworld.

Layout: one text row per grid row, top row first. Tokens are single characters, or, when a row
contains white space, white-space separated words (so rewards like ``-10`` fit):

========  ===============================================================================
``.``     free cell
``S``     start cell (free)
``#``     wall: not a state; a move into it stays put
a number  exit cell: its one action ``exit`` pays that reward and moves to the end state ``x``
``G``     goal: an absorbing terminal cell; entering it ends the episode (V(G) = 0)
``W``     swamp: absorbing but not terminal; every action stays and pays ``living_reward``
``C``     cliff: not a state; stepping in pays ``cliff_reward`` and sends you back to ``S``
========  ===============================================================================

States are cells ``(x, y)``: column ``x`` from 1 at the left, row ``y`` from 1 at the bottom
(``(1, 1)`` is bottom-left), plus the end state ``"x"`` when there are exit cells. Cells can be
renamed (``names={(2, 2): "C"}``) for the decks' lettered examples.

Actions: ``north south east west`` (+ ``exit``). A move goes the intended way with probability
``1 - noise`` and to each perpendicular side with ``noise / 2``; a move into a wall or off the
grid stays put. Every move pays ``living_reward``. In an exit cell every action behaves as
``exit`` (only ``exit`` is *available*); elsewhere ``exit`` is unavailable and stays put.

Spaces: ``Discrete(n_states)`` observations (index into ``states``), ``Discrete(n_actions)``.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence

import numpy as np

from .. import _successors
from .._successors import size_text
from .._validate import check_index_or_label, check_probability, check_real, is_one_of
from ..mdp import TabularMDP
from .tabular import TabularEnv

MOVES = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
PERPENDICULAR = {
    "north": ("west", "east"),
    "south": ("east", "west"),
    "east": ("north", "south"),
    "west": ("south", "north"),
}
END = "x"
#: Peak memory to build the model of one cell (measured: 3.0 kB on 100 x 100 and 300 x 300).
BYTES_PER_CELL = 3 * 2**10
ARROWS = {"north": "^", "south": "v", "east": ">", "west": "<", "exit": "*"}


def _parse_number(tok: str) -> float | None:
    try:
        v = float(tok)
    except ValueError:
        return None
    return v if np.isfinite(v) else None


def parse_layout(layout: str | Sequence[str]) -> dict:
    """Parse an ASCII layout into ``{(x, y): token}`` (walls and cliffs included) and its size.

    Raises ``ValueError`` naming the row, column and token of anything malformed, and one
    saying how much memory a layout too large to build would need (before building it).
    """
    if isinstance(layout, str):
        rows = [r.rstrip() for r in layout.strip("\n").split("\n") if r.strip()]
    elif isinstance(layout, Sequence):
        rows = [str(r).rstrip() for r in layout]
    else:
        raise TypeError(f"layout must be a string or a list of rows, got {type(layout).__name__}")
    if not rows:
        raise ValueError("layout must have at least one non-empty row, got none")
    tokenised = [
        r.split() if any(c.isspace() for c in r.strip()) else list(r.strip()) for r in rows
    ]
    width = len(tokenised[0])
    for i, toks in enumerate(tokenised):
        if len(toks) != width:
            raise ValueError(
                f"layout rows must have equal length: row {i + 1} {rows[i]!r} has {len(toks)} "
                f"cells, row 1 has {width}"
            )
    height = len(tokenised)
    _successors.check_size(
        f"a {width} x {height} grid world: building its model ({width * height:,} cells, "
        f"about {size_text(BYTES_PER_CELL)} each at the peak)",
        width * height * BYTES_PER_CELL,
        _successors.MAX_MODEL_BYTES,
        "use a smaller layout",
    )
    cells: dict = {}
    for i, toks in enumerate(tokenised):
        y = height - i
        for j, tok in enumerate(toks):
            if tok not in (".", "S", "#", "G", "W", "C") and _parse_number(tok) is None:
                raise ValueError(
                    f"layout row {i + 1}, column {j + 1}: unknown cell {tok!r}; allowed are "
                    "'.', 'S', '#', 'G', 'W', 'C' or a number (an exit reward)"
                )
            cells[(j + 1, y)] = tok
    starts = [(height - y + 1, x) for (x, y), t in cells.items() if t == "S"]
    if len(starts) > 1:
        where = " and ".join(f"row {i}, column {j}" for i, j in starts[:2])
        raise ValueError(f"layout must have at most one start cell 'S', got {len(starts)}: {where}")
    if all(t in ("#", "C") for t in cells.values()):
        raise ValueError("layout must have at least one cell that is not a wall or cliff")
    return {"cells": cells, "width": width, "height": height}


class GridWorld(TabularEnv):
    """A noisy grid world built from an ASCII layout (see the module docstring).

    ``GridWorld(layout, noise=0.2, living_reward=0.0, cliff_reward=-100.0, names=None,
    start=None, max_steps=None, convention="reward")``; ``.mdp`` is its exact
    :class:`~rlnotes.mdp.TabularMDP`; ``.walls``, ``.width``, ``.height``, ``.cell_of(state)``
    for drawing. ``start`` overrides the start cell(s) (a list of states, uniform).
    """

    def __init__(
        self,
        layout: str | Sequence[str],
        noise: float = 0.2,
        living_reward: float = 0.0,
        cliff_reward: float = -100.0,
        names: Mapping[tuple[int, int], Hashable] | None = None,
        start: Sequence[Hashable] | None = None,
        max_steps: int | None = None,
        convention: str = "reward",
        name: str = "",
        render_mode: str | None = None,
    ) -> None:
        self.noise = check_probability(noise, "noise")
        self.living_reward = check_real("living_reward", living_reward)
        self.cliff_reward = check_real("cliff_reward", cliff_reward)
        parsed = parse_layout(layout)
        self.layout_cells = parsed["cells"]
        self.width, self.height = parsed["width"], parsed["height"]
        self.walls = sorted(c for c, t in self.layout_cells.items() if t == "#")
        self.cliffs = sorted(c for c, t in self.layout_cells.items() if t == "C")
        names = dict(names or {})
        for c in names:
            if c not in self.layout_cells or self.layout_cells[c] in ("#", "C"):
                raise ValueError(f"names: {c!r} is not a free cell of the layout")
        cells = [
            (x, y)
            for y in range(self.height, 0, -1)
            for x in range(1, self.width + 1)
            if self.layout_cells[(x, y)] not in ("#", "C")
        ]
        self.exits = {
            c: float(self.layout_cells[c])
            for c in cells
            if _parse_number(self.layout_cells[c]) is not None
        }
        self._label = {c: names.get(c, c) for c in cells}
        self._cell = {lab: c for c, lab in self._label.items()}
        states = [self._label[c] for c in cells] + ([END] if self.exits else [])
        actions = list(MOVES) + (["exit"] if self.exits else [])
        s_cells = [c for c in cells if self.layout_cells[c] == "S"]
        if self.cliffs and not s_cells:
            raise ValueError("layout with cliff cells 'C' must have a start cell 'S'")
        mdp = self._build_mdp(cells, states, actions, s_cells, start, convention, name)
        super().__init__(mdp, max_steps=max_steps, render_mode=render_mode, positions=self._cell)

    # -- the model ---------------------------------------------------------------------------
    def _target(self, c: tuple[int, int], move: str) -> tuple[tuple[int, int], bool]:
        dx, dy = MOVES[move]
        t = (c[0] + dx, c[1] + dy)
        tok = self.layout_cells.get(t)
        if tok is None or tok == "#":
            return c, False
        return t, tok == "C"

    def _moves(self, free: list, idx: dict, restart: int | None) -> tuple[np.ndarray, ...]:
        """Outcomes ``(s, a, s', p, r)`` of the four moves in the ordinary cells ``free``: the
        intended move with ``1 - noise``, each perpendicular one with ``noise / 2``."""
        reach = np.empty((len(free), 4), np.intp)  # the state each move leads to ...
        pay = np.empty((len(free), 4))  # ... and what it pays
        for n, c in enumerate(free):
            for m, move in enumerate(MOVES):
                t, cliff = self._target(c, move)
                reach[n, m] = restart if cliff else idx[self._label[t]]
                pay[n, m] = self.cliff_reward if cliff else self.living_reward
        names = list(MOVES)
        # row j: the intended move j, then its two perpendicular moves
        tried = np.array([[j, *map(names.index, PERPENDICULAR[mv])] for j, mv in enumerate(names)])
        p = np.array([1 - self.noise, self.noise / 2, self.noise / 2])
        s = np.repeat([idx[self._label[c]] for c in free], tried.size)
        a = np.tile(np.repeat(np.arange(4), 3), len(free))
        return s, a, reach[:, tried].ravel(), np.tile(p, 4 * len(free)), pay[:, tried].ravel()

    def _build_mdp(self, cells, states, actions, s_cells, start, convention, name) -> TabularMDP:
        S, A = len(states), len(actions)
        idx = {s: i for i, s in enumerate(states)}
        out: list[tuple[int, int, int, float, float]] = []  # outcomes (s, a, s', p, r)
        available = np.zeros((S, A), bool)
        terminal = np.zeros(S, bool)
        restart = idx[self._label[s_cells[0]]] if s_cells else None
        free = []
        for c in cells:
            i, tok = idx[self._label[c]], self.layout_cells[c]
            if tok == "G":
                terminal[i] = True
                out += [(i, j, i, 1.0, 0.0) for j in range(A)]
            elif tok == "W":
                out += [(i, j, i, 1.0, self.living_reward) for j in range(A)]
                available[i, :4] = True
            elif c in self.exits:
                out += [(i, j, idx[END], 1.0, self.exits[c]) for j in range(A)]
                available[i, actions.index("exit")] = True
            else:
                free.append(c)
                available[i, :4] = True
                if self.exits:  # "exit" is unavailable here and stays put
                    out.append((i, 4, i, 1.0, 0.0))
        if self.exits:
            e = idx[END]
            terminal[e] = True
            out += [(e, j, e, 1.0, 0.0) for j in range(A)]
        moves = self._moves(free, idx, restart)
        special = np.array(out).reshape(-1, 5).T
        successors = _successors.from_transitions(
            S, A, *(np.concatenate([m, o]) for m, o in zip(moves, special))
        )
        start_dist = self._start_distribution(start, s_cells, states, terminal)
        model = {"terminal": terminal, "start": start_dist, "available": available}
        return TabularMDP(
            states, actions, **model, convention=convention, name=name, successors=successors
        )

    def _start_distribution(self, start, s_cells: list, states: list, terminal: np.ndarray):
        """Uniform over ``start`` (states) if given, else on the ``S`` cell, else None."""
        idx = {s: i for i, s in enumerate(states)}
        if start is not None:
            start = self._start_states(start, [s for s in states if not terminal[idx[s]]])
        elif s_cells:
            start = [self._label[s_cells[0]]]
        else:
            return None
        dist = np.zeros(len(states))
        for s in start:
            dist[idx[s]] = 1.0
        return dist / dist.sum()

    @staticmethod
    def _start_states(start: object, allowed: list) -> list:
        """``start`` as a non-empty list of non-terminal states (one state is a list of one)."""
        want = f"a state or a non-empty list of the non-terminal states {allowed}"
        if is_one_of(start, dict.fromkeys(allowed)):
            return [start]
        if isinstance(start, str):
            raise ValueError(f"start must be {want}, got {start!r}")
        if not isinstance(start, Iterable):
            raise TypeError(f"start must be {want}, got {type(start).__name__} {start!r}")
        start = list(start)
        bad = [s for s in start if not is_one_of(s, dict.fromkeys(allowed))]
        if not start or bad:
            got = f"{bad[0]!r} in {start!r}" if bad else "[]"
            raise ValueError(f"start must be {want}, got {got}")
        return start

    # -- drawing helpers ---------------------------------------------------------------------
    def cell_of(self, state: Hashable) -> tuple[int, int] | None:
        """The ``(x, y)`` cell of a state label (``None`` for the end state ``x``)."""
        return self._cell.get(state)

    def render(self):
        """Text picture: walls ``#``, exits with their reward, the agent as ``@``."""
        if self.render_mode != "ansi":
            return None
        return self.ascii()

    def _arrow(self, state: Hashable, action: object) -> str:
        j = check_index_or_label(f"policy[{state!r}]", action, self.mdp.actions)
        return ARROWS[self.mdp.actions[j]]

    def ascii(self, policy: Mapping | None = None) -> str:
        """The grid as text; with ``policy`` ``{state: action(s)}`` arrows ``^ v > <``
        (actions as labels like ``"north"`` or as indices into ``mdp.actions``)."""
        lines = []
        here = self.mdp.states[self.s]
        for y in range(self.height, 0, -1):
            row = []
            for x in range(1, self.width + 1):
                tok = self.layout_cells[(x, y)]
                lab = self._label.get((x, y))
                if lab is not None and lab == here:
                    row.append("@")
                elif policy is not None and lab in policy and tok not in ("G", "W"):
                    acts = policy[lab]
                    acts = acts if isinstance(acts, tuple | list) else (acts,)
                    row.append("".join(self._arrow(lab, a) for a in acts) or ".")
                else:
                    row.append(tok)
            lines.append(" ".join(f"{t:>4}" for t in row))
        return "\n".join(lines) + "\n"
