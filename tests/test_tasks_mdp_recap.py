"""Exercises of notebook 00 (rlnotes.tasks.mdp_recap): references pass, wrong answers fail with
the hint, stubs print "not attempted yet".

Hand-derived numbers in the cases:
- BookGrid (CS188), gamma 0.9, noise 0.2: V_1 = 1 at the +1 exit only, so
  V_2(3, 3) = 0.8 * 0.9 * 1 = 0.72 (east); V_3(3, 3) = 0.8 * 0.9 * 1 + 0.1 * 0.9 * 0.72 = 0.7848.
- 4x3 world (Russell & Norvig Fig. 17.3), gamma 1: V*(1, 1) = 0.705 is a fixed point;
  V_1(1, 1) = -0.04 (one step of living reward).
- Swamp, Iter: 0's evaluation sweep from V_0 = 0: every non-goal state costs 1.
"""

from __future__ import annotations

import pytest

from rlnotes.envs import aima_4x3, swamp
from rlnotes.tasks import mdp_recap as tasks


def stub(*args, **kwargs):
    raise NotImplementedError  # your code here


@pytest.mark.parametrize("name", sorted(tasks.EXERCISES))
def test_reference_passes(name, capsys):
    ex = tasks.EXERCISES[name]
    result = ex.check(ex.reference)
    out = capsys.readouterr().out
    assert result.ok, out
    assert out.splitlines()[0] == f"{name}: all {len(ex.cases)} cases passed."


@pytest.mark.parametrize("name", sorted(tasks.EXERCISES))
def test_stub_not_attempted(name, capsys):
    result = tasks.EXERCISES[name].check(stub)
    assert capsys.readouterr().out == (
        f"{name}: not attempted yet (it still raises NotImplementedError).\n"
    )
    assert not result.attempted


def test_bellman_backup_numbers():
    exp = [case[2] for case in tasks.bellman_backup.cases]
    assert exp[0] == pytest.approx(0.72)
    assert exp[1] == pytest.approx(0.7848)
    assert exp[4] == pytest.approx(-0.04)
    assert exp[6] == pytest.approx(0.705, abs=5e-4)


def test_bellman_backup_sum_instead_of_max_fails_with_hint(capsys):
    def wrong(transitions, V, gamma):  # sums over actions instead of taking the max
        return sum(sum(p * (r + gamma * V[s2]) for p, s2, r in o) for o in transitions.values())

    result = tasks.bellman_backup.check(wrong)
    out = capsys.readouterr().out
    assert not result.ok and "FAILED" in out
    assert "Hint: V_{k+1}(s) = max over actions a" in out


def test_greedy_wrong_direction_fails(capsys):
    def wrong(Q, minimize=False):  # ignores minimize: max of cost in the swamp
        return {s: max(q, key=q.get) for s, q in Q.items() if q}

    result = tasks.greedy_policy_from_q.check(wrong)
    out = capsys.readouterr().out
    assert result.passed == 2 and result.total == 3
    assert "smallest with minimize=True" in out


def test_greedy_swamp_case_is_the_safe_way():
    """Policy iteration's swamp policy at gamma 0.97: north from the start, then east on row 3."""
    (Q,), kwargs, expected = tasks.greedy_policy_from_q.cases[2]
    assert kwargs == {"minimize": True}
    assert expected[(1, 2)] == "north"
    assert [expected[(x, 3)] for x in range(1, 5)] == ["east"] * 4
    assert expected[(5, 3)] == "south"


def test_evaluation_sweep_in_place_fails_with_hint(capsys):
    def in_place(model, policy, V, gamma):  # Gauss-Seidel: reads values already updated
        for s, acts in model.items():
            V[s] = sum(p * (r + gamma * V[s2]) for p, s2, r in acts[policy[s]]) if acts else 0.0
        return V

    result = tasks.evaluation_sweep.check(in_place)
    out = capsys.readouterr().out
    assert not result.ok
    assert "do not change V in place" in out


def test_evaluation_sweep_first_swamp_sweep_costs_one():
    (model, policy, V), kwargs, expected = tasks.evaluation_sweep.cases[3]
    assert kwargs == {"gamma": 0.97} and set(V.values()) == {0.0}
    assert expected[(5, 2)] == 0.0  # the goal
    assert {v for s, v in expected.items() if s != (5, 2)} == {1.0}


def test_model_dict_shapes():
    m = tasks.model_dict(aima_4x3().mdp)
    assert m["x"] == {}  # the end state: terminal
    assert m[(4, 3)] == {"exit": [(1.0, "x", 1.0)]}
    assert sorted(m[(3, 3)]["east"]) == sorted(
        [(0.8, (4, 3), -0.04), (0.1, (3, 3), -0.04), (0.1, (3, 2), -0.04)]
    )
    sw = tasks.model_dict(swamp().mdp)
    assert sw[(5, 2)] == {}
    assert sw[(2, 1)]["north"] == [(1.0, (2, 1), 1.0)]  # trapped, cost 1 per step


def test_v2_33_prediction(capsys):
    """4x3, gamma 1: V_2(3, 3) = 0.8 (-0.04 + 1) + 0.2 (-0.04 - 0.04) = 0.752 (by hand)."""
    assert tasks.v2_33.compute() == pytest.approx(0.752)
    assert tasks.v2_33.check(0.75).ok and not tasks.v2_33.check(0.72).ok
    assert "V_2(3, 3) = 0.768 - 0.008 - 0.008 = 0.752" in capsys.readouterr().out
    assert not tasks.v2_33.check(None).attempted


def test_one_checker_name_per_exercise():
    """The notebook calls tasks.<name>.check(fn): the module attribute is the Exercise."""
    for name, ex in tasks.EXERCISES.items():
        assert getattr(tasks, name) is ex and ex.name == name
