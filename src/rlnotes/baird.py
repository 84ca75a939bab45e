"""Baird's counterexample and the deadly triad (deck 001, "When things fail!").

Sutton & Barto 2nd ed., section 11.2 (Figures 11.1 and 11.2): seven states, eight weights,
all rewards 0, behaviour "dashed" with probability 6/7. Semi-gradient off-policy TD(0)::

    w <- w + alpha rho (R + gamma v(S', w) - v(S, w)) grad v(S, w)

diverges with these linear features, and so does its expected version (DP). :func:`deadly_triad`
runs the eight combinations of function approximation / bootstrapping / off-policy
distribution (S&B section 11.3). The fast twin, every step as a matrix product, is
:func:`rlnotes.fast.baird.baird_fast`.

Measured with :func:`baird` (alpha = 0.01, gamma = 0.99): ``||w_0|| = 10.34``; "dp" reaches
436.9 after 1000 sweeps (42x; spectral radius of ``M`` 1.00239) and crosses 1e6 at sweep 4190;
"td" grows by 22x-66x in 1000 steps and crosses 1e6 at steps 3845-4752 (seeds 0-9).
"on-policy-dp" never exceeds ``||w_0||`` (spectral radius 1: the null space of ``X`` does not
move), nor does "on-policy-td" (seeds 0-2, 1000 steps), and both tend to the projection of
``w_0`` on that null space, ``-22/6.5 * (-1/2, ..., -1/2, -2, 1)`` with norm 8.63, where
``v = 0`` everywhere ("on-policy-dp": ``max|v| < 1e-10`` after 200000 sweeps).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._validate import RngLike, as_rng, check_alpha, check_gamma, check_int, check_positive

__all__ = [
    "BAIRD_METHODS",
    "BAIRD_W0",
    "BairdResult",
    "TriadCell",
    "baird",
    "baird_features",
    "baird_result",
    "check_choice",
    "check_run",
    "deadly_triad",
]


def check_choice(name: str, value: object, allowed: Sequence[str]) -> str:
    """One of a few named options."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return str(value)


# --------------------------------------------------------------------------- Baird's counterexample
BAIRD_W0 = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 10.0, 1.0])
BAIRD_METHODS = ("td", "dp", "on-policy-td", "on-policy-dp")
_LOWER = 6  # index of the lower state


def baird_features() -> np.ndarray:
    """Baird's ``(7, 8)`` features (S&B Figure 11.1), 0-based: upper ``i = 0..5`` has
    ``v = 2 w_i + w_7``, the lower state ``v = w_6 + 2 w_7``."""
    X = np.zeros((7, 8))
    X[np.arange(6), np.arange(6)] = 2.0
    X[:6, 7] = 1.0
    X[_LOWER, 6], X[_LOWER, 7] = 1.0, 2.0
    return X


def _baird_mu(on_policy: bool, gamma: float) -> np.ndarray:
    """State distribution: b's stationary (uniform) or pi's on-policy distribution."""
    if not on_policy:
        return np.full(7, 1.0 / 7.0)
    return np.r_[np.full(6, (1.0 - gamma) / 7.0), (1.0 + 6.0 * gamma) / 7.0]


def _baird_update_matrix(
    X: np.ndarray, mu: np.ndarray, alpha: float, gamma: float, bootstrap: bool
) -> np.ndarray:
    """The expected update ``w <- M w`` (the reward and v_pi are 0, so it is linear)."""
    D = np.diag(mu)
    P_pi = np.zeros((7, 7))
    P_pi[:, _LOWER] = 1.0
    inner = gamma * P_pi - np.eye(7) if bootstrap else -np.eye(7)
    return np.eye(X.shape[1]) + alpha * X.T @ D @ inner @ X


@dataclass
class BairdResult:
    """What :func:`baird` returns.

    ``weights`` ``(K+1, d)``, ``values`` ``(K+1, 7)`` = ``X w``, ``norms`` ``(K+1,)`` =
    ``||w_k||``; ``growth`` = ``norms[-1] / norms[0]``; ``spectral_radius`` of the expected
    update matrix ``M`` (``w <- M w`` in expectation): > 1 means divergence from a generic start.
    ``K`` = ``steps`` or ``diverged_at`` (``||w|| > divergence_threshold``).
    """

    method: str
    features: str
    bootstrap: bool
    weights: np.ndarray
    values: np.ndarray
    norms: np.ndarray
    spectral_radius: float
    diverged: bool
    diverged_at: int | None
    steps: int
    alpha: float
    gamma: float
    message: str

    @property
    def growth(self) -> float:
        return float(self.norms[-1] / self.norms[0]) if self.norms[0] > 0 else float("inf")


def baird(
    method: str,
    steps: int,
    alpha: float = 0.01,
    gamma: float = 0.99,
    rng: RngLike = None,
    *,
    features: str = "baird",
    target: str = "bootstrap",
    divergence_threshold: float = 1e6,
) -> BairdResult:
    """Baird's counterexample (S&B 2nd ed. section 11.2, Figures 11.1 and 11.2).

    Seven states, eight weights: upper states ``i = 0..5`` have ``v(i) = 2 w_i + w_7``, the lower
    state ``v(6) = w_6 + 2 w_7``; ``w_0 = (1, 1, 1, 1, 1, 1, 10, 1)``; all rewards 0 (so
    ``v_pi = 0``), ``gamma = 0.99``. Behaviour ``b``: *dashed* w.p. 6/7 (to one of the six upper
    states uniformly), *solid* w.p. 1/7 (to the lower state); target ``pi``: always solid. So
    ``rho = pi/b`` is 7 for solid and 0 for dashed.

    ``method``:

    * ``"td"`` - semi-gradient off-policy TD(0), S&B eq. 11.2:
      ``w <- w + alpha rho_t (R + gamma v(S') - v(S)) grad v(S)``, one sampled transition per
      step, ``S`` from b's stationary distribution (uniform over the 7 states: under ``b`` the
      next state is uniform whatever the current one, so this is b's own trajectory).
    * ``"dp"`` - semi-gradient expected DP, S&B eq. 11.9, one sweep per step:
      ``w <- w + alpha/|S| sum_s (E_pi[R + gamma v(S') | s] - v(s)) grad v(s)``.
    * ``"on-policy-td"`` - the same TD(0) with ``rho = 1`` and ``S`` drawn i.i.d. from pi's
      on-policy distribution. The continuing chain's stationary distribution is a point mass on
      the lower state (upper states would never be updated); we read gamma as a continuation
      probability with restarts from the uniform start (S&B eq. 9.2): ``mu_pi = (1-gamma)/7``
      on each upper state and ``(1+6 gamma)/7`` (0.9914) on the lower one.
    * ``"on-policy-dp"`` - the expected version of the previous: sum over ``s`` weighted by
      ``mu_pi`` instead of ``1/|S|``.

    ``features="tabular"`` uses one-hot features over the 7 states (start ``v_0 = X w_0`` as in
    Baird's, i.e. (3, 3, 3, 3, 3, 3, 12)); ``target="monte-carlo"`` replaces the bootstrapped
    target ``R + gamma v(S')`` by the return ``G``. All rewards are 0, so every return is 0 and so
    is its importance-sampled version ``rho_{t:T} G``: the update is ``w <- w + alpha (0 - v(S))
    grad v(S)``, a target that does not depend on ``w``. How each method behaves, measured: see
    the module docstring.
    """
    method = check_choice("method", method, BAIRD_METHODS)
    features = check_choice("features", features, ("baird", "tabular"))
    target = check_choice("target", target, ("bootstrap", "monte-carlo"))
    steps, alpha, gamma, threshold = check_run(steps, alpha, gamma, divergence_threshold)
    Xb = baird_features()
    X, w = (Xb, BAIRD_W0.copy()) if features == "baird" else (np.eye(7), Xb @ BAIRD_W0)
    bootstrap = target == "bootstrap"
    on_policy = method.startswith("on-policy")
    mu = _baird_mu(on_policy, gamma)
    M = _baird_update_matrix(X, mu, alpha, gamma, bootstrap)
    if method.endswith("dp"):  # one expected sweep per step (S&B eq. 11.9)
        W, diverged_at = _run(lambda k, w: M @ w, w, steps, threshold)
    else:
        update = _td_update(X, mu, on_policy, bootstrap, alpha, gamma, as_rng(rng), steps)
        W, diverged_at = _run(update, w, steps, threshold)
    return baird_result(method, features, bootstrap, W, X, M, diverged_at, alpha, gamma, threshold)


def _td_update(X, mu, on_policy, bootstrap, alpha, gamma, rng, steps):
    """S&B eq. 11.2 on step ``k``'s sampled transition, as ``update(k, w) -> w``. One row of
    three uniforms per step: a longer run extends a shorter one (same seed)."""
    u = rng.random((steps, 3))
    s = np.minimum(np.searchsorted(np.cumsum(mu), u[:, 0], side="right"), 6)
    solid = np.ones(steps, bool) if on_policy else u[:, 1] < 1.0 / 7.0
    s_next = np.where(solid, _LOWER, np.minimum((6 * u[:, 2]).astype(int), 5))
    rho = np.where(solid, 1.0 if on_policy else 7.0, 0.0).tolist()
    x_now, gamma_x_next = list(X[s]), list(gamma * X[s_next])  # step k's rows, at k - 1

    def update(k: int, w: np.ndarray) -> np.ndarray:
        x = x_now[k - 1]
        tgt = gamma_x_next[k - 1] @ w if bootstrap else 0.0
        scale = rho[k - 1] if bootstrap else 1.0
        return w + alpha * scale * (tgt - x @ w) * x

    return update


def check_run(steps: object, alpha: object, gamma: object, threshold: object) -> tuple:
    """``(steps, alpha, gamma, divergence_threshold)`` of a Baird run, checked."""
    return (
        check_int("steps", steps, 1),
        check_alpha(alpha),
        check_gamma(gamma),
        check_positive("divergence_threshold", threshold),
    )


def _run(update, w: np.ndarray, steps: int, threshold: float) -> tuple[np.ndarray, int | None]:
    """``(W, diverged_at)``: ``w_k = update(k, w_{k-1})`` for ``k = 1..steps``, stopping at the
    first ``w_k`` with ``||w_k|| > threshold`` (or not finite)."""
    W = [w]
    for k in range(1, steps + 1):
        w = update(k, w)
        W.append(w)
        if not math.sqrt(w @ w) <= threshold:  # ||w|| > threshold, or nan / inf (not finite)
            return np.array(W), k
    return np.array(W), None


def baird_result(
    method, features, bootstrap, W, X, M, diverged_at, alpha, gamma, threshold
) -> BairdResult:
    """The weights ``W`` of a run as a :class:`BairdResult` (norms, spectral radius, message)."""
    norms = np.linalg.norm(W, axis=1)
    hit = diverged_at is not None
    if hit:
        msg = f"diverged at iteration {diverged_at}: ||w|| = {norms[-1]:.3g} > {threshold:g}"
    else:
        msg = (
            f"{len(W) - 1} steps: ||w|| from {norms[0]:.3g} to {norms[-1]:.3g} "
            f"(max {norms.max():.3g}); max|v - v_pi| = {np.max(np.abs(X @ W[-1])):.3g}"
        )
    radius = float(np.max(np.abs(np.linalg.eigvals(M))))
    fields = (method, features, bootstrap, W, W @ X.T, norms, radius, hit, diverged_at)
    return BairdResult(*fields, len(W) - 1, alpha, gamma, msg)


# --------------------------------------------------------------------------------- the deadly triad
@dataclass
class TriadCell:
    """One run of :func:`deadly_triad`: which of the three ingredients it has, and the result.

    ``final_error`` = ``max_s |v(s) - v_pi(s)|`` at the end (``v_pi = 0``), ``peak_value`` =
    ``max |v|`` over the run (12 at the start), ``peak_norm`` = ``max ||w||``; ``spectral_radius``
    of the expected update (> 1: divergence in expectation; 1: a direction that never moves).
    """

    function_approximation: bool
    bootstrapping: bool
    off_policy: bool
    diverged: bool
    diverged_at: int | None
    spectral_radius: float
    final_norm: float
    final_error: float
    peak_value: float
    peak_norm: float
    description: str
    message: str


def deadly_triad(
    steps: int = 5000,
    alpha: float = 0.01,
    gamma: float = 0.99,
    *,
    sampled: bool = False,
    rng: RngLike = None,
) -> list[TriadCell]:
    """The eight combinations of the deadly triad (S&B section 11.3), each one a run on Baird.

    * function approximation: Baird's 8 weights for 7 states (yes) vs one-hot features (no);
    * bootstrapping: target ``R + gamma v(S')`` (yes) vs the Monte-Carlo return ``G`` (no; all
      rewards are 0 so ``G = 0`` and so is ``rho G``: a fixed regression target);
    * off-policy: states from b's distribution (uniform) with ``rho`` (yes) vs pi's on-policy
      distribution ``mu_pi`` with ``rho = 1`` (no).

    Each cell is :func:`baird` with ``method`` "dp"/"on-policy-dp" (expected updates, the
    default) or "td"/"on-policy-td" (``sampled=True``, using ``rng``), ``steps`` steps. Expected
    (alpha = 0.01, gamma = 0.99, 5000 steps): only FA + bootstrapping + off-policy diverges
    (crosses 1e6 at sweep 4190; spectral radius 1.00239); every other cell has spectral radius
    <= 1 (1 exactly with Baird's features: their null space never moves) and stays bounded.
    Caveat, honestly: bounded is not converged. With gamma = 0.99 the lower state's self-loop
    and mu_pi's 0.14% on each upper state make several cells slow: after 5000 expected steps
    ``final_error`` (start 12) is, with FA: 1.9 (TD, on-policy), 3e-6 (MC, off), 1.25 (MC, on);
    tabular: 11.2 (TD, off: the upper values first rise towards ``gamma v(lower)`` = 11.9, so
    ``||w||`` grows 14.1 -> 29.5 although ``max|v|`` never exceeds 12), 7.3 (TD, on), 0.009
    (MC, off), 2.8 (MC, on). Sampled (``rng`` = 0..9): the same single cell diverges, at
    steps 3845-4752, so keep ``steps`` >= 5000.
    """
    steps = check_int("steps", steps, 1)
    g = as_rng(rng) if sampled else None
    combos = itertools.product((True, False), repeat=3)  # (fa, boot, off), each True first
    return [_triad_cell(*c, sampled, steps, alpha, gamma, g) for c in combos]


def _triad_cell(fa, boot, off, sampled, steps, alpha, gamma, g) -> TriadCell:
    """One run of :func:`baird` with (``fa``, ``boot``, ``off``) of the three ingredients."""
    base = "td" if sampled else "dp"
    method = base if off else f"on-policy-{base}"
    features = "baird" if fa else "tabular"
    target = "bootstrap" if boot else "monte-carlo"
    res = baird(method, steps, alpha, gamma, g, features=features, target=target)
    parts = (
        "8 weights for 7 states" if fa else "one-hot (tabular) features",
        "TD(0) target R + gamma v(S')" if boot else "Monte-Carlo target G = 0",
        "uniform (behaviour) states, rho = 7 or 0" if off else "on-policy mu_pi",
        f"{'sampled' if sampled else 'expected'} updates ({method!r}), {steps} steps",
    )
    flags = (fa, boot, off, res.diverged, res.diverged_at, res.spectral_radius)
    final = (float(res.norms[-1]), float(np.max(np.abs(res.values[-1]))))
    peaks = (float(np.max(np.abs(res.values))), float(res.norms.max()))
    return TriadCell(*flags, *final, *peaks, "Baird, " + ", ".join(parts), res.message)
