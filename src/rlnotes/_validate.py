"""Argument checks shared by the whole package.

Every public function validates its parameters with these helpers so that a bad value raises a
``ValueError`` (or ``TypeError`` for a wrong type) whose message names the parameter, the value
and the allowed range, e.g. ``alpha must be in (0, 1], got 1.5``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Integral, Real

import numpy as np

RngLike = None | int | np.random.Generator


def _wrong_type(name: str, what: str, value: object) -> TypeError:
    """``TypeError("<name> must be <what>, got <type> <value>")``."""
    return TypeError(f"{name} must be {what}, got {type(value).__name__} {value!r}")


def as_rng(rng: RngLike = None, name: str = "rng") -> np.random.Generator:
    """Return a ``numpy.random.Generator`` from ``None``, an int seed or a Generator."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None:
        return np.random.default_rng()
    if isinstance(rng, bool) or not isinstance(rng, Integral):
        raise _wrong_type(name, "None, an int seed or a numpy.random.Generator", rng)
    if rng < 0:
        raise ValueError(f"{name} must be an int seed in [0, inf), got {rng}")
    return np.random.default_rng(int(rng))


def _is_int(value: object) -> bool:
    """An integer (Python or numpy), but not a bool."""
    return isinstance(value, Integral) and not isinstance(value, bool | np.bool_)


def is_one_of(x: object, labels: object) -> bool:
    """``x in labels``, but False (not a TypeError) for an unhashable ``x``."""
    try:
        return x in labels
    except TypeError:
        return False


def check_real(name: str, value: object) -> float:
    """``value`` as a finite float; TypeError for non-numbers, ValueError for NaN/inf."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise _wrong_type(name, "a real number", value)
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value}")
    return value


def check_positive(name: str, value: object) -> float:
    """A finite number > 0 (a tolerance, a divergence threshold)."""
    v = check_real(name, value)
    if v <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def check_interval(name: str, value: object, low: float, high: float, *, low_open=False) -> float:
    """Check ``low <= value <= high`` (``low < value`` with ``low_open``); return it as float."""
    rng_txt = f"{'(' if low_open else '['}{low:g}, {high:g}]"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise _wrong_type(name, f"a real number in {rng_txt}", value)
    v = float(value)
    if not (math.isfinite(v) and (v > low if low_open else v >= low) and v <= high):
        raise ValueError(f"{name} must be in {rng_txt}, got {value!r}")
    return v


def check_alpha(alpha: object, name: str = "alpha") -> float:
    """Learning rate: alpha in (0, 1]."""
    return check_interval(name, alpha, 0.0, 1.0, low_open=True)


def check_gamma(gamma: object, name: str = "gamma") -> float:
    """Discount: gamma in [0, 1]."""
    return check_interval(name, gamma, 0.0, 1.0)


def check_probability(value: object, name: str) -> float:
    """A probability (epsilon, noise, ...): in [0, 1]."""
    return check_interval(name, value, 0.0, 1.0)


def check_epsilon(epsilon: object, name: str = "epsilon") -> float:
    """Exploration rate: epsilon in [0, 1]."""
    return check_probability(epsilon, name)


def check_int(name: str, value: object, minimum: int = 1, maximum: int | None = None) -> int:
    """An integer count in [minimum, maximum]."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise _wrong_type(name, "an int", value)
    value = int(value)
    if value < minimum or (maximum is not None and value > maximum):
        hi = "inf)" if maximum is None else f"{maximum}]"
        raise ValueError(f"{name} must be an int in [{minimum}, {hi}, got {value}")
    return value


def check_bool(name: str, value: object) -> bool:
    """A flag: Python's ``True``/``False`` or a numpy bool (``np.bool_``)."""
    if not isinstance(value, bool | np.bool_):
        raise _wrong_type(name, "a bool (True or False)", value)
    return bool(value)


def bool_table(name: str, value: object, shape: tuple, default: bool) -> np.ndarray:
    """``value`` as a new bool array of ``shape`` (``default`` everywhere when it is None)."""
    out = np.full(shape, default) if value is None else np.asarray(value, dtype=bool).copy()
    if out.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {out.shape}")
    return out


def _float_array(name: str, value: object, what: str) -> np.ndarray:
    """``value`` as a new float array, or a TypeError saying it must be ``what``."""
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise _wrong_type(name, what, value) from None


def check_distribution(
    name: str, p: object, size: int | None = None, atol: float = 1e-9
) -> np.ndarray:
    """A probability vector: non-empty, ``size`` entries (if given), finite, non-negative,
    summing to 1 within ``atol``. Returned as a float array."""
    arr = _float_array(name, p, "a probability vector (a list or array of numbers)")
    want = "a non-empty" if size is None else f"{size} entries (one per state), a"
    if arr.ndim != 1 or arr.size == 0 or (size is not None and arr.size != size):
        raise ValueError(f"{name} must hold {want} 1-d probability vector, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must have entries in [0, 1], got {arr.tolist()}")
    if abs(arr.sum() - 1.0) > atol:
        raise ValueError(f"{name} must sum to 1 (within {atol:g}), got sum {arr.sum():.12g}")
    return arr


def check_values(name: str, values: object, size: int, what: str = "state") -> np.ndarray:
    """``size`` finite numbers (one per ``what``), as a new float array."""
    arr = _float_array(name, values, f"an array of {size} numbers (one per {what})")
    if arr.shape != (size,):
        raise ValueError(
            f"{name} must have shape ({size},) (one value per {what}), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(
            f"{name} must be finite numbers in (-inf, inf), got {name}[{bad}] = {arr[bad]}"
        )
    return arr


def check_index_or_label(name: str, value: object, labels: Sequence, space: object = "") -> int:
    """An index into ``labels`` (an int in ``[0, len - 1]``, numpy ints too) or one of the
    labels themselves; returns the index. Numbers are indices (Gymnasium's convention), never
    labels: ``1.9`` and ``True`` are refused, not rounded. ``space`` (e.g. the env's
    ``action_space``) is named in the message."""
    n = len(labels)
    if isinstance(value, int | np.integer) and not isinstance(value, bool):
        if 0 <= value < n:
            return int(value)
    elif not isinstance(value, bool | np.bool_ | Real):  # a number is an index, never a label
        try:
            return list(labels).index(value)
        except (ValueError, TypeError):
            pass
    allowed = f"an int in [0, {n - 1}] or one of {list(labels)}" + (f" ({space})" if space else "")
    if _is_int(value) or isinstance(value, str | tuple):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    raise _wrong_type(name, allowed, value)


def as_streams(rng: object, runs: int) -> list[np.random.Generator]:
    """``runs`` independent Generators, one per run.

    ``rng`` is ``None``, an int seed or a Generator (spawned into ``runs`` children; one run
    uses it as it is), or a list of exactly ``runs`` ``numpy.random.Generator`` objects (used as
    they are, in order).
    """
    runs = check_int("runs", runs, 1)
    hint = "(pass rng=0 to seed all runs from one number)"
    if not (isinstance(rng, Sequence) and not isinstance(rng, str | bytes)):
        if not (rng is None or isinstance(rng, np.random.Generator) or _is_int(rng)):
            what = f"None, an int seed, a numpy.random.Generator or a list of {runs} Generators"
            raise _wrong_type("rng", f"{what} (one per run)", rng)
        gen = as_rng(rng)
        return [gen] if runs == 1 else gen.spawn(runs)
    gens = list(rng)
    if len(gens) != runs:
        raise ValueError(
            f"rng as a list must hold runs = {runs} numpy.random.Generator objects, "
            f"got a list of {len(gens)} {hint}"
        )
    for i, g in enumerate(gens):
        if not isinstance(g, np.random.Generator):
            raise TypeError(
                f"rng as a list must hold {runs} numpy.random.Generator objects; item {i} "
                f"is {type(g).__name__} {g!r} {hint}"
            )
    return gens
