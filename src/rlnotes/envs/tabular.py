"""A Gymnasium face for any :class:`~rlnotes.mdp.TabularMDP`: sample it one step at a time.

Gymnasium is imported only when it is used: an env made after ``import gymnasium`` is also a
``gymnasium.Env`` (Gymnasium's checker and wrappers need that), and the spaces are built on
first access. A notebook that only plans and learns never loads it.
"""

from __future__ import annotations

import sys
import weakref
from functools import cache, cached_property

import numpy as np

from .._validate import as_rng, check_index_or_label, check_int
from ..mdp import TabularMDP


def sample_step(
    mdp: TabularMDP, s: int, a: int, rng: None | int | np.random.Generator = None
) -> tuple[int, float]:
    """Draw ``s' ~ p(. | s, a)``; return ``(s', r(s, a, s'))`` as indices and a float.

    Draws one of the outcomes of ``mdp.successors[s, a]``: the same ``s'`` as
    ``rng.choice(S, p=mdp.P[s, a])`` for the same generator state.
    """
    s_next, r, _ = _draw(mdp, s, a, as_rng(rng))
    return s_next, r


_TABLES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # model -> its tables


def sampling_tables(mdp: TabularMDP) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(cdf, p_next, start_cdf)``, made once per model: the running sums of ``prob``
    ``(S, A, K)`` and of ``start`` divided by their totals, exactly as
    ``Generator.choice(n, p=row)`` computes them on every call, and for each outcome the
    probability of its ``s'`` (outcomes with the same ``s'`` summed). The fast twin
    (:mod:`rlnotes.fast.control`) draws from the same tables."""
    got = _TABLES.get(mdp)
    if got is None:
        nxt, prob, _ = mdp.successors
        c, c0 = np.cumsum(prob, axis=-1), np.cumsum(mdp.start)
        same = nxt[..., :, None] == nxt[..., None, :]  # (S, A, K, K): the same s'
        p_next = np.where(same, prob[..., None, :], 0.0).sum(axis=-1)
        got = _TABLES[mdp] = (c / c[..., -1:], p_next, c0 / c0[-1])
    return got


def _choice(cdf: np.ndarray, rng: np.random.Generator) -> int:
    """``rng.choice(len(cdf), p=...)`` of the distribution with this CDF: one uniform, inverse
    CDF (the same draw and the same index)."""
    return int(cdf.searchsorted(rng.random(), side="right"))


def _draw(mdp: TabularMDP, s: int, a: int, rng: np.random.Generator) -> tuple[int, float, float]:
    """``(s', r, p(s'|s, a))``, one outcome of ``(s, a)`` drawn by ``rng``."""
    cdf, p_next, _ = sampling_tables(mdp)
    k = _choice(cdf[s, a], rng)
    nxt, _, reward = mdp.successors
    return int(nxt[s, a, k]), float(reward[s, a, k]), float(p_next[s, a, k])


class TabularEnv:
    """A Gymnasium-style env that samples a known tabular model.

    Observation space ``Discrete(S)`` (the index of ``mdp.states``), action space
    ``Discrete(A)`` (the index of ``mdp.actions``). ``step`` draws ``s' ~ p(. | s, a)`` and pays
    ``r(s, a, s')`` (from ``mdp.successors``: a large world needs no dense ``P``);
    ``terminated`` when ``s'`` is terminal, ``truncated`` after ``max_steps`` steps (a time
    limit, which learners bootstrap through). Actions unavailable in a state follow the
    model's row for them (documented by each world), so any action is legal for Gymnasium's
    checker; learners pick only ``mdp.available`` actions.
    """

    metadata = {"render_modes": ["ansi"]}
    spec = None
    _np_random: np.random.Generator | None = None

    def __new__(cls, *args, **kwargs):
        """Once Gymnasium is imported, the new env is also a ``gymnasium.Env``."""
        gym = sys.modules.get("gymnasium")
        return super().__new__(cls if gym is None else _with_gymnasium_base(cls, gym.Env))

    def __reduce__(self):
        """Pickled as the plain class: loading makes the Gymnasium flavour again if needed."""
        return _new_env, (getattr(type(self), "_plain", type(self)),), self.__dict__

    def __init__(
        self,
        mdp: TabularMDP,
        max_steps: int | None = None,
        render_mode: str | None = None,
        positions: dict | None = None,
    ) -> None:
        self.mdp = mdp
        self.max_steps = None if max_steps is None else check_int("max_steps", max_steps, 1)
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.render_mode = render_mode
        self.positions = positions or {}
        self.s = int(np.argmax(mdp.start))
        self.t = 0

    @cached_property
    def observation_space(self):
        """``gymnasium.spaces.Discrete(S)``: the state indices."""
        from gymnasium.spaces import Discrete

        return Discrete(self.mdp.n_states)

    @cached_property
    def action_space(self):
        """``gymnasium.spaces.Discrete(A)``: the action indices."""
        from gymnasium.spaces import Discrete

        return Discrete(self.mdp.n_actions)

    @property
    def np_random(self) -> np.random.Generator:
        """The env's generator (seeded by ``reset(seed=...)``, as Gymnasium seeds it)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._np_random = value

    @property
    def unwrapped(self) -> TabularEnv:
        return self

    @property
    def states(self) -> list:
        return self.mdp.states

    @property
    def actions(self) -> list:
        return self.mdp.actions

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start a new episode: draw the first state from ``mdp.start``.

        Returns ``(observation, info)``: the observation is the state's index in
        ``mdp.states`` (an int), ``info["state"]`` its label, e.g. ``(1, 1)``. ``seed`` seeds
        the environment's generator (the same seed gives the same episode).
        """
        if seed is not None:
            self._np_random = np.random.default_rng(check_int("seed", seed, 0))
        self.s = _choice(sampling_tables(self.mdp)[2], self.np_random)
        self.t = 0
        return self.s, {"state": self.mdp.states[self.s]}

    def step(self, action):
        """Take ``action`` (its index in ``mdp.actions``, e.g. ``0``, or its label, ``"north"``).

        Draws ``s' ~ P[s, a]`` and returns ``(observation, reward, terminated, truncated,
        info)``: the index of ``s'``; ``r(s, a, s')``; True when ``s'`` is terminal (the
        episode ended); True when ``max_steps`` steps were taken without ending (a time
        limit); ``info`` with ``"state"`` (the label of ``s'``) and ``"prob"`` (``p(s'|s, a)``).
        """
        a = check_index_or_label(
            "action", action, self.mdp.actions, f"Discrete({self.mdp.n_actions})"
        )
        s_next, r, p = _draw(self.mdp, self.s, a, self.np_random)
        self.s, self.t = s_next, self.t + 1
        terminated = bool(self.mdp.terminal[s_next])
        truncated = bool(self.max_steps is not None and self.t >= self.max_steps and not terminated)
        info = {"state": self.mdp.states[s_next], "prob": p}
        return s_next, r, terminated, truncated, info

    def render(self):
        if self.render_mode == "ansi":
            return f"state {self.mdp.states[self.s]!r} after {self.t} steps\n"
        return None

    def close(self) -> None:
        """Nothing to release."""


@cache
def _with_gymnasium_base(cls: type, gym_env: type) -> type:
    """``cls`` with ``gymnasium.Env`` as a further base (same name, same behaviour)."""
    if issubclass(cls, gym_env):
        return cls
    return type(cls.__name__, (cls, gym_env), {"__module__": cls.__module__, "_plain": cls})


def _new_env(cls: type) -> TabularEnv:
    return cls.__new__(cls)
