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
from ..td import _td_inputs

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
    episodes, start, terminal = _td_inputs(episodes, None, (END_STATE,))  # as td0_evaluate
    gammas = np.asarray(gammas, dtype=float)
    row = [0.0 if s in terminal else start.get(s, np.nan) for s in states]
    V = np.array([row] * gammas.size)
    out = np.empty((len(episodes) + 1, *V.shape))
    out[0] = V
    for e, episode in enumerate(episodes, start=1):
        for t in episode:
            i, done = index[t.s], t.s_next in terminal
            sample = t.r if done else t.r + gammas * V[:, index[t.s_next]]
            V[:, i] = V[:, i] + alpha * (sample - V[:, i])
        out[e] = V
    return out.transpose(1, 0, 2)
