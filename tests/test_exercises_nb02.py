import numpy as np
import pytest

from nlctrl_helpers.exercises import nb02


def right_cost(x0, U):
    prob = nb02.horizon_cost_problem()
    X = prob.rollout(x0, U)
    return sum(X[:, k] @ prob.Q @ X[:, k] + U[:, k] @ prob.R @ U[:, k] for k in range(5))


def printed_cost(x0, U):
    prob = nb02.horizon_cost_problem()
    X = prob.rollout(x0, U)
    states = sum(X[:, k] @ prob.Q @ X[:, k] for k in range(1, 6))
    return states + sum(U[:, k] @ prob.R @ U[:, k] for k in range(1, 5))


@pytest.mark.parametrize(
    "check",
    [
        nb02.check_closed_loop_factor,
        nb02.check_min_horizon,
        nb02.check_horizon_cost,
        nb02.check_printed_cost_effect,
    ],
)
def test_placeholder_is_not_answered_and_does_not_fail(check):
    result = check(...)
    assert not result.passed and not result.answered


def test_closed_loop_factor_by_hand():
    # x0^2 + r u0^2 + (a x0 + b u0)^2 (+ r u1^2, u1 = 0): u0 = -a b x0 / (r + b^2)
    a, b, r = 1.2, 1.0, 10.0
    assert nb02.check_closed_loop_factor(a - b * a * b / (r + b**2)).passed
    wrong = nb02.check_closed_loop_factor(0.0)
    assert not wrong.passed and "dead-beat" in wrong.hint
    assert "open loop" in nb02.check_closed_loop_factor(1.2).hint


def test_min_horizon_is_seven_and_neighbours_get_hints():
    assert nb02.check_min_horizon(7).passed
    assert "still above 1" in nb02.check_min_horizon(6).hint
    assert "shorter" in nb02.check_min_horizon(8).hint
    assert not nb02.check_min_horizon(7.5).passed


def test_cost_function_check_and_the_printed_alignment_hint():
    assert nb02.check_horizon_cost(right_cost).passed
    result = nb02.check_horizon_cost(printed_cost)
    assert not result.passed and "notes 2.2" in result.hint


def test_concept_question():
    assert nb02.check_printed_cost_effect(nb02.PRINTED_COST_OPTIONS[2]).passed
    assert nb02.check_printed_cost_effect("c").passed
    assert not nb02.check_printed_cost_effect("a").passed


def test_answers_are_never_shown():
    texts = [
        str(nb02.check_closed_loop_factor(1.0)),
        repr(nb02._factor_check()),
        str(nb02.check_min_horizon(3)),
        repr(nb02._horizon_check()),
    ]
    for text in texts:
        assert "1.0909" not in text and "12/11" not in text
    assert "7" not in str(nb02.check_min_horizon(3)).replace("1.7", "")
    factor = 1.2 - 1.2 / 11
    assert np.isclose(factor, 12 / 11)
