"""Show a learner's source in a notebook, as aima-python's notebooks do with ``%psource``.

``show(q_learning)`` displays the function's code, highlighted, so a student reads the loop
that runs next to the slide's pseudocode. The output is the source itself (plain text and
highlighted HTML), so a stored notebook that shows it is checked by nbval against the code.
"""

from __future__ import annotations

import ast
import html
import inspect
import textwrap
from typing import Any

__all__ = ["Source", "show"]


class Source:
    """The source of a function: text for a terminal, highlighted HTML for a notebook."""

    def __init__(self, fn: Any, docstring: bool = True) -> None:
        if not (inspect.isfunction(fn) or inspect.isclass(fn) or inspect.ismethod(fn)):
            raise TypeError(f"show needs a function or a class, got {type(fn).__name__} {fn!r}")
        text = inspect.getsource(fn)
        if not docstring:
            text = _without_docstring(fn, text)
        self.name = f"{fn.__module__}.{fn.__qualname__}"
        self.text = text.rstrip() + "\n"

    def __repr__(self) -> str:
        return f"# {self.name}\n{self.text}"

    def _repr_html_(self) -> str:
        try:
            from pygments import highlight
            from pygments.formatters import HtmlFormatter
            from pygments.lexers import PythonLexer
        except ImportError:  # pragma: no cover - pygments comes with IPython
            return f"<pre>{html.escape(self.text)}</pre>"
        body = highlight(self.text, PythonLexer(), HtmlFormatter(noclasses=True, nowrap=True))
        return (
            f'<p style="margin:0"><code>{html.escape(self.name)}</code></p>'
            f'<pre style="font-size:0.95em;line-height:1.35">{body}</pre>'
        )


def show(fn: Any, docstring: bool = True) -> Source:
    """The source of ``fn`` to display (the last expression of a cell shows it highlighted).
    ``docstring=False`` leaves the docstring out, keeping only the code."""
    return Source(fn, docstring)


def _without_docstring(fn: Any, text: str) -> str:
    """``text``, the source of ``fn``, without the lines of its docstring (if it has one)."""
    if not inspect.getdoc(fn):
        return text
    try:
        node = ast.parse(textwrap.dedent(text)).body[0]
    except SyntaxError:  # e.g. a method whose multi-line string starts at column 0
        return text
    defs = ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef
    if not isinstance(node, defs) or ast.get_docstring(node, clean=False) is None:
        return text  # a lambda, or an inherited docstring
    lines = text.splitlines(keepends=True)
    del lines[node.body[0].lineno - 1 : node.body[0].end_lineno]
    return "".join(lines)
