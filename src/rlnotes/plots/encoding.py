"""PNG bytes of a figure, written straight from the Agg buffer (the live figures' encoder)."""

from __future__ import annotations

import struct
import zlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["to_png"]


def to_png(fig: Figure, *, compress_level: int = 1, draw: bool = True) -> bytes:
    """PNG bytes of ``fig`` (drawn now unless ``draw=False``): fast, for live figures.

    Written directly from the Agg buffer: RGB (RGBA only if some pixel is transparent), no
    PNG row filter, zlib at ``compress_level`` (1: about 4 ms for 672 x 480 pixels, half the
    time of Pillow's encoder at the same level and the same size, ~45 KiB for a grid world).
    """
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    if draw:
        canvas.draw()
    return _encode_png(np.asarray(canvas.buffer_rgba()), compress_level)


def _png_chunk(tag: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(tag + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", crc)


def _encode_png(rgba: np.ndarray, level: int) -> bytes:
    """An 8-bit RGB(A) PNG of an (h, w, 4) uint8 array; every row with filter type 0 (none)."""
    opaque = int(rgba[:, :, 3].min()) == 255
    h, w, c = rgba.shape[0], rgba.shape[1], 3 if opaque else 4
    raw = np.empty((h, w * c + 1), dtype=np.uint8)
    raw[:, 0] = 0
    rows = raw[:, 1:].reshape(h, w, c)  # a view of raw: no temporary
    for channel in range(c):  # channel by channel: 3-4x faster than one strided RGB copy
        rows[:, :, channel] = rgba[:, :, channel]
    header = struct.pack(">IIBBBBB", w, h, 8, 2 if opaque else 6, 0, 0, 0)
    return b"".join(
        (
            b"\x89PNG\r\n\x1a\n",
            _png_chunk(b"IHDR", header),
            _png_chunk(b"IDAT", zlib.compress(raw, level)),
            _png_chunk(b"IEND", b""),
        )
    )
