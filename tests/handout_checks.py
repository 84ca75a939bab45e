"""Checks of the handouts (``tools.handout``) shared by test_handout and the browser suite.

A student edition leaves out the ``solution`` and ``answer`` cells and clears the exercise
stubs. Run top to bottom it must raise nothing, and every stub must be followed, before the
next stub, by a check whose output says the exercise is :data:`NOT_ATTEMPTED`. A page of the
site must load nothing from outside (:func:`external_fetches`).
"""

from __future__ import annotations

import re

from tools import handout

NOT_ATTEMPTED = "not attempted yet"


def unchecked_stubs(cells, said: list[str]) -> list[int]:
    """Indices of the stubs among ``cells`` after which no cell's output (``said[i]``, the
    stream text of cell ``i``) says :data:`NOT_ATTEMPTED` before the next stub."""
    stubs = [i for i, c in enumerate(cells) if handout.is_exercise_stub(c)]
    return [
        here
        for here, nxt in zip(stubs, [*stubs[1:], len(cells)])
        if not any(NOT_ATTEMPTED in s for s in said[here:nxt])
    ]


def left_in(nb) -> list[str]:
    """Ids of cells that the student edition should have left out."""
    return [
        c.id for c in nb.cells if handout.STUDENT_REMOVED_TAGS & set(c.metadata.get("tags", []))
    ]


def external_fetches(page: str) -> list[str]:
    """URLs the page would load by itself (scripts, styles, images, CSS imports)."""
    found = re.findall(r"<(?:script|img|iframe|source)\b[^>]*\bsrc=\"(https?:[^\"]*)", page)
    found += re.findall(r"<link\b[^>]*\bhref=\"(https?:[^\"]*)", page)
    found += re.findall(r"(?:@import|url\()\s*[\"']?(https?:[^\"')]*)", page)
    return found
