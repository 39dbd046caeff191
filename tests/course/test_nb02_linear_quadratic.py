import numpy as np
import pytest
import scipy.linalg
from lq_reference import stacked_lq

from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import (
    finite_horizon_lq,
    horizon_stability,
    linear_feedback,
    lqr,
)

A = np.array([[1.0, 0.1], [0.5, 0.98]])
B = np.array([[0.0], [0.1]])
Q = np.diag([1.0, 0.2])
R = np.array([[0.3]])


def test_riccati_recursion_matches_the_stacked_least_squares_optimum():
    T, P = 6, np.eye(2) * 2.0
    x0 = np.array([0.7, -0.4])
    Ks, Ps = finite_horizon_lq(A, B, Q, R, T, P)
    Phi, Gamma, Qbar, Rbar = stacked_lq(A, B, Q, R, P, T)
    H = Gamma.T @ Qbar @ Gamma + Rbar
    U = -np.linalg.solve(H, Gamma.T @ Qbar @ Phi @ x0)
    X = Phi @ x0 + Gamma @ U
    cost = X @ Qbar @ X + U @ Rbar @ U
    assert np.isclose(x0 @ Ps[0] @ x0, cost, rtol=1e-10)
    x = x0
    for k in range(T):  # the time-varying feedback reproduces the open-loop optimum
        u = -Ks[k] @ x
        assert np.allclose(u, U[k], atol=1e-10)
        x = A @ x + B @ u
    assert Ps.shape == (T + 1, 2, 2) and np.allclose(Ps[T], P)


def test_lqr_solves_the_dare_and_agrees_with_python_control_and_the_long_recursion():
    import control

    K, P = lqr(A, B, Q, R)
    K_ctrl, P_ctrl, _ = control.dlqr(A, B, Q, R)
    assert np.allclose(P, P_ctrl, rtol=1e-9) and np.allclose(K, K_ctrl, rtol=1e-9)
    assert np.allclose(P, scipy.linalg.solve_discrete_are(A, B, Q, R), rtol=1e-9)
    residual = A.T @ P @ A - P - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A) + Q
    assert np.max(np.abs(residual)) < 1e-8
    Ks, Ps = finite_horizon_lq(A, B, Q, R, 400)
    assert np.allclose(Ps[0], P, rtol=1e-8) and np.allclose(Ks[0], K, rtol=1e-8)


def test_horizon_stability_scalar_closed_forms():
    a, b, r = 1.2, 1.0, 10.0
    rho = horizon_stability([[a]], [[b]], 1.0, r, [1, 2])
    # T=1 without terminal cost: u = 0, the open loop a; T=2: K0 = a b / (r + b^2)
    assert np.allclose(rho, [a, a - b * a * b / (r + b**2)])
    # with the DARE terminal cost every horizon gives the LQR loop
    K, P = lqr([[a]], [[b]], 1.0, r)
    rho_p = horizon_stability([[a]], [[b]], 1.0, r, [1, 3, 7], P=P)
    assert np.allclose(rho_p, abs(a - b * K[0, 0]))


def test_lqr_without_a_stabilising_solution_is_a_value_error():
    with pytest.raises(ValueError, match="no stabilising solution"):
        lqr([[2.0]], [[0.0]], 1.0, 1.0)  # unstable and uncontrollable


def test_linear_feedback_clips():
    law = linear_feedback([[2.0, 0.0]], u_bounds=(-1.0, 0.5))
    assert law(0, np.array([0.1, 3.0])).tolist() == [-0.2]
    assert law(0, np.array([-5.0, 0.0])).tolist() == [0.5]
    assert law(0, np.array([5.0, 0.0])).tolist() == [-1.0]
    assert linear_feedback([[2.0, 0.0]])(0, np.array([5.0, 0.0])).tolist() == [-10.0]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"R": [[0.0]]}, r"R must be positive definite \(eigenvalues in \(0, inf\)\)"),
        ({"R": [[-1.0]]}, "R must be positive definite"),
        ({"Q": -1.0}, r"Q must be positive semidefinite \(eigenvalues in \[0, inf\)\)"),
        ({"Q": [[1.0, 2.0], [0.0, 1.0]]}, "Q must be symmetric"),
        ({"B": [[1.0], [0.0], [0.0]]}, "B must have 2 rows"),
        ({"horizon": 0}, "horizon must be an integer >= 1"),
    ],
)
def test_bad_input_is_named(kwargs, match):
    args = {"A": A, "B": B, "Q": Q, "R": R, "horizon": 3} | kwargs
    with pytest.raises(ValueError, match=match):
        finite_horizon_lq(**args)


def test_infeasible_bounds_are_rejected():
    with pytest.raises(ValueError, match="u_bounds are infeasible: need low <= high"):
        linear_feedback([[1.0]], u_bounds=(1.0, -1.0))
    with pytest.raises(ValueError, match=r"u_bounds must be a pair \(low, high\)"):
        linear_feedback([[1.0]], u_bounds=1.0)
