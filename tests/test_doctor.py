"""``rlnotes.cli.doctor``: each check on a simulated broken installation, and on this one.

The broken cases pass fake versions, folders and kernel runs into the checks, so nothing in
the environment is touched. The minimum versions must equal the lower bounds of
``pyproject.toml`` ``[project.dependencies]``.
"""

from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from rlnotes.cli import doctor
from rlnotes.cli.doctor import CheckResult
from rlnotes.cli.main import main as cli_main

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
EXT = doctor.WIDGETS_EXTENSION


def failures(results: list[CheckResult]) -> dict[str, CheckResult]:
    return {r.name: r for r in results if not r.ok}


def test_minimum_versions_match_pyproject():
    """The dict in doctor.py repeats the ``>=`` bounds of pyproject's dependencies."""
    project = tomllib.loads(PYPROJECT.read_text())["project"]
    bounds = {}
    for line in project["dependencies"]:
        req = Requirement(line)
        (lower,) = [s.version for s in req.specifier if s.operator == ">="]
        bounds[req.name] = lower
    assert doctor.MINIMUM_VERSIONS == bounds
    assert project["requires-python"] == ">=" + ".".join(map(str, doctor.MIN_PYTHON))


@pytest.mark.parametrize(
    ("version", "minimum", "expected"),
    [("2.4.6", "2.0", True), ("8.0.9", "8.1", False), ("8.1.0rc1", "8.1", False),
     ("8.1", "8.1", True), ("10.0", "8.1", True), ("0.3.4", "0.3.4", True)],
)  # fmt: skip
def test_version_comparison(version, minimum, expected):
    """PEP 440 order: a release candidate of 8.1.0 comes before 8.1; 10 > 8 numerically."""
    assert doctor.version_at_least(version, minimum) is expected


def test_version_tuple_fallback():
    assert doctor._version_tuple("8.1.0rc1") == (8, 1, 0)
    assert doctor._version_tuple("3.11.2") == (3, 11, 2)
    assert doctor._version_tuple("dev") == ()


def test_old_python_fails():
    (result,) = doctor.check_python((3, 10, 12))
    assert not result.ok
    assert "3.10.12 is older than 3.11" in result.detail
    assert "python3.11" in result.fix


def test_old_and_missing_packages_get_pip_fixes():
    fake = {
        "numpy": "1.26.4",
        "matplotlib": "3.8.0",
        "ipywidgets": "7.8.1",
        "jupyterlab": "4.2.0",
        "gymnasium": None,
        "jupyterlab-slideshow": "0.3.4",
    }
    bad = failures(doctor.check_packages(fake))
    assert set(bad) == {"numpy", "ipywidgets", "gymnasium"}
    assert bad["ipywidgets"].detail == "7.8.1 is older than 8.1"
    assert bad["ipywidgets"].fix.endswith("-m pip install 'ipywidgets>=8.1'")
    assert bad["numpy"].fix.endswith("-m pip install 'numpy>=2.0'")
    assert bad["gymnasium"].detail == "not installed"
    assert bad["gymnasium"].fix.endswith("-m pip install 'gymnasium>=1.0'")


def test_widgets_extension_missing_outdated_or_disabled(tmp_path):
    ext_dir = tmp_path / "labextensions"
    labconfig = tmp_path / "labconfig"
    labconfig.mkdir()

    (r,) = doctor.check_widgets_extension(None, [ext_dir], [labconfig])
    assert not r.ok and "not installed" in r.detail and "jupyterlab_widgets>=3" in r.fix

    (r,) = doctor.check_widgets_extension("1.1.0", [ext_dir], [labconfig])
    assert not r.ok and "for ipywidgets 7" in r.detail

    (r,) = doctor.check_widgets_extension("3.0.17", [ext_dir], [labconfig])
    assert not r.ok and "not found" in r.detail and "--force-reinstall" in r.fix

    (ext_dir / EXT).mkdir(parents=True)
    (ext_dir / EXT / "package.json").write_text("{}")
    (r,) = doctor.check_widgets_extension("3.0.17", [ext_dir], [labconfig])
    assert r.ok, r

    # the format `jupyter labextension disable @jupyter-widgets/jupyterlab-manager` writes
    page_config = {"disabledExtensions": {EXT: True}}
    (labconfig / "page_config.json").write_text(json.dumps(page_config))
    (r,) = doctor.check_widgets_extension("3.0.17", [ext_dir], [labconfig])
    assert not r.ok and "disabled" in r.detail
    assert r.fix.startswith(f"jupyter labextension enable {EXT}")

    page_config = {"disabledExtensions": {EXT: False, "other:plugin": True}}  # re-enabled
    (labconfig / "page_config.json").write_text(json.dumps(page_config))
    assert doctor.check_widgets_extension("3.0.17", [ext_dir], [labconfig])[0].ok
    (labconfig / "page_config.json").write_text(
        json.dumps({"disabledExtensions": [EXT + ":plugin"]})
    )
    assert not doctor.check_widgets_extension("3.0.17", [ext_dir], [labconfig])[0].ok


def test_matplotlib_problems():
    bad = failures(
        doctor.check_matplotlib(
            inline_available=False, render=lambda: b"GIF89a", environ={"MPLBACKEND": "TkAgg"}
        )
    )
    assert set(bad) == {"inline backend", "matplotlib render", "MPLBACKEND"}
    assert bad["inline backend"].fix.endswith("-m pip install matplotlib-inline")
    assert bad["MPLBACKEND"].fix.startswith("unset MPLBACKEND")

    def broken():
        raise ImportError("libfreetype.so.6: cannot open shared object file")

    (_, render) = doctor.check_matplotlib(True, broken, {})
    assert not render.ok and "ImportError: libfreetype" in render.detail


def test_matplotlib_here_renders_a_png():
    results = doctor.check_matplotlib(
        environ={"MPLBACKEND": "module://matplotlib_inline.backend_inline"}
    )
    assert all(r.ok for r in results), results
    assert doctor.render_agg_png()[:8] == b"\x89PNG\r\n\x1a\n"


def test_kernel_problems():
    (r,) = doctor.check_kernel(
        run=lambda: {
            "status": "ok",
            "result": "2",
            "seconds": 0.5,
            "executable": "/usr/bin/python3",
            "missing": ["ipywidgets", "rlnotes"],
        }
    )
    assert not r.ok
    assert (
        r.detail
        == "the python3 kernel runs /usr/bin/python3, which cannot import ipywidgets, rlnotes"
    )
    assert "-m ipykernel install --user --name python3" in r.fix

    (r,) = doctor.check_kernel(run=lambda: {"status": "error", "result": None})
    assert not r.ok and "1+1 gave None (error)" in r.detail

    (r,) = doctor.check_kernel(run=lambda: doctor.run_kernel("no-such-kernel-rlnotes", 10))
    assert not r.ok and "NoSuchKernel" in r.detail and "ipykernel" in r.fix


def test_kernel_here_answers_two():
    (r,) = doctor.check_kernel(timeout=60)
    assert r.ok, r
    assert r.detail.startswith("1+1 = 2 in ")


def test_crashing_check_is_a_failure_and_report_shows_fixes(capsys):
    def check_boom():
        raise OSError("disk on fire")

    def check_old():
        return doctor.check_packages({**doctor.MINIMUM_VERSIONS, "ipywidgets": "7.8.1"})

    assert doctor.main([check_old, check_boom]) == 1
    out = capsys.readouterr().out
    assert "[FAIL] ipywidgets" in out and "fix: " in out and "'ipywidgets>=8.1'" in out
    assert "[FAIL] boom" in out and "check crashed: OSError: disk on fire" in out
    assert out.rstrip().endswith("2 problem(s) found.")

    assert doctor.main([lambda: doctor.check_python(sys.version_info)]) == 0
    assert capsys.readouterr().out.rstrip().endswith("All good.")


def test_cli_doctor_on_this_installation(capsys):
    """``python -m rlnotes doctor`` on the development environment: everything passes."""
    assert cli_main(["doctor"]) == 0, capsys.readouterr().out
    out = capsys.readouterr().out
    for name in ("python", *doctor.MINIMUM_VERSIONS, "widgets extension", "kernel"):
        assert f"[  ok] {name}" in out
