"""Start and stop a private JupyterLab server (for ``make lab``, the browser tests, benchmarks).

``LabServer(root_dir)`` runs ``python -m jupyter lab`` (this interpreter) on 127.0.0.1, on a
free port, with a random token and its own temporary ``JUPYTER_CONFIG_DIR``,
``JUPYTER_DATA_DIR``, ``JUPYTER_RUNTIME_DIR``, user-settings and workspaces folders. So:

- nothing the user has configured (or saved from an earlier session) changes what it shows: the
  slideshow extension never starts in presenting mode, no old workspace reopens;
- JupyterLab's news / update popup is off: a ``labconfig/default_setting_overrides.json`` in the
  temporary config dir (read by ``jupyterlab_server`` from every Jupyter config path), so nothing
  is written into ``sys.prefix``;
- it is stopped by the PID it started (SIGTERM, wait, SIGKILL), also when start-up fails.

>>> with LabServer("notebooks") as lab:              # doctest: +SKIP
...     print(lab.notebook_url("00_mdp_recap.ipynb"))
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Mapping
from pathlib import Path
from typing import Any

#: Settings defaults for every server: no news feed, no update check (the popup covers the page).
BASE_OVERRIDES: dict[str, dict[str, Any]] = {
    "@jupyterlab/apputils-extension:notification": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
}


#: The server's own folders (under its temporary folder), by environment variable.
_DIRS = {
    "JUPYTER_CONFIG_DIR": "config",
    "JUPYTER_DATA_DIR": "data",
    "JUPYTER_RUNTIME_DIR": "runtime",
    "JUPYTERLAB_SETTINGS_DIR": "user-settings",
    "JUPYTERLAB_WORKSPACES_DIR": "workspaces",
}

# 127.0.0.1 never through an HTTP(S)_PROXY from the environment
_DIRECT = urllib.request.build_opener(urllib.request.ProxyHandler({}))


class LabServerError(RuntimeError):
    """The server did not start (or died); the message ends with the tail of its log."""


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port that was free a moment ago (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((host, 0))
        return sock.getsockname()[1]


class LabServer:
    """A JupyterLab server of our own; use as a context manager or call ``start``/``stop``.

    Parameters
    ----------
    root_dir: the folder the server serves (notebook paths are relative to it).
    port: TCP port on 127.0.0.1; ``None`` picks a free one (retried if taken meanwhile).
    token: the access token; ``None`` makes a random one.
    settings_overrides: extra settings defaults ``{plugin_id: {key: value}}``, e.g. autosave off
        for tests.
    expose_app: start with ``--LabApp.expose_app_in_browser`` (``window.jupyterapp``).
    env: extra environment variables for the server and its kernels.
    startup_timeout: seconds to wait for ``/api/status``.
    """

    def __init__(
        self,
        root_dir: str | os.PathLike[str],
        port: int | None = None,
        token: str | None = None,
        *,
        settings_overrides: Mapping[str, Mapping[str, Any]] | None = None,
        expose_app: bool = False,
        env: Mapping[str, str] | None = None,
        startup_timeout: float = 60.0,
    ) -> None:
        self.root_dir = Path(root_dir).resolve()
        if not self.root_dir.is_dir():
            raise FileNotFoundError(f"root_dir {str(self.root_dir)!r} is not a folder")
        self._fixed_port = port
        self.port = port
        self.token = token or secrets.token_hex(24)
        self.overrides = {plugin: dict(settings) for plugin, settings in BASE_OVERRIDES.items()}
        for plugin, settings in (settings_overrides or {}).items():
            self.overrides.setdefault(plugin, {}).update(settings)
        self.expose_app = expose_app
        self.extra_env = dict(env or {})
        self.startup_timeout = startup_timeout
        self.proc: subprocess.Popen[bytes] | None = None
        self.tmp: Path | None = None
        self.log_path: Path | None = None

    # ------------------------------------------------------------------ addresses
    @property
    def url(self) -> str:
        """Base URL, e.g. ``http://127.0.0.1:8888/`` (without the token)."""
        return f"http://127.0.0.1:{self.port}/"

    @property
    def token_url(self) -> str:
        """``/lab`` with the token, what a user pastes into a browser."""
        return f"{self.url}lab?token={self.token}"

    def relative(self, path: str | os.PathLike[str]) -> str:
        """``path`` (relative to ``root_dir``, or absolute inside it) as Lab names it."""
        p = Path(path)
        if p.is_absolute():
            if not p.resolve().is_relative_to(self.root_dir):
                raise ValueError(f"path {str(p)!r} is not inside root_dir {str(self.root_dir)!r}")
            p = p.resolve().relative_to(self.root_dir)
        return p.as_posix()

    def notebook_url(self, path: str | os.PathLike[str], *, reset: bool = True) -> str:
        """URL that opens ``path`` (relative to ``root_dir``, or absolute inside it) in Lab.

        ``reset`` adds ``?reset`` so that only this document is open, whatever was open before.
        """
        quoted = urllib.parse.quote(self.relative(path))
        query = f"token={self.token}" + ("&reset" if reset else "")
        return f"{self.url}lab/tree/{quoted}?{query}"

    # ------------------------------------------------------------------ life cycle
    def __enter__(self) -> LabServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def start(self) -> LabServer:
        """Start the server and wait until ``/api/status`` answers; raise LabServerError if not."""
        if self.proc is not None:
            raise RuntimeError("LabServer already started")
        self.tmp = Path(tempfile.mkdtemp(prefix="rlnotes-lab-"))
        attempts = 1 if self._fixed_port is not None else 3
        for attempt in range(attempts):
            self.port = self._fixed_port or free_port()
            try:
                self._launch(attempt)
                self._wait_ready()
                return self
            except BaseException as err:  # also KeyboardInterrupt: never leave it running
                port_taken = "address already in use" in str(err).lower()
                if isinstance(err, LabServerError) and port_taken and attempt + 1 < attempts:
                    self._kill()
                    continue
                self.stop()
                raise
        raise AssertionError("unreachable")

    def stop(self, timeout: float = 10.0) -> None:
        """Stop the server we started (SIGTERM, wait, SIGKILL) and remove the temporary dirs."""
        self._kill(timeout)
        if self.tmp is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None
            self.log_path = None

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def wait(self) -> int:
        """Block until the server exits (used by ``python -m rlnotes lab``)."""
        assert self.proc is not None
        return self.proc.wait()

    # ------------------------------------------------------------------ REST helpers
    def api(self, path: str, method: str = "GET", body: Any = None, timeout: float = 5.0) -> Any:
        """Call the server's REST API with the token; returns decoded JSON (or None)."""
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(
            self.url + path.lstrip("/"),
            data=data,
            method=method,
            headers={"Authorization": f"token {self.token}", "Content-Type": "application/json"},
        )
        with _DIRECT.open(req, timeout=timeout) as resp:
            raw = resp.read()
        return json.loads(raw) if raw else None

    def shutdown_kernels(self) -> None:
        """End every session and shut down every kernel of this server (between tests)."""
        for kind in ("sessions", "kernels"):
            for item in self.api(f"api/{kind}"):
                try:
                    self.api(f"api/{kind}/{item['id']}", method="DELETE", timeout=10)
                except urllib.error.HTTPError:
                    pass  # already gone with its session

    def log_tail(self, lines: int = 40) -> str:
        if self.log_path is None or not self.log_path.exists():
            return "(no log)"
        text = self.log_path.read_text(errors="replace").splitlines()
        return "\n".join(text[-lines:])

    # ------------------------------------------------------------------ internals
    def _environment(self) -> dict[str, str]:
        assert self.tmp is not None
        env = dict(os.environ)
        for name, folder in _DIRS.items():
            (self.tmp / folder).mkdir(parents=True, exist_ok=True)
            env[name] = str(self.tmp / folder)
        # read by jupyterlab_server (settings_utils._get_overrides) from every config path
        overrides_file = self.tmp / "config" / "labconfig" / "default_setting_overrides.json"
        overrides_file.parent.mkdir(exist_ok=True)
        overrides_file.write_text(json.dumps(self.overrides, indent=1))
        env["JUPYTER_TOKEN"] = self.token  # not on the command line: `ps` would show it
        env.pop("JUPYTER_TOKEN_FILE", None)
        env.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # quiet debugger warning in kernels
        env.update(self.extra_env)
        return env

    def _command(self) -> list[str]:
        assert self.tmp is not None
        options = {
            "ServerApp.ip": "127.0.0.1",
            "ServerApp.port": self.port,
            "ServerApp.port_retries": 0,
            "ServerApp.root_dir": self.root_dir,
            "LabApp.user_settings_dir": self.tmp / "user-settings",
            "LabApp.workspaces_dir": self.tmp / "workspaces",
        }
        cmd = [sys.executable, "-m", "jupyter", "lab", "--no-browser"]
        cmd += [f"--{name}={value}" for name, value in options.items()]
        if self.expose_app:
            cmd.append("--LabApp.expose_app_in_browser=True")
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-root")
        return cmd

    def _launch(self, attempt: int) -> None:
        assert self.tmp is not None
        self.log_path = self.tmp / f"server-{attempt}.log"
        with open(self.log_path, "wb") as log:  # the server writes to its own copy
            self.proc = subprocess.Popen(
                self._command(),
                cwd=self.root_dir,
                env=self._environment(),
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                # Own session: a Ctrl-C in the terminal reaches only us, and we stop the server
                # (otherwise jupyter asks "Shutdown this Jupyter server (y/[n])?" and waits).
                start_new_session=True,
            )

    def _wait_ready(self) -> None:
        assert self.proc is not None
        deadline = time.monotonic() + self.startup_timeout
        last_error: object = None
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise LabServerError(
                    f"jupyter lab exited with code {self.proc.returncode} before answering on "
                    f"port {self.port}.\n--- server log (tail) ---\n{self.log_tail()}"
                )
            try:
                self.api("api/status", timeout=2)
                return
            except OSError as err:  # not answering yet: URLError, ConnectionError, TimeoutError
                last_error = err
            time.sleep(0.1)
        raise LabServerError(
            f"jupyter lab did not answer /api/status within {self.startup_timeout:.0f} s "
            f"(last error: {last_error}).\n--- server log (tail) ---\n{self.log_tail()}"
        )

    def _kill(self, timeout: float = 10.0) -> None:
        proc, self.proc = self.proc, None
        if proc is not None and proc.poll() is None:
            proc.send_signal(signal.SIGTERM)  # the server shuts its kernels down on SIGTERM
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(5)

    def __repr__(self) -> str:
        state = "running" if self.running() else "stopped"
        return f"LabServer({str(self.root_dir)!r}, port={self.port}, {state})"
