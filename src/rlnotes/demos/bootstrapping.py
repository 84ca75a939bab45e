"""Live plots of notebook 07: when function approximation meets bootstrapping (deck 001).

Deck 001's "When things fail!" (Boyan & Moore, NIPS 7, 1995), "What happens when we run value
iteration with a quadratic?" and "The problem of Bootstrapping!", with the two textbook
counterexamples (Sutton & Barto 2nd ed., Example 11.1 and section 11.2):

* :func:`fvi_demo` - value iteration on our grid analogue (:func:`rlnotes.envs.boyan_moore_grid`)
  with tabular and with quadratic features; an iteration slider ``k`` only selects a sweep of
  two runs computed once.
* :func:`tvr_demo` - Tsitsiklis & Van Roy's two states: ``w_k`` and the growth factor per
  sweep, with sliders for ``gamma`` and ``epsilon``.
* :func:`baird_demo` - Baird's counterexample: ``||w_k||`` of off-policy semi-gradient TD(0)
  and DP, and of on-policy DP, with a slider for ``alpha``.

Every run stops at its divergence (the package truncates its arrays there), so no plot ever
receives NaN or inf; the plot says "diverged at iteration k". Computations are cached on the
slider values; drawing uses the fast (blitting) protocol of :func:`rlnotes.widgets.live`.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

from rlnotes import approx, baird, envs, plots, widgets
from rlnotes.fast.baird import baird_fast
from rlnotes.mdp import TabularMDP

from ._common import AHEAD, BLUE, ORANGE, RED, note, style

__all__ = ["DEMOS", "baird_demo", "baird_runs", "fvi_demo", "fvi_outcome", "fvi_runs"]
__all__ += ["tvr_demo", "tvr_run"]

#: The two runs of the fitted-value-iteration figure, in their colours.
FVI_COLORS = {"tabular": BLUE, "quadratic": RED}


# ----------------------------------------------------------------------------- fitted VI
@functools.lru_cache(maxsize=8)
def fvi_runs(
    n: int = 11, gamma: float = 1.0, sweeps: int = 200
) -> tuple[TabularMDP, approx.FVIResult, approx.FVIResult]:
    """``(mdp, tabular run, quadratic run)`` of fitted value iteration, ``w_0 = 0`` (cached).

    The quadratic runs ``sweeps`` sweeps (or until it diverges). The table needs far fewer:
    moves are deterministic, so value iteration is exact after the longest path, ``2(n - 1)``
    sweeps, and then every later sweep is the same (change exactly 0); it runs
    ``min(sweeps, 2n + 8)`` sweeps and :func:`fvi_demo` shows its last sweep for larger ``k``.
    """
    mdp = envs.boyan_moore_grid(n)
    tab_sweeps = min(sweeps, 2 * n + 8)
    tab = approx.fitted_value_iteration(mdp, approx.tabular_features(mdp), gamma, tab_sweeps)
    quad = approx.fitted_value_iteration(mdp, approx.polynomial_features(mdp, 2), gamma, sweeps)
    return mdp, tab, quad


def _settled(res: approx.FVIResult) -> bool:
    """The run converged with a last change of exactly 0: every later sweep is the same."""
    return res.converged and res.changes.size > 0 and res.changes[-1] == 0.0


def _errors_to(res: approx.FVIResult, sweeps: int) -> np.ndarray:
    """``res.errors`` for sweeps ``0..sweeps``: a settled run keeps its last error."""
    if res.errors.size > sweeps or not _settled(res):
        return res.errors
    return np.r_[res.errors, np.full(sweeps + 1 - res.errors.size, res.errors[-1])]


def fvi_outcome(res: approx.FVIResult) -> str:
    """One short phrase for a table row: "DIVERGED at sweep 194", "converged, error 0.67",
    "still moving, error 0.00016" (error = ``max_s |V_K(s) - V*(s)|`` at the end)."""
    if res.diverged:
        return f"DIVERGED at sweep {res.diverged_at}"
    state = "converged" if res.converged else "still moving"
    return f"{state}, error {res.errors[-1]:.2g}"


def _images(mdp: TabularMDP, values: np.ndarray, n: int) -> np.ndarray:
    """``(K+1, n, n)`` cost images ``img[k, y-1, x-1] = V_k(x, y)`` (cost = -value)."""
    cols = np.array([x - 1 for x, _ in mdp.states])
    rows = np.array([y - 1 for _, y in mdp.states])
    img = np.zeros((values.shape[0], n, n))
    img[:, rows, cols] = mdp.to_display(values)
    return img


def _num(x: float) -> str:
    """Three significant digits, short exponents: 13.9, -1.08e6."""
    return f"{x:.3g}".replace("e+0", "e").replace("e-0", "e-").replace("e+", "e")


def _run_text(name: str, res: approx.FVIResult, k: int, nt: np.ndarray) -> tuple[int, str]:
    """The stored sweep shown for slider value ``k`` and a two-line title for that panel."""
    shown = min(k, res.iterations)
    costs = res.display_values()[shown][nt]
    err = f"max|Vₖ − V*| = {_num(res.errors[shown])}"
    if res.diverged and k >= res.iterations:
        return shown, f"{name}: diverged at sweep {res.diverged_at}\n{err} (max|V| > 1e6)"
    label = k if k <= res.iterations or _settled(res) else f"{shown} (the last computed)"
    span = f"Vₖ in [{_num(costs.min())}, {_num(costs.max())}]"
    wrong = res.policy_errors[shown]
    return shown, f"{name}, sweep {label}: {err}\n{span}; {wrong} greedy actions wrong"


def _fit_ylim(vmax: float) -> tuple[float, float]:
    """The fitted-cost axis: the exact costs [0, vmax] with room around them."""
    return -vmax, 1.6 * vmax


def _off_scale(name: str, fitted: np.ndarray, vmax: float) -> str:
    """ "quadratic: 120 states off the scale (lowest -1.08e6)" or ""."""
    lo, hi = _fit_ylim(vmax)
    out = int(((fitted < lo) | (fitted > hi)).sum())
    if not out:
        return ""
    worst = fitted[np.argmax(np.abs(fitted))]
    return f"{name}: {out} states off the scale\n(farthest {_num(worst)})"


def _draw_fit(ax, exact: np.ndarray, vmax: float) -> tuple[dict, dict]:
    """Fitted against exact cost, one dot per state (linear axes); returns the dots and
    the texts that count the states off the scale."""
    ax.plot([0, vmax], [0, vmax], ls="--", color="grey", lw=1.5, label="exact: Vₖ = V*")
    dots, off = {}, {}
    for i, (name, shift) in enumerate((("tabular", -0.18), ("quadratic", 0.18))):
        (dots[name],) = ax.plot(
            exact + shift, exact, "o", ms=4.5, color=FVI_COLORS[name], alpha=0.8, label=name
        )
        off[name] = note(ax, 0.03, 0.4 - 0.15 * i, ha="left", fontsize=plots.FONT_SIZE - 2,
                         color=FVI_COLORS[name])  # fmt: skip
    ax.set_ylim(*_fit_ylim(vmax))
    ax.set_xlim(-1, vmax + 1)
    style(ax, "exact cost V*(s) (min)", "fitted cost Vₖ(s)", ticks=plots.FONT_SIZE - 1)
    ax.legend(fontsize=plots.FONT_SIZE - 2, loc="lower left", bbox_to_anchor=(-0.02, 0.99),
              ncol=3, frameon=False, handlelength=1.2, columnspacing=0.8)  # fmt: skip
    return dots, off


def _power_of_ten(y: float, _pos: int) -> str:
    """Log-axis tick labels a student reads: 0.01, 1, 100, 10⁴, 10⁶."""
    e = int(round(np.log10(y))) if y > 0 else 0
    return f"{y:g}" if -2 <= e <= 2 else f"10{str(e).translate(_SUPERSCRIPT)}"


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_SUBSCRIPT = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def _subscript(k: int) -> str:
    """``k`` in subscript digits, as in ``w₁₀₀``."""
    return str(k).translate(_SUBSCRIPT)


def _log_ticks(ax) -> None:
    """The log y axis labelled by :func:`_power_of_ten`, no minor ticks. Plain text, not
    mathtext: the three figures read alike, and the first mathtext label of a kernel costs
    about 0.2 s (its parser and fonts)."""
    ax.yaxis.set_major_formatter(FuncFormatter(_power_of_ten))
    ax.yaxis.set_minor_locator(NullLocator())


def _draw_errors(ax, runs: dict, sweeps: int) -> tuple[dict, Any]:
    """``max_s |V_k(s) - V*(s)|`` over the sweeps on a log axis (static lines); returns the
    moving markers and the vertical line at ``k``."""
    marks = {}
    for name, res in runs.items():
        errors = np.maximum(_errors_to(res, sweeps), 1e-3)  # log axis: 0 drawn at its floor
        ax.plot(np.arange(errors.size), errors, color=FVI_COLORS[name], lw=2.2, label=name)
        (marks[name],) = ax.plot([0], [max(res.errors[0], 1e-3)], "o", ms=9,
                                 color=FVI_COLORS[name], clip_on=False)  # fmt: skip
    quad = runs["quadratic"]
    if quad.diverged:
        ax.plot([quad.diverged_at], [quad.errors[-1]], "x", ms=12, mew=3, color="black",
                clip_on=False)  # fmt: skip
        # left of the cross, above the curve's plateau: the steep rise stays clear of it
        ax.annotate(f"diverged at\nsweep {quad.diverged_at}", (quad.diverged_at, quad.errors[-1]),
                    xytext=(-60, 2), textcoords="offset points", ha="right", va="top",
                    fontsize=plots.FONT_SIZE - 1)  # fmt: skip
    vline = ax.axvline(0, color="black", lw=1, alpha=0.6)
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 3e6)
    ax.yaxis.set_major_locator(LogLocator(base=100.0))
    _log_ticks(ax)
    ax.set_xlim(0, sweeps)
    style(ax, "sweep k", "maxₛ |Vₖ(s) − V*(s)|", ticks=plots.FONT_SIZE - 1)
    ax.legend(fontsize=plots.FONT_SIZE - 2, loc="lower right", bbox_to_anchor=(1, 0.05),
              frameon=False)  # fmt: skip
    return marks, vline


def _draw_heat(panels: dict, imgs: dict, n: int, vmax: float) -> tuple[dict, dict]:
    """The cost images ``V_k(x, y)`` side by side (colour fixed to [-vmax, vmax]) with one
    colour bar and the goal named; returns the meshes and the goal labels."""
    norm = Normalize(-vmax, vmax)
    edges = np.arange(n + 1) + 0.5
    heat, goal = {}, {}
    for name, ax in panels.items():
        heat[name] = ax.pcolormesh(edges, edges, imgs[name][0], cmap=plots.COST_CMAP, norm=norm,
                                   edgecolors="face")  # fmt: skip
        ax.set_aspect("equal")
        goal[name] = ax.text(n, n, "G", ha="center", va="center", fontsize=plots.LABEL_SIZE,
                             weight="bold")  # fmt: skip
        ax.set_xticks(range(1, n + 1, 2))
        ax.set_yticks(range(1, n + 1, 2))
        ax.tick_params(labelsize=plots.FONT_SIZE)
    cbar = ax.figure.colorbar(heat["quadratic"], ax=list(panels.values()), extend="both")
    cbar.set_label("cost Vₖ (min)", fontsize=plots.LABEL_SIZE)
    cbar.ax.tick_params(labelsize=plots.FONT_SIZE - 1)
    return heat, goal


def fvi_demo(n: int = 11, gamma: float = 1.0, sweeps: int = 200, k: int = 16) -> Any:
    """Fitted value iteration sweep after sweep: tabular vs quadratic, against ``V*``.

    Top: the fitted cost-to-go ``V_k(x, y)`` of each run (cost, min; colour fixed to
    [-20, 20], so the exact ``V*`` in [0, 20] is white to red and an impossible negative cost
    is blue). Bottom left: every state's fitted cost against its exact cost (on the dashed
    line = exact). Bottom right: ``max_s |V_k(s) - V*(s)|`` over all sweeps, a marker at
    ``k``. The slider ``k`` only selects a sweep of the two cached runs; after the
    quadratic's divergence its last (finite) sweep stays on show, labelled "diverged at
    sweep k". Both axes read as plain numbers: the fit on a linear scale around the exact
    costs (states off the scale are drawn at its edge and counted), the error on a log scale.
    """
    mdp, tab, quad = fvi_runs(n, gamma, sweeps)
    runs = {"tabular": tab, "quadratic": quad}
    imgs = {name: _images(mdp, res.values, n) for name, res in runs.items()}
    nt = ~mdp.terminal
    exact = mdp.to_display(tab.V_exact)[nt]
    vmax = float(np.max(exact))

    def draw(axes: Any, k: int) -> Any:
        panels = dict(zip(runs, axes[0], strict=True))
        heat, goal = _draw_heat(panels, imgs, n, vmax)
        dots, off = _draw_fit(axes[1][0], exact, vmax)
        marks, vline = _draw_errors(axes[1][1], runs, sweeps)
        title = f"value iteration with features on the {n}x{n} cost grid (γ = {gamma:g}, w₀ = 0)"
        for ax in panels.values():  # the style once: a move only sets the text (7 ms less)
            ax.set_title("", fontsize=plots.FONT_SIZE - 1)
        axes[1][1].get_figure(root=True).suptitle(title, fontsize=plots.TITLE_SIZE)

        def update(k: int) -> list:
            changed = [vline]
            for name, ax in panels.items():
                res = runs[name]
                shown, title = _run_text(name, res, k, nt)
                heat[name].set_array(imgs[name][shown])
                ax.title.set_text(title)
                fitted = mdp.to_display(res.values[shown])[nt]
                dots[name].set_ydata(np.clip(fitted, *_fit_ylim(vmax)))
                off[name].set_text(_off_scale(name, fitted, vmax))
                marks[name].set_data(
                    [k if _settled(res) else shown], [max(res.errors[shown], 1e-3)]
                )
                changed += [heat[name], goal[name], ax.title, dots[name], marks[name], off[name]]
            vline.set_xdata([k, k])
            return changed

        update(k)  # titles in place before the layout is frozen
        return update

    k_slider = widgets.int_slider("k", 0, sweeps, value=k, description="sweep k")
    return widgets.live(draw, figsize=(10.0, 8.0), subplots=(2, 2), **AHEAD, k=k_slider)


# ----------------------------------------------------------------------------- Tsitsiklis & Van Roy
TVR_SWEEPS = 100


@functools.lru_cache(maxsize=2048)
def tvr_run(gamma: float, epsilon: float, sweeps: int = TVR_SWEEPS) -> approx.TvRResult:
    """``tsitsiklis_van_roy(gamma, sweeps, epsilon, w0=1)`` (cached on the slider values)."""
    return approx.tsitsiklis_van_roy(gamma, sweeps, epsilon, w0=1.0)


def _threshold(ax, x: float, y: float, va: str = "baseline") -> None:
    """The divergence threshold 1e6 as a dotted line, named."""
    ax.axhline(1e6, color="grey", ls=":", lw=1.5)
    ax.text(x, y, "divergence threshold 1e6", va=va, fontsize=plots.FONT_SIZE - 2)


def _tvr_weights_panel(ax) -> Any:
    """``|w_k|`` on a log scale up to the divergence or sweep 100; returns ``update``."""
    _threshold(ax, 1, 1.6e6)
    ax.axhline(1.0, color="grey", lw=1)
    (line,) = ax.semilogy([0], [1.0], color=RED, lw=2.5)
    (end,) = ax.plot([0], [1.0], "o", ms=8, color=RED, clip_on=False)  # whole at k = 100
    fate = note(ax, 0.5, 0.35, ha="center", va="baseline")
    ax.set_ylim(1e-8, 1e8)
    _log_ticks(ax)
    ax.set_xlim(0, TVR_SWEEPS)
    style(ax, "sweep k", "|wₖ|   (w₀ = 1)", ticks=plots.FONT_SIZE - 1)
    ax.set_title("", fontsize=plots.FONT_SIZE)  # a move sets only the text

    def update(res: approx.TvRResult, gamma: float, epsilon: float) -> list:
        w = np.abs(res.weights)
        nz = np.flatnonzero(w > 0)
        last = int(nz[-1]) if nz.size else 0
        line.set_data(np.arange(last + 1), w[: last + 1])
        end.set_data([last], [w[last]])
        if res.diverged:
            fate.set_text(f"diverged at iteration {res.diverged_at}")
        elif last < w.size - 1:
            fate.set_text("γ = 0: every target is 0, so w₁ = w₂ = … = 0\n(0 is off a log scale)")
        else:
            fate.set_text(f"w{_subscript(TVR_SWEEPS)} = {res.weights[-1]:.3g}")
        ax.title.set_text(f"wₖ₊₁ = {res.factor:.4g} · wₖ  (γ = {gamma:.2f}, ε = {epsilon:.2f})")
        return [line, end, fate, ax.title]

    return update


def _tvr_factor_panel(ax, gamma: float) -> Any:
    """The factor ``(6 - 4ε)/5 · γ`` over γ, the threshold ``γ*`` and the chosen γ; returns
    ``update``."""
    gammas = np.linspace(0.0, 1.0, 101)
    ax.axhspan(1.0, 1.3, color=RED, alpha=0.08)
    ax.axhline(1.0, color="black", lw=1)
    ax.text(0.02, 1.22, "factor > 1: wₖ grows", fontsize=plots.FONT_SIZE - 2)
    (curve,) = ax.plot(gammas, gammas, color=BLUE, lw=2.5)
    thresh = ax.axvline(0.5, color=BLUE, ls="--", lw=1.5)
    (point,) = ax.plot([gamma], [0.0], "o", ms=10, color=RED, clip_on=False)
    star = ax.text(0.02, 0.95, "", va="top", fontsize=plots.FONT_SIZE - 1)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.3)
    style(ax, "γ", "factor (6 − 4ε)/5 · γ", ticks=plots.FONT_SIZE - 1, below=False)
    ax.set_title("", fontsize=plots.FONT_SIZE)  # a move sets only the text

    def update(res: approx.TvRResult, gamma: float, epsilon: float) -> list:
        curve.set_ydata((6 - 4 * epsilon) / 5 * gammas)
        point.set_data([gamma], [res.factor])
        thresh.set_xdata([res.threshold, res.threshold])
        thresh.set_visible(res.threshold <= 1)
        none = "" if res.threshold <= 1 else " > 1:\nno γ in [0, 1] diverges"
        star.set_text(f"γ* = 5/(6 − 4ε) = {res.threshold:.3f}{none}")
        verdict = "diverges" if res.unstable else "converges to 0"
        ax.title.set_text(f"factor {res.factor:.3f}: {verdict}")
        return [curve, point, thresh, star, ax.title]

    return update


def tvr_demo(gamma: float = 0.9, epsilon: float = 0.0) -> Any:
    """The two-state counterexample: ``w_k`` (log scale) and the factor per sweep.

    Left: ``|w_k|`` for ``k = 0..100`` from ``w_0 = 1``, a straight line of slope
    ``log(factor)``; a run that passes 1e6 stops there ("diverged at iteration k"). Right: the
    factor ``(6 - 4 epsilon)/5 * gamma`` as a function of gamma for the chosen epsilon, the
    threshold ``gamma* = 5/(6 - 4 epsilon)`` where it crosses 1, and the chosen gamma.
    """

    def draw(axes: Any, gamma: float, epsilon: float) -> Any:
        weights, factor = _tvr_weights_panel(axes[0]), _tvr_factor_panel(axes[1], gamma)

        def update(gamma: float, epsilon: float) -> list:
            res = tvr_run(round(gamma, 6), round(epsilon, 6))
            return [*weights(res, gamma, epsilon), *factor(res, gamma, epsilon)]

        update(gamma, epsilon)
        return update

    eps_slider = widgets.epsilon_slider(epsilon)
    eps_slider.description = "ε terminate"  # what epsilon is here: a termination chance
    sliders = {"gamma": widgets.gamma_slider(gamma), "epsilon": eps_slider}
    return widgets.live(draw, figsize=(11.5, 4.8), subplots=(1, 2), **AHEAD, **sliders)


# ----------------------------------------------------------------------------- Baird
BAIRD_STEPS = 5000
#: The three runs: label -> (method of :func:`rlnotes.fast.baird.baird_fast`, colour, style).
BAIRD_RUNS = {
    "off-policy TD(0), sampled (seed 0)": ("td", RED, "-"),
    "off-policy DP, expected": ("dp", ORANGE, "--"),
    "on-policy DP, expected": ("on-policy-dp", plots.OKABE_ITO["bluish green"], "-"),
}


@functools.lru_cache(maxsize=256)
def baird_runs(alpha: float, steps: int = BAIRD_STEPS) -> dict[str, baird.BairdResult]:
    """The three runs of :func:`baird_demo` for one ``alpha`` (gamma = 0.99, cached)."""
    return {
        label: baird_fast(run[0], steps, alpha, 0.99, rng=0) for label, run in BAIRD_RUNS.items()
    }


def _baird_panel(ax) -> Any:
    """The threshold, an empty line, end cross and label per run, the axes; returns
    ``update(alpha)``."""
    _threshold(ax, BAIRD_STEPS * 0.06, 6e5, va="top")
    lines, ends, labels = {}, {}, {}
    for i, (name, (_, color, ls)) in enumerate(BAIRD_RUNS.items()):
        (lines[name],) = ax.semilogy([0], [1.0], color=color, ls=ls, lw=2.3, label=name)
        (ends[name],) = ax.plot([0], [1.0], "x", ms=12, mew=3, color=color)
        labels[name] = note(ax, 0.98, 0.95 - 0.07 * i, color=color)
    ax.set_ylim(3, 1e8)
    _log_ticks(ax)
    ax.set_xlim(0, BAIRD_STEPS)
    style(ax, "step k (TD: one transition; DP: one expected sweep)", "||wₖ||",
          ticks=plots.FONT_SIZE - 1)  # fmt: skip
    ax.xaxis.label.set_fontsize(14)
    ax.legend(fontsize=plots.FONT_SIZE - 2, loc="lower right", bbox_to_anchor=(1.0, 0.1),
              frameon=False)  # fmt: skip
    ax.set_title("", fontsize=plots.FONT_SIZE)  # a move sets only the text

    def update(alpha: float) -> list:
        runs = baird_runs(round(alpha, 6))
        for name, res in runs.items():
            # every 5th step and the last: 5000 steps drawn with 1001 points, about one per
            # pixel, and a truncated run still ends at its divergence
            k = np.unique(np.r_[np.arange(0, res.norms.size, 5), res.norms.size - 1])
            lines[name].set_data(k, res.norms[k])
            short = name.split(",")[0]
            if res.diverged:
                ends[name].set_data([res.diverged_at], [res.norms[-1]])
                labels[name].set_text(f"{short}: diverged at iteration {res.diverged_at}")
            else:
                ends[name].set_data([], [])
                labels[name].set_text(
                    f"{short}: bounded, ||w{_subscript(BAIRD_STEPS)}|| = {res.norms[-1]:.3g}"
                )
        rho = runs["off-policy DP, expected"].spectral_radius
        ax.title.set_text(f"α = {alpha:.2f}: spectral radius of off-policy DP's w ← M w: {rho:.4f}")
        return [*(a for n in runs for a in (lines[n], ends[n], labels[n])), ax.title]

    return update


def baird_demo(alpha: float = 0.01) -> Any:
    """Baird's counterexample: ``||w_k||`` (log scale) for ``k`` up to 5000, per ``alpha``.

    Off-policy semi-gradient TD(0) (one sampled transition per step, seed 0) and DP (one
    expected sweep per step) grow until they pass 1e6, where the run stops and a cross says
    "diverged at iteration k"; on-policy DP stays bounded for every alpha.
    """

    def draw(ax: Any, alpha: float) -> Any:
        update = _baird_panel(ax)
        update(alpha)  # the title in place before the layout is frozen
        return update

    return widgets.live(draw, figsize=(10, 5.4), **AHEAD, alpha=widgets.alpha_slider(alpha))


DEMOS = {"fitted_value_iteration": fvi_demo, "tsitsiklis_van_roy": tvr_demo, "baird": baird_demo}
