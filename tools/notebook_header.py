"""The header of every lecture notebook: launch links (Binder, Colab) and a guarded install.

    python -m tools.notebook_header [--check] [notebooks/*.ipynb]     (make headers)

Two cells at the top of each notebook, both tagged ``launch`` and skipped in the slideshow:

1. Markdown: "Launch" links that open the notebook on Binder (built from
   ``binder/environment.yml`` and ``binder/postBuild``) and on Colab (opened from the
   repository). Plain links, no badge images: a notebook opened offline fetches nothing.
2. Code (source collapsed): installs rlnotes from the repository with ``%pip`` only when
   ``import rlnotes`` fails, as on a hosted runtime; silent and instant when it is installed.

Idempotent: cells that are already as they should be are left alone (outputs and execution
counts kept), so running it twice changes nothing. ``--check`` only reports the notebooks that
lack the header (exit status 1). The repository comes from ``[project.urls] Repository`` in
pyproject.toml: change it there and run ``make headers`` again.
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
TAG = "launch"
BADGES_ID = "launch-links"
INSTALL_ID = "launch-install"
BRANCH = "main"


def repository_url(pyproject: Path = ROOT / "pyproject.toml") -> str:
    """``https://github.com/OWNER/NAME`` from pyproject.toml's ``[project.urls] Repository``."""
    urls = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"].get("urls", {})
    url = urls.get("Repository", "").rstrip("/")
    if not url.startswith("https://github.com/") or url.count("/") != 4:
        raise ValueError(
            f"[project.urls] Repository must be https://github.com/OWNER/NAME, got {url!r}"
        )
    return url


def launch_links(notebook: str, repo: str | None = None) -> dict[str, str]:
    """``{"Binder": url, "Colab": url}`` for ``notebooks/<notebook>`` of the repository."""
    repo = repo or repository_url()
    slug = repo.removeprefix("https://github.com/")
    path = f"notebooks/{Path(notebook).name}"
    return {
        "Binder": f"https://mybinder.org/v2/gh/{slug}/HEAD?urlpath=lab/tree/{path}",
        "Colab": f"https://colab.research.google.com/github/{slug}/blob/{BRANCH}/{path}",
    }


def install_source(repo: str | None = None) -> str:
    repo = repo or repository_url()
    return (
        "# Hosted runtimes (Binder, Colab): install rlnotes only if it is missing.\n"
        "try:\n"
        "    import rlnotes\n"
        "except ImportError:\n"
        f'    %pip install --quiet "rlnotes @ git+{repo}"'
    )


def badges_source(notebook: str, repo: str | None = None) -> str:
    links = launch_links(notebook, repo)
    parts = " · ".join(f"[{name}]({url})" for name, url in links.items())
    return f"**Launch** this notebook on {parts} (or run it locally: `make lab`)."


def header_cells(notebook: str, repo: str | None = None) -> list[nbformat.NotebookNode]:
    skip = {"slideshow": {"slide_type": "skip"}, "tags": [TAG]}
    badges = nbformat.v4.new_markdown_cell(badges_source(notebook, repo), id=BADGES_ID)
    badges.metadata.update(skip)
    install = nbformat.v4.new_code_cell(install_source(repo), id=INSTALL_ID)
    install.metadata.update(skip)
    install.metadata["jupyter"] = {"source_hidden": True}
    return [badges, install]


def _same(a: nbformat.NotebookNode, b: nbformat.NotebookNode) -> bool:
    return a.cell_type == b.cell_type and a.source == b.source and a.metadata == b.metadata


def with_header(nb: nbformat.NotebookNode, notebook: str, repo: str | None = None) -> bool:
    """Put the header cells at the top of ``nb`` (in place); True if anything changed."""
    wanted = header_cells(notebook, repo)
    current = nb.cells[: len(wanted)]
    if len(current) == len(wanted) and all(map(_same, current, wanted)):
        if not any(TAG in c.metadata.get("tags", []) for c in nb.cells[len(wanted) :]):
            return False
    rest = [c for c in nb.cells if TAG not in c.metadata.get("tags", [])]
    nb.cells = wanted + rest
    return True


def has_header(nb: nbformat.NotebookNode, notebook: str, repo: str | None = None) -> bool:
    copy = nbformat.from_dict(nb)
    return not with_header(copy, notebook, repo)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report missing headers")
    parser.add_argument("notebooks", nargs="*", type=Path)
    args = parser.parse_args(argv)
    paths = args.notebooks or sorted((ROOT / "notebooks").glob("*.ipynb"))
    repo = repository_url()
    missing = []
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        if args.check:
            if not has_header(nb, path.name, repo):
                missing.append(path)
        elif with_header(nb, path.name, repo):
            nbformat.write(nb, path)
            print(f"header written: {path}")
    if missing:
        print("no launch header (run make headers):", *map(str, missing), sep="\n  ")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
