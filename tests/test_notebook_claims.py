"""The numbers a notebook's text states are numbers its cells print (issue #13: "check every
such sentence against the number printed next to it").

A re-run on new random streams once left notebook 05 saying "sd 0.96, then 0.40" beside a cell
that printed 0.94 and 0.52: nbval compares the outputs with the stored ones, not the text with
the outputs. Here every decimal number in a markdown cell must appear in the notebook's stored
outputs (printed text, alt text of the figures) or code, unless it names a section, figure or
equation of a book, or is a fact of the decks or the literature listed below with its source.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

#: A decimal number (6.35, -0.06, 1e-3 is not one): not part of a longer number or a word.
NUMBER = re.compile(r"(?<![\w.])[-−]?\d+\.\d+(?![\d])")
#: What precedes a reference to a book's part ("Fig. 2.2", "Example 6.6", "sections 8.1-8.2").
REFERENCE = re.compile(
    r"(Figs?\.|Figures?|Examples?|Exercises?|[Ss]ections?|[Cc]hapters?|eq\.|arXiv:|S&B)"
    r"[\s\d.,–-]*$"
)
#: Numbers the text takes from the decks or the literature, not from a cell (notebook prefix).
FACTS = {
    "01": {"1.55": "S&B Fig. 2.2: the best possible average reward of the testbed, about 1.55"},
    "05": {
        "0.73": "worked in the text: 1 * 0.9**3 = 0.729",
        "0.99": "gamma of the FrozenLake remark (Gymnasium's toy text, not run here)",
    },
    "07": {"0.239": "Baird's counterexample: the spectral radius 1 + alpha * 0.239..."},
}


def _printed(nb) -> str:
    """Everything the notebook prints or says about its figures, and its code (a parameter
    stated in the text is a number in the code)."""
    parts = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        parts.append(cell.source)
        for out in cell.get("outputs", []):
            parts.append(out.get("text", ""))
            parts += [v for k, v in out.get("data", {}).items() if k.startswith("text/")]
            parts += [m.get("alt", "") for m in out.get("metadata", {}).values()
                      if isinstance(m, dict)]  # fmt: skip
    return "\n".join(p if isinstance(p, str) else "".join(p) for p in parts).replace("−", "-")


def _in(number: str, text: str) -> bool:
    """``number`` (its sign aside) is in ``text``, as printed or rounded from a longer number
    (the text's "sd 4.6" of a printed 4.61): 0.5 is not in 10.5, nor in 0.52."""
    want = number.lstrip("-")
    decimals = len(want.split(".")[1])
    for printed in re.findall(r"(?<![\d.])\d+\.\d+", text):
        if printed == want or (len(printed.split(".")[1]) > decimals
                               and f"{float(printed):.{decimals}f}" == want):  # fmt: skip
            return True
    return False


def _stated(nb) -> list[tuple[int, str, str]]:
    """``(cell, number, context)`` of every decimal number in the text, references excluded
    (and the Further reading lists, which cite sections only)."""
    found = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown" or "Further reading" in cell.source.split("\n")[0]:
            continue
        for m in NUMBER.finditer(cell.source):
            if REFERENCE.search(cell.source[max(0, m.start() - 40) : m.start()]):
                continue
            context = cell.source[max(0, m.start() - 60) : m.end() + 20].replace("\n", " ")
            found.append((i, m.group().replace("−", "-"), context))
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name[:2])
def test_every_number_in_the_text_is_printed_by_a_cell(path):
    nb = nbformat.read(path, as_version=4)
    printed, facts = _printed(nb), FACTS.get(path.name[:2], {})
    unsupported = [
        f"cell {i}: {number!r} in ...{context}..."
        for i, number, context in _stated(nb)
        if not _in(number, printed) and number.lstrip("-") not in facts
    ]
    assert not unsupported, "\n".join(unsupported)


def test_the_check_finds_a_number_no_cell_prints():
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("The spread shrinks (sd 0.40), see Fig. 6.2 and eq. 11.9."),
        nbformat.v4.new_code_cell(
            "print(0.52)",
            outputs=[nbformat.v4.new_output("stream", name="stdout", text="sd 0.52\n")],
        ),
    ]
    assert [(i, n) for i, n, _ in _stated(nb)] == [(0, "0.40")]
    assert not _in("0.40", _printed(nb)) and _in("-0.52", _printed(nb))
    assert not _in("0.5", "sd 10.52") and not _in("0.5", "0.58") and _in("4.6", "+- 4.61")
