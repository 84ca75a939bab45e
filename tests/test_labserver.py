"""rlnotes.cli.labserver: what a LabServer computes without starting (the server itself is
started by the browser suite, tests/browser/)."""

from __future__ import annotations

import pytest

from rlnotes.cli.labserver import LabServer


def test_paths_and_urls_of_a_notebook(tmp_path):
    """A notebook under the root, named relative or absolute, is the same Lab path; the URL
    quotes it and carries the token (and ``reset`` unless asked not to)."""
    (tmp_path / "notebooks").mkdir()
    server = LabServer(tmp_path, port=9999, token="t0k")
    inside = tmp_path / "notebooks" / "a b.ipynb"
    assert server.relative("notebooks/a b.ipynb") == "notebooks/a b.ipynb"
    assert server.relative(inside) == "notebooks/a b.ipynb"
    assert server.notebook_url(inside) == (
        "http://127.0.0.1:9999/lab/tree/notebooks/a%20b.ipynb?token=t0k&reset"
    )
    assert server.notebook_url("x.ipynb", reset=False) == (
        "http://127.0.0.1:9999/lab/tree/x.ipynb?token=t0k"
    )


def test_a_path_outside_the_root_is_refused(tmp_path):
    (tmp_path / "root").mkdir()
    server = LabServer(tmp_path / "root", port=9999)
    with pytest.raises(ValueError, match=r"path '.*other\.ipynb' is not inside root_dir"):
        server.relative(tmp_path / "other.ipynb")
