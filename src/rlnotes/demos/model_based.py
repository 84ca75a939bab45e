"""Live plots of notebook 02, model-based learning (deck 000 "(Transition) Model-based learning",
"Model based vs model-free: Expected age"; deck 001 "Model-Based OR Model Free?").

* :func:`model_convergence_demo`: the counts ``N(s, a, s')`` of the slides' policy in
  ``cross_grid`` (true dynamics 0.8 / 0.1 / 0.1) after ``n`` of the seeded episodes: the learned
  model ``T_hat`` and its solution ``V_hat`` converging to the true ones.
* :func:`expected_age_demo`: ``E[A]`` of our synthetic age distribution two ways (model based
  ``sum_a P_hat(a) a``, model free ``(1/N) sum_i a_i``) settling on the true one as ``N`` grows.

Both use the fast update protocol of :func:`rlnotes.widgets.live`: all the learning is done once
(cached with ``lru_cache``), a slider move only selects a prefix and moves artists.
"""

from __future__ import annotations

import functools

import numpy as np
from matplotlib.transforms import blended_transform_factory

from rlnotes import plots, widgets
from rlnotes.envs import CROSS_POLICY, cross_grid
from rlnotes.mdp import policy_evaluation
from rlnotes.model_based import age_distribution, expected_age_curve, model_curve, sample_ages
from rlnotes.plots._stamp import stamp_line
from rlnotes.rollouts import rollouts

from ._common import AHEAD, BLUE, RED, label_axes

__all__ = [
    "DEMOS",
    "SLIDE_POLICY",
    "cross_grid_curve",
    "expected_age_demo",
    "model_convergence_demo",
]

#: The input policy of deck 000's grid example (B east, C east, E north, exits at A and D).
SLIDE_POLICY = dict(CROSS_POLICY)

#: The ``(s, pi(s))`` pairs drawn as bars and the successors the true model allows.
_PAIRS = (("B", "east", ("C", "B")), ("C", "east", ("D", "A", "E")), ("E", "north", ("C", "E")))


@functools.lru_cache(maxsize=8)
def cross_grid_curve(episodes: int = 1000, seed: int = 0, noise: float = 0.2):
    """``(curve, mdp, V_true)``: :func:`rlnotes.model_based.model_curve` of ``episodes`` seeded
    episodes of :data:`SLIDE_POLICY` in ``cross_grid(noise)``, the true MDP, and the true
    ``V^pi`` (gamma = 1) as ``{state: value}``."""
    mdp = cross_grid(noise=noise).mdp
    eps = rollouts(mdp, SLIDE_POLICY, episodes, rng=seed)
    curve = model_curve(eps, mdp, gamma=1.0)
    V_true = policy_evaluation(mdp, SLIDE_POLICY, 1.0, method="exact").table()
    return curve, mdp, V_true


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _v_table(curve, k: int) -> dict:
    """``{state: V_hat}`` after checkpoint ``k``; NaN (drawn as '–') for states never seen."""
    seen = (curve.N[k].sum(axis=(1, 2)) > 0) | (curve.N[k].sum(axis=(0, 1)) > 0)
    return {
        s: float(curve.V_hat[k, i]) if seen[i] else float("nan")
        for i, s in enumerate(curve.states)
        if s != "x"
    }


def _suptitle(axes, text: str):
    """The figure's headline (written at once, so that the layout leaves room for it)."""
    return stamp_line(axes[0].get_figure(root=True).suptitle(text, fontsize=plots.TITLE_SIZE))


def _model_panel(ax, curve, mdp) -> tuple:
    """Bars of ``T_hat(s' | s, pi(s))`` (zero until updated) against the true ``T``, grouped by
    ``(s, pi(s))`` with a count ``N = ..`` under each group. Returns ``(bars, truth, keys,
    count texts)``, ``keys[i] = (s, a, s')`` as indices of bar ``i``."""
    si, ai = {s: i for i, s in enumerate(curve.states)}, {a: i for i, a in enumerate(curve.actions)}
    xs, keys, labels, groups, x = [], [], [], [], 0.0
    for s, a, succ in _PAIRS:
        start = x
        for s2 in succ:
            xs.append(x)
            keys.append((si[s], ai[a], si[s2]))
            labels.append(s2)
            x += 1.0
        groups.append(((start + x - 1) / 2, s, a))
        x += 0.7
    xs = np.array(xs)
    bars = ax.bar(xs, np.zeros(len(xs)), width=0.8, color=plots.OKABE_ITO["sky blue"],
                  edgecolor=BLUE, label="T̂ (counted)")  # fmt: skip
    true_p = [float(mdp.P[key]) for key in keys]
    truth = ax.hlines(true_p, xs - 0.4, xs + 0.4, colors="black", lw=3, label="true T", zorder=3)
    ax.set_xticks(xs, labels, fontsize=plots.FONT_SIZE)
    ax.set_ylim(0, 1.3)
    ax.set_xlim(xs[0] - 0.7, xs[-1] + 0.7)
    label_axes(ax, ylabel="T(s, a, s')", legend="upper center", ncol=2)
    under = blended_transform_factory(ax.transData, ax.transAxes)
    style = {"transform": under, "ha": "center", "va": "top", "fontsize": plots.SMALL_SIZE}
    for gx, s, a in groups:  # static: drawn once into the background
        ax.text(gx, -0.1, f"({s}, {a})", **style)
    counts = {(si[s], ai[a]): ax.text(gx, -0.165, "N = 0", **style) for gx, s, a in groups}
    ax.set_title("T̂(s' | s, π(s)) vs true T", fontsize=plots.TITLE_SIZE)
    return bars, truth, keys, counts


def _error_panel(ax, curve) -> tuple:
    """``max |T_hat - T|`` against the episodes (log-log) with the ``1/sqrt(n)`` trend; returns
    the clipped errors, and a marker and a line that show the slider's ``n``."""
    err = np.maximum(curve.error, 1e-3)
    ax.plot(curve.n, err, color=BLUE, lw=2, label="max |T̂ − T|")
    trend = err[-1] * np.sqrt(curve.n[-1] / curve.n)
    ax.plot(curve.n, trend, color="grey", ls="--", lw=1.5, label="∝ 1/√n")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(max(err.min() / 1.5, 1e-3), 1.2)
    ax.set_xlim(0.8, curve.n[-1] * 1.25)
    label_axes(ax, "error of the learned model", xlabel="episodes n", grid="both",
               legend="lower left")  # fmt: skip
    (marker,) = ax.plot([], [], "o", color=RED, ms=10, zorder=5)
    vline = ax.axvline(1, color=RED, lw=1, zorder=4)
    return err, marker, vline


def model_convergence_demo(episodes: int = 1000, seed: int = 0, n: int = 4):
    """T_hat of ``cross_grid`` converging to the true model as the agent gathers episodes.

    ``episodes`` seeded rollouts of the slides' policy are counted once; the slider ``n``
    (1..episodes) selects the first ``n``. Left: the learned model solved, ``V_hat``; middle:
    ``T_hat(s' | s, pi(s))`` against the true ``T``; right: ``max |T_hat - T|`` against ``n``.
    Returns a :class:`rlnotes.widgets.LiveFigure`.
    """
    curve, mdp, V_true = cross_grid_curve(episodes, seed)
    C = curve.states.index("C")
    true_txt = ", ".join(f"{s} {V_true[s]:+.2f}" for s in "BCE")

    def headline(k: int) -> str:
        return (
            f"n = {_plural(int(curve.n[k]), 'episode')}: max |T̂ − T| = {curve.error[k]:.3f},"
            f"  V̂(C) = {curve.V_hat[k, C]:+.2f} (true {V_true['C']:+.2f})"
        )

    def draw(axes, n):
        ax_v, ax_t, ax_e = axes
        values = plots.named_values(ax_v, _v_table(curve, n - 1), plots.CROSS_POSITIONS,
                                    vmin=-10, vmax=10, fmt="{:+.2f}")  # fmt: skip
        ax_v.set_title("V̂: learned model solved", fontsize=plots.TITLE_SIZE)
        ax_v.text(0.5, -0.04, f"value (max); true $v^\\pi$: {true_txt}", transform=ax_v.transAxes,
                  ha="center", va="top", fontsize=plots.SMALL_SIZE)  # fmt: skip
        bars, truth, keys, counts = _model_panel(ax_t, curve, mdp)
        err, marker, vline = _error_panel(ax_e, curve)
        head = _suptitle(axes, headline(n - 1))

        def update(n):
            k = int(n) - 1
            changed = values.update(_v_table(curve, k))
            for bar, key in zip(bars, keys):
                bar.set_height(float(curve.P_hat[(k, *key)]))
            for (s, a), text in counts.items():
                text.set_text(f"N = {int(curve.N_sa[k, s, a])}")
            marker.set_data([curve.n[k]], [err[k]])
            vline.set_xdata([curve.n[k], curve.n[k]])
            head.set_text(headline(k))
            return [*changed, *bars, truth, *counts.values(), marker, vline, head]

        return update

    slider = widgets.int_slider("n", 1, episodes, value=n, description="episodes n")
    return widgets.live(draw, figsize=(12.5, 4.6), subplots=(1, 3), **AHEAD, n=slider)


def _age_panel(ax, ages, p, true_mean, edges, n_ages: int) -> tuple:
    """``P_hat(a)`` as steps (zero until updated) against ``P(a)``, the true ``E[A]`` and a line
    for each estimate; returns ``(steps, model-based line, model-free line)``."""
    ax.plot(ages, p, color="black", lw=2, label="true P(a)", zorder=3)
    steps = ax.stairs(np.zeros(n_ages), edges, fill=True, alpha=0.6,
                      color=plots.OKABE_ITO["sky blue"], label="P̂(a) = num(a) / N")  # fmt: skip
    ax.axvline(true_mean, color="black", ls=":", lw=2, label=f"true E[A] = {true_mean:.2f}")
    mb_line = ax.axvline(0, color=BLUE, lw=2.5, label="model based ∑ P̂(a) a")
    mf_line = ax.axvline(0, color=RED, lw=2, ls="--", label="model free (1/N) ∑ aᵢ")
    ax.set_xlim(ages[0] - 1, ages[-1] + 1)
    ax.set_ylim(0, 0.3)
    label_axes(ax, "the model: P̂(a) vs P(a)", xlabel="age a (years)", ylabel="probability",
               legend="upper right")  # fmt: skip
    return steps, mb_line, mf_line


def _routes_panel(ax, curve, true_mean: float) -> tuple:
    """Both running estimates of ``E[A]`` against ``N`` (log scale) with the true one; returns
    the two dots that mark the slider's ``N``."""
    plots.learning_curves(ax, {"model based": curve.model_based, "model free": curve.model_free},
                          x=curve.n, xlabel="samples N", ylabel="estimate of E[A] (years)",
                          legend=False)  # fmt: skip
    ax.axhline(true_mean, color="black", ls=":", lw=2, label="true E[A]")
    ax.set_xscale("log")
    ax.set_xlim(0.8, curve.n[-1] * 1.25)
    lo, hi = np.quantile(np.r_[curve.model_free[2:], true_mean], [0, 1])
    ax.set_ylim(min(lo, true_mean) - 1.5, max(hi, true_mean) + 1.5)
    ax.legend(fontsize=plots.SMALL_SIZE, frameon=False, loc="upper right")
    ax.set_title("two routes to E[A]", fontsize=plots.TITLE_SIZE)
    (mb_dot,) = ax.plot([], [], "o", color=BLUE, ms=11, zorder=5)
    (mf_dot,) = ax.plot([], [], "o", color=RED, ms=6, zorder=6)
    return mb_dot, mf_dot


def expected_age_demo(samples: int = 5000, seed: int = 0, n: int = 20):
    """Expected age ``E[A]`` two ways as the sample grows (deck 000 slide 14).

    ``samples`` seeded ages from :func:`rlnotes.model_based.sample_ages`; the slider ``N``
    (1..samples) selects the first ``N``. Left: ``P_hat(a) = num(a) / N`` against ``P(a)``;
    right: both running estimates against ``N`` with the true ``E[A]``.
    """
    ages, p = age_distribution()
    true_mean = float(ages @ p)
    curve = _age_curve(samples, seed)
    edges = np.append(curve.ages - 0.5, curve.ages[-1] + 0.5)

    def headline(k: int) -> str:
        mb, mf = curve.model_based[k], curve.model_free[k]
        return (
            f"N = {_plural(int(curve.n[k]), 'sample')}: model based {mb:.2f}, model free "
            f"{mf:.2f}, true E[A] = {true_mean:.2f} (years)"
        )

    def draw(axes, N):
        ax_p, ax_c = axes
        steps, mb_line, mf_line = _age_panel(ax_p, ages, p, true_mean, edges, curve.ages.size)
        mb_dot, mf_dot = _routes_panel(ax_c, curve, true_mean)
        head = _suptitle(axes, headline(N - 1))

        def update(N):
            k = int(N) - 1
            steps.set_data(curve.P_hat[k])
            mb, mf = float(curve.model_based[k]), float(curve.model_free[k])
            mb_line.set_xdata([mb, mb])
            mf_line.set_xdata([mf, mf])
            mb_dot.set_data([curve.n[k]], [mb])
            mf_dot.set_data([curve.n[k]], [mf])
            head.set_text(headline(k))
            return [steps, mb_line, mf_line, mb_dot, mf_dot, head]

        return update

    slider = widgets.int_slider("N", 1, samples, value=n, description="samples N")
    return widgets.live(draw, figsize=(13, 4.8), subplots=(1, 2), **AHEAD, N=slider)


@functools.lru_cache(maxsize=4)
def _age_curve(samples: int, seed: int):
    """Both running estimates for every sample size 1..samples (seeded samples)."""
    x = sample_ages(samples, rng=seed)
    return expected_age_curve(x, checkpoints=range(1, samples + 1))


DEMOS = {"model_convergence_demo": model_convergence_demo, "expected_age_demo": expected_age_demo}
