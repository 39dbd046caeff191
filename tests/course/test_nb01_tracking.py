import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from nlctrl_helpers.course.nb01_beyond_nominal.tracking import (
    curve_reference,
    error_dynamics,
    feedforward_inputs,
    planar_vehicle,
    track_reference,
    trim_gain,
)


@pytest.mark.parametrize("n, m", [(1, 1), (2, 1), (3, 2)])
def test_error_dynamics_of_the_notes_hold_for_general_matrices(n, m):
    e = error_dynamics(n, m)
    exact = {wi: 0 for wi in e["w"]}
    # notes' case: feasible reference (w = 0) gives dx(k+1) = A dx + B u_fb
    assert sp.simplify((e["dx_next"] - e["claimed"]).subs(exact)) == sp.zeros(n, 1)
    assert sp.simplify((e["claimed"] - (e["A"] * e["dx"] + e["B"] * e["u_fb"])).subs(exact)) == (
        sp.zeros(n, 1)
    )
    # with a residual the error is forced by -w
    assert sp.simplify(e["dx_next"] - e["claimed"]) == sp.zeros(n, 1)


def test_planar_vehicle_matches_numerical_integration():
    A, B = planar_vehicle(period=0.2, mass=2.0, drag=0.5)
    x0, F = np.array([1.0, -0.5, 0.3, 2.0]), np.array([0.7, -1.1])

    def rhs(_, x):
        return [x[1], (-0.5 * x[1] + F[0]) / 2.0, x[3], (-0.5 * x[3] + F[1]) / 2.0]

    sol = solve_ivp(rhs, (0, 0.2), x0, rtol=1e-12, atol=1e-12)
    assert np.allclose(A @ x0 + B @ F, sol.y[:, -1], atol=1e-10)


def test_curve_velocities_are_derivatives_of_positions():
    r = curve_reference(0.001, 5000, size=3.0, lap_time=10.0)
    for p_row, v_row in ((0, 1), (2, 3)):
        fd = np.gradient(r[p_row], 0.001)
        assert np.allclose(fd[1:-1], r[v_row, 1:-1], atol=1e-4)


def test_feasible_reference_gives_exact_feedforward():
    A, B = planar_vehicle()
    rng = np.random.default_rng(1)
    u = rng.standard_normal((2, 50))
    r = np.zeros((4, 51))
    for k in range(50):
        r[:, k + 1] = A @ r[:, k] + B @ u[:, k]
    plan = feedforward_inputs(A, B, r)
    assert plan.exact and np.allclose(plan.u_ff, u)
    res = track_reference(A, B, r, plan.u_ff)  # feedforward alone is perfect
    assert np.abs(res.error).max() < 1e-9


def test_least_squares_feedforward_is_optimal_and_residual_drives_the_error():
    A, B = planar_vehicle()
    r = curve_reference(0.1, 300)
    plan = feedforward_inputs(A, B, r)
    assert not plan.exact
    # normal equations: the residual is orthogonal to the range of B
    assert np.allclose(B.T @ plan.residual, 0.0, atol=1e-12)
    # perturbing u_ff increases the residual
    worse = (r[:, 1:] - A @ r[:, :-1]) - B @ (plan.u_ff + 1e-3)
    assert np.linalg.norm(worse) > np.linalg.norm(plan.residual)
    # error dynamics with trim: dx(k+1) = (A - B K) dx(k) - w(k), from dx(0) = 0
    K = trim_gain(A, B)
    res = track_reference(A, B, r, plan.u_ff, K)
    dx = np.zeros(4)
    for k in range(300):
        dx = (A - B @ K) @ dx - plan.residual[:, k]
    assert np.allclose(res.error[:, -1], dx, atol=1e-10)


def test_trim_recovers_from_model_error_and_initial_offset():
    A, B = planar_vehicle()
    r = curve_reference(0.1, 400)
    plan = feedforward_inputs(A, B, r)
    A_true, B_true = planar_vehicle(mass=2.6)
    K = trim_gain(A, B, q=10.0)
    alone = track_reference(A_true, B_true, r, plan.u_ff)
    trimmed = track_reference(A_true, B_true, r, plan.u_ff, K, x0=r[:, 0] + [0.5, 0, -0.5, 0])
    assert alone.position_error.max() > 1.0
    assert trimmed.position_error[200:].max() < 0.3 * alone.position_error[200:].max()
    assert np.allclose(trimmed.u, plan.u_ff + trimmed.u_fb)


def test_trim_gain_stabilises_and_grows_with_q():
    A, B = planar_vehicle()
    K1, K2 = trim_gain(A, B, q=1.0), trim_gain(A, B, q=100.0)
    for K in (K1, K2):
        assert np.max(np.abs(np.linalg.eigvals(A - B @ K))) < 1
    assert np.linalg.norm(K2) > np.linalg.norm(K1)


def test_divergence_is_reported_as_escaped():
    A, B = planar_vehicle()
    r = curve_reference(0.1, 200)
    plan = feedforward_inputs(A, B, r)
    res = track_reference(A, B, r, plan.u_ff, -50 * trim_gain(A, B))
    assert res.trajectory.status == "escaped"


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: planar_vehicle(period=0.0), "period"),
        (lambda: curve_reference(0.1, 10, kind="square"), "kind"),
        (lambda: feedforward_inputs(np.eye(2), np.ones((3, 1)), np.zeros((2, 3))), "B must have"),
        (lambda: feedforward_inputs(np.eye(2), np.ones((2, 1)), np.zeros((3, 3))), "r must"),
        (lambda: trim_gain(np.eye(2), np.ones((2, 1)), q=0.0), "q must"),
        (lambda: error_dynamics(0, 1), "n must"),
    ],
)
def test_bad_arguments_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_a_new_plant_reuses_the_compiled_map_and_matches_a_numpy_loop():
    from nlctrl_helpers.course.nb01_beyond_nominal import tracking

    r = curve_reference(0.1, 60)
    A, B = planar_vehicle(0.1)
    plan = feedforward_inputs(A, B, r)
    K = trim_gain(A, B)
    x0 = r[:, 0] + np.array([0.3, 0.0, -0.2, 0.1])
    tracking._MAPS.clear()
    for mass in (1.5, 2.6, 4.0):
        A_t, B_t = planar_vehicle(0.1, mass=mass)
        res = track_reference(A_t, B_t, r, plan.u_ff, K, x0=x0)
        x = x0.copy()
        for k in range(60):
            x = A_t @ x + B_t @ (plan.u_ff[:, k] - K @ (x - r[:, k]))
        assert np.allclose(res.trajectory.x[:, -1], x, rtol=1e-12, atol=1e-12)
    assert len(tracking._MAPS) == 1  # one symbolic system for every (4, 2) plant
