"""The static site (make site) in headless Chromium, from file:// with the network cut.

The site is built once into a temporary folder; then index.html is opened and every link it
has is followed. Each page must

- show all its images: as many ``<img>`` as the student notebook has image outputs, each
  decoded (``complete`` and a non-zero natural size) and with alt text;
- render its math: MathJax (the site's own copy) has typeset every ``$...$``, with no TeX
  error and no ``$`` left in the rendered Markdown;
- log no page error or console error, and request nothing but files of the site (any other
  request is aborted and reported).

A failing page leaves a screenshot and its log under ``artifacts/browser/site_<page>.*``. No
Jupyter server is needed; the Chromium comes from the session's Playwright (conftest.py). The
site's own checks without a browser (its files, links, size) use the same build.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.browser.driver import launch_chromium
from tests.handout_checks import external_fetches
from tools import handout

PAGES = [Path(nb).stem for nb, _ in handout.course_table()]

#: What nbconvert writes when an image has no alt text: not a description.
NBCONVERT_NO_ALT = "No description has been provided for this image"
#: In the page: wait for MathJax 3 to finish its first typesetting pass.
PAGE_STATE = """async () => {
  if (window.MathJax) { await MathJax.startup.promise; }
  const markdown = [...document.querySelectorAll('.jp-RenderedMarkdown')];
  return {
    images: [...document.images].map(i => ({
      complete: i.complete, width: i.naturalWidth, height: i.naturalHeight, alt: i.alt})),
    math: document.querySelectorAll('mjx-container').length,
    mathErrors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
    dollars: markdown.filter(m => m.innerText.includes('$')).length,
  };
}"""


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    handout.build_site(out)
    return out


@pytest.mark.handout
def test_make_site_writes_a_small_self_contained_site(site):
    """``make site`` writes an index and one page per lecture notebook, in the course's order
    and linked from the index, that load nothing from outside (MathJax is copied in), under
    20 MB in all. No browser needed: it is here to build the site once for both."""
    names = ["index.html", *(f"{p.stem}.html" for p in handout.lecture_notebooks())]
    assert sorted(p.name for p in site.glob("*.html")) == sorted(names)
    index = (site / "index.html").read_text()
    assert re.findall(r'href="([^"]+\.html)"', index) == names[1:]
    for name in names:
        assert external_fetches((site / name).read_text()) == [], name
    assert (site / handout.MATHJAX_URL).is_file()
    size = handout.folder_size(site)
    assert size < 20e6, f"the site is {size / 1e6:.1f} MB"


@pytest.fixture(scope="module")
def site_browser(playwright_instance, tmp_path_factory):
    """A Chromium context that lets only file:// requests through (the others are logged)."""
    context = launch_chromium(playwright_instance, tmp_path_factory.mktemp("site-profile"))
    context.set_default_timeout(30_000)
    context.outside = []

    def only_files(route):
        if route.request.url.startswith("file://"):
            route.continue_()
        else:
            context.outside.append(route.request.url)
            route.abort()

    context.route("**/*", only_files)
    yield context
    context.close()


class SitePage:
    """One page of the site, with everything it logged."""

    def __init__(self, context, url: str):
        self.page = context.new_page()
        self.log: list[str] = []
        self.page.on("pageerror", lambda err: self.log.append(f"pageerror: {err}"))
        self.page.on(
            "console",
            lambda msg: (
                self.log.append(f"console {msg.type}: {msg.text}") if msg.type == "error" else None
            ),
        )
        self.page.on("requestfailed", lambda r: self.log.append(f"failed: {r.url}"))
        self.page.goto(url)
        self.page.wait_for_load_state("load")


@pytest.fixture
def open_page(request, site_browser, artifacts):
    """Open a site page; on failure save its screenshot and log into artifacts/browser/."""
    opened: list[tuple[str, SitePage]] = []

    def _open(url: str) -> SitePage:
        page = SitePage(site_browser, url)
        opened.append((url, page))
        return page

    yield _open
    failed = getattr(request.node, "rep_call", None)
    for _, page in opened:
        if failed is not None and failed.failed:
            stem = "site_" + Path(page.page.url).stem
            page.page.screenshot(path=str(artifacts / f"{stem}.png"), full_page=True)
            (artifacts / f"{stem}.log").write_text("\n".join(page.log) + "\n")
        page.page.close()


def expected_images(name: str) -> int:
    """Image outputs the page must show: those of the student notebook (widgets shown as
    their stored image)."""
    nb = handout.student_notebook(handout.NOTEBOOKS / f"{name}.ipynb")
    return sum(
        "image/png" in out.get("data", {})
        for cell in nb.cells
        if handout.SITE_REMOVED_TAGS.isdisjoint(cell.metadata.get("tags", []))
        for out in cell.get("outputs", [])
    )


@pytest.mark.browser
def test_index_links_every_notebook_page(site, open_page, site_browser):
    index = open_page((site / "index.html").as_uri())
    hrefs = index.page.eval_on_selector_all("a[href]", "as => as.map(a => a.href)")
    assert [Path(h).stem for h in hrefs] == PAGES
    assert all(h.startswith("file://") for h in hrefs)
    assert index.log == [] and site_browser.outside == []


@pytest.mark.browser
@pytest.mark.parametrize("name", PAGES)
def test_page_shows_its_images_and_math(site, open_page, site_browser, name):
    index = open_page((site / "index.html").as_uri())
    index.page.click(f"a[href='{name}.html']")
    index.page.wait_for_load_state("load")
    assert Path(index.page.url).name == f"{name}.html"
    state = index.page.evaluate(PAGE_STATE)
    imgs = state["images"]
    assert len(imgs) == expected_images(name)
    broken = [i for i in imgs if not (i["complete"] and i["width"] > 0 and i["height"] > 0)]
    assert not broken, f"{name}: images not decoded: {broken}"
    no_alt = [i for i in imgs if not i["alt"].strip() or i["alt"] == NBCONVERT_NO_ALT]
    assert not no_alt, f"{name}: {len(no_alt)} images without alt text"
    assert state["math"] > 0 and state["mathErrors"] == 0, state
    assert state["dollars"] == 0, f"{name}: {state['dollars']} Markdown cells show a raw $"
    assert index.log == [], f"{name}: " + "\n".join(index.log)
    assert site_browser.outside == [], f"requests outside the site: {site_browser.outside}"
