"""Learning curves (mean over runs with a band) and the bandit testbed's reward violins."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes

from .._validate import check_int
from ._base import Drawn, _axes
from ._style import (
    FONT_SIZE,
    LINE_COLORS,
    LINE_STYLES,
    OKABE_ITO,
    SMALL_SIZE,
    _set_title,
    _style_axes,
)

__all__ = ["CurvesView", "bandit_distributions", "learning_curves"]


class CurvesView(Drawn):
    """Mean lines with bands over runs; ``update`` replaces the data in place."""

    def __init__(
        self,
        ax: Axes,
        band: str,
        quantiles: tuple[float, float],
        smooth: int,
        ylim: tuple[float, float] | None,
        x: Any,
        owns_figure: bool = False,
    ) -> None:
        super().__init__(ax, owns_figure)
        self.band, self.quantiles, self.smooth, self.ylim, self.x = band, quantiles, smooth, ylim, x
        self.lines: dict[str, Any] = {}
        self.bands: dict[str, Any] = {}

    @property
    def artists(self) -> list[Artist]:
        return [*self.lines.values(), *self.bands.values()]

    def _stats(
        self, data: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
        arr = np.asarray(data, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] == 0:
            raise ValueError(f"a curve must be an array (runs, T) or (T,), got shape {arr.shape}")
        if self.smooth > 1:
            kernel = np.ones(self.smooth) / self.smooth
            arr = np.array([np.convolve(row, kernel, mode="valid") for row in arr])
        runs, T = arr.shape
        x = np.arange(1, T + 1) + (self.smooth - 1) if self.x is None else np.asarray(self.x)[-T:]
        mean = arr.mean(axis=0)
        if runs == 1:
            return x, mean, None, None
        if self.band == "quantile":
            lo, hi = np.quantile(arr, self.quantiles, axis=0)
            return x, mean, lo, hi
        half = arr.std(axis=0, ddof=1) / (math.sqrt(runs) if self.band == "sem" else 1.0)
        return x, mean, mean - half, mean + half

    def update(self, curves: Mapping[str, Any]) -> list[Artist]:
        """New curve data for the same labels; returns the artists (and the Axes if it rescaled)."""
        changed: list[Artist] = []
        lows, highs = [], []
        for i, (label, data) in enumerate(curves.items()):
            x, mean, lo, hi = self._stats(data)
            changed += self._curve(i, label, x, mean, lo, hi)
            lows.append(np.nanmin(mean if lo is None else np.fmin(lo, mean)))
            highs.append(np.nanmax(mean if hi is None else np.fmax(hi, mean)))
        if self.ylim is None and lows and self._rescale(float(min(lows)), float(max(highs))):
            changed.append(self.ax)
        legend = self.ax.get_legend()
        return changed if legend is None else [*changed, legend]  # drawn over the lines again

    def _curve(self, i: int, label: str, x, mean, lo, hi) -> list[Artist]:
        """Draw (first time) or move one mean line and its band."""
        if label not in self.lines:
            color, ls = LINE_COLORS[i % len(LINE_COLORS)], LINE_STYLES[i % len(LINE_STYLES)]
            (self.lines[label],) = self.ax.plot(x, mean, lw=2.2, label=label, color=color, ls=ls)
        else:
            self.lines[label].set_data(x, mean)
        if lo is None:
            return [self.lines[label]]
        if label not in self.bands:
            color = self.lines[label].get_color()
            self.bands[label] = self.ax.fill_between(x, lo, hi, color=color, alpha=0.2, lw=0)
        else:
            self.bands[label].set_data(x, lo, hi)
        return [self.lines[label], self.bands[label]]

    def _rescale(self, lo: float, hi: float) -> bool:
        """Fit the axes to the data (when no ``ylim`` is fixed); ``True`` if they changed."""
        pad = 0.05 * (hi - lo) or 0.5
        xs = [ln.get_xdata() for ln in self.lines.values()]
        xlim = (min(float(np.min(v)) for v in xs), max(float(np.max(v)) for v in xs))
        if xlim[0] == xlim[1]:
            xlim = (xlim[0] - 0.5, xlim[1] + 0.5)
        if (lo - pad, hi + pad) == self.ax.get_ylim() and xlim == self.ax.get_xlim():
            return False
        self.ax.set_ylim(lo - pad, hi + pad)
        self.ax.set_xlim(*xlim)
        return True


def learning_curves(
    ax: Axes | None,
    curves: Mapping[str, Any],
    *,
    band: str = "std",
    quantiles: tuple[float, float] = (0.1, 0.9),
    xlabel: str = "episode",
    ylabel: str | None = None,
    cost: bool = False,
    x: Any = None,
    smooth: int = 1,
    ylim: tuple[float, float] | None = None,
    title: str | None = None,
    legend: bool = True,
) -> CurvesView:
    """Mean over runs of each curve, with a band: ``curves = {label: (runs, T) or (T,) array}``.

    ``band``: ``"std"`` (mean ± sample standard deviation over runs), ``"sem"`` (mean ± standard
    error, std / sqrt(runs)) or ``"quantile"`` (the ``quantiles`` of the runs, default 10-90 %).
    One run draws no band. ``smooth=w`` averages each run over a trailing window of ``w`` steps
    first. The y label says the convention: ``cost per episode (min)`` with ``cost=True``, else
    ``return per episode (max)``. x starts at 1 (the first episode or step).
    """
    if band not in ("std", "sem", "quantile"):
        raise ValueError(f"band must be 'std', 'sem' or 'quantile', got {band!r}")
    smooth = check_int("smooth", smooth, 1)
    ax, owns = _axes(ax)
    view = CurvesView(ax, band, quantiles, smooth, ylim, x, owns)
    view.update(curves)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if ylabel is None:
        ylabel = "cost per episode (min)" if cost else "return per episode (max)"
    ax.set(xlabel=xlabel, ylabel=ylabel)  # sized by _style_axes
    ax.grid(True, alpha=0.3)
    ax.set_axisbelow(True)  # grid under the bands, as a blitted live figure draws them too
    _style_axes(ax)
    if legend and curves:
        ax.legend(fontsize=FONT_SIZE, frameon=False)
    _set_title(ax, title)
    return view


# ----------------------------------------------------------------------------- bandits
def bandit_distributions(
    ax: Axes | None,
    q_star: Sequence[float],
    samples: Any = None,
    *,
    sd: float = 1.0,
    title: str | None = None,
) -> Drawn:
    """Reward distribution of each arm as a violin (Sutton & Barto, Fig. 2.1).

    ``q_star``: the true action values ``q*(a)``, ``a = 1..k``. ``samples``: an array
    ``(n, k)`` of observed rewards per arm, drawn as sampled violins; ``None`` draws the exact
    densities of ``N(q*(a), sd^2)`` instead (the testbed's reward model).
    """
    ax, owns = _axes(ax, figsize=(8, 5))
    q = np.asarray(q_star, dtype=float)
    k = q.size
    positions = np.arange(1, k + 1)
    if samples is None:
        stats = []
        for mu in q:
            coords = np.linspace(mu - 3.5 * sd, mu + 3.5 * sd, 200)
            vals = np.exp(-0.5 * ((coords - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi))
            stats.append({"coords": coords, "vals": vals, "mean": mu, "median": mu,
                          "min": coords[0], "max": coords[-1]})  # fmt: skip
        parts = ax.violin(stats, positions=positions, widths=0.8, showextrema=False)
    else:
        data = np.asarray(samples, dtype=float)
        if data.ndim != 2 or data.shape[1] != k:
            raise ValueError(f"samples must have shape (n, {k}), got {data.shape}")
        parts = ax.violinplot(data, positions=positions, widths=0.8, showextrema=False)
    for body in parts["bodies"]:
        body.set_facecolor(OKABE_ITO["sky blue"])
        body.set_edgecolor(OKABE_ITO["blue"])
        body.set_alpha(0.7)
    ax.hlines(q, positions - 0.4, positions + 0.4, colors="black", lw=2)
    if k <= 10:
        for a, mu in zip(positions, q, strict=True):
            ax.text(a + 0.42, mu, f"$q_*({a})$", va="center", fontsize=SMALL_SIZE - 2)
    ax.axhline(0.0, color="grey", ls="--", lw=1)
    ax.set_xticks(positions)
    ax.set_xlim(0.4, k + 0.9)
    ax.set(xlabel="action", ylabel="reward distribution")
    _style_axes(ax)
    _set_title(ax, title)
    return Drawn(ax, owns)
