import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.simulation import iterate_map
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import (
    horizon_stability,
    linear_feedback,
    lqr,
)
from nlctrl_helpers.course.nb02_optimisation_mpc.mpc import run_mpc, solve_time_study
from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem

A = np.array([[1.0, 0.1], [0.3, 1.0]])  # unstable
B = np.array([[0.0], [0.1]])
Q, R = np.eye(2), np.array([[0.5]])


def linear_plant():
    p, v, u = sp.symbols("p v u")
    rhs = sp.Matrix(A) * sp.Matrix([p, v]) + sp.Matrix(B) * u
    return SymbolicSystem([p, v], rhs, inputs=[u], kind="discrete")


def pendulum_setup():
    pend = inverted_pendulum()
    A_, B_ = pend.linearize([0.0, 0.0])
    return pend, A_, B_


def test_short_horizon_with_dare_terminal_cost_is_exactly_lqr():
    K, P = lqr(A, B, Q, R)
    x0 = np.array([1.0, -0.5])
    plant = linear_plant()
    ref = iterate_map(plant, x0, 25, u=linear_feedback(K))
    for T in (1, 3):
        res = run_mpc(FiniteHorizonProblem(plant, T, Q=Q, R=R, P=P), x0, 25)
        assert res.ok, res.message
        assert np.allclose(res.x, ref.x, atol=1e-5)
        assert np.allclose(res.u[0], ref["u"][:-1], atol=1e-4)


def test_long_horizon_without_terminal_cost_approaches_lqr():
    K, _ = lqr(A, B, Q, R)
    x0 = np.array([1.0, -0.5])
    res = run_mpc(FiniteHorizonProblem(linear_plant(), 60, Q=Q, R=R), x0, 10)
    ref = iterate_map(linear_plant(), x0, 10, u=linear_feedback(K))
    assert res.ok and np.allclose(res.x, ref.x, atol=1e-4)


def test_horizon_too_short_fails_and_the_linear_prediction_says_when():
    pend, A_, B_ = pendulum_setup()
    rho = horizon_stability(A_, B_, 1.0, 0.1, range(1, 15))
    t_min = int(np.argmax(rho < 1)) + 1
    assert rho[t_min - 2] > 1 > rho[t_min - 1]
    x0 = [0.1, 0.0]
    short = run_mpc(FiniteHorizonProblem(pend, t_min - 2, R=0.1, u_bounds=(-5, 5)), x0, 60)
    enough = run_mpc(FiniteHorizonProblem(pend, t_min + 2, R=0.1, u_bounds=(-5, 5)), x0, 60)
    assert short.ok and enough.ok  # every solve succeeded: the failure is the design's
    assert np.max(np.abs(short.x[0])) > 1.0  # the pendulum falls over
    assert np.max(np.abs(enough.x[:, -1])) < 1e-3
    _, P = lqr(A_, B_, 1.0, 0.1)
    fixed = run_mpc(FiniteHorizonProblem(pend, t_min - 2, R=0.1, P=P, u_bounds=(-5, 5)), x0, 60)
    assert fixed.ok and np.max(np.abs(fixed.x[:, -1])) < 1e-3


def test_constraints_hold_where_lqr_violates_them():
    pend, A_, B_ = pendulum_setup()
    K, _ = lqr(A_, B_, 1.0, 0.1)
    x0 = np.array([0.4, 0.0])
    lqr_run = iterate_map(pend, x0, 50, u=linear_feedback(K))
    sat_run = iterate_map(pend, x0, 50, u=linear_feedback(K, (-5, 5)))
    assert np.nanmax(np.abs(lqr_run["u"])) > 5.5  # LQR asks for more than the actuator has
    assert np.min(sat_run.x[1]) < -0.4  # saturated LQR overshoots the rate bound
    prob = FiniteHorizonProblem(
        pend, 12, Q=1.0, R=0.1, u_bounds=(-5, 5), x_bounds=([-np.inf, -0.3], [np.inf, 0.3])
    )
    guess = prob.guess_from_feedback(x0, linear_feedback(K, (-5, 5)))
    res = run_mpc(prob, x0, 50, initial_guess=guess)
    assert res.ok, res.message
    assert res.max_violation < 1e-6
    assert np.all(np.abs(res.u) <= 5 + 1e-9) and np.all(np.abs(res.x[1]) <= 0.3 + 1e-6)
    assert np.max(np.abs(res.x[:, -1])) < 1e-2


def test_replanning_rejects_model_mismatch_and_a_push():
    pend, A_, B_ = pendulum_setup()
    prob = FiniteHorizonProblem(pend, 12, R=0.1, u_bounds=(-5, 5))
    push = np.zeros((2, 60))
    push[1, 20] = 0.5  # a kick on the rate at step 20
    res = run_mpc(prob, [0.2, 0.0], 60, plant_params={"a": 12.0, "c": 0.3}, disturbance=push)
    assert res.ok and np.max(np.abs(res.x[:, 20:25])) > 0.02
    assert np.max(np.abs(res.x[:, -1])) < 1e-2
    calls = run_mpc(prob, [0.2, 0.0], 5, disturbance=lambda k: np.array([0.0, 0.01 * k]))
    assert calls.ok


def test_warm_start_begins_next_to_the_answer():
    # Why warm starts save work, as a fact about the problem rather than an iteration count
    # (those change with the scipy release and the BLAS kernel): by Bellman's principle the
    # tail of the optimal plan is nearly optimal one step later, a zero plan is not.
    pend, _, _ = pendulum_setup()
    prob = FiniteHorizonProblem(pend, 15, R=0.1, u_bounds=(-5, 5))
    x0 = np.array([0.2, 0.0])
    first = prob.solve(x0)
    x1 = prob.rollout(x0, first.u)[:, 1]
    shifted = np.hstack([first.u[:, 1:], first.u[:, -1:]])  # run_mpc's warm start
    best = prob.solve(x1, shifted)
    gap_warm = prob.cost(x1, shifted) - best.cost
    gap_cold = prob.cost(x1, np.zeros_like(shifted)) - best.cost
    assert first.ok and best.ok
    assert -1e-9 <= gap_warm < 0.01 * gap_cold
    # and warm and cold MPC give the same closed loop
    warm = run_mpc(prob, x0, 30)
    cold = run_mpc(prob, x0, 30, warm_start=False)
    assert warm.ok and cold.ok and np.allclose(warm.x, cold.x, atol=1e-4)


def test_failures_are_reported_not_hidden():
    pend, _, _ = pendulum_setup()
    # 1 N m cannot hold the pendulum at 0.4 rad: the rate bound becomes infeasible
    prob = FiniteHorizonProblem(
        pend, 8, u_bounds=(-1, 1), x_bounds=([-np.inf, -0.5], [np.inf, 0.5])
    )
    res = run_mpc(prob, [0.4, 0.0], 15)
    assert res.status == "failed" and "infeasible" in res.message and not res.ok
    assert res.max_violation > 0.1 and "infeasible" in res.step_status
    x, u = sp.symbols("x u")
    wild = SymbolicSystem([x], [3 * x + u], inputs=[u], kind="discrete")
    res = run_mpc(FiniteHorizonProblem(wild, 2, u_bounds=(-0.1, 0.1)), [1.0], 50, escape_norm=100)
    assert res.status == "escaped" and res.x.shape[1] < 51


def test_progress_reaches_one_and_predictions_are_kept():
    pend, _, _ = pendulum_setup()
    seen = []
    res = run_mpc(FiniteHorizonProblem(pend, 5), [0.1, 0.0], 4, progress=seen.append,
                  keep_predictions=True)  # fmt: skip
    assert seen == [0.25, 0.5, 0.75, 1.0]
    assert len(res.predictions) == 4 and res.predictions[0].shape == (2, 6)
    assert np.allclose(res.predictions[0][:, 0], [0.1, 0.0])
    assert np.allclose(res.t, [0.0, 0.1, 0.2, 0.3, 0.4])


def test_bad_arguments():
    prob = FiniteHorizonProblem(inverted_pendulum(), 3)
    with pytest.raises(ValueError, match="n_steps must be an integer >= 1"):
        run_mpc(prob, [0.1, 0.0], 0)
    with pytest.raises(ValueError, match=r"disturbance must be .* shape \(2, 5\)"):
        run_mpc(prob, [0.1, 0.0], 5, disturbance=np.zeros((2, 4)))
    x, u = sp.symbols("x u")
    with pytest.raises(ValueError, match="plant must have 2 states and 1 inputs"):
        run_mpc(prob, [0.1, 0.0], 5, plant=SymbolicSystem([x], [u], inputs=[u], kind="discrete"))
    with pytest.raises(ValueError, match="problem must be a FiniteHorizonProblem"):
        run_mpc("nope", [0.1, 0.0], 5)


def test_solve_time_study_rows():
    rows = solve_time_study([3, 6], [1, 2], n_steps=2)
    assert [(r["horizon"], r["n_states"]) for r in rows] == [(3, 2), (6, 2), (3, 4), (6, 4)]
    assert all(r["all_ok"] and r["n_decisions"] == r["horizon"] for r in rows)
    assert all(r["max_ms"] >= r["median_ms"] > 0 for r in rows)
    with pytest.raises(ValueError, match="at least one value"):
        solve_time_study([], [1])


def test_solve_time_study_forwards_the_warm_start_choice(monkeypatch):
    from nlctrl_helpers.course.nb02_optimisation_mpc import mpc

    seen = []
    real = mpc.run_mpc

    def spy(*args, warm_start=True, **kwargs):
        seen.append(warm_start)
        return real(*args, warm_start=warm_start, **kwargs)

    monkeypatch.setattr(mpc, "run_mpc", spy)
    rows = solve_time_study([3], [1], n_steps=2, warm_start=False)
    assert seen == [False] and rows[0]["all_ok"]
    solve_time_study([3], [1], n_steps=2)
    assert seen == [False, True]
