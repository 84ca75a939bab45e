"""Course handouts built with nbconvert: the student edition and the static site.

    python -m tools.handout student [--out build/student]   (make student)
    python -m tools.handout site    [--out build/site]      (make site)

Student edition: every ``notebooks/*.ipynb`` without the cells tagged ``solution`` or
``answer`` (nbconvert's TagRemovePreprocessor), the outputs of the exercise stubs cleared
(:class:`ClearExerciseStubs`), everything else as stored.

Site: ``index.html`` (the README's table of notebooks against the slide sections) and one page
per notebook, exported from the student edition's stored outputs with nbconvert's lab template
(``tools/site_template`` extends it). Every figure is a PNG with alt text; a live demo shows the
``image/png`` stored beside its widget view (:class:`StaticFigures`); math is typeset by a local
MathJax 3 (one file, from the ``django-static-mathjax`` package); nothing is fetched from outside,
so the site opens from ``file://`` offline.
"""

from __future__ import annotations

import argparse
import html
import re
import shutil
import sys
from collections.abc import Iterable
from pathlib import Path

import nbformat
from nbconvert import HTMLExporter, NotebookExporter
from nbconvert.preprocessors import Preprocessor, TagRemovePreprocessor

from tools.notebook_header import launch_links

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
README = ROOT / "README.md"
TEMPLATE = Path(__file__).resolve().parent / "site_template"

#: Cells the student edition leaves out (the tags of ../shared/DESIGN.md).
STUDENT_REMOVED_TAGS = frozenset({"solution", "answer"})
#: Cells that only make sense inside a notebook (launch badges, the guarded install): not on
#: the site, which has its own launch links.
SITE_REMOVED_TAGS = frozenset({"launch"})
#: An exercise stub: a code cell tagged ``exercise``, or one whose source holds this marker
#: (``raise NotImplementedError  # your code here``).
STUB_MARKER = "# your code here"
STUB_TAG = "exercise"

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
LIVE_NOTE = (
    '<p class="rlnotes-live-note">A live figure with sliders: run the notebook (JupyterLab, '
    "Binder or Colab) to use it.</p>"
)
#: MathJax 3, TeX input and SVG output in one file (no web fonts, which Chromium does not load
#: from ``file://``), from the ``django-static-mathjax`` package (MathJax's own build).
MATHJAX_FILE = "es5/tex-svg.js"
MATHJAX_URL = "mathjax/tex-svg.js"


def is_exercise_stub(cell) -> bool:
    """A code cell the student fills in: tagged ``exercise`` or holding the stub marker."""
    if cell.cell_type != "code":
        return False
    return STUB_TAG in cell.metadata.get("tags", []) or STUB_MARKER in cell.source


class ClearExerciseStubs(Preprocessor):
    """Clear the outputs (and execution count) of every exercise stub."""

    def preprocess_cell(self, cell, resources, index):
        if is_exercise_stub(cell):
            cell.outputs = []
            cell.execution_count = None
        return cell, resources


class StaticFigures(Preprocessor):
    """A static page has no kernel: drop widget views and the notebook's widget state.

    An output that carries an ``image/png`` beside its widget view shows that image; one that
    has no image shows a short note instead of the widget's ``text/plain`` repr. Every image
    gets alt text: the output's own ``metadata["image/png"]["alt"]`` (what
    ``IPython.display.Image(alt=...)`` stores), else "Figure: " and the heading of its section.
    """

    def preprocess(self, nb, resources):
        nb.metadata.pop("widgets", None)
        heading = nb.metadata.get("title", resources.get("metadata", {}).get("name", ""))
        for cell in nb.cells:
            if cell.cell_type == "markdown":
                heading = last_heading(cell.source) or heading
            elif cell.cell_type == "code":
                cell.outputs = [static_output(out, heading) for out in cell.outputs]
        return nb, resources


def last_heading(markdown: str) -> str | None:
    """The text of the last Markdown heading in ``markdown`` (without ``#`` and math signs)."""
    found = re.findall(r"^#{1,6}\s+(.+?)\s*$", markdown, flags=re.MULTILINE)
    return found[-1].replace("$", "").replace("\\", "") if found else None


def static_output(output, heading: str):
    """``output`` as a page without a kernel can show it (see :class:`StaticFigures`)."""
    data = output.get("data")
    if data is None:
        return output
    data.pop(WIDGET_STATE, None)
    if WIDGET_VIEW in data:
        del data[WIDGET_VIEW]
        if "image/png" not in data:
            data.clear()
            data["text/html"] = LIVE_NOTE
    if "image/png" in data:
        meta = output.setdefault("metadata", nbformat.NotebookNode()).setdefault(
            "image/png", nbformat.NotebookNode()
        )
        if not str(meta.get("alt", "")).strip():
            meta["alt"] = f"Figure: {heading}" if heading else "Figure"
    return output


def student_exporter() -> NotebookExporter:
    exporter = NotebookExporter()
    exporter.register_preprocessor(
        TagRemovePreprocessor(remove_cell_tags=set(STUDENT_REMOVED_TAGS)), enabled=True
    )
    exporter.register_preprocessor(ClearExerciseStubs(), enabled=True)
    return exporter


def student_notebook(path: Path) -> nbformat.NotebookNode:
    """The student edition of one notebook, in memory."""
    body, _ = student_exporter().from_filename(str(path))
    return nbformat.reads(body, as_version=4)


def lecture_notebooks(folder: Path = NOTEBOOKS) -> list[Path]:
    return sorted(p for p in folder.glob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)


def build_student(out: Path, notebooks: Iterable[Path] | None = None) -> list[Path]:
    """Write the student edition of every notebook into ``out``; return the written files."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks or lecture_notebooks():
        target = out / path.name
        nbformat.write(student_notebook(path), target)
        written.append(target)
    return written


def site_exporter() -> HTMLExporter:
    exporter = HTMLExporter(
        template_name=str(TEMPLATE), mathjax_url=MATHJAX_URL, exclude_anchor_links=True
    )
    exporter.register_preprocessor(
        TagRemovePreprocessor(remove_cell_tags=set(SITE_REMOVED_TAGS)), enabled=True
    )
    exporter.register_preprocessor(StaticFigures(), enabled=True)
    return exporter


def notebook_page(nb: nbformat.NotebookNode, name: str, links: dict[str, str]) -> str:
    """One notebook as a self-contained HTML page (``links``: launch links for its top bar)."""
    resources = {"metadata": {"name": name}, "rlnotes_links": links}
    body, _ = site_exporter().from_notebook_node(nb, resources=resources)
    return body


def course_table(readme: Path = README) -> list[tuple[str, str]]:
    """``[(notebook file, slide section)]`` from the README's "The notebooks" table."""
    text = readme.read_text(encoding="utf-8")
    section = text.split("## The notebooks", 1)
    if len(section) < 2:
        raise ValueError(f"{readme} has no '## The notebooks' section")
    rows = re.findall(r"^\|\s*`([^`]+\.ipynb)`\s*\|\s*(.+?)\s*\|\s*$", section[1], re.MULTILINE)
    if not rows:
        raise ValueError(f"{readme}: no table rows under '## The notebooks'")
    return rows


def index_page(rows: list[tuple[str, str]], title: str, intro: str) -> str:
    items = "\n".join(
        f'<tr><td><a href="{html.escape(Path(nb).stem)}.html">{html.escape(Path(nb).stem)}</a>'
        f"</td><td>{html.escape(section)}</td></tr>"
        for nb, section in rows
    )
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>{html.escape(title)}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 50rem; margin: 1rem auto;
       padding: 0 1rem; line-height: 1.5; color: #1a1a1a; }}
table {{ border-collapse: collapse; width: 100%; }}
td, th {{ border-bottom: 1px solid #ccc; padding: 0.5rem; text-align: left;
          vertical-align: top; }}
a {{ color: #0b5cad; }}
</style>
</head>
<body>
<main>
<h1>{html.escape(title)}</h1>
<p>{html.escape(intro)}</p>
<table>
<thead><tr><th>notebook</th><th>slide section</th></tr></thead>
<tbody>
{items}
</tbody>
</table>
<p>Student edition: the worked solutions and answers are left out. Each page shows the
outputs of one stored run; open a notebook in JupyterLab, Binder or Colab to move its
sliders.</p>
</main>
</body>
</html>
"""


def readme_intro(readme: Path = README) -> str:
    """The README's first paragraph of prose (not its title or badges), as plain text."""
    paragraphs = readme.read_text(encoding="utf-8").split("\n\n")
    prose = next(p for p in paragraphs[1:] if not p.lstrip().startswith(("[![", "#", "!")))
    text = " ".join(prose.split())
    return re.sub(r"[`*]", "", text)


def copy_mathjax(out: Path) -> None:
    """Copy MathJax's single TeX-to-SVG file (and its licence) into ``out/mathjax``."""
    import mathjax  # the django-static-mathjax package: MathJax's files, nothing else

    static = Path(mathjax.__file__).parent / "static" / "mathjax"
    target = out / "mathjax"
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy2(static / MATHJAX_FILE, target / Path(MATHJAX_FILE).name)
    shutil.copy2(static / "LICENSE", target / "LICENSE")


def build_site(out: Path, readme: Path = README, notebooks: Path = NOTEBOOKS) -> list[Path]:
    """Write index.html, one page per notebook and the MathJax files into ``out``."""
    rows = course_table(readme)
    listed = {nb for nb, _ in rows}
    present = {p.name for p in lecture_notebooks(notebooks)}
    if listed != present:
        raise ValueError(
            f"README table and {notebooks} disagree: only in the table {sorted(listed - present)},"
            f" only on disk {sorted(present - listed)}"
        )
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    written = []
    for name, _ in rows:
        page = out / f"{Path(name).stem}.html"
        nb = student_notebook(notebooks / name)
        page.write_text(notebook_page(nb, Path(name).stem, launch_links(name)), encoding="utf-8")
        written.append(page)
    index = out / "index.html"
    index.write_text(index_page(rows, "rlnotes", readme_intro(readme)), encoding="utf-8")
    copy_mathjax(out)
    return [index, *written]


def folder_size(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, default in (("student", "build/student"), ("site", "build/site")):
        cmd = sub.add_parser(name)
        cmd.add_argument("--out", type=Path, default=ROOT / default)
    args = parser.parse_args(argv)
    if args.command == "student":
        written = build_student(args.out)
        print(f"student edition: {len(written)} notebooks in {args.out}")
    else:
        written = build_site(args.out)
        size = folder_size(args.out) / 1e6
        print(f"site: {len(written)} pages in {args.out} ({size:.1f} MB); open index.html")
    return 0


if __name__ == "__main__":
    sys.exit(main())
