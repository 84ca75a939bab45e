"""The fast twin of :func:`rlnotes.baird.baird`: many steps and seeds as matrix products.

The expected (DP) update is linear, ``w <- M w``, so ``k`` sweeps are ``M^k w_0`` (powers by
repeated squaring in chunks); the sampled TD update is ``w <- (I + alpha rho x (gamma x' - x)^T)
w``, a product of per-step matrices. tests/test_approx_baird_fast.py proves it equal to the
readable loop (to rounding: products are reassociated).
"""

from __future__ import annotations

import numpy as np

from .._validate import RngLike, as_rng
from ..baird import (
    _LOWER,
    BAIRD_METHODS,
    BAIRD_W0,
    BairdResult,
    _baird_mu,
    _baird_update_matrix,
    baird,
    baird_features,
    baird_result,
    check_choice,
    check_run,
)

__all__ = ["baird_fast"]


_FAST_CHUNK = 256  # steps between two divergence checks


def _first_divergent(W: np.ndarray, threshold: float) -> int | None:
    """Index of the first row of ``W`` that is not finite or has norm > threshold, else None."""
    bad = ~np.all(np.isfinite(W), axis=1)
    bad[~bad] = np.linalg.norm(W[~bad], axis=1) > threshold
    return int(np.argmax(bad)) if bad.any() else None


def baird_fast(
    method, steps, alpha=0.01, gamma=0.99, rng: RngLike = None, *, divergence_threshold=1e6
) -> BairdResult:
    """:func:`baird` with Baird's features and the TD target, the same run, ~10x faster.

    For sliders that need one run per value within a few milliseconds. Same arguments and the
    same :class:`BairdResult` as ``baird(method, steps, alpha, gamma, rng,
    divergence_threshold=...)``, equal up to rounding (relative differences ~1e-13; the same
    divergence step in every case tested): the updates are linear in ``w``, so they are applied
    as matrices, and the divergence test (``||w_k|| > divergence_threshold`` or not finite) is
    made once per chunk of 256 steps (steps past the first divergent one are computed under
    ``np.errstate`` and dropped).

    * ``"dp"`` / ``"on-policy-dp"``: ``w_k = M^j w_{k-j}``, with the powers ``M^1..M^256`` of the
      expected update computed once: a chunk is one batched product.
    * ``"td"``: off-policy TD changes ``w`` only on a *solid* transition (a dashed one has
      ``rho = 0``, so its update ``alpha rho delta grad v`` is 0), and then by
      ``w <- (I + alpha rho x(S) (gamma x(lower) - x(S))^T) w``: one of 7 matrices. The same
      uniforms are drawn as in :func:`baird` (the same seed gives the same run); ``w`` is
      carried over between solid steps.
    * ``"on-policy-td"`` updates on every step with ``rho = 1``: it is :func:`baird` itself.
    """
    method = check_choice("method", method, BAIRD_METHODS)
    steps, alpha, gamma, threshold = check_run(steps, alpha, gamma, divergence_threshold)
    if method == "on-policy-td":
        return baird(method, steps, alpha, gamma, rng, divergence_threshold=threshold)
    X = baird_features()
    M = _baird_update_matrix(X, _baird_mu(method == "on-policy-dp", gamma), alpha, gamma, True)
    W = np.empty((steps + 1, X.shape[1]))
    W[0] = BAIRD_W0
    with np.errstate(over="ignore", invalid="ignore"):
        if method.endswith("dp"):
            diverged_at = _expected_run(M, W, threshold)
        else:
            diverged_at = _off_policy_td_run(X, W, alpha, gamma, as_rng(rng), threshold)
    W = W[: (diverged_at if diverged_at is not None else steps) + 1]
    return baird_result(method, "baird", True, W, X, M, diverged_at, alpha, gamma, threshold)


def _expected_run(M: np.ndarray, W: np.ndarray, threshold: float) -> int | None:
    """Fill ``W[k] = M^k W[0]`` chunk by chunk; the first divergent ``k``, or None."""
    steps = len(W) - 1
    P = np.empty((min(_FAST_CHUNK, steps), *M.shape))  # M^1, ..., M^chunk
    P[0] = M
    for j in range(1, len(P)):
        P[j] = M @ P[j - 1]
    for start in range(0, steps, _FAST_CHUNK):
        end = min(start + _FAST_CHUNK, steps)
        W[start + 1 : end + 1] = P[: end - start] @ W[start]
        bad = _first_divergent(W[start + 1 : end + 1], threshold)
        if bad is not None:
            return start + 1 + bad
    return None


def _off_policy_td_run(X, W, alpha, gamma, rng, threshold) -> int | None:
    """Fill ``W`` with off-policy TD's weights (only solid steps move them); the first
    divergent step, or None. Draws the same uniforms as :func:`baird`."""
    steps = len(W) - 1
    u = rng.random((steps, 3))
    solid_steps = np.flatnonzero(u[:, 1] < 1.0 / 7.0) + 1  # step k uses row k - 1
    cum = np.cumsum(_baird_mu(False, gamma))
    s = np.minimum(np.searchsorted(cum, u[solid_steps - 1, 0], side="right"), 6)
    A = np.eye(X.shape[1]) + alpha * 7.0 * np.einsum(
        "si,sj->sij", X, gamma * X[_LOWER] - X
    )  # A[s] w = w + alpha rho (gamma x_lower.w - x_s.w) x_s
    Ws = np.empty((solid_steps.size + 1, X.shape[1]))  # w after the j-th solid step
    Ws[0] = W[0]
    diverged_at = None
    for start in range(0, solid_steps.size, _FAST_CHUNK):
        end = min(start + _FAST_CHUNK, solid_steps.size)
        for j in range(start, end):
            Ws[j + 1] = A[s[j]] @ Ws[j]
        bad = _first_divergent(Ws[start + 1 : end + 1], threshold)
        if bad is not None:
            diverged_at = int(solid_steps[start + bad])
            break
    # w_k for every step k: the weights after the last solid step <= k
    last = min(diverged_at if diverged_at is not None else steps, steps)
    done = np.searchsorted(solid_steps, np.arange(last + 1), side="right")
    W[: last + 1] = Ws[done]
    return diverged_at
