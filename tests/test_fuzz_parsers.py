"""Fuzzing the two text parsers a student types into: the slides' episode notation
(``parse_episodes``) and the grid-world ASCII layout (``GridWorld``/``parse_layout``).

Whatever the text, the parser returns a result or raises a ``ValueError`` that points at the
offending line ("line N: ..." for episodes, "row N" for layouts; a layout error that concerns
no single row says "layout must ..."). Never another exception (no IndexError, KeyError,
OverflowError from deep inside).
"""

from __future__ import annotations

import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rlnotes.envs import GridWorld
from rlnotes.experience import parse_episodes

#: text made mostly of the characters the notations use, so that many inputs get deep
#: into the parsers, plus anything else Unicode offers
CHARS = st.one_of(
    st.sampled_from(list("ABCDx(),#.+-−–…0123456789 \t\n\r") + ["east", "exit", "...", ", "]),
    st.characters(),
)
FIELD = st.one_of(
    st.sampled_from(["B", "C", "x", "east", "exit", "(3, 2)", "(3,", "7", "-1", "+10", "-0.04",
                     "1e999", "nan", "", "a b", "(1, a)", "−1"]),
    st.lists(CHARS, max_size=6).map("".join),
)  # fmt: skip
GOOD = st.sampled_from(["B", "C", "x", "east", "exit", "(3, 2)", "7", "-3"])
SLIDE_LINE = st.tuples(GOOD, GOOD, GOOD, st.sampled_from(["-1", "+10", "-0.04", "0"]))
LINE = st.one_of(
    SLIDE_LINE.map(", ".join),
    SLIDE_LINE.map(", ".join),
    st.lists(FIELD, min_size=1, max_size=5).map(", ".join),
    st.sampled_from(["", "...", "Episode 3", "Trial 2:", "# comment"]),
)
#: lines shaped like the notation (most parse), or any text at all
NOTATION = st.one_of(
    st.lists(LINE, max_size=10).map("\n".join),
    st.lists(CHARS, max_size=80).map("".join),
)
CELL = st.one_of(st.sampled_from(list(".S#GWC") + ["1", "-10", "+1", "0.5"]), st.characters())
#: rows of one length (most build), rows of any length, or any text at all
LAYOUT = st.one_of(
    st.integers(1, 5)
    .flatmap(lambda w: st.lists(st.lists(CELL, min_size=w, max_size=w), min_size=1, max_size=5))
    .map(lambda rows: "\n".join(" ".join(r) for r in rows)),
    st.lists(st.lists(CELL, max_size=5).map("".join), max_size=5).map("\n".join),
    st.lists(CHARS, max_size=60).map("".join),
)
FUZZ = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(NOTATION)
def test_parse_episodes_on_any_text_parses_or_names_the_line(text):
    try:
        episodes = parse_episodes(text)
    except ValueError as err:
        assert re.match(r"line \d+: ", str(err)), str(err)
        n = int(re.match(r"line (\d+)", str(err)).group(1))
        assert 1 <= n <= max(1, len(text.splitlines()))
        return
    for ep in episodes:
        assert ep, "no empty episode"
        assert all(not t.done for t in ep[:-1]), "a terminal transition ends its episode"


@FUZZ
@given(st.lists(st.sampled_from(["B, east, C, -1", "C, east, D, -1", "D, exit, x, +10",
                                 "E, north, C, -1", "", "...", "Episode 2", "# note",
                                 "C, east, A, -1", "A, exit, x, -10"]), max_size=12))  # fmt: skip
def test_parse_episodes_on_shuffled_slide_lines(lines):
    """Lines of the deck's A-E episodes in any order: a result or a line-numbered error."""
    text = "\n".join(lines)
    try:
        episodes = parse_episodes(text)
    except ValueError as err:
        assert re.match(r"line \d+: ", str(err)), str(err)
        return
    assert sum(len(ep) for ep in episodes) == sum("," in ln for ln in lines)


@FUZZ
@given(LAYOUT)
def test_gridworld_on_any_layout_builds_or_names_the_row(text):
    try:
        env = GridWorld(text)
    except ValueError as err:
        msg = str(err)
        assert re.search(r"row \d+", msg) or msg.startswith("layout"), msg
        return
    assert env.mdp.n_states >= 1
    assert env.ascii().count("\n") == env.height
