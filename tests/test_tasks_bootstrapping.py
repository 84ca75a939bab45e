"""Exercises of notebook 07 (rlnotes.tasks.bootstrapping): the references pass, wrong answers
fail with the hint, stubs print "not attempted yet", and the triad's answers agree with runs.
"""

from __future__ import annotations

import pytest

from rlnotes.approx import tsitsiklis_van_roy
from rlnotes.baird import deadly_triad
from rlnotes.tasks import bootstrapping as tasks

pytestmark = pytest.mark.filterwarnings("error")


def tvr_update(gamma, epsilon, w, phi=2.0):
    """Derived by hand: targets y1 = gamma phi w, y2 = (1 - eps) gamma phi w; the minimiser of
    (v - y1)^2 + (phi v - y2)^2 is v = (y1 + phi y2) / (1 + phi^2) = gamma phi (1 + phi (1 - eps))
    / (1 + phi^2) w; phi = 2 gives S&B's (6 - 4 eps) / 5 gamma w."""
    return gamma * phi * (1 + phi * (1 - epsilon)) / (1 + phi**2) * w


def stub(*args, **kwargs):
    raise NotImplementedError  # your code here


@pytest.mark.parametrize("name, solution", [("tvr_update", tvr_update)])
def test_solution_passes_and_stub_is_not_attempted(name, solution, capsys):
    ex = tasks.EXERCISES[name]
    assert ex.check(solution).ok
    out = capsys.readouterr().out
    assert out.startswith(f"{name}: all {len(ex.cases)} cases passed.\n")
    result = ex.check(stub)
    assert not result.attempted
    assert capsys.readouterr().out == (
        f"{name}: not attempted yet (it still raises NotImplementedError).\n"
    )


def test_expected_values_by_hand():
    """gamma 0.9, eps 0: 1.08 (the notebook's printed factor); eps 0.1, w 2: 2 * 0.9 * 1.12;
    at the threshold (gamma 1, eps 1/4) w stays; thresholds 5/6, 5/5.6, 1, 1.25, 2.5."""
    got = [case[2] for case in tasks.tvr_update.cases]
    assert got == pytest.approx([1.08, 0.96, 2.016, -3.0, 0.0, 1.0, 0.6, 20 / 17, 0.75], abs=1e-12)


@pytest.mark.parametrize(("gamma", "epsilon", "w"), [(0.9, 0.0, 1.0), (1.0, 0.1, -2.0)])
def test_tvr_update_reference_is_the_package_sweep_for_phi_2(gamma, epsilon, w):
    """With the book's features (1, 2) the reference is one sweep of approx.tsitsiklis_van_roy."""
    package = tsitsiklis_van_roy(gamma, 1, epsilon, w0=w).weights[1]
    assert tasks.tvr_update.reference(gamma, epsilon, w) == pytest.approx(package, abs=1e-12)


def test_copying_the_phi_2_formula_fails(capsys):
    def book_formula(gamma, epsilon, w, phi=2.0):
        return (6 - 4 * epsilon) / 5 * gamma * w

    result = tasks.tvr_update.check(book_formula)
    assert (result.passed, result.total) == (5, 9)  # only the phi = 2 cases
    assert "Hint: the targets are y1 = gamma * phi * w" in capsys.readouterr().out


def test_tvr_sweeps_prediction(capsys):
    """w_k = 1.08^k from w_0 = 1 (gamma 0.9, eps 0): 1.08^29 = 9.32 < 10 < 1.08^30 = 10.06, so
    the 30th sweep; a guess within 2 sweeps counts."""
    assert tasks.tvr_sweeps.compute() == 30
    assert tasks.tvr_sweeps.check(29).ok and not tasks.tvr_sweeps.check(10).ok
    assert not tasks.tvr_sweeps.check(None).attempted
    assert "tvr_sweeps: not attempted yet" in capsys.readouterr().out


@pytest.mark.parametrize(("choice", "right"), [("why_quadratic", "b"), ("triad", "d")])
def test_choices_have_feedback_on_every_option(choice, right, capsys):
    ex = tasks.EXERCISES[choice]
    assert ex.correct == right and len(ex.options) == 4
    assert all(text and feedback for text, feedback in ex.options.values())
    assert ex.check(right).ok
    assert not any(ex.check(k).ok for k in ex.options if k != right)
    assert f"{choice}: ({right})" in capsys.readouterr().out


def test_wrong_answers_fail_with_the_hint(capsys):
    def forgot_the_second_state(gamma, epsilon, w):  # fits only the first target
        return 2 * gamma * w

    assert not tasks.tvr_update.check(forgot_the_second_state).ok
    out = capsys.readouterr().out
    assert "FAILED  tvr_update(0.9, 0.0, 1.0)" in out and "expected 1.08" in out
    assert "Hint: the targets are y1 = gamma * phi * w" in out


def test_triad_answers_agree_with_the_runs():
    """The triad choice's answer (all three, option d) is what rlnotes.baird.deadly_triad
    demonstrates: exactly the cell with all three ingredients diverged (expected updates,
    5000 steps)."""
    runs = {
        (c.function_approximation, c.bootstrapping, c.off_policy): c.diverged
        for c in deadly_triad(5000)
    }
    assert runs == tasks.TRIAD_CASES
