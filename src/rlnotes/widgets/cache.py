"""Slider caching: one key per slider position, an LRU of runs, the stretch of line to
precompute on a miss (what the demos' live figures share)."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import Any

from rlnotes._validate import check_int


def slider_key(x: float) -> float:
    """A slider float as a cache key and label: the browser may send 0.30000000000000004 for
    0.3, and both must be one setting (rounded to 6 decimals)."""
    return round(float(x), 6)


class RunCache:
    """A least-recently-used cache of computed runs, one entry per slider setting.

    ``get(key)`` returns the entry (and marks it recent) or ``None``; ``put(key, value)`` adds
    it and drops the oldest entries beyond ``size``; :meth:`fetch` gets many, computing the
    missing ones in one call. ``key in cache`` does not touch the order.
    """

    def __init__(self, size: int) -> None:
        self.size = check_int("size", size, minimum=1)
        self._items: OrderedDict[Hashable, Any] = OrderedDict()

    def __contains__(self, key: Hashable) -> bool:
        return key in self._items

    def __len__(self) -> int:
        return len(self._items)

    def get(self, key: Hashable) -> Any:
        hit = self._items.get(key)
        if hit is not None:
            self._items.move_to_end(key)
        return hit

    def put(self, key: Hashable, value: Any) -> None:
        self._items[key] = value
        self._items.move_to_end(key)
        while len(self._items) > self.size:
            self._items.popitem(last=False)

    def clear(self) -> None:
        self._items.clear()

    def fetch(
        self,
        keys: Sequence[Hashable],
        compute: Callable[[list], Sequence[Any]],
        ahead: Sequence[Hashable] = (),
    ) -> list[Any]:
        """The entries of ``keys``. When one is missing, the missing ones of ``keys`` and
        ``ahead`` are computed by ONE call ``compute(missing)`` (their values, in order) and
        cached; ``ahead`` is what the next slider moves will want."""
        found = {k: hit for k in keys if (hit := self.get(k)) is not None}
        if len(found) < len(set(keys)):
            missing = list(dict.fromkeys(k for k in [*keys, *ahead] if k not in self))
            for k, value in zip(missing, compute(missing), strict=True):
                self.put(k, value)
                found[k] = value
        return [found[k] for k in keys]


#: A move of at most this many slider steps walks along the line (arrow keys, PageUp/Down,
#: a drag): a demo then computes a stretch of the line at once. A longer jump (a click,
#: Home/End) computes its one setting.
LINE_STEPS = 5


def slider_window(value: float, prev: float | None, slider: Any, width: int) -> list[float]:
    """``width`` grid values ``slider.min + j slider.step`` near ``value`` (and ``value``
    itself), all but ``width // 8`` of them ahead in the direction of the move from ``prev``
    (the values behind were mostly seen already): what to precompute on a cache miss."""
    low, high, step = float(slider.min), float(slider.max), float(slider.step)
    n = int(round((high - low) / step))
    i = int(round((float(value) - low) / step))
    behind = width // 8
    ahead = width - 1 - behind
    if prev is not None and value < prev:
        ahead, behind = behind, ahead
    lo = max(0, min(i - behind, n + 1 - width))
    hi = min(n, lo + width - 1)
    vals = {slider_key(min(high, low + j * step)) for j in range(lo, hi + 1)}
    vals.add(slider_key(value))
    return sorted(vals)


def moved_slider(now: Mapping, last: Mapping | None, sliders: Mapping) -> str | None:
    """The one slider that moved at most ``LINE_STEPS`` steps from ``last`` to ``now``
    (``None``: no slider, several, or a longer jump)."""
    if last is None:
        return None
    changed = [k for k in now if slider_key(now[k]) != slider_key(last[k])]
    if len(changed) != 1 or changed[0] not in sliders:
        return None
    name = changed[0]
    steps = abs(float(now[name]) - float(last[name])) / float(sliders[name].step)
    return name if steps <= LINE_STEPS + 1e-6 else None


def line_settings(
    now: Mapping, last: Mapping | None, sliders: Mapping, width: int | Mapping[str, int]
) -> list[dict]:
    """The settings to precompute when ``now`` is a miss: :func:`slider_window` of the one
    slider that moved along its line (``width`` values, or ``width[name]``), the other sliders
    as ``now``; ``[]`` when no slider moved along its line (:func:`moved_slider`)."""
    name = moved_slider(now, last, sliders)
    if name is None:
        return []
    n = width[name] if isinstance(width, Mapping) else width
    return [{**now, name: v} for v in slider_window(now[name], last[name], sliders[name], n)]
