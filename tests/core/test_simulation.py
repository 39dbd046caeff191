import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.simulation import iterate_map, simulate, simulate_batch, simulate_sampled
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

x, y, u, xi, eta = sp.symbols("x y u xi eta")
a = Parameter("a", 1.0, 0.0, 3.0)


def oscillator():
    return SymbolicSystem([x, y], [y, -x - a.symbol * y], params=[a])


def test_linear_system_matches_matrix_exponential():
    A = np.array([[0.0, 1.0], [-1.0, -0.4]])
    tr = simulate(oscillator(), [1.0, -0.5], 5.0, {"a": 0.4})
    assert tr.status == "ok"
    assert tr.x.shape == (2, tr.t.size)
    for i in (37, 250, 500):
        expected = scipy.linalg.expm(A * tr.t[i]) @ [1.0, -0.5]
        assert np.allclose(tr.x[:, i], expected, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("method", ["RK45", "DOP853", "Radau", "BDF", "LSODA"])
def test_every_method_is_accurate_with_default_tolerances(method):
    tr = simulate(SymbolicSystem([x], [-(x**3)]), [2.0], 3.0, method=method)
    exact = 2.0 / np.sqrt(1 + 8 * tr.t)  # xdot = -x^3, x(0)=2
    assert tr.ok
    assert np.max(np.abs(tr.x[0] - exact)) < 1e-6


def test_finite_escape_time_quadratic_is_located():
    # xdot = x^2, x(0) = 1 escapes at t = 1
    tr = simulate(SymbolicSystem([x], [x**2]), [1.0], 2.0)
    assert tr.status == "escaped"
    assert tr.t_escape == pytest.approx(1.0, abs=1e-5)
    assert tr.t[-1] == tr.t_escape
    assert np.isnan(tr.x[0, -1])
    assert np.all(np.isfinite(tr.x[0, :-1]))
    assert "escaped" in tr.message


def test_quartic_blow_up_faster_than_solver_is_escape_not_error():
    # the backstepping toy system with nu = 0 blows up before the state norm reaches 1e6
    toy = SymbolicSystem([xi, eta], [xi**4 + sp.sin(xi) + eta, 0 * xi])
    tr = simulate(toy, [1.8, 7.4], 5.0)
    assert tr.status == "escaped"
    # independent estimate: the escape time of xi' = xi^4 + sin xi + 7.4 from 1.8
    grid = np.linspace(1.8, 1e4, 2_000_001)
    integrand = 1.0 / (grid**4 + np.sin(grid) + 7.4)
    t_star = scipy.integrate.trapezoid(integrand, grid) + 1 / (3 * 1e4**3)
    assert tr.t_escape == pytest.approx(t_star, rel=1e-3)


def test_step_budget_and_wall_budget_end_the_run():
    stiff = SymbolicSystem([x, y], [y, -1e4 * x - 1e2 * y])
    tr = simulate(stiff, [1.0, 0.0], 50.0, method="RK23", max_steps=50)
    assert tr.status == "budget"
    assert "step budget of 50 steps" in tr.message
    assert tr.t[-1] < 50.0
    tr = simulate(stiff, [1.0, 0.0], 1e4, method="RK23", max_wall=0.05, max_steps=10**9)
    assert tr.status == "budget"
    assert "wall-clock budget" in tr.message


def test_non_finite_rhs_is_an_error_status_not_a_hang():
    # sqrt(x) becomes undefined when x crosses 0: the solver must stop with an error
    tr = simulate(SymbolicSystem([x], [-sp.sqrt(x) - 1]), [1.0], 5.0)
    assert tr.status == "error"
    assert "failed" in tr.message or "non-finite" in tr.message
    assert np.all(np.isfinite(tr.x))


def test_outputs_and_callable_input():
    plant = SymbolicSystem([x], [-x + u], inputs=[u])
    cl = plant.close_loop({u: -2 * x})
    tr = simulate(cl, [1.0], 1.0)
    assert np.allclose(tr["u"], -2 * tr["x"])
    tr2 = simulate(plant, [0.0], 2.0, u=lambda t, s: [np.sin(t)])
    exact = 0.5 * (np.sin(tr2.t) - np.cos(tr2.t) + np.exp(-tr2.t))
    assert np.allclose(tr2.x[0], exact, atol=1e-8)
    assert np.allclose(simulate(plant, [0.0], 1.0, u=[1.0]).x[0, -1], 1 - np.exp(-1.0))


def test_batch_matches_single_runs_and_marks_escapes():
    s = SymbolicSystem([x], [x**2 - 1])
    X0 = np.array([[-2.0, 0.0, 0.5, 2.0]])
    tr = simulate_batch(s, X0, 3.0)
    assert tr.x.shape == (1, 4, tr.t.size)
    assert tr.escaped.tolist() == [False, False, False, True]
    # x(0)=2: x = (1 + C e^{2t})/(1 - C e^{2t}) with C = 1/3 escapes at ln(3)/2
    assert tr.t_escape[3] == pytest.approx(np.log(3) / 2, abs=2e-3)
    assert np.all(np.isnan(tr.x[0, 3, tr.t > tr.t_escape[3]]))
    for j in range(3):
        single = simulate(s, X0[:, j], 3.0, n_points=201)
        assert np.allclose(tr.x[0, j], single.x[0], atol=1e-5)
    assert tr.status == "escaped"


def test_batch_of_many_initial_conditions_is_vectorised():
    X0 = np.random.default_rng(1).uniform(-2, 2, (2, 300))
    tr = simulate_batch(oscillator(), X0, 2.0)
    assert tr.ok and tr.x.shape == (2, 300, 201)
    # one solve for all columns: far fewer steps than 300 separate runs would take
    assert tr.nsteps < 200


def test_sampled_data_matches_exact_zoh_discretisation():
    plant = SymbolicSystem([x, y], [y, u], inputs=[u])  # double integrator
    K = np.array([1.0, 1.5])
    T = 0.2
    tr = simulate_sampled(plant, lambda t, s: [-K @ s], [1.0, 0.0], 4.0, T)
    assert tr.ok
    Ad = np.array([[1, T], [0, 1]])
    Bd = np.array([T**2 / 2, T])
    s = np.array([1.0, 0.0])
    for _ in range(20):
        s = Ad @ s - Bd * (K @ s)
    assert np.allclose(tr.x[:, -1], s, atol=1e-8)
    assert np.all(np.diff(tr["u"][1:5]) == 0)  # held over the first period


def test_sampled_controller_exception_is_reported():
    plant = SymbolicSystem([x], [u], inputs=[u])

    def bad(t, s):
        raise RuntimeError("boom")

    tr = simulate_sampled(plant, bad, [1.0], 1.0, 0.1)
    assert tr.status == "error" and "boom" in tr.message


def test_iterate_map_single_and_batch_with_escape():
    m = SymbolicSystem([x], [a.symbol * x], params=[a], kind="discrete")
    tr = iterate_map(m, [1.0], 5, {"a": 0.5})
    assert np.allclose(tr.x[0], 0.5 ** np.arange(6))
    tb = iterate_map(m, [[1.0, 1e-3]], 40, {"a": 3.0}, escape_norm=1e3)
    assert tb.status == "escaped"
    assert tb.escaped.tolist() == [True, True]
    assert tb.t_escape[0] == 7  # 3^7 = 2187 > 1e3
    assert np.isnan(tb.x[0, 0, 8]) if tb.x.shape[2] > 8 else True


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda s: simulate(s, [1.0], 1.0), r"x0 must have shape \(2,\)"),
        (lambda s: simulate(s, [1.0, np.nan], 1.0), "x0 must be finite"),
        (lambda s: simulate(s, [1.0, 0.0], -1.0), r"t must be in \(0, inf\)"),
        (lambda s: simulate(s, [1.0, 0.0], [0, 1, 0.5]), "strictly increasing"),
        (lambda s: simulate(s, [1.0, 0.0], 1.0, rtol=0), "rtol must be in"),
        (lambda s: simulate(s, [1.0, 0.0], 1.0, method="Euler"), "method must be one of"),
        (lambda s: simulate(s, [1.0, 0.0], 1.0, {"a": float("inf")}), "a must be finite"),
        (lambda s: simulate(s, [1.0, 0.0], 1.0, max_steps=0), "max_steps must be a positive"),
        (lambda s: simulate_batch(s, [1.0, 0.0], 1.0), "X0 must have 2 dimension"),
        (lambda s: simulate_batch(s, np.ones((3, 2)), 1.0), r"X0 must have shape \(2, m\)"),
        (lambda s: iterate_map(s, [1.0, 0.0], 3), "needs a discrete-time system"),
        (lambda s: simulate(s, [1.0, 0.0], 1.0, u=[1.0]), "system has no inputs"),
    ],
)
def test_bad_input_is_rejected_with_a_clear_message(call, match):
    with pytest.raises(ValueError, match=match):
        call(oscillator())


@pytest.mark.parametrize("method", ["auto", "DP45"])
def test_batch_with_many_finite_escapes_stays_fast_and_exact(method):
    # half of these runs blow up (xi^4): per-run step sizes keep the others cheap
    toy = SymbolicSystem([xi, eta], [xi**4 + sp.sin(xi) + eta, -eta])
    X0 = np.random.default_rng(3).uniform(-2, 2, (2, 120))
    tr = simulate_batch(toy, X0, 3.0, method=method)
    assert tr.status == "escaped"
    assert tr.nsteps < 2000  # the shared-step solve needs tens of thousands here
    for j in np.flatnonzero(tr.escaped)[:3]:
        single = simulate(toy, X0[:, j], 3.0)
        assert single.status == "escaped"
        assert tr.t_escape[j] == pytest.approx(single.t_escape, rel=1e-3)
    for j in np.flatnonzero(~tr.escaped)[:3]:
        single = simulate(toy, X0[:, j], 3.0, n_points=201)
        assert single.ok
        assert np.allclose(tr.x[:, j], single.x, atol=1e-4)


def test_dp45_matches_scipy_rk45_on_a_smooth_batch():
    X0 = np.random.default_rng(4).uniform(-2, 2, (2, 50))
    a_ = simulate_batch(oscillator(), X0, 4.0, method="DP45")
    b_ = simulate_batch(oscillator(), X0, 4.0, method="RK45", rtol=1e-10, atol=1e-12)
    assert a_.ok and b_.ok
    assert np.max(np.abs(a_.x - b_.x)) < 1e-5


def test_dp45_per_run_inputs_and_budget():
    plant = SymbolicSystem([x], [-x + u], inputs=[u])
    tr = simulate_batch(plant, [[0.0, 0.0, 0.0]], 2.0, u=[[1.0, 2.0, 3.0]], method="DP45")
    assert np.allclose(tr.x[0, :, -1], np.array([1.0, 2.0, 3.0]) * (1 - np.exp(-2.0)), atol=1e-6)
    stiff = SymbolicSystem([x, y], [y, -1e4 * x - 1e2 * y])
    tb = simulate_batch(stiff, np.ones((2, 3)), 100.0, method="DP45", max_steps=20)
    assert tb.status == "budget" and "step budget" in tb.message
