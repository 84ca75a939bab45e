"""tools.execute_notebooks.join_streams: the stored text of a cell does not depend on how the
kernel happened to split its printing into messages."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_output

from tools.execute_notebooks import join_streams

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def test_adjacent_streams_of_one_name_are_joined_and_nothing_moves():
    outs = [
        new_output("stream", name="stdout", text="a\n"),
        new_output("stream", name="stdout", text="b\n"),
        new_output("stream", name="stderr", text="warn\n"),
        new_output("display_data", data={"text/plain": "<figure>"}),
        new_output("stream", name="stdout", text="c\n"),
    ]
    joined = join_streams(outs)
    assert [(o.output_type, o.get("name"), o.get("text")) for o in joined] == [
        ("stream", "stdout", "a\nb\n"),
        ("stream", "stderr", "warn\n"),
        ("display_data", None, None),
        ("stream", "stdout", "c\n"),  # after the figure it stays after the figure
    ]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_stored_notebooks_carry_no_timestamps(path):
    """A re-run must change nothing but outputs: no cell keeps a front end's execution times."""
    nb = nbformat.read(path, as_version=4)
    timed = [i for i, cell in enumerate(nb.cells) if "execution" in cell.metadata]
    assert timed == [], f"{path.name}: cells {timed} carry 'execution' timing metadata"
