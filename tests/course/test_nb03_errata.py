"""Proofs of the section-3 errata (adaptive control)."""

from functools import cache

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import T

a, am, gamma, x, xm, k = sp.symbols("a a_m gamma x x_m k", real=True)
a1, a2, th1, th2, y, yd, ym, ymd, r = sp.symbols("a1 a2 theta1 theta2 y yd ym ymd r", real=True)


def _e1dot_chain(middle):
    """The chain e1dot = middle = -a_m e1 - ktilde x, with e1dot from the plant and the model."""
    e1dot = (a * x - k * x) - (-am * xm)  # xdot - xmdot
    e1, kt = x - xm, k - (a + am)
    return sp.expand(e1dot - middle) == 0 and sp.expand(middle - (-am * e1 - kt * x)) == 0


def printed_3_2_4_e1dot():
    return _e1dot_chain((a - k) * x - am * xm)


def corrected_3_2_4_e1dot():
    return _e1dot_chain((a - k) * x + am * xm)


def test_erratum_e3_2_4_e1dot():
    assert printed_3_2_4_e1dot() is False and corrected_3_2_4_e1dot() is True


def _is_pole_of_ideal_loop(candidate):
    """s is a pole of xdot = a x - k* x iff exp(s t) solves it (characteristic equation)."""
    t = sp.Symbol("t", real=True)
    am_pos = sp.Symbol("a_m", positive=True)
    trial = sp.exp(candidate(am_pos) * t)
    residual = sp.diff(trial, t) - (a - (a + am_pos)) * trial  # u = -k* x with k* = a + a_m
    return sp.simplify(residual) == 0


def printed_3_2_4_pole():  # "pole at a_m"
    return _is_pole_of_ideal_loop(lambda am_: am_)


def corrected_3_2_4_pole():  # pole at -a_m
    return _is_pole_of_ideal_loop(lambda am_: -am_)


def test_erratum_e3_2_4_pole():
    assert printed_3_2_4_pole() is False and corrected_3_2_4_pole() is True
    # the reference model itself: xm(t) = xm0 exp(-a_m t) decays for a_m > 0
    t, am_pos, xm0 = sp.Symbol("t"), sp.Symbol("a_m", positive=True), sp.Symbol("x_m0")
    sol = sp.dsolve(sp.Function("m")(t).diff(t) + am_pos * sp.Function("m")(t),
                    ics={sp.Function("m")(0): xm0}).rhs  # fmt: skip
    assert sp.simplify(sol - xm0 * sp.exp(-am_pos * t)) == 0


def test_beyond_e3_2_4_claim():
    # Vdot = -a_m e1^2 vanishes for e1 = 0 and any ktilde: only semi-definite ...
    e1, kt = sp.symbols("e1 ktilde", real=True)
    V = e1**2 / 2 + kt**2 / (2 * gamma)
    e1dot = -am * e1 - kt * (e1 + xm)
    vdot = sp.diff(V, e1) * e1dot + sp.diff(V, kt) * gamma * e1 * (e1 + xm)
    assert sp.expand(vdot + am * e1**2) == 0
    assert vdot.subs(e1, 0) == 0  # zero for every ktilde
    # ... and indeed k does not converge to k* = a + a_m (reference model without input),
    # while the tracking error does go to zero (a = 1, a_m = 2, gamma = 1)
    sys_ = SymbolicSystem([x, xm, k], [1.0 * x - k * x, -2.0 * xm, 1.0 * (x - xm) * x])
    tr = simulate(sys_, [1.0, 0.5, 0.0], 30.0)
    assert tr.ok
    assert abs(tr.x[0, -1] - tr.x[1, -1]) < 1e-6
    assert abs(tr.x[2, -1] - 3.0) > 0.5
    # the gain has settled (it is not slowly converging to k*): kdot ~ 0 at the end
    assert abs(tr.x[2, -1] - tr.x[2, -50]) < 1e-6
    # the notes' claim, stability, holds: V = e1^2/2 + ktilde^2/(2 gamma) never increases
    Vt = (tr.x[0] - tr.x[1]) ** 2 / 2 + (tr.x[2] - 3.0) ** 2 / 2
    assert np.all(np.diff(Vt) <= 1e-9)


def _matches_model(theta2_star):
    """The loop with u = theta1* yd + theta2* y + r equals the model for all a1, a2."""
    plant = -a1 * yd - a2 * y + ((a1 - 2) * yd + theta2_star * y + r)
    return sp.expand(plant - (-2 * yd - y + r)) == 0


def printed_3_3_1_theta2():
    return _matches_model(a1 - 1)


def corrected_3_3_1_theta2():
    return _matches_model(a2 - 1)


def test_erratum_e3_3_1_theta2():
    assert printed_3_3_1_theta2() is False and corrected_3_3_1_theta2() is True
    plant = -a1 * yd - a2 * y + (th1 * yd + th2 * y + r)
    sol = sp.solve(sp.Poly(sp.expand(plant - (-2 * yd - y + r)), yd, y).coeffs(), [th1, th2],
                   dict=True)  # fmt: skip
    assert sol == [{th1: a1 - 2, th2: a2 - 1}]


def _poles_are(candidates):
    s = sp.Symbol("s")
    poles = sp.solve(s**2 + 3 * s + 2, s)  # a1 = 3, a2 = 2
    return sorted(poles) == sorted(candidates)


def _state_is_y_alone():
    """Is the solution of ydd = -3 yd - 2 y fixed by y(0) alone? (then y would be the state)"""
    t = sp.Symbol("t")
    yf = sp.Function("yy")
    sols = [
        sp.dsolve(
            yf(t).diff(t, 2) + 3 * yf(t).diff(t) + 2 * yf(t),
            ics={yf(0): 1, yf(t).diff(t).subs(t, 0): v},
        ).rhs  # fmt: skip
        for v in (0, 1)
    ]
    return sp.simplify(sols[0] - sols[1]) == 0


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_3_3_1_poles():  # y is the state and a1, a2 are the poles
    return _state_is_y_alone() and _poles_are([3, 2])


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_3_3_1_poles():  # (y, yd) is the state; poles (-a1 +- sqrt(a1^2 - 4 a2))/2
    return (not _state_is_y_alone()) and _poles_are(
        [(-3 + sp.sqrt(9 - 8)) / 2, (-3 - sp.sqrt(9 - 8)) / 2]
    )


def test_erratum_e3_3_1_poles():
    assert printed_3_3_1_poles() is False and corrected_3_3_1_poles() is True
    s = sp.Symbol("s")
    # transfer function of ydd = -a1 yd - a2 y + u
    Y, U = sp.symbols("Y U")
    sol = sp.solve(sp.Eq(s**2 * Y, -a1 * s * Y - a2 * Y + U), Y)[0]
    assert sp.simplify(sol - U / (s**2 + a1 * s + a2)) == 0
    poles = sorted(sp.solve((s**2 + a1 * s + a2).subs({a1: 3, a2: 2}), s))
    assert poles == [-2, -1]  # not the coefficients 3 and 2


def test_beyond_e3_3_1_perfect_tracking():
    e = sp.Function("e")
    c0, c1 = sp.symbols("c0 c1", real=True)
    # with theta = theta*, e = y - ym obeys e'' = -2 e' - e (subtract model from loop)
    loop = -(a1 - (a1 - 2)) * yd - (a2 - (a2 - 1)) * y + r
    model = -2 * ymd - ym + r
    assert sp.expand(loop - model - (-2 * (yd - ymd) - (y - ym))) == 0
    sol = sp.dsolve(
        e(T).diff(T, 2) + 2 * e(T).diff(T) + e(T),
        ics={e(0): c0, e(T).diff(T).subs(T, 0): c1},
    ).rhs
    assert sp.simplify(sol - (c0 + (c1 + c0) * T) * sp.exp(-T)) == 0
    assert sol.subs({c0: 1, c1: 0, T: 1}) != 0  # not perfect for mismatched initial states
    assert sp.limit(sol, T, sp.oo) == 0  # but asymptotic
    assert sol.subs({c0: 0, c1: 0}) == 0  # and exact from matched initial states (the notes)


@cache
def _mit_final_errors():
    from nlctrl_helpers.course.nb03_adaptive.mit_rule import mit_rule_system

    system = mit_rule_system("step")
    rhs = list(system.rhs)
    rhs[7] = sp.S.Zero  # the printed rule: no law for theta2
    printed = SymbolicSystem(
        system.states, rhs, params=system.params, time=system.time, outputs=system.outputs
    )
    p = {"a1": 3.0, "a2": 2.0, "gamma": 1.0}
    tr_printed = simulate(printed, np.zeros(8), 80.0, p)
    tr_fixed = simulate(system, np.zeros(8), 80.0, p)
    assert tr_printed.ok and tr_fixed.ok
    return float(tr_printed["e"][-1]), float(tr_fixed["e"][-1])


def printed_3_3_1_mit():  # the printed laws remove the steady tracking error of a step
    return abs(_mit_final_errors()[0]) < 1e-3


def corrected_3_3_1_mit():  # a law for theta2 does
    return abs(_mit_final_errors()[1]) < 1e-3


def test_erratum_e3_3_1_mit_label():
    assert printed_3_3_1_mit() is False and corrected_3_3_1_mit() is True
    assert abs(_mit_final_errors()[0] - (-0.5)) < 1e-3  # 1/(a2 - theta2) - 1 with theta2 = 0
    # The gradient of J = e1^2/2 has a theta2 component, so theta2 needs its own law
    # (e1 depends on theta2 through y: the sensitivity y/(p^2 + (a1-theta1) p + a2 - theta2)).
    s, Y = sp.symbols("s Y")
    Ycl = Y / (s**2 + (a1 - th1) * s + (a2 - th2))  # y as a function of theta (frozen)
    assert sp.simplify(sp.diff(Ycl, th2)) != 0
    # As printed, theta1 is updated twice and theta2 never: with a step reference and
    # theta2 frozen at 0, the loop (a1 = 3, a2 = 2) keeps a steady-state error
    # 1/(a2 - theta2) - 1 = -1/2, which the corrected rule removes.


def _filtered_identity(u_sign, lhs_power):
    """theta1* ydot_f + theta2* y_f + u_f equals s^lhs_power Y (Laplace, zero initial state)."""
    s, U = sp.symbols("s U")
    lam = s**2 + 2 * s + 1
    Ysol = U / (s**2 + a1 * s + a2)
    rhs = (a1 - 2) * (-s * Ysol / lam) + (a2 - 1) * (-Ysol / lam) + u_sign * U / lam
    return sp.simplify(rhs - s**lhs_power * Ysol) == 0


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_3_3_2_filtered():  # ydd = ..., u_f = -u/(s^2+2s+1)
    return _filtered_identity(-1, 2)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_3_3_2_filtered():  # y = ..., u_f = +u/(s^2+2s+1)
    return _filtered_identity(+1, 0)


def test_erratum_e3_3_2_filtered():
    assert printed_3_3_2_filtered() is False and corrected_3_3_2_filtered() is True
    s = sp.symbols("s")
    Y, U = sp.symbols("Y U")
    lam = s**2 + 2 * s + 1
    th1s, th2s = a1 - 2, a2 - 1
    # plant in the Laplace domain (zero initial conditions): (s^2 + a1 s + a2) Y = U
    Ysol = U / (s**2 + a1 * s + a2)
    ydot_f = -s * Ysol / lam
    y_f = -Ysol / lam
    u_f_corrected = U / lam
    u_f_printed = -U / lam
    assert sp.simplify(th1s * ydot_f + th2s * y_f + u_f_corrected - Ysol) == 0
    assert sp.simplify(th1s * ydot_f + th2s * y_f + u_f_printed - Ysol) != 0
    # and it is y, not ydd, that the parametrisation gives
    assert sp.simplify(th1s * ydot_f + th2s * y_f + u_f_corrected - s**2 * Ysol) != 0
    # time domain, nonzero initial state: the identity error decays like t e^{-t}
    from nlctrl_helpers.course.nb03_adaptive.filtered_gradient import filtered_gradient_system

    system = filtered_gradient_system("sine")
    x0 = np.zeros(system.n_states)
    x0[0], x0[1] = 1.0, -0.5  # plant not at rest, filters at rest
    p = {"a1": 1.0, "a2": 2.0, "gamma": 0.05}
    tr = simulate(system, x0, 30.0, p, n_points=301)
    # eps at the ideal parameters (-1, 1): y + theta1* zd + theta2* z - w
    eps_star = tr["y"] - tr["zd"] + tr["z"] - tr["w"]
    envelope = (1 + tr.t) * np.exp(-tr.t)
    assert np.all(np.abs(eps_star) <= 3 * envelope + 1e-8)
    assert abs(eps_star[-1]) < 1e-10


# ------------------------------------------------------------------ 3.3.2 gradient vs least squares
_THETA_STAR = np.array([1.0, -0.5])
_GAMMA0 = np.diag([2.0, 2.0])  # the gradient gain; also the least-squares P(0)
_T_CHECK = 3.0


def _phi(t):
    return np.array([np.sin(t), 1.0])


def _batch_least_squares(t1):
    """argmin of int_0^t1 eps^2 + (theta - theta0)' P0^{-1} (theta - theta0), theta0 = 0 (exact)."""
    t = sp.Symbol("t")
    ph = sp.Matrix([sp.sin(t), 1])
    M = (ph * ph.T).applyfunc(lambda e: sp.integrate(e, (t, 0, t1)))
    yv = (sp.Matrix(_THETA_STAR.tolist()).T * ph)[0]
    b = (ph * yv).applyfunc(lambda e: sp.integrate(e, (t, 0, t1)))
    P0inv = sp.Matrix(np.linalg.inv(_GAMMA0).tolist())
    return np.array((P0inv + M).solve(b), dtype=float).ravel()


@cache
def _adaptive_runs():
    def gradient(t, th):
        ph = _phi(t)
        return _GAMMA0 @ ph * (ph @ _THETA_STAR - ph @ th)

    def least_squares(t, w):
        th, P = w[:2], w[2:].reshape(2, 2)
        ph = _phi(t)
        eps = ph @ _THETA_STAR - ph @ th
        return np.concatenate([P @ ph * eps, (-P @ np.outer(ph, ph) @ P).ravel()])

    kw = {"rtol": 1e-11, "atol": 1e-12, "method": "DOP853"}
    g = solve_ivp(gradient, (0, _T_CHECK), np.zeros(2), **kw).y[:, -1]
    ls = solve_ivp(least_squares, (0, _T_CHECK), np.concatenate([np.zeros(2), _GAMMA0.ravel()]),
                   **kw).y[:2, -1]  # fmt: skip
    return g, ls, _batch_least_squares(_T_CHECK)


def printed_3_3_2_least_squares():  # the notes' law theta' = Gamma phi eps is least squares
    g, _, batch = _adaptive_runs()
    return bool(np.allclose(g, batch, atol=1e-6))


def corrected_3_3_2_least_squares():  # least squares: theta' = P phi eps, P' = -P phi phi' P
    _, ls, batch = _adaptive_runs()
    return bool(np.allclose(ls, batch, atol=1e-6))


def test_erratum_e3_3_2_least_squares():
    assert printed_3_3_2_least_squares() is False and corrected_3_3_2_least_squares() is True
    g, _, batch = _adaptive_runs()
    assert np.linalg.norm(g - batch) > 1e-2  # not a rounding difference
    # the notes' law is the gradient of the instantaneous cost J = eps^2/2
    th_1, th_2, yy, p1, p2 = sp.symbols("th1 th2 yy p1 p2", real=True)
    eps = yy - th_1 * p1 - th_2 * p2
    assert [sp.expand(-sp.diff(eps**2 / 2, v)) for v in (th_1, th_2)] == [
        sp.expand(eps * p1),
        sp.expand(eps * p2),
    ]


CLAIMS = {
    "3.2.4-e1dot": [(printed_3_2_4_e1dot, corrected_3_2_4_e1dot)],
    "3.2.4-pole": [(printed_3_2_4_pole, corrected_3_2_4_pole)],
    "3.3.1-theta2": [(printed_3_3_1_theta2, corrected_3_3_1_theta2)],
    "3.3.1-mit-label": [(printed_3_3_1_mit, corrected_3_3_1_mit)],
    "3.3.1-poles": [(printed_3_3_1_poles, corrected_3_3_1_poles)],
    "3.3.2-filtered": [(printed_3_3_2_filtered, corrected_3_3_2_filtered)],
    "3.3.2-least-squares": [(printed_3_3_2_least_squares, corrected_3_3_2_least_squares)],
}
