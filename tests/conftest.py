"""Fixtures shared by the unit, handout and browser tests."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def student_edition() -> dict[str, Path]:
    """The student edition of every lecture notebook (``tools.handout``): name -> path. Written
    under the repository (a fresh ``build/student-edition-*/``, removed afterwards), so that the
    browser suite's JupyterLab, which serves the repository, can open it."""
    from tools import handout

    (REPO / "build").mkdir(exist_ok=True)
    out = Path(tempfile.mkdtemp(prefix="student-edition-", dir=REPO / "build"))
    written = handout.build_student(out)
    yield {p.name: p for p in written}
    shutil.rmtree(out, ignore_errors=True)
