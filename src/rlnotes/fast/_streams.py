"""Buffered uniforms of many generators read in lockstep (the fast twin's random streams,
:mod:`rlnotes.fast.control`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["Streams"]


class Streams:
    """One buffer of uniforms per active run: row ``i`` holds the next numbers of ``gens[i]``
    (those of ``gens[i].random()`` one at a time, through ``prepare`` if given, which sees them
    from a draw's start). Run ``i`` reads at ``at[i] + p`` of the flat buffer: ``p`` counts the
    draws of every run, ``at[i]`` the row's start plus run ``i``'s draws alone. While no run
    drew alone (``ahead == 0``, else a bound on how far one is ahead) a draw for all is a
    slice; a refill realigns the runs."""

    def __init__(self, gens: Sequence[np.random.Generator], size: int = 1024, prepare=None):
        self.gens, self.size, self.p = list(gens), size, 0
        self.prepare = prepare or (lambda x: x)
        fresh = [self.prepare(g.random(size)) for g in self.gens]
        self._rows(np.stack(fresh), np.zeros(len(gens), np.intp))

    def _rows(self, buf: np.ndarray, off: np.ndarray) -> None:
        self.buf, self.flat = buf, buf.reshape(-1)
        self.at = np.arange(len(buf)) * self.size + off
        self.ahead = int(off.max()) if off.size else 0

    def all(self, n: int) -> np.ndarray:
        """``(runs, n)`` uniforms: ``n`` for every active run (``(runs,)`` when ``n = 1``)."""
        p = self.p + n
        if p + self.ahead > self.size:
            self._refill()
            p = n
        self.p = p
        if not self.ahead:
            return self.buf[:, p - 1] if n == 1 else self.buf[:, p - n : p]
        at = self.at + (p - n)
        return self.flat.take(at if n == 1 else at[:, None] + np.arange(n))

    def some(self, idx: np.ndarray, n: int) -> np.ndarray:
        """``(len(idx), n)`` uniforms (``n = 1``: ``(len(idx),)``) of the active runs ``idx``."""
        at = self.skip(idx, n) + self.p
        return self.flat.take(at if n == 1 else at[:, None] + np.arange(n))

    def skip(self, idx: np.ndarray | None, n: int) -> np.ndarray | None:
        """Move the runs at ``idx`` (None: all) ``n`` numbers on, unread; their ``at`` before."""
        if idx is None:
            return self.all(n)
        if self.p + self.ahead + n > self.size:
            self._refill()
        at = self.at.take(idx)
        self.at[idx] = at + n
        self.ahead += n
        return at

    def _refill(self) -> None:
        """Move each run's unused numbers to its row's front, draw the rest: aligned at p = 0."""
        starts = np.arange(len(self.gens)) * self.size
        for i, (g, k) in enumerate(zip(self.gens, (self.at - starts + self.p).tolist())):
            self.buf[i, : self.size - k] = self.buf[i, k:].copy()
            self.buf[i, self.size - k :] = self.prepare(g.random(k))
        self.p, self.ahead, self.at = 0, 0, starts

    def keep(self, mask: np.ndarray) -> None:
        """Drop the runs that are done (``mask`` False)."""
        off = self.at - np.arange(len(self.gens)) * self.size
        self.gens = [g for g, k in zip(self.gens, mask) if k]
        self._rows(self.buf[mask], off[mask])
