"""Command line: ``python -m rlnotes lab [--port N]`` and ``python -m rlnotes doctor``.

``lab`` (what ``make lab`` runs) serves the lecture notebooks with JupyterLab on 127.0.0.1 with
a token, prints the URL and stays in the foreground until Ctrl-C. The server has fresh settings
every time (see ``rlnotes.cli.labserver``): no news popup, never starting in presenting mode.
``doctor`` checks the installation and prints a fix for each problem (exit code 1 on any).
"""

from __future__ import annotations

import argparse
import signal
import socket
import sys
import webbrowser
from pathlib import Path

from rlnotes.cli import doctor
from rlnotes.cli.labserver import LabServer, LabServerError, free_port


def find_notebooks() -> Path:
    """``notebooks/`` of the repository: under the current directory (``make lab`` runs in the
    repo root), else next to the package's ``src/`` folder (an editable install)."""
    candidates = [Path.cwd() / "notebooks", Path(__file__).resolve().parents[3] / "notebooks"]
    for folder in candidates:
        if folder.is_dir():
            return folder.resolve()
    tried = ", ".join(str(c) for c in candidates)
    raise FileNotFoundError(f"no notebooks/ folder found (tried {tried}); run from the repo root")


def port_is_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def _stop_on_signal(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)  # unwinds through `with LabServer`, which stops the server


def run_lab(port: int | None, open_browser: bool = False) -> int:
    root = find_notebooks()
    if port is not None and not port_is_free(port):
        new = free_port()
        print(f"port {port} is in use (another Jupyter?); using {new} instead", flush=True)
        port = new
    signal.signal(signal.SIGINT, signal.default_int_handler)  # Ctrl-C, even if inherited ignored
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _stop_on_signal)
    print(f"starting JupyterLab on {root} ...", flush=True)
    try:
        with LabServer(root, port=port) as lab:
            print(
                f"\n  JupyterLab is serving {root}\n  open: {lab.token_url}\n"
                f"  (server log: {lab.log_path})\n  press Ctrl-C to stop\n",
                flush=True,
            )
            if open_browser:
                webbrowser.open(lab.token_url)
            code = lab.wait()
            print(f"JupyterLab exited by itself (code {code}):\n{lab.log_tail()}", file=sys.stderr)
            return 1
    except KeyboardInterrupt:
        print("\nstopped", flush=True)
        return 0
    except LabServerError as err:
        print(f"could not start JupyterLab: {err}", file=sys.stderr)
        return 1


def _port(text: str) -> int:
    """A TCP port for argparse: an int in [1, 65535] (argparse turns the error into one line,
    exit status 2)."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an int in [1, 65535], got {text!r}") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"must be an int in [1, 65535], got {port}")
    return port


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rlnotes", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    lab = commands.add_parser("lab", help="serve notebooks/ in JupyterLab (make lab)")
    lab.add_argument(
        "--port", type=_port, default=None, help="port on 127.0.0.1, 1-65535 (default: free)"
    )
    lab.add_argument("--open", action="store_true", help="also open the URL in a web browser")
    commands.add_parser("doctor", help="check the installation; print fixes (make doctor)")
    args = parser.parse_args(argv)
    if args.command == "lab":
        return run_lab(args.port, args.open)
    return doctor.main()


if __name__ == "__main__":
    sys.exit(main())
