"""environment.yml (conda-forge), binder/environment.yml (repo2docker) and pyproject.toml must
name the same packages.

Conda and repo2docker (no docker) cannot run on our machines, so this test is what keeps the
three in step, and what checks binder/ against repo2docker's documented layout: a ``binder/``
folder (repo2docker then ignores the root files) whose environment.yml gives an explicit
``python=X.Y`` (its conda build pack reads the version only from a pin with ``=``, see
``REPO2DOCKER_PYTHON``: ``python>=3.11`` gives its default Python) and no local ``-e .`` (the
environment can be built before the repository is copied in, jupyterhub/repo2docker#1265),
and a ``postBuild`` that installs the package.
"""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

import yaml
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"
CONDA_ONLY = {"python", "pip"}
#: repo2docker's conda build pack: how it reads the Python version from environment.yml.
REPO2DOCKER_PYTHON = re.compile(r"python\s*=+\s*([\d\.]*)")


def _norm(name: str) -> str:
    return name.lower().replace("_", "-")


def pyproject_requirements(path: Path = ROOT / "pyproject.toml") -> dict[str, str]:
    data = tomllib.loads(path.read_text())
    reqs = list(data["project"]["dependencies"])
    for extra in data["project"].get("optional-dependencies", {}).values():
        reqs += extra
    return {_norm(r.name): str(r.specifier) for r in map(Requirement, reqs)}


def environment_requirements(path: Path = ROOT / "environment.yml") -> dict[str, str]:
    data = yaml.safe_load(path.read_text())
    out: dict[str, str] = {}
    for dep in data["dependencies"]:
        items = dep["pip"] if isinstance(dep, dict) else [dep]
        for item in items:
            if item.startswith("-e") or item == ".":
                continue
            if _norm(re.match(r"[\w.-]+", item).group()) in CONDA_ONLY:
                continue  # conda's own pins (python=3.12) are not PEP 508
            req = Requirement(item.replace("=>", ">="))
            out[_norm(req.name)] = str(req.specifier)
    return out


def diff(a: dict[str, str], b: dict[str, str]) -> list[str]:
    lines = []
    for name in sorted(set(a) | set(b)):
        if a.get(name) != b.get(name):
            lines.append(
                f"  {name}: pyproject.toml {a.get(name, '(missing)')!s:<12} "
                f"environment.yml {b.get(name, '(missing)')}"
            )
    return lines


def test_environment_yml_matches_pyproject():
    problems = diff(pyproject_requirements(), environment_requirements())
    assert not problems, "dependency sets disagree:\n" + "\n".join(problems)


def test_binder_environment_matches_pyproject():
    problems = diff(pyproject_requirements(), environment_requirements(BINDER / "environment.yml"))
    assert not problems, "binder/environment.yml disagrees:\n" + "\n".join(problems)


def repo2docker_python(path: Path) -> str:
    """The Python version repo2docker would install for ``path`` ('' = its default)."""
    for dep in yaml.safe_load(path.read_text())["dependencies"]:
        if isinstance(dep, str) and (match := REPO2DOCKER_PYTHON.match(dep)):
            return ".".join(match.group(1).split(".")[:2])
    return ""


def test_repo2docker_reads_an_explicit_python_we_support():
    version = repo2docker_python(BINDER / "environment.yml")
    assert version, "binder/environment.yml needs an explicit python=X.Y for repo2docker"
    requires = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["requires-python"]
    assert SpecifierSet(requires).contains(version), (version, requires)


def test_repo2docker_pattern_ignores_a_minimum(tmp_path):
    # why the root environment.yml (python>=3.11) is not enough for repo2docker
    env = tmp_path / "environment.yml"
    env.write_text("dependencies:\n  - python>=3.11\n")
    assert repo2docker_python(env) == ""
    env.write_text("dependencies:\n  - python=3.12\n")
    assert repo2docker_python(env) == "3.12"


def test_binder_installs_the_package_in_post_build():
    data = yaml.safe_load((BINDER / "environment.yml").read_text())
    pip = next(d["pip"] for d in data["dependencies"] if isinstance(d, dict))
    local = [item for item in pip if item.startswith(("-e", ".")) or item in (".", "./")]
    assert not local, f"binder/environment.yml must not install the repository itself: {local}"
    post_build = BINDER / "postBuild"
    assert os.access(post_build, os.X_OK), "binder/postBuild must be executable"
    commands = [line.strip() for line in post_build.read_text().splitlines()]
    assert "python -m pip install --no-deps ." in commands
    assert not (ROOT / ".binder").exists(), "repo2docker refuses both binder/ and .binder/"


def test_environment_installs_the_package_itself():
    data = yaml.safe_load((ROOT / "environment.yml").read_text())
    pip = next(d["pip"] for d in data["dependencies"] if isinstance(d, dict))
    assert "-e ." in pip


def test_diff_reports_a_mismatch_readably():
    lines = diff({"numpy": ">=2.0", "a": ">=1"}, {"numpy": ">=1.26"})
    assert lines == [
        "  a: pyproject.toml >=1          environment.yml (missing)",
        "  numpy: pyproject.toml >=2.0        environment.yml >=1.26",
    ]
