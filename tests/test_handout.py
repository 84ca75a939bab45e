"""make student and make site (tools/handout.py).

The fixture notebook (tests/fixtures/handout_fixture.ipynb) has one cell of every kind the
handouts treat differently: a stub with a stored output, a solution, an answer, a live demo
with an ``image/png`` beside its widget view (with alt text), one without, a plain figure
without alt text, and a ``launch`` cell. The tests marked ``handout`` build the student edition
of the real notebooks once per session and run every student notebook in a fresh kernel (where
the browser suite, which runs them in JupyterLab, does not run).
"""

from __future__ import annotations

import importlib.util
import os
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from tests.browser.driver import CHROMIUM
from tests.handout_checks import external_fetches, left_in, unchecked_stubs
from tools import handout

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "tests" / "fixtures" / "handout_fixture.ipynb"
LECTURES = handout.lecture_notebooks()


def ids(nb) -> list[str]:
    return [cell.id for cell in nb.cells]


def text_of(outputs) -> str:
    return "".join(o.get("text", "") for o in outputs if o.output_type == "stream")


# --- student edition, on the fixture ------------------------------------------------------


def test_student_edition_leaves_out_solutions_and_answers_only():
    original = nbformat.read(FIXTURE, as_version=4)
    student = handout.student_notebook(FIXTURE)
    assert ids(student) == [i for i in ids(original) if i not in ("solution", "answer")]
    assert "double_solution" not in nbformat.writes(student)


def test_student_edition_clears_the_stub_outputs_and_keeps_the_rest():
    original = {c.id: c for c in nbformat.read(FIXTURE, as_version=4).cells}
    student = {c.id: c for c in handout.student_notebook(FIXTURE).cells}
    assert student["stub"].outputs == [] and student["stub"].execution_count is None
    assert student["stub"].source == original["stub"].source
    for cell_id in ("check", "live-with-image", "live-without-image", "plain-figure"):
        assert student[cell_id] == original[cell_id], cell_id


def test_a_stub_is_tagged_or_holds_the_marker():
    tagged = nbformat.v4.new_code_cell("def f():\n    pass", metadata={"tags": ["exercise"]})
    marked = nbformat.v4.new_code_cell("def f():\n    raise NotImplementedError  # your code here")
    plain = nbformat.v4.new_code_cell("raise NotImplementedError")
    text = nbformat.v4.new_markdown_cell("# your code here")
    assert [handout.is_exercise_stub(c) for c in (tagged, marked, plain, text)] == [
        True,
        True,
        False,
        False,
    ]


def test_build_student_writes_one_file_per_notebook(tmp_path):
    written = handout.build_student(tmp_path / "student", [FIXTURE])
    assert [p.name for p in written] == [FIXTURE.name]
    assert ids(nbformat.read(written[0], as_version=4)) == ids(handout.student_notebook(FIXTURE))


# --- site page, on the fixture ------------------------------------------------------------


@pytest.fixture(scope="module")
def fixture_page() -> str:
    links = {"Binder": "https://example.invalid/binder"}
    return handout.notebook_page(handout.student_notebook(FIXTURE), "fixture", links)


def images(page: str) -> list[dict[str, str]]:
    tags = re.findall(r"<img\b[^>]*>", page)
    return [dict(re.findall(r'(\w+)="([^"]*)"', tag)) for tag in tags]


def test_site_page_shows_the_image_stored_beside_a_widget(fixture_page):
    imgs = images(fixture_page)
    assert len(imgs) == 2  # the live demo's image and the plain figure; no widget
    assert all(img["src"].startswith("data:image/png;base64,") for img in imgs)
    assert "No description" not in fixture_page  # nbconvert's text for an image without alt
    assert imgs[0]["alt"] == "A red square: the fixture's live figure at k = 0"
    assert "widget-view" not in fixture_page and "widget-state" not in fixture_page
    assert "LiveFigure(k=0)" not in fixture_page


def test_site_page_gives_a_figure_without_alt_its_section(fixture_page):
    assert images(fixture_page)[1]["alt"] == "Figure: Section B: a figure without alt text"


def test_site_page_says_a_live_figure_without_image_needs_a_kernel(fixture_page):
    assert fixture_page.count('class="rlnotes-live-note"') == 1
    assert "LiveFigure(k=1)" not in fixture_page


def test_site_page_is_the_student_edition_without_launch_cells(fixture_page):
    for gone in ("double_solution", "forty-two", "launch cell", "a hint printed by the stub"):
        assert gone not in fixture_page, gone
    assert "not attempted yet" in fixture_page
    assert 'href="https://example.invalid/binder"' in fixture_page


def test_site_page_fetches_nothing_from_outside(fixture_page):
    assert external_fetches(fixture_page) == []
    assert f'<script src="{handout.MATHJAX_URL}"></script>' in fixture_page
    assert "$V(s) = \\max_a Q(s, a)$" in fixture_page  # left for MathJax to typeset


def test_external_fetches_finds_what_nbconvert_loads_by_default():
    page = '<script src="https://cdn.example/require.js"></script><img src="http://x/a.png">'
    assert external_fetches(page) == ["https://cdn.example/require.js", "http://x/a.png"]


# --- the course table ---------------------------------------------------------------------


def test_course_table_lists_every_notebook_once():
    rows = handout.course_table()
    assert [nb for nb, _ in rows] == [p.name for p in LECTURES]
    assert dict(rows)["01_bandits.ipynb"].startswith("(multi-armed) bandits")


def test_course_table_needs_the_section(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("# x\n\nno table here\n")
    with pytest.raises(ValueError, match="The notebooks"):
        handout.course_table(readme)


# --- the real notebooks (slow: built once, every student notebook run) ---------------------


def browser_suite_runs_it(config) -> bool:
    """The browser suite opens every lecture notebook in its student edition and runs it in
    JupyterLab, with the same checks (tests/browser/test_notebooks_browser.py): it runs under
    ``CI=true`` (where a missing Chromium fails it) or where Chromium and Playwright are here,
    unless ``-m`` leaves it out."""
    if "not browser" in (config.getoption("markexpr") or ""):
        return False
    if os.environ.get("CI", "").lower() == "true":
        return True
    return os.access(CHROMIUM, os.X_OK) and importlib.util.find_spec("playwright") is not None


@pytest.mark.handout
@pytest.mark.parametrize("name", [p.name for p in LECTURES])
def test_student_notebook_runs_top_to_bottom(request, name):
    """In a kernel, where the browser suite does not run the student edition in JupyterLab."""
    if browser_suite_runs_it(request.config):
        pytest.skip("the browser suite runs the student edition in JupyterLab")
    path = request.getfixturevalue("student_edition")[name]  # built only when it is run
    nb = nbformat.read(path, as_version=4)
    assert not left_in(nb)
    NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors, f"{name}: {errors[0].ename}: {errors[0].evalue}"
    said = [text_of(c.get("outputs", [])) for c in nb.cells]
    assert not unchecked_stubs(nb.cells, said), f"{name}: stubs not followed by a check"


def test_the_index_intro_is_the_readme_prose_not_its_badges():
    """The site's index opens with the README's first paragraph of prose; the launch badges
    above it are Markdown images that would show as raw text there."""
    from tools.handout import readme_intro

    intro = readme_intro()
    assert intro.startswith("A Jupyter lecture companion") and "[![" not in intro
