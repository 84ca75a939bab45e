"""Exact planning on a tabular MDP: value iteration, Q-value iteration, policy evaluation and
policy iteration, finite-horizon value iteration (both decks' "Reminder").

The model is a :class:`~rlnotes.tabular_mdp.TabularMDP` (also reachable as
``rlnotes.mdp.TabularMDP``), stored by successors; every planner here is array arithmetic over
the successors (no Python loop over states).
Control maximises rewards (deck 000). The cost deck (001) uses costs and min: a cost world stores
``reward = -cost`` and has ``convention == "cost"``; :meth:`TabularMDP.to_display` turns values
back into costs for printing and plotting, so ``min_a`` cost is ``max_a`` reward.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from . import _successors
from ._validate import check_gamma, check_int, check_positive, check_values, is_one_of
from .qtable import policy_of
from .tabular_mdp import TabularMDP, as_mdp

__all__ = [
    "PlanResult",
    "bellman_residual",
    "finite_horizon_value_iteration",
    "greedy_policy",
    "policy_evaluation",
    "policy_iteration",
    "policy_matrix",
    "q_from_v",
    "q_value_iteration",
    "value_iteration",
]


# ------------------------------------------------------------------------------------------ results
@dataclass
class PlanResult:
    """What a planner returns.

    ``V`` (S,), ``Q`` (S, A) with ``-inf`` where an action is unavailable, ``policy[s]`` one
    greedy action (the first of the tied best ones; None in terminal states), ``ties[s]`` all
    tied best actions, ``values[s]`` = ``V`` by state, ``iterations`` (sweeps done),
    ``converged``, and ``history``: V after every sweep, ``history[0] = V0``.
    """

    mdp: TabularMDP = field(repr=False)
    V: np.ndarray = field(repr=False)
    Q: np.ndarray = field(repr=False)
    ties: dict = field(repr=False)
    iterations: int
    converged: bool
    history: np.ndarray = field(repr=False)
    message: str = ""
    extra: dict = field(default_factory=dict, repr=False)

    @property
    def policy(self) -> dict:
        """``{state: greedy action}`` (None where no action is available)."""
        return {s: (t[0] if t else None) for s, t in self.ties.items()}

    @property
    def values(self) -> dict:
        """``{state: V(s)}`` (rewards; :meth:`table` gives costs in a cost world)."""
        return self.mdp.table(self.V)

    def table(self, display: bool = True) -> dict:
        """``{state: value}`` in the MDP's convention (costs for a cost world)."""
        v = self.mdp.to_display(self.V) if display else self.V
        return self.mdp.table(v)


def q_from_v(mdp: TabularMDP, V: np.ndarray, gamma: float) -> np.ndarray:
    """One-step look-ahead: ``Q(s,a) = sum_s' p(s'|s,a) [r(s,a,s') + gamma V(s')]``.

    Unavailable actions get ``-inf``. Sums over the successors only (:attr:`TabularMDP.successors`).
    ``V`` has one value per state; it may hold ``inf`` (a divergent iteration shows as such).
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    V = np.asarray(V, dtype=float)
    if V.shape != (mdp.n_states,):
        raise ValueError(
            f"V must have shape ({mdp.n_states},) (one value per state), got shape {V.shape}"
        )
    return _look_ahead(mdp, V, gamma)


def _look_ahead(mdp: TabularMDP, V: np.ndarray, gamma: float) -> np.ndarray:
    """:func:`q_from_v` without its checks: ``V`` ``(S,)`` gives ``Q`` ``(S, A)``, value rows
    ``(n, S)`` give ``(n, S, A)`` at once (einsum without ``...``: several times faster)."""
    nxt, prob, reward = mdp.successors
    if V.ndim == 1:
        Q = np.einsum("ijk,ijk->ij", prob, reward + gamma * V[nxt])
    else:
        Q = np.einsum("ijk,nijk->nij", prob, reward + gamma * V[:, nxt])
    return np.where(mdp.available, Q, -np.inf)


def _max_q(mdp: TabularMDP, Q: np.ndarray) -> np.ndarray:
    """``max_a Q(s, a)`` over legal actions; 0 where a state has none (terminal)."""
    best = Q[:, 0]
    for j in range(1, Q.shape[1]):  # column by column: faster than Q.max(axis=1) for small A
        best = np.maximum(best, Q[:, j])
    return np.where(mdp.available.any(axis=1), best, 0.0)


def greedy_policy(mdp: TabularMDP, Q: np.ndarray, atol: float = 1e-9) -> dict:
    """``{state: tuple of every best action}`` (all ties kept); ``()`` for terminal states.

    ``pi(s) = argmax_a Q(s, a)`` (the cost view's ``argmin_a`` of cost is the same set).
    """
    mdp = as_mdp(mdp)
    Q = np.asarray(Q, dtype=float)
    if Q.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(
            f"Q must have shape ({mdp.n_states}, {mdp.n_actions}) (states x actions), "
            f"got shape {Q.shape}"
        )
    return policy_of(Q, mdp.available, mdp.states, mdp.actions, atol)[1]


def _warn_not_converged(what: str, k: int, delta: float, gamma: float) -> str:
    why = (
        "with gamma = 1 values may grow without bound when episodes need not end"
        if gamma == 1
        else f"with gamma = {gamma:g} more sweeps converge: raise max_iterations"
    )
    msg = (
        f"{what} stopped at its bound of {k} sweeps without converging "
        f"(last change {delta:.3g}); {why}"
    )
    warnings.warn(msg, UserWarning, stacklevel=3)
    return msg


def value_iteration(
    mdp: TabularMDP,
    gamma: float,
    tol: float = 1e-10,
    max_iterations: int = 10_000,
    V0: np.ndarray | None = None,
) -> PlanResult:
    """Value iteration.

    ``V_0(s) = 0``; ``V_{k+1}(s) <- max_a sum_s' p(s'|s,a) [r(s,a,s') + gamma V_k(s')]``
    until ``max_s |V_{k+1} - V_k| < tol`` or ``max_iterations`` sweeps (then
    ``converged=False`` and a ``UserWarning``). Terminal states keep ``V = 0``.
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    tol = check_positive("tol", tol)
    max_iterations = check_int("max_iterations", max_iterations, 1)
    V = np.zeros(mdp.n_states) if V0 is None else check_values("V0", V0, mdp.n_states)
    V[mdp.terminal] = 0.0
    hist = [V.copy()]
    converged, delta, k = False, np.inf, 0
    for k in range(1, max_iterations + 1):
        V_new = _max_q(mdp, q_from_v(mdp, V, gamma))
        delta = float(np.max(np.abs(V_new - V)))
        V = V_new
        hist.append(V.copy())
        if not np.all(np.isfinite(V)) or np.max(np.abs(V)) > 1e12:
            break
        if delta < tol:
            converged = True
            break
    msg = "converged" if converged else _warn_not_converged("value_iteration", k, delta, gamma)
    Q = q_from_v(mdp, V, gamma)
    return PlanResult(mdp, V, Q, greedy_policy(mdp, Q), k, converged, np.array(hist), msg)


def q_value_iteration(
    mdp: TabularMDP,
    gamma: float,
    tol: float = 1e-10,
    max_iterations: int = 10_000,
) -> PlanResult:
    """Q-value iteration.

    ``Q_0(s,a) = 0``; ``Q_{k+1}(s,a) <- sum_s' p(s'|s,a) [r(s,a,s') + gamma max_a' Q_k(s',a')]``.
    ``history`` holds ``V_k = max_a Q_k`` per sweep; ``extra["Q_history"]`` the Q tables.
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    tol = check_positive("tol", tol)
    max_iterations = check_int("max_iterations", max_iterations, 1)
    Q = np.where(mdp.available, 0.0, -np.inf)
    qh = [Q.copy()]
    converged, delta, k = False, np.inf, 0
    for k in range(1, max_iterations + 1):
        Q_new = q_from_v(mdp, _max_q(mdp, Q), gamma)
        finite = mdp.available
        delta = float(np.max(np.abs(Q_new[finite] - Q[finite]))) if finite.any() else 0.0
        Q = Q_new
        qh.append(Q.copy())
        if np.any(np.abs(Q[finite]) > 1e12):
            break
        if delta < tol:
            converged = True
            break
    msg = "converged" if converged else _warn_not_converged("q_value_iteration", k, delta, gamma)
    hist = np.array([_max_q(mdp, q) for q in qh])
    return PlanResult(
        mdp, hist[-1], Q, greedy_policy(mdp, Q), k, converged, hist, msg, {"Q_history": qh}
    )


def policy_matrix(mdp: TabularMDP, policy: Mapping | np.ndarray) -> np.ndarray:
    """A policy as an ``(S, A)`` matrix of action probabilities.

    ``policy`` is ``{state: action}``, ``{state: tuple of actions}`` (uniform over them), or an
    ``(S, A)`` array whose rows over legal actions sum to 1. Terminal states get all zeros.
    """
    mdp = as_mdp(mdp)
    S, A = mdp.n_states, mdp.n_actions
    if not isinstance(policy, Mapping | np.ndarray | list | tuple):
        raise TypeError(
            "policy must be a dict {state: action}, {state: tuple of actions} or an "
            f"({S}, {A}) array of probabilities, got {type(policy).__name__} {policy!r}"
        )
    if isinstance(policy, Mapping):
        pi = np.zeros((S, A))
        for i, s in enumerate(mdp.states):
            if mdp.terminal[i] or (s not in policy and not mdp.available[i].any()):
                continue
            if s not in policy:
                raise ValueError(
                    f"policy has no action for non-terminal state {s!r}; a policy gives an "
                    "action (or a tuple of tied actions) for every non-terminal state"
                )
            acts = policy[s] if isinstance(policy[s], tuple | list) else (policy[s],)
            if not acts:
                raise ValueError(f"policy gives no action for state {s!r}")
            for a in acts:
                if not is_one_of(a, mdp._aidx):
                    raise ValueError(
                        f"policy[{s!r}] = {a!r} is not one of the actions {mdp.actions}"
                    )
                j = mdp.action_index(a)
                if not mdp.available[i, j]:
                    raise ValueError(
                        f"policy action {a!r} is not available in state {s!r}: policy[{s!r}] "
                        f"must be one of {mdp.actions_in(s)}"
                    )
                pi[i, j] += 1.0 / len(acts)
        return pi
    try:
        pi = np.array(policy, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"policy as an array must hold ({S}, {A}) probabilities") from None
    if pi.shape != (S, A):
        raise ValueError(f"policy array must have shape ({S}, {A}), got {pi.shape}")
    if np.any(pi < 0) or not np.all(np.isfinite(pi)):
        raise ValueError("policy probabilities must be finite and >= 0")
    pi[mdp.terminal] = 0.0
    if np.any(pi[~mdp.available] > 0):
        raise ValueError("policy puts probability on unavailable actions")
    rows = pi[~mdp.terminal & mdp.available.any(axis=1)].sum(axis=1)
    if np.any(np.abs(rows - 1) > 1e-9):
        raise ValueError("policy rows must sum to 1 over the legal actions of each state")
    return pi


def policy_evaluation(
    mdp: TabularMDP,
    policy: Mapping | np.ndarray,
    gamma: float,
    method: str = "iterative",
    tol: float = 1e-10,
    max_iterations: int = 10_000,
) -> PlanResult:
    """Evaluate a fixed policy.

    Iterative: ``V_0 = 0``, ``V_{k+1}(s) <- sum_s' p(s'|s,pi(s)) [r(s,pi(s),s') + gamma V_k(s')]``
    (``history`` per sweep). Exact: solve ``(I - gamma P_pi) V = r_pi`` over non-terminal
    states; raises ``ValueError`` when the system is singular (gamma = 1 and the policy need
    not reach a terminal state).
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    if method not in ("iterative", "exact"):
        raise ValueError(f"method must be 'iterative' or 'exact', got {method!r}")
    pi = policy_matrix(mdp, policy)
    r_pi = np.einsum("ij,ij->i", pi, mdp.expected_reward)
    nt = ~mdp.terminal
    if method == "exact":
        P_pi = _successors.transition_matrix(mdp.successors, pi)
        M = np.eye(int(nt.sum())) - gamma * P_pi[np.ix_(nt, nt)]
        cond = np.linalg.cond(M)
        if not np.isfinite(cond) or cond > 1e12:
            raise ValueError(
                f"exact policy evaluation has no unique solution with gamma = {gamma:g}: the "
                "policy need not reach a terminal state; use gamma < 1"
            )
        V = np.zeros(mdp.n_states)
        V[nt] = np.linalg.solve(M, r_pi[nt])
        hist, k, converged, msg = V[None].copy(), 0, True, "solved exactly"
    else:
        tol = check_positive("tol", tol)
        max_iterations = check_int("max_iterations", max_iterations, 1)
        V = np.zeros(mdp.n_states)
        hist = [V.copy()]
        converged, delta, k = False, np.inf, 0
        for k in range(1, max_iterations + 1):
            PV = _successors.expected_next(mdp.successors, pi, V)  # sum_s' P_pi(s, s') V(s')
            V_new = np.where(nt, r_pi + gamma * PV, 0.0)
            delta = float(np.max(np.abs(V_new - V)))
            V = V_new
            hist.append(V.copy())
            if np.max(np.abs(V)) > 1e12:
                break
            if delta < tol:
                converged = True
                break
        msg = (
            "converged" if converged else _warn_not_converged("policy_evaluation", k, delta, gamma)
        )
        hist = np.array(hist)
    Q = q_from_v(mdp, V, gamma)
    pol = {
        s: tuple(a for a, p in zip(mdp.actions, pi[i]) if p > 0) for i, s in enumerate(mdp.states)
    }
    return PlanResult(mdp, V, Q, pol, k, converged, hist, msg)


def policy_iteration(
    mdp: TabularMDP,
    gamma: float,
    policy0: Mapping | None = None,
    max_iterations: int = 1_000,
) -> PlanResult:
    """Policy iteration, as the cost deck's "Iter: 0, 1, ...".

    Evaluate ``V^pi`` exactly, then improve ``pi+(s) = argmax_a sum_s' p [r + gamma V^pi(s')]``
    (``argmin`` of cost). Starts from ``policy0`` (default: the first legal action of each
    state). ``extra["policies"]`` and ``extra["values"]`` hold every iteration's policy and
    values; stops when the policy is stable (ties keep the current action).
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    max_iterations = check_int("max_iterations", max_iterations, 1)
    legal = mdp.available
    if policy0 is None:
        act = np.where(legal.any(axis=1), legal.argmax(axis=1), -1)
    else:
        act = np.full(mdp.n_states, -1)
        pm = policy_matrix(mdp, policy0)
        has = pm.sum(axis=1) > 0
        act[has] = pm[has].argmax(axis=1)

    policies, values = [], []
    converged, k = False, 0
    for k in range(max_iterations):
        policies.append({s: mdp.actions[act[i]] for i, s in enumerate(mdp.states) if act[i] >= 0})
        V = _evaluate_for_iteration(mdp, policies[-1], gamma, k, policy0 is None).V
        values.append(V.copy())
        Q = q_from_v(mdp, V, gamma)
        best = _max_q(mdp, Q)
        cur = np.where(act >= 0, Q[np.arange(mdp.n_states), np.maximum(act, 0)], 0.0)
        improve = (act >= 0) & (best > cur + 1e-9 * np.maximum(1.0, np.abs(best)))
        if not improve.any():
            converged = True
            break
        act = np.where(improve, Q.argmax(axis=1), act)
    msg = "policy stable" if converged else f"stopped at its bound of {max_iterations} iterations"
    extra = {"policies": policies, "values": values}
    return PlanResult(mdp, V, Q, greedy_policy(mdp, Q), k, converged, np.array(values), msg, extra)


def _evaluate_for_iteration(mdp, policy: dict, gamma: float, k: int, default: bool) -> PlanResult:
    """Exact evaluation inside :func:`policy_iteration`, saying which policy fails to end."""
    try:
        return policy_evaluation(mdp, policy, gamma, method="exact")
    except ValueError as err:
        which = (
            "the default starting policy (the first legal action of every state)"
            if k == 0 and default
            else f"the policy of iteration {k}"
        )
        raise ValueError(
            f"policy_iteration with gamma = {gamma:g}: {which} need not reach a terminal state, "
            "so its values are not defined; pass policy0= a policy that ends episodes "
            "(e.g. policy0=value_iteration(mdp, 0.9).policy) or use gamma < 1"
        ) from err


def finite_horizon_value_iteration(mdp: TabularMDP, horizon: int, gamma: float = 1.0) -> PlanResult:
    """Finite-horizon value iteration (the swamp's T = 30).

    ``V_0 = 0``, ``V_{t+1}(s) = max_a sum_s' p [r + gamma V_t(s')]`` for ``t < T``: ``V_t`` is
    the best value with ``t`` steps to go. ``history[t]`` is ``V_t``; ``extra["policies"][t]``
    the greedy policy with ``t + 1`` steps to go. Always terminates (gamma = 1 is fine).
    """
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    horizon = check_int("horizon", horizon, 1)
    V = np.zeros(mdp.n_states)
    hist, pols = [V.copy()], []
    for _ in range(horizon):
        Q = q_from_v(mdp, V, gamma)
        pols.append(greedy_policy(mdp, Q))
        V = _max_q(mdp, Q)
        hist.append(V.copy())
    Q, msg = q_from_v(mdp, V, gamma), f"horizon T = {horizon}"
    return PlanResult(mdp, V, Q, pols[-1], horizon, True, np.array(hist), msg, {"policies": pols})


def bellman_residual(mdp: TabularMDP, V: np.ndarray, gamma: float) -> float:
    """``max_s |max_a sum_s' p [r + gamma V(s')] - V(s)|`` (0 at the optimum)."""
    mdp, gamma = as_mdp(mdp), check_gamma(gamma)
    V = check_values("V", V, mdp.n_states)
    return float(np.max(np.abs(_max_q(mdp, q_from_v(mdp, V, gamma)) - V)))
