"""rlnotes.diagrams, the block for notebooks 04-05: the backup tree of deck 000's "Reminder: V,
Q-value iteration for MDPs" (the (s) - (s, a) - (s') - (s', a') tree)."""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes import diagrams, plots


@pytest.mark.parametrize("sample", [False, True])
def test_backup_tree_levels_and_labels(sample):
    """Two actions per state and two outcomes per action: 1, 2, 4, 8 nodes, one row each,
    labelled top to bottom s, (s, a), s', (s', a')."""
    d = diagrams.backup_tree(sample=sample)
    assert list(d.nodes) == ["s", "(s, a)", "s'", "(s', a')"]
    assert [len(v) for v in d.nodes.values()] == [1, 2, 4, 8]
    assert [{y for _, y in v} for v in d.nodes.values()] == [{3.0}, {2.0}, {1.0}, {0.0}]
    assert [label.split(":")[0] for label in d.labels] == list(d.nodes)
    texts = [t.get_text() for t in d.ax.texts]
    assert texts == d.labels
    assert ("Q-learning" in d.ax.get_title(loc="left")) == sample
    # 1*2 + 2*2 + 4*2 = 14 edges; the sampled branch is the 1 + 1 + 2 red (thick) ones
    lines = d.ax.get_lines()
    assert len(lines) == 14
    thick = [line for line in lines if line.get_linewidth() > 3]
    assert len(thick) == (4 if sample else 0)


def test_backup_tree_renders_and_accepts_an_axes():
    d = diagrams.backup_tree(sample=True)
    png = plots.to_png(d.fig)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    fig, ax = plots.new_figure((6, 3))
    assert diagrams.backup_tree(ax=ax).fig is fig
    xs = np.array([x for x, _ in d.nodes["(s', a')"]])
    assert np.all(np.diff(xs) > 0)  # leaves left to right, no overlap
