"""Presenting with jupyterlab-slideshow keeps the widgets alive.

:func:`check_presenting` runs on a notebook that has been Run All: it makes the first slider's
cell the active cell (the deck opens on the active cell's slide; after Run All that is the last
cell), clicks the notebook toolbar's ``[data-command='deck:toggle']`` button, checks
``body[data-jp-deck-mode='presenting']`` and that the slider is on screen (the deck hides the
other slides with ``visibility: hidden``), move it, check that its plot changed, save a
screenshot to ``artifacts/browser/presenting-<name>.png``, stop (command ``deck:stop``).
A notebook without sliders only checks that presenting starts and stops.
"""

from __future__ import annotations

import json


def check_presenting(lab, notebook, artifacts) -> None:
    """Present the open, executed notebook; move its first slider; stop presenting."""
    count = lab.find_sliders(lab.kernel_report()["sliders"])
    movable = [i for i in range(count) if not lab.slider_state(i)["disabled"]]
    if movable:
        lab.activate_cell(lab.slider_state(movable[0])["cell"])

    lab.deck_start()
    assert lab.page.evaluate("document.body.dataset.jpDeckMode") == "presenting"
    if movable:
        i = movable[0]
        state = lab.slider_state(i)
        assert state["visible"], f"{notebook.name}: slider {i} is not on the presented slide"
        move = lab.move_slider(i)
        assert move["moved"] and move["plot_changed"], (
            f"{notebook.name} presenting, slider {i} ({state['description']!r}): "
            f"moved={move['moved']}, plot changed={move['plot_changed']}"
        )
    lab.page.screenshot(path=str(artifacts / f"presenting-{notebook.stem}.png"))

    lab.deck_stop()
    assert lab.page.evaluate("document.body.dataset.jpDeckMode") != "presenting"
    errors = lab.unexplained_errors()
    assert not errors, f"{notebook.name} presenting:\n" + "\n".join(errors)


STEPPER_STATE = r"""
() => {
  const panel = window.__rlnotes.panel;
  const button = [...document.querySelectorAll('.jp-OutputArea-output .widget-button')]
    .find((b) => b.textContent.trim() === 'Step');
  if (!button) return null;
  const box = button.closest('.widget-vbox') || button.closest('.jp-OutputArea-output');
  const html = box.querySelector('.widget-html-content');
  const rect = button.getBoundingClientRect();
  return {
    cell: [...panel.content.widgets].findIndex((w) => w.node.contains(button)),
    imgs: [...box.querySelectorAll('img')].map((e) => e.src),
    text: html ? html.textContent : '',
    disabled: button.disabled,
    visible: rect.width > 0 && rect.height > 0 && getComputedStyle(button).visibility !== 'hidden',
  };
}
"""


def _click_stepper(lab, label: str) -> None:
    lab.page.locator(".jp-OutputArea-output .widget-button", has_text=label).first.click()


def check_stepping(lab, notebook, artifacts) -> bool:
    """Present the Step demo of an executed notebook (if it has one): click Step twice, check
    that the figure and the written-out updates change with each click, then Reset. Saves
    ``artifacts/browser/stepping-<name>.png`` (the slide after two steps). False: no Step demo."""
    state = lab.page.evaluate(STEPPER_STATE)
    if state is None:
        return False
    lab.activate_cell(state["cell"])
    lab.deck_start()
    before = lab.page.evaluate(STEPPER_STATE)
    assert before["visible"], f"{notebook.name}: the Step button is not on the presented slide"
    _click_stepper(lab, "Reset")  # the slider sweep above may have left it anywhere: start at 0
    lab.page.wait_for_function(
        f"() => {{ const s = ({STEPPER_STATE})(); "
        "return !s.disabled && s.text.includes('before the first update'); }",
        timeout=10_000,
    )
    before = lab.page.evaluate(STEPPER_STATE)
    seen = [before]
    for _ in range(2):
        _click_stepper(lab, "Step")
        lab.page.wait_for_function(
            f"(prev) => {{ const s = ({STEPPER_STATE})(); return s && s.text !== prev; }}",
            arg=seen[-1]["text"],
            timeout=10_000,
        )
        lab.page.wait_for_function(
            f"(prev) => {{ const s = ({STEPPER_STATE})(); "
            "return s && s.imgs.length && JSON.stringify(s.imgs) !== prev; }",
            arg=json.dumps(seen[-1]["imgs"]),
            timeout=10_000,
        )
        seen.append(lab.page.evaluate(STEPPER_STATE))
    assert len(seen[2]["text"]) > len(seen[1]["text"]) > len(before["text"]), (
        f"{notebook.name}: the updates written out did not grow with Step: "
        f"{[s['text'][:80] for s in seen]}"
    )
    lab.page.screenshot(path=str(artifacts / f"stepping-{notebook.stem}.png"))
    _click_stepper(lab, "Reset")
    lab.page.wait_for_function(
        f"(prev) => {{ const s = ({STEPPER_STATE})(); return s && s.text !== prev; }}",
        arg=seen[-1]["text"],
        timeout=10_000,
    )
    lab.deck_stop()
    errors = lab.unexplained_errors()
    assert not errors, f"{notebook.name} stepping:\n" + "\n".join(errors)
    return True
