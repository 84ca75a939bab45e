"""``python -m rlnotes doctor``: check what breaks the notebooks for students, print fixes.

Checks: the Python version; the versions of the libraries the notebooks use against the lower
bounds of ``pyproject.toml``; the ipywidgets JupyterLab extension (installed, found, enabled);
inline matplotlib (``matplotlib_inline`` importable, Agg renders a PNG, no ``MPLBACKEND`` that
opens windows); a kernel that starts and runs ``1 + 1`` with the libraries importable.

Every check is a function returning ``CheckResult``\\ s; what it inspects can be passed in
(versions, folders, a kernel starter), so tests can simulate a broken installation.
"""

from __future__ import annotations

import ast
import importlib.metadata
import importlib.util
import io
import json
import os
import re
import shlex
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

MIN_PYTHON = (3, 11)  # pyproject: requires-python = ">=3.11"
# The lower bounds of [project.dependencies] in pyproject.toml, by distribution name. Keep in
# step with it: tests/test_doctor.py parses pyproject.toml and fails if the two disagree.
MINIMUM_VERSIONS: dict[str, str] = {
    "numpy": "2.0",
    "matplotlib": "3.8",
    "ipywidgets": "8.1",
    "jupyterlab": "4.2",
    "gymnasium": "1.0",
    "jupyterlab-slideshow": "0.3.4",
}
WIDGETS_EXTENSION = "@jupyter-widgets/jupyterlab-manager"
KERNEL_MODULES = ("numpy", "matplotlib", "ipywidgets", "rlnotes")
INLINE_BACKENDS = {"agg", "inline", "module://matplotlib_inline.backend_inline", "widget", "ipympl"}


@dataclass(frozen=True)
class CheckResult:
    """One finding: ``fix`` is a command or instruction when ``ok`` is False."""

    name: str
    ok: bool
    detail: str
    fix: str = ""


def _problem(name: str, detail: str, fix: str) -> list[CheckResult]:
    """A check's single failed result."""
    return [CheckResult(name, False, detail, fix)]


def _pip(requirement: str) -> str:
    return f"{shlex.quote(sys.executable)} -m pip install {shlex.quote(requirement)}"


def _version_tuple(version: str) -> tuple[int, ...]:
    """Leading numeric release parts: '2.4.6' -> (2, 4, 6), '8.1.0rc1' -> (8, 1, 0)."""
    match = re.match(r"\d+(\.\d+)*", version.strip())
    return tuple(int(p) for p in match.group(0).split(".")) if match else ()


def version_at_least(version: str, minimum: str) -> bool:
    """``version >= minimum`` (PEP 440 via ``packaging`` when installed)."""
    try:
        from packaging.version import Version

        return Version(version) >= Version(minimum)
    except Exception:  # packaging missing or an odd version string
        return _version_tuple(version) >= _version_tuple(minimum)


def installed_version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


# ---------------------------------------------------------------------------- the checks
def check_python(version_info: Sequence[int] | None = None) -> list[CheckResult]:
    info = tuple(sys.version_info[:3] if version_info is None else version_info[:3])
    shown = ".".join(map(str, info))
    need = ".".join(map(str, MIN_PYTHON))
    if info[:2] >= MIN_PYTHON:
        return [CheckResult("python", True, f"Python {shown} (>= {need})")]
    fix = f"install Python >= {need}, then: rm -rf .venv && make install PYTHON=python{need}"
    return _problem("python", f"Python {shown} is older than {need}", fix)


def check_packages(versions: Mapping[str, str | None] | None = None) -> list[CheckResult]:
    """One result per library of ``MINIMUM_VERSIONS``; ``versions`` replaces the lookup."""
    results = []
    for name, minimum in MINIMUM_VERSIONS.items():
        version = installed_version(name) if versions is None else versions.get(name)
        fix = _pip(f"{name}>={minimum}")
        if version is None:
            results += _problem(name, "not installed", fix)
        elif not version_at_least(version, minimum):
            results += _problem(name, f"{version} is older than {minimum}", fix)
        else:
            results.append(CheckResult(name, True, f"{version} (>= {minimum})"))
    return results


def disabled_in(labconfig: Iterable[Path], extension: str) -> list[Path]:
    """The ``page_config.json`` files (as ``jupyter labextension disable`` writes them) that
    disable ``extension`` or one of its plugins."""
    found = []
    for folder in labconfig:
        path = Path(folder) / "page_config.json"
        try:
            disabled = json.loads(path.read_text()).get("disabledExtensions", {})
        except (OSError, ValueError, AttributeError):
            continue
        names = [k for k, v in disabled.items() if v] if isinstance(disabled, dict) else disabled
        if any(str(n) == extension or str(n).startswith(extension + ":") for n in names):
            found.append(path)
    return found


def check_widgets_extension(
    jupyterlab_widgets_version: str | None | bool = True,
    extension_dirs: Iterable[Path] | None = None,
    labconfig: Iterable[Path] | None = None,
) -> list[CheckResult]:
    """ipywidgets 8 needs ``jupyterlab_widgets`` >= 3, whose prebuilt extension
    ``@jupyter-widgets/jupyterlab-manager`` must be in a labextensions folder, not disabled.
    ``jupyterlab_widgets_version=True`` (default) looks the version up; None = not installed;
    the folders default to Jupyter's ``labextensions`` and ``labconfig`` folders."""
    name = "widgets extension"
    version = jupyterlab_widgets_version
    if version is True:
        version = installed_version("jupyterlab_widgets")
    if version is None or not version_at_least(str(version), "3"):
        state = "is not installed" if version is None else f"{version} is for ipywidgets 7"
        return _problem(name, f"jupyterlab_widgets {state}", _pip("jupyterlab_widgets>=3"))
    if extension_dirs is None:
        from jupyter_core.paths import jupyter_path

        extension_dirs = jupyter_path("labextensions")
    dirs = [Path(d) for d in extension_dirs]
    found = [
        d / WIDGETS_EXTENSION for d in dirs if (d / WIDGETS_EXTENSION / "package.json").is_file()
    ]
    if not found:
        detail = f"{WIDGETS_EXTENSION} not found in {', '.join(map(str, dirs)) or '(no folders)'}"
        return _problem(name, detail, _pip("--force-reinstall jupyterlab_widgets>=3"))
    if labconfig is None:
        from jupyter_core.paths import jupyter_config_path

        labconfig = [Path(p) / "labconfig" for p in jupyter_config_path()]
    disabled = disabled_in(labconfig, WIDGETS_EXTENSION)
    if disabled:
        detail = f"{WIDGETS_EXTENSION} is disabled in {', '.join(map(str, disabled))}"
        fix = f"jupyter labextension enable {WIDGETS_EXTENSION}  (then reload JupyterLab)"
        return _problem(name, detail, fix)
    return [CheckResult(name, True, f"jupyterlab_widgets {version}, enabled, in {found[0]}")]


def render_agg_png() -> bytes:
    """A small figure drawn by the Agg backend (what the inline backend uses) as PNG bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1.5), dpi=50)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot([0, 1], [1, 0])
    ax.set_title("doctor")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def check_matplotlib(
    inline_available: bool | None = None,
    render: Callable[[], bytes] = render_agg_png,
    environ: Mapping[str, str] | None = None,
) -> list[CheckResult]:
    results = []
    available = inline_available
    if available is None:
        available = importlib.util.find_spec("matplotlib_inline") is not None
    detail = "matplotlib_inline importable" if available else "matplotlib_inline is missing"
    fix = "" if available else _pip("matplotlib-inline")
    results.append(CheckResult("inline backend", available, detail, fix))
    try:
        png = render()
        ok = png[:8] == b"\x89PNG\r\n\x1a\n"
        detail = f"Agg drew a {len(png)} byte PNG" if ok else "Agg output is not a PNG"
    except Exception as err:
        ok, detail = False, f"Agg could not draw: {type(err).__name__}: {err}"
    fix = "" if ok else _pip("--force-reinstall matplotlib>=3.8")
    results.append(CheckResult("matplotlib render", ok, detail, fix))
    backend = (os.environ if environ is None else environ).get("MPLBACKEND")
    if backend and backend.lower() not in INLINE_BACKENDS:
        detail = f"MPLBACKEND={backend} makes kernels open windows instead of inline plots"
        results += _problem("MPLBACKEND", detail, "unset MPLBACKEND (remove it from your profile)")
    return results


#: Run in the kernel: ``1+1`` gives the execute_result; then the probe, a user expression.
KERNEL_CODE = "import importlib.util as _u, sys as _s\n1+1"
KERNEL_PROBE = (
    f"{{'executable': _s.executable, 'missing': [m for m in {KERNEL_MODULES!r} "
    "if _u.find_spec(m) is None]}"
)


def run_kernel(kernel_name: str = "python3", timeout: float = 60.0) -> dict[str, Any]:
    """Start a kernel, run ``1+1`` and a probe, shut it down. Returns what it saw."""
    from jupyter_client.manager import KernelManager

    km = KernelManager(kernel_name=kernel_name)
    start = time.monotonic()
    results: list[str] = []

    def keep(msg: dict[str, Any]) -> None:
        if msg["msg_type"] == "execute_result":
            results.append(msg["content"]["data"].get("text/plain", ""))

    with tempfile.TemporaryFile() as log:
        km.start_kernel(stdout=log, stderr=log)  # its warnings would clutter the report
        kc = km.client()
        try:
            kc.start_channels()
            kc.wait_for_ready(timeout=timeout)
            reply = kc.execute_interactive(
                KERNEL_CODE,
                user_expressions={"probe": KERNEL_PROBE},
                timeout=max(1.0, timeout - (time.monotonic() - start)),
                output_hook=keep,
                store_history=False,
            )["content"]
        except Exception as err:
            log.seek(0)
            tail = log.read().decode(errors="replace").strip().splitlines()[-5:]
            raise RuntimeError(f"{type(err).__name__}: {err} {' | '.join(tail)}") from err
        finally:
            kc.stop_channels()
            km.shutdown_kernel(now=True)
    probe = reply.get("user_expressions", {}).get("probe", {})
    return {
        "status": reply.get("status"),
        "result": results[-1] if results else None,
        "seconds": time.monotonic() - start,
        **(ast.literal_eval(probe["data"]["text/plain"]) if probe.get("status") == "ok" else {}),
    }


def check_kernel(
    run: Callable[[], dict[str, Any]] | None = None, timeout: float = 60.0
) -> list[CheckResult]:
    name = "kernel"
    try:
        seen = run() if run is not None else run_kernel(timeout=timeout)
    except Exception as err:
        detail = f"the python3 kernel did not start or answer: {type(err).__name__}: {err}"
        fix = f"{_pip('ipykernel>=6.29')}; then `jupyter kernelspec list` shows which is 'python3'"
        return _problem(name, detail, fix)
    if seen.get("status") != "ok" or seen.get("result") != "2":
        detail = f"1+1 gave {seen.get('result')!r} ({seen.get('status')})"
        return _problem(name, detail, _pip("--force-reinstall ipykernel>=6.29"))
    missing = seen.get("missing") or []
    where = seen.get("executable", "?")
    if missing:
        detail = f"the python3 kernel runs {where}, which cannot import {', '.join(missing)}"
        fix = (
            f"{shlex.quote(sys.executable)} -m ipykernel install --user --name python3  "
            "(or `jupyter kernelspec remove python3` if it is a stale one)"
        )
        return _problem(name, detail, fix)
    return [CheckResult(name, True, f"1+1 = 2 in {seen.get('seconds', 0):.1f} s ({where})")]


Check = Callable[[], list[CheckResult]]
DEFAULT_CHECKS: tuple[Check, ...] = (
    check_python,
    check_packages,
    check_widgets_extension,
    check_matplotlib,
    check_kernel,
)


def format_report(results: Sequence[CheckResult]) -> str:
    lines = [f"rlnotes doctor  (python: {sys.executable})"]
    width = max((len(r.name) for r in results), default=0)
    for r in results:
        lines.append(f"  [{'ok' if r.ok else 'FAIL':>4}] {r.name:<{width}}  {r.detail}")
        if not r.ok and r.fix:
            lines.append(f"         {'':<{width}}  fix: {r.fix}")
    problems = sum(not r.ok for r in results)
    lines.append(f"{problems} problem(s) found." if problems else "All good.")
    return "\n".join(lines)


def main(checks: Iterable[Check] = DEFAULT_CHECKS) -> int:
    """Run every check and print the report; exit code 1 on any failed check. A check that
    crashes becomes a failed result, never a traceback."""
    results: list[CheckResult] = []
    for check in checks:
        try:
            results.extend(check())
        except Exception as err:
            name = getattr(check, "__name__", "check").removeprefix("check_")
            results.append(CheckResult(name, False, f"check crashed: {type(err).__name__}: {err}"))
    print(format_report(results))
    return 0 if all(r.ok for r in results) else 1
