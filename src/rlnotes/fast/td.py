"""The fast twin of :func:`rlnotes.td.td0_episode_values`: TD(0) for many γ in one pass.

The γ slider of notebook 04 shows TD(0) on the same episodes for every γ of its grid. Each
update ``V(S) <- V(S) + alpha (R + gamma V(S') - V(S))`` is applied to a row of ``V`` per γ at
once, with the same float operations in the same order as the readable loop, so row ``g`` is
bit for bit ``td0_episode_values(episodes, alpha, gammas[g], states)`` (tests/test_fast_td.py).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from ..experience import END_STATE

__all__ = ["td0_gamma_line"]


def td0_gamma_line(
    episodes: Sequence, alpha: float, gammas: np.ndarray, states: Sequence[Hashable]
) -> np.ndarray:
    """``V(states)`` after every episode for every γ: ``(len(gammas), len(episodes) + 1, S)``.

    ``episodes``: lists of transitions (as :func:`rlnotes.rollouts.rollouts` gives them), ended
    in the end state ``x`` or in a ``done`` transition. Terminal states are 0; a state the
    episodes never reach is NaN, as in :func:`~rlnotes.td.td0_episode_values` with ``V0=None``.
    """
    states = list(states)
    index = {s: i for i, s in enumerate(states)}
    terminal = {END_STATE} | {t.s_next for ep in episodes for t in ep if t.done}
    seen = {t.s for ep in episodes for t in ep} | {t.s_next for ep in episodes for t in ep}
    gammas = np.asarray(gammas, dtype=float)
    V = np.array([[0.0 if s in terminal or s in seen else np.nan for s in states]] * gammas.size)
    out = np.empty((len(episodes) + 1, *V.shape))
    out[0] = V
    for e, episode in enumerate(episodes, start=1):
        for t in episode:
            i, done = index[t.s], t.s_next in terminal
            sample = t.r if done else t.r + gammas * V[:, index[t.s_next]]
            V[:, i] = V[:, i] + alpha * (sample - V[:, i])
        out[e] = V
    return out.transpose(1, 0, 2)
