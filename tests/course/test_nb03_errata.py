"""Proofs of the section-3 errata (adaptive control)."""

import numpy as np
import sympy as sp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import T

a, am, gamma, x, xm, k = sp.symbols("a a_m gamma x x_m k", real=True)
a1, a2, th1, th2, y, yd, ym, ymd, r = sp.symbols("a1 a2 theta1 theta2 y yd ym ymd r", real=True)


def test_erratum_e3_2_4_e1dot():
    kstar = a + am
    xdot = a * x - k * x
    xmdot = -am * xm
    e1dot = xdot - xmdot
    e1, kt = x - xm, k - kstar
    assert sp.simplify(e1dot - ((a - k) * x + am * xm)) == 0
    assert sp.simplify(e1dot - (-am * e1 - kt * x)) == 0
    # the printed middle expression is not the derivative (it differs by 2 a_m x_m)
    assert sp.simplify(((a - k) * x - am * xm) - e1dot) == -2 * am * xm


def test_erratum_e3_2_4_pole():
    s = sp.Symbol("s")
    am_pos = sp.Symbol("a_m", positive=True)
    # characteristic polynomial of xm_dot = -a_m xm and of the ideal loop xdot = (a - k*) x
    assert sp.solve(s + am_pos, s) == [-am_pos]
    assert sp.simplify((a - (a + am_pos)) - (-am_pos)) == 0
    # a pole at +a_m would be unstable: the solution grows
    assert sp.exp(am_pos * 1).subs(am_pos, 2) > 1


def test_erratum_e3_2_4_claim():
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


def test_erratum_e3_3_1_theta2():
    plant = -a1 * yd - a2 * y + (th1 * yd + th2 * y + r)
    model = -2 * yd - y + r
    sol = sp.solve(sp.Poly(sp.expand(plant - model), yd, y).coeffs(), [th1, th2], dict=True)
    assert sol == [{th1: a1 - 2, th2: a2 - 1}]
    assert sp.simplify(plant.subs({th1: a1 - 2, th2: a1 - 1}) - model) != 0  # printed form fails


def test_erratum_e3_3_1_poles():
    s = sp.Symbol("s")
    # transfer function of ydd = -a1 yd - a2 y + u
    Y, U = sp.symbols("Y U")
    sol = sp.solve(sp.Eq(s**2 * Y, -a1 * s * Y - a2 * Y + U), Y)[0]
    assert sp.simplify(sol - U / (s**2 + a1 * s + a2)) == 0
    poles = sorted(sp.solve((s**2 + a1 * s + a2).subs({a1: 3, a2: 2}), s))
    assert poles == [-2, -1]  # not the coefficients 3 and 2


def test_erratum_e3_3_1_perfect_tracking():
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


def test_erratum_e3_3_1_mit_label():
    # The gradient of J = e1^2/2 has a theta2 component, so theta2 needs its own law
    # (e1 depends on theta2 through y: the sensitivity y/(p^2 + (a1-theta1) p + a2 - theta2)).
    s, Y = sp.symbols("s Y")
    Ycl = Y / (s**2 + (a1 - th1) * s + (a2 - th2))  # y as a function of theta (frozen)
    assert sp.simplify(sp.diff(Ycl, th2)) != 0
    # As printed, theta1 is updated twice and theta2 never: with a step reference and
    # theta2 frozen at 0, the loop (a1 = 3, a2 = 2) keeps a steady-state error
    # 1/(a2 - theta2) - 1 = -1/2, which the corrected rule removes.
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
    assert abs(tr_printed["e"][-1] - (-0.5)) < 1e-3
    assert abs(tr_fixed["e"][-1]) < 1e-3


def test_erratum_e3_3_2_filtered():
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
