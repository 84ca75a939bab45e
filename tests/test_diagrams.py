"""rlnotes.diagrams: the decks' diagrams hold the boxes, arrows and nodes they should."""

from __future__ import annotations

from matplotlib.figure import Figure

from rlnotes import diagrams
from rlnotes.plots import to_png


def _texts(fig: Figure) -> set[str]:
    return {t.get_text() for ax in fig.axes for t in ax.texts}


def test_agent_environment_loop_is_sutton_barto_fig_3_1():
    """S&B Fig. 3.1: A_t goes from the agent to the environment; S_t and R_t come back."""
    fig = diagrams.agent_environment_loop()
    assert set(fig.boxes) == {"Agent", "Environment"}
    assert fig.boxes["Agent"][1] > fig.boxes["Environment"][1]  # agent drawn above
    assert ("Agent", "Environment", "action\n$A_t$") in fig.arrows
    back = [label for a, b, label in fig.arrows if (a, b) == ("Environment", "Agent")]
    assert back == ["state\n$S_t$", "reward\n$R_t$"]
    assert to_png(fig)[:8] == b"\x89PNG\r\n\x1a\n"


def test_goal_directed_system_is_a_closed_loop():
    """Deck 000 "Goal-directed system": compare -> act -> environment -> sense -> compare."""
    fig = diagrams.goal_directed_system()
    edges = {(a, b) for a, b, _ in fig.arrows}
    loop = ["compare", "act", "environment", "sense", "compare"]
    assert all((a, b) in edges for a, b in zip(loop, loop[1:]))
    assert ("goal", "compare") in edges
    assert "goal" in _texts(fig)
