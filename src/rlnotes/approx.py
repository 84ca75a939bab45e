"""Linear function approximation, and what happens when it meets bootstrapping.

Deck 001, "When things fail!": run value iteration with a quadratic instead of a table
(Boyan & Moore 1995), and the problem of bootstrapping. Two small, exact demonstrations:

* :func:`fitted_value_iteration` - value iteration whose values live in the span of a feature
  matrix ``X`` (``V = X w``): each sweep backs up ``V_k`` and refits ``w`` by least squares.
  :func:`rlnotes.envs.boyan_moore_grid` is our small discrete analogue of Boyan & Moore's
  benign grid world.
* :func:`tsitsiklis_van_roy` - the two-state counterexample (Sutton & Barto 2nd ed., Example
  11.1; Tsitsiklis & Van Roy 1997) with its closed-form growth factor.
Baird's counterexample and the deadly triad are in :mod:`rlnotes.baird`. Nothing here plots
or prints.

Divergence everywhere: a run stops at the first iteration ``k`` whose magnitude (``max|V|``
or ``||w||``) exceeds ``divergence_threshold`` (or is not finite); arrays hold iterations
``0..k`` only (truncated, never NaN), ``diverged_at = k`` and ``message`` says
``"diverged at iteration k"``. The threshold is far below overflow, so no RuntimeWarning.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from numbers import Real

import numpy as np

from ._validate import check_epsilon, check_gamma, check_int, check_positive, check_real
from .mdp import TabularMDP, _look_ahead, as_mdp, q_from_v, value_iteration
from .qtable import greedy_mask, max_q

__all__ = [
    "FVIResult",
    "TvRResult",
    "aggregation_features",
    "best_fit_error",
    "fitted_value_iteration",
    "polynomial_features",
    "tabular_features",
    "tsitsiklis_van_roy",
]


# ------------------------------------------------------ features X (S, d), V = X w; terminal rows 0
def tabular_features(mdp: TabularMDP) -> np.ndarray:
    """One-hot features over the non-terminal states: ``(S, d)`` with ``d`` = #non-terminal.

    Row ``s`` is the unit vector of ``s`` (terminal rows are all 0), so ``V = X w`` can be any
    table and fitted value iteration with these features is exactly value iteration.
    """
    nt = np.flatnonzero(~mdp.terminal)
    X = np.zeros((mdp.n_states, nt.size))
    X[nt, np.arange(nt.size)] = 1.0
    return X


def polynomial_features(mdp: TabularMDP, degree: int) -> np.ndarray:
    """Polynomial features of the state's coordinates, scaled to [-1, 1].

    Grid cells ``(x, y)``: all monomials ``x^i y^j`` with ``i + j <= degree``, by total degree,
    so degree 1 is ``[1, x, y]`` (linear) and degree 2 ``[1, x, y, x^2, xy, y^2]`` (quadratic).
    Other states (1-d chains) use the state index ``s``: ``[1, s, ..., s^degree]``. The scaling
    (min..max over non-terminal states to [-1, 1]) keeps the least-squares fit well conditioned
    and does not change the span. Terminal rows are 0.
    """
    degree = check_int("degree", degree, 0)
    nt = ~mdp.terminal
    labels = [s for s, t in zip(mdp.states, mdp.terminal) if not t]
    cells = bool(labels) and all(_is_cell(s) for s in labels)
    C = np.array(labels, dtype=float) if cells else np.flatnonzero(nt)[:, None].astype(float)
    lo, hi = C.min(axis=0), C.max(axis=0)
    C = 2.0 * (C - lo) / np.where(hi > lo, hi - lo, 1.0) - 1.0  # non-terminal states, in [-1, 1]
    cols = [np.ones(len(C))]
    for d in range(1, degree + 1):
        if cells:
            cols += [C[:, 0] ** (d - j) * C[:, 1] ** j for j in range(d + 1)]
        else:
            cols.append(C[:, 0] ** d)
    X = np.zeros((mdp.n_states, len(cols)))
    X[nt] = np.stack(cols, axis=1)
    return X


def _is_cell(s: object) -> bool:
    return isinstance(s, tuple) and len(s) == 2 and all(isinstance(c, Real) for c in s)


def aggregation_features(
    mdp: TabularMDP, groups: Callable[[Hashable], Hashable] | Mapping | Sequence
) -> np.ndarray:
    """State aggregation: one-hot over groups, ``X[s, g] = 1`` iff ``s`` is in group ``g``.

    ``groups`` is a function ``state -> group label``, a mapping ``{state: label}`` or a
    sequence of ``S`` labels. Columns follow the groups' first appearance in ``mdp.states``;
    terminal states are in no group (zero row). ``V = X w`` is constant on each group.
    """
    if callable(groups):
        labels = [groups(s) for s in mdp.states]
    elif isinstance(groups, Mapping):
        missing = [s for s, t in zip(mdp.states, mdp.terminal) if not t and s not in groups]
        if missing:
            raise ValueError(f"groups has no group for non-terminal state(s) {missing[:5]}")
        labels = [groups.get(s) for s in mdp.states]
    else:
        labels = list(groups)
        if len(labels) != mdp.n_states:
            raise ValueError(
                f"groups must have one label per state ({mdp.n_states}), got {len(labels)}"
            )
    rows = np.flatnonzero(~mdp.terminal)
    order = {lab: j for j, lab in enumerate(dict.fromkeys(labels[i] for i in rows))}
    X = np.zeros((mdp.n_states, len(order)))
    X[rows, [order[labels[i]] for i in rows]] = 1.0
    return X


# --------------------------------------------------------------------------- fitted value iteration
@dataclass
class FVIResult:
    """What :func:`fitted_value_iteration` returns (values in the reward convention).

    ``weights`` ``(K+1, d)``, ``values`` ``(K+1, S)`` (``values[k] = X weights[k]``, terminal 0),
    ``errors`` ``(K+1,)`` = ``max_s |values[k] - V*|``, ``policy_errors`` ``(K+1,)`` = number of
    non-terminal states where some action greedy for ``values[k]`` is not optimal (-1 if
    ``values[k]`` is not finite), ``changes``
    ``(K,)`` = ``max_s |values[k+1] - values[k]|``; ``K`` = sweeps done (``iterations``, or
    ``diverged_at`` when the run was stopped). A cost world's costs are ``mdp.to_display``.
    """

    mdp: TabularMDP
    weights: np.ndarray
    values: np.ndarray
    errors: np.ndarray
    policy_errors: np.ndarray
    changes: np.ndarray
    V_exact: np.ndarray
    converged: bool
    diverged: bool
    diverged_at: int | None
    iterations: int
    message: str

    def display_values(self) -> np.ndarray:
        """``values`` as shown: costs (``-values``) for a cost world."""
        return self.mdp.to_display(self.values)


def fitted_value_iteration(
    mdp: TabularMDP,
    features: np.ndarray,
    gamma: float,
    iterations: int,
    *,
    V_exact: np.ndarray | None = None,
    divergence_threshold: float = 1e6,
    tol: float = 1e-8,
    w0: np.ndarray | None = None,
) -> FVIResult:
    """Value iteration with a linear approximator fitted by least squares (deck 001, "When
    things fail!": value iteration with a quadratic, Boyan & Moore 1995).

    ``V_k = X w_k`` (``X`` = ``features``, terminal states 0); each sweep::

        y(s) = max_a sum_s' p(s'|s,a) [r(s,a,s') + gamma V_k(s')]      back up
        w_{k+1} = argmin_w sum_{s non-terminal} (x(s)^T w - y(s))^2      refit (least squares)

    A cost world needs nothing special: ``R`` holds ``-cost``, so ``max_a`` of reward is
    ``min_a`` of cost. ``V_exact`` (default ``value_iteration(mdp, gamma).V``) gives the errors.
    The run stops at the first sweep ``k`` with ``max|V_k| > divergence_threshold``
    (``diverged_at = k``); else it runs ``iterations`` sweeps and ``converged`` says whether the
    last change ``max_s |V_K - V_{K-1}|`` is ``< tol``.

    Measured on ``boyan_moore_grid(11)``, ``gamma = 1``, ``w_0 = 0``: tabular and linear features
    reach ``V*`` (error < 1e-8); the quadratic's error never drops below 13.9 (at sweep 16;
    ``V*`` ranges over [-20, 0]), the fit bends above 0 next to the goal so the greedy policy
    bumps into walls, and it diverges at sweep 194 (56 of 120 greedy actions wrong then).
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    check_int("iterations", iterations, 1)
    threshold = check_positive("divergence_threshold", divergence_threshold)
    tol = check_positive("tol", tol)
    X, w, V_exact = _check_fvi(mdp, features, gamma, V_exact, w0)
    nt = ~mdp.terminal
    W, Vs, diverged_at = [w], [np.where(nt, X @ w, 0.0)], None
    for k in range(1, iterations + 1):
        y = max_q(q_from_v(mdp, Vs[-1], gamma), mdp.available)  # back up every state
        w = np.linalg.lstsq(X[nt], y[nt], rcond=None)[0]  # refit: least squares
        W.append(w)
        Vs.append(np.where(nt, X @ w, 0.0))  # V_{k+1} = X w_{k+1}
        if not np.all(np.isfinite(Vs[-1])) or np.max(np.abs(Vs[-1])) > threshold:
            diverged_at = k  # diverged: stop
            break
    return _fvi_result(mdp, gamma, np.array(W), np.array(Vs), V_exact, diverged_at, threshold, tol)


def _check_fvi(mdp, features, gamma, V_exact, w0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(X, w0, V_exact)`` of :func:`fitted_value_iteration`, checked."""
    X = np.asarray(features, dtype=float)
    if X.ndim != 2 or X.shape[0] != mdp.n_states:
        raise ValueError(f"features must have shape (S, d) = ({mdp.n_states}, d), got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("features must be finite")
    V_exact = value_iteration(mdp, gamma).V if V_exact is None else V_exact
    V_exact = np.asarray(V_exact, dtype=float)
    if V_exact.shape != (mdp.n_states,):
        raise ValueError(f"V_exact must have shape ({mdp.n_states},), got {V_exact.shape}")
    w = np.zeros(X.shape[1]) if w0 is None else np.array(w0, dtype=float)
    if w.shape != (X.shape[1],) or not np.all(np.isfinite(w)):
        raise ValueError(f"w0 must be finite with shape ({X.shape[1]},), got shape {w.shape}")
    return X, w, V_exact


def _n_wrong(mdp: TabularMDP, values: np.ndarray, gamma: float, optimal: np.ndarray) -> np.ndarray:
    """For each row ``V`` of ``values`` ``(K, S)``: the number of non-terminal states where some
    action greedy for ``V`` is not optimal. The look-ahead of a batch of rows at once (arrays of
    about 8 MB)."""
    available, n_actions = mdp.available, mdp.available.shape[1]
    batch = max(1, 2**20 // mdp.successors[0].size)
    counts = []
    for start in range(0, len(values), batch):
        V = values[start : start + batch]
        Q = _look_ahead(mdp, V, gamma)  # q_from_v of each row
        Q = np.where(np.isfinite(Q) | ~available, Q, 0.0).reshape(-1, n_actions)
        legal = np.broadcast_to(available, (len(V), *available.shape)).reshape(-1, n_actions)
        greedy = greedy_mask(Q, legal).reshape(len(V), *available.shape)
        counts.append(np.sum(~mdp.terminal & np.any(greedy & ~optimal, axis=2), axis=1))
    return np.concatenate(counts)


def _fvi_result(mdp, gamma, W, values, V_exact, at, threshold, tol) -> FVIResult:
    """The record of a run (``values[k] = V_k``, stopped at sweep ``at`` or not): errors to
    ``V*``, wrong greedy actions, changes and the message."""
    optimal = greedy_mask(q_from_v(mdp, V_exact, gamma), mdp.available)
    last_finite = bool(np.all(np.isfinite(values[-1])))  # below overflow: stopped in time
    wrong = _n_wrong(mdp, values if last_finite else values[:-1], gamma, optimal)
    if not last_finite:
        wrong = np.append(wrong, -1)
    changes = np.max(np.abs(np.diff(values, axis=0)), axis=1)
    if not last_finite:
        changes[-1] = np.inf
    errors = np.max(np.abs(values - V_exact), axis=1)
    K, converged = len(values) - 1, at is None and changes[-1] < tol
    if at is not None:
        msg = (
            f"diverged at iteration {at}: max|V| = {np.max(np.abs(values[-1])):.3g} > "
            f"{threshold:g} (smallest error to V* on the way: {errors.min():.3g})"
        )
    elif converged:
        msg = f"converged: last change {changes[-1]:.2g} < {tol:g}; max|V - V*| = {errors[-1]:.3g}"
    else:
        msg = (
            f"not converged after {K} sweeps: last change {changes[-1]:.3g}; "
            f"max|V - V*| = {errors[-1]:.3g}"
        )
    arrays = (W, values, errors, wrong, changes)
    return FVIResult(mdp, *arrays, V_exact, bool(converged), at is not None, at, K, msg)


# --------------------------------------------------------- Tsitsiklis & Van Roy's two-state example
@dataclass
class TvRResult:
    """What :func:`tsitsiklis_van_roy` returns.

    ``weights`` ``(K+1,)``, ``values`` ``(K+1, 2)`` = ``(w, 2w)``; ``factor`` =
    ``(6 - 4 epsilon) gamma / 5``; ``threshold`` = ``5 / (6 - 4 epsilon)`` (the gamma above which
    it diverges; > 1 means never for gamma in [0, 1]); ``unstable`` = ``|factor| > 1``;
    ``diverged``/``diverged_at``: ``|w_k|`` crossed ``divergence_threshold`` at sweep ``k``.
    """

    weights: np.ndarray
    values: np.ndarray
    factor: float
    threshold: float
    unstable: bool
    diverged: bool
    diverged_at: int | None
    gamma: float
    epsilon: float
    message: str


def tsitsiklis_van_roy(
    gamma: float,
    iterations: int,
    epsilon: float = 0.0,
    w0: float = 1.0,
    *,
    divergence_threshold: float = 1e6,
) -> TvRResult:
    """Least-squares fitted value iteration on the two-state example (S&B Example 11.1).

    Two states with features ``x = 1`` and ``x = 2`` (values ``w`` and ``2w``); the first moves
    to the second with reward 0; the second stays with probability ``1 - epsilon`` and
    terminates (value 0) with ``epsilon``, reward 0. So ``v = 0`` is the true value.
    Each sweep solves (with ``np.linalg.lstsq``, not the closed form)

        ``w_{k+1} = argmin_w sum_s (w x(s) - E[r + gamma w_k x(s')])^2``.

    Derivation: the targets are ``2 gamma w_k`` (first state) and ``2 (1 - epsilon) gamma w_k``
    (second). Setting the derivative of ``(w - 2 gamma w_k)^2 + (2w - 2(1-epsilon) gamma w_k)^2``
    to 0 gives ``(w - 2 gamma w_k) + 2 (2w - 2(1-epsilon) gamma w_k) = 0``, i.e.
    ``5 w = (2 + 4(1 - epsilon)) gamma w_k``:

        ``w_{k+1} = (6 - 4 epsilon) / 5 * gamma * w_k``, so ``w_k = w_0 factor^k``,

    which diverges (for ``w_0 != 0``) iff ``gamma > 5 / (6 - 4 epsilon)`` (possible in [0, 1]
    only when ``epsilon < 1/4``; at equality ``w`` stays ``w_0``). E.g. ``epsilon = 0``:
    factor ``1.2 gamma``; gamma = 0.9 gives 1.08 (divergent), gamma = 0.8 gives 0.96.
    """
    gamma = check_gamma(gamma)
    iterations = check_int("iterations", iterations, 1)
    epsilon = check_epsilon(epsilon)
    w = check_real("w0", w0)
    threshold = check_positive("divergence_threshold", divergence_threshold)
    X = np.array([[1.0], [2.0]])
    P = np.array([[0.0, 1.0], [0.0, 1.0 - epsilon]])  # the missing mass epsilon terminates
    weights = [w]
    diverged_at = None
    for k in range(1, iterations + 1):
        y = gamma * P @ (X[:, 0] * w)  # E[r + gamma v_k(s')], r = 0
        w = float(np.linalg.lstsq(X, y, rcond=None)[0][0])
        weights.append(w)
        if abs(w) > threshold:
            diverged_at = k
            break
    factor = (6.0 - 4.0 * epsilon) / 5.0 * gamma
    gamma_star = 5.0 / (6.0 - 4.0 * epsilon)
    if diverged_at is not None:
        msg = f"diverged at iteration {diverged_at}: |w| = {abs(w):.3g} > {threshold:g}"
    else:
        msg = f"w_{len(weights) - 1} = {w:.6g} (factor {factor:.6g} per sweep)"
    W, hit = np.array(weights), diverged_at is not None
    stability = (factor, gamma_star, abs(factor) > 1.0)
    return TvRResult(W, W[:, None] * X[:, 0], *stability, hit, diverged_at, gamma, epsilon, msg)


def best_fit_error(mdp: TabularMDP, features: np.ndarray, V: np.ndarray) -> float:
    """``max_s |x(s)^T w* - V(s)|`` over non-terminal states, ``w*`` the least-squares fit of V.

    What a feature matrix could do at best for the values ``V`` (e.g. ``V*``), to compare with
    the fixed point that :func:`fitted_value_iteration` reaches with the same features.
    """
    X = np.asarray(features, dtype=float)
    V = np.asarray(V, dtype=float)
    if X.ndim != 2 or X.shape[0] != mdp.n_states or V.shape != (mdp.n_states,):
        raise ValueError(
            f"features must be (S, d) and V (S,) with S = {mdp.n_states}, got {X.shape} "
            f"and {V.shape}"
        )
    nt = ~mdp.terminal
    w = np.linalg.lstsq(X[nt], V[nt], rcond=None)[0]
    return float(np.max(np.abs(X[nt] @ w - V[nt])))
