"""Proofs of the section-2 errata (MPC)."""

import numpy as np
import sympy as sp


def test_erratum_e2_2_horizon_index():
    # The cost at time k+1 must be the cost at time k with every index shifted by one.
    # Build a predicted trajectory and compare the two printed forms against the shift.
    rng = np.random.default_rng(0)
    T = 5
    x = rng.normal(size=T + 3)
    u = rng.normal(size=T + 3)

    def g(xk, uk):
        return xk**2 + uk**2

    def cost_at(k):  # the notes' cost at time k: sum_{l=1}^T g(x_{k+l}, u_{k+l})
        return sum(g(x[k + ell], u[k + ell]) for ell in range(1, T + 1))

    kbar = 1
    printed = sum(g(x[kbar + 1], u[kbar + ell]) for ell in range(1, T + 1))
    corrected = sum(g(x[kbar + ell], u[kbar + ell]) for ell in range(1, T + 1))
    assert np.isclose(corrected, cost_at(kbar))
    assert not np.isclose(printed, cost_at(kbar))
    # symbolically: the printed sum holds x_{kbar+1} T times and no other state
    xs, us = sp.symbols("x0:8"), sp.symbols("u0:8")
    printed_sym = sum(xs[kbar + 1] ** 2 + us[kbar + ell] ** 2 for ell in range(1, T + 1))
    assert sp.expand(printed_sym).coeff(xs[kbar + 1] ** 2) == T
    assert not {xs[kbar + ell] for ell in range(2, T + 1)} & printed_sym.free_symbols


def test_erratum_e2_2_applied_input_unweighted():
    a, b, r, x0 = sp.symbols("a b r x0", positive=True)
    u = sp.symbols("u0:4", real=True)  # u_k, u_{k+1}, u_{k+2}, u_{k+3} (T = 3)
    T = 3
    xs = [x0]
    for ell in range(T + 1):
        xs.append(a * xs[-1] + b * u[ell])
    g = [xs[ell] ** 2 + r * u[ell] ** 2 for ell in range(T + 1)]

    # printed: sum_{l=1}^T g(x_{k+l}, u_{k+l}) over u_{[k, k+T]}
    printed = sum(g[1 : T + 1])
    assert u[0] not in sum(r * u[ell] ** 2 for ell in range(1, T + 1)).free_symbols
    stationary = sp.solve([sp.diff(printed, ui) for ui in u], u, dict=True)
    assert len(stationary) == 1
    sol = stationary[0]
    assert sp.simplify(sol[u[0]] + a * x0 / b) == 0  # dead beat, independent of r
    assert all(sp.simplify(sol[ui]) == 0 for ui in u[1:])
    assert sp.simplify(printed.subs(sol)) == 0  # J = 0: the global minimum, as J >= 0
    assert r not in sp.simplify(sol[u[0]]).free_symbols

    # corrected: sum_{l=0}^{T-1} g(x_{k+l}, u_{k+l}) over u_{[k, k+T-1]}
    corrected = sum(g[0:T])
    sol_c = sp.solve([sp.diff(corrected, ui) for ui in u[:T]], u[:T], dict=True)[0]
    u0_c = sp.simplify(sol_c[u[0]])
    assert r in u0_c.free_symbols  # the input weight now shapes the applied input
    # and it equals the Riccati gain of the horizon-3 problem (numbers a=1.2, b=0.5, r=0.3)
    vals = {a: sp.Rational(6, 5), b: sp.Rational(1, 2), r: sp.Rational(3, 10), x0: 1}
    P = 0.0
    for _ in range(T):
        K = 0.5 * P * 1.2 / (0.3 + 0.25 * P)
        P = 1 + 1.2 * P * (1.2 - 0.5 * K)
    assert np.isclose(float(u0_c.subs(vals)), -K)
