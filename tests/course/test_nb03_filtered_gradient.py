"""Filtered gradient and least-squares adaptation (notes 3.3.2)."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.lyapunov import lie_derivative
from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.course.nb03_adaptive.filtered_gradient import (
    filtered_gradient_system,
    filtered_parametrisation,
    initial_state,
)


def test_parametrisation_identity():
    d = filtered_parametrisation()
    assert sp.simplify(d["model"] - d["Y"]) == 0


def test_laws_are_the_negative_gradient_of_half_eps_squared():
    sys_ = filtered_gradient_system("sine", "gradient")
    eps = sys_.outputs["eps"]
    th1, th2 = sp.symbols("theta1 theta2", real=True)
    g = sp.Symbol("gamma", real=True)
    J = eps**2 / 2
    names = sys_.state_names
    assert sp.expand(sys_.rhs[names.index("theta1")] + g * sp.diff(J, th1)) == 0
    assert sp.expand(sys_.rhs[names.index("theta2")] + g * sp.diff(J, th2)) == 0


def test_estimator_lyapunov_function_with_exact_parametrisation():
    # With eps = -(theta - theta*)' phi (filters matched), W = |theta~|^2/(2 gamma) has
    # Wdot = -eps^2 <= 0 whatever the input: the estimator itself cannot go unstable.
    zd, z, g = sp.symbols("zd z gamma", real=True)
    t1, t2, s1, s2 = sp.symbols("theta1 theta2 theta1s theta2s", real=True)
    phi = sp.Matrix([-zd, -z])
    eps = -((t1 - s1) * phi[0] + (t2 - s2) * phi[1])
    W = ((t1 - s1) ** 2 + (t2 - s2) ** 2) / (2 * g)
    wdot = lie_derivative(W, ([g * eps * phi[0], g * eps * phi[1]], [t1, t2]))
    assert sp.expand(wdot + eps**2) == 0


@pytest.mark.parametrize("law", ["gradient", "least_squares"])
def test_convergence_with_a_sine_not_with_a_step(law):
    sine = filtered_gradient_system("sine", law)
    step = filtered_gradient_system("step", law)
    p = {"gamma": 10.0}
    tr = simulate(sine, initial_state(sine, p0=50.0), 100.0, p)
    tr_step = simulate(step, initial_state(step, p0=50.0), 100.0, p)
    assert tr.ok and tr_step.ok
    tol = 1e-4 if law == "gradient" else 2e-2
    assert abs(tr["theta1"][-1] + 1) < tol and abs(tr["theta2"][-1] - 1) < tol
    # step: the tracking error still goes to zero, theta1 does not reach -1
    assert abs(tr_step["e"][-1]) < 1e-2
    assert abs(tr_step["theta1"][-1] + 1) > 0.1


def test_least_squares_covariance_stays_symmetric_positive_definite():
    sys_ = filtered_gradient_system("sine", "least_squares")
    tr = simulate(sys_, initial_state(sys_, p0=10.0), 40.0, {"beta": 0.1})
    P11, P12, P22 = tr["P11"], tr["P12"], tr["P22"]
    assert np.all(P11 > 0) and np.all(P11 * P22 - P12**2 > 0)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="law must be one of"):
        filtered_gradient_system("sine", "newton")
    with pytest.raises(ValueError, match="p0 must be in"):
        initial_state(filtered_gradient_system("sine", "least_squares"), p0=0)
