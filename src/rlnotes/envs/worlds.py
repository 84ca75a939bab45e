"""The named worlds of the decks and their sources. Each returns a :class:`GridWorld`."""

from __future__ import annotations

from .gridworld import GridWorld

AIMA_4X3 = """
.  .  .  +1
.  #  .  -1
S  .  .  .
"""


#: The slides' policy pi on the 4x3 world (deck 000 "Direct evaluation from episodes"):
#: -> -> -> +1 / ^ . ^ -1 / ^ <- <- <-; also Russell & Norvig's optimal policy for R = -0.04.
AIMA_4X3_POLICY: dict[tuple[int, int], str] = {
    (1, 3): "east", (2, 3): "east", (3, 3): "east", (4, 3): "exit",
    (1, 2): "north", (3, 2): "north", (4, 2): "exit",
    (1, 1): "north", (2, 1): "west", (3, 1): "west", (4, 1): "west",
}  # fmt: skip


def aima_4x3(noise: float = 0.2, living_reward: float = -0.04, **kw) -> GridWorld:
    """Russell & Norvig's 4x3 world (AIMA, Fig. 17.1), deck 000's direct-evaluation grid.

    Wall at (2, 2); exits +1 at (4, 3) and -1 at (4, 2); start (1, 1); every move pays
    ``living_reward = -0.04``; noise 0.2 (0.8 intended, 0.1 to each side). As in the Berkeley
    formulation the exit's +1/-1 is paid by the ``exit`` action, so the trial
    ``(1,1) -0.04 -> ... -> (4,3) +1`` of the slides reads ``(4, 3), exit, x, +1``.
    """
    return GridWorld(AIMA_4X3, noise=noise, living_reward=living_reward, name="aima_4x3", **kw)


def book_grid(noise: float = 0.2, living_reward: float = 0.0, **kw) -> GridWorld:
    """The Berkeley CS188 ``BookGrid``: the 4x3 geometry with living reward 0 by default.

    Same cells as :func:`aima_4x3` (wall (2, 2), exits +1 at (4, 3), -1 at (4, 2), start
    (1, 1)); the CS188 project runs it with discount 0.9 and noise 0.2.
    """
    return GridWorld(AIMA_4X3, noise=noise, living_reward=living_reward, name="book_grid", **kw)


CROSS = """
#   -10  #
.   .   +10
#   .    #
"""
#: The input policy pi of the A-E example (deck 000 "Model-based learning: Grid example").
CROSS_POLICY = {"B": "east", "C": "east", "D": "exit", "E": "north", "A": "exit"}
CROSS_NAMES = {(2, 3): "A", (1, 2): "B", (2, 2): "C", (3, 2): "D", (2, 1): "E"}


def cross_grid(noise: float = 0.2, living_reward: float = -1.0, **kw) -> GridWorld:
    """The decks' A-E example (Berkeley CS188; deck 000 "Model-based learning: Grid example").

    ::

              A (-10)
        B     C     D (+10)
              E

    A and D are exits worth -10 and +10 (``D, exit, x, +10``); every move costs 1
    (``living_reward = -1``). True dynamics (our choice, the slides do not give them): the
    usual grid noise, 0.8 intended and 0.1 to each side, so ``C, east`` lands in D with 0.8,
    in A with 0.1 and in E with 0.1; that makes the slides' fourth episode
    (``C, east, A, -1``) possible. Episodes start in B or E (uniformly), as on the slide.
    """
    kw.setdefault("start", ["B", "E"])
    return GridWorld(
        CROSS, noise=noise, living_reward=living_reward, names=CROSS_NAMES, name="cross_grid", **kw
    )


CLIFF = """
. . . . . . . . . . . .
. . . . . . . . . . . .
. . . . . . . . . . . .
S C C C C C C C C C C G
"""


def cliff_walking(noise: float = 0.0, **kw) -> GridWorld:
    """Sutton & Barto, Example 6.6 (cliff walking): 4 x 12, deterministic.

    Start (1, 1), goal (12, 1), the cliff (2..11, 1) between them. Every step pays -1;
    stepping into the cliff pays -100 and sends you back to the start. The optimal path along
    the cliff edge takes 13 steps (return -13); the same layout as Gymnasium's CliffWalking.
    """
    return GridWorld(
        CLIFF, noise=noise, living_reward=-1.0, cliff_reward=-100.0, name="cliff_walking", **kw
    )


SWAMP = """
. . . . .
S . . . G
. W W W .
"""


def swamp(noise: float = 0.2, max_steps: int = 30, **kw) -> GridWorld:
    """The cost deck's swamp MDP (deck 001 "Recap: The Swamp MDP"), our own layout.

    ::

        .  .  .  .  .
        S  .  .  .  G
        .  W  W  W  .

    Two kinds of absorbing state: the goal G (5, 2) (terminal, cost 0 from then on) and the
    swamp cells W (2..4, 1), which trap you: every action stays and costs 1 per step. Every
    step costs 1 until the goal; horizon ``T = 30`` (``max_steps``). The deck's picture is
    lost, so this layout is ours: the short way (east along row 2, 4 steps) runs beside the
    swamp, and with noise 0.2 each step slips south into it with probability 0.1; the safe way
    through row 3 is 2 steps longer. Stored as rewards (``-cost``) with
    ``convention="cost"``: printed and plotted as costs, control is ``min``.
    """
    return GridWorld(
        SWAMP,
        noise=noise,
        living_reward=-1.0,
        max_steps=max_steps,
        convention="cost",
        name="swamp",
        **kw,
    )


#: The Berkeley CS188 ``DiscountGrid``: a close +1 exit, a far +10 exit, a row of -10 exits.
DISCOUNT_GRID = """
.   .   .   .   .
.   #   .   .   .
.   #   1   #   10
S   .   .   .   .
-10 -10 -10 -10 -10
"""


def discount_grid(noise: float = 0.0, living_reward: float = 0.0, **kw) -> GridWorld:
    """The Berkeley CS188 ``DiscountGrid`` (gridworld.py): start (1, 2), a +1 exit at (3, 3)
    three steps away, a +10 exit at (5, 3) five steps away, -10 exits along the bottom row.

    With ``noise = 0`` and ``γ = 0.9`` the best is the far exit (``V*(start) = 10 · 0.9⁵ =
    5.9``), but a greedy agent that starts from ``Q0 = 0`` finds the close +1 first and stays
    with it: the exploration example of notebook 05.
    """
    return GridWorld(
        DISCOUNT_GRID, noise=noise, living_reward=living_reward, name="discount_grid", **kw
    )
