import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.lyapunov import lie_derivative
from nlctrl_helpers.course.nb04_lyapunov import exercises as nb04
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import damped_pendulum

x1, x2 = sp.symbols("x1 x2", real=True)


def test_right_answers_pass_computed_independently():
    vdot = lie_derivative(x1**2 + x2**2, ([-x1 + x2, -x1 - x2**3], [x1, x2]))
    assert nb04.check_vdot(vdot).passed
    P = scipy.linalg.solve_continuous_lyapunov(nb04.EXERCISE_A.T, -np.eye(2))
    assert nb04.check_lyapunov_P(P).passed
    J = damped_pendulum().jacobians()[0].subs({x1: sp.pi, x2: 0})
    assert nb04.check_jacobian(J).passed
    A = np.array([[0.5, 3.0], [0.0, 0.5]])
    assert nb04.check_first_step(np.hypot(3.0, 0.5)).passed
    assert np.allclose(nb04.STEP_A, A)
    assert nb04.check_class("class K-infinity").passed  # ln(1 + r) is unbounded
    assert nb04.check_stability_type("exponentially stable").passed  # x' = -x - x^3


def test_wrong_answers_fail_with_hints_that_do_not_reveal():
    res = nb04.check_vdot(-2 * x1**2 - 2 * x2**2)
    assert not res.passed and res.hint
    res = nb04.check_first_step(0.5)
    assert not res.passed and "lambda_A" in res.hint and "3.04" not in str(res)
    res = nb04.check_first_step(np.hypot(4.0, 0.5))  # the notebook's A_nn, not STEP_A
    assert not res.passed
    a, b = sp.symbols("a b", positive=True)
    res = nb04.check_jacobian(sp.Matrix([[0, 1], [-a, -b]]))  # at the hanging position
    assert not res.passed and "cos(x1) = -1" in res.hint
    res = nb04.check_lyapunov_P([[1.0, -0.5], [-0.5, 0.5]])
    assert not res.passed and "A'P + PA" in res.hint and "1.25" not in str(res)
    res = nb04.check_class("class K but not K-infinity")
    assert not res.passed and "bounded" in res.hint
    res = nb04.check_stability_type("asymptotically stable but not exponentially stable")
    assert not res.passed and "-2 V" in res.hint


def test_placeholder_is_not_answered_and_does_not_fail_loudly():
    for check in (nb04.check_vdot, nb04.check_lyapunov_P, nb04.check_jacobian, nb04.check_class):
        res = check(...)
        assert not res.answered and not res.passed
