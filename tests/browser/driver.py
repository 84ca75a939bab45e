"""Drive a JupyterLab page in headless Chromium: for the browser tests and the widget benchmark.

Nothing here imports Playwright (a test dependency): callers pass a Playwright object or page.
The server side is :mod:`rlnotes.cli.labserver`.
"""

from __future__ import annotations

import ast
import json
import os
import re
import time
from typing import Any

from rlnotes.cli.labserver import LabServer

CHROMIUM = os.environ.get("RLNOTES_CHROMIUM", "/usr/bin/chromium")  # where apt puts it
#: Without these the closed network makes headless Chromium misbehave (shared recipe).
CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
#: Settings for servers driven by a browser: never write the notebooks under test (autosave off;
#: the tests never save), and keep every cell in the DOM (no virtual scrolling of cells).
BROWSER_SETTINGS: dict[str, dict[str, Any]] = {
    "@jupyterlab/docmanager-extension:plugin": {"autosave": False},
    "@jupyterlab/notebook-extension:tracker": {"windowingMode": "none"},
}
DECK_PLUGIN = "jupyterlab-slideshow:plugin"

SELECTORS = {
    "kernel_idle": ".jp-NotebookPanel .jp-Notebook-ExecutionIndicator[data-status='idle']",
    "menu_label": ".lm-MenuBar-itemLabel",
    "run_all": ".lm-Menu-item[data-command='runmenu:run-all']",
    "slider": ".jp-OutputArea-output .widget-slider",
    "handle": "[role='slider']",
    "readout": ".widget-readout",
    "deck_toggle": "[data-command='deck:toggle']",
    "presenting": "body[data-jp-deck-mode='presenting']",
}


def launch_chromium(playwright: Any, user_data_dir: str | os.PathLike[str], **kwargs: Any) -> Any:
    """A headless Chromium context with a fresh profile (``launch_persistent_context``)."""
    options: dict[str, Any] = {
        "executable_path": CHROMIUM,
        "headless": True,
        "args": list(CHROMIUM_ARGS),
        "viewport": {"width": 1280, "height": 900},
    }
    options.update(kwargs)
    return playwright.chromium.launch_persistent_context(str(user_data_dir), **options)


# Kernel side, run silently before "Run All": records every traceback IPython shows (cells,
# Output widgets, interact: all go through ``_showtraceback``) and every error logged by the comm
# layer (an exception in a widget callback is only logged there), and counts live slider models.
KERNEL_HOOK = r"""
def _rlnotes_install_hook():
    import json, logging, sys
    ip = get_ipython()
    if getattr(ip, "_rlnotes_errors", None) is not None:
        return
    errors = ip._rlnotes_errors = []
    original = ip._showtraceback

    def _showtraceback(etype, evalue, stb):
        errors.append({"ename": getattr(etype, "__name__", str(etype)), "evalue": str(evalue),
                       "source": "traceback"})
        return original(etype, evalue, stb)

    class _Handler(logging.Handler):
        def emit(self, record):
            exc = record.exc_info[1] if record.exc_info else None
            errors.append({"ename": type(exc).__name__ if exc else "logged error",
                           "evalue": str(exc) if exc else record.getMessage(),
                           "source": record.getMessage()})

    def _report():
        mod = sys.modules.get("ipywidgets.widgets.widget")
        live = list(getattr(mod, "_instances", {}).values())
        sliders = sum(1 for w in live if getattr(w, "_view_module", None) == "@jupyter-widgets/"
                      "controls" and str(getattr(w, "_view_name", "")).endswith("SliderView"))
        return json.dumps({"errors": errors, "sliders": sliders})

    ip._showtraceback = _showtraceback
    ip._rlnotes_report = _report
    handler = _Handler(logging.ERROR)
    for name in ("Comm", "ipykernel.comm"):
        logging.getLogger(name).addHandler(handler)
_rlnotes_install_hook()
del _rlnotes_install_hook
"""

# Page side: state of the open notebook, message counting, slider helpers, the redraw timer.
PAGE_HELPERS = r"""
(sliderSelector) => {
  const app = window.jupyterapp;
  const panel = app.shell.currentWidget;
  const kernel = panel.sessionContext.session.kernel;
  const rl = window.__rlnotes = {panel, kernel, sent: new Set(), done: new Set(), replies: [],
                                 last: performance.now(), sliders: []};
  kernel.anyMessage.connect((_, args) => {
    const m = args.msg, type = m.header.msg_type;
    if (args.direction === 'send' && type === 'execute_request' && !m.content.silent) {
      rl.sent.add(m.header.msg_id); rl.last = performance.now();
    } else if (args.direction === 'recv' && type === 'status') {
      rl.last = performance.now();
    } else if (args.direction === 'recv' && type === 'execute_reply'
               && rl.sent.has(m.parent_header.msg_id)) {
      rl.done.add(m.parent_header.msg_id); rl.last = performance.now();
      rl.replies.push({status: m.content.status, ename: m.content.ename || null});
    }
  });
  rl.exec = async (code, expressions) => {
    const future = kernel.requestExecute({code, silent: true, store_history: false,
      user_expressions: expressions || {}, allow_stdin: false, stop_on_error: false});
    const reply = await future.done;
    return reply.content;
  };
  rl.codeCells = () => {
    const cells = panel.content.model.cells; let n = 0;
    for (let i = 0; i < cells.length; i++) {
      const c = cells.get(i);
      if (c.type === 'code' && c.sharedModel.getSource().trim() !== '') n++;
    }
    return n;
  };
  rl.runDone = (n) => rl.sent.size >= n && rl.done.size >= rl.sent.size
      && kernel.status === 'idle' && performance.now() - rl.last > 300;
  rl.errorOutputs = () => {
    const cells = panel.content.model.cells; const out = [];
    for (let i = 0; i < cells.length; i++) {
      const c = cells.get(i);
      if (c.type !== 'code') continue;
      const tags = c.getMetadata('tags') || [];
      for (const o of c.outputs.toJSON()) {
        if (o.output_type === 'error') {
          out.push({cell: i, ename: o.ename, evalue: o.evalue,
                    allowed: tags.includes('raises-exception')});
        }
      }
    }
    return out;
  };
  rl.streamTexts = () => {
    const cells = panel.content.model.cells; const out = [];
    for (let i = 0; i < cells.length; i++) {
      const c = cells.get(i);
      const outs = c.type === 'code' ? c.outputs.toJSON() : [];
      out.push(outs.filter((o) => o.output_type === 'stream')
        .map((o) => Array.isArray(o.text) ? o.text.join('') : o.text).join(''));
    }
    return out;
  };
  rl.findSliders = () => (rl.sliders = [...document.querySelectorAll(sliderSelector)]).length;
  rl.area = (s) => s.closest('.jp-Cell-outputArea') || s.closest('.jp-OutputArea');
  rl.srcs = (area) => [...area.querySelectorAll('img')].map((e) => e.src);
  rl.state = (i) => {
    const s = rl.sliders[i], area = rl.area(s);
    const handle = s.querySelector("[role='slider']"), readout = s.querySelector('.widget-readout');
    const rest = area.cloneNode(true);
    rest.querySelectorAll('.widget-slider').forEach((e) => e.remove());
    const rect = s.getBoundingClientRect();
    return {
      readout: readout && readout.offsetParent !== null ? readout.textContent
               : handle && handle.getAttribute('aria-valuetext'),
      imgs: rl.srcs(area), text: rest.textContent,
      description: (s.querySelector('.widget-label') || {}).textContent || '',
      atMax: !!handle && handle.getAttribute('aria-valuenow') !== null
             && handle.getAttribute('aria-valuenow') === handle.getAttribute('aria-valuemax'),
      cell: [...panel.content.widgets].findIndex((w) => w.node.contains(s)),
      disabled: !handle || s.querySelector('.noUi-target[disabled]') !== null,
      visible: rect.width > 0 && rect.height > 0 && s.offsetParent !== null
               && getComputedStyle(s).visibility !== 'hidden',  // the deck hides other slides
    };
  };
  rl.changed = (i, before) => {
    const now = rl.state(i);
    return before.imgs.length ? now.imgs.length > 0
                                && JSON.stringify(now.imgs) !== JSON.stringify(before.imgs)
                              : now.text !== before.text;
  };
  rl.startTimer = (i) => {
    if (rl.stopTimer) rl.stopTimer();
    const s = rl.sliders[i], area = rl.area(s);
    const t = rl.timer = {t0: null, t1: null, t2: null, before: ''};
    const onKey = (e) => {
      if (!s.contains(e.target)) return;
      t.t0 = performance.now(); t.t1 = null; t.t2 = null; t.before = JSON.stringify(rl.srcs(area));
    };
    const observer = new MutationObserver(() => {
      if (t.t0 === null || t.t1 !== null) return;
      const imgs = [...area.querySelectorAll('img')];
      const now = JSON.stringify(imgs.map((e) => e.src));
      if (!imgs.length || now === t.before) return;
      t.t1 = performance.now();
      const before = JSON.parse(t.before);
      const fresh = imgs.find((e) => !before.includes(e.src)) || imgs[0];
      fresh.decode().then(() => { t.t2 = performance.now(); }, () => { t.t2 = t.t1; });
    });
    document.addEventListener('keydown', onKey, true);
    observer.observe(area, {subtree: true, childList: true, attributes: true,
                            attributeFilter: ['src']});
    rl.stopTimer = () => { document.removeEventListener('keydown', onKey, true);
                           observer.disconnect(); rl.stopTimer = null; };
  };
  return true;
}
"""

PANEL_READY = r"""
(path) => {
  const app = window.jupyterapp;
  const w = app && app.shell.currentWidget;
  if (!w || !w.content || !w.content.model || !w.sessionContext) return false;
  if (!w.context || w.context.path !== path) return false;
  const k = w.sessionContext.session && w.sessionContext.session.kernel;
  return !!k && k.status === 'idle' && k.connectionStatus === 'connected';
}
"""

#: In a page that already shows JupyterLab (a page load costs some 2.5 s on these machines;
#: the suite opens ten notebooks): leave the deck, discard every open document (no "save
#: changes?" dialog: the tests never save).
CLOSE_DOCUMENTS = r"""
async () => {
  const app = window.jupyterapp;
  if (document.body.dataset.jpDeckMode === 'presenting') await app.commands.execute('deck:stop');
  for (const w of [...app.shell.widgets('main')]) {
    if (w.context && w.context.model) w.context.model.dirty = false;
    w.dispose();
  }
}
"""


class LabPage:
    """One notebook open in JupyterLab in a Playwright page (server started with expose_app).

    ``open`` -> ``run_all`` -> ``cell_errors`` / ``kernel_report`` / ``find_sliders`` ->
    ``move_slider``; ``console_errors`` collects the browser console.
    """

    def __init__(self, page: Any, server: LabServer, timeout: float = 60.0) -> None:
        self.page = page
        self.server = server
        self.timeout_ms = timeout * 1000
        self.console: list[tuple[str, str]] = []
        page.on("console", lambda msg: self.console.append((msg.type, msg.text)))
        page.on("pageerror", lambda err: self.console.append(("pageerror", str(err))))

    # -- opening and running
    def open(self, path: str | os.PathLike[str]) -> None:
        """Open ``path`` alone, deck off, wait for an idle kernel, install hooks. The first
        call loads JupyterLab (``?reset``: no other document open); later ones, in the same
        page, close what is open (``CLOSE_DOCUMENTS``) and open ``path``."""
        relpath = self.server.relative(path)
        if self.page.evaluate("() => !!(window.jupyterapp && window.jupyterapp.shell)"):
            self.page.evaluate(CLOSE_DOCUMENTS)
            self.console.clear()  # from here on, this notebook's messages only
            self.page.evaluate(
                "async (path) => { await window.jupyterapp.commands.execute("
                "'docmanager:open', {path}); }",
                relpath,
            )
        else:
            self.console.clear()
            self.server.api(f"lab/api/settings/{DECK_PLUGIN}", "PUT", {"raw": "{}"})
            self.page.goto(self.server.notebook_url(relpath))
        try:
            self.page.wait_for_function(
                PANEL_READY, arg=relpath, polling=100, timeout=self.timeout_ms
            )
        except Exception as err:
            if "Timeout" not in type(err).__name__:
                raise
            dialog = self.page.evaluate(
                "() => (document.querySelector('.jp-Dialog') || {}).innerText || 'none'"
            )
            raise RuntimeError(
                f"{path}: no notebook with an idle kernel after {self.timeout_ms / 1000:.0f} s "
                f"(a missing kernelspec asks 'Select Kernel'); dialog: {dialog!r}"
            ) from err
        self.page.evaluate(PAGE_HELPERS, SELECTORS["slider"])
        status = self.page.evaluate("(code) => window.__rlnotes.exec(code)", KERNEL_HOOK)
        if status.get("status") != "ok":
            raise RuntimeError(f"could not install the kernel hook: {status}")

    def run_all(self, timeout: float = 120.0) -> float:
        """Run > Run All Cells through the menu; wait until every cell has replied. Seconds."""
        start = time.monotonic()
        n = self.page.evaluate("() => window.__rlnotes.codeCells()")
        if n:
            menu = self.page.locator(SELECTORS["menu_label"]).filter(has_text=re.compile(r"^Run$"))
            menu.click()
            self.page.locator(SELECTORS["run_all"]).click()
            self.page.wait_for_function(
                "(n) => window.__rlnotes.runDone(n)", arg=n, polling=100, timeout=timeout * 1000
            )
        return time.monotonic() - start

    # -- what went wrong
    def cell_errors(self) -> list[dict[str, Any]]:
        """Error outputs in the notebook model (``output_type == 'error'``), cell by cell."""
        return self.page.evaluate("() => window.__rlnotes.errorOutputs()")

    def stream_texts(self) -> list[str]:
        """The stream output (stdout, stderr) of each cell of the notebook model, as text."""
        return self.page.evaluate("() => window.__rlnotes.streamTexts()")

    def kernel_report(self) -> dict[str, Any]:
        """``{"errors": [...tracebacks shown or logged in the kernel...], "sliders": n}``."""
        content = self.page.evaluate(
            "(e) => window.__rlnotes.exec('', e)", {"r": "get_ipython()._rlnotes_report()"}
        )
        result = content["user_expressions"]["r"]
        if result.get("status") != "ok":
            raise RuntimeError(f"kernel probe failed: {result}")
        return json.loads(ast.literal_eval(result["data"]["text/plain"]))

    def unexplained_errors(self) -> list[str]:
        """Every error: error outputs in cells not tagged ``raises-exception``, plus tracebacks
        the kernel showed elsewhere (Output widgets, interact) or logged (widget callbacks)."""
        problems = []
        cells = self.cell_errors()
        for err in cells:
            if not err["allowed"]:
                problems.append(f"cell {err['cell']}: {err['ename']}: {err['evalue']}")
        kernel = self.kernel_report()["errors"]
        remaining = [e["ename"] for e in cells]
        for err in kernel:
            if err["source"] == "traceback" and err["ename"] in remaining:
                remaining.remove(err["ename"])  # the same error as a cell's error output
            else:
                problems.append(f"kernel ({err['source']}): {err['ename']}: {err['evalue']}")
        return problems

    def scroll_to_cell(self, i: int) -> None:
        """Bring cell ``i`` into view (for a screenshot of a failure)."""
        self.page.evaluate(
            "(i) => window.__rlnotes.panel.content.widgets[i].node.scrollIntoView()", i
        )

    def console_errors(self, ignore: tuple[str, ...] = ()) -> list[str]:
        return [
            f"{kind}: {text}"
            for kind, text in self.console
            if kind in ("error", "pageerror") and not any(re.search(p, text) for p in ignore)
        ]

    # -- sliders
    def find_sliders(self, expected: int | None = None, timeout: float = 15.0) -> int:
        """Number of rendered sliders; waits (bounded) until at least ``expected`` are there."""
        if expected:  # a timeout is fine: the caller asserts the count
            self.wait_until("(n) => window.__rlnotes.findSliders() >= n", expected, timeout)
        return self.page.evaluate("() => window.__rlnotes.findSliders()")

    def slider_state(self, i: int) -> dict[str, Any]:
        return self.page.evaluate("(i) => window.__rlnotes.state(i)", i)

    def handle(self, i: int) -> Any:
        return self.page.locator(SELECTORS["slider"]).nth(i).locator(SELECTORS["handle"]).first

    def press(self, i: int, key: str, timeout: float = 2.0) -> bool:
        """Focus slider ``i``'s handle, press ``key``; True if its readout changed."""
        before = self.slider_state(i)["readout"]
        handle = self.handle(i)
        handle.scroll_into_view_if_needed()
        handle.focus()
        self.page.keyboard.press(key)
        return self.wait_until(
            "([i, r]) => window.__rlnotes.state(i).readout !== r", [i, before], timeout
        )

    def wait_until(self, predicate: str, arg: Any, timeout: float) -> bool:
        """Poll the page function ``predicate(arg)`` every 50 ms; False if it is still false
        after ``timeout`` seconds (any other error is raised)."""
        try:
            self.page.wait_for_function(predicate, arg=arg, polling=50, timeout=timeout * 1000)
            return True
        except Exception as err:
            if "Timeout" not in type(err).__name__:
                raise
            return False

    def move_slider(self, i: int, timeout: float = 10.0) -> dict[str, Any]:
        """One key step (ArrowRight, or ArrowLeft at the right end); wait for the plot (the
        ``img`` srcs in the slider's cell output area) or, without images, the output text
        to change. Returns before/after state and ``plot_changed``."""
        before = self.slider_state(i)
        # at its right end ArrowRight changes nothing: go left first (no 2 s wait for nothing)
        keys = ("ArrowLeft", "ArrowRight") if before.get("atMax") else ("ArrowRight", "ArrowLeft")
        moved = self.press(i, keys[0]) or self.press(i, keys[1])
        changed = moved and self.wait_until(
            "([i, b]) => window.__rlnotes.changed(i, b)", [i, before], timeout
        )
        after = self.slider_state(i)
        return {"before": before, "after": after, "moved": moved, "plot_changed": changed}

    # -- presenting (jupyterlab-slideshow)
    def activate_cell(self, i: int) -> None:
        """Make cell ``i`` the active cell (the deck starts on the active cell's slide)."""
        self.page.evaluate("(i) => { window.__rlnotes.panel.content.activeCellIndex = i; }", i)

    def deck_start(self) -> None:
        self.page.locator(SELECTORS["deck_toggle"]).first.click()
        self.page.wait_for_selector(SELECTORS["presenting"], state="attached", timeout=10_000)

    def deck_stop(self) -> None:
        self.page.evaluate("() => window.jupyterapp.commands.execute('deck:stop')")
        self.page.wait_for_function(
            "() => document.body.dataset.jpDeckMode !== 'presenting'", timeout=10_000
        )
