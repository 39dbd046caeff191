import numpy as np
import pytest

from nlctrl_helpers.course.nb02_optimisation_mpc import exercises as nb02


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
    a, b, r = 1.2, 1.0, 20.0
    assert nb02.check_closed_loop_factor(a - b * a * b / (r + b**2)).passed
    wrong = nb02.check_closed_loop_factor(0.0)
    assert not wrong.passed and "dead-beat" in wrong.hint
    assert "open loop" in nb02.check_closed_loop_factor(1.2).hint


def test_scalar_lqr_gain_matches_python_control_and_gives_the_lqr_hint():
    from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import lqr

    for a, b, q, r in [(1.2, 1.0, 1.0, 10.0), (0.5, 2.0, 3.0, 0.1), (2.0, 0.5, 1.0, 1.0)]:
        k_lqr, _ = lqr([[a]], [[b]], q, r)
        assert np.isclose(nb02._scalar_lqr_gain(a, b, q, r), k_lqr[0, 0], rtol=1e-10)
    k = nb02._scalar_lqr_gain(1.2, 1.0, 1.0, 20.0)
    assert "infinite-horizon LQR" in nb02.check_closed_loop_factor(1.2 - k).hint


def test_min_horizon_for_r_1_and_neighbours_get_hints():
    # independent: the closed loop A - B K0(T) of the Riccati recursion, written out here
    A = np.array([[1.0, 0.1], [1.0, 0.99]])
    B = np.array([[0.0], [0.1]])
    radii = []
    for T in range(1, 31):
        P = np.zeros((2, 2))
        for _ in range(T):
            K = np.linalg.solve(1.0 + B.T @ P @ B, B.T @ P @ A)
            P = np.eye(2) + A.T @ P @ (A - B @ K)
        radii.append(np.max(np.abs(np.linalg.eigvals(A - B @ K))))
    t_min = 1 + int(np.argmax(np.array(radii) < 1))
    assert t_min == 11 and nb02.MIN_HORIZON_R == 1.0
    assert nb02.check_min_horizon(t_min).passed
    assert "still above 1" in nb02.check_min_horizon(t_min - 1).hint
    assert "shorter" in nb02.check_min_horizon(t_min + 1).hint
    assert not nb02.check_min_horizon(7).passed  # the answer for R = 0.1, shown in the notebook
    assert not nb02.check_min_horizon(t_min + 0.5).passed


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
        assert "1.1428" not in text and "8/7" not in text
    assert "11" not in str(nb02.check_min_horizon(3))
    factor = 1.2 - 1.2 / 21
    assert np.isclose(factor, 8 / 7)
