import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.lyapunov import lie_derivative
from nlctrl_helpers.course.nb04_lyapunov import exercises as nb04
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import reversed_van_der_pol

x1, x2 = sp.symbols("x1 x2", real=True)


def test_right_answers_pass_computed_independently():
    vdot = lie_derivative(x1**2 + x2**2, ([-x1 + x2, -x1 - x2**3], [x1, x2]))
    assert nb04.check_vdot(vdot).passed
    P = scipy.linalg.solve_continuous_lyapunov(nb04.EXERCISE_A.T, -np.eye(2))
    assert nb04.check_lyapunov_P(P).passed
    J = reversed_van_der_pol().jacobians()[0].subs({x1: 0, x2: 0})
    assert nb04.check_jacobian(J).passed
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    assert nb04.check_first_step(np.linalg.norm(A @ [0.0, 1.0])).passed
    assert nb04.check_class("class K but not K-infinity").passed
    assert nb04.check_stability_type("asymptotically stable but not exponentially stable").passed


def test_wrong_answers_fail_with_hints_that_do_not_reveal():
    res = nb04.check_vdot(-2 * x1**2 - 2 * x2**2)
    assert not res.passed and res.hint
    res = nb04.check_first_step(0.5)
    assert not res.passed and "lambda_A" in res.hint and "4.03" not in str(res)
    res = nb04.check_lyapunov_P([[1.0, -0.5], [-0.5, 0.5]])
    assert not res.passed and "A'P + PA" in res.hint and "1.25" not in str(res)
    assert not nb04.check_class("class K-infinity").passed
    assert not nb04.check_stability_type("exponentially stable").passed


def test_placeholder_is_not_answered_and_does_not_fail_loudly():
    for check in (nb04.check_vdot, nb04.check_lyapunov_P, nb04.check_jacobian, nb04.check_class):
        res = check(...)
        assert not res.answered and not res.passed
