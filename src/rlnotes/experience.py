"""Experience: transitions, episodes and the slides' text notation.

The slides write one observed step per line, ``state, action, next_state, reward``, e.g.
``B, east, C, -1`` or ``D, exit, x, +10`` (``x`` is the absorbing end state), one episode per
block. A transition into a terminal state ends its episode, so a line after ``D, exit, x, +10``
starts the next episode even when the blank line between them is missing.
:func:`parse_episodes` reads that notation and :func:`format_episodes` writes it back.
:func:`rlnotes.rollouts.rollout` runs a policy in one of our environments (or any Gymnasium env
with discrete observations) and returns the same kind of :class:`Episode`.

Termination vs truncation
-------------------------
A :class:`Transition` carries ``done=True`` when its ``s_next`` is terminal: learners then use
the target ``r`` alone (``V(terminal) = 0``, never bootstrapped). An :class:`Episode` that was
cut by a time limit (``max_steps`` or the env's own ``truncated``) has ``truncated=True`` and its
last transition has ``done=False``: TD bootstraps through it, and Monte-Carlo returns from it are
incomplete (the learners count such episodes).
"""

from __future__ import annotations

import math
import re
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ._validate import check_real, is_one_of

__all__ = [
    "Transition",
    "Episode",
    "parse_episodes",
    "format_episodes",
    "as_episodes",
    "terminal_labels",
    "num",
    "operand",
]

END_STATE = "x"


@dataclass(frozen=True, slots=True)
class Transition:
    """One observed step ``(s, a, s', r)``: in ``s`` action ``a`` was taken, it landed in ``s'``
    and paid ``r = r(s, a, s')``.

    ``done`` is True when ``s_next`` is terminal (the episode ended there). Iterating yields the
    slides' four fields, so ``for s, a, s_next, r in episode:`` works; ``str(t)`` is the slides'
    line ``B, east, C, -1``.
    """

    s: Hashable
    a: Hashable
    s_next: Hashable
    r: float
    done: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "r", check_real("r", self.r))
        object.__setattr__(self, "done", bool(self.done))

    def __iter__(self) -> Iterator[Any]:
        return iter((self.s, self.a, self.s_next, self.r))

    def __str__(self) -> str:
        return ", ".join([*map(_fmt_label, (self.s, self.a, self.s_next)), _fmt_reward(self.r)])

    def __repr__(self) -> str:
        done = ", done=True" if self.done else ""
        return f"Transition({self.s!r}, {self.a!r}, {self.s_next!r}, {self.r!r}{done})"


class Episode(list):
    """A list of :class:`Transition` with a ``truncated`` flag.

    ``truncated`` is True when the episode was stopped by a time limit before reaching a
    terminal state (its last transition is then not ``done`` and bootstraps in TD).
    ``terminated`` is True when the last transition is ``done``. Comparing with ``==`` compares
    the transitions only (a plain list equals an Episode with the same transitions).
    """

    def __init__(self, transitions: Iterable[Transition] = (), truncated: bool = False) -> None:
        super().__init__(transitions)
        self.truncated = bool(truncated)

    @property
    def terminated(self) -> bool:
        return bool(self) and bool(self[-1].done)

    @property
    def states(self) -> list:
        """``S_0, S_1, ..., S_T`` (the start state, then every next state)."""
        return [self[0].s] + [t.s_next for t in self] if self else []

    @property
    def rewards(self) -> list[float]:
        """``R_1, ..., R_T``."""
        return [t.r for t in self]

    def __repr__(self) -> str:
        flag = ", truncated=True" if self.truncated else ""
        return f"Episode({list.__repr__(self)}{flag})"

    def __str__(self) -> str:
        return format_episodes([self], headers=False)


# --------------------------------------------------------------------------------------------
# The slides' notation
# --------------------------------------------------------------------------------------------
_HEADER = re.compile(r"^(episode|trial)\s*\d*\s*:?$", re.IGNORECASE)
_INT = re.compile(r"^[+-]?\d+$")
_TRUNCATED = ("...", "\u2026")
_MINUS = str.maketrans({"\u2212": "-", "\u2013": "-"})
_LABELS = ("state", "action", "next state")  # what the first three fields of a line are


def _split_fields(line: str) -> list[str]:
    """Split on commas outside parentheses: ``(3, 2), east, (4, 2), -0.04`` -> 4 fields."""
    fields, depth, cur = [], 0, []
    for ch in line:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise ValueError("unbalanced ')'")
        if ch == "," and depth == 0:
            fields.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    if depth != 0:
        raise ValueError("unbalanced '('")
    fields.append("".join(cur).strip())
    return fields


def _parse_label(tok: str, what: str) -> Hashable:
    """A state or action: ``(3, 2)`` -> tuple of ints, ``7`` -> int, ``C`` -> ``"C"``."""
    tok = tok.translate(_MINUS)
    if not tok:
        raise ValueError(f"empty {what}")
    if tok.startswith("("):
        if not tok.endswith(")"):
            raise ValueError(f"{what} {tok!r} is not a cell like (3, 2)")
        parts = [p.strip() for p in tok[1:-1].split(",")]
        if not all(_INT.match(p) for p in parts):
            raise ValueError(f"{what} {tok!r} is not a cell of integers like (3, 2)")
        return tuple(int(p) for p in parts)
    if _INT.match(tok):
        return int(tok)
    if any(c in tok for c in "(),#") or any(c.isspace() for c in tok):
        raise ValueError(
            f"{what} {tok!r} is not a name like C or a cell like (3, 2) (a name has no "
            "spaces, commas, parentheses or '#')"
        )
    return tok


def _parse_reward(tok: str) -> float:
    try:
        r = float(tok.translate(_MINUS))
    except ValueError:
        raise ValueError(f"reward {tok!r} is not a number like +10, -1 or -0.04") from None
    if not math.isfinite(r):
        raise ValueError(f"reward {tok!r} must be finite")
    return r


def _parse_line(line: str, terminal: Sequence[Hashable]) -> Transition:
    fields = _split_fields(line)
    if len(fields) != 4:
        raise ValueError(f"expected 4 comma-separated fields, got {len(fields)}")
    s, a, s_next = (_parse_label(tok, what) for tok, what in zip(fields, _LABELS))
    return Transition(s, a, s_next, _parse_reward(fields[3]), done=s_next in terminal)


def terminal_labels(terminal: Hashable | Iterable[Hashable], name: str = "terminal") -> frozenset:
    """The terminal states as a set: one label given as a string (``"end"``) is one state, not
    its characters; otherwise an iterable of labels (``("x",)``, ``[(4, 3), (4, 2)]``)."""
    if isinstance(terminal, str):
        return frozenset((terminal,))
    if not isinstance(terminal, Iterable):
        raise TypeError(
            f"{name} must be a state label given as a string or a list of state labels, "
            f"got {type(terminal).__name__} {terminal!r}"
        )
    try:
        return frozenset(terminal)
    except TypeError:
        raise TypeError(f"{name} must hold hashable state labels, got {terminal!r}") from None


def parse_episodes(
    text: str, terminal: Hashable | Iterable[Hashable] = (END_STATE,)
) -> list[Episode]:
    """Read episodes written as on the slides.

    One ``state, action, next_state, reward`` per line (``B, east, C, -1``,
    ``(3, 2), north, (3, 3), -0.04``, ``D, exit, x, +10``); episodes are separated by blank lines
    or by header lines ``Episode N`` / ``Trial N``; ``#`` starts a comment. States and actions
    are names (``C``), cells ``(x, y)`` (tuples of ints) or integers; rewards are signed numbers.
    A transition into a state of ``terminal`` (default: the end state ``x``; one string such as
    ``"end"`` is one state) gets ``done=True`` and ends its episode: a transition after it
    starts a new episode even without a blank line (nothing can follow a terminal state).
    A line ``...`` ends its episode as truncated (cut by a time limit).

    Raises ``ValueError`` naming the line number and quoting a malformed line.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    terminal = terminal_labels(terminal)
    episodes: list[Episode] = []
    cur = Episode()
    ended_at = 0  # line of the last terminal transition (0: none since the last episode break)

    def close(truncated: bool = False) -> None:
        nonlocal cur
        if cur:
            cur.truncated = truncated
            episodes.append(cur)
        cur = Episode()

    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line and raw.strip():
            continue  # a comment line
        if not line or _HEADER.match(line):
            close()
            ended_at = 0
            continue
        if line in _TRUNCATED:
            _check_truncation(f"line {n}: {raw.strip()!r}", ended_at, cur)
            close(truncated=True)
            continue
        try:
            cur.append(_parse_line(line, terminal))
        except ValueError as err:
            raise ValueError(
                f"line {n}: {raw.strip()!r}: {err}; expected 'state, action, next_state, reward' "
                "like 'B, east, C, -1'"
            ) from None
        ended_at = 0
        if cur[-1].done:  # a terminal state ends the episode: what follows starts a new one
            close()
            ended_at = n
    close()
    return episodes


def _check_truncation(where: str, ended_at: int, cur: Episode) -> None:
    """A ``...`` line must follow a transition of an episode that has not ended."""
    if ended_at:
        raise ValueError(
            f"{where}: the episode already ended in a terminal state at line {ended_at}; "
            "'...' marks an episode cut by a time limit"
        )
    if not cur:
        raise ValueError(f"{where}: '...' must follow a transition")


def _label_order(seen: Iterable, given: Iterable | None, what: str, seen_as: str) -> list:
    """``given`` as a list, or else the labels ``seen`` in order of first appearance; a seen
    label missing from ``given`` is a ValueError."""
    seen = list(dict.fromkeys(seen))
    if given is None:
        return seen
    given = list(given)
    known = set(given)
    missing = [x for x in seen if x not in known]
    if missing:
        raise ValueError(f"{seen_as} {what} {missing} are not in the given {what} {given}")
    return given


def num(x: float) -> str:
    """A number as the worked examples print it: shortest form, ``-0`` as ``0``."""
    return f"{x + 0.0:g}"


def operand(x: float) -> str:
    """:func:`num`, in parentheses when negative: a right operand, ``0.41 − (-0.02)``."""
    text = num(x)
    return f"({text})" if text.startswith("-") else text


def _fmt_label(x: Hashable) -> str:
    if isinstance(x, tuple):
        return "(" + ", ".join(str(v) for v in x) + ")"
    return str(x)


def _fmt_reward(r: float) -> str:
    r = float(r)
    if r == 0:
        return "0"
    if r.is_integer() and abs(r) < 1e15:
        return f"{int(r):+d}"
    s = repr(r)
    return "+" + s if r > 0 else s


def _check_label(x: Hashable, what: str) -> str:
    """``x`` as written in the slides' notation; ValueError unless it reads back as ``x``."""
    tok = _fmt_label(x)
    try:
        ok = _parse_label(tok, what) == x
    except ValueError:
        ok = False
    if not ok:
        raise ValueError(
            f"{what} {x!r} cannot be written in the slides' notation (it would not read back "
            "the same); allowed are names without spaces, commas, parentheses or '#' (like C), "
            "integers and cells of integers like (3, 2)"
        )
    return tok


def format_episodes(episodes: Sequence[Sequence[Transition]] | str, headers: bool = True) -> str:
    """Write episodes in the slides' notation (the inverse of :func:`parse_episodes`).

    ``Episode 1`` headers (if ``headers``), one ``s, a, s', r`` line per transition, a ``...``
    line after a truncated episode, a blank line between episodes. Rewards are written ``+10``,
    ``-1``, ``-0.04`` (shortest exact form), so ``parse_episodes(format_episodes(e)) == e``.
    """
    blocks = []
    for k, ep in enumerate(as_episodes(episodes), start=1):
        lines = [f"Episode {k}"] if headers else []
        for t in ep:
            labels = [_check_label(x, what) for x, what in zip((t.s, t.a, t.s_next), _LABELS)]
            lines.append(", ".join([*labels, _fmt_reward(t.r)]))
        if getattr(ep, "truncated", False):
            lines.append("...")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks) + "\n"


def as_episodes(
    experience: str | Sequence[Transition] | Sequence[Sequence[Transition]],
    terminal: Hashable | Iterable[Hashable] = (END_STATE,),
) -> list[Episode]:
    """Normalise experience to a list of :class:`Episode`.

    Accepts the slides' text (parsed with :func:`parse_episodes`), one episode or a flat stream
    of transitions (``Transition`` or plain ``(s, a, s_next, r)`` tuples), or a list of
    episodes. Plain tuples get ``done=True`` when ``s_next`` is in ``terminal``. As in the
    text, a ``done`` transition ends its episode: a stream with several is split after each.
    """
    terminal = terminal_labels(terminal)
    if isinstance(experience, str):
        return parse_episodes(experience, terminal)
    if isinstance(experience, Mapping) or not isinstance(experience, Sequence):
        raise TypeError(
            "experience must be text, a list of transitions or a list of episodes, "
            f"got {type(experience).__name__}"
        )
    items = list(experience)
    if items and isinstance(items[0], tuple | Transition):
        items = [experience]
    out = []
    for ep in items:
        if isinstance(ep, str) or not isinstance(ep, Sequence):
            raise TypeError(f"an episode must be a list of transitions, got {type(ep).__name__}")
        ts = []
        for x in ep:
            if isinstance(x, tuple) and len(x) in (4, 5):
                t = Transition(*x)
                if not t.done and is_one_of(t.s_next, terminal):
                    t = Transition(t.s, t.a, t.s_next, t.r, True)
            elif isinstance(x, Transition):
                t = x
            else:
                raise TypeError(
                    "expected a Transition or a tuple (s, a, s_next, r), "
                    f"got {type(x).__name__} {x!r}"
                )
            ts.append(t)
            if t.done:  # a terminal state ends the episode: what follows starts a new one
                out.append(Episode(ts))
                ts = []
        if ts or not ep:
            out.append(Episode(ts, truncated=getattr(ep, "truncated", False)))
    return out
