"""Live plots of notebook 02, model-based learning (deck 000 "(Transition) Model-based learning",
"Model based vs model-free: Expected age"; deck 001 "Model-Based OR Model Free?").

* :func:`model_convergence_demo`: the agent follows the slides' policy in ``cross_grid`` (true
  dynamics 0.8 / 0.1 / 0.1); an episodes slider picks how many of the (seeded, precomputed)
  episodes the counts ``N(s, a, s')`` have seen. Left: the learned model solved, ``V_hat``;
  middle: ``T_hat(s' | s, pi(s))`` against the true ``T``; right: ``max |T_hat - T|`` against the
  number of episodes.
* :func:`expected_age_demo`: ``N`` seeded samples of our synthetic age distribution; a
  sample-size slider shows ``P_hat(a)`` against ``P(a)`` and both estimates of ``E[A]``
  (model based ``sum_a P_hat(a) a``, model free ``(1/N) sum_i a_i``) settling on the true one.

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
from rlnotes.rollouts import rollouts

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


def model_convergence_demo(episodes: int = 1000, seed: int = 0, n: int = 4):
    """T_hat of ``cross_grid`` converging to the true model as the agent gathers episodes.

    ``episodes`` seeded rollouts of the slides' policy are counted once; the slider ``n``
    (1..episodes) selects the first ``n``. Returns a :class:`rlnotes.widgets.LiveFigure`.
    """
    curve, mdp, V_true = cross_grid_curve(episodes, seed)
    si = {s: i for i, s in enumerate(curve.states)}
    ai = {a: i for i, a in enumerate(curve.actions)}
    slider = widgets.int_slider("n", 1, episodes, value=n, description="episodes n")

    def draw(axes, n):
        ax_v, ax_t, ax_e = axes
        k = n - 1
        values = plots.named_values(
            ax_v, _v_table(curve, k), plots.CROSS_POSITIONS, vmin=-10, vmax=10, fmt="{:+.2f}"
        )
        ax_v.set_title("V̂: learned model solved", fontsize=plots.TITLE_SIZE)
        true_txt = ", ".join(f"{s} {V_true[s]:+.2f}" for s in "BCE")
        ax_v.text(
            0.5,
            -0.04,
            f"value (max); true $v^\\pi$: {true_txt}",
            transform=ax_v.transAxes,
            ha="center",
            va="top",
            fontsize=plots.SMALL_SIZE,
        )

        # middle: T_hat(s' | s, pi(s)) bars against the true T
        xs, true_p, labels, groups, keys = [], [], [], [], []
        x = 0.0
        for s, a, succ in _PAIRS:
            start = x
            for s2 in succ:
                xs.append(x)
                keys.append((si[s], ai[a], si[s2]))
                true_p.append(float(mdp.P[keys[-1]]))
                labels.append(s2)
                x += 1.0
            groups.append(((start + x - 1) / 2, s, a))
            x += 0.7
        xs = np.array(xs)
        bars = ax_t.bar(
            xs,
            np.zeros(len(xs)),
            width=0.8,
            color=plots.OKABE_ITO["sky blue"],
            edgecolor=plots.OKABE_ITO["blue"],
            label="T̂ (counted)",
        )
        truth = ax_t.hlines(
            true_p, xs - 0.4, xs + 0.4, colors="black", lw=3, label="true T", zorder=3
        )
        ax_t.set_xticks(xs, labels, fontsize=plots.FONT_SIZE)
        ax_t.set_ylim(0, 1.3)
        ax_t.set_xlim(xs[0] - 0.7, xs[-1] + 0.7)
        ax_t.set_ylabel("T(s, a, s')", fontsize=plots.LABEL_SIZE)
        ax_t.tick_params(labelsize=plots.FONT_SIZE)
        ax_t.legend(fontsize=plots.SMALL_SIZE, frameon=False, loc="upper center", ncol=2)
        under = blended_transform_factory(ax_t.transData, ax_t.transAxes)
        for gx, s, a in groups:  # static: drawn once into the background
            ax_t.text(
                gx,
                -0.1,
                f"({s}, {a})",
                transform=under,
                ha="center",
                va="top",
                fontsize=plots.SMALL_SIZE,
            )
        group_texts = [  # only the counts change
            ax_t.text(
                gx,
                -0.165,
                "N = 0",
                transform=under,
                ha="center",
                va="top",
                fontsize=plots.SMALL_SIZE,
            )
            for gx, _, _ in groups
        ]
        ax_t.set_title("T̂(s' | s, π(s)) vs true T", fontsize=plots.TITLE_SIZE)

        # right: error against episodes, with the 1/sqrt(n) trend
        err = np.maximum(curve.error, 1e-3)
        ax_e.plot(curve.n, err, color=plots.OKABE_ITO["blue"], lw=2, label="max |T̂ − T|")
        trend = err[-1] * np.sqrt(curve.n[-1] / curve.n)
        ax_e.plot(curve.n, trend, color="grey", ls="--", lw=1.5, label="∝ 1/√n")
        ax_e.set_xscale("log")
        ax_e.set_yscale("log")
        ax_e.set_ylim(max(err.min() / 1.5, 1e-3), 1.2)
        ax_e.set_xlim(0.8, curve.n[-1] * 1.25)
        ax_e.set_xlabel("episodes n", fontsize=plots.LABEL_SIZE)
        ax_e.grid(True, which="both", alpha=0.3)
        ax_e.tick_params(labelsize=plots.FONT_SIZE)
        ax_e.legend(fontsize=plots.SMALL_SIZE, frameon=False, loc="lower left")
        ax_e.set_title("error of the learned model", fontsize=plots.TITLE_SIZE)
        (marker,) = ax_e.plot([], [], "o", color=plots.OKABE_ITO["vermillion"], ms=10, zorder=5)
        vline = ax_e.axvline(1, color=plots.OKABE_ITO["vermillion"], lw=1, zorder=4)

        def headline(k: int) -> str:
            n_txt = _plural(int(curve.n[k]), "episode")
            return (
                f"n = {n_txt}: max |T̂ − T| = {curve.error[k]:.3f},"
                f"  V̂(C) = {curve.V_hat[k, si['C']]:+.2f} (true {V_true['C']:+.2f})"
            )

        # the headline is written now so that the layout leaves room for it
        head = axes[0].get_figure(root=True).suptitle(headline(n - 1), fontsize=plots.TITLE_SIZE)

        def update(n):
            k = int(n) - 1
            changed = values.update(_v_table(curve, k))
            for bar, key in zip(bars, keys):
                bar.set_height(float(curve.P_hat[(k, *key)]))
            for text, (_, s, a) in zip(group_texts, groups):
                text.set_text(f"N = {int(curve.N_sa[k, si[s], ai[a]])}")
            marker.set_data([curve.n[k]], [err[k]])
            vline.set_xdata([curve.n[k], curve.n[k]])
            head.set_text(headline(k))
            return [*changed, *bars, truth, *group_texts, marker, vline, head]

        return update

    return widgets.live(draw, figsize=(12.5, 4.6), subplots=(1, 3), n=slider)


def expected_age_demo(samples: int = 5000, seed: int = 0, n: int = 20):
    """Expected age ``E[A]`` two ways as the sample grows (deck 000 slide 14).

    ``samples`` seeded ages from :func:`rlnotes.model_based.sample_ages`; the slider ``N``
    (1..samples) selects the first ``N``. Left: ``P_hat(a) = num(a) / N`` against ``P(a)``;
    right: both running estimates against ``N`` with the true ``E[A]``.
    """
    ages, p = age_distribution()
    true_mean = float(ages @ p)
    curve = _age_curve(samples, seed)
    slider = widgets.int_slider("N", 1, samples, value=n, description="samples N")
    edges = np.append(curve.ages - 0.5, curve.ages[-1] + 0.5)
    blue, red = plots.OKABE_ITO["blue"], plots.OKABE_ITO["vermillion"]

    def draw(axes, N):
        ax_p, ax_c = axes
        ax_p.plot(ages, p, color="black", lw=2, label="true P(a)", zorder=3)
        steps = ax_p.stairs(
            np.zeros(curve.ages.size),
            edges,
            fill=True,
            alpha=0.6,
            color=plots.OKABE_ITO["sky blue"],
            label="P̂(a) = num(a) / N",
        )
        ax_p.axvline(true_mean, color="black", ls=":", lw=2, label=f"true E[A] = {true_mean:.2f}")
        mb_line = ax_p.axvline(0, color=blue, lw=2.5, label="model based ∑ P̂(a) a")
        mf_line = ax_p.axvline(0, color=red, lw=2, ls="--", label="model free (1/N) ∑ aᵢ")
        ax_p.set_xlim(ages[0] - 1, ages[-1] + 1)
        ax_p.set_ylim(0, 0.3)
        ax_p.set_xlabel("age a (years)", fontsize=plots.LABEL_SIZE)
        ax_p.set_ylabel("probability", fontsize=plots.LABEL_SIZE)
        ax_p.tick_params(labelsize=plots.FONT_SIZE)
        ax_p.legend(fontsize=plots.SMALL_SIZE, frameon=False, loc="upper right")
        ax_p.set_title("the model: P̂(a) vs P(a)", fontsize=plots.TITLE_SIZE)

        plots.learning_curves(
            ax_c,
            {"model based": curve.model_based, "model free": curve.model_free},
            x=curve.n,
            xlabel="samples N",
            ylabel="estimate of E[A] (years)",
            legend=False,
        )
        ax_c.axhline(true_mean, color="black", ls=":", lw=2, label="true E[A]")
        ax_c.set_xscale("log")
        ax_c.set_xlim(0.8, curve.n[-1] * 1.25)
        lo, hi = np.quantile(np.r_[curve.model_free[2:], true_mean], [0, 1])
        ax_c.set_ylim(min(lo, true_mean) - 1.5, max(hi, true_mean) + 1.5)
        ax_c.legend(fontsize=plots.SMALL_SIZE, frameon=False, loc="upper right")
        ax_c.set_title("two routes to E[A]", fontsize=plots.TITLE_SIZE)
        (mb_dot,) = ax_c.plot([], [], "o", color=blue, ms=11, zorder=5)
        (mf_dot,) = ax_c.plot([], [], "o", color=red, ms=6, zorder=6)

        def headline(k: int) -> str:
            mb, mf = curve.model_based[k], curve.model_free[k]
            n_txt = _plural(int(curve.n[k]), "sample")
            return (
                f"N = {n_txt}: model based {mb:.2f}, model free {mf:.2f}, "
                f"true E[A] = {true_mean:.2f} (years)"
            )

        head = axes[0].get_figure(root=True).suptitle(headline(N - 1), fontsize=plots.TITLE_SIZE)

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

    return widgets.live(draw, figsize=(13, 4.8), subplots=(1, 2), N=slider)


@functools.lru_cache(maxsize=4)
def _age_curve(samples: int, seed: int):
    """Both running estimates for every sample size 1..samples (seeded samples)."""
    x = sample_ages(samples, rng=seed)
    return expected_age_curve(x, checkpoints=range(1, samples + 1))


DEMOS = {
    "model_convergence_demo": model_convergence_demo,
    "expected_age_demo": expected_age_demo,
}
