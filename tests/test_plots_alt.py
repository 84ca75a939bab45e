"""plots.show stores alt text (what the figure shows) with the image: the site's <img alt>."""

from __future__ import annotations

from IPython.core.interactiveshell import InteractiveShell
from matplotlib.figure import Figure

from rlnotes import plots


def figure_with_texts() -> Figure:
    fig = Figure(figsize=(2, 1))
    fig.suptitle("Fig. 2.2")
    left, right = fig.subplots(1, 2)
    left.set_title("average reward")
    left.set_xlabel("steps")
    left.set_ylabel("reward")
    right.set_title("% optimal action")
    return fig


def test_describe_reads_the_suptitle_titles_and_axis_labels():
    assert plots.describe(figure_with_texts()) == (
        "Figure: Fig. 2.2; average reward (x: steps, y: reward); % optimal action"
    )
    assert plots.describe(Figure()) == "Figure"


def test_show_stores_the_alt_text_as_output_metadata():
    shell = InteractiveShell.instance()
    data, metadata = shell.display_formatter.format(plots.show(figure_with_texts()))
    assert "image/png" in data
    assert metadata["image/png"]["alt"].startswith("Figure: Fig. 2.2; average reward")
    _, metadata = shell.display_formatter.format(plots.show(Figure(), alt="an empty plot"))
    assert metadata == {"image/png": {"alt": "an empty plot"}}
