"""Tests of rlnotes.exercises: the exact printed reports (the notebooks' stored outputs).

The example exercise is deck 000's TD update (slide 27): V(B) = 0, V(C) = 0, alpha = 1/2,
gamma = 1, transition (B, east, C, -2) gives V(B) <- 0 + 1/2 (-2 + 1 * 0 - 0) = -1; with
V(C) = 8 (the slide's initial value) it gives 1/2 (-2 + 8) = 3.
"""

from __future__ import annotations

import numpy as np
import pytest

from rlnotes.exercises import CheckResult, Choice, Exercise


def td_update(v, r, v_next, alpha, gamma):
    return v + alpha * (r + gamma * v_next - v)


CASES = [
    ((0.0, -2.0, 0.0), {"alpha": 0.5, "gamma": 1.0}, -1.0),
    ((0.0, -2.0, 8.0), {"alpha": 0.5, "gamma": 1.0}, 3.0),
]
HINT = "the TD target is r + gamma * V(s')"
EX = Exercise("td_update", CASES, hint=HINT)


def check(fn, cases, name, hint=None):
    """A one-off exercise: ``Exercise(name, cases, hint=hint).check(fn)``."""
    return Exercise(name, cases, hint=hint).check(fn)


def test_all_passed(capsys):
    result = EX.check(td_update)
    assert capsys.readouterr().out == (
        "td_update: all 2 cases passed.\n"
        "  passed  td_update(0.0, -2.0, 0.0, alpha=0.5, gamma=1.0)\n"
        "  passed  td_update(0.0, -2.0, 8.0, alpha=0.5, gamma=1.0)\n"
    )
    assert result == CheckResult("td_update", 2, 2, attempted=True) and result.ok


def test_one_case_passes_as_one_line_header(capsys):
    Exercise("td_update", CASES[:1]).check(td_update)
    assert capsys.readouterr().out.splitlines()[0] == "td_update: passed."


def test_stub_is_not_attempted_and_raises_nothing(capsys):
    def stub(v, r, v_next, alpha, gamma):
        raise NotImplementedError

    result = EX.check(stub)
    assert capsys.readouterr().out == (
        "td_update: not attempted yet (it still raises NotImplementedError).\n"
    )
    assert (result.passed, result.total, result.attempted, result.ok) == (0, 2, False, False)


def test_ellipsis_is_a_stub_too(capsys):
    EX.check(lambda *a, **k: ...)
    assert "not attempted yet" in capsys.readouterr().out


def test_wrong_answer_shows_input_expected_got_and_hint(capsys):
    def forgot_gamma(v, r, v_next, alpha, gamma):
        return v + alpha * (r + v_next - v) if v_next == 0 else v + alpha * (r - v)

    result = EX.check(forgot_gamma)
    assert capsys.readouterr().out == (
        "td_update: 1 of 2 cases passed.\n"
        "  passed  td_update(0.0, -2.0, 0.0, alpha=0.5, gamma=1.0)\n"
        "  FAILED  td_update(0.0, -2.0, 8.0, alpha=0.5, gamma=1.0)\n"
        "          expected 3.0\n"
        "          got      -1.0\n"
        "Hint: the TD target is r + gamma * V(s')\n"
    )
    assert (result.passed, result.total, result.ok) == (1, 2, False)


def test_exception_is_reported_without_traceback(capsys):
    def crashes(v, r, v_next, alpha, gamma):
        return {"A": 0.0}["B"]

    result = EX.check(crashes)
    out = capsys.readouterr().out
    assert out == (
        "td_update: 0 of 2 cases passed.\n"
        "  FAILED  td_update(0.0, -2.0, 0.0, alpha=0.5, gamma=1.0)\n"
        "          raised KeyError: 'B'\n"
        "  FAILED  td_update(0.0, -2.0, 8.0, alpha=0.5, gamma=1.0)\n"
        "          raised KeyError: 'B'\n"
        "Hint: the TD target is r + gamma * V(s')\n"
    )
    assert "Traceback" not in out and result.passed == 0


def test_partly_done_stub_counts_as_failure(capsys):
    def half(v, r, v_next, alpha, gamma):
        if v_next:
            raise NotImplementedError
        return td_update(v, r, v_next, alpha, gamma)

    EX.check(half)
    assert "          raised NotImplementedError: this case is not done yet\n" in (
        capsys.readouterr().out
    )


def test_reference_computes_expected_and_inputs_are_copied(capsys):
    def reference(V, s, r, s_next, alpha, gamma):
        V = dict(V)
        V[s] = V[s] + alpha * (r + gamma * V[s_next] - V[s])
        return V

    def in_place(V, s, r, s_next, alpha, gamma):  # changes its argument: must not leak
        V[s] = V[s] + alpha * (r + gamma * V[s_next] - V[s])
        return V

    V0 = {"B": 0.0, "C": 0.0, "D": 8.0}
    ex = Exercise(
        "td_dict",
        [((V0, "B", -2.0, "C"), {"alpha": 0.5, "gamma": 1.0}),
         ((V0, "C", -2.0, "D"), {"alpha": 0.5, "gamma": 1.0})],
        reference=reference,
    )  # fmt: skip
    assert ex.cases[1][2] == {"B": 0.0, "C": 3.0, "D": 8.0}
    assert ex.check(in_place).ok
    assert V0 == {"B": 0.0, "C": 0.0, "D": 8.0}
    out = capsys.readouterr().out
    assert out.splitlines()[1] == (
        "  passed  td_dict({'B': 0.0, 'C': 0.0, 'D': 8.0}, 'B', -2.0, 'C', alpha=0.5, gamma=1.0)"
    )


def test_dict_array_and_tuple_comparisons(capsys):
    r = check(
        lambda: {"A": np.float64(2.0), "B": 4.0},
        [((), {}, {"A": 2.0, "B": 4.5})],
        name="values",
    )
    assert r.passed == 0
    assert capsys.readouterr().out == (
        "values: 0 of 1 cases passed.\n"
        "  FAILED  values()\n"
        "          expected {'A': 2.0, 'B': 4.5}\n"
        "          got      {'A': 2.0, 'B': 4.0}\n"
        "          (at key 'B': differs)\n"
    )
    check(lambda: {"A": 1.0}, [((), {}, {"A": 1.0, "B": 2.0})], name="keys")
    assert "          (missing keys ['B'])\n" in capsys.readouterr().out
    check(lambda: np.array([0.0, 1.0, 2.0]), [((), {}, [0, 1, 3])], name="arr")
    out = capsys.readouterr().out
    assert "          got      [0., 1., 2.]\n" in out
    assert "          (first difference at index 2)\n" in out
    assert check(lambda: np.array([1.0, 2.0]) + 1e-12, [((), {}, [1.0, 2.0])], name="tol").ok
    assert check(lambda: ("east", "north"), [((), {}, ("east", "north"))], name="ties").ok
    assert not check(lambda: None, [((), {}, 1.0)], name="none").ok
    assert "          (expected a number, got NoneType)\n" in capsys.readouterr().out


def test_at_most_three_failures_are_detailed(capsys):
    cases = [((i,), {}, i + 1) for i in range(5)]
    check(lambda i: i, cases, name="inc", hint="add one")
    out = capsys.readouterr().out
    assert out.count("FAILED") == 3
    assert "  ... and 2 more failed\n" in out
    assert out.endswith("Hint: add one\n")


def test_endless_loop_is_stopped(capsys):
    def loops(v, r, v_next, alpha, gamma):
        while True:
            pass

    ex = Exercise("td_update", CASES[:1], timeout=0.2)
    assert ex.check(loops).passed == 0
    assert "          took longer than 0.2 s (an endless loop?)\n" in capsys.readouterr().out


def test_result_shows_nothing_as_a_cell_result():
    from IPython.core.formatters import DisplayFormatter

    assert DisplayFormatter().format(CheckResult("x", 1, 1)) == ({}, {})


def test_bad_exercise_definitions_raise():
    with pytest.raises(ValueError, match="at least one case"):
        Exercise("e", [])
    with pytest.raises(ValueError, match="no reference"):
        Exercise("e", [((1,), {})])
    with pytest.raises(ValueError, match="case 1"):
        Exercise("e", [(1,)])


# -- Prediction and Choice -------------------------------------------------------------------
def test_prediction_reports_within_tolerance(capsys):
    from rlnotes.exercises import Prediction

    calls = []
    p = Prediction("spread", lambda: calls.append(1) or 4.63, tol=0.5, explain="why")
    assert not p.check(None).attempted and calls == []  # nothing computed before a guess
    assert "not attempted yet" in capsys.readouterr().out
    assert p.check(4.2).ok
    assert (
        capsys.readouterr().out
        == "spread: you predicted 4.2, the run gives 4.63: within 0.5.\nwhy\n"
    )
    assert not p.check(3.0).ok
    assert "not within 0.5" in capsys.readouterr().out
    assert not p.check("four").ok
    assert "a prediction is a number" in capsys.readouterr().out


def test_choice_gives_feedback_per_option(capsys):
    from rlnotes.exercises import Choice

    c = Choice("triad", {"a": ("two", "no: all three"), "b": ("three", "yes")}, correct="b")
    assert not c.check(None).attempted
    assert "one of 'a', 'b'" in capsys.readouterr().out
    assert not c.check("A").ok
    assert capsys.readouterr().out == "triad: (a) two: not quite.\nno: all three\n"
    assert c.check("b").ok
    assert not c.check("z").ok
    assert "choose one of" in capsys.readouterr().out
    with pytest.raises(ValueError, match="correct must be one of"):
        Choice("x", {"a": ("t", "f")}, correct="c")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a) one\n  fb\nc)third\n  x", "line 3 must be 'x\\) option'.*got 'c\\)third'"),
        ("a) one\n  fb\nwrapped head line\n  x", "line 3 .*got 'wrapped head line'"),
        ("a) one\nb) two\n  fb", "option 'a' has no feedback"),
        ("a) one\n  fb\na) again\n  z", "line 3 .*got 'a\\) again'"),
    ],
)
def test_choice_quiz_text_that_is_malformed_is_refused(text, message):
    """The quiz text of a Choice: 'x) option' lines, each with indented feedback below it; a
    typo is a ValueError naming the line, not a silently wrong option."""
    with pytest.raises(ValueError, match=message):
        Choice("quiz", text, correct="a")


def test_choice_quiz_text_skips_blank_lines():
    quiz = Choice("quiz", "a) one\n    right\n\nb) two\n    wrong\n    because", correct="a")
    assert quiz.options == {"a": ("one", "right"), "b": ("two", "wrong because")}


def test_the_reference_runs_on_first_use_not_at_import():
    """A notebook imports all its exercises at the top: their references (whole learners in
    notebooks 03-05) run when a case is first needed, once, not when the module loads."""
    calls = []

    def reference(x):
        calls.append(x)
        return 2 * x

    ex = Exercise("double", [((3,), {}), ((4,), {}, 8)], reference=reference)
    assert calls == []
    assert [c[2] for c in ex.cases] == [6, 8]
    assert ex.check(lambda x: x + x).ok
    assert calls == [3]  # once, and only for the case without an expected value
    with pytest.raises(ValueError, match="case 1 has no expected value"):
        Exercise("double", [((3,), {})])
