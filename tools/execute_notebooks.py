"""Re-execute notebooks in place, top to bottom in a fresh kernel, as they are stored.

``python -m tools.execute_notebooks [NOTEBOOK ...]`` (``make notebooks``; default: every
notebook under ``notebooks/``). No timing metadata and no widget state are written (a viewer
without a kernel, nbconvert's HTML included, then shows the image stored beside each live
figure), so a re-run changes nothing but outputs that really changed; nbval checks them.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]


def run_in_fresh_kernel(nb, folder: Path, timeout: int = 600, **client_options) -> float:
    """Execute ``nb`` in place in a fresh python3 kernel working in ``folder``; the seconds it
    took (kernel start included). The kernel talks over local IPC sockets, not TCP: nothing to
    encrypt, so no kernel warning about it; it is shut down also when a cell fails."""
    with tempfile.TemporaryDirectory(prefix="rlnotes-kernel-") as tmp:
        km = KernelManager(kernel_name="python3", transport="ipc", ip=f"{tmp}/kernel")
        client = NotebookClient(
            nb, km=km, timeout=timeout, resources={"metadata": {"path": str(folder)}},
            **client_options,
        )  # fmt: skip
        start = time.perf_counter()
        try:
            client.execute()
        finally:
            seconds = time.perf_counter() - start
            if km.has_kernel:  # nbclient shuts down only the kernels it started itself
                km.shutdown_kernel(now=True)
    return seconds


def execute(path: Path, timeout: int = 600) -> float:
    """Execute ``path`` in place in its own folder; return the seconds it took."""
    nb = nbformat.read(path, as_version=4)
    nb.metadata.pop("widgets", None)  # the state of an earlier run's widgets
    seconds = run_in_fresh_kernel(
        nb,
        path.parent,
        timeout,
        record_timing=False,
        store_widget_state=False,  # static viewers then show the PNG stored beside each widget
    )
    for cell in nb.cells:
        cell.metadata.pop("execution", None)  # timestamps an earlier front end left
        if cell.cell_type == "code":
            cell.outputs = join_streams(cell.outputs)
    nbformat.write(nb, path)
    return seconds


def join_streams(outputs: list) -> list:
    """Adjacent ``stream`` outputs of the same name (stdout, stderr) as one: how the kernel
    splits a cell's printing into messages depends on timing, the stored text must not."""
    joined: list = []
    for out in outputs:
        last = joined[-1] if joined else {}
        if out.output_type == "stream" == last.get("output_type") and out.name == last.name:
            last.text += out.text
        else:
            joined.append(out)
    return joined


def main(argv: list[str]) -> int:
    paths = [Path(a) for a in argv] or sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
    for path in paths:
        print(f"{path.name}: {execute(path.resolve()):.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
