"""Step through it live (issue #13): the TD(0) A-E example and one Q-learning episode."""

from __future__ import annotations

import base64
import io

import pytest
from PIL import Image

from rlnotes._learner import Update as QStep
from rlnotes.demos import steps
from rlnotes.envs import aima_4x3


def _cell_texts(stepper) -> list[str]:
    return [t.get_text() for t in stepper.live.figure.axes[0].texts]


def test_td_step_demo_walks_deck_000s_example():
    # deck 000 "TD learning example": alpha = 1/2, gamma = 1, V(D) = 8;
    # B, east, C, -2: V(B) <- 0 + 1/2 (-2 + 0 - 0) = -1;  C, east, D, -2: V(C) <- 1/2 (-2 + 8) = 3
    st = steps.td_step_demo()
    assert repr(st) == "Stepper(k=0 of 2)" and st.live.figure.axes[0].get_title().startswith(
        "before the first update"
    )
    st.step()
    assert "-1.0" in _cell_texts(st) and "+3.0" not in _cell_texts(st)
    assert st.lines() == [
        "1. B, east, C, -2: old V(B) = 0; sample = R + γ V(C) = -2 + 1 · 0 = -2; "
        "new V(B) = 0 + 0.5 (-2 − 0) = -1"
    ]
    st.step()
    assert {"-1.0", "+3.0", "+8.0"} <= set(_cell_texts(st))
    assert st.lines()[1].endswith(
        "sample = R + γ V(D) = -2 + 1 · 8 = 6; new V(C) = 0 + 0.5 (6 − 0) = 3"
    )
    assert st.step_button.disabled
    st.step()  # past the end: nothing
    assert st.k == 2
    st.reset()
    assert st.k == 0 and not st.step_button.disabled and set(_cell_texts(st)) >= {"+0.0", "+8.0"}
    assert "before the first update" in st.updates.value


def test_a_negative_operand_is_written_in_parentheses():
    # by hand: V(B) <- -1 + 1/2 (-2 + 1 * (-0.5) - (-1)) = -1 + 1/2 (-1.5) = -1.75
    st = steps.td_step_demo(V0={"B": -1.0, "C": -0.5, "D": 8.0})
    st.step()
    assert st.lines() == [
        "1. B, east, C, -2: old V(B) = -1; sample = R + γ V(C) = -2 + 1 · (-0.5) = -2.5; "
        "new V(B) = -1 + 0.5 (-2.5 − (-1)) = -1.75"
    ]


def test_buttons_click_like_the_methods():
    st = steps.td_step_demo()
    st.step_button.click()
    assert st.k == 1 and "<b>1. B, east, C, -2" in st.updates.value
    st.reset_button.click()
    assert st.k == 0


def test_stepper_stores_the_last_update_as_a_picture():
    st = steps.td_step_demo()
    data, meta = st._repr_mimebundle_()
    assert data["text/plain"] == "Stepper(k=0 of 2)" and st.k == 0  # left where it was
    im = Image.open(io.BytesIO(base64.b64decode(data["image/png"])))
    assert im.size == (624, 499)  # 6.5 x 5.2 inches at 96 dpi
    assert "new V(C) = 0 + 0.5 (6 − 0) = 3" in meta["image/png"]["alt"]


def test_q_step_demo_from_hand_made_records():
    # the 4x3 world, alpha = 1/2, gamma = 0.9, living reward -0.04:
    # (3,3) east: sample = -0.04 + 0.9 * 0 = -0.04, Q = 0 + 1/2 (-0.04 - 0) = -0.02
    # (4,3) exit: terminal, sample = r = 1, Q = 0.5
    # (3,3) east again: sample = -0.04 + 0.9 * 0.5 = 0.41, Q = -0.02 + 1/2 (0.41 + 0.02) = 0.195
    records = [
        QStep((3, 3), "east", -0.04, (4, 3), 0.0, -0.04, -0.02),
        QStep((4, 3), "exit", 1.0, "x", 0.0, 1.0, 0.5),
        QStep((3, 3), "east", -0.04, (4, 3), -0.02, 0.41, 0.195),
    ]
    st = steps.q_step_demo(aima_4x3(), records, alpha=0.5, gamma=0.9)
    assert st.n_steps == 3
    for _ in range(3):
        st.step()
    lines = st.lines()
    assert lines[0] == (
        "1. (3, 3), east, (4, 3), -0.04: old Q((3, 3), east) = 0; sample = r + γ max Q((4, 3), ·)"
        " = -0.04 + 0.9 · 0 = -0.04; new Q = 0 + 0.5 (-0.04 − 0) = -0.02"
    )
    assert "x is terminal: sample = r = 1; new Q = 0 + 0.5 (1 − 0) = 0.5" in lines[1]
    assert lines[2].endswith(
        "= -0.04 + 0.9 · 0.5 = 0.41; new Q = -0.02 + 0.5 (0.41 − (-0.02)) = 0.195"
    )
    texts = _cell_texts(st)
    assert "0.20" in texts and "0.50" in texts  # 0.195 drawn to 2 decimals; the exit square
    assert st.live.figure.axes[0].get_title() == "update 3 of 3: Q((3, 3), east) = 0.195"
    with pytest.raises(ValueError, match="steps"):
        steps.q_step_demo(aima_4x3(), [])


def test_q_episode_trace_follows_the_update_rule():
    env = aima_4x3()
    alpha, gamma = 0.5, 0.9
    trace = steps.q_episode_trace(env, alpha, gamma, 0.3, rng=0)
    Q: dict = {}
    for i, st in enumerate(trace):
        assert st.old == Q.get((st.s, st.a), 0.0)
        assert st.new == pytest.approx(st.old + alpha * (st.sample - st.old), abs=1e-12)
        if st.s_next == "x":
            assert i == len(trace) - 1 and st.sample == st.r  # the episode ends at the exit
        else:
            nxt = [Q.get((st.s_next, a), 0.0) for a in env.mdp.actions_in(st.s_next)]
            assert st.sample == pytest.approx(st.r + gamma * max(nxt), abs=1e-12)
        Q[(st.s, st.a)] = st.new
    assert trace[-1].a == "exit" and trace[-1].r in (1.0, -1.0)


def test_a_step_already_seen_is_the_cached_picture():
    """Every k's PNG is kept (a Step after Reset only sends a picture): the same bytes as the
    first time, and nothing drawn for it (the cache grows only by k = 0, which the first
    drawing did not store)."""
    st = steps.td_step_demo()
    first = []
    for _ in range(2):
        st.step()
        first.append(bytes(st.live.image.value))
    assert len(st.live._cache) == 2
    st.reset()
    st.step()
    assert bytes(st.live.image.value) == first[0] != first[1]
    st.step()
    assert bytes(st.live.image.value) == first[1] and len(st.live._cache) == 3
