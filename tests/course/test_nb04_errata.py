"""Proofs of the section 4.1-4.5 errata (Lyapunov stability)."""

import numpy as np
import scipy.linalg
import sympy as sp
from scipy.integrate import quad

from nlctrl_helpers.core.simulation import iterate_map, simulate
from nlctrl_helpers.course.nb04_lyapunov.comparison_functions import (
    check_class_K_infinity,
    check_class_KL,
)
from nlctrl_helpers.course.nb04_lyapunov.discrete_stability import check_norm_argument, power_norms
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import (
    linear_map,
    saturating_map,
    vinograd,
)


def test_erratum_e4_1_everywhere():
    # For any C1 V and any f with f(0) = 0, Vdot(0) = grad V(0) . f(0) = 0.
    x1, x2 = sp.symbols("x1 x2", real=True)
    V = sp.Function("V")(x1, x2)
    f = [sp.Function("f1")(x1, x2), sp.Function("f2")(x1, x2)]
    vdot = sp.diff(V, x1) * f[0] + sp.diff(V, x2) * f[1]
    at0 = vdot.subs({x1: 0, x2: 0}).subs({f[0].subs({x1: 0, x2: 0}): 0})
    at0 = at0.subs({f[1].subs({x1: 0, x2: 0}): 0})
    assert sp.simplify(at0) == 0
    # and a merely semidefinite Vdot: pendulum energy, Vdot = -b x2^2 = 0 on the x1 axis
    a, b = sp.symbols("a b", positive=True)
    E = a * (1 - sp.cos(x1)) + x2**2 / 2
    vdot_e = sp.diff(E, x1) * x2 + sp.diff(E, x2) * (-a * sp.sin(x1) - b * x2)
    assert sp.simplify(vdot_e + b * x2**2) == 0
    assert vdot_e.subs(x2, 0) == 0


def test_erratum_e4_2_2_pnorm_inf():
    x = np.array([3.0, -4.0, 1.0])
    for p in (1, 2, 3.5):
        assert np.isclose(np.sum(np.abs(x) ** p) ** (1 / p), np.linalg.norm(x, p))
    # the p-norms tend to max |x_i| = 4 ...
    p = sp.Symbol("p", positive=True)
    expr = (3**p + 4**p + 1) ** (1 / p)
    assert sp.limit(expr, p, sp.oo) == 4
    assert np.isclose(np.sum(np.abs(x) ** 400) ** (1 / 400), 4.0, rtol=1e-3)
    # ... while the literal formula at p = inf is inf**0 = 1, not 4
    with np.errstate(over="ignore"):
        literal = np.sum(np.abs(x) ** np.inf) ** (1 / np.inf)
    assert literal == 1.0 and np.linalg.norm(x, np.inf) == 4.0


def test_erratum_e4_2_3_kl_s0():
    s, t = sp.symbols("s t", nonnegative=True)
    candidates = [s * sp.exp(-t), s / (1 + s * t), s**2 / (1 + t)]
    for beta in candidates:
        # K in s for each t forces beta(0, t) = 0 for all t: constant, not strictly decreasing
        assert sp.simplify(beta.subs(s, 0)) == 0
        assert check_class_KL(beta).holds  # corrected definition (s > 0)
        literal = check_class_KL(beta, include_zero_s=True)  # the notes' s >= 0
        assert not literal.holds and literal.failed == "beta(s, .): strictly decreasing"
        assert literal.witness[1] == ("s", 0.0)


def test_erratum_e4_2_4_def8_uniform():
    t, t0, x0 = sp.symbols("t t0 x0", positive=True)
    sol = x0 * (1 + t0) / (1 + t)
    assert sp.simplify(sp.diff(sol, t) + sol / (1 + t)) == 0  # solves xdot = -x/(1+t)
    assert sol.subs(t, t0) == x0
    assert sp.limit(sol, t, sp.oo) == 0  # attractive
    assert sp.simplify(sol / x0 - 1 + (t - t0) / (1 + t)) == 0  # |x| <= |x0|: uniformly stable
    # time T(t0) until |x| = |x0|/2 is 1 + t0: unbounded, so not uniformly attractive
    T = sp.solve(sp.Eq(sol.subs(t, t0 + sp.Symbol("T")), x0 / 2), sp.Symbol("T"))
    assert len(T) == 1 and sp.simplify(T[0] - (1 + t0)) == 0


def test_erratum_e4_2_4_def9_t0():
    # xdot = -x: s(t, t0, x0) = x0 exp(-(t - t0)); the corrected bound holds with a = b = 1
    t, t0, x0 = sp.symbols("t t0 x0", positive=True)
    sol = x0 * sp.exp(-(t - t0))
    assert sp.simplify(sp.diff(sol, t) + sol) == 0 and sol.subs(t, t0) == x0
    assert sp.simplify(sol - 1 * x0 * sp.exp(-1 * (t - t0))) == 0
    # the printed bound a exp(-b t) fails at t = t0 for every (a, b) once t0 > ln(a)/b
    for a in (1.0, 10.0, 1e3):
        for b in (0.1, 1.0, 5.0):
            t0v = np.log(a) / b + 1.0
            norm_at_t0 = float(sol.subs({t: t0v, t0: t0v, x0: 1.0}))  # = ||x0|| = 1
            assert norm_at_t0 > a * np.exp(-b * t0v)


def test_erratum_e4_2_4_hierarchy():
    # stable, not attractive: harmonic oscillator keeps ||x|| constant
    t = np.linspace(0, 50, 501)
    x = np.vstack([np.cos(t), -np.sin(t)]) * 0.1
    assert np.allclose(np.linalg.norm(x, axis=0), 0.1)
    # attractive, not stable: Vinograd; from ||x0|| = 0.01 the excursion exceeds 0.9
    tr = simulate(vinograd(), 0.01 * np.array([np.cos(2.53), np.sin(2.53)]), 300.0)
    norms = np.linalg.norm(tr.x, axis=0)
    assert tr.ok and norms.max() > 0.9 and norms[-1] < 0.01
    tr2 = simulate(vinograd(), 0.001 * np.array([np.cos(2.53), np.sin(2.53)]), 300.0)
    assert tr2.ok and np.linalg.norm(tr2.x, axis=0).max() > 0.9  # does not shrink with delta
    # asymptotically, not exponentially: xdot = -x^3, x = x0/sqrt(1 + 2 x0^2 t)
    tt, x0, b = sp.symbols("t x0 b", positive=True)
    sol = x0 / sp.sqrt(1 + 2 * x0**2 * tt)
    assert sp.simplify(sp.diff(sol, tt) + sol**3) == 0
    assert sp.limit(sol * sp.exp(b * tt), tt, sp.oo) == sp.oo  # beats every exp(-b t)


def test_erratum_e4_2_4_thm41_t0():
    # unstable xdot = x: for each fixed t, phi_t(s) = exp(t - t0) s bounds ||s(t, t0, x0)||,
    # but no single phi works for all t >= t0: the supremum over t is infinite
    t0 = 0.0
    gains = np.exp(np.array([1.0, 10.0, 100.0]) - t0)
    assert np.all(np.diff(gains) > 0) and gains[-1] > 1e40
    # stable but not uniformly: xdot = (6 t sin t - 2 t) x (Khalil, Example 4.19).
    # F(t) = 6 sin t - 6 t cos t - t^2 is the exponent; the gain sup_{t>=t0} exp(F(t)-F(t0))
    # is finite for each t0 (phi_t0(s) = c(t0) s) but grows with t0: phi depends on t0.
    tt = sp.Symbol("t", real=True)
    F = 6 * sp.sin(tt) - 6 * tt * sp.cos(tt) - tt**2
    assert sp.simplify(sp.diff(F, tt) - (6 * tt * sp.sin(tt) - 2 * tt)) == 0
    Fn = sp.lambdify(tt, F)

    def gain(t0):
        ts = np.linspace(t0, t0 + 60.0, 200001)
        return np.exp(np.max(Fn(ts)) - Fn(t0))

    c = [gain(2 * np.pi * n) for n in (0, 1, 2)]
    assert np.all(np.isfinite(c)) and c[1] > 10 * c[0] and c[2] > 10 * c[1]


def test_erratum_e4_3_thm42_strict():
    # Vdot vanishes at the equilibrium for any C1 V with V(0)=0 minimum, e.g. xdot = -x:
    x = sp.Symbol("x", real=True)
    V = x**2 / 2
    vdot = sp.diff(V, x) * (-x)
    assert vdot.subs(x, 0) == 0  # so "Vdot < 0 on all of B_r" is impossible
    assert sp.ask(sp.Q.negative(vdot), sp.Q.nonzero(x))  # strict only away from 0
    # Vdot <= 0 suffices for stability: harmonic oscillator, V = x1^2 + x2^2, Vdot = 0
    x1, x2 = sp.symbols("x1 x2", real=True)
    assert sp.expand(2 * x1 * x2 + 2 * x2 * (-x1)) == 0


def test_erratum_e4_3_thm43_decrescent():
    # Massera: xdot = (g'/g) x, V = x^2/g^2 (c - int_0^t g^2). Vdot = -x^2 for every g > 0.
    t, x, c = sp.symbols("t x c", real=True)
    g = sp.Function("g")(t)
    G = sp.Function("G")(t)  # G' = g^2
    V = x**2 / g**2 * (c - G)
    vdot = sp.diff(V, t).subs(sp.Derivative(G, t), g**2) + sp.diff(V, x) * sp.diff(g, t) / g * x
    assert sp.simplify(vdot + x**2) == 0
    # a concrete g: exp(-t) plus narrow unit peaks at t = 1..8
    n = np.arange(1, 9)

    def gfun(tv):
        tv = np.asarray(tv, dtype=float)
        return np.exp(-tv) + np.sum(
            (1 - np.exp(-n[:, None])) * np.exp(-(16.0 ** n[:, None]) * (tv - n[:, None]) ** 2),
            axis=0,
        )

    integral = sum(
        quad(lambda s: float(gfun([s])[0]) ** 2, a, a + 1, points=[a + 1] if a < 8 else None,
             limit=200)[0]
        for a in range(0, 12)
    ) + quad(lambda s: np.exp(-2 * s), 12, np.inf)[0]  # fmt: skip
    c_val = 4.0
    assert integral < c_val - 1  # so V >= x^2 / max(g)^2: positive definite, radially unbounded
    ts = np.linspace(0, 12, 120001)
    gmax = gfun(ts).max()
    assert gmax < 1.01
    assert check_class_K_infinity(sp.Symbol("r") ** 2 / gmax**2).holds
    # the solution x(t) = x0 g(t)/g(0) returns to ~x0 at every peak: not attractive
    x0 = 0.1
    peaks = x0 * gfun(n.astype(float)) / gfun([0.0])[0]
    assert np.all(np.abs(peaks) > 0.6 * x0)
    # V is not decrescent: V(t, x)/x^2 >= 1/g(t)^2 is unbounded in t (between the peaks)
    mid = n + 0.5
    assert np.all(np.diff(1 / gfun(mid) ** 2) > 0) and (1 / gfun(mid[-1:]) ** 2)[0] > 1e6


def test_erratum_e4_4_lyap_eq():
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    Q = np.eye(2)
    # correct equation A'P + PA = -Q, solved by scipy as a X + X a^H = q with a = A'
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -Q)
    assert np.allclose(A.T @ P + P @ A, -Q)
    assert np.all(np.linalg.eigvalsh(P) > 0)
    # Vdot = x'(A'P + PA)x = -x'Qx along xdot = Ax, for random x
    rng = np.random.default_rng(0)
    for xv in rng.normal(size=(5, 2)):
        vdot = (A @ xv) @ P @ xv + xv @ P @ (A @ xv)
        assert np.isclose(vdot, -xv @ Q @ xv)
    # the printed AP + A'P is not symmetric, so it cannot equal -Q
    printed = A @ P + A.T @ P
    assert not np.allclose(printed, printed.T)


def test_erratum_e4_4_1_setup():
    # |x| is continuous with f(0) = 0, but (|x| - a x)/|x| -> 1 - a (x -> 0+) and 1 + a (x -> 0-)
    x, a = sp.symbols("x a", real=True)
    right = sp.limit((sp.Abs(x) - a * x) / sp.Abs(x), x, 0, "+")
    left = sp.limit((sp.Abs(x) - a * x) / sp.Abs(x), x, 0, "-")
    assert sp.simplify(right - (1 - a)) == 0 and sp.simplify(left - (1 + a)) == 0
    assert sp.solve([right, left], a) == []  # no A makes both vanish
    # for a C1 f, A = df/dx at 0 gives (4.15): f = sin(x), f1 = sin x - x
    assert sp.limit((sp.sin(x) - x) / x, x, 0) == 0
    # time-varying: Markus-Yamabe, frozen eigenvalues -1/4 +- i sqrt(7)/4, growing solution
    t = sp.Symbol("t", real=True)
    c, s = sp.cos(t), sp.sin(t)
    A = sp.Matrix([[-1 + sp.Rational(3, 2) * c**2, 1 - sp.Rational(3, 2) * s * c],
                   [-1 - sp.Rational(3, 2) * s * c, -1 + sp.Rational(3, 2) * s**2]])  # fmt: skip
    assert sp.simplify(A.trace() + sp.Rational(1, 2)) == 0
    assert sp.simplify(A.det() - sp.Rational(1, 2)) == 0  # lambda^2 + lambda/2 + 1/2 = 0
    lam = sp.solve(sp.Symbol("l") ** 2 + sp.Symbol("l") / 2 + sp.Rational(1, 2), sp.Symbol("l"))
    assert all(sp.re(v) == sp.Rational(-1, 4) for v in lam)
    xs = sp.exp(t / 2) * sp.Matrix([c, -s])
    assert sp.simplify(xs.diff(t) - A * xs) == sp.zeros(2, 1)


def test_erratum_e4_4_1_proof_bound():
    # (4.15) does not give the printed quadratic bound: f1 = x|x|^(1/2) is o(|x|) but not O(x^2)
    x = sp.Symbol("x", positive=True)
    f1 = x * sp.sqrt(x)
    assert sp.limit(f1 / x, x, 0) == 0  # (4.15) holds
    assert sp.limit(f1 / x**2, x, 0) == sp.oo  # no r, rho, beta give |f1| <= (2 rho/beta) x^2
    # the corrected chain, checked numerically on B_r for f = Ax + f1 with a cubic f1
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -np.eye(2))
    beta = np.linalg.eigvalsh(P).max()
    rho = 0.4

    def f1c(X):
        return np.vstack([np.zeros(X.shape[1]), -(X[0] ** 3)])

    r = np.sqrt(rho / beta)  # ||f1|| = |x1|^3 <= (rho/beta)||x|| holds for ||x||^2 <= rho/beta
    rng = np.random.default_rng(1)
    X = rng.normal(size=(2, 4000))
    X *= r * rng.uniform(0, 1, 4000) / np.linalg.norm(X, axis=0)
    nx = np.linalg.norm(X, axis=0)
    assert np.all(np.linalg.norm(f1c(X), axis=0) <= rho / beta * nx + 1e-15)
    cross = np.abs(2 * np.einsum("im,ij,jm->m", X, P, f1c(X)))
    assert np.all(cross <= 2 * rho * nx**2 + 1e-15)
    vdot = 2 * np.einsum("im,ij,jm->m", X, P, A @ X + f1c(X))
    assert np.all(vdot <= -(1 - 2 * rho) * nx**2 + 1e-15)  # negative definite, not positive
    # the printed second step loses beta: with x along P's top eigenvector and f1 parallel to x,
    # |2x'Pf1| = 2 beta ||x|| ||f1||, which exceeds (2 rho/beta) x'x when ||f1|| = rho ||x||/beta
    w, U = np.linalg.eigh(P)
    xv = 0.1 * U[:, -1]
    f1v = rho / beta * np.linalg.norm(xv) * U[:, -1]
    assert abs(2 * xv @ P @ f1v) > 2 * rho / beta * (xv @ xv)  # beta > 1 here
    assert beta > 1


def test_erratum_e4_5_def12_limit():
    # x_{k+1} = 0.5 x_k: x_k -> 0 as k -> infinity, while "as k -> 0" just gives x_0
    k = sp.Symbol("k", integer=True, nonnegative=True)
    xk = sp.Rational(1, 2) ** k * 3
    assert sp.limit(xk, k, sp.oo) == 0
    assert sp.limit(xk, k, 0) == 3


def test_erratum_e4_5_kl_decrease():
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    xs = [np.array([0.0, 1.0])]
    for _ in range(200):
        xs.append(A @ xs[-1])
    norms = np.linalg.norm(np.array(xs), axis=1)
    assert norms[1] > norms[0] and norms[1] > 4  # the state does not decrease at first
    pn = power_norms(A, 200)
    C = np.max(pn / 0.8 ** np.arange(201))
    assert np.all(norms <= C * 0.8 ** np.arange(201) * norms[0] + 1e-300)  # KL bound holds
    assert np.all(np.diff(pn[20:] / 0.8 ** np.arange(20, 201)) < 0)  # and the tail is safe
    assert C > 1  # beta(s, 0) = C s > s: room for the transient growth


def test_erratum_e4_5_thm46_conclusion():
    # the hypotheses give x_k -> 0 from every x0: x+ = x/(1+x^2), V = |x|, a3 = r^3/(1+r^2)
    r = sp.Symbol("r", nonnegative=True)
    xsym = sp.Symbol("x", positive=True)
    dV = xsym / (1 + xsym**2) - xsym
    assert sp.simplify(dV + xsym**3 / (1 + xsym**2)) == 0
    assert check_class_K_infinity(r**3 / (1 + r**2)).holds
    tr = iterate_map(saturating_map(), [[10.0, -3.0, 0.5]], 4000)
    assert np.all(np.abs(tr.x[0, :, -1]) < 0.02)  # globally attractive, not merely stable
    a3_sum = np.sum(np.abs(tr.x[0, :, :-1]) ** 3 / (1 + tr.x[0, :, :-1] ** 2), axis=1)
    assert np.all(a3_sum <= np.abs(tr.x[0, :, 0]) + 1e-9)  # telescoped (4.27)
    # a rotation is stable with Delta V = 0, so no a3 in K satisfies (4.27)
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    X = np.random.default_rng(3).normal(size=(2, 50))
    dv = np.sum((R @ X) ** 2, axis=0) - np.sum(X**2, axis=0)
    assert np.allclose(dv, 0, atol=1e-12)


def test_erratum_e4_5_thm47_map():
    A = np.array([[0.9, 0.3], [-0.2, 0.5]])
    tr = iterate_map(linear_map(A), [1.0, -2.0], 10)
    for k in range(11):
        assert np.allclose(tr.x[:, k], np.linalg.matrix_power(A, k) @ [1.0, -2.0])
    x, xk = sp.symbols("x x_k")
    assert sp.diff(sp.Integer(2) * xk, x) == 0  # "f(t, x) = A x_k" does not depend on x


def test_erratum_e4_5_thm47_norm():
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    res = check_norm_argument(A)
    assert np.isclose(res.spectral_radius, 0.5) and not res.normal
    assert not res.argument_holds and res.max_step_ratio > 4  # ~ ||A||_2 = 4.06 vs 0.5
    assert res.max_step_ratio <= res.induced_norm * (1 + 1e-12)
    assert np.isclose(res.induced_norm, np.linalg.norm(A, 2))
    x = np.array([0.0, 1.0])
    assert np.linalg.norm(A @ x) > 4 * np.linalg.norm(x)  # the printed bound fails badly
    # V = x'Px from the discrete Lyapunov equation decreases at every step
    P = scipy.linalg.solve_discrete_lyapunov(A.T, np.eye(2))  # A'PA - P = -I
    assert np.allclose(A.T @ P @ A - P, -np.eye(2))
    xs = [x]
    for _ in range(30):
        xs.append(A @ xs[-1])
    V = [xk @ P @ xk for xk in xs]
    assert np.all(np.diff(V) < 0)
    norms = [np.linalg.norm(xk) for xk in xs]
    assert norms[1] > norms[0]  # while ||x_k|| itself first grows
    assert res.quadratic_decreases
    # for a normal matrix (||A||_2 = lambda_A) the notes' argument is right
    assert check_norm_argument(np.diag([0.5, -0.3])).argument_holds
