"""A pytest plugin (loaded with ``-p tests.offline``): the whole suite runs offline and tidy.

- Outbound sockets are refused in the test process and in every notebook kernel nbval starts:
  a connection to anything but loopback raises ``OfflineError``. Kernels get the guard through
  an IPython startup file in a temporary ``IPYTHONDIR`` (kernels inherit the environment).
- Matplotlib's cache goes to a temporary ``MPLCONFIGDIR``, not the home folder.
- At the end, the work tree must be as it was: a test that writes into the repository (outside
  git-ignored folders) fails the session (checked by the controller under pytest-xdist).
- Under pytest-xdist (``make test``: ``-n 2 --dist loadgroup --no-loadscope-reorder``) the
  cells of one notebook stay in one worker (nbval runs them in order in one kernel) and the
  browser suite runs in one worker (one JupyterLab server and one Chromium), started first;
  every other test goes where there is room.
"""

from __future__ import annotations

import ipaddress
import os
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

# jsonschema (under nbformat, nbval, nbclient) imports rfc3987_syntax for the "iri" formats,
# which builds some 35 Earley parsers at import: 1.5 s in every test process, for a format no
# notebook schema uses (python-jsonschema/jsonschema#1428). Without it jsonschema leaves
# "iri" strings unchecked, as it does wherever rfc3987_syntax is not installed.
sys.modules.setdefault("rfc3987_syntax", None)

ROOT = Path(__file__).resolve().parents[1]
GUARD = '''
import ipaddress as _ip, socket as _socket

class OfflineError(OSError):
    """rlnotes tests run offline: only loopback connections are allowed."""

def _allowed(address):
    if not isinstance(address, tuple):
        return True  # unix sockets
    host = address[0]
    if host in ("localhost", ""):
        return True
    try:
        return _ip.ip_address(host.split("%")[0]).is_loopback
    except ValueError:
        return False  # a host name other than localhost would need DNS

_connect, _connect_ex = _socket.socket.connect, _socket.socket.connect_ex

def connect(self, address):
    if self.family in (_socket.AF_INET, _socket.AF_INET6) and not _allowed(address):
        raise OfflineError(f"outbound connection to {address!r} refused: tests run offline")
    return _connect(self, address)

def connect_ex(self, address):
    if self.family in (_socket.AF_INET, _socket.AF_INET6) and not _allowed(address):
        raise OfflineError(f"outbound connection to {address!r} refused: tests run offline")
    return _connect_ex(self, address)

_socket.socket.connect, _socket.socket.connect_ex = connect, connect_ex
'''


def _tree_state() -> str | None:
    try:
        out = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=all"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=30,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def pytest_configure(config):
    tmp = Path(tempfile.mkdtemp(prefix="rlnotes-tests-"))
    startup = tmp / "ipython" / "profile_default" / "startup"
    startup.mkdir(parents=True)
    (startup / "00-offline.py").write_text(GUARD)
    os.environ["IPYTHONDIR"] = str(tmp / "ipython")
    os.environ.setdefault("MPLCONFIGDIR", str(tmp / "matplotlib"))
    exec(compile(GUARD, "offline-guard", "exec"), {})  # the test process itself
    config._rlnotes_tree = _tree_state()


def pytest_sessionfinish(session, exitstatus):
    if hasattr(session.config, "workerinput"):
        return  # a pytest-xdist worker: the controller checks the tree once, at the very end
    before = getattr(session.config, "_rlnotes_tree", None)
    after = _tree_state()
    if before is not None and after is not None and before != after:
        new = sorted(set(after.splitlines()) - set(before.splitlines()))
        print("\nthe test session changed the work tree:\n  " + "\n  ".join(new))
        session.exitstatus = 1


def pytest_collection_modifyitems(config, items):
    """Group items for ``--dist loadgroup``: a notebook's cells, and the browser suite; the
    longest work first (the browser suite, then the notebooks), so that with
    ``--no-loadscope-reorder`` one worker starts on the browser suite at once and the short
    tests fill both workers at the end."""
    rank = {}
    for item in items:
        path = Path(str(item.path))
        if path.suffix == ".ipynb":
            item.add_marker(pytest.mark.xdist_group(f"nbval-{path.stem}"))
            rank[item.nodeid] = 1
        elif path.is_relative_to(ROOT / "tests" / "browser"):
            item.add_marker(pytest.mark.xdist_group("browser"))
            rank[item.nodeid] = 0
    items.sort(key=lambda item: rank.get(item.nodeid, 2))  # stable: each file keeps its order


def is_loopback(host: str) -> bool:
    """Used by the tests of this plugin."""
    return ipaddress.ip_address(host).is_loopback


_ = socket  # the guard patches socket.socket in place
