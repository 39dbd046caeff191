import numpy as np
import pytest
import sympy as sp
from lq_reference import stacked_lq
from scipy.optimize import lsq_linear

from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import finite_horizon_lq
from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import (
    FiniteHorizonProblem,
    kkt_residual,
    verify_optimality,
)

A = np.array([[1.0, 0.1], [-0.2, 0.95]])
B = np.array([[0.005], [0.1]])
Q = np.diag([1.0, 0.5])
R = np.array([[0.2]])
X0 = np.array([1.0, -0.5])


def linear_plant():
    p, v, u = sp.symbols("p v u")
    rhs = sp.Matrix(A) * sp.Matrix([p, v]) + sp.Matrix(B) * u
    return SymbolicSystem([p, v], rhs, inputs=[u], kind="discrete", name="linear")


def stacked(T, P):
    return stacked_lq(A, B, Q, R, P, T)


def test_unconstrained_linear_quadratic_optimum_matches_riccati():
    T, P = 12, np.diag([3.0, 1.0])
    prob = FiniteHorizonProblem(linear_plant(), T, Q=Q, R=R, P=P)
    res = prob.solve(X0)
    assert res.ok, res.message
    Ks, Ps = finite_horizon_lq(A, B, Q, R, T, P)
    assert np.isclose(res.cost, X0 @ Ps[0] @ X0, rtol=1e-7)
    x = X0
    for k in range(T):
        u = -Ks[k] @ x
        assert np.allclose(res.u[:, k], u, atol=1e-5)
        x = A @ x + B @ u
    assert np.allclose(res.x[:, -1], x, atol=1e-5)


def test_input_bounded_linear_problem_matches_bounded_least_squares():
    # with box bounds on u the LQ problem is a bounded linear least-squares problem
    T, P, umax = 10, np.eye(2), 0.8
    prob = FiniteHorizonProblem(linear_plant(), T, Q=Q, R=R, P=P, u_bounds=(-umax, umax))
    res = prob.solve(X0)
    Phi, Gamma, Qbar, Rbar = stacked(T, P)
    Lq, Lr = np.linalg.cholesky(Qbar).T, np.linalg.cholesky(Rbar).T
    M = np.vstack([Lq @ Gamma, Lr])
    c = np.concatenate([-Lq @ Phi @ X0, np.zeros(T)])
    ref = lsq_linear(M, c, bounds=(-umax, umax), tol=1e-12)
    assert res.ok and np.any(np.isclose(np.abs(res.u), umax))  # a bound is active
    assert np.allclose(res.u.ravel(), ref.x, atol=1e-5)
    report = verify_optimality(prob, X0, res.u)
    assert report.passed, report.message
    residual, mu = kkt_residual(prob, X0, res.u)
    assert residual < 1e-5 and mu.size >= 1 and np.all(mu >= 0)


def test_gradient_matches_central_differences_on_the_pendulum():
    prob = FiniteHorizonProblem(inverted_pendulum(), 8, Q=[1, 0.1], R=0.1, P=np.eye(2))
    x0 = np.array([0.3, 0.1])
    U = np.random.default_rng(1).normal(size=(1, 8))
    g = prob.gradient(x0, U)
    fd = np.zeros_like(U)
    for k in range(8):
        E = np.zeros_like(U)
        E[0, k] = 1e-6
        fd[0, k] = (prob.cost(x0, U + E) - prob.cost(x0, U - E)) / 2e-6
    assert np.allclose(g, fd, rtol=1e-6, atol=1e-7)


def test_state_constraint_jacobian_matches_central_differences():
    prob = FiniteHorizonProblem(inverted_pendulum(), 6, x_bounds=([-2.0, -1.0], [2.0, 1.0]))
    x0 = np.array([0.4, 0.0])
    U = np.random.default_rng(0).normal(size=(1, 6))
    X, As, Bs = prob._roll(x0, U, jac=True)
    c, jac = prob._state_constraints(X, As, Bs)
    assert c.shape == (24,) and jac.shape == (24, 6)
    fd = np.zeros_like(jac)
    for i in range(6):
        E = np.zeros_like(U)
        E[0, i] = 1e-6
        cp = prob._state_constraints(prob.rollout(x0, U + E))[0]
        cm = prob._state_constraints(prob.rollout(x0, U - E))[0]
        fd[:, i] = (cp - cm) / 2e-6
    assert np.allclose(jac, fd, atol=1e-7)


def test_pendulum_with_input_and_rate_bounds_is_feasible_and_verified():
    prob = FiniteHorizonProblem(
        inverted_pendulum(),
        15,
        Q=1.0,
        R=0.1,
        u_bounds=(-5, 5),
        x_bounds=([-np.inf, -0.3], [np.inf, 0.3]),
    )
    x0 = np.array([0.4, 0.0])
    from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import linear_feedback, lqr

    K, _ = lqr(*inverted_pendulum().linearize([0, 0]), 1.0, 0.1)
    res = prob.solve(x0, prob.guess_from_feedback(x0, linear_feedback(K, (-5, 5))))
    assert res.ok, res.message
    assert np.all(np.abs(res.u) <= 5 + 1e-9)
    assert np.all(np.abs(res.x[1, 1:]) <= 0.3 + 1e-6)
    assert np.isclose(res.x[1].min(), -0.3, atol=1e-6)  # the rate bound is active
    report = verify_optimality(prob, x0, res.u)
    assert report.passed, report.message
    # the solver's own multipliers of the active rate bounds are non-negative
    # (SLSQP reports them from scipy 1.15 on; older scipy gives none)
    if res.multipliers.size:
        assert res.multipliers.min() > -1e-8


def test_verify_optimality_rejects_a_suboptimal_sequence():
    prob = FiniteHorizonProblem(inverted_pendulum(), 10, u_bounds=(-2, 2))
    res = prob.solve([0.3, 0.0])
    bad = verify_optimality(prob, [0.3, 0.0], 0.8 * res.u)
    assert not bad.passed and bad.min_cost_increase < 0 and bad.kkt_residual > 1e-3
    assert "a lower cost exists" in bad.message


def test_notes_alignment_leaves_the_applied_input_unweighted():
    # x+ = a x + b u, g = x^2 + r u^2: the printed 2.2 cost is minimised by the dead-beat
    # input u_0 = -a x0 / b whatever r; the standard cost gives the Riccati gain.
    x, u = sp.symbols("x u")
    a, b = 1.2, 0.5
    plant = SymbolicSystem([x], [a * x + b * u], inputs=[u], kind="discrete")
    for r in (0.1, 1.0, 10.0):
        notes = FiniteHorizonProblem(plant, 4, Q=1.0, R=r, cost_alignment="notes-2.2")
        res = notes.solve([1.0])
        assert res.ok and np.isclose(res.u[0, 0], -a / b, atol=1e-5)
        std = FiniteHorizonProblem(plant, 4, Q=1.0, R=r).solve([1.0])
        Ks, _ = finite_horizon_lq([[a]], [[b]], 1.0, r, 4)
        assert np.isclose(std.u[0, 0], -Ks[0, 0, 0], atol=1e-5)


def test_notes_alignment_cost_is_the_printed_sum():
    prob = FiniteHorizonProblem(inverted_pendulum(), 3, Q=2.0, R=0.5, cost_alignment="notes-2.2")
    x0, U = np.array([0.2, -0.1]), np.array([[0.3, -0.2, 0.1]])
    X = prob.rollout(x0, U)
    # sum_{l=1}^{T} g(x_l, u_l), with u_T = 0 (its optimum: it moves no costed state)
    printed = sum(2.0 * X[:, ell] @ X[:, ell] for ell in (1, 2, 3)) + 0.5 * (0.2**2 + 0.1**2)
    assert np.isclose(prob.cost(x0, U), printed)


def test_statuses_infeasible_max_iter_budget_error():
    x, u = sp.symbols("x u")
    plant = SymbolicSystem([x], [x + u], inputs=[u], kind="discrete")
    infeasible = FiniteHorizonProblem(plant, 2, u_bounds=(-0.1, 0.1), x_bounds=(2.0, 3.0))
    res = infeasible.solve([0.0])
    assert res.status == "infeasible" and res.max_violation > 1.0 and not res.ok
    pend = FiniteHorizonProblem(inverted_pendulum(), 20, u_bounds=(-5, 5))
    assert pend.solve([0.3, 0.0], max_iter=1).status == "max_iter"
    assert pend.solve([0.3, 0.0], max_wall=1e-9).status == "budget"
    blow = SymbolicSystem([x], [x**3 + u], inputs=[u], kind="discrete")
    res = FiniteHorizonProblem(blow, 12).solve([10.0])
    assert res.status == "error" and "rollout" in res.message


def test_replace_and_repr():
    prob = FiniteHorizonProblem(inverted_pendulum(), 5, R=0.5)
    longer = prob.replace(horizon=9)
    assert longer.horizon == 9 and np.allclose(longer.R, 0.5)
    assert "T=9" in repr(longer)
    with pytest.raises(ValueError, match="unknown argument"):
        prob.replace(horizn=3)


def test_times_use_the_sampling_period():
    res = FiniteHorizonProblem(inverted_pendulum(dt=0.05), 4).solve([0.1, 0.0])
    assert np.allclose(res.t, [0.0, 0.05, 0.1, 0.15, 0.2])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"horizon": 0}, "horizon must be an integer >= 1, got 0"),
        ({"R": -1.0}, "R must be positive definite"),
        ({"Q": [1.0, -1.0]}, "Q must be positive semidefinite"),
        ({"u_bounds": (1.0, -1.0)}, "u_bounds are infeasible"),
        ({"x_bounds": ([0, 0], [1])}, "x_bounds high must be a number or 2 numbers"),
        ({"cost_alignment": "shifted"}, "cost_alignment must be one of"),
        ({"params": {"a": float("inf")}}, "a must be finite"),
    ],
)
def test_bad_problem_arguments(kwargs, match):
    args = {"horizon": 5} | kwargs
    with pytest.raises(ValueError, match=match):
        FiniteHorizonProblem(inverted_pendulum(), **args)


def test_bad_system_and_shapes():
    x, u = sp.symbols("x u")
    with pytest.raises(ValueError, match="must be discrete-time"):
        FiniteHorizonProblem(SymbolicSystem([x], [u], inputs=[u]), 3)
    with pytest.raises(ValueError, match="at least one input"):
        FiniteHorizonProblem(
            SymbolicSystem([x], [x], kind="discrete", params=[Parameter("c", 1, 0, 2)]), 3
        )
    prob = FiniteHorizonProblem(inverted_pendulum(), 3)
    with pytest.raises(ValueError, match=r"x0 must have shape \(2,\)"):
        prob.solve([0.1])
    with pytest.raises(ValueError, match=r"U0 must have shape \(1, 3\)"):
        prob.solve([0.1, 0.0], np.zeros((1, 4)))
    with pytest.raises(ValueError, match="max_iter must be an integer >= 1"):
        prob.solve([0.1, 0.0], max_iter=0)


def test_cold_start_status_tells_the_truth_whatever_slsqp_does():
    # Notebook 02's pitfall. From u = 0 the pendulum rollout is far outside the feasible set
    # (a fact about the model); whether SLSQP then recovers depends on the BLAS kernel (it
    # converges with OpenBLAS's SkylakeX kernel and stops infeasible with Haswell's), so the
    # only thing to assert is that the status describes the plan it comes with.
    pend = inverted_pendulum()
    ocp = FiniteHorizonProblem(
        pend, 25, Q=np.eye(2), R=0.1, u_bounds=(-5, 5), x_bounds=([-np.inf, -0.3], [np.inf, 0.3])
    )
    x0, zero = np.array([0.4, 0.0]), np.zeros((1, 25))
    assert ocp.constraint_violation(x0, zero) > 5 * 0.3
    cold = ocp.solve(x0, zero)
    assert np.isclose(cold.max_violation, ocp.constraint_violation(x0, cold.u), atol=1e-12)
    assert np.isclose(cold.cost, ocp.cost(x0, cold.u))
    if cold.ok:
        assert cold.max_violation <= 1e-6 and verify_optimality(ocp, x0, cold.u).passed
    else:
        assert cold.status in ("infeasible", "max_iter", "failed") and cold.message
        if cold.status == "infeasible":
            assert cold.max_violation > 1e-6 and not verify_optimality(ocp, x0, cold.u).passed


def test_from_sympy_reads_weights_and_bounds_off_the_formulas():
    pend = inverted_pendulum()
    theta, omega = pend.states
    (u,) = pend.inputs
    prob = FiniteHorizonProblem.from_sympy(
        pend,
        8,
        2 * theta**2 + theta * omega + omega**2 / 2 + 3 * u**2,
        theta**2 + 4 * omega**2,
        [sp.Abs(u) <= 2, omega <= 0.5, omega >= -0.7, omega <= 0.4, sp.Abs(omega) <= 0.6],
    )
    assert np.array_equal(prob.Q, [[2.0, 0.5], [0.5, 0.5]]) and np.array_equal(prob.R, [[3.0]])
    assert np.array_equal(prob.P, np.diag([1.0, 4.0]))
    assert np.array_equal(prob.u_bounds, ([-2.0], [2.0]))
    assert np.array_equal(prob.x_bounds, ([-np.inf, -0.6], [np.inf, 0.4]))  # tightest per side
    same = FiniteHorizonProblem(
        pend, 8, Q=prob.Q, R=prob.R, P=prob.P, u_bounds=(-2, 2), x_bounds=prob.x_bounds
    )
    x0 = [0.3, 0.0]
    assert np.array_equal(prob.solve(x0).u, same.solve(x0).u)
    none = FiniteHorizonProblem.from_sympy(pend, 8, theta**2 + u**2)
    assert not none.P.any() and np.all(np.isinf(none.u_bounds)) and np.all(np.isinf(none.x_bounds))


def test_from_sympy_rejects_what_is_not_a_quadratic_problem():
    pend = inverted_pendulum()
    theta, omega = pend.states
    (u,) = pend.inputs
    a = pend.params[0].symbol
    good = theta**2 + u**2
    cases = [
        (dict(running_cost=good + theta), "running_cost must be a quadratic form"),
        (dict(running_cost=good + 1), "running_cost must be a quadratic form"),
        (dict(running_cost=sp.cos(theta) + u**2), "running_cost must be a quadratic form"),
        (dict(running_cost=good + theta * u), "no x'Su cross terms"),
        (dict(running_cost=a * theta**2 + u**2), r"running_cost may use only .*\['a'\]"),
        (dict(running_cost="not a cost"), "running_cost must be a sympy expression"),
        (dict(running_cost=good, terminal_cost=u**2), r"terminal_cost may use only .*\['u'\]"),
        (dict(running_cost=good, constraints=[u < 1]), r"constraints\[0\] must be a relation"),
        (dict(running_cost=good, constraints=[theta + omega <= 1]), r"constraints\[0\] must bound"),
        (dict(running_cost=good, constraints=[u <= a]), r"constraints\[0\] must bound"),
        (dict(running_cost=good, constraints=[u >= 1, u <= 0.5]), "no feasible value of u: 1 <="),
        (
            dict(running_cost=good, constraints=[sp.Abs(u) <= -1]),
            r"constraints\[0\] is already False",
        ),
        (dict(running_cost=-(theta**2) + u**2), "Q"),  # not positive semidefinite
    ]
    for kwargs, match in cases:
        with pytest.raises(ValueError, match=match):
            FiniteHorizonProblem.from_sympy(pend, 5, **kwargs)
