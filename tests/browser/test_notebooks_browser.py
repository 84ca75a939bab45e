"""Every notebook, opened in a real JupyterLab, runs cleanly and its sliders redraw its plots.

For each of ``notebooks/*.ipynb`` and the fixture ``fixtures/slider_fixture.ipynb`` (so the
suite is never empty; parametrised in conftest.py): open it (a lecture notebook in its student
edition, what a student opens: solutions and answers left out, stubs cleared; nbval runs the
lecture edition itself), Run > Run All Cells through the menu, wait until every code cell has an
``execute_reply`` and the kernel is idle, then

- no error: no ``output_type == "error"`` in the notebook model (read through
  ``window.jupyterapp``; the DOM cannot tell a traceback from a warning, both are rendered as
  ``application/vnd.jupyter.stderr``) except in cells tagged ``raises-exception`` (nbval's tag,
  honoured by JupyterLab), and no traceback the kernel showed elsewhere (inside an Output widget,
  ``interact``) or logged (an exception in a widget callback): a hook wraps IPython's
  ``_showtraceback`` and the comm loggers before Run All;
- in a student edition, every exercise stub followed by a check that says "not attempted yet"
  (``tests/handout_checks.py``; test_handout runs the same in a kernel where this suite does
  not run);
- no browser console error (``console.error`` or an uncaught page error);
- every slider rendered: the ``.widget-slider`` views in the page equal the slider models alive
  in the kernel (``ipywidgets`` ``_instances`` whose ``_view_name`` ends in ``SliderView``);
- moving each slider (focus its handle, ArrowRight, or ArrowLeft at the right end) changes its
  readout and the ``src`` of the plot image in the same cell output area (text, if that area
  shows no image), with no new error;
- presenting it as slides (``presenting.check_presenting``) keeps its first slider
  moving its plot.
"""

from __future__ import annotations

import time
import urllib.error
import urllib.request

import nbformat
import pytest

from rlnotes.cli.labserver import LabServer, LabServerError
from tests.browser.presenting import check_presenting, check_stepping
from tests.handout_checks import left_in, unchecked_stubs

pytestmark = pytest.mark.browser


def test_notebook_runs_and_sliders_redraw(
    lab, notebook, student_edition, repo, benign_console, artifacts
):
    start = time.monotonic()
    path = student_edition.get(notebook.name, notebook)  # the fixture has no student edition
    lab.open(path.relative_to(repo))
    lab.run_all(timeout=120)

    errors = lab.unexplained_errors()
    if errors and lab.cell_errors():
        lab.scroll_to_cell(lab.cell_errors()[0]["cell"])  # for the failure screenshot
    assert not errors, f"{notebook.name}: errors after Run All:\n" + "\n".join(errors)
    if path != notebook:
        edition = nbformat.read(path, as_version=4)
        assert not left_in(edition), f"{path.name}: solutions or answers left in"
        unchecked = unchecked_stubs(edition.cells, lab.stream_texts())
        assert not unchecked, f"{path.name}: stubs at cells {unchecked} not followed by a check"

    expected = lab.kernel_report()["sliders"]
    rendered = lab.find_sliders(expected)
    assert rendered == expected, (
        f"{notebook.name}: {expected} slider models in the kernel, {rendered} rendered"
    )

    for i in range(rendered):
        state = lab.slider_state(i)
        if state["disabled"] or not state["visible"]:
            continue  # a disabled or hidden slider (closed accordion, tab) is not for moving
        where = f"{notebook.name}, slider {i} ({state['description']!r}, cell {state['cell']})"
        move = lab.move_slider(i)
        assert move["moved"], f"{where}: readout stayed {state['readout']!r} on ArrowRight/Left"
        assert move["plot_changed"], (
            f"{where}: readout {move['before']['readout']} -> {move['after']['readout']}, "
            f"but the plot in its output area did not change within 10 s"
        )

    errors = lab.unexplained_errors()
    assert not errors, f"{notebook.name}: errors after moving sliders:\n" + "\n".join(errors)
    console = lab.console_errors(ignore=benign_console)
    assert not console, f"{notebook.name}: browser console errors:\n" + "\n".join(console)
    check_presenting(lab, notebook, artifacts)  # and it can be presented, sliders alive
    if notebook.stem in ("04_td_learning", "05_q_learning"):  # the Step demos (issue #13)
        assert check_stepping(lab, notebook, artifacts), f"{notebook.name}: no Step demo found"
    print(f"{notebook.name}: {rendered} slider(s), {time.monotonic() - start:.1f} s")


def test_lab_server_token_and_settings(lab_server):
    """The server the suite uses: token required, news popup off, autosave off, deck off."""
    with pytest.raises(urllib.error.HTTPError) as denied:
        urllib.request.urlopen(lab_server.url + "api/status", timeout=5)
    assert denied.value.code == 403

    def default(plugin: str, key: str):
        schema = lab_server.api(f"lab/api/settings/{plugin}")["schema"]
        return schema["properties"][key]["default"]

    assert default("@jupyterlab/apputils-extension:notification", "fetchNews") == "false"
    assert default("@jupyterlab/apputils-extension:notification", "checkForUpdates") is False
    assert default("@jupyterlab/docmanager-extension:plugin", "autosave") is False
    assert default("jupyterlab-slideshow:plugin", "active") is False


def test_lab_server_busy_port_fails_clearly(lab_server):
    """A fixed port that is taken: LabServerError with the server's own log line, no leftover."""
    server = LabServer(lab_server.root_dir, port=lab_server.port)
    with pytest.raises(LabServerError, match="(?s)exited with code.*already in use"):
        server.start()
    assert server.proc is None and server.tmp is None
