"""Browser suite: a real JupyterLab (rlnotes.cli.labserver.LabServer) in headless Chromium.

One server (on the repo root, so ``notebooks/`` and ``tests/browser/fixtures/`` are reachable)
and one Chromium (fresh profile) per session; one JupyterLab page for the tests (a new one after
a failure), every kernel shut down after each test.
Without ``/usr/bin/chromium`` or the ``playwright`` package the tests skip locally, and fail
under ``CI=true``. A failing test leaves a screenshot and its browser console under
``artifacts/browser/``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from rlnotes.cli.labserver import LabServer
from tests.browser.driver import BROWSER_SETTINGS, CHROMIUM, LabPage, launch_chromium

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "artifacts" / "browser"
FIXTURE = REPO / "tests" / "browser" / "fixtures" / "slider_fixture.ipynb"

# the fixture notebook is driven by the browser tests, not collected by nbval
collect_ignore_glob = ["fixtures/*"]

#: Console messages that are not problems of ours. Empty on purpose: add a regex with a reason.
BENIGN_CONSOLE: tuple[str, ...] = ()


def lecture_notebooks() -> list[Path]:
    """Every ``notebooks/*.ipynb`` (globbed at collection time); ``RLNOTES_BROWSER_NOTEBOOKS``
    may give another glob relative to the repo root (it must stay inside the served root)."""
    pattern = os.environ.get("RLNOTES_BROWSER_NOTEBOOKS", "notebooks/*.ipynb")
    return sorted(p for p in REPO.glob(pattern) if ".ipynb_checkpoints" not in p.parts)


def all_notebooks() -> list[Path]:
    """The fixture first (so the suite is never empty), then the lecture notebooks."""
    return [FIXTURE, *lecture_notebooks()]


def pytest_generate_tests(metafunc):
    """A test asking for ``notebook`` runs once per notebook (the fixture first)."""
    if "notebook" in metafunc.fixturenames:
        metafunc.parametrize("notebook", all_notebooks(), ids=lambda p: p.stem)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


@pytest.fixture(scope="session")
def benign_console() -> tuple[str, ...]:
    return BENIGN_CONSOLE


def _unavailable(message: str) -> None:
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"CI=true and the browser suite cannot run: {message}", pytrace=False)
    pytest.skip(message)


@pytest.fixture(scope="session")
def playwright_instance():
    if not os.access(CHROMIUM, os.X_OK):
        _unavailable(f"{CHROMIUM} not found: apt-get install chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("the playwright package is missing: pip install playwright")
    pw = sync_playwright().start()
    yield pw
    pw.stop()


@pytest.fixture(scope="session")
def lab_server(playwright_instance, tmp_path_factory):
    ipython_dir = tmp_path_factory.mktemp("ipython")  # no user profile / startup files
    with LabServer(
        REPO,
        expose_app=True,
        settings_overrides=BROWSER_SETTINGS,
        env={"IPYTHONDIR": str(ipython_dir)},
    ) as server:
        yield server


@pytest.fixture(scope="session")
def browser_context(playwright_instance, lab_server, tmp_path_factory):
    context = launch_chromium(playwright_instance, tmp_path_factory.mktemp("chromium-profile"))
    context.set_default_timeout(30_000)
    yield context
    context.close()


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    report = yield
    setattr(item, f"rep_{report.when}", report)
    return report


@pytest.fixture(scope="session")
def _lab_pages():
    """The page the ``lab`` tests share (JupyterLab loads once, ``LabPage.open`` switches
    documents in it); a test that fails drops it, so the next one starts on a fresh page."""
    pages: list[LabPage] = []
    yield pages
    for lab_page in pages:
        lab_page.page.close()


@pytest.fixture
def lab(request, browser_context, lab_server, _lab_pages):
    """A LabPage (the shared page); on failure: screenshot + console log into
    artifacts/browser/, and the page is closed. Every kernel is shut down after each test."""
    if not _lab_pages:
        _lab_pages.append(LabPage(browser_context.new_page(), lab_server))
    lab_page = _lab_pages[0]
    yield lab_page
    failed = any(
        getattr(request.node, f"rep_{when}", None) is not None
        and getattr(request.node, f"rep_{when}").failed
        for when in ("setup", "call")
    )
    if failed:
        save_artifacts(lab_page, request.node.nodeid, lab_server)
        _lab_pages.pop().page.close()
    lab_server.shutdown_kernels()


def artifact_stem(nodeid: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", nodeid.split("::", 1)[-1]).strip("_")


def save_artifacts(lab_page: LabPage, nodeid: str, server: LabServer) -> None:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    stem = artifact_stem(nodeid)
    try:
        lab_page.page.screenshot(path=str(ARTIFACTS / f"{stem}.png"), full_page=True)
    except Exception as err:  # a crashed page still gets its log
        lab_page.console.append(("screenshot-failed", repr(err)))
    lines = [f"{kind}: {text}" for kind, text in lab_page.console]
    lines += ["", "--- server log (tail) ---", server.log_tail(60)]
    (ARTIFACTS / f"{stem}.console.log").write_text("\n".join(lines) + "\n")
