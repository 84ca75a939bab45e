"""Checks for the notebooks' exercises: plain printed feedback that nbval can compare.

A notebook exercise is a function stub that ``raise NotImplementedError``; the student replaces
the body, and a checker prints which cases pass::

    ex = Exercise(
        "td_update",
        cases=[((0.0, -2.0, 0.0), {"alpha": 0.5, "gamma": 1.0}, -1.0)],
        hint="the TD target is r + gamma * V(s')",
    )
    ex.check(td_update)

In the task modules the reference solution names its exercise: ``@exercise(cases, hint=...)``
above ``def td_update(...)`` makes ``td_update`` the Exercise and the function its
``reference``; ``@prediction(tol=..., explain=...)`` does the same for a :class:`Prediction`.

Printed output (exact strings; the notebooks' stored outputs rely on them)::

    td_update: passed.
      passed  td_update(0.0, -2.0, 0.0, alpha=0.5, gamma=1.0)

and for a wrong answer (at most three failures are detailed, then "... and N more failed")::

    td_update: 0 of 1 cases passed.
      FAILED  td_update(0.0, -2.0, 0.0, alpha=0.5, gamma=1.0)
              expected -1.0
              got      -2.0
    Hint: the TD target is r + gamma * V(s')

An untouched stub prints ``td_update: not attempted yet (it still raises NotImplementedError).``
and raises nothing. An exception in the student's code is reported as ``raised KeyError: 'B'``,
never as a traceback. ``check`` returns a :class:`CheckResult` (``passed``, ``total``,
``attempted``) that shows nothing when it is the last expression of a cell.

Comparison: numbers, arrays and (nested) dicts/lists of numbers with ``numpy.isclose``
(``rtol = atol = tol``, NaN equal to NaN); everything else with ``==``; a dict needs the same
keys; a tuple of actions is compared element by element (order matters: sort ties first).
"""

from __future__ import annotations

import copy
import re
import signal
import textwrap
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from numbers import Real
from typing import Any

import numpy as np

__all__ = ["CheckResult", "Choice", "Exercise", "Prediction", "checkers", "exercise", "prediction"]

MAX_SHOWN_FAILURES = 3
MAX_REPR = 120


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check: ``passed`` of ``total`` cases; ``attempted`` is False for a stub."""

    name: str
    passed: int
    total: int
    attempted: bool = True

    @property
    def ok(self) -> bool:
        """True when the function was attempted and every case passed."""
        return self.attempted and self.passed == self.total

    def _ipython_display_(self) -> None:
        """Show nothing: the printed report already said everything (no ``Out[..]``)."""


class _Timeout(Exception):
    pass


class Exercise:
    """An exercise: cases to run, an optional reference solution, a hint.

    ``cases``: a list of ``(args, kwargs, expected)``, or ``(args, kwargs)`` when a ``reference``
    function computes the expected value. ``args`` is a tuple (or list), ``kwargs`` a dict.
    Inputs are deep-copied for every call, so a function that changes its arguments in place
    does not change later cases. ``timeout`` (seconds, where the platform has ``SIGALRM`` and
    in the main thread) stops an endless loop.
    """

    def __init__(
        self,
        name: str,
        cases: Sequence[tuple[Any, ...]],
        *,
        reference: Callable[..., Any] | None = None,
        hint: str | None = None,
        tol: float = 1e-9,
        timeout: float | None = 10.0,
    ) -> None:
        if not cases:
            raise ValueError("an Exercise needs at least one case")
        self.name, self.hint, self.tol, self.timeout = name, hint, float(tol), timeout
        self.reference = reference
        for i, case in enumerate(cases, start=1):
            if not isinstance(case, (tuple, list)) or len(case) not in (2, 3):
                raise ValueError(f"case {i} must be (args, kwargs, expected) or (args, kwargs)")
            if len(case) == 2 and reference is None:
                raise ValueError(f"case {i} has no expected value and the Exercise no reference")
        self._given = list(cases)

    @cached_property
    def cases(self) -> list[tuple[tuple[Any, ...], dict, Any]]:
        """``(args, kwargs, expected)`` of every case; the reference runs on first use (so an
        import of the exercises runs no learner)."""
        out = []
        for case in self._given:
            args, kwargs = tuple(case[0]), dict(case[1] or {})
            if len(case) == 3:
                out.append((args, kwargs, case[2]))
            else:
                ref = self.reference(*copy.deepcopy(args), **copy.deepcopy(kwargs))
                out.append((args, kwargs, ref))
        return out

    # ------------------------------------------------------------------------------------------
    def check(self, student_fn: Callable[..., Any]) -> CheckResult:
        """Run every case, print the report, return the result."""
        outcomes = [self._run(student_fn, args, kwargs) for args, kwargs, _ in self.cases]
        total = len(self.cases)
        if all(kind == "stub" for kind, _ in outcomes):
            print(f"{self.name}: not attempted yet (it still raises NotImplementedError).")
            return CheckResult(self.name, 0, total, attempted=False)
        lines, failed = [], 0
        for (args, kwargs, expected), (kind, got) in zip(self.cases, outcomes, strict=True):
            call = self._call_text(args, kwargs)
            problem = _compare(got, expected, self.tol) if kind == "value" else kind
            if problem is None:
                lines.append(f"  passed  {call}")
                continue
            failed += 1
            if failed <= MAX_SHOWN_FAILURES:
                lines += [f"  FAILED  {call}", *self._why(kind, got, expected, problem)]
        if failed > MAX_SHOWN_FAILURES:
            lines.append(f"  ... and {failed - MAX_SHOWN_FAILURES} more failed")
        passed = total - failed
        if failed:
            head = f"{passed} of {total} cases passed."
        else:
            head = f"all {total} cases passed." if total > 1 else "passed."
        print(f"{self.name}: {head}")
        print("\n".join(lines))
        if failed and self.hint:
            print(f"Hint: {self.hint}")
        return CheckResult(self.name, passed, total)

    @staticmethod
    def _why(kind: str, got: Any, expected: Any, problem: str) -> list[str]:
        """The indented lines under a FAILED case (``got`` is the text of a non-value)."""
        if kind != "value":
            return [" " * 10 + got]
        lines = [f"expected {_show(expected)}", f"got      {_show(got)}"]
        lines += [] if problem == "differs" else [f"({problem})"]
        return [" " * 10 + line for line in lines]

    def _call_text(self, args: tuple[Any, ...], kwargs: Mapping[str, Any]) -> str:
        parts = [_show(a, 40) for a in args] + [f"{k}={_show(v, 40)}" for k, v in kwargs.items()]
        return _shorten(f"{self.name}({', '.join(parts)})", MAX_REPR)

    def _run(self, fn: Callable[..., Any], args: tuple, kwargs: dict) -> tuple[str, Any]:
        """``("value", result)``, or ``("stub" | "timeout" | "error", text for the report)``."""
        stub = "stub", "raised NotImplementedError: this case is not done yet"
        args, kwargs = copy.deepcopy(args), copy.deepcopy(kwargs)
        try:
            with _time_limit(self.timeout):
                result = fn(*args, **kwargs)
        except NotImplementedError:
            return stub
        except _Timeout:
            return "timeout", f"took longer than {self.timeout:g} s (an endless loop?)"
        except Exception as exc:
            message = f": {exc}" if str(exc) else ""
            return "error", f"raised {type(exc).__name__}{message}"
        return stub if result is Ellipsis else ("value", result)


def exercise(cases: Sequence[tuple[Any, ...]], *, hint: str) -> Callable[..., Exercise]:
    """Decorator: the reference solution below becomes the :class:`Exercise` of its name."""
    return lambda reference: Exercise(reference.__name__, cases, reference=reference, hint=hint)


def prediction(*, tol: float, explain: str) -> Callable[..., Prediction]:
    """Decorator: the function below (it computes the true value) becomes the
    :class:`Prediction` of its name."""
    return lambda compute: Prediction(compute.__name__, compute, tol=tol, explain=explain)


class Prediction:
    """Predict, then run: the student writes a number down *before* the computation runs.

    ``compute()`` gives the true value (called only when a prediction was made);
    ``check(guess)`` prints the guess, the computed value, whether the guess is within ``tol``
    and the ``explain`` text. ``guess=None`` (the stub) prints "not attempted yet" and computes
    nothing::

        spread = Prediction("spread", lambda: 4.63, tol=0.5, explain="constant alpha ...")
        spread.check(None)   # spread: not attempted yet (write your prediction first).
        spread.check(3.0)    # spread: you predicted 3, the run gives 4.63: not within 0.5.
    """

    def __init__(
        self, name: str, compute: Callable[[], Any], *, tol: float, explain: str = ""
    ) -> None:
        if not callable(compute):
            raise TypeError(f"compute must be a function of no arguments, got {compute!r}")
        self.name, self.compute, self.tol, self.explain = name, compute, float(tol), explain

    def check(self, guess: Any) -> CheckResult:
        """Compare ``guess`` with ``compute()`` and print the verdict."""
        if guess is None or guess is Ellipsis:
            print(f"{self.name}: not attempted yet (write your prediction first).")
            return CheckResult(self.name, 0, 1, attempted=False)
        if not _is_number(guess):
            print(f"{self.name}: a prediction is a number, got {_show(guess)}.")
            return CheckResult(self.name, 0, 1)
        value = self.compute()
        ok = abs(float(guess) - float(value)) <= self.tol
        verdict = "within" if ok else "not within"
        print(
            f"{self.name}: you predicted {float(guess):g}, the run gives {float(value):.4g}:"
            f" {verdict} {self.tol:g}."
        )
        if self.explain:
            print(self.explain)
        return CheckResult(self.name, int(ok), 1)


class Choice:
    """A conceptual question with one correct option and feedback on every option.

    ``options`` maps a letter to ``(text, feedback)``, or is the quiz as text: a line
    ``a) text`` per option, its feedback on the indented lines below it::

        a) the action with the largest Q(s, a)
            Not while some action is untried ...

    ``check(letter)`` prints the feedback of the chosen option and whether it is right.
    ``None`` prints "not attempted yet"; an unknown letter lists the letters there are.
    """

    def __init__(
        self, name: str, options: Mapping[str, tuple[str, str]] | str, correct: str
    ) -> None:
        options = _parse_options(options) if isinstance(options, str) else dict(options)
        if correct not in options:
            raise ValueError(f"correct must be one of {sorted(options)}, got {correct!r}")
        self.name, self.options, self.correct = name, options, correct

    def check(self, answer: Any) -> CheckResult:
        """Print the feedback of option ``answer``."""
        if answer is None or answer is Ellipsis:
            print(f"{self.name}: not attempted yet (set answer to one of {self._letters()}).")
            return CheckResult(self.name, 0, 1, attempted=False)
        key = str(answer).strip().lower()
        found = {k.lower(): k for k in self.options}.get(key)
        if found is None:
            print(f"{self.name}: choose one of {self._letters()}, got {_show(answer)}.")
            return CheckResult(self.name, 0, 1)
        text, feedback = self.options[found]
        ok = found == self.correct
        print(f"{self.name}: ({found}) {text}: {'right' if ok else 'not quite'}.")
        print(feedback)
        return CheckResult(self.name, int(ok), 1)

    def _letters(self) -> str:
        return ", ".join(repr(k) for k in self.options)


def _parse_options(text: str) -> dict[str, tuple[str, str]]:
    """``{letter: (text, feedback)}`` from the quiz text of :class:`Choice`: a line
    ``a) option`` (or ``A) option``) per option, its feedback indented below it (joined with
    spaces); blank lines are skipped. Anything else is a ``ValueError`` quoting the line."""
    options: dict[str, tuple[str, list[str]]] = {}
    for n, line in enumerate(textwrap.dedent(text).strip().splitlines(), start=1):
        head = re.fullmatch(r"(\w)\) (\S.*)", line)
        if head and head[1] not in options:
            options[head[1]] = (head[2], [])
        elif line[:1].isspace() and line.strip() and options:
            options[next(reversed(options))][1].append(line.strip())
        elif line.strip():
            raise ValueError(
                f"options: line {n} must be 'x) option' (a new letter) or its feedback indented"
                f" below it, got {line!r}"
            )
    for letter, (_, feedback) in options.items():
        if not feedback:
            raise ValueError(f"options: option {letter!r} has no feedback (indent it below)")
    return {letter: (head, " ".join(lines)) for letter, (head, lines) in options.items()}


def checkers(namespace: Mapping[str, Any], *kinds: type) -> dict:
    """``{name: checker}`` of the objects of ``kinds`` in ``namespace`` (a module's
    ``globals()``), in the order defined: a task module's ``EXERCISES``."""
    return {v.name: v for v in namespace.values() if isinstance(v, kinds)}


# ----------------------------------------------------------------------------- time limit
def _raise_timeout(_signum: int, _frame: object) -> None:
    raise _Timeout


@contextmanager
def _time_limit(seconds: float | None) -> Iterator[None]:
    """Raise :class:`_Timeout` after ``seconds`` where ``SIGALRM`` works: in the main thread,
    and only when no one else's alarm is set. Elsewhere (or ``None``) there is no limit."""
    usable = (
        seconds is not None
        and hasattr(signal, "SIGALRM")
        and threading.current_thread() is threading.main_thread()
        and signal.getitimer(signal.ITIMER_REAL)[0] == 0
    )
    if not usable:
        yield
        return
    old = signal.signal(signal.SIGALRM, _raise_timeout)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# ----------------------------------------------------------------------------- comparing
def _is_number(x: object) -> bool:
    return isinstance(x, Real) and not isinstance(x, (bool, np.bool_))


def _numeric_array(x: object) -> np.ndarray | None:
    """``x`` as a float array if it is an array or a (nested) list/tuple of numbers."""
    if isinstance(x, np.ndarray):
        return x.astype(float) if x.dtype.kind in "iuf" else None
    if isinstance(x, (list, tuple)) and x:
        try:
            arr = np.asarray(x)
        except ValueError:
            return None
        if arr.dtype.kind in "iuf":
            return arr.astype(float)
    return None


def _compare(got: Any, expected: Any, tol: float) -> str | None:
    """None when equal; else a short reason ('differs', 'missing keys [...]', ...)."""
    if isinstance(got, np.ndarray) and got.ndim == 0:
        got = got.item()
    if _is_number(expected):
        if not _is_number(got):
            return f"expected a number, got {type(got).__name__}"
        close = np.isclose(float(got), float(expected), rtol=tol, atol=tol, equal_nan=True)
        return None if close else "differs"
    if isinstance(expected, Mapping):
        if not isinstance(got, Mapping):
            return f"expected a dict, got {type(got).__name__}"
        missing = [k for k in expected if k not in got]
        extra = [k for k in got if k not in expected]
        if missing or extra:
            parts = [f"missing keys {_show(missing, 60)}"] if missing else []
            parts += [f"unexpected keys {_show(extra, 60)}"] if extra else []
            return ", ".join(parts)
        for key in expected:
            problem = _compare(got[key], expected[key], tol)
            if problem is not None:
                return f"at key {_show(key, 40)}: {problem}"
        return None
    exp_arr = _numeric_array(expected)
    if exp_arr is not None:
        got_arr = _numeric_array(got)
        if got_arr is None:
            return f"expected numbers, got {type(got).__name__}"
        if got_arr.shape != exp_arr.shape:
            return f"expected shape {exp_arr.shape}, got shape {got_arr.shape}"
        ok = np.isclose(got_arr, exp_arr, rtol=tol, atol=tol, equal_nan=True)
        if ok.all():
            return None
        first = tuple(int(i) for i in np.argwhere(~ok)[0])
        where = first[0] if len(first) == 1 else first
        return f"first difference at index {where}"
    if isinstance(expected, (list, tuple)):
        if not isinstance(got, (list, tuple)):
            return f"expected a {type(expected).__name__}, got {type(got).__name__}"
        if len(got) != len(expected):
            return f"expected length {len(expected)}, got length {len(got)}"
        for i, (g, e) in enumerate(zip(got, expected, strict=True)):
            problem = _compare(g, e, tol)
            if problem is not None:
                return f"at index {i}: {problem}"
        return None
    try:
        equal = bool(got == expected)
    except Exception:  # e.g. an array compared with a string
        equal = False
    return None if equal else "differs"


# ----------------------------------------------------------------------------- showing
def _show(x: Any, limit: int = MAX_REPR) -> str:
    """A short, readable text of a value: numbers with 10 significant digits, no np.float64()."""
    return _shorten(_text(x), limit)


def _text(x: Any) -> str:
    x = x.item() if isinstance(x, np.generic) else x
    if isinstance(x, float):
        short = repr(x)  # 0.5, -1.0, nan, inf; long ones (0.30000000000000004) cut to 10 digits
        return short if len(short) <= 12 else f"{x:.10g}"
    if isinstance(x, np.ndarray):
        return np.array2string(x, precision=6, separator=", ", threshold=20)
    if isinstance(x, Mapping):
        return "{" + ", ".join(f"{_text(k)}: {_text(v)}" for k, v in x.items()) + "}"
    if isinstance(x, tuple):
        inner = ", ".join(_text(v) for v in x)
        return f"({inner},)" if len(x) == 1 else f"({inner})"
    if isinstance(x, list):
        return "[" + ", ".join(_text(v) for v in x) + "]"
    return repr(x)


def _shorten(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 1] + "…"
