"""Tests for nlctrl_helpers.core.lyapunov."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.lyapunov import (
    DefinitenessCheck,
    check_definite,
    decrease_region_estimate,
    difference,
    jacobian_at,
    lie_derivative,
    quadratic_lyapunov,
    solve_continuous_lyapunov,
    solve_discrete_lyapunov,
)
from nlctrl_helpers.core.symbolic import check_identity
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

x, y, z, t, k = sp.symbols("x y z t k")


# --------------------------------------------------------------------------- Lie derivative
def test_lie_derivative_of_cubic_decay():
    V = x**2 / 2
    assert sp.expand(lie_derivative(V, (-(x**3), [x])) + x**4) == 0
    assert sp.expand(lie_derivative(V, -(x**3), [x]) + x**4) == 0
    assert sp.expand(lie_derivative(V, (-(x**3), x)) + x**4) == 0
    assert sp.expand(lie_derivative(V, SymbolicSystem([x], [-(x**3)])) + x**4) == 0


def test_lie_derivative_two_states_and_time_varying_v():
    f = [y, -x - y]
    assert sp.expand(lie_derivative(x**2 + y**2, (f, [x, y])) + 2 * y**2) == 0
    # V = t x^2 along xdot = -x: Vdot = x^2 + 2 t x (-x)
    vdot = lie_derivative(t * x**2, (-x, [x]), time=t)
    assert sp.expand(vdot - (x**2 - 2 * t * x**2)) == 0
    sys_t = SymbolicSystem([x], [-x], time=t)
    assert sp.expand(lie_derivative(t * x**2, sys_t) - vdot) == 0


def test_mrac_lyapunov_derivative():
    """Notes section 3.2.4: V = e1^2/2 + ktilde^2/(2 gamma) has Vdot = -am e1^2."""
    xs, xm, kk, a, am, gamma = sp.symbols("x x_m k a a_m gamma")
    e1 = xs - xm
    ktilde = kk - (a + am)
    f = [a * xs - kk * xs, -am * xm, gamma * e1 * xs]  # plant with u = -k x, model, adaptation
    V = e1**2 / 2 + ktilde**2 / (2 * gamma)
    vdot = lie_derivative(V, (f, [xs, xm, kk]))
    res = check_identity(vdot, -am * e1**2)
    assert res.holds and res.method == "symbolic"
    # the adaptation law with the wrong sign does not cancel the cross term
    f_wrong = [f[0], f[1], -gamma * e1 * xs]
    assert not check_identity(lie_derivative(V, (f_wrong, [xs, xm, kk])), -am * e1**2)
    # the same with a SymbolicSystem built by closing the loop
    u = sp.Symbol("u")
    params = [Parameter(a, 1.0, -2, 2), Parameter(am, 2.0, 0.1, 5), Parameter(gamma, 1.0, 0.1, 5)]
    open_loop = SymbolicSystem(
        [xs, xm, kk], [a * xs + u, -am * xm, gamma * e1 * xs], inputs=[u], params=params
    )
    closed = open_loop.close_loop({u: -kk * xs})
    assert check_identity(lie_derivative(V, closed), -am * e1**2).method == "symbolic"


def test_difference_of_discrete_map():
    assert sp.expand(difference(x**2, (x / 2, [x])) + sp.Rational(3, 4) * x**2) == 0
    sysd = SymbolicSystem([x, y], [y / 2, -x / 2], kind="discrete")
    assert sp.expand(difference(x**2 + y**2, sysd) + sp.Rational(3, 4) * (x**2 + y**2)) == 0
    # a time-indexed V: k becomes k + 1
    assert sp.expand(difference(k * x**2, (x, [x]), time=k) - x**2) == 0


def test_visual_servoing_difference():
    """Notes section 4.6.4: V = e'e, e[k+1] = e + Lbar gives Delta V = Lbar'(Lbar + 2e)."""
    e = sp.Matrix(sp.symbols("e1:4"))
    lbar = sp.Matrix(sp.symbols("l1:4"))
    dv = difference((e.T * e)[0], (e + lbar, list(e)))
    assert check_identity(dv, (lbar.T * (lbar + 2 * e))[0]).method == "symbolic"
    # with u = -(gamma/dT) L^-1 e (L invertible), Lbar = -gamma e and Delta V = -gamma(2-gamma)e'e
    gamma = sp.Symbol("gamma")
    dv_law = difference((e.T * e)[0], ((1 - gamma) * e, list(e)))
    assert check_identity(dv_law, -gamma * (2 - gamma) * (e.T * e)[0]).method == "symbolic"


def test_time_domain_is_checked():
    cont = SymbolicSystem([x], [-x])
    disc = SymbolicSystem([x], [x / 2], kind="discrete")
    with pytest.raises(ValueError, match="continuous-time system.*use difference"):
        lie_derivative(x**2, disc)
    with pytest.raises(ValueError, match="discrete-time system.*use lie_derivative"):
        difference(x**2, cont)


def test_field_errors():
    with pytest.raises(ValueError, match="one entry per state"):
        lie_derivative(x**2, ([-x, -y], [x]))
    with pytest.raises(ValueError, match="states="):
        lie_derivative(x**2, [-x])
    with pytest.raises(ValueError, match="must not be given with a system"):
        lie_derivative(x**2, SymbolicSystem([x], [-x]), [x])
    with pytest.raises(ValueError, match="scalar"):
        lie_derivative(sp.Matrix([x, y]), ([-x, -y], [x, y]))
    with pytest.raises(ValueError, match="duplicates"):
        lie_derivative(x**2, ([-x, -x], [x, x]))


# --------------------------------------------------------------------------- definiteness
def test_sum_of_squares_is_positive_definite_symbolically():
    res = check_definite(x**2 + y**2, [x, y])
    assert isinstance(res, DefinitenessCheck)
    assert res.holds and res.method == "symbolic"
    assert res.value_at_origin == 0
    assert res.worst_value > 0
    assert "positive definite" in str(res)


def test_indefinite_form_fails_with_counterexample():
    expr = x**2 - y**2
    res = check_definite(expr, [x, y])
    assert not res.holds
    assert float(expr.subs(res.worst_point)) < 0
    assert res.worst_value < 0
    assert np.hypot(*res.worst_point.values()) <= 1.0  # inside the default region


def test_semi_definite_but_not_definite():
    expr = (x - y) ** 2
    semi = check_definite(expr, [x, y], "positive_semi")
    assert semi.holds and semi.method == "symbolic"
    strict = check_definite(expr, [x, y], "positive")
    assert not strict.holds and strict.method == "symbolic"
    p = strict.worst_point
    assert p[x] == pytest.approx(p[y]) and p[x] != 0  # on the zero line x = y
    assert float(expr.subs(p)) == pytest.approx(0, abs=1e-15)


def test_missing_state_rules_out_strict_definiteness():
    """The MRAC Vdot = -am e1^2 is only negative semi-definite in (e1, ktilde)."""
    e1, kt = sp.symbols("e_1 ktilde")
    am = sp.Symbol("a_m", positive=True)
    assert check_definite(-am * e1**2, [e1, kt], "negative_semi").method == "symbolic"
    res = check_definite(-am * e1**2, [e1, kt], "negative")
    assert not res.holds
    assert res.worst_point[e1] == 0 and res.worst_point[kt] != 0
    assert "does not depend on ktilde" in res.message


def test_polar_robot_vdot_is_negative_semi_definite():
    z1, z2, z3 = sp.symbols("z1 z2 z3")
    vdot = -((z1 * sp.cos(z3)) ** 2) - z3**2
    assert check_definite(vdot, [z1, z2, z3], "negative_semi").holds
    assert not check_definite(vdot, [z1, z2, z3], "negative").holds
    # without z2 it is negative definite near the origin (sampled evidence)
    res = check_definite(vdot, [z1, z3], "negative")
    assert res.holds and res.method == "sampling"


def test_sampling_verdicts_for_non_polynomials():
    good = check_definite(1 - sp.cos(x) + y**2, [x, y])
    assert good.holds and good.method == "sampling"
    assert "not a proof" in good.message
    # zero set x = sin(y) found by the minimisation on spheres
    bad = check_definite((x - sp.sin(y)) ** 2, [x, y])
    assert not bad.holds
    p = bad.worst_point
    assert p[x] == pytest.approx(np.sin(p[y]), abs=1e-8)


def test_region_matters():
    expr = x**2 - x**4  # positive for 0 < |x| < 1
    assert check_definite(expr, [x], region=0.9).holds
    res = check_definite(expr, [x], region=2.0)
    assert not res.holds and abs(res.worst_point[x]) >= 1
    assert check_definite(expr, [x], region={x: (-0.5, 0.9)}).holds
    assert "box" in check_definite(expr, [x], region={"x": (-0.5, 0.9)}).region


def test_failure_only_near_the_origin_is_found():
    r2 = x**2 + y**2
    expr = r2 * (1 - 2 * sp.exp(-r2 / sp.Rational(1, 10**6)))  # < 0 only for r < ~8e-4
    res = check_definite(expr, [x, y])
    assert not res.holds
    assert 0 < np.hypot(*res.worst_point.values()) < 1e-3


def test_failure_only_at_the_boundary_is_found():
    r2 = x**2 + y**2
    expr = r2 * (sp.Rational(995, 1000) - r2**200)  # < 0 only for r > 0.99998
    res = check_definite(expr, [x, y])
    assert not res.holds
    assert np.hypot(*res.worst_point.values()) > 0.9999


def test_origin_value_and_parameters():
    res = check_definite(x**2 + 1, [x])
    assert not res.holds and "origin" in res.message
    c = sp.Symbol("c")
    with pytest.raises(ValueError, match="params"):
        check_definite(c * x**2 + sp.sin(x) ** 4, [x])
    assert check_definite(c * x**2 + sp.sin(x) ** 4, [x], params={"c": 2.0}).holds
    assert not check_definite(c * x**2 - sp.sin(x) ** 4, [x], params={c: -1.0}).holds


def test_negative_kinds_and_bad_kind():
    assert check_definite(-(x**2) - y**4, [x, y], "negative").holds
    assert not check_definite(-(x**2) + y**2, [x, y], "negative_semi").holds
    with pytest.raises(ValueError, match="kind must be one of"):
        check_definite(x**2, [x], "positive_definite")
    with pytest.raises(ValueError, match="region"):
        check_definite(x**2, [x], region=-1.0)
    with pytest.raises(ValueError, match="missing y"):
        check_definite(x**2 + y**2, [x, y], region={x: (-1, 1)})


# --------------------------------------------------------------------------- Lyapunov equations
def _kron_continuous(A, Q):
    n = A.shape[0]
    K = np.kron(np.eye(n), A.T) + np.kron(A.T, np.eye(n))  # vec(A'P + PA), column-major
    return np.linalg.solve(K, -Q.flatten(order="F")).reshape(n, n, order="F")


def _kron_discrete(A, Q):
    n = A.shape[0]
    K = np.kron(A.T, A.T) - np.eye(n * n)  # vec(A'PA - P), column-major
    return np.linalg.solve(K, -Q.flatten(order="F")).reshape(n, n, order="F")


def _random_stable(rng, n, discrete, non_normal):
    if non_normal:
        # triangular with large off-diagonal entries: far from normal
        A = np.triu(rng.normal(scale=2.0, size=(n, n)), 1)
        A += np.diag(rng.uniform(0.2, 0.9, n) if discrete else -rng.uniform(0.3, 3.0, n))
        T = rng.normal(size=(n, n)) + 3 * np.eye(n)
        return T @ A @ np.linalg.inv(T)
    A = rng.normal(size=(n, n))
    if discrete:
        return 0.9 * A / np.max(np.abs(np.linalg.eigvals(A)))
    return A - (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)


@pytest.mark.parametrize("non_normal", [False, True])
@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_continuous_lyapunov_against_kronecker(n, non_normal):
    rng = np.random.default_rng(100 + n)
    A = _random_stable(rng, n, False, non_normal)
    B = rng.normal(size=(n, n))
    Q = B @ B.T + n * np.eye(n)
    P = solve_continuous_lyapunov(A, Q)
    assert np.allclose(P, _kron_continuous(A, Q), rtol=1e-7, atol=1e-9)
    assert np.array_equal(P, P.T)
    assert np.allclose(A.T @ P + P @ A, -Q, atol=1e-8 * np.linalg.norm(Q))
    assert np.all(np.linalg.eigvalsh(P) > 0)


@pytest.mark.parametrize("non_normal", [False, True])
@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_discrete_lyapunov_against_kronecker(n, non_normal):
    rng = np.random.default_rng(200 + n)
    A = _random_stable(rng, n, True, non_normal)
    B = rng.normal(size=(n, n))
    Q = B @ B.T + n * np.eye(n)
    P = solve_discrete_lyapunov(A, Q)
    Pk = _kron_discrete(A, Q)
    # strongly non-normal A give ||P|| ~ 1e9: compare in norm, relative to ||P||
    assert np.linalg.norm(P - Pk) <= 1e-6 * np.linalg.norm(Pk)
    assert np.allclose(A.T @ P @ A - P, -Q, atol=1e-8 * np.linalg.norm(Q))
    assert np.all(np.linalg.eigvalsh(P) > 0)


def test_lyapunov_against_python_control():
    control = pytest.importorskip("control")
    rng = np.random.default_rng(7)
    A = _random_stable(rng, 4, False, True)
    Q = np.diag([1.0, 2.0, 3.0, 4.0])
    # control.lyap(a, q) solves a X + X a' + q = 0, so a = A' gives A'P + PA + Q = 0
    assert np.allclose(solve_continuous_lyapunov(A, Q), control.lyap(A.T, Q), rtol=1e-8)
    Ad = _random_stable(rng, 4, True, True)
    # control.dlyap(a, q) solves a X a' - X + q = 0
    assert np.allclose(solve_discrete_lyapunov(Ad, Q), control.dlyap(Ad.T, Q), rtol=1e-8)


def test_lyapunov_scalar_values():
    assert solve_continuous_lyapunov([[-2.0]], [[1.0]])[0, 0] == pytest.approx(0.25)
    assert solve_discrete_lyapunov([[0.5]], [[0.75]])[0, 0] == pytest.approx(1.0)


HURWITZ = np.array([[0.0, 1.0], [-2.0, -3.0]])


@pytest.mark.parametrize("solver", [solve_continuous_lyapunov, solve_discrete_lyapunov])
@pytest.mark.parametrize(
    ("A", "Q", "match"),
    [
        ([[1.0, 2.0, 3.0]], np.eye(1), "A must be a square matrix"),
        (0.1 * HURWITZ, np.eye(3), r"Q must have the same shape as A \(2, 2\)"),
        ([[np.nan, 0.0], [0.0, -0.5]], np.eye(2), "A must be finite"),
        (0.1 * HURWITZ, [[1.0, np.inf], [0.0, 1.0]], "Q must be finite"),
        (0.1 * HURWITZ, [[1.0, 1.0], [0.0, 1.0]], "Q must be symmetric"),
        (0.1 * HURWITZ, [[1.0, 0.0], [0.0, -1.0]], "Q must be positive definite"),
        (0.1 * HURWITZ, [[1.0, 0.0], [0.0, 0.0]], "Q must be positive definite"),
    ],
)
def test_lyapunov_bad_inputs(solver, A, Q, match):
    with pytest.raises(ValueError, match=match):
        solver(A, Q)


def test_not_hurwitz_names_the_eigenvalue():
    with pytest.raises(ValueError, match=r"not Hurwitz.*eigenvalue 0\.5\+1j has real part 0\.5"):
        solve_continuous_lyapunov([[0.5, -1.0], [1.0, 0.5]], np.eye(2))
    with pytest.raises(ValueError, match=r"not Hurwitz.*eigenvalue 0\+1j has real part 0 >= 0"):
        solve_continuous_lyapunov([[0.0, 1.0], [-1.0, 0.0]], np.eye(2))
    with pytest.raises(ValueError, match=r"eigenvalue 2 has real part 2"):
        solve_continuous_lyapunov([[-1.0, 5.0], [0.0, 2.0]], np.eye(2))


def test_not_schur_names_the_eigenvalue():
    with pytest.raises(ValueError, match=r"not Schur stable.*eigenvalue -1\.2 has magnitude 1\.2"):
        solve_discrete_lyapunov([[0.5, 0.0], [0.0, -1.2]], np.eye(2))
    # a Hurwitz matrix is usually not Schur
    with pytest.raises(ValueError, match=r"eigenvalue -2 has magnitude 2"):
        solve_discrete_lyapunov(HURWITZ, np.eye(2))


def test_skipping_the_stability_check_shows_what_goes_wrong():
    A = np.array([[1.0, 0.0], [0.0, -2.0]])
    P = solve_continuous_lyapunov(A, np.eye(2), require_stable=False)
    assert np.allclose(A.T @ P + P @ A, -np.eye(2))
    assert np.min(np.linalg.eigvalsh(P)) < 0  # not a Lyapunov function
    with pytest.raises(ValueError, match="no unique solution"):
        solve_continuous_lyapunov([[0.0, 1.0], [-1.0, 0.0]], np.eye(2), require_stable=False)


def test_quadratic_lyapunov():
    res = quadratic_lyapunov(HURWITZ)
    assert np.allclose(res.P, _kron_continuous(HURWITZ, np.eye(2)))
    x1, x2 = res.states
    assert sp.expand(res.Vdot + x1**2 + x2**2) == 0
    vdot = lie_derivative(res.V, (sp.Matrix(HURWITZ) * sp.Matrix(res.states), res.states))
    assert check_identity(vdot, res.Vdot, rtol=1e-9, atol=1e-9).holds
    Q = np.array([[2.0, 0.5], [0.5, 1.0]])
    resd = quadratic_lyapunov(0.4 * HURWITZ / 3, Q, discrete=True, states=[x, y])
    dv = difference(resd.V, (sp.Matrix(0.4 * HURWITZ / 3) * sp.Matrix([x, y]), [x, y]))
    assert check_identity(dv, -(2 * x**2 + x * y + y**2), rtol=1e-9, atol=1e-9).holds
    with pytest.raises(ValueError, match="states must have 2 entries"):
        quadratic_lyapunov(HURWITZ, states=[x])


# --------------------------------------------------------------------------- linearisation
def test_jacobian_at_pendulum():
    th, w = sp.symbols("theta omega")
    b = Parameter("b", 0.5, 0.0, 2.0)
    pend = SymbolicSystem([th, w], [w, -sp.sin(th) - b.symbol * w], params=[b])
    assert np.allclose(jacobian_at(pend, [0, 0]), [[0, 1], [-1, -0.5]])
    assert np.allclose(jacobian_at(pend, [np.pi, 0], {"b": 1.0}), [[0, 1], [1, -1]])
    assert np.allclose(jacobian_at(pend, [0, 0]), pend.linearize([0, 0])[0])
    assert np.allclose(jacobian_at(([w, -sp.sin(th) - w], [th, w]), [0, 0]), [[0, 1], [-1, -1]])
    with pytest.raises(ValueError, match="not an equilibrium"):
        jacobian_at(pend, [1.0, 0.0])
    with pytest.raises(ValueError, match="x_eq must have shape"):
        jacobian_at(pend, [0.0])
    with pytest.raises(ValueError, match="no numeric value"):
        jacobian_at(([w, -sp.sin(th) - z * w], [th, w]), [0, 0])


def test_jacobian_of_discrete_map_fixed_point():
    sysd = SymbolicSystem([x], [x / 2 + x**2], kind="discrete")
    assert np.allclose(jacobian_at(sysd, [0.5]), [[1.5]])  # f(0.5) = 0.5, f'(0.5) = 1.5
    with pytest.raises(ValueError, match=r"f\(x_eq\) - x_eq"):
        jacobian_at(sysd, [1.0])


def test_decrease_region_one_dimensional_exact():
    # Vdot = 2 x (-x + x^3) < 0 exactly for 0 < x^2 < 1
    est = decrease_region_estimate((-x + x**3, [x]), [[1.0]])
    assert est.c == pytest.approx(1.0, rel=1e-6)
    assert est.limited_by == "violation"
    assert abs(est.violation_point[0]) == pytest.approx(1.0, rel=1e-6)
    assert list(est.contains([[0.9, 1.1]])) == [True, False]
    assert "not a proof" in est.message


def test_decrease_region_two_dimensional_exact():
    # Vdot = 2x^2 (x^2 - 1) - 2 y^2 with V = x^2 + y^2: the largest c is 1
    sys2 = SymbolicSystem([x, y], [-x + x**3, -y])
    est = decrease_region_estimate(sys2, np.eye(2))
    assert est.c == pytest.approx(1.0, rel=1e-4)
    pts = est.boundary(50)
    assert np.allclose(np.sum(pts**2, axis=0), est.c)


def test_decrease_region_from_linearisation():
    th, w = sp.symbols("theta omega")
    pend = SymbolicSystem([th, w], [w, -sp.sin(th) - w])
    P = solve_continuous_lyapunov(jacobian_at(pend, [0, 0]), np.eye(2))
    est = decrease_region_estimate(pend, P)
    assert est.limited_by == "violation"
    # every sampled point strictly inside the estimate has Vdot < 0
    vdot = sp.lambdify(
        (th, w), lie_derivative(sp.Matrix([th, w]).dot(P @ sp.Matrix([th, w])), pend)
    )
    rng = np.random.default_rng(1)
    pts = rng.uniform(-4, 4, size=(2, 20000))
    inside = est.contains(pts) & (np.sum(pts**2, axis=0) > 1e-8)
    assert inside.sum() > 100
    assert np.all(vdot(*pts[:, inside]) < 0)
    assert vdot(*est.violation_point) >= -1e-9


def test_decrease_region_discrete_and_parameters():
    sysd = SymbolicSystem([x], [x / 2 + x**2], kind="discrete")
    est = decrease_region_estimate(sysd, [[1.0]])  # Delta V < 0 iff -1.5 < x < 0.5
    assert est.c == pytest.approx(0.25, rel=1e-6)
    a = Parameter("a", 1.0, 0.5, 4.0)
    sysp = SymbolicSystem([x], [-x + x**3 / a.symbol], params=[a])
    assert decrease_region_estimate(sysp, [[1.0]], {"a": 4.0}).c == pytest.approx(4.0, rel=1e-6)


def test_decrease_region_search_bound_and_errors():
    est = decrease_region_estimate(([-x, -y], [x, y]), np.eye(2), radius=3.0)
    assert est.limited_by == "search bound" and est.c == pytest.approx(9.0)
    with pytest.raises(ValueError, match="P must be positive definite"):
        decrease_region_estimate(([-x, -y], [x, y]), np.diag([1.0, -1.0]))
    with pytest.raises(ValueError, match="P must have shape"):
        decrease_region_estimate(([-x, -y], [x, y]), np.eye(3))
    with pytest.raises(ValueError, match="not an equilibrium"):
        decrease_region_estimate(([-x + 1, -y], [x, y]), np.eye(2))
    with pytest.raises(ValueError, match="radius"):
        decrease_region_estimate(([-x, -y], [x, y]), np.eye(2), radius=0)
    unstable = decrease_region_estimate((x / 2 + x**3, [x]), [[1.0]])
    assert unstable.c < 1e-10 and "does not decrease near x_eq" in unstable.message


def test_norm_is_not_a_lyapunov_function_for_non_normal_schur_matrix():
    """Spectral radius < 1 does not give ||A x|| <= rho(A) ||x|| (notes section 4.5)."""
    A = np.array([[0.5, 2.0], [0.0, 0.5]])  # eigenvalues 0.5, 0.5
    field = (sp.Matrix(A) * sp.Matrix([x, y]), [x, y])
    dv_norm = difference(x**2 + y**2, field)
    res = check_definite(dv_norm, [x, y], "negative_semi")
    assert not res.holds
    p = np.array([res.worst_point[x], res.worst_point[y]])
    assert np.linalg.norm(A @ p) > np.linalg.norm(p)
    # a quadratic V from the discrete Lyapunov equation does decrease
    quad = quadratic_lyapunov(A, discrete=True, states=[x, y])
    assert check_definite(difference(quad.V, field), [x, y], "negative").holds


# ---- issue 20: isolated zeros, simplification, systems, declared parameters
def test_pendulum_energy_isolated_zeros_are_counterexamples():
    # Khalil, Example 4.2 style pendulum energy (g/l)(1 - cos x1) + x2^2/2: zero at (2 pi, 0)
    V = 9.81 * (1 - sp.cos(x)) + y**2 / 2
    res = check_definite(V, [x, y], region={x: (-7, 7), y: (-1, 1)})
    assert not res.holds and res.method == "symbolic"
    assert abs(res.worst_point[x]) == pytest.approx(2 * np.pi, abs=1e-6)
    assert "2*pi" in res.message
    # on |x1| < 2 pi it is positive definite (sampled evidence)
    assert check_definite(V, [x, y], region={x: (-6, 6), y: (-1, 1)}).holds


def test_sign_change_found_by_local_minimisation():
    # negative only in a small ball around (0.8, 0.8)
    bump = (x**2 + y**2) - 3 * sp.exp(-200 * ((x - 0.8) ** 2 + (y - 0.8) ** 2))
    res = check_definite(bump, [x, y], region={x: (-1, 1), y: (-1, 1)}, n_samples=200)
    assert not res.holds
    assert res.worst_value < 0


def test_raw_lie_derivative_with_cancelling_terms_is_simplified():
    # pendulum without friction: Vdot = x2 sin x1 - sin x1 x2 (+ trig identities) == 0
    vdot = sp.sin(x) * y + y * (-sp.sin(x)) * (sp.sin(x) ** 2 + sp.cos(x) ** 2)
    res = check_definite(vdot, [x, y], "negative_semi", region=2)
    assert res.holds and res.method == "symbolic"


def test_system_accepted_and_declared_parameters_sampled():
    from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

    k = Parameter(sp.Symbol("k"), 2.0, 0.1, 5.0)
    sysm = SymbolicSystem([x, y], [y, -k.symbol * sp.sin(x)], params=[k])
    V = k.symbol * (1 - sp.cos(x)) + y**2 / 2
    assert check_definite(V, sysm, region=2).holds  # k from the system's default
    assert not check_definite(V, sysm, region=2, params={"k": -1.0}).holds
    g = sp.Symbol("g", positive=True)
    res = check_definite(g * (1 - sp.cos(x)) + y**2 / 2, [x, y], region=2)
    assert res.holds and "sampled values of g" in res.message
    res = check_definite(g * (1 - sp.cos(x)) + y**2 / 2, [x, y], region=7)
    assert not res.holds
