"""The slides' worked episodes, as the tests' own copy of the deck text (not the package's)."""

# Deck 000 slides 11 and 19-20 ("Direct evaluation: Grid example"), as on the slide.
DECK_AE = """
Episode 1
B, east, C, -1
C, east, D, -1
D, exit, x, +10

Episode 2
B, east, C, -1
C, east, D, -1
D, exit, x, +10

Episode 3
E, north, C, -1
C, east, D, -1
D, exit, x, +10

Episode 4
E, north, C, -1
C, east, A, -1
A, exit, x, -10
"""

# Deck 000 slides 17-21 ("Direct evaluation from episodes"), the three Russell & Norvig trials
# (AIMA Fig. 21.1) in the 4x3 world, -0.04 per move, +1 / -1 paid by the exit into x. The
# trials list only states; each action is the one deck 000's input policy takes there
# (-> -> -> +1 / ^ ^ -1 / ^ <- <- <-), and a move elsewhere is a slip. Trial 3's second step
# cannot happen under that policy (west at (2, 1) never reaches (3, 1)).
RN_TRIALS = """
Trial 1
(1, 1), north, (1, 2), -0.04
(1, 2), north, (1, 3), -0.04
(1, 3), east, (1, 2), -0.04
(1, 2), north, (1, 3), -0.04
(1, 3), east, (2, 3), -0.04
(2, 3), east, (3, 3), -0.04
(3, 3), east, (4, 3), -0.04
(4, 3), exit, x, +1

Trial 2
(1, 1), north, (1, 2), -0.04
(1, 2), north, (1, 3), -0.04
(1, 3), east, (2, 3), -0.04
(2, 3), east, (3, 3), -0.04
(3, 3), east, (3, 2), -0.04
(3, 2), north, (3, 3), -0.04
(3, 3), east, (4, 3), -0.04
(4, 3), exit, x, +1

Trial 3
(1, 1), north, (2, 1), -0.04
(2, 1), west, (3, 1), -0.04
(3, 1), west, (3, 2), -0.04
(3, 2), north, (4, 2), -0.04
(4, 2), exit, x, -1
"""
