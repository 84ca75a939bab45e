"""rlnotes.show: a learner's source as a notebook shows it (aima-python's ``%psource``)."""

import pytest

import rlnotes
from rlnotes.control import q_learning


def test_show_gives_the_real_source_text_and_html():
    src = rlnotes.show(q_learning)
    text = repr(src)
    assert text.startswith("# rlnotes.control.q_learning\ndef q_learning(")
    assert "sample = r if terminated else r + p.gamma * Q[s2].max()" in text
    assert "Q[s, a] = old + p.alpha(N[s, a]) * (sample - old)" in text
    html = src._repr_html_()
    assert "<pre" in html and "q_learning" in html and "<script" not in html


def test_show_without_docstring_keeps_only_code():
    text = repr(rlnotes.show(q_learning, docstring=False))
    assert "Q-learning (deck 000" not in text and "def q_learning(" in text
    assert "for episode in range(episodes):" in text


def test_show_refuses_what_has_no_source():
    with pytest.raises(TypeError, match="show needs a function or a class, got int 3"):
        rlnotes.show(3)


def test_show_without_docstring_keeps_what_it_cannot_parse():
    """A method whose multi-line string starts at column 0 (not parseable once dedented on
    its own) and a lambda with an inherited docstring are shown as they are, not an error."""
    from rlnotes.source import _without_docstring

    def f():
        """Doc."""

    text = '    def f(self):\n        """Doc."""\n        return """\nx"""\n'
    assert _without_docstring(f, text) == text
    assert _without_docstring(f, "square = lambda x: x * x\n") == "square = lambda x: x * x\n"
