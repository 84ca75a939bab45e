"""Exercises of notebook 03 (rlnotes.tasks.direct_evaluation): the expected values are the
decks' numbers, the reference passes, a wrong answer fails with the hint, a stub is "not
attempted yet"."""

from __future__ import annotations

import pytest

from rlnotes.tasks import direct_evaluation as tasks


def _stub(*args, **kwargs):
    raise NotImplementedError  # your code here


def test_registry():
    assert set(tasks.EXERCISES) == {
        "returns_backwards",
        "first_visit_mc",
        "constant_alpha_value",
    }


def test_expected_values_are_the_decks_numbers():
    """Deck 000 slide 21 / tests/test_mc.py: trial 1's returns .72 .. .96, 1; A-E episode 1:
    B 8, C 9, D 10 (gamma 1) and 1, 4, 10 (gamma 0.5). Slides 18-20: v(C) = 4, v(E) = -2,
    v(3, 2) = -0.06, first-visit v(1, 2) = 0.76. Deck 001 constant alpha = 1/2 from 0 over
    C's returns 9, 9, 9, -11: -1.5625; alpha = 1: -11; from v0 = 4 with alpha = 1/4:
    5.25, 6.1875, 6.890625, then 6.890625 + (-11 - 6.890625) / 4 = 2.41796875."""
    rb = [case[2] for case in tasks.returns_backwards.cases]
    assert rb[0] == pytest.approx([0.72, 0.76, 0.80, 0.84, 0.88, 0.92, 0.96, 1.0])
    assert rb[1] == [8.0, 9.0, 10.0] and rb[2] == [1.0, 4.0, 10.0] and rb[4] == [5.0, 3.0]
    fv = [case[2] for case in tasks.first_visit_mc.cases]
    assert fv[0] == {"A": -10.0, "B": 8.0, "C": 4.0, "D": 10.0, "E": -2.0}
    assert fv[1][(3, 2)] == pytest.approx(-0.06) and fv[1][(1, 2)] == pytest.approx(0.76)
    assert tasks.v_32.compute() == pytest.approx(-0.06)
    ca = [case[2] for case in tasks.constant_alpha_value.cases]
    assert ca[0] == -1.5625 and ca[1] == -11.0
    assert ca[2] == pytest.approx(2.41796875)


def _reference(name):
    return tasks.EXERCISES[name].reference


@pytest.mark.parametrize("name", list(tasks.EXERCISES))
def test_reference_passes(name, capsys):
    result = tasks.EXERCISES[name].check(_reference(name))
    assert result.ok
    out = capsys.readouterr().out
    assert out.startswith(f"{name}: ") and "passed" in out and "FAILED" not in out


@pytest.mark.parametrize("name", list(tasks.EXERCISES))
def test_stub_is_not_attempted(name, capsys):
    result = tasks.EXERCISES[name].check(_stub)
    assert not result.attempted and not result.ok
    assert capsys.readouterr().out == (
        f"{name}: not attempted yet (it still raises NotImplementedError).\n"
    )


def test_wrong_answers_fail_with_the_hint(capsys):
    # forward sums with powers of gamma are right; forgetting to reverse is not
    def no_reverse(rewards, gamma):
        G, out = 0.0, []
        for r in reversed(rewards):
            G = r + gamma * G
            out.append(G)
        return out

    result = tasks.returns_backwards.check(no_reverse)
    out = capsys.readouterr().out
    assert not result.ok and "FAILED" in out and "Hint: start with G = 0" in out

    # every-visit instead of first-visit: (1, 2) gives 2.36 / 3 instead of 0.76
    def every_visit(episodes, gamma):
        returns = {}
        for episode in episodes:
            G = 0.0
            for s, _a, _s2, r in reversed(list(episode)):
                G = r + gamma * G
                returns.setdefault(s, []).append(G)
        return {s: sum(g) / len(g) for s, g in returns.items()}

    result = tasks.first_visit_mc.check(every_visit)
    out = capsys.readouterr().out
    assert result.passed == 1 and result.total == 5  # only the A-E episodes revisit nothing
    assert "FAILED  first_visit_mc(RN_EPISODES, 1.0)" in out
    assert "(at key (3, 3): differs)" in out and "Hint: for each episode" in out

    # the sample average instead of the constant step
    result = tasks.constant_alpha_value.check(lambda returns, alpha, v0=0.0: sum(returns) / 4)
    out = capsys.readouterr().out
    assert not result.ok and "Hint: start from V = v0" in out


def test_episode_sets_print_by_name_and_iterate():
    assert repr(tasks.AE_EPISODES) == "AE_EPISODES" and len(tasks.AE_EPISODES) == 4
    assert repr(tasks.RN_EPISODES) == "RN_EPISODES" and len(tasks.RN_EPISODES) == 3
    s, a, s_next, r = tasks.AE_EPISODES[3][1]
    assert (s, a, s_next, r) == ("C", "east", "A", -1.0)
    assert [len(ep) for ep in tasks.RN_EPISODES] == [8, 8, 5]


def test_first_visit_mc_on_sampled_episodes_is_the_package_loop():
    """The seeded 4x3 episodes all start in (1, 1), so N(1, 1) = M = 30 and the first-visit
    estimate of (1, 1) is the mean of the 30 episode returns."""
    assert len(tasks.SAMPLED_4X3) == 30 and repr(tasks.SAMPLED_4X3) == "SAMPLED_4X3"
    (episodes, gamma), _, expected = tasks.first_visit_mc.cases[3]
    assert gamma == 1.0
    mean_return = sum(sum(t.r for t in ep) for ep in episodes) / len(episodes)
    assert expected[(1, 1)] == pytest.approx(mean_return)


def test_m_and_n_choice(capsys):
    """Deck 000 slide 20 notes: "For first-visit variant, B is correct"."""
    assert tasks.m_and_n.check("b").ok
    assert not tasks.m_and_n.check("D").ok
    assert "Right for every-visit MC" in capsys.readouterr().out
