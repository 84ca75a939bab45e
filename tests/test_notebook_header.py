"""The notebooks' launch header (tools/notebook_header.py, make headers)."""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
import pytest
from IPython.core.inputtransformer2 import TransformerManager

from tools import notebook_header as header

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
REPO = "https://github.com/someone/rlnotes"


class FakeShell:
    """Stands for IPython: records the magics the cell runs instead of running them."""

    def __init__(self):
        self.magics: list[tuple[str, str]] = []

    def run_line_magic(self, name, line, _stack_depth=1):
        self.magics.append((name, line))


def run_install_cell(monkeypatch, importable: bool) -> FakeShell:
    """Run the guarded install cell as IPython would (magics transformed), pip recorded."""
    code = TransformerManager().transform_cell(header.install_source(REPO))
    shell = FakeShell()
    if not importable:
        monkeypatch.setitem(sys.modules, "rlnotes", None)  # import rlnotes -> ImportError
    exec(compile(code, "install-cell", "exec"), {"get_ipython": lambda: shell})
    return shell


def test_install_cell_runs_no_pip_when_rlnotes_imports(monkeypatch):
    assert run_install_cell(monkeypatch, importable=True).magics == []


def test_install_cell_installs_from_the_repository_when_rlnotes_is_missing(monkeypatch):
    magics = run_install_cell(monkeypatch, importable=False).magics
    assert magics == [("pip", f'install --quiet "rlnotes @ git+{REPO}"')]


def test_launch_links_open_the_notebook_on_binder_and_colab():
    links = header.launch_links("05_q_learning.ipynb", REPO)
    assert links == {
        "Binder": "https://mybinder.org/v2/gh/someone/rlnotes/HEAD"
        "?urlpath=lab/tree/notebooks/05_q_learning.ipynb",
        "Colab": "https://colab.research.google.com/github/someone/rlnotes/blob/main/"
        "notebooks/05_q_learning.ipynb",
    }


def test_repository_url_must_be_a_github_repository(tmp_path):
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text('[project]\nname = "x"\n[project.urls]\nRepository = "https://x.org/a"\n')
    with pytest.raises(ValueError, match="Repository must be https://github.com/OWNER/NAME"):
        header.repository_url(pyproject)


def small_notebook() -> nbformat.NotebookNode:
    return nbformat.v4.new_notebook(
        cells=[nbformat.v4.new_markdown_cell("# Title"), nbformat.v4.new_code_cell("1 + 1")]
    )


def test_with_header_is_idempotent():
    nb = small_notebook()
    assert header.with_header(nb, "x.ipynb", REPO) is True
    once = nbformat.writes(nb)
    assert header.with_header(nb, "x.ipynb", REPO) is False
    assert nbformat.writes(nb) == once
    assert [c.source for c in nb.cells[2:]] == ["# Title", "1 + 1"]


def test_with_header_replaces_an_outdated_header():
    nb = small_notebook()
    header.with_header(nb, "x.ipynb", "https://github.com/old/rlnotes")
    assert header.with_header(nb, "x.ipynb", REPO) is True
    assert len(nb.cells) == 4 and REPO in nb.cells[1].source


def test_header_cells_are_skipped_in_the_slideshow_and_collapsed():
    badges, install = header.header_cells("x.ipynb", REPO)
    for cell in (badges, install):
        assert cell.metadata["slideshow"] == {"slide_type": "skip"}
        assert cell.metadata["tags"] == [header.TAG]
    assert install.metadata["jupyter"] == {"source_hidden": True}
    assert "https://" in badges.source and "![" not in badges.source  # links, no fetched image


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_notebook_has_the_header(path):
    nb = nbformat.read(path, as_version=4)
    assert header.has_header(nb, path.name), f"{path.name}: run make headers"
    install = nb.cells[1]
    assert install.outputs == [], f"{path.name}: the install cell must stay silent"


def test_readme_badges_point_at_the_repository():
    readme = (ROOT / "README.md").read_text()
    links = header.launch_links("00_mdp_recap.ipynb")
    assert f"({links['Colab']})" in readme
    assert f"({links['Binder'].split('?')[0]}?urlpath=lab/tree/notebooks)" in readme
